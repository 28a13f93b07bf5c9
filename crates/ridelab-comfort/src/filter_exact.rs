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

use realfft::num_complex::Complex64;
use realfft::RealFftPlanner;

use crate::{ComfortError, Weighting};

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
    kernel: Vec<Complex64>,
    fwd: std::sync::Arc<dyn realfft::RealToComplex<f64>>,
    inv: std::sync::Arc<dyn realfft::ComplexToReal<f64>>,
    buf: Vec<f64>,
    spec: Vec<Complex64>,
    out_buf: Vec<f64>,
    scratch_f: Vec<Complex64>,
    scratch_i: Vec<Complex64>,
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
    pub fn new(sample_rate_hz: f64, weighting: Weighting) -> Result<Self, ComfortError> {
        weighting.check_sample_rate(sample_rate_hz)?;
        let stages = weighting.stages();
        let gain = weighting.parameters().k;
        Ok(Self::with_response(sample_rate_hz, weighting.slowest_decay_per_s(), |f| {
            stages.iter().fold(Complex64::new(gain, 0.0), |acc, st| acc * st.response(f))
        }))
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
        let tail = ((sample_rate_hz * (1e9f64).ln() / slowest_decay_per_s).ceil() as usize).max(1);
        let m = (2 * tail).max(4096).next_power_of_two();
        let block = m - tail;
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
        let mut planner = RealFftPlanner::<f64>::new();
        let fwd = planner.plan_fft_forward(m);
        let inv = planner.plan_fft_inverse(m);
        Self {
            tail,
            m,
            block,
            kernel,
            buf: fwd.make_input_vec(),
            spec: fwd.make_output_vec(),
            out_buf: inv.make_output_vec(),
            scratch_f: fwd.make_scratch_vec(),
            scratch_i: inv.make_scratch_vec(),
            fwd,
            inv,
            history: vec![0.0; tail],
            current: Vec::with_capacity(block),
        }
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
        self.buf.iter_mut().for_each(|v| *v = 0.0);
        self.buf[..tail].copy_from_slice(&self.history);
        self.buf[tail..tail + count].copy_from_slice(&self.current);
        self.fwd.process_with_scratch(&mut self.buf, &mut self.spec, &mut self.scratch_f).map_err(fft_err)?;
        for (c, k) in self.spec.iter_mut().zip(&self.kernel) {
            *c *= *k;
        }
        self.spec[0].im = 0.0;
        self.spec[m / 2].im = 0.0;
        self.inv
            .process_with_scratch(&mut self.spec, &mut self.out_buf, &mut self.scratch_i)
            .map_err(fft_err)?;
        let scale = 1.0 / m as f64;
        out.extend(self.out_buf[tail..tail + count].iter().map(|v| v * scale));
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
