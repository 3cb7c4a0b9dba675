//! `flexhex reproduce chen2001-ch4`: Chen 2001 Chapter 4, Theorems 4.1-4.3 as numbers on
//! the `uw` hexapod (quiet box, `P(jw) = (K - w^2 Mp + j w B)^-1`, motor force to strut-axis
//! payload displacement).
//!
//! * Theorems 4.1/4.2: `max_w sigma_max(L_i - L_o)` for the similarity, congruence and
//!   `J^T` decouplers, each with its own per-channel lead compensators
//!   (`K' = T_u diag(k) T_y`, eq. 4.15).
//! * Theorem 4.3 / Remark 4.4: `||W1 T_o||` with a scalar high-pass weight `W1 = w(s) I` for
//!   loops with the same characteristic loci (those of the similarity design),
//!   `P K = X L_d X^-1`, with `X` = `V` (unitary: `similarity`), the `J^T` output transform,
//!   congruence of `uw` and of a variant with non-identical struts, and seeded random `X`.
//!
//! The norms are exact H-infinity norms (`norm_method: hamiltonian`:
//! `StateSpace::hinf_norm`, two-step Hamiltonian method, tol 1e-10) of the state-space loop
//! `W1 M T M^-1`, `T = P K (I + P K)^-1`, with `P` the `f_m -> l` part of
//! `JointSpaceModel::state_space`, `K = V diag(k_i) V^T` and `M = X V^T`, so that
//! `M P K M^-1 = X L_d X^-1` because `V^T P V` is diagonal on `uw` (`W1` is scalar and
//! commutes with `M`). The systems are written to `DIR/ch4_systems/NAME.json` (`a`, `b`, `c`,
//! `d`; `flexhex lti norm --system` reads them). As cross-checks, computed from the
//! frequency-domain formula `sigma_max(w(jw) X diag(l_i / (1 + l_i)) X^-1)` independently of
//! the state space: the peak over the 600-point log grid (`hinf_weighted_t_o_grid`, a lower
//! bound), and over a dense grid of 2001 points within a factor 1.2 of the exact peak
//! frequency (`hinf_weighted_t_o_dense_grid`), with the relative gaps to the exact norms.

use super::Args;
use crate::error::{CliError, CliResult};
use crate::output::{rows, to_json, write_json};
use crate::plot::{Panel, Series, Style, write_svg};
use flexhex::Matrix6;
use flexhex::control::Compensator;
use flexhex::control::robust::{
    CMatrix, Weight, WeightSide, decoupling_symmetry, joint_space_frf, weighted_t_peak,
};
use flexhex::decouple::{DecoupleOptions, Method, congruence_transform, decouple};
use flexhex::lti::{Continuous, StateSpace};
use flexhex::lti::{log_grid_rad as log_grid, sigma_max};
use flexhex::model::{JointSpaceModel, Problem};
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use rand::RngExt;
use rand::SeedableRng;
use std::collections::BTreeMap;

/// Phase lead of the per-channel compensators at crossover (rad).
const LEAD_PHASE_DEG: f64 = 50.0;
/// Crossover as a multiple of the highest suspension mode.
const CROSSOVER_FACTOR: f64 = 3.0;
/// Ratio of crossovers of consecutive channels.
const CHANNEL_SPREAD: f64 = 1.6;
/// Relative tolerance of the exact H-infinity norms.
const HINF_TOL: f64 = 1e-10;
/// Number of random X.
const RANDOM_X: usize = 5;
/// Grid points.
const GRID: usize = 600;
/// Points of the dense cross-check grid around each exact peak.
const DENSE_GRID: usize = 2001;
/// Half-width (as a frequency ratio) of the dense cross-check grid.
const DENSE_SPAN: f64 = 1.2;

#[derive(serde::Serialize)]
struct SymmetryRow {
    li_minus_lo_max: f64,
    ti_minus_to_max: f64,
    si_minus_so_max: f64,
    lo_max: f64,
    offdiag_d1_p_d2: f64,
    offdiag_d1_d2: f64,
}

#[derive(serde::Serialize)]
struct Table {
    target: &'static str,
    source: &'static str,
    seed: u64,
    plant: &'static str,
    norm_method: &'static str,
    weight: String,
    crossover_rad_s: f64,
    channel_crossover_ratio: f64,
    grid: String,
    /// controller name -> ||W1 T_o||_inf, exact (Hamiltonian method, `norm_method`), same
    /// characteristic loci.
    hinf_weighted_t_o: BTreeMap<String, f64>,
    /// controller name -> frequency of the exact peak (rad/s).
    hinf_peak_omega: BTreeMap<String, f64>,
    /// Relative tolerance of the exact norms (the true norm is within (1 + 2 tol) of them).
    hinf_tol: f64,
    /// controller name -> states of the loop whose norm is computed.
    hinf_states: BTreeMap<String, usize>,
    /// controller name -> peak of sigma_max(W1 T_o) over the log grid (lower bound).
    hinf_weighted_t_o_grid: BTreeMap<String, f64>,
    /// controller name -> frequency of the grid peak (rad/s).
    hinf_peak_omega_grid: BTreeMap<String, f64>,
    /// controller name -> peak over the dense grid around the exact peak frequency.
    hinf_weighted_t_o_dense_grid: BTreeMap<String, f64>,
    /// max over controllers of (exact - grid) / exact.
    grid_vs_exact_max_rel_gap: f64,
    /// max over controllers of |exact - dense grid| / exact.
    dense_grid_vs_exact_max_rel_gap: f64,
    /// Lower bound sup_w |w| max_i |t_i| (spectral radius), attained by normal loops.
    spectral_radius_bound: f64,
    /// decoupler name -> max_w sigma_max(L_i - L_o).
    li_minus_lo_max: BTreeMap<String, f64>,
    /// decoupler name -> all Theorem 4.1/4.2 figures.
    symmetry: BTreeMap<String, SymmetryRow>,
    /// sigma of the congruence transform of the variant relative to the struts' stiffness spread.
    variant_stiffness_spread: Vec<f64>,
    notes: Vec<String>,
}

fn to_c(m: &Matrix6) -> CMatrix {
    CMatrix::from_fn(6, 6, |i, j| Complex64::new(m[(i, j)], 0.0))
}

fn ctl(e: impl std::fmt::Display) -> CliError {
    CliError::Runtime(format!("reproduce chen2001-ch4: {e}"))
}

/// Per-channel lead compensators for `Lambda = T_y P T_u`: unit loop gain at `wc`.
fn channel_design(
    omega: &[f64],
    mats: (&Matrix6, &Matrix6, &Matrix6),
    d1: &CMatrix,
    d2: &CMatrix,
    wc: f64,
) -> CliResult<Vec<DVector<Complex64>>> {
    let comps = channel_compensators(mats, d1, d2, wc)?;
    Ok(loci_samples(omega, &comps))
}

/// `k_i(j w)` of the six channels on the grid `omega`.
fn loci_samples(omega: &[f64], comps: &[Compensator]) -> Vec<DVector<Complex64>> {
    omega
        .iter()
        .map(|w| DVector::from_iterator(comps.len(), comps.iter().map(|c| c.freq(*w))))
        .collect()
}

/// The six per-channel compensators of [`channel_design`].
fn channel_compensators(
    (mp, b, k): (&Matrix6, &Matrix6, &Matrix6),
    d1: &CMatrix,
    d2: &CMatrix,
    wc: f64,
) -> CliResult<Vec<Compensator>> {
    let mut comps = Vec::with_capacity(6);
    for i in 0..6 {
        // different crossovers per channel (wc * CHANNEL_SPREAD^i) so the loci differ and
        // a non-unitary X matters
        let wci = wc * CHANNEL_SPREAD.powi(i as i32);
        let lead = Compensator::lead_at(wci, LEAD_PHASE_DEG.to_radians()).map_err(ctl)?;
        let p_i = joint_space_frf(mp, b, k, &[wci])
            .map_err(ctl)?
            .into_iter()
            .next()
            .ok_or_else(|| ctl("empty P at crossover"))?;
        let g = (d1 * p_i * d2)[(i, i)].norm();
        if g.is_nan() || g <= 0.0 {
            return Err(ctl(format!("channel {i}: zero plant gain at crossover")));
        }
        comps.push(lead.clone().scaled(1.0 / g));
    }
    Ok(comps)
}

/// `diag(G_1, ..., G_k)` of SISO systems.
fn diag_ss(parts: &[StateSpace<Continuous>]) -> CliResult<StateSpace<Continuous>> {
    let mut it = parts.iter();
    let mut acc = it.next().ok_or_else(|| ctl("no channels"))?.clone();
    for p in it {
        acc = acc.append(p).map_err(ctl)?;
    }
    Ok(acc)
}

/// The weighted complementary sensitivity `W1 T`, `T = P K (I + P K)^-1`, of the
/// similarity-decoupled loop in state space: `P` the `f_m -> l` part (6 x 6) of
/// `JointSpaceModel::state_space`, `K = V diag(k_i) V^T`, `W1 = w(s) I`.
fn weighted_t_similarity(
    model: &JointSpaceModel,
    v: &Matrix6,
    comps: &[Compensator],
    w1: &Compensator,
) -> CliResult<StateSpace<Continuous>> {
    let full = model.state_space().map_err(ctl)?;
    let p = StateSpace::<Continuous>::new(
        full.a.clone(),
        full.b.columns(0, 6).into_owned(),
        full.c.rows(0, 6).into_owned(),
        full.d.view((0, 0), (6, 6)).into_owned(),
    )
    .map_err(ctl)?;
    let kd = diag_ss(
        &comps
            .iter()
            .map(|c| c.to_state_space().map_err(ctl))
            .collect::<CliResult<Vec<_>>>()?,
    )?;
    let vd = DMatrix::from_fn(6, 6, |i, j| v[(i, j)]);
    let k = StateSpace::<Continuous>::new(
        kd.a.clone(),
        &kd.b * vd.transpose(),
        &vd * &kd.c,
        &vd * &kd.d * vd.transpose(),
    )
    .map_err(ctl)?;
    let t = k.series(&p).map_err(ctl)?.feedback_unity().map_err(ctl)?;
    let w = diag_ss(&vec![w1.to_state_space().map_err(ctl)?; 6])?;
    t.series(&w).map_err(ctl)
}

/// `M G M^-1` for a constant real `M` (input through `M^-1`, output through `M`).
fn similar(g: &StateSpace<Continuous>, m: &DMatrix<f64>) -> CliResult<StateSpace<Continuous>> {
    let mi = m
        .clone()
        .try_inverse()
        .ok_or_else(|| ctl("transform X V^T singular"))?;
    StateSpace::<Continuous>::new(g.a.clone(), &g.b * &mi, m * &g.c, m * &g.d * &mi).map_err(ctl)
}

#[derive(serde::Serialize)]
struct SystemFile {
    a: Vec<Vec<f64>>,
    b: Vec<Vec<f64>>,
    c: Vec<Vec<f64>>,
    d: Vec<Vec<f64>>,
}

/// Run the reproduction.
pub fn run(args: &Args) -> CliResult<()> {
    let hex = flexhex::reference::uw();
    let model = JointSpaceModel::new(&hex).map_err(ctl)?;
    let (mp, b, k) = (model.mp, model.b, model.k);
    let eig = mp.symmetric_eigen();
    let d_min = eig.eigenvalues.min();
    let k0 = k[(0, 0)];
    let w_susp_max = (k0 / d_min).sqrt();
    let wc = CROSSOVER_FACTOR * w_susp_max;
    let omega = log_grid(wc / 1e3, wc * 1e3, GRID).map_err(ctl)?;
    let p = joint_space_frf(&mp, &b, &k, &omega).map_err(ctl)?;

    let opts = DecoupleOptions::default();
    let mut decs = Vec::new();
    for (name, m) in [
        ("similarity", Method::Similarity),
        ("congruence", Method::Congruence),
        ("jacobian_transpose", Method::JacobianTranspose),
    ] {
        let d = decouple(&model, m, Problem::Quiet, opts).map_err(ctl)?;
        decs.push((name, to_c(&d.output_transform), to_c(&d.input_transform)));
    }

    // Theorems 4.1/4.2
    let mut symmetry = BTreeMap::new();
    let mut li_lo = BTreeMap::new();
    let mut designs = BTreeMap::new();
    for (name, d1, d2) in &decs {
        let kd = channel_design(&omega, (&mp, &b, &k), d1, d2, wc)?;
        let s = decoupling_symmetry(&omega, &p, d1, d2, &kd).map_err(ctl)?;
        li_lo.insert(name.to_string(), s.li_minus_lo_max);
        symmetry.insert(
            name.to_string(),
            SymmetryRow {
                li_minus_lo_max: s.li_minus_lo_max,
                ti_minus_to_max: s.ti_minus_to_max,
                si_minus_so_max: s.si_minus_so_max,
                lo_max: s.lo_max,
                offdiag_d1_p_d2: s.offdiag_d1_p_d2,
                offdiag_d1_d2: s.offdiag_d1_d2,
            },
        );
        designs.insert(name.to_string(), kd);
    }

    // Theorem 4.3: loci of the similarity design, L_d = diag(V^T P V) diag(k)
    let (_, v_t, v) = &decs[0];
    let kd_sim = designs
        .get("similarity")
        .ok_or_else(|| ctl("similarity design missing"))?;
    let l_d: Vec<DVector<Complex64>> = p
        .iter()
        .zip(kd_sim)
        .map(|(pk, kk)| {
            let lam = v_t * pk * v;
            DVector::from_fn(6, |i, _| lam[(i, i)] * kk[i])
        })
        .collect();
    let w1c = Compensator::lead_lag(0.1, wc, 100.0 * wc).map_err(ctl)?;
    let w1 = Weight::Scalar(w1c.clone());
    let mut xs: Vec<(String, CMatrix)> = vec![("similarity".into(), v.clone())];
    // J^T: P K' = T_y^-1 (T_y P T_u) K T_y, X = T_y^-1
    let inv = |m: &CMatrix, what: &str| {
        m.clone()
            .try_inverse()
            .ok_or_else(|| ctl(format!("{what} singular")))
    };
    xs.push(("jacobian_transpose".into(), inv(&decs[2].1, "J^T T_y")?));
    xs.push(("congruence_uw".into(), inv(&decs[1].1, "congruence T_y")?));
    // variant with non-identical struts: stiffness spread, B = alpha K
    let spread = [0.7, 0.85, 1.0, 1.15, 1.3, 1.0];
    let alpha = b[(0, 0)] / k0;
    let k_var = Matrix6::from_diagonal(&nalgebra::Vector6::from_fn(|i, _| k0 * spread[i]));
    let _b_var = k_var * alpha;
    let (c_var, _) = congruence_transform(&mp, &k_var).map_err(ctl)?;
    xs.push(("congruence_variant".into(), to_c(&c_var)));
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(args.seed);
    for r in 0..RANDOM_X {
        let x = CMatrix::from_fn(6, 6, |i, j| {
            let e: f64 = rng.random::<f64>() - 0.5;
            Complex64::new(if i == j { 1.0 } else { 0.0 } + e, 0.0)
        });
        xs.push((format!("random_{r}"), x));
    }
    // Exact norms of the state-space loops, X L_d X^-1 = M (P K_sim) M^-1 with M = X V^T.
    let comps_sim = channel_compensators((&mp, &b, &k), &decs[0].1, &decs[0].2, wc)?;
    let v_re = Matrix6::from_fn(|i, j| v[(i, j)].re);
    let wt_sim = weighted_t_similarity(&model, &v_re, &comps_sim, &w1c)?;
    let sys_dir = args.out.join("ch4_systems");
    std::fs::create_dir_all(&sys_dir)
        .map_err(|e| CliError::Runtime(format!("--out {}: {e}", sys_dir.display())))?;
    let mut hinf = BTreeMap::new();
    let mut hinf_w = BTreeMap::new();
    let mut hinf_n = BTreeMap::new();
    let mut hinf_g = BTreeMap::new();
    let mut hinf_gw = BTreeMap::new();
    let mut hinf_dense = BTreeMap::new();
    let (mut gap, mut dense_gap) = (0.0f64, 0.0f64);
    for (name, x) in &xs {
        let pk = weighted_t_peak(&omega, &l_d, x, &w1, WeightSide::Left).map_err(ctl)?;
        hinf_g.insert(name.clone(), pk.peak);
        hinf_gw.insert(name.clone(), pk.omega);
        let m = DMatrix::from_fn(6, 6, |i, j| x[(i, j)].re)
            * DMatrix::from_fn(6, 6, |i, j| v_re[(j, i)]);
        let sys = similar(&wt_sim, &m)?;
        let h = sys.hinf_norm_tol(HINF_TOL).map_err(ctl)?;
        let w_pk = 2.0 * std::f64::consts::PI * h.peak_frequency_hz;
        if !w_pk.is_finite() || w_pk <= 0.0 {
            return Err(ctl(format!("{name}: exact peak at omega = {w_pk}")));
        }
        // dense frequency-domain cross-check around the exact peak
        let dense = log_grid(w_pk / DENSE_SPAN, w_pk * DENSE_SPAN, DENSE_GRID).map_err(ctl)?;
        let p_dense = joint_space_frf(&mp, &b, &k, &dense).map_err(ctl)?;
        let l_dense: Vec<DVector<Complex64>> = p_dense
            .iter()
            .zip(loci_samples(&dense, &comps_sim))
            .map(|(pk, kk)| {
                let lam = v_t * pk * v;
                DVector::from_fn(6, |i, _| lam[(i, i)] * kk[i])
            })
            .collect();
        let pd = weighted_t_peak(&dense, &l_dense, x, &w1, WeightSide::Left).map_err(ctl)?;
        gap = gap.max((h.norm - pk.peak) / h.norm);
        dense_gap = dense_gap.max((h.norm - pd.peak).abs() / h.norm);
        hinf_dense.insert(name.clone(), pd.peak);
        hinf.insert(name.clone(), h.norm);
        hinf_w.insert(name.clone(), w_pk);
        hinf_n.insert(name.clone(), sys.nstates());
        write_json(
            &sys_dir.join(format!("{name}.json")),
            &SystemFile {
                a: rows(&sys.a),
                b: rows(&sys.b),
                c: rows(&sys.c),
                d: rows(&sys.d),
            },
        )?;
    }
    let mut bound = 0.0f64;
    for (w, l) in omega.iter().zip(&l_d) {
        let ww = w1c.freq(*w).norm();
        for li in l.iter() {
            bound = bound.max(ww * (li / (Complex64::new(1.0, 0.0) + li)).norm());
        }
    }

    // SVG: sigma_max of L_i and L_o, J^T vs similarity
    let hz: Vec<f64> = omega
        .iter()
        .map(|w| w / (2.0 * std::f64::consts::PI))
        .collect();
    let mut series = Vec::new();
    for (idx, label) in [(0usize, "similarity"), (2, "J^T")] {
        let (_, d1, d2) = &decs[idx];
        let kd = designs
            .get(decs[idx].0)
            .ok_or_else(|| ctl("design missing"))?;
        let (mut si, mut so) = (Vec::new(), Vec::new());
        for (pk, kk) in p.iter().zip(kd) {
            let kp = d2 * CMatrix::from_diagonal(kk) * d1;
            si.push(sigma_max(&(&kp * pk)).map_err(ctl)?);
            so.push(sigma_max(&(pk * &kp)).map_err(ctl)?);
        }
        series.push(Series {
            label: format!("{label}: sigma_max L_i"),
            x: hz.clone(),
            y: si,
            style: Style::Line,
        });
        series.push(Series {
            label: format!("{label}: sigma_max L_o"),
            x: hz.clone(),
            y: so,
            style: Style::Dashed,
        });
    }

    let notes = vec![
        "On uw (identical struts, B = alpha K) the congruence transform C = V D^-1/2 U has U a permutation, so C differs from V by a diagonal scaling (and channel order): D1 D2 is diagonal, Theorem 4.1 holds for it too, and X = C gives a normal loop with the same ||W1 T_o|| as similarity.".into(),
        "Scalar W1 = w(s) I: sigma_max(w T) >= |w| rho(T) with equality for normal T, so the unitary (similarity) loop attains the spectral-radius bound; any non-unitary X can only raise the norm (Theorem 4.3 holds).".into(),
        "Non-scalar diagonal W1: Theorem 4.3 does NOT hold in general: a 2x2 counterexample (W1 = diag(10, 0.1), loci (2, 1)) has a non-normal loop with sigma_max(W1 T') = 0.688 vs 6.667 for the normal diagonal loop (see flexhex::control::robust module doc and tests/paper_chen2001_thm4_3.rs). The decoupled loop is optimal only among X upper triangular (loci kept in their channels).".into(),
        "hinf_weighted_t_o are exact H-infinity norms (two-step Hamiltonian method on the state-space loop, balanced by an exact diagonal scaling; without it the |A| ~ 1e12 entries of the SI-unit loop wrecked the Hessenberg evaluation). hinf_weighted_t_o_grid are the log-grid peaks of the frequency-domain formula (lower bounds), hinf_weighted_t_o_dense_grid the peaks on a dense grid around the exact peak; the gaps are reported.".into(),
        "J^T decoupler on uw: whether Lambda = T_y P T_u is diagonal depends on J^T J and ^B M_x being diagonal; see symmetry.jacobian_transpose.offdiag_d1_p_d2.".into(),
    ];
    let table = Table {
        target: "chen2001-ch4",
        source: "Chen 2001 Chapter 4, Theorems 4.1-4.3, Remark 4.4, eqs. 4.1-4.6, 4.15-4.19, 4.32",
        seed: args.seed,
        plant: "uw quiet box: P = (K - w^2 Mp + j w B)^-1, f_m -> p_s",
        norm_method: "hamiltonian",
        weight: format!(
            "W1 = w(s) I, w = 0.1 (s/{wc:.1} + 1)/(s/{:.1} + 1)",
            100.0 * wc
        ),
        crossover_rad_s: wc,
        channel_crossover_ratio: CHANNEL_SPREAD,
        grid: format!(
            "{GRID} log points, {:.3}..{:.1} rad/s",
            omega[0],
            omega[GRID - 1]
        ),
        hinf_weighted_t_o: hinf,
        hinf_peak_omega: hinf_w,
        hinf_tol: HINF_TOL,
        hinf_states: hinf_n,
        hinf_weighted_t_o_grid: hinf_g,
        hinf_peak_omega_grid: hinf_gw,
        hinf_weighted_t_o_dense_grid: hinf_dense,
        grid_vs_exact_max_rel_gap: gap,
        dense_grid_vs_exact_max_rel_gap: dense_gap,
        spectral_radius_bound: bound,
        li_minus_lo_max: li_lo,
        symmetry,
        variant_stiffness_spread: spread.to_vec(),
        notes,
    };
    std::fs::create_dir_all(&args.out)
        .map_err(|e| CliError::Runtime(format!("--out {}: {e}", args.out.display())))?;
    write_svg(
        &args.out.join("ch4_loops.svg"),
        &[Panel {
            title: "uw: sigma_max of L_i = K'P and L_o = PK', similarity vs J^T".into(),
            x_label: "frequency (Hz)".into(),
            y_label: "sigma_max".into(),
            log_x: true,
            log_y: true,
            series,
        }],
        900,
        450,
    )?;
    write_json(&args.out.join("ch4.json"), &table)?;
    if args.json {
        println!("{}", to_json(&table)?);
    } else {
        println!("chen2001-ch4 ({}):", table.norm_method);
        println!(
            "  ||W1 T_o|| (same loci); lower bound sup |w| rho(T) on the grid {:.6}",
            table.spectral_radius_bound
        );
        println!(
            "    {:<22} {:>10} {:>10} {:>12}",
            "controller", "exact", "grid", "peak rad/s"
        );
        for (n, v) in &table.hinf_weighted_t_o {
            println!(
                "    {n:<22} {v:>10.6} {:>10.6} {:>12.1}",
                table
                    .hinf_weighted_t_o_grid
                    .get(n)
                    .copied()
                    .unwrap_or(f64::NAN),
                table.hinf_peak_omega.get(n).copied().unwrap_or(f64::NAN)
            );
        }
        println!(
            "  max gap exact vs grid {:.2e}, vs dense grid {:.2e}",
            table.grid_vs_exact_max_rel_gap, table.dense_grid_vs_exact_max_rel_gap
        );
        println!("  max |L_i - L_o|:");
        for (n, v) in &table.li_minus_lo_max {
            println!("    {n:<22} {v:.3e}");
        }
        println!("  wrote {}", args.out.display());
    }
    Ok(())
}
