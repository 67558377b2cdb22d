//! The one place where errors become exit codes.

use std::process::ExitCode;

/// Everything a `probesim` command can fail with.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Bad input from the user: bad arguments, unreachable target, invalid scene (exit 2).
    #[error("{0}")]
    Usage(String),
    /// Bad input located in a file: printed as is, `FILE:LINE:COL: message` (exit 2), so editors
    /// and CI log parsers can jump to it.
    #[error("{0}")]
    Located(String),
    /// The simulation failed while running (diverged, I/O on outputs) (exit 1).
    #[error("{0}")]
    Runtime(String),
}

impl CliError {
    /// The process exit code for this error.
    pub fn exit_code(&self) -> ExitCode {
        match self {
            CliError::Usage(_) | CliError::Located(_) => ExitCode::from(2),
            CliError::Runtime(_) => ExitCode::from(1),
        }
    }
}

impl From<std::io::Error> for CliError {
    fn from(e: std::io::Error) -> Self {
        CliError::Runtime(e.to_string())
    }
}
