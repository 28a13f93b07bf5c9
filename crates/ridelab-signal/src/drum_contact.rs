//! A measured drum's contact with the soil, its operating mode and Ammann's
//! soil stiffness `k_B`, from its vertical acceleration and the eccentric's
//! angle (`ridelab compaction FILE --eccentric-angle NAME`,
//! docs/compaction.md).
//!
//! # Conventions
//! - The acceleration `a(t)` is the drum's vertical acceleration, m/s²,
//!   positive up.
//! - The eccentric's angle `θ(t)` is in rad and increases with the
//!   rotation. Its force on the drum is `F_e = m_e e ω² sin θ`, positive up,
//!   as in the simulation's `rotating_eccentric` law: θ = π/2 with the mass
//!   at its top. A wrapped angle (in [0, 2π) or (−π, π]) is unwrapped.
//! - `ω = 2π f`, with f the fundamental of the acceleration (given, or
//!   found between 20 and 60 Hz as for CMV).
//!
//! # The contact force (after Anderegg and Kaufmann 2004)
//! `F_s(t) = W + m_d a(t) + m_f a_f(t) − F_e(t)`, the sum of the drum's and
//! the frame's equations of motion (the buffer forces cancel), positive when
//! the soil pushes up. Here W is the static load
//! the soil carries, the drum's and the frame's weight `(m_d + m_f) g`, and
//! `a_f` the frame's vertical acceleration (m/s², up) where a frame channel
//! is given. Without one the frame's acceleration is taken as 0. That holds
//! in contact, where the frame on its soft buffers moves far less than the
//! drum, but not once the drum jumps. Measured on `drum_frame.toml`: the
//! contact fraction of a double jump came out 0.76 without the frame
//! channel and 0.33 with it, against a simulated 0.33.
//!
//! The soil carries load where `F_s` exceeds [`CONTACT_THRESHOLD`] times
//! the eccentric force's amplitude. That bound is ridelab's: while the drum
//! flies, the true force is 0 and the estimate is 0 plus the channels'
//! noise. `contact_fraction` is the share of samples with load, and a cycle
//! with any sample without load is a contact-loss cycle.
//!
//! # The mode (ridelab's rule, [`DrumMode::named`], on one acceleration channel)
//! A real soil cannot pull, so it can let the drum lift off. The drum is
//! off the soil where `F_s` is at most the threshold, and the rule is
//! applied in this order:
//! 1. `contact`: `F_s` above the threshold at every sample.
//! 2. Otherwise by the period of the Poincaré section of the acceleration's
//!    fast part at `θ = 0 (mod 2π)` ([`crate::poincare`]): `partial_uplift`
//!    for period 1, `double_jump` for period 2, `periodic` for 3 to 8,
//!    `chaotic` for none.
//!
//! Rocking, where two halves lift off in turn, cannot be seen in one
//! channel and is not named. The simulated drum's rule
//! (`ridelab_study::compaction`) reads the soil compression, not the
//! acceleration. Any observable of a P-periodic motion is P-periodic, so the
//! two rules agree where the motion is periodic; a check is in
//! `crates/ridelab-study/tests/compaction.rs`.
//!
//! # `k_B` (after Ammann; in contact only)
//! `k_B = ω² (m_d + m_e e cos λ / X)` ([`crate::compaction::ammann_soil_stiffness`],
//! shared with the simulated drum). X is the displacement amplitude at f,
//! `A_f/ω²` from the fitted acceleration fundamental. λ is the phase lag of
//! the displacement behind the eccentric force, from the fundamentals of `a`
//! and of `sin θ` fitted over the same samples ([`crate::compaction::harmonics`]).
//! For a drum on a Kelvin-Voigt soil of stiffness k it is k exactly.

use crate::compaction::{ammann_soil_stiffness, harmonics, DrumMode, DrumObservation};
use crate::poincare::{catmull_rom, period_test, std_dev, without_slow_part};
use crate::SignalError;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The share of the eccentric force's amplitude `m_e e ω²` that `F_s` must
/// exceed for the soil to count as carrying load (module docs).
pub const CONTACT_THRESHOLD: f64 = 0.01;

/// What the analysis needs of the machine beyond the channels.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DrumParameters {
    /// Drum mass `m_d`, kg (> 0): the mass the acceleration is measured on.
    pub drum_mass_kg: f64,
    /// Eccentric moment `m_e e`, kg m (> 0).
    pub eccentric_moment_kg_m: f64,
    /// Static load on the soil `W`, N (> 0): the drum's and the frame's
    /// weight, `(m_d + m_f) g`.
    pub static_load_n: f64,
    /// Frame mass `m_f`, kg (> 0), with a frame acceleration channel; None
    /// without one.
    pub frame_mass_kg: Option<f64>,
}

/// The measured drum's contact, mode and soil stiffness (module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DrumContact {
    /// The parameters used.
    pub parameters: DrumParameters,
    /// Share of samples with `F_s > 0`, 0..1.
    pub contact_fraction: f64,
    /// The smallest contact force `F_s`, N (negative: the soil would have to pull).
    pub min_contact_force_n: f64,
    /// Excitation cycles with some sample without load.
    pub contact_loss_cycles: usize,
    /// Excitation cycles in the record (points of the Poincaré section).
    pub cycles: usize,
    /// The operating mode.
    pub mode: DrumMode,
    /// The Poincaré section's period in cycles (1 to 8), or None.
    pub period: Option<u32>,
    /// `m_1/S`, `m_2/S`, `m_4/S` of the section, dimensionless.
    pub poincare_change: [f64; 3],
    /// Displacement amplitude X at f, m.
    pub displacement_amplitude_m: f64,
    /// Phase lag λ of the displacement behind the eccentric force at f, rad, in (−π, π].
    pub phase_lag_rad: f64,
    /// Ammann's `k_B`, N/m; None unless the mode is `contact`.
    pub soil_stiffness_n_per_m: Option<f64>,
    /// The rules, in words.
    pub rule: String,
}

/// What [`drum_contact`] observes, in words (reported with the result, before [`DrumMode::RULE`]).
pub const MEASURED_OBSERVATIONS: &str = "contact force F_s = W + m_d a + m_f a_f - m_e e w^2 sin(theta) (Anderegg and Kaufmann 2004; a_f = 0 without a frame channel); the drum is off the soil where F_s <= 1 % of m_e e w^2 (a real soil cannot pull); the Poincare points are the acceleration less its moving average over two excitation periods, at theta = 0 mod 2 pi; rocking is not seen in one channel; k_B = w^2 (m_d + m_e e cos(lag) / X) in contact only (Ammann)";

/// The rules of [`drum_contact`], in words (reported with the result):
/// [`MEASURED_OBSERVATIONS`], then [`DrumMode::RULE`].
pub fn measured_mode_rule() -> String {
    format!("{MEASURED_OBSERVATIONS}; mode: {}", DrumMode::RULE)
}

/// The channels of [`drum_contact`], sampled together.
#[derive(Debug, Clone, Copy)]
pub struct DrumChannels<'a> {
    /// The drum's vertical acceleration, m/s², up.
    pub drum_acceleration: &'a [f64],
    /// The eccentric's angle, rad (module docs).
    pub eccentric_angle_rad: &'a [f64],
    /// The frame's vertical acceleration, m/s², up, if measured (needs
    /// [`DrumParameters::frame_mass_kg`]).
    pub frame_acceleration: Option<&'a [f64]>,
}

/// Contact, mode and `k_B` of a drum from its channels sampled at `fs`
/// (Hz), at the excitation frequency `f_hz` (Hz). See the module docs.
pub fn drum_contact(
    c: &DrumChannels<'_>,
    fs: f64,
    f_hz: f64,
    p: &DrumParameters,
) -> Result<DrumContact, SignalError> {
    check_parameters(p)?;
    let (a, angle_rad) = (c.drum_acceleration, c.eccentric_angle_rad);
    if angle_rad.len() != a.len() {
        return Err(bad(
            "eccentric-angle",
            format!("{} samples, the acceleration {}", angle_rad.len(), a.len()),
        ));
    }
    let frame = match (c.frame_acceleration, p.frame_mass_kg) {
        (Some(f), Some(m)) if f.len() == a.len() => Some((f, m)),
        (Some(f), Some(_)) => {
            return Err(bad("frame-channel", format!("{} samples, the acceleration {}", f.len(), a.len())))
        }
        (Some(_), None) => return Err(bad("frame-mass", "is needed with a frame channel".into())),
        (None, Some(_)) => return Err(bad("frame-channel", "is needed with a frame mass".into())),
        (None, None) => None,
    };
    if let Some((index, &value)) = angle_rad.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(SignalError::NonFinite { index, value });
    }
    let theta = unwrap(angle_rad);
    if theta.last() <= theta.first() {
        return Err(bad(
            "eccentric-angle",
            "does not increase over the record: give the angle in the sense of rotation, rad".into(),
        ));
    }
    let (ha, _) = harmonics(a, fs, f_hz)?;
    let sin_theta: Vec<f64> = theta.iter().map(|t| t.sin()).collect();
    let (hf, _) = harmonics(&sin_theta, fs, f_hz)?;
    let first = |h: &[crate::compaction::Harmonic]| {
        *h.iter().find(|c| c.order == 1.0).expect("the fundamental is fitted")
    };
    let (fa, ff) = (first(&ha), first(&hf));
    let w = 2.0 * PI * f_hz;
    let force = p.eccentric_moment_kg_m * w * w;
    let contact_force = soil_force(a, &theta, frame, f_hz, p);
    let bound = CONTACT_THRESHOLD * force;
    let loaded = contact_force.iter().filter(|f| **f > bound).count();
    let min_force = contact_force.iter().copied().fold(f64::INFINITY, f64::min);
    // The Poincaré section at θ = 0 mod 2π, and the contact-loss cycles between its points.
    let fast = without_slow_part(a, (2.0 * fs / f_hz).round() as usize);
    let turns = turn_indices(&theta);
    let points: Vec<f64> = turns
        .iter()
        .filter(|x| **x >= 1.0 && **x + 2.0 < a.len() as f64)
        .map(|x| catmull_rom(&fast, *x))
        .collect();
    let loss_cycles = turns
        .windows(2)
        .filter(|w| {
            contact_force[w[0].floor() as usize..(w[1].ceil() as usize).min(a.len())]
                .iter()
                .any(|f| *f <= bound)
        })
        .count();
    let test = period_test(&points, std_dev(&fast));
    let mode = DrumMode::named(&DrumObservation {
        soil_can_lift: true,
        lift_seen: loaded < a.len(),
        halves_in_turn: false,
        period: test.period,
    });
    let ammann = ammann_soil_stiffness(
        f_hz,
        p.drum_mass_kg,
        p.eccentric_moment_kg_m,
        &fa,
        ff.phase_rad,
        mode == DrumMode::Contact,
    );
    Ok(DrumContact {
        parameters: *p,
        contact_fraction: loaded as f64 / a.len() as f64,
        min_contact_force_n: min_force,
        contact_loss_cycles: loss_cycles,
        cycles: points.len(),
        mode,
        period: test.period,
        poincare_change: test.change,
        displacement_amplitude_m: ammann.displacement_amplitude_m,
        phase_lag_rad: ammann.phase_lag_rad,
        soil_stiffness_n_per_m: ammann.soil_stiffness_n_per_m,
        rule: measured_mode_rule(),
    })
}

/// The soil's force on the drum, N, positive up (module docs), at every
/// sample of the drum acceleration `a` (m/s²), the unwrapped angle `theta`
/// (rad) and the frame's acceleration and mass, if given.
pub fn soil_force(
    a: &[f64],
    theta: &[f64],
    frame: Option<(&[f64], f64)>,
    f_hz: f64,
    p: &DrumParameters,
) -> Vec<f64> {
    let w = 2.0 * PI * f_hz;
    let force = p.eccentric_moment_kg_m * w * w;
    (0..a.len())
        .map(|i| {
            let frame_part = frame.map_or(0.0, |(f, m)| m * f[i]);
            p.static_load_n + p.drum_mass_kg * a[i] + frame_part - force * theta[i].sin()
        })
        .collect()
}

fn bad(option: &'static str, reason: String) -> SignalError {
    SignalError::BadOption { option, reason }
}

fn check_parameters(p: &DrumParameters) -> Result<(), SignalError> {
    for (option, v, unit) in [
        ("drum-mass", p.drum_mass_kg, "kg"),
        ("eccentric-moment", p.eccentric_moment_kg_m, "kg m"),
        ("static-load", p.static_load_n, "N"),
        ("frame-mass", p.frame_mass_kg.unwrap_or(1.0), "kg"),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(bad(option, format!("must be a positive number of {unit}, got {v}")));
        }
    }
    Ok(())
}

/// `theta` with every jump of more than π between samples taken as a wrap.
fn unwrap(theta: &[f64]) -> Vec<f64> {
    let mut offset = 0.0;
    let mut out = Vec::with_capacity(theta.len());
    for (i, t) in theta.iter().enumerate() {
        if i > 0 {
            let d = t - theta[i - 1];
            if d < -PI {
                offset += 2.0 * PI;
            } else if d > PI {
                offset -= 2.0 * PI;
            }
        }
        out.push(t + offset);
    }
    out
}

/// The fractional sample indices where the unwrapped angle passes a whole
/// number of turns (linear between samples).
fn turn_indices(theta: &[f64]) -> Vec<f64> {
    let turn = |t: f64| (t / (2.0 * PI)).floor();
    theta
        .windows(2)
        .enumerate()
        .filter(|(_, w)| turn(w[1]) > turn(w[0]))
        .map(|(k, w)| {
            let target = turn(w[1]) * 2.0 * PI;
            k as f64 + (target - w[0]) / (w[1] - w[0])
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ch<'a>(a: &'a [f64], theta: &'a [f64]) -> DrumChannels<'a> {
        DrumChannels { drum_acceleration: a, eccentric_angle_rad: theta, frame_acceleration: None }
    }

    /// A drum of mass m on a Kelvin-Voigt soil (k, c), driven by the
    /// eccentric: the steady state `x = X sin(ω t − λ)`, with
    /// `X e^{-jλ} = F0 / (k − m ω² + j ω c)`.
    fn steady_state(k: f64, c: f64, m: f64, me: f64, f: f64, fs: f64, seconds: f64) -> (Vec<f64>, Vec<f64>) {
        let w = 2.0 * PI * f;
        let f0 = me * w * w;
        let (re, im) = (k - m * w * w, w * c);
        let x = f0 / (re * re + im * im).sqrt();
        let lag = im.atan2(re);
        let n = (seconds * fs) as usize;
        let a = (0..n).map(|i| -w * w * x * (w * i as f64 / fs - lag).sin()).collect();
        // Wrapped to [0, 2π), as an encoder gives it.
        let theta = (0..n).map(|i| (w * i as f64 / fs).rem_euclid(2.0 * PI)).collect();
        (a, theta)
    }

    #[test]
    fn a_drum_in_contact_on_kelvin_voigt_soil_gives_its_stiffness() {
        let (k, c, m, me, f) = (80e6, 2e5, 3000.0, 3.0, 30.0);
        let (a, theta) = steady_state(k, c, m, me, f, 512.0, 4.0);
        // A static load above the soil force's swing (205 kN here) keeps contact.
        let p = DrumParameters {
            drum_mass_kg: m,
            eccentric_moment_kg_m: me,
            static_load_n: 3e5,
            frame_mass_kg: None,
        };
        let d = drum_contact(&ch(&a, &theta), 512.0, f, &p).unwrap();
        assert_eq!(d.mode, DrumMode::Contact);
        assert_eq!((d.contact_fraction, d.contact_loss_cycles), (1.0, 0));
        let k_b = d.soil_stiffness_n_per_m.unwrap();
        assert!((k_b / k - 1.0).abs() < 1e-9, "{k_b} vs {k}");
        let w = 2.0 * PI * f;
        assert!((d.phase_lag_rad - (w * c).atan2(k - m * w * w)).abs() < 1e-9);
        assert!(d.cycles >= 118, "{}", d.cycles);
    }

    #[test]
    fn a_light_static_load_loses_contact_at_the_analytic_share() {
        // With W below the soil force's swing S, F_s = W + S sin(ωt + ψ)
        // falls below the threshold for part of each cycle.
        let (k, c, m, me, f) = (80e6, 2e5, 3000.0, 3.0, 30.0);
        let (a, theta) = steady_state(k, c, m, me, f, 2048.0, 4.0);
        let w = 2.0 * PI * f;
        // The contact force's amplitude: F0 sin ωt − m a = the soil force (k x + c x').
        let (re, im) = (k - m * w * w, w * c);
        let x = me * w * w / (re * re + im * im).sqrt();
        let swing = x * (k * k + (w * c).powi(2)).sqrt();
        let p = DrumParameters {
            drum_mass_kg: m,
            eccentric_moment_kg_m: me,
            static_load_n: 0.5 * swing,
            frame_mass_kg: None,
        };
        let d = drum_contact(&ch(&a, &theta), 2048.0, f, &p).unwrap();
        // Loaded where F_s > 1 % of F0 = m_e e w^2: sin > (0.01 F0 - W)/swing.
        let expected = 0.5 + ((0.5 * swing - 0.01 * me * w * w) / swing).asin() / PI;
        assert!((d.contact_fraction - expected).abs() < 2e-3, "{} vs {expected}", d.contact_fraction);
        assert_eq!(d.mode, DrumMode::PartialUplift, "the synthetic motion is periodic");
        assert_eq!(d.soil_stiffness_n_per_m, None);
        assert!(d.contact_loss_cycles + 1 >= d.cycles, "{} of {}", d.contact_loss_cycles, d.cycles);
        // The sampled minimum: 68 samples a cycle put it within 1 - cos(pi/68) of the true one.
        assert!((d.min_contact_force_n - (0.5 * swing - swing)).abs() < 2e-3 * swing);
    }

    /// A drum that leaves the soil every cycle on an orbit of four cycles
    /// (a line at f/4 on top of the steady state): `periodic` with period
    /// 4, not `chaotic`.
    #[test]
    fn a_period_four_orbit_with_lift_off_is_periodic() {
        let (k, c, m, me, f, fs) = (80e6, 2e5, 3000.0, 3.0, 30.0, 2048.0);
        let (mut a, theta) = steady_state(k, c, m, me, f, fs, 4.0);
        let amplitude = a.iter().fold(0.0f64, |x, v| x.max(v.abs()));
        let w = 2.0 * PI * f;
        for (i, v) in a.iter_mut().enumerate() {
            *v += 0.3 * amplitude * (w / 4.0 * i as f64 / fs + 0.4).sin();
        }
        let p = DrumParameters {
            drum_mass_kg: m,
            eccentric_moment_kg_m: me,
            static_load_n: 3e4,
            frame_mass_kg: None,
        };
        let d = drum_contact(&ch(&a, &theta), fs, f, &p).unwrap();
        assert!(d.contact_fraction < 1.0, "it lifts off: {}", d.contact_fraction);
        assert_eq!((d.mode, d.period), (DrumMode::Periodic, Some(4)), "{:?}", d.poincare_change);
        assert_eq!(d.soil_stiffness_n_per_m, None);
    }

    #[test]
    fn the_soil_force_balances_the_eccentric_and_both_inertias() {
        // A drum held still: the soil carries W less the eccentric's pull,
        // least with the mass at its top (theta = pi/2).
        let p = DrumParameters {
            drum_mass_kg: 3000.0,
            eccentric_moment_kg_m: 2.0,
            static_load_n: 8e4,
            frame_mass_kg: Some(5000.0),
        };
        let f0 = 2.0 * (2.0 * PI * 30.0f64).powi(2);
        let theta = [0.0, PI / 2.0, PI, 1.5 * PI];
        let still = soil_force(&[0.0; 4], &theta, None, 30.0, &p);
        for (got, want) in still.iter().zip([8e4, 8e4 - f0, 8e4, 8e4 + f0]) {
            assert!((got - want).abs() < 1e-6, "{got} vs {want}");
        }
        // A drum and frame accelerating up at 1 m/s^2 need 8000 N more from the soil.
        let up = soil_force(&[1.0; 4], &[0.0; 4], Some((&[1.0; 4], 5000.0)), 30.0, &p);
        assert!(up.iter().all(|f| (f - (8e4 + 8000.0)).abs() < 1e-9), "{up:?}");
    }

    #[test]
    fn bad_channels_and_parameters_are_refused() {
        let (a, theta) = steady_state(80e6, 2e5, 3000.0, 3.0, 30.0, 512.0, 2.0);
        let p = DrumParameters {
            drum_mass_kg: 3000.0,
            eccentric_moment_kg_m: 3.0,
            static_load_n: 1e5,
            frame_mass_kg: None,
        };
        let e = drum_contact(&ch(&a, &theta[..10]), 512.0, 30.0, &p).unwrap_err();
        assert!(matches!(e, SignalError::BadOption { option: "eccentric-angle", .. }), "{e}");
        let backwards: Vec<f64> = (0..a.len()).map(|i| -(i as f64) * 0.3).collect();
        let e = drum_contact(&ch(&a, &backwards), 512.0, 30.0, &p).unwrap_err();
        assert!(e.to_string().contains("does not increase"), "{e}");
        let zero_mass = DrumParameters { drum_mass_kg: 0.0, ..p };
        let e = drum_contact(&ch(&a, &theta), 512.0, 30.0, &zero_mass).unwrap_err();
        assert!(e.to_string().contains("drum-mass") && e.to_string().contains("positive"), "{e}");
        let no_mass =
            drum_contact(&DrumChannels { frame_acceleration: Some(&a), ..ch(&a, &theta) }, 512.0, 30.0, &p);
        assert!(no_mass.unwrap_err().to_string().contains("frame-mass"));
        let mut nan = theta.clone();
        nan[7] = f64::NAN;
        assert!(matches!(
            drum_contact(&ch(&a, &nan), 512.0, 30.0, &p),
            Err(SignalError::NonFinite { index: 7, .. })
        ));
    }
}
