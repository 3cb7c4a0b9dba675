//! Decoupling the UW dirty box: the congruence transform of Chen 2001 eq. (2.17) makes the
//! plant diagonal to round-off, while J^T (eqs. 2.34-2.35) leaves coupling because the
//! payload's centre of mass is off the cube centre.
//!
//! `cargo run --release --example 02_decouple_uw`

use flexhex::decouple::{DecoupleOptions, Method, coupling, decouple};
use flexhex::model::{JointSpaceModel, Problem};
use flexhex::reference;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let model = JointSpaceModel::new(&reference::uw())?;
    let band = flexhex::lti::log_grid_hz(30.0, 100.0, 100)?;
    for method in [
        Method::JacobianTranspose,
        Method::Similarity,
        Method::Congruence,
    ] {
        let d = decouple(&model, method, Problem::Dirty, DecoupleOptions::default())?;
        let c = coupling(&d.decoupled_response(&model, &band)?);
        let sep = c.mean_separation_db();
        println!(
            "{:<20} separation 30-100 Hz (dB): {:.1?}  RGA number {:.2e}",
            method.name(),
            sep,
            c.mean_rga_number()
        );
        if method == Method::Congruence {
            assert!(sep.iter().all(|&s| s > 180.0));
        }
    }
    Ok(())
}
