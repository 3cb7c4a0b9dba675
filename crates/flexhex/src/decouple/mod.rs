//! Static decoupling of the 6x6 joint-space dynamics into six SISO channels (Chen 2001
//! Chapter 2; Chen & McInroy Sec. III), and coupling metrics of a decoupled plant.
//!
//! A [`Decoupler`] holds two constant matrices: the input transform `T_u` with
//! `f_m = T_u u`, and the output transform `T_y` with `y = T_y * (measured signal)`, the
//! measured signal being `p_s` for the quiet box and `f_b` for the dirty box. The decoupled
//! plant is `T_y G(s) T_u`.
//!
//! | method | `T_u` | `T_y` quiet (`p_s`) | `T_y` dirty (`f_b`) | precondition |
//! | --- | --- | --- | --- | --- |
//! | J^T (eqs. 2.34-2.35) | `J^-T` (`u = J^T f_m`) | `J^-1` | `J^T` | exact only if `Ms, B, K` scaled identities, `^B M_x` diagonal, `J^T J` diagonal (Sec. 2.1) |
//! | J^-1 | `J` (`u = J^-1 f_m`) | `J^-1` | `J^-1` | as J^T |
//! | similarity (2.3-2.13) | `V` (`u = V^T f_m`) | `V^T` | `V^T` | `B`, `K` scaled identities |
//! | congruence (2.15-2.23) | `C^-T` (`u = C^T f_m`) | `C^-1` | `C^T` | `B = alpha K` |
//! | SVD at `w_c` | `V_c` | `U_c^T` | `U_c^T` | none (exact only at `w_c`) |
//!
//! `Mp = V D V^T` (eigenvalues ascending); `C = V D^-1/2 U` with `U` the eigenvectors of
//! `D^-1/2 V^T K V D^-1/2` (we diagonalize the stiffness rather than the damping of eq.
//! (2.15): with `B = alpha K` it is the same `C`, up to the order and signs of `U`'s columns,
//! and it stays valid for `alpha = 0`). Then `C^T Mp C = I`, `C^T K C = Omega`,
//! `C^T B C = Lambda = alpha Omega`. The pointing decoupler ([`pointing`], eqs. 2.25-2.33)
//! has two channels and is a separate type.

use crate::Matrix6;
use crate::lti::FreqResponse;
use crate::model::{CMatrix6, JointSpaceModel, ModelError, Problem, sorted_eigen};
use nalgebra::{Complex, Matrix2, SMatrix};

/// Errors of the decoupling methods.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DecoupleError {
    /// Similarity needs `B` and `K` to be scaled identities.
    #[error(
        "similarity decoupling needs scaled-identity B and K: {matrix} diagonal spread {spread:.3e} (relative, {min:e} to {max:e}) exceeds tolerance {tolerance:e}; use congruence"
    )]
    NotScaledIdentity {
        /// `B` or `K`.
        matrix: &'static str,
        /// Relative spread `(max - min) / mean` of the diagonal.
        spread: f64,
        /// Smallest diagonal entry.
        min: f64,
        /// Largest diagonal entry.
        max: f64,
        /// Tolerance used.
        tolerance: f64,
    },
    /// Congruence and pointing need proportional damping.
    #[error(
        "B != alpha K: the ratios b_i/k_i spread by {spread:.3e} (relative, {min:e} to {max:e} s), tolerance {tolerance:e}"
    )]
    NotProportional {
        /// Relative spread of `b_i / k_i`.
        spread: f64,
        /// Smallest ratio (s).
        min: f64,
        /// Largest ratio (s).
        max: f64,
        /// Tolerance used.
        tolerance: f64,
    },
    /// `B` or `K` is not diagonal.
    #[error("{matrix} is not diagonal (largest off-diagonal entry {value:e})")]
    NotDiagonal {
        /// `B` or `K`.
        matrix: &'static str,
        /// Largest off-diagonal magnitude.
        value: f64,
    },
    /// The method is not defined for this problem.
    #[error("method {method} does not apply to the {problem} problem")]
    Unsupported {
        /// Method name.
        method: &'static str,
        /// Problem name.
        problem: &'static str,
    },
    /// The 2x2 block `C1` of the pointing decoupler is singular.
    #[error("pointing decoupling: C1 is singular (smallest singular value {sigma_min:e})")]
    SingularC1 {
        /// Its smallest singular value.
        sigma_min: f64,
    },
    /// A matrix could not be inverted or decomposed.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The SVD frequency is invalid.
    #[error("SVD decoupling frequency must be positive and finite, got {0} Hz")]
    BadFrequency(f64),
}

/// A decoupling method for the six-channel (quiet or dirty box) problems.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// `u = J^T f_m`, McInroy & Hamann (Chen 2001 eqs. 2.34-2.35).
    JacobianTranspose,
    /// `u = J^-1 f_m`, McInroy & Hamann.
    JacobianInverse,
    /// Simultaneous diagonalization by similarity, `V` (eqs. 2.3-2.13).
    Similarity,
    /// Simultaneous diagonalization by congruence, `C = V D^-1/2 U` (eqs. 2.15-2.23).
    Congruence,
    /// SVD of the real part of `G(j w_c)` at the given frequency (Hz).
    Svd {
        /// Decoupling frequency (Hz).
        freq_hz: f64,
    },
}

impl Method {
    /// The name used on the command line and in JSON.
    pub fn name(&self) -> &'static str {
        match self {
            Method::JacobianTranspose => "jacobian-transpose",
            Method::JacobianInverse => "jacobian-inverse",
            Method::Similarity => "similarity",
            Method::Congruence => "congruence",
            Method::Svd { .. } => "svd",
        }
    }
}

/// Options of the decoupling methods.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DecoupleOptions {
    /// Relative tolerance of the preconditions (scaled identity, `B = alpha K`, diagonal).
    pub tolerance: f64,
}

impl Default for DecoupleOptions {
    fn default() -> Self {
        Self { tolerance: 1e-9 }
    }
}

/// A static decoupler of a six-channel problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Decoupler {
    /// The method.
    pub method: Method,
    /// The problem it was built for (the output transform depends on it).
    pub problem: Problem,
    /// `T_u`: `f_m = T_u u`.
    pub input_transform: Matrix6,
    /// `T_y`: `y = T_y * measured` (`p_s` quiet, `f_b` dirty).
    pub output_transform: Matrix6,
    /// Conditions of the method that the model does not meet (the decoupling is then
    /// approximate), e.g. `J^T J` not diagonal for the Jacobian methods.
    pub warnings: Vec<DecoupleWarning>,
}

/// A condition of a decoupling method that the model does not meet: the decoupling is then
/// approximate. `Display` gives the sentence shown to people.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DecoupleWarning {
    /// `J^T J` is not diagonal (Jacobian methods, Chen 2001 Sec. 2.1).
    JtjNotDiagonal {
        /// Largest off-diagonal entry relative to the largest entry.
        offdiag_rel: f64,
    },
    /// `^B M_x` is not diagonal (Jacobian methods).
    MxNotDiagonal {
        /// Largest off-diagonal entry relative to the largest entry.
        offdiag_rel: f64,
    },
    /// A strut matrix that the method needs to be `c I` is not.
    NotScaledIdentity {
        /// Which matrix (`Ms`, `B`, `K`).
        matrix: &'static str,
    },
}

impl std::fmt::Display for DecoupleWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DecoupleWarning::JtjNotDiagonal { offdiag_rel } => write!(
                f,
                "J^T J is not diagonal (largest off-diagonal {offdiag_rel:.3e} relative): the Jacobian decoupling of Chen 2001 Sec. 2.1 is approximate"
            ),
            DecoupleWarning::MxNotDiagonal { offdiag_rel } => write!(
                f,
                "^B M_x is not diagonal (largest off-diagonal {offdiag_rel:.3e} relative)"
            ),
            DecoupleWarning::NotScaledIdentity { matrix } => {
                write!(f, "{matrix} is not a scaled identity")
            }
        }
    }
}

fn inv(name: &'static str, m: &Matrix6) -> Result<Matrix6, DecoupleError> {
    m.try_inverse()
        .ok_or(DecoupleError::Model(ModelError::NotSpd {
            matrix: name,
            detail: "singular".into(),
        }))
}

fn offdiag_max(m: &Matrix6) -> f64 {
    let mut v: f64 = 0.0;
    for i in 0..6 {
        for j in 0..6 {
            if i != j {
                v = v.max(m[(i, j)].abs());
            }
        }
    }
    v
}

fn spread(vals: &[f64]) -> (f64, f64, f64) {
    let mean = vals.iter().sum::<f64>() / vals.len() as f64;
    let (mn, mx) = vals
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    let s = if mean != 0.0 {
        (mx - mn) / mean.abs()
    } else if mx == mn {
        0.0
    } else {
        f64::INFINITY
    };
    (s, mn, mx)
}

fn check_diagonal(name: &'static str, m: &Matrix6, tol: f64) -> Result<(), DecoupleError> {
    let off = offdiag_max(m);
    if off > tol * m.amax() {
        return Err(DecoupleError::NotDiagonal {
            matrix: name,
            value: off,
        });
    }
    Ok(())
}

/// Check `B = alpha K` (Chen 2001 Sec. 2.2.2) and return `alpha` (s).
///
/// # Errors
/// [`DecoupleError::NotDiagonal`], [`DecoupleError::NotProportional`] with the spread.
pub fn check_proportional(model: &JointSpaceModel, tol: f64) -> Result<f64, DecoupleError> {
    check_diagonal("B", &model.b, tol)?;
    check_diagonal("K", &model.k, tol)?;
    let r: Vec<f64> = (0..6).map(|i| model.b[(i, i)] / model.k[(i, i)]).collect();
    let (s, mn, mx) = spread(&r);
    if !(s <= tol) {
        return Err(DecoupleError::NotProportional {
            spread: s,
            min: mn,
            max: mx,
            tolerance: tol,
        });
    }
    Ok(r.iter().sum::<f64>() / 6.0)
}

fn check_scaled_identity(name: &'static str, m: &Matrix6, tol: f64) -> Result<(), DecoupleError> {
    check_diagonal(name, m, tol)?;
    let d: Vec<f64> = (0..6).map(|i| m[(i, i)]).collect();
    let (s, mn, mx) = spread(&d);
    if !(s <= tol) {
        return Err(DecoupleError::NotScaledIdentity {
            matrix: name,
            spread: s,
            min: mn,
            max: mx,
            tolerance: tol,
        });
    }
    Ok(())
}

/// The congruence transform `C` with `C^T Mp C = I`, `C^T K C = Omega` (diagonal, ascending),
/// for any SPD `mass` and symmetric `stiffness` (Chen 2001 eqs. 2.15-2.17). Returns
/// `(C, Omega diagonal)`.
///
/// # Errors
/// [`ModelError::Eigen`] or a non-SPD mass.
pub fn congruence_transform(
    mass: &Matrix6,
    stiffness: &Matrix6,
) -> Result<(Matrix6, [f64; 6]), DecoupleError> {
    let (d, v) = sorted_eigen("Mp", mass)?;
    if !(d[0] > 0.0) {
        return Err(DecoupleError::Model(ModelError::NotSpd {
            matrix: "Mp",
            detail: format!("smallest eigenvalue {:e}", d[0]),
        }));
    }
    let dm12 = Matrix6::from_diagonal(&nalgebra::Vector6::from_fn(|i, _| 1.0 / d[i].sqrt()));
    let k1 = dm12 * v.transpose() * stiffness * v * dm12;
    let (omega, u) = sorted_eigen("D^-1/2 V^T K V D^-1/2", &k1)?;
    Ok((v * dm12 * u, omega))
}

/// Build a six-channel decoupler for `problem` (quiet or dirty) from `model`.
///
/// # Errors
/// The method's precondition ([`DecoupleError::NotScaledIdentity`],
/// [`DecoupleError::NotProportional`]), [`DecoupleError::Unsupported`] for the pointing
/// problem (use [`pointing`]), or a numerical failure.
pub fn decouple(
    model: &JointSpaceModel,
    method: Method,
    problem: Problem,
    opts: DecoupleOptions,
) -> Result<Decoupler, DecoupleError> {
    if problem == Problem::Pointing {
        return Err(DecoupleError::Unsupported {
            method: method.name(),
            problem: "pointing",
        });
    }
    let tol = opts.tolerance;
    let j = &model.jacobian;
    let mut warnings = Vec::new();
    let (tu, ty) = match method {
        Method::JacobianTranspose | Method::JacobianInverse => {
            let jtj = j.transpose() * j;
            let off = offdiag_max(&jtj) / jtj.amax();
            if off > 1e-9 {
                warnings.push(DecoupleWarning::JtjNotDiagonal { offdiag_rel: off });
            }
            let mxb = &model.mx;
            let off = offdiag_max(mxb) / mxb.amax();
            if off > 1e-9 {
                warnings.push(DecoupleWarning::MxNotDiagonal { offdiag_rel: off });
            }
            for (name, m) in [("Ms", &model.ms), ("B", &model.b), ("K", &model.k)] {
                if check_scaled_identity(name, m, tol).is_err() {
                    warnings.push(DecoupleWarning::NotScaledIdentity { matrix: name });
                }
            }
            let jinv = inv("J", j)?;
            if method == Method::JacobianTranspose {
                let ty = match problem {
                    Problem::Dirty => j.transpose(),
                    _ => jinv,
                };
                (jinv.transpose(), ty)
            } else {
                (*j, jinv)
            }
        }
        Method::Similarity => {
            check_scaled_identity("B", &model.b, tol)?;
            check_scaled_identity("K", &model.k, tol)?;
            let (_, v) = sorted_eigen("Mp", &model.mp)?;
            (v, v.transpose())
        }
        Method::Congruence => {
            check_proportional(model, tol)?;
            let (c, _) = congruence_transform(&model.mp, &model.k)?;
            let ty = match problem {
                Problem::Dirty => c.transpose(),
                _ => inv("C", &c)?,
            };
            (inv("C^T", &c.transpose())?, ty)
        }
        Method::Svd { freq_hz } => {
            if !(freq_hz.is_finite() && freq_hz > 0.0) {
                return Err(DecoupleError::BadFrequency(freq_hz));
            }
            let g = model.frequency_response(problem, &[freq_hz])?;
            let g0 = g[0].map(|z| z.re);
            if !g0.iter().all(|x| x.is_finite()) {
                return Err(DecoupleError::Model(ModelError::NotFinite {
                    quantity: "plant G(jw_c)",
                    detail: format!("at --svd-freq {freq_hz:e} Hz"),
                }));
            }
            // The singular vectors do not depend on the scale of G: bring its largest entry
            // near 1 by an exact power of two when it is far out (tiny entries at a high
            // frequency would otherwise reach subnormals, where the SVD iteration stalls).
            let big = g0.amax();
            let g0 = if big > 0.0 && !(2f64.powi(-100)..=2f64.powi(100)).contains(&big) {
                g0 * 2f64.powi(-(big.log2().round() as i32))
            } else {
                g0
            };
            let svd = g0.svd(true, true);
            let (Some(u), Some(vt)) = (svd.u, svd.v_t) else {
                return Err(DecoupleError::Model(ModelError::Eigen("SVD of G(jw_c)")));
            };
            (vt.transpose(), u.transpose())
        }
    };
    Ok(Decoupler {
        method,
        problem,
        input_transform: tu,
        output_transform: ty,
        warnings,
    })
}

impl Decoupler {
    /// The Jacobian decouplers with unit-consistent Cartesian channels: with
    /// `D = diag(sqrt(diag(J^T J)))` (m for the rotational channels, 1 for the translational
    /// ones on a cubic design), `u' = D^-1 J^T f_m` and `y' = D^-1 J^T f_b` are all forces (N),
    /// so the channel separation no longer depends on the unit of length; the decoupled plant
    /// is `D^-1 (T_y G T_u) D`, a diagonal similarity (same diagonal, same RGA).
    /// Other methods are returned unchanged.
    pub fn cartesian_normalized(&self, jacobian: &Matrix6) -> Decoupler {
        if !matches!(
            self.method,
            Method::JacobianTranspose | Method::JacobianInverse
        ) {
            return self.clone();
        }
        let jtj = jacobian.transpose() * jacobian;
        let d = nalgebra::Vector6::from_fn(|i, _| jtj[(i, i)].max(f64::MIN_POSITIVE).sqrt());
        let dm = Matrix6::from_diagonal(&d);
        let dinv = Matrix6::from_diagonal(&d.map(|x| 1.0 / x));
        let mut out = self.clone();
        out.input_transform = self.input_transform * dm;
        out.output_transform = dinv * self.output_transform;
        out
    }

    /// The decoupled plant `T_y G(j w) T_u` (6 x 6) at each frequency of `freq_hz` (Hz).
    ///
    /// # Errors
    /// As [`JointSpaceModel::frequency_response`].
    pub fn decoupled_response(
        &self,
        model: &JointSpaceModel,
        freq_hz: &[f64],
    ) -> Result<FreqResponse, DecoupleError> {
        let g = model.frequency_response(self.problem, freq_hz)?;
        Ok(FreqResponse::new(
            freq_hz.to_vec(),
            self.apply(&g).iter().map(dynamic).collect(),
        ))
    }

    /// Apply the transforms to plant samples `G(j w)`: `T_y G T_u` for each.
    pub fn apply(&self, g: &[CMatrix6]) -> Vec<CMatrix6> {
        let tu = self.input_transform.map(|x| Complex::new(x, 0.0));
        let ty = self.output_transform.map(|x| Complex::new(x, 0.0));
        g.iter().map(|gi| ty * gi * tu).collect()
    }
}

/// The pointing decoupler (two channels `theta_x`, `theta_y`).
#[derive(Debug, Clone, PartialEq)]
pub struct PointingDecoupler {
    /// `f_m = T_u u` (6x2).
    pub input_transform: SMatrix<f64, 6, 2>,
    /// `y = T_y chi_a` with `chi_a = [theta_x, theta_y]` (2x2).
    pub output_transform: Matrix2<f64>,
    /// Which two modes (0-based, ascending frequency) the channels follow (new method only).
    pub modes: Option<[usize; 2]>,
}

/// The pointing decoupler of McInroy et al. (Chen 2001 eq. 2.24): the first two columns of
/// `J` as input transform, `chi_a` measured directly.
///
/// # Errors
/// None in practice; the signature matches [`pointing`].
pub fn pointing_jacobian(model: &JointSpaceModel) -> Result<PointingDecoupler, DecoupleError> {
    Ok(PointingDecoupler {
        input_transform: model.jacobian.fixed_view::<6, 2>(0, 0).into_owned(),
        output_transform: Matrix2::identity(),
        modes: None,
    })
}

/// The new pointing decoupler of Chen 2001 eqs. (2.25)-(2.33): with `J^T Mp J = C C^T`,
/// `J^T K J = C Omega C^T` (congruence of the Cartesian matrices), `chi_a = C1 y` and
/// `f_m = J^-T C [I_2; 0] u`, the plant from `u` to `y` is `diag(d_1, d_2)`.
///
/// The dissertation does not say which two modes to use; we take the pair whose 2x2 block
/// `C1` (the `theta_x, theta_y` rows of `C^-T`'s columns) is best conditioned, i.e. the two
/// modes that move the pointing axes most independently, and report it.
///
/// # Errors
/// [`DecoupleError::NotProportional`] unless `B = alpha K`; [`DecoupleError::SingularC1`].
pub fn pointing(
    model: &JointSpaceModel,
    opts: DecoupleOptions,
) -> Result<PointingDecoupler, DecoupleError> {
    check_proportional(model, opts.tolerance)?;
    let j = &model.jacobian;
    let gm = j.transpose() * model.mp * j;
    let gk = j.transpose() * model.k * j;
    // ct^T gm ct = I, ct^T gk ct = Omega; the paper's C is ct^-T, so C^-T = ct and
    // [C1 C2] = first two rows of ct.
    let (ct, _) = congruence_transform(
        &((gm + gm.transpose()) * 0.5),
        &((gk + gk.transpose()) * 0.5),
    )?;
    let mut best = (0, 1, -1.0);
    for a in 0..6 {
        for b in (a + 1)..6 {
            let c1 = Matrix2::new(ct[(0, a)], ct[(0, b)], ct[(1, a)], ct[(1, b)]);
            let sv = c1.singular_values();
            let score = sv.min() / sv.max().max(f64::MIN_POSITIVE);
            if score > best.2 {
                best = (a, b, score);
            }
        }
    }
    let (a, b, _) = best;
    let c1 = Matrix2::new(ct[(0, a)], ct[(0, b)], ct[(1, a)], ct[(1, b)]);
    let sigma_min = c1.singular_values().min();
    let c1inv = c1
        .try_inverse()
        .ok_or(DecoupleError::SingularC1 { sigma_min })?;
    if !(sigma_min > 1e-12 * ct.amax()) {
        return Err(DecoupleError::SingularC1 { sigma_min });
    }
    let c = inv("C^T", &ct.transpose())?;
    let tfull = inv("J^T", &j.transpose())? * c;
    let mut tu = SMatrix::<f64, 6, 2>::zeros();
    tu.set_column(0, &tfull.column(a));
    tu.set_column(1, &tfull.column(b));
    Ok(PointingDecoupler {
        input_transform: tu,
        output_transform: c1inv,
        modes: Some([a, b]),
    })
}

impl PointingDecoupler {
    /// The decoupled 2x2 pointing plant `T_y S J^-1 (Mp s^2 + B s + K)^-1 T_u` at each
    /// frequency of `freq_hz` (Hz) (Chen 2001 eq. 2.33).
    ///
    /// # Errors
    /// As [`JointSpaceModel::frequency_response`].
    pub fn decoupled_response(
        &self,
        model: &JointSpaceModel,
        freq_hz: &[f64],
    ) -> Result<FreqResponse, DecoupleError> {
        let g = model.frequency_response(Problem::Pointing, freq_hz)?;
        let tu = self.input_transform.map(|x| Complex::new(x, 0.0));
        let ty = self.output_transform.map(|x| Complex::new(x, 0.0));
        Ok(FreqResponse::new(
            freq_hz.to_vec(),
            g.iter()
                .map(|gi| {
                    let chi_a = gi.fixed_view::<2, 6>(0, 0) * tu;
                    dynamic(&(ty * chi_a))
                })
                .collect(),
        ))
    }
}

/// Coupling metrics of a decoupled plant over a frequency grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Coupling {
    /// Channel separation (dB) `20 log10(|G_ii| / max_{j != i} |G_ji|)`, per channel `i`
    /// (column: input i to all outputs) and frequency: `[channel][frequency]`.
    pub separation_db: Vec<Vec<f64>>,
    /// Gershgorin column ratio `sum_{j != i} |G_ji| / |G_ii|` per channel and frequency (< 1:
    /// column diagonally dominant).
    pub gershgorin_ratio: Vec<Vec<f64>>,
    /// RGA number `sum_ij |Lambda - I|_ij` with `Lambda = G o (G^-1)^T`, per frequency (0 for
    /// a diagonal plant; independent of input and output scaling, unlike the separation).
    pub rga_number: Vec<f64>,
}

impl Coupling {
    /// Mean separation (dB) of each channel over the grid.
    pub fn mean_separation_db(&self) -> Vec<f64> {
        self.separation_db
            .iter()
            .map(|s| s.iter().sum::<f64>() / s.len().max(1) as f64)
            .collect()
    }
    /// Mean RGA number over the grid.
    pub fn mean_rga_number(&self) -> f64 {
        self.rga_number.iter().sum::<f64>() / self.rga_number.len().max(1) as f64
    }
}

/// Coupling metrics of a square plant response `g` (n x n at each frequency, any n): the
/// decoupled plant of [`Decoupler::decoupled_response`] or an H1 estimate (`crate::frf`).
pub fn coupling(g: &FreqResponse) -> Coupling {
    let g = &g.h;
    let n = g.first().map(|m| m.nrows()).unwrap_or(0);
    let mut sep = vec![Vec::with_capacity(g.len()); n];
    let mut gersh = vec![Vec::with_capacity(g.len()); n];
    let mut rga = Vec::with_capacity(g.len());
    for m in g {
        for i in 0..n {
            let d = m[(i, i)].norm();
            let mut mx: f64 = 0.0;
            let mut sum = 0.0;
            for j in 0..n {
                if j != i {
                    let v = m[(j, i)].norm();
                    mx = mx.max(v);
                    sum += v;
                }
            }
            sep[i].push(20.0 * (d / mx).log10());
            gersh[i].push(sum / d);
        }
        rga.push(match m.clone().try_inverse() {
            Some(minv) => {
                let mut s = 0.0;
                for i in 0..n {
                    for j in 0..n {
                        let l = m[(i, j)] * minv[(j, i)];
                        let target = if i == j { 1.0 } else { 0.0 };
                        s += (l - Complex::new(target, 0.0)).norm();
                    }
                }
                s
            }
            None => f64::INFINITY,
        });
    }
    Coupling {
        separation_db: sep,
        gershgorin_ratio: gersh,
        rga_number: rga,
    }
}

/// A fixed-size complex matrix as a dynamic one (same entries).
fn dynamic<const R: usize, const C: usize>(
    m: &SMatrix<Complex<f64>, R, C>,
) -> nalgebra::DMatrix<Complex<f64>> {
    nalgebra::DMatrix::from_iterator(R, C, m.iter().copied())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference;

    fn uw() -> JointSpaceModel {
        JointSpaceModel::new(&reference::uw()).unwrap()
    }

    #[test]
    fn similarity_rejects_unequal_struts() {
        let mut hex = reference::uw();
        hex.struts[2].stiffness *= 1.1;
        hex.struts[2].damping *= 1.1;
        let m = JointSpaceModel::new(&hex).unwrap();
        let e = decouple(
            &m,
            Method::Similarity,
            Problem::Dirty,
            DecoupleOptions::default(),
        )
        .unwrap_err();
        assert!(
            e.to_string().starts_with(
                "similarity decoupling needs scaled-identity B and K: B diagonal spread"
            ),
            "{e}"
        );
        // Congruence still works: B = alpha K holds.
        decouple(
            &m,
            Method::Congruence,
            Problem::Dirty,
            DecoupleOptions::default(),
        )
        .unwrap();
    }

    #[test]
    fn congruence_rejects_non_proportional_damping() {
        let mut hex = reference::uw();
        hex.struts[0].damping *= 2.0;
        let m = JointSpaceModel::new(&hex).unwrap();
        let e = decouple(
            &m,
            Method::Congruence,
            Problem::Quiet,
            DecoupleOptions::default(),
        )
        .unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.starts_with("B != alpha K: the ratios b_i/k_i spread by"),
            "{msg}"
        );
        assert!(msg.contains("3.2e-4 to 6.4e-4 s"), "{msg}");
        let e = pointing(&m, DecoupleOptions::default()).unwrap_err();
        assert!(matches!(e, DecoupleError::NotProportional { .. }));
    }

    #[test]
    fn pointing_problem_needs_pointing_decoupler() {
        let e = decouple(
            &uw(),
            Method::Similarity,
            Problem::Pointing,
            DecoupleOptions::default(),
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "method similarity does not apply to the pointing problem"
        );
    }

    #[test]
    fn svd_frequency_checked() {
        let e = decouple(
            &uw(),
            Method::Svd { freq_hz: -1.0 },
            Problem::Dirty,
            DecoupleOptions::default(),
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "SVD decoupling frequency must be positive and finite, got -1 Hz"
        );
    }

    #[test]
    fn pointing_decoupler_is_diagonal() {
        let m = uw();
        let p = pointing(&m, DecoupleOptions::default()).unwrap();
        let g = p
            .decoupled_response(&m, &crate::lti::log_grid_hz(1.0, 20.0, 30).unwrap())
            .unwrap();
        for gi in &g.h {
            let off = gi[(0, 1)].norm().max(gi[(1, 0)].norm());
            let dia = gi[(0, 0)].norm().min(gi[(1, 1)].norm());
            assert!(off < 1e-9 * dia, "{off} vs {dia}");
        }
    }

    #[test]
    fn jacobian_methods_warn_off_centre() {
        let d = decouple(
            &uw(),
            Method::JacobianTranspose,
            Problem::Dirty,
            DecoupleOptions::default(),
        )
        .unwrap();
        assert!(
            d.warnings
                .iter()
                .any(|w| w.to_string().starts_with("J^T J is not diagonal"))
        );
        let m = JointSpaceModel::new(&reference::cubic()).unwrap();
        let d = decouple(
            &m,
            Method::JacobianTranspose,
            Problem::Dirty,
            DecoupleOptions::default(),
        )
        .unwrap();
        assert!(d.warnings.is_empty(), "{:?}", d.warnings);
    }
}
