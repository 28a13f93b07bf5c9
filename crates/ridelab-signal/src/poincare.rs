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

use std::collections::VecDeque;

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
    // A period needs at least one change over it to be seen.
    let m = |p: usize| {
        (p < points.len()).then(|| median(points.windows(p + 1).map(|w| (w[p] - w[0]).abs()).collect()))
    };
    period_of_changes(&std::array::from_fn(|i| m(i + 1)), spread)
}

/// The period from the median changes `m_P` over `P = 1 ..= MAX_PERIOD`
/// cycles (`medians[P - 1]`; None where the section holds no change over
/// P cycles) of a section whose signal's fast part has standard deviation
/// `spread` (module docs).
pub fn period_of_changes(medians: &[Option<f64>; MAX_PERIOD as usize], spread: f64) -> PeriodTest {
    let rel = |m: Option<f64>| match m {
        Some(m) if spread > 0.0 => m / spread,
        _ => 0.0,
    };
    let period =
        (1..=MAX_PERIOD).find(|p| medians[*p as usize - 1].is_some_and(|m| m <= PERIOD_BOUND * spread));
    PeriodTest { period, change: [rel(medians[0]), rel(medians[1]), rel(medians[3])] }
}

/// `y` interpolated at the fractional sample index `x` by the Catmull-Rom
/// cubic through the four nearest samples (clamped at the ends; `y` holds
/// at least 4 samples).
pub fn catmull_rom(y: &[f64], x: f64) -> f64 {
    let i = catmull_rom_index(x, y.len());
    catmull_rom4([y[i - 1], y[i], y[i + 1], y[i + 2]], x - i as f64)
}

/// The sample `i` that [`catmull_rom`] interpolates `x` from (with `i - 1`
/// to `i + 2`) in a signal of `len` samples.
pub fn catmull_rom_index(x: f64, len: usize) -> usize {
    (x.floor() as usize).clamp(1, len.saturating_sub(3))
}

/// The Catmull-Rom cubic through `[y(i-1), y(i), y(i+1), y(i+2)]` at `i + u`.
pub fn catmull_rom4([p0, p1, p2, p3]: [f64; 4], u: f64) -> f64 {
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

/// [`without_slow_part`] of a signal streamed sample by sample, in memory
/// of one window (not the signal's length): each fast sample is given out
/// as soon as its moving average no longer depends on the signal's end, the
/// last half window by [`FastPart::finish`]; the same numbers, bit for bit.
#[derive(Debug, Clone)]
pub struct FastPart {
    window: usize,
    /// The running prefix sums `P[c - window ..= c]` (`P[0] = 0`).
    prefix: VecDeque<f64>,
    /// The samples not yet given out, from index `next`.
    pending: VecDeque<f64>,
    /// Samples taken.
    count: usize,
    /// The next sample to give out.
    next: usize,
}

impl FastPart {
    /// An empty signal whose slow part is its centred moving average over
    /// `window` samples (at least 1).
    pub fn new(window: usize) -> Self {
        let window = window.max(1);
        let mut prefix = VecDeque::with_capacity(window + 2);
        prefix.push_back(0.0);
        Self { window, prefix, pending: VecDeque::with_capacity(window + 2), count: 0, next: 0 }
    }

    /// Takes the next sample; hands the fast samples now final to `out`
    /// (their index, their value), in order.
    pub fn push(&mut self, y: f64, mut out: impl FnMut(usize, f64)) {
        let last = *self.prefix.back().expect("the prefix holds P[count]");
        self.prefix.push_back(last + y);
        if self.prefix.len() > self.window + 1 {
            self.prefix.pop_front();
        }
        self.pending.push_back(y);
        self.count += 1;
        let w = self.window;
        // Sample i is final once its window [lo, lo + w) lies within the samples.
        while self.next.saturating_sub(w / 2) + w <= self.count {
            let lo = self.next.saturating_sub(w / 2);
            self.give(lo, lo + w, &mut out);
        }
    }

    /// Hands the remaining fast samples to `out` (the end of the signal).
    pub fn finish(&mut self, mut out: impl FnMut(usize, f64)) {
        let (w, len) = (self.window, self.count);
        while self.next < len {
            let lo = self.next.saturating_sub(w / 2);
            let hi = (lo + w).min(len);
            self.give(hi.saturating_sub(w), hi, &mut out);
        }
    }

    /// Gives out sample `next` less the mean of the samples `lo..hi`.
    fn give(&mut self, lo: usize, hi: usize, out: &mut impl FnMut(usize, f64)) {
        // `prefix` holds P[count + 1 - prefix.len() ..= count].
        let base = self.count + 1 - self.prefix.len();
        let y = self.pending.pop_front().expect("a sample not yet given out");
        out(self.next, y - (self.prefix[hi - base] - self.prefix[lo - base]) / (hi - lo) as f64);
        self.next += 1;
    }
}

/// Welford's running mean and variance.
#[derive(Debug, Clone, Copy, Default)]
pub struct RunningSpread {
    n: u64,
    mean: f64,
    m2: f64,
}

impl RunningSpread {
    /// Takes one value.
    pub fn push(&mut self, x: f64) {
        self.n += 1;
        let d = x - self.mean;
        self.mean += d / self.n as f64;
        self.m2 += d * (x - self.mean);
    }

    /// The population standard deviation of the values taken (0 for none),
    /// as [`std_dev`] gives it up to rounding.
    pub fn std_dev(&self) -> f64 {
        if self.n == 0 {
            0.0
        } else {
            (self.m2.max(0.0) / self.n as f64).sqrt()
        }
    }
}

/// Values held exactly by a [`MedianSketch`] before it folds them into
/// buckets: `2^16` (512 kB a sketch).
pub const MEDIAN_EXACT_VALUES: usize = 1 << 16;

/// Relative accuracy of a [`MedianSketch`]'s median once it holds more than
/// [`MEDIAN_EXACT_VALUES`] values (its buckets' half width).
pub const MEDIAN_RELATIVE_ACCURACY: f64 = 1e-3;

/// Most buckets a [`MedianSketch`] keeps (the lowest are merged beyond it).
pub const MEDIAN_MAX_BUCKETS: usize = 1 << 14;

/// The upper median of non-negative values in bounded memory: exact (as
/// [`median`]) up to [`MEDIAN_EXACT_VALUES`] values; beyond, the values go
/// into logarithmic buckets of relative width `2 α` (α =
/// [`MEDIAN_RELATIVE_ACCURACY`]; the DDSketch of Masson, Rim and Lee 2019),
/// whose median is within `α` of the exact one, relative, as long as fewer
/// than half the values lie in the lowest bucket (merged when more than
/// [`MEDIAN_MAX_BUCKETS`] would be needed: more than 14 decades of spread).
#[derive(Debug, Clone, Default)]
pub struct MedianSketch {
    exact: Vec<f64>,
    /// Bucket key -> count, once folded.
    buckets: std::collections::BTreeMap<i32, u64>,
    /// Values at or below `f64::MIN_POSITIVE` (zero), once folded.
    zeros: u64,
    folded: bool,
    count: u64,
}

impl MedianSketch {
    fn gamma() -> f64 {
        (1.0 + MEDIAN_RELATIVE_ACCURACY) / (1.0 - MEDIAN_RELATIVE_ACCURACY)
    }

    /// Takes one value (`|change|`, >= 0).
    pub fn push(&mut self, v: f64) {
        self.count += 1;
        if !self.folded {
            self.exact.push(v);
            if self.exact.len() > MEDIAN_EXACT_VALUES {
                self.folded = true;
                for v in std::mem::take(&mut self.exact) {
                    self.bucket(v);
                }
            }
        } else {
            self.bucket(v);
        }
    }

    fn bucket(&mut self, v: f64) {
        if v.is_nan() || v <= f64::MIN_POSITIVE {
            self.zeros += 1;
            return;
        }
        let key = (v.ln() / Self::gamma().ln()).ceil() as i32;
        *self.buckets.entry(key).or_insert(0) += 1;
        if self.buckets.len() > MEDIAN_MAX_BUCKETS {
            let (_, c0) = self.buckets.pop_first().expect("more than one bucket");
            *self.buckets.first_entry().expect("more than one bucket").get_mut() += c0;
        }
    }

    /// Values taken.
    pub fn len(&self) -> u64 {
        self.count
    }

    /// Whether no value was taken.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// The upper median (0 for no values): exact while the values are held,
    /// else the middle of the median's bucket, `2 γ^k / (γ + 1)`.
    pub fn median(&self) -> f64 {
        if !self.folded {
            return median(self.exact.clone());
        }
        let rank = self.count / 2;
        let mut seen = self.zeros;
        if rank < seen {
            return 0.0;
        }
        let g = Self::gamma();
        for (&k, &c) in &self.buckets {
            seen += c;
            if rank < seen {
                return 2.0 * g.powi(k) / (g + 1.0);
            }
        }
        0.0
    }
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

#[cfg(test)]
mod streaming_tests {
    use super::*;

    /// A seeded xorshift in [0, 1).
    fn uniform(seed: u64) -> impl FnMut() -> f64 {
        let mut s = seed;
        move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// `FastPart` gives `without_slow_part`'s samples bit for bit, for
    /// signals shorter than, as long as and longer than the window.
    #[test]
    fn the_streamed_fast_part_is_the_whole_one() {
        let mut r = uniform(7);
        for window in [1, 2, 5, 16, 29] {
            for len in [1, 3, window - 1, window, window + 1, 3 * window + 7, 500] {
                let y: Vec<f64> = (0..len.max(1)).map(|k| 1e3 + (k as f64 * 0.37).sin() + r()).collect();
                let mut streamed = Vec::new();
                let mut f = FastPart::new(window);
                for &v in &y {
                    f.push(v, |i, v| streamed.push((i, v)));
                }
                f.finish(|i, v| streamed.push((i, v)));
                let whole: Vec<(usize, f64)> =
                    without_slow_part(&y, window).into_iter().enumerate().collect();
                assert_eq!(streamed, whole, "window {window}, {} samples", y.len());
            }
        }
    }

    /// The sketch's median is exact up to `MEDIAN_EXACT_VALUES` values and
    /// within `MEDIAN_RELATIVE_ACCURACY` of the exact one beyond (seeded
    /// values over eight decades, and a quarter of them zero).
    #[test]
    fn the_sketch_median_is_exact_then_within_its_accuracy() {
        let mut r = uniform(11);
        for n in [1, 2, 1001, MEDIAN_EXACT_VALUES, MEDIAN_EXACT_VALUES + 1, 300_000] {
            let v: Vec<f64> =
                (0..n).map(|_| if r() < 0.25 { 0.0 } else { 10f64.powf(-9.0 + 8.0 * r()) }).collect();
            let mut sketch = MedianSketch::default();
            v.iter().for_each(|x| sketch.push(*x));
            let (got, exact) = (sketch.median(), median(v.clone()));
            if n <= MEDIAN_EXACT_VALUES {
                assert_eq!(got, exact, "{n}");
            } else {
                assert!((got - exact).abs() <= MEDIAN_RELATIVE_ACCURACY * exact, "{n}: {got} vs {exact}");
            }
        }
    }

    /// Welford's spread is `std_dev` up to rounding.
    #[test]
    fn the_running_spread_is_the_standard_deviation() {
        let mut r = uniform(3);
        let v: Vec<f64> = (0..10_000).map(|_| 0.02 + 1e-4 * r()).collect();
        let mut s = RunningSpread::default();
        v.iter().for_each(|x| s.push(*x));
        assert!((s.std_dev() - std_dev(&v)).abs() <= 1e-9 * std_dev(&v));
    }
}
