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
use crate::output;
use flexhex::prioritized::fsm::FastSteeringMirror;
use flexhex::prioritized::pointing::{self, PointingPlan};
use flexhex::prioritized::{
    ConstrainedModel, Failure, FailureKind, Feasibility, Objective, VelocityWeights,
};
use nalgebra::DMatrix;
use serde::Serialize;
use std::path::PathBuf;

/// Arguments of `flexhex prioritize`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The manipulator: fsm (Chen 2001 Sec. 5.3 mirror) or uw (UW hexapod).
    #[arg(long, value_enum)]
    pub model: ModelName,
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

impl ObjectiveName {
    /// The name as typed on the command line (and written to the JSON).
    fn as_str(self) -> &'static str {
        match self {
            ObjectiveName::Joint => "joint",
            ObjectiveName::Secondary => "secondary",
            ObjectiveName::Both => "both",
        }
    }
}

/// The model chosen on the command line.
struct Model {
    name: &'static str,
    constrained: ConstrainedModel,
    actuators: usize,
    task_dof: &'static [&'static str],
}

fn load_model(name: ModelName) -> CliResult<Model> {
    match name {
        ModelName::Fsm => Ok(Model {
            name: "fsm",
            constrained: FastSteeringMirror::unit_cube()
                .constrained_model()
                .map_err(|e| CliError::runtime(format!("fsm model: {e}")))?,
            actuators: flexhex::prioritized::fsm::LEGS,
            task_dof: &["theta_x", "theta_y", "z"],
        }),
        ModelName::Uw => {
            let hex = flexhex::reference::uw();
            let j = flexhex::kinematics::jacobian(&hex, &hex.home_bp)
                .map_err(|e| CliError::input(format!("--model uw: strut Jacobian: {e}")))?;
            Ok(Model {
                name: "uw",
                constrained: pointing::hexapod_model(&j)
                    .map_err(|e| CliError::input(format!("--model uw: {e}")))?,
                actuators: pointing::STRUTS,
                task_dof: &["theta_x", "theta_y", "theta_z", "T_x", "T_y", "T_z"],
            })
        }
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

fn failure_label(f: &Failure) -> String {
    let kind = match f.kind {
        FailureKind::Torque => "torque",
        FailureKind::Position => "position",
    };
    format!("{kind}:{}", f.joint + 1)
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct WeightsFile {
    w1: Option<Vec<Vec<f64>>>,
    w2: Option<Vec<Vec<f64>>>,
}

/// Weight matrices as given in the file (shapes checked per case).
struct WeightRows {
    w1: Option<DMatrix<f64>>,
    w2: Option<DMatrix<f64>>,
}

fn matrix_from_rows(field: &str, rows: &[Vec<f64>], path: &str) -> CliResult<DMatrix<f64>> {
    let n = rows.len();
    for (i, r) in rows.iter().enumerate() {
        if r.len() != n {
            return Err(CliError::input(format!(
                "{path}: {field} row {} has {} entries, the matrix must be square {n}x{n}",
                i + 1,
                r.len()
            )));
        }
        for (j, v) in r.iter().enumerate() {
            if !v.is_finite() {
                return Err(CliError::input(format!(
                    "{path}: {field} row {} column {} is {v}, must be finite",
                    i + 1,
                    j + 1
                )));
            }
        }
    }
    Ok(DMatrix::from_fn(n, n, |i, j| rows[i][j]))
}

fn load_weights(path: &std::path::Path) -> CliResult<WeightRows> {
    let shown = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::input(format!("--weights {shown}: cannot read: {e}")))?;
    let file: WeightsFile =
        toml::from_str(&text).map_err(|e| CliError::input(format!("--weights {shown}: {e}")))?;
    Ok(WeightRows {
        w1: file
            .w1
            .map(|r| matrix_from_rows("w1", &r, &shown))
            .transpose()?,
        w2: file
            .w2
            .map(|r| matrix_from_rows("w2", &r, &shown))
            .transpose()?,
    })
}

fn weights_for(rows: &WeightRows, n: usize, m2: usize) -> CliResult<VelocityWeights> {
    let pick = |w: &Option<DMatrix<f64>>, field: &str, size: usize| -> CliResult<DMatrix<f64>> {
        match w {
            None => Ok(DMatrix::identity(size, size)),
            Some(m) if m.nrows() == size => Ok(m.clone()),
            Some(m) => Err(CliError::input(format!(
                "--weights: {field} is {r}x{r}, must be {size}x{size} ({what})",
                r = m.nrows(),
                what = if field == "w1" {
                    "the actuators still active"
                } else {
                    "the secondary DOF"
                }
            ))),
        }
    };
    Ok(VelocityWeights {
        w1: pick(&rows.w1, "w1", n)?,
        w2: pick(&rows.w2, "w2", m2)?,
    })
}

/// The singularity report of the JSON output.
#[derive(Serialize)]
struct SingularityJson {
    unmanipulable: bool,
    unmanipulable_full_task: bool,
    unstable: bool,
    unstable_major: bool,
    major_rank: usize,
    free_motion_dim: usize,
    internal_force_dim: usize,
    compatibility_rows: usize,
}

/// One case of the JSON output.
#[derive(Serialize)]
struct CaseJson {
    model: &'static str,
    failures: Vec<String>,
    objective: String,
    theorem: Option<&'static str>,
    task_dof: Vec<&'static str>,
    major_dof: Vec<&'static str>,
    /// Actuators still active (1-based), the columns of task_jacobian, rows of mapping.
    active_joints: Vec<usize>,
    /// Manipulability Jacobian (5.15) after the failures: task motion per joint motion.
    task_jacobian: Vec<Vec<f64>>,
    /// Joint displacement per major-DOF displacement (active joints x 2).
    mapping: Option<Vec<Vec<f64>>>,
    feasible: bool,
    reason: Option<String>,
    singularity: SingularityJson,
    condition_number: Option<f64>,
    isotropic_condition_number: Option<f64>,
    joint_gain_max: Option<f64>,
    joint_gain_rms: Option<f64>,
}

fn run_case(
    model: &Model,
    failures: &[Failure],
    objective: Objective,
    objective_name: &str,
    weights: Option<&WeightRows>,
) -> CliResult<CaseJson> {
    let reconfigured = model
        .constrained
        .with_failures(failures)
        .map_err(|e| CliError::input(format!("--failure: {e}")))?;
    let dk = reconfigured
        .differential_kinematics()
        .map_err(|e| CliError::runtime(format!("differential kinematics: {e}")))?;
    let w = match weights {
        Some(rows) if dk.feasibility().is_feasible() => Some(weights_for(
            rows,
            dk.active_joints.len(),
            dk.manipulability_jacobian.nrows() - dk.major_dof,
        )?),
        _ => None,
    };
    let plan: PointingPlan = pointing::plan_from_model(
        &reconfigured,
        failures,
        objective,
        w.as_ref(),
        model.actuators,
    )
    .map_err(|e| CliError::input(format!("mapping: {e}")))?;
    let s = &dk.singularity;
    Ok(CaseJson {
        model: model.name,
        failures: failures.iter().map(failure_label).collect(),
        objective: objective_name.to_string(),
        theorem: plan.mapping.as_ref().map(|m| m.theorem.citation()),
        task_dof: model.task_dof.to_vec(),
        major_dof: model.task_dof[..dk.major_dof].to_vec(),
        active_joints: dk.active_joints.iter().map(|j| j + 1).collect(),
        task_jacobian: output::rows(&plan.task_jacobian),
        mapping: plan.mapping.as_ref().map(|m| output::rows(&m.major)),
        feasible: plan.feasibility.is_feasible(),
        reason: match &plan.feasibility {
            Feasibility::Feasible => None,
            Feasibility::Infeasible(e) => Some(e.to_string()),
        },
        singularity: SingularityJson {
            unmanipulable: s.unmanipulable,
            unmanipulable_full_task: s.unmanipulable_full,
            unstable: s.unstable,
            unstable_major: s.unstable_major,
            major_rank: s.major_rank,
            free_motion_dim: s.free_motion_dim,
            internal_force_dim: s.internal_force_dim,
            compatibility_rows: dk.compatibility.nrows(),
        },
        condition_number: plan.condition_number,
        isotropic_condition_number: plan.isotropic_condition_number,
        joint_gain_max: plan.strut_gain,
        joint_gain_rms: plan.strut_gain_rms,
    })
}

fn fmt_rows(rows: &[Vec<f64>]) -> String {
    rows.iter()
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

fn print_case(c: &CaseJson) {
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

fn print_table(cases: &[CaseJson]) {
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
    let model = load_model(args.model)?;
    let objective = parse_objective(args.objective);
    let failures = args
        .failures
        .iter()
        .map(|s| parse_failure(s, model.actuators))
        .collect::<CliResult<Vec<_>>>()?;
    let weights = args.weights.as_deref().map(load_weights).transpose()?;
    if args.single_failures {
        if !failures.is_empty() {
            return Err(CliError::input(
                "--single-failures runs every single failure; do not combine it with --failure",
            ));
        }
        let mut cases = Vec::with_capacity(2 * model.actuators);
        for kind in [FailureKind::Torque, FailureKind::Position] {
            for joint in 0..model.actuators {
                cases.push(run_case(
                    &model,
                    &[Failure { joint, kind }],
                    objective,
                    args.objective.as_str(),
                    weights.as_ref(),
                )?);
            }
        }
        if args.json {
            println!("{}", output::to_json(&cases)?);
        } else {
            print_table(&cases);
        }
        return Ok(());
    }
    let case = run_case(
        &model,
        &failures,
        objective,
        args.objective.as_str(),
        weights.as_ref(),
    )?;
    if args.json {
        println!("{}", output::to_json(&case)?);
    } else {
        print_case(&case);
    }
    Ok(())
}
