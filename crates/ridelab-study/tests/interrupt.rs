//! A comparison cancelled after its first mount keeps that mount, lists the
//! other as interrupted and is marked incomplete.

use ridelab_model::presets::jiao2020;
use ridelab_model::{RunConfig, VehicleFile};
use ridelab_study::compare::{compare, run_mounts, CompareSpec};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

#[test]
fn cancel_after_the_first_mount_keeps_it_and_marks_the_rest() {
    let v = jiao2020::vehicle();
    let label = VehicleFile::preset_label("jiao2020");
    let flag = Arc::new(AtomicBool::new(false));
    let spec = CompareSpec {
        mounts: vec!["tri".into(), "hpi".into()],
        run: RunConfig { duration_s: 2.0, sample_rate_hz: 256.0, ..Default::default() },
        settle_s: 1.0,
        evaluation: Default::default(),
        keep_series: false,
        series_window_s: None,
        cancel: Some(flag.clone()),
        accuracy_check: Default::default(),
    };
    let asm = ridelab_model::Assembly::new(&v, Some("tri"), &label).unwrap();
    let (lo, hi) = asm.terrain_range_m(0.83, 2.0).unwrap();
    let profile =
        ridelab_terrain::Terrain::from(ridelab_terrain::generate(&v.default_terrain(), lo, hi).unwrap());
    // One worker: the mounts run one after the other, in order.
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let on_done = |_: &str, _: bool| flag.store(true, Ordering::SeqCst);
    // A terrain serves one thread: the pool's worker gets its own.
    let (vehicle, path, request, done, mine) = (&v, &label, &spec, &on_done, profile.clone());
    let results = pool.install(move || run_mounts(vehicle, path, Some(&mine), request, done));
    let c = compare(results, "tri", &v.responses, v.published.as_ref());
    assert!(!c.complete);
    assert_eq!(c.mounts.len() + c.interrupted.len(), 2, "{:?} {:?}", c.mounts.keys(), c.interrupted);
    assert!(c.failed.is_empty(), "{:?}", c.failed);
    assert_eq!(c.interrupted.len(), 1, "exactly one mount was cut short: {:?}", c.interrupted);
    assert!(c.mounts.values().all(|m| m.responses.values().all(|r| r.summary.samples == 257)));
}
