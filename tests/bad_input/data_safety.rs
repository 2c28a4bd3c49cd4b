//! Rows: outputs that would replace an input or each other, devices and closed pipes on
//! standard output, and multi-file outputs that must appear whole or not at all. Beside the
//! table: FIFOs written through, temporary files removed on SIGTERM and swept after SIGKILL,
//! and resumed sequences that re-render when their inputs change.

use std::path::Path;
use std::process::Command;

use super::fixtures::{batch_csv, dirs, epw, png, points, probe, scene};
use super::{Outcome, Row, Stdout, args, at, velum_ok};

const SKY: [&str; 6] = [
    "--site",
    "aspendos",
    "--date",
    "2025-06-21",
    "--time",
    "09:00",
];

/// Refused: an output that is an input (or another output); nothing may change.
const fn clobber(
    name: &'static str,
    setup: fn(&Path) -> Vec<String>,
    m: &'static [&'static str],
) -> Row {
    Row::refused(name, setup, m)
}

/// Output to a full disk on standard output: refused, naming standard output.
const fn full(
    name: &'static str,
    setup: fn(&Path) -> Vec<String>,
    may_write: &'static [&'static str],
) -> Row {
    Row {
        name,
        setup,
        mentions: &["standard output", "No space left"],
        outcome: Outcome::Refused,
        stdout: Stdout::Full,
        may_write,
    }
}

/// Output into a closed pipe: the command ends quietly with success.
const fn closed(
    name: &'static str,
    setup: fn(&Path) -> Vec<String>,
    may_write: &'static [&'static str],
) -> Row {
    Row {
        name,
        setup,
        mentions: &[],
        outcome: Outcome::Quiet,
        stdout: Stdout::ClosedPipe,
        may_write,
    }
}

fn tiny_probe_args(d: &Path, extra: &[&str]) -> Vec<String> {
    let mut a = args(["probe", "--model", "hosek", "--width", "16"]);
    a.extend(args(SKY));
    a.extend(args(extra.iter().copied()));
    let _ = d;
    a
}

fn illuminance_args(d: &Path, extra: &[&str]) -> Vec<String> {
    let mut a = args([
        "illuminance".to_string(),
        scene(d),
        "--points".into(),
        points(d),
    ]);
    a.extend(args(SKY));
    a.extend(args([
        "--model",
        "hosek",
        "--sun-samples",
        "4",
        "--sky-samples",
        "16",
        "--bounces",
        "0",
    ]));
    a.extend(args(extra.iter().copied()));
    a
}

pub const ROWS: &[Row] = &[
    // Outputs that are inputs, one command at a time.
    clobber(
        "tonemap in.exr -o in.exr",
        |d| args(["tonemap".into(), probe(d), "-o".into(), probe(d)]),
        &["probe.exr", "input"],
    ),
    clobber(
        "tonemap -o through a symlink to the input",
        |d| {
            let p = probe(d);
            std::os::unix::fs::symlink(&p, d.join("link.png")).unwrap();
            args(["tonemap".into(), p, "-o".into(), at(d, "link.png")])
        },
        &["link.png", "input"],
    ),
    clobber(
        "tonemap -o a hard link of the input",
        |d| {
            let p = probe(d);
            std::fs::hard_link(&p, d.join("hard.png")).unwrap();
            args(["tonemap".into(), p, "-o".into(), at(d, "hard.png")])
        },
        &["hard.png", "input"],
    ),
    clobber(
        "tonemap -o the input spelt ./sub/../",
        |d| {
            std::fs::create_dir(d.join("sub")).unwrap();
            args([
                "tonemap".into(),
                probe(d),
                "-o".into(),
                at(d, "sub/../probe.exr"),
            ])
        },
        &["sub/../probe.exr", "input"],
    ),
    clobber(
        "probe --png p.png --json p.png",
        |d| tiny_probe_args(d, &["-o", "p.exr", "--png", "p.png", "--json", "p.png"]),
        &["--png and --json", "p.png"],
    ),
    clobber(
        "probe -o p.exr --json p.exr",
        |d| tiny_probe_args(d, &["-o", "p.exr", "--json", "./p.exr"]),
        &["-o and --json", "p.exr"],
    ),
    clobber(
        "probe --hdr and --json the same file",
        |d| tiny_probe_args(d, &["-o", "p.exr", "--hdr", "x.hdr", "--json", "./x.hdr"]),
        &["--hdr and --json", "x.hdr"],
    ),
    clobber(
        "probe --json over an existing probe that is -o",
        |d| {
            probe_named_existing(d);
            tiny_probe_args(d, &["-o", "old.exr", "--json", "old.exr"])
        },
        &["-o and --json", "old.exr"],
    ),
    clobber(
        "probe --cube faces over -o",
        |d| tiny_probe_args(d, &["-o", "faces/px.exr", "--cube", "faces"]),
        &["-o and --cube", "px.exr"],
    ),
    clobber(
        "probe --epw site.epw --json site.epw",
        |d| {
            let e = epw(d);
            args([
                "probe",
                "--epw",
                &e,
                "--date",
                "2025-06-21",
                "--time",
                "12:00",
                "--width",
                "16",
                "-o",
                "p.exr",
                "--json",
                &e,
            ])
        },
        &["--json", "site.epw", "input"],
    ),
    clobber(
        "probe --weather w.toml --json w.toml",
        |d| {
            std::fs::write(d.join("w.toml"), "name = \"w\"\nturbidity = 3.0\n").unwrap();
            let mut a = args([
                "probe",
                "--width",
                "16",
                "--model",
                "hosek",
                "--weather",
                "w.toml",
            ]);
            a.extend(args([
                "--sun-elevation-deg",
                "30",
                "--sun-azimuth-deg",
                "180",
                "-o",
                "p.exr",
                "--json",
                "w.toml",
            ]));
            a
        },
        &["--json", "w.toml", "input"],
    ),
    clobber(
        "probe --site s.toml -o s.toml",
        |d| {
            std::fs::write(
            d.join("s.toml"),
            "name = \"s\"\ntitle = \"s\"\nlatitude_deg = 36.9\nlongitude_deg = 31.1\nelevation_m = 40.0\ntime_zone = \"Europe/Istanbul\"\n",
        )
        .unwrap();
            args([
                "probe",
                "--site",
                "s.toml",
                "--date",
                "2025-06-21",
                "--width",
                "16",
                "-o",
                "p.exr",
                "--json",
                "s.toml",
            ])
        },
        &["--json", "s.toml", "input"],
    ),
    clobber(
        "sky sample --dirs d.csv -o d.csv",
        |d| {
            let dirs = dirs(d);
            args([
                "sky",
                "sample",
                "--sun-elevation-deg",
                "30",
                "--sun-azimuth-deg",
                "180",
                "--model",
                "hosek",
                "--dirs",
                &dirs,
                "-o",
                &dirs,
            ])
        },
        &["dirs.csv", "input"],
    ),
    clobber(
        "merge a.png b.png --mask a.png",
        |d| {
            let a = png(d, "a.png", 8, 4, 40);
            let b = png(d, "b.png", 8, 4, 120);
            args([
                "merge",
                &a,
                &b,
                "--exposures",
                "0.01,0.04",
                "-o",
                "m.exr",
                "--mask",
                &a,
            ])
        },
        &["a.png", "input"],
    ),
    clobber(
        "merge --png over a bracket",
        |d| {
            let a = png(d, "a.png", 8, 4, 40);
            let b = png(d, "b.png", 8, 4, 120);
            args([
                "merge",
                &a,
                &b,
                "--exposures",
                "0.01,0.04",
                "-o",
                "m.exr",
                "--png",
                &b,
            ])
        },
        &["--png", "b.png", "input"],
    ),
    clobber(
        "merge --png and --mask one file",
        |d| {
            let a = png(d, "a.png", 8, 4, 40);
            let b = png(d, "b.png", 8, 4, 120);
            args([
                "merge",
                &a,
                &b,
                "--exposures",
                "0.01,0.04",
                "-o",
                "m.exr",
                "--png",
                "m.png",
                "--mask",
                "./m.png",
            ])
        },
        &["--png and --mask", "m.png"],
    ),
    clobber(
        "merge --response-out over the side-car",
        |d| {
            let a = png(d, "a.png", 8, 4, 40);
            std::fs::write(d.join("brackets.json"), "{}").unwrap();
            args([
                "merge",
                &a,
                "--exposures",
                "0.01",
                "--sidecar",
                &at(d, "brackets.json"),
                "-o",
                "m.exr",
                "--response-out",
                "brackets.json",
            ])
        },
        &["brackets.json"],
    ),
    clobber(
        "sun --batch in.csv -o in.csv",
        |d| {
            let b = batch_csv(d);
            args(["sun", "--batch", &b, "-o", &b])
        },
        &["batch.csv", "input"],
    ),
    clobber(
        "prt scene.toml -o scene.toml",
        |d| {
            let s = scene(d);
            args(["prt", &s, "-o", &s])
        },
        &["scene.toml", "input"],
    ),
    clobber(
        "prt in.obj -o in.obj",
        |d| {
            std::fs::write(d.join("in.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
            args(["prt", "in.obj", "-o", "in.obj"])
        },
        &["in.obj", "input"],
    ),
    clobber(
        "relight -o a hard link of the .prt",
        |d| {
            std::fs::write(d.join("s.prt"), "not read").unwrap();
            std::fs::write(d.join("sh.json"), "{}").unwrap();
            std::fs::hard_link(d.join("s.prt"), d.join("colours.ply")).unwrap();
            args(["relight", "s.prt", "--sh", "sh.json", "-o", "colours.ply"])
        },
        &["colours.ply", "s.prt", "input"],
    ),
    clobber(
        "relight -o a symlink to the SH JSON",
        |d| {
            std::fs::write(d.join("s.prt"), "not read").unwrap();
            std::fs::write(d.join("sh.json"), "{}").unwrap();
            std::os::unix::fs::symlink("sh.json", d.join("colours.csv")).unwrap();
            args(["relight", "s.prt", "--sh", "sh.json", "-o", "colours.csv"])
        },
        &["colours.csv", "sh.json", "input"],
    ),
    clobber(
        "bake scene.glb -o .",
        |d| {
            std::fs::write(d.join("scene.glb"), "not read").unwrap();
            let mut a = args(["bake", "scene.glb", "-o", "."]);
            a.extend(args(SKY));
            a
        },
        &["scene.glb", "input"],
    ),
    clobber(
        "bake -o a directory where its --weather file has an output's name",
        |d| {
            std::fs::create_dir(d.join("out")).unwrap();
            std::fs::write(d.join("out/lightmaps.json"), "{}").unwrap();
            let s = scene(d);
            args([
                "bake",
                &s,
                "--sun-elevation-deg",
                "30",
                "--sun-azimuth-deg",
                "180",
                "--weather",
                "out/lightmaps.json",
                "-o",
                "out",
            ])
        },
        &["lightmaps.json", "input"],
    ),
    clobber(
        "illuminance -o points.csv",
        |d| illuminance_args(d, &["-o", "points.csv"]),
        &["points.csv", "input"],
    ),
    clobber(
        "shade-study -o the scene",
        |d| {
            let s = scene(d);
            args([
                "shade-study",
                &s,
                "--region",
                "tiers",
                "--site",
                "aspendos",
                "--date",
                "2025-06-21",
                "-o",
                &s,
            ])
        },
        &["scene.toml", "input"],
    ),
    clobber(
        "shade-study --png over the scene",
        |d| {
            let s = scene(d);
            args([
                "shade-study",
                &s,
                "--region",
                "tiers",
                "--site",
                "aspendos",
                "--date",
                "2025-06-21",
                "-o",
                "x.csv",
                "--png",
                &s,
            ])
        },
        &["--png", "scene.toml", "input"],
    ),
    clobber(
        "render -o a hard link of the scene",
        |d| {
            let s = scene(d);
            std::fs::hard_link(&s, d.join("shot.png")).unwrap();
            args(["render", &s, "-o", "shot.png"])
        },
        &["shot.png", "scene.toml", "input"],
    ),
    clobber(
        "sh project p.exr --json p.exr",
        |d| {
            let p = probe(d);
            args(["sh", "project", &p, "--json", &p])
        },
        &["probe.exr", "input"],
    ),
    clobber(
        "brackets -o the probe's own directory with the probe named like a bracket",
        |d| {
            let p = super::fixtures::probe_named(d, "brackets.json");
            args(["brackets", &p, "-o", "."])
        },
        &["brackets.json", "input"],
    ),
    // Devices: written through and their errors named; never replaced.
    Row::refused(
        "probe --json /dev/full",
        |d| tiny_probe_args(d, &["-o", "p.exr", "--json", "/dev/full"]),
        &["/dev/full", "No space left"],
    ),
    Row::refused(
        "sh project --json /dev/full",
        |d| {
            let p = probe(d);
            args(["sh", "project", &p, "--json", "/dev/full"])
        },
        &["/dev/full"],
    ),
    Row::refused(
        "sun --batch -o /dev/full",
        |d| {
            let b = batch_csv(d);
            args(["sun", "--batch", &b, "-o", "/dev/full"])
        },
        &["/dev/full"],
    ),
    // A failed output of a set leaves none of the set.
    Row::refused(
        "probe -o p.exr --png nodir/p.png leaves no p.exr",
        |d| {
            tiny_probe_args(
                d,
                &["-o", "p.exr", "--png", "nodir/p.png", "--json", "p.json"],
            )
        },
        &["nodir/p.png"],
    ),
    Row::refused(
        "probe --cube onto a file leaves no p.exr",
        |d| {
            std::fs::write(d.join("faces"), "a file").unwrap();
            tiny_probe_args(d, &["-o", "p.exr", "--cube", "faces"])
        },
        &["faces"],
    ),
    Row::refused(
        "probe -o a directory",
        |d| {
            std::fs::create_dir(d.join("out.exr")).unwrap();
            tiny_probe_args(d, &["-o", "out.exr"])
        },
        &["out.exr", "directory"],
    ),
    // Standard output on a full disk: an error naming it.
    full(
        "sh project > /dev/full",
        |d| args(["sh".to_string(), "project".into(), probe(d)]),
        &[],
    ),
    full("sun > /dev/full", sun_now, &[]),
    full(
        "sun --json > /dev/full",
        |_| {
            let mut a = args(["sun", "--json"]);
            a.extend(args(SKY));
            a
        },
        &[],
    ),
    full(
        "sun --rise-set > /dev/full",
        |_| {
            args([
                "sun",
                "--site",
                "aspendos",
                "--date",
                "2025-06-21",
                "--rise-set",
            ])
        },
        &[],
    ),
    full(
        "sun --batch > /dev/full",
        |d| args(["sun".to_string(), "--batch".into(), batch_csv(d)]),
        &[],
    ),
    full("sites > /dev/full", |_| args(["sites"]), &[]),
    full(
        "sites --json > /dev/full",
        |_| args(["sites", "--json"]),
        &[],
    ),
    full("sky sample > /dev/full", sky_sample, &[]),
    full("illuminance > /dev/full", |d| illuminance_args(d, &[]), &[]),
    full("prt --json > /dev/full", prt_json, &["s.prt"]),
    // Standard output into a closed pipe: quiet success.
    closed(
        "sh project | head -c0",
        |d| args(["sh".to_string(), "project".into(), probe(d)]),
        &[],
    ),
    closed("sun | head -c0", sun_now, &[]),
    closed(
        "sun --batch | head -c0",
        |d| args(["sun".to_string(), "--batch".into(), batch_csv(d)]),
        &[],
    ),
    closed("sites | head -c0", |_| args(["sites"]), &[]),
    closed("sky sample | head -c0", sky_sample, &[]),
    closed("illuminance | head -c0", |d| illuminance_args(d, &[]), &[]),
    closed("prt --json | head -c0", prt_json, &["s.prt"]),
];

/// `velum sky sample` of two directions, to standard output.
fn sky_sample(d: &Path) -> Vec<String> {
    let dirs = dirs(d);
    args([
        "sky",
        "sample",
        "--sun-elevation-deg",
        "30",
        "--sun-azimuth-deg",
        "180",
        "--model",
        "hosek",
        "--dirs",
        &dirs,
    ])
}

/// `velum prt … --json`: the report to standard output, the .prt to `s.prt`.
fn prt_json(d: &Path) -> Vec<String> {
    let s = scene(d);
    args(["prt", &s, "--rays", "8", "-o", "s.prt", "--json"])
}

/// `velum sun` at Aspendos, to standard output.
fn sun_now(_: &Path) -> Vec<String> {
    let mut a = args(["sun"]);
    a.extend(args(SKY));
    a
}

/// An existing probe `old.exr`.
fn probe_named_existing(d: &Path) {
    super::fixtures::probe_named(d, "old.exr");
}

/// Makes a named pipe at `path`.
fn mkfifo(path: &Path) {
    assert!(Command::new("mkfifo").arg(path).status().unwrap().success());
}

fn temporaries(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp-"))
        .collect()
}

#[test]
fn a_fifo_is_written_through_not_replaced() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("meta.fifo");
    mkfifo(&fifo);
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read(&fifo).unwrap())
    };
    velum_ok(
        dir.path(),
        &tiny_probe_args(dir.path(), &["-o", "p.exr", "--json", "meta.fifo"]),
    );
    let bytes = reader.join().unwrap();
    let json: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
    assert!(json["E_total_lux"].as_f64().unwrap() > 0.0);
    use std::os::unix::fs::FileTypeExt;
    assert!(
        std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo()
    );
    assert!(dir.path().join("p.exr").is_file());
    assert!(temporaries(dir.path()).is_empty());
}

#[test]
fn sigterm_removes_the_runs_temporary_files_and_a_rerun_sweeps_a_killed_ones() {
    use std::process::Stdio;
    for (signal, code) in [("TERM", Some(128 + 15)), ("KILL", None)] {
        let dir = tempfile::tempdir().unwrap();
        // Opening a FIFO for writing blocks until a reader comes: the probe's EXR is staged
        // (its temporary file exists) while the run waits on the JSON's FIFO.
        let fifo = dir.path().join("wait.fifo");
        mkfifo(&fifo);
        let mut child = Command::new(env!("CARGO_BIN_EXE_velum"))
            .args(tiny_probe_args(
                dir.path(),
                &["-o", "p.exr", "--json", "wait.fifo"],
            ))
            .current_dir(dir.path())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let started = std::time::Instant::now();
        while temporaries(dir.path()).is_empty() {
            assert!(
                started.elapsed().as_secs() < 60,
                "no temporary file appeared"
            );
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
        assert!(
            Command::new("kill")
                .args([format!("-{signal}"), child.id().to_string()])
                .status()
                .unwrap()
                .success()
        );
        let status = child.wait().unwrap();
        assert_eq!(status.code(), code, "SIG{signal}");
        assert!(
            !dir.path().join("p.exr").exists(),
            "SIG{signal}: half a set in place"
        );
        let left = temporaries(dir.path());
        match signal {
            "TERM" => assert!(left.is_empty(), "SIGTERM left {left:?}"),
            _ => {
                // SIGKILL cannot be caught: the next run in the directory sweeps what it left.
                assert_eq!(left.len(), 1, "{left:?}");
                std::fs::remove_file(&fifo).unwrap();
                velum_ok(dir.path(), &tiny_probe_args(dir.path(), &["-o", "q.exr"]));
                assert!(temporaries(dir.path()).is_empty(), "not swept");
            }
        }
    }
}

#[test]
fn a_resumed_sequence_re_renders_when_its_inputs_change() {
    let dir = tempfile::tempdir().unwrap();
    let run = |weather: &str, epw_path: Option<&str>| {
        let mut a = match epw_path {
            Some(e) => args(["probe", "--epw", e]),
            None => args(["probe", "--site", "aspendos"]),
        };
        a.extend(args([
            "--from",
            "2025-06-21T11:00",
            "--to",
            "2025-06-21T12:00",
            "--every",
            "1h",
            "--width",
            "16",
            "--weather",
            weather,
            "-o",
            "seq",
        ]));
        velum_ok(dir.path(), &a)
    };
    let first = run("clear", None);
    assert!(first.contains("2 written, 0 skipped"), "{first}");
    let again = run("clear", None);
    assert!(again.contains("0 written, 2 skipped"), "{again}");
    let overcast = run("overcast", None);
    assert!(overcast.contains("2 written, 0 skipped"), "{overcast}");
    let index = std::fs::read_to_string(dir.path().join("seq/index.csv")).unwrap();
    assert!(!index.contains("skipped"), "{index}");
    // An EPW sequence, then the same with one hour's diffuse illuminance edited.
    let seq_epw = epw(dir.path());
    std::fs::remove_dir_all(dir.path().join("seq")).unwrap();
    let first = run("clear", Some(&seq_epw));
    assert!(first.contains("2 written"), "{first}");
    let text = std::fs::read_to_string(&seq_epw).unwrap();
    let edited: Vec<String> = text
        .lines()
        .map(|line| {
            if line.starts_with("1999,6,21,12,") {
                line.replace(",13000,", ",26000,")
            } else {
                line.to_string()
            }
        })
        .collect();
    std::fs::write(&seq_epw, edited.join("\n") + "\n").unwrap();
    let after_edit = run("clear", Some(&seq_epw));
    assert!(after_edit.contains("1 written, 1 skipped"), "{after_edit}");
}
