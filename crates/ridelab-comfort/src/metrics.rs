//! Metrics of a weighted acceleration (ISO 2631-1 clause 6, ISO 8041-1 clause 3).
//!
//! All functions take samples at a uniform sample rate `fs` (Hz). Accelerations are in m/s²
//! (rad/s² for rotational axes); results carry the units stated on each function. The mean is
//! never removed.

use serde::Serialize;

use crate::ComfortError;

/// r.m.s. value `sqrt(mean(a²))`, in the unit of `a` (0 for an empty slice).
pub fn rms(a: &[f64]) -> f64 {
    if a.is_empty() {
        return 0.0;
    }
    (a.iter().map(|x| x * x).sum::<f64>() / a.len() as f64).sqrt()
}

/// Running r.m.s. with linear integration (ISO 2631-1 eq. (2)):
/// `a(t) = sqrt((1/τ) ∫_{t-τ}^{t} a²(ξ) dξ)`, one value per sample, in the unit of `a`; the
/// signal is taken as zero before its first sample. `tau_s` in s.
pub fn running_rms_linear(a: &[f64], fs: f64, tau_s: f64) -> Vec<f64> {
    let window = ((tau_s * fs).round() as usize).max(1);
    let inv = 1.0 / (window as f64);
    let mut out = Vec::with_capacity(a.len());
    let mut sum = 0.0;
    for (k, &x) in a.iter().enumerate() {
        sum += x * x;
        if k >= window {
            let old = a[k - window];
            sum -= old * old;
        }
        // Recompute now and then so that the running sum does not drift.
        if k % 65536 == 65535 {
            let start = (k + 1).saturating_sub(window);
            sum = a[start..=k].iter().map(|v| v * v).sum();
        }
        out.push((sum.max(0.0) * inv).sqrt());
    }
    out
}

/// Running r.m.s. with exponential averaging (ISO 8041-1):
/// `a(t) = sqrt((1/τ) ∫_{-∞}^{t} a²(ξ) e^{(ξ-t)/τ} dξ)`, one value per sample, realised as
/// `y_k = α y_{k-1} + (1-α) a_k²` with `α = exp(-1/(τ fs))`. Unit of `a`; `tau_s` in s.
pub fn running_rms_exponential(a: &[f64], fs: f64, tau_s: f64) -> Vec<f64> {
    let alpha = (-1.0 / (tau_s * fs)).exp();
    let mut y = 0.0;
    a.iter()
        .map(|&x| {
            y = alpha * y + (1.0 - alpha) * x * x;
            y.sqrt()
        })
        .collect()
}

/// Vibration dose value `(∫ a⁴ dt)^{1/4}`, in m/s^1.75 for `a` in m/s².
pub fn vdv(a: &[f64], fs: f64) -> f64 {
    (a.iter().map(|x| (x * x) * (x * x)).sum::<f64>() / fs).powf(0.25)
}

/// Motion sickness dose value `(∫ a² dt)^{1/2}`, in m/s^1.5 for `a` in m/s².
pub fn msdv(a: &[f64], fs: f64) -> f64 {
    (a.iter().map(|x| x * x).sum::<f64>() / fs).sqrt()
}

/// Peak value `max |a|`, in the unit of `a`.
pub fn peak(a: &[f64]) -> f64 {
    a.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// All metrics of one weighted signal.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Metrics {
    /// r.m.s. value a_w, m/s² (rad/s² rotational).
    pub rms: f64,
    /// Vibration dose value, m/s^1.75 (rad/s^1.75).
    pub vdv: f64,
    /// Motion sickness dose value, m/s^1.5 (rad/s^1.5).
    pub msdv: f64,
    /// Maximum transient vibration value, linear integration, m/s² (rad/s²).
    /// On a record shorter than the integration time τ there is no full
    /// window: the running r.m.s. integrates over the record, so the MTVV is
    /// the record's r.m.s. ([`Metrics::mtvv_integration_s`] says over how long).
    pub mtvv_linear: f64,
    /// Maximum transient vibration value, exponential averaging, m/s² (rad/s²);
    /// on a record shorter than τ, the record's r.m.s. as for `mtvv_linear`.
    pub mtvv_exponential: f64,
    /// The time the MTVVs integrate over, `min(τ, duration)`, s: shorter than
    /// τ only on a record shorter than τ.
    pub mtvv_integration_s: f64,
    /// Peak `max |a_w|`, m/s² (rad/s²).
    pub peak: f64,
    /// Crest factor `peak / a_w` (dimensionless; 0 when a_w is 0).
    pub crest_factor: f64,
    /// Duration of the signal `n / fs`, s.
    pub duration_s: f64,
    /// ISO 2631-1 6.3 ratio `MTVV / a_w` (linear MTVV; dimensionless).
    pub mtvv_ratio: f64,
    /// ISO 2631-1 6.3 ratio `VDV / (a_w T^{1/4})` (dimensionless).
    pub vdv_ratio: f64,
    /// `mtvv_ratio > 1.5`: the basic method may underestimate (ISO 2631-1 6.3).
    pub mtvv_ratio_exceeded: bool,
    /// `vdv_ratio > 1.75`: the basic method may underestimate (ISO 2631-1 6.3).
    pub vdv_ratio_exceeded: bool,
    /// `crest_factor > 9`: beyond the crest factors for which the basic
    /// method is normally sufficient (ISO 2631-1 6.2.1); for repeated
    /// shocks on a seat, ISO 2631-5 applies.
    pub crest_factor_exceeded: bool,
}

/// ISO 2631-1 6.2.1: the basic (r.m.s.) method is normally sufficient for
/// crest factors up to this, dimensionless.
pub const CREST_FACTOR_LIMIT: f64 = 9.0;
/// ISO 2631-1 6.3.3 eq. (9): above this `MTVV / a_w` the basic method may
/// underestimate, dimensionless.
pub const MTVV_RATIO_LIMIT: f64 = 1.5;
/// ISO 2631-1 6.3.3 eq. (10): above this `VDV / (a_w T^{1/4})` the basic
/// method may underestimate, dimensionless.
pub const VDV_RATIO_LIMIT: f64 = 1.75;

impl Metrics {
    /// The basic (r.m.s.) method suffices: crest factor at most 9 (6.2.1) and
    /// neither ratio of 6.3 exceeded.
    pub fn basic_method_sufficient(&self) -> bool {
        !(self.mtvv_ratio_exceeded || self.vdv_ratio_exceeded || self.crest_factor_exceeded)
    }
}

/// Computes every metric of the weighted signal `a` at `fs` (Hz) with running-r.m.s.
/// integration time `tau_s` (s). The same as pushing `a` into a [`MetricsAccumulator`].
pub fn compute_metrics(a: &[f64], fs: f64, tau_s: f64) -> Result<Metrics, ComfortError> {
    let mut acc = MetricsAccumulator::new(fs, tau_s)?;
    if a.is_empty() {
        return Err(ComfortError::NoSamples("empty signal".into()));
    }
    if let Some((index, &value)) = a.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(ComfortError::NonFinite { index, value });
    }
    for &x in a {
        acc.push(x)?;
    }
    acc.finish()
}

/// The samples of one MTVV integration time `tau_s` (s) at `fs` (Hz):
/// `round(τ fs)`, at least 1. A record of fewer samples has no full window
/// ([`Metrics::mtvv_integration_s`] is then its duration); compare sample
/// counts, not durations, which differ in their last bit where `fs` comes
/// from a time column (`1000.0000000000001` Hz).
pub fn mtvv_window_samples(fs: f64, tau_s: f64) -> usize {
    ((tau_s * fs).round() as usize).max(1)
}

/// Every metric of [`compute_metrics`], accumulated one sample at a time: running sums
/// of `a²` and `a⁴`, the peak, the exponential average and a ring buffer of one
/// integration time for the linear running r.m.s. (memory `O(τ fs)`, independent of the
/// record length). [`MetricsAccumulator::finish`] equals [`compute_metrics`] of the whole
/// signal bit for bit.
#[derive(Debug, Clone)]
pub struct MetricsAccumulator {
    fs: f64,
    window: usize,
    alpha: f64,
    ring: Vec<f64>,
    k: usize,
    s2: f64,
    s4: f64,
    pk: f64,
    lin: f64,
    lin_max: f64,
    ex: f64,
    ex_max: f64,
}

impl MetricsAccumulator {
    /// An empty accumulator for samples at `fs` (Hz) with running-r.m.s. integration time
    /// `tau_s` (s).
    pub fn new(fs: f64, tau_s: f64) -> Result<Self, ComfortError> {
        if !(fs.is_finite() && fs > 0.0) {
            return Err(ComfortError::BadOption {
                option: "sample_rate_hz",
                reason: format!("must be > 0, got {fs}"),
            });
        }
        if !(tau_s.is_finite() && tau_s > 0.0) {
            return Err(ComfortError::BadOption {
                option: "integration_time_s",
                reason: format!("must be > 0, got {tau_s}"),
            });
        }
        let window = mtvv_window_samples(fs, tau_s);
        Ok(Self {
            fs,
            window,
            alpha: (-1.0 / (tau_s * fs)).exp(),
            ring: vec![0.0; window],
            k: 0,
            s2: 0.0,
            s4: 0.0,
            pk: 0.0,
            lin: 0.0,
            lin_max: 0.0,
            ex: 0.0,
            ex_max: 0.0,
        })
    }

    /// Adds one weighted sample.
    pub fn push(&mut self, x: f64) -> Result<(), ComfortError> {
        if !x.is_finite() {
            return Err(ComfortError::NonFinite { index: self.k, value: x });
        }
        let (k, window) = (self.k, self.window);
        let x2 = x * x;
        self.s2 += x2;
        self.s4 += x2 * x2;
        self.pk = self.pk.max(x.abs());
        self.lin += x2;
        let slot = k % window;
        if k >= window {
            let o = self.ring[slot];
            self.lin -= o * o;
        }
        self.ring[slot] = x;
        // Recompute now and then so that the running sum does not drift (oldest first).
        if k % 65536 == 65535 {
            let from = (k + 1).saturating_sub(window);
            self.lin = (from..=k).map(|j| self.ring[j % window]).map(|v| v * v).sum();
        }
        self.lin_max = self.lin_max.max(self.lin);
        self.ex = self.alpha * self.ex + (1.0 - self.alpha) * x2;
        self.ex_max = self.ex_max.max(self.ex);
        self.k += 1;
        Ok(())
    }

    /// Samples pushed so far.
    pub fn samples(&self) -> usize {
        self.k
    }

    /// The metrics of the samples pushed so far.
    pub fn finish(&self) -> Result<Metrics, ComfortError> {
        if self.k == 0 {
            return Err(ComfortError::NoSamples("empty signal".into()));
        }
        let fs = self.fs;
        let n = self.k as f64;
        let rms = (self.s2 / n).sqrt();
        let duration_s = n / fs;
        let vdv = (self.s4 / fs).powf(0.25);
        // A record shorter than one integration time has no full window: the
        // running r.m.s. integrates over the record, its maximum is the
        // record's r.m.s. (the linear sum over every sample, divided by their
        // number; not by the window's, which would scale a_w down by T/τ).
        let (mtvv_linear, mtvv_exponential, integration) = if self.k < self.window {
            (rms, rms, duration_s)
        } else {
            ((self.lin_max.max(0.0) / self.window as f64).sqrt(), self.ex_max.sqrt(), self.window as f64 / fs)
        };
        Ok(Metrics::from_values(
            rms,
            vdv,
            (self.s2 / fs).sqrt(),
            [mtvv_linear, mtvv_exponential],
            integration,
            self.pk,
            duration_s,
        ))
    }
}

impl Metrics {
    /// The metrics from their values (units as on the fields): the ratios of
    /// ISO 2631-1 6.3, the crest factor and the flags derived in this one
    /// place, for a record's [`MetricsAccumulator`] and for values kept
    /// elsewhere (a simulated response's statistics). `mtvv` is
    /// `[linear, exponential]`, over `mtvv_integration_s`.
    pub fn from_values(
        rms: f64,
        vdv: f64,
        msdv: f64,
        mtvv: [f64; 2],
        mtvv_integration_s: f64,
        peak: f64,
        duration_s: f64,
    ) -> Metrics {
        let ratio = |num: f64, den: f64| if den > 0.0 { num / den } else { 0.0 };
        let mtvv_ratio = ratio(mtvv[0], rms);
        let vdv_ratio = ratio(vdv, rms * duration_s.powf(0.25));
        let crest_factor = ratio(peak, rms);
        Metrics {
            rms,
            vdv,
            msdv,
            mtvv_linear: mtvv[0],
            mtvv_exponential: mtvv[1],
            mtvv_integration_s,
            peak,
            crest_factor,
            duration_s,
            mtvv_ratio,
            vdv_ratio,
            mtvv_ratio_exceeded: mtvv_ratio > MTVV_RATIO_LIMIT,
            vdv_ratio_exceeded: vdv_ratio > VDV_RATIO_LIMIT,
            crest_factor_exceeded: crest_factor > CREST_FACTOR_LIMIT,
        }
    }
}
