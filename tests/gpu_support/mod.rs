//! Shared helpers of the GPU tests: one engine per test binary, and the skip/require rule.
//!
//! Without an adapter a GPU test prints why and passes (skips); with `FRFSWEEP_REQUIRE_GPU=1`
//! (CI) it fails instead, so a CI machine that lost its driver cannot pass silently.

use frfsweep::gpu::GpuEngine;
use std::sync::OnceLock;

/// Gives the software driver a private runtime directory when none is set (it complains
/// otherwise). Called before any wgpu use.
pub fn prepare_env() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
            let dir = std::env::temp_dir().join(format!("frfsweep-xdg-{}", std::process::id()));
            let _ = std::fs::create_dir_all(&dir);
            #[cfg(unix)]
            {
                use std::os::unix::fs::PermissionsExt;
                let _ = std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700));
            }
            // SAFETY of the process environment: set once, before any thread reads it for wgpu
            std::env::set_var("XDG_RUNTIME_DIR", &dir);
        }
    });
}

/// Whether CI demands a GPU adapter (`FRFSWEEP_REQUIRE_GPU=1`).
pub fn gpu_required() -> bool {
    std::env::var("FRFSWEEP_REQUIRE_GPU").is_ok_and(|v| v == "1")
}

/// The shared engine, or `None` (skip) when there is no adapter and none is required.
pub fn engine() -> Option<&'static GpuEngine> {
    static ENGINE: OnceLock<Result<GpuEngine, String>> = OnceLock::new();
    prepare_env();
    match ENGINE.get_or_init(|| GpuEngine::new().map_err(|e| e.to_string())) {
        Ok(e) => Some(e),
        Err(why) => {
            if gpu_required() {
                panic!("FRFSWEEP_REQUIRE_GPU=1 but no GPU engine: {why}");
            }
            eprintln!("SKIP: no GPU adapter ({why}); set FRFSWEEP_REQUIRE_GPU=1 to fail instead");
            None
        }
    }
}

/// Whether the engine runs on Mesa's llvmpipe (software rasteriser: the loop limit applies).
pub fn is_llvmpipe(e: &GpuEngine) -> bool {
    e.adapter().name.contains("llvmpipe")
}

/// Median of a slice (NaN-free), 0 when empty.
pub fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}
