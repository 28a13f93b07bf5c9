//! Terrain for ridelab: two-track elevation profiles that the ride models
//! drive over.
//!
//! # Conventions
//! - Distance `x` along the track in metres (m), increasing in the direction
//!   of travel. Elevation in metres, positive up.
//! - Two tracks, [`Track::Left`] and [`Track::Right`] (y > 0 is left).
//! - Between samples a profile is interpolated linearly; it is never
//!   extrapolated: a look-up outside the sampled range is an error that a run
//!   checks before it starts ([`Profile::check_covers`]).
#![deny(missing_docs)]

pub mod error;
pub mod profile;

pub use error::TerrainError;
pub use profile::{Profile, Track};
