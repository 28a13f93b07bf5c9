//! Hydro-pneumatic isolation mount (HPI), and the pneumatic mount (PI) as its
//! special case `c_h = 0`.
//!
//! Paper Eq. 2-9 in the reading of the docs/model-jiao2020.md section 4.2. The
//! air bag is a static spring `k_e` in parallel with a viscous-stiffness
//! branch `k_v` that drives the air column in the surge pipe (displacement
//! `v`, effective mass `M`, loss `c_beta*|v_dot|^beta*sign(v_dot)`), plus
//! the hydraulic damper's orifice loss `c_h*|delta_dot|*delta_dot`:
//!
//! ```text
//! F     = k_e*delta + k_v*(delta - v) + c_h*|delta_dot|*delta_dot
//! M*v'' = k_v*(delta - v) - c_beta*|v'|^beta*sign(v')
//! ```
//! Internal states: `v` (m) and `v_dot` (m/s). Gravity does not act on `M`
//! (an area-ratio effective inertia), so at rest `v = delta`.

use super::Kinematics;
use crate::plausible::Plausible;

/// Internal-state names and units.
pub const STATE_NAMES: &[(&str, &str)] = &[("v", "m"), ("v_dot", "m/s")];

fn default_beta() -> f64 {
    2.0
}

/// Hydro-pneumatic mount parameters.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HydroPneumatic {
    /// Effective air mass in the surge pipe M, kg (> 0).
    pub surge_mass_kg: f64,
    /// Static (elastic) stiffness k_e, N/m (>= 0).
    pub static_stiffness_n_per_m: f64,
    /// Viscous stiffness k_v, N/m (> 0).
    pub viscous_stiffness_n_per_m: f64,
    /// Surge-pipe loss coefficient c_beta, N (s/m)^beta (N s^2/m^2 for beta = 2), >= 0.
    pub surge_damping: f64,
    /// Exponent beta of the surge-pipe loss, dimensionless (default 2:
    /// turbulent loss; docs/model-jiao2020.md section 4.2).
    #[serde(default = "default_beta")]
    pub surge_damping_exponent: f64,
    /// Hydraulic orifice damping c_h, N s^2/m^2 (>= 0; 0 gives the pneumatic mount PI).
    pub orifice_damping_n_s2_per_m2: f64,
}

/// The plausible range of each parameter ([`crate::plausible`]: outside
/// it a run warns, naming the field, its value, the range and why).
impl HydroPneumatic {
    /// The ranges, one per physical parameter.
    pub const PLAUSIBLE: &'static [Plausible<HydroPneumatic>] = &[
        Plausible {
            field: "surge_mass_kg",
            unit: "kg",
            min: 0.01,
            max: 1e3,
            why: "the effective air mass in a surge pipe, tens of kg in the preset",
            value: |p| Some(p.surge_mass_kg),
        },
        Plausible {
            field: "static_stiffness_n_per_m",
            unit: "N/m",
            min: 0.0,
            max: 1e8,
            why: "a cab mount's gas spring",
            value: |p| Some(p.static_stiffness_n_per_m),
        },
        Plausible {
            field: "viscous_stiffness_n_per_m",
            unit: "N/m",
            min: 1e2,
            max: 1e9,
            why: "a cab mount's gas column",
            value: |p| Some(p.viscous_stiffness_n_per_m),
        },
        Plausible {
            field: "surge_damping",
            unit: "N (s/m)^beta",
            min: 0.0,
            max: 1e7,
            why: "a surge pipe's loss coefficient",
            value: |p| Some(p.surge_damping),
        },
        Plausible {
            field: "surge_damping_exponent",
            unit: "",
            min: 1.0,
            max: 3.0,
            why: "1 for a laminar loss, 2 for a turbulent one",
            value: |p| Some(p.surge_damping_exponent),
        },
        Plausible {
            field: "orifice_damping_n_s2_per_m2",
            unit: "N s^2/m^2",
            min: 0.0,
            max: 1e7,
            why: "a cab mount's hydraulic orifice",
            value: |p| Some(p.orifice_damping_n_s2_per_m2),
        },
    ];
}

impl HydroPneumatic {
    /// The force law, N, and the surge-pipe state derivatives.
    #[inline]
    pub fn force(&self, k: &Kinematics, states: &[f64], rates: &mut [f64]) -> f64 {
        let (v, v_dot) = (states[0], states[1]);
        let delta = k.delta();
        let dd = k.delta_dot();
        let viscous = self.viscous_stiffness_n_per_m * (delta - v);
        let loss = if self.surge_damping_exponent == 2.0 {
            self.surge_damping * v_dot.abs() * v_dot
        } else {
            self.surge_damping * v_dot.abs().powf(self.surge_damping_exponent) * v_dot.signum()
        };
        rates[0] = v_dot;
        rates[1] = (viscous - loss) / self.surge_mass_kg;
        self.static_stiffness_n_per_m * delta + viscous + self.orifice_damping_n_s2_per_m2 * dd.abs() * dd
    }

    /// d(loss)/d(v_dot) of the surge-pipe loss `c_beta*|v'|^beta*sign(v')`,
    /// N s/m: `beta*c_beta*|v'|^(beta-1)`; at v' = 0 this is 0 for beta > 1,
    /// `c_beta` for beta = 1 and unbounded for beta < 1, where 0 is used.
    pub fn surge_loss_derivative(&self, v_dot: f64) -> f64 {
        let beta = self.surge_damping_exponent;
        if beta == 2.0 {
            2.0 * self.surge_damping * v_dot.abs()
        } else if v_dot == 0.0 && beta < 1.0 {
            0.0
        } else {
            beta * self.surge_damping * v_dot.abs().powf(beta - 1.0)
        }
    }

    /// Partial derivatives of the force and of the surge-pipe rates
    /// `(v', v_dot')` (see [`super::ElementJacobian`]); with
    /// [`super::Linearisation::Statistical`] both the orifice and the
    /// surge-pipe loss use their Gaussian equivalent damping at the given
    /// velocity r.m.s. ([`super::Linearisation::Gaussian`] likewise, with the
    /// r.m.s. of the compression rate across the mount standing in for the
    /// surge-column velocity, which a run does not record).
    pub fn jacobian(
        &self,
        k: &Kinematics,
        states: &[f64],
        lin: super::Linearisation,
    ) -> super::ElementJacobian {
        let (ke, kv, m) = (self.static_stiffness_n_per_m, self.viscous_stiffness_n_per_m, self.surge_mass_kg);
        let (cd, loss_d) = match lin.velocity_rms_m_per_s() {
            None => (
                2.0 * self.orifice_damping_n_s2_per_m2 * k.delta_dot().abs(),
                self.surge_loss_derivative(states[1]),
            ),
            Some(s) => (
                super::gaussian_equivalent_damping(self.orifice_damping_n_s2_per_m2, 2.0, s),
                super::gaussian_equivalent_damping(self.surge_damping, self.surge_damping_exponent, s),
            ),
        };
        super::ElementJacobian {
            force_kin: [-(ke + kv), -cd, ke + kv, cd],
            force_states: [-kv, 0.0],
            rates_kin: [[0.0; 4], [-kv / m, 0.0, kv / m, 0.0]],
            rates_states: [[0.0, 1.0], [-kv / m, -loss_d / m]],
        }
    }

    /// Parameter check.
    pub fn validate(&self) -> Result<(), String> {
        super::positive("surge_mass_kg", self.surge_mass_kg)?;
        super::non_negative("static_stiffness_n_per_m", self.static_stiffness_n_per_m)?;
        super::positive("viscous_stiffness_n_per_m", self.viscous_stiffness_n_per_m)?;
        super::non_negative("surge_damping", self.surge_damping)?;
        super::positive("surge_damping_exponent", self.surge_damping_exponent)?;
        super::non_negative("orifice_damping_n_s2_per_m2", self.orifice_damping_n_s2_per_m2)
    }
}

impl super::ForceLaw for HydroPneumatic {
    const KIND: &'static str = "hydro_pneumatic";
    const RANGES: &'static [Plausible<Self>] = HydroPneumatic::PLAUSIBLE;
    const STATE_NAMES: &'static [(&'static str, &'static str)] = STATE_NAMES;
    fn motion(&self) -> super::Motion {
        super::Motion::Translational
    }
    fn validate(&self) -> Result<(), String> {
        HydroPneumatic::validate(self)
    }
    #[inline(always)]
    fn force(&self, k: &Kinematics, states: &[f64], rates: &mut [f64]) -> f64 {
        HydroPneumatic::force(self, k, states, rates)
    }
    fn jacobian_with(
        &self,
        k: &Kinematics,
        states: &[f64],
        lin: super::Linearisation,
    ) -> super::ElementJacobian {
        self.jacobian(k, states, lin)
    }
    fn initial_states(&self, k: &Kinematics, states: &mut [f64]) {
        // At rest the air column sits at the mount's compression.
        states[0] = k.delta();
        states[1] = 0.0;
    }
    fn is_unilateral_contact(&self) -> bool {
        false
    }
    fn is_linear(&self) -> bool {
        false
    }
    fn level_dependence(&self) -> super::LevelDependence {
        super::LevelDependence {
            velocity: self.orifice_damping_n_s2_per_m2 > 0.0 || self.surge_damping > 0.0,
            contact: false,
        }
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

    fn front_hpi() -> HydroPneumatic {
        HydroPneumatic {
            surge_mass_kg: 98.0,
            static_stiffness_n_per_m: 9.1e5,
            viscous_stiffness_n_per_m: 15.3e5,
            surge_damping: 12.4e3,
            surge_damping_exponent: 2.0,
            orifice_damping_n_s2_per_m2: 20e3,
        }
    }

    #[test]
    fn force_and_surge_equation_match_hand_values() {
        let e = front_hpi();
        // delta = 0.01, delta_dot = 0.2; v = 0.008, v_dot = -0.5
        let k = Kinematics { w_upper: 0.0, w_upper_dot: 0.0, w_lower: 0.01, w_lower_dot: 0.2 };
        let mut r = [0.0; 2];
        let f = e.force(&k, &[0.008, -0.5], &mut r);
        // 9100 + 1.53e6*0.002 + 20e3*0.04 = 9100 + 3060 + 800
        assert!((f - 12960.0).abs() < 1e-9, "{f}");
        assert_eq!(r[0], -0.5);
        // (3060 - 12.4e3*(-0.25)) / 98 = (3060 + 3100)/98
        assert!((r[1] - 6160.0 / 98.0).abs() < 1e-12);
        // A general exponent reduces to the same value at beta = 2.
        let g = HydroPneumatic { surge_damping_exponent: 2.0 + 1e-15, ..e };
        let mut r2 = [0.0; 2];
        g.force(&k, &[0.008, -0.5], &mut r2);
        assert!((r2[1] - r[1]).abs() < 1e-9);
    }

    #[test]
    fn at_rest_surge_column_follows_the_bag() {
        let e = front_hpi();
        let k = Kinematics { w_upper: -0.02, w_upper_dot: 0.0, w_lower: 0.0, w_lower_dot: 0.0 };
        let mut r = [1.0; 2];
        let f = e.force(&k, &[0.02, 0.0], &mut r);
        assert_eq!(r, [0.0, 0.0]);
        assert!((f - 9.1e5 * 0.02).abs() < 1e-9);
    }
}
