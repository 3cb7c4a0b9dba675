//! The 3-D scene's mode motions (flexhex::model::scene) are the joint-space modes:
//! `J chi` is the Mp-normalized shape `v` up to one scale factor (Chen 2001 Sec. 1.2,
//! `dl = J dchi`), the largest payload joint displacement is 1 m, and each joint moves by
//! `theta x (p - c) + T`.
use flexhex::model::JointSpaceModel;
use flexhex::model::scene::scene;
use flexhex::reference;

#[test]
fn scene_modes_are_the_joint_space_modes_as_rigid_payload_motions() {
    for hex in [reference::uw(), reference::cubic()] {
        let s = scene(&hex).unwrap();
        let modes = JointSpaceModel::new(&hex).unwrap().modes().unwrap();
        assert_eq!(s.modes.len(), 6);
        for (k, m) in s.modes.iter().enumerate() {
            assert!((m.frequency_hz - modes.natural_frequencies_hz[k]).abs() < 1e-12);
            let v = modes.shapes.column(k);
            let i = (0..6)
                .max_by(|&a, &b| v[a].abs().total_cmp(&v[b].abs()))
                .unwrap();
            let ratio = m.strut_dl[i] / v[i];
            for j in 0..6 {
                assert!(
                    (m.strut_dl[j] - ratio * v[j]).abs() <= 1e-9 * m.strut_dl[i].abs(),
                    "{} mode {k} strut {j}",
                    hex.name
                );
            }
            let largest = m
                .joint_motion_b
                .iter()
                .map(|d| (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt())
                .fold(0.0, f64::max);
            assert!((largest - 1.0).abs() < 1e-12, "largest {largest}");
            let (th, t) = (
                nalgebra::Vector3::new(m.chi[0], m.chi[1], m.chi[2]),
                nalgebra::Vector3::new(m.chi[3], m.chi[4], m.chi[5]),
            );
            for (p, d) in s.payload_b.iter().zip(&m.joint_motion_b) {
                let r =
                    nalgebra::Vector3::new(p[0] - s.com_b[0], p[1] - s.com_b[1], p[2] - s.com_b[2]);
                let want = th.cross(&r) + t;
                for a in 0..3 {
                    assert!((d[a] - want[a]).abs() < 1e-12);
                }
            }
        }
    }
}
