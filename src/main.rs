//! The `velum` command: parses arguments and hands over to the library.

fn main() -> std::process::ExitCode {
    velum::cli::signals::remove_temporaries_on_termination();
    match velum::cli::run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        // `velum … | head`: the reader wanted no more; end quietly.
        Err(error) if velum::cli::stdout::is_closed_pipe(&error) => std::process::ExitCode::SUCCESS,
        Err(error) => {
            // eprintln! would panic on a closed standard error; the message is best-effort.
            let _ = std::io::Write::write_all(
                &mut std::io::stderr(),
                format!("error: {}\n", message(&error)).as_bytes(),
            );
            std::process::ExitCode::FAILURE
        }
    }
}

/// The error and its causes, outermost first, each cause left out when the text before it
/// already says it (library errors often print their source and also chain it).
fn message(error: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in error.chain() {
        let part = cause.to_string();
        if text.contains(&part) {
            continue;
        }
        if !text.is_empty() {
            text.push_str(": ");
        }
        text.push_str(&part);
    }
    text
}
