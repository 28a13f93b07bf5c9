//! EN ISO 7096 input spectral classes for seat tests on earth-moving
//! machinery (a shaker platform's vertical acceleration), as data, and a
//! seeded synthesis of a platform signal with a class's PSD.
//!
//! # The data and where it comes from
//! Each class is a Butterworth-shaped acceleration PSD,
//! `G(f) = G0 |H_hp(f)|² |H_lp(f)|²`, with
//! `|H_hp|² = (f/f_h)^{2n_h} / (1 + (f/f_h)^{2n_h})` and
//! `|H_lp|² = 1 / (1 + (f/f_l)^{2n_l})`, G0 in (m/s²)²/Hz. The orders,
//! cut-offs, G0 and the target r.m.s. over a band are those a public toolbox
//! (ISVR's HVLab) codes for the 2000 edition, restated in the project's issue
//! 20. They are checked numerically here: the r.m.s. of each G over its band
//! matches the stated target to the stated digits, except EM7. For EM7 2.36
//! m/s² is stated but 2.255 m/s² is computed, since one of the toolbox's two
//! files is wrong there; [`SpectralClass::rms_stated_m_per_s2`] keeps the
//! stated value. Which class applies to which machine, and the SEAT limits,
//! are in ISO 7096:2020's Table 1, which is not at hand: they are left to
//! the user.
//!
//! # The synthesis
//! [`synthesise`] builds a random-phase multisine. It sums cosines at every
//! frequency `k/T` of the record (T its duration) with amplitude
//! `sqrt(2 G(f_k) / T)` and phases drawn uniformly from a ChaCha8 stream keyed
//! by the seed. Its periodogram is therefore G at every bin, and its r.m.s.
//! over a band is the band's `sqrt(Σ G Δf)`. The realisations of different
//! seeds differ only in their phases, which is what ISO 10326-1's repeated
//! runs need.

use crate::SignalError;
use rand::{RngExt, SeedableRng};
use realfft::num_complex::Complex64;
use realfft::RealFftPlanner;
use serde::{Deserialize, Serialize};

/// One input spectral class.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SpectralClass {
    /// Its name, `EM1` ... `EM9`.
    pub name: &'static str,
    /// High-pass order `n_h`.
    pub high_pass_order: u32,
    /// High-pass cut-off `f_h`, Hz.
    pub high_pass_hz: f64,
    /// Low-pass order `n_l`.
    pub low_pass_order: u32,
    /// Low-pass cut-off `f_l`, Hz.
    pub low_pass_hz: f64,
    /// Plateau `G0`, (m/s²)²/Hz.
    pub g0_m2_per_s4_per_hz: f64,
    /// The r.m.s. the data states over `band_hz`, m/s².
    pub rms_stated_m_per_s2: f64,
    /// The band of the stated r.m.s., Hz.
    pub band_hz: (f64, f64),
}

const fn class(
    name: &'static str,
    hp: (u32, f64),
    lp: (u32, f64),
    g0: f64,
    rms: f64,
    band_hz: (f64, f64),
) -> SpectralClass {
    SpectralClass {
        name,
        high_pass_order: hp.0,
        high_pass_hz: hp.1,
        low_pass_order: lp.0,
        low_pass_hz: lp.1,
        g0_m2_per_s4_per_hz: g0,
        rms_stated_m_per_s2: rms,
        band_hz,
    }
}

const NARROW: (f64, f64) = (0.89, 11.22);
const WIDE: (f64, f64) = (0.89, 17.78);

/// The classes EM1 to EM9 (see the module docs for their source).
pub const CLASSES: [SpectralClass; 9] = [
    class("EM1", (4, 1.5), (4, 2.5), 2.82, 1.71, NARROW),
    class("EM2", (4, 1.5), (4, 3.0), 2.72, 2.05, NARROW),
    class("EM3", (4, 1.5), (4, 3.0), 1.93, 1.73, NARROW),
    class("EM4", (4, 1.5), (4, 3.0), 0.60, 0.96, NARROW),
    class("EM5", (4, 1.5), (1, 3.5), 1.11, 1.94, WIDE),
    class("EM6", (2, 6.5), (2, 9.0), 0.79, 1.65, WIDE),
    class("EM7", (8, 3.0), (8, 3.5), 9.25, 2.36, NARROW),
    class("EM8", (4, 3.0), (2, 3.0), 1.45, 1.05, WIDE),
    class("EM9", (4, 3.5), (2, 4.0), 2.10, 1.63, WIDE),
];

/// The class called `name` (case-insensitive), or an error that lists them.
pub fn class_by_name(name: &str) -> Result<SpectralClass, SignalError> {
    CLASSES.iter().find(|c| c.name.eq_ignore_ascii_case(name.trim())).copied().ok_or_else(|| {
        SignalError::BadOption {
            option: "class",
            reason: format!(
                "no input spectral class `{name}`; the classes are {}",
                CLASSES.iter().map(|c| c.name).collect::<Vec<_>>().join(", ")
            ),
        }
    })
}

impl SpectralClass {
    /// `G(f)`, (m/s²)²/Hz, at `f_hz` (Hz; 0 at and below 0).
    pub fn psd(&self, f_hz: f64) -> f64 {
        if f_hz <= 0.0 {
            return 0.0;
        }
        let hp = (f_hz / self.high_pass_hz).powi(2 * self.high_pass_order as i32);
        let lp = (f_hz / self.low_pass_hz).powi(2 * self.low_pass_order as i32);
        self.g0_m2_per_s4_per_hz * hp / (1.0 + hp) / (1.0 + lp)
    }

    /// The r.m.s. of `G` over `band_hz` (m/s²), by the midpoint rule on
    /// 10⁵ intervals (converged to far below the data's digits).
    pub fn rms_over(&self, band_hz: (f64, f64)) -> f64 {
        let n = 100_000;
        let df = (band_hz.1 - band_hz.0) / n as f64;
        ((0..n).map(|i| self.psd(band_hz.0 + (i as f64 + 0.5) * df)).sum::<f64>() * df).sqrt()
    }

    /// The largest value of `G` over its band, (m/s²)²/Hz (for the ±10 % of
    /// G_max tolerance of a realised PSD).
    pub fn psd_max(&self) -> f64 {
        let (a, b) = self.band_hz;
        (0..=10_000).map(|i| self.psd(a + (b - a) * i as f64 / 10_000.0)).fold(0.0, f64::max)
    }
}

/// A platform acceleration (m/s²) of `class` at `sample_rate_hz` (Hz) for
/// `duration_s` (s), seeded by `seed`: the random-phase multisine of the
/// module docs, with content at every bin from `1/T` up to the Nyquist
/// frequency.
pub fn synthesise(
    class: &SpectralClass,
    sample_rate_hz: f64,
    duration_s: f64,
    seed: u64,
) -> Result<Vec<f64>, SignalError> {
    Ok(synthesise_motion(class, sample_rate_hz, duration_s, seed)?.acceleration_m_per_s2)
}

/// A platform motion of a class: its acceleration and the displacement
/// that has it as second derivative.
#[derive(Debug, Clone, PartialEq)]
pub struct PlatformMotion {
    /// Acceleration, m/s^2 (what [`synthesise`] returns for the same arguments).
    pub acceleration_m_per_s2: Vec<f64>,
    /// Displacement, m: every component of the acceleration divided by
    /// `-(2 pi f)^2`, so periodic with the record and of zero mean.
    pub displacement_m: Vec<f64>,
}

/// As [`synthesise`], with the displacement of the same motion (to drive
/// a shaker, or a model's ground input, by displacement).
pub fn synthesise_motion(
    class: &SpectralClass,
    sample_rate_hz: f64,
    duration_s: f64,
    seed: u64,
) -> Result<PlatformMotion, SignalError> {
    if !(sample_rate_hz.is_finite() && sample_rate_hz > 0.0) {
        return Err(SignalError::BadSampleRate(sample_rate_hz));
    }
    let n = (duration_s * sample_rate_hz).round();
    if !(n.is_finite() && (16.0..=1e9).contains(&n)) {
        return Err(SignalError::BadOption {
            option: "duration_s",
            reason: format!("{duration_s} s at {sample_rate_hz} Hz is not 16 to 10^9 samples"),
        });
    }
    let n = n as usize;
    let t = n as f64 / sample_rate_hz;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let fft = RealFftPlanner::<f64>::new().plan_fft_inverse(n);
    let mut spec = fft.make_input_vec();
    let mut disp = fft.make_input_vec();
    for (k, (c, d)) in spec.iter_mut().zip(disp.iter_mut()).enumerate() {
        // A phase is drawn for every bin, so that a bin's phase does not
        // depend on which bins are non-zero.
        let phase = 2.0 * std::f64::consts::PI * rng.random::<f64>();
        let nyquist = n % 2 == 0 && k == n / 2;
        if k == 0 || nyquist {
            continue;
        }
        // x_j = (1/N) Σ X_k e^{...}: a cosine of amplitude a needs |X_k| = a N / 2.
        let a = (2.0 * class.psd(k as f64 / t) / t).sqrt();
        *c = Complex64::from_polar(a * n as f64 / 2.0, phase);
        let w = 2.0 * std::f64::consts::PI * k as f64 / t;
        *d = -*c / (w * w);
    }
    let scale = 1.0 / n as f64;
    let inverse = |spectrum: &mut Vec<Complex64>| -> Result<Vec<f64>, SignalError> {
        let mut out = fft.make_output_vec();
        fft.process(spectrum, &mut out)
            .map_err(|e| SignalError::BadOption { option: "samples", reason: format!("FFT: {e}") })?;
        Ok(out.into_iter().map(|v| v * scale).collect())
    };
    Ok(PlatformMotion { acceleration_m_per_s2: inverse(&mut spec)?, displacement_m: inverse(&mut disp)? })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_class_meets_its_stated_rms_but_em7() {
        for c in &CLASSES {
            let rms = c.rms_over(c.band_hz);
            if c.name == "EM7" {
                assert!((rms - 2.255).abs() < 5e-4, "EM7 computed {rms}");
                assert!((c.rms_stated_m_per_s2 - 2.36).abs() < 1e-12);
            } else {
                assert!(
                    (rms - c.rms_stated_m_per_s2).abs() <= 0.005,
                    "{}: {rms} vs {}",
                    c.name,
                    c.rms_stated_m_per_s2
                );
            }
        }
    }

    #[test]
    fn unknown_class_lists_the_classes() {
        let e = class_by_name("EM10").unwrap_err().to_string();
        assert!(e.contains("EM1, EM2") && e.contains("EM9"), "{e}");
        assert_eq!(class_by_name("em3").unwrap().name, "EM3");
    }
}
