//! Python bindings of the `flexhex` library (module `flexhex._flexhex`, re-exported by the
//! pure-Python package `flexhex`).
//!
//! The bindings call the library only (never the CLI). Arrays are float64 numpy arrays; 6x6
//! quantities come back as `(6, 6)` arrays, spatial vectors as `[angular; linear]` (Chen 2001
//! eq. 1.12). Every call that may take more than a few milliseconds releases the GIL
//! (`Python::detach`).
//!
//! Hexapod TOML files, datasets and the calibration report come from `flexhex-io`, the
//! crate the CLI uses too, so `Hexapod.from_toml` accepts exactly what `flexhex --config`
//! accepts (same messages) and `calibrate(...).summary` is the CLI's `summary.json`.

#![warn(clippy::unwrap_used, clippy::expect_used)]
#![cfg_attr(test, allow(clippy::unwrap_used, clippy::expect_used))]

mod experiments;
mod fastgram;

use flexhex::Matrix6;
use flexhex::geometry::{Hexapod as LibHexapod, RigidBody, Strut};
use flexhex::identify::{self, Gram as LibGram};
use flexhex::model::{JointSpaceModel, cartesian_stiffness_about};
use nalgebra::{DMatrix, Isometry3, Matrix3, Point3, Quaternion, Translation3, UnitQuaternion};
use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use flexhex_io::config;

create_exception!(
    _flexhex,
    FlexhexError,
    PyException,
    "Base class of every flexhex error."
);
create_exception!(
    _flexhex,
    ConfigError,
    FlexhexError,
    "A bad hexapod description: unknown preset, malformed TOML, invalid geometry."
);
create_exception!(
    _flexhex,
    DataError,
    FlexhexError,
    "Bad data: wrong shapes, NaN/Inf, too few samples, a rank-deficient record."
);
create_exception!(
    _flexhex,
    NumericalError,
    FlexhexError,
    "A computation failed: no convergence, a singular matrix, an unstable system."
);

fn config_err(e: impl std::fmt::Display) -> PyErr {
    ConfigError::new_err(e.to_string())
}
fn data_err(e: impl std::fmt::Display) -> PyErr {
    DataError::new_err(e.to_string())
}
fn num_err(e: impl std::fmt::Display) -> PyErr {
    NumericalError::new_err(e.to_string())
}

fn identify_err(e: identify::IdentifyError) -> PyErr {
    match e {
        identify::IdentifyError::NoConvergence { .. } => num_err(e),
        _ => data_err(e),
    }
}

fn lti_err(e: flexhex::lti::LtiError) -> PyErr {
    use flexhex::lti::LtiError as L;
    match e {
        L::Shape { .. } | L::NonFinite { .. } | L::InvalidArgument { .. } => data_err(e),
        _ => num_err(e),
    }
}

fn mat6_to_py<'py>(py: Python<'py>, m: &Matrix6) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((6, 6), |(i, j)| m[(i, j)]).into_pyarray(py)
}

fn dmat_to_py<'py>(py: Python<'py>, m: &DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn(m.shape(), |(i, j)| m[(i, j)]).into_pyarray(py)
}

/// A 2-D float64 array as an owned nalgebra matrix, naming the argument on a bad shape.
fn to_dmat(name: &str, a: &PyReadonlyArray2<'_, f64>) -> PyResult<DMatrix<f64>> {
    let v = a.as_array();
    let (r, c) = v.dim();
    let m = DMatrix::from_fn(r, c, |i, j| v[(i, j)]);
    if m.iter().any(|x| !x.is_finite()) {
        return Err(DataError::new_err(format!("{name}: contains NaN or Inf")));
    }
    Ok(m)
}

/// `x` as a 2-D float64 array: `x` itself when it already is one in C or Fortran order,
/// else `numpy.ascontiguousarray(x, dtype=float64)` (numpy's one copy: faster than a copy
/// here, numpy's allocator asks for huge pages), naming the argument when `x` is not a 2-D
/// numeric array.
fn c_f64<'py>(name: &str, x: &Bound<'py, PyAny>) -> PyResult<PyReadonlyArray2<'py, f64>> {
    // A float64 array already in C or Fortran order is read in place (see `layout_of`).
    if let Ok(a) = x.extract::<PyReadonlyArray2<'py, f64>>()
        && (a.is_c_contiguous() || a.is_fortran_contiguous())
    {
        return Ok(a);
    }
    let py = x.py();
    let kw = PyDict::new(py);
    kw.set_item("dtype", "float64")?;
    let c = py
        .import("numpy")?
        .call_method("ascontiguousarray", (x,), Some(&kw))
        .map_err(|e| DataError::new_err(format!("{name}: not a numeric array: {e}")))?;
    c.extract::<PyReadonlyArray2<'py, f64>>().map_err(|_| {
        let shape: Vec<usize> = c
            .getattr("shape")
            .and_then(|s| s.extract())
            .unwrap_or_default();
        DataError::new_err(format!(
            "{name}: expected an N x n array, got shape {shape:?}"
        ))
    })
}

/// The buffer of an N x n array of [`c_f64`], borrowed in its own order: rows when
/// C-contiguous, columns when Fortran-contiguous (read in place, no copy); a copy in row
/// order otherwise.
fn layout_of<'a>(
    name: &str,
    a: &'a PyReadonlyArray2<'_, f64>,
    n: usize,
    copy: &'a mut Vec<f64>,
) -> PyResult<fastgram::Layout<'a>> {
    let shape = a.shape();
    if shape.len() != 2 || shape[1] != n {
        return Err(DataError::new_err(format!(
            "{name}: expected an N x {n} array, got shape {shape:?}"
        )));
    }
    // `as_slice` accepts either order; the flags say which one the buffer has.
    match a.as_slice() {
        Ok(s) if a.is_c_contiguous() => Ok(fastgram::Layout::Rows(s)),
        Ok(s) if a.is_fortran_contiguous() => Ok(fastgram::Layout::cols(s, n)),
        _ => {
            *copy = a.as_array().iter().copied().collect();
            Ok(fastgram::Layout::Rows(copy))
        }
    }
}

// ---------------------------------------------------------------------------------------
// Hexapod
// ---------------------------------------------------------------------------------------

/// A flexure-jointed hexapod (Chen 2001 Fig. 1.3): joints, payload rigid body, struts.
///
/// Build one with `Hexapod.preset(name)`, `Hexapod.from_toml(path)` or
/// `Hexapod.from_joints(...)`. Picklable (the exact floating-point state round-trips).
#[pyclass(module = "flexhex._flexhex", name = "Hexapod", frozen)]
#[derive(Clone)]
pub struct PyHexapod {
    inner: LibHexapod,
    warnings: Vec<String>,
    /// `model()` about the centre of mass, computed once (the hexapod is immutable).
    model_cache: std::sync::OnceLock<Model>,
}

/// The exact state of a hexapod as a flat list of floats (pickle format).
fn hexapod_state(h: &LibHexapod) -> Vec<f64> {
    let mut v = Vec::with_capacity(80);
    for p in h.base_b.iter().chain(h.payload_p.iter()) {
        v.extend_from_slice(&[p.x, p.y, p.z]);
    }
    let t = h.home_bp.translation.vector;
    let q = h.home_bp.rotation.quaternion();
    v.extend_from_slice(&[t.x, t.y, t.z, q.w, q.i, q.j, q.k]);
    for s in &h.struts {
        v.extend_from_slice(&[s.moving_mass, s.stiffness, s.damping]);
    }
    v.push(h.payload.mass);
    v.extend(h.payload.inertia_c.iter().copied());
    for s in &h.struts {
        let j = &s.joints;
        v.extend_from_slice(&[j.bending_base, j.bending_top, j.torsion_base, j.torsion_top]);
    }
    v
}

/// Joints, payload, struts, pose and points; the last 24 numbers are the flexure joints.
const STATE_LEN: usize = 36 + 7 + 18 + 1 + 9 + 24;

fn hexapod_from_state(name: String, v: &[f64]) -> PyResult<LibHexapod> {
    if v.len() != STATE_LEN {
        return Err(DataError::new_err(format!(
            "Hexapod state: expected {STATE_LEN} numbers, got {}",
            v.len()
        )));
    }
    let pt = |k: usize| Point3::new(v[3 * k], v[3 * k + 1], v[3 * k + 2]);
    let base_b = std::array::from_fn(&pt);
    let payload_p = std::array::from_fn(|i| pt(6 + i));
    let o = 36;
    let home_bp = Isometry3::from_parts(
        Translation3::new(v[o], v[o + 1], v[o + 2]),
        UnitQuaternion::new_unchecked(Quaternion::new(v[o + 3], v[o + 4], v[o + 5], v[o + 6])),
    );
    let o = 43;
    let j = 71;
    let struts = std::array::from_fn(|i| Strut {
        moving_mass: v[o + 3 * i],
        stiffness: v[o + 3 * i + 1],
        damping: v[o + 3 * i + 2],
        joints: flexhex::geometry::FlexureJoints {
            bending_base: v[j + 4 * i],
            bending_top: v[j + 4 * i + 1],
            torsion_base: v[j + 4 * i + 2],
            torsion_top: v[j + 4 * i + 3],
        },
    });
    let o = 61;
    let payload = RigidBody {
        mass: v[o],
        inertia_c: Matrix3::from_column_slice(&v[o + 1..o + 10]),
    };
    Ok(LibHexapod {
        name,
        base_b,
        payload_p,
        home_bp,
        struts,
        payload,
    })
}

fn point3(name: &str, v: &[f64]) -> PyResult<Point3<f64>> {
    if v.len() != 3 || v.iter().any(|x| !x.is_finite()) {
        return Err(ConfigError::new_err(format!(
            "{name}: expected three finite numbers (m), got {v:?}"
        )));
    }
    Ok(Point3::new(v[0], v[1], v[2]))
}

fn six(name: &str, v: Vec<f64>) -> PyResult<[f64; 6]> {
    match <[f64; 6]>::try_from(v) {
        Ok(a) => Ok(a),
        Err(v) if v.len() == 1 => Ok([v[0]; 6]),
        Err(v) => Err(ConfigError::new_err(format!(
            "{name}: expected one number or six, got {}",
            v.len()
        ))),
    }
}

#[pymethods]
impl PyHexapod {
    /// A built-in hexapod by name (`uw`, `cubic`, ... as `flexhex --preset`).
    ///
    /// Raises `ConfigError` for an unknown name (the message lists the known ones).
    #[staticmethod]
    fn preset(name: &str) -> PyResult<Self> {
        let l = config::preset(name).map_err(config_err)?;
        Ok(Self {
            inner: l.hexapod,
            warnings: l.warnings,
            model_cache: Default::default(),
        })
    }

    /// A hexapod from a TOML config file (the schema of `flexhex --config`, see
    /// `examples/uw.toml`). Raises `ConfigError` naming the key path and value.
    #[staticmethod]
    fn from_toml(path: std::path::PathBuf) -> PyResult<Self> {
        let l = config::load_file(&path).map_err(config_err)?;
        Ok(Self {
            inner: l.hexapod,
            warnings: l.warnings,
            model_cache: Default::default(),
        })
    }

    /// A hexapod from explicit joints at the home pose.
    ///
    /// `base`, `payload`: 6 x 3 joint centres in {B} (m); `mass` (kg); `com`: payload centre
    /// of mass in {B} (m); `inertia`: 3 x 3 about the centre of mass in {B} axes (kg m^2);
    /// `stiffness` (N/m), `damping` (N s/m), `moving_mass` (kg): one number or six.
    #[staticmethod]
    #[pyo3(signature = (base, payload, mass, com, inertia, stiffness, damping, moving_mass=0.0f64.into(), name="custom"))]
    #[allow(clippy::too_many_arguments)]
    fn from_joints(
        base: Vec<Vec<f64>>,
        payload: Vec<Vec<f64>>,
        mass: f64,
        com: Vec<f64>,
        inertia: Vec<Vec<f64>>,
        stiffness: OneOrSix,
        damping: OneOrSix,
        moving_mass: OneOrSix,
        name: &str,
    ) -> PyResult<Self> {
        let pts = |what: &str, v: &[Vec<f64>]| -> PyResult<[Point3<f64>; 6]> {
            if v.len() != 6 {
                return Err(ConfigError::new_err(format!(
                    "{what}: expected 6 joints, got {}",
                    v.len()
                )));
            }
            let mut out = [Point3::origin(); 6];
            for (i, p) in v.iter().enumerate() {
                out[i] = point3(&format!("{what}[{i}]"), p)?;
            }
            Ok(out)
        };
        let base_b = pts("base", &base)?;
        let pay_b = pts("payload", &payload)?;
        let com = point3("com", &com)?;
        if inertia.len() != 3 || inertia.iter().any(|r| r.len() != 3) {
            return Err(ConfigError::new_err("inertia: expected a 3 x 3 matrix"));
        }
        let inertia_c = Matrix3::from_fn(|i, j| inertia[i][j]);
        let k = six("stiffness", stiffness.0)?;
        let b = six("damping", damping.0)?;
        let ms = six("moving_mass", moving_mass.0)?;
        let struts = std::array::from_fn(|i| Strut {
            moving_mass: ms[i],
            stiffness: k[i],
            damping: b[i],
            joints: Default::default(),
        });
        let (hex, v) = LibHexapod::from_home_points(
            name,
            base_b,
            pay_b,
            com,
            RigidBody { mass, inertia_c },
            struts,
        )
        .map_err(config_err)?;
        flexhex::kinematics::check_home(&hex).map_err(config_err)?;
        Ok(Self {
            inner: hex,
            warnings: v.warnings.iter().map(|w| w.to_string()).collect(),
            model_cache: Default::default(),
        })
    }

    /// The hexapod's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// Validation warnings (e.g. principal moments violating the triangle inequality).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }

    /// Base joint centres q_i in {B} (6 x 3, m).
    #[getter]
    fn base_joints<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let b = &self.inner.base_b;
        Array2::from_shape_fn((6, 3), |(i, j)| b[i][j]).into_pyarray(py)
    }

    /// Payload joint centres p_i in {B} at the home pose (6 x 3, m).
    #[getter]
    fn payload_joints<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let p = self.inner.payload_home_b();
        Array2::from_shape_fn((6, 3), |(i, j)| p[i][j]).into_pyarray(py)
    }

    /// Strut lengths at the home pose (6, m).
    #[getter]
    fn strut_lengths<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        Array1::from(self.inner.home_lengths().to_vec()).into_pyarray(py)
    }

    /// Payload mass (kg).
    #[getter]
    fn mass(&self) -> f64 {
        self.inner.payload.mass
    }

    /// The joint-space model about a point `about` of {P} (m; default: the payload centre
    /// of mass), as `flexhex model --about`: the strut Jacobian J (dl = J dchi, Chen 2001
    /// eq. 1.12), Mp (eq. 1.10), K, B, natural frequencies and Cartesian stiffness.
    #[pyo3(signature = (about=None))]
    fn model(&self, about: Option<Vec<f64>>) -> PyResult<Model> {
        // The joint-space part (Mp, K, B, Ms, modes) does not depend on `about`: it is
        // computed once per (immutable) hexapod; only J and the Cartesian stiffness are
        // recomputed for another reference point.
        let base = match self.model_cache.get() {
            Some(m) => m,
            None => {
                let m = self.compute_model()?;
                self.model_cache.get_or_init(|| m)
            }
        };
        let Some(v) = about else {
            return Ok(base.clone());
        };
        let o = point3("about", &v)?;
        let hex = &self.inner;
        let jacobian =
            flexhex::kinematics::jacobian_about(hex, &hex.home_bp, &o).map_err(num_err)?;
        let cartesian_stiffness = cartesian_stiffness_about(hex, &o).map_err(num_err)?;
        Ok(Model {
            about: [o.x, o.y, o.z],
            jacobian,
            cartesian_stiffness,
            ..base.clone()
        })
    }
    /// The hexapod as a TOML config with explicit joints (as `flexhex model --save-config`).
    fn to_toml(&self) -> String {
        config::to_toml(&self.inner)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let me = slf.get();
        let ctor = py
            .import("flexhex._flexhex")?
            .getattr("_hexapod_from_state")?;
        let args = (
            me.inner.name.clone(),
            hexapod_state(&me.inner),
            me.warnings.clone(),
        );
        (ctor, args).into_pyobject(py)
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.inner == other.inner
    }

    fn __repr__(&self) -> String {
        format!(
            "Hexapod(name={:?}, mass={} kg, struts={:?} m)",
            self.inner.name,
            self.inner.payload.mass,
            self.inner.home_lengths()
        )
    }
}

impl PyHexapod {
    /// The model about the centre of mass.
    fn compute_model(&self) -> PyResult<Model> {
        let hex = &self.inner;
        let about = Point3::origin();
        let model = JointSpaceModel::new(hex).map_err(num_err)?;
        let jac =
            flexhex::kinematics::jacobian_about(hex, &hex.home_bp, &about).map_err(num_err)?;
        let kc = cartesian_stiffness_about(hex, &about).map_err(num_err)?;
        let modes = model.modes().map_err(num_err)?;
        Ok(Model {
            about: [0.0; 3],
            jacobian: jac,
            mass_matrix: model.mp,
            stiffness: model.k,
            damping: model.b,
            strut_mass: model.ms,
            natural_frequencies_hz: modes.natural_frequencies_hz,
            mode_shapes: modes.shapes,
            cartesian_stiffness: kc,
        })
    }
}

/// One number or a sequence of six.
pub struct OneOrSix(Vec<f64>);

impl<'a, 'py> FromPyObject<'a, 'py> for OneOrSix {
    type Error = PyErr;
    fn extract(ob: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        if let Ok(x) = ob.extract::<f64>() {
            return Ok(OneOrSix(vec![x]));
        }
        Ok(OneOrSix(ob.extract::<Vec<f64>>()?))
    }
}

impl From<f64> for OneOrSix {
    fn from(x: f64) -> Self {
        OneOrSix(vec![x])
    }
}

#[pyfunction]
fn _hexapod_from_state(
    name: String,
    state: Vec<f64>,
    warnings: Vec<String>,
) -> PyResult<PyHexapod> {
    Ok(PyHexapod {
        inner: hexapod_from_state(name, &state)?,
        warnings,
        model_cache: Default::default(),
    })
}

// ---------------------------------------------------------------------------------------
// Model
// ---------------------------------------------------------------------------------------

/// The joint-space model of a hexapod (`Hexapod.model()`); every matrix 6 x 6 float64.
#[pyclass(module = "flexhex._flexhex", frozen)]
#[derive(Clone, PartialEq)]
pub struct Model {
    about: [f64; 3],
    jacobian: Matrix6,
    mass_matrix: Matrix6,
    stiffness: Matrix6,
    damping: Matrix6,
    strut_mass: Matrix6,
    natural_frequencies_hz: [f64; 6],
    mode_shapes: Matrix6,
    cartesian_stiffness: Matrix6,
}

impl Model {
    fn mats(&self) -> [&Matrix6; 7] {
        [
            &self.jacobian,
            &self.mass_matrix,
            &self.stiffness,
            &self.damping,
            &self.strut_mass,
            &self.mode_shapes,
            &self.cartesian_stiffness,
        ]
    }
}

#[pymethods]
impl Model {
    /// Reference point of J and the Cartesian stiffness, in {P} (m).
    #[getter]
    fn about(&self) -> [f64; 3] {
        self.about
    }
    /// Strut Jacobian J about `about`: dl = J dchi, chi = [theta; T] (Chen 2001 eq. 1.12).
    #[getter]
    fn jacobian<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat6_to_py(py, &self.jacobian)
    }
    /// Joint-space mass-inertia matrix Mp (kg, Chen 2001 eq. 1.10).
    #[getter]
    fn mass_matrix<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat6_to_py(py, &self.mass_matrix)
    }
    /// Strut stiffness K, diagonal (N/m).
    #[getter]
    fn stiffness<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat6_to_py(py, &self.stiffness)
    }
    /// Strut damping B, diagonal (N s/m).
    #[getter]
    fn damping<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat6_to_py(py, &self.damping)
    }
    /// Strut moving mass Ms, diagonal (kg).
    #[getter]
    fn strut_mass<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat6_to_py(py, &self.strut_mass)
    }
    /// Undamped natural frequencies of (Mp, K), ascending (Hz).
    #[getter]
    fn natural_frequencies_hz<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        Array1::from(self.natural_frequencies_hz.to_vec()).into_pyarray(py)
    }
    /// Mode shapes in joint space (columns, matching `natural_frequencies_hz`).
    #[getter]
    fn mode_shapes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat6_to_py(py, &self.mode_shapes)
    }
    /// Cartesian stiffness J^T K J about `about` (N/m, N m/rad; [angular; linear]).
    #[getter]
    fn cartesian_stiffness<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat6_to_py(py, &self.cartesian_stiffness)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let me = slf.get();
        let mut state: Vec<f64> = me.about.to_vec();
        for m in me.mats() {
            state.extend(m.iter().copied());
        }
        state.extend_from_slice(&me.natural_frequencies_hz);
        let ctor = py
            .import("flexhex._flexhex")?
            .getattr("_model_from_state")?;
        (ctor, (state,)).into_pyobject(py)
    }

    fn __eq__(&self, other: &Self) -> bool {
        self == other
    }

    fn __repr__(&self) -> String {
        format!(
            "Model(natural_frequencies_hz={:?})",
            self.natural_frequencies_hz
        )
    }
}

#[pyfunction]
fn _model_from_state(state: Vec<f64>) -> PyResult<Model> {
    if state.len() != 3 + 7 * 36 + 6 {
        return Err(DataError::new_err("Model state: wrong length"));
    }
    let m = |k: usize| Matrix6::from_column_slice(&state[3 + 36 * k..3 + 36 * (k + 1)]);
    let o = 3 + 7 * 36;
    Ok(Model {
        about: [state[0], state[1], state[2]],
        jacobian: m(0),
        mass_matrix: m(1),
        stiffness: m(2),
        damping: m(3),
        strut_mass: m(4),
        mode_shapes: m(5),
        cartesian_stiffness: m(6),
        natural_frequencies_hz: std::array::from_fn(|i| state[o + i]),
    })
}

// ---------------------------------------------------------------------------------------
// Identification
// ---------------------------------------------------------------------------------------

/// An identified n x n matrix X of `A X ~ B` (Chen 2001 Ch. 3).
#[pyclass(module = "flexhex._flexhex", frozen)]
#[derive(Clone, PartialEq)]
pub struct Identification {
    method: String,
    samples: u64,
    estimate: DMatrix<f64>,
    standard_error: Option<DMatrix<f64>>,
}

#[pymethods]
impl Identification {
    /// The estimate X (n x n; for `acc` in m/s^2 and `fb` in N: kg).
    #[getter]
    fn estimate<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        dmat_to_py(py, &self.estimate)
    }
    /// Entry-wise standard errors of X (OLS only: `sqrt(s_j^2 [(A^T A)^-1]_ii)` with the
    /// residual variance `s_j^2` of column j). None for `spde` and `procrustes`: the library
    /// offers no covariance of those estimators (their spread is studied by Monte Carlo,
    /// `reproduce("chen2001-fig3.2")`).
    #[getter]
    fn standard_error<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        self.standard_error.as_ref().map(|m| dmat_to_py(py, m))
    }
    /// The method (`spde`, `ols`, `procrustes`).
    #[getter]
    fn method(&self) -> String {
        self.method.clone()
    }
    /// Number of samples (rows) used.
    #[getter]
    fn samples(&self) -> u64 {
        self.samples
    }
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let me = slf.get();
        let n = me.estimate.nrows();
        let ctor = py
            .import("flexhex._flexhex")?
            .getattr("_identification_from_state")?;
        let se: Option<Vec<f64>> = me.standard_error.as_ref().map(|m| m.as_slice().to_vec());
        (
            ctor,
            (
                me.method.clone(),
                me.samples,
                n,
                me.estimate.as_slice().to_vec(),
                se,
            ),
        )
            .into_pyobject(py)
    }
    fn __eq__(&self, other: &Self) -> bool {
        self == other
    }
    fn __repr__(&self) -> String {
        format!(
            "Identification(method={:?}, samples={})",
            self.method, self.samples
        )
    }
}

#[pyfunction]
fn _identification_from_state(
    method: String,
    samples: u64,
    n: usize,
    x: Vec<f64>,
    se: Option<Vec<f64>>,
) -> PyResult<Identification> {
    if x.len() != n * n || se.as_ref().is_some_and(|s| s.len() != n * n) {
        return Err(DataError::new_err("Identification state: wrong length"));
    }
    Ok(Identification {
        method,
        samples,
        estimate: DMatrix::from_column_slice(n, n, &x),
        standard_error: se.map(|s| DMatrix::from_column_slice(n, n, &s)),
    })
}

fn estimate_from_gram(g: &LibGram, method: &str) -> PyResult<Identification> {
    let (x, se) = match method {
        "spde" => (identify::spde(g).map_err(identify_err)?.x, None),
        "procrustes" | "ls" => (
            identify::symmetric_procrustes(g).map_err(identify_err)?.x,
            None,
        ),
        "ols" => {
            let x = identify::ols(g).map_err(identify_err)?.x;
            let n = g.n();
            let p = g.ata();
            let dof = g.samples() as f64 - n as f64;
            let se = match p.clone().try_inverse() {
                Some(pinv) if dof > 0.0 => {
                    // RSS_j = (B^T B)_jj - 2 (X^T A^T B)_jj + (X^T P X)_jj.
                    let xtatb = x.transpose() * g.atb();
                    let xtpx = x.transpose() * &p * &x;
                    let q = g.btb();
                    Some(DMatrix::from_fn(n, n, |i, j| {
                        let rss = (q[(j, j)] - 2.0 * xtatb[(j, j)] + xtpx[(j, j)]).max(0.0);
                        (rss / dof * pinv[(i, i)]).sqrt()
                    }))
                }
                _ => None,
            };
            (x, se)
        }
        other => {
            return Err(DataError::new_err(format!(
                "method: unknown {other:?}; known: spde, ols, procrustes"
            )));
        }
    };
    Ok(Identification {
        method: method.to_string(),
        samples: g.samples(),
        estimate: x,
        standard_error: se,
    })
}

fn push_rows(
    g: &mut LibGram,
    a: fastgram::Layout<'_>,
    b: fastgram::Layout<'_>,
    n: usize,
) -> Result<(), identify::IdentifyError> {
    let (mut ra, mut rb) = (vec![0.0; n], vec![0.0; n]);
    for k in 0..a.rows(n).min(b.rows(n)) {
        for j in 0..n {
            ra[j] = a.get(n, k, j);
            rb[j] = b.get(n, k, j);
        }
        g.push(&ra, &rb)?;
    }
    Ok(())
}

fn check_rows(acc: &PyReadonlyArray2<'_, f64>, fb: &PyReadonlyArray2<'_, f64>) -> PyResult<usize> {
    let (sa, sb) = (acc.shape(), fb.shape());
    if sa[1] == 0 || sa != sb {
        return Err(DataError::new_err(format!(
            "acc, fb: expected two N x n arrays of one shape, got {sa:?} and {sb:?}"
        )));
    }
    Ok(sa[1])
}

/// Identify X in `acc X ~ fb` from N x n arrays (rows are samples): for the joint-space
/// mass-inertia matrix, `acc` = strut accelerations (m/s^2), `fb` = base forces (N), X = Mp
/// (kg).
///
/// `method`: `"spde"` (symmetric positive definite estimate, the geometric mean `P^-1 # Q`
/// of `P = A^T A` and `Q = B^T B`, Chen 2001 eq. 3.11), `"ols"` (`(A^T A)^-1 A^T B`, with
/// standard errors) or `"procrustes"` (symmetric least squares, Chen 2001 Sec. 3.4). The Gram
/// sums (Chen 2001 eq. 3.1) are read straight from C- or Fortran-contiguous float64 arrays
/// (the same sums, bit for bit; anything else goes through one `numpy.ascontiguousarray`)
/// and accumulated in register blocks with the GIL released: on one
/// thread below 2^20 rows, else on every core (`FLEXHEX_THREADS=k` overrides).
#[pyfunction]
#[pyo3(name = "identify", signature = (acc, fb, method="spde"))]
fn identify_py<'py>(
    py: Python<'py>,
    acc: &Bound<'py, PyAny>,
    fb: &Bound<'py, PyAny>,
    method: &str,
) -> PyResult<Identification> {
    let (acc, fb) = (c_f64("acc", acc)?, c_f64("fb", fb)?);
    let n = check_rows(&acc, &fb)?;
    let (mut ca, mut cb) = (Vec::new(), Vec::new());
    let a = layout_of("acc", &acc, n, &mut ca)?;
    let b = layout_of("fb", &fb, n, &mut cb)?;
    let method = method.to_string();
    py.detach(move || {
        let threads = identify_threads(a.rows(n));
        let g = fastgram::gram(a, b, n, threads).map_err(identify_err)?;
        estimate_from_gram(&g, &method)
    })
}

/// Threads of `identify`'s Gram: `FLEXHEX_THREADS` if set, else one below 2^20 rows (one
/// core reads 262,144 x 6 x 2 float64 in a few ms; on a loaded machine a second thread
/// waits for a core and makes the call slower), else every core.
fn identify_threads(rows: usize) -> usize {
    match std::env::var("FLEXHEX_THREADS")
        .ok()
        .and_then(|v| v.parse().ok())
    {
        Some(t) => t,
        None if rows < 1 << 20 => 1,
        None => rayon_threads(),
    }
}

fn rayon_threads() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
}

/// Pickle state of a Gram: samples, n, then P, Q, A^T B column-major.
type GramState = (u64, usize, Vec<f64>, Vec<f64>, Vec<f64>);
/// Three n x n arrays.
type Arrays3<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
);

/// A streaming Gram accumulator for `A X ~ B` (Chen 2001 Ch. 3): feed chunks of rows with
/// `add(acc, fb)` in any sizes (the result does not depend on the split), then
/// `estimate(method)`.
#[pyclass(module = "flexhex._flexhex", name = "Gram")]
pub struct PyGram {
    inner: Option<LibGram>,
}

#[pymethods]
impl PyGram {
    #[new]
    fn new() -> Self {
        Self { inner: None }
    }

    /// Add the rows of `acc` and `fb` (N x n each; n fixed by the first call).
    fn add<'py>(
        &mut self,
        py: Python<'py>,
        acc: &Bound<'py, PyAny>,
        fb: &Bound<'py, PyAny>,
    ) -> PyResult<()> {
        let (acc, fb) = (c_f64("acc", acc)?, c_f64("fb", fb)?);
        let n = check_rows(&acc, &fb)?;
        let g = match self.inner.take() {
            Some(g) => g,
            None => LibGram::new(n).map_err(identify_err)?,
        };
        if g.n() != n {
            let got = g.n();
            self.inner = Some(g);
            return Err(DataError::new_err(format!(
                "Gram.add: rows of {n} columns, the accumulator has {got}"
            )));
        }
        let (mut ca, mut cb) = (Vec::new(), Vec::new());
        let a = layout_of("acc", &acc, n, &mut ca)?;
        let b = layout_of("fb", &fb, n, &mut cb)?;
        let (g, r) = py.detach(move || {
            let mut g = g;
            let r = push_rows(&mut g, a, b, n);
            (g, r)
        });
        self.inner = Some(g);
        r.map_err(identify_err)
    }

    /// Number of samples added so far.
    #[getter]
    fn samples(&self) -> u64 {
        self.inner.as_ref().map_or(0, |g| g.samples())
    }

    /// The estimate from the samples so far (`method` as in `flexhex.identify`).
    #[pyo3(signature = (method="spde"))]
    fn estimate(&self, py: Python<'_>, method: &str) -> PyResult<Identification> {
        let g = self
            .inner
            .as_ref()
            .ok_or_else(|| DataError::new_err("Gram.estimate: no samples added"))?;
        py.detach(|| estimate_from_gram(g, method))
    }

    /// `(P, Q, A^T B)`: the Gram matrices `A^T A`, `B^T B`, `A^T B` (n x n each).
    fn matrices<'py>(&self, py: Python<'py>) -> PyResult<Arrays3<'py>> {
        let g = self
            .inner
            .as_ref()
            .ok_or_else(|| DataError::new_err("Gram.matrices: no samples added"))?;
        let m = g.matrices();
        Ok((
            dmat_to_py(py, &m.ata),
            dmat_to_py(py, &m.btb),
            dmat_to_py(py, &m.atb),
        ))
    }

    fn __getstate__(&self) -> Option<GramState> {
        self.inner.as_ref().map(|g| {
            let m = g.matrices();
            (
                g.samples(),
                g.n(),
                m.ata.as_slice().to_vec(),
                m.btb.as_slice().to_vec(),
                m.atb.as_slice().to_vec(),
            )
        })
    }

    fn __setstate__(&mut self, state: Option<GramState>) -> PyResult<()> {
        self.inner = match state {
            None => None,
            Some((samples, n, p, q, r)) => {
                let mk = |v: &[f64]| DMatrix::from_column_slice(n, n, v);
                if p.len() != n * n || q.len() != n * n || r.len() != n * n {
                    return Err(DataError::new_err("Gram state: wrong length"));
                }
                let m = flexhex::identify::GramMatrices {
                    ata: mk(&p),
                    btb: mk(&q),
                    atb: mk(&r),
                };
                Some(LibGram::from_grams(samples, &m).map_err(identify_err)?)
            }
        };
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------
// FRF
// ---------------------------------------------------------------------------------------

/// A MIMO H1 frequency-response estimate (Welch averaging, Hann window, 50 % overlap).
#[pyclass(module = "flexhex._flexhex", frozen)]
pub struct FrfResult {
    freq: Vec<f64>,
    h: Array3<num_complex::Complex64>,
    coh: Array3<f64>,
}

#[pymethods]
impl FrfResult {
    /// Frequencies `k rate_hz / nperseg`, `k = 0..=nperseg/2` (Hz).
    #[getter]
    fn frequencies_hz<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        Array1::from(self.freq.clone()).into_pyarray(py)
    }
    /// H1 estimate `S_yu S_uu^-1`, shape (n_freq, n_out, n_in), complex (output units per
    /// input unit); NaN where the input spectral matrix is singular.
    #[getter]
    fn h<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<num_complex::Complex64>> {
        self.h.clone().into_pyarray(py)
    }
    /// Ordinary coherence of input j and output i, shape (n_freq, n_out, n_in), in [0, 1].
    #[getter]
    fn coherence<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f64>> {
        self.coh.clone().into_pyarray(py)
    }
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let me = slf.get();
        let ctor = py.import("flexhex._flexhex")?.getattr("_frf_from_arrays")?;
        (
            ctor,
            (
                FrfResult::frequencies_hz(me, py),
                me.h(py),
                me.coherence(py),
            ),
        )
            .into_pyobject(py)
    }
}

#[pyfunction]
fn _frf_from_arrays(
    freq: numpy::PyReadonlyArray1<'_, f64>,
    h: numpy::PyReadonlyArray3<'_, num_complex::Complex64>,
    coh: numpy::PyReadonlyArray3<'_, f64>,
) -> FrfResult {
    FrfResult {
        freq: freq.as_array().to_vec(),
        h: h.as_array().to_owned(),
        coh: coh.as_array().to_owned(),
    }
}

/// Columns of an N x m array as owned vectors.
fn columns(a: &PyReadonlyArray2<'_, f64>) -> Vec<Vec<f64>> {
    let v = a.as_array();
    (0..v.ncols()).map(|j| v.column(j).to_vec()).collect()
}

/// H1 FRF of outputs `y` (N x n_out) to inputs `u` (N x n_in) sampled at `rate_hz` (Hz),
/// Welch segments of `nperseg` samples (Hann, 50 % overlap; the `scipy.signal.csd`
/// defaults): `H(f) = S_yu(f) S_uu(f)^-1` (Bendat & Piersol H1).
#[pyfunction]
#[pyo3(signature = (u, y, rate_hz, nperseg=1024))]
fn frf(
    py: Python<'_>,
    u: PyReadonlyArray2<'_, f64>,
    y: PyReadonlyArray2<'_, f64>,
    rate_hz: f64,
    nperseg: usize,
) -> PyResult<FrfResult> {
    let uc = columns(&u);
    let yc = columns(&y);
    py.detach(move || {
        let ins: Vec<&[f64]> = uc.iter().map(|c| c.as_slice()).collect();
        let outs: Vec<&[f64]> = yc.iter().map(|c| c.as_slice()).collect();
        let r = flexhex::frf::h1(
            &ins,
            &outs,
            rate_hz,
            &flexhex::frf::WelchConfig::new(nperseg),
        )
        .map_err(data_err)?;
        let (nf, p, m) = (r.freq_hz.len(), ins.len(), outs.len());
        let h = Array3::from_shape_fn((nf, m, p), |(k, i, j)| r.h[k][(i, j)]);
        let ordinary = r
            .coherence
            .as_ref()
            .map(|c| &c.ordinary)
            .ok_or_else(|| NumericalError::new_err("H1 estimate without coherence"))?;
        let coh = Array3::from_shape_fn((nf, m, p), |(k, i, j)| ordinary[k][(i, j)]);
        Ok(FrfResult {
            freq: r.freq_hz,
            h,
            coh,
        })
    })
}

// ---------------------------------------------------------------------------------------
// LTI norms
// ---------------------------------------------------------------------------------------

/// Norms of the continuous-time system `x' = A x + B u`, `y = C x + D u` (`flexhex lti`):
/// a dict with `hinf` (the H-infinity norm `sup_w sigma_max(G(jw))`, None if unstable),
/// `peak_frequency_hz` (Hz, None at infinity), `h2` (None if unstable or D != 0), `stable`.
#[pyfunction]
fn lti_norm<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'_, f64>,
    b: PyReadonlyArray2<'_, f64>,
    c: PyReadonlyArray2<'_, f64>,
    d: PyReadonlyArray2<'_, f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let (a, b, c, d) = (
        to_dmat("a", &a)?,
        to_dmat("b", &b)?,
        to_dmat("c", &c)?,
        to_dmat("d", &d)?,
    );
    let (stable, hinf, peak, h2) = py.detach(move || -> PyResult<_> {
        let sys = flexhex::lti::StateSpace::<flexhex::lti::Continuous>::new(a, b, c, d)
            .map_err(lti_err)?;
        let stable = sys.is_stable().map_err(lti_err)?;
        if !stable {
            return Ok((false, None, None, None));
        }
        let h = sys.hinf_norm().map_err(lti_err)?;
        let peak = h
            .peak_frequency_hz
            .is_finite()
            .then_some(h.peak_frequency_hz);
        Ok((true, Some(h.norm), peak, sys.h2_norm().ok()))
    })?;
    let out = PyDict::new(py);
    out.set_item("hinf", hinf)?;
    out.set_item("peak_frequency_hz", peak)?;
    out.set_item("h2", h2)?;
    out.set_item("stable", stable)?;
    Ok(out)
}

/// The library version.
#[pyfunction]
fn version() -> &'static str {
    env!("CARGO_PKG_VERSION")
}

#[pymodule]
fn _flexhex(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("FlexhexError", py.get_type::<FlexhexError>())?;
    m.add("ConfigError", py.get_type::<ConfigError>())?;
    m.add("DataError", py.get_type::<DataError>())?;
    m.add("NumericalError", py.get_type::<NumericalError>())?;
    m.add_class::<PyHexapod>()?;
    m.add_class::<Model>()?;
    m.add_class::<Identification>()?;
    m.add_class::<PyGram>()?;
    m.add_class::<FrfResult>()?;
    m.add_function(wrap_pyfunction!(_hexapod_from_state, m)?)?;
    m.add_function(wrap_pyfunction!(_model_from_state, m)?)?;
    m.add_function(wrap_pyfunction!(_identification_from_state, m)?)?;
    m.add_function(wrap_pyfunction!(_frf_from_arrays, m)?)?;
    m.add_function(wrap_pyfunction!(identify_py, m)?)?;
    m.add_function(wrap_pyfunction!(frf, m)?)?;
    m.add_function(wrap_pyfunction!(lti_norm, m)?)?;
    m.add_function(wrap_pyfunction!(version, m)?)?;
    experiments::register(m)?;
    Ok(())
}
