//! `flexhex psd --data F --out DIR`: noise budgets of a recording: per channel the amplitude
//! spectral density (ASD), the cumulative power spectrum (CPS, integrated from 0 Hz up) and
//! the cumulative amplitude spectrum (CAS, the RMS below each frequency), from the library's
//! Welch estimate (Hann window, density scaling, 50 % overlap, segment mean removed; as
//! `scipy.signal.welch`). Library: `flexhex::analysis::noise`.
//!
//! Channels: `fb1..fb6` (base forces, N), `acc1..acc6` (strut-axis accelerations, m/s^2),
//! `fm1..fm6` (motor forces, N) when present. Writes `psd.json`, `psd_asd.csv`,
//! `psd_cps.csv`, `psd_cas.csv` (frequency first, one column per channel) and `psd.svg`.

use crate::error::{CliError, CliResult};
use flexhex::analysis::{NoiseBudget, noise_budget};
use flexhex::frf::WelchConfig;
use flexhex_io::dataset::{ACC, FB, FM, ReadOptions};
use flexhex_io::output::{to_json, write_atomic, write_json};
use flexhex_io::plot::{Panel, Series, write_svg};
use serde_json::json;
use std::path::PathBuf;

/// Arguments of `flexhex psd`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Dataset (CSV, NPY or MAT; see `flexhex identify --help`).
    #[arg(long)]
    data: PathBuf,
    /// Sample rate (Hz) if the file does not give it.
    #[arg(long)]
    rate: Option<f64>,
    /// Channel map of a MAT-file dataset (as `flexhex frf --map`).
    #[arg(long, value_name = "FILE.toml")]
    map: Option<PathBuf>,
    /// Welch segment length (samples); resolution rate / nperseg.
    #[arg(long, default_value_t = 4096)]
    nperseg: usize,
    /// Output directory.
    #[arg(long)]
    out: PathBuf,
    /// Print the per-channel summary as JSON.
    #[arg(long)]
    json: bool,
}

struct Channel<'a> {
    name: &'static str,
    unit: &'static str,
    x: &'a [f64],
}

fn table(
    chans: &[(&Channel, NoiseBudget)],
    f: impl Fn(&NoiseBudget) -> &[f64],
    unit: &str,
) -> String {
    let mut s = String::from("freq_hz");
    for (c, _) in chans {
        s.push_str(&format!(",{}_{}", c.name, unit_tag(c.unit, unit)));
    }
    s.push('\n');
    let freq = chans
        .first()
        .map(|c| c.1.freq_hz.clone())
        .unwrap_or_default();
    for (k, fk) in freq.iter().enumerate() {
        s.push_str(&format!("{fk:e}"));
        for (_, b) in chans {
            s.push_str(&format!(",{:e}", f(b)[k]));
        }
        s.push('\n');
    }
    s
}

/// A column-name-safe unit tag: `N_per_rtHz`, `m_s2_per_rtHz`, `N2`, `m_s2`.
fn unit_tag(unit: &str, kind: &str) -> String {
    let base = if unit == "N" { "N" } else { "m_s2" };
    match kind {
        "asd" => format!("{base}_per_rtHz"),
        "cps" => format!("{base}^2")
            .replace("m_s2^2", "m2_s4")
            .replace("N^2", "N2"),
        _ => base.to_string(),
    }
}

/// Run `flexhex psd`.
///
/// # Errors
/// Bad data or arguments: [`CliError::Input`]; IO: [`CliError::Runtime`].
pub fn run(args: Args) -> CliResult<()> {
    let mut inputs = vec![("--data", args.data.as_path())];
    if let Some(m) = &args.map {
        inputs.push(("--map", m.as_path()));
    }
    flexhex_io::output::refuse_same_path(&inputs, &[("--out", args.out.as_path())])?;
    let d = flexhex_io::dataset::read(
        &args.data,
        &ReadOptions {
            rate_hz: args.rate,
            map: args.map.clone(),
            ..Default::default()
        },
    )?;
    let mut chans: Vec<Channel> = Vec::new();
    if let Some(fm) = &d.fm {
        for (name, x) in FM.iter().zip(fm.iter()) {
            chans.push(Channel { name, unit: "N", x });
        }
    }
    for (name, x) in FB.iter().zip(d.fb.iter()) {
        chans.push(Channel { name, unit: "N", x });
    }
    for (name, x) in ACC.iter().zip(d.acc.iter()) {
        chans.push(Channel {
            name,
            unit: "m/s^2",
            x,
        });
    }
    let cfg = WelchConfig::new(args.nperseg);
    let budgets = chans
        .iter()
        .map(|c| {
            noise_budget(c.x, d.rate_hz, &cfg)
                .map(|b| (c, b))
                .map_err(|e| {
                    CliError::input(format!("--data {} ({}): {e}", args.data.display(), c.name))
                })
        })
        .collect::<CliResult<Vec<_>>>()?;
    let freq = budgets[0].1.freq_hz.clone();
    let per_channel: Vec<serde_json::Value> = budgets
        .iter()
        .map(|(c, b)| {
            json!({
                "name": c.name,
                "unit": c.unit,
                "asd_unit": format!("{}/sqrt(Hz)", c.unit),
                "cps_unit": format!("({})^2", c.unit),
                "cas_unit": c.unit,
                "rms": b.rms(),
                "asd": b.asd,
                "cps": b.cps,
                "cas": b.cas,
            })
        })
        .collect();
    let summary: Vec<serde_json::Value> = budgets
        .iter()
        .map(|(c, b)| json!({ "name": c.name, "unit": c.unit, "rms": b.rms() }))
        .collect();
    let meta = json!({
        "rate_hz": d.rate_hz,
        "nperseg": args.nperseg,
        "df_hz": budgets[0].1.df_hz,
        "segments": budgets[0].1.segments,
        "window": "hann (periodic), 50 % overlap, segment mean removed, one-sided density",
        "cps": "cumulative power from 0 Hz up to each frequency, sum of psd * df; at Nyquist the window-weighted variance",
    });
    std::fs::create_dir_all(&args.out)
        .map_err(|e| CliError::runtime(format!("--out {}: {e}", args.out.display())))?;
    write_json(
        &args.out.join("psd.json"),
        &json!({ "meta": meta, "freq_hz": freq, "channels": per_channel }),
    )?;
    write_atomic(
        &args.out.join("psd_asd.csv"),
        table(&budgets, |b| &b.asd, "asd").as_bytes(),
    )?;
    write_atomic(
        &args.out.join("psd_cps.csv"),
        table(&budgets, |b| &b.cps, "cps").as_bytes(),
    )?;
    write_atomic(
        &args.out.join("psd_cas.csv"),
        table(&budgets, |b| &b.cas, "cas").as_bytes(),
    )?;
    let panel =
        |unit: &str, title: &str, pick: &dyn Fn(&NoiseBudget) -> &[f64], ylab: &str| Panel {
            title: title.into(),
            x_label: "frequency (Hz)".into(),
            y_label: ylab.into(),
            log_x: true,
            log_y: true,
            series: budgets
                .iter()
                .filter(|(c, _)| c.unit == unit)
                .map(|(c, b)| {
                    let (x, y): (Vec<f64>, Vec<f64>) = b
                        .freq_hz
                        .iter()
                        .zip(pick(b))
                        .filter(|(f, v)| **f > 0.0 && **v > 0.0)
                        .map(|(f, v)| (*f, *v))
                        .unzip();
                    Series::line(c.name, x, y)
                })
                .collect(),
            bands: Vec::new(),
        };
    write_svg(
        &args.out.join("psd.svg"),
        &[
            panel("N", "force ASD", &|b| &b.asd, "N/sqrt(Hz)"),
            panel("N", "force CAS (RMS below f)", &|b| &b.cas, "N"),
            panel("m/s^2", "acceleration ASD", &|b| &b.asd, "m/s^2/sqrt(Hz)"),
            panel(
                "m/s^2",
                "acceleration CAS (RMS below f)",
                &|b| &b.cas,
                "m/s^2",
            ),
        ],
        900,
        360,
    )?;
    if args.json {
        println!(
            "{}",
            to_json(&json!({ "meta": meta, "channels": summary }))?
        );
    } else {
        for (c, b) in &budgets {
            println!("{:<5} rms {:.4e} {}", c.name, b.rms(), c.unit);
        }
        println!("  wrote {}", args.out.display());
    }
    Ok(())
}
