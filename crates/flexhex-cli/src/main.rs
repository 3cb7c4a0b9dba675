//! `flexhex`: the command line of the flexhex toolkit for flexure-jointed hexapods.
//!
//! One verb per job; every verb has `--json` for machines and a readable table for people.
//! Errors in the user's input exit with status 2 and leave no partial output.
#![deny(missing_docs)]
#![warn(clippy::unwrap_used, clippy::expect_used)]
#![cfg_attr(test, allow(clippy::unwrap_used, clippy::expect_used))]
// `!(x > 0.0)` is used on purpose: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod args;
mod budget;
mod commands;
mod error;
mod present;
#[allow(dead_code)] // used by the reproduce targets as they move to the library
mod progress;

use clap::{Parser, Subcommand};

/// flexhex: model, decouple, identify, control and simulate flexure-jointed hexapods.
#[derive(Parser, Debug)]
#[command(name = "flexhex", version, about, long_about = None)]
struct Cli {
    /// Size budget of the run in GB (default 4.295 = 4 GiB): size-driven inputs whose
    /// estimated memory (for `excite`, which streams its rows: output size) exceeds it are
    /// refused before anything is allocated or written.
    #[arg(long, global = true, value_name = "GB")]
    max_memory: Option<f64>,
    #[command(subcommand)]
    command: Command,
}

/// The verbs.
// Parsed once per run: the size of `calibrate`'s many options does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Subcommand, Debug)]
enum Command {
    /// Geometry, Jacobian, Mp, modes, precondition checks.
    Model(commands::model::Args),
    /// The main job: excite -> measure -> identify Mp -> decouple -> validate -> report.
    Calibrate(commands::calibrate::Args),
    /// Run a plant on an excitation and write a dataset.
    Simulate(commands::simulate::Args),
    /// MIMO frequency response and coherence of a dataset.
    Frf(commands::frf::Args),
    /// Norms and stability of any state-space system (`flexhex lti norm`).
    Lti(commands::lti::Args),
    /// Decoupling transforms and coupling metrics; export JSON/CSV/C header.
    Decouple(commands::decouple::Args),
    /// The 6-DOF micro-vibration simulator (Yang 2016): modes, inverse dynamics, tracking.
    Mvs(commands::mvs::Args),
    /// Estimate Mp from a dataset of base forces and strut accelerations (streaming).
    Identify(commands::identify::Args),
    /// Excitation signals for an identification experiment (motor force CSV).
    Excite(commands::excite::Args),
    /// Loop margins of a decoupled controller design; export it as a C header.
    Control(commands::control::Args),
    /// Re-run a figure or table of the papers (`flexhex reproduce list`).
    Reproduce(commands::reproduce::Args),
    /// Prioritized / fault-tolerant mappings (Chen 2001 Chapter 5).
    Prioritize(commands::prioritize::Args),
    /// The joint-space linear plant as an FMI 2.0 co-simulation source FMU.
    Fmu(commands::fmu::Args),
    /// 6x6 transmissibility (base motion -> payload motion), open or closed loop.
    Transmissibility(commands::cartesian::Args),
    /// 6x6 compliance (payload wrench -> payload motion), open or closed loop.
    Compliance(commands::cartesian::Args),
    /// Noise budgets of a dataset: ASD, cumulative power and amplitude spectra.
    Psd(commands::psd::Args),
    /// Combine the `--shard K/N` partial files of a Monte Carlo study into its outputs.
    Merge(commands::merge::Args),
    /// Strut stroke for a mobility box (Jacobian and exact IK), reachable mobility, joint
    /// angles and a conditioning map.
    Stroke(commands::stroke::Args),
    /// Write a commented hexapod TOML template (keys: docs/hexapod-toml.md).
    Init(commands::init::Args),
    /// Monte Carlo over manufacturing variances: percentiles of modes, decoupling, RGA and
    /// Cartesian stiffness, and first-order sensitivities.
    Tolerance(commands::tolerance::Args),
}

/// Make a closed standard output (`flexhex ... | head`) end the process the way a Unix
/// filter ends on SIGPIPE — quietly, with status 141 (128 + SIGPIPE) — instead of the
/// panic `println!` raises on the broken pipe. Any other panic keeps the default report.
fn quiet_on_broken_pipe() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let p = info.payload();
        let msg = p
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| p.downcast_ref::<&str>().copied())
            .unwrap_or("");
        if msg.starts_with("failed printing to std") && msg.contains("Broken pipe") {
            std::process::exit(141);
        }
        default(info)
    }));
}

fn main() {
    quiet_on_broken_pipe();
    let cli = Cli::parse();
    if let Some(gb) = cli.max_memory
        && let Err(e) = budget::set_max_memory_gb(gb)
    {
        error::eprint_line(&format!("flexhex: error: {e}"));
        std::process::exit(e.exit_code());
    }
    let result = match cli.command {
        Command::Model(a) => commands::model::run(a),
        Command::Calibrate(a) => commands::calibrate::run(a),
        Command::Simulate(a) => commands::simulate::run(a),
        Command::Frf(a) => commands::frf::run(a),
        Command::Lti(a) => commands::lti::run(a),
        Command::Decouple(a) => commands::decouple::run(a),
        Command::Mvs(a) => commands::mvs::run(a),
        Command::Identify(a) => commands::identify::run(a),
        Command::Excite(a) => commands::excite::run(a),
        Command::Control(a) => commands::control::run(a),
        Command::Reproduce(a) => commands::reproduce::run(a),
        Command::Prioritize(a) => commands::prioritize::run(a),
        Command::Fmu(a) => commands::fmu::run(a),
        Command::Transmissibility(a) => commands::cartesian::run_transmissibility(a),
        Command::Compliance(a) => commands::cartesian::run_compliance(a),
        Command::Psd(a) => commands::psd::run(a),
        Command::Merge(a) => commands::merge::run(a),
        Command::Stroke(a) => commands::stroke::run(a),
        Command::Init(a) => commands::init::run(a),
        Command::Tolerance(a) => commands::tolerance::run(a),
    };
    if let Err(e) = result {
        error::eprint_line(&format!("flexhex: error: {e}"));
        std::process::exit(e.exit_code());
    }
}
