//! Outputs of `flexhex reproduce chen2001-fig3.3` (and of `flexhex merge` of its shards): Chen 2001 Sec. 3.4, Figure 3.3, LS (symmetric
//! Procrustes) vs SPDE on the dissertation's 2 x 2 example for `STD{v_a}` = 0 .. 1.9
//! ([`flexhex::scenario::chen2001_fig3_3`]). Writes `chen2001_fig3_3.json` (the library's
//! result) and `chen2001_fig3_3.svg` into `--out` and prints the table and the claim.

use crate::error::Result;
use crate::output::{to_json, write_json};
use crate::plot::{Panel, Series, Style, write_svg};
use flexhex::scenario::chen2001_fig3_3::{ENTRIES, EntryStats, Level, Outcome};
use std::path::Path;

/// The JSON table: the target's name, then the library's result.
#[derive(serde::Serialize)]
struct Table<'a> {
    target: &'static str,
    #[serde(flatten)]
    outcome: &'a Outcome,
}

/// Write `chen2001_fig3_3.json` and `chen2001_fig3_3.svg` into `out` and print the JSON (`json`) or the
/// readable table: the outputs of `flexhex reproduce chen2001-fig3.3`, also written by `flexhex merge`.
///
/// # Errors
/// IO ([`Error::Runtime`](crate::error::Error::Runtime)).
pub fn write_outputs(out: &Path, json: bool, r: &Outcome) -> Result<()> {
    let table = Table {
        target: "chen2001-fig3.3",
        outcome: r,
    };
    let json_path = out.join("chen2001_fig3_3.json");
    let svg_path = out.join("chen2001_fig3_3.svg");
    write_json(&json_path, &table)?;
    write_svg(&svg_path, &panels(r), 800, 220)?;
    if json {
        println!("{}", to_json(&table)?);
    } else {
        print_table(r);
        println!("wrote {} and {}", json_path.display(), svg_path.display());
    }
    Ok(())
}

/// Mean and STD of each entry's error vs `STD{v_a}`, LS dashed, SPDE solid.
fn panels(r: &Outcome) -> Vec<Panel> {
    let x: Vec<f64> = r.levels.iter().map(|l| l.std_va).collect();
    let mut panels = Vec::new();
    for (e, name) in ENTRIES.iter().enumerate() {
        for (what, pick) in [
            (
                "Mean",
                (|s: &EntryStats| s.abs_mean) as fn(&EntryStats) -> f64,
            ),
            ("STD", |s: &EntryStats| s.std),
        ] {
            let series = |label: &str, v: fn(&Level) -> &Vec<EntryStats>, style| Series {
                label: label.into(),
                x: x.clone(),
                y: r.levels
                    .iter()
                    .map(|l| v(l).get(e).map(pick).unwrap_or(f64::NAN))
                    .collect(),
                style,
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
                    series("LS (symmetric Procrustes)", |l| &l.sp, Style::Dashed),
                    series("SPDE", |l| &l.spde, Style::Line),
                ],
                bands: Vec::new(),
            });
        }
    }
    panels
}

/// The readable summary on standard output.
fn print_table(r: &Outcome) {
    println!(
        "Chen 2001 Fig. 3.3: {} experiments per level, seed {}, STD{{v_b}} = 1",
        r.experiments_per_level, r.seed
    );
    println!(
        "{:>7} | {:^35} | {:^35}",
        "STD{va}", "LS (SP): |mean| / std", "SPDE: |mean| / std"
    );
    println!(
        "{:>7} | {:>11} {:>11} {:>11} | {:>11} {:>11} {:>11}",
        "", "x11", "x12", "x22", "x11", "x12", "x22"
    );
    for l in &r.levels {
        let cells: Vec<String> = (l.sp.iter().chain(&l.spde))
            .map(|s| format!("{:>11}", format!("{:.3}/{:.3}", s.abs_mean, s.std)))
            .collect();
        let (a, b) = cells.split_at(l.sp.len());
        println!("{:>7.1} | {} | {}", l.std_va, a.join(" "), b.join(" "));
    }
    let c = &r.claim;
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
    let holds = if c.holds { "holds" } else { "DOES NOT HOLD" };
    println!("claim (SPDE mean error smaller at STD{{v_a}} = 1.9, SPDE no better at 0): {holds}");
}
