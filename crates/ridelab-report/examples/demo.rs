//! Builds a synthetic report with PSD-like curves, time histories and r.m.s.
//! bar charts for the five mounts `tri, pi, hi, ahi, hpi`.
//!
//! Usage: `cargo run -p ridelab-report --example demo -- OUTDIR`
//! (writes OUTDIR/*.svg, OUTDIR/*.png and OUTDIR/report.html).

use std::path::PathBuf;

use ridelab_report::{
    write_figure, write_html, BarChart, BarGroup, Figure, FigureKind, HtmlReport, LinePlot, PlotGrid, Scale,
    Section, Series, Table,
};

const MOUNTS: [&str; 5] = ["tri", "pi", "hi", "ahi", "hpi"];

/// Magnitude squared of a base-excited single-degree-of-freedom transmissibility.
fn transmissibility2(f: f64, fn_: f64, zeta: f64) -> f64 {
    let r = f / fn_;
    let num = 1.0 + (2.0 * zeta * r).powi(2);
    num / ((1.0 - r * r).powi(2) + (2.0 * zeta * r).powi(2))
}

/// A PSD-like curve: a road spectrum decaying with frequency, shaped by a cab
/// mode and a seat mode. Zero at 0 Hz (skipped on the log axis).
fn psd(freqs: &[f64], scale: f64, cab_hz: f64, zeta: f64) -> Vec<f64> {
    freqs
        .iter()
        .map(|&f| {
            if f == 0.0 {
                return 0.0;
            }
            let road = 1.0 / (1.0 + (f / 0.8).powi(2));
            scale
                * road
                * transmissibility2(f, cab_hz, zeta)
                * transmissibility2(f, 4.5, 0.25)
                * (f * f).min(40.0)
        })
        .collect()
}

/// A deterministic pseudo-random sequence in [-1, 1] (no RNG dependency).
fn noise(n: usize, seed: u64) -> Vec<f64> {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    (0..n)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        })
        .collect()
}

/// A vibration-like time history: a few modes plus filtered noise.
fn history(t: &[f64], amp: f64, f1: f64, seed: u64) -> Vec<f64> {
    let w = noise(t.len(), seed);
    let mut lp = 0.0;
    t.iter()
        .zip(w)
        .map(|(&t, w)| {
            lp = 0.97 * lp + 0.03 * w * 6.0;
            amp * ((2.0 * std::f64::consts::PI * f1 * t).sin() * 0.6
                + (2.0 * std::f64::consts::PI * 2.7 * f1 * t + 0.4).sin() * 0.3
                + lp)
        })
        .collect()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = PathBuf::from(std::env::args().nth(1).ok_or("usage: demo OUTDIR")?);
    std::fs::create_dir_all(&out)?;

    // 60 s record, 512 Hz: Welch PSD with 0.125 Hz bins up to 256 Hz.
    let freqs: Vec<f64> = (0..=2048).map(|k| k as f64 * 0.125).collect();
    let cab_hz = [2.4, 2.1, 1.9, 1.7, 1.5];
    let zeta = [0.08, 0.12, 0.15, 0.2, 0.25];
    let responses = [
        ("Seat heave acceleration", "PSD ((m/s²)²/Hz)", 0.05),
        ("Cab pitch acceleration", "PSD ((rad/s²)²/Hz)", 0.02),
        ("Cab roll acceleration", "PSD ((rad/s²)²/Hz)", 0.03),
    ];
    let psd_panels: Vec<LinePlot> = responses
        .iter()
        .map(|(name, unit, scale)| LinePlot {
            title: format!("{name} PSD"),
            x_label: "Frequency (Hz)".into(),
            y_label: (*unit).into(),
            x_scale: Scale::Log10,
            y_scale: Scale::Log10,
            x_range: Some((0.1, 50.0)),
            series: MOUNTS
                .iter()
                .enumerate()
                .map(|(i, m)| Series::new(*m, freqs.clone(), psd(&freqs, *scale, cab_hz[i], zeta[i])))
                .collect(),
        })
        .collect();
    let fig5 = Figure {
        file_stem: "fig5_psd".into(),
        kind: FigureKind::Grid(PlotGrid::column(
            "PSD of the responses per mount (cf. paper Fig. 5)",
            psd_panels,
        )),
    };

    // Single PSD plot on linear frequency axis below 10 Hz.
    let fig5a = Figure {
        file_stem: "fig5a_seat_psd_linear".into(),
        kind: FigureKind::Line(LinePlot {
            title: "Seat heave PSD below 10 Hz".into(),
            x_label: "Frequency (Hz)".into(),
            y_label: "PSD ((m/s²)²/Hz)".into(),
            x_scale: Scale::Linear,
            y_scale: Scale::Linear,
            x_range: Some((0.0, 10.0)),
            series: MOUNTS
                .iter()
                .enumerate()
                .map(|(i, m)| Series::new(*m, freqs.clone(), psd(&freqs, 0.05, cab_hz[i], zeta[i])))
                .collect(),
        }),
    };

    // Time histories: 60 s at 512 Hz = 30 720 points per series.
    let t: Vec<f64> = (0..60 * 512).map(|k| k as f64 / 512.0).collect();
    let hist_panels: Vec<LinePlot> = [
        ("Seat heave acceleration", "Acceleration (m/s²)", 0.8),
        ("Cab pitch acceleration", "Angular acceleration (rad/s²)", 0.3),
        ("Cab roll acceleration", "Angular acceleration (rad/s²)", 0.4),
    ]
    .iter()
    .enumerate()
    .map(|(r, (name, unit, amp))| {
        let mut tri = history(&t, *amp, 2.4, 11 + r as u64);
        if r == 2 {
            tri[1000] = f64::NAN; // a gap must not break the figure
        }
        LinePlot {
            title: (*name).into(),
            x_label: "Time (s)".into(),
            y_label: (*unit).into(),
            x_scale: Scale::Linear,
            y_scale: Scale::Linear,
            x_range: None,
            series: vec![
                Series::new("tri", t.clone(), tri),
                Series::new("hpi", t.clone(), history(&t, amp * 0.55, 1.5, 101 + r as u64)),
            ],
        }
    })
    .collect();
    let fig6 = Figure {
        file_stem: "fig6_time".into(),
        kind: FigureKind::Grid(PlotGrid::column(
            "Acceleration time histories (cf. paper Fig. 6)",
            hist_panels,
        )),
    };

    // r.m.s. bars with the paper's values beside ours (one missing).
    let ours = [0.652, 0.571, 0.498, 0.433, 0.389];
    let paper = [Some(0.65), Some(0.56), Some(0.51), None, Some(0.37)];
    let fig7 = Figure {
        file_stem: "fig7_rms_seat".into(),
        kind: FigureKind::Bar(BarChart {
            lines: Vec::new(),
            title: "Weighted r.m.s. seat heave acceleration (cf. paper Fig. 7)".into(),
            y_label: "Weighted r.m.s. (m/s²)".into(),
            categories: MOUNTS.iter().map(|m| m.to_string()).collect(),
            groups: vec![
                BarGroup::new("ridelab", ours.iter().map(|v| Some(*v)).collect()),
                BarGroup::new("paper", paper.to_vec()),
            ],
        }),
    };

    let written: Vec<_> =
        [&fig5, &fig5a, &fig6, &fig7].iter().map(|f| write_figure(f, &out)).collect::<Result<_, _>>()?;
    let mut rows = Vec::new();
    for (i, m) in MOUNTS.iter().enumerate() {
        let p = paper[i].map(|p| format!("{p:.3}")).unwrap_or_else(|| "n/a".into());
        let gap = paper[i].map(|p| format!("{:+.1} %", (ours[i] - p) / p * 100.0)).unwrap_or_default();
        let red = format!("{:.1} %", (1.0 - ours[i] / ours[0]) * 100.0);
        rows.push(vec![m.to_string(), format!("{:.3}", ours[i]), p, gap, red]);
    }
    let table = Table {
        caption: "Weighted r.m.s. seat heave acceleration (cf. paper Table 5) <script>alert(1)</script>"
            .into(),
        header: vec![
            "mount".into(),
            "ridelab (m/s²)".into(),
            "paper (m/s²)".into(),
            "gap".into(),
            "reduction vs tri".into(),
        ],
        rows,
    };
    let report = HtmlReport {
        title: "ridelab compare — synthetic demo".into(),
        subtitle: "Synthetic data for checking the report layout; not a simulation result.".into(),
        incomplete: Some(
            "demo only: the numbers are made up (this banner shows how a failed run looks)".into(),
        ),
        parameters: vec![
            ("mounts".into(), MOUNTS.join(", ")),
            ("duration".into(), "60 s".into()),
            ("sample rate".into(), "512 Hz".into()),
            ("seed".into(), "42".into()),
        ],
        provenance: vec![
            ("generator".into(), "ridelab-report example `demo`".into()),
            ("paper".into(), "Jiao, Nguyen, Le (2020), values quoted for layout only".into()),
        ],
        sections: vec![
            Section {
                heading: "Comfort summary".into(),
                paragraphs: vec![
                    "Weighted r.m.s. values per mount, ours beside the paper's.".into(),
                    "Text is escaped: <b>not bold</b> & no markup.".into(),
                ],
                tables: vec![table],
                figures: vec![written[3].clone()],
            },
            Section {
                heading: "Power spectral densities".into(),
                paragraphs: vec![
                    "PSD of seat heave, cab pitch and cab roll accelerations for each mount.".into()
                ],
                tables: vec![],
                figures: vec![written[0].clone(), written[1].clone()],
            },
            Section {
                heading: "Time histories".into(),
                paragraphs: vec!["60 s at 512 Hz, decimated for drawing (min/max per pixel column).".into()],
                tables: vec![],
                figures: vec![written[2].clone()],
            },
        ],
        version: env!("CARGO_PKG_VERSION").into(),
    };
    let html = out.join("report.html");
    write_html(&report, &html)?;
    for w in &written {
        println!("{} ({} bytes SVG)", w.svg_path.display(), w.svg.len());
    }
    println!("{}", html.display());
    Ok(())
}
