//! Y. Chen, *Decoupling Control of Flexure Jointed Hexapods*, PhD dissertation, U. Wyoming,
//! 2001: the UW hexapod's `Mp` printed in Sec. 3.4 and the 2 x 2 identification example of
//! Sec. 3.4 (Figure 3.3), and the fast steering mirror matrices printed in Sec. 5.3.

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

/// The matrices printed in Chen 2001 Sec. 5.3 for the fast steering mirror (a unit cube,
/// four legs), each exactly as printed (exact fractions).
#[derive(Debug, Clone, PartialEq)]
pub struct Chen2001Sec5_3 {
    /// (5.74): the manipulability Jacobian, no failure (3 x 4).
    pub jacobian_5_74: DMatrix<f64>,
    /// (5.75): the optimal mapping of Theorems 5.3, 5.4 and 5.5 alike, no failure (4 x 2).
    pub mapping_5_75: DMatrix<f64>,
    /// (5.76): the manipulability Jacobian with a torque failure of actuator 1 (3 x 3).
    pub jacobian_5_76: DMatrix<f64>,
    /// (5.77): Theorem 5.4 (minimum joint motion), torque failure of actuator 1 (3 x 2).
    pub mapping_5_77: DMatrix<f64>,
    /// (5.78): Theorem 5.5 (minimum z motion), torque failure of actuator 1 (3 x 2).
    pub mapping_5_78: DMatrix<f64>,
    /// (5.79): Theorem 5.3 (both, identity weights), torque failure of actuator 1 (3 x 2).
    pub mapping_5_79: DMatrix<f64>,
}

/// The printed matrices of Chen 2001 Sec. 5.3, eqs. (5.74)-(5.79).
pub fn chen2001_sec5_3() -> Chen2001Sec5_3 {
    Chen2001Sec5_3 {
        jacobian_5_74: DMatrix::from_row_slice(
            3,
            4,
            &[
                -0.5, -0.5, 0.5, 0.5, 0.5, -0.5, -0.5, 0.5, 0.25, 0.25, 0.25, 0.25,
            ],
        ),
        mapping_5_75: DMatrix::from_row_slice(4, 2, &[-0.5, 0.5, -0.5, -0.5, 0.5, -0.5, 0.5, 0.5]),
        jacobian_5_76: DMatrix::from_row_slice(
            3,
            3,
            &[-1.0, 1.0, 0.0, 0.0, -1.0, 1.0, 0.5, 0.0, 0.5],
        ),
        mapping_5_77: DMatrix::from_row_slice(3, 2, &[-2.0, -1.0, 1.0, -1.0, 1.0, 2.0]) / 3.0,
        mapping_5_78: DMatrix::from_row_slice(3, 2, &[-0.5, -0.5, 0.5, -0.5, 0.5, 0.5]),
        mapping_5_79: DMatrix::from_row_slice(3, 2, &[-5.0, -3.0, 3.0, -3.0, 3.0, 5.0]) / 8.0,
    }
}
