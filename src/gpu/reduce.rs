//! From per-chunk device words to a [`VariantResult`], in f64: the chunk partial sums (each an
//! f32 sum over at most one dispatch of samples) are added in f64, the first-harmonic Gram
//! matrix is computed on the host in closed form (it depends only on the sample times), and the
//! total tire force `W + ΔF_t` is derived from `ΔF_t` exactly. Shared by the GPU engine and the
//! CPU mirror, so both take the same path from the same words.

use super::layout::*;
use crate::engine::{Job, Outcome, VariantResult};
use crate::model::ResponseSample;
use crate::observe::{ChannelStats, FirstHarmonic, Histogram, Observers, Recorder, Stats};
use crate::{Error, Result};
use std::f64::consts::{PI, TAU};

/// Index in [`crate::model::Response::ALL`] of the device's statistics channel `k` (the
/// responses but the total tire force, which is derived).
pub const STAT_RESPONSE: [usize; 7] = [0, 1, 2, 3, 4, 5, 7];
/// Index of the total tire force in [`crate::model::Response::ALL`].
const TOTAL_TIRE: usize = 6;
/// Device channel of the dynamic tire force.
const DEV_TIRE: usize = 6;

/// One variant's sums so far (f64).
#[derive(Debug, Clone)]
pub struct Accumulator {
    steps: u64,
    diverged: bool,
    samples: u64,
    lifted: u64,
    bump: u64,
    min: [f64; 7],
    max: [f64; 7],
    sum: [f64; 7],
    sq: [f64; 7],
    /// Projections per basis function and device channel.
    proj: Vec<[f64; CHANNELS]>,
    history: Option<Vec<ResponseSample>>,
}

fn fl(w: u32) -> f64 {
    f32::from_bits(w) as f64
}

impl Accumulator {
    /// Empty sums for a job packed as `p` in a batch whose shader fits `shader_k` harmonics.
    pub fn new(p: &Params, shader_k: usize) -> Self {
        Self {
            steps: 0,
            diverged: false,
            samples: 0,
            lifted: 0,
            bump: 0,
            min: [f64::INFINITY; 7],
            max: [f64::NEG_INFINITY; 7],
            sum: [0.0; 7],
            sq: [0.0; 7],
            proj: if p.flags & F_HARMONIC != 0 {
                vec![[0.0; CHANNELS]; 2 * shader_k + 1]
            } else {
                vec![]
            },
            history: (p.flags & F_RECORD != 0).then(Vec::new),
        }
    }

    /// Adds one chunk: `words` are the variant's accumulator words, `rec` its record words
    /// (when recorded), `end` the chunk's last step. An invocation that ran fewer steps than
    /// asked without diverging is an error (a driver that cuts shader loops short): no partial
    /// result is ever returned.
    pub fn add_chunk(
        &mut self,
        index: usize,
        p: &Params,
        dt: f64,
        words: &[u32],
        rec: Option<&[u32]>,
        end: u64,
    ) -> Result<()> {
        let steps = words[ACC_STEPS] as u64;
        let status = words[ACC_STATUS];
        let want = end.min(p.steps as u64);
        if self.diverged {
            return Ok(());
        }
        if status > 1 || steps < self.steps || (status == 0 && steps != want) || steps > want {
            return Err(Error::Gpu(format!(
                "variant {index}: the device reports {steps} of {want} steps done (status {status}); \
                 the driver stopped the shader early, so the batch has no trustworthy result"
            )));
        }
        let samples = words[ACC_SAMPLES] as u64;
        if let (Some(hist), Some(rec)) = (self.history.as_mut(), rec) {
            let cap = rec.len() / REC_WORDS;
            if samples as usize > cap {
                return Err(Error::Gpu(format!(
                    "variant {index}: {samples} samples in one chunk, room for {cap}"
                )));
            }
            let w = p.wheel_load as f64;
            for m in 0..samples as usize {
                let r = &rec[m * REC_WORDS..(m + 1) * REC_WORDS];
                let k = self.samples + m as u64;
                let done = p.sample_start as u64 + k * p.decimation as u64;
                let mut values = [0.0; 8];
                for (c, &resp) in STAT_RESPONSE.iter().enumerate() {
                    values[resp] = fl(r[c + 1]);
                }
                values[TOTAL_TIRE] = w + values[5];
                hist.push(ResponseSample {
                    t: done as f64 * dt,
                    road: fl(r[0]),
                    values,
                    lifted_off: r[8] & 1 != 0,
                    on_bump_stop: r[8] & 2 != 0,
                });
            }
        }
        if samples > 0 {
            for c in 0..7 {
                let o = ACC_STATS + 4 * c;
                self.min[c] = self.min[c].min(fl(words[o]));
                self.max[c] = self.max[c].max(fl(words[o + 1]));
                self.sum[c] += fl(words[o + 2]);
                self.sq[c] += fl(words[o + 3]);
            }
            for (i, row) in self.proj.iter_mut().enumerate() {
                for (c, v) in row.iter_mut().enumerate() {
                    *v += fl(words[ACC_HEAD + i * CHANNELS + c]);
                }
            }
        }
        self.samples += samples;
        self.lifted += words[ACC_LIFTED] as u64;
        self.bump += words[ACC_BUMP] as u64;
        self.steps = steps;
        self.diverged = status == 1;
        Ok(())
    }

    /// Whether the variant has run all its steps (or diverged).
    pub fn done(&self, p: &Params) -> bool {
        self.diverged || self.steps >= p.steps as u64
    }

    /// The finished observers; `hist` is the variant's histogram words.
    pub fn finish(self, job: &Job, p: &Params, hist: Option<&[u32]>) -> VariantResult {
        let w = p.wheel_load as f64;
        let n = self.samples;
        let mut stats = Stats {
            count: n,
            lifted_off: self.lifted,
            on_bump_stop: self.bump,
            ..Default::default()
        };
        if n > 0 {
            for (c, &resp) in STAT_RESPONSE.iter().enumerate() {
                stats.channels[resp] = ChannelStats {
                    min: self.min[c],
                    max: self.max[c],
                    sum: self.sum[c],
                    sum_sq: self.sq[c],
                };
            }
            let t = DEV_TIRE - 1;
            let nf = n as f64;
            stats.channels[TOTAL_TIRE] = ChannelStats {
                min: w + self.min[t],
                max: w + self.max[t],
                sum: nf * w + self.sum[t],
                sum_sq: nf * w * w + 2.0 * w * self.sum[t] + self.sq[t],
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
            for i in 0..nb.min(self.proj.len()) {
                let d = &self.proj[i];
                let row = &mut fh.proj[i];
                row[0] = d[0];
                row[1..=6].copy_from_slice(&d[1..=6]);
                row[1 + TOTAL_TIRE] = d[DEV_TIRE] + w * fh.gram[i];
                row[8] = d[7];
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
        VariantResult {
            outcome: Outcome {
                steps: self.steps,
                diverged_at: self.diverged.then_some(self.steps as f64 * job.dt),
            },
            observers: Observers {
                stats,
                harmonic,
                histogram,
                recorder: self.history.map(|samples| Recorder { samples }),
                spectral: None,
            },
        }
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
