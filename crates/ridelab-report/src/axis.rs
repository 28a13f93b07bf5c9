//! Axis ranges, tick positions and tick labels, computed in axis space (the
//! data for a linear axis, log10 of the data for a log axis).

use std::ops::Range;

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};

use crate::Scale;

/// The deepest a log axis goes below the largest value, in decades. PSDs from
/// FFTs can reach 1e-30 in numerical noise; showing 30 decades would squash the
/// part that matters, so lower values are drawn at the bottom edge.
pub const MAX_LOG_DECADES: f64 = 12.0;

/// Ticks of one axis, in axis space.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Ticks {
    /// Labelled ticks (with grid lines).
    pub major: Vec<f64>,
    /// Unlabelled ticks (light grid lines), e.g. 2..9 within a decade.
    pub minor: Vec<f64>,
}

/// A plotters coordinate over `[lo, hi]` in axis space whose grid lines are
/// exactly our ticks (labelled ticks as bold lines, the others light).
#[derive(Debug, Clone)]
pub(crate) struct AxisCoord {
    lo: f64,
    hi: f64,
    ticks: Ticks,
}

impl AxisCoord {
    /// A coordinate over `range` with the given ticks.
    pub(crate) fn new(range: (f64, f64), ticks: Ticks) -> Self {
        AxisCoord { lo: range.0, hi: range.1, ticks }
    }
}

impl Ranged for AxisCoord {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        let f = (value - self.lo) / (self.hi - self.lo);
        limit.0 + (f * f64::from(limit.1 - limit.0)).round() as i32
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.ticks.minor.clone()
        } else {
            self.ticks.major.clone()
        }
    }

    fn range(&self) -> Range<f64> {
        self.lo..self.hi
    }
}

/// A "nice" step (1, 2 or 5 times a power of ten) near `span / target`.
pub(crate) fn nice_step(span: f64, target: usize) -> f64 {
    let raw = span / target.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let norm = raw / mag;
    let nice = if norm < 1.5 {
        1.0
    } else if norm < 3.5 {
        2.0
    } else if norm < 7.5 {
        5.0
    } else {
        10.0
    };
    nice * mag
}

/// Pads a data extent in axis space for display. Linear axes get 5 % margins
/// (or a unit margin for a constant series); log axes are widened to whole
/// decades when they span at least one (y), and clamped to
/// [`MAX_LOG_DECADES`] below the top.
pub(crate) fn display_range(lo: f64, hi: f64, scale: Scale, to_decades: bool) -> (f64, f64) {
    let (mut lo, hi) = (lo, hi);
    match scale {
        Scale::Linear => {
            if hi - lo <= f64::EPSILON * hi.abs().max(1.0) {
                let d = if hi.abs() > 0.0 { hi.abs() * 0.1 } else { 1.0 };
                return (lo - d, hi + d);
            }
            let pad = 0.05 * (hi - lo);
            (lo - pad, hi + pad)
        }
        Scale::Log10 => {
            lo = lo.max(hi - MAX_LOG_DECADES);
            if hi - lo < 1e-9 {
                return (lo - 0.5, hi + 0.5);
            }
            if to_decades {
                let (flo, chi) = ((lo + 1e-9).floor(), (hi - 1e-9).ceil());
                // Whole decades only if that does not waste most of the plot.
                if chi - flo <= 2.0 * (hi - lo) + 1.0 {
                    return (flo, chi);
                }
            }
            let pad = 0.03 * (hi - lo);
            (lo - pad, hi + pad)
        }
    }
}

/// Tick positions for an axis over `[lo, hi]` (axis space), aiming at about
/// `target` labels.
pub(crate) fn ticks(lo: f64, hi: f64, scale: Scale, target: usize) -> Ticks {
    let eps = 1e-9 * (hi - lo).abs().max(1e-300);
    let within = |t: f64| t >= lo - eps && t <= hi + eps;
    match scale {
        Scale::Linear => {
            let step = nice_step(hi - lo, target);
            let first = (lo / step).ceil() as i64;
            let last = (hi / step).floor() as i64;
            let major: Vec<f64> = (first..=last).map(|k| k as f64 * step).filter(|t| within(*t)).collect();
            let minor_step =
                step / if (step / 10f64.powf(step.log10().floor()) - 2.0).abs() < 1e-9 { 4.0 } else { 5.0 };
            let mfirst = (lo / minor_step).ceil() as i64;
            let mlast = (hi / minor_step).floor() as i64;
            let minor = (mfirst..=mlast)
                .map(|k| k as f64 * minor_step)
                .filter(|t| within(*t) && !major.iter().any(|m| (m - t).abs() < minor_step * 1e-6))
                .collect();
            Ticks { major, minor }
        }
        Scale::Log10 => {
            let span = hi - lo;
            let d_lo = lo.floor() as i64;
            let d_hi = hi.ceil() as i64;
            if span < 1.0 {
                // Less than a decade: label 1, 2, 5 (or every integer mantissa).
                let mantissas: &[f64] = if span < 0.5 {
                    &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]
                } else {
                    &[1.0, 2.0, 5.0]
                };
                let mut major = Vec::new();
                let mut minor = Vec::new();
                for d in d_lo..=d_hi {
                    for m in 1..10 {
                        let t = (m as f64).log10() + d as f64;
                        if within(t) {
                            if mantissas.contains(&(m as f64)) {
                                major.push(t);
                            } else {
                                minor.push(t);
                            }
                        }
                    }
                }
                return Ticks { major, minor };
            }
            if span <= 3.0 + 1e-9 {
                // A few decades (e.g. 0.1 to 50 Hz): label 1, 2 and 5.
                let mut major = Vec::new();
                let mut minor = Vec::new();
                for d in d_lo..=d_hi {
                    for m in 1..10 {
                        let t = (m as f64).log10() + d as f64;
                        if within(t) {
                            if matches!(m, 1 | 2 | 5) {
                                major.push(t);
                            } else {
                                minor.push(t);
                            }
                        }
                    }
                }
                return Ticks { major, minor };
            }
            let decades = (d_hi - d_lo).max(1) as usize;
            let every = decades.div_ceil(target.max(1)).max(1) as i64;
            let major: Vec<f64> = (d_lo..=d_hi)
                .filter(|d| d.rem_euclid(every) == 0)
                .map(|d| d as f64)
                .filter(|t| within(*t))
                .collect();
            let mut minor = Vec::new();
            if every == 1 && decades <= 6 {
                for d in d_lo..=d_hi {
                    for m in 2..10 {
                        let t = (m as f64).log10() + d as f64;
                        if within(t) {
                            minor.push(t);
                        }
                    }
                }
            } else {
                minor =
                    (d_lo..=d_hi).map(|d| d as f64).filter(|t| within(*t) && !major.contains(t)).collect();
            }
            Ticks { major, minor }
        }
    }
}

/// Unicode superscript form of an integer exponent (e.g. `-3` -> `⁻³`).
fn superscript(n: i64) -> String {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::new();
    if n < 0 {
        s.push('⁻');
    }
    for c in n.unsigned_abs().to_string().chars() {
        s.push(DIGITS[c as usize - '0' as usize]);
    }
    s
}

/// Formats a plain number with at most `decimals` decimals, without trailing
/// zeros or a negative zero.
fn plain(v: f64, decimals: usize) -> String {
    let mut s = format!("{v:.decimals$}");
    if s.contains('.') {
        while s.ends_with('0') {
            s.pop();
        }
        if s.ends_with('.') {
            s.pop();
        }
    }
    if s == "-0" {
        s = "0".into();
    }
    s
}

/// How the labelled ticks of one axis are written.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TickFormat {
    scale: Scale,
    /// Spacing of labelled ticks in axis space (chooses decimals).
    step: f64,
    /// Log axis: write every decade as a power of ten (`10⁻⁴`), for a
    /// consistent look, when some decade is outside 0.01..1000.
    powers: bool,
}

impl TickFormat {
    /// The format for the labelled ticks `ticks` of an axis.
    pub(crate) fn new(ticks: &Ticks, scale: Scale) -> Self {
        let step = match ticks.major.as_slice() {
            [a, b, ..] => b - a,
            _ => 1.0,
        };
        let powers = scale == Scale::Log10 && ticks.major.iter().any(|t| *t < -2.0 - 1e-9 || *t > 3.0 + 1e-9);
        TickFormat { scale, step, powers }
    }

    /// The label of the tick at axis-space position `t`.
    pub(crate) fn label(&self, t: f64) -> String {
        let k = t.round();
        if self.powers && (t - k).abs() < 1e-9 {
            return format!("10{}", superscript(k as i64));
        }
        tick_label(t, self.scale, self.step)
    }
}

/// The label of a tick at axis-space position `t`. `step` is the spacing of
/// labelled ticks in axis space (used to choose decimals on linear axes).
pub(crate) fn tick_label(t: f64, scale: Scale, step: f64) -> String {
    match scale {
        Scale::Linear => {
            let mag = t.abs().max(step.abs());
            if t.abs() < step.abs() * 1e-9 {
                return "0".into();
            }
            if !(1e-3..1e5).contains(&mag) {
                let e = t.abs().log10().floor() as i64;
                let m = t / 10f64.powi(e as i32);
                let digits =
                    ((step.abs() / 10f64.powi(e as i32)).log10().floor().min(0.0).abs() as usize).min(4);
                return format!("{}×10{}", plain(m, digits), superscript(e));
            }
            let decimals = (-step.abs().log10().floor()).clamp(0.0, 8.0) as usize;
            plain(t, decimals)
        }
        Scale::Log10 => {
            let v = 10f64.powf(t);
            let k = t.round();
            if (t - k).abs() < 1e-9 {
                let k = k as i64;
                if (-2..=3).contains(&k) {
                    return plain(10f64.powi(k as i32), 2);
                }
                return format!("10{}", superscript(k));
            }
            if (1e-2..1e4).contains(&v) {
                let decimals = (-(v.log10().floor())).clamp(0.0, 3.0) as usize;
                return plain(v, decimals);
            }
            let e = t.floor() as i64;
            format!("{}×10{}", plain(v / 10f64.powi(e as i32), 0), superscript(e))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_ticks_are_nice() {
        let t = ticks(0.0, 1.0, Scale::Linear, 5);
        assert_eq!(t.major.len(), 6);
        assert!((t.major[1] - 0.2).abs() < 1e-12);
        assert_eq!(tick_label(t.major[1], Scale::Linear, 0.2), "0.2");
        assert_eq!(tick_label(-2.0, Scale::Linear, 1.0), "-2");
    }

    #[test]
    fn log_ticks_cover_many_decades() {
        let t = ticks(-12.0, 0.0, Scale::Log10, 7);
        assert!(t.major.len() <= 8 && t.major.len() >= 4, "{:?}", t.major);
        assert_eq!(tick_label(-6.0, Scale::Log10, 1.0), "10⁻⁶");
        assert_eq!(tick_label(1.0, Scale::Log10, 1.0), "10");
        assert_eq!(tick_label(-1.0, Scale::Log10, 1.0), "0.1");
        let f = ticks((0.1f64).log10(), (50f64).log10(), Scale::Log10, 7);
        let labels: Vec<String> =
            f.major.iter().map(|t| TickFormat::new(&f, Scale::Log10).label(*t)).collect();
        assert_eq!(labels, ["0.1", "0.2", "0.5", "1", "2", "5", "10", "20", "50"]);
        assert!(!f.minor.is_empty());
        let y = ticks(-12.0, 0.0, Scale::Log10, 6);
        let fy = TickFormat::new(&y, Scale::Log10);
        assert_eq!(fy.label(0.0), "10⁰");
        assert_eq!(fy.label(-4.0), "10⁻⁴");
    }

    #[test]
    fn log_range_is_capped_and_whole_decades() {
        let (lo, hi) = display_range(-30.0, -0.3, Scale::Log10, true);
        assert_eq!(hi, 0.0);
        assert!(lo >= -0.3 - MAX_LOG_DECADES - 1.0);
        let (lo, hi) = display_range(2.0, 2.0, Scale::Linear, false);
        assert!(lo < 2.0 && hi > 2.0);
    }

    #[test]
    fn small_log_span_gets_labels() {
        let t = ticks(0.0, 0.7, Scale::Log10, 6);
        assert!(t.major.len() >= 2);
    }
}
