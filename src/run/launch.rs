//! What `frfsweep run` does before it integrates, as a library call shared by the command line
//! and the Python package: choose the engine (`--engine`), take its batch size unless one is
//! given, and refuse a file beyond the soft limits of `check` (memory, RK4 steps in all) unless
//! `allow_large`.

use crate::engine::Engine;
use crate::error::Result;
use crate::select::EngineChoice;
use crate::sweep::budget;
use crate::sweep::SweepFile;

/// An engine ready to run a file.
pub struct Launch {
    /// The engine chosen.
    pub engine: Box<dyn Engine>,
    /// One line saying which engine and why (the CLI prints it unless `--quiet`).
    pub notice: String,
    /// Variants per batch: the one asked for, else the engine's preferred size.
    pub batch_size: usize,
}

/// Chooses the engine for `file` and checks the run against the soft limits (see the module
/// docs); `batch_size` `None` takes the engine's.
pub fn prepare(
    file: &SweepFile,
    choice: EngineChoice,
    batch_size: Option<usize>,
    allow_large: bool,
) -> Result<Launch> {
    let (engine, notice) = crate::select::select(choice, file.spec.integration.precision)?;
    let batch_size = batch_size.unwrap_or_else(|| engine.preferred_batch_size());
    budget::estimate(file, batch_size, rayon::current_num_threads())?
        .refuse(file, &budget::Limits::here(allow_large))?;
    Ok(Launch {
        engine,
        notice,
        batch_size,
    })
}
