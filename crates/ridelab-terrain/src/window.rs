//! A generated profile read window by window: the synthesis blocks
//! ([`Synthesizer::block`]) near the last look-ups are kept, the others are
//! dropped and generated again when they are read again.
//!
//! A [`Window`] answers every look-up of the profile
//! [`crate::generate`] would give for the same specification and range, bit
//! for bit: the same samples (a block alone is the same numbers as within a
//! whole profile), the same sample distances `x = i*dx`, the same segment
//! choice, end values held outside the range and piece numbering
//! ([`crate::Profile::piece`]). Its memory depends on the kernel length `M`
//! only, not on the range: the generator, at most [`KEPT_BLOCKS`] blocks of
//! `M` samples, and one block's working buffers while it is generated
//! ([`bytes_for`]).
//!
//! When a block is generated, the other kept block is cut to the samples at
//! or after the look-up minus [`Window::behind_samples`] (a run's contacts
//! move forward, the rear ones a wheelbase behind the front ones): only the
//! part of the previous block the rear contacts still read stays.
//!
//! The blocks are kept unscaled and the scale factors applied as a sample is
//! read (the same multiplications in the same order as on a whole profile),
//! so that the windows over one generator (its clones: the parallel mounts
//! of `compare`, the calibration runs at other scales, a study's points)
//! share the last block generated instead of generating it each: a window
//! that needs a block first looks in the generator's store, which keeps the
//! newest block only.
//!
//! A window's own cache sits behind a `RefCell`: a window serves one run
//! (one thread); [`Window::clone`] gives an empty window over the same
//! generator and store for another thread.

use crate::spec::TerrainSpec;
use crate::synthesis::{index_range, Synthesizer};
use crate::{TerrainError, Track};
use std::cell::RefCell;
use std::sync::{Arc, Mutex};

/// Most blocks a window keeps (the one the front contacts read and the end of
/// the previous one, for the rear contacts).
pub const KEPT_BLOCKS: usize = 2;

/// Samples kept behind a look-up beyond the contacts' spread when a block is
/// cut (room for an integrator's step back within a step).
pub const BEHIND_MARGIN_SAMPLES: i64 = 1024;

/// A generated profile over `[start, end]` whose samples are generated block
/// by block as they are read.
#[derive(Debug)]
pub struct Window {
    source: Arc<Source>,
    /// Factors every elevation is multiplied by, in order (the spec's scale,
    /// then those of [`Window::scaled`]), as on a whole profile.
    scales: Vec<f64>,
    dx_m: f64,
    /// The index range `i0..=i1` of the profile [`crate::generate`] gives.
    i0: i64,
    i1: i64,
    /// `1/dx`, 1/m, for the index guess.
    inv_dx_per_m: f64,
    /// Samples kept behind a look-up when a block is cut.
    behind: i64,
    /// The blocks this window reads, the last one read first.
    cache: RefCell<Vec<Arc<Block>>>,
}

/// A generator and the newest block it generated, shared by its windows.
#[derive(Debug)]
struct Source {
    synth: Synthesizer,
    newest: Mutex<Option<Arc<Block>>>,
}

/// Unscaled samples of a block (or of the end of one): indices
/// `start .. start + left.len()`.
#[derive(Debug)]
struct Block {
    start: i64,
    left: Vec<f64>,
    right: Vec<f64>,
}

impl Block {
    fn holds(&self, i: i64) -> bool {
        i >= self.start && i < self.start + self.left.len() as i64
    }

    fn get(&self, track: Track, i: i64) -> f64 {
        let k = (i - self.start) as usize;
        match track {
            Track::Left => self.left[k],
            Track::Right => self.right[k],
        }
    }

    /// The samples from index `from` on (a copy; the whole block if `from`
    /// is before it).
    fn from(self: &Arc<Self>, from: i64) -> Arc<Self> {
        let k = (from - self.start).clamp(0, self.left.len() as i64) as usize;
        if k == 0 {
            return self.clone();
        }
        Arc::new(Block {
            start: self.start + k as i64,
            left: self.left[k..].to_vec(),
            right: self.right[k..].to_vec(),
        })
    }
}

impl Clone for Window {
    /// An empty window over the same generator and its store of the newest
    /// block (the samples it reads are the same).
    fn clone(&self) -> Self {
        Window {
            source: self.source.clone(),
            scales: self.scales.clone(),
            cache: RefCell::new(Vec::new()),
            ..*self
        }
    }
}

impl Window {
    /// The window over `spec` covering at least `[start_m, end_m]` (m), the
    /// range [`crate::generate`] would give. `spread_m` (m, >= 0) is how far
    /// behind the latest look-up a run still reads (its contacts' spread):
    /// that much of the previous block is kept. `None` for flat terrain
    /// (nothing to generate).
    pub fn new(
        spec: &TerrainSpec,
        start_m: f64,
        end_m: f64,
        spread_m: f64,
    ) -> Result<Option<Self>, TerrainError> {
        let Some((synth, i0, i1)) = index_range(spec, start_m, end_m, false)? else { return Ok(None) };
        let source = Arc::new(Source { synth, newest: Mutex::new(None) });
        Ok(Some(Self::over(source, spec, i0, i1, spread_m)))
    }

    /// A window over a prepared generator (of `spec`'s spectrum, coherence,
    /// spacing and seed), profile indices `i0..=i1`.
    fn over(source: Arc<Source>, spec: &TerrainSpec, i0: i64, i1: i64, spread_m: f64) -> Self {
        let dx = spec.spacing_m;
        let spread = if spread_m.is_finite() && spread_m > 0.0 { (spread_m / dx).ceil() as i64 } else { 0 };
        Window {
            source,
            scales: vec![spec.scale],
            dx_m: dx,
            i0,
            i1,
            inv_dx_per_m: 1.0 / dx,
            behind: spread.saturating_add(BEHIND_MARGIN_SAMPLES),
            cache: RefCell::new(Vec::new()),
        }
    }

    /// The same window with every elevation multiplied by `factor`
    /// (dimensionless, finite), as [`crate::Profile::scaled`] on the whole
    /// profile: the same numbers bit for bit.
    pub fn scaled(mut self, factor: f64) -> Result<Self, TerrainError> {
        if !factor.is_finite() {
            return Err(TerrainError::Invalid(format!("roughness scale must be finite, got {factor}")));
        }
        self.scales.push(factor);
        self.cache = RefCell::new(Vec::new());
        Ok(self)
    }

    /// Samples kept behind a look-up when a block is cut.
    pub fn behind_samples(&self) -> i64 {
        self.behind
    }

    /// Peak bytes the window takes, whatever the range: the generator, the
    /// kept blocks and one block being generated.
    pub fn max_bytes(&self) -> usize {
        bytes_for(self.source.synth.kernel_len(), self.source.synth.kernel_count())
    }

    /// Samples held now (both tracks), for tests of the bound.
    pub fn held_samples(&self) -> usize {
        self.cache.borrow().iter().map(|b| b.left.len()).sum()
    }

    /// Distance of sample `i`, m: `i*dx`, as in a generated profile.
    #[inline]
    fn x(&self, i: i64) -> f64 {
        i as f64 * self.dx_m
    }

    /// Sampled range `(first, last)` distance, m.
    pub fn range_m(&self) -> (f64, f64) {
        (self.x(self.i0), self.x(self.i1))
    }

    /// The segment (global index of its left sample) holding `x`, the one
    /// [`crate::Profile::elevation_and_slope`] of the whole profile uses.
    #[inline]
    fn segment(&self, x: f64) -> i64 {
        let n = self.i1 - self.i0 + 1;
        let f = (x - self.x(self.i0)) * self.inv_dx_per_m;
        let mut i = if f <= 0.0 { 0 } else { (f as u64).min((n - 2) as u64) as i64 };
        // The guess is right or one off; the loops run only otherwise (a
        // loop entered at once is vectorised into 16-sample strides, several
        // times the cost of the look-up).
        if i > 0 && x < self.x(self.i0 + i) {
            i -= 1;
            while i > 0 && x < self.x(self.i0 + i) {
                i -= 1;
            }
        }
        if i + 2 < n && x >= self.x(self.i0 + i + 1) {
            i += 1;
            while i + 2 < n && x >= self.x(self.i0 + i + 1) {
                i += 1;
            }
        }
        self.i0 + i
    }

    /// Elevation (m) and slope (m/m) of `track` at distance `x` (m), as
    /// [`crate::Profile::elevation_and_slope`] of the whole profile.
    #[inline]
    pub fn elevation_and_slope(&self, track: Track, x: f64) -> (f64, f64) {
        let i = self.segment(x);
        let (z0, z1) = self.pair(track, i);
        let (x0, x1) = (self.x(i), self.x(i + 1));
        let slope = (z1 - z0) / (x1 - x0);
        let xc = x.clamp(self.x(self.i0), self.x(self.i1));
        (z0 + slope * (xc - x0), if x == xc { slope } else { 0.0 })
    }

    /// The linear piece holding `x` (m), numbered as
    /// [`crate::Profile::piece`] of the whole profile.
    #[inline]
    pub fn piece(&self, x: f64) -> usize {
        if x < self.x(self.i0) {
            0
        } else if x > self.x(self.i1) {
            (self.i1 - self.i0 + 1) as usize
        } else {
            (self.segment(x) - self.i0) as usize + 1
        }
    }

    /// Errors unless the window covers `[need_start_m, need_end_m]`
    /// ([`crate::Profile::check_covers`]).
    pub fn check_covers(&self, need_start_m: f64, need_end_m: f64) -> Result<(), TerrainError> {
        let (start_m, end_m) = self.range_m();
        let tol = 1e-9 * (1.0 + end_m.abs().max(start_m.abs()));
        if need_start_m < start_m - tol || need_end_m > end_m + tol {
            return Err(TerrainError::TooShort { start_m, end_m, need_start_m, need_end_m });
        }
        Ok(())
    }

    /// Samples `i` and `i + 1` of `track`, scaled.
    #[inline]
    fn pair(&self, track: Track, i: i64) -> (f64, f64) {
        let (mut z0, mut z1) = self.raw_pair(track, i);
        for &k in &self.scales {
            z0 *= k;
            z1 *= k;
        }
        (z0, z1)
    }

    /// Samples `i` and `i + 1` of `track`, unscaled.
    #[inline]
    fn raw_pair(&self, track: Track, i: i64) -> (f64, f64) {
        let mut cache = self.cache.borrow_mut();
        if let Some(b) = cache.first() {
            if b.holds(i) && b.holds(i + 1) {
                return (b.get(track, i), b.get(track, i + 1));
            }
        }
        (self.sample(&mut cache, track, i), self.sample(&mut cache, track, i + 1))
    }

    /// Sample `i` of `track` (unscaled), the block holding it moved first
    /// (from the generator's store, or generated, if this window lacks it).
    fn sample(&self, cache: &mut Vec<Arc<Block>>, track: Track, i: i64) -> f64 {
        if let Some(k) = cache.iter().position(|b| b.holds(i)) {
            cache.swap(0, k);
            return cache[0].get(track, i);
        }
        // Keep the nearest other block, cut to what the rear contacts read.
        cache.sort_by_key(|b| (b.start - i).abs());
        cache.truncate(KEPT_BLOCKS - 1);
        for b in cache.iter_mut() {
            *b = b.from(i - self.behind);
        }
        cache.retain(|b| !b.left.is_empty());
        let block = self.block_of(i);
        cache.insert(0, block);
        cache[0].get(track, i)
    }

    /// The block holding index `i`: the generator's newest if it is that
    /// one, else generated (the store then drops the newest it held, so its
    /// memory goes as soon as no window reads it, and keeps this one).
    fn block_of(&self, i: i64) -> Arc<Block> {
        let synth = &self.source.synth;
        let b = synth.block_id(i);
        let mut newest = self.source.newest.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        if let Some(n) = newest.as_ref().filter(|n| synth.block_id(n.start) == b) {
            return n.clone();
        }
        *newest = None;
        let (start, left, right) = synth.block(b);
        let block = Arc::new(Block { start, left, right });
        *newest = Some(block.clone());
        block
    }
}

/// Peak bytes of a window whose generator has a kernel of `m` samples
/// ([`crate::synthesis::kernel_len`]) and `kernels` kernels (3 for
/// correlated tracks, else 1), whatever the range: the kernels' spectra on
/// the `2M` grid, the phase factors and the FFT plan's twiddles (`M` complex
/// numbers each), [`KEPT_BLOCKS`] blocks of both tracks, and one block being
/// generated (the `2M`-point buffer and its work buffer, complex, the plan's
/// scratch counted at `M` complex numbers, and its outputs).
pub fn bytes_for(m: usize, kernels: usize) -> usize {
    let generator = 8 * 2 * m * kernels + 16 * 2 * m;
    let kept = KEPT_BLOCKS * 16 * m;
    let generating = 16 * (2 * m + 2 * m + m) + 16 * m;
    generator + kept + generating
}

/// [`bytes_for`] the generator `spec` describes (None: flat terrain).
pub fn bytes_for_spec(spec: &TerrainSpec) -> Result<Option<usize>, TerrainError> {
    let Some(psd) = spec.psd() else { return Ok(None) };
    let m = crate::synthesis::kernel_len(&psd, spec.spacing_m)?;
    let kernels = if matches!(spec.coherence, crate::Coherence::Isotropic { .. }) { 3 } else { 1 };
    Ok(Some(bytes_for(m, kernels)))
}
