//! frfsweep: quarter-car suspension variants simulated in bulk and turned into
//! frequency response functions.
//!
//! - [`analytic`]: the exact FRF of the linear quarter car (state space and the paper's eq. 6).
//! - [`model`]: the physics (spring, damper, tire, equations of motion, static equilibrium).
//! - [`excitation`]: road inputs (sine, chirps, EUSAMA, ISO 8608).
//! - [`engine`]: CPU integration (RK4 over batches of variants): reference and SIMD block engines.
//! - `gpu`: the WGSL GPU engine and its op-for-op CPU f32 mirror (feature `gpu`, on by default).
//! - [`select`]: choosing the engine (`--engine auto|cpu|cpu-reference|gpu`), GPU fallback.
//! - [`observe`]: streaming observers (first harmonic, statistics, histograms).
//! - [`sweep`]: sweep files, variants and their expansion.
//! - [`plot`]: Bode plots, heat maps, line and scatter plots (PNG and SVG, embedded font; drawn
//!   with the feature `plot`, on by default; without it the figure types remain and draw nothing).
//! - [`spectral`]: windows, Welch PSD/CSD, H1/H2/coherence, streaming accumulators (scipy semantics).
//! - [`io`]: measured time histories (CSV, `.npy`) in and out.
//! - [`output`]: run directories, `.npy`, CSV and manifests, written atomically.
//! - [`study`]: the paper's studies (linear / bilinear fits, ablation, EUSAMA, optimisation, report).

pub mod analytic;
pub mod commands;
pub mod engine;
pub mod error;
pub mod excitation;
#[cfg(feature = "gpu")]
pub mod gpu;
pub mod io;
pub mod model;
pub mod observe;
pub mod output;
pub mod plot;
pub mod run;
pub mod select;
pub mod spectral;
pub mod study;
pub mod sweep;

pub use error::{Error, Result};
