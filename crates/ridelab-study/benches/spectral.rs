//! The modal and spectral fast path against time integration: `ridelab
//! modes` on the preset (`tri`: equilibrium, analytic Jacobian,
//! eigen-decomposition, shapes and energy shares), one spectral-method
//! evaluation (FRF on 4000 frequencies, the terrain PSD with track coherency
//! and wheelbase delays, the eccentric line), and one 60 s time-domain run on
//! the preset's random terrain, all in the same process so that the ratios
//! are measured under the same load. The static equilibrium alone is timed
//! as well (Newton with the analytic Jacobian), and one analytic Jacobian
//! against one central-difference Jacobian (what each Newton iteration of
//! the equilibrium used before and uses now).
//!
//! `cargo bench -p ridelab-study --bench spectral`

use criterion::{criterion_group, criterion_main, Criterion};
use ridelab_model::assembly::Inputs;
use ridelab_model::equilibrium::static_equilibrium;
use ridelab_model::linearise::{analytic_jacobian, jacobian};
use ridelab_model::modal::{modal_analysis, modal_analysis_with, Linearisation};
use ridelab_model::presets::by_name;
use ridelab_model::{simulate, Assembly, RunConfig, VehicleFile};
use ridelab_study::spectral::spectral_response;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let v = by_name("jiao2020").unwrap();
    let label = VehicleFile::preset_label("jiao2020");
    let mut g = c.benchmark_group("fast_path");
    for kind in ["tri", "hpi"] {
        let asm = Assembly::new(&v, Some(kind), &label).unwrap();
        let flat = Inputs { terrain: None, speed_m_per_s: 0.0, loads_on: false };
        g.bench_function(format!("equilibrium_{kind}"), |b| {
            b.iter(|| static_equilibrium(black_box(&asm), &flat).unwrap().iterations)
        });
        let y = static_equilibrium(&asm, &flat).unwrap().state;
        g.bench_function(format!("jacobian_analytic_{kind}"), |b| {
            b.iter(|| analytic_jacobian(black_box(&asm), 0.0, &y, &flat).nrows())
        });
        g.bench_function(format!("jacobian_central_difference_{kind}"), |b| {
            b.iter(|| jacobian(black_box(&asm), 0.0, &y, &flat).nrows())
        });
        g.bench_function(format!("modes_{kind}"), |b| {
            b.iter(|| modal_analysis(black_box(&asm)).unwrap().modes.len())
        });
        let lin = if kind == "hpi" {
            Linearisation::Statistical { velocity_rms_m_per_s: 0.05 }
        } else {
            Linearisation::Tangent
        };
        if kind == "hpi" {
            g.bench_function("modes_hpi_statistical", |b| {
                b.iter(|| modal_analysis_with(black_box(&asm), lin).unwrap().modes.len())
            });
        }
        let terrain = v.default_terrain();
        g.bench_function(format!("spectral_{kind}"), |b| {
            b.iter(|| {
                spectral_response(&v, black_box(&asm), &terrain, 0.83, 4000, lin).unwrap().responses.len()
            })
        });
    }
    g.finish();
    let asm = Assembly::new(&v, Some("tri"), &label).unwrap();
    let (lo, hi) = asm.terrain_range_m(0.83, 60.0).unwrap();
    let profile =
        ridelab_terrain::Terrain::from(ridelab_terrain::generate(&v.default_terrain(), lo, hi).unwrap());
    let cfg = RunConfig { record_dofs: Some(vec![0, 5, 7]), ..Default::default() };
    let mut g = c.benchmark_group("time_domain");
    g.sample_size(10);
    g.bench_function("run_60s_tri", |b| b.iter(|| simulate(&asm, Some(&profile), &cfg).unwrap().stats.steps));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
