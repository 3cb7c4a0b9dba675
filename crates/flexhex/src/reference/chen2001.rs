//! Y. Chen, *Decoupling Control of Flexure Jointed Hexapods*, PhD dissertation, U. Wyoming,
//! 2001: the UW hexapod's `Mp` printed in Sec. 3.4 and the 2 x 2 identification example of
//! Sec. 3.4 (Figure 3.3).

use crate::Matrix6;
use nalgebra::DMatrix;

/// The joint-space mass-inertia matrix of the UW hexapod printed in Chen 2001 Sec. 3.4
/// ("calculated from the real design parameters", kg), struts 1..6.
pub fn chen2001_mp() -> Matrix6 {
    Matrix6::from_row_slice(&[
        4.688, 0.198, -0.404, 1.798, -0.405, 0.611, //
        0.198, 4.688, 0.611, -0.405, 1.798, -0.404, //
        -0.404, 0.611, 4.688, 0.198, -0.404, 1.798, //
        1.798, -0.405, 0.198, 4.688, 0.611, -0.404, //
        -0.405, 1.798, -0.404, 0.611, 4.688, 0.198, //
        0.611, -0.404, 1.798, -0.404, 0.198, 4.688,
    ])
}

/// An `A X ~ B` problem with its exact solution.
#[derive(Debug, Clone, PartialEq)]
pub struct AxbProblem {
    /// Data matrix `A` (m x n, rows = samples).
    pub a: DMatrix<f64>,
    /// Data matrix `B` (m x n), `B = A X` exactly.
    pub b: DMatrix<f64>,
    /// The true `X` (n x n, SPD).
    pub x: DMatrix<f64>,
}

/// The 2 x 2 example of Chen 2001 Sec. 3.4 (Figure 3.3): `X = [[3, 1], [1, 1]]`,
/// `A = [[5, -3, 1, -1], [2, 1, -2, 1]]^T`, `B = [[17, -8, 1, -2], [7, -2, -1, 0]]^T`
/// (noise-free: `B = A X` exactly).
pub fn chen2001_sec3_4() -> AxbProblem {
    AxbProblem {
        a: DMatrix::from_row_slice(4, 2, &[5.0, 2.0, -3.0, 1.0, 1.0, -2.0, -1.0, 1.0]),
        b: DMatrix::from_row_slice(4, 2, &[17.0, 7.0, -8.0, -2.0, 1.0, -1.0, -2.0, 0.0]),
        x: DMatrix::from_row_slice(2, 2, &[3.0, 1.0, 1.0, 1.0]),
    }
}
