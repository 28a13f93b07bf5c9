//! Dormand-Prince 5(4) with PI step control and dense output.
//!
//! Coefficients: J. R. Dormand, P. J. Prince, "A family of embedded
//! Runge-Kutta formulae", J. Comp. Appl. Math. 6 (1980); the step-size
//! controller and the continuous extension follow E. Hairer, S. P. Norsett,
//! G. Wanner, "Solving Ordinary Differential Equations I", 2nd ed.,
//! section II.4-II.6 (the DOPRI5 code).

// The stage kernels index several arrays in lock-step, as the tableau reads.
#![allow(clippy::needless_range_loop)]

use super::{Breaks, NoBreaks, OdeSystem, SolverStats, BREAK_TOLERANCE};
use crate::error::RunError;

/// Fixed or adaptive stepping.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Stepping {
    /// Error-controlled steps.
    Adaptive {
        /// Relative tolerance (dimensionless).
        rtol: f64,
        /// Absolute tolerance, in each state's unit.
        atol: f64,
    },
    /// Constant step h, s (the last step is shortened to hit the end).
    Fixed(f64),
}

/// Integrator options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dopri5Options {
    /// Stepping mode.
    pub stepping: Stepping,
    /// Largest step, s (default: unbounded).
    pub max_step_s: f64,
    /// Step budget (default 100 million).
    pub max_steps: u64,
    /// Any |y_i| above this is divergence (default 1e9).
    pub blow_up_bound: f64,
}

impl Default for Dopri5Options {
    fn default() -> Self {
        Self {
            stepping: Stepping::Adaptive {
                rtol: super::DEFAULT_DOPRI5_TOLERANCE.rtol,
                atol: super::DEFAULT_DOPRI5_TOLERANCE.atol,
            },
            max_step_s: f64::INFINITY,
            max_steps: 100_000_000,
            blow_up_bound: 1e9,
        }
    }
}

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// Integrates `sys` from `(t0, y0)` to `t_end`, calling `observe(t_k, y(t_k))`
/// at the sample times `t_k = t0 + k*dt_sample` (k = 0, 1, ... while
/// `t_k <= t_end` within 1e-9 of a sample interval) from the dense output.
/// Returns the counters; `y0` holds the final state on return.
pub fn integrate<S: OdeSystem, F: FnMut(f64, &[f64]) -> Result<(), RunError>>(
    sys: &S,
    t0: f64,
    y0: &mut [f64],
    t_end: f64,
    dt_sample: f64,
    opts: &Dopri5Options,
    observe: F,
) -> Result<SolverStats, RunError> {
    integrate_with_breaks(sys, t0, y0, t_end, dt_sample, opts, observe, &mut NoBreaks)
}

/// [`integrate`], landing exactly on each of `breaks` ([`Breaks`]): a step
/// that would cross the next break is clipped to end on it (or, where the
/// break was asked for while the integrator was held at a sample inside an
/// accepted step, that step is retaken to end on it); at the break
/// [`Breaks::reached`] gets the state there, and where it returns true
/// the first stage `f(t, y)` is evaluated again. After a clipped step the
/// step size goes back to the controller's proposal from before the
/// clip (unless the clipped step's own estimate asks for a smaller one);
/// at a fixed step, to the fixed step. With no breaks the run is
/// [`integrate`]'s, bit for bit.
#[allow(clippy::too_many_arguments)]
pub fn integrate_with_breaks<S: OdeSystem, F: FnMut(f64, &[f64]) -> Result<(), RunError>>(
    sys: &S,
    t0: f64,
    y0: &mut [f64],
    t_end: f64,
    dt_sample: f64,
    opts: &Dopri5Options,
    mut observe: F,
    breaks: &mut dyn Breaks,
) -> Result<SolverStats, RunError> {
    let n = sys.state_len();
    assert_eq!(y0.len(), n, "state length");
    if !(dt_sample > 0.0) || !(t_end >= t0) {
        return Err(RunError::Parameter {
            name: "sample interval / end time".into(),
            reason: format!("need dt > 0 and t_end >= t0, got dt = {dt_sample}, t0 = {t0}, t_end = {t_end}"),
        });
    }
    let mut ws = Work::new(n);
    let mut stats = SolverStats::default();
    let mut t = t0;
    let y = y0;
    let mut k_sample: u64 = 0;
    let sample_at = |k: u64| t0 + k as f64 * dt_sample;
    let last_sample_ok = |ts: f64| ts <= t_end + 1e-9 * dt_sample;
    // Sample at t0.
    observe(t0, y)?;
    k_sample = k_sample.saturating_add(1);
    let mut sig = sys.rhs_with_contacts(t, y, &mut ws.k1);
    let contacts = sys.contact_bits();
    stats.rhs_evaluations += 1;
    let (mut h, rtol, atol, fixed) = match opts.stepping {
        Stepping::Fixed(h) => {
            if !(h > 0.0) {
                return Err(RunError::Parameter {
                    name: "step".into(),
                    reason: format!("must be > 0, got {h}"),
                });
            }
            (h, 0.0, 0.0, true)
        }
        Stepping::Adaptive { rtol, atol } => {
            if !(rtol > 0.0 && atol > 0.0) {
                return Err(RunError::Parameter {
                    name: "tolerances".into(),
                    reason: format!("rtol and atol must be > 0, got {rtol}, {atol}"),
                });
            }
            (initial_step(y, &ws.k1, rtol, atol, t_end - t0), rtol, atol, false)
        }
    };
    h = h.min(opts.max_step_s);
    let h_fixed = h;
    let mut facold: f64 = 1e-4;
    let mut reject = false;
    let tol_break = BREAK_TOLERANCE * dt_sample;
    // The step proposed before a step was clipped to a break.
    let mut h_resume: Option<f64> = None;
    loop {
        // Breaks at the current time (several: one may ask for another).
        while let Some(b) = breaks.next().filter(|&b| b <= t + tol_break) {
            if breaks.reached(b, y)? {
                sig = sys.rhs_with_contacts(t, y, &mut ws.k1);
                stats.rhs_evaluations += 1;
            }
        }
        if !(t < t_end) {
            break;
        }
        if stats.steps >= opts.max_steps {
            return Err(RunError::StepLimit { max_steps: opts.max_steps, t_s: t });
        }
        let last = t + h >= t_end - 1e-12 * t_end.abs().max(1.0);
        if last {
            h = t_end - t;
        }
        // A break inside the step: the step ends on it.
        let clip = breaks.next().filter(|&b| b < t + h - tol_break);
        if let Some(b) = clip {
            h_resume.get_or_insert(h);
            h = b - t;
        }
        if h < 1e-14 * t.abs().max(1.0) {
            return Err(RunError::StepUnderflow { t_s: t, h_s: h, state: sys.state_name(ws.worst) });
        }
        stats.steps += 1;
        let sig_new = ws.stages(sys, t, y, h);
        stats.rhs_evaluations += 6;
        let err = if fixed { 0.0 } else { ws.error_norm(y, h, rtol, atol) };
        if !err.is_finite() && !fixed {
            // Non-finite stage values: shrink hard and retry.
            stats.rejected += 1;
            h *= 0.1;
            reject = true;
            continue;
        }
        if err <= 1.0 {
            // Accept: dense output, samples, then advance.
            ws.dense_coefficients(y, h);
            let t_new = match clip {
                Some(b) => b,
                None if last => t_end,
                None => t + h,
            };
            let mut retake = false;
            loop {
                let ts = sample_at(k_sample);
                if !(ts <= t_new + 1e-9 * dt_sample && last_sample_ok(ts)) {
                    break;
                }
                let theta = ((ts - t) / h).clamp(0.0, 1.0);
                ws.interpolate(theta);
                observe(ts, &ws.yi)?;
                k_sample += 1;
                // A break asked for while held at this sample, inside the step.
                if breaks.next().is_some_and(|b| b < t_new - tol_break) {
                    retake = true;
                    break;
                }
            }
            if retake {
                // Retaken from its start to end on the break (clipped at the
                // loop's head; the samples observed so far stand).
                stats.rejected += 1;
                continue;
            }
            y.copy_from_slice(&ws.ynew);
            std::mem::swap(&mut ws.k1, &mut ws.k7);
            t = t_new;
            stats.accepted += 1;
            let changed = sig ^ sig_new;
            stats.contact_switches += u64::from((changed & contacts).count_ones());
            stats.valve_switches += u64::from((changed & !contacts).count_ones());
            sig = sig_new;
            check_finite(sys, t, y, opts.blow_up_bound)?;
            if !fixed {
                let fac11 = err.powf(0.2 - 0.04 * 0.75);
                let fac = (fac11 / facold.powf(0.04) / 0.9).clamp(0.1, 5.0);
                facold = err.max(1e-4);
                let mut hnew = (h / fac).min(opts.max_step_s);
                if reject {
                    hnew = hnew.min(h);
                }
                reject = false;
                if clip.is_some() && hnew >= h {
                    // The clipped step's estimate asks for no smaller step:
                    // back to the proposal from before the clip.
                    hnew = hnew.max(h_resume.unwrap_or(hnew));
                }
                h = hnew;
            }
            if clip.is_some() {
                h_resume = None;
                if fixed {
                    h = h_fixed;
                }
            }
        } else {
            stats.rejected += 1;
            let fac11 = err.powf(0.2 - 0.04 * 0.75);
            h /= (fac11 / 0.9).min(10.0);
            reject = true;
        }
    }
    Ok(stats)
}

fn check_finite<S: OdeSystem>(sys: &S, t: f64, y: &[f64], bound: f64) -> Result<(), RunError> {
    super::check_bounded(t, y, bound, |i| sys.state_name(i))
}

fn initial_step(y: &[f64], f0: &[f64], rtol: f64, atol: f64, span: f64) -> f64 {
    // Hairer's first guess: h = 0.01 * ||y|| / ||f||, bounded.
    let (mut dy, mut df) = (0.0, 0.0);
    for (yi, fi) in y.iter().zip(f0) {
        let sc = atol + rtol * yi.abs();
        dy += (yi / sc).powi(2);
        df += (fi / sc).powi(2);
    }
    let n = y.len().max(1) as f64;
    let (dy, df) = ((dy / n).sqrt(), (df / n).sqrt());
    let h = if dy < 1e-5 || df < 1e-5 { 1e-6 } else { 0.01 * dy / df };
    h.min(span.max(1e-12)).min(1e-3)
}

struct Work {
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    k5: Vec<f64>,
    k6: Vec<f64>,
    k7: Vec<f64>,
    ytmp: Vec<f64>,
    ynew: Vec<f64>,
    r: [Vec<f64>; 5],
    yi: Vec<f64>,
    worst: usize,
}

impl Work {
    fn new(n: usize) -> Self {
        let z = || vec![0.0; n];
        Self {
            k1: z(),
            k2: z(),
            k3: z(),
            k4: z(),
            k5: z(),
            k6: z(),
            k7: z(),
            ytmp: z(),
            ynew: z(),
            r: [z(), z(), z(), z(), z()],
            yi: z(),
            worst: 0,
        }
    }

    /// The stages of a step of `h` from `(t, y)`; returns the contact
    /// signature at the step's end (the FSAL stage).
    fn stages<S: OdeSystem>(&mut self, sys: &S, t: f64, y: &[f64], h: f64) -> u64 {
        let n = y.len();
        for i in 0..n {
            self.ytmp[i] = y[i] + h * A21 * self.k1[i];
        }
        sys.rhs(t + C2 * h, &self.ytmp, &mut self.k2);
        for i in 0..n {
            self.ytmp[i] = y[i] + h * (A31 * self.k1[i] + A32 * self.k2[i]);
        }
        sys.rhs(t + C3 * h, &self.ytmp, &mut self.k3);
        for i in 0..n {
            self.ytmp[i] = y[i] + h * (A41 * self.k1[i] + A42 * self.k2[i] + A43 * self.k3[i]);
        }
        sys.rhs(t + C4 * h, &self.ytmp, &mut self.k4);
        for i in 0..n {
            self.ytmp[i] =
                y[i] + h * (A51 * self.k1[i] + A52 * self.k2[i] + A53 * self.k3[i] + A54 * self.k4[i]);
        }
        sys.rhs(t + C5 * h, &self.ytmp, &mut self.k5);
        for i in 0..n {
            self.ytmp[i] = y[i]
                + h * (A61 * self.k1[i]
                    + A62 * self.k2[i]
                    + A63 * self.k3[i]
                    + A64 * self.k4[i]
                    + A65 * self.k5[i]);
        }
        sys.rhs(t + h, &self.ytmp, &mut self.k6);
        for i in 0..n {
            self.ynew[i] = y[i]
                + h * (A71 * self.k1[i]
                    + A73 * self.k3[i]
                    + A74 * self.k4[i]
                    + A75 * self.k5[i]
                    + A76 * self.k6[i]);
        }
        sys.rhs_with_contacts(t + h, &self.ynew, &mut self.k7)
    }

    fn error_norm(&mut self, y: &[f64], h: f64, rtol: f64, atol: f64) -> f64 {
        let mut sum = 0.0;
        let mut worst = 0.0;
        for i in 0..y.len() {
            let e = h
                * (E1 * self.k1[i]
                    + E3 * self.k3[i]
                    + E4 * self.k4[i]
                    + E5 * self.k5[i]
                    + E6 * self.k6[i]
                    + E7 * self.k7[i]);
            let sc = atol + rtol * y[i].abs().max(self.ynew[i].abs());
            let r = (e / sc).powi(2);
            if r > worst {
                worst = r;
                self.worst = i;
            }
            sum += r;
        }
        (sum / y.len() as f64).sqrt()
    }

    fn dense_coefficients(&mut self, y: &[f64], h: f64) {
        for i in 0..y.len() {
            let dy = self.ynew[i] - y[i];
            let bspl = h * self.k1[i] - dy;
            self.r[0][i] = y[i];
            self.r[1][i] = dy;
            self.r[2][i] = bspl;
            self.r[3][i] = dy - h * self.k7[i] - bspl;
            self.r[4][i] = h
                * (D1 * self.k1[i]
                    + D3 * self.k3[i]
                    + D4 * self.k4[i]
                    + D5 * self.k5[i]
                    + D6 * self.k6[i]
                    + D7 * self.k7[i]);
        }
    }

    fn interpolate(&mut self, theta: f64) {
        let t1 = 1.0 - theta;
        for i in 0..self.yi.len() {
            self.yi[i] = self.r[0][i]
                + theta * (self.r[1][i] + t1 * (self.r[2][i] + theta * (self.r[3][i] + t1 * self.r[4][i])));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Harmonic oscillator y'' = -w^2 y.
    struct Osc(f64);
    impl OdeSystem for Osc {
        fn state_len(&self) -> usize {
            2
        }
        fn rhs(&self, _t: f64, y: &[f64], dy: &mut [f64]) {
            dy[0] = y[1];
            dy[1] = -self.0 * self.0 * y[0];
        }
    }

    fn run_fixed(h: f64) -> f64 {
        let mut y = [1.0, 0.0];
        let o = Dopri5Options { stepping: Stepping::Fixed(h), ..Default::default() };
        integrate(&Osc(2.0), 0.0, &mut y, 3.0, 3.0, &o, |_, _| Ok(())).unwrap();
        (y[0] - (6.0f64).cos()).abs().max((y[1] + 2.0 * (6.0f64).sin()).abs())
    }

    #[test]
    fn convergence_order_is_five() {
        let hs = [0.05, 0.025, 0.0125];
        let errs: Vec<f64> = hs.iter().map(|&h| run_fixed(h)).collect();
        for w in errs.windows(2) {
            let order = (w[0] / w[1]).log2();
            assert!((order - 5.0).abs() < 0.15, "measured order {order}, errors {errs:?}");
        }
    }

    #[test]
    fn dense_output_is_fourth_order_accurate() {
        // Sample between steps and compare with the exact solution.
        let mut worst = [0.0f64; 2];
        for (j, h) in [0.04, 0.02].into_iter().enumerate() {
            let mut y = [1.0, 0.0];
            let o = Dopri5Options { stepping: Stepping::Fixed(h), ..Default::default() };
            integrate(&Osc(2.0), 0.0, &mut y, 2.0, 0.0137, &o, |t, y| {
                worst[j] = worst[j].max((y[0] - (2.0 * t).cos()).abs());
                Ok(())
            })
            .unwrap();
        }
        let order = (worst[0] / worst[1]).log2();
        assert!(order > 3.7, "dense-output order {order} ({worst:?})");
    }

    #[test]
    fn adaptive_meets_tolerance_and_counts() {
        let mut y = [1.0, 0.0];
        let o =
            Dopri5Options { stepping: Stepping::Adaptive { rtol: 1e-10, atol: 1e-12 }, ..Default::default() };
        let mut n_samples = 0;
        let s = integrate(&Osc(2.0), 0.0, &mut y, 10.0, 0.01, &o, |t, yy| {
            n_samples += 1;
            assert!((yy[0] - (2.0 * t).cos()).abs() < 1e-7, "t = {t}");
            Ok(())
        })
        .unwrap();
        assert_eq!(n_samples, 1001);
        assert!((y[0] - 20f64.cos()).abs() < 1e-8);
        assert_eq!(s.steps, s.accepted + s.rejected);
        assert_eq!(s.rhs_evaluations, 1 + 6 * s.steps);
    }

    /// y' = y blows up: reported with the state name.
    struct Blow;
    impl OdeSystem for Blow {
        fn state_len(&self) -> usize {
            1
        }
        fn rhs(&self, _t: f64, y: &[f64], dy: &mut [f64]) {
            dy[0] = 50.0 * y[0];
        }
        fn state_name(&self, _i: usize) -> String {
            "x".into()
        }
    }

    #[test]
    fn divergence_is_reported_with_time_and_state() {
        let mut y = [1.0];
        let e =
            integrate(&Blow, 0.0, &mut y, 10.0, 0.1, &Dopri5Options::default(), |_, _| Ok(())).unwrap_err();
        match e {
            RunError::Diverged { t_s, state, .. } => {
                assert_eq!(state, "x");
                // e^(50 t) > 1e9 at t = ln(1e9)/50 = 0.4145
                assert!(t_s > 0.40 && t_s < 0.45, "{t_s}");
            }
            other => panic!("{other}"),
        }
    }
}
