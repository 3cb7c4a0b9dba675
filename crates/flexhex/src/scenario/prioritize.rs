//! Chen 2001 Chapter 5: one prioritized, fault-tolerant mapping case (the computation of
//! `flexhex prioritize`). A [`Model`] is the fast steering mirror of Sec. 5.3 (legs 1..4,
//! task `[theta_x, theta_y, z]`) or the UW hexapod at home (struts 1..6, task
//! `chi = [theta_x, theta_y, theta_z, T_x, T_y, T_z]`); [`run_case`] applies the failures,
//! computes the differential kinematics (5.15) and the optimal mapping of Theorems 5.3-5.5
//! ([`crate::prioritized::pointing::plan_from_model`]) and returns a [`Case`] in the layout
//! of the JSON the CLI writes.

use super::ScenarioError;
use crate::prioritized::fsm::{self, FastSteeringMirror};
use crate::prioritized::pointing;
use crate::prioritized::{
    ConstrainedModel, Failure, FailureKind, Feasibility, Objective, VelocityWeights,
};
use nalgebra::DMatrix;

/// Which manipulator a [`Model`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Manipulator {
    /// The fast steering mirror of Chen 2001 Sec. 5.3 ([`FastSteeringMirror::unit_cube`]).
    Fsm,
    /// The UW hexapod at home ([`crate::reference::uw`]).
    Uw,
}

/// A constrained model with its names: what a case runs on.
#[derive(Debug, Clone)]
pub struct Model {
    /// `fsm`, `uw`, or the name of a hexapod ([`Model::hexapod`]).
    pub name: String,
    /// The constrained model (actuators first).
    pub constrained: ConstrainedModel,
    /// Number of actuators (4 or 6).
    pub actuators: usize,
    /// Names of the task DOF, major DOF first.
    pub task_dof: &'static [&'static str],
}

impl Model {
    /// Build the model of `which`.
    ///
    /// # Errors
    /// [`ScenarioError::Step`] (`fsm model`) if the mirror's model fails;
    /// [`ScenarioError::Option`] (`--model uw`) if the hexapod's Jacobian or model fails.
    pub fn new(which: Manipulator) -> Result<Self, ScenarioError> {
        match which {
            Manipulator::Fsm => Ok(Self {
                name: "fsm".into(),
                constrained: FastSteeringMirror::unit_cube()
                    .constrained_model()
                    .map_err(ScenarioError::step("fsm model"))?,
                actuators: fsm::LEGS,
                task_dof: &["theta_x", "theta_y", "z"],
            }),
            Manipulator::Uw => Self::hexapod_named(&crate::reference::uw(), "uw", "--model uw"),
        }
    }

    /// Any hexapod at home (struts 1..6, task `chi` about the payload centre of mass, major
    /// DOF `theta_x`, `theta_y`), as the `uw` model; named by `hex.name`.
    ///
    /// # Errors
    /// [`ScenarioError::Option`] (`--config`) if the hexapod's Jacobian or model fails.
    pub fn hexapod(hex: &crate::geometry::Hexapod) -> Result<Self, ScenarioError> {
        Self::hexapod_named(hex, &hex.name, "--config")
    }

    fn hexapod_named(
        hex: &crate::geometry::Hexapod,
        name: &str,
        option: &'static str,
    ) -> Result<Self, ScenarioError> {
        let j = crate::kinematics::jacobian(hex, &hex.home_bp)
            .map_err(|e| ScenarioError::option(option, format!("strut Jacobian: {e}")))?;
        Ok(Self {
            name: name.to_string(),
            constrained: pointing::hexapod_model(&j)
                .map_err(|e| ScenarioError::option(option, e.to_string()))?,
            actuators: pointing::STRUTS,
            task_dof: &["theta_x", "theta_y", "theta_z", "T_x", "T_y", "T_z"],
        })
    }
}

/// Weight matrices as the user gave them (square, shapes checked per case against the
/// actuators still active and the secondary DOF); identity where `None`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Weights {
    /// `W1` (n x n, n = actuators still active).
    pub w1: Option<DMatrix<f64>>,
    /// `W2` (m2 x m2, m2 = secondary DOF).
    pub w2: Option<DMatrix<f64>>,
}

impl Weights {
    fn for_case(&self, n: usize, m2: usize) -> Result<VelocityWeights, ScenarioError> {
        let pick = |w: &Option<DMatrix<f64>>, field: &str, size: usize| match w {
            None => Ok(DMatrix::identity(size, size)),
            Some(m) if m.nrows() == size => Ok(m.clone()),
            Some(m) => Err(ScenarioError::option(
                "--weights",
                format!(
                    "{field} is {r}x{r}, must be {size}x{size} ({what})",
                    r = m.nrows(),
                    what = if field == "w1" {
                        "the actuators still active"
                    } else {
                        "the secondary DOF"
                    }
                ),
            )),
        };
        Ok(VelocityWeights {
            w1: pick(&self.w1, "w1", n)?,
            w2: pick(&self.w2, "w2", m2)?,
        })
    }
}

/// The singularity report of a [`Case`] ([`crate::prioritized::Singularity`], Chen 2001
/// Sec. 5.2).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SingularityReport {
    /// Unmanipulable in the major DOF: `J_m` has lost row rank.
    pub unmanipulable: bool,
    /// Unmanipulable in the full task: `J` (5.15) has lost row rank.
    pub unmanipulable_full_task: bool,
    /// Unstable: the task moves with every active joint locked, `J_Tp null(J_Cp) != 0`.
    pub unstable: bool,
    /// Unstable in the major DOF: the major rows of `J_Tp null(J_Cp)` are nonzero.
    pub unstable_major: bool,
    /// Numerical rank of `J_m` on the compatible actuator motions.
    pub major_rank: usize,
    /// Dimension of the free motions `null(J_Cp)`.
    pub free_motion_dim: usize,
    /// Dimension of the irresolvable internal forces `null(J_Cp^T)`.
    pub internal_force_dim: usize,
    /// Rows of the compatibility matrix `E`
    /// ([`crate::prioritized::DifferentialKinematics::compatibility`]).
    pub compatibility_rows: usize,
}

/// One case: a model, failures and objective, with its mapping (serialized as one
/// `flexhex prioritize --json` object; matrices as arrays of rows).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Case {
    /// `fsm`, `uw` or the hexapod's name.
    pub model: String,
    /// The failures, `torque:N` / `position:N` (1-based).
    pub failures: Vec<String>,
    /// `joint`, `secondary` or `both`.
    pub objective: &'static str,
    /// The theorem of the mapping (when feasible).
    pub theorem: Option<&'static str>,
    /// Names of the task DOF.
    pub task_dof: Vec<&'static str>,
    /// Names of the major DOF.
    pub major_dof: Vec<&'static str>,
    /// Actuators still active (1-based), the columns of task_jacobian, rows of mapping.
    pub active_joints: Vec<usize>,
    /// Manipulability Jacobian (5.15) after the failures: task motion per joint motion.
    #[serde(serialize_with = "super::serialize_rows")]
    pub task_jacobian: DMatrix<f64>,
    /// Joint displacement per major-DOF displacement (active joints x major DOF).
    #[serde(serialize_with = "serialize_opt_rows")]
    pub mapping: Option<DMatrix<f64>>,
    /// Whether the major task survives the failures.
    pub feasible: bool,
    /// Why not, when infeasible.
    pub reason: Option<String>,
    /// The singularity report.
    pub singularity: SingularityReport,
    /// Condition number of the mapping.
    pub condition_number: Option<f64>,
    /// Condition number of the isotropic mapping of Theorem 5.13.
    pub isotropic_condition_number: Option<f64>,
    /// Largest singular value of the mapping.
    pub joint_gain_max: Option<f64>,
    /// RMS joint motion per unit major-DOF motion.
    pub joint_gain_rms: Option<f64>,
}

fn serialize_opt_rows<S: serde::Serializer>(
    m: &Option<DMatrix<f64>>,
    s: S,
) -> Result<S::Ok, S::Error> {
    match m {
        Some(m) => super::serialize_rows(m, s),
        None => s.serialize_none(),
    }
}

/// The label of a failure: `torque:N` or `position:N` (N 1-based).
pub fn failure_label(f: &Failure) -> String {
    let kind = match f.kind {
        FailureKind::Torque => "torque",
        FailureKind::Position => "position",
    };
    format!("{kind}:{}", f.joint + 1)
}

/// The name of an objective: `joint`, `secondary` or `both`.
pub fn objective_name(o: Objective) -> &'static str {
    match o {
        Objective::Joint => "joint",
        Objective::Secondary => "secondary",
        Objective::Both => "both",
    }
}

/// Run one case: apply `failures` to `model`, and compute the mapping minimizing
/// `objective` with `weights` (identity when `None`).
///
/// # Errors
/// [`ScenarioError::Option`] for a failure the model rejects (`--failure`), weights of the
/// wrong shape (`--weights`) or weights a theorem rejects (`mapping`);
/// [`ScenarioError::Step`] (`differential kinematics`) if (5.15) fails.
pub fn run_case(
    model: &Model,
    failures: &[Failure],
    objective: Objective,
    weights: Option<&Weights>,
) -> Result<Case, ScenarioError> {
    let reconfigured = model
        .constrained
        .with_failures(failures)
        .map_err(|e| ScenarioError::option("--failure", e.to_string()))?;
    let dk = reconfigured
        .differential_kinematics()
        .map_err(ScenarioError::step("differential kinematics"))?;
    let w = match weights {
        Some(rows) if dk.feasibility().is_feasible() => Some(rows.for_case(
            dk.active_joints.len(),
            dk.manipulability_jacobian.nrows() - dk.major_dof,
        )?),
        _ => None,
    };
    let plan = pointing::plan_from_model(
        &reconfigured,
        failures,
        objective,
        w.as_ref(),
        model.actuators,
    )
    .map_err(|e| ScenarioError::option("mapping", e.to_string()))?;
    let s = &dk.singularity;
    Ok(Case {
        model: model.name.clone(),
        failures: failures.iter().map(failure_label).collect(),
        objective: objective_name(objective),
        theorem: plan.mapping.as_ref().map(|m| m.theorem.citation()),
        task_dof: model.task_dof.to_vec(),
        major_dof: model.task_dof[..dk.major_dof].to_vec(),
        active_joints: dk.active_joints.iter().map(|j| j + 1).collect(),
        feasible: plan.feasibility.is_feasible(),
        reason: match &plan.feasibility {
            Feasibility::Feasible => None,
            Feasibility::Infeasible(e) => Some(e.to_string()),
        },
        mapping: plan.mapping.map(|m| m.major),
        task_jacobian: plan.task_jacobian,
        singularity: SingularityReport {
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

/// Every single failure of `model` (torque then position of actuators 1..n), each run as
/// [`run_case`].
///
/// # Errors
/// As [`run_case`].
pub fn single_failures(
    model: &Model,
    objective: Objective,
    weights: Option<&Weights>,
) -> Result<Vec<Case>, ScenarioError> {
    let mut cases = Vec::with_capacity(2 * model.actuators);
    for kind in [FailureKind::Torque, FailureKind::Position] {
        for joint in 0..model.actuators {
            cases.push(run_case(
                model,
                &[Failure { joint, kind }],
                objective,
                weights,
            )?);
        }
    }
    Ok(cases)
}
