//! Causal, streaming IIR realisation of a weighting: one biquad per analog stage.
//!
//! # Design (why not a plain bilinear transform)
//! The bilinear transform maps the analog frequency axis onto `[0, fs/2)` through
//! `tan(π f / fs)`; near 80 Hz at a 256 Hz to 1 kHz sample rate this squeezes the a-v
//! transition and the 100 Hz band limit so far that Wk misses by tens of per cent (see
//! [`IirWeightingFilter::new_bilinear`], kept for comparison). Each stage is instead designed
//! by **pole matching with magnitude-fitted zeros**:
//! - poles: `z = exp(p / fs)` for each analog pole `p` (impulse-invariant, exact placement);
//! - zeros: the squared numerator magnitude of a biquad is a linear combination
//!   `B0 φ0 + B1 φ1 + B2 φ2` of `φ0 = cos²(ω/2)`, `φ1 = sin²(ω/2)`, `φ2 = 4 φ0 φ1`. With the
//!   target `G(ω) = |H_analog|² |A(e^{jω})|²`, `B0 = G(0)` and `B1 = G(π)` match DC and the
//!   Nyquist frequency exactly, and `B2` is the least-squares fit of the relative error of `G`
//!   over `(0, min(fs/2, 1.05 f2)]`. The high-pass keeps its exact double zero at `z = 1`.
//!   The minimum-phase numerator is recovered in closed form from `B0, B1, B2`.
//! - when that band reaches beyond 0.5 rad/sample (fs below about 1.3 kHz for the whole-body
//!   weightings), a pole-free equaliser section is appended and the numerators (`B1`, `B2`)
//!   of all sections are refitted jointly, Gauss-Seidel fashion, against the analog weighting
//!   divided by the other sections' current response;
//! - finally the overall gain is centred on the error band (equal positive and negative
//!   extremes of the relative error over 0.1 Hz to f2).
//!
//! # Oversampling below `4 f2` (256 Hz to 400 Hz for the whole-body weightings)
//! Designed directly at `fs` (an earlier version did so, with a searched pole pair added to the
//! equaliser below about 280 Hz), the cascade missed 1 % at 256 Hz (Wk 1.04 %, Wb 1.09 %: the
//! band edge is at 0.78 of Nyquist) and reached 0.55 % at 300 Hz. Below `4 f2` the cascade is
//! designed for, and run at, `2 fs` behind an interpolator, and every second output sample is
//! kept (no decimation filter is needed: the interpolator has already removed the images):
//! - the interpolator is a linear-phase half-band FIR (Kaiser-windowed sinc, 39 taps, run in
//!   polyphase form: 20 multiplies per input sample, the other branch is a pure delay of 9
//!   samples); it delays the output by 9 samples at `fs` (35 ms at 256 Hz);
//! - its passband ripple and its rejection of the image band `fs - f2` to `fs` are both 4.9e-4
//!   (66 dB) at the worst case `fs = 2.56 f2` (unit test below);
//! - the chain (zero-stuffing, FIR, cascade, keeping every second sample) is linear and
//!   time-invariant at `fs`, and [`IirWeightingFilter::response`] returns its exact response
//!   including the residual image folded back by the decimation; `tests/iir_accuracy.rs`
//!   measures that response and checks it against the DFT of the impulse response of
//!   [`IirWeightingFilter::process`] (agreement to 1e-12).
//!
//! The cost is about twice the cascade's plus the FIR, only below `4 f2`.
//!
//! The phase differs from the analog phase (magnitude is what the standards ask of an r.m.s.
//! instrument).
//!
//! # Measured accuracy
//! Worst relative magnitude error of the whole chain from 0.1 Hz to f2 = 100 Hz (Wf: 0.02 Hz
//! to 0.63 Hz, at the same multiples of its band edge), `tests/iir_accuracy.rs`:
//!
//! | fs (Hz) | Wk     | Wd     | Wc     | We     | Wj     | Wb     |
//! |---------|--------|--------|--------|--------|--------|--------|
//! | 256     | 0.10 % | 0.08 % | 0.08 % | 0.08 % | 0.05 % | 0.11 % |
//! | 260     | 0.11 % | 0.09 % | 0.09 % | 0.09 % | 0.05 % | 0.11 % |
//! | 280     | 0.08 % | 0.04 % | 0.06 % | 0.04 % | 0.03 % | 0.09 % |
//! | 300     | 0.07 % | 0.04 % | 0.06 % | 0.04 % | 0.02 % | 0.09 % |
//! | 400     | 0.17 % | 0.12 % | 0.14 % | 0.11 % | 0.01 % | 0.20 % |
//! | 512     | 0.10 % | 0.05 % | 0.07 % | 0.05 % | 0.00 % | 0.11 % |
//!
//! The largest anywhere in the sweep (256 Hz to 10 kHz) is 0.20 % (Wb at 400 Hz, the lowest
//! directly designed rate); Wf stays below 0.06 % (0.05 % at its lowest rate, 1.6128 Hz).

use realfft::num_complex::Complex64;

use crate::weighting::AnalogStage;
use crate::{ComfortError, Weighting};

/// One second-order section `(b0 + b1 z⁻¹ + b2 z⁻²) / (1 + a1 z⁻¹ + a2 z⁻²)`, transposed
/// direct form II.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Biquad {
    /// Numerator coefficients `b0, b1, b2`.
    pub b: [f64; 3],
    /// Denominator coefficients `a1, a2` (`a0 = 1`).
    pub a: [f64; 2],
    s1: f64,
    s2: f64,
}

impl Biquad {
    /// A section with zero initial state.
    pub fn new(b: [f64; 3], a: [f64; 2]) -> Self {
        Self { b, a, s1: 0.0, s2: 0.0 }
    }

    /// Filters one sample.
    #[inline]
    pub fn process(&mut self, x: f64) -> f64 {
        let y = self.b[0] * x + self.s1;
        self.s1 = self.b[1] * x - self.a[0] * y + self.s2;
        self.s2 = self.b[2] * x - self.a[1] * y;
        y
    }

    /// Complex response at normalised angular frequency `omega` (rad/sample).
    pub fn response(&self, omega: f64) -> Complex64 {
        let z1 = Complex64::from_polar(1.0, -omega);
        let z2 = z1 * z1;
        (self.b[0] + z1 * self.b[1] + z2 * self.b[2]) / (1.0 + z1 * self.a[0] + z2 * self.a[1])
    }

    fn reset(&mut self) {
        self.s1 = 0.0;
        self.s2 = 0.0;
    }
}

/// Below this multiple of the band edge `f2` the cascade runs at twice the sample rate
/// behind a half-band interpolator (see the module docs).
const OVERSAMPLE_BELOW_F2_RATIO: f64 = 4.0;

/// Half of the non-trivial polyphase length of the half-band interpolator: the prototype has
/// `4 L - 1` taps, `2 L` of them in the polyphase branch that is not a pure delay.
const HALFBAND_L: usize = 10;

/// Kaiser window parameter of the half-band interpolator (measured: ripple and image
/// rejection 4.9e-4, about 66 dB, at the worst-case edges of `fs = 2.56 f2`).
const HALFBAND_KAISER_BETA: f64 = 6.5;

/// Linear-phase half-band FIR interpolator by 2 (zero-stuffing followed by the FIR), in its
/// polyphase form: of each pair of output samples one is the FIR branch `taps` applied to
/// the input history, the other the input delayed by `L - 1` samples (the centre tap is 1,
/// every other odd-offset tap of a half-band filter is 0).
#[derive(Debug, Clone, PartialEq)]
struct HalfbandInterpolator {
    /// The even-indexed prototype taps `h[0], h[2], ..., h[4 L - 2]` (sum 1).
    taps: Vec<f64>,
    /// Input history, newest first, `2 L` samples.
    history: Vec<f64>,
}

impl HalfbandInterpolator {
    fn new() -> Self {
        // Prototype h[n], n = 0 ..= 4 L - 2, centred on c = 2 L - 1: a sinc of half the rate
        // times a Kaiser window of half-length c. Only the even n (odd distance from the
        // centre) are stored; the odd ones are 0 except h[c] = 1.
        let centre = (2 * HALFBAND_L - 1) as f64;
        let i0_beta = bessel_i0(HALFBAND_KAISER_BETA);
        let mut taps: Vec<f64> = (0..2 * HALFBAND_L)
            .map(|i| {
                let offset = (2 * i) as f64 - centre;
                let x = std::f64::consts::PI * 0.5 * offset;
                let r = offset / centre;
                let window = bessel_i0(HALFBAND_KAISER_BETA * (1.0 - r * r).max(0.0).sqrt()) / i0_beta;
                x.sin() / x * window
            })
            .collect();
        // Each polyphase branch has DC gain exactly 1 (the prototype's DC gain is 2).
        let sum: f64 = taps.iter().sum();
        taps.iter_mut().for_each(|t| *t /= sum);
        Self { taps, history: vec![0.0; 2 * HALFBAND_L] }
    }

    /// Takes one input sample and returns the two output samples at twice the rate, in order.
    #[inline]
    fn push(&mut self, x: f64) -> (f64, f64) {
        self.history.rotate_right(1);
        self.history[0] = x;
        let a = self.taps.iter().zip(&self.history).map(|(t, h)| t * h).sum();
        (a, self.history[HALFBAND_L - 1])
    }

    /// Response of the prototype (zero-stuffed input, DC gain 2) at `theta` rad/sample of the
    /// doubled rate.
    fn response(&self, theta: f64) -> Complex64 {
        let centre = (2 * HALFBAND_L - 1) as f64;
        self.taps.iter().enumerate().fold(Complex64::from_polar(1.0, -theta * centre), |acc, (i, t)| {
            acc + Complex64::from_polar(*t, -theta * (2 * i) as f64)
        })
    }

    fn reset(&mut self) {
        self.history.iter_mut().for_each(|h| *h = 0.0);
    }
}

/// Modified Bessel function of the first kind, order 0 (power series; `x` up to ~20).
fn bessel_i0(x: f64) -> f64 {
    let q = 0.25 * x * x;
    let (mut term, mut sum) = (1.0, 1.0);
    for k in 1..200 {
        term *= q / (k * k) as f64;
        sum += term;
        if term < 1e-17 * sum {
            break;
        }
    }
    sum
}

/// A streaming weighting filter (zero initial state).
#[derive(Debug, Clone, PartialEq)]
pub struct IirWeightingFilter {
    weighting: Weighting,
    sample_rate_hz: f64,
    sections: Vec<Biquad>,
    gain: f64,
    /// Present when the cascade runs at twice the sample rate.
    interpolator: Option<HalfbandInterpolator>,
}

impl IirWeightingFilter {
    /// Designs the filter for `weighting` at `sample_rate_hz` (Hz) as described in the module
    /// docs. Fails if the sample rate is below [`Weighting::min_sample_rate_hz`].
    pub fn new(weighting: Weighting, sample_rate_hz: f64) -> Result<Self, ComfortError> {
        weighting.check_sample_rate(sample_rate_hz)?;
        let oversample = sample_rate_hz < OVERSAMPLE_BELOW_F2_RATIO * weighting.band_edge_hz();
        let internal_hz = if oversample { 2.0 * sample_rate_hz } else { sample_rate_hz };
        let fit_limit_hz = (0.5 * internal_hz).min(1.05 * weighting.band_edge_hz());
        let sections = design_centred(weighting, internal_hz, fit_limit_hz).ok_or_else(|| {
            ComfortError::DesignFailed {
                weighting,
                sample_rate_hz,
                reason: "numerator magnitude not factorisable".into(),
            }
        })?;
        let interpolator = oversample.then(HalfbandInterpolator::new);
        Ok(Self { weighting, sample_rate_hz, sections, gain: weighting.parameters().k, interpolator })
    }

    /// The plain bilinear transform (no pre-warping) of every stage, for comparison only: it
    /// does not meet the 1 % requirement at low sample rates.
    pub fn new_bilinear(weighting: Weighting, sample_rate_hz: f64) -> Result<Self, ComfortError> {
        weighting.check_sample_rate(sample_rate_hz)?;
        let c = 2.0 * sample_rate_hz;
        let sections = weighting
            .stages()
            .iter()
            .map(|st| {
                let map = |p: [f64; 3]| {
                    [
                        p[0] + p[1] * c + p[2] * c * c,
                        2.0 * p[0] - 2.0 * p[2] * c * c,
                        p[0] - p[1] * c + p[2] * c * c,
                    ]
                };
                let n = map(st.num);
                let d = map(st.den);
                Biquad::new([n[0] / d[0], n[1] / d[0], n[2] / d[0]], [d[1] / d[0], d[2] / d[0]])
            })
            .collect();
        Ok(Self { weighting, sample_rate_hz, sections, gain: weighting.parameters().k, interpolator: None })
    }

    /// The weighting realised.
    pub fn weighting(&self) -> Weighting {
        self.weighting
    }

    /// Sample rate, Hz.
    pub fn sample_rate_hz(&self) -> f64 {
        self.sample_rate_hz
    }

    /// The second-order sections in cascade order (the gain `K` is applied after them). They
    /// run at [`IirWeightingFilter::internal_rate_hz`].
    pub fn sections(&self) -> &[Biquad] {
        &self.sections
    }

    /// Rate at which the sections run, Hz: twice the sample rate when the filter oversamples
    /// (sample rates below `3 f2`, see the module docs), else the sample rate.
    pub fn internal_rate_hz(&self) -> f64 {
        if self.interpolator.is_some() {
            2.0 * self.sample_rate_hz
        } else {
            self.sample_rate_hz
        }
    }

    #[inline]
    fn cascade(&mut self, x: f64) -> f64 {
        let mut y = x;
        for s in &mut self.sections {
            y = s.process(y);
        }
        y
    }

    /// Filters one sample.
    #[inline]
    pub fn process(&mut self, x: f64) -> f64 {
        let y = match self.interpolator.as_mut() {
            Some(interp) => {
                let (first, second) = interp.push(x);
                self.cascade(first);
                self.cascade(second)
            }
            None => self.cascade(x),
        };
        y * self.gain
    }

    /// Filters a block in place.
    pub fn process_in_place(&mut self, samples: &mut [f64]) {
        if self.interpolator.is_some() {
            for x in samples.iter_mut() {
                *x = self.process(*x);
            }
            return;
        }
        for s in &mut self.sections {
            for x in samples.iter_mut() {
                *x = s.process(*x);
            }
        }
        for x in samples.iter_mut() {
            *x *= self.gain;
        }
    }

    /// Resets the state to zero.
    pub fn reset(&mut self) {
        self.sections.iter_mut().for_each(Biquad::reset);
        if let Some(interp) = self.interpolator.as_mut() {
            interp.reset();
        }
    }

    /// Complex response of the whole digital chain (interpolator, sections and decimation
    /// when oversampling) at `f_hz` (Hz), as an LTI filter at the sample rate.
    ///
    /// When oversampling, the output keeps the second of each pair of internal samples, so the
    /// chain is the odd polyphase branch of `G = H_interp · H_sections` at `2 fs`:
    /// `R(ω) = e^{jω/2} (G(ω/2) - G(ω/2 + π)) / 2`, `ω` in rad/sample at `fs` — the passband
    /// term and the residual image folded back by the decimation.
    pub fn response(&self, f_hz: f64) -> Complex64 {
        let omega = 2.0 * std::f64::consts::PI * f_hz / self.sample_rate_hz;
        let cascade =
            |w: f64| self.sections.iter().fold(Complex64::new(self.gain, 0.0), |acc, s| acc * s.response(w));
        match &self.interpolator {
            Some(interp) => {
                let g = |t: f64| interp.response(t) * cascade(t);
                let theta = 0.5 * omega;
                Complex64::from_polar(0.5, theta) * (g(theta) - g(theta + std::f64::consts::PI))
            }
            None => cascade(omega),
        }
    }

    /// Magnitude of the digital filter at `f_hz` (Hz).
    pub fn magnitude(&self, f_hz: f64) -> f64 {
        self.response(f_hz).norm()
    }
}

/// Weights a whole record with a fresh IIR filter (zero initial state).
pub fn weight_iir(
    samples: &[f64],
    sample_rate_hz: f64,
    weighting: Weighting,
) -> Result<Vec<f64>, ComfortError> {
    let mut f = IirWeightingFilter::new(weighting, sample_rate_hz)?;
    let mut out = samples.to_vec();
    f.process_in_place(&mut out);
    Ok(out)
}

/// Rescales the first section so that the relative magnitude error against the analog
/// weighting, from 0.1 Hz (Wf 0.02 Hz) to the band edge, is centred (equal positive and
/// negative extremes).
fn centre_gain(weighting: Weighting, fs: f64, sections: &mut [Biquad]) {
    let k = weighting.parameters().k;
    let f_lo = if weighting == Weighting::Wf { 0.02 } else { 0.1 };
    let f_hi = weighting.band_edge_hz().min(0.5 * fs);
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for i in 0..=160 {
        let f = f_lo * (f_hi / f_lo).powf(i as f64 / 160.0);
        let w = 2.0 * std::f64::consts::PI * f / fs;
        let d: f64 = sections.iter().map(|s| s.response(w).norm()).product::<f64>() * k;
        let r = d / weighting.magnitude(f);
        lo = lo.min(r);
        hi = hi.max(r);
    }
    let c = 2.0 / (lo + hi);
    if let Some(first) = sections.first_mut() {
        first.b.iter_mut().for_each(|b| *b *= c);
    }
}

/// The cascade with a pole-free equaliser (see `design_cascade`), its overall gain centred on
/// the error band (see `centre_gain`).
fn design_centred(weighting: Weighting, fs: f64, fit_limit_hz: f64) -> Option<Vec<Biquad>> {
    let mut sections = design_cascade(&weighting.stages(), fs, fit_limit_hz)?;
    centre_gain(weighting, fs, &mut sections);
    Some(sections)
}

/// Matched poles of one analog stage: `(a1, a2)` of `1 + a1 z⁻¹ + a2 z⁻²`.
fn matched_poles(st: &AnalogStage, fs: f64) -> (f64, f64) {
    let t = 1.0 / fs;
    let (d0, d1, d2) = (st.den[0], st.den[1], st.den[2]);
    let disc = d1 * d1 - 4.0 * d2 * d0;
    if disc < 0.0 {
        let re = -d1 / (2.0 * d2);
        let im = (-disc).sqrt() / (2.0 * d2);
        let r = (re * t).exp();
        (-2.0 * r * (im * t).cos(), r * r)
    } else {
        let p1 = (-d1 + disc.sqrt()) / (2.0 * d2);
        let p2 = (-d1 - disc.sqrt()) / (2.0 * d2);
        (-((p1 * t).exp() + (p2 * t).exp()), ((p1 + p2) * t).exp())
    }
}

fn basis(w: f64) -> [f64; 3] {
    let (s, c) = ((0.5 * w).sin(), (0.5 * w).cos());
    let (p0, p1) = (c * c, s * s);
    [p0, p1, 4.0 * p0 * p1]
}

/// Minimum-phase numerator from `|B|² = B0 φ0 + B1 φ1 + B2 φ2`.
fn factor_numerator(big: [f64; 3]) -> Option<[f64; 3]> {
    let (b0sq, b1sq) = (big[0].max(0.0).sqrt(), big[1].max(0.0).sqrt());
    if big[1] < 0.0 {
        return None;
    }
    let half = 0.5 * (b0sq + b1sq);
    let big_b2 = big[2].max(-half * half);
    let b0 = 0.5 * (half + (half * half + big_b2).max(0.0).sqrt());
    let b1 = 0.5 * (b0sq - b1sq);
    let b2 = if b0 > 0.0 { -big_b2 / (4.0 * b0) } else { 0.0 };
    (b0 > 0.0 && [b0, b1, b2].iter().all(|v| v.is_finite())).then_some([b0, b1, b2])
}

/// Designs all stages jointly: poles matched per stage, then each stage's numerator (`B1`,
/// `B2`; `B0` keeps the stage's exact DC gain) refitted in turn, Gauss-Seidel fashion, to the
/// analog weighting divided by the current response of the other stages, so that the stages
/// compensate each other's residuals.
fn design_cascade(analog_stages: &[AnalogStage], fs: f64, fit_limit_hz: f64) -> Option<Vec<Biquad>> {
    let stages = analog_stages;
    let two_pi = 2.0 * std::f64::consts::PI;
    let w_max = two_pi * fit_limit_hz / fs;
    let n_grid = 400;
    let grid: Vec<f64> = (1..=n_grid)
        .map(|i| {
            if i <= n_grid / 2 {
                w_max * 10f64.powf(-4.0 * (1.0 - i as f64 / (n_grid / 2) as f64))
            } else {
                w_max * (i - n_grid / 2) as f64 / (n_grid / 2) as f64
            }
        })
        .collect();
    let analog = |st: &AnalogStage, w: f64| st.response(w * fs / two_pi).norm_sqr();
    let mut sections: Vec<Biquad> = Vec::with_capacity(stages.len());
    // Initial design: DC and Nyquist matched, B2 least squares, per stage. A stage whose
    // numerator is `s²` (band-limiting high-pass) keeps the double zero at z = 1 exactly:
    // its numerator is `g (1 - z⁻¹)²`, `|B|² = 16 g² φ1²`, with one free gain.
    let mut stages: Vec<AnalogStage> = stages.to_vec();
    let mut kinds: Vec<bool> = stages.iter().map(|st| st.num[0] == 0.0 && st.num[1] == 0.0).collect();
    let equalise = w_max > 0.5;
    for st in &stages {
        let (a1, a2) = matched_poles(st, fs);
        let a_mag2 = |w: f64| Biquad::new([1.0, 0.0, 0.0], [a1, a2]).response(w).norm_sqr().recip();
        let g = |w: f64| analog(st, w) * a_mag2(w);
        let (big0, big1) = (g(0.0), g(std::f64::consts::PI));
        let (mut num, mut den) = (0.0, 0.0);
        for &w in &grid {
            let gw = g(w);
            if gw > 0.0 && gw.is_finite() {
                let p = basis(w);
                let wt = 1.0 / (gw * gw);
                num += wt * (gw - big0 * p[0] - big1 * p[1]) * p[2];
                den += wt * p[2] * p[2];
            }
        }
        let big2 = if den > 0.0 { num / den } else { 0.0 };
        let big =
            if st.num[0] == 0.0 && st.num[1] == 0.0 { [0.0, big1, -0.25 * big1] } else { [big0, big1, big2] };
        sections.push(Biquad::new(factor_numerator(big)?, [a1, a2]));
    }
    if equalise {
        // A pole-free equaliser section (analog response 1) absorbs the common residual.
        stages.push(AnalogStage { num: [1.0, 0.0, 0.0], den: [1.0, 0.0, 0.0] });
        kinds.push(false);
        sections.push(Biquad::new([1.0, 0.0, 0.0], [0.0, 0.0]));
    }
    // Joint refinement (only where the band reaches near Nyquist; at high rates the
    // per-stage design is already far inside the tolerance and the 2-parameter fit would be
    // ill-conditioned).
    let free_b1 = equalise;
    let total_analog: Vec<f64> =
        grid.iter().map(|&w| stages.iter().map(|st| analog(st, w)).product()).collect();
    for _sweep in 0..6 {
        for i in 0..sections.len() {
            let (a1, a2) = (sections[i].a[0], sections[i].a[1]);
            let den_only = Biquad::new([1.0, 0.0, 0.0], [a1, a2]);
            let big0 = analog(&stages[i], 0.0) / den_only.response(0.0).norm_sqr();
            let big1_fixed =
                analog(&stages[i], std::f64::consts::PI) / den_only.response(std::f64::consts::PI).norm_sqr();
            // Normal equations for (B1, B2) or B2 alone.
            let (mut m11, mut m12, mut m22, mut r1, mut r2) = (0.0, 0.0, 0.0, 0.0, 0.0);
            for (k, &w) in grid.iter().enumerate() {
                let others: f64 = sections
                    .iter()
                    .enumerate()
                    .filter(|(j, _)| *j != i)
                    .map(|(_, s)| s.response(w).norm_sqr())
                    .product();
                let g = total_analog[k] / others / den_only.response(w).norm_sqr();
                if !(g > 0.0 && g.is_finite()) {
                    continue;
                }
                let p = basis(w);
                let wt = 1.0 / (g * g);
                if kinds[i] {
                    let q = p[1] * p[1];
                    m22 += wt * q * q;
                    r2 += wt * g * q;
                } else if free_b1 {
                    let r = g - big0 * p[0];
                    m11 += wt * p[1] * p[1];
                    m12 += wt * p[1] * p[2];
                    m22 += wt * p[2] * p[2];
                    r1 += wt * r * p[1];
                    r2 += wt * r * p[2];
                } else {
                    let r = g - big0 * p[0] - big1_fixed * p[1];
                    m22 += wt * p[2] * p[2];
                    r2 += wt * r * p[2];
                }
            }
            let (big1, big2) = if kinds[i] {
                if m22 <= 0.0 {
                    continue;
                }
                let c = r2 / m22;
                (c, -0.25 * c)
            } else if free_b1 {
                let det = m11 * m22 - m12 * m12;
                if det.abs() <= 1e-14 * m11 * m22 {
                    continue;
                }
                ((r1 * m22 - r2 * m12) / det, (m11 * r2 - m12 * r1) / det)
            } else if m22 > 0.0 {
                (big1_fixed, r2 / m22)
            } else {
                continue;
            };
            let big0 = if kinds[i] { 0.0 } else { big0 };
            if let Some(b) = factor_numerator([big0, big1, big2]) {
                sections[i].b = b;
            }
        }
    }
    Some(sections)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn halfband_interpolator_ripple_and_attenuation() {
        let h = HalfbandInterpolator::new();
        // Worst case fs = 2.56 f2: passband to f2 / (2 fs), images from (fs - f2) / (2 fs).
        let pass_edge = 2.0 * std::f64::consts::PI / 5.12;
        let (mut ripple, mut stop) = (0.0f64, 0.0f64);
        for i in 0..=1000 {
            let t = pass_edge * i as f64 / 1000.0;
            ripple = ripple.max((0.5 * h.response(t).norm() - 1.0).abs());
            stop = stop.max(0.5 * h.response(std::f64::consts::PI - t).norm());
        }
        println!("half-band: passband ripple {ripple:.2e}, stopband {stop:.2e}");
        assert!(ripple < 6e-4 && stop < 6e-4, "{ripple} {stop}");
    }
}
