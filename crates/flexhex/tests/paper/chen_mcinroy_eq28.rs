//! Chen & McInroy, Appendix, eq. (28): the bound on the energy ratio E2/E1 of the
//! neglected Coriolis term to the strut-axis acceleration.
//!
//! The paper reports E2/E1 <= 0.0087 for L = 16 in, S = 0.025 in, W = 160 pi rad/s and
//! "sigma = 1/3". Eq. (28) gives 0.0087 with sigma^2 = 1/3 (the variance of U(-1, 1));
//! sigma = 1/3 taken literally gives 0.0029. Both are asserted here, with eq. (28)
//! re-derived from eqs. (24) and (27) and compared with a simulation of the two-strut
//! geometry of the Appendix.

#![allow(clippy::needless_range_loop)]

use flexhex::signal::coriolis::{
    SIGMA_UNIFORM, band_for_ratio, energy_ratio_bound, energy_ratio_stationary,
};
use std::f64::consts::PI;

const INCH: f64 = 0.0254;
const L: f64 = 16.0 * INCH;
const S: f64 = 0.025 * INCH;

#[test]
fn eq28_reproduces_0_0087_with_variance_one_third() {
    let w = 160.0 * PI;
    let r = energy_ratio_bound(L, S, w, SIGMA_UNIFORM).unwrap();
    assert!((r - 0.0087).abs() < 5e-5, "{r}");
    assert!((SIGMA_UNIFORM * SIGMA_UNIFORM - 1.0 / 3.0).abs() < 1e-15);
    // The literal reading sigma = 1/3 gives a third of it.
    let literal = energy_ratio_bound(L, S, w, 1.0 / 3.0).unwrap();
    assert!((literal - 0.002903).abs() < 5e-6, "{literal}");
    // Units cancel in A/L: inches or metres give the same ratio.
    let r_in = energy_ratio_bound(16.0, 0.025, w, SIGMA_UNIFORM).unwrap();
    assert!((r - r_in).abs() < 1e-15);
}

#[test]
fn eq28_is_the_ratio_of_eqs_24_and_27() {
    for (l, s, w, sigma) in [
        (L, S, 160.0 * PI, SIGMA_UNIFORM),
        (1.0, 0.01, 50.0, 0.2),
        (0.3, 0.05, 2000.0, 0.9),
    ] {
        let a = s / 2.0;
        // Parseval integrals by quadrature (midpoint rule, 200,000 points on [-W, W]).
        let n = 200_000;
        let dw = 2.0 * w / n as f64;
        let (mut i4, mut i2) = (0.0, 0.0);
        for k in 0..n {
            let om = -w + (k as f64 + 0.5) * dw;
            i4 += sigma * sigma * om.powi(4) * dw / (2.0 * PI);
            i2 += sigma * sigma * om.powi(2) * dw / (2.0 * PI);
        }
        assert!((i4 / (sigma * sigma * w.powi(5) / (5.0 * PI)) - 1.0).abs() < 1e-8);
        assert!((i2 / (sigma * sigma * w.powi(3) / (3.0 * PI)) - 1.0).abs() < 1e-8);
        // Eq. (24), first line (before simplification), and eq. (27) first line.
        let e1 = a * a * i4 - 2.0 * a.powi(3) / l * i4.sqrt() * (i4.sqrt() + i4.sqrt());
        let vmax = sigma * w * w / (2.0 * PI); // eq. (20)
        let e2 = a.powi(4) / (l * l) * vmax * vmax * (i2.sqrt() + i2.sqrt()).powi(2);
        let bound = energy_ratio_bound(l, s, w, sigma).unwrap();
        assert!(
            (e2 / e1 / bound - 1.0).abs() < 1e-7,
            "{} vs {bound}",
            e2 / e1
        );
    }
}

#[test]
fn band_for_ratio_inverts_eq28() {
    let w = band_for_ratio(L, S, 0.0087, SIGMA_UNIFORM).unwrap();
    let f = w / (2.0 * PI);
    assert!((f - 80.0).abs() < 0.3, "{f} Hz");
    for target in [1e-4, 1e-3, 0.01, 0.1] {
        let w = band_for_ratio(L, S, target, 0.4).unwrap();
        let r = energy_ratio_bound(L, S, w, 0.4).unwrap();
        assert!((r / target - 1.0).abs() < 1e-12);
    }
    // The bound grows as W^2: doubling the band quadruples it.
    let r1 = energy_ratio_bound(L, S, 100.0, 0.5).unwrap();
    let r2 = energy_ratio_bound(L, S, 200.0, 0.5).unwrap();
    assert!((r2 / r1 - 4.0).abs() < 1e-12);
}

#[test]
fn eq28_rejects_bad_geometry() {
    assert!(energy_ratio_bound(1.0, 0.5, 100.0, 0.5).is_err()); // L <= 4A
    assert!(energy_ratio_bound(-1.0, 0.01, 100.0, 0.5).is_err());
    assert!(energy_ratio_bound(1.0, 0.01, f64::NAN, 0.5).is_err());
    assert!(band_for_ratio(1.0, 0.01, 0.0, 0.5).is_err());
}

/// The Appendix's two-strut geometry with exact kinematics: strut 1 from q1 = (-L, 0, 0)
/// to p = A (x, y, z), with x, y, z random-phase multisines on 1..=80 Hz (flat amplitude,
/// period 1 s) of standard deviation sigma, peak below 1. Energies are means over one
/// exact period (4000 samples: exact for these trigonometric polynomials).
#[test]
fn simulated_coriolis_ratio_is_far_below_eq28_and_near_the_stationary_estimate() {
    let sigma = 0.25;
    let lines = 80;
    let a = S / 2.0;
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    let mut uniform = || {
        // xorshift64*: phases for the test only.
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        (state.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    };
    let amp = sigma * (2.0 / lines as f64).sqrt();
    let phases: Vec<[f64; 3]> = (0..lines)
        .map(|_| {
            [
                uniform() * 2.0 * PI,
                uniform() * 2.0 * PI,
                uniform() * 2.0 * PI,
            ]
        })
        .collect();
    let n = 4000;
    let (mut e1, mut e2, mut peak) = (0.0, 0.0, 0.0f64);
    for s in 0..n {
        let t = s as f64 / n as f64;
        let mut pos = [0.0; 3];
        let mut vel = [0.0; 3];
        let mut acc = [0.0; 3];
        for (k, ph) in phases.iter().enumerate() {
            let om = 2.0 * PI * (k + 1) as f64;
            for c in 0..3 {
                let th = om * t + ph[c];
                pos[c] += amp * th.cos();
                vel[c] += -amp * om * th.sin();
                acc[c] += -amp * om * om * th.cos();
            }
        }
        peak = peak.max(pos.iter().fold(0.0f64, |m, v| m.max(v.abs())));
        let d = [L + a * pos[0], a * pos[1], a * pos[2]];
        let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let v = [d[0] / len, d[1] / len, d[2] / len];
        let pd = [a * vel[0], a * vel[1], a * vel[2]];
        let pdd = [a * acc[0], a * acc[1], a * acc[2]];
        let v_pd: f64 = (0..3).map(|c| v[c] * pd[c]).sum();
        let vdot: Vec<f64> = (0..3).map(|c| (pd[c] - v[c] * v_pd) / len).collect();
        let meas: f64 = (0..3).map(|c| v[c] * pdd[c]).sum();
        let cor: f64 = (0..3).map(|c| vdot[c] * pd[c]).sum();
        e1 += meas * meas;
        e2 += cor * cor;
    }
    assert!(
        peak < 1.0,
        "x, y, z must stay in (-1, 1) as the Appendix assumes: {peak}"
    );
    let ratio = e2 / e1;
    let bound = energy_ratio_bound(L, S, 2.0 * PI * 80.0, sigma).unwrap();
    let stationary = energy_ratio_stationary(L, S, sigma).unwrap();
    assert!(ratio < bound, "{ratio} vs bound {bound}");
    assert!(
        ratio < 1e-3 * bound,
        "the bound is loose by > 1000x: {ratio} vs {bound}"
    );
    assert!(
        (ratio / stationary - 1.0).abs() < 0.3,
        "simulated {ratio:e} vs stationary estimate {stationary:e}"
    );
}
