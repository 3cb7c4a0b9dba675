//! `flexhex reproduce chen2001-pointing`: Chen 2001 Figs. 2.4-2.5. The pointing outputs
//! `chi_a = [theta_x, theta_y]` of the UW hexapod with its counterweight removed, driven
//! (a) through the first two columns of `J` (eq. 2.24, McInroy et al.) and (b) through the
//! decoupler of eqs. (2.31)-(2.32) built from the SPDE-identified `Mp`; H1 from `u` to `y`
//! on the nonlinear plant, separation of channel 1 (`|G_11| / |G_21|`, dB) over 1-20 Hz.
//! The dissertation reports about 20 dB for the new method.

use super::Args;
use crate::error::{CliError, CliResult};
use crate::output::{to_json, write_json};
use crate::plot::{Panel, Series, Style, write_svg};
use flexhex::calibrate::{Scenario, identify_record};
use flexhex::decouple::{DecoupleOptions, pointing, pointing_jacobian};
use flexhex::frf::{WelchConfig, h1};
use flexhex::model::JointSpaceModel;
use flexhex::signal::excitation::{Amplitude, NoiseConfig, band_limited_noise};
use flexhex::sim::{
    NonlinearConfig, NonlinearPlant, Plant, PlantInput, PlantOutput, run_experiment,
};
use serde_json::json;

fn err<E: std::fmt::Display>(e: E) -> CliError {
    CliError::input(format!("chen2001-pointing: {e}"))
}

/// Run the reproduction.
///
/// # Errors
/// A failing step ([`CliError::Input`]) or IO ([`CliError::Runtime`]).
pub fn run(args: &Args) -> CliResult<()> {
    let sc = Scenario::chen2002(args.seed);
    let truth = sc.true_plant().map_err(err)?;
    let cfg = NonlinearConfig {
        substeps: 2,
        ..NonlinearConfig::default()
    };
    let mut plant = NonlinearPlant::new(&truth, cfg).map_err(err)?;
    // Identify Mp as calibrate does.
    let exc = band_limited_noise(&sc.excitation).map_err(err)?;
    let rec = run_experiment(&mut plant, &exc.channels, &sc.chain, args.seed).map_err(err)?;
    let (est, _) = identify_record(&rec).map_err(err)?;
    let mut model = JointSpaceModel::new(&sc.design).map_err(err)?;
    model.mp = flexhex::Matrix6::from_fn(|i, j| est.x[(i, j)]);
    let decs = [
        ("jacobian_columns", pointing_jacobian(&model).map_err(err)?),
        (
            "new_method",
            pointing(&model, DecoupleOptions::default()).map_err(err)?,
        ),
    ];
    let n = 131_072;
    let rate = sc.excitation.rate_hz;
    let mut table = serde_json::Map::new();
    let mut panels = Vec::new();
    for (vi, (name, d)) in decs.iter().enumerate() {
        let u = band_limited_noise(&NoiseConfig {
            samples: n,
            seed: args.seed + 50 + vi as u64,
            amplitude: Amplitude::Rms(1.0),
            cutoff_hz: 40.0,
            ..sc.excitation.clone()
        })
        .map_err(err)?;
        // Scale so the largest motor-force channel has 4 N RMS.
        let mut fm_rms = [0.0f64; 6];
        for k in 0..n {
            let f = d.input_transform * nalgebra::Vector2::new(u.channels[0][k], u.channels[1][k]);
            for i in 0..6 {
                fm_rms[i] += f[i] * f[i];
            }
        }
        let scale = 4.0 / (fm_rms.iter().copied().fold(0.0, f64::max) / n as f64).sqrt();
        plant.reset();
        let mut input = PlantInput {
            base: plant.rest_base(),
            ..PlantInput::default()
        };
        let mut out = PlantOutput::default();
        let mut u_s = [Vec::with_capacity(n), Vec::with_capacity(n)];
        let mut y = [Vec::with_capacity(n), Vec::with_capacity(n)];
        for k in 0..n {
            let uk = nalgebra::Vector2::new(u.channels[0][k], u.channels[1][k]) * scale;
            input.f_m = d.input_transform * uk;
            plant.step(&input, &mut out).map_err(err)?;
            let yk = d.output_transform * nalgebra::Vector2::new(out.chi[0], out.chi[1]);
            u_s[0].push(uk[0]);
            u_s[1].push(uk[1]);
            y[0].push(yk[0]);
            y[1].push(yk[1]);
        }
        let frf = h1(
            &[&u_s[0], &u_s[1]],
            &[&y[0], &y[1]],
            rate,
            &WelchConfig::new(8192),
        )
        .map_err(err)?;
        let bins: Vec<usize> = (0..frf.freq_hz.len())
            .filter(|&k| frf.freq_hz[k] >= 1.0 && frf.freq_hz[k] <= 20.0)
            .collect();
        let sep: f64 = bins
            .iter()
            .map(|&k| 20.0 * (frf.h[0][0][k].norm() / frf.h[1][0][k].norm()).log10())
            .sum::<f64>()
            / bins.len().max(1) as f64;
        table.insert(
            name.to_string(),
            json!({ "separation_db_1_20_hz": sep, "modes": d.modes }),
        );
        let keep: Vec<usize> = (1..frf.freq_hz.len())
            .filter(|&k| frf.freq_hz[k] <= 200.0)
            .collect();
        let x: Vec<f64> = keep.iter().map(|&k| frf.freq_hz[k]).collect();
        panels.push(Panel {
            title: format!("{name}: u1 to y, separation {sep:.1} dB over 1-20 Hz"),
            x_label: "frequency (Hz)".into(),
            y_label: "magnitude (dB)".into(),
            log_x: true,
            log_y: false,
            series: (0..2)
                .map(|o| Series {
                    label: format!("y{}", o + 1),
                    x: x.clone(),
                    y: keep
                        .iter()
                        .map(|&k| 20.0 * frf.h[o][0][k].norm().log10())
                        .collect(),
                    style: if o == 0 { Style::Markers } else { Style::Line },
                })
                .collect(),
        });
        panels.push(Panel {
            title: "coherence".into(),
            x_label: "frequency (Hz)".into(),
            y_label: "coherence".into(),
            log_x: true,
            log_y: false,
            series: (0..2)
                .map(|o| Series {
                    label: format!("y{}", o + 1),
                    x: x.clone(),
                    y: keep.iter().map(|&k| frf.coherence[o][0][k]).collect(),
                    style: if o == 0 { Style::Markers } else { Style::Line },
                })
                .collect(),
        });
    }
    let doc = json!({ "separation": table, "paper": "about 20 dB between the two channels over 1-20 Hz for the new method (Fig. 2.5); strong coupling with the J columns (Fig. 2.4)", "mp_identified_samples": rec.len() });
    write_svg(&args.out.join("pointing.svg"), &panels, 900, 320)?;
    write_json(&args.out.join("pointing.json"), &doc)?;
    if args.json {
        println!("{}", to_json(&doc)?);
    } else {
        println!("{}", to_json(&doc["separation"])?);
    }
    Ok(())
}
