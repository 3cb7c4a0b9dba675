//! The command line's error type and exit codes.
//!
//! Bad input (a malformed config or data file, NaN, wrong shapes, singular geometry, a
//! violated precondition) is [`CliError::Input`] and exits with status 2; anything else that
//! goes wrong (an IO failure writing output) is [`CliError::Runtime`] and exits with 1.

use std::fmt;

/// An error of the `flexhex` command line.
#[derive(Debug)]
pub enum CliError {
    /// The user's input is wrong: exit status 2.
    Input(String),
    /// The input was fine but the run failed (IO): exit status 1.
    Runtime(String),
}

impl CliError {
    /// An input error with a message naming the field and value.
    pub fn input(msg: impl Into<String>) -> Self {
        CliError::Input(msg.into())
    }
    /// A runtime (IO) error.
    pub fn runtime(msg: impl Into<String>) -> Self {
        CliError::Runtime(msg.into())
    }
    /// The process exit status for this error.
    pub fn exit_code(&self) -> i32 {
        match self {
            CliError::Input(_) => 2,
            CliError::Runtime(_) => 1,
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::Input(m) | CliError::Runtime(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for CliError {}

/// Convert any library error into an input error (the library only fails on what the
/// user gave it: data, geometry, preconditions), keeping its message.
pub fn input_err<E: fmt::Display>(context: &str) -> impl FnOnce(E) -> CliError + '_ {
    move |e| CliError::Input(format!("{context}: {e}"))
}

/// Result alias for the command line.
pub type CliResult<T> = Result<T, CliError>;
