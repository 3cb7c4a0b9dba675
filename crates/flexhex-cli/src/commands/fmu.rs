//! `flexhex fmu --preset/--config ... --rate HZ --out plant.fmu`: the joint-space plant
//! (the zero-order-hold discrete state space `flexhex simulate --plant linear` runs,
//! [`LinearPlant::fm_state_space`]) as an FMI 2.0 co-simulation source FMU: inputs `fm1..6`
//! (N), outputs `fb1..6` (N), `acc1..6` (m/s^2) and `dl1..6` (m, strut extension), base at
//! rest, no sensor noise or quantization. The writer is [`flexhex_io::fmu`].

use crate::args::HexapodArgs;
use crate::error::{CliError, CliResult};
use flexhex::sim::LinearPlant;
use flexhex_io::fmu::FmuModel;
use flexhex_io::output::write_atomic;
use std::path::PathBuf;

/// Arguments of `flexhex fmu`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    hexapod: HexapodArgs,
    /// Sample rate of the discrete plant (Hz); the FMU's communication steps must be whole
    /// multiples of its period.
    #[arg(long, value_name = "HZ", default_value_t = 5000.0)]
    rate: f64,
    /// Output FMU (.fmu).
    #[arg(long, value_name = "FILE.fmu")]
    out: PathBuf,
}

/// Run `flexhex fmu`.
///
/// # Errors
/// A bad rate, extension or hexapod: [`CliError::Input`]; IO: [`CliError::Runtime`].
pub fn run(args: Args) -> CliResult<()> {
    if args.out.extension().and_then(|e| e.to_str()) != Some("fmu") {
        return Err(CliError::input(format!(
            "--out {}: extension must be .fmu",
            args.out.display()
        )));
    }
    if !(args.rate.is_finite() && args.rate > 0.0) {
        return Err(CliError::input(format!(
            "--rate must be positive and finite, got {}",
            args.rate
        )));
    }
    let hex = args.hexapod.load()?.hexapod;
    let sim_err = |e: flexhex::sim::SimError| CliError::input(format!("fmu: {e}"));
    let plant = LinearPlant::new(&hex, 1.0 / args.rate).map_err(sim_err)?;
    let system = plant.fm_state_space().map_err(sim_err)?;
    let names =
        |p: &'static str, unit: &'static str| (1..=6).map(move |i| (format!("{p}{i}"), unit));
    let model = FmuModel {
        model_identifier: "flexhex_plant",
        description: format!(
            "flexhex joint-space linear plant of hexapod {} at {} Hz (ZOH): fm -> fb, acc, dl",
            hex.name, args.rate
        ),
        system: &system,
        inputs: names("fm", "N").collect(),
        outputs: names("fb", "N")
            .chain(names("acc", "m/s2"))
            .chain(names("dl", "m"))
            .collect(),
    };
    let bytes = model.zip()?;
    write_atomic(&args.out, &bytes)?;
    println!(
        "FMI 2.0 co-simulation source FMU of the {} plant at {} Hz (12 states, inputs fm1..6, outputs fb1..6, acc1..6, dl1..6) -> {}",
        hex.name,
        args.rate,
        args.out.display()
    );
    Ok(())
}
