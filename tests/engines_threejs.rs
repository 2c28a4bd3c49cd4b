//! The theatre's `scene.glb` in a real client: three.js (npm `three`, its own `GLTFLoader`) in
//! headless Chromium (Debian `chromium`, driven by `playwright-core`, files from a static server
//! on 127.0.0.1 that `tests/js/threejs_page.mjs` starts) loads it with
//! `examples/threejs/velum-lightmap.js`, renders a view over the theatre with linear tone
//! mapping at a fixed EV100, and reads the probe's SH (`sh project --frame threejs`) into a
//! `THREE.LightProbe`. The render is compared with `velum render` of the same camera, EV100 and
//! operator, region by region (4 × 3), and, at two points, with the truth: three.js' picture
//! of the same view with albedo 1 (E / π) against `velum illuminance` (the baker's rays at
//! the point) within 1 % in sun and 6 % in shade — measured +0.3 % on the sunlit orchestra,
//! −4.4 % in the stage hall's shade (−1.5 % a pixel lower; −2.8 % on 2026-12-22 after the
//! integration). A wrong decode (sRGB curve, a lost RGBM multiplier or range, a factor of π) is
//! off by 2× or more; three.js' default specular lobe taking its share out of the lightmapped
//! diffuse (the loader sets specularIntensity 0) cost 1.7 %. Against `velum render` the regions
//! are held to three.js / Velum in [0.85, 1.15] and their mean to [0.95, 1.05] (measured
//! 0.88–1.01, mean 0.971). Before the studio took its receivers' sky from the bake's sky
//! layer they were 0.82–0.97, mean 0.905: its per-vertex 3-band PRT sky read 3,254 lux in the
//! stage hall's shade against `velum illuminance`'s 2,147 (docs/ARCHITECTURE.md, "Lighting
//! terms"). The LightProbe's up irradiance (`getIrradianceAt(+Y)`) equals the probe's `E_sky_lux` within 2 %
//! (three bands of a disc-free sky). Skipped loudly without node, `tests/js/node_modules` or
//! Chromium, or without a GPU adapter for `velum render`; under `CI=true` those fail instead.

mod js_common;

use std::path::Path;
use std::process::Command;

const EV100: f64 = 14.5;
const EYE: [f32; 3] = [0.0, 110.0, 40.0];
const TARGET: [f32; 3] = [0.0, 0.0, 0.0];
const SIZE: (u32, u32) = (160, 120);
const SKY: [&str; 6] = [
    "--site",
    "aspendos",
    "--date=2025-07-15",
    "--time=16:00",
    "--weather",
    "clear",
];

/// Upward-facing points for the truth check: the orchestra in sun, the stage hall's floor in
/// the stage building's shade (metres, the scene's frame).
/// and the bound on three.js' E there: tight in full sun (no sampling noise in either; the
/// specular lobe's 1.7 % would fail it), looser in shade, where the bake's 64 sky rays a texel
/// and its 0.5 m texels beside the hall's walls vary by a few % from pixel to pixel.
const TRUTH: [(&str, [f64; 3], f64); 2] = [
    ("orchestra", [-5.0, 0.001, 0.0], 0.01),
    ("stage_hall", [13.0, 0.001, 0.0], 0.06),
];

/// The pixel (column, row) of a world point in three.js' camera (`lookAt` with +Y up,
/// vertical field of view 50°).
fn project(p: [f64; 3]) -> (i64, i64) {
    let e = EYE.map(f64::from);
    let t = TARGET.map(f64::from);
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let unit = |a: [f64; 3]| {
        let l = dot(a, a).sqrt();
        a.map(|c| c / l)
    };
    let f = unit(sub(t, e));
    let r = unit(cross(f, [0.0, 1.0, 0.0]));
    let u = cross(r, f);
    let d = sub(p, e);
    let (w, h) = (f64::from(SIZE.0), f64::from(SIZE.1));
    let tan = 25f64.to_radians().tan();
    let x = dot(d, r) / dot(d, f) / tan / (w / h);
    let y = dot(d, u) / dot(d, f) / tan;
    let px = |v: f64| v.floor() as i64;
    (px((x + 1.0) / 2.0 * w), px((1.0 - y) / 2.0 * h))
}

fn velum(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_velum"))
        .args(args)
        .env(
            "WGPU_BACKEND",
            std::env::var("WGPU_BACKEND").unwrap_or("vulkan".into()),
        )
        .output()
        .unwrap()
}

fn ok(args: &[&str]) {
    let o = velum(args);
    assert!(
        o.status.success(),
        "velum {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

fn srgb_to_linear(c: u8) -> f64 {
    let c = f64::from(c) / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Per-region mean linear luminance over a 4 × 3 grid, and whether three.js drew geometry on
/// (almost) all of the region (alpha 255: the background is cleared transparent).
fn regions(path: &Path) -> Vec<(f64, f64)> {
    let img = image::open(path).unwrap().to_rgba8();
    let (w, h) = img.dimensions();
    let mut out = Vec::new();
    for ry in 0..3 {
        for rx in 0..4 {
            let (mut sum, mut covered, mut n) = (0.0, 0.0, 0.0);
            for y in ry * h / 3..(ry + 1) * h / 3 {
                for x in rx * w / 4..(rx + 1) * w / 4 {
                    let p = img.get_pixel(x, y).0;
                    let l: f64 = 0.2126 * srgb_to_linear(p[0])
                        + 0.7152 * srgb_to_linear(p[1])
                        + 0.0722 * srgb_to_linear(p[2]);
                    sum += l;
                    covered += f64::from(u8::from(p[3] == 255));
                    n += 1.0;
                }
            }
            out.push((sum / n, covered / n));
        }
    }
    out
}

#[test]
fn threejs_renders_the_lightmapped_theatre_like_velum_and_reads_the_sh() {
    if !js_common::available("the three.js page test", true) {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let bake = d.join("bake");
    let mut args = vec!["bake", "aspendos", "-o", bake.to_str().unwrap(), "--quiet"];
    args.extend(SKY);
    args.extend([
        "--texels-per-m",
        "2",
        "--sun-samples",
        "8",
        "--sky-samples",
        "64",
        "--bounces",
        "1",
    ]);
    ok(&args);
    std::fs::copy(bake.join("scene.glb"), d.join("scene.glb")).unwrap();
    let probe = d.join("probe.exr");
    let mut args = vec![
        "probe",
        "--width",
        "128",
        "--sun-disc",
        "omit",
        "--frame",
        "threejs",
        "--quiet",
        "-o",
        probe.to_str().unwrap(),
        "--json",
    ];
    let probe_json = d.join("probe.json");
    args.push(probe_json.to_str().unwrap());
    args.extend(SKY);
    ok(&args);
    let sh_json = d.join("sh.json");
    ok(&[
        "sh",
        "project",
        probe.to_str().unwrap(),
        "--frame",
        "threejs",
        "--json",
        sh_json.to_str().unwrap(),
    ]);
    let vec3 = |v: [f32; 3]| format!("{},{},{}", v[0], v[1], v[2]);
    let velum_png = d.join("velum.png");
    let (eye, target) = (vec3(EYE), vec3(TARGET));
    let (w, h) = (SIZE.0.to_string(), SIZE.1.to_string());
    let ev = EV100.to_string();
    let mut args = vec![
        "render",
        "aspendos",
        "--eye",
        eye.as_str(),
        "--target",
        target.as_str(),
        "--width",
        w.as_str(),
        "--height",
        h.as_str(),
        "--ev100",
        ev.as_str(),
        "--operator",
        "linear",
        "--texels-per-m",
        "2",
        "--bounces",
        "1",
        "--prt-rays",
        "64",
        "-o",
    ];
    args.push(velum_png.to_str().unwrap());
    args.extend(SKY);
    let o = velum(&args);
    if !o.status.success() {
        let err = String::from_utf8_lossy(&o.stderr);
        let ci = std::env::var("CI").is_ok_and(|v| v == "true" || v == "1");
        if err.contains("adapter") && !ci {
            eprintln!(
                "\n*** SKIPPED the three.js page test: velum render found no GPU adapter ({err}); this test did NOT run. ***\n"
            );
            return;
        }
        panic!("velum render: {err}");
    }
    std::fs::write(
        d.join("view.json"),
        serde_json::json!({"eye": EYE, "target": TARGET, "fov_deg": 50.0, "width": SIZE.0, "height": SIZE.1, "ev100": EV100})
            .to_string(),
    )
    .unwrap();
    let out = Command::new("node")
        .arg(js_common::js_dir().join("threejs_page.mjs"))
        .arg(d)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "three.js page: {stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let result: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    eprintln!("three.js page: {result}");
    let meshes = result["meshes"].as_u64().unwrap();
    assert!(meshes > 10);
    assert_eq!(result["meshes_with_lightmap"].as_u64().unwrap(), meshes);
    // The LightProbe's up irradiance against the probe's own sky illuminance.
    let e: Vec<f64> = result["E_up_lux"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let e_up = 0.2126 * e[0] + 0.7152 * e[1] + 0.0722 * e[2];
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&probe_json).unwrap()).unwrap();
    let e_sky = meta["E_sky_lux"].as_f64().unwrap();
    assert!(
        (e_up / e_sky - 1.0).abs() < 0.02,
        "LightProbe up irradiance {e_up} lux vs E_sky_lux {e_sky}"
    );
    // Truth at points: three.js' albedo-1 picture is E / π; at a sunlit point of the orchestra
    // and one in the stage hall's shade (sky and bounce alone) it must read `velum
    // illuminance`'s E_total (the baker's own rays, at the point, not a texel) within 1 % and 6 %.
    let points = d.join("points.csv");
    let csv: String = std::iter::once("point_id,x,y,z,nx,ny,nz".to_string())
        .chain(
            TRUTH
                .iter()
                .map(|(n, p, _)| format!("{n},{},{},{},0,1,0", p[0], p[1], p[2])),
        )
        .map(|l| l + "\n")
        .collect();
    std::fs::write(&points, csv).unwrap();
    let truth_csv = d.join("truth.csv");
    let mut args = vec![
        "illuminance",
        "aspendos",
        "--points",
        points.to_str().unwrap(),
        "-o",
        truth_csv.to_str().unwrap(),
        "--texels-per-m",
        "2",
        "--bounces",
        "1",
    ];
    args.extend(SKY);
    ok(&args);
    let table = std::fs::read_to_string(&truth_csv).unwrap();
    let mut lines = table.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "E_total_lux").unwrap();
    let white = image::open(result["png_white"].as_str().unwrap())
        .unwrap()
        .to_rgb8();
    for ((name, p, tol), line) in TRUTH.iter().zip(lines) {
        let e_truth: f64 = line.split(',').nth(col).unwrap().parse().unwrap();
        let (px, py) = project(*p);
        let mut y = 0.0;
        for dy in -1..=1 {
            for dx in -1..=1 {
                let c = white.get_pixel((px + dx) as u32, (py + dy) as u32).0;
                y += (0.2126 * srgb_to_linear(c[0])
                    + 0.7152 * srgb_to_linear(c[1])
                    + 0.0722 * srgb_to_linear(c[2]))
                    / 9.0;
            }
        }
        // Albedo 1 at EV100 + 1: E = π · y · 1.2 · 2^(EV100 + 1).
        let e_three = std::f64::consts::PI * y * 1.2 * 2f64.powf(EV100 + 1.0);
        eprintln!(
            "{name} at pixel ({px}, {py}): three.js E {e_three:.0} lux, velum illuminance {e_truth:.0} lux"
        );
        assert!(
            (e_three / e_truth - 1.0).abs() < *tol,
            "{name}: three.js E {e_three:.0} lux vs velum illuminance {e_truth:.0} lux"
        );
    }
    // The render, region by region.
    let three = regions(Path::new(result["png"].as_str().unwrap()));
    let ours = regions(&velum_png);
    let mut ratios = Vec::new();
    for (k, ((t, cover), (v, _))) in three.iter().zip(&ours).enumerate() {
        eprintln!("region {k}: three.js {t:.4}, velum {v:.4}, three.js coverage {cover:.3}");
        if *cover < 0.98 {
            continue;
        }
        assert!(*v > 0.01, "region {k}: velum's render is black ({v})");
        ratios.push(t / v);
    }
    assert!(ratios.len() >= 6, "{} regions all geometry", ratios.len());
    for (k, r) in ratios.iter().enumerate() {
        assert!(
            (0.85..1.15).contains(r),
            "region {k}: three.js / velum = {r:.3}"
        );
    }
    let mean = ratios.iter().sum::<f64>() / ratios.len() as f64;
    assert!(
        (0.95..1.05).contains(&mean),
        "mean three.js / velum = {mean:.3}"
    );
}
