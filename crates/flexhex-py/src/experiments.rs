//! The experiments of the library's scenario layer and the simulators, as Python functions:
//! `simulate`, `decouple`, `calibrate`, `reproduce`, `merge`.
//!
//! Results that the CLI writes as JSON come back as the same document (built by the same
//! library/flexhex-io code, passed to Python through `json.loads`, so every float round-trips
//! exactly); the pure-Python package wraps them in small result classes. Every call releases
//! the GIL while it computes.

use crate::{ConfigError, DataError, NumericalError, PyHexapod, config_err, data_err, num_err};
use flexhex::decouple::{DecoupleOptions, Method, coupling, decouple as lib_decouple, pointing};
use flexhex::model::{JointSpaceModel, Problem};
use flexhex::scenario::shard::{MonteCarlo, Partial, Shard, ShardError, merge as lib_merge};
use flexhex::scenario::{NoProgress, ScenarioError, chen2001_fig3_2, chen2001_fig3_3};
use flexhex::sim::{ChainConfig, PlantKind, run_experiment_with_truth};
use flexhex_io::output::rows;
use nalgebra::DMatrix;
use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde_json::{Value, json};

/// A JSON document as the Python object `json.loads` makes of it.
fn to_py<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(v).map_err(num_err)?;
    py.import("json")?.call_method1("loads", (text,))
}

/// A Python object (dict, list, numbers, strings) as JSON, through `json.dumps`.
fn from_py(ob: &Bound<'_, PyAny>, what: &str) -> PyResult<Value> {
    let text: String = ob
        .py()
        .import("json")?
        .call_method1("dumps", (ob,))
        .map_err(|e| DataError::new_err(format!("{what}: not JSON-serializable: {e}")))?
        .extract()?;
    serde_json::from_str(&text).map_err(|e| DataError::new_err(format!("{what}: {e}")))
}

fn plant_kind(name: &str) -> PyResult<PlantKind> {
    match name {
        "nonlinear" => Ok(PlantKind::Nonlinear),
        "linear" => Ok(PlantKind::Linear),
        other => Err(ConfigError::new_err(format!(
            "plant: unknown {other:?}; known: nonlinear, linear"
        ))),
    }
}

fn scenario_err(target: &str, e: ScenarioError) -> PyErr {
    match e {
        ScenarioError::Option { .. } => ConfigError::new_err(format!("{target}: {e}")),
        ScenarioError::Step { .. } => NumericalError::new_err(format!("{target}: {e}")),
    }
}

// ---------------------------------------------------------------------------------------
// simulate
// ---------------------------------------------------------------------------------------

/// Run a plant on motor-force commands through the measurement chain, as `flexhex simulate`.
///
/// `fm`: N x 6 motor force commands (N) sampled at `rate_hz` (Hz); `plant`: `"nonlinear"`
/// (rigid body, exact geometry, RK4) or `"linear"` (the joint-space model of Chen 2001 eq.
/// 1.10, ZOH); `seed`: the sensor noise. The chain is the UW one (16-bit DAC/ADCs, sensor
/// noise) at `rate_hz`. Returns a dict of arrays: `t` (N,) s, `fm` (N, 6) N (the DAC's
/// output), `fb` (N, 6) N (base forces), `acc` (N, 6) m/s^2 (strut-axis accelerations), and
/// `saturation` (clip counts per channel, stroke saturation, max |extension| m). With
/// `truth=True` also `truth_fb`, `truth_acc`, `truth_extension` (noise-free, N x 6).
#[pyfunction]
#[pyo3(signature = (hexapod, fm, rate_hz, plant="nonlinear", seed=1, truth=false))]
pub fn simulate<'py>(
    py: Python<'py>,
    hexapod: &PyHexapod,
    fm: PyReadonlyArray2<'_, f64>,
    rate_hz: f64,
    plant: &str,
    seed: u64,
    truth: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let shape = fm.shape();
    if shape[1] != 6 || shape[0] < 2 {
        return Err(DataError::new_err(format!(
            "fm: expected an N x 6 array with N >= 2, got shape {shape:?}"
        )));
    }
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(DataError::new_err(format!(
            "rate_hz: must be positive and finite, got {rate_hz}"
        )));
    }
    let v = fm.as_array();
    if let Some(((k, c), x)) = v.indexed_iter().find(|(_, x)| !x.is_finite()) {
        return Err(DataError::new_err(format!(
            "fm[{k}, {c}]: {x} is not finite"
        )));
    }
    let cols: Vec<Vec<f64>> = (0..6).map(|j| v.column(j).to_vec()).collect();
    let kind = plant_kind(plant)?;
    let hex = hexapod.inner.clone();
    let exp = py.detach(move || {
        let mut p = kind.build(&hex, 1.0 / rate_hz)?;
        let chain = ChainConfig {
            sample_rate_hz: rate_hz,
            ..flexhex::reference::uw_chain()
        };
        run_experiment_with_truth(p.as_mut(), &cols, &chain, seed)
    });
    let exp = exp.map_err(|e| DataError::new_err(format!("simulate: {e}")))?;
    let rec = &exp.record;
    let n = rec.len();
    let mat = |c: &[Vec<f64>; 6]| Array2::from_shape_fn((n, 6), |(k, i)| c[i][k]);
    let out = PyDict::new(py);
    out.set_item("t", Array1::from(rec.t.clone()).into_pyarray(py))?;
    let fm_applied = rec
        .fm
        .as_ref()
        .ok_or_else(|| NumericalError::new_err("simulate: the applied forces were not recorded"))?;
    out.set_item("fm", mat(fm_applied).into_pyarray(py))?;
    out.set_item("fb", mat(&rec.fb).into_pyarray(py))?;
    out.set_item("acc", mat(&rec.acc).into_pyarray(py))?;
    let s = rec.clips.unwrap_or_default();
    let sat = PyDict::new(py);
    sat.set_item("dac", s.dac.to_vec())?;
    sat.set_item("force_adc", s.force_adc.to_vec())?;
    sat.set_item("acc_adc", s.acc_adc.to_vec())?;
    sat.set_item("stroke", s.stroke_total())?;
    sat.set_item("max_abs_extension_m", s.max_abs_extension_m.to_vec())?;
    out.set_item("saturation", sat)?;
    if truth {
        let tr = &exp.truth;
        out.set_item("truth_fb", mat(&tr.fb).into_pyarray(py))?;
        out.set_item("truth_acc", mat(&tr.acc).into_pyarray(py))?;
        out.set_item("truth_extension", mat(&tr.extension).into_pyarray(py))?;
    }
    Ok(out)
}

// ---------------------------------------------------------------------------------------
// decouple
// ---------------------------------------------------------------------------------------

/// The document of `flexhex decouple --json` (the same keys and values).
///
/// `method`: `jacobian-transpose`, `jacobian-inverse` (Chen 2001 Sec. 2.1), `similarity`
/// (V, eq. 2.12), `congruence` (C, eq. 2.15), `svd` (at `svd_freq_hz`), `pointing`,
/// `pointing-jacobian` (Sec. 2.3, eqs. 2.31-2.32); `problem`: `dirty` (base forces f_b),
/// `quiet` (payload motion p_s) or `pointing`; `about`: the reference point in {P} (m) of the
/// Jacobian used by the J-based methods (default: the centre of mass, as the CLI);
/// `band_hz`: the band of the separation (dB, per channel, mean) and RGA number metrics.
#[pyfunction]
#[pyo3(name = "_decouple_doc", signature = (hexapod, method, problem="dirty", about=None, band_hz=(30.0, 100.0), svd_freq_hz=60.0))]
pub fn decouple_doc<'py>(
    py: Python<'py>,
    hexapod: &PyHexapod,
    method: &str,
    problem: &str,
    about: Option<Vec<f64>>,
    band_hz: (f64, f64),
    svd_freq_hz: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let (lo, hi) = band_hz;
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > lo) {
        return Err(DataError::new_err(format!(
            "band_hz: need 0 < lo < hi, got {lo} {hi}"
        )));
    }
    let prob = match problem {
        "quiet" => Problem::Quiet,
        "dirty" => Problem::Dirty,
        "pointing" => Problem::Pointing,
        other => {
            return Err(ConfigError::new_err(format!(
                "problem: unknown {other:?}; known: dirty, quiet, pointing"
            )));
        }
    };
    let hex = hexapod.inner.clone();
    let about = about.map(|v| crate::point3("about", &v)).transpose()?;
    let method = method.to_string();
    let problem = problem.to_string();
    let doc = py.detach(move || -> PyResult<Value> {
        let mut model = JointSpaceModel::new(&hex).map_err(|e| num_err(format!("model: {e}")))?;
        if let Some(o) = &about {
            model.jacobian = flexhex::kinematics::jacobian_about(&hex, &hex.home_bp, o)
                .map_err(|e| num_err(format!("about: {e}")))?;
        }
        let grid = flexhex::lti::log_grid_hz(lo, hi, 200)
            .map_err(|e| DataError::new_err(format!("band_hz: {e}")))?;
        let opts = DecoupleOptions::default();
        let fail = |e: flexhex::decouple::DecoupleError| {
            NumericalError::new_err(format!("method {method}: {e}"))
        };
        let (tu, ty, prob_name, cpl, warnings) = match method.as_str() {
            "pointing" | "pointing-jacobian" => {
                let p = if method == "pointing" {
                    pointing(&model, opts)
                } else {
                    flexhex::decouple::pointing_jacobian(&model)
                }
                .map_err(fail)?;
                let g = p.decoupled_response(&model, &grid).map_err(fail)?;
                (
                    DMatrix::from_iterator(6, 2, p.input_transform.iter().copied()),
                    DMatrix::from_iterator(2, 2, p.output_transform.iter().copied()),
                    "pointing".to_string(),
                    coupling(&g),
                    Vec::<String>::new(),
                )
            }
            name => {
                let m = match name {
                    "jacobian-transpose" => Method::JacobianTranspose,
                    "jacobian-inverse" => Method::JacobianInverse,
                    "similarity" => Method::Similarity,
                    "congruence" => Method::Congruence,
                    "svd" => Method::Svd {
                        freq_hz: svd_freq_hz,
                    },
                    other => {
                        return Err(ConfigError::new_err(format!(
                            "method: unknown {other:?}; known: jacobian-transpose, jacobian-inverse, similarity, congruence, pointing, pointing-jacobian, svd"
                        )));
                    }
                };
                let d = lib_decouple(&model, m, prob, opts).map_err(fail)?;
                let g = d.decoupled_response(&model, &grid).map_err(fail)?;
                (
                    DMatrix::from_iterator(6, 6, d.input_transform.iter().copied()),
                    DMatrix::from_iterator(6, 6, d.output_transform.iter().copied()),
                    problem.clone(),
                    coupling(&g),
                    d.warnings.iter().map(ToString::to_string).collect(),
                )
            }
        };
        Ok(json!({
            "hexapod": hex.name,
            "method": method,
            "problem": prob_name,
            "input_transform": rows(&tu),
            "output_transform": rows(&ty),
            "band_hz": [lo, hi],
            "about_p": about.as_ref().map(|p| [p.x, p.y, p.z]),
            "separation_db": cpl.mean_separation_db(),
            "rga_number": cpl.mean_rga_number(),
            "warnings": warnings,
        }))
    })?;
    to_py(py, &doc)
}

// ---------------------------------------------------------------------------------------
// calibrate
// ---------------------------------------------------------------------------------------

/// The calibration pipeline of `flexhex calibrate` (library `scenario::calibrate`): excite
/// -> measure -> identify Mp by SPDE (Chen 2001 eq. 3.11) -> decouple (J^T, design V,
/// identified V; Chen & McInroy Figs. 2-4) -> validate. Returns `(summary, html)`: the
/// `summary.json` document and `report.html` with its SVG figures inlined.
///
/// Simulated (default): `hexapod` is the design (default `uw`), the true plant has the
/// counterweight removed and manufacturing variances (`seed`), `plant`, `samples` of the
/// identification experiment, `nperseg` of the validation FRFs. Measured: `data` names a
/// dataset file (CSV/NPY/MAT with fm1..6, fb1..6, acc1..6), `rate_hz` if the file lacks it.
#[pyfunction]
#[pyo3(name = "_calibrate", signature = (hexapod=None, seed=1, plant="nonlinear", samples=262_144, nperseg=8192, data=None, rate_hz=None))]
#[allow(clippy::too_many_arguments)]
pub fn calibrate<'py>(
    py: Python<'py>,
    hexapod: Option<&PyHexapod>,
    seed: u64,
    plant: &str,
    samples: usize,
    nperseg: usize,
    data: Option<std::path::PathBuf>,
    rate_hz: Option<f64>,
) -> PyResult<(Bound<'py, PyAny>, String)> {
    use flexhex::scenario::calibrate::{self as cal, MeasuredOptions, Spec};
    use flexhex_io::calibrate_report as report;
    let design = match hexapod {
        Some(h) => h.inner.clone(),
        None => {
            flexhex_io::config::preset("uw")
                .map_err(config_err)?
                .hexapod
        }
    };
    let kind = plant_kind(plant)?;
    if nperseg < 64 {
        return Err(ConfigError::new_err(format!(
            "nperseg: must be at least 64, got {nperseg}"
        )));
    }
    let (summary, html) = py.detach(move || -> PyResult<(Value, String)> {
        let (c, source, experiment) = match &data {
            Some(path) => {
                let rec = flexhex_io::dataset::read(
                    path,
                    &flexhex_io::dataset::ReadOptions {
                        rate_hz,
                        ..Default::default()
                    },
                )
                .map_err(|e| DataError::new_err(e.to_string()))?;
                if rec.fm.is_none() {
                    return Err(DataError::new_err(format!(
                        "data {}: calibration needs the motor forces fm1..fm6 (for the validation FRFs)",
                        path.display()
                    )));
                }
                let mut opts = MeasuredOptions::for_hexapod(design.clone())
                    .map_err(|e| ConfigError::new_err(format!("calibrate: {e}")))?;
                opts.nperseg = Some(nperseg);
                let c = cal::run_measured(&opts, &rec)
                    .map_err(|e| DataError::new_err(format!("data {}: {e}", path.display())))?;
                let rows = report::measured_rows(&c, rec.t.len(), rec.rate_hz);
                (c, format!("measured dataset {}", path.display()), rows)
            }
            None => {
                let min = nperseg.saturating_mul(4);
                if samples < min {
                    return Err(ConfigError::new_err(format!(
                        "samples: must be at least 4 x nperseg = {min}, got {samples}"
                    )));
                }
                // The CLI's experiment for this hexapod (defaults from its modes; `uw`: the
                // paper's), with `samples` and `nperseg` as given.
                let spec = Spec {
                    samples: Some(samples),
                    nperseg: Some(nperseg),
                    ..Spec::default()
                };
                let sc = spec
                    .resolve(&design, kind, seed)
                    .map_err(|e| ConfigError::new_err(format!("calibrate: {e}")))?;
                let c = cal::run(&sc, &NoProgress)
                    .map_err(|e| scenario_err("calibrate", e.into()))?;
                let rows = report::experiment_rows(&sc);
                (c, report::simulated_source(&sc, seed), rows)
            }
        };
        let ctx = report::ReportContext {
            experiment,
            hexapod: Some(design.clone()),
        };
        let r = report::render_report_with(&c, &source, &ctx).map_err(num_err)?;
        Ok((r.summary, r.html))
    })?;
    Ok((to_py(py, &summary)?, html))
}

/// A Monte Carlo of the calibration over seeds, as `flexhex calibrate --experiments N`
/// (library `scenario::calibrate_sweep`): `experiments` simulated calibrations of `hexapod`
/// (default `uw`), experiment i with the seed `experiment_rng(seed, i)` draws; returns the
/// `sweep.json` document (the distribution of the separation per decoupler, dB, and of the
/// relative Mp error: mean, std, min, max, p5..p95; every experiment's figures).
/// `samples`, `nperseg`, `validation_samples`: the experiment's lengths (default: the CLI's
/// for the hexapod). `shard=(k, n)` (1-based k) runs only that shard and returns its partial
/// (the CLI's `partial-K-of-N.json`), for `merge`.
#[pyfunction]
#[pyo3(name = "_calibrate_sweep", signature = (hexapod=None, seed=1, plant="nonlinear", experiments=2, samples=None, nperseg=None, validation_samples=None, shard=None))]
#[allow(clippy::too_many_arguments)]
pub fn calibrate_sweep<'py>(
    py: Python<'py>,
    hexapod: Option<&PyHexapod>,
    seed: u64,
    plant: &str,
    experiments: usize,
    samples: Option<usize>,
    nperseg: Option<usize>,
    validation_samples: Option<usize>,
    shard: Option<(usize, usize)>,
) -> PyResult<Bound<'py, PyAny>> {
    use flexhex::scenario::calibrate::Spec;
    use flexhex::scenario::calibrate_sweep::Options;
    let design = match hexapod {
        Some(h) => h.inner.clone(),
        None => {
            flexhex_io::config::preset("uw")
                .map_err(config_err)?
                .hexapod
        }
    };
    if let Some(n) = nperseg.filter(|&n| n < 64) {
        return Err(ConfigError::new_err(format!(
            "nperseg: must be at least 64, got {n}"
        )));
    }
    let spec = Spec {
        samples,
        nperseg,
        validation_samples,
        ..Spec::default()
    };
    let o = Options::new(&design, plant_kind(plant)?, spec, experiments, seed);
    let shard = shard
        .map(|(k, n)| Shard::new(k, n).map_err(|e| ConfigError::new_err(e.to_string())))
        .transpose()?;
    let doc = py.detach(move || match shard {
        Some(s) => {
            let p = flexhex::scenario::shard::run_shard(&o, s, &NoProgress)
                .map_err(|e| scenario_err("calibrate", e))?;
            serde_json::to_value(&p).map_err(num_err)
        }
        None => {
            let r = flexhex::scenario::calibrate_sweep::run(&o, &NoProgress)
                .map_err(|e| scenario_err("calibrate", e))?;
            serde_json::to_value(flexhex_io::present::calibrate_sweep::sweep_doc(&r))
                .map_err(num_err)
        }
    })?;
    to_py(py, &doc)
}

// ---------------------------------------------------------------------------------------
// reproduce, shards, merge
// ---------------------------------------------------------------------------------------

/// The reproduce targets the Python package runs: every target of `flexhex reproduce`.
pub const PY_TARGETS: &[&str] = &[
    "chen2002-decoupling",
    "chen2001-pointing",
    "yang2016-modes",
    "yang2016-fig8",
    "yang2016-gains",
    "yang2016-table4",
    "chen2001-sec5-3",
    "chen2001-fig3.3",
    "chen2001-fig3.2",
    "chen2001-ch4",
    "isolation",
];

/// The targets (besides the Monte Carlo ones) whose run takes a `seed` (the CLI's `--seed`);
/// the others are deterministic and take no option.
const SEEDED_TARGETS: &[&str] = &[
    "chen2002-decoupling",
    "chen2001-pointing",
    "chen2001-ch4",
    "isolation",
];

/// The `seed` of a target that takes only that option (default 1, as the CLI's); any other
/// key, or `seed` for a deterministic target, is a `ConfigError` naming it.
fn seed_option(name: &str, opts: &Value, seeded: bool) -> PyResult<u64> {
    let mut seed = 1u64;
    for (k, v) in opts.as_object().into_iter().flatten() {
        match (k.as_str(), v.as_u64()) {
            ("seed", Some(s)) if seeded => seed = s,
            _ if seeded => {
                return Err(ConfigError::new_err(format!(
                    "reproduce {name}: option {k}={v}: only seed (a non-negative integer) is known"
                )));
            }
            _ => {
                return Err(ConfigError::new_err(format!(
                    "reproduce {name}: option {k}={v}: this target is deterministic and takes no option"
                )));
            }
        }
    }
    Ok(seed)
}

/// The document `flexhex reproduce NAME --json` prints for a target that is not a Monte Carlo
/// one, built by the same flexhex-io serialiser as the CLI's (`present::targets`,
/// `present::mvs`).
fn target_doc(name: &str, seed: u64) -> PyResult<Value> {
    use flexhex::scenario::{
        chen2001_ch4, chen2001_pointing, chen2001_sec5_3, chen2002_decoupling, isolation,
        yang2016_fig8, yang2016_gains, yang2016_modes, yang2016_table4,
    };
    use flexhex_io::present::targets as t;
    let fail = |e: ScenarioError| scenario_err(name, e);
    Ok(match name {
        "chen2002-decoupling" => {
            let c = chen2002_decoupling::run(&chen2002_decoupling::Options { seed }, &NoProgress)
                .map_err(|e| fail(e.into()))?
                .calibration;
            t::chen2002_json(flexhex_io::calibrate_report::summary(
                &c,
                t::CHEN2002_SOURCE,
            ))
        }
        "chen2001-pointing" => {
            let o = chen2001_pointing::Options {
                seed,
                ..Default::default()
            };
            t::pointing_json(&chen2001_pointing::run(&o, &NoProgress).map_err(|e| fail(e.into()))?)
        }
        "yang2016-modes" => t::yang2016_modes_json(
            &yang2016_modes::run(&Default::default(), &NoProgress).map_err(fail)?,
        ),
        "yang2016-fig8" => {
            let o = yang2016_fig8::Options::default();
            let t0 = std::time::Instant::now();
            let r = yang2016_fig8::run(&o, &NoProgress).map_err(fail)?;
            t::yang2016_fig8_json(&o, &r, t0.elapsed().as_secs_f64())
        }
        "yang2016-gains" => {
            let o = yang2016_gains::Options::default();
            t::yang2016_gains_json(&o, &yang2016_gains::run(&o, &NoProgress).map_err(fail)?)
        }
        "yang2016-table4" => {
            let o = yang2016_table4::Options::default();
            let r = yang2016_table4::run(&o, &NoProgress).map_err(fail)?;
            flexhex_io::present::mvs::table4_json(&o, &r.outcome)
        }
        "chen2001-sec5-3" => {
            let r = chen2001_sec5_3::run(&Default::default(), &NoProgress).map_err(fail)?;
            serde_json::to_value(t::chen2001_sec5_3_doc(&r)).map_err(num_err)?
        }
        "chen2001-ch4" => {
            let o = chen2001_ch4::Options {
                seed,
                ..Default::default()
            };
            t::chen2001_ch4_json(&o, &chen2001_ch4::run(&o, &NoProgress).map_err(fail)?)
        }
        "isolation" => {
            let o = isolation::Options {
                seed,
                ..Default::default()
            };
            t::isolation_json(&o, &isolation::run(&o, &NoProgress).map_err(fail)?)
        }
        other => {
            return Err(ConfigError::new_err(format!(
                "reproduce: unknown target {other:?}; known: {}",
                PY_TARGETS.join(", ")
            )));
        }
    })
}

/// Options of a Monte Carlo target: its defaults (as the CLI's) overlaid with `options`
/// (unknown keys are errors naming the key and the known ones).
fn mc_options<O: MonteCarlo>(defaults: O, options: &Value) -> PyResult<O> {
    let mut base = serde_json::to_value(&defaults).map_err(num_err)?;
    let (Some(obj), Some(given)) = (base.as_object_mut(), options.as_object()) else {
        return Err(num_err("options: not a JSON object"));
    };
    for (k, v) in given {
        if !obj.contains_key(k) {
            let known: Vec<&String> = obj.keys().collect();
            return Err(ConfigError::new_err(format!(
                "reproduce {}: unknown option {k:?}; known: {}, shard",
                O::TARGET,
                known
                    .iter()
                    .map(|s| s.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
        obj.insert(k.clone(), v.clone());
    }
    serde_json::from_value(base)
        .map_err(|e| ConfigError::new_err(format!("reproduce {}: options: {e}", O::TARGET)))
}

/// The JSON table of a target: `{"target": NAME, ...the library's result}` (the CLI's
/// `fig3_2.json` / `chen2001_fig3_3.json`).
fn table<T: serde::Serialize>(target: &str, outcome: &T) -> PyResult<Value> {
    let mut v = serde_json::to_value(outcome).map_err(num_err)?;
    let obj = v
        .as_object_mut()
        .ok_or_else(|| num_err("result: not a JSON object"))?;
    let mut out = serde_json::Map::new();
    out.insert("target".into(), json!(target));
    for (k, x) in std::mem::take(obj) {
        out.insert(k, x);
    }
    Ok(Value::Object(out))
}

fn run_mc<O>(py: Python<'_>, o: O, shard: Option<Shard>) -> PyResult<Value>
where
    O: MonteCarlo + Send + Sync,
    O::Outcome: serde::Serialize + Send,
{
    py.detach(move || match shard {
        Some(s) => {
            let p = flexhex::scenario::shard::run_shard(&o, s, &NoProgress)
                .map_err(|e| scenario_err(O::TARGET, e))?;
            serde_json::to_value(&p).map_err(num_err)
        }
        None => {
            let r = flexhex::scenario::shard::run_all(&o, &NoProgress)
                .map_err(|e| scenario_err(O::TARGET, e))?;
            table(O::TARGET, &r)
        }
    })
}

/// Re-run a figure or table of the papers (library `scenario`), as `flexhex reproduce NAME
/// --json`: returns the document the CLI writes (`fig3_2.json`, `chen2001_fig3_3.json`,
/// `chen2002.json`). `options`: `seed` and the target's options (`experiments`, ...; the
/// library's `Options` fields, as JSON values). `shard=(k, n)` (1-based k) runs only that
/// shard of a Monte Carlo target and returns its partial (the `partial-K-of-N.json` of
/// `--shard K/N`), for `merge`.
#[pyfunction]
#[pyo3(name = "_reproduce", signature = (name, options, shard=None))]
pub fn reproduce<'py>(
    py: Python<'py>,
    name: &str,
    options: &Bound<'py, PyDict>,
    shard: Option<(usize, usize)>,
) -> PyResult<Bound<'py, PyAny>> {
    let opts = from_py(options.as_any(), "options")?;
    let shard = shard
        .map(|(k, n)| Shard::new(k, n).map_err(|e| ConfigError::new_err(e.to_string())))
        .transpose()?;
    let doc = match name {
        "chen2001-fig3.2" => {
            let o = mc_options(chen2001_fig3_2::Options::default(), &opts)?;
            run_mc(py, o, shard)?
        }
        "chen2001-fig3.3" => {
            let o = mc_options(chen2001_fig3_3::Options::default(), &opts)?;
            run_mc(py, o, shard)?
        }
        name => {
            if shard.is_some() {
                return Err(ConfigError::new_err(format!(
                    "reproduce {name}: shard: not a Monte Carlo target; shard works with chen2001-fig3.2, chen2001-fig3.3"
                )));
            }
            let seeded = SEEDED_TARGETS.contains(&name);
            if !seeded && !PY_TARGETS.contains(&name) {
                return Err(ConfigError::new_err(format!(
                    "reproduce: unknown target {name:?}; known: {}",
                    PY_TARGETS.join(", ")
                )));
            }
            let seed = seed_option(name, &opts, seeded)?;
            let name = name.to_string();
            py.detach(move || target_doc(&name, seed))?
        }
    };
    to_py(py, &doc)
}

fn merged<O>(py: Python<'_>, parts: Vec<Value>) -> PyResult<Value>
where
    O: MonteCarlo + Send,
    O::Outcome: serde::Serialize + Send,
{
    merged_with::<O>(py, parts, |r| table(O::TARGET, r))
}

/// Merge `parts` as partials of `O` and make the document of the outcome with `doc`.
fn merged_with<O>(
    py: Python<'_>,
    parts: Vec<Value>,
    doc: impl FnOnce(&O::Outcome) -> PyResult<Value> + Send,
) -> PyResult<Value>
where
    O: MonteCarlo + Send,
    O::Outcome: Send,
{
    let partials = parts
        .into_iter()
        .enumerate()
        .map(|(i, v)| {
            serde_json::from_value::<Partial<O>>(v).map_err(|e| {
                DataError::new_err(format!(
                    "merge: shards[{i}]: not a {} partial: {e}",
                    O::TARGET
                ))
            })
        })
        .collect::<PyResult<Vec<_>>>()?;
    py.detach(move || {
        let r = lib_merge(partials).map_err(|e| match e {
            ShardError::Scenario(ScenarioError::Step { .. }) => num_err(e),
            _ => data_err(e),
        })?;
        doc(&r)
    })
}

/// Merge shard partials (the dicts `reproduce(..., shard=(k, n))` returns, or the parsed
/// `partial-K-of-N.json` files of the CLI) into the single run's document, bit for bit
/// (library `scenario::shard::merge`). Missing, duplicate or mismatched shards raise
/// `DataError` naming the shard.
#[pyfunction]
#[pyo3(name = "merge")]
pub fn merge<'py>(py: Python<'py>, shards: Vec<Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyAny>> {
    let parts = shards
        .iter()
        .enumerate()
        .map(|(i, s)| from_py(s, &format!("shards[{i}]")))
        .collect::<PyResult<Vec<_>>>()?;
    let target = match parts.first() {
        None => return Err(DataError::new_err("merge: no shards given")),
        Some(p) => p["target"].as_str().unwrap_or_default().to_string(),
    };
    if let Some((i, p)) = parts
        .iter()
        .enumerate()
        .find(|(_, p)| p["target"].as_str() != Some(target.as_str()))
    {
        return Err(DataError::new_err(format!(
            "merge: shards[{i}]: target {} differs from shards[0]'s {target:?}",
            p["target"]
        )));
    }
    let doc = match target.as_str() {
        <chen2001_fig3_2::Options as MonteCarlo>::TARGET => {
            merged::<chen2001_fig3_2::Options>(py, parts)?
        }
        <chen2001_fig3_3::Options as MonteCarlo>::TARGET => {
            merged::<chen2001_fig3_3::Options>(py, parts)?
        }
        flexhex::scenario::calibrate_sweep::TARGET => {
            merged_with::<flexhex::scenario::calibrate_sweep::Options>(py, parts, |r| {
                serde_json::to_value(flexhex_io::present::calibrate_sweep::sweep_doc(r))
                    .map_err(num_err)
            })?
        }
        other => {
            return Err(DataError::new_err(format!(
                "merge: target {other:?} has no shards; known: chen2001-fig3.2, chen2001-fig3.3, calibrate"
            )));
        }
    };
    to_py(py, &doc)
}

/// Register the functions of this module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(decouple_doc, m)?)?;
    m.add_function(wrap_pyfunction!(calibrate, m)?)?;
    m.add_function(wrap_pyfunction!(calibrate_sweep, m)?)?;
    m.add_function(wrap_pyfunction!(reproduce, m)?)?;
    m.add_function(wrap_pyfunction!(merge, m)?)?;
    Ok(())
}
