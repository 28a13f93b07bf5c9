//! A generated terrain read window by window gives the whole profile's
//! look-ups bit for bit, at every sample and between samples, across block
//! boundaries, for any seed, range, coherence and scale, whatever the order
//! of the look-ups; and it keeps at most two blocks.

use ridelab_terrain::synthesis::Synthesizer;
use ridelab_terrain::window::KEPT_BLOCKS;
use ridelab_terrain::{generate, Band, Coherence, Profile, Roughness, TerrainSpec, Track, Window};

/// A small kernel (n_min 0.5 cycle/m at 0.1 m: M = 256) so that a few
/// thousand samples cross many blocks.
fn spec(seed: u64, coherence: Coherence, scale: f64) -> TerrainSpec {
    TerrainSpec {
        roughness: Roughness::PowerLaw { gd_n0_m3: 1e-4, waviness: 2.0 },
        band: Band::new(0.5, 4.0).unwrap(),
        coherence,
        seed,
        spacing_m: 0.1,
        scale,
    }
}

fn kernel_len(s: &TerrainSpec) -> usize {
    Synthesizer::new(&s.psd().unwrap(), &s.coherence, s.spacing_m, s.seed).unwrap().kernel_len()
}

/// Every look-up of `w` at the distances `xs` equals the whole profile's.
fn assert_same(p: &Profile, w: &Window, xs: impl Iterator<Item = f64>) {
    for x in xs {
        for t in [Track::Left, Track::Right] {
            assert_eq!(
                p.elevation_and_slope(t, x).0.to_bits(),
                w.elevation_and_slope(t, x).0.to_bits(),
                "{t:?} elevation at x = {x}"
            );
            assert_eq!(
                p.elevation_and_slope(t, x).1.to_bits(),
                w.elevation_and_slope(t, x).1.to_bits(),
                "{t:?} slope at x = {x}"
            );
        }
        assert_eq!(p.piece(x), w.piece(x), "piece at x = {x}");
    }
}

/// Sample distances, midpoints, points just before samples, and beyond both ends.
fn probes(p: &Profile) -> Vec<f64> {
    let x = p.x_m();
    let mut xs = Vec::with_capacity(3 * x.len() + 4);
    for k in 0..x.len() {
        xs.push(x[k]);
        if k + 1 < x.len() {
            xs.push(0.5 * (x[k] + x[k + 1]));
            xs.push(x[k + 1] - 1e-9);
        }
    }
    xs.extend([x[0] - 1.0, x[x.len() - 1] + 1.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY]);
    xs
}

#[test]
fn windowed_samples_equal_the_whole_profile_at_every_index() {
    let cases = [
        (1, Coherence::Independent, 1.0, 0.0, 800.0),
        (7, Coherence::Isotropic { track_width_m: 1.2 }, 0.37, -350.0, 420.0),
        (123_456_789, Coherence::Identical, 2.5, 13.3, 917.7),
        (u64::MAX, Coherence::Independent, 1.0, -634.5, -12.3),
        (42, Coherence::Isotropic { track_width_m: 2.0 }, 1.0, 25.6 - 12.8, 25.6 + 12.8),
    ];
    for (seed, coherence, scale, a, b) in cases {
        let s = spec(seed, coherence, scale);
        let p = generate(&s, a, b).unwrap();
        let w = Window::new(&s, a, b, 3.0).unwrap().unwrap();
        assert_eq!(p.range_m(), w.range_m(), "seed {seed}");
        // In order, in reverse and in a scattered order (a stride coprime to
        // the length): the cache serves any order with the same numbers.
        let xs = probes(&p);
        assert_same(&p, &w, xs.iter().copied());
        assert_same(&p, &w, xs.iter().rev().copied());
        let n = xs.len();
        assert_same(&p, &w, (0..n).map(|k| xs[(k * 7919) % n]));
        assert!(w.held_samples() <= KEPT_BLOCKS * kernel_len(&s), "seed {seed}");
    }
}

/// Two contacts a wheelbase apart moving forward, as a run reads: the
/// rear one's look-ups behind a block boundary still hit, and the window
/// never keeps more than two blocks.
#[test]
fn a_forward_run_reads_the_same_numbers_in_bounded_memory() {
    let s = spec(3, Coherence::Isotropic { track_width_m: 1.5 }, 1.0);
    let m = kernel_len(&s);
    let wheelbase = 3.1;
    let (a, b) = (-wheelbase, 2000.0);
    let p = generate(&s, a, b).unwrap();
    let w = Window::new(&s, a, b, wheelbase).unwrap().unwrap();
    let mut most = 0;
    for k in 0..40_000 {
        let front = k as f64 * 0.05;
        // A step back now and then, as a rejected step re-reads.
        let back = if k % 17 == 0 { 0.013 } else { 0.0 };
        assert_same(&p, &w, [front - back, front - wheelbase - back].into_iter());
        most = most.max(w.held_samples());
    }
    assert!(most <= KEPT_BLOCKS * m, "held {most} samples, M = {m}");
    assert!(2000.0 / 0.1 > 7.0 * m as f64, "the run crosses several blocks");
}

/// A window's bound does not depend on the range: an operator's day
/// ([`Window::max_bytes`]) is the same as a minute's.
#[test]
fn the_memory_bound_does_not_depend_on_the_length() {
    let s = spec(1, Coherence::Independent, 1.0);
    let short = Window::new(&s, 0.0, 50.0, 3.0).unwrap().unwrap();
    let long = Window::new(&s, 0.0, 5.0e6, 3.0).unwrap().unwrap();
    assert_eq!(short.max_bytes(), long.max_bytes());
    let flat = TerrainSpec { roughness: Roughness::Flat, ..s };
    assert!(Window::new(&flat, 0.0, 50.0, 3.0).unwrap().is_none());
}

/// The central block (`|i| < M/2`, 655 m either side of x = 0 for the
/// preset's terrain), which every default run reads, is the same terrain
/// as before the outer blocks were made equal to it: samples recorded from
/// `ridelab terrain --length 500` of the generator whose outer blocks were
/// `3M` samples long (the central block's arithmetic is unchanged).
#[test]
fn the_preset_central_block_is_unchanged() {
    let p = generate(&TerrainSpec::jiao2020(), 0.0, 500.0).unwrap();
    let (l, r) = (p.track_m(Track::Left), p.track_m(Track::Right));
    for (i, left, right) in [
        (0, -0.06151880448229936, -0.05229988581472461),
        (12345, -0.10134524389812491, -0.10320779627412406),
        (50000, 0.03104453746933162, -0.05459488179580423),
    ] {
        assert_eq!((l[i], r[i]), (left, right), "sample {i}");
    }
}
