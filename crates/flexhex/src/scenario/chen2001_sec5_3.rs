//! Chen 2001 Sec. 5.3: the fast steering mirror (a four-legged unit cube,
//! [`FastSteeringMirror::unit_cube`]). The manipulability Jacobians (5.74), (5.76) derived
//! from the mirror's geometry through (5.15), and the optimal mappings (5.75), (5.77),
//! (5.78), (5.79) of Theorems 5.3-5.5 (identity weights), without failure and with a torque
//! failure of actuator 1; each beside the matrix printed in the dissertation
//! ([`reference::chen2001_sec5_3`]) with the largest absolute difference.

use super::{Progress, ScenarioError};
use crate::prioritized::fsm::FastSteeringMirror;
use crate::prioritized::{DifferentialKinematics, Failure, Objective, optimal_mapping};
use crate::reference;
use nalgebra::DMatrix;

/// Parameters of the experiment: none, the dissertation's mirror and identity weights are
/// fixed (the printed matrices are for them only).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Options {}

/// One computed matrix beside the printed one (serialized as one element of the
/// `chen2001-sec5-3.json` array of `flexhex reproduce chen2001-sec5-3`).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Comparison {
    /// The equation number, e.g. `(5.74)`.
    pub equation: &'static str,
    /// What the matrix is (theorem, failure case).
    pub what: &'static str,
    /// As printed in Chen 2001 (serialized as rows).
    #[serde(serialize_with = "super::serialize_rows")]
    pub printed: DMatrix<f64>,
    /// As computed by [`crate::prioritized`] (serialized as rows).
    #[serde(serialize_with = "super::serialize_rows")]
    pub computed: DMatrix<f64>,
    /// `max |computed - printed|` over the entries; infinite if the shapes differ.
    pub max_abs_error: f64,
}

/// The result: the eight comparisons in the order (5.74), (5.75) x 3 (Theorems 5.4, 5.5,
/// 5.3), (5.76), (5.77), (5.78), (5.79).
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The comparisons.
    pub rows: Vec<Comparison>,
}

fn compare(
    equation: &'static str,
    what: &'static str,
    printed: DMatrix<f64>,
    computed: DMatrix<f64>,
) -> Comparison {
    let max_abs_error = if printed.shape() == computed.shape() {
        (&computed - &printed).abs().max()
    } else {
        f64::INFINITY
    };
    Comparison {
        equation,
        what,
        printed,
        computed,
        max_abs_error,
    }
}

fn kinematics(failures: &[Failure]) -> Result<DifferentialKinematics, ScenarioError> {
    FastSteeringMirror::unit_cube()
        .constrained_model()
        .and_then(|m| m.with_failures(failures))
        .and_then(|m| m.differential_kinematics())
        .map_err(ScenarioError::step("differential kinematics"))
}

fn mapping(
    dk: &DifferentialKinematics,
    objective: Objective,
) -> Result<DMatrix<f64>, ScenarioError> {
    optimal_mapping(dk, objective, None)
        .map(|m| m.major)
        .map_err(ScenarioError::step("optimal mapping"))
}

/// Run the comparison (instantaneous: `progress` is not used).
///
/// # Errors
/// [`ScenarioError::Step`] if the mirror's kinematics (`differential kinematics`) or a
/// mapping (`optimal mapping`) cannot be computed.
pub fn run(_o: &Options, _progress: &dyn Progress) -> Result<Outcome, ScenarioError> {
    let p = reference::chen2001_sec5_3();
    let nominal = kinematics(&[])?;
    let failed = kinematics(&[Failure::torque(0)])?;
    let rows = vec![
        compare(
            "(5.74)",
            "manipulability Jacobian, no failure",
            p.jacobian_5_74,
            nominal.manipulability_jacobian.clone(),
        ),
        compare(
            "(5.75)",
            "Theorem 5.4 (min joint motion), no failure",
            p.mapping_5_75.clone(),
            mapping(&nominal, Objective::Joint)?,
        ),
        compare(
            "(5.75)",
            "Theorem 5.5 (min z motion), no failure",
            p.mapping_5_75.clone(),
            mapping(&nominal, Objective::Secondary)?,
        ),
        compare(
            "(5.75)",
            "Theorem 5.3 (both), no failure",
            p.mapping_5_75,
            mapping(&nominal, Objective::Both)?,
        ),
        compare(
            "(5.76)",
            "manipulability Jacobian, torque failure of actuator 1",
            p.jacobian_5_76,
            failed.manipulability_jacobian.clone(),
        ),
        compare(
            "(5.77)",
            "Theorem 5.4 (min joint motion), torque failure 1",
            p.mapping_5_77,
            mapping(&failed, Objective::Joint)?,
        ),
        compare(
            "(5.78)",
            "Theorem 5.5 (min z motion), torque failure 1",
            p.mapping_5_78,
            mapping(&failed, Objective::Secondary)?,
        ),
        compare(
            "(5.79)",
            "Theorem 5.3 (both), torque failure 1",
            p.mapping_5_79,
            mapping(&failed, Objective::Both)?,
        ),
    ];
    Ok(Outcome { rows })
}
