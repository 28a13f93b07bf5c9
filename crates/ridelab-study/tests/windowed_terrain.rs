//! The preset's runs on a generated terrain read window by window give the
//! statistics of the runs on the whole generated profile, bit for bit:
//! `simulate` (every number of the report but the wall times) and
//! `compare`'s parallel mounts. A small shaping filter (the band from
//! 0.5 cycle/m: blocks of 2048 samples, 20.48 m) makes a 40 s run at
//! 0.83 m/s cross block boundaries with both axles and the drum.

use ridelab_model::RunConfig;
use ridelab_study::compare::{run_mounts, CompareSpec};
use ridelab_study::scenario::{Prepared, Scenario, TerrainRequest};
use ridelab_study::simulate::{run, run_on};
use ridelab_terrain::{generate, Terrain};
use serde_json::Value;

fn prepared() -> Prepared {
    let s = Scenario {
        duration_s: 40.0,
        settle_s: 5.0,
        terrain: TerrainRequest { band_cycles_per_m: Some([0.5, 10.0]), ..Default::default() },
        ..Default::default()
    };
    s.prepare().unwrap()
}

/// The whole generated profile of the prepared run's terrain.
fn whole(p: &Prepared) -> Terrain {
    let (lo, hi) = p.terrain_range_m().unwrap();
    Terrain::from(generate(&p.terrain.unwrap(), lo, hi).unwrap())
}

/// A report as JSON without its wall times (not reproducible).
fn numbers(mut v: Value) -> Value {
    fn strip(v: &mut Value) {
        match v {
            Value::Object(m) => {
                m.retain(|k, _| !k.contains("wall") && k != "timing");
                m.values_mut().for_each(strip);
            }
            Value::Array(a) => a.iter_mut().for_each(strip),
            _ => {}
        }
    }
    strip(&mut v);
    v
}

#[test]
fn preset_statistics_are_identical_on_the_window_and_the_whole_profile() {
    let p = prepared();
    assert!(matches!(p.profile(0, 1.0).unwrap(), Some(Terrain::Windowed(_))), "a run reads a window");
    let windowed = run(&p, None).unwrap();
    let on_whole = run_on(&p, Some(&whole(&p)), None).unwrap();
    let (a, b) = (
        numbers(serde_json::to_value(&windowed).unwrap()),
        numbers(serde_json::to_value(&on_whole).unwrap()),
    );
    assert_eq!(a, b);
    assert!(a["responses"].as_object().is_some_and(|r| !r.is_empty()), "{a}");
}

#[test]
fn compare_mounts_are_identical_on_windows_and_the_whole_profile() {
    let p = prepared();
    let v = &p.vehicle;
    let spec = CompareSpec {
        mounts: vec!["tri".into(), "hpi".into()],
        run: RunConfig { duration_s: 40.0, ..p.scenario.run_config() },
        settle_s: 5.0,
        evaluation: Default::default(),
        keep_series: false,
        series_window_s: None,
        cancel: None,
        accuracy_check: Default::default(),
    };
    let windowed = p.profile(0, 1.0).unwrap();
    let a = run_mounts(v, &p.label, windowed.as_ref(), &spec, &|_, _| {});
    let b = run_mounts(v, &p.label, Some(&whole(&p)), &spec, &|_, _| {});
    assert_eq!(a.len(), 2);
    for ((ma, ra), (mb, rb)) in a.into_iter().zip(b) {
        assert_eq!(ma, mb);
        let (ra, rb) = (ra.unwrap(), rb.unwrap());
        assert_eq!(
            numbers(serde_json::to_value(&ra).unwrap()),
            numbers(serde_json::to_value(&rb).unwrap()),
            "{ma}"
        );
        assert_eq!(ra.solver, rb.solver, "{ma}");
    }
}

/// A calibration scales the terrain after it is made (`Terrain::scaled`):
/// a scaled window equals the scaled whole profile.
#[test]
fn a_scaled_window_equals_the_scaled_whole_profile() {
    let p = prepared();
    let (lo, hi) = p.terrain_range_m().unwrap();
    let w = p.profile(0, 1.0).unwrap().unwrap().scaled(0.731).unwrap();
    let t = whole(&p).scaled(0.731).unwrap();
    for k in 0..=((hi - lo) / 0.004) as usize {
        let x = lo + 0.004 * k as f64;
        for track in [ridelab_terrain::Track::Left, ridelab_terrain::Track::Right] {
            assert_eq!(w.elevation_and_slope(track, x), t.elevation_and_slope(track, x), "x = {x}");
        }
    }
}
