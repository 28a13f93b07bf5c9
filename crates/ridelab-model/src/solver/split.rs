//! An [`Assembly`] in semilinear form for [`super::exprk`].
//!
//! State `z = [y, c_1, s_1, ..., c_L, s_L]`: the model state `y` (see
//! [`crate::assembly`]) followed by `c_l = cos(omega_l t + phase_l)`,
//! `s_l = sin(omega_l t + phase_l)` of each rotating eccentric `l`. The
//! linear part is
//! ```text
//! A = [ J   B ]     J = df/dy at the static equilibrium (analytic, loads off)
//!     [ 0   R ]     R = blocks [[0, -omega_l], [omega_l, 0]]
//! ```
//! with `B` putting `amplitude_l * s_l` on the eccentric's body row (divided
//! by the masses), so that the harmonic forcing is part of the exactly
//! integrated linear flow, not an approximation. The remainder is
//! `N(t, z) = [f_0(t, y) - J y, 0]`, `f_0` the right-hand side with the
//! loads off: the terrain input and the nonlinearity (tyre contact law,
//! hydraulic mounts, lift-off) about the equilibrium.
//!
//! Branches: with `k` unilateral contacts ([`crate::elements::Element::is_unilateral_contact`]),
//! `k <= MAX_BRANCH_CONTACTS`, there is one linear part per set of closed
//! contacts (`2^k` branches; branch bit `i` set = contact `i` closed, as in
//! the contact signature of [`Assembly::rhs_with_contacts`]): `J_b` takes
//! the tangent of a closed contact and the lifted-off tangent (no contact
//! stiffness) of an open one. A step then uses the `A` of the contacts'
//! state at its start, so that `N` stays small while a tyre is in the air
//! (with the closed-contact `A` alone, `N` would carry the tyre node's lost
//! soil stiffness, a stiff term, and limit the step). With more contacts
//! there is one branch (all at their equilibrium tangent).
//!
//! Dampers to the ground: a Kelvin-Voigt element whose lower end is the
//! terrain adds `c r'(t)` to its body's force, and `r'` (elevation slope
//! times speed) jumps at every profile sample, which would cost the
//! fourth-order scheme its order. Such models are integrated in the
//! velocity variable `v^ = q' - G(t)`, `G = M^-1 sum_c row_c c_c r_c(t)`:
//! then `q' = v^ + G(t)` and `v^' = q'' - G'(t)` hold the terrain only
//! through the continuous `r_c`. The state in `z` is `[q, v^, e, loads]`;
//! [`SplitAssembly::model_state_into`] gives back `y = [q, q', e]`. `A_b`
//! is unchanged (the substitution is a shift by an input), and `N` is then
//! non-zero in the position rows too (`N_q = G(t)`).
use super::dense::Dense;
use super::exprk::SemilinearSystem;
use super::residual::{GroundValues, Residual};
use crate::assembly::{Assembly, End, Inputs};
use crate::elements::{Linearisation, Linearisations};
use faer::Mat;

/// Most unilateral contacts given one linear part per contact set (`2^4 = 16` branches).
pub const MAX_BRANCH_CONTACTS: usize = 4;

/// The semilinear form of an assembly on given inputs.
pub struct SplitAssembly<'a> {
    asm: &'a Assembly,
    /// The inputs with the loads off (the loads are in the linear part).
    inputs: Inputs<'a>,
    /// `A_b` per branch.
    a: Vec<Mat<f64>>,
    /// `-J_b` (model-state block) per branch.
    minus_j: Vec<Dense>,
    /// `N_b` element by element, per branch ([`super::residual`]).
    residuals: Vec<Residual>,
    /// (omega rad/s, phase rad) of each load (when loads are on).
    loads: Vec<(f64, f64)>,
    /// Mask of the signature bits that select the branch.
    branch_mask: u64,
    /// Dampers to the ground: (connection index, DOF terms `inv_mass_j * row_j * c`).
    ground_dampers: Vec<(usize, Vec<(usize, f64)>)>,
    /// Work array for the model state `y` (with `q'`) while `N` is evaluated.
    scratch: std::cell::RefCell<Vec<f64>>,
    /// The terrain under the residual's ground ends at the last two times.
    ground: std::cell::RefCell<GroundMemo>,
}

/// The terrain input (elevation m, rate m/s) under a list of ground ends
/// at the two times last asked for: a step evaluates `N` at only two new
/// times (`t + h/2` for two stages, `t + h` for the last stage and the end
/// point), so this halves the profile look-ups. The values are those of
/// [`Assembly::ground_input`], bit for bit.
struct GroundMemo {
    /// Connection indices of the ground ends.
    connections: Vec<usize>,
    /// (time's bits, values) per slot; NaN bits match no time.
    slots: [(u64, Vec<(f64, f64)>); 2],
    /// The slot to fill next.
    next: usize,
}

impl GroundMemo {
    fn new(connections: &[usize]) -> Self {
        let empty = || (f64::NAN.to_bits(), vec![(0.0, 0.0); connections.len()]);
        Self { connections: connections.to_vec(), slots: [empty(), empty()], next: 0 }
    }

    /// The values at `t`, looked up now unless held.
    fn at(&mut self, asm: &Assembly, t: f64, inputs: &Inputs) -> &[(f64, f64)] {
        let k = self.slot(asm, t, inputs);
        &self.slots[k].1
    }

    /// The slot holding the values at `t`, filled now unless it is held.
    fn slot(&mut self, asm: &Assembly, t: f64, inputs: &Inputs) -> usize {
        let bits = t.to_bits();
        match self.slots.iter().position(|s| s.0 == bits) {
            Some(k) => k,
            None => {
                let k = self.next;
                self.next = 1 - k;
                let (key, values) = &mut self.slots[k];
                *key = bits;
                for (v, &ci) in values.iter_mut().zip(&self.connections) {
                    *v = asm.ground_input(ci, t, inputs).expect("a ground end");
                }
                k
            }
        }
    }

    /// The values at `ta` and at `tb`, each looked up now unless held
    /// (the second without evicting the first).
    fn pair(
        &mut self,
        asm: &Assembly,
        ta: f64,
        tb: f64,
        inputs: &Inputs,
    ) -> (GroundValues<'_>, GroundValues<'_>) {
        let ka = self.slot(asm, ta, inputs);
        self.next = 1 - ka;
        let kb = self.slot(asm, tb, inputs);
        (&self.slots[ka].1, &self.slots[kb].1)
    }
}

impl<'a> SplitAssembly<'a> {
    /// Linearises `asm` about `y_eq` (the static equilibrium) on `inputs`,
    /// one linear part per set of closed unilateral contacts (see the module docs).
    pub fn new(asm: &'a Assembly, inputs: &Inputs<'a>, y_eq: &[f64]) -> Self {
        let off = Inputs { loads_on: false, ..*inputs };
        let contacts: Vec<usize> =
            (0..asm.connections.len()).filter(|&ci| asm.connections[ci].contact_bit.is_some()).collect();
        let k = if contacts.len() <= MAX_BRANCH_CONTACTS { contacts.len() } else { 0 };
        let loads: Vec<(f64, f64)> = if inputs.loads_on {
            asm.loads
                .iter()
                .map(|l| (2.0 * std::f64::consts::PI * l.eccentric.frequency_hz, l.eccentric.phase_rad))
                .collect()
        } else {
            Vec::new()
        };
        let (mut a, mut minus_j, mut residuals) = (Vec::new(), Vec::new(), Vec::new());
        for b in 0..1usize << k {
            let mut lins = vec![Linearisation::Tangent; asm.connections.len()];
            for (i, &ci) in contacts.iter().enumerate().take(k) {
                if b & (1 << i) == 0 {
                    lins[ci] =
                        Linearisation::Gaussian { velocity_rms_m_per_s: 0.0, contact_probability: 0.0 };
                }
            }
            let lins = Linearisations::PerConnection(lins);
            let jac = asm.jacobian_with(0.0, y_eq, &off, &lins);
            let (ab, mj) = Self::linear_parts(asm, &jac, &loads);
            let mut minus_j_y0 = vec![0.0; asm.n_state() - asm.n_dof()];
            mj.mul_add(y_eq, &mut minus_j_y0);
            residuals.push(Residual::new(asm, &off, y_eq, &lins, &minus_j_y0));
            a.push(ab);
            minus_j.push(mj);
        }
        let inv_mass = asm.inverse_mass();
        let ground_dampers = (0..asm.connections.len())
            .filter_map(|ci| {
                let c = &asm.connections[ci];
                let damping = c.element.ground_damper_n_s_per_m().filter(|&d| d > 0.0)?;
                matches!(c.lower, End::Terrain { .. })
                    .then(|| (ci, c.upper.terms().map(|(j, cj)| (j, inv_mass[j] * cj * damping)).collect()))
            })
            .collect();
        let ground = GroundMemo::new(residuals[0].ground_connections());
        Self {
            ground: std::cell::RefCell::new(ground),
            asm,
            inputs: off,
            a,
            minus_j,
            residuals,
            loads,
            branch_mask: (1u64 << k) - 1,
            ground_dampers,
            scratch: std::cell::RefCell::new(vec![0.0; asm.n_state()]),
        }
    }

    /// Adds `sign * G(t)` (elevation) or `sign * G'(t)` (`rate = true`) to
    /// the DOF vector `v` (length `n_dof`).
    fn add_ground_shift(&self, t: f64, rate: bool, sign: f64, v: &mut [f64]) {
        for (ci, terms) in &self.ground_dampers {
            let Some((r, r_dot)) = self.asm.ground_input(*ci, t, &self.inputs) else { continue };
            let x = sign * if rate { r_dot } else { r };
            for &(j, g) in terms {
                v[j] += g * x;
            }
        }
    }

    /// The model state `y = [q, q', e]` (see [`crate::assembly`]) at time
    /// `t` of the integrator's state `z`.
    pub fn model_state_into(&self, t: f64, z: &[f64], y: &mut [f64]) {
        let (ns, n) = (self.asm.n_state(), self.asm.n_dof());
        y.copy_from_slice(&z[..ns]);
        self.add_ground_shift(t, false, 1.0, &mut y[n..2 * n]);
    }

    /// The model's `y' = f(t, y)` at time `t` from its state `y` (see
    /// [`SplitAssembly::model_state_into`]) and the integrator's `z'` on
    /// [`SemilinearSystem::derivative_rows`] (rows `n..ns`): `q'` from `y`,
    /// `q'' = v^' + G'(t)`, the internal-state rates as they are.
    pub fn model_derivative_into(&self, t: f64, y: &[f64], dz_rows: &[f64], dy: &mut [f64]) {
        let n = self.asm.n_dof();
        dy[..n].copy_from_slice(&y[n..2 * n]);
        dy[n..].copy_from_slice(dz_rows);
        self.add_ground_shift(t, true, 1.0, &mut dy[n..2 * n]);
    }

    /// `A` (with the load rotation blocks) and `-J`'s rows `n..ns` from `J`.
    fn linear_parts(asm: &Assembly, jac: &[Vec<f64>], loads: &[(f64, f64)]) -> (Mat<f64>, Dense) {
        let ns = asm.n_state();
        let n = asm.n_dof();
        let nz = ns + 2 * loads.len();
        let mut a = Mat::<f64>::zeros(nz, nz);
        for (i, row) in jac.iter().enumerate() {
            for (j, &v) in row.iter().enumerate() {
                a[(i, j)] = v;
            }
        }
        // Rows 0..n of f and of J y are both the velocities: N is exactly zero there.
        let minus_j = Dense::block(&Mat::from_fn(ns, ns, |i, j| -jac[i][j]), n..ns, 0..ns);
        let inv_mass = asm.inverse_mass();
        for (l, (load, &(omega, _))) in asm.loads.iter().zip(loads).enumerate() {
            let (ic, is) = (ns + 2 * l, ns + 2 * l + 1);
            a[(ic, is)] = -omega;
            a[(is, ic)] = omega;
            let amp = load.eccentric.amplitude_n();
            for (j, cj) in load.row.terms() {
                a[(n + j, is)] += cj * amp * inv_mass[j];
            }
        }
        (a, minus_j)
    }

    /// The augmented state at time `t0` for model state `y0`.
    pub fn initial_state(&self, t0: f64, y0: &[f64]) -> Vec<f64> {
        let mut z = y0.to_vec();
        let n = self.asm.n_dof();
        self.add_ground_shift(t0, false, -1.0, &mut z[n..2 * n]);
        for (l, &(omega, phase)) in self.loads.iter().enumerate() {
            let arg = omega * t0 + phase;
            let g = self.asm.loads[l].gate_value();
            // Without a gate (or at 1) the rotation state itself, bit for bit.
            if g == 1.0 {
                z.push(arg.cos());
                z.push(arg.sin());
            } else {
                z.push(g * arg.cos());
                z.push(g * arg.sin());
            }
        }
        z
    }

    /// The load rotation states of `z` at time `t` set from each load's
    /// gate: `g (cos, sin)(omega t + phase)`. The linear part is the same
    /// for any gate (the rotation block `R` and the coupling `B` to the
    /// body rows); the gate scales the rotating vector, so the force
    /// `amplitude * s_l` is `g` times the eccentric's from there on, and a
    /// gate of 0 holds the vector at 0 (the eccentric off).
    fn gate_rotation_states(&self, t: f64, z: &mut [f64]) {
        let ns = self.asm.n_state();
        for (l, &(omega, phase)) in self.loads.iter().enumerate() {
            let arg = omega * t + phase;
            let g = self.asm.loads[l].gate_value();
            z[ns + 2 * l] = g * arg.cos();
            z[ns + 2 * l + 1] = g * arg.sin();
        }
    }

    /// `N_b(t, z)` as `f(t, y) - A_b z` from the whole right-hand side and
    /// one dense product (the reference that `solver::residual`'s element
    /// by element form is tested against; models with dampers to the
    /// ground use this form). Returns the contact signature.
    pub fn nonlinear_dense(&self, branch: usize, t: f64, z: &[f64], out: &mut [f64]) -> u64 {
        let ns = self.asm.n_state();
        let (zy, _) = z.split_at(ns);
        let n = self.asm.n_dof();
        let (fy, rest) = out.split_at_mut(ns);
        rest.iter_mut().for_each(|v| *v = 0.0);
        let mut y = self.scratch.borrow_mut();
        self.model_state_into(t, z, &mut y);
        let contacts = self.asm.rhs_with_contacts(t, &y, fy, &self.inputs);
        self.add_ground_shift(t, true, -1.0, &mut fy[n..2 * n]);
        self.minus_j[branch].mul_add(zy, &mut fy[n..]);
        fy[..n].iter_mut().for_each(|v| *v = 0.0);
        self.add_ground_shift(t, false, 1.0, &mut fy[..n]);
        contacts
    }

    /// Length of the model state (the leading part of `z`).
    pub fn model_state_len(&self) -> usize {
        self.asm.n_state()
    }
}

impl SemilinearSystem for SplitAssembly<'_> {
    fn state_len(&self) -> usize {
        self.a[0].nrows()
    }

    fn branches(&self) -> usize {
        self.a.len()
    }

    fn branch_of(&self, signature: u64) -> usize {
        (signature & self.branch_mask) as usize
    }

    fn linear_part(&self, branch: usize) -> &Mat<f64> {
        &self.a[branch]
    }

    fn contact_bits(&self) -> u64 {
        self.asm.contact_bits()
    }

    fn nonlinear(&self, branch: usize, t: f64, z: &[f64], out: &mut [f64]) -> u64 {
        let ns = self.asm.n_state();
        let (zy, _) = z.split_at(ns);
        let n = self.asm.n_dof();
        let (fy, rest) = out.split_at_mut(ns);
        rest.iter_mut().for_each(|v| *v = 0.0);
        if self.ground_dampers.is_empty() && self.asm.controllers.is_empty() {
            fy[..n].iter_mut().for_each(|v| *v = 0.0);
            let mut memo = self.ground.borrow_mut();
            let ground = memo.at(self.asm, t, &self.inputs);
            return self.residuals[branch].eval(self.asm, t, zy, &self.inputs, ground, &mut fy[n..]);
        }
        // N = [G, q'' - G' - J_s z, e' - ...]: the rhs at y = [q, v^ + G, e]
        // (also for a controlled vehicle: its valves' commands and their
        // switching bits come from the whole right-hand side).
        self.nonlinear_dense(branch, t, z, out)
    }

    fn time_second_difference(
        &self,
        branch: usize,
        t: f64,
        h: f64,
        z: &[f64],
        n_t: &[f64],
        out: &mut [f64],
        scratch: &mut [Vec<f64>; 2],
    ) -> bool {
        if !self.ground_dampers.is_empty() || !self.asm.controllers.is_empty() {
            // N holds G(t) and G'(t) there (or a controlled vehicle's N is
            // the dense one): the whole N at three times.
            super::exprk::frozen_second_difference(self, branch, t, h, z, n_t, out, scratch);
            return true;
        }
        // Only the ground-driven terms of N depend on time at a fixed state
        // (the loads are in the linear part).
        let (ns, n) = (self.asm.n_state(), self.asm.n_dof());
        let (dy, rest) = out.split_at_mut(ns);
        rest.iter_mut().for_each(|v| *v = 0.0);
        dy[..n].iter_mut().for_each(|v| *v = 0.0);
        let mut memo = self.ground.borrow_mut();
        // The stages were at t + h/2 and t + h: both held.
        let later = memo.pair(self.asm, t + 0.5 * h, t + h, &self.inputs);
        self.residuals[branch].time_second_difference(
            self.asm,
            t,
            h,
            &z[..ns],
            &self.inputs,
            later,
            &mut dy[n..],
        )
    }
    fn derivative_rows(&self) -> std::ops::Range<usize> {
        self.asm.n_dof()..self.asm.n_state()
    }

    fn error_rows(&self) -> std::ops::Range<usize> {
        0..self.asm.n_state()
    }

    fn nonlinear_support(&self) -> std::ops::Range<usize> {
        let start = if self.ground_dampers.is_empty() { self.asm.n_dof() } else { 0 };
        start..self.asm.n_state()
    }

    fn inputs_changed(&self, t: f64, z: &mut [f64]) {
        self.gate_rotation_states(t, z);
    }

    fn state_name(&self, i: usize) -> String {
        let ns = self.asm.n_state();
        if i < ns {
            self.asm.state_name(i)
        } else {
            let l = (i - ns) / 2;
            let part = if (i - ns) % 2 == 0 { "cos" } else { "sin" };
            format!("{}.{part}", self.asm.loads[l].name)
        }
    }
}
