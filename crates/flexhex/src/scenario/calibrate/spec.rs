//! The calibration experiment derived from the hexapod ([`Spec::resolve`]), every part
//! settable.
//!
//! The `uw` preset keeps the paper's scenario ([`Options::chen2002`]) and each set part
//! replaces the paper's value. Any other hexapod gets a scenario derived from its design
//! model's undamped modes `f_1 <= ... <= f_6` (Hz), by these rules (each one a default that a
//! set part replaces):
//!
//! | part | rule |
//! | --- | --- |
//! | excitation cutoff | `2 f_6` (the UW experiment's 80 Hz is 1.8 x its 44.6 Hz top mode) |
//! | sample rate | `20 x` cutoff rounded up to 1, 2 or 5 x 10^k Hz (>= 40 `f_6`) |
//! | Welch `nperseg` | the power of two giving a resolution `rate / nperseg <= f_1 / 32` (the UW experiment's 0.61 Hz for its 19.7 Hz lowest mode), at least 256 |
//! | record length | identification `32 nperseg` samples, each validation `16 nperseg` (the UW ratios) |
//! | validation band | `[1.5 f_1, 2.25 f_6]` (the UW band's ratios, 30 / 19.7 and 100 / 44.6 Hz): above the lowest modes, where the mass matrix dominates, and containing the highest |
//! | stroke | 0.5 % of the mean home strut length |
//! | converters, noise | the UW chain: DAC +-100 N, force ADC +-200 N, accelerometer ADC +-50 m/s^2 (16 bits), 5 mN and 2 mm/s^2 RMS noise |
//! | excitation level | RMS per voice coil such that the largest peak of a pilot run (the linear design plant) of every motor force, base force, acceleration and strut extension is [`RANGE_FRACTION`] of its DAC/ADC range or stroke |
//! | design error | a counterweight of [`COUNTERWEIGHT_MASS_FRACTION`] of the payload mass, [`COUNTERWEIGHT_DISTANCE_RG`] smallest radii of gyration below the centre of mass (-z of {P}), taken off the true plant (the UW ratios: 1.5 kg of 12.03 kg at 0.2 m, radius of gyration 0.148 m), plus [`ManufacturingSpread::typical`] |
//! | studied channel | the reported channel the design-V decoupler separates worst |
//! | reported channels | all six |
//!
//! The counterweight is a fraction below one of the payload, so the true plant's mass is
//! never negative; a set counterweight that would leave no mass is an error naming it.
//!
//! What limits the identified-V separation these rules give (measured on
//! `examples/dehaeze_general.toml`, modes 915-1723 Hz, modal damping 0.3-0.5 %): the exact
//! (noise-free) frequency response of that decoupler on the true plant separates its worst
//! channel by 35.0 dB, the Welch estimate by 34.2 dB. The exact figure is set by the
//! true plant's 3 % strut-stiffness spread (V is built with the design `K`) where the band is
//! stiffness-controlled; the estimate's loss is sensor noise and quantization at the derived
//! excitation level. The resolution `rate / nperseg` need not resolve the modal half-power
//! bandwidths `2 zeta f_n` for these band means: there 24.4 Hz against 5-19 Hz, and a 4 x
//! finer resolution with as many averages changed the worst channel by 0.1 dB, 4 x the
//! averages by +0.6 dB.

use super::{CalibrateError, Counterweight, Options};
use crate::data::ClipCounts;
use crate::frf::WelchConfig;
use crate::geometry::Hexapod;
use crate::model::JointSpaceModel;
use crate::signal::excitation::{Amplitude, NoiseConfig, band_limited_noise};
use crate::sim::{ManufacturingSpread, PlantKind, Quantizer, run_experiment};
use nalgebra::Point3;

/// Fraction of each range (DAC, force ADC, accelerometer ADC, stroke) that the largest peak
/// of the pilot run is scaled to by the default excitation level: 1/4.
pub const RANGE_FRACTION: f64 = 0.25;

/// Default counterweight mass as a fraction of the payload mass: 1.5 / 12.031 (the UW
/// experiment's ratio).
pub const COUNTERWEIGHT_MASS_FRACTION: f64 = 1.5 / 12.031;

/// Default counterweight distance below the centre of mass in smallest radii of gyration
/// `sqrt(I_min / m)`: 0.20 m / 0.1484 m (the UW experiment's ratio).
pub const COUNTERWEIGHT_DISTANCE_RG: f64 = 1.348;

/// The parts of a calibration experiment a user may set (`None`: the default of the rules
/// in the module doc). Units SI; channels 0-based.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Spec {
    /// Sample rate (Hz).
    pub rate_hz: Option<f64>,
    /// RMS of each voice-coil excitation (N).
    pub excitation_rms_n: Option<f64>,
    /// Excitation low-pass cutoff (Hz).
    pub cutoff_hz: Option<f64>,
    /// Samples of the identification experiment.
    pub samples: Option<usize>,
    /// Samples of each validation experiment.
    pub validation_samples: Option<usize>,
    /// Welch segment length of the validation FRFs.
    pub nperseg: Option<usize>,
    /// Counterweight taken off the true plant (kg); 0 for none.
    pub counterweight_mass: Option<f64>,
    /// Counterweight position in {P} relative to the design centre of mass (m).
    pub counterweight_position_p: Option<[f64; 3]>,
    /// Scale of [`ManufacturingSpread::typical`] (0 = a perfect plant, 1 = typical).
    pub spread_scale: Option<f64>,
    /// Strut stroke (m).
    pub stroke_m: Option<f64>,
    /// DAC half range (N).
    pub dac_range_n: Option<f64>,
    /// Force ADC half range (N).
    pub force_range_n: Option<f64>,
    /// Accelerometer ADC half range (m/s^2).
    pub acc_range: Option<f64>,
    /// Base-force sensor noise RMS (N).
    pub force_noise_rms_n: Option<f64>,
    /// Accelerometer noise RMS (m/s^2).
    pub acc_noise_rms: Option<f64>,
    /// Validation band (Hz).
    pub band_hz: Option<(f64, f64)>,
    /// The studied channel (0-based).
    pub channel: Option<usize>,
    /// The reported channels (0-based).
    pub channels: Option<Vec<usize>>,
}

impl Spec {
    /// Overlay: every part set in `top` replaces this one's.
    pub fn overlay(&self, top: &Spec) -> Spec {
        macro_rules! pick {
            ($($f:ident),*) => { Spec { $($f: top.$f.clone().or_else(|| self.$f.clone()),)* } };
        }
        pick!(
            rate_hz,
            excitation_rms_n,
            cutoff_hz,
            samples,
            validation_samples,
            nperseg,
            counterweight_mass,
            counterweight_position_p,
            spread_scale,
            stroke_m,
            dac_range_n,
            force_range_n,
            acc_range,
            force_noise_rms_n,
            acc_noise_rms,
            band_hz,
            channel,
            channels
        )
    }

    /// The scenario for `design` (module doc: the paper's for `uw`, else the rules), with
    /// every set part applied; `plant` and `seed` as in [`Options`].
    ///
    /// # Errors
    /// [`CalibrateError::Parameter`] naming a set part out of range (a non-positive rate,
    /// a cutoff at or above Nyquist, a band outside `(0, Nyquist]`, a counterweight at least
    /// the payload mass, ...); [`CalibrateError::Model`] if the design has no modes;
    /// the pilot run's errors.
    pub fn resolve(
        &self,
        design: &Hexapod,
        plant: PlantKind,
        seed: u64,
    ) -> Result<Options, CalibrateError> {
        let paper = is_paper_design(design);
        let mut o = Options::chen2002(seed);
        o.design = design.clone();
        o.plant = plant;
        let modes = JointSpaceModel::new(design)?
            .modes()?
            .natural_frequencies_hz;
        let (f1, f6) = (modes[0], modes[5]);
        if !paper {
            if !(f1.is_finite() && f1 > 0.0 && f6.is_finite()) {
                return Err(CalibrateError::Parameter {
                    field: "design lowest mode (Hz)",
                    requirement: "positive (the defaults follow the modes)",
                    value: f1,
                });
            }
            o.excitation.cutoff_hz = 2.0 * f6;
            o.excitation.rate_hz = nice_ceil(20.0 * o.excitation.cutoff_hz);
        }
        if let Some(r) = self.rate_hz {
            positive("rate_hz", r)?;
            o.excitation.rate_hz = r;
        }
        let rate = o.excitation.rate_hz;
        if let Some(c) = self.cutoff_hz {
            positive("cutoff_hz", c)?;
            o.excitation.cutoff_hz = c;
        }
        if o.excitation.cutoff_hz >= rate / 2.0 {
            return Err(CalibrateError::Parameter {
                field: "cutoff_hz",
                requirement: "below the Nyquist frequency rate_hz / 2",
                value: o.excitation.cutoff_hz,
            });
        }
        if !paper {
            let nperseg = (32.0 * rate / f1).ceil().max(256.0);
            o.welch = WelchConfig::new(pow2_ceil(nperseg));
        }
        if let Some(n) = self.nperseg {
            if n < 64 {
                return Err(CalibrateError::Parameter {
                    field: "nperseg",
                    requirement: "at least 64",
                    value: n as f64,
                });
            }
            o.welch = WelchConfig::new(n);
        }
        let nperseg = o.welch.nperseg;
        if !paper {
            o.excitation.samples = nperseg.saturating_mul(32);
            o.validation_samples = nperseg.saturating_mul(16);
        }
        if let Some(n) = self.samples {
            o.excitation.samples = n;
        }
        if let Some(n) = self.validation_samples {
            o.validation_samples = n;
        }
        for (field, n) in [
            ("samples", o.excitation.samples),
            ("validation_samples", o.validation_samples),
        ] {
            if n < nperseg.saturating_mul(4) {
                return Err(CalibrateError::Parameter {
                    field,
                    requirement: "at least 4 x nperseg (a record too short for the Welch segments)",
                    value: n as f64,
                });
            }
        }
        if !paper {
            o.band_hz = band_rule(f1, f6);
            o.worst_channel = true;
        }
        if let Some((lo, hi)) = self.band_hz {
            if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && hi > lo && hi <= rate / 2.0) {
                return Err(CalibrateError::Parameter {
                    field: "band_hz",
                    requirement: "0 <= low < high <= rate_hz / 2",
                    value: if hi > lo { hi } else { lo },
                });
            }
            o.band_hz = (lo, hi);
        }
        if o.band_hz.1 > rate / 2.0 {
            o.band_hz.1 = rate / 2.0;
        }
        if let Some(c) = self.channel {
            o.channel = c;
            o.worst_channel = false;
        }
        if let Some(cs) = &self.channels {
            o.channels = cs.clone();
        }

        // Measurement chain.
        if !paper {
            let lengths = design.home_lengths();
            o.chain.stroke_m = 0.005 * lengths.iter().sum::<f64>() / 6.0;
        }
        o.chain.sample_rate_hz = rate;
        if let Some(s) = self.stroke_m {
            positive("stroke_m", s)?;
            o.chain.stroke_m = s;
        }
        let range = |field: &'static str, v: Option<f64>, q: &mut Quantizer| {
            if let Some(v) = v {
                positive(field, v)?;
                q.full_scale = v;
            }
            Ok::<(), CalibrateError>(())
        };
        range("dac_range_n", self.dac_range_n, &mut o.chain.dac)?;
        range("force_range_n", self.force_range_n, &mut o.chain.force_adc)?;
        range("acc_range", self.acc_range, &mut o.chain.acc_adc)?;
        if let Some(v) = self.force_noise_rms_n {
            nonneg("force_noise_rms_n", v)?;
            o.chain.force_noise_rms = v;
        }
        if let Some(v) = self.acc_noise_rms {
            nonneg("acc_noise_rms", v)?;
            o.chain.acc_noise_rms = v;
        }

        // Design error.
        let m = design.payload.mass;
        if !paper {
            let i_min = design
                .payload
                .inertia_c
                .symmetric_eigenvalues()
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min);
            let rg = (i_min.max(0.0) / m).sqrt();
            o.counterweight_removed = Some(Counterweight {
                mass: COUNTERWEIGHT_MASS_FRACTION * m,
                position_p: Point3::new(0.0, 0.0, -COUNTERWEIGHT_DISTANCE_RG * rg),
            });
        }
        if self.counterweight_mass.is_some() || self.counterweight_position_p.is_some() {
            let cur = o.counterweight_removed.unwrap_or(Counterweight {
                mass: 0.0,
                position_p: Point3::origin(),
            });
            let mass = self.counterweight_mass.unwrap_or(cur.mass);
            if !(mass.is_finite() && mass >= 0.0 && mass < m) {
                return Err(CalibrateError::Parameter {
                    field: "counterweight_mass",
                    requirement: "non-negative and below the payload mass (the true plant keeps a positive mass)",
                    value: mass,
                });
            }
            let position_p = match self.counterweight_position_p {
                Some(p) => {
                    for (i, v) in p.iter().enumerate() {
                        if !v.is_finite() {
                            return Err(CalibrateError::Parameter {
                                field: [
                                    "counterweight_position[0]",
                                    "counterweight_position[1]",
                                    "counterweight_position[2]",
                                ][i],
                                requirement: "finite",
                                value: *v,
                            });
                        }
                    }
                    Point3::new(p[0], p[1], p[2])
                }
                None => cur.position_p,
            };
            o.counterweight_removed = (mass > 0.0).then_some(Counterweight { mass, position_p });
        }
        if let Some(s) = self.spread_scale {
            nonneg("spread_scale", s)?;
            let t = ManufacturingSpread::typical();
            o.spread = ManufacturingSpread {
                payload_mass_rel: s * t.payload_mass_rel,
                com_m: s * t.com_m,
                inertia_rel: s * t.inertia_rel,
                strut_mass_rel: s * t.strut_mass_rel,
                stiffness_rel: s * t.stiffness_rel,
                damping_rel: s * t.damping_rel,
                joint_position_m: s * t.joint_position_m,
            };
        }

        // Excitation level.
        match self.excitation_rms_n {
            Some(a) => {
                positive("excitation_rms_n", a)?;
                o.excitation.amplitude = Amplitude::Rms(a);
                o.validation_rms_n = a;
            }
            None if !paper => {
                let a = pilot_rms(&o)?;
                o.excitation.amplitude = Amplitude::Rms(a);
                o.validation_rms_n = a;
            }
            None => {}
        }
        Ok(o)
    }
}

/// True for the `uw` preset's design exactly (which keeps the paper's scenario).
pub fn is_paper_design(design: &Hexapod) -> bool {
    *design == crate::reference::uw()
}

/// The default validation band of a hexapod other than `uw`: `[1.5 f_1, 2.25 f_6]` of the design
/// modes (Hz).
///
/// # Errors
/// [`CalibrateError::Model`] if the design has no modes.
pub fn derived_band_hz(design: &Hexapod) -> Result<(f64, f64), CalibrateError> {
    let m = JointSpaceModel::new(design)?
        .modes()?
        .natural_frequencies_hz;
    Ok(band_rule(m[0], m[5]))
}

/// `[1.5 f_1, 2.25 f_6]` (Hz).
fn band_rule(f1: f64, f6: f64) -> (f64, f64) {
    (1.5 * f1, 2.25 * f6)
}

/// The excitation RMS of the rule (module doc): a pilot run of the linear design plant at
/// 1 % of the DAC range RMS, `min(samples, 8 nperseg)` samples, scaled so its largest peak
/// per quantity is [`RANGE_FRACTION`] of the range.
fn pilot_rms(o: &Options) -> Result<f64, CalibrateError> {
    let pilot_level = 0.01 * o.chain.dac.full_scale;
    let cfg = NoiseConfig {
        samples: o.excitation.samples.min(o.welch.nperseg.saturating_mul(8)),
        amplitude: Amplitude::Rms(pilot_level),
        ..o.excitation.clone()
    };
    let exc = band_limited_noise(&cfg)?;
    let mut plant = PlantKind::Linear.build(&o.design, 1.0 / o.excitation.rate_hz)?;
    let mut chain = o.chain;
    // A noise-free, fine-grained pilot: only the peaks matter.
    chain.force_noise_rms = 0.0;
    chain.acc_noise_rms = 0.0;
    chain.dac.full_scale *= 1e6;
    chain.force_adc.full_scale *= 1e6;
    chain.acc_adc.full_scale *= 1e6;
    chain.dac.bits = 52;
    chain.force_adc.bits = 52;
    chain.acc_adc.bits = 52;
    let rec = run_experiment(plant.as_mut(), &exc.channels, &chain, o.seed)?;
    let peak = |ch: &[Vec<f64>]| {
        ch.iter()
            .flat_map(|c| c.iter())
            .fold(0.0_f64, |m, x| m.max(x.abs()))
    };
    let ext = rec.clips.map_or(0.0, |c: ClipCounts| {
        c.max_abs_extension_m.iter().copied().fold(0.0, f64::max)
    });
    let mut scale = f64::INFINITY;
    for (range, p) in [
        (o.chain.dac.full_scale, peak(&exc.channels)),
        (o.chain.force_adc.full_scale, peak(&rec.fb)),
        (o.chain.acc_adc.full_scale, peak(&rec.acc)),
        (o.chain.stroke_m, ext),
    ] {
        if p > 0.0 && p.is_finite() {
            scale = scale.min(RANGE_FRACTION * range / p);
        }
    }
    if !scale.is_finite() {
        return Err(CalibrateError::Parameter {
            field: "excitation_rms_n",
            requirement: "derivable: the pilot run gave no response",
            value: 0.0,
        });
    }
    Ok(pilot_level * scale)
}

/// The smallest of 1, 2, 5 x 10^k at least `x` (`x > 0`).
fn nice_ceil(x: f64) -> f64 {
    let e = x.log10().floor();
    let base = 10f64.powf(e);
    for m in [1.0, 2.0, 5.0, 10.0] {
        if m * base >= x * (1.0 - 1e-12) {
            return m * base;
        }
    }
    10.0 * base
}

/// The smallest power of two at least `x` (`x >= 1`, capped at 2^30).
fn pow2_ceil(x: f64) -> usize {
    let mut n = 1usize;
    while (n as f64) < x && n < (1 << 30) {
        n <<= 1;
    }
    n
}

fn positive(field: &'static str, v: f64) -> Result<(), CalibrateError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(CalibrateError::Parameter {
            field,
            requirement: "positive and finite",
            value: v,
        })
    }
}

fn nonneg(field: &'static str, v: f64) -> Result<(), CalibrateError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(CalibrateError::Parameter {
            field,
            requirement: "non-negative and finite",
            value: v,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_and_pow2_round_up() {
        assert_eq!(nice_ceil(1115.0), 2000.0);
        assert_eq!(nice_ceil(2000.0), 2000.0);
        assert_eq!(nice_ceil(2001.0), 5000.0);
        assert_eq!(nice_ceil(6000.0), 10000.0);
        assert_eq!(pow2_ceil(257.0), 512);
        assert_eq!(pow2_ceil(256.0), 256);
    }

    #[test]
    fn uw_resolves_to_the_paper_scenario() {
        let o = Spec::default()
            .resolve(&crate::reference::uw(), PlantKind::Nonlinear, 1)
            .unwrap();
        assert_eq!(o, Options::chen2002(1));
    }
}
