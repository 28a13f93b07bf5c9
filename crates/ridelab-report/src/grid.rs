//! Grids of line plots: `rows x cols` panels under one title (e.g. the PSDs of
//! seat heave, cab pitch and cab roll stacked, as in the paper's Fig. 5).

use serde::{Deserialize, Serialize};

use crate::LinePlot;

/// Several line plots arranged in a grid, filled row by row.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PlotGrid {
    /// Title drawn above all panels (may be empty).
    pub title: String,
    /// Number of panel rows (at least 1).
    pub rows: usize,
    /// Number of panel columns (at least 1).
    pub cols: usize,
    /// The panels, row by row; at most `rows * cols`, at least one. Missing
    /// trailing panels leave blank cells.
    pub panels: Vec<LinePlot>,
}

impl PlotGrid {
    /// A grid with one column, one row per panel.
    pub fn column(title: impl Into<String>, panels: Vec<LinePlot>) -> Self {
        PlotGrid { title: title.into(), rows: panels.len(), cols: 1, panels }
    }
}
