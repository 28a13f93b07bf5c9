//! Work-precision of the integrators on the preset (issue 7, item 3).
//!
//! For each mount kind: a DOPRI5 reference at rtol 1e-10 (atol 1e-13), then
//! DOPRI5 over an rtol sweep and the exponential integrator over its step
//! and its contact-refinement levels.
//! Errors against the reference: the weighted r.m.s. of the three responses
//! (largest relative error of the three) and the trajectory (largest
//! |seat acceleration - reference| over the statistics window, relative to
//! the reference's r.m.s.). Wall time: the integration only, best of
//! `REPEATS` runs, one thread.
//!
//! `cargo run --release -p ridelab-study --example work_precision -- [DURATION_S] [MOUNT ...]`
//! (default: 60 s, `tri hpi`). Prints a Markdown table.

use ridelab_model::presets::by_name;
use ridelab_model::solver::Integrator;
use ridelab_model::{Assembly, RunConfig, VehicleFile};
use ridelab_study::compare::{run_mount, CompareSpec, MountRun};

const REPEATS: usize = 3;

fn run(
    v: &VehicleFile,
    label: &std::path::Path,
    mount: &str,
    profile: Option<&ridelab_terrain::Terrain>,
    cfg: RunConfig,
) -> (MountRun, f64) {
    let spec = CompareSpec {
        mounts: vec![mount.to_string()],
        run: cfg,
        settle_s: 5.0,
        evaluation: Default::default(),
        keep_series: true,
        series_window_s: None,
        cancel: None,
        accuracy_check: Default::default(),
    };
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..REPEATS {
        let r = run_mount(v, label, mount, profile, &spec).expect("run");
        best = best.min(r.wall_time_s);
        out = Some(r);
    }
    (out.unwrap(), best)
}

/// Largest |seat acceleration - reference| over the samples `k` of the
/// statistics window with `k % stride == 0` (the step ends of a step of
/// `stride` sample intervals), relative to the reference's r.m.s.
fn trajectory_error_at(r: &MountRun, reference: &MountRun, settle_s: f64, stride: usize) -> f64 {
    let start = reference.time_s.partition_point(|&t| t < settle_s - 1e-9);
    let (x, xr) = (&r.series["seat_heave"], &reference.series["seat_heave"]);
    let rms = (xr[start..].iter().map(|v| v * v).sum::<f64>() / (xr.len() - start) as f64).sqrt();
    (start..xr.len()).filter(|k| k % stride == 0).map(|k| (x[k] - xr[k]).abs()).fold(0.0, f64::max) / rms
}

fn errors(r: &MountRun, reference: &MountRun, settle_s: f64) -> (f64, f64) {
    let mut rms_err = 0.0f64;
    for (name, rep) in &reference.responses {
        let (a, b) = (r.responses[name].weighted_rms.unwrap(), rep.weighted_rms.unwrap());
        rms_err = rms_err.max(((a - b) / b).abs());
    }
    (rms_err, trajectory_error_at(r, reference, settle_s, 1))
}

fn main() {
    let mut args = std::env::args().skip(1);
    let duration: f64 = args.next().map(|s| s.parse().expect("DURATION_S")).unwrap_or(60.0);
    let mut mounts: Vec<String> = args.collect();
    if mounts.is_empty() {
        mounts = vec!["tri".into(), "hpi".into()];
    }
    let v = by_name("jiao2020").unwrap();
    let label = VehicleFile::preset_label("jiao2020");
    let base = RunConfig { duration_s: duration, ..Default::default() };
    println!("| mount | integrator | setting | steps | RHS calls | wall ms | weighted r.m.s. error | trajectory error |");
    println!("|---|---|---|---|---|---|---|---|");
    for mount in &mounts {
        let asm = Assembly::new(&v, Some(mount), &label).unwrap();
        let (lo, hi) = asm.terrain_range_m(base.speed_m_per_s, duration).unwrap();
        let profile =
            ridelab_terrain::Terrain::from(ridelab_terrain::generate(&v.default_terrain(), lo, hi).unwrap());
        let reference_cfg = RunConfig { integrator: Integrator::dopri5(1e-10, 1e-13), ..base.clone() };
        let (reference, t_ref) = run(&v, &label, mount, Some(&profile), reference_cfg);
        println!(
            "| {mount} | DOPRI5 (reference) | rtol 1e-10 | {} | {} | {:.1} | - | - |",
            reference.solver.steps,
            reference.solver.rhs_evaluations,
            1e3 * t_ref
        );
        for rtol in [1e-4, 1e-6] {
            let cfg = RunConfig { integrator: Integrator::dopri5(rtol, rtol * 1e-3), ..base.clone() };
            let (r, t) = run(&v, &label, mount, Some(&profile), cfg);
            let (e_rms, e_traj) = errors(&r, &reference, 5.0);
            println!(
                "| {mount} | DOPRI5 | rtol {rtol:.0e}, atol {:.0e} | {} | {} | {:.1} | {e_rms:.1e} | {e_traj:.1e} |",
                rtol * 1e-3,
                r.solver.steps,
                r.solver.rhs_evaluations,
                1e3 * t
            );
        }
        let dt = 1.0 / base.sample_rate_hz;
        // (step / sample interval, refinement levels).
        for (f, levels) in [
            (0.5, 2u32),
            (1.0, 0),
            (1.0, 2),
            (1.0, 4),
            (2.0, 0),
            (2.0, 2),
            (2.0, 3),
            (2.0, 4),
            (4.0, 3),
            (4.0, 4),
        ] {
            let h = dt * f;
            let cfg =
                RunConfig { integrator: Integrator::exponential_fixed(h * 1.000001, levels), ..base.clone() };
            let (r, t) = run(&v, &label, mount, Some(&profile), cfg);
            let (e_rms, e_traj) = errors(&r, &reference, 5.0);
            // With several samples per step: the trajectory error at the step ends alone.
            let at_ends = if f > 1.0 {
                format!(" ({:.1e} at step ends)", trajectory_error_at(&r, &reference, 5.0, f as usize))
            } else {
                String::new()
            };
            println!(
                "| {mount} | exponential RK4 | h = 1/{} s, {levels} refinement levels | {} ({} refined) | {} | {:.1} | {e_rms:.1e} | {e_traj:.1e}{at_ends} |",
                (base.sample_rate_hz / f).round(),
                r.solver.steps,
                r.solver.rejected,
                r.solver.rhs_evaluations,
                1e3 * t
            );
        }
    }
}
