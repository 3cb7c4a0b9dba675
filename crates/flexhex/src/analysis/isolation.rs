//! Transmissibility and compliance of the hexapod, open loop or closed through a strut loop.
//!
//! Both are 6x6 transfer matrices in Cartesian coordinates `[angular; linear]` about a
//! reference point `o` of the payload (default: its centre of mass), indexed (output, input):
//!
//! * **transmissibility** `T(s)`: small base motion `chi_b` (the motion of the base point that
//!   coincides with `o` at home) to the absolute payload motion `chi` of `o`. The base input of
//!   the joint-space model is the strut-axis base acceleration `q_s'' = J chi_b''` (for base
//!   motion about the centre of mass `c`, `J_B X(c)^-1 = J` because `J J_c = J_B`, Chen 2001
//!   eq. 1.11), and the payload's strut-axis acceleration is `p_s'' = J chi''`, so
//!   `T_c = J^-1 G_{p_s'', q_s''} J` (accelerations in, accelerations out: the same ratio as
//!   displacements) and `T_o = X^-1 T_c X` with `X = X(c - o)` the motion transform
//!   ([`crate::spatial::motion_transform`], `chi_c = X chi_o`). `T(0) = I`: well below the
//!   suspension the payload follows the base.
//! * **compliance** `C(s)`: payload wrench `W_o = [torque; force]` applied at `o` to the payload
//!   motion `chi_o` (base fixed): `C_c = G_{chi, F_e}` from the model's wrench input
//!   (`Mp l'' + B l' + K l = f_m + J^-T F_e`, Chen 2001 eq. 1.9) and, since `W_c = X^-T W_o`,
//!   `C_o = X^-1 C_c X^-T`. `C(0) = (J_o^T K J_o)^-1`, the static Cartesian compliance of
//!   [`crate::model::cartesian_compliance_about`].
//!
//! As in stewart-simscape's `computeTransmissibility` / `computeCompliance`, each frequency
//! also gets `sigma_max` (largest singular value) and the Frobenius norm `sqrt(sum |h_ij|^2)`.
//!
//! **Closed loop.** A [`StrutLoop`] closes `f_m = -T_u diag(k_i(s)) y` where channel `i`
//! measures `y_i = sum_j (T_y)_ij s_j` of its sensor vector `s`: strut extension `l`
//! ([`PlantOutput::Position`]), its rate `l'` ([`PlantOutput::Velocity`], a relative-motion
//! sensor differentiated), the strut-axis payload acceleration `p_s''`
//! ([`PlantOutput::Acceleration`]) or the force sensor in series with the actuator
//! `f_b = f_m - K l - B l'` ([`PlantOutput::Force`]). Decentralized IFF is `k_i = g/(s + w_i)` on
//! `f_b`, DVF `k_i = g` on `l'`, both with `T_u = T_y = I`. The loop is closed exactly in
//! state space ([`crate::lti::StateSpace::feedback`], state `[l; l'; x_K]`), so the closed-loop
//! poles come with the response.

use super::AnalysisError;
use crate::Matrix6;
use crate::control::design::iff_max_damping;
use crate::control::{ChannelPlant, Compensator, PlantOutput};
use crate::geometry::Hexapod;
use crate::lti::{Continuous, FreqResponse, StateSpace};
use crate::model::{CMatrix6, JointSpaceModel, sorted_eigen};
use crate::spatial::motion_transform;
use nalgebra::{DMatrix, Point3};
use num_complex::Complex64;

/// A strut-space feedback loop `f_m = -T_u diag(k_i(s)) y` (see the module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct StrutLoop {
    /// The six channel compensators `k_i(s)`.
    pub compensators: Vec<Compensator>,
    /// The sensor of each channel.
    pub sensors: [PlantOutput; 6],
    /// `T_u`: motor forces `f_m = T_u u` from the channel commands `u`.
    pub input_transform: Matrix6,
    /// `T_y`: channel `i` measures row `i` of `T_y` times its sensor vector.
    pub output_transform: Matrix6,
}

impl StrutLoop {
    /// The same compensator on every strut, one sensor kind, no transforms (decentralized).
    pub fn decentralized(k: Compensator, sensor: PlantOutput) -> Self {
        Self {
            compensators: vec![k; 6],
            sensors: [sensor; 6],
            input_transform: Matrix6::identity(),
            output_transform: Matrix6::identity(),
        }
    }
}

/// Open loop, or closed through a [`StrutLoop`].
#[derive(Debug, Clone, PartialEq)]
pub enum LoopSpec {
    /// No feedback (`f_m = 0`).
    Open,
    /// Feedback through the strut loop.
    Closed(Box<StrutLoop>),
}

/// A 6x6 Cartesian frequency response with its per-frequency norms.
#[derive(Debug, Clone, PartialEq)]
pub struct CartesianResponse {
    /// `response.h[k]` is the 6x6 matrix (output, input) at `response.freq_hz[k]`.
    pub response: FreqResponse,
    /// Largest singular value per frequency.
    pub sigma_max: Vec<f64>,
    /// Frobenius norm per frequency.
    pub frobenius: Vec<f64>,
    /// The static gain `G(0)`; `None` when the (closed) loop has a pole at `s = 0`.
    pub static_gain: Option<Matrix6>,
    /// Poles of the (closed-loop) system (rad/s).
    pub poles: Vec<Complex64>,
    /// Every pole has a negative real part.
    pub stable: bool,
}

/// The default analysis band: a decade below the lowest to a decade above the highest
/// natural frequency of the model (Hz).
///
/// # Errors
/// Errors of [`JointSpaceModel::modes`].
pub fn default_band_hz(model: &JointSpaceModel) -> Result<[f64; 2], AnalysisError> {
    let f = model.modes()?.natural_frequencies_hz;
    Ok([f[0] / 10.0, f[5] * 10.0])
}

/// Mean strut stiffness and damping, and the modal mass of the lowest mode
/// `mu_1 = lambda_max(Mp)` (exact for identical struts, `K = k I`: the modes are then the
/// eigenvectors of `Mp`, with `w_i^2 = k / mu_i`).
fn lowest_modal_channel(model: &JointSpaceModel) -> Result<(f64, f64, f64), AnalysisError> {
    let k = model.k.trace() / 6.0;
    let b = model.b.trace() / 6.0;
    let (ev, _) = sorted_eigen("Mp", &model.mp)?;
    Ok((ev[5], b, k))
}

/// The chosen decentralized IFF loop and why.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopChoice {
    /// The loop.
    pub strut_loop: StrutLoop,
    /// Gain `g` (IFF: rad/s; DVF: N s/m).
    pub gain: f64,
    /// Leak `w_i` of the IFF integrator (rad/s); 0 for DVF.
    pub leak_rad_s: f64,
    /// Damping ratio of the lowest mode's modal channel at that gain (smallest over its
    /// closed-loop poles).
    pub damping: f64,
}

/// Decentralized integral force feedback `k(s) = g / (s + w_i)` on every strut's force sensor.
/// `w_i = w_1 / 10` (`w_1` the lowest natural frequency, rad/s). Without `gain`, `g` is the
/// gain of maximum damping of the lowest mode ([`iff_max_damping`] on its modal channel
/// `mu_1 s^2 + b s + k` with force output, `mu_1 = lambda_max(Mp)`, `k`, `b` the mean strut
/// stiffness and damping; exact for identical struts, where decentralized IFF decouples into
/// the modes).
///
/// # Errors
/// [`AnalysisError::Parameter`] for a non-finite or negative `gain`; model and design errors.
pub fn iff_default(
    model: &JointSpaceModel,
    gain: Option<f64>,
) -> Result<LoopChoice, AnalysisError> {
    let (mu, b, k) = lowest_modal_channel(model)?;
    let plant = ChannelPlant::new(mu, b, k, PlantOutput::Force)?;
    let wi = plant.natural_frequency() / 10.0;
    let (g, damping) = match gain {
        None => {
            let d = iff_max_damping(&plant, wi)?;
            (d.gain, d.damping)
        }
        Some(g) => {
            check_gain(g)?;
            (g, channel_damping(&plant, &Compensator::iff(g, wi)?)?)
        }
    };
    Ok(LoopChoice {
        strut_loop: StrutLoop::decentralized(Compensator::iff(g, wi)?, PlantOutput::Force),
        gain: g,
        leak_rad_s: wi,
        damping,
    })
}

/// Decentralized direct velocity feedback `f_m = -g l'` (a damper `g` N s/m in parallel with
/// each strut, from relative-velocity sensors). Without `gain`, `g = 2 sqrt(k mu_1) - b`, the
/// smallest gain that critically damps the lowest mode (notation of [`iff_default`]); every
/// mode is then damped at least critically, which maximizes the smallest modal damping ratio.
///
/// # Errors
/// As [`iff_default`].
pub fn dvf_default(
    model: &JointSpaceModel,
    gain: Option<f64>,
) -> Result<LoopChoice, AnalysisError> {
    let (mu, b, k) = lowest_modal_channel(model)?;
    let g = match gain {
        None => (2.0 * (k * mu).sqrt() - b).max(0.0),
        Some(g) => {
            check_gain(g)?;
            g
        }
    };
    let plant = ChannelPlant::new(mu, b, k, PlantOutput::Velocity)?;
    let comp = Compensator::dvf(g)?;
    Ok(LoopChoice {
        damping: channel_damping(&plant, &comp)?,
        strut_loop: StrutLoop::decentralized(comp, PlantOutput::Velocity),
        gain: g,
        leak_rad_s: 0.0,
    })
}

fn check_gain(g: f64) -> Result<(), AnalysisError> {
    if !(g.is_finite() && g >= 0.0) {
        return Err(AnalysisError::Parameter {
            name: "gain",
            value: g,
            why: "must be finite and non-negative",
        });
    }
    Ok(())
}

fn channel_damping(plant: &ChannelPlant, k: &Compensator) -> Result<f64, AnalysisError> {
    let (n, d) = plant.to_tf();
    let poles = crate::control::design::closed_loop_poles((&n, &d), k)?;
    Ok(poles
        .iter()
        .map(|p| crate::control::design::damping_ratio(*p))
        .fold(f64::INFINITY, f64::min))
}

/// Rows of the sensor block in the augmented plant outputs `[l; p_s''; f_b; chi; l']`.
fn sensor_offset(s: PlantOutput) -> usize {
    match s {
        PlantOutput::Position => 0,
        PlantOutput::Acceleration => 6,
        PlantOutput::Force => 12,
        PlantOutput::Velocity => 24,
    }
}

/// The model's state space ([`JointSpaceModel::state_space`]) with the strut rates `l'` as
/// six more outputs: inputs `[f_m; q_s''; F_e]` (18), outputs `[l; p_s''; f_b; chi; l']` (30).
fn augmented_plant(model: &JointSpaceModel) -> Result<StateSpace<Continuous>, AnalysisError> {
    let ss = model.state_space()?;
    let mut c = DMatrix::zeros(30, 12);
    c.view_mut((0, 0), (24, 12)).copy_from(&ss.c);
    for i in 0..6 {
        c[(24 + i, 6 + i)] = 1.0;
    }
    let mut d = DMatrix::zeros(30, 18);
    d.view_mut((0, 0), (24, 18)).copy_from(&ss.d);
    Ok(StateSpace::<Continuous>::new(ss.a, ss.b, c, d)?)
}

/// The return path `H` (30 plant outputs -> 18 plant inputs, only `f_m` driven):
/// `f_m = T_u K(s) M y` with `M` selecting each channel's sensor row of `T_y`.
fn return_path(lp: &StrutLoop) -> Result<StateSpace<Continuous>, AnalysisError> {
    if lp.compensators.len() != 6 {
        return Err(AnalysisError::Parameter {
            name: "compensators",
            value: lp.compensators.len() as f64,
            why: "a strut loop needs six channel compensators",
        });
    }
    let mut kd = lp.compensators[0].to_state_space()?;
    for c in &lp.compensators[1..] {
        kd = kd.append(&c.to_state_space()?)?;
    }
    let mut m = DMatrix::zeros(6, 30);
    for i in 0..6 {
        let off = sensor_offset(lp.sensors[i]);
        for j in 0..6 {
            m[(i, off + j)] = lp.output_transform[(i, j)];
        }
    }
    let tu = DMatrix::from_fn(6, 6, |i, j| lp.input_transform[(i, j)]);
    let mut eu = DMatrix::zeros(18, 6);
    eu.view_mut((0, 0), (6, 6)).copy_from(&tu);
    Ok(StateSpace::<Continuous>::new(
        kd.a.clone(),
        &kd.b * &m,
        &eu * &kd.c,
        &eu * &kd.d * &m,
    )?)
}

/// The closed-loop (or open-loop) system with inputs `[f_m; q_s''; F_e]` and outputs
/// `[l; p_s''; f_b; chi; l']`.
fn closed_system(
    model: &JointSpaceModel,
    lp: &LoopSpec,
) -> Result<StateSpace<Continuous>, AnalysisError> {
    let p = augmented_plant(model)?;
    match lp {
        LoopSpec::Open => Ok(p),
        LoopSpec::Closed(l) => Ok(p.feedback(&return_path(l)?)?),
    }
}

fn block(g: &DMatrix<Complex64>, r: usize, c: usize) -> CMatrix6 {
    CMatrix6::from_fn(|i, j| g[(r + i, c + j)])
}

/// Which Cartesian transfer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Transmissibility,
    Compliance,
}

fn cartesian(
    hex: &Hexapod,
    about_p: &Point3<f64>,
    lp: &LoopSpec,
    freq_hz: &[f64],
    kind: Kind,
) -> Result<CartesianResponse, AnalysisError> {
    let model = JointSpaceModel::new(hex)?;
    let sys = closed_system(&model, lp)?;
    let j = model.jacobian;
    let jinv = j.try_inverse().ok_or(AnalysisError::Parameter {
        name: "Jacobian condition",
        value: f64::INFINITY,
        why: "J is singular",
    })?;
    // chi_c = X chi_o with X = X(c - o), c - o in {B} axes.
    let x = motion_transform(&(hex.home_bp.rotation * (-about_p.coords)));
    let xinv = x.try_inverse().ok_or(AnalysisError::Parameter {
        name: "about",
        value: f64::NAN,
        why: "motion transform not invertible",
    })?;
    // left and right factors: G_o = lf * block * rf
    let (lf, rf, r0, c0) = match kind {
        Kind::Transmissibility => (xinv * jinv, j * x, 6, 6),
        Kind::Compliance => (xinv, xinv.transpose(), 18, 12),
    };
    let (lfc, rfc) = (
        lf.map(|v| Complex64::new(v, 0.0)),
        rf.map(|v| Complex64::new(v, 0.0)),
    );
    let fr = sys.freqresp(freq_hz)?;
    let mut h = Vec::with_capacity(freq_hz.len());
    let mut sigma_max = Vec::with_capacity(freq_hz.len());
    let mut frobenius = Vec::with_capacity(freq_hz.len());
    for g in &fr.h {
        let m = lfc * block(g, r0, c0) * rfc;
        let dm = DMatrix::from_fn(6, 6, |i, k| m[(i, k)]);
        sigma_max.push(crate::lti::freqresp::sigma_max(&dm)?);
        frobenius.push(m.norm());
        h.push(dm);
    }
    let static_gain = sys.dcgain().ok().map(|g0| {
        let b = Matrix6::from_fn(|i, k| g0[(r0 + i, c0 + k)]);
        lf * b * rf
    });
    let poles = sys.poles()?;
    let stable = poles.iter().all(|p| p.re < 0.0);
    Ok(CartesianResponse {
        response: FreqResponse::new(freq_hz.to_vec(), h),
        sigma_max,
        frobenius,
        static_gain,
        poles,
        stable,
    })
}

/// Transmissibility from base motion to payload motion about the point `about_p` of {P} (m;
/// the origin is the centre of mass), on `freq_hz` (Hz); see the module doc.
///
/// # Errors
/// Model errors (invalid hexapod, singular Jacobian), a frequency that is a pole, a loop
/// without six compensators, a feedback that is not well posed.
pub fn transmissibility(
    hex: &Hexapod,
    about_p: &Point3<f64>,
    lp: &LoopSpec,
    freq_hz: &[f64],
) -> Result<CartesianResponse, AnalysisError> {
    cartesian(hex, about_p, lp, freq_hz, Kind::Transmissibility)
}

/// Compliance from a payload wrench at `about_p` (in {P}, m) to the payload motion of that
/// point (m/N, rad/(N m), ...), on `freq_hz` (Hz); see the module doc.
///
/// # Errors
/// As [`transmissibility`].
pub fn compliance(
    hex: &Hexapod,
    about_p: &Point3<f64>,
    lp: &LoopSpec,
    freq_hz: &[f64],
) -> Result<CartesianResponse, AnalysisError> {
    cartesian(hex, about_p, lp, freq_hz, Kind::Compliance)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::cartesian_compliance_about;
    use crate::reference;

    #[test]
    fn static_compliance_is_cartesian_compliance() {
        let hex = reference::uw();
        let o = Point3::new(0.01, -0.02, 0.03);
        let r = compliance(&hex, &o, &LoopSpec::Open, &[1e-3]).unwrap();
        let c = cartesian_compliance_about(&hex, &o).unwrap();
        let s = r.static_gain.unwrap();
        assert!((s - c).amax() <= 1e-9 * c.amax(), "{}", (s - c).amax());
    }

    #[test]
    fn transmissibility_is_identity_at_dc() {
        let hex = reference::uw();
        let o = Point3::new(0.0, 0.0, 0.05);
        let r = transmissibility(&hex, &o, &LoopSpec::Open, &[1e-3]).unwrap();
        let s = r.static_gain.unwrap();
        assert!((s - Matrix6::identity()).amax() < 1e-9, "{s}");
    }
}
