//! Checking a profile against its target spectrum: Welch PSD and
//! cross-spectrum estimates, band comparisons with their statistical error,
//! r.m.s., a power-law fit and the ISO 8608 class.
//!
//! # Statistical errors (Gaussian profile, PSD smooth over a few bins)
//! - Welch estimate (Hann window, 50 % overlap, `K` segments) averaged over
//!   `m` adjacent bins: relative variance
//!   `(1/(K m)) * sum_{ds,dd} (1-|ds|/K)(1-|dd|/m) rho^2(ds, dd)`, where
//!   `rho(ds, dd) = |sum_t w_t w_{t+ds*L/2} exp(2 pi i dd t / L)| / sum_t w_t^2`
//!   is the correlation of two window-weighted DFT coefficients `ds`
//!   half-segments and `dd` bins apart ([`welch_rel_sd`]).
//! - Sample variance over a length `L` (m): `Var(s^2) = (1/L) integral_0^inf G_d(n)^2 dn`
//!   (from `Cov(z_i^2, z_j^2) = 2 R^2` and Parseval), see [`variance_rel_sd`].
//! - Sample correlation of two independent profiles of the same PSD:
//!   `Var(r) = integral G_d^2 dn / (2 L sigma^4)`, see [`correlation_sd`].
//! - Real coherency estimated from `n_eff = 1/rel_var` independent
//!   cross-periodogram terms: `sd ~ (1 - rho^2) / sqrt(2 n_eff)`.

use crate::spectrum::{IsoClass, PowerLawPsd, N0_CYCLES_PER_M};
use crate::{Profile, TerrainError, Track};
use realfft::num_complex::Complex64;
use realfft::RealFftPlanner;
use std::fmt;

/// Welch auto- and cross-spectra of the two tracks.
#[derive(Debug, Clone)]
pub struct Spectra {
    /// Bin frequencies `k/(L dx)`, cycles/m, `k = 1 .. L/2 - 1`.
    pub n_cycles_per_m: Vec<f64>,
    /// One-sided PSD of the left track, m^3.
    pub left_m3: Vec<f64>,
    /// One-sided PSD of the right track, m^3.
    pub right_m3: Vec<f64>,
    /// One-sided cross-spectral density left-right, m^3.
    pub cross_m3: Vec<Complex64>,
    /// Number of segments averaged.
    pub segments: usize,
    /// Segment length, samples.
    pub segment_len: usize,
    /// Sample spacing, m.
    pub dx_m: f64,
}

/// Welch estimate (Hann window, 50 % overlap, segment mean removed) of the
/// spectra of `left` and `right` (m, spacing `dx_m` m), segments of
/// `segment_len` samples (even, at least 16).
pub fn welch(left: &[f64], right: &[f64], dx_m: f64, segment_len: usize) -> Result<Spectra, TerrainError> {
    let l = segment_len;
    if l < 16 || l % 2 != 0 || left.len() != right.len() || left.len() < l {
        return Err(TerrainError::Invalid(format!(
            "Welch estimate needs an even segment of at least 16 samples within equal-length tracks; \
             segment {l}, tracks {} and {}",
            left.len(),
            right.len()
        )));
    }
    let w = hann(l);
    let sw2: f64 = w.iter().map(|v| v * v).sum();
    let mut planner = RealFftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(l);
    let mut inp = fft.make_input_vec();
    let (mut xl, mut xr) = (fft.make_output_vec(), fft.make_output_vec());
    let nb = l / 2 - 1;
    let (mut gl, mut gr, mut gc) = (vec![0.0; nb], vec![0.0; nb], vec![Complex64::new(0.0, 0.0); nb]);
    let step = l / 2;
    let mut k = 0;
    let mut start = 0;
    while start + l <= left.len() {
        for (z, out) in [(&left[start..start + l], &mut xl), (&right[start..start + l], &mut xr)] {
            let mean = z.iter().sum::<f64>() / l as f64;
            for ((d, s), wv) in inp.iter_mut().zip(z).zip(&w) {
                *d = (s - mean) * wv;
            }
            fft.process(&mut inp, out).map_err(|e| TerrainError::Invalid(format!("FFT failed: {e}")))?;
        }
        for b in 0..nb {
            let (a, c) = (xl[b + 1], xr[b + 1]);
            gl[b] += a.norm_sqr();
            gr[b] += c.norm_sqr();
            gc[b] += a * c.conj();
        }
        k += 1;
        start += step;
    }
    let scale = 2.0 * dx_m / (sw2 * k as f64);
    Ok(Spectra {
        n_cycles_per_m: (1..=nb).map(|b| b as f64 / (l as f64 * dx_m)).collect(),
        left_m3: gl.into_iter().map(|v| v * scale).collect(),
        right_m3: gr.into_iter().map(|v| v * scale).collect(),
        cross_m3: gc.into_iter().map(|v| v * scale).collect(),
        segments: k,
        segment_len: l,
        dx_m,
    })
}

fn hann(l: usize) -> Vec<f64> {
    (0..l).map(|t| (std::f64::consts::PI * t as f64 / l as f64).sin().powi(2)).collect()
}

/// Relative standard deviation of a Welch estimate (Hann, 50 % overlap,
/// `segments` segments of `segment_len` samples) averaged over `bins`
/// adjacent bins (module docs).
pub fn welch_rel_sd(segments: usize, segment_len: usize, bins: usize) -> f64 {
    let (k, m, l) = (segments.max(1) as f64, bins.max(1) as f64, segment_len);
    let w = hann(l);
    let sw2: f64 = w.iter().map(|v| v * v).sum();
    let mut var = 0.0;
    for ds in 0..=1usize {
        if ds as f64 >= k {
            break;
        }
        let shift = ds * l / 2;
        for dd in 0..=4usize {
            if dd as f64 >= m {
                break;
            }
            let mut acc = Complex64::new(0.0, 0.0);
            for t in 0..l - shift {
                let ph = 2.0 * std::f64::consts::PI * (dd * t) as f64 / l as f64;
                acc += w[t] * w[t + shift] * Complex64::from_polar(1.0, ph);
            }
            let rho2 = (acc.norm() / sw2).powi(2);
            let ws = if ds == 0 { 1.0 } else { 2.0 * (1.0 - 1.0 / k) };
            let wd = if dd == 0 { 1.0 } else { 2.0 * (1.0 - dd as f64 / m) };
            var += ws * wd * rho2;
        }
    }
    (var / (k * m)).sqrt()
}

/// Relative standard deviation of the sample variance of a profile of
/// length `length_m` (m) with spectrum `psd`: `sqrt(int G^2 dn / L) / sigma^2`.
pub fn variance_rel_sd(psd: &PowerLawPsd, length_m: f64) -> f64 {
    (psd.square_integral_m5(psd.band.n_min, psd.band.n_max) / length_m).sqrt() / psd.variance_m2()
}

/// Standard deviation of the sample correlation coefficient of two
/// independent profiles of spectrum `psd` and length `length_m` (m).
pub fn correlation_sd(psd: &PowerLawPsd, length_m: f64) -> f64 {
    (psd.square_integral_m5(psd.band.n_min, psd.band.n_max) / (2.0 * length_m)).sqrt() / psd.variance_m2()
}

/// One band of a PSD comparison.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandCheck {
    /// Band lower edge, cycles/m.
    pub n_lo: f64,
    /// Band upper edge, cycles/m.
    pub n_hi: f64,
    /// Number of Welch bins averaged.
    pub bins: usize,
    /// Mean estimated PSD over the bins, m^3.
    pub estimate_m3: f64,
    /// Mean target PSD over the same bins, m^3.
    pub target_m3: f64,
    /// Relative standard deviation of `estimate/target` (statistical).
    pub rel_sd: f64,
}

impl BandCheck {
    /// `estimate / target`, dimensionless.
    pub fn ratio(&self) -> f64 {
        self.estimate_m3 / self.target_m3
    }
}

/// Averages the estimate `est` (m^3 at `n`, cycles/m) and the `target` over
/// each band `[edges[j], edges[j+1])` (cycles/m); bands without bins are
/// skipped. `segments` and `segment_len` set the statistical error.
pub fn compare_bands(
    n: &[f64],
    est: &[f64],
    segments: usize,
    segment_len: usize,
    target: impl Fn(f64) -> f64,
    edges: &[f64],
) -> Vec<BandCheck> {
    let mut out = Vec::new();
    for e in edges.windows(2) {
        let idx: Vec<usize> = (0..n.len()).filter(|&i| n[i] >= e[0] && n[i] < e[1]).collect();
        if idx.is_empty() {
            continue;
        }
        let m = idx.len() as f64;
        out.push(BandCheck {
            n_lo: e[0],
            n_hi: e[1],
            bins: idx.len(),
            estimate_m3: idx.iter().map(|&i| est[i]).sum::<f64>() / m,
            target_m3: idx.iter().map(|&i| target(n[i])).sum::<f64>() / m,
            rel_sd: welch_rel_sd(segments, segment_len, idx.len()),
        });
    }
    out
}

/// One-third-octave band edges (cycles/m) inside `[lo, hi]`, starting at `lo`;
/// the last band ends at `hi`.
pub fn third_octave_edges(lo: f64, hi: f64) -> Vec<f64> {
    let mut e = vec![lo];
    let r = 2f64.powf(1.0 / 3.0);
    while e[e.len() - 1] * r < hi {
        let next = e[e.len() - 1] * r;
        e.push(next);
    }
    if hi > e[e.len() - 1] {
        e.push(hi);
    }
    e
}

/// Least-squares fit of `log G = log G_d(n0) - w log(n/n0)` to band means
/// at the bands' geometric centres: `(G_d(n0) m^3, w)`.
pub fn fit_power_law(bands: &[BandCheck]) -> Option<(f64, f64)> {
    let pts: Vec<(f64, f64)> = bands
        .iter()
        .filter(|b| b.estimate_m3 > 0.0)
        .map(|b| (((b.n_lo * b.n_hi).sqrt() / N0_CYCLES_PER_M).ln(), b.estimate_m3.ln()))
        .collect();
    if pts.len() < 2 {
        return None;
    }
    let k = pts.len() as f64;
    let (mx, my) = (pts.iter().map(|p| p.0).sum::<f64>() / k, pts.iter().map(|p| p.1).sum::<f64>() / k);
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let slope = sxy / sxx;
    Some(((my - slope * mx).exp(), -slope))
}

/// The `--check` report of a profile against a target spectrum.
#[derive(Debug, Clone)]
pub struct CheckReport {
    /// Per-band comparison of each track (left, right).
    pub bands: [Vec<BandCheck>; 2],
    /// Welch segments and segment length, m.
    pub segments: usize,
    /// Segment length, m.
    pub segment_m: f64,
    /// Profile length, m.
    pub length_m: f64,
    /// Sample r.m.s. of each track (left, right), m.
    pub rms_m: [f64; 2],
    /// Target r.m.s. `sqrt(integral of G_d)`, m.
    pub target_rms_m: f64,
    /// Relative standard deviation of a sample r.m.s. (statistical).
    pub rms_rel_sd: f64,
    /// Fitted `(G_d(n0) m^3, w)` of each track.
    pub fit: [Option<(f64, f64)>; 2],
    /// Real coherency between the tracks, per band (the left track's bands).
    pub coherency: Vec<f64>,
    /// The target spectrum.
    pub target: PowerLawPsd,
}

/// Checks a uniformly sampled `profile` against `target`: Welch PSD with
/// segments of 8 longest wavelengths (fewer if the profile is short, at least
/// 8 segments), one-third-octave bands clear of the band edges by 3 bins.
pub fn check_profile(profile: &Profile, target: &PowerLawPsd) -> Result<CheckReport, TerrainError> {
    let dx = profile
        .uniform_spacing_m()
        .ok_or_else(|| TerrainError::Invalid("--check needs a uniformly sampled profile".to_string()))?;
    let (left, right) = (profile.track_m(Track::Left), profile.track_m(Track::Right));
    let n = left.len();
    let want = ((8.0 / (target.band.n_min * dx)).ceil() as usize).next_power_of_two();
    let cap = if n >= 72 { (n * 2 / 9).next_power_of_two() / 2 } else { 16 };
    let seg = want.min(cap).max(16);
    let sp = welch(left, right, dx, seg)?;
    let dn = 1.0 / (seg as f64 * dx);
    let lo = (target.band.n_min + 3.0 * dn).max(3.0 * dn);
    let hi = (target.band.n_max - 3.0 * dn).min(0.5 / dx - 3.0 * dn);
    if hi <= lo {
        return Err(TerrainError::Invalid(format!(
            "profile of {} m too short to resolve the band {} .. {} cycle/m",
            n as f64 * dx,
            target.band.n_min,
            target.band.n_max
        )));
    }
    let edges = third_octave_edges(lo, hi);
    let t = |f: f64| target.psd_m3(f);
    let bl = compare_bands(&sp.n_cycles_per_m, &sp.left_m3, sp.segments, seg, t, &edges);
    let br = compare_bands(&sp.n_cycles_per_m, &sp.right_m3, sp.segments, seg, t, &edges);
    let coherency = bl
        .iter()
        .map(|b| {
            let idx = (0..sp.n_cycles_per_m.len()).filter(|&i| {
                let f = sp.n_cycles_per_m[i];
                f >= b.n_lo && f < b.n_hi
            });
            let (mut c, mut a, mut d) = (0.0, 0.0, 0.0);
            for i in idx {
                c += sp.cross_m3[i].re;
                a += sp.left_m3[i];
                d += sp.right_m3[i];
            }
            c / (a * d).sqrt()
        })
        .collect();
    let rms = |z: &[f64]| {
        let m = z.iter().sum::<f64>() / z.len() as f64;
        (z.iter().map(|v| (v - m).powi(2)).sum::<f64>() / z.len() as f64).sqrt()
    };
    let length_m = (n - 1) as f64 * dx;
    Ok(CheckReport {
        fit: [fit_power_law(&bl), fit_power_law(&br)],
        bands: [bl, br],
        segments: sp.segments,
        segment_m: seg as f64 * dx,
        length_m,
        rms_m: [rms(left), rms(right)],
        target_rms_m: target.variance_m2().sqrt(),
        rms_rel_sd: 0.5 * variance_rel_sd(target, length_m),
        coherency,
        target: *target,
    })
}

impl fmt::Display for CheckReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let t = &self.target;
        writeln!(
            f,
            "target: G_d(n) = {:.6e} m^3 * (n/0.1)^-{}, n = {} .. {} cycle/m",
            t.gd_n0_m3, t.waviness, t.band.n_min, t.band.n_max
        )?;
        writeln!(
            f,
            "Welch PSD: Hann window, 50 % overlap, {} segments of {:.1} m over {:.1} m",
            self.segments, self.segment_m, self.length_m
        )?;
        writeln!(
            f,
            "{:>9} {:>9} {:>5} {:>12} {:>9} {:>9} {:>7} {:>7}",
            "n_lo", "n_hi", "bins", "target_m3", "left/tgt", "right/tgt", "+-1sd", "coher"
        )?;
        for (j, (l, r)) in self.bands[0].iter().zip(&self.bands[1]).enumerate() {
            writeln!(
                f,
                "{:>9.4} {:>9.4} {:>5} {:>12.4e} {:>9.3} {:>9.3} {:>7.3} {:>7.3}",
                l.n_lo,
                l.n_hi,
                l.bins,
                l.target_m3,
                l.ratio(),
                r.ratio(),
                l.rel_sd,
                self.coherency.get(j).copied().unwrap_or(f64::NAN)
            )?;
        }
        writeln!(
            f,
            "r.m.s.: left {:.3} mm, right {:.3} mm; target {:.3} mm +- {:.1} % (1 sd, statistical)",
            1e3 * self.rms_m[0],
            1e3 * self.rms_m[1],
            1e3 * self.target_rms_m,
            100.0 * self.rms_rel_sd
        )?;
        for (name, fit) in ["left", "right"].iter().zip(&self.fit) {
            match fit {
                Some((g, w)) => {
                    let class = IsoClass::classify(*g).map(|c| c.letter()).unwrap_or('?');
                    writeln!(
                        f,
                        "{name}: fitted G_d(n0) = {:.1}e-6 m^3, w = {w:.3}: ISO 8608 class {class}",
                        g * 1e6
                    )?;
                }
                None => writeln!(f, "{name}: no power-law fit (too few bands)")?,
            }
        }
        Ok(())
    }
}
