//! The values the paper publishes (model specification section 9), the
//! targets of the reproduction.
//!
//! Jiao, Nguyen, Le (2020), Table 4 (resonance frequencies), Table 5
//! (weighted r.m.s. of seat heave a_wzs, m/s^2, and cab pitch a_wphi,
//! rad/s^2), and section 5.2/5.3 (HPI against TRI: reductions of the
//! maximum PSD below 4 Hz and of the r.m.s.).

use std::collections::BTreeMap;

/// Table 5: weighted r.m.s. per mount: (mount, seat heave m/s^2, cab pitch rad/s^2).
pub const TABLE5_WEIGHTED_RMS: [(&str, f64, f64); 5] =
    [("tri", 0.65, 0.33), ("pi", 0.63, 0.32), ("hi", 0.51, 0.24), ("ahi", 0.58, 0.21), ("hpi", 0.42, 0.19)];

/// Table 4: resonance frequencies, Hz.
pub const TABLE4_TRI_HZ: [f64; 7] = [1.69, 1.89, 2.09, 2.49, 5.69, 8.59, 35.18];
/// Table 4: resonance frequencies, Hz.
pub const TABLE4_HPI_HZ: [f64; 4] = [1.7, 2.1, 2.2, 35.10];

/// HPI against TRI, percent lower: max PSD below 4 Hz (seat heave, cab pitch, cab roll).
pub const HPI_MAX_PSD_REDUCTION_PERCENT: [f64; 3] = [38.9, 59.5, 64.8];
/// HPI against TRI, percent lower: weighted r.m.s. (seat heave, cab pitch, cab roll).
pub const HPI_RMS_REDUCTION_PERCENT: [f64; 3] = [35.4, 42.4, 52.7];

/// The three responses in the paper's order.
pub const RESPONSES: [&str; 3] = ["seat_heave", "cab_pitch", "cab_roll"];

/// Published weighted r.m.s. of `response` with `mount`, if the paper gives one.
pub fn weighted_rms(mount: &str, response: &str) -> Option<f64> {
    let row = TABLE5_WEIGHTED_RMS.iter().find(|r| r.0 == mount)?;
    match response {
        "seat_heave" => Some(row.1),
        "cab_pitch" => Some(row.2),
        _ => None,
    }
}

/// Published HPI-vs-TRI reductions of `response`, percent: (max PSD below 4 Hz, r.m.s.).
pub fn hpi_reductions(response: &str) -> Option<(f64, f64)> {
    let i = RESPONSES.iter().position(|r| *r == response)?;
    Some((HPI_MAX_PSD_REDUCTION_PERCENT[i], HPI_RMS_REDUCTION_PERCENT[i]))
}

/// The `paper` block of the comparison JSON.
#[derive(Debug, Clone, serde::Serialize)]
pub struct PaperValues {
    /// mount -> response -> weighted r.m.s. (Table 5).
    pub weighted_rms: BTreeMap<String, BTreeMap<String, f64>>,
    /// mount -> resonance frequencies, Hz (Table 4).
    pub resonances_hz: BTreeMap<String, Vec<f64>>,
    /// response -> HPI reduction of the max PSD below 4 Hz against TRI, percent.
    pub hpi_max_psd_below_4hz_reduction_percent: BTreeMap<String, f64>,
    /// response -> HPI reduction of the weighted r.m.s. against TRI, percent.
    pub hpi_weighted_rms_reduction_percent: BTreeMap<String, f64>,
    /// Where the values come from.
    pub source: &'static str,
}

/// The paper's values in one block.
pub fn values() -> PaperValues {
    let mut w = BTreeMap::new();
    for (m, s, p) in TABLE5_WEIGHTED_RMS {
        w.insert(
            m.to_string(),
            BTreeMap::from([("seat_heave".to_string(), s), ("cab_pitch".to_string(), p)]),
        );
    }
    let per = |v: [f64; 3]| RESPONSES.iter().zip(v).map(|(r, x)| (r.to_string(), x)).collect();
    PaperValues {
        weighted_rms: w,
        resonances_hz: BTreeMap::from([
            ("tri".to_string(), TABLE4_TRI_HZ.to_vec()),
            ("hpi".to_string(), TABLE4_HPI_HZ.to_vec()),
        ]),
        hpi_max_psd_below_4hz_reduction_percent: per(HPI_MAX_PSD_REDUCTION_PERCENT),
        hpi_weighted_rms_reduction_percent: per(HPI_RMS_REDUCTION_PERCENT),
        source: "Jiao, Nguyen, Le 2020, Tables 4 and 5 and sections 5.2-5.3 (model specification section 9)",
    }
}
