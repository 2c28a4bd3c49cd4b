//! Rows: messages. Each error names what is wrong where: the file (and its line, field or key),
//! the flag, the value and what was expected; a missing input or an output into a missing
//! folder names its path; a full output is named as the output, never as the input.

use std::path::Path;

use super::fixtures::{
    batch_csv, brackets, dirs, epw_row, epw_with, points, probe, scene, scene_with,
};
use super::{Outcome, Row, Stdout, args, at};

/// `velum probe` with the sun given (no site or time needed), a 16-pixel probe, and `extra`.
fn probe_args(dir: &Path, extra: &[&str]) -> Vec<String> {
    let mut a = args([
        "probe",
        "--sun-elevation-deg",
        "30",
        "--sun-azimuth-deg",
        "180",
        "--width",
        "16",
        "--quiet",
        "-o",
    ]);
    a.push(at(dir, "p.exr"));
    a.extend(extra.iter().map(|s| s.to_string()));
    a
}

/// A weather file `weather.toml` with `key = value` appended to a valid preset, for `--weather`.
fn weather_with(dir: &Path, line: &str) -> Vec<String> {
    std::fs::write(
        dir.join("weather.toml"),
        format!("name = \"mine\"\ndescription = \"a test preset\"\nmodel = \"hosek\"\n{line}\n"),
    )
    .unwrap();
    let file = at(dir, "weather.toml");
    probe_args(dir, &["--weather", &file])
}

/// `velum probe --epw site.epw` at noon on 21 June (hour 12, line 20 of the file).
fn epw_probe(dir: &Path, edit: fn(u32, String) -> Option<String>) -> Vec<String> {
    let epw = epw_with(dir, edit);
    let mut a = args([
        "probe",
        "--epw",
        &epw,
        "--date",
        "2025-06-21",
        "--time",
        "12:00",
    ]);
    a.extend(args(["--width", "16", "--quiet", "-o"]));
    a.push(at(dir, "p.exr"));
    a
}

/// An OBJ `scene.obj` of the given text, for `velum prt`.
fn obj_prt(dir: &Path, text: &str) -> Vec<String> {
    std::fs::write(dir.join("scene.obj"), text).unwrap();
    args(["prt", &at(dir, "scene.obj"), "-o", &at(dir, "out.prt")])
}

/// The sky flags that need no site or time.
const SUN: [&str; 4] = ["--sun-elevation-deg", "30", "--sun-azimuth-deg", "180"];

/// A one-triangle glTF `scene.gltf` whose positions are in `mesh.bin` (not written).
fn gltf_without_bin(dir: &Path) -> String {
    let text = r#"{
  "asset": {"version": "2.0"},
  "buffers": [{"uri": "mesh.bin", "byteLength": 36}],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                 "min": [0, 0, 0], "max": [1, 1, 0]}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
  "nodes": [{"mesh": 0}],
  "scenes": [{"nodes": [0]}],
  "scene": 0
}"#;
    std::fs::write(dir.join("scene.gltf"), text).unwrap();
    at(dir, "scene.gltf")
}

/// `velum merge` of the three brackets with the first cut short by `drop` bytes (first
/// re-encoded as `b0.jpg` when `jpeg`).
fn cut_bracket(dir: &Path, jpeg: bool, drop: usize) -> Vec<String> {
    let mut paths = brackets(dir);
    let first = if jpeg {
        let img = image::open(&paths[0]).unwrap();
        let name = dir.join("b0.jpg");
        img.save(&name).unwrap();
        std::fs::remove_file(&paths[0]).unwrap();
        paths[0] = name.to_string_lossy().into_owned();
        name
    } else {
        std::path::PathBuf::from(&paths[0])
    };
    let bytes = std::fs::read(&first).unwrap();
    std::fs::write(&first, &bytes[..bytes.len() - drop]).unwrap();
    let mut a = args(["merge"]);
    a.extend(paths);
    a.extend(args([
        "--exposures",
        "0.001,0.004,0.016",
        "-o",
        &at(dir, "m.exr"),
    ]));
    a
}

pub const ROWS: &[Row] = &[
    // Weather file keys: the file and the key, not a flag.
    Row::refused(
        "weather file turbidity NaN",
        |d| weather_with(d, "turbidity = nan"),
        &["{dir}/weather.toml", "`turbidity`", "NaN", "[1, 10]"],
    ),
    Row::refused(
        "weather file turbidity out of range",
        |d| weather_with(d, "turbidity = 20.0"),
        &["{dir}/weather.toml", "`turbidity`", "20", "[1, 10]"],
    ),
    Row::refused(
        "weather file albedo out of range",
        |d| weather_with(d, "albedo = 1.5"),
        &["{dir}/weather.toml", "`albedo`", "1.5", "[0, 1]"],
    ),
    Row::refused(
        "weather file albedo NaN",
        |d| weather_with(d, "albedo = nan"),
        &["{dir}/weather.toml", "`albedo`", "NaN"],
    ),
    Row::refused(
        "weather file cloud_cover negative",
        |d| weather_with(d, "cloud_cover = -0.5"),
        &["{dir}/weather.toml", "`cloud_cover`", "-0.5", "[0, 1]"],
    ),
    Row::refused(
        "weather file aod NaN",
        |d| weather_with(d, "aod = nan"),
        &["{dir}/weather.toml", "`aod`", "NaN", "[0, 5]"],
    ),
    Row::refused(
        "weather file aod infinite",
        |d| weather_with(d, "aod = inf"),
        &["{dir}/weather.toml", "`aod`", "inf"],
    ),
    Row::refused(
        "weather file cie_type out of range",
        |d| weather_with(d, "cie_type = 20"),
        &["{dir}/weather.toml", "`cie_type`", "20", "1 to 15"],
    ),
    Row::refused(
        "weather file horizontal illuminance negative",
        |d| weather_with(d, "horizontal_illuminance_lux = -5.0"),
        &["{dir}/weather.toml", "`horizontal_illuminance_lux`", "-5"],
    ),
    Row::refused(
        "weather file unknown model",
        |d| {
            std::fs::write(
                d.join("weather.toml"),
                "name = \"mine\"\ndescription = \"x\"\nmodel = \"sunny\"\n",
            )
            .unwrap();
            let file = at(d, "weather.toml");
            probe_args(d, &["--weather", &file])
        },
        &["{dir}/weather.toml", "`model`", "sunny", "physical"],
    ),
    // Flags: each by its own name.
    Row::refused(
        "--turbidity NaN",
        |d| probe_args(d, &["--turbidity", "NaN"]),
        &["--turbidity NaN", "[1, 10]"],
    ),
    Row::refused(
        "--albedo out of range",
        |d| probe_args(d, &["--albedo", "2"]),
        &["--albedo 2", "[0, 1]"],
    ),
    Row::refused(
        "--cloud-cover NaN",
        |d| probe_args(d, &["--cloud-cover", "nan"]),
        &["--cloud-cover NaN"],
    ),
    Row::refused(
        "--cie-type out of range",
        |d| probe_args(d, &["--model", "cie", "--cie-type", "20"]),
        &["--cie-type 20", "[1, 15]"],
    ),
    Row::refused(
        "--sun-azimuth-deg NaN is the azimuth",
        |d| {
            args([
                "probe",
                "--sun-elevation-deg",
                "30",
                "--sun-azimuth-deg",
                "NaN",
                "--width",
                "16",
                "-o",
                &at(d, "p.exr"),
            ])
        },
        &["--sun-azimuth-deg NaN"],
    ),
    Row::refused(
        "--sun-elevation-deg out of range",
        |d| {
            args([
                "probe",
                "--sun-elevation-deg",
                "100",
                "--sun-azimuth-deg",
                "180",
                "--width",
                "16",
                "-o",
                &at(d, "p.exr"),
            ])
        },
        &["--sun-elevation-deg 100", "[-90, 90]"],
    ),
    Row::refused(
        "bake --sky-width 0",
        |d| {
            let mut a = args(["bake", &scene(d), "--sky-width", "0", "-o", &at(d, "out")]);
            a.extend(args(SUN));
            a
        },
        &["--sky-width 0", "even number"],
    ),
    Row::refused(
        "illuminance --sky-width odd",
        |d| {
            let mut a = args(["illuminance", &scene(d), "--points", &points(d)]);
            a.extend(args(["--sky-width", "15"]));
            a.extend(args(SUN));
            a
        },
        &["--sky-width 15"],
    ),
    // EXIF: a missing photo is missing, not a photo without settings.
    Row::refused(
        "tonemap --exif missing photo",
        |d| {
            args([
                "tonemap",
                &probe(d),
                "--exif",
                &at(d, "missing.jpg"),
                "-o",
                &at(d, "out.png"),
            ])
        },
        &["cannot read {dir}/missing.jpg", "No such file"],
    ),
    Row::refused(
        "tonemap --exif photo without EXIF",
        |d| {
            let photo = super::fixtures::png(d, "photo.png", 8, 8, 100);
            args([
                "tonemap",
                &probe(d),
                "--exif",
                &photo,
                "-o",
                &at(d, "out.png"),
            ])
        },
        &["{dir}/photo.png", "no EXIF", "--ev100"],
    ),
    // glTF: the missing buffer is named with the file that needs it.
    Row::refused(
        "gltf without its .bin",
        |d| args(["prt", &gltf_without_bin(d), "-o", &at(d, "out.prt")]),
        &["{dir}/scene.gltf", "buffer {dir}/mesh.bin", "No such file"],
    ),
    // EPW: the sentinel is missing, an absurd value is out of range; an hour twice is refused.
    Row::refused(
        "epw DNI 1e30 is out of range, not missing",
        |d| {
            epw_probe(d, |h, row| {
                Some(if h == 12 { epw_row(h, "1e30") } else { row })
            })
        },
        &[
            "{dir}/site.epw",
            "line 20",
            "field 15",
            "`1e30`",
            "[0, 1500]",
        ],
    ),
    Row::refused(
        "epw DNI sentinel is missing",
        |d| {
            epw_probe(d, |h, row| {
                Some(if h == 12 { epw_row(h, "9999") } else { row })
            })
        },
        &["{dir}/site.epw", "line 20", "field 15", "missing value"],
    ),
    Row::refused(
        "epw duplicate hour",
        |d| {
            epw_probe(d, |h, row| {
                Some(if h == 13 { epw_row(12, "600") } else { row })
            })
        },
        &["{dir}/site.epw", "line 21", "line 20", "06-21 hour 12"],
    ),
    // Every command's main input, missing: its path.
    Row::refused(
        "sh project missing probe",
        |d| args(["sh", "project", &at(d, "missing.exr")]),
        &["{dir}/missing.exr", "No such file"],
    ),
    Row::refused(
        "tonemap missing input",
        |d| args(["tonemap", &at(d, "missing.exr"), "-o", &at(d, "out.png")]),
        &["{dir}/missing.exr", "No such file"],
    ),
    Row::refused(
        "merge missing bracket",
        |d| {
            let b = brackets(d);
            args([
                "merge",
                &at(d, "missing.png"),
                &b[1],
                &b[2],
                "--exposures",
                "0.001,0.004,0.016",
                "-o",
                &at(d, "m.exr"),
            ])
        },
        &["{dir}/missing.png", "No such file"],
    ),
    Row::refused(
        "prt missing obj",
        |d| args(["prt", &at(d, "missing.obj"), "-o", &at(d, "out.prt")]),
        &["{dir}/missing.obj", "no such file"],
    ),
    Row::refused(
        "relight missing prt",
        |d| {
            std::fs::write(d.join("sh.json"), "{}").unwrap();
            args([
                "relight",
                &at(d, "missing.prt"),
                "--sh",
                &at(d, "sh.json"),
                "-o",
                &at(d, "out.ply"),
            ])
        },
        &["{dir}/missing.prt", "No such file"],
    ),
    Row::refused(
        "bake missing scene",
        |d| {
            let mut a = args(["bake", &at(d, "missing.toml"), "-o", &at(d, "out")]);
            a.extend(args(SUN));
            a
        },
        &["{dir}/missing.toml", "no such file"],
    ),
    Row::refused(
        "illuminance missing points",
        |d| {
            let mut a = args(["illuminance", &scene(d), "--points", &at(d, "missing.csv")]);
            a.extend(args(SUN));
            a
        },
        &["{dir}/missing.csv", "No such file"],
    ),
    Row::refused(
        "sky sample missing dirs",
        |d| {
            let mut a = args(["sky", "sample", "--dirs", &at(d, "missing.csv")]);
            a.extend(args(SUN));
            a
        },
        &["{dir}/missing.csv", "No such file"],
    ),
    Row::refused(
        "sun --batch missing csv",
        |d| args(["sun", "--batch", &at(d, "missing.csv")]),
        &["cannot read {dir}/missing.csv", "No such file"],
    ),
    Row::refused(
        "probe --epw missing",
        |d| {
            let mut a = args(["probe", "--epw", &at(d, "missing.epw")]);
            a.extend(args(["--date", "2025-06-21", "--time", "12:00", "-o"]));
            a.push(at(d, "p.exr"));
            a
        },
        &["{dir}/missing.epw", "No such file"],
    ),
    Row::refused(
        "probe --weather missing",
        |d| {
            let file = at(d, "missing.toml");
            probe_args(d, &["--weather", &file])
        },
        &[
            "cannot read weather file {dir}/missing.toml",
            "No such file",
        ],
    ),
    Row::refused(
        "probe --site missing",
        |d| {
            let mut a = args(["probe", "--site", &at(d, "missing.toml")]);
            a.extend(args(["--date", "2025-06-21", "--time", "12:00", "-o"]));
            a.push(at(d, "p.exr"));
            a
        },
        &["cannot read site file {dir}/missing.toml", "No such file"],
    ),
    Row::refused(
        "response curve missing",
        |d| {
            args([
                "tonemap",
                &probe(d),
                "--operator",
                "camera",
                "--response",
                &at(d, "missing.csv"),
                "-o",
                &at(d, "out.png"),
            ])
        },
        &["{dir}/missing.csv"],
    ),
    // Outputs into a folder that does not exist: the output's path.
    Row::refused(
        "probe -o into a missing folder",
        |d| {
            let mut a = args(["probe", "--width", "16", "--quiet", "-o"]);
            a.push(at(d, "nodir/p.exr"));
            a.extend(args(SUN));
            a
        },
        &["{dir}/nodir/p.exr", "No such file"],
    ),
    Row::refused(
        "tonemap -o into a missing folder",
        |d| args(["tonemap", &probe(d), "-o", &at(d, "nodir/out.png")]),
        &["{dir}/nodir/out.png", "No such file"],
    ),
    Row::refused(
        "sh project --json into a missing folder",
        |d| {
            args([
                "sh",
                "project",
                &probe(d),
                "--json",
                &at(d, "nodir/sh.json"),
            ])
        },
        &["{dir}/nodir/sh.json", "No such file"],
    ),
    Row::refused(
        "merge -o into a missing folder",
        |d| {
            let mut a = args(["merge"]);
            a.extend(brackets(d));
            a.extend(args(["--exposures", "0.001,0.004,0.016", "-o"]));
            a.push(at(d, "nodir/m.exr"));
            a
        },
        &["{dir}/nodir/m.exr", "No such file"],
    ),
    Row::refused(
        "sun --batch -o into a missing folder",
        |d| {
            args([
                "sun",
                "--batch",
                &batch_csv(d),
                "-o",
                &at(d, "nodir/out.csv"),
            ])
        },
        &["{dir}/nodir/out.csv", "No such file"],
    ),
    Row::refused(
        "sky sample -o into a missing folder",
        |d| {
            let mut a = args(["sky", "sample", "--dirs", &dirs(d), "-o"]);
            a.push(at(d, "nodir/out.csv"));
            a.extend(args(SUN));
            a
        },
        &["{dir}/nodir/out.csv", "No such file"],
    ),
    Row::refused(
        "prt -o into a missing folder",
        |d| args(["prt", &scene(d), "-o", &at(d, "nodir/out.prt")]),
        &["{dir}/nodir/out.prt", "No such file"],
    ),
    Row::refused(
        "illuminance -o into a missing folder",
        |d| {
            let mut a = args(["illuminance", &scene(d), "--points", &points(d), "-o"]);
            a.push(at(d, "nodir/out.csv"));
            a.extend(args(SUN));
            a
        },
        &["{dir}/nodir/out.csv", "No such file"],
    ),
    Row::refused(
        "bake -o under a file",
        |d| {
            let scene = scene(d);
            let mut a = args(["bake", &scene, "--quiet", "-o", &at(d, "scene.toml/out")]);
            a.extend(args(SUN));
            a
        },
        &["{dir}/scene.toml/out"],
    ),
    Row::refused(
        "merge --sidecar missing",
        |d| {
            args([
                "merge",
                "--sidecar",
                &at(d, "missing.json"),
                "-o",
                &at(d, "m.exr"),
            ])
        },
        &["{dir}/missing.json", "No such file"],
    ),
    Row::refused(
        "merge --response-in missing",
        |d| {
            let mut a = args(["merge"]);
            a.extend(brackets(d));
            a.extend(args(["--exposures", "0.001,0.004,0.016", "--response-in"]));
            a.extend(args([at(d, "missing.csv"), "-o".into(), at(d, "m.exr")]));
            a
        },
        &["{dir}/missing.csv", "No such file"],
    ),
    // A full output is the output's fault, never the input's.
    Row::refused(
        "sun --batch -o /dev/full",
        |d| args(["sun", "--batch", &batch_csv(d), "-o", "/dev/full"]),
        &["cannot write /dev/full", "No space left"],
    ),
    Row {
        name: "sun --batch to a full standard output",
        setup: |d| args(["sun", "--batch", &batch_csv(d)]),
        mentions: &["standard output", "No space left"],
        outcome: Outcome::Refused,
        stdout: Stdout::Full,
        may_write: &[],
    },
    // OBJ: the line and the statement.
    Row::refused(
        "obj vertex that is not a number",
        |d| obj_prt(d, "v 0 0 0\nv 1 x 0\nv 0 1 0\nf 1 2 3\n"),
        &["{dir}/scene.obj", "line 2", "`v 1 x 0`", "three numbers"],
    ),
    Row::refused(
        "obj face index out of range",
        |d| obj_prt(d, "# a triangle\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"),
        &[
            "{dir}/scene.obj",
            "line 5",
            "`f 1 2 9`",
            "index 9",
            "3 vertices",
        ],
    ),
    Row::refused(
        "obj face index zero",
        |d| obj_prt(d, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n"),
        &["{dir}/scene.obj", "line 4", "index 0"],
    ),
    Row::refused(
        "obj face index not a number",
        |d| obj_prt(d, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 three\n"),
        &["{dir}/scene.obj", "line 4", "`three`"],
    ),
    Row::refused(
        "scene part naming a missing obj",
        |d| {
            let s = scene_with(d, "");
            std::fs::write(
                d.join("scene.toml"),
                format!(
                    "{}[[part]]\nfile = \"{}\"\n",
                    std::fs::read_to_string(&s).unwrap(),
                    at(d, "gone.obj")
                ),
            )
            .unwrap();
            args(["prt", &s, "-o", &at(d, "out.prt")])
        },
        &["{dir}/gone.obj"],
    ),
    // Truncated brackets: the file.
    Row::refused(
        "truncated JPEG bracket",
        |d| cut_bracket(d, true, 2),
        &["{dir}/b0.jpg", "truncated"],
    ),
    Row::refused(
        "truncated PNG bracket",
        |d| cut_bracket(d, false, 30),
        &["{dir}/b0.png"],
    ),
    // Cameras: an unknown name names itself and the presets.
    Row::refused(
        "render unknown camera",
        |d| {
            let mut a = args(["render", &scene(d), "--camera", "nope"]);
            a.extend(args(["-o", &at(d, "out.png")]));
            a
        },
        &["--camera nope", "presets"],
    ),
];

/// `velum render --camera list` lists the presets on standard output and succeeds.
#[test]
fn camera_list_is_a_listing_and_succeeds() {
    let dir = tempfile::tempdir().unwrap();
    let scene = scene(dir.path());
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_velum"))
        .args(["render", &scene, "--camera", "list"])
        .current_dir(dir.path())
        .env("VELUM_EXPORT_DIR", dir.path())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "exit {:?}: {stderr}", out.status);
    assert!(
        !stdout.trim().is_empty(),
        "no presets listed; stderr: {stderr}"
    );
    assert!(!stderr.contains("error"), "{stderr}");
}

/// The azimuth's message never blames the elevation (and the reverse).
#[test]
fn each_sun_flag_is_reported_by_its_own_name() {
    for (el, az, named, not_named) in [
        ("30", "NaN", "--sun-azimuth-deg", "--sun-elevation-deg"),
        ("NaN", "180", "--sun-elevation-deg", "--sun-azimuth-deg"),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_velum"))
            .args(["probe", "--sun-elevation-deg", el, "--sun-azimuth-deg", az])
            .args(["--width", "16", "-o"])
            .arg(dir.path().join("p.exr"))
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{stderr}");
        assert!(
            stderr.contains(named) && !stderr.contains(not_named),
            "{stderr}"
        );
    }
}
