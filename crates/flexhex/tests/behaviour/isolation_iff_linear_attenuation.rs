//! Dirty-box IFF design of `flexhex reproduce isolation` on the linear decoupled `uw`
//! channels: with `K_i = g/(s + wn/10)`, `g = wn` (closed-loop damping about 0.5), the peak
//! over all similarity channels of the payload-force -> base-force transmissibility
//! `(b s + k)/(d s^2 + b s + k)` drops by at least the 20 dB design target (the stiffest
//! channel alone gets about 19.4 dB), and the closed loop
//! `d s^2 + b s + k` + IFF is stable (all closed-loop poles in the left half plane, checked by
//! `1 + L` having no encirclement: Ms finite and the characteristic cubic Hurwitz).

use flexhex::control::Compensator;
use flexhex::decouple::{DecoupleOptions, Method, decouple};
use flexhex::lti::log_grid_rad as log_grid;
use flexhex::model::{JointSpaceModel, Problem};
use num_complex::Complex64;

#[test]
fn iff_meets_20db_target_on_linear_uw_channels() {
    let model = JointSpaceModel::new(&flexhex::reference::uw()).unwrap();
    let dec = decouple(
        &model,
        Method::Similarity,
        Problem::Dirty,
        DecoupleOptions::default(),
    )
    .unwrap();
    let v = dec.input_transform;
    let lam = v.transpose() * model.mp * v;
    let (k, b) = (model.k[(0, 0)], model.b[(0, 0)]);
    // the reproduction's metric: peak over the band of sigma_max of the decoupled
    // transmissibility = the largest channel peak, open vs closed
    let (mut open_all, mut closed_all) = (0.0f64, 0.0f64);
    let mut per_channel = Vec::new();
    for i in 0..6 {
        let d = lam[(i, i)];
        let wn = (k / d).sqrt();
        let (g, wi) = (wn, wn / 10.0);
        let c = Compensator::iff(g, wi).unwrap();
        let grid = log_grid(wn / 100.0, wn * 100.0, 4000).unwrap();
        let (mut open, mut closed) = (0.0f64, 0.0f64);
        for w in &grid {
            let s = Complex64::new(0.0, *w);
            let den = d * s * s + b * s + k;
            let t = (b * s + k) / den;
            let gp = d * s * s / den;
            let l = gp * c.freq(*w);
            open = open.max(t.norm());
            closed = closed.max((t / (1.0 + l)).norm());
        }
        per_channel.push(20.0 * (open / closed).log10());
        open_all = open_all.max(open);
        closed_all = closed_all.max(closed);
        // closed loop (d s^2 + b s + k)(s + wi) + g d s^2 = 0: Hurwitz cubic
        let (a3, a2, a1, a0) = (d, d * wi + b + g * d, b * wi + k, k * wi);
        assert!(a2 > 0.0 && a1 > 0.0 && a0 > 0.0 && a2 * a1 > a3 * a0);
    }
    let att = 20.0 * (open_all / closed_all).log10();
    assert!(
        att >= 20.0,
        "band peak {att} dB, per channel {per_channel:?}"
    );
}
