//! Loop margins against python-control's `stability_margins` (polynomial method) and
//! `bandwidth`, stored in tests/data/control/reference.json by make_reference.py.

use crate::control_common;
use control_common::*;
use flexhex::control::{margins, margins_from_samples};
use flexhex::lti::log_grid_rad as log_grid;

#[test]
fn margins_match_python_control() {
    let r = reference();
    let grid = log_grid(0.01, 1e5, 4000).unwrap();
    for lp in r["margins"].as_array().unwrap() {
        let name = lp["name"].as_str().unwrap();
        let p = plant(&lp["plant"]);
        let k = chain(&lp["comps"]);
        let l = |w: f64| p.freq(w) * k.freq(w);
        let m = margins(l, &grid).unwrap();
        let (gm, pm, sm, wpc, wgc, bw) = (
            num(&lp["gm"]),
            num(&lp["pm"]),
            num(&lp["sm"]),
            num(&lp["wpc"]),
            num(&lp["wgc"]),
            num(&lp["bandwidth"]),
        );
        if gm.is_infinite() {
            assert!(m.gain_margin.is_infinite(), "{name}: gm {}", m.gain_margin);
            assert!(m.phase_crossover.is_none());
        } else {
            assert!(
                (m.gain_margin - gm).abs() <= 1e-9 * gm,
                "{name}: gm {} vs {gm}",
                m.gain_margin
            );
            let w = m.phase_crossover.unwrap();
            assert!((w - wpc).abs() <= 1e-9 * wpc, "{name}: wpc {w} vs {wpc}");
        }
        assert!(
            (m.phase_margin_deg - pm).abs() <= 1e-7,
            "{name}: pm {} vs {pm}",
            m.phase_margin_deg
        );
        let w = m.gain_crossover.unwrap();
        assert!((w - wgc).abs() <= 1e-9 * wgc, "{name}: wgc {w} vs {wgc}");
        // python-control's stability margin sm = min |1 + L| = 1/Ms
        assert!(
            (1.0 / m.peak_sensitivity - sm).abs() <= 1e-6 * sm,
            "{name}: 1/Ms {} vs sm {sm}",
            1.0 / m.peak_sensitivity
        );
        if bw.is_finite() {
            let b = m.bandwidth.unwrap();
            assert!((b - bw).abs() <= 1e-4 * bw, "{name}: bandwidth {b} vs {bw}");
        }
        // from samples (linear interpolation) on the same grid: close, not exact
        let vals: Vec<_> = grid.iter().map(|w| l(*w)).collect();
        let ms = margins_from_samples(&grid, &vals).unwrap();
        assert!(
            (ms.phase_margin_deg - pm).abs() < 0.05,
            "{name}: sampled pm {}",
            ms.phase_margin_deg
        );
    }
}
