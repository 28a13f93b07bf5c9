//! The drum's operating modes and compaction meter values of a simulated run
//! (issue 21), on two reference problems shipped in `examples/vehicles/`
//! that are not the preset:
//! - `drum_sdof.toml` (one DOF): contact loss starts where linear theory says,
//!   `F0 / (m g) = |K − m ω²| / |K|`, with `K` the soil's complex stiffness;
//! - `drum_frame.toml` (drum and frame): cases built to be contact, partial
//!   uplift, double jump, period four and chaos, and CMV rising with the
//!   soil's stiffness below the double-jump onset.
//!
//! Rocking is built from an inline drum with two halves shaken in roll.

use ridelab_study::compaction::{CompactionReport, DrumMode};
use ridelab_study::param_path::Edit;
use ridelab_study::scenario::{Excitation, Scenario, SoilContact, TerrainRequest, VehicleSource};
use ridelab_study::simulate::simulate;
use std::path::PathBuf;

fn vehicle(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/vehicles").join(name)
}

fn run(source: VehicleSource, eccentric_moment_kg_m: f64, edits: &[&str]) -> CompactionReport {
    let s = Scenario {
        vehicle: source,
        duration_s: 10.0,
        settle_s: 5.0,
        excitation: Excitation { eccentric_moment_kg_m: Some(eccentric_moment_kg_m), frequency_hz: None },
        terrain: TerrainRequest { roughness: Some("flat".into()), ..Default::default() },
        ..Default::default()
    };
    let edits: Vec<Edit> = edits.iter().map(|e| e.parse().unwrap()).collect();
    let s = s.with_edits(&edits).unwrap();
    simulate(&s).unwrap().compaction.expect("a drum on soil with an eccentric")
}

fn frame(stiffness: f64, eccentric_moment_kg_m: f64) -> CompactionReport {
    let k = format!("{stiffness}");
    run(
        VehicleSource::File(vehicle("drum_frame.toml")),
        eccentric_moment_kg_m,
        &[
            &format!("connection.soil.element.plastic_stiffness_n_per_m={k}"),
            &format!("connection.soil.element.elastic_stiffness_n_per_m={k}"),
        ],
    )
}

#[test]
fn contact_loss_starts_at_the_linear_threshold() {
    // drum_sdof.toml: m = 4000 kg, k_sp = k_se = 20 MN/m, c_se = 200 kN s/m, 30 Hz.
    let (m, ksp, kse, c, f, g) = (4000.0, 20e6, 20e6, 2e5, 30.0, 9.80665);
    let w = 2.0 * std::f64::consts::PI * f;
    // K = k_sp (k_se + j w c) / (k_sp + k_se + j w c), in real and imaginary parts.
    let (nr, ni) = (ksp * kse, ksp * w * c);
    let (dr, di) = (ksp + kse, w * c);
    let d2 = dr * dr + di * di;
    let (kr, ki) = ((nr * dr + ni * di) / d2, (ni * dr - nr * di) / d2);
    let ratio = (kr - m * w * w).hypot(ki) / kr.hypot(ki);
    let threshold = ratio * m * g / (w * w);
    assert!((threshold - 9.066).abs() < 1e-3, "{threshold}");
    let below = run(VehicleSource::File(vehicle("drum_sdof.toml")), 0.97 * threshold, &[]);
    assert_eq!(below.mode, DrumMode::Contact);
    assert_eq!(below.contact_fraction, 1.0);
    assert_eq!(below.contact_loss_cycles, 0);
    let above = run(VehicleSource::File(vehicle("drum_sdof.toml")), 1.03 * threshold, &[]);
    assert_eq!(above.mode, DrumMode::PartialUplift);
    assert!(above.contact_fraction < 1.0 && above.contact_fraction > 0.9, "{}", above.contact_fraction);
    assert_eq!(above.contact_loss_cycles, above.cycles);
    assert_eq!(above.period, Some(1));
}

/// A bilateral soil cannot let go of the drum, so it is never named as
/// lifting off: above the contact-loss threshold it is in tension for the
/// share of each cycle linear theory gives. drum_sdof.toml made bilateral,
/// at twice the threshold moment: the soil force `W + S sin(ωt + ψ)` with
/// `S = |K| |X| = 2 W` is below 0 for `1/2 - asin(W/S)/π = 1/3` of the time.
#[test]
fn a_bilateral_soil_is_in_tension_not_lifted() {
    let (m, ksp, kse, c, f, g) = (4000.0, 20e6, 20e6, 2e5, 30.0, 9.80665);
    let w = 2.0 * std::f64::consts::PI * f;
    let (nr, ni) = (ksp * kse, ksp * w * c);
    let (dr, di) = (ksp + kse, w * c);
    let d2 = dr * dr + di * di;
    let (kr, ki) = ((nr * dr + ni * di) / d2, (ni * dr - nr * di) / d2);
    // S = |K| F0 / |K - m w^2| = 2 m g.
    let moment = 2.0 * m * g * (kr - m * w * w).hypot(ki) / kr.hypot(ki) / (w * w);
    let s = Scenario {
        vehicle: VehicleSource::File(vehicle("drum_sdof.toml")),
        soil_contact: Some(SoilContact::Bilateral),
        duration_s: 10.0,
        settle_s: 5.0,
        excitation: Excitation { eccentric_moment_kg_m: Some(moment), frequency_hz: None },
        terrain: TerrainRequest { roughness: Some("flat".into()), ..Default::default() },
        ..Default::default()
    };
    let r = simulate(&s).unwrap().compaction.unwrap();
    assert!(!r.soil_can_lift);
    assert_eq!(r.mode, DrumMode::Contact, "no lift-off mode for a soil that cannot lift");
    assert_eq!((r.contact_fraction, r.contact_loss_cycles), (1.0, 0));
    let expected = 0.5 - (0.5f64).asin() / std::f64::consts::PI;
    assert!((r.tension_fraction - expected).abs() < 0.01, "{} vs {expected}", r.tension_fraction);
    assert_eq!(r.tension_cycles, r.cycles);
    // The same drum on a unilateral soil lifts off instead, with no tension.
    let u = simulate(&Scenario { soil_contact: Some(SoilContact::Unilateral), ..s }).unwrap();
    let u = u.compaction.unwrap();
    assert!(u.soil_can_lift && u.mode != DrumMode::Contact && u.tension_fraction == 0.0, "{u:?}");
}

#[test]
fn cases_built_for_each_regime_are_named_so() {
    let contact = frame(50e6, 3.0);
    assert_eq!(contact.mode, DrumMode::Contact);
    assert!(contact.cmv < 1e-3, "{}", contact.cmv);
    // In contact, Ammann's k_B is the real part of the dynamic stiffness on
    // the drum: the soil's K(ω) and the frame on its buffers, K_b (−m_f ω²) /
    // (K_b − m_f ω²), with K_b = k_b + j ω c_b (drum_frame.toml: 50 MN/m,
    // 50 MN/m, 300 kN s/m; 2 MN/m, 20 kN s/m, 5000 kg; 30 Hz).
    let w = 2.0 * std::f64::consts::PI * 30.0;
    let div = |(a, b): (f64, f64), (c, d): (f64, f64)| {
        let n = c * c + d * d;
        ((a * c + b * d) / n, (b * c - a * d) / n)
    };
    let mul = |(a, b): (f64, f64), (c, d): (f64, f64)| (a * c - b * d, a * d + b * c);
    let kv = (50e6, w * 3e5);
    let soil = div(mul((50e6, 0.0), kv), (50e6 + kv.0, kv.1));
    let kb = (2e6, w * 2e4);
    let mfw = 5000.0 * w * w;
    let frame_part = div(mul(kb, (-mfw, 0.0)), (kb.0 - mfw, kb.1));
    let k_b = contact.soil_stiffness_n_per_m.expect("in contact");
    assert!((k_b / (soil.0 + frame_part.0) - 1.0).abs() < 5e-3, "{k_b} vs {}", soil.0 + frame_part.0);
    assert!((contact.drum_mass_kg - 3000.0).abs() < 1e-9);

    let uplift = frame(100e6, 3.0);
    assert_eq!((uplift.mode, uplift.period), (DrumMode::PartialUplift, Some(1)));
    assert_eq!(uplift.soil_stiffness_n_per_m, None);
    assert!(uplift.contact_fraction < 0.9 && uplift.rmv < 1e-3, "{uplift:?}");

    // Period doubling: the odd and even cycles differ, and the f/2 line is strong.
    let double = frame(100e6, 5.0);
    assert_eq!((double.mode, double.period), (DrumMode::DoubleJump, Some(2)));
    assert!(double.rmv > 0.3, "{}", double.rmv);
    assert!(
        double.poincare_change[0] > 1.0 && double.poincare_change[1] < 0.05,
        "{:?}",
        double.poincare_change
    );

    // The next doubling, a periodic orbit of four cycles (not chaos), then chaos.
    let four = frame(100e6, 8.0);
    assert_eq!((four.mode, four.period), (DrumMode::Periodic, Some(4)));
    let chaos = frame(200e6, 8.0);
    assert_eq!((chaos.mode, chaos.period), (DrumMode::Chaotic, None));
    assert!(chaos.poincare_change.iter().all(|m| *m > 0.3), "{:?}", chaos.poincare_change);
}

#[test]
fn cmv_rises_with_soil_stiffness_below_the_double_jump() {
    let cmv: Vec<f64> = [80e6, 120e6, 160e6, 200e6]
        .iter()
        .map(|&k| frame(k, 3.0))
        .map(|r| {
            assert_eq!(r.mode, DrumMode::PartialUplift);
            r.cmv
        })
        .collect();
    assert!(cmv.windows(2).all(|w| w[1] > w[0]), "{cmv:?}");
}

#[test]
fn halves_shaken_in_turn_rock() {
    // A drum with roll on two soil halves under a frame; two eccentrics at
    // the halves in opposite phase shake it in roll only.
    let toml = r#"
[vehicle]
name = "rocking_drum"
description = "a drum shaken in roll"
source = "test case"

[[body]]
name = "frame"
mass_kg = 5000.0
dofs = { z = "z_f" }
source = "test"

[[body]]
name = "drum"
mass_kg = 3000.0
roll_inertia_kg_m2 = 1000.0
dofs = { z = "z_d", roll = "theta_d" }
source = "test"

[[connection]]
name = "buffers"
upper = { body = "frame" }
lower = { body = "drum" }
element = { kind = "kelvin_voigt", stiffness_n_per_m = 2000000.0, damping_n_s_per_m = 20000.0 }
source = "test"

[[connection]]
name = "soil left"
upper = { body = "drum", y_m = 0.6 }
lower = { track = "left", x_m = 0.0 }
element = { kind = "elastoplastic_soil", plastic_stiffness_n_per_m = 50000000.0, elastic_stiffness_n_per_m = 50000000.0, elastic_damping_n_s_per_m = 300000.0, unilateral = true }
source = "test"

[[connection]]
name = "soil right"
upper = { body = "drum", y_m = -0.6 }
lower = { track = "right", x_m = 0.0 }
element = { kind = "elastoplastic_soil", plastic_stiffness_n_per_m = 50000000.0, elastic_stiffness_n_per_m = 50000000.0, elastic_damping_n_s_per_m = 300000.0, unilateral = true }
source = "test"

[[load]]
name = "left eccentric"
body = "drum"
y_m = 0.6
law = { kind = "rotating_eccentric", eccentric_moment_kg_m = 2.0, frequency_hz = 30.0, phase_rad = 0.0 }

[[load]]
name = "right eccentric"
body = "drum"
y_m = -0.6
law = { kind = "rotating_eccentric", eccentric_moment_kg_m = 2.0, frequency_hz = 30.0, phase_rad = 3.141592653589793 }

[[response]]
name = "drum_heave"
dof = "z_d"

[terrain.default]
kind = "flat"
"#;
    let v = ridelab_model::VehicleFile::from_toml_str(toml, std::path::Path::new("<rocking>")).unwrap();
    let r = run(VehicleSource::Inline(std::sync::Arc::new(v)), 2.0, &[]);
    assert_eq!(r.mode, DrumMode::Rocking, "{r:?}");
    assert!(r.contact_fraction < 1.0);
    // In phase, the same eccentrics lift the whole drum: not rocking.
    let mut v = ridelab_model::VehicleFile::from_toml_str(toml, std::path::Path::new("<rocking>")).unwrap();
    let ridelab_model::vehicle::LoadLaw::RotatingEccentric(e) = &mut v.loads[1].law;
    e.phase_rad = 0.0;
    let r = run(VehicleSource::Inline(std::sync::Arc::new(v)), 2.0, &[]);
    assert_ne!(r.mode, DrumMode::Rocking, "{r:?}");
}

#[test]
fn soil_contact_overrides_every_soil_element() {
    let bilateral = Scenario {
        vehicle: VehicleSource::File(vehicle("drum_frame.toml")),
        soil_contact: Some(SoilContact::Bilateral),
        ..Default::default()
    };
    let (v, _) = bilateral.load_vehicle().unwrap();
    let soil = v.connections.iter().find(|c| c.name == "soil").unwrap();
    assert!(matches!(&soil.element, ridelab_model::elements::Element::ElastoplasticSoil(s) if !s.unilateral));
    // A vehicle without soil refuses the option, naming it.
    let none = Scenario {
        vehicle: VehicleSource::File(vehicle("cab_chassis.toml")),
        soil_contact: Some(SoilContact::Unilateral),
        ..Default::default()
    };
    let e = none.prepare().unwrap_err().to_string();
    assert!(e.contains("soil_contact") && e.contains("no elastoplastic_soil"), "{e}");
}

/// A small mode map as a study: each point of a sweep over the soil's
/// stiffness and the eccentric moment holds the run's compaction values and
/// mode, equal to a direct run's; `response = "compaction"` is an objective,
/// refused on a vehicle without a drum on soil.
#[test]
fn a_sweep_holds_each_points_compaction_and_mode() {
    use ridelab_study::design::spec::StudyFile;
    use ridelab_study::design::{run as run_study, RunOptions, Study};
    let text = format!(
        r#"[study]
kind = "sweep"
vehicle = "{}"
[run]
duration_s = 10.0
settle_s = 5.0
[[parameter]]
path = "connection.soil.element.*_stiffness_n_per_m"
values = [50e6, 100e6]
[[parameter]]
path = "run.excitation.eccentric_moment_kg_m"
values = [3.0, 5.0]
[[objective]]
response = "compaction"
metric = "rmv"
goal = "maximise"
"#,
        vehicle("drum_frame.toml").display()
    );
    let file = StudyFile::from_toml_str(&text, std::path::Path::new("map.toml")).unwrap();
    let study = Study::new(file, "map.toml").unwrap();
    let rep = run_study(&study, &RunOptions::default()).unwrap();
    assert_eq!(rep.points.len(), 4);
    let mode_of = |k: f64, me: f64| {
        let p = rep
            .points
            .iter()
            .find(|p| {
                p.parameters["connection.soil.element.*_stiffness_n_per_m"].as_f64() == Some(k)
                    && p.parameters["run.excitation.eccentric_moment_kg_m"].as_f64() == Some(me)
            })
            .unwrap();
        (p.drum_mode.clone().unwrap(), p.compaction.clone())
    };
    let (mode, c) = mode_of(100e6, 5.0);
    assert_eq!(mode, "double_jump");
    assert_eq!(c["mode_index"], 2.0);
    assert_eq!(c["period"], 2.0);
    let direct = frame(100e6, 5.0);
    assert_eq!(c["cmv"], direct.cmv);
    assert_eq!(c["rmv"], direct.rmv);
    assert_eq!(mode_of(50e6, 3.0).0, "contact");
    assert!(mode_of(50e6, 3.0).1.contains_key("soil_stiffness_n_per_m"));
    // The best RMV is the double jump.
    let best = rep.best.as_ref().unwrap();
    assert_eq!(best.parameters["run.excitation.eccentric_moment_kg_m"].as_f64(), Some(5.0));
    // The report draws the mode map and CMV against the stiffness.
    let dir = std::env::temp_dir().join(format!("ridelab-mode-map-{}", std::process::id()));
    ridelab_study::design::report::write_report(&rep, None, &dir).unwrap();
    let svg = std::fs::read_to_string(dir.join("drum_mode_map.svg")).unwrap();
    assert!(svg.contains("double jump") && svg.contains("in contact"), "the legend");
    assert!(dir.join("cmv.png").exists());
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(html.contains("operating mode") && html.contains("drum_mode_map"), "report.html");
    let _ = std::fs::remove_dir_all(&dir);

    let no_drum = format!(
        r#"[study]
kind = "sweep"
vehicle = "{}"
mount = "soft"
[[parameter]]
path = "run.speed_m_per_s"
values = [2.0, 3.0]
[[objective]]
response = "compaction"
metric = "cmv"
"#,
        vehicle("cab_chassis.toml").display()
    );
    let file = StudyFile::from_toml_str(&no_drum, std::path::Path::new("map.toml")).unwrap();
    let e = Study::new(file, "map.toml").unwrap_err().to_string();
    assert!(e.contains("compaction") && e.contains("elastoplastic_soil"), "{e}");
}

/// What lift-off does to the cab: a comparison study of two mounts whose
/// parameter is `run.soil_contact`; its unilateral point equals a direct
/// unilateral run of each mount, and differs from the bilateral one.
#[test]
fn a_comparison_study_shows_lift_off_on_the_cab() {
    use ridelab_study::design::spec::StudyFile;
    use ridelab_study::design::{run as run_study, RunOptions, Study};
    let text = r#"[study]
kind = "sweep"
preset = "jiao2020"
compare = ["tri", "hpi"]
[run]
duration_s = 8.0
settle_s = 3.0
[[parameter]]
path = "run.soil_contact"
values = ["bilateral", "unilateral"]
"#;
    let file = StudyFile::from_toml_str(text, std::path::Path::new("lift.toml")).unwrap();
    let rep = run_study(&Study::new(file, "lift.toml").unwrap(), &RunOptions::default()).unwrap();
    let seat = |contact: &str, mount: &str| {
        let p = rep.points.iter().find(|p| p.parameters["run.soil_contact"] == contact).unwrap();
        assert_eq!(p.status, "ok");
        p.responses[&format!("{mount}.seat_heave")]["weighted_rms"]
    };
    for mount in ["tri", "hpi"] {
        let direct = simulate(&Scenario {
            mount: Some(mount.into()),
            duration_s: 8.0,
            settle_s: 3.0,
            soil_contact: Some(SoilContact::Unilateral),
            ..Default::default()
        })
        .unwrap();
        let a_w = direct.responses["seat_heave"].weighted_rms.unwrap();
        assert!((seat("unilateral", mount) / a_w - 1.0).abs() < 1e-12, "{mount}");
        assert!((seat("unilateral", mount) / seat("bilateral", mount) - 1.0).abs() > 1e-3, "{mount}");
    }
}

/// A drum whose harmonics lie above the Nyquist frequency (120 Hz at 512 Hz
/// samples: 3 f = 360 Hz) or a window shorter than 4 periods of f/2 (0.2 s
/// at 35 Hz) has no compaction report, and the run's warnings say why.
#[test]
fn a_missing_compaction_report_is_explained() {
    let high = Scenario {
        duration_s: 6.0,
        excitation: Excitation { frequency_hz: Some(120.0), eccentric_moment_kg_m: None },
        ..Default::default()
    };
    let r = simulate(&high).unwrap();
    assert!(r.compaction.is_none());
    let w: Vec<&String> =
        r.solver.warnings.iter().filter(|w| w.starts_with("compaction: no report")).collect();
    assert_eq!(
        w,
        ["compaction: no report: the drum's harmonics reach 3 f = 360 Hz (the eccentric at 120 Hz), not below the Nyquist frequency 256 Hz of the 512 Hz samples; sample at more than 720 Hz or lower the eccentric's frequency"]
    );
    let short = Scenario { duration_s: 5.2, settle_s: 5.0, ..Default::default() };
    let r = simulate(&short).unwrap();
    assert!(r.compaction.is_none());
    let w: Vec<&String> =
        r.solver.warnings.iter().filter(|w| w.starts_with("compaction: no report")).collect();
    assert_eq!(w.len(), 1, "{:?}", r.solver.warnings);
    assert!(w[0].contains("holds 3 periods of f/2 = 17.5 Hz; the harmonic fit needs at least 4"), "{}", w[0]);
    // At 4 periods or more the report is there.
    let enough = Scenario { duration_s: 5.25, settle_s: 5.0, ..Default::default() };
    assert!(simulate(&enough).unwrap().compaction.is_some());
}

/// `max_terrain_memory_mb` (`--max-memory-mb`) bounds what a run keeps, not
/// only the terrain: the compaction meter's bound is counted, and it and the
/// terrain window's bound are the same for 1 min and 8 h (neither grows
/// with the run); a limit below the total is refused up front, the parts
/// named.
#[test]
fn the_memory_limit_counts_the_compaction_meter() {
    use ridelab_study::scenario::ScenarioError;
    let minute = Scenario::default().prepare().unwrap().memory_estimate();
    let day = Scenario { duration_s: 28_800.0, ..Default::default() }.prepare().unwrap().memory_estimate();
    // MAX_PERIOD = 8 bounded medians of about 1 MB each, and the fast part's window.
    assert!(minute.compaction_bytes > 8e6 && minute.compaction_bytes < 9e6, "{}", minute.compaction_bytes);
    assert_eq!(minute.compaction_bytes, day.compaction_bytes);
    assert_eq!(minute.terrain_bytes(), day.terrain_bytes());
    // The preset's window: blocks of M = 2^17 samples, 176 bytes per M.
    assert_eq!(day.terrain_bytes(), 176.0 * 131_072.0);
    let tight = Scenario { max_terrain_memory_mb: 25.0, ..Default::default() };
    match tight.prepare() {
        Err(e @ ScenarioError::RunMemory { .. }) => assert!(
            e.to_string().starts_with("the run needs about 31.5 MB (terrain window 23.1 MB, the drum's compaction meter 8.4 MB); the limit is max_terrain_memory_mb = 25 MB"),
            "{e}"
        ),
        other => panic!("{other:?}"),
    }
    // Without an eccentric there is no meter, and nothing of it counted.
    let still = Scenario {
        excitation: Excitation { eccentric_moment_kg_m: Some(0.0), frequency_hz: None },
        max_terrain_memory_mb: 25.0,
        ..Default::default()
    };
    assert_eq!(still.prepare().unwrap().memory_estimate().compaction_bytes, 0.0);
}
