//! Valve switches of semi-active control (`SolverStats::valve_switches`):
//! the switching signature's bits that are not unilateral contacts
//! (`Assembly::contact_bits`) are counted apart from the contacts, and the
//! exponential integrator does not refine a step for them (the valve
//! follows its command through its lag: a switch is a kink of the valve
//! state's rate, left to the error control). Oracle: the default run of an
//! on-off skyhook quarter car (`test_support`, not the preset) against
//! DOPRI5 at rtol 1e-10, atol 1e-13 on the same rough track, within the
//! statistics target (0.5 %) in the r.m.s. of the sprung mass's
//! acceleration and of the valve state.

use ridelab_model::solver::{Integrator, SolverStats};
use ridelab_model::test_support::QuarterCar;
use ridelab_model::{simulate_into, Assembly, RunConfig, RunError, SampleSink};
use ridelab_terrain::{Profile, Terrain};
use std::f64::consts::PI;

/// The r.m.s. over `t >= 2 s` of the sprung mass's acceleration (m/s^2)
/// and of the valve state (N s/m).
#[derive(Default)]
struct Rms {
    valve: usize,
    n: f64,
    acc: f64,
    c: f64,
}

impl SampleSink for Rms {
    fn push(&mut self, t: f64, y: &[f64], dy: &[f64]) -> Result<(), RunError> {
        if t >= 2.0 {
            self.n += 1.0;
            self.acc += dy[2] * dy[2];
            self.c += y[self.valve] * y[self.valve];
        }
        Ok(())
    }
}

fn skyhook_quarter_car() -> Assembly {
    QuarterCar::default().with_skyhook(200.0, 3000.0, 0.01).controlled_assembly().unwrap()
}

/// Three sines of 1 cm on the left track (the quarter car's), the right flat.
fn track() -> Terrain {
    let (dx, n) = (0.01, 8001);
    let left = (0..n)
        .map(|i| [5.0, 1.3, 0.37].iter().map(|l| 0.01 * (2.0 * PI * i as f64 * dx / l).sin()).sum())
        .collect();
    Terrain::from(Profile::uniform(0.0, dx, left, vec![0.0; n]).unwrap())
}

fn run(asm: &Assembly, integrator: Integrator) -> ((f64, f64), SolverStats) {
    let config = RunConfig { duration_s: 10.0, speed_m_per_s: 5.0, integrator, ..Default::default() };
    let mut rms = Rms { valve: 4 + asm.controllers[0].state, ..Default::default() };
    let out = simulate_into(asm, Some(&track()), &config, &mut rms).unwrap();
    (((rms.acc / rms.n).sqrt(), (rms.c / rms.n).sqrt()), out.stats)
}

#[test]
fn valve_switches_are_counted_apart_and_not_refined_and_the_default_meets_the_target() {
    let asm = skyhook_quarter_car();
    assert_eq!(asm.contact_bits(), 0, "the quarter car's tyre is bilateral");
    let (default, s) = run(&asm, Integrator::default());
    let (reference, r) = run(&asm, Integrator::dopri5(1e-10, 1e-13));
    // The valve switched often, no contact did, and no step was retaken
    // for a switch.
    assert!(s.valve_switches > 20 && r.valve_switches > 20, "{s:?} {r:?}");
    assert_eq!((s.contact_switches, r.contact_switches, s.switch_rejected), (0, 0, 0), "{s:?}");
    // Both integrators see about the same switches (a switch and its
    // return within one step are not counted).
    let (a, b) = (s.valve_switches as f64, r.valve_switches as f64);
    assert!((a - b).abs() <= 0.1 * b, "exponential {a}, DOPRI5 {b} valve switches");
    // The default's statistics against the reference, within the target.
    for (name, x, y) in [("acceleration", default.0, reference.0), ("valve", default.1, reference.1)] {
        let rel = (x - y).abs() / y;
        assert!(rel < 5e-3, "{name} r.m.s. {x} against {y}: relative {rel:e}");
    }
}
