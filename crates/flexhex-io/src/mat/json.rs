//! JSON result documents as MAT variables (rules in the module doc of [`crate::mat`]).

use super::Value;
use serde_json::Value as Json;

/// A JSON document as MAT variables: the keys of a top-level object become variables (in
/// document order, names made into MATLAB identifiers); any other document becomes one
/// variable `result`.
pub fn from_json(doc: &Json) -> Vec<(String, Value)> {
    match doc {
        Json::Object(map) => {
            let names = identifiers(map.keys());
            names
                .into_iter()
                .zip(map.values())
                .map(|(n, v)| (n, convert(v)))
                .collect()
        }
        other => vec![("result".into(), convert(other))],
    }
}

/// MATLAB identifiers for `keys`: invalid characters to `_`, an `x` prefix unless the
/// name starts with a letter, at most 63 characters, and `_2`, `_3`, ... on collisions.
fn identifiers<'a>(keys: impl Iterator<Item = &'a String>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for k in keys {
        let mut s: String = k
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '_' {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        if !s.starts_with(|c: char| c.is_ascii_alphabetic()) {
            s.insert(0, 'x');
        }
        s.truncate(63);
        let base = s.clone();
        let mut n = 2;
        while out.contains(&s) {
            let suffix = format!("_{n}");
            s = base.chars().take(63 - suffix.len()).collect::<String>() + &suffix;
            n += 1;
        }
        out.push(s);
    }
    out
}

/// A number-like JSON value: numbers, and `null` as NaN.
fn scalar(v: &Json) -> Option<f64> {
    match v {
        Json::Number(n) => n.as_f64(),
        Json::Null => Some(f64::NAN),
        _ => None,
    }
}

/// A rectangular nested array of numbers: (shape, row-major values).
fn tensor(v: &Json) -> Option<(Vec<usize>, Vec<f64>)> {
    if let Some(x) = scalar(v) {
        return Some((vec![], vec![x]));
    }
    let items = v.as_array()?;
    let mut shape: Option<Vec<usize>> = None;
    let mut data = Vec::new();
    for it in items {
        let (s, d) = tensor(it)?;
        match &shape {
            None => shape = Some(s),
            Some(prev) if *prev == s => {}
            Some(_) => return None,
        }
        data.extend(d);
    }
    // an empty array has shape [0]; its element shape is unknown
    let mut full = vec![items.len()];
    full.extend(shape.unwrap_or_default());
    Some((full, data))
}

/// Row-major (JSON nesting order) to column-major (MATLAB order) for `shape`.
fn column_major(shape: &[usize], data: &[f64]) -> Vec<f64> {
    let n = data.len();
    let mut out = vec![0.0; n];
    // strides of the row-major source
    let mut stride = vec![1usize; shape.len()];
    for k in (0..shape.len().saturating_sub(1)).rev() {
        stride[k] = stride[k + 1] * shape[k + 1];
    }
    let mut idx = vec![0usize; shape.len()];
    for slot in out.iter_mut() {
        let src: usize = idx.iter().zip(&stride).map(|(i, s)| i * s).sum();
        *slot = data.get(src).copied().unwrap_or(f64::NAN);
        // advance the column-major index (first dimension fastest)
        for (k, i) in idx.iter_mut().enumerate() {
            *i += 1;
            if *i < shape[k] {
                break;
            }
            *i = 0;
        }
    }
    out
}

fn convert(v: &Json) -> Value {
    match v {
        Json::Bool(b) => Value::Num {
            class: super::NumClass::Uint8,
            logical: true,
            dims: vec![1, 1],
            re: vec![f64::from(u8::from(*b))],
            im: None,
        },
        Json::String(s) => Value::string(s),
        Json::Object(map) => {
            let fields = identifiers(map.keys());
            Value::Struct {
                dims: vec![1, 1],
                fields,
                elems: vec![map.values().map(convert).collect()],
            }
        }
        Json::Number(_) | Json::Null => {
            Value::double(vec![1, 1], vec![scalar(v).unwrap_or(f64::NAN)])
        }
        Json::Array(items) => {
            if items.is_empty() {
                return Value::double(vec![0, 0], vec![]);
            }
            if items.iter().all(Json::is_boolean) {
                return Value::Num {
                    class: super::NumClass::Uint8,
                    logical: true,
                    dims: vec![1, items.len()],
                    re: items
                        .iter()
                        .map(|b| f64::from(u8::from(b.as_bool() == Some(true))))
                        .collect(),
                    im: None,
                };
            }
            if let Some((shape, data)) = tensor(v) {
                let dims = if shape.len() == 1 {
                    vec![1, shape[0]]
                } else {
                    shape.clone()
                };
                return Value::double(dims, column_major(&shape, &data));
            }
            let cell = || Value::Cell {
                dims: vec![1, items.len()],
                items: items.iter().map(convert).collect(),
            };
            // objects with the same keys in the same order: a struct array
            let first = items.first().and_then(Json::as_object);
            if let Some(first) = first {
                let same = items
                    .iter()
                    .all(|it| it.as_object().is_some_and(|o| o.keys().eq(first.keys())));
                if same {
                    return Value::Struct {
                        dims: vec![1, items.len()],
                        fields: identifiers(first.keys()),
                        elems: items
                            .iter()
                            .filter_map(Json::as_object)
                            .map(|o| o.values().map(convert).collect())
                            .collect(),
                    };
                }
            }
            cell()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn rows_become_a_column_major_matrix_and_cubes_keep_index_order() {
        let vars = from_json(
            &json!({"m": [[1, 2, 3], [4, 5, 6]], "c": [[[1, 2], [3, 4]], [[5, 6], [7, 8]]]}),
        );
        // serde_json keeps keys sorted: c, m
        assert_eq!(vars[1].0, "m");
        assert_eq!(
            vars[1].1,
            Value::double(vec![2, 3], vec![1.0, 4.0, 2.0, 5.0, 3.0, 6.0])
        );
        // c[o][i][k] -> element (o, i, k) at o + 2 i + 4 k
        assert_eq!(
            vars[0].1,
            Value::double(vec![2, 2, 2], vec![1.0, 5.0, 3.0, 7.0, 2.0, 6.0, 4.0, 8.0])
        );
    }

    #[test]
    fn names_become_identifiers() {
        let vars = from_json(&json!({"a-b": 1, "1x": 2, "a_b": 3}));
        let names: Vec<&str> = vars.iter().map(|v| v.0.as_str()).collect();
        // keys in sorted order: "1x", "a-b", "a_b"
        assert_eq!(names, ["x1x", "a_b", "a_b_2"]);
    }
}
