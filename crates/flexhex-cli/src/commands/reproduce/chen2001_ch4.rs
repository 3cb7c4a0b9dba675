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
use flexhex_io::output::{to_json, write_json};
use flexhex_io::plot::{Panel, Series, Style, write_svg};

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
    let table = flexhex_io::present::targets::chen2001_ch4_json(&o, &r);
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
        let file = flexhex_io::present::targets::chen2001_ch4_system_json(l);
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
