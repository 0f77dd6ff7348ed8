//! The CPU engine: rayon across variants, each integrated with RK4 and observed as it goes.

use super::job::{Job, Outcome, Precision, VariantResult};
use super::rk4::{self, StepRoad};
use crate::model::{idx, ResponseSample, Road, System};
use crate::observe::Observers;
use num_traits::Float;
use rayon::prelude::*;

/// A displacement beyond this (m) or velocity beyond [`RUNAWAY_VELOCITY`] counts as divergence.
pub const RUNAWAY_DISPLACEMENT: f64 = 10.0;
/// Velocity (m/s) beyond which a run counts as diverged.
pub const RUNAWAY_VELOCITY: f64 = 1.0e3;

/// Whether displacements `z_M`, `z_m` (m) and velocities `ż_M`, `ż_m` (m/s) are inside the
/// runaway limits (false for NaN): the divergence rule every f64-comparing engine applies,
/// with a finiteness check of the whole state beside it.
#[inline]
pub fn within_runaway_limits(zs: f64, zu: f64, vs: f64, vu: f64) -> bool {
    zs.abs() < RUNAWAY_DISPLACEMENT
        && zu.abs() < RUNAWAY_DISPLACEMENT
        && vs.abs() < RUNAWAY_VELOCITY
        && vu.abs() < RUNAWAY_VELOCITY
}

/// Multi-threaded CPU engine.
#[derive(Debug, Clone, Copy, Default)]
pub struct CpuEngine {
    /// Float type to integrate in.
    pub precision: Precision,
}

impl CpuEngine {
    /// An engine integrating in `precision`.
    pub fn new(precision: Precision) -> Self {
        Self { precision }
    }

    /// Runs one variant.
    pub fn run_one(&self, job: &Job) -> VariantResult {
        let r = match self.precision {
            Precision::F64 => simulate::<f64>(&job.system, job),
            Precision::F32 => simulate::<f32>(&job.system.cast::<f32>(), job),
        };
        super::progress::stepped(job.steps);
        super::progress::finished(1);
        r
    }
}

impl super::Engine for CpuEngine {
    fn name(&self) -> String {
        match self.precision {
            Precision::F64 => "cpu-f64".into(),
            Precision::F32 => "cpu-f32".into(),
        }
    }

    /// Runs a batch of variants in parallel; results are in the order of `jobs`.
    fn run(&self, jobs: &[Job]) -> crate::Result<Vec<VariantResult>> {
        // an abandoned batch stops before its next variant (its results are discarded)
        jobs.par_iter()
            .map(|j| match super::progress::abandoning() {
                true => Err(crate::Error::Abandoned),
                false => Ok(self.run_one(j)),
            })
            .collect()
    }
}

fn cast_road<T: Float>(r: Road<f64>) -> Road<T> {
    Road {
        z: T::from(r.z).unwrap(),
        v: T::from(r.v).unwrap(),
    }
}

/// Integrates one job in float type `T`, feeding every `decimation`-th state to the observers.
pub fn simulate<T: Float>(sys: &System<T>, job: &Job) -> VariantResult {
    let mut obs = Observers::new(&job.observers);
    let mut s = sys.initial_state();
    let h = T::from(job.dt).unwrap();
    let mut diverged_at = None;
    let mut road_now = cast_road::<T>(job.excitation.eval(0.0));
    let emit = |obs: &mut Observers, t: f64, s: &crate::model::State<T>, r: Road<T>| {
        if t >= job.measure_start - 1e-12 {
            obs.observe(&ResponseSample::from_state(sys, t, s, r));
        }
    };
    emit(&mut obs, 0.0, &s, road_now);
    let mut done = 0;
    for n in 0..job.steps {
        let t = n as f64 * job.dt;
        let road = StepRoad {
            start: road_now,
            mid: cast_road(job.excitation.eval(t + 0.5 * job.dt)),
            end: cast_road(job.excitation.eval(t + job.dt)),
        };
        rk4::step(sys, T::from(t).unwrap(), h, &mut s, &road);
        road_now = road.end;
        done = n + 1;
        let zs = s[idx::ZS].to_f64().unwrap_or(f64::NAN);
        let zu = s[idx::ZU].to_f64().unwrap_or(f64::NAN);
        let vs = s[idx::VS].to_f64().unwrap_or(f64::NAN);
        let vu = s[idx::VU].to_f64().unwrap_or(f64::NAN);
        let ok = within_runaway_limits(zs, zu, vs, vu) && s.iter().all(|v| v.is_finite());
        if !ok {
            diverged_at = Some((n + 1) as f64 * job.dt);
            break;
        }
        if done % job.decimation as u64 == 0 {
            emit(&mut obs, done as f64 * job.dt, &s, road_now);
        }
    }
    VariantResult {
        outcome: Outcome {
            steps: done,
            diverged_at,
        },
        observers: obs,
    }
}
