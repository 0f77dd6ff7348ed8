//! From the device's accumulator words to a [`VariantResult`], in f64: the compensated pairs
//! the kernel folds each dispatch's f32 partial sums into ([`fold_chunk`] is the same fold on
//! the CPU, for the mirror) are read once per batch, the first-harmonic Gram
//! matrix is computed on the host in closed form (it depends only on the sample times), and the
//! total tire force `W + ΔF_t` is derived from `ΔF_t` exactly. Welch spectra are accumulated
//! here too: each chunk's decimated samples stream into the same [`SpectralObserver`] the CPU
//! engines use and are dropped, so memory depends on the variants, not on the simulated
//! seconds. Shared by the GPU engine and the CPU mirror, so both take the same path from the
//! same words.

use super::layout::*;
use crate::engine::{Job, Outcome, VariantResult};
use crate::model::ResponseSample;
use crate::observe::{
    ChannelStats, FirstHarmonic, Histogram, Observer, Observers, Recorder, SpectralObserver, Stats,
};
use crate::{Error, Result};
use std::f64::consts::{PI, TAU};

/// Index in [`crate::model::Response::ALL`] of the device's statistics channel `k` (the
/// responses but the total tire force, which is derived).
pub const STAT_RESPONSE: [usize; 7] = [0, 1, 2, 3, 4, 5, 7];
/// Index of the total tire force in [`crate::model::Response::ALL`].
const TOTAL_TIRE: usize = 6;
/// Device channel of the dynamic tire force.
const DEV_TIRE: usize = 6;

/// One dispatch's partial sums of one variant, as the kernel keeps them in private memory
/// (f32), before [`fold_chunk`] adds them to the batch's accumulator words.
#[derive(Debug, Clone, PartialEq)]
pub struct ChunkPartial {
    /// Steps done at the end of the dispatch (in all).
    pub steps: u32,
    /// [`STATUS_DIVERGED`], [`STATUS_CUT`] or 0.
    pub status: u32,
    /// Samples of the dispatch.
    pub samples: u32,
    /// Samples with the tire off the road.
    pub lifted: u32,
    /// Samples on the bump stop or hard limit.
    pub bump: u32,
    /// Minima of the 7 statistics channels.
    pub min: [f32; 7],
    /// Maxima.
    pub max: [f32; 7],
    /// Sums.
    pub sum: [f32; 7],
    /// Sums of squares.
    pub sq: [f32; 7],
    /// Projections, basis function-major (`NB × CHANNELS`); empty without a fit.
    pub proj: Vec<f32>,
}

/// `hi + lo += x` as the kernel's `fold_sum` (two-sum in f32); `(x, 0)` on the first dispatch.
fn fold_sum(w: &mut [u32], o: usize, x: f32, first: bool) {
    if first {
        w[o] = x.to_bits();
        w[o + 1] = 0;
        return;
    }
    let hi = f32::from_bits(w[o]);
    let s = hi + x;
    let b = s - hi;
    let e = (hi - (s - b)) + (x - b);
    w[o] = s.to_bits();
    w[o + 1] = (f32::from_bits(w[o + 1]) + e).to_bits();
}

/// Folds one dispatch's partial sums into a variant's accumulator words, operation for
/// operation as the kernel's `fold_accumulator` (the CPU mirror's device memory).
pub fn fold_chunk(w: &mut [u32], first: bool, c: &ChunkPartial) {
    let keep = |old: u32| if first { 0 } else { old };
    w[ACC_STEPS] = c.steps;
    w[ACC_STATUS] = c.status;
    w[ACC_CHUNK_SAMPLES] = c.samples;
    w[ACC_SAMPLES] = keep(w[ACC_SAMPLES]).wrapping_add(c.samples);
    w[ACC_LIFTED] = keep(w[ACC_LIFTED]).wrapping_add(c.lifted);
    w[ACC_BUMP] = keep(w[ACC_BUMP]).wrapping_add(c.bump);
    for k in 0..7 {
        let o = ACC_STATS + ACC_STAT_WORDS * k;
        if first {
            w[o] = c.min[k].to_bits();
            w[o + 1] = c.max[k].to_bits();
        } else {
            w[o] = f32::from_bits(w[o]).min(c.min[k]).to_bits();
            w[o + 1] = f32::from_bits(w[o + 1]).max(c.max[k]).to_bits();
        }
        fold_sum(w, o + 2, c.sum[k], first);
        fold_sum(w, o + 4, c.sq[k], first);
    }
    for (i, &x) in c.proj.iter().enumerate() {
        fold_sum(w, ACC_HEAD + ACC_PROJ_WORDS * i, x, first);
    }
}

/// One variant's records and observers on the host, and at the end its accumulator words read
/// back from the device, turned into a [`VariantResult`] (in f64).
#[derive(Debug)]
pub struct Accumulator {
    /// Samples received as records so far.
    recorded: u64,
    /// The time history, when the job asks for it.
    history: Option<Vec<ResponseSample>>,
    /// Welch spectra fed record by record, when the job asks for them.
    spectral: Option<SpectralObserver>,
}

/// Whether the device must record a job's samples: for its history or for its spectra.
pub fn records(job: &Job) -> bool {
    job.observers.record || job.observers.spectral.is_some()
}

fn fl(w: u32) -> f64 {
    f32::from_bits(w) as f64
}

/// A compensated pair `hi + lo` of the accumulator, in f64.
fn pair(w: &[u32], o: usize) -> f64 {
    fl(w[o]) + fl(w[o + 1])
}

impl Accumulator {
    /// The host side of `job`'s run.
    pub fn new(job: &Job) -> Result<Self> {
        let spectral = match &job.observers.spectral {
            Some((opts, resp)) => Some(SpectralObserver::new(opts.clone(), resp.clone())?),
            None => None,
        };
        Ok(Self {
            recorded: 0,
            history: job.observers.record.then(Vec::new),
            spectral,
        })
    }

    /// Takes one dispatch's records of variant `index` (packed as `p`): `samples` of them
    /// ([`ACC_CHUNK_SAMPLES`]) in `rec`, which holds at most its capacity. Each sample goes to
    /// the Welch observer and the history as asked, and is dropped.
    pub fn add_records(
        &mut self,
        index: usize,
        p: &Params,
        dt: f64,
        samples: u32,
        rec: &[u32],
    ) -> Result<()> {
        let cap = rec.len() / REC_WORDS;
        if samples as usize > cap {
            return Err(Error::Gpu(format!(
                "variant {index}: {samples} samples in one dispatch, room for {cap}"
            )));
        }
        let w = p.wheel_load as f64;
        for m in 0..samples as usize {
            let r = &rec[m * REC_WORDS..(m + 1) * REC_WORDS];
            let k = self.recorded + m as u64;
            let done = p.sample_start as u64 + k * p.decimation as u64;
            let mut values = [0.0; 8];
            for (c, &resp) in STAT_RESPONSE.iter().enumerate() {
                values[resp] = fl(r[c + 1]);
            }
            values[TOTAL_TIRE] = w + values[5];
            let s = ResponseSample {
                t: done as f64 * dt,
                road: fl(r[0]),
                values,
                lifted_off: r[8] & 1 != 0,
                on_bump_stop: r[8] & 2 != 0,
            };
            if let Some(o) = self.spectral.as_mut() {
                o.observe(&s);
            }
            if let Some(h) = self.history.as_mut() {
                h.push(s);
            }
        }
        self.recorded += samples as u64;
        Ok(())
    }

    /// The finished observers of variant `index` from its accumulator `words` after the last
    /// dispatch and its histogram words `hist`. An invocation that ran fewer steps than asked
    /// without diverging, or whose loops were cut ([`STATUS_CUT`]), is an error: no partial
    /// result is ever returned.
    pub fn finish(
        self,
        index: usize,
        job: &Job,
        p: &Params,
        words: &[u32],
        hist: Option<&[u32]>,
    ) -> Result<VariantResult> {
        let steps = words[ACC_STEPS] as u64;
        let status = words[ACC_STATUS];
        let want = p.steps as u64;
        let diverged = status == STATUS_DIVERGED;
        if status >= STATUS_CUT || (!diverged && steps != want) {
            return Err(Error::Gpu(format!(
                "variant {index}: the device reports {steps} of {want} steps done (status {status}); \
                 the driver stopped the shader early (a loop ended before its bound), so the \
                 batch has no trustworthy result"
            )));
        }
        let n = words[ACC_SAMPLES] as u64;
        if (self.history.is_some() || self.spectral.is_some()) && self.recorded != n {
            return Err(Error::Gpu(format!(
                "variant {index}: {} samples recorded, {n} observed",
                self.recorded
            )));
        }
        let w = p.wheel_load as f64;
        let mut stats = Stats {
            count: n,
            lifted_off: words[ACC_LIFTED] as u64,
            on_bump_stop: words[ACC_BUMP] as u64,
            ..Default::default()
        };
        let stat = |c: usize| {
            let o = ACC_STATS + ACC_STAT_WORDS * c;
            (
                fl(words[o]),
                fl(words[o + 1]),
                pair(words, o + 2),
                pair(words, o + 4),
            )
        };
        if n > 0 {
            for (c, &resp) in STAT_RESPONSE.iter().enumerate() {
                let (min, max, sum, sum_sq) = stat(c);
                stats.channels[resp] = ChannelStats {
                    min,
                    max,
                    sum,
                    sum_sq,
                };
            }
            let (min, max, sum, sq) = stat(DEV_TIRE - 1);
            let nf = n as f64;
            stats.channels[TOTAL_TIRE] = ChannelStats {
                min: w + min,
                max: w + max,
                sum: nf * w + sum,
                sum_sq: nf * w * w + 2.0 * w * sum + sq,
            };
        }
        let harmonic = job.observers.harmonic.map(|(freq, k)| {
            let mut fh = FirstHarmonic::new(freq, k);
            let nb = 2 * fh.harmonics + 1;
            fh.gram = gram(
                freq,
                job.dt,
                p.sample_start as u64,
                p.decimation as u64,
                n,
                fh.harmonics,
            );
            let d = |i: usize, c: usize| {
                let o = ACC_HEAD + ACC_PROJ_WORDS * (i * CHANNELS + c);
                if n > 0 && o + 1 < words.len() {
                    pair(words, o)
                } else {
                    0.0
                }
            };
            for i in 0..nb {
                let row = &mut fh.proj[i];
                for (c, v) in row.iter_mut().enumerate().take(7) {
                    *v = d(i, c);
                }
                row[1 + TOTAL_TIRE] = d(i, DEV_TIRE) + w * fh.gram[i];
                row[8] = d(i, 7);
            }
            fh.count = n;
            fh
        });
        let histogram = job.observers.histogram.map(|(bins, lo, hi)| {
            let mut h = Histogram::new(bins, lo, hi);
            if let Some(words) = hist {
                h.underflow = words[0] as u64;
                h.overflow = words[1] as u64;
                for (c, &x) in h.counts.iter_mut().zip(&words[2..2 + bins]) {
                    *c = x as u64;
                }
            }
            h
        });
        Ok(VariantResult {
            outcome: Outcome {
                steps,
                diverged_at: diverged.then_some(steps as f64 * job.dt),
            },
            observers: Observers {
                stats,
                harmonic,
                histogram,
                recorder: self.history.map(|samples| Recorder { samples }),
                spectral: self.spectral,
            },
        })
    }
}

/// `Σ_m e^{i p θ_m}` over `count` samples `θ_m = 2π f dt (n0 + m D)`: `(Σ cos, Σ sin)`, by the
/// Dirichlet kernel `e^{i(pθ_0 + (N-1)x)} sin(N x) / sin x`, `x = π p f dt D` reduced modulo π
/// (which leaves the sum unchanged), exact when `x = 0`.
fn dirichlet(p: usize, f: f64, dt: f64, n0: u64, d: u64, count: u64) -> (f64, f64) {
    if count == 0 {
        return (0.0, 0.0);
    }
    if p == 0 {
        return (count as f64, 0.0);
    }
    let frac = |c: f64| c - c.floor();
    let per_step = p as f64 * f * dt;
    let a = frac(frac(per_step) * n0 as f64);
    let u0 = per_step * d as f64;
    let u = u0 - u0.round();
    let x = PI * u;
    let ratio = if x == 0.0 {
        count as f64
    } else {
        (count as f64 * x).sin() / x.sin()
    };
    let psi = TAU * frac(a + frac((count - 1) as f64 * 0.5 * u));
    (ratio * psi.cos(), ratio * psi.sin())
}

/// Upper triangle (row-major `n × n`, `n = 2K + 1`) of the Gram matrix `Σ φ φᵀ` of the basis
/// `[1, cos θ, sin θ, …, cos Kθ, sin Kθ]` over `count` samples at steps `n0 + m D`, in closed
/// form from the product-to-sum identities:
///
/// ```text
/// cos aθ cos bθ = ½ [cos (a-b)θ + cos (a+b)θ],   sin aθ sin bθ = ½ [cos (a-b)θ - cos (a+b)θ],
/// sin aθ cos bθ = ½ [sin (a+b)θ + sin (a-b)θ]
/// ```
pub fn gram(f: f64, dt: f64, n0: u64, d: u64, count: u64, k: usize) -> Vec<f64> {
    let n = 2 * k + 1;
    let sums: Vec<(f64, f64)> = (0..=2 * k)
        .map(|p| dirichlet(p, f, dt, n0, d, count))
        .collect();
    let c = |p: i64| sums[p.unsigned_abs() as usize].0;
    let s = |p: i64| sums[p.unsigned_abs() as usize].1 * p.signum() as f64;
    // basis function i: (is_sin, harmonic)
    let kind = |i: usize| -> (bool, i64) {
        if i == 0 {
            (false, 0)
        } else {
            (i.is_multiple_of(2), i.div_ceil(2) as i64)
        }
    };
    let mut g = vec![0.0; n * n];
    for i in 0..n {
        for j in i..n {
            let ((si, a), (sj, b)) = (kind(i), kind(j));
            g[i * n + j] = match (si, sj) {
                (false, false) => 0.5 * (c(a - b) + c(a + b)),
                (true, true) => 0.5 * (c(a - b) - c(a + b)),
                (true, false) => 0.5 * (s(a + b) + s(a - b)),
                (false, true) => 0.5 * (s(b + a) + s(b - a)),
            };
        }
    }
    // 1 · 1 = N exactly (the formula gives ½ (N + N) too)
    g[0] = count as f64;
    g
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::observe::Observer;

    #[test]
    fn closed_form_gram_equals_the_accumulated_one() {
        for &(f, dt, n0, d, count, k) in &[
            (3.7, 0.00025, 32_000u64, 4u64, 12_500u64, 5usize),
            (0.5, 0.00025, 0, 4, 50_001, 3),
            (25.0, 0.001, 8, 1, 999, 5), // 2·5·25 Hz = 250 Hz: harmonic products near 1/dt
            (100.0, 0.001, 0, 1, 400, 5), // 10 f = 1/dt exactly: x = 0 for p = 10
        ] {
            let mut fh = FirstHarmonic::new(f, k);
            for m in 0..count {
                let done = n0 + m * d;
                let s = ResponseSample {
                    t: done as f64 * dt,
                    ..Default::default()
                };
                fh.observe(&s);
            }
            let g = gram(f, dt, n0, d, count, k);
            let n = 2 * k + 1;
            let scale = count as f64;
            for i in 0..n {
                for j in i..n {
                    let e = (g[i * n + j] - fh.gram[i * n + j]).abs() / scale;
                    assert!(
                        e < 1e-11,
                        "f {f} ({i},{j}): {} vs {}",
                        g[i * n + j],
                        fh.gram[i * n + j]
                    );
                }
            }
        }
    }
}
