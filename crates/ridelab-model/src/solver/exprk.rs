//! Explicit exponential Runge-Kutta methods at a fixed step, for
//! semilinear systems `z' = A z + N(t, z)` with a constant matrix `A`.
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
//! The phi-functions ([`super::phi`]) are computed once per step size, the
//! weights `h*a_ij(hA)`, `h*b_i(hA)` are stored as dense matrices, and a
//! step costs the stages' `N` evaluations and a few dense matrix-vector
//! products. The step `h` is the sample interval divided by an integer, so
//! samples fall on steps and need no interpolation. There is no error
//! estimate: the step is chosen from a work-precision study (documented in
//! `docs/performance.md`), and divergence (a stiff `N`, i.e. a state far
//! from where `A` was taken) is caught by a bound on every state, reported
//! with the time and the state's name as [`RunError::Diverged`].
//!
//! The loop allocates nothing: every matrix and work vector is allocated
//! before the first step.

use super::dense::Dense;
use super::phi::phi_pair;
use super::SolverStats;
use crate::error::RunError;
use faer::Mat;

/// A semilinear first-order system `z' = A z + N(t, z)`.
pub trait SemilinearSystem {
    /// Length of the state vector.
    fn state_len(&self) -> usize;
    /// The constant linear part `A` (`state_len` x `state_len`), rate unit of
    /// state i per unit of state j.
    fn linear_part(&self) -> &Mat<f64>;
    /// Writes `N(t, z) = f(t, z) - A z` into `out`. Must not allocate.
    fn nonlinear(&self, t: f64, z: &[f64], out: &mut [f64]);
    /// The components where `N` can be non-zero (a contiguous range; the
    /// rest must be written as exact zeros). Default: all.
    fn nonlinear_support(&self) -> std::ops::Range<usize> {
        0..self.state_len()
    }
    /// A readable name for state `i` (for error messages).
    fn state_name(&self, i: usize) -> String {
        format!("z[{i}]")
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
    /// Largest step, s: the step is the sample interval divided by the
    /// smallest integer that brings it to or below this.
    pub max_step_s: f64,
    /// Step budget (default 100 million).
    pub max_steps: u64,
    /// Any |z_i| above this is divergence (default 1e9).
    pub blow_up_bound: f64,
}

impl Default for ExpRkOptions {
    fn default() -> Self {
        Self { scheme: Scheme::Etdrk4, max_step_s: 1e-3, max_steps: 100_000_000, blow_up_bound: 1e9 }
    }
}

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
}

fn lin(terms: &[(f64, &Mat<f64>)]) -> Mat<f64> {
    let (r, c) = (terms[0].1.nrows(), terms[0].1.ncols());
    Mat::from_fn(r, c, |i, j| terms.iter().map(|(a, m)| a * m[(i, j)]).sum())
}

impl Tableau {
    fn new(a: &Mat<f64>, h: f64, scheme: Scheme, support: std::ops::Range<usize>) -> Self {
        let n = a.nrows();
        let z = Mat::from_fn(n, n, |i, j| h * a[(i, j)]);
        let p = phi_pair(&z);
        let [eh, p1h, p2h, p3h] = &p.half;
        let [ef, p1, p2, p3] = &p.full;
        let id = Mat::<f64>::identity(n, n);
        let t = |matrix: usize, w: &[(usize, f64)]| Term { matrix, weights: w.to_vec() };
        let (mats, stages, final_) = match scheme {
            Scheme::Etdrk4 => {
                // P = (h/2) phi_1(hA/2); stages at c = 1/2, 1/2, 1:
                // Z2 = E/2 z + P N1, Z3 = E/2 z + P N2,
                // Z4 = E/2 Z2 + P (2 N3 - N1) = E z + (E/2 - I) P N1 + 2 P N3.
                let pm = lin(&[(0.5 * h, p1h)]);
                let e_minus_i = lin(&[(1.0, eh), (-1.0, &id)]);
                let a41 = &e_minus_i * &pm;
                let b1 = lin(&[(h, p1), (-3.0 * h, p2), (4.0 * h, p3)]);
                let b23 = lin(&[(2.0 * h, p2), (-4.0 * h, p3)]);
                let b4 = lin(&[(-h, p2), (4.0 * h, p3)]);
                let mats = vec![pm, a41, b1, b23, b4];
                let stages = vec![
                    Stage { c: 0.5, exp_level: 0, terms: vec![t(0, &[(0, 1.0)])] },
                    Stage { c: 0.5, exp_level: 0, terms: vec![t(0, &[(1, 1.0)])] },
                    Stage { c: 1.0, exp_level: 1, terms: vec![t(1, &[(0, 1.0)]), t(0, &[(2, 2.0)])] },
                ];
                let final_ = Stage {
                    c: 1.0,
                    exp_level: 1,
                    terms: vec![t(2, &[(0, 1.0)]), t(3, &[(1, 1.0), (2, 1.0)]), t(4, &[(3, 1.0)])],
                };
                (mats, stages, final_)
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
                let b1 = lin(&[(h, p1), (-3.0 * h, p2), (4.0 * h, p3)]);
                let b4 = lin(&[(-h, p2), (4.0 * h, p3)]);
                let b5 = lin(&[(4.0 * h, p2), (-8.0 * h, p3)]);
                let mats = vec![a21, a31, a32, a41, a42, a51, a52, a54, b1, b4, b5];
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
                let final_ = Stage {
                    c: 1.0,
                    exp_level: 1,
                    terms: vec![t(8, &[(0, 1.0)]), t(9, &[(3, 1.0)]), t(10, &[(4, 1.0)])],
                };
                (mats, stages, final_)
            }
            Scheme::Etd2rk => {
                // Z2 = E z + h phi_1 N1; z+ = Z2 + h phi_2 (N2 - N1).
                let hp1 = lin(&[(h, p1)]);
                let hp2 = lin(&[(h, p2)]);
                let b1 = lin(&[(h, p1), (-h, p2)]);
                let mats = vec![hp1, b1, hp2];
                let stages = vec![Stage { c: 1.0, exp_level: 1, terms: vec![t(0, &[(0, 1.0)])] }];
                let final_ =
                    Stage { c: 1.0, exp_level: 1, terms: vec![t(1, &[(0, 1.0)]), t(2, &[(1, 1.0)])] };
                (mats, stages, final_)
            }
        };
        Self {
            exps: Dense::from_mat(&Mat::from_fn(
                2 * n,
                n,
                |i, j| if i < n { eh[(i, j)] } else { ef[(i - n, j)] },
            )),
            // Trailing rows that are exactly zero in the support's columns
            // (the load rotation rows, which N never drives) are left out.
            mats: mats
                .iter()
                .map(|m| {
                    let used = (0..n)
                        .rev()
                        .find(|&i| support.clone().any(|j| m[(i, j)] != 0.0))
                        .map_or(0, |i| i + 1);
                    Dense::block(m, 0..used, support.clone())
                })
                .collect(),
            support,
            stages,
            final_,
        }
    }

    fn n_stages(&self) -> usize {
        self.stages.len() + 1
    }
}

struct Work {
    nl: Vec<Vec<f64>>,
    /// `[e^{hA/2} z; e^{hA} z]`.
    ez: Vec<f64>,
    stage: Vec<f64>,
    comb: Vec<f64>,
    znew: Vec<f64>,
}

impl Work {
    fn new(n: usize, stages: usize) -> Self {
        Self {
            nl: vec![vec![0.0; n]; stages],
            ez: vec![0.0; 2 * n],
            stage: vec![0.0; n],
            comb: vec![0.0; n],
            znew: vec![0.0; n],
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

/// One step from `(t, z)` with the weights `tab` (step `h`): `w.znew`.
fn step<S: SemilinearSystem>(sys: &S, tab: &Tableau, h: f64, t: f64, z: &[f64], w: &mut Work) {
    sys.nonlinear(t, z, &mut w.nl[0]);
    w.ez.iter_mut().for_each(|v| *v = 0.0);
    tab.exps.mul_add(z, &mut w.ez);
    for (i, st) in tab.stages.iter().enumerate() {
        combine(tab, st, &w.ez, &w.nl, &mut w.comb, &mut w.stage);
        let (done, rest) = w.nl.split_at_mut(i + 1);
        let _ = done;
        sys.nonlinear(t + st.c * h, &w.stage, &mut rest[0]);
    }
    combine(tab, &tab.final_, &w.ez, &w.nl, &mut w.comb, &mut w.znew);
}

fn check_finite<S: SemilinearSystem>(sys: &S, t: f64, z: &[f64], bound: f64) -> Result<(), RunError> {
    super::check_bounded(t, z, bound, |i| sys.state_name(i))
}

/// The step used for a sample interval `dt_sample` and a largest step:
/// `dt_sample / m`, m the smallest integer with `dt_sample/m <= max_step`.
pub fn steps_per_sample(dt_sample: f64, max_step_s: f64) -> u64 {
    ((dt_sample / max_step_s) * (1.0 - 1e-12)).ceil().max(1.0) as u64
}

/// Integrates `sys` from `(t0, z0)` to `t_end` at a fixed step (see
/// [`steps_per_sample`]), calling `observe(t_k, z(t_k))` at
/// `t_k = t0 + k*dt_sample` (k = 0, 1, ... while `t_k <= t_end` within 1e-9
/// of a sample interval). If `t_end` is not on the sample grid the run ends
/// with shorter steps. Returns the counters (`rhs_evaluations` counts
/// evaluations of `N`); `z0` holds the final state on return.
pub fn integrate<S: SemilinearSystem, F: FnMut(f64, &[f64]) -> Result<(), RunError>>(
    sys: &S,
    t0: f64,
    z0: &mut [f64],
    t_end: f64,
    dt_sample: f64,
    opts: &ExpRkOptions,
    mut observe: F,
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
    let a = sys.linear_part();
    assert!(a.nrows() == n && a.ncols() == n, "linear part must be {n} x {n}");
    let m = steps_per_sample(dt_sample, opts.max_step_s);
    let h = dt_sample / m as f64;
    let support = sys.nonlinear_support();
    assert!(support.end <= n, "support of N within the state");
    let tab = Tableau::new(a, h, opts.scheme, support.clone());
    let mut w = Work::new(n, tab.n_stages());
    let mut stats = SolverStats::default();
    let z = z0;
    observe(t0, z)?;
    let n_intervals = ((t_end - t0) / dt_sample + 1e-9).floor() as u64;
    for k in 0..n_intervals {
        let ts = t0 + k as f64 * dt_sample;
        for j in 0..m {
            if stats.steps >= opts.max_steps {
                return Err(RunError::StepLimit { max_steps: opts.max_steps, t_s: ts + j as f64 * h });
            }
            step(sys, &tab, h, ts + j as f64 * h, z, &mut w);
            z.copy_from_slice(&w.znew);
            stats.steps += 1;
            check_finite(sys, ts + (j + 1) as f64 * h, z, opts.blow_up_bound)?;
        }
        observe(t0 + (k + 1) as f64 * dt_sample, z)?;
    }
    stats.rhs_evaluations = stats.steps * tab.n_stages() as u64;
    // The rest, off the sample grid.
    let t_grid = t0 + n_intervals as f64 * dt_sample;
    let rest = t_end - t_grid;
    if rest > 1e-12 * t_end.abs().max(1.0) {
        let mr = steps_per_sample(rest, opts.max_step_s);
        let hr = rest / mr as f64;
        let tab_r = Tableau::new(a, hr, opts.scheme, support.clone());
        for j in 0..mr {
            step(sys, &tab_r, hr, t_grid + j as f64 * hr, z, &mut w);
            z.copy_from_slice(&w.znew);
            stats.steps += 1;
            stats.rhs_evaluations += tab_r.n_stages() as u64;
            check_finite(sys, t_grid + (j + 1) as f64 * hr, z, opts.blow_up_bound)?;
        }
    }
    stats.accepted = stats.steps;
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
        fn linear_part(&self) -> &Mat<f64> {
            &self.a
        }
        fn nonlinear(&self, t: f64, z: &[f64], out: &mut [f64]) {
            out[0] = self.lambda * t.cos() - t.sin();
            out[1] = -z[1] * z[1];
        }
    }

    /// Errors of the stiff (x) and the nonlinear non-stiff (y) component at t = 2.
    fn errors(scheme: Scheme, lambda: f64, h: f64) -> [f64; 2] {
        let sys = Stiff::new(lambda);
        let mut z = [1.0, 1.0];
        let o = ExpRkOptions { scheme, max_step_s: h, ..Default::default() };
        let t_end = 2.0;
        integrate(&sys, 0.0, &mut z, t_end, t_end, &o, |_, _| Ok(())).unwrap();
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

    /// z' = 50 z, all of it in N: blows up, reported with the state name and time.
    struct Blow(Mat<f64>);
    impl SemilinearSystem for Blow {
        fn state_len(&self) -> usize {
            1
        }
        fn linear_part(&self) -> &Mat<f64> {
            &self.0
        }
        fn nonlinear(&self, _t: f64, z: &[f64], out: &mut [f64]) {
            out[0] = 50.0 * z[0];
        }
        fn state_name(&self, _i: usize) -> String {
            "x".into()
        }
    }

    #[test]
    fn divergence_is_reported_with_time_and_state() {
        let mut z = [1.0];
        let o = ExpRkOptions { max_step_s: 1e-3, ..Default::default() };
        let e = integrate(&Blow(Mat::zeros(1, 1)), 0.0, &mut z, 10.0, 0.01, &o, |_, _| Ok(())).unwrap_err();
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
        struct Lin(Mat<f64>);
        impl SemilinearSystem for Lin {
            fn state_len(&self) -> usize {
                1
            }
            fn linear_part(&self) -> &Mat<f64> {
                &self.0
            }
            fn nonlinear(&self, _t: f64, _z: &[f64], out: &mut [f64]) {
                out[0] = 0.0;
            }
        }
        let lin = Lin(Mat::from_fn(1, 1, |_, _| -1.0));
        let mut z = [1.0];
        let mut times = Vec::new();
        let o = ExpRkOptions { max_step_s: 0.004, ..Default::default() };
        let s = integrate(&lin, 0.0, &mut z, 1.005, 0.01, &o, |t, zz| {
            assert!((zz[0] - (-t).exp()).abs() < 1e-14, "t = {t}");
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
}
