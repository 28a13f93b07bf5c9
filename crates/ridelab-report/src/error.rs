//! The crate's error type.

use std::path::PathBuf;

/// Everything that can go wrong while rendering a figure or writing a report.
///
/// Each variant names the figure (by file stem) or the file involved, so that a
/// message alone tells the reader where to look.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A series has no points at all.
    #[error("figure `{figure}`: series `{series}` is empty (no points)")]
    EmptySeries {
        /// File stem of the figure.
        figure: String,
        /// Label of the empty series.
        series: String,
    },
    /// A series has different numbers of x and y values.
    #[error("figure `{figure}`: series `{series}` has {x_len} x values but {y_len} y values")]
    LengthMismatch {
        /// File stem of the figure.
        figure: String,
        /// Label of the series.
        series: String,
        /// Number of x values.
        x_len: usize,
        /// Number of y values.
        y_len: usize,
    },
    /// A plot, or a panel of a grid, has nothing that can be drawn (no series,
    /// or only NaN/infinite values, or only non-positive values on a log axis).
    #[error("figure `{figure}`: plot `{plot}` has no drawable point ({why})")]
    NothingToDraw {
        /// File stem of the figure.
        figure: String,
        /// Title of the plot or panel.
        plot: String,
        /// Why nothing is drawable.
        why: String,
    },
    /// The figure description is inconsistent (e.g. a bar group with the wrong
    /// number of values, a grid with too few panels, an invalid range or stem).
    #[error("figure `{figure}`: {message}")]
    InvalidFigure {
        /// File stem of the figure.
        figure: String,
        /// What is wrong.
        message: String,
    },
    /// The drawing library failed.
    #[error("figure `{figure}`: drawing the {backend} failed: {message}")]
    Draw {
        /// File stem of the figure.
        figure: String,
        /// "SVG" or "PNG".
        backend: &'static str,
        /// The library's message.
        message: String,
    },
    /// The shipped font could not be loaded.
    #[error("the shipped font (assets/DejaVuSans.ttf) could not be registered with plotters")]
    Font,
    /// PNG encoding failed.
    #[error("encoding PNG `{}`: {source}", path.display())]
    PngEncode {
        /// The PNG file being written.
        path: PathBuf,
        /// The encoder's error.
        #[source]
        source: png::EncodingError,
    },
    /// Writing a file (or its temporary sibling, or the rename) failed.
    #[error("writing `{}`: {source}", path.display())]
    Io {
        /// The file that was being written.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
}
