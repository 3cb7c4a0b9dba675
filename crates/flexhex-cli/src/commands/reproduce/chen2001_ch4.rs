//! `flexhex reproduce chen2001-ch4`: Chen 2001 Chapter 4, Theorems 4.1-4.3 as numbers on the
//! `uw` hexapod, computed by [`flexhex::scenario::chen2001_ch4`]. Writes `ch4.json`,
//! `ch4_loops.svg` (`sigma_max` of `L_i` and `L_o`, similarity vs `J^T`) and the state-space
//! loops of the exact norms as `ch4_systems/NAME.json` (`a`, `b`, `c`, `d`; `flexhex lti norm
//! --system` reads them).

use super::Args;
use crate::error::{CliError, CliResult};
use crate::progress::Bar;
use flexhex::scenario::ScenarioError;
use flexhex::scenario::chen2001_ch4::{self, Options};
use flexhex_io::output::{rows, to_json, write_json};
use flexhex_io::plot::{Panel, Series, Style, write_svg};
use serde_json::json;
use std::collections::BTreeMap;

/// Run the reproduction.
pub fn run(args: &Args) -> CliResult<()> {
    let o = Options {
        seed: args.seed,
        ..Options::default()
    };
    let r = chen2001_ch4::run(&o, &Bar::new(args.json)).map_err(|e| match e {
        ScenarioError::Option { .. } => CliError::input(format!("reproduce chen2001-ch4: {e}")),
        ScenarioError::Step { .. } => CliError::runtime(format!("reproduce chen2001-ch4: {e}")),
    })?;
    let by_loop = |f: &dyn Fn(&chen2001_ch4::WeightedLoop) -> serde_json::Value| {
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
    let table = json!({
        "target": "chen2001-ch4",
        "source": "Chen 2001 Chapter 4, Theorems 4.1-4.3, Remark 4.4, eqs. 4.1-4.6, 4.15-4.19, 4.32",
        "seed": o.seed,
        "plant": "uw quiet box: P = (K - w^2 Mp + j w B)^-1, f_m -> p_s",
        "norm_method": "hamiltonian",
        "weight": format!("W1 = w(s) I, w = 0.1 (s/{wc:.1} + 1)/(s/{:.1} + 1)", r.weight_pole_rad_s),
        "crossover_rad_s": wc,
        "channel_crossover_ratio": r.channel_crossover_ratio,
        "grid": format!("{n} log points, {:.3}..{:.1} rad/s", r.omega[0], r.omega[n - 1]),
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
    });
    let hz: Vec<f64> = r
        .omega
        .iter()
        .map(|w| w / (2.0 * std::f64::consts::PI))
        .collect();
    let mut series = Vec::new();
    for (name, label) in [("similarity", "similarity"), ("jacobian_transpose", "J^T")] {
        let s = r.symmetry.iter().find(|s| s.name == name).ok_or_else(|| {
            CliError::runtime(format!("reproduce chen2001-ch4: {name} design missing"))
        })?;
        for (what, y, style) in [
            ("L_i", &s.sigma_l_i, Style::Line),
            ("L_o", &s.sigma_l_o, Style::Dashed),
        ] {
            let label = format!("{label} {what}");
            series.push(Series {
                label,
                x: hz.clone(),
                y: y.clone(),
                style,
            });
        }
    }
    let sys_dir = args.out.join("ch4_systems");
    std::fs::create_dir_all(&sys_dir)
        .map_err(|e| CliError::Runtime(format!("--out {}: {e}", sys_dir.display())))?;
    for l in &r.loops {
        let s = &l.system;
        let file = json!({"a": rows(&s.a), "b": rows(&s.b), "c": rows(&s.c), "d": rows(&s.d)});
        write_json(&sys_dir.join(format!("{}.json", l.name)), &file)?;
    }
    let panel = Panel {
        title: "uw: sigma_max of L_i = K'P and L_o = PK', similarity vs J^T".into(),
        x_label: "frequency (Hz)".into(),
        y_label: "sigma_max".into(),
        log_x: true,
        log_y: true,
        series,
        bands: Vec::new(),
    };
    write_svg(&args.out.join("ch4_loops.svg"), &[panel], 900, 450)?;
    write_json(&args.out.join("ch4.json"), &table)?;
    if args.json {
        println!("{}", to_json(&table)?);
        return Ok(());
    }
    println!("chen2001-ch4 (hamiltonian):");
    println!(
        "  ||W1 T_o|| (same loci); lower bound sup |w| rho(T) on the grid {:.6}",
        r.spectral_radius_bound
    );
    println!(
        "    {:<22} {:>10} {:>10} {:>12}",
        "controller", "exact", "grid", "peak rad/s"
    );
    let mut loops: Vec<_> = r.loops.iter().collect();
    loops.sort_by(|a, b| a.name.cmp(&b.name));
    for l in loops {
        let n = &l.name;
        println!(
            "    {n:<22} {:>10.6} {:>10.6} {:>12.1}",
            l.hinf, l.grid_peak, l.peak_omega
        );
    }
    println!(
        "  max gap exact vs grid {:.2e}, vs dense grid {:.2e}",
        r.grid_vs_exact_max_rel_gap, r.dense_grid_vs_exact_max_rel_gap
    );
    println!("  max |L_i - L_o|:");
    let mut sym: Vec<_> = r.symmetry.iter().collect();
    sym.sort_by(|a, b| a.name.cmp(&b.name));
    for s in sym {
        println!("    {:<22} {:.3e}", s.name, s.figures.li_minus_lo_max);
    }
    println!("  wrote {}", args.out.display());
    Ok(())
}
