//! Errors of the spectral estimators.

/// Why a spectral estimate could not be made.
///
/// Every message names the offending parameter or channel, so that a user of
/// `frfsweep estimate` can fix the option or the input file it came from.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpectralError {
    /// `nperseg` was 0.
    #[error("nperseg = 0: the segment length must be at least 1 sample")]
    ZeroSegmentLength,

    /// The signal is shorter than one segment.
    #[error(
        "nperseg = {nperseg} samples is greater than the signal length of {len} samples: \
         the signal is too short for one segment (shorten nperseg or coarsen the resolution)"
    )]
    SegmentLongerThanSignal {
        /// Requested segment length (samples).
        nperseg: usize,
        /// Length of the signal (samples).
        len: usize,
    },

    /// `noverlap >= nperseg`: the hop between segments would be zero or negative.
    #[error("noverlap = {noverlap} must be less than nperseg = {nperseg}")]
    OverlapTooLarge {
        /// Requested overlap (samples).
        noverlap: usize,
        /// Segment length (samples).
        nperseg: usize,
    },

    /// `nfft < nperseg`: a segment would not fit in the FFT.
    #[error("nfft = {nfft} must be greater than or equal to nperseg = {nperseg}")]
    NfftTooShort {
        /// Requested FFT length (samples).
        nfft: usize,
        /// Segment length (samples).
        nperseg: usize,
    },

    /// The sample rate is not a finite positive number.
    #[error("sample rate fs = {fs} Hz must be finite and greater than 0")]
    InvalidSampleRate {
        /// The rejected sample rate (Hz).
        fs: f64,
    },

    /// The requested frequency resolution is not a finite positive number.
    #[error("frequency resolution df = {df} Hz must be finite and greater than 0")]
    InvalidResolution {
        /// The rejected resolution (Hz).
        df: f64,
    },

    /// The requested overlap fraction is outside `[0, 1)`.
    #[error("overlap fraction = {fraction} must be in [0, 1)")]
    InvalidOverlapFraction {
        /// The rejected fraction.
        fraction: f64,
    },

    /// Two channels that must have the same number of samples do not.
    #[error("channel length mismatch: {channel} has {len} samples but x has {expected} samples")]
    LengthMismatch {
        /// The channel that differs, e.g. `y[2]`.
        channel: String,
        /// Its length (samples).
        len: usize,
        /// The length of `x` (samples).
        expected: usize,
    },

    /// A sample is NaN or infinite.
    #[error("non-finite sample {value} in channel {channel} at index {index}")]
    NonFinite {
        /// The channel, e.g. `x` or `y[0]`.
        channel: String,
        /// 0-based index of the sample in that channel (for the streaming
        /// estimator, counted from the first sample ever pushed).
        index: usize,
        /// The offending value.
        value: f64,
    },

    /// `push` was given a different number of output channels than the
    /// accumulator was created for.
    #[error("expected {expected} output channels (y), got {got}")]
    ChannelCount {
        /// Number of output channels the accumulator holds.
        expected: usize,
        /// Number passed.
        got: usize,
    },

    /// An output channel index is out of range.
    #[error("output channel index {index} is out of range: there are {count} output channels")]
    ChannelIndex {
        /// The requested index.
        index: usize,
        /// Number of output channels.
        count: usize,
    },

    /// Median averaging asked of the streaming estimator.
    #[error(
        "average = median is not available in the streaming Welch estimator: the median of \
         each frequency bin needs the periodograms of all segments at once, which a \
         bounded-memory accumulator does not keep; use average = mean, or the batch estimate"
    )]
    MedianNotStreamable,

    /// The streaming estimator has not seen one complete segment.
    #[error(
        "no complete segment: {samples} samples were pushed but nperseg = {nperseg}: \
         the signal is too short for one segment"
    )]
    NoSegments {
        /// Samples pushed so far.
        samples: usize,
        /// Segment length (samples).
        nperseg: usize,
    },

    /// The signal is too short for a preset's segmentation.
    #[error(
        "the {preset} preset needs at least {min} samples, the signal has {len}: \
         the signal is too short for one segment"
    )]
    SignalTooShortForPreset {
        /// Name of the preset.
        preset: &'static str,
        /// Minimum length (samples).
        min: usize,
        /// Actual length (samples).
        len: usize,
    },

    /// A window, detrend or preset name that is not known.
    #[error("unknown {what} \"{name}\"; known: {known}")]
    UnknownName {
        /// What was named: `window`, `detrend`, `preset`.
        what: &'static str,
        /// The name given.
        name: String,
        /// The names known.
        known: &'static str,
    },

    /// Two options that cannot be given together.
    #[error("cannot be combined with {other}: {reason}")]
    Conflict {
        /// The other option.
        other: &'static str,
        /// Why, and what to give instead.
        reason: &'static str,
    },

    /// A window whose samples are all zero (a symmetric Hann of 2 samples).
    #[error(
        "the {symmetry} {kind} window of {nperseg} samples is all zeros: every segment would be \
         weighted by 0 and every bin of the estimate would be NaN (use a longer segment or a \
         periodic window)",
        symmetry = symmetry.name()
    )]
    ZeroWindow {
        /// Its shape.
        kind: super::window::WindowKind,
        /// Its symmetry.
        symmetry: super::window::Symmetry,
        /// Segment length (samples).
        nperseg: usize,
    },

    /// A detrend that removes every sample of a segment this short.
    #[error(
        "detrend = {detrend} leaves nothing of a segment of {nperseg} sample(s): every spectrum \
         would be 0 and every bin of the estimate NaN (use segments of at least {min} samples, \
         or detrend none)",
        min = detrend.min_segment()
    )]
    DetrendRemovesAll {
        /// The detrend.
        detrend: super::detrend::Detrend,
        /// Segment length (samples).
        nperseg: usize,
    },

    /// The periodogram scale `1/(fs Σw²)` (or `1/(Σw)²`) is not finite.
    #[error(
        "the periodogram scale is {scale:e} at fs = {fs:e} Hz: not a finite positive number, so \
         every bin would be infinite or NaN (give the sample rate in Hz)"
    )]
    ScaleNotFinite {
        /// The sample rate (Hz).
        fs: f64,
        /// The scale.
        scale: f64,
    },
}
