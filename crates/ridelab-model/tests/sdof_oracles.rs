//! Single-DOF oracles: static sag, free vibration period and energy, and
//! base-excitation transmissibility, through the vehicle-file path.

use ridelab_model::assembly::Inputs;
use ridelab_model::equilibrium::static_equilibrium;
use ridelab_model::solver::{Integrator, Stepping};
use ridelab_model::{simulate, Assembly, RunConfig, VehicleFile};
use ridelab_terrain::Profile;
use std::f64::consts::PI;
use std::path::Path;

fn sdof(m: f64, k: f64, c: f64, g: f64) -> Assembly {
    let text = format!(
        r#"
[vehicle]
name = "sdof"
gravity_m_per_s2 = {g:?}

[[body]]
name = "mass"
mass_kg = {m:?}
dofs = {{ z = "z" }}

[[connection]]
name = "spring"
upper = {{ body = "mass" }}
lower = {{ track = "left", x_m = 0.0 }}
element = {{ kind = "kelvin_voigt", stiffness_n_per_m = {k:?}, damping_n_s_per_m = {c:?} }}
"#
    );
    let v = VehicleFile::from_toml_str(&text, Path::new("sdof.toml")).unwrap();
    Assembly::new(&v, None, Path::new("sdof.toml")).unwrap()
}

#[test]
fn static_sag_is_mg_over_k() {
    let (m, k) = (350.0, 2.3e5);
    let asm = sdof(m, k, 1e3, 9.81);
    let eq =
        static_equilibrium(&asm, &Inputs { terrain: None, speed_m_per_s: 0.0, loads_on: false }).unwrap();
    let sag = -m * 9.81 / k;
    assert!(((eq.state[0] - sag) / sag).abs() < 1e-9, "{} vs {sag}", eq.state[0]);
}

#[test]
fn undamped_period_and_energy_over_100_periods() {
    let (m, k) = (10.0, 4000.0);
    let asm = sdof(m, k, 0.0, 0.0);
    let omega = (k / m).sqrt();
    let period = 2.0 * PI / omega;
    // Start displaced by 1 cm, at rest: integrate with the engine's integrator directly.
    use ridelab_model::solver::{integrate, Dopri5Options};
    let ode = ridelab_model::AssemblyOde {
        asm: &asm,
        inputs: Inputs { terrain: None, speed_m_per_s: 0.0, loads_on: false },
    };
    let (rtol, atol) = (1e-10, 1e-13);
    let opts = Dopri5Options { stepping: Stepping::Adaptive { rtol, atol }, ..Default::default() };
    let mut y = vec![0.01, 0.0];
    let e0 = asm.linear_energy(&y);
    let mut worst_energy = 0.0f64;
    let mut crossings = Vec::new();
    let mut prev = (0.0, 0.01);
    let dt = period / 200.0;
    integrate(&ode, 0.0, &mut y, 100.0 * period, dt, &opts, |t, ys| {
        worst_energy = worst_energy.max(((asm.linear_energy(ys) - e0) / e0).abs());
        // Upward zero crossings of the velocity sign change: use displacement maxima via
        // downward zero crossings of z, interpolated linearly.
        if prev.1 > 0.0 && ys[0] <= 0.0 {
            crossings.push(prev.0 + (t - prev.0) * prev.1 / (prev.1 - ys[0]));
        }
        prev = (t, ys[0]);
        Ok(())
    })
    .unwrap();
    assert_eq!(crossings.len(), 100);
    let measured = (crossings[99] - crossings[0]) / 99.0;
    assert!(((measured - period) / period).abs() < 1e-6, "period {measured} vs {period}");
    // Energy is conserved to the tolerance level accumulated over 100 periods.
    assert!(worst_energy < 1e-7, "relative energy drift {worst_energy:e}");
}

/// Least-squares amplitude of the fundamental at omega over the samples.
fn amplitude(t: &[f64], x: &[f64], omega: f64) -> f64 {
    let (mut s, mut c, mut ss, mut cc, mut sc) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (&ti, &xi) in t.iter().zip(x) {
        let (si, ci) = (omega * ti).sin_cos();
        s += xi * si;
        c += xi * ci;
        ss += si * si;
        cc += ci * ci;
        sc += si * ci;
    }
    let det = ss * cc - sc * sc;
    let a = (s * cc - c * sc) / det;
    let b = (c * ss - s * sc) / det;
    a.hypot(b)
}

#[test]
fn base_excitation_matches_transmissibility() {
    // m = 100 kg, k = 1e5 N/m (f_n = 5.03 Hz), zeta = 0.1; base sine 1 cm at 3 Hz
    // made by driving at 1 m/s over a profile of wavelength 1/3 m.
    let (m, k): (f64, f64) = (100.0, 1e5);
    let wn = (k / m).sqrt();
    let zeta = 0.1;
    let c = 2.0 * zeta * m * wn;
    let asm = sdof(m, k, c, 9.81);
    let (f, a0, v) = (3.0, 0.01, 1.0);
    let wavelength = v / f;
    let dx = wavelength / 600.0; // linear interpolation loses (k*dx)^2/12 = 9e-6 of the amplitude
    let n = (30.0 / dx) as usize + 10;
    let z: Vec<f64> = (0..n).map(|i| a0 * (2.0 * PI * i as f64 * dx / wavelength).sin()).collect();
    let profile = ridelab_terrain::Terrain::from(Profile::uniform(0.0, dx, z.clone(), z).unwrap());
    // DOPRI5 at a tight tolerance and the exponential integrator at its defaults.
    for integrator in [Integrator::dopri5(1e-8, 1e-11), Integrator::default()] {
        let cfg = RunConfig {
            duration_s: 25.0,
            speed_m_per_s: v,
            sample_rate_hz: 600.0,
            integrator,
            ..Default::default()
        };
        let out = simulate(&asm, Some(&profile), &cfg).unwrap();
        // Steady state: the last 15 s (45 whole periods).
        let start = out.time_s.iter().position(|&t| t >= 10.0).unwrap();
        let t = &out.time_s[start..];
        let zs = &out.series[0].displacement[start..];
        let w = 2.0 * PI * f;
        let r = w / wn;
        let transmissibility =
            ((1.0 + (2.0 * zeta * r).powi(2)) / ((1.0 - r * r).powi(2) + (2.0 * zeta * r).powi(2))).sqrt();
        let measured = amplitude(t, zs, w) / a0;
        assert!(
            ((measured - transmissibility) / transmissibility).abs() < 1e-4,
            "{integrator:?}: T measured {measured}, analytic {transmissibility}"
        );
    }
}

/// A damper to the ground on a piecewise-linear profile sees a terrain rate
/// that jumps at every sample (here 1800 times a second, three times per
/// step of 1/600 s). The exponential integrator takes such models in the
/// velocity `q' - G(t)` (`solver::split`), so that only the continuous
/// elevation enters: at one step per sample (1/600 s) it then agrees with a
/// tight DOPRI5 run to 3.0e-9 of the response amplitude (measured). Without
/// the substitution, the transmissibility test above measured 1.9e-4
/// against the analytic value at that step, falling only as about h^0.5
/// with the step. At the default step (1/300 s here, two samples per step)
/// the agreement is 9.1e-6 (measured): the sample inside each step comes
/// from the continuous extension, whose local error is `O(h^4)` while the
/// step's own error cancels further on this input.
#[test]
fn ground_damper_on_a_kinked_profile_converges() {
    let (m, k): (f64, f64) = (100.0, 1e5);
    let c = 2.0 * 0.1 * (k * m).sqrt();
    let asm = sdof(m, k, c, 9.81);
    let (a0, v, wavelength) = (0.01, 1.0, 1.0 / 3.0);
    let dx = wavelength / 600.0;
    let n = (12.0 / dx) as usize + 10;
    let z: Vec<f64> = (0..n).map(|i| a0 * (2.0 * PI * i as f64 * dx / wavelength).sin()).collect();
    let profile = ridelab_terrain::Terrain::from(Profile::uniform(0.0, dx, z.clone(), z).unwrap());
    let run = |integrator| {
        let cfg = RunConfig {
            duration_s: 10.0,
            speed_m_per_s: v,
            sample_rate_hz: 600.0,
            integrator,
            ..Default::default()
        };
        let out = simulate(&asm, Some(&profile), &cfg).unwrap();
        let start = out.time_s.iter().position(|&t| t >= 5.0).unwrap();
        amplitude(&out.time_s[start..], &out.series[0].displacement[start..], 2.0 * PI * 3.0)
    };
    let reference = run(Integrator::dopri5(1e-11, 1e-14));
    for (max_step_s, bound) in
        [(1.0 / 600.0, 3e-8), (ridelab_model::solver::DEFAULT_EXPONENTIAL_STEP_S, 3e-5)]
    {
        let integrator = Integrator::exponential_fixed(max_step_s, 2);
        let exponential = run(integrator);
        let rel = ((exponential - reference) / reference).abs();
        assert!(
            rel < bound,
            "step {max_step_s} s: exponential {exponential} against DOPRI5 {reference}: {rel:e}"
        );
    }
}
