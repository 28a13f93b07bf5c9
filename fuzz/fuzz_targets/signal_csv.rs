//! The measured-signal CSV reader (`ridelab-comfort` `csv_input`) and, for
//! short signals, the ISO 2631-1 evaluation of its first channel, as
//! `ridelab evaluate` does. The first byte picks the time base, whether a
//! time column is ignored, and the weighting; the rest is the file (dialect
//! detected).
#![no_main]

use libfuzzer_sys::fuzz_target;
use ridelab_comfort::csv_input::{parse_csv, ReadOptions, TimeBase};
use ridelab_comfort::{evaluate_channel, EvaluationOptions, Realisation, Weighting};
use std::path::Path;

/// Longest signal evaluated (the evaluation is O(n log n) but the fuzzer
/// should spend its time in the reader).
const MAX_SAMPLES: usize = 4096;

fuzz_target!(|data: &[u8]| {
    let Some((&sel, rest)) = data.split_first() else { return };
    let Ok(text) = std::str::from_utf8(rest) else { return };
    let time = match sel % 4 {
        0 => TimeBase::Auto,
        1 => TimeBase::Column("t".into()),
        2 => TimeBase::SampleRate(100.0),
        _ => TimeBase::SampleRate(1000.0),
    };
    let opts = ReadOptions { time, ignore_time_column: sel & 0x20 != 0, ..Default::default() };
    let Ok(s) = parse_csv(text, Path::new("fuzz.csv"), &opts) else { return };
    assert!(s.sample_rate_hz.is_finite() && s.sample_rate_hz > 0.0, "rate {}", s.sample_rate_hz);
    assert_eq!(s.names.len(), s.channels.len());
    let x = &s.channels[0];
    if x.len() > MAX_SAMPLES {
        return;
    }
    let weighting = [Weighting::Wk, Weighting::Wd, Weighting::We, Weighting::Wf][(sel as usize / 4) % 4];
    let realisation = if sel & 0x10 == 0 { Realisation::Exact } else { Realisation::Iir };
    let opts = EvaluationOptions { realisation, ..Default::default() };
    let _ = evaluate_channel(x, s.sample_rate_hz, weighting, &opts);
});
