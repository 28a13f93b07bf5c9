//! The vehicle description file (TOML): bodies, connections with their
//! elements, loads, mount variants and named responses.
//!
//! Every key carries its unit in its name (`mass_kg`, `x_m`,
//! `stiffness_n_per_m` ...). Unknown keys are rejected, with the file, line
//! and key in the message. A file is parsed into [`VehicleFile`] and then
//! checked by [`VehicleFile::validate`]; [`crate::Assembly::new`] compiles a
//! valid description into the flat arrays the solver uses.
//!
//! ```toml
//! [vehicle]
//! name = "quarter-car"
//! gravity_m_per_s2 = 9.81
//! track_start_m = 0.0
//!
//! [[body]]
//! name = "sprung"
//! mass_kg = 250.0
//! dofs = { z = "z_s" }
//!
//! [[connection]]
//! name = "suspension"
//! upper = { body = "sprung" }
//! lower = { track = "left", x_m = 0.0 }
//! element = { kind = "kelvin_voigt", stiffness_n_per_m = 16000.0, damping_n_s_per_m = 1000.0 }
//! ```

use crate::elements::Element;
use crate::error::VehicleError;
use crate::plausible::Plausible;
use ridelab_terrain::Track;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap, HashSet};
use std::path::{Path, PathBuf};

/// A whole vehicle file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleFile {
    /// General data.
    pub vehicle: VehicleInfo,
    /// Rigid bodies.
    #[serde(rename = "body")]
    pub bodies: Vec<BodyDef>,
    /// Connections between body points, rotations or terrain points.
    #[serde(rename = "connection", default)]
    pub connections: Vec<ConnectionDef>,
    /// Time-dependent loads (e.g. a drum's rotating eccentric).
    #[serde(rename = "load", default, skip_serializing_if = "Vec::is_empty")]
    pub loads: Vec<LoadDef>,
    /// Named responses reported by runs.
    #[serde(rename = "response", default, skip_serializing_if = "Vec::is_empty")]
    pub responses: Vec<ResponseDef>,
    /// Alternative element sets (e.g. cab mount kinds).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mounts: Option<MountVariants>,
    /// Alternative seat elements (`[seats]`, the same form as `[mounts]`):
    /// a seat variant replaces the elements of named connections on top of
    /// whichever mount is run ([`VehicleFile::with_seat`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seats: Option<MountVariants>,
    /// Controller variants (`[controls]`, docs/control.md): a variant
    /// replaces the controllers in force ([`VehicleFile::with_control`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub controls: Option<crate::control::ControlVariants>,
    /// The controllers in force (`[[controller]]`; empty: none, the
    /// default run): the default control variant's, or the chosen one's.
    #[serde(rename = "controller", default, skip_serializing_if = "Vec::is_empty")]
    pub controllers: Vec<crate::control::ControllerDef>,
    /// The control variant whose controllers are in force (set by
    /// [`VehicleFile::with_control`]; not part of the file): errors about a
    /// controller then name its key under `controls.variants`.
    #[serde(skip)]
    pub active_control: Option<String>,
    /// Default terrain of the vehicle (used when a run names none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub terrain: Option<TerrainDefault>,
    /// Values a publication reports for this vehicle (`[published]`), set
    /// beside ridelab's by `compare`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub published: Option<crate::published::Published>,
}

/// The `[terrain]` table: the terrain a run uses unless told otherwise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TerrainDefault {
    /// The default terrain (`[terrain.default]`, keys of
    /// [`ridelab_terrain::TerrainSpec`]): used when a run names no terrain.
    pub default: ridelab_terrain::TerrainSpec,
}

/// The `[vehicle]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleInfo {
    /// Short name.
    pub name: String,
    /// What the vehicle is.
    #[serde(default)]
    pub description: String,
    /// Where the data come from.
    #[serde(default)]
    pub source: String,
    /// Gravitational acceleration, m/s^2 (default 9.81).
    #[serde(default = "default_gravity")]
    pub gravity_m_per_s2: f64,
    /// Distance along the terrain tracks of the vehicle frame origin (x = 0)
    /// at t = 0, m. A ground point at longitudinal position x reads the track
    /// at `track_start_m + x + v*t`.
    #[serde(default)]
    pub track_start_m: f64,
    /// Optional order of the DOFs in the state vector (DOF names); default:
    /// bodies in file order, each body's z, pitch, roll.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub dof_order: Vec<String>,
}

fn default_gravity() -> f64 {
    9.81
}

/// One rigid body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyDef {
    /// Unique body name.
    pub name: String,
    /// Mass, kg (> 0).
    pub mass_kg: f64,
    /// Pitch inertia about the CG (y axis), kg m^2 (> 0 when the body pitches).
    #[serde(default)]
    pub pitch_inertia_kg_m2: f64,
    /// Roll inertia about the CG (x axis), kg m^2 (> 0 when the body rolls).
    #[serde(default)]
    pub roll_inertia_kg_m2: f64,
    /// The DOFs the body has, each with its name: any subset of `z` (heave,
    /// m), `pitch` (rad, about +y) and `roll` (rad, about +x). A DOF not
    /// listed is held at zero.
    pub dofs: DofNames,
    /// Where the data come from.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub source: String,
}

/// The plausible range of a body's mass and inertias
/// ([`crate::plausible`]: outside it a run warns, naming the body, the
/// field, its value, the range and why). An inertia is checked only where
/// the body has the DOF it belongs to.
impl BodyDef {
    /// The ranges, one per field.
    pub const PLAUSIBLE: &'static [Plausible<BodyDef>] = &[
        Plausible {
            field: "mass_kg",
            unit: "kg",
            min: BODY_MASS_RANGE_KG.0,
            max: BODY_MASS_RANGE_KG.1,
            why: "a body of a ride model, from a wheel or a seat of a few kg to a heavy machine's frame of tens of tonnes; outside is a unit slip (g or t for kg)",
            value: |b| Some(b.mass_kg),
        },
        Plausible {
            field: "pitch_inertia_kg_m2",
            unit: "kg m^2",
            min: BODY_INERTIA_RANGE_KG_M2.0,
            max: BODY_INERTIA_RANGE_KG_M2.1,
            why: "a pitching body's inertia about its centre of gravity, from a wheel's to a 100 t frame's of about m L^2/12 over 10 m",
            value: |b| b.dofs.pitch.is_some().then_some(b.pitch_inertia_kg_m2),
        },
        Plausible {
            field: "roll_inertia_kg_m2",
            unit: "kg m^2",
            min: BODY_INERTIA_RANGE_KG_M2.0,
            max: BODY_INERTIA_RANGE_KG_M2.1,
            why: "a rolling body's inertia about its centre of gravity, from a wheel's to a 100 t frame's",
            value: |b| b.dofs.roll.is_some().then_some(b.roll_inertia_kg_m2),
        },
    ];

    /// A warning for each field outside its plausible range ([`Self::PLAUSIBLE`]),
    /// starting with `` body `NAME` ``.
    pub fn implausible(&self) -> Vec<String> {
        crate::plausible::outside(Self::PLAUSIBLE, self, &format!("body `{}`", self.name))
    }
}

/// The plausible range of a body's mass, kg: 1 kg (a wheel, a seat's
/// moving part) to 1e5 kg (above the heaviest roller's frame).
pub const BODY_MASS_RANGE_KG: (f64, f64) = (1.0, 1e5);

/// The plausible range of a body's pitch or roll inertia about its centre
/// of gravity, kg m^2: 0.1 kg m^2 (a 1 kg wheel of 1 m) to 1e6 kg m^2 (a
/// 100 t frame 10 m long, m L^2/12 = 8e5 kg m^2).
pub const BODY_INERTIA_RANGE_KG_M2: (f64, f64) = (0.1, 1e6);

/// DOF names of a body (`None`: the body does not have that DOF).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DofNames {
    /// Heave DOF name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub z: Option<String>,
    /// Pitch DOF name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pitch: Option<String>,
    /// Roll DOF name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roll: Option<String>,
}

/// Rotation axis of a torsional connection end.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Rotation {
    /// About +y.
    Pitch,
    /// About +x.
    Roll,
}

/// One end of a connection: a body point (`body`, `x_m`, `y_m`), a body
/// rotation (`body`, `rotation`) or a terrain point (`track`, `x_m`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EndDef {
    /// Body name (body point or rotation).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub body: Option<String>,
    /// Terrain track (terrain point).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub track: Option<Track>,
    /// Longitudinal position from the body's CG (body point), or in the
    /// vehicle frame (terrain point), m. Default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x_m: Option<f64>,
    /// Lateral position from the body's CG, m, +y left. Default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y_m: Option<f64>,
    /// Rotation of the body (torsional connections).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotation: Option<Rotation>,
}

/// A connection.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConnectionDef {
    /// Unique name (variants refer to it).
    pub name: String,
    /// Upper end U.
    pub upper: EndDef,
    /// Lower end L.
    pub lower: EndDef,
    /// The force element.
    pub element: Element,
    /// Where the data come from.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub source: String,
}

/// A time-dependent load on a body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadDef {
    /// Unique name.
    pub name: String,
    /// The body it acts on.
    pub body: String,
    /// Point of application from the CG, m (default 0).
    #[serde(default)]
    pub x_m: f64,
    /// Point of application from the CG, m (default 0).
    #[serde(default)]
    pub y_m: f64,
    /// The load law (`law = { kind = "rotating_eccentric", ... }`).
    pub law: LoadLaw,
    /// Where the data come from.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub source: String,
}

/// Load laws.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum LoadLaw {
    /// Rotating eccentric: vertical force `m_e*e*omega^2*sin(omega*t + phase)`, omega = 2*pi*f.
    RotatingEccentric(crate::loads::RotatingEccentric),
}

/// What a response measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Quantity {
    /// DOF displacement (m or rad).
    Displacement,
    /// DOF velocity (m/s or rad/s).
    Velocity,
    /// DOF acceleration (m/s^2 or rad/s^2).
    Acceleration,
}

/// A named response: one DOF's displacement, velocity or acceleration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResponseDef {
    /// Name in reports (e.g. `seat_heave`).
    pub name: String,
    /// DOF name.
    pub dof: String,
    /// Quantity (default acceleration).
    #[serde(default = "default_quantity")]
    pub quantity: Quantity,
    /// ISO 2631-1 frequency weighting for evaluation (e.g. `Wk`, `We`); none: unweighted only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weighting: Option<String>,
}

fn default_quantity() -> Quantity {
    Quantity::Acceleration
}

/// Alternative element sets, chosen by name at run time (`--mount KIND`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MountVariants {
    /// Name of the variant that the base connections represent.
    pub default: String,
    /// Display order of the kinds (default first); empty: the default, then
    /// the variants alphabetically.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub order: Vec<String>,
    /// Variants other than the default: each replaces the elements of named connections.
    #[serde(default)]
    pub variants: BTreeMap<String, MountVariant>,
}

/// `names` joined with commas, or `none` when there are none.
fn listed(names: &[String], none: &str) -> String {
    if names.is_empty() {
        none.into()
    } else {
        names.join(", ")
    }
}

impl MountVariants {
    /// The names: the default first, then the variants (in `order` if given,
    /// else alphabetically).
    pub fn kinds(&self) -> Vec<String> {
        if self.order.is_empty() {
            std::iter::once(self.default.clone()).chain(self.variants.keys().cloned()).collect()
        } else {
            self.order.clone()
        }
    }

    /// Checks the set named `set` (`mounts` or `seats`) against the
    /// vehicle's connection names: (field, reason) of the first fault.
    fn validate(&self, set: &str, conn_names: &HashSet<&str>) -> Result<(), (String, String)> {
        for (k, v) in &self.variants {
            if *k == self.default {
                return Err((
                    format!("{set}.variants.{k}"),
                    "a variant may not repeat the default's name".into(),
                ));
            }
            if !self.order.is_empty() && !self.order.contains(k) {
                return Err((format!("{set}.order"), format!("does not list variant `{k}`")));
            }
            for name in v.elements.keys() {
                if !conn_names.contains(name.as_str()) {
                    return Err((
                        format!("{set}.variants.{k}.elements"),
                        format!("no connection named `{name}`"),
                    ));
                }
            }
        }
        for k in &self.order {
            if *k != self.default && !self.variants.contains_key(k) {
                return Err((
                    format!("{set}.order"),
                    format!("names `{k}`, which is neither the default nor a variant"),
                ));
            }
        }
        Ok(())
    }
}

/// One variant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MountVariant {
    /// What it is.
    #[serde(default)]
    pub description: String,
    /// Where its data come from.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub source: String,
    /// Connection name -> replacement element.
    pub elements: BTreeMap<String, Element>,
}

/// Largest vehicle file read, bytes (16 MiB; the preset's export is 11 kB).
pub const MAX_VEHICLE_FILE_BYTES: u64 = 16 << 20;

/// One line for a TOML error: `line L, column C: reason` (the parser's own
/// text spans several lines with a source excerpt).
fn parse_message(text: &str, e: &toml::de::Error) -> String {
    let reason = e.message().trim().replace('\n', " ");
    match e.span() {
        Some(span) => {
            let before = &text.as_bytes()[..span.start.min(text.len())];
            let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
            let line_start = before.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
            let column = String::from_utf8_lossy(&before[line_start..]).chars().count() + 1;
            format!("line {line}, column {column}: {reason}")
        }
        None => reason,
    }
}

impl VehicleFile {
    /// Reads and validates a vehicle file.
    ///
    /// Reads at most [`MAX_VEHICLE_FILE_BYTES`]: a larger file (or an endless
    /// one such as `/dev/zero`) is refused instead of filling memory.
    pub fn from_path(path: &Path) -> Result<Self, VehicleError> {
        use std::io::Read;
        let io = |source| VehicleError::Io { path: path.to_path_buf(), source };
        let mut bytes = Vec::new();
        std::fs::File::open(path)
            .and_then(|f| f.take(MAX_VEHICLE_FILE_BYTES + 1).read_to_end(&mut bytes))
            .map_err(io)?;
        if bytes.len() as u64 > MAX_VEHICLE_FILE_BYTES {
            return Err(io(std::io::Error::other(format!(
                "larger than {} MiB; a vehicle file is a few kB of TOML",
                MAX_VEHICLE_FILE_BYTES >> 20
            ))));
        }
        let text = String::from_utf8(bytes).map_err(|e| {
            io(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!("not UTF-8 text (invalid byte at offset {})", e.utf8_error().valid_up_to()),
            ))
        })?;
        Self::from_toml_str(&text, path)
    }

    /// Parses and validates TOML text; `path` names it in errors.
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Self, VehicleError> {
        let v: VehicleFile = toml::from_str(text).map_err(|e| VehicleError::Parse {
            path: path.to_path_buf(),
            message: parse_message(text, &e),
        })?;
        v.validate(path)?;
        Ok(v)
    }

    /// Serializes to TOML text that [`VehicleFile::from_toml_str`] reads back.
    pub fn to_toml_string(&self) -> String {
        toml::to_string_pretty(self).expect("a vehicle always serializes to TOML")
    }

    /// Names of the mount kinds: the default first, then the variants.
    pub fn mount_kinds(&self) -> Vec<String> {
        self.mounts.as_ref().map_or_else(Vec::new, MountVariants::kinds)
    }

    /// Names of the seat variants: the default first, then the others.
    pub fn seat_kinds(&self) -> Vec<String> {
        self.seats.as_ref().map_or_else(Vec::new, MountVariants::kinds)
    }

    /// Names of the control variants: the default first, then the others
    /// (empty when the vehicle has no `[controls]`).
    pub fn control_kinds(&self) -> Vec<String> {
        self.controls.as_ref().map_or_else(Vec::new, crate::control::ControlVariants::kinds)
    }

    /// This vehicle with control variant `control`: its controllers replace
    /// those in force (`[[controller]]`). The default variant returns the
    /// vehicle unchanged; so does `passive` on a vehicle without
    /// `[controls]` and without controllers.
    pub fn with_control(&self, control: &str, path: &Path) -> Result<VehicleFile, VehicleError> {
        let unknown = || VehicleError::UnknownControl {
            path: path.to_path_buf(),
            requested: control.to_string(),
            available: listed(&self.control_kinds(), "(no control variants; `passive` only)"),
        };
        let Some(m) = self.controls.as_ref() else {
            return if control == crate::control::PASSIVE && self.controllers.is_empty() {
                Ok(self.clone())
            } else {
                Err(unknown())
            };
        };
        if control == m.default {
            return Ok(self.clone());
        }
        let var = m.variants.get(control).ok_or_else(unknown)?;
        let mut v = self.clone();
        v.controllers = var.controllers.clone();
        v.active_control = Some(control.to_string());
        Ok(v)
    }

    /// This vehicle with seat variant `seat`: its elements replace those of
    /// the connections it names, in the base connections and in every mount
    /// variant that names them too (so the seat holds on every mount). The
    /// default seat returns the vehicle unchanged.
    pub fn with_seat(&self, seat: &str, path: &Path) -> Result<VehicleFile, VehicleError> {
        let unknown = || VehicleError::UnknownSeat {
            path: path.to_path_buf(),
            requested: seat.to_string(),
            available: listed(&self.seat_kinds(), "(no seat variants)"),
        };
        let m = self.seats.as_ref().ok_or_else(unknown)?;
        if seat == m.default {
            return Ok(self.clone());
        }
        let var = m.variants.get(seat).ok_or_else(unknown)?;
        let mut v = self.clone();
        for c in &mut v.connections {
            if let Some(e) = var.elements.get(&c.name) {
                c.element = e.clone();
            }
        }
        for mv in v.mounts.iter_mut().flat_map(|m| m.variants.values_mut()) {
            for (name, e) in mv.elements.iter_mut() {
                if let Some(se) = var.elements.get(name) {
                    *e = se.clone();
                }
            }
        }
        Ok(v)
    }

    /// The error for a mount kind `kind` the vehicle (file `path`) has not.
    fn unknown_mount(&self, kind: &str, path: &Path) -> VehicleError {
        VehicleError::UnknownMount {
            path: path.to_path_buf(),
            requested: kind.to_string(),
            available: listed(&self.mount_kinds(), "(no mount variants)"),
        }
    }

    /// The connections with the elements of mount kind `mount` (None: the default).
    pub fn connections_for(
        &self,
        mount: Option<&str>,
        path: &Path,
    ) -> Result<Vec<ConnectionDef>, VehicleError> {
        let mut conns = self.connections.clone();
        let Some(kind) = mount else { return Ok(conns) };
        let unknown = || self.unknown_mount(kind, path);
        let m = self.mounts.as_ref().ok_or_else(unknown)?;
        if kind == m.default {
            return Ok(conns);
        }
        let var = m.variants.get(kind).ok_or_else(unknown)?;
        for c in &mut conns {
            if let Some(e) = var.elements.get(&c.name) {
                c.element = e.clone();
            }
        }
        Ok(conns)
    }

    /// The default terrain: the file's `[terrain.default]`, or flat.
    pub fn default_terrain(&self) -> ridelab_terrain::TerrainSpec {
        self.terrain.as_ref().map(|t| t.default).unwrap_or_else(ridelab_terrain::TerrainSpec::flat)
    }

    /// Checks everything that serde cannot: references, signs, ranges.
    pub fn validate(&self, path: &Path) -> Result<(), VehicleError> {
        let bad =
            |field: String, reason: String| VehicleError::Invalid { path: path.to_path_buf(), field, reason };
        if let Some(t) = &self.terrain {
            t.default.validate().map_err(|e| bad("terrain.default".into(), e.to_string()))?;
        }
        if let Some(p) = &self.published {
            let responses: Vec<&str> = self.responses.iter().map(|r| r.name.as_str()).collect();
            p.validate(&self.mount_kinds(), &responses).map_err(|(field, reason)| bad(field, reason))?;
        }
        let g = self.vehicle.gravity_m_per_s2;
        if !(g.is_finite() && g >= 0.0) {
            return Err(bad("vehicle.gravity_m_per_s2".into(), format!("must be finite and >= 0, got {g}")));
        }
        if !self.vehicle.track_start_m.is_finite() {
            return Err(bad("vehicle.track_start_m".into(), "must be finite".into()));
        }
        if self.bodies.is_empty() {
            return Err(bad("body".into(), "the vehicle has no body".into()));
        }
        let mut body_names = HashMap::new();
        let mut dof_names = HashSet::new();
        for (i, b) in self.bodies.iter().enumerate() {
            let f = |k: &str| format!("body[{i}] `{}`.{k}", b.name);
            if body_names.insert(b.name.as_str(), b).is_some() {
                return Err(bad(f("name"), "duplicate body name".into()));
            }
            if !(b.mass_kg.is_finite() && b.mass_kg > 0.0) {
                return Err(bad(f("mass_kg"), format!("mass must be finite and > 0, got {}", b.mass_kg)));
            }
            for (key, val, has) in [
                ("pitch_inertia_kg_m2", b.pitch_inertia_kg_m2, b.dofs.pitch.is_some()),
                ("roll_inertia_kg_m2", b.roll_inertia_kg_m2, b.dofs.roll.is_some()),
            ] {
                if !val.is_finite() || val < 0.0 || (has && val <= 0.0) {
                    return Err(bad(
                        f(key),
                        format!("must be finite, >= 0, and > 0 when the body has that DOF; got {val}"),
                    ));
                }
            }
            let names = [&b.dofs.z, &b.dofs.pitch, &b.dofs.roll];
            if names.iter().all(|n| n.is_none()) {
                return Err(bad(f("dofs"), "a body needs at least one of z, pitch, roll".into()));
            }
            for n in names.into_iter().flatten() {
                if n.is_empty() || !dof_names.insert(n.clone()) {
                    return Err(bad(f("dofs"), format!("DOF name `{n}` is empty or used twice")));
                }
            }
        }
        if !self.vehicle.dof_order.is_empty() {
            let listed: HashSet<_> = self.vehicle.dof_order.iter().cloned().collect();
            if listed != dof_names || listed.len() != self.vehicle.dof_order.len() {
                return Err(bad("vehicle.dof_order".into(), "must list every DOF name exactly once".into()));
            }
        }
        let mut conn_names = HashSet::new();
        // The element sets to check, each a (label, elements replacing the
        // base connections', whether only the connections it names belong
        // to it): the base connections, every mount variant's (the default
        // again where `order` lists it), every seat variant's. Borrowed:
        // nothing is copied, and a label is formatted only for an error.
        type ElementSet<'v> = (Option<String>, Option<&'v BTreeMap<String, Element>>, bool);
        let mut sets: Vec<ElementSet> = vec![(None, None, false)];
        if let Some(m) = &self.mounts {
            for k in m.kinds().iter().skip(1) {
                let elements = if *k == m.default {
                    None
                } else {
                    match m.variants.get(k) {
                        Some(var) => Some(&var.elements),
                        // A kind in `order` that is not a variant: the error a
                        // run with that kind gives.
                        None => return Err(self.unknown_mount(k, path)),
                    }
                };
                sets.push((Some(format!("mounts.variants.{k}")), elements, false));
            }
        }
        if let Some(seats) = &self.seats {
            for (k, var) in &seats.variants {
                sets.push((Some(format!("seats.variants.{k}")), Some(&var.elements), true));
            }
        }
        for (i, c) in self.connections.iter().enumerate() {
            if !conn_names.insert(c.name.as_str()) {
                return Err(bad(
                    format!("connection[{i}].name"),
                    format!("duplicate connection name `{}`", c.name),
                ));
            }
        }
        for (variant, elements, only_named) in &sets {
            let named = self.connections.iter().filter_map(|c| match elements.and_then(|e| e.get(&c.name)) {
                Some(e) => Some((c, e)),
                None => (!only_named).then_some((c, &c.element)),
            });
            for (i, (c, element)) in named.enumerate() {
                let at = || match variant {
                    None => format!("connection[{i}] `{}`", c.name),
                    Some(v) => format!("{v}.elements.\"{}\"", c.name),
                };
                element.validate().map_err(|r| bad(format!("{}.element", at()), r))?;
                let torsional = element.motion() == crate::elements::Motion::Torsional;
                for (end_name, end) in [("upper", &c.upper), ("lower", &c.lower)] {
                    check_end(end, torsional, &body_names)
                        .map_err(|r| bad(format!("{}.{end_name}", at()), r))?;
                }
                if c.upper.track.is_some() {
                    return Err(bad(
                        format!("{}.upper", at()),
                        "the upper end must be a body; put the terrain at the lower end".into(),
                    ));
                }
                if matches!(element, Element::BekkerTyre(_)) && c.lower.track.is_none() {
                    return Err(bad(
                        format!("{}.lower", at()),
                        "a bekker_tyre connection must end on the terrain (`track`)".into(),
                    ));
                }
            }
        }
        for (set, m) in [("mounts", &self.mounts), ("seats", &self.seats)] {
            if let Some(m) = m {
                m.validate(set, &conn_names).map_err(|(field, reason)| bad(field, reason))?;
            }
        }
        self.validate_controls(&body_names, &conn_names).map_err(|(field, reason)| bad(field, reason))?;
        let mut load_names = HashSet::new();
        for (i, l) in self.loads.iter().enumerate() {
            let f = |k: &str| format!("load[{i}] `{}`.{k}", l.name);
            if !load_names.insert(l.name.as_str()) {
                return Err(bad(f("name"), "duplicate load name".into()));
            }
            if !body_names.contains_key(l.body.as_str()) {
                return Err(bad(f("body"), format!("no body named `{}`", l.body)));
            }
            if !(l.x_m.is_finite() && l.y_m.is_finite()) {
                return Err(bad(f("x_m"), "position must be finite".into()));
            }
            let LoadLaw::RotatingEccentric(e) = &l.law;
            e.validate().map_err(|r| bad(f("law"), r))?;
        }
        let mut resp_names = HashSet::new();
        for (i, r) in self.responses.iter().enumerate() {
            if !resp_names.insert(r.name.as_str()) {
                return Err(bad(format!("response[{i}].name"), format!("duplicate response `{}`", r.name)));
            }
            if !dof_names.contains(&r.dof) {
                return Err(bad(format!("response[{i}].dof"), format!("no DOF named `{}`", r.dof)));
            }
        }
        Ok(())
    }

    /// Checks `[controls]` and `[[controller]]` against the bodies and
    /// connections: (field, reason) of the first fault.
    fn validate_controls(
        &self,
        bodies: &HashMap<&str, &BodyDef>,
        conns: &HashSet<&str>,
    ) -> Result<(), (String, String)> {
        use crate::control::validate_controllers;
        validate_controllers(&self.controllers, "controller", bodies, conns)?;
        let Some(m) = &self.controls else { return Ok(()) };
        for (k, v) in &m.variants {
            if *k == m.default {
                return Err((
                    format!("controls.variants.{k}"),
                    "a variant may not repeat the default's name".into(),
                ));
            }
            if !m.order.is_empty() && !m.order.contains(k) {
                return Err(("controls.order".into(), format!("does not list variant `{k}`")));
            }
            validate_controllers(
                &v.controllers,
                &format!("controls.variants.{k}.controllers"),
                bodies,
                conns,
            )?;
        }
        for k in &m.order {
            if *k != m.default && !m.variants.contains_key(k) {
                return Err((
                    "controls.order".into(),
                    format!("names `{k}`, which is neither the default nor a variant"),
                ));
            }
        }
        Ok(())
    }

    /// A path-like label for errors about a preset.
    pub fn preset_label(name: &str) -> PathBuf {
        PathBuf::from(format!("<preset {name}>"))
    }
}

fn check_end(end: &EndDef, torsional: bool, bodies: &HashMap<&str, &BodyDef>) -> Result<(), String> {
    for (k, v) in [("x_m", end.x_m), ("y_m", end.y_m)] {
        if let Some(v) = v {
            if !v.is_finite() {
                return Err(format!("`{k}` must be finite, got {v}"));
            }
        }
    }
    match (&end.body, &end.track) {
        (Some(_), Some(_)) => Err("give either `body` or `track`, not both".into()),
        (None, None) => Err("needs `body` (a body point or rotation) or `track` (a terrain point)".into()),
        (None, Some(_)) => {
            if torsional {
                return Err("a torsional element cannot end on the terrain".into());
            }
            if end.y_m.is_some() || end.rotation.is_some() {
                return Err("a terrain point takes only `track` and `x_m`".into());
            }
            Ok(())
        }
        (Some(name), None) => {
            let b = bodies.get(name.as_str()).ok_or_else(|| format!("no body named `{name}`"))?;
            match (torsional, end.rotation) {
                (true, None) => {
                    Err("a torsional element needs `rotation = \"pitch\"|\"roll\"` at both ends".into())
                }
                (false, Some(_)) => Err("`rotation` is only for torsional elements".into()),
                (true, Some(r)) => {
                    if end.x_m.is_some() || end.y_m.is_some() {
                        return Err("a rotation end takes no `x_m`/`y_m`".into());
                    }
                    let has = match r {
                        Rotation::Pitch => b.dofs.pitch.is_some(),
                        Rotation::Roll => b.dofs.roll.is_some(),
                    };
                    if has {
                        Ok(())
                    } else {
                        Err(format!("body `{name}` has no {r:?} DOF"))
                    }
                }
                (false, None) => Ok(()),
            }
        }
    }
}
