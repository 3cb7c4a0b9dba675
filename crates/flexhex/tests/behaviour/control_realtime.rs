//! The real-time decoupled controller: step equals the batch SOS filter through the
//! transforms, anti-windup prevents windup (and the test fails without it), faults reset,
//! and `step` does not allocate (counted by a global allocator).

use flexhex::control::discrete::sosfilt;
use flexhex::control::{
    AntiWindup, Compensator, ControllerOptions, DecoupledController, DiscreteCompensator,
};
use flexhex::{Matrix6, Vector6};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;
thread_local! {
    // per thread: the test harness runs other tests (which allocate) concurrently
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
}
#[global_allocator]
static GLOBAL: Counting = Counting;

const DT: f64 = 2e-4;

fn transforms() -> (Matrix6, Matrix6) {
    // deterministic, well-conditioned, non-symmetric
    let t_y = Matrix6::from_fn(|i, j| {
        if i == j {
            1.0 + 0.1 * i as f64
        } else {
            0.05 * ((i * 7 + j * 3) % 5) as f64 - 0.1
        }
    });
    let t_u = Matrix6::from_fn(|i, j| {
        if i == j {
            0.8
        } else {
            0.03 * ((i * 5 + j * 11) % 7) as f64 - 0.09
        }
    });
    (t_y, t_u)
}

fn channels() -> [DiscreteCompensator; 6] {
    std::array::from_fn(|i| {
        let f = 1.0 + 0.2 * i as f64;
        Compensator::pid(2.0 * f, 40.0, 0.01, 2e-4)
            .unwrap()
            .then(&Compensator::lowpass2(3000.0 * f, 0.6).unwrap())
            .tustin(DT, None)
            .unwrap()
    })
}

fn input(k: usize) -> Vector6 {
    let t = k as f64 * DT;
    Vector6::from_fn(|i, _| {
        (2.0 * std::f64::consts::PI * (13.0 + 7.0 * i as f64) * t).sin() * 1e-3
            + if k > 50 { 1e-3 * i as f64 } else { 0.0 }
    })
}

#[test]
fn step_equals_batch_sos_filter() {
    let (t_y, t_u) = transforms();
    let ch = channels();
    let mut c =
        DecoupledController::<2>::new(&t_y, &t_u, &ch, ControllerOptions::default()).unwrap();
    let n = 600;
    let ys: Vec<Vector6> = (0..n).map(input).collect();
    let steps: Vec<Vector6> = ys.iter().map(|y| c.step(y)).collect();
    // batch: e = T_y (0 - y), per-channel sosfilt, then T_u
    let es: Vec<Vector6> = ys.iter().map(|y| t_y * (-y)).collect();
    let mut v = vec![Vector6::zeros(); n];
    for i in 0..6 {
        let e: Vec<f64> = es.iter().map(|e| e[i]).collect();
        let out = sosfilt(&ch[i].sections, &e);
        for (vk, o) in v.iter_mut().zip(out) {
            vk[i] = o;
        }
    }
    let mut scale = 0.0f64;
    let mut err = 0.0f64;
    for (s, vk) in steps.iter().zip(&v) {
        let u = t_u * vk;
        scale = scale.max(u.amax());
        err = err.max((s - u).amax());
    }
    assert!(scale > 1e-3, "trivial signal: {scale}");
    assert!(err <= 1e-12 * scale, "step vs batch: {err} (scale {scale})");
    assert_eq!(c.faults(), 0);
}

#[test]
fn step_does_not_allocate() {
    let (t_y, t_u) = transforms();
    let mut c = DecoupledController::<2>::new(
        &t_y,
        &t_u,
        &channels(),
        ControllerOptions {
            u_max: Vector6::repeat(0.01),
            anti_windup: AntiWindup::SaturatedFeedback,
        },
    )
    .unwrap();
    let ys: Vec<Vector6> = (0..1000).map(|k| input(k) * 100.0).collect();
    let before = ALLOCS.with(|c| c.get());
    let mut acc = 0.0;
    let mut saturated = 0;
    for y in &ys {
        acc += c.step(y).sum();
        saturated += usize::from(c.is_saturated());
    }
    let after = ALLOCS.with(|c| c.get());
    assert!(acc.is_finite());
    assert!(saturated > 0, "the saturation path was not exercised");
    assert_eq!(after - before, 0, "step allocated");
}

/// PI on an integrating plant x' = u, |u| <= 1, reference step 1: returns the overshoot
/// the time spent in saturation after x first reaches the reference, and the final error.
fn pi_step_response(aw: AntiWindup) -> (f64, usize, f64) {
    let ident = Matrix6::identity();
    let pi = Compensator::pid(4.0, 20.0, 0.0, 0.0)
        .unwrap()
        .tustin(1e-3, None)
        .unwrap();
    let ch: [DiscreteCompensator; 6] = std::array::from_fn(|_| pi.clone());
    let mut c = DecoupledController::<1>::new(
        &ident,
        &ident,
        &ch,
        ControllerOptions {
            u_max: Vector6::repeat(1.0),
            anti_windup: aw,
        },
    )
    .unwrap();
    c.set_reference(&Vector6::repeat(5.0));
    let mut x = Vector6::zeros();
    let mut peak = 0.0f64;
    let mut reached = false;
    let mut sat_after = 0;
    for _ in 0..20_000 {
        let u = c.step(&x);
        assert!(u.amax() <= 1.0 + 1e-15);
        x += u * 1e-3;
        peak = peak.max(x[0]);
        if x[0] >= 5.0 {
            reached = true;
        }
        if reached && u[0].abs() >= 1.0 {
            sat_after += 1;
        }
    }
    (peak - 5.0, sat_after, (x[0] - 5.0).abs())
}

#[test]
fn anti_windup_prevents_windup() {
    let (os_aw, sat_aw, err_aw) = pi_step_response(AntiWindup::SaturatedFeedback);
    let (os_none, sat_none, _) = pi_step_response(AntiWindup::None);
    // without anti-windup the integrator charges during the 5 s of saturated ramp-up and
    // must discharge: large overshoot, long saturation past the reference
    assert!(os_none > 2.0, "no-AW overshoot {os_none}");
    assert!(
        sat_none > 1000,
        "no-AW saturated steps after reaching r: {sat_none}"
    );
    // with it the response is that of the linear loop leaving saturation, settled in 20 s
    // (without it the loop is still in a saturated limit cycle then)
    assert!(err_aw < 1e-3, "AW final error {err_aw}");
    assert!(os_aw < 0.2, "AW overshoot {os_aw}");
    assert!(sat_aw < 10, "AW saturated steps after reaching r: {sat_aw}");
}

#[test]
fn non_finite_input_resets_and_counts_fault() {
    let (t_y, t_u) = transforms();
    let mut c =
        DecoupledController::<2>::new(&t_y, &t_u, &channels(), ControllerOptions::default())
            .unwrap();
    for k in 0..10 {
        c.step(&input(k));
    }
    let mut y = input(10);
    y[3] = f64::NAN;
    assert_eq!(c.step(&y), Vector6::zeros());
    assert_eq!(c.faults(), 1);
    // the state was reset: the next output equals a fresh controller's first output
    let mut fresh =
        DecoupledController::<2>::new(&t_y, &t_u, &channels(), ControllerOptions::default())
            .unwrap();
    assert_eq!(c.step(&input(11)), fresh.step(&input(11)));
}

#[test]
fn construction_errors() {
    let (t_y, t_u) = transforms();
    // three sections in a two-section controller
    let three: [DiscreteCompensator; 6] = std::array::from_fn(|_| {
        Compensator::lowpass2(100.0, 0.5)
            .unwrap()
            .then(&Compensator::lowpass2(200.0, 0.5).unwrap())
            .then(&Compensator::lowpass2(300.0, 0.5).unwrap())
            .tustin(DT, None)
            .unwrap()
    });
    let e = DecoupledController::<2>::new(&t_y, &t_u, &three, ControllerOptions::default())
        .unwrap_err();
    assert!(e.to_string().contains("channel 1 sections"), "{e}");
    let mut sing = t_u;
    sing.set_column(2, &sing.column(1).clone_owned());
    let e = DecoupledController::<2>::new(&t_y, &sing, &channels(), ControllerOptions::default())
        .unwrap_err();
    assert!(e.to_string().contains("T_u"), "{e}");
    let e = DecoupledController::<2>::new(
        &t_y,
        &t_u,
        &channels(),
        ControllerOptions {
            u_max: Vector6::new(1.0, 1.0, -1.0, 1.0, 1.0, 1.0),
            anti_windup: AntiWindup::None,
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("strut 3"), "{e}");
}
