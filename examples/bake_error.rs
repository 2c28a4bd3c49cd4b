//! Error of a bake's layers against a reference bake of the same scene and atlas:
//! `cargo run --profile bench --example bake_error -- REF_DIR DIR [layer…]` (default layers:
//! sky, bounce, total). Per layer, over the pixels whose reference luminance is positive:
//! mean and 99th-percentile relative luminance error |L − L_ref| / max(L_ref, 5 % of the
//! layer's mean), and the relative bias Σ(L − L_ref) / ΣL_ref.

use std::path::Path;

use velum::color::luminance;
use velum::io::exr::read_rgb;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 2 {
        eprintln!("usage: bake_error REF_DIR DIR [layer…]");
        std::process::exit(2);
    }
    let layers: Vec<&str> = if args.len() > 2 {
        args[2..].iter().map(String::as_str).collect()
    } else {
        vec!["sky", "bounce", "total"]
    };
    for layer in layers {
        let file = format!("{layer}.exr");
        let (r, x) = match (
            read_rgb(&Path::new(&args[0]).join(&file)),
            read_rgb(&Path::new(&args[1]).join(&file)),
        ) {
            (Ok(r), Ok(x)) => (r, x),
            (r, x) => {
                eprintln!("{layer}: {:?} / {:?}", r.err(), x.err());
                continue;
            }
        };
        assert_eq!(
            (r.width, r.height),
            (x.width, x.height),
            "atlas sizes differ"
        );
        let pairs: Vec<(f64, f64)> = r
            .pixels
            .iter()
            .zip(&x.pixels)
            .map(|(a, b)| (f64::from(luminance(*a)), f64::from(luminance(*b))))
            .filter(|p| p.0 > 0.0)
            .collect();
        if pairs.is_empty() {
            println!("{layer}: empty reference");
            continue;
        }
        let mean_ref = pairs.iter().map(|p| p.0).sum::<f64>() / pairs.len() as f64;
        let floor = 0.05 * mean_ref;
        let mut rel: Vec<f64> = pairs
            .iter()
            .map(|p| (p.1 - p.0).abs() / p.0.max(floor))
            .collect();
        rel.sort_by(f64::total_cmp);
        let mean = rel.iter().sum::<f64>() / rel.len() as f64;
        let p99 = rel[((rel.len() - 1) as f64 * 0.99) as usize];
        let bias =
            pairs.iter().map(|p| p.1 - p.0).sum::<f64>() / pairs.iter().map(|p| p.0).sum::<f64>();
        println!(
            "{layer}: {} px, mean rel err {:.4}, p99 {:.4}, bias {:+.5}",
            rel.len(),
            mean,
            p99,
            bias
        );
    }
}
