//! Property tests over random valid vehicles: trees of 1-4 heave bodies,
//! each hung from an earlier body or from the ground by a spring-damper,
//! some with an extra spring to the ground; masses 20-2000 kg, stiffnesses
//! 5e3-5e5 N/m, damping 0-3000 N s/m (physical ranges for ride models).
//!
//! (a) From static equilibrium with zero input (no terrain, no loads) the
//!     vehicle stays at rest.
//! (b) With linear springs and no dampers (passive, undamped) the energy
//!     never grows once the terrain input has passed, beyond the
//!     integrator's tolerance; with dampers it never grows at all.
//! (c) Results do not depend on the order in which bodies and connections
//!     are listed.

use proptest::prelude::*;
use ridelab_model::solver::exprk::ExpRkOptions;
use ridelab_model::solver::{Dopri5Options, Integrator, Stepping, Tolerance};
use ridelab_model::{simulate, Assembly, RunConfig, RunOutput, VehicleFile};
use ridelab_terrain::Profile;
use std::path::Path;

#[derive(Debug, Clone)]
struct Body {
    mass_kg: f64,
    /// None: hung from the ground; Some(j): from body j < this one.
    parent: Option<usize>,
    stiffness_n_per_m: f64,
    damping_n_s_per_m: f64,
    /// An extra spring to the ground, N/m.
    ground_spring_n_per_m: Option<f64>,
}

fn body(index: usize) -> impl Strategy<Value = Body> {
    let parent = if index == 0 { Just(None).boxed() } else { prop::option::of(0..index).boxed() };
    (20.0..2000.0f64, parent, 5e3..5e5f64, 0.0..3000.0f64, prop::option::of(5e3..5e5f64)).prop_map(
        |(mass_kg, parent, stiffness_n_per_m, damping_n_s_per_m, ground_spring_n_per_m)| Body {
            mass_kg,
            parent,
            stiffness_n_per_m,
            damping_n_s_per_m,
            ground_spring_n_per_m,
        },
    )
}

fn vehicle() -> impl Strategy<Value = Vec<Body>> {
    (1usize..=4).prop_flat_map(|n| (0..n).map(body).collect::<Vec<_>>())
}

/// The vehicle as a TOML file, bodies and connections listed in the orders
/// given (`body_order[k]` is the body written k-th), damping scaled by `c_scale`.
fn toml(bodies: &[Body], body_order: &[usize], conn_order: &[usize], c_scale: f64) -> String {
    let mut s = String::from("[vehicle]\nname = \"random\"\n");
    for &i in body_order {
        s += &format!(
            "\n[[body]]\nname = \"b{i}\"\nmass_kg = {}\ndofs = {{ z = \"z{i}\" }}\n",
            bodies[i].mass_kg
        );
    }
    let mut conns = Vec::new();
    for (i, b) in bodies.iter().enumerate() {
        let lower = match b.parent {
            Some(j) => format!("{{ body = \"b{j}\" }}"),
            None => "{ track = \"left\", x_m = 0.0 }".to_string(),
        };
        conns.push(format!(
            "\n[[connection]]\nname = \"c{i}\"\nupper = {{ body = \"b{i}\" }}\nlower = {lower}\nelement = {{ kind = \"kelvin_voigt\", stiffness_n_per_m = {}, damping_n_s_per_m = {} }}\n",
            b.stiffness_n_per_m,
            b.damping_n_s_per_m * c_scale
        ));
        if let Some(k) = b.ground_spring_n_per_m {
            conns.push(format!(
                "\n[[connection]]\nname = \"g{i}\"\nupper = {{ body = \"b{i}\" }}\nlower = {{ track = \"right\", x_m = 0.0 }}\nelement = {{ kind = \"kelvin_voigt\", stiffness_n_per_m = {k}, damping_n_s_per_m = 0.0 }}\n"
            ));
        }
    }
    for &k in conn_order {
        s += &conns[k % conns.len()];
    }
    s
}

fn n_connections(bodies: &[Body]) -> usize {
    bodies.len() + bodies.iter().filter(|b| b.ground_spring_n_per_m.is_some()).count()
}

fn assemble(text: &str) -> Assembly {
    let v = VehicleFile::from_toml_str(text, Path::new("random.toml")).expect("a valid vehicle");
    Assembly::new(&v, None, Path::new("random.toml")).unwrap()
}

/// A 20 mm raised-cosine bump between x = 0.2 and 0.5 m on both tracks, flat elsewhere.
fn bump() -> ridelab_terrain::Terrain {
    let x: Vec<f64> = (0..=400).map(|i| i as f64 * 0.01).collect();
    let z: Vec<f64> = x
        .iter()
        .map(|&x| {
            if (0.2..=0.5).contains(&x) {
                0.01 * (1.0 - (2.0 * std::f64::consts::PI * (x - 0.2) / 0.3).cos())
            } else {
                0.0
            }
        })
        .collect();
    Profile::new(x, z.clone(), z).unwrap().into()
}

/// DOPRI5 at `rtol` (atol `rtol * 1e-3`), steps up to 5 ms: the
/// integrator the bounds of the properties below are written for.
fn tight(duration_s: f64, rtol: f64) -> RunConfig {
    let integrator = Integrator::Dopri5(Dopri5Options {
        stepping: Stepping::Adaptive { rtol, atol: rtol * 1e-3 },
        max_step_s: 0.005,
        ..Default::default()
    });
    RunConfig { duration_s, speed_m_per_s: 1.0, sample_rate_hz: 256.0, integrator, ..Default::default() }
}

/// The exponential integrator under error control at `rtol` (atol
/// `rtol * 1e-3`), its default largest step (1/256 s).
fn exponential(duration_s: f64, rtol: f64) -> RunConfig {
    let integrator = Integrator::Exponential(ExpRkOptions {
        tolerance: Some(Tolerance { rtol, atol: rtol * 1e-3 }),
        ..Default::default()
    });
    RunConfig { duration_s, speed_m_per_s: 1.0, sample_rate_hz: 256.0, integrator, ..Default::default() }
}

/// The full state `[q, q_dot]` at sample k (Kelvin-Voigt elements have no internal states).
fn state_at(out: &RunOutput, k: usize) -> Vec<f64> {
    let q = out.series.iter().map(|s| s.displacement[k]);
    let qd = out.series.iter().map(|s| s.velocity[k]);
    q.chain(qd).collect()
}

/// Property (a) for one vehicle (see the proptest below).
fn stays_at_rest(bodies: &[Body]) -> Result<(), TestCaseError> {
    let order: Vec<usize> = (0..bodies.len()).collect();
    let conns: Vec<usize> = (0..n_connections(bodies)).collect();
    let asm = assemble(&toml(bodies, &order, &conns, 1.0));
    let t = 2.0;
    let out = simulate(&asm, None, &tight(t, 1e-8)).unwrap();
    let y = &out.equilibrium.state;
    let jac = asm.jacobian(
        0.0,
        y,
        &ridelab_model::assembly::Inputs { terrain: None, speed_m_per_s: 0.0, loads_on: false },
    );
    let n = asm.n_dof();
    let stiff = jac[n..2 * n]
        .iter()
        .map(|row| row.iter().zip(y).map(|(a, b)| (a * b).abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let r = out.equilibrium.residual + 1e-12 * (9.81 + stiff);
    for s in &out.series {
        let q0 = out.equilibrium.state[s.dof];
        for (k, (&q, &a)) in s.displacement.iter().zip(&s.acceleration).enumerate() {
            prop_assert!(a.abs() <= 2.0 * r, "acceleration {a} m/s^2 at sample {k}, bound {}", 2.0 * r);
            prop_assert!((q - q0).abs() <= r * t * t, "drift {} m at sample {k}", q - q0);
        }
    }
    Ok(())
}

/// A case proptest once drew that an absolute rounding allowance
/// (1e-12 g) did not cover: a stiff spring between two light bodies.
#[test]
fn stiff_light_chain_stays_at_rest() {
    let bodies = [
        Body {
            mass_kg: 20.0,
            parent: None,
            stiffness_n_per_m: 5000.0,
            damping_n_s_per_m: 0.0,
            ground_spring_n_per_m: None,
        },
        Body {
            mass_kg: 20.0,
            parent: Some(0),
            stiffness_n_per_m: 300624.70014786825,
            damping_n_s_per_m: 0.0,
            ground_spring_n_per_m: None,
        },
    ];
    stays_at_rest(&bodies).unwrap();
}

proptest! {
    // Seeded: every run draws the same 24 vehicles.
    #![proptest_config(ProptestConfig {
        cases: 24,
        rng_seed: proptest::test_runner::RngSeed::Fixed(20261214),
        ..ProptestConfig::default()
    })]

    /// (a) At rest stays at rest. The equilibrium residual r (largest |f_i|)
    /// is what can move it, plus rounding: a relative error e of the state
    /// gives accelerations up to e * S, S = max_i sum_j |J_ij y_j| over the
    /// acceleration rows (the largest spring force per mass in play, which
    /// for stiff springs far exceeds g), and e stays below 1e-12 over the
    /// run's few hundred steps (1e-16 per operation). So accelerations stay
    /// within r + 1e-12 (g + S), and over T the drift is at most that times
    /// T^2 / 2.
    #[test]
    fn equilibrium_with_zero_input_stays_at_rest(bodies in vehicle()) {
        stays_at_rest(&bodies)?;
    }

    /// (b) A passive undamped vehicle: once the bump has passed every
    /// ground point (t >= 0.5 s at 1 m/s) no more work is done on it, so
    /// its energy (kinetic + gravity + springs, `Assembly::linear_energy`)
    /// stays constant up to the integrator's error. DOPRI5 keeps each
    /// step's local error within rtol of the state, so the energy error of
    /// n steps is bounded by about 2 * rtol * n times the energy of motion;
    /// growth beyond that fails. With dampers the energy must not grow at
    /// all (beyond the same bound).
    #[test]
    fn energy_never_grows_in_a_passive_model(bodies in vehicle(), damped in any::<bool>()) {
        let order: Vec<usize> = (0..bodies.len()).collect();
        let conns: Vec<usize> = (0..n_connections(&bodies)).collect();
        let asm = assemble(&toml(&bodies, &order, &conns, if damped { 1.0 } else { 0.0 }));
        let rtol = 1e-9;
        let out = simulate(&asm, Some(&bump()), &tight(2.5, rtol)).unwrap();
        let e_rest = asm.linear_energy(&out.equilibrium.state);
        let k_start = out.time_s.iter().position(|&t| t >= 0.5).unwrap();
        let e_start = asm.linear_energy(&state_at(&out, k_start));
        let motion = e_start - e_rest;
        prop_assert!(motion > 0.0, "the bump must set the vehicle moving ({motion} J)");
        let bound = 2.0 * rtol * out.stats.accepted as f64 * motion;
        let mut worst = f64::NEG_INFINITY;
        for k in k_start..out.time_s.len() {
            let e = asm.linear_energy(&state_at(&out, k));
            worst = worst.max(e - e_start);
            prop_assert!(e - e_start <= bound,
                "energy grew by {} J at t = {} s (motion {motion} J, bound {bound} J)", e - e_start, out.time_s[k]);
        }
        if !damped {
            // Undamped: also no loss beyond the bound (the energy is conserved).
            let e_end = asm.linear_energy(&state_at(&out, out.time_s.len() - 1));
            prop_assert!((e_end - e_start).abs() <= bound, "undamped energy changed by {} J", e_end - e_start);
        }
        let _ = worst;
    }

    /// (b') The same property with the exponential integrator under its
    /// error control. Its accepted steps keep the RMS norm of the error
    /// estimate within the tolerance, so a component's local error is at
    /// most sqrt(m) times `atol + rtol |y|` (m states); the bound is then
    /// DOPRI5's times sqrt(m), with every step accepted within the
    /// tolerance (no step forced at the finest level).
    #[test]
    fn energy_never_grows_in_a_passive_model_exponential(bodies in vehicle(), damped in any::<bool>()) {
        let order: Vec<usize> = (0..bodies.len()).collect();
        let conns: Vec<usize> = (0..n_connections(&bodies)).collect();
        let asm = assemble(&toml(&bodies, &order, &conns, if damped { 1.0 } else { 0.0 }));
        let rtol = 1e-8;
        let out = simulate(&asm, Some(&bump()), &exponential(2.5, rtol)).unwrap();
        prop_assert_eq!(out.stats.unmet_steps, 0);
        let e_rest = asm.linear_energy(&out.equilibrium.state);
        let k_start = out.time_s.iter().position(|&t| t >= 0.5).unwrap();
        let e_start = asm.linear_energy(&state_at(&out, k_start));
        let motion = e_start - e_rest;
        prop_assert!(motion > 0.0, "the bump must set the vehicle moving ({motion} J)");
        let m = (asm.n_state() as f64).sqrt();
        let bound = 2.0 * m * rtol * out.stats.accepted as f64 * motion;
        for k in k_start..out.time_s.len() {
            let e = asm.linear_energy(&state_at(&out, k));
            prop_assert!(e - e_start <= bound,
                "energy grew by {} J at t = {} s (motion {motion} J, bound {bound} J)", e - e_start, out.time_s[k]);
        }
        if !damped {
            let e_end = asm.linear_energy(&state_at(&out, out.time_s.len() - 1));
            prop_assert!((e_end - e_start).abs() <= bound, "undamped energy changed by {} J", e_end - e_start);
        }
    }

    /// (c) Listing order: the same vehicle with its bodies and connections
    /// shuffled gives the same run. Rounding differs (the sums run in
    /// another order) and with it the adaptive step sequence, so the runs
    /// agree to the integrator's tolerance (rtol 1e-10): accelerations to
    /// 1e-6 of their largest value, equilibria to 1e-12.
    #[test]
    fn listing_order_does_not_matter(
        bodies in vehicle(),
        body_keys in prop::collection::vec(any::<u32>(), 4),
        conn_keys in prop::collection::vec(any::<u32>(), 8),
    ) {
        let nb = bodies.len();
        let nc = n_connections(&bodies);
        let order: Vec<usize> = (0..nb).collect();
        let conns: Vec<usize> = (0..nc).collect();
        let mut shuffled_bodies = order.clone();
        shuffled_bodies.sort_by_key(|&i| body_keys[i]);
        let mut shuffled_conns = conns.clone();
        shuffled_conns.sort_by_key(|&i| conn_keys[i]);
        let a = assemble(&toml(&bodies, &order, &conns, 1.0));
        let b = assemble(&toml(&bodies, &shuffled_bodies, &shuffled_conns, 1.0));
        let (x, y) = (simulate(&a, Some(&bump()), &tight(1.5, 1e-10)).unwrap(),
                      simulate(&b, Some(&bump()), &tight(1.5, 1e-10)).unwrap());
        prop_assert_eq!(x.time_s.len(), y.time_s.len());
        for (i, name) in a.dof_names.iter().enumerate() {
            let j = b.dof_index(name).unwrap();
            let (ea, eb) = (x.equilibrium.state[i], y.equilibrium.state[j]);
            prop_assert!((ea - eb).abs() <= 1e-12 * ea.abs().max(1e-6), "equilibrium {}: {} vs {}", name, ea, eb);
            let (sa, sb) = (x.dof(i).unwrap(), y.dof(j).unwrap());
            let scale = sa.acceleration.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (k, (p, q)) in sa.acceleration.iter().zip(&sb.acceleration).enumerate() {
                prop_assert!((p - q).abs() <= 1e-6 * scale, "{} acceleration at sample {}: {} vs {}", name, k, p, q);
            }
        }
    }
}
