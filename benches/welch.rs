//! Welch CSD / H1 throughput on a 300,000-sample signal.
//!
//! Run: `cargo bench --bench welch -- --measurement-time 5`
//! Peer: `python3 benches/peers/scipy_csd.py` (same signal and options).
//!
//! Signal: `x` uniform noise in [-0.5, 0.5) from xorshift64 (seed below),
//! `y[n] = 0.9 y[n-1] + 0.1 x[n]`; `fs = 1000 Hz`.
//!
//! Options:
//! * `csd_hann4096`: Hann (periodic), nperseg 4096, noverlap 2048, nfft 4096,
//!   constant detrend, one-sided density, mean: scipy's `csd(x, y, fs,
//!   nperseg=4096)` (146 segments).
//! * `h1_hann4096`: the same options, `Pxx`, `Pyy`, `Pxy`, H1, H2, coherence.
//! * `tfestimate`: the MATLAB preset (symmetric Hamming, L = 66666,
//!   noverlap 33333, nfft 131072, no detrend, 8 segments), H1.
//! * `streaming_hann4096_chunk1000`: the `h1_hann4096` spectra through
//!   `StreamingWelch` in 1000-sample chunks.
//! * `multi4_hann4096`: one input, four outputs in one pass.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use frfsweep::spectral::{
    cross_spectra, csd, estimate_frf, tfestimate, StreamingWelch, WelchOptions,
};

const N: usize = 300_000;
const FS: f64 = 1000.0;

fn signals() -> (Vec<f64>, Vec<f64>) {
    let mut s: u64 = 0x2545_F491_4F6C_DD1D;
    let x: Vec<f64> = (0..N)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
        .collect();
    let mut prev = 0.0;
    let y = x
        .iter()
        .map(|v| {
            prev = 0.9 * prev + 0.1 * v;
            prev
        })
        .collect();
    (x, y)
}

fn bench(c: &mut Criterion) {
    let (x, y) = signals();
    let opts = WelchOptions::scipy(FS, 4096);
    let ys4: Vec<Vec<f64>> = (1..=4)
        .map(|k| y.iter().map(|v| v * k as f64).collect())
        .collect();

    let mut g = c.benchmark_group("welch_300k");
    g.throughput(Throughput::Elements(N as u64));
    g.sample_size(20).warm_up_time(Duration::from_secs(1));

    g.bench_function("csd_hann4096", |b| {
        b.iter(|| csd(black_box(&x), black_box(&y), &opts).unwrap())
    });
    g.bench_function("h1_hann4096", |b| {
        b.iter(|| estimate_frf(black_box(&x), black_box(&y), &opts).unwrap())
    });
    g.bench_function("tfestimate", |b| {
        b.iter(|| tfestimate(black_box(&x), black_box(&y), FS).unwrap())
    });
    g.bench_function("streaming_hann4096_chunk1000", |b| {
        b.iter(|| {
            let mut s = StreamingWelch::new(opts.clone(), 1).unwrap();
            for (xc, yc) in x.chunks(1000).zip(y.chunks(1000)) {
                s.push(black_box(xc), &[black_box(yc)]).unwrap();
            }
            s.finish().unwrap()
        })
    });
    g.bench_function("multi4_hann4096", |b| {
        b.iter(|| cross_spectra(black_box(&x), black_box(&ys4), &opts).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
