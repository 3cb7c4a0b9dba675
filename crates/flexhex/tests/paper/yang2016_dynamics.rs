//! Independent checks of the Yang 2016 Kane dynamics (eqs. 29-61): energy conservation of
//! the forward simulation, the mass matrix from the kinetic energy of the 13 bodies, the
//! Sec. 5 / Fig. 8 co-simulation, and the linearized modes against the FEM of Fig. 6.

#![allow(clippy::needless_range_loop)]

use flexhex::Vector6;
use flexhex::mvs::Mechanism;
use flexhex::mvs::energy::{mass_matrix_from_energy, total_energy};
use flexhex::mvs::forward::{MvsState, simulate};
use flexhex::mvs::kane::mass_matrix;
use flexhex::mvs::modes::linear_modes;
use flexhex::reference::yang2016;

fn mech() -> Mechanism {
    Mechanism::new(&yang2016::params()).unwrap()
}

/// (a) No input, no damping: T + V conserved within 1e-6 relative over 10 s (RK4, 10 kHz),
/// from a large initial displacement and velocity so that the nonlinear terms matter.
#[test]
fn eq61_energy_conserved_10s_free_motion() {
    let m = mech();
    let x0 = MvsState {
        q: Vector6::new(1e-3, -0.8e-3, 0.5e-3, 5e-3, -4e-3, 6e-3),
        qd: Vector6::new(0.02, 0.01, -0.015, 0.2, 0.1, -0.3),
    };
    let e0 = total_energy(&m, &x0.q, &x0.qd).unwrap();
    let mut worst = 0.0f64;
    simulate(
        &m,
        &x0,
        0.0,
        1e-4,
        100_000,
        |_| Vector6::zeros(),
        |_, x| {
            let e = total_energy(&m, &x.q, &x.qd).unwrap();
            worst = worst.max(((e - e0) / e0).abs());
        },
    )
    .unwrap();
    println!("energy {e0:.6e} J, worst relative drift over 10 s: {worst:.3e}");
    assert!(worst < 1e-6, "relative energy drift {worst:e}");
}

/// (b) M(q) from Kane (eq. 61) equals M(q) from the kinetic energy of the 13 bodies with
/// velocity Jacobians by central differences of body positions and orientations (the rod
/// frame from the Hooke-joint angles of eqs. 37-41).
///
/// The energy path gives the rod its true Hooke-joint rotation, which spins about the rod
/// axis at `Q1' sin Q2`; Kane's eq. (17) assumes no spin. With the rod's axial inertia set
/// to zero the two models coincide and must agree to differencing accuracy at any pose;
/// with Table 2's `I_sizz` they differ by `I_sizz (sin Q2 grad Q1)^2`, second order in the
/// joint angles: below 1e-6 relative for poses up to 2 mm / 20 mrad.
#[test]
fn eq61_mass_matrix_equals_kinetic_energy_hessian() {
    let poses = [
        Vector6::zeros(),
        Vector6::new(2e-5, -1e-5, 1.5e-5, 1e-4, -2e-4, 1.5e-4),
        Vector6::new(2e-3, -1e-3, 1.5e-3, 0.01, -0.02, 0.015),
        Vector6::new(-3e-3, 2e-3, -2e-3, -0.03, 0.01, -0.04),
    ];
    let mut no_spin = yang2016::params();
    no_spin.rod_inertia_axial = 0.0;
    let m0 = Mechanism::new(&no_spin).unwrap();
    let m = mech();
    for (k, q) in poses.iter().enumerate() {
        let rel = |mm: &Mechanism| {
            let mk = mass_matrix(mm, q).unwrap();
            let me = mass_matrix_from_energy(mm, q, 1e-6).unwrap();
            (mk - me).norm() / mk.norm()
        };
        let (r0, r) = (rel(&m0), rel(&m));
        println!("pose {k}: rel. difference {r0:.3e} (I_sizz = 0), {r:.3e} (Table 2)");
        assert!(r0 < 1e-8, "pose {k}: {r0:e}");
        if k < 3 {
            assert!(r < 1e-6, "pose {k}: {r:e}");
        }
    }
}

#[test]
fn fig6_linear_modes_within_7_percent_of_fem() {
    let modes = linear_modes(&mech()).unwrap();
    for k in 0..6 {
        let f = modes.natural_frequencies_hz[k];
        let dev = (f - yang2016::FEM_FIG6_HZ[k]) / yang2016::FEM_FIG6_HZ[k] * 100.0;
        println!(
            "mode {}: {f:.3} Hz (FEM {:.2}), {dev:+.2} %, dominant {}",
            k + 1,
            yang2016::FEM_FIG6_HZ[k],
            modes.dominant_label(k)
        );
    }
    println!("M0 = {}", modes.mass);
    println!("K0 = {}", modes.stiffness);
    for k in 0..6 {
        let f = modes.natural_frequencies_hz[k];
        assert!(
            ((f - yang2016::FEM_FIG6_HZ[k]) / yang2016::FEM_FIG6_HZ[k]).abs() < 0.07,
            "mode {k}: {f}"
        );
    }
}

/// (c) Sec. 5 / Fig. 8: inverse-dynamics forces every 1 ms, fed to the forward simulation
/// (RK4 at 10 kHz, forces linearly interpolated), reproduce the target accelerations within
/// 0.5 % of their peak over 1 s.
#[test]
fn sec5_fig8_cosimulation_reproduces_accelerations() {
    use flexhex::mvs::forward::cosimulate;
    let c = cosimulate(&mech(), &yang2016::sec5_trajectory(), 1.0, 1e-3, 10).unwrap();
    let rel = c.relative_error();
    println!("Fig. 8 relative errors (of peak): {:?}", rel.as_slice());
    for a in 0..6 {
        assert!(rel[a] < 5e-3, "axis {a}: {:e}", rel[a]);
    }
}
