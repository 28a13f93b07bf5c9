//! The nonlinear remainder `N = f - J y` of [`super::split`], evaluated
//! element by element.
//!
//! Each connection's contribution to `f` (its force on the body rows,
//! divided by the masses, and its internal-state rates) equals its value
//! at the reference state `y_0` plus its linearisation there (the same
//! [`ElementJacobian`] that `J` is assembled from) plus a remainder. Summed
//! over the connections, the linear parts are exactly `J (y - y_0)`, so
//! ```text
//! N(t, y) = f(t, y) - J y = C_0 + sum_c R_c(t, y),    C_0 = f(0, y_0) - J y_0,
//! R_c(t, y) = contribution_c(t, y) - contribution_c(0, y_0) - J_c (y - y_0).
//! ```
//! A connection whose law is linear with constant coefficients (Kelvin-Voigt,
//! torsional Kelvin-Voigt, a bilateral elastoplastic soil) between two bodies
//! has `R_c = 0` and is skipped; one with a terrain end keeps the terrain
//! input in its remainder (a terrain elevation is an input, not a state, so
//! `J` leaves it out). So a step evaluates only the nonlinear and the
//! terrain-driven connections and needs no product with `J`. The unilateral
//! contacts are all nonlinear, so the contact signature of
//! [`crate::Assembly::rhs_with_contacts`] is formed here too, with the same
//! bits.

use crate::assembly::{Assembly, End, Inputs, Row};
use crate::elements::{ElementJacobian, Kinematics, Linearisations};

/// The terrain input (elevation m, rate m/s) under each of
/// [`Residual::ground_connections`] at one time.
pub(crate) type GroundValues<'a> = &'a [(f64, f64)];

/// One connection's reference values and linearisation.
struct Term {
    /// Connection index in [`Assembly::connections`].
    ci: usize,
    /// `(w_U, w_U', w_L, w_L')` at the reference.
    kin0: [f64; 4],
    /// Internal states at the reference.
    e0: [f64; 2],
    /// Force and internal-state rates at the reference.
    f0: f64,
    rates0: [f64; 2],
    /// Partials (the lower-end ones zeroed for a terrain end, as in `J`).
    jac: ElementJacobian,
    /// The ends' rows divided by the masses: a force's rates are `+f` on
    /// the upper row, `-f` on a lower body's.
    to_rates: (Row, Option<Row>),
    /// For a ground end: its index in [`Residual::ground_connections`]
    /// (the terrain input there is looked up once per time by the caller).
    ground: Option<usize>,
}

/// `N = f - J y` of one linear part, element by element (module docs).
pub(crate) struct Residual {
    terms: Vec<Term>,
    /// The connections of the terms with a ground end, in term order.
    ground_connections: Vec<usize>,
    /// `C_0`, rows `n..n_state`.
    c0: Vec<f64>,
}

/// Whether connection `c`'s remainder is identically zero.
fn is_linear_between_bodies(asm: &Assembly, ci: usize) -> bool {
    let c = &asm.connections[ci];
    c.element.is_linear() && matches!(c.lower, End::Body(_))
}

impl Residual {
    /// The remainder about `y0` (a static equilibrium on `inputs` at t = 0,
    /// loads off) for the linearisations `lins` that `J` was assembled with;
    /// `minus_j_y0` is `-J y0`, rows `n..n_state`.
    pub(crate) fn new(
        asm: &Assembly,
        inputs: &Inputs,
        y0: &[f64],
        lins: &Linearisations,
        minus_j_y0: &[f64],
    ) -> Self {
        let n = asm.n_dof();
        let ns = asm.n_state();
        let mut f = vec![0.0; ns];
        asm.rhs(0.0, y0, &mut f, inputs);
        let c0 = f[n..].iter().zip(minus_j_y0).map(|(a, b)| a + b).collect();
        let mut terms = Vec::new();
        let mut ground_connections = Vec::new();
        for (ci, c) in asm.connections.iter().enumerate() {
            if is_linear_between_bodies(asm, ci) {
                continue;
            }
            let k = asm.connection_kinematics(ci, 0.0, y0, inputs);
            let o = 2 * n + c.state_offset;
            let nst = c.element.n_states();
            let mut e0 = [0.0; 2];
            e0[..nst].copy_from_slice(&y0[o..o + nst]);
            let mut rates0 = [0.0; 2];
            let f0 = c.element.force(&k, &e0[..nst], &mut rates0[..nst]);
            let mut jac = asm.connection_jacobian_with(ci, 0.0, y0, inputs, lins.get(ci));
            if matches!(c.lower, End::Terrain { .. }) {
                jac.force_kin[2] = 0.0;
                jac.force_kin[3] = 0.0;
                for r in &mut jac.rates_kin {
                    r[2] = 0.0;
                    r[3] = 0.0;
                }
            }
            let inv_mass = asm.inverse_mass();
            let lower = match &c.lower {
                End::Body(r) => Some(r.scaled(inv_mass)),
                End::Terrain { .. } => None,
            };
            let ground = lower.is_none().then(|| {
                ground_connections.push(ci);
                ground_connections.len() - 1
            });
            terms.push(Term {
                ground,
                to_rates: (c.upper.scaled(inv_mass), lower),
                ci,
                kin0: [k.w_upper, k.w_upper_dot, k.w_lower, k.w_lower_dot],
                e0,
                f0,
                rates0,
                jac,
            });
        }
        Self { terms, ground_connections, c0 }
    }

    /// The connections whose ground input [`Residual::eval`] takes, in the
    /// order of its `ground` argument.
    pub(crate) fn ground_connections(&self) -> &[usize] {
        &self.ground_connections
    }

    /// Writes the second difference in time at a fixed state,
    /// `D = N(t, y) - 2 N(t + h/2, y) + N(t + h, y)`, rows `n..n_state`,
    /// into `out` and returns whether any of it was computed (false: `out`
    /// is exactly zero). At a fixed state only the terms with a ground end
    /// depend on time, so the others (and `C_0`, and the linear parts,
    /// which leave the terrain input out) cancel exactly and are not
    /// evaluated; of the ground terms, one whose law is linear
    /// ([`crate::elements::Element::is_linear`]) on a terrain input linear
    /// over the step (the same [`Assembly::ground_piece`] at `t` and
    /// `t + h`) cancels exactly too. Equal to the difference of three
    /// [`Residual::eval`]s up to rounding. `later` is the terrain input
    /// under [`Residual::ground_connections`] at `t + h/2` and at `t + h`
    /// (as for [`Residual::eval`]). Does not allocate.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn time_second_difference(
        &self,
        asm: &Assembly,
        t: f64,
        h: f64,
        y: &[f64],
        inputs: &Inputs,
        later: (GroundValues, GroundValues),
        out: &mut [f64],
    ) -> bool {
        let n = asm.n_dof();
        let (q, rest) = y.split_at(n);
        let (qd, ev) = rest.split_at(n);
        out.iter_mut().for_each(|v| *v = 0.0);
        let (acc, dev) = out.split_at_mut(n);
        let mut any = false;
        for term in &self.terms {
            let Some(g) = term.ground else { continue };
            let c = &asm.connections[term.ci];
            if c.element.is_linear()
                && asm.ground_piece(term.ci, t, inputs) == asm.ground_piece(term.ci, t + h, inputs)
            {
                continue;
            }
            any = true;
            let nst = c.element.n_states();
            let o = c.state_offset;
            let e = &ev[o..o + nst];
            let (mut df, mut drates) = (0.0, [0.0; 2]);
            let now = asm.ground_input(term.ci, t, inputs).expect("a ground end");
            for (w, ground) in [(1.0, now), (-2.0, later.0[g]), (1.0, later.1[g])] {
                let k = Assembly::kinematics_with_lower(c, q, qd, ground);
                let mut rates = [0.0; 2];
                df += w * c.element.force(&k, e, &mut rates[..nst]);
                for (d, r) in drates.iter_mut().zip(&rates[..nst]) {
                    *d += w * r;
                }
            }
            term.to_rates.0.scatter(df, acc);
            for (s, d) in drates[..nst].iter().enumerate() {
                dev[o + s] += d;
            }
        }
        any
    }

    /// Writes `N(t, y)`, rows `n..n_state`, into `out` and returns the
    /// contact signature; `ground[g]` is the terrain elevation and its rate
    /// under [`Residual::ground_connections`]`[g]` at `t`
    /// ([`Assembly::ground_input`]). Does not allocate.
    pub(crate) fn eval(
        &self,
        asm: &Assembly,
        t: f64,
        y: &[f64],
        inputs: &Inputs,
        ground: &[(f64, f64)],
        out: &mut [f64],
    ) -> u64 {
        let n = asm.n_dof();
        let (q, rest) = y.split_at(n);
        let (qd, ev) = rest.split_at(n);
        out.copy_from_slice(&self.c0);
        let (acc, dev) = out.split_at_mut(n);
        let mut signature = 0u64;
        for term in &self.terms {
            let c = &asm.connections[term.ci];
            let k: Kinematics = match term.ground {
                Some(g) => Assembly::kinematics_with_lower(c, q, qd, ground[g]),
                None => asm.kinematics(c, q, qd, t, inputs),
            };
            let nst = c.element.n_states();
            let o = c.state_offset;
            let e = &ev[o..o + nst];
            let mut rates = [0.0; 2];
            let f = c.element.force(&k, e, &mut rates[..nst]);
            if let Some(bit) = c.contact_bit {
                signature ^= u64::from(f > 0.0) << bit;
            }
            let dk = [
                k.w_upper - term.kin0[0],
                k.w_upper_dot - term.kin0[1],
                k.w_lower - term.kin0[2],
                k.w_lower_dot - term.kin0[3],
            ];
            let de = [e.first().map_or(0.0, |v| v - term.e0[0]), e.get(1).map_or(0.0, |v| v - term.e0[1])];
            let lin = |kin: &[f64; 4], st: &[f64; 2]| {
                kin[0] * dk[0]
                    + kin[1] * dk[1]
                    + kin[2] * dk[2]
                    + kin[3] * dk[3]
                    + st[0] * de[0]
                    + st[1] * de[1]
            };
            let rf = f - term.f0 - lin(&term.jac.force_kin, &term.jac.force_states);
            term.to_rates.0.scatter(rf, acc);
            if let Some(lower) = &term.to_rates.1 {
                lower.scatter(-rf, acc);
            }
            for s in 0..nst {
                dev[o + s] +=
                    rates[s] - term.rates0[s] - lin(&term.jac.rates_kin[s], &term.jac.rates_states[s]);
            }
        }
        signature
    }
}
