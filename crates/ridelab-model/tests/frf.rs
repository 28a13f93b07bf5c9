//! Frequency response: a 2-DOF quarter car against its closed-form
//! transmissibility (terrain to body acceleration, wheel displacement) and
//! force receptance; the preset's inputs, outputs and wheelbase delay.

use ridelab_model::frf::{frf, log_frequencies, FrfOutput};
use ridelab_model::presets::by_name;
use ridelab_model::test_support::{Cx, QuarterCar};
use ridelab_model::vehicle::Quantity;
use ridelab_model::{Assembly, VehicleFile};
use ridelab_terrain::Track;
use std::f64::consts::PI;
use std::ops::{Add, Div, Mul, Sub}; // the oracles call a.mul(b) etc.

const QC: (f64, f64, f64, f64, f64, f64) = (400.0, 40.0, 2.0e4, 1500.0, 2.0e5, 120.0);

/// The shared quarter car (`ridelab_model::test_support`) with QC's
/// parameters and a shaker (an eccentric on the body) for the force input.
fn quarter_car() -> Assembly {
    let (ms, mu, ks, cs, kt, ct) = QC;
    QuarterCar::new(ms, mu, ks, cs, kt, ct)
        .with_toml(
            r#"
[[load]]
name = "shaker"
body = "sprung"
x_m = 0.0
y_m = 0.0

[load.law]
kind = "rotating_eccentric"
eccentric_moment_kg_m = 0.1
frequency_hz = 10.0
"#,
        )
        .assembly()
        .unwrap()
}

#[test]
fn quarter_car_frf_equals_closed_form() {
    let (ms, mu, ks, cs, kt, ct) = QC;
    let asm = quarter_car();
    let outputs = [
        FrfOutput { name: "body acc".into(), dof: "z_s".into(), quantity: Quantity::Acceleration },
        FrfOutput { name: "wheel disp".into(), dof: "z_u".into(), quantity: Quantity::Displacement },
        FrfOutput { name: "body vel".into(), dof: "z_s".into(), quantity: Quantity::Velocity },
    ];
    let freqs = log_frequencies(0.1, 100.0, 200);
    let r = frf(&asm, &outputs, &freqs).unwrap();
    assert_eq!(r.inputs.len(), 2);
    assert_eq!(r.inputs[0].name, "terrain under tyre");
    assert_eq!(r.inputs[1].unit, "N");
    assert_eq!(r.output_units, ["m/s^2", "m", "m/s"]);
    let mut worst = 0.0f64;
    for (k, &f) in freqs.iter().enumerate() {
        let w = 2.0 * PI * f;
        let s = Cx(0.0, w);
        let s2 = s.mul(s);
        let susp = Cx(ks, 0.0).add(Cx(cs, 0.0).mul(s));
        let tyre = Cx(kt, 0.0).add(Cx(ct, 0.0).mul(s));
        let d11 = Cx(ms, 0.0).mul(s2).add(susp);
        let d22 = Cx(mu, 0.0).mul(s2).add(susp).add(tyre);
        let det = d11.mul(d22).sub(susp.mul(susp));
        // Terrain r: Zb = susp*tyre/det, Zw = d11*tyre/det; force F on the body: Zb = d22/det, Zw = susp/det.
        let want = [
            [s2.mul(susp.mul(tyre).div(det)), s2.mul(d22.div(det))],
            [d11.mul(tyre).div(det), susp.div(det)],
            [s.mul(susp.mul(tyre).div(det)), s.mul(d22.div(det))],
        ];
        for (o, wo) in want.iter().enumerate() {
            for (i, w) in wo.iter().enumerate() {
                let got = Cx(r.h[k][o][i].0, r.h[k][o][i].1);
                let rel = got.sub(*w).abs() / w.abs();
                worst = worst.max(rel);
                assert!(rel < 1e-9, "{f} Hz output {o} input {i}: {got:?} vs {w:?} ({rel:e})");
            }
        }
    }
    eprintln!("quarter car FRF: worst relative difference {worst:.1e}");
    // One contact: the track FRF equals the contact's.
    let t = r.track(Track::Left, 1.0).unwrap().unwrap();
    assert_eq!(t[5][0], r.h[5][0][0]);
    assert!(r.track(Track::Right, 1.0).unwrap().is_none());
    assert!(r.track(Track::Left, 0.0).is_err());
}

#[test]
fn preset_inputs_outputs_and_static_gain() {
    let v = by_name("jiao2020").unwrap();
    let asm = Assembly::new(&v, Some("tri"), &VehicleFile::preset_label("jiao2020")).unwrap();
    let outputs = ridelab_model::frf::default_outputs(&v);
    let r = frf(&asm, &outputs, &[0.0, 1.0, 2.0]).unwrap();
    assert_eq!(r.inputs.len(), 5, "4 ground contacts and the eccentric");
    assert_eq!(r.output_units, ["m/s^2", "rad/s^2", "rad/s^2"]);
    // At 0 Hz accelerations vanish.
    assert!(r.h[0].iter().flatten().all(|c| c.0 == 0.0 && c.1 == 0.0));
    // Lifting all four contacts by 1 m lifts the whole machine by 1 m: the
    // seat displacement FRF summed over contacts is 1 at low frequency.
    let disp = [FrfOutput { name: "seat".into(), dof: "z_s".into(), quantity: Quantity::Displacement }];
    let r = frf(&asm, &disp, &[1e-4]).unwrap();
    let sum = r.h[0][0][..4].iter().fold((0.0, 0.0), |a, c| (a.0 + c.0, a.1 + c.1));
    assert!((sum.0 - 1.0).abs() < 1e-6 && sum.1.abs() < 1e-3, "{sum:?}");
    // Bad input: an unknown DOF and a negative frequency are errors, not panics.
    let bad = [FrfOutput { name: "x".into(), dof: "nope".into(), quantity: Quantity::Acceleration }];
    assert!(frf(&asm, &bad, &[1.0]).is_err());
    assert!(frf(&asm, &outputs, &[-1.0]).is_err());
}
