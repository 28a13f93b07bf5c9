//! Grouped bar charts: one cluster per category (e.g. mount), one bar per
//! group (e.g. "ridelab" and "paper"), with the value written above each bar.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use serde::{Deserialize, Serialize};

use crate::axis::{self, AxisCoord, TickFormat};
use crate::{font, style, ReportError, Scale};

/// One set of bars, one value per category of the chart.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct BarGroup {
    /// Legend text, e.g. `ridelab` or `paper`.
    pub label: String,
    /// One value per category, in the chart's y unit; `None` (or a NaN) draws
    /// no bar and writes "n/a".
    pub values: Vec<Option<f64>>,
    /// Half-widths of an error bar per category, in the y unit (e.g. a 95 %
    /// confidence half-width); empty, or `None` for a category: no error bar.
    #[serde(default)]
    pub errors: Vec<Option<f64>>,
}

impl BarGroup {
    /// A group without error bars.
    pub fn new(label: impl Into<String>, values: Vec<Option<f64>>) -> Self {
        Self { label: label.into(), values, errors: Vec::new() }
    }

    /// The error half-width of category `ci`, if it has a finite one.
    fn error(&self, ci: usize) -> Option<f64> {
        self.errors.get(ci).copied().flatten().filter(|e| e.is_finite() && *e > 0.0)
    }
}

/// A grouped bar chart.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct BarChart {
    /// Title drawn above the chart.
    pub title: String,
    /// y-axis description with unit, e.g. `Weighted r.m.s. (m/s²)`.
    pub y_label: String,
    /// Category names along x, e.g. the mount kinds.
    pub categories: Vec<String>,
    /// The groups of bars; each has one value per category.
    pub groups: Vec<BarGroup>,
    /// Horizontal reference lines across the chart, `(label, y)` in the y
    /// unit (e.g. an action value), drawn dashed and named in the legend.
    #[serde(default)]
    pub lines: Vec<(String, f64)>,
}

/// Fraction of a category's width covered by its bars.
const CLUSTER: f64 = 0.8;

/// Formats a value with three significant digits (plain notation for
/// moderate magnitudes).
pub(crate) fn sig3(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let mag = v.abs().log10().floor();
    if !(-3.0..5.0).contains(&mag) {
        return format!("{v:.2e}");
    }
    let decimals = (2.0 - mag).max(0.0) as usize;
    format!("{v:.decimals$}")
}

impl BarChart {
    /// Checks the chart's shape and returns its y extent (always including 0).
    pub(crate) fn prepare(&self, figure: &str) -> Result<(f64, f64), ReportError> {
        let invalid = |message: String| ReportError::InvalidFigure { figure: figure.to_string(), message };
        if self.categories.is_empty() {
            return Err(invalid(format!("bar chart `{}` has no categories", self.title)));
        }
        if self.groups.is_empty() {
            return Err(invalid(format!("bar chart `{}` has no groups", self.title)));
        }
        for g in &self.groups {
            if !g.errors.is_empty() && g.errors.len() != self.categories.len() {
                return Err(invalid(format!(
                    "bar chart `{}`: group `{}` has {} error bars for {} categories",
                    self.title,
                    g.label,
                    g.errors.len(),
                    self.categories.len()
                )));
            }
            if g.values.len() != self.categories.len() {
                return Err(invalid(format!(
                    "bar chart `{}`: group `{}` has {} values for {} categories",
                    self.title,
                    g.label,
                    g.values.len(),
                    self.categories.len()
                )));
            }
        }
        // The extent covers the bars and their error bars.
        let vals = self.groups.iter().flat_map(|g| {
            g.values
                .iter()
                .enumerate()
                .filter_map(|(ci, v)| v.filter(|v| v.is_finite()).map(|v| (v, g.error(ci).unwrap_or(0.0))))
        });
        let (lo, hi) = vals
            .chain(self.lines.iter().map(|(_, y)| *y).filter(|y| y.is_finite()).map(|y| (y, 0.0)))
            .fold((0.0f64, 0.0f64), |(lo, hi), (v, e)| (lo.min(v - e), hi.max(v + e)));
        let (lo, hi) = if hi - lo <= 0.0 { (0.0, 1.0) } else { (lo, hi) };
        // Headroom above for value labels and the legend.
        let span = hi - lo;
        Ok((
            if lo < 0.0 { lo - 0.08 * span } else { 0.0 },
            if hi > 0.0 { hi + 0.3 * span } else { 0.08 * span },
        ))
    }

    /// Draws the chart onto `area`; `y` comes from [`BarChart::prepare`].
    pub(crate) fn draw<DB: DrawingBackend>(
        &self,
        y: (f64, f64),
        area: &DrawingArea<DB, Shift>,
        err: &dyn Fn(String) -> ReportError,
    ) -> Result<(), ReportError> {
        let n = self.categories.len();
        let yt = axis::ticks(y.0, y.1, Scale::Linear, 6);
        let y_format = TickFormat::new(&yt, Scale::Linear);
        let label_font = (font::FAMILY, style::LABEL_PX).into_font();
        let widest_y = yt
            .major
            .iter()
            .map(|t| label_font.box_size(&y_format.label(*t)).map(|b| b.0).unwrap_or(40))
            .max()
            .unwrap_or(40);
        let x_ticks = axis::Ticks { major: (0..n).map(|i| i as f64).collect(), minor: Vec::new() };
        let x_coord = AxisCoord::new((-0.5, n as f64 - 0.5), x_ticks);
        let y_coord = AxisCoord::new(y, yt.clone());
        let mut builder = ChartBuilder::on(area);
        builder.margin_top(8).margin_right(24).margin_left(8).margin_bottom(6);
        builder
            .x_label_area_size(style::LABEL_PX + 20)
            .y_label_area_size(widest_y + 12 + style::AXIS_DESC_PX + 16);
        if !self.title.is_empty() {
            builder.caption(&self.title, (font::FAMILY, style::TITLE_PX));
        }
        let mut chart = builder.build_cartesian_2d(x_coord, y_coord).map_err(|e| err(e.to_string()))?;
        let cats = &self.categories;
        let x_fmt = |v: &f64| {
            let i = v.round();
            if i >= 0.0 && (i as usize) < cats.len() {
                cats[i as usize].clone()
            } else {
                String::new()
            }
        };
        let y_fmt = |v: &f64| y_format.label(*v);
        chart
            .configure_mesh()
            .disable_x_mesh()
            .y_desc(self.y_label.as_str())
            .x_label_formatter(&x_fmt)
            .y_label_formatter(&y_fmt)
            .label_style((font::FAMILY, style::LABEL_PX))
            .axis_desc_style((font::FAMILY, style::AXIS_DESC_PX))
            .light_line_style(style::GRID_LIGHT)
            .bold_line_style(style::GRID_BOLD)
            .axis_style(BLACK)
            .draw()
            .map_err(|e| err(e.to_string()))?;
        let g = self.groups.len() as f64;
        let w = CLUSTER / g;
        let value_style = (font::FAMILY, style::LABEL_PX - 2).into_font().color(&BLACK);
        let na_style = (font::FAMILY, style::LABEL_PX - 2).into_font().color(&RGBColor(120, 120, 120));
        for (gi, group) in self.groups.iter().enumerate() {
            let color = style::color(gi);
            let x0 = |ci: usize| ci as f64 - CLUSTER / 2.0 + gi as f64 * w;
            let bars: Vec<_> = group
                .values
                .iter()
                .enumerate()
                .filter_map(|(ci, v)| v.filter(|v| v.is_finite()).map(|v| (ci, v)))
                .map(|(ci, v)| Rectangle::new([(x0(ci) + 0.01, 0.0), (x0(ci) + w - 0.01, v)], color.filled()))
                .collect();
            chart
                .draw_series(bars)
                .map_err(|e| err(e.to_string()))?
                .label(group.label.as_str())
                .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 14, y + 6)], color.filled()));
            for (ci, v) in group.values.iter().enumerate() {
                let xc = x0(ci) + w / 2.0;
                let e = v.filter(|v| v.is_finite()).and_then(|_| group.error(ci));
                if let (Some(v), Some(e)) = (v, e) {
                    // The error bar: a whisker from v - e to v + e with caps.
                    let cap = w / 6.0;
                    let lines = [
                        vec![(xc, v - e), (xc, v + e)],
                        vec![(xc - cap, v - e), (xc + cap, v - e)],
                        vec![(xc - cap, v + e), (xc + cap, v + e)],
                    ];
                    chart
                        .draw_series(lines.into_iter().map(|l| PathElement::new(l, BLACK.stroke_width(1))))
                        .map_err(|e| err(e.to_string()))?;
                }
                let (text, at, st, vpos) = match v.filter(|v| v.is_finite()) {
                    Some(v) if v >= 0.0 => (sig3(v), v + e.unwrap_or(0.0), &value_style, VPos::Bottom),
                    Some(v) => (sig3(v), v - e.unwrap_or(0.0), &value_style, VPos::Top),
                    None => ("n/a".to_string(), 0.0, &na_style, VPos::Bottom),
                };
                let st = st.clone().pos(Pos::new(HPos::Center, vpos));
                let dy = if matches!(vpos, VPos::Bottom) { -3 } else { 3 };
                chart
                    .draw_series(std::iter::once(EmptyElement::at((xc, at)) + Text::new(text, (0, dy), st)))
                    .map_err(|e| err(e.to_string()))?;
            }
        }
        let lines = self.lines.iter().filter(|(_, y)| y.is_finite());
        for (li, (label, yv)) in lines.enumerate() {
            let color = if li == 0 { RGBColor(200, 120, 0) } else { RGBColor(190, 20, 20) };
            // Dashes as short segments across the chart's width.
            let (a, b) = (-0.5, n as f64 - 0.5);
            let dashes = (0..(8 * n).max(16))
                .step_by(2)
                .map(move |k| {
                    let step = (b - a) / (8 * n).max(16) as f64;
                    vec![(a + k as f64 * step, *yv), (a + (k + 1) as f64 * step, *yv)]
                })
                .map(move |l| PathElement::new(l, color.stroke_width(2)));
            chart
                .draw_series(dashes)
                .map_err(|e| err(e.to_string()))?
                .label(format!("{label} ({})", sig3(*yv)))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 14, y)], color.stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .margin(10)
            .background_style(WHITE.mix(0.88))
            .border_style(RGBColor(160, 160, 160))
            .label_font((font::FAMILY, style::LABEL_PX))
            .draw()
            .map_err(|e| err(e.to_string()))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_significant_digits() {
        assert_eq!(sig3(0.6512), "0.651");
        assert_eq!(sig3(12.345), "12.3");
        assert_eq!(sig3(-1.0), "-1.00");
        assert_eq!(sig3(0.0), "0");
    }
}
