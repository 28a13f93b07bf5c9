//! Poincaré sections of a periodically forced signal and the test of their
//! period, shared by the simulated drum (`ridelab_study::compaction`) and
//! the measured one ([`crate::drum_contact`]).
//!
//! A section is the signal's fast part (the signal less its moving average
//! over two excitation periods, which removes the ride motion and keeps the
//! harmonics of f/2) read at one phase of the excitation in every cycle,
//! interpolated between samples by Catmull-Rom. Its period P is the
//! smallest of 1 to [`MAX_PERIOD`] for which the median change over P
//! cycles, `m_P = median |p_{j+P} - p_j|`, is at most [`PERIOD_BOUND`]
//! times the fast part's standard deviation `S`. A section with none of
//! these periods has no period (`None`: chaotic, or periodic over more than
//! [`MAX_PERIOD`] cycles).

/// Bound of the period tests, a fraction of the fast part's standard
/// deviation `S` (ridelab's choice; reports state it).
pub const PERIOD_BOUND: f64 = 0.05;

/// The longest period the test looks for, excitation cycles (ridelab's
/// choice: a period-8 orbit is the third doubling; a record of `n` cycles
/// has `n - P` changes over P cycles to take the median of).
pub const MAX_PERIOD: u32 = 8;

/// The period of a Poincaré section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeriodTest {
    /// The smallest period, 1 to [`MAX_PERIOD`] cycles, or None.
    pub period: Option<u32>,
    /// `m_1/S`, `m_2/S`, `m_4/S` (the period-doubling cascade's first
    /// three), dimensionless (0 where `S` is 0).
    pub change: [f64; 3],
}

/// The period of the section `points` whose signal's fast part has
/// standard deviation `spread` (module docs).
pub fn period_test(points: &[f64], spread: f64) -> PeriodTest {
    let m = |p: usize| median(points.windows(p + 1).map(|w| (w[p] - w[0]).abs()).collect());
    let rel = |m: f64| if spread > 0.0 { m / spread } else { 0.0 };
    // A period needs at least one change over it to be seen.
    let period = (1..=MAX_PERIOD)
        .filter(|p| (*p as usize) < points.len())
        .find(|p| m(*p as usize) <= PERIOD_BOUND * spread);
    PeriodTest { period, change: [rel(m(1)), rel(m(2)), rel(m(4))] }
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
        // Periods that are not powers of two are found too.
        let three: Vec<f64> = (0..40).map(|j| [1.0, -0.5, 0.2][j % 3]).collect();
        assert_eq!(period_test(&three, 1.0).period, Some(3));
        let eight: Vec<f64> = (0..80).map(|j| (j % 8) as f64 * 0.3).collect();
        assert_eq!(period_test(&eight, 1.0).period, Some(MAX_PERIOD));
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
