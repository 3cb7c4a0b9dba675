//! Chen 2001 Sec. 3.4, Figure 3.2: the joint-space mass-inertia matrix `Mp` of the UW
//! hexapod ([`crate::reference::uw`]) identified from simulated experiments, LS (symmetric
//! Procrustes, "LS" in the dissertation) vs SPDE (eq. 3.11), 100 experiments by default:
//! absolute mean and standard deviation of the errors of the 21 independent entries. The
//! dissertation's claim: SPDE more precise for all 21.
//!
//! Each experiment: six independent 80 Hz band-limited noises (4th-order Butterworth, 4 N RMS
//! per voice coil, 5 kHz, [`Options::samples`] = 262,144 samples as the UW record) drive the
//! linear joint-space plant with the base stationary. `A` = strut-axis accelerations, `B` =
//! base forces (`A Mp ~ B`); both are measured with error, as the dissertation says
//! ("sampling and instrument noise in both A and B").
//!
//! **The noise levels, and why.** The dissertation's data are measured (PCB load cells,
//! Kistler accelerometers) and it states no noise level, so ours are a stated choice. What
//! decides the comparison is the errors-in-variables bias: with white noise of variance `s`
//! on each acceleration and `t` on each force, LS (symmetric Procrustes) is biased by `dX`
//! with `p0 dX + dX p0 = -2 s Mp` and SPDE by `(Mp p0) dX + dX (p0 Mp) = t I - s Mp^2`
//! (first order, `p0` the noise-free acceleration covariance; [`bias_theory`]), while both
//! scatter by about `sqrt(rho / N)` per entry (`rho` the relative noise power, `N` samples).
//! The main run takes the neutral assumption — the same relative measurement error on
//! forces and accelerations — at [`Options::main_snr_db`] = 40 dB (1 % RMS: sensor
//! electronics plus the cabling, mounting and unmodelled dynamics a real rig has and a
//! linear simulation does not), followed by the 16-bit ADCs of [`uw_chain`](crate::reference::uw_chain)
//! (+-200 N, +-50 m/s^2). Two sweeps on the same simulated experiments (re-measured from
//! their noise-free signals) show where the claim holds and where it does not:
//! * the same relative noise on both sides from 80 dB to 30 dB SNR (no ADC,
//!   [`Options::equal_sweep_db`]): at very high SNR the estimators differ by less than their
//!   scatter and the per-entry count drops below 21;
//! * at a force SNR of [`Options::main_snr_db`], the accelerometer noise from none to 10
//!   times the force's relative noise power ([`Options::acc_sweep_db`]): with clean
//!   accelerations LS is the better estimator (SPDE carries the force noise's bias `t I`, LS
//!   does not), as Chen 2001 says of Fig. 3.3 at STD{v_a} = 0.
//!
//! The measured biases are compared with the first-order theory ([`Condition`]). Noise is
//! white and Gaussian, scaled per experiment to the RMS (over the six struts) of that
//! experiment's noise-free signals.
//!
//! "More precise" per entry: smaller root mean square error `sqrt(mean^2 + std^2)`
//! ([`ErrorStats::rms`]); the counts by standard deviation alone and by absolute mean
//! alone are reported too ([`Counts`]).
//!
//! Experiment `k` draws its excitation seed, its plant noise seed and all its measurement
//! noise from [`experiment_rng`](crate::identify::monte_carlo::experiment_rng)`(seed, k)`,
//! conditions in the order of [`Outcome::conditions`]: results do not depend on the thread
//! count.

use super::{Progress, ScenarioError};
use crate::geometry::Hexapod;
use crate::identify::monte_carlo::{EntryErrorStats, entry_error_stats, run_range};
use crate::identify::{Gram, spde, symmetric_procrustes};
use crate::lti::solve_sylvester;
use crate::model::JointSpaceModel;
use crate::signal::excitation::{Amplitude, NoiseConfig, band_limited_noise};
use crate::sim::{ChainConfig, LinearPlant, run_experiment_with_truth};
use nalgebra::DMatrix;
use rand::RngExt;
use rand_distr::StandardNormal;

/// What is reproduced.
pub const SOURCE: &str = "Chen 2001, Sec. 3.4, Figure 3.2";
/// The plant and the measured signals.
pub const PLANT: &str = "uw preset, linear joint-space model (ZOH), base stationary; A = strut-axis accelerations, B = base forces";

/// The claim of Chen 2001 Sec. 3.4 this experiment tests.
pub const CLAIM: &str = "Compared with LS, SPDE provides more precise estimates for all 21 parameters (Chen 2001 Sec. 3.4)";

/// Parameters of the experiment; `Default` is the dissertation's setting with the noise
/// levels of the module doc.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Options {
    /// Seed of every random process (excitation, plant noise, measurement noise). Default 1.
    pub seed: u64,
    /// Monte Carlo experiments, at least 2 (a standard deviation). Default 100, as Fig. 3.2.
    pub experiments: usize,
    /// Samples per experiment at the chain's 5 kHz. Default 262,144 (52.4 s), the UW record
    /// length.
    pub samples: usize,
    /// RMS motor force per voice coil (N) of the band-limited excitation. Default 4, as the
    /// `chen2002-decoupling` reproduction.
    pub excitation_rms_n: f64,
    /// SNR (dB) of the main run, the same on forces and accelerations (relative noise power
    /// `10^(-snr/10)`), before the 16-bit ADCs. Default 40 dB.
    pub main_snr_db: f64,
    /// SNRs (dB) of the equal-noise sweep (same relative noise on both sides, no ADC).
    /// Default 80, 70, ..., 30 dB.
    pub equal_sweep_db: Vec<f64>,
    /// Accelerometer SNRs of the accelerometer sweep, as dB above the force SNR
    /// [`Options::main_snr_db`] (no ADC); `None` is noise-free. Default: relative noise power
    /// of A over B 0, 1e-3, 1e-2, 0.1, 0.5, 1, 4, 10 (none, 30, 20, 10, 3.0103, 0, -6.0206,
    /// -10 dB).
    pub acc_sweep_db: Vec<Option<f64>>,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            seed: 1,
            experiments: 100,
            samples: 262_144,
            excitation_rms_n: 4.0,
            main_snr_db: 40.0,
            equal_sweep_db: vec![80.0, 70.0, 60.0, 50.0, 40.0, 30.0],
            acc_sweep_db: vec![
                None,
                Some(30.0),
                Some(20.0),
                Some(10.0),
                Some(3.0103),
                Some(0.0),
                Some(-6.0206),
                Some(-10.0),
            ],
        }
    }
}

/// Which run a [`Condition`] belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Sweep {
    /// The main run: [`Options::main_snr_db`] on both sides, then the 16-bit ADCs.
    #[serde(rename = "main")]
    Main,
    /// The same relative noise on forces and accelerations ([`Options::equal_sweep_db`]).
    #[serde(rename = "equal relative noise")]
    EqualRelativeNoise,
    /// Force SNR [`Options::main_snr_db`], accelerometer noise swept
    /// ([`Options::acc_sweep_db`]).
    #[serde(rename = "accelerometer noise")]
    AccelerometerNoise,
}

impl Sweep {
    /// The sweep's name in reports: `main`, `equal relative noise`, `accelerometer noise`.
    pub fn as_str(self) -> &'static str {
        match self {
            Sweep::Main => "main",
            Sweep::EqualRelativeNoise => "equal relative noise",
            Sweep::AccelerometerNoise => "accelerometer noise",
        }
    }
}

/// Counts of the entries (of 21) where SPDE beats LS.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct Counts {
    /// Entries where SPDE's RMS error is smaller.
    pub by_rms: usize,
    /// Entries where SPDE's standard deviation is smaller.
    pub by_std: usize,
    /// Entries where SPDE's absolute mean error is smaller.
    pub by_abs_mean: usize,
}

/// One measurement condition and the comparison of the estimators under it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Condition {
    /// The run it belongs to.
    pub sweep: Sweep,
    /// SNR (dB) of the base forces; `None` = noise-free.
    pub force_snr_db: Option<f64>,
    /// SNR (dB) of the accelerations; `None` = noise-free.
    pub acc_snr_db: Option<f64>,
    /// Quantized with the chain's 16-bit ADCs after the noise.
    pub adc: bool,
    /// Force noise RMS (N): relative noise times the mean signal RMS over the experiments.
    pub force_noise_rms: f64,
    /// Acceleration noise RMS (m/s^2), likewise.
    pub acc_noise_rms: f64,
    /// `rho_a / rho_b`: relative noise power of A over that of B (`None` if B is
    /// noise-free).
    pub relative_noise_ratio: Option<f64>,
    /// `sqrt(rho_a N)`: LS's bias over the random spread, to first order.
    pub bias_over_spread: f64,
    /// Entries where SPDE is more precise.
    pub spde_more_precise: Counts,
    /// Mean over the 21 entries of LS RMS / SPDE RMS.
    pub mean_rms_ratio_ls_over_spde: f64,
    /// LS bias relative to the truth, `||mean(X_hat) - Mp||_F / ||Mp||_F`.
    pub ls_bias_rel: f64,
    /// SPDE bias relative to the truth, likewise.
    pub spde_bias_rel: f64,
    /// First-order errors-in-variables theory of the LS relative bias ([`bias_theory`]).
    pub ls_bias_theory: f64,
    /// First-order theory of the SPDE relative bias ([`bias_theory`]).
    pub spde_bias_theory: f64,
}

/// Error statistics of one estimator on one entry, over the experiments.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ErrorStats {
    /// `|mean(x_hat - x)|`, the "Mean{}" of Figure 3.2.
    pub abs_mean: f64,
    /// Sample standard deviation of `x_hat - x`, the "STD{}" of Figure 3.2.
    pub std: f64,
    /// Root mean square error `sqrt(abs_mean^2 + std^2)`.
    pub rms: f64,
}

impl From<&EntryErrorStats> for ErrorStats {
    fn from(s: &EntryErrorStats) -> Self {
        Self {
            abs_mean: s.abs_mean,
            std: s.std,
            rms: (s.abs_mean * s.abs_mean + s.std * s.std).sqrt(),
        }
    }
}

/// Error statistics of one entry `m_ij` (`i <= j`) in the main run.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Entry {
    /// Row `i`, 1-based.
    pub i: usize,
    /// Column `j >= i`, 1-based.
    pub j: usize,
    /// The true value (kg, kg m or kg m^2).
    pub truth: f64,
    /// Symmetric Procrustes ("LS" in Chen 2001).
    pub ls: ErrorStats,
    /// SPDE.
    pub spde: ErrorStats,
    /// SPDE's RMS error below LS's.
    pub spde_more_precise: bool,
}

/// The dissertation's claim ([`CLAIM`]), checked on the main run.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Claim {
    /// The claim, [`CLAIM`].
    pub statement: &'static str,
    /// The main run's counts.
    pub spde_more_precise: Counts,
    /// SPDE more precise (RMS) for all 21 entries.
    pub holds: bool,
}

/// The measurement noise of the main run.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct MainNoise {
    /// SNR of both sides (dB).
    pub snr_db: f64,
    /// Force noise RMS (N).
    pub force_noise_rms_n: f64,
    /// Acceleration noise RMS (m/s^2).
    pub acc_noise_rms_m_s2: f64,
    /// Force ADC step (N).
    pub force_adc_step_n: f64,
    /// Accelerometer ADC step (m/s^2).
    pub acc_adc_step_m_s2: f64,
    /// Mean over experiments and struts of the noise-free force RMS (N).
    pub force_signal_rms_n: f64,
    /// Likewise of the accelerations (m/s^2).
    pub acc_signal_rms_m_s2: f64,
    /// Force SNR including quantization (`q^2 / 12`), dB.
    pub force_snr_with_adc_db: f64,
    /// Acceleration SNR including quantization, dB.
    pub acc_snr_with_adc_db: f64,
}

/// The result of the reproduction (serialized as the
/// `fig3_2.json` of `flexhex reproduce chen2001-fig3.2`).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Outcome {
    /// What is reproduced: [`SOURCE`].
    pub source: &'static str,
    /// The options' seed.
    pub seed: u64,
    /// Experiments run.
    pub experiments: usize,
    /// Samples per experiment.
    pub samples_per_experiment: usize,
    /// Sample rate (Hz) of the chain.
    pub sample_rate_hz: f64,
    /// The excitation, in words.
    pub excitation: String,
    /// The plant and the measured signals, in words.
    pub plant: &'static str,
    /// The main run's noise.
    pub noise: MainNoise,
    /// The true `Mp` (6 x 6, kg; serialized as rows).
    #[serde(serialize_with = "super::serialize_rows")]
    pub mp_true: DMatrix<f64>,
    /// The 21 entries of the main run, upper triangle row by row (m11, m12, ..., m66).
    pub entries: Vec<Entry>,
    /// The claim, checked on the main run.
    pub claim: Claim,
    /// The main run and the two sweeps, on the same experiments, in this order.
    pub conditions: Vec<Condition>,
    /// Samples clipped by the DAC or an ADC, over all experiments and conditions.
    pub saturated_samples: usize,
}

/// One measurement condition to apply: noise relative to the signal RMS on each side.
#[derive(Clone, Copy)]
struct Spec {
    sweep: Sweep,
    force_snr_db: Option<f64>,
    acc_snr_db: Option<f64>,
    adc: bool,
}

/// Noise RMS as a fraction of the signal RMS, for an SNR in dB (`None`: noise-free).
fn rel(db: Option<f64>) -> f64 {
    db.map_or(0.0, |d| 10f64.powf(-d / 20.0))
}

fn specs(o: &Options) -> Vec<Spec> {
    let mut v = vec![Spec {
        sweep: Sweep::Main,
        force_snr_db: Some(o.main_snr_db),
        acc_snr_db: Some(o.main_snr_db),
        adc: true,
    }];
    v.extend(o.equal_sweep_db.iter().map(|&d| Spec {
        sweep: Sweep::EqualRelativeNoise,
        force_snr_db: Some(d),
        acc_snr_db: Some(d),
        adc: false,
    }));
    v.extend(o.acc_sweep_db.iter().map(|&d| Spec {
        sweep: Sweep::AccelerometerNoise,
        force_snr_db: Some(o.main_snr_db),
        acc_snr_db: d.map(|d| o.main_snr_db + d),
        adc: false,
    }));
    v
}

/// A 6 x 6 matrix as rows, the layout of a [`ExperimentResult`] in JSON.
pub type Rows6 = [[f64; 6]; 6];

fn rows6(m: &DMatrix<f64>) -> Rows6 {
    let mut r = [[0.0; 6]; 6];
    for (i, row) in r.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = m.get((i, j)).copied().unwrap_or(f64::NAN);
        }
    }
    r
}

fn matrix6(r: &Rows6) -> DMatrix<f64> {
    DMatrix::from_fn(6, 6, |i, j| r[i][j])
}

/// The LS and SPDE estimates of `Mp` (kg, rows) under one condition.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Estimates {
    /// Symmetric Procrustes ("LS").
    pub ls: Rows6,
    /// SPDE (eq. 3.11).
    pub spde: Rows6,
}

/// The raw result of one simulated experiment.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ExperimentResult {
    /// Per condition (in the order of [`Outcome::conditions`]): the estimates, `None` if an
    /// estimate failed.
    pub conditions: Vec<Option<Estimates>>,
    /// Noise-free acceleration covariance `A0^T A0 / N` (m^2/s^4, rows).
    pub cov_acc: Rows6,
    /// Noise-free force RMS over the struts (N).
    pub rms_force: f64,
    /// Noise-free acceleration RMS over the struts (m/s^2).
    pub rms_acc: f64,
    /// Samples clipped by the DAC or an ADC.
    pub saturated: usize,
}

fn counts(ls: &[ErrorStats], sd: &[ErrorStats]) -> Counts {
    let c = |f: fn(&ErrorStats) -> f64| ls.iter().zip(sd).filter(|(a, b)| f(b) < f(a)).count();
    Counts {
        by_rms: c(|s| s.rms),
        by_std: c(|s| s.std),
        by_abs_mean: c(|s| s.abs_mean),
    }
}

fn bias_rel(est: &[DMatrix<f64>], truth: &DMatrix<f64>) -> f64 {
    let mut m = DMatrix::zeros(truth.nrows(), truth.ncols());
    for e in est {
        m += e;
    }
    m /= est.len() as f64;
    (m - truth).norm() / truth.norm()
}

/// First-order bias of the estimators, relative, `||dX||_F / ||Mp||_F`, for white noise of
/// variance `s` per acceleration and `t` per force and the noise-free acceleration
/// covariance `p0` (n x n, m^2/s^4; `mp` n x n).
///
/// LS (symmetric Procrustes, `P X + X P = A^T B + B^T A` with `E[P] = N (p0 + s I)`,
/// `E[A^T B] = N p0 Mp`): `p0 dX + dX p0 = -2 s Mp`. SPDE (Chen 2001 eq. 3.11, `X P X = Q`,
/// `E[Q] = N (Mp p0 Mp + t I)`): `(Mp p0) dX + dX (p0 Mp) = t I - s Mp^2`. Both are Sylvester
/// equations, solved by [`solve_sylvester`].
///
/// # Errors
/// [`ScenarioError::Step`] (`bias theory`) if the Sylvester equation has no unique solution
/// (a singular noise-free acceleration covariance) or its input is not finite.
pub fn bias_theory(
    p0: &DMatrix<f64>,
    mp: &DMatrix<f64>,
    s: f64,
    t: f64,
    spde: bool,
) -> Result<f64, ScenarioError> {
    let n = mp.nrows();
    let (g, f, r) = if spde {
        (
            mp * p0,
            p0 * mp,
            DMatrix::<f64>::identity(n, n) * t - mp * mp * s,
        )
    } else {
        (p0.clone(), p0.clone(), mp * (-2.0 * s))
    };
    let dx = solve_sylvester(&g, &f, &r).map_err(ScenarioError::step("bias theory"))?;
    Ok(dx.norm() / mp.norm())
}

/// Run one experiment: simulate, then measure under every condition.
fn experiment(
    o: &Options,
    hex: &Hexapod,
    specs: &[Spec],
    rng: &mut rand::rngs::ChaCha8Rng,
) -> Result<ExperimentResult, String> {
    // The plant runs noise-free; every condition measures the true signals itself.
    let chain = ChainConfig {
        force_noise_rms: 0.0,
        acc_noise_rms: 0.0,
        ..crate::reference::uw_chain()
    };
    let adc = crate::reference::uw_chain();
    let rate = chain.sample_rate_hz;
    let exc = band_limited_noise(&NoiseConfig {
        samples: o.samples,
        rate_hz: rate,
        amplitude: Amplitude::Rms(o.excitation_rms_n),
        seed: rng.random::<u64>(),
        ..NoiseConfig::default()
    })
    .map_err(|e| e.to_string())?;
    let mut plant = LinearPlant::new(hex, 1.0 / rate).map_err(|e| e.to_string())?;
    let exp = run_experiment_with_truth(&mut plant, &exc.channels, &chain, rng.random::<u64>())
        .map_err(|e| e.to_string())?;
    let truth = &exp.truth;
    let n = exp.record.len();
    let rms = |c: &[Vec<f64>; 6]| {
        (c.iter()
            .map(|v| v.iter().map(|x| x * x).sum::<f64>())
            .sum::<f64>()
            / (6 * n) as f64)
            .sqrt()
    };
    let (rms_force, rms_acc) = (rms(&truth.fb), rms(&truth.acc));
    let mut cov_acc = DMatrix::<f64>::zeros(6, 6);
    for k in 0..n {
        for i in 0..6 {
            for j in 0..6 {
                cov_acc[(i, j)] += truth.acc[i][k] * truth.acc[j][k];
            }
        }
    }
    cov_acc /= n as f64;
    let mut conditions = Vec::with_capacity(specs.len());
    let mut saturated = 0;
    let (mut a, mut b) = ([0.0; 6], [0.0; 6]);
    for spec in specs {
        let sb = rel(spec.force_snr_db) * rms_force;
        let sa = rel(spec.acc_snr_db) * rms_acc;
        let mut g = Gram::new(6).map_err(|e| e.to_string())?;
        for k in 0..n {
            for s in 0..6 {
                a[s] = truth.acc[s][k] + sa * rng.sample::<f64, _>(StandardNormal);
                b[s] = truth.fb[s][k] + sb * rng.sample::<f64, _>(StandardNormal);
                if spec.adc {
                    let (qa, ca) = adc.acc_adc.apply(a[s]);
                    let (qb, cb) = adc.force_adc.apply(b[s]);
                    a[s] = qa;
                    b[s] = qb;
                    saturated += usize::from(ca) + usize::from(cb);
                }
            }
            g.push(&a, &b).map_err(|e| e.to_string())?;
        }
        conditions.push(match (symmetric_procrustes(&g), spde(&g)) {
            (Ok(l), Ok(s)) => Some(Estimates {
                ls: rows6(&l.x),
                spde: rows6(&s.x),
            }),
            _ => None,
        });
    }
    Ok(ExperimentResult {
        conditions,
        cov_acc: rows6(&cov_acc),
        rms_force,
        rms_acc,
        saturated: saturated + exp.record.clips.map_or(0, |c| c.total()),
    })
}

fn check(o: &Options) -> Result<usize, ScenarioError> {
    if o.experiments < 2 {
        return Err(ScenarioError::option(
            "--experiments",
            format!(
                "{}: at least 2 are needed for a standard deviation",
                o.experiments
            ),
        ));
    }
    Ok(o.experiments)
}

/// Run the simulated experiments `range` (0-based, of `o.experiments`; indices past it are
/// not run) in parallel, reported to `progress` as one stage of `range.len()` units, each
/// measured under every condition.
///
/// # Errors
/// [`ScenarioError::Option`] for `--experiments` below 2; [`ScenarioError::Step`] for a
/// failing simulation (`experiment`).
pub fn run_experiments(
    o: &Options,
    range: std::ops::Range<usize>,
    progress: &dyn Progress,
) -> Result<Vec<ExperimentResult>, ScenarioError> {
    let total = check(o)?;
    let range = range.start.min(total)..range.end.min(total);
    let hex = crate::reference::uw();
    let specs = specs(o);
    progress.start("chen2001-fig3.2 experiments", range.len() as u64);
    let results = run_range(
        o.seed,
        range,
        |_, rng| experiment(o, &hex, &specs, rng),
        || progress.advance(1),
    );
    progress.finish();
    results
        .into_iter()
        .collect::<Result<_, _>>()
        .map_err(ScenarioError::step("experiment"))
}

/// Run the reproduction: `o.experiments` simulated experiments (in parallel, reported to
/// `progress` as one stage of `o.experiments` units), each measured under every condition,
/// then the statistics of the 21 entries per condition and the first-order bias theory:
/// [`summarize`]`(`[`run_experiments`]`(all))`.
///
/// # Errors
/// [`ScenarioError::Option`] for `--experiments` below 2; [`ScenarioError::Step`] for a
/// failing simulation (`experiment`), a condition where fewer than two experiments gave
/// estimates (`estimates`), or the bias theory (`bias theory`).
pub fn run(o: &Options, progress: &dyn Progress) -> Result<Outcome, ScenarioError> {
    let total = check(o)?;
    summarize(o, run_experiments(o, 0..total, progress)?)
}

/// The statistics of the 21 entries per condition and the first-order bias theory from the
/// results of all `o.experiments` experiments, in experiment order.
///
/// # Errors
/// [`ScenarioError::Option`] for `--experiments` below 2; [`ScenarioError::Step`] if
/// `results` does not hold one result per experiment (`merge`), a condition where fewer
/// than two experiments gave estimates (`estimates`), or the bias theory (`bias theory`).
pub fn summarize(o: &Options, outcomes: Vec<ExperimentResult>) -> Result<Outcome, ScenarioError> {
    let total = check(o)?;
    if outcomes.len() != total {
        return Err(ScenarioError::Step {
            step: "merge".into(),
            message: format!(
                "{} experiment results, the study has {total}",
                outcomes.len()
            ),
        });
    }
    let hex = crate::reference::uw();
    let mp6 = JointSpaceModel::new(&hex)
        .map_err(ScenarioError::step("model"))?
        .mp;
    let mp = DMatrix::from_fn(6, 6, |i, j| mp6[(i, j)]);
    let adc = crate::reference::uw_chain();
    let rate = adc.sample_rate_hz;
    let specs = specs(o);
    let ne = outcomes.len() as f64;
    let force_rms = outcomes.iter().map(|o| o.rms_force).sum::<f64>() / ne;
    let acc_rms = outcomes.iter().map(|o| o.rms_acc).sum::<f64>() / ne;
    let mut cov_acc = DMatrix::<f64>::zeros(6, 6);
    for o in &outcomes {
        cov_acc += matrix6(&o.cov_acc);
    }
    cov_acc /= ne;

    let mut conditions = Vec::with_capacity(specs.len());
    let mut main = None;
    for (c, spec) in specs.iter().enumerate() {
        let pairs: Vec<&Estimates> = outcomes
            .iter()
            .filter_map(|o| o.conditions.get(c).and_then(|p| p.as_ref()))
            .collect();
        if pairs.len() < 2 {
            return Err(ScenarioError::Step {
                step: "estimates".into(),
                message: format!(
                    "condition {} (force SNR {:?} dB, acceleration SNR {:?} dB): only {} experiments gave estimates",
                    spec.sweep.as_str(),
                    spec.force_snr_db,
                    spec.acc_snr_db,
                    pairs.len()
                ),
            });
        }
        let l: Vec<DMatrix<f64>> = pairs.iter().map(|p| matrix6(&p.ls)).collect();
        let s: Vec<DMatrix<f64>> = pairs.iter().map(|p| matrix6(&p.spde)).collect();
        let ls_c: Vec<ErrorStats> = entry_error_stats(&l, &mp)
            .iter()
            .map(ErrorStats::from)
            .collect();
        let sd_c: Vec<ErrorStats> = entry_error_stats(&s, &mp)
            .iter()
            .map(ErrorStats::from)
            .collect();
        let ratio = ls_c
            .iter()
            .zip(&sd_c)
            .map(|(a, b)| a.rms / b.rms)
            .sum::<f64>()
            / ls_c.len() as f64;
        let (ra, rb) = (rel(spec.acc_snr_db).powi(2), rel(spec.force_snr_db).powi(2));
        conditions.push(Condition {
            sweep: spec.sweep,
            force_snr_db: spec.force_snr_db,
            acc_snr_db: spec.acc_snr_db,
            adc: spec.adc,
            force_noise_rms: rel(spec.force_snr_db) * force_rms,
            acc_noise_rms: rel(spec.acc_snr_db) * acc_rms,
            relative_noise_ratio: (rb > 0.0).then(|| ra / rb),
            bias_over_spread: (ra * o.samples as f64).sqrt(),
            spde_more_precise: counts(&ls_c, &sd_c),
            mean_rms_ratio_ls_over_spde: ratio,
            ls_bias_rel: bias_rel(&l, &mp),
            spde_bias_rel: bias_rel(&s, &mp),
            ls_bias_theory: bias_theory(&cov_acc, &mp, ra * acc_rms * acc_rms, 0.0, false)?,
            spde_bias_theory: bias_theory(
                &cov_acc,
                &mp,
                ra * acc_rms * acc_rms,
                rb * force_rms * force_rms,
                true,
            )?,
        });
        if c == 0 {
            main = Some((ls_c, sd_c));
        }
    }
    let (ls_stats, sd_stats) = main.ok_or_else(|| ScenarioError::Step {
        step: "estimates".into(),
        message: "no main condition".into(),
    })?;
    let mut entries = Vec::with_capacity(21);
    let mut idx = 0;
    for i in 0..6 {
        for j in i..6 {
            if let (Some(l), Some(s)) = (ls_stats.get(idx), sd_stats.get(idx)) {
                entries.push(Entry {
                    i: i + 1,
                    j: j + 1,
                    truth: mp[(i, j)],
                    ls: *l,
                    spde: *s,
                    spde_more_precise: s.rms < l.rms,
                });
            }
            idx += 1;
        }
    }
    let claim_counts = counts(&ls_stats, &sd_stats);
    let noise_config = NoiseConfig::default();

    let r = rel(Some(o.main_snr_db));
    let qf = adc.force_adc.step();
    let qa = adc.acc_adc.step();
    let with_q =
        |sig: f64, q: f64| 20.0 * (sig / ((r * sig).powi(2) + q * q / 12.0).sqrt()).log10();
    let noise = MainNoise {
        snr_db: o.main_snr_db,
        force_noise_rms_n: r * force_rms,
        acc_noise_rms_m_s2: r * acc_rms,
        force_adc_step_n: qf,
        acc_adc_step_m_s2: qa,
        force_signal_rms_n: force_rms,
        acc_signal_rms_m_s2: acc_rms,
        force_snr_with_adc_db: with_q(force_rms, qf),
        acc_snr_with_adc_db: with_q(acc_rms, qa),
    };
    Ok(Outcome {
        source: SOURCE,
        seed: o.seed,
        experiments: o.experiments,
        samples_per_experiment: o.samples,
        sample_rate_hz: rate,
        excitation: format!(
            "6 independent Gaussian noises, {}th-order Butterworth low-pass {} Hz, {} N RMS per voice coil",
            noise_config.order, noise_config.cutoff_hz, o.excitation_rms_n
        ),
        plant: PLANT,
        noise,
        mp_true: mp,
        entries,
        claim: Claim {
            statement: CLAIM,
            spde_more_precise: claim_counts,
            holds: claim_counts.by_rms == 21,
        },
        conditions,
        saturated_samples: outcomes.iter().map(|o| o.saturated).sum(),
    })
}

crate::scenario::shard::impl_monte_carlo!("chen2001-fig3.2");
