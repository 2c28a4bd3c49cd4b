//! Small input files the rows start from: a scene, a probe, LDR brackets with their side-car,
//! an EPW file, a batch CSV, points and directions. Each writes into the row's directory and
//! returns the path as an argument.

use std::path::Path;

use velum::io::exr::{ExrPrecision, write_rgb};
use velum::io::metadata::Metadata;
use velum::panorama::Panorama;

use super::{args, at};

/// A scene TOML of 3 stepped tiers (a few hundred triangles) with `extra` appended to its part.
pub fn scene_with(dir: &Path, extra: &str) -> String {
    let text = format!("[[part]]\ngenerate = \"tiers\"\ntiers = 3\nsegments = 8\n{extra}\n");
    std::fs::write(dir.join("scene.toml"), text).unwrap();
    at(dir, "scene.toml")
}

/// A valid small scene.
pub fn scene(dir: &Path) -> String {
    scene_with(dir, "")
}

/// A 64 × 32 sky probe (a blue sky, a bright sun at azimuth 135°, elevation 40°) with Velum's
/// metadata, as `probe.exr`.
pub fn probe(dir: &Path) -> String {
    probe_named(dir, "probe.exr")
}

/// As [`probe`], under another name.
pub fn probe_named(dir: &Path, name: &str) -> String {
    let (az, el) = (135.0f64, 40.0f64);
    let (a, h) = (az.to_radians(), el.to_radians());
    let sun = glam::Vec3::new(
        (h.cos() * a.sin()) as f32,
        h.sin() as f32,
        (-h.cos() * a.cos()) as f32,
    );
    let p = Panorama::from_fn(64, |d| {
        if d.dot(sun) > 0.995 {
            [1e6; 3]
        } else if d.y > 0.0 {
            [2000.0, 3000.0, 5000.0]
        } else {
            [500.0; 3]
        }
    })
    .unwrap();
    let mut meta = Metadata::velum();
    meta.number("sun_azimuth_deg", az)
        .number("sun_elevation_deg", el)
        .number("sun_angular_radius_deg", 3.0);
    write_rgb(
        &dir.join(name),
        64,
        32,
        p.pixels(),
        &meta,
        ExrPrecision::F32,
        true,
    )
    .unwrap();
    at(dir, name)
}

/// Writes a `w × h` grey PNG of value `v` as `name`.
pub fn png(dir: &Path, name: &str, w: u32, h: u32, v: u8) -> String {
    let image = image::RgbImage::from_fn(w, h, |x, y| {
        let g = (u32::from(v) + (x * 7 + y * 3) % 40).min(255) as u8;
        image::Rgb([g, g, g])
    });
    image.save(dir.join(name)).unwrap();
    at(dir, name)
}

/// Three 16 × 8 LDR brackets `b0.png b1.png b2.png` made by `velum brackets` semantics by hand:
/// each a gradient at a different exposure, with a side-car `brackets.json` giving their
/// exposure times; returns the PNG paths.
pub fn brackets(dir: &Path) -> Vec<String> {
    let mut names = Vec::new();
    for (k, t) in [(0, 0.001f64), (1, 0.004), (2, 0.016)].iter() {
        let name = format!("b{k}.png");
        let image = image::RgbImage::from_fn(16, 8, |x, y| {
            let radiance = 20.0 + 40.0 * f64::from(x) + 30.0 * f64::from(y);
            let code = (radiance * t * 400.0).clamp(0.0, 255.0) as u8;
            image::Rgb([code, code, code])
        });
        image.save(dir.join(&name)).unwrap();
        names.push(at(dir, &name));
    }
    names
}

/// A CSV for `sun --batch` with one valid row.
pub fn batch_csv(dir: &Path) -> String {
    std::fs::write(
        dir.join("batch.csv"),
        "utc_iso,latitude_deg,longitude_deg,elevation_m,pressure_hpa,temperature_c,delta_t_s\n\
         2003-10-17T19:30:30Z,39.742476,-105.1786,1830.14,820,11,67\n",
    )
    .unwrap();
    at(dir, "batch.csv")
}

/// Points for `velum illuminance` on the tier scene.
pub fn points(dir: &Path) -> String {
    std::fs::write(
        dir.join("points.csv"),
        "point_id,x,y,z,nx,ny,nz\na,0,0.5,0,0,1,0\nb,1,0.5,1,0,1,0\n",
    )
    .unwrap();
    at(dir, "points.csv")
}

/// Directions for `velum sky sample`.
pub fn dirs(dir: &Path) -> String {
    std::fs::write(dir.join("dirs.csv"), "az_deg,el_deg\n180,30\n90,10\n").unwrap();
    at(dir, "dirs.csv")
}

/// An EPW header for a made-up station at Antalya.
pub const EPW_HEADER: &str = "LOCATION,Antalya,-,TUR,test,173000,36.90,30.80,2.0,50.0
DESIGN CONDITIONS,0
TYPICAL/EXTREME PERIODS,0
GROUND TEMPERATURES,0
HOLIDAYS/DAYLIGHT SAVINGS,No,0,0,0
COMMENTS 1,made by velum's tests
COMMENTS 2,not a real station
DATA PERIODS,1,1,Data,Sunday, 6/21,6/21
";

/// One EPW data row for 21 June at `hour` with the given DNI field text.
pub fn epw_row(hour: u32, dni: &str) -> String {
    format!(
        "1999,6,21,{hour},60,A7A7A7A7*0?9?9?9?9?9?9*0A7A7A7*0*0E8*0*0,24.0,15.0,57,100800,1300,1360,350,700,{dni},110,75000,70000,13000,0,200,3.0,1,0,16.1,77777,9,999999999,26,0.08,0,88,0.2,0.0,1.0"
    )
}

/// An EPW file of 21 June's 24 hours, with `edit` applied to the rows (hour, row text) → row.
pub fn epw_with(dir: &Path, edit: fn(u32, String) -> Option<String>) -> String {
    let mut text = EPW_HEADER.to_string();
    for hour in 1..=24 {
        if let Some(row) = edit(hour, epw_row(hour, "600")) {
            text.push_str(&row);
            text.push('\n');
        }
    }
    std::fs::write(dir.join("site.epw"), text).unwrap();
    at(dir, "site.epw")
}

/// A valid EPW day.
pub fn epw(dir: &Path) -> String {
    epw_with(dir, |_, row| Some(row))
}

/// `velum merge` of the fixture brackets with their exposure times and `extra` flags.
pub fn merge_with(dir: &Path, extra: &[&str]) -> Vec<String> {
    let mut a = vec!["merge".to_string()];
    a.extend(brackets(dir));
    a.extend(args(["--exposures", "0.001,0.004,0.016", "-o"]));
    a.push(at(dir, "out.exr"));
    a.extend(args(extra.iter().copied()));
    a
}

/// `velum bake` of the fixture scene with `extra` flags.
pub fn bake_with(dir: &Path, extra: &[&str]) -> Vec<String> {
    let mut a = args(["bake", &scene(dir), "-o", &at(dir, "out")]);
    a.extend(args(extra.iter().copied()));
    a
}
