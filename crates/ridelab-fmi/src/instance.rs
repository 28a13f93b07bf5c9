//! One FMU instance, in safe Rust: the FMI 3.0 co-simulation state machine
//! (instantiated, initialization mode, step mode, terminated) over a
//! ridelab run. The C functions of [`crate::capi`] are thin calls into it.
//!
//! - At instantiation the vehicle is read from the FMU's resources
//!   ([`crate::resources`]) with its mount, seat and control, and the
//!   instantiation token checked against the variables it gives.
//! - Parameters and inputs may be set until `exit_initialization_mode`,
//!   which builds the run: the [`Scenario`] of the vehicle with the
//!   parameters (`terrain_csv` read as `--terrain-csv` reads it), the
//!   terrain, the equilibrium, and a [`Stepper`] held at t = 0, at the
//!   tolerance of `rtol`, `atol` or the one the accuracy check chooses
//!   ([`tolerance`]).
//! - `do_step(t, h)` advances the run to `t + h`, any time of the run
//!   (on the sample grid `k/fs` the run's sample there, off it the
//!   integrator landed there: [`Stepper`]); the outputs are the state's
//!   there. Inputs set between steps (the valves' commands and the
//!   eccentrics' gate, [`ExternalCommand`]) act from the point where they
//!   were set on.
//! - The FMU state ([`saved`]): every value, and for a run the values it
//!   started with and each step's end with the inputs set before it;
//!   setting it back replays that history.

mod saved;
pub mod tolerance;
pub use saved::SavedState;

use crate::resources::FmuResources;
use crate::variables::{Param, Role, Start, Variables};
use ridelab_model::assembly::Inputs;
use ridelab_model::control::ExternalCommand;
use ridelab_model::run::Stepper;
use ridelab_model::vehicle::Quantity;
use ridelab_model::Assembly;
use ridelab_study::scenario::{Prepared, Scenario};
use ridelab_terrain::Terrain;
use std::path::{Path, PathBuf};

/// Errors of an instance: each becomes `fmi3Error` with its message logged.
#[derive(Debug, thiserror::Error)]
pub enum FmuError {
    /// The FMU's resources could not be read.
    #[error("{0}")]
    Resources(#[from] crate::resources::ResourcesError),
    /// The instantiation token is not this FMU's.
    #[error("instantiation token `{given}` is not this FMU's `{expected}` (the binary and its resources or modelDescription.xml come from different FMUs)")]
    Token {
        /// The master's.
        given: String,
        /// This FMU's.
        expected: String,
    },
    /// A value reference that is no variable of this FMU or not of the type asked for.
    #[error("value reference {vr}: {reason}")]
    ValueReference {
        /// The value reference.
        vr: u32,
        /// Why it is refused.
        reason: String,
    },
    /// A value that the variable cannot take.
    #[error("`{name}`: {reason}")]
    Value {
        /// The variable.
        name: String,
        /// Why.
        reason: String,
    },
    /// A call not allowed in the instance's state.
    #[error("{call} is not allowed {state}")]
    State {
        /// The function.
        call: &'static str,
        /// The state, as words.
        state: &'static str,
    },
    /// The run request built from the parameters is invalid (the terrain
    /// file missing or unreadable, a bad option).
    #[error("the run cannot start: {0}")]
    Scenario(#[from] ridelab_study::scenario::ScenarioError),
    /// The run failed (equilibrium, divergence, a communication point off its grid).
    #[error("{0}")]
    Run(#[from] ridelab_model::RunError),
    /// The accuracy check's runs that choose the tolerance failed.
    #[error("the accuracy check that chooses the tolerance failed (set `accuracy_check` to `off` to skip it): {0}")]
    Check(#[from] ridelab_study::simulate::SimulateError),
}

/// One communication step of a run: its end (s after the start) and the
/// inputs' values set before it, by value reference (None: as before).
type StepRecord = (f64, Option<Vec<(u32, Value)>>);

/// A running run.
struct Running {
    stepper: Stepper,
    /// The master's stop time (None: `duration_s`), s.
    stop_time_s: Option<f64>,
    /// Every value when the run was built (its parameters and first inputs).
    init_values: Vec<Option<Value>>,
    /// Each communication step: its end (s after the start) and the inputs'
    /// values set before it where they changed ([`saved`]).
    history: Vec<StepRecord>,
    asm: Assembly,
    terrain: Option<Terrain>,
    speed_m_per_s: f64,
    start_time_s: f64,
    commands: Vec<ExternalCommand>,
    /// The eccentrics' gate (the `eccentric_on` input), if the vehicle has any.
    gate: Option<ExternalCommand>,
    /// The integrator's tolerance the run integrates at.
    tolerance: ridelab_model::solver::Tolerance,
}

/// The gate's value of `eccentric_on`: 1 on, 0 off.
fn gate_value(on: bool) -> f64 {
    if on {
        1.0
    } else {
        0.0
    }
}

enum State {
    Instantiated,
    Initialization { start_time_s: f64, stop_time_s: Option<f64> },
    Step(Box<Running>),
    Terminated,
}

impl State {
    fn words(&self) -> &'static str {
        match self {
            State::Instantiated => "before initialization mode",
            State::Initialization { .. } => "in initialization mode",
            State::Step(_) => "in step mode",
            State::Terminated => "after terminate",
        }
    }
}

/// The value of a variable that can be set.
#[derive(Debug, Clone, PartialEq)]
enum Value {
    Float64(f64),
    UInt64(u64),
    Boolean(bool),
    String(String),
}

/// One FMU instance.
pub struct Instance {
    /// The FMU's variables.
    pub variables: Variables,
    resources: FmuResources,
    base: Scenario,
    prepared: Prepared,
    /// Values of the parameters and inputs, by value reference (None: not settable).
    values: Vec<Option<Value>>,
    state: State,
    /// Warnings the run gave at its start (for the log).
    pub warnings: Vec<String>,
    /// The tolerance the accuracy check last chose ([`tolerance`]), with
    /// the values and run length it was chosen for: a run built again with
    /// them (reset, an FMU state set back) reuses it.
    chosen: Option<(Vec<Option<Value>>, f64, tolerance::Chosen)>,
}

impl std::fmt::Debug for Instance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Instance").field("state", &self.state.words()).finish()
    }
}

fn start_value(s: &Option<Start>) -> Option<Value> {
    s.as_ref().map(|s| match s {
        Start::Float64(x) => Value::Float64(*x),
        Start::UInt64(x) => Value::UInt64(*x),
        Start::Boolean(b) => Value::Boolean(*b),
        Start::String(t) => Value::String(t.clone()),
    })
}

impl Instance {
    /// Reads the FMU in `resource_dir` (its `resources/` folder) and checks
    /// the master's `token` (None: not checked).
    pub fn new(resource_dir: &Path, token: Option<&str>) -> Result<Self, FmuError> {
        let resources = FmuResources::read(resource_dir)?;
        let base = resources.scenario();
        let prepared = base.prepare()?;
        let variables = Variables::of(&prepared.vehicle, &prepared.assembly);
        let expected = crate::description::instantiation_token(&resources.setup.model_name, &variables);
        if let Some(given) = token {
            if given != expected {
                return Err(FmuError::Token { given: given.into(), expected });
            }
        }
        let values = variables
            .list
            .iter()
            .map(|v| match v.causality {
                "parameter" | "input" => start_value(&v.start),
                _ => None,
            })
            .collect();
        Ok(Self {
            variables,
            resources,
            base,
            prepared,
            values,
            state: State::Instantiated,
            warnings: Vec::new(),
            chosen: None,
        })
    }

    /// Back to the state after instantiation, every value at its start.
    pub fn reset(&mut self) {
        self.state = State::Instantiated;
        for (v, var) in self.values.iter_mut().zip(&self.variables.list) {
            if v.is_some() {
                *v = start_value(&var.start);
            }
        }
    }

    /// Initialization mode, with the master's start time and (if defined) stop time, s.
    pub fn enter_initialization_mode(
        &mut self,
        start_time_s: f64,
        stop_time_s: Option<f64>,
    ) -> Result<(), FmuError> {
        if !matches!(self.state, State::Instantiated) {
            return Err(FmuError::State { call: "fmi3EnterInitializationMode", state: self.state.words() });
        }
        if !start_time_s.is_finite() {
            return Err(FmuError::Value {
                name: "startTime".into(),
                reason: format!("must be finite, got {start_time_s}"),
            });
        }
        if let Some(stop) = stop_time_s.filter(|s| !(s.is_finite() && *s > start_time_s)) {
            return Err(FmuError::Value {
                name: "stopTime".into(),
                reason: format!("must be finite and after the start time {start_time_s} s, got {stop}"),
            });
        }
        self.state = State::Initialization { start_time_s, stop_time_s };
        Ok(())
    }

    fn param(&self, p: Param) -> Option<&Value> {
        self.variables.param_vr(p).and_then(|vr| self.values[vr as usize].as_ref())
    }

    fn f64_param(&self, p: Param) -> f64 {
        match self.param(p) {
            Some(Value::Float64(x)) => *x,
            _ => f64::NAN,
        }
    }

    fn bool_param(&self, p: Param, default: bool) -> bool {
        match self.param(p) {
            Some(Value::Boolean(b)) => *b,
            _ => default,
        }
    }

    /// The run request of the parameters: the vehicle's scenario with
    /// them applied, from t = 0 to `duration_s`.
    pub fn scenario(&self, duration_s: f64) -> Scenario {
        let mut s = self.base.clone();
        s.duration_s = duration_s;
        s.settle_s = 0.0;
        s.speed_m_per_s = self.f64_param(Param::Speed);
        s.sample_rate_hz = self.f64_param(Param::SampleRate);
        let csv = match self.param(Param::TerrainCsv) {
            Some(Value::String(t)) if !t.is_empty() => Some(PathBuf::from(t)),
            _ => None,
        };
        let scale = self.f64_param(Param::RoughnessScale);
        s.terrain.scale = (scale != 1.0).then_some(scale);
        if csv.is_none() {
            let seed = match self.param(Param::Seed) {
                Some(Value::UInt64(x)) => *x,
                _ => 0,
            };
            let default_seed = self.prepared.vehicle.default_terrain().seed;
            s.terrain.seed = (seed != default_seed).then_some(seed);
        }
        s.terrain.csv = csv;
        let max_step = self.f64_param(Param::MaxStep);
        s.solver.max_step_s =
            (max_step != ridelab_model::solver::DEFAULT_EXPONENTIAL_STEP_S).then_some(max_step);
        let default = s.solver.tolerance();
        let (rtol, atol) = (self.f64_param(Param::Rtol), self.f64_param(Param::Atol));
        s.solver.rtol = (rtol != default.rtol).then_some(rtol);
        s.solver.atol = (atol != default.atol).then_some(atol);
        s
    }

    /// Whether `accuracy_check` is `auto`.
    fn accuracy_auto(&self) -> bool {
        !matches!(self.param(Param::AccuracyCheck), Some(Value::String(t)) if t == crate::variables::ACCURACY_OFF)
    }

    /// The tolerance the accuracy check chooses for `prepared` on `asm`
    /// (None: it does not apply, [`tolerance::applies`]); the log's lines
    /// about it are added to the warnings.
    fn chosen_tolerance(
        &mut self,
        prepared: &Prepared,
        asm: &Assembly,
        terrain: Option<&Terrain>,
    ) -> Result<Option<ridelab_model::solver::Tolerance>, FmuError> {
        if !tolerance::applies(prepared, self.accuracy_auto()) {
            return Ok(None);
        }
        let duration = prepared.scenario.duration_s;
        let chosen = match &self.chosen {
            Some((values, d, c)) if *values == self.values && *d == duration => c.clone(),
            _ => {
                let c = tolerance::choose(prepared, asm, terrain)?;
                self.chosen = Some((self.values.clone(), duration, c.clone()));
                c
            }
        };
        self.warnings.extend(chosen.messages.iter().cloned());
        Ok(Some(chosen.tolerance))
    }

    /// Builds the run and holds it at its start (step mode).
    pub fn exit_initialization_mode(&mut self) -> Result<(), FmuError> {
        let State::Initialization { start_time_s, stop_time_s } = self.state else {
            return Err(FmuError::State { call: "fmi3ExitInitializationMode", state: self.state.words() });
        };
        let duration = match stop_time_s {
            Some(stop) => stop - start_time_s,
            None => self.f64_param(Param::Duration),
        };
        let mut scenario = self.scenario(duration);
        let prepared = scenario.prepare()?;
        let terrain = prepared.profile(0, 1.0)?;
        let mut asm = prepared.assembly.clone();
        let mut commands = Vec::new();
        if self.bool_param(Param::ExternalControl, false) {
            for (i, ctl) in asm.controllers.iter_mut().enumerate() {
                let c = ExternalCommand::new(self.command_value(i));
                ctl.external = Some(c.clone());
                commands.push(c);
            }
        }
        let gate = (!asm.loads.is_empty()).then(|| ExternalCommand::new(gate_value(self.eccentric_on())));
        for load in &mut asm.loads {
            load.gate = gate.clone();
        }
        self.warnings = prepared.warnings.clone();
        if let Some(t) = self.chosen_tolerance(&prepared, &asm, terrain.as_ref())? {
            scenario.solver.rtol = Some(t.rtol);
            scenario.solver.atol = Some(t.atol);
        }
        let stepper = Stepper::start(asm.clone(), terrain.clone(), scenario.run_config())?;
        self.state = State::Step(Box::new(Running {
            stepper,
            stop_time_s,
            init_values: self.values.clone(),
            history: Vec::new(),
            asm,
            terrain,
            speed_m_per_s: scenario.speed_m_per_s,
            start_time_s,
            commands,
            gate,
            tolerance: scenario.solver.tolerance(),
        }));
        Ok(())
    }

    /// The integrator's tolerance of the run (None before step mode): the
    /// parameters' `rtol`, `atol`, or the one the accuracy check chose.
    pub fn run_tolerance(&self) -> Option<ridelab_model::solver::Tolerance> {
        match &self.state {
            State::Step(run) => Some(run.tolerance),
            _ => None,
        }
    }

    /// The `eccentric_on` input's value (true without one).
    fn eccentric_on(&self) -> bool {
        let vr = self.variables.list.iter().find(|v| v.role == Role::EccentricOn).map(|v| v.vr);
        !matches!(vr.and_then(|vr| self.values[vr as usize].as_ref()), Some(Value::Boolean(false)))
    }

    /// The input value of controller `i`'s command.
    fn command_value(&self, i: usize) -> f64 {
        let vr = self.variables.list.iter().find(|v| v.role == Role::Command(i)).map(|v| v.vr);
        match vr.and_then(|vr| self.values[vr as usize].as_ref()) {
            Some(Value::Float64(x)) => *x,
            _ => f64::NAN,
        }
    }

    /// Advances the run from `t_s` by `h_s` (s).
    pub fn do_step(&mut self, t_s: f64, h_s: f64) -> Result<(), FmuError> {
        let State::Step(run) = &mut self.state else {
            return Err(FmuError::State { call: "fmi3DoStep", state: self.state.words() });
        };
        if !(h_s.is_finite() && h_s > 0.0) {
            return Err(FmuError::Value {
                name: "communicationStepSize".into(),
                reason: format!("must be finite and > 0 s, got {h_s}"),
            });
        }
        let now = run.start_time_s + run.stepper.time_s();
        if (t_s - now).abs() > 1e-9 * now.abs().max(1.0) {
            return Err(FmuError::Value {
                name: "currentCommunicationPoint".into(),
                reason: format!("is {t_s} s but the FMU is at {now} s"),
            });
        }
        let to_s = t_s + h_s - run.start_time_s;
        self.step_to(to_s)
    }

    /// Advances the run to `to_s` (s after its start), keeping the step in
    /// the run's history with the inputs set before it where they changed.
    fn step_to(&mut self, to_s: f64) -> Result<(), FmuError> {
        let inputs = self.input_values(&self.values);
        let State::Step(run) = &self.state else {
            return Err(FmuError::State { call: "fmi3DoStep", state: self.state.words() });
        };
        let last = match run.history.iter().rev().find_map(|(_, i)| i.clone()) {
            Some(last) => last,
            None => self.input_values(&run.init_values),
        };
        let changed = (inputs != last).then_some(inputs);
        let State::Step(run) = &mut self.state else { unreachable!("matched above") };
        run.stepper.advance_to(to_s)?;
        run.history.push((to_s, changed));
        Ok(())
    }

    /// The inputs' values in `values`, by value reference.
    fn input_values(&self, values: &[Option<Value>]) -> Vec<(u32, Value)> {
        let inputs = self.variables.list.iter().filter(|v| v.causality == "input");
        inputs.filter_map(|v| values[v.vr as usize].clone().map(|x| (v.vr, x))).collect()
    }

    /// Terminated: the run stopped.
    pub fn terminate(&mut self) -> Result<(), FmuError> {
        match self.state {
            State::Step(_) | State::Initialization { .. } => {
                self.state = State::Terminated;
                Ok(())
            }
            _ => Err(FmuError::State { call: "fmi3Terminate", state: self.state.words() }),
        }
    }

    fn variable(
        &self,
        vr: u32,
        kind: crate::variables::Kind,
    ) -> Result<&crate::variables::Variable, FmuError> {
        let v = self.variables.get(vr).ok_or_else(|| FmuError::ValueReference {
            vr,
            reason: format!("no variable of this FMU has it (it has 0 to {})", self.variables.list.len() - 1),
        })?;
        if v.kind != kind {
            return Err(FmuError::ValueReference {
                vr,
                reason: format!("`{}` is a {}, not a {}", v.name, v.kind.element(), kind.element()),
            });
        }
        Ok(v)
    }

    /// The value of Float64 variable `vr`.
    pub fn get_f64(&self, vr: u32) -> Result<f64, FmuError> {
        let v = self.variable(vr, crate::variables::Kind::Float64)?;
        if let Some(Value::Float64(x)) = &self.values[vr as usize] {
            return Ok(*x);
        }
        let run = match &self.state {
            State::Step(run) => run,
            State::Initialization { start_time_s, .. } if v.role == Role::Time => return Ok(*start_time_s),
            _ => {
                return Err(FmuError::Value {
                    name: v.name.clone(),
                    reason: format!(
                        "an output is known after fmi3ExitInitializationMode, not {}",
                        self.state.words()
                    ),
                })
            }
        };
        Ok(run.output(v.role))
    }

    /// Sets Float64 variable `vr` to `x`.
    pub fn set_f64(&mut self, vr: u32, x: f64) -> Result<(), FmuError> {
        let v = self.variable(vr, crate::variables::Kind::Float64)?;
        let name = v.name.clone();
        let role = v.role;
        self.check_settable(vr)?;
        if !x.is_finite() {
            return Err(FmuError::Value { name, reason: format!("must be finite, got {x}") });
        }
        if matches!(role, Role::Param(Param::Rtol | Param::Atol)) && x <= 0.0 {
            return Err(FmuError::Value { name, reason: format!("must be > 0, got {x}") });
        }
        if let (Role::Command(i), State::Step(run)) = (role, &self.state) {
            if let Some(c) = run.commands.get(i) {
                c.set(x);
            }
        }
        self.values[vr as usize] = Some(Value::Float64(x));
        Ok(())
    }

    /// Whether `vr` may be set now: a parameter before step mode, an input any time before terminate.
    fn check_settable(&self, vr: u32) -> Result<(), FmuError> {
        let v = &self.variables.list[vr as usize];
        let ok = matches!(
            (v.causality, &self.state),
            ("parameter", State::Instantiated | State::Initialization { .. })
                | ("input", State::Instantiated | State::Initialization { .. } | State::Step(_))
        );
        if ok {
            return Ok(());
        }
        let reason = match v.causality {
            "parameter" => format!(
                "a fixed parameter is set before fmi3ExitInitializationMode, not {}",
                self.state.words()
            ),
            "input" => format!("an input is not set {}", self.state.words()),
            c => format!("an {c} variable cannot be set"),
        };
        Err(FmuError::Value { name: v.name.clone(), reason })
    }

    /// The value of Boolean variable `vr`.
    pub fn get_bool(&self, vr: u32) -> Result<bool, FmuError> {
        self.variable(vr, crate::variables::Kind::Boolean)?;
        match &self.values[vr as usize] {
            Some(Value::Boolean(b)) => Ok(*b),
            _ => unreachable_value(vr),
        }
    }

    /// Sets Boolean variable `vr`.
    pub fn set_bool(&mut self, vr: u32, b: bool) -> Result<(), FmuError> {
        let role = self.variable(vr, crate::variables::Kind::Boolean)?.role;
        self.check_settable(vr)?;
        if let (Role::EccentricOn, State::Step(run)) = (role, &self.state) {
            if let Some(g) = &run.gate {
                g.set(gate_value(b));
            }
        }
        self.values[vr as usize] = Some(Value::Boolean(b));
        Ok(())
    }

    /// The value of UInt64 variable `vr`.
    pub fn get_u64(&self, vr: u32) -> Result<u64, FmuError> {
        self.variable(vr, crate::variables::Kind::UInt64)?;
        match &self.values[vr as usize] {
            Some(Value::UInt64(x)) => Ok(*x),
            _ => unreachable_value(vr),
        }
    }

    /// Sets UInt64 variable `vr`.
    pub fn set_u64(&mut self, vr: u32, x: u64) -> Result<(), FmuError> {
        self.variable(vr, crate::variables::Kind::UInt64)?;
        self.check_settable(vr)?;
        self.values[vr as usize] = Some(Value::UInt64(x));
        Ok(())
    }

    /// The value of String variable `vr`.
    pub fn get_string(&self, vr: u32) -> Result<&str, FmuError> {
        self.variable(vr, crate::variables::Kind::String)?;
        match &self.values[vr as usize] {
            Some(Value::String(s)) => Ok(s),
            _ => unreachable_value(vr),
        }
    }

    /// Sets String variable `vr`.
    pub fn set_string(&mut self, vr: u32, s: &str) -> Result<(), FmuError> {
        let v = self.variable(vr, crate::variables::Kind::String)?;
        let (name, role) = (v.name.clone(), v.role);
        self.check_settable(vr)?;
        let known = [crate::variables::ACCURACY_AUTO, crate::variables::ACCURACY_OFF];
        if role == Role::Param(Param::AccuracyCheck) && !known.contains(&s) {
            return Err(FmuError::Value { name, reason: format!("must be `auto` or `off`, got `{s}`") });
        }
        self.values[vr as usize] = Some(Value::String(s.to_string()));
        Ok(())
    }

    /// The resources it was made from.
    pub fn resources(&self) -> &FmuResources {
        &self.resources
    }
}

/// A parameter's value is always set (from its start): only a variable
/// without one (refused by `variable`) can get here.
fn unreachable_value<T>(vr: u32) -> Result<T, FmuError> {
    Err(FmuError::ValueReference { vr, reason: "has no value".into() })
}

impl Running {
    /// The output of `role` at the latest sample.
    fn output(&self, role: Role) -> f64 {
        let s = self.stepper.sample();
        let n = self.asm.n_dof();
        let inputs =
            Inputs { terrain: self.terrain.as_ref(), speed_m_per_s: self.speed_m_per_s, loads_on: true };
        match role {
            Role::Time => self.start_time_s + s.t_s,
            Role::Response { dof, quantity } => match quantity {
                Quantity::Displacement => s.y[dof],
                Quantity::Velocity => s.y[n + dof],
                Quantity::Acceleration => s.dy[n + dof],
            },
            Role::SeatFloor(row) => row.dot(&s.dy[n..2 * n]),
            Role::Deflection(ci) => self.asm.connection_kinematics(ci, s.t_s, &s.y, &inputs).delta(),
            Role::DeflectionRate(ci) => self.asm.connection_kinematics(ci, s.t_s, &s.y, &inputs).delta_dot(),
            Role::Valve(i) => s.y[2 * n + self.asm.controllers[i].state],
            Role::BodyVelocity(i) => match self.asm.controllers[i].body {
                ridelab_model::assembly::End::Body(r) => r.dot(&s.y[n..2 * n]),
                ridelab_model::assembly::End::Terrain { .. } => f64::NAN,
            },
            Role::Param(_) | Role::Command(_) | Role::EccentricOn => f64::NAN,
        }
    }
}
