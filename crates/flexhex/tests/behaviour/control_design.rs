//! Loop shaping and IFF design: the helper places crossover and phase margin exactly, the
//! closed loops are stable, and the IFF gain maximizes damping (against a brute-force scan).

use flexhex::control::design::{closed_loop_poles, damping_ratio, iff_max_damping};
use flexhex::control::{ChannelPlant, Compensator, LoopShape, PlantOutput};

#[test]
fn loop_shape_places_crossover_and_phase_margin() {
    let p = ChannelPlant::new(2.0, 4.0, 2e4, PlantOutput::Position).unwrap();
    for (wc, pm, pi) in [
        (600.0, 45.0, Some(10.0)),
        (300.0, 60.0, None),
        (2000.0, 35.0, Some(5.0)),
    ] {
        let roll = Compensator::lowpass2(10.0 * wc, 0.7).unwrap();
        let d = LoopShape::design(|w| p.freq(w), wc, pm, pi, &roll).unwrap();
        let m = &d.achieved;
        let got = m.gain_crossover.unwrap();
        assert!((got - wc).abs() < 1e-6 * wc, "crossover {got} vs {wc}");
        assert!(
            (m.phase_margin_deg - pm).abs() < 1e-6,
            "pm {} vs {pm}",
            m.phase_margin_deg
        );
        let (n, dd) = p.to_tf();
        let poles = closed_loop_poles((&n, &dd), &d.compensator).unwrap();
        assert!(poles.iter().all(|z| z.re < 0.0), "unstable: {poles:?}");
    }
}

#[test]
fn loop_shape_rejects_impossible_phase() {
    // a plant with phase -290 deg (== +70) at crossover needs 170 deg of lead for PM 60
    let plant = |_w: f64| num_complex::Complex64::from_polar(2.0, (-290f64).to_radians());
    let e = LoopShape::design(plant, 100.0, 60.0, None, &Compensator::identity()).unwrap_err();
    assert!(e.to_string().contains("170.0 deg"), "{e}");
    // 150 deg is done with two sections and met exactly
    let plant = |_w: f64| num_complex::Complex64::from_polar(2.0, (-270f64).to_radians());
    let d = LoopShape::design(plant, 100.0, 60.0, None, &Compensator::identity()).unwrap();
    assert_eq!(d.compensator.sections.len(), 2);
    assert!((d.lead_phase_deg - 150.0).abs() < 1e-9);
}

#[test]
fn iff_gain_maximizes_damping() {
    let p = ChannelPlant::new(1.5, 0.5, 6e4, PlantOutput::Force).unwrap();
    let wi = 5.0;
    let d = iff_max_damping(&p, wi).unwrap();
    let (n, den) = p.to_tf();
    let zeta = |g: f64| {
        closed_loop_poles((&n, &den), &Compensator::iff(g, wi).unwrap())
            .unwrap()
            .iter()
            .map(|z| damping_ratio(*z))
            .fold(f64::INFINITY, f64::min)
    };
    // open loop damping b / (2 sqrt(k m)) = 0.00083; IFF reaches far more
    assert!(d.damping > 0.3, "IFF damping {}", d.damping);
    assert!((zeta(d.gain) - d.damping).abs() < 1e-9);
    // brute force on a fine independent grid never beats it
    let mut best = 0.0f64;
    for i in 0..4000 {
        let g = 10f64.powf(-1.0 + 6.0 * i as f64 / 3999.0);
        best = best.max(zeta(g));
    }
    assert!(d.damping >= best - 1e-6, "{} vs scan {best}", d.damping);
}
