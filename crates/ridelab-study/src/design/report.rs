//! A study's `report.html` (self-contained) and its figures (SVG, PNG):
//! the points' table; for a sweep, main effects (the objective's mean at
//! each value of each parameter, or in eight bins of a sampled range) and,
//! for a grid of two or more parameters, the interaction of the first two;
//! for a sensitivity study, the indices as bars with their 95 % confidence
//! as error bars (and in a table); for an optimisation or a fit, the convergence history; and the
//! best design's responses beside the baseline's (the study's run with no
//! parameter changed).

use super::spec::{Quantity, StudyKind};
use super::{Point, StudyReport};
use ridelab_report::{
    write_figure, write_html, BarChart, BarGroup, Figure, FigureKind, HtmlReport, LinePlot, ReportError,
    Scale, Section, Series, Table, WrittenFigure,
};
use std::collections::BTreeMap;
use std::path::Path;

/// Most points listed in the report's table.
pub const MAX_TABLE_ROWS: usize = 200;

/// Bins of a sampled parameter's main effect.
const BINS: usize = 8;

/// The quantity the report plots: the first objective, else the first
/// response's weighted r.m.s.
fn plotted(r: &StudyReport) -> Option<Quantity> {
    if let Some(o) = r.study.objective.first() {
        return Some(o.quantity.clone());
    }
    let first = r.points.iter().find(|p| p.ok())?;
    let (name, _) = first.responses.iter().find(|(_, m)| m.contains_key("weighted_rms"))?;
    Some(Quantity { response: Some(name.clone()), element: None, metric: "weighted_rms".into() })
}

fn num(v: &serde_json::Value) -> Option<f64> {
    v.as_f64()
}

/// A line figure of the series that have points (None: none has; a shard
/// or an interrupted study may lack whole groups).
fn line(stem: &str, title: String, x_label: String, y_label: String, series: Vec<Series>) -> Option<Figure> {
    let series: Vec<Series> = series.into_iter().filter(|s| !s.x.is_empty()).collect();
    if series.is_empty() {
        return None;
    }
    Some(Figure {
        file_stem: stem.into(),
        kind: FigureKind::Line(LinePlot {
            title,
            x_label,
            y_label,
            x_scale: Scale::Linear,
            y_scale: Scale::Linear,
            x_range: None,
            series,
        }),
    })
}

/// Mean of `q` at each distinct value of parameter `path` (or in bins).
fn main_effect(points: &[Point], path: &str, q: &Quantity, grid: bool) -> Series {
    let xy: Vec<(f64, f64)> =
        points.iter().filter_map(|p| Some((num(p.parameters.get(path)?)?, p.value(q)?))).collect();
    let mut groups: BTreeMap<i64, (f64, f64, usize)> = BTreeMap::new();
    let (lo, hi) =
        xy.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (x, _)| (a.min(*x), b.max(*x)));
    for (x, y) in &xy {
        let key = if grid {
            x.to_bits() as i64
        } else {
            (((x - lo) / (hi - lo).max(f64::MIN_POSITIVE) * BINS as f64) as i64).min(BINS as i64 - 1)
        };
        let e = groups.entry(key).or_insert((0.0, 0.0, 0));
        e.0 += x;
        e.1 += y;
        e.2 += 1;
    }
    let mut pts: Vec<(f64, f64)> =
        groups.values().map(|(sx, sy, n)| (sx / *n as f64, sy / *n as f64)).collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    Series::new(path.to_string(), pts.iter().map(|p| p.0).collect(), pts.iter().map(|p| p.1).collect())
}

/// The drum's operating mode over a grid of two parameters (the points'
/// `drum_mode`; None when no point has one), each axis on a log scale when
/// its values are positive and span more than a decade, and CMV against the
/// first parameter at up to five values of the second.
fn mode_map(r: &StudyReport, paths: &[String]) -> Vec<Figure> {
    use crate::compaction::DrumMode;
    if !r.points.iter().any(|p| p.drum_mode.is_some()) {
        return Vec::new();
    }
    let sorted = |i: usize| {
        let mut v: Vec<f64> =
            r.study.parameter[i].values.clone().unwrap_or_default().iter().filter_map(num).collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    let (xs, ys) = (sorted(0), sorted(1));
    let scale = |v: &[f64]| match (v.first(), v.last()) {
        (Some(&lo), Some(&hi)) if lo > 0.0 && hi > 10.0 * lo => Scale::Log10,
        _ => Scale::Linear,
    };
    let at = |p: &Point, i: usize| p.parameters.get(&paths[i]).and_then(num);
    let mut cells = vec![None; xs.len() * ys.len()];
    for p in r.points.iter().filter(|p| p.ok()) {
        let (Some(x), Some(y)) = (at(p, 0), at(p, 1)) else { continue };
        let (Some(i), Some(j)) = (xs.iter().position(|&v| v == x), ys.iter().position(|&v| v == y)) else {
            continue;
        };
        cells[j * xs.len() + i] =
            p.drum_mode.as_deref().and_then(|m| DrumMode::ALL.iter().position(|d| d.key() == m));
    }
    let mut out = vec![Figure {
        file_stem: "drum_mode_map".into(),
        kind: FigureKind::Map(ridelab_report::CategoryMap {
            title: "The drum's operating mode".into(),
            x_label: paths[0].clone(),
            y_label: paths[1].clone(),
            x_scale: scale(&xs),
            y_scale: scale(&ys),
            x: xs.clone(),
            y: ys.clone(),
            categories: DrumMode::ALL.iter().map(|m| m.words().to_string()).collect(),
            cells,
        }),
    }];
    // CMV against the first parameter at up to five values of the second.
    let step = ys.len().div_ceil(5).max(1);
    let series: Vec<Series> = ys
        .iter()
        .step_by(step)
        .map(|&y| {
            let mut pts: Vec<(f64, f64)> = r
                .points
                .iter()
                .filter(|p| p.ok() && at(p, 1) == Some(y))
                .filter_map(|p| Some((at(p, 0)?, *p.compaction.get("cmv")?)))
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            Series::new(
                format!("{} = {y}", paths[1]),
                pts.iter().map(|p| p.0).collect(),
                pts.iter().map(|p| p.1).collect(),
            )
        })
        .filter(|s| !s.x.is_empty())
        .collect();
    if !series.is_empty() {
        out.push(Figure {
            file_stem: "cmv".into(),
            kind: FigureKind::Line(LinePlot {
                title: "CMV against parameter 1".into(),
                x_label: paths[0].clone(),
                y_label: "CMV (-)".into(),
                x_scale: scale(&xs),
                y_scale: Scale::Linear,
                x_range: None,
                series,
            }),
        });
    }
    out
}

fn figures(r: &StudyReport, q: Option<&Quantity>) -> Vec<Figure> {
    let mut out = Vec::new();
    let paths: Vec<String> = r.study.parameter.iter().map(|p| p.path.clone()).collect();
    let ok: Vec<Point> = r.points.iter().filter(|p| p.ok()).cloned().collect();
    match (r.kind, q) {
        (StudyKind::Sweep, Some(q)) => {
            let grid = r.study.study.sampling.is_none_or(|s| s == super::spec::Sampling::Grid);
            for (i, path) in paths.iter().enumerate() {
                let s = main_effect(&ok, path, q, grid);
                out.extend(line(
                    &format!("main_effect_{i}"),
                    format!("Main effect of parameter {}", i + 1),
                    path.clone(),
                    q.key(),
                    vec![s],
                ));
            }
            if grid && paths.len() >= 2 {
                let values = r.study.parameter[1].values.clone().unwrap_or_default();
                let series = values
                    .iter()
                    .map(|v| {
                        let sub: Vec<Point> =
                            ok.iter().filter(|p| p.parameters.get(&paths[1]) == Some(v)).cloned().collect();
                        let mut s = main_effect(&sub, &paths[0], q, true);
                        s.label = format!("parameter 2 = {v}");
                        s
                    })
                    .collect();
                out.extend(line(
                    "interaction",
                    "Interaction of parameters 1 and 2".into(),
                    paths[0].clone(),
                    q.key(),
                    series,
                ));
            }
            if grid && paths.len() == 2 {
                out.extend(mode_map(r, &paths));
            }
        }
        (StudyKind::Optimise | StudyKind::Fit, _) => {
            let value = |p: &Point| match (r.kind, q) {
                (StudyKind::Fit, _) => {
                    let rs: Option<Vec<f64>> = r
                        .study
                        .objective
                        .iter()
                        .map(|o| p.value(&o.quantity).map(|v| v / o.target.unwrap_or(1.0) - 1.0))
                        .collect();
                    rs.map(|v| v.iter().map(|x| x * x).sum::<f64>())
                }
                (_, Some(q)) => p.value(q),
                _ => None,
            };
            let xy: Vec<(f64, f64)> = ok.iter().filter_map(|p| Some((p.index as f64, value(p)?))).collect();
            // The best so far counts feasible runs only (those that keep every constraint).
            let feasible: Vec<bool> =
                ok.iter().filter(|p| value(p).is_some()).map(|p| super::feasible(&r.study, p)).collect();
            let mut best = Vec::new();
            let mut b = f64::INFINITY;
            let maximise = r.study.objective.first().is_some_and(|o| o.goal == super::spec::Goal::Maximise)
                && r.kind == StudyKind::Optimise;
            for ((x, y), ok) in xy.iter().zip(&feasible) {
                let key = if maximise { -y } else { *y };
                if *ok && key < b {
                    b = key;
                }
                if b.is_finite() {
                    best.push((*x, if maximise { -b } else { b }));
                }
            }
            let y_label = if r.kind == StudyKind::Fit {
                "sum of squared relative residuals".into()
            } else {
                q.map_or(String::new(), Quantity::key)
            };
            out.extend(line(
                "convergence",
                "Convergence: every run and the best feasible so far".into(),
                "run".into(),
                y_label,
                vec![
                    Series::new(
                        "each run",
                        xy.iter().map(|p| p.0).collect(),
                        xy.iter().map(|p| p.1).collect(),
                    ),
                    Series::new(
                        "best feasible so far",
                        best.iter().map(|p| p.0).collect(),
                        best.iter().map(|p| p.1).collect(),
                    ),
                ],
            ));
        }
        (StudyKind::Sensitivity, _) => {
            if let Some(idx) = &r.indices {
                let cats: Vec<String> = (1..=idx.len()).map(|i| format!("parameter {i}")).collect();
                let order: Vec<&str> = paths.iter().map(String::as_str).collect();
                let get = |f: fn(&super::sobol_indices::SobolIndex) -> f64| {
                    order.iter().map(|p| idx.get(*p).map(f)).collect()
                };
                out.push(Figure {
                    file_stem: "indices".into(),
                    kind: FigureKind::Bar(BarChart {
                        lines: Vec::new(),
                        title: "Sobol indices".into(),
                        y_label: "index (dimensionless)".into(),
                        categories: cats,
                        groups: vec![
                            BarGroup {
                                label: "first order".into(),
                                values: get(|s| s.first_order),
                                errors: get(|s| s.first_order_conf),
                            },
                            BarGroup {
                                label: "total".into(),
                                values: get(|s| s.total),
                                errors: get(|s| s.total_conf),
                            },
                        ],
                    }),
                });
            }
        }
        _ => {}
    }
    out
}

fn tables(r: &StudyReport, baseline: Option<&Point>) -> Vec<Table> {
    let f = &r.study;
    let quantities: Vec<Quantity> = f
        .objective
        .iter()
        .map(|o| o.quantity.clone())
        .chain(f.constraint.iter().map(|c| c.quantity.clone()))
        .collect();
    let mut out = Vec::new();
    let mut header = vec!["#".to_string()];
    header.extend((1..=f.parameter.len()).map(|i| format!("parameter {i}")));
    header.extend(quantities.iter().map(Quantity::key));
    header.push("status".into());
    header.push("accuracy".into());
    let rows = r
        .points
        .iter()
        .take(MAX_TABLE_ROWS)
        .map(|p| {
            let mut row = vec![p.index.to_string()];
            row.extend(
                f.parameter.iter().map(|q| p.parameters.get(&q.path).map_or("-".into(), |v| format!("{v}"))),
            );
            row.extend(quantities.iter().map(|q| p.value(q).map_or("-".into(), |v| format!("{v:.5}"))));
            row.push(p.status.clone());
            // The flagged accuracy verdicts (docs/accuracy.md), if any.
            let flags: Vec<&str> = p.accuracy_flags().iter().map(|v| v.name()).collect();
            // And the tightest tolerance a run of the point was tightened to.
            let tightened = p
                .accuracy
                .values()
                .filter_map(|a| a.tightened_to())
                .min_by(f64::total_cmp)
                .map(|r| format!("tightened to rtol {r:.0e}"));
            row.push(match (flags.is_empty(), tightened) {
                (true, None) => "-".into(),
                (true, Some(t)) => t,
                (false, None) => flags.join(", "),
                (false, Some(t)) => format!("{} ({t})", flags.join(", ")),
            });
            row
        })
        .collect();
    out.push(Table {
        caption: format!(
            "Points ({} of {}{})",
            r.points.len().min(MAX_TABLE_ROWS),
            r.points.len(),
            if r.points.len() > MAX_TABLE_ROWS { "; all are in points.jsonl and study.json" } else { "" }
        ),
        header,
        rows,
    });
    out.push(Table {
        caption: "Parameters".into(),
        header: vec!["#".into(), "path".into(), "values or range".into(), "scale".into()],
        rows: f
            .parameter
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let what = match (&p.values, p.range) {
                    (Some(v), _) => format!("{v:?}"),
                    (None, Some([a, b])) => format!("[{a}, {b}]"),
                    _ => "-".into(),
                };
                vec![format!("{}", i + 1), p.path.clone(), what, format!("{:?}", p.scale).to_lowercase()]
            })
            .collect(),
    });
    if let Some(idx) = &r.indices {
        out.push(Table {
            caption: "Sobol indices with their 95 % bootstrap half-widths".into(),
            header: vec!["parameter".into(), "first order".into(), "± ".into(), "total".into(), "±".into()],
            rows: idx
                .iter()
                .map(|(k, s)| {
                    vec![
                        k.clone(),
                        format!("{:.3}", s.first_order),
                        format!("{:.3}", s.first_order_conf),
                        format!("{:.3}", s.total),
                        format!("{:.3}", s.total_conf),
                    ]
                })
                .collect(),
        });
    }
    if let (Some(best), Some(base)) = (&r.best, baseline) {
        let bp = r.points.iter().find(|p| p.index == best.index);
        if let Some(bp) = bp {
            let mut rows = Vec::new();
            for (name, metrics) in &base.responses {
                for m in ["rms", "weighted_rms", "vdv"] {
                    if let (Some(a), Some(b)) =
                        (metrics.get(m), bp.responses.get(name).and_then(|t| t.get(m)))
                    {
                        rows.push(vec![
                            format!("{name}.{m}"),
                            format!("{a:.5}"),
                            format!("{b:.5}"),
                            format!("{:+.1}", 100.0 * (b / a - 1.0)),
                        ]);
                    }
                }
            }
            out.push(Table {
                caption: format!(
                    "The best design (point {}) beside the baseline (no parameter changed)",
                    best.index
                ),
                header: vec!["response.metric".into(), "baseline".into(), "best".into(), "change %".into()],
                rows,
            });
        }
    }
    out
}

/// Writes the figures and `report.html` into `dir`. `baseline` is the
/// study's run with no parameter changed, if made.
pub fn write_report(r: &StudyReport, baseline: Option<&Point>, dir: &Path) -> Result<(), ReportError> {
    let q = plotted(r);
    let mut written: Vec<WrittenFigure> = Vec::new();
    for fig in figures(r, q.as_ref()) {
        written.push(write_figure(&fig, dir)?);
    }
    let mut paragraphs = Vec::new();
    if let Some(b) = &r.best {
        paragraphs.push(format!("Best: point {}, objective {:.6}.", b.index, b.objective));
    }
    if let Some(fit) = &r.fit {
        paragraphs.push(format!(
            "Fit: rms relative residual {:.3e} after {} steps ({}).",
            fit.rms_relative_residual, fit.iterations, fit.stopped
        ));
    }
    if let Some(n) = &r.note {
        paragraphs.push(n.clone());
    }
    if let Some(o) = &r.optimiser {
        paragraphs.push(format!("Optimiser: {o}."));
    }
    for w in r.plausibility_warning.iter().chain(&r.accuracy_warning) {
        paragraphs.push(format!("Warning: {w}."));
    }
    let report = HtmlReport {
        title: format!("ridelab study: {:?}", r.kind),
        subtitle: format!("{} of {} points", r.points.len(), r.planned),
        incomplete: (!r.complete)
            .then(|| format!("Incomplete: {} of {} points are here.", r.points.len(), r.planned)),
        parameters: r
            .study
            .parameter
            .iter()
            .enumerate()
            .map(|(i, p)| (format!("parameter {}", i + 1), p.path.clone()))
            .collect(),
        provenance: vec![("study".into(), format!("{:?}", r.study.study.kind).to_lowercase())],
        sections: vec![
            Section {
                heading: "Result".into(),
                paragraphs,
                tables: tables(r, baseline),
                figures: Vec::new(),
            },
            Section { heading: "Figures".into(), figures: written, ..Default::default() },
        ],
        version: env!("CARGO_PKG_VERSION").into(),
    };
    write_html(&report, &dir.join("report.html"))
}
