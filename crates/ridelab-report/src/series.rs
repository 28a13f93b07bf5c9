//! Data series, axis scales, and the preparation of a series for drawing
//! (dropping undrawable points, splitting into segments, decimating).

use serde::{Deserialize, Serialize};

/// One curve of a line plot: `y[i]` against `x[i]`, in the units of the plot's
/// axis labels. `x` should be sorted (time or frequency); NaN or infinite
/// values (and non-positive values on a log axis) leave a gap in the line.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Series {
    /// Legend text (e.g. the mount kind `tri`).
    pub label: String,
    /// Abscissae (e.g. frequency in Hz, time in s).
    pub x: Vec<f64>,
    /// Ordinates, same length as `x`.
    pub y: Vec<f64>,
}

impl Series {
    /// A series from a label and its values.
    pub fn new(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Series { label: label.into(), x, y }
    }
}

/// How an axis maps values to positions.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Scale {
    /// Evenly spaced values.
    #[default]
    Linear,
    /// Evenly spaced decades; only values > 0 are drawn.
    Log10,
}

impl Scale {
    /// Maps a data value to axis space (identity, or log10). Returns `None` for
    /// values that cannot be drawn on this scale (non-finite, or <= 0 on log).
    pub fn forward(self, v: f64) -> Option<f64> {
        if !v.is_finite() {
            return None;
        }
        match self {
            Scale::Linear => Some(v),
            Scale::Log10 => (v > 0.0).then(|| v.log10()),
        }
    }

    /// Maps an axis-space value back to data (identity, or 10^v).
    pub fn inverse(self, t: f64) -> f64 {
        match self {
            Scale::Linear => t,
            Scale::Log10 => 10f64.powf(t),
        }
    }
}

/// Reduces a polyline to at most about two points per pixel column while
/// keeping its envelope: the points are put into `columns` equal-width bins of
/// x over `[x_lo, x_hi]`, and within each run of consecutive points in the
/// same bin only the first, the minimum, the maximum and the last point are
/// kept (in their original order). The minimum and maximum y of the whole
/// input are therefore always kept, and spikes stay visible.
///
/// Points are `(x, y)` pairs, normally already in axis space. If the input has
/// no more than `4 * columns` points it is returned unchanged.
pub fn decimate_min_max(points: &[(f64, f64)], x_lo: f64, x_hi: f64, columns: usize) -> Vec<(f64, f64)> {
    let columns = columns.max(1);
    let valid_span = x_hi - x_lo > 0.0;
    if points.len() <= 4 * columns || !valid_span {
        return points.to_vec();
    }
    let width = (x_hi - x_lo) / columns as f64;
    let bin = |x: f64| (((x - x_lo) / width).floor() as i64).clamp(0, columns as i64 - 1);
    let mut out = Vec::with_capacity(4 * columns + 4);
    let mut start = 0;
    while start < points.len() {
        let b = bin(points[start].0);
        let mut end = start + 1;
        while end < points.len() && bin(points[end].0) == b {
            end += 1;
        }
        let run = &points[start..end];
        let (mut imin, mut imax) = (0, 0);
        for (i, p) in run.iter().enumerate() {
            if p.1 < run[imin].1 {
                imin = i;
            }
            if p.1 > run[imax].1 {
                imax = i;
            }
        }
        let mut keep = [0, imin, imax, run.len() - 1];
        keep.sort_unstable();
        let mut last = usize::MAX;
        for k in keep {
            if k != last {
                out.push(run[k]);
                last = k;
            }
        }
        start = end;
    }
    out
}

/// Converts a series to axis space and splits it into drawable segments: a
/// point that cannot be drawn (NaN, infinite, non-positive on a log axis, or x
/// outside `x_window` given in data units) ends the current segment.
pub(crate) fn segments(
    series: &Series,
    x_scale: Scale,
    y_scale: Scale,
    x_window: Option<(f64, f64)>,
) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut cur = Vec::new();
    for (&x, &y) in series.x.iter().zip(&series.y) {
        let in_window = x_window.is_none_or(|(lo, hi)| x >= lo && x <= hi);
        match (in_window, x_scale.forward(x), y_scale.forward(y)) {
            (true, Some(tx), Some(ty)) => cur.push((tx, ty)),
            _ => {
                if !cur.is_empty() {
                    out.push(std::mem::take(&mut cur));
                }
            }
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_forward_skips_non_positive_and_nan() {
        assert_eq!(Scale::Log10.forward(0.0), None);
        assert_eq!(Scale::Log10.forward(-1.0), None);
        assert_eq!(Scale::Log10.forward(f64::NAN), None);
        assert_eq!(Scale::Log10.forward(100.0), Some(2.0));
        assert_eq!(Scale::Linear.forward(f64::INFINITY), None);
        assert_eq!(Scale::Linear.forward(-3.0), Some(-3.0));
    }

    #[test]
    fn segments_split_at_gaps() {
        let s = Series::new("a", vec![0.0, 1.0, 2.0, 3.0, 4.0], vec![1.0, f64::NAN, 2.0, 0.0, 3.0]);
        let lin = segments(&s, Scale::Linear, Scale::Linear, None);
        assert_eq!(lin, vec![vec![(0.0, 1.0)], vec![(2.0, 2.0), (3.0, 0.0), (4.0, 3.0)]]);
        let log = segments(&s, Scale::Linear, Scale::Log10, None);
        assert_eq!(log.len(), 3);
        let win = segments(&s, Scale::Linear, Scale::Linear, Some((1.5, 3.5)));
        assert_eq!(win, vec![vec![(2.0, 2.0), (3.0, 0.0)]]);
    }
}
