//! Physics guards: a vehicle with no stable static equilibrium (a
//! negative-stiffness path) is refused before integration with the reason;
//! a run that grows without bound stops with the time, the DOF and the
//! element most involved. Vehicle files cannot hold negative stiffness or
//! damping (validation refuses them, see `bad_vehicle.rs`); a library user
//! building a `VehicleFile` in code can, and the run guards catch it.

use ridelab_model::elements::{Element, KelvinVoigt};
use ridelab_model::test_support::QuarterCar;
use ridelab_model::{simulate, Assembly, RunConfig, RunError, VehicleFile};
use std::path::Path;

/// The shared quarter car (`ridelab_model::test_support`): 250 kg on
/// 16 kN/m and 1000 N s/m over 35 kg on 160 kN/m.
fn quarter_car() -> VehicleFile {
    QuarterCar::default().vehicle().unwrap()
}

fn kv(k: f64, c: f64) -> Element {
    Element::KelvinVoigt(KelvinVoigt { stiffness_n_per_m: k, damping_n_s_per_m: c })
}

#[test]
fn negative_stiffness_path_is_refused_before_integration() {
    let (k1, k2, m1, m2) = (-16000.0, 160000.0, 250.0, 35.0);
    let mut v = quarter_car();
    v.connections[0].element = kv(k1, 1000.0);
    let asm = Assembly::new(&v, None, Path::new("qc.toml")).unwrap();
    let Err(e) = simulate(&asm, None, &RunConfig { duration_s: 1.0, ..Default::default() }) else {
        panic!("the run was not refused")
    };
    // Oracle: the smallest eigenvalue of M^-1/2 K M^-1/2 with
    // K = [[k1, -k1], [-k1, k1 + k2]] (2 x 2, closed form).
    let (a, b, d) = (k1 / m1, -k1 / (m1 * m2).sqrt(), (k1 + k2) / m2);
    let lambda_min = 0.5 * (a + d) - (0.25 * (a - d) * (a - d) + b * b).sqrt();
    assert!(lambda_min < 0.0);
    match &e {
        RunError::UnstableEquilibrium { dof, growth_rate_per_s, elements } => {
            assert_eq!(dof, "z_s");
            assert!(elements.contains("`suspension`"), "{elements}");
            let expect = (-lambda_min).sqrt();
            assert!((growth_rate_per_s - expect).abs() <= 1e-9 * expect, "{growth_rate_per_s} vs {expect}");
        }
        other => panic!("expected UnstableEquilibrium, got {other}"),
    }
    let msg = e.to_string();
    assert!(msg.starts_with("no stable static equilibrium") && msg.contains("negative stiffness"), "{msg}");
}

#[test]
fn a_negative_spring_in_parallel_with_a_stiffer_one_is_accepted() {
    // Net suspension stiffness 16000 - 6000 > 0: statically stable, runs.
    let mut v = quarter_car();
    let mut extra = v.connections[0].clone();
    extra.name = "negative_stiffness_mechanism".into();
    extra.element = kv(-6000.0, 0.0);
    v.connections.push(extra);
    let asm = Assembly::new(&v, None, Path::new("qc.toml")).unwrap();
    let out = simulate(&asm, None, &RunConfig { duration_s: 1.0, ..Default::default() }).unwrap();
    // Static oracle: the sprung mass sits (m_s + m_u) g / k_t + m_s g / k_s below zero.
    let g = 9.81;
    let expect = -(285.0 * g / 160000.0 + 250.0 * g / 10000.0);
    let z_s = out.equilibrium.state[0];
    assert!((z_s - expect).abs() < 1e-9 * expect.abs(), "{z_s} vs {expect}");
}

/// The error of a 9 s run at 1 m/s over a 10 mm bump at x = 0.5 .. 0.6 m
/// with suspension damping `c` (N s/m) and the excursion guard at
/// `max_excursion_m` (m); panics if the run finishes.
fn over_a_bump(c: f64, max_excursion_m: f64) -> RunError {
    let mut v = quarter_car();
    v.connections[0].element = kv(16000.0, c);
    let asm = Assembly::new(&v, None, Path::new("qc.toml")).unwrap();
    let x: Vec<f64> = (0..=200).map(|i| i as f64 * 0.05).collect();
    let bump: Vec<f64> = x.iter().map(|&x| if (0.5..0.6).contains(&x) { 0.01 } else { 0.0 }).collect();
    let profile =
        ridelab_terrain::Terrain::from(ridelab_terrain::Profile::new(x, bump.clone(), bump).unwrap());
    // The default exponential integrator: steps of at most 1/256 s, so it
    // cannot step over the bump (0.1 s long at 1 m/s).
    let cfg = RunConfig { duration_s: 9.0, speed_m_per_s: 1.0, max_excursion_m, ..Default::default() };
    let Err(e) = simulate(&asm, Some(&profile), &cfg) else { panic!("the run finished") };
    e
}

#[test]
fn unbounded_growth_stops_with_time_dof_and_element() {
    // Negative damping: statically stable, dynamically unstable; the body
    // mode grows like exp(-c t / (2 m)) until it leaves the model's range.
    let e = over_a_bump(-1500.0, 1.0);
    match &e {
        RunError::Unbounded { t_s, state, excursion, limit, hint, .. } => {
            assert!(*t_s > 0.6 && *t_s < 9.0, "{t_s}");
            assert_eq!(*limit, 1.0);
            assert!(excursion.abs() > 1.0 && excursion.abs() < 1.1, "{excursion}");
            assert!(state == "z_s" || state == "z_u", "{state}");
            assert!(
                hint.contains("element most involved: `suspension`") || hint.contains("`tyre`"),
                "{hint}"
            );
        }
        other => panic!("expected Unbounded, got {other}"),
    }
    let msg = e.to_string();
    assert!(msg.contains("grows without bound at t = ") && msg.contains("from equilibrium"), "{msg}");
}

#[test]
fn divergence_past_the_integrators_bound_names_the_element_too() {
    // With the excursion guard out of the way the integrator's own bound
    // (|y| > 1e9) stops the run; the element is judged at the last sample.
    let e = over_a_bump(-20000.0, 1e12);
    match &e {
        RunError::Diverged { t_s, hint, .. } => {
            // The wheel mode grows at several hundred 1/s from rounding alone, so
            // the run fails within the first second, even before the bump.
            assert!(*t_s > 0.0 && *t_s < 1.0, "{t_s}");
            assert!(hint.contains("element most involved: `"), "{hint}");
        }
        other => panic!("expected Diverged, got {other}"),
    }
}
