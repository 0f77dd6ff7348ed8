//! What bounds the block engine on this machine: the 512-bit FMA pipes of one core.
//!
//! Two loops of `N` fused multiply-adds on `zmm` registers (8 f64 lanes): one dependent chain
//! (each FMA waits for the previous: the time per FMA is its latency, 4 cycles on every
//! AVX-512 Intel core, so it gives the clock), and 16 independent chains (the time per FMA
//! is the issue rate of the FMA pipes). `latency / rate / 4` is the number of `zmm` FMAs the
//! core issues per cycle: 2 on cores with two 512-bit FMA units, 1 with one. The block
//! kernel's multiplies, adds and FMAs all go to those units, so this bounds its throughput:
//! `FMA/cycle × clock × 8 lanes / (FMA-class operations per lane-chunk step)`
//! (`docs/cpu-engine.md`). Run: `cargo bench --bench fma_ports` (x86-64 with AVX-512 only;
//! elsewhere it measures nothing).

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;
use std::time::Duration;

/// FMAs per iteration.
const N: u64 = 1 << 20;

#[cfg(target_arch = "x86_64")]
mod zmm {
    use std::arch::x86_64::*;

    /// `N` dependent FMAs.
    ///
    /// # Safety
    /// The CPU has AVX-512F (checked by the caller).
    #[target_feature(enable = "avx512f,fma")]
    pub unsafe fn chain(n: u64, b: f64, c: f64) -> f64 {
        let (b, c) = (_mm512_set1_pd(b), _mm512_set1_pd(c));
        let mut a = _mm512_set1_pd(1.0);
        for _ in 0..n {
            a = _mm512_fmadd_pd(a, b, c);
        }
        _mm512_reduce_add_pd(a)
    }

    /// `N` FMAs in 16 independent chains.
    ///
    /// # Safety
    /// The CPU has AVX-512F (checked by the caller).
    #[target_feature(enable = "avx512f,fma")]
    pub unsafe fn chains16(n: u64, b: f64, c: f64) -> f64 {
        let (b, c) = (_mm512_set1_pd(b), _mm512_set1_pd(c));
        let mut a = [_mm512_set1_pd(1.0); 16];
        for _ in 0..n / 16 {
            for x in &mut a {
                *x = _mm512_fmadd_pd(*x, b, c);
            }
        }
        a.iter().map(|&x| _mm512_reduce_add_pd(x)).sum()
    }
}

fn fma_ports(c: &mut Criterion) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx512f") && std::arch::is_x86_feature_detected!("fma")
    {
        let mut g = c.benchmark_group("fma_ports");
        g.sample_size(10)
            .warm_up_time(Duration::from_millis(500))
            .measurement_time(Duration::from_secs(2))
            .throughput(Throughput::Elements(N));
        let (b, k) = (black_box(0.999_999), black_box(1e-9));
        g.bench_function("zmm_fma_dependent_chain", |i| {
            // SAFETY: AVX-512F and FMA are present (checked above).
            i.iter(|| unsafe { zmm::chain(black_box(N), black_box(b), black_box(k)) })
        });
        g.bench_function("zmm_fma_16_independent_chains", |i| {
            // SAFETY: as above.
            i.iter(|| unsafe { zmm::chains16(black_box(N), black_box(b), black_box(k)) })
        });
        g.finish();
    }
    let _ = c;
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = fma_ports
}
criterion_main!(benches);
