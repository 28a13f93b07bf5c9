//! The default (exponential) integrator against a tight DOPRI5 reference on
//! the preset: all five mounts on the default random terrain, weighted
//! r.m.s. of the three responses (seat heave a_w, cab pitch, cab roll)
//! within 1e-4 relative. 10 s here (settle 2 s) to keep the test short; the
//! 60 s figures are in `docs/performance.md` (work-precision study,
//! `cargo run --release -p ridelab-study --example work_precision`).

use ridelab_model::presets::by_name;
use ridelab_model::solver::Integrator;
use ridelab_model::{Assembly, RunConfig, VehicleFile};
use ridelab_study::compare::{run_mount, CompareSpec};

#[test]
fn exponential_default_matches_dopri5_reference_on_all_mounts() {
    let v = by_name("jiao2020").unwrap();
    let label = VehicleFile::preset_label("jiao2020");
    let duration = 10.0;
    let asm = Assembly::new(&v, Some("tri"), &label).unwrap();
    let (lo, hi) = asm.terrain_range_m(0.83, duration).unwrap();
    let profile =
        ridelab_terrain::Terrain::from(ridelab_terrain::generate(&v.default_terrain(), lo, hi).unwrap());
    let spec = |integrator| CompareSpec {
        mounts: vec![],
        run: RunConfig { duration_s: duration, integrator, ..Default::default() },
        settle_s: 2.0,
        evaluation: Default::default(),
        keep_series: false,
        series_window_s: None,
        cancel: None,
        accuracy_check: Default::default(),
    };
    let (reference, fast) = (spec(Integrator::dopri5(1e-10, 1e-13)), spec(Integrator::default()));
    for mount in ["tri", "pi", "hi", "ahi", "hpi"] {
        let r = run_mount(&v, &label, mount, Some(&profile), &reference).unwrap();
        let f = run_mount(&v, &label, mount, Some(&profile), &fast).unwrap();
        assert!(
            f.solver.steps < r.solver.steps / 5,
            "{mount}: {} vs {} steps",
            f.solver.steps,
            r.solver.steps
        );
        for (name, rr) in &r.responses {
            let (a, b) = (f.responses[name].weighted_rms.unwrap(), rr.weighted_rms.unwrap());
            let rel = ((a - b) / b).abs();
            assert!(rel < 1e-4, "{mount} {name}: exponential {a}, DOPRI5 {b}, relative {rel:e}");
        }
    }
}
