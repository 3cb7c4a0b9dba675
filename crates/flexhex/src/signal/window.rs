//! Spectral-analysis windows.

use std::f64::consts::PI;

/// The periodic ("DFT-even") Hann window of length `n`:
/// `w[k] = 0.5 - 0.5 cos(2 pi k / n)`, `k = 0..n`, as `scipy.signal.get_window('hann', n)`
/// (the default window of `scipy.signal.welch` / `csd`). Empty for `n = 0`, `[1]` for `n = 1`.
pub fn hann(n: usize) -> Vec<f64> {
    if n == 1 {
        return vec![1.0];
    }
    (0..n)
        .map(|k| 0.5 - 0.5 * (2.0 * PI * k as f64 / n as f64).cos())
        .collect()
}

/// The symmetric Hann window of length `n` (`w[0] = w[n-1] = 0`), as
/// `scipy.signal.windows.hann(n, sym=True)`, for filter design and tapering.
pub fn hann_symmetric(n: usize) -> Vec<f64> {
    if n <= 1 {
        return vec![1.0; n];
    }
    let m = (n - 1) as f64;
    (0..n)
        .map(|k| 0.5 - 0.5 * (2.0 * PI * k as f64 / m).cos())
        .collect()
}
