//! The FMU's variables, from the vehicle: what each value reference is,
//! its type, causality, variability, unit and start value, and where its
//! value comes from in a run. The one list both the model description
//! ([`crate::description`]) and the running instance ([`crate::instance`])
//! are made from, so the two cannot disagree.
//!
//! | variables | causality | from |
//! |---|---|---|
//! | `time` (s) | independent | the run's time |
//! | `terrain_csv`, `speed_m_per_s`, `roughness_scale`, `terrain_seed`, `sample_rate_hz`, `max_step_s`, `duration_s`, `rtol`, `atol`, `accuracy_check`, `external_control` | parameter (fixed) | the run's options ([`Param`]) |
//! | `eccentric_on` | input (discrete) | the rotating eccentrics' gate ([`ridelab_model::assembly::Load::gate`]) |
//! | each vehicle response by its name (`seat_heave`, ...) | output | its DOF's displacement, velocity or acceleration (SI) |
//! | `seat_floor` (m/s^2) | output | the vertical acceleration of the body point under the seat (`ridelab_study::seat_floor`) |
//! | `CONNECTION.deflection` (m), `CONNECTION.deflection_rate` (m/s) | output | each mount connection's compression `delta = w_L - w_U` and its rate |
//! | `CONNECTION.valve` (the parameter's unit), `CONNECTION.body_velocity` (m/s) | output | each valve's value and its body-side sensor's vertical velocity |
//! | `CONNECTION.PARAMETER_KEY` (e.g. `hpi_fl.orifice_damping_n_s2_per_m2`) | input | each valve's command, clipped to its limits |

use ridelab_model::assembly::{End, Row};
use ridelab_model::control::ControlledParameter;
use ridelab_model::vehicle::Quantity;
use ridelab_model::{Assembly, VehicleFile};
use ridelab_study::seat_floor::{SeatFloorPoint, SEAT_FLOOR_RESPONSE};

/// A variable's type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// `Float64`.
    Float64,
    /// `UInt64`.
    UInt64,
    /// `Boolean`.
    Boolean,
    /// `String`.
    String,
}

impl Kind {
    /// The element name in the model description.
    pub fn element(self) -> &'static str {
        match self {
            Kind::Float64 => "Float64",
            Kind::UInt64 => "UInt64",
            Kind::Boolean => "Boolean",
            Kind::String => "String",
        }
    }
}

/// A start value.
#[derive(Debug, Clone, PartialEq)]
pub enum Start {
    /// A `Float64`'s.
    Float64(f64),
    /// A `UInt64`'s.
    UInt64(u64),
    /// A `Boolean`'s.
    Boolean(bool),
    /// A `String`'s.
    String(String),
}

/// The run options an FMU takes as parameters (fixed: set before
/// `fmi3ExitInitializationMode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Param {
    /// A terrain profile file read as `--terrain-csv` reads it (empty: the
    /// vehicle's generated terrain).
    TerrainCsv,
    /// Travel speed, m/s.
    Speed,
    /// Multiple of the terrain's roughness (dimensionless).
    RoughnessScale,
    /// Seed of the generated terrain (not with a profile file).
    Seed,
    /// The run's sample rate, Hz (the run's own samples `k/fs`; a
    /// communication point on that grid is the run's sample there).
    SampleRate,
    /// The exponential integrator's largest step, s.
    MaxStep,
    /// Run length when the master gives no stop time, s.
    Duration,
    /// Whether the inputs drive the valves (false: the vehicle's control law does).
    ExternalControl,
    /// The integrator's relative local tolerance (dimensionless), as `simulate --rtol`.
    Rtol,
    /// The integrator's absolute local tolerance (each state's unit), as `simulate --atol`.
    Atol,
    /// `auto` (default): a vehicle with unilateral contacts at the default
    /// tolerance has its tolerance chosen by the accuracy check and its
    /// escalation at `fmi3ExitInitializationMode`; `off`: not.
    AccuracyCheck,
}

/// `accuracy_check`'s default value: the check chooses the tolerance.
pub const ACCURACY_AUTO: &str = "auto";
/// `accuracy_check`'s value that skips the check.
pub const ACCURACY_OFF: &str = "off";

/// What a variable is in a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Role {
    /// The independent variable, s.
    Time,
    /// A parameter.
    Param(Param),
    /// A vehicle response: its DOF and quantity.
    Response {
        /// DOF index.
        dof: usize,
        /// Displacement, velocity or acceleration.
        quantity: Quantity,
    },
    /// The floor under the seat: the lower end's row over the DOFs.
    SeatFloor(Row),
    /// A connection's compression, m.
    Deflection(usize),
    /// A connection's compression rate, m/s.
    DeflectionRate(usize),
    /// A valve's value (controller index), the parameter's unit.
    Valve(usize),
    /// A valve's body-side sensor velocity (controller index), m/s.
    BodyVelocity(usize),
    /// A valve's command (controller index): an input.
    Command(usize),
    /// Whether the rotating eccentrics run: an input (their gate).
    EccentricOn,
}

/// One variable.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// Its name.
    pub name: String,
    /// Its value reference.
    pub vr: u32,
    /// Its type.
    pub kind: Kind,
    /// `independent`, `parameter`, `input` or `output`.
    pub causality: &'static str,
    /// `fixed` or `continuous`.
    pub variability: &'static str,
    /// Its unit (None: none).
    pub unit: Option<&'static str>,
    /// What it is.
    pub description: String,
    /// Its start value (None: calculated).
    pub start: Option<Start>,
    /// Where its value comes from.
    pub role: Role,
}

/// The FMU's variables, in value-reference order (`vr` = index).
#[derive(Debug, Clone, PartialEq)]
pub struct Variables {
    /// All of them.
    pub list: Vec<Variable>,
}

/// The unit of a quantity of a DOF whose base unit is `base` (`m` or `rad`),
/// as the model description spells it.
fn unit_of(base: &str, q: Quantity) -> &'static str {
    match (base == "rad", q) {
        (false, Quantity::Displacement) => "m",
        (false, Quantity::Velocity) => "m/s",
        (false, Quantity::Acceleration) => "m/s2",
        (true, Quantity::Displacement) => "rad",
        (true, Quantity::Velocity) => "rad/s",
        (true, Quantity::Acceleration) => "rad/s2",
    }
}

/// A controlled parameter's unit, as the model description spells it.
pub fn parameter_unit(p: ControlledParameter) -> &'static str {
    match p {
        ControlledParameter::OrificeDamping => "N.s2/m2",
        ControlledParameter::LinearDamping => "N.s/m",
    }
}

/// The connections a mount choice sets: those any mount variant replaces.
pub fn mount_connections(vehicle: &VehicleFile, asm: &Assembly) -> Vec<usize> {
    let Some(m) = &vehicle.mounts else { return Vec::new() };
    (0..asm.connections.len())
        .filter(|&ci| m.variants.values().any(|v| v.elements.contains_key(&asm.connections[ci].name)))
        .collect()
}

impl Variables {
    /// The variables of `vehicle` compiled as `asm` (its mount, seat and
    /// control applied).
    pub fn of(vehicle: &VehicleFile, asm: &Assembly) -> Self {
        let mut b = Builder { list: Vec::new() };
        b.push(
            "time",
            Kind::Float64,
            "independent",
            "continuous",
            Some("s"),
            "simulated time".into(),
            None,
            Role::Time,
        );
        b.params(vehicle, asm);
        b.outputs(vehicle, asm);
        for (i, ctl) in asm.controllers.iter().enumerate() {
            let conn = &asm.connections[ctl.connection].name;
            b.push(
                &format!("{conn}.{}", ctl.parameter.key()),
                Kind::Float64,
                "input",
                "continuous",
                Some(parameter_unit(ctl.parameter)),
                format!(
                    "command of the valve `{}` ({} of `{conn}`), clipped to [{}, {}] {}, followed with the valve's time constant {} s; read while `external_control` is true",
                    ctl.name,
                    ctl.parameter.key(),
                    ctl.c_min,
                    ctl.c_max,
                    ctl.parameter.unit(),
                    ctl.tau_s
                ),
                Some(Start::Float64(ctl.passive)),
                Role::Command(i),
            );
        }
        Self { list: b.list }
    }

    /// The variable of value reference `vr`.
    pub fn get(&self, vr: u32) -> Option<&Variable> {
        self.list.get(vr as usize)
    }

    /// The variable named `name`.
    pub fn named(&self, name: &str) -> Option<&Variable> {
        self.list.iter().find(|v| v.name == name)
    }

    /// The value reference of parameter `p`, if the FMU has it.
    pub fn param_vr(&self, p: Param) -> Option<u32> {
        self.list.iter().find(|v| v.role == Role::Param(p)).map(|v| v.vr)
    }
}

struct Builder {
    list: Vec<Variable>,
}

impl Builder {
    #[allow(clippy::too_many_arguments)]
    fn push(
        &mut self,
        name: &str,
        kind: Kind,
        causality: &'static str,
        variability: &'static str,
        unit: Option<&'static str>,
        description: String,
        start: Option<Start>,
        role: Role,
    ) {
        let vr = self.list.len() as u32;
        self.list.push(Variable {
            name: name.to_string(),
            vr,
            kind,
            causality,
            variability,
            unit,
            description,
            start,
            role,
        });
    }

    fn param(
        &mut self,
        name: &str,
        kind: Kind,
        unit: Option<&'static str>,
        what: &str,
        start: Start,
        p: Param,
    ) {
        self.push(name, kind, "parameter", "fixed", unit, what.into(), Some(start), Role::Param(p));
    }

    fn params(&mut self, vehicle: &VehicleFile, asm: &Assembly) {
        let run = ridelab_study::scenario::Scenario::default();
        let terrain = vehicle.default_terrain();
        self.param(
            "terrain_csv",
            Kind::String,
            None,
            "terrain profile file (CSV x_m,left_m,right_m), read as `ridelab simulate --terrain-csv` reads it; a relative path is relative to the host's working directory; empty: the vehicle's generated terrain",
            Start::String(String::new()),
            Param::TerrainCsv,
        );
        self.param(
            "speed_m_per_s",
            Kind::Float64,
            Some("m/s"),
            "travel speed",
            Start::Float64(run.speed_m_per_s),
            Param::Speed,
        );
        self.param(
            "roughness_scale",
            Kind::Float64,
            None,
            "multiple of the terrain's roughness (the profile file's heights, or the generated terrain's)",
            Start::Float64(1.0),
            Param::RoughnessScale,
        );
        self.param(
            "terrain_seed",
            Kind::UInt64,
            None,
            "seed of the generated terrain (the vehicle's by default); not with a profile file",
            Start::UInt64(terrain.seed),
            Param::Seed,
        );
        self.param(
            "sample_rate_hz",
            Kind::Float64,
            Some("Hz"),
            "the run's sample rate: its own samples k/fs (a communication point off that grid is landed on exactly by the integrator)",
            Start::Float64(run.sample_rate_hz),
            Param::SampleRate,
        );
        self.param(
            "max_step_s",
            Kind::Float64,
            Some("s"),
            "the exponential integrator's largest step (a sample interval times a power of two or divided by an integer)",
            Start::Float64(ridelab_model::solver::DEFAULT_EXPONENTIAL_STEP_S),
            Param::MaxStep,
        );
        self.param(
            "duration_s",
            Kind::Float64,
            Some("s"),
            "run length when the master gives no stop time (with one: stop time - start time)",
            Start::Float64(run.duration_s),
            Param::Duration,
        );
        let tol = run.solver.tolerance();
        self.param(
            "rtol",
            Kind::Float64,
            None,
            "the integrator's relative local tolerance (dimensionless), as `ridelab simulate --rtol`: each step's error estimate within atol + rtol*|y| of every state; > 0",
            Start::Float64(tol.rtol),
            Param::Rtol,
        );
        self.param(
            "atol",
            Kind::Float64,
            None,
            "the integrator's absolute local tolerance, in each state's unit (m, rad, m/s, rad/s, internal states), as `ridelab simulate --atol`; > 0",
            Start::Float64(tol.atol),
            Param::Atol,
        );
        self.param(
            "accuracy_check",
            Kind::String,
            None,
            "`auto`: with unilateral contacts and rtol, atol at their defaults, the tolerance is chosen at fmi3ExitInitializationMode by ridelab's accuracy check and its escalation, on the run with the inputs at their start values (a few runs); `off`: the tolerance as set",
            Start::String(ACCURACY_AUTO.into()),
            Param::AccuracyCheck,
        );
        if !vehicle.loads.is_empty() {
            self.push(
                "eccentric_on",
                Kind::Boolean,
                "input",
                "discrete",
                None,
                "whether the rotating eccentrics act (false: their force is 0); set at a communication point, it acts from that point on, the eccentrics' phase running on from t = 0".into(),
                Some(Start::Boolean(true)),
                Role::EccentricOn,
            );
        }
        if !asm.controllers.is_empty() {
            self.param(
                "external_control",
                Kind::Boolean,
                None,
                "true: the valve inputs command the valves; false: the vehicle's control law does",
                Start::Boolean(true),
                Param::ExternalControl,
            );
        }
    }

    fn output(&mut self, name: &str, unit: &'static str, what: String, role: Role) {
        self.push(name, Kind::Float64, "output", "continuous", Some(unit), what, None, role);
    }

    fn outputs(&mut self, vehicle: &VehicleFile, asm: &Assembly) {
        for r in &vehicle.responses {
            let Some(dof) = asm.dof_index(&r.dof) else { continue };
            let unit = unit_of(asm.dof_units[dof], r.quantity);
            let what = format!("response `{}`: {:?} of DOF `{}`", r.name, r.quantity, r.dof).to_lowercase();
            self.output(&r.name, unit, what, Role::Response { dof, quantity: r.quantity });
        }
        if let Some(p) = SeatFloorPoint::find(vehicle, asm) {
            let what = format!(
                "vertical acceleration of the point of `{}` at x = {} m, y = {} m under the seat connection `{}`",
                p.body, p.x_m, p.y_m, p.connection
            );
            self.output(SEAT_FLOOR_RESPONSE, "m/s2", what, Role::SeatFloor(p.row));
        }
        for ci in mount_connections(vehicle, asm) {
            let name = &asm.connections[ci].name;
            let what =
                format!("compression of mount `{name}`, delta = w_L - w_U (positive when its ends approach)");
            self.output(&format!("{name}.deflection"), "m", what, Role::Deflection(ci));
            let what = format!("compression rate of mount `{name}`");
            self.output(&format!("{name}.deflection_rate"), "m/s", what, Role::DeflectionRate(ci));
        }
        for (i, ctl) in asm.controllers.iter().enumerate() {
            let conn = &asm.connections[ctl.connection].name;
            let what = format!("value of the valve `{}` ({} of `{conn}`)", ctl.name, ctl.parameter.key());
            self.output(&format!("{conn}.valve"), parameter_unit(ctl.parameter), what, Role::Valve(i));
            if let End::Body(_) = ctl.body {
                let what = format!(
                    "absolute vertical velocity of the body-side sensor point of the valve `{}` (+ up)",
                    ctl.name
                );
                self.output(&format!("{conn}.body_velocity"), "m/s", what, Role::BodyVelocity(i));
            }
        }
    }
}
