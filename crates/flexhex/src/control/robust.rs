//! MIMO loop transfer matrices (Chen 2001, eqs. 4.1-4.6), the robust-stability tests
//! (4.24)-(4.27) for the uncertainty sets S1-S4 (eqs. 4.20-4.23), and the numerics of
//! Theorems 4.1-4.3, all on a frequency grid of complex matrices.
//!
//! Each quantity is a `n x n` complex matrix per frequency (`n = 6` for a hexapod; the
//! theorems are stated for any `n`, so the matrices are dynamically sized
//! [`CMatrix`]). Norms are `sigma_max` maximized over the grid: the reported peak is a
//! lower bound of the H-infinity norm, exact up to the grid resolution. An exact
//! H-infinity norm needs the state-space form and Hamiltonian bisection ([`crate::lti`]).
//! The small-gain tests presume nominal internal stability, which a grid cannot show
//! (check the closed-loop poles).
//!
//! ## Theorem 4.3 with a non-scalar weight: what holds
//!
//! Theorem 4.3 / Remark 4.4 claim that among all controllers with the same open-loop
//! characteristic loci `lambda_i(P K)`, the unitary-decoupled one (`P K` normal) minimizes
//! `||W1 T_o||_inf` for any **diagonal** `W1`. Checked numerically (tests in
//! `crates/flexhex/tests/paper_chen2001_thm4_3.rs`, via [`weighted_t_peak`]):
//!
//! * **Scalar `W1 = w(s) I`: true, and every normal loop is optimal.** At each frequency
//!   `sigma_max(w T) >= |w| rho(T) = |w| max_i |t_i|` (the spectral radius bounds every
//!   induced norm), with equality when `T` is normal. So `||w T_o||_inf >= sup |w| max_i |t_i|`
//!   for every loop with the given loci, attained by the unitary decoupling; a non-unitary
//!   `X` in `P K = X L_d X^-1` can only raise it.
//! * **Non-scalar diagonal `W1`: false.** 2x2 with constant `W1 = diag(10, 0.1)` and loci
//!   `l = (2, 1)`, i.e. `t = l/(1+l) = (2/3, 1/2)`:
//!   the normal loop `T = diag(2/3, 1/2)` gives `sigma_max(W1 T) = 6.667`; the other normal
//!   assignment (a permutation similarity, `T'' = diag(1/2, 2/3)`) gives `5.000`; the
//!   non-normal `T' = [[0, 0.05], [-6.667, 7/6]]` (same eigenvalues, `T' = X T X^-1` with
//!   `X = [[0.05, 0.05], [2/3, 1/2]]`) gives `sigma_max(W1 T') = 0.6880`, 9.7x below the
//!   normal `diag(2/3, 1/2)` and 7.3x below the best normal loop. A normal loop need not be
//!   optimal; the minimum over loops with given loci generally is a non-normal one that
//!   spreads the weighted gain evenly over the singular values (down to the bound
//!   `sigma_max(W1 T) >= sqrt|det(W1 T)|`, here 0.577). In 30 random complex 2x2 cases
//!   (`tests/data/control/explore_thm4_3.py`) the non-normal optimum was below the best normal
//!   loop in 27, by up to 12x; among normal loops, the best is always a decoupled
//!   (diagonal) one with the best locus-to-channel assignment. What survives for a
//!   non-scalar `W1`: within loops `X T X^-1` with `X` upper triangular (loci kept in their
//!   channels), `W1 T' = [[w1 t1, w1 c], [0, w2 t2]]` has `sigma_max >= max_i |w_i t_i|`
//!   column by column, so the decoupled loop is optimal in that class only.
//! * The paper puts `W1` on the left in eq. (4.32) but on the right in the S1 test (4.24)
//!   (`||W2 T_o W1||` with `W2 = I`); [`WeightSide`] selects either. For the right side the
//!   same numbers hold with `T'` transposed.

use super::ControlError;
use super::compensator::Compensator;
use crate::Matrix6;
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

/// A dynamically sized complex matrix (one frequency sample of an `n x n` transfer matrix).
pub type CMatrix = DMatrix<Complex64>;

/// The six loop matrices at one frequency (Chen 2001, eqs. 4.1-4.6).
#[derive(Debug, Clone, PartialEq)]
pub struct LoopMatrices {
    /// Input loop `L_i = K P` (eq. 4.1).
    pub l_i: CMatrix,
    /// Output loop `L_o = P K` (eq. 4.2).
    pub l_o: CMatrix,
    /// Input sensitivity `S_i = (I + L_i)^-1` (eq. 4.3).
    pub s_i: CMatrix,
    /// Output sensitivity `S_o = (I + L_o)^-1` (eq. 4.4).
    pub s_o: CMatrix,
    /// Input complementary sensitivity `T_i = I - S_i` (eq. 4.5).
    pub t_i: CMatrix,
    /// Output complementary sensitivity `T_o = I - S_o` (eq. 4.6).
    pub t_o: CMatrix,
}

fn check_square(name: &str, m: &CMatrix, n: usize) -> Result<(), ControlError> {
    if m.nrows() != n || m.ncols() != n {
        return Err(ControlError::Shape {
            what: format!("{name} is {}x{}, expected {n}x{n}", m.nrows(), m.ncols()),
        });
    }
    Ok(())
}

/// Loop matrices of plant `p` and controller `k` at one frequency (eqs. 4.1-4.6).
///
/// # Errors
/// [`ControlError::Shape`] unless both are square of the same size; [`ControlError::Singular`]
/// when `I + L_i` or `I + L_o` is singular (closed loop has a pole on the imaginary axis).
pub fn loop_matrices(p: &CMatrix, k: &CMatrix) -> Result<LoopMatrices, ControlError> {
    let n = p.nrows();
    check_square("P", p, n)?;
    check_square("K", k, n)?;
    let eye = CMatrix::identity(n, n);
    let l_i = k * p;
    let l_o = p * k;
    let s_i = (&eye + &l_i)
        .try_inverse()
        .ok_or_else(|| ControlError::Singular {
            what: "I + L_i".into(),
        })?;
    let s_o = (&eye + &l_o)
        .try_inverse()
        .ok_or_else(|| ControlError::Singular {
            what: "I + L_o".into(),
        })?;
    let t_i = &eye - &s_i;
    let t_o = &eye - &s_o;
    Ok(LoopMatrices {
        l_i,
        l_o,
        s_i,
        s_o,
        t_i,
        t_o,
    })
}

/// Largest singular value of a complex matrix: [`crate::lti::sigma_max`] with its error
/// as a [`ControlError`].
fn sigma_max(m: &CMatrix) -> Result<f64, ControlError> {
    Ok(crate::lti::sigma_max(m)?)
}

/// A frequency weight `W(jw)` (`n x n`).
#[derive(Debug, Clone, PartialEq)]
pub enum Weight {
    /// `W = I`.
    Identity,
    /// `W = w(s) I` (a scalar weight).
    Scalar(Compensator),
    /// `W = diag(w_1(s), ..., w_n(s))`.
    Diagonal(Vec<Compensator>),
    /// Arbitrary samples, one matrix per grid frequency.
    Samples(Vec<CMatrix>),
}

impl Weight {
    /// `W(j omega[k])` as an `n x n` matrix.
    ///
    /// # Errors
    /// [`ControlError::Shape`] when a diagonal weight has other than `n` entries or a sample
    /// is missing or of the wrong size.
    pub fn at(&self, k: usize, omega: f64, n: usize) -> Result<CMatrix, ControlError> {
        match self {
            Weight::Identity => Ok(CMatrix::identity(n, n)),
            Weight::Scalar(w) => Ok(CMatrix::identity(n, n) * w.freq(omega)),
            Weight::Diagonal(ws) => {
                if ws.len() != n {
                    return Err(ControlError::Shape {
                        what: format!("diagonal weight has {} entries, expected {n}", ws.len()),
                    });
                }
                Ok(CMatrix::from_diagonal(&DVector::from_iterator(
                    n,
                    ws.iter().map(|w| w.freq(omega)),
                )))
            }
            Weight::Samples(s) => {
                let m = s.get(k).ok_or_else(|| ControlError::Shape {
                    what: format!("weight has {} samples, needs sample {k}", s.len()),
                })?;
                check_square("weight sample", m, n)?;
                Ok(m.clone())
            }
        }
    }
}

/// Which side of `T_o` a weight multiplies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WeightSide {
    /// `W1 T_o` (Chen 2001 eq. 4.32 as printed).
    Left,
    /// `T_o W1` (eq. 4.24 with `W2 = I`, the S1 small-gain test).
    Right,
}

/// A grid maximum: its value and frequency (rad/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridPeak {
    /// `max_k sigma_max(...)` over the grid.
    pub peak: f64,
    /// The grid frequency of the maximum (rad/s).
    pub omega: f64,
}

impl GridPeak {
    fn new() -> Self {
        Self {
            peak: f64::NEG_INFINITY,
            omega: f64::NAN,
        }
    }
    fn update(&mut self, v: f64, w: f64) {
        if v > self.peak {
            self.peak = v;
            self.omega = w;
        }
    }
}

/// Result of one small-gain test (4.24)-(4.27).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobustTest {
    /// `gamma_min = max_w sigma_max(W2 M W1)`: the test holds for every `gamma >= gamma_min`.
    pub gamma_min: f64,
    /// Frequency of the worst case (rad/s).
    pub worst_omega: f64,
    /// Largest tolerated uncertainty `1/gamma_min`: robustly stable for all
    /// `||Delta||_inf < 1/gamma_min` (given nominal internal stability).
    pub max_uncertainty: f64,
}

impl From<GridPeak> for RobustTest {
    fn from(p: GridPeak) -> Self {
        Self {
            gamma_min: p.peak,
            worst_omega: p.omega,
            max_uncertainty: 1.0 / p.peak,
        }
    }
}

/// The four tests of Chen 2001 (4.24)-(4.27).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobustStability {
    /// S1, output multiplicative (eq. 4.20): `||W2 T_o W1|| <= gamma` (4.24).
    pub s1: RobustTest,
    /// S2, input multiplicative (eq. 4.21): `||W2 T_i W1|| <= gamma` (4.25).
    pub s2: RobustTest,
    /// S3, output inverse multiplicative (eq. 4.22): `||W2 S_o W1|| <= gamma` (4.26).
    pub s3: RobustTest,
    /// S4, input inverse multiplicative (eq. 4.23): `||W2 S_i W1|| <= gamma` (4.27).
    pub s4: RobustTest,
}

fn check_samples(omega: &[f64], what: &str, len: usize) -> Result<(), ControlError> {
    if omega.is_empty() {
        return Err(ControlError::Grid {
            why: "no frequencies".into(),
        });
    }
    if len != omega.len() {
        return Err(ControlError::Grid {
            why: format!("{what} has {len} samples, omega has {}", omega.len()),
        });
    }
    Ok(())
}

/// Robust-stability tests (4.24)-(4.27) for S1-S4 on a grid: `p[k] = P(j omega[k])`,
/// `k_ctrl[k] = K(j omega[k])`, weights `w1`, `w2` (eqs. 4.20-4.23).
///
/// # Errors
/// [`ControlError::Grid`] when sample counts differ from `omega`; errors of
/// [`loop_matrices`], [`Weight::at`], [`crate::lti::sigma_max`].
pub fn robust_stability(
    omega: &[f64],
    p: &[CMatrix],
    k_ctrl: &[CMatrix],
    w1: &Weight,
    w2: &Weight,
) -> Result<RobustStability, ControlError> {
    check_samples(omega, "P", p.len())?;
    check_samples(omega, "K", k_ctrl.len())?;
    let mut peaks = [GridPeak::new(); 4];
    for (idx, ((w, pk), kk)) in omega.iter().zip(p).zip(k_ctrl).enumerate() {
        let n = pk.nrows();
        let lm = loop_matrices(pk, kk)?;
        let a = w1.at(idx, *w, n)?;
        let b = w2.at(idx, *w, n)?;
        for (peak, m) in peaks.iter_mut().zip([&lm.t_o, &lm.t_i, &lm.s_o, &lm.s_i]) {
            peak.update(sigma_max(&(&b * m * &a))?, *w);
        }
    }
    Ok(RobustStability {
        s1: peaks[0].into(),
        s2: peaks[1].into(),
        s3: peaks[2].into(),
        s4: peaks[3].into(),
    })
}

/// How far a decoupled design is from the symmetry of Theorems 4.1/4.2, over a grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DecouplingSymmetry {
    /// `max_w sigma_max(L_i - L_o)` (zero to round-off under the theorem's conditions).
    pub li_minus_lo_max: f64,
    /// `max_w sigma_max(S_i - S_o)`.
    pub si_minus_so_max: f64,
    /// `max_w sigma_max(T_i - T_o)`.
    pub ti_minus_to_max: f64,
    /// `max_w ||offdiag(D1 P D2)||_F / ||D1 P D2||_F`: how diagonal `Lambda(s)` is.
    pub offdiag_d1_p_d2: f64,
    /// `||offdiag(D1 D2)||_F / ||D1 D2||_F`: how diagonal `D = D1 D2` is.
    pub offdiag_d1_d2: f64,
    /// `max_w sigma_max(L_o)`, for scale.
    pub lo_max: f64,
}

fn offdiag_ratio(m: &CMatrix) -> f64 {
    let total = m.norm();
    if total == 0.0 {
        return 0.0;
    }
    let mut off = 0.0;
    for i in 0..m.nrows() {
        for j in 0..m.ncols() {
            if i != j {
                off += m[(i, j)].norm_sqr();
            }
        }
    }
    off.sqrt() / total
}

/// Theorems 4.1/4.2 as numbers: with the decoupled controller `K' = D2 K D1` (eq. 4.15),
/// `K = diag(k_diag[k])`, compute `L_i = K' P` and `L_o = P K'` (eqs. 4.16-4.17) and their
/// sensitivities on the grid. When `D1 P D2` and `D1 D2` are diagonal the differences are
/// round-off (Theorem 4.1, eqs. 4.18-4.19, 4.28-4.29).
///
/// Here `D1` acts on the measurements (the output transform `T_y`) and `D2` on the commands
/// (the input transform `T_u`).
///
/// # Errors
/// [`ControlError::Grid`] for sample counts unlike `omega`, [`ControlError::Shape`] for sizes
/// that disagree; errors of [`loop_matrices`] and [`crate::lti::sigma_max`].
pub fn decoupling_symmetry(
    omega: &[f64],
    p: &[CMatrix],
    d1: &CMatrix,
    d2: &CMatrix,
    k_diag: &[DVector<Complex64>],
) -> Result<DecouplingSymmetry, ControlError> {
    check_samples(omega, "P", p.len())?;
    check_samples(omega, "K diagonal", k_diag.len())?;
    let n = d1.nrows();
    check_square("D1", d1, n)?;
    check_square("D2", d2, n)?;
    let mut out = DecouplingSymmetry {
        li_minus_lo_max: 0.0,
        si_minus_so_max: 0.0,
        ti_minus_to_max: 0.0,
        offdiag_d1_p_d2: 0.0,
        offdiag_d1_d2: offdiag_ratio(&(d1 * d2)),
        lo_max: 0.0,
    };
    for (pk, kd) in p.iter().zip(k_diag) {
        check_square("P", pk, n)?;
        if kd.len() != n {
            return Err(ControlError::Shape {
                what: format!("K diagonal has {} entries, expected {n}", kd.len()),
            });
        }
        let kp = d2 * CMatrix::from_diagonal(kd) * d1;
        let lm = loop_matrices(pk, &kp)?;
        out.li_minus_lo_max = out.li_minus_lo_max.max(sigma_max(&(&lm.l_i - &lm.l_o))?);
        out.si_minus_so_max = out.si_minus_so_max.max(sigma_max(&(&lm.s_i - &lm.s_o))?);
        out.ti_minus_to_max = out.ti_minus_to_max.max(sigma_max(&(&lm.t_i - &lm.t_o))?);
        out.lo_max = out.lo_max.max(sigma_max(&lm.l_o)?);
        out.offdiag_d1_p_d2 = out.offdiag_d1_p_d2.max(offdiag_ratio(&(d1 * pk * d2)));
    }
    Ok(out)
}

/// Theorem 4.3 numerics: `||W1 T_o||` peak over the grid for the loop `P K = X L_d X^-1`
/// with the diagonal loop `L_d(j omega[k]) = diag(l_d[k])` and a constant invertible `X`
/// (all such loops share the characteristic loci `lambda_i = (l_d)_i`). Then
/// `T_o = X diag(l/(1+l)) X^-1` (eq. 4.6). `X` unitary gives the normal loop of
/// Theorem 4.3.
///
/// `side` puts `W1` left (`W1 T_o`, eq. 4.32) or right (`T_o W1`, eq. 4.24 with `W2 = I`).
///
/// # Errors
/// [`ControlError::Singular`] when `X` is singular or some `1 + l = 0`; shape and grid
/// errors as [`robust_stability`].
pub fn weighted_t_peak(
    omega: &[f64],
    l_d: &[DVector<Complex64>],
    x: &CMatrix,
    w1: &Weight,
    side: WeightSide,
) -> Result<GridPeak, ControlError> {
    check_samples(omega, "L_d", l_d.len())?;
    let n = x.nrows();
    check_square("X", x, n)?;
    let xi = x
        .clone()
        .try_inverse()
        .ok_or_else(|| ControlError::Singular {
            what: "similarity X".into(),
        })?;
    let mut peak = GridPeak::new();
    for (k, (w, l)) in omega.iter().zip(l_d).enumerate() {
        if l.len() != n {
            return Err(ControlError::Shape {
                what: format!("L_d has {} entries at omega[{k}], expected {n}", l.len()),
            });
        }
        let mut t = DVector::zeros(n);
        for (ti, li) in t.iter_mut().zip(l.iter()) {
            let d = Complex64::new(1.0, 0.0) + li;
            if d.norm() == 0.0 {
                return Err(ControlError::Singular {
                    what: format!("1 + l (a locus equals -1) at omega[{k}]"),
                });
            }
            *ti = li / d;
        }
        let to = x * CMatrix::from_diagonal(&t) * &xi;
        let a = w1.at(k, *w, n)?;
        let m = match side {
            WeightSide::Left => a * to,
            WeightSide::Right => to * a,
        };
        peak.update(sigma_max(&m)?, *w);
    }
    Ok(peak)
}

/// Frequency response of the joint-space model of Chen 2001 eq. (1.9) from motor forces
/// `f_m` to strut-axis payload motion `p_s`: `P(jw) = (K - w^2 Mp + j w B)^-1` (m/N), one
/// 6x6 complex matrix per frequency (rad/s), as [`CMatrix`].
///
/// # Errors
/// [`ControlError::Singular`] when `K - w^2 Mp + j w B` is singular at a grid frequency.
pub fn joint_space_frf(
    mp: &Matrix6,
    b: &Matrix6,
    k: &Matrix6,
    omega: &[f64],
) -> Result<Vec<CMatrix>, ControlError> {
    omega
        .iter()
        .map(|w| {
            let m = CMatrix::from_fn(6, 6, |i, j| {
                Complex64::new(k[(i, j)] - w * w * mp[(i, j)], w * b[(i, j)])
            });
            m.try_inverse().ok_or_else(|| ControlError::Singular {
                what: format!("K - w^2 Mp + j w B at w = {w} rad/s"),
            })
        })
        .collect()
}

/// One row of [`ch4_table`]: a named controller and its figures.
#[derive(Debug, Clone, PartialEq)]
pub struct Ch4Row {
    /// Name of the decoupler / similarity (`similarity` for the unitary one).
    pub name: String,
    /// `max_w sigma_max(L_i - L_o)` (Theorem 4.1).
    pub li_minus_lo_max: f64,
    /// `max_w sigma_max(T_i - T_o)` (Theorem 4.2, eq. 4.28).
    pub ti_minus_to_max: f64,
    /// `||W1 T_o||` grid peak (eq. 4.32, the quantity Theorem 4.3 minimizes).
    pub hinf_weighted_t_o: f64,
    /// Frequency of that peak (rad/s).
    pub peak_omega: f64,
}

/// A decoupled controller to tabulate: `K' = d2 diag(k_diag) d1` (eq. 4.15).
#[derive(Debug, Clone, PartialEq)]
pub struct Ch4Case {
    /// Name in the table.
    pub name: String,
    /// `D1` (output transform `T_y`, acts on measurements).
    pub d1: CMatrix,
    /// `D2` (input transform `T_u`, acts on commands).
    pub d2: CMatrix,
    /// `K(j omega[k])` diagonal, one vector per grid frequency.
    pub k_diag: Vec<DVector<Complex64>>,
}

/// The Chapter 4 table from `P(jw)` samples: for each decoupled controller the
/// Theorem 4.1/4.2 differences and the Theorem 4.3 weighted norm `||W1 T_o||` (grid peak).
/// For the theorem's comparison give controllers with the same characteristic loci (e.g. the
/// unitary one and `P^-1 X L_d X^-1` via [`weighted_t_peak`]).
///
/// # Errors
/// As [`decoupling_symmetry`] and [`robust_stability`].
pub fn ch4_table(
    omega: &[f64],
    p: &[CMatrix],
    cases: &[Ch4Case],
    w1: &Weight,
) -> Result<Vec<Ch4Row>, ControlError> {
    cases
        .iter()
        .map(|c| {
            let sym = decoupling_symmetry(omega, p, &c.d1, &c.d2, &c.k_diag)?;
            let kk: Vec<CMatrix> = c
                .k_diag
                .iter()
                .map(|kd| &c.d2 * CMatrix::from_diagonal(kd) * &c.d1)
                .collect();
            let rs = robust_stability(omega, p, &kk, w1, &Weight::Identity)?;
            Ok(Ch4Row {
                name: c.name.clone(),
                li_minus_lo_max: sym.li_minus_lo_max,
                ti_minus_to_max: sym.ti_minus_to_max,
                hinf_weighted_t_o: rs.s1.gamma_min,
                peak_omega: rs.s1.worst_omega,
            })
        })
        .collect()
}
