//! Welch's averaged-periodogram estimate of a one-sided power spectral density.

use serde::{Deserialize, Serialize};

use crate::SignalError;

/// Window applied to each segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Window {
    /// Periodic (DFT-even) Hann window, `w[n] = 0.5 - 0.5 cos(2πn/N)`.
    #[default]
    Hann,
    /// No window (all ones).
    Rectangular,
}

/// Detrending applied to each segment before windowing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Detrend {
    /// Subtract the segment mean (the density then integrates to the variance).
    #[default]
    Mean,
    /// Leave the segment as it is.
    None,
}

/// Options of [`welch`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WelchOptions {
    /// Segment length, in samples (any length ≥ 2; powers of two are fastest). Default 4096.
    pub segment_length: usize,
    /// Overlap of consecutive segments as a fraction of the segment length, in `[0, 1)`.
    /// Default 0.5.
    pub overlap: f64,
    /// Window applied to each segment. Default Hann.
    pub window: Window,
    /// Detrending of each segment. Default: mean removed.
    pub detrend: Detrend,
}

impl Default for WelchOptions {
    fn default() -> Self {
        Self { segment_length: 4096, overlap: 0.5, window: Window::Hann, detrend: Detrend::Mean }
    }
}

/// A one-sided power spectral density.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Psd {
    /// Bin frequencies, in Hz, from 0 to the Nyquist frequency in steps of `fs / segment_length`.
    pub frequency_hz: Vec<f64>,
    /// One-sided density at each bin, in unit²/Hz (unit of the signal squared per hertz).
    pub density: Vec<f64>,
}

impl Psd {
    /// Bin spacing, in Hz (0 for fewer than two bins).
    pub fn resolution_hz(&self) -> f64 {
        if self.frequency_hz.len() < 2 {
            0.0
        } else {
            self.frequency_hz[1] - self.frequency_hz[0]
        }
    }

    /// Mean square of the signal, in unit²: `Σ density · Δf` (Parseval).
    pub fn total_power(&self) -> f64 {
        self.density.iter().sum::<f64>() * self.resolution_hz()
    }
}

/// Welch PSD of `samples` taken at `sample_rate_hz` (Hz).
///
/// The record is cut into segments of `opts.segment_length` samples advancing by
/// `segment_length - round(overlap · segment_length)`; samples after the last full segment
/// are not used. Each segment is detrended, windowed and transformed (realfft); the density
/// is `2 |X_k|² / (fs · Σ w²)` averaged over segments (not doubled at DC and Nyquist).
/// The same as pushing every sample into a [`WelchAccumulator`] and finishing it.
pub fn welch(samples: &[f64], sample_rate_hz: f64, opts: &WelchOptions) -> Result<Psd, SignalError> {
    let mut acc = WelchAccumulator::new(sample_rate_hz, opts)?;
    if let Some((index, &value)) = samples.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(SignalError::NonFinite { index, value });
    }
    for &x in samples {
        acc.push(x)?;
    }
    acc.finish()
}

/// Welch's estimate accumulated segment by segment, for records that are not held in
/// memory: it keeps one segment of samples, the window and the running sum of the
/// periodograms (memory `O(segment_length)`, independent of the record length). The
/// result of [`WelchAccumulator::finish`] equals [`welch`] of the whole record, bit for bit.
pub struct WelchAccumulator {
    n: usize,
    step: usize,
    sample_rate_hz: f64,
    detrend: Detrend,
    window: Vec<f64>,
    window_power: f64,
    fft: std::sync::Arc<dyn realfft::RealToComplex<f64>>,
    input: Vec<f64>,
    spectrum: Vec<realfft::num_complex::Complex64>,
    scratch: Vec<realfft::num_complex::Complex64>,
    acc: Vec<f64>,
    segments: usize,
    /// Samples from the start of the next segment on.
    pending: Vec<f64>,
    /// Samples pushed so far.
    count: usize,
}

impl std::fmt::Debug for WelchAccumulator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WelchAccumulator")
            .field("segment_length", &self.n)
            .field("step", &self.step)
            .field("segments", &self.segments)
            .field("samples", &self.count)
            .finish()
    }
}

impl WelchAccumulator {
    /// An empty accumulator for samples at `sample_rate_hz` (Hz) with `opts`.
    pub fn new(sample_rate_hz: f64, opts: &WelchOptions) -> Result<Self, SignalError> {
        if !(sample_rate_hz.is_finite() && sample_rate_hz > 0.0) {
            return Err(SignalError::BadSampleRate(sample_rate_hz));
        }
        let n = opts.segment_length;
        if n < 2 {
            return Err(SignalError::BadOption {
                option: "segment_length",
                reason: format!("must be at least 2, got {n}"),
            });
        }
        if !(opts.overlap.is_finite() && (0.0..1.0).contains(&opts.overlap)) {
            return Err(SignalError::BadOption {
                option: "overlap",
                reason: format!("must lie in [0, 1), got {}", opts.overlap),
            });
        }
        let overlap_samples = (opts.overlap * n as f64).round() as usize;
        let step = (n - overlap_samples.min(n - 1)).max(1);
        let window: Vec<f64> = match opts.window {
            Window::Hann => {
                (0..n).map(|i| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / n as f64).cos()).collect()
            }
            Window::Rectangular => vec![1.0; n],
        };
        let window_power: f64 = window.iter().map(|w| w * w).sum();
        let fft = crate::fft_plans::forward(n);
        let input = fft.make_input_vec();
        let spectrum = fft.make_output_vec();
        let scratch = fft.make_scratch_vec();
        Ok(Self {
            n,
            step,
            sample_rate_hz,
            detrend: opts.detrend,
            window,
            window_power,
            fft,
            input,
            spectrum,
            scratch,
            acc: vec![0.0; n / 2 + 1],
            segments: 0,
            pending: Vec::with_capacity(n),
            count: 0,
        })
    }

    /// Adds one sample; a full segment is transformed and added at once.
    pub fn push(&mut self, x: f64) -> Result<(), SignalError> {
        if !x.is_finite() {
            return Err(SignalError::NonFinite { index: self.count, value: x });
        }
        self.count += 1;
        self.pending.push(x);
        if self.pending.len() == self.n {
            self.segment()?;
            let drop = self.step.min(self.n);
            self.pending.drain(..drop);
        }
        Ok(())
    }

    fn segment(&mut self) -> Result<(), SignalError> {
        let n = self.n;
        let seg = &self.pending[..n];
        let mean = match self.detrend {
            Detrend::Mean => seg.iter().sum::<f64>() / n as f64,
            Detrend::None => 0.0,
        };
        for ((dst, &x), &w) in self.input.iter_mut().zip(seg).zip(&self.window) {
            *dst = (x - mean) * w;
        }
        self.fft.process_with_scratch(&mut self.input, &mut self.spectrum, &mut self.scratch).map_err(
            |e| SignalError::BadOption { option: "segment_length", reason: format!("FFT failed: {e}") },
        )?;
        for (a, c) in self.acc.iter_mut().zip(&self.spectrum) {
            *a += c.norm_sqr();
        }
        self.segments += 1;
        Ok(())
    }

    /// Samples pushed so far.
    pub fn samples(&self) -> usize {
        self.count
    }

    /// The PSD of the samples pushed so far (full segments only).
    pub fn finish(&self) -> Result<Psd, SignalError> {
        let n = self.n;
        if self.segments == 0 {
            return Err(SignalError::TooShort { len: self.count, segment_length: n });
        }
        let scale = 1.0 / (self.segments as f64 * self.sample_rate_hz * self.window_power);
        let df = self.sample_rate_hz / n as f64;
        let density = self
            .acc
            .iter()
            .enumerate()
            .map(|(k, &a)| {
                let one_sided = if k == 0 || (n % 2 == 0 && k == n / 2) { 1.0 } else { 2.0 };
                a * scale * one_sided
            })
            .collect();
        let frequency_hz = (0..self.acc.len()).map(|k| k as f64 * df).collect();
        Ok(Psd { frequency_hz, density })
    }
}
