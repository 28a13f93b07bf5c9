//! The accuracy check's twin run (`ridelab_study::accuracy`) on the
//! drum-and-frame reference problem (`examples/vehicles/drum_frame.toml`,
//! flat ground), in regimes built for each answer:
//! - a double jump (periodic): the twin, started 1e-9 m/s away, ends where
//!   the run does, and the check passes;
//! - chaos: the twin differs by percents, the verdict is
//!   `initial_state_sensitive` and the warning says so, without advising a
//!   tighter tolerance;
//! - chaos where the tolerance does not set the steps: the companion at 4x
//!   the tolerance takes the same steps and differs by exactly 0, the step
//!   companion (half the largest step) measures instead, and the twin
//!   sees the sensitivity;
//! - a double jump whose companion takes the run's steps: the step
//!   companion measures, so the verdict `within_target` follows from a
//!   measured difference and not from the companion's exact 0.
//!
//! In both chaotic cases the twin's divergence persists in the tight pair
//! (the run and its twin at a 100x tighter tolerance).
//!
//! The twin's start is [`RunConfig::initial_velocity_perturbation`],
//! which is also a run option (`initial_velocity_perturbation_m_per_s`);
//! its bad values are refused with the field named.

use ridelab_study::accuracy::{AccuracyCheck, AccuracyVerdict, SENSITIVE_TWIN_DIFFERENCE, STATISTICS_TARGET};
use ridelab_study::compaction::DrumMode;
use ridelab_study::param_path::Edit;
use ridelab_study::run_report::RunReport;
use ridelab_study::scenario::{Excitation, Scenario, TerrainRequest, VehicleSource};
use ridelab_study::simulate::simulate;
use std::path::PathBuf;

/// The drum and frame on flat soil of stiffness `k` (both `k_sp` and
/// `k_se`), N/m, with eccentric moment `me`, kg m: 10 s, statistics
/// after 5 s, the accuracy check on.
fn frame(k: f64, me: f64, perturbation: f64) -> RunReport {
    let file = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/vehicles/drum_frame.toml");
    let s = Scenario {
        vehicle: VehicleSource::File(file),
        duration_s: 10.0,
        settle_s: 5.0,
        excitation: Excitation { eccentric_moment_kg_m: Some(me), frequency_hz: None },
        terrain: TerrainRequest { roughness: Some("flat".into()), ..Default::default() },
        accuracy_check: AccuracyCheck::Always,
        initial_velocity_perturbation_m_per_s: perturbation,
        ..Default::default()
    };
    let edit: Edit = format!("connection.soil.element.*_stiffness_n_per_m={k}").parse().unwrap();
    simulate(&s.with_edits(&[edit]).unwrap()).unwrap()
}

#[test]
fn a_periodic_double_jump_forgets_its_start() {
    let r = frame(120e6, 6.0, 0.0);
    assert_eq!(r.compaction.as_ref().unwrap().mode, DrumMode::DoubleJump);
    let a = &r.solver.accuracy;
    assert!(a.checked && a.contact_switch_rate_hz > 10.0, "{a:?}");
    assert!(a.twin_difference.unwrap() <= 1e-6, "{a:?}");
    assert!(a.tight_rtol.is_none(), "no tight pair for a twin that agrees: {a:?}");
    assert_eq!(a.verdict, Some(AccuracyVerdict::WithinTarget));
    assert!(r.solver.warnings.is_empty(), "{:?}", r.solver.warnings);
}

/// The double jump's steps are set by the largest step and the contact
/// refinement: the companion at 4x the tolerance takes exactly the run's
/// steps and measures nothing (a difference of exactly 0). The verdict
/// must then come from a companion that can measure: the step companion
/// at half the largest step, whose difference is not 0.
#[test]
fn a_companion_that_takes_the_runs_steps_is_replaced_by_one_with_half_the_step() {
    let r = frame(120e6, 6.0, 0.0);
    let a = &r.solver.accuracy;
    assert_eq!(a.companion_difference, Some(0.0), "the companion takes the run's steps: {a:?}");
    assert_eq!(a.companion_steps, Some(r.solver.stats.steps), "{a:?}");
    assert_eq!(a.step_companion_max_step_s, Some(0.5 / 256.0), "{a:?}");
    let d = a.step_companion_difference.unwrap();
    assert!(d > 0.0 && d < STATISTICS_TARGET, "{a:?}");
    assert_eq!(a.estimated_error, Some(d), "the estimate is the step companion's: {a:?}");
    assert_eq!(a.verdict, Some(AccuracyVerdict::WithinTarget));
    assert!(a.verdict_reason.as_deref().unwrap().contains("step companion"), "{a:?}");
}

#[test]
fn a_chaotic_drum_is_named_sensitive_and_not_sent_to_a_tighter_tolerance() {
    let r = frame(180e6, 8.0, 0.0);
    assert_eq!(r.compaction.as_ref().unwrap().mode, DrumMode::Chaotic);
    let a = &r.solver.accuracy;
    assert!(a.twin_difference.unwrap() > 1e-2, "{a:?}");
    assert!(a.tight_twin_difference.unwrap() > 1e-2, "persists at 100x tighter: {a:?}");
    assert_eq!(a.verdict, Some(AccuracyVerdict::InitialStateSensitive));
    let w = r.solver.warnings.iter().find(|w| w.contains("sensitive to its initial state"));
    let w = w.unwrap_or_else(|| panic!("{:?}", r.solver.warnings));
    assert!(!w.contains("tighten"), "{w}");
    // The twin is the run started 1e-9 m/s away: the same scenario with
    // that perturbation gives its statistics, and they differ as reported.
    let twin = frame(180e6, 8.0, 1e-9);
    let (a0, a1) = (r.responses["drum_heave"].summary.rms, twin.responses["drum_heave"].summary.rms);
    assert!((a0 - a1).abs() / a0.max(a1) <= a.twin_difference.unwrap() + 1e-15);
    assert!((a0 - a1).abs() / a0.max(a1) > SENSITIVE_TWIN_DIFFERENCE);
}

#[test]
fn only_the_twin_sees_chaos_where_the_tolerance_does_not_set_the_steps() {
    let r = frame(120e6, 10.0, 0.0);
    assert_eq!(r.compaction.as_ref().unwrap().mode, DrumMode::Chaotic);
    let a = &r.solver.accuracy;
    assert_eq!(a.companion_difference, Some(0.0), "the companion takes the run's steps: {a:?}");
    assert!(a.step_companion_difference.unwrap() > 0.0, "the step companion measures: {a:?}");
    assert!(a.twin_difference.unwrap() > 1e-2, "{a:?}");
    assert!(a.tight_twin_difference.unwrap() > 1e-2, "persists at 100x tighter: {a:?}");
    assert_eq!(a.verdict, Some(AccuracyVerdict::InitialStateSensitive));
}

#[test]
fn a_perturbation_out_of_range_names_the_field() {
    for bad in [f64::NAN, 2.0, -1.5] {
        let s = Scenario { initial_velocity_perturbation_m_per_s: bad, ..Default::default() };
        let e = s.prepare().unwrap_err().to_string();
        assert!(e.contains("initial_velocity_perturbation_m_per_s") && e.contains("within +-1"), "{e}");
    }
}

/// A study's point runs the same check as a single run (`auto`, the
/// scenario's default) and carries its verdict; the study's report counts
/// and names the flagged points. Here a double jump (within its target)
/// and chaos (sensitive to its initial state) on the same drum and soil.
/// A point written before the verdicts were recorded still reads.
#[test]
fn a_study_point_carries_its_accuracy_verdict_and_the_report_counts_the_flagged() {
    use ridelab_study::design::spec::StudyFile;
    use ridelab_study::design::{run as run_study, Point, RunOptions, Study};
    let file = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/vehicles/drum_frame.toml");
    let text = format!(
        r#"[study]
kind = "sweep"
vehicle = "{}"
[run]
duration_s = 10.0
settle_s = 5.0
[run.terrain]
roughness = "flat"
[[parameter]]
path = "connection.soil.element.*_stiffness_n_per_m"
values = [120e6]
[[parameter]]
path = "run.excitation.eccentric_moment_kg_m"
values = [6.0, 10.0]
[[objective]]
response = "drum_heave"
metric = "rms"
"#,
        file.display()
    );
    let study =
        Study::new(StudyFile::from_toml_str(&text, std::path::Path::new("s.toml")).unwrap(), "s.toml")
            .unwrap();
    let rep = run_study(&study, &RunOptions::default()).unwrap();
    let verdict = |i: usize| rep.points[i].accuracy["run"].verdict;
    assert_eq!(verdict(0), Some(AccuracyVerdict::WithinTarget));
    assert_eq!(verdict(1), Some(AccuracyVerdict::InitialStateSensitive));
    // The same verdict as a single run of the point.
    assert_eq!(
        rep.points[1].accuracy["run"].twin_difference,
        frame(120e6, 10.0, 0.0).solver.accuracy.twin_difference
    );
    let w = rep.accuracy_warning.as_deref().unwrap();
    assert!(w.contains("flags 1 of 2 points (initial_state_sensitive in 1): point 1;"), "{w}");
    let dir = std::env::temp_dir().join(format!("ridelab-accuracy-study-{}", std::process::id()));
    ridelab_study::design::report::write_report(&rep, None, &dir).unwrap();
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(html.contains("the accuracy check flags 1 of 2 points"), "report.html");
    let _ = std::fs::remove_dir_all(&dir);
    // A journal line of before: no `accuracy` key.
    let mut old = serde_json::to_value(&rep.points[1]).unwrap();
    old.as_object_mut().unwrap().remove("accuracy");
    let p: Point = serde_json::from_value(old).unwrap();
    assert!(p.accuracy.is_empty() && p.accuracy_flags().is_empty());
}
