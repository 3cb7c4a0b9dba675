//! `flexhex stroke --mobility X,Y,Z,RX,RY,RZ [--about X,Y,Z] [--stroke M] [--out DIR]`: the
//! strut stroke a mobility box needs (first order from the Jacobian, each axis alone and the
//! box; exact inverse kinematics over the 2^k corners), the mobility a stroke allows, the
//! flexure joint angles, and a conditioning map of the Jacobian. Library:
//! `flexhex::analysis::stroke` (its doc states the rotation convention: a rotation vector in
//! {B} axes about the `--about` point, translation of that point in {B}).
//!
//! Writes JSON (stdout with `--json`, and `stroke.json` in `--out DIR`) and, in `--out DIR`,
//! `stroke_map.svg` (condition number and distance to singularity over the grid).

use crate::args::HexapodArgs;
use crate::args::parse_point;
use crate::error::{CliError, CliResult};
use flexhex::Vector6;
use flexhex::analysis::stroke::{
    AXES, ConditioningMap, MapOptions, conditioning_map, reachable, stroke_study,
};
use flexhex_io::output::{rows, to_json, write_atomic, write_json};
use nalgebra::Point3;
use serde_json::json;
use std::path::PathBuf;

/// The rotation conventions table of `flexhex stroke --help` (also in the README).
const CONVENTIONS: &str = "\
Rotation convention: a motion is the translation (X,Y,Z, m, {B} axes) of the --about point
and a rotation about that point given as a rotation vector theta = (RX,RY,RZ) (rad, {B}
axes), R = exp([theta]x) (axis theta/|theta|, angle |theta|).

  convention                                  rotation matrix       as our rotation vector theta
  flexhex (rotation vector, {B} axes)         exp([theta]x)         theta
  PI U->V->W, moving axes (U about X, then    Rx(U) Ry(V) Rz(W)     log(Rx(U) Ry(V) Rz(W)) =
    V about the moved Y, then W about the                           (U + VW/2, V - UW/2, W + UV/2)
    twice-moved Z); the same rotation as                            + third order
    W about Z, V about Y, U about X, fixed
  fixed-axis roll-pitch-yaw (a about X,       Rz(c) Ry(b) Rx(a)     (a - bc/2, b + ac/2, c - ab/2)
    then b about Y, then c about Z, fixed)                          + third order

From our theta to PI's: R = exp([theta]x), V = asin(R13), U = atan2(-R23, R33),
W = atan2(-R12, R11) (|V| < 90 deg). For micro-radian mobility the conventions agree to
first order (the second-order difference is below 1e-9 rad at 30 urad); for large rotations
convert.
PI's pivot point is our --about point.";

/// Arguments of `flexhex stroke`.
#[derive(clap::Args, Debug)]
#[command(after_long_help = CONVENTIONS)]
pub struct Args {
    #[command(flatten)]
    hexapod: HexapodArgs,
    /// Half-ranges of the mobility box `X,Y,Z,RX,RY,RZ` (m, m, m, rad, rad, rad): translations of
    /// the `--about` point in {B} and rotation-vector components in {B} axes about it.
    #[arg(long, value_name = "X,Y,Z,RX,RY,RZ")]
    mobility: String,
    /// Reference point of the motion and the Jacobian, `X,Y,Z` in {P} (m; default: the payload
    /// centre of mass).
    #[arg(long, value_name = "X,Y,Z")]
    about: Option<String>,
    /// Also answer the inverse question: the mobility reachable with the strut stroke `+-M` (m),
    /// per axis and as a scale of the box.
    #[arg(long, value_name = "M")]
    stroke: Option<f64>,
    /// The two axes of the conditioning map, among x, y, z, rx, ry, rz.
    #[arg(long, value_name = "A,B", default_value = "x,y")]
    map_axes: String,
    /// Half-spans of the map axes (m or rad); default 20 % of the mean strut length for a
    /// translation, 0.2 rad for a rotation.
    #[arg(long, value_name = "A,B")]
    map_span: Option<String>,
    /// Grid points per map axis.
    #[arg(long, default_value_t = 41)]
    map_n: usize,
    /// Output directory for `stroke.json` and `stroke_map.svg`.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print the JSON document instead of tables.
    #[arg(long)]
    json: bool,
}

/// User order `X,Y,Z,RX,RY,RZ` -> chi order `[RX,RY,RZ,X,Y,Z]`.
fn parse_mobility(s: &str) -> CliResult<Vector6> {
    let v: Vec<f64> = s
        .split(',')
        .map(|t| t.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| CliError::input(format!("--mobility: {s:?} is not six numbers")))?;
    if v.len() != 6 || v.iter().any(|x| !(x.is_finite() && *x >= 0.0)) {
        return Err(CliError::input(format!(
            "--mobility: {s:?} must be six finite non-negative half-ranges X,Y,Z,RX,RY,RZ (m, rad)"
        )));
    }
    Ok(Vector6::new(v[3], v[4], v[5], v[0], v[1], v[2]))
}

/// A 6-vector in chi order as the user's `{x, y, z, rx, ry, rz}` object.
fn named(v: &Vector6) -> serde_json::Value {
    json!({ "x": v[3], "y": v[4], "z": v[5], "rx": v[0], "ry": v[1], "rz": v[2] })
}

fn axis_index(flag: &str, name: &str) -> CliResult<usize> {
    AXES.iter()
        .position(|a| *a == name.trim().to_ascii_lowercase())
        .ok_or_else(|| {
            CliError::input(format!(
                "{flag}: {name:?} is not an axis (x, y, z, rx, ry, rz)"
            ))
        })
}

fn two<T>(flag: &str, s: &str, f: impl Fn(&str) -> CliResult<T>) -> CliResult<[T; 2]> {
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() != 2 {
        return Err(CliError::input(format!(
            "{flag}: {s:?} must be two values A,B"
        )));
    }
    Ok([f(parts[0])?, f(parts[1])?])
}

/// Run `flexhex stroke`.
///
/// # Errors
/// Bad arguments or hexapod: [`CliError::Input`]; IO: [`CliError::Runtime`].
pub fn run(args: Args) -> CliResult<()> {
    let loaded = args.hexapod.load()?;
    let hex = &loaded.hexapod;
    let mobility = parse_mobility(&args.mobility)?;
    let about = match &args.about {
        Some(s) => parse_point("--about", s)?,
        None => Point3::origin(),
    };
    let study = stroke_study(hex, &mobility, &about)
        .map_err(|e| CliError::input(format!("stroke: {e}")))?;
    let reach = match args.stroke {
        Some(s) => Some(
            reachable(hex, &mobility, &about, s)
                .map_err(|e| CliError::input(format!("--stroke: {e}")))?,
        ),
        None => None,
    };
    let axes = two("--map-axes", &args.map_axes, |t| {
        axis_index("--map-axes", t)
    })?;
    if axes[0] == axes[1] {
        return Err(CliError::input(format!(
            "--map-axes: {:?} names the same axis twice",
            args.map_axes
        )));
    }
    let mean_len = hex.home_lengths().iter().sum::<f64>() / 6.0;
    let span = match &args.map_span {
        Some(s) => two("--map-span", s, |t| {
            t.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite() && *x > 0.0)
                .ok_or_else(|| {
                    CliError::input(format!("--map-span: {t:?} is not a positive number"))
                })
        })?,
        None => axes.map(|a| if a < 3 { 0.2 } else { 0.2 * mean_len }),
    };
    let map = conditioning_map(
        hex,
        &about,
        &MapOptions {
            axes,
            span,
            n: args.map_n,
            offset: Vector6::zeros(),
        },
    )
    .map_err(|e| CliError::input(format!("--map: {e}")))?;
    let range = |r: &flexhex::analysis::stroke::StrutRange| {
        json!({ "min": r.min, "max": r.max, "overall_min": r.overall_min(),
            "overall_max": r.overall_max(), "total": r.total() })
    };
    let per_axis: serde_json::Map<String, serde_json::Value> = [3, 4, 5, 0, 1, 2]
        .iter()
        .map(|&k| (AXES[k].to_string(), json!(study.per_axis[k])))
        .collect();
    let doc = json!({
        "hexapod": hex.name,
        "convention": "motion of the --about point: translation in {B} (m), rotation vector in {B} axes about that point (rad); strut i at index i-1; lengths in m, angles in rad",
        "about_p": [about.x, about.y, about.z],
        "mobility": named(&mobility),
        "jacobian": rows(&study.jacobian),
        "jacobian_columns": ["rx", "ry", "rz", "x", "y", "z"],
        "per_axis_jacobian": per_axis,
        "jacobian_box": range(&study.jacobian_box),
        "ik_corners": range(&study.ik_corners),
        "corners": study.corners,
        "joint_angles": { "base": study.joint_angles.base, "payload": study.joint_angles.payload },
        "reachable": reach.as_ref().map(|r| json!({
            "stroke": r.stroke,
            "per_axis_jacobian": named(&r.per_axis_jacobian),
            "per_axis_exact": named(&r.per_axis_exact),
            "box_scale_jacobian": r.box_scale_jacobian,
            "box_scale_exact": r.box_scale_exact,
            "box_exact": named(&(mobility * r.box_scale_exact)),
        })),
        "map": {
            "axes": [AXES[map.axes[0]], AXES[map.axes[1]]],
            "u": map.u, "v": map.v,
            "condition": map.condition,
            "distance_to_singularity": map.distance,
            "length_scale": map.length_scale,
            "note": "condition[a][b] at (u[a], v[b]); J scaled to J diag(1/L,1/L,1/L,1,1,1); distance = sigma_min / sigma_min(home); null where a strut vanishes",
        },
        "warnings": loaded.warnings,
    });
    if let Some(dir) = &args.out {
        std::fs::create_dir_all(dir)
            .map_err(|e| CliError::runtime(format!("--out {}: {e}", dir.display())))?;
        write_json(&dir.join("stroke.json"), &doc)?;
        write_atomic(&dir.join("stroke_map.svg"), heat_svg(&map).as_bytes())?;
    }
    if args.json {
        println!("{}", to_json(&doc)?);
        return Ok(());
    }
    let um = |x: f64| x * 1e6;
    println!("hexapod {}: {} corners", hex.name, study.corners);
    println!(
        "strut  axis-alone max (um)  jacobian box (um)   exact IK corners (um)   joint angle base/payload (urad)"
    );
    for i in 0..6 {
        let alone = (0..6).map(|k| study.per_axis[k][i]).fold(0.0, f64::max);
        println!(
            "  {}    {:>10.4}          +-{:<10.4}     {:>9.4} .. {:<9.4}     {:.3} / {:.3}",
            i + 1,
            um(alone),
            um(study.jacobian_box.max[i]),
            um(study.ik_corners.min[i]),
            um(study.ik_corners.max[i]),
            um(study.joint_angles.base[i]),
            um(study.joint_angles.payload[i]),
        );
    }
    println!(
        "total: jacobian box {:.4} um, exact IK {:.4} um",
        um(study.jacobian_box.total()),
        um(study.ik_corners.total())
    );
    if let Some(r) = &reach {
        println!(
            "stroke +-{:.4e} m: box scale {:.6} (first order {:.6})",
            r.stroke, r.box_scale_exact, r.box_scale_jacobian
        );
    }
    if let Some(dir) = &args.out {
        println!("  wrote {}", dir.display());
    }
    Ok(())
}

/// Colour for `t` in [0, 1] (dark blue -> yellow).
fn colour(t: f64) -> String {
    let t = t.clamp(0.0, 1.0);
    let r = (255.0 * t) as u8;
    let g = (60.0 + 170.0 * t) as u8;
    let b = (140.0 * (1.0 - t)) as u8;
    format!("#{r:02x}{g:02x}{b:02x}")
}

/// Two heat maps side by side: log10 condition number and distance to singularity.
fn heat_svg(map: &ConditioningMap) -> String {
    let n = map.u.len();
    let cell = (360 / n.max(1)).max(2);
    let side = cell * n;
    let (w, h) = (2 * side + 160, side + 90);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    );
    let unit = |a: usize| if a < 3 { "rad" } else { "m" };
    let panels: [(&str, Vec<Vec<Option<f64>>>); 2] = [
        (
            "log10 condition number of J",
            map.condition
                .iter()
                .map(|r| r.iter().map(|c| c.map(f64::log10)).collect())
                .collect(),
        ),
        ("distance to singularity", map.distance.clone()),
    ];
    for (p, (title, vals)) in panels.iter().enumerate() {
        let x0 = 50 + p * (side + 60);
        let y0 = 30;
        let finite = vals.iter().flatten().flatten().filter(|v| v.is_finite());
        let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
        let spread = if hi > lo { hi - lo } else { 1.0 };
        s.push_str(&format!(
            "<text x=\"{x0}\" y=\"20\">{title} ({lo:.3} .. {hi:.3})</text>\n"
        ));
        for (a, row) in vals.iter().enumerate() {
            for (b, v) in row.iter().enumerate() {
                let fill = match v {
                    Some(v) if v.is_finite() => colour((v - lo) / spread),
                    _ => "#cccccc".to_string(),
                };
                // u along x (left to right), v along y (bottom to top).
                let x = x0 + a * cell;
                let y = y0 + (n - 1 - b) * cell;
                s.push_str(&format!(
                    "<rect x=\"{x}\" y=\"{y}\" width=\"{cell}\" height=\"{cell}\" fill=\"{fill}\"/>\n"
                ));
            }
        }
        let (ua, va) = (map.axes[0], map.axes[1]);
        s.push_str(&format!(
            "<text x=\"{x0}\" y=\"{}\">{} from {:.3e} to {:.3e} {} (right)</text>\n<text x=\"{x0}\" y=\"{}\">{} from {:.3e} to {:.3e} {} (up)</text>\n",
            y0 + side + 20,
            AXES[ua],
            map.u.first().copied().unwrap_or(0.0),
            map.u.last().copied().unwrap_or(0.0),
            unit(ua),
            y0 + side + 38,
            AXES[va],
            map.v.first().copied().unwrap_or(0.0),
            map.v.last().copied().unwrap_or(0.0),
            unit(va),
        ));
    }
    s.push_str("</svg>\n");
    s
}
