//! The drawing functions of a build without the `plot` feature: the same signatures as the
//! real ones, each a [`PlotError::Disabled`] error naming the file it would have written.

use std::path::PathBuf;

use super::{BodePlot, HeatMap, LinePlot, Output, PlotError, ScatterPlot};

fn disabled(out: impl Into<Output>) -> Result<Vec<PathBuf>, PlotError> {
    Err(PlotError::Disabled {
        path: out.into().stem,
    })
}

/// Draws nothing: this build has no `plot` feature.
pub fn bode(out: impl Into<Output>, _plot: &BodePlot) -> Result<Vec<PathBuf>, PlotError> {
    disabled(out)
}

/// Draws nothing: this build has no `plot` feature.
pub fn heatmap(out: impl Into<Output>, _map: &HeatMap) -> Result<Vec<PathBuf>, PlotError> {
    disabled(out)
}

/// Draws nothing: this build has no `plot` feature.
pub fn lines(out: impl Into<Output>, _plot: &LinePlot) -> Result<Vec<PathBuf>, PlotError> {
    disabled(out)
}

/// Draws nothing: this build has no `plot` feature.
pub fn scatter(out: impl Into<Output>, _plot: &ScatterPlot) -> Result<Vec<PathBuf>, PlotError> {
    disabled(out)
}
