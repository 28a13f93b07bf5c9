//! Engine benchmarks: one RHS evaluation of the preset, and one 60 s run per
//! mount kind (`tri`, `hpi`) on a random-looking CSV-like terrain profile.
//!
//! `cargo bench -p ridelab-model --bench engine`

use criterion::{criterion_group, criterion_main, Criterion};
use ridelab_model::assembly::Inputs;
use ridelab_model::equilibrium::static_equilibrium;
use ridelab_model::presets::by_name;
use ridelab_model::{simulate, Assembly, RunConfig, VehicleFile};
use ridelab_terrain::Profile;
use std::hint::black_box;

/// A deterministic rough two-track profile (sum of sines with fixed
/// pseudo-random phases), 2 cm spacing, 0..80 m.
fn rough_profile() -> Profile {
    let dx = 0.02;
    let n = (80.0 / dx) as usize;
    let mut state: u64 = 0x2545F4914F6CDD1D;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let waves: Vec<(f64, f64, f64, f64)> = (0..40)
        .map(|i| {
            let n_c = 0.02 * 1.18f64.powi(i); // cycles/m, 0.02 .. 12
            let amp = 2e-3 * (0.1 / n_c).powf(1.07).min(30.0);
            (n_c, amp, 6.283 * next(), 6.283 * next())
        })
        .collect();
    let track = |k: usize, x: f64| -> f64 {
        waves.iter().map(|&(nc, a, pl, pr)| a * (6.283185307 * nc * x + if k == 0 { pl } else { pr }).sin()).sum()
    };
    let left = (0..n).map(|i| track(0, i as f64 * dx)).collect();
    let right = (0..n).map(|i| track(1, i as f64 * dx)).collect();
    Profile::uniform(0.0, dx, left, right).unwrap()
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
    for kind in ["tri", "hpi"] {
        let asm = assembly(kind);
        let cfg = RunConfig { record_dofs: Some(vec![0, 5, 7]), ..Default::default() };
        g.bench_function(kind, |b| b.iter(|| simulate(&asm, Some(&profile), &cfg).unwrap().stats.steps));
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
