//! One simulation run: equilibrium, integration, sampled output.
//!
//! The run starts at rest in static equilibrium ([`crate::equilibrium`]),
//! integrates with the chosen [`Integrator`] ([`crate::solver::exprk`] by
//! default, or [`crate::solver::dopri5`]) and samples the state at
//! `t_k = k/fs`, k = 0, 1, ... up to the duration (both ends included); the
//! accelerations at each sample come from the equations of motion at the
//! sampled state.
//!
//! Samples go to a [`SampleSink`]: [`simulate`] keeps them in memory
//! ([`Recorder`]); [`simulate_into`] hands them to any sink (online
//! statistics, a file writer), so a long run needs no memory per sample.
//! Before integrating, the run refuses an equilibrium that is statically
//! unstable (a negative-stiffness path); while integrating it stops a run
//! whose displacements leave the model's range (`max_excursion_m`,
//! `max_excursion_rad` from equilibrium), naming the time, the DOF and the
//! element that acts on it most.

use crate::assembly::{Assembly, Inputs};
use crate::equilibrium::{static_equilibrium, Equilibrium};
use crate::error::RunError;
use crate::solver::exprk;
use crate::solver::split::SplitAssembly;
use crate::solver::{integrate_with_breaks, Integrator, OdeSystem, SolverStats};
use ridelab_terrain::Terrain;

mod stepper;
pub use stepper::{StepSample, Stepper};

/// Run parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct RunConfig {
    /// Simulated time T, s (> 0).
    pub duration_s: f64,
    /// Travel speed v, m/s (>= 0).
    pub speed_m_per_s: f64,
    /// Output sample rate fs, Hz (> 0).
    pub sample_rate_hz: f64,
    /// Integrator and its options (see [`Integrator`]; default the
    /// exponential one with [`crate::solver::DEFAULT_TOLERANCE`]).
    pub integrator: Integrator,
    /// Which DOFs to record (None: all).
    pub record_dofs: Option<Vec<usize>>,
    /// Largest excursion of a translational DOF from its equilibrium, m
    /// (default 10 m, far beyond any ride motion): beyond it the run stops
    /// as unbounded.
    pub max_excursion_m: f64,
    /// Largest excursion of a rotational DOF from its equilibrium, rad
    /// (default 1 rad, where the small-angle kinematics no longer hold).
    pub max_excursion_rad: f64,
    /// Added to every DOF's velocity at the start, m/s or rad/s (default
    /// 0: the run starts at rest in its static equilibrium). A tiny value
    /// probes how much the run's statistics depend on its initial state:
    /// the accuracy check's twin run (`ridelab_study::accuracy`), and
    /// ensembles of a chaotic regime.
    pub initial_velocity_perturbation: f64,
}

impl Default for RunConfig {
    fn default() -> Self {
        Self {
            duration_s: 60.0,
            speed_m_per_s: 0.83,
            sample_rate_hz: 512.0,
            integrator: Integrator::default(),
            record_dofs: None,
            max_excursion_m: 10.0,
            max_excursion_rad: 1.0,
            initial_velocity_perturbation: 0.0,
        }
    }
}

/// Sampled time series of one DOF: displacement, velocity, acceleration.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DofSeries {
    /// DOF index in the state vector.
    pub dof: usize,
    /// Displacement, m or rad.
    pub displacement: Vec<f64>,
    /// Velocity, m/s or rad/s.
    pub velocity: Vec<f64>,
    /// Acceleration, m/s^2 or rad/s^2.
    pub acceleration: Vec<f64>,
}

/// Where a run's samples go.
///
/// `push` is called at every sample time `t_k = k/fs` with the full state
/// `y = [q, q_dot, e]` and its rate `dy` (accelerations in `dy[n..2n]`, n
/// DOFs); an error stops the run and is returned by it.
pub trait SampleSink {
    /// Takes one sample: time `t_s` (s), state `y`, rate `dy`.
    fn push(&mut self, t_s: f64, y: &[f64], dy: &[f64]) -> Result<(), RunError>;
    /// Whether the run should stop now (checked at every sample); a run
    /// that stops so returns [`RunError::Interrupted`]. Default: never.
    fn cancelled(&self) -> bool {
        false
    }
}

/// A sink that keeps the samples of chosen DOFs in memory.
#[derive(Debug, Clone, Default)]
pub struct Recorder {
    /// Number of DOFs n of the vehicle.
    n_dof: usize,
    /// Sample times, s.
    pub time_s: Vec<f64>,
    /// Recorded DOFs.
    pub series: Vec<DofSeries>,
}

impl Recorder {
    /// A recorder of `dofs` (indices) of a vehicle with `n_dof` DOFs, with
    /// room for `capacity` samples.
    pub fn new(n_dof: usize, dofs: &[usize], capacity: usize) -> Self {
        let series = dofs
            .iter()
            .map(|&d| DofSeries {
                dof: d,
                displacement: Vec::with_capacity(capacity),
                velocity: Vec::with_capacity(capacity),
                acceleration: Vec::with_capacity(capacity),
            })
            .collect();
        Self { n_dof, time_s: Vec::with_capacity(capacity), series }
    }
}

impl SampleSink for Recorder {
    fn push(&mut self, t_s: f64, y: &[f64], dy: &[f64]) -> Result<(), RunError> {
        let n = self.n_dof;
        self.time_s.push(t_s);
        for s in &mut self.series {
            s.displacement.push(y[s.dof]);
            s.velocity.push(y[n + s.dof]);
            s.acceleration.push(dy[n + s.dof]);
        }
        Ok(())
    }
}

/// Where a run's wall-clock time went, s (measured with
/// `std::time::Instant`; two clock reads per sample, about 1-2 % of a run).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct RunTiming {
    /// Static equilibrium and its stability check.
    pub equilibrium_s: f64,
    /// From the equilibrium to the first sample: the integrator's set-up
    /// (the linearisations; the exponential integrator computes a contact
    /// set's phi-functions at its first visit, so within the integration).
    pub setup_s: f64,
    /// Inside the sample sink (statistics, file output) over all samples
    /// (timed per batch of [`SAMPLE_BATCH`] samples).
    pub sink_s: f64,
    /// The whole run, start to end.
    pub total_s: f64,
}

impl RunTiming {
    /// The integration proper: the total less equilibrium, set-up and sink, s.
    pub fn integration_s(&self) -> f64 {
        self.total_s - self.equilibrium_s - self.setup_s - self.sink_s
    }
}

/// Samples handed to the sink together, so that its time is read off the
/// clock once per batch: two clock reads per sample were 2.2-2.4 % of a
/// 60 s preset run on the project's virtual machine (perf). A sample's checks
/// (cancellation, unbounded growth) still run at the sample; a sink's
/// error surfaces at the end of the batch that holds the sample, and the
/// run then stops with it (at most this many samples integrated in vain).
pub const SAMPLE_BATCH: usize = 16;

/// Samples waiting for the sink (see [`SAMPLE_BATCH`]).
struct SampleBatch {
    /// Values per sample: `t`, then `y`, then `y'`.
    stride: usize,
    values: Vec<f64>,
    len: usize,
    capacity: usize,
}

impl SampleBatch {
    /// Room for `capacity` samples (>= 1) of a state of length `n_state`.
    fn new(n_state: usize, capacity: usize) -> Self {
        let stride = 1 + 2 * n_state;
        Self { stride, values: vec![0.0; stride * capacity.max(1)], len: 0, capacity: capacity.max(1) }
    }

    /// Keeps a sample; true when the batch is full.
    fn keep(&mut self, t: f64, y: &[f64], dy: &[f64]) -> bool {
        let v = &mut self.values[self.len * self.stride..(self.len + 1) * self.stride];
        let (head, rates) = v.split_at_mut(1 + y.len());
        head[0] = t;
        head[1..].copy_from_slice(y);
        rates.copy_from_slice(dy);
        self.len += 1;
        self.len == self.capacity
    }

    /// Hands the samples kept to `sink`, in order, adding its time to
    /// `sink_s`; stops at the first error.
    fn flush(&mut self, sink: &mut dyn SampleSink, sink_s: &mut f64) -> Result<(), RunError> {
        let n_state = (self.stride - 1) / 2;
        let start = std::time::Instant::now();
        let mut r = Ok(());
        for v in self.values.chunks_exact(self.stride).take(self.len) {
            r = sink.push(v[0], &v[1..1 + n_state], &v[1 + n_state..]);
            if r.is_err() {
                break;
            }
        }
        *sink_s += start.elapsed().as_secs_f64();
        self.len = 0;
        r
    }
}

/// What a run produces besides its samples.
#[derive(Debug, Clone)]
pub struct RunSummary {
    /// The static equilibrium the run started from.
    pub equilibrium: Equilibrium,
    /// Integrator counters.
    pub stats: SolverStats,
    /// State at the end of the run.
    pub final_state: Vec<f64>,
    /// Where the run's time went.
    pub timing: RunTiming,
    /// Warnings about the result's accuracy: steps accepted above the
    /// tolerance ([`SolverStats::unmet_steps`]).
    pub warnings: Vec<String>,
}

/// Number of samples a run of `config` produces (`t_k = k/fs <= T`).
pub fn sample_count(config: &RunConfig) -> usize {
    (config.duration_s * config.sample_rate_hz + 1e-9).floor() as usize + 1
}

/// Everything a run produces.
#[derive(Debug, Clone)]
pub struct RunOutput {
    /// The static equilibrium the run started from.
    pub equilibrium: Equilibrium,
    /// Sample times, s.
    pub time_s: Vec<f64>,
    /// Recorded DOFs.
    pub series: Vec<DofSeries>,
    /// Integrator counters.
    pub stats: SolverStats,
    /// State at the end of the run.
    pub final_state: Vec<f64>,
    /// Warnings about the result's accuracy ([`RunSummary::warnings`]).
    pub warnings: Vec<String>,
}

impl RunOutput {
    /// The series of DOF `dof`, if it was recorded.
    pub fn dof(&self, dof: usize) -> Option<&DofSeries> {
        self.series.iter().find(|s| s.dof == dof)
    }
}

/// A vehicle's equations of motion as a first-order system for the
/// integrators ([`OdeSystem`]): `y' = f(t, y)` of [`Assembly::rhs`] on
/// `inputs` (terrain, speed, loads), with the contact signature for the
/// integrators' switch count and the DOF names in error messages. The one
/// adapter of the two (the runs, the tests and the benches use it).
pub struct AssemblyOde<'a> {
    /// The assembled vehicle.
    pub asm: &'a Assembly,
    /// Terrain, speed and loads of the run.
    pub inputs: Inputs<'a>,
}

impl OdeSystem for AssemblyOde<'_> {
    fn state_len(&self) -> usize {
        self.asm.n_state()
    }
    fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64]) {
        self.asm.rhs(t, y, dy, &self.inputs);
    }
    fn rhs_with_contacts(&self, t: f64, y: &[f64], dy: &mut [f64]) -> u64 {
        self.asm.rhs_with_contacts(t, y, dy, &self.inputs)
    }
    fn contact_bits(&self) -> u64 {
        self.asm.contact_bits()
    }
    fn state_name(&self, i: usize) -> String {
        self.asm.state_name(i)
    }
}

fn check_config(c: &RunConfig) -> Result<(), RunError> {
    let p = |name: &str, reason: String| Err(RunError::Parameter { name: name.into(), reason });
    if !(c.duration_s.is_finite() && c.duration_s > 0.0) {
        return p("duration", format!("must be finite and > 0 s, got {}", c.duration_s));
    }
    if !(c.speed_m_per_s.is_finite() && c.speed_m_per_s >= 0.0) {
        return p("speed", format!("must be finite and >= 0 m/s, got {}", c.speed_m_per_s));
    }
    if !(c.sample_rate_hz.is_finite() && c.sample_rate_hz > 0.0) {
        return p("sample-rate", format!("must be finite and > 0 Hz, got {}", c.sample_rate_hz));
    }
    if c.duration_s * c.sample_rate_hz > 1e9 {
        return p("sample-rate", "more than 1e9 samples requested".into());
    }
    if !(c.max_excursion_m.is_finite() && c.max_excursion_m > 0.0) {
        return p("max_excursion_m", format!("must be finite and > 0 m, got {}", c.max_excursion_m));
    }
    if !(c.max_excursion_rad.is_finite() && c.max_excursion_rad > 0.0) {
        return p("max_excursion_rad", format!("must be finite and > 0 rad, got {}", c.max_excursion_rad));
    }
    if !(c.initial_velocity_perturbation.is_finite() && c.initial_velocity_perturbation.abs() <= 1.0) {
        return p(
            "initial_velocity_perturbation",
            format!("must be finite and within +-1 m/s (rad/s), got {}", c.initial_velocity_perturbation),
        );
    }
    Ok(())
}

/// Runs `asm` on `terrain` (None: flat) with `config`, keeping the samples
/// of `config.record_dofs` in memory.
pub fn simulate(
    asm: &Assembly,
    terrain: Option<&Terrain>,
    config: &RunConfig,
) -> Result<RunOutput, RunError> {
    check_config(config)?;
    let dofs: Vec<usize> = config.record_dofs.clone().unwrap_or_else(|| (0..asm.n_dof()).collect());
    let mut rec = Recorder::new(asm.n_dof(), &dofs, sample_count(config));
    let s = simulate_into(asm, terrain, config, &mut rec)?;
    Ok(RunOutput {
        equilibrium: s.equilibrium,
        time_s: rec.time_s,
        series: rec.series,
        stats: s.stats,
        final_state: s.final_state,
        warnings: s.warnings,
    })
}

/// Runs `asm` on `terrain` (None: flat) with `config`, handing every sample
/// to `sink` (`config.record_dofs` is not used). Memory does not grow with
/// the duration.
pub fn simulate_into(
    asm: &Assembly,
    terrain: Option<&Terrain>,
    config: &RunConfig,
    sink: &mut dyn SampleSink,
) -> Result<RunSummary, RunError> {
    run_into(asm, terrain, config, sink, SAMPLE_BATCH, &mut NoRunBreaks)
}

/// Times at which a run's integrator must land exactly (a co-simulation
/// master's communication points off the sample grid, and the points where
/// an outside input changes: [`Stepper`]), in the model's terms: at a break
/// the handler gets the model state `y = [q, q', e]` and its rate
/// `f(t, y)`, and says whether an input changed there
/// ([`crate::solver::Breaks`]).
pub(crate) trait RunBreaks {
    /// The next break, s (None: none pending).
    fn next(&self) -> Option<f64>;
    /// The run is at the break `t` (s) with state `y` and rate `dy`;
    /// returns whether an input changed there.
    fn reached(&mut self, t: f64, y: &[f64], dy: &[f64]) -> Result<bool, RunError>;
}

/// No breaks.
struct NoRunBreaks;

impl RunBreaks for NoRunBreaks {
    fn next(&self) -> Option<f64> {
        None
    }
    fn reached(&mut self, _t: f64, _y: &[f64], _dy: &[f64]) -> Result<bool, RunError> {
        Ok(false)
    }
}

/// A run's breaks for the integrator: its state turned into the model's
/// (`split`: the exponential integrator's state) and the rate evaluated.
struct ModelBreaks<'a, 'b> {
    inner: &'a mut dyn RunBreaks,
    asm: &'a Assembly,
    inputs: Inputs<'b>,
    split: Option<&'a SplitAssembly<'b>>,
    y: Vec<f64>,
    dy: Vec<f64>,
}

impl<'a, 'b> ModelBreaks<'a, 'b> {
    fn new(
        inner: &'a mut dyn RunBreaks,
        asm: &'a Assembly,
        inputs: Inputs<'b>,
        split: Option<&'a SplitAssembly<'b>>,
    ) -> Self {
        let n = asm.n_state();
        Self { inner, asm, inputs, split, y: vec![0.0; n], dy: vec![0.0; n] }
    }
}

impl crate::solver::Breaks for ModelBreaks<'_, '_> {
    fn next(&self) -> Option<f64> {
        self.inner.next()
    }
    fn reached(&mut self, t: f64, state: &[f64]) -> Result<bool, RunError> {
        match self.split {
            Some(split) => split.model_state_into(t, state, &mut self.y),
            None => self.y.copy_from_slice(state),
        }
        self.asm.rhs(t, &self.y, &mut self.dy, &self.inputs);
        self.inner.reached(t, &self.y, &self.dy)
    }
}

/// [`simulate_into`], handing the samples to `sink` in batches of `batch`
/// (1: each sample as soon as it is integrated, what [`Stepper`] needs),
/// landing on `breaks`.
pub(crate) fn run_into(
    asm: &Assembly,
    terrain: Option<&Terrain>,
    config: &RunConfig,
    sink: &mut dyn SampleSink,
    batch: usize,
    breaks: &mut dyn RunBreaks,
) -> Result<RunSummary, RunError> {
    check_config(config)?;
    if let (Some(p), Some((lo, hi))) = (terrain, asm.terrain_range_m(config.speed_m_per_s, config.duration_s))
    {
        p.check_covers(lo, hi)?;
    }
    let inputs = Inputs { terrain, speed_m_per_s: config.speed_m_per_s, loads_on: true };
    let start = std::time::Instant::now();
    let equilibrium = static_equilibrium(asm, &inputs)?;
    crate::equilibrium::check_static_stability(asm, &equilibrium, &inputs)?;
    let mut timing = RunTiming { equilibrium_s: start.elapsed().as_secs_f64(), ..Default::default() };
    let n = asm.n_dof();
    let limits: Vec<f64> = asm
        .dof_units
        .iter()
        .map(|u| if *u == "rad" { config.max_excursion_rad } else { config.max_excursion_m })
        .collect();
    let sys = AssemblyOde { asm, inputs };
    let mut y = equilibrium.state.clone();
    for v in &mut y[n..2 * n] {
        *v += config.initial_velocity_perturbation;
    }
    let mut dy = vec![0.0; asm.n_state()];
    // The last sampled state, to name the element most involved if the run fails.
    let mut last_good = (0.0, equilibrium.state.clone());
    let q_eq = &equilibrium.state[..n];
    let dt = 1.0 / config.sample_rate_hz;
    let mut first_sample = true;
    let mut batch = SampleBatch::new(asm.n_state(), batch);
    // A sample `(t, y, y')`, `y' = f(t, y)`.
    let mut observe = |t: f64, ys: &[f64], dy: &[f64]| {
        if first_sample {
            first_sample = false;
            timing.setup_s = start.elapsed().as_secs_f64() - timing.equilibrium_s;
        }
        if sink.cancelled() {
            return Err(RunError::Interrupted { t_s: t });
        }
        for i in 0..n {
            let dev = ys[i] - q_eq[i];
            if !(dev.abs() <= limits[i]) {
                return Err(RunError::Unbounded {
                    t_s: t,
                    state: asm.state_name(i),
                    excursion: dev,
                    limit: limits[i],
                    unit: asm.dof_units[i],
                    hint: most_involved(asm, i, t, ys, &inputs),
                });
            }
        }
        last_good.0 = t;
        last_good.1.copy_from_slice(ys);
        if batch.keep(t, ys, dy) {
            batch.flush(sink, &mut timing.sink_s)?;
        }
        Ok(())
    };
    let stats = match config.integrator {
        Integrator::Dopri5(opts) => {
            let mut breaks = ModelBreaks::new(breaks, asm, inputs, None);
            let observe = |t: f64, ys: &[f64]| {
                asm.rhs(t, ys, &mut dy, &inputs);
                observe(t, ys, &dy)
            };
            integrate_with_breaks(&sys, 0.0, &mut y, config.duration_s, dt, &opts, observe, &mut breaks)
        }
        Integrator::Exponential(opts) => {
            let split = SplitAssembly::new(asm, &inputs, &y);
            let mut breaks = ModelBreaks::new(breaks, asm, inputs, Some(&split));
            let ns = split.model_state_len();
            let mut z = split.initial_state(0.0, &y);
            let mut ys = vec![0.0; ns];
            let mut t_last = 0.0;
            let r = exprk::integrate_with_breaks(
                &split,
                0.0,
                &mut z,
                config.duration_s,
                dt,
                &opts,
                |t, zs, dzs| {
                    t_last = t;
                    split.model_state_into(t, zs, &mut ys);
                    match dzs {
                        Some(dzs) => split.model_derivative_into(t, &ys, dzs, &mut dy),
                        None => asm.rhs(t, &ys, &mut dy, &inputs),
                    }
                    observe(t, &ys, &dy)
                },
                &mut breaks,
            );
            let t_end = if r.is_ok() { config.duration_s } else { t_last };
            split.model_state_into(t_end, &z, &mut y);
            r
        }
    };
    // The samples still kept reach the sink whatever ended the run: a
    // sink's error among them happened first, so it is the run's.
    batch.flush(sink, &mut timing.sink_s)?;
    let stats = stats.map_err(|e| add_hint(asm, e, &last_good, &inputs))?;
    timing.total_s = start.elapsed().as_secs_f64();
    let mut warnings = Vec::new();
    if stats.unmet_steps > 0 {
        warnings.push(format!(
            "{} of {} steps were accepted above the tolerance at the finest step {:.3e} s (largest estimate {:.2e} of the tolerance): raise the integrator's error levels or use --integrator dopri5",
            stats.unmet_steps, stats.accepted, stats.smallest_step_s, stats.max_error_ratio
        ));
    }
    Ok(RunSummary { equilibrium, stats, final_state: y, timing, warnings })
}

/// The connection acting on DOF `d` with the largest generalized force on
/// it at `(t, y)`, as error text.
fn most_involved(asm: &Assembly, d: usize, t: f64, y: &[f64], inputs: &Inputs) -> String {
    let forces = asm.connection_forces(t, y, inputs);
    let mut best: Option<(usize, f64)> = None;
    for (ci, c) in asm.connections.iter().enumerate() {
        let mut q = c.upper.terms().filter(|&(j, _)| j == d).map(|(_, cj)| cj * forces[ci]).sum::<f64>();
        if let crate::assembly::End::Body(r) = c.lower {
            q -= r.terms().filter(|&(j, _)| j == d).map(|(_, cj)| cj * forces[ci]).sum::<f64>();
        }
        if q != 0.0 && best.is_none_or(|(_, b)| q.abs() > b.abs()) {
            best = Some((ci, q));
        }
    }
    let unit = if asm.dof_units[d] == "rad" { "N m" } else { "N" };
    match best {
        Some((ci, q)) => format!(
            " (body `{}`; element most involved: `{}`, generalized force {q:.4e} {unit} on `{}` at t = {t:.6} s)",
            asm.dof_body[d], asm.connections[ci].name, asm.dof_names[d]
        ),
        None => format!(" (body `{}`; no element acts on it)", asm.dof_body[d]),
    }
}

/// Adds the element most involved to a divergence: judged at the last
/// sampled (finite) state.
fn add_hint(asm: &Assembly, e: RunError, last_good: &(f64, Vec<f64>), inputs: &Inputs) -> RunError {
    match e {
        RunError::Diverged { t_s, state, value, .. } => {
            let n = asm.n_dof();
            let idx = (0..asm.n_state()).find(|&i| asm.state_name(i) == state);
            let hint = match idx {
                Some(i) if i < 2 * n => most_involved(asm, i % n, last_good.0, &last_good.1, inputs),
                Some(i) => {
                    let name = &asm.state_names[i - 2 * n].0;
                    let owner = name.rsplit_once('.').map_or(name.as_str(), |(c, _)| c);
                    format!(" (an internal state of element `{owner}`)")
                }
                None => String::new(),
            };
            RunError::Diverged { t_s, state, value, hint }
        }
        other => other,
    }
}
