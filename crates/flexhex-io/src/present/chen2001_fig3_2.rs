//! Outputs of `flexhex reproduce chen2001-fig3.2` (and of `flexhex merge` of its shards): Chen 2001 Sec. 3.4, Figure 3.2, LS (symmetric
//! Procrustes) vs SPDE identifying the uw `Mp` from simulated experiments; the experiment,
//! its noise levels and why: [`flexhex::scenario::chen2001_fig3_2`]. Writes `fig3_2.json`
//! (the library's result) and `fig3_2.svg` into `--out` and prints the table.

use crate::error::Result;
use crate::output::{to_json, write_json};
use crate::plot::{Panel, Series, Style, write_svg};
use flexhex::scenario::chen2001_fig3_2::{Condition, ErrorStats, Outcome, Sweep};
use std::path::Path;

/// The JSON table: the target's name, then the library's result.
#[derive(serde::Serialize)]
struct Table<'a> {
    target: &'static str,
    #[serde(flatten)]
    outcome: &'a Outcome,
}

/// Write `fig3_2.json` and `fig3_2.svg` into `out` and print the JSON (`json`) or the
/// readable table: the outputs of `flexhex reproduce chen2001-fig3.2`, also written by `flexhex merge`.
///
/// # Errors
/// IO ([`Error::Runtime`](crate::error::Error::Runtime)).
pub fn write_outputs(out: &Path, json: bool, r: &Outcome, main_snr_db: f64) -> Result<()> {
    let table = Table {
        target: "chen2001-fig3.2",
        outcome: r,
    };
    let json_path = out.join("fig3_2.json");
    let svg_path = out.join("fig3_2.svg");
    write_json(&json_path, &table)?;
    write_svg(&svg_path, &panels(r, main_snr_db), 800, 260)?;
    if json {
        println!("{}", to_json(&table)?);
    } else {
        print_table(r);
        println!("wrote {} and {}", json_path.display(), svg_path.display());
    }
    Ok(())
}

/// Mean and STD of the 21 entries' errors, then the claim's count along each sweep.
fn panels(r: &Outcome, main_snr_db: f64) -> Vec<Panel> {
    let x: Vec<f64> = (1..=r.entries.len()).map(|k| k as f64).collect();
    let mut panels = Vec::new();
    for (what, pick) in [
        (
            "Mean",
            (|s: &ErrorStats| s.abs_mean) as fn(&ErrorStats) -> f64,
        ),
        ("STD", |s: &ErrorStats| s.std),
    ] {
        let series =
            |label: &str, of: fn(&flexhex::scenario::chen2001_fig3_2::Entry) -> &ErrorStats| {
                Series {
                    label: label.into(),
                    x: x.clone(),
                    y: r.entries.iter().map(|e| pick(of(e))).collect(),
                    style: Style::Markers,
                }
            };
        panels.push(Panel {
            title: format!(
                "{what}{{error}} of the 21 entries of Mp (m11, m12, ..., m66), kg; {} experiments",
                r.experiments
            ),
            x_label: "entry (upper triangle, row by row)".into(),
            y_label: format!("{what} error (kg)"),
            log_x: false,
            log_y: true,
            series: vec![
                series("LS (symmetric Procrustes)", |e| &e.ls),
                series("SPDE", |e| &e.spde),
            ],
            bands: Vec::new(),
        });
    }
    let sweep =
        |sweep: Sweep, title: String, x_label: &str, x_of: fn(&Condition) -> Option<f64>| {
            let pts: Vec<&Condition> = r.conditions.iter().filter(|c| c.sweep == sweep).collect();
            Panel {
                title,
                x_label: x_label.into(),
                y_label: "entries (of 21)".into(),
                log_x: sweep == Sweep::AccelerometerNoise,
                log_y: false,
                series: vec![Series {
                    label: "SPDE more precise (RMS)".into(),
                    x: pts.iter().map(|c| x_of(c).unwrap_or(f64::NAN)).collect(),
                    y: pts
                        .iter()
                        .map(|c| c.spde_more_precise.by_rms as f64)
                        .collect(),
                    style: Style::Line,
                }],
                bands: Vec::new(),
            }
        };
    panels.push(sweep(
        Sweep::EqualRelativeNoise,
        "same relative noise on forces and accelerations: entries where SPDE is more precise"
            .into(),
        "SNR of both (dB)",
        |c| c.force_snr_db,
    ));
    panels.push(sweep(
        Sweep::AccelerometerNoise,
        format!("force SNR {main_snr_db} dB: entries where SPDE is more precise vs accelerometer noise (noise-free A: see JSON)"),
        "relative noise power of A over B",
        |c| c.relative_noise_ratio,
    ));
    panels
}

/// The readable summary on standard output.
fn print_table(r: &Outcome) {
    let n = &r.noise;
    println!(
        "Chen 2001 Fig. 3.2: uw Mp, {} experiments x {} samples at {} Hz, seed {}",
        r.experiments, r.samples_per_experiment, r.sample_rate_hz, r.seed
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
    for e in &r.entries {
        let yes = if e.spde_more_precise { "yes" } else { "no" };
        println!(
            "  m{}{} {:>8.3} | {:>10.2e} {:>10.2e} | {:>10.2e} {:>10.2e} | {yes}",
            e.i, e.j, e.truth, e.ls.abs_mean, e.ls.std, e.spde.abs_mean, e.spde.std
        );
    }
    let c = &r.claim.spde_more_precise;
    println!(
        "SPDE more precise: {}/21 by RMS, {}/21 by std, {}/21 by |mean|",
        c.by_rms, c.by_std, c.by_abs_mean
    );
    let holds = if r.claim.holds {
        "holds"
    } else {
        "DOES NOT HOLD"
    };
    println!("claim (SPDE more precise for all 21): {holds}");
    println!("conditions (same experiments, re-measured):");
    println!(
        "sweep                   SNR_b   SNR_a  ADC   rho_a/b sqrt(rN)  by RMS  by std by mean  LS/SPDE    LS bias   (theory)  SPDE bias   (theory)"
    );
    let db = |d: Option<f64>| d.map_or("free".to_string(), |d| format!("{d:.1}"));
    for k in &r.conditions {
        let rho = k
            .relative_noise_ratio
            .map_or("-".to_string(), |r| format!("{r:.3}"));
        let s = &k.spde_more_precise;
        println!(
            "{:<21} {:>7} {:>7} {:>4} {rho:>9} {:>8.2} {:>7} {:>7} {:>7} {:>8.3} {:>10.2e} {:>10.2e} {:>10.2e} {:>10.2e}",
            k.sweep.as_str(),
            db(k.force_snr_db),
            db(k.acc_snr_db),
            if k.adc { "yes" } else { "no" },
            k.bias_over_spread,
            s.by_rms,
            s.by_std,
            s.by_abs_mean,
            k.mean_rms_ratio_ls_over_spde,
            k.ls_bias_rel,
            k.ls_bias_theory,
            k.spde_bias_rel,
            k.spde_bias_theory
        );
    }
}
