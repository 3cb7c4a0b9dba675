//! The nonlinear rigid-body plant against the linear joint-space model (issue 4 acceptance 1):
//! at 1e-6 m amplitude the nonlinear plant's FRF (base forces and strut-axis accelerations
//! from each motor force) matches the linear model's within 0.1 dB over 1-500 Hz, and its
//! Cartesian mass matrix maps to `Mp` (Chen 2001 eq. 1.10) at home.
//!
//! Method: a periodic multisine (period N = 5000 samples = 1 s, lines on exact DFT bins) on
//! one motor at a time, both plants started in the linear model's periodic steady state, one
//! period simulated, DFT at the exact lines. The reference is the sampled-data (zero-order
//! hold) response of the linear model, `C (zI - Ad)^-1 Bd + D` with `C`, `D` from
//! `JointSpaceModel::state_space` and `Ad`, `Bd` from the ZOH; the continuous
//! `frequency_response(Problem::Dirty)` is compared too (it differs by the DAC's hold).

use crate::common::nonlinear_config;
use flexhex::model::{JointSpaceModel, Problem};
use flexhex::sim::{LinearPlant, NonlinearConfig, NonlinearPlant, Plant, PlantInput, PlantOutput};
use flexhex::spatial::{join, pose_from_chi, split};
use flexhex::{Matrix6, Vector6, reference};
use nalgebra::{Complex, DMatrix, DVector};
use std::f64::consts::PI;

const N: usize = 5000;
const FS: f64 = 5000.0;
const LINES_HZ: [usize; 25] = [
    1, 2, 3, 5, 7, 10, 15, 20, 25, 30, 33, 36, 40, 45, 50, 60, 70, 80, 100, 130, 160, 200, 300,
    400, 500,
];

type C64 = Complex<f64>;

fn cexp(x: f64) -> C64 {
    C64::new(x.cos(), x.sin())
}

/// Discrete FRF `C (zI - Ad)^-1 Bd + D` (all 24 outputs x 18 inputs) at `f` Hz.
fn discrete_frf(
    ad: &DMatrix<f64>,
    bd: &DMatrix<f64>,
    c: &DMatrix<f64>,
    d: &DMatrix<f64>,
    f: f64,
) -> DMatrix<C64> {
    let z = cexp(2.0 * PI * f / FS);
    let m = DMatrix::<C64>::identity(12, 12) * z - ad.map(|x| C64::new(x, 0.0));
    let x = m.lu().solve(&bd.map(|x| C64::new(x, 0.0))).unwrap();
    c.map(|x| C64::new(x, 0.0)) * x + d.map(|x| C64::new(x, 0.0))
}

struct Sim {
    /// Per line: 12 x 6 complex (6 base forces then 6 accelerations from the driven motor).
    h: Vec<[[C64; 12]; 6]>,
}

/// Figures of one comparison.
struct Figures {
    /// Max |dB| nonlinear vs the ZOH linear model, entries within 40 dB of the column max.
    db: f64,
    /// Max complex error / column norm, nonlinear vs the ZOH linear model.
    rel: f64,
    /// Same for the linear plant itself (checks the method).
    lin_rel: f64,
    /// Max |dB| nonlinear vs the continuous `frequency_response(Dirty)`.
    cont_db: f64,
    /// Peak strut extension (m).
    max_ext: f64,
}

fn compare(gravity: bool) -> Figures {
    let hex = reference::uw();
    let model = JointSpaceModel::new(&hex).unwrap();
    let dt = 1.0 / FS;
    let mut lin = LinearPlant::new(&hex, dt).unwrap();
    let cfg = nonlinear_config(gravity);
    let mut nl = NonlinearPlant::new(&hex, cfg).unwrap();
    let ss = model.state_space().unwrap();
    let (ad_s, bd_s) = lin.discrete_matrices();
    let ad = DMatrix::from_fn(12, 12, |r, c| ad_s[(r, c)]);
    let bd = DMatrix::from_fn(12, 18, |r, c| bd_s[(r, c)]);
    let jinv = model.jacobian.try_inverse().unwrap();
    let quiet = model
        .frequency_response(Problem::Quiet, &LINES_HZ.map(|f| f as f64))
        .unwrap();
    let href: Vec<DMatrix<C64>> = LINES_HZ
        .iter()
        .map(|&f| discrete_frf(&ad, &bd, &ss.c, &ss.d, f as f64))
        .collect();

    let zero = [[C64::new(0.0, 0.0); 12]; 6];
    let mut results_nl = Sim {
        h: vec![zero; LINES_HZ.len()],
    };
    let mut results_lin = Sim {
        h: vec![zero; LINES_HZ.len()],
    };
    let mut max_ext: f64 = 0.0;
    for j in 0..6 {
        // Amplitudes: each line alone would move a strut by at most 1e-6 / nlines.
        let nl_lines = LINES_HZ.len() as f64;
        let amp: Vec<f64> = (0..LINES_HZ.len())
            .map(|m| {
                let col_max = (0..6).map(|i| quiet[m][(i, j)].norm()).fold(0.0, f64::max);
                1e-6 / (nl_lines * col_max)
            })
            .collect();
        let phase: Vec<f64> = (0..LINES_HZ.len())
            .map(|m| PI * (m * (m + 1)) as f64 / nl_lines)
            .collect();
        // Periodic steady state of the discrete linear model: x[0] = Re sum X_m.
        let mut x0 = DVector::<f64>::zeros(12);
        for (m, &f) in LINES_HZ.iter().enumerate() {
            let z = cexp(2.0 * PI * f as f64 / FS);
            let mm = DMatrix::<C64>::identity(12, 12) * z - ad.map(|x| C64::new(x, 0.0));
            let b = bd.column(j).map(|x| C64::new(x, 0.0)) * (cexp(phase[m]) * amp[m]);
            let xm = mm.lu().solve(&b).unwrap();
            x0 += xm.map(|c| c.re);
        }
        let xs = nalgebra::SVector::<f64, 12>::from_fn(|r, _| x0[r]);
        lin.reset();
        lin.set_state(&xs);
        nl.reset();
        let l0 = Vector6::from_fn(|r, _| x0[r]);
        let ld0 = Vector6::from_fn(|r, _| x0[6 + r]);
        let chi = jinv * l0;
        let chid = jinv * ld0;
        let home = hex.home_bp;
        let step = pose_from_chi(&chi);
        let pose = flexhex::spatial::Pose::from_parts(
            (home.translation.vector + step.translation.vector).into(),
            step.rotation * home.rotation,
        );
        let (w, v) = split(&chid);
        nl.set_state(&pose, &join(&w, &v));

        let mut acc_nl = vec![[C64::new(0.0, 0.0); 12]; LINES_HZ.len()];
        let mut acc_lin = vec![[C64::new(0.0, 0.0); 12]; LINES_HZ.len()];
        let mut input = PlantInput::default();
        let mut out_nl = PlantOutput::default();
        let mut out_lin = PlantOutput::default();
        for k in 0..N {
            let mut u = 0.0;
            for (m, &f) in LINES_HZ.iter().enumerate() {
                u += amp[m] * (2.0 * PI * (f * k) as f64 / N as f64 + phase[m]).cos();
            }
            input.f_m = Vector6::zeros();
            input.f_m[j] = u;
            nl.step(&input, &mut out_nl).unwrap();
            lin.step(&input, &mut out_lin).unwrap();
            max_ext = max_ext.max(out_nl.extension.amax());
            for (m, &f) in LINES_HZ.iter().enumerate() {
                let e = cexp(-2.0 * PI * ((f * k) % N) as f64 / N as f64);
                for i in 0..6 {
                    acc_nl[m][i] += e * out_nl.f_b[i];
                    acc_nl[m][6 + i] += e * out_nl.acc[i];
                    acc_lin[m][i] += e * out_lin.f_b[i];
                    acc_lin[m][6 + i] += e * out_lin.acc[i];
                }
            }
        }
        for m in 0..LINES_HZ.len() {
            let u = cexp(phase[m]) * amp[m] * (N as f64 / 2.0);
            for r in 0..12 {
                results_nl.h[m][j][r] = acc_nl[m][r] / u;
                results_lin.h[m][j][r] = acc_lin[m][r] / u;
            }
        }
    }
    assert!(
        max_ext < 1.5e-6 && max_ext > 1e-7,
        "amplitude {max_ext:e} m"
    );

    // Compare: rows 0..6 base forces (state-space outputs 12..18), rows 6..12 accelerations
    // (state-space outputs 6..12). dB error on entries within 40 dB of the column's largest;
    // complex error relative to the column's norm everywhere.
    let dirty = model
        .frequency_response(Problem::Dirty, &LINES_HZ.map(|f| f as f64))
        .unwrap();
    let mut worst_db: f64 = 0.0;
    let mut worst_rel: f64 = 0.0;
    let mut worst_lin_rel: f64 = 0.0;
    let mut worst_cont_db: f64 = 0.0;
    for m in 0..LINES_HZ.len() {
        for j in 0..6 {
            let reference = |r: usize| {
                let row = if r < 6 { 12 + r } else { r };
                href[m][(row, j)]
            };
            for block in [0usize, 6] {
                let col_norm = (block..block + 6)
                    .map(|r| reference(r).norm_sqr())
                    .sum::<f64>()
                    .sqrt();
                let col_max = (block..block + 6)
                    .map(|r| reference(r).norm())
                    .fold(0.0, f64::max);
                for r in block..block + 6 {
                    let want = reference(r);
                    let got = results_nl.h[m][j][r];
                    worst_rel = worst_rel.max((got - want).norm() / col_norm);
                    worst_lin_rel =
                        worst_lin_rel.max((results_lin.h[m][j][r] - want).norm() / col_norm);
                    if want.norm() > 0.01 * col_max {
                        let db = 20.0 * (got.norm() / want.norm()).log10();
                        worst_db = worst_db.max(db.abs());
                    }
                }
            }
            // The continuous FRF (no hold), base forces.
            for i in 0..6 {
                let c = dirty[m][(i, j)];
                let col_max = (0..6).map(|r| dirty[m][(r, j)].norm()).fold(0.0, f64::max);
                if c.norm() > 0.01 * col_max {
                    let db = 20.0 * (results_nl.h[m][j][i].norm() / c.norm()).log10();
                    worst_cont_db = worst_cont_db.max(db.abs());
                }
            }
        }
    }
    Figures {
        db: worst_db,
        rel: worst_rel,
        lin_rel: worst_lin_rel,
        cont_db: worst_cont_db,
        max_ext,
    }
}

#[test]
fn nonlinear_matches_linear_frf_at_1um_within_0_1_db() {
    // Gravity off: the linear model is then the exact linearization at home.
    let f = compare(false);
    println!(
        "gravity off: nonlinear vs ZOH linear model: max |dB| {:.2e} (entries within 40 dB of the \
         column max), max complex error / column norm {:.2e}; linear plant vs its own FRF {:.2e}; \
         nonlinear vs continuous frequency_response(Dirty): max |dB| {:.3}; peak extension {:.2e} m",
        f.db, f.rel, f.lin_rel, f.cont_db, f.max_ext
    );
    assert!(
        f.max_ext < 1.5e-6 && f.max_ext > 1e-7,
        "amplitude {:e} m",
        f.max_ext
    );
    assert!(
        f.lin_rel < 1e-8,
        "linear plant vs discrete FRF {:e}",
        f.lin_rel
    );
    assert!(f.db < 0.1, "nonlinear vs linear {} dB", f.db);
    assert!(f.rel < 0.0116, "nonlinear vs linear relative {}", f.rel);
}

/// The joint-space stiffness `K_eff` of the nonlinear plant at home, by central differences of
/// its accelerometer outputs: displacing the struts by `dl` (through `chi = J^-1 dl`) at rest
/// gives `p_s'' = -Mp^-1 K_eff dl`.
fn stiffness_from_plant(gravity: bool) -> Matrix6 {
    let hex = reference::uw();
    let model = JointSpaceModel::new(&hex).unwrap();
    let jinv = model.jacobian.try_inverse().unwrap();
    let cfg = nonlinear_config(gravity);
    let mut nl = NonlinearPlant::new(&hex, cfg).unwrap();
    let h = 1e-7;
    let mut a = Matrix6::zeros();
    for j in 0..6 {
        let mut acc = [Vector6::zeros(); 2];
        for (n, sign) in [1.0, -1.0].iter().enumerate() {
            let mut dl = Vector6::zeros();
            dl[j] = sign * h;
            let chi = jinv * dl;
            let step = pose_from_chi(&chi);
            let home = hex.home_bp;
            let pose = flexhex::spatial::Pose::from_parts(
                (home.translation.vector + step.translation.vector).into(),
                step.rotation * home.rotation,
            );
            nl.reset();
            nl.set_state(&pose, &Vector6::zeros());
            let mut out = PlantOutput::default();
            nl.step(&PlantInput::default(), &mut out).unwrap();
            acc[n] = out.acc;
        }
        a.set_column(j, &(-(acc[0] - acc[1]) / (2.0 * h)));
    }
    let k = model.mp * a;
    (k + k.transpose()) * 0.5
}

#[test]
fn natural_frequencies_gravity_off_match_model_and_gravity_preload_shifts_them() {
    // Gravity off, the nonlinear plant linearized at home is the joint-space model: same
    // stiffness K, same natural frequencies. Gravity on, the struts carry a static compression
    // T_i (about 42 N) and the strut weights act at the joints: rotating a preloaded strut adds
    // a lateral stiffness of order -T/L (about -1e-3 of k), which Chen 2001 Sec. 1.2 drops.
    let hex = reference::uw();
    let model = JointSpaceModel::new(&hex).unwrap();
    let f0 = model.modes().unwrap().natural_frequencies_hz;
    let mut figures = Vec::new();
    for gravity in [false, true] {
        let k_eff = stiffness_from_plant(gravity);
        let mut m = model.clone();
        m.k = k_eff;
        let f = m.modes().unwrap().natural_frequencies_hz;
        let shift: Vec<f64> = (0..6).map(|i| f[i] / f0[i] - 1.0).collect();
        let k_err = (k_eff - model.k).amax() / model.k.amax();
        println!(
            "gravity {gravity}: |K_eff - K| / k = {k_err:.2e}; natural frequencies {:.4?} Hz \
             (model {:.4?}), relative shifts {:?}",
            f,
            f0,
            shift.iter().map(|x| format!("{x:.2e}")).collect::<Vec<_>>()
        );
        // What the stiffness change does to the dirty-box FRF (diagonal entries), 1-500 Hz.
        let grid: Vec<f64> = (0..2000)
            .map(|n| 10f64.powf(n as f64 * 2.7 / 1999.0))
            .collect();
        let h0 = model.frequency_response(Problem::Dirty, &grid).unwrap();
        let h1 = m.frequency_response(Problem::Dirty, &grid).unwrap();
        let mut worst_db: f64 = 0.0;
        for (a, b) in h0.iter().zip(&h1) {
            for i in 0..6 {
                worst_db =
                    worst_db.max((20.0 * (b[(i, i)].norm() / a[(i, i)].norm()).log10()).abs());
            }
        }
        println!(
            "gravity {gravity}: dirty-box diagonal FRF change, max |dB| over 1-500 Hz {worst_db:.3}"
        );
        figures.push((k_err, shift.iter().fold(0.0f64, |a, s| a.max(s.abs()))));
    }
    assert!(
        figures[0].0 < 1e-6,
        "gravity off stiffness {:e}",
        figures[0].0
    );
    assert!(
        figures[0].1 < 1e-6,
        "gravity off frequencies {:e}",
        figures[0].1
    );
    assert!(
        figures[1].0 > 1e-4 && figures[1].0 < 1e-2,
        "gravity on stiffness change {:e}",
        figures[1].0
    );
}

#[test]
fn cartesian_mass_matrix_maps_to_mp_eq_1_10() {
    // J^-T (Mx + J^T Ms J) J^-1 = Mp at home (in {U} = {B} axes, base at rest at identity).
    for hex in [reference::uw(), reference::cubic()] {
        let model = JointSpaceModel::new(&hex).unwrap();
        let plant = NonlinearPlant::new(&hex, NonlinearConfig::default()).unwrap();
        let jinv: Matrix6 = model.jacobian.try_inverse().unwrap();
        let mp = jinv.transpose() * plant.mass_matrix() * jinv;
        let err = (mp - model.mp).amax();
        assert!(err < 1e-12 * model.mp.amax(), "{}: {err:e}", hex.name);
    }
}
