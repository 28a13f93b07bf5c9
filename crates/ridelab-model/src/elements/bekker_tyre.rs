//! Tyre on deformable (Bekker) soil through a massless contact node (paper
//! Eq. 17, docs/model-jiao2020.md section 4.5).
//!
//! The tyre is a Kelvin-Voigt element (k_t, c_t) between the wheel point
//! (upper) and a massless node at elevation `u`; the node rests on the soil,
//! whose pressure-sinkage law is Bekker's, `p = (k_c/b + k_phi)*s^n`, over
//! the contact area A_t:
//! ```text
//! s         = r - u                            (sinkage; r = terrain elevation)
//! F_soil(s) = K_B*s^n for s > 0, else 0,       K_B = A_t*(k_c/b_t + k_phi)
//! k_t*(u - w) + c_t*(u' - w') = F_soil(s)      (node equilibrium)
//! F         = F_soil(s)                        (upward on the wheel point)
//! ```
//! The contact is unilateral through `F_soil = 0` for `s <= 0`.

use super::Kinematics;
use crate::plausible::Plausible;

/// Internal-state names and units.
pub const STATE_NAMES: &[(&str, &str)] = &[("u", "m")];

/// Tyre and Bekker soil parameters.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BekkerTyre {
    /// Tyre radial stiffness k_t, N/m (> 0).
    pub tyre_stiffness_n_per_m: f64,
    /// Tyre radial damping c_t, N s/m (> 0: the node is massless).
    pub tyre_damping_n_s_per_m: f64,
    /// Bekker sinkage exponent n, dimensionless (> 0).
    pub sinkage_exponent: f64,
    /// Bekker cohesive modulus k_c, N/m^(n+1) (>= 0).
    pub cohesive_modulus: f64,
    /// Bekker frictional modulus k_phi, N/m^(n+2) (>= 0).
    pub frictional_modulus: f64,
    /// Contact patch width b_t, m (> 0).
    pub contact_width_m: f64,
    /// Contact patch area A_t, m^2 (> 0).
    pub contact_area_m2: f64,
}

/// The plausible range of each parameter ([`crate::plausible`]: outside
/// it a run warns, naming the field, its value, the range and why).
impl BekkerTyre {
    /// The ranges, one per physical parameter.
    pub const PLAUSIBLE: &'static [Plausible<BekkerTyre>] = &[
        Plausible {
            field: "tyre_stiffness_n_per_m",
            unit: "N/m",
            min: 1e4,
            max: 1e8,
            why: "a small tyre's radial stiffness up to a large earth-mover's",
            value: |p| Some(p.tyre_stiffness_n_per_m),
        },
        Plausible {
            field: "tyre_damping_n_s_per_m",
            unit: "N s/m",
            min: 1.0,
            max: 1e6,
            why: "a tyre's radial damping",
            value: |p| Some(p.tyre_damping_n_s_per_m),
        },
        Plausible {
            field: "sinkage_exponent",
            unit: "",
            min: 0.1,
            max: 2.0,
            why: "Bekker's n of soils and snow, about 0.2 to 1.6 in Wong's tables",
            value: |p| Some(p.sinkage_exponent),
        },
        Plausible {
            field: "cohesive_modulus",
            unit: "N/m^(n+1)",
            min: 0.0,
            max: 1e6,
            why: "Bekker's k_c of soils and snow, up to about 1e5 in Wong's tables",
            value: |p| Some(p.cohesive_modulus),
        },
        Plausible {
            field: "frictional_modulus",
            unit: "N/m^(n+2)",
            min: 0.0,
            max: 1e8,
            why: "Bekker's k_phi of soils and snow, up to about 1e7 in Wong's tables",
            value: |p| Some(p.frictional_modulus),
        },
        Plausible {
            field: "contact_width_m",
            unit: "m",
            min: 0.05,
            max: 3.0,
            why: "a tyre's contact patch width, a narrow tyre's to a wide earth-mover's",
            value: |p| Some(p.contact_width_m),
        },
        Plausible {
            field: "contact_area_m2",
            unit: "m^2",
            min: 1e-3,
            max: 5.0,
            why: "a tyre's contact patch area",
            value: |p| Some(p.contact_area_m2),
        },
    ];
}

impl BekkerTyre {
    /// K_B = A_t*(k_c/b_t + k_phi), N/m^n.
    #[inline]
    pub fn bekker_stiffness(&self) -> f64 {
        self.contact_area_m2 * (self.cohesive_modulus / self.contact_width_m + self.frictional_modulus)
    }

    /// Soil reaction F_soil(s), N, for sinkage s (m).
    #[inline]
    pub fn soil_force(&self, sinkage_m: f64) -> f64 {
        if sinkage_m > 0.0 {
            self.bekker_stiffness() * sinkage_m.powf(self.sinkage_exponent)
        } else {
            0.0
        }
    }

    /// dF_soil/ds, N/m: `n*K_B*s^(n-1)` for s > 0; 0 for s <= 0 (the
    /// lifted-off side, as the force law treats s = 0).
    #[inline]
    pub fn soil_stiffness(&self, sinkage_m: f64) -> f64 {
        if sinkage_m > 0.0 {
            self.sinkage_exponent * self.bekker_stiffness() * sinkage_m.powf(self.sinkage_exponent - 1.0)
        } else {
            0.0
        }
    }

    /// Partial derivatives of the force and of the node rate `u'` (see
    /// [`super::ElementJacobian`]; at s = 0 the lifted-off value 0 is used
    /// for dF_soil/ds).
    pub fn jacobian(&self, k: &Kinematics, states: &[f64]) -> super::ElementJacobian {
        self.jacobian_with(k, states, super::Linearisation::Tangent)
    }

    /// As [`Self::jacobian`], with the soil stiffness scaled by the contact
    /// probability of `lin` ([`super::Linearisation::Gaussian`]).
    pub fn jacobian_with(
        &self,
        k: &Kinematics,
        states: &[f64],
        lin: super::Linearisation,
    ) -> super::ElementJacobian {
        let ks = self.soil_stiffness(k.w_lower - states[0]) * lin.contact_probability();
        let (kt, ct) = (self.tyre_stiffness_n_per_m, self.tyre_damping_n_s_per_m);
        super::ElementJacobian {
            force_kin: [0.0, 0.0, ks, 0.0],
            force_states: [-ks, 0.0],
            rates_kin: [[kt / ct, 1.0, ks / ct, 0.0], [0.0; 4]],
            rates_states: [[(-ks - kt) / ct, 0.0], [0.0; 2]],
        }
    }

    /// The force law, N, and the node rate `u'`.
    #[inline]
    pub fn force(&self, k: &Kinematics, states: &[f64], rates: &mut [f64]) -> f64 {
        let u = states[0];
        let f = self.soil_force(k.w_lower - u);
        rates[0] =
            k.w_upper_dot + (f - self.tyre_stiffness_n_per_m * (u - k.w_upper)) / self.tyre_damping_n_s_per_m;
        f
    }

    /// A starting guess for the node elevation: the static node position if
    /// the soil were a linear spring of stiffness K_B (in 1/m^(n-1) units at 1 m).
    pub fn initial_node(&self, k: &Kinematics) -> f64 {
        let (kt, kb) = (self.tyre_stiffness_n_per_m, self.bekker_stiffness());
        // k_t*(u - w) = kb*(r - u)  =>  u = (k_t*w + kb*r)/(k_t + kb), with a
        // little sinkage so that the soil law starts with a non-zero slope.
        let u = (kt * k.w_upper + kb * k.w_lower) / (kt + kb);
        u.min(k.w_lower - 1e-4)
    }

    /// Parameter check.
    pub fn validate(&self) -> Result<(), String> {
        super::positive("tyre_stiffness_n_per_m", self.tyre_stiffness_n_per_m)?;
        super::positive("tyre_damping_n_s_per_m", self.tyre_damping_n_s_per_m)?;
        super::positive("sinkage_exponent", self.sinkage_exponent)?;
        super::non_negative("cohesive_modulus", self.cohesive_modulus)?;
        super::non_negative("frictional_modulus", self.frictional_modulus)?;
        super::positive("contact_width_m", self.contact_width_m)?;
        super::positive("contact_area_m2", self.contact_area_m2)
    }
}

impl super::ForceLaw for BekkerTyre {
    const KIND: &'static str = "bekker_tyre";
    const RANGES: &'static [Plausible<Self>] = BekkerTyre::PLAUSIBLE;
    const STATE_NAMES: &'static [(&'static str, &'static str)] = STATE_NAMES;
    fn motion(&self) -> super::Motion {
        super::Motion::Translational
    }
    fn validate(&self) -> Result<(), String> {
        BekkerTyre::validate(self)
    }
    #[inline(always)]
    fn force(&self, k: &Kinematics, states: &[f64], rates: &mut [f64]) -> f64 {
        BekkerTyre::force(self, k, states, rates)
    }
    fn jacobian_with(
        &self,
        k: &Kinematics,
        states: &[f64],
        lin: super::Linearisation,
    ) -> super::ElementJacobian {
        BekkerTyre::jacobian_with(self, k, states, lin)
    }
    fn initial_states(&self, k: &Kinematics, states: &mut [f64]) {
        states[0] = self.initial_node(k);
    }
    fn is_unilateral_contact(&self) -> bool {
        true
    }
    fn is_linear(&self) -> bool {
        false
    }
    fn level_dependence(&self) -> super::LevelDependence {
        super::LevelDependence { velocity: false, contact: true }
    }
    fn ground_damper_n_s_per_m(&self) -> Option<f64> {
        // Its damper acts on the massless node, not on the ground.
        None
    }
    fn linear_spring_stiffness(&self) -> Option<f64> {
        None
    }
}
#[cfg(test)]
mod tests {
    use super::*;

    fn grenville() -> BekkerTyre {
        BekkerTyre {
            tyre_stiffness_n_per_m: 0.5e6,
            tyre_damping_n_s_per_m: 4.0e3,
            sinkage_exponent: 1.01,
            cohesive_modulus: 0.06e3,
            frictional_modulus: 5880e3,
            contact_width_m: 0.58,
            contact_area_m2: 0.2,
        }
    }

    #[test]
    fn bekker_stiffness_matches_spec() {
        assert!((grenville().bekker_stiffness() - 1.17602e6).abs() < 1.0);
    }

    #[test]
    fn soil_law_hand_value_and_lift_off() {
        let t = grenville();
        let s: f64 = 0.0142;
        assert!((t.soil_force(s) - 0.2 * (60.0 / 0.58 + 5.88e6) * s.powf(1.01)).abs() < 1e-6);
        assert_eq!(t.soil_force(-0.001), 0.0);
        assert_eq!(t.soil_force(0.0), 0.0);
    }

    #[test]
    fn node_equation_at_rest() {
        let t = grenville();
        // Pick u, then place the wheel so that k_t*(u - w) = F_soil(r - u).
        let (r, u) = (0.0, -0.0142);
        let f = t.soil_force(r - u);
        let w = u - f / t.tyre_stiffness_n_per_m;
        let k = Kinematics { w_upper: w, w_upper_dot: 0.0, w_lower: r, w_lower_dot: 0.0 };
        let mut rate = [1.0];
        let force = t.force(&k, &[u], &mut rate);
        assert!(rate[0].abs() < 1e-12, "{}", rate[0]);
        assert!((force - f).abs() < 1e-9);
        // Off the ground the node relaxes towards the wheel at rate k_t/c_t.
        let up = Kinematics { w_upper: 0.01, w_lower: 0.0, ..Default::default() };
        t.force(&up, &[0.005], &mut rate);
        assert!((rate[0] - (-(0.5e6 * (0.005 - 0.01)) / 4.0e3)).abs() < 1e-12);
    }
}
