//! Chen & McInroy Figs. 2-4 / Chen 2001 Figs. 2.1-2.3: the UW experiment. J^T decoupling,
//! V^T from the design `Mp` and V^T from the SPDE estimate, validated on the nonlinear plant
//! with the counterweight removed: the calibration pipeline ([`super::calibrate::run`]) with
//! the paper's setting [`super::calibrate::Options::chen2002`].

use super::Progress;
use super::calibrate::{CalibrateError, Calibration};

/// Options of the reproduction.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Options {
    /// Seed of the true plant's variances, the excitations and the sensor noise.
    pub seed: u64,
}

impl Default for Options {
    fn default() -> Self {
        Self { seed: 1 }
    }
}

/// What the papers report for one decoupler.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PaperClaim {
    /// The decoupler ([`super::calibrate::Validation::name`]).
    pub decoupler: &'static str,
    /// The claim, with the figure it is read from.
    pub claim: &'static str,
}

/// The papers' claims, one per decoupler, in the order of the validations.
pub const PAPER_CLAIMS: [PaperClaim; 3] = [
    PaperClaim {
        decoupler: "jacobian_transpose",
        claim: "channels indistinguishable (Fig. 2 / 2.1)",
    },
    PaperClaim {
        decoupler: "design_similarity",
        claim: "channel 5 about 10 dB stronger over 30-100 Hz (Fig. 3 / 2.2)",
    },
    PaperClaim {
        decoupler: "identified_similarity",
        claim: "channel 5 about 20 dB stronger (Fig. 4 / 2.3)",
    },
];

/// The result of the reproduction.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The calibration: identified `Mp` and the three validations.
    pub calibration: Calibration,
}

/// Run the reproduction (the stages of [`super::calibrate::run`] go to `progress`).
///
/// # Errors
/// Those of [`super::calibrate::run`].
pub fn run(opts: &Options, progress: &dyn Progress) -> Result<Outcome, CalibrateError> {
    let sc = super::calibrate::Options::chen2002(opts.seed);
    Ok(Outcome {
        calibration: super::calibrate::run(&sc, progress)?,
    })
}
