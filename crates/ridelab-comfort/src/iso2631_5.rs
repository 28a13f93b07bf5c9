//! ISO 2631-5:2018, evaluation of vibration containing multiple shocks (seated
//! person, vertical axis only): the seat-to-spine response, its peaks, the
//! acceleration dose `D_z`, the daily dose `D_zd` (one or several exposure
//! conditions), and Annex C's lumbar-spine compressive dose `S_d`, risk factor
//! `R` and probability `P` of an adverse health effect (male and female).
//!
//! # Conventions
//! - z is up: a positive seat acceleration pushes into the spine, and a
//!   positive spine response is compression. Input in m/s², with gravity or
//!   any constant offset in it: the mean is removed first (the transfer
//!   function passes 0 Hz with gain 1, so an offset would count as a shock).
//! - The spine response `a_lz` is the seat's vertical acceleration through
//!   [`spine_transfer`], realised exactly in the frequency domain
//!   ([`ExactWeightingStream::with_response`]), from rest at the record's
//!   first sample. Like ISO 2631-1's statistics, the peaks are taken after
//!   the filter's start-up ([`spine_start_up_s`], 1.06 s) by default, so
//!   that a record that starts mid-train (in a shock, or in the ringing of
//!   one) does not count the filter's response to being switched on
//!   ([`ShockOptions::skip_start_up`], the rule
//!   [`crate::statistics_start_s`]).
//! - Response peaks are the maxima of the positive runs of `a_lz` between zero
//!   crossings; the runs cut by the record's start and end count too.
//!
//! # The formulas (from the standard, as restated in the project's notes)
//! - Formula 1: `H(s) = (1 + 2 ζ₀ s/ω₀ + (s/ω₀)²) / Π_k (1 + 2 ζ_k s/ω_k + (s/ω_k)²)`,
//!   zero `(ω₀, ζ₀) = (34 rad/s, 0.35)`, poles [`SPINE_POLES`].
//! - Formula 3: `D_z = 1.07 (Σ_i A_i⁶)^{1/6}`, m/s², over the response peaks.
//! - Formulas 4 and 5: `D_zd = (Σ_j D_zj⁶ t_dj / t_mj)^{1/6}` over the day's
//!   conditions (one condition: `D_z (t_d / t_m)^{1/6}`), with `t_d` the daily
//!   exposure and `t_m` the measured duration of condition `j`.
//! - Annex C: `S_d = m_z D_zd` (MPa); `S_ui = 6.75 − c_u (b + i)` MPa, the
//!   ultimate strength of the vertebra in year `i` of exposure for a person
//!   who starts at age `b`; `R = [Σ_{i=1}^{n} (S_d N^{1/6} / (S_ui − S_stat))⁶]^{1/6}`
//!   over `n` years of `N` exposure days each; `P = 1 − exp(−(R/α)^β)`.
//!   Constants per sex in [`SpineConstants`]; `S_stat` is
//!   [`WorkingLife::static_stress_mpa`], by default [`STATIC_STRESS_MPA`].
//!
//! # A representative record
//! `D_zd` takes the record's shocks for the day's. [`assess_shocks`] warns
//! (and sets `representative: false`) where the record is shorter than
//! [`MIN_RECORD_S`] or holds fewer than [`MIN_EFFECTIVE_SHOCKS`] effective
//! shocks; the result is still reported beside the warning.
//!
//! # What is and is not checked
//! The golden test is Annex C's worked example (5 peaks of 40 m/s², b = 20,
//! n = 20 years, N = 120 days: D_z = 55.97 m/s², R = 1.22, P = 0.37 male),
//! in `tests/iso2631_5.rs`, with the filter's realised response against an
//! independent evaluation of Formula 1. The standard's Annex D digital filter
//! (at 256 Hz) and its tabulated response are not at hand in this project; the
//! realisation here is the exact analog response, not Annex D's recursion.
//! The female constants are the notes' and are not covered by a worked example.

use realfft::num_complex::Complex64;
use realfft::RealFftPlanner;
use serde::{Deserialize, Serialize};

use crate::{ComfortError, ExactWeightingStream};

/// A second-order factor `1 + 2 ζ s/ω + (s/ω)²` of Formula 1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Resonance {
    /// Natural angular frequency ω, rad/s.
    pub omega_rad_per_s: f64,
    /// Damping ratio ζ, dimensionless.
    pub zeta: f64,
}

impl Resonance {
    /// `1 + 2 ζ s/ω + (s/ω)²` at `s = j 2π f`, `f` in Hz.
    pub fn factor(&self, f_hz: f64) -> Complex64 {
        let s = Complex64::new(0.0, 2.0 * std::f64::consts::PI * f_hz) / self.omega_rad_per_s;
        1.0 + 2.0 * self.zeta * s + s * s
    }
}

/// The zero of the seat-to-spine transfer function (Formula 1).
pub const SPINE_ZERO: Resonance = Resonance { omega_rad_per_s: 34.0, zeta: 0.35 };

/// The poles of the seat-to-spine transfer function (Formula 1).
pub const SPINE_POLES: [Resonance; 6] = [
    Resonance { omega_rad_per_s: 31.0, zeta: 0.21 },
    Resonance { omega_rad_per_s: 230.0, zeta: 0.88 },
    Resonance { omega_rad_per_s: 260.0, zeta: 0.80 },
    Resonance { omega_rad_per_s: 320.0, zeta: 0.40 },
    Resonance { omega_rad_per_s: 380.0, zeta: 0.75 },
    Resonance { omega_rad_per_s: 420.0, zeta: 0.65 },
];

/// The frequency range of the standard's method, Hz.
pub const SCOPE_BAND_HZ: (f64, f64) = (0.01, 80.0);

/// The largest seat acceleration within the standard's scope, m/s² (14 g).
pub const SCOPE_PEAK_M_PER_S2: f64 = 14.0 * 9.80665;

/// Share of the input's variance outside [`SCOPE_BAND_HZ`] above which a
/// record is reported as outside the scope (ridelab's bound), dimensionless.
pub const OUT_OF_BAND_LIMIT: f64 = 0.05;

/// Lowest sample rate accepted, Hz: 2.56 times the scope's 80 Hz, the same
/// rule as the weightings' (`Weighting::min_sample_rate_hz`).
pub const MIN_SAMPLE_RATE_HZ: f64 = 2.56 * 80.0;

/// Default static compressive stress of the lumbar spine from gravity,
/// `S_stat` in Annex C's `R`, MPa ([`WorkingLife::static_stress_mpa`]).
/// 0.25 MPa is the constant `c` ("static stress due to the gravitational
/// force") of ISO 2631-5:2004 Annex B, as the project recalls it: the 2018
/// text is not at hand. Annex C's worked example is consistent with it
/// (R = 1.22; 0 MPa gives 1.16), but that example cannot confirm it, having
/// been checked with this value.
pub const STATIC_STRESS_MPA: f64 = 0.25;

/// Shortest record ISO 2631-5 is reported as representative for, s: the
/// bound ISO 2631-1 evaluation puts on the same seat z record
/// ([`crate::assessment::MIN_PERIODS_OF_LOWEST_BAND`] periods of Wk's
/// 0.4 Hz band limit, 50 s), since ISO 2631-5 is the additional method
/// ISO 2631-1 (6.3.3) points to for that record.
pub const MIN_RECORD_S: f64 = 50.0;

/// Fewest effective shocks ([`effective_shocks`]) a record must hold for
/// its daily dose to be representative (ridelab's bound). `D_zd` scales the
/// record's dose by `(t_d/t_m)^(1/6)`, i.e. it takes the record's rate of
/// shocks for the day's: with 10 counted, the 90 % Poisson interval of the
/// rate (0.54 to 1.70 times the count) moves `D_zd` by at most about 10 %
/// (0.90 to 1.09); with 1 shock, by 0.61 to 1.30, and `P` far more.
pub const MIN_EFFECTIVE_SHOCKS: f64 = 10.0;

/// The effective number of shocks of response peaks `A_i`: `Σ A_i⁶ / max A_i⁶`,
/// the number of peaks of the largest size with the same dose (a steady sine
/// over k cycles: k; one shock above small vibration: about 1). 0 without peaks.
pub fn effective_shocks(peaks: &[f64]) -> f64 {
    let largest = peaks.iter().copied().fold(0.0, f64::max);
    if largest <= 0.0 {
        return 0.0;
    }
    peaks.iter().map(|a| (a / largest).powi(6)).sum()
}

/// Formula 3's constant of the acceleration dose, dimensionless.
pub const DOSE_CONSTANT: f64 = 1.07;

/// Seat-to-spine transfer function `H(j 2π f)` (Formula 1), `f` in Hz;
/// `H(0) = 1`.
pub fn spine_transfer(f_hz: f64) -> Complex64 {
    SPINE_POLES.iter().fold(SPINE_ZERO.factor(f_hz), |acc, p| acc / p.factor(f_hz))
}

/// Slowest decay rate of the transfer function's poles, `min ζ ω`, 1/s.
fn slowest_decay_per_s() -> f64 {
    SPINE_POLES.iter().map(|p| p.zeta * p.omega_rad_per_s).fold(f64::INFINITY, f64::min)
}

fn check_samples(a_z: &[f64], sample_rate_hz: f64) -> Result<(), ComfortError> {
    if !sample_rate_hz.is_finite() || sample_rate_hz < MIN_SAMPLE_RATE_HZ * (1.0 - 1e-12) {
        return Err(ComfortError::ShockSampleRateTooLow { sample_rate_hz, minimum_hz: MIN_SAMPLE_RATE_HZ });
    }
    if a_z.is_empty() {
        return Err(ComfortError::NoSamples("ISO 2631-5: empty signal".into()));
    }
    if let Some((index, &value)) = a_z.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(ComfortError::NonFinite { index, value });
    }
    Ok(())
}

fn remove_mean(a_z: &[f64]) -> Vec<f64> {
    let mean = a_z.iter().sum::<f64>() / a_z.len() as f64;
    a_z.iter().map(|a| a - mean).collect()
}

/// The spine filter's start-up time, s: `ln(START_UP_DECAY) / σ_min`
/// with σ_min its slowest pole decay (`ζ ω` of the 31 rad/s pole,
/// 6.51/s): 1.06 s, after which the response to the record's start from
/// rest has decayed 1000-fold ([`crate::evaluation::START_UP_DECAY`]).
pub fn spine_start_up_s() -> f64 {
    crate::evaluation::START_UP_DECAY.ln() / slowest_decay_per_s()
}

/// The spine response `a_lz` (m/s²) of the seat's vertical acceleration
/// `a_z` (m/s², sampled at `sample_rate_hz` ≥ [`MIN_SAMPLE_RATE_HZ`]), with
/// the record's mean removed first.
pub fn spine_response(a_z: &[f64], sample_rate_hz: f64) -> Result<Vec<f64>, ComfortError> {
    check_samples(a_z, sample_rate_hz)?;
    let mut filter =
        ExactWeightingStream::with_response(sample_rate_hz, slowest_decay_per_s(), spine_transfer);
    let mut out = Vec::with_capacity(a_z.len());
    for x in remove_mean(a_z) {
        filter.push(x, &mut out)?;
    }
    filter.finish(&mut out)?;
    Ok(out)
}

/// The response peaks: the maximum of each run of positive samples (m/s²).
pub fn response_peaks(a_lz: &[f64]) -> Vec<f64> {
    let mut peaks = Vec::new();
    let mut run: Option<f64> = None;
    for &x in a_lz {
        if x > 0.0 {
            run = Some(run.map_or(x, |m| m.max(x)));
        } else if let Some(m) = run.take() {
            peaks.push(m);
        }
    }
    peaks.extend(run);
    peaks
}

/// The acceleration dose `D_z = 1.07 (Σ A_i⁶)^{1/6}` (Formula 3), m/s², of
/// peaks `A_i` in m/s².
pub fn acceleration_dose(peaks: &[f64]) -> f64 {
    DOSE_CONSTANT * peaks.iter().map(|a| a.powi(6)).sum::<f64>().powf(1.0 / 6.0)
}

/// One exposure condition of a day (Formula 5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DoseCondition {
    /// Its acceleration dose `D_z` over the measurement, m/s².
    pub dz_m_per_s2: f64,
    /// The measured duration `t_m`, s.
    pub measured_s: f64,
    /// Its daily duration `t_d`, s.
    pub daily_s: f64,
}

/// The daily dose `D_zd = (Σ_j D_zj⁶ t_dj / t_mj)^{1/6}` (Formulas 4 and 5), m/s².
pub fn daily_dose(conditions: &[DoseCondition]) -> Result<f64, ComfortError> {
    let mut sum = 0.0;
    for c in conditions {
        check("dz_m_per_s2", c.dz_m_per_s2, 0.0)?;
        check("measured_s", c.measured_s, f64::MIN_POSITIVE)?;
        check("daily_s", c.daily_s, 0.0)?;
        sum += c.dz_m_per_s2.powi(6) * c.daily_s / c.measured_s;
    }
    Ok(sum.powf(1.0 / 6.0))
}

/// Male or female: Annex C's constants differ.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Sex {
    /// Male (the standard's reference body, 82 kg).
    Male,
    /// Female.
    Female,
}

/// Annex C's constants for one sex.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SpineConstants {
    /// `m_z`, compressive stress per unit daily dose, MPa/(m/s²).
    pub m_z_mpa_per_m_per_s2: f64,
    /// Ultimate strength at age 0 (the line's intercept), MPa.
    pub strength_intercept_mpa: f64,
    /// Loss of ultimate strength per year of age `c_u`, MPa/year.
    pub strength_loss_mpa_per_year: f64,
    /// Weibull scale α of `P(R)`, dimensionless.
    pub alpha: f64,
    /// Weibull shape β of `P(R)`, dimensionless.
    pub beta: f64,
}

impl Sex {
    /// Both, male first.
    pub const BOTH: [Sex; 2] = [Sex::Male, Sex::Female];

    /// `male` or `female`.
    pub fn name(self) -> &'static str {
        match self {
            Sex::Male => "male",
            Sex::Female => "female",
        }
    }

    /// Annex C's constants.
    pub fn constants(self) -> SpineConstants {
        match self {
            Sex::Male => SpineConstants {
                m_z_mpa_per_m_per_s2: 0.029,
                strength_intercept_mpa: 6.75,
                strength_loss_mpa_per_year: 0.052,
                alpha: 1.613,
                beta: 2.799,
            },
            Sex::Female => SpineConstants {
                m_z_mpa_per_m_per_s2: 0.025,
                strength_intercept_mpa: 6.75,
                strength_loss_mpa_per_year: 0.039,
                alpha: 0.959,
                beta: 3.709,
            },
        }
    }
}

/// The exposed person's working life and spine (Annex C's `b`, `n`, `N`
/// and `S_stat`); keys left out of a file take their defaults.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WorkingLife {
    /// Age at the start of exposure `b`, years. Default 20.
    pub start_age_years: f64,
    /// Years of exposure `n`. Default 20.
    pub exposure_years: u32,
    /// Exposure days per year `N`. Default 120.
    pub days_per_year: f64,
    /// Static compressive stress of the lumbar spine from gravity `S_stat`,
    /// MPa. Default [`STATIC_STRESS_MPA`] (0.25 MPa; its source there).
    pub static_stress_mpa: f64,
}

impl Default for WorkingLife {
    /// Annex C's worked example: from age 20, for 20 years, 120 days a year
    /// (a seasonal machine such as a compactor; set them for the operator).
    fn default() -> Self {
        Self {
            start_age_years: 20.0,
            exposure_years: 20,
            days_per_year: 120.0,
            static_stress_mpa: STATIC_STRESS_MPA,
        }
    }
}

impl WorkingLife {
    fn check(&self) -> Result<(), ComfortError> {
        check("start_age_years", self.start_age_years, 0.0)?;
        check("days_per_year", self.days_per_year, f64::MIN_POSITIVE)?;
        if self.days_per_year > 366.0 {
            return Err(bad("days_per_year", format!("must be at most 366, got {}", self.days_per_year)));
        }
        if self.exposure_years == 0 {
            return Err(bad("exposure_years", "must be at least 1".into()));
        }
        check("static_stress_mpa", self.static_stress_mpa, 0.0)?;
        for sex in Sex::BOTH {
            let c = sex.constants();
            let last_age = self.start_age_years + f64::from(self.exposure_years);
            if c.strength_intercept_mpa - c.strength_loss_mpa_per_year * last_age <= self.static_stress_mpa {
                return Err(bad(
                    "exposure_years",
                    format!(
                        "at age {last_age} the {} ultimate strength of Annex C falls to the static stress {} MPa",
                        sex.name(),
                        self.static_stress_mpa
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// The compressive dose `S_d = m_z D_zd`, MPa, of a daily dose in m/s².
pub fn compressive_dose_mpa(dzd_m_per_s2: f64, sex: Sex) -> f64 {
    sex.constants().m_z_mpa_per_m_per_s2 * dzd_m_per_s2
}

/// Annex C's risk factor `R` of a daily compressive dose `sd_mpa` (MPa) over
/// a working life, dimensionless.
pub fn r_factor(sd_mpa: f64, life: &WorkingLife, sex: Sex) -> Result<f64, ComfortError> {
    check("sd_mpa", sd_mpa, 0.0)?;
    life.check()?;
    let c = sex.constants();
    let yearly = sd_mpa * life.days_per_year.powf(1.0 / 6.0);
    let sum: f64 = (1..=life.exposure_years)
        .map(|i| {
            let strength = c.strength_intercept_mpa
                - c.strength_loss_mpa_per_year * (life.start_age_years + f64::from(i));
            (yearly / (strength - life.static_stress_mpa)).powi(6)
        })
        .sum();
    Ok(sum.powf(1.0 / 6.0))
}

/// The probability `P = 1 − exp(−(R/α)^β)` of an adverse health effect on the
/// lumbar spine (Annex C), dimensionless.
pub fn probability(r: f64, sex: Sex) -> f64 {
    let c = sex.constants();
    1.0 - (-(r / c.alpha).powf(c.beta)).exp()
}

/// A value for each sex.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BySex {
    /// Male.
    pub male: f64,
    /// Female.
    pub female: f64,
}

impl BySex {
    fn from_fn(mut f: impl FnMut(Sex) -> Result<f64, ComfortError>) -> Result<Self, ComfortError> {
        Ok(Self { male: f(Sex::Male)?, female: f(Sex::Female)? })
    }
}

/// Options of [`assess_shocks`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ShockOptions {
    /// Daily exposure to the measured condition `t_d`, h. Default 8.
    pub exposure_hours: f64,
    /// The working life of Annex C.
    pub working_life: WorkingLife,
    /// The peaks are taken from samples with `t_k = k / fs ≥` this, s
    /// (the filter still runs from the record's first sample). Default 0.
    #[serde(default)]
    pub stats_start_s: f64,
    /// Start the peaks no earlier than the spine filter's start-up
    /// [`spine_start_up_s`] (where the record is more than twice as long;
    /// the rule of [`crate::statistics_start_s`]). Default true; false
    /// takes `stats_start_s` as given.
    #[serde(default = "yes")]
    pub skip_start_up: bool,
}

fn yes() -> bool {
    true
}

impl Default for ShockOptions {
    fn default() -> Self {
        Self {
            exposure_hours: 8.0,
            working_life: WorkingLife::default(),
            stats_start_s: 0.0,
            skip_start_up: true,
        }
    }
}

/// Whether a record lies within the standard's scope.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Scope {
    /// Largest |seat acceleration| after removing the mean, m/s².
    pub peak_input_m_per_s2: f64,
    /// Share of the input's variance (mean removed) at frequencies outside
    /// [`SCOPE_BAND_HZ`], from its periodogram, dimensionless.
    pub out_of_band_fraction: f64,
    /// `peak_input_m_per_s2 ≤ 14 g` and `out_of_band_fraction ≤ 5 %`.
    pub within: bool,
}

/// The ISO 2631-5 assessment of one seat vertical record (what
/// `evaluate --iso2631-5` adds to its JSON as `iso2631_5`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShockAssessment {
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
    /// Measured duration `t_m`, s: the statistics window's, from
    /// `stats_start_s` to the record's end.
    pub measured_s: f64,
    /// Start of the statistics window, s from the record's first sample
    /// ([`ShockOptions::stats_start_s`], or after the spine filter's
    /// start-up [`spine_start_up_s`]).
    #[serde(default)]
    pub stats_start_s: f64,
    /// Daily exposure `t_d`, h.
    pub exposure_hours: f64,
    /// Number of response peaks.
    pub peaks: usize,
    /// The effective number of shocks of the peaks ([`effective_shocks`]).
    pub effective_shocks: f64,
    /// The record is long enough ([`MIN_RECORD_S`]) and holds enough
    /// shocks ([`MIN_EFFECTIVE_SHOCKS`]) for its daily dose to stand for
    /// the day; if not, a warning says which.
    pub representative: bool,
    /// The largest response peak, m/s².
    pub largest_peak_m_per_s2: f64,
    /// Acceleration dose `D_z` over the measurement (Formula 3), m/s².
    pub dz_m_per_s2: f64,
    /// Daily dose `D_zd` (Formula 4), m/s².
    pub dzd_m_per_s2: f64,
    /// Daily compressive dose `S_d` (Annex C), MPa.
    pub sd_mpa: BySex,
    /// Risk factor `R` over the working life (Annex C), dimensionless.
    pub r_factor: BySex,
    /// Probability of an adverse health effect `P` (Annex C), dimensionless.
    pub probability: BySex,
    /// The working life `R` and `P` assume.
    pub working_life: WorkingLife,
    /// The static stress in `R`, MPa.
    pub static_stress_mpa: f64,
    /// Whether the record is within the standard's scope.
    pub scope: Scope,
    /// What limits the result (outside the scope).
    #[serde(default)]
    pub warnings: Vec<String>,
}

/// Assesses the seat's vertical acceleration `a_z` (m/s², at
/// `sample_rate_hz`) for repeated shocks: the spine response of the whole
/// record (from rest at its first sample, mean removed), its peaks from
/// the statistics start on ([`ShockOptions::stats_start_s`],
/// [`ShockOptions::skip_start_up`]), and the doses of that window.
pub fn assess_shocks(
    a_z: &[f64],
    sample_rate_hz: f64,
    opts: &ShockOptions,
) -> Result<ShockAssessment, ComfortError> {
    check_samples(a_z, sample_rate_hz)?;
    check("exposure_hours", opts.exposure_hours, f64::MIN_POSITIVE)?;
    opts.working_life.check()?;
    check("stats_start_s", opts.stats_start_s, 0.0)?;
    let record_s = a_z.len() as f64 / sample_rate_hz;
    let stats_start_s =
        crate::statistics_start_s(opts.stats_start_s, opts.skip_start_up, spine_start_up_s(), record_s);
    let k0 = crate::first_sample_at(stats_start_s, sample_rate_hz);
    if k0 >= a_z.len() {
        return Err(ComfortError::NoSamples(format!(
            "ISO 2631-5: {} samples at {sample_rate_hz} Hz end before the statistics start at {stats_start_s} s",
            a_z.len()
        )));
    }
    let measured_s = (a_z.len() - k0) as f64 / sample_rate_hz;
    let a_lz = spine_response(a_z, sample_rate_hz)?;
    let peaks = response_peaks(&a_lz[k0..]);
    let dz = acceleration_dose(&peaks);
    let dzd =
        daily_dose(&[DoseCondition { dz_m_per_s2: dz, measured_s, daily_s: opts.exposure_hours * 3600.0 }])?;
    let life = opts.working_life;
    let AnnexC { sd_mpa: sd, r_factor: r, probability: p } = annex_c(dzd, &life)?;
    let scope = scope_of(&a_z[k0..], sample_rate_hz)?;
    let mut warnings = Vec::new();
    let shocks = effective_shocks(&peaks);
    if measured_s < MIN_RECORD_S {
        warnings.push(format!(
            "ISO 2631-5: the record is {measured_s:.3} s long, shorter than the {MIN_RECORD_S} s a representative record needs: its daily dose scales it by (t_d/t_m)^(1/6) = {:.2}; measure longer",
            (opts.exposure_hours * 3600.0 / measured_s).powf(1.0 / 6.0)
        ));
    }
    if shocks < MIN_EFFECTIVE_SHOCKS {
        warnings.push(format!(
            "ISO 2631-5: the record holds {shocks:.1} effective shocks (sum of A_i^6 over the largest peak's A^6), fewer than the {MIN_EFFECTIVE_SHOCKS} a representative record needs: its rate of shocks, taken for the day's, is uncertain by more than 10 % in D_zd; measure longer"
        ));
    }
    if scope.peak_input_m_per_s2 > SCOPE_PEAK_M_PER_S2 {
        warnings.push(format!(
            "ISO 2631-5: the seat's peak acceleration {:.1} m/s^2 exceeds the standard's scope of 14 g ({:.1} m/s^2)",
            scope.peak_input_m_per_s2, SCOPE_PEAK_M_PER_S2
        ));
    }
    if scope.out_of_band_fraction > OUT_OF_BAND_LIMIT {
        warnings.push(format!(
            "ISO 2631-5: {:.1} % of the seat's variance lies outside the standard's {} Hz to {} Hz (bound {} %)",
            100.0 * scope.out_of_band_fraction,
            SCOPE_BAND_HZ.0,
            SCOPE_BAND_HZ.1,
            100.0 * OUT_OF_BAND_LIMIT
        ));
    }
    Ok(ShockAssessment {
        sample_rate_hz,
        measured_s,
        stats_start_s,
        exposure_hours: opts.exposure_hours,
        peaks: peaks.len(),
        effective_shocks: shocks,
        representative: measured_s >= MIN_RECORD_S && shocks >= MIN_EFFECTIVE_SHOCKS,
        largest_peak_m_per_s2: peaks.iter().copied().fold(0.0, f64::max),
        dz_m_per_s2: dz,
        dzd_m_per_s2: dzd,
        sd_mpa: sd,
        r_factor: r,
        probability: p,
        working_life: life,
        static_stress_mpa: life.static_stress_mpa,
        scope,
        warnings,
    })
}

/// Annex C's outcome of a daily dose, for each sex.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AnnexC {
    /// Daily compressive dose `S_d`, MPa.
    pub sd_mpa: BySex,
    /// Risk factor `R`, dimensionless.
    pub r_factor: BySex,
    /// Probability `P` of an adverse health effect, dimensionless.
    pub probability: BySex,
}

/// `S_d`, `R` and `P` of a daily dose `D_zd` (m/s²) over a working life.
pub fn annex_c(dzd_m_per_s2: f64, life: &WorkingLife) -> Result<AnnexC, ComfortError> {
    let sd = BySex::from_fn(|sex| Ok(compressive_dose_mpa(dzd_m_per_s2, sex)))?;
    let r = BySex::from_fn(|sex| r_factor(compressive_dose_mpa(dzd_m_per_s2, sex), life, sex))?;
    let p = BySex { male: probability(r.male, Sex::Male), female: probability(r.female, Sex::Female) };
    Ok(AnnexC { sd_mpa: sd, r_factor: r, probability: p })
}

/// One operation's share of a day's shock dose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShockCondition {
    /// The operation's name.
    pub name: String,
    /// Its daily duration, h.
    pub hours: f64,
    /// Its measured duration `t_m`, s.
    pub measured_s: f64,
    /// Its acceleration dose `D_z` over the measurement, m/s².
    pub dz_m_per_s2: f64,
    /// Its own daily dose `D_z (t_d / t_m)^{1/6}`, m/s².
    pub dzd_m_per_s2: f64,
}

/// A working day's ISO 2631-5 dose over several conditions (Formula 5) and
/// Annex C's outcome (`iso2631_5` in `ridelab exposure --json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DailyShockDose {
    /// The day's daily dose `D_zd`, m/s².
    pub dzd_m_per_s2: f64,
    /// The conditions, in the day's order.
    pub operations: Vec<ShockCondition>,
    /// The condition with the largest own daily dose.
    pub dominant_operation: String,
    /// `S_d`, `R`, `P` for each sex.
    #[serde(flatten)]
    pub annex_c: AnnexC,
    /// The working life `R` and `P` assume.
    pub working_life: WorkingLife,
}

/// The day's dose from its conditions, each named after its operation.
pub fn daily_shock_dose(
    conditions: &[(String, DoseCondition)],
    life: &WorkingLife,
) -> Result<DailyShockDose, ComfortError> {
    if conditions.is_empty() {
        return Err(bad("operations", "a day's shock dose needs at least one condition".into()));
    }
    let all: Vec<DoseCondition> = conditions.iter().map(|(_, c)| *c).collect();
    let dzd = daily_dose(&all)?;
    let mut operations = Vec::new();
    for (name, c) in conditions {
        operations.push(ShockCondition {
            name: name.clone(),
            hours: c.daily_s / 3600.0,
            measured_s: c.measured_s,
            dz_m_per_s2: c.dz_m_per_s2,
            dzd_m_per_s2: daily_dose(&[*c])?,
        });
    }
    let dominant = operations
        .iter()
        .max_by(|a, b| a.dzd_m_per_s2.total_cmp(&b.dzd_m_per_s2))
        .map(|o| o.name.clone())
        .expect("at least one condition");
    Ok(DailyShockDose {
        dzd_m_per_s2: dzd,
        operations,
        dominant_operation: dominant,
        annex_c: annex_c(dzd, life)?,
        working_life: *life,
    })
}

/// The scope check of a record: its peak and its variance outside the band.
fn scope_of(a_z: &[f64], sample_rate_hz: f64) -> Result<Scope, ComfortError> {
    let mut x = remove_mean(a_z);
    let peak = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let n = x.len();
    let fft = RealFftPlanner::<f64>::new().plan_fft_forward(n);
    let mut spec = fft.make_output_vec();
    fft.process(&mut x, &mut spec)
        .map_err(|e| ComfortError::BadOption { option: "samples", reason: format!("FFT: {e}") })?;
    let (mut total, mut outside) = (0.0, 0.0);
    for (k, c) in spec.iter().enumerate().skip(1) {
        // One-sided: every bin but the Nyquist bin (n even) stands for two.
        let weight = if n % 2 == 0 && k == n / 2 { 1.0 } else { 2.0 };
        let e = weight * c.norm_sqr();
        let f = k as f64 * sample_rate_hz / n as f64;
        total += e;
        if f < SCOPE_BAND_HZ.0 || f > SCOPE_BAND_HZ.1 {
            outside += e;
        }
    }
    let out_of_band_fraction = if total > 0.0 { outside / total } else { 0.0 };
    Ok(Scope {
        peak_input_m_per_s2: peak,
        out_of_band_fraction,
        within: peak <= SCOPE_PEAK_M_PER_S2 && out_of_band_fraction <= OUT_OF_BAND_LIMIT,
    })
}

fn bad(option: &'static str, reason: String) -> ComfortError {
    ComfortError::BadOption { option, reason }
}

fn check(option: &'static str, v: f64, min: f64) -> Result<(), ComfortError> {
    if v.is_finite() && v >= min {
        Ok(())
    } else {
        Err(bad(option, format!("must be finite and {}, got {v}", if min > 0.0 { "> 0" } else { ">= 0" })))
    }
}
