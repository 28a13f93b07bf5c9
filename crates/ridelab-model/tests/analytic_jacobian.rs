//! The analytic Jacobian against central differences of `Assembly::rhs`:
//! the preset with every mount kind at its equilibrium on flat ground and
//! at a perturbed state with non-zero velocities, and quarter cars with
//! every element kind (including a unilateral soil in and out of contact).

use faer::Mat;
use ridelab_model::assembly::{Assembly, Inputs};
use ridelab_model::equilibrium::static_equilibrium;
use ridelab_model::linearise::{analytic_jacobian, jacobian};
use ridelab_model::presets::{by_name, jiao2020};
use ridelab_model::VehicleFile;
use std::path::Path;

fn flat() -> Inputs<'static> {
    Inputs { terrain: None, speed_m_per_s: 0.0, loads_on: false }
}

/// Largest |analytic - fd| over each row's scale (largest |entry| of the row).
fn max_rel_diff(a: &Mat<f64>, b: &Mat<f64>) -> f64 {
    let mut worst = 0.0f64;
    for i in 0..a.nrows() {
        let scale = (0..a.ncols()).fold(0.0f64, |m, j| m.max(a[(i, j)].abs()).max(b[(i, j)].abs()));
        if scale == 0.0 {
            continue;
        }
        for j in 0..a.ncols() {
            worst = worst.max((a[(i, j)] - b[(i, j)]).abs() / scale);
        }
    }
    worst
}

fn check(asm: &Assembly, y: &[f64], what: &str) -> f64 {
    check_tol(asm, y, what, 1e-6)
}

fn check_tol(asm: &Assembly, y: &[f64], what: &str, tol: f64) -> f64 {
    let a = analytic_jacobian(asm, 0.0, y, &flat());
    let fd = jacobian(asm, 0.0, y, &flat());
    let d = max_rel_diff(&a, &fd);
    assert!(d < tol, "{what}: analytic vs central difference: {d:e}");
    d
}

/// A deterministic perturbation: displacements by ~1e-3 (m or rad),
/// velocities ~0.1-0.3 (m/s or rad/s), internal states by ~1e-4 of their units.
fn perturb(asm: &Assembly, y: &[f64]) -> Vec<f64> {
    let n = asm.n_dof();
    y.iter()
        .enumerate()
        .map(|(i, &v)| {
            let s = ((i as f64 + 1.0) * 1.618).sin();
            if i < n {
                v + 1e-3 * s
            } else if i < 2 * n {
                0.1 + 0.2 * s
            } else {
                v + 1e-4 * s
            }
        })
        .collect()
}

#[test]
fn preset_every_mount_kind_at_equilibrium_and_perturbed() {
    let v = by_name("jiao2020").unwrap();
    for kind in jiao2020::MOUNT_KINDS {
        let asm = Assembly::new(&v, Some(kind), &VehicleFile::preset_label("jiao2020")).unwrap();
        let eq = static_equilibrium(&asm, &flat()).unwrap();
        let d0 = check(&asm, &eq.state, &format!("{kind} at equilibrium"));
        let yp = perturb(&asm, &eq.state);
        let d1 = check(&asm, &yp, &format!("{kind} perturbed"));
        eprintln!("{kind}: equilibrium {d0:.2e}, perturbed {d1:.2e}");
    }
}

fn quarter_car(mount: &str, soil: &str) -> Assembly {
    let text = format!(
        r#"
[vehicle]
name = "quarter car"
gravity_m_per_s2 = 9.81

[[body]]
name = "body"
mass_kg = 400.0
pitch_inertia_kg_m2 = 300.0
dofs = {{ z = "z_b", pitch = "phi_b" }}

[[body]]
name = "wheel"
mass_kg = 40.0
dofs = {{ z = "z_w" }}

[[connection]]
name = "suspension"
upper = {{ body = "body", x_m = 0.2 }}
lower = {{ body = "wheel" }}
element = {mount}

[[connection]]
name = "pitch spring"
upper = {{ body = "body", x_m = -0.5 }}
lower = {{ track = "left", x_m = -0.5 }}
element = {{ kind = "kelvin_voigt", stiffness_n_per_m = 5e4, damping_n_s_per_m = 300.0 }}

[[connection]]
name = "ground"
upper = {{ body = "wheel" }}
lower = {{ track = "left", x_m = 0.0 }}
element = {soil}
"#
    );
    let v = VehicleFile::from_toml_str(&text, Path::new("qc.toml")).unwrap();
    Assembly::new(&v, None, Path::new("qc.toml")).unwrap()
}

#[test]
fn quarter_cars_with_every_element_kind() {
    let mounts = [
        r#"{ kind = "kelvin_voigt", stiffness_n_per_m = 2e4, damping_n_s_per_m = 1500.0 }"#,
        r#"{ kind = "hydraulic_mount", stiffness_n_per_m = 2e4, damping_n_s_per_m = 200.0, orifice_damping_n_s2_per_m2 = 3e3 }"#,
        r#"{ kind = "hydro_pneumatic", surge_mass_kg = 5.0, static_stiffness_n_per_m = 2e4, viscous_stiffness_n_per_m = 3e4, surge_damping = 2e3, orifice_damping_n_s2_per_m2 = 1e3 }"#,
        r#"{ kind = "hydro_pneumatic", surge_mass_kg = 5.0, static_stiffness_n_per_m = 2e4, viscous_stiffness_n_per_m = 3e4, surge_damping = 2e3, surge_damping_exponent = 1.5, orifice_damping_n_s2_per_m2 = 0.0 }"#,
    ];
    let soils = [
        r#"{ kind = "kelvin_voigt", stiffness_n_per_m = 2e5, damping_n_s_per_m = 100.0 }"#,
        r#"{ kind = "elastoplastic_soil", plastic_stiffness_n_per_m = 1e6, elastic_stiffness_n_per_m = 2e5, elastic_damping_n_s_per_m = 3e3, unilateral = true }"#,
        r#"{ kind = "bekker_tyre", tyre_stiffness_n_per_m = 2e5, tyre_damping_n_s_per_m = 2e3, sinkage_exponent = 1.1, cohesive_modulus = 60.0, frictional_modulus = 5.88e6, contact_width_m = 0.2, contact_area_m2 = 0.05 }"#,
    ];
    for m in mounts {
        for s in soils {
            let asm = quarter_car(m, s);
            let eq = static_equilibrium(&asm, &flat()).unwrap();
            // |v|^1.5 at v = 0 has derivative 0, but its central difference
            // converges only as sqrt(h) (c_beta*sqrt(h) ~ 1e-6 of the row here).
            let tol = if m.contains("exponent = 1.5") { 1e-5 } else { 1e-6 };
            check_tol(&asm, &eq.state, &format!("{m} / {s} at equilibrium"), tol);
            check(&asm, &perturb(&asm, &eq.state), &format!("{m} / {s} perturbed"));
        }
    }
    // Unilateral soil lifted off: the wheel raised well above the ground.
    let asm = quarter_car(mounts[0], soils[1]);
    let mut y = perturb(&asm, &static_equilibrium(&asm, &flat()).unwrap().state);
    let iw = asm.dof_index("z_w").unwrap();
    y[iw] = 0.05;
    let a = analytic_jacobian(&asm, 0.0, &y, &flat());
    let s_row = 2 * asm.n_dof();
    assert_eq!(a[(s_row, iw)], 0.0, "lifted off: the soil force does not depend on the wheel");
    check(&asm, &y, "unilateral soil lifted off");
}

// ---------------------------------------------------------------------------
// Property test: random states.

use proptest::prelude::*;
use ridelab_model::assembly::End;
use ridelab_model::elements::Element;

/// Every connection's distance from its law's non-smooth point, in the
/// law's own variable: unilateral soil `Delta - s` (m), Bekker sinkage
/// `r - u` (m), `|v'|^beta` surge loss with beta != 2 `v'` (m/s). Central
/// differences straddling such a point are not a derivative, so states
/// within `margin` of one are skipped (they have probability ~1e-3 here).
fn clear_of_kinks(asm: &Assembly, y: &[f64]) -> bool {
    let n = asm.n_dof();
    asm.connections.iter().enumerate().all(|(ci, c)| {
        let k = asm.connection_kinematics(ci, 0.0, y, &flat());
        let e = &y[2 * n + c.state_offset..];
        match &c.element {
            Element::ElastoplasticSoil(s) => !s.unilateral || (k.delta() - e[0]).abs() > 1e-5,
            Element::BekkerTyre(_) => (k.w_lower - e[0]).abs() > 1e-5,
            Element::HydroPneumatic(h) => h.surge_damping_exponent == 2.0 || e[1].abs() > 1e-3,
            // The damper's sign switch, the stops' edges and their no-pull clamp.
            Element::SuspensionSeat(seat) => {
                let (d, dd) = (k.delta(), k.delta_dot());
                let r = seat.stroke_position_m(d).unwrap_or(0.0);
                let edges = [r - seat.compression_travel_m(), r + seat.extension_travel_m()];
                let clamp = [
                    seat.stop_stiffness_n_per_m * edges[0] + seat.stop_damping_n_s_per_m * dd,
                    seat.stop_stiffness_n_per_m * -edges[1] - seat.stop_damping_n_s_per_m * dd,
                ];
                dd.abs() > 1e-5
                    && edges.iter().all(|e| e.abs() > 1e-5)
                    && clamp.iter().all(|f| f.abs() > 1e-2)
            }
            _ => true,
        }
    })
}

/// A random state about the equilibrium `eq`: displacements +-20 mm or
/// +-20 mrad, velocities +-0.5 m/s or rad/s, internal states +-2 mm
/// (positions) or +-0.5 m/s (the surge-column velocity), from unit draws `u`.
fn random_state(asm: &Assembly, eq: &[f64], u: &[f64]) -> Vec<f64> {
    let n = asm.n_dof();
    eq.iter()
        .enumerate()
        .map(|(i, &v)| {
            let r = 2.0 * u[i % u.len()] - 1.0;
            if i < n {
                v + 0.02 * r
            } else if i < 2 * n || asm.state_names[i - 2 * n].1 == "m/s" {
                0.5 * r
            } else {
                v + 2e-3 * r
            }
        })
        .collect()
}

fn configurations() -> Vec<(String, Assembly)> {
    let v = by_name("jiao2020").unwrap();
    let mut all: Vec<(String, Assembly)> = jiao2020::MOUNT_KINDS
        .iter()
        .map(|k| {
            (
                format!("preset {k}"),
                Assembly::new(&v, Some(k), &VehicleFile::preset_label("jiao2020")).unwrap(),
            )
        })
        .collect();
    let soils = [
        r#"{ kind = "elastoplastic_soil", plastic_stiffness_n_per_m = 1e6, elastic_stiffness_n_per_m = 2e5, elastic_damping_n_s_per_m = 3e3, unilateral = true }"#,
        r#"{ kind = "bekker_tyre", tyre_stiffness_n_per_m = 2e5, tyre_damping_n_s_per_m = 2e3, sinkage_exponent = 1.1, cohesive_modulus = 60.0, frictional_modulus = 5.88e6, contact_width_m = 0.2, contact_area_m2 = 0.05 }"#,
    ];
    let mount = r#"{ kind = "hydro_pneumatic", surge_mass_kg = 5.0, static_stiffness_n_per_m = 2e4, viscous_stiffness_n_per_m = 3e4, surge_damping = 2e3, surge_damping_exponent = 1.5, orifice_damping_n_s2_per_m2 = 1e3 }"#;
    for s in soils {
        all.push((format!("quarter car, beta 1.5 HPI on {s}"), quarter_car(mount, s)));
    }
    // The suspension seat on the hpi cab: as shipped (its stops beyond the
    // states drawn) and with a 30 mm stroke, whose stops the states reach.
    let label = VehicleFile::preset_label("jiao2020");
    for stroke in [0.1, 0.03] {
        let mut seat = v.with_seat("suspension", &label).unwrap();
        for c in &mut seat.connections {
            if let Element::SuspensionSeat(s) = &mut c.element {
                s.stroke_m = stroke;
            }
        }
        all.push((
            format!("preset hpi, suspension seat, stroke {stroke} m"),
            Assembly::new(&seat, Some("hpi"), &label).unwrap(),
        ));
    }
    all
}

proptest! {
    // Seeded: every run draws the same 48 states.
    #![proptest_config(ProptestConfig {
        cases: 48,
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(20261214),
        ..ProptestConfig::default()
    })]

    /// Analytic Jacobian = central differences to 1e-6 of each row's scale,
    /// at random states, for the preset with every mount kind (Kelvin-Voigt,
    /// torsional Kelvin-Voigt, HPI and PI, HI, elastoplastic soil, Bekker
    /// tyres), the preset with its suspension seat (in and out of its end
    /// stops) and quarter cars with a unilateral soil
    /// (in and out of contact) and a beta = 1.5 surge loss.
    #[test]
    fn analytic_jacobian_equals_finite_differences_at_random_states(
        u in proptest::collection::vec(0.0f64..1.0, 64),
    ) {
        for (what, asm) in configurations() {
            let eq = static_equilibrium(&asm, &flat()).unwrap().state;
            let y = random_state(&asm, &eq, &u);
            prop_assume!(clear_of_kinks(&asm, &y));
            let a = analytic_jacobian(&asm, 0.0, &y, &flat());
            let fd = jacobian(&asm, 0.0, &y, &flat());
            let d = max_rel_diff(&a, &fd);
            prop_assert!(d < 1e-6, "{}: analytic vs central difference {:e}", what, d);
        }
    }
}

#[test]
fn the_property_test_covers_every_element_kind() {
    let mut kinds: Vec<&str> = configurations()
        .iter()
        .flat_map(|(_, a)| a.connections.iter().map(|c| c.element.kind_name()).collect::<Vec<_>>())
        .collect();
    kinds.sort_unstable();
    kinds.dedup();
    assert_eq!(
        kinds,
        [
            "bekker_tyre",
            "elastoplastic_soil",
            "hydraulic_mount",
            "hydro_pneumatic",
            "kelvin_voigt",
            "suspension_seat",
            "torsional_kelvin_voigt"
        ]
    );
    // Ground ends are present (terrain contacts are inputs, not states).
    assert!(configurations()
        .iter()
        .any(|(_, a)| a.connections.iter().any(|c| matches!(c.lower, End::Terrain { .. }))));
}
