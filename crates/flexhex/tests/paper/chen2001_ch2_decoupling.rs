//! Static decoupling on the `uw` and `cubic` presets (Chen 2001 Chapter 2; issue acceptance
//! 2 and 3).

use flexhex::decouple::{DecoupleOptions, Method, coupling, decouple};
use flexhex::lti::log_grid_hz;
use flexhex::model::{JointSpaceModel, Problem};
use flexhex::reference;

/// The plant decoupled by `method` (default options) for `problem`, at `f` (Hz).
fn response(
    m: &JointSpaceModel,
    method: Method,
    problem: Problem,
    f: &[f64],
) -> flexhex::lti::FreqResponse {
    let d = decouple(m, method, problem, DecoupleOptions::default()).unwrap();
    d.decoupled_response(m, f).unwrap()
}

fn max_offdiag_ratio(g: &flexhex::lti::FreqResponse) -> f64 {
    let mut worst: f64 = 0.0;
    for m in &g.h {
        let dmin = (0..6)
            .map(|i| m[(i, i)].norm())
            .fold(f64::INFINITY, f64::min);
        for i in 0..6 {
            for j in 0..6 {
                if i != j {
                    worst = worst.max(m[(i, j)].norm() / dmin);
                }
            }
        }
    }
    worst
}

#[test]
fn cubic_jtj_is_diagonal_at_home() {
    let m = JointSpaceModel::new(&reference::cubic()).unwrap();
    let jtj = m.jacobian.transpose() * m.jacobian;
    let scale = jtj.amax();
    for i in 0..6 {
        for j in 0..6 {
            if i != j {
                assert!(
                    jtj[(i, j)].abs() < 1e-12 * scale,
                    "J^T J[{i}][{j}] = {}",
                    jtj[(i, j)]
                );
            }
        }
    }
}

#[test]
fn eq2_13_and_eq2_23_uw_dirty_box_decoupled_to_1e_9_over_0_1_to_1000_hz() {
    let m = JointSpaceModel::new(&reference::uw()).unwrap();
    let f = log_grid_hz(0.1, 1000.0, 400).unwrap();
    for method in [Method::Congruence, Method::Similarity] {
        let g = response(&m, method, Problem::Dirty, &f);
        let r = max_offdiag_ratio(&g);
        println!("{}: max off-diagonal / diagonal = {r:.3e}", method.name());
        assert!(r < 1e-9, "{}: {r}", method.name());
    }
}

#[test]
fn eq2_20_uw_quiet_box_congruence_decoupled() {
    let m = JointSpaceModel::new(&reference::uw()).unwrap();
    let f = log_grid_hz(0.1, 1000.0, 200).unwrap();
    let r = max_offdiag_ratio(&response(&m, Method::Congruence, Problem::Quiet, &f));
    assert!(r < 1e-9, "{r}");
}

#[test]
fn eq2_34_jacobian_transpose_leaves_visible_coupling_on_uw() {
    let m = JointSpaceModel::new(&reference::uw()).unwrap();
    let f = log_grid_hz(30.0, 100.0, 100).unwrap();
    let c = coupling(&response(&m, Method::JacobianTranspose, Problem::Dirty, &f));
    let sep = c.mean_separation_db();
    println!(
        "J^T separation 30-100 Hz (dB): {sep:?}, RGA number {:.3}",
        c.mean_rga_number()
    );
    // Visible coupling: some channel has an off-diagonal term above 1 % (-40 dB) of its
    // diagonal, where an exact decoupler sits at round-off (below -180 dB). The design `uw`
    // is nearly balanced (centre of mass 12 mm off the cube centre), so the coupling is
    // moderate: it couples theta_x/T_y and theta_y/T_x (channels 1, 2 and 4, 5) and leaves
    // the z axis (3, 6) decoupled.
    assert!(sep.iter().any(|&s| s < 40.0), "{sep:?}");
    assert!(c.mean_rga_number() > 1e-3);
    // The same metric on the congruence-decoupled plant is enormous.
    let cc = coupling(&response(&m, Method::Congruence, Problem::Dirty, &f));
    assert!(
        cc.mean_separation_db().iter().all(|&s| s > 180.0),
        "{:?}",
        cc.mean_separation_db()
    );
}

#[test]
fn jacobian_transpose_is_exact_on_cubic() {
    // The conditions of Sec. 2.1 hold on the cubic preset, so J^T decouples it.
    let m = JointSpaceModel::new(&reference::cubic()).unwrap();
    let f = log_grid_hz(1.0, 500.0, 100).unwrap();
    let r = max_offdiag_ratio(&response(&m, Method::JacobianTranspose, Problem::Dirty, &f));
    assert!(r < 1e-9, "{r}");
}

#[test]
fn svd_decoupler_is_diagonal_at_its_frequency() {
    let m = JointSpaceModel::new(&reference::uw()).unwrap();
    let d = decouple(
        &m,
        Method::Svd { freq_hz: 60.0 },
        Problem::Dirty,
        DecoupleOptions::default(),
    )
    .unwrap();
    let g = d.decoupled_response(&m, &[60.0]).unwrap();
    let re = g.h[0].map(|z| z.re);
    let off = (0..6)
        .flat_map(|i| (0..6).filter(move |&j| j != i).map(move |j| (i, j)))
        .map(|(i, j)| re[(i, j)].abs())
        .fold(0.0, f64::max);
    assert!(off < 1e-9 * re.amax(), "{off}");
}
