//! Channel plants and SISO design helpers: crossover / phase-margin placement (lead or lag
//! plus optional PI), integral force feedback gain for maximum damping, closed-loop poles.
//!
//! After static decoupling (Chen 2001, eq. 4.15 with `D1 P D2 = Lambda(s)` diagonal) each
//! channel is a SISO plant; for a hexapod on flexures it is the second-order
//! `m_i s^2 + b_i s + k_i` of one decoupled mode, with the sensor choosing the numerator
//! ([`PlantOutput`]).

use super::ControlError;
use super::compensator::Compensator;
use super::margins::{Margins, margins};
use super::poly::{poly_add, poly_eval, poly_mul, poly_roots};
use crate::lti::log_grid_rad as log_grid;
use num_complex::Complex64;

/// What the channel's sensor measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlantOutput {
    /// Displacement `x`: `P(s) = 1 / (m s^2 + b s + k)` (m/N).
    Position,
    /// Velocity: `P(s) = s / (m s^2 + b s + k)`.
    Velocity,
    /// Acceleration: `P(s) = s^2 / (m s^2 + b s + k)`.
    Acceleration,
    /// Force in a sensor in series between the suspension (actuator in parallel with the
    /// flexure) and the mass, `f = m x''`: `P(s) = m s^2 / (m s^2 + b s + k)` (N/N). On a
    /// rigid base it is minus the force the strut transmits to the base: the dirty box
    /// force loop, collocated with the actuator (the plant of integral force feedback).
    Force,
}

/// A decoupled channel `m s^2 + b s + k` driven by a force, measured by [`PlantOutput`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChannelPlant {
    /// Modal mass `m` (kg, or kg m^2 for a rotation).
    pub mass: f64,
    /// Modal damping `b` (N s/m).
    pub damping: f64,
    /// Modal stiffness `k` (N/m).
    pub stiffness: f64,
    /// Sensor.
    pub output: PlantOutput,
}

impl ChannelPlant {
    /// A channel plant.
    ///
    /// # Errors
    /// [`ControlError::Parameter`] when `mass <= 0`, `damping < 0` or `stiffness < 0`.
    pub fn new(
        mass: f64,
        damping: f64,
        stiffness: f64,
        output: PlantOutput,
    ) -> Result<Self, ControlError> {
        let bad = |name: &str, value: f64, why| ControlError::Parameter {
            name: name.into(),
            value,
            why,
        };
        if !(mass.is_finite() && mass > 0.0) {
            return Err(bad("mass", mass, "must be positive and finite"));
        }
        if !(damping.is_finite() && damping >= 0.0) {
            return Err(bad("damping", damping, "must be non-negative and finite"));
        }
        if !(stiffness.is_finite() && stiffness >= 0.0) {
            return Err(bad(
                "stiffness",
                stiffness,
                "must be non-negative and finite",
            ));
        }
        Ok(Self {
            mass,
            damping,
            stiffness,
            output,
        })
    }

    /// Transfer function `(num, den)`, highest power first.
    pub fn to_tf(&self) -> (Vec<f64>, Vec<f64>) {
        let den = vec![self.mass, self.damping, self.stiffness];
        let num = match self.output {
            PlantOutput::Position => vec![1.0],
            PlantOutput::Velocity => vec![1.0, 0.0],
            PlantOutput::Acceleration => vec![1.0, 0.0, 0.0],
            PlantOutput::Force => vec![self.mass, 0.0, 0.0],
        };
        (num, den)
    }

    /// `P(s)` at complex `s`.
    pub fn eval(&self, s: Complex64) -> Complex64 {
        let (n, d) = self.to_tf();
        poly_eval(&n, s) / poly_eval(&d, s)
    }

    /// `P(jw)`, `w` in rad/s.
    pub fn freq(&self, w: f64) -> Complex64 {
        self.eval(Complex64::new(0.0, w))
    }

    /// Undamped natural frequency `sqrt(k/m)` (rad/s).
    pub fn natural_frequency(&self) -> f64 {
        (self.stiffness / self.mass).sqrt()
    }
}

/// Closed-loop poles of the negative-feedback loop of a plant `(num, den)` and a
/// compensator: the roots of `den_P den_K + num_P num_K`.
///
/// # Errors
/// As [`poly_roots`].
pub fn closed_loop_poles(
    plant: (&[f64], &[f64]),
    k: &Compensator,
) -> Result<Vec<Complex64>, ControlError> {
    let (nk, dk) = k.to_tf();
    let cl = poly_add(&poly_mul(plant.1, &dk), &poly_mul(plant.0, &nk));
    poly_roots(&cl)
}

/// Damping ratio `-Re p / |p|` of a pole (1 for a pole at the origin's left on the real
/// axis, 0 for the origin).
pub fn damping_ratio(p: Complex64) -> f64 {
    let r = p.norm();
    if r == 0.0 { 0.0 } else { -p.re / r }
}

/// Result of [`LoopShape::design`]: the compensator and the margins it achieves.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopShape {
    /// The designed compensator: gain * lead/lag section(s) * optional PI zero * fixed part.
    pub compensator: Compensator,
    /// Phase added by the lead (positive) or lag (negative) at the crossover (deg).
    pub lead_phase_deg: f64,
    /// Margins of the designed loop on the verification grid (`wc/1e3 .. wc 1e3`).
    pub achieved: Margins,
}

impl LoopShape {
    /// Place the gain crossover of `L = P K` at `wc` (rad/s) with phase margin `pm_deg`.
    ///
    /// `K = g * lead(wc, phi) * [(s + wc/pi_ratio)/s] * fixed`: the optional PI zero sits a
    /// factor `pi_ratio` below crossover (integral action), `fixed` is any part kept as is
    /// (roll-off, notches; [`Compensator::identity`] for none). The lead (or lag) phase `phi`
    /// makes `arg L(j wc) = -180 + pm_deg`, one section when `|phi| < 80 deg`, two equal
    /// sections up to 160 deg; the gain `g` makes `|L(j wc)| = 1`.
    ///
    /// # Errors
    /// [`ControlError::Parameter`] for `wc <= 0`, `pm_deg` outside (0, 180) or
    /// `pi_ratio <= 1`; [`ControlError::Design`] when more than 160 deg of lead/lag is needed
    /// or `P K` vanishes at `wc`.
    pub fn design(
        plant: impl Fn(f64) -> Complex64,
        wc: f64,
        pm_deg: f64,
        pi_ratio: Option<f64>,
        fixed: &Compensator,
    ) -> Result<Self, ControlError> {
        if !(wc.is_finite() && wc > 0.0) {
            return Err(ControlError::Parameter {
                name: "wc".into(),
                value: wc,
                why: "must be positive and finite",
            });
        }
        if !(pm_deg > 0.0 && pm_deg < 180.0) {
            return Err(ControlError::Parameter {
                name: "pm_deg".into(),
                value: pm_deg,
                why: "must lie in (0, 180) deg",
            });
        }
        let mut base = fixed.clone();
        if let Some(r) = pi_ratio {
            if !(r.is_finite() && r > 1.0) {
                return Err(ControlError::Parameter {
                    name: "pi_ratio".into(),
                    value: r,
                    why: "must be above 1 (the PI zero below crossover)",
                });
            }
            base = Compensator::pi_zero(wc / r)?.then(&base);
        }
        let pl = plant(wc) * base.freq(wc);
        if !(pl.norm() > 0.0 && pl.norm().is_finite()) {
            return Err(ControlError::Design {
                why: format!("|P K_fixed| at wc = {wc} rad/s is {}", pl.norm()),
            });
        }
        let need = (-180.0 + pm_deg - pl.arg().to_degrees() + 180.0).rem_euclid(360.0) - 180.0;
        let lead = if need.abs() < 1e-12 {
            Compensator::identity()
        } else if need.abs() < 80.0 {
            Compensator::lead_at(wc, need.to_radians())?
        } else if need.abs() < 160.0 {
            let half = Compensator::lead_at(wc, (need / 2.0).to_radians())?;
            half.clone().then(&half)
        } else {
            return Err(ControlError::Design {
                why: format!(
                    "needs {need:.1} deg of lead/lag at wc = {wc} rad/s (more than 160 deg)"
                ),
            });
        };
        let open = lead.then(&base);
        let g = 1.0 / (plant(wc) * open.freq(wc)).norm();
        let compensator = open.scaled(g);
        let grid = log_grid(wc * 1e-3, wc * 1e3, 3000)?;
        let achieved = margins(|w| plant(w) * compensator.freq(w), &grid)?;
        Ok(Self {
            compensator,
            lead_phase_deg: need,
            achieved,
        })
    }
}

/// Result of [`iff_max_damping`].
#[derive(Debug, Clone, PartialEq)]
pub struct IffDesign {
    /// The compensator `g / (s + wi)`.
    pub compensator: Compensator,
    /// The chosen gain `g`.
    pub gain: f64,
    /// Smallest damping ratio of the closed-loop poles (the maximized quantity).
    pub damping: f64,
    /// Closed-loop poles at that gain.
    pub poles: Vec<Complex64>,
}

/// Integral force feedback gain for maximum damping: the `g` of `K = g/(s + wi)` that
/// maximizes the smallest damping ratio of the closed-loop poles of `plant` (a 200-point
/// log scan of `g` over `[1e-4, 1e4] g0`, `g0` the gain with `|K P| = 1` at `2 wn`, then
/// golden-section refinement).
///
/// # Errors
/// [`ControlError::Parameter`] for `wi <= 0` (the pure integrator leaves a closed-loop pole at
/// the origin) or a plant without stiffness; errors of [`closed_loop_poles`].
pub fn iff_max_damping(plant: &ChannelPlant, wi: f64) -> Result<IffDesign, ControlError> {
    if !(wi.is_finite() && wi > 0.0) {
        return Err(ControlError::Parameter {
            name: "wi".into(),
            value: wi,
            why: "must be positive (leaky integrator)",
        });
    }
    let wn = plant.natural_frequency();
    if wn.is_nan() || wn <= 0.0 {
        return Err(ControlError::Parameter {
            name: "stiffness".into(),
            value: plant.stiffness,
            why: "must be positive for an IFF design",
        });
    }
    let (num, den) = plant.to_tf();
    // gain scale: |K P| = 1 at 2 wn
    let w2 = 2.0 * wn;
    let scale = Complex64::new(wi, w2).norm() / plant.freq(w2).norm();
    let zeta = |lg: f64| -> Result<(f64, Vec<Complex64>), ControlError> {
        let k = Compensator::iff(lg.exp(), wi)?;
        let p = closed_loop_poles((&num, &den), &k)?;
        let z = p
            .iter()
            .map(|p| damping_ratio(*p))
            .fold(f64::INFINITY, f64::min);
        Ok((z, p))
    };
    let (lo, hi) = ((1e-4 * scale).ln(), (1e4 * scale).ln());
    let n = 200;
    let mut best = (lo, f64::NEG_INFINITY);
    for i in 0..n {
        let lg = lo + (hi - lo) * i as f64 / (n - 1) as f64;
        let (z, _) = zeta(lg)?;
        if z > best.1 {
            best = (lg, z);
        }
    }
    let step = (hi - lo) / (n - 1) as f64;
    let (mut a, mut b) = (best.0 - step, best.0 + step);
    let gr = (5f64.sqrt() - 1.0) / 2.0;
    for _ in 0..80 {
        let c = b - gr * (b - a);
        let d = a + gr * (b - a);
        if zeta(c)?.0 > zeta(d)?.0 {
            b = d;
        } else {
            a = c;
        }
    }
    let lg = (a + b) / 2.0;
    let (z, poles) = zeta(lg)?;
    let (lg, z, poles) = if z >= best.1 {
        (lg, z, poles)
    } else {
        let (z0, p0) = zeta(best.0)?;
        (best.0, z0, p0)
    };
    Ok(IffDesign {
        compensator: Compensator::iff(lg.exp(), wi)?,
        gain: lg.exp(),
        damping: z,
        poles,
    })
}
