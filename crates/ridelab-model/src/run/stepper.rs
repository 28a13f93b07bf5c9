//! A run advanced from outside, one communication step at a time: what a
//! co-simulation master (an FMU's `doStep`, `ridelab-fmi`) needs.
//!
//! [`Stepper`] runs the very run of [`super::simulate_into`] (the same
//! checks, equilibrium, integrator and sample grid `t_k = k/fs`) on a
//! thread of its own, and holds it at each communication point, which may
//! be any time of the run:
//!
//! - **On the sample grid** (`t = k/fs` within 1e-6 of a sample interval),
//!   the run is held at its own sample `k`: the run's sink hands each
//!   sample over a channel and, at the one the caller asked for, waits
//!   until the caller asks for a later point. Stepped so, the samples of a
//!   run are those of one run to T, bit for bit, and nothing of the
//!   integrator is restarted or changed.
//! - **Off the grid**, the integrator lands exactly on the point
//!   ([`crate::solver::Breaks`]: the step that would cross it is clipped to
//!   end there), hands over the state there and the rate from the
//!   equations of motion there, waits, and goes on; the run's own samples
//!   at `k/fs` go on as before. Its accuracy is the integrator's at its
//!   tolerance, as at any step end.
//!
//! Between two calls of [`Stepper::advance_to`] the caller may set the
//! run's outside inputs ([`ExternalCommand`]: the valves' commands in
//! [`crate::control::Controller::external`], the loads' gates in
//! [`crate::assembly::Load::gate`]). A value set is applied at the
//! communication point where it was set: the integrator lands exactly on
//! that point (where the point was a sample inside a step, the step is
//! retaken from its start to end there, reading the old values), applies
//! the values, and restarts from the state there (the right-hand side
//! evaluated again; a load's gate sets its rotation states,
//! [`crate::solver::split`]). So an input set at a point acts from that
//! point on, with either integrator, and a run whose inputs are never
//! changed is the one run, bit for bit.

use super::{run_into, RunBreaks, RunConfig, RunSummary, SampleSink};
use crate::assembly::Assembly;
use crate::control::ExternalCommand;
use crate::error::RunError;
use ridelab_terrain::Terrain;
use std::cell::RefCell;
use std::rc::Rc;
use std::sync::mpsc::{channel, Receiver, Sender};
use std::thread::JoinHandle;

/// One sample of a stepped run: time `t_s` (s), state `y = [q, q', e]`
/// and its rate `dy` (accelerations in `dy[n..2n]`), as a [`SampleSink`]
/// receives them.
#[derive(Debug, Clone, PartialEq)]
pub struct StepSample {
    /// Sample time, s (`k/fs`, or the communication point off the grid).
    pub t_s: f64,
    /// State `[q, q', e]` (m or rad, m/s or rad/s, internal states' units).
    pub y: Vec<f64>,
    /// Its rate `f(t, y)` (accelerations, m/s^2 or rad/s^2, in `dy[n..2n]`).
    pub dy: Vec<f64>,
}

/// The caller's order to the run: go on to `t_s` (s; `k`: the sample `k`
/// on the grid, None: off the grid), applying the inputs set at the point
/// where the run is held first when `apply`.
struct Order {
    t_s: f64,
    k: Option<u64>,
    apply: bool,
}

/// The run's side of the hand-over, shared by its sink and its breaks
/// (both on the run's thread).
struct Control {
    samples: Sender<StepSample>,
    orders: Receiver<Order>,
    /// The sample to hold at (on the grid).
    hold_k: Option<u64>,
    /// The point to land on and hold at (off the grid), s.
    stop_at: Option<f64>,
    /// Where to apply the inputs set (the point the run was held at), s.
    apply_at: Option<f64>,
    inputs: Vec<ExternalCommand>,
}

impl Control {
    /// Hands a sample (or a point's state) to the caller.
    fn send(&self, t_s: f64, y: &[f64], dy: &[f64]) -> Result<(), RunError> {
        let sample = StepSample { t_s, y: y.to_vec(), dy: dy.to_vec() };
        self.samples.send(sample).map_err(|_| RunError::Interrupted { t_s })
    }

    /// Waits, held at `t_s`, for the caller's next order.
    fn wait(&mut self, t_s: f64) -> Result<(), RunError> {
        // The stepper was dropped: the run stops here.
        let order = self.orders.recv().map_err(|_| RunError::Interrupted { t_s })?;
        if order.apply {
            self.apply_at = Some(t_s);
        }
        (self.hold_k, self.stop_at) = match order.k {
            Some(k) => (Some(k), None),
            None => (None, Some(order.t_s)),
        };
        Ok(())
    }
}

/// The run's sink on its thread: each sample to the caller; held at the
/// one the caller waits for.
struct HandOver {
    control: Rc<RefCell<Control>>,
    fs: f64,
}

impl SampleSink for HandOver {
    fn push(&mut self, t_s: f64, y: &[f64], dy: &[f64]) -> Result<(), RunError> {
        let mut c = self.control.borrow_mut();
        c.send(t_s, y, dy)?;
        let k = (t_s * self.fs).round() as u64;
        while c.hold_k.is_some_and(|h| k >= h) {
            c.wait(t_s)?;
        }
        Ok(())
    }
}

/// The run's breaks on its thread: the point off the grid and the point
/// where inputs were set.
struct Points {
    control: Rc<RefCell<Control>>,
}

impl RunBreaks for Points {
    fn next(&self) -> Option<f64> {
        let c = self.control.borrow();
        match (c.apply_at, c.stop_at) {
            (Some(a), Some(s)) => Some(a.min(s)),
            (a, s) => a.or(s),
        }
    }

    fn reached(&mut self, t: f64, y: &[f64], dy: &[f64]) -> Result<bool, RunError> {
        let mut c = self.control.borrow_mut();
        let mut changed = false;
        loop {
            if c.apply_at.is_some_and(|a| a <= t) {
                c.apply_at = None;
                for input in &c.inputs {
                    changed |= input.apply();
                }
            }
            match c.stop_at.filter(|&s| s <= t) {
                Some(s) => {
                    c.stop_at = None;
                    c.send(s, y, dy)?;
                    // The next order may apply inputs here: the loop's head.
                    c.wait(s)?;
                }
                None => return Ok(changed),
            }
        }
    }
}

/// The outside inputs of `asm`: its valves' commands and its loads' gates.
fn outside_inputs(asm: &Assembly) -> Vec<ExternalCommand> {
    let commands = asm.controllers.iter().filter_map(|c| c.external.clone());
    commands.chain(asm.loads.iter().filter_map(|l| l.gate.clone())).collect()
}

/// A run advanced in communication steps (see the module docs).
pub struct Stepper {
    orders: Option<Sender<Order>>,
    samples: Receiver<StepSample>,
    thread: Option<JoinHandle<Result<RunSummary, RunError>>>,
    last: StepSample,
    inputs: Vec<ExternalCommand>,
    end_s: f64,
    fs: f64,
    /// Why the run ended, once its thread is joined.
    ended: Option<String>,
}

impl std::fmt::Debug for Stepper {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Stepper").field("t_s", &self.last.t_s).field("end_s", &self.end_s).finish()
    }
}

impl Stepper {
    /// Starts the run of `asm` on `terrain` (None: flat) with `config`
    /// (`config.duration_s` the last time it can be advanced to) and
    /// returns when its first sample, at t = 0, is there: the equilibrium
    /// and the run's checks are done, and their errors returned here. The
    /// outside inputs' values set before the start act from t = 0.
    pub fn start(asm: Assembly, terrain: Option<Terrain>, config: RunConfig) -> Result<Self, RunError> {
        let fs = config.sample_rate_hz;
        let (sample_tx, samples) = channel();
        let (orders, order_rx) = channel();
        let end_s = config.duration_s;
        let inputs = outside_inputs(&asm);
        for input in &inputs {
            input.apply();
        }
        let thread_inputs = inputs.clone();
        let thread = std::thread::Builder::new()
            .name("ridelab-stepper".into())
            .spawn(move || {
                let control = Rc::new(RefCell::new(Control {
                    samples: sample_tx,
                    orders: order_rx,
                    hold_k: Some(0),
                    stop_at: None,
                    apply_at: None,
                    inputs: thread_inputs,
                }));
                let mut sink = HandOver { control: control.clone(), fs };
                let mut points = Points { control };
                run_into(&asm, terrain.as_ref(), &config, &mut sink, 1, &mut points)
            })
            .map_err(|e| RunError::Parameter { name: "stepper".into(), reason: format!("no thread: {e}") })?;
        let mut s = Self {
            orders: Some(orders),
            samples,
            thread: Some(thread),
            last: StepSample { t_s: 0.0, y: Vec::new(), dy: Vec::new() },
            inputs,
            end_s,
            fs,
            ended: None,
        };
        match s.samples.recv() {
            Ok(first) => {
                s.last = first;
                Ok(s)
            }
            Err(_) => Err(s.join_error()),
        }
    }

    /// The latest sample (at [`Self::time_s`]).
    pub fn sample(&self) -> &StepSample {
        &self.last
    }

    /// The time of the latest sample, s.
    pub fn time_s(&self) -> f64 {
        self.last.t_s
    }

    /// The index `k` of a time `t_s` on the sample grid `k/fs`, if it is
    /// on it (within 1e-6 of a sample interval).
    pub fn grid_index(&self, t_s: f64) -> Option<u64> {
        let x = t_s * self.fs;
        let k = x.round();
        ((x - k).abs() <= 1e-6 && k >= 0.0).then_some(k as u64)
    }

    /// Advances the run to `t_s` (s; any time from the latest point to the
    /// run's duration) and returns the state there: the run's sample where
    /// `t_s` is on the sample grid, else the integrator's state landed on
    /// `t_s`. Outside inputs set since the latest point act from it on.
    pub fn advance_to(&mut self, t_s: f64) -> Result<&StepSample, RunError> {
        let bad = |reason: String| Err(RunError::Parameter { name: "communication point".into(), reason });
        let now = self.last.t_s;
        let k = self.grid_index(t_s);
        let same = match k {
            Some(k) => self.grid_index(now) == Some(k),
            None => t_s == now,
        };
        if same {
            return Ok(&self.last);
        }
        if !(t_s > now) {
            return bad(format!("t = {t_s} s is before the run's time {now} s"));
        }
        if k.map_or(t_s, |k| k as f64 / self.fs) > self.end_s * (1.0 + 1e-12) {
            return bad(format!("t = {t_s} s is after the run's end {} s", self.end_s));
        }
        if let Some(m) = &self.ended {
            return Err(ended_error(m.clone()));
        }
        // Within round-off beyond the end: the end, which the run lands on.
        let t_s = if k.is_none() && t_s > self.end_s { self.end_s } else { t_s };
        let apply = self.inputs.iter().any(ExternalCommand::pending);
        let sent = self.orders.as_ref().is_some_and(|o| o.send(Order { t_s, k, apply }).is_ok());
        if !sent {
            return Err(self.join_error());
        }
        loop {
            match self.samples.recv() {
                Ok(s) => {
                    let done = match k {
                        Some(k) => self.grid_index(s.t_s) == Some(k),
                        None => s.t_s == t_s,
                    };
                    self.last = s;
                    if done {
                        return Ok(&self.last);
                    }
                }
                Err(_) => return Err(self.join_error()),
            }
        }
    }

    /// Waits for the run's thread and returns its error (the thread ended
    /// before the sample asked for): the run's own error the first time,
    /// its message after.
    fn join_error(&mut self) -> RunError {
        if let Some(m) = &self.ended {
            return ended_error(m.clone());
        }
        let (err, msg) = match self.thread.take().map(JoinHandle::join) {
            Some(Ok(Ok(_))) => (None, "the run has ended".to_string()),
            Some(Ok(Err(e))) => {
                let m = e.to_string();
                (Some(e), m)
            }
            Some(Err(_)) => (None, "the run's thread panicked".to_string()),
            None => (None, "the run has ended".to_string()),
        };
        self.ended = Some(msg.clone());
        err.unwrap_or_else(|| ended_error(msg))
    }
}

/// The error of asking an ended run for more.
fn ended_error(reason: String) -> RunError {
    RunError::Parameter { name: "run".into(), reason }
}

impl Drop for Stepper {
    fn drop(&mut self) {
        // Dropping the sender ends the run where it waits next.
        self.orders = None;
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
