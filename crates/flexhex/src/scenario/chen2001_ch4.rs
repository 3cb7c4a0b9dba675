//! Chen 2001 Chapter 4, Theorems 4.1-4.3 as numbers on the `uw` hexapod (quiet box,
//! `P(jw) = (K - w^2 Mp + j w B)^-1`, motor force to strut-axis payload displacement).
//!
//! * Theorems 4.1/4.2: `max_w sigma_max(L_i - L_o)` for the similarity, congruence and
//!   `J^T` decouplers, each with its own per-channel lead compensators
//!   (`K' = T_u diag(k) T_y`, eq. 4.15).
//! * Theorem 4.3 / Remark 4.4: `||W1 T_o||` with a scalar high-pass weight `W1 = w(s) I` for
//!   loops with the same characteristic loci (those of the similarity design),
//!   `P K = X L_d X^-1`, with `X` = `V` (unitary: `similarity`), the `J^T` output transform,
//!   congruence of `uw` and of a variant with non-identical struts, and seeded random `X`.
//!
//! The norms are exact H-infinity norms (Hamiltonian method:
//! [`StateSpace::hinf_norm_tol`], two-step Hamiltonian method, tol [`Options::hinf_tol`]) of
//! the state-space loop `W1 M T M^-1`, `T = P K (I + P K)^-1`, with `P` the `f_m -> l` part of
//! [`JointSpaceModel::state_space`], `K = V diag(k_i) V^T` and `M = X V^T`, so that
//! `M P K M^-1 = X L_d X^-1` because `V^T P V` is diagonal on `uw` (`W1` is scalar and
//! commutes with `M`). The systems are returned ([`WeightedLoop::system`]). As cross-checks,
//! computed from the frequency-domain formula `sigma_max(w(jw) X diag(l_i / (1 + l_i)) X^-1)`
//! independently of the state space: the peak over the log grid ([`WeightedLoop::grid_peak`],
//! a lower bound), and over a dense grid within a factor [`Options::dense_span`] of the exact
//! peak frequency ([`WeightedLoop::dense_grid_peak`]), with the relative gaps to the exact
//! norms.

use super::{Progress, ScenarioError};
use crate::Matrix6;
use crate::control::Compensator;
use crate::control::robust::{
    CMatrix, DecouplingSymmetry, Weight, WeightSide, decoupling_symmetry, joint_space_frf,
    weighted_t_peak,
};
use crate::decouple::{DecoupleOptions, Method, congruence_transform, decouple};
use crate::geometry::Hexapod;
use crate::lti::{Continuous, StateSpace};
use crate::lti::{log_grid_rad as log_grid, sigma_max};
use crate::model::{JointSpaceModel, Problem};
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use rand::RngExt;
use rand::SeedableRng;

/// `map_err(e("step"))`: a lower-layer error as [`ScenarioError::Step`].
fn e<E: std::fmt::Display>(step: &str) -> impl FnOnce(E) -> ScenarioError + '_ {
    ScenarioError::step(step)
}

/// The options of the Chapter 4 experiment; `Default` is the setting of
/// `flexhex reproduce chen2001-ch4` (the `uw` hexapod, seed 1).
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// The hexapod (default [`crate::reference::uw`]); Theorem 4.3's construction needs
    /// identical struts with `B = alpha K`.
    pub hexapod: Hexapod,
    /// Seed of the random `X` (default 1).
    pub seed: u64,
    /// Phase lead of the per-channel compensators at crossover (deg), default 50.
    pub lead_phase_deg: f64,
    /// Crossover as a multiple of the highest suspension mode, default 3.
    pub crossover_factor: f64,
    /// Ratio of crossovers of consecutive channels (so that the loci differ and a
    /// non-unitary `X` matters), default 1.6.
    pub channel_spread: f64,
    /// Relative tolerance of the exact H-infinity norms, default 1e-10.
    pub hinf_tol: f64,
    /// Number of random `X` (`I + U(-0.5, 0.5)` entries), default 5.
    pub random_x: usize,
    /// Points of the log grid `wc / 1e3 .. wc 1e3` (rad/s), default 600.
    pub grid: usize,
    /// Points of the dense cross-check grid around each exact peak, default 2001.
    pub dense_grid: usize,
    /// Half-width (as a frequency ratio) of the dense cross-check grid, default 1.2.
    pub dense_span: f64,
    /// Stiffness of each strut of the congruence variant relative to the first strut's
    /// (non-identical struts), default `[0.7, 0.85, 1.0, 1.15, 1.3, 1.0]`.
    pub variant_stiffness_spread: [f64; 6],
}

impl Default for Options {
    fn default() -> Self {
        Self {
            hexapod: crate::reference::uw(),
            seed: 1,
            lead_phase_deg: 50.0,
            crossover_factor: 3.0,
            channel_spread: 1.6,
            hinf_tol: 1e-10,
            random_x: 5,
            grid: 600,
            dense_grid: 2001,
            dense_span: 1.2,
            variant_stiffness_spread: [0.7, 0.85, 1.0, 1.15, 1.3, 1.0],
        }
    }
}

/// The notes of a report of the experiment: how to read the figures on `uw`.
pub const NOTES: [&str; 5] = [
    "On uw (identical struts, B = alpha K) the congruence transform C = V D^-1/2 U has U a permutation, so C differs from V by a diagonal scaling (and channel order): D1 D2 is diagonal, Theorem 4.1 holds for it too, and X = C gives a normal loop with the same ||W1 T_o|| as similarity.",
    "Scalar W1 = w(s) I: sigma_max(w T) >= |w| rho(T) with equality for normal T, so the unitary (similarity) loop attains the spectral-radius bound; any non-unitary X can only raise the norm (Theorem 4.3 holds).",
    "Non-scalar diagonal W1: Theorem 4.3 does NOT hold in general: a 2x2 counterexample (W1 = diag(10, 0.1), loci (2, 1)) has a non-normal loop with sigma_max(W1 T') = 0.688 vs 6.667 for the normal diagonal loop (see flexhex::control::robust module doc and tests/paper_chen2001_thm4_3.rs). The decoupled loop is optimal only among X upper triangular (loci kept in their channels).",
    "hinf_weighted_t_o are exact H-infinity norms (two-step Hamiltonian method on the state-space loop, balanced by an exact diagonal scaling; without it the |A| ~ 1e12 entries of the SI-unit loop wrecked the Hessenberg evaluation). hinf_weighted_t_o_grid are the log-grid peaks of the frequency-domain formula (lower bounds), hinf_weighted_t_o_dense_grid the peaks on a dense grid around the exact peak; the gaps are reported.",
    "J^T decoupler on uw: whether Lambda = T_y P T_u is diagonal depends on J^T J and ^B M_x being diagonal; see symmetry.jacobian_transpose.offdiag_d1_p_d2.",
];

/// Theorems 4.1/4.2 figures of one decoupler.
#[derive(Debug, Clone, PartialEq)]
pub struct DecouplerSymmetry {
    /// `similarity`, `congruence` or `jacobian_transpose`.
    pub name: String,
    /// The figures over the grid ([`decoupling_symmetry`]).
    pub figures: DecouplingSymmetry,
    /// `sigma_max(L_i)` per grid frequency, `L_i = K' P`.
    pub sigma_l_i: Vec<f64>,
    /// `sigma_max(L_o)` per grid frequency, `L_o = P K'`.
    pub sigma_l_o: Vec<f64>,
}

/// Theorem 4.3: the weighted loop `W1 X L_d X^-1 (I + ...)^-1` of one `X`.
#[derive(Debug, Clone, PartialEq)]
pub struct WeightedLoop {
    /// `similarity`, `jacobian_transpose`, `congruence_uw`, `congruence_variant`,
    /// `random_0`, ...
    pub name: String,
    /// `||W1 T_o||_inf`, exact (Hamiltonian method); the true norm is within
    /// `(1 + 2 tol)` of it.
    pub hinf: f64,
    /// Frequency of the exact peak (rad/s).
    pub peak_omega: f64,
    /// Peak of `sigma_max(W1 T_o)` over the log grid (a lower bound).
    pub grid_peak: f64,
    /// Frequency of the grid peak (rad/s).
    pub grid_peak_omega: f64,
    /// Peak over the dense grid around the exact peak frequency.
    pub dense_grid_peak: f64,
    /// The state-space loop `W1 M T M^-1` whose norm is computed.
    pub system: StateSpace<Continuous>,
}

/// The result of the Chapter 4 experiment.
#[derive(Debug, Clone, PartialEq)]
pub struct Ch4 {
    /// Crossover `wc` of the first channel (rad/s).
    pub crossover_rad_s: f64,
    /// Ratio of consecutive channel crossovers.
    pub channel_crossover_ratio: f64,
    /// The log grid (rad/s).
    pub omega: Vec<f64>,
    /// The weight `w(s) = 0.1 (s / wc + 1) / (s / (100 wc) + 1)`: its zero `wc` (rad/s).
    pub weight_zero_rad_s: f64,
    /// Its pole `100 wc` (rad/s).
    pub weight_pole_rad_s: f64,
    /// Theorems 4.1/4.2, per decoupler: similarity, congruence, jacobian_transpose.
    pub symmetry: Vec<DecouplerSymmetry>,
    /// Theorem 4.3, per `X`.
    pub loops: Vec<WeightedLoop>,
    /// Relative tolerance of the exact norms.
    pub hinf_tol: f64,
    /// max over loops of `(exact - grid) / exact`.
    pub grid_vs_exact_max_rel_gap: f64,
    /// max over loops of `|exact - dense grid| / exact`.
    pub dense_grid_vs_exact_max_rel_gap: f64,
    /// Lower bound `sup_w |w| max_i |t_i|` (spectral radius) on the grid, attained by normal
    /// loops.
    pub spectral_radius_bound: f64,
    /// The variant's relative strut stiffnesses.
    pub variant_stiffness_spread: [f64; 6],
}

fn to_c(m: &Matrix6) -> CMatrix {
    CMatrix::from_fn(6, 6, |i, j| Complex64::new(m[(i, j)], 0.0))
}

/// `k_i(j w)` of the six channels on the grid `omega`.
fn loci_samples(omega: &[f64], comps: &[Compensator]) -> Vec<DVector<Complex64>> {
    omega
        .iter()
        .map(|w| DVector::from_iterator(comps.len(), comps.iter().map(|c| c.freq(*w))))
        .collect()
}

/// Per-channel lead compensators for `Lambda = D1 P D2`: channel `i` has unit loop gain at
/// `wc spread^i` with the lead phase there.
fn channel_compensators(
    o: &Options,
    (mp, b, k): (&Matrix6, &Matrix6, &Matrix6),
    d1: &CMatrix,
    d2: &CMatrix,
    wc: f64,
) -> Result<Vec<Compensator>, ScenarioError> {
    let mut comps = Vec::with_capacity(6);
    for i in 0..6 {
        let wci = wc * o.channel_spread.powi(i as i32);
        let lead = Compensator::lead_at(wci, o.lead_phase_deg.to_radians())
            .map_err(e("channel design"))?;
        let p_i = joint_space_frf(mp, b, k, &[wci])
            .map_err(e("channel design"))?
            .into_iter()
            .next()
            .ok_or_else(|| e("channel design")("empty P at crossover"))?;
        let g = (d1 * p_i * d2)[(i, i)].norm();
        if g.is_nan() || g <= 0.0 {
            return Err(e("channel design")(format!(
                "channel {i}: zero plant gain at crossover"
            )));
        }
        comps.push(lead.clone().scaled(1.0 / g));
    }
    Ok(comps)
}

/// `diag(G_1, ..., G_k)` of SISO systems.
fn diag_ss(parts: &[StateSpace<Continuous>]) -> Result<StateSpace<Continuous>, ScenarioError> {
    let mut it = parts.iter();
    let mut acc = it
        .next()
        .ok_or_else(|| e("state space")("no channels"))?
        .clone();
    for p in it {
        acc = acc.append(p).map_err(e("state space"))?;
    }
    Ok(acc)
}

/// The weighted complementary sensitivity `W1 T`, `T = P K (I + P K)^-1`, of the
/// similarity-decoupled loop in state space: `P` the `f_m -> l` part (6 x 6) of
/// `JointSpaceModel::state_space`, `K = V diag(k_i) V^T`, `W1 = w(s) I`.
fn weighted_t_similarity(
    model: &JointSpaceModel,
    v: &Matrix6,
    comps: &[Compensator],
    w1: &Compensator,
) -> Result<StateSpace<Continuous>, ScenarioError> {
    let full = model.state_space().map_err(e("state space"))?;
    let p = StateSpace::<Continuous>::new(
        full.a.clone(),
        full.b.columns(0, 6).into_owned(),
        full.c.rows(0, 6).into_owned(),
        full.d.view((0, 0), (6, 6)).into_owned(),
    )
    .map_err(e("state space"))?;
    let kd = diag_ss(
        &comps
            .iter()
            .map(|c| c.to_state_space().map_err(e("state space")))
            .collect::<Result<Vec<_>, _>>()?,
    )?;
    let vd = DMatrix::from_fn(6, 6, |i, j| v[(i, j)]);
    let k = StateSpace::<Continuous>::new(
        kd.a.clone(),
        &kd.b * vd.transpose(),
        &vd * &kd.c,
        &vd * &kd.d * vd.transpose(),
    )
    .map_err(e("state space"))?;
    let t = k
        .series(&p)
        .map_err(e("state space"))?
        .feedback_unity()
        .map_err(e("state space"))?;
    let w = diag_ss(&vec![w1.to_state_space().map_err(e("state space"))?; 6])?;
    t.series(&w).map_err(e("state space"))
}

/// `M G M^-1` for a constant real `M` (input through `M^-1`, output through `M`).
fn similar(
    g: &StateSpace<Continuous>,
    m: &DMatrix<f64>,
) -> Result<StateSpace<Continuous>, ScenarioError> {
    let mi = m
        .clone()
        .try_inverse()
        .ok_or_else(|| e("state space")("transform X V^T singular"))?;
    StateSpace::<Continuous>::new(g.a.clone(), &g.b * &mi, m * &g.c, m * &g.d * &mi)
        .map_err(e("state space"))
}

/// The diagonal loop `L_d = diag(V^T P V) diag(k)` per frequency.
fn diagonal_loop(
    p: &[CMatrix],
    kd: &[DVector<Complex64>],
    v_t: &CMatrix,
    v: &CMatrix,
) -> Vec<DVector<Complex64>> {
    p.iter()
        .zip(kd)
        .map(|(pk, kk)| {
            let lam = v_t * pk * v;
            DVector::from_fn(6, |i, _| lam[(i, i)] * kk[i])
        })
        .collect()
}

/// Run the Chapter 4 experiment (one progress unit per exact norm).
///
/// # Errors
/// [`ScenarioError::Step`] when the model, a decoupler, a channel design, the state-space
/// construction, a grid or a norm fails (e.g. `grid < 2`, a singular `X`).
pub fn run(o: &Options, progress: &dyn Progress) -> Result<Ch4, ScenarioError> {
    let model = JointSpaceModel::new(&o.hexapod).map_err(e("model"))?;
    let (mp, b, k) = (model.mp, model.b, model.k);
    let d_min = mp.symmetric_eigen().eigenvalues.min();
    let k0 = k[(0, 0)];
    let wc = o.crossover_factor * (k0 / d_min).sqrt();
    let omega = log_grid(wc / 1e3, wc * 1e3, o.grid).map_err(e("grid"))?;
    let p = joint_space_frf(&mp, &b, &k, &omega).map_err(e("plant response"))?;

    let mut decs = Vec::new();
    for (name, m) in [
        ("similarity", Method::Similarity),
        ("congruence", Method::Congruence),
        ("jacobian_transpose", Method::JacobianTranspose),
    ] {
        let d = decouple(&model, m, Problem::Quiet, DecoupleOptions::default())
            .map_err(e("decoupling"))?;
        decs.push((name, to_c(&d.output_transform), to_c(&d.input_transform)));
    }

    // Theorems 4.1/4.2
    let mut symmetry = Vec::new();
    let mut designs = Vec::new();
    for (name, d1, d2) in &decs {
        let comps = channel_compensators(o, (&mp, &b, &k), d1, d2, wc)?;
        let kd = loci_samples(&omega, &comps);
        let s = decoupling_symmetry(&omega, &p, d1, d2, &kd).map_err(e("symmetry"))?;
        let (mut si, mut so) = (Vec::new(), Vec::new());
        for (pk, kk) in p.iter().zip(&kd) {
            let kp = d2 * CMatrix::from_diagonal(kk) * d1;
            si.push(sigma_max(&(&kp * pk)).map_err(e("symmetry"))?);
            so.push(sigma_max(&(pk * &kp)).map_err(e("symmetry"))?);
        }
        symmetry.push(DecouplerSymmetry {
            name: name.to_string(),
            figures: s,
            sigma_l_i: si,
            sigma_l_o: so,
        });
        designs.push((comps, kd));
    }

    // Theorem 4.3: loci of the similarity design, L_d = diag(V^T P V) diag(k)
    let (_, v_t, v) = &decs[0];
    let (comps_sim, kd_sim) = &designs[0];
    let l_d = diagonal_loop(&p, kd_sim, v_t, v);
    let w1c = Compensator::lead_lag(0.1, wc, 100.0 * wc).map_err(e("weight"))?;
    let w1 = Weight::Scalar(w1c.clone());
    let inv = |m: &CMatrix, what: &str| {
        m.clone()
            .try_inverse()
            .ok_or_else(|| e("transforms")(format!("{what} singular")))
    };
    let mut xs: Vec<(String, CMatrix)> = vec![("similarity".into(), v.clone())];
    // J^T: P K' = T_y^-1 (T_y P T_u) K T_y, X = T_y^-1
    xs.push(("jacobian_transpose".into(), inv(&decs[2].1, "J^T T_y")?));
    xs.push(("congruence_uw".into(), inv(&decs[1].1, "congruence T_y")?));
    // variant with non-identical struts: stiffness spread (B = alpha K, not needed here)
    let spread = o.variant_stiffness_spread;
    let k_var = Matrix6::from_diagonal(&nalgebra::Vector6::from_fn(|i, _| k0 * spread[i]));
    let (c_var, _) = congruence_transform(&mp, &k_var).map_err(e("transforms"))?;
    xs.push(("congruence_variant".into(), to_c(&c_var)));
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(o.seed);
    for r in 0..o.random_x {
        let x = CMatrix::from_fn(6, 6, |i, j| {
            let u: f64 = rng.random::<f64>() - 0.5;
            Complex64::new(if i == j { 1.0 } else { 0.0 } + u, 0.0)
        });
        xs.push((format!("random_{r}"), x));
    }
    // Exact norms of the state-space loops, X L_d X^-1 = M (P K_sim) M^-1 with M = X V^T.
    let v_re = Matrix6::from_fn(|i, j| v[(i, j)].re);
    let wt_sim = weighted_t_similarity(&model, &v_re, comps_sim, &w1c)?;
    progress.start("chen2001-ch4: H-inf norms", xs.len() as u64);
    let mut loops = Vec::with_capacity(xs.len());
    let (mut gap, mut dense_gap) = (0.0f64, 0.0f64);
    for (name, x) in xs {
        let pk =
            weighted_t_peak(&omega, &l_d, &x, &w1, WeightSide::Left).map_err(e("grid peak"))?;
        let m = DMatrix::from_fn(6, 6, |i, j| x[(i, j)].re)
            * DMatrix::from_fn(6, 6, |i, j| v_re[(j, i)]);
        let system = similar(&wt_sim, &m)?;
        let h = system.hinf_norm_tol(o.hinf_tol).map_err(e("H-inf norm"))?;
        let w_pk = 2.0 * std::f64::consts::PI * h.peak_frequency_hz;
        if !w_pk.is_finite() || w_pk <= 0.0 {
            return Err(e("H-inf norm")(format!(
                "{name}: exact peak at omega = {w_pk}"
            )));
        }
        // dense frequency-domain cross-check around the exact peak
        let dense =
            log_grid(w_pk / o.dense_span, w_pk * o.dense_span, o.dense_grid).map_err(e("grid"))?;
        let p_dense = joint_space_frf(&mp, &b, &k, &dense).map_err(e("plant response"))?;
        let l_dense = diagonal_loop(&p_dense, &loci_samples(&dense, comps_sim), v_t, v);
        let pd =
            weighted_t_peak(&dense, &l_dense, &x, &w1, WeightSide::Left).map_err(e("grid peak"))?;
        gap = gap.max((h.norm - pk.peak) / h.norm);
        dense_gap = dense_gap.max((h.norm - pd.peak).abs() / h.norm);
        loops.push(WeightedLoop {
            name,
            hinf: h.norm,
            peak_omega: w_pk,
            grid_peak: pk.peak,
            grid_peak_omega: pk.omega,
            dense_grid_peak: pd.peak,
            system,
        });
        progress.advance(1);
    }
    progress.finish();
    let mut bound = 0.0f64;
    for (w, l) in omega.iter().zip(&l_d) {
        let ww = w1c.freq(*w).norm();
        for li in l.iter() {
            bound = bound.max(ww * (li / (Complex64::new(1.0, 0.0) + li)).norm());
        }
    }
    Ok(Ch4 {
        crossover_rad_s: wc,
        channel_crossover_ratio: o.channel_spread,
        omega,
        weight_zero_rad_s: wc,
        weight_pole_rad_s: 100.0 * wc,
        symmetry,
        loops,
        hinf_tol: o.hinf_tol,
        grid_vs_exact_max_rel_gap: gap,
        dense_grid_vs_exact_max_rel_gap: dense_gap,
        spectral_radius_bound: bound,
        variant_stiffness_spread: spread,
    })
}
