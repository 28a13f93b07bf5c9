//! Welch's averaged-periodogram estimate of a one-sided power spectral density.

use realfft::RealFftPlanner;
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
pub fn welch(samples: &[f64], sample_rate_hz: f64, opts: &WelchOptions) -> Result<Psd, SignalError> {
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
    if let Some((index, &value)) = samples.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(SignalError::NonFinite { index, value });
    }
    if samples.len() < n {
        return Err(SignalError::TooShort { len: samples.len(), segment_length: n });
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

    let mut planner = RealFftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(n);
    let mut input = fft.make_input_vec();
    let mut spectrum = fft.make_output_vec();
    let mut scratch = fft.make_scratch_vec();
    let bins = n / 2 + 1;
    let mut acc = vec![0.0; bins];
    let mut segments = 0usize;
    let mut start = 0usize;
    while start + n <= samples.len() {
        let seg = &samples[start..start + n];
        let mean = match opts.detrend {
            Detrend::Mean => seg.iter().sum::<f64>() / n as f64,
            Detrend::None => 0.0,
        };
        for ((dst, &x), &w) in input.iter_mut().zip(seg).zip(&window) {
            *dst = (x - mean) * w;
        }
        fft.process_with_scratch(&mut input, &mut spectrum, &mut scratch).map_err(|e| {
            SignalError::BadOption { option: "segment_length", reason: format!("FFT failed: {e}") }
        })?;
        for (a, c) in acc.iter_mut().zip(&spectrum) {
            *a += c.norm_sqr();
        }
        segments += 1;
        start += step;
    }
    let scale = 1.0 / (segments as f64 * sample_rate_hz * window_power);
    let df = sample_rate_hz / n as f64;
    let density = acc
        .iter()
        .enumerate()
        .map(|(k, &a)| {
            let one_sided = if k == 0 || (n % 2 == 0 && k == n / 2) { 1.0 } else { 2.0 };
            a * scale * one_sided
        })
        .collect();
    let frequency_hz = (0..bins).map(|k| k as f64 * df).collect();
    Ok(Psd { frequency_hz, density })
}
