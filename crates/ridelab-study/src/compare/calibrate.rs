//! Calibration of the terrain roughness scale to a measured baseline value.
//!
//! Engineers tune a model to one measurement, then predict the
//! alternatives. The metric m (e.g. the baseline's weighted seat r.m.s.) as
//! a function of the roughness scale s is close to `m^2 = A*s^2 + B`: the
//! terrain's share grows with s^2 in a (near-)linear model, the drum's share
//! B does not depend on s. The root of `m(s) = target` is therefore found by
//! the secant method on `u = s^2` against `m^2`, starting from s = 0 and
//! s = 1; each iterate is one run. It stops when `|m/target - 1| < rel_tol`.

/// One evaluation of the metric.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Iterate {
    /// Roughness scale, dimensionless.
    pub scale: f64,
    /// Metric value, in the metric's unit.
    pub value: f64,
}

/// Result of a calibration.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Calibration {
    /// Calibrated roughness scale, dimensionless.
    pub scale: f64,
    /// Target value.
    pub target: f64,
    /// Metric at the calibrated scale.
    pub value: f64,
    /// value - target.
    pub residual: f64,
    /// 100*(value - target)/target, percent.
    pub relative_residual_percent: f64,
    /// Every evaluation, in order.
    pub iterates: Vec<Iterate>,
}

/// Why a calibration failed.
#[derive(Debug, thiserror::Error)]
pub enum CalibrationError {
    /// The target is below what the baseline gives on perfectly smooth ground.
    #[error("target {target} is unreachable: with zero roughness the baseline already gives {floor}")]
    Unreachable {
        /// Target.
        target: f64,
        /// Value at s = 0.
        floor: f64,
    },
    /// No convergence.
    #[error("roughness-scale calibration did not converge in {0} runs")]
    NotConverged(usize),
    /// The target is not positive and finite.
    #[error("calibration target must be finite and > 0, got {0}")]
    BadTarget(f64),
    /// A run failed.
    #[error("calibration run at roughness scale {scale}: {message}")]
    Run {
        /// Scale of the failed run.
        scale: f64,
        /// The run's error.
        message: String,
    },
}

/// Finds the roughness scale s >= 0 with `metric(s) = target`.
pub fn calibrate_scale(
    target: f64,
    rel_tol: f64,
    max_runs: usize,
    mut metric: impl FnMut(f64) -> Result<f64, String>,
) -> Result<Calibration, CalibrationError> {
    if !(target.is_finite() && target > 0.0) {
        return Err(CalibrationError::BadTarget(target));
    }
    let mut iterates = Vec::new();
    let mut eval = |s: f64, it: &mut Vec<Iterate>| -> Result<f64, CalibrationError> {
        let v = metric(s).map_err(|message| CalibrationError::Run { scale: s, message })?;
        it.push(Iterate { scale: s, value: v });
        Ok(v)
    };
    let m0 = eval(0.0, &mut iterates)?;
    if m0 >= target {
        return Err(CalibrationError::Unreachable { target, floor: m0 });
    }
    let (mut u_a, mut g_a) = (0.0, m0 * m0);
    let mut u_b = 1.0;
    let mut g_b = eval(1.0, &mut iterates)?.powi(2);
    let t2 = target * target;
    let done = |v: f64| (v / target - 1.0).abs() < rel_tol;
    if done(g_b.sqrt()) {
        return Ok(finish(1.0, g_b.sqrt(), target, iterates));
    }
    while iterates.len() < max_runs {
        let slope = (g_b - g_a) / (u_b - u_a);
        if !(slope.is_finite() && slope > 0.0) {
            break;
        }
        let u = (u_b + (t2 - g_b) / slope).max(0.0);
        let s = u.sqrt();
        let v = eval(s, &mut iterates)?;
        if done(v) {
            return Ok(finish(s, v, target, iterates));
        }
        (u_a, g_a) = (u_b, g_b);
        (u_b, g_b) = (u, v * v);
    }
    Err(CalibrationError::NotConverged(iterates.len()))
}

fn finish(scale: f64, value: f64, target: f64, iterates: Vec<Iterate>) -> Calibration {
    Calibration {
        scale,
        target,
        value,
        residual: value - target,
        relative_residual_percent: 100.0 * (value - target) / target,
        iterates,
    }
}

/// The statistic a calibration matches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Metric {
    /// Unweighted r.m.s.
    Rms,
    /// Weighted r.m.s. (ISO 2631-1).
    WeightedRms,
    /// Vibration dose value.
    Vdv,
    /// Maximum transient vibration value.
    Mtvv,
}

impl Metric {
    /// The key in files and options.
    pub fn key(self) -> &'static str {
        match self {
            Metric::Rms => "rms",
            Metric::WeightedRms => "weighted_rms",
            Metric::Vdv => "vdv",
            Metric::Mtvv => "mtvv",
        }
    }
}

/// What to calibrate to: `RESPONSE.METRIC=VALUE` (`--calibrate`), the
/// value in the response's unit.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CalibrationTarget {
    /// Response name.
    pub response: String,
    /// Statistic.
    pub metric: Metric,
    /// Target value, in the response's unit (finite, > 0).
    pub value: f64,
}

impl std::str::FromStr for CalibrationTarget {
    type Err = String;

    /// Parses `RESPONSE.METRIC=VALUE`, e.g. `seat_heave.weighted_rms=0.65`.
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || "expected RESPONSE.METRIC=VALUE, e.g. seat_heave.weighted_rms=0.65".to_string();
        let (lhs, rhs) = s.split_once('=').ok_or_else(bad)?;
        let (response, metric) = lhs.trim().split_once('.').ok_or_else(bad)?;
        let value: f64 = rhs.trim().parse().map_err(|_| bad())?;
        let metric = [Metric::Rms, Metric::WeightedRms, Metric::Vdv, Metric::Mtvv]
            .into_iter()
            .find(|m| m.key() == metric)
            .ok_or_else(|| format!("unknown metric `{metric}`; use rms, weighted_rms, vdv or mtvv"))?;
        if !(value.is_finite() && value > 0.0) {
            return Err(format!("the target must be a finite number > 0, got {value}"));
        }
        Ok(Self { response: response.to_string(), metric, value })
    }
}

impl CalibrationTarget {
    /// The target's statistic in a finished run.
    pub fn metric_of(&self, run: &crate::compare::MountRun) -> Result<f64, String> {
        let r =
            run.responses.get(&self.response).ok_or_else(|| format!("no response `{}`", self.response))?;
        let v = match self.metric {
            Metric::Rms => Some(r.summary.rms),
            Metric::WeightedRms => r.weighted_rms,
            Metric::Vdv => r.vdv,
            Metric::Mtvv => r.mtvv,
        };
        v.ok_or_else(|| format!("response `{}` has no weighting, so no {}", self.response, self.metric.key()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn targets_parse_and_bad_ones_say_why() {
        let t: CalibrationTarget = "seat_heave.weighted_rms=0.65".parse().unwrap();
        assert_eq!((t.response.as_str(), t.metric, t.value), ("seat_heave", Metric::WeightedRms, 0.65));
        assert!("foo".parse::<CalibrationTarget>().unwrap_err().contains("expected RESPONSE.METRIC=VALUE"));
        assert!("a.peak=1".parse::<CalibrationTarget>().unwrap_err().contains("unknown metric `peak`"));
        assert!("a.rms=-1".parse::<CalibrationTarget>().unwrap_err().contains("finite number > 0"));
    }

    #[test]
    fn exact_model_converges_in_one_secant_step() {
        // m = sqrt(4 s^2 + 0.09): target 0.65 -> s^2 = (0.4225 - 0.09)/4
        let c = calibrate_scale(0.65, 1e-6, 10, |s| Ok((4.0 * s * s + 0.09f64).sqrt())).unwrap();
        assert!((c.scale - ((0.4225f64 - 0.09) / 4.0).sqrt()).abs() < 1e-12);
        assert_eq!(c.iterates.len(), 3);
    }

    #[test]
    fn nonlinear_metric_converges_within_tolerance() {
        let f = |s: f64| Ok(0.2 + 0.5 * s.powf(1.3) + 0.05 * (3.0 * s).sin().abs());
        let c = calibrate_scale(0.9, 1e-5, 20, f).unwrap();
        assert!(c.relative_residual_percent.abs() < 1e-3, "{c:?}");
        assert!((f(c.scale).unwrap() - 0.9).abs() < 1e-5);
    }

    #[test]
    fn unreachable_target_is_reported() {
        let e = calibrate_scale(0.1, 1e-4, 10, |s| Ok(0.3 + s)).unwrap_err();
        assert!(matches!(e, CalibrationError::Unreachable { .. }), "{e}");
    }
}
