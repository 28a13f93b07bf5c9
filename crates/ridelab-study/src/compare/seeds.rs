//! Mean and spread of a comparison's numbers over terrain realisations.

use crate::compare::Comparison;
use std::collections::BTreeMap;

/// Mean, sample standard deviation, minimum and maximum of one number.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Spread {
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (0 for one value).
    pub std: f64,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// Number of values.
    pub n: usize,
}

impl Spread {
    /// The spread of `v` (non-empty).
    pub fn of(v: &[f64]) -> Self {
        let n = v.len();
        let mean = v.iter().sum::<f64>() / n as f64;
        let var =
            if n > 1 { v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64 } else { 0.0 };
        Self {
            mean,
            std: var.sqrt(),
            min: v.iter().copied().fold(f64::INFINITY, f64::min),
            max: v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            n,
        }
    }
}

/// Spreads of the main numbers of one response.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ResponseSpread {
    /// Unweighted r.m.s.
    pub rms: Spread,
    /// Weighted r.m.s.
    pub weighted_rms: Option<Spread>,
    /// Max PSD below 4 Hz (density).
    pub max_psd_below_4hz: Option<Spread>,
    /// Reduction of the weighted r.m.s. against the baseline, percent.
    pub weighted_rms_reduction_percent: Option<Spread>,
}

/// mount -> response -> spread over the seeds, for the mounts that finished in every seed.
pub fn spread(runs: &[Comparison]) -> BTreeMap<String, BTreeMap<String, ResponseSpread>> {
    let mut out = BTreeMap::new();
    let Some(first) = runs.first() else { return out };
    for (m, run) in &first.mounts {
        if !runs.iter().all(|c| c.mounts.contains_key(m)) {
            continue;
        }
        let mut per = BTreeMap::new();
        for name in run.responses.keys() {
            let col = |f: &dyn Fn(&Comparison) -> Option<f64>| -> Option<Spread> {
                let v: Option<Vec<f64>> = runs.iter().map(f).collect();
                v.map(|v| Spread::of(&v))
            };
            let rms = col(&|c| Some(c.mounts[m].responses[name].summary.rms)).expect("always present");
            per.insert(
                name.clone(),
                ResponseSpread {
                    rms,
                    weighted_rms: col(&|c| c.mounts[m].responses[name].weighted_rms),
                    max_psd_below_4hz: col(&|c| c.mounts[m].responses[name].max_psd_below_4hz.map(|x| x[1])),
                    weighted_rms_reduction_percent: col(&|c| {
                        c.reductions.get(m).and_then(|r| r.get(name)).and_then(|r| r.weighted_rms_percent)
                    }),
                },
            );
        }
        out.insert(m.clone(), per);
    }
    out
}
