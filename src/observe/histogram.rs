//! Fixed-bin histogram of suspension deflection: the working-range check of the paper.

use super::Observer;
use crate::model::{Response, ResponseSample};

/// Counts of suspension deflection in equal bins over `[lo, hi)` (m), with under/overflow.
#[derive(Debug, Clone, PartialEq)]
pub struct Histogram {
    /// Lower edge (m).
    pub lo: f64,
    /// Upper edge (m).
    pub hi: f64,
    /// Counts per bin.
    pub counts: Vec<u64>,
    /// Samples below `lo`.
    pub underflow: u64,
    /// Samples at or above `hi`.
    pub overflow: u64,
}

impl Histogram {
    /// `bins` equal bins over `[lo, hi)` (m).
    pub fn new(bins: usize, lo: f64, hi: f64) -> Self {
        Self {
            lo,
            hi,
            counts: vec![0; bins],
            underflow: 0,
            overflow: 0,
        }
    }

    /// Bin edges (m), `bins + 1` of them.
    pub fn edges(&self) -> Vec<f64> {
        let n = self.counts.len();
        (0..=n)
            .map(|i| self.lo + (self.hi - self.lo) * i as f64 / n as f64)
            .collect()
    }

    /// Probability density (1/m) per bin: counts / (total · bin width); the total includes
    /// under- and overflow, so the density integrates to the in-range share.
    pub fn density(&self) -> Vec<f64> {
        let total = self.counts.iter().sum::<u64>() + self.underflow + self.overflow;
        let w = (self.hi - self.lo) / self.counts.len() as f64;
        self.counts
            .iter()
            .map(|&c| c as f64 / (total.max(1) as f64 * w))
            .collect()
    }
}

impl Observer for Histogram {
    #[inline]
    fn observe(&mut self, s: &ResponseSample) {
        let x = s.get(Response::SuspensionDeflection);
        if x < self.lo {
            self.underflow += 1;
        } else if x >= self.hi {
            self.overflow += 1;
        } else {
            let n = self.counts.len();
            let i = (((x - self.lo) / (self.hi - self.lo)) * n as f64) as usize;
            self.counts[i.min(n - 1)] += 1;
        }
    }
}
