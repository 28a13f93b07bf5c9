//! The FMU state (`fmi3GetFMUState`, `fmi3SetFMUState`): a saved
//! instance, restored by replaying its run.
//!
//! A run integrates on its own thread ([`ridelab_model::run::Stepper`]),
//! and the integrator's state there (its step, error controller, cached
//! weights, the terrain window) is not reachable from outside. So a saved
//! state is what determines the run instead: every value (parameters and
//! inputs), the mode, and for a run in step mode the values it was built
//! with and each communication step's end with the inputs set before it
//! (only where they changed). Setting it builds the run again from its
//! parameters and replays those steps with those inputs. The run is
//! deterministic (one thread, seeded noise), so the replayed run is the
//! saved one bit for bit, whatever happened after the state was saved.
//! The cost of setting a state is that of running from the start to the
//! saved time, O(t); saving costs a copy of the history (one time and, on
//! steps where an input changed, the inputs' values per step). A profile
//! file (`terrain_csv`) is read again when the state is set: it must not
//! have changed in between.

use super::{FmuError, Instance, State, StepRecord, Value};

/// A saved instance (see the module docs).
#[derive(Debug, Clone)]
pub struct SavedState {
    values: Vec<Option<Value>>,
    mode: Mode,
}

#[derive(Debug, Clone)]
enum Mode {
    Instantiated,
    Initialization { start_time_s: f64, stop_time_s: Option<f64> },
    Step { start_time_s: f64, stop_time_s: Option<f64>, init: Vec<Option<Value>>, history: Vec<StepRecord> },
    Terminated,
}

impl Instance {
    /// The instance's state now (`fmi3GetFMUState`).
    pub fn get_state(&self) -> SavedState {
        let mode = match &self.state {
            State::Instantiated => Mode::Instantiated,
            State::Initialization { start_time_s, stop_time_s } => {
                Mode::Initialization { start_time_s: *start_time_s, stop_time_s: *stop_time_s }
            }
            State::Step(run) => Mode::Step {
                start_time_s: run.start_time_s,
                stop_time_s: run.stop_time_s,
                init: run.init_values.clone(),
                history: run.history.clone(),
            },
            State::Terminated => Mode::Terminated,
        };
        SavedState { values: self.values.clone(), mode }
    }

    /// Back to a saved state (`fmi3SetFMUState`): in step mode the run is
    /// built again and its steps replayed (see the module docs). An error
    /// of the replay (a profile file gone) leaves the instance
    /// instantiated, every value at the saved one.
    pub fn set_state(&mut self, saved: &SavedState) -> Result<(), FmuError> {
        if saved.values.len() != self.values.len() {
            return Err(FmuError::Value {
                name: "FMUState".into(),
                reason: "is not a state of this FMU (another number of variables)".into(),
            });
        }
        self.state = State::Instantiated;
        match &saved.mode {
            Mode::Instantiated => {}
            Mode::Initialization { start_time_s, stop_time_s } => {
                self.state = State::Initialization { start_time_s: *start_time_s, stop_time_s: *stop_time_s };
            }
            Mode::Terminated => self.state = State::Terminated,
            Mode::Step { start_time_s, stop_time_s, init, history } => {
                self.values = init.clone();
                self.state = State::Initialization { start_time_s: *start_time_s, stop_time_s: *stop_time_s };
                let replayed = self.replay(history);
                if replayed.is_err() {
                    self.state = State::Instantiated;
                }
                self.values = saved.values.clone();
                replayed?;
                // The inputs set after the last step: applied at the next one.
                self.restore_pending_inputs();
            }
        }
        self.values = saved.values.clone();
        Ok(())
    }

    /// Builds the run and takes the steps of `history` with their inputs.
    fn replay(&mut self, history: &[StepRecord]) -> Result<(), FmuError> {
        self.exit_initialization_mode()?;
        for (to_s, inputs) in history {
            for (vr, x) in inputs.iter().flatten() {
                self.set_input(*vr, x)?;
            }
            self.step_to(*to_s)?;
        }
        Ok(())
    }

    /// Sets the run's commands and gate to the inputs' values now.
    fn restore_pending_inputs(&mut self) {
        let inputs = self.input_values(&self.values);
        for (vr, x) in inputs {
            // The values were accepted when they were first set.
            let _ = self.set_input(vr, &x);
        }
    }

    /// Sets input `vr` to `x`.
    fn set_input(&mut self, vr: u32, x: &Value) -> Result<(), FmuError> {
        match x {
            Value::Float64(v) => self.set_f64(vr, *v),
            Value::Boolean(b) => self.set_bool(vr, *b),
            Value::UInt64(v) => self.set_u64(vr, *v),
            Value::String(t) => self.set_string(vr, t),
        }
    }
}
