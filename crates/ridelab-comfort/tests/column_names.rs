//! Columns named by the user (`--channel NAME=...`, `--unit NAME=...`,
//! `--time-column NAME`): a header with its unit (`az [m/s^2]`) is named
//! with or without the unit, and an unknown or ambiguous name is an error
//! naming the file, the name and the columns; never a panic.

use ridelab_comfort::csv_input::{parse_csv, read_csv, CsvError, ReadOptions, TimeBase};
use ridelab_comfort::measurement::{evaluate_file, ChannelMap};
use ridelab_comfort::total_value::ChannelPlace;
use ridelab_comfort::{EvaluationOptions, Weighting};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn write(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ridelab-comfort-names-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// A 1 s record at 256 Hz: time, `az [m/s^2]` (a 4 Hz sine of 1 m/s^2
/// amplitude) and `ax [g]` (0.1 g of the same).
fn units_file() -> String {
    let mut t = String::from("t [s],az [m/s^2],ax [g]\n");
    for k in 0..256 {
        let s = (2.0 * std::f64::consts::PI * 4.0 * k as f64 / 256.0).sin();
        t.push_str(&format!("{},{},{}\n", k as f64 / 256.0, s, 0.1 * s));
    }
    t
}

fn seat_z(name: &str) -> ChannelMap {
    ChannelMap {
        name: name.into(),
        place: "seat:z".parse::<ChannelPlace>().unwrap(),
        weighting: Weighting::Wk,
    }
}

/// The case: `--channel "az [m/s^2]=seat:z"` panicked in
/// `evaluate_file` (the reader found the column by its header text, the
/// lookup afterwards only by its bare name). Named either way, the channel
/// evaluates to the same numbers.
#[test]
fn a_channel_named_with_its_unit_evaluates_like_its_bare_name() {
    let p = write("units.csv", &units_file());
    let read = ReadOptions::default();
    let opts = EvaluationOptions::default();
    let bare = evaluate_file(&p, &read, &[seat_z("az")], &opts).unwrap();
    for name in ["az [m/s^2]", "az[m/s^2]", "az (m/s^2)", " az [m/s^2] "] {
        let m = evaluate_file(&p, &read, &[seat_z(name)], &opts).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(m.channels[0].2.weighted_rms, bare.channels[0].2.weighted_rms, "{name}");
        assert_eq!(m.seat_z().unwrap().1, bare.seat_z().unwrap().1, "{name}");
    }
}

/// `--unit` and `--time-column` resolve names the same way as `--channel`.
#[test]
fn unit_and_time_column_names_resolve_like_channels() {
    let p = write("units2.csv", &units_file());
    let plain =
        read_csv(&p, &ReadOptions { channels: Some(vec!["ax".into()]), ..Default::default() }).unwrap();
    // `ax [g]` read as if in m/s^2: the override applies to the column named by its header text.
    let units = BTreeMap::from([("ax [g]".to_string(), "m/s^2".to_string())]);
    let opts = ReadOptions { channels: Some(vec!["ax [g]".into()]), units, ..Default::default() };
    let s = read_csv(&p, &opts).unwrap();
    let (a, b) = (plain.channel("ax").unwrap(), s.channel("ax [g]").unwrap());
    assert!((a[64] / b[64] - 9.80665).abs() < 1e-12, "{} {}", a[64], b[64]);
    for time in ["t", "t [s]"] {
        let opts = ReadOptions { time: TimeBase::Column(time.into()), ..Default::default() };
        assert_eq!(read_csv(&p, &opts).unwrap().sample_rate_hz, 256.0, "{time}");
    }
}

/// A name that fits no column, or several, is an error naming the file,
/// the name and the header's columns.
#[test]
fn unknown_and_ambiguous_names_are_errors_naming_file_name_and_columns() {
    let text = "t,az [g],az [m/s^2],ay,ay\n0,1,2,3,4\n0.5,1,2,3,4\n1,1,2,3,4\n";
    let read = |names: &[&str]| {
        let opts = ReadOptions {
            channels: Some(names.iter().map(|n| n.to_string()).collect()),
            ..Default::default()
        };
        parse_csv(text, Path::new("two.csv"), &opts)
    };
    let e = read(&["az"]).unwrap_err();
    assert!(matches!(e, CsvError::AmbiguousChannel { .. }), "{e:?}");
    assert_eq!(
        e.to_string(),
        "option --channel: column `az` is ambiguous in two.csv: it matches columns 2 `az [g]` and 3 `az [m/s^2]`; give the whole header text (columns: t, az [g], az [m/s^2], ay, ay)"
    );
    let e = read(&["ay"]).unwrap_err().to_string();
    assert_eq!(
        e,
        "option --channel: column `ay` is ambiguous in two.csv: it matches columns 4 `ay` and 5 `ay`; the header repeats this name: rename one of the columns in the file (columns: t, az [g], az [m/s^2], ay, ay)"
    );
    let e = read(&["az [mm/s^2]"]).unwrap_err().to_string();
    assert_eq!(
        e,
        "option --channel: column `az [mm/s^2]` is not in two.csv (columns: az [g], az [m/s^2], ay, ay)"
    );
    // Named whole, each of the two `az` columns is read with its own unit.
    let s = read(&["az [g]", "az [m/s^2]"]).unwrap();
    assert_eq!(s.channel("az [g]").unwrap()[0], 9.80665);
    assert_eq!(s.channel("az [m/s^2]").unwrap()[0], 2.0);
    assert_eq!(s.channel("az"), None, "ambiguous among the channels read");
    let e = s.require("az").unwrap_err().to_string();
    assert!(e.starts_with("option --channel: column `az` is not in two.csv"), "{e}");
}

/// A small seeded generator (SplitMix64), so the property test needs no dependency.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn pick<'a>(&mut self, xs: &[&'a str]) -> &'a str {
        xs[self.below(xs.len())]
    }
}

/// The column the rules pick, computed apart from the reader: the header
/// text if exactly one column has it, else the name without its unit if
/// exactly one has it; None when the first rule that matches any column
/// matches several; cells without a name never match. (Names are drawn from header texts and bare names, so
/// the third rule, a name with a differently written unit, is not needed.)
fn oracle(name: &str, headers: &[String], bare: &[String]) -> Result<Option<usize>, ()> {
    for list in [headers, bare] {
        let hits: Vec<usize> =
            (0..list.len()).filter(|&i| !headers[i].is_empty() && list[i] == name.trim()).collect();
        match hits.len() {
            0 => continue,
            1 => return Ok(Some(hits[0])),
            _ => return Err(()),
        }
    }
    Ok(None)
}

/// 2000 generated headers (names with and without units in brackets or
/// parentheses, repeated names, empty cells, spaces) and mappings (a
/// header text, a bare name, an unknown name, with `--unit` overrides):
/// the reader never panics, and every channel it reads is the column the
/// rules pick (each column's samples are its own index).
#[test]
fn generated_headers_and_mappings_resolve_as_the_rules_say() {
    let names = ["az", "ax", "Z", "acc z", "t", "time", "a=b", "az_m_per_s2", ""];
    let units = ["", " [m/s^2]", " (g)", "[g]", " [mm/s^2]", " [furlong]", " (s)", " [m/s²]"];
    let mut rng = Rng(20260531);
    let (mut ok, mut refused) = (0, 0);
    for case in 0..2000 {
        let width = 1 + rng.below(5);
        let mut headers: Vec<String> = vec!["t [s]".into()];
        for _ in 0..width {
            headers.push(format!("{}{}", rng.pick(&names), rng.pick(&units)).trim().to_string());
        }
        let bare: Vec<String> = headers.iter().map(|h| ridelab_comfort::csv_input::split_unit(h).0).collect();
        let mut text = headers.join(",") + "\n";
        for k in 0..4 {
            let row: Vec<String> = (0..headers.len())
                .map(|c| if c == 0 { format!("{}", k as f64 * 0.01) } else { c.to_string() })
                .collect();
            text += &(row.join(",") + "\n");
        }
        let n_asked = 1 + rng.below(3);
        let mut asked = Vec::new();
        for _ in 0..n_asked {
            let c = 1 + rng.below(width);
            asked.push(match rng.below(4) {
                0 => headers[c].clone(),
                1 => bare[c].clone(),
                2 => format!("zz{}", rng.below(9)),
                _ => format!("  {}  ", headers[c]),
            });
        }
        let mut unit_opts = BTreeMap::new();
        if rng.below(3) == 0 {
            unit_opts.insert(asked[0].clone(), "m/s^2".to_string());
        }
        let opts = ReadOptions { channels: Some(asked.clone()), units: unit_opts, ..Default::default() };
        let got = std::panic::catch_unwind(|| parse_csv(&text, Path::new("gen.csv"), &opts));
        let got = got.unwrap_or_else(|_| panic!("case {case}: panicked on {text:?} with {asked:?}"));
        match got {
            Ok(s) => {
                ok += 1;
                for name in &asked {
                    let want = oracle(name, &headers, &bare);
                    let samples =
                        s.channel(name).unwrap_or_else(|| panic!("case {case}: `{name}` read but not found"));
                    let Ok(Some(c)) = want else {
                        panic!("case {case}: `{name}` read, the rules say {want:?}")
                    };
                    // The column's cells are its index, converted by its unit.
                    let is_c = |v: f64| [1.0, 9.80665, 1e-3].iter().any(|f| v == c as f64 * f);
                    assert!(
                        samples.iter().all(|&v| is_c(v)),
                        "case {case}: `{name}` read {samples:?}, not column {c}"
                    );
                }
            }
            Err(e) => {
                refused += 1;
                let msg = e.to_string();
                assert!(msg.contains("gen.csv") || msg.starts_with("option"), "case {case}: {msg}");
                if let CsvError::NoSuchChannel { column, .. } | CsvError::AmbiguousChannel { column, .. } = &e
                {
                    assert!(asked.contains(column) || opts.units.contains_key(column), "case {case}: {msg}");
                    let want = oracle(column, &headers, &bare);
                    let ambiguous = matches!(e, CsvError::AmbiguousChannel { .. });
                    assert_eq!(want.is_err(), ambiguous, "case {case}: {msg}");
                }
            }
        }
    }
    assert!(ok > 200 && refused > 200, "ok {ok}, refused {refused}: the generator covers both");
}
