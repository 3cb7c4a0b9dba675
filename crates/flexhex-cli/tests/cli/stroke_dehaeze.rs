//! `flexhex stroke` on Dehaeze's general platform (`examples/dehaeze_general.toml`, the
//! Jacobian at his kinematic frame {B}, `--about 0,0,0.045`: 45 mm above the top plate's centre
//! of mass), mobility +-50 um in x, y, z and
//! +-30 urad about x, y: the pure-motion range is +-38 um (76.1 um total, as his kinematic
//! study prints), and the exact-IK box range over all 32 corners equals an independent
//! inverse kinematics computed here from the file's joints (Rodrigues' formula, no library
//! kinematics) and numpy's (`tests/data/analysis/make_stroke_reference.py`). Also: the files `--out` writes, and bad input exiting 2 naming the flag.

use crate::common::{flexhex, tmpdir};

const CONFIG: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../examples/dehaeze_general.toml"
);
const MOBILITY: &str = "50e-6,50e-6,50e-6,30e-6,30e-6,0";

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

/// `exp([theta]x) v` by Rodrigues' formula.
fn rotate(theta: [f64; 3], v: [f64; 3]) -> [f64; 3] {
    let t = norm(theta);
    if t == 0.0 {
        return v;
    }
    let k = theta.map(|x| x / t);
    let kxv = [
        k[1] * v[2] - k[2] * v[1],
        k[2] * v[0] - k[0] * v[2],
        k[0] * v[1] - k[1] * v[0],
    ];
    let kv = k[0] * v[0] + k[1] * v[1] + k[2] * v[2];
    [0, 1, 2].map(|i| v[i] * t.cos() + kxv[i] * t.sin() + k[i] * kv * (1.0 - t.cos()))
}

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn stroke_dehaeze_general_pure_motion_38um_and_exact_ik_over_32_corners() {
    let d = tmpdir("stroke-dehaeze");
    let (code, out, err) = flexhex(&[
        "stroke",
        "--config",
        CONFIG,
        "--mobility",
        MOBILITY,
        "--about",
        "0,0,0.045",
        "--out",
        d.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let r: serde_json::Value = serde_json::from_str(&out).unwrap();
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("stroke.json")).unwrap()).unwrap();
    assert_eq!(r, file);
    assert!(d.join("stroke_map.svg").exists());
    assert_eq!(r["corners"], 32);
    // Pure motion along one axis at a time: the largest extension is +-38.05 um (y, struts 4
    // and 5), 76.1 um in total.
    let pure = ["x", "y", "z", "rx", "ry", "rz"]
        .iter()
        .flat_map(|a| floats(&r["per_axis_jacobian"][a]))
        .fold(0.0, f64::max);
    assert!((pure - 38.05e-6).abs() < 0.01e-6, "{pure:e}");
    assert!((2.0 * pure - 76.1e-6).abs() < 0.05e-6, "{:e}", 2.0 * pure);
    let y = floats(&r["per_axis_jacobian"]["y"]);
    assert_eq!(y[3], pure);
    assert_eq!(y[4], pure);

    // Independent exact IK over the 32 corners.
    // The file's joints (read by flexhex-io; the kinematics below are the test's own).
    let hex = flexhex_io::config::load_file(std::path::Path::new(CONFIG))
        .unwrap()
        .hexapod;
    let base: Vec<[f64; 3]> = hex.base_b.iter().map(|p| [p.x, p.y, p.z]).collect();
    let top: Vec<[f64; 3]> = hex
        .payload_home_b()
        .iter()
        .map(|p| [p.x, p.y, p.z])
        .collect();
    let c = hex.com_home_b();
    // The reference point: `--about 0,0,0.045` in {P} ({P} is parallel to {B} at home).
    let com = [c.x, c.y, c.z + 0.045];
    let home: Vec<f64> = (0..6).map(|i| norm(sub(top[i], base[i]))).collect();
    let half = [50e-6, 50e-6, 50e-6, 30e-6, 30e-6];
    let (mut lo, mut hi) = ([f64::INFINITY; 6], [f64::NEG_INFINITY; 6]);
    for c in 0..32 {
        let s: Vec<f64> = (0..5)
            .map(|k| if c >> k & 1 == 1 { half[k] } else { -half[k] })
            .collect();
        let (t, theta) = ([s[0], s[1], s[2]], [s[3], s[4], 0.0]);
        for i in 0..6 {
            let r = rotate(theta, sub(top[i], com));
            let p = [0, 1, 2].map(|k| com[k] + t[k] + r[k]);
            let dl = norm(sub(p, base[i])) - home[i];
            lo[i] = lo[i].min(dl);
            hi[i] = hi[i].max(dl);
        }
    }
    let (min, max) = (
        floats(&r["ik_corners"]["min"]),
        floats(&r["ik_corners"]["max"]),
    );
    for i in 0..6 {
        assert!(
            (min[i] - lo[i]).abs() < 1e-14,
            "strut {}: {} vs {}",
            i + 1,
            min[i],
            lo[i]
        );
        assert!(
            (max[i] - hi[i]).abs() < 1e-14,
            "strut {}: {} vs {}",
            i + 1,
            max[i],
            hi[i]
        );
    }
    // numpy (tests/data/analysis/make_stroke_reference.py): Jacobian, per-axis and box
    // ranges, exact IK over the corners.
    let np: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../tests/data/analysis/stroke_reference.json"
        ))
        .unwrap(),
    )
    .unwrap();
    assert_eq!(np["corners"], r["corners"]);
    let close = |what: &str, a: &[f64], b: &[f64], tol: f64| {
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() <= tol, "{what}: {x:e} vs numpy {y:e}");
        }
    };
    for i in 0..6 {
        close(
            "jacobian",
            &floats(&r["jacobian"][i]),
            &floats(&np["jacobian"][i]),
            1e-13,
        );
    }
    for a in ["x", "y", "z", "rx", "ry", "rz"] {
        close(
            a,
            &floats(&r["per_axis_jacobian"][a]),
            &floats(&np["per_axis_jacobian"][a]),
            1e-18,
        );
    }
    close(
        "jacobian box",
        &floats(&r["jacobian_box"]["max"]),
        &floats(&np["jacobian_box_max"]),
        1e-18,
    );
    close("ik min", &min, &floats(&np["ik_corners_min"]), 1e-16);
    close("ik max", &max, &floats(&np["ik_corners_max"]), 1e-16);
    // The exact box range is within 1 % of the first-order box (sum_k |J_ik| m_k).
    let jb = floats(&r["jacobian_box"]["max"]);
    for i in 0..6 {
        assert!((hi[i] - jb[i]).abs() < 1e-2 * jb[i], "strut {}", i + 1);
    }
}

#[test]
fn stroke_bad_input_exits_2_naming_the_flag_and_writes_nothing() {
    let d = tmpdir("stroke-bad");
    let out = d.join("out");
    let o = out.to_str().unwrap().to_string();
    for (args, want) in [
        (vec!["--mobility", "1,2"], "--mobility"),
        (vec!["--mobility", "1e-6,0,0,0,0,-1e-6"], "--mobility"),
        (vec!["--mobility", "a,b,c,d,e,f"], "--mobility"),
        (vec!["--mobility", MOBILITY, "--about", "1,2"], "--about"),
        (vec!["--mobility", MOBILITY, "--stroke=-1e-6"], "--stroke"),
        (
            vec!["--mobility", MOBILITY, "--map-axes", "x,x"],
            "--map-axes",
        ),
        (
            vec!["--mobility", MOBILITY, "--map-axes", "x,q"],
            "--map-axes",
        ),
        (
            vec!["--mobility", MOBILITY, "--map-span", "0,1"],
            "--map-span",
        ),
        (vec!["--mobility", MOBILITY, "--map-n", "1"], "--map"),
        (vec!["--mobility", MOBILITY, "--preset", "nope"], "nope"),
    ] {
        let mut a = vec!["stroke", "--config", CONFIG, "--out", &o];
        if args.contains(&"--preset") {
            a = vec!["stroke", "--out", &o];
        }
        a.extend(args.iter().copied());
        let (code, _, err) = flexhex(&a);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?} wrote output");
    }
}
