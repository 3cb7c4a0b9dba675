//! The reference C99 controller step written by `flexhex control --export` equals
//! `flexhex::control::DecoupledController::step` to 1e-12: a real design (the example's six
//! channels with the `uw` hexapod's congruence decoupler as transforms), compiled with `cc`
//! together with the generated header, run on a random measurement sequence with linear,
//! saturating and recovery phases, a non-zero reference and one NaN sample (fault path).

use crate::common;
use common::{flexhex, tmpdir};
use flexhex::control::{
    AntiWindup, ControllerOptions, DecoupledController, DiscreteCompensator, Sos,
};
use flexhex::{Matrix6, Vector6};
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;

fn matrix(v: &serde_json::Value) -> Matrix6 {
    Matrix6::from_fn(|i, j| v[i][j].as_f64().unwrap())
}

fn toml_matrix(m: &Matrix6) -> String {
    let rows: Vec<String> = (0..6)
        .map(|i| {
            let r: Vec<String> = (0..6).map(|j| format!("{:e}", m[(i, j)])).collect();
            format!("[{}]", r.join(", "))
        })
        .collect();
    format!("[{}]", rows.join(", "))
}

const MAIN_C: &str = r#"#include <stdio.h>
#include "ctl.h"
#include "flexhex_controller.h"

int main(void)
{
    static flexhex_ctrl ctl;
    double r[6], y[6], u[6];
    int i, rc = flexhex_ctrl_init(&ctl, FLEXHEX_CTRL_DT, FLEXHEX_CTRL_SOS,
                                  FLEXHEX_CTRL_INPUT_TRANSFORM, FLEXHEX_CTRL_OUTPUT_TRANSFORM,
                                  FLEXHEX_CTRL_U_MAX, FLEXHEX_CTRL_AW_SATURATED_FEEDBACK);
    if (rc != FLEXHEX_CTRL_OK) {
        fprintf(stderr, "init: %d\n", rc);
        return 3;
    }
    for (i = 0; i < 6; ++i) {
        if (scanf("%lf", &r[i]) != 1) return 4;
    }
    flexhex_ctrl_set_reference(&ctl, r);
    for (;;) {
        for (i = 0; i < 6; ++i) {
            if (scanf("%lf", &y[i]) != 1) return 0;
        }
        flexhex_ctrl_step(&ctl, y, u);
        for (i = 0; i < 6; ++i) printf("%.17e ", u[i]);
        printf("%d %lu\n", flexhex_ctrl_is_saturated(&ctl), flexhex_ctrl_faults(&ctl));
    }
}
"#;

fn cc(dir: &Path, args: &[&str]) {
    let out = Command::new("cc")
        .current_dir(dir)
        .args(args)
        .output()
        .expect("cc must be installed");
    assert!(
        out.status.success(),
        "cc {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn c_step_equals_rust_step_to_1e_12_with_saturation_and_faults() {
    let d = tmpdir("c-step");
    // the transforms of a real decoupler
    let (code, out, err) = flexhex(&[
        "decouple",
        "--preset",
        "uw",
        "--method",
        "congruence",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let dec: serde_json::Value = serde_json::from_str(&out).unwrap();
    let (t_u0, t_y0) = (
        matrix(&dec["input_transform"]),
        matrix(&dec["output_transform"]),
    );
    assert!(
        (t_u0 - Matrix6::identity()).norm() > 1e-3,
        "transforms are not trivial"
    );
    let example =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/control/design_example.toml");
    let mut design = std::fs::read_to_string(example).unwrap();
    write!(
        design,
        "\n[transforms]\ninput = {}\noutput = {}\n",
        toml_matrix(&t_u0),
        toml_matrix(&t_y0)
    )
    .unwrap();
    let toml = d.join("design.toml");
    std::fs::write(&toml, &design).unwrap();
    let h = d.join("ctl.h");
    let (code, out, err) = flexhex(&[
        "control",
        "--design",
        toml.to_str().unwrap(),
        "--export",
        h.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    for f in ["ctl.h", "flexhex_controller.h", "flexhex_controller.c"] {
        assert!(d.join(f).exists(), "{f} not written");
    }

    // the Rust controller from the same coefficients (JSON floats round-trip exactly)
    let rep: serde_json::Value = serde_json::from_str(&out).unwrap();
    let dt = 1.0 / rep["sample_rate_hz"].as_f64().unwrap();
    let chans: [DiscreteCompensator; 6] = std::array::from_fn(|ch| DiscreteCompensator {
        sections: rep["channels"][ch]["sos"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| {
                let c: Vec<f64> = s
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_f64().unwrap())
                    .collect();
                Sos {
                    b: [c[0], c[1], c[2]],
                    a: [c[3], c[4], c[5]],
                }
            })
            .collect(),
        dt,
    });
    let u_max = Vector6::from_fn(|i, _| rep["u_max"][i].as_f64().unwrap());
    let mut ctl = DecoupledController::<8>::new(
        &matrix(&rep["output_transform"]),
        &matrix(&rep["input_transform"]),
        &chans,
        ControllerOptions {
            u_max,
            anti_windup: AntiWindup::SaturatedFeedback,
        },
    )
    .unwrap();

    // measurements: linear (1e-7 m), saturating (1e-3 m), recovery (1e-7 m); one NaN
    let mut rng = ChaCha8Rng::seed_from_u64(18);
    let r = Vector6::from_fn(|i, _| 2e-8 * (i as f64 - 2.5));
    ctl.set_reference(&r);
    let n = 6000;
    let mut input = String::new();
    for v in r.iter() {
        write!(input, "{v:.17e} ").unwrap();
    }
    input.push('\n');
    let mut want = Vec::with_capacity(n);
    for k in 0..n {
        let amp = if (2000..3000).contains(&k) {
            1e-3
        } else {
            1e-7
        };
        let mut y = Vector6::from_fn(|_, _| amp * (2.0 * rng.random::<f64>() - 1.0));
        if k == 4500 {
            y[2] = f64::NAN;
        }
        for v in y.iter() {
            write!(input, "{v:.17e} ").unwrap();
        }
        input.push('\n');
        let u = ctl.step(&y);
        want.push((u, ctl.is_saturated(), ctl.faults()));
    }
    let n_sat = want.iter().filter(|w| w.1).count();
    assert!(
        n_sat > 100 && n_sat < n - 1000,
        "the sequence must both saturate and not: {n_sat} of {n}"
    );
    assert_eq!(want[n - 1].2, 1, "the NaN sample is one fault");

    std::fs::write(d.join("main.c"), MAIN_C).unwrap();
    cc(
        &d,
        &[
            "-std=c99",
            "-O2",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-pedantic",
            "main.c",
            "flexhex_controller.c",
            "-lm",
            "-o",
            "step",
        ],
    );
    let inp = d.join("y.txt");
    std::fs::write(&inp, input).unwrap();
    let out = Command::new(d.join("step"))
        .stdin(std::fs::File::open(&inp).unwrap())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), n);
    let mut worst = 0.0f64;
    for (k, (line, (u, sat, faults))) in lines.iter().zip(&want).enumerate() {
        let f: Vec<&str> = line.split_whitespace().collect();
        assert_eq!(f.len(), 8, "line {k}: {line}");
        for i in 0..6 {
            let c: f64 = f[i].parse().unwrap();
            let err = (c - u[i]).abs() / u[i].abs().max(1.0);
            worst = worst.max(err);
            assert!(
                err <= 1e-12,
                "step {k} strut {}: C {c:e} Rust {:e}",
                i + 1,
                u[i]
            );
        }
        assert_eq!(f[6] == "1", *sat, "step {k}: saturation flag");
        assert_eq!(f[7].parse::<u64>().unwrap(), *faults, "step {k}: faults");
    }
    eprintln!(
        "C vs Rust step: worst relative difference {worst:e} over {n} steps, {n_sat} saturated"
    );
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn control_export_refuses_the_c_step_file_names() {
    let d = tmpdir("c-step-name");
    let example =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/control/design_example.toml");
    let h = d.join("flexhex_controller.h");
    let (code, _, err) = flexhex(&[
        "control",
        "--design",
        example.to_str().unwrap(),
        "--export",
        h.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("flexhex_controller.h is the name of the reference C step"),
        "{err}"
    );
    assert!(
        std::fs::read_dir(&d).unwrap().next().is_none(),
        "nothing written"
    );
    std::fs::remove_dir_all(&d).unwrap();
}
