//! `SolverStats::contact_switches`: both integrators count the unilateral
//! contacts made or lost between their accepted steps, and agree on a
//! quarter car whose tyre leaves the ground (`examples/vehicles/`); a
//! vehicle without contacts counts none. The count drives the accuracy
//! check's `auto` mode (`ridelab_study::accuracy`).

use ridelab_model::solver::Integrator;
use ridelab_model::{simulate, Assembly, RunConfig, VehicleFile};
use std::path::Path;

fn switches(file: &str, text: &str, integrator: Integrator) -> u64 {
    let v = VehicleFile::from_toml_str(text, Path::new(file)).unwrap();
    let asm = Assembly::new(&v, None, Path::new(file)).unwrap();
    let config = RunConfig { duration_s: 4.0, speed_m_per_s: 15.0, integrator, ..Default::default() };
    let (lo, hi) = asm.terrain_range_m(15.0, 4.0).unwrap();
    let profile =
        ridelab_terrain::Terrain::from(ridelab_terrain::generate(&v.default_terrain(), lo, hi).unwrap());
    simulate(&asm, Some(&profile), &config).unwrap().stats.contact_switches
}

#[test]
fn both_integrators_count_the_tyres_lift_offs_alike() {
    let text = include_str!("../../../examples/vehicles/quarter_car_liftoff.toml");
    let exp = switches("quarter_car_liftoff.toml", text, Integrator::default());
    let dopri = switches("quarter_car_liftoff.toml", text, Integrator::dopri5(1e-8, 1e-11));
    // Every lift-off is one switch out and one back in.
    assert!(exp >= 10 && exp % 2 == 0 && dopri % 2 == 0, "{exp}, {dopri} switches");
    // Within one lift-off: an open spell within one step is not counted,
    // and the steps differ (DOPRI5's are about 20x shorter here).
    assert!(exp.abs_diff(dopri) <= 2, "exponential {exp}, DOPRI5 {dopri}");
}

#[test]
fn a_vehicle_without_contacts_counts_none() {
    let text = include_str!("../../../examples/vehicles/pitch_plane_car.toml");
    assert_eq!(switches("pitch_plane_car.toml", text, Integrator::default()), 0);
    assert_eq!(switches("pitch_plane_car.toml", text, Integrator::dopri5(1e-6, 1e-9)), 0);
}
