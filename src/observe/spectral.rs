//! Welch cross-spectra of the road against each response, accumulated as the run goes: memory
//! is one segment per channel, whatever the simulated duration.

use super::Observer;
use crate::model::{Response, ResponseSample};
use crate::spectral::{CrossSpectra, SpectralError, StreamingWelch, WelchOptions};

/// Samples buffered before they are handed to the accumulator.
const CHUNK: usize = 512;

/// Streaming Welch estimate of road → responses.
#[derive(Debug)]
pub struct SpectralObserver {
    welch: StreamingWelch,
    responses: Vec<Response>,
    x: Vec<f64>,
    ys: Vec<Vec<f64>>,
}

impl SpectralObserver {
    /// An accumulator for `responses` with `options` (already validated).
    pub fn new(options: WelchOptions, responses: Vec<Response>) -> Result<Self, SpectralError> {
        let n = responses.len();
        Ok(Self {
            welch: StreamingWelch::new(options, n)?,
            responses,
            x: Vec::with_capacity(CHUNK),
            ys: vec![Vec::with_capacity(CHUNK); n],
        })
    }

    fn flush(&mut self) -> Result<(), SpectralError> {
        if !self.x.is_empty() {
            self.welch.push(&self.x, &self.ys)?;
            self.x.clear();
            self.ys.iter_mut().for_each(Vec::clear);
        }
        Ok(())
    }

    /// The cross-spectra (road first, responses in the configured order).
    pub fn finish(mut self) -> Result<CrossSpectra, SpectralError> {
        self.flush()?;
        self.welch.finish()
    }
}

impl Observer for SpectralObserver {
    fn observe(&mut self, s: &ResponseSample) {
        self.x.push(s.road);
        for (y, &r) in self.ys.iter_mut().zip(&self.responses) {
            y.push(s.get(r));
        }
        if self.x.len() == CHUNK {
            // A non-finite sample (a diverging run) makes push fail; the run is flagged as
            // diverged by the engine and its spectra are not reported.
            let _ = self.flush();
        }
    }
}
