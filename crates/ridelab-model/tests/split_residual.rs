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
        let profile = ridelab_terrain::generate(&v.default_terrain(), lo, hi).unwrap();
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
