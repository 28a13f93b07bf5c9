//! The built-in preset against docs/model-jiao2020.md (sections 5 and 9).

use ridelab_model::assembly::{Assembly, Inputs};
use ridelab_model::equilibrium::static_equilibrium;
use ridelab_model::linearise::{eigenvalues, jacobian, oscillatory_frequencies_hz};
use ridelab_model::presets::{by_name, jiao2020};
use ridelab_model::VehicleFile;

fn assembly(mount: &str) -> Assembly {
    let v = by_name("jiao2020").unwrap();
    Assembly::new(&v, Some(mount), &VehicleFile::preset_label("jiao2020")).unwrap()
}

fn flat() -> Inputs<'static> {
    Inputs { terrain: None, speed_m_per_s: 0.0, loads_on: false }
}

#[test]
fn static_equilibrium_matches_spec_section_5() {
    let asm = assembly("tri");
    let eq = static_equilibrium(&asm, &flat()).unwrap();
    let reference = [
        ("z_s", -0.0877123),
        ("z_c", -0.0254276),
        ("z_ff", -0.00879578),
        ("z_rf", -0.0336104),
        ("z_d", -0.00250126),
        ("phi_c", -0.0194651),
        ("phi_rf", -0.0164717),
        ("theta_c", -4.58911e-4),
        ("theta_ff", -8.69055e-5),
        ("theta_rf", -8.89227e-5),
        ("theta_d", -2.89861e-5),
    ];
    for (name, want) in reference {
        let got = eq.state[asm.dof_index(name).unwrap()];
        let rel = ((got - want) / want).abs();
        assert!(rel < 1e-4, "{name}: got {got:e}, spec {want:e}, rel {rel:e}");
    }
    // Internal states: soil compressions (Delta = r - w at the soil points) and tyre nodes.
    let n = asm.n_dof();
    let state = |s: &str| eq.state[2 * n + asm.state_names.iter().position(|(k, _)| k == s).unwrap()];
    for (name, want) in [("rear tyre left.u", -0.0142016), ("rear tyre right.u", -0.0141503)] {
        let got = state(name);
        assert!(((got - want) / want).abs() < 1e-4, "{name}: {got} vs {want}");
    }
    // The soil "half compressions" of model §5 are the Kelvin-Voigt compressions
    // s_kv = k_sp*Delta/(k_sp + k_se) (0.870 of the penetration Delta).
    for (name, want) in
        [("soil under drum, left half.s_kv", 2.19152e-3), ("soil under drum, right half.s_kv", 2.16051e-3)]
    {
        let got = state(name);
        assert!(((got - want) / want).abs() < 1e-4, "{name}: {got} vs {want}");
    }
    // Every rate is zero at equilibrium (mixed units; the largest is an acceleration).
    assert!(eq.residual < 1e-8, "residual {}", eq.residual);
}

#[test]
fn joint_heave_bushing_is_in_tension_at_rest() {
    // model §3 note J: about -21 kN.
    let asm = assembly("tri");
    let eq = static_equilibrium(&asm, &flat()).unwrap();
    let forces = asm.connection_forces(0.0, &eq.state, &flat());
    let i = asm.connections.iter().position(|c| c.name == "articulation joint, vertical").unwrap();
    assert!(forces[i] < -20e3 && forces[i] > -22e3, "joint force {}", forces[i]);
}

#[test]
fn linearised_tri_modes_match_spec_section_9() {
    let asm = assembly("tri");
    let eq = static_equilibrium(&asm, &flat()).unwrap();
    let jac = jacobian(&asm, 0.0, &eq.state, &flat());
    let f = oscillatory_frequencies_hz(&eigenvalues(&jac).unwrap());
    let spec = [1.76, 1.89, 2.24, 4.55, 5.07, 7.27, 8.42, 13.8, 16.3];
    let below_60: Vec<f64> = f.iter().copied().filter(|&x| x < 60.0).collect();
    assert_eq!(below_60.len(), spec.len(), "frequencies below 60 Hz: {below_60:?}");
    for (got, want) in below_60.iter().zip(spec) {
        assert!(((got - want) / want).abs() < 0.01, "mode {got:.3} Hz vs spec {want} Hz; all: {f:?}");
    }
    assert!(f.iter().any(|&x| x > 60.0), "joint modes above 60 Hz: {f:?}");
}

#[test]
fn every_mount_kind_has_an_equilibrium_with_the_same_static_cab_position() {
    // HPI/PI keep the TRI static stiffness (k_e = k_r) and v = delta at rest, so
    // every kind's equilibrium equals TRI's (model §4.3: "k_r = k_e").
    let tri = static_equilibrium(&assembly("tri"), &flat()).unwrap();
    for kind in jiao2020::MOUNT_KINDS {
        let asm = assembly(kind);
        let eq = static_equilibrium(&asm, &flat()).unwrap();
        for i in 0..asm.n_dof() {
            assert!((eq.state[i] - tri.state[i]).abs() < 1e-10, "{kind} {}", asm.dof_names[i]);
        }
    }
}

#[test]
fn preset_exports_and_reads_back_identically() {
    let v = jiao2020::vehicle();
    let text = v.to_toml_string();
    let back = VehicleFile::from_toml_str(&text, std::path::Path::new("exported.toml")).unwrap();
    assert_eq!(v, back);
}

/// With the drum on unilateral soil, Newton's method from the usual start
/// lifted the drum off in an iterate and pitched a rear tyre off the
/// ground on 4 of 40 terrain seeds (6, 9, 24 and 39; the run stopped as
/// "singular, no support for `rear tyre left.u`"). The equilibrium is now
/// found through the bilateral soil's (equilibrium.rs module docs): for
/// every one of those seeds it exists, the drum rests on its soil, and it
/// equals the bilateral soil's equilibrium, since the soil is loaded at rest.
#[test]
fn unilateral_soil_has_an_equilibrium_on_every_seed_that_failed() {
    let mut unilateral = by_name("jiao2020").unwrap();
    for c in &mut unilateral.connections {
        if let ridelab_model::elements::Element::ElastoplasticSoil(s) = &mut c.element {
            s.unilateral = true;
        }
    }
    let label = VehicleFile::preset_label("jiao2020");
    let asm = Assembly::new(&unilateral, Some("tri"), &label).unwrap();
    let bilateral = assembly("tri");
    for seed in [6, 9, 24, 39] {
        let mut spec = unilateral.default_terrain();
        spec.seed = seed;
        let (lo, hi) = asm.terrain_range_m(0.83, 1.0).unwrap();
        let profile = ridelab_terrain::Terrain::from(ridelab_terrain::generate(&spec, lo, hi).unwrap());
        let inputs = Inputs { terrain: Some(&profile), speed_m_per_s: 0.0, loads_on: false };
        let eq = static_equilibrium(&asm, &inputs).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        assert!(eq.residual < 1e-6, "seed {seed}: residual {}", eq.residual);
        let reference = static_equilibrium(&bilateral, &inputs).unwrap();
        let worst = eq.state.iter().zip(&reference.state).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(worst < 1e-9, "seed {seed}: {worst} from the bilateral soil's equilibrium");
    }
}
