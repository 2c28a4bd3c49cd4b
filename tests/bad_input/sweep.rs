//! The sweep: every value-taking flag of every subcommand (read from the CLI's own clap
//! definition, so a new flag joins by itself), given to a cheap valid command with the values
//! a fuzzer tries first. `nan` and `inf` must be refused (exit 1 with the flag named, or clap's
//! exit 2 for a flag that is not a number); `-1e30`, `1e30` and `-0` must not panic, abort,
//! hang or leave a temporary file, whatever they mean to the flag.

use std::path::Path;

use clap::CommandFactory;
use rayon::prelude::*;

use super::fixtures::{dirs, png, points, probe, scene};
use super::{args, at};

/// A cheap valid command per subcommand path, set up in the directory.
struct Base {
    path: &'static [&'static str],
    setup: fn(&Path) -> Vec<String>,
}

const SUN_ANGLE: [&str; 4] = ["--sun-elevation-deg", "30", "--sun-azimuth-deg", "180"];
const CHEAP_BAKE: [&str; 12] = [
    "--model",
    "hosek",
    "--texels-per-m",
    "1",
    "--sun-samples",
    "2",
    "--sky-samples",
    "8",
    "--bounces",
    "0",
    "--sky-width",
    "32",
];

fn with(mut head: Vec<String>, tails: &[&[&str]]) -> Vec<String> {
    for t in tails {
        head.extend(args(t.iter().copied()));
    }
    head
}

const BASES: &[Base] = &[
    Base {
        path: &["sun"],
        setup: |_| {
            args([
                "sun",
                "--site",
                "aspendos",
                "--date",
                "2025-06-21",
                "--time",
                "09:00",
            ])
        },
    },
    Base {
        path: &["probe"],
        setup: |_| {
            args([
                "probe",
                "--site",
                "aspendos",
                "--date",
                "2025-06-21",
                "--time",
                "09:00",
                "--model",
                "hosek",
                "--width",
                "16",
                "-o",
                "p.exr",
            ])
        },
    },
    Base {
        path: &["sky", "sample"],
        setup: |d| {
            with(
                args(["sky", "sample", "--model", "hosek", "--dirs"]),
                &[&[&dirs(d)], &SUN_ANGLE],
            )
        },
    },
    Base {
        path: &["sh", "project"],
        setup: |d| args(["sh".to_string(), "project".into(), probe(d)]),
    },
    Base {
        path: &["prt"],
        setup: |d| {
            args([
                "prt".to_string(),
                scene(d),
                "--rays".into(),
                "4".into(),
                "-o".into(),
                at(d, "s.prt"),
            ])
        },
    },
    Base {
        path: &["merge"],
        setup: |d| {
            let a = png(d, "a.png", 8, 4, 40);
            let b = png(d, "b.png", 8, 4, 120);
            args(["merge", &a, &b, "--exposures", "0.01,0.04", "-o", "m.exr"])
        },
    },
    Base {
        path: &["brackets"],
        setup: |d| args(["brackets".to_string(), probe(d), "-o".into(), at(d, "out")]),
    },
    Base {
        path: &["tonemap"],
        setup: |d| args(["tonemap".to_string(), probe(d), "-o".into(), at(d, "t.png")]),
    },
    Base {
        path: &["bake"],
        setup: |d| {
            with(
                args(["bake".to_string(), scene(d), "-o".into(), "out".into()]),
                &[&SUN_ANGLE, &CHEAP_BAKE],
            )
        },
    },
    Base {
        path: &["illuminance"],
        setup: |d| {
            with(
                args([
                    "illuminance".to_string(),
                    scene(d),
                    "--points".into(),
                    points(d),
                ]),
                &[&SUN_ANGLE, &CHEAP_BAKE],
            )
        },
    },
    Base {
        path: &["shade-study"],
        setup: |d| {
            with(
                args([
                    "shade-study".to_string(),
                    scene(d),
                    "--region".into(),
                    "tiers".into(),
                ]),
                &[
                    &[
                        "--site",
                        "aspendos",
                        "--date",
                        "2025-06-21",
                        "--from",
                        "09:00",
                        "--to",
                        "10:00",
                        "--step",
                        "60m",
                    ],
                    &CHEAP_BAKE,
                ],
            )
        },
    },
];

/// Flags that name files or folders (any text is a valid name) or switch modes whose value is
/// free text checked elsewhere.
const NOT_VALUES: &[&str] = &[
    "output",
    "png",
    "json",
    "hdr",
    "cube",
    "epw",
    "dirs",
    "points",
    "batch",
    "sidecar",
    "response-out",
    "mask",
    "settings",
    "screenshot",
    "exif",
    "help",
    "version",
];

/// The value-taking long flags of a subcommand.
fn value_flags(path: &[&str]) -> Vec<String> {
    let mut command = velum::cli::Cli::command();
    command.build();
    let mut sub = &command;
    for name in path {
        sub = sub
            .get_subcommands()
            .find(|c| c.get_name() == *name)
            .unwrap_or_else(|| panic!("no subcommand {name}"));
    }
    sub.get_arguments()
        .filter(|a| !a.is_positional() && a.get_action().takes_values())
        .filter_map(|a| a.get_long().map(str::to_string))
        .filter(|l| !NOT_VALUES.contains(&l.as_str()))
        .collect()
}

/// Runs `velum` in `dir` with standard output captured.
fn run(dir: &Path, argv: &[String]) -> Result<(Option<i32>, String), String> {
    super::run_velum(dir, argv, super::Stdout::Capture)
}

/// Runs a command that makes an input for a case (a .prt, an SH JSON); it must succeed.
fn made_by_velum(dir: &Path, argv: &[&str]) {
    super::velum_ok(dir, &args(argv.iter().copied()));
}

/// What is wrong with a run whatever its case: a signal, a panic, a temporary file left.
fn faults(code: Option<i32>, stderr: &str, dir: &Path) -> Vec<String> {
    let mut problems = Vec::new();
    if code.is_none() {
        problems.push("killed by a signal".to_string());
    }
    if stderr.contains("panicked") {
        problems.push("panicked".into());
    }
    let left = leftovers(dir);
    if !left.is_empty() {
        problems.push(format!("left {left:?}"));
    }
    problems
}

/// The failure line of a case with `problems`, if any.
fn report(what: &str, problems: &[String], stderr: &str) -> Option<String> {
    let last = stderr.lines().last().unwrap_or("");
    (!problems.is_empty()).then(|| format!("{what}: {} ({last})", problems.join(", ")))
}

fn leftovers(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if e.file_type().map(|t| t.is_dir()).unwrap_or(false) {
                stack.push(e.path());
            } else if name.contains(".tmp-") {
                out.push(name);
            }
        }
    }
    out
}

#[test]
fn every_numeric_flag_refuses_nan_and_infinity_and_survives_extremes() {
    let mut cases = Vec::new();
    for base in BASES {
        for flag in value_flags(base.path) {
            for value in ["nan", "inf", "-inf", "-1e30", "1e30", "-0"] {
                cases.push((base, flag.clone(), value));
            }
        }
    }
    assert!(cases.len() > 300, "{} cases", cases.len());
    let failures: Vec<String> = cases
        .par_iter()
        .filter_map(|(base, flag, value)| {
            let dir = tempfile::tempdir().unwrap();
            let mut argv = (base.setup)(dir.path());
            argv.push(format!("--{flag}={value}"));
            let what = format!("velum {} --{flag}={value}", base.path.join(" "));
            let (code, stderr) = match run(dir.path(), &argv) {
                Ok(r) => r,
                Err(e) => return Some(format!("{what}: {e}")),
            };
            let mut problems = faults(code, &stderr, dir.path());
            let must_refuse = matches!(*value, "nan" | "inf" | "-inf");
            if must_refuse && code == Some(0) {
                problems.push("accepted".into());
            }
            if must_refuse && code == Some(1) && !stderr.contains(&format!("--{flag}")) {
                problems.push(format!("refused without naming --{flag}"));
            }
            report(&what, &problems, &stderr)
        })
        .collect();
    assert!(
        failures.is_empty(),
        "{} of {} sweep cases failed:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}

/// One input file of one command: `valid` writes a good copy into the directory and returns
/// its name; `command` gives the arguments with that input at `file`.
struct FileInput {
    what: &'static str,
    valid: fn(&Path) -> String,
    command: fn(&Path, &str) -> Vec<String>,
    /// Whether an empty file is a valid input (an empty weather preset means the defaults).
    empty_ok: bool,
}

fn named(path: String) -> String {
    Path::new(&path)
        .file_name()
        .unwrap()
        .to_string_lossy()
        .into_owned()
}

const FILE_INPUTS: &[FileInput] = &[
    FileInput {
        what: "sh project PROBE",
        valid: |d| named(probe(d)),
        command: |_, f| args(["sh", "project", f]),
        empty_ok: false,
    },
    FileInput {
        what: "tonemap PROBE",
        valid: |d| named(probe(d)),
        command: |_, f| args(["tonemap", f, "-o", "t.png"]),
        empty_ok: false,
    },
    FileInput {
        what: "brackets PROBE",
        valid: |d| named(probe(d)),
        command: |_, f| args(["brackets", f, "-o", "out"]),
        empty_ok: false,
    },
    FileInput {
        what: "merge BRACKET.png",
        valid: |d| named(png(d, "a.png", 8, 4, 40)),
        command: |d, f| {
            let b = png(d, "b.png", 8, 4, 120);
            args(["merge", f, &b, "--exposures", "0.01,0.04", "-o", "m.exr"])
        },
        empty_ok: false,
    },
    FileInput {
        what: "merge BRACKET.jpg",
        valid: |d| {
            let image = image::RgbImage::from_fn(8, 4, |x, _| image::Rgb([(x * 20) as u8; 3]));
            image.save(d.join("a.jpg")).unwrap();
            "a.jpg".into()
        },
        command: |d, f| {
            let b = png(d, "b.png", 8, 4, 120);
            args(["merge", f, &b, "--exposures", "0.01,0.04", "-o", "m.exr"])
        },
        empty_ok: false,
    },
    FileInput {
        what: "merge --sidecar",
        valid: |d| {
            png(d, "a.png", 8, 4, 40);
            png(d, "b.png", 8, 4, 120);
            std::fs::write(
                d.join("brackets.json"),
                r#"{"format": "velum-brackets/1", "brackets": [{"file": "a.png", "exposure_time_s": 0.01}, {"file": "b.png", "exposure_time_s": 0.04}]}"#,
            )
            .unwrap();
            "brackets.json".into()
        },
        command: |_, f| args(["merge", "--sidecar", f, "-o", "m.exr"]),
        empty_ok: false,
    },
    FileInput {
        what: "prt SCENE.toml",
        valid: |d| named(scene(d)),
        command: |_, f| args(["prt", f, "--rays", "4", "-o", "s.prt"]),
        empty_ok: false,
    },
    FileInput {
        what: "prt MESH.obj",
        valid: |d| {
            std::fs::write(
                d.join("m.obj"),
                "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n",
            )
            .unwrap();
            "m.obj".into()
        },
        command: |_, f| args(["prt", f, "--rays", "4", "-o", "s.prt"]),
        empty_ok: false,
    },
    FileInput {
        what: "relight PRT",
        valid: |d| {
            made_by_velum(d, &["prt", &scene(d), "--rays", "4", "-o", "s.prt"]);
            "s.prt".into()
        },
        command: |d, f| {
            made_by_velum(d, &["sh", "project", &probe(d), "--json", "sh.json"]);
            args(["relight", f, "--sh", "sh.json", "-o", "c.csv"])
        },
        empty_ok: false,
    },
    FileInput {
        what: "relight --sh",
        valid: |d| {
            made_by_velum(d, &["sh", "project", &probe(d), "--json", "sh.json"]);
            "sh.json".into()
        },
        command: |d, f| {
            made_by_velum(d, &["prt", &scene(d), "--rays", "4", "-o", "s.prt"]);
            args(["relight", "s.prt", "--sh", f, "-o", "c.csv"])
        },
        empty_ok: false,
    },
    FileInput {
        what: "illuminance --points",
        valid: |d| named(points(d)),
        command: |d, f| {
            with(
                args([
                    "illuminance".to_string(),
                    scene(d),
                    "--points".into(),
                    f.into(),
                ]),
                &[&SUN_ANGLE, &CHEAP_BAKE],
            )
        },
        empty_ok: false,
    },
    FileInput {
        what: "bake SCENE.toml",
        valid: |d| named(scene(d)),
        command: |_, f| with(args(["bake", f, "-o", "out"]), &[&SUN_ANGLE, &CHEAP_BAKE]),
        empty_ok: false,
    },
    FileInput {
        what: "sky sample --dirs",
        valid: |d| named(dirs(d)),
        command: |_, f| {
            with(
                args(["sky", "sample", "--model", "hosek", "--dirs", f]),
                &[&SUN_ANGLE],
            )
        },
        empty_ok: false,
    },
    FileInput {
        what: "sun --batch",
        valid: |d| named(super::fixtures::batch_csv(d)),
        command: |_, f| args(["sun", "--batch", f]),
        empty_ok: false,
    },
    FileInput {
        what: "probe --epw",
        valid: |d| named(super::fixtures::epw(d)),
        command: |_, f| {
            args([
                "probe",
                "--epw",
                f,
                "--date",
                "2025-06-21",
                "--time",
                "12:00",
                "--width",
                "16",
                "-o",
                "p.exr",
            ])
        },
        empty_ok: false,
    },
    FileInput {
        what: "probe --weather FILE",
        valid: |d| {
            std::fs::write(
                d.join("w.toml"),
                "name = \"w\"\nturbidity = 4.0\nmodel = \"hosek\"\n",
            )
            .unwrap();
            "w.toml".into()
        },
        command: |_, f| {
            with(
                args(["probe", "--width", "16", "--weather", f, "-o", "p.exr"]),
                &[&SUN_ANGLE],
            )
        },
        empty_ok: true,
    },
    FileInput {
        what: "probe --site FILE",
        valid: |d| {
            std::fs::write(
                d.join("s.toml"),
                "name = \"s\"\ntitle = \"s\"\nlatitude_deg = 36.9\nlongitude_deg = 31.1\nelevation_m = 40.0\ntime_zone = \"Europe/Istanbul\"\n",
            )
            .unwrap();
            "s.toml".into()
        },
        command: |_, f| {
            args([
                "probe",
                "--site",
                f,
                "--date",
                "2025-06-21",
                "--model",
                "hosek",
                "--width",
                "16",
                "-o",
                "p.exr",
            ])
        },
        empty_ok: false,
    },
    FileInput {
        what: "tonemap --exif",
        valid: |d| {
            let image = image::RgbImage::from_fn(8, 4, |x, _| image::Rgb([(x * 20) as u8; 3]));
            image.save(d.join("photo.jpg")).unwrap();
            "photo.jpg".into()
        },
        command: |d, f| {
            args([
                "tonemap".to_string(),
                probe(d),
                "--exif".into(),
                f.into(),
                "-o".into(),
                "t.png".into(),
            ])
        },
        empty_ok: false,
    },
];

#[test]
fn every_input_file_missing_empty_a_folder_garbage_or_truncated_is_refused_by_name() {
    let mut cases = Vec::new();
    for input in FILE_INPUTS {
        for variant in ["missing", "empty", "folder", "garbage", "truncated"] {
            cases.push((input, variant));
        }
    }
    let failures: Vec<String> = cases
        .par_iter()
        .filter_map(|(input, variant)| {
            let dir = tempfile::tempdir().unwrap();
            let d = dir.path();
            let good = (input.valid)(d);
            let ext = Path::new(&good)
                .extension()
                .map(|e| format!(".{}", e.to_string_lossy()))
                .unwrap_or_default();
            let bad = format!("bad-{variant}{ext}");
            match *variant {
                "missing" => {}
                "empty" => std::fs::write(d.join(&bad), b"").unwrap(),
                "folder" => std::fs::create_dir(d.join(&bad)).unwrap(),
                "garbage" => {
                    // A fixed pseudo-random kilobyte (xorshift), with a NUL and invalid UTF-8.
                    let mut x: u32 = 0x9E37_79B9;
                    let bytes: Vec<u8> = (0..1024)
                        .map(|_| {
                            x ^= x << 13;
                            x ^= x >> 17;
                            x ^= x << 5;
                            (x >> 24) as u8
                        })
                        .collect();
                    std::fs::write(d.join(&bad), bytes).unwrap();
                }
                _ => {
                    let bytes = std::fs::read(d.join(&good)).unwrap();
                    std::fs::write(d.join(&bad), &bytes[..bytes.len() / 2]).unwrap();
                }
            }
            let argv = (input.command)(d, &bad);
            let what = format!("{} ({variant})", input.what);
            let (code, stderr) = match run(d, &argv) {
                Ok(r) => r,
                Err(e) => return Some(format!("{what}: {e}")),
            };
            let mut problems = faults(code, &stderr, d);
            let may_pass = *variant == "truncated" || (*variant == "empty" && input.empty_ok);
            if code == Some(0) && !may_pass {
                problems.push("accepted".into());
            }
            if code == Some(1) && !stderr.contains(&bad) {
                problems.push(format!("the message does not name {bad}"));
            }
            report(&what, &problems, &stderr)
        })
        .collect();
    assert!(
        failures.is_empty(),
        "{} of {} file cases failed:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}
