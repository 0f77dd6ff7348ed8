//! Without an adapter: `auto` falls back to the CPU with a notice, `gpu` is a clean error.
//!
//! The Vulkan backend alone is allowed (`WGPU_BACKEND=vulkan`) and its driver list points
//! nowhere (`VK_DRIVER_FILES`), so no adapter exists. The variables are set before any wgpu use,
//! in this binary's only test, so no other thread reads the environment meanwhile.
//!
//! A binary of its own, not a module of `tests/main`: `std::env::set_var` changes the whole
//! process, whose other tests would lose their adapter (or read the environment while it is
//! written).

// The helpers of `tests/main`, of which this test uses one.
#[allow(dead_code)]
mod gpu_support;

use frfsweep::engine::Precision;
use frfsweep::gpu::GpuEngine;
use frfsweep::select::{select, EngineChoice};
use std::time::Instant;

#[test]
fn without_an_adapter_auto_runs_on_the_cpu_and_gpu_is_an_error() {
    gpu_support::prepare_env();
    std::env::set_var("WGPU_BACKEND", "vulkan");
    std::env::set_var("VK_DRIVER_FILES", "/nonexistent/frfsweep-no-driver.json");
    std::env::set_var("VK_ICD_FILENAMES", "/nonexistent/frfsweep-no-driver.json");
    let t = Instant::now();
    let err = GpuEngine::new().unwrap_err().to_string();
    assert!(err.contains("no GPU adapter"), "{err}");
    assert!(
        t.elapsed().as_secs() < 30,
        "adapter request took {:?}",
        t.elapsed()
    );
    let err = select(EngineChoice::Gpu, Precision::F64)
        .err()
        .expect("gpu without adapter")
        .to_string();
    assert!(err.starts_with("GPU: no GPU adapter"), "{err}");
    let (e, notice) = select(EngineChoice::Auto, Precision::F64).unwrap();
    assert!(e.name().starts_with("block-f64-"), "{}", e.name());
    assert!(
        notice.starts_with(&format!("engine: {} (auto: no GPU adapter", e.name())),
        "{notice}"
    );
    assert!(!notice.contains('\n'));
    let (e, _) = select(EngineChoice::Auto, Precision::F32).unwrap();
    assert!(e.name().starts_with("block-f32-"), "{}", e.name());
    assert!(frfsweep::gpu::list_adapters().is_empty());
}
