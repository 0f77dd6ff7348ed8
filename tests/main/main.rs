//! The integration tests, one binary (issue 20): a module per area, all sharing one build and
//! one link instead of one ~100 MB binary each, and the helpers in `tests/common`,
//! `tests/gpu_support` and `tests/plot_support`. `cargo test --release --test main MODULE::`
//! runs one module (`block_engine::`, `gpu_parity::`, ...).
//!
//! Its tests run as parallel threads of one process, so none may change process-wide state.
//! Those that must stay binaries of their own, in `tests/`:
//! - `gpu_fallback.rs` points the Vulkan loader nowhere with `std::env::set_var` (no adapter
//!   may exist in its process, and no other thread may read the environment meanwhile);
//! - `gpu_memory.rs` and `optimize_memory.rs` install a counting `#[global_allocator]`
//!   (`tests/heap_support`) and measure the process's peak heap, which other tests would raise;
//! - `interrupt.rs` sets the process-wide stop and abandon flags (`run::request_abandon`),
//!   which would stop any other run in flight.
//!
//! The GPU and figure modules need their feature (`#[cfg]` below, not `required-features`);
//! `cpu_only` needs one of them off, so `cargo test --release --no-default-features` runs it.

// The helpers, shared with the binaries beside this one.
#[path = "../common/mod.rs"]
mod common;
#[cfg(feature = "gpu")]
#[path = "../gpu_support/mod.rs"]
mod gpu_support;
#[cfg(feature = "plot")]
#[path = "../plot_support/mod.rs"]
mod plot_support;

// One module per area.
mod analytic_frf;
mod analytic_modes;
mod analytic_validation;
mod block_engine;
#[cfg(feature = "plot")]
mod bode_bands;
mod cli;
mod compare_cli;
mod cpu_isa;
#[cfg(not(all(feature = "gpu", feature = "plot")))]
mod cpu_only;
mod design_pilot;
mod estimate_progress;
#[cfg(feature = "gpu")]
mod gpu_engine;
#[cfg(feature = "gpu")]
mod gpu_parity;
#[cfg(feature = "gpu")]
mod gpu_phase;
mod h1_random_error;
mod hostile_sweeps;
mod map_methods;
mod mat_files;
mod model_physics;
mod multisine_bla;
mod paper_phase1;
#[cfg(feature = "plot")]
mod plot_examples;
#[cfg(feature = "plot")]
mod plot_files;
#[cfg(feature = "plot")]
mod plot_text;
#[cfg(feature = "plot")]
mod report_browser;
mod run_flags;
mod run_integrity;
mod spectral_io;
mod spectral_scipy;
mod study_fit;
mod study_metrics;
mod study_report;
mod sweep_axes;
mod sweep_errors;
mod sweep_runs;
mod table_files;
