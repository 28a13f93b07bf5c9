//! `ridelab evaluate --iso2631-5` (issue 19, item 3): a seat record with
//! repeated shocks, in g, read, converted and assessed; the daily dose and
//! Annex C's S_d, R and P re-computed here from the reported D_z with the
//! working life given on the command line; the crest-factor flag and the
//! recommendation when the option is not given.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn ridelab(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ridelab")).current_dir(dir).args(args).output().expect("spawn ridelab")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ridelab-iso2631-5-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// 60 s at 512 Hz in g: a 3 Hz tone of 0.03 g and a 2 g half-sine shock of
/// 40 ms every 4 s.
fn write_shocks(path: &Path) {
    let mut s = String::from("t [s],az [g]\n");
    for k in 0..(60 * 512) {
        let t = k as f64 / 512.0;
        let phase = t % 4.0;
        let mut a = 0.03 * (2.0 * std::f64::consts::PI * 3.0 * t).sin();
        if phase < 0.04 {
            a += 2.0 * (std::f64::consts::PI * phase / 0.04).sin();
        }
        s.push_str(&format!("{t},{a:e}\n"));
    }
    std::fs::write(path, s).unwrap();
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn evaluate_reports_iso_2631_5_with_the_working_life_given() {
    let dir = scratch("evaluate");
    write_shocks(&dir.join("shocks.csv"));
    let args = [
        "evaluate",
        "shocks.csv",
        "--channel",
        "az=seat:z",
        "--iso2631-5",
        "--exposure-hours",
        "4",
        "--start-age",
        "25",
        "--exposure-years",
        "30",
        "--days-per-year",
        "200",
        "--json",
    ];
    let o = ridelab(&dir, &args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let s = &v["iso2631_5"];
    // 15 shocks of 2 g: each gives one large response peak (and the tone small ones).
    let dz = num(&s["dz_m_per_s2"]);
    let largest = num(&s["largest_peak_m_per_s2"]);
    assert!(largest > 9.80665 && largest < 4.0 * 9.80665, "largest peak {largest}");
    assert!(dz > 1.07 * largest * 15f64.powf(1.0 / 6.0) * 0.9, "D_z {dz}");
    // Formula 4 for 4 h from a 60 s record, its window after the spine
    // filter's 1.06 s start-up (as ISO 2631-1's statistics skip the weighting's).
    let (t0, t_m) = (num(&s["stats_start_s"]), num(&s["measured_s"]));
    assert!((t0 - 1.0604).abs() < 1e-3 && (t_m - (60.0 - t0)).abs() < 0.01, "{t0} {t_m}");
    let dzd = num(&s["dzd_m_per_s2"]);
    assert!((dzd / (dz * (4.0 * 3600.0 / t_m).powf(1.0 / 6.0)) - 1.0).abs() < 1e-9);
    // Annex C re-computed: b = 25, n = 30, N = 200, S_stat 0.25 MPa.
    for (sex, m_z, slope, alpha, beta) in
        [("male", 0.029, 0.052, 1.613, 2.799), ("female", 0.025, 0.039, 0.959, 3.709)]
    {
        let sd = m_z * dzd;
        assert!((num(&s["sd_mpa"][sex]) / sd - 1.0).abs() < 1e-9, "{sex}");
        let r = (1..=30)
            .map(|i| (sd * 200f64.powf(1.0 / 6.0) / (6.75 - slope * (25.0 + i as f64) - 0.25)).powi(6))
            .sum::<f64>()
            .powf(1.0 / 6.0);
        assert!((num(&s["r_factor"][sex]) / r - 1.0).abs() < 1e-9, "{sex}");
        let p = 1.0 - (-(r / alpha).powf(beta)).exp();
        assert!((num(&s["probability"][sex]) - p).abs() < 1e-9, "{sex}");
    }
    assert_eq!(s["working_life"]["exposure_years"], 30);
    assert_eq!(s["scope"]["within"], true);
    // The shocks raise the crest factor above 9: flagged, and the basic method is not enough.
    let az = &v["channels"]["az"];
    assert!(num(&az["crest_factor"]) > 9.0);
    assert_eq!(az["crest_factor_exceeded"], true);
    assert_eq!(az["basic_method_sufficient"], false);
    let warnings: Vec<&str> = v["warnings"].as_array().unwrap().iter().map(|w| w.as_str().unwrap()).collect();
    assert!(warnings.iter().any(|w| w.contains("crest factor") && w.contains("ISO 2631-5")), "{warnings:?}");

    // Text: the two ISO 2631-5 lines; without the option, a recommendation.
    let o = ridelab(&dir, &args[..args.len() - 1]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("ISO 2631-5 (seat z, 4 h a day): D_z"), "{text}");
    assert!(text.contains("from age 25 for 30 years, 200 days a year"), "{text}");
    let o = ridelab(&dir, &["evaluate", "shocks.csv", "--channel", "az=seat:z"]);
    assert!(o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("note: add --iso2631-5"), "{err}");
    assert!(!String::from_utf8_lossy(&o.stdout).contains("ISO 2631-5 ("));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn exposure_combines_the_operations_by_formula_5() {
    let dir = scratch("day");
    write_shocks(&dir.join("shocks.csv"));
    // A calm second operation: the tone alone.
    let mut calm = String::from("t,az\n");
    for k in 0..(60 * 512) {
        let t = k as f64 / 512.0;
        calm.push_str(&format!("{t},{:e}\n", 0.4 * (2.0 * std::f64::consts::PI * 3.0 * t).sin()));
    }
    std::fs::write(dir.join("calm.csv"), calm).unwrap();
    let json = |args: &[&str]| -> Value {
        let o = ridelab(&dir, args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let dz_of = |file: &str| {
        let v = json(&["evaluate", file, "--channel", "az=seat:z", "--iso2631-5", "--json"]);
        (num(&v["iso2631_5"]["dz_m_per_s2"]), num(&v["iso2631_5"]["measured_s"]))
    };
    let (dz_s, tm_s) = dz_of("shocks.csv");
    let (dz_c, tm_c) = dz_of("calm.csv");
    let day = json(&[
        "exposure",
        "--operation",
        "rough=shocks.csv:2",
        "--operation",
        "smooth=calm.csv:5",
        "--channel",
        "az=seat:z",
        "--iso2631-5",
        "--exposure-years",
        "25",
        "--json",
    ]);
    let s = &day["iso2631_5"];
    let want = (dz_s.powi(6) * 7200.0 / tm_s + dz_c.powi(6) * 18000.0 / tm_c).powf(1.0 / 6.0);
    assert!((num(&s["dzd_m_per_s2"]) / want - 1.0).abs() < 1e-12, "{} vs {want}", s["dzd_m_per_s2"]);
    assert_eq!(s["dominant_operation"], "rough");
    assert_eq!(s["working_life"]["exposure_years"], 25);
    // The same record as one condition of 5 h, or split into 2 h and 3 h, is the same day.
    let split = json(&[
        "exposure",
        "--operation",
        "a=shocks.csv:2",
        "--operation",
        "b=shocks.csv:3",
        "--channel",
        "az=seat:z",
        "--iso2631-5",
        "--json",
    ]);
    let whole = json(&[
        "evaluate",
        "shocks.csv",
        "--channel",
        "az=seat:z",
        "--iso2631-5",
        "--exposure-hours",
        "5",
        "--json",
    ]);
    let (a, b) = (num(&split["iso2631_5"]["dzd_m_per_s2"]), num(&whole["iso2631_5"]["dzd_m_per_s2"]));
    assert!((a / b - 1.0).abs() < 1e-12, "{a} vs {b}");
    assert!(
        (num(&split["iso2631_5"]["probability"]["male"]) - num(&whole["iso2631_5"]["probability"]["male"]))
            .abs()
            < 1e-12
    );
    let _ = std::fs::remove_dir_all(&dir);
}
