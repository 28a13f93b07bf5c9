//! Renders figures that exercise awkward data, for checking by eye:
//! negative bars, a 2 x 2 grid with mixed scales, a narrow log range, very
//! large and very small linear values.
//!
//! Usage: `cargo run -p ridelab-report --example edge_cases -- OUTDIR`

use std::path::PathBuf;

use ridelab_report::{
    write_figure, BarChart, BarGroup, Figure, FigureKind, LinePlot, PlotGrid, Scale, Series,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = PathBuf::from(std::env::args().nth(1).ok_or("usage: edge_cases OUTDIR")?);
    let x: Vec<f64> = (0..500).map(|k| k as f64 * 0.02).collect();
    let panel = |title: &str, xs: Scale, ys: Scale, f: &dyn Fn(f64) -> f64| LinePlot {
        title: title.into(),
        x_label: "x (s)".into(),
        y_label: "y (units)".into(),
        x_scale: xs,
        y_scale: ys,
        x_range: None,
        series: vec![
            Series::new("a", x.clone(), x.iter().map(|&v| f(v)).collect()),
            Series::new("b", x.clone(), x.iter().map(|&v| f(v) * 0.7).collect()),
        ],
    };
    let grid = PlotGrid {
        title: "Mixed scales".into(),
        rows: 2,
        cols: 2,
        panels: vec![
            panel("Large values", Scale::Linear, Scale::Linear, &|v| 2.0e6 + 1.0e5 * v.sin()),
            panel("Tiny values", Scale::Linear, Scale::Linear, &|v| 3.0e-5 * (v * 2.0).cos()),
            panel("Narrow log range", Scale::Linear, Scale::Log10, &|v| 2.0 + v.sin()),
            panel("Log x, linear y", Scale::Log10, Scale::Linear, &|v| v * v),
        ],
    };
    let bars = BarChart {
        lines: Vec::new(),
        title: "Reduction against tri".into(),
        y_label: "Reduction (%)".into(),
        categories: ["tri", "pi", "hi", "ahi", "hpi"].iter().map(|s| s.to_string()).collect(),
        groups: vec![
            BarGroup::new("seat heave", vec![Some(0.0), Some(12.4), Some(-5.1), Some(33.6), Some(40.3)]),
            BarGroup::new("cab pitch", vec![Some(0.0), Some(-8.0), Some(10.0), None, Some(25.0)]),
            BarGroup::new("cab roll", vec![Some(0.0), Some(3.0), Some(7.5), Some(15.0), Some(21.0)]),
        ],
    };
    for fig in [
        Figure { file_stem: "edge_grid".into(), kind: FigureKind::Grid(grid) },
        Figure { file_stem: "edge_bars".into(), kind: FigureKind::Bar(bars) },
    ] {
        let w = write_figure(&fig, &out)?;
        println!("{}", w.png_path.display());
    }
    Ok(())
}
