//! The streaming simulator ([`Simulator`], `SimulateOptions::simulator`) fed in blocks of
//! uneven sizes gives the record of the batch `simulate`, bit for bit, with real and ideal
//! sensors, on both plants; a non-finite command is refused naming channel and sample.

use flexhex::reference::{uw, uw_chain};
use flexhex::sim::{PlantKind, SimError, SimSample, SimulateOptions, simulate};

fn excitation(n: usize) -> Vec<Vec<f64>> {
    (0..6)
        .map(|i| {
            (0..n)
                .map(|k| 3.0 * ((k as f64) * (0.013 + 0.004 * i as f64)).sin())
                .collect()
        })
        .collect()
}

fn check(opts: &SimulateOptions) {
    let hex = uw();
    let n = 1500;
    let fm = excitation(n);
    let mut truth = Vec::new();
    let rec = simulate(&hex, &fm, opts, |_, _, out| truth.push(*out)).unwrap();
    let mut sim = opts.simulator(&hex).unwrap();
    let rows: Vec<[f64; 6]> = (0..n).map(|k| std::array::from_fn(|i| fm[i][k])).collect();
    let (mut k0, mut out, mut block) = (0, Vec::<SimSample>::new(), 1);
    while k0 < n {
        let k1 = (k0 + block).min(n);
        sim.step_block(&rows[k0..k1], &mut out).unwrap();
        assert_eq!(out.len(), k1 - k0);
        for (j, s) in out.iter().enumerate() {
            let k = k0 + j;
            assert_eq!(s.t.to_bits(), rec.t[k].to_bits(), "t at {k}");
            for i in 0..6 {
                assert_eq!(s.fb[i].to_bits(), rec.fb[i][k].to_bits(), "fb{i} at {k}");
                assert_eq!(s.acc[i].to_bits(), rec.acc[i][k].to_bits(), "acc{i} at {k}");
                let fm_rec = rec.fm.as_ref().unwrap();
                assert_eq!(s.fm[i].to_bits(), fm_rec[i][k].to_bits(), "fm{i} at {k}");
            }
            assert_eq!(s.truth, truth[k], "truth at {k}");
        }
        k0 = k1;
        block = block * 3 + 1; // 1, 4, 13, 40, ... uneven blocks
    }
    assert_eq!(sim.samples(), n);
    assert_eq!(Some(*sim.clips()), rec.clips);
}

#[test]
fn simulator_blocks_equal_simulate_nonlinear_real_sensors() {
    check(&SimulateOptions::new(uw_chain()));
}

#[test]
fn simulator_blocks_equal_simulate_nonlinear_ideal_no_gravity() {
    let mut o = SimulateOptions::new(uw_chain());
    o.ideal_sensors = true;
    o.gravity_u = Some(nalgebra::Vector3::zeros());
    o.substeps = Some(2);
    check(&o);
}

#[test]
fn simulator_blocks_equal_simulate_linear() {
    let mut o = SimulateOptions::new(uw_chain());
    o.plant = PlantKind::Linear;
    o.seed = 9;
    check(&o);
}

#[test]
fn simulator_refuses_a_non_finite_command_naming_it() {
    let mut sim = SimulateOptions::new(uw_chain()).simulator(&uw()).unwrap();
    let mut s = SimSample::default();
    sim.step(&[0.0; 6], &mut s).unwrap();
    let e = sim
        .step(&[0.0, 0.0, f64::NAN, 0.0, 0.0, 0.0], &mut s)
        .unwrap_err();
    assert!(
        matches!(&e, SimError::Excitation(m) if m.contains("channel 3 sample 1")),
        "{e}"
    );
}
