//! One-third-octave band r.m.s. spectra computed from a PSD.

use serde::Serialize;

use crate::Psd;

/// One one-third-octave band of a spectrum.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ThirdOctaveBand {
    /// Band number `n` (centre `10^(n/10)` Hz; 0 is 1 Hz, 20 is 100 Hz).
    pub band: i32,
    /// Nominal (ISO 266 preferred) centre frequency, in Hz.
    pub nominal_hz: f64,
    /// Exact centre frequency `10^(n/10)`, in Hz.
    pub centre_hz: f64,
    /// Lower band edge `centre · 10^(-1/20)`, in Hz.
    pub lower_hz: f64,
    /// Upper band edge `centre · 10^(1/20)`, in Hz.
    pub upper_hz: f64,
    /// r.m.s. value of the signal in the band, in the unit of the signal.
    pub rms: f64,
}

/// Nominal (ISO 266 R10 preferred) frequency of one-third-octave band `n`, in Hz.
pub fn nominal_third_octave_hz(n: i32) -> f64 {
    const MANTISSA: [f64; 10] = [1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0];
    let decade = n.div_euclid(10);
    let idx = n.rem_euclid(10) as usize;
    MANTISSA[idx] * 10f64.powi(decade)
}

/// Band r.m.s. values for bands `first..=last` from a one-sided PSD.
///
/// Each PSD bin `k` is taken to cover `[f_k - Δf/2, f_k + Δf/2]` with constant density; a bin
/// straddling a band edge contributes the overlapping fraction. Bands lying wholly beyond the
/// PSD's frequency range get an r.m.s. of 0. An empty PSD gives zeros.
pub fn third_octave_bands(psd: &Psd, first: i32, last: i32) -> Vec<ThirdOctaveBand> {
    let df = psd.resolution_hz();
    (first..=last)
        .map(|n| {
            let centre = 10f64.powf(n as f64 / 10.0);
            let lower = centre * 10f64.powf(-0.05);
            let upper = centre * 10f64.powf(0.05);
            let mut power = 0.0;
            if df > 0.0 {
                for (&f, &d) in psd.frequency_hz.iter().zip(&psd.density) {
                    let lo = (f - 0.5 * df).max(0.0);
                    let hi = f + 0.5 * df;
                    let overlap = hi.min(upper) - lo.max(lower);
                    if overlap > 0.0 {
                        power += d * overlap;
                    }
                }
            }
            ThirdOctaveBand {
                band: n,
                nominal_hz: nominal_third_octave_hz(n),
                centre_hz: centre,
                lower_hz: lower,
                upper_hz: upper,
                rms: power.max(0.0).sqrt(),
            }
        })
        .collect()
}
