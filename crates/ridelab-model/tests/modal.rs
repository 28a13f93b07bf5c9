//! Modal analysis: a 2-DOF quarter car against the roots of its
//! characteristic quartic (Durand-Kerner, polished by Newton), and the
//! preset's TRI modes against spec section 9.

use ridelab_model::modal::modal_analysis;
use ridelab_model::presets::by_name;
use ridelab_model::test_support::{Cx, QuarterCar};
use ridelab_model::{Assembly, VehicleFile};
use std::ops::{Add, Div, Mul, Sub}; // the oracles call a.mul(b) etc.

/// Value and derivative of the polynomial `sum(a[k]*x^k)`.
fn horner(a: &[f64], x: Cx) -> (Cx, Cx) {
    let (mut p, mut d) = (Cx(0.0, 0.0), Cx(0.0, 0.0));
    for &c in a.iter().rev() {
        d = d.mul(x).add(p);
        p = p.mul(x).add(Cx(c, 0.0));
    }
    (p, d)
}

/// All roots of `sum(a[k]*x^k)` by Durand-Kerner iteration, then Newton.
fn roots(a: &[f64]) -> Vec<Cx> {
    let deg = a.len() - 1;
    let lead = a[deg];
    let monic: Vec<f64> = a.iter().map(|c| c / lead).collect();
    let r0 = 1.0 + monic[..deg].iter().fold(0.0f64, |m, c| m.max(c.abs()));
    let mut z: Vec<Cx> = (0..deg)
        .map(|k| {
            let t = 0.4 + 2.0 * std::f64::consts::PI * k as f64 / deg as f64;
            Cx(r0 * t.cos(), r0 * t.sin())
        })
        .collect();
    for _ in 0..2000 {
        for i in 0..deg {
            let (p, _) = horner(&monic, z[i]);
            let mut den = Cx(1.0, 0.0);
            for j in 0..deg {
                if j != i {
                    den = den.mul(z[i].sub(z[j]));
                }
            }
            z[i] = z[i].sub(p.div(den));
        }
    }
    for zi in &mut z {
        for _ in 0..5 {
            let (p, d) = horner(&monic, *zi);
            if d.abs() > 0.0 {
                *zi = zi.sub(p.div(d));
            }
        }
    }
    z
}

/// The shared quarter car (`ridelab_model::test_support`).
fn quarter_car(ms: f64, mu: f64, ks: f64, cs: f64, kt: f64, ct: f64) -> Assembly {
    QuarterCar::new(ms, mu, ks, cs, kt, ct).assembly().unwrap()
}

#[test]
fn quarter_car_eigenvalues_equal_the_roots_of_the_characteristic_quartic() {
    for &(ms, mu, ks, cs, kt, ct) in
        &[(400.0, 40.0, 2.0e4, 1500.0, 2.0e5, 0.0), (250.0, 35.0, 1.6e4, 900.0, 1.8e5, 150.0)]
    {
        let asm = quarter_car(ms, mu, ks, cs, kt, ct);
        let m = modal_analysis(&asm).unwrap();
        // det([ms l^2 + cs l + ks, -(cs l + ks); -(cs l + ks), mu l^2 + (cs+ct) l + ks+kt]) = 0
        let a = [
            ks * kt,
            cs * (ks + kt) + ks * (cs + ct) - 2.0 * cs * ks,
            ms * (ks + kt) + cs * (cs + ct) + ks * mu - cs * cs,
            ms * (cs + ct) + cs * mu,
            ms * mu,
        ];
        let mut want: Vec<Cx> = roots(&a).into_iter().filter(|r| r.1 > 0.0).collect();
        want.sort_by(|x, y| x.abs().total_cmp(&y.abs()));
        assert_eq!(m.modes.len(), 2, "{:?}", m.modes);
        assert!(m.first_order.is_empty());
        for (mode, w) in m.modes.iter().zip(&want) {
            let got = Cx(mode.eigenvalue.re, mode.eigenvalue.im);
            let rel = got.sub(*w).abs() / w.abs();
            eprintln!("quarter car: eigenvalue {got:?}, root {w:?}, rel {rel:.1e}");
            assert!(rel < 1e-9, "{got:?} vs {w:?}: {rel:e}");
            let wn = w.abs() / (2.0 * std::f64::consts::PI);
            assert!((mode.frequency_hz - wn).abs() < 1e-9 * wn);
            assert!((mode.damping_ratio + w.0 / w.abs()).abs() < 1e-9);
        }
        // Body bounce first: the body dominates its kinetic energy; wheel hop second.
        let lo = &m.modes[0];
        assert_eq!(lo.shape[0].dof, "z_s");
        assert!((lo.shape[0].re - 1.0).abs() < 1e-12 && lo.shape[0].im.abs() < 1e-12);
        assert!(lo.kinetic_energy[0].share > 0.9, "{:?}", lo.kinetic_energy);
        assert!(m.modes[1].kinetic_energy[1].share > 0.9, "{:?}", m.modes[1].kinetic_energy);
        // Bounce: the soft suspension takes most of the strain energy; hop: the tyre.
        assert!(lo.strain_energy[0].share > 0.8, "{:?}", lo.strain_energy);
        assert!(m.modes[1].strain_energy[1].share > 0.8, "{:?}", m.modes[1].strain_energy);
    }
}

#[test]
fn preset_tri_modes_match_spec_section_9() {
    let v = by_name("jiao2020").unwrap();
    let asm = Assembly::new(&v, Some("tri"), &VehicleFile::preset_label("jiao2020")).unwrap();
    let m = modal_analysis(&asm).unwrap();
    let f: Vec<f64> = m.modes.iter().map(|m| m.frequency_hz).collect();
    let spec = [1.76, 1.89, 2.24, 4.55, 5.07, 7.27, 8.42, 13.8, 16.3];
    let below_60: Vec<f64> = f.iter().copied().filter(|&x| x < 60.0).collect();
    assert_eq!(below_60.len(), spec.len(), "{f:?}");
    for (got, want) in below_60.iter().zip(spec) {
        assert!(((got - want) / want).abs() < 0.01, "{got} vs {want}; all {f:?}");
    }
    for mode in &m.modes {
        let t: f64 = mode.kinetic_energy.iter().map(|s| s.share).sum();
        let v: f64 = mode.strain_energy.iter().map(|s| s.share).sum();
        assert!((t - 1.0).abs() < 1e-12 && (v - 1.0).abs() < 1e-12);
        let big = mode.shape.iter().fold(0.0f64, |m, e| m.max(e.re.hypot(e.im)));
        assert!((big - 1.0).abs() < 1e-12);
    }
    // Internal states (soil Kelvin-Voigt, tyre nodes) give real eigenvalues.
    assert!(!m.first_order.is_empty());
    assert!(m.first_order.iter().all(|f| f.time_constant_s.is_some_and(|t| t > 0.0)));
}
