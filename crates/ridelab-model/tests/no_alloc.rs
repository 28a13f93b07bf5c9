//! The right-hand side does not allocate, and the integration loop allocates
//! only its work arrays, once (and the exponential integrator a contact
//! set's weights, and a step level's within it, at their first visit):
//! counted with a counting global allocator.
//! Both integrators (DOPRI5 and the exponential one) are checked.

use ridelab_model::assembly::Inputs;
use ridelab_model::equilibrium::static_equilibrium;
use ridelab_model::presets::by_name;
use ridelab_model::solver::exprk::{self, ExpRkOptions};
use ridelab_model::solver::split::SplitAssembly;
use ridelab_model::solver::{integrate, Dopri5Options};
use ridelab_model::{Assembly, VehicleFile};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_during(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    f();
    ALLOCATIONS.load(Ordering::SeqCst) - before
}

// One test function only: the counter is global, and tests run in parallel threads.
#[test]
fn rhs_and_integration_loop_do_not_allocate() {
    // The counter sees every thread: keep faer's decompositions (equilibrium,
    // set-up) on this thread, or its thread pool's workers, started on first
    // use, allocate while a loop is being counted.
    faer::set_global_parallelism(faer::Par::Seq);
    let v = by_name("jiao2020").unwrap();
    for kind in ["tri", "hpi"] {
        let asm = Assembly::new(&v, Some(kind), &VehicleFile::preset_label("jiao2020")).unwrap();
        let profile = ridelab_terrain::Terrain::from(
            ridelab_terrain::generate(&v.default_terrain(), 0.0, 8.0).unwrap(),
        );
        let inp = Inputs { terrain: Some(&profile), speed_m_per_s: 0.83, loads_on: true };
        let y = static_equilibrium(&asm, &inp).unwrap().state;
        let mut dy = vec![0.0; y.len()];
        let n = allocations_during(|| {
            for k in 0..1000 {
                asm.rhs(k as f64 * 1e-3, &y, &mut dy, &inp);
            }
        });
        assert_eq!(n, 0, "{kind}: the RHS allocated {n} times in 1000 calls");
        // The integrator allocates its work arrays once: the count does not grow with the duration.
        let sys = ridelab_model::AssemblyOde { asm: &asm, inputs: inp };
        let count = |t_end: f64| {
            let mut y0 = y.clone();
            allocations_during(|| {
                integrate(&sys, 0.0, &mut y0, t_end, 1.0 / 512.0, &Dopri5Options::default(), |_, _| Ok(()))
                    .unwrap();
            })
        };
        let (short, long) = (count(0.3), count(1.5));
        assert_eq!(short, long, "{kind}: allocations grow with the duration ({short} vs {long})");
        assert!(short <= 16, "{kind}: {short} allocations for the work arrays");
        // The exponential integrator: the work arrays are allocated before the
        // first step, a branch's (contact set's) weights at its first visit
        // (`linear_parts` counts them) and those of a step level within it at
        // the level's (`weight_levels`); per step nothing is allocated.
        let split = SplitAssembly::new(&asm, &inp, &y);
        let z = split.initial_state(0.0, &y);
        let opts = ExpRkOptions::default();
        let count_exp = |t_end: f64| {
            let mut z0 = z.clone();
            let mut parts = (0, 0);
            let n = allocations_during(|| {
                let stats =
                    exprk::integrate(&split, 0.0, &mut z0, t_end, 1.0 / 512.0, &opts, |_, _, _| Ok(()))
                        .unwrap();
                parts = (stats.linear_parts, stats.weight_levels);
            });
            (n, parts)
        };
        // A first call warms up faer's one-time state (used by the set-up only).
        count_exp(0.3);
        // On this terrain the runs of 0.3 to 2 s visit the same contact sets
        // and step levels, so any growth of the count with the duration would be per step.
        let (short, long) = (count_exp(0.3), count_exp(1.3));
        assert_eq!(
            short.1, long.1,
            "{kind}: the runs visit different contact sets or levels; pick other durations"
        );
        assert!(short.1 .0 >= 1);
        assert_eq!(
            short.0, long.0,
            "{kind}: exponential: allocations grow with the duration ({short:?} vs {long:?})"
        );
        // Also when the end is on the sample grid (no final shorter steps).
        let (a, b) = (count_exp(0.5), count_exp(2.0));
        assert_eq!(a.1, b.1, "{kind}: the runs visit different contact sets or levels; pick other durations");
        assert_eq!(a.0, b.0, "{kind}: exponential, end on the grid ({a:?} vs {b:?})");
    }
}
