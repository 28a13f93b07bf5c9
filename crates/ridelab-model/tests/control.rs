//! Semi-active control (`[controls]`): oracles on the quarter car of
//! `test_support` and on the preset.
//!
//! - A controller with `c_min = c_max =` the passive value is the passive run to round-off.
//! - Energy balance: with no input (free decay from a kick, flat ground)
//!   the energy the controlled damper dissipates, `int c(t) v_rel^2 dt`
//!   from the valve state, equals the drop of the stored energy.
//! - Ideal skyhook: a controlled damper from the sprung mass to a still
//!   reference (the right track, held flat) under continuous skyhook is
//!   the skyhook damper `c_sky`; the sprung mass's steady response to a
//!   sinusoidal track matches the analytic transmissibility of the
//!   skyhook quarter car.

use ridelab_model::solver::exprk::ExpRkOptions;
use ridelab_model::solver::{Integrator, Tolerance};
use ridelab_model::test_support::{Cx, QuarterCar, QUARTER_CAR_LABEL};
use ridelab_model::{simulate_into, Assembly, RunConfig, RunError, SampleSink, VehicleFile};
use ridelab_terrain::{Profile, Terrain};
use std::f64::consts::PI;
use std::path::Path;

/// Every sample's time, state and rate.
#[derive(Default)]
struct All {
    t: Vec<f64>,
    y: Vec<Vec<f64>>,
    dy: Vec<Vec<f64>>,
}

impl SampleSink for All {
    fn push(&mut self, t: f64, y: &[f64], dy: &[f64]) -> Result<(), RunError> {
        self.t.push(t);
        self.y.push(y.to_vec());
        self.dy.push(dy.to_vec());
        Ok(())
    }
}

fn controls(law: &str, c_min: f64, c_max: f64, extra: &str) -> String {
    format!(
        r#"
[controls]
default = "passive"

[controls.variants.on]
source = "test"

[[controls.variants.on.controllers]]
name = "suspension"
connections = ["suspension"]
parameter = "damping_n_s_per_m"
law = {law}
c_min_n_s_per_m = {c_min:?}
c_max_n_s_per_m = {c_max:?}
valve_time_constant_s = 0.01
{extra}
"#
    )
}

fn assembly(v: &VehicleFile, control: &str) -> Assembly {
    let label = Path::new(QUARTER_CAR_LABEL);
    Assembly::new(&v.with_control(control, label).unwrap(), None, label).unwrap()
}

fn run(asm: &Assembly, profile: Option<&Terrain>, config: &RunConfig) -> All {
    let mut all = All::default();
    simulate_into(asm, profile, config, &mut all).unwrap();
    all
}

/// A smooth two-track profile: three sines on the left track, the right flat.
fn sines(length_m: f64, dx: f64, amplitude_m: f64, wavelengths_m: &[f64]) -> Terrain {
    let n = (length_m / dx) as usize + 1;
    let left = (0..n)
        .map(|i| wavelengths_m.iter().map(|l| amplitude_m * (2.0 * PI * i as f64 * dx / l).sin()).sum())
        .collect();
    Terrain::from(Profile::uniform(0.0, dx, left, vec![0.0; n]).unwrap())
}

#[test]
fn equal_limits_at_the_passive_damping_equal_the_passive_run_to_round_off() {
    let qc = QuarterCar::default();
    let v = qc
        .clone()
        .with_toml(&controls(r#"{ kind = "on_off_skyhook" }"#, 1000.0, 1000.0, ""))
        .vehicle()
        .unwrap();
    let profile = sines(30.0, 0.01, 0.01, &[5.0, 1.3, 0.37]);
    let config = RunConfig { duration_s: 10.0, speed_m_per_s: 2.0, ..Default::default() };
    let passive = run(&assembly(&v, "passive"), Some(&profile), &config);
    let on = assembly(&v, "on");
    assert_eq!(on.controllers.len(), 1);
    let controlled = run(&on, Some(&profile), &config);
    assert_eq!(passive.t, controlled.t);
    let n = 2;
    let scale = passive.dy.iter().map(|d| d[n].abs()).fold(0.0, f64::max);
    let worst = passive.dy.iter().zip(&controlled.dy).map(|(a, b)| (a[n] - b[n]).abs()).fold(0.0, f64::max);
    assert!(worst <= 1e-9 * scale, "sprung acceleration differs by {worst:e} (scale {scale:e})");
    // The valve stays at the passive value throughout, to round-off.
    let c = 2 * n + on.controllers[0].state;
    let off = controlled.y.iter().map(|y| (y[c] - 1000.0).abs()).fold(0.0, f64::max);
    assert!(off <= 1e-9 * 1000.0, "valve off the passive value by {off:e} N s/m");
    // And the passive variant is the vehicle without controllers.
    assert_eq!(v.with_control("passive", Path::new(QUARTER_CAR_LABEL)).unwrap(), v);
}

/// The stored energy of the quarter car on flat ground: kinetic,
/// gravitational and both springs, J.
fn stored_energy(qc: &QuarterCar, y: &[f64]) -> f64 {
    let g = 9.81;
    let (zs, zu, vs, vu) = (y[0], y[1], y[2], y[3]);
    let (ms, mu) = (qc.sprung_mass_kg, qc.unsprung_mass_kg);
    0.5 * ms * vs * vs
        + 0.5 * mu * vu * vu
        + g * (ms * zs + mu * zu)
        + 0.5 * qc.suspension_stiffness_n_per_m * (zu - zs).powi(2)
        + 0.5 * qc.tyre_stiffness_n_per_m * zu * zu
}

#[test]
fn dissipated_energy_equals_the_drop_of_the_stored_energy() {
    let qc = QuarterCar::default();
    let v = qc
        .clone()
        .with_toml(&controls(r#"{ kind = "on_off_skyhook" }"#, 200.0, 3000.0, ""))
        .vehicle()
        .unwrap();
    let asm = assembly(&v, "on");
    let tight = Tolerance { rtol: 1e-9, atol: 1e-12 };
    let config = RunConfig {
        duration_s: 3.0,
        speed_m_per_s: 0.0,
        sample_rate_hz: 8192.0,
        initial_velocity_perturbation: 0.3,
        integrator: Integrator::Exponential(ExpRkOptions {
            tolerance: Some(tight),
            refine_levels: 8,
            ..Default::default()
        }),
        ..Default::default()
    };
    let all = run(&asm, None, &config);
    let c = 4 + asm.controllers[0].state;
    // Dissipation rate c(t) * v_rel^2 (the tyre is undamped), trapezoid rule.
    let power: Vec<f64> = all.y.iter().map(|y| y[c] * (y[3] - y[2]).powi(2)).collect();
    let dt = 1.0 / config.sample_rate_hz;
    let dissipated: f64 = power.windows(2).map(|w| 0.5 * (w[0] + w[1]) * dt).sum();
    let drop = stored_energy(&qc, &all.y[0]) - stored_energy(&qc, all.y.last().unwrap());
    assert!(dissipated > 0.5 * drop && drop > 0.0, "dissipated {dissipated}, drop {drop}");
    let rel = (dissipated - drop).abs() / drop;
    assert!(rel < 1e-5, "dissipated {dissipated} J against a drop of {drop} J: relative {rel:e}");
    // The valve did switch: its state visited both limits' neighbourhoods.
    let (lo, hi) = all.y.iter().fold((f64::MAX, f64::MIN), |(l, h), y| (l.min(y[c]), h.max(y[c])));
    assert!(lo < 400.0 && hi > 2500.0, "valve range {lo}..{hi}");
}

/// |Z_s / R| of the quarter car with a skyhook damper `c_sky` on the sprung mass.
fn skyhook_transmissibility(qc: &QuarterCar, c_sky: f64, f_hz: f64) -> f64 {
    let w = 2.0 * PI * f_hz;
    let (ms, mu) = (qc.sprung_mass_kg, qc.unsprung_mass_kg);
    let (ks, cs) = (qc.suspension_stiffness_n_per_m, qc.suspension_damping_n_s_per_m);
    let (kt, ct) = (qc.tyre_stiffness_n_per_m, qc.tyre_damping_n_s_per_m);
    let a11 = Cx(ks - ms * w * w, w * (cs + c_sky));
    let a12 = Cx(-ks, -w * cs);
    let a22 = Cx(ks + kt - mu * w * w, w * (cs + ct));
    let b2 = Cx(kt, w * ct);
    // [a11 a12; a12 a22] [Zs; Zu] = [0; b2]: Zs = -a12 b2 / det.
    let det = a11 * a22 - a12 * a12;
    (Cx(0.0, 0.0) - a12 * b2 / det).abs()
}

/// The amplitude of the sinusoid of frequency `f_hz` in `x(t)` by least squares.
fn amplitude(t: &[f64], x: &[f64], f_hz: f64) -> f64 {
    let w = 2.0 * PI * f_hz;
    let (mut scc, mut sss, mut scs, mut sxc, mut sxs) = (0.0, 0.0, 0.0, 0.0, 0.0);
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    for (&ti, &xi) in t.iter().zip(x) {
        let (c, s) = ((w * ti).cos(), (w * ti).sin());
        scc += c * c;
        sss += s * s;
        scs += c * s;
        sxc += (xi - mean) * c;
        sxs += (xi - mean) * s;
    }
    let det = scc * sss - scs * scs;
    let a = (sxc * sss - sxs * scs) / det;
    let b = (sxs * scc - sxc * scs) / det;
    a.hypot(b)
}

#[test]
fn ideal_skyhook_matches_the_analytic_transmissibility() {
    let qc = QuarterCar::default();
    let c_sky = 2000.0;
    let sky = r#"
[[connection]]
name = "sky"
upper = { body = "sprung" }
lower = { track = "right", x_m = 0.0 }
element = { kind = "kelvin_voigt", stiffness_n_per_m = 0.0, damping_n_s_per_m = 0.0 }
"#;
    let law = format!("{{ kind = \"skyhook\", gain_n_s_per_m = {c_sky:?} }}");
    let text = controls(&law, 0.0, 2.0 * c_sky, "")
        .replace("connections = [\"suspension\"]", "connections = [\"sky\"]");
    let v = qc.clone().with_toml(&format!("{sky}{text}")).vehicle().unwrap();
    let asm = assembly(&v, "on");
    let speed = 1.0;
    for f_hz in [0.7, 1.3, 3.0, 9.0] {
        let amp = 0.002;
        let wavelength = speed / f_hz;
        let integrator = Integrator::Exponential(ExpRkOptions {
            tolerance: Some(Tolerance { rtol: 1e-7, atol: 1e-10 }),
            ..Default::default()
        });
        let config = RunConfig {
            duration_s: 16.0,
            speed_m_per_s: speed,
            sample_rate_hz: 512.0,
            integrator,
            ..Default::default()
        };
        let profile = sines(20.0, wavelength / 400.0, amp, &[wavelength]);
        let all = run(&asm, Some(&profile), &config);
        // Steady state: the whole periods of the last 8 s.
        let t0 = 16.0 - (8.0 * f_hz).floor() / f_hz;
        let k0 = all.t.iter().position(|&t| t >= t0 - 1e-9).unwrap();
        let zs: Vec<f64> = all.y[k0..].iter().map(|y| y[0]).collect();
        let measured = amplitude(&all.t[k0..], &zs, f_hz) / amp;
        let expected = skyhook_transmissibility(&qc, c_sky, f_hz);
        let rel = (measured - expected).abs() / expected;
        assert!(rel < 2e-3, "{f_hz} Hz: |H| {measured} against {expected} (relative {rel:e})");
        // The passive damper alone would be far off near the body mode.
        if f_hz == 1.3 {
            let passive = skyhook_transmissibility(&qc, 0.0, f_hz);
            assert!((passive - expected).abs() / expected > 0.3, "{passive} vs {expected}");
        }
    }
}
