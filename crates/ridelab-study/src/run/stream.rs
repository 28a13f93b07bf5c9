//! Online statistics of a run's named responses: the one implementation of
//! them, fed sample by sample by a run or, from a record, by
//! [`evaluate_responses`].
//!
//! [`StreamingEvaluation`] is a [`SampleSink`]: it takes each sample as the
//! run produces it and keeps, per response, only running sums (r.m.s.,
//! mean, peak), the frequency weighting's block state
//! ([`ridelab_comfort::ExactWeightingStream`] or the IIR filter), the
//! weighted metrics' accumulator (VDV, crest factor, and a ring buffer of
//! one integration time for the running r.m.s./MTVV), the Wf-weighted
//! signal's for the MSDV and a Welch
//! accumulator (one segment). Memory does not grow with the duration (a few
//! hundred kB per response at 512 Hz), against 24 bytes per sample and
//! response in memory.
//!
//! The accumulators are those the whole-record functions of
//! `ridelab-comfort` and `ridelab-signal` are built on, so the numbers equal
//! [`ridelab_comfort::evaluate_channel`] and [`ridelab_signal::welch`] on the
//! recorded samples (`tests/streaming.rs` holds a run evaluated as it goes
//! and from its record to 1e-12; they agree to the last bit). The statistics
//! window and the Welch segment length are fixed before the run from the
//! sample times `t_k = k/fs` the integrator produces.

use crate::response::{
    response_samples, unit_of, window_start, EvaluationError, EvaluationSettings, ResponseReport,
    ResponseSummary, StudyError,
};
use ridelab_comfort::{
    ComfortError, ExactWeightingStream, IirWeightingFilter, MetricsAccumulator, Realisation, Weighting,
};
use ridelab_model::run::{sample_count, RunOutput, SampleSink};
use ridelab_model::vehicle::{Quantity, ResponseDef};
use ridelab_model::{Assembly, RunConfig, RunError};
use ridelab_signal::WelchAccumulator;
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

enum Weighter {
    Exact(Box<ExactWeightingStream>),
    Iir(Box<IirWeightingFilter>),
}

struct Weighted {
    weighting: Weighting,
    filter: Weighter,
    /// Weighted outputs not yet taken.
    out: Vec<f64>,
    /// Index of the next weighted output.
    next: usize,
    metrics: MetricsAccumulator,
}

/// One response's source in the state and its accumulators.
pub(crate) struct Channel {
    name: String,
    dof: String,
    quantity: Quantity,
    unit: String,
    /// Index into `y` (displacement, velocity) or `dy` (acceleration).
    index: usize,
    from_rate: bool,
    sum2: f64,
    sum: f64,
    peak: f64,
    count: usize,
    welch: WelchAccumulator,
    weighted: Option<Weighted>,
    /// The Wf-weighted signal of a weighted response, for its MSDV (ISO
    /// 2631-1 9.2.2), where its own weighting is another.
    motion: Option<Weighted>,
    kept: Vec<f64>,
}

/// Online statistics and ISO 2631-1 evaluation of every response of a run.
pub struct StreamingEvaluation {
    channels: Vec<Channel>,
    settle_s: f64,
    sample_rate_hz: f64,
    /// Index of the next sample.
    k: usize,
    /// Index of the first sample of the statistics window.
    start: usize,
    /// First weighted sample taken into the metrics (set at the window's first sample).
    k0: Option<usize>,
    expected: usize,
    keep_window_s: Option<(f64, f64)>,
    kept_time_s: Vec<f64>,
    cancel: Option<Arc<AtomicBool>>,
    failure: Option<EvaluationError>,
    peaks: ridelab_signal::PeakOptions,
}

impl std::fmt::Debug for StreamingEvaluation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StreamingEvaluation")
            .field("responses", &self.channels.iter().map(|c| &c.name).collect::<Vec<_>>())
            .field("samples", &self.k)
            .finish()
    }
}

/// Index of the first sample `t_k = k*dt` with `t_k >= settle - 1e-9` (as
/// [`crate::response::window_start`] finds it in a record).
fn first_window_sample(settle_s: f64, dt: f64) -> usize {
    let mut k = ((settle_s - 1e-9) / dt).ceil().max(0.0) as usize;
    while k > 0 && (k - 1) as f64 * dt >= settle_s - 1e-9 {
        k -= 1;
    }
    while (k as f64 * dt) < settle_s - 1e-9 {
        k += 1;
    }
    k
}

impl StreamingEvaluation {
    /// A sink for a run of `config` of `asm`, evaluating `responses` over
    /// `[settle_s, T]` like [`evaluate_responses`] with
    /// `settings`. `keep_window_s = Some((t0, t1))` also keeps the response
    /// samples with `t0 <= t <= t1` (for figures).
    pub fn new(
        asm: &Assembly,
        responses: &[ResponseDef],
        config: &RunConfig,
        settle_s: f64,
        settings: &EvaluationSettings,
        keep_window_s: Option<(f64, f64)>,
    ) -> Result<Self, EvaluationError> {
        let fs = config.sample_rate_hz;
        let expected = sample_count(config);
        let start = first_window_sample(settle_s, 1.0 / fs);
        if start >= expected {
            return Err(StudyError::EmptyWindow { settle_s, duration_s: config.duration_s }.into());
        }
        Self::with_window(asm, responses, fs, settle_s, start, expected, settings, keep_window_s)
    }

    /// A sink for `expected` samples at `fs` (Hz) whose statistics window
    /// starts at sample `start < expected` (the settle time `settle_s`, s,
    /// only names it in errors); [`Self::new`] finds both from a run's
    /// configuration, [`evaluate_responses`] from a record.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn with_window(
        asm: &Assembly,
        responses: &[ResponseDef],
        fs: f64,
        settle_s: f64,
        start: usize,
        expected: usize,
        settings: &EvaluationSettings,
        keep_window_s: Option<(f64, f64)>,
    ) -> Result<Self, EvaluationError> {
        let window_len = expected - start;
        let n = asm.n_dof();
        let opts = &settings.comfort;
        let mut channels = Vec::with_capacity(responses.len());
        for r in responses {
            let d = asm.dof_index(&r.dof).ok_or_else(|| StudyError::NotRecorded(r.name.clone()))?;
            let (index, from_rate) = match r.quantity {
                Quantity::Displacement => (d, false),
                Quantity::Velocity => (n + d, false),
                Quantity::Acceleration => (n + d, true),
            };
            let mut welch_opts = opts.welch.clone();
            if welch_opts.segment_length > window_len {
                welch_opts.segment_length = window_len.next_power_of_two() / 2;
            }
            let welch = WelchAccumulator::new(fs, &welch_opts)
                .map_err(|source| EvaluationError::Signal { response: r.name.clone(), source })?;
            let comfort =
                |source: ComfortError| EvaluationError::Comfort { response: r.name.clone(), source };
            let weighter = |w: Weighting| -> Result<Weighted, EvaluationError> {
                let filter = match opts.realisation {
                    Realisation::Exact => {
                        Weighter::Exact(Box::new(ExactWeightingStream::new(fs, w).map_err(comfort)?))
                    }
                    Realisation::Iir => {
                        Weighter::Iir(Box::new(IirWeightingFilter::new(w, fs).map_err(comfort)?))
                    }
                };
                let metrics = MetricsAccumulator::new(fs, opts.integration_time_s).map_err(comfort)?;
                Ok(Weighted { weighting: w, filter, out: Vec::new(), next: 0, metrics })
            };
            let (weighted, motion) = match &r.weighting {
                None => (None, None),
                Some(wname) => {
                    let w: Weighting = wname.parse().map_err(|_| EvaluationError::UnknownWeighting {
                        response: r.name.clone(),
                        weighting: wname.clone(),
                    })?;
                    // MSDV is defined for translation (ISO 2631-1 9.2.2: vertical); a
                    // rotational response has none.
                    let translational = asm.dof_units[d] == "m";
                    let motion = if w == Weighting::Wf || !translational {
                        None
                    } else {
                        Some(weighter(Weighting::Wf)?)
                    };
                    (Some(weighter(w)?), motion)
                }
            };
            channels.push(Channel {
                name: r.name.clone(),
                dof: r.dof.clone(),
                quantity: r.quantity,
                unit: unit_of(asm.dof_units[d], r.quantity),
                index,
                from_rate,
                sum2: 0.0,
                sum: 0.0,
                peak: 0.0,
                count: 0,
                welch,
                weighted,
                motion,
                kept: Vec::new(),
            });
        }
        Ok(Self {
            channels,
            settle_s,
            sample_rate_hz: fs,
            k: 0,
            start,
            k0: None,
            expected,
            keep_window_s,
            kept_time_s: Vec::new(),
            cancel: None,
            failure: None,
            peaks: opts.peaks.clone(),
        })
    }

    /// Makes the run stop with [`RunError::Interrupted`] once `flag` is set.
    pub fn with_cancel(mut self, flag: Arc<AtomicBool>) -> Self {
        self.cancel = Some(flag);
        self
    }

    fn take_weighted(w: &mut Weighted, k0: Option<usize>) -> Result<(), ComfortError> {
        for &x in &w.out {
            if k0.is_some_and(|k0| w.next >= k0) {
                w.metrics.push(x)?;
            }
            w.next += 1;
        }
        w.out.clear();
        Ok(())
    }

    /// Takes the sample at `t_s` (s) of a run's state `y` and rate `dy`.
    fn push_sample(&mut self, t_s: f64, y: &[f64], dy: &[f64]) -> Result<(), EvaluationError> {
        self.push_values(t_s, |_, c| if c.from_rate { dy[c.index] } else { y[c.index] })
    }

    /// Takes the sample at `t_s` (s) whose value for response `i` (in the
    /// order given to the constructor) is `value(i, ..)`.
    pub(crate) fn push_values(
        &mut self,
        t_s: f64,
        value: impl Fn(usize, &Channel) -> f64,
    ) -> Result<(), EvaluationError> {
        let in_window = self.k >= self.start;
        if self.k == self.start {
            // As evaluate_channel finds its first sample from the window's start time.
            self.k0 = Some(ridelab_comfort::first_sample_at(t_s, self.sample_rate_hz));
        }
        let keep = self.keep_window_s.is_some_and(|(a, b)| t_s >= a && t_s <= b);
        if keep {
            self.kept_time_s.push(t_s);
        }
        let k0 = self.k0;
        for (i, c) in self.channels.iter_mut().enumerate() {
            let x = value(i, c);
            if in_window {
                c.sum2 += x * x;
                c.sum += x;
                c.peak = c.peak.max(x.abs());
                c.count += 1;
                c.welch
                    .push(x)
                    .map_err(|source| EvaluationError::Signal { response: c.name.clone(), source })?;
            }
            if keep {
                c.kept.push(x);
            }
            for w in [&mut c.weighted, &mut c.motion].into_iter().flatten() {
                let comfort = |source| EvaluationError::Comfort { response: c.name.clone(), source };
                match &mut w.filter {
                    Weighter::Exact(f) => f.push(x, &mut w.out).map_err(comfort)?,
                    Weighter::Iir(f) => w.out.push(f.process(x)),
                }
                Self::take_weighted(w, k0).map_err(comfort)?;
            }
        }
        self.k += 1;
        Ok(())
    }

    /// The statistics and evaluation of every response, keyed by response
    /// name, plus the kept window's sample times and samples.
    #[allow(clippy::type_complexity)]
    pub fn finish(
        mut self,
    ) -> Result<(BTreeMap<String, ResponseReport>, Vec<f64>, BTreeMap<String, Vec<f64>>), EvaluationError>
    {
        if let Some(e) = self.failure.take() {
            return Err(e);
        }
        if self.k <= self.start {
            return Err(StudyError::EmptyWindow {
                settle_s: self.settle_s,
                duration_s: self.k as f64 / self.sample_rate_hz,
            }
            .into());
        }
        let k0 = self.k0;
        let mut map = BTreeMap::new();
        let mut kept = BTreeMap::new();
        for mut c in self.channels {
            let name = c.name.clone();
            let n = c.count as f64;
            let summary = ResponseSummary {
                dof: c.dof.clone(),
                quantity: c.quantity,
                unit: c.unit.clone(),
                rms: (c.sum2 / n).sqrt(),
                peak: c.peak,
                mean: c.sum / n,
                samples: c.count,
            };
            let psd = c
                .welch
                .finish()
                .map_err(|source| EvaluationError::Signal { response: name.clone(), source })?;
            let peaks = ridelab_signal::find_peaks(&psd, &self.peaks);
            let max_psd_below_4hz = crate::response::max_psd_below(&psd, 4.0);
            let mut rep = ResponseReport {
                summary,
                weighting: None,
                weighted_rms: None,
                vdv: None,
                msdv: None,
                mtvv: None,
                mtvv_exponential: None,
                crest_factor: None,
                basic_method_sufficient: None,
                peaks,
                max_psd_below_4hz,
                psd,
            };
            let comfort = |source| EvaluationError::Comfort { response: name.clone(), source };
            let finish =
                |mut w: Weighted| -> Result<(Weighting, ridelab_comfort::metrics::Metrics), EvaluationError> {
                    if let Weighter::Exact(f) = &mut w.filter {
                        f.finish(&mut w.out).map_err(comfort)?;
                    }
                    Self::take_weighted(&mut w, k0).map_err(comfort)?;
                    Ok((w.weighting, w.metrics.finish().map_err(comfort)?))
                };
            let translational = c.unit.starts_with("m/") || c.unit == "m";
            let motion_msdv = match c.motion.take() {
                Some(w) => Some(finish(w)?.1.msdv),
                None => None,
            };
            if let Some(w) = c.weighted.take() {
                let (weighting, m) = finish(w)?;
                rep.weighting = Some(weighting.to_string());
                rep.weighted_rms = Some(m.rms);
                rep.vdv = Some(m.vdv);
                rep.msdv = match (weighting, translational) {
                    (_, false) => None,
                    (Weighting::Wf, true) => Some(m.msdv),
                    (_, true) => motion_msdv,
                };
                rep.mtvv = Some(m.mtvv_linear);
                rep.mtvv_exponential = Some(m.mtvv_exponential);
                rep.crest_factor = Some(m.crest_factor);
                rep.basic_method_sufficient = Some(m.basic_method_sufficient());
            }
            if self.keep_window_s.is_some() {
                kept.insert(name.clone(), std::mem::take(&mut c.kept));
            }
            map.insert(name, rep);
        }
        Ok((map, self.kept_time_s, kept))
    }

    /// Samples taken so far, and the number the run is expected to produce.
    pub fn progress(&self) -> (usize, usize) {
        (self.k, self.expected)
    }
}

impl SampleSink for StreamingEvaluation {
    fn push(&mut self, t_s: f64, y: &[f64], dy: &[f64]) -> Result<(), RunError> {
        if let Err(e) = self.push_sample(t_s, y, dy) {
            let reason = e.to_string();
            // Kept for `finish`; the run stops.
            self.failure = Some(e);
            return Err(RunError::Sink { reason });
        }
        Ok(())
    }

    fn cancelled(&self) -> bool {
        self.cancel.as_ref().is_some_and(|f| f.load(Ordering::Relaxed))
    }
}

/// A sink that feeds two sinks (e.g. online statistics and a file writer).
pub struct Tee<'a>(pub &'a mut dyn SampleSink, pub &'a mut dyn SampleSink);

impl SampleSink for Tee<'_> {
    fn push(&mut self, t_s: f64, y: &[f64], dy: &[f64]) -> Result<(), RunError> {
        self.0.push(t_s, y, dy)?;
        self.1.push(t_s, y, dy)
    }
    fn cancelled(&self) -> bool {
        self.0.cancelled() || self.1.cancelled()
    }
}

/// Statistics, PSD peaks and (where the response names a weighting) the
/// ISO 2631-1 evaluation of every response of a recorded run, keyed by
/// response name.
///
/// One code path with the online statistics: the record's samples are fed,
/// in order, through a [`StreamingEvaluation`] whose statistics window starts
/// at the first recorded time `>= settle_s` (within 1e-9 s), so a run
/// evaluated from its record and one evaluated as it goes give the same
/// numbers to the last bit. `sample_rate_hz` is the record's sample rate, Hz.
pub fn evaluate_responses(
    asm: &Assembly,
    responses: &[ResponseDef],
    out: &RunOutput,
    settle_s: f64,
    sample_rate_hz: f64,
    settings: &EvaluationSettings,
) -> Result<BTreeMap<String, ResponseReport>, EvaluationError> {
    let start = window_start(&out.time_s, settle_s);
    if start >= out.time_s.len() {
        return Err(StudyError::EmptyWindow {
            settle_s,
            duration_s: out.time_s.last().copied().unwrap_or(0.0),
        }
        .into());
    }
    let series = responses.iter().map(|r| response_samples(asm, out, r)).collect::<Result<Vec<_>, _>>()?;
    let mut stream = StreamingEvaluation::with_window(
        asm,
        responses,
        sample_rate_hz,
        settle_s,
        start,
        out.time_s.len(),
        settings,
        None,
    )?;
    for (k, &t_s) in out.time_s.iter().enumerate() {
        stream.push_values(t_s, |i, _| series[i][k])?;
    }
    Ok(stream.finish()?.0)
}
