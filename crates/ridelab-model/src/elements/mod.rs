//! Force elements: one module per force law.
//!
//! Every element acts on one connection between an upper point U and a
//! lower point L (see the crate docs for the sign conventions). It is given
//! the displacements and velocities of both points in a [`Kinematics`] and
//! returns the force `F` (N, or N m for torsional connections), positive in
//! compression, that acts `+F` on U and `-F` on L. Elements with internal
//! states own them: they read their slice of the state vector and write the
//! time derivatives of those states.

pub mod bekker_tyre;
pub mod elastoplastic_soil;
pub mod hydraulic;
pub mod hydro_pneumatic;
pub mod kelvin_voigt;

pub use bekker_tyre::BekkerTyre;
pub use elastoplastic_soil::ElastoplasticSoil;
pub use hydraulic::HydraulicMount;
pub use hydro_pneumatic::HydroPneumatic;
pub use kelvin_voigt::{KelvinVoigt, TorsionalKelvinVoigt};

/// Displacements and velocities of the two points of a connection.
///
/// For a translational connection these are vertical displacements (m) and
/// velocities (m/s); for a torsional connection angles (rad) and angular
/// velocities (rad/s).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Kinematics {
    /// Displacement of the upper point U.
    pub w_upper: f64,
    /// Velocity of the upper point U.
    pub w_upper_dot: f64,
    /// Displacement of the lower point L (terrain elevation for a ground point).
    pub w_lower: f64,
    /// Velocity of the lower point L.
    pub w_lower_dot: f64,
}

impl Kinematics {
    /// Compression `delta = w_L - w_U` (positive when the points approach).
    #[inline]
    pub fn delta(&self) -> f64 {
        self.w_lower - self.w_upper
    }
    /// Compression rate `delta_dot = w_L' - w_U'`.
    #[inline]
    pub fn delta_dot(&self) -> f64 {
        self.w_lower_dot - self.w_upper_dot
    }
}

/// Whether an element acts along the vertical (translational) or about an
/// axis (torsional). A torsional element must join two rotations.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Motion {
    /// Vertical force between two points.
    Translational,
    /// Moment between two rotations.
    Torsional,
}

/// A force element with its parameters, as it appears in a vehicle file
/// (`kind = "..."`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Element {
    /// Linear spring and dashpot in parallel.
    KelvinVoigt(KelvinVoigt),
    /// Torsional linear spring and dashpot in parallel.
    TorsionalKelvinVoigt(TorsionalKelvinVoigt),
    /// Hydro-pneumatic (or, with `c_h = 0`, pneumatic) mount with surge-pipe mass.
    HydroPneumatic(HydroPneumatic),
    /// Rubber spring with linear and quadratic orifice damping.
    HydraulicMount(HydraulicMount),
    /// Elastoplastic soil: plastic spring in series with a Kelvin-Voigt element.
    ElastoplasticSoil(ElastoplasticSoil),
    /// Tyre (Kelvin-Voigt) on Bekker soil through a massless contact node.
    BekkerTyre(BekkerTyre),
}

impl Element {
    /// Number of internal states the element owns.
    pub fn n_states(&self) -> usize {
        match self {
            Element::HydroPneumatic(_) => 2,
            Element::ElastoplasticSoil(_) | Element::BekkerTyre(_) => 1,
            _ => 0,
        }
    }

    /// Names and units of the internal states, in state order.
    pub fn state_names(&self) -> &'static [(&'static str, &'static str)] {
        match self {
            Element::HydroPneumatic(_) => hydro_pneumatic::STATE_NAMES,
            Element::ElastoplasticSoil(_) => elastoplastic_soil::STATE_NAMES,
            Element::BekkerTyre(_) => bekker_tyre::STATE_NAMES,
            _ => &[],
        }
    }

    /// Translational or torsional.
    pub fn motion(&self) -> Motion {
        match self {
            Element::TorsionalKelvinVoigt(_) => Motion::Torsional,
            _ => Motion::Translational,
        }
    }

    /// Short kind name as in the vehicle file.
    pub fn kind_name(&self) -> &'static str {
        match self {
            Element::KelvinVoigt(_) => "kelvin_voigt",
            Element::TorsionalKelvinVoigt(_) => "torsional_kelvin_voigt",
            Element::HydroPneumatic(_) => "hydro_pneumatic",
            Element::HydraulicMount(_) => "hydraulic_mount",
            Element::ElastoplasticSoil(_) => "elastoplastic_soil",
            Element::BekkerTyre(_) => "bekker_tyre",
        }
    }

    /// Checks the parameters; the message names the offending key.
    pub fn validate(&self) -> Result<(), String> {
        match self {
            Element::KelvinVoigt(e) => e.validate(),
            Element::TorsionalKelvinVoigt(e) => e.validate(),
            Element::HydroPneumatic(e) => e.validate(),
            Element::HydraulicMount(e) => e.validate(),
            Element::ElastoplasticSoil(e) => e.validate(),
            Element::BekkerTyre(e) => e.validate(),
        }
    }

    /// Force (positive in compression) and internal-state derivatives.
    ///
    /// `states` and `rates` have length [`Element::n_states`]. Does not allocate.
    #[inline]
    pub fn force(&self, k: &Kinematics, states: &[f64], rates: &mut [f64]) -> f64 {
        match self {
            Element::KelvinVoigt(e) => e.force(k),
            Element::TorsionalKelvinVoigt(e) => e.moment(k),
            Element::HydroPneumatic(e) => e.force(k, states, rates),
            Element::HydraulicMount(e) => e.force(k),
            Element::ElastoplasticSoil(e) => e.force(k, states, rates),
            Element::BekkerTyre(e) => e.force(k, states, rates),
        }
    }

    /// A starting guess of the internal states for the static-equilibrium
    /// Newton iteration, given the connection's kinematics at rest.
    pub fn initial_states(&self, k: &Kinematics, states: &mut [f64]) {
        match self {
            Element::HydroPneumatic(_) => {
                states[0] = k.delta();
                states[1] = 0.0;
            }
            Element::ElastoplasticSoil(e) => states[0] = e.static_kv_compression(k.delta()),
            Element::BekkerTyre(e) => states[0] = e.initial_node(k),
            _ => {}
        }
    }
}

/// Checks that a parameter is finite and non-negative.
pub(crate) fn non_negative(name: &str, v: f64) -> Result<(), String> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(format!("`{name}` must be finite and >= 0, got {v}"))
    }
}

/// Checks that a parameter is finite and strictly positive.
pub(crate) fn positive(name: &str, v: f64) -> Result<(), String> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(format!("`{name}` must be finite and > 0, got {v}"))
    }
}
