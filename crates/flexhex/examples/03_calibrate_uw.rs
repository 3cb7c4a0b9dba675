//! The main job on the UW hexapod (Chen & McInroy Figs. 2-4): identify Mp by SPDE on the
//! nonlinear plant with the counterweight removed, then compare the channel-5 separation of
//! J^T, design-V and identified-V decoupling over 30-100 Hz.
//!
//! `cargo run --release --example 03_calibrate_uw`

use flexhex::scenario::NoProgress;
use flexhex::scenario::calibrate::{self, Options};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let t0 = std::time::Instant::now();
    let mut sc = Options::chen2002(1);
    if let Ok(v) = std::env::var("CW") {
        let p: Vec<f64> = v.split(',').map(|x| x.parse().unwrap_or(0.0)).collect();
        sc.counterweight_removed = Some(calibrate::Counterweight {
            mass: p[0],
            position_p: nalgebra::Point3::new(p[1], p[2], p[3]),
        });
    }
    if let Ok(v) = std::env::var("NPERSEG") {
        sc.welch = flexhex::frf::WelchConfig::new(v.parse().unwrap_or(4096));
    }
    if let Ok(v) = std::env::var("VSAMP") {
        sc.validation_samples = v.parse().unwrap_or(131072);
    }
    if std::env::var("LINEAR").is_ok() {
        sc.plant = flexhex::sim::PlantKind::Linear;
    }
    let cal = calibrate::run(&sc, &NoProgress)?;
    println!(
        "elapsed {:.1} s, samples {}",
        t0.elapsed().as_secs_f64(),
        cal.samples
    );
    println!(
        "Mp relative error: identified {:.2e}, design {:.2e}",
        cal.mp_relative_error.unwrap_or(f64::NAN),
        cal.design_relative_error.unwrap_or(f64::NAN)
    );
    println!("identification saturation: {:?}", cal.saturation);
    if let Some(c) = &cal.coriolis {
        println!(
            "Coriolis energy ratio (measured): {:.3e}, fixed-axis {:.3e}",
            c.coriolis_total, c.fixed_axis_total
        );
    }
    for v in &cal.validations {
        println!(
            "{:<24} channel-5 separation {:>6.1} dB  all {:.1?}  RGA {:.3e}  stroke sat {}",
            v.name,
            v.separation_db,
            v.separation_all_db,
            v.rga_number,
            v.saturation.map_or(0, |s| s.stroke_total())
        );
    }
    let id = &cal.validations[2];
    assert!(id.separation_db >= 30.0);
    Ok(())
}
