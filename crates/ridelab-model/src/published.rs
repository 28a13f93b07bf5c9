//! Values a publication reports for a vehicle (`[published]` in a vehicle
//! file), which `ridelab compare` sets beside its own numbers. A vehicle
//! without them is compared on its own: no published columns, no gaps.
//!
//! TOML (units as the responses' own: m/s^2 for a heave acceleration,
//! rad/s^2 for an angular one; frequencies in Hz; reductions in percent):
//!
//! ```toml
//! [published]
//! source = "Author, Journal (2020), Table 5"
//! calibrate_to = { mount = "tri", response = "seat_heave" }
//!
//! [published.weighted_rms.tri]
//! seat_heave = 0.65
//!
//! [published.resonances_hz]
//! tri = [1.69, 1.89]
//!
//! [[published.reduction]]
//! mount = "hpi"
//! baseline = "tri"
//! statistic = "weighted_rms"
//! percent = { seat_heave = 35.4 }
//! ```

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The `[published]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Published {
    /// The publication the values come from (a citation).
    pub source: String,
    /// Weighted r.m.s. per mount variant and response, in the response's
    /// unit (`[published.weighted_rms.MOUNT]`, `RESPONSE = value`).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub weighted_rms: BTreeMap<String, BTreeMap<String, f64>>,
    /// Resonance frequencies per mount variant, Hz.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub resonances_hz: BTreeMap<String, Vec<f64>>,
    /// How much lower one variant's statistic is than another's, percent.
    #[serde(rename = "reduction", default, skip_serializing_if = "Vec::is_empty")]
    pub reductions: Vec<PublishedReduction>,
    /// The publication's excitation level: `compare` calibrates the
    /// roughness scale by default so that this variant's weighted r.m.s.
    /// of this response equals its published value (the publication tuned
    /// its model to a measurement; `--no-calibrate` turns it off).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub calibrate_to: Option<CalibrateTo>,
}

/// One published reduction: `100 (1 - x_mount / x_baseline)` per response.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PublishedReduction {
    /// The variant that is compared.
    pub mount: String,
    /// The variant it is compared against.
    pub baseline: String,
    /// Which statistic.
    pub statistic: ReductionStatistic,
    /// Response -> percent lower.
    pub percent: BTreeMap<String, f64>,
}

/// The statistic of a [`PublishedReduction`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReductionStatistic {
    /// The weighted r.m.s. (ISO 2631-1).
    WeightedRms,
    /// The largest PSD value below 4 Hz.
    #[serde(rename = "max_psd_below_4hz")]
    MaxPsdBelow4hz,
}

/// The target of the default calibration (see [`Published::calibrate_to`]).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrateTo {
    /// The variant whose value is matched.
    pub mount: String,
    /// The response (its weighted r.m.s. is matched).
    pub response: String,
}

impl Published {
    /// The published weighted r.m.s. of `response` with `mount`, if any.
    pub fn weighted_rms_of(&self, mount: &str, response: &str) -> Option<f64> {
        self.weighted_rms.get(mount)?.get(response).copied()
    }

    /// The calibration target as (mount, response, value), if one is named.
    pub fn calibration_target(&self) -> Option<(&str, &str, f64)> {
        let c = self.calibrate_to.as_ref()?;
        Some((&c.mount, &c.response, self.weighted_rms_of(&c.mount, &c.response)?))
    }

    /// Checks every name against the vehicle's `mounts` and `responses`
    /// and every value; `Err((field, reason))` names the first bad one.
    pub fn validate(&self, mounts: &[String], responses: &[&str]) -> Result<(), (String, String)> {
        let mount = |field: String, m: &str| {
            if mounts.iter().any(|k| k == m) {
                Ok(())
            } else if mounts.is_empty() {
                Err((field, format!("no mount variant `{m}`: the vehicle has no [mounts]")))
            } else {
                Err((field, format!("no mount variant `{m}`; this vehicle has: {}", mounts.join(", "))))
            }
        };
        let response = |field: String, r: &str| {
            if responses.contains(&r) {
                Ok(())
            } else {
                Err((field, format!("no response `{r}`; this vehicle has: {}", responses.join(", "))))
            }
        };
        if self.source.trim().is_empty() {
            return Err(("published.source".into(), "must name the publication".into()));
        }
        for (m, per) in &self.weighted_rms {
            mount(format!("published.weighted_rms.{m}"), m)?;
            for (r, &v) in per {
                let field = format!("published.weighted_rms.{m}.{r}");
                response(field.clone(), r)?;
                if !(v.is_finite() && v > 0.0) {
                    return Err((field, format!("must be finite and > 0, got {v}")));
                }
            }
        }
        for (m, f) in &self.resonances_hz {
            let field = format!("published.resonances_hz.{m}");
            mount(field.clone(), m)?;
            if let Some(x) = f.iter().find(|x| !(x.is_finite() && **x > 0.0)) {
                return Err((field, format!("frequencies must be finite and > 0 Hz, got {x}")));
            }
        }
        for (i, red) in self.reductions.iter().enumerate() {
            let at = format!("published.reduction[{i}]");
            mount(format!("{at}.mount"), &red.mount)?;
            mount(format!("{at}.baseline"), &red.baseline)?;
            for (r, &v) in &red.percent {
                let field = format!("{at}.percent.{r}");
                response(field.clone(), r)?;
                if !v.is_finite() {
                    return Err((field, format!("must be finite, got {v}")));
                }
            }
        }
        if let Some(c) = &self.calibrate_to {
            mount("published.calibrate_to.mount".into(), &c.mount)?;
            response("published.calibrate_to.response".into(), &c.response)?;
            if self.weighted_rms_of(&c.mount, &c.response).is_none() {
                return Err((
                    "published.calibrate_to".into(),
                    format!(
                        "no published weighted_rms of `{}` with `{}` to calibrate to",
                        c.response, c.mount
                    ),
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn example() -> Published {
        toml::from_str(
            r#"
source = "A. Author (2020), Table 5"
calibrate_to = { mount = "soft", response = "seat" }
[weighted_rms.soft]
seat = 0.65
[resonances_hz]
soft = [1.7, 2.1]
[[reduction]]
mount = "stiff"
baseline = "soft"
statistic = "max_psd_below_4hz"
percent = { seat = 38.9 }
"#,
        )
        .unwrap()
    }

    #[test]
    fn reads_and_looks_up_the_values() {
        let p = example();
        assert_eq!(p.weighted_rms_of("soft", "seat"), Some(0.65));
        assert_eq!(p.weighted_rms_of("stiff", "seat"), None);
        assert_eq!(p.calibration_target(), Some(("soft", "seat", 0.65)));
        assert_eq!(p.reductions[0].statistic, ReductionStatistic::MaxPsdBelow4hz);
        let mounts = ["soft".to_string(), "stiff".to_string()];
        assert_eq!(p.validate(&mounts, &["seat"]), Ok(()));
        // Round trip.
        let back: Published = toml::from_str(&toml::to_string(&p).unwrap()).unwrap();
        assert_eq!(back, p);
    }

    #[test]
    fn bad_names_and_values_name_the_field() {
        let p = example();
        let mounts = ["soft".to_string()];
        let (field, reason) = p.validate(&mounts, &["seat"]).unwrap_err();
        assert_eq!(field, "published.reduction[0].mount");
        assert!(reason.contains("no mount variant `stiff`; this vehicle has: soft"), "{reason}");
        let both = ["soft".to_string(), "stiff".to_string()];
        let (field, _) = p.validate(&both, &["cab"]).unwrap_err();
        assert_eq!(field, "published.weighted_rms.soft.seat");
        let mut neg = p.clone();
        neg.weighted_rms.get_mut("soft").unwrap().insert("seat".into(), -1.0);
        assert_eq!(neg.validate(&both, &["seat"]).unwrap_err().0, "published.weighted_rms.soft.seat");
        let mut no_target = p;
        no_target.weighted_rms.clear();
        assert_eq!(no_target.validate(&both, &["seat"]).unwrap_err().0, "published.calibrate_to");
    }
}
