//! `scenario::chen2001_ch4` (Chen 2001 Ch. 4): the Theorem 4.3 norms `||W1 T_o||_inf` are
//! exact (Hamiltonian method on the state-space loop) and consistent with the
//! frequency-domain formula evaluated independently of the state space: exact >= the
//! log-grid peak (a lower bound) and within 1e-3 of it, and equal to the peak on a dense grid
//! around the exact peak frequency to 1e-8; the unitary (similarity) loop has the smallest
//! norm (Theorem 4.3 with a scalar weight); Theorem 4.1 holds for similarity and congruence
//! (`L_i = L_o` to round-off).

use flexhex::scenario::NoProgress;
use flexhex::scenario::chen2001_ch4::{Options, run};

#[test]
fn ch4_exact_norms_bound_grid_peaks_and_similarity_is_smallest() {
    let r = run(&Options::default(), &NoProgress).unwrap();
    let tol = r.hinf_tol;
    assert!(tol <= 1e-9);
    let names: Vec<&str> = r.symmetry.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["similarity", "congruence", "jacobian_transpose"]);
    for s in &r.symmetry {
        assert!(s.figures.li_minus_lo_max.is_finite(), "{}", s.name);
        assert_eq!(s.sigma_l_i.len(), r.omega.len());
    }
    // Theorem 4.1: similarity and congruence make L_i = L_o (relative to |L_o|)
    for s in &r.symmetry[..2] {
        let f = &s.figures;
        assert!(f.li_minus_lo_max < 1e-12 * f.lo_max, "{}: {f:?}", s.name);
    }
    // J^T on uw violates the theorem's conditions: L_i and L_o differ at the percent level
    let jt = &r.symmetry[2].figures;
    assert!(jt.li_minus_lo_max > 1e-3 * jt.lo_max, "{jt:?}");
    assert_eq!(r.loops.len(), 9);
    let sim = r
        .loops
        .iter()
        .find(|l| l.name == "similarity")
        .unwrap()
        .hinf;
    for l in &r.loops {
        let (e, grid, dense) = (l.hinf, l.grid_peak, l.dense_grid_peak);
        let name = &l.name;
        // grid values are attained values of sigma_max: below the true norm, which is at
        // most (1 + 2 tol) times the exact one
        assert!(
            grid <= e * (1.0 + 2.0 * tol),
            "{name}: grid {grid} > exact {e}"
        );
        assert!(
            dense <= e * (1.0 + 2.0 * tol),
            "{name}: dense {dense} > exact {e}"
        );
        assert!((e - grid) / e < 1e-3, "{name}: exact {e} vs grid {grid}");
        assert!(
            (e - dense).abs() / e < 1e-8,
            "{name}: exact {e} vs dense grid {dense}"
        );
        // Theorem 4.3 with a scalar weight: the unitary decoupling is optimal
        assert!(sim <= e * (1.0 + 1e-9), "{name}: {e} < similarity {sim}");
        assert_eq!(l.system.nstates(), 24, "{name}");
    }
    // the normal loop attains the spectral-radius bound (a grid value): exact is above it
    // and close
    let bound = r.spectral_radius_bound;
    assert!(bound <= sim * (1.0 + 2.0 * tol) && (sim - bound) / sim < 1e-3);
    // a non-unitary X raises the norm strictly (random X by > 10 %)
    let r0 = r.loops.iter().find(|l| l.name == "random_0").unwrap().hinf;
    assert!(r0 > 1.1 * sim, "random_0 {r0} vs similarity {sim}");
}
