//! Scaling benchmarks (issue 7 item 4): cost against model size and against
//! simulated duration.
//!
//! - Generated vertical chains of N bodies (N = 1 ... 300 DOFs): 100 kg each,
//!   a Kelvin-Voigt element between neighbours and one from the bottom body
//!   to the terrain (the preset's random profile at 0.83 m/s). Time per RHS
//!   evaluation, and time per DOPRI5 step at a fixed step (so every N takes
//!   the same number of steps: 1,000 steps of 0.1 ms).
//! - The preset (`hpi`) for 1, 10 and 60 s simulated (adaptive, rtol 1e-6):
//!   is the cost linear in the duration?
//!
//! `cargo bench -p ridelab-model --bench scaling`

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use ridelab_model::assembly::Inputs;
use ridelab_model::equilibrium::static_equilibrium;
use ridelab_model::presets::by_name;
use ridelab_model::solver::{integrate, Dopri5Options, Stepping};
use ridelab_model::AssemblyOde;
use ridelab_model::{simulate, Assembly, RunConfig, VehicleFile};
use ridelab_terrain::Profile;
use std::fmt::Write;
use std::hint::black_box;
use std::path::Path;

/// Chain sizes (DOFs).
const SIZES: [usize; 6] = [1, 3, 10, 30, 100, 300];
/// Fixed step, s, and step count of the per-step benchmark.
const H_FIXED_S: f64 = 1e-4;
const N_STEPS: usize = 1000;

/// A vertical chain of `n` bodies as vehicle-file text: body 0 rests on the
/// left track (k = 2e5 N/m, c = 2e3 N s/m), body i on body i-1 (k = 1e5 N/m,
/// c = 500 N s/m); masses 100 kg, heave DOFs only.
fn chain_toml(n: usize) -> String {
    let mut s = String::from("[vehicle]\nname = \"chain\"\n\n");
    for i in 0..n {
        writeln!(s, "[[body]]\nname = \"b{i}\"\nmass_kg = 100.0\ndofs = {{ z = \"z{i}\" }}\n").unwrap();
    }
    writeln!(
        s,
        "[[connection]]\nname = \"ground\"\nupper = {{ body = \"b0\" }}\nlower = {{ track = \"left\", x_m = 0.0 }}\n\
         element = {{ kind = \"kelvin_voigt\", stiffness_n_per_m = 2e5, damping_n_s_per_m = 2e3 }}\n"
    )
    .unwrap();
    for i in 1..n {
        writeln!(
            s,
            "[[connection]]\nname = \"c{i}\"\nupper = {{ body = \"b{i}\" }}\nlower = {{ body = \"b{}\" }}\n\
             element = {{ kind = \"kelvin_voigt\", stiffness_n_per_m = 1e5, damping_n_s_per_m = 500.0 }}\n",
            i - 1
        )
        .unwrap();
    }
    s
}

fn chain(n: usize) -> Assembly {
    let path = Path::new("chain.toml");
    let v = VehicleFile::from_toml_str(&chain_toml(n), path).expect("generated chain is valid");
    Assembly::new(&v, None, path).expect("chain compiles")
}

/// The preset's default random terrain (spec section 6, seed 1) over
/// `0 .. len_m`, written to CSV and read back as a `--terrain-csv` run sees it.
fn rough_profile(len_m: f64) -> ridelab_terrain::Terrain {
    let p = ridelab_terrain::generate(&ridelab_terrain::TerrainSpec::jiao2020(), 0.0, len_m).unwrap();
    let mut csv = Vec::new();
    p.write_csv(&mut csv).unwrap();
    Profile::read_csv(&csv[..], Path::new("bench.csv")).unwrap().into()
}

fn bench_chain(c: &mut Criterion) {
    let profile = rough_profile(60.0);
    let mut g = c.benchmark_group("chain_rhs");
    for &n in &SIZES {
        let asm = chain(n);
        let inp = Inputs { terrain: Some(&profile), speed_m_per_s: 0.83, loads_on: true };
        let y = static_equilibrium(&asm, &inp).unwrap().state;
        let mut dy = vec![0.0; y.len()];
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| {
                asm.rhs(black_box(1.234), black_box(&y), &mut dy, &inp);
                black_box(dy[0])
            })
        });
    }
    g.finish();
    let mut g = c.benchmark_group("chain_1000_fixed_steps");
    g.sample_size(20);
    for &n in &SIZES {
        let asm = chain(n);
        let inp = Inputs { terrain: Some(&profile), speed_m_per_s: 0.83, loads_on: true };
        let y0 = static_equilibrium(&asm, &inp).unwrap().state;
        let sys = AssemblyOde { asm: &asm, inputs: inp };
        let opts = Dopri5Options { stepping: Stepping::Fixed(H_FIXED_S), ..Default::default() };
        let t_end = H_FIXED_S * N_STEPS as f64;
        let mut y = y0.clone();
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| {
                y.copy_from_slice(&y0);
                // One sample at the end (the dense output is not the subject here).
                let s = integrate(&sys, 0.0, &mut y, t_end, t_end, &opts, |_, yy| {
                    black_box(yy[0]);
                    Ok(())
                })
                .unwrap();
                assert_eq!(s.steps, N_STEPS as u64);
                black_box(y[0])
            })
        });
    }
    g.finish();
}

fn bench_duration(c: &mut Criterion) {
    let profile = rough_profile(60.0);
    let v = by_name("jiao2020").unwrap();
    let asm = Assembly::new(&v, Some("hpi"), &VehicleFile::preset_label("jiao2020")).unwrap();
    let mut g = c.benchmark_group("preset_hpi_duration");
    g.sample_size(10);
    for t in [1.0, 10.0, 60.0] {
        let cfg = RunConfig { duration_s: t, record_dofs: Some(vec![0, 5, 7]), ..Default::default() };
        g.bench_with_input(BenchmarkId::from_parameter(t), &t, |b, _| {
            b.iter(|| simulate(&asm, Some(&profile), &cfg).unwrap().stats.steps)
        });
    }
    g.finish();
}

criterion_group!(benches, bench_chain, bench_duration);
criterion_main!(benches);
