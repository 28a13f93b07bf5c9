//! `run::Stepper`, a run advanced in communication steps: on the quarter
//! car of `test_support`, the samples at the communication points of a
//! run stepped in steps of any size (on the sample grid) are the samples
//! of one `simulate_into` run, bit for bit, with either integrator
//! (points off the grid: `stepper_off_grid.rs`); an
//! outside valve command ([`ExternalCommand`]) held at a value is the
//! passive damper of that value.

use ridelab_model::control::ExternalCommand;
use ridelab_model::run::Stepper;
use ridelab_model::solver::Integrator;
use ridelab_model::test_support::AllSamples as All;
use ridelab_model::test_support::QuarterCar;
use ridelab_model::{simulate_into, Assembly, RunConfig, RunError};
use ridelab_terrain::{Profile, Terrain};
use std::f64::consts::PI;

/// A smooth two-track profile: three sines on the left track, the right flat.
fn sines(length_m: f64, dx: f64, amplitude_m: f64) -> Terrain {
    let n = (length_m / dx) as usize + 1;
    let left = (0..n)
        .map(|i| [5.0, 1.3, 0.37].iter().map(|l| amplitude_m * (2.0 * PI * i as f64 * dx / l).sin()).sum())
        .collect();
    Terrain::from(Profile::uniform(0.0, dx, left, vec![0.0; n]).unwrap())
}

fn quarter_car() -> Assembly {
    QuarterCar::default().assembly().unwrap()
}

/// Steps `asm` to the end in communication steps of `every` samples
/// (the last one shorter) and checks each communication point's sample
/// against the one run's.
fn check_stepped(asm: &Assembly, terrain: &Terrain, config: &RunConfig, whole: &All, every: usize) {
    let mut st = Stepper::start(asm.clone(), Some(terrain.clone()), config.clone()).unwrap();
    assert_eq!(st.sample().y, whole.y[0]);
    let last = whole.t.len() - 1;
    let mut k = 0;
    while k < last {
        k = (k + every).min(last);
        let t = k as f64 / config.sample_rate_hz;
        let s = st.advance_to(t).unwrap();
        assert_eq!(s.t_s, whole.t[k], "time at sample {k}, steps of {every}");
        assert_eq!(s.y, whole.y[k], "state at sample {k}, steps of {every}");
        assert_eq!(s.dy, whole.dy[k], "rate at sample {k}, steps of {every}");
    }
}

#[test]
fn stepping_in_communication_steps_of_any_size_gives_the_samples_of_one_run() {
    let asm = quarter_car();
    let terrain = sines(30.0, 0.01, 0.01);
    for integrator in [Integrator::default(), Integrator::dopri5(1e-6, 1e-9)] {
        let config = RunConfig { duration_s: 4.0, speed_m_per_s: 2.0, integrator, ..Default::default() };
        let mut whole = All::default();
        simulate_into(&asm, Some(&terrain), &config, &mut whole).unwrap();
        assert_eq!(whole.t.len(), 4 * 512 + 1);
        // One sample, odd numbers of samples (not multiples of the
        // exponential integrator's two-sample step), and one big step.
        for every in [1, 3, 7, 100, 4 * 512] {
            check_stepped(&asm, &terrain, &config, &whole, every);
        }
    }
}

#[test]
fn a_communication_point_before_the_run_or_after_its_end_is_refused() {
    let config = RunConfig { duration_s: 1.0, speed_m_per_s: 2.0, ..Default::default() };
    let mut st = Stepper::start(quarter_car(), Some(sines(30.0, 0.01, 0.01)), config).unwrap();
    // Off the grid is a point like any other (tests/stepper_off_grid.rs).
    assert_eq!(st.advance_to(0.3 / 512.0).unwrap().t_s, 0.3 / 512.0);
    st.advance_to(0.5).unwrap();
    let msg = st.advance_to(0.25).unwrap_err().to_string();
    assert!(msg.contains("before the run's time 0.5 s"), "{msg}");
    let msg = st.advance_to(1.5).unwrap_err().to_string();
    assert!(msg.contains("after the run's end 1 s"), "{msg}");
    // The run goes on after a refused point.
    assert_eq!(st.advance_to(1.0).unwrap().t_s, 1.0);
}

#[test]
fn a_run_that_cannot_start_returns_its_error_from_start() {
    // The terrain does not cover the run: the run's own check, returned by `start`.
    let config = RunConfig { duration_s: 60.0, speed_m_per_s: 2.0, ..Default::default() };
    let err = Stepper::start(quarter_car(), Some(sines(3.0, 0.01, 0.01)), config).unwrap_err();
    assert!(matches!(err, RunError::Terrain(_)) || err.to_string().contains("terrain"), "{err}");
}

fn controlled(c_min: f64, c_max: f64) -> Assembly {
    QuarterCar::default().with_skyhook(c_min, c_max, 0.01).controlled_assembly().unwrap()
}

#[test]
fn an_outside_command_held_at_the_passive_damping_is_the_passive_run_to_round_off() {
    let terrain = sines(30.0, 0.01, 0.01);
    let config = RunConfig { duration_s: 4.0, speed_m_per_s: 2.0, ..Default::default() };
    let mut passive = All::default();
    simulate_into(&quarter_car(), Some(&terrain), &config, &mut passive).unwrap();
    let mut asm = controlled(200.0, 3000.0);
    // The quarter car's passive damping, 1000 N s/m, from outside: the
    // skyhook law's own command would switch between 200 and 3000.
    let command = ExternalCommand::new(1000.0);
    asm.controllers[0].external = Some(command.clone());
    let mut st = Stepper::start(asm, Some(terrain), config.clone()).unwrap();
    let n = 2;
    let scale = passive.dy.iter().map(|d| d[n].abs()).fold(0.0, f64::max);
    for k in (8..=4 * 512).step_by(8) {
        let s = st.advance_to(k as f64 / 512.0).unwrap();
        let diff = (s.dy[n] - passive.dy[k][n]).abs();
        assert!(diff <= 1e-9 * scale, "sprung acceleration at sample {k} differs by {diff:e}");
        command.set(1000.0);
    }
}

#[test]
fn an_outside_command_is_clipped_to_the_valve_limits_and_followed_with_its_time_constant() {
    let config = RunConfig { duration_s: 1.0, speed_m_per_s: 0.0, ..Default::default() };
    let mut asm = controlled(200.0, 3000.0);
    let command = ExternalCommand::new(500.0);
    asm.controllers[0].external = Some(command.clone());
    let valve = 2 * asm.n_dof() + asm.controllers[0].state;
    let mut st = Stepper::start(asm, None, config).unwrap();
    // At rest in equilibrium the valve is at the command.
    assert!((st.sample().y[valve] - 500.0).abs() < 1e-9, "{}", st.sample().y[valve]);
    // A command above c_max: the valve follows c_max with tau = 10 ms from
    // t = 0.5 s (a step end of the 1/256 s grid): c = c_max - (c_max - 500) e^(-t/tau).
    st.advance_to(0.5).unwrap();
    command.set(1e6);
    let dt = 10.0 / 512.0;
    let c = st.advance_to(0.5 + dt).unwrap().y[valve];
    let exact = 3000.0 - 2500.0 * (-dt / 0.01).exp();
    assert!((c - exact).abs() <= 1e-3 * exact, "valve {c} against {exact}");
}
