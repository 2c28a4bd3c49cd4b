//! `velum sh project` as a user runs it: documented keys, the sun excluded from metadata, and
//! refusals that name the problem.
#![allow(clippy::needless_range_loop)]

use std::process::Command;
use velum::io::exr::{ExrPrecision, write_rgb};
use velum::io::metadata::Metadata;
use velum::panorama::Panorama;

fn probe(dir: &std::path::Path, with_meta: bool) -> std::path::PathBuf {
    let (az, el) = (135.0f64, 40.0f64);
    let (a, h) = (az.to_radians(), el.to_radians());
    let sun = glam::Vec3::new(
        (h.cos() * a.sin()) as f32,
        h.sin() as f32,
        (-h.cos() * a.cos()) as f32,
    );
    let p = Panorama::from_fn(256, |d| {
        if d.dot(sun) > 0.9995 {
            [1e7; 3]
        } else {
            [1.0, 2.0, 3.0]
        }
    })
    .unwrap();
    let mut meta = Metadata::velum();
    if with_meta {
        meta.number("sun_azimuth_deg", az)
            .number("sun_elevation_deg", el)
            .number("sun_angular_radius_deg", 1.8);
    }
    let path = dir.join(if with_meta { "probe.exr" } else { "bare.exr" });
    write_rgb(&path, 256, 128, p.pixels(), &meta, ExrPrecision::F32, true).unwrap();
    path
}

#[test]
fn project_writes_coefficients_and_library_layouts() {
    let dir = tempfile::tempdir().unwrap();
    let path = probe(dir.path(), true);
    let out = dir.path().join("sky.json");
    let o = Command::new(env!("CARGO_BIN_EXE_velum"))
        .args([
            "sh",
            "project",
            path.to_str().unwrap(),
            "--exclude-sun",
            "--json",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("pixels"));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["bands"], 3);
    assert!(
        v["convention"]
            .as_str()
            .unwrap()
            .contains("no Condon-Shortley")
    );
    let c = v["coefficients"].as_array().unwrap();
    assert_eq!(c.len(), 9);
    // The sun removed, the sky is uniform (1, 2, 3): c00 = 2√π · (1, 2, 3).
    let c00 = c[0][2].as_f64().unwrap();
    assert!(
        (c00 - 3.0 * 2.0 * std::f64::consts::PI.sqrt()).abs() < 1e-3,
        "{c00}"
    );
    assert!(v["sun_excluded"]["pixels_replaced"].as_u64().unwrap() > 0);
    assert_eq!(v["threejs"]["sh"].as_array().unwrap().len(), 27);
    assert_eq!(v["unity"]["sh"].as_array().unwrap().len(), 3);

    let o = Command::new(env!("CARGO_BIN_EXE_velum"))
        .args([
            "sh",
            "project",
            path.to_str().unwrap(),
            "--bands",
            "5",
            "--window",
            "lanczos",
        ])
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["coefficients"].as_array().unwrap().len(), 25);
    assert_eq!(v["window"]["kind"], "lanczos");
    assert!(v.get("threejs").is_none());
}

#[test]
fn exclude_sun_without_metadata_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let path = probe(dir.path(), false);
    let out = dir.path().join("sky.json");
    let o = Command::new(env!("CARGO_BIN_EXE_velum"))
        .args([
            "sh",
            "project",
            path.to_str().unwrap(),
            "--exclude-sun",
            "--json",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("sun_azimuth_deg"));
    assert!(!out.exists());
    let o = Command::new(env!("CARGO_BIN_EXE_velum"))
        .args(["sh", "project", "/nonexistent.exr"])
        .output()
        .unwrap();
    assert!(!o.status.success());
}
