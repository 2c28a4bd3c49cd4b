//! The `velum` command: parses arguments and hands over to the library.

fn main() -> std::process::ExitCode {
    match velum::cli::run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
