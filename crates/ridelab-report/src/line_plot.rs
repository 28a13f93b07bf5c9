//! Line plots: several series on shared axes (e.g. the PSD of one response for
//! every mount), with linear or log10 axes.

use plotters::coord::Shift;
use plotters::prelude::*;
use serde::{Deserialize, Serialize};

use crate::axis::{self, AxisCoord, TickFormat, Ticks};
use crate::series::{decimate_min_max, segments};
use crate::{font, style, ReportError, Scale, Series};

/// A plot of one or more series against shared axes.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct LinePlot {
    /// Title drawn above the plot.
    pub title: String,
    /// x-axis description with unit, e.g. `Frequency (Hz)`.
    pub x_label: String,
    /// y-axis description with unit, e.g. `PSD ((m/s²)²/Hz)`.
    pub y_label: String,
    /// Scale of the x axis.
    pub x_scale: Scale,
    /// Scale of the y axis.
    pub y_scale: Scale,
    /// Shown x interval in data units (`None`: the data's extent). Points
    /// outside it are not drawn and do not set the y range.
    pub x_range: Option<(f64, f64)>,
    /// The curves, drawn in order with the palette's colours.
    pub series: Vec<Series>,
}

/// One series ready to draw: axis-space segments, decimated.
#[derive(Debug, Clone)]
pub(crate) struct PreparedSeries {
    pub label: String,
    pub segments: Vec<Vec<(f64, f64)>>,
    /// More drawable points than 1.5 per pixel column (e.g. a time
    /// history): drawn with a thin line so that its envelope stays readable.
    pub dense: bool,
}

/// A line plot validated and reduced to what is drawn.
#[derive(Debug, Clone)]
pub(crate) struct PreparedLine {
    pub x: (f64, f64),
    pub y: (f64, f64),
    pub x_ticks: Ticks,
    pub y_ticks: Ticks,
    pub series: Vec<PreparedSeries>,
}

/// Target number of labelled ticks per axis.
const X_TICKS: usize = 8;
const Y_TICKS: usize = 6;

impl LinePlot {
    /// Validates the plot and reduces its series for drawing `width_px` pixels
    /// wide. `figure` names the figure in errors.
    pub(crate) fn prepare(&self, figure: &str, width_px: u32) -> Result<PreparedLine, ReportError> {
        let nothing = |why: &str| ReportError::NothingToDraw {
            figure: figure.to_string(),
            plot: self.title.clone(),
            why: why.to_string(),
        };
        if self.series.is_empty() {
            return Err(nothing("no series"));
        }
        let window = match self.x_range {
            Some((lo, hi)) => {
                let ok = lo.is_finite() && hi.is_finite() && lo < hi && self.x_scale.forward(lo).is_some();
                if !ok {
                    return Err(ReportError::InvalidFigure {
                        figure: figure.to_string(),
                        message: format!(
                            "plot `{}`: x_range ({lo}, {hi}) is not an increasing interval valid on a {:?} axis",
                            self.title, self.x_scale
                        ),
                    });
                }
                Some((lo, hi))
            }
            None => None,
        };
        let mut raw = Vec::with_capacity(self.series.len());
        for s in &self.series {
            if s.x.is_empty() && s.y.is_empty() {
                return Err(ReportError::EmptySeries { figure: figure.to_string(), series: s.label.clone() });
            }
            if s.x.len() != s.y.len() {
                return Err(ReportError::LengthMismatch {
                    figure: figure.to_string(),
                    series: s.label.clone(),
                    x_len: s.x.len(),
                    y_len: s.y.len(),
                });
            }
            raw.push(segments(s, self.x_scale, self.y_scale, window));
        }
        let pts = || raw.iter().flatten().flatten();
        let fold = |f: fn(&(f64, f64)) -> f64| {
            pts().map(f).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)))
        };
        let (dx_lo, dx_hi) = fold(|p| p.0);
        let (dy_lo, dy_hi) = fold(|p| p.1);
        if !dx_lo.is_finite() {
            let why = match self.y_scale {
                Scale::Log10 => "every value is NaN, infinite, outside x_range or not positive on a log axis",
                Scale::Linear => "every value is NaN, infinite or outside x_range",
            };
            return Err(nothing(why));
        }
        let x = match window {
            Some((lo, hi)) => {
                (self.x_scale.forward(lo).unwrap_or(dx_lo), self.x_scale.forward(hi).unwrap_or(dx_hi))
            }
            None => axis::display_range(dx_lo, dx_hi, self.x_scale, false),
        };
        let x = if self.x_scale == Scale::Linear && window.is_none() && dx_hi > dx_lo {
            // Time and frequency axes look best flush with the data, ending on
            // a tick when one is within 1 % (60 s sampled ends at 59.998 s).
            let step = axis::nice_step(dx_hi - dx_lo, X_TICKS);
            let snap = |v: f64, r: f64| if (r - v).abs() <= 0.01 * (dx_hi - dx_lo) { r } else { v };
            (snap(dx_lo, (dx_lo / step).floor() * step), snap(dx_hi, (dx_hi / step).ceil() * step))
        } else {
            x
        };
        let y = axis::display_range(dy_lo, dy_hi, self.y_scale, true);
        let columns = width_px.max(100) as usize;
        let series = self
            .series
            .iter()
            .zip(raw)
            .map(|(s, segs)| PreparedSeries {
                label: s.label.clone(),
                dense: segs.iter().map(Vec::len).sum::<usize>() * 2 > columns * 3,
                segments: segs
                    .into_iter()
                    .map(|seg| {
                        let clamped: Vec<(f64, f64)> =
                            seg.into_iter().map(|(px, py)| (px, py.clamp(y.0, y.1))).collect();
                        decimate_min_max(&clamped, x.0, x.1, columns)
                    })
                    .collect(),
            })
            .collect();
        Ok(PreparedLine {
            x,
            y,
            x_ticks: axis::ticks(x.0, x.1, self.x_scale, X_TICKS),
            y_ticks: axis::ticks(y.0, y.1, self.y_scale, Y_TICKS),
            series,
        })
    }

    /// Draws the prepared plot onto `area`. `joined`: draw each segment as
    /// one polyline (SVG) rather than as separate two-point lines (bitmap).
    pub(crate) fn draw<DB: DrawingBackend>(
        &self,
        p: &PreparedLine,
        area: &DrawingArea<DB, Shift>,
        joined: bool,
        err: &dyn Fn(String) -> ReportError,
    ) -> Result<(), ReportError> {
        let (xs, ys) = (self.x_scale, self.y_scale);
        let x_format = TickFormat::new(&p.x_ticks, xs);
        let y_format = TickFormat::new(&p.y_ticks, ys);
        let label_font = (font::FAMILY, style::LABEL_PX).into_font();
        let widest_y = p
            .y_ticks
            .major
            .iter()
            .map(|t| label_font.box_size(&y_format.label(*t)).map(|b| b.0).unwrap_or(40))
            .max()
            .unwrap_or(40);
        let y_area = widest_y + 12 + style::AXIS_DESC_PX + 16;
        let x_coord = AxisCoord::new(p.x, p.x_ticks.clone());
        let y_coord = AxisCoord::new(p.y, p.y_ticks.clone());
        let mut builder = ChartBuilder::on(area);
        builder.margin_top(8).margin_right(24).margin_left(8).margin_bottom(6);
        builder.x_label_area_size(style::LABEL_PX + style::AXIS_DESC_PX + 18).y_label_area_size(y_area);
        if !self.title.is_empty() {
            builder.caption(&self.title, (font::FAMILY, style::TITLE_PX));
        }
        let mut chart = builder.build_cartesian_2d(x_coord, y_coord).map_err(|e| err(e.to_string()))?;
        let x_fmt = |v: &f64| x_format.label(*v);
        let y_fmt = |v: &f64| y_format.label(*v);
        chart
            .configure_mesh()
            .x_desc(self.x_label.as_str())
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
        for (i, s) in p.series.iter().enumerate() {
            let width = if s.dense { style::DENSE_LINE_WIDTH } else { style::LINE_WIDTH };
            let line = ShapeStyle { color: style::color(i).to_rgba(), filled: false, stroke_width: width };
            let sample = ShapeStyle { stroke_width: style::LINE_WIDTH, ..line };
            let legend = move |(x, y): (i32, i32)| PathElement::new(vec![(x, y), (x + 22, y)], sample);
            if s.segments.is_empty() {
                chart
                    .draw_series(LineSeries::new(std::iter::empty::<(f64, f64)>(), line))
                    .map_err(|e| err(e.to_string()))?
                    .label(format!("{} (no data)", s.label))
                    .legend(legend);
                continue;
            }
            for (k, seg) in s.segments.iter().enumerate() {
                let anno = if seg.len() == 1 {
                    chart.draw_series(std::iter::once(Circle::new(seg[0], 2, line.filled())))
                } else if joined {
                    chart.draw_series(LineSeries::new(seg.iter().copied(), line))
                } else {
                    // plotters' bitmap backend draws wide polylines with
                    // unlimited miter joins: zig-zags (decimated noise) grow
                    // long spikes. Separate two-point lines have no joins.
                    chart.draw_series(seg.windows(2).map(|w| PathElement::new(vec![w[0], w[1]], line)))
                }
                .map_err(|e| err(e.to_string()))?;
                if k == 0 {
                    anno.label(s.label.as_str()).legend(legend);
                }
            }
        }
        if p.series.iter().any(|s| !s.label.is_empty()) {
            // Legend box size (entries, 22 px sample line, margins) as a
            // fraction of the plotting area.
            let (pw, ph) = chart.plotting_area().dim_in_pixel();
            let widest = p
                .series
                .iter()
                .map(|s| {
                    let text = if s.segments.is_empty() {
                        format!("{} (no data)", s.label)
                    } else {
                        s.label.clone()
                    };
                    label_font.box_size(&text).map(|b| b.0).unwrap_or(80)
                })
                .max()
                .unwrap_or(80);
            let entry_h = style::LABEL_PX + 6;
            let legend_px = (f64::from(widest + 22 + 40), f64::from(entry_h * p.series.len() as u32 + 30));
            let legend_frac = (legend_px.0 / f64::from(pw.max(1)), legend_px.1 / f64::from(ph.max(1)));
            chart
                .configure_series_labels()
                .position(legend_position(p, legend_frac))
                .margin(10)
                .background_style(WHITE.mix(0.88))
                .border_style(RGBColor(160, 160, 160))
                .label_font((font::FAMILY, style::LABEL_PX))
                .draw()
                .map_err(|e| err(e.to_string()))?;
        }
        Ok(())
    }
}

/// Where to put the legend: the candidate position (corners first, then
/// edge middles) whose box, of `box_frac` = (width, height) as fractions of the
/// plotting area, covers the fewest drawn points.
fn legend_position(p: &PreparedLine, box_frac: (f64, f64)) -> SeriesLabelPosition {
    use SeriesLabelPosition as L;
    let (w, h) = (p.x.1 - p.x.0, p.y.1 - p.y.0);
    let (bw, bh) = (box_frac.0.clamp(0.05, 1.0), box_frac.1.clamp(0.05, 1.0));
    let (right, top, mid_x, mid_y) = (1.0 - bw, 1.0 - bh, (1.0 - bw) / 2.0, (1.0 - bh) / 2.0);
    let candidates = [
        (L::UpperRight, right, top),
        (L::UpperLeft, 0.0, top),
        (L::LowerRight, right, 0.0),
        (L::LowerLeft, 0.0, 0.0),
        (L::MiddleRight, right, mid_y),
        (L::MiddleLeft, 0.0, mid_y),
        (L::UpperMiddle, mid_x, top),
        (L::LowerMiddle, mid_x, 0.0),
        (L::MiddleMiddle, mid_x, mid_y),
    ];
    let count = |fx: f64, fy: f64| {
        p.series
            .iter()
            .flat_map(|s| s.segments.iter().flatten())
            .filter(|(x, y)| {
                let (u, v) = ((x - p.x.0) / w, (y - p.y.0) / h);
                u >= fx - 0.02 && u <= fx + bw + 0.02 && v >= fy - 0.03 && v <= fy + bh + 0.03
            })
            .count()
    };
    let mut best = (L::UpperRight, usize::MAX);
    for (pos, fx, fy) in candidates {
        let n = count(fx, fy);
        if n < best.1 {
            best = (pos, n);
        }
        if n == 0 {
            break;
        }
    }
    best.0
}
