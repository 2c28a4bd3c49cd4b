//! Bad input and faults across every subcommand, table-driven: each row runs the `velum` binary
//! in a fresh directory with one bad input (a value out of range, a NaN, a missing or damaged
//! file, an output that is an input, a closed pipe, a full disk) and holds it to the rules of
//! docs/ARCHITECTURE.md's "Bad input" section:
//!
//! - the exit status is the row's (1 for a refusal; 0 for a closed pipe, which ends quietly);
//! - no panic, no abort, no signal;
//! - the message names what the row says it must (the file, the flag, the value);
//! - no file in the directory is changed and none is left behind (outputs of a refused run,
//!   temporary files), unless the row lists it.
//!
//! The rows live by class in `tests/bad_input/*.rs`; this file holds the runner and fixtures.

// A test crate's root looks for modules beside it; the rows live in tests/bad_input/.
#[path = "bad_input/data_safety.rs"]
mod data_safety;
#[path = "bad_input/fixtures.rs"]
mod fixtures;
#[path = "bad_input/messages.rs"]
mod messages;
#[path = "bad_input/panics.rs"]
mod panics;
#[path = "bad_input/silent.rs"]
mod silent;
#[path = "bad_input/sweep.rs"]
mod sweep;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Where the command's standard output goes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Stdout {
    /// Captured (and ignored).
    Capture,
    /// `/dev/full`: every write fails with "no space left on device".
    Full,
    /// A pipe whose reading end is closed before the command writes (`| head -c0`).
    ClosedPipe,
}

/// What the row expects of the run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Outcome {
    /// Exit status 1, an `error:` message, nothing written or changed.
    Refused,
    /// Exit status 0 and no error on standard error (a closed pipe).
    Quiet,
}

/// One bad input.
pub struct Row {
    /// What is wrong, in a few words (the failure message names it).
    pub name: &'static str,
    /// Creates the row's input files in the directory and returns the arguments after `velum`.
    pub setup: fn(&Path) -> Vec<String>,
    /// Substrings the standard error must contain (`{dir}` stands for the row's directory).
    pub mentions: &'static [&'static str],
    pub outcome: Outcome,
    pub stdout: Stdout,
    /// Files the run may create or change (relative to the directory).
    pub may_write: &'static [&'static str],
}

impl Row {
    /// A refusal with captured output that writes nothing.
    pub const fn refused(
        name: &'static str,
        setup: fn(&Path) -> Vec<String>,
        mentions: &'static [&'static str],
    ) -> Row {
        Row {
            name,
            setup,
            mentions,
            outcome: Outcome::Refused,
            stdout: Stdout::Capture,
            may_write: &[],
        }
    }
}

/// Turns a list of string-likes into owned arguments.
pub fn args<I, S>(items: I) -> Vec<String>
where
    I: IntoIterator<Item = S>,
    S: Into<String>,
{
    items.into_iter().map(Into::into).collect()
}

/// A path inside `dir` as an argument.
pub fn at(dir: &Path, name: &str) -> String {
    dir.join(name).to_string_lossy().into_owned()
}

/// Every file under `dir` (recursively) with its bytes, for before/after comparison.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for entry in entries.flatten() {
            let path = entry.path();
            let Ok(kind) = entry.file_type() else {
                continue;
            };
            if kind.is_dir() {
                stack.push(path);
            } else if kind.is_file() {
                let bytes = std::fs::read(&path).unwrap_or_default();
                out.insert(path.strip_prefix(dir).unwrap().to_path_buf(), bytes);
            } else {
                // Links, FIFOs and devices are recorded by kind, not read (reading a FIFO blocks).
                let tag = format!("{:?}", kind).into_bytes();
                out.insert(path.strip_prefix(dir).unwrap().to_path_buf(), tag);
            }
        }
    }
    out
}

/// Runs `velum argv` in `dir` with its standard output as `stdout` says; returns its exit code
/// (`None` when a signal ended it) and standard error, or a message after 120 s.
pub fn run_velum(
    dir: &Path,
    argv: &[String],
    stdout: Stdout,
) -> Result<(Option<i32>, String), String> {
    let mut command = Command::new(env!("CARGO_BIN_EXE_velum"));
    command
        .args(argv)
        .current_dir(dir)
        .env("NO_COLOR", "1")
        .env("VELUM_EXPORT_DIR", dir)
        .stdin(Stdio::null())
        .stderr(Stdio::piped());
    match stdout {
        Stdout::Capture | Stdout::ClosedPipe => {
            command.stdout(Stdio::piped());
        }
        Stdout::Full => {
            command.stdout(
                std::fs::OpenOptions::new()
                    .write(true)
                    .open("/dev/full")
                    .unwrap(),
            );
        }
    }
    let mut child = command.spawn().unwrap();
    let out = child.stdout.take();
    let reader = match stdout {
        Stdout::ClosedPipe => {
            drop(out);
            None
        }
        _ => out.map(|mut s| {
            std::thread::spawn(move || {
                let mut sink = Vec::new();
                let _ = std::io::Read::read_to_end(&mut s, &mut sink);
            })
        }),
    };
    let mut stderr = child.stderr.take().unwrap();
    let err_reader = std::thread::spawn(move || {
        let mut text = String::new();
        let _ = std::io::Read::read_to_string(&mut stderr, &mut text);
        text
    });
    let started = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if started.elapsed() > Duration::from_secs(120) {
            let _ = child.kill();
            return Err(format!("still running after 120 s ({argv:?})"));
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    if let Some(r) = reader {
        let _ = r.join();
    }
    Ok((status.code(), err_reader.join().unwrap()))
}

/// Runs `velum argv` in `dir`, which must succeed (a fixture's maker, a run a test continues
/// from); returns its standard error.
pub fn velum_ok(dir: &Path, argv: &[String]) -> String {
    let (code, stderr) = run_velum(dir, argv, Stdout::Capture).unwrap();
    assert_eq!(code, Some(0), "velum {argv:?}: {stderr}");
    stderr
}

/// Runs one row; returns a description of what went wrong, if anything.
fn check(row: &Row) -> Option<String> {
    let dir = tempfile::tempdir().unwrap();
    let argv = (row.setup)(dir.path());
    let before = snapshot(dir.path());
    let (code, stderr) = match run_velum(dir.path(), &argv, row.stdout) {
        Ok(result) => result,
        Err(e) => return Some(format!("{}: {e}", row.name)),
    };
    let mut problems = Vec::new();
    let expected_code = match row.outcome {
        Outcome::Refused => 1,
        Outcome::Quiet => 0,
    };
    if code != Some(expected_code) {
        problems.push(format!("exit {code:?} (expected {expected_code})"));
    }
    if stderr.contains("panicked") || stderr.contains("RUST_BACKTRACE") {
        problems.push("panicked".into());
    }
    match row.outcome {
        Outcome::Refused => {
            if !stderr.contains("error:") {
                problems.push("no `error:` line".into());
            }
        }
        Outcome::Quiet => {
            if stderr.contains("error") {
                problems.push("printed an error".into());
            }
        }
    }
    let dir_text = dir.path().to_string_lossy().into_owned();
    for m in row.mentions {
        let wanted = m.replace("{dir}", &dir_text);
        if !stderr.contains(&wanted) {
            problems.push(format!("message does not name `{wanted}`"));
        }
    }
    let after = snapshot(dir.path());
    for (path, bytes) in &after {
        let allowed = row.may_write.iter().any(|a| path == Path::new(a));
        match before.get(path) {
            None if !allowed => problems.push(format!("left {}", path.display())),
            Some(old) if old != bytes && !allowed => {
                problems.push(format!("changed {}", path.display()))
            }
            _ => {}
        }
    }
    for path in before.keys() {
        if !after.contains_key(path) {
            problems.push(format!("removed {}", path.display()));
        }
    }
    if problems.is_empty() {
        None
    } else {
        Some(format!(
            "{}: {}\n    velum {}\n    stderr: {}",
            row.name,
            problems.join("; "),
            argv.join(" "),
            stderr.trim()
        ))
    }
}

fn run_rows(class: &str, rows: &[Row]) {
    use rayon::prelude::*;
    let failures: Vec<String> = rows.par_iter().filter_map(check).collect();
    assert!(
        failures.is_empty(),
        "{} of {} {class} rows failed:\n{}",
        failures.len(),
        rows.len(),
        failures.join("\n")
    );
}

#[test]
fn panics_and_aborts_are_errors() {
    run_rows("panic", panics::ROWS);
}

#[test]
fn silent_nonsense_is_refused() {
    run_rows("silent-nonsense", silent::ROWS);
}

#[test]
fn outputs_never_clobber_inputs_devices_or_each_other() {
    run_rows("data-safety", data_safety::ROWS);
}

#[test]
fn messages_name_the_file_flag_and_value() {
    run_rows("message", messages::ROWS);
}

#[test]
fn at_least_a_hundred_rows() {
    let total =
        panics::ROWS.len() + silent::ROWS.len() + data_safety::ROWS.len() + messages::ROWS.len();
    assert!(total >= 100, "{total} rows");
}
