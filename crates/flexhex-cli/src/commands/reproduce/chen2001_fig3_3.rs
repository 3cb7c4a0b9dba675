//! `flexhex reproduce chen2001-fig3.3`: Chen 2001 Sec. 3.4, Figure 3.3 — estimating the
//! 2 x 2 SPD `X = [[3, 1], [1, 1]]` from `(A + V_a) X ~ B + V_b` with the 4 x 2 `A`, `B` of
//! the dissertation, `STD{v_b} = 1` and `STD{v_a}` = 0, 0.1, ..., 1.9; 1000 experiments per
//! level (`--experiments`). For the symmetric Procrustes estimate ("LS" in the dissertation)
//! and SPDE it tabulates the absolute mean and the standard deviation of the errors of
//! x11, x12, x22, writes `chen2001_fig3_3.json` and `chen2001_fig3_3.svg` into `--out`, and
//! checks the dissertation's claim: SPDE clearly better at large `STD{v_a}`, no better at
//! `STD{v_a} = 0`.

use super::Args;
use crate::error::{CliError, CliResult};
use crate::output::{to_json, write_json};
use crate::plot::{Panel, Series, Style, write_svg};
use flexhex::identify::monte_carlo::{EntryErrorStats, entry_error_stats, run as mc_run};
use flexhex::identify::{Gram, spde, symmetric_procrustes};
use flexhex::reference::chen2001_sec3_4;
use nalgebra::DMatrix;
use rand::RngExt;
use rand_distr::StandardNormal;

/// Number of STD{v_a} levels: 0, 0.1, ..., 1.9.
const LEVELS: usize = 20;
/// STD{v_b}.
const STD_VB: f64 = 1.0;
const ENTRIES: [&str; 3] = ["x11", "x12", "x22"];

#[derive(serde::Serialize)]
struct EntryStats {
    entry: &'static str,
    abs_mean: f64,
    std: f64,
    /// sqrt(mean^2 + std^2): root mean square error.
    rms: f64,
}

#[derive(serde::Serialize)]
struct Level {
    std_va: f64,
    /// Symmetric Procrustes ("LS" in Chen 2001).
    sp: Vec<EntryStats>,
    spde: Vec<EntryStats>,
    /// Experiments where an estimator failed (rank loss); excluded from the statistics.
    sp_failures: usize,
    spde_failures: usize,
}

#[derive(serde::Serialize)]
struct Claim {
    statement: &'static str,
    /// At the largest STD{v_a}: SPDE's absolute mean error below SP's for all three entries.
    spde_mean_better_at_largest_std_va: bool,
    /// At STD{v_a} = 0: SPDE's RMS error not below SP's for any entry.
    spde_no_better_at_zero_std_va: bool,
    /// Per entry at the largest STD{v_a}: SP |mean| / SPDE |mean|.
    mean_ratio_sp_over_spde_at_largest: Vec<f64>,
    /// Per entry at the largest STD{v_a}: SP std / SPDE std (> 1: SPDE less scattered).
    std_ratio_sp_over_spde_at_largest: Vec<f64>,
    /// Per entry at the largest STD{v_a}: SP RMS / SPDE RMS, RMS = sqrt(mean^2 + std^2).
    rms_ratio_sp_over_spde_at_largest: Vec<f64>,
    /// Per entry at STD{v_a} = 0: SP RMS / SPDE RMS.
    rms_ratio_sp_over_spde_at_zero: Vec<f64>,
    /// Both checks above.
    holds: bool,
}

#[derive(serde::Serialize)]
struct Table {
    target: &'static str,
    source: &'static str,
    seed: u64,
    experiments_per_level: usize,
    std_vb: f64,
    x_true: Vec<Vec<f64>>,
    levels: Vec<Level>,
    claim: Claim,
}

fn stats(v: &[EntryErrorStats]) -> Vec<EntryStats> {
    v.iter()
        .zip(ENTRIES)
        .map(|(s, entry)| EntryStats {
            entry,
            abs_mean: s.abs_mean,
            std: s.std,
            rms: (s.abs_mean * s.abs_mean + s.std * s.std).sqrt(),
        })
        .collect()
}

/// Run the reproduction.
pub fn run(args: &Args) -> CliResult<()> {
    let experiments = args.experiments.unwrap_or(1000);
    if experiments < 2 {
        return Err(CliError::input(format!(
            "reproduce chen2001-fig3.3: --experiments {experiments}: at least 2 are needed for a standard deviation"
        )));
    }
    let problem = chen2001_sec3_4();
    let total = LEVELS * experiments;
    let bar = super::experiments_bar("chen2001-fig3.3", total);
    // Experiment k: level k / experiments, seeded from (seed, k).
    let results = mc_run(
        args.seed,
        total,
        |k, rng| {
            let std_va = (k / experiments) as f64 / 10.0;
            let a = DMatrix::from_fn(4, 2, |i, j| {
                problem.a[(i, j)] + std_va * rng.sample::<f64, _>(StandardNormal)
            });
            let b = DMatrix::from_fn(4, 2, |i, j| {
                problem.b[(i, j)] + STD_VB * rng.sample::<f64, _>(StandardNormal)
            });
            match Gram::from_matrices(&a, &b) {
                Ok(g) => (
                    symmetric_procrustes(&g).ok().map(|e| e.x),
                    spde(&g).ok().map(|e| e.x),
                ),
                Err(_) => (None, None),
            }
        },
        || bar.inc(1),
    );
    bar.finish_and_clear();

    let mut levels = Vec::with_capacity(LEVELS);
    for (l, chunk) in results.chunks(experiments).enumerate() {
        let sp: Vec<DMatrix<f64>> = chunk.iter().filter_map(|r| r.0.clone()).collect();
        let sd: Vec<DMatrix<f64>> = chunk.iter().filter_map(|r| r.1.clone()).collect();
        levels.push(Level {
            std_va: l as f64 / 10.0,
            sp_failures: experiments - sp.len(),
            spde_failures: experiments - sd.len(),
            sp: stats(&entry_error_stats(&sp, &problem.x)),
            spde: stats(&entry_error_stats(&sd, &problem.x)),
        });
    }
    let ratio = |lv: &Level, f: fn(&EntryStats) -> f64| -> Vec<f64> {
        lv.sp
            .iter()
            .zip(&lv.spde)
            .map(|(a, b)| f(a) / f(b))
            .collect()
    };
    let (first, last) = match (levels.first(), levels.last()) {
        (Some(f), Some(l)) => (f, l),
        _ => return Err(CliError::runtime("reproduce chen2001-fig3.3: no levels")),
    };
    let mean_last = ratio(last, |s| s.abs_mean);
    let rms_zero = ratio(first, |s| s.rms);
    let better = mean_last.iter().all(|&r| r > 1.0);
    let no_better = rms_zero.iter().all(|&r| r <= 1.0);
    let claim = Claim {
        statement: "SPDE outperforms LS (symmetric Procrustes) significantly at large STD{v_a}; no improvement at STD{v_a} = 0 (Chen 2001 Sec. 3.4)",
        spde_mean_better_at_largest_std_va: better,
        spde_no_better_at_zero_std_va: no_better,
        mean_ratio_sp_over_spde_at_largest: mean_last,
        std_ratio_sp_over_spde_at_largest: ratio(last, |s| s.std),
        rms_ratio_sp_over_spde_at_largest: ratio(last, |s| s.rms),
        rms_ratio_sp_over_spde_at_zero: rms_zero,
        holds: better && no_better,
    };
    let table = Table {
        target: "chen2001-fig3.3",
        source: "Chen 2001, Sec. 3.4, Figure 3.3",
        seed: args.seed,
        experiments_per_level: experiments,
        std_vb: STD_VB,
        x_true: crate::output::rows(&problem.x),
        levels,
        claim,
    };

    let json_path = args.out.join("chen2001_fig3_3.json");
    let svg_path = args.out.join("chen2001_fig3_3.svg");
    let x: Vec<f64> = table.levels.iter().map(|l| l.std_va).collect();
    let mut panels = Vec::new();
    for (e, name) in ENTRIES.iter().enumerate() {
        for (what, pick) in [
            (
                "Mean",
                (|s: &EntryStats| s.abs_mean) as fn(&EntryStats) -> f64,
            ),
            ("STD", |s: &EntryStats| s.std),
        ] {
            let col = |v: &dyn Fn(&Level) -> &Vec<EntryStats>| -> Vec<f64> {
                table
                    .levels
                    .iter()
                    .map(|l| v(l).get(e).map(pick).unwrap_or(f64::NAN))
                    .collect()
            };
            panels.push(Panel {
                title: format!("{what}{{error of {name}}}"),
                x_label: "STD{v_a}".into(),
                y_label: if what == "Mean" {
                    format!("|mean error {name}|")
                } else {
                    format!("std error {name}")
                },
                log_x: false,
                log_y: false,
                series: vec![
                    Series {
                        label: "LS (symmetric Procrustes)".into(),
                        x: x.clone(),
                        y: col(&|l| &l.sp),
                        style: Style::Dashed,
                    },
                    Series {
                        label: "SPDE".into(),
                        x: x.clone(),
                        y: col(&|l| &l.spde),
                        style: Style::Line,
                    },
                ],
            });
        }
    }
    write_json(&json_path, &table)?;
    write_svg(&svg_path, &panels, 800, 220)?;

    if args.json {
        println!("{}", to_json(&table)?);
    } else {
        println!(
            "Chen 2001 Fig. 3.3: {} experiments per level, seed {}, STD{{v_b}} = 1",
            experiments, args.seed
        );
        println!(
            "{:>7} | {:^35} | {:^35}",
            "STD{va}", "LS (SP): |mean| / std", "SPDE: |mean| / std"
        );
        println!(
            "{:>7} | {:>11} {:>11} {:>11} | {:>11} {:>11} {:>11}",
            "", "x11", "x12", "x22", "x11", "x12", "x22"
        );
        for l in &table.levels {
            let f = |v: &Vec<EntryStats>| -> Vec<String> {
                v.iter()
                    .map(|s| format!("{:.3}/{:.3}", s.abs_mean, s.std))
                    .collect()
            };
            let (a, b) = (f(&l.sp), f(&l.spde));
            println!(
                "{:>7.1} | {:>11} {:>11} {:>11} | {:>11} {:>11} {:>11}",
                l.std_va,
                a.first().map_or("", |s| s),
                a.get(1).map_or("", |s| s),
                a.get(2).map_or("", |s| s),
                b.first().map_or("", |s| s),
                b.get(1).map_or("", |s| s),
                b.get(2).map_or("", |s| s),
            );
        }
        let c = &table.claim;
        let f = |v: &[f64]| {
            v.iter()
                .map(|r| format!("{r:.2}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        println!(
            "at STD{{v_a}} = 1.9, SP/SPDE ratios (x11, x12, x22): |mean| {}; std {}; rms {}",
            f(&c.mean_ratio_sp_over_spde_at_largest),
            f(&c.std_ratio_sp_over_spde_at_largest),
            f(&c.rms_ratio_sp_over_spde_at_largest)
        );
        println!(
            "at STD{{v_a}} = 0, SP/SPDE rms ratios: {}",
            f(&c.rms_ratio_sp_over_spde_at_zero)
        );
        println!(
            "claim (SPDE mean error smaller at STD{{v_a}} = 1.9, SPDE no better at 0): {}",
            if c.holds { "holds" } else { "DOES NOT HOLD" }
        );
        println!("wrote {} and {}", json_path.display(), svg_path.display());
    }
    Ok(())
}
