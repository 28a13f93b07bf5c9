//! The exponential integrator's nonlinear remainder `N = f - A_b z`,
//! evaluated element by element (`solver::residual`: only the nonlinear
//! and terrain-driven connections, no product with `J`), against the
//! reference form (the whole right-hand side minus one dense product
//! `J y`), on every mount of the preset and every branch (set of closed
//! tyre contacts), at states around the equilibrium and times along the
//! preset's random terrain.

use ridelab_model::assembly::Inputs;
use ridelab_model::equilibrium::static_equilibrium;
use ridelab_model::presets::by_name;
use ridelab_model::solver::exprk::SemilinearSystem;
use ridelab_model::solver::split::SplitAssembly;
use ridelab_model::{Assembly, VehicleFile};

#[test]
fn element_by_element_remainder_equals_the_dense_form() {
    let v = by_name("jiao2020").unwrap();
    let label = VehicleFile::preset_label("jiao2020");
    for kind in ["tri", "pi", "hi", "ahi", "hpi"] {
        let asm = Assembly::new(&v, Some(kind), &label).unwrap();
        let (lo, hi) = asm.terrain_range_m(0.83, 20.0).unwrap();
        let profile =
            ridelab_terrain::Terrain::from(ridelab_terrain::generate(&v.default_terrain(), lo, hi).unwrap());
        let inp = Inputs { terrain: Some(&profile), speed_m_per_s: 0.83, loads_on: true };
        let y_eq = static_equilibrium(&asm, &inp).unwrap().state;
        let split = SplitAssembly::new(&asm, &inp, &y_eq);
        assert_eq!(split.branches(), 4, "{kind}: two tyre contacts");
        let nz = split.state_len();
        let (mut n1, mut n2) = (vec![0.0; nz], vec![0.0; nz]);
        let mut signatures = std::collections::BTreeSet::new();
        for case in 0..40 {
            // Deterministic perturbations of up to 20 mm (rad) and 0.2 m/s,
            // large enough to lift the tyres off in some cases.
            let mut z = split.initial_state(0.0, &y_eq);
            for (i, zi) in z.iter_mut().enumerate().take(y_eq.len()) {
                let amp = if i < asm.n_dof() { 0.02 } else { 0.2 };
                *zi += amp * ((1.7 * i as f64 + 0.9 * case as f64).sin());
            }
            let t = 0.37 * case as f64;
            for b in 0..split.branches() {
                let s1 = split.nonlinear(b, t, &z, &mut n1);
                let s2 = split.nonlinear_dense(b, t, &z, &mut n2);
                assert_eq!(s1, s2, "{kind}: contact signatures");
                signatures.insert(s1);
                // The dense form cancels f against J y: its rounding is
                // relative to the larger of the two, which `scale` bounds.
                // Measured: at most 2e-15 of it.
                let scale = n2.iter().fold(1.0f64, |m, v| m.max(v.abs()));
                for (i, (a, r)) in n1.iter().zip(&n2).enumerate() {
                    assert!(
                        (a - r).abs() <= 1e-9 * scale,
                        "{kind}, branch {b}, case {case}: N[{i}] = {a} element by element, {r} dense"
                    );
                }
            }
        }
        assert!(signatures.len() >= 2, "{kind}: the cases should open some contacts: {signatures:?}");
    }
}

/// The time part of the exponential integrator's error estimate,
/// `D = N(t, z) - 2 N(t + h/2, z) + N(t + h, z)` at a fixed state: from
/// the ground-driven terms alone, skipping a linear law on a step whose
/// terrain input is linear (`SplitAssembly`'s `time_second_difference`),
/// against three evaluations of the whole `N` (`frozen_second_difference`),
/// on the preset (Bekker tyres always evaluated, the bilateral soil only
/// across a profile sample) and on a quarter car whose ground contact is
/// a unilateral soil (always evaluated) or a bilateral one (skipped on
/// linear steps), at states around the equilibrium, times along the
/// random terrain and two step sizes.
#[test]
fn time_part_from_the_ground_terms_equals_three_evaluations() {
    use ridelab_model::solver::exprk::frozen_second_difference;
    use std::path::Path;
    let quarter = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/vehicles/quarter_car_liftoff.toml"
    ))
    .unwrap();
    let bilateral = quarter.replace("unilateral = true", "unilateral = false");
    assert_ne!(bilateral, quarter);
    let preset = by_name("jiao2020").unwrap();
    let cases: Vec<(&str, VehicleFile, Option<&str>, bool)> = vec![
        ("jiao2020 hpi", preset.clone(), Some("hpi"), false),
        ("jiao2020 tri", preset, Some("tri"), false),
        (
            "quarter car, unilateral contact",
            VehicleFile::from_toml_str(&quarter, Path::new("q.toml")).unwrap(),
            None,
            false,
        ),
        (
            "quarter car, bilateral contact",
            VehicleFile::from_toml_str(&bilateral, Path::new("b.toml")).unwrap(),
            None,
            true,
        ),
    ];
    for (name, v, mount, skips) in cases {
        let asm = Assembly::new(&v, mount, Path::new(name)).unwrap();
        let (lo, hi) = asm.terrain_range_m(0.83, 20.0).unwrap();
        let profile =
            ridelab_terrain::Terrain::from(ridelab_terrain::generate(&v.default_terrain(), lo, hi).unwrap());
        let inp = Inputs { terrain: Some(&profile), speed_m_per_s: 0.83, loads_on: true };
        let y_eq = static_equilibrium(&asm, &inp).unwrap().state;
        let split = SplitAssembly::new(&asm, &inp, &y_eq);
        let nz = split.state_len();
        let (mut n_t, mut fast, mut full) = (vec![0.0; nz], vec![0.0; nz], vec![0.0; nz]);
        let mut scratch = [vec![0.0; nz], vec![0.0; nz]];
        let (mut skipped, mut evaluated) = (0, 0);
        for case in 0..200 {
            let mut z = split.initial_state(0.0, &y_eq);
            for (i, zi) in z.iter_mut().enumerate().take(y_eq.len()) {
                let amp = if i < asm.n_dof() { 0.005 } else { 0.05 };
                *zi += amp * ((1.3 * i as f64 + 0.7 * case as f64).sin());
            }
            let t = 0.0913 * case as f64;
            for h in [1.0 / 256.0, 1.0 / 1024.0] {
                for b in 0..split.branches() {
                    split.nonlinear(b, t, &z, &mut n_t);
                    let nonzero = split.time_second_difference(b, t, h, &z, &n_t, &mut fast, &mut scratch);
                    frozen_second_difference(&split, b, t, h, &z, &n_t, &mut full, &mut scratch);
                    if nonzero {
                        evaluated += 1;
                    } else {
                        skipped += 1;
                        assert!(fast.iter().all(|&v| v == 0.0), "{name}: a skipped time part is zero");
                    }
                    // Rounding relative to the largest N of the three
                    // evaluations (the full form cancels them).
                    let scale =
                        n_t.iter().chain(&scratch[0]).chain(&scratch[1]).fold(1.0f64, |m, v| m.max(v.abs()));
                    for (i, (a, r)) in fast.iter().zip(&full).enumerate() {
                        assert!(
                            (a - r).abs() <= 1e-12 * scale,
                            "{name}, case {case}, h {h}, branch {b}: D[{i}] = {a} from the ground terms, {r} from N"
                        );
                    }
                }
            }
        }
        assert!(evaluated > 0, "{name}: some steps cross a profile sample");
        assert_eq!(skipped > 0, skips, "{name}: skipped {skipped} of {}", skipped + evaluated);
    }
}
