//! SIGINT, SIGTERM and SIGHUP end a command without leaving temporary files: a thread waits for
//! them, removes the files the run was writing (`io::atomic::remove_live_temporaries`, which
//! waits for an output set's renames in progress) and exits with 128 + the signal, as a shell
//! reports a killed command. The library installs no handler; the `velum` binary does.

use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
use signal_hook::iterator::Signals;

/// Starts the thread that cleans up on termination signals (once, at startup). If the
/// handler cannot be installed the command runs without it.
pub fn remove_temporaries_on_termination() {
    let Ok(mut signals) = Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
        return;
    };
    let _ = std::thread::Builder::new()
        .name("velum-signals".into())
        .spawn(move || {
            if let Some(signal) = signals.forever().next() {
                crate::io::atomic::remove_live_temporaries();
                std::process::exit(128 + signal);
            }
        });
}
