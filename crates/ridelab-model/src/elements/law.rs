//! [`ForceLaw`]: what every force law tells the engine. Each law's file
//! implements it for its parameters struct; [`super::Element`] dispatches
//! to it in one exhaustive place (the `dispatch!` macro in the module),
//! so adding a law is its file, its variant of `Element` and its line in
//! `dispatch!`, and the compiler asks for every decision below.

use super::{ElementJacobian, Kinematics, Linearisation, Motion};

/// How a law's statistical linearisation depends on a run's response
/// level (`--linearise-at`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LevelDependence {
    /// An amplitude-dependent damper: linearised at its relative-velocity r.m.s.
    pub velocity: bool,
    /// A unilateral contact: its stiffness scaled by its contact probability.
    pub contact: bool,
}

/// A force law between the two points (or rotations) of a connection.
pub trait ForceLaw: Sized + 'static {
    /// The `kind` of the law in vehicle files.
    const KIND: &'static str;
    /// Names and units of the internal states, in state order (empty: none).
    const STATE_NAMES: &'static [(&'static str, &'static str)];
    /// The plausible range of each physical parameter (the law's
    /// `PLAUSIBLE`, stated beside its parameters struct; [`crate::plausible`]).
    const RANGES: &'static [crate::plausible::Plausible<Self>];

    /// Translational (a vertical force) or torsional (a moment).
    fn motion(&self) -> Motion;
    /// Checks the parameters; the message names the offending key.
    fn validate(&self) -> Result<(), String>;
    /// Force (positive in compression; N or N m) and the internal states'
    /// rates into `rates`. Must not allocate.
    fn force(&self, k: &Kinematics, states: &[f64], rates: &mut [f64]) -> f64;
    /// Partial derivatives of the force and the internal-state rates
    /// ([`ElementJacobian`]), with the amplitude-dependent terms linearised
    /// by `lin`.
    fn jacobian_with(&self, k: &Kinematics, states: &[f64], lin: Linearisation) -> ElementJacobian;
    /// A starting guess of the internal states for the static equilibrium,
    /// given the connection's kinematics at rest.
    fn initial_states(&self, k: &Kinematics, states: &mut [f64]);
    /// A contact that cannot pull: its force law switches branch where the
    /// force reaches zero, and it is in contact exactly when the force is
    /// positive (the exponential integrator's branches, the switch count).
    fn is_unilateral_contact(&self) -> bool;
    /// Linear in the kinematics and the internal states (between two bodies
    /// such a connection is all in the integrator's linear part).
    fn is_linear(&self) -> bool;
    /// How its linearisation depends on a run's response level.
    fn level_dependence(&self) -> LevelDependence;
    /// A linear damper (N s/m) that acts on the lower end's velocity
    /// directly, so that at a ground end the exponential integrator takes
    /// it in the shifted velocity `q' - G(t)` (Kelvin-Voigt laws); None
    /// for laws whose damping passes through internal states or is
    /// nonlinear.
    fn ground_damper_n_s_per_m(&self) -> Option<f64>;
    /// The stiffness of a linear spring without internal states (for the
    /// stored energy of a linear model); None otherwise.
    fn linear_spring_stiffness(&self) -> Option<f64>;
}

#[cfg(test)]
mod tests {
    use crate::elements::Element;

    /// Every law's `KIND` is the `kind` its vehicle-file form carries (the
    /// enum's serde tag), for every law the preset uses in any variant.
    #[test]
    fn each_laws_kind_is_its_file_tag() {
        let v = crate::presets::by_name("jiao2020").unwrap();
        let mut elements: Vec<&Element> = v.connections.iter().map(|c| &c.element).collect();
        for variant in v.mounts.iter().chain(&v.seats).flat_map(|m| m.variants.values()) {
            elements.extend(variant.elements.values());
        }
        let mut seen = std::collections::BTreeSet::new();
        for e in elements {
            let tag = serde_json::to_value(e).unwrap()["kind"].as_str().unwrap().to_string();
            assert_eq!(tag, e.kind_name());
            assert_eq!(e.n_states(), e.state_names().len());
            seen.insert(tag);
        }
        // All seven laws appear in the preset (the suspension seat in its seat variants).
        assert_eq!(seen.len(), 7, "{seen:?}");
    }
}
