//! The sweep file, as serde reads it. Every table denies unknown keys; every physical quantity
//! has its SI unit in the doc comment and in the key's documentation in the README.

use serde::{Deserialize, Serialize};

/// A whole sweep file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// Name of the study (used in plots and the manifest).
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: Option<String>,
    /// Output directory (relative to the working directory); `--out` overrides.
    #[serde(default)]
    pub output: Option<String>,
    /// Masses and gravity.
    pub vehicle: VehicleSpec,
    /// Suspension spring.
    pub spring: SpringSpec,
    /// Shock absorber.
    pub damper: DamperSpec,
    /// Tire.
    pub tire: TireSpec,
    /// Road input.
    pub excitation: ExcitationSpec,
    /// Time step and output rate.
    pub integration: IntegrationSpec,
    /// Swept parameters (cartesian product).
    #[serde(default)]
    pub axis: Vec<AxisSpec>,
    /// What to write.
    #[serde(default)]
    pub outputs: OutputsSpec,
    /// Welch FRF estimation (H1, H2, coherence) of every reported response against the road,
    /// accumulated while the run integrates; omit for none.
    #[serde(default)]
    pub spectral: Option<SpectralSpec>,
}

impl SweepSpec {
    /// Replaces the top-level section `key` (`[excitation]`, `[damper]`, …) by `value`,
    /// deserialized as that section alone: what deserializing the whole file with this section
    /// gives, without reading the rest again. `Ok(false)` for a key that is not a section.
    pub fn replace_section(
        &mut self,
        key: &str,
        value: toml::Value,
    ) -> Result<bool, toml::de::Error> {
        match key {
            "vehicle" => self.vehicle = value.try_into()?,
            "spring" => self.spring = value.try_into()?,
            "damper" => self.damper = value.try_into()?,
            "tire" => self.tire = value.try_into()?,
            "excitation" => self.excitation = value.try_into()?,
            "integration" => self.integration = value.try_into()?,
            "outputs" => self.outputs = value.try_into()?,
            "spectral" => self.spectral = Some(value.try_into()?),
            _ => return Ok(false),
        }
        Ok(true)
    }
}

/// `[spectral]`: Welch cross-spectra as `scipy.signal.csd` / MATLAB `tfestimate` compute them,
/// at the output rate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpectralSpec {
    /// `"tfestimate"` reproduces MATLAB's defaults (symmetric Hamming, 8 segments, 50 %
    /// overlap, nfft = max(256, 2^nextpow2)); omit for the options below.
    #[serde(default)]
    pub preset: Option<String>,
    /// Frequency resolution (Hz): segment length = output_rate / resolution. Default 0.05.
    #[serde(default)]
    pub resolution: Option<f64>,
    /// Segment length (samples); overrides `resolution`.
    #[serde(default)]
    pub segment_length: Option<usize>,
    /// Overlap of segments (fraction in [0, 1)), default 0.5.
    #[serde(default)]
    pub overlap: Option<f64>,
    /// FFT length (samples, ≥ segment length) for zero padding; default the segment length.
    #[serde(default)]
    pub nfft: Option<usize>,
    /// `"hann"` (default), `"hamming"`, `"boxcar"`, `"flattop"`.
    #[serde(default)]
    pub window: Option<String>,
    /// Symmetric window instead of periodic (scipy's default is periodic), default false.
    #[serde(default)]
    pub symmetric: bool,
    /// `"constant"` (default), `"linear"` or `"none"`, per segment.
    #[serde(default)]
    pub detrend: Option<String>,
    /// Frequency band written (Hz), default `[0, highest input frequency]`.
    #[serde(default)]
    pub band: Option<[f64; 2]>,
}

/// `[vehicle]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleSpec {
    /// Sprung mass (kg).
    pub sprung_mass: f64,
    /// Unsprung mass (kg).
    pub unsprung_mass: f64,
    /// Gravitational acceleration (m/s²), default 9.80665.
    #[serde(default = "default_gravity")]
    pub gravity: f64,
}

fn default_gravity() -> f64 {
    crate::model::STANDARD_GRAVITY
}

/// `[spring]`: compression from free length positive.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpringSpec {
    /// `"linear"` or `"table"`.
    pub kind: SpringKind,
    /// Rate (N/m), for `linear`.
    #[serde(default)]
    pub rate: Option<f64>,
    /// Compression points (m, from free length), for `table`.
    #[serde(default)]
    pub compression: Option<Vec<f64>>,
    /// Force points (N), for `table`.
    #[serde(default)]
    pub force: Option<Vec<f64>>,
    /// Multiplies the spring force (table or rate) (1), default 1; handy as a sweep axis.
    #[serde(default = "one")]
    pub scale: f64,
    /// Rubber bump stop.
    #[serde(default)]
    pub bump_stop: Option<BumpStopSpec>,
    /// Hard limit at full compression.
    #[serde(default)]
    pub hard_limit: Option<HardLimitSpec>,
    /// Rebound stop.
    #[serde(default)]
    pub rebound_stop: Option<ReboundStopSpec>,
}

fn one() -> f64 {
    1.0
}

/// Spring characteristic kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SpringKind {
    /// Linear rate.
    Linear,
    /// Measured table.
    Table,
}

/// `spring.bump_stop`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BumpStopSpec {
    /// Spring compression at first contact (m, from free length).
    pub gap: f64,
    /// Stiffness at contact (N/m).
    pub stiffness: f64,
    /// Cubic progression (N/m³), default 0.
    #[serde(default)]
    pub progression: f64,
}

/// `spring.hard_limit`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HardLimitSpec {
    /// Spring compression where it engages (m, from free length).
    pub compression: f64,
    /// Stiffness (N/m), default 1e7.
    #[serde(default = "default_hard_stiffness")]
    pub stiffness: f64,
}

fn default_hard_stiffness() -> f64 {
    1.0e7
}

/// `spring.rebound_stop`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReboundStopSpec {
    /// Spring compression below which it engages (m, from free length).
    pub compression: f64,
    /// Stiffness (N/m).
    pub stiffness: f64,
}

/// `[damper]`: compression velocity positive; forces resisting compression positive.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DamperSpec {
    /// `"linear"`, `"bilinear"`, `"table"` or `"adjustable"`.
    pub kind: DamperKind,
    /// Coefficient (N s/m), for `linear`.
    #[serde(default)]
    pub coefficient: Option<f64>,
    /// Low-speed coefficient (N s/m), for `bilinear`.
    #[serde(default)]
    pub c_low: Option<f64>,
    /// High-speed coefficient (N s/m), for `bilinear`.
    #[serde(default)]
    pub c_high: Option<f64>,
    /// Knee velocity (m/s), for `bilinear`, default 0.2.
    #[serde(default)]
    pub knee_velocity: Option<f64>,
    /// Compression branch, for `table`.
    #[serde(default)]
    pub compression: Option<DamperBranch>,
    /// Rebound branch, for `table`.
    #[serde(default)]
    pub rebound: Option<DamperBranch>,
    /// Soft characteristic, for `adjustable`.
    #[serde(default)]
    pub soft: Option<DamperTableSpec>,
    /// Firm characteristic, for `adjustable`.
    #[serde(default)]
    pub firm: Option<DamperTableSpec>,
    /// Control of `adjustable`.
    #[serde(default)]
    pub control: Option<ControlSpec>,
    /// Multiplies every viscous force (1), default 1; handy as a sweep axis.
    #[serde(default = "one")]
    pub scale: f64,
    /// First-order force lag; omit to switch off.
    #[serde(default)]
    pub hysteresis: Option<HysteresisSpec>,
    /// Dry friction; omit to switch off.
    #[serde(default)]
    pub friction: Option<FrictionSpec>,
}

/// Damper characteristic kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DamperKind {
    /// `F = c v`.
    Linear,
    /// Symmetric bilinear.
    Bilinear,
    /// Asymmetric table.
    Table,
    /// Two tables blended by a control signal.
    Adjustable,
}

/// One branch of a damper table: positive velocities and positive force magnitudes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DamperBranch {
    /// Velocities (m/s), positive, increasing.
    pub velocity: Vec<f64>,
    /// Force magnitudes (N), positive, non-decreasing.
    pub force: Vec<f64>,
}

/// A full asymmetric table (for the adjustable damper's two ends).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DamperTableSpec {
    /// Compression branch.
    pub compression: DamperBranch,
    /// Rebound branch.
    pub rebound: DamperBranch,
}

/// `damper.control`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlSpec {
    /// Initial command and state (1, 0 = soft, 1 = firm), default 0.
    #[serde(default)]
    pub initial: f64,
    /// Command after the step (1).
    pub command: f64,
    /// Time of the step (s), default 0.
    #[serde(default)]
    pub step_time: f64,
    /// Valve response time constant (s), default 0.015.
    #[serde(default = "default_response_time")]
    pub response_time: f64,
}

fn default_response_time() -> f64 {
    0.015
}

/// `damper.hysteresis`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HysteresisSpec {
    /// Lag time constant (s).
    pub time_constant: f64,
}

/// `damper.friction`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionSpec {
    /// Friction force (N).
    pub force: f64,
    /// Smoothing velocity of the tanh (m/s), default 0.005.
    #[serde(default = "default_smoothing")]
    pub smoothing_velocity: f64,
}

fn default_smoothing() -> f64 {
    0.005
}

/// `[tire]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TireSpec {
    /// Vertical stiffness (N/m).
    pub stiffness: f64,
    /// Vertical damping (N s/m), default 0.
    #[serde(default)]
    pub damping: f64,
    /// Whether the tire can leave the road, default true.
    #[serde(default = "yes")]
    pub lift_off: bool,
}

fn yes() -> bool {
    true
}

/// `[excitation]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExcitationSpec {
    /// `"stepped-sine"` (alias `"sine"`), `"chirp"`, `"composite-chirp"`, `"paper-chirp"`,
    /// `"eusama"`, `"iso8608"` or `"multisine"`.
    pub kind: ExcitationKind,
    /// Amplitude (m): sine, chirp, paper-chirp (each part), eusama (default 0.003); for the
    /// multisine the RMS road displacement.
    #[serde(default)]
    pub amplitude: Option<f64>,
    /// Frequency (Hz), for the sine.
    #[serde(default)]
    pub frequency: Option<f64>,
    /// Settling before measuring, in periods (sine), default 20.
    #[serde(default)]
    pub settle_cycles: Option<f64>,
    /// Measurement window in periods (sine), default 10.
    #[serde(default)]
    pub measure_cycles: Option<f64>,
    /// Minimum settling time (s), default 0: settling lasts the longer of this and
    /// `settle_cycles` periods.
    #[serde(default)]
    pub settle_time: Option<f64>,
    /// Minimum measurement time (s), default 0: the window is the longer of this and
    /// `measure_cycles` periods.
    #[serde(default)]
    pub measure_time: Option<f64>,
    /// Harmonics fitted for THD (sine), default 5.
    #[serde(default)]
    pub harmonics: Option<usize>,
    /// Start frequency (Hz), chirp.
    #[serde(default)]
    pub start_frequency: Option<f64>,
    /// End frequency (Hz), chirp.
    #[serde(default)]
    pub end_frequency: Option<f64>,
    /// Duration (s): chirp, eusama (default 25), iso8608.
    #[serde(default)]
    pub duration: Option<f64>,
    /// Raised-cosine taper at both ends (s), chirp.
    #[serde(default)]
    pub taper: Option<f64>,
    /// Segments of a composite chirp.
    #[serde(default)]
    pub segments: Option<Vec<SegmentSpec>>,
    /// Rest after the last chirp segment (s), recorded and analysed, default 0: lets the last
    /// frequencies reach the middle of a Welch segment instead of its tapered end.
    #[serde(default)]
    pub tail: Option<f64>,
    /// Time scale of the paper's chirp (1 = 580 s), default 1.
    #[serde(default)]
    pub time_scale: Option<f64>,
    /// Paper chirp: run its three parts one after another (0-3 Hz over 0-300 s, 3-10 Hz over
    /// 300-440 s, 10-35 Hz over 440-580 s, times scaled by `time_scale`) instead of the
    /// paper's 3-10 Hz and 10-35 Hz together over 300-580 s, so that one part drives the road
    /// at a time: one input amplitude per frequency, no step in a nonlinear model's FRF at
    /// 3 Hz. Default false (the paper's chirp).
    #[serde(default)]
    pub sequential: Option<bool>,
    /// EUSAMA: sweep down from 25 Hz instead of up, default false.
    #[serde(default)]
    pub run_down: Option<bool>,
    /// ISO 8608 class, "A".."H".
    #[serde(default)]
    pub class: Option<String>,
    /// Vehicle speed (m/s), iso8608.
    #[serde(default)]
    pub speed: Option<f64>,
    /// Random seed, iso8608 and multisine, default 1.
    #[serde(default)]
    pub seed: Option<u64>,
    /// Number of harmonics synthesising the road, iso8608, default 300.
    #[serde(default)]
    pub road_harmonics: Option<usize>,
    /// Lowest spatial frequency (cycles/m), iso8608, default 0.011.
    #[serde(default)]
    pub min_spatial_frequency: Option<f64>,
    /// Highest spatial frequency (cycles/m), iso8608, default 2.83.
    #[serde(default)]
    pub max_spatial_frequency: Option<f64>,
    /// Time from which observers measure (s) for non-sine inputs, default 0.
    #[serde(default)]
    pub measure_start: Option<f64>,
    /// Excited band `[lo, hi]` (Hz), multisine.
    #[serde(default)]
    pub band: Option<[f64; 2]>,
    /// Line spacing (Hz), multisine: the period is `1/resolution` s and must be a whole
    /// number of output samples and of time steps.
    #[serde(default)]
    pub resolution: Option<f64>,
    /// Measured periods per realization, multisine, default 2.
    #[serde(default)]
    pub periods: Option<usize>,
    /// Periods discarded before measuring (the transient), multisine, default 1.
    #[serde(default)]
    pub transient_periods: Option<usize>,
    /// Independent random-phase draws, multisine, default 1: each is a variant of an implicit
    /// last axis `excitation.realization`, which the best linear approximation averages over.
    #[serde(default)]
    pub realizations: Option<usize>,
    /// Which draw this variant runs (0-based), multisine: set by the implicit realization axis.
    #[serde(default)]
    pub realization: Option<u64>,
    /// Amplitude profile, multisine: `"flat"` (default) or `"road"` (`A_k ∝ 1/f_k`).
    #[serde(default)]
    pub profile: Option<String>,
    /// Excited lines, multisine: `"all"` (default), `"odd"`, `"even"` or `"random-odd"`.
    #[serde(default)]
    pub lines: Option<String>,
}

/// Excitation kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ExcitationKind {
    /// A sine per variant, settled then measured (the describing-function method).
    #[serde(alias = "sine")]
    SteppedSine,
    /// One linear chirp.
    Chirp,
    /// A sum of chirp segments.
    CompositeChirp,
    /// The paper's three-part chirp.
    PaperChirp,
    /// EUSAMA sweep.
    Eusama,
    /// ISO 8608 random road.
    Iso8608,
    /// Random-phase multisine (periodic; the best linear approximation over realizations).
    Multisine,
}

/// A composite chirp segment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentSpec {
    /// Amplitude (m).
    pub amplitude: f64,
    /// Start (s).
    pub start_time: f64,
    /// End (s).
    pub end_time: f64,
    /// Frequency at start (Hz).
    pub start_frequency: f64,
    /// Frequency at end (Hz).
    pub end_frequency: f64,
    /// Taper (s), default 0.
    #[serde(default)]
    pub taper: f64,
}

/// `[integration]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntegrationSpec {
    /// RK4 time step (s).
    pub dt: f64,
    /// Output sample rate for observers and recordings (Hz); `1/(dt · output_rate)` must be an
    /// integer. Default: the integration rate.
    #[serde(default)]
    pub output_rate: Option<f64>,
    /// `"f64"` (default) or `"f32"` (as the GPU).
    #[serde(default)]
    pub precision: crate::engine::Precision,
}

/// One `[[axis]]`: a dotted parameter and its values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisSpec {
    /// Dotted key of the file, e.g. `excitation.frequency` or `damper.scale`.
    pub parameter: String,
    /// Linear range.
    #[serde(default)]
    pub range: Option<RangeSpec>,
    /// Logarithmic range.
    #[serde(default)]
    pub log_range: Option<RangeSpec>,
    /// Explicit values.
    #[serde(default)]
    pub values: Option<Vec<f64>>,
    /// Seeded random or Latin-hypercube samples (all sampled axes are drawn jointly).
    #[serde(default)]
    pub samples: Option<SamplesSpec>,
}

/// `samples = { method, count, seed, from, to, log }`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SamplesSpec {
    /// `"latin-hypercube"` or `"random"`.
    pub method: SampleMethod,
    /// Number of samples.
    pub count: usize,
    /// Seed of the ChaCha8 generator, default 1.
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Lower end.
    pub from: f64,
    /// Upper end.
    pub to: f64,
    /// Sample uniformly in log space, default false.
    #[serde(default)]
    pub log: bool,
}

fn default_seed() -> u64 {
    1
}

/// How samples are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SampleMethod {
    /// Independent uniform draws.
    Random,
    /// Latin hypercube.
    LatinHypercube,
}

impl SampleMethod {
    /// Name as in the file.
    pub fn name(self) -> &'static str {
        match self {
            SampleMethod::Random => "random",
            SampleMethod::LatinHypercube => "latin-hypercube",
        }
    }
}

/// `{ from, to, steps }`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RangeSpec {
    /// First value.
    pub from: f64,
    /// Last value (included).
    pub to: f64,
    /// Number of values (≥ 1; 1 gives `from`).
    pub steps: usize,
}

/// `[outputs]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputsSpec {
    /// Responses reported (names as in [`crate::model::Response`]); default the paper's five.
    #[serde(default = "default_responses")]
    pub responses: Vec<String>,
    /// Variant indices whose whole time history is written.
    #[serde(default)]
    pub record: Vec<usize>,
    /// Deflection histogram: `{ bins, min, max }` (m).
    #[serde(default)]
    pub histogram: Option<HistogramSpec>,
    /// Band (Hz) over which a linear model's estimated FRFs are compared with the analytic
    /// ones (worst errors printed and written to `analytic_comparison.csv`); default all.
    #[serde(default)]
    pub compare_band: Option<[f64; 2]>,
    /// File formats: `"npy"`, `"csv"`, `"mat"` (every array in one MATLAB v5 `run.mat`),
    /// `"png"`, `"svg"`; default `npy`, `csv`, `png`, `svg`.
    #[serde(default = "default_formats")]
    pub formats: Vec<String>,
}

impl Default for OutputsSpec {
    fn default() -> Self {
        Self {
            responses: default_responses(),
            record: vec![],
            histogram: None,
            compare_band: None,
            formats: default_formats(),
        }
    }
}

fn default_responses() -> Vec<String> {
    crate::model::Response::PAPER
        .iter()
        .map(|r| r.name().to_string())
        .collect()
}

fn default_formats() -> Vec<String> {
    vec!["npy".into(), "csv".into(), "png".into(), "svg".into()]
}

/// `outputs.histogram`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HistogramSpec {
    /// Number of bins.
    pub bins: usize,
    /// Lower edge (m of suspension deflection, compression positive).
    pub min: f64,
    /// Upper edge (m).
    pub max: f64,
}
