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
pub mod law;
pub mod suspension_seat;

pub use bekker_tyre::BekkerTyre;
pub use elastoplastic_soil::ElastoplasticSoil;
pub use hydraulic::HydraulicMount;
pub use hydro_pneumatic::HydroPneumatic;
pub use kelvin_voigt::{KelvinVoigt, TorsionalKelvinVoigt};
pub use law::{ForceLaw, LevelDependence};
pub use suspension_seat::{EndStop, SuspensionSeat};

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

/// Partial derivatives of an element's force and internal-state rates at a
/// state (the element's contribution to the analytic Jacobian).
///
/// Kinematic partials are ordered `(w_U, w_U', w_L, w_L')`; force partials
/// are in N/m, N s/m (translational) or N m/rad, N m s/rad (torsional), and
/// N per state unit for the internal states; rate partials are in
/// (state unit/s) per unit of the variable. Entries beyond
/// [`Element::n_states`] are zero.
///
/// Where a law is not differentiable the value used is stated by the
/// element's `jacobian` method: `|v|*v` is differentiable everywhere
/// (derivative `2|v|`, 0 at v = 0); `|v|^beta*sign(v)` with beta < 1 has an
/// unbounded derivative at v = 0, where 0 is used; the unilateral soil and
/// the Bekker contact use the in-contact branch where the force is strictly
/// compressive (soil: `k_sp*(Delta - s) >= 0`; Bekker: `s > 0`) and the
/// lifted-off branch (zero force partials) otherwise, exactly as the force
/// laws pick their branch.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ElementJacobian {
    /// dF/d(w_U, w_U', w_L, w_L').
    pub force_kin: [f64; 4],
    /// dF/d(e_0, e_1).
    pub force_states: [f64; 2],
    /// d(e_i')/d(w_U, w_U', w_L, w_L') for i = 0, 1.
    pub rates_kin: [[f64; 4]; 2],
    /// d(e_i')/d(e_k) for i, k = 0, 1.
    pub rates_states: [[f64; 2]; 2],
}

impl ElementJacobian {
    /// A linear spring-dashpot law `F = k*delta + c*delta_dot`.
    pub fn spring_damper(k: f64, c: f64) -> Self {
        Self { force_kin: [-k, -c, k, c], ..Default::default() }
    }

    /// Quasi-static stiffness dF/d(delta) with the internal states at rest
    /// (their rates held at zero), N/m or N m/rad: `F_wL - F_e*R_e^-1*R_wL`
    /// with the upper point held fixed. Falls back to `F_wL` when the state
    /// block is singular.
    pub fn static_stiffness(&self, n_states: usize) -> f64 {
        let fd = self.force_kin[2];
        match n_states {
            1 => {
                let r = self.rates_states[0][0];
                if r != 0.0 && r.is_finite() {
                    fd - self.force_states[0] * self.rates_kin[0][2] / r
                } else {
                    fd
                }
            }
            2 => {
                let [[a, b], [c, d]] = self.rates_states;
                let det = a * d - b * c;
                if det == 0.0 || !det.is_finite() {
                    return fd;
                }
                let (r0, r1) = (self.rates_kin[0][2], self.rates_kin[1][2]);
                // x = R_e^-1 * R_wL
                let x0 = (d * r0 - b * r1) / det;
                let x1 = (-c * r0 + a * r1) / det;
                fd - self.force_states[0] * x0 - self.force_states[1] * x1
            }
            _ => fd,
        }
    }
}

/// How the amplitude-dependent damping laws (`c_h*|v|*v`,
/// `c_beta*|v|^beta*sign(v)`) are linearised.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Linearisation {
    /// The tangent: the exact derivative at the state (at rest the
    /// quadratic dampers contribute nothing).
    #[default]
    Tangent,
    /// Statistical (equivalent) linearisation for a zero-mean Gaussian
    /// velocity of r.m.s. `velocity_rms_m_per_s` (m/s) across every such
    /// damper: the derivative is replaced by its expectation,
    /// `c_eq = E[d/dv(c*|v|^beta*sign(v))] = beta*c*sigma^(beta-1)*2^((beta-1)/2)*Gamma(beta/2)/sqrt(pi)`
    /// ([`gaussian_equivalent_damping`]; `c*sigma*sqrt(8/pi)` for beta = 2).
    Statistical {
        /// Velocity r.m.s. sigma, m/s (>= 0; 0 gives the tangent at rest).
        velocity_rms_m_per_s: f64,
    },
    /// Statistical linearisation of one element at its own response level
    /// (normally measured in a time-domain run, `ridelab modes
    /// --linearise-at RUN.json`): the velocity dampers as in
    /// [`Linearisation::Statistical`] with this element's relative-velocity
    /// r.m.s., and a unilateral contact (Bekker tyre; soil with `unilateral`)
    /// with its contact stiffness `k` replaced by `E[dF/ds] = k*P(s > 0)`,
    /// the Gaussian equivalent of `F = k*max(s, 0)` for a compression `s`
    /// of mean mu and standard deviation sigma, `P(s > 0) = Phi(mu/sigma)`
    /// ([`gaussian_contact_probability`]). For the Bekker law
    /// `K_B*s^n` with `n != 1` the tangent at the static sinkage is scaled by
    /// the same probability (exact for n = 1; the preset has n = 1.01).
    Gaussian {
        /// r.m.s. of the compression rate across the element, m/s (>= 0).
        velocity_rms_m_per_s: f64,
        /// Probability that a unilateral contact is closed, 0..1 (1: the tangent).
        contact_probability: f64,
    },
}

impl Linearisation {
    /// The velocity r.m.s. the dampers are linearised at (None: the tangent).
    pub fn velocity_rms_m_per_s(&self) -> Option<f64> {
        match *self {
            Linearisation::Tangent => None,
            Linearisation::Statistical { velocity_rms_m_per_s: s }
            | Linearisation::Gaussian { velocity_rms_m_per_s: s, .. } => Some(s),
        }
    }

    /// The factor on a unilateral contact's tangent stiffness, 0..1.
    pub fn contact_probability(&self) -> f64 {
        match *self {
            Linearisation::Gaussian { contact_probability: p, .. } => p,
            _ => 1.0,
        }
    }
}

/// The linearisation of every connection: one for all, or one per
/// connection (in [`crate::Assembly::connections`] order).
#[derive(Debug, Clone, PartialEq)]
pub enum Linearisations {
    /// The same linearisation for every connection.
    Uniform(Linearisation),
    /// One per connection, in connection order (missing entries: the tangent).
    PerConnection(Vec<Linearisation>),
}

impl Linearisations {
    /// The linearisation of connection `ci`.
    pub fn get(&self, ci: usize) -> Linearisation {
        match self {
            Linearisations::Uniform(l) => *l,
            Linearisations::PerConnection(v) => v.get(ci).copied().unwrap_or_default(),
        }
    }
}

impl From<Linearisation> for Linearisations {
    fn from(l: Linearisation) -> Self {
        Linearisations::Uniform(l)
    }
}

impl From<&Linearisations> for Linearisations {
    fn from(l: &Linearisations) -> Self {
        l.clone()
    }
}

/// `P(s > 0) = Phi(mu/sigma)` for a Gaussian compression `s` of mean
/// `mean` and standard deviation `std` (both m; `std = 0` gives 1 for
/// `mean > 0` and 0 otherwise): the fraction of time a unilateral contact
/// carries load under the Gaussian assumption.
pub fn gaussian_contact_probability(mean: f64, std: f64) -> f64 {
    if !(std > 0.0) {
        return if mean > 0.0 { 1.0 } else { 0.0 };
    }
    0.5 * libm::erfc(-mean / (std * std::f64::consts::SQRT_2))
}

/// Equivalent linear damping (N s/m) of the law `c*|v|^beta*sign(v)` for a
/// zero-mean Gaussian velocity of r.m.s. `sigma` (m/s):
/// `beta*c*sigma^(beta-1)*2^((beta-1)/2)*Gamma(beta/2)/sqrt(pi)`
/// (the expectation of the derivative, which equals the Booton/Caughey
/// least-squares coefficient `E[F*v]/sigma^2` by Gaussian integration by
/// parts). For `sigma = 0` the tangent at v = 0 is returned (0 for beta > 1,
/// `c` for beta = 1, 0 where it is unbounded, beta < 1).
pub fn gaussian_equivalent_damping(c: f64, beta: f64, sigma: f64) -> f64 {
    if !(sigma > 0.0) {
        return if beta == 1.0 { c } else { 0.0 };
    }
    if beta == 2.0 {
        return c * sigma * (8.0 / std::f64::consts::PI).sqrt();
    }
    beta * c * sigma.powf(beta - 1.0) * 2f64.powf((beta - 1.0) / 2.0) * libm::tgamma(beta / 2.0)
        / std::f64::consts::PI.sqrt()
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
    /// Suspension seat: spring, compression/rebound damping, smoothed friction, end stops.
    SuspensionSeat(SuspensionSeat),
}

/// `match` over every law of [`Element`], binding its parameters to `$e`:
/// the one place that lists the laws (with the enum itself). A law missing
/// here does not compile.
macro_rules! dispatch {
    ($self:expr, $e:ident => $body:expr) => {
        match $self {
            Element::KelvinVoigt($e) => $body,
            Element::TorsionalKelvinVoigt($e) => $body,
            Element::HydroPneumatic($e) => $body,
            Element::HydraulicMount($e) => $body,
            Element::ElastoplasticSoil($e) => $body,
            Element::BekkerTyre($e) => $body,
            Element::SuspensionSeat($e) => $body,
        }
    };
}

/// Warnings for a law's parameters outside their plausible ranges
/// ([`ForceLaw::RANGES`]), each starting with `place`.
fn implausible_of<L: ForceLaw>(e: &L, place: &str) -> Vec<String> {
    crate::plausible::outside(L::RANGES, e, place)
}

/// The kind name of a law's parameters (its [`ForceLaw::KIND`]).
fn kind_of<L: ForceLaw>(_: &L) -> &'static str {
    L::KIND
}

/// The internal-state names of a law's parameters (its [`ForceLaw::STATE_NAMES`]).
fn state_names_of<L: ForceLaw>(_: &L) -> &'static [(&'static str, &'static str)] {
    L::STATE_NAMES
}

impl Element {
    /// Number of internal states the element owns.
    pub fn n_states(&self) -> usize {
        self.state_names().len()
    }

    /// Names and units of the internal states, in state order.
    pub fn state_names(&self) -> &'static [(&'static str, &'static str)] {
        dispatch!(self, e => state_names_of(e))
    }

    /// A contact that cannot pull ([`ForceLaw::is_unilateral_contact`]).
    pub fn is_unilateral_contact(&self) -> bool {
        dispatch!(self, e => e.is_unilateral_contact())
    }

    /// Translational or torsional.
    pub fn motion(&self) -> Motion {
        dispatch!(self, e => ForceLaw::motion(e))
    }

    /// Short kind name as in the vehicle file.
    pub fn kind_name(&self) -> &'static str {
        dispatch!(self, e => kind_of(e))
    }

    /// Checks the parameters; the message names the offending key.
    pub fn validate(&self) -> Result<(), String> {
        dispatch!(self, e => ForceLaw::validate(e))
    }

    /// A warning for each parameter outside its plausible range (the law's
    /// `PLAUSIBLE`), each starting with `place`; empty when all are plausible.
    pub fn implausible(&self, place: &str) -> Vec<String> {
        dispatch!(self, e => implausible_of(e, place))
    }

    /// Force (positive in compression) and internal-state derivatives.
    ///
    /// `states` and `rates` have length [`Element::n_states`]. Does not allocate.
    #[inline(always)]
    pub fn force(&self, k: &Kinematics, states: &[f64], rates: &mut [f64]) -> f64 {
        dispatch!(self, e => ForceLaw::force(e, k, states, rates))
    }

    /// Partial derivatives of the force and the internal-state rates at
    /// kinematics `k` and internal states `states` (see [`ElementJacobian`]
    /// for the order, units and the one-sided values at non-smooth points).
    pub fn jacobian(&self, k: &Kinematics, states: &[f64]) -> ElementJacobian {
        self.jacobian_with(k, states, Linearisation::Tangent)
    }

    /// As [`Element::jacobian`], with the amplitude-dependent dampers
    /// linearised by `lin`.
    pub fn jacobian_with(&self, k: &Kinematics, states: &[f64], lin: Linearisation) -> ElementJacobian {
        dispatch!(self, e => ForceLaw::jacobian_with(e, k, states, lin))
    }

    /// A starting guess of the internal states for the static-equilibrium
    /// Newton iteration, given the connection's kinematics at rest.
    pub fn initial_states(&self, k: &Kinematics, states: &mut [f64]) {
        dispatch!(self, e => ForceLaw::initial_states(e, k, states))
    }

    /// Linear in kinematics and states ([`ForceLaw::is_linear`]).
    pub fn is_linear(&self) -> bool {
        dispatch!(self, e => e.is_linear())
    }

    /// How the linearisation depends on a run's response level ([`ForceLaw::level_dependence`]).
    pub fn level_dependence(&self) -> LevelDependence {
        dispatch!(self, e => e.level_dependence())
    }

    /// A linear damper on the lower end's velocity ([`ForceLaw::ground_damper_n_s_per_m`]).
    pub fn ground_damper_n_s_per_m(&self) -> Option<f64> {
        dispatch!(self, e => e.ground_damper_n_s_per_m())
    }

    /// The stiffness of a linear spring without states ([`ForceLaw::linear_spring_stiffness`]).
    pub fn linear_spring_stiffness(&self) -> Option<f64> {
        dispatch!(self, e => e.linear_spring_stiffness())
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
