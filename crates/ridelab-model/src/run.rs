//! One simulation run: equilibrium, integration, sampled output.
//!
//! The run starts at rest in static equilibrium ([`crate::equilibrium`]),
//! integrates with the chosen [`Integrator`] ([`crate::solver::exprk`] by
//! default, or [`crate::solver::dopri5`]) and samples the state at
//! `t_k = k/fs`, k = 0, 1, ... up to the duration (both ends included); the
//! accelerations at each sample come from the equations of motion at the
//! sampled state.

use crate::assembly::{Assembly, Inputs};
use crate::equilibrium::{static_equilibrium, Equilibrium};
use crate::error::RunError;
use crate::solver::exprk::{self, ExpRkOptions};
use crate::solver::split::SplitAssembly;
use crate::solver::{integrate, Dopri5Options, Integrator, OdeSystem, SolverStats, Stepping};
use ridelab_terrain::Profile;

/// Run parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct RunConfig {
    /// Simulated time T, s (> 0).
    pub duration_s: f64,
    /// Travel speed v, m/s (>= 0).
    pub speed_m_per_s: f64,
    /// Output sample rate fs, Hz (> 0).
    pub sample_rate_hz: f64,
    /// Integrator (see [`Integrator`]).
    pub integrator: Integrator,
    /// DOPRI5 stepping (default adaptive, rtol 1e-6, atol 1e-9).
    pub stepping: Stepping,
    /// Largest DOPRI5 step, s (default unbounded).
    pub max_step_s: f64,
    /// Which DOFs to record (None: all).
    pub record_dofs: Option<Vec<usize>>,
}

impl Default for RunConfig {
    fn default() -> Self {
        Self {
            duration_s: 60.0,
            speed_m_per_s: 0.83,
            sample_rate_hz: 512.0,
            integrator: Integrator::default(),
            stepping: Stepping::Adaptive { rtol: 1e-6, atol: 1e-9 },
            max_step_s: f64::INFINITY,
            record_dofs: None,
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
}

impl RunOutput {
    /// The series of DOF `dof`, if it was recorded.
    pub fn dof(&self, dof: usize) -> Option<&DofSeries> {
        self.series.iter().find(|s| s.dof == dof)
    }
}

struct System<'a> {
    asm: &'a Assembly,
    inputs: Inputs<'a>,
}

impl OdeSystem for System<'_> {
    fn state_len(&self) -> usize {
        self.asm.n_state()
    }
    fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64]) {
        self.asm.rhs(t, y, dy, &self.inputs);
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
    Ok(())
}

/// Runs `asm` on `terrain` (None: flat) with `config`.
pub fn simulate(
    asm: &Assembly,
    terrain: Option<&Profile>,
    config: &RunConfig,
) -> Result<RunOutput, RunError> {
    check_config(config)?;
    if let (Some(p), Some((lo, hi))) = (terrain, asm.terrain_range_m(config.speed_m_per_s, config.duration_s))
    {
        p.check_covers(lo, hi)?;
    }
    let inputs = Inputs { terrain, speed_m_per_s: config.speed_m_per_s, loads_on: true };
    let equilibrium = static_equilibrium(asm, &inputs)?;
    let n = asm.n_dof();
    let dofs: Vec<usize> = config.record_dofs.clone().unwrap_or_else(|| (0..n).collect());
    let n_samples = (config.duration_s * config.sample_rate_hz + 1e-9).floor() as usize + 1;
    let mut series: Vec<DofSeries> = dofs
        .iter()
        .map(|&d| DofSeries {
            dof: d,
            displacement: Vec::with_capacity(n_samples),
            velocity: Vec::with_capacity(n_samples),
            acceleration: Vec::with_capacity(n_samples),
        })
        .collect();
    let mut time_s = Vec::with_capacity(n_samples);
    let sys = System { asm, inputs };
    let mut y = equilibrium.state.clone();
    let mut dy = vec![0.0; asm.n_state()];
    let dt = 1.0 / config.sample_rate_hz;
    let mut observe = |t: f64, ys: &[f64]| {
        asm.rhs(t, ys, &mut dy, &inputs);
        time_s.push(t);
        for s in &mut series {
            s.displacement.push(ys[s.dof]);
            s.velocity.push(ys[n + s.dof]);
            s.acceleration.push(dy[n + s.dof]);
        }
        Ok(())
    };
    let stats = match config.integrator {
        Integrator::Dopri5 => {
            let opts = Dopri5Options {
                stepping: config.stepping,
                max_step_s: config.max_step_s,
                ..Default::default()
            };
            integrate(&sys, 0.0, &mut y, config.duration_s, dt, &opts, &mut observe)
        }
        Integrator::Exponential { max_step_s } => {
            let split = SplitAssembly::new(asm, &inputs, &y);
            let ns = split.model_state_len();
            let mut z = split.initial_state(0.0, &y);
            let opts = ExpRkOptions { max_step_s, ..Default::default() };
            let r = exprk::integrate(&split, 0.0, &mut z, config.duration_s, dt, &opts, |t, zs| {
                observe(t, &zs[..ns])
            });
            y.copy_from_slice(&z[..ns]);
            r
        }
    }
    .map_err(|e| add_hint(asm, e))?;
    Ok(RunOutput { equilibrium, time_s, series, stats, final_state: y })
}

/// Adds the connections acting on a diverged DOF to the error.
fn add_hint(asm: &Assembly, e: RunError) -> RunError {
    match e {
        RunError::Diverged { t_s, state, value, .. } => {
            let n = asm.n_dof();
            let idx = (0..asm.n_state()).find(|&i| asm.state_name(i) == state);
            let hint = match idx {
                Some(i) if i < 2 * n => {
                    let d = i % n;
                    let names: Vec<&str> = asm
                        .connections
                        .iter()
                        .filter(|c| {
                            c.upper.terms().any(|(j, _)| j == d)
                                || matches!(c.lower, crate::assembly::End::Body(r) if r.terms().any(|(j, _)| j == d))
                        })
                        .map(|c| c.name.as_str())
                        .collect();
                    format!(" (body `{}`; elements acting on it: {})", asm.dof_body[d], names.join(", "))
                }
                Some(_) => " (an internal state of that element)".to_string(),
                None => String::new(),
            };
            RunError::Diverged { t_s, state, value, hint }
        }
        other => other,
    }
}
