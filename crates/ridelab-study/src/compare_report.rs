//! Figures and the HTML report of a comparison (the paper's Figs. 5-7 and
//! Tables 4-5, ours beside the paper's).

use crate::compare::Comparison;
use crate::paper;
use ridelab_report::{
    write_figure, write_html, BarChart, BarGroup, Figure, FigureKind, HtmlReport, LinePlot, PlotGrid,
    ReportError, Scale, Section, Series, Table, WrittenFigure,
};
use std::path::Path;

/// Labels of the three paper responses: (name, title, PSD unit, acceleration unit).
const RESPONSES: [(&str, &str, &str, &str); 3] = [
    ("seat_heave", "Seat heave acceleration", "(m/s²)²/Hz", "m/s²"),
    ("cab_pitch", "Cab pitch acceleration", "(rad/s²)²/Hz", "rad/s²"),
    ("cab_roll", "Cab roll acceleration", "(rad/s²)²/Hz", "rad/s²"),
];

fn fmt(x: Option<f64>, digits: usize) -> String {
    match x {
        // `+ 0.0` turns -0.0 into 0.0 so that a zero change prints without a sign.
        Some(v) if v.is_finite() => format!("{:.digits$}", v + 0.0),
        _ => "-".into(),
    }
}

/// The Table 5 comparison rows: mount, then for each response ours, paper, gap %.
pub fn weighted_rms_table(c: &Comparison) -> Table {
    let mut header = vec!["mount".to_string()];
    for (_, title, _, unit) in RESPONSES {
        let short = title.trim_end_matches(" acceleration");
        header.push(format!("{short} a_w ours ({unit})"));
        header.push("paper".into());
        header.push("gap %".into());
    }
    let mut rows = Vec::new();
    for m in &c.order {
        let mut row = vec![m.clone()];
        let run = c.mounts.get(m);
        for (name, ..) in RESPONSES {
            let ours = run.and_then(|r| r.responses.get(name)).and_then(|r| r.weighted_rms);
            let p = paper::weighted_rms(m, name);
            row.push(fmt(ours, 4));
            row.push(fmt(p, 2));
            row.push(fmt(ours.zip(p).map(|(o, p)| 100.0 * (o - p) / p), 1));
        }
        rows.push(row);
    }
    Table {
        caption: "Weighted r.m.s. (ISO 2631-1: Wk seat heave, We pitch and roll) over the statistics window, ours against the paper's Table 5".into(),
        header,
        rows,
    }
}

/// Unweighted r.m.s., max PSD below 4 Hz and reductions against the baseline.
pub fn details_table(c: &Comparison) -> Table {
    let mut header = vec!["mount".to_string()];
    for (_, title, psd_unit, unit) in RESPONSES {
        let short = title.trim_end_matches(" acceleration");
        header.push(format!("{short} rms ({unit})"));
        header.push(format!("max PSD <4 Hz ({psd_unit})"));
        header.push(format!("a_w vs {} %", c.baseline));
        header.push(format!("PSD vs {} %", c.baseline));
    }
    let mut rows = Vec::new();
    for m in &c.order {
        let mut row = vec![m.clone()];
        for (name, ..) in RESPONSES {
            let r = c.mounts.get(m).and_then(|r| r.responses.get(name));
            let red = c.reductions_vs_tri.get(m).and_then(|x| x.get(name));
            row.push(fmt(r.map(|r| r.summary.rms), 4));
            row.push(fmt(r.and_then(|r| r.max_psd_below_4hz).map(|x| x[1]), 4));
            row.push(fmt(red.and_then(|x| x.weighted_rms_percent).map(|x| -x), 1));
            row.push(fmt(red.and_then(|x| x.max_psd_below_4hz_percent).map(|x| -x), 1));
        }
        rows.push(row);
    }
    Table {
        caption: format!(
            "Unweighted r.m.s., the largest PSD value below 4 Hz, and changes against {} (negative: lower)",
            c.baseline
        ),
        header,
        rows,
    }
}

/// HPI against TRI: our reductions beside the paper's (sections 5.2-5.3).
pub fn hpi_table(c: &Comparison) -> Table {
    let mut rows = Vec::new();
    for (name, title, ..) in RESPONSES {
        let psd = c.gap.hpi_max_psd_below_4hz_reduction_percent.get(name);
        let rms = c.gap.hpi_weighted_rms_reduction_percent.get(name);
        rows.push(vec![
            title.to_string(),
            fmt(psd.map(|g| g.ours), 1),
            fmt(psd.map(|g| g.paper), 1),
            fmt(rms.map(|g| g.ours), 1),
            fmt(rms.map(|g| g.paper), 1),
        ]);
    }
    Table {
        caption: "HPI against TRI, percent lower: ours and the paper's".into(),
        header: ["response", "max PSD <4 Hz ours", "paper", "weighted r.m.s. ours", "paper"]
            .map(String::from)
            .to_vec(),
        rows,
    }
}

/// Resonance frequencies, ours (PSD peaks of the three responses) and the paper's Table 4.
pub fn resonance_table(c: &Comparison) -> Table {
    let list = |v: &[f64]| v.iter().map(|f| format!("{f:.2}")).collect::<Vec<_>>().join(", ");
    let rows = c
        .order
        .iter()
        .map(|m| {
            vec![
                m.clone(),
                c.resonances_hz.get(m).map(|v| list(v)).unwrap_or_else(|| "-".into()),
                c.paper.resonances_hz.get(m).map(|v| list(v)).unwrap_or_else(|| "-".into()),
            ]
        })
        .collect();
    Table {
        caption: "Resonance frequencies (Hz): prominent PSD peaks of the three responses, ours and the paper's Table 4".into(),
        header: ["mount", "ours", "paper"].map(String::from).to_vec(),
        rows,
    }
}

/// Writes the figures into `dir`; returns them for the report.
pub fn write_figures(
    c: &Comparison,
    dir: &Path,
    history_window_s: (f64, f64),
) -> Result<Vec<WrittenFigure>, ReportError> {
    let mut figs = Vec::new();
    // Fig. 5: PSD overlays.
    let psd_panels = RESPONSES
        .iter()
        .map(|(name, title, unit, _)| LinePlot {
            title: format!("{title} PSD"),
            x_label: "Frequency (Hz)".into(),
            y_label: format!("PSD ({unit})"),
            x_scale: Scale::Log10,
            y_scale: Scale::Log10,
            x_range: Some((0.3, 60.0)),
            series: c
                .order
                .iter()
                .filter_map(|m| {
                    let r = c.mounts.get(m)?.responses.get(*name)?;
                    Some(Series::new(m.clone(), r.psd.frequency_hz.clone(), r.psd.density.clone()))
                })
                .collect(),
        })
        .collect();
    figs.push(write_figure(
        &Figure {
            file_stem: "psd".into(),
            kind: FigureKind::Grid(PlotGrid::column(
                "Acceleration PSDs per mount (cf. paper Fig. 5)",
                psd_panels,
            )),
        },
        dir,
    )?);
    // Fig. 6: time histories over a window.
    let (t0, t1) = history_window_s;
    let hist_panels = RESPONSES
        .iter()
        .map(|(name, title, _, unit)| LinePlot {
            title: title.to_string(),
            x_label: "Time (s)".into(),
            y_label: format!("Acceleration ({unit})"),
            x_scale: Scale::Linear,
            y_scale: Scale::Linear,
            x_range: Some((t0, t1)),
            series: c
                .order
                .iter()
                .filter_map(|m| {
                    let run = c.mounts.get(m)?;
                    let y = run.series.get(*name)?;
                    let (t, y): (Vec<f64>, Vec<f64>) = run
                        .time_s
                        .iter()
                        .zip(y)
                        .filter(|(t, _)| **t >= t0 && **t <= t1)
                        .map(|(t, y)| (*t, *y))
                        .unzip();
                    Some(Series::new(m.clone(), t, y))
                })
                .collect(),
        })
        .collect();
    figs.push(write_figure(
        &Figure {
            file_stem: "time_history".into(),
            kind: FigureKind::Grid(PlotGrid::column(
                format!("Acceleration time histories, {t0}-{t1} s (cf. paper Fig. 6)"),
                hist_panels,
            )),
        },
        dir,
    )?);
    // Fig. 7: weighted r.m.s. bars, ours beside the paper's.
    for (name, title, _, unit) in RESPONSES {
        let ours = c
            .order
            .iter()
            .map(|m| c.mounts.get(m).and_then(|r| r.responses.get(name)).and_then(|r| r.weighted_rms))
            .collect();
        let mut groups = vec![BarGroup { label: "ridelab".into(), values: ours }];
        let p: Vec<Option<f64>> = c.order.iter().map(|m| paper::weighted_rms(m, name)).collect();
        if p.iter().any(|v| v.is_some()) {
            groups.push(BarGroup { label: "paper (Table 5)".into(), values: p });
        }
        figs.push(write_figure(
            &Figure {
                file_stem: format!("rms_{name}"),
                kind: FigureKind::Bar(BarChart {
                    title: format!("{title}: weighted r.m.s. (cf. paper Fig. 7)"),
                    y_label: format!("a_w ({unit})"),
                    categories: c.order.clone(),
                    groups,
                }),
            },
            dir,
        )?);
    }
    Ok(figs)
}

/// What the HTML report states about the run besides the comparison.
#[derive(Debug, Clone, Default)]
pub struct ReportContext {
    /// Run parameters (name, value).
    pub parameters: Vec<(String, String)>,
    /// Provenance (name, value).
    pub provenance: Vec<(String, String)>,
    /// Extra paragraphs (e.g. calibration, seeds).
    pub notes: Vec<String>,
    /// ridelab version.
    pub version: String,
}

/// Writes `dir/report.html` with the tables and the (already written) figures.
pub fn write_report(
    c: &Comparison,
    figures: Vec<WrittenFigure>,
    ctx: &ReportContext,
    dir: &Path,
) -> Result<(), ReportError> {
    let incomplete = (!c.complete).then(|| {
        let failed: Vec<String> = c.failed.iter().map(|(m, e)| format!("{m}: {e}")).collect();
        let mut text = format!(
            "Incomplete: {} of {} mounts failed. {}",
            c.failed.len(),
            c.order.len(),
            failed.join("; ")
        );
        if !c.interrupted.is_empty() {
            text.push_str(&format!(
                " Interrupted (Ctrl-C) before they finished: {}.",
                c.interrupted.join(", ")
            ));
        }
        text
    });
    let (tables_figs, rest): (Vec<_>, Vec<_>) = figures.into_iter().partition(|f| f.file_stem == "psd");
    let report = HtmlReport {
        title: "ridelab compare: cab isolation mounts".into(),
        subtitle: "Ride comfort of the cab mounts on the same machine and ground, ours beside Jiao, Nguyen, Le (2020)".into(),
        incomplete,
        parameters: ctx.parameters.clone(),
        provenance: ctx.provenance.clone(),
        sections: vec![
            Section {
                heading: "Weighted r.m.s. (Table 5, Fig. 7)".into(),
                paragraphs: ctx.notes.clone(),
                tables: vec![weighted_rms_table(c), hpi_table(c)],
                figures: rest.iter().filter(|f| f.file_stem.starts_with("rms_")).cloned().collect(),
            },
            Section {
                heading: "Spectra and resonances (Table 4, Fig. 5)".into(),
                paragraphs: vec!["PSD: Welch, Hann window, 50 % overlap, one-sided, over the statistics window.".into()],
                tables: vec![resonance_table(c), details_table(c)],
                figures: tables_figs,
            },
            Section {
                heading: "Time histories (Fig. 6)".into(),
                figures: rest.into_iter().filter(|f| f.file_stem == "time_history").collect(),
                ..Default::default()
            },
        ],
        version: ctx.version.clone(),
    };
    write_html(&report, &dir.join("report.html"))
}
