//! Plots for suspension engineers: Bode (gain/phase) plots, gain heat maps
//! over amplitude × frequency, x-y line plots and Pareto-style scatter plots.
//!
//! Every plot is a plain data struct implementing [`Figure`]. The functions
//! [`bode`], [`heatmap`], [`lines`] and [`scatter`] write it as PNG and SVG
//! next to a path stem (`out/gain` → `out/gain.png`, `out/gain.svg`); [`save`]
//! takes an [`Output`] with an explicit format list and pixel size. Files are
//! rendered in memory first and written atomically (`<file>.tmp`, then
//! rename), so a failed plot leaves no partial file behind.
//!
//! Drawing needs the `plot` feature (on by default; [`ENABLED`] says whether this build has
//! it). Without it the data structs, [`Format`], [`Output`] and the functions remain, so that
//! the code choosing figures compiles unchanged, but the functions draw nothing: they return
//! [`PlotError::Disabled`]. Writers check [`ENABLED`] first and skip their figures with a
//! printed line and a note in their manifest.
//!
//! PNG text uses the embedded DejaVu Sans through plotters' pure-Rust
//! `ab_glyph` renderer ([`font`]); no system font library is needed.
//!
//! Input rules shared by all plots: NaN or infinite values (and non-positive
//! ones on logarithmic axes) are skipped, breaking lines where they occur;
//! input with nothing left to draw is a [`DrawError::NoData`] error;
//! inconsistent input (mismatched lengths, ...) is a
//! [`DrawError::InvalidInput`] error. Nothing panics on bad data.
//!
//! ```no_run
//! use frfsweep::plot::{bode, BodePlot, LineStyle, Series};
//! let f: Vec<f64> = (1..=200).map(|i| 0.1 * i as f64).collect();
//! let gain: Vec<f64> = f.iter().map(|f| 1.0 / (1.0 + (f / 1.5).powi(2))).collect();
//! bode("out/transmissibility", &BodePlot {
//!     title: "Body transmissibility".into(),
//!     gain_label: "|z_s / z_r| [-]".into(),
//!     series: vec![Series::new("analytic", f, gain).style(LineStyle::Dashed)],
//!     ..BodePlot::default()
//! })?;
//! # Ok::<(), frfsweep::plot::PlotError>(())
//! ```

mod data;
mod error;
mod format;

pub use data::{
    Band, BodePlot, HeatMap, LinePlot, LineStyle, Outline, ScatterPlot, Series, XySeries, YBand,
    DEFAULT_SIZE,
};
pub use error::{DrawError, PlotError};
pub use format::{Format, Output};

/// Whether this build draws figures (the `plot` feature).
pub const ENABLED: bool = cfg!(feature = "plot");

#[cfg(feature = "plot")]
mod render;
#[cfg(feature = "plot")]
pub use render::{
    bode, font, heatmap, lines, render_rgb, render_svg, save, scatter, series_color, viridis,
    viridis_rgb, Figure, PALETTE,
};

#[cfg(not(feature = "plot"))]
mod disabled;
#[cfg(not(feature = "plot"))]
pub use disabled::{bode, heatmap, lines, scatter};

/// Why figures are missing from a build without the `plot` feature.
pub const SKIPPED_REASON: &str =
    "this frfsweep was built without the `plot` feature; rebuild with default features for figures";

/// The figures in `formats` that this build cannot draw: `None` with the `plot` feature or
/// when no figure format is asked for, else the line a writer prints (once, on stderr) and
/// records in its manifest as `figures_skipped`: which formats, and why.
pub fn skipped(formats: &[Format]) -> Option<String> {
    if ENABLED || formats.is_empty() {
        return None;
    }
    let names: Vec<&str> = formats.iter().map(|f| f.extension()).collect();
    Some(format!(
        "figures ({}) skipped: {SKIPPED_REASON}",
        names.join(", ")
    ))
}
