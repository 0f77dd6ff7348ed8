//! Road inputs: sine, (composite) chirps with the paper's and the EUSAMA presets, and ISO 8608
//! random roads and random-phase multisines. Each gives road displacement and velocity analytically (the tire damper needs
//! velocity), in f64 with phases computed from elapsed time directly, so nothing drifts over a
//! 600 s run.

pub mod chirp;
pub mod harmonic_sum;
pub mod iso8608;
pub mod multisine;
pub mod sampled;
pub mod sine;

pub use chirp::{ChirpSegment, CompositeChirp};
pub use harmonic_sum::HarmonicSum;
pub use iso8608::{RandomRoad, RoadClass};
pub use multisine::{LineGrid, Multisine, Profile};
pub use sampled::SampledRoad;
pub use sine::Sine;

use std::sync::Arc;

use crate::model::Road;

/// Any road input.
#[derive(Debug, Clone, PartialEq)]
pub enum Excitation {
    /// A pure sine.
    Sine(Sine),
    /// A sum of linear chirp segments (one segment is a plain linear chirp).
    Chirp(CompositeChirp),
    /// A random road profile after ISO 8608 driven at constant speed.
    Random(RandomRoad),
    /// A random-phase multisine (one realization).
    Multisine(Multisine),
    /// Any input tabulated on the half-step grid (shared between variants).
    Sampled(Arc<SampledRoad>),
}

impl Excitation {
    /// Road displacement (m) and velocity (m/s) at time `t` (s).
    #[inline]
    pub fn eval(&self, t: f64) -> Road<f64> {
        match self {
            Excitation::Sine(s) => s.eval(t),
            Excitation::Chirp(c) => c.eval(t),
            Excitation::Random(r) => r.eval(t),
            Excitation::Multisine(m) => m.harmonics().eval(t),
            Excitation::Sampled(s) => s.eval(t),
        }
    }

    /// Largest frequency the input contains (Hz): sets the time-step and output-rate checks.
    pub fn max_frequency(&self) -> f64 {
        match self {
            Excitation::Sine(s) => s.frequency,
            Excitation::Chirp(c) => c.max_frequency(),
            Excitation::Random(r) => r.max_frequency(),
            Excitation::Multisine(m) => m.harmonics().max_frequency(),
            Excitation::Sampled(s) => s.max_frequency,
        }
    }

    /// Largest road displacement amplitude (m) (a bound, for the random road the sum of the
    /// harmonic amplitudes).
    pub fn max_amplitude(&self) -> f64 {
        match self {
            Excitation::Sine(s) => s.amplitude,
            Excitation::Chirp(c) => c.max_amplitude(),
            Excitation::Random(r) => r.max_amplitude(),
            Excitation::Multisine(m) => m.harmonics().max_amplitude(),
            Excitation::Sampled(s) => s.max_amplitude,
        }
    }

    /// The road as a sum of sines, for the roads that are one (ISO 8608, multisine): every
    /// engine synthesises these itself.
    pub fn harmonic_sum(&self) -> Option<&HarmonicSum> {
        match self {
            Excitation::Random(r) => Some(r.harmonics()),
            Excitation::Multisine(m) => Some(m.harmonics()),
            _ => None,
        }
    }
}
