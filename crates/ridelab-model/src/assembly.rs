//! The compiled model: flat arrays of DOFs, connection rows and elements,
//! and the right-hand side of the first-order equations of motion.
//!
//! # State vector
//! `y = [q (n), q_dot (n), e (m)]`: the `n` DOF displacements (m or rad) in
//! DOF order, their velocities, then the `m` internal element states in
//! connection order. The right-hand side is `y' = [q_dot, M^-1*Q, e']`
//! with `M` diagonal (mass or inertia) and `Q` the generalized forces.
//!
//! # Kinematics
//! A connection end on a body is a row `w = sum(c_j*q_j)` of at most three
//! coefficients: `(1, -x, +y)` on the body's `(z, pitch, roll)` for a point
//! `(x, y)`, or a single `1` on an angle for a rotation end; the same row
//! maps the element force back: `Q_j += c_j*F` at U, `Q_j -= c_j*F` at L. A
//! DOF the body lacks is simply absent from the row (held at zero).

use crate::control::{Controller, Sensing, SensorValues};
use crate::elements::{Element, ElementJacobian, Kinematics, Linearisation, Linearisations};
use crate::error::VehicleError;
use crate::loads::RotatingEccentric;
use crate::vehicle::{BodyDef, EndDef, LoadLaw, Rotation, VehicleFile};
use ridelab_terrain::{Terrain, Track};
use std::collections::HashMap;
use std::path::Path;

/// A linear combination of at most three DOFs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row {
    idx: [usize; 3],
    coef: [f64; 3],
    len: usize,
}

impl Row {
    fn new() -> Self {
        Self { idx: [0; 3], coef: [0.0; 3], len: 0 }
    }
    fn push(&mut self, i: usize, c: f64) {
        self.idx[self.len] = i;
        self.coef[self.len] = c;
        self.len += 1;
    }
    /// `sum(c_j*v[j])`.
    #[inline(always)]
    pub fn dot(&self, v: &[f64]) -> f64 {
        // Unrolled by length (the same sums in the same order as a loop
        // from 0.0): the hot loop of the right-hand side.
        let (i, c) = (&self.idx, &self.coef);
        match self.len {
            0 => 0.0,
            1 => 0.0 + c[0] * v[i[0]],
            2 => 0.0 + c[0] * v[i[0]] + c[1] * v[i[1]],
            _ => 0.0 + c[0] * v[i[0]] + c[1] * v[i[1]] + c[2] * v[i[2]],
        }
    }
    /// `out[j] += f*c_j`.
    #[inline(always)]
    pub fn scatter(&self, f: f64, out: &mut [f64]) {
        let (i, c) = (&self.idx, &self.coef);
        match self.len {
            0 => {}
            1 => out[i[0]] += c[0] * f,
            2 => {
                out[i[0]] += c[0] * f;
                out[i[1]] += c[1] * f;
            }
            _ => {
                out[i[0]] += c[0] * f;
                out[i[1]] += c[1] * f;
                out[i[2]] += c[2] * f;
            }
        }
    }
    /// The row with each coefficient `c_j` times `scale[j]` (for example
    /// the DOFs' inverse masses: the row that puts a force on the rates).
    pub(crate) fn scaled(&self, scale: &[f64]) -> Row {
        let mut r = *self;
        for k in 0..r.len {
            r.coef[k] *= scale[r.idx[k]];
        }
        r
    }
    /// The (DOF index, coefficient) pairs.
    pub fn terms(&self) -> impl Iterator<Item = (usize, f64)> + '_ {
        (0..self.len).map(|k| (self.idx[k], self.coef[k]))
    }
}

/// One end of a compiled connection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum End {
    /// A body point or rotation.
    Body(Row),
    /// A terrain point at longitudinal position `x_m` (vehicle frame).
    Terrain {
        /// Track.
        track: Track,
        /// Longitudinal position, m.
        x_m: f64,
    },
}

/// A compiled connection.
#[derive(Debug, Clone, PartialEq)]
pub struct Connection {
    /// Name (from the file).
    pub name: String,
    /// Upper end (always a body).
    pub upper: Row,
    /// Lower end.
    pub lower: End,
    /// Force element.
    pub element: Element,
    /// Offset of the element's internal states in the internal-state block.
    pub state_offset: usize,
    /// For a unilateral contact ([`Element::is_unilateral_contact`]), its bit
    /// in the contact signature ([`Assembly::rhs_with_contacts`]): its index
    /// among the contacts, modulo 64. `None` for other elements.
    pub contact_bit: Option<u32>,
    /// Its controller's index in [`Assembly::controllers`], if a
    /// controller sets one of its parameters.
    pub control: Option<usize>,
}

/// A compiled load.
#[derive(Debug, Clone, PartialEq)]
pub struct Load {
    /// Name.
    pub name: String,
    /// Point row on the body.
    pub row: Row,
    /// Law.
    pub eccentric: RotatingEccentric,
    /// A gate set from outside the run (None: always on): the load's force
    /// times the gate's value (1 on, 0 off; an FMU's `eccentric_on` input,
    /// [`crate::control::ExternalCommand`]). The eccentric's phase runs on
    /// from t = 0 whatever the gate: switched on again at t, the force is
    /// `m_e e omega^2 sin(omega t + phase)` from there.
    pub gate: Option<crate::control::ExternalCommand>,
}

impl Load {
    /// The gate's value now (1 without a gate).
    #[inline]
    pub fn gate_value(&self) -> f64 {
        self.gate.as_ref().map_or(1.0, |g| g.get())
    }
}

/// What drives the model besides its state: the terrain, the travel speed,
/// the time and whether loads are on.
#[derive(Debug, Clone, Copy)]
pub struct Inputs<'a> {
    /// Terrain profile (None: flat, zero elevation).
    pub terrain: Option<&'a Terrain>,
    /// Travel speed along the tracks, m/s.
    pub speed_m_per_s: f64,
    /// Whether time-dependent loads act (false for the static equilibrium).
    pub loads_on: bool,
}

/// The compiled vehicle.
#[derive(Debug, Clone)]
pub struct Assembly {
    /// Vehicle name.
    pub name: String,
    /// Mount kind compiled (None: the file's base connections).
    pub mount: Option<String>,
    /// DOF names in state order.
    pub dof_names: Vec<String>,
    /// Unit of each DOF (`m` or `rad`).
    pub dof_units: Vec<&'static str>,
    /// Body that owns each DOF.
    pub dof_body: Vec<String>,
    inv_mass: Vec<f64>,
    /// Mass or inertia of each DOF, kg or kg m^2.
    pub mass: Vec<f64>,
    gravity_q: Vec<f64>,
    /// Connections.
    pub connections: Vec<Connection>,
    /// Loads.
    pub loads: Vec<Load>,
    /// Internal-state names (`connection.state`) and units.
    pub state_names: Vec<(String, &'static str)>,
    /// Distance along the track of the vehicle origin at t = 0, m.
    pub track_start_m: f64,
    /// The bodies as the vehicle describes them (for their plausibility
    /// check, [`Self::implausible`]).
    pub bodies: Vec<BodyDef>,
    /// The valves of the controllers in force ([`crate::control`]); their
    /// states follow the elements' in the internal-state block.
    pub controllers: Vec<Controller>,
}

impl Assembly {
    /// Compiles a validated vehicle with mount kind `mount` (None: default).
    pub fn new(v: &VehicleFile, mount: Option<&str>, path: &Path) -> Result<Self, VehicleError> {
        let conns = v.connections_for(mount, path)?;
        // DOF order.
        let mut dofs: Vec<(String, &'static str, usize, u8)> = Vec::new(); // name, unit, body, axis
        for (bi, b) in v.bodies.iter().enumerate() {
            for (axis, n, unit) in
                [(0u8, &b.dofs.z, "m"), (1, &b.dofs.pitch, "rad"), (2, &b.dofs.roll, "rad")]
            {
                if let Some(n) = n {
                    dofs.push((n.clone(), unit, bi, axis));
                }
            }
        }
        if !v.vehicle.dof_order.is_empty() {
            let pos: HashMap<&str, usize> =
                v.vehicle.dof_order.iter().enumerate().map(|(i, n)| (n.as_str(), i)).collect();
            dofs.sort_by_key(|d| pos[d.0.as_str()]);
        }
        let index: HashMap<(usize, u8), usize> =
            dofs.iter().enumerate().map(|(i, d)| ((d.2, d.3), i)).collect();
        let body_index: HashMap<&str, usize> =
            v.bodies.iter().enumerate().map(|(i, b)| (b.name.as_str(), i)).collect();
        let g = v.vehicle.gravity_m_per_s2;
        let mass: Vec<f64> = dofs
            .iter()
            .map(|d| {
                let b = &v.bodies[d.2];
                [b.mass_kg, b.pitch_inertia_kg_m2, b.roll_inertia_kg_m2][d.3 as usize]
            })
            .collect();
        let gravity_q = dofs.iter().zip(&mass).map(|(d, m)| if d.3 == 0 { -m * g } else { 0.0 }).collect();
        let point_row = |body: usize, x: f64, y: f64| {
            let mut r = Row::new();
            for (axis, c) in [(0u8, 1.0), (1, -x), (2, y)] {
                if let Some(&i) = index.get(&(body, axis)) {
                    if c != 0.0 || axis == 0 {
                        r.push(i, c);
                    }
                }
            }
            r
        };
        let end_row = |e: &EndDef| -> End {
            match (&e.body, e.track) {
                (Some(b), _) => {
                    let bi = body_index[b.as_str()];
                    match e.rotation {
                        Some(rot) => {
                            let mut r = Row::new();
                            let axis = if rot == Rotation::Pitch { 1 } else { 2 };
                            r.push(index[&(bi, axis)], 1.0);
                            End::Body(r)
                        }
                        None => End::Body(point_row(bi, e.x_m.unwrap_or(0.0), e.y_m.unwrap_or(0.0))),
                    }
                }
                (None, Some(track)) => End::Terrain { track, x_m: e.x_m.unwrap_or(0.0) },
                (None, None) => unreachable!("validated"),
            }
        };
        let mut connections = Vec::with_capacity(conns.len());
        let mut state_names = Vec::new();
        let mut contacts = 0u32;
        for c in &conns {
            let End::Body(upper) = end_row(&c.upper) else { unreachable!("validated: upper is a body") };
            let offset = state_names.len();
            for (sn, unit) in c.element.state_names() {
                state_names.push((format!("{}.{}", c.name, sn), *unit));
            }
            connections.push(Connection {
                name: c.name.clone(),
                upper,
                lower: end_row(&c.lower),
                element: c.element.clone(),
                state_offset: offset,
                contact_bit: c.element.is_unilateral_contact().then(|| {
                    contacts += 1;
                    (contacts - 1) % 64
                }),
                control: None,
            });
        }
        let controllers = compile_controllers(v, mount, &mut connections, &mut state_names, &end_row, path)?;
        let loads = v
            .loads
            .iter()
            .map(|l| {
                let LoadLaw::RotatingEccentric(e) = &l.law;
                Load {
                    name: l.name.clone(),
                    row: point_row(body_index[l.body.as_str()], l.x_m, l.y_m),
                    eccentric: *e,
                    gate: None,
                }
            })
            .collect();
        let mut asm = Self {
            name: v.vehicle.name.clone(),
            mount: mount.map(str::to_string),
            dof_names: dofs.iter().map(|d| d.0.clone()).collect(),
            dof_units: dofs.iter().map(|d| d.1).collect(),
            dof_body: dofs.iter().map(|d| v.bodies[d.2].name.clone()).collect(),
            inv_mass: mass.iter().map(|m| 1.0 / m).collect(),
            mass,
            gravity_q,
            connections,
            loads,
            state_names,
            track_start_m: v.vehicle.track_start_m,
            bodies: v.bodies.clone(),
            controllers,
        };
        asm.resolve_ride_positions(path)?;
        Ok(asm)
    }

    /// Sets the ride position of every weight-adjusted suspension seat
    /// ([`crate::elements::SuspensionSeat::ride_compression_m`] not given)
    /// to its compression at the static equilibrium on level ground with
    /// the loads off. The stops are open while the ride position is unknown,
    /// and open at the ride position once it is set (|h| < stroke/2), so
    /// that equilibrium is the equilibrium of the completed model too.
    fn resolve_ride_positions(&mut self, path: &Path) -> Result<(), VehicleError> {
        let seats: Vec<usize> = (0..self.connections.len())
            .filter(|&ci| {
                matches!(&self.connections[ci].element, Element::SuspensionSeat(s) if s.ride_compression_m.is_none())
            })
            .collect();
        if seats.is_empty() {
            return Ok(());
        }
        let level = Inputs { terrain: None, speed_m_per_s: 0.0, loads_on: false };
        let eq = crate::equilibrium::static_equilibrium(self, &level).map_err(|e| VehicleError::Invalid {
            path: path.to_path_buf(),
            field: format!("connection `{}`", self.connections[seats[0]].name),
            reason: format!(
                "the suspension seat's ride position (its static compression) could not be found: {e}"
            ),
        })?;
        for ci in seats {
            let delta = self.connection_kinematics(ci, 0.0, &eq.state, &level).delta();
            if let Element::SuspensionSeat(s) = &mut self.connections[ci].element {
                s.ride_compression_m = Some(delta);
            }
        }
        Ok(())
    }

    /// Number of DOFs n.
    pub fn n_dof(&self) -> usize {
        self.dof_names.len()
    }

    /// Number of internal element states m.
    pub fn n_internal(&self) -> usize {
        self.state_names.len()
    }

    /// A warning for each parameter of the bodies, elements and loads this
    /// assembly runs (its mount and seat variants applied) outside its
    /// plausible range ([`crate::plausible`]), naming the body, connection
    /// or load, the field, the value, the range and why.
    pub fn implausible(&self) -> Vec<String> {
        let mut out: Vec<String> = self.bodies.iter().flat_map(BodyDef::implausible).collect();
        out.extend(
            self.connections.iter().flat_map(|c| c.element.implausible(&format!("connection `{}`", c.name))),
        );
        for l in &self.loads {
            let place = format!("load `{}`", l.name);
            out.extend(crate::plausible::outside(RotatingEccentric::PLAUSIBLE, &l.eccentric, &place));
        }
        out
    }

    /// Length of the state vector, 2n + m.
    pub fn n_state(&self) -> usize {
        2 * self.n_dof() + self.n_internal()
    }

    /// Name of state `i` of the full state vector (`z_s`, `z_s'`, `mount.v` ...).
    pub fn state_name(&self, i: usize) -> String {
        let n = self.n_dof();
        if i < n {
            self.dof_names[i].clone()
        } else if i < 2 * n {
            format!("{}_dot", self.dof_names[i - n])
        } else {
            self.state_names[i - 2 * n].0.clone()
        }
    }

    /// Index of a DOF by name.
    pub fn dof_index(&self, name: &str) -> Option<usize> {
        self.dof_names.iter().position(|d| d == name)
    }

    /// The track distance range `[min, max]` (m) read by a run of `duration_s` at `speed`.
    pub fn terrain_range_m(&self, speed_m_per_s: f64, duration_s: f64) -> Option<(f64, f64)> {
        let xs = self.connections.iter().filter_map(|c| match c.lower {
            End::Terrain { x_m, .. } => Some(self.track_start_m + x_m),
            End::Body(_) => None,
        });
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for x in xs {
            lo = lo.min(x);
            hi = hi.max(x);
        }
        if lo > hi {
            return None;
        }
        let travel = speed_m_per_s * duration_s;
        Some((lo.min(lo + travel), hi.max(hi + travel)))
    }

    /// Lower-end kinematics of a connection.
    #[inline(always)]
    fn lower_kinematics(&self, end: &End, q: &[f64], qd: &[f64], t: f64, inp: &Inputs) -> (f64, f64) {
        match *end {
            End::Body(r) => (r.dot(q), r.dot(qd)),
            End::Terrain { track, x_m } => match inp.terrain {
                None => (0.0, 0.0),
                Some(p) => {
                    let (z, slope) = p.elevation_and_slope(track, self.track_distance_m(x_m, t, inp));
                    (z, slope * inp.speed_m_per_s)
                }
            },
        }
    }

    /// The distance along the profile, m, at time `t` (s) of a ground end
    /// `x_m` (m) ahead of the reference point.
    #[inline(always)]
    fn track_distance_m(&self, x_m: f64, t: f64, inp: &Inputs) -> f64 {
        self.track_start_m + x_m + inp.speed_m_per_s * t
    }

    /// The terrain elevation (m) and its rate (m/s) under the lower end of
    /// connection `ci` at time `t` (s), `None` when that end is a body.
    pub fn ground_input(&self, ci: usize, t: f64, inp: &Inputs) -> Option<(f64, f64)> {
        let end = &self.connections[ci].lower;
        match end {
            End::Terrain { .. } => Some(self.lower_kinematics(end, &[], &[], t, inp)),
            End::Body(_) => None,
        }
    }

    /// The linear piece of the terrain under the lower end of connection
    /// `ci` at time `t` (s) ([`Terrain::piece`]; 0 on flat ground), `None`
    /// when that end is a body. Where it is the same at two times, the
    /// terrain input ([`Assembly::ground_input`]) is linear in time between
    /// them and its rate constant.
    pub fn ground_piece(&self, ci: usize, t: f64, inp: &Inputs) -> Option<usize> {
        match self.connections[ci].lower {
            End::Terrain { x_m, .. } => {
                Some(inp.terrain.map_or(0, |p| p.piece(self.track_distance_m(x_m, t, inp))))
            }
            End::Body(_) => None,
        }
    }

    /// Displacements and velocities of both ends of connection `c`.
    #[inline(always)]
    pub(crate) fn kinematics(
        &self,
        c: &Connection,
        q: &[f64],
        qd: &[f64],
        t: f64,
        inp: &Inputs,
    ) -> Kinematics {
        Self::kinematics_with_lower(c, q, qd, self.lower_kinematics(&c.lower, q, qd, t, inp))
    }

    /// [`Assembly::kinematics`] with the lower end's displacement and
    /// velocity given (a ground input looked up once for several uses).
    #[inline(always)]
    pub(crate) fn kinematics_with_lower(
        c: &Connection,
        q: &[f64],
        qd: &[f64],
        (w_lower, w_lower_dot): (f64, f64),
    ) -> Kinematics {
        Kinematics { w_upper: c.upper.dot(q), w_upper_dot: c.upper.dot(qd), w_lower, w_lower_dot }
    }

    /// The right-hand side `dy = f(t, y)`. Does not allocate.
    pub fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64], inp: &Inputs) {
        self.rhs_with_contacts(t, y, dy, inp);
    }

    /// The bits of the switching signature ([`Assembly::rhs_with_contacts`])
    /// that belong to unilateral contacts; the others are the controllers'
    /// valve switches (bits 32-61). 0 without contacts.
    pub fn contact_bits(&self) -> u64 {
        self.connections.iter().filter_map(|c| c.contact_bit).fold(0, |m, b| m | 1u64 << b)
    }

    /// [`Assembly::rhs`], returning the contact signature at `(t, y)`: a
    /// value that changes whenever one unilateral contact
    /// ([`Element::is_unilateral_contact`]) is made or lost. Bit `i mod 64`
    /// of the signature is flipped by the `i`-th contact of
    /// [`Assembly::connections`] being in contact (force > 0), so a single
    /// change always shows; with more than 64 contacts two simultaneous
    /// changes 64 contacts apart could cancel. 0 for a model without
    /// contacts. Does not allocate.
    #[inline]
    pub fn rhs_with_contacts(&self, t: f64, y: &[f64], dy: &mut [f64], inp: &Inputs) -> u64 {
        let mut signature = 0u64;
        let n = self.n_dof();
        let (q, rest) = y.split_at(n);
        let (qd, ev) = rest.split_at(n);
        let (dq, drest) = dy.split_at_mut(n);
        let (acc, dev) = drest.split_at_mut(n);
        dq.copy_from_slice(qd);
        acc.copy_from_slice(&self.gravity_q);
        for c in &self.connections {
            let k = self.kinematics(c, q, qd, t, inp);
            let ns = c.element.n_states();
            let o = c.state_offset;
            let f = match c.control {
                None => c.element.force(&k, &ev[o..o + ns], &mut dev[o..o + ns]),
                Some(i) => {
                    let ctl = &self.controllers[i];
                    ctl.parameter.force(&c.element, &k, &ev[o..o + ns], &mut dev[o..o + ns], ev[ctl.state])
                }
            };
            if let Some(bit) = c.contact_bit {
                signature ^= u64::from(f > 0.0) << bit;
            }
            c.upper.scatter(f, acc);
            if let End::Body(r) = &c.lower {
                r.scatter(-f, acc);
            }
        }
        if inp.loads_on {
            for l in &self.loads {
                let f = match &l.gate {
                    None => l.eccentric.force(t),
                    Some(g) => g.get() * l.eccentric.force(t),
                };
                l.row.scatter(f, acc);
            }
        }
        for (a, im) in acc.iter_mut().zip(&self.inv_mass) {
            *a *= im;
        }
        if !self.controllers.is_empty() {
            signature ^= self.valve_rates(t, q, qd, acc, ev, dev, inp);
        }
        signature
    }

    /// The true sensor values of controller `ctl` at a state (`acc`: the
    /// DOF accelerations, read only by a law that needs them).
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn sensor_values(
        &self,
        ctl: &Controller,
        t: f64,
        q: &[f64],
        qd: &[f64],
        acc: &[f64],
        inp: &Inputs,
    ) -> SensorValues {
        let velocity = |e: &End| self.lower_kinematics(e, q, qd, t, inp).1;
        let rel = self.kinematics(&self.connections[ctl.relative], q, qd, t, inp);
        let body_acceleration_m_per_s2 = match (&ctl.body, ctl.law.needs_acceleration()) {
            (End::Body(r), true) => r.dot(acc),
            _ => 0.0,
        };
        SensorValues {
            body_velocity_m_per_s: velocity(&ctl.body),
            body_acceleration_m_per_s2,
            base_velocity_m_per_s: velocity(&ctl.base),
            relative_velocity_m_per_s: -rel.delta_dot(),
        }
    }

    /// What the law of `ctl` reads from the true values `truth` at time `t`
    /// and internal states `ev`: delayed through its delay states and with
    /// its noise ([`crate::control::sensing`]); the true values where it has neither.
    #[inline]
    fn readings(ctl: &Controller, t: f64, truth: &SensorValues, ev: &[f64]) -> SensorValues {
        let s = &ctl.sensing;
        if s.delay_state.is_none() && !s.noisy() {
            return *truth;
        }
        let mut u = truth.to_array();
        if let Some(o) = s.delay_state {
            for (i, ui) in u.iter_mut().enumerate() {
                *ui = Sensing::delayed(*ui, ev[o + i]);
            }
        }
        if s.noisy() {
            for (i, ui) in u.iter_mut().enumerate() {
                *ui += s.noise(i, t);
            }
        }
        SensorValues::from_array(u)
    }

    /// Writes each valve's rate `(command - c)/tau` (and its delay states'
    /// rates) into `dev` and returns the controllers' switching bits.
    #[allow(clippy::too_many_arguments)]
    fn valve_rates(
        &self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        acc: &[f64],
        ev: &[f64],
        dev: &mut [f64],
        inp: &Inputs,
    ) -> u64 {
        let mut bits = 0u64;
        for ctl in &self.controllers {
            let truth = self.sensor_values(ctl, t, q, qd, acc, inp);
            let (cmd, b) = ctl.command(&Self::readings(ctl, t, &truth, ev));
            dev[ctl.state] = (cmd - ev[ctl.state]) / ctl.tau_s;
            if let Some(o) = ctl.sensing.delay_state {
                for (i, u) in truth.to_array().into_iter().enumerate() {
                    dev[o + i] = ctl.sensing.delay_rate(u, ev[o + i]);
                }
            }
            bits ^= b;
        }
        bits
    }

    /// Each controller's command (in its parameter's unit) and its
    /// switching bits at state `y` with rate `dy` (the accelerations in
    /// `dy[n..2n]`), in [`Assembly::controllers`] order, into `out`.
    pub fn valve_commands(&self, t: f64, y: &[f64], dy: &[f64], inp: &Inputs, out: &mut [(f64, u64)]) {
        let n = self.n_dof();
        let (q, qd, acc, ev) = (&y[..n], &y[n..2 * n], &dy[n..2 * n], &y[2 * n..]);
        for (o, ctl) in out.iter_mut().zip(&self.controllers) {
            let truth = self.sensor_values(ctl, t, q, qd, acc, inp);
            *o = ctl.command(&Self::readings(ctl, t, &truth, ev));
        }
    }

    /// Each controller's sensor values at state `y` with rate `dy`, in
    /// [`Assembly::controllers`] order: (true, as its law reads them
    /// through its delay and noise). SI: m/s, m/s^2.
    pub fn sensor_readings(
        &self,
        t: f64,
        y: &[f64],
        dy: &[f64],
        inp: &Inputs,
    ) -> Vec<(SensorValues, SensorValues)> {
        let n = self.n_dof();
        let (q, qd, acc, ev) = (&y[..n], &y[n..2 * n], &dy[n..2 * n], &y[2 * n..]);
        self.controllers
            .iter()
            .map(|ctl| {
                let truth = self.sensor_values(ctl, t, q, qd, acc, inp);
                (truth, Self::readings(ctl, t, &truth, ev))
            })
            .collect()
    }

    /// The element of connection `ci` as it acts at internal states `ev`:
    /// with its controller's valve value in place of the parameter.
    fn acting_element(&self, ci: usize, ev: &[f64]) -> std::borrow::Cow<'_, Element> {
        let c = &self.connections[ci];
        match c.control {
            None => std::borrow::Cow::Borrowed(&c.element),
            Some(i) => {
                let ctl = &self.controllers[i];
                let e = crate::control::with_parameter(&c.element, ctl.parameter, ev[ctl.state]);
                std::borrow::Cow::Owned(e.expect("checked when the assembly was built"))
            }
        }
    }

    /// Kinematics of connection `ci` (index into [`Assembly::connections`])
    /// at state `y`: body-point displacements and velocities (m, m/s or rad,
    /// rad/s), or the terrain elevation and its rate under a ground end.
    pub fn connection_kinematics(&self, ci: usize, t: f64, y: &[f64], inp: &Inputs) -> Kinematics {
        let n = self.n_dof();
        self.kinematics(&self.connections[ci], &y[..n], &y[n..2 * n], t, inp)
    }

    /// The element Jacobian of connection `ci` at state `y` (see
    /// [`ElementJacobian`]).
    pub fn connection_jacobian(&self, ci: usize, t: f64, y: &[f64], inp: &Inputs) -> ElementJacobian {
        self.connection_jacobian_with(ci, t, y, inp, Linearisation::Tangent)
    }

    /// As [`Assembly::connection_jacobian`], with the amplitude-dependent
    /// dampers linearised by `lin`.
    pub fn connection_jacobian_with(
        &self,
        ci: usize,
        t: f64,
        y: &[f64],
        inp: &Inputs,
        lin: Linearisation,
    ) -> ElementJacobian {
        let c = &self.connections[ci];
        let k = self.connection_kinematics(ci, t, y, inp);
        let o = 2 * self.n_dof() + c.state_offset;
        let e = self.acting_element(ci, &y[2 * self.n_dof()..]);
        e.jacobian_with(&k, &y[o..o + c.element.n_states()], lin)
    }

    /// Inverse mass or inertia of each DOF, 1/kg or 1/(kg m^2).
    pub fn inverse_mass(&self) -> &[f64] {
        &self.inv_mass
    }

    /// The analytic Jacobian `J = df/dy` (row-major, `n_state x n_state`)
    /// of [`Assembly::rhs`] at `(t, y)`, assembled from every element's
    /// [`ElementJacobian`]. Terrain elevations are inputs, not states: a
    /// ground end contributes nothing to `J`. Time-dependent loads do not
    /// depend on the state. Units of `J[i][j]`: rate unit of state i per
    /// unit of state j.
    pub fn jacobian(&self, t: f64, y: &[f64], inp: &Inputs) -> Vec<Vec<f64>> {
        self.jacobian_with(t, y, inp, Linearisation::Tangent)
    }

    /// As [`Assembly::jacobian`], with the amplitude-dependent dampers
    /// linearised by `lin` (statistical linearisation replaces their tangent
    /// by the Gaussian equivalent damping), one for all connections or one
    /// per connection ([`Linearisations`]).
    pub fn jacobian_with(
        &self,
        t: f64,
        y: &[f64],
        inp: &Inputs,
        lin: impl Into<Linearisations>,
    ) -> Vec<Vec<f64>> {
        let lin = lin.into();
        let n = self.n_dof();
        let ns = self.n_state();
        let mut jac = vec![vec![0.0; ns]; ns];
        for (i, row) in jac.iter_mut().enumerate().take(n) {
            row[n + i] = 1.0;
        }
        // A sparse gradient: (state index, d/dy) of one scalar (force or rate).
        let mut grad: Vec<(usize, f64)> = Vec::with_capacity(16);
        for (ci, c) in self.connections.iter().enumerate() {
            let ej = self.connection_jacobian_with(ci, t, y, inp, lin.get(ci));
            let nst = c.element.n_states();
            let o = 2 * n + c.state_offset;
            let fill = |grad: &mut Vec<(usize, f64)>, kin: &[f64; 4], st: &[f64; 2]| {
                grad.clear();
                for (j, cj) in c.upper.terms() {
                    grad.push((j, kin[0] * cj));
                    grad.push((n + j, kin[1] * cj));
                }
                if let End::Body(r) = &c.lower {
                    for (j, cj) in r.terms() {
                        grad.push((j, kin[2] * cj));
                        grad.push((n + j, kin[3] * cj));
                    }
                }
                for (k, &v) in st.iter().enumerate().take(nst) {
                    grad.push((o + k, v));
                }
            };
            // Force rows: acc_i += c_i*F/m_i at U, -= at L.
            fill(&mut grad, &ej.force_kin, &ej.force_states);
            for (i, ci_) in c.upper.terms() {
                for &(j, g) in &grad {
                    jac[n + i][j] += ci_ * g * self.inv_mass[i];
                }
            }
            if let End::Body(r) = &c.lower {
                for (i, ci_) in r.terms() {
                    for &(j, g) in &grad {
                        jac[n + i][j] -= ci_ * g * self.inv_mass[i];
                    }
                }
            }
            // Internal-state rows.
            for s in 0..nst {
                fill(&mut grad, &ej.rates_kin[s], &ej.rates_states[s]);
                for &(j, g) in &grad {
                    jac[o + s][j] += g;
                }
            }
            // A valve's column: dF/dc on the force rows.
            if let Some(i) = c.control {
                let ctl = &self.controllers[i];
                let dfdc = ctl.parameter.force_derivative(&self.connection_kinematics(ci, t, y, inp));
                let col = 2 * n + ctl.state;
                for (i, ci_) in c.upper.terms() {
                    jac[n + i][col] += ci_ * dfdc * self.inv_mass[i];
                }
                if let End::Body(r) = &c.lower {
                    for (i, ci_) in r.terms() {
                        jac[n + i][col] -= ci_ * dfdc * self.inv_mass[i];
                    }
                }
            }
        }
        // Valve rows: d(c')/dc = -1/tau; the command's dependence on the
        // sensors is left out (piecewise constant for the on-off laws).
        for ctl in &self.controllers {
            let row = 2 * n + ctl.state;
            jac[row][row] -= 1.0 / ctl.tau_s;
            self.delay_rows(ctl, &mut jac);
        }
        jac
    }

    /// The rows of a valve's delay states in `jac`: `x_i' = (2/T)(u_i - x_i)`
    /// with `u_i` the true signal (a velocity row, or for a_b the DOF
    /// acceleration rows, complete by now).
    fn delay_rows(&self, ctl: &Controller, jac: &mut [Vec<f64>]) {
        let Some(o) = ctl.sensing.delay_state else { return };
        let n = self.n_dof();
        let a = 2.0 / ctl.sensing.delay_s;
        let rows = 2 * n + o..2 * n + o + 4;
        for r in rows.clone() {
            jac[r][r] -= a;
        }
        let velocity = |jac: &mut [Vec<f64>], r: usize, e: &End, sign: f64| {
            if let End::Body(row) = e {
                for (j, cj) in row.terms() {
                    jac[r][n + j] += sign * a * cj;
                }
            }
        };
        let rel = &self.connections[ctl.relative];
        velocity(jac, rows.start, &ctl.body, 1.0);
        velocity(jac, rows.start + 2, &ctl.base, 1.0);
        velocity(jac, rows.start + 3, &End::Body(rel.upper), 1.0);
        velocity(jac, rows.start + 3, &rel.lower, -1.0);
        if let (End::Body(row), true) = (&ctl.body, ctl.law.needs_acceleration()) {
            let r = rows.start + crate::control::sensing::ACCELERATION;
            for (i, ci) in row.terms() {
                let acc_row = jac[n + i].clone();
                for (dst, g) in jac[r].iter_mut().zip(acc_row) {
                    *dst += a * ci * g;
                }
            }
        }
    }

    /// Element forces (N or N m) of every connection at state `y`.
    pub fn connection_forces(&self, t: f64, y: &[f64], inp: &Inputs) -> Vec<f64> {
        let n = self.n_dof();
        let (q, qd, ev) = (&y[..n], &y[n..2 * n], &y[2 * n..]);
        let mut scratch = vec![0.0; self.n_internal().max(1)];
        self.connections
            .iter()
            .map(|c| {
                let k = self.kinematics(c, q, qd, t, inp);
                let ns = c.element.n_states();
                let o = c.state_offset;
                match c.control {
                    None => c.element.force(&k, &ev[o..o + ns], &mut scratch[..ns]),
                    Some(i) => {
                        let ctl = &self.controllers[i];
                        ctl.parameter.force(&c.element, &k, &ev[o..o + ns], &mut scratch[..ns], ev[ctl.state])
                    }
                }
            })
            .collect()
    }

    /// A starting state for the equilibrium iteration: q = 0, velocities 0,
    /// internal states from each element's guess.
    pub fn initial_guess(&self, inp: &Inputs) -> Vec<f64> {
        let n = self.n_dof();
        let mut y = vec![0.0; self.n_state()];
        let q = vec![0.0; n];
        for c in &self.connections {
            let (wl, _) = self.lower_kinematics(&c.lower, &q, &q, 0.0, inp);
            let k = Kinematics { w_upper: 0.0, w_upper_dot: 0.0, w_lower: wl, w_lower_dot: 0.0 };
            let ns = c.element.n_states();
            let o = 2 * n + c.state_offset;
            c.element.initial_states(&k, &mut y[o..o + ns]);
        }
        for ctl in &self.controllers {
            y[2 * n + ctl.state] = ctl.c_min;
        }
        y
    }

    /// Total mechanical energy of a passive model: kinetic + gravitational +
    /// elastic energy of the linear springs (J). Only meaningful for models
    /// whose elements are all Kelvin-Voigt (it ignores the others).
    pub fn linear_energy(&self, y: &[f64]) -> f64 {
        let n = self.n_dof();
        let (q, qd) = (&y[..n], &y[n..2 * n]);
        let mut e = 0.0;
        for i in 0..n {
            e += 0.5 * self.mass[i] * qd[i] * qd[i] - self.gravity_q[i] * q[i];
        }
        for c in &self.connections {
            let wl = match c.lower {
                End::Body(r) => r.dot(q),
                End::Terrain { .. } => 0.0,
            };
            let d = wl - c.upper.dot(q);
            let k = c.element.linear_spring_stiffness().unwrap_or(0.0);
            e += 0.5 * k * d * d;
        }
        e
    }
}

/// The valves of the vehicle's controllers in force (`v.controllers`), each
/// a state appended to `state_names` and marked on its connection; the
/// error names the controller's key where a connection (of this mount)
/// lacks the parameter.
fn compile_controllers(
    v: &VehicleFile,
    mount: Option<&str>,
    connections: &mut [Connection],
    state_names: &mut Vec<(String, &'static str)>,
    end_row: &dyn Fn(&EndDef) -> End,
    path: &Path,
) -> Result<Vec<Controller>, VehicleError> {
    use crate::control::ControlledParameter;
    let index: HashMap<String, usize> =
        connections.iter().enumerate().map(|(i, c)| (c.name.clone(), i)).collect();
    let mut out = Vec::new();
    let mut bits = 0u32;
    for (i, def) in v.controllers.iter().enumerate() {
        let list = match &v.active_control {
            Some(k) => format!("controls.variants.{k}.controllers"),
            None => "controller".into(),
        };
        let field = |k: &str| format!("{list}[{i}] `{}`.{k}", def.name);
        let bad = |k: &str, reason: String| VehicleError::Invalid {
            path: path.to_path_buf(),
            field: field(k),
            reason,
        };
        let (c_min, c_max) = def.limits().map_err(|(k, r)| bad(&k, r))?;
        let parameter = ControlledParameter::from_key(&def.parameter).expect("checked by limits");
        let point = |p: &crate::control::PointDef| {
            end_row(&EndDef {
                body: Some(p.body.clone()),
                x_m: Some(p.x_m),
                y_m: Some(p.y_m),
                ..Default::default()
            })
        };
        for name in &def.connections {
            let ci = index[name.as_str()];
            let conn = &connections[ci];
            let passive = parameter.value_in(&conn.element).ok_or_else(|| {
                bad(
                    "parameter",
                    format!(
                        "connection `{name}` has a `{}` element{}, which has no `{}` (a `{}` element's parameter)",
                        conn.element.kind_name(),
                        match (mount, &v.mounts) {
                            (Some(m), _) => format!(" on mount `{m}`"),
                            (None, Some(m)) => format!(" on mount `{}`", m.default),
                            (None, None) => String::new(),
                        },
                        def.parameter,
                        parameter.element_kind()
                    ),
                )
            })?;
            let relative = match &def.sensors.relative {
                Some(r) => index[r.as_str()],
                None => ci,
            };
            let ctl = Controller {
                name: format!("{}/{name}", def.name),
                controller: def.name.clone(),
                connection: ci,
                parameter,
                law: def.law,
                c_min,
                c_max,
                passive,
                tau_s: def.valve_time_constant_s,
                body: def.sensors.body.as_ref().map_or(End::Body(conn.upper), point),
                base: def.sensors.base.as_ref().map_or(conn.lower, point),
                relative,
                state: state_names.len(),
                first_bit: 32 + bits % 30,
                external: None,
                sensing: Sensing {
                    delay_s: def.sensors.delay_s,
                    delay_state: (def.sensors.delay_s > 0.0).then_some(state_names.len() + 1),
                    noise_rms_m_per_s: def.sensors.noise_rms_m_per_s,
                    noise_rms_m_per_s2: def.sensors.noise_rms_m_per_s2,
                    noise_seed: def.sensors.noise_seed,
                    noise_hold_s: def.sensors.noise_hold_s,
                    valve: out.len(),
                },
            };
            bits += ctl.law.switch_bits();
            state_names.push((format!("{name}.{}", def.parameter), parameter.unit()));
            if ctl.sensing.delay_state.is_some() {
                for (sig, unit) in crate::control::sensing::SIGNALS.iter().zip(crate::control::sensing::UNITS)
                {
                    state_names.push((format!("{name}.{}.delayed_{sig}", def.parameter), unit));
                }
            }
            connections[ci].control = Some(out.len());
            out.push(ctl);
        }
    }
    Ok(out)
}
