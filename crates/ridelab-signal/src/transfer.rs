//! The transfer function between two channels by Welch's method: the H1
//! estimate `H(f) = G_xy(f) / G_xx(f)` and the coherence
//! `γ²(f) = |G_xy|² / (G_xx G_yy)`, from periodic-Hann segments with 50 %
//! overlap and each segment's mean removed (the window's scaling cancels).
//! `x` is the input (e.g. a seat's floor), `y` the output (the seat).

use crate::SignalError;
use realfft::num_complex::Complex64;
use realfft::RealFftPlanner;
use serde::{Deserialize, Serialize};

/// A transfer function estimate, one value per frequency bin.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Transfer {
    /// Bin frequencies, Hz (0 to fs/2).
    pub frequency_hz: Vec<f64>,
    /// `|H1|`, in y's unit per x's unit.
    pub magnitude: Vec<f64>,
    /// `arg H1`, rad.
    pub phase_rad: Vec<f64>,
    /// Coherence `γ²`, 0..1.
    pub coherence: Vec<f64>,
    /// The input's auto-spectrum `G_xx` relative to its largest bin, 0..1
    /// (where it is near 0 the estimate has no input to rest on).
    pub input_relative: Vec<f64>,
}

/// The H1 estimate from `x` to `y` (same length, at `fs` Hz) with segments of
/// `segment_length` samples (at least 16, at most the record).
pub fn transfer_h1(x: &[f64], y: &[f64], fs: f64, segment_length: usize) -> Result<Transfer, SignalError> {
    if !(fs.is_finite() && fs > 0.0) {
        return Err(SignalError::BadSampleRate(fs));
    }
    if x.len() != y.len() {
        return Err(SignalError::BadOption {
            option: "y",
            reason: format!("{} samples against {} of the input", y.len(), x.len()),
        });
    }
    let m = segment_length;
    if m < 16 || m > x.len() {
        return Err(SignalError::TooShort { len: x.len(), segment_length: m });
    }
    for s in [x, y] {
        if let Some((index, &value)) = s.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(SignalError::NonFinite { index, value });
        }
    }
    let window: Vec<f64> =
        (0..m).map(|n| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * n as f64 / m as f64).cos()).collect();
    let fft = RealFftPlanner::<f64>::new().plan_fft_forward(m);
    let bins = m / 2 + 1;
    let (mut gxx, mut gyy) = (vec![0.0; bins], vec![0.0; bins]);
    let mut gxy = vec![Complex64::new(0.0, 0.0); bins];
    let (mut bx, mut by) = (fft.make_input_vec(), fft.make_input_vec());
    let (mut sx, mut sy) = (fft.make_output_vec(), fft.make_output_vec());
    let step = m / 2;
    let mut start = 0;
    let fft_err =
        |e: realfft::FftError| SignalError::BadOption { option: "samples", reason: format!("FFT: {e}") };
    while start + m <= x.len() {
        for (buf, src) in [(&mut bx, x), (&mut by, y)] {
            let seg = &src[start..start + m];
            let mean = seg.iter().sum::<f64>() / m as f64;
            for ((b, v), w) in buf.iter_mut().zip(seg).zip(&window) {
                *b = (v - mean) * w;
            }
        }
        fft.process(&mut bx, &mut sx).map_err(fft_err)?;
        fft.process(&mut by, &mut sy).map_err(fft_err)?;
        for k in 0..bins {
            gxx[k] += sx[k].norm_sqr();
            gyy[k] += sy[k].norm_sqr();
            gxy[k] += sx[k].conj() * sy[k];
        }
        start += step;
    }
    let mut t = Transfer::default();
    let gxx_max = gxx.iter().copied().fold(0.0, f64::max);
    for k in 0..bins {
        let h = if gxx[k] > 0.0 { gxy[k] / gxx[k] } else { Complex64::new(0.0, 0.0) };
        t.frequency_hz.push(k as f64 * fs / m as f64);
        t.magnitude.push(h.norm());
        t.phase_rad.push(h.arg());
        let den = gxx[k] * gyy[k];
        t.coherence.push(if den > 0.0 { gxy[k].norm_sqr() / den } else { 0.0 });
        t.input_relative.push(if gxx_max > 0.0 { gxx[k] / gxx_max } else { 0.0 });
    }
    Ok(t)
}
