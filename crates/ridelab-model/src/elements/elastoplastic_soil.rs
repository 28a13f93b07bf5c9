//! Elastoplastic soil under a rigid drum (paper Eq. 16, docs/model-jiao2020.md
//! section 4.4): a plastic spring `k_sp` in series with a Kelvin-Voigt
//! element (`k_se`, `c_se`).
//!
//! With penetration `Delta = delta` (terrain elevation minus the drum point's
//! displacement) and `s` the compression of the Kelvin-Voigt element:
//! ```text
//! F      = k_sp*(Delta - s)            (upward on the drum)
//! c_se*s' = F - k_se*s
//! ```
//! so that `epsilon = k_sp/(k_sp + k_se)` and `gamma = c_se/k_sp` are the
//! paper's plasticity and damping factors. With `unilateral = true` the
//! plastic spring cannot pull: `F = max(0, k_sp*(Delta - s))` and the
//! Kelvin-Voigt element relaxes while the drum is off the ground.

use super::Kinematics;
use crate::plausible::Plausible;

/// Internal-state names and units.
pub const STATE_NAMES: &[(&str, &str)] = &[("s_kv", "m")];

/// Elastoplastic soil parameters.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ElastoplasticSoil {
    /// Plastic spring stiffness k_sp, N/m (> 0).
    pub plastic_stiffness_n_per_m: f64,
    /// Elastic stiffness of the Kelvin-Voigt element k_se, N/m (>= 0).
    pub elastic_stiffness_n_per_m: f64,
    /// Damping of the Kelvin-Voigt element c_se, N s/m (> 0).
    pub elastic_damping_n_s_per_m: f64,
    /// Contact that cannot pull (drum lift-off), default false (bilateral, as in the paper).
    #[serde(default)]
    pub unilateral: bool,
}

/// The plausible range of each parameter ([`crate::plausible`]: outside
/// it a run warns, naming the field, its value, the range and why).
impl ElastoplasticSoil {
    /// The ranges, one per physical parameter.
    pub const PLAUSIBLE: &'static [Plausible<ElastoplasticSoil>] = &[
        Plausible {
            field: "plastic_stiffness_n_per_m",
            unit: "N/m",
            min: 1e4,
            max: 1e10,
            why: "loose soil under a light wheel up to rock under a drum",
            value: |p| Some(p.plastic_stiffness_n_per_m),
        },
        Plausible {
            field: "elastic_stiffness_n_per_m",
            unit: "N/m",
            min: 0.0,
            max: 1e10,
            why: "0 (no elastic part) up to rock",
            value: |p| Some(p.elastic_stiffness_n_per_m),
        },
        Plausible {
            field: "elastic_damping_n_s_per_m",
            unit: "N s/m",
            min: 10.0,
            max: 1e8,
            why: "a soil's damping under a wheel or a drum",
            value: |p| Some(p.elastic_damping_n_s_per_m),
        },
    ];
}

impl ElastoplasticSoil {
    /// The force law, N, and the Kelvin-Voigt compression rate.
    #[inline]
    pub fn force(&self, k: &Kinematics, states: &[f64], rates: &mut [f64]) -> f64 {
        let s = states[0];
        let mut f = self.plastic_stiffness_n_per_m * (k.delta() - s);
        if self.unilateral && f < 0.0 {
            f = 0.0;
        }
        rates[0] = (f - self.elastic_stiffness_n_per_m * s) / self.elastic_damping_n_s_per_m;
        f
    }

    /// Partial derivatives of the force and of the rate `s'`. With
    /// `unilateral`, the lifted-off branch (zero force partials) is used
    /// where `k_sp*(Delta - s) < 0`, the contact branch otherwise (also at
    /// exactly 0), as in [`Self::force`].
    pub fn jacobian(&self, k: &Kinematics, states: &[f64]) -> super::ElementJacobian {
        self.jacobian_with(k, states, super::Linearisation::Tangent)
    }

    /// As [`Self::jacobian`]; with `unilateral`, the plastic spring's
    /// stiffness is scaled by the contact probability of `lin`
    /// ([`super::Linearisation::Gaussian`]; a bilateral soil is linear).
    pub fn jacobian_with(
        &self,
        k: &Kinematics,
        states: &[f64],
        lin: super::Linearisation,
    ) -> super::ElementJacobian {
        let ksp = self.plastic_stiffness_n_per_m;
        let lifted = self.unilateral && ksp * (k.delta() - states[0]) < 0.0;
        let p = if self.unilateral { lin.contact_probability() } else { 1.0 };
        let g = if lifted { 0.0 } else { ksp * p };
        let c = self.elastic_damping_n_s_per_m;
        super::ElementJacobian {
            force_kin: [-g, 0.0, g, 0.0],
            force_states: [-g, 0.0],
            rates_kin: [[-g / c, 0.0, g / c, 0.0], [0.0; 4]],
            rates_states: [[(-g - self.elastic_stiffness_n_per_m) / c, 0.0], [0.0; 2]],
        }
    }

    /// Static compression of the Kelvin-Voigt element at penetration `delta`, m.
    pub fn static_kv_compression(&self, delta: f64) -> f64 {
        let (ksp, kse) = (self.plastic_stiffness_n_per_m, self.elastic_stiffness_n_per_m);
        let s = ksp * delta / (ksp + kse);
        if self.unilateral && delta < 0.0 {
            0.0
        } else {
            s
        }
    }

    /// Plasticity factor epsilon = k_sp/(k_sp + k_se), dimensionless.
    pub fn plasticity_factor(&self) -> f64 {
        self.plastic_stiffness_n_per_m / (self.plastic_stiffness_n_per_m + self.elastic_stiffness_n_per_m)
    }

    /// Parameter check.
    pub fn validate(&self) -> Result<(), String> {
        super::positive("plastic_stiffness_n_per_m", self.plastic_stiffness_n_per_m)?;
        super::non_negative("elastic_stiffness_n_per_m", self.elastic_stiffness_n_per_m)?;
        super::positive("elastic_damping_n_s_per_m", self.elastic_damping_n_s_per_m)
    }
}

impl super::ForceLaw for ElastoplasticSoil {
    const KIND: &'static str = "elastoplastic_soil";
    const RANGES: &'static [Plausible<Self>] = ElastoplasticSoil::PLAUSIBLE;
    const STATE_NAMES: &'static [(&'static str, &'static str)] = STATE_NAMES;
    fn motion(&self) -> super::Motion {
        super::Motion::Translational
    }
    fn validate(&self) -> Result<(), String> {
        ElastoplasticSoil::validate(self)
    }
    #[inline(always)]
    fn force(&self, k: &Kinematics, states: &[f64], rates: &mut [f64]) -> f64 {
        ElastoplasticSoil::force(self, k, states, rates)
    }
    fn jacobian_with(
        &self,
        k: &Kinematics,
        states: &[f64],
        lin: super::Linearisation,
    ) -> super::ElementJacobian {
        ElastoplasticSoil::jacobian_with(self, k, states, lin)
    }
    fn initial_states(&self, k: &Kinematics, states: &mut [f64]) {
        // A unilateral contact starts closed (as the Bekker node does), so
        // that Newton sees its stiffness even where the terrain under it is
        // below the unloaded body point.
        states[0] = if self.unilateral && k.delta() <= 0.0 {
            k.delta() - 1e-4
        } else {
            self.static_kv_compression(k.delta())
        };
    }
    fn is_unilateral_contact(&self) -> bool {
        self.unilateral
    }
    fn is_linear(&self) -> bool {
        !self.unilateral
    }
    fn level_dependence(&self) -> super::LevelDependence {
        super::LevelDependence { velocity: false, contact: self.unilateral }
    }
    fn ground_damper_n_s_per_m(&self) -> Option<f64> {
        // Its damping acts through the Kelvin-Voigt state.
        None
    }
    fn linear_spring_stiffness(&self) -> Option<f64> {
        None
    }
}
#[cfg(test)]
mod tests {
    use super::*;

    fn half() -> ElastoplasticSoil {
        ElastoplasticSoil {
            plastic_stiffness_n_per_m: 141.5e6,
            elastic_stiffness_n_per_m: 21.15e6,
            elastic_damping_n_s_per_m: 18.55e3,
            unilateral: false,
        }
    }

    #[test]
    fn paper_factors() {
        let e = half();
        assert!((e.plasticity_factor() - 0.870).abs() < 5e-4);
        let gamma = e.elastic_damping_n_s_per_m / e.plastic_stiffness_n_per_m;
        assert!((gamma - 1.311e-4).abs() < 1e-7);
    }

    #[test]
    fn static_state_is_a_rest_point_and_force_is_series_stiffness() {
        let e = half();
        let delta = 2.0e-3;
        let k = Kinematics { w_upper: -delta, ..Default::default() };
        let s = e.static_kv_compression(delta);
        let mut r = [1.0];
        let f = e.force(&k, &[s], &mut r);
        assert!(r[0].abs() < 1e-9, "{}", r[0]);
        let series = 141.5e6 * 21.15e6 / (141.5e6 + 21.15e6);
        assert!((f - series * delta).abs() < 1e-6 * f);
    }

    #[test]
    fn hand_value_and_unilateral_lift_off() {
        let e = half();
        // Delta = 1e-3, s = 4e-4: F = 141.5e6*6e-4 = 84900; s' = (84900 - 8460)/18550
        let k = Kinematics { w_lower: 1e-3, ..Default::default() };
        let mut r = [0.0];
        let f = e.force(&k, &[4e-4], &mut r);
        assert!((f - 84900.0).abs() < 1e-6);
        assert!((r[0] - (84900.0 - 8460.0) / 18550.0).abs() < 1e-12);
        let u = ElastoplasticSoil { unilateral: true, ..e };
        let lift = Kinematics { w_lower: -1e-3, ..Default::default() };
        let f = u.force(&lift, &[4e-4], &mut r);
        assert_eq!(f, 0.0);
        assert!((r[0] - (-21.15e6 * 4e-4 / 18550.0)).abs() < 1e-12);
    }
}
