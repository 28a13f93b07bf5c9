//! The accuracy catalogue (issue 15, item 4): the default integration
//! against DOPRI5 at rtol 1e-10, atol 1e-13 on vehicles beyond the preset.
//!
//! Cases: the preset (`tri`) at roughness scale 1 and at the calibrated
//! scale 0.143; the preset with unilateral soil (drum lift-off) under
//! `tri` and `hpi`; a quarter car whose tyre leaves the ground; a quarter
//! car with a rebound stop open at rest; a pitch-plane car; a linear chain
//! of 60 masses (the last four in `examples/vehicles/`).
//!
//! Each case asserts issue 15's target on the default settings: the r.m.s.
//! and weighted r.m.s. of every response within [`STATISTICS_TARGET`]
//! (0.5 %) of the reference, **or** a warning whose estimated error is
//! itself above the target (the run said it may be off). A case that meets
//! the target must also follow the reference's trajectory: the largest
//! sample-by-sample difference of every response within 1 % of its r.m.s.
//! The lift-off cases are sensitive (docs/accuracy.md): they must be
//! checked (`auto` runs their companion and twin), and `tri` must warn and
//! be named limited by its tolerance (over 10 s; over 60 s it is chaotic). The
//! measured table is in docs/accuracy.md.

use ridelab_model::elements::Element;
use ridelab_model::presets::by_name;
use ridelab_model::solver::Integrator;
use ridelab_model::{Assembly, RunConfig, VehicleFile};
use ridelab_study::accuracy::{AccuracyVerdict, STATISTICS_TARGET};
use ridelab_study::compare::{run_vehicle, CompareSpec, MountRun};
use std::path::{Path, PathBuf};

/// One catalogue case.
struct Case {
    name: &'static str,
    vehicle: VehicleFile,
    label: PathBuf,
    mount: Option<&'static str>,
    speed_m_per_s: f64,
    roughness_scale: f64,
    duration_s: f64,
    /// Known to amplify local errors strongly: the default must warn.
    must_warn: bool,
}

fn example(file: &str) -> (VehicleFile, PathBuf) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/vehicles").join(file);
    (VehicleFile::from_path(&path).unwrap(), PathBuf::from(file))
}

fn preset(unilateral_soil: bool) -> (VehicleFile, PathBuf) {
    let mut v = by_name("jiao2020").unwrap();
    if unilateral_soil {
        let mut n = 0;
        for c in &mut v.connections {
            if let Element::ElastoplasticSoil(s) = &mut c.element {
                s.unilateral = true;
                n += 1;
            }
        }
        assert_eq!(n, 2, "the preset's drum rests on two soil halves");
    }
    (v, VehicleFile::preset_label("jiao2020"))
}

fn cases() -> Vec<Case> {
    let case =
        |name, (vehicle, label): (VehicleFile, PathBuf), mount, speed, scale, duration, must_warn| Case {
            name,
            vehicle,
            label,
            mount,
            speed_m_per_s: speed,
            roughness_scale: scale,
            duration_s: duration,
            must_warn,
        };
    vec![
        case("preset tri, scale 1", preset(false), Some("tri"), 0.83, 1.0, 10.0, false),
        case("preset tri, scale 0.143", preset(false), Some("tri"), 0.83, 0.143, 10.0, false),
        case("preset lift-off tri", preset(true), Some("tri"), 0.83, 1.0, 10.0, true),
        case("preset lift-off hpi", preset(true), Some("hpi"), 0.83, 1.0, 10.0, false),
        case("quarter car, tyre lift-off", example("quarter_car_liftoff.toml"), None, 15.0, 1.0, 10.0, false),
        case("quarter car, rebound stop", example("quarter_car_end_stop.toml"), None, 15.0, 1.0, 10.0, false),
        case("pitch-plane car", example("pitch_plane_car.toml"), None, 15.0, 1.0, 10.0, false),
        case("chain of 60 masses", example("chain60.toml"), None, 15.0, 1.0, 4.0, false),
    ]
}

fn run(c: &Case, integrator: Integrator) -> MountRun {
    let asm = Assembly::new(&c.vehicle, c.mount, &c.label).unwrap();
    let mut terrain = c.vehicle.default_terrain();
    terrain.scale = c.roughness_scale;
    let (lo, hi) = asm.terrain_range_m(c.speed_m_per_s, c.duration_s).unwrap();
    let profile = ridelab_terrain::Terrain::from(ridelab_terrain::generate(&terrain, lo, hi).unwrap());
    let spec = CompareSpec {
        mounts: vec![],
        run: RunConfig {
            duration_s: c.duration_s,
            speed_m_per_s: c.speed_m_per_s,
            sample_rate_hz: 512.0,
            integrator,
            ..Default::default()
        },
        settle_s: 2.0_f64.min(c.duration_s / 4.0),
        evaluation: Default::default(),
        keep_series: true,
        series_window_s: None,
        cancel: None,
        accuracy_check: Default::default(),
    };
    run_vehicle(&c.vehicle, &c.label, c.mount, Some(&profile), &spec).unwrap()
}

/// The largest relative difference of a response's r.m.s. or weighted
/// r.m.s., and of its samples (in units of the reference's r.m.s.).
fn errors(run: &MountRun, reference: &MountRun) -> (f64, f64) {
    let (mut stats, mut samples) = (0.0f64, 0.0f64);
    for (name, r) in &reference.responses {
        let f = &run.responses[name];
        stats = stats.max((f.summary.rms / r.summary.rms - 1.0).abs());
        if let (Some(a), Some(b)) = (f.weighted_rms, r.weighted_rms) {
            stats = stats.max((a / b - 1.0).abs());
        }
        let (x, y) = (&run.series[name], &reference.series[name]);
        assert_eq!(x.len(), y.len(), "{name}: same sample times");
        let worst = x.iter().zip(y).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        samples = samples.max(worst / r.summary.rms);
    }
    (stats, samples)
}

/// Runs case `name` of [`cases`] against its reference and asserts the
/// target (module docs); prints its row of the table in docs/accuracy.md.
fn check_case(name: &str) {
    let c = cases().into_iter().find(|c| c.name == name).expect("a catalogue case");
    let reference = run(&c, Integrator::dopri5(1e-10, 1e-13));
    let fast = run(&c, Integrator::default());
    let (stats, samples) = errors(&fast, &reference);
    let a = &fast.accuracy;
    eprintln!("| case | statistics error | sample error / rms | estimate | twin | warning | switches/s | steps | reference steps |");
    eprintln!(
        "| {} | {stats:.1e} | {samples:.1e} | {} | {} | {} | {:.1} | {} | {} |",
        c.name,
        a.estimated_error.map_or("-".into(), |e| format!("{e:.1e}")),
        a.twin_difference.map_or("-".into(), |e| format!("{e:.1e}")),
        if fast.warnings.is_empty() { "no" } else { "yes" },
        a.contact_switch_rate_hz,
        fast.solver.steps,
        reference.solver.steps
    );
    let above = |d: Option<f64>| d.is_some_and(|e| e > STATISTICS_TARGET);
    let warned = (above(a.estimated_error) || above(a.twin_difference)) && !fast.warnings.is_empty();
    assert!(
        stats <= STATISTICS_TARGET || warned,
        "{}: statistics {stats:.2e} off without a warning (estimate {:?}, warnings {:?})",
        c.name,
        a.estimated_error,
        fast.warnings
    );
    // The contact cases exercise what they are named for.
    let has_contact = c.name.contains("lift-off") || c.name.contains("stop");
    assert!(!has_contact || a.contact_switches > 0, "{}: no contact switches", c.name);
    if c.must_warn {
        assert!(warned, "{}: a sensitive case must warn (estimate {:?})", c.name, a.estimated_error);
        // And say why. Over these 10 s a twin started 1e-9 m/s away stays
        // within 1e-4 (the drum's rocking amplifies a perturbation about
        // e-fold in 3 s), so a tighter tolerance does converge the
        // statistics, as the reference shows: the tolerance is the limit.
        // Over 60 s it is not (docs/accuracy.md, "Chaotic regimes").
        assert_eq!(a.verdict, Some(AccuracyVerdict::ToleranceLimited), "{}: {a:?}", c.name);
    } else if !warned {
        assert!(samples <= 0.01, "{}: samples {samples:.2e} of the r.m.s. from the reference", c.name);
    }
}

#[test]
fn preset_tri_at_roughness_scale_1() {
    check_case("preset tri, scale 1");
}

#[test]
fn preset_tri_at_the_calibrated_roughness_scale() {
    check_case("preset tri, scale 0.143");
}

#[test]
fn preset_with_drum_lift_off_tri_warns() {
    check_case("preset lift-off tri");
}

#[test]
fn preset_with_drum_lift_off_hpi() {
    check_case("preset lift-off hpi");
}

#[test]
fn quarter_car_whose_tyre_leaves_the_ground() {
    check_case("quarter car, tyre lift-off");
}

#[test]
fn quarter_car_with_a_rebound_stop_open_at_rest() {
    check_case("quarter car, rebound stop");
}

#[test]
fn pitch_plane_car() {
    check_case("pitch-plane car");
}

#[test]
fn linear_chain_of_60_masses() {
    check_case("chain of 60 masses");
}

/// The preset with drum lift-off (`--soil-contact unilateral`) under `tri`
/// over 20 s: its twin, started 1e-9 m/s away, differs by more than 1e-4
/// at the default tolerance because it takes other step decisions, but
/// the statistics converge as the tolerance tightens (10 % off at the
/// default, 1.3e-4 at rtol 1e-7, docs/accuracy.md). The tight pair shows
/// it: at 100x tighter the twin agrees within 1e-4. So the verdict is
/// `tolerance_limited`, and the warning advises a tighter tolerance.
#[test]
fn preset_with_drum_lift_off_tri_over_20_s_is_limited_by_its_tolerance_not_sensitive() {
    use ridelab_study::scenario::{Scenario, SoilContact};
    let s = Scenario {
        mount: Some("tri".into()),
        duration_s: 20.0,
        soil_contact: Some(SoilContact::Unilateral),
        ..Default::default()
    };
    let r = ridelab_study::simulate::simulate(&s).unwrap();
    let a = &r.solver.accuracy;
    assert!(a.checked, "{a:?}");
    assert!(a.twin_difference.unwrap() > ridelab_study::accuracy::SENSITIVE_TWIN_DIFFERENCE, "{a:?}");
    assert!(a.tight_twin_difference.unwrap() <= ridelab_study::accuracy::SENSITIVE_TWIN_DIFFERENCE, "{a:?}");
    assert_eq!(a.verdict, Some(AccuracyVerdict::ToleranceLimited), "{a:?}");
    let w = r.solver.warnings.iter().find(|w| w.contains("tighten"));
    assert!(w.is_some_and(|w| !w.contains("sensitive to its initial state")), "{:?}", r.solver.warnings);
}

/// The preset with its suspension seat (`--seat suspension`) over 20 s:
/// the tyres switch 3.7 times per second, below `auto`'s 10, but the seat
/// hits its end stops (unilateral too, inside its force law) often enough
/// to bring the rate above it. `auto` counts them and checks the run.
#[test]
fn a_suspension_seat_on_its_end_stops_counts_for_auto() {
    use ridelab_study::accuracy::AUTO_SWITCH_RATE_HZ;
    use ridelab_study::scenario::Scenario;
    let s = Scenario { seat: Some("suspension".into()), duration_s: 20.0, ..Default::default() };
    let r = ridelab_study::simulate::simulate(&s).unwrap();
    let a = &r.solver.accuracy;
    assert!((a.contact_switches as f64 / 20.0) < AUTO_SWITCH_RATE_HZ, "{a:?}");
    assert!(a.end_stop_switches > 0, "{a:?}");
    let stops = r.elements.values().find_map(|l| l.end_stops).expect("a suspension seat");
    assert!(stops.end_stop_contacts > 0, "the statistics window sees stop contacts too: {stops:?}");
    assert_eq!(a.contact_switch_rate_hz, (a.contact_switches + a.end_stop_switches) as f64 / 20.0);
    assert!(a.contact_switch_rate_hz > AUTO_SWITCH_RATE_HZ && a.checked, "{a:?}");
    assert!(a.reason.contains("end-stop"), "{}", a.reason);
}
