//! The default comparison (5 mounts x 60 s on the preset's terrain) end to
//! end, on one thread and on all cores (the parallel speed-up), plus the
//! figures and report on their own.
//!
//! `cargo bench -p ridelab-study --bench compare`

use criterion::{criterion_group, criterion_main, Criterion};
use ridelab_model::presets::{by_name, jiao2020::MOUNT_KINDS};
use ridelab_model::{Assembly, RunConfig, VehicleFile};
use ridelab_study::compare::{compare, run_mounts, CompareSpec};
use ridelab_study::compare_report::{write_figures, write_report, ReportContext};

fn bench(c: &mut Criterion) {
    let v = by_name("jiao2020").unwrap();
    let label = VehicleFile::preset_label("jiao2020");
    let asm = Assembly::new(&v, Some("tri"), &label).unwrap();
    let (lo, hi) = asm.terrain_range_m(0.83, 60.0).unwrap();
    let profile =
        ridelab_terrain::Terrain::from(ridelab_terrain::generate(&v.default_terrain(), lo, hi).unwrap());
    let spec = CompareSpec {
        mounts: MOUNT_KINDS.map(String::from).to_vec(),
        run: RunConfig::default(),
        settle_s: 5.0,
        evaluation: Default::default(),
        keep_series: true,
        series_window_s: Some((5.0, 10.0)),
        cancel: None,
        accuracy_check: Default::default(),
    };
    let mut g = c.benchmark_group("compare_5x60s");
    g.sample_size(10);
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        g.bench_function(format!("threads_{threads}"), |b| {
            b.iter(|| {
                // A terrain serves one thread: the pool gets its own.
                let (vehicle, path, request, mine) = (&v, &label, &spec, profile.clone());
                pool.install(move || run_mounts(vehicle, path, Some(&mine), request, &|_, _| {}))
            })
        });
    }
    g.finish();
    let results = run_mounts(&v, &label, Some(&profile), &spec, &|_, _| {});
    let integration: f64 = results.iter().map(|(_, r)| r.as_ref().unwrap().wall_time_s).sum();
    eprintln!("integration (sum over mounts, one run each, measured inside simulate): {integration:.3} s");
    let cmp = compare(results, "tri", &v.responses, v.published.as_ref());
    let dir = std::env::temp_dir().join(format!("ridelab-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut g = c.benchmark_group("report");
    g.sample_size(10);
    g.bench_function("figures_and_html", |b| {
        b.iter(|| {
            let figs = write_figures(&cmp, &dir, (5.0, 10.0)).unwrap();
            write_report(&cmp, figs, &ReportContext::default(), &dir).unwrap();
        })
    });
    g.finish();
    std::fs::remove_dir_all(&dir).ok();
}

criterion_group!(benches, bench);
criterion_main!(benches);
