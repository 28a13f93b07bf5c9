//! Lumped-parameter vertical ride models for ridelab.
//!
//! A vehicle is a set of rigid bodies, each with a mass, a pitch and a roll
//! inertia and any subset of the DOFs heave `z`, pitch `phi`, roll `theta`,
//! joined by force elements between body points, body rotations and terrain
//! points. The engine knows nothing about rollers: the paper's roller is the
//! preset [`presets::jiao2020`], a quarter car is another vehicle file.
//!
//! # Conventions (docs/model-jiao2020.md section 1)
//! - SI units (m, kg, s, N, rad); small angles.
//! - Axes: x forward (direction of travel), y left, z up; pitch `phi` about
//!   +y, roll `theta` about +x.
//! - A body point at `(x, y)` from the CG moves vertically by
//!   `w = z - x*phi + y*theta`; an upward force F there gives the generalized
//!   forces `Q_z = F`, `Q_phi = -x*F`, `Q_theta = y*F`.
//! - Coordinates are absolute displacements from the unloaded (gravity-free)
//!   configuration; gravity acts on every body; runs start from static
//!   equilibrium.
//! - A connection joins an upper point U to a lower point L (a body point or
//!   the terrain). Its compression is `delta = w_L - w_U`; the element force
//!   F is positive in compression and acts `+F` on U, `-F` on L. Torsional
//!   connections do the same with angles and a moment.
//!
//! # Data flow
//! [`vehicle::VehicleFile`] (TOML or a preset) -> [`assembly::Assembly`]
//! (flat arrays; the right-hand side) -> [`equilibrium`] -> [`run::simulate`]
//! (integration with [`solver`], sampled [`run::RunOutput`]).
#![deny(missing_docs)]
// `!(x > 0.0)` is used on purpose: it rejects NaN along with non-positive values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod assembly;
pub mod compression;
pub mod control;
pub mod elements;
pub mod equilibrium;
pub mod error;
pub mod frf;
pub mod linearise;
pub mod loads;
pub mod modal;
pub mod plausible;
pub mod presets;
pub mod published;
pub mod run;
pub mod solver;
#[cfg(any(test, feature = "test-support"))]
pub mod test_support;
pub mod vehicle;

pub use assembly::{Assembly, Inputs};
pub use error::{RunError, VehicleError};
pub use run::{simulate, simulate_into, AssemblyOde, Recorder, RunConfig, RunOutput, RunSummary, SampleSink};
pub use vehicle::VehicleFile;

/// Keeps faer's dense decompositions and products (equilibrium,
/// linearisations, the integrators' set-up) on the calling thread. A run is
/// single-threaded by design (studies run several at once); faer's default
/// would start a rayon pool on first use (threads a short run then waits
/// for). Programs call this once at start; it sets faer's global
/// parallelism.
pub fn single_threaded_linear_algebra() {
    faer::set_global_parallelism(faer::Par::Seq);
}
