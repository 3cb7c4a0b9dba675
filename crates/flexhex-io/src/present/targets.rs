//! The JSON documents of the `reproduce` targets that have no presentation module of their
//! own: one function per target, shared by `flexhex reproduce NAME --json` and the Python
//! package's `flexhex.reproduce(NAME)`, so both faces produce one document.
//! Nothing here computes physics: each function only arranges the library's result.

use crate::output::rows;
use crate::present::mvs::{fig8_json, modes_json, robust_term_text, scaling_name, table4_json};
use flexhex::scenario::chen2001_ch4::{self, Ch4, WeightedLoop};
use flexhex::scenario::chen2001_pointing::Pointing;
use flexhex::scenario::chen2001_sec5_3;
use flexhex::scenario::chen2002_decoupling::PAPER_CLAIMS;
use flexhex::scenario::isolation::{self, Isolation, LoopFigures, ModePeak};
use flexhex::scenario::yang2016_fig8::{self, Fig8Result};
use flexhex::scenario::yang2016_gains::{self, GainStudy};
use flexhex::scenario::yang2016_modes::ModesStudy;
use serde_json::{Value, json};
use std::collections::BTreeMap;

/// The `source` line of the chen2002-decoupling summary.
pub const CHEN2002_SOURCE: &str = "reproduce chen2002-decoupling";

/// `chen2002.json`: the calibration summary (`summary.json` of the run, made with
/// [`CHEN2002_SOURCE`]) with the paper's claim per decoupler under `paper`.
pub fn chen2002_json(mut summary: Value) -> Value {
    summary["paper"] = PAPER_CLAIMS
        .iter()
        .map(|c| (c.decoupler.to_string(), Value::from(c.claim)))
        .collect::<serde_json::Map<_, _>>()
        .into();
    summary
}

/// `pointing.json` (Chen 2001 Figs. 2.4-2.5): per decoupler the mean separation (dB) over
/// 1-20 Hz and its modes, the paper's claim, and the identification samples.
pub fn pointing_json(res: &Pointing) -> Value {
    let mut table = serde_json::Map::new();
    for v in &res.validations {
        table.insert(
            v.name.to_string(),
            json!({ "separation_db_1_20_hz": v.separation_db, "modes": v.decoupler.modes }),
        );
    }
    json!({ "separation": table, "paper": "about 20 dB between the two channels over 1-20 Hz for the new method (Fig. 2.5); strong coupling with the J columns (Fig. 2.4)", "mp_identified_samples": res.identification_samples })
}

/// `yang2016_modes.json` (Yang 2016 Fig. 6): the model vs FEM table, log-sensitivities
/// `d ln f / d ln p` per parameter (modes 1..6), the two limiting variants (Hz).
pub fn yang2016_modes_json(s: &ModesStudy) -> Value {
    let mut j = modes_json(&s.comparison);
    let mut sens = serde_json::Map::new();
    for x in &s.log_sensitivity {
        sens.insert(x.parameter.to_string(), json!(x.d_ln_f_d_ln_p));
    }
    j["log_sensitivity_d_ln_f_d_ln_p"] = Value::Object(sens);
    j["variant_membranes_only_hz"] = json!(s.membranes_only_hz);
    j["variant_massless_legs_hz"] = json!(s.massless_legs_hz);
    j["within_7_percent_of_fem"] = json!(s.within_7_percent_of_fem);
    j
}

/// `yang2016_fig8.json` (Yang 2016 Sec. 5, Fig. 8): [`fig8_json`] with the real-time factor
/// of the whole run; `wall` = wall time of the run (s), the only entry no run reproduces.
pub fn yang2016_fig8_json(o: &yang2016_fig8::Options, r: &Fig8Result, wall: f64) -> Value {
    let mut j = fig8_json(o, r, wall);
    j["real_time_factor_rk4_10khz_with_inverse_dynamics"] = json!(1.0 / wall);
    j
}

/// `yang2016_gains.json` (Yang 2016 Sec. 6.3, Figs. 10-11): every gain case with its Table 4
/// figures (%) and the linearized loop's prediction, and the default reading with why.
pub fn yang2016_gains_json(o: &yang2016_gains::Options, s: &GainStudy) -> Value {
    let mut cases = Vec::new();
    for c in &s.cases {
        let t4 = table4_json(&c.options, &c.outcome);
        let lin = t4.get("linearized");
        let departs = c.outcome.error_exceeds_peak_at_s.to_vec();
        let first_departure = departs.iter().flatten().copied().reduce(f64::min);
        cases.push(json!({
            "default_reading": c.default_reading,
            "scaling": scaling_name(c.options.gain_scaling), "offset": c.options.offset,
            "k": c.options.gain, "robust": c.variant.name,
            "robust_term": robust_term_text(&c.options, &c.outcome.robust),
            "predicted_stable": lin.and_then(|l| l.get("sampled_stable")),
            "predicted_growth_rate_per_s": lin.and_then(|l| l.get("sampled_growth_rate_per_s")),
            "predicted_worst_percent": lin.and_then(|l| l.get("predicted_worst_percent")),
            "predicted_difference_percent": lin.and_then(|l| l.get("predicted_difference_percent")),
            "stable": c.outcome.diverged_at_s.is_none(),
            "diverged_at_s": c.outcome.diverged_at_s,
            "error_exceeds_peak_at_s": departs,
            "first_error_exceeds_peak_at_s": first_departure,
            "worst_table4_percent": t4.get("worst_percent"),
            "difference_percent": t4.get("difference_percent"),
            "time_domain_relative_error": t4.get("time_domain_relative_error"),
            "max_uncertainty_e_eor": t4.get("max_uncertainty_e_eor"),
        }));
    }
    json!({
        "trajectory": "Table 3, all six axes",
        "sample_rate_hz": o.sample_rate_hz,
        "duration_s": o.duration_s,
        "default_reading": {
            "gain_scaling": "model-inertia: F_q = F_m + M^ (K_P r + K_i int r) + tau_r (K_P 1/s, K_i 1/s^2)",
            "robust_term": "K_r sat(r/phi), K_r = 15, phi_i = K_r / (Lambda M^_ii) (balance condition)",
            "model_offset": 0.25,
            "why": "the only reading under which k = -10 diverges, k = 100 is stable with a large error and k = 6672 tracks within 1 %; eq. (72) as printed (absolute gains) makes k = 100 unstable with the +25 % model (K_P Lambda + K_i = 2100 N/m < 0.25 K of the membranes) and leaves 19 % errors at k = 6672; K_r sgn(r) with K_r = 15 chatters at the sample rate (time-domain errors ~1e4 %, invisible in the Table 4 bins); a 5 kHz boundary layer dominates K_P and makes every k track",
            "documented_in": "flexhex::mvs::control (module doc, Gain units); flexhex::mvs::linearized",
        },
        "note": "robust = none means K_r = 0 (the PI part of eq. 72 alone); predicted_* come from the sampled loop linearized about home (flexhex::mvs::linearized), which leaves out K_r sgn(r)",
        "cases": cases,
    })
}

/// `chen2001-sec5-3.json` (Chen 2001 Sec. 5.3, eqs. 5.74-5.79): the library's comparison
/// rows, each computed matrix beside the printed one, serialized as they are (field order
/// kept in the CLI's file; the Python package converts the same rows).
pub fn chen2001_sec5_3_doc(r: &chen2001_sec5_3::Outcome) -> &[chen2001_sec5_3::Comparison] {
    &r.rows
}

/// `ch4.json` (Chen 2001 Ch. 4, Theorems 4.1-4.3): the exact and grid `||W1 T_o||_inf` per
/// loop, the `L_i` vs `L_o` symmetry figures per decoupler, the weight and the grid.
pub fn chen2001_ch4_json(o: &chen2001_ch4::Options, r: &Ch4) -> Value {
    let by_loop = |f: &dyn Fn(&WeightedLoop) -> Value| {
        r.loops
            .iter()
            .map(|l| (l.name.clone(), f(l)))
            .collect::<BTreeMap<_, _>>()
    };
    let exact = by_loop(&|l| json!(l.hinf));
    let mut symmetry = BTreeMap::new();
    let mut li_lo = BTreeMap::new();
    for s in &r.symmetry {
        let f = &s.figures;
        li_lo.insert(s.name.clone(), f.li_minus_lo_max);
        symmetry.insert(
            s.name.clone(),
            json!({
                "li_minus_lo_max": f.li_minus_lo_max, "ti_minus_to_max": f.ti_minus_to_max,
                "si_minus_so_max": f.si_minus_so_max, "lo_max": f.lo_max,
                "offdiag_d1_p_d2": f.offdiag_d1_p_d2, "offdiag_d1_d2": f.offdiag_d1_d2,
            }),
        );
    }
    let (wc, n) = (r.crossover_rad_s, r.omega.len());
    let (w_lo, w_hi) = (
        r.omega.first().copied().unwrap_or(f64::NAN),
        r.omega.last().copied().unwrap_or(f64::NAN),
    );
    json!({
        "target": "chen2001-ch4",
        "source": "Chen 2001 Chapter 4, Theorems 4.1-4.3, Remark 4.4, eqs. 4.1-4.6, 4.15-4.19, 4.32",
        "seed": o.seed,
        "plant": "uw quiet box: P = (K - w^2 Mp + j w B)^-1, f_m -> p_s",
        "norm_method": "hamiltonian",
        "weight": format!("W1 = w(s) I, w = 0.1 (s/{wc:.1} + 1)/(s/{:.1} + 1)", r.weight_pole_rad_s),
        "crossover_rad_s": wc,
        "channel_crossover_ratio": r.channel_crossover_ratio,
        "grid": format!("{n} log points, {w_lo:.3}..{w_hi:.1} rad/s"),
        "hinf_weighted_t_o": exact,
        "hinf_peak_omega": by_loop(&|l| json!(l.peak_omega)),
        "hinf_tol": r.hinf_tol,
        "hinf_states": by_loop(&|l| json!(l.system.nstates())),
        "hinf_weighted_t_o_grid": by_loop(&|l| json!(l.grid_peak)),
        "hinf_peak_omega_grid": by_loop(&|l| json!(l.grid_peak_omega)),
        "hinf_weighted_t_o_dense_grid": by_loop(&|l| json!(l.dense_grid_peak)),
        "grid_vs_exact_max_rel_gap": r.grid_vs_exact_max_rel_gap,
        "dense_grid_vs_exact_max_rel_gap": r.dense_grid_vs_exact_max_rel_gap,
        "spectral_radius_bound": r.spectral_radius_bound,
        "li_minus_lo_max": li_lo,
        "symmetry": symmetry,
        "variant_stiffness_spread": r.variant_stiffness_spread,
        "notes": chen2001_ch4::NOTES,
    })
}

/// The state-space loop of one exact norm of [`chen2001_ch4_json`] as
/// `ch4_systems/NAME.json`: `a`, `b`, `c`, `d` as row lists (`flexhex lti norm --system`).
pub fn chen2001_ch4_system_json(l: &WeightedLoop) -> Value {
    let s = &l.system;
    json!({"a": rows(&s.a), "b": rows(&s.b), "c": rows(&s.c), "d": rows(&s.d)})
}

/// A channel row: `row` with the loop figures flattened into it.
fn with_figures(mut row: Value, f: &LoopFigures) -> Value {
    let figs = json!({"gain_margin": f.gain_margin, "phase_margin_deg": f.phase_margin_deg,
        "peak_sensitivity": f.peak_sensitivity, "phase_crossings_hz_deg": f.phase_crossings_hz_deg,
        "phase_margin_min_deg": f.phase_margin_min_deg});
    if let (Value::Object(m), Value::Object(f)) = (&mut row, figs) {
        m.extend(f);
    }
    row
}

/// `[mode Hz, open-loop peak Hz, dB]` per mode.
fn mode_peaks(m: &[ModePeak]) -> Value {
    json!(
        m.iter()
            .map(|p| [p.mode_hz, p.open_peak_hz, p.attenuation_db])
            .collect::<Vec<_>>()
    )
}

/// `isolation.json`: the dirty-box (IFF) and quiet-box (skyhook) attenuations (dB), per-mode
/// attenuations, stroke fractions and the loop margins per channel.
pub fn isolation_json(o: &isolation::Options, r: &Isolation) -> Value {
    let (d, q) = (&r.dirty, &r.quiet);
    let margins: Vec<Value> = d.channels.iter().map(|c| {
        with_figures(json!({"channel": c.channel, "suspension_hz": c.suspension_hz, "gain": c.gain,
            "leak_rad_s": c.leak_rad_s, "closed_loop_damping_estimate": c.closed_loop_damping_estimate}), &c.figures)
    }).collect();
    let qmargins: Vec<Value> = q.channels.iter().map(|c| {
        with_figures(json!({"channel": c.channel, "suspension_hz": c.suspension_hz, "open_loop_damping": c.open_loop_damping,
            "skyhook_gain_n_s_per_m": c.skyhook_gain_n_s_per_m, "leak_rad_s": c.leak_rad_s}), &c.figures)
    }).collect();
    json!({
        "target": "isolation",
        "plant": "uw nonlinear (RK4, gravity), 5 kHz, ChainConfig default DAC/ADC quantization and force noise",
        "seed": o.seed, "sample_rate_hz": r.sample_rate_hz, "duration_s": o.duration_s,
        "design_target_db": o.target_db, "band_hz": r.band_hz,
        "attenuation_db": {"dirty": d.attenuation_db, "quiet": q.attenuation_db},
        "attenuation_at_modes_db": {"dirty": mode_peaks(&r.modes.dirty), "quiet": mode_peaks(&r.modes.quiet),
            "min_db": r.modes.min_db, "window": r.modes.window},
        "target_met": d.target_met, "stable": r.stable, "max_stroke_fraction": r.max_stroke_fraction,
        "controller_faults": d.closed.controller_faults, "max_stroke_fraction_open": d.open.max_stroke_fraction,
        "margins": margins,
        "quiet": {
            "design_target_db": o.target_db, "target_met": q.target_met, "attenuation_db": q.attenuation_db,
            "attenuation_at_open_peak_db": r.quiet_attenuation_at_open_peak_db,
            "open_peak": [q.open_peak.freq_hz, q.open_peak.value],
            "closed_peak": [q.closed_peak.freq_hz, q.closed_peak.value],
            "base_acc_std_m_s2": o.base_acc_m_s2, "stable": q.stable,
            "max_stroke_fraction": q.closed.max_stroke_fraction,
            "max_stroke_fraction_open": q.open.max_stroke_fraction,
            "max_command_n": q.closed.max_command_n, "controller_faults": q.closed.controller_faults,
            "margins": qmargins,
        },
        "notes": isolation::notes(o),
    })
}
