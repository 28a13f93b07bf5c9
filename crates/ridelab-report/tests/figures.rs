//! Writing figures: both files, valid PNG and SVG, log axes, bad data.

mod common;

use common::{assert_svg, decode_png, psd_plot, temp_dir};
use ridelab_report::{
    decimate_min_max, write_figure, BarChart, BarGroup, Figure, FigureKind, LinePlot, PlotGrid, ReportError,
    Scale, Series,
};

fn line(stem: &str, plot: LinePlot) -> Figure {
    Figure { file_stem: stem.into(), kind: FigureKind::Line(plot) }
}

#[test]
fn line_figure_writes_valid_svg_and_png_without_temp_files() {
    let dir = temp_dir("line");
    let w = write_figure(&line("psd", psd_plot(2049)), &dir).unwrap();
    assert_eq!(w.svg_path, dir.join("psd.svg"));
    assert_eq!(w.png_path, dir.join("psd.png"));
    let svg = std::fs::read_to_string(&w.svg_path).unwrap();
    assert_eq!(svg, w.svg, "returned SVG is the file's text");
    assert_svg(&svg);
    assert!(svg.len() > 5_000, "non-trivial SVG");
    let png = std::fs::read(&w.png_path).unwrap();
    assert!(png.len() > 5_000, "non-trivial PNG");
    let (width, height, rgb) = decode_png(&png);
    assert_eq!((width, height), w.size);
    assert!(rgb.iter().any(|&b| b < 100), "something dark is drawn");
    let names: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names.len(), 2, "only the two figure files remain: {names:?}");
}

#[test]
fn png_title_text_is_rendered_with_shipped_font() {
    let dir = temp_dir("font");
    let mut plot = psd_plot(200);
    let with = write_figure(&line("with", plot.clone()), &dir).unwrap();
    plot.title = String::new();
    let without = write_figure(&line("without", plot), &dir).unwrap();
    let dark_in_top_band = |path: &std::path::Path| {
        let (w, _, rgb) = decode_png(&std::fs::read(path).unwrap());
        rgb[..(w as usize * 3 * 28)].chunks(3).filter(|p| p.iter().all(|&c| c < 128)).count()
    };
    assert!(dark_in_top_band(&with.png_path) > 100, "title glyphs drawn in PNG");
    assert!(dark_in_top_band(&without.png_path) < dark_in_top_band(&with.png_path));
}

#[test]
fn log_axes_with_zeros_negatives_and_nan_do_not_panic() {
    let dir = temp_dir("log");
    let mut plot = psd_plot(500);
    plot.series[0].y[10] = f64::NAN;
    plot.series[1].y[20] = -1.0;
    plot.series[2].y[30] = f64::INFINITY;
    plot.series[3].y.iter_mut().take(100).for_each(|v| *v = 0.0);
    // Values spanning 40 decades.
    plot.series[4].y[200] = 1e-40;
    let w = write_figure(&line("log", plot), &dir).unwrap();
    assert_svg(&w.svg);
}

#[test]
fn a_series_that_is_all_zero_on_log_axis_is_listed_but_not_fatal() {
    let dir = temp_dir("zero");
    let mut plot = psd_plot(100);
    plot.series[0].y.iter_mut().for_each(|v| *v = 0.0);
    let w = write_figure(&line("zero", plot), &dir).unwrap();
    assert!(w.svg.contains("tri (no data)"));
}

#[test]
fn nothing_drawable_is_a_clear_error_and_writes_nothing() {
    let dir = temp_dir("nothing");
    let plot = LinePlot {
        title: "all zero".into(),
        y_scale: Scale::Log10,
        series: vec![Series::new("a", vec![1.0, 2.0], vec![0.0, 0.0])],
        ..Default::default()
    };
    let e = write_figure(&line("nothing", plot), &dir).unwrap_err();
    assert!(matches!(e, ReportError::NothingToDraw { .. }), "{e}");
    assert!(e.to_string().contains("nothing") && e.to_string().contains("log axis"), "{e}");
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
}

#[test]
fn empty_and_mismatched_series_are_errors_naming_figure_and_series() {
    let dir = temp_dir("empty");
    let mut plot = psd_plot(10);
    plot.series.push(Series::new("broken", vec![], vec![]));
    let e = write_figure(&line("fig_e", plot), &dir).unwrap_err();
    assert!(matches!(e, ReportError::EmptySeries { .. }));
    let msg = e.to_string();
    assert!(msg.contains("fig_e") && msg.contains("broken") && msg.contains("empty"), "{msg}");

    let mut plot = psd_plot(10);
    plot.series[1].y.pop();
    let e = write_figure(&line("fig_m", plot), &dir).unwrap_err();
    assert!(matches!(e, ReportError::LengthMismatch { x_len: 10, y_len: 9, .. }), "{e}");

    let plot = LinePlot { title: "none".into(), ..Default::default() };
    assert!(matches!(write_figure(&line("fig_n", plot), &dir), Err(ReportError::NothingToDraw { .. })));
}

#[test]
fn invalid_stems_and_ranges_are_rejected() {
    let dir = temp_dir("stem");
    for stem in ["", "../x", "a/b", ".hidden"] {
        let e = write_figure(&line(stem, psd_plot(10)), &dir).unwrap_err();
        assert!(matches!(e, ReportError::InvalidFigure { .. }), "{stem}: {e}");
    }
    let mut plot = psd_plot(10);
    plot.x_range = Some((0.0, 10.0)); // 0 is not on a log axis
    assert!(matches!(write_figure(&line("r", plot), &dir), Err(ReportError::InvalidFigure { .. })));
}

#[test]
fn long_time_history_is_decimated_to_a_small_svg() {
    let dir = temp_dir("long");
    let n = 60 * 512;
    let t: Vec<f64> = (0..n).map(|k| k as f64 / 512.0).collect();
    let series = (0..5)
        .map(|s| {
            let y = t
                .iter()
                .map(|&t| ((t * (7.0 + s as f64)).sin() * (t * 131.0).cos()) * (1.0 + s as f64))
                .collect();
            Series::new(format!("m{s}"), t.clone(), y)
        })
        .collect();
    let plot = LinePlot {
        title: "Seat heave acceleration".into(),
        x_label: "Time (s)".into(),
        y_label: "Acceleration (m/s²)".into(),
        series,
        ..Default::default()
    };
    let grid = PlotGrid::column("Time histories", vec![plot.clone(), plot.clone(), plot]);
    let w = write_figure(&Figure { file_stem: "time".into(), kind: FigureKind::Grid(grid) }, &dir).unwrap();
    assert_svg(&w.svg);
    assert!(w.svg.len() < 1_000_000, "SVG is {} bytes", w.svg.len());
    let png = std::fs::metadata(&w.png_path).unwrap().len();
    assert!(png < 1_000_000, "PNG is {png} bytes");
}

#[test]
fn decimation_keeps_extremes_and_order() {
    let mut s = 12345u64;
    let pts: Vec<(f64, f64)> = (0..30_000)
        .map(|i| {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (i as f64, (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5)
        })
        .collect();
    let out = decimate_min_max(&pts, 0.0, 30_000.0, 800);
    assert!(out.len() <= 4 * 800 && out.len() >= 800, "{}", out.len());
    let ymax = pts.iter().map(|p| p.1).fold(f64::MIN, f64::max);
    let ymin = pts.iter().map(|p| p.1).fold(f64::MAX, f64::min);
    assert!(out.iter().any(|p| p.1 == ymax) && out.iter().any(|p| p.1 == ymin));
    assert!(out.windows(2).all(|w| w[0].0 < w[1].0), "original order kept");
    // Per column, the column's own min and max survive.
    for c in 0..800 {
        let (lo, hi) = (c as f64 * 37.5, (c + 1) as f64 * 37.5);
        let col =
            |v: &[(f64, f64)]| v.iter().filter(|p| p.0 >= lo && p.0 < hi).map(|p| p.1).collect::<Vec<_>>();
        let (a, b) = (col(&pts), col(&out));
        let max = |v: &[f64]| v.iter().cloned().fold(f64::MIN, f64::max);
        let min = |v: &[f64]| v.iter().cloned().fold(f64::MAX, f64::min);
        assert_eq!(max(&a), max(&b));
        assert_eq!(min(&a), min(&b));
    }
    // Short input is untouched.
    assert_eq!(decimate_min_max(&pts[..100], 0.0, 100.0, 800), pts[..100].to_vec());
}

#[test]
fn bar_chart_with_missing_values_and_shape_errors() {
    let dir = temp_dir("bar");
    let chart = BarChart {
        lines: Vec::new(),
        title: "Weighted r.m.s.".into(),
        y_label: "r.m.s. (m/s²)".into(),
        categories: ["tri", "pi", "hi", "ahi", "hpi"].iter().map(|s| s.to_string()).collect(),
        groups: vec![
            BarGroup::new("ridelab", vec![Some(0.65), Some(0.5), Some(0.4), Some(f64::NAN), Some(0.3)]),
            BarGroup::new("paper", vec![Some(0.6), None, Some(0.45), Some(0.35), Some(0.31)]),
        ],
    };
    let w = write_figure(&Figure { file_stem: "bar".into(), kind: FigureKind::Bar(chart.clone()) }, &dir)
        .unwrap();
    assert_svg(&w.svg);
    for needle in ["tri", "hpi", "paper", "ridelab", "0.650", "n/a"] {
        assert!(w.svg.contains(needle), "SVG has {needle}");
    }
    decode_png(&std::fs::read(&w.png_path).unwrap());
    let mut bad = chart;
    bad.groups[1].values.pop();
    let e = write_figure(&Figure { file_stem: "bad".into(), kind: FigureKind::Bar(bad) }, &dir).unwrap_err();
    assert!(e.to_string().contains("4 values for 5 categories"), "{e}");
}

#[test]
fn grid_checks_its_shape() {
    let dir = temp_dir("grid");
    let grid = PlotGrid { title: "g".into(), rows: 1, cols: 1, panels: vec![psd_plot(10), psd_plot(10)] };
    let e = write_figure(&Figure { file_stem: "g".into(), kind: FigureKind::Grid(grid) }, &dir).unwrap_err();
    assert!(matches!(e, ReportError::InvalidFigure { .. }), "{e}");
    let grid = PlotGrid { title: String::new(), rows: 2, cols: 2, panels: vec![psd_plot(50); 3] };
    let w = write_figure(&Figure { file_stem: "g2".into(), kind: FigureKind::Grid(grid) }, &dir).unwrap();
    let (width, height, _) = decode_png(&std::fs::read(&w.png_path).unwrap());
    assert_eq!((width, height), w.size);
    assert!(width > height, "2 x 2 grid is wider than tall at these sizes: {width} x {height}");
}

#[test]
fn figures_can_be_written_from_several_threads() {
    let dir = temp_dir("threads");
    std::thread::scope(|s| {
        for i in 0..4 {
            let dir = &dir;
            s.spawn(move || write_figure(&line(&format!("t{i}"), psd_plot(300)), dir).unwrap());
        }
    });
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 8);
}

#[test]
fn single_points_constant_series_and_new_directories_work() {
    let dir = temp_dir("single").join("nested").join("out");
    let plot = LinePlot {
        title: "one point".into(),
        x_label: "Time (s)".into(),
        y_label: "Acceleration (m/s²)".into(),
        series: vec![
            Series::new("single", vec![1.0], vec![2.0]),
            Series::new("isolated", vec![0.0, 1.0, 2.0], vec![2.0, f64::NAN, 2.0]),
        ],
        ..Default::default()
    };
    let w = write_figure(&line("single", plot), &dir).unwrap();
    assert!(w.svg_path.exists() && w.png_path.exists());
    assert!(w.svg.contains("<circle"), "single points are drawn as dots");
}

/// Error bars: drawn as whiskers (a vertical line and two caps) within the
/// y extent, and refused when their count does not match the categories.
#[test]
fn bar_error_bars_are_drawn_within_the_extent() {
    let dir = std::env::temp_dir().join(format!("ridelab-report-errbars-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let group = BarGroup {
        label: "first order".into(),
        values: vec![Some(0.5), Some(0.1)],
        errors: vec![Some(0.2), None],
    };
    // A second group reaching 0.7 = 0.5 + 0.2 gives both charts the same y extent (and ticks).
    let other = BarGroup::new("total", vec![Some(0.7), None]);
    let chart = BarChart {
        lines: Vec::new(),
        title: "Sobol indices".into(),
        y_label: "index".into(),
        categories: vec!["a".into(), "b".into()],
        groups: vec![group.clone(), other.clone()],
    };
    let w = write_figure(&Figure { file_stem: "errbars".into(), kind: FigureKind::Bar(chart.clone()) }, &dir)
        .unwrap();
    assert_svg(&w.svg);
    let plain =
        BarChart { groups: vec![BarGroup::new("first order", group.values.clone()), other], ..chart.clone() };
    let p = write_figure(&Figure { file_stem: "plain".into(), kind: FigureKind::Bar(plain) }, &dir).unwrap();
    let count = |svg: &str| svg.matches("<polyline").count();
    assert_eq!(count(&w.svg), count(&p.svg) + 3, "the whisker and its two caps");
    let bad = BarChart { groups: vec![BarGroup { errors: vec![Some(0.1)], ..group }], ..chart };
    let e = write_figure(&Figure { file_stem: "bad".into(), kind: FigureKind::Bar(bad) }, &dir).unwrap_err();
    assert!(e.to_string().contains("1 error bars for 2 categories"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}
