//! Small vehicles and helpers for the tests of this and the other ridelab
//! crates, compiled only for tests and with the `test-support` feature (the
//! crates' dev-dependencies turn it on); not part of the library a release
//! build ships.
//!
//! [`QuarterCar`] is the two-mass quarter car the tests build their oracles
//! on: a sprung body (`sprung`, heave DOF `z_s`) on a Kelvin-Voigt
//! suspension (`suspension`) over a wheel (`wheel`, heave DOF `z_u`) on a
//! Kelvin-Voigt tyre (`tyre`) to the left track at `x = 0`. Its vehicle file
//! text is fixed line by line (tests name lines of it in parse errors).
//!
//! [`Valve`] is a semi-active valve on one of its connections' damping,
//! written as the control variant [`VALVE_VARIANT`]
//! ([`QuarterCar::with_valve`], [`QuarterCar::with_skyhook`]), so the
//! tests of control, stepping and the FMU share one controlled car.
//!
//! [`AllSamples`] keeps every sample of a run whole (time, state, rate),
//! for tests that compare runs state by state.

use crate::{Assembly, RunError, SampleSink, VehicleError, VehicleFile};
use std::path::Path;

/// Every sample of a run as the run hands it to its sink: the time, the
/// whole state (DOF displacements and velocities, then the elements' and
/// valves' internal states, in the assembly's order) and its rate.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AllSamples {
    /// Sample times, s.
    pub t: Vec<f64>,
    /// The state at each sample (SI, each state's own unit).
    pub y: Vec<Vec<f64>>,
    /// The state's rate at each sample (each state's unit per second).
    pub dy: Vec<Vec<f64>>,
}

impl SampleSink for AllSamples {
    fn push(&mut self, t: f64, y: &[f64], dy: &[f64]) -> Result<(), RunError> {
        self.t.push(t);
        self.y.push(y.to_vec());
        self.dy.push(dy.to_vec());
        Ok(())
    }
}

/// The label a [`QuarterCar`]'s vehicle file is read under in
/// [`QuarterCar::vehicle`] and [`QuarterCar::assembly`].
pub const QUARTER_CAR_LABEL: &str = "qc.toml";

/// The control variant a [`Valve`] is written as (the other one,
/// `passive`, is the car without it and the default).
pub const VALVE_VARIANT: &str = "on";

/// A semi-active valve on one connection's `damping_n_s_per_m` (see the
/// module docs); every parameter SI.
#[derive(Debug, Clone, PartialEq)]
pub struct Valve {
    /// The control law as a TOML inline table, e.g. `{ kind = "on_off_skyhook" }`.
    pub law_toml: String,
    /// The connection whose damping it sets (and whose relative velocity
    /// its law reads).
    pub connection: String,
    /// Lower limit of the damping, N s/m.
    pub c_min_n_s_per_m: f64,
    /// Upper limit of the damping, N s/m.
    pub c_max_n_s_per_m: f64,
    /// The valve's first-order time constant, s.
    pub time_constant_s: f64,
    /// Further keys of the controller's table (e.g. `sensors = { delay_s = 0.01 }`).
    pub extra_toml: String,
}

impl Valve {
    /// The law `law_toml` on the suspension between `c_min` and `c_max`
    /// (N s/m) with time constant `tau` (s); no further keys.
    pub fn new(law_toml: &str, c_min: f64, c_max: f64, tau: f64) -> Self {
        Self {
            law_toml: law_toml.to_string(),
            connection: "suspension".to_string(),
            c_min_n_s_per_m: c_min,
            c_max_n_s_per_m: c_max,
            time_constant_s: tau,
            extra_toml: String::new(),
        }
    }

    /// An on-off skyhook (Karnopp et al. 1974) on the suspension.
    pub fn on_off_skyhook(c_min: f64, c_max: f64, tau: f64) -> Self {
        Self::new(r#"{ kind = "on_off_skyhook" }"#, c_min, c_max, tau)
    }

    /// The same on the connection `name`.
    pub fn on(mut self, name: &str) -> Self {
        self.connection = name.to_string();
        self
    }

    /// The same with `keys` added to the controller's table.
    pub fn with_keys(mut self, keys: &str) -> Self {
        self.extra_toml.push_str(keys);
        self
    }

    /// The `[controls]` tables: `passive` the default, the valve (named
    /// after its connection) the variant [`VALVE_VARIANT`].
    pub fn toml(&self) -> String {
        let (law, connection) = (&self.law_toml, &self.connection);
        let (c_min, c_max, tau) = (self.c_min_n_s_per_m, self.c_max_n_s_per_m, self.time_constant_s);
        format!(
            r#"
[controls]
default = "passive"

[controls.variants.{VALVE_VARIANT}]
source = "test"

[[controls.variants.{VALVE_VARIANT}.controllers]]
name = "{connection}"
connections = ["{connection}"]
parameter = "damping_n_s_per_m"
law = {law}
c_min_n_s_per_m = {c_min:?}
c_max_n_s_per_m = {c_max:?}
valve_time_constant_s = {tau:?}
{}
"#,
            self.extra_toml
        )
    }
}

/// A two-mass quarter car (see the module docs); every parameter SI.
#[derive(Debug, Clone, PartialEq)]
pub struct QuarterCar {
    /// Sprung mass, kg.
    pub sprung_mass_kg: f64,
    /// Unsprung (wheel) mass, kg.
    pub unsprung_mass_kg: f64,
    /// Suspension stiffness, N/m.
    pub suspension_stiffness_n_per_m: f64,
    /// Suspension damping, N s/m.
    pub suspension_damping_n_s_per_m: f64,
    /// Tyre stiffness, N/m.
    pub tyre_stiffness_n_per_m: f64,
    /// Tyre damping, N s/m.
    pub tyre_damping_n_s_per_m: f64,
    /// Vehicle file text appended after the tyre (loads, responses, ...).
    pub extra_toml: String,
}

impl Default for QuarterCar {
    /// 250 kg on 16 kN/m and 1000 N s/m over 35 kg on an undamped 160 kN/m tyre.
    fn default() -> Self {
        Self::new(250.0, 35.0, 16000.0, 1000.0, 160000.0, 0.0)
    }
}

impl QuarterCar {
    /// Masses `ms`, `mu` (kg), suspension `ks` (N/m), `cs` (N s/m) and tyre
    /// `kt` (N/m), `ct` (N s/m); no extra text.
    pub fn new(ms: f64, mu: f64, ks: f64, cs: f64, kt: f64, ct: f64) -> Self {
        Self {
            sprung_mass_kg: ms,
            unsprung_mass_kg: mu,
            suspension_stiffness_n_per_m: ks,
            suspension_damping_n_s_per_m: cs,
            tyre_stiffness_n_per_m: kt,
            tyre_damping_n_s_per_m: ct,
            extra_toml: String::new(),
        }
    }

    /// The same with `text` (vehicle file tables) appended.
    pub fn with_toml(mut self, text: &str) -> Self {
        self.extra_toml.push_str(text);
        self
    }

    /// The same with `valve` as its control variant [`VALVE_VARIANT`].
    pub fn with_valve(self, valve: &Valve) -> Self {
        self.with_toml(&valve.toml())
    }

    /// The same with an on-off skyhook on the suspension between `c_min`
    /// and `c_max` (N s/m), valve time constant `tau` (s).
    pub fn with_skyhook(self, c_min: f64, c_max: f64, tau: f64) -> Self {
        self.with_valve(&Valve::on_off_skyhook(c_min, c_max, tau))
    }

    /// The vehicle file text (numbers in Rust's `{:?}` form, which reads
    /// back to the same `f64`).
    pub fn toml(&self) -> String {
        let (ms, mu) = (self.sprung_mass_kg, self.unsprung_mass_kg);
        let (ks, cs) = (self.suspension_stiffness_n_per_m, self.suspension_damping_n_s_per_m);
        let (kt, ct) = (self.tyre_stiffness_n_per_m, self.tyre_damping_n_s_per_m);
        format!(
            r#"
[vehicle]
name = "qc"

[[body]]
name = "sprung"
mass_kg = {ms:?}
dofs = {{ z = "z_s" }}

[[body]]
name = "wheel"
mass_kg = {mu:?}
dofs = {{ z = "z_u" }}

[[connection]]
name = "suspension"
upper = {{ body = "sprung" }}
lower = {{ body = "wheel" }}
element = {{ kind = "kelvin_voigt", stiffness_n_per_m = {ks:?}, damping_n_s_per_m = {cs:?} }}

[[connection]]
name = "tyre"
upper = {{ body = "wheel" }}
lower = {{ track = "left", x_m = 0.0 }}
element = {{ kind = "kelvin_voigt", stiffness_n_per_m = {kt:?}, damping_n_s_per_m = {ct:?} }}
{}"#,
            self.extra_toml
        )
    }

    /// The vehicle file, read under [`QUARTER_CAR_LABEL`].
    pub fn vehicle(&self) -> Result<VehicleFile, VehicleError> {
        VehicleFile::from_toml_str(&self.toml(), Path::new(QUARTER_CAR_LABEL))
    }

    /// The assembled vehicle (no mount variants).
    pub fn assembly(&self) -> Result<Assembly, VehicleError> {
        Assembly::new(&self.vehicle()?, None, Path::new(QUARTER_CAR_LABEL))
    }

    /// The assembled vehicle with its control variant [`VALVE_VARIANT`].
    pub fn controlled_assembly(&self) -> Result<Assembly, VehicleError> {
        let label = Path::new(QUARTER_CAR_LABEL);
        Assembly::new(&self.vehicle()?.with_control(VALVE_VARIANT, label)?, None, label)
    }
}

/// A complex number `re + j im` with hand-written arithmetic, for oracles
/// that must not share the engine's complex arithmetic (faer).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cx(pub f64, pub f64);

impl Cx {
    /// The modulus `|z|`.
    pub fn abs(self) -> f64 {
        self.0.hypot(self.1)
    }
}

impl std::ops::Add for Cx {
    type Output = Cx;
    fn add(self, o: Cx) -> Cx {
        Cx(self.0 + o.0, self.1 + o.1)
    }
}

impl std::ops::Sub for Cx {
    type Output = Cx;
    fn sub(self, o: Cx) -> Cx {
        Cx(self.0 - o.0, self.1 - o.1)
    }
}

impl std::ops::Mul for Cx {
    type Output = Cx;
    fn mul(self, o: Cx) -> Cx {
        Cx(self.0 * o.0 - self.1 * o.1, self.0 * o.1 + self.1 * o.0)
    }
}

impl std::ops::Div for Cx {
    type Output = Cx;
    fn div(self, o: Cx) -> Cx {
        let d = o.0 * o.0 + o.1 * o.1;
        Cx((self.0 * o.0 + self.1 * o.1) / d, (self.1 * o.0 - self.0 * o.1) / d)
    }
}
