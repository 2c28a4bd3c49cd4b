//! Standard output for the commands. A closed pipe (`velum … | head -c1`) ends the command
//! quietly with success, as `head` asked for no more; any other failure (a full disk behind
//! `> file`) is an error that names standard output. Rust's `println!` panics instead, so no
//! command uses it.

use std::io::{self, Write};

/// Standard output with errors that say where they happened.
pub struct Stdout(io::StdoutLock<'static>);

/// Locks standard output for a command's printing.
pub fn stdout() -> Stdout {
    Stdout(io::stdout().lock())
}

fn named(e: io::Error) -> io::Error {
    if e.kind() == io::ErrorKind::BrokenPipe {
        e
    } else {
        io::Error::new(e.kind(), format!("cannot write to standard output: {e}"))
    }
}

impl Write for Stdout {
    fn write(&mut self, bytes: &[u8]) -> io::Result<usize> {
        self.0.write(bytes).map_err(named)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.0.flush().map_err(named)
    }
}

/// Writes `bytes` to standard output and flushes them (so that a failure is reported here,
/// not swallowed at exit).
pub fn write_all(bytes: &[u8]) -> io::Result<()> {
    let mut out = stdout();
    out.write_all(bytes)?;
    out.flush()
}

/// Prints `text` and a newline.
pub fn print_line(text: &str) -> io::Result<()> {
    let mut out = stdout();
    out.write_all(text.as_bytes())?;
    out.write_all(b"\n")?;
    out.flush()
}

/// Whether `error` is (or was caused by) a closed pipe: the command then ends quietly.
pub fn is_closed_pipe(error: &anyhow::Error) -> bool {
    error.chain().any(|cause| {
        cause
            .downcast_ref::<io::Error>()
            .is_some_and(|e| e.kind() == io::ErrorKind::BrokenPipe)
    })
}
