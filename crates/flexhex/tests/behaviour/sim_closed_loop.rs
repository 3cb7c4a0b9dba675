//! `sim::closed_loop`: the open loop (no controller) records exactly the plant's response to
//! the disturbance it applied (stepping the plant by hand with the recorded wrench gives the
//! same base forces); a constant command reaches the plant through the DAC one sample late
//! (Chen & McInroy Sec. V timing); a plant at another rate than the chain is refused.

use flexhex::Vector6;
use flexhex::sim::{
    ClosedLoopConfig, Feedback, LinearPlant, Plant, PlantInput, PlantOutput, SimError,
    UW_SAMPLE_RATE_HZ, WhiteWrench, closed_loop,
};

fn plant() -> LinearPlant {
    LinearPlant::new(&flexhex::reference::uw(), 1.0 / UW_SAMPLE_RATE_HZ).unwrap()
}

const CFG: ClosedLoopConfig = ClosedLoopConfig {
    samples: 500,
    feedback: Feedback::BaseForce,
    noise_seed: 3,
};

#[test]
fn open_loop_records_the_plant_response_to_the_applied_wrench() {
    let mut p = plant();
    let mut d = WhiteWrench::new(0.05, 0.5, 7);
    let run = closed_loop(&mut p, &flexhex::reference::uw_chain(), &mut d, None, &CFG).unwrap();
    assert!(run.completed);
    assert_eq!(run.inputs.len(), 6);
    assert_eq!(run.outputs[0].len(), 500);
    assert_eq!(run.max_abs_command_n, 0.0);
    // torques are 10x smaller than forces
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
    assert!(rms(&run.inputs[0]) < 0.1 && rms(&run.inputs[3]) > 0.3);
    let mut q = plant();
    let mut input = PlantInput {
        base: q.rest_base(),
        ..PlantInput::default()
    };
    let mut out = PlantOutput::default();
    for k in 0..500 {
        input.wrench_e = Vector6::from_fn(|i, _| run.inputs[i][k]);
        q.step(&input, &mut out).unwrap();
        for i in 0..6 {
            assert_eq!(out.f_b[i], run.outputs[i][k], "strut {i} sample {k}");
        }
    }
}

#[test]
fn a_constant_command_goes_through_the_dac_one_sample_late() {
    let chain = flexhex::reference::uw_chain();
    let mut p = plant();
    let mut d = WhiteWrench::new(0.0, 0.0, 1);
    let mut ctl = |_: &Vector6| Vector6::repeat(1.234_567);
    let run = closed_loop(&mut p, &chain, &mut d, Some(&mut ctl), &CFG).unwrap();
    let dac = chain.dac.apply(1.234_567).0;
    assert!(dac != 1.234_567 && (dac - 1.234_567).abs() <= chain.dac.step() / 2.0);
    assert_eq!(run.max_abs_command_n, dac);
    // f_b = f_m - K (l - l_0) - B l': zero at the first sample (zero command), then the
    // feedthrough of the quantized command
    assert_eq!(run.outputs[0][0], 0.0);
    assert!(
        (run.outputs[0][1] - dac).abs() < 1e-9,
        "{}",
        run.outputs[0][1]
    );
}

#[test]
fn a_plant_at_another_rate_is_refused() {
    let mut p = LinearPlant::new(&flexhex::reference::uw(), 1e-3).unwrap();
    let mut d = WhiteWrench::new(0.0, 0.0, 1);
    let e = closed_loop(&mut p, &flexhex::reference::uw_chain(), &mut d, None, &CFG).unwrap_err();
    assert!(matches!(e, SimError::SampleRate { .. }), "{e}");
}
