//! `run::Stepper` at communication points off the sample grid: the
//! integrator lands exactly on each point, so a run stepped at points of
//! any spacing is as accurate there as the standalone run is at its own
//! samples, with either integrator; and an outside input set at a point
//! acts from that point on (the valve's lag against its analytic
//! solution, the car against an independent two-segment reference).
//! On the quarter car of `test_support`.

use ridelab_model::control::ExternalCommand;
use ridelab_model::equilibrium::static_equilibrium;
use ridelab_model::run::Stepper;
use ridelab_model::solver::{integrate, Dopri5Options, Integrator, Stepping};
use ridelab_model::test_support::AllSamples as All;
use ridelab_model::test_support::QuarterCar;
use ridelab_model::{simulate_into, Assembly, AssemblyOde, Inputs, RunConfig, SampleSink};
use ridelab_terrain::{Profile, Terrain};
use std::f64::consts::PI;

/// A smooth two-track profile: three sines on the left track, the right flat.
fn sines() -> Terrain {
    let (length_m, dx, amplitude_m) = (30.0, 0.01, 0.01);
    let n = (length_m / dx) as usize + 1;
    let left = (0..n)
        .map(|i| [5.0, 1.3, 0.37].iter().map(|l| amplitude_m * (2.0 * PI * i as f64 * dx / l).sin()).sum())
        .collect();
    Terrain::from(Profile::uniform(0.0, dx, left, vec![0.0; n]).unwrap())
}

const DURATION_S: f64 = 3.0;

fn config(integrator: Integrator, fs: f64) -> RunConfig {
    RunConfig {
        duration_s: DURATION_S,
        speed_m_per_s: 2.0,
        sample_rate_hz: fs,
        integrator,
        ..Default::default()
    }
}

/// The converged reference: DOPRI5 at rtol 1e-10.
fn tight() -> Integrator {
    Integrator::dopri5(1e-10, 1e-13)
}

fn run(asm: &Assembly, c: &RunConfig) -> All {
    let mut all = All::default();
    simulate_into(asm, Some(&sines()), c, &mut all).unwrap();
    all
}

/// The largest difference of `(y, dy)` from the reference's at the
/// reference's samples `index`, each state and rate component relative to
/// its largest magnitude in the reference (a component that is exactly 0
/// throughout the reference, such as a valve's rate while its command is
/// held, has no scale and is left out).
fn error(y: &[Vec<f64>], dy: &[Vec<f64>], reference: &All, index: &[usize]) -> f64 {
    let n = y[0].len();
    let scale = |v: &Vec<Vec<f64>>, i: usize| v.iter().map(|s| s[i].abs()).fold(0.0, f64::max);
    let mut worst: f64 = 0.0;
    for i in 0..n {
        for (got, of_ref) in [(y, &reference.y), (dy, &reference.dy)] {
            let sc = scale(of_ref, i);
            if sc == 0.0 {
                continue;
            }
            for (j, &r) in index.iter().enumerate() {
                worst = worst.max((got[j][i] - of_ref[r][i]).abs() / sc);
            }
        }
    }
    worst
}

/// The standalone run's own error at its samples (512 Hz) against the reference there.
fn standalone_error(asm: &Assembly, integrator: Integrator) -> f64 {
    let own = run(asm, &config(integrator, 512.0));
    let reference = run(asm, &config(tight(), 512.0));
    let index: Vec<usize> = (0..own.t.len()).collect();
    error(&own.y, &own.dy, &reference, &index)
}

/// Steps a 512 Hz run through the points `k * tick` for the ticks `ks`
/// and returns its states and rates there.
fn stepped(asm: &Assembly, integrator: Integrator, tick: f64, ks: &[u64]) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let mut st = Stepper::start(asm.clone(), Some(sines()), config(integrator, 512.0)).unwrap();
    let (mut y, mut dy) = (Vec::new(), Vec::new());
    for &k in ks {
        let s = st.advance_to(k as f64 * tick).unwrap();
        // The point's own time (a point on the grid is the sample there, k/fs).
        assert!((s.t_s - k as f64 * tick).abs() <= 1e-6 / 512.0, "{} against {}", s.t_s, k as f64 * tick);
        y.push(s.y.clone());
        dy.push(s.dy.clone());
    }
    (y, dy)
}

/// The ticks of a seeded random sequence of steps of 1 to `max` ticks (SplitMix64).
fn random_ticks(seed: u64, max: u64, end: u64) -> Vec<u64> {
    let mut state = seed;
    let mut next = || {
        state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    };
    let mut ks = Vec::new();
    let mut k = 0;
    loop {
        k += 1 + next() % max;
        if k > end {
            return ks;
        }
        ks.push(k);
    }
}

#[test]
fn off_grid_points_are_as_accurate_as_the_standalone_run_with_either_integrator() {
    let asm = QuarterCar::default().assembly().unwrap();
    for integrator in [Integrator::default(), Integrator::dopri5(1e-6, 1e-9)] {
        let own = standalone_error(&asm, integrator);
        // Steps of 1/300 s and of 0.0123 s: the reference sampled at
        // that rate (its points are the same times); a seeded random
        // sequence of steps of 1 to 300 ticks of 1/32768 s (0.03 to 18
        // samples at 512 Hz, mostly off the grid): the reference at 32768 Hz.
        let ticks_per_s_cases: [(f64, Vec<u64>); 3] = [
            (300.0, (1..=(DURATION_S * 300.0) as u64).collect()),
            (1.0 / 0.0123, (1..=(DURATION_S / 0.0123) as u64).collect()),
            (32768.0, random_ticks(36, 300, (DURATION_S * 32768.0) as u64)),
        ];
        for (rate, ks) in ticks_per_s_cases {
            let tick = 1.0 / rate;
            let (y, dy) = stepped(&asm, integrator, tick, &ks);
            let reference = run(&asm, &config(tight(), rate));
            let index: Vec<usize> = ks.iter().map(|&k| k as usize).collect();
            for (&k, &r) in ks.iter().zip(&index) {
                assert!((reference.t[r] - k as f64 * tick).abs() < 1e-12, "the reference's sample time");
            }
            let err = error(&y, &dy, &reference, &index);
            eprintln!(
                "{}: points every {tick} s ({} points): error {err:.3e}, standalone {own:.3e}",
                integrator.describe(),
                ks.len()
            );
            assert!(
                err <= 2.0 * own,
                "{}: error {err:e} at points of {tick} s, the standalone run's {own:e}",
                integrator.describe()
            );
        }
    }
}

/// The quarter car with an on-off skyhook valve on its damper
/// (200-3000 N s/m, tau 10 ms), commanded from outside by `command`.
fn controlled(command: &ExternalCommand) -> Assembly {
    let mut asm = QuarterCar::default().with_skyhook(200.0, 3000.0, 0.01).controlled_assembly().unwrap();
    asm.controllers[0].external = Some(command.clone());
    asm
}

#[test]
fn a_command_set_at_a_point_acts_from_that_point_as_the_valve_lag_says() {
    // At rest the valve alone moves: c(t) = 2500 - 2000 exp(-(t - t_s)/tau)
    // from the point t_s where the command goes from 500 to 2500.
    let (tau, c0, c1) = (0.01, 500.0, 2500.0);
    // Off the grid, and on it in the middle of an exponential step of 1/256 s (sample 155).
    for t_s in [0.3 + 0.37 / 512.0, 155.0 / 512.0] {
        for integrator in [Integrator::default(), Integrator::dopri5(1e-6, 1e-9)] {
            let command = ExternalCommand::new(c0);
            let asm = controlled(&command);
            let valve = 2 * asm.n_dof() + asm.controllers[0].state;
            let c = RunConfig { duration_s: 1.0, speed_m_per_s: 0.0, integrator, ..Default::default() };
            let mut st = Stepper::start(asm, None, c).unwrap();
            st.advance_to(0.1 + 0.05 / 512.0).unwrap();
            let before = st.advance_to(t_s).unwrap().y[valve];
            assert!((before - c0).abs() < 1e-9, "the valve before the point: {before}");
            command.set(c1);
            for j in 1..=40 {
                let t = t_s + j as f64 * 0.0007;
                let got = st.advance_to(t).unwrap().y[valve];
                let exact = c1 - (c1 - c0) * (-(t - t_s) / tau).exp();
                let err = (got - exact).abs();
                assert!(
                    err <= 1e-4 * (c1 - c0),
                    "{}: valve at t_s + {:.4} s is {got}, the lag from t_s {exact} (t_s = {t_s})",
                    integrator.describe(),
                    t - t_s
                );
            }
        }
    }
}

/// The reference of a run whose command goes from `c0` to `c1` at `t_s`:
/// DOPRI5 at rtol 1e-10, integrated to `t_s` and from there again as a
/// second integration, sampled every `dt` s from `t_s` on.
fn two_segments(c0: f64, c1: f64, t_s: f64, dt: f64) -> All {
    let command = ExternalCommand::new(c0);
    let asm = controlled(&command);
    let terrain = sines();
    let inputs = Inputs { terrain: Some(&terrain), speed_m_per_s: 2.0, loads_on: true };
    let mut y = static_equilibrium(&asm, &inputs).unwrap().state;
    let sys = AssemblyOde { asm: &asm, inputs };
    let opts =
        Dopri5Options { stepping: Stepping::Adaptive { rtol: 1e-10, atol: 1e-13 }, ..Default::default() };
    integrate(&sys, 0.0, &mut y, t_s, t_s, &opts, |_, _| Ok(())).unwrap();
    command.set(c1);
    command.apply();
    let mut all = All::default();
    let mut dy = vec![0.0; y.len()];
    integrate(&sys, t_s, &mut y, DURATION_S, dt, &opts, |t, ys| {
        asm.rhs(t, ys, &mut dy, &inputs);
        all.push(t, ys, &dy)
    })
    .unwrap();
    all
}

#[test]
fn a_command_set_off_the_grid_moves_the_car_from_that_point_as_an_independent_reference_does() {
    let (c0, c1, t_s, dt) = (500.0, 2500.0, 1.2345, 1.0 / 300.0);
    let reference = two_segments(c0, c1, t_s, dt);
    let late = two_segments(c0, c1, t_s + 1.0 / 512.0, dt);
    for integrator in [Integrator::default(), Integrator::dopri5(1e-6, 1e-9)] {
        // The run's own accuracy: held at c1 throughout against the reference held so.
        let command = ExternalCommand::new(c1);
        let asm = controlled(&command);
        let own = standalone_error(&asm, integrator);
        let command = ExternalCommand::new(c0);
        let asm = controlled(&command);
        let mut st = Stepper::start(asm, Some(sines()), config(integrator, 512.0)).unwrap();
        st.advance_to(t_s).unwrap();
        command.set(c1);
        let (mut y, mut dy) = (Vec::new(), Vec::new());
        // The reference's points after t_s, up to the end.
        for &t in &reference.t[1..] {
            let s = st.advance_to(t).unwrap();
            y.push(s.y.clone());
            dy.push(s.dy.clone());
        }
        let index: Vec<usize> = (1..reference.t.len()).collect();
        let err = error(&y, &dy, &reference, &index);
        let late_err = error(&y, &dy, &late, &index);
        eprintln!(
            "{}: error {err:.3e} (standalone {own:.3e}); against the switch 1/512 s later {late_err:.3e}",
            integrator.describe()
        );
        assert!(err <= 2.0 * own, "{}: error {err:e}, the standalone run's {own:e}", integrator.describe());
        assert!(late_err > 10.0 * err, "a switch one sample later differs by {late_err:e} only");
    }
}
