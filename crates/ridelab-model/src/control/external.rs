//! An outside input of a run: a value set from outside the run (an FMU's
//! input, `ridelab-fmi`) while the run integrates on another thread
//! ([`crate::run::Stepper`]): a valve's command, read by the valve in
//! place of its law's command, or a load's gate ([`crate::assembly::Load::gate`],
//! the eccentric on or off).
//!
//! The value has two cells, shared between the run and the code that sets
//! it (an `Arc` of two f64s' bits, read and written atomically): the value
//! the run reads ([`ExternalCommand::get`]) and the value set from outside
//! ([`ExternalCommand::set`]), which the run takes over
//! ([`ExternalCommand::apply`]) at a time its integrator lands on exactly
//! (the communication point where it was set: [`crate::run::Stepper`]). So
//! a value set while the run is held inside an integrator step does not
//! leak into the part of the step before the point, and a step retaken
//! to end there still reads the old value. A valve keeps its dynamics:
//! its state follows the outside command with its time constant, and the
//! command is clipped to the valve's limits `[c_min, c_max]`.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

/// The two cells: what the run reads, and what was set from outside.
#[derive(Debug)]
struct Cells {
    now: AtomicU64,
    next: AtomicU64,
}

/// A value set from outside, in the input's unit (N s^2/m^2 for
/// `orifice_damping_n_s2_per_m2`, N s/m for `damping_n_s_per_m`, 1 or 0
/// for a load's gate).
#[derive(Debug, Clone)]
pub struct ExternalCommand(Arc<Cells>);

impl ExternalCommand {
    /// A source holding `value` (the input's unit), read by the run from its start.
    pub fn new(value: f64) -> Self {
        let bits = value.to_bits();
        Self(Arc::new(Cells { now: AtomicU64::new(bits), next: AtomicU64::new(bits) }))
    }

    /// Sets the value (the input's unit); the run reads it once it is
    /// applied ([`Self::apply`]: by [`crate::run::Stepper`] at the
    /// communication point where it was set).
    pub fn set(&self, value: f64) {
        self.0.next.store(value.to_bits(), Ordering::Relaxed);
    }

    /// The value the run reads now (the input's unit).
    #[inline]
    pub fn get(&self) -> f64 {
        f64::from_bits(self.0.now.load(Ordering::Relaxed))
    }

    /// The value last set ([`Self::set`]), applied or not.
    pub fn value_set(&self) -> f64 {
        f64::from_bits(self.0.next.load(Ordering::Relaxed))
    }

    /// Whether a value was set that the run does not read yet.
    pub fn pending(&self) -> bool {
        self.0.next.load(Ordering::Relaxed) != self.0.now.load(Ordering::Relaxed)
    }

    /// The run takes over the value set; returns whether the value it
    /// reads changed.
    pub fn apply(&self) -> bool {
        let next = self.0.next.load(Ordering::Relaxed);
        self.0.now.swap(next, Ordering::Relaxed) != next
    }
}

/// Two sources are equal when they are the same source (clones of one).
impl PartialEq for ExternalCommand {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_clone_sees_the_value_set_through_the_other_once_applied() {
        let a = ExternalCommand::new(1.5);
        let b = a.clone();
        b.set(-2.25);
        assert_eq!(a.get(), 1.5);
        assert!(a.pending());
        assert_eq!(a.value_set(), -2.25);
        assert!(a.apply());
        assert_eq!(a.get(), -2.25);
        assert!(!b.pending());
        assert!(!b.apply(), "applying the same value again changes nothing");
        assert_eq!(a, b);
        assert_ne!(a, ExternalCommand::new(-2.25));
    }
}
