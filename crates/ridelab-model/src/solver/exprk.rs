//! Explicit exponential Runge-Kutta methods on a grid of steps, with
//! local error control, for semilinear systems `z' = A z + N(t, z)` with a constant matrix `A`.
//!
//! A stage reads `Z_i = e^{c_i h A} z_n + h sum_j a_ij(hA) N_j` and the step
//! `z_{n+1} = e^{hA} z_n + h sum_i b_i(hA) N_i`, `N_j = N(t_n + c_j h, Z_j)`;
//! the linear part is integrated exactly, so the stiff decay of `A` (here
//! the soil and tyre internal states) does not limit the step: only the
//! variation of `N` does. Schemes:
//!
//! - [`Scheme::Etdrk4`]: S. M. Cox, P. C. Matthews, "Exponential time
//!   differencing for stiff systems", J. Comput. Phys. 176 (2002) 430-455,
//!   ETDRK4 (4 stages, classical order 4).
//! - [`Scheme::HochbruckOstermann`]: M. Hochbruck, A. Ostermann, "Explicit
//!   exponential Runge-Kutta methods for semilinear parabolic problems",
//!   SIAM J. Numer. Anal. 43 (2005) 1069-1090, the 5-stage method of stiff
//!   order 4 (for `N` with bounded derivatives).
//! - [`Scheme::Etd2rk`]: same paper, ETD2RK (2 stages, order 2), a cross-check
//!   of the tableau machinery and of convergence orders.
//!
//! Measured (unit tests): order 4 (2 for ETD2RK) when `h*|A|` is small and
//! on the non-stiff components when it is large; a stiff component driven
//! by a forcing proportional to its own rate (`x' = -L (x - g(t))`, as the
//! soil state follows the drum) shows the stiff-limit error `~h^2/L`,
//! order 2 with a constant that shrinks with the stiffness, for both
//! fourth-order schemes.
//!
//! The phi-functions ([`super::phi`]) are computed once per step size and
//! branch, the weights `h*a_ij(hA)`, `h*b_i(hA)` are stored as dense
//! matrices, and a step costs the stages' `N` evaluations and a few dense
//! matrix-vector products. The step `h` is the sample interval times a
//! power of two or divided by an integer ([`step_grid`]). A sample at a
//! step's end is the step's end point; a sample inside a step (a step of
//! 2, 4, ... sample intervals) comes from the scheme's continuous
//! extension, its final weights with `h phi_k(hA)` replaced by
//! `s theta^(k-1) phi_k(sA)` at `s = theta h` (Hochbruck, Ostermann,
//! "Exponential integrators", Acta Numerica 19 (2010), section 2.3): three
//! more products and no evaluation of `N` per sample; exact for `N`
//! constant over the step, of local error `O(h^4)` for ETDRK4 (unit tests
//! `continuous_extension_*`).
//!
//! Piecewise-smooth systems (unilateral contacts): the system has one
//! linear part `A_b` per branch (set of closed contacts), and `N` returns a
//! switching signature with its value. A step uses the branch of its start
//! point and ends with `N` evaluated at its end (which is the next step's
//! first stage, so this costs nothing). If the signature of any stage or
//! of the end differs from the start's, a contact was made or lost within
//! the step: the step is discarded and taken as two half steps, each
//! treated the same way, down to `h/2^refine_levels` (counted as
//! `rejected` in [`SolverStats`]). Measured (unit test
//! `contact_switches_are_refined`, a piecewise-linear oscillator): the
//! error, all made at the switches, falls as the square of the finest
//! step (largest over the run: 7.7e-4, 8.6e-5, 1.3e-6, 1.1e-8 with 0, 2,
//! 4, 8 levels). Only the bits of [`SemilinearSystem::contact_bits`]
//! refine: a semi-active valve's switch (the other bits) is counted in
//! [`SolverStats::valve_switches`] and left to the error control.
//!
//! Local error control ([`ExpRkOptions::tolerance`], on by default): each
//! step's embedded estimate (`error_norm`: a state part from an FSAL
//! embedded solution, a time part from the forcing's second difference at
//! the frozen start state, which sees the terrain profile's kinks) is held
//! to the tolerance; a step above it is retaken as two half steps,
//! recursively, down to [`ExpRkOptions::error_levels`] halvings, and a
//! step with a wide margin lets the next one go back up a level
//! (`docs/accuracy.md`). Without a tolerance the steps are fixed (refined
//! at contact switches only). Divergence (a stiff `N`, i.e. a state far
//! from where `A` was taken) is caught by a bound on every state,
//! reported with the time and the state's name as [`RunError::Diverged`].
//!
//! The work vectors are allocated before the first step; a branch's
//! weights (its phi-functions and weight matrices) are computed at the
//! branch's first visit, since a run usually visits few of the `2^k`
//! contact sets (3 of 16 on the preset over 60 s; counted as
//! [`SolverStats::linear_parts`]), and those of a finer step level at
//! that level's first visit ([`SolverStats::weight_levels`]). Nothing is
//! allocated per step.

use super::dense::Dense;
use super::phi::PhiPair;
use super::{Breaks, NoBreaks, SolverStats, Tolerance, BREAK_TOLERANCE, DEFAULT_TOLERANCE};
use crate::error::RunError;
use faer::Mat;

/// A semilinear first-order system `z' = A_b z + N_b(t, z)`, with one
/// constant linear part `A_b` per branch `b` of a piecewise-smooth right-hand
/// side (for example each set of unilateral contacts closed; a smooth
/// system has one branch). Every branch describes the same `f = A_b z +
/// N_b`; a step uses the branch of its start point, so that `N_b` stays
/// small where `f` is piecewise linear.
pub trait SemilinearSystem {
    /// Length of the state vector.
    fn state_len(&self) -> usize;
    /// Number of branches (linear parts), at least 1. Default 1.
    fn branches(&self) -> usize {
        1
    }
    /// The branch to use at a point of switching signature `signature`
    /// (the value [`SemilinearSystem::nonlinear`] returned there), below
    /// [`SemilinearSystem::branches`]. Default 0.
    fn branch_of(&self, signature: u64) -> usize {
        let _ = signature;
        0
    }
    /// The constant linear part `A_b` of branch `b` (`state_len` x
    /// `state_len`), rate unit of state i per unit of state j.
    fn linear_part(&self, branch: usize) -> &Mat<f64>;
    /// Writes `N_b(t, z) = f(t, z) - A_b z` of branch `b` into `out` and
    /// returns the switching signature of `f` at `(t, z)`: a value that
    /// changes where `f` switches between smooth pieces (a unilateral
    /// contact made or lost; [`crate::Assembly::rhs_with_contacts`]),
    /// constant (0) for a smooth `f`. A step across which it changes is
    /// refined ([`ExpRkOptions::refine_levels`]). Must not allocate.
    fn nonlinear(&self, branch: usize, t: f64, z: &[f64], out: &mut [f64]) -> u64;
    /// The signature's bits whose change refines a step (unilateral
    /// contacts: a kink of `f` in the state, where `N_b` of the step's
    /// branch is not smooth), counted in [`SolverStats::contact_switches`];
    /// a change of another bit (a semi-active valve's switch, which the
    /// valve's lag turns into a kink of one state's rate only) is counted
    /// in [`SolverStats::valve_switches`] and left to the error control.
    /// Default: every bit.
    fn contact_bits(&self) -> u64 {
        u64::MAX
    }
    /// The components where `N` can be non-zero (a contiguous range; the
    /// rest must be written as exact zeros). Default: all.
    fn nonlinear_support(&self) -> std::ops::Range<usize> {
        0..self.state_len()
    }
    /// The rows of `z'` handed to the observer with a sample on a step's
    /// end (a contiguous range). Default: all.
    fn derivative_rows(&self) -> std::ops::Range<usize> {
        0..self.state_len()
    }
    /// The components the local error test weighs ([`ExpRkOptions::tolerance`];
    /// a contiguous range, the model's own state: not the exact load
    /// rotation states). Default: all.
    fn error_rows(&self) -> std::ops::Range<usize> {
        0..self.state_len()
    }
    /// A readable name for state `i` (for error messages).
    fn state_name(&self, i: usize) -> String {
        format!("z[{i}]")
    }
    /// An outside input changed at time `t` (a break where
    /// [`Breaks::reached`] returned true): the system sets the parts of
    /// the state `z` that the input determines (the exact load rotation
    /// states scaled by a load's gate: [`super::split`]); the integrator
    /// then evaluates `N` there again. Default: nothing.
    fn inputs_changed(&self, t: f64, z: &mut [f64]) {
        let _ = (t, z);
    }
    /// The forcing's second difference at the fixed state `z`,
    /// `D = N_b(t, z) - 2 N_b(t + h/2, z) + N_b(t + h, z)`, into `out`
    /// (`state_len` values, exact zeros outside
    /// [`SemilinearSystem::nonlinear_support`]), given `n_t = N_b(t, z)`;
    /// `scratch` is two work arrays of `state_len`. Returns false where `D`
    /// is exactly zero (`out` then holds zeros). The time part of the error
    /// estimate (see [`error_norm`]). Default: two more evaluations of `N`;
    /// a system that knows which parts of `N` depend on time may evaluate
    /// only those (the rest cancels exactly).
    #[allow(clippy::too_many_arguments)]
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
        frozen_second_difference(self, branch, t, h, z, n_t, out, scratch);
        true
    }
}

/// [`SemilinearSystem::time_second_difference`] by two more evaluations of
/// `N` at the fixed state.
#[allow(clippy::too_many_arguments)]
pub fn frozen_second_difference<S: SemilinearSystem + ?Sized>(
    sys: &S,
    branch: usize,
    t: f64,
    h: f64,
    z: &[f64],
    n_t: &[f64],
    out: &mut [f64],
    scratch: &mut [Vec<f64>; 2],
) {
    for (k, c) in [0.5, 1.0].into_iter().enumerate() {
        sys.nonlinear(branch, t + c * h, z, &mut scratch[k]);
    }
    let [half, end] = scratch;
    for (((d, a), mid), e) in out.iter_mut().zip(n_t).zip(half.iter()).zip(end.iter()) {
        *d = a - 2.0 * mid + e;
    }
}

/// The exponential Runge-Kutta scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Scheme {
    /// Cox-Matthews ETDRK4, order 4, 4 stages.
    #[default]
    Etdrk4,
    /// Hochbruck-Ostermann exponential RK, stiff order 4, 5 stages.
    HochbruckOstermann,
    /// Cox-Matthews ETD2RK, order 2, 2 stages.
    Etd2rk,
}

/// Options of the exponential integrator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExpRkOptions {
    /// Scheme.
    pub scheme: Scheme,
    /// Largest step, s: the step is the sample interval times the largest
    /// power of two, or divided by the smallest integer, that brings it to
    /// or below this ([`step_grid`]).
    pub max_step_s: f64,
    /// Halvings of a step across which the switching signature of `N`
    /// changes (a contact made or lost between two of the step's
    /// evaluations): such a step is discarded and taken as two steps of
    /// half the size, each refined again while the signature changes,
    /// down to `max_step_s / 2^refine_levels`, where it is accepted.
    /// 0: no refinement. Default [`DEFAULT_REFINE_LEVELS`].
    pub refine_levels: u32,
    /// Local error control ([`Tolerance`]; the estimate is described at
    /// `error_norm`): a step whose error estimate exceeds the tolerance
    /// is retaken as two half steps, recursively, down to
    /// `max_step_s / 2^error_levels`, where it is accepted and counted in
    /// [`SolverStats::unmet_steps`]; a step whose estimate says that twice
    /// its size would pass lets the next step, where it starts on the
    /// coarser grid, go one level up again. `None`: steps are refined at
    /// contact switches only (fixed steps otherwise, for convergence
    /// studies). Default [`DEFAULT_TOLERANCE`].
    pub tolerance: Option<Tolerance>,
    /// Most halvings of a step by the error control (default
    /// [`DEFAULT_ERROR_LEVELS`]: 1/256 s down to 1/1048576 s).
    pub error_levels: u32,
    /// Step budget (default 100 million).
    pub max_steps: u64,
    /// Any |z_i| above this is divergence (default 1e9).
    pub blow_up_bound: f64,
}

impl Default for ExpRkOptions {
    fn default() -> Self {
        Self {
            scheme: Scheme::Etdrk4,
            max_step_s: super::DEFAULT_EXPONENTIAL_STEP_S,
            refine_levels: DEFAULT_REFINE_LEVELS,
            tolerance: Some(DEFAULT_TOLERANCE),
            error_levels: DEFAULT_ERROR_LEVELS,
            max_steps: 100_000_000,
            blow_up_bound: 1e9,
        }
    }
}

/// Default [`ExpRkOptions::refine_levels`]: at most 2 halvings (a step of
/// 1/256 s refined to 1/1024 s where a contact switches), from the
/// work-precision study in `docs/performance.md` (3 or 4 levels changed the
/// preset's weighted r.m.s. error by less than 1e-6 relative).
pub const DEFAULT_REFINE_LEVELS: u32 = 2;

/// Default [`ExpRkOptions::error_levels`]: 12 halvings. On the preset with
/// lift-off (`docs/accuracy.md`) the contact steps need
/// 10-12 levels at tight tolerances; a level's weights are computed at its
/// first use by a branch.
pub const DEFAULT_ERROR_LEVELS: u32 = 12;

/// `sum_j w_j N_j`, then one matrix applied to it.
struct Term {
    matrix: usize,
    weights: Vec<(usize, f64)>,
}

/// A stage (or the final combination, `c = 1`).
struct Stage {
    c: f64,
    /// `e^{c h A}`: 0 for c = 1/2, 1 for c = 1.
    exp_level: usize,
    terms: Vec<Term>,
}

/// A scheme's weights at one step size.
struct Tableau {
    /// `[e^{hA/2}; e^{hA}]` stacked (both multiply `z_n`: one pass over it).
    exps: Dense,
    /// Weight matrices, only their columns in the support of `N`.
    mats: Vec<Dense>,
    support: std::ops::Range<usize>,
    stages: Vec<Stage>,
    final_: Stage,
    /// Whether the first stage is `e^{hA/2} z + (h/2) phi_1(hA/2) N_1`
    /// with `N_1` the only stage of the final weights' `phi_1` part: then
    /// that stage is the continuous extension's `phi_1` part at `h/2`
    /// ([`dense_output`] starts from it, one product fewer).
    half_stage_is_extension_head: bool,
    /// The embedded error estimate `h b_c(hA) (N_c - N_end)`: (the final
    /// weight matrix of the last stage at `c = 1`, that stage's index in
    /// the stage values). See [`ExpRkOptions::tolerance`].
    error_term: (usize, usize),
}

/// `sum a_i M_i`, column by column.
fn lin(terms: &[(f64, &Mat<f64>)]) -> Mat<f64> {
    let (r, c) = (terms[0].1.nrows(), terms[0].1.ncols());
    let mut out = Mat::<f64>::zeros(r, c);
    for j in 0..c {
        let col = out.col_as_slice_mut(j);
        for (a, m) in terms {
            for (o, v) in col.iter_mut().zip(m.col_as_slice(j)) {
                *o += a * v;
            }
        }
    }
    out
}

impl Tableau {
    /// The weights at step `h` from the phi-functions of `hA` (and `hA/2`).
    fn from_phi(p: &PhiPair, h: f64, scheme: Scheme, support: std::ops::Range<usize>) -> Self {
        let n = p.full[0].nrows();
        let [eh, p1h, p2h, p3h] = &p.half;
        let [ef, p1, p2, p3] = &p.full;
        let id = Mat::<f64>::identity(n, n);
        let t = |matrix: usize, w: &[(usize, f64)]| Term { matrix, weights: w.to_vec() };
        let (mut mats, stages) = match scheme {
            Scheme::Etdrk4 => {
                // P = (h/2) phi_1(hA/2); stages at c = 1/2, 1/2, 1:
                // Z2 = E/2 z + P N1, Z3 = E/2 z + P N2,
                // Z4 = E/2 Z2 + P (2 N3 - N1) = E z + (E/2 - I) P N1 + 2 P N3.
                let pm = lin(&[(0.5 * h, p1h)]);
                let e_minus_i = lin(&[(1.0, eh), (-1.0, &id)]);
                let a41 = super::phi::mat_mul(&e_minus_i, &pm);
                let stages = vec![
                    Stage { c: 0.5, exp_level: 0, terms: vec![t(0, &[(0, 1.0)])] },
                    Stage { c: 0.5, exp_level: 0, terms: vec![t(0, &[(1, 1.0)])] },
                    Stage { c: 1.0, exp_level: 1, terms: vec![t(1, &[(0, 1.0)]), t(0, &[(2, 2.0)])] },
                ];
                (vec![pm, a41], stages)
            }
            Scheme::HochbruckOstermann => {
                // phi_{j,i} = phi_j(c_i h A); c = (0, 1/2, 1/2, 1, 1/2).
                let a21 = lin(&[(0.5 * h, p1h)]);
                let a31 = lin(&[(0.5 * h, p1h), (-h, p2h)]);
                let a32 = lin(&[(h, p2h)]);
                let a41 = lin(&[(h, p1), (-2.0 * h, p2)]);
                let a42 = lin(&[(h, p2)]);
                // a52 = a53 = 1/2 phi_2,5 - phi_3,4 + 1/4 phi_2,4 - 1/2 phi_3,5
                let a52 = lin(&[(0.5 * h, p2h), (-h, p3), (0.25 * h, p2), (-0.5 * h, p3h)]);
                let a54 = lin(&[(0.25 * h, p2h), (-1.0, &a52)]);
                let a51 = lin(&[(0.5 * h, p1h), (-2.0, &a52), (-1.0, &a54)]);
                let stages = vec![
                    Stage { c: 0.5, exp_level: 0, terms: vec![t(0, &[(0, 1.0)])] },
                    Stage { c: 0.5, exp_level: 0, terms: vec![t(1, &[(0, 1.0)]), t(2, &[(1, 1.0)])] },
                    Stage {
                        c: 1.0,
                        exp_level: 1,
                        terms: vec![t(3, &[(0, 1.0)]), t(4, &[(1, 1.0), (2, 1.0)])],
                    },
                    Stage {
                        c: 0.5,
                        exp_level: 0,
                        terms: vec![t(5, &[(0, 1.0)]), t(6, &[(1, 1.0), (2, 1.0)]), t(7, &[(3, 1.0)])],
                    },
                ];
                (vec![a21, a31, a32, a41, a42, a51, a52, a54], stages)
            }
            Scheme::Etd2rk => {
                // Z2 = E z + h phi_1 N1; z+ = Z2 + h phi_2 (N2 - N1).
                let stages = vec![Stage { c: 1.0, exp_level: 1, terms: vec![t(0, &[(0, 1.0)])] }];
                (vec![lin(&[(h, p1)])], stages)
            }
        };
        // The final weights h b_i(hA) = sum_k c_ik h phi_k(hA) from the
        // scheme's coefficients (the ones of the continuous extension), one
        // matrix per distinct coefficient row, applied to the sum of its
        // stages' N (ETDRK4's b_2 = b_3).
        // (coefficient row, the stages that share it with weight 1).
        type Group = ([f64; 3], Vec<(usize, f64)>);
        let mut groups: Vec<Group> = Vec::new();
        for (i, c) in final_coefficients(scheme).into_iter().enumerate() {
            if c == [0.0; 3] {
                continue;
            }
            match groups.iter_mut().find(|g| g.0 == c) {
                Some(g) => g.1.push((i, 1.0)),
                None => groups.push((c, vec![(i, 1.0)])),
            }
        }
        let mut final_terms = Vec::with_capacity(groups.len());
        for (c, weights) in groups {
            let terms: Vec<(f64, &Mat<f64>)> =
                c.iter().zip([p1, p2, p3]).filter(|(ck, _)| **ck != 0.0).map(|(ck, p)| (ck * h, p)).collect();
            mats.push(lin(&terms));
            final_terms.push(Term { matrix: mats.len() - 1, weights });
        }
        // The embedded solution takes N at the step's end (computed anyway:
        // the next step's first stage) in place of the last stage at c = 1.
        let c1 = stages.iter().rposition(|st| st.c == 1.0).expect("every scheme has a stage at c = 1") + 1;
        let err_matrix = final_terms
            .iter()
            .find(|term| term.weights.iter().any(|&(j, _)| j == c1))
            .expect("the stage at c = 1 has a final weight")
            .matrix;
        let final_ = Stage { c: 1.0, exp_level: 1, terms: final_terms };
        let half_stage_is_extension_head = matches!(scheme, Scheme::Etdrk4 | Scheme::HochbruckOstermann);
        Self {
            exps: Dense::from_mat(&Mat::from_fn(
                2 * n,
                n,
                |i, j| if i < n { eh[(i, j)] } else { ef[(i - n, j)] },
            )),
            // Trailing rows that are exactly zero in the support's columns
            // (the load rotation rows, which N never drives) are left out.
            mats: mats.iter().map(|m| support_block(m, &support)).collect(),
            support,
            stages,
            final_,
            half_stage_is_extension_head,
            error_term: (err_matrix, c1),
        }
    }

    fn n_stages(&self) -> usize {
        self.stages.len() + 1
    }
}

/// The columns of `m` in the support of `N`, without the trailing rows that
/// are exactly zero there (the load rotation rows, which `N` never drives).
fn support_block(m: &Mat<f64>, support: &std::ops::Range<usize>) -> Dense {
    let used = (0..m.nrows()).rev().find(|&i| support.clone().any(|j| m[(i, j)] != 0.0)).map_or(0, |i| i + 1);
    Dense::block(m, 0..used, support.clone())
}

/// The scheme's final weights as `h b_i(hA) = sum_k c_ik h phi_k(hA)`,
/// `k = 1, 2, 3`: `c_i` per stage `i`, the one source of both the step's
/// final weights ([`Tableau::from_phi`]) and its continuous extension. The
/// continuous extension
/// (dense output) at `t + s`, `s = theta h` in the step, replaces
/// `h phi_k(hA)` by `h theta^k phi_k(theta h A) = s theta^(k-1) phi_k(sA)`
/// (M. Hochbruck, A. Ostermann, "Exponential integrators", Acta Numerica
/// 19 (2010) 209-286, section 2.3): exact for `N` constant over the step,
/// it equals the step at `theta = 1`.
fn final_coefficients(scheme: Scheme) -> Vec<[f64; 3]> {
    match scheme {
        Scheme::Etdrk4 => vec![[1.0, -3.0, 4.0], [0.0, 2.0, -4.0], [0.0, 2.0, -4.0], [0.0, -1.0, 4.0]],
        Scheme::HochbruckOstermann => {
            vec![[1.0, -3.0, 4.0], [0.0; 3], [0.0; 3], [0.0, -1.0, 4.0], [0.0, 4.0, -8.0]]
        }
        Scheme::Etd2rk => vec![[1.0, -1.0, 0.0], [0.0, 1.0, 0.0]],
    }
}

/// The continuous extension of a step at the offset `s` after its start
/// (a sample inside a step that spans several sample intervals):
/// `z(t + s) = e^{sA} z + sum_k s phi_k(sA) theta^(k-1) sum_i c_ik N_i`,
/// `theta = s / h` ([`final_coefficients`]).
struct DenseOut {
    /// The offset s, s.
    s: f64,
    /// `e^{sA}`.
    exp: Dense,
    /// `s phi_k(sA)`, k = 1, 2, 3, on the support of `N`.
    weights: [Dense; 3],
}

impl DenseOut {
    fn new(phi: &[Mat<f64>; 4], s: f64, support: &std::ops::Range<usize>) -> Self {
        let w = |k: usize| support_block(&lin(&[(s, &phi[k])]), support);
        Self { s, exp: Dense::from_mat(&phi[0]), weights: [w(1), w(2), w(3)] }
    }
}

/// Work arrays of the continuous extension.
struct DenseWork {
    z: Vec<f64>,
    v: Vec<f64>,
}

/// Writes the continuous extension at `d.s` of the step of length `h`
/// whose start state is `z`, stage values `nl` and `[e^{hA/2} z; e^{hA} z]`
/// `ez` into `dw.z`. `head`, at `d.s = h/2`: the extension's `phi_1`
/// part there, `e^{hA/2} z + (h/2) phi_1(hA/2) N_1` (the step's first
/// stage when [`Tableau::half_stage_is_extension_head`]), which saves its
/// product.
#[allow(clippy::too_many_arguments)]
fn dense_output(
    d: &DenseOut,
    coeffs: &[[f64; 3]],
    h: f64,
    z: &[f64],
    ez: &[f64],
    nl: &[Vec<f64>],
    support: std::ops::Range<usize>,
    head: Option<&[f64]>,
    dw: &mut DenseWork,
) {
    let n = z.len();
    let head = head.filter(|_| 2.0 * d.s == h);
    if let Some(head) = head {
        dw.z.copy_from_slice(head);
    } else if 2.0 * d.s == h {
        // e^{hA/2} z is the first half of the step's `ez`.
        dw.z.copy_from_slice(&ez[..n]);
    } else {
        dw.z.iter_mut().for_each(|v| *v = 0.0);
        d.exp.mul_add(z, &mut dw.z);
    }
    let theta = d.s / h;
    for (k, w) in d.weights.iter().enumerate() {
        if coeffs.iter().all(|c| c[k] == 0.0) || (k == 0 && head.is_some()) {
            continue;
        }
        let scale = theta.powi(k as i32);
        let v = &mut dw.v[..support.len()];
        v.iter_mut().for_each(|x| *x = 0.0);
        for (c, ni) in coeffs.iter().zip(nl) {
            if c[k] != 0.0 {
                let ck = scale * c[k];
                for (x, nv) in v.iter_mut().zip(&ni[support.clone()]) {
                    *x += ck * nv;
                }
            }
        }
        w.mul_add(v, &mut dw.z);
    }
}

struct Work {
    nl: Vec<Vec<f64>>,
    /// `[e^{hA/2} z; e^{hA} z]`.
    ez: Vec<f64>,
    stage: Vec<f64>,
    comb: Vec<f64>,
    znew: Vec<f64>,
    /// `N` at the end of the step (the next step's first stage if accepted).
    nend: Vec<f64>,
    /// The first stage's value, kept when it is the continuous extension's
    /// head at `h/2` ([`Tableau::half_stage_is_extension_head`]).
    half_stage: Vec<f64>,
    /// The embedded error estimate.
    err: Vec<f64>,
    /// Work arrays of [`SemilinearSystem::time_second_difference`].
    n_frozen: [Vec<f64>; 2],
    /// The forcing's second difference at the step's start state
    /// ([`SemilinearSystem::time_second_difference`]).
    time_diff: Vec<f64>,
}

impl Work {
    fn new(n: usize, stages: usize) -> Self {
        Self {
            nl: vec![vec![0.0; n]; stages],
            ez: vec![0.0; 2 * n],
            stage: vec![0.0; n],
            comb: vec![0.0; n],
            znew: vec![0.0; n],
            nend: vec![0.0; n],
            half_stage: vec![0.0; n],
            err: vec![0.0; n],
            n_frozen: [vec![0.0; n], vec![0.0; n]],
            time_diff: vec![0.0; n],
        }
    }
}

/// One stage combination `out = E_c z + sum_terms M (sum_j w_j N_j)`.
fn combine(tab: &Tableau, st: &Stage, ez: &[f64], nl: &[Vec<f64>], comb: &mut [f64], out: &mut [f64]) {
    let n = out.len();
    out.copy_from_slice(&ez[st.exp_level * n..(st.exp_level + 1) * n]);
    for term in &st.terms {
        let m = &tab.mats[term.matrix];
        let r = tab.support.clone();
        if let [(j, w)] = term.weights[..] {
            if w == 1.0 {
                m.mul_add(&nl[j][r], out);
                continue;
            }
        }
        let comb = &mut comb[..r.len()];
        comb.iter_mut().for_each(|c| *c = 0.0);
        for &(j, w) in &term.weights {
            for (c, v) in comb.iter_mut().zip(&nl[j][r.clone()]) {
                *c += w * v;
            }
        }
        m.mul_add(comb, out);
    }
}

/// One step from `(t, z)` with the weights `tab` (step `h`) of branch `b`,
/// `w.nl[0]` holding `N_b(t, z)` with signature `sig`: `w.znew`, and `N_b`
/// at `(t + h, w.znew)` in `w.nend`. Returns that end signature, whether
/// any stage's or the end's signature differs from `sig` in a bit of
/// `contacts` ([`SemilinearSystem::contact_bits`]), and the embedded
/// error estimate's norm against `tol` (0 without one; see
/// [`ExpRkOptions::tolerance`]).
#[allow(clippy::too_many_arguments)]
fn step<S: SemilinearSystem>(
    sys: &S,
    b: usize,
    tab: &Tableau,
    h: f64,
    t: f64,
    z: &[f64],
    sig: u64,
    contacts: u64,
    tol: Option<&Tolerance>,
    w: &mut Work,
) -> (u64, bool, f64) {
    w.ez.iter_mut().for_each(|v| *v = 0.0);
    tab.exps.mul_add(z, &mut w.ez);
    let mut switched = false;
    for (i, st) in tab.stages.iter().enumerate() {
        combine(tab, st, &w.ez, &w.nl, &mut w.comb, &mut w.stage);
        if i == 0 && tab.half_stage_is_extension_head {
            w.half_stage.copy_from_slice(&w.stage);
        }
        let (_, rest) = w.nl.split_at_mut(i + 1);
        switched |= (sys.nonlinear(b, t + st.c * h, &w.stage, &mut rest[0]) ^ sig) & contacts != 0;
    }
    combine(tab, &tab.final_, &w.ez, &w.nl, &mut w.comb, &mut w.znew);
    let end = sys.nonlinear(b, t + h, &w.znew, &mut w.nend);
    let err = match tol {
        Some(tol) => {
            let time_part =
                sys.time_second_difference(b, t, h, z, &w.nl[0], &mut w.time_diff, &mut w.n_frozen);
            error_norm(sys, tab, z, tol, time_part, w)
        }
        None => 0.0,
    };
    (end, switched || (end ^ sig) & contacts != 0, err)
}

/// The norm of a step's error estimate against `tol`,
/// `sqrt(mean_i (e_i / (atol + rtol max(|z_i|, |z+_i|)))^2)` over
/// [`SemilinearSystem::error_rows`] (the norm of DOPRI5, [`super::dopri5`]),
/// with `|e| = |M (N_c - N_end)| + |M D|` component by component and
/// `M = h b_c(hA)` the final weight of the last stage at `c = 1` (`h/6` in
/// the non-stiff limit). Two parts:
///
/// - The state part `M (N_c - N_end)` is the difference to an embedded
///   solution that takes `N` at the step's end point (computed anyway,
///   the next step's first stage) in place of the stage `Z_c`, an order-2
///   approximation of the end point. Both satisfy the order-3 conditions
///   (in the non-stiff limit ETDRK4 is classical RK4 and the embedded
///   solution the same weights with `N(t+h, z+)` as a fifth, FSAL stage),
///   so this is the local error of an order-3 method, `O(h^4)`; the step
///   keeps the order-4 solution (local extrapolation). It grows with how
///   far `N` is from linear in `z` over the step (contact and mount laws,
///   the drift from the linearisation) and vanishes where `N` depends on
///   time only.
/// - The time part `M D`, `D = N(t, z_n) - 2 N(t + h/2, z_n) + N(t + h, z_n)`
///   at the frozen start state, so that the `A z` part cancels exactly
///   ([`SemilinearSystem::time_second_difference`]: by default two more
///   evaluations of `N`; the assembly evaluates only its ground-driven
///   terms, and none where they cancel exactly): the forcing's second
///   difference. The
///   scheme's quadrature of `N` in time is exact for polynomials of degree
///   2 and so blind to its own error there; `D` is zero on a terrain that
///   is linear over the step and `s h min(theta, 1 - theta)` across a kink
///   of slope jump `s` at `theta h` (a profile sample), where the
///   quadrature's error is at most `h |D| / 6` (Simpson's rule on a kinked
///   line; `M D` is that bound in the non-stiff limit). For a smooth
///   forcing it is `O(h^3)`, conservative.
///
/// `time_part`: whether `w.time_diff` holds a non-zero `D` (false: the time
/// part is zero and its product is skipped).
fn error_norm<S: SemilinearSystem>(
    sys: &S,
    tab: &Tableau,
    z: &[f64],
    tol: &Tolerance,
    time_part: bool,
    w: &mut Work,
) -> f64 {
    let (matrix, c1) = tab.error_term;
    let r = tab.support.clone();
    let m = &tab.mats[matrix];
    let diff = &mut w.comb[..r.len()];
    for ((d, a), e) in diff.iter_mut().zip(&w.nl[c1][r.clone()]).zip(&w.nend[r.clone()]) {
        *d = a - e;
    }
    w.err.iter_mut().for_each(|v| *v = 0.0);
    m.mul_add(diff, &mut w.err);
    // The time part in `w.stage` (free once the step is done).
    w.stage.iter_mut().for_each(|v| *v = 0.0);
    if time_part {
        diff.copy_from_slice(&w.time_diff[r]);
        m.mul_add(diff, &mut w.stage);
    }
    let rows = sys.error_rows();
    let len = rows.len().max(1) as f64;
    let mut sum = 0.0;
    for i in rows {
        let sc = tol.atol + tol.rtol * z[i].abs().max(w.znew[i].abs());
        sum += ((w.err[i].abs() + w.stage[i].abs()) / sc).powi(2);
    }
    (sum / len).sqrt()
}

/// One branch's weights: the tableaux at `h / 2^l` (`tabs[l]`, with the
/// step; each computed at its level's first visit in this branch) and the
/// continuous extension at the sample offsets inside a step that spans
/// several (computed with the branch).
struct BranchTables {
    /// `h A_b`, kept for the levels still to be computed.
    ha: Mat<f64>,
    /// Rows where `N_b` can be non-zero ([`SemilinearSystem::nonlinear_support`]).
    support: std::ops::Range<usize>,
    tabs: Vec<Option<(f64, Tableau)>>,
    /// The phi-functions of `h A_b / 2^l` (index `l`) computed for the
    /// continuous extension or a level, kept while they can still serve:
    /// level `l`'s tableau, or level `l - 1`'s by one doubling
    /// ([`super::phi::phi_pair_from_finer`]).
    phis: Vec<Option<super::phi::PhiPair>>,
    /// `dense[j - 1]`: the continuous extension at `j` sample intervals
    /// after a step's start, `j = 1 .. samples_per_step - 1`.
    dense: Vec<DenseOut>,
    /// `A_b`'s rows [`SemilinearSystem::derivative_rows`]: a sample's
    /// `z' = A_b z + N_b` there.
    derivative: Dense,
}

impl BranchTables {
    /// Branch `b`'s continuous extension at `j h / samples_per_step` (a
    /// power of two) and its tableau at `h`; the finer levels' tableaux
    /// wait for [`Self::ensure_level`].
    fn new<S: SemilinearSystem>(sys: &S, b: usize, grid: &LevelGrid, scheme: Scheme) -> Self {
        let n = sys.state_len();
        let support = sys.nonlinear_support();
        let (h, levels, m) = (grid.h, grid.levels, grid.samples_per_step);
        let a = sys.linear_part(b);
        assert!(a.nrows() == n && a.ncols() == n, "linear part must be {n} x {n}");
        let ha = Mat::from_fn(n, n, |i, j| h * a[(i, j)]);
        let derivative = Dense::block(a, sys.derivative_rows(), 0..n);
        let mut t = Self {
            ha,
            support,
            tabs: (0..=levels).map(|_| None).collect(),
            phis: (0..=levels).map(|_| None).collect(),
            dense: Vec::new(),
            derivative,
        };
        // Each offset's own evaluation: equal bit for bit to the ladder's
        // level there (`phi::phi_ladder`), so a level computed later
        // agrees with it; an offset of `h / 2^l` is level `l`'s and kept
        // for it.
        t.dense = (1..m)
            .map(|j| {
                let f = j as f64 / m as f64;
                let level =
                    (m % j == 0 && (m / j).is_power_of_two()).then(|| (m / j).trailing_zeros() as usize);
                match level.filter(|&l| l <= levels) {
                    Some(l) => {
                        t.phi_at(l);
                        DenseOut::new(&t.phis[l].as_ref().expect("just computed").full, f * h, &t.support)
                    }
                    None => {
                        let phi = super::phi::phi_pair(&t.scaled(f)).full;
                        DenseOut::new(&phi, f * h, &t.support)
                    }
                }
            })
            .collect();
        t.ensure_level(0, h, scheme);
        t
    }

    /// `f h A_b`.
    fn scaled(&self, f: f64) -> Mat<f64> {
        Mat::from_fn(self.ha.nrows(), self.ha.ncols(), |i, j| f * self.ha[(i, j)])
    }

    /// Computes (unless kept) the phi-functions at level `l`, from level
    /// `l + 1`'s where those are kept.
    fn phi_at(&mut self, l: usize) {
        if self.phis[l].is_some() {
            return;
        }
        let z = self.scaled(0.5f64.powi(l as i32));
        let p = super::phi::phi_pair_from_finer(&z, self.phis.get(l + 1).and_then(Option::as_ref));
        self.phis[l] = Some(p);
    }

    /// The tableau at level `l` (`h / 2^l`), computed now if not yet;
    /// returns whether it was.
    fn ensure_level(&mut self, l: usize, h: f64, scheme: Scheme) -> bool {
        if self.tabs[l].is_some() {
            return false;
        }
        self.phi_at(l);
        let p = self.phis[l].as_ref().expect("just computed");
        let hl = h / f64::from(1u32 << l);
        self.tabs[l] = Some((hl, Tableau::from_phi(p, hl, scheme, self.support.clone())));
        // Phi-functions no longer needed: those of a level whose tableau and
        // coarser neighbour's tableau are both made.
        for k in 0..self.phis.len() {
            let coarser_done = k == 0 || self.tabs[k - 1].is_some();
            if self.tabs[k].is_some() && coarser_done {
                self.phis[k] = None;
            }
        }
        true
    }
}

/// The step and levels the weights are computed for.
struct LevelGrid {
    h: f64,
    levels: usize,
    samples_per_step: u64,
}

/// Every branch's weights, each computed at the branch's first visit (a
/// run usually visits a few of the `2^k` contact sets: 3 of 16 on the
/// preset over 60 s), one set of work arrays per level, and the continuous
/// extension's work arrays.
struct Levels {
    branches: Vec<Option<BranchTables>>,
    grid: LevelGrid,
    scheme: Scheme,
    works: Vec<Work>,
    coeffs: Vec<[f64; 3]>,
    dense_work: DenseWork,
    /// A sample's `z'` on [`SemilinearSystem::derivative_rows`].
    sample_dz: Vec<f64>,
}

/// `z' = A_b z + N_b` on `rows` into `dz`, from `A_b`'s rows `a_rows` and
/// `n_b = N_b(t, z)`: the derivative at a sample on a step's end, where
/// `N_b` is the step's own end value, for one product instead of an
/// evaluation of the right-hand side.
fn sample_derivative(dz: &mut [f64], a_rows: &Dense, rows: std::ops::Range<usize>, z: &[f64], n_b: &[f64]) {
    dz.copy_from_slice(&n_b[rows]);
    a_rows.mul_add(z, dz);
}

impl Levels {
    /// Weights at `h / 2^l`, `l = 0 ..= levels`, and the continuous
    /// extension at `j h / samples_per_step` (a power of two), for the
    /// branches visited; the work arrays now.
    fn new<S: SemilinearSystem>(
        sys: &S,
        h: f64,
        levels: usize,
        samples_per_step: u64,
        opts: &ExpRkOptions,
    ) -> Self {
        let n = sys.state_len();
        let coeffs = final_coefficients(opts.scheme);
        let works = (0..=levels).map(|_| Work::new(n, coeffs.len())).collect();
        let dense_work = DenseWork { z: vec![0.0; n], v: vec![0.0; n] };
        let sample_dz = vec![0.0; sys.derivative_rows().len()];
        Self {
            branches: (0..sys.branches()).map(|_| None).collect(),
            grid: LevelGrid { h, levels, samples_per_step },
            scheme: opts.scheme,
            works,
            coeffs,
            dense_work,
            sample_dz,
        }
    }

    /// Branch `b`'s weights, computed now if this is its first visit
    /// (counted in `stats.linear_parts`).
    fn ensure<S: SemilinearSystem>(&mut self, sys: &S, b: usize, stats: &mut SolverStats) {
        if self.branches[b].is_none() {
            self.branches[b] = Some(BranchTables::new(sys, b, &self.grid, self.scheme));
            stats.linear_parts += 1;
            stats.weight_levels += 1;
        }
    }

    /// Branch `b`'s (set up) tableau at `level`, computed now at its first
    /// visit (counted in `stats.weight_levels`).
    fn ensure_level(&mut self, b: usize, level: usize, stats: &mut SolverStats) {
        let t = self.branches[b].as_mut().expect("the branch is set up first");
        if t.ensure_level(level, self.grid.h, self.scheme) {
            stats.weight_levels += 1;
        }
    }
}

/// The sample times still to be observed: `t_k = t0 + k dt`, `k = next ..= last`.
struct SampleClock {
    t0: f64,
    dt: f64,
    next: u64,
    last: u64,
}

impl SampleClock {
    /// The next sample time, if any is left.
    fn next_time(&self) -> Option<f64> {
        (self.next <= self.last).then_some(self.t0 + self.next as f64 * self.dt)
    }
}

/// The integrator's current point: time, state, the branch in use, `N` of
/// that branch there and the switching signature.
struct Current<'z> {
    t: f64,
    z: &'z mut [f64],
    branch: usize,
    n1: Vec<f64>,
    sig: u64,
}

/// What [`advance`] needs besides the step: the counters, the options,
/// the finest level a refinement may reach, the error controller's
/// state, and the samples with their observer.
struct Drive<'a, F> {
    stats: &'a mut SolverStats,
    opts: &'a ExpRkOptions,
    /// The finest level of a refinement at a contact switch.
    finest: usize,
    /// The finest level of a refinement by the error control (>= `finest`).
    finest_error: usize,
    /// The level the error controller expects to pass: a step at a coarser
    /// level is divided without being tried (no evaluation spent on it).
    preferred: usize,
    /// Step-size exponent of the error estimate: `e ~ h^order`.
    order: i32,
    /// [`SemilinearSystem::contact_bits`]: the signature bits that refine.
    contacts: u64,
    clock: SampleClock,
    observe: F,
    /// Where the integration must land exactly ([`Breaks`]).
    breaks: &'a mut dyn Breaks,
    /// The refinement levels of a piece cut at a break (those of a whole
    /// step: `refine_levels` and the error levels).
    piece_levels: (usize, usize),
    /// The weights of the pieces' lengths last used.
    pieces: PieceCache,
}

impl<F> Drive<'_, F> {
    /// Within this of the integrator's time, a break is reached there, s.
    fn break_tolerance(&self) -> f64 {
        BREAK_TOLERANCE * self.clock.dt
    }
}

/// The weights of steps cut at breaks (off the step grid), by the piece's
/// length: a master's constant communication step off the grid cuts the
/// same few lengths over and over, and each new one costs the
/// phi-functions of its linear parts ([`super::phi`]).
struct PieceCache {
    /// (length's bits, its weights), the newest last.
    entries: Vec<(u64, Levels)>,
}

/// Piece lengths whose weights are kept.
const PIECE_CACHE: usize = 16;

impl PieceCache {
    /// The weights for a piece of `len` s (the kept ones, or new ones
    /// whose branches are computed at their first visit).
    fn take<S: SemilinearSystem>(&mut self, sys: &S, len: f64, levels: usize, opts: &ExpRkOptions) -> Levels {
        match self.entries.iter().position(|e| e.0 == len.to_bits()) {
            Some(i) => self.entries.remove(i).1,
            None => Levels::new(sys, len, levels, 1, opts),
        }
    }

    /// Keeps the weights of a piece of `len` s.
    fn put(&mut self, len: f64, levels: Levels) {
        if self.entries.len() >= PIECE_CACHE {
            self.entries.remove(0);
        }
        self.entries.push((len.to_bits(), levels));
    }
}

/// Reaches the breaks at the integrator's time ([`Breaks::reached`]);
/// where an input changed there, the system sets the states it determines
/// and `N` is evaluated again (a restart from that state).
fn reach_breaks<S: SemilinearSystem, F>(
    sys: &S,
    cur: &mut Current,
    drive: &mut Drive<F>,
) -> Result<(), RunError> {
    let tol = drive.break_tolerance();
    while let Some(b) = drive.breaks.next().filter(|&b| b <= cur.t + tol) {
        if drive.breaks.reached(b, cur.z)? {
            sys.inputs_changed(cur.t, cur.z);
            cur.sig = sys.nonlinear(cur.branch, cur.t, cur.z, &mut cur.n1);
            drive.stats.rhs_evaluations += 1;
        }
    }
    Ok(())
}

/// Advances `cur` to `t_end` (the end of a step of the grid that a break
/// falls inside) in pieces cut at every sample time and every break on the
/// way, each piece a step of its own length (weights from [`PieceCache`]),
/// refined as a whole step is; a sample at a piece's end is its end point.
fn pieces<S: SemilinearSystem, F: FnMut(f64, &[f64], Option<&[f64]>) -> Result<(), RunError>>(
    sys: &S,
    cur: &mut Current,
    t_end: f64,
    drive: &mut Drive<F>,
) -> Result<(), RunError> {
    let saved = (drive.finest, drive.finest_error, drive.preferred);
    let tol_sample = 1e-6 * drive.clock.dt;
    loop {
        reach_breaks(sys, cur, drive)?;
        if cur.t >= t_end - drive.break_tolerance() {
            break;
        }
        let mut cut = t_end;
        if let Some(tk) = drive.clock.next_time().filter(|&tk| tk < cut - tol_sample) {
            cut = tk;
        }
        let tol = drive.break_tolerance();
        if let Some(b) = drive.breaks.next().filter(|&b| b < cut - tol) {
            cut = b;
        }
        let len = cut - cur.t;
        let (refine, by_error) = drive.piece_levels;
        let mut lv = drive.pieces.take(sys, len, by_error, drive.opts);
        (drive.finest, drive.finest_error, drive.preferred) = (refine, by_error, 0);
        let r = advance(sys, &mut lv, 0, cur, drive);
        drive.pieces.put(len, lv);
        r?;
        cur.t = cut;
    }
    cur.t = t_end;
    (drive.finest, drive.finest_error, drive.preferred) = saved;
    Ok(())
}

/// Safety factor of the error controller: a step is taken at twice the
/// size (one level coarser) only where the estimate says that it would
/// pass with this margin (`e 2^order <= ERROR_SAFETY`).
const ERROR_SAFETY: f64 = 0.5;

/// Advances `cur` by one step of level `level` (`h/2^level`), refining it
/// into two half steps while a contact switches within it or its error
/// estimate exceeds the tolerance (down to levels `drive.finest` and
/// `drive.finest_error`). The
/// step uses the branch of its start point. Samples inside the accepted
/// step come from its continuous extension, a sample at its end from its
/// end point.
fn advance<S: SemilinearSystem, F: FnMut(f64, &[f64], Option<&[f64]>) -> Result<(), RunError>>(
    sys: &S,
    levels: &mut Levels,
    level: usize,
    cur: &mut Current,
    drive: &mut Drive<F>,
) -> Result<(), RunError> {
    if drive.stats.steps >= drive.opts.max_steps {
        return Err(RunError::StepLimit { max_steps: drive.opts.max_steps, t_s: cur.t });
    }
    reach_breaks(sys, cur, drive)?;
    let step_end = cur.t + levels.grid.h / f64::from(1u32 << level);
    if drive.breaks.next().is_some_and(|b| b < step_end - drive.break_tolerance()) {
        // A break inside the step: cut there.
        return pieces(sys, cur, step_end, drive);
    }
    if level < drive.preferred.min(drive.finest_error) {
        let t_end = cur.t + levels.grid.h / f64::from(1u32 << level);
        advance(sys, levels, level + 1, cur, drive)?;
        advance(sys, levels, level + 1, cur, drive)?;
        cur.t = t_end;
        return Ok(());
    }
    let b = sys.branch_of(cur.sig);
    if b != cur.branch {
        cur.sig = sys.nonlinear(b, cur.t, cur.z, &mut cur.n1);
        cur.branch = b;
        drive.stats.rhs_evaluations += 1;
    }
    levels.ensure(sys, b, drive.stats);
    levels.ensure_level(b, level, drive.stats);
    let tables = levels.branches[b].as_ref().expect("set up just above");
    let (h, ref tab) = *tables.tabs[level].as_ref().expect("set up just above");
    let w = &mut levels.works[level];
    w.nl[0].copy_from_slice(&cur.n1);
    let tol = drive.opts.tolerance.as_ref();
    let (end_sig, switched, err) = step(sys, b, tab, h, cur.t, cur.z, cur.sig, drive.contacts, tol, w);
    drive.stats.steps += 1;
    drive.stats.rhs_evaluations += tab.n_stages() as u64;
    let too_large = err > 1.0;
    let switch_refines = switched && level < drive.finest;
    if switch_refines || (too_large && level < drive.finest_error) {
        drive.stats.rejected += 1;
        if switch_refines {
            drive.stats.switch_rejected += 1;
        }
        if too_large {
            // Halvings the estimate asks for (e ~ h^order), at least one.
            let need = (err.log2() / f64::from(drive.order)).ceil().max(1.0) as usize;
            drive.preferred = (level + need).min(drive.finest_error);
        }
        let t_end = cur.t + h;
        advance(sys, levels, level + 1, cur, drive)?;
        advance(sys, levels, level + 1, cur, drive)?;
        cur.t = t_end;
        return Ok(());
    }
    if too_large {
        drive.stats.unmet_steps += 1;
    }
    drive.stats.max_error_ratio = drive.stats.max_error_ratio.max(err);
    if drive.stats.smallest_step_s == 0.0 || h < drive.stats.smallest_step_s {
        drive.stats.smallest_step_s = h;
    }
    // The error's level: no coarser than this step's (a step made finer by
    // a contact switch does not hold the next ones down), one level up where
    // the estimate leaves a margin.
    let held = drive.preferred.min(level);
    drive.preferred =
        if err * f64::from(1u32 << drive.order) <= ERROR_SAFETY { held.saturating_sub(1) } else { held };
    let t_end = cur.t + h;
    // Within a millionth of a sample interval, a sample time is the step's end.
    let tol = 1e-6 * drive.clock.dt;
    while let Some(tk) = drive.clock.next_time().filter(|&tk| tk < t_end - tol) {
        // Steps longer than a sample interval start on a sample: the offset
        // is a whole number j of intervals.
        let j = ((tk - cur.t) / drive.clock.dt).round() as usize;
        let d = &levels.branches[b].as_ref().expect("set up at the step's start").dense[j - 1];
        let w = &levels.works[level];
        let head = tab.half_stage_is_extension_head.then_some(&w.half_stage[..]);
        dense_output(
            d,
            &levels.coeffs,
            h,
            cur.z,
            &w.ez,
            &w.nl,
            sys.nonlinear_support(),
            head,
            &mut levels.dense_work,
        );
        drive.clock.next += 1;
        // No N there: the observer evaluates z' if it needs it.
        (drive.observe)(tk, &levels.dense_work.z, None)?;
        if drive.breaks.next().is_some_and(|b| b < t_end - drive.break_tolerance()) {
            // A break asked for while held at this sample, inside the step:
            // the step is retaken from its start in pieces (the samples
            // observed so far stand).
            drive.stats.rejected += 1;
            return pieces(sys, cur, t_end, drive);
        }
    }
    let w = &levels.works[level];
    cur.z.copy_from_slice(&w.znew);
    cur.n1.copy_from_slice(&w.nend);
    let changed = cur.sig ^ end_sig;
    drive.stats.contact_switches += u64::from((changed & drive.contacts).count_ones());
    drive.stats.valve_switches += u64::from((changed & !drive.contacts).count_ones());
    cur.sig = end_sig;
    cur.t = t_end;
    drive.stats.accepted += 1;
    check_finite(sys, cur.t, cur.z, drive.opts.blow_up_bound)?;
    if let Some(tk) = drive.clock.next_time().filter(|&tk| (tk - t_end).abs() <= tol) {
        // On the grid: no drift from summing steps.
        cur.t = tk;
        drive.clock.next += 1;
        let tables = levels.branches[b].as_ref().expect("set up at the step's start");
        sample_derivative(&mut levels.sample_dz, &tables.derivative, sys.derivative_rows(), cur.z, &cur.n1);
        (drive.observe)(tk, cur.z, Some(&levels.sample_dz))?;
    }
    Ok(())
}

fn check_finite<S: SemilinearSystem>(sys: &S, t: f64, z: &[f64], bound: f64) -> Result<(), RunError> {
    super::check_bounded(t, z, bound, |i| sys.state_name(i))
}

/// How the fixed steps sit on the sample grid of interval `dt`: either
/// `steps_per_sample` steps per interval (`samples_per_step` = 1) or one
/// step per `samples_per_step` intervals (a power of two; the samples
/// inside a step from its continuous extension).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepGrid {
    /// The step h, s.
    pub step_s: f64,
    /// Steps per sample interval (>= 1).
    pub steps_per_sample: u64,
    /// Sample intervals per step (a power of two, >= 1).
    pub samples_per_step: u64,
}

/// Most sample intervals one step spans ([`step_grid`]): the continuous
/// extension keeps `MAX_SAMPLES_PER_STEP - 1` sets of weights per branch,
/// and beyond 8 (1/64 s at 512 Hz) the preset's error is far above 1e-4.
pub const MAX_SAMPLES_PER_STEP: u64 = 8;

/// The step for a sample interval `dt_sample` (s) and a largest step
/// `max_step_s` (s): `dt_sample * 2^p` with the largest `p >= 0` that
/// stays at or below `max_step_s` (at most [`MAX_SAMPLES_PER_STEP`]
/// intervals), or, for `max_step_s < dt_sample`, `dt_sample / m` with the
/// smallest integer `m` that brings it there.
pub fn step_grid(dt_sample: f64, max_step_s: f64) -> StepGrid {
    let ratio = max_step_s / dt_sample * (1.0 + 1e-12);
    if ratio >= 2.0 {
        let p = (ratio.log2().floor() as u32).min(MAX_SAMPLES_PER_STEP.trailing_zeros());
        let m = 1u64 << p;
        return StepGrid { step_s: dt_sample * m as f64, steps_per_sample: 1, samples_per_step: m };
    }
    let m = ((dt_sample / max_step_s) * (1.0 - 1e-12)).ceil().max(1.0) as u64;
    StepGrid { step_s: dt_sample / m as f64, steps_per_sample: m, samples_per_step: 1 }
}

/// Integrates `sys` from `(t0, z0)` to `t_end` at a fixed step (see
/// [`step_grid`]), calling `observe(t_k, z(t_k), z'(t_k))` at `t_k = t0 +
/// k*dt_sample` (k = 0, 1, ... while `t_k <= t_end` within 1e-9 of a
/// sample interval): at a step's end where a sample falls there, from the
/// step's continuous extension inside a step that spans several sample
/// intervals. `z'` on [`SemilinearSystem::derivative_rows`] comes with a
/// sample on a step's end (and the start), as `A_b z + N_b` with the
/// step's own end value of `N_b`; a sample inside a step has none (`None`:
/// the observer evaluates it if it needs it). If `t_end` is not on the
/// sample grid the run ends with shorter steps. Returns the counters
/// (`rhs_evaluations` counts evaluations of `N`; the continuous extension
/// evaluates none); `z0` holds the final state on return.
pub fn integrate<S: SemilinearSystem, F: FnMut(f64, &[f64], Option<&[f64]>) -> Result<(), RunError>>(
    sys: &S,
    t0: f64,
    z0: &mut [f64],
    t_end: f64,
    dt_sample: f64,
    opts: &ExpRkOptions,
    observe: F,
) -> Result<SolverStats, RunError> {
    integrate_with_breaks(sys, t0, z0, t_end, dt_sample, opts, observe, &mut NoBreaks)
}

/// [`integrate`], landing exactly on each of `breaks` ([`Breaks`]): a step
/// of the grid that a break falls inside (or, where the break was asked for
/// while the integrator was held at a sample inside a step, that step
/// retaken from its start) is taken in pieces cut at the break and at the
/// sample times on the way, each piece a step of its own length with
/// weights computed for it (the phi-functions of the branches it visits,
/// kept for the last [`PIECE_CACHE`] lengths) and refined as a whole step
/// is. At the break [`Breaks::reached`] gets the state; where it returns
/// true, [`SemilinearSystem::inputs_changed`] sets the states the inputs
/// determine and `N` is evaluated again. The steps after the piece are on
/// the grid again. With no breaks the run is [`integrate`]'s, bit for bit.
#[allow(clippy::too_many_arguments)]
pub fn integrate_with_breaks<
    S: SemilinearSystem,
    F: FnMut(f64, &[f64], Option<&[f64]>) -> Result<(), RunError>,
>(
    sys: &S,
    t0: f64,
    z0: &mut [f64],
    t_end: f64,
    dt_sample: f64,
    opts: &ExpRkOptions,
    mut observe: F,
    breaks: &mut dyn Breaks,
) -> Result<SolverStats, RunError> {
    let n = sys.state_len();
    assert_eq!(z0.len(), n, "state length");
    if !(dt_sample > 0.0) || !(t_end >= t0) {
        return Err(RunError::Parameter {
            name: "sample interval / end time".into(),
            reason: format!("need dt > 0 and t_end >= t0, got dt = {dt_sample}, t0 = {t0}, t_end = {t_end}"),
        });
    }
    if !(opts.max_step_s > 0.0) {
        return Err(RunError::Parameter {
            name: "step".into(),
            reason: format!("the largest step must be > 0 s, got {}", opts.max_step_s),
        });
    }
    let grid = step_grid(dt_sample, opts.max_step_s);
    let h = grid.step_s;
    let support = sys.nonlinear_support();
    assert!(support.end <= n, "support of N within the state");
    assert!(sys.branches() >= 1, "at least one branch");
    // A step of one sample interval is level p.
    let p = grid.samples_per_step.trailing_zeros() as usize;
    let refine = opts.refine_levels.min(30) as usize;
    let by_error =
        if opts.tolerance.is_some() { (opts.error_levels.min(30) as usize).max(refine) } else { refine };
    let mut levels = Levels::new(sys, h, by_error.max(p), grid.samples_per_step, opts);
    let mut stats = SolverStats::default();
    let mut n1 = vec![0.0; n];
    let mut sig0 = sys.nonlinear(0, t0, z0, &mut n1);
    stats.rhs_evaluations += 1;
    // The start's own branch, whose weights the first step needs anyway.
    let b0 = sys.branch_of(sig0);
    if b0 != 0 {
        sig0 = sys.nonlinear(b0, t0, z0, &mut n1);
        stats.rhs_evaluations += 1;
    }
    levels.ensure(sys, b0, &mut stats);
    let tables = levels.branches[b0].as_ref().expect("set up just above");
    sample_derivative(&mut levels.sample_dz, &tables.derivative, sys.derivative_rows(), z0, &n1);
    observe(t0, z0, Some(&levels.sample_dz))?;
    let mut cur = Current { t: t0, z: z0, branch: b0, n1, sig: sig0 };
    let n_intervals = ((t_end - t0) / dt_sample + 1e-9).floor() as u64;
    let clock = SampleClock { t0, dt: dt_sample, next: 1, last: n_intervals };
    let order = match opts.scheme {
        Scheme::Etdrk4 | Scheme::HochbruckOstermann => 4,
        Scheme::Etd2rk => 2,
    };
    let mut drive = Drive {
        stats: &mut stats,
        opts,
        finest: refine,
        finest_error: by_error,
        preferred: 0,
        order,
        contacts: sys.contact_bits(),
        clock,
        observe,
        breaks,
        piece_levels: (refine, by_error),
        pieces: PieceCache { entries: Vec::new() },
    };
    let m = grid.samples_per_step;
    for i in 0..n_intervals / m {
        for j in 0..grid.steps_per_sample {
            // The step's start on the grid (no drift from summing steps).
            cur.t = t0 + (i * m) as f64 * dt_sample + j as f64 * h;
            advance(sys, &mut levels, 0, &mut cur, &mut drive)?;
        }
    }
    // Intervals left over from a whole number of long steps: steps of one
    // interval (level p), refined down to level max(refine, p).
    drive.finest = refine.max(p);
    drive.finest_error = by_error.max(p);
    for k in (n_intervals / m) * m..n_intervals {
        cur.t = t0 + k as f64 * dt_sample;
        advance(sys, &mut levels, p, &mut cur, &mut drive)?;
    }
    // The rest, off the sample grid.
    let t_grid = t0 + n_intervals as f64 * dt_sample;
    let rest = t_end - t_grid;
    if rest > 1e-12 * t_end.abs().max(1.0) {
        let gr = step_grid(rest, opts.max_step_s.min(rest));
        let mut levels_r = Levels::new(sys, gr.step_s, by_error, 1, opts);
        drive.finest = refine;
        drive.finest_error = by_error;
        drive.preferred = 0;
        for j in 0..gr.steps_per_sample {
            cur.t = t_grid + j as f64 * gr.step_s;
            advance(sys, &mut levels_r, 0, &mut cur, &mut drive)?;
        }
        cur.t = t_end;
    }
    reach_breaks(sys, &mut cur, &mut drive)?;
    Ok(stats)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Stiff linear system with forcing and a known solution:
    /// x' = -L (x - cos t) - sin t  (x = cos t for x(0) = 1), and a
    /// nonlinear, non-stiff coupling y' = -y^2 + ... with y = 1/(1+t).
    struct Stiff {
        a: Mat<f64>,
        lambda: f64,
    }
    impl Stiff {
        fn new(lambda: f64) -> Self {
            Self { a: Mat::from_fn(2, 2, |i, j| if i == 0 && j == 0 { -lambda } else { 0.0 }), lambda }
        }
    }
    impl SemilinearSystem for Stiff {
        fn state_len(&self) -> usize {
            2
        }
        fn linear_part(&self, _branch: usize) -> &Mat<f64> {
            &self.a
        }
        fn nonlinear(&self, _branch: usize, t: f64, z: &[f64], out: &mut [f64]) -> u64 {
            out[0] = self.lambda * t.cos() - t.sin();
            out[1] = -z[1] * z[1];
            0
        }
    }

    /// Errors of the stiff (x) and the nonlinear non-stiff (y) component at t = 2.
    fn errors(scheme: Scheme, lambda: f64, h: f64) -> [f64; 2] {
        let sys = Stiff::new(lambda);
        let mut z = [1.0, 1.0];
        let o = ExpRkOptions { scheme, max_step_s: h, tolerance: None, ..Default::default() };
        let t_end = 2.0;
        integrate(&sys, 0.0, &mut z, t_end, t_end, &o, |_, _, _| Ok(())).unwrap();
        [(z[0] - t_end.cos()).abs(), (z[1] - 1.0 / (1.0 + t_end)).abs()]
    }

    fn orders(scheme: Scheme, lambda: f64) -> ([f64; 2], [[f64; 2]; 3]) {
        let e = [0.1, 0.05, 0.025].map(|h| errors(scheme, lambda, h));
        let p = |c: usize| (e[0][c] / e[2][c]).log2() / 2.0;
        ([p(0), p(1)], e)
    }

    #[test]
    fn classical_orders_four_and_two() {
        for (scheme, order) in
            [(Scheme::HochbruckOstermann, 4.0), (Scheme::Etdrk4, 4.0), (Scheme::Etd2rk, 2.0)]
        {
            let (p, e) = orders(scheme, 10.0);
            for (c, pc) in p.iter().enumerate() {
                assert!((pc - order).abs() < 0.2, "{scheme:?}: component {c} order {pc}, errors {e:?}");
            }
        }
    }

    /// h*lambda = 250 .. 1000: the non-stiff component keeps the order; the
    /// stiff one, forced by `lambda*cos t`, has the stiff-limit error
    /// `~ h^2 |x'''| / lambda` (the phi-weights match the Taylor terms to
    /// leading order in 1/(h lambda)), far below the non-stiff error.
    #[test]
    fn stiff_component_error_is_small() {
        let lambda = 1e4;
        for (scheme, order) in [(Scheme::HochbruckOstermann, 4.0), (Scheme::Etdrk4, 4.0)] {
            let (p, e) = orders(scheme, lambda);
            assert!((p[1] - order).abs() < 0.2, "{scheme:?}: non-stiff order {}, errors {e:?}", p[1]);
            for (h, err) in [0.1, 0.05, 0.025].iter().zip(&e) {
                assert!(err[0] < h * h / lambda, "{scheme:?}: h = {h}: stiff error {}", err[0]);
            }
            assert!(p[0] > 1.8, "{scheme:?}: stiff component order {}, errors {e:?}", p[0]);
        }
    }

    /// Largest error of the non-stiff nonlinear component `y` over the
    /// samples inside steps and over those at step ends, with `per_step`
    /// sample intervals per step of `h`.
    fn sample_errors(scheme: Scheme, h: f64, per_step: u32) -> [f64; 2] {
        let sys = Stiff::new(10.0);
        let mut z = [1.0, 1.0];
        let o = ExpRkOptions { scheme, max_step_s: h, tolerance: None, ..Default::default() };
        let mut e = [0.0f64; 2];
        let mut k = 0u32;
        let s = integrate(&sys, 0.0, &mut z, 2.0, h / f64::from(per_step), &o, |t, zz, _| {
            let at_end = usize::from(k % per_step == 0);
            e[at_end] = e[at_end].max((zz[1] - 1.0 / (1.0 + t)).abs());
            k += 1;
            Ok(())
        })
        .unwrap();
        assert_eq!(s.steps, (2.0 / h).round() as u64, "one step per {per_step} samples");
        assert_eq!(k, (2.0 / h).round() as u32 * per_step + 1, "every sample observed");
        e
    }

    /// Samples inside a step come from the continuous extension (not
    /// propagated: its error adds to the step start's). Measured at 2 and 4
    /// samples per step, h = 0.1 .. 0.025: the sample errors fall with the
    /// order of the step (3.93-4.05 for the fourth-order schemes, 2.0 for
    /// ETD2RK; a wrong weight would show as order 2 or less). The
    /// extension's own local error is `O(h^4)` (order 3, as classical RK4's
    /// dense output, to which ETDRK4's reduces at A = 0): inside the steps
    /// ETDRK4's errors are 25x those at the step ends on this problem,
    /// Hochbruck-Ostermann's 1-2x, ETD2RK's about equal.
    #[test]
    fn continuous_extension_between_samples() {
        for (scheme, order) in
            [(Scheme::Etdrk4, 4.0), (Scheme::HochbruckOstermann, 4.0), (Scheme::Etd2rk, 2.0)]
        {
            for per_step in [2, 4] {
                let e = [0.1, 0.05, 0.025].map(|h| sample_errors(scheme, h, per_step));
                let p = (e[0][0] / e[2][0]).log2() / 2.0;
                assert!(
                    (p - order).abs() < 0.25,
                    "{scheme:?}, {per_step} samples per step: order {p}, errors {e:?}"
                );
            }
        }
    }

    #[test]
    fn step_grid_spans_powers_of_two_up_to_the_cap() {
        let dt = 1.0 / 512.0;
        let g = |max: f64| {
            let s = step_grid(dt, max);
            (s.steps_per_sample, s.samples_per_step, s.step_s)
        };
        assert_eq!(g(1.0 / 512.0), (1, 1, dt));
        assert_eq!(g(1.0 / 256.0), (1, 2, 2.0 * dt));
        // 3 intervals allowed: the largest power of two is 2.
        assert_eq!(g(3.0 / 512.0), (1, 2, 2.0 * dt));
        assert_eq!(g(1.0 / 64.0), (1, 8, 8.0 * dt));
        // A huge step is held to MAX_SAMPLES_PER_STEP intervals.
        assert_eq!(g(1000.0), (1, MAX_SAMPLES_PER_STEP, MAX_SAMPLES_PER_STEP as f64 * dt));
        // Below the sample interval: divided by the smallest integer.
        assert_eq!(g(1.0 / 1500.0), (3, 1, dt / 3.0));
    }

    /// `z' = -30 z + 1` with the forcing in `N` (constant): the continuous
    /// extension is exact at every sample inside a step, and so is the
    /// derivative handed with a sample on a step's end (`A z + N` there).
    #[test]
    fn continuous_extension_is_exact_for_constant_forcing() {
        let sys = Scalar::new(-30.0, 1.0);
        for scheme in [Scheme::Etdrk4, Scheme::HochbruckOstermann, Scheme::Etd2rk] {
            let mut z = [0.0];
            let o = ExpRkOptions { scheme, max_step_s: 0.08, tolerance: None, ..Default::default() };
            let mut count = 0;
            let mut with_rate = 0;
            let s = integrate(&sys, 0.0, &mut z, 1.0, 0.01, &o, |t, zz, dz| {
                let exact = (1.0 - (-30.0 * t).exp()) / 30.0;
                assert!((zz[0] - exact).abs() < 1e-15, "{scheme:?}, t = {t}: {} vs {exact}", zz[0]);
                if let Some(dz) = dz {
                    let rate = (-30.0 * t).exp();
                    assert!((dz[0] - rate).abs() < 1e-13, "{scheme:?}, t = {t}: z' {} vs {rate}", dz[0]);
                    with_rate += 1;
                }
                count += 1;
                Ok(())
            })
            .unwrap();
            // 8 samples per step (0.08 s): 12 steps, then 4 leftover intervals
            // of 0.01 s; the rate comes with the start and the 16 step ends.
            assert_eq!((count, s.steps, with_rate), (101, 12 + 4, 17), "{scheme:?}");
        }
    }

    /// `z' = a z + c`: the linear part `a`, a constant forcing `c` in `N`.
    struct Scalar {
        a: Mat<f64>,
        c: f64,
    }
    impl Scalar {
        fn new(a: f64, c: f64) -> Self {
            Self { a: Mat::from_fn(1, 1, |_, _| a), c }
        }
    }
    impl SemilinearSystem for Scalar {
        fn state_len(&self) -> usize {
            1
        }
        fn linear_part(&self, _branch: usize) -> &Mat<f64> {
            &self.a
        }
        fn nonlinear(&self, _branch: usize, _t: f64, _z: &[f64], out: &mut [f64]) -> u64 {
            out[0] = self.c;
            0
        }
    }

    /// z' = 50 z, all of it in N: blows up, reported with the state name and time.
    struct Blow(Mat<f64>);
    impl SemilinearSystem for Blow {
        fn state_len(&self) -> usize {
            1
        }
        fn linear_part(&self, _branch: usize) -> &Mat<f64> {
            &self.0
        }
        fn nonlinear(&self, _branch: usize, _t: f64, z: &[f64], out: &mut [f64]) -> u64 {
            out[0] = 50.0 * z[0];
            0
        }
        fn state_name(&self, _i: usize) -> String {
            "x".into()
        }
    }

    #[test]
    fn divergence_is_reported_with_time_and_state() {
        let mut z = [1.0];
        let o = ExpRkOptions { max_step_s: 1e-3, tolerance: None, ..Default::default() };
        let e =
            integrate(&Blow(Mat::zeros(1, 1)), 0.0, &mut z, 10.0, 0.01, &o, |_, _, _| Ok(())).unwrap_err();
        match e {
            RunError::Diverged { t_s, state, .. } => {
                assert_eq!(state, "x");
                // e^(50 t) > 1e9 at t = ln(1e9)/50 = 0.4145
                assert!(t_s > 0.40 && t_s < 0.43, "{t_s}");
            }
            other => panic!("{other}"),
        }
    }

    #[test]
    fn samples_fall_on_the_grid_and_the_end_is_reached_off_grid() {
        // z' = -z, all linear: exact up to rounding at any step.
        let lin = Scalar::new(-1.0, 0.0);
        let mut z = [1.0];
        let mut times = Vec::new();
        let o = ExpRkOptions { max_step_s: 0.004, tolerance: None, ..Default::default() };
        let s = integrate(&lin, 0.0, &mut z, 1.005, 0.01, &o, |t, zz, _| {
            assert!((zz[0] - (-t).exp()).abs() < 1e-14, "t = {t}: {} vs {}", zz[0], (-t).exp());
            times.push(t);
            Ok(())
        })
        .unwrap();
        assert_eq!(times.len(), 101);
        assert!((times[100] - 1.0).abs() < 1e-12);
        assert!((z[0] - (-1.005f64).exp()).abs() < 1e-14);
        // 3 steps per 0.01 s sample interval, then 2 for the last 0.005 s.
        assert_eq!(s.steps, 300 + 2);
    }

    /// A piecewise-linear oscillator: `x'' = -w1^2 x` while open (x >= 0),
    /// `x'' = -(w1^2 + w2^2) x` while the contact is closed (x < 0), with
    /// one linear part per branch, so that `N` is exactly zero away from the
    /// switches. From (1, 0) the exact motion alternates a quarter or half
    /// period of each.
    struct Bouncer {
        a: [Mat<f64>; 2],
    }
    impl Bouncer {
        const W1: f64 = 2.0 * std::f64::consts::PI;
        const W2: f64 = 6.0 * std::f64::consts::PI;
        fn new() -> Self {
            let k = |w2: f64| {
                Mat::from_fn(2, 2, |i, j| match (i, j) {
                    (0, 1) => 1.0,
                    (1, 0) => -w2,
                    _ => 0.0,
                })
            };
            Self { a: [k(Self::W1 * Self::W1), k(Self::W1 * Self::W1 + Self::W2 * Self::W2)] }
        }
        fn exact(t: f64) -> f64 {
            let (w1, wc) = (Self::W1, (Self::W1 * Self::W1 + Self::W2 * Self::W2).sqrt());
            let pi = std::f64::consts::PI;
            let period = pi / w1 + pi / wc;
            // Phase measured from the first crossing t1 = pi/(2 w1).
            let t1 = pi / (2.0 * w1);
            if t < t1 {
                return (w1 * t).cos();
            }
            let s = (t - t1) % period;
            if s < pi / wc {
                -(w1 / wc) * (wc * s).sin()
            } else {
                (w1 * (s - pi / wc)).sin()
            }
        }
    }
    impl SemilinearSystem for Bouncer {
        fn state_len(&self) -> usize {
            2
        }
        fn branches(&self) -> usize {
            2
        }
        fn branch_of(&self, signature: u64) -> usize {
            signature as usize
        }
        fn linear_part(&self, branch: usize) -> &Mat<f64> {
            &self.a[branch]
        }
        fn nonlinear(&self, branch: usize, _t: f64, z: &[f64], out: &mut [f64]) -> u64 {
            let closed = z[0] < 0.0;
            let f = -Self::W1 * Self::W1 * z[0] - if closed { Self::W2 * Self::W2 * z[0] } else { 0.0 };
            let a = &self.a[branch];
            out[0] = 0.0;
            out[1] = f - a[(1, 0)] * z[0];
            u64::from(closed)
        }
    }

    /// The largest error over the samples (every 0.01 s) of a 3 s run with
    /// steps of `h` and `levels` refinement levels.
    fn bouncer_error(h: f64, levels: u32) -> (f64, SolverStats) {
        let sys = Bouncer::new();
        let mut z = [1.0, 0.0];
        let o = ExpRkOptions { max_step_s: h, refine_levels: levels, tolerance: None, ..Default::default() };
        let mut worst = 0.0f64;
        let mut count = 0;
        let stats = integrate(&sys, 0.0, &mut z, 3.0, 0.01, &o, |t, zz, _| {
            worst = worst.max((zz[0] - Bouncer::exact(t)).abs());
            count += 1;
            Ok(())
        })
        .unwrap();
        assert_eq!(count, 301, "every sample observed");
        (worst, stats)
    }

    /// Away from the switches the branch's linear part is exact, so the
    /// whole error is made in the steps holding a switch; refining them
    /// (halving while the signature changes within a step) shrinks it as
    /// the square of the finest step (the kink in the force is crossed
    /// within one step), with two extra steps per switch and level.
    /// Measured, largest error over the run: 7.7e-4, 8.6e-5, 1.3e-6,
    /// 1.2e-7, 1.1e-8, 8.6e-10, 5.3e-11 at 0, 2, ..., 12 levels (order 1.9
    /// in the finest step between 8 and 12 levels). At the run's last
    /// point the errors of the switches nearly cancel (1.8e-15 at 8
    /// levels), so the test looks at every sample.
    #[test]
    fn contact_switches_are_refined() {
        let (e0, s0) = bouncer_error(0.01, 0);
        let (e8, s8) = bouncer_error(0.01, 8);
        let (e12, s12) = bouncer_error(0.01, 12);
        assert_eq!(s0.rejected, 0);
        // 3 s: 9 switches (t = 0.25 s, then alternately 0.1581 s closed and
        // 0.5 s open: 0.408, 0.908, 1.066, ..., 2.882 s), none on a step boundary.
        let switches = 9;
        assert_eq!(s8.rejected, 8 * switches, "{s8:?}");
        assert_eq!(s12.accepted, 300 + 12 * switches, "{s12:?}");
        let order = (e8 / e12).log2() / 4.0;
        assert!(order > 1.7, "errors {e0:e}, {e8:e}, {e12:e}: order {order}");
        assert!(e12 < 1e-10 && e0 > 1e3 * e8, "errors {e0:e}, {e8:e}, {e12:e}");
    }

    /// Steps of two sample intervals on the bouncer: a step holding a
    /// switch is refined (its halves end on samples), the others give their
    /// inner sample from the continuous extension, which is exact where `N`
    /// is zero (away from the switches): with the same finest step the
    /// errors equal those of one step per sample.
    #[test]
    fn refinement_with_samples_inside_steps() {
        for levels in [4, 8] {
            let (e_long, s) = bouncer_error(0.02, levels + 1);
            let (e_short, _) = bouncer_error(0.01, levels);
            // 150 steps of 0.02 s and 9 switches, each refined levels + 1 times.
            assert_eq!((s.accepted, s.rejected), (150 + 9 * (levels as u64 + 1), 9 * (levels as u64 + 1)));
            assert!((e_long - e_short).abs() <= 1e-3 * e_short, "{levels}: {e_long:e} vs {e_short:e}");
        }
    }

    /// An oscillator `x'' = -w^2 x + f(t)` driven by a piecewise-linear
    /// force with a kink every 12.3 ms (a sampled terrain under a stiff
    /// contact): `N = [0, f(t)]` depends on time only, so the state part of
    /// the estimate is zero and only its time part sees the kinks.
    struct KinkedForcing {
        a: Mat<f64>,
    }
    impl KinkedForcing {
        fn new() -> Self {
            let w2 = (2.0 * std::f64::consts::PI * 30.0f64).powi(2);
            Self { a: Mat::from_fn(2, 2, |i, j| [[0.0, 1.0], [-w2, 0.0]][i][j]) }
        }
        fn force(t: f64) -> f64 {
            // A triangle-ish profile: linear between knots of spacing 12.3 ms.
            let dx = 0.0123;
            let k = (t / dx).floor();
            let value = |k: f64| 1e3 * ((k * 0.7).sin() + 0.3 * (k * 1.9).cos());
            let th = t / dx - k;
            value(k) * (1.0 - th) + value(k + 1.0) * th
        }
    }
    impl SemilinearSystem for KinkedForcing {
        fn state_len(&self) -> usize {
            2
        }
        fn linear_part(&self, _branch: usize) -> &Mat<f64> {
            &self.a
        }
        fn nonlinear(&self, _branch: usize, t: f64, _z: &[f64], out: &mut [f64]) -> u64 {
            out[0] = 0.0;
            out[1] = Self::force(t);
            0
        }
    }

    fn kinked_run(o: &ExpRkOptions) -> (f64, SolverStats) {
        let mut z = [0.0, 0.0];
        let stats =
            integrate(&KinkedForcing::new(), 0.0, &mut z, 1.0, 1.0 / 256.0, o, |_, _, _| Ok(())).unwrap();
        (z[0], stats)
    }

    /// The error control halves the steps that hold a kink of the forcing
    /// (its time part, `error_norm`), where the fixed step makes its whole
    /// error: at rtol 1e-8 the end point is within 1e-8 of its scale of a
    /// fine fixed-step reference, 100x closer than the fixed 1/256 s step.
    #[test]
    fn error_control_sees_kinks_in_a_time_only_forcing() {
        let fixed = ExpRkOptions { tolerance: None, ..Default::default() };
        let (reference, _) = kinked_run(&ExpRkOptions { max_step_s: 1.0 / 65536.0, ..fixed });
        let (coarse, s_fixed) = kinked_run(&fixed);
        let tol = Tolerance { rtol: 1e-8, atol: 1e-12 };
        let (controlled, s) = kinked_run(&ExpRkOptions { tolerance: Some(tol), ..Default::default() });
        let scale = reference.abs().max(1e-6);
        let (e_fixed, e_ctl) = ((coarse - reference).abs() / scale, (controlled - reference).abs() / scale);
        assert!(e_ctl < 1e-7, "controlled error {e_ctl:e}");
        assert!(e_ctl * 100.0 < e_fixed, "controlled {e_ctl:e} against fixed {e_fixed:e}");
        assert!(s.rejected > 0 && s.steps > s_fixed.steps, "{s:?}");
        assert_eq!(s.unmet_steps, 0);
        assert!(s.max_error_ratio <= 1.0);
    }

    /// A forcing linear in time (a terrain between two profile samples)
    /// gives a zero estimate, up to rounding: no step is refined at a
    /// tolerance far below the step's size.
    #[test]
    fn error_estimate_is_zero_for_a_linear_forcing() {
        struct Linear(Mat<f64>);
        impl SemilinearSystem for Linear {
            fn state_len(&self) -> usize {
                2
            }
            fn linear_part(&self, _branch: usize) -> &Mat<f64> {
                &self.0
            }
            fn nonlinear(&self, _branch: usize, t: f64, _z: &[f64], out: &mut [f64]) -> u64 {
                out[0] = 0.0;
                out[1] = 1.0 + 2.0 * t;
                0
            }
        }
        let sys = Linear(KinkedForcing::new().a);
        let mut z = [0.0, 0.0];
        let o =
            ExpRkOptions { tolerance: Some(Tolerance { rtol: 1e-12, atol: 1e-14 }), ..Default::default() };
        let s = integrate(&sys, 0.0, &mut z, 1.0, 1.0 / 256.0, &o, |_, _, _| Ok(())).unwrap();
        assert_eq!(s.rejected, 0, "{s:?}");
        assert!(s.max_error_ratio < 1e-3, "{s:?}");
    }
}
