//! Linearized modes of the 6-MVS about home: `K0 phi = omega^2 M0 phi` with `M0 = M(0)` and
//! `K0 = K(0)` (the tangent stiffness, [`super::kane`]), compared with the six body modes of
//! the finite element model of Yang 2016, Fig. 6.

use super::kane::{eq61, mass_matrix};
use super::kinematics::Mechanism;
use super::{AXIS_LABELS, MvsError};
use crate::{Matrix6, Vector6};

/// Natural frequencies and mode shapes.
#[derive(Debug, Clone, PartialEq)]
pub struct Modes {
    /// Natural frequencies, ascending (Hz).
    pub natural_frequencies_hz: [f64; 6],
    /// Mode shapes (columns, same order), mass-normalized (`phi^T M0 phi = I`), Yang's
    /// coordinate order `[x, y, z, gamma, beta, alpha]`.
    pub mode_shapes: Matrix6,
    /// For each mode, the coordinate holding the largest share of its kinetic energy
    /// (index into `[x, y, z, gamma, beta, alpha]`).
    pub dominant_axis: [usize; 6],
    /// `M0 = M(0)`.
    pub mass: Matrix6,
    /// `K0 = K(0)`.
    pub stiffness: Matrix6,
}

impl Modes {
    /// The label (`ax` .. `arz`) of the dominant coordinate of mode `k`.
    pub fn dominant_label(&self, k: usize) -> &'static str {
        AXIS_LABELS[self.dominant_axis[k.min(5)]]
    }
}

/// The linearized modes about home.
///
/// # Errors
/// As [`eq61`]; [`MvsError::Singular`] if `M0` is not positive definite;
/// [`MvsError::Eigen`] if the symmetric eigen-decomposition does not converge.
pub fn linear_modes(mech: &Mechanism) -> Result<Modes, MvsError> {
    let z = Vector6::zeros();
    let m0 = mass_matrix(mech, &z)?;
    let k0 = eq61(mech, &z, &z)?.k;
    let k0 = (k0 + k0.transpose()) * 0.5;
    let chol = m0.cholesky().ok_or(MvsError::Singular { what: "M(0)" })?;
    let l = chol.l();
    let l_inv = l
        .try_inverse()
        .ok_or(MvsError::Singular { what: "chol(M(0))" })?;
    let a = l_inv * k0 * l_inv.transpose();
    let a = (a + a.transpose()) * 0.5;
    let eig = nalgebra::SymmetricEigen::try_new(a, 1e-14, 10_000).ok_or(MvsError::Eigen {
        what: "L^-1 K0 L^-T",
    })?;
    let mut idx = [0usize, 1, 2, 3, 4, 5];
    idx.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let mut freqs = [0.0; 6];
    let mut shapes = Matrix6::zeros();
    let mut dominant = [0usize; 6];
    for (k, &i) in idx.iter().enumerate() {
        let w2 = eig.eigenvalues[i].max(0.0);
        freqs[k] = w2.sqrt() / (2.0 * std::f64::consts::PI);
        let phi = l_inv.transpose() * eig.eigenvectors.column(i);
        // Sign convention: the largest component positive.
        let imax = phi.iamax();
        let phi = if phi[imax] < 0.0 { -phi } else { phi };
        shapes.set_column(k, &phi);
        let mut best = 0;
        let mut best_e = -1.0;
        for c in 0..6 {
            let e = m0[(c, c)] * phi[c] * phi[c];
            if e > best_e {
                best_e = e;
                best = c;
            }
        }
        dominant[k] = best;
    }
    Ok(Modes {
        natural_frequencies_hz: freqs,
        mode_shapes: shapes,
        dominant_axis: dominant,
        mass: m0,
        stiffness: k0,
    })
}
