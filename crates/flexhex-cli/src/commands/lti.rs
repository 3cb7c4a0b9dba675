//! `flexhex lti`: analysis of any state-space system.
//!
//! `flexhex lti norm --system FILE.json [--json] [--linf]`: H-infinity norm and its peak
//! frequency, H2 norm, stability. The JSON file holds `a`, `b`, `c` and optionally `d`
//! (zeros when absent) as row-major nested arrays, and optionally `dt` (s) for a discrete
//! system.

use crate::error::{CliError, CliResult};
use flexhex::lti::{Continuous, Discrete, HinfNorm, LtiError, StateSpace, TimeDomain};
use nalgebra::DMatrix;
use serde_json::Value;
use std::path::PathBuf;

/// Arguments of `flexhex lti`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(clap::Subcommand, Debug)]
enum Cmd {
    /// H-infinity norm (with peak frequency), H2 norm and stability of a system.
    Norm(NormArgs),
}

/// Arguments of `flexhex lti norm`.
#[derive(clap::Args, Debug)]
pub struct NormArgs {
    /// System file: JSON with `a`, `b`, `c`, optional `d` (row-major nested arrays), optional `dt` (s).
    #[arg(long)]
    system: PathBuf,
    /// Print machine-readable JSON.
    #[arg(long)]
    json: bool,
    /// Also write the report to FILE: JSON, or a MAT-file if FILE ends in `.mat` (the
    /// report's keys as variables plus the system as `A`, `B`, `C`, `D` doubles).
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Compute the L-infinity norm (finite for unstable systems without poles on the
    /// stability boundary) instead of refusing an unstable system.
    #[arg(long)]
    linf: bool,
}

/// Run `flexhex lti`.
pub fn run(args: Args) -> CliResult<()> {
    match args.cmd {
        Cmd::Norm(a) => norm(a),
    }
}

/// A row-major nested array as a matrix; `key` names it in errors.
fn parse_matrix(
    obj: &serde_json::Map<String, Value>,
    key: &str,
) -> CliResult<Option<DMatrix<f64>>> {
    let Some(v) = obj.get(key) else {
        return Ok(None);
    };
    let rows = v.as_array().ok_or_else(|| {
        CliError::input(format!(
            "system: key `{key}` must be an array of rows, got {v}"
        ))
    })?;
    let mut data: Vec<Vec<f64>> = Vec::with_capacity(rows.len());
    for (i, row) in rows.iter().enumerate() {
        let row = row.as_array().ok_or_else(|| {
            CliError::input(format!(
                "system: key `{key}` row {i} must be an array, got {row}"
            ))
        })?;
        let mut r = Vec::with_capacity(row.len());
        for (j, x) in row.iter().enumerate() {
            let x = x.as_f64().ok_or_else(|| {
                CliError::input(format!(
                    "system: key `{key}` row {i} column {j}: not a number: {x}"
                ))
            })?;
            if !x.is_finite() {
                return Err(CliError::input(format!(
                    "system: key `{key}` row {i} column {j}: not finite: {x}"
                )));
            }
            r.push(x);
        }
        if let Some(first) = data.first()
            && first.len() != r.len()
        {
            return Err(CliError::input(format!(
                "system: key `{key}` row {i} has {} entries, row 0 has {}",
                r.len(),
                first.len()
            )));
        }
        data.push(r);
    }
    let nr = data.len();
    let nc = data.first().map_or(0, Vec::len);
    Ok(Some(DMatrix::from_fn(nr, nc, |i, j| data[i][j])))
}

/// A parsed system file.
enum Parsed {
    C(StateSpace<Continuous>),
    D(StateSpace<Discrete>),
}

fn parse_system(text: &str, path: &std::path::Path) -> CliResult<Parsed> {
    let v: Value = serde_json::from_str(text)
        .map_err(|e| CliError::input(format!("system {}: malformed JSON: {e}", path.display())))?;
    let obj = v.as_object().ok_or_else(|| {
        CliError::input(format!(
            "system {}: must be a JSON object with keys a, b, c, d",
            path.display()
        ))
    })?;
    let need = |k: &str| -> CliResult<DMatrix<f64>> {
        parse_matrix(obj, k)?.ok_or_else(|| CliError::input(format!("system: missing key `{k}`")))
    };
    let a = need("a")?;
    let mut b = need("b")?;
    let mut c = need("c")?;
    let n = a.nrows();
    if a.ncols() != n {
        return Err(CliError::input(format!(
            "system: key `a` is {}x{}, must be square",
            n,
            a.ncols()
        )));
    }
    let d = parse_matrix(obj, "d")?;
    // Zero-state systems: `b` = [] and `c` = [[], ...]; take m and p from `d`.
    if n == 0
        && let Some(d) = &d
    {
        if b.nrows() == 0 {
            b = DMatrix::zeros(0, d.ncols());
        }
        c = DMatrix::zeros(d.nrows(), 0);
    }
    let d = d.unwrap_or_else(|| DMatrix::zeros(c.nrows(), b.ncols()));
    let check = |e: LtiError| {
        let msg = match &e {
            LtiError::Shape { what } => {
                let key = if what.starts_with("b ") {
                    "b"
                } else if what.starts_with("c ") {
                    "c"
                } else if what.starts_with("d ") {
                    "d"
                } else {
                    "a"
                };
                format!("system: key `{key}`: {what}")
            }
            other => format!("system: {other}"),
        };
        CliError::input(msg)
    };
    match obj.get("dt") {
        None | Some(Value::Null) => Ok(Parsed::C(
            StateSpace::<Continuous>::new(a, b, c, d).map_err(check)?,
        )),
        Some(v) => {
            let dt = v.as_f64().ok_or_else(|| {
                CliError::input(format!("system: key `dt` must be a number (s), got {v}"))
            })?;
            if !(dt.is_finite() && dt > 0.0) {
                return Err(CliError::input(format!(
                    "system: key `dt` must be positive and finite, got {dt}"
                )));
            }
            Ok(Parsed::D(
                StateSpace::<Discrete>::new(a, b, c, d, dt).map_err(check)?,
            ))
        }
    }
}

/// The figures `lti norm` reports.
#[derive(serde::Serialize)]
struct NormReport {
    time: &'static str,
    dt: Option<f64>,
    nstates: usize,
    ninputs: usize,
    noutputs: usize,
    stable: bool,
    hinf: Option<f64>,
    linf: Option<f64>,
    peak_frequency_hz: Option<f64>,
    h2: Option<f64>,
}

fn lib_err(what: &str) -> impl FnOnce(LtiError) -> CliError + '_ {
    move |e| CliError::input(format!("{what}: {e}"))
}

fn report<T: TimeDomain>(
    sys: &StateSpace<T>,
    linf: bool,
    dt: Option<f64>,
    norm_fn: impl Fn(&StateSpace<T>) -> Result<HinfNorm, LtiError>,
    h2_fn: impl Fn(&StateSpace<T>) -> Result<f64, LtiError>,
) -> CliResult<NormReport> {
    let stable = sys.is_stable().map_err(lib_err("poles"))?;
    if !stable && !linf {
        let e = sys
            .require_stable()
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        return Err(CliError::input(format!(
            "hinf: {e}; the H-infinity norm of an unstable system is infinite (pass --linf for the L-infinity norm)"
        )));
    }
    let h = norm_fn(sys).map_err(lib_err(if linf { "linf" } else { "hinf" }))?;
    let peak = h
        .peak_frequency_hz
        .is_finite()
        .then_some(h.peak_frequency_hz);
    let h2 = if stable { h2_fn(sys).ok() } else { None };
    Ok(NormReport {
        time: if dt.is_some() {
            "discrete"
        } else {
            "continuous"
        },
        dt,
        nstates: sys.nstates(),
        ninputs: sys.ninputs(),
        noutputs: sys.noutputs(),
        stable,
        hinf: stable.then_some(h.norm),
        linf: linf.then_some(h.norm),
        peak_frequency_hz: peak,
        h2,
    })
}

fn norm(args: NormArgs) -> CliResult<()> {
    let text = std::fs::read_to_string(&args.system).map_err(|e| {
        CliError::input(format!(
            "system: cannot read {}: {e}",
            args.system.display()
        ))
    })?;
    let tol = flexhex::lti::HINF_DEFAULT_TOL;
    let rep = match parse_system(&text, &args.system)? {
        Parsed::C(sys) => report(&sys, args.linf, None, |s| s.linf_norm(tol), |s| s.h2_norm())?,
        Parsed::D(sys) => {
            let dt = sys.time.dt;
            report(
                &sys,
                args.linf,
                Some(dt),
                |s| s.linf_norm(tol),
                |s| s.h2_norm(),
            )?
        }
    };
    if let Some(out) = &args.out {
        if flexhex_io::output::is_mat_path(out) {
            let doc = serde_json::to_value(&rep)
                .map_err(|e| CliError::runtime(format!("cannot serialize the report: {e}")))?;
            let mut vars = flexhex_io::mat::from_json(&doc);
            let abcd = match parse_system(&text, &args.system)? {
                Parsed::C(s) => [s.a, s.b, s.c, s.d],
                Parsed::D(s) => [s.a, s.b, s.c, s.d],
            };
            for (name, m) in ["A", "B", "C", "D"].into_iter().zip(abcd) {
                // nalgebra stores column-major, as MATLAB does
                let dims = vec![m.nrows(), m.ncols()];
                vars.push((
                    name.into(),
                    flexhex_io::mat::Value::double(dims, m.as_slice().to_vec()),
                ));
            }
            flexhex_io::mat::write_file(out, &vars)?;
        } else {
            flexhex_io::output::write_json(out, &rep)?;
        }
    }
    if args.json {
        println!("{}", flexhex_io::output::to_json(&rep)?);
    } else {
        let fmt = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:.10e}"));
        let kind = match rep.dt {
            Some(dt) => format!("discrete (dt = {dt} s)"),
            None => "continuous".to_string(),
        };
        println!(
            "system             {kind}, {} states, {} inputs, {} outputs",
            rep.nstates, rep.ninputs, rep.noutputs
        );
        println!(
            "stable             {}",
            if rep.stable { "yes" } else { "no" }
        );
        println!("hinf               {}", fmt(rep.hinf));
        if args.linf {
            println!("linf               {}", fmt(rep.linf));
        }
        println!(
            "peak frequency     {}",
            rep.peak_frequency_hz
                .map_or("infinity (D)".to_string(), |f| format!("{f:.6} Hz"))
        );
        println!("h2                 {}", fmt(rep.h2));
    }
    Ok(())
}
