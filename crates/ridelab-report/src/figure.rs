//! Figures and writing them as SVG and PNG files.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use serde::{Deserialize, Serialize};

use crate::bar_chart::BarChart;
use crate::category_map::{CategoryMap, PreparedMap};
use crate::line_plot::PreparedLine;
use crate::{font, raster, style, LinePlot, PlotGrid, ReportError};

/// What a figure shows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum FigureKind {
    /// One line plot.
    Line(LinePlot),
    /// One grouped bar chart.
    Bar(BarChart),
    /// Several line plots in a grid.
    Grid(PlotGrid),
    /// A map of categories over two axes.
    Map(CategoryMap),
}

/// A figure to be written as `<file_stem>.svg` and `<file_stem>.png`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Figure {
    /// File name without extension, e.g. `psd_tri`; letters, digits, `-`,
    /// `_` and `.` only, not starting with `.`.
    pub file_stem: String,
    /// The content.
    pub kind: FigureKind,
}

/// A figure that has been written, with its SVG text for inlining in HTML.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WrittenFigure {
    /// The figure's file stem.
    pub file_stem: String,
    /// The figure's title (of the plot, chart or grid), used as caption.
    pub title: String,
    /// Path of the SVG file written.
    pub svg_path: PathBuf,
    /// Path of the PNG file written.
    pub png_path: PathBuf,
    /// The SVG document (as in the file).
    pub svg: String,
    /// Pixel size of both files (width, height).
    pub size: (u32, u32),
}

/// A figure validated and reduced to what is drawn.
enum Prepared {
    Line(PreparedLine),
    Bar((f64, f64)),
    Grid(Vec<PreparedLine>),
    Map(PreparedMap),
}

impl Figure {
    /// The title of the figure's plot, chart or grid.
    pub fn title(&self) -> &str {
        match &self.kind {
            FigureKind::Line(p) => &p.title,
            FigureKind::Bar(b) => &b.title,
            FigureKind::Grid(g) => &g.title,
            FigureKind::Map(m) => &m.title,
        }
    }

    /// Pixel size (width, height) of the rendered figure.
    pub fn size(&self) -> (u32, u32) {
        match &self.kind {
            FigureKind::Line(_) | FigureKind::Bar(_) | FigureKind::Map(_) => style::SINGLE_SIZE,
            FigureKind::Grid(g) => {
                let cols = g.cols.max(1) as u32;
                let w = if cols == 1 { style::SINGLE_SIZE.0 } else { style::GRID_COL_PX * cols };
                let title = if g.title.is_empty() { 0 } else { style::GRID_TITLE_PX };
                (w, style::GRID_ROW_PX * g.rows.max(1) as u32 + title)
            }
        }
    }

    fn invalid(&self, message: String) -> ReportError {
        ReportError::InvalidFigure { figure: self.file_stem.clone(), message }
    }

    fn prepare(&self) -> Result<Prepared, ReportError> {
        let stem_ok = !self.file_stem.is_empty()
            && !self.file_stem.starts_with('.')
            && self.file_stem.chars().all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c));
        if !stem_ok {
            return Err(self.invalid(
                "file_stem must be non-empty, use only A-Z a-z 0-9 - _ . and not start with `.`".into(),
            ));
        }
        let (w, _) = self.size();
        Ok(match &self.kind {
            FigureKind::Line(p) => Prepared::Line(p.prepare(&self.file_stem, w)?),
            FigureKind::Bar(b) => Prepared::Bar(b.prepare(&self.file_stem)?),
            FigureKind::Map(m) => Prepared::Map(m.prepare(&self.file_stem)?),
            FigureKind::Grid(g) => {
                if g.rows == 0 || g.cols == 0 {
                    return Err(self.invalid(format!("grid `{}` has {} x {} cells", g.title, g.rows, g.cols)));
                }
                if g.panels.is_empty() || g.panels.len() > g.rows * g.cols {
                    return Err(self.invalid(format!(
                        "grid `{}` has {} panels for {} x {} cells",
                        g.title,
                        g.panels.len(),
                        g.rows,
                        g.cols
                    )));
                }
                let pw = w / g.cols as u32;
                Prepared::Grid(
                    g.panels.iter().map(|p| p.prepare(&self.file_stem, pw)).collect::<Result<_, _>>()?,
                )
            }
        })
    }

    fn draw<DB: DrawingBackend>(
        &self,
        prepared: &Prepared,
        root: &DrawingArea<DB, Shift>,
        backend: &'static str,
    ) -> Result<(), ReportError> {
        let joined = backend == "SVG";
        let err = |message: String| ReportError::Draw { figure: self.file_stem.clone(), backend, message };
        root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
        match (&self.kind, prepared) {
            (FigureKind::Line(p), Prepared::Line(pp)) => p.draw(pp, root, joined, &err)?,
            (FigureKind::Bar(b), Prepared::Bar(y)) => b.draw(*y, root, &err)?,
            (FigureKind::Map(m), Prepared::Map(pm)) => m.draw(pm, root, &err)?,
            (FigureKind::Grid(g), Prepared::Grid(pps)) => {
                let area = if g.title.is_empty() {
                    root.clone()
                } else {
                    root.titled(&g.title, (font::FAMILY, style::TITLE_PX + 2))
                        .map_err(|e| err(e.to_string()))?
                };
                let cells = area.split_evenly((g.rows, g.cols));
                for ((p, pp), cell) in g.panels.iter().zip(pps).zip(cells.iter()) {
                    p.draw(pp, cell, joined, &err)?;
                }
            }
            _ => unreachable!("prepare() matches the figure kind"),
        }
        root.present().map_err(|e| err(e.to_string()))
    }

    /// Renders the figure as an SVG document (text uses the generic
    /// `sans-serif` family, so viewers use their own font).
    ///
    /// # Errors
    /// Invalid or empty data ([`ReportError::EmptySeries`],
    /// [`ReportError::NothingToDraw`], ...) or a drawing failure.
    pub fn render_svg(&self) -> Result<String, ReportError> {
        font::ensure_registered()?;
        let prepared = self.prepare()?;
        self.svg_from(&prepared)
    }

    fn svg_from(&self, prepared: &Prepared) -> Result<String, ReportError> {
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, self.size()).into_drawing_area();
            self.draw(prepared, &root, "SVG")?;
        }
        // Round joins: no miter spikes where decimated data zig-zags.
        Ok(svg.replace("<polyline ", "<polyline stroke-linejoin=\"round\" "))
    }

    /// Renders the figure as an RGB pixel buffer (3 bytes per pixel, row-major)
    /// of [`Figure::size`], with text in the shipped DejaVu Sans.
    ///
    /// # Errors
    /// As [`Figure::render_svg`].
    pub fn render_rgb(&self) -> Result<Vec<u8>, ReportError> {
        font::ensure_registered()?;
        let prepared = self.prepare()?;
        self.rgb_from(&prepared)
    }

    fn rgb_from(&self, prepared: &Prepared) -> Result<Vec<u8>, ReportError> {
        let (w, h) = self.size();
        let mut buf = vec![255u8; w as usize * h as usize * 3];
        {
            let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
            self.draw(prepared, &root, "PNG")?;
        }
        Ok(buf)
    }
}

/// Writes `dir/<stem>.svg` and `dir/<stem>.png` (creating `dir` if needed),
/// each atomically (a temporary sibling, then a rename), and returns the SVG
/// text too for inlining in a report. Nothing is written if the figure's data
/// is invalid.
///
/// Long series are decimated for drawing (first, min, max and last point per
/// pixel column), so files stay small whatever the number of points.
///
/// # Errors
/// [`ReportError::EmptySeries`], [`ReportError::LengthMismatch`],
/// [`ReportError::NothingToDraw`], [`ReportError::InvalidFigure`] for bad
/// data; [`ReportError::Io`] naming the file for write failures.
pub fn write_figure(fig: &Figure, dir: &Path) -> Result<WrittenFigure, ReportError> {
    font::ensure_registered()?;
    let prepared = fig.prepare()?;
    let svg = fig.svg_from(&prepared)?;
    let rgb = fig.rgb_from(&prepared)?;
    std::fs::create_dir_all(dir).map_err(|source| ReportError::Io { path: dir.to_path_buf(), source })?;
    let svg_path = dir.join(format!("{}.svg", fig.file_stem));
    let png_path = dir.join(format!("{}.png", fig.file_stem));
    let (w, h) = fig.size();
    let png = raster::encode_png_rgb(&rgb, w, h, &png_path)?;
    crate::write_file(&svg_path, svg.as_bytes())?;
    crate::write_file(&png_path, &png)?;
    Ok(WrittenFigure {
        file_stem: fig.file_stem.clone(),
        title: fig.title().to_string(),
        svg_path,
        png_path,
        svg,
        size: (w, h),
    })
}
