//! Weighting plus all metrics for one hour of a 3-axis signal at 1 kHz, against a plain
//! pass (sum of squares) over the same data. Prints the ratio of the two median times.

use std::hint::black_box;
use std::time::Instant;

use criterion::{criterion_group, criterion_main, Criterion};
use ridelab_comfort::metrics::compute_metrics;
use ridelab_comfort::{weight_exact, IirWeightingFilter, Weighting};

const FS: f64 = 1000.0;

fn signal(seed: u64) -> Vec<f64> {
    let mut s = seed;
    (0..3_600_000)
        .map(|k| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let u = (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            (2.0 * std::f64::consts::PI * 2.0 * k as f64 / FS).sin() + u
        })
        .collect()
}

fn axes() -> [(Vec<f64>, Weighting); 3] {
    [(signal(1), Weighting::Wd), (signal(2), Weighting::Wd), (signal(3), Weighting::Wk)]
}

fn plain_pass(data: &[(Vec<f64>, Weighting); 3]) -> f64 {
    data.iter().map(|(x, _)| x.iter().map(|v| v * v).sum::<f64>()).sum()
}

fn iir_and_metrics(data: &[(Vec<f64>, Weighting); 3]) -> f64 {
    data.iter()
        .map(|(x, w)| {
            let mut f = IirWeightingFilter::new(*w, FS).unwrap();
            let mut y = x.clone();
            f.process_in_place(&mut y);
            compute_metrics(&y, FS, 1.0).unwrap().vdv
        })
        .sum()
}

fn exact_and_metrics(data: &[(Vec<f64>, Weighting); 3]) -> f64 {
    data.iter().map(|(x, w)| compute_metrics(&weight_exact(x, FS, *w).unwrap(), FS, 1.0).unwrap().vdv).sum()
}

fn median_time(f: impl Fn() -> f64) -> f64 {
    let mut t: Vec<f64> = (0..5)
        .map(|_| {
            let s = Instant::now();
            black_box(f());
            s.elapsed().as_secs_f64()
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[2]
}

fn bench(c: &mut Criterion) {
    let data = axes();
    let plain = median_time(|| plain_pass(&data));
    let iir = median_time(|| iir_and_metrics(&data));
    let exact = median_time(|| exact_and_metrics(&data));
    eprintln!(
        "1 h x 3 axes at 1 kHz: plain pass {:.4} s; IIR + metrics {:.4} s (ratio {:.1}); exact + metrics {:.4} s (ratio {:.1})",
        plain,
        iir,
        iir / plain,
        exact,
        exact / plain
    );
    let mut g = c.benchmark_group("one_hour_three_axes_1khz");
    g.sample_size(10);
    g.bench_function("plain_pass", |b| b.iter(|| black_box(plain_pass(&data))));
    g.bench_function("iir_weighting_and_metrics", |b| b.iter(|| black_box(iir_and_metrics(&data))));
    g.bench_function("exact_weighting_and_metrics", |b| b.iter(|| black_box(exact_and_metrics(&data))));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
