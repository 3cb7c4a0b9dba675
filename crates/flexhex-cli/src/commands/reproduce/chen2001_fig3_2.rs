//! `flexhex reproduce chen2001-fig3.2`: Chen 2001 Sec. 3.4, Figure 3.2 — the joint-space
//! mass-inertia matrix `Mp` of the UW hexapod (the `uw` preset) identified from simulated
//! experiments, LS (symmetric Procrustes, "LS" in the dissertation) vs SPDE (eq. 3.11),
//! 100 experiments (`--experiments`): absolute mean and standard deviation of the errors of
//! the 21 independent entries. The dissertation's claim: SPDE more precise for all 21.
//!
//! Each experiment: six independent 80 Hz band-limited noises (4th-order Butterworth, 4 N RMS
//! per voice coil, 5 kHz, [`SAMPLES`] = 262,144 samples as the UW record) drive the linear
//! joint-space plant with the base stationary. `A` = strut-axis accelerations, `B` = base
//! forces (`A Mp ~ B`); both are measured with error, as the dissertation says ("sampling and
//! instrument noise in both A and B").
//!
//! **The noise levels, and why.** The dissertation's data are measured (PCB load cells,
//! Kistler accelerometers) and it states no noise level, so ours are a stated choice. What
//! decides the comparison is the errors-in-variables bias: with white noise of variance `s`
//! on each acceleration and `t` on each force, LS (symmetric Procrustes) is biased by `dX`
//! with `p0 dX + dX p0 = -2 s Mp` and SPDE by `(Mp p0) dX + dX (p0 Mp) = t I - s Mp^2`
//! (first order, `p0` the noise-free acceleration covariance; [`bias_theory`]), while both
//! scatter by about `sqrt(rho / N)` per entry (`rho` the relative noise power, `N` samples).
//! The main run takes the neutral assumption — the same relative measurement error on
//! forces and accelerations — at [`MAIN_SNR_DB`] = 40 dB (1 % RMS: sensor electronics plus
//! the cabling, mounting and unmodelled dynamics a real rig has and a linear simulation does
//! not), followed by the 16-bit ADCs of [`ChainConfig::new`] (+-200 N, +-50 m/s^2). Two
//! sweeps on the same simulated experiments (re-measured from their noise-free signals) show
//! where the claim holds and where it does not:
//! * the same relative noise on both sides from 80 dB to 30 dB SNR (no ADC): at very high SNR
//!   the estimators differ by less than their scatter and the per-entry count drops below 21;
//! * at a force SNR of [`MAIN_SNR_DB`], the accelerometer noise from none to 10 times the
//!   force's relative noise power: with clean accelerations LS is the better estimator (SPDE
//!   carries the force noise's bias `t I`, LS does not), as Chen 2001 says of Fig. 3.3 at
//!   STD{v_a} = 0.
//!
//! The measured biases are compared with the first-order theory in the table. Noise is
//! white and Gaussian, scaled per experiment to the RMS (over the six struts) of that
//! experiment's noise-free signals.
//!
//! "More precise" per entry: smaller root mean square error `sqrt(mean^2 + std^2)`; the counts
//! by standard deviation alone and by absolute mean alone are reported too. Writes
//! `fig3_2.json` and `fig3_2.svg` into `--out`.

use super::Args;
use crate::error::{CliError, CliResult};
use crate::output::{to_json, write_json};
use crate::plot::{Panel, Series, Style, write_svg};
use flexhex::identify::monte_carlo::{EntryErrorStats, entry_error_stats, run as mc_run};
use flexhex::identify::{Gram, spde, symmetric_procrustes};
use flexhex::model::JointSpaceModel;
use flexhex::signal::excitation::{Amplitude, NoiseConfig, band_limited_noise};
use flexhex::sim::{ChainConfig, LinearPlant, run_experiment_with_truth};
use nalgebra::DMatrix;
use rand::RngExt;
use rand_distr::StandardNormal;

/// Samples per experiment: 262,144 (52.4 s at 5 kHz), the UW record length.
pub const SAMPLES: usize = 262_144;
/// RMS motor force per voice coil (N), as the `chen2002-decoupling` scenario.
const EXCITATION_RMS_N: f64 = 4.0;
/// SNR (dB) of the main run, the same on forces and accelerations (relative noise power
/// `10^(-5)`); see the module doc.
pub const MAIN_SNR_DB: f64 = 40.0;
/// SNRs (dB) of the equal-noise sweep.
const EQUAL_SWEEP_DB: [f64; 6] = [80.0, 70.0, 60.0, 50.0, 40.0, 30.0];
/// Accelerometer SNRs of the accelerometer sweep, as dB above the force SNR
/// [`MAIN_SNR_DB`] (relative noise power of A over B: 0, 1e-3, 1e-2, 0.1, 0.5, 1, 4, 10);
/// `None` is noise-free.
const ACC_SWEEP_DB: [Option<f64>; 8] = [
    None,
    Some(30.0),
    Some(20.0),
    Some(10.0),
    Some(3.0103),
    Some(0.0),
    Some(-6.0206),
    Some(-10.0),
];

/// One measurement condition: noise relative to the signal RMS on each side.
#[derive(Clone, Copy)]
struct Spec {
    sweep: &'static str,
    /// Force SNR (dB); `None` = noise-free.
    force_snr_db: Option<f64>,
    acc_snr_db: Option<f64>,
    /// Quantize with the chain's 16-bit ADCs after the noise.
    adc: bool,
}

impl Spec {
    /// Noise RMS as a fraction of the signal RMS.
    fn rel(db: Option<f64>) -> f64 {
        db.map_or(0.0, |d| 10f64.powf(-d / 20.0))
    }
}

fn specs() -> Vec<Spec> {
    let mut v = vec![Spec {
        sweep: "main",
        force_snr_db: Some(MAIN_SNR_DB),
        acc_snr_db: Some(MAIN_SNR_DB),
        adc: true,
    }];
    v.extend(EQUAL_SWEEP_DB.iter().map(|&d| Spec {
        sweep: "equal relative noise",
        force_snr_db: Some(d),
        acc_snr_db: Some(d),
        adc: false,
    }));
    v.extend(ACC_SWEEP_DB.iter().map(|&d| Spec {
        sweep: "accelerometer noise",
        force_snr_db: Some(MAIN_SNR_DB),
        acc_snr_db: d.map(|d| MAIN_SNR_DB + d),
        adc: false,
    }));
    v
}

#[derive(serde::Serialize, Clone, Copy)]
struct Stats {
    abs_mean: f64,
    std: f64,
    /// sqrt(mean^2 + std^2).
    rms: f64,
}

impl From<&EntryErrorStats> for Stats {
    fn from(s: &EntryErrorStats) -> Self {
        Self {
            abs_mean: s.abs_mean,
            std: s.std,
            rms: (s.abs_mean * s.abs_mean + s.std * s.std).sqrt(),
        }
    }
}

#[derive(serde::Serialize)]
struct Entry {
    /// 1-based row and column (`m_ij`, i <= j).
    i: usize,
    j: usize,
    truth: f64,
    /// Symmetric Procrustes ("LS" in Chen 2001).
    ls: Stats,
    spde: Stats,
    /// SPDE's RMS error below LS's.
    spde_more_precise: bool,
}

#[derive(serde::Serialize)]
struct Counts {
    /// Entries (of 21) where SPDE's RMS error is smaller.
    by_rms: usize,
    /// Entries where SPDE's standard deviation is smaller.
    by_std: usize,
    /// Entries where SPDE's absolute mean error is smaller.
    by_abs_mean: usize,
}

#[derive(serde::Serialize)]
struct Condition {
    sweep: &'static str,
    /// SNR (dB) of the base forces and of the accelerations; `null` = noise-free.
    force_snr_db: Option<f64>,
    acc_snr_db: Option<f64>,
    adc: bool,
    /// Mean noise RMS (N, m/s^2), over the experiments.
    force_noise_rms: f64,
    acc_noise_rms: f64,
    /// rho_a / rho_b: relative noise power of A over that of B (`null` if B is noise-free).
    relative_noise_ratio: Option<f64>,
    /// sqrt(rho_a N): LS's bias over the random spread, to first order.
    bias_over_spread: f64,
    spde_more_precise: Counts,
    /// Mean over the 21 entries of LS RMS / SPDE RMS.
    mean_rms_ratio_ls_over_spde: f64,
    /// Bias relative to the truth: ||mean(X_hat) - Mp||_F / ||Mp||_F, LS and SPDE.
    ls_bias_rel: f64,
    spde_bias_rel: f64,
    /// First-order errors-in-variables theory of the same relative bias ([`bias_theory`]).
    ls_bias_theory: f64,
    spde_bias_theory: f64,
}

#[derive(serde::Serialize)]
struct Noise {
    /// SNR of both sides in the main run (dB).
    snr_db: f64,
    force_noise_rms_n: f64,
    acc_noise_rms_m_s2: f64,
    force_adc_step_n: f64,
    acc_adc_step_m_s2: f64,
    /// Mean over experiments and struts of the noise-free signal RMS.
    force_signal_rms_n: f64,
    acc_signal_rms_m_s2: f64,
    /// Including quantization (q^2 / 12).
    force_snr_with_adc_db: f64,
    acc_snr_with_adc_db: f64,
}

#[derive(serde::Serialize)]
struct Claim {
    statement: &'static str,
    spde_more_precise: Counts,
    holds: bool,
}

#[derive(serde::Serialize)]
struct Table {
    target: &'static str,
    source: &'static str,
    seed: u64,
    experiments: usize,
    samples_per_experiment: usize,
    sample_rate_hz: f64,
    excitation: &'static str,
    plant: &'static str,
    noise: Noise,
    mp_true: Vec<Vec<f64>>,
    entries: Vec<Entry>,
    claim: Claim,
    /// The main run and the two sweeps, on the same experiments.
    conditions: Vec<Condition>,
    saturated_samples: usize,
}

struct Outcome {
    /// Per condition of [`specs`]: (LS, SPDE), `None` if an estimate failed.
    conditions: Vec<Option<(DMatrix<f64>, DMatrix<f64>)>>,
    /// Noise-free acceleration covariance `A0^T A0 / N` (m^2/s^4).
    cov_acc: DMatrix<f64>,
    /// Noise-free RMS over the struts (force, acceleration).
    rms_force: f64,
    rms_acc: f64,
    saturated: usize,
}

fn err<E: std::fmt::Display>(e: E) -> CliError {
    CliError::runtime(format!("reproduce chen2001-fig3.2: {e}"))
}

fn counts(ls: &[Stats], sd: &[Stats]) -> Counts {
    let c = |f: fn(&Stats) -> f64| ls.iter().zip(sd).filter(|(a, b)| f(b) < f(a)).count();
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
/// covariance `p0`. LS (symmetric Procrustes, `P X + X P = A^T B + B^T A` with
/// `E[P] = N (p0 + s I)`, `E[A^T B] = N p0 Mp`): `p0 dX + dX p0 = -2 s Mp`. SPDE
/// (`X P X = Q`, `E[Q] = N (Mp p0 Mp + t I)`): `(Mp p0) dX + dX (p0 Mp) = t I - s Mp^2`.
/// Solved as a 36 x 36 Kronecker system (a reporting aid, not a hot path).
fn bias_theory(p0: &DMatrix<f64>, mp: &DMatrix<f64>, s: f64, t: f64, spde: bool) -> CliResult<f64> {
    let n = mp.nrows();
    let eye = DMatrix::<f64>::identity(n, n);
    let (g, f, r) = if spde {
        (mp * p0, p0 * mp, &eye * t - mp * mp * s)
    } else {
        (p0.clone(), p0.clone(), mp * (-2.0 * s))
    };
    // vec(G dX + dX F) = (I kron G + F^T kron I) vec(dX), column-major vec.
    let k = eye.kronecker(&g) + f.transpose().kronecker(&eye);
    let rhs = DMatrix::from_column_slice(n * n, 1, r.as_slice());
    let dx = k.lu().solve(&rhs).ok_or_else(|| {
        err("bias theory: singular Sylvester system (noise-free acceleration covariance)")
    })?;
    Ok(dx.norm() / mp.norm())
}

/// Run the reproduction.
///
/// # Errors
/// `--experiments` below 2 ([`CliError::Input`]); a failing simulation or estimate, or IO
/// ([`CliError::Runtime`]).
pub fn run(args: &Args) -> CliResult<()> {
    let experiments = args.experiments.unwrap_or(100);
    if experiments < 2 {
        return Err(CliError::input(format!(
            "reproduce chen2001-fig3.2: --experiments {experiments}: at least 2 are needed for a standard deviation"
        )));
    }
    let hex = flexhex::reference::uw();
    let mp6 = JointSpaceModel::new(&hex).map_err(err)?.mp;
    let mp = DMatrix::from_fn(6, 6, |i, j| mp6[(i, j)]);
    // The plant runs noise-free; every condition measures the true signals itself.
    let chain = ChainConfig {
        force_noise_rms: 0.0,
        acc_noise_rms: 0.0,
        ..flexhex::reference::uw_chain()
    };
    let adc = flexhex::reference::uw_chain();
    let rate = chain.sample_rate_hz;
    let specs = specs();

    let bar = super::experiments_bar("chen2001-fig3.2", experiments);
    // Experiment k draws its excitation seed and all its measurement noise from
    // experiment_rng(seed, k), conditions in the order of specs().
    let results = mc_run(
        args.seed,
        experiments,
        |_, rng| -> Result<Outcome, String> {
            let exc = band_limited_noise(&NoiseConfig {
                samples: SAMPLES,
                rate_hz: rate,
                amplitude: Amplitude::Rms(EXCITATION_RMS_N),
                seed: rng.random::<u64>(),
                ..NoiseConfig::default()
            })
            .map_err(|e| e.to_string())?;
            let mut plant = LinearPlant::new(&hex, 1.0 / rate).map_err(|e| e.to_string())?;
            let exp =
                run_experiment_with_truth(&mut plant, &exc.channels, &chain, rng.random::<u64>())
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
            for spec in &specs {
                let sb = Spec::rel(spec.force_snr_db) * rms_force;
                let sa = Spec::rel(spec.acc_snr_db) * rms_acc;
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
                    (Ok(l), Ok(s)) => Some((l.x, s.x)),
                    _ => None,
                });
            }
            Ok(Outcome {
                conditions,
                cov_acc,
                rms_force,
                rms_acc,
                saturated: saturated + exp.record.clips.map_or(0, |c| c.total()),
            })
        },
        || bar.inc(1),
    );
    bar.finish_and_clear();
    let outcomes: Vec<Outcome> = results.into_iter().collect::<Result<_, _>>().map_err(err)?;
    let ne = outcomes.len() as f64;
    let force_rms = outcomes.iter().map(|o| o.rms_force).sum::<f64>() / ne;
    let acc_rms = outcomes.iter().map(|o| o.rms_acc).sum::<f64>() / ne;
    let mut cov_acc = DMatrix::<f64>::zeros(6, 6);
    for o in &outcomes {
        cov_acc += &o.cov_acc;
    }
    cov_acc /= ne;

    let mut conditions = Vec::with_capacity(specs.len());
    let mut main = None;
    for (c, spec) in specs.iter().enumerate() {
        let pairs: Vec<&(DMatrix<f64>, DMatrix<f64>)> = outcomes
            .iter()
            .filter_map(|o| o.conditions.get(c).and_then(|p| p.as_ref()))
            .collect();
        if pairs.len() < 2 {
            return Err(err(format!(
                "condition {} (force SNR {:?} dB, acceleration SNR {:?} dB): only {} experiments gave estimates",
                spec.sweep,
                spec.force_snr_db,
                spec.acc_snr_db,
                pairs.len()
            )));
        }
        let l: Vec<DMatrix<f64>> = pairs.iter().map(|p| p.0.clone()).collect();
        let s: Vec<DMatrix<f64>> = pairs.iter().map(|p| p.1.clone()).collect();
        let ls_c: Vec<Stats> = entry_error_stats(&l, &mp).iter().map(Stats::from).collect();
        let sd_c: Vec<Stats> = entry_error_stats(&s, &mp).iter().map(Stats::from).collect();
        let ratio = ls_c
            .iter()
            .zip(&sd_c)
            .map(|(a, b)| a.rms / b.rms)
            .sum::<f64>()
            / ls_c.len() as f64;
        let (ra, rb) = (
            Spec::rel(spec.acc_snr_db).powi(2),
            Spec::rel(spec.force_snr_db).powi(2),
        );
        conditions.push(Condition {
            sweep: spec.sweep,
            force_snr_db: spec.force_snr_db,
            acc_snr_db: spec.acc_snr_db,
            adc: spec.adc,
            force_noise_rms: Spec::rel(spec.force_snr_db) * force_rms,
            acc_noise_rms: Spec::rel(spec.acc_snr_db) * acc_rms,
            relative_noise_ratio: (rb > 0.0).then(|| ra / rb),
            bias_over_spread: (ra * SAMPLES as f64).sqrt(),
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
    let (ls_stats, sd_stats) = main.ok_or_else(|| err("no main condition"))?;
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
    let main_counts = counts(&ls_stats, &sd_stats);
    let holds = main_counts.by_rms == 21;

    let rel = Spec::rel(Some(MAIN_SNR_DB));
    let qf = adc.force_adc.step();
    let qa = adc.acc_adc.step();
    let with_q =
        |sig: f64, q: f64| 20.0 * (sig / ((rel * sig).powi(2) + q * q / 12.0).sqrt()).log10();
    let noise = Noise {
        snr_db: MAIN_SNR_DB,
        force_noise_rms_n: rel * force_rms,
        acc_noise_rms_m_s2: rel * acc_rms,
        force_adc_step_n: qf,
        acc_adc_step_m_s2: qa,
        force_signal_rms_n: force_rms,
        acc_signal_rms_m_s2: acc_rms,
        force_snr_with_adc_db: with_q(force_rms, qf),
        acc_snr_with_adc_db: with_q(acc_rms, qa),
    };

    let table = Table {
        target: "chen2001-fig3.2",
        source: "Chen 2001, Sec. 3.4, Figure 3.2",
        seed: args.seed,
        experiments,
        samples_per_experiment: SAMPLES,
        sample_rate_hz: rate,
        excitation: "6 independent Gaussian noises, 4th-order Butterworth low-pass 80 Hz, 4 N RMS per voice coil",
        plant: "uw preset, linear joint-space model (ZOH), base stationary; A = strut-axis accelerations, B = base forces",
        noise,
        mp_true: crate::output::rows(&mp),
        entries,
        claim: Claim {
            statement: "Compared with LS, SPDE provides more precise estimates for all 21 parameters (Chen 2001 Sec. 3.4)",
            spde_more_precise: main_counts,
            holds,
        },
        conditions,
        saturated_samples: outcomes.iter().map(|o| o.saturated).sum(),
    };

    let json_path = args.out.join("fig3_2.json");
    let svg_path = args.out.join("fig3_2.svg");
    let x: Vec<f64> = (1..=table.entries.len()).map(|k| k as f64).collect();
    let col = |f: &dyn Fn(&Entry) -> f64| -> Vec<f64> { table.entries.iter().map(f).collect() };
    let mut panels = Vec::new();
    for (what, pick) in [
        ("Mean", (|s: &Stats| s.abs_mean) as fn(&Stats) -> f64),
        ("STD", |s: &Stats| s.std),
    ] {
        panels.push(Panel {
            title: format!(
                "{what}{{error}} of the 21 entries of Mp (m11, m12, ..., m66), kg; {} experiments",
                experiments
            ),
            x_label: "entry (upper triangle, row by row)".into(),
            y_label: format!("{what} error (kg)"),
            log_x: false,
            log_y: true,
            series: vec![
                Series {
                    label: "LS (symmetric Procrustes)".into(),
                    x: x.clone(),
                    y: col(&|e| pick(&e.ls)),
                    style: Style::Markers,
                },
                Series {
                    label: "SPDE".into(),
                    x: x.clone(),
                    y: col(&|e| pick(&e.spde)),
                    style: Style::Markers,
                },
            ],
        });
    }
    let sweep_panel =
        |name: &str, title: String, x_label: &str, x_of: &dyn Fn(&Condition) -> f64| {
            let pts: Vec<&Condition> = table
                .conditions
                .iter()
                .filter(|c| c.sweep == name)
                .collect();
            Panel {
                title,
                x_label: x_label.into(),
                y_label: "entries (of 21)".into(),
                log_x: name == "accelerometer noise",
                log_y: false,
                series: vec![Series {
                    label: "SPDE more precise (RMS)".into(),
                    x: pts.iter().map(|c| x_of(c)).collect(),
                    y: pts
                        .iter()
                        .map(|c| c.spde_more_precise.by_rms as f64)
                        .collect(),
                    style: Style::Line,
                }],
            }
        };
    panels.push(sweep_panel(
        "equal relative noise",
        "same relative noise on forces and accelerations: entries where SPDE is more precise"
            .into(),
        "SNR of both (dB)",
        &|c| c.force_snr_db.unwrap_or(f64::NAN),
    ));
    panels.push(sweep_panel(
        "accelerometer noise",
        format!(
            "force SNR {MAIN_SNR_DB} dB: entries where SPDE is more precise vs accelerometer noise (noise-free A: see JSON)"
        ),
        "relative noise power of A over B",
        &|c| c.relative_noise_ratio.unwrap_or(f64::NAN),
    ));
    write_json(&json_path, &table)?;
    write_svg(&svg_path, &panels, 800, 260)?;

    if args.json {
        println!("{}", to_json(&table)?);
    } else {
        let n = &table.noise;
        println!(
            "Chen 2001 Fig. 3.2: uw Mp, {} experiments x {} samples at {} Hz, seed {}",
            experiments, SAMPLES, rate, args.seed
        );
        println!(
            "main run: {:.0} dB SNR on both sides + 16-bit ADC: force noise {:.1} mN on {:.2} N RMS ({:.1} dB with ADC), acceleration noise {:.1} mm/s^2 on {:.2} m/s^2 RMS ({:.1} dB with ADC)",
            n.snr_db,
            n.force_noise_rms_n * 1e3,
            n.force_signal_rms_n,
            n.force_snr_with_adc_db,
            n.acc_noise_rms_m_s2 * 1e3,
            n.acc_signal_rms_m_s2,
            n.acc_snr_with_adc_db
        );
        println!(
            "{:>5} {:>8} | {:>10} {:>10} | {:>10} {:>10} | SPDE better",
            "m_ij", "truth", "LS |mean|", "LS std", "SPDE |mean|", "SPDE std"
        );
        for e in &table.entries {
            println!(
                "  m{}{} {:>8.3} | {:>10.2e} {:>10.2e} | {:>10.2e} {:>10.2e} | {}",
                e.i,
                e.j,
                e.truth,
                e.ls.abs_mean,
                e.ls.std,
                e.spde.abs_mean,
                e.spde.std,
                if e.spde_more_precise { "yes" } else { "no" }
            );
        }
        let c = &table.claim.spde_more_precise;
        println!(
            "SPDE more precise: {}/21 by RMS, {}/21 by std, {}/21 by |mean|",
            c.by_rms, c.by_std, c.by_abs_mean
        );
        println!(
            "claim (SPDE more precise for all 21): {}",
            if table.claim.holds {
                "holds"
            } else {
                "DOES NOT HOLD"
            }
        );
        println!("conditions (same experiments, re-measured):");
        println!(
            "{:<21} {:>7} {:>7} {:>4} {:>9} {:>8} {:>7} {:>7} {:>7} {:>8} {:>10} {:>10} {:>10} {:>10}",
            "sweep",
            "SNR_b",
            "SNR_a",
            "ADC",
            "rho_a/b",
            "sqrt(rN)",
            "by RMS",
            "by std",
            "by mean",
            "LS/SPDE",
            "LS bias",
            "(theory)",
            "SPDE bias",
            "(theory)"
        );
        let db = |d: Option<f64>| d.map_or("free".to_string(), |d| format!("{d:.1}"));
        for k in &table.conditions {
            println!(
                "{:<21} {:>7} {:>7} {:>4} {:>9} {:>8.2} {:>7} {:>7} {:>7} {:>8.3} {:>10.2e} {:>10.2e} {:>10.2e} {:>10.2e}",
                k.sweep,
                db(k.force_snr_db),
                db(k.acc_snr_db),
                if k.adc { "yes" } else { "no" },
                k.relative_noise_ratio
                    .map_or("-".to_string(), |r| format!("{r:.3}")),
                k.bias_over_spread,
                k.spde_more_precise.by_rms,
                k.spde_more_precise.by_std,
                k.spde_more_precise.by_abs_mean,
                k.mean_rms_ratio_ls_over_spde,
                k.ls_bias_rel,
                k.ls_bias_theory,
                k.spde_bias_rel,
                k.spde_bias_theory
            );
        }
        println!("wrote {} and {}", json_path.display(), svg_path.display());
    }
    Ok(())
}
