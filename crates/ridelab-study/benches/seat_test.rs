//! Issue 20's seat-test target: one class of the preset's suspension seat
//! (3 runs of 60 s on EM5 and the damping sweep, the `ridelab seat-test
//! --seat suspension` default), with one 60 s class run alone beside it as
//! the baseline measured in the same process.
//!
//! `cargo bench -p ridelab-study --bench seat_test`

use criterion::{criterion_group, criterion_main, Criterion};
use ridelab_study::seat_test::{seat_test, DampingTest, SeatTestRequest};

fn bench(c: &mut Criterion) {
    let full = SeatTestRequest { seat: Some("suspension".into()), ..SeatTestRequest::default() };
    let one_run = SeatTestRequest {
        runs: 1,
        damping_test: DampingTest { enabled: false, ..DampingTest::default() },
        ..full.clone()
    };
    let mut g = c.benchmark_group("seat_test");
    g.sample_size(10);
    g.bench_function("one_class_run_60s", |b| b.iter(|| seat_test(&one_run).unwrap().seat_factor));
    g.bench_function("class_test_and_damping_sweep", |b| b.iter(|| seat_test(&full).unwrap().seat_factor));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
