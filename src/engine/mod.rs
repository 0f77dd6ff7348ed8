//! Integration engines. The CPU engine integrates [`crate::model`] with fixed-step RK4 over a
//! batch of variants, in f64 (the reference) or f32 (mirroring the GPU), feeding each output
//! sample to the variant's observers as it is produced: no time history is kept unless asked.

pub mod block;
pub mod cpu;
pub mod job;
pub mod mirror_f32;
pub mod rk4;
pub mod select;

pub use cpu::CpuEngine;

/// An integration engine: takes a batch of jobs, returns their results in the same order.
/// Every engine integrates the model of [`crate::model`] with RK4 and feeds the same observers;
/// the CPU engine in f64 is the reference the others are tested against.
pub trait Engine: Sync {
    /// Name for manifests and logs (e.g. `cpu-f64`).
    fn name(&self) -> String;
    /// Runs a batch; an error means no result of the batch can be trusted.
    fn run(&self, jobs: &[Job]) -> crate::Result<Vec<VariantResult>>;

    /// Whether random roads should reach this engine tabulated on the half-step grid
    /// ([`crate::excitation::SampledRoad`]) rather than as harmonics: true for CPU engines,
    /// false for the GPU, which synthesises the harmonics itself.
    fn tabulated_roads(&self) -> bool {
        true
    }
}

/// Runs `jobs` on `engine` with the streaming Welch observers computed on the host from the
/// decimated samples: for engines that return time histories but do not accumulate spectra
/// themselves (the GPU). Histories that were not asked for are dropped again.
pub fn with_host_spectra(
    jobs: &[Job],
    run: impl FnOnce(&[Job]) -> crate::Result<Vec<VariantResult>>,
) -> crate::Result<Vec<VariantResult>> {
    use crate::observe::{Observer, SpectralObserver};
    if jobs.iter().all(|j| j.observers.spectral.is_none()) {
        return run(jobs);
    }
    let mut patched: Vec<Job> = jobs.to_vec();
    for j in patched.iter_mut() {
        j.observers.record |= j.observers.spectral.is_some();
    }
    let mut out = run(&patched)?;
    for (r, j) in out.iter_mut().zip(jobs) {
        if let Some((opts, resp)) = &j.observers.spectral {
            let mut w = SpectralObserver::new(opts.clone(), resp.clone())?;
            if let Some(rec) = &r.observers.recorder {
                for s in &rec.samples {
                    w.observe(s);
                }
            }
            r.observers.spectral = Some(w);
            if !j.observers.record {
                r.observers.recorder = None;
            }
        }
    }
    Ok(out)
}
pub use job::{Job, Outcome, Precision, VariantResult};
