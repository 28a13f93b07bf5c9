//! Linear Kelvin-Voigt element: spring and dashpot in parallel.
//!
//! `F = k*delta + c*delta_dot` (paper Eq. 1; rubber mounts TRI, the seat
//! suspension, drum rubber mounts and the articulation joint bushing).

use super::Kinematics;
use crate::plausible::Plausible;

/// Translational Kelvin-Voigt parameters.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KelvinVoigt {
    /// Stiffness k, N/m (>= 0).
    pub stiffness_n_per_m: f64,
    /// Viscous damping c, N s/m (>= 0).
    pub damping_n_s_per_m: f64,
}

/// The plausible range of each parameter ([`crate::plausible`]: outside
/// it a run warns, naming the field, its value, the range and why).
impl KelvinVoigt {
    /// The ranges, one per physical parameter.
    pub const PLAUSIBLE: &'static [Plausible<KelvinVoigt>] = &[
        Plausible {
            field: "stiffness_n_per_m",
            unit: "N/m",
            min: 0.0,
            max: 1e10,
            why: "0 is a damper alone; a stiff steel joint or soil is below 1e10 N/m",
            value: |p| Some(p.stiffness_n_per_m),
        },
        Plausible {
            field: "damping_n_s_per_m",
            unit: "N s/m",
            min: 0.0,
            max: 1e7,
            why: "0 up to a stiff soil's or joint's damping",
            value: |p| Some(p.damping_n_s_per_m),
        },
    ];
}

impl KelvinVoigt {
    /// The force law, N.
    #[inline]
    pub fn force(&self, k: &Kinematics) -> f64 {
        self.stiffness_n_per_m * k.delta() + self.damping_n_s_per_m * k.delta_dot()
    }

    /// Parameter check.
    pub fn validate(&self) -> Result<(), String> {
        super::non_negative("stiffness_n_per_m", self.stiffness_n_per_m)?;
        super::non_negative("damping_n_s_per_m", self.damping_n_s_per_m)
    }
}

/// Torsional Kelvin-Voigt parameters: `M = k*delta + c*delta_dot` on an
/// angle difference `delta = angle_L - angle_U` (rad).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TorsionalKelvinVoigt {
    /// Torsional stiffness, N m/rad (>= 0).
    pub stiffness_n_m_per_rad: f64,
    /// Torsional damping, N m s/rad (>= 0).
    pub damping_n_m_s_per_rad: f64,
}

/// The plausible range of each parameter ([`crate::plausible`]: outside
/// it a run warns, naming the field, its value, the range and why).
impl TorsionalKelvinVoigt {
    /// The ranges, one per physical parameter.
    pub const PLAUSIBLE: &'static [Plausible<TorsionalKelvinVoigt>] = &[
        Plausible {
            field: "stiffness_n_m_per_rad",
            unit: "N m/rad",
            min: 0.0,
            max: 1e10,
            why: "0 up to a steel articulation joint in roll",
            value: |p| Some(p.stiffness_n_m_per_rad),
        },
        Plausible {
            field: "damping_n_m_s_per_rad",
            unit: "N m s/rad",
            min: 0.0,
            max: 1e8,
            why: "0 up to a joint's roll damping",
            value: |p| Some(p.damping_n_m_s_per_rad),
        },
    ];
}

impl TorsionalKelvinVoigt {
    /// The moment law, N m.
    #[inline]
    pub fn moment(&self, k: &Kinematics) -> f64 {
        self.stiffness_n_m_per_rad * k.delta() + self.damping_n_m_s_per_rad * k.delta_dot()
    }

    /// Parameter check.
    pub fn validate(&self) -> Result<(), String> {
        super::non_negative("stiffness_n_m_per_rad", self.stiffness_n_m_per_rad)?;
        super::non_negative("damping_n_m_s_per_rad", self.damping_n_m_s_per_rad)
    }
}

impl super::ForceLaw for KelvinVoigt {
    const KIND: &'static str = "kelvin_voigt";
    const RANGES: &'static [Plausible<Self>] = KelvinVoigt::PLAUSIBLE;
    const STATE_NAMES: &'static [(&'static str, &'static str)] = &[];
    fn motion(&self) -> super::Motion {
        super::Motion::Translational
    }
    fn validate(&self) -> Result<(), String> {
        KelvinVoigt::validate(self)
    }
    #[inline(always)]
    fn force(&self, k: &Kinematics, _states: &[f64], _rates: &mut [f64]) -> f64 {
        KelvinVoigt::force(self, k)
    }
    fn jacobian_with(
        &self,
        _k: &Kinematics,
        _states: &[f64],
        _lin: super::Linearisation,
    ) -> super::ElementJacobian {
        super::ElementJacobian::spring_damper(self.stiffness_n_per_m, self.damping_n_s_per_m)
    }
    fn initial_states(&self, _k: &Kinematics, _states: &mut [f64]) {}
    fn is_unilateral_contact(&self) -> bool {
        false
    }
    fn is_linear(&self) -> bool {
        true
    }
    fn level_dependence(&self) -> super::LevelDependence {
        super::LevelDependence::default()
    }
    fn ground_damper_n_s_per_m(&self) -> Option<f64> {
        Some(self.damping_n_s_per_m)
    }
    fn linear_spring_stiffness(&self) -> Option<f64> {
        Some(self.stiffness_n_per_m)
    }
}

impl super::ForceLaw for TorsionalKelvinVoigt {
    const KIND: &'static str = "torsional_kelvin_voigt";
    const RANGES: &'static [Plausible<Self>] = TorsionalKelvinVoigt::PLAUSIBLE;
    const STATE_NAMES: &'static [(&'static str, &'static str)] = &[];
    fn motion(&self) -> super::Motion {
        super::Motion::Torsional
    }
    fn validate(&self) -> Result<(), String> {
        TorsionalKelvinVoigt::validate(self)
    }
    #[inline(always)]
    fn force(&self, k: &Kinematics, _states: &[f64], _rates: &mut [f64]) -> f64 {
        self.moment(k)
    }
    fn jacobian_with(
        &self,
        _k: &Kinematics,
        _states: &[f64],
        _lin: super::Linearisation,
    ) -> super::ElementJacobian {
        super::ElementJacobian::spring_damper(self.stiffness_n_m_per_rad, self.damping_n_m_s_per_rad)
    }
    fn initial_states(&self, _k: &Kinematics, _states: &mut [f64]) {}
    fn is_unilateral_contact(&self) -> bool {
        false
    }
    fn is_linear(&self) -> bool {
        true
    }
    fn level_dependence(&self) -> super::LevelDependence {
        super::LevelDependence::default()
    }
    fn ground_damper_n_s_per_m(&self) -> Option<f64> {
        // A rotation has no ground end.
        None
    }
    fn linear_spring_stiffness(&self) -> Option<f64> {
        Some(self.stiffness_n_m_per_rad)
    }
}
#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn force_matches_hand_value() {
        // delta = 0.01 - (-0.02) = 0.03 m, delta_dot = -0.1 - 0.4 = -0.5 m/s
        let k = Kinematics { w_upper: -0.02, w_upper_dot: 0.4, w_lower: 0.01, w_lower_dot: -0.1 };
        let e = KelvinVoigt { stiffness_n_per_m: 9.1e5, damping_n_s_per_m: 218.0 };
        assert!((e.force(&k) - (9.1e5 * 0.03 - 218.0 * 0.5)).abs() < 1e-9);
        let t = TorsionalKelvinVoigt { stiffness_n_m_per_rad: 2e8, damping_n_m_s_per_rad: 1e5 };
        assert!((t.moment(&k) - (2e8 * 0.03 - 1e5 * 0.5)).abs() < 1e-6);
        assert!(KelvinVoigt { stiffness_n_per_m: -1.0, damping_n_s_per_m: 0.0 }.validate().is_err());
    }
}
