//! Engine benchmarks: one RHS evaluation of the preset, and one 60 s run per
//! mount kind (all five) and integrator (DOPRI5 at rtol 1e-6, the
//! exponential integrator at its default step) on the preset's random
//! terrain read from CSV; the `hpi` run with the preset's linear and
//! suspension seats (`seat_60s`); and the `tri` run with the drum's soil
//! bilateral and unilateral (`lift_off_60s`).
//!
//! `cargo bench -p ridelab-model --bench engine`

use criterion::{criterion_group, criterion_main, Criterion};
use ridelab_model::assembly::Inputs;
use ridelab_model::equilibrium::static_equilibrium;
use ridelab_model::presets::by_name;
use ridelab_model::solver::Integrator;
use ridelab_model::{simulate, Assembly, RunConfig, VehicleFile};
use ridelab_terrain::Profile;
use std::hint::black_box;

/// The preset's default random terrain (spec section 6, seed 1), written to
/// CSV and read back, as a user's `--terrain-csv` run would see it.
fn rough_profile() -> ridelab_terrain::Terrain {
    let p = ridelab_terrain::generate(&ridelab_terrain::TerrainSpec::jiao2020(), 0.0, 60.0).unwrap();
    let mut csv = Vec::new();
    p.write_csv(&mut csv).unwrap();
    Profile::read_csv(&csv[..], std::path::Path::new("bench.csv")).unwrap().into()
}

fn assembly(kind: &str) -> Assembly {
    Assembly::new(&by_name("jiao2020").unwrap(), Some(kind), &VehicleFile::preset_label("jiao2020")).unwrap()
}

fn bench(c: &mut Criterion) {
    let profile = rough_profile();
    for kind in ["tri", "hpi"] {
        let asm = assembly(kind);
        let inp = Inputs { terrain: Some(&profile), speed_m_per_s: 0.83, loads_on: true };
        let y = static_equilibrium(&asm, &inp).unwrap().state;
        let mut dy = vec![0.0; y.len()];
        c.bench_function(&format!("rhs_{kind}"), |b| {
            b.iter(|| {
                asm.rhs(black_box(1.234), black_box(&y), &mut dy, &inp);
                black_box(dy[0])
            })
        });
    }
    let mut g = c.benchmark_group("run_60s");
    g.sample_size(10);
    for kind in ["tri", "pi", "hi", "ahi", "hpi"] {
        let asm = assembly(kind);
        for (label, integrator) in [
            ("dopri5", Integrator::Dopri5(Default::default())),
            ("exponential", Integrator::default()),
            (
                "exponential_fixed",
                Integrator::exponential_fixed(
                    ridelab_model::solver::DEFAULT_EXPONENTIAL_STEP_S,
                    ridelab_model::solver::exprk::DEFAULT_REFINE_LEVELS,
                ),
            ),
        ] {
            let cfg = RunConfig { integrator, record_dofs: Some(vec![0, 5, 7]), ..Default::default() };
            g.bench_function(format!("{kind}_{label}"), |b| {
                b.iter(|| simulate(&asm, Some(&profile), &cfg).unwrap().stats.steps)
            });
        }
    }
    g.finish();
    // Issue 20's target: the suspension seat's 60 s run against the linear
    // seat's, same mount (hpi), terrain and default integrator.
    let mut g = c.benchmark_group("seat_60s");
    g.sample_size(10);
    for seat in ["linear", "suspension"] {
        let label = VehicleFile::preset_label("jiao2020");
        let v = by_name("jiao2020").unwrap().with_seat(seat, &label).unwrap();
        let asm = Assembly::new(&v, Some("hpi"), &label).unwrap();
        let cfg = RunConfig { record_dofs: Some(vec![0, 5, 7]), ..Default::default() };
        g.bench_function(format!("hpi_{seat}_seat"), |b| {
            b.iter(|| simulate(&asm, Some(&profile), &cfg).unwrap().stats.steps)
        });
    }
    g.finish();
    // Issue 21's target: the preset with its drum free to lift off
    // (`unilateral` soil) against the paper's bilateral soil, `tri`, same
    // terrain and default integrator (the run alone: no accuracy check).
    let mut g = c.benchmark_group("lift_off_60s");
    g.sample_size(10);
    for unilateral in [false, true] {
        let label = VehicleFile::preset_label("jiao2020");
        let mut v = by_name("jiao2020").unwrap();
        for c in &mut v.connections {
            if let ridelab_model::elements::Element::ElastoplasticSoil(s) = &mut c.element {
                s.unilateral = unilateral;
            }
        }
        let asm = Assembly::new(&v, Some("tri"), &label).unwrap();
        let cfg = RunConfig { record_dofs: Some(vec![0, 5, 7]), ..Default::default() };
        let name = if unilateral { "tri_unilateral" } else { "tri_bilateral" };
        g.bench_function(name, |b| b.iter(|| simulate(&asm, Some(&profile), &cfg).unwrap().stats.steps));
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
