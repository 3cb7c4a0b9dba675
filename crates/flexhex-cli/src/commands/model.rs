//! `flexhex model`: geometry summary, Jacobian, Mp, K, B, modes, Cartesian stiffness and
//! compliance, and the precondition checks of the decoupling methods.

use crate::args::HexapodArgs;
use crate::error::{CliError, CliResult};
use flexhex::Matrix6;
use flexhex::decouple::check_proportional;
use flexhex::model::{
    JointSpaceModel, cartesian_compliance_about, cartesian_stiffness_about, sorted_eigen,
};
use flexhex_io::output::{rows, to_json};
use nalgebra::Point3;
use serde_json::json;

/// Arguments of `flexhex model`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    hexapod: HexapodArgs,
    /// Reference point of J and the Cartesian matrices, `X,Y,Z` in {P} (m; default: the
    /// payload centre of mass).
    #[arg(long, value_name = "X,Y,Z")]
    about: Option<String>,
    /// Print JSON instead of tables.
    #[arg(long)]
    json: bool,
    /// Also write the JSON document (as `--json` prints it) to FILE: JSON, or a MAT-file if
    /// FILE ends in `.mat` (the JSON keys as variables: `jacobian`, `mass_matrix`, ... as 6x6
    /// doubles, `preconditions` a struct).
    #[arg(long, value_name = "FILE")]
    out: Option<std::path::PathBuf>,
    /// Also write the frequency response of the joint-space plant from motor forces to strut
    /// length changes (`(Mp s^2 + B s + K)^-1`, m/N, Chen 2001 eq. 1.9) as CSV: `freq_hz`, then
    /// `mag_db_r{o}_c{i}` (dB re 1 m/N) and `phase_deg_r{o}_c{i}`, o = output (strut length
    /// o), i = input (motor force i), 1..6, order (output, input) as `frf --csv`; 400
    /// log-spaced frequencies from a tenth of the lowest mode to ten times the highest.
    #[arg(long, value_name = "FILE.csv")]
    csv: Option<std::path::PathBuf>,
    /// Also write DIR/index.html: the hexapod in 3-D (drag to orbit) with an animation of
    /// each natural mode and its frequency; a self-contained page (no network).
    #[arg(long, value_name = "DIR")]
    report: Option<std::path::PathBuf>,
    /// Also write the hexapod as a TOML config (explicit joints) to FILE.
    #[arg(long, value_name = "FILE")]
    save_config: Option<std::path::PathBuf>,
}

fn offdiag_rel(m: &Matrix6) -> f64 {
    let mut off: f64 = 0.0;
    for i in 0..6 {
        for j in 0..6 {
            if i != j {
                off = off.max(m[(i, j)].abs());
            }
        }
    }
    off / m.amax()
}

/// Format a matrix entry for reading: round-off below `1e-12` of the largest entry shows
/// as 0, moderate magnitudes in fixed point, others in scientific notation.
pub fn fmt_entry(x: f64, scale: f64) -> String {
    let a = x.abs();
    if a < 1e-12 * scale {
        format!("{:>11}", "0")
    } else if (1e-3..1e5).contains(&a) {
        format!("{x:>11.5}")
    } else {
        format!("{x:>11.4e}")
    }
}

fn print_matrix(title: &str, m: &Matrix6) {
    println!("{title}");
    let scale = m.amax();
    for i in 0..6 {
        let row: Vec<String> = (0..6).map(|j| fmt_entry(m[(i, j)], scale)).collect();
        println!("  {}", row.join(" "));
    }
}

/// The `--csv` table: the quiet-box response (motor force -> strut length) on the default
/// band of [`flexhex::analysis::default_band_hz`].
fn response_csv(model: &JointSpaceModel) -> CliResult<String> {
    let err = |e: String| CliError::input(format!("model --csv: {e}"));
    let band = flexhex::analysis::default_band_hz(model).map_err(|e| err(e.to_string()))?;
    let freq = flexhex::lti::log_grid_hz(band[0], band[1], 400).map_err(|e| err(e.to_string()))?;
    let h = model
        .frequency_response(flexhex::model::Problem::Quiet, &freq)
        .map_err(|e| err(e.to_string()))?;
    let pick = |f: &dyn Fn(num_complex::Complex<f64>) -> f64| -> Vec<Vec<Vec<f64>>> {
        (0..6)
            .map(|o| {
                (0..6)
                    .map(|i| h.iter().map(|m| f(m[(o, i)])).collect())
                    .collect()
            })
            .collect()
    };
    let mag = pick(&|z| 20.0 * z.norm().log10());
    let phase = pick(&|z| z.arg().to_degrees());
    Ok(flexhex_io::present::frf_csv::frf_csv(
        &freq,
        &[("mag_db", &mag), ("phase_deg", &phase)],
    ))
}

/// Run `flexhex model`.
///
/// # Errors
/// Bad preset/config/point or a singular model: [`CliError::Input`].
pub fn run(args: Args) -> CliResult<()> {
    let loaded = args.hexapod.load()?;
    let hex = &loaded.hexapod;
    let model = JointSpaceModel::new(hex).map_err(|e| CliError::input(format!("model: {e}")))?;
    let about = match &args.about {
        Some(s) => crate::args::parse_point("--about", s)?,
        None => Point3::origin(),
    };
    // Blame --about only when it was given; else the hexapod's own parameters failed.
    let blame = |e: &dyn std::fmt::Display| match &args.about {
        Some(s) => CliError::input(format!("--about {s}: {e}")),
        None => CliError::input(format!("model: {e}")),
    };
    let jac =
        flexhex::kinematics::jacobian_about(hex, &hex.home_bp, &about).map_err(|e| blame(&e))?;
    let kc = cartesian_stiffness_about(hex, &about).map_err(|e| blame(&e))?;
    let cc = cartesian_compliance_about(hex, &about).map_err(|e| blame(&e))?;
    let modes = model
        .modes()
        .map_err(|e| CliError::input(format!("modes: {e}")))?;
    if let Some(dir) = &args.report {
        let sc = flexhex::model::scene::scene(hex)
            .map_err(|e| CliError::input(format!("--report: {e}")))?;
        std::fs::create_dir_all(dir)
            .map_err(|e| CliError::Runtime(format!("--report {}: {e}", dir.display())))?;
        let page = flexhex_io::view3d::page(&format!("flexhex model: {} in 3-D", hex.name), &sc);
        flexhex_io::output::write_atomic(&dir.join("index.html"), page.as_bytes())?;
    }
    let (mp_eig, _) =
        sorted_eigen("Mp", &model.mp).map_err(|e| CliError::input(format!("Mp: {e}")))?;
    let (alpha, spread) = model.damping_ratio_spread();
    let prop = check_proportional(&model, 1e-9);
    let jtj = jac.transpose() * jac;
    let scaled = |m: &Matrix6| {
        let d: Vec<f64> = (0..6).map(|i| m[(i, i)]).collect();
        let mean = d.iter().sum::<f64>() / 6.0;
        d.iter().map(|x| (x - mean).abs()).fold(0.0, f64::max) / mean.abs().max(f64::MIN_POSITIVE)
            <= 1e-9
            && offdiag_rel(m) <= 1e-9
    };
    let preconditions = json!({
        "mp_spd": { "holds": mp_eig[0] > 0.0, "min_eigenvalue": mp_eig[0] },
        "b_equals_alpha_k": { "holds": prop.is_ok(), "alpha_s": alpha, "spread": spread,
            "needed_by": ["congruence", "pointing"] },
        "b_k_scaled_identity": { "holds": scaled(&model.b) && scaled(&model.k), "needed_by": ["similarity"] },
        "jtj_diagonal": { "holds": offdiag_rel(&jtj) <= 1e-9, "max_offdiag_relative": offdiag_rel(&jtj),
            "needed_by": ["jacobian-transpose", "jacobian-inverse"] },
        "bmx_diagonal": { "holds": offdiag_rel(&model.mx) <= 1e-9, "needed_by": ["jacobian-transpose", "jacobian-inverse"] },
    });
    let lengths = hex.home_lengths();
    if let Some(path) = &args.csv {
        flexhex_io::output::write_atomic(path, response_csv(&model)?.as_bytes())?;
    }
    if let Some(path) = &args.save_config {
        flexhex_io::output::write_atomic(path, flexhex_io::config::to_toml(hex).as_bytes())?;
    }
    if args.json || args.out.is_some() {
        let v = json!({
            "name": hex.name,
            "about_p": [about.x, about.y, about.z],
            "base_joints_b": hex.base_b.iter().map(|p| [p.x, p.y, p.z]).collect::<Vec<_>>(),
            "payload_joints_b": hex.payload_home_b().iter().map(|p| [p.x, p.y, p.z]).collect::<Vec<_>>(),
            "strut_lengths": lengths,
            "payload_mass": hex.payload.mass,
            "jacobian": rows(&jac),
            "mass_matrix": rows(&model.mp),
            "mass_matrix_eigenvalues": mp_eig,
            "mq": rows(&model.mq),
            "stiffness": rows(&model.k),
            "damping": rows(&model.b),
            "strut_mass": rows(&model.ms),
            "natural_frequencies_hz": modes.natural_frequencies_hz,
            "mode_shapes": rows(&modes.shapes),
            "cartesian_stiffness": rows(&kc),
            "compliance": rows(&cc),
            "preconditions": preconditions,
            "warnings": loaded.warnings,
        });
        if let Some(out) = &args.out {
            flexhex_io::output::write_doc(out, &v)?;
        }
        if args.json {
            println!("{}", to_json(&v)?);
            return Ok(());
        }
    }
    println!(
        "hexapod {}: payload {:.4} kg, struts {:?} m",
        hex.name,
        hex.payload.mass,
        lengths
            .iter()
            .map(|l| (l * 1e4).round() / 1e4)
            .collect::<Vec<_>>()
    );
    for w in &loaded.warnings {
        println!("warning: {w}");
    }
    println!(
        "reference point (in {{P}}): [{}, {}, {}] m",
        about.x, about.y, about.z
    );
    print_matrix("strut Jacobian J (dl = J dchi, chi = [theta; T]):", &jac);
    print_matrix("joint-space mass-inertia matrix Mp (kg):", &model.mp);
    println!(
        "eigenvalues of Mp (kg): {}",
        mp_eig
            .iter()
            .map(|x| format!("{x:.4}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    println!(
        "strut stiffness K (N/m): {:?}",
        (0..6).map(|i| model.k[(i, i)]).collect::<Vec<_>>()
    );
    println!(
        "strut damping B (N s/m): {:?}",
        (0..6).map(|i| model.b[(i, i)]).collect::<Vec<_>>()
    );
    println!(
        "strut moving mass Ms (kg): {:?}",
        (0..6).map(|i| model.ms[(i, i)]).collect::<Vec<_>>()
    );
    println!(
        "natural frequencies (Hz): {}",
        modes
            .natural_frequencies_hz
            .iter()
            .map(|x| format!("{x:.2}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    print_matrix("Cartesian stiffness J^T K J:", &kc);
    print_matrix("Cartesian compliance (J^T K J)^-1:", &cc);
    println!("preconditions:");
    println!("  Mp SPD ............................ {}", mp_eig[0] > 0.0);
    println!(
        "  B = alpha K (congruence, pointing)  {} (alpha = {alpha:.3e} s, spread {spread:.1e})",
        prop.is_ok()
    );
    println!(
        "  B, K scaled identity (similarity) . {}",
        scaled(&model.b) && scaled(&model.k)
    );
    println!(
        "  J^T J diagonal (J^T, J^-1) ........ {} (off-diagonal {:.2e} relative)",
        offdiag_rel(&jtj) <= 1e-9,
        offdiag_rel(&jtj)
    );
    Ok(())
}
