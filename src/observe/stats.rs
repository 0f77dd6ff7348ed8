//! Peak, RMS and contact fractions.

use super::Observer;
use crate::model::{Response, ResponseSample};

/// Running statistics of one channel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChannelStats {
    /// Smallest value seen (channel unit).
    pub min: f64,
    /// Largest value seen (channel unit).
    pub max: f64,
    /// Sum of values.
    pub sum: f64,
    /// Sum of squares.
    pub sum_sq: f64,
}

impl Default for ChannelStats {
    fn default() -> Self {
        Self {
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
            sum: 0.0,
            sum_sq: 0.0,
        }
    }
}

impl ChannelStats {
    /// Largest magnitude (channel unit).
    pub fn peak(&self) -> f64 {
        self.max.abs().max(self.min.abs())
    }
}

/// Statistics of every response plus contact-time fractions.
#[derive(Debug, Clone, Default)]
pub struct Stats {
    /// Per response, indexed like [`Response::ALL`].
    pub channels: [ChannelStats; 8],
    /// Samples seen.
    pub count: u64,
    /// Samples with the tire off the road.
    pub lifted_off: u64,
    /// Samples with the bump stop or hard limit in contact.
    pub on_bump_stop: u64,
}

impl Stats {
    /// Root mean square of a response (its unit), about zero = static equilibrium.
    pub fn rms(&self, r: Response) -> f64 {
        if self.count == 0 {
            return f64::NAN;
        }
        (self.channels[r as usize].sum_sq / self.count as f64).sqrt()
    }

    /// Peak magnitude of a response (its unit).
    pub fn peak(&self, r: Response) -> f64 {
        self.channels[r as usize].peak()
    }

    /// Fraction of samples with the tire off the road (1).
    pub fn lift_off_fraction(&self) -> f64 {
        self.lifted_off as f64 / self.count.max(1) as f64
    }

    /// Fraction of samples on the bump stop (1).
    pub fn bump_stop_fraction(&self) -> f64 {
        self.on_bump_stop as f64 / self.count.max(1) as f64
    }
}

impl Observer for Stats {
    #[inline]
    fn observe(&mut self, s: &ResponseSample) {
        for (c, &v) in self.channels.iter_mut().zip(s.values.iter()) {
            c.min = c.min.min(v);
            c.max = c.max.max(v);
            c.sum += v;
            c.sum_sq += v * v;
        }
        self.count += 1;
        self.lifted_off += s.lifted_off as u64;
        self.on_bump_stop += s.on_bump_stop as u64;
    }
}
