//! Time-dependent loads on bodies.

use crate::plausible::Plausible;

/// A drum's rotating eccentric (paper Eq. 16, docs/model-jiao2020.md section 4.6): the
/// vertical projection of the centrifugal force,
/// `F_e(t) = m_e*e*omega^2*sin(omega*t + phase)`, omega = 2*pi*f, upward on
/// the body point.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotatingEccentric {
    /// Eccentric moment m_e*e, kg m (>= 0).
    pub eccentric_moment_kg_m: f64,
    /// Rotation frequency f, Hz (>= 0).
    pub frequency_hz: f64,
    /// Phase at t = 0, rad (default 0).
    #[serde(default)]
    pub phase_rad: f64,
}

/// The plausible range of each parameter ([`crate::plausible`]: outside
/// it a run warns, naming the field, its value, the range and why).
impl RotatingEccentric {
    /// The ranges, one per physical parameter.
    pub const PLAUSIBLE: &'static [Plausible<RotatingEccentric>] = &[
        Plausible {
            field: "eccentric_moment_kg_m",
            unit: "kg m",
            min: 0.0,
            max: 100.0,
            why: "a vibratory roller's eccentric moment, about 0.5 to 10 kg m",
            value: |p| Some(p.eccentric_moment_kg_m),
        },
        Plausible {
            field: "frequency_hz",
            unit: "Hz",
            min: 0.0,
            max: 100.0,
            why: "a vibratory drum's frequency, about 25 to 70 Hz",
            value: |p| Some(p.frequency_hz),
        },
    ];
}

impl RotatingEccentric {
    /// Force amplitude m_e*e*omega^2, N.
    pub fn amplitude_n(&self) -> f64 {
        let w = 2.0 * std::f64::consts::PI * self.frequency_hz;
        self.eccentric_moment_kg_m * w * w
    }

    /// Force at time `t_s`, N (upward).
    #[inline]
    pub fn force(&self, t_s: f64) -> f64 {
        let w = 2.0 * std::f64::consts::PI * self.frequency_hz;
        self.eccentric_moment_kg_m * w * w * (w * t_s + self.phase_rad).sin()
    }

    /// Parameter check.
    pub fn validate(&self) -> Result<(), String> {
        crate::elements::non_negative("eccentric_moment_kg_m", self.eccentric_moment_kg_m)?;
        crate::elements::non_negative("frequency_hz", self.frequency_hz)?;
        if !self.phase_rad.is_finite() {
            return Err("`phase_rad` must be finite".into());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn preset_amplitude_is_190_kn() {
        let e = RotatingEccentric { eccentric_moment_kg_m: 3.93, frequency_hz: 35.0, phase_rad: 0.0 };
        assert!((e.amplitude_n() - 3.93 * (70.0 * std::f64::consts::PI).powi(2)).abs() < 1e-9);
        assert!((e.amplitude_n() / 1e3 - 190.06).abs() < 0.01);
        let quarter = 1.0 / (4.0 * 35.0);
        assert!((e.force(quarter) - e.amplitude_n()).abs() < 1e-6 * e.amplitude_n());
    }
}
