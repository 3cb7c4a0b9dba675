//! `flexhex reproduce chen2001-fig3.2`: Chen 2001 Sec. 3.4, Figure 3.2 — the joint-space
//! mass-inertia matrix `Mp` of the UW hexapod (the `uw` preset) identified from simulated
//! experiments, LS (symmetric Procrustes, "LS" in the dissertation) vs SPDE (eq. 3.11),
//! 100 experiments (`--experiments`): absolute mean and standard deviation of the errors of
//! the 21 independent entries. The dissertation's claim: SPDE more precise for all 21.
//!
//! Each experiment: six independent 80 Hz band-limited noises (4th-order Butterworth, 4 N RMS
//! per voice coil, 5 kHz, [`SAMPLES`] = 262,144 samples as the UW record) drive the linear joint-space plant with the base stationary; the
//! measurement chain is [`ChainConfig::default`]: white noise of 5 mN RMS on each base force
//! and 2 mm/s^2 RMS on each strut-axis acceleration, then 16-bit ADCs (+-200 N, +-50 m/s^2;
//! their quantization adds 1.76 mN and 0.44 mm/s^2 RMS). Both data matrices are noisy, as the
//! dissertation says. `A` = accelerations, `B` = base forces (`A Mp ~ B`).
//!
//! Because the outcome turns on the noise in `A` relative to the noise in `B` (LS carries
//! the errors-in-variables bias `-(sigma_a^2 / var a) Mp`, SPDE balances the two noises), the
//! same experiments are also re-measured from their noise-free signals under a sweep of
//! accelerometer noise levels with the force noise held (no quantization), and the table
//! reports for each how many entries SPDE estimates more precisely.
//!
//! "More precise" per entry: smaller root mean square error `sqrt(mean^2 + std^2)`; the counts
//! by standard deviation alone and by absolute mean alone are reported too. Writes
//! `fig3_2.json` and `fig3_2.svg` into `--out`.

use super::Args;
use crate::error::{CliError, CliResult};
use crate::output::{to_json, write_json};
use crate::plot::{Panel, Series, Style, write_svg};
use flexhex::calibrate::identify_record;
use flexhex::identify::monte_carlo::{EntryErrorStats, entry_error_stats, run as mc_run};
use flexhex::identify::{Gram, spde, symmetric_procrustes};
use flexhex::model::JointSpaceModel;
use flexhex::signal::excitation::{Amplitude, NoiseConfig, band_limited_noise};
use flexhex::sim::{ChainConfig, LinearPlant, run_experiment};
use nalgebra::DMatrix;
use rand::RngExt;
use rand_distr::StandardNormal;

/// Samples per experiment: 262,144 (52.4 s at 5 kHz), the UW record length.
pub const SAMPLES: usize = 262_144;
/// RMS motor force per voice coil (N), as the `chen2002-decoupling` scenario.
const EXCITATION_RMS_N: f64 = 4.0;
/// Accelerometer noise levels of the condition sweep, as multiples of the main run's
/// `acc_noise_rms` (the force noise stays at the main run's `force_noise_rms`).
const ACC_NOISE_FACTORS: [f64; 7] = [0.0, 0.5, 1.0, 2.0, 5.0, 20.0, 100.0];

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
    acc_noise_rms: f64,
    force_noise_rms: f64,
    /// (sigma_a / rms a)^2 / (sigma_b / rms b)^2: relative noise power of A over that of B.
    relative_noise_ratio: f64,
    spde_more_precise: Counts,
    /// Mean over the 21 entries of LS RMS / SPDE RMS.
    mean_rms_ratio_ls_over_spde: f64,
    /// Bias relative to the truth: ||mean(X_hat) - Mp||_F / ||Mp||_F, LS and SPDE.
    ls_bias_rel: f64,
    spde_bias_rel: f64,
}

#[derive(serde::Serialize)]
struct Noise {
    force_noise_rms_n: f64,
    acc_noise_rms_m_s2: f64,
    force_adc_step_n: f64,
    acc_adc_step_m_s2: f64,
    /// Noise + quantization (q / sqrt 12), RMS.
    force_total_rms_n: f64,
    acc_total_rms_m_s2: f64,
    /// Mean over experiments and struts of the noise-free signal RMS.
    force_signal_rms_n: f64,
    acc_signal_rms_m_s2: f64,
    force_snr_db: f64,
    acc_snr_db: f64,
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
    /// Same experiments, accelerometer noise swept (force noise held, no quantization).
    conditions: Vec<Condition>,
    saturated_samples: usize,
}

struct Outcome {
    ls: DMatrix<f64>,
    spde: DMatrix<f64>,
    /// Per condition: (LS, SPDE).
    conditions: Vec<Option<(DMatrix<f64>, DMatrix<f64>)>>,
    /// Sum over struts of the noise-free mean square (force, acceleration).
    ms_force: f64,
    ms_acc: f64,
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
    let chain = ChainConfig {
        record_truth: true,
        ..ChainConfig::default()
    };
    let rate = chain.sample_rate_hz;
    let sweep: Vec<(f64, f64)> = ACC_NOISE_FACTORS
        .iter()
        .map(|f| (f * chain.acc_noise_rms, chain.force_noise_rms))
        .collect();

    let bar = indicatif::ProgressBar::new(experiments as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "chen2001-fig3.2 [{bar:40}] {pos}/{len} experiments ({eta})",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    // Experiment k draws its excitation seed, its chain-noise seed and the sweep's noise from
    // experiment_rng(seed, k).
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
            let rec = run_experiment(&mut plant, &exc.channels, &chain, rng.random::<u64>())
                .map_err(|e| e.to_string())?;
            let (est, ls) = identify_record(&rec).map_err(|e| e.to_string())?;
            let truth = rec
                .truth
                .as_ref()
                .ok_or_else(|| "record without truth".to_string())?;
            let n = rec.len();
            let ms = |c: &[Vec<f64>; 6]| {
                c.iter()
                    .map(|v| v.iter().map(|x| x * x).sum::<f64>() / n as f64)
                    .sum::<f64>()
            };
            let mut conditions = Vec::with_capacity(sweep.len());
            let (mut a, mut b) = ([0.0; 6], [0.0; 6]);
            for &(sa, sb) in &sweep {
                let mut g = Gram::new(6).map_err(|e| e.to_string())?;
                for k in 0..n {
                    for s in 0..6 {
                        a[s] = truth.acc[s][k] + sa * rng.sample::<f64, _>(StandardNormal);
                        b[s] = truth.fb[s][k] + sb * rng.sample::<f64, _>(StandardNormal);
                    }
                    g.push(&a, &b).map_err(|e| e.to_string())?;
                }
                conditions.push(match (symmetric_procrustes(&g), spde(&g)) {
                    (Ok(l), Ok(s)) => Some((l.x, s.x)),
                    _ => None,
                });
            }
            Ok(Outcome {
                ls,
                spde: est.x,
                conditions,
                ms_force: ms(&truth.fb),
                ms_acc: ms(&truth.acc),
                saturated: rec.saturation.total(),
            })
        },
        || bar.inc(1),
    );
    bar.finish_and_clear();
    let outcomes: Vec<Outcome> = results.into_iter().collect::<Result<_, _>>().map_err(err)?;

    let ls: Vec<DMatrix<f64>> = outcomes.iter().map(|o| o.ls.clone()).collect();
    let sd: Vec<DMatrix<f64>> = outcomes.iter().map(|o| o.spde.clone()).collect();
    let ls_stats: Vec<Stats> = entry_error_stats(&ls, &mp)
        .iter()
        .map(Stats::from)
        .collect();
    let sd_stats: Vec<Stats> = entry_error_stats(&sd, &mp)
        .iter()
        .map(Stats::from)
        .collect();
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

    let ne = outcomes.len() as f64;
    let force_rms = (outcomes.iter().map(|o| o.ms_force).sum::<f64>() / (6.0 * ne)).sqrt();
    let acc_rms = (outcomes.iter().map(|o| o.ms_acc).sum::<f64>() / (6.0 * ne)).sqrt();
    let qf = chain.force_adc.step();
    let qa = chain.acc_adc.step();
    let ft = (chain.force_noise_rms.powi(2) + qf * qf / 12.0).sqrt();
    let at = (chain.acc_noise_rms.powi(2) + qa * qa / 12.0).sqrt();
    let noise = Noise {
        force_noise_rms_n: chain.force_noise_rms,
        acc_noise_rms_m_s2: chain.acc_noise_rms,
        force_adc_step_n: qf,
        acc_adc_step_m_s2: qa,
        force_total_rms_n: ft,
        acc_total_rms_m_s2: at,
        force_signal_rms_n: force_rms,
        acc_signal_rms_m_s2: acc_rms,
        force_snr_db: 20.0 * (force_rms / ft).log10(),
        acc_snr_db: 20.0 * (acc_rms / at).log10(),
    };

    let mut conditions = Vec::with_capacity(sweep.len());
    for (c, &(sa, sb)) in sweep.iter().enumerate() {
        let pairs: Vec<&(DMatrix<f64>, DMatrix<f64>)> = outcomes
            .iter()
            .filter_map(|o| o.conditions.get(c).and_then(|p| p.as_ref()))
            .collect();
        if pairs.len() < 2 {
            return Err(err(format!(
                "condition acc_noise_rms {sa}: only {} experiments gave estimates",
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
        conditions.push(Condition {
            acc_noise_rms: sa,
            force_noise_rms: sb,
            relative_noise_ratio: (sa / acc_rms).powi(2) / (sb / force_rms).powi(2),
            spde_more_precise: counts(&ls_c, &sd_c),
            mean_rms_ratio_ls_over_spde: ratio,
            ls_bias_rel: bias_rel(&l, &mp),
            spde_bias_rel: bias_rel(&s, &mp),
        });
    }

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
    let cx: Vec<f64> = table
        .conditions
        .iter()
        .map(|c| c.acc_noise_rms * 1e3)
        .collect();
    panels.push(Panel {
        title: format!(
            "entries (of 21) where SPDE is more precise (RMS), force noise {} mN",
            chain.force_noise_rms * 1e3
        ),
        x_label: "accelerometer noise RMS (mm/s^2)".into(),
        y_label: "entries".into(),
        log_x: false,
        log_y: false,
        series: vec![Series {
            label: "SPDE more precise".into(),
            x: cx,
            y: table
                .conditions
                .iter()
                .map(|c| c.spde_more_precise.by_rms as f64)
                .collect(),
            style: Style::Line,
        }],
    });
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
            "noise: force {:.1} mN + ADC ({:.2} mN RMS total, SNR {:.1} dB), acceleration {:.1} mm/s^2 + ADC ({:.2} mm/s^2 total, SNR {:.1} dB)",
            n.force_noise_rms_n * 1e3,
            n.force_total_rms_n * 1e3,
            n.force_snr_db,
            n.acc_noise_rms_m_s2 * 1e3,
            n.acc_total_rms_m_s2 * 1e3,
            n.acc_snr_db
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
        println!(
            "sweep (same experiments, force noise {} mN, no ADC):",
            chain.force_noise_rms * 1e3
        );
        println!(
            "{:>12} {:>10} {:>8} {:>8} {:>8} {:>10} {:>10} {:>10}",
            "acc mm/s^2",
            "ra^2/rb^2",
            "by RMS",
            "by std",
            "by mean",
            "LS/SPDE",
            "LS bias",
            "SPDE bias"
        );
        for k in &table.conditions {
            println!(
                "{:>12.1} {:>10.3} {:>8} {:>8} {:>8} {:>10.3} {:>10.2e} {:>10.2e}",
                k.acc_noise_rms * 1e3,
                k.relative_noise_ratio,
                k.spde_more_precise.by_rms,
                k.spde_more_precise.by_std,
                k.spde_more_precise.by_abs_mean,
                k.mean_rms_ratio_ls_over_spde,
                k.ls_bias_rel,
                k.spde_bias_rel
            );
        }
        println!("wrote {} and {}", json_path.display(), svg_path.display());
    }
    Ok(())
}
