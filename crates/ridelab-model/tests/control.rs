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
use ridelab_model::test_support::AllSamples as All;
use ridelab_model::test_support::{Cx, QuarterCar, Valve, QUARTER_CAR_LABEL};
use ridelab_model::{simulate_into, Assembly, RunConfig, VehicleFile};
use ridelab_terrain::{Profile, Terrain};
use std::f64::consts::PI;
use std::path::Path;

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
    let v = qc.clone().with_skyhook(1000.0, 1000.0, 0.01).vehicle().unwrap();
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
    let v = qc.clone().with_skyhook(200.0, 3000.0, 0.01).vehicle().unwrap();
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
    let valve = Valve::new(&law, 0.0, 2.0 * c_sky, 0.01).on("sky");
    let v = qc.clone().with_toml(sky).with_valve(&valve).vehicle().unwrap();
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

/// The least-squares phasor `a - i b` of the sinusoid `a cos(w t) + b sin(w t)` of frequency `f_hz` in `x(t)`.
fn phasor(t: &[f64], x: &[f64], f_hz: f64) -> Cx {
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
    Cx((sxc * sss - sxs * scs) / det, -(sxs * scc - sxc * scs) / det)
}

#[test]
fn zero_delay_and_zero_noise_are_the_run_without_them_bit_for_bit() {
    let qc = QuarterCar::default();
    let plain = qc.clone().with_skyhook(200.0, 3000.0, 0.01).vehicle().unwrap();
    let zero =
        "sensors = { delay_s = 0.0, noise_rms_m_per_s = 0.0, noise_rms_m_per_s2 = 0.0, noise_seed = 11 }";
    let zeroed =
        qc.with_valve(&Valve::on_off_skyhook(200.0, 3000.0, 0.01).with_keys(zero)).vehicle().unwrap();
    let profile = sines(30.0, 0.01, 0.01, &[5.0, 1.3, 0.37]);
    let config = RunConfig { duration_s: 6.0, speed_m_per_s: 2.0, ..Default::default() };
    let (a, b) = (assembly(&plain, "on"), assembly(&zeroed, "on"));
    assert_eq!(a.n_state(), b.n_state());
    let (ra, rb) = (run(&a, Some(&profile), &config), run(&b, Some(&profile), &config));
    assert_eq!(ra.t, rb.t);
    assert_eq!(ra.y, rb.y);
    assert_eq!(ra.dy, rb.dy);
}

#[test]
fn a_delayed_sensor_reads_the_pade_delay_of_the_true_signal() {
    // Equal limits: the car is the linear passive one, its velocities
    // sinusoids in steady state; the readings are those sinusoids through
    // (1 - sT/2)/(1 + sT/2).
    let qc = QuarterCar::default();
    let delay = 0.02;
    let extra = format!("sensors = {{ delay_s = {delay:?} }}");
    let v = qc.with_valve(&Valve::on_off_skyhook(1000.0, 1000.0, 0.01).with_keys(&extra)).vehicle().unwrap();
    let asm = assembly(&v, "on");
    let (f_hz, speed, amp) = (3.0, 1.0, 0.002);
    let wavelength = speed / f_hz;
    let integrator = Integrator::Exponential(ExpRkOptions {
        tolerance: Some(Tolerance { rtol: 1e-8, atol: 1e-11 }),
        ..Default::default()
    });
    let config = RunConfig {
        duration_s: 12.0,
        speed_m_per_s: speed,
        sample_rate_hz: 512.0,
        integrator,
        ..Default::default()
    };
    let profile = sines(15.0, wavelength / 400.0, amp, &[wavelength]);
    let all = run(&asm, Some(&profile), &config);
    let inputs =
        ridelab_model::assembly::Inputs { terrain: Some(&profile), speed_m_per_s: speed, loads_on: true };
    let k0 = all.t.iter().position(|&t| t >= 6.0 - 1e-9).unwrap();
    let (mut truth, mut read) = (vec![Vec::new(); 4], vec![Vec::new(); 4]);
    for k in k0..all.t.len() {
        let (tv, rv) = asm.sensor_readings(all.t[k], &all.y[k], &all.dy[k], &inputs)[0];
        for i in 0..4 {
            truth[i].push(tv.to_array()[i]);
            read[i].push(rv.to_array()[i]);
        }
    }
    let w = 2.0 * PI * f_hz;
    let pade = -2.0 * (w * delay / 2.0).atan();
    // v_b (the sprung mass), v_f (the wheel), v_rel (the suspension).
    for i in [0, 2, 3] {
        let (pt, pr) = (phasor(&all.t[k0..], &truth[i], f_hz), phasor(&all.t[k0..], &read[i], f_hz));
        let ratio = pr / pt;
        let (gain, phase) = (ratio.abs(), ratio.1.atan2(ratio.0));
        assert!((gain - 1.0).abs() < 2e-4, "signal {i}: gain {gain}");
        assert!((phase - pade).abs() < 2e-4, "signal {i}: phase {phase} rad against {pade}");
        // The true delay's phase -w T differs by about (w T)^3/12 = 4.5e-3 rad.
        assert!((phase + w * delay).abs() > 20.0 * 2e-4, "signal {i}: {phase} vs {}", -w * delay);
    }
}

/// A fixed-step RK4 of the quarter car with the suspension damper under
/// continuous skyhook (gain `g`, limits, valve `tau`) whose sensors are
/// delayed by `delay` s (first-order Pade), in deviations from the static
/// equilibrium: `[z_s, z_u, v_s, v_u, c, x_vb, x_vf, x_vrel]`; the sprung
/// velocity at every `m`-th step. The command jumps between the limits where
/// the read v_rel changes sign: a step across such a change is cut at it
/// (located by bisection), each part integrated with the command of its side.
fn recomputed_delayed_skyhook(
    qc: &QuarterCar,
    (g, c_min, c_max, tau, delay): (f64, f64, f64, f64, f64),
    road: &dyn Fn(f64) -> (f64, f64),
    h: f64,
    steps: usize,
    m: usize,
) -> Vec<f64> {
    type S = [f64; 8];
    let (ms, mu) = (qc.sprung_mass_kg, qc.unsprung_mass_kg);
    let (ks, kt, ct) =
        (qc.suspension_stiffness_n_per_m, qc.tyre_stiffness_n_per_m, qc.tyre_damping_n_s_per_m);
    let a = 2.0 / delay;
    let read_vr = |s: &S| 2.0 * s[7] - (s[2] - s[3]);
    // `side`: the sign of the read v_rel whose command applies.
    let f = |t: f64, s: &S, side: f64| -> S {
        let [zs, zu, vs, vu, c, xb, _, xr] = *s;
        let (vb, vr) = (2.0 * xb - vs, 2.0 * xr - (vs - vu));
        let cmd = if vr * side > 0.0 {
            (g * vb / vr).clamp(c_min, c_max)
        } else if g * vb * side > 0.0 {
            c_max
        } else {
            c_min
        };
        let (r, rd) = road(t);
        let fs = ks * (zu - zs) + c * (vu - vs);
        let ft = kt * (r - zu) + ct * (rd - vu);
        [vs, vu, fs / ms, (ft - fs) / mu, (cmd - c) / tau, a * (vs - xb), a * (vu - s[6]), a * (vs - vu - xr)]
    };
    let rk4 = |t: f64, s: &S, h: f64, side: f64| -> S {
        let add = |x: &S, d: &S, c: f64| std::array::from_fn::<f64, 8, _>(|i| x[i] + c * d[i]);
        let k1 = f(t, s, side);
        let k2 = f(t + 0.5 * h, &add(s, &k1, 0.5 * h), side);
        let k3 = f(t + 0.5 * h, &add(s, &k2, 0.5 * h), side);
        let k4 = f(t + h, &add(s, &k3, h), side);
        std::array::from_fn(|i| s[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
    };
    let mut s: S = [0.0, 0.0, 0.0, 0.0, c_min, 0.0, 0.0, 0.0];
    // At rest the read v_rel is 0: the command c_min, as on the side where g*v_b*side <= 0.
    let mut side = 1.0;
    let mut out = vec![0.0];
    for k in 0..steps {
        let t = k as f64 * h;
        if read_vr(&s) != 0.0 {
            side = read_vr(&s).signum();
        }
        let next = rk4(t, &s, h, side);
        s = if read_vr(&next) * side < 0.0 {
            let (mut lo, mut hi) = (0.0, 1.0);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if read_vr(&rk4(t, &s, mid * h, side)) * side < 0.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            let cut = rk4(t, &s, hi * h, side);
            rk4(t + hi * h, &cut, (1.0 - hi) * h, -side)
        } else {
            next
        };
        if (k + 1) % m == 0 {
            out.push(s[2]);
        }
    }
    out
}

#[test]
fn a_delayed_skyhook_matches_an_independent_recomputation() {
    let qc = QuarterCar::default();
    let (g, c_min, c_max, tau, delay) = (2500.0, 200.0, 5000.0, 0.01, 0.015);
    let law = format!("{{ kind = \"skyhook\", gain_n_s_per_m = {g:?} }}");
    let build = |d: f64| {
        let extra = format!("sensors = {{ delay_s = {d:?} }}");
        let v =
            qc.clone().with_valve(&Valve::new(&law, c_min, c_max, tau).with_keys(&extra)).vehicle().unwrap();
        assembly(&v, "on")
    };
    let (speed, fs, duration) = (2.0, 512.0, 4.0);
    let profile = sines(12.0, 0.002, 0.004, &[2.0, 0.9, 0.31]);
    let config = RunConfig {
        duration_s: duration,
        speed_m_per_s: speed,
        sample_rate_hz: fs,
        integrator: Integrator::Exponential(ExpRkOptions {
            tolerance: Some(Tolerance { rtol: 1e-9, atol: 1e-12 }),
            ..Default::default()
        }),
        ..Default::default()
    };
    let delayed = build(delay);
    let all = run(&delayed, Some(&profile), &config);
    let undelayed = run(&build(0.0), Some(&profile), &config);
    let x0 = delayed.track_start_m;
    let road = |t: f64| {
        let (z, slope) = profile.elevation_and_slope(ridelab_terrain::Track::Left, x0 + speed * t);
        (z, slope * speed)
    };
    let m = 64;
    let steps = (duration * fs) as usize * m;
    let h = 1.0 / (fs * m as f64);
    let p = (g, c_min, c_max, tau, delay);
    let reference = recomputed_delayed_skyhook(&qc, p, &road, h, steps, m);
    let coarse = recomputed_delayed_skyhook(&qc, p, &road, 2.0 * h, steps / 2, m / 2);
    assert_eq!(reference.len(), all.t.len());
    let vs: Vec<f64> = all.y.iter().map(|y| y[2]).collect();
    let scale = vs.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let worst = |x: &[f64], y: &[f64]| x.iter().zip(y).fold(0.0f64, |a, (p, q)| a.max((p - q).abs())) / scale;
    let rk4_error = worst(&reference, &coarse);
    let error = worst(&vs, &reference);
    let delay_effect = worst(&vs, &undelayed.y.iter().map(|y| y[2]).collect::<Vec<_>>());
    eprintln!("error {error:e}, rk4 h vs 2h {rk4_error:e}, delay effect {delay_effect:e}");
    assert!(rk4_error < 1e-4, "the recomputation's own h vs 2h difference {rk4_error:e}");
    assert!(error < 1e-4, "sprung velocity off the recomputation by {error:e} of its peak");
    assert!(
        delay_effect > 1000.0 * error,
        "the delay moves the sprung velocity by {delay_effect:e} of its peak only"
    );
}

#[test]
fn sensor_noise_is_seeded_and_has_its_rms() {
    // At rest on flat ground the true velocities are zero: the readings are
    // the noise alone (and a valve's c changes no force at v_rel = 0).
    let qc = QuarterCar::default();
    let build = |seed: u64| {
        let extra =
            format!("sensors = {{ noise_rms_m_per_s = 0.01, noise_seed = {seed}, noise_hold_s = 0.002 }}");
        let v = qc
            .clone()
            .with_valve(&Valve::on_off_skyhook(200.0, 3000.0, 0.01).with_keys(&extra))
            .vehicle()
            .unwrap();
        assembly(&v, "on")
    };
    let config =
        RunConfig { duration_s: 20.0, speed_m_per_s: 0.0, sample_rate_hz: 250.0, ..Default::default() };
    let asm = build(5);
    let (a, b, other) =
        (run(&asm, None, &config), run(&build(5), None, &config), run(&build(6), None, &config));
    assert_eq!(a.y, b.y, "the same seed: the same run");
    assert_ne!(a.y, other.y, "another seed: another run");
    let inputs = ridelab_model::assembly::Inputs { terrain: None, speed_m_per_s: 0.0, loads_on: true };
    let (mut sum2, mut on, mut count) = ([0.0; 4], 0usize, 0usize);
    let mut commands = vec![(0.0, 0); 1];
    for k in 1..a.t.len() {
        let (_, read) = asm.sensor_readings(a.t[k], &a.y[k], &a.dy[k], &inputs)[0];
        for (s, r) in sum2.iter_mut().zip(read.to_array()) {
            *s += r * r;
        }
        asm.valve_commands(a.t[k], &a.y[k], &a.dy[k], &inputs, &mut commands);
        on += usize::from(commands[0].0 == 3000.0);
        count += 1;
    }
    let n = count as f64;
    // One sample in each 4 ms: every other hold interval, independent
    // normals; the sample r.m.s. has a relative standard deviation of 1/sqrt(2n) = 0.5 %.
    for i in [0, 2, 3] {
        let rms = (sum2[i] / n).sqrt();
        assert!((rms / 0.01 - 1.0).abs() < 0.025, "signal {i}: rms {rms} m/s");
    }
    assert_eq!(sum2[1], 0.0, "no noise on the acceleration");
    // Skyhook is on when the independent noises on v_b and v_rel agree in sign: half the time.
    let share = on as f64 / n;
    assert!((share - 0.5).abs() < 0.03, "share at c_max {share}");
    // The car stays at rest.
    let peak = a.y.iter().fold(0.0f64, |m, y| m.max(y[2].abs()));
    assert!(peak < 1e-9, "sprung velocity {peak} m/s");
}

#[test]
fn the_delay_states_rows_of_the_jacobian_equal_finite_differences() {
    let qc = QuarterCar::default();
    for law in [r#"{ kind = "acceleration_driven" }"#, r#"{ kind = "skyhook", gain_n_s_per_m = 1500.0 }"#] {
        let v = qc
            .clone()
            .with_valve(&Valve::new(law, 200.0, 3000.0, 0.01).with_keys("sensors = { delay_s = 0.01 }"))
            .vehicle()
            .unwrap();
        let asm = assembly(&v, "on");
        let n = asm.n_dof();
        let o = 2 * n + asm.controllers[0].sensing.delay_state.unwrap();
        let inputs = ridelab_model::assembly::Inputs { terrain: None, speed_m_per_s: 0.0, loads_on: true };
        let mut y = asm.initial_guess(&inputs);
        for (i, yi) in y.iter_mut().enumerate() {
            *yi += 0.01 * (1.0 + i as f64).sin();
        }
        let jac = asm.jacobian(0.0, &y, &inputs);
        let (mut plus, mut minus) = (vec![0.0; y.len()], vec![0.0; y.len()]);
        for j in 0..y.len() {
            let e = 1e-6 * (1.0 + y[j].abs());
            let (mut yp, mut ym) = (y.clone(), y.clone());
            yp[j] += e;
            ym[j] -= e;
            asm.rhs(0.0, &yp, &mut plus, &inputs);
            asm.rhs(0.0, &ym, &mut minus, &inputs);
            for r in o..o + 4 {
                let fd = (plus[r] - minus[r]) / (2.0 * e);
                let tol = 1e-6 * (1.0 + fd.abs());
                assert!(
                    (jac[r][j] - fd).abs() < tol,
                    "{law}: d(rate {r})/d(y {j}) {} against {fd}",
                    jac[r][j]
                );
            }
        }
    }
}

#[test]
fn add_lowers_the_sprung_acceleration_above_the_body_mode_and_switches_by_its_rule() {
    // ADD (Savaresi et al. 2005) between 0.3 and 3 times the passive
    // 1000 N s/m (body mode 1.27 Hz, damping ratio 0.25), one sine of the
    // track at a time (amplitude 2 mm per m of wavelength).
    let qc = QuarterCar::default();
    let v = qc
        .with_valve(&Valve::new(r#"{ kind = "acceleration_driven" }"#, 300.0, 3000.0, 0.01))
        .vehicle()
        .unwrap();
    let (passive_asm, add_asm) = (assembly(&v, "passive"), assembly(&v, "on"));
    let speed = 2.0;
    for f_hz in [1.3, 3.0, 8.0] {
        let wavelength = speed / f_hz;
        let profile = sines(30.0, wavelength / 200.0, 0.002 * wavelength, &[wavelength]);
        let config =
            RunConfig { duration_s: 10.0, speed_m_per_s: speed, sample_rate_hz: 512.0, ..Default::default() };
        let (passive, add) =
            (run(&passive_asm, Some(&profile), &config), run(&add_asm, Some(&profile), &config));
        let k0 = add.t.iter().position(|&t| t >= 4.0).unwrap();
        let rms = |all: &All| {
            (all.dy[k0..].iter().map(|d| d[2] * d[2]).sum::<f64>() / (all.t.len() - k0) as f64).sqrt()
        };
        let (a_passive, a_add) = (rms(&passive), rms(&add));
        assert!(a_add < 0.8 * a_passive, "{f_hz} Hz: ADD {a_add} against passive {a_passive} m/s^2");
        // The rule, recomputed from the recorded signals: c_max where the
        // sprung acceleration times the suspension's extension rate is > 0.
        let inputs =
            ridelab_model::assembly::Inputs { terrain: Some(&profile), speed_m_per_s: speed, loads_on: true };
        let mut commands = vec![(0.0, 0); 1];
        let mut on = 0usize;
        for k in k0..add.t.len() {
            add_asm.valve_commands(add.t[k], &add.y[k], &add.dy[k], &inputs, &mut commands);
            let rule = add.dy[k][2] * (add.y[k][2] - add.y[k][3]) > 0.0;
            assert_eq!(commands[0].0, if rule { 3000.0 } else { 300.0 }, "{f_hz} Hz, t = {} s", add.t[k]);
            on += usize::from(rule);
        }
        let share = on as f64 / (add.t.len() - k0) as f64;
        assert!((0.05..0.95).contains(&share), "{f_hz} Hz: share at c_max {share}");
    }
}

#[test]
fn add_dissipates_the_drop_of_the_stored_energy() {
    let qc = QuarterCar::default();
    let v = qc
        .clone()
        .with_valve(&Valve::new(r#"{ kind = "acceleration_driven" }"#, 200.0, 3000.0, 0.01))
        .vehicle()
        .unwrap();
    let asm = assembly(&v, "on");
    let config = RunConfig {
        duration_s: 1.0,
        speed_m_per_s: 0.0,
        sample_rate_hz: 8192.0,
        initial_velocity_perturbation: 0.3,
        integrator: Integrator::Exponential(ExpRkOptions {
            tolerance: Some(Tolerance { rtol: 1e-9, atol: 1e-12 }),
            refine_levels: 4,
            ..Default::default()
        }),
        ..Default::default()
    };
    let all = run(&asm, None, &config);
    let c = 4 + asm.controllers[0].state;
    let power: Vec<f64> = all.y.iter().map(|y| y[c] * (y[3] - y[2]).powi(2)).collect();
    let dt = 1.0 / config.sample_rate_hz;
    let dissipated: f64 = power.windows(2).map(|w| 0.5 * (w[0] + w[1]) * dt).sum();
    let drop = stored_energy(&qc, &all.y[0]) - stored_energy(&qc, all.y.last().unwrap());
    assert!(dissipated > 0.5 * drop && drop > 0.0, "dissipated {dissipated}, drop {drop}");
    let rel = (dissipated - drop).abs() / drop;
    assert!(rel < 1e-5, "dissipated {dissipated} J against a drop of {drop} J: relative {rel:e}");
    let (lo, hi) = all.y.iter().fold((f64::MAX, f64::MIN), |(l, h), y| (l.min(y[c]), h.max(y[c])));
    assert!(lo < 400.0 && hi > 2500.0, "valve range {lo}..{hi}");
}
