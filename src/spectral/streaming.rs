//! Streaming Welch estimate: samples arrive in chunks, memory stays
//! `O(nperseg)` per channel.

use super::error::SpectralError;
use super::welch::{check_finite, Accumulator, Average, CrossSpectra, WelchOptions};

/// Welch accumulator for one input `x` and `K` outputs `y_k` whose samples
/// arrive in chunks of any size.
///
/// Each channel keeps a buffer of at most `nperseg` samples; a segment is
/// transformed and added to the running sums as soon as its last sample has
/// arrived, then the buffer drops the first `hop = nperseg - noverlap`
/// samples. No history beyond one segment is kept, so the memory is
/// `O((K + 1) · (nperseg + nfft))` whatever the signal length.
///
/// [`StreamingWelch::finish`] gives the same segments, in the same order, as
/// the batch [`super::welch::cross_spectra`] on the concatenated chunks, so
/// the results agree to rounding. Only [`Average::Mean`] is possible: the
/// median needs every segment's periodogram at once
/// ([`SpectralError::MedianNotStreamable`]).
///
/// The accumulator is `Send` (and `Sync`), so an engine can keep one per
/// simulated variant on worker threads.
pub struct StreamingWelch {
    opts: WelchOptions,
    acc: Accumulator,
    xbuf: Vec<f64>,
    ybufs: Vec<Vec<f64>>,
    samples: usize,
}

impl std::fmt::Debug for StreamingWelch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StreamingWelch")
            .field("options", &self.opts)
            .field("n_outputs", &self.ybufs.len())
            .field("samples", &self.samples)
            .field("segments", &self.acc.n_segments())
            .finish()
    }
}

impl StreamingWelch {
    /// A new accumulator for `n_outputs` output channels.
    ///
    /// Errors if the options are invalid (see
    /// [`WelchOptions::validate_params`]) or ask for the median.
    pub fn new(opts: WelchOptions, n_outputs: usize) -> Result<Self, SpectralError> {
        opts.validate_params()?;
        if opts.average == Average::Median {
            return Err(SpectralError::MedianNotStreamable);
        }
        let acc = Accumulator::new(&opts, n_outputs);
        Ok(Self {
            xbuf: Vec::with_capacity(opts.nperseg),
            ybufs: (0..n_outputs)
                .map(|_| Vec::with_capacity(opts.nperseg))
                .collect(),
            acc,
            opts,
            samples: 0,
        })
    }

    /// The options.
    pub fn options(&self) -> &WelchOptions {
        &self.opts
    }

    /// Number of output channels.
    pub fn n_outputs(&self) -> usize {
        self.ybufs.len()
    }

    /// Samples pushed so far (per channel).
    pub fn samples_pushed(&self) -> usize {
        self.samples
    }

    /// Segments averaged so far.
    pub fn segments_done(&self) -> usize {
        self.acc.n_segments()
    }

    /// Push the next `x.len()` samples of `x` and of every output.
    ///
    /// `ys` must hold one chunk per output, each as long as `x`; all samples
    /// must be finite. On error nothing is consumed and the state is as
    /// before the call.
    pub fn push<Y: AsRef<[f64]>>(&mut self, x: &[f64], ys: &[Y]) -> Result<(), SpectralError> {
        if ys.len() != self.ybufs.len() {
            return Err(SpectralError::ChannelCount {
                expected: self.ybufs.len(),
                got: ys.len(),
            });
        }
        for (k, y) in ys.iter().enumerate() {
            let len = y.as_ref().len();
            if len != x.len() {
                return Err(SpectralError::LengthMismatch {
                    channel: format!("y[{k}] chunk"),
                    len,
                    expected: x.len(),
                });
            }
        }
        check_finite(|| "x".to_string(), x, self.samples)?;
        for (k, y) in ys.iter().enumerate() {
            check_finite(|| format!("y[{k}]"), y.as_ref(), self.samples)?;
        }

        let nperseg = self.opts.nperseg;
        let hop = self.opts.hop();
        let mut pos = 0;
        while pos < x.len() {
            let take = (nperseg - self.xbuf.len()).min(x.len() - pos);
            self.xbuf.extend_from_slice(&x[pos..pos + take]);
            for (buf, y) in self.ybufs.iter_mut().zip(ys) {
                buf.extend_from_slice(&y.as_ref()[pos..pos + take]);
            }
            pos += take;
            if self.xbuf.len() == nperseg {
                self.acc.add_segment(&self.xbuf, &self.ybufs);
                self.xbuf.copy_within(hop.., 0);
                self.xbuf.truncate(nperseg - hop);
                for buf in &mut self.ybufs {
                    buf.copy_within(hop.., 0);
                    buf.truncate(nperseg - hop);
                }
            }
        }
        self.samples += x.len();
        Ok(())
    }

    /// The estimate from the segments completed so far, without consuming
    /// the accumulator.
    pub fn snapshot(&self) -> Result<CrossSpectra, SpectralError> {
        if self.acc.n_segments() == 0 {
            return Err(SpectralError::NoSegments {
                samples: self.samples,
                nperseg: self.opts.nperseg,
            });
        }
        Ok(self.acc.result())
    }

    /// The final estimate (trailing samples that do not complete a segment
    /// are ignored, as in the batch estimate).
    pub fn finish(self) -> Result<CrossSpectra, SpectralError> {
        self.snapshot()
    }
}
