//! Terrain for ridelab: two-track elevation profiles that the ride models
//! drive over, read from CSV or generated from a roughness spectrum.
//!
//! # Conventions
//! - Distance `x` along the track in metres (m), increasing in the direction
//!   of travel. Elevation in metres, positive up.
//! - Two tracks, [`Track::Left`] and [`Track::Right`] (y > 0 is left).
//! - Between samples a profile is interpolated linearly; it is never
//!   extrapolated: a look-up outside the sampled range is an error that a run
//!   checks before it starts ([`Profile::check_covers`]).
//! - Spatial frequency `n` in **cycles per metre** (cycle/m, wavelength
//!   `1/n` m), never rad/m (`Omega = 2 pi n`).
//! - Roughness spectra are **one-sided displacement PSDs** `G_d(n)` in m^3
//!   (m^2 per cycle/m), as in ISO 8608: the elevation variance is
//!   `integral_0^inf G_d(n) dn` (m^2). A PSD per rad/m would be
//!   `G_d(n)/(2 pi)`.
//! - Generated profiles are sampled at `x = i*dx`, `i` integer, and the
//!   elevation at a sample depends only on the [`TerrainSpec`] and `i`,
//!   never on the requested range ([`synthesis`]); a run reads them block
//!   by block as it advances ([`Window`], [`Terrain`]), in memory that does
//!   not depend on its length.
#![deny(missing_docs)]

pub mod check;
pub mod coherence;
pub mod error;
pub mod profile;
pub mod spec;
pub mod spec_parse;
pub mod spectrum;
pub mod synthesis;
pub mod terrain;
pub mod window;

pub use coherence::Coherence;
pub use error::TerrainError;
pub use profile::{Profile, Track};
pub use spec::{Roughness, TerrainSpec};
pub use spectrum::{Band, IsoClass, PowerLawPsd};
pub use synthesis::generate;
pub use terrain::Terrain;
pub use window::Window;
