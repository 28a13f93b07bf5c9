//! What a run drives on: a sampled profile held whole (a CSV file, a
//! profile built in code) or a generated one read window by window
//! ([`Window`]). Both answer the same look-ups; a generated terrain gives
//! the same numbers either way, bit for bit.

use crate::window::Window;
use crate::{Profile, TerrainError, TerrainSpec, Track};
use std::sync::Arc;

/// A run's terrain.
#[derive(Debug, Clone)]
pub enum Terrain {
    /// A profile held whole (shared: a clone does not copy the samples).
    Sampled(Arc<Profile>),
    /// A generated profile whose samples are generated block by block as
    /// they are read; a clone is an empty window over the same generator.
    Windowed(Window),
}

impl From<Profile> for Terrain {
    fn from(p: Profile) -> Self {
        Terrain::Sampled(Arc::new(p))
    }
}

impl Terrain {
    /// The generated terrain of `spec` covering at least `[start_m, end_m]`
    /// (m), read window by window; `spread_m` (m) is how far behind its
    /// latest look-up a run still reads ([`Window::new`]). Flat terrain is a
    /// two-sample zero profile, as [`crate::generate`] gives.
    pub fn generated(
        spec: &TerrainSpec,
        start_m: f64,
        end_m: f64,
        spread_m: f64,
    ) -> Result<Self, TerrainError> {
        Ok(match Window::new(spec, start_m, end_m, spread_m)? {
            Some(w) => Terrain::Windowed(w),
            None => Profile::flat(start_m, end_m)?.into(),
        })
    }

    /// The same terrain with every elevation multiplied by `factor`
    /// (dimensionless, finite; [`Profile::scaled`]): a whole profile is
    /// copied, a window scales the blocks it generates, bit for bit alike.
    pub fn scaled(self, factor: f64) -> Result<Self, TerrainError> {
        Ok(match self {
            Terrain::Sampled(p) => Arc::unwrap_or_clone(p).scaled(factor)?.into(),
            Terrain::Windowed(w) => Terrain::Windowed(w.scaled(factor)?),
        })
    }

    /// Elevation (m) and slope (m/m) of `track` at distance `x` (m)
    /// ([`Profile::elevation_and_slope`]).
    #[inline]
    pub fn elevation_and_slope(&self, track: Track, x: f64) -> (f64, f64) {
        match self {
            Terrain::Sampled(p) => p.elevation_and_slope(track, x),
            Terrain::Windowed(w) => w.elevation_and_slope(track, x),
        }
    }

    /// The linear piece holding `x` (m) ([`Profile::piece`]).
    #[inline]
    pub fn piece(&self, x: f64) -> usize {
        match self {
            Terrain::Sampled(p) => p.piece(x),
            Terrain::Windowed(w) => w.piece(x),
        }
    }

    /// Sampled range `(first, last)` distance, m.
    pub fn range_m(&self) -> (f64, f64) {
        match self {
            Terrain::Sampled(p) => p.range_m(),
            Terrain::Windowed(w) => w.range_m(),
        }
    }

    /// Errors unless the terrain covers `[need_start_m, need_end_m]` (m).
    pub fn check_covers(&self, need_start_m: f64, need_end_m: f64) -> Result<(), TerrainError> {
        match self {
            Terrain::Sampled(p) => p.check_covers(need_start_m, need_end_m),
            Terrain::Windowed(w) => w.check_covers(need_start_m, need_end_m),
        }
    }

    /// Bytes the terrain keeps at most: the samples of a whole profile (24 per
    /// sample), or a window's bound ([`Window::max_bytes`]), whatever the length.
    pub fn max_bytes(&self) -> usize {
        match self {
            Terrain::Sampled(p) => 24 * p.x_m().len(),
            Terrain::Windowed(w) => w.max_bytes(),
        }
    }
}
