//! A load's gate (`assembly::Load::gate`), the eccentric on or off as an
//! outside input of a stepped run (an FMU's `eccentric_on`): on
//! `examples/vehicles/drum_frame.toml` (a drum on unilateral soil, its
//! eccentric 4 kg m at 30 Hz), a gate held at 1 is the run without one
//! bit for bit, and a run switched off and on again at points off the
//! sample grid follows an independent reference, DOPRI5 at rtol 1e-10
//! integrated in segments with the force switched between them (the
//! exponential integrator holds the eccentric in its linear part, so its
//! switch is the gate setting the exact rotation states, a different
//! mechanism from the reference's `g F(t)`), with both integrators.

use ridelab_model::control::ExternalCommand;
use ridelab_model::equilibrium::static_equilibrium;
use ridelab_model::run::Stepper;
use ridelab_model::solver::{integrate, Dopri5Options, Integrator, Stepping};
use ridelab_model::test_support::AllSamples as All;
use ridelab_model::{simulate_into, Assembly, AssemblyOde, Inputs, RunConfig, SampleSink, VehicleFile};
use std::path::Path;

const DURATION_S: f64 = 1.5;

fn drum_frame(gate: Option<&ExternalCommand>) -> Assembly {
    let label = Path::new("examples/vehicles/drum_frame.toml");
    let text = include_str!("../../../examples/vehicles/drum_frame.toml");
    let v = VehicleFile::from_toml_str(text, label).unwrap();
    let mut asm = Assembly::new(&v, None, label).unwrap();
    assert_eq!(asm.loads.len(), 1, "drum_frame has one eccentric");
    asm.loads[0].gate = gate.cloned();
    asm
}

fn config(integrator: Integrator) -> RunConfig {
    RunConfig { duration_s: DURATION_S, speed_m_per_s: 0.0, integrator, ..Default::default() }
}

/// The largest difference at the reference's samples `index`, each
/// component relative to its largest magnitude in the reference.
fn error(y: &[Vec<f64>], dy: &[Vec<f64>], reference: &All, index: &[usize]) -> f64 {
    let scale = |v: &Vec<Vec<f64>>, i: usize| v.iter().map(|s| s[i].abs()).fold(0.0, f64::max);
    let mut worst: f64 = 0.0;
    for i in 0..y[0].len() {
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

fn tight() -> Dopri5Options {
    Dopri5Options { stepping: Stepping::Adaptive { rtol: 1e-10, atol: 1e-13 }, ..Default::default() }
}

/// The reference: the gate's value `gates[i]` from `switches[i]` on (the
/// first from 0), DOPRI5 at rtol 1e-10 restarted at each switch, sampled
/// every `dt` s from each segment's start.
fn segments(switches: &[f64], gates: &[f64], dt: f64) -> All {
    let gate = ExternalCommand::new(gates[0]);
    let asm = drum_frame(Some(&gate));
    let inputs = Inputs { terrain: None, speed_m_per_s: 0.0, loads_on: true };
    let mut y = static_equilibrium(&asm, &inputs).unwrap().state;
    let sys = AssemblyOde { asm: &asm, inputs };
    let mut all = All::default();
    let mut dy = vec![0.0; y.len()];
    let ends: Vec<f64> = switches[1..].iter().copied().chain([DURATION_S]).collect();
    for ((&t0, &t1), &g) in switches.iter().zip(&ends).zip(gates) {
        gate.set(g);
        gate.apply();
        integrate(&sys, t0, &mut y, t1, dt, &tight(), |t, ys| {
            asm.rhs(t, ys, &mut dy, &inputs);
            // Each segment's end is the next one's start: kept once.
            if all.t.last().is_some_and(|&l| l == t) {
                return Ok(());
            }
            all.push(t, ys, &dy)
        })
        .unwrap();
    }
    all
}

#[test]
fn a_gate_held_at_one_is_the_run_without_a_gate_bit_for_bit() {
    for integrator in [Integrator::default(), Integrator::dopri5(1e-6, 1e-9)] {
        let mut without = All::default();
        simulate_into(&drum_frame(None), None, &config(integrator), &mut without).unwrap();
        let mut with = All::default();
        let gate = ExternalCommand::new(1.0);
        simulate_into(&drum_frame(Some(&gate)), None, &config(integrator), &mut with).unwrap();
        assert_eq!(with.y, without.y);
        assert_eq!(with.dy, without.dy);
    }
}

#[test]
fn the_eccentric_switched_off_and_on_off_the_grid_follows_a_segmented_reference() {
    // Off at 0.4 s + 0.3 samples, on again at 0.9 s + 0.71 samples (a
    // phase of the rotation that is not the one it was switched off at).
    let fs = 512.0;
    let switches = [0.0, 0.4 + 0.3 / fs, 0.9 + 0.71 / fs];
    let gates = [1.0, 0.0, 1.0];
    let dt = 1.0 / 300.0;
    let reference = segments(&switches, &gates, dt);
    // The eccentric kept on, at the same times: what switching changes is
    // far above the errors.
    let kept_on = segments(&switches, &[1.0; 3], dt);
    let whole = segments(&switches[..1], &gates[..1], dt);
    for integrator in [Integrator::default(), Integrator::dopri5(1e-6, 1e-9)] {
        // The standalone run's own accuracy, eccentric on throughout.
        let mut own = All::default();
        simulate_into(
            &drum_frame(None),
            None,
            &RunConfig { sample_rate_hz: 300.0, ..config(integrator) },
            &mut own,
        )
        .unwrap();
        let own_index: Vec<usize> = (0..own.t.len()).collect();
        let own_err = error(&own.y, &own.dy, &whole, &own_index);
        let gate = ExternalCommand::new(1.0);
        let mut st = Stepper::start(drum_frame(Some(&gate)), None, config(integrator)).unwrap();
        let (mut y, mut dy, mut index) = (Vec::new(), Vec::new(), Vec::new());
        let mut next_switch = 1;
        for (r, &t) in reference.t.iter().enumerate().skip(1) {
            if switches.contains(&t) {
                // The reference's segment starts with the force switched;
                // the run's outputs at the point are from before its input
                // changed there (the point's own sample, see run::Stepper).
                continue;
            }
            while next_switch < switches.len() && switches[next_switch] <= t {
                st.advance_to(switches[next_switch]).unwrap();
                gate.set(gates[next_switch]);
                next_switch += 1;
            }
            let s = st.advance_to(t).unwrap();
            y.push(s.y.clone());
            dy.push(s.dy.clone());
            index.push(r);
        }
        let err = error(&y, &dy, &reference, &index);
        let unswitched = error(&y, &dy, &kept_on, &index);
        eprintln!(
            "{}: error {err:.3e} (standalone {own_err:.3e}); against the eccentric kept on {unswitched:.3e}",
            integrator.describe()
        );
        assert!(
            err <= 2.0 * own_err,
            "{}: error {err:e}, the standalone run's {own_err:e}",
            integrator.describe()
        );
        assert!(unswitched > 100.0 * err, "switching changed the run by {unswitched:e} only");
    }
}
