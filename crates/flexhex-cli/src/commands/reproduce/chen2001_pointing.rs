//! `flexhex reproduce chen2001-pointing`: Chen 2001 Figs. 2.4-2.5
//! ([`flexhex::scenario::chen2001_pointing`]): J-column vs new pointing decoupling of
//! `theta_x`, `theta_y`. Writes `pointing.json` and `pointing.svg` (Bode magnitude and
//! coherence from `u1` to both outputs, up to 200 Hz) into `--out`.

use super::Args;
use crate::error::{CliError, CliResult};
use flexhex::scenario::NoProgress;
use flexhex::scenario::chen2001_pointing::{Options, run as reproduce};
use flexhex_io::output::{to_json, write_json};
use flexhex_io::plot::{Panel, Series, Style, write_svg};

/// Run the reproduction.
///
/// # Errors
/// A failing step ([`CliError::Input`]) or IO ([`CliError::Runtime`]).
pub fn run(args: &Args) -> CliResult<()> {
    let opts = Options {
        seed: args.seed,
        ..Options::default()
    };
    let res = reproduce(&opts, &NoProgress)
        .map_err(|e| CliError::input(format!("chen2001-pointing: {e}")))?;
    let mut panels = Vec::new();
    for v in &res.validations {
        let (name, sep, frf) = (v.name, v.separation_db, &v.frf);
        let keep: Vec<usize> = (1..frf.freq_hz.len())
            .filter(|&k| frf.freq_hz[k] <= 200.0)
            .collect();
        let x: Vec<f64> = keep.iter().map(|&k| frf.freq_hz[k]).collect();
        let coh: Vec<Vec<f64>> = (0..2).map(|o| frf.ordinary_coherence(o, 0)).collect();
        let series = |f: &dyn Fn(usize, usize) -> f64| -> Vec<Series> {
            (0..2)
                .map(|o| Series {
                    label: format!("y{}", o + 1),
                    x: x.clone(),
                    y: keep.iter().map(|&k| f(o, k)).collect(),
                    style: if o == 0 { Style::Markers } else { Style::Line },
                })
                .collect()
        };
        panels.push(Panel {
            title: format!("{name}: u1 to y, separation {sep:.1} dB over 1-20 Hz"),
            x_label: "frequency (Hz)".into(),
            y_label: "magnitude (dB)".into(),
            log_x: true,
            log_y: false,
            series: series(&|o, k| 20.0 * frf.h[k][(o, 0)].norm().log10()),
            bands: Vec::new(),
        });
        panels.push(Panel {
            title: "coherence".into(),
            x_label: "frequency (Hz)".into(),
            y_label: "coherence".into(),
            log_x: true,
            log_y: false,
            series: series(&|o, k| coh[o][k]),
            bands: Vec::new(),
        });
    }
    let doc = flexhex_io::present::targets::pointing_json(&res);
    write_svg(&args.out.join("pointing.svg"), &panels, 900, 320)?;
    write_json(&args.out.join("pointing.json"), &doc)?;
    if args.json {
        println!("{}", to_json(&doc)?);
    } else {
        println!("{}", to_json(&doc["separation"])?);
    }
    Ok(())
}
