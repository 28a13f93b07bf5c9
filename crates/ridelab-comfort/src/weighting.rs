//! The ISO 8041-1 / ISO 2631-1 frequency weightings and their analog definition.
//!
//! Every weighting is the product of up to four analog second-order stages and a gain `K`:
//! - band-limiting high-pass, `s² / (s² + ω1 s/Q1 + ω1²)`, `Q1 = 1/√2`;
//! - band-limiting low-pass, `ω2² / (s² + ω2 s/Q2 + ω2²)`, `Q2 = 1/√2`;
//! - acceleration-velocity transition, `(1 + s/ω3) ω4² / (s² + ω4 s/Q4 + ω4²)` (without the
//!   `(1 + s/ω3)` factor when `f3` is infinite, absent when `f4` is);
//! - upward step, `(s² + ω5 s/Q5 + ω5²) / (s² + ω6 s/Q6 + ω6²)` (high-frequency gain 1,
//!   low-frequency gain `(f5/f6)²`);
//!
//! with `ωi = 2π fi` (rad/s) and `s = j 2π f`. Frequencies of the public API are in Hz.

use std::fmt;
use std::str::FromStr;

use realfft::num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::ComfortError;

/// A frequency weighting of ISO 8041-1 (ISO 2631-1 and ISO 2631-4 for `Wb`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Weighting {
    /// Vertical (z) whole-body, seat, feet and standing.
    Wk,
    /// Horizontal (x, y) whole-body.
    Wd,
    /// Motion sickness (vertical, 0.1 Hz to 0.5 Hz).
    Wf,
    /// Seat-back x axis.
    Wc,
    /// Rotational (roll, pitch, yaw); weighted value in rad/s².
    We,
    /// Vertical head, recumbent person.
    Wj,
    /// Vertical, railway vehicles (ISO 2631-4).
    Wb,
    /// Vertical and horizontal, people in buildings (ISO 2631-2:2003 Annex A,
    /// restated in ISO 8041-1:2017): flat in acceleration to about 5.7 Hz, in
    /// velocity above. Not judged by ISO 2631-1's comfort, health or the directive.
    Wm,
    /// Band-limiting only (ISO 8041-1's whole-body band limits, 0.4 Hz to
    /// 100 Hz; no frequency weighting): for band-limited unweighted values.
    /// Named `band`.
    #[serde(rename = "band")]
    Band,
}

/// The ISO 8041-1 parameters of one weighting (frequencies in Hz).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WeightingParameters {
    /// Band-limiting high-pass corner, Hz.
    pub f1_hz: f64,
    /// Band-limiting low-pass corner (the weighting's band edge), Hz.
    pub f2_hz: f64,
    /// a-v transition zero, Hz (`None`: infinite).
    pub f3_hz: Option<f64>,
    /// a-v transition pole, Hz (`None`: no transition stage).
    pub f4_hz: Option<f64>,
    /// Quality factor of the a-v transition pole (dimensionless).
    pub q4: f64,
    /// Upward-step zero, Hz (`None`: no upward step).
    pub f5_hz: Option<f64>,
    /// Quality factor of the upward-step zero (dimensionless).
    pub q5: f64,
    /// Upward-step pole, Hz (`None`: no upward step).
    pub f6_hz: Option<f64>,
    /// Quality factor of the upward-step pole (dimensionless).
    pub q6: f64,
    /// Gain factor K (dimensionless).
    pub k: f64,
}

/// One analog second-order stage `(n0 + n1 s + n2 s²) / (d0 + d1 s + d2 s²)`, `s` in rad/s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnalogStage {
    /// Numerator coefficients of `s⁰, s¹, s²`.
    pub num: [f64; 3],
    /// Denominator coefficients of `s⁰, s¹, s²`.
    pub den: [f64; 3],
}

impl AnalogStage {
    /// Complex response at frequency `f_hz` (Hz).
    pub fn response(&self, f_hz: f64) -> Complex64 {
        let s = Complex64::new(0.0, 2.0 * std::f64::consts::PI * f_hz);
        let n = self.num[0] + s * self.num[1] + s * s * self.num[2];
        let d = self.den[0] + s * self.den[1] + s * s * self.den[2];
        n / d
    }
}

const TWO_PI: f64 = 2.0 * std::f64::consts::PI;

impl Weighting {
    /// All weightings.
    pub const ALL: [Weighting; 9] = [
        Weighting::Wk,
        Weighting::Wd,
        Weighting::Wf,
        Weighting::Wc,
        Weighting::We,
        Weighting::Wj,
        Weighting::Wb,
        Weighting::Wm,
        Weighting::Band,
    ];

    /// The ISO 8041-1 filter parameters.
    pub fn parameters(self) -> WeightingParameters {
        let base = WeightingParameters {
            f1_hz: 0.4,
            f2_hz: 100.0,
            f3_hz: None,
            f4_hz: None,
            q4: 0.0,
            f5_hz: None,
            q5: 0.0,
            f6_hz: None,
            q6: 0.0,
            k: 1.0,
        };
        match self {
            Weighting::Wk => WeightingParameters {
                f3_hz: Some(12.5),
                f4_hz: Some(12.5),
                q4: 0.63,
                f5_hz: Some(2.37),
                q5: 0.91,
                f6_hz: Some(3.35),
                q6: 0.91,
                ..base
            },
            Weighting::Wd => WeightingParameters { f3_hz: Some(2.0), f4_hz: Some(2.0), q4: 0.63, ..base },
            Weighting::Wf => WeightingParameters {
                f1_hz: 0.08,
                f2_hz: 0.63,
                f3_hz: None,
                f4_hz: Some(0.25),
                q4: 0.86,
                f5_hz: Some(0.0625),
                q5: 0.80,
                f6_hz: Some(0.1),
                q6: 0.80,
                ..base
            },
            Weighting::Wc => WeightingParameters { f3_hz: Some(8.0), f4_hz: Some(8.0), q4: 0.63, ..base },
            Weighting::We => WeightingParameters { f3_hz: Some(1.0), f4_hz: Some(1.0), q4: 0.63, ..base },
            Weighting::Wj => {
                WeightingParameters { f5_hz: Some(3.75), q5: 0.91, f6_hz: Some(5.32), q6: 0.91, ..base }
            }
            Weighting::Wb => WeightingParameters {
                f3_hz: Some(16.0),
                f4_hz: Some(16.0),
                q4: 0.55,
                f5_hz: Some(2.5),
                q5: 0.90,
                f6_hz: Some(4.0),
                q6: 0.95,
                k: 1.024,
                ..base
            },
            // ISO 2631-2:2003 Annex A: f1 = 10^-0.1 Hz, f2 = 100 Hz,
            // f3 = f4 = 5.684 Hz, Q4 = 0.5, K = 1. With Q4 = 1/2 the a-v
            // transition is exactly the first-order low-pass ω4 / (s + ω4).
            Weighting::Wm => WeightingParameters {
                f1_hz: 10f64.powf(-0.1),
                f3_hz: Some(5.684),
                f4_hz: Some(5.684),
                q4: 0.5,
                ..base
            },
            Weighting::Band => base,
        }
    }

    /// The analog stages in cascade order (high-pass, low-pass, transition, step), without `K`.
    pub fn stages(self) -> Vec<AnalogStage> {
        let (stages, len) = self.stage_array();
        stages[..len].to_vec()
    }

    /// [`Weighting::stages`] without allocating: the stages in the first
    /// `len` entries (at most four: band limiting, a-v transition, upward step).
    fn stage_array(self) -> ([AnalogStage; 4], usize) {
        let p = self.parameters();
        let q1 = std::f64::consts::FRAC_1_SQRT_2;
        let w1 = TWO_PI * p.f1_hz;
        let w2 = TWO_PI * p.f2_hz;
        let none = AnalogStage { num: [0.0; 3], den: [1.0, 0.0, 0.0] };
        let mut stages = [none; 4];
        stages[0] = AnalogStage { num: [0.0, 0.0, 1.0], den: [w1 * w1, w1 / q1, 1.0] };
        stages[1] = AnalogStage { num: [w2 * w2, 0.0, 0.0], den: [w2 * w2, w2 / q1, 1.0] };
        let mut len = 2;
        if let Some(f4) = p.f4_hz {
            let w4 = TWO_PI * f4;
            let n1 = match p.f3_hz {
                Some(f3) => w4 * w4 / (TWO_PI * f3),
                None => 0.0,
            };
            stages[len] = AnalogStage { num: [w4 * w4, n1, 0.0], den: [w4 * w4, w4 / p.q4, 1.0] };
            len += 1;
        }
        if let (Some(f5), Some(f6)) = (p.f5_hz, p.f6_hz) {
            let (w5, w6) = (TWO_PI * f5, TWO_PI * f6);
            stages[len] = AnalogStage { num: [w5 * w5, w5 / p.q5, 1.0], den: [w6 * w6, w6 / p.q6, 1.0] };
            len += 1;
        }
        (stages, len)
    }

    /// Complex analog response `W(j 2π f)` at `f_hz` (Hz), including `K`.
    pub fn response(self, f_hz: f64) -> Complex64 {
        let k = self.parameters().k;
        let (stages, len) = self.stage_array();
        stages[..len].iter().fold(Complex64::new(k, 0.0), |acc, s| acc * s.response(f_hz))
    }

    /// Weighting factor `|W(j 2π f)|` at `f_hz` (Hz), dimensionless.
    pub fn magnitude(self, f_hz: f64) -> f64 {
        self.response(f_hz).norm()
    }

    /// Whether ISO 2631-1's comfort, health and 2002/44/EC judge a value of
    /// this weighting: not `Wf` (motion sickness, its MSDV only), `Wm`
    /// (buildings, ISO 2631-2) or `band` (unweighted values).
    pub fn judged_by_iso2631_1(self) -> bool {
        !matches!(self, Weighting::Wf | Weighting::Wm | Weighting::Band)
    }

    /// Upper band edge `f2` of the band limiting, in Hz.
    pub fn band_edge_hz(self) -> f64 {
        self.parameters().f2_hz
    }

    /// Highest frequency, in Hz, up to which a realisation must follow the analog weighting:
    /// the band edge `f2` (100 Hz, which covers the 80 Hz of ISO 2631-1; 0.63 Hz for `Wf`).
    pub fn check_limit_hz(self) -> f64 {
        self.band_edge_hz()
    }

    /// Lowest sample rate accepted for this weighting, in Hz: `2.56 · f2` (256 Hz for the
    /// whole-body weightings, 1.6128 Hz for `Wf`).
    pub fn min_sample_rate_hz(self) -> f64 {
        2.56 * self.band_edge_hz()
    }

    /// Fails with [`ComfortError::SampleRateTooLow`] unless `sample_rate_hz` is finite and at
    /// least [`Weighting::min_sample_rate_hz`].
    pub fn check_sample_rate(self, sample_rate_hz: f64) -> Result<(), ComfortError> {
        if !sample_rate_hz.is_finite() || sample_rate_hz < self.min_sample_rate_hz() * (1.0 - 1e-12) {
            return Err(ComfortError::SampleRateTooLow {
                weighting: self,
                sample_rate_hz,
                minimum_hz: self.min_sample_rate_hz(),
            });
        }
        Ok(())
    }

    /// Slowest decay rate of the weighting's poles, in 1/s (`min |Re p|`).
    pub fn slowest_decay_per_s(self) -> f64 {
        self.stages()
            .iter()
            .map(|s| {
                // Roots of d2 s² + d1 s + d0: real part -d1/(2 d2) for complex pairs.
                let (d0, d1, d2) = (s.den[0], s.den[1], s.den[2]);
                let disc = d1 * d1 - 4.0 * d2 * d0;
                if disc < 0.0 {
                    d1 / (2.0 * d2)
                } else {
                    (d1 - disc.sqrt()) / (2.0 * d2)
                }
            })
            .fold(f64::INFINITY, f64::min)
    }
}

impl fmt::Display for Weighting {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = match self {
            Weighting::Wk => "Wk",
            Weighting::Wd => "Wd",
            Weighting::Wf => "Wf",
            Weighting::Wc => "Wc",
            Weighting::We => "We",
            Weighting::Wj => "Wj",
            Weighting::Wb => "Wb",
            Weighting::Wm => "Wm",
            Weighting::Band => "band",
        };
        f.write_str(s)
    }
}

impl FromStr for Weighting {
    type Err = ComfortError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Weighting::ALL
            .into_iter()
            .find(|w| w.to_string().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| ComfortError::UnknownWeighting(s.to_string()))
    }
}
