//! The calibration report shared by `flexhex calibrate` and `flexhex reproduce
//! chen2002-decoupling`: `summary.json` (and the same as `summary.mat`), one Bode/coherence
//! SVG per decoupler and `report.html`, from a [`Calibration`] of the library.

use crate::error::Result;
use crate::output::{rows, write_atomic, write_json};
use crate::plot::{Band, Panel, Series, Style, render_svg};
use crate::report::{Block, render};
use flexhex::scenario::calibrate::{Calibration, Validation};
use serde_json::json;
use std::path::Path;

/// The summary written to `summary.json`.
pub fn summary(cal: &Calibration, source: &str) -> serde_json::Value {
    let by = |f: &dyn Fn(&Validation) -> f64| {
        let mut m = serde_json::Map::new();
        for v in &cal.validations {
            m.insert(v.name.to_string(), json!(f(v)));
        }
        serde_json::Value::Object(m)
    };
    // Unknown clip counts (a measured record, whose validations are no experiments) are
    // reported as "unknown", never 0.
    let known = cal.saturation.is_some();
    let saturation = cal.saturation.unwrap_or_default();
    let saturation_count: serde_json::Value = if known {
        json!(
            saturation.total()
                + cal
                    .validations
                    .iter()
                    .map(|v| v.saturation.map_or(0, |s| s.total()))
                    .sum::<usize>()
        )
    } else {
        json!("unknown")
    };
    let reliable = |v: &Validation| {
        v.coherence_band_mean
            .iter()
            .map(|&c| c >= flexhex::data::quality::COHERENCE_LIMIT)
            .collect::<Vec<_>>()
    };
    json!({
        "source": source,
        "channel": cal.channel + 1,
        "band_hz": [cal.band_hz.0, cal.band_hz.1],
        "separation_db": by(&|v| v.separation_db),
        "separation_all_channels_db": cal.validations.iter().map(|v| (v.name, v.separation_all_db.clone())).collect::<std::collections::BTreeMap<_, _>>(),
        "separation_db_by_channel": cal.validations.iter().map(|v| (v.name, v.separation_all_db.clone())).collect::<std::collections::BTreeMap<_, _>>(),
        "band": [cal.band_hz.0, cal.band_hz.1],
        "channels": cal.channels.iter().map(|c| c + 1).collect::<Vec<_>>(),
        "worst_reported_separation_db": by(&|v| cal.worst_reported_db(v)),
        "design_modes_hz": cal.design_modes_hz.to_vec(),
        "rga_number": by(&|v| v.rga_number),
        "mp_relative_error": cal.mp_relative_error,
        "design_mp_relative_error": cal.design_relative_error,
        "saturation_count": saturation_count,
        "stroke_saturation_identification": if known { json!(saturation.stroke) } else { json!("unknown") },
        "max_abs_extension_m": if known { json!(saturation.max_abs_extension_m) } else { json!("unknown") },
        "coherence_band_mean_by_channel": cal.validations.iter().map(|v| (v.name, v.coherence_band_mean.clone())).collect::<std::collections::BTreeMap<_, _>>(),
        "separation_reliable_by_channel": cal.validations.iter().map(|v| (v.name, reliable(v))).collect::<std::collections::BTreeMap<_, _>>(),
        "warnings": cal.warnings.iter().map(ToString::to_string).collect::<Vec<_>>(),
        "welch_nperseg": cal.welch_nperseg,
        "welch_averages": cal.welch_averages,
        "data_quality": cal.quality.as_ref().map(|q| q.channels.iter().map(|c| json!({
            "channel": c.channel,
            "min": c.min,
            "max": c.max,
            "clipped": c.clipped,
            "clip_fraction": c.clip_fraction,
            "dead": c.dead,
            "snr_db_lower_bound": c.snr_db,
        })).collect::<Vec<_>>()),
        "samples": cal.samples,
        "mp_identified": rows(&nalgebra::DMatrix::from_fn(6, 6, |i, j| cal.spde.x[(i, j)])),
        "mp_standard_error": cal.mp_standard_error.as_ref().map(|e| rows(&e.se)),
        "mp_standard_error_segments": cal.mp_standard_error.as_ref().map(|e| e.segments),
        "mp_design": rows(&cal.mp_design),
        "mp_true": cal.mp_true.as_ref().map(rows),
        "spde_condition_a": cal.spde.diagnostics.condition_a,
        "spde_condition_b": cal.spde.diagnostics.condition_b,
        "coriolis_energy_ratio": cal.coriolis.map(|c| c.coriolis_total),
        "decouplers": cal.validations.iter().map(|v| json!({
            "name": v.name,
            "input_transform": rows(&v.input_transform),
            "output_transform": rows(&v.output_transform),
        })).collect::<Vec<_>>(),
    })
}

/// The figure title of a decoupler.
pub fn title(name: &str) -> &'static str {
    match name {
        "jacobian_transpose" => "(a) J^T decoupling (design J)",
        "design_similarity" => "(b) V^T from the design Mp",
        _ => "(c) V^T from the identified Mp (SPDE)",
    }
}

/// The frequency axis of the figures: up to the Nyquist frequency or 4 x the highest design
/// mode (and 1.5 x the band's top), whichever is lower; from 1 Hz.
fn axis_hz(cal: &Calibration, f: &[f64]) -> (f64, f64) {
    let nyquist = f.last().copied().unwrap_or(0.0);
    let top = (4.0 * cal.design_modes_hz[5]).max(1.5 * cal.band_hz.1);
    (1.0, top.min(nyquist))
}

/// Coherence below which an off-diagonal estimate is drawn faint (not trusted as data).
pub const LOW_COHERENCE: f64 = 0.2;

/// What the report says about how the data were made: rows of (parameter, value), and the
/// design hexapod for the 3-D view (`None`: no view).
#[derive(Debug, Clone, Default)]
pub struct ReportContext {
    /// Experiment parameters (sample rate, excitation, record length, averages, window,
    /// scenario), as (name, value with unit).
    pub experiment: Vec<(String, String)>,
    /// The design hexapod, drawn in 3-D with its modes.
    pub hexapod: Option<flexhex::geometry::Hexapod>,
}

/// Welch averages of a record of `n` samples with segments of `nperseg` and the default
/// half overlap.
pub fn welch_averages(n: usize, nperseg: usize) -> usize {
    let step = (nperseg - nperseg / 2).max(1);
    if n < nperseg {
        0
    } else {
        (n - nperseg) / step + 1
    }
}

/// The experiment rows of a simulated calibration ([`flexhex::scenario::calibrate::Options`]).
pub fn experiment_rows(o: &flexhex::scenario::calibrate::Options) -> Vec<(String, String)> {
    let e = &o.excitation;
    let n = o.welch.nperseg;
    vec![
        ("scenario".into(), "simulated calibration (Chen & McInroy 2002 Sec. IV): identification experiment, SPDE, three decouplers, one validation experiment each".into()),
        ("plant".into(), format!("{:?}", o.plant)),
        ("sample rate".into(), format!("{} Hz", e.rate_hz)),
        ("excitation".into(), format!("six independent noise signals through order-{} Butterworth low-pass filters at {} Hz ({:?}) into the voice coils", e.order, e.cutoff_hz, e.amplitude)),
        ("identification record".into(), format!("{} samples = {:.2} s", e.samples, e.samples as f64 / e.rate_hz)),
        ("validation records".into(), format!("{} samples = {:.2} s each, {} N RMS on the largest motor force", o.validation_samples, o.validation_samples as f64 / e.rate_hz, o.validation_rms_n)),
        ("FRF estimate".into(), format!("H1 (Welch), Hann window, {} samples per segment ({:.3} Hz resolution), {} overlap, {} averages per validation record", n, e.rate_hz / n as f64, o.welch.overlap.map_or("half".to_string(), |v| v.to_string()), welch_averages(o.validation_samples, n))),
        ("metric band, channel".into(), format!("{}-{} Hz, channel {}", o.band_hz.0, o.band_hz.1, o.channel + 1)),
        ("seeds".into(), format!("plant {}, excitation and noise {}", o.plant_seed, o.seed)),
    ]
}

/// `v` rounded to 4 significant digits, in short form (`0.1247`, `-0.2`, `1.5`): the source
/// line is read by people; the exact values are in `summary.json`'s options.
fn sig4(v: f64) -> String {
    crate::config::short(format!("{v:.3e}").parse().unwrap_or(v))
}

/// The `source` line of a simulated calibration (the first line of the CLI's output and of
/// `summary.json`): the plant, the design, how the true plant departs from it, the seed.
pub fn simulated_source(o: &flexhex::scenario::calibrate::Options, seed: u64) -> String {
    use flexhex::sim::ManufacturingSpread;
    let error = match &o.counterweight_removed {
        Some(cw) => format!(
            "a {} kg counterweight at ({}, {}, {}) m in {{P}} removed",
            sig4(cw.mass),
            sig4(cw.position_p.x),
            sig4(cw.position_p.y),
            sig4(cw.position_p.z)
        ),
        None => "no counterweight removed".to_string(),
    };
    let spread = if o.spread == ManufacturingSpread::typical() {
        "typical manufacturing variances"
    } else if o.spread == ManufacturingSpread::default() {
        "no manufacturing variances"
    } else {
        "scaled manufacturing variances"
    };
    format!(
        "simulated {} plant: design {}, true plant with {error} and {spread} (seed {seed})",
        o.plant.name(),
        o.design.name
    )
}

/// The experiment rows of a calibration on a measured record of `samples` samples at
/// `rate_hz`.
pub fn measured_rows(cal: &Calibration, samples: usize, rate_hz: f64) -> Vec<(String, String)> {
    vec![
        ("scenario".to_string(), "measured record: SPDE on the whole record, the three decouplers applied to the same record (no separate validation experiments)".to_string()),
        ("sample rate".into(), format!("{rate_hz} Hz")),
        ("excitation".into(), "as recorded (the motor forces fm1..fm6 of the file)".into()),
        ("record length".into(), format!("{samples} samples = {:.2} s", samples as f64 / rate_hz)),
        ("FRF estimate".into(), format!("H1 (Welch), Hann window, {} samples per segment, half overlap, {} averages", cal.welch_nperseg, cal.welch_averages)),
    ]
}

fn matrix_table(m: &nalgebra::Matrix6<f64>) -> Block {
    Block::Table {
        header: std::iter::once("row".to_string())
            .chain((1..=6).map(|j| format!("col {j}")))
            .collect(),
        rows: (0..6)
            .map(|i| {
                std::iter::once(format!("{}", i + 1))
                    .chain((0..6).map(|j| format!("{:.5}", m[(i, j)])))
                    .collect()
            })
            .collect(),
    }
}

/// Short name of a decoupler for legends.
fn short(name: &str) -> &'static str {
    match name {
        "jacobian_transpose" => "J^T",
        "design_similarity" => "design V",
        _ => "identified V",
    }
}

/// Indices of the frequencies of a validation inside the plot axis ([`axis_hz`]).
fn freq_keep(v: &Validation, axis: (f64, f64)) -> Vec<usize> {
    let f = &v.frf.freq_hz;
    (0..f.len())
        .filter(|&k| f[k] > 0.0 && f[k] >= axis.0 && f[k] <= axis.1)
        .collect()
}

/// The output other than `channel` with the largest mean magnitude over the band.
fn largest_offdiag(v: &Validation, channel: usize, band: (f64, f64)) -> usize {
    let f = &v.frf.freq_hz;
    let mut best = (f64::NEG_INFINITY, if channel == 0 { 1 } else { 0 });
    for out in (0..6).filter(|&o| o != channel) {
        let db = v.frf.magnitude_db(out, channel);
        let (mut s, mut n) = (0.0, 0usize);
        for k in 0..f.len() {
            if f[k] >= band.0 && f[k] <= band.1 && db[k].is_finite() {
                s += db[k];
                n += 1;
            }
        }
        let m = if n > 0 {
            s / n as f64
        } else {
            f64::NEG_INFINITY
        };
        if m > best.0 {
            best = (m, out);
        }
    }
    best.1
}

fn metric_band(band: (f64, f64)) -> Band {
    Band {
        x0: band.0,
        x1: band.1,
        label: format!("metric band {}-{} Hz", band.0, band.1),
        masked: false,
    }
}

const MAG_LABEL: &str = "magnitude |y_i / u_c| (dB re 1 N/N)";

/// The paper's comparison figure (Chen & McInroy Figs. 2-4 on one set of axes): the studied
/// channel and its largest off-diagonal output under each decoupler.
fn comparison(path: &Path, cal: &Calibration) -> Result<String> {
    let c = cal.channel;
    let mut series = Vec::new();
    for v in &cal.validations {
        let keep = freq_keep(v, axis_hz(cal, &v.frf.freq_hz));
        let x: Vec<f64> = keep.iter().map(|&k| v.frf.freq_hz[k]).collect();
        let own = v.frf.magnitude_db(c, c);
        let j = largest_offdiag(v, c, cal.band_hz);
        let off = v.frf.magnitude_db(j, c);
        series.push(Series::line(
            format!("{}: y{} (channel)", short(v.name), c + 1),
            x.clone(),
            keep.iter().map(|&k| own[k]).collect(),
        ));
        series.push(Series {
            label: format!("{}: y{} (largest other)", short(v.name), j + 1),
            x,
            y: keep.iter().map(|&k| off[k]).collect(),
            style: Style::Dashed,
        });
    }
    let panel = Panel {
        title: format!(
            "u{} to y{} and its largest off-diagonal output under the three decouplers",
            c + 1,
            c + 1
        ),
        x_label: "frequency (Hz)".into(),
        y_label: MAG_LABEL.replace("u_c", &format!("u_{}", c + 1)),
        log_x: true,
        log_y: false,
        series,
        bands: vec![metric_band(cal.band_hz)],
    };
    render_svg(path, &[panel], 900, 480)
}

/// Write the Bode magnitude + coherence figure of column `channel` of a validation.
fn figure(
    path: &Path,
    v: &Validation,
    channel: usize,
    band: (f64, f64),
    axis: (f64, f64),
) -> Result<String> {
    let f = &v.frf.freq_hz;
    let keep = freq_keep(v, axis);
    let x: Vec<f64> = keep.iter().map(|&k| f[k]).collect();
    let mut mags = Vec::new();
    let mut faint = Vec::new();
    let mut cohs = Vec::new();
    for out in 0..6 {
        let db = v.frf.magnitude_db(out, channel);
        let coh = v.frf.ordinary_coherence(out, channel);
        if out == channel {
            mags.push(Series {
                label: format!("y{} (channel)", out + 1),
                x: x.clone(),
                y: keep.iter().map(|&k| db[k]).collect(),
                style: Style::Markers,
            });
        } else {
            let ok = |k: usize| coh[k] >= LOW_COHERENCE;
            mags.push(Series::line(
                format!("y{}", out + 1),
                x.clone(),
                keep.iter()
                    .map(|&k| if ok(k) { db[k] } else { f64::NAN })
                    .collect(),
            ));
            faint.push(Series {
                label: if faint.is_empty() {
                    format!("coherence < {LOW_COHERENCE} (not trusted)")
                } else {
                    String::new()
                },
                x: x.clone(),
                y: keep
                    .iter()
                    .map(|&k| if ok(k) { f64::NAN } else { db[k] })
                    .collect(),
                style: Style::Faint,
            });
        }
        cohs.push(Series {
            label: if out == channel {
                format!("y{} (channel)", out + 1)
            } else {
                format!("y{}", out + 1)
            },
            x: x.clone(),
            y: keep.iter().map(|&k| coh[k]).collect(),
            style: if out == channel {
                Style::Markers
            } else {
                Style::Line
            },
        });
    }
    mags.extend(faint);
    cohs.push(Series {
        label: format!("threshold {LOW_COHERENCE}"),
        x: vec![
            x.first().copied().unwrap_or(1.0),
            x.last().copied().unwrap_or(400.0),
        ],
        y: vec![LOW_COHERENCE; 2],
        style: Style::Faint,
    });
    let panels = [
        Panel {
            title: format!(
                "{}: u{} to y, separation {:.1} dB over {}-{} Hz",
                title(v.name),
                channel + 1,
                v.separation_db,
                band.0,
                band.1
            ),
            x_label: "frequency (Hz)".into(),
            y_label: MAG_LABEL.replace("u_c", &format!("u_{}", channel + 1)),
            log_x: true,
            log_y: false,
            series: mags,
            bands: vec![metric_band(band)],
        },
        Panel {
            title: "ordinary coherence".into(),
            x_label: "frequency (Hz)".into(),
            y_label: "coherence (1)".into(),
            log_x: true,
            log_y: false,
            series: cohs,
            bands: vec![metric_band(band)],
        },
    ];
    render_svg(path, &panels, 900, 380)
}

/// The calibration report rendered in memory: what [`write_report_with`] writes, byte for
/// byte.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderedReport {
    /// The summary (`summary.json`, and `summary.mat` as a MAT file).
    pub summary: serde_json::Value,
    /// The figures: (file name, SVG text): `comparison.svg`, then one `NAME.svg` per
    /// decoupler.
    pub figures: Vec<(String, String)>,
    /// `report.html`, with the figures inlined as SVG.
    pub html: String,
}

/// Write the report directory: summary.json, one SVG per decoupler, report.html.
///
/// # Errors
/// IO failures ([`crate::error::Error::Runtime`]).
pub fn write_report(dir: &Path, cal: &Calibration, source: &str) -> Result<serde_json::Value> {
    write_report_with(dir, cal, source, &ReportContext::default())
}

/// [`write_report`] with the experiment's parameters and the design hexapod (3-D view).
///
/// # Errors
/// IO failures ([`crate::error::Error::Runtime`]).
pub fn write_report_with(
    dir: &Path,
    cal: &Calibration,
    source: &str,
    ctx: &ReportContext,
) -> Result<serde_json::Value> {
    let r = render_report_with(cal, source, ctx)?;
    for (name, svg) in &r.figures {
        write_atomic(&dir.join(name), svg.as_bytes())?;
    }
    write_json(&dir.join("summary.json"), &r.summary)?;
    crate::output::write_doc(&dir.join("summary.mat"), &r.summary)?;
    write_atomic(&dir.join("report.html"), r.html.as_bytes())?;
    Ok(r.summary)
}

/// [`render_report_with`] without experiment parameters or 3-D view.
///
/// # Errors
/// A figure that cannot be drawn ([`crate::error::Error::Runtime`]).
pub fn render_report(cal: &Calibration, source: &str) -> Result<RenderedReport> {
    render_report_with(cal, source, &ReportContext::default())
}

/// Render the report (summary, figures, the HTML with the figures inlined) without writing
/// files.
///
/// # Errors
/// A figure that cannot be drawn ([`crate::error::Error::Runtime`]).
pub fn render_report_with(
    cal: &Calibration,
    source: &str,
    ctx: &ReportContext,
) -> Result<RenderedReport> {
    let s = summary(cal, source);
    let mut figures = Vec::new();
    let ch = cal.channel + 1;
    let sep = |n: &str| {
        cal.validations
            .iter()
            .find(|v| v.name == n)
            .map(|v| v.separation_db)
    };
    let verdict = match (
        sep("jacobian_transpose"),
        sep("design_similarity"),
        sep("identified_similarity"),
    ) {
        (Some(j), Some(d), Some(i)) => format!(
            "Verdict: channel {ch} stands {i:.1} dB above the largest other output with the identified V, {d:.1} dB with the design V and {j:.1} dB with J^T (mean over {}-{} Hz); the identified Mp gains {:.1} dB over the design model{}. {}",
            cal.band_hz.0,
            cal.band_hz.1,
            i - d,
            cal.mp_relative_error.map_or(String::new(), |e| format!(
                " and is within {:.2} % of the true Mp (the design model: {})",
                100.0 * e,
                cal.design_relative_error
                    .map_or("n/a".into(), |d| format!("{:.2} %", 100.0 * d))
            )),
            if i > d && d > j {
                "Same order as Chen & McInroy 2002 (Figs. 2-4: J^T barely separates channel 5, the design V about 10 dB, the identified V about 20 dB): identified V > design V > J^T."
            } else if i > d && i > j {
                "The identified V separates best, as in Chen & McInroy 2002 (Figs. 2-4), but the design V does not beat J^T here as it does in the paper."
            } else {
                "Unlike Chen & McInroy 2002 (Figs. 2-4), the identified V is not the best decoupler here."
            }
        ),
        _ => "Verdict: not all three decouplers were validated.".into(),
    };
    let mut experiment = vec![
        vec!["data source".to_string(), source.to_string()],
        vec![
            "samples used for identification".into(),
            cal.samples.to_string(),
        ],
    ];
    experiment.extend(
        ctx.experiment
            .iter()
            .map(|(k, v)| vec![k.clone(), v.clone()]),
    );
    let mut blocks = vec![
        Block::Html(format!("<p class=\"verdict\">{}</p>\n", esc(&verdict))),
        Block::Heading("What was done".into()),
        Block::Text(format!(
            "Excite the six voice coils, record base forces f_b and payload strut-axis accelerations, identify the joint-space mass-inertia matrix Mp by SPDE, build three static decouplers from it, then measure the decoupled dirty box from u to y for each and report how well channel {ch} stands out."
        )),
        Block::Table {
            header: vec!["parameter".into(), "value".into()],
            rows: experiment,
        },
        Block::Heading("Definitions".into()),
        Block::Table {
            header: vec!["term".into(), "meaning".into()],
            rows: vec![
                vec!["dirty box".into(), "the hexapod with its base free to move, seen from the motor forces f_m to the base (strut) forces f_b: f_b = Mp s^2 (Mp s^2 + B s + K)^-1 f_m (Chen & McInroy eq. 10 with q_s = 0, F_e = 0). The decoupled plant is u -> y with f_m = T_u u, y = T_y f_b.".into()],
                vec!["decouplers".into(), "J^T: u = J^T f_m, y = J^T f_b (eqs. 17-18). V (simultaneous diagonalization by similarity, Sec. III-B.1): u = V^T f_m, y = V^T f_b (eqs. 11-12) with V the orthogonal eigenvectors of Mp = V D V^T (eq. 5), Mp either the design model's or the identified one; with B and K scaled identities, (10) becomes y = D s^2 (D s^2 + B s + K)^-1 u + (base and exogenous terms), a diagonal transfer matrix (the unnumbered equation after eq. 12; eq. 13 is the congruence transform C's quiet-box result, not V's).".into()],
                vec!["SPDE".into(), "Mp_hat = U Sigma_1^-1 V Sigma_2 V^T Sigma_1^-1 U^T (Chen & McInroy eq. 16), the SPD solution of X P X = Q with P = A^T A (accelerations), Q = B^T B (base forces), from f_b = Mp p_u'' (eq. 15).".into()],
                vec!["separation".into(), format!("20 log10(|G_cc| / max_(i != c) |G_ic|) in dB for input channel c = {ch}, averaged over the metric band: how far the channel's own output stands above the largest other output. 20 dB = 10 times.")],
                vec!["RGA number".into(), "|| RGA(G) - I ||_sum with RGA(G) = G .* G^-T, averaged over the band: 0 for a diagonal plant, independent of input and output scaling (unlike the separation).".into()],
                vec!["Mp error".into(), "||Mp_hat - Mp_true||_F / ||Mp_true||_F (relative Frobenius error; only for simulated data, where Mp_true is known).".into()],
                vec!["coherence".into(), format!("ordinary coherence |S_uy|^2 / (S_uu S_yy) of one input with one output (1 = linear, noise-free). All six inputs are excited at once, so the other five inputs count as noise in it: an off-diagonal output that is small relative to what the other inputs put into it has low coherence. Off-diagonal estimates with coherence below {LOW_COHERENCE} are drawn faint grey: they are not trusted as data.")],
            ],
        },
        Block::Heading("Results".into()),
        Block::Table {
            header: vec![
                "decoupler".into(),
                "separation (dB)".into(),
                "RGA number".into(),
            ],
            rows: cal
                .validations
                .iter()
                .map(|v| {
                    vec![
                        title(v.name).into(),
                        format!("{:.1}", v.separation_db),
                        format!("{:.3e}", v.rga_number),
                    ]
                })
                .collect(),
        },
        Block::Table {
            header: vec!["quantity".into(), "value".into()],
            rows: vec![
                vec!["samples (identification)".into(), cal.samples.to_string()],
                vec![
                    "Mp relative error, identified".into(),
                    cal.mp_relative_error
                        .map_or("n/a (measured data)".into(), |e| format!("{e:.3e}")),
                ],
                vec![
                    "Mp relative error, design model".into(),
                    cal.design_relative_error
                        .map_or("n/a".into(), |e| format!("{e:.3e}")),
                ],
                vec![
                    "saturation count (all experiments)".into(),
                    s["saturation_count"].to_string(),
                ],
                vec![
                    "Welch segments (validation FRFs)".into(),
                    format!(
                        "nperseg {} ({} averages)",
                        cal.welch_nperseg, cal.welch_averages
                    ),
                ],
                vec![
                    "Coriolis energy ratio (measured)".into(),
                    cal.coriolis
                        .map_or("n/a".into(), |c| format!("{:.3e}", c.coriolis_total)),
                ],
                vec![
                    "SPDE condition numbers of A, B".into(),
                    format!("{:.3e}, {:.3e}", cal.spde.diagnostics.condition_a, cal.spde.diagnostics.condition_b),
                ],
            ],
        },
    ];
    let cmp = comparison(Path::new("comparison.svg"), cal)?;
    blocks.push(Block::Heading(format!(
        "Channel {ch} under the three decouplers (Chen & McInroy Figs. 2-4 on one set of axes)"
    )));
    blocks.push(Block::Figure {
        svg: cmp.clone(),
        caption: format!("Solid: |y{ch}/u{ch}|, the channel; dashed: the other output with the largest mean magnitude over the metric band (shaded), for each decoupler. The gap between a solid line and its dashed line is the separation. Also written as comparison.svg."),
    });
    figures.push(("comparison.svg".to_string(), cmp));
    blocks.push(Block::Heading(
        "Mass-inertia matrices (joint space, kg)".into(),
    ));
    blocks.push(Block::Text(
        "Design Mp (from the design parameters, eq. 1.10 of Chen 2001):".into(),
    ));
    blocks.push(matrix_table(&cal.mp_design));
    blocks.push(Block::Text("Identified Mp (SPDE, eq. 16):".into()));
    blocks.push(matrix_table(&nalgebra::Matrix6::from_fn(|i, j| {
        cal.spde.x[(i, j)]
    })));
    if let Some(se) = &cal.mp_standard_error {
        blocks.push(Block::Text(format!(
            "Standard errors of the identified Mp (batch means over {} independent segments of the record, kg):",
            se.segments
        )));
        blocks.push(matrix_table(&nalgebra::Matrix6::from_fn(|i, j| {
            se.se[(i, j)]
        })));
    }
    if let Some(t) = &cal.mp_true {
        blocks.push(Block::Text("True Mp of the simulated plant:".into()));
        blocks.push(matrix_table(t));
    }
    if !cal.warnings.is_empty() {
        blocks.push(Block::Heading("Warnings".into()));
        blocks.push(Block::Text(
            cal.warnings
                .iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
                .join("; "),
        ));
    }
    for v in &cal.validations {
        let name = format!("{}.svg", v.name);
        let svg = figure(
            Path::new(&name),
            v,
            cal.channel,
            cal.band_hz,
            axis_hz(cal, &v.frf.freq_hz),
        )?;
        blocks.push(Block::Heading(title(v.name).into()));
        blocks.push(Block::Figure {
            svg: svg.clone(),
            caption: format!("Bode magnitude and ordinary coherence from u{ch} to all six outputs; the channel's own output is drawn with crosses, the metric band is shaded, off-diagonal estimates with coherence below {LOW_COHERENCE} are faint grey."),
        });
        figures.push((name, svg));
    }
    blocks.push(Block::Note(format!(
        "Why the channel's own coherence dips near 20-30 Hz: there the suspension modes put the largest response of the other five inputs (all excited at once) into y{ch}; with ordinary (single-input) coherence that response counts as noise, so the coherence of the channel falls although the estimate of G_{ch}{ch} is not worse for it. The dip lies below the metric band. Above about 150 Hz the off-diagonal outputs are far below the channel and the other inputs' contribution dominates them, so their coherence drops below {LOW_COHERENCE}: those traces are the noise floor of the estimate, not coupling."
    )));
    if let Some(hex) = &ctx.hexapod {
        match flexhex::model::scene::scene(hex) {
            Ok(sc) => {
                blocks.push(Block::Heading(
                    "The design hexapod in 3-D and its modes".into(),
                ));
                blocks.push(Block::Html(crate::view3d::fragment("view3d", &sc)));
            }
            Err(e) => blocks.push(Block::Note(format!("No 3-D view: {e}"))),
        }
    }
    let html = render("flexhex calibration report", &blocks);
    Ok(RenderedReport {
        summary: s,
        figures,
        html,
    })
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
