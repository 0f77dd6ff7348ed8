//! The library's error type. Every message names the field (and the sweep-file line where there
//! is one) so a user can fix the input without reading code.

use std::path::PathBuf;

/// Everything that can go wrong in frfsweep.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A sweep file that does not parse or does not fit the format.
    #[error("{file}: {message}")]
    SpecSyntax {
        /// The sweep file.
        file: String,
        /// The parser's message (it carries line and column).
        message: String,
    },
    /// A value that parses but is not physical or not consistent.
    #[error("{file}{line}: `{field}`: {reason}", line = line.map(|l| format!(":{l}")).unwrap_or_default())]
    InvalidParameter {
        /// The sweep file (or `<built-in>`).
        file: String,
        /// 1-based line of the field in the file, where known.
        line: Option<usize>,
        /// Dotted field name, e.g. `vehicle.sprung_mass`.
        field: String,
        /// What is wrong and what would be right.
        reason: String,
    },
    /// A time step RK4 cannot integrate stably.
    #[error("{file}{line}: `integration.dt` = {dt} s is unstable: the stiffest mode ({what}) has |λ| = {lambda:.1} rad/s, RK4 needs dt < {limit:.3e} s (|λ| dt < {margin})", line = line.map(|l| format!(":{l}")).unwrap_or_default())]
    UnstableTimeStep {
        /// The sweep file.
        file: String,
        /// Line of `dt`.
        line: Option<usize>,
        /// The time step (s).
        dt: f64,
        /// Largest eigenvalue magnitude (rad/s).
        lambda: f64,
        /// Largest stable dt (s).
        limit: f64,
        /// The |λ| dt bound used.
        margin: f64,
        /// Which configuration gave the stiffest mode.
        what: String,
    },
    /// Every variant of a run diverged: nothing to write but the divergence times.
    #[error("{file}{line}: `integration.dt`: all {variants} variants diverged (the first at t = {first:.4} s, the last at {last:.4} s), so there is nothing to plot or compare: dt = {dt} s is below the linear stability limit {limit:.3e} s that `check` tests, so the motion reached a stiffer state than the one checked (a progressive bump stop or hard limit far from static equilibrium, a very large excitation); lower integration.dt or soften the stop", line = line.map(|l| format!(":{l}")).unwrap_or_default())]
    AllDiverged {
        /// The sweep file.
        file: String,
        /// Line of `dt`.
        line: Option<usize>,
        /// Variants run.
        variants: usize,
        /// Earliest divergence time (s).
        first: f64,
        /// Latest divergence time (s).
        last: f64,
        /// The time step (s).
        dt: f64,
        /// The stability limit the check applied (s).
        limit: f64,
    },
    /// The physics cannot be set up.
    #[error(transparent)]
    Model(#[from] crate::model::ModelError),
    /// Reading or writing a file.
    #[error("{path}: {source}")]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The system error.
        source: std::io::Error,
    },
    /// Spectral estimation.
    #[error(transparent)]
    Spectral(#[from] crate::spectral::SpectralError),
    /// Reading measured time histories.
    #[error(transparent)]
    Timeseries(#[from] crate::io::TimeseriesError),
    /// The linear model.
    #[error(transparent)]
    Analytic(#[from] crate::analytic::AnalyticError),
    /// Drawing or writing a figure.
    #[error(transparent)]
    Plot(#[from] crate::plot::PlotError),
    /// The run was asked to stop (Ctrl-C) and stopped after a finished batch.
    #[error("interrupted: {done} of {total} batches are finished in {dir}; `frfsweep run FILE --resume --out {dir}` continues", dir = dir.display())]
    Interrupted {
        /// The run directory.
        dir: PathBuf,
        /// Batches finished.
        done: usize,
        /// Batches of this run (or shard).
        total: usize,
    },
    /// The GPU engine: no adapter, a lost device, a failed map, a truncated dispatch, or a
    /// feature the shader does not support (the message says which).
    #[error("GPU: {0}")]
    Gpu(String),
    /// Anything else with a message.
    #[error("{0}")]
    Other(String),
}

impl Error {
    /// Wraps an I/O error with its path.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }
}

/// Result with [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
