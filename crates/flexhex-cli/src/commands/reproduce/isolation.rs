//! `flexhex reproduce isolation`: closed-loop isolation on the nonlinear `uw` plant at 5 kHz
//! with the chain's noise and quantization, dirty box (IFF) and quiet box (skyhook), computed
//! by [`flexhex::scenario::isolation`]; writes `isolation.json`, `isolation_dirty.svg` and
//! `isolation_quiet.svg`.

use super::Args;
use crate::error::{CliError, CliResult};
use crate::progress::Bar;
use flexhex::scenario::ScenarioError;
use flexhex::scenario::isolation::{self, LoopFigures, Options, SigmaCurves};
use flexhex_io::output::{to_json, write_json};
use flexhex_io::plot::{Panel, Series, Style, write_svg};

/// A log-log panel of the open-loop (line) and closed-loop (dashed) `sigma_max` curves,
/// dropping non-positive frequencies and non-finite values.
fn panel(title: &str, y_label: &str, closed_label: &str, c: &SigmaCurves) -> Panel {
    let keep = |s: &[f64]| -> (Vec<f64>, Vec<f64>) {
        let f = c
            .freq_hz
            .iter()
            .zip(s)
            .filter(|(fk, v)| **fk > 0.0 && v.is_finite());
        f.map(|(a, b)| (*a, *b)).unzip()
    };
    let ((xo, yo), (xc, yc)) = (keep(&c.open), keep(&c.closed));
    let closed = Series::line(closed_label, xc, yc);
    let series = vec![
        Series::line("open loop", xo, yo),
        Series {
            style: Style::Dashed,
            ..closed
        },
    ];
    Panel {
        title: title.into(),
        x_label: "frequency (Hz)".into(),
        y_label: y_label.into(),
        log_x: true,
        log_y: true,
        series,
        bands: Vec::new(),
    }
}

/// The margins of one channel for the summary.
fn fig_line(m: &LoopFigures) -> String {
    format!(
        "GM {:.3e}, min |PM| {:.1} deg, Ms {:.2}",
        m.gain_margin, m.phase_margin_min_deg, m.peak_sensitivity
    )
}

/// Run the reproduction.
pub fn run(args: &Args) -> CliResult<()> {
    let o = Options {
        seed: args.seed,
        ..Options::default()
    };
    let r = isolation::run(&o, &Bar::new(args.json)).map_err(|e| match e {
        ScenarioError::Option { .. } => CliError::input(format!("reproduce isolation: {e}")),
        ScenarioError::Step { .. } => CliError::runtime(format!("reproduce isolation: {e}")),
    })?;
    let (d, q) = (&r.dirty, &r.quiet);
    let table = flexhex_io::present::targets::isolation_json(&o, &r);
    std::fs::create_dir_all(&args.out)
        .map_err(|e| CliError::Runtime(format!("--out {}: {e}", args.out.display())))?;
    for (file, title, y_label, closed_label, curves) in [
        (
            "isolation_dirty.svg",
            "uw dirty box: sigma_max of wrench_e -> f_b transmissibility",
            "sigma_max (N per N or N m)",
            "closed loop (IFF)",
            &d.curves,
        ),
        (
            "isolation_quiet.svg",
            "uw quiet box: sigma_max of base accel -> payload strut-axis accel",
            "sigma_max (m/s^2 per m/s^2)",
            "closed loop (skyhook DVF)",
            &q.curves,
        ),
    ] {
        let p = panel(title, y_label, closed_label, curves);
        write_svg(&args.out.join(file), &[p], 900, 450)?;
    }
    write_json(&args.out.join("isolation.json"), &table)?;
    if args.json {
        println!("{}", to_json(&table)?);
        return Ok(());
    }
    println!(
        "isolation: dirty attenuation {:.1} dB (target {} dB, met: {}), stable {}, max stroke fraction {:.3}",
        d.attenuation_db, o.target_db, d.target_met, r.stable, r.max_stroke_fraction
    );
    for m in &d.channels {
        println!(
            "  ch {}: {:.2} Hz, {}",
            m.channel,
            m.suspension_hz,
            fig_line(&m.figures)
        );
    }
    println!(
        "  quiet attenuation {:.1} dB (at open peak {:.1} Hz: {:.1} dB; target met: {}), stable {}, stroke fraction {:.3}, max |f_m| {:.2} N",
        q.attenuation_db,
        q.open_peak.freq_hz,
        r.quiet_attenuation_at_open_peak_db,
        q.target_met,
        q.stable,
        q.closed.max_stroke_fraction,
        q.closed.max_command_n
    );
    for m in &q.channels {
        println!(
            "  quiet ch {}: {:.2} Hz, zeta0 {:.3}, c {:.1} N s/m, {}",
            m.channel,
            m.suspension_hz,
            m.open_loop_damping,
            m.skyhook_gain_n_s_per_m,
            fig_line(&m.figures)
        );
    }
    println!("  wrote {}", args.out.display());
    Ok(())
}
