//! Resonance peak detection in a PSD.

use serde::{Deserialize, Serialize};

use crate::Psd;

/// Options of [`find_peaks`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PeakOptions {
    /// Lowest frequency searched, in Hz. Default 0.3 Hz.
    pub min_frequency_hz: f64,
    /// Highest frequency searched, in Hz. Default 100 Hz.
    pub max_frequency_hz: f64,
    /// Threshold: a peak is kept when its prominence is at least this fraction of the highest
    /// density in the searched range (dimensionless, `[0, 1]`). Default 0.05.
    pub min_relative_prominence: f64,
    /// At most this many peaks are returned (the most prominent). Default 8.
    pub max_peaks: usize,
}

impl Default for PeakOptions {
    fn default() -> Self {
        Self { min_frequency_hz: 0.3, max_frequency_hz: 100.0, min_relative_prominence: 0.05, max_peaks: 8 }
    }
}

/// A resonance peak of a PSD.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Peak {
    /// Peak frequency, in Hz (refined by a parabola through the log-density of the three bins
    /// around the maximum).
    pub frequency_hz: f64,
    /// PSD value at the peak bin, in unit²/Hz.
    pub density: f64,
    /// Prominence, in unit²/Hz: the peak density minus the higher of the two lowest densities
    /// met on either side before reaching a higher point or the end of the searched range.
    pub prominence: f64,
}

/// Local maxima of `psd` within the searched range whose prominence passes the threshold,
/// the `max_peaks` most prominent ones, sorted by frequency. Non-finite or inverted ranges
/// give an empty list.
pub fn find_peaks(psd: &Psd, opts: &PeakOptions) -> Vec<Peak> {
    let f = &psd.frequency_hz;
    let d = &psd.density;
    let idx: Vec<usize> = (0..f.len().min(d.len()))
        .filter(|&k| f[k] >= opts.min_frequency_hz && f[k] <= opts.max_frequency_hz && d[k].is_finite())
        .collect();
    if idx.len() < 3 {
        return Vec::new();
    }
    let (lo, hi) = (idx[0], idx[idx.len() - 1]);
    let max_density = idx.iter().map(|&k| d[k]).fold(0.0, f64::max);
    if max_density <= 0.0 {
        return Vec::new();
    }
    let threshold = opts.min_relative_prominence.max(0.0) * max_density;
    let mut peaks = Vec::new();
    let mut k = lo + 1;
    while k < hi {
        if d[k] > d[k - 1] {
            // Walk over a plateau.
            let mut j = k;
            while j < hi && d[j + 1] == d[k] {
                j += 1;
            }
            if j < hi && d[j + 1] < d[k] {
                let peak = (k + j) / 2;
                let mut left_min = d[k];
                let mut i = k;
                while i > lo {
                    i -= 1;
                    if d[i] > d[k] {
                        break;
                    }
                    left_min = left_min.min(d[i]);
                }
                let mut right_min = d[k];
                let mut i = j;
                while i < hi {
                    i += 1;
                    if d[i] > d[k] {
                        break;
                    }
                    right_min = right_min.min(d[i]);
                }
                let prominence = d[k] - left_min.max(right_min);
                if prominence >= threshold && prominence > 0.0 {
                    peaks.push(Peak { frequency_hz: refine(f, d, peak), density: d[peak], prominence });
                }
            }
            k = j + 1;
        } else {
            k += 1;
        }
    }
    peaks.sort_by(|a, b| b.prominence.total_cmp(&a.prominence));
    peaks.truncate(opts.max_peaks);
    peaks.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    peaks
}

fn refine(f: &[f64], d: &[f64], k: usize) -> f64 {
    if k == 0 || k + 1 >= d.len() || d[k - 1] <= 0.0 || d[k + 1] <= 0.0 || d[k] <= 0.0 {
        return f[k];
    }
    let (a, b, c) = (d[k - 1].ln(), d[k].ln(), d[k + 1].ln());
    let denom = a - 2.0 * b + c;
    if denom >= 0.0 {
        return f[k];
    }
    let delta = (0.5 * (a - c) / denom).clamp(-0.5, 0.5);
    f[k] + delta * (f[k + 1] - f[k])
}
