//! Suspension seat: spring, asymmetric viscous damper, smoothed Coulomb
//! friction and two end stops.
//!
//! The law is the lumped vertical suspension between seat pan and floor
//! of the suspension-seat literature (spring, damper, friction and end-stop
//! buffers in parallel, as in X. Wu and M. J. Griffin's studies of end-stop
//! impacts in suspension seats, J. Sound Vib., 1997), written here as the
//! sum
//!
//! `F = F_k(delta) + c(delta_dot)*delta_dot + F_c*tanh(delta_dot/v_s) + F_stop`
//!
//! with the compression `delta = w_L - w_U` (m, positive when the seat pan
//! approaches the floor) and F positive in compression:
//!
//! - **Spring** `F_k`: linear, `k*delta`, or a table of (compression m,
//!   force N) points, interpolated linearly and extended with the end
//!   segments' slopes.
//! - **Damper**: `c = c_c` in compression (`delta_dot > 0`), `c_r` in
//!   rebound (`delta_dot < 0`).
//! - **Friction**: Coulomb friction `F_c*sign(delta_dot)` smoothed by
//!   `tanh(delta_dot/v_s)`: within `|delta_dot| < v_s` the friction acts as
//!   a viscous damper of `F_c/v_s`; beyond `3 v_s` it is within 1 % of
//!   `F_c`. The smoothing scale `v_s` (m/s) must be given with the friction;
//!   the results converge as it shrinks (`tests/suspension_seat.rs`).
//! - **End stops**: the ride position `delta_r` is the compression at rest
//!   under the occupant (see [`SuspensionSeat::ride_compression_m`]). Its
//!   stroke position `r = delta - delta_r` may range over
//!   `-a_e <= r <= a_c` freely, with the free travels `a_c = stroke/2 + h`
//!   in compression and `a_e = stroke/2 - h` in extension set by the height
//!   adjustment `h` (positive raises the seat in its stroke). Beyond them a
//!   stop acts as a one-sided spring with damping, `k_e*p + c_e*p_dot` on
//!   the penetration p, and never pulls (`max(0, ...)`, so the stop's
//!   damping does not hold the seat at separation).
//!
//! Where the law is not differentiable its [`ElementJacobian`] uses, at
//! `delta_dot = 0`, the mean `(c_c + c_r)/2` of the two damping
//! coefficients, and the open stop (no stop stiffness) at the stop's edge.

use super::{ElementJacobian, Kinematics, Linearisation};
use crate::plausible::Plausible;

/// Suspension-seat parameters (`kind = "suspension_seat"`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuspensionSeat {
    /// Linear spring stiffness k, N/m (>= 0): `F_k = k*delta`. Give either
    /// this or [`SuspensionSeat::spring_table`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiffness_n_per_m: Option<f64>,
    /// Spring force table: `[compression m, force N]` points, compression
    /// strictly increasing, at least two points; linear between them and
    /// extended with the first and last segments' slopes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spring_table: Option<Vec<[f64; 2]>>,
    /// Viscous damping in compression c_c (`delta_dot > 0`), N s/m (>= 0).
    pub compression_damping_n_s_per_m: f64,
    /// Viscous damping in rebound c_r (`delta_dot < 0`), N s/m (>= 0).
    pub rebound_damping_n_s_per_m: f64,
    /// Coulomb friction force F_c, N (>= 0; default 0).
    #[serde(default)]
    pub friction_n: f64,
    /// Friction smoothing velocity v_s of `F_c*tanh(delta_dot/v_s)`, m/s
    /// (> 0; required when `friction_n > 0`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction_smoothing_m_per_s: Option<f64>,
    /// Suspension stroke between the two end stops, m (> 0).
    pub stroke_m: f64,
    /// Height adjustment h: the ride position's offset from mid-stroke, m,
    /// positive up (more free travel in compression); `|h| < stroke/2`
    /// (default 0: mid-ride, the position seat tests adjust to).
    #[serde(default)]
    pub height_adjustment_m: f64,
    /// End-stop stiffness k_e, N/m (> 0).
    pub stop_stiffness_n_per_m: f64,
    /// End-stop damping c_e, N s/m (>= 0; default 0).
    #[serde(default)]
    pub stop_damping_n_s_per_m: f64,
    /// Compression at the ride position `delta_r`, m. Normally left out:
    /// the seat is then weight-adjusted, its ride position being its
    /// static compression under the occupant, found when the vehicle is
    /// compiled ([`crate::Assembly::new`], at rest on level ground, loads
    /// off). Given, it fixes the stroke in the vehicle's coordinates (a seat
    /// without weight adjustment). Until it is known the stops are open.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ride_compression_m: Option<f64>,
}

/// The plausible range of each parameter ([`crate::plausible`]: outside
/// it a run warns, naming the field, its value, the range and why).
impl SuspensionSeat {
    /// The ranges, one per physical parameter.
    pub const PLAUSIBLE: &'static [Plausible<SuspensionSeat>] = &[
        Plausible {
            field: "stiffness_n_per_m",
            unit: "N/m",
            min: 0.0,
            max: 1e6,
            why: "a seat suspension's spring, about 5e3 to 5e4 N/m",
            value: |p| p.stiffness_n_per_m,
        },
        Plausible {
            field: "compression_damping_n_s_per_m",
            unit: "N s/m",
            min: 0.0,
            max: 1e5,
            why: "a seat damper in compression",
            value: |p| Some(p.compression_damping_n_s_per_m),
        },
        Plausible {
            field: "rebound_damping_n_s_per_m",
            unit: "N s/m",
            min: 0.0,
            max: 1e5,
            why: "a seat damper in rebound",
            value: |p| Some(p.rebound_damping_n_s_per_m),
        },
        Plausible {
            field: "friction_n",
            unit: "N",
            min: 0.0,
            max: 2000.0,
            why: "a seat's Coulomb friction, tens to a few hundred N",
            value: |p| Some(p.friction_n),
        },
        Plausible {
            field: "friction_smoothing_m_per_s",
            unit: "m/s",
            min: 1e-5,
            max: 1.0,
            why: "a smoothing velocity well below the seat's velocities",
            value: |p| p.friction_smoothing_m_per_s,
        },
        Plausible {
            field: "stroke_m",
            unit: "m",
            min: 0.01,
            max: 0.5,
            why: "a seat suspension's stroke, about 0.05 to 0.15 m",
            value: |p| Some(p.stroke_m),
        },
        Plausible {
            field: "stop_stiffness_n_per_m",
            unit: "N/m",
            min: 1e3,
            max: 1e9,
            why: "a rubber end stop",
            value: |p| Some(p.stop_stiffness_n_per_m),
        },
        Plausible {
            field: "stop_damping_n_s_per_m",
            unit: "N s/m",
            min: 0.0,
            max: 1e6,
            why: "a rubber end stop's damping",
            value: |p| Some(p.stop_damping_n_s_per_m),
        },
    ];
}

/// Which end stop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EndStop {
    /// The bump stop: the seat at the bottom of its stroke.
    Compression,
    /// The top (rebound) stop: the seat at the top of its stroke.
    Extension,
}

impl SuspensionSeat {
    /// Free travel in compression `a_c = stroke/2 + h`, m.
    pub fn compression_travel_m(&self) -> f64 {
        0.5 * self.stroke_m + self.height_adjustment_m
    }

    /// Free travel in extension `a_e = stroke/2 - h`, m.
    pub fn extension_travel_m(&self) -> f64 {
        0.5 * self.stroke_m - self.height_adjustment_m
    }

    /// Stroke position `r = delta - delta_r` (m, positive toward the bump
    /// stop); None while the ride position is not known.
    pub fn stroke_position_m(&self, delta: f64) -> Option<f64> {
        self.ride_compression_m.map(|d| delta - d)
    }

    /// Spring force `F_k(delta)` (N) and its slope (N/m).
    pub fn spring(&self, delta: f64) -> (f64, f64) {
        if let Some(k) = self.stiffness_n_per_m {
            return (k * delta, k);
        }
        let t = self.spring_table.as_deref().unwrap_or(&[]);
        if t.len() < 2 {
            return (0.0, 0.0);
        }
        // The segment that holds delta (the end segments extend outward).
        let i = t.partition_point(|p| p[0] <= delta).clamp(1, t.len() - 1);
        let ([x0, f0], [x1, f1]) = (t[i - 1], t[i]);
        let slope = (f1 - f0) / (x1 - x0);
        (f0 + slope * (delta - x0), slope)
    }

    /// Damping coefficient at `delta_dot` (N s/m): `c_c` in compression,
    /// `c_r` in rebound, their mean at rest.
    fn damping_at(&self, delta_dot: f64) -> f64 {
        if delta_dot > 0.0 {
            self.compression_damping_n_s_per_m
        } else if delta_dot < 0.0 {
            self.rebound_damping_n_s_per_m
        } else {
            0.5 * (self.compression_damping_n_s_per_m + self.rebound_damping_n_s_per_m)
        }
    }

    /// Smoothed friction force (N) and its slope dF/d(delta_dot) (N s/m).
    fn friction(&self, delta_dot: f64) -> (f64, f64) {
        match self.friction_smoothing_m_per_s {
            Some(vs) if self.friction_n > 0.0 => {
                let t = (delta_dot / vs).tanh();
                (self.friction_n * t, self.friction_n / vs * (1.0 - t * t))
            }
            _ => (0.0, 0.0),
        }
    }

    /// The stop in contact at (`delta`, `delta_dot`), if any, with its force
    /// (N, positive in compression: negative for the extension stop), its
    /// stiffness and its damping contribution (dF/d(delta), dF/d(delta_dot)).
    pub fn stop(&self, delta: f64, delta_dot: f64) -> Option<(EndStop, f64, f64, f64)> {
        let r = self.stroke_position_m(delta)?;
        let (ke, ce) = (self.stop_stiffness_n_per_m, self.stop_damping_n_s_per_m);
        let pc = r - self.compression_travel_m();
        if pc > 0.0 {
            let f = ke * pc + ce * delta_dot;
            return (f > 0.0).then_some((EndStop::Compression, f, ke, ce));
        }
        let pe = -self.extension_travel_m() - r;
        if pe > 0.0 {
            let f = ke * pe - ce * delta_dot;
            return (f > 0.0).then_some((EndStop::Extension, -f, ke, ce));
        }
        None
    }

    /// The force law, N.
    #[inline]
    pub fn force(&self, k: &Kinematics) -> f64 {
        let (d, dd) = (k.delta(), k.delta_dot());
        let stop = self.stop(d, dd).map_or(0.0, |s| s.1);
        self.spring(d).0 + self.damping_at(dd) * dd + self.friction(dd).0 + stop
    }

    /// Partial derivatives: the spring's slope, the damping coefficient of
    /// the velocity's sign (the mean at rest), the smoothed friction's slope
    /// `F_c/v_s*sech^2(delta_dot/v_s)` and, in contact, the stop's `k_e` and
    /// `c_e`. With a statistical linearisation at a velocity r.m.s. sigma > 0
    /// the damper takes the mean `(c_c + c_r)/2` and the friction its
    /// Gaussian equivalent `E[dF/dv] ~= F_c*sqrt(2/pi)/sigma` (the Coulomb
    /// limit, capped at the tangent at rest `F_c/v_s`).
    pub fn jacobian(&self, k: &Kinematics, lin: Linearisation) -> ElementJacobian {
        let (d, dd) = (k.delta(), k.delta_dot());
        let (_, mut kd) = self.spring(d);
        let (mut c, friction) = match lin.velocity_rms_m_per_s().filter(|&s| s > 0.0) {
            None => (self.damping_at(dd), self.friction(dd).1),
            Some(sigma) => {
                let cap = self.friction(0.0).1;
                let coulomb = self.friction_n * (2.0 / std::f64::consts::PI).sqrt() / sigma;
                (self.damping_at(0.0), coulomb.min(cap))
            }
        };
        c += friction;
        if let Some((_, _, ke, ce)) = self.stop(d, dd) {
            kd += ke;
            c += ce;
        }
        ElementJacobian::spring_damper(kd, c)
    }

    /// Parameter check; the message names the offending key.
    pub fn validate(&self) -> Result<(), String> {
        match (&self.stiffness_n_per_m, &self.spring_table) {
            (Some(k), None) => super::non_negative("stiffness_n_per_m", *k)?,
            (None, Some(t)) => validate_table(t)?,
            (Some(_), Some(_)) => {
                return Err("give either `stiffness_n_per_m` or `spring_table`, not both".into())
            }
            (None, None) => return Err("a spring is needed: `stiffness_n_per_m` or `spring_table`".into()),
        }
        super::non_negative("compression_damping_n_s_per_m", self.compression_damping_n_s_per_m)?;
        super::non_negative("rebound_damping_n_s_per_m", self.rebound_damping_n_s_per_m)?;
        super::non_negative("friction_n", self.friction_n)?;
        match self.friction_smoothing_m_per_s {
            Some(v) => super::positive("friction_smoothing_m_per_s", v)?,
            None if self.friction_n > 0.0 => {
                return Err(format!(
                    "`friction_n` = {} N needs a smoothing scale `friction_smoothing_m_per_s` (m/s, > 0; \
                     e.g. 0.01): Coulomb friction is smoothed as F_c*tanh(delta_dot/v_s)",
                    self.friction_n
                ))
            }
            None => {}
        }
        super::positive("stroke_m", self.stroke_m)?;
        let h = self.height_adjustment_m;
        if !h.is_finite() || h.abs() >= 0.5 * self.stroke_m {
            return Err(format!(
                "`height_adjustment_m` = {h} m puts an end stop at or past the ride position: \
                 |h| must be below stroke/2 = {} m",
                0.5 * self.stroke_m
            ));
        }
        super::positive("stop_stiffness_n_per_m", self.stop_stiffness_n_per_m)?;
        super::non_negative("stop_damping_n_s_per_m", self.stop_damping_n_s_per_m)?;
        if let Some(d) = self.ride_compression_m {
            if !d.is_finite() {
                return Err(format!("`ride_compression_m` must be finite, got {d}"));
            }
        }
        Ok(())
    }
}

/// A spring table: at least two finite points, compression strictly increasing.
fn validate_table(t: &[[f64; 2]]) -> Result<(), String> {
    if t.len() < 2 {
        return Err(format!(
            "`spring_table` needs at least two [compression m, force N] points, got {}",
            t.len()
        ));
    }
    for (i, p) in t.iter().enumerate() {
        if !p[0].is_finite() || !p[1].is_finite() {
            return Err(format!("`spring_table` point {i} is not finite: {p:?}"));
        }
        if i > 0 && !(p[0] > t[i - 1][0]) {
            return Err(format!(
                "`spring_table` compressions must increase strictly: point {i} ({} m) follows {} m",
                p[0],
                t[i - 1][0]
            ));
        }
    }
    Ok(())
}

impl super::ForceLaw for SuspensionSeat {
    const KIND: &'static str = "suspension_seat";
    const RANGES: &'static [Plausible<Self>] = SuspensionSeat::PLAUSIBLE;
    const STATE_NAMES: &'static [(&'static str, &'static str)] = &[];
    fn motion(&self) -> super::Motion {
        super::Motion::Translational
    }
    fn validate(&self) -> Result<(), String> {
        SuspensionSeat::validate(self)
    }
    #[inline(always)]
    fn force(&self, k: &Kinematics, _states: &[f64], _rates: &mut [f64]) -> f64 {
        SuspensionSeat::force(self, k)
    }
    fn jacobian_with(&self, k: &Kinematics, _states: &[f64], lin: Linearisation) -> ElementJacobian {
        SuspensionSeat::jacobian(self, k, lin)
    }
    fn initial_states(&self, _k: &Kinematics, _states: &mut [f64]) {}
    fn is_unilateral_contact(&self) -> bool {
        false
    }
    fn is_linear(&self) -> bool {
        false
    }
    fn level_dependence(&self) -> super::LevelDependence {
        super::LevelDependence { velocity: self.friction_n > 0.0, contact: false }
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

    fn seat() -> SuspensionSeat {
        SuspensionSeat {
            stiffness_n_per_m: Some(12_000.0),
            spring_table: None,
            compression_damping_n_s_per_m: 300.0,
            rebound_damping_n_s_per_m: 600.0,
            friction_n: 40.0,
            friction_smoothing_m_per_s: Some(0.01),
            stroke_m: 0.1,
            height_adjustment_m: 0.01,
            stop_stiffness_n_per_m: 2.0e5,
            stop_damping_n_s_per_m: 500.0,
            ride_compression_m: Some(0.07),
        }
    }

    fn kin(delta: f64, delta_dot: f64) -> Kinematics {
        Kinematics { w_upper: -delta, w_upper_dot: -delta_dot, w_lower: 0.0, w_lower_dot: 0.0 }
    }

    #[test]
    fn force_matches_hand_values_in_each_region() {
        let s = seat();
        // Free travel: a_c = 0.06, a_e = 0.04 about delta_r = 0.07.
        let f = s.force(&kin(0.08, 0.2));
        let hand = 12_000.0 * 0.08 + 300.0 * 0.2 + 40.0 * (20.0f64).tanh();
        assert!((f - hand).abs() < 1e-9, "{f} {hand}");
        let f = s.force(&kin(0.08, -0.005));
        let hand = 12_000.0 * 0.08 - 600.0 * 0.005 + 40.0 * (-0.5f64).tanh();
        assert!((f - hand).abs() < 1e-9);
        // Bump stop: r = 0.07 > 0.06, penetration 0.01.
        let f = s.force(&kin(0.14, 0.1));
        let hand = 12_000.0 * 0.14 + 300.0 * 0.1 + 40.0 * (10.0f64).tanh() + 2.0e5 * 0.01 + 500.0 * 0.1;
        assert!((f - hand).abs() < 1e-9);
        // Top stop: r = -0.05 < -0.04, penetration 0.01, moving up (delta_dot < 0).
        let f = s.force(&kin(0.02, -0.1));
        let hand = 12_000.0 * 0.02 - 600.0 * 0.1 - 40.0 * (10.0f64).tanh() - (2.0e5 * 0.01 + 500.0 * 0.1);
        assert!((f - hand).abs() < 1e-9);
        // Leaving the bump stop fast: the stop's damping would pull; it does not.
        let (_, fs, _, _) = s.stop(0.1301, -1.0).unwrap_or((EndStop::Compression, 0.0, 0.0, 0.0));
        assert_eq!(fs, 0.0);
        assert!(s.stop(0.1301, -1.0).is_none());
    }

    #[test]
    fn stops_are_open_until_the_ride_position_is_known() {
        let s = SuspensionSeat { ride_compression_m: None, ..seat() };
        assert!(s.stop(10.0, 0.0).is_none());
        assert!(s.stop(-10.0, 0.0).is_none());
    }

    #[test]
    fn table_spring_interpolates_and_extends() {
        let s = SuspensionSeat {
            stiffness_n_per_m: None,
            spring_table: Some(vec![[0.0, 0.0], [0.05, 500.0], [0.1, 1500.0]]),
            ..seat()
        };
        for (d, f, k) in [
            (0.025, 250.0, 10_000.0),
            (0.075, 1000.0, 20_000.0),
            (0.2, 3500.0, 20_000.0),
            (-0.01, -100.0, 10_000.0),
        ] {
            let (fs, ks) = s.spring(d);
            assert!((fs - f).abs() < 1e-9 && (ks - k).abs() < 1e-6, "{d}: {fs} {ks}");
        }
        assert!(s.validate().is_ok());
    }

    #[test]
    fn jacobian_matches_central_differences_away_from_kinks() {
        let s = seat();
        for &(d, dd) in &[(0.08, 0.003), (0.14, 0.1), (0.02, -0.1), (0.09, -0.02)] {
            let j = s.jacobian(&kin(d, dd), Linearisation::Tangent);
            let h = 1e-7;
            let fd = (s.force(&kin(d + h, dd)) - s.force(&kin(d - h, dd))) / (2.0 * h);
            let fv = (s.force(&kin(d, dd + h)) - s.force(&kin(d, dd - h))) / (2.0 * h);
            assert!(
                (j.force_kin[2] - fd).abs() < 1e-4 * fd.abs().max(1.0),
                "{d} {dd}: {} {fd}",
                j.force_kin[2]
            );
            assert!(
                (j.force_kin[3] - fv).abs() < 1e-4 * fv.abs().max(1.0),
                "{d} {dd}: {} {fv}",
                j.force_kin[3]
            );
            assert_eq!(j.force_kin[0], -j.force_kin[2]);
        }
    }

    #[test]
    fn bad_parameters_name_their_key() {
        let cases: Vec<(SuspensionSeat, &str)> = vec![
            (SuspensionSeat { stroke_m: -0.1, ..seat() }, "stroke_m"),
            (SuspensionSeat { height_adjustment_m: 0.05, ..seat() }, "height_adjustment_m"),
            (SuspensionSeat { friction_smoothing_m_per_s: None, ..seat() }, "friction_smoothing_m_per_s"),
            (
                SuspensionSeat { friction_smoothing_m_per_s: Some(0.0), ..seat() },
                "friction_smoothing_m_per_s",
            ),
            (SuspensionSeat { stiffness_n_per_m: None, ..seat() }, "spring"),
            (
                SuspensionSeat {
                    spring_table: Some(vec![[0.0, 0.0], [0.0, 1.0]]),
                    stiffness_n_per_m: None,
                    ..seat()
                },
                "increase",
            ),
            (SuspensionSeat { stop_stiffness_n_per_m: 0.0, ..seat() }, "stop_stiffness_n_per_m"),
            (SuspensionSeat { rebound_damping_n_s_per_m: f64::NAN, ..seat() }, "rebound_damping_n_s_per_m"),
        ];
        for (s, key) in cases {
            let e = s.validate().unwrap_err();
            assert!(e.contains(key), "{e}");
        }
        // Without friction no smoothing scale is needed.
        assert!(SuspensionSeat { friction_n: 0.0, friction_smoothing_m_per_s: None, ..seat() }
            .validate()
            .is_ok());
    }
}
