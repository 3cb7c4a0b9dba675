//! The error of everything flexhex reads and writes, and its exit codes.
//!
//! Bad input (a malformed config or data file, NaN, wrong shapes, singular geometry, a
//! violated precondition) is [`Error::Input`] and exits with status 2; anything else that
//! goes wrong (an IO failure writing output) is [`Error::Runtime`] and exits with 1.

use std::fmt;

/// An error reading or writing a flexhex file (and of the `flexhex` command line, which
/// re-exports it as `CliError`).
#[derive(Debug)]
pub enum Error {
    /// The user's input is wrong: exit status 2.
    Input(String),
    /// The input was fine but the run failed (IO): exit status 1.
    Runtime(String),
}

impl Error {
    /// An input error with a message naming the field and value.
    pub fn input(msg: impl Into<String>) -> Self {
        Error::Input(msg.into())
    }
    /// A runtime (IO) error.
    pub fn runtime(msg: impl Into<String>) -> Self {
        Error::Runtime(msg.into())
    }
    /// The process exit status for this error.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Input(_) => 2,
            Error::Runtime(_) => 1,
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Input(m) | Error::Runtime(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for Error {}

/// Convert any library error into an input error (the library only fails on what the
/// user gave it: data, geometry, preconditions), keeping its message.
pub fn input_err<E: fmt::Display>(context: &str) -> impl FnOnce(E) -> Error + '_ {
    move |e| Error::Input(format!("{context}: {e}"))
}

/// Result alias of flexhex-io (the error defaults to [`Error`]; a second parameter
/// still names another error type, as `std::io::Result` does not but `anyhow` does).
pub type Result<T, E = Error> = std::result::Result<T, E>;
