//! ridelab-report: figures (SVG and PNG) and one self-contained HTML report for
//! ridelab studies, independent of the vehicle model.
//!
//! - [`write_figure`] writes `<stem>.svg` and `<stem>.png` for a [`Figure`]: a
//!   [`LinePlot`] (linear or log10 axes, many series, decimated for drawing), a
//!   [`BarChart`] (grouped bars, e.g. ours beside the paper's) or a
//!   [`PlotGrid`] of line plots.
//! - [`write_html`] writes an [`HtmlReport`]: tables, inline SVG figures, the
//!   run's parameters and provenance; inline CSS, no script, no URL.
//!
//! Text in PNG files is rendered with DejaVu Sans, shipped in `assets/` and
//! compiled in, so no system font or font library is needed. All functions
//! are safe to call from several threads at once (e.g. one figure per thread).
//!
//! ```
//! use ridelab_report::*;
//! let dir = std::env::temp_dir().join(format!("ridelab-report-doc-{}", std::process::id()));
//! let f: Vec<f64> = (0..=400).map(|k| k as f64 * 0.125).collect();
//! let psd: Vec<f64> = f.iter().map(|f| 1e-2 / (1.0 + (f / 2.0).powi(4))).collect();
//! let fig = Figure {
//!     file_stem: "psd_seat".into(),
//!     kind: FigureKind::Line(LinePlot {
//!         title: "Seat heave acceleration PSD".into(),
//!         x_label: "Frequency (Hz)".into(),
//!         y_label: "PSD ((m/s²)²/Hz)".into(),
//!         x_scale: Scale::Log10,
//!         y_scale: Scale::Log10,
//!         x_range: Some((0.1, 50.0)),
//!         series: vec![Series::new("tri", f, psd)],
//!     }),
//! };
//! let written = write_figure(&fig, &dir)?; // psd_seat.svg and psd_seat.png
//! let report = HtmlReport {
//!     title: "ridelab compare".into(),
//!     sections: vec![Section { heading: "PSD".into(), figures: vec![written], ..Default::default() }],
//!     version: "0.1.0".into(),
//!     ..Default::default()
//! };
//! write_html(&report, &dir.join("report.html"))?;
//! # std::fs::remove_dir_all(&dir).unwrap();
//! # Ok::<(), ReportError>(())
//! ```
#![deny(missing_docs)]

mod axis;
mod bar_chart;
mod category_map;
mod error;
mod figure;
pub mod font;
mod grid;
mod html;
mod line_plot;
mod raster;
mod series;
pub mod style;

pub use axis::MAX_LOG_DECADES;
pub use bar_chart::{BarChart, BarGroup};
pub use category_map::CategoryMap;
pub use error::ReportError;
pub use figure::{write_figure, Figure, FigureKind, WrittenFigure};
pub use grid::PlotGrid;
pub use html::{escape_html, inline_svg, write_html, HtmlReport, Section, Table};
pub use line_plot::LinePlot;
pub use raster::encode_png_rgb;
pub use series::{decimate_min_max, Scale, Series};

/// Writes `bytes` to `path` atomically ([`ridelab_io::write_atomic`]):
/// readers see the old file or the complete new one. The parent directory
/// must exist.
///
/// # Errors
/// [`ReportError::Io`] naming `path`.
pub(crate) fn write_file(path: &std::path::Path, bytes: &[u8]) -> Result<(), ReportError> {
    ridelab_io::write_atomic(path, |w| w.write_all(bytes))
        .map_err(|source| ReportError::Io { path: path.to_path_buf(), source })
}
