//! Shared look of all figures: colours, font sizes and pixel sizes.

use plotters::style::RGBColor;

/// Series and bar-group colours, in order (the "tab10" palette: distinct,
/// colour-blind-friendlier than pure hues, readable on white).
pub const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// The colour of the `i`-th series or group (cycles after ten).
pub fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// Font size of a plot or figure title, in pixels.
pub const TITLE_PX: u32 = 20;
/// Font size of axis descriptions, in pixels.
pub const AXIS_DESC_PX: u32 = 16;
/// Font size of tick labels, legend entries and bar values, in pixels.
pub const LABEL_PX: u32 = 14;
/// Stroke width of data lines, in pixels.
pub const LINE_WIDTH: u32 = 2;
/// Stroke width of lines with more points than pixels (time histories), in
/// pixels.
pub const DENSE_LINE_WIDTH: u32 = 1;
/// Light grid lines.
pub const GRID_LIGHT: RGBColor = RGBColor(238, 238, 238);
/// Labelled grid lines.
pub const GRID_BOLD: RGBColor = RGBColor(200, 200, 200);

/// Size of a single line plot or bar chart, in pixels (width, height).
pub const SINGLE_SIZE: (u32, u32) = (960, 560);
/// Height of one row of a grid of panels, in pixels.
pub const GRID_ROW_PX: u32 = 340;
/// Width of one column of a grid with several columns, in pixels (a grid
/// with one column uses the width of [`SINGLE_SIZE`]).
pub const GRID_COL_PX: u32 = 640;
/// Height reserved for the title of a grid, in pixels.
pub const GRID_TITLE_PX: u32 = 44;
