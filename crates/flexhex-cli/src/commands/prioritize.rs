//! `flexhex prioritize`: prioritized and fault-tolerant mappings (Chen 2001 Chapter 5).
//!
//! Models: `fsm`, the four-legged fast steering mirror of Chen 2001 Sec. 5.3 (legs 1..4,
//! task `[theta_x, theta_y, z]`), and `uw`, the UW hexapod at home (struts 1..6, task
//! `chi = [theta_x, theta_y, theta_z, T_x, T_y, T_z]` about the payload centre of mass). In
//! both the major DOF are `theta_x`, `theta_y` (pointing).
//!
//! `--failure torque:N` (actuator N exerts no force, it moves passively) and
//! `--failure position:N` (actuator N is locked) may be repeated. `--objective` picks the
//! theorem: `joint` (min joint motion, Theorem 5.4), `secondary` (min secondary-DOF motion,
//! Theorem 5.5), `both` (Theorem 5.3, default). `--weights FILE` is a TOML file with
//! `w1` (n x n, n = actuators still active) and/or `w2` (m2 x m2) as arrays of rows;
//! identity where absent. `--single-failures` runs every single failure (torque and
//! position of each actuator) instead.

use crate::error::{CliError, CliResult};
use flexhex::prioritized::{Failure, FailureKind, Objective};
use flexhex::scenario::ScenarioError;
use flexhex::scenario::prioritize::{self, Case, Manipulator, Model};
use flexhex_io::output;
use nalgebra::DMatrix;
use std::path::PathBuf;

/// Arguments of `flexhex prioritize`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The manipulator: fsm (Chen 2001 Sec. 5.3 mirror) or uw (UW hexapod); or give a
    /// hexapod with --preset/--config instead.
    #[arg(long, value_enum, conflicts_with_all = ["preset", "config"])]
    pub model: Option<ModelName>,
    /// A built-in hexapod (`fsm` is the mirror), as --model.
    #[arg(long, conflicts_with = "config")]
    pub preset: Option<String>,
    /// A hexapod TOML file (docs/hexapod-toml.md).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// An actuator failure, torque:N or position:N (N = 1..4 for fsm, 1..6 for uw);
    /// repeatable.
    #[arg(long = "failure")]
    pub failures: Vec<String>,
    /// What to minimize: joint, secondary or both.
    #[arg(long, value_enum, default_value_t = ObjectiveName::Both)]
    pub objective: ObjectiveName,
    /// TOML file with weights w1 (n x n) and/or w2 (m2 x m2) as arrays of rows.
    #[arg(long)]
    pub weights: Option<PathBuf>,
    /// Run all single failures (torque:N and position:N for every actuator).
    #[arg(long)]
    pub single_failures: bool,
    /// Print machine JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// The manipulator of `--model`.
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelName {
    /// The fast steering mirror of Chen 2001 Sec. 5.3.
    Fsm,
    /// The UW hexapod.
    Uw,
}

/// What `--objective` minimizes.
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObjectiveName {
    /// The joint-space objective.
    Joint,
    /// The secondary-task objective.
    Secondary,
    /// Both.
    Both,
}

fn load_model(name: ModelName) -> CliResult<Model> {
    Model::new(match name {
        ModelName::Fsm => Manipulator::Fsm,
        ModelName::Uw => Manipulator::Uw,
    })
    .map_err(cli_error)
}

fn cli_error(e: ScenarioError) -> CliError {
    match e {
        ScenarioError::Option { .. } => CliError::input(e.to_string()),
        ScenarioError::Step { .. } => CliError::runtime(e.to_string()),
    }
}

fn parse_objective(s: ObjectiveName) -> Objective {
    match s {
        ObjectiveName::Joint => Objective::Joint,
        ObjectiveName::Secondary => Objective::Secondary,
        ObjectiveName::Both => Objective::Both,
    }
}

/// Parse `torque:N` / `position:N` (N 1-based, at most `actuators`).
fn parse_failure(s: &str, actuators: usize) -> CliResult<Failure> {
    let bad = |why: &str| CliError::input(format!("--failure {s:?}: {why}"));
    let (kind, num) = s
        .split_once(':')
        .ok_or_else(|| bad("expected torque:N or position:N"))?;
    let kind = match kind {
        "torque" => FailureKind::Torque,
        "position" => FailureKind::Position,
        _ => return Err(bad("the kind must be torque or position")),
    };
    let n: usize = num
        .parse()
        .map_err(|_| bad(&format!("actuator {num:?} is not a number 1..{actuators}")))?;
    if n == 0 || n > actuators {
        return Err(bad(&format!(
            "actuator {n} out of range 1..{actuators} for this model"
        )));
    }
    Ok(Failure { joint: n - 1, kind })
}

fn fmt_rows(m: &DMatrix<f64>) -> String {
    m.row_iter()
        .map(|r| {
            let cells: Vec<String> = r.iter().map(|v| format!("{v:>12.6}")).collect();
            format!("    [{}]", cells.join(" "))
        })
        .collect::<Vec<_>>()
        .join("\n")
}

fn fmt_opt(v: Option<f64>) -> String {
    v.map_or_else(|| "-".to_string(), |x| format!("{x:.6}"))
}

fn print_case(c: &Case) {
    let failures = if c.failures.is_empty() {
        "none".to_string()
    } else {
        c.failures.join(", ")
    };
    println!(
        "model {}  failures {}  objective {}  major DOF {}",
        c.model,
        failures,
        c.objective,
        c.major_dof.join(", ")
    );
    println!(
        "task Jacobian (5.15), rows {}, columns actuators {:?}:",
        c.task_dof.join(", "),
        c.active_joints
    );
    println!("{}", fmt_rows(&c.task_jacobian));
    match (&c.mapping, &c.reason) {
        (Some(m), _) => {
            println!(
                "feasible; mapping ({}), joint displacement per major-DOF displacement:",
                c.theorem.unwrap_or("-")
            );
            println!("{}", fmt_rows(m));
            println!(
                "condition number {}  (isotropic, Theorem 5.13: {})  joint gain max {}  rms {}",
                fmt_opt(c.condition_number),
                fmt_opt(c.isotropic_condition_number),
                fmt_opt(c.joint_gain_max),
                fmt_opt(c.joint_gain_rms)
            );
        }
        (None, reason) => println!("INFEASIBLE: {}", reason.as_deref().unwrap_or("-")),
    }
}

fn print_table(cases: &[Case]) {
    println!(
        "{:<12} {:<9} {:>14} {:>14} {:>10}  reason",
        "failure", "feasible", "gain max", "gain rms", "cond"
    );
    for c in cases {
        println!(
            "{:<12} {:<9} {:>14} {:>14} {:>10}  {}",
            c.failures.join(","),
            if c.feasible { "yes" } else { "no" },
            fmt_opt(c.joint_gain_max),
            fmt_opt(c.joint_gain_rms),
            fmt_opt(c.condition_number),
            c.reason.as_deref().unwrap_or("")
        );
    }
}

/// Run `flexhex prioritize`.
///
/// # Errors
/// [`CliError::Input`] for an unknown model or objective, a malformed failure, a weights
/// file that cannot be read or has the wrong shapes, or weights a theorem rejects.
pub fn run(args: Args) -> CliResult<()> {
    let model = match (&args.model, &args.preset, &args.config) {
        (Some(m), _, _) => load_model(*m)?,
        (None, Some(p), None) if p == "fsm" => load_model(ModelName::Fsm)?,
        (None, Some(p), None) if p == "uw" => load_model(ModelName::Uw)?,
        (None, None, None) => {
            return Err(CliError::input(
                "give --model fsm|uw, --preset NAME or --config FILE",
            ));
        }
        (None, preset, config) => {
            let loaded = crate::args::HexapodArgs {
                preset: preset.clone(),
                config: config.clone(),
            }
            .load()?;
            Model::hexapod(&loaded.hexapod).map_err(cli_error)?
        }
    };
    let objective = parse_objective(args.objective);
    let failures = args
        .failures
        .iter()
        .map(|s| parse_failure(s, model.actuators))
        .collect::<CliResult<Vec<_>>>()?;
    let weights = args
        .weights
        .as_deref()
        .map(flexhex_io::tables::load_weights)
        .transpose()?;
    if args.single_failures {
        if !failures.is_empty() {
            return Err(CliError::input(
                "--single-failures runs every single failure; do not combine it with --failure",
            ));
        }
        let cases =
            prioritize::single_failures(&model, objective, weights.as_ref()).map_err(cli_error)?;
        if args.json {
            println!("{}", output::to_json(&cases)?);
        } else {
            print_table(&cases);
        }
        return Ok(());
    }
    let case =
        prioritize::run_case(&model, &failures, objective, weights.as_ref()).map_err(cli_error)?;
    if args.json {
        println!("{}", output::to_json(&case)?);
    } else {
        print_case(&case);
    }
    Ok(())
}
