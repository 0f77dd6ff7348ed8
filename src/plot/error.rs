//! Error types of the plotting module.

use std::path::{Path, PathBuf};

#[cfg(feature = "plot")]
use plotters::drawing::DrawingAreaErrorKind;

/// Why a figure could not be drawn, independent of where it was going to be
/// written. Returned by `Figure::draw` when drawing
/// onto a caller-supplied area; `save` and the convenience
/// functions turn it into a [`PlotError`] that names the output file.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum DrawError {
    /// The input holds nothing plottable: no series, or only NaN / infinite
    /// values (or only non-positive values on a logarithmic axis).
    #[error("no finite data to plot: {0}")]
    NoData(String),
    /// The input is inconsistent (mismatched lengths, unsorted axis values,
    /// out-of-range indices, ...).
    #[error("invalid plot input: {0}")]
    InvalidInput(String),
    /// The embedded font could not be registered with plotters.
    #[error("font registration failed: {0}")]
    Font(String),
    /// The plotters backend reported an error while drawing.
    #[error("drawing failed: {0}")]
    Backend(String),
}

#[cfg(feature = "plot")]
impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for DrawError {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        DrawError::Backend(e.to_string())
    }
}

impl DrawError {
    /// Attaches the output path this drawing was meant for.
    pub fn at(self, path: impl AsRef<Path>) -> PlotError {
        PlotError::Draw {
            path: path.as_ref().to_path_buf(),
            source: self,
        }
    }
}

/// Error of the file-writing plot functions; every variant names the output
/// file it concerns.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The figure could not be drawn (bad or empty input, backend failure).
    #[error("plot {}: {source}", .path.display())]
    Draw {
        /// Output file the figure was meant for.
        path: PathBuf,
        /// What went wrong.
        source: DrawError,
    },
    /// The rendered bitmap could not be encoded as PNG.
    #[error("plot {}: PNG encoding failed: {message}", .path.display())]
    Encode {
        /// Output file.
        path: PathBuf,
        /// Encoder message.
        message: String,
    },
    /// Creating, writing or renaming a file failed.
    #[error("plot {}: {source}", .path.display())]
    Io {
        /// File (or directory) the operation concerned.
        path: PathBuf,
        /// Underlying I/O error.
        source: std::io::Error,
    },
    /// This build has no `plot` feature (`cargo build --no-default-features`): nothing is
    /// drawn.
    #[error("plot {}: this frfsweep was built without the `plot` feature; rebuild with default features", .path.display())]
    Disabled {
        /// The output path stem.
        path: PathBuf,
    },
    /// No output format was requested.
    #[error("plot {}: no output format requested", .path.display())]
    NoFormats {
        /// The output path stem.
        path: PathBuf,
    },
}

impl PlotError {
    /// The output file (or stem) this error concerns.
    pub fn path(&self) -> &Path {
        match self {
            PlotError::Draw { path, .. }
            | PlotError::Encode { path, .. }
            | PlotError::Io { path, .. }
            | PlotError::NoFormats { path }
            | PlotError::Disabled { path } => path,
        }
    }

    /// The drawing error behind this error, if it is one.
    pub fn draw_error(&self) -> Option<&DrawError> {
        match self {
            PlotError::Draw { source, .. } => Some(source),
            _ => None,
        }
    }
}
