//! The `boresight` binary. See `boresight --help`.

use std::process::ExitCode;

fn main() -> ExitCode {
    // Any panic is a bug: report it as an internal error with exit code 1, never code 101.
    std::panic::set_hook(Box::new(|info| {
        eprintln!("error: internal error (please report it): {info}");
    }));
    match std::panic::catch_unwind(|| boresight::cli::run(std::env::args_os())) {
        Ok(code) => code,
        Err(_) => ExitCode::from(1),
    }
}
