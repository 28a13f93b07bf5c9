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
//! overlap-save FFT blocks whose boundaries are fixed in the global index:
//! block `b` holds the `M` outputs `-M/2 + b*M .. M/2 + b*M` (`b = 0` the
//! central block around `x = 0`), each from a `2M`-point FFT
//! ([`Synthesizer::block_of`]). Each block reads the noise of its outputs
//! and `M/2` samples either side; when a profile is generated whole, the `M`
//! noise samples two neighbouring blocks share are carried over, not drawn
//! again (the same numbers). Every output sample thus comes from the same
//! inputs through the same arithmetic whatever range is requested: the
//! elevation at `x` does not depend on the requested length, a run
//! generating `[0, 500]` m sees the same numbers as a 10 km file, and one
//! block can be generated alone ([`Synthesizer::block`]), which is how a run
//! reads its terrain window by window ([`crate::window`]) in memory that does
//! not depend on the length. A whole profile's memory is linear in its length.
//!
//! The FFTs use one `M`-point plan of rustfft's scalar planner (no run-time
//! choice of SIMD code paths); the `2M`-point transforms are one radix-2
//! decimation step over it with phase factors from a
//! two-level table (`e^{ia} e^{ib}`, within a few ulp), and the inverse is
//! the forward transform between two swaps of real and imaginary parts. The
//! result therefore does not depend on the CPU's features: rustfft's SSE
//! planner needs SSE4.1 at run time (not in the x86_64 baseline, so another
//! machine could fall back to different arithmetic), and realfft builds on
//! rustfft's detecting planner (AVX with FMA, SSE4.1 or scalar by CPU), so
//! neither is used. Across platforms the random stream is identical; the
//! elevations can differ in the last bits only where the C library's `ln`,
//! `sin`, `cos` (Box-Muller, phase factors, the plan's twiddles) do,
//! including variants the C library itself selects by CPU (glibc's FMA
//! variants). A different spacing or band gives a different (statistically
//! equivalent) terrain. Generation is sequential (no thread-count
//! dependence).
//!
//! Why this method: the result is an exactly Gaussian, stationary process
//! (not periodic, unlike an inverse FFT of one record, and without the
//! Rayleigh-amplitude/phase-only compromise of a fixed harmonic sum), whose
//! cost is `O(L log M)` rather than `O(L * harmonics)`, plus a fixed cost of
//! a few `M`-point FFTs (the kernel design) and one central block.
//!
//! # Kernel design
//! The kernel length `M` (a power of two) covers at least
//! [`KERNEL_WAVELENGTHS`] of the longest wavelength `1/n_min`, so the
//! frequency grid step `dn = 1/(M dx)` is at most `n_min/10`. On that grid
//! the two-sided PSD is averaged over each bin,
//! `S_k = (1/dn) * integral over bin k of G_d(|n|)/2 dn` (exact power-law
//! integrals), and `H_k = sqrt(S_k/dx)`; `h` is the inverse DFT of `H_k`
//! (real, even, centred; taps `h_j`, `|j| <= M/2`, the two end taps
//! halved). The discrete process then has
//! `Var z = sum h^2 = sum_k S_k dn = integral of G_d over the band` exactly,
//! and its PSD equals the bin average of `G_d` at the grid frequencies.
//!
//! The blocks need the taps' spectrum `G_q` on the `2M` grid, the even bins
//! of the `4M` grid. Writing `q = 4p + s`, `G_{4p+s}` is the `M`-point
//! DFT of the taps times `e^{-2 pi i j s/(4M)}`, folded modulo `M`: for
//! `s = 0` the fold is `h` itself, so `G_{4p} = H_p` exactly; `s = 2` (and
//! `s = 1`) are the DFTs of Hermitian sequences (real), computed together as
//! the real and imaginary part of one complex `M`-point FFT. A kernel thus
//! costs two `M`-point FFTs (the taps of two kernels share one).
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
    let Some((synth, i0, i1)) = index_range(spec, start_m, end_m, true)? else {
        return Profile::flat(start_m, end_m);
    };
    let dx = spec.spacing_m;
    let (left, right) = synth.samples(i0, i1);
    let profile = if i0 == 0 {
        Profile::uniform(0.0, dx, left, right)?
    } else {
        Profile::new((i0..=i1).map(|i| i as f64 * dx).collect(), left, right)?
    };
    profile.scaled(spec.scale)
}

/// The generator of `spec` and the sample indices `i0..=i1` that cover
/// `[start_m, end_m]` as [`generate`] defines them (None: flat terrain).
/// `whole`: the samples will be held at once, so their number is limited
/// to [`MAX_PROFILE_SAMPLES`].
pub(crate) fn index_range(
    spec: &TerrainSpec,
    start_m: f64,
    end_m: f64,
    whole: bool,
) -> Result<Option<(Synthesizer, i64, i64)>, TerrainError> {
    spec.validate()?;
    if !(start_m.is_finite() && end_m.is_finite() && start_m < end_m) {
        return Err(TerrainError::spec(
            "terrain range",
            format!("need finite start < end, got {start_m} .. {end_m} m"),
        ));
    }
    let Some(psd) = spec.psd() else {
        return Ok(None);
    };
    let dx = spec.spacing_m;
    // One sample beyond the end, so that every x <= end_m has a segment to
    // its right (the slope at a sample is the right segment's): look-ups then
    // equal those of any longer profile.
    let (fi0, fi1) = ((start_m / dx).floor(), (end_m / dx).floor() + 1.0);
    let too_many = whole && fi1 - fi0 + 1.0 > MAX_PROFILE_SAMPLES as f64;
    if fi0.abs() > 2f64.powi(52) || fi1.abs() > 2f64.powi(52) || too_many {
        return Err(TerrainError::spec(
            "terrain range",
            format!(
                "{start_m} .. {end_m} m at spacing {dx} m needs {} samples; the limit is {}",
                fi1 - fi0 + 1.0,
                if whole { MAX_PROFILE_SAMPLES as f64 } else { 2f64.powi(52) }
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
    Ok(Some((synth, i0, i1)))
}

/// The kernel length `M` (samples, a power of two, at least 16) of `psd`
/// at spacing `dx_m` (m): at least [`KERNEL_WAVELENGTHS`] of the longest
/// wavelength. Errors when the spectrum or spacing is invalid or `M` would
/// exceed [`MAX_KERNEL_SAMPLES`].
pub fn kernel_len(psd: &PowerLawPsd, dx_m: f64) -> Result<usize, TerrainError> {
    psd.validate()?;
    psd.band.check_spacing(dx_m)?;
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
    Ok((need as usize).next_power_of_two().max(16))
}

/// Two-track coupling in the frequency domain: each kernel's spectrum on the
/// `2M` grid (the even bins of the `4M` grid), divided by `4M`; a block's
/// filter multiplies by 2 (exact) for the scaling `1/(2M)` of its
/// unnormalised inverse FFT.
enum Kernels {
    /// Both tracks filtered by `H` (independent), or the right one a copy.
    Same { h: Vec<f64>, identical: bool },
    /// Correlated: `H`, `rho H`, `sqrt(1-rho^2) H`.
    Mixed { h: Vec<f64>, hc: Vec<f64>, hs: Vec<f64> },
}

/// A prepared generator: kernels, FFT plans and the seeded noise source.
pub struct Synthesizer {
    seed: u64,
    /// Kernel length `M` (a power of two), samples; the taps span `-M/2..=M/2`.
    m: usize,
    kernels: Kernels,
    /// The M-point FFT and phase factors every transform is built on.
    dft: Dft,
}

impl std::fmt::Debug for Synthesizer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Synthesizer").field("seed", &self.seed).field("m", &self.m).finish_non_exhaustive()
    }
}

impl Synthesizer {
    /// Designs the kernels of `psd` (checked against the spacing `dx_m`, m)
    /// and `coherence`, for the noise stream of `seed`.
    pub fn new(psd: &PowerLawPsd, coherence: &Coherence, dx_m: f64, seed: u64) -> Result<Self, TerrainError> {
        coherence.validate()?;
        let m = kernel_len(psd, dx_m)?;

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
        let dft = Dft::new(m);
        let kernels = match coherence {
            Coherence::Independent | Coherence::Identical => {
                let [h] = dft.spectra([amp]);
                Kernels::Same { h, identical: matches!(coherence, Coherence::Identical) }
            }
            Coherence::Isotropic { .. } => {
                let hc: Vec<f64> = amp.iter().zip(&rho).map(|(a, r)| a * r).collect();
                let hs: Vec<f64> =
                    amp.iter().zip(&rho).map(|(a, r)| a * (1.0 - r * r).max(0.0).sqrt()).collect();
                let [h, hc, hs] = dft.spectra([amp, hc, hs]);
                Kernels::Mixed { h, hc, hs }
            }
        };
        Ok(Synthesizer { seed, m, kernels, dft })
    }

    /// The overlap-save block holding sample index `i`: its first index and
    /// its number of output samples (`M`). The blocks are fixed in the
    /// global index: block `b` starts at `-M/2 + b*M`, and each is filtered
    /// by a `2M`-point FFT.
    pub fn block_of(&self, i: i64) -> (i64, usize) {
        self.bounds(self.block_id(i))
    }

    /// Block number of index `i`: 0 the central block `-M/2 .. M/2`, `b > 0`
    /// the blocks above it, `b < 0` those below.
    pub fn block_id(&self, i: i64) -> i64 {
        let (h, m) = ((self.m / 2) as i64, self.m as i64);
        (i + h).div_euclid(m)
    }

    /// First index and length of block `b`.
    fn bounds(&self, b: i64) -> (i64, usize) {
        let (h, m) = ((self.m / 2) as i64, self.m as i64);
        (-h + b * m, self.m)
    }

    /// The kernel length `M`, samples (a power of two; the block length).
    pub fn kernel_len(&self) -> usize {
        self.m
    }

    /// Whether the right track is a copy of the left one.
    pub fn identical_tracks(&self) -> bool {
        matches!(self.kernels, Kernels::Same { identical: true, .. })
    }

    /// The number of kernels: 3 for correlated tracks, else 1.
    pub fn kernel_count(&self) -> usize {
        match &self.kernels {
            Kernels::Same { .. } => 1,
            Kernels::Mixed { .. } => 3,
        }
    }

    /// Block `b` ([`Synthesizer::block_id`]) alone: its first index and the
    /// left and right elevations (m, unscaled) of its `M` outputs, bit for
    /// bit the samples [`Synthesizer::samples`] gives at those indices.
    pub fn block(&self, b: i64) -> (i64, Vec<f64>, Vec<f64>) {
        let (start, len) = self.bounds(b);
        let (l, r) = self.samples(start, start + len as i64 - 1);
        (start, l, r)
    }

    /// Left and right elevations (m, unscaled) at indices `i0..=i1`.
    pub fn samples(&self, i0: i64, i1: i64) -> (Vec<f64>, Vec<f64>) {
        let n = (i1 - i0 + 1).max(0) as usize;
        let (mut left, mut right) = (Vec::with_capacity(n), Vec::with_capacity(n));
        if n == 0 {
            return (left, right);
        }
        let (m, half) = (self.m, self.m / 2);
        let zero = Complex64::new(0.0, 0.0);
        let mut buf: Vec<Complex64> = Vec::with_capacity(2 * m);
        let mut work = vec![zero; 2 * m];
        let mut scratch = vec![zero; self.dft.fft.get_outofplace_scratch_len()];
        // The noise of the last M window samples of the previous block: the
        // first M of the next one's window.
        let mut carry: Vec<Complex64> = Vec::with_capacity(m);
        let mut rng = ChaCha8Rng::from_seed(key(self.seed));
        for b in self.block_id(i0)..=self.block_id(i1) {
            let (start, len) = self.bounds(b);
            let nfft = len + m;
            buf.resize(nfft, zero);
            let g0 = start - half as i64;
            let reused = carry.len();
            buf[..reused].copy_from_slice(&carry);
            rng.set_word_pos(word_pos(g0 + reused as i64));
            for c in &mut buf[reused..] {
                *c = normal_pair(&mut rng);
            }
            carry.clear();
            carry.extend_from_slice(&buf[nfft - m..]);
            self.filter(&mut buf, &mut work[..nfft], &mut scratch);
            let lo = (i0 - start).max(0) as usize;
            let hi = (i1 - start).min(len as i64 - 1) as usize;
            // `filter` leaves the real and imaginary parts swapped.
            for c in &buf[half + lo..=half + hi] {
                left.push(c.im);
                right.push(c.re);
            }
        }
        if matches!(self.kernels, Kernels::Same { identical: true, .. }) {
            right.clone_from(&left);
        }
        (left, right)
    }

    /// Filters one block's noise window `buf` (`w1 + i w2`, `2M` points) in
    /// place; `work` is as long. The inverse FFT is the forward
    /// one between two swaps of the real and imaginary parts
    /// (`IDFT(x) = swap(DFT(swap(x)))`, exact): the first swap is folded into
    /// the product with the spectrum, the second is left to the caller.
    fn filter(&self, buf: &mut [Complex64], work: &mut [Complex64], scratch: &mut [Complex64]) {
        let n = buf.len();
        self.dft.forward(buf, work, scratch);
        debug_assert_eq!(n, 2 * self.m);
        // The scaling 1/(2M) is 2 times the stored 1/(4M) (exact: a power of 2).
        let sc = 2.0;
        let swap = |c: Complex64| Complex64::new(c.im, c.re);
        match &self.kernels {
            Kernels::Same { h, .. } => {
                for (q, c) in buf.iter_mut().enumerate() {
                    *c = swap(*c * (sc * h[q]));
                }
            }
            Kernels::Mixed { h, hc, hs } => {
                let i = Complex64::new(0.0, 1.0);
                let g = |v: &[f64], k: usize| sc * v[k];
                for k in 0..=n / 2 {
                    let j = (n - k) % n;
                    let (xk, xj) = (buf[k], buf[j]);
                    let w1k = 0.5 * (xk + xj.conj());
                    let w2k = -0.5 * i * (xk - xj.conj());
                    let zk = g(h, k) * w1k + i * (g(hc, k) * w1k + g(hs, k) * w2k);
                    let (w1j, w2j) = (w1k.conj(), w2k.conj());
                    let zj = g(h, j) * w1j + i * (g(hc, j) * w1j + g(hs, j) * w2j);
                    buf[k] = swap(zk);
                    buf[j] = swap(zj);
                }
            }
        }
        self.dft.forward(buf, work, scratch);
    }
}

/// Forward DFTs of `2M` points from one `M`-point plan (rustfft's scalar
/// planner) and the phase factors `e^{-i pi j/(2M)}`, `j = 0..M`.
struct Dft {
    m: usize,
    fft: Arc<dyn Fft<f64>>,
    phase: Vec<Complex64>,
}

impl Dft {
    fn new(m: usize) -> Self {
        let fft = FftPlannerScalar::<f64>::new().plan_fft_forward(m);
        // Two levels, e^{i a} e^{i b}: a few sin/cos, products within 2 ulp.
        let step = -std::f64::consts::PI / (2 * m) as f64;
        let cis = |j: usize| {
            let (s, c) = (step * j as f64).sin_cos();
            Complex64::new(c, s)
        };
        let l = 64.min(m);
        let fine: Vec<Complex64> = (0..l).map(cis).collect();
        let mut phase = Vec::with_capacity(m);
        for a in (0..m).step_by(l) {
            let coarse = cis(a);
            phase.extend(fine.iter().map(|f| coarse * f));
        }
        Dft { m, fft, phase }
    }

    /// `e^{-i pi j/(2M)}` for `j < 2M`: the table rotated by `-i` (exact).
    fn w(&self, j: usize) -> Complex64 {
        let c = self.phase[j & (self.m - 1)];
        if j < self.m {
            c
        } else {
            Complex64::new(c.im, -c.re)
        }
    }

    /// Forward DFT of `buf` (`2M` points) in place, by one decimation-in-time
    /// step over two M-point FFTs; `work` is as long and `scratch` the plan's
    /// out-of-place scratch. One plan serves every block, so its twiddles are
    /// computed once.
    fn forward(&self, buf: &mut [Complex64], work: &mut [Complex64], scratch: &mut [Complex64]) {
        let m = self.m;
        debug_assert_eq!(buf.len(), 2 * m);
        for (q, sub) in work.chunks_exact_mut(m).enumerate() {
            for (k, v) in sub.iter_mut().enumerate() {
                *v = buf[2 * k + q];
            }
        }
        self.fft.process_outofplace_with_scratch(work, buf, scratch);
        // X_k = E_k + w^k O_k, X_{k+M} = E_k - w^k O_k, w = e^{-2 pi i/(2M)}.
        let (e, o) = buf.split_at_mut(m);
        for (k, (e, o)) in e.iter_mut().zip(o.iter_mut()).enumerate() {
            let t = self.w(2 * k) * *o;
            (*e, *o) = (*e + t, *e - t);
        }
    }

    /// The spectra on the `2M` grid (the even bins `G_{2r}` of the `4M`
    /// grid), divided by `4M`, of the kernels whose `M`-grid spectra are
    /// `gains` (real, even).
    ///
    /// `h = IDFT_M(gain)` (real, even; computed as a forward DFT, equal for
    /// an even input), two kernels per complex FFT. The taps are `h_j` for
    /// `|j| < M/2` and `h_{M/2}/2` at `j = +-M/2`. Their spectrum
    /// `G_q = sum_j t_j e^{-2 pi i j q/(4M)}` is real and even; split
    /// `q = 4p + s`: `G_{4p+s}` is the M-point DFT of `t_j e^{-2 pi i j s/(4M)}`
    /// folded modulo M. For `s = 0` the fold is `h` itself, so `G_{4p}` is the
    /// gain exactly; the sequences of `s = 1` and `s = 2` are Hermitian (real
    /// DFTs), so both go into one complex FFT as its real and imaginary part
    /// (only `s = 2` is kept).
    fn spectra<const K: usize>(&self, gains: [Vec<f64>; K]) -> [Vec<f64>; K] {
        let (m, half) = (self.m, self.m / 2);
        let zero = Complex64::new(0.0, 0.0);
        let mut scratch = vec![zero; self.fft.get_inplace_scratch_len()];
        let mut taps: Vec<Vec<f64>> = Vec::with_capacity(K);
        for pair in gains.chunks(2) {
            let mut buf: Vec<Complex64> =
                (0..m).map(|k| Complex64::new(pair[0][k], pair.get(1).map_or(0.0, |g| g[k]))).collect();
            self.fft.process_with_scratch(&mut buf, &mut scratch);
            taps.push(buf.iter().map(|c| c.re / m as f64).collect());
            if pair.len() == 2 {
                taps.push(buf.iter().map(|c| c.im / m as f64).collect());
            }
        }
        let inv4m = 1.0 / (4 * m) as f64;
        let i = Complex64::new(0.0, 1.0);
        let mut out: [Vec<f64>; K] = std::array::from_fn(|_| Vec::new());
        for ((h, gain), g2) in taps.iter().zip(&gains).zip(out.iter_mut()) {
            // y = x_(s=2) + i x_(s=1), indexed modulo M.
            let mut y = vec![zero; m];
            y[0] = Complex64::new(h[0], h[0]);
            for j in 1..half {
                let (p2, p1) = (self.phase[2 * j], self.phase[j]);
                y[j] = h[j] * p2 + i * (h[j] * p1);
                y[m - j] = h[j] * p2.conj() + i * (h[j] * p1.conj());
            }
            // s = 2: e^{-+i pi/2} cancel; s = 1: 2 cos(pi/4) h_{M/2}/2.
            y[half] = Complex64::new(0.0, h[half] * std::f64::consts::FRAC_1_SQRT_2);
            self.fft.process_with_scratch(&mut y, &mut scratch);
            *g2 = vec![0.0; 2 * m];
            for p in 0..m {
                g2[2 * p] = gain[p] * inv4m;
                g2[2 * p + 1] = y[p].re * inv4m;
            }
        }
        out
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
        // A range straddling block boundaries (central/outer and outer/outer,
        // on both sides) equals short ranges around each boundary and a range
        // starting inside a block, bit for bit.
        let psd = PowerLawPsd::new(1e-4, 2.0, Band::new(0.5, 4.0).unwrap()).unwrap();
        for coherence in [Coherence::Isotropic { track_width_m: 1.0 }, Coherence::Independent] {
            let s = Synthesizer::new(&psd, &coherence, 0.1, 3).unwrap();
            let (c0, m) = s.block_of(0);
            assert_eq!(s.block_of(c0 + m as i64 - 1), (c0, m));
            let (o1, l1) = s.block_of(c0 + m as i64);
            assert_eq!((o1, l1), (c0 + m as i64, m));
            let (o2, _) = s.block_of(o1 + l1 as i64);
            let (om, lm) = s.block_of(c0 - 1);
            assert_eq!((om + lm as i64, lm), (c0, m));
            let (om2, lm2) = s.block_of(om - 1);
            assert_eq!(om2 + lm2 as i64, om);
            let (lo, hi) = (om2 + 3, o2 + 5);
            let (l, r) = s.samples(lo, hi);
            assert_eq!(l.len() as i64, hi - lo + 1);
            for (a, b) in
                [(om - 2, om + 2), (c0 - 2, c0 + 2), (o1 - 2, o1 + 2), (o2 - 2, o2 + 2), (c0 + 7, o1 + 9)]
            {
                let (l2, r2) = s.samples(a, b);
                let off = (a - lo) as usize;
                assert_eq!(&l[off..off + l2.len()], &l2[..]);
                assert_eq!(&r[off..off + r2.len()], &r2[..]);
            }
        }
    }

    #[test]
    fn split_transforms_equal_the_planned_ffts() {
        // One decimation step over the M-point plan against rustfft's own
        // 2M-point plan, on noise.
        let m = 256;
        let dft = Dft::new(m);
        let mut rng = ChaCha8Rng::from_seed(key(5));
        for r in [2] {
            let x: Vec<Complex64> = (0..r * m).map(|_| normal_pair(&mut rng)).collect();
            let mut want = x.clone();
            FftPlannerScalar::<f64>::new().plan_fft_forward(r * m).process(&mut want);
            let mut got = x.clone();
            let mut work = vec![Complex64::new(0.0, 0.0); r * m];
            let mut scratch = vec![Complex64::new(0.0, 0.0); dft.fft.get_outofplace_scratch_len()];
            dft.forward(&mut got, &mut work, &mut scratch);
            let scale = ((r * m) as f64).sqrt();
            for (g, w) in got.iter().zip(&want) {
                assert!((g - w).norm() <= 1e-13 * scale, "r = {r}: {g} vs {w}");
            }
        }
    }

    /// The taps of a kernel recomputed directly from its gains on the M grid
    /// (stored exactly at the bins 2p of the 2M grid):
    /// `h_j = (1/M) sum_k A_k cos(2 pi j k/M)` for `|j| <= M/2`, halved at `+-M/2`.
    fn oracle_taps(g2: &[f64]) -> Vec<f64> {
        let m = g2.len() / 2;
        let gain: Vec<f64> = (0..m).map(|p| g2[2 * p] * (4 * m) as f64).collect();
        (0..=m / 2)
            .map(|j| {
                let v: f64 = (0..m)
                    .map(|k| gain[k] * (2.0 * std::f64::consts::PI * ((j * k) % m) as f64 / m as f64).cos())
                    .sum::<f64>()
                    / m as f64;
                if j == m / 2 {
                    0.5 * v
                } else {
                    v
                }
            })
            .collect()
    }

    fn small_synth(coherence: Coherence) -> Synthesizer {
        // n_min 0.5 cycle/m at 0.4 m: a 64-tap kernel.
        let psd = PowerLawPsd::new(1e-3, 2.3, Band::new(0.5, 1.2).unwrap()).unwrap();
        let s = Synthesizer::new(&psd, &coherence, 0.4, 11).unwrap();
        assert_eq!(s.m, 64);
        s
    }

    #[test]
    fn kernel_spectra_equal_the_direct_dft_of_the_taps() {
        let s = small_synth(Coherence::Isotropic { track_width_m: 1.5 });
        let Kernels::Mixed { h, hc, hs } = &s.kernels else { panic!("isotropic") };
        for g2 in [h, hc, hs] {
            // Bin q of the 2M grid is bin 2q of the 4M grid.
            let n = 2 * g2.len();
            let t = oracle_taps(g2);
            let gmax = g2.iter().fold(0.0f64, |a, g| a.max(g.abs()));
            for (q, g) in g2.iter().enumerate() {
                let direct = (t[0]
                    + 2.0
                        * (1..t.len())
                            .map(|j| {
                                t[j] * (2.0 * std::f64::consts::PI * ((2 * j * q) % n) as f64 / n as f64)
                                    .cos()
                            })
                            .sum::<f64>())
                    / n as f64;
                assert!((g - direct).abs() <= 1e-13 * gmax, "bin {q}: {g} vs {direct}");
            }
        }
    }

    /// Direct convolution `sum_j t_j w[i - j]` of the noise at a few indices
    /// in the central and the outer blocks.
    #[test]
    fn samples_equal_the_direct_convolution() {
        for coherence in [Coherence::Independent, Coherence::Isotropic { track_width_m: 1.5 }] {
            let s = small_synth(coherence);
            let (h, hc, hs) = match &s.kernels {
                Kernels::Same { h, .. } => (oracle_taps(h), None, None),
                Kernels::Mixed { h, hc, hs } => {
                    (oracle_taps(h), Some(oracle_taps(hc)), Some(oracle_taps(hs)))
                }
            };
            let mut rng = ChaCha8Rng::from_seed(key(11));
            let mut noise = |i: i64| {
                rng.set_word_pos(word_pos(i));
                normal_pair(&mut rng)
            };
            let (lo, hi) = (-500, 700);
            let (l, r) = s.samples(lo, hi);
            let mut sd = 0.0;
            for j in 0..h.len() {
                sd += if j == 0 { h[0] * h[0] } else { 2.0 * h[j] * h[j] };
            }
            let sd = sd.sqrt();
            for i in [-500, -233, -33, -32, 0, 31, 32, 200, 224, 225, 700] {
                let (mut zl, mut zr) = (0.0, 0.0);
                for j in -32i64..=32 {
                    let w = noise(i - j);
                    let a = j.unsigned_abs() as usize;
                    zl += h[a] * w.re;
                    zr += match (&hc, &hs) {
                        (Some(c), Some(s)) => c[a] * w.re + s[a] * w.im,
                        _ => h[a] * w.im,
                    };
                }
                let k = (i - lo) as usize;
                assert!((l[k] - zl).abs() <= 1e-13 * sd, "left at {i}: {} vs {zl}", l[k]);
                assert!((r[k] - zr).abs() <= 1e-13 * sd, "right at {i}: {} vs {zr}", r[k]);
            }
        }
    }
}
