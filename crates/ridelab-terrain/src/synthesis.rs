//! Generation of random two-track profiles: Gaussian white noise, indexed by
//! sample position, shaped by a fixed FIR filter.
//!
//! # Method
//! Samples sit at `x_i = i*dx` (i integer, `dx` = `spacing_m`). Each sample
//! index `i` owns a pair of independent standard normal numbers
//! `(w1[i], w2[i])`, drawn by Box-Muller from two 64-bit words at a fixed
//! position (`4*(i + 2^62)` 32-bit words) of a ChaCha8 stream (rand_chacha:
//! portable, checked against reference vectors) keyed by the seed. The noise
//! is therefore a function of `(seed, i)` alone. The profile is the
//! convolution `z = h * w` with a symmetric FIR kernel `h` of `M + 1` taps
//! designed from the target PSD (below); the convolution is computed by
//! overlap-save FFT blocks whose boundaries are fixed multiples of the block
//! length in the global index. Every output sample thus comes from the same
//! inputs through the same arithmetic whatever range is requested: the
//! elevation at `x` does not depend on the requested length, a run
//! generating `[0, 500]` m sees the same numbers as a 10 km file, and memory
//! is linear in the length. The FFTs use rustfft's scalar planner (no
//! run-time choice of SIMD code paths), so the result does not depend on the
//! CPU's features either. Across platforms the random stream is identical;
//! the elevations can differ in the last bits only where the C library's
//! `ln`, `sin`, `cos` (Box-Muller, FFT twiddles) do. A different spacing or
//! band gives a different (statistically equivalent) terrain. Generation is
//! sequential (no thread-count dependence).
//!
//! Why this method: the result is an exactly Gaussian, stationary process
//! (not periodic, unlike an inverse FFT of one record, and without the
//! Rayleigh-amplitude/phase-only compromise of a fixed harmonic sum), whose
//! cost is `O(L log M)` rather than `O(L * harmonics)`.
//!
//! # Kernel design
//! The kernel length `M` (a power of two) covers at least
//! [`KERNEL_WAVELENGTHS`] of the longest wavelength `1/n_min`, so the
//! frequency grid step `dn = 1/(M dx)` is at most `n_min/10`. On that grid
//! the two-sided PSD is averaged over each bin,
//! `S_k = (1/dn) * integral over bin k of G_d(|n|)/2 dn` (exact power-law
//! integrals), and `H_k = sqrt(S_k/dx)`; `h` is the inverse DFT of `H_k`
//! (real, even, centred). The discrete process then has
//! `Var z = sum h^2 = sum_k S_k dn = integral of G_d over the band` exactly,
//! and its PSD equals the bin average of `G_d` at the grid frequencies.
//!
//! Two tracks: with coherency `rho_k` ([`crate::coherence`]),
//! `z_L = h * w1` and `z_R = h_c * w1 + h_s * w2` with `H_c = rho H` and
//! `H_s = sqrt(1 - rho^2) H`, so both tracks have PSD `G_d` and the cross
//! spectrum is `rho G_d`. Independent tracks use `rho = 0`; identical
//! tracks copy the left one. The scale multiplies the finished elevations
//! ([`crate::Profile::scaled`]), exactly as when a CSV profile is read back.

use crate::coherence::Coherence;
use crate::spec::TerrainSpec;
use crate::spectrum::PowerLawPsd;
use crate::{Profile, TerrainError};
use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlannerScalar};
use std::sync::Arc;

/// Minimum kernel length in longest wavelengths `1/n_min`.
pub const KERNEL_WAVELENGTHS: f64 = 10.0;

/// Largest FIR kernel, samples (about 400 MB of working memory beyond it).
pub const MAX_KERNEL_SAMPLES: usize = 1 << 23;

/// Largest profile generated at once, samples.
pub const MAX_PROFILE_SAMPLES: usize = 1 << 30;

/// Generates `spec` covering at least `[start_m, end_m]` (m).
///
/// The samples are at `x = i * spacing_m` for `i` from
/// `floor(start_m/spacing_m)` to `floor(end_m/spacing_m) + 1` (one sample
/// beyond `end_m`); a profile
/// generated for `[0, L]` is the same, sample for sample and bit for bit,
/// as the first samples of one generated for `[0, L']`, `L' > L`. Flat
/// terrain gives a two-sample zero profile over `[start_m, end_m]`.
pub fn generate(spec: &TerrainSpec, start_m: f64, end_m: f64) -> Result<Profile, TerrainError> {
    spec.validate()?;
    if !(start_m.is_finite() && end_m.is_finite() && start_m < end_m) {
        return Err(TerrainError::spec(
            "terrain range",
            format!("need finite start < end, got {start_m} .. {end_m} m"),
        ));
    }
    let Some(psd) = spec.psd() else {
        return Profile::flat(start_m, end_m);
    };
    let dx = spec.spacing_m;
    // One sample beyond the end, so that every x <= end_m has a segment to
    // its right (the slope at a sample is the right segment's): look-ups then
    // equal those of any longer profile.
    let (fi0, fi1) = ((start_m / dx).floor(), (end_m / dx).floor() + 1.0);
    if fi0.abs() > 2f64.powi(52) || fi1.abs() > 2f64.powi(52) || fi1 - fi0 + 1.0 > MAX_PROFILE_SAMPLES as f64
    {
        return Err(TerrainError::spec(
            "terrain range",
            format!(
                "{start_m} .. {end_m} m at spacing {dx} m needs {} samples; the limit is {MAX_PROFILE_SAMPLES}",
                fi1 - fi0 + 1.0
            ),
        ));
    }
    let (mut i0, mut i1) = (fi0 as i64, fi1 as i64);
    while i0 as f64 * dx > start_m {
        i0 -= 1;
    }
    while i1 as f64 * dx <= end_m {
        i1 += 1;
    }
    let synth = Synthesizer::new(&psd, &spec.coherence, dx, spec.seed)?;
    let (left, right) = synth.samples(i0, i1);
    let profile = if i0 == 0 {
        Profile::uniform(0.0, dx, left, right)?
    } else {
        Profile::new((i0..=i1).map(|i| i as f64 * dx).collect(), left, right)?
    };
    profile.scaled(spec.scale)
}

/// Two-track coupling in the frequency domain.
enum Kernels {
    /// Both tracks filtered by `H` (independent), or the right one a copy.
    Same { h: Vec<f64>, identical: bool },
    /// Correlated: `H`, `rho H`, `sqrt(1-rho^2) H`.
    Mixed { h: Vec<f64>, hc: Vec<f64>, hs: Vec<f64> },
}

/// A prepared generator: kernels, FFT plans and the seeded noise source.
pub struct Synthesizer {
    seed: u64,
    /// Kernel half-length, samples.
    half: usize,
    /// FFT length.
    nfft: usize,
    /// Output samples per block.
    block: usize,
    kernels: Kernels,
    fwd: Arc<dyn Fft<f64>>,
    inv: Arc<dyn Fft<f64>>,
}

impl Synthesizer {
    /// Designs the kernels of `psd` (checked against the spacing `dx_m`, m)
    /// and `coherence`, for the noise stream of `seed`.
    pub fn new(psd: &PowerLawPsd, coherence: &Coherence, dx_m: f64, seed: u64) -> Result<Self, TerrainError> {
        psd.validate()?;
        psd.band.check_spacing(dx_m)?;
        coherence.validate()?;
        let need = (KERNEL_WAVELENGTHS / (psd.band.n_min * dx_m)).ceil();
        if need > MAX_KERNEL_SAMPLES as f64 {
            return Err(TerrainError::spec(
                "terrain band (--terrain-band / band_cycles_per_m)",
                format!(
                    "n_min = {} cycle/m at spacing {dx_m} m needs a shaping filter of {need} samples \
                     (limit {MAX_KERNEL_SAMPLES}); raise n_min or the spacing",
                    psd.band.n_min
                ),
            ));
        }
        let m = (need as usize).next_power_of_two().max(16);
        let nfft = 4 * m;
        let mut planner = FftPlannerScalar::<f64>::new();
        let fwd = planner.plan_fft_forward(nfft);
        let inv = planner.plan_fft_inverse(nfft);

        // Bin-averaged two-sided PSD on the M-point grid and its coherency.
        let dn = 1.0 / (m as f64 * dx_m);
        let half = m / 2;
        let mut amp = vec![0.0; m];
        let mut rho = vec![0.0; m];
        for k in 0..=half {
            let f = k as f64 * dn;
            let s = if k == 0 {
                psd.integral_m2(0.0, 0.5 * dn) / dn
            } else if k == half {
                psd.integral_m2(f - 0.5 * dn, f) / dn
            } else {
                0.5 * psd.integral_m2(f - 0.5 * dn, f + 0.5 * dn) / dn
            };
            let a = (s / dx_m).sqrt();
            let r = coherence.coherency(f, psd.waviness);
            amp[k] = a;
            rho[k] = r;
            if k > 0 && k < half {
                amp[m - k] = a;
                rho[m - k] = r;
            }
        }
        let inv_m = planner.plan_fft_inverse(m);
        let design = |gain: &dyn Fn(usize) -> f64| -> Vec<f64> {
            let mut hk: Vec<Complex64> = (0..m).map(|k| Complex64::new(amp[k] * gain(k), 0.0)).collect();
            inv_m.process(&mut hk);
            let mut taps = vec![Complex64::new(0.0, 0.0); nfft];
            for j in 0..=half {
                let v = hk[j].re / m as f64;
                let v = if j == half { 0.5 * v } else { v };
                taps[j] = Complex64::new(v, 0.0);
                if j > 0 {
                    taps[nfft - j] = Complex64::new(v, 0.0);
                }
            }
            fwd.process(&mut taps);
            taps.iter().map(|c| c.re / nfft as f64).collect()
        };
        let kernels = match coherence {
            Coherence::Independent => Kernels::Same { h: design(&|_| 1.0), identical: false },
            Coherence::Identical => Kernels::Same { h: design(&|_| 1.0), identical: true },
            Coherence::Isotropic { .. } => Kernels::Mixed {
                h: design(&|_| 1.0),
                hc: design(&|k| rho[k]),
                hs: design(&|k| (1.0 - rho[k] * rho[k]).max(0.0).sqrt()),
            },
        };
        Ok(Synthesizer { seed, half, nfft, block: nfft - m, kernels, fwd, inv })
    }

    /// Output samples per overlap-save block (block `b` holds indices
    /// `b*len .. (b+1)*len`).
    pub fn block_len(&self) -> usize {
        self.block
    }

    /// Left and right elevations (m, unscaled) at indices `i0..=i1`.
    pub fn samples(&self, i0: i64, i1: i64) -> (Vec<f64>, Vec<f64>) {
        let n = (i1 - i0 + 1).max(0) as usize;
        let (mut left, mut right) = (Vec::with_capacity(n), Vec::with_capacity(n));
        let blen = self.block as i64;
        let mut buf = vec![Complex64::new(0.0, 0.0); self.nfft];
        let mut rng = ChaCha8Rng::from_seed(key(self.seed));
        for b in i0.div_euclid(blen)..=i1.div_euclid(blen) {
            self.block_into(b, &mut rng, &mut buf);
            let start = b * blen;
            let lo = (i0 - start).max(0) as usize;
            let hi = ((i1 - start).min(blen - 1)) as usize;
            for c in &buf[self.half + lo..=self.half + hi] {
                left.push(c.re);
                right.push(c.im);
            }
        }
        if matches!(self.kernels, Kernels::Same { identical: true, .. }) {
            right.clone_from(&left);
        }
        (left, right)
    }

    /// Fills `buf` with block `b`'s filtered noise; outputs at `half..half+block`.
    fn block_into(&self, b: i64, rng: &mut ChaCha8Rng, buf: &mut [Complex64]) {
        let g0 = b * self.block as i64 - self.half as i64;
        rng.set_word_pos(word_pos(g0));
        for c in buf.iter_mut() {
            *c = normal_pair(rng);
        }
        self.fwd.process(buf);
        match &self.kernels {
            Kernels::Same { h, .. } => {
                for (c, g) in buf.iter_mut().zip(h) {
                    *c *= *g;
                }
            }
            Kernels::Mixed { h, hc, hs } => {
                let n = self.nfft;
                let i = Complex64::new(0.0, 1.0);
                for k in 0..=n / 2 {
                    let j = (n - k) % n;
                    let (xk, xj) = (buf[k], buf[j]);
                    let w1k = 0.5 * (xk + xj.conj());
                    let w2k = -0.5 * i * (xk - xj.conj());
                    let zk = h[k] * w1k + i * (hc[k] * w1k + hs[k] * w2k);
                    let (w1j, w2j) = (w1k.conj(), w2k.conj());
                    let zj = h[j] * w1j + i * (hc[j] * w1j + hs[j] * w2j);
                    buf[k] = zk;
                    buf[j] = zj;
                }
            }
        }
        self.inv.process(buf);
    }
}

/// The ChaCha8 key of a seed: the seed's 8 little-endian bytes, then a
/// fixed 24-byte domain tag.
fn key(seed: u64) -> [u8; 32] {
    let mut k = [0u8; 32];
    k[..8].copy_from_slice(&seed.to_le_bytes());
    k[8..].copy_from_slice(b"ridelab-terrain-noise-v1");
    k
}

/// Stream position (32-bit words) of sample index `i`'s two 64-bit words.
fn word_pos(i: i64) -> u128 {
    ((i as i128 + (1i128 << 62)) as u128) * 4
}

/// Two independent standard normal numbers from two 64-bit words (Box-Muller).
fn normal_pair(rng: &mut ChaCha8Rng) -> Complex64 {
    const TWO_M53: f64 = 1.0 / (1u64 << 53) as f64;
    let u1 = ((rng.next_u64() >> 11) as f64 + 0.5) * TWO_M53;
    let u2 = (rng.next_u64() >> 11) as f64 * TWO_M53;
    let r = (-2.0 * u1.ln()).sqrt();
    let (s, c) = (2.0 * std::f64::consts::PI * u2).sin_cos();
    Complex64::new(r * c, r * s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectrum::Band;

    #[test]
    fn noise_depends_on_index_only() {
        let mut a = ChaCha8Rng::from_seed(key(7));
        let mut b = ChaCha8Rng::from_seed(key(7));
        a.set_word_pos(word_pos(-5));
        let seq: Vec<_> = (0..10).map(|_| normal_pair(&mut a)).collect();
        b.set_word_pos(word_pos(-1));
        assert_eq!(normal_pair(&mut b), seq[4]);
    }

    #[test]
    fn blocks_join_seamlessly() {
        // A range straddling block boundaries equals the blocks generated one by one.
        let psd = PowerLawPsd::new(1e-4, 2.0, Band::new(0.5, 4.0).unwrap()).unwrap();
        let s = Synthesizer::new(&psd, &Coherence::Isotropic { track_width_m: 1.0 }, 0.1, 3).unwrap();
        let bl = s.block_len() as i64;
        let (l, r) = s.samples(-bl - 3, 2 * bl + 5);
        let (l2, r2) = s.samples(bl - 2, bl + 2);
        let off = ((bl - 2) - (-bl - 3)) as usize;
        assert_eq!(&l[off..off + 5], &l2[..]);
        assert_eq!(&r[off..off + 5], &r2[..]);
    }
}
