//! Chen 2001 Sec. 5.3 through the library ([`flexhex::scenario::chen2001_sec5_3`]): every
//! computed Jacobian and mapping, (5.74)-(5.79), equals the printed matrix to round-off, and
//! the result serializes in the layout of `chen2001-sec5-3.json`.

use flexhex::scenario::NoProgress;
use flexhex::scenario::chen2001_sec5_3::{Options, run};

#[test]
fn sec5_3_eqs_5_74_to_5_79_match_the_printed_matrices() {
    let r = run(&Options::default(), &NoProgress).unwrap();
    let eqs: Vec<&str> = r.rows.iter().map(|c| c.equation).collect();
    assert_eq!(
        eqs,
        [
            "(5.74)", "(5.75)", "(5.75)", "(5.75)", "(5.76)", "(5.77)", "(5.78)", "(5.79)"
        ]
    );
    for c in &r.rows {
        assert_eq!(c.printed.shape(), c.computed.shape(), "{}", c.equation);
        assert!(
            c.max_abs_error < 1e-12,
            "{} {}: {}",
            c.equation,
            c.what,
            c.max_abs_error
        );
    }
    let v = serde_json::to_value(&r.rows).unwrap();
    assert_eq!(
        v[0]["printed"][2],
        serde_json::json!([0.25, 0.25, 0.25, 0.25])
    );
    assert_eq!(
        v[7]["max_abs_error"].as_f64(),
        Some(r.rows[7].max_abs_error)
    );
}
