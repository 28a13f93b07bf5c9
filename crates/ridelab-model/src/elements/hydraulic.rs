//! Hydraulic mount (HI): rubber main spring with linear damping and
//! quadratic orifice damping.
//!
//! `F = k*delta + c*delta_dot + c_h*|delta_dot|*delta_dot` (paper Eq. 7-8 for
//! the orifice term; the docs/model-jiao2020.md section 4.3 for the HI mount).

use super::Kinematics;
use crate::plausible::Plausible;

/// Hydraulic mount parameters.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HydraulicMount {
    /// Main (rubber) spring stiffness k, N/m (>= 0).
    pub stiffness_n_per_m: f64,
    /// Linear damping c, N s/m (>= 0).
    pub damping_n_s_per_m: f64,
    /// Quadratic orifice damping c_h, N s^2/m^2 (>= 0).
    pub orifice_damping_n_s2_per_m2: f64,
}

/// The plausible range of each parameter ([`crate::plausible`]: outside
/// it a run warns, naming the field, its value, the range and why).
impl HydraulicMount {
    /// The ranges, one per physical parameter.
    pub const PLAUSIBLE: &'static [Plausible<HydraulicMount>] = &[
        Plausible {
            field: "stiffness_n_per_m",
            unit: "N/m",
            min: 0.0,
            max: 1e9,
            why: "a rubber mount's spring",
            value: |p| Some(p.stiffness_n_per_m),
        },
        Plausible {
            field: "damping_n_s_per_m",
            unit: "N s/m",
            min: 0.0,
            max: 1e7,
            why: "a mount's linear damping",
            value: |p| Some(p.damping_n_s_per_m),
        },
        Plausible {
            field: "orifice_damping_n_s2_per_m2",
            unit: "N s^2/m^2",
            min: 0.0,
            max: 1e7,
            why: "a mount's hydraulic orifice",
            value: |p| Some(p.orifice_damping_n_s2_per_m2),
        },
    ];
}

impl HydraulicMount {
    /// The force law, N.
    #[inline]
    pub fn force(&self, k: &Kinematics) -> f64 {
        let dd = k.delta_dot();
        self.stiffness_n_per_m * k.delta()
            + self.damping_n_s_per_m * dd
            + self.orifice_damping_n_s2_per_m2 * dd.abs() * dd
    }

    /// Partial derivatives of the force: `dF/d(delta) = k`,
    /// `dF/d(delta_dot) = c + 2*c_h*|delta_dot|` (the orifice term `|v|*v` is
    /// differentiable, with derivative 0 at v = 0); with
    /// [`super::Linearisation::Statistical`] the orifice term gives
    /// `c_h*sigma*sqrt(8/pi)` instead.
    pub fn jacobian(&self, k: &Kinematics, lin: super::Linearisation) -> super::ElementJacobian {
        let ch = self.orifice_damping_n_s2_per_m2;
        let orifice = match lin.velocity_rms_m_per_s() {
            None => 2.0 * ch * k.delta_dot().abs(),
            Some(s) => super::gaussian_equivalent_damping(ch, 2.0, s),
        };
        let c = self.damping_n_s_per_m + orifice;
        super::ElementJacobian::spring_damper(self.stiffness_n_per_m, c)
    }

    /// Parameter check.
    pub fn validate(&self) -> Result<(), String> {
        super::non_negative("stiffness_n_per_m", self.stiffness_n_per_m)?;
        super::non_negative("damping_n_s_per_m", self.damping_n_s_per_m)?;
        super::non_negative("orifice_damping_n_s2_per_m2", self.orifice_damping_n_s2_per_m2)
    }
}

impl super::ForceLaw for HydraulicMount {
    const KIND: &'static str = "hydraulic_mount";
    const RANGES: &'static [Plausible<Self>] = HydraulicMount::PLAUSIBLE;
    const STATE_NAMES: &'static [(&'static str, &'static str)] = &[];
    fn motion(&self) -> super::Motion {
        super::Motion::Translational
    }
    fn validate(&self) -> Result<(), String> {
        HydraulicMount::validate(self)
    }
    #[inline(always)]
    fn force(&self, k: &Kinematics, _states: &[f64], _rates: &mut [f64]) -> f64 {
        HydraulicMount::force(self, k)
    }
    fn jacobian_with(
        &self,
        k: &Kinematics,
        _states: &[f64],
        lin: super::Linearisation,
    ) -> super::ElementJacobian {
        self.jacobian(k, lin)
    }
    fn initial_states(&self, _k: &Kinematics, _states: &mut [f64]) {}
    fn is_unilateral_contact(&self) -> bool {
        false
    }
    fn is_linear(&self) -> bool {
        // The orifice term c_h |v| v.
        false
    }
    fn level_dependence(&self) -> super::LevelDependence {
        super::LevelDependence { velocity: self.orifice_damping_n_s2_per_m2 > 0.0, contact: false }
    }
    fn ground_damper_n_s_per_m(&self) -> Option<f64> {
        None
    }
    fn linear_spring_stiffness(&self) -> Option<f64> {
        None
    }
}
#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn force_matches_hand_value() {
        let e = HydraulicMount {
            stiffness_n_per_m: 9.1e5,
            damping_n_s_per_m: 218.0,
            orifice_damping_n_s2_per_m2: 20e3,
        };
        // delta = 0.002, delta_dot = -0.3: 1820 - 65.4 - 1800 = -45.4 N
        let k = Kinematics { w_upper: 0.0, w_upper_dot: 0.3, w_lower: 0.002, w_lower_dot: 0.0 };
        assert!((e.force(&k) - (-45.4)).abs() < 1e-9, "{}", e.force(&k));
    }
}
