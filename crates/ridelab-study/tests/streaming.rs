//! Online statistics equal the in-memory ones: one run feeds both a
//! `Recorder` (then `evaluate_responses` on the record) and a
//! `StreamingEvaluation`; every number must agree to 1e-12 relative (they are
//! in fact bit-identical: same samples, same accumulators, same order).
//! `evaluate_responses` feeds the record through the same accumulators, so
//! the streamed numbers are also held against an independent computation
//! from the whole record: direct sums, `ridelab_signal::welch` on the window
//! and `ridelab_comfort::evaluate_channel` on the whole record.

use ridelab_comfort::Realisation;
use ridelab_model::presets::jiao2020;
use ridelab_model::{simulate_into, Assembly, Recorder, RunConfig, RunOutput, VehicleFile};
use ridelab_study::response::{max_psd_below, response_samples, window_start, EvaluationSettings};
use ridelab_study::stream::{StreamingEvaluation, Tee};
use ridelab_study::{evaluate_responses, ResponseReport};
use std::collections::BTreeMap;

fn close(what: &str, a: f64, b: f64) {
    assert!((a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1e-300), "{what}: in memory {a}, streamed {b}");
}

/// The weighted metrics of a report, by name.
fn weighted_metrics(r: &ResponseReport) -> [(&'static str, Option<f64>); 6] {
    [
        ("weighted_rms", r.weighted_rms),
        ("vdv", r.vdv),
        ("msdv", r.msdv),
        ("mtvv", r.mtvv),
        ("mtvv_exponential", r.mtvv_exponential),
        ("crest_factor", r.crest_factor),
    ]
}

fn same(name: &str, a: &ResponseReport, b: &ResponseReport) {
    assert_eq!(a.summary.samples, b.summary.samples, "{name} samples");
    close(&format!("{name} rms"), a.summary.rms, b.summary.rms);
    close(&format!("{name} mean"), a.summary.mean, b.summary.mean);
    close(&format!("{name} peak"), a.summary.peak, b.summary.peak);
    assert_eq!(a.weighting, b.weighting);
    for ((what, x), (_, y)) in weighted_metrics(a).into_iter().zip(weighted_metrics(b)) {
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

/// Holds `streamed` against the whole-record functions on the record `out`.
fn against_whole_record(
    asm: &Assembly,
    v: &VehicleFile,
    out: &RunOutput,
    settle_s: f64,
    fs: f64,
    settings: &EvaluationSettings,
    streamed: &BTreeMap<String, ResponseReport>,
) {
    let start = window_start(&out.time_s, settle_s);
    let mut opts = settings.comfort.clone();
    opts.stats_start_s = out.time_s[start];
    // The stream's window as given: a run starts at rest, so its start-up is
    // no cut-off transient and is not skipped (ridelab_comfort::start_up_s).
    opts.skip_start_up = false;
    for r in &v.responses {
        let (name, s) = (&r.name, &streamed[&r.name]);
        let all = response_samples(asm, out, r).unwrap();
        let x = &all[start..];
        let n = x.len() as f64;
        assert_eq!(s.summary.samples, x.len(), "{name} samples");
        close(&format!("{name} rms"), (x.iter().map(|v| v * v).sum::<f64>() / n).sqrt(), s.summary.rms);
        close(&format!("{name} mean"), x.iter().sum::<f64>() / n, s.summary.mean);
        close(&format!("{name} peak"), x.iter().fold(0.0f64, |m, v| m.max(v.abs())), s.summary.peak);
        let mut welch_opts = opts.welch.clone();
        if welch_opts.segment_length > x.len() {
            welch_opts.segment_length = x.len().next_power_of_two() / 2;
        }
        let psd = ridelab_signal::welch(x, fs, &welch_opts).unwrap();
        assert_eq!(psd.density.len(), s.psd.density.len(), "{name} PSD bins");
        for (k, (a, b)) in psd.density.iter().zip(&s.psd.density).enumerate() {
            close(&format!("{name} PSD bin {k} (whole record)"), *a, *b);
        }
        let peaks = ridelab_signal::find_peaks(&psd, &opts.peaks);
        assert_eq!(peaks.len(), s.peaks.len(), "{name} peaks");
        for (p, q) in peaks.iter().zip(&s.peaks) {
            close(&format!("{name} peak frequency"), p.frequency_hz, q.frequency_hz);
        }
        assert_eq!(max_psd_below(&psd, 4.0), s.max_psd_below_4hz, "{name} max PSD below 4 Hz");
        let Some(w) = &r.weighting else {
            assert!(s.weighting.is_none() && s.weighted_rms.is_none(), "{name}");
            continue;
        };
        let ev = ridelab_comfort::evaluate_channel(all, fs, w.parse().unwrap(), &opts).unwrap();
        assert_eq!(s.weighting.as_deref(), Some(ev.weighting.to_string().as_str()), "{name}");
        let want = [ev.weighted_rms, ev.vdv, ev.msdv, ev.mtvv_linear, ev.mtvv_exponential, ev.crest_factor];
        for ((what, got), want) in weighted_metrics(s).into_iter().zip(want) {
            if what == "msdv" && s.summary.unit.starts_with("rad") {
                // MSDV (Wf) is for translation; a rotational response has none.
                assert_eq!(got, None, "{name} msdv");
                continue;
            }
            close(&format!("{name} {what} (whole record)"), want, got.unwrap());
        }
        assert_eq!(Some(ev.basic_method_sufficient), s.basic_method_sufficient, "{name}");
    }
}

fn check(duration_s: f64, settle_s: f64, realisation: Realisation) {
    let v = jiao2020::vehicle();
    let asm = Assembly::new(&v, Some("hpi"), &VehicleFile::preset_label("jiao2020")).unwrap();
    let (lo, hi) = asm.terrain_range_m(0.83, duration_s).unwrap();
    let profile =
        ridelab_terrain::Terrain::from(ridelab_terrain::generate(&v.default_terrain(), lo, hi).unwrap());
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
        warnings: summary.warnings,
    };
    let memory =
        evaluate_responses(&asm, &v.responses, &out, settle_s, cfg.sample_rate_hz, &settings).unwrap();
    let (streamed, _, _) = stream.finish().unwrap();
    assert_eq!(memory.len(), streamed.len());
    assert!(memory.values().any(|r| r.weighted_rms.is_some()));
    for (name, a) in &memory {
        same(name, a, &streamed[name]);
    }
    against_whole_record(&asm, &v, &out, settle_s, cfg.sample_rate_hz, &settings, &streamed);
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
    let profile =
        ridelab_terrain::Terrain::from(ridelab_terrain::generate(&v.default_terrain(), lo, hi).unwrap());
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
