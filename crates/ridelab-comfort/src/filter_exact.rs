//! Exact realisation of a weighting in the frequency domain.
//!
//! The analog response `W(j 2π f)` (magnitude **and** phase) is sampled on the `M`-point DFT
//! grid and applied by overlap-save: blocks of `M - L` new samples are transformed together
//! with the `L` samples before them (zeros before the record: the filter starts from rest,
//! like the IIR realisation), multiplied by the sampled response and transformed back, and
//! only the last `M - L` outputs are kept. `L = ⌈fs · ln(10⁹) / σ_min⌉`, with `σ_min` (1/s) the
//! slowest decay rate of the weighting's poles, is the length over which the analog impulse
//! response decays by 10⁹; `M` is the power of two `≥ max(2L, 4096)`. The result is the
//! linear (not circular) convolution of the record with the analog weighting's impulse
//! response, up to the part of it beyond `L` (time aliasing of the sampled response and its
//! wrap inside a block; against a single FFT of the whole zero-padded record the outputs
//! differ by a few 10⁻⁸ of the signal). At the Nyquist bin, which must stay real, `|W|` is
//! used. Sampling the (not band-limited) analog response up to fs/2 makes the realised
//! impulse response slightly acausal: a pulse is preceded by ringing that is 10⁻⁵ of the
//! response's peak 2 s ahead of it at 512 Hz (Wk; measured in `tests/sine_response.rs`).

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use realfft::num_complex::Complex64;

use crate::{ComfortError, Weighting};

/// The longest FFT (samples) of an exact realisation: 2^24, a kernel
/// and buffers of some 0.5 GB. Its length is twice the weighting's
/// history at the sample rate (the slowest pole's decay to 1e-9), so the
/// bound is a highest sample rate: about 719 kHz for Wk, 144 kHz for Wf.
/// Above it the memory grew without a word (10 MHz took 17 GB for Wf).
pub const MAX_EXACT_FFT_LEN: u64 = 1 << 24;

/// The factor the history decays by: the slowest pole's `exp(-decay t)` to 1e-9.
const HISTORY_DECAY: f64 = 1e9;

/// The history (samples) an exact realisation keeps at `sample_rate_hz`
/// for a response whose slowest pole decays at `decay` (1/s).
fn history_len(sample_rate_hz: f64, decay: f64) -> usize {
    ((sample_rate_hz * HISTORY_DECAY.ln() / decay).ceil() as usize).max(1)
}

/// The FFT length of that realisation (as u64, saturating: it is checked
/// against [`MAX_EXACT_FFT_LEN`] before anything is allocated).
fn fft_len(sample_rate_hz: f64, decay: f64) -> u64 {
    (history_len(sample_rate_hz, decay) as u64)
        .saturating_mul(2)
        .max(4096)
        .checked_next_power_of_two()
        .unwrap_or(u64::MAX)
}

/// Weights `samples` (taken at `sample_rate_hz`, Hz) with the exact analog weighting.
/// The same as pushing the record through an [`ExactWeightingStream`].
pub fn weight_exact(
    samples: &[f64],
    sample_rate_hz: f64,
    weighting: Weighting,
) -> Result<Vec<f64>, ComfortError> {
    let mut f = ExactWeightingStream::new(sample_rate_hz, weighting)?;
    let mut out = Vec::with_capacity(samples.len());
    for &x in samples {
        f.push(x, &mut out)?;
    }
    f.finish(&mut out)?;
    Ok(out)
}

/// The exact weighting applied block by block, for records that are not held in memory.
///
/// Input samples are collected into blocks of `M - L` (see the module docs); each full
/// block is filtered together with the `L` samples before it and its `M - L` outputs are
/// appended to the caller's vector, so outputs lag the input by up to one block
/// (`M - L` samples, 8 s for Wk at 512 Hz). [`ExactWeightingStream::finish`] filters the
/// last, partial block. Memory is `O(M)`; the outputs equal [`weight_exact`] of the whole
/// record bit for bit (it is the same code path).
pub struct ExactWeightingStream {
    tail: usize,
    m: usize,
    block: usize,
    /// The sampled response and the FFT plans: shared by every stream of
    /// the same weighting and sample rate ([`Realisation::of`]).
    realisation: Arc<Realisation>,
    /// The `tail` input samples before the current block (zeros before the record).
    history: Vec<f64>,
    /// Input samples of the current block.
    current: Vec<f64>,
}

impl std::fmt::Debug for ExactWeightingStream {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ExactWeightingStream")
            .field("fft_length", &self.m)
            .field("history", &self.tail)
            .field("block", &self.block)
            .finish()
    }
}

impl ExactWeightingStream {
    /// A filter at rest for samples at `sample_rate_hz` (Hz).
    ///
    /// The sampled response and the FFT plans are made once per weighting
    /// and sample rate in a process and shared (a design study's runs all
    /// use the same ones); the outputs are those of a fresh realisation,
    /// bit for bit.
    pub fn new(sample_rate_hz: f64, weighting: Weighting) -> Result<Self, ComfortError> {
        weighting.check_sample_rate(sample_rate_hz)?;
        let decay = weighting.slowest_decay_per_s();
        let kernel = fft_len(sample_rate_hz, decay);
        if kernel > MAX_EXACT_FFT_LEN {
            return Err(ComfortError::SampleRateTooHigh {
                weighting,
                sample_rate_hz,
                kernel,
                limit: MAX_EXACT_FFT_LEN,
                maximum_hz: (MAX_EXACT_FFT_LEN / 2) as f64 * decay / HISTORY_DECAY.ln(),
            });
        }
        Ok(Self::from_realisation(Realisation::of(sample_rate_hz, weighting)))
    }

    /// The same realisation of any stable analog response `response(f)` (`f`
    /// in Hz) whose slowest pole decays at `slowest_decay_per_s` (1/s, > 0):
    /// the module's method with that decay rate setting the history `L`.
    /// Used for ISO 2631-5's seat-to-spine transfer function. The caller
    /// checks that `sample_rate_hz` suits the response.
    pub fn with_response(
        sample_rate_hz: f64,
        slowest_decay_per_s: f64,
        response: impl Fn(f64) -> Complex64,
    ) -> Self {
        Self::from_realisation(Arc::new(Realisation::new(sample_rate_hz, slowest_decay_per_s, response)))
    }

    /// A stream at rest on a realisation.
    fn from_realisation(r: Arc<Realisation>) -> Self {
        let (tail, m) = (r.tail, r.m);
        let block = m - tail;
        Self { tail, m, block, realisation: r, history: vec![0.0; tail], current: Vec::with_capacity(block) }
    }

    /// Adds one input sample; when a block is full its outputs are appended to `out`.
    pub fn push(&mut self, x: f64, out: &mut Vec<f64>) -> Result<(), ComfortError> {
        self.current.push(x);
        if self.current.len() == self.block {
            self.flush(out)?;
        }
        Ok(())
    }

    /// Filters the remaining partial block and appends its outputs to `out`.
    pub fn finish(&mut self, out: &mut Vec<f64>) -> Result<(), ComfortError> {
        if !self.current.is_empty() {
            self.flush(out)?;
        }
        Ok(())
    }

    fn flush(&mut self, out: &mut Vec<f64>) -> Result<(), ComfortError> {
        let (tail, m) = (self.tail, self.m);
        let count = self.current.len();
        let fft_err =
            |e: realfft::FftError| ComfortError::BadOption { option: "samples", reason: format!("FFT: {e}") };
        let r = &*self.realisation;
        FLUSH_BUFFERS.with(|cell| {
            let mut all = cell.borrow_mut();
            let i = match all.iter().position(|(len, _)| *len == m) {
                Some(i) => i,
                None => {
                    all.push((m, FlushBuffers::new(r)));
                    all.len() - 1
                }
            };
            let b = &mut all[i].1;
            b.buf.iter_mut().for_each(|v| *v = 0.0);
            b.buf[..tail].copy_from_slice(&self.history);
            b.buf[tail..tail + count].copy_from_slice(&self.current);
            r.fwd.process_with_scratch(&mut b.buf, &mut b.spec, &mut b.scratch_f).map_err(fft_err)?;
            for (c, k) in b.spec.iter_mut().zip(&r.kernel) {
                *c *= *k;
            }
            b.spec[0].im = 0.0;
            b.spec[m / 2].im = 0.0;
            r.inv.process_with_scratch(&mut b.spec, &mut b.out_buf, &mut b.scratch_i).map_err(fft_err)?;
            let scale = 1.0 / m as f64;
            out.extend(b.out_buf[tail..tail + count].iter().map(|v| v * scale));
            Ok::<_, ComfortError>(())
        })?;
        // New history: the last `tail` samples of history ++ current (block >= tail).
        if count >= tail {
            self.history.copy_from_slice(&self.current[count - tail..]);
        } else {
            self.history.copy_within(count.., 0);
            self.history[tail - count..].copy_from_slice(&self.current);
        }
        self.current.clear();
        Ok(())
    }
}

/// The work arrays of a block's transforms at one FFT length: every
/// field is written before it is read in a flush, so the streams of a
/// thread share them (per length, [`FLUSH_BUFFERS`]) instead of each
/// holding its own (about 2 MB for Wf at 512 Hz).
struct FlushBuffers {
    buf: Vec<f64>,
    spec: Vec<Complex64>,
    out_buf: Vec<f64>,
    scratch_f: Vec<Complex64>,
    scratch_i: Vec<Complex64>,
}

impl FlushBuffers {
    fn new(r: &Realisation) -> Self {
        Self {
            buf: r.fwd.make_input_vec(),
            spec: r.fwd.make_output_vec(),
            out_buf: r.inv.make_output_vec(),
            scratch_f: r.fwd.make_scratch_vec(),
            scratch_i: r.inv.make_scratch_vec(),
        }
    }
}

thread_local! {
    /// This thread's [`FlushBuffers`], by FFT length.
    static FLUSH_BUFFERS: std::cell::RefCell<Vec<(usize, FlushBuffers)>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// What a stream of one weighting at one sample rate needs besides its
/// buffers: the history length `L`, the FFT length `M`, the analog response
/// sampled on the `M`-point grid, and the FFT plans (module docs).
struct Realisation {
    tail: usize,
    m: usize,
    kernel: Vec<Complex64>,
    fwd: Arc<dyn realfft::RealToComplex<f64>>,
    inv: Arc<dyn realfft::ComplexToReal<f64>>,
}

/// Realisations already made in this process, by (sample rate's bits, weighting).
type RealisationCache = Mutex<HashMap<(u64, Weighting), Arc<Realisation>>>;

static REALISATIONS: std::sync::OnceLock<RealisationCache> = std::sync::OnceLock::new();

impl Realisation {
    /// The module's method for `response(f)` whose slowest pole decays at
    /// `slowest_decay_per_s` (1/s).
    fn new(sample_rate_hz: f64, slowest_decay_per_s: f64, response: impl Fn(f64) -> Complex64) -> Self {
        let tail = history_len(sample_rate_hz, slowest_decay_per_s);
        let m = (2 * tail).max(4096).next_power_of_two();
        let df = sample_rate_hz / m as f64;
        let kernel: Vec<Complex64> = (0..=m / 2)
            .map(|k| {
                let w = response(k as f64 * df);
                if k == 0 || k == m / 2 {
                    Complex64::new(w.norm(), 0.0)
                } else {
                    w
                }
            })
            .collect();
        let fwd = ridelab_signal::fft_plans::forward(m);
        let inv = ridelab_signal::fft_plans::inverse(m);
        Self { tail, m, kernel, fwd, inv }
    }

    /// The realisation of `weighting` at `sample_rate_hz` (a checked rate),
    /// made at the first call with these two and shared after.
    fn of(sample_rate_hz: f64, weighting: Weighting) -> Arc<Self> {
        let cache = REALISATIONS.get_or_init(Default::default);
        let key = (sample_rate_hz.to_bits(), weighting);
        if let Some(r) = cache.lock().unwrap_or_else(|p| p.into_inner()).get(&key) {
            return Arc::clone(r);
        }
        // Made outside the lock: two threads may both make one, and the
        // second insert keeps an identical copy.
        let stages = weighting.stages();
        let gain = weighting.parameters().k;
        let r = Arc::new(Self::new(sample_rate_hz, weighting.slowest_decay_per_s(), |f| {
            stages.iter().fold(Complex64::new(gain, 0.0), |acc, st| acc * st.response(f))
        }));
        cache.lock().unwrap_or_else(|p| p.into_inner()).entry(key).or_insert_with(|| Arc::clone(&r));
        r
    }
}

#[cfg(test)]
mod tests {
    /// A sample rate whose realisation would exceed the FFT bound is
    /// refused before anything is allocated (10 MHz took 17 GB for Wf and
    /// did not end); the highest rate the error names is within the bound.
    #[test]
    fn a_sample_rate_too_high_for_the_exact_kernel_is_refused() {
        let Err(e) = super::ExactWeightingStream::new(1e7, Weighting::Wf) else { panic!("not refused") };
        let ComfortError::SampleRateTooHigh { maximum_hz, kernel, limit, .. } = e else { panic!("{e}") };
        assert!(kernel > limit && limit == super::MAX_EXACT_FFT_LEN, "{kernel} {limit}");
        let decay = Weighting::Wf.slowest_decay_per_s();
        assert!(super::fft_len(maximum_hz * (1.0 - 1e-9), decay) <= limit);
        assert!(super::fft_len(maximum_hz * 1.01, decay) > limit);
    }

    use super::*;

    /// A stream on the shared realisation (the second `new` of a weighting
    /// and rate) gives the outputs of one made afresh from the analog
    /// response, bit for bit, and both streams share one realisation.
    #[test]
    fn shared_realisation_equals_a_fresh_one() {
        let fs = 512.0;
        let x: Vec<f64> = (0..20_000).map(|k| (0.37 * k as f64).sin() + 0.1 * (k % 7) as f64).collect();
        for w in [Weighting::Wk, Weighting::We, Weighting::Wf] {
            let stages = w.stages();
            let gain = w.parameters().k;
            let mut fresh = ExactWeightingStream::with_response(fs, w.slowest_decay_per_s(), |f| {
                stages.iter().fold(Complex64::new(gain, 0.0), |acc, st| acc * st.response(f))
            });
            let first = ExactWeightingStream::new(fs, w).unwrap();
            let mut shared = ExactWeightingStream::new(fs, w).unwrap();
            assert!(Arc::ptr_eq(&first.realisation, &shared.realisation), "{w:?}: one realisation");
            let (mut a, mut b) = (Vec::new(), Vec::new());
            for &v in &x {
                fresh.push(v, &mut a).unwrap();
                shared.push(v, &mut b).unwrap();
            }
            fresh.finish(&mut a).unwrap();
            shared.finish(&mut b).unwrap();
            assert_eq!(a.len(), x.len());
            assert!(a.iter().zip(&b).all(|(p, q)| p.to_bits() == q.to_bits()), "{w:?}: same bits");
        }
    }
}
