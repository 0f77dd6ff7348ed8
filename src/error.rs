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
    /// The batch in flight was abandoned ([`crate::engine::progress::abandon`]): its results
    /// are partial and never written. The runner turns this into [`Error::Interrupted`].
    #[error("the batch in flight was abandoned (interrupted)")]
    Abandoned,
    /// The GPU engine: no adapter, a lost device, a failed map, a truncated dispatch, or a
    /// feature the shader does not support (the message says which).
    #[error("GPU: {0}")]
    Gpu(String),
    /// Something this build leaves out: a Cargo feature (`gpu`, `plot`) that was off when it
    /// was compiled (`cargo build --no-default-features`).
    #[error("{what}: this frfsweep was built without the `{feature}` feature; rebuild with default features")]
    FeatureMissing {
        /// What asked for it, e.g. `--engine gpu`.
        what: String,
        /// The Cargo feature.
        feature: &'static str,
    },
    /// A command-line option with a value the command cannot use (the message names the flag).
    #[error("{option}: {reason}")]
    InvalidOption {
        /// The flag, e.g. `--rtol`.
        option: String,
        /// What is wrong and what would be right.
        reason: String,
    },
    /// Another frfsweep process holds the run directory's lock (`frfsweep.lock`, a kernel
    /// `flock` released when its holder exits, SIGKILL included).
    #[error("{dir}: in use by another frfsweep process ({holder}); wait for it to finish or give another --out", dir = dir.display())]
    Locked {
        /// The run directory.
        dir: PathBuf,
        /// `pid N` from the lock file, or why it is unknown.
        holder: String,
    },
    /// A batch file that fails verification (size, CRC-32, order, shape): `--resume`
    /// recomputes it, `merge` stops on it.
    #[error("{path}: bad batch file: {reason}", path = path.display())]
    BadBatch {
        /// The batch file.
        path: PathBuf,
        /// What failed.
        reason: String,
    },
    /// Batches of one run computed, or about to be computed, on engines whose results do not
    /// mix (another engine family or another precision).
    #[error("{context}: {recorded} and {now} do not mix in one run ({why}); {hint}")]
    EngineMismatch {
        /// Which directory and operation (`DIR: cannot resume`).
        context: String,
        /// The engine recorded for the directory's batches.
        recorded: String,
        /// The other engine.
        now: String,
        /// Which part differs (precision or engine family).
        why: String,
        /// What to do instead.
        hint: String,
    },
    /// An output directory that holds an earlier run, given without `--resume` or
    /// `--overwrite`.
    #[error("{dir}: holds an earlier frfsweep run ({found}); `--resume` continues it, `--overwrite` replaces it", dir = dir.display())]
    ReusedOutput {
        /// The directory.
        dir: PathBuf,
        /// Some of the earlier run's files.
        found: String,
    },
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
