//! Why the program stops unsuccessfully: a message for stderr and the exit code, shared by
//! the command line and the workbench. Exit codes: 2 unusable input (a bad file, degenerate
//! geometry, bad usage, the workbench without a terminal), 130 a batch run stopped by Ctrl-C,
//! 128 + the signal for a workbench ended by a signal, 1 anything else.

/// A failure with its exit code.
#[derive(Debug)]
pub struct Failure {
    /// Exit code: 2 for unusable input, 1 otherwise.
    pub code: u8,
    /// The message for stderr; empty for a silent failure.
    pub message: String,
}

impl Failure {
    /// Unusable input (exit code 2).
    pub(crate) fn input(message: String) -> Self {
        Failure { code: 2, message }
    }
    /// Anything else (exit code 1).
    pub(crate) fn other(message: String) -> Self {
        Failure { code: 1, message }
    }
}
