//! Work-precision of both integrators over their tolerance (issue 15,
//! item 5), on the preset and on the preset with drum lift-off
//! (unilateral soil), `tri` mount, default terrain.
//!
//! For each case: a DOPRI5 reference at rtol 1e-10 (atol 1e-13), then each
//! integrator over an rtol sweep (atol = rtol * 1e-3). Error: the largest
//! relative error of a response's r.m.s. or weighted r.m.s. against the
//! reference. Wall time: the integration only (no accuracy check), best of
//! `REPEATS` runs, one thread. The last row of each case is the default
//! run with its `auto` accuracy check, timed with the companion.
//!
//! `cargo run --release -p ridelab-study --example work_precision_tolerance -- [DURATION_S]`
//! (default 20 s). Prints a Markdown table.

use ridelab_model::elements::Element;
use ridelab_model::presets::by_name;
use ridelab_model::solver::exprk::ExpRkOptions;
use ridelab_model::solver::{Integrator, Tolerance};
use ridelab_model::{Assembly, RunConfig, VehicleFile};
use ridelab_study::accuracy::AccuracyCheck;
use ridelab_study::compare::{run_mount, CompareSpec, MountRun};

const REPEATS: usize = 3;

fn run(
    v: &VehicleFile,
    profile: &ridelab_terrain::Terrain,
    cfg: RunConfig,
    check: AccuracyCheck,
) -> (MountRun, f64) {
    let label = VehicleFile::preset_label("jiao2020");
    let spec = CompareSpec {
        mounts: vec![],
        run: cfg,
        settle_s: 5.0,
        evaluation: Default::default(),
        keep_series: false,
        series_window_s: None,
        cancel: None,
        accuracy_check: check,
    };
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..REPEATS {
        let r = run_mount(v, &label, "tri", Some(profile), &spec).expect("run");
        best = best.min(r.wall_time_s + r.accuracy.companion_wall_time_s.unwrap_or(0.0));
        out = Some(r);
    }
    (out.unwrap(), best)
}

fn error(r: &MountRun, reference: &MountRun) -> f64 {
    let mut e = 0.0f64;
    for (name, rep) in &reference.responses {
        let f = &r.responses[name];
        e = e.max((f.summary.rms / rep.summary.rms - 1.0).abs());
        if let (Some(a), Some(b)) = (f.weighted_rms, rep.weighted_rms) {
            e = e.max((a / b - 1.0).abs());
        }
    }
    e
}

fn exponential(rtol: f64) -> Integrator {
    Integrator::Exponential(ExpRkOptions {
        tolerance: Some(Tolerance { rtol, atol: rtol * 1e-3 }),
        ..Default::default()
    })
}

fn main() {
    let duration: f64 = std::env::args().nth(1).map(|s| s.parse().expect("DURATION_S")).unwrap_or(20.0);
    let base = RunConfig { duration_s: duration, ..Default::default() };
    println!("| case | integrator | rtol | steps | wall ms | error | estimate (auto check) |");
    println!("|---|---|---|---|---|---|---|");
    for lift_off in [false, true] {
        let mut v = by_name("jiao2020").unwrap();
        for c in &mut v.connections {
            if let Element::ElastoplasticSoil(s) = &mut c.element {
                s.unilateral = lift_off;
            }
        }
        let case = if lift_off { "preset, drum lift-off" } else { "preset" };
        let asm = Assembly::new(&v, Some("tri"), &VehicleFile::preset_label("jiao2020")).unwrap();
        let (lo, hi) = asm.terrain_range_m(base.speed_m_per_s, duration).unwrap();
        let profile =
            ridelab_terrain::Terrain::from(ridelab_terrain::generate(&v.default_terrain(), lo, hi).unwrap());
        let cfg = |integrator| RunConfig { integrator, ..base.clone() };
        let (reference, t) = run(&v, &profile, cfg(Integrator::dopri5(1e-10, 1e-13)), AccuracyCheck::Off);
        println!(
            "| {case} | DOPRI5 (reference) | 1e-10 | {} | {:.1} | - | - |",
            reference.solver.steps,
            1e3 * t
        );
        for rtol in [1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9] {
            let (r, t) = run(&v, &profile, cfg(Integrator::dopri5(rtol, rtol * 1e-3)), AccuracyCheck::Off);
            let e = error(&r, &reference);
            println!("| {case} | DOPRI5 | {rtol:.0e} | {} | {:.1} | {e:.1e} | |", r.solver.steps, 1e3 * t);
        }
        for rtol in [1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8] {
            let (r, t) = run(&v, &profile, cfg(exponential(rtol)), AccuracyCheck::Off);
            let e = error(&r, &reference);
            println!(
                "| {case} | exponential | {rtol:.0e} | {} | {:.1} | {e:.1e} | |",
                r.solver.steps,
                1e3 * t
            );
        }
        let (r, t) = run(&v, &profile, cfg(Integrator::default()), AccuracyCheck::Auto);
        let estimate = match r.accuracy.estimated_error {
            Some(x) => format!("{x:.1e}{}", if r.warnings.is_empty() { "" } else { ", warns" }),
            None => "not run".into(),
        };
        println!(
            "| {case} | exponential, default + auto check | 1e-2 | {} | {:.1} | {:.1e} | {estimate} |",
            r.solver.steps,
            1e3 * t,
            error(&r, &reference)
        );
    }
}
