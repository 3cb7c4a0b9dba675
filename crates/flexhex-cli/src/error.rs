//! The command line's error type and exit codes: the error of `flexhex-io` (everything the
//! CLI reads and writes), under the names the verbs use.
//!
//! Bad input is [`CliError::Input`] and exits with status 2; a run that fails for another
//! reason (IO writing output) is [`CliError::Runtime`] and exits with 1.

pub use flexhex_io::error::{Error as CliError, Result as CliResult, input_err};

/// Write one line to standard error, ignoring a closed or broken stderr: a message that
/// cannot be shown must not turn the run's exit status (2 for bad input, 0 for a complete
/// result) into a SIGPIPE death (141).
pub fn eprint_line(line: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "{line}");
}
