//! The `uw` preset reproduces the joint-space mass-inertia matrix printed in Chen 2001
//! Sec. 3.4 to within 0.001 in every entry (issue acceptance 1).

use flexhex::model::JointSpaceModel;
use flexhex::reference;

#[test]
fn uw_mp_matches_chen2001_sec3_4_within_1e_3() {
    let m = JointSpaceModel::new(&reference::uw()).unwrap();
    let printed = reference::chen2001_mp();
    let err = (m.mp - printed).amax();
    println!("max |Mp - printed| = {err:.6}");
    assert!(err < 1e-3, "max entry error {err}\n{}", m.mp);
}

#[test]
fn uw_mp_is_spd_with_parallel_pair_structure() {
    let m = JointSpaceModel::new(&reference::uw()).unwrap();
    // Parallel pairs (1,4), (2,5), (3,6) carry the largest coupling (1.798 in the paper).
    for (i, j) in [(0, 3), (1, 4), (2, 5)] {
        assert!((m.mp[(i, j)] - 1.798).abs() < 1e-3);
    }
    flexhex::model::check_spd("Mp", &m.mp).unwrap();
}
