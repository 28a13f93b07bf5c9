//! Results do not depend on the order in which bodies and connections are
//! listed in the vehicle file. Rounding differs (the force sums run in
//! another order) and with it the adaptive step sequence, so the runs agree
//! to the integrator's tolerance, set tight here. The exponential
//! integrator (fixed steps) is held to the same bound.

use ridelab_model::presets::jiao2020;
use ridelab_model::solver::Integrator;
use ridelab_model::{simulate, Assembly, RunConfig, VehicleFile};
use std::path::Path;

fn run(v: &VehicleFile, integrator: Integrator) -> (Assembly, ridelab_model::RunOutput) {
    let asm = Assembly::new(v, Some("hpi"), Path::new("shuffled.toml")).unwrap();
    let profile =
        ridelab_terrain::Terrain::from(ridelab_terrain::generate(&v.default_terrain(), 0.0, 6.0).unwrap());
    let cfg = RunConfig { duration_s: 1.0, integrator, ..Default::default() };
    let out = simulate(&asm, Some(&profile), &cfg).unwrap();
    (asm, out)
}

#[test]
fn reordered_bodies_and_connections_give_the_same_run() {
    let base = jiao2020::vehicle();
    let mut shuffled = base.clone();
    shuffled.bodies.reverse();
    shuffled.connections.reverse();
    shuffled.connections.swap(0, 5);
    // Without a fixed DOF order the state vector itself is permuted too.
    shuffled.vehicle.dof_order.clear();
    for integrator in [Integrator::dopri5(1e-10, 1e-13), Integrator::default()] {
        let (a, x) = run(&base, integrator);
        let (b, y) = run(&shuffled, integrator);
        assert_ne!(a.dof_names, b.dof_names, "the permutation must change the state order");
        for (i, name) in a.dof_names.iter().enumerate() {
            let j = b.dof_index(name).unwrap();
            let (ea, eb) = (x.equilibrium.state[i], y.equilibrium.state[j]);
            assert!((ea - eb).abs() <= 1e-12 * ea.abs().max(1e-6), "equilibrium {name}: {ea} vs {eb}");
            let (sa, sb) = (x.dof(i).unwrap(), y.dof(j).unwrap());
            let scale = sa.acceleration.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (k, (p, q)) in sa.acceleration.iter().zip(&sb.acceleration).enumerate() {
                assert!(
                    (p - q).abs() <= 1e-6 * scale,
                    "{integrator:?}: {name} acceleration at sample {k}: {p} vs {q}"
                );
            }
        }
    }
}
