//! Generation of 10 km of two-track profile at 5 mm spacing (2,000,001
//! samples per track): time (criterion) and peak heap (a counting allocator,
//! printed once before the timing); and of the short profile a 60 s preset
//! run needs (0 .. 55 m at the preset's 1 cm, 5,502 samples per track), where
//! the fixed costs (kernel design, FFT plans, one block) dominate; and the
//! same 10 km read through a `Window` (every sample looked up once, in
//! order, as a run reads it): time and peak heap, against the whole profile.
//!
//! `cargo bench -p ridelab-terrain --bench generate`

use criterion::{criterion_group, criterion_main, Criterion};
use ridelab_terrain::{generate, Coherence, TerrainSpec, Track, Window};
use std::alloc::{GlobalAlloc, Layout, System};
use std::hint::black_box;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static CURRENT: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwards to the system allocator with the caller's layout.
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            let now = CURRENT.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` was allocated by `alloc` above with this layout.
        unsafe { System.dealloc(ptr, layout) };
        CURRENT.fetch_sub(layout.size(), Ordering::Relaxed);
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

fn spec(coherence: Coherence) -> TerrainSpec {
    TerrainSpec { spacing_m: 0.005, coherence, ..TerrainSpec::jiao2020() }
}

fn peak_of(s: &TerrainSpec) -> (usize, usize) {
    let before = CURRENT.load(Ordering::Relaxed);
    PEAK.store(before, Ordering::Relaxed);
    let p = generate(s, 0.0, 10_000.0).expect("generate");
    let n = p.x_m().len();
    drop(p);
    (PEAK.load(Ordering::Relaxed) - before, n)
}

/// Reads every sample of 10 km through a window; the sum keeps the reads.
fn read_window(s: &TerrainSpec) -> f64 {
    let w = Window::new(s, 0.0, 10_000.0, 3.0).expect("window").expect("rough");
    let n = (10_000.0 / s.spacing_m) as usize;
    (0..=n).map(|i| w.elevation_and_slope(Track::Left, i as f64 * s.spacing_m).0).sum()
}

fn window_peak_of(s: &TerrainSpec) -> usize {
    let before = CURRENT.load(Ordering::Relaxed);
    PEAK.store(before, Ordering::Relaxed);
    black_box(read_window(s));
    PEAK.load(Ordering::Relaxed) - before
}

fn bench(c: &mut Criterion) {
    let cases = [
        ("independent", spec(Coherence::Independent)),
        ("isotropic", spec(Coherence::Isotropic { track_width_m: 1.89 })),
    ];
    for (name, s) in &cases {
        let (peak, n) = peak_of(s);
        let out = 3 * 8 * n;
        println!(
            "10 km at 5 mm, {name}: {n} samples/track; peak heap {:.1} MB (output profile {:.1} MB)",
            peak as f64 / 1e6,
            out as f64 / 1e6
        );
        println!(
            "10 km at 5 mm through a window, {name}: peak heap {:.1} MB",
            window_peak_of(s) as f64 / 1e6
        );
    }
    let mut g = c.benchmark_group("generate_10km_5mm");
    g.sample_size(10);
    for (name, s) in &cases {
        g.bench_function(*name, |b| b.iter(|| generate(black_box(s), 0.0, 10_000.0).expect("generate")));
        g.bench_function(format!("{name}_window"), |b| b.iter(|| read_window(black_box(s))));
    }
    g.finish();
    let mut g = c.benchmark_group("generate_55m_1cm");
    g.sample_size(20);
    for (name, coherence) in
        [("independent", Coherence::Independent), ("isotropic", Coherence::Isotropic { track_width_m: 1.89 })]
    {
        let s = TerrainSpec { coherence, ..TerrainSpec::jiao2020() };
        g.bench_function(name, |b| b.iter(|| generate(black_box(&s), 0.0, 55.0).expect("generate")));
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
