//! The state-space JSON of `flexhex lti norm --system` in process: serde_json, the
//! row-major matrices `a`, `b`, `c`, `d` and `dt`, `StateSpace::new`, then what `lti norm`
//! computes (stability, L-inf/H-inf, H2). The CLI's own key messages (private to
//! `flexhex-cli`'s `lti.rs`) are fuzzed through the binary by the byte-mutation harness.
#![no_main]
use flexhex::lti::{Continuous, Discrete, HINF_DEFAULT_TOL, StateSpace};
use libfuzzer_sys::fuzz_target;
use nalgebra::DMatrix;
use serde_json::Value;

fn matrix(v: Option<&Value>) -> Option<DMatrix<f64>> {
    let rows = v?.as_array()?;
    let mut data: Vec<Vec<f64>> = Vec::new();
    for row in rows {
        let r: Vec<f64> = row
            .as_array()?
            .iter()
            .map(Value::as_f64)
            .collect::<Option<_>>()?;
        if r.iter().any(|x| !x.is_finite()) || data.first().is_some_and(|f| f.len() != r.len()) {
            return None;
        }
        data.push(r);
    }
    let nc = data.first().map_or(0, Vec::len);
    Some(DMatrix::from_fn(data.len(), nc, |i, j| data[i][j]))
}

fuzz_target!(|data: &[u8]| {
    let Ok(v) = serde_json::from_slice::<Value>(data) else {
        return;
    };
    let (Some(a), Some(b), Some(c)) = (matrix(v.get("a")), matrix(v.get("b")), matrix(v.get("c")))
    else {
        return;
    };
    // a state-space of more than 40 states is a slow input, not a reader defect
    if a.nrows() > 40 || b.ncols() > 40 || c.nrows() > 40 {
        return;
    }
    let d = matrix(v.get("d")).unwrap_or_else(|| DMatrix::zeros(c.nrows(), b.ncols()));
    match v.get("dt").and_then(Value::as_f64) {
        None => {
            if let Ok(s) = StateSpace::<Continuous>::new(a, b, c, d) {
                let stable = s.is_stable().unwrap_or(false);
                let _ = s.linf_norm(HINF_DEFAULT_TOL);
                if stable {
                    let _ = s.h2_norm();
                }
            }
        }
        Some(dt) if dt.is_finite() && dt > 0.0 => {
            if let Ok(s) = StateSpace::<Discrete>::new(a, b, c, d, dt) {
                let stable = s.is_stable().unwrap_or(false);
                let _ = s.linf_norm(HINF_DEFAULT_TOL);
                if stable {
                    let _ = s.h2_norm();
                }
            }
        }
        Some(_) => {}
    }
});
