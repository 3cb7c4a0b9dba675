//! `flexhex excite`: excitation signals for an identification experiment (Chen & McInroy
//! Sec. V), written as a CSV of motor force commands `time,fm1..fm6`, with the Appendix
//! bound (eq. 28) on the neglected Coriolis term for the chosen band.

use crate::error::{CliError, CliResult, input_err};
use flexhex::reference::{UW_STROKE, UW_STRUT_LENGTH};
use flexhex::signal::coriolis::{
    SIGMA_UNIFORM, band_for_ratio, energy_ratio_bound, energy_ratio_stationary,
};
use flexhex::signal::excitation::{Amplitude, ExcitationStream, MultisineConfig, NoiseConfig};
use flexhex_io::dataset::RowWriter;
use flexhex_io::output::{Staged, to_json};
use serde_json::json;
use std::f64::consts::PI;
use std::path::PathBuf;

/// Which excitation.
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Gaussian white noise through a Butterworth low-pass (the UW experiment).
    Noise,
    /// Random-phase multisine on the DFT lines of one period inside the band.
    Multisine,
}

/// Arguments of `flexhex excite`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Duration (s); the sample count is `round(seconds * rate)`.
    #[arg(long, allow_negative_numbers = true, conflicts_with = "samples")]
    seconds: Option<f64>,
    /// Samples per channel (default 262144, the UW experiment's 256K).
    #[arg(long)]
    samples: Option<usize>,
    /// Sample rate (Hz).
    #[arg(long, allow_negative_numbers = true, default_value_t = 5000.0)]
    rate: f64,
    /// Band edge (Hz): the low-pass cutoff for noise, the highest line for a multisine.
    #[arg(long, allow_negative_numbers = true, default_value_t = 80.0)]
    cutoff: f64,
    /// Lowest multisine line (Hz).
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.0)]
    low: f64,
    /// Butterworth order of the noise low-pass.
    #[arg(long, default_value_t = 4)]
    order: usize,
    /// Multisine period (samples; default 4096 when it divides the sample count, else the
    /// whole record).
    #[arg(long)]
    period: Option<usize>,
    /// Signal kind.
    #[arg(long, value_enum, default_value_t = Kind::Noise)]
    kind: Kind,
    /// RMS of every channel (N).
    #[arg(long, allow_negative_numbers = true, conflicts_with = "peak")]
    rms: Option<f64>,
    /// Peak absolute value of every channel (N), instead of --rms.
    #[arg(long, allow_negative_numbers = true)]
    peak: Option<f64>,
    /// Seed of the random streams (one stream per channel).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Strut length L for the eq. (28) bound (m; default the uw hexapod's 16 in).
    #[arg(long, allow_negative_numbers = true, default_value_t = UW_STRUT_LENGTH)]
    strut_length: f64,
    /// Strut stroke S of +-S for the eq. (28) bound (m; default the uw hexapod's 0.025 in).
    #[arg(long, allow_negative_numbers = true, default_value_t = UW_STROKE)]
    stroke: f64,
    /// Output CSV (columns time,fm1..fm6; motor force commands in N).
    #[arg(long)]
    out: PathBuf,
    /// Print a JSON summary instead of tables.
    #[arg(long)]
    json: bool,
}

/// Bands (Hz) at which the eq. (28) bound is tabulated, besides the chosen one.
const TABLE_BANDS_HZ: [f64; 6] = [20.0, 40.0, 80.0, 160.0, 320.0, 640.0];

/// Output size charged per sample (one CSV row `time,fm1..fm6`) by the cap on the output
/// size and run time ([`crate::budget::check_output`]). The rows are streamed (noise in
/// constant memory, a multisine holds one period), so the size written, not memory, is what
/// grows with `--samples`. Values are written in shortest round-trip positional notation,
/// so a row's length depends on the amplitude: measured over 1e5 rows, 125 B a row at
/// `--rms 1`, 143 B at `--rms 1e-3`, 179 B at `--rms 1e-9`, 197 B (longest 207 B) at
/// `--rms 1e-12`; 216 B covers amplitudes down to about 1e-12 N (smaller ones write longer
/// rows than charged).
const BYTES_PER_SAMPLE: u64 = 216;

use flexhex::signal::excitation::MAX_WARMUP_SAMPLES;

fn positive(flag: &str, v: f64, unit: &str) -> CliResult<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(CliError::input(format!(
            "{flag} {v}{unit}: must be positive and finite"
        )))
    }
}

/// Validate the flags, naming each bad one with its value.
fn check(args: &Args) -> CliResult<usize> {
    positive("--rate", args.rate, " Hz")?;
    let nyquist = args.rate / 2.0;
    if !(args.cutoff.is_finite() && args.cutoff > 0.0 && args.cutoff < nyquist) {
        return Err(CliError::input(format!(
            "--cutoff {} Hz: must be > 0 and below the Nyquist frequency {nyquist} Hz of --rate {}",
            args.cutoff, args.rate
        )));
    }
    if args.kind == Kind::Multisine
        && !(args.low.is_finite() && args.low >= 0.0 && args.low <= args.cutoff)
    {
        return Err(CliError::input(format!(
            "--low {} Hz: must be >= 0 and <= --cutoff {} Hz",
            args.low, args.cutoff
        )));
    }
    if !(1..=64).contains(&args.order) {
        return Err(CliError::input(format!(
            "--order {}: must be in 1..=64",
            args.order
        )));
    }
    if let Some(v) = args.rms {
        positive("--rms", v, " N")?;
    }
    if let Some(v) = args.peak {
        positive("--peak", v, " N")?;
    }
    positive("--strut-length", args.strut_length, " m")?;
    positive("--stroke", args.stroke, " m")?;
    if args.stroke >= 0.5 * args.strut_length {
        return Err(CliError::input(format!(
            "--stroke {} m: eq. (28) needs the stroke below half the strut length {} m",
            args.stroke, args.strut_length
        )));
    }
    let samples = match (args.seconds, args.samples) {
        (Some(s), _) => {
            positive("--seconds", s, " s")?;
            let n = (s * args.rate).round();
            if n > 1e9 {
                return Err(CliError::input(format!(
                    "--seconds {s}: {n} samples at --rate {} is more than 1e9",
                    args.rate
                )));
            }
            let n = n as usize;
            if n < 2 {
                return Err(CliError::input(format!(
                    "--seconds {s}: gives {n} samples at --rate {}, need at least 2",
                    args.rate
                )));
            }
            n
        }
        (None, Some(n)) => {
            if n < 2 {
                return Err(CliError::input(format!(
                    "--samples {n}: must be at least 2"
                )));
            }
            n
        }
        (None, None) => 262_144,
    };
    let flag = if args.seconds.is_some() {
        "--seconds/--rate (samples)"
    } else {
        "--samples"
    };
    crate::budget::check_output(flag, samples as u64, BYTES_PER_SAMPLE, "row")?;
    if args.kind == Kind::Noise {
        // The filter warm-up of band_limited_noise: ceil(20 rate / cutoff) samples per channel.
        let warmup = (20.0 * args.rate / args.cutoff).ceil();
        if !(warmup <= MAX_WARMUP_SAMPLES as f64) {
            return Err(CliError::input(format!(
                "--rate {:e} Hz / --cutoff {:e} Hz: the filter warm-up ceil(20 rate / cutoff) = {warmup:e} samples exceeds the limit {MAX_WARMUP_SAMPLES:e} (about {} s); raise --cutoff or lower --rate",
                args.rate,
                args.cutoff,
                MAX_WARMUP_SAMPLES / 1_000_000
            )));
        }
    }
    Ok(samples)
}

fn generate(args: &Args, samples: usize) -> CliResult<ExcitationStream> {
    let amplitude = match (args.rms, args.peak) {
        (_, Some(p)) => Amplitude::Peak(p),
        (Some(r), None) => Amplitude::Rms(r),
        (None, None) => Amplitude::Rms(1.0),
    };
    match args.kind {
        Kind::Noise => ExcitationStream::noise(&NoiseConfig {
            rate_hz: args.rate,
            samples,
            cutoff_hz: args.cutoff,
            order: args.order,
            amplitude,
            seed: args.seed,
        })
        .map_err(input_err("excite")),
        Kind::Multisine => {
            let period = match args.period {
                Some(p) => {
                    if p < 4 || !samples.is_multiple_of(p) {
                        return Err(CliError::input(format!(
                            "--period {p}: must be at least 4 and divide the sample count {samples}"
                        )));
                    }
                    p
                }
                None if samples.is_multiple_of(4096) => 4096,
                None => samples,
            };
            ExcitationStream::multisine(&MultisineConfig {
                rate_hz: args.rate,
                period_samples: period,
                periods: samples / period,
                low_hz: args.low,
                high_hz: args.cutoff,
                amplitude,
                seed: args.seed,
            })
            .map_err(input_err("excite"))
        }
    }
}

/// Run `flexhex excite`.
///
/// # Errors
/// Bad flags: [`CliError::Input`] naming the flag and value; the CSV cannot be written:
/// [`CliError::Runtime`].
pub fn run(args: Args) -> CliResult<()> {
    let samples = check(&args)?;
    let stream = generate(&args, samples)?;
    let e = stream.stats().clone();
    if let Some((i, v)) = stream.first_non_finite() {
        let (flag, val) = match (args.peak, args.rms) {
            (Some(p), _) => ("--peak", p),
            (None, Some(r)) => ("--rms", r),
            (None, None) => ("--rms", 1.0),
        };
        return Err(CliError::input(format!(
            "{flag} {val:e} N: gives a non-finite force {v} on channel fm{}; choose a smaller amplitude",
            i + 1
        )));
    }
    let (l, s) = (args.strut_length, args.stroke);
    let bound_at = |f_hz: f64| energy_ratio_bound(l, s, 2.0 * PI * f_hz, SIGMA_UNIFORM);
    let chosen = bound_at(args.cutoff).map_err(input_err("eq. (28)"))?;
    let stationary = energy_ratio_stationary(l, s, SIGMA_UNIFORM).map_err(input_err("eq. (28)"))?;
    let widest_hz =
        band_for_ratio(l, s, 0.01, SIGMA_UNIFORM).map_err(input_err("eq. (28)"))? / (2.0 * PI);
    let mut table = Vec::new();
    for f in TABLE_BANDS_HZ {
        table.push((f, bound_at(f).map_err(input_err("eq. (28)"))?));
    }
    // written row by row (the CSV: header `time,fm1,...,fm6`, time `k / rate`) into a staged
    // temporary, renamed into place when complete
    let mut staged = Staged::new();
    let names = ["time", "fm1", "fm2", "fm3", "fm4", "fm5", "fm6"].map(String::from);
    let mut w = RowWriter::csv(&mut staged, &args.out, None, &names)?;
    for (k, r) in stream.enumerate() {
        w.row(&[k as f64 / e.rate_hz, r[0], r[1], r[2], r[3], r[4], r[5]])?;
    }
    w.finish()?;
    staged.commit()?;
    let kind = match args.kind {
        Kind::Noise => "noise",
        Kind::Multisine => "multisine",
    };
    if args.json {
        let v = json!({
            "kind": kind,
            "out": args.out.display().to_string(),
            "columns": ["time", "fm1", "fm2", "fm3", "fm4", "fm5", "fm6"],
            "rate_hz": e.rate_hz,
            "samples": e.len(),
            "seconds": e.len() as f64 / e.rate_hz,
            "seed": args.seed,
            "band_hz": [e.band_hz.0, e.band_hz.1],
            "butterworth_order": if args.kind == Kind::Noise { json!(args.order) } else { json!(null) },
            "period_samples": e.period_samples,
            "rms": e.rms,
            "peak": e.peak,
            "crest_factor": e.crest_factor,
            "coriolis": {
                "equation": "Chen & McInroy eq. (28)",
                "strut_length_m": l,
                "stroke_m": s,
                "sigma": SIGMA_UNIFORM,
                "band_hz": args.cutoff,
                "bound": chosen,
                "bounds": table.iter().map(|(f, b)| json!({"band_hz": f, "bound": b})).collect::<Vec<_>>(),
                "widest_band_hz_for_bound_0_01": widest_hz,
                "stationary_estimate": stationary,
            },
        });
        println!("{}", to_json(&v)?);
        return Ok(());
    }
    println!(
        "excitation: {kind}, 6 channels x {} samples at {} Hz ({:.3} s), band {}-{} Hz{}, seed {}",
        e.len(),
        e.rate_hz,
        e.len() as f64 / e.rate_hz,
        e.band_hz.0,
        e.band_hz.1,
        match (args.kind, e.period_samples) {
            (Kind::Noise, _) => format!(" (Butterworth order {})", args.order),
            (Kind::Multisine, Some(p)) => format!(" (period {p} samples)"),
            (Kind::Multisine, None) => String::new(),
        },
        args.seed
    );
    println!("  channel   rms (N)    peak (N)   crest");
    for i in 0..6 {
        println!(
            "  fm{}    {:>9.4}  {:>9.4}  {:>6.2}",
            i + 1,
            e.rms[i],
            e.peak[i],
            e.crest_factor[i]
        );
    }
    println!("wrote {} (columns time,fm1..fm6)", args.out.display());
    println!();
    println!(
        "Coriolis term vs strut acceleration, energy-ratio bound E2/E1 of Chen & McInroy eq. (28)"
    );
    println!(
        "  strut L = {:.4} m, stroke +-{:.3} mm, sigma = 1/sqrt(3) (x, y, z uniform on (-1, 1))",
        l,
        s * 1e3
    );
    println!("  band (Hz)   E2/E1 bound");
    let mut rows: Vec<(f64, f64)> = table.clone();
    if !TABLE_BANDS_HZ.contains(&args.cutoff) {
        rows.push((args.cutoff, chosen));
        rows.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    for (f, b) in rows {
        let mark = if f == args.cutoff { "  <- chosen" } else { "" };
        println!("  {f:>9.1}   {b:>11.3e}{mark}");
    }
    println!(
        "  widest band keeping the bound <= 0.01 (two orders of magnitude): {widest_hz:.1} Hz"
    );
    println!(
        "  (eq. (28) grows as W^2 and is conservative: for stationary noise the expected ratio is \
         {stationary:.1e}, independent of the band)"
    );
    Ok(())
}
