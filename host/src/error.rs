//! Errors of the command line: bad input (exit code 2) or internal failure (exit code 1).

use std::fmt;

/// A failure the CLI reports on stderr before exiting.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum CliError {
    /// The user's input is wrong: names the file (or line) and field. Exit code 2.
    Input(String),
    /// fixel itself failed (numerical failure, I/O on output). Exit code 1.
    Internal(String),
}

impl CliError {
    /// The process exit code for this error.
    pub fn exit_code(&self) -> i32 {
        match self {
            CliError::Input(_) => 2,
            CliError::Internal(_) => 1,
        }
    }
    /// Prefixes the message with a location (file, line).
    pub fn at(self, place: &str) -> Self {
        match self {
            CliError::Input(m) => CliError::Input(format!("{place}: {m}")),
            CliError::Internal(m) => CliError::Internal(format!("{place}: {m}")),
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::Input(m) => write!(f, "bad input: {m}"),
            CliError::Internal(m) => write!(f, "internal error: {m}"),
        }
    }
}

impl std::error::Error for CliError {}

/// Shorthand for an input error.
pub fn input_err(msg: impl Into<String>) -> CliError {
    CliError::Input(msg.into())
}
