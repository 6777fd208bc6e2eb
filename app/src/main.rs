//! The `boresight` binary. See `boresight --help`.

use std::io::Write;
use std::process::ExitCode;

fn main() -> ExitCode {
    // Any panic is a bug: report it as an internal error with exit code 1, never code 101.
    std::panic::set_hook(Box::new(|info| {
        // Not eprintln!, which panics (inside this hook: an abort) when stderr is gone.
        let _ = writeln!(
            std::io::stderr(),
            "error: internal error (please report it): {info}"
        );
    }));
    match std::panic::catch_unwind(|| boresight::cli::run(std::env::args_os())) {
        Ok(code) => code,
        Err(_) => ExitCode::from(1),
    }
}
