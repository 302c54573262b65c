//! The crate's error type.

use std::path::PathBuf;

/// Everything that can go wrong while drawing or writing a figure. Data errors name the figure
/// (by its title), the offending field and position, and the value.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlotError {
    /// A field that must hold data is empty.
    #[error("figure {figure:?}: {what} is empty")]
    Empty {
        /// The figure's title.
        figure: String,
        /// The empty field.
        what: String,
    },
    /// A value is NaN or infinite.
    #[error("figure {figure:?}: {what} is {value}")]
    NonFinite {
        /// The figure's title.
        figure: String,
        /// Field and position, e.g. `points row 3 column 1`.
        what: String,
        /// The value.
        value: f64,
    },
    /// A value cannot go on a logarithmic axis.
    #[error("figure {figure:?}: {what} is {value}, but its axis is logarithmic (needs > 0)")]
    NotPositive {
        /// The figure's title.
        figure: String,
        /// Field and position.
        what: String,
        /// The value.
        value: f64,
    },
    /// A requested dimension is beyond the data's columns.
    #[error("figure {figure:?}: {what} asks for dimension {dim}, but the data have {dims} (0-based)")]
    Dimension {
        /// The figure's title.
        figure: String,
        /// Where the dimension was requested.
        what: String,
        /// The requested 0-based dimension.
        dim: usize,
        /// The number of columns.
        dims: usize,
    },
    /// Two fields that must agree in length do not.
    #[error("figure {figure:?}: {what} has {actual} entries, expected {expected}")]
    Length {
        /// The figure's title.
        figure: String,
        /// The field.
        what: String,
        /// Expected length.
        expected: usize,
        /// Actual length.
        actual: usize,
    },
    /// A graph figure's edges form a cycle (a layered drawing needs a DAG).
    #[error("figure {figure:?}: the edges form a cycle; a layered drawing needs an acyclic graph")]
    Cycle {
        /// The figure's title.
        figure: String,
    },
    /// The image size is out of range.
    #[error("figure {figure:?}: size {width}x{height} is out of range (64 to 8192 pixels a side)")]
    Size {
        /// The figure's title.
        figure: String,
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
    },
    /// plotters failed while drawing.
    #[error("figure {figure:?}: drawing failed: {message}")]
    Draw {
        /// The figure's title.
        figure: String,
        /// plotters' message.
        message: String,
    },
    /// The bundled font could not be registered.
    #[error("the bundled DejaVu Sans font could not be registered with plotters")]
    Font,
    /// The PNG encoder failed.
    #[error("encoding PNG failed: {message}")]
    Encode {
        /// The encoder's message.
        message: String,
    },
    /// The path's extension names no format this crate writes.
    #[error("cannot tell the format of {path} (expected a .png or .svg extension)")]
    UnknownExtension {
        /// The path.
        path: PathBuf,
    },
    /// Writing a file failed.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
}
