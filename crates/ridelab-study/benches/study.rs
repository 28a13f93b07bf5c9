//! Issue 17's two study benchmarks, each against a baseline measured in
//! the same run:
//!
//! - `study_sweep_200`: a 200-point Latin-hypercube sweep of six HPI mount
//!   parameters (5 s runs of the preset) on one thread and on two; the
//!   speed-up is the ratio of the two.
//! - `study_point_10s`: one point of a study whole (the parameter edits, the
//!   vehicle's validation, the assembly, the run, the point's metrics and its
//!   JSON line) against the run alone (`simulate::run_on` on the same
//!   scenario prepared in advance, on the same terrain); the per-point
//!   overhead is the ratio minus one. `edits` (`with_edits`) and
//!   `edits_and_prepare` (`prepare_with_edits`, as a point makes it) time
//!   the deterministic parts on their own.
//!
//! Both share the study's terrain cache, as a study does: the terrain is
//! generated once before the timing.
//!
//! `cargo bench -p ridelab-study --bench study`

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use ridelab_study::design::spec::StudyFile;
use ridelab_study::design::{run, RunOptions, Study};
use ridelab_study::param_path::Edit;

/// The six HPI parameters of `examples/studies/jiao2020_hpi_sobol.toml`.
const PARAMETERS: [(&str, f64, f64); 6] = [
    ("(front *)\".orifice_damping_n_s2_per_m2", 10000.0, 40000.0),
    ("(rear *)\".orifice_damping_n_s2_per_m2", 2250.0, 9000.0),
    ("(front *)\".static_stiffness_n_per_m", 455000.0, 1820000.0),
    ("(rear *)\".static_stiffness_n_per_m", 60000.0, 240000.0),
    ("(front *)\".surge_damping", 6200.0, 24800.0),
    ("(rear *)\".surge_damping", 5350.0, 21400.0),
];

fn study(head: &str, parameters: &str) -> Study {
    let text = format!(
        "[study]\npreset = \"jiao2020\"\nmount = \"hpi\"\n{head}\n[run]\nduration_s = {{duration}}\nsettle_s = 1.0\n\
         [run.terrain]\nscale = 0.14266\n{parameters}\n[[objective]]\nresponse = \"seat_heave\"\nmetric = \"weighted_rms\"\n"
    );
    let text = text.replace("{duration}", if head.contains("lhs") { "5.0" } else { "10.0" });
    let file = StudyFile::from_toml_str(&text, std::path::Path::new("bench.toml")).expect("a valid study");
    Study::new(file, "bench.toml").expect("a valid study")
}

fn sweep_200(c: &mut Criterion) {
    let parameters: String = PARAMETERS
        .iter()
        .map(|(p, lo, hi)| {
            format!(
                "[[parameter]]\npath = 'mounts.variants.hpi.elements.\"cab mount * {p}'\nrange = [{lo:.1}, {hi:.1}]\nscale = \"log\"\n"
            )
        })
        .collect();
    let s = study("kind = \"sweep\"\nsampling = \"lhs\"\nsamples = 200\nseed = 17", &parameters);
    // Warm the terrain cache (the first point generates the terrain).
    let design = s.design();
    assert!(s.evaluate(0, &design[0]).ok());
    let mut g = c.benchmark_group("study_sweep_200");
    g.sample_size(10);
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        g.bench_function(format!("threads_{threads}"), |b| {
            b.iter(|| {
                let report = pool.install(|| run(&s, &RunOptions::default())).unwrap();
                assert_eq!(report.points.len(), 200);
            })
        });
    }
    g.finish();
}

fn point_overhead(c: &mut Criterion) {
    let path = "mounts.variants.hpi.elements.\"cab mount * (front *)\".orifice_damping_n_s2_per_m2";
    let s = study("kind = \"sweep\"", &format!("[[parameter]]\npath = '{path}'\nvalues = [20000.0]\n"));
    let values = s.design()[0].clone();
    let edit = Edit { path: path.parse().unwrap(), value: values[0].clone() };
    let prepared = s.base.prepare_with_edits(std::slice::from_ref(&edit)).unwrap();
    let terrain = prepared.profile(0, 1.0).unwrap();
    assert!(s.evaluate(0, &values).ok());
    let mut g = c.benchmark_group("study_point_10s");
    g.sample_size(30);
    g.bench_function("whole_point", |b| {
        b.iter(|| {
            let p = s.evaluate(0, &values);
            std::hint::black_box(serde_json::to_string(&p).unwrap())
        })
    });
    // Each run on a fresh copy of the prepared scenario (made outside the
    // timing), as each point of a study has its own: the same one run again
    // and again would be warmer in the caches than any point.
    g.bench_function("run_alone", |b| {
        b.iter_batched(
            || prepared.clone(),
            |p| std::hint::black_box(ridelab_study::simulate::run_on(&p, terrain.as_ref(), None).unwrap()),
            BatchSize::SmallInput,
        )
    });
    g.bench_function("edits", |b| {
        b.iter(|| std::hint::black_box(s.base.with_edits(std::slice::from_ref(&edit)).unwrap()))
    });
    g.bench_function("edits_and_prepare", |b| {
        b.iter(|| std::hint::black_box(s.base.prepare_with_edits(std::slice::from_ref(&edit)).unwrap()))
    });
    g.finish();
}

criterion_group!(benches, sweep_200, point_overhead);
criterion_main!(benches);
