//! The linear plant: the joint-space LTI model discretized exactly by zero-order hold.

use super::{Plant, PlantInput, PlantOutput, SimError, check_dt};
use crate::geometry::Hexapod;
use crate::model::{JointSpaceModel, ModelError};
use crate::spatial::{join, split};
use crate::{Matrix6, Vector6};
use nalgebra::{DMatrix, SMatrix, SVector, Vector3};

/// Zero-order-hold discretization of `x' = A x + B u` over `dt`: `Ad = e^{A dt}`,
/// `Bd = int_0^dt e^{A s} ds B`, both read off the exponential of the augmented matrix
/// `exp([[A, B], [0, 0]] dt) = [[Ad, Bd], [0, I]]` (Van Loan), so the discrete system matches
/// the continuous one exactly at the sample instants for inputs held over each period.
///
/// Shapes: `a` n x n, `b` n x m; returns `(Ad, Bd)` of the same shapes.
///
/// # Errors
/// [`SimError::BadConfig`] for a non-positive `dt`, mismatched shapes, or non-finite entries.
pub fn zoh(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    dt: f64,
) -> Result<(DMatrix<f64>, DMatrix<f64>), SimError> {
    check_dt(dt)?;
    let n = a.nrows();
    let m = b.ncols();
    if a.ncols() != n || b.nrows() != n {
        return Err(SimError::BadConfig {
            field: format!(
                "zoh shapes (a {}x{}, b {}x{})",
                a.nrows(),
                a.ncols(),
                b.nrows(),
                b.ncols()
            ),
            requirement: "a square and b with as many rows",
            value: n as f64,
        });
    }
    if let Some(bad) = a.iter().chain(b.iter()).find(|x| !x.is_finite()) {
        return Err(SimError::BadConfig {
            field: "zoh matrix entry".into(),
            requirement: "finite",
            value: *bad,
        });
    }
    // The exact discretization is the lti module's (matrix exponential of the augmented
    // matrix); this wrapper keeps the plant's error type and shape messages.
    let ss = crate::lti::StateSpace::<crate::lti::Continuous>::new(
        a.clone(),
        b.clone(),
        DMatrix::zeros(0, n),
        DMatrix::zeros(0, m),
    )
    .map_err(|e| SimError::Model(ModelError::Lti(e)))?;
    let d = ss
        .c2d_zoh(dt)
        .map_err(|e| SimError::Model(ModelError::Lti(e)))?;
    Ok((d.a, d.b))
}

/// The joint-space LTI model (Chen 2001 eqs. 1.6 and 1.9, the state space of
/// [`JointSpaceModel::state_space`]) discretized exactly by zero-order hold
/// ([`zoh`]), stored as fixed-size matrices.
///
/// State `x = [l; l']` (strut extension from home and its rate, 12). Per step, with
/// `q_s''` the base acceleration along the home strut directions and `F_e` the payload
/// wrench (both rotated into {B}):
///
/// ```text
/// f_b   = f_m - K l - B l'                                   (1.6)
/// p_s'' = Mp^-1 (f_b - K_jl l) + Mp^-1 Mq q_s'' + Mp^-1 J^-T F_e   (1.9), p_s'' = l'' + q_s''
/// chi   = J^-1 l,  chi' = J^-1 l'
/// x[k+1] = Ad x[k] + Bd [f_m; q_s''; F_e]
/// ```
///
/// `K_jl` is the flexure joints' joint-space stiffness ([`JointSpaceModel::k_joint`], zero for
/// ideal joints, when the term is skipped); the strut force `f_b` does not include it.
///
/// These are the output rows of [`JointSpaceModel::state_space`] written with the structure of
/// `C` and `D` (diagonal `K`, `B`), which keeps a step near 300 multiply-adds; the base and
/// wrench columns of `Bd` are skipped when those inputs are zero. The plant has no geometry:
/// [`PlantOutput::acc`] and [`PlantOutput::acc_fixed`] are both `p_s''` and
/// [`PlantOutput::coriolis`] is zero.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearPlant {
    dt: f64,
    ad: SMatrix<f64, 12, 12>,
    bd_fm: SMatrix<f64, 12, 6>,
    bd_q: SMatrix<f64, 12, 6>,
    bd_fe: SMatrix<f64, 12, 6>,
    mp_inv: Matrix6,
    mp_inv_mq: Matrix6,
    mp_inv_jit: Matrix6,
    j_inv: Matrix6,
    k: Vector6,
    b: Vector6,
    k_joint: Option<Matrix6>,
    home_lengths: Vector6,
    units_home_b: [Vector3<f64>; 6],
    base_b: [nalgebra::Point3<f64>; 6],
    x: SVector<f64, 12>,
    step_index: u64,
}

fn inv(name: &'static str, m: &Matrix6) -> Result<Matrix6, SimError> {
    m.try_inverse().ok_or(SimError::Model(ModelError::NotSpd {
        matrix: name,
        detail: "singular".into(),
    }))
}

impl LinearPlant {
    /// The linear plant of `hex` at its home pose, sampled every `dt` seconds.
    ///
    /// # Errors
    /// [`SimError::BadConfig`] for a bad `dt`; the model's errors
    /// ([`JointSpaceModel::new`]).
    pub fn new(hex: &Hexapod, dt: f64) -> Result<Self, SimError> {
        check_dt(dt)?;
        let model = JointSpaceModel::new(hex)?;
        let st = crate::kinematics::inverse(hex, &hex.home_bp)?;
        let units_home_b = st.units_b.map(|u| u.into_inner());
        Self::from_model(&model, &st.lengths, units_home_b, hex.base_b, dt)
    }

    /// The linear plant of a given model, with the home strut lengths (m), the home strut
    /// directions and the base joints in {B} (for the base-acceleration input), sampled every
    /// `dt` seconds.
    ///
    /// # Errors
    /// [`SimError::BadConfig`] for a bad `dt`; [`ModelError::NotSpd`] for a singular `Mp`
    /// or `J`.
    pub fn from_model(
        model: &JointSpaceModel,
        home_lengths: &Vector6,
        units_home_b: [Vector3<f64>; 6],
        base_b: [nalgebra::Point3<f64>; 6],
        dt: f64,
    ) -> Result<Self, SimError> {
        check_dt(dt)?;
        let ss = model.state_space()?;
        let (ad, bd) = zoh(&ss.a, &ss.b, dt)?;
        let ad = SMatrix::<f64, 12, 12>::from_fn(|r, c| ad[(r, c)]);
        let bd_fm = SMatrix::<f64, 12, 6>::from_fn(|r, c| bd[(r, c)]);
        let bd_q = SMatrix::<f64, 12, 6>::from_fn(|r, c| bd[(r, 6 + c)]);
        let bd_fe = SMatrix::<f64, 12, 6>::from_fn(|r, c| bd[(r, 12 + c)]);
        let mp_inv = inv("Mp", &model.mp)?;
        let j_inv = inv("J", &model.jacobian)?;
        Ok(Self {
            dt,
            ad,
            bd_fm,
            bd_q,
            bd_fe,
            mp_inv,
            mp_inv_mq: mp_inv * model.mq,
            mp_inv_jit: mp_inv * j_inv.transpose(),
            j_inv,
            k: model.k.diagonal(),
            b: model.b.diagonal(),
            k_joint: model.has_joint_stiffness().then_some(model.k_joint),
            home_lengths: *home_lengths,
            units_home_b,
            base_b,
            x: SVector::zeros(),
            step_index: 0,
        })
    }

    /// The discrete matrices `(Ad, Bd)` with `Bd` columns `[f_m; q_s''; F_e]` (12 x 12,
    /// 12 x 18).
    pub fn discrete_matrices(&self) -> (SMatrix<f64, 12, 12>, SMatrix<f64, 12, 18>) {
        let mut bd = SMatrix::<f64, 12, 18>::zeros();
        bd.fixed_view_mut::<12, 6>(0, 0).copy_from(&self.bd_fm);
        bd.fixed_view_mut::<12, 6>(0, 6).copy_from(&self.bd_q);
        bd.fixed_view_mut::<12, 6>(0, 12).copy_from(&self.bd_fe);
        (self.ad, bd)
    }

    /// The motor-force channel of the plant as one discrete state space (the system an FMU or
    /// a real-time target runs; the base at rest and no payload wrench): input `f_m` (6, N),
    /// state `x = [l; l']` (12, m and m/s), outputs `[f_b; p_s''; l]` (18: N, m/s^2, m), read
    /// off [`Plant::step`] (eqs. 1.6 and 1.9):
    ///
    /// ```text
    /// x[k+1] = Ad x[k] + Bd_fm f_m[k]
    /// f_b    = [-K, -B] x + f_m
    /// p_s''  = Mp^-1 [-K - K_jl, -B] x + Mp^-1 f_m
    /// l      = [I, 0] x
    /// ```
    ///
    /// Shapes: `A` 12 x 12, `B` 12 x 6, `C` 18 x 12, `D` 18 x 6; sample period [`Plant::dt`].
    ///
    /// # Errors
    /// [`SimError::Model`] if the matrices are not finite (not expected for a plant built by
    /// [`LinearPlant::new`]).
    pub fn fm_state_space(&self) -> Result<crate::lti::StateSpace<crate::lti::Discrete>, SimError> {
        let a = DMatrix::from_fn(12, 12, |r, c| self.ad[(r, c)]);
        let b = DMatrix::from_fn(12, 6, |r, c| self.bd_fm[(r, c)]);
        // [-K, -B] (6 x 12), diagonal K and B
        let kb = DMatrix::from_fn(6, 12, |r, c| {
            if c == r {
                -self.k[r]
            } else if c == r + 6 {
                -self.b[r]
            } else {
                0.0
            }
        });
        let mp_inv = DMatrix::from_fn(6, 6, |r, c| self.mp_inv[(r, c)]);
        let mut acc = &mp_inv * &kb;
        if let Some(kj) = &self.k_joint {
            // p_s'' = Mp^-1 (f_b - K_jl l)
            let mkj = self.mp_inv * kj;
            for r in 0..6 {
                for c in 0..6 {
                    acc[(r, c)] -= mkj[(r, c)];
                }
            }
        }
        let c = DMatrix::from_fn(18, 12, |r, c| match r {
            0..6 => kb[(r, c)],
            6..12 => acc[(r - 6, c)],
            _ => f64::from(u8::from(c == r - 12)),
        });
        let d = DMatrix::from_fn(18, 6, |r, c| match r {
            0..6 => f64::from(u8::from(c == r)),
            6..12 => mp_inv[(r - 6, c)],
            _ => 0.0,
        });
        crate::lti::StateSpace::<crate::lti::Discrete>::new(a, b, c, d, self.dt)
            .map_err(|e| SimError::Model(ModelError::Lti(e)))
    }

    /// The state `[l; l']` (m, m/s).
    pub fn state(&self) -> SVector<f64, 12> {
        self.x
    }

    /// Set the state `[l; l']` (m, m/s), e.g. for a free response.
    pub fn set_state(&mut self, x: &SVector<f64, 12>) {
        self.x = *x;
    }

    /// Base acceleration along the home strut directions, `q_s''` (m/s^2), from a base motion
    /// (rotated into {B}).
    fn base_strut_accel(&self, input: &PlantInput) -> Vector6 {
        let r_bu = input.base.pose.rotation.inverse();
        Vector6::from_fn(|i, _| {
            let (_, _, qdd_u) = input.base.point_kinematics(&self.base_b[i]);
            self.units_home_b[i].dot(&(r_bu * qdd_u))
        })
    }
}

impl Plant for LinearPlant {
    fn dt(&self) -> f64 {
        self.dt
    }

    fn reset(&mut self) {
        self.x = SVector::zeros();
        self.step_index = 0;
    }

    fn step(&mut self, input: &PlantInput, out: &mut PlantOutput) -> Result<(), SimError> {
        let l = self.x.fixed_rows::<6>(0).into_owned();
        let ld = self.x.fixed_rows::<6>(6).into_owned();
        let f_b = input.f_m - self.k.component_mul(&l) - self.b.component_mul(&ld);
        let mut acc = self.mp_inv * f_b;
        if let Some(kj) = &self.k_joint {
            acc -= self.mp_inv * (kj * l);
        }
        let mut next = self.ad * self.x + self.bd_fm * input.f_m;
        if !input.base.is_at_rest() {
            let qs = self.base_strut_accel(input);
            acc += self.mp_inv_mq * qs;
            next += self.bd_q * qs;
        }
        if input.wrench_e.iter().any(|&x| x != 0.0) {
            let r_bu = input.base.pose.rotation.inverse();
            let (tq, fo) = split(&input.wrench_e);
            let fe_b = join(&(r_bu * tq), &(r_bu * fo));
            acc += self.mp_inv_jit * fe_b;
            next += self.bd_fe * fe_b;
        }
        out.t = self.step_index as f64 * self.dt;
        out.f_b = f_b;
        out.acc = acc;
        out.acc_fixed = acc;
        out.coriolis = Vector6::zeros();
        out.length = self.home_lengths + l;
        out.extension = l;
        out.extension_rate = ld;
        out.chi = self.j_inv * l;
        out.chi_rate = self.j_inv * ld;
        self.x = next;
        self.step_index += 1;
        Ok(())
    }
}
