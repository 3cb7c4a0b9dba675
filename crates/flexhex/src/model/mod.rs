//! The joint-space model of a flexure-jointed hexapod (Chen 2001 Sec. 1.2; Chen & McInroy
//! Sec. II): `Mp`, `Mq`, `Ms`, `B`, `K`, natural modes, Cartesian stiffness, and the LTI
//! models (quiet box, dirty box, pointing) as state space and frequency responses.
//!
//! With `J` and `^B_P R` constant (small workspace) and gravity absorbed by the springs:
//!
//! ```text
//! f_b = f_m - K (p_s - q_s) - B (p_s' - q_s')                         (1.6)
//! Mp p_s'' + B p_s' + K p_s = f_m + Mq q_s'' + B q_s' + K q_s + J^-T F_e   (1.9)
//! Mp = J^-T  ^B M_x  J^-1 + Ms                                        (1.10)
//! Mq = J^-T  ^B M_x  J^-1 - J^-T  ^B M_x  J_c J_B^-1                  (1.11)
//! ```
//!
//! with `^B M_x = diag(R I_c R^T, m I)` in `[angular; linear]` order (our `chi` order; the
//! papers' block order differs but the product is the same). The base frame is taken
//! aligned with {U} (`^U_B R = I`).
//!
//! **`Mq` vanishes for a rigid base.** With `J_B` and `J_c` computed exactly from the
//! geometry ([`crate::kinematics::base_jacobian`], [`crate::kinematics::base_to_com_jacobian`]),
//! `J J_c = J_B` (a payload locked to the base moves with it), so `J_c J_B^-1 = J^-1` and
//! `Mq = 0`: base accelerations reach the payload only through the struts' springs and
//! dampers, as for a mass on a spring in absolute coordinates. We compute `Mq` by eq. (1.11)
//! anyway and keep it in every model.
//!
//! **State-space form.** The state is the strut extension and its rate, `x = [l; l']` with
//! `l = p_s - q_s` (12 states). Inputs `[f_m; q_s''; F_e]` (18: motor forces N, base
//! accelerations along the struts m/s^2, payload wrench `[torque; force]` at the centre of mass),
//! outputs `[l; p_s''; f_b; chi]` (24: strut extension m, strut-axis payload accelerations
//! m/s^2, base forces N, payload Cartesian motion relative to the base `chi = J^-1 l`). From
//! (1.9): `Mp l'' + B l' + K l = f_m + (Mq - Mp) q_s'' + J^-T F_e`. The base input is an
//! acceleration, not the displacement `q_s` of eq. (1.9), because the payload acceleration's
//! response to a base displacement is improper when `B != 0`; the transmissibility
//! `p_s / q_s = p_s'' / q_s''` is the same ratio.
//!
//! **Flexure joint stiffness.** Real flexure joints resist rotation ([`FlexureJoints`]); as in
//! Dehaeze's flexible-joint study of the nano-hexapod (Dehaeze, PhD thesis, 2023, "flexible
//! joints" chapter: the joints' bending stiffness acts as a stiffness in parallel with the
//! struts, which limits the damping integral force feedback can add), this adds a Cartesian
//! stiffness `K_j` ([`joint_cartesian_stiffness`], derivation there) in parallel with
//! `J^T K J`. In joint space it is the full symmetric `K_jl = J^-T K_j J^-1`
//! ([`JointSpaceModel::k_joint`]), so (1.9) becomes `Mp l'' + B l' + (K + K_jl) l = ...`,
//! while the strut force sensor still reads the axial force `f_b = f_m - K l - B l'` (1.6):
//! the joint torques do not pass through it. With ideal joints `K_jl = 0` and every result is
//! the one of Chen 2001.

pub mod scene;

use crate::Matrix6;
use crate::geometry::{FlexureJoints, GeometryError, Hexapod};
use crate::kinematics::{self, KinematicsError};
use crate::lti::{Continuous, LtiError, StateSpace};
use crate::spatial::{Pose, rigid_body_inertia, skew};
use nalgebra::{Complex, DMatrix, Point3};

/// A complex 6x6 matrix (frequency responses).
pub type CMatrix6 = nalgebra::Matrix6<Complex<f64>>;

/// Errors of the joint-space model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// The hexapod failed validation.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// Kinematics failed (singular pose).
    #[error(transparent)]
    Kinematics(#[from] KinematicsError),
    /// A matrix that must be symmetric positive definite is not.
    #[error("{matrix} is not symmetric positive definite: {detail}")]
    NotSpd {
        /// Which matrix.
        matrix: &'static str,
        /// Asymmetry or smallest eigenvalue.
        detail: String,
    },
    /// A symmetric eigendecomposition did not converge.
    #[error("eigendecomposition of {0} did not converge")]
    Eigen(&'static str),
    /// Building a state-space model failed.
    #[error(transparent)]
    Lti(#[from] LtiError),
    /// A frequency is not finite or negative.
    #[error("frequency must be finite and non-negative, got {0} Hz")]
    BadFrequency(f64),
    /// A result left the double range (an entry overflowed to infinity or became NaN): the
    /// inputs are too large (or the frequency too high) for this computation.
    #[error(
        "{quantity} is not finite ({detail}): the inputs are out of the range this computation can represent"
    )]
    NotFinite {
        /// Which result.
        quantity: &'static str,
        /// Where: the frequency, reference point or entry.
        detail: String,
    },
}

/// `Ok(m)` when every entry of `m` is finite, else [`ModelError::NotFinite`] naming
/// `quantity` and (lazily) `detail`.
fn finite_or(
    quantity: &'static str,
    detail: impl FnOnce() -> String,
    m: Matrix6,
) -> Result<Matrix6, ModelError> {
    if m.iter().all(|x| x.is_finite()) {
        Ok(m)
    } else {
        Err(ModelError::NotFinite {
            quantity,
            detail: detail(),
        })
    }
}

/// The joint-space model at one pose (usually home).
#[derive(Debug, Clone, PartialEq)]
pub struct JointSpaceModel {
    /// Strut Jacobian about the payload centre of mass (`dl = J dchi`).
    pub jacobian: Matrix6,
    /// Payload spatial inertia in {B} axes about its centre of mass, `[angular; linear]`.
    pub mx: Matrix6,
    /// Joint-space mass-inertia matrix `Mp` (kg), eq. (1.10).
    pub mp: Matrix6,
    /// Base-motion mass matrix `Mq` (kg), eq. (1.11).
    pub mq: Matrix6,
    /// Strut moving masses `Ms` (kg, diagonal).
    pub ms: Matrix6,
    /// Strut damping `B` (N s/m, diagonal).
    pub b: Matrix6,
    /// Strut stiffness `K` (N/m, diagonal).
    pub k: Matrix6,
    /// Flexure-joint stiffness in joint space, `K_jl = J^-T K_j J^-1` (N/m, full symmetric;
    /// zero for ideal joints), with `K_j` of [`joint_cartesian_stiffness`].
    pub k_joint: Matrix6,
}

/// Natural modes: `K v = w^2 Mp v`, `v^T Mp v = 1`.
#[derive(Debug, Clone, PartialEq)]
pub struct Modes {
    /// Undamped natural frequencies (Hz), ascending.
    pub natural_frequencies_hz: [f64; 6],
    /// Mode shapes in joint space (columns, Mp-normalized), same order.
    pub shapes: Matrix6,
}

/// Which transfer of the f_m-driven model ([`JointSpaceModel::frequency_response`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Problem {
    /// Quiet box: motor forces to payload strut-axis displacement `p_s` (stationary base),
    /// `(Mp s^2 + B s + K)^-1`.
    Quiet,
    /// Dirty box: motor forces to base forces `f_b`, `Mp s^2 (Mp s^2 + B s + K)^-1`
    /// (Chen 2001 eq. 2.10; `(Mp s^2 + K_jl) (Mp s^2 + B s + K + K_jl)^-1` with stiff joints).
    Dirty,
    /// Pointing: motor forces to payload Cartesian motion `chi`, `J^-1 (Mp s^2 + B s + K)^-1`
    /// (eq. 1.13).
    Pointing,
}

impl Problem {
    /// Parse `quiet`, `dirty` or `pointing`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "quiet" => Some(Problem::Quiet),
            "dirty" => Some(Problem::Dirty),
            "pointing" => Some(Problem::Pointing),
            _ => None,
        }
    }
}

/// Check that `m` is symmetric (to round-off) and positive definite.
///
/// # Errors
/// [`ModelError::NotSpd`] with the asymmetry or the smallest eigenvalue.
pub fn check_spd(name: &'static str, m: &Matrix6) -> Result<(), ModelError> {
    let scale = m.amax().max(f64::MIN_POSITIVE);
    let asym = (m - m.transpose()).amax();
    if !(asym <= 1e-10 * scale) {
        return Err(ModelError::NotSpd {
            matrix: name,
            detail: format!("|M - M^T| = {asym:e}"),
        });
    }
    let ev = sorted_eigen(name, m)?.0;
    if !(ev[0] > 0.0) {
        return Err(ModelError::NotSpd {
            matrix: name,
            detail: format!("smallest eigenvalue {:e}", ev[0]),
        });
    }
    Ok(())
}

/// Symmetric eigendecomposition with eigenvalues ascending and eigenvectors as columns in the
/// same order.
///
/// # Errors
/// [`ModelError::Eigen`] when the iteration does not converge.
pub fn sorted_eigen(name: &'static str, m: &Matrix6) -> Result<([f64; 6], Matrix6), ModelError> {
    let sym = (m + m.transpose()) * 0.5;
    let eig =
        nalgebra::SymmetricEigen::try_new(sym, 1e-15, 10_000).ok_or(ModelError::Eigen(name))?;
    let mut idx: [usize; 6] = [0, 1, 2, 3, 4, 5];
    idx.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let vals = idx.map(|i| eig.eigenvalues[i]);
    let mut vecs = Matrix6::zeros();
    for (c, &i) in idx.iter().enumerate() {
        vecs.set_column(c, &eig.eigenvectors.column(i));
    }
    Ok((vals, vecs))
}

fn inv(name: &'static str, m: &Matrix6) -> Result<Matrix6, ModelError> {
    m.try_inverse().ok_or(ModelError::NotSpd {
        matrix: name,
        detail: "singular".into(),
    })
}

impl JointSpaceModel {
    /// The model at the hexapod's home pose.
    ///
    /// # Errors
    /// Validation errors of the hexapod, a singular Jacobian, or a non-SPD `Mp`.
    pub fn new(hex: &Hexapod) -> Result<Self, ModelError> {
        crate::kinematics::validate(hex)?;
        Self::at_pose(hex, &hex.home_bp)
    }

    /// The model linearized at pose `x_bp` (eqs. 1.10-1.11 with `J`, `J_B`, `J_c` there).
    ///
    /// # Errors
    /// A singular Jacobian, or a non-SPD `Mp`.
    pub fn at_pose(hex: &Hexapod, x_bp: &Pose) -> Result<Self, ModelError> {
        let j = kinematics::jacobian(hex, x_bp)?;
        let jb = kinematics::base_jacobian(hex, x_bp)?;
        let jc = kinematics::base_to_com_jacobian(x_bp);
        let r = x_bp.rotation.to_rotation_matrix();
        let inertia_b = r.matrix() * hex.payload.inertia_c * r.matrix().transpose();
        let mx = rigid_body_inertia(hex.payload.mass, &inertia_b);
        let jinv = inv("J", &j)?;
        let jbinv = inv("J_B", &jb)?;
        let jmj = jinv.transpose() * mx * jinv;
        let ms = hex.ms();
        let mp = symmetrize(&(jmj + ms));
        let mq = jmj - jinv.transpose() * mx * jc * jbinv;
        check_spd("Mp", &mp)?;
        let k_joint = if hex.struts.iter().all(|s| s.joints.is_zero()) {
            Matrix6::zeros()
        } else {
            symmetrize(&(jinv.transpose() * joint_cartesian_stiffness(hex, x_bp)? * jinv))
        };
        Ok(Self {
            jacobian: j,
            mx,
            mp,
            mq,
            ms,
            b: hex.b(),
            k: hex.k(),
            k_joint,
        })
    }

    /// True when the flexure joints add stiffness (`K_jl != 0`).
    pub fn has_joint_stiffness(&self) -> bool {
        self.k_joint.iter().any(|&x| x != 0.0)
    }

    /// The total joint-space stiffness `K + K_jl` (N/m).
    pub fn total_stiffness(&self) -> Matrix6 {
        if self.has_joint_stiffness() {
            self.k + self.k_joint
        } else {
            self.k
        }
    }

    /// Natural frequencies and mode shapes: `K v = w^2 Mp v` (with `K + K_jl` when the
    /// joints are stiff) solved through the Cholesky
    /// factor `Mp = L L^T` as the symmetric problem `L^-1 K L^-T w = w^2 w`, `v = L^-T w`.
    ///
    /// # Errors
    /// [`ModelError::NotSpd`] if `Mp` has no Cholesky factor; [`ModelError::Eigen`].
    pub fn modes(&self) -> Result<Modes, ModelError> {
        let chol = nalgebra::Cholesky::new(self.mp).ok_or(ModelError::NotSpd {
            matrix: "Mp",
            detail: "no Cholesky factor".into(),
        })?;
        let l = chol.l();
        let linv = inv("L", &l)?;
        let a = linv * self.total_stiffness() * linv.transpose();
        let (vals, w) = sorted_eigen("L^-1 K L^-T", &a)?;
        let shapes = linv.transpose() * w;
        Ok(Modes {
            natural_frequencies_hz: vals.map(|v| v.max(0.0).sqrt() / (2.0 * std::f64::consts::PI)),
            shapes,
        })
    }

    /// Cartesian stiffness about the centre of mass, `J^T (K + K_jl) J = J^T K J + K_j` (N/m,
    /// N m/rad; `[angular; linear]`).
    pub fn cartesian_stiffness(&self) -> Matrix6 {
        symmetrize(&(self.jacobian.transpose() * self.total_stiffness() * self.jacobian))
    }

    /// The proportional-damping factor `alpha` with `B = alpha K`, if it holds to relative
    /// tolerance `tol`: returns `(alpha, spread)` where `spread` is the relative spread
    /// `(max - min) / mean` of `b_i / k_i`.
    pub fn damping_ratio_spread(&self) -> (f64, f64) {
        let r: Vec<f64> = (0..6).map(|i| self.b[(i, i)] / self.k[(i, i)]).collect();
        let mean = r.iter().sum::<f64>() / 6.0;
        let (mn, mx) = r
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        let spread = if mean != 0.0 {
            (mx - mn) / mean.abs()
        } else {
            0.0
        };
        (mean, spread)
    }

    /// The full state-space model (see the module doc for states, inputs and outputs):
    /// inputs `[f_m; q_s''; F_e]` (18), outputs `[l; p_s''; f_b; chi]` (24), states `[l; l']`.
    ///
    /// # Errors
    /// [`ModelError::NotSpd`] if `Mp` or `J` is singular.
    pub fn state_space(&self) -> Result<StateSpace<Continuous>, ModelError> {
        let mpi = inv("Mp", &self.mp)?;
        let jinv = inv("J", &self.jacobian)?;
        let jit = jinv.transpose();
        let mut a = DMatrix::zeros(12, 12);
        let mut b = DMatrix::zeros(12, 18);
        let mut c = DMatrix::zeros(24, 12);
        let mut d = DMatrix::zeros(24, 18);
        let i6 = Matrix6::identity();
        let mk = -mpi * self.total_stiffness();
        let mb = -mpi * self.b;
        let mbase = mpi * (self.mq - self.mp);
        let mfe = mpi * jit;
        set(&mut a, 0, 6, &i6);
        set(&mut a, 6, 0, &mk);
        set(&mut a, 6, 6, &mb);
        set(&mut b, 6, 0, &mpi);
        set(&mut b, 6, 6, &mbase);
        set(&mut b, 6, 12, &mfe);
        // l
        set(&mut c, 0, 0, &i6);
        // p_s'' = l'' + q_s''
        set(&mut c, 6, 0, &mk);
        set(&mut c, 6, 6, &mb);
        set(&mut d, 6, 0, &mpi);
        set(&mut d, 6, 6, &(mbase + i6));
        set(&mut d, 6, 12, &mfe);
        // f_b = f_m - K l - B l'
        set(&mut c, 12, 0, &(-self.k));
        set(&mut c, 12, 6, &(-self.b));
        set(&mut d, 12, 0, &i6);
        // chi = J^-1 l
        set(&mut c, 18, 0, &jinv);
        Ok(StateSpace::<Continuous>::new(a, b, c, d)?)
    }

    /// Frequency response from the motor forces `f_m` for `problem` at `freq_hz` (Hz),
    /// evaluated exactly from the second-order form (a 6x6 complex solve per frequency).
    ///
    /// # Errors
    /// [`ModelError::BadFrequency`] for a negative or non-finite frequency;
    /// [`ModelError::NotSpd`] when the dynamic stiffness is singular (undamped resonance
    /// hit exactly, or `J` singular); [`ModelError::NotFinite`] when `Mp s^2 + B s + K`
    /// overflows (a frequency or parameter far out of range).
    pub fn frequency_response(
        &self,
        problem: Problem,
        freq_hz: &[f64],
    ) -> Result<Vec<CMatrix6>, ModelError> {
        let jinv = match problem {
            Problem::Pointing => Some(inv("J", &self.jacobian)?.map(|x| Complex::new(x, 0.0))),
            _ => None,
        };
        let mp = self.mp.map(|x| Complex::new(x, 0.0));
        let b = self.b.map(|x| Complex::new(x, 0.0));
        let k = self.total_stiffness().map(|x| Complex::new(x, 0.0));
        let kj = self.k_joint.map(|x| Complex::new(x, 0.0));
        let stiff_joints = self.has_joint_stiffness();
        let mut out = Vec::with_capacity(freq_hz.len());
        for &f in freq_hz {
            if !(f.is_finite() && f >= 0.0) {
                return Err(ModelError::BadFrequency(f));
            }
            let s = Complex::new(0.0, 2.0 * std::f64::consts::PI * f);
            let z = mp * (s * s) + b * s + k;
            if !z.iter().all(|x| x.re.is_finite() && x.im.is_finite()) {
                return Err(ModelError::NotFinite {
                    quantity: "dynamic stiffness Mp s^2 + B s + K",
                    detail: format!("at {f:e} Hz"),
                });
            }
            let h = z.try_inverse().ok_or(ModelError::NotSpd {
                matrix: "Mp s^2 + B s + K",
                detail: format!("singular at {f} Hz"),
            })?;
            out.push(match problem {
                Problem::Quiet => h,
                // f_b = f_m - (B s + K) h f_m = (Mp s^2 + K_jl) h f_m
                Problem::Dirty if stiff_joints => (mp * (s * s) + kj) * h,
                Problem::Dirty => mp * (s * s) * h,
                Problem::Pointing => jinv.unwrap_or_else(CMatrix6::identity) * h,
            });
        }
        Ok(out)
    }
}

/// Cartesian stiffness `J_o^T K J_o` about a reference point `o_p` in {P} at the home pose
/// (Jacobian of [`kinematics::jacobian_about`]), plus the flexure joints' `X^T K_j X`
/// (`X = X(c - o)` the motion transform, `chi_c = X chi_o`) when they are stiff. A cubic
/// design is diagonal only about the cube centre.
///
/// # Errors
/// A singular Jacobian; [`ModelError::NotFinite`] when an entry overflows (a reference point
/// or stiffness far out of range).
pub fn cartesian_stiffness_about(hex: &Hexapod, o_p: &Point3<f64>) -> Result<Matrix6, ModelError> {
    let j = kinematics::jacobian_about(hex, &hex.home_bp, o_p)?;
    let ks = j.transpose() * hex.k() * j;
    let kc = if hex.struts.iter().all(|s| s.joints.is_zero()) {
        symmetrize(&ks)
    } else {
        let x = crate::spatial::motion_transform(&(hex.home_bp.rotation * (-o_p.coords)));
        let kj = joint_cartesian_stiffness(hex, &hex.home_bp)?;
        symmetrize(&(ks + x.transpose() * kj * x))
    };
    finite_or(
        "Cartesian stiffness J^T K J",
        || format!("about [{:e}, {:e}, {:e}] m", o_p.x, o_p.y, o_p.z),
        kc,
    )
}

/// The Cartesian stiffness of the flexure joints about the payload centre of mass at pose
/// `x_bp`, `K_j` (6x6, `[angular; linear]` in {B} axes; N m/rad, N/rad, N/m), for small
/// motion `chi = [theta; d]` of the payload relative to a fixed base, the joints relaxed at
/// `x_bp`.
///
/// **Derivation.** Strut `i` has length `l_i`, unit axis `u_i` (base to payload joint),
/// payload joint offset `r_i = R p_i^P` from the centre of mass, `P_i = I - u_i u_i^T`. The
/// payload joint moves by `dp_i = d + theta x r_i = A_i chi`, `A_i = [-[r_i]x, I]`. The strut
/// axis then turns by `omega_i = u_i x dp_i / l_i = W_i chi`, `W_i = [u_i]x A_i / l_i` (the
/// rotation perpendicular to `u_i` that takes `u_i` to `u_i + P_i dp_i / l_i`; its spin about
/// `u_i` is free). Relative to the base the strut bends by `omega_i` at the base joint;
/// relative to the payload it bends by `omega_i - P_i theta` at the payload joint; about its
/// axis the payload turns by `u_i . theta` relative to the base, taken up by the two torsion
/// springs in series (`k_t,i` of [`FlexureJoints::torsion_series`], the strut's spin being
/// free). The joint energy `E = sum_i [k_bb |W_i chi|^2 + k_bt |(W_i - P_i S) chi|^2 +
/// k_t (u_i^T S chi)^2] / 2`, `S = [I, 0]` (selects `theta`), gives
///
/// ```text
/// K_j = sum_i  k_bb,i W_i^T W_i + k_bt,i (W_i - P_i S)^T (W_i - P_i S) + k_t,i S^T u_i u_i^T S
/// ```
///
/// with `W_i^T W_i = A_i^T P_i A_i / l_i^2` (`[u]x^T [u]x = P`): for a translating payload the
/// bending stiffness `(k_bb + k_bt) / l_i^2` acts on the joint's motion perpendicular to the
/// strut, a stiffness in parallel with the strut's axial `k_i u_i u_i^T`, which is the
/// qualitative result of Dehaeze's flexible-joint study (the parallel stiffness bounds the
/// damping IFF can add). Gravity preload (geometric stiffness) is not included.
///
/// # Errors
/// A zero-length strut.
pub fn joint_cartesian_stiffness(hex: &Hexapod, x_bp: &Pose) -> Result<Matrix6, ModelError> {
    let st = kinematics::inverse(hex, x_bp)?;
    let mut kj = Matrix6::zeros();
    for i in 0..6 {
        let fj: &FlexureJoints = &hex.struts[i].joints;
        if fj.is_zero() {
            continue;
        }
        let u = st.units_b[i].into_inner();
        let l = st.lengths[i];
        let r = x_bp.rotation * hex.payload_p[i].coords;
        let mut a = nalgebra::SMatrix::<f64, 3, 6>::zeros();
        a.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-skew(&r)));
        a.fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&nalgebra::Matrix3::identity());
        let w = skew(&u) * a / l;
        let p = nalgebra::Matrix3::identity() - u * u.transpose();
        let mut ps = nalgebra::SMatrix::<f64, 3, 6>::zeros();
        ps.fixed_view_mut::<3, 3>(0, 0).copy_from(&p);
        let top = w - ps;
        let mut su = nalgebra::SMatrix::<f64, 1, 6>::zeros();
        su.fixed_view_mut::<1, 3>(0, 0).copy_from(&u.transpose());
        kj += w.transpose() * w * fj.bending_base
            + top.transpose() * top * fj.bending_top
            + su.transpose() * su * fj.torsion_series();
    }
    Ok(symmetrize(&kj))
}

/// Cartesian compliance (inverse of [`cartesian_stiffness_about`]).
///
/// # Errors
/// A singular Jacobian or stiffness; [`ModelError::NotFinite`] as for
/// [`cartesian_stiffness_about`].
pub fn cartesian_compliance_about(hex: &Hexapod, o_p: &Point3<f64>) -> Result<Matrix6, ModelError> {
    let s = cartesian_stiffness_about(hex, o_p)?;
    let c = symmetrize(&inv("Cartesian stiffness", &s)?);
    finite_or(
        "Cartesian compliance (J^T K J)^-1",
        || format!("about [{:e}, {:e}, {:e}] m", o_p.x, o_p.y, o_p.z),
        c,
    )
}

fn symmetrize(m: &Matrix6) -> Matrix6 {
    (m + m.transpose()) * 0.5
}

fn set(dst: &mut DMatrix<f64>, r: usize, c: usize, m: &Matrix6) {
    dst.view_mut((r, c), (6, 6)).copy_from(m);
}

/// A state-space response evaluated directly: `C (sI - A)^-1 B + D` (used in tests to check
/// the second-order form against the state-space form).
#[doc(hidden)]
pub fn eval_state_space(ss: &StateSpace<Continuous>, f_hz: f64) -> Option<DMatrix<Complex<f64>>> {
    let n = ss.nstates();
    let s = Complex::new(0.0, 2.0 * std::f64::consts::PI * f_hz);
    let a = ss.a.map(|x| Complex::new(x, 0.0));
    let m = DMatrix::<Complex<f64>>::identity(n, n) * s - a;
    let x = m.lu().solve(&ss.b.map(|x| Complex::new(x, 0.0)))?;
    Some(ss.c.map(|x| Complex::new(x, 0.0)) * x + ss.d.map(|x| Complex::new(x, 0.0)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference;

    #[test]
    fn state_space_matches_second_order_form() {
        let m = JointSpaceModel::new(&reference::uw()).unwrap();
        let ss = m.state_space().unwrap();
        for &f in &[0.5, 10.0, 33.0, 200.0] {
            let g = eval_state_space(&ss, f).unwrap();
            let dirty = m.frequency_response(Problem::Dirty, &[f]).unwrap()[0];
            let quiet = m.frequency_response(Problem::Quiet, &[f]).unwrap()[0];
            let point = m.frequency_response(Problem::Pointing, &[f]).unwrap()[0];
            for i in 0..6 {
                for j in 0..6 {
                    assert!((g[(i, j)] - quiet[(i, j)]).norm() <= 1e-9 * quiet.camax());
                    assert!((g[(12 + i, j)] - dirty[(i, j)]).norm() <= 1e-9 * dirty.camax());
                    assert!((g[(18 + i, j)] - point[(i, j)]).norm() <= 1e-9 * point.camax());
                }
            }
        }
    }

    #[test]
    fn mq_vanishes_for_rigid_base() {
        let m = JointSpaceModel::new(&reference::uw()).unwrap();
        assert!(m.mq.amax() < 1e-12 * m.mp.amax(), "{}", m.mq.amax());
    }

    #[test]
    fn bad_frequency_named() {
        let m = JointSpaceModel::new(&reference::uw()).unwrap();
        let e = m
            .frequency_response(Problem::Dirty, &[f64::NAN])
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "frequency must be finite and non-negative, got NaN Hz"
        );
    }

    #[test]
    fn not_spd_named() {
        let mut m = Matrix6::identity();
        m[(2, 2)] = -1.0;
        let e = check_spd("Mp", &m).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("Mp is not symmetric positive definite: smallest eigenvalue -1"),
            "{e}"
        );
        let mut m = Matrix6::identity();
        m[(0, 1)] = 0.5;
        let e = check_spd("Mp", &m).unwrap_err();
        assert!(e.to_string().contains("|M - M^T| = 5e-1"), "{e}");
    }
}
