//! Rows: panics and aborts that must be errors — scene include cycles (a stack overflow),
//! unbounded allocations from a flag or a TOML key, ΔT beyond the date arithmetic.

use std::path::Path;

use super::fixtures::{bake_with, batch_csv, merge_with, points, scene, scene_with};
use super::{Row, args, at};

/// A scene TOML `name` whose only part is the file `file`.
fn include(dir: &Path, name: &str, file: &str) -> String {
    std::fs::write(dir.join(name), format!("[[part]]\nfile = \"{file}\"\n")).unwrap();
    at(dir, name)
}

/// The bundled theatre preset with `key = …` replaced by `key = value`, as `theatre.toml`.
fn theatre_with(dir: &Path, key: &str, value: &str) -> String {
    let text: String = velum::scene::theatre::ASPENDOS_TOML
        .lines()
        .map(|l| {
            if l.split('=').next().is_some_and(|k| k.trim() == key) {
                format!("{key} = {value}\n")
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    assert!(text.contains(&format!("{key} = {value}")), "no key {key}");
    std::fs::write(dir.join("theatre.toml"), text).unwrap();
    at(dir, "theatre.toml")
}

/// `velum sun` at a fixed instant with `--delta-t-s=value`.
fn sun_delta_t(value: &str) -> Vec<String> {
    args([
        "sun",
        "--lat",
        "36.9",
        "--lon",
        "30.8",
        "--utc",
        "2025-06-21T09:00:00Z",
        &format!("--delta-t-s={value}"),
    ])
}

pub const ROWS: &[Row] = &[
    // Include cycles and depth.
    Row::refused(
        "prt: a scene TOML that names itself",
        |d| {
            let s = include(d, "self.toml", "self.toml");
            args(["prt", &s, "-o", &at(d, "out.prt")])
        },
        &["self.toml", "cycle"],
    ),
    Row::refused(
        "prt: a.toml → b.toml → a.toml",
        |d| {
            let a = include(d, "a.toml", "b.toml");
            include(d, "b.toml", "a.toml");
            args(["prt", &a, "-o", &at(d, "out.prt")])
        },
        &["a.toml", "b.toml", "cycle"],
    ),
    Row::refused(
        "prt: a cycle through a subdirectory (../)",
        |d| {
            std::fs::create_dir(d.join("sub")).unwrap();
            let a = include(d, "a.toml", "sub/b.toml");
            include(&d.join("sub"), "b.toml", "../a.toml");
            args(["prt", &a, "-o", &at(d, "out.prt")])
        },
        &["a.toml", "b.toml", "cycle"],
    ),
    Row::refused(
        "bake: a scene TOML that names itself",
        |d| {
            let s = include(d, "self.toml", "self.toml");
            args(["bake", &s, "-o", &at(d, "out"), "--sky-width", "16"])
        },
        &["self.toml", "cycle"],
    ),
    Row::refused(
        "illuminance: a.toml → b.toml → a.toml",
        |d| {
            let a = include(d, "a.toml", "b.toml");
            include(d, "b.toml", "a.toml");
            args(["illuminance", &a, "--points", &points(d)])
        },
        &["a.toml", "b.toml", "cycle"],
    ),
    Row::refused(
        "prt: scene TOMLs nested 20 deep (no cycle)",
        |d| {
            for k in 0..20 {
                include(d, &format!("s{k}.toml"), &format!("s{}.toml", k + 1));
            }
            scene_with(d, "");
            include(d, "s20.toml", "scene.toml");
            args(["prt", &at(d, "s0.toml"), "-o", &at(d, "out.prt")])
        },
        &["s0.toml", "nested", "at most 16"],
    ),
    // Unbounded allocations.
    Row::refused(
        "merge --samples 1000000000 (8 GB of indices)",
        |d| merge_with(d, &["--samples", "1000000000"]),
        &["--samples 1000000000", "262144", "bytes"],
    ),
    Row::refused(
        "merge --method robertson --samples 1000000000",
        |d| merge_with(d, &["--method", "robertson", "--samples", "1000000000"]),
        &["--samples 1000000000", "262144"],
    ),
    Row::refused(
        "merge --samples usize::MAX",
        |d| merge_with(d, &["--samples", "18446744073709551615"]),
        &["--samples 18446744073709551615", "262144"],
    ),
    Row::refused(
        "render --prt-rays 1000000000",
        |d| {
            let s = scene(d);
            args([
                "render",
                &s,
                "--prt-rays",
                "1000000000",
                "-o",
                &at(d, "r.png"),
            ])
        },
        &["--prt-rays 1000000000", "1048576", "bytes"],
    ),
    Row::refused(
        "prt --rays 1000000000",
        |d| {
            args([
                "prt",
                &scene(d),
                "--rays",
                "1000000000",
                "-o",
                &at(d, "out.prt"),
            ])
        },
        &["--rays 1000000000", "1048576", "bytes"],
    ),
    Row::refused(
        "bake --sun-samples 100000000",
        |d| bake_with(d, &["--sun-samples", "100000000"]),
        &["--sun-samples 100000000", "65536"],
    ),
    Row::refused(
        "bake --sky-samples 100000000",
        |d| bake_with(d, &["--sky-samples", "100000000"]),
        &["--sky-samples 100000000", "65536"],
    ),
    Row::refused(
        "bake --bounce-samples 100000000",
        |d| bake_with(d, &["--bounce-samples", "100000000"]),
        &["--bounce-samples 100000000", "65536"],
    ),
    Row::refused(
        "bake --sky-width 100000000",
        |d| bake_with(d, &["--sky-width", "100000000"]),
        &["--sky-width 100000000", "32768"],
    ),
    Row::refused(
        "illuminance --sky-samples 100000000",
        |d| {
            let s = scene(d);
            args([
                "illuminance",
                &s,
                "--points",
                &points(d),
                "--sky-samples",
                "100000000",
            ])
        },
        &["--sky-samples 100000000", "65536"],
    ),
    Row::refused(
        "shade-study --sky-samples 100000000",
        |d| {
            let s = scene(d);
            args([
                "shade-study",
                &s,
                "--sky-samples",
                "100000000",
                "-o",
                &at(d, "shade.csv"),
            ])
        },
        &["--sky-samples 100000000", "65536"],
    ),
    Row::refused(
        "scene TOML: generate = tiers with segments = 100000000",
        |d| {
            std::fs::write(
                d.join("big.toml"),
                "[[part]]\ngenerate = \"tiers\"\ntiers = 3\nsegments = 100000000\n",
            )
            .unwrap();
            args(["prt", &at(d, "big.toml"), "-o", &at(d, "out.prt")])
        },
        &["big.toml", "segments = 100000000", "bytes", "4294967296"],
    ),
    Row::refused(
        "scene TOML: generate = tiers with tiers = 100000000",
        |d| {
            std::fs::write(
                d.join("big.toml"),
                "[[part]]\ngenerate = \"tiers\"\ntiers = 100000000\nsegments = 8\n",
            )
            .unwrap();
            args(["prt", &at(d, "big.toml"), "-o", &at(d, "out.prt")])
        },
        &["big.toml", "tiers = 100000000", "bytes"],
    ),
    Row::refused(
        "scene TOML: generate = tiers with segments = usize::MAX (overflow)",
        |d| {
            std::fs::write(
                d.join("big.toml"),
                "[[part]]\ngenerate = \"tiers\"\ntiers = 3\nsegments = 9223372036854775807\n",
            )
            .unwrap();
            args(["prt", &at(d, "big.toml"), "-o", &at(d, "out.prt")])
        },
        &["big.toml", "segments = 9223372036854775807", "bytes"],
    ),
    Row::refused(
        "theatre preset: segments = 100000000",
        |d| {
            let t = theatre_with(d, "segments", "100000000");
            args(["prt", &t, "-o", &at(d, "out.prt")])
        },
        &[
            "theatre.toml",
            "segments = 100000000",
            "bytes",
            "4294967296",
        ],
    ),
    Row::refused(
        "theatre preset: gallery_bays = 100000000",
        |d| {
            let t = theatre_with(d, "gallery_bays", "100000000");
            args(["prt", &t, "-o", &at(d, "out.prt")])
        },
        &["theatre.toml", "gallery_bays = 100000000", "bytes"],
    ),
    Row::refused(
        "theatre preset: segments = 100000000 in bake",
        |d| {
            let t = theatre_with(d, "segments", "100000000");
            args(["bake", &t, "-o", &at(d, "out"), "--sky-width", "16"])
        },
        &["theatre.toml", "segments = 100000000", "bytes"],
    ),
    // ΔT beyond the date arithmetic.
    Row::refused(
        "sun --delta-t-s 1e15",
        |_| sun_delta_t("1e15"),
        &["--delta-t-s 1000000000000000", "1000000 s"],
    ),
    Row::refused(
        "sun --delta-t-s 1e300",
        |_| sun_delta_t("1e300"),
        &["--delta-t-s", "1000000 s"],
    ),
    Row::refused(
        "sun --delta-t-s -1e300",
        |_| sun_delta_t("-1e300"),
        &["--delta-t-s -", "1000000 s"],
    ),
    Row::refused(
        "sun --delta-t-s NaN",
        |_| sun_delta_t("NaN"),
        &["--delta-t-s NaN", "finite"],
    ),
    Row::refused(
        "sun --delta-t-s inf",
        |_| sun_delta_t("inf"),
        &["--delta-t-s inf", "finite"],
    ),
    Row::refused(
        "sun --delta-t-s 1000001 (just past the cap)",
        |_| sun_delta_t("1000001"),
        &["--delta-t-s 1000001", "1000000 s"],
    ),
    Row::refused(
        "sun --rise-set --delta-t-s 1e15",
        |_| {
            args([
                "sun",
                "--lat",
                "36.9",
                "--lon",
                "30.8",
                "--date",
                "2025-06-21",
                "--rise-set",
                "--delta-t-s=1e15",
            ])
        },
        &["--delta-t-s 1000000000000000", "1000000 s"],
    ),
    Row::refused(
        "sun --batch with --delta-t-s 1e15",
        |d| args(["sun", "--batch", &batch_csv(d), "--delta-t-s=1e15"]),
        &["--delta-t-s 1000000000000000"],
    ),
    Row::refused(
        "sun --batch: a row with delta_t_s 1e15",
        |d| {
            std::fs::write(
                d.join("batch.csv"),
                "utc_iso,latitude_deg,longitude_deg,elevation_m,pressure_hpa,temperature_c,delta_t_s\n\
                 2003-10-17T19:30:30Z,39.742476,-105.1786,1830.14,820,11,1e15\n",
            )
            .unwrap();
            args(["sun", "--batch", &at(d, "batch.csv")])
        },
        &["batch.csv", "1e15"],
    ),
];
