//! Poincaré sections of a periodically forced signal and the test of their
//! period, shared by the simulated drum (`ridelab_study::compaction`) and
//! the measured one ([`crate::drum_contact`]).
//!
//! A section is the signal's fast part (the signal less its moving average
//! over two excitation periods, which removes the ride motion and keeps the
//! harmonics of f/2) read at one phase of the excitation in every cycle,
//! interpolated between samples by Catmull-Rom. Its period P is the
//! smallest of 1, 2 and 4 for which the median change over P cycles,
//! `m_P = median |p_{j+P} - p_j|`, is at most [`PERIOD_BOUND`] times the
//! fast part's standard deviation `S`.

/// Bound of the period tests, a fraction of the fast part's standard
/// deviation `S` (ridelab's choice; reports state it).
pub const PERIOD_BOUND: f64 = 0.05;

/// The period of a Poincaré section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeriodTest {
    /// 1, 2 or 4 cycles, or None.
    pub period: Option<u32>,
    /// `m_1/S`, `m_2/S`, `m_4/S`, dimensionless (0 where `S` is 0).
    pub change: [f64; 3],
}

/// The period of the section `points` whose signal's fast part has
/// standard deviation `spread` (module docs).
pub fn period_test(points: &[f64], spread: f64) -> PeriodTest {
    let m = |p: usize| median(points.windows(p + 1).map(|w| (w[p] - w[0]).abs()).collect());
    let (m1, m2, m4) = (m(1), m(2), m(4));
    let rel = |m: f64| if spread > 0.0 { m / spread } else { 0.0 };
    let period =
        [(1, m1), (2, m2), (4, m4)].into_iter().find(|(_, m)| *m <= PERIOD_BOUND * spread).map(|(p, _)| p);
    PeriodTest { period, change: [rel(m1), rel(m2), rel(m4)] }
}

/// `y` interpolated at the fractional sample index `x` by the Catmull-Rom
/// cubic through the four nearest samples (clamped at the ends; `y` holds
/// at least 4 samples).
pub fn catmull_rom(y: &[f64], x: f64) -> f64 {
    let i = (x.floor() as usize).clamp(1, y.len().saturating_sub(3));
    let u = x - i as f64;
    let (p0, p1, p2, p3) = (y[i - 1], y[i], y[i + 1], y[i + 2]);
    0.5 * (2.0 * p1
        + (p2 - p0) * u
        + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * u * u
        + (3.0 * p1 - p0 - 3.0 * p2 + p3) * u * u * u)
}

/// `y` less its centred moving average over `window` samples.
pub fn without_slow_part(y: &[f64], window: usize) -> Vec<f64> {
    let w = window.max(1);
    let mut prefix = vec![0.0; y.len() + 1];
    for (i, v) in y.iter().enumerate() {
        prefix[i + 1] = prefix[i] + v;
    }
    (0..y.len())
        .map(|i| {
            let lo = i.saturating_sub(w / 2);
            let hi = (lo + w).min(y.len());
            let lo = hi.saturating_sub(w);
            y[i] - (prefix[hi] - prefix[lo]) / (hi - lo) as f64
        })
        .collect()
}

/// Population standard deviation of `v` (0 for an empty slice).
pub fn std_dev(v: &[f64]) -> f64 {
    let n = v.len().max(1) as f64;
    let mean = v.iter().sum::<f64>() / n;
    (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n).sqrt()
}

/// The upper median of `v` (0 for an empty vector).
pub fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sections_of_period_1_2_and_4_are_told_apart() {
        let one = vec![0.3; 40];
        let two: Vec<f64> = (0..40).map(|j| if j % 2 == 0 { 1.0 } else { -1.0 }).collect();
        let four: Vec<f64> = (0..40).map(|j| [1.0, -0.5, 0.7, -1.2][j % 4]).collect();
        assert_eq!(period_test(&one, 1.0).period, Some(1));
        assert_eq!(period_test(&two, 1.0).period, Some(2));
        let t = period_test(&four, 1.0);
        assert_eq!(t.period, Some(4));
        assert!(
            t.change[0] > PERIOD_BOUND && t.change[1] > PERIOD_BOUND && t.change[2] == 0.0,
            "{:?}",
            t.change
        );
        // An irrational rotation has no period.
        let none: Vec<f64> = (0..200).map(|j| (j as f64 * 2.0f64.sqrt()).sin()).collect();
        assert_eq!(period_test(&none, std_dev(&none)).period, None);
    }

    #[test]
    fn catmull_rom_is_exact_for_a_quadratic() {
        let q = |x: f64| x * x - 3.0 * x + 0.5;
        let y: Vec<f64> = (0..10).map(|i| q(i as f64)).collect();
        for x in [1.25, 3.5, 6.9] {
            assert!((catmull_rom(&y, x) - q(x)).abs() < 1e-12, "{x}");
        }
    }

    #[test]
    fn the_slow_part_goes_and_the_fast_part_stays() {
        // A window of two whole periods averages the oscillation to 0 and keeps the offset.
        let fast = |k: usize| (k as f64 * std::f64::consts::PI / 4.0).sin();
        let y: Vec<f64> = (0..400).map(|k| 5.0 + fast(k)).collect();
        let f = without_slow_part(&y, 16);
        for (k, v) in f.iter().enumerate() {
            assert!((v - fast(k)).abs() < 1e-12, "{k}");
        }
    }
}
