//! Compaction meter values from a vibratory drum's vertical acceleration
//! (intelligent compaction).
//!
//! # Definitions and sources
//! - **Harmonic amplitudes.** `A_h` is the amplitude of the component at
//!   `h·f` (h = 1/2, 1, 3/2, 2, 3), with `f` the excitation frequency. All of
//!   them and a constant are fitted jointly by least squares over the
//!   largest whole number of sub-harmonic periods `2/f` in the record
//!   ([`harmonics`]). A signal made of these components is recovered exactly,
//!   up to round-off, whatever the sample rate's ratio to `f`.
//! - **CMV** (Compaction Meter Value) `= 300 · A_2f / A_f`. This is
//!   Geodynamik's, used by Dynapac and Caterpillar, after Thurner and
//!   Sandström (1980). The constant 300 is the commonly used one; vendors
//!   scale it differently.
//! - **RMV** (Resonance Meter Value) `= A_{f/2} / A_f`: the amplitude ratio
//!   of the sub-harmonic to the fundamental. It is the reading of
//!   RMV, which is tied to jumping (period doubling). The exact vendor
//!   definition (Geodynamik) is not verified here.
//! - **The fundamental.** When `f` is not given it is found between 20 Hz and
//!   60 Hz ([`find_fundamental`]): the highest Welch PSD bin there, refined
//!   by maximising the fitted amplitude within one bin either side.
//!
//! Amplitudes are in the signal's unit (m/s² for an acceleration). CMV and
//! RMV are dimensionless.

use crate::{welch, SignalError, WelchOptions};
use faer::linalg::solvers::Solve;
use faer::Mat;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The multiples of the excitation frequency fitted by [`harmonics`].
pub const HARMONIC_ORDERS: [f64; 5] = [0.5, 1.0, 1.5, 2.0, 3.0];

/// Geodynamik's CMV constant, dimensionless.
pub const CMV_CONSTANT: f64 = 300.0;

/// The band the fundamental is looked for in when not given, Hz.
pub const FUNDAMENTAL_SEARCH_HZ: (f64, f64) = (20.0, 60.0);

/// One fitted component `A sin(2π f t + φ)`, with `t` from the record's first sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Harmonic {
    /// Its order `h` (a multiple of the excitation frequency).
    pub order: f64,
    /// Its frequency `h·f`, Hz.
    pub frequency_hz: f64,
    /// Its amplitude, in the signal's unit.
    pub amplitude: f64,
    /// Its phase φ against `sin(2π h f t)`, rad.
    pub phase_rad: f64,
}

/// The compaction meter values of one record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CompactionValues {
    /// The excitation (fundamental) frequency used, Hz.
    pub fundamental_hz: f64,
    /// Whether it was found in the record (else given).
    pub fundamental_found: bool,
    /// `300 A_2f / A_f`, dimensionless.
    pub cmv: f64,
    /// `A_{f/2} / A_f`, dimensionless.
    pub rmv: f64,
    /// Amplitude of the fundamental `A_f`, in the signal's unit.
    pub a_f: f64,
    /// Amplitude at `2f`, in the signal's unit.
    pub a_2f: f64,
    /// Amplitude at `f/2`, in the signal's unit.
    pub a_half_f: f64,
    /// Every fitted component ([`HARMONIC_ORDERS`]).
    pub harmonics: Vec<Harmonic>,
    /// Sub-harmonic periods `2/f` fitted (the record's whole number of them).
    pub periods: usize,
}

fn check(x: &[f64], fs: f64) -> Result<(), SignalError> {
    if !(fs.is_finite() && fs > 0.0) {
        return Err(SignalError::BadSampleRate(fs));
    }
    if let Some((index, &value)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(SignalError::NonFinite { index, value });
    }
    Ok(())
}

/// Resynchronisation interval of the rotated basis, samples: each order's
/// `(sin, cos)` at sample k is the previous sample's rotated (one complex
/// product per order and sample instead of a `sin_cos`), taken afresh every
/// `RESYNC` samples so that rounding cannot accumulate.
const RESYNC: usize = 256;

/// The normal equations of the joint least-squares fit of a constant and the
/// components at `h·f` (one per order `h`), summed sample by sample in the
/// samples' order: the same sums, bit for bit, whether the record is held
/// whole or streamed.
#[derive(Debug, Clone)]
struct NormalSums {
    /// `2π h f / fs` per order, rad per sample.
    omega: Vec<f64>,
    /// `(sin, cos)` of each `omega`.
    step: Vec<(f64, f64)>,
    /// The upper triangle of `ΦᵀΦ`, row-major (`m × m`, `m = 1 + 2 orders`).
    gu: Vec<f64>,
    /// `Φᵀx`.
    bu: Vec<f64>,
    /// `xᵀx`.
    xx: f64,
    /// The basis at the last sample.
    phi: Vec<f64>,
    /// Samples summed.
    n: usize,
    /// Whether `gu` is summed here (false: a stream of the same sample
    /// times sums it, [`HarmonicStream::finish_with_gram_of`]).
    gram: bool,
}

impl NormalSums {
    fn new(fs: f64, f_hz: f64, orders: &[f64]) -> Self {
        let m = 1 + 2 * orders.len();
        let omega: Vec<f64> = orders.iter().map(|h| 2.0 * PI * h * f_hz / fs).collect();
        let step = omega.iter().map(|w| w.sin_cos()).collect();
        Self {
            omega,
            step,
            gu: vec![0.0; m * m],
            bu: vec![0.0; m],
            xx: 0.0,
            phi: vec![0.0; m],
            n: 0,
            gram: true,
        }
    }

    fn push(&mut self, xk: f64) {
        let (k, m) = (self.n, self.phi.len());
        self.xx += xk * xk;
        let out = &mut self.phi;
        out[0] = 1.0;
        for (i, (&w, &(ds, dc))) in self.omega.iter().zip(&self.step).enumerate() {
            let (s, c) = if k % RESYNC == 0 {
                (w * k as f64).sin_cos()
            } else {
                let (s0, c0) = (out[1 + 2 * i], out[2 + 2 * i]);
                (s0 * dc + c0 * ds, c0 * dc - s0 * ds)
            };
            out[1 + 2 * i] = s;
            out[2 + 2 * i] = c;
        }
        for (r, &pr) in self.phi.iter().enumerate() {
            self.bu[r] += pr * xk;
            if self.gram {
                for (g, &pc) in self.gu[r * m + r..(r + 1) * m].iter_mut().zip(&self.phi[r..]) {
                    *g += pr * pc;
                }
            }
        }
        self.n += 1;
    }

    /// The amplitudes and phases, in the order of `orders`, and the mean
    /// square of the residual.
    fn solve(&self, f_hz: f64, orders: &[f64]) -> (Vec<Harmonic>, f64) {
        let m = self.phi.len();
        let gu = &self.gu;
        let g = Mat::<f64>::from_fn(m, m, |r, c| gu[r.min(c) * m + r.max(c)]);
        let mut rhs = Mat::<f64>::from_fn(m, 1, |r, _| self.bu[r]);
        let b = rhs.clone();
        g.partial_piv_lu().solve_in_place(&mut rhs);
        // For the least-squares solution c of G c = b: |x - Φc|² = xᵀx − bᵀc.
        let explained: f64 = (0..m).map(|r| b[(r, 0)] * rhs[(r, 0)]).sum();
        let residual = (self.xx - explained).max(0.0) / self.n.max(1) as f64;
        let parts = orders
            .iter()
            .enumerate()
            .map(|(i, &h)| {
                let (a, b) = (rhs[(1 + 2 * i, 0)], rhs[(2 + 2 * i, 0)]);
                // a sin + b cos = A sin(θ + φ), A = hypot(a, b), φ = atan2(b, a).
                Harmonic { order: h, frequency_hz: h * f_hz, amplitude: a.hypot(b), phase_rad: b.atan2(a) }
            })
            .collect();
        (parts, residual)
    }
}

/// Joint least-squares fit of a constant and the components at `h·f` for
/// each order `h` of `orders`, over the first `n` samples: the amplitudes
/// and phases, in the order given, and the mean square of the residual.
fn fit(x: &[f64], fs: f64, f_hz: f64, orders: &[f64], n: usize) -> (Vec<Harmonic>, f64) {
    let mut sums = NormalSums::new(fs, f_hz, orders);
    for &xk in x.iter().take(n) {
        sums.push(xk);
    }
    sums.solve(f_hz, orders)
}

/// [`harmonics`] of a record streamed sample by sample, in memory
/// independent of its length: the normal equations are summed as the
/// samples come, and kept as they stood at the last few whole sub-harmonic
/// periods, so that [`HarmonicStream::finish`] fits exactly the samples
/// [`harmonics`] fits on the whole record (the same numbers, bit for bit).
#[derive(Debug, Clone)]
pub struct HarmonicStream {
    fs: f64,
    f_hz: f64,
    sums: NormalSums,
    /// The sums as they stood at the last whole periods of `f/2` (oldest first).
    at_periods: std::collections::VecDeque<NormalSums>,
    /// The next whole number of periods to keep the sums at.
    next_periods: usize,
    /// The first non-finite sample, if any: its index and value.
    non_finite: Option<(usize, f64)>,
}

impl HarmonicStream {
    /// An empty record at `fs` (Hz) to be fitted at the excitation frequency
    /// `f_hz` (Hz). Bad values are reported by [`HarmonicStream::finish`],
    /// as [`harmonics`] reports them.
    pub fn new(fs: f64, f_hz: f64) -> Self {
        Self {
            fs,
            f_hz,
            sums: NormalSums::new(fs, f_hz, &HARMONIC_ORDERS),
            at_periods: std::collections::VecDeque::with_capacity(3),
            next_periods: 1,
            non_finite: None,
        }
    }

    /// Samples taken so far.
    pub fn len(&self) -> usize {
        self.sums.n
    }

    /// Whether no sample has been taken.
    pub fn is_empty(&self) -> bool {
        self.sums.n == 0
    }

    /// Takes the next sample.
    pub fn push(&mut self, x: f64) {
        if !x.is_finite() {
            self.non_finite.get_or_insert((self.sums.n, x));
        }
        self.sums.push(x);
        let periods_end = |p: usize| ((p as f64) * self.fs / (0.5 * self.f_hz)).round();
        // Only while the options are valid (else `finish` refuses them).
        while self.fs.is_finite() && self.fs > 0.0 && self.f_hz.is_finite() && self.f_hz > 0.0 {
            let end = periods_end(self.next_periods);
            if end > self.sums.n as f64 {
                break;
            }
            if end == self.sums.n as f64 {
                if self.at_periods.len() == 3 {
                    self.at_periods.pop_front();
                }
                self.at_periods.push_back(self.sums.clone());
            }
            self.next_periods += 1;
        }
    }

    /// A stream of a second signal sampled at the same times as another,
    /// whose basis's Gram matrix `ΦᵀΦ` (which depends on the sample times
    /// alone) it does not sum: finish it with
    /// [`HarmonicStream::finish_with_gram_of`] the other stream. Its fit is
    /// the same, bit for bit, for about half the work of a stream.
    pub fn new_sharing_gram(fs: f64, f_hz: f64) -> Self {
        let mut s = Self::new(fs, f_hz);
        s.sums.gram = false;
        s
    }

    /// The components and the sub-harmonic periods fitted, as
    /// [`harmonics`] gives them for the samples taken (and its errors). A
    /// stream made by [`HarmonicStream::new_sharing_gram`] is refused: it
    /// needs the Gram matrix of [`HarmonicStream::finish_with_gram_of`].
    pub fn finish(&self) -> Result<(Vec<Harmonic>, usize), SignalError> {
        self.finish_with_gram_of(self)
    }

    /// [`HarmonicStream::finish`] with the Gram matrix summed by `gram`, a
    /// stream of the same sample times (itself, where it sums its own).
    pub fn finish_with_gram_of(&self, gram: &HarmonicStream) -> Result<(Vec<Harmonic>, usize), SignalError> {
        let len = self.sums.n;
        if !(self.fs.is_finite() && self.fs > 0.0) {
            return Err(SignalError::BadSampleRate(self.fs));
        }
        if let Some((index, value)) = self.non_finite {
            return Err(SignalError::NonFinite { index, value });
        }
        check_options(self.fs, self.f_hz)?;
        let (n, periods) = check_length(len, self.fs, self.f_hz)?;
        let same_times = gram.sums.gram && gram.sums.n == len && gram.fs == self.fs && gram.f_hz == self.f_hz;
        if !same_times {
            return Err(SignalError::BadOption {
                option: "gram",
                reason: "the Gram matrix must come from a stream of the same sample times that sums it"
                    .into(),
            });
        }
        let mut sums = self.sums_at(n).clone();
        if !sums.gram {
            sums.gu.clone_from(&gram.sums_at(n).gu);
        }
        Ok((sums.solve(self.f_hz, &HARMONIC_ORDERS).0, periods))
    }

    /// The sums over the first `n` samples: the current ones, or those kept
    /// at a whole number of sub-harmonic periods.
    fn sums_at(&self, n: usize) -> &NormalSums {
        if n == self.sums.n {
            &self.sums
        } else {
            self.at_periods
                .iter()
                .rev()
                .find(|s| s.n == n)
                .expect("the sums at the record's whole periods are kept")
        }
    }

    /// CMV, RMV and the harmonics of the samples taken, as
    /// [`compaction_values`] gives them with the frequency given.
    pub fn values(&self) -> Result<CompactionValues, SignalError> {
        let (harmonics, periods) = self.finish()?;
        Ok(values_of(self.f_hz, false, harmonics, periods))
    }
}

/// Samples in the largest whole number of periods `1/f_lowest` of the
/// record, and that number.
fn whole_periods(len: usize, fs: f64, f_lowest_hz: f64) -> (usize, usize) {
    let periods = (len as f64 * f_lowest_hz / fs).floor() as usize;
    (((periods as f64) * fs / f_lowest_hz).round().min(len as f64) as usize, periods)
}

/// The components of [`HARMONIC_ORDERS`] at excitation frequency `f_hz`
/// (Hz), fitted over the record's whole sub-harmonic periods (at least 4, and
/// `3f` below the Nyquist frequency).
pub fn harmonics(x: &[f64], fs: f64, f_hz: f64) -> Result<(Vec<Harmonic>, usize), SignalError> {
    check(x, fs)?;
    check_options(fs, f_hz)?;
    let (n, periods) = check_length(x.len(), fs, f_hz)?;
    Ok((fit(x, fs, f_hz, &HARMONIC_ORDERS, n).0, periods))
}

/// Refuses a sample rate or an excitation frequency [`harmonics`] cannot
/// fit: `fs` and `f_hz` positive, `3f` below the Nyquist frequency.
fn check_options(fs: f64, f_hz: f64) -> Result<(), SignalError> {
    if !(fs.is_finite() && fs > 0.0) {
        return Err(SignalError::BadSampleRate(fs));
    }
    if !(f_hz.is_finite() && f_hz > 0.0) {
        return Err(SignalError::BadOption {
            option: "frequency",
            reason: format!("must be > 0 Hz, got {f_hz}"),
        });
    }
    let top = HARMONIC_ORDERS[HARMONIC_ORDERS.len() - 1] * f_hz;
    if top >= fs / 2.0 {
        return Err(SignalError::BadOption {
            option: "frequency",
            reason: format!(
                "{top} Hz (3 f) is not below the Nyquist frequency {} Hz: sample at more than {} Hz",
                fs / 2.0,
                2.0 * top
            ),
        });
    }
    Ok(())
}

/// The samples and whole sub-harmonic periods [`harmonics`] fits of a
/// record of `len` samples, or its refusal of fewer than 4 periods.
fn check_length(len: usize, fs: f64, f_hz: f64) -> Result<(usize, usize), SignalError> {
    let (n, periods) = whole_periods(len, fs, 0.5 * f_hz);
    if periods < 4 {
        return Err(SignalError::BadOption {
            option: "samples",
            reason: format!(
                "{len} samples at {fs} Hz hold {periods} periods of f/2 = {} Hz; at least 4 are needed",
                0.5 * f_hz
            ),
        });
    }
    Ok((n, periods))
}

/// The excitation frequency of the record, Hz, between `band_hz.0` and
/// `band_hz.1`: the Welch PSD's highest bin there, refined by a scan within
/// one bin either side, in steps of a quarter of the record's resolution
/// `1/T`, for the largest fitted fundamental, then a golden-section search
/// around the best step for the frequency whose joint fit of
/// [`HARMONIC_ORDERS`] leaves the least residual (the single-component
/// maximum is biased by the other harmonics; the joint fit's residual is
/// zero at the true frequency of a signal made of them).
pub fn find_fundamental(x: &[f64], fs: f64, band_hz: (f64, f64)) -> Result<f64, SignalError> {
    check(x, fs)?;
    let segment =
        (fs.round() as usize).next_power_of_two().max(256).min(x.len().next_power_of_two() / 2).max(16);
    let psd = welch(x, fs, &WelchOptions { segment_length: segment, ..Default::default() })?;
    let df = fs / segment as f64;
    let peak = psd
        .frequency_hz
        .iter()
        .zip(&psd.density)
        .filter(|(f, _)| **f >= band_hz.0 && **f <= band_hz.1)
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map(|(f, _)| *f)
        .ok_or_else(|| SignalError::BadOption {
            option: "frequency",
            reason: format!("no PSD bin between {} Hz and {} Hz at {fs} Hz", band_hz.0, band_hz.1),
        })?;
    let residual = |f: f64| {
        let (n, _) = whole_periods(x.len(), fs, 0.5 * f);
        fit(x, fs, f, &HARMONIC_ORDERS, n.max(2)).1
    };
    let step = 0.25 * fs / x.len() as f64;
    let steps = (df / step).ceil() as i64;
    let fundamental = |f: f64| {
        let (n, _) = whole_periods(x.len(), fs, f);
        fit(x, fs, f, &[1.0], n.max(2)).0[0].amplitude
    };
    let best = (-steps..=steps)
        .map(|i| peak + i as f64 * step)
        .filter(|f| *f > 0.0 && 3.0 * f < fs / 2.0)
        .map(|f| (f, fundamental(f)))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map_or(peak, |(f, _)| f);
    // Golden section for the least residual (written with -residual, the
    // quantity it maximises).
    let amplitude = |f: f64| -residual(f);
    let (mut lo, mut hi) = (best - step, best + step);
    let r = (5f64.sqrt() - 1.0) / 2.0;
    let (mut c, mut d) = (hi - r * (hi - lo), lo + r * (hi - lo));
    let (mut fc, mut fd) = (amplitude(c), amplitude(d));
    for _ in 0..60 {
        if fc > fd {
            hi = d;
            d = c;
            fd = fc;
            c = hi - r * (hi - lo);
            fc = amplitude(c);
        } else {
            lo = c;
            c = d;
            fc = fd;
            d = lo + r * (hi - lo);
            fd = amplitude(d);
        }
        if hi - lo < 1e-8 * peak {
            break;
        }
    }
    Ok(0.5 * (lo + hi))
}

/// CMV, RMV and the harmonics of a drum's vertical acceleration `x` at `fs`
/// (Hz); `f_hz` the excitation frequency, or None to find it
/// ([`find_fundamental`] in [`FUNDAMENTAL_SEARCH_HZ`]).
pub fn compaction_values(x: &[f64], fs: f64, f_hz: Option<f64>) -> Result<CompactionValues, SignalError> {
    let (f, found) = match f_hz {
        Some(f) => (f, false),
        None => (find_fundamental(x, fs, FUNDAMENTAL_SEARCH_HZ)?, true),
    };
    let (harmonics, periods) = harmonics(x, fs, f)?;
    Ok(values_of(f, found, harmonics, periods))
}

/// CMV and RMV from the fitted components at fundamental `f` (Hz).
fn values_of(f: f64, found: bool, harmonics: Vec<Harmonic>, periods: usize) -> CompactionValues {
    let amp = |h: f64| harmonics.iter().find(|c| c.order == h).map_or(0.0, |c| c.amplitude);
    let (a_f, a_2f, a_half_f) = (amp(1.0), amp(2.0), amp(0.5));
    let ratio = |a: f64| if a_f > 0.0 { a / a_f } else { 0.0 };
    CompactionValues {
        fundamental_hz: f,
        fundamental_found: found,
        cmv: CMV_CONSTANT * ratio(a_2f),
        rmv: ratio(a_half_f),
        a_f,
        a_2f,
        a_half_f,
        harmonics,
        periods,
    }
}

/// The drum's operating mode, named by [`DrumMode::named`] (the one rule,
/// for a simulated run, `ridelab_study::compaction`, and a measured one,
/// [`crate::drum_contact`]; each states what it observes). Declared in the
/// order the modes were introduced, so that `mode as u8`, a study point's
/// `mode_index`, stays the same: contact 0, partial uplift 1, double jump 2,
/// rocking 3, chaotic 4, periodic 5.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DrumMode {
    /// The drum never leaves the soil. A soil that cannot let go of the drum
    /// (bilateral) is always in this mode: where a real soil would let the
    /// drum lift off, it pulls (goes into tension) instead.
    Contact,
    /// The drum leaves the soil once a cycle, periodically (period 1).
    PartialUplift,
    /// Period doubling: the drum jumps every other cycle (period 2).
    DoubleJump,
    /// The drum's halves lift off in turn.
    Rocking,
    /// The drum leaves the soil with no period of 1 to
    /// [`crate::poincare::MAX_PERIOD`] cycles.
    Chaotic,
    /// The drum leaves the soil on a periodic orbit of 3 to
    /// [`crate::poincare::MAX_PERIOD`] cycles (the period is reported
    /// beside the mode; period 4 is the second doubling).
    Periodic,
}

/// What a drum's mode is named from ([`DrumMode::named`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DrumObservation {
    /// The soil law can let go of the drum: a unilateral soil, or a
    /// measured (real) soil. A bilateral soil cannot, and no lift-off mode
    /// is named for it.
    pub soil_can_lift: bool,
    /// At some sample the drum was off the soil (some soil element that can
    /// lift carried no load).
    pub lift_seen: bool,
    /// Of the samples with some soil element off, more than half have
    /// exactly one off: two or more elements that can lift, lifting in
    /// turn (never seen in one channel).
    pub halves_in_turn: bool,
    /// The period of the Poincaré section, excitation cycles
    /// ([`crate::poincare::period_test`]).
    pub period: Option<u32>,
}

impl DrumMode {
    /// Every mode, in declared order (`mode as u8` is its index).
    pub const ALL: [DrumMode; 6] = [
        DrumMode::Contact,
        DrumMode::PartialUplift,
        DrumMode::DoubleJump,
        DrumMode::Rocking,
        DrumMode::Chaotic,
        DrumMode::Periodic,
    ];

    /// The naming rule of [`DrumMode::named`], in words (part of each
    /// report's `rule`).
    pub const RULE: &'static str = "contact if the drum never leaves the soil (always on a bilateral soil, which pulls where a real soil would let go); rocking if, of the samples with some element off the soil, more than half have exactly one off; else by the period P of the Poincare points (the smallest P of 1 to 8 whose median change over P cycles is at most 5 % of the fast part's standard deviation): partial_uplift for P = 1, double_jump for P = 2, periodic for P = 3 to 8, chaotic for none";

    /// The mode of a drum observed as `o` (the rules of [`Self::RULE`], in
    /// this order).
    pub fn named(o: &DrumObservation) -> DrumMode {
        if !o.soil_can_lift || !o.lift_seen {
            DrumMode::Contact
        } else if o.halves_in_turn {
            DrumMode::Rocking
        } else {
            match o.period {
                Some(1) => DrumMode::PartialUplift,
                Some(2) => DrumMode::DoubleJump,
                Some(_) => DrumMode::Periodic,
                None => DrumMode::Chaotic,
            }
        }
    }

    /// The mode's key in JSON (`contact`, `partial_uplift`, ...).
    pub fn key(self) -> &'static str {
        match self {
            DrumMode::Contact => "contact",
            DrumMode::PartialUplift => "partial_uplift",
            DrumMode::DoubleJump => "double_jump",
            DrumMode::Rocking => "rocking",
            DrumMode::Chaotic => "chaotic",
            DrumMode::Periodic => "periodic",
        }
    }

    /// The mode in words.
    pub fn words(self) -> &'static str {
        match self {
            DrumMode::Contact => "in contact",
            DrumMode::PartialUplift => "partial uplift",
            DrumMode::DoubleJump => "double jump",
            DrumMode::Rocking => "rocking",
            DrumMode::Chaotic => "chaotic",
            DrumMode::Periodic => "periodic",
        }
    }
}

/// Ammann's soil stiffness and the quantities it is computed from
/// ([`ammann_soil_stiffness`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AmmannStiffness {
    /// The drum's displacement amplitude at f, `X = A_f / ω²`, m.
    pub displacement_amplitude_m: f64,
    /// The displacement's phase lag λ behind the eccentric force, rad, in (−π, π].
    pub phase_lag_rad: f64,
    /// `k_B = ω² (m_d + m_e e cos λ / X)`, N/m; None unless the drum is in
    /// contact (the formula assumes it) and `X > 0`.
    pub soil_stiffness_n_per_m: Option<f64>,
}

/// Ammann's `k_B = ω² (m_d + m_e e cos λ / X)` of a drum of mass
/// `drum_mass_kg` (kg) under an eccentric of moment `eccentric_moment_kg_m`
/// (kg m) at `frequency_hz` (Hz), from the fundamental `acceleration` of the
/// drum's vertical acceleration (m/s², up; fitted by [`harmonics`]) and the
/// eccentric force's phase `force_phase_rad` (rad, against
/// `sin(2π f t)` with `t` from the same first sample). The displacement is
/// `−a/ω²`, so its phase is the acceleration's plus π. The one
/// implementation of `k_B`, for simulated and measured drums; `in_contact`
/// is the mode's verdict ([`DrumMode::Contact`]).
pub fn ammann_soil_stiffness(
    frequency_hz: f64,
    drum_mass_kg: f64,
    eccentric_moment_kg_m: f64,
    acceleration: &Harmonic,
    force_phase_rad: f64,
    in_contact: bool,
) -> AmmannStiffness {
    let w = 2.0 * PI * frequency_hz;
    let x = acceleration.amplitude / (w * w);
    let lag = wrap_angle(force_phase_rad - (acceleration.phase_rad + PI));
    let k_b = (in_contact && x > 0.0).then(|| w * w * (drum_mass_kg + eccentric_moment_kg_m * lag.cos() / x));
    AmmannStiffness { displacement_amplitude_m: x, phase_lag_rad: lag, soil_stiffness_n_per_m: k_b }
}

/// `x` wrapped to (−π, π].
fn wrap_angle(x: f64) -> f64 {
    let y = (x + PI).rem_euclid(2.0 * PI) - PI;
    if y <= -PI {
        y + 2.0 * PI
    } else {
        y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The one mode rule: a soil that cannot lift is in contact whatever
    /// else is seen; halves in turn rock; else the period names the mode
    /// (1, 2, 3 to 8, none).
    #[test]
    fn the_mode_follows_what_the_soil_can_do_then_the_period() {
        let o = |can, seen, turn, period| {
            DrumMode::named(&DrumObservation {
                soil_can_lift: can,
                lift_seen: seen,
                halves_in_turn: turn,
                period,
            })
        };
        // A bilateral soil is never lifted: no lift-off mode, whatever the orbit.
        for period in [None, Some(1), Some(2), Some(4)] {
            assert_eq!(o(false, true, true, period), DrumMode::Contact);
        }
        assert_eq!(o(true, false, false, None), DrumMode::Contact);
        assert_eq!(o(true, true, true, Some(1)), DrumMode::Rocking);
        assert_eq!(o(true, true, false, Some(1)), DrumMode::PartialUplift);
        assert_eq!(o(true, true, false, Some(2)), DrumMode::DoubleJump);
        assert_eq!(o(true, true, false, Some(3)), DrumMode::Periodic);
        assert_eq!(o(true, true, false, Some(4)), DrumMode::Periodic);
        assert_eq!(o(true, true, false, None), DrumMode::Chaotic);
    }

    /// A drum of mass m on a spring k without damping, driven by
    /// `F0 sin ωt` below resonance: `x = X sin ωt` in phase, X = F0/(k − mω²),
    /// so a = −ω² X sin ωt (amplitude ω² X, phase π) and k_B = k exactly.
    #[test]
    fn ammann_gives_the_spring_of_an_undamped_drum() {
        // Below resonance: k > m w^2 = 106.6 MN/m.
        let (k, m, me, f) = (200e6, 3000.0, 3.0, 30.0);
        let w = 2.0 * PI * f;
        let x = me * w * w / (k - m * w * w);
        let a = Harmonic { order: 1.0, frequency_hz: f, amplitude: w * w * x, phase_rad: PI };
        let r = ammann_soil_stiffness(f, m, me, &a, 0.0, true);
        assert!((r.soil_stiffness_n_per_m.unwrap() / k - 1.0).abs() < 1e-12);
        assert!(r.phase_lag_rad.abs() < 1e-12 && (r.displacement_amplitude_m / x - 1.0).abs() < 1e-12);
        // Out of contact it is not reported.
        assert_eq!(ammann_soil_stiffness(f, m, me, &a, 0.0, false).soil_stiffness_n_per_m, None);
    }

    fn signal(fs: f64, seconds: f64, f: f64, parts: &[(f64, f64, f64)]) -> Vec<f64> {
        (0..(seconds * fs) as usize)
            .map(|k| {
                let t = k as f64 / fs;
                0.3 + parts.iter().map(|(h, a, p)| a * (2.0 * PI * h * f * t + p).sin()).sum::<f64>()
            })
            .collect()
    }

    #[test]
    fn known_harmonics_give_exact_cmv_and_rmv() {
        // 31.7 Hz at 512 Hz (no whole number of samples a cycle).
        let (fs, f) = (512.0, 31.7);
        let x = signal(fs, 10.0, f, &[(1.0, 40.0, 0.3), (2.0, 6.0, -1.1), (0.5, 8.0, 2.0), (3.0, 1.5, 0.7)]);
        let v = compaction_values(&x, fs, Some(f)).unwrap();
        assert!((v.cmv - 300.0 * 6.0 / 40.0).abs() < 1e-9, "{}", v.cmv);
        assert!((v.rmv - 8.0 / 40.0).abs() < 1e-11, "{}", v.rmv);
        assert!((v.a_f - 40.0).abs() < 1e-9);
        let h1 = v.harmonics.iter().find(|h| h.order == 1.0).unwrap();
        assert!((h1.phase_rad - 0.3).abs() < 1e-10);
        let h15 = v.harmonics.iter().find(|h| h.order == 1.5).unwrap();
        assert!(h15.amplitude < 1e-9);
    }

    #[test]
    fn the_fundamental_is_found_between_20_and_60_hz() {
        let (fs, f) = (1000.0, 33.37);
        let x = signal(fs, 4.0, f, &[(1.0, 30.0, 0.0), (2.0, 3.0, 0.5)]);
        let v = compaction_values(&x, fs, None).unwrap();
        assert!(v.fundamental_found);
        assert!((v.fundamental_hz - f).abs() < 1e-6, "{}", v.fundamental_hz);
        assert!((v.cmv - 30.0).abs() < 1e-4, "{}", v.cmv);
    }

    #[test]
    fn bad_input_is_refused() {
        let x = vec![0.0; 100];
        assert!(matches!(harmonics(&x, 512.0, 30.0), Err(SignalError::BadOption { option: "samples", .. })));
        assert!(matches!(
            harmonics(&vec![0.0; 10_000], 150.0, 30.0),
            Err(SignalError::BadOption { option: "frequency", .. })
        ));
        assert!(matches!(
            harmonics(&[0.0, f64::NAN], 512.0, 30.0),
            Err(SignalError::NonFinite { index: 1, .. })
        ));
    }
}

#[cfg(test)]
mod streaming_tests {
    use super::*;

    /// `HarmonicStream` fits what `harmonics` fits on the record held whole,
    /// bit for bit, at every length around the whole sub-harmonic periods,
    /// and refuses what it refuses with the same error.
    #[test]
    fn the_streamed_fit_is_the_whole_one() {
        let (fs, f) = (512.0, 31.7);
        let x: Vec<f64> = (0..4000)
            .map(|k| {
                let t = k as f64 / fs;
                0.3 + 40.0 * (2.0 * PI * f * t).sin() + 8.0 * (PI * f * t + 2.0).sin() + (k as f64).sqrt()
            })
            .collect();
        let mut stream = HarmonicStream::new(fs, f);
        for (k, &v) in x.iter().enumerate() {
            stream.push(v);
            let whole = harmonics(&x[..=k], fs, f);
            match (stream.finish(), whole) {
                (Ok(a), Ok(b)) => assert_eq!(a, b, "{} samples", k + 1),
                (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string()),
                (a, b) => panic!("{} samples: {a:?} vs {b:?}", k + 1),
            }
        }
        let mut high = HarmonicStream::new(fs, 120.0);
        x.iter().for_each(|v| high.push(*v));
        assert_eq!(high.finish().unwrap_err().to_string(), harmonics(&x, fs, 120.0).unwrap_err().to_string());
        let mut bad = HarmonicStream::new(fs, f);
        x.iter().chain(&[f64::NAN]).for_each(|v| bad.push(*v));
        assert!(matches!(bad.finish(), Err(SignalError::NonFinite { index: 4000, .. })));
    }

    /// A stream that shares another's Gram matrix fits its own signal as a
    /// stream of its own does, bit for bit, at every length; alone, or with
    /// a stream of other sample times, it is refused.
    #[test]
    fn a_stream_sharing_the_gram_matrix_fits_as_its_own() {
        let (fs, f) = (512.0, 31.7);
        let signal = |k: usize, a: f64| {
            let t = k as f64 / fs;
            a * (2.0 * PI * f * t).sin() + 3.0 * (PI * f * t + 1.0).cos() + 0.01 * k as f64
        };
        let (mut first, mut own, mut shared) =
            (HarmonicStream::new(fs, f), HarmonicStream::new(fs, f), HarmonicStream::new_sharing_gram(fs, f));
        for k in 0..3000 {
            first.push(signal(k, 40.0));
            own.push(signal(k, -7.0));
            shared.push(signal(k, -7.0));
            match (own.finish(), shared.finish_with_gram_of(&first)) {
                (Ok(a), Ok(b)) => assert_eq!(a, b, "{} samples", k + 1),
                (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string()),
                (a, b) => panic!("{} samples: {a:?} vs {b:?}", k + 1),
            }
        }
        assert!(matches!(shared.finish(), Err(SignalError::BadOption { option: "gram", .. })));
        let mut other = HarmonicStream::new(fs, f);
        other.push(1.0);
        assert!(matches!(
            shared.finish_with_gram_of(&other),
            Err(SignalError::BadOption { option: "gram", .. })
        ));
    }
}
