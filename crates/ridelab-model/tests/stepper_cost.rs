//! What communication points off the sample grid cost: the preset with
//! `hpi` mounts over 10 s on a sine profile, stepped by `run::Stepper`
//! every 1/512 s (on the grid, the run's samples), every 1/300 s and every
//! 1/100 s (off it: the exponential integrator cuts its steps there, each
//! piece with weights of its own length), three rounds, wall times
//! printed. A measurement, not a check: run it in a release build,
//! `cargo test --release -p ridelab-model --test stepper_cost -- --ignored --nocapture`
//! (docs/fmu.md, "How it integrates").

use ridelab_model::presets::jiao2020;
use ridelab_model::run::Stepper;
use ridelab_model::{Assembly, RunConfig, VehicleFile};
use ridelab_terrain::{Profile, Terrain};

#[test]
#[ignore = "a measurement: run it in a release build"]
fn wall_time_of_points_on_and_off_the_sample_grid() {
    let v = jiao2020::vehicle();
    let asm = Assembly::new(&v, Some("hpi"), &VehicleFile::preset_label("jiao2020")).unwrap();
    let dx = 0.01;
    let n = 4001;
    let left: Vec<f64> =
        (0..n).map(|i| 0.01 * (2.0 * std::f64::consts::PI * (i as f64 * dx - 20.0) / 1.3).sin()).collect();
    let terrain = Terrain::from(Profile::uniform(-20.0, dx, left.clone(), left).unwrap());
    let config = RunConfig { duration_s: 10.0, speed_m_per_s: 0.83, ..Default::default() };
    for round in 0..3 {
        for (name, h) in
            [("on grid 1/512", 1.0 / 512.0), ("off grid 1/300", 1.0 / 300.0), ("off grid 1/100", 0.01)]
        {
            let start = std::time::Instant::now();
            let mut st = Stepper::start(asm.clone(), Some(terrain.clone()), config.clone()).unwrap();
            let steps = (10.0 / h) as usize;
            for k in 1..=steps {
                st.advance_to(k as f64 * h).unwrap();
            }
            eprintln!("round {round} {name}: {:.3} s wall for 10 s", start.elapsed().as_secs_f64());
        }
    }
}
