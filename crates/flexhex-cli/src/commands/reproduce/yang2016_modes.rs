//! `reproduce yang2016-modes`: linearized modes of the 6-MVS about home vs the FEM body
//! modes of Yang 2016 Fig. 6, and which parameters set them (log-sensitivities
//! `d ln f / d ln p` and two limiting variants).

use super::Args;
use crate::commands::mvs::{modes_json, modes_svg};
use crate::error::{CliError, CliResult};
use crate::output::{to_json, write_json};
use flexhex::mvs::modes::{FEM_FIG6_HZ, linear_modes};
use flexhex::mvs::{Mechanism, MvsParams};
use serde_json::json;

fn freqs(p: &MvsParams) -> CliResult<[f64; 6]> {
    let m = Mechanism::new(p).map_err(|e| CliError::input(format!("mvs: {e}")))?;
    Ok(linear_modes(&m)
        .map_err(|e| CliError::input(format!("mvs modes: {e}")))?
        .natural_frequencies_hz)
}

type Scale = fn(&mut MvsParams, f64);

/// Run the target.
pub fn run(args: &Args) -> CliResult<()> {
    let p0 = MvsParams::yang2016();
    let m = Mechanism::new(&p0).map_err(|e| CliError::input(format!("mvs: {e}")))?;
    let warnings: Vec<String> = p0.warnings().iter().map(|w| w.to_string()).collect();
    let mut j = modes_json(&m, &warnings)?;
    let f0 = freqs(&p0)?;
    let params: [(&str, Scale); 7] = [
        ("membrane_stiffness k_e", |p, s| p.membrane_stiffness *= s),
        ("flexure_stiffness k_theta", |p, s| p.flexure_stiffness *= s),
        ("platform_mass m", |p, s| p.platform_mass *= s),
        ("platform_inertia I", |p, s| p.platform_inertia *= s),
        ("actuator_mass m_di", |p, s| p.actuator_mass *= s),
        ("rod_mass m_si", |p, s| p.rod_mass *= s),
        ("rod_inertia I_si", |p, s| p.rod_inertia_transverse *= s),
    ];
    let mut sens = serde_json::Map::new();
    for (name, f) in params {
        let (mut pp, mut pm) = (p0.clone(), p0.clone());
        f(&mut pp, 1.01);
        f(&mut pm, 1.0 / 1.01);
        let (fp, fm) = (freqs(&pp)?, freqs(&pm)?);
        let s: Vec<f64> = (0..6)
            .map(|k| (fp[k] / fm[k]).ln() / (1.01f64 * 1.01).ln())
            .collect();
        sens.insert(name.to_string(), json!(s));
    }
    let mut no_flex = p0.clone();
    no_flex.flexure_stiffness = 1e-9;
    let mut light_legs = p0.clone();
    light_legs.actuator_mass = 1e-9;
    light_legs.rod_mass = 1e-9;
    light_legs.rod_inertia_transverse = 0.0;
    light_legs.rod_inertia_axial = 0.0;
    j["log_sensitivity_d_ln_f_d_ln_p"] = serde_json::Value::Object(sens);
    j["variant_membranes_only_hz"] = json!(freqs(&no_flex)?);
    j["variant_massless_legs_hz"] = json!(freqs(&light_legs)?);
    j["within_7_percent_of_fem"] =
        json!((0..6).all(|k| ((f0[k] - FEM_FIG6_HZ[k]) / FEM_FIG6_HZ[k]).abs() < 0.07));
    write_json(&args.out.join("yang2016_modes.json"), &j)?;
    modes_svg(&args.out.join("yang2016_modes.svg"), &j)?;
    if args.json {
        println!("{}", to_json(&j)?);
    } else {
        println!("mode  model (Hz)  FEM (Hz)  dev (%)  membranes only  massless legs");
        for k in 0..6 {
            println!(
                "{:>4}  {:>10.3}  {:>8.2}  {:>+7.2}  {:>14.3}  {:>13.3}",
                k + 1,
                f0[k],
                FEM_FIG6_HZ[k],
                (f0[k] - FEM_FIG6_HZ[k]) / FEM_FIG6_HZ[k] * 100.0,
                j["variant_membranes_only_hz"][k]
                    .as_f64()
                    .unwrap_or(f64::NAN),
                j["variant_massless_legs_hz"][k]
                    .as_f64()
                    .unwrap_or(f64::NAN),
            );
        }
        println!("log-sensitivities d ln f / d ln p (modes 1..6):");
        if let Some(obj) = j["log_sensitivity_d_ln_f_d_ln_p"].as_object() {
            for (name, v) in obj {
                let cells: Vec<String> = v
                    .as_array()
                    .map(|a| {
                        a.iter()
                            .map(|x| format!("{:>7.3}", x.as_f64().unwrap_or(0.0)))
                            .collect()
                    })
                    .unwrap_or_default();
                println!("  {name:<28}{}", cells.join(""));
            }
        }
        println!("wrote {}", args.out.display());
    }
    Ok(())
}
