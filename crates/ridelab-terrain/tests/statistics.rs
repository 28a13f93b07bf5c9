//! Statistical tests of generated terrain against the definitions: variance,
//! PSD across the band, seeds, coherence. Tolerances are 4.5 standard
//! deviations of the estimator (see `ridelab_terrain::check` for the
//! derivations); all seeds are fixed, so the tests are deterministic.

use ridelab_terrain::check::{
    compare_bands, correlation_sd, third_octave_edges, variance_rel_sd, welch, welch_rel_sd, BandCheck,
};
use ridelab_terrain::{generate, Band, Coherence, IsoClass, PowerLawPsd, Roughness, TerrainSpec, Track};

const K_SIGMA: f64 = 4.5;

fn spec(roughness: Roughness, band: Band, coherence: Coherence, seed: u64, dx: f64) -> TerrainSpec {
    TerrainSpec { roughness, band, coherence, seed, spacing_m: dx, scale: 1.0 }
}

fn variance(z: &[f64]) -> f64 {
    let m = z.iter().sum::<f64>() / z.len() as f64;
    z.iter().map(|v| (v - m).powi(2)).sum::<f64>() / z.len() as f64
}

fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let (ma, mb) = (a.iter().sum::<f64>() / a.len() as f64, b.iter().sum::<f64>() / b.len() as f64);
    let c: f64 = a.iter().zip(b).map(|(x, y)| (x - ma) * (y - mb)).sum();
    c / (variance(a) * variance(b)).sqrt() / a.len() as f64
}

/// w = 2: Var = G_d(n0) n0^2 (1/n_min - 1/n_max) (written out here, not
/// taken from the crate), for ISO class C over two bands, 20 km, both
/// (independent) tracks.
#[test]
fn variance_for_w2_equals_closed_form() {
    let (n0, gd) = (0.1, 256e-6);
    let length = 20_000.0;
    for (n_min, n_max, seed) in [(0.05, 10.0, 11), (0.01, 10.0, 12)] {
        let band = Band::new(n_min, n_max).unwrap();
        let closed = gd * n0 * n0 * (1.0 / n_min - 1.0 / n_max);
        let s = spec(Roughness::Iso8608(IsoClass::C), band, Coherence::Independent, seed, 0.05);
        let p = generate(&s, 0.0, length).unwrap();
        let est = [variance(p.track_m(Track::Left)), variance(p.track_m(Track::Right))];
        let mean = 0.5 * (est[0] + est[1]);
        let psd = PowerLawPsd::iso8608(IsoClass::C, band);
        assert!((psd.variance_m2() / closed - 1.0).abs() < 1e-12);
        // sd of a sample variance: sqrt(int G^2 dn / L) / sigma^2 (~ 1/sqrt(3 L n_min) for w = 2).
        let sd = variance_rel_sd(&psd, length) / 2f64.sqrt();
        assert!((variance_rel_sd(&psd, length) / (1.0 / (3.0 * length * n_min)).sqrt() - 1.0).abs() < 0.01);
        let dev = mean / closed - 1.0;
        assert!(
            dev.abs() < K_SIGMA * sd,
            "band {n_min}..{n_max}: variance {mean:e} vs {closed:e}: {dev:+.4} (sd {sd:.4})"
        );
        // The tolerance is tight enough to see a factor of 2 in the variance.
        assert!(K_SIGMA * sd < 0.5, "sd {sd}");
    }
}

fn band_checks(
    p: &ridelab_terrain::Profile,
    psd: &PowerLawPsd,
    seg: usize,
    target: impl Fn(f64) -> f64,
) -> Vec<BandCheck> {
    let dx = p.uniform_spacing_m().unwrap();
    let sp = welch(p.track_m(Track::Left), p.track_m(Track::Right), dx, seg).unwrap();
    let dn = 1.0 / (seg as f64 * dx);
    let edges = third_octave_edges(psd.band.n_min + 3.0 * dn, psd.band.n_max - 3.0 * dn);
    // Both tracks: average their (independent) estimates.
    let mean: Vec<f64> = sp.left_m3.iter().zip(&sp.right_m3).map(|(a, b)| 0.5 * (a + b)).collect();
    let mut b = compare_bands(&sp.n_cycles_per_m, &mean, sp.segments, seg, target, &edges);
    for c in &mut b {
        c.rel_sd /= 2f64.sqrt();
    }
    b
}

fn worst(bands: &[BandCheck], factor: f64) -> f64 {
    bands.iter().map(|b| ((b.ratio() / factor) - 1.0).abs() / b.rel_sd).fold(0.0, f64::max)
}

fn best(bands: &[BandCheck], factor: f64) -> f64 {
    bands.iter().map(|b| ((b.ratio() / factor) - 1.0).abs() / b.rel_sd).fold(f64::INFINITY, f64::min)
}

/// The paper's spectrum (w = 2.14): the Welch estimate matches G_d in every
/// one-third-octave band of 0.01 .. 10 cycle/m, and the same tolerance
/// rejects a factor 2, a factor 1/2, a PSD per rad/m (1/(2 pi)) and a
/// frequency axis in rad/m (G_d(2 pi n)) in every band.
#[test]
fn psd_matches_target_across_band_and_catches_unit_errors() {
    let s = TerrainSpec { spacing_m: 0.05, seed: 5, ..TerrainSpec::jiao2020() };
    let psd = s.psd().unwrap();
    let p = generate(&s, 0.0, 20_000.0).unwrap();
    let bands = band_checks(&p, &psd, 8192, |n| psd.psd_m3(n));
    assert!(bands.len() >= 25, "{} bands", bands.len());
    assert!(bands[0].n_lo < 0.02 && bands.last().unwrap().n_hi > 9.9);
    for b in &bands {
        let z = (b.ratio() - 1.0) / b.rel_sd;
        assert!(
            z.abs() < K_SIGMA,
            "band {:.4}..{:.4}: ratio {:.4}, sd {:.4}",
            b.n_lo,
            b.n_hi,
            b.ratio(),
            b.rel_sd
        );
    }
    assert!(worst(&bands, 1.0) < K_SIGMA);
    // Wrong levels: every band is outside the tolerance.
    for factor in [2.0, 0.5, 1.0 / (2.0 * std::f64::consts::PI), 2.0 * std::f64::consts::PI] {
        assert!(best(&bands, factor) > K_SIGMA, "factor {factor} not caught: {}", best(&bands, factor));
    }
    // Frequency axis in rad/m: target G_d(2 pi n).
    let wrong = band_checks(&p, &psd, 8192, |n| psd.unbounded_m3(2.0 * std::f64::consts::PI * n));
    assert!(best(&wrong, 1.0) > K_SIGMA);
}

/// Same seed, same profile bit for bit; the elevation at x does not depend on
/// the requested range.
#[test]
fn same_seed_same_bits_independent_of_range() {
    let s = TerrainSpec { spacing_m: 0.05, ..TerrainSpec::jiao2020() };
    let a = generate(&s, 0.0, 300.0).unwrap();
    let b = generate(&s, 0.0, 300.0).unwrap();
    assert_eq!(a, b);
    let long = generate(&s, 0.0, 12_000.0).unwrap();
    let n = a.x_m().len();
    assert_eq!(a.x_m(), &long.x_m()[..n]);
    assert_eq!(a.track_m(Track::Left), &long.track_m(Track::Left)[..n]);
    assert_eq!(a.track_m(Track::Right), &long.track_m(Track::Right)[..n]);
    // A range starting elsewhere (even before 0) lands on the same samples.
    let mid = generate(&s, 5123.456, 9700.0).unwrap();
    let off = (5123.456f64 / 0.05).floor() as usize;
    assert_eq!(mid.x_m()[0], long.x_m()[off]);
    assert_eq!(mid.track_m(Track::Left), &long.track_m(Track::Left)[off..off + mid.x_m().len()]);
    let neg = generate(&s, -50.0, 10.0).unwrap();
    assert_eq!(neg.x_m()[1000], 0.0);
    assert_eq!(&neg.track_m(Track::Right)[1000..], &long.track_m(Track::Right)[..neg.x_m().len() - 1000]);
    assert!(neg.track_m(Track::Right)[..1000].iter().any(|&z| z != 0.0));
}

/// Different seeds give uncorrelated profiles: |r| within 4.5 sd of
/// `sd = sqrt(int G^2 / (2 L)) / sigma^2`; so do the two independent tracks.
#[test]
fn different_seeds_are_uncorrelated() {
    let band = Band::new(0.05, 5.0).unwrap();
    let r = Roughness::PowerLaw { gd_n0_m3: 1e-4, waviness: 2.5 };
    let length = 20_000.0;
    let a = generate(&spec(r, band, Coherence::Independent, 1, 0.1), 0.0, length).unwrap();
    let b = generate(&spec(r, band, Coherence::Independent, 2, 0.1), 0.0, length).unwrap();
    let psd = PowerLawPsd::new(1e-4, 2.5, band).unwrap();
    let sd = correlation_sd(&psd, length);
    assert!(sd < 0.05, "sd {sd}");
    for (x, y) in [
        (a.track_m(Track::Left), b.track_m(Track::Left)),
        (a.track_m(Track::Right), b.track_m(Track::Right)),
        (a.track_m(Track::Left), a.track_m(Track::Right)),
        (a.track_m(Track::Left), b.track_m(Track::Right)),
    ] {
        let c = correlation(x, y);
        assert!(c.abs() < K_SIGMA * sd, "r = {c:.4}, sd {sd:.4}");
    }
    assert_ne!(a.track_m(Track::Left)[0], b.track_m(Track::Left)[0]);
}

/// Coherence as configured: identical tracks are equal; the isotropic model's
/// band-averaged real coherency matches `rho(n)` of Dodds and Robson.
#[test]
fn coherence_between_tracks_as_configured() {
    let band = Band::new(0.05, 4.0).unwrap();
    let r = Roughness::Iso8608(IsoClass::B);
    let id = generate(&spec(r, band, Coherence::Identical, 3, 0.1), 0.0, 2000.0).unwrap();
    assert_eq!(id.track_m(Track::Left), id.track_m(Track::Right));
    // Identical and independent share the left track.
    let ind = generate(&spec(r, band, Coherence::Independent, 3, 0.1), 0.0, 2000.0).unwrap();
    assert_eq!(id.track_m(Track::Left), ind.track_m(Track::Left));

    let width = 1.2;
    let coh = Coherence::Isotropic { track_width_m: width };
    let psd = PowerLawPsd::iso8608(IsoClass::B, band);
    let p = generate(&spec(r, band, coh, 4, 0.1), 0.0, 30_000.0).unwrap();
    let seg = 2048;
    let sp = welch(p.track_m(Track::Left), p.track_m(Track::Right), 0.1, seg).unwrap();
    let n = &sp.n_cycles_per_m;
    let edges = third_octave_edges(0.07, 3.9);
    let mut checked = 0;
    for e in edges.windows(2) {
        let idx: Vec<usize> = (0..n.len()).filter(|&i| n[i] >= e[0] && n[i] < e[1]).collect();
        if idx.is_empty() {
            continue;
        }
        let num: f64 = idx.iter().map(|&i| sp.cross_m3[i].re).sum();
        let den = (idx.iter().map(|&i| sp.left_m3[i]).sum::<f64>()
            * idx.iter().map(|&i| sp.right_m3[i]).sum::<f64>())
        .sqrt();
        let est = num / den;
        let g: f64 = idx.iter().map(|&i| psd.psd_m3(n[i])).sum();
        let target: f64 = idx.iter().map(|&i| coh.coherency(n[i], 2.0) * psd.psd_m3(n[i])).sum::<f64>() / g;
        let sd = (1.0 - target * target) * welch_rel_sd(sp.segments, seg, idx.len()) / 2f64.sqrt();
        assert!(
            (est - target).abs() < K_SIGMA * sd + 0.01,
            "band {:.3}..{:.3}: coherency {est:.4} vs {target:.4} (sd {sd:.4})",
            e[0],
            e[1]
        );
        checked += 1;
    }
    assert!(checked >= 15);
    // The model is far from both extremes in this range.
    let mid = coh.coherency(0.3, 2.0);
    assert!(mid > 0.2 && mid < 0.8, "{mid}");
}
