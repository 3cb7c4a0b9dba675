//! Time-domain simulation of discrete systems (`lsim`) without per-sample allocation, and of
//! continuous systems through their zero-order-hold discretization.
//!
//! Each step is one product of the stacked matrix `M = [[A, B], [C, D]]`
//! ((n + p) x (n + m)) with `[x[k]; u[k]]`, giving `[x[k+1]; y[k]]`. `M` is stored by
//! columns; when `n + p <= 24` the columns are padded to a compile-time length (4, 8, ..., 24)
//! so the inner loop is fully unrolled and vectorized (the fast path covers `n <= 12` with
//! up to 12 outputs); otherwise a dense loop over preallocated buffers runs.

use super::{Continuous, Discrete, LtiError, StateSpace};

/// A discrete-time simulator holding the state and all buffers: [`Self::step`] allocates
/// nothing and cannot fail.
#[derive(Debug, Clone)]
pub struct DiscreteSimulator {
    n: usize,
    m: usize,
    p: usize,
    rows: usize,
    /// Columns of `M`, each padded to `rows` entries.
    cols: Vec<f64>,
    x: Vec<f64>,
    acc: Vec<f64>,
}

macro_rules! fixed_step {
    ($R:literal, $cols:expr, $x:expr, $u:expr, $y:expr, $n:expr, $p:expr) => {{
        let mut acc = [0.0f64; $R];
        let (xcols, ucols) = $cols.split_at($n * $R);
        for (col, &xj) in xcols.chunks_exact($R).zip($x.iter()) {
            if let Ok(col) = <&[f64; $R]>::try_from(col) {
                for i in 0..$R {
                    acc[i] += col[i] * xj;
                }
            }
        }
        for (col, &uj) in ucols.chunks_exact($R).zip($u.iter()) {
            if let Ok(col) = <&[f64; $R]>::try_from(col) {
                for i in 0..$R {
                    acc[i] += col[i] * uj;
                }
            }
        }
        $x.copy_from_slice(&acc[..$n]);
        $y.copy_from_slice(&acc[$n..$n + $p]);
    }};
}

impl DiscreteSimulator {
    /// A simulator of `sys` starting from `x = 0`.
    pub fn new(sys: &StateSpace<Discrete>) -> Self {
        let (n, m, p) = (sys.nstates(), sys.ninputs(), sys.noutputs());
        let need = n + p;
        let rows = if need <= 24 {
            need.div_ceil(4).max(1) * 4
        } else {
            need
        };
        let mut cols = vec![0.0; rows * (n + m)];
        for j in 0..n + m {
            for i in 0..need {
                let v = match (i < n, j < n) {
                    (true, true) => sys.a[(i, j)],
                    (true, false) => sys.b[(i, j - n)],
                    (false, true) => sys.c[(i - n, j)],
                    (false, false) => sys.d[(i - n, j - n)],
                };
                cols[j * rows + i] = v;
            }
        }
        Self {
            n,
            m,
            p,
            rows,
            cols,
            x: vec![0.0; n],
            acc: vec![0.0; rows],
        }
    }

    /// The current state `x[k]`.
    pub fn state(&self) -> &[f64] {
        &self.x
    }

    /// Set the state.
    ///
    /// # Errors
    /// [`LtiError::Shape`] when `x0.len() != n`.
    pub fn set_state(&mut self, x0: &[f64]) -> Result<(), LtiError> {
        if x0.len() != self.n {
            return Err(LtiError::Shape {
                what: format!(
                    "initial state has {} entries, system has {} states",
                    x0.len(),
                    self.n
                ),
            });
        }
        self.x.copy_from_slice(x0);
        Ok(())
    }

    /// Reset the state to zero.
    pub fn reset(&mut self) {
        self.x.fill(0.0);
    }

    /// One step: `y = C x + D u`, then `x <- A x + B u`. Extra entries of `u` are ignored,
    /// missing ones read as 0; `y` receives `min(p, y.len())` outputs.
    pub fn step(&mut self, u: &[f64], y: &mut [f64]) {
        let (n, m, p) = (self.n, self.m, self.p);
        let u = &u[..m.min(u.len())];
        if u.len() == m && y.len() >= p {
            let y = &mut y[..p];
            match self.rows {
                4 => fixed_step!(4, self.cols, self.x, u, y, n, p),
                8 => fixed_step!(8, self.cols, self.x, u, y, n, p),
                12 => fixed_step!(12, self.cols, self.x, u, y, n, p),
                16 => fixed_step!(16, self.cols, self.x, u, y, n, p),
                20 => fixed_step!(20, self.cols, self.x, u, y, n, p),
                24 => fixed_step!(24, self.cols, self.x, u, y, n, p),
                _ => self.dense_step(u, y),
            }
        } else {
            self.dense_step(u, y);
        }
    }

    fn dense_step(&mut self, u: &[f64], y: &mut [f64]) {
        let rows = self.rows;
        self.acc.fill(0.0);
        for (j, col) in self.cols.chunks_exact(rows).enumerate() {
            let zj = if j < self.n {
                self.x[j]
            } else {
                u.get(j - self.n).copied().unwrap_or(0.0)
            };
            for (a, &c) in self.acc.iter_mut().zip(col) {
                *a += c * zj;
            }
        }
        self.x.copy_from_slice(&self.acc[..self.n]);
        for (yo, &a) in y.iter_mut().zip(&self.acc[self.n..self.n + self.p]) {
            *yo = a;
        }
    }

    /// Simulate over an input sequence `u` (row-major, `nsteps x m`: sample `k` is
    /// `u[k m .. (k+1) m]`), writing the outputs row-major into `y` (`nsteps x p`).
    /// Continues from the current state.
    ///
    /// # Errors
    /// [`LtiError::Shape`] when `u.len()` is not a multiple of `m` or `y` has the wrong length.
    pub fn run(&mut self, u: &[f64], y: &mut [f64]) -> Result<(), LtiError> {
        let (m, p) = (self.m, self.p);
        let nsteps = u.len().checked_div(m).unwrap_or(y.len() / p.max(1));
        if u.len() != nsteps * m || y.len() != nsteps * p {
            return Err(LtiError::Shape {
                what: format!(
                    "lsim: u has {} values ({} inputs), y has {} ({} outputs): must be nsteps x m and nsteps x p",
                    u.len(),
                    m,
                    y.len(),
                    p
                ),
            });
        }
        if m == 0 {
            for yk in y.chunks_exact_mut(p.max(1)) {
                self.step(&[], yk);
            }
            return Ok(());
        }
        if p == 0 {
            for uk in u.chunks_exact(m) {
                self.step(uk, &mut []);
            }
            return Ok(());
        }
        for (uk, yk) in u.chunks_exact(m).zip(y.chunks_exact_mut(p)) {
            self.step(uk, yk);
        }
        Ok(())
    }
}

/// Result of [`StateSpace::lsim`].
#[derive(Debug, Clone, PartialEq)]
pub struct LsimResult {
    /// Outputs, row-major `nsteps x p`.
    pub y: Vec<f64>,
    /// Final state `x[nsteps]`.
    pub x_final: Vec<f64>,
    /// Number of outputs p.
    pub noutputs: usize,
}

impl StateSpace<Discrete> {
    /// Simulate `x[k+1] = A x[k] + B u[k]`, `y[k] = C x[k] + D u[k]` from `x[0] = x0`
    /// (zero if `None`) over `u` (row-major `nsteps x m`), as `scipy.signal.dlsim`.
    ///
    /// # Errors
    /// [`LtiError::Shape`] for a wrong `u` or `x0` length.
    pub fn lsim(&self, u: &[f64], x0: Option<&[f64]>) -> Result<LsimResult, LtiError> {
        let m = self.ninputs();
        if m == 0 || !u.len().is_multiple_of(m) {
            return Err(LtiError::Shape {
                what: format!(
                    "lsim: u has {} values, not a multiple of {m} inputs",
                    u.len()
                ),
            });
        }
        let mut sim = DiscreteSimulator::new(self);
        if let Some(x0) = x0 {
            sim.set_state(x0)?;
        }
        let mut y = vec![0.0; u.len() / m * self.noutputs()];
        sim.run(u, &mut y)?;
        Ok(LsimResult {
            y,
            x_final: sim.x.clone(),
            noutputs: self.noutputs(),
        })
    }
}

impl StateSpace<Continuous> {
    /// Simulate the continuous system with the input held constant over each sample period
    /// `dt` (s): exact at the samples for piecewise-constant input ([`Self::c2d_zoh`] then
    /// the discrete `lsim`).
    ///
    /// # Errors
    /// As [`Self::c2d_zoh`] and [`StateSpace::<Discrete>::lsim`].
    pub fn lsim_zoh(&self, u: &[f64], dt: f64, x0: Option<&[f64]>) -> Result<LsimResult, LtiError> {
        self.c2d_zoh(dt)?.lsim(u, x0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    fn sys(n: usize, m: usize, p: usize) -> StateSpace<Discrete> {
        let a = DMatrix::from_fn(n, n, |i, j| {
            if i == j {
                0.5
            } else {
                0.01 * ((i + 2 * j) % 5) as f64
            }
        });
        let b = DMatrix::from_fn(n, m, |i, j| ((i + j) % 3) as f64 - 1.0);
        let c = DMatrix::from_fn(p, n, |i, j| ((i * j) % 4) as f64 * 0.25);
        let d = DMatrix::from_fn(p, m, |i, j| (i + j) as f64 * 0.1);
        StateSpace::<Discrete>::new(a, b, c, d, 0.001).unwrap()
    }

    fn naive(s: &StateSpace<Discrete>, u: &[f64]) -> Vec<f64> {
        let m = s.ninputs();
        let mut x = nalgebra::DVector::zeros(s.nstates());
        let mut out = Vec::new();
        for uk in u.chunks(m) {
            let uk = nalgebra::DVector::from_column_slice(uk);
            let y = &s.c * &x + &s.d * &uk;
            out.extend(y.iter());
            x = &s.a * &x + &s.b * &uk;
        }
        out
    }

    #[test]
    fn fast_and_dense_paths_match_naive() {
        for &(n, m, p) in &[(12, 6, 6), (3, 2, 1), (20, 3, 9), (1, 1, 1)] {
            let s = sys(n, m, p);
            let u: Vec<f64> = (0..50 * m)
                .map(|k| ((k * 7919) % 13) as f64 - 6.0)
                .collect();
            let got = s.lsim(&u, None).unwrap().y;
            let want = naive(&s, &u);
            for (g, w) in got.iter().zip(&want) {
                assert!(
                    (g - w).abs() < 1e-12 * (1.0 + w.abs()),
                    "{n} {m} {p}: {g} vs {w}"
                );
            }
        }
    }
}
