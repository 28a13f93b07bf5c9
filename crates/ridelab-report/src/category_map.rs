//! Category maps: a grid of cells over two axes, each cell coloured by the
//! category it falls in (e.g. the drum's operating mode over soil stiffness
//! and eccentric moment), with a legend of the categories.

use plotters::coord::Shift;
use plotters::prelude::*;
use serde::{Deserialize, Serialize};

use crate::axis::{self, AxisCoord, TickFormat, Ticks};
use crate::{font, style, ReportError, Scale};

/// A map of categories over an `x` by `y` grid of cells.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct CategoryMap {
    /// Title drawn above the map.
    pub title: String,
    /// x-axis description with unit.
    pub x_label: String,
    /// y-axis description with unit.
    pub y_label: String,
    /// Scale of the x axis.
    pub x_scale: Scale,
    /// Scale of the y axis.
    pub y_scale: Scale,
    /// Cell centres along x, strictly increasing (at least one).
    pub x: Vec<f64>,
    /// Cell centres along y, strictly increasing (at least one).
    pub y: Vec<f64>,
    /// Category names, in legend order (at most 10: the palette's colours).
    pub categories: Vec<String>,
    /// Each cell's category (an index into `categories`), row by row:
    /// `cells[j * x.len() + i]` is at `(x[i], y[j])`; None leaves it blank
    /// (no value, or a failed run).
    pub cells: Vec<Option<usize>>,
}

/// A map validated and reduced to what is drawn.
#[derive(Debug, Clone)]
pub(crate) struct PreparedMap {
    x: (f64, f64),
    y: (f64, f64),
    x_ticks: Ticks,
    y_ticks: Ticks,
    /// Cell edges in axis space along x and y (one more than the centres).
    x_edges: Vec<f64>,
    y_edges: Vec<f64>,
}

/// Cell edges in axis space: midpoints between the centres, the outer ones
/// half a cell beyond the first and last (a unit cell for a single centre).
fn edges(c: &[f64]) -> Vec<f64> {
    if c.len() == 1 {
        return vec![c[0] - 0.5, c[0] + 0.5];
    }
    let mut e = Vec::with_capacity(c.len() + 1);
    e.push(c[0] - 0.5 * (c[1] - c[0]));
    e.extend(c.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    let n = c.len();
    e.push(c[n - 1] + 0.5 * (c[n - 1] - c[n - 2]));
    e
}

impl CategoryMap {
    pub(crate) fn prepare(&self, figure: &str) -> Result<PreparedMap, ReportError> {
        let invalid = |message: String| ReportError::InvalidFigure { figure: figure.to_string(), message };
        let axis_of = |v: &[f64], scale: Scale, name: &str| -> Result<Vec<f64>, ReportError> {
            if v.is_empty() {
                return Err(invalid(format!("map `{}`: no {name} values", self.title)));
            }
            let t: Option<Vec<f64>> = v.iter().map(|&x| scale.forward(x)).collect();
            let t = t.ok_or_else(|| {
                invalid(format!("map `{}`: a {name} value cannot be drawn on a {scale:?} axis", self.title))
            })?;
            if t.windows(2).any(|w| w[1] <= w[0]) {
                return Err(invalid(format!(
                    "map `{}`: the {name} values must increase strictly",
                    self.title
                )));
            }
            Ok(t)
        };
        let (tx, ty) = (axis_of(&self.x, self.x_scale, "x")?, axis_of(&self.y, self.y_scale, "y")?);
        if self.cells.len() != tx.len() * ty.len() {
            return Err(invalid(format!(
                "map `{}`: {} cells for {} x {} values",
                self.title,
                self.cells.len(),
                tx.len(),
                ty.len()
            )));
        }
        if self.categories.is_empty() || self.categories.len() > 10 {
            return Err(invalid(format!(
                "map `{}`: 1 to 10 categories, got {}",
                self.title,
                self.categories.len()
            )));
        }
        if let Some(c) = self.cells.iter().flatten().find(|&&c| c >= self.categories.len()) {
            return Err(invalid(format!(
                "map `{}`: a cell names category {c} of {}",
                self.title,
                self.categories.len()
            )));
        }
        let (x_edges, y_edges) = (edges(&tx), edges(&ty));
        let x = (x_edges[0], *x_edges.last().expect("two edges"));
        let y = (y_edges[0], *y_edges.last().expect("two edges"));
        Ok(PreparedMap {
            x_ticks: axis::ticks(x.0, x.1, self.x_scale, 8),
            y_ticks: axis::ticks(y.0, y.1, self.y_scale, 6),
            x,
            y,
            x_edges,
            y_edges,
        })
    }

    pub(crate) fn draw<DB: DrawingBackend>(
        &self,
        p: &PreparedMap,
        area: &DrawingArea<DB, Shift>,
        err: &dyn Fn(String) -> ReportError,
    ) -> Result<(), ReportError> {
        let x_format = TickFormat::new(&p.x_ticks, self.x_scale);
        let y_format = TickFormat::new(&p.y_ticks, self.y_scale);
        // The legend takes a column on the right.
        let (w, _) = area.dim_in_pixel();
        let (plot_area, legend_area) = area.split_horizontally(w.saturating_sub(190));
        let mut builder = ChartBuilder::on(&plot_area);
        builder.margin_top(8).margin_right(12).margin_left(8).margin_bottom(6);
        builder
            .x_label_area_size(style::LABEL_PX + style::AXIS_DESC_PX + 18)
            .y_label_area_size(70 + style::AXIS_DESC_PX);
        if !self.title.is_empty() {
            builder.caption(&self.title, (font::FAMILY, style::TITLE_PX));
        }
        let mut chart = builder
            .build_cartesian_2d(
                AxisCoord::new(p.x, p.x_ticks.clone()),
                AxisCoord::new(p.y, p.y_ticks.clone()),
            )
            .map_err(|e| err(e.to_string()))?;
        let nx = self.x.len();
        let rects = self.cells.iter().enumerate().filter_map(|(k, c)| {
            let c = (*c)?;
            let (i, j) = (k % nx, k / nx);
            let style = style::color(c).filled();
            Some(Rectangle::new([(p.x_edges[i], p.y_edges[j]), (p.x_edges[i + 1], p.y_edges[j + 1])], style))
        });
        chart.draw_series(rects).map_err(|e| err(e.to_string()))?;
        let x_fmt = |v: &f64| x_format.label(*v);
        let y_fmt = |v: &f64| y_format.label(*v);
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .x_label_formatter(&x_fmt)
            .y_label_formatter(&y_fmt)
            .label_style((font::FAMILY, style::LABEL_PX))
            .axis_desc_style((font::FAMILY, style::AXIS_DESC_PX))
            .axis_style(BLACK)
            .draw()
            .map_err(|e| err(e.to_string()))?;
        let text = (font::FAMILY, style::LABEL_PX).into_font();
        for (k, name) in self.categories.iter().enumerate() {
            let y = 40 + 26 * k as i32;
            legend_area
                .draw(&Rectangle::new([(8, y), (26, y + 16)], style::color(k).filled()))
                .map_err(|e| err(e.to_string()))?;
            legend_area
                .draw(&Text::new(name.as_str(), (34, y + 1), text.clone()))
                .map_err(|e| err(e.to_string()))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edges_are_midpoints_and_half_cells_outside() {
        assert_eq!(edges(&[1.0, 2.0, 4.0]), vec![0.5, 1.5, 3.0, 5.0]);
        assert_eq!(edges(&[3.0]), vec![2.5, 3.5]);
    }

    #[test]
    fn bad_maps_are_refused_with_the_reason() {
        let ok = CategoryMap {
            title: "m".into(),
            x: vec![1.0, 2.0],
            y: vec![1.0],
            categories: vec!["a".into()],
            cells: vec![Some(0), None],
            ..Default::default()
        };
        assert!(ok.prepare("f").is_ok());
        let cases = [
            (CategoryMap { cells: vec![Some(0)], ..ok.clone() }, "1 cells for 2 x 1"),
            (CategoryMap { cells: vec![Some(0), Some(1)], ..ok.clone() }, "category 1 of 1"),
            (CategoryMap { x: vec![2.0, 1.0], ..ok.clone() }, "increase strictly"),
            (CategoryMap { x: vec![0.0, 1.0], x_scale: Scale::Log10, ..ok.clone() }, "Log10"),
        ];
        for (m, why) in cases {
            let e = m.prepare("f").unwrap_err().to_string();
            assert!(e.contains(why), "{e}");
        }
    }
}
