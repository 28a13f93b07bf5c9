//! A run on a generated terrain read window by window
//! (`ridelab_terrain::Window`) is bit for bit the run on the whole
//! generated profile, on vehicles that are not the preset: the quarter car
//! (one contact) and the pitch-plane car of examples/vehicles (two axles
//! 2.7 m apart, so the rear axle reads a block the front one has left),
//! both with a small shaping filter (blocks of 2048 samples, 20.48 m) so
//! that the runs cross several block boundaries.

use ridelab_model::test_support::QuarterCar;
use ridelab_model::{simulate, Assembly, RunConfig, RunOutput, VehicleFile};
use ridelab_terrain::{generate, Band, Coherence, Roughness, Terrain, TerrainSpec, Window};
use std::path::Path;

/// ISO 8608 class C level from 0.5 cycle/m up (M = 2048 at 0.01 m).
fn spec(coherence: Coherence) -> TerrainSpec {
    TerrainSpec {
        roughness: Roughness::PowerLaw { gd_n0_m3: 256e-6, waviness: 2.0 },
        band: Band::new(0.5, 10.0).unwrap(),
        coherence,
        seed: 17,
        spacing_m: 0.01,
        scale: 1.0,
    }
}

fn run_both(asm: &Assembly, spec: &TerrainSpec, speed: f64, duration: f64) -> (RunOutput, RunOutput) {
    let (lo, hi) = asm.terrain_range_m(speed, duration).unwrap();
    let spread = asm.terrain_range_m(0.0, 0.0).map_or(0.0, |(a, b)| b - a);
    let whole = Terrain::from(generate(spec, lo, hi).unwrap());
    let window = Window::new(spec, lo, hi, spread).unwrap().unwrap();
    let windowed = Terrain::Windowed(window);
    let config = RunConfig { duration_s: duration, speed_m_per_s: speed, ..Default::default() };
    let a = simulate(asm, Some(&whole), &config).unwrap();
    let b = simulate(asm, Some(&windowed), &config).unwrap();
    (a, b)
}

fn assert_identical(a: &RunOutput, b: &RunOutput) {
    assert_eq!(a.time_s, b.time_s);
    assert_eq!(a.stats, b.stats);
    assert_eq!(a.series, b.series);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a.final_state), bits(&b.final_state));
    assert_eq!(bits(&a.equilibrium.state), bits(&b.equilibrium.state));
    assert_eq!(a.warnings, b.warnings);
}

#[test]
fn quarter_car_runs_identically_on_the_window_and_the_whole_profile() {
    let asm = QuarterCar::default().assembly().unwrap();
    // 12 s at 8 m/s: 96 m, five block boundaries.
    let (a, b) = run_both(&asm, &spec(Coherence::Independent), 8.0, 12.0);
    assert_identical(&a, &b);
    assert!(
        a.series.iter().any(|s| s.acceleration.iter().any(|&x| x.abs() > 0.1)),
        "the road excites the car"
    );
}

#[test]
fn two_axle_car_runs_identically_on_the_window_and_the_whole_profile() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/vehicles/pitch_plane_car.toml");
    let v = VehicleFile::from_path(&path).unwrap();
    let asm = Assembly::new(&v, None, &path).unwrap();
    let spread = asm.terrain_range_m(0.0, 0.0).map(|(a, b)| b - a).unwrap();
    assert!(spread > 2.0, "the axles are {spread} m apart");
    for coherence in [Coherence::Independent, Coherence::Isotropic { track_width_m: 1.5 }] {
        let (a, b) = run_both(&asm, &spec(coherence), 6.0, 10.0);
        assert_identical(&a, &b);
    }
}
