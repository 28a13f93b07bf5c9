//! Online statistics equal the in-memory ones: one run feeds both a
//! `Recorder` (then `evaluate_responses` on the whole arrays) and a
//! `StreamingEvaluation`; every number must agree to 1e-12 relative (they are
//! in fact bit-identical: same samples, same accumulators, same order).

use ridelab_comfort::Realisation;
use ridelab_model::presets::jiao2020;
use ridelab_model::{simulate_into, Assembly, Recorder, RunConfig, RunOutput, VehicleFile};
use ridelab_study::response::EvaluationSettings;
use ridelab_study::stream::{StreamingEvaluation, Tee};
use ridelab_study::{evaluate_responses, ResponseReport};

fn close(what: &str, a: f64, b: f64) {
    assert!((a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1e-300), "{what}: in memory {a}, streamed {b}");
}

fn same(name: &str, a: &ResponseReport, b: &ResponseReport) {
    assert_eq!(a.summary.samples, b.summary.samples, "{name} samples");
    close(&format!("{name} rms"), a.summary.rms, b.summary.rms);
    close(&format!("{name} mean"), a.summary.mean, b.summary.mean);
    close(&format!("{name} peak"), a.summary.peak, b.summary.peak);
    assert_eq!(a.weighting, b.weighting);
    for (what, x, y) in [
        ("weighted_rms", a.weighted_rms, b.weighted_rms),
        ("vdv", a.vdv, b.vdv),
        ("msdv", a.msdv, b.msdv),
        ("mtvv", a.mtvv, b.mtvv),
        ("mtvv_exponential", a.mtvv_exponential, b.mtvv_exponential),
        ("crest_factor", a.crest_factor, b.crest_factor),
    ] {
        assert_eq!(x.is_some(), y.is_some(), "{name} {what}");
        if let (Some(x), Some(y)) = (x, y) {
            close(&format!("{name} {what}"), x, y);
        }
    }
    assert_eq!(a.basic_method_sufficient, b.basic_method_sufficient);
    assert_eq!(a.psd.frequency_hz.len(), b.psd.frequency_hz.len(), "{name} PSD bins");
    for (k, (x, y)) in a.psd.density.iter().zip(&b.psd.density).enumerate() {
        close(&format!("{name} PSD bin {k}"), *x, *y);
    }
    assert_eq!(a.peaks.len(), b.peaks.len(), "{name} peaks");
    for (p, q) in a.peaks.iter().zip(&b.peaks) {
        close(&format!("{name} peak frequency"), p.frequency_hz, q.frequency_hz);
    }
    assert_eq!(a.max_psd_below_4hz, b.max_psd_below_4hz, "{name} max PSD below 4 Hz");
}

fn check(duration_s: f64, settle_s: f64, realisation: Realisation) {
    let v = jiao2020::vehicle();
    let asm = Assembly::new(&v, Some("hpi"), &VehicleFile::preset_label("jiao2020")).unwrap();
    let (lo, hi) = asm.terrain_range_m(0.83, duration_s).unwrap();
    let profile = ridelab_terrain::generate(&v.default_terrain(), lo, hi).unwrap();
    let cfg = RunConfig { duration_s, ..Default::default() };
    let mut settings = EvaluationSettings::default();
    settings.comfort.realisation = realisation;
    let dofs: Vec<usize> = v.responses.iter().filter_map(|r| asm.dof_index(&r.dof)).collect();
    let mut rec = Recorder::new(asm.n_dof(), &dofs, 0);
    let mut stream = StreamingEvaluation::new(&asm, &v.responses, &cfg, settle_s, &settings, None).unwrap();
    let summary = simulate_into(&asm, Some(&profile), &cfg, &mut Tee(&mut rec, &mut stream)).unwrap();
    let out = RunOutput {
        equilibrium: summary.equilibrium,
        time_s: rec.time_s,
        series: rec.series,
        stats: summary.stats,
        final_state: summary.final_state,
    };
    let memory =
        evaluate_responses(&asm, &v.responses, &out, settle_s, cfg.sample_rate_hz, &settings).unwrap();
    let (streamed, _, _) = stream.finish().unwrap();
    assert_eq!(memory.len(), streamed.len());
    assert!(memory.values().any(|r| r.weighted_rms.is_some()));
    for (name, a) in &memory {
        same(name, a, &streamed[name]);
    }
}

#[test]
fn streamed_statistics_equal_in_memory_exact_weighting() {
    // 11 s window: two full Welch segments of 4096 and two weighting blocks.
    check(14.0, 3.0, Realisation::Exact);
}

#[test]
fn streamed_statistics_equal_in_memory_iir_and_short_window() {
    // A window shorter than one segment: the segment is shortened alike.
    check(7.0, 1.5, Realisation::Iir);
}

#[test]
fn kept_window_holds_only_its_samples() {
    let v = jiao2020::vehicle();
    let asm = Assembly::new(&v, Some("tri"), &VehicleFile::preset_label("jiao2020")).unwrap();
    let (lo, hi) = asm.terrain_range_m(0.83, 3.0).unwrap();
    let profile = ridelab_terrain::generate(&v.default_terrain(), lo, hi).unwrap();
    let cfg = RunConfig { duration_s: 3.0, ..Default::default() };
    let mut stream =
        StreamingEvaluation::new(&asm, &v.responses, &cfg, 1.0, &Default::default(), Some((1.0, 2.0)))
            .unwrap();
    simulate_into(&asm, Some(&profile), &cfg, &mut stream).unwrap();
    let (_, t, series) = stream.finish().unwrap();
    assert_eq!(t.len(), 513, "samples 1.0 ..= 2.0 s at 512 Hz");
    assert!(t.iter().all(|&x| (1.0..=2.0).contains(&x)));
    assert!(series.values().all(|s| s.len() == t.len()));
}
