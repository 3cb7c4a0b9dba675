//! `flexhex identify`: estimate the joint-space mass-inertia matrix Mp from a dataset of
//! base forces and strut-axis accelerations (Chen & McInroy Sec. IV), streaming the file
//! once through the Gram accumulator (constant memory).
//!
//! With `A` = accelerations `acc1..acc6` (rows = samples) and `B` = base forces `fb1..fb6`,
//! `f_b = Mp p_u` (Chen & McInroy eq. (15)) is `A Mp ~ B`.

use crate::error::{CliError, CliResult};
use flexhex::data::quality::QualityMonitor;
use flexhex::identify::uncertainty::DEFAULT_SEGMENTS;
use flexhex::identify::{
    Diagnostics, Gram, IdentifyError, SegmentedGram, ols, spde, spde_rank_deficient,
    symmetric_procrustes,
};
use flexhex_io::dataset::{ReadOptions, for_each_sample_block};
use flexhex_io::output::{rows, to_json, write_doc};
use std::path::PathBuf;

/// The estimator.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Symmetric positive definite estimate (Chen 2001 eq. 3.11, Chen & McInroy eq. 16).
    Spde,
    /// Symmetric Procrustes (Higham 1988): least squares over symmetric Mp.
    Sp,
    /// Ordinary least squares, unconstrained (plus its symmetric part).
    Ls,
    /// SPDE for rank-deficient base forces (Chen 2001 Corollary 3.8).
    SpdeRankDeficient,
}

impl Method {
    fn name(self) -> &'static str {
        match self {
            Method::Spde => "spde",
            Method::Sp => "sp",
            Method::Ls => "ls",
            Method::SpdeRankDeficient => "spde-rank-deficient",
        }
    }
}

/// Arguments of `flexhex identify`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Dataset: CSV (header row), NPY (with FILE.npy.json sidecar or --columns) or MAT
    /// (v5/v7: variables time, fb1..6, acc1..6, or a matrix with a `columns` cell array, or
    /// any layout through --map).
    #[arg(long)]
    pub data: PathBuf,
    /// Estimator.
    #[arg(long, value_enum, default_value = "spde")]
    pub method: Method,
    /// Print machine JSON instead of a readable table.
    #[arg(long)]
    pub json: bool,
    /// Also write the result to this file (atomically): JSON, or a MAT-file if it ends in
    /// `.mat` (the JSON keys as variables).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Sample rate (Hz), overriding the file's metadata (not needed for identification).
    #[arg(long)]
    pub rate: Option<f64>,
    /// Column names of an NPY dataset, comma separated (overrides the sidecar).
    #[arg(long, value_delimiter = ',')]
    pub columns: Option<Vec<String>>,
    /// Channel map of a MAT-file dataset: TOML lines `column = "path in the file"`, e.g.
    /// `acc1 = "exp.Y(3).Data"` (dSPACE ControlDesk recordings).
    #[arg(long, value_name = "FILE.toml")]
    pub map: Option<PathBuf>,
    /// Accept a record with more clipped samples than the limit (0.1 % of a channel's
    /// samples at its extreme values); reported as a warning.
    #[arg(long)]
    pub allow_clipping: bool,
}

/// The JSON result of `flexhex identify`.
#[derive(serde::Serialize)]
struct Report {
    method: &'static str,
    data: String,
    /// Mp estimate, kg (6 x 6 rows).
    estimate: Vec<Vec<f64>>,
    /// The symmetric part (method `ls` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    estimate_symmetric: Option<Vec<Vec<f64>>>,
    samples: u64,
    rate_hz: Option<f64>,
    condition_a: f64,
    condition_b: f64,
    residual: f64,
    area_criterion: f64,
    eigenvalues: Vec<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rank: Option<usize>,
    /// Batch-means standard error of each entry of `estimate` (kg; independent segments of
    /// the record, `flexhex::identify::uncertainty`); absent for a record too short to split.
    standard_error: Option<Vec<Vec<f64>>>,
    /// Segments of the standard error.
    standard_error_segments: Option<usize>,
    /// Saturation counts of a measured file: unknown (the gates below look for clipping).
    saturation_count: &'static str,
    /// Data-quality warnings (clipping below the limit or allowed, low SNR).
    warnings: Vec<String>,
    /// Per channel: clipped fraction and the first-difference SNR bound (dB).
    data_quality: Vec<serde_json::Value>,
}

/// Run `flexhex identify`.
pub fn run(args: Args) -> CliResult<()> {
    let path = &args.data;
    if let Some(out) = &args.out {
        let mut inputs = vec![("--data", path.as_path())];
        if let Some(m) = &args.map {
            inputs.push(("--map", m.as_path()));
        }
        flexhex_io::output::refuse_same_path(&inputs, &[("--out", out.as_path())])?;
    }
    let opts = ReadOptions {
        rate_hz: args.rate,
        columns: args.columns.clone(),
        map: args.map.clone(),
    };
    let lib = |e: IdentifyError| CliError::input(format!("identify {}: {e}", path.display()));
    let mut gram = Gram::new(6).map_err(lib)?;
    let mut monitor = QualityMonitor::new();
    let mut segments = SegmentedGram::new(6).map_err(lib)?;
    let summary = for_each_sample_block(path, &opts, |samples| {
        monitor.push_all(samples);
        segments.push_samples_and(&mut gram, samples).map_err(lib)
    })?;
    let quality = monitor.report();
    let warnings = quality
        .gate(args.allow_clipping)
        .map_err(|e| CliError::input(format!("identify {}: {e}", path.display())))?;
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    let (x, sym, d, rank): (_, _, Diagnostics, _) = match args.method {
        Method::Spde => {
            let e = spde(&gram).map_err(lib)?;
            (e.x, None, e.diagnostics, Some(e.rank))
        }
        Method::SpdeRankDeficient => {
            let e = spde_rank_deficient(&gram).map_err(lib)?;
            (e.x, None, e.diagnostics, Some(e.rank))
        }
        Method::Sp => {
            let e = symmetric_procrustes(&gram).map_err(lib)?;
            (e.x, None, e.diagnostics, None)
        }
        Method::Ls => {
            let e = ols(&gram).map_err(lib)?;
            (e.x, Some(rows(&e.symmetric)), e.diagnostics, None)
        }
    };
    let method = args.method;
    let se = segments
        .standard_errors(DEFAULT_SEGMENTS, |g| {
            Ok(match method {
                Method::Spde => spde(g)?.x,
                Method::SpdeRankDeficient => spde_rank_deficient(g)?.x,
                Method::Sp => symmetric_procrustes(g)?.x,
                Method::Ls => ols(g)?.x,
            })
        })
        .map_err(lib)?;
    let report = Report {
        standard_error: se.as_ref().map(|e| rows(&e.se)),
        standard_error_segments: se.as_ref().map(|e| e.segments),
        method: args.method.name(),
        data: path.display().to_string(),
        estimate: rows(&x),
        estimate_symmetric: sym,
        samples: d.samples,
        rate_hz: summary.rate_hz,
        condition_a: d.condition_a,
        condition_b: d.condition_b,
        residual: d.residual,
        area_criterion: d.area_criterion,
        eigenvalues: d.eigenvalues,
        rank,
        saturation_count: "unknown",
        warnings: warnings.iter().map(ToString::to_string).collect(),
        data_quality: quality
            .channels
            .iter()
            .map(|c| {
                serde_json::json!({
                    "channel": c.channel,
                    "clipped": c.clipped,
                    "clip_fraction": c.clip_fraction,
                    "snr_db_lower_bound": c.snr_db,
                })
            })
            .collect(),
    };
    if let Some(out) = &args.out {
        write_doc(out, &report)?;
    }
    if args.json {
        println!("{}", to_json(&report)?);
    } else {
        print_table(&report);
    }
    Ok(())
}

fn print_table(r: &Report) {
    println!(
        "Mp estimate ({}, kg) from {} samples of {}:",
        r.method, r.samples, r.data
    );
    for row in &r.estimate {
        let cells: Vec<String> = row.iter().map(|v| format!("{v:>11.5}")).collect();
        println!("  {}", cells.join(" "));
    }
    if let (Some(se), Some(k)) = (&r.standard_error, r.standard_error_segments) {
        println!("standard error (kg, batch means over {k} segments):");
        for row in se {
            let cells: Vec<String> = row.iter().map(|v| format!("{v:>11.2e}")).collect();
            println!("  {}", cells.join(" "));
        }
    }
    let ev: Vec<String> = r.eigenvalues.iter().map(|v| format!("{v:.5}")).collect();
    println!("eigenvalues        {}", ev.join(", "));
    println!("cond(A^T A)        {:.4e}", r.condition_a);
    println!("cond(B^T B)        {:.4e}", r.condition_b);
    println!("residual ||AX-B||  {:.6e} N", r.residual);
    println!("area criterion     {:.6e}", r.area_criterion);
    if let Some(rate) = r.rate_hz {
        println!("sample rate        {rate} Hz");
    }
}
