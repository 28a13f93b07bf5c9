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
pub fn weight_exact(
    samples: &[f64],
    sample_rate_hz: f64,
    weighting: Weighting,
) -> Result<Vec<f64>, ComfortError> {
    weighting.check_sample_rate(sample_rate_hz)?;
    let n = samples.len();
    if n == 0 {
        return Ok(Vec::new());
    }
    let tail = ((sample_rate_hz * (1e9f64).ln() / weighting.slowest_decay_per_s()).ceil() as usize).max(1);
    let m = (2 * tail).max(4096).next_power_of_two();
    let block = m - tail;

    let stages = weighting.stages();
    let gain = weighting.parameters().k;
    let df = sample_rate_hz / m as f64;
    let kernel: Vec<Complex64> = (0..=m / 2)
        .map(|k| {
            let w = stages.iter().fold(Complex64::new(gain, 0.0), |acc, st| acc * st.response(k as f64 * df));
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
    let mut buf = fwd.make_input_vec();
    let mut spec = fwd.make_output_vec();
    let mut out_buf = inv.make_output_vec();
    let mut scratch_f = fwd.make_scratch_vec();
    let mut scratch_i = inv.make_scratch_vec();
    let fft_err =
        |e: realfft::FftError| ComfortError::BadOption { option: "samples", reason: format!("FFT: {e}") };
    let scale = 1.0 / m as f64;
    let mut out = Vec::with_capacity(n);
    let mut start = 0;
    while start < n {
        let count = block.min(n - start);
        buf.iter_mut().for_each(|v| *v = 0.0);
        // History: the `tail` samples before `start` (zeros before the record).
        let hist_from = start.saturating_sub(tail);
        let hist = &samples[hist_from..start];
        buf[tail - hist.len()..tail].copy_from_slice(hist);
        buf[tail..tail + count].copy_from_slice(&samples[start..start + count]);
        fwd.process_with_scratch(&mut buf, &mut spec, &mut scratch_f).map_err(fft_err)?;
        for (c, k) in spec.iter_mut().zip(&kernel) {
            *c *= *k;
        }
        spec[0].im = 0.0;
        spec[m / 2].im = 0.0;
        inv.process_with_scratch(&mut spec, &mut out_buf, &mut scratch_i).map_err(fft_err)?;
        out.extend(out_buf[tail..tail + count].iter().map(|v| v * scale));
        start += count;
    }
    Ok(out)
}
