//! The exact integer phase on the device: a 600 s chirp's phase against f64.

use crate::gpu_support;

use frfsweep::gpu::phase::chirp_start;
use std::f64::consts::{PI, TAU};

fn wrap(a: f64) -> f64 {
    (a + PI).rem_euclid(TAU) - PI
}

#[test]
fn a_600_s_chirp_keeps_its_phase_within_1e_5_rad_on_the_gpu() {
    let Some(gpu) = gpu_support::engine() else {
        return;
    };
    // 64 chirps: 0-35 Hz starts, ±0.02-0.3 Hz/s rates (up and down), dt 1/4000 s (h = 1/8000 s)
    let h = 0.5 / 4000.0;
    let chirps: Vec<(f64, f64)> = (0..64)
        .map(|i| {
            let f0 = 35.0 * i as f64 / 63.0;
            let rate =
                (0.02 + 0.28 * ((i * 37) % 64) as f64 / 63.0) * if i % 3 == 0 { -1.0 } else { 1.0 };
            (f0, rate)
        })
        .collect();
    let starts: Vec<_> = chirps
        .iter()
        .map(|&(f0, r)| chirp_start(f0, r, 0.0, h, 0.0))
        .collect();
    // 20,000 half steps per dispatch (below llvmpipe's 65,535 loop iterations), 240 dispatches
    let per = 20_000u32;
    let dispatches = 240u32;
    let readings = gpu.probe_phases(&starts, per, dispatches).unwrap();
    assert_eq!(readings.len(), dispatches as usize);
    let mut worst: f64 = 0.0;
    let mut worst_sc: f64 = 0.0;
    for (d, row) in readings.iter().enumerate() {
        let j = (d as u64 + 1) * per as u64;
        let tau = j as f64 * h;
        for (&(f0, r), p) in chirps.iter().zip(row) {
            let cycles = f0 * tau + 0.5 * r * tau * tau;
            let exact = TAU * (cycles - cycles.floor());
            worst = worst.max(wrap(p.angle as f64 - exact).abs());
            assert!((-PI as f32..PI as f32).contains(&p.angle) || p.angle == PI as f32);
            worst_sc = worst_sc
                .max((p.sin as f64 - exact.sin()).abs())
                .max((p.cos as f64 - exact.cos()).abs());
        }
    }
    let tau_end = dispatches as f64 * per as f64 * h;
    assert!((tau_end - 600.0).abs() < 1e-9);
    eprintln!(
        "600 s chirps: worst phase error {worst:.2e} rad, worst sin/cos error {worst_sc:.2e}"
    );
    assert!(worst < 1e-5, "phase error {worst:e} rad");
    assert!(worst_sc < 1e-6, "sin/cos error {worst_sc:e}");
    // and the naive f32 phase 2π (f0 t + r t²/2) of an f32 t is far off: the test can fail
    let naive_worst = chirps
        .iter()
        .map(|&(f0, r)| {
            let t = 600.0f32;
            let naive = (TAU as f32) * (f0 as f32 * t + 0.5 * r as f32 * t * t);
            wrap(naive as f64 - TAU * (f0 * 600.0 + 0.5 * r * 360_000.0)).abs()
        })
        .fold(0.0, f64::max);
    assert!(
        naive_worst > 1e-2,
        "naive f32 phase error only {naive_worst:e}"
    );
}
