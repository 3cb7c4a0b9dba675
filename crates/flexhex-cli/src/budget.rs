//! Resource budget: every size-driven quantity (samples, experiments, grid points, columns)
//! is checked against an estimate of its size before anything is allocated or written:
//! the memory it needs ([`check_memory`]) or, for a verb that streams its rows, the output
//! it writes ([`check_output`], which also bounds the run time).
//!
//! The limit is [`DEFAULT_MAX_MEMORY`] (4 GiB) unless the global `--max-memory GB` flag sets
//! another. Estimates are `count * bytes_each` in checked arithmetic (an overflow is over
//! budget by definition); a refusal is [`CliError::Input`] (exit 2) naming the flag, the
//! value, the estimate and the limit.

use crate::error::{CliError, CliResult};
use std::sync::OnceLock;

/// The default memory budget of one run (bytes): 4 GiB.
pub const DEFAULT_MAX_MEMORY: u64 = 4 << 30;

static LIMIT: OnceLock<u64> = OnceLock::new();

/// Set the memory budget from `--max-memory` (GB, decimal: 1 GB = 1e9 bytes).
///
/// # Errors
/// [`CliError::Input`] when the value is not positive and finite.
pub fn set_max_memory_gb(gb: f64) -> CliResult<()> {
    if !(gb.is_finite() && gb > 0.0 && gb <= 1e9) {
        return Err(CliError::input(format!(
            "--max-memory {gb}: must be a positive number of GB, at most 1e9"
        )));
    }
    let _ = LIMIT.set((gb * 1e9) as u64);
    Ok(())
}

/// The memory budget in bytes.
pub fn limit() -> u64 {
    LIMIT.get().copied().unwrap_or(DEFAULT_MAX_MEMORY)
}

fn gb(bytes: u64) -> String {
    format!("{:.3} GB", bytes as f64 / 1e9)
}

/// `count * bytes_each` when it is within the budget, else the estimate (`None` on overflow).
fn estimate(count: u64, bytes_each: u64) -> Result<u64, Option<u64>> {
    match count.checked_mul(bytes_each) {
        Some(b) if b <= limit() => Ok(b),
        est => Err(est),
    }
}

fn shown(est: Option<u64>) -> String {
    est.map_or_else(|| "more than 1.8e19 B".to_string(), gb)
}

/// Check that `count` items of `bytes_each` bytes fit the memory budget.
///
/// `flag` names the input (e.g. `--samples`), `what` the unit (e.g. `sample`).
///
/// # Errors
/// [`CliError::Input`] naming the flag, the value, the estimate and the limit.
pub fn check_memory(flag: &str, count: u64, bytes_each: u64, what: &str) -> CliResult<u64> {
    estimate(count, bytes_each).map_err(|est| {
        CliError::input(format!(
            "{flag} {count}: needs an estimated {} ({bytes_each} B per {what}), over the memory limit {} (raise it with --max-memory GB)",
            shown(est),
            gb(limit())
        ))
    })
}

/// Check that the output of a streamed verb, `count` rows of about `bytes_each` bytes, fits
/// the budget: held in constant memory, such a run is bounded by the size it writes (and
/// the time that takes), so the `--max-memory` limit caps that size instead.
///
/// `flag` names the input (e.g. `--samples`), `what` the unit (e.g. `row`).
///
/// # Errors
/// [`CliError::Input`] naming the flag, the value, the estimated output size and the limit.
pub fn check_output(flag: &str, count: u64, bytes_each: u64, what: &str) -> CliResult<u64> {
    estimate(count, bytes_each).map_err(|est| {
        CliError::input(format!(
            "{flag} {count}: would write an estimated {} ({bytes_each} B per {what}), over the output size limit {} (this bounds the output file and the run time; raise it with --max-memory GB)",
            shown(est),
            gb(limit())
        ))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overflowing_estimate_is_refused_and_names_the_flag() {
        let e = check_memory("--samples", u64::MAX, 200, "sample").unwrap_err();
        assert_eq!(e.exit_code(), 2);
        assert!(e.to_string().contains("--samples"));
        assert!(check_memory("--samples", 1000, 200, "sample").is_ok());
        assert!(check_memory("--samples", 1_000_000_000_000, 200, "sample").is_err());
    }

    #[test]
    fn output_cap_names_the_flag_and_says_output_not_memory() {
        let e = check_output("--samples", u64::MAX, 216, "row").unwrap_err();
        assert_eq!(e.exit_code(), 2);
        let m = e.to_string();
        assert!(
            m.contains("--samples") && m.contains("more than 1.8e19 B"),
            "{m}"
        );
        assert!(
            m.contains("output size limit") && !m.contains("memory limit"),
            "{m}"
        );
        assert_eq!(
            check_output("--samples", 1000, 216, "row").ok(),
            Some(216_000)
        );
    }
}
