//! Time integration.
//!
//! Two integrators, chosen per run by [`Integrator`]:
//!
//! - [`exprk`] (the default): explicit exponential Runge-Kutta for
//!   `z' = A_b z + N_b(t, z)`. [`split`] writes a model in that form:
//!   `A_b` is the analytic Jacobian at the static equilibrium with the
//!   unilateral contacts of set `b` closed and the others lifted (one
//!   branch per contact set, up to 4 contacts), augmented by each rotating
//!   eccentric's (cos, sin) rotation block so that the harmonic load is
//!   integrated exactly; `N_b` is the rest (terrain input, the nonlinear
//!   contact and mount laws). A step uses the branch of the contacts'
//!   state at its start; a step within which a contact is made or lost is
//!   retaken as two half steps, recursively (at most
//!   [`exprk::DEFAULT_REFINE_LEVELS`] times by default). Local error
//!   control (default [`DEFAULT_TOLERANCE`]): a step whose embedded
//!   estimate ([`exprk`]'s `error_norm`: a state part from an FSAL
//!   embedded solution and a time part that sees the terrain profile's
//!   kinks) exceeds the tolerance is halved, recursively, down to
//!   [`exprk::ExpRkOptions::error_levels`] halvings. The stiff first-order
//!   internal states (soil Kelvin-Voigt relaxation near -8.8e3 1/s, tyre
//!   nodes near -4.1e2 1/s, -1.25e2 1/s in the air) are in `A_b` and
//!   integrated exactly, so the step is set by accuracy. Scheme:
//!   Cox-Matthews ETDRK4 (J. Comput. Phys. 176 (2002));
//!   Hochbruck-Ostermann's stiff-order-4 method (SIAM J. Numer. Anal. 43
//!   (2005)) and ETD2RK are also there. The phi-functions come from
//!   [`phi`] (scaling and modified squaring, once per run, branch and
//!   level, at the branch's first visit); the per-step products use
//!   [`dense`]. Largest step: the sample interval times a power of two
//!   (samples inside a step from its continuous extension) or divided by
//!   an integer; default [`DEFAULT_EXPONENTIAL_STEP_S`]. The local
//!   tolerance bounds each step, not the statistics of a run that
//!   amplifies local errors (drum lift-off): `ridelab_study::accuracy`
//!   estimates that global error from a companion run
//!   (`docs/accuracy.md`).
//! - [`dopri5`]: the explicit Dormand-Prince 5(4) Runge-Kutta pair with
//!   Hairer's PI step-size control and its 4th-order continuous extension
//!   (dense output), used to sample the solution at a user rate without
//!   bending the step sequence. It runs adaptively (error control on every
//!   state with `atol + rtol*|y|`) or, for convergence studies, at a fixed
//!   step. Stability-limited on the preset (~188,000 steps per 60 s); the
//!   tight-tolerance reference and the Python-oracle tests use it.
//!
//! Both loops allocate their work arrays once, before the first step (and
//! the exponential one a contact set's weights at its first visit); nothing
//! per step.

pub mod dense;
pub mod dopri5;
pub mod exprk;
pub mod phi;
mod residual;
pub mod split;

pub use dopri5::{integrate, integrate_with_breaks, Dopri5Options, Stepping};

/// Which integrator a run uses, with its own options (so that no setting
/// of one integrator is silently ignored by the other).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Integrator {
    /// Explicit Dormand-Prince 5(4), adaptive (or fixed) per its
    /// [`Dopri5Options::stepping`].
    Dopri5(Dopri5Options),
    /// Exponential Runge-Kutta ([`exprk`], Cox-Matthews ETDRK4 by default)
    /// on the linearisation at the static equilibrium ([`split`]), harmonic
    /// loads exact, steps up to [`exprk::ExpRkOptions::max_step_s`] under
    /// local error control ([`exprk::ExpRkOptions::tolerance`]) and refined
    /// at contact switches.
    Exponential(exprk::ExpRkOptions),
}

impl Integrator {
    /// DOPRI5, adaptive with `rtol` (dimensionless) and `atol` (state units).
    pub fn dopri5(rtol: f64, atol: f64) -> Self {
        Integrator::Dopri5(Dopri5Options {
            stepping: Stepping::Adaptive { rtol, atol },
            ..Default::default()
        })
    }

    /// The exponential integrator at a fixed step (largest step
    /// `max_step_s`, s; refined `refine_levels` times at contact switches;
    /// no error control): convergence studies.
    pub fn exponential_fixed(max_step_s: f64, refine_levels: u32) -> Self {
        Integrator::Exponential(exprk::ExpRkOptions {
            max_step_s,
            refine_levels,
            tolerance: None,
            ..Default::default()
        })
    }

    /// A one-line description (name, scheme, step, tolerance).
    pub fn describe(&self) -> String {
        match self {
            Integrator::Dopri5(o) => match o.stepping {
                Stepping::Adaptive { rtol, atol } => {
                    format!("Dormand-Prince 5(4), adaptive, dense output, rtol {rtol}, atol {atol}")
                }
                Stepping::Fixed(h) => format!("Dormand-Prince 5(4), fixed step {h} s, dense output"),
            },
            Integrator::Exponential(o) => {
                let scheme = match o.scheme {
                    exprk::Scheme::Etdrk4 => "Cox-Matthews ETDRK4",
                    exprk::Scheme::HochbruckOstermann => "Hochbruck-Ostermann stiff order 4",
                    exprk::Scheme::Etd2rk => "ETD2RK",
                };
                let control = match o.tolerance {
                    Some(t) => format!(
                        "local error control rtol {}, atol {} (down to {} halvings)",
                        t.rtol, t.atol, o.error_levels
                    ),
                    None => "no error control".to_string(),
                };
                format!(
                    "exponential Runge-Kutta ({scheme}) on the equilibrium linearisation, largest step {} s, {control}, refined {} times at contact switches",
                    o.max_step_s, o.refine_levels
                )
            }
        }
    }
}

/// The default largest step of [`Integrator::Exponential`], s: 1/256 s,
/// two sample intervals at 512 Hz (the sample between from the step's
/// continuous extension), refined at contact switches
/// ([`exprk::DEFAULT_REFINE_LEVELS`]) and by the error control. Chosen from
/// the work-precision study in `docs/performance.md`: over 60 s the
/// weighted r.m.s. of all five mounts of the preset is within 2e-5
/// relative of a tight DOPRI5 reference (1/512 s gives 3e-6 at 1.4-1.5x
/// the time, 1/128 s misses 1e-4 on `pi`).
pub const DEFAULT_EXPONENTIAL_STEP_S: f64 = 1.0 / 256.0;

impl Default for Integrator {
    fn default() -> Self {
        Integrator::Exponential(exprk::ExpRkOptions::default())
    }
}

/// Times at which an integration must land exactly, and what happens
/// there: a co-simulation master's communication point off the sample
/// grid, or the point where an outside input changes
/// ([`crate::run::Stepper`]). The integrator clips (or retakes) the step
/// that would cross the next break so that a step ends on it, calls
/// [`Breaks::reached`] there with its state, and, when that returns true
/// (an input changed: the right-hand side is another from there on),
/// restarts from that state: it evaluates the right-hand side again
/// before its next step. The run's own samples `t_k` go on as before.
/// A break may be asked for while the integrator is held inside a sample
/// or a break (that is when the master gives the next point), so the
/// integrator asks for it again after each.
pub trait Breaks {
    /// The next break, s (None: none pending). At or after the
    /// integrator's time; within [`BREAK_TOLERANCE`] of a sample interval
    /// of the integrator's time it is reached there.
    fn next(&self) -> Option<f64>;
    /// The integration is at the break `t` (s, the value [`Breaks::next`]
    /// gave) with the integrator's state `y`; returns whether the
    /// right-hand side changed there.
    fn reached(&mut self, t: f64, y: &[f64]) -> Result<bool, crate::error::RunError>;
}

/// Within this fraction of a sample interval, a break is at the
/// integrator's time (or a step's end) and no step is taken to it.
pub const BREAK_TOLERANCE: f64 = 1e-9;

/// No breaks: a run as it always was.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoBreaks;

impl Breaks for NoBreaks {
    fn next(&self) -> Option<f64> {
        None
    }
    fn reached(&mut self, _t: f64, _y: &[f64]) -> Result<bool, crate::error::RunError> {
        Ok(false)
    }
}

/// A first-order system `y' = f(t, y)`.
pub trait OdeSystem {
    /// Length of the state vector.
    fn state_len(&self) -> usize;
    /// Writes `f(t, y)` into `dy`. Must not allocate.
    fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64]);
    /// [`Self::rhs`], returning the contact signature at `(t, y)`
    /// ([`crate::Assembly::rhs_with_contacts`]: one bit flips when one
    /// unilateral contact is made or lost). Default: 0 (no contacts).
    fn rhs_with_contacts(&self, t: f64, y: &[f64], dy: &mut [f64]) -> u64 {
        self.rhs(t, y, dy);
        0
    }
    /// The signature's bits that belong to unilateral contacts (counted in
    /// [`SolverStats::contact_switches`]); a change of any other bit (a
    /// semi-active valve's switch, [`crate::Assembly::contact_bits`]) is
    /// counted in [`SolverStats::valve_switches`]. Default: every bit.
    fn contact_bits(&self) -> u64 {
        u64::MAX
    }
    /// A readable name for state `i` (for error messages).
    fn state_name(&self, i: usize) -> String {
        format!("y[{i}]")
    }
}

/// The local error tolerance of an adaptive integration, the same for both
/// integrators: a step is accepted where its error estimate `e` (each
/// integrator's embedded one) satisfies
/// `sqrt(mean_i (e_i / (atol + rtol max(|y_i|, |y+_i|)))^2) <= 1` over the
/// model's state `y = [q, q', e]` (the norm of Hairer's DOPRI5 code).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Tolerance {
    /// Relative tolerance (dimensionless, > 0).
    pub rtol: f64,
    /// Absolute tolerance, in each state's unit (m, rad, m/s, rad/s, and the
    /// internal states' units; > 0).
    pub atol: f64,
}

/// The default [`Tolerance`] of the exponential integrator: rtol 1e-2,
/// atol 1e-5 (the estimate, [`exprk`]'s `error_norm`, is conservative:
/// an order-3 estimate for an order-4 step, the worst case of a terrain
/// kink). Measured over 20 s (`docs/accuracy.md`): the preset's steps stay
/// at the 1/256 s cap almost everywhere (5,402 steps against 5,424 without
/// error control) with its weighted r.m.s. within 3.6e-5 of a converged
/// reference; `hpi` with drum lift-off on flat ground within 1.0e-3 (44 %
/// off without error control). A run that amplifies its local errors
/// (the preset with lift-off on rough terrain: 10 % at this tolerance,
/// 1.3e-4 at rtol 1e-7) needs a tighter one.
pub const DEFAULT_TOLERANCE: Tolerance = Tolerance { rtol: 1e-2, atol: 1e-5 };

/// The default [`Tolerance`] of DOPRI5: rtol 1e-6, atol 1e-9 (its step is
/// set by stability on stiff soil, so a tighter tolerance costs little).
pub const DEFAULT_DOPRI5_TOLERANCE: Tolerance = Tolerance { rtol: 1e-6, atol: 1e-9 };

/// Counters of one integration.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SolverStats {
    /// Steps attempted (accepted + rejected).
    pub steps: u64,
    /// Steps accepted.
    pub accepted: u64,
    /// Steps rejected, by the error test or (exponential) at a contact switch.
    pub rejected: u64,
    /// Exponential integrator: steps rejected because a unilateral contact
    /// was made or lost within them (included in `rejected`).
    pub switch_rejected: u64,
    /// Steps accepted although their error estimate exceeded the tolerance
    /// (the exponential integrator at its finest level; DOPRI5 never).
    pub unmet_steps: u64,
    /// The largest error estimate of an accepted step, in units of the
    /// tolerance (<= 1 unless `unmet_steps` > 0; 0 without error control).
    pub max_error_ratio: f64,
    /// The smallest step accepted, s (0 before the first step).
    pub smallest_step_s: f64,
    /// Right-hand-side evaluations by the integrator (dense-output samples excluded).
    pub rhs_evaluations: u64,
    /// Exponential integrator: linear parts (contact-set branches) whose
    /// weights were computed, each at its first visit (0 for DOPRI5).
    pub linear_parts: u64,
    /// Exponential integrator: step levels (branch and step size) whose
    /// weights were computed, each at its first visit (0 for DOPRI5).
    #[serde(default)]
    pub weight_levels: u64,
    /// Unilateral contacts made or lost between consecutive accepted step
    /// ends (the contact signature's changed bits; a contact that opens
    /// and closes again within one step is not counted, but such a step
    /// is refined by the exponential integrator).
    #[serde(default)]
    pub contact_switches: u64,
    /// Switches of the semi-active valves' laws (the signature's bits that
    /// are not contacts, [`crate::Assembly::contact_bits`]) between
    /// consecutive accepted step ends. The exponential integrator does not
    /// refine a step for them (the valve state follows its command through
    /// a lag, so a switch is a kink of its rate, left to the error
    /// control). 0 (not written) without a controller.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub valve_switches: u64,
}

fn is_zero(n: &u64) -> bool {
    *n == 0
}

/// The divergence test shared by the integrators: the first state of `y`
/// at time `t` (s) that is non-finite or above `bound` in magnitude, as
/// [`crate::RunError::Diverged`] named by `name`.
pub(crate) fn check_bounded(
    t: f64,
    y: &[f64],
    bound: f64,
    name: impl Fn(usize) -> String,
) -> Result<(), crate::error::RunError> {
    match y.iter().position(|v| !v.is_finite() || v.abs() > bound) {
        Some(i) => {
            Err(crate::error::RunError::Diverged { t_s: t, state: name(i), value: y[i], hint: String::new() })
        }
        None => Ok(()),
    }
}
