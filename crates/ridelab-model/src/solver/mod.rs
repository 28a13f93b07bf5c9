//! Time integration.
//!
//! Two integrators, chosen per run by [`Integrator`]:
//!
//! - [`exprk`] (the default): explicit exponential Runge-Kutta at a fixed
//!   step for `z' = A_b z + N_b(t, z)`. [`split`] writes a model in that
//!   form: `A_b` is the analytic Jacobian at the static equilibrium with
//!   the unilateral contacts of set `b` closed and the others lifted (one
//!   branch per contact set, up to 4 contacts), augmented by each rotating
//!   eccentric's (cos, sin) rotation block so that the harmonic load is
//!   integrated exactly; `N_b` is the rest (terrain input, the nonlinear
//!   contact and mount laws). A step uses the branch of the contacts'
//!   state at its start; a step within which a contact is made or lost is
//!   retaken as two half steps, recursively (at most
//!   [`exprk::DEFAULT_REFINE_LEVELS`] times by default). The stiff
//!   first-order internal states (soil Kelvin-Voigt relaxation near -8.8e3
//!   1/s, tyre nodes near -4.1e2 1/s, -1.25e2 1/s in the air) are in `A_b`
//!   and integrated exactly, so the step is set by accuracy. Scheme:
//!   Cox-Matthews ETDRK4 (J. Comput. Phys. 176 (2002));
//!   Hochbruck-Ostermann's stiff-order-4 method (SIAM J. Numer. Anal. 43
//!   (2005)) and ETD2RK are also there. The phi-functions come from
//!   [`phi`] (scaling and modified squaring, once per run, branch and
//!   level, at the branch's first visit); the per-step products use [`dense`]. Step: the sample
//!   interval times a power of two (samples inside a step from its
//!   continuous extension) or divided by an integer; default
//!   [`DEFAULT_EXPONENTIAL_STEP_S`]. No error estimate beyond the contact
//!   refinement: the default step comes from the work-precision study in
//!   `docs/performance.md`. It suits models whose nonlinear remainder is
//!   not stiff about the branch's linearisation; one that is would show as
//!   divergence ([`crate::error::RunError::Diverged`], time and state
//!   named) and want DOPRI5.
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

pub use dopri5::{integrate, Dopri5Options, Stepping};

/// Which integrator a run uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Integrator {
    /// Explicit Dormand-Prince 5(4), adaptive (or fixed) per the run's stepping.
    Dopri5,
    /// Exponential Runge-Kutta ([`exprk`], Cox-Matthews ETDRK4) on the
    /// linearisation at the static equilibrium ([`split`]), harmonic loads
    /// exact, fixed step: the sample interval times the largest power of two,
    /// or divided by the smallest integer, that brings it to or below
    /// `max_step_s` (s) ([`exprk::step_grid`]).
    Exponential {
        /// Largest step, s (> 0).
        max_step_s: f64,
        /// Halvings of a step across which a unilateral contact is made or
        /// lost ([`exprk::ExpRkOptions::refine_levels`]; 0: none).
        refine_levels: u32,
    },
}

/// The default largest step of [`Integrator::Exponential`], s: 1/256 s,
/// two sample intervals at 512 Hz (the sample between from the step's
/// continuous extension), refined at contact switches
/// ([`exprk::DEFAULT_REFINE_LEVELS`]). Chosen from the work-precision study
/// in `docs/performance.md`: over 60 s the weighted r.m.s. of all five
/// mounts of the preset is within 2e-5 relative of a tight DOPRI5
/// reference (target 1e-4; 1/512 s gives 3e-6 at 1.4-1.5x the time,
/// 1/128 s misses the target on `pi`).
pub const DEFAULT_EXPONENTIAL_STEP_S: f64 = 1.0 / 256.0;

impl Default for Integrator {
    fn default() -> Self {
        Integrator::Exponential {
            max_step_s: DEFAULT_EXPONENTIAL_STEP_S,
            refine_levels: exprk::DEFAULT_REFINE_LEVELS,
        }
    }
}

/// A first-order system `y' = f(t, y)`.
pub trait OdeSystem {
    /// Length of the state vector.
    fn state_len(&self) -> usize;
    /// Writes `f(t, y)` into `dy`. Must not allocate.
    fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64]);
    /// A readable name for state `i` (for error messages).
    fn state_name(&self, i: usize) -> String {
        format!("y[{i}]")
    }
}

/// Counters of one integration.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct SolverStats {
    /// Steps attempted (accepted + rejected).
    pub steps: u64,
    /// Steps accepted.
    pub accepted: u64,
    /// Steps rejected by the error test.
    pub rejected: u64,
    /// Right-hand-side evaluations by the integrator (dense-output samples excluded).
    pub rhs_evaluations: u64,
    /// Exponential integrator: linear parts (contact-set branches) whose
    /// weights were computed, each at its first visit (0 for DOPRI5).
    pub linear_parts: u64,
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
