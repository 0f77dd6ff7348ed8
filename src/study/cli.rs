//! The study subcommands. Embed them in the binary's command enum with
//! `#[command(flatten)] Study(frfsweep::study::cli::StudyCommand)` and call [`dispatch`].

use super::ablate::{self, AblateOptions};
use super::eusama::{self, EusamaOptions};
use super::fit_bilinear::{self, Bilinear, FitBilinearOptions};
use super::fit_linear::{self, FitLinearOptions, Grid, Measured};
use super::frf::{Band, BAND_RATIO};
use super::optimize::{self, OptimizeOptions, RoadHolding};
use super::{fmt, load_or, output::out_dir, with_overrides};
use crate::error::{Error, Result};
use crate::model::Response;
use crate::plot::Format;
use crate::sweep::spec::SpectralSpec;
use crate::sweep::SweepFile;
use clap::{Args, Subcommand, ValueEnum};
use std::path::PathBuf;

/// The paper's studies (arguments boxed: the enum stays small inside the binary's own).
#[derive(Debug, Clone, Subcommand)]
pub enum StudyCommand {
    /// Fit a linear or bilinear damper to the FRFs of the nonlinear model (or of measured
    /// time histories): paper Sec. 7.4, Figs. 11 and 13.
    Fit {
        /// Which damper model.
        #[command(subcommand)]
        model: FitCommand,
    },
    /// Switch the damper's friction and hysteresis off one at a time and compare the FRFs with
    /// the best bilinear damper: paper Fig. 14.
    Ablate(Box<AblateArgs>),
    /// The EUSAMA test (3 mm plate, 0-25 Hz) on every variant of a sweep file: minimum wheel
    /// load, EU index, rating, and the estimate from the tire-force FRF.
    Eusama(Box<EusamaArgs>),
    /// Comfort (ISO 2631-1 Wk), road holding and rattle space over a damper grid and a set of
    /// roads; the Pareto front.
    Optimize(Box<OptimizeArgs>),
    /// Write report.md and report.html of a run or study directory.
    Report(ReportArgs),
}

/// `fit linear` / `fit bilinear`.
#[derive(Debug, Clone, Subcommand)]
pub enum FitCommand {
    /// Linear damping coefficient per band: coarse grid, then fine grid (Fig. 11).
    Linear(Box<FitLinearArgs>),
    /// Symmetric bilinear damper (c_low, c_high, optionally the knee) by grid refinement, and
    /// the static least-squares fit to the damper table (Fig. 13).
    Bilinear(Box<FitBilinearArgs>),
}

/// Flags every study shares.
#[derive(Debug, Clone, Args)]
pub struct CommonArgs {
    /// Sweep file (TOML); the study's embedded paper file when omitted.
    pub file: Option<PathBuf>,
    /// Output directory (default: the file's output with the study's suffix).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Override a key of the file, e.g. `--set excitation.time_scale=0.25` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Figure formats, comma separated: png, svg (or `none`).
    #[arg(long, value_delimiter = ',', default_value = "png,svg")]
    pub formats: Vec<String>,
    /// No progress output on stderr.
    #[arg(long)]
    pub quiet: bool,
}

/// The reference as one variant of the file, and its resonance bands.
#[derive(Debug, Clone, Args)]
pub struct ReferenceArgs {
    /// Variant of the file to use as the reference (when the file has axes).
    #[arg(long)]
    pub variant: Option<usize>,
    /// Resonance bands reach from f_n / ratio to f_n * ratio [default: sqrt(2), half an octave].
    #[arg(long)]
    pub band_ratio: Option<f64>,
}

/// Measured time histories as the reference.
#[derive(Debug, Clone, Args)]
pub struct MeasuredArgs {
    /// CSV (with a header) or .npy file of measured histories: fit against these instead of
    /// simulating the file (the file then gives the vehicle and excitation of the candidates).
    #[arg(long)]
    pub input: Option<PathBuf>,
    /// Column of the road (excitation) displacement, m.
    #[arg(long)]
    pub input_column: Option<String>,
    /// Response column(s) (repeat the flag).
    #[arg(long)]
    pub output_column: Vec<String>,
    /// The response each output column is (sprung_displacement, unsprung_displacement,
    /// sprung_acceleration, suspension_deflection, tire_force, ...); default: the column name.
    #[arg(long)]
    pub response: Vec<String>,
    /// Sample rate of the histories (Hz).
    #[arg(long)]
    pub fs: Option<f64>,
    /// Welch frequency resolution (Hz) [default: the file's spectral.resolution].
    #[arg(long)]
    pub resolution: Option<f64>,
    /// Welch segment length (samples).
    #[arg(long)]
    pub segment_length: Option<usize>,
    /// Segment overlap (fraction in [0, 1)).
    #[arg(long)]
    pub overlap: Option<f64>,
    /// FFT length (samples).
    #[arg(long)]
    pub nfft: Option<usize>,
    /// hann, hamming, boxcar, flattop.
    #[arg(long)]
    pub window: Option<String>,
    /// none, constant, linear.
    #[arg(long)]
    pub detrend: Option<String>,
    /// `tfestimate` for MATLAB's defaults.
    #[arg(long)]
    pub preset: Option<String>,
}

/// `fit linear`.
#[derive(Debug, Clone, Args)]
pub struct FitLinearArgs {
    /// Flags every study shares.
    #[command(flatten)]
    pub common: CommonArgs,
    /// The reference: one variant of the file, and its resonance bands.
    #[command(flatten)]
    pub reference: ReferenceArgs,
    /// Measured time histories as the reference instead.
    #[command(flatten)]
    pub measured: MeasuredArgs,
    /// Coarse grid FROM,TO,STEP (N s/m).
    #[arg(long, value_delimiter = ',', default_value = "1000,3000,200")]
    pub coarse: Vec<f64>,
    /// Fine-grid step (N s/m), one coarse step either side of each band's coarse optimum.
    #[arg(long, default_value_t = 10.0)]
    pub fine_step: f64,
}

/// The objective band of the bilinear fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Objective {
    /// The whole Welch band.
    Whole,
    /// Around the sprung-mass resonance.
    Sprung,
    /// Around the unsprung-mass resonance.
    Unsprung,
}

/// The bilinear search's flags (shared by `fit bilinear` and `ablate`).
#[derive(Debug, Clone, Args)]
pub struct BilinearSearchArgs {
    /// Level-0 range of c_low FROM,TO (N s/m).
    #[arg(long, value_delimiter = ',', default_value = "1000,4000")]
    pub c_low: Vec<f64>,
    /// Level-0 range of c_high FROM,TO (N s/m).
    #[arg(long, value_delimiter = ',', default_value = "500,3000")]
    pub c_high: Vec<f64>,
    /// Knee velocity (m/s), fixed (the paper's 0.2 m/s).
    #[arg(long, default_value_t = 0.2)]
    pub knee: f64,
    /// Search the knee too, over FROM,TO (m/s).
    #[arg(long, value_delimiter = ',')]
    pub knee_range: Option<Vec<f64>>,
    /// Level-0 points per dimension.
    #[arg(long, default_value_t = 7)]
    pub coarse_points: usize,
    /// Final step of c_low and c_high (N s/m).
    #[arg(long, default_value_t = 10.0)]
    pub fine_step: f64,
    /// Final step of the knee (m/s).
    #[arg(long, default_value_t = 0.005)]
    pub knee_step: f64,
    /// Band whose residual is minimised.
    #[arg(long, value_enum, default_value_t = Objective::Whole)]
    pub objective: Objective,
}

/// `fit bilinear`.
#[derive(Debug, Clone, Args)]
pub struct FitBilinearArgs {
    /// Flags every study shares.
    #[command(flatten)]
    pub common: CommonArgs,
    /// The reference: one variant of the file, and its resonance bands.
    #[command(flatten)]
    pub reference: ReferenceArgs,
    /// Measured time histories as the reference instead.
    #[command(flatten)]
    pub measured: MeasuredArgs,
    /// The bilinear search's flags.
    #[command(flatten)]
    pub search: BilinearSearchArgs,
}

/// `ablate`.
#[derive(Debug, Clone, Args)]
pub struct AblateArgs {
    /// Flags every study shares.
    #[command(flatten)]
    pub common: CommonArgs,
    /// The reference: one variant of the file, and its resonance bands.
    #[command(flatten)]
    pub reference: ReferenceArgs,
    /// The bilinear damper to compare, `C_LOW,C_HIGH[,KNEE]` (N s/m, N s/m, m/s); without it the
    /// bilinear fit runs first.
    #[arg(long, value_delimiter = ',')]
    pub bilinear: Option<Vec<f64>>,
    /// The bilinear search's flags.
    #[command(flatten)]
    pub search: BilinearSearchArgs,
}

/// `eusama`.
#[derive(Debug, Clone, Args)]
pub struct EusamaArgs {
    /// Flags every study shares.
    #[command(flatten)]
    pub common: CommonArgs,
    /// Run down from 25 Hz (as a stand's motor does) instead of sweeping up.
    #[arg(long)]
    pub run_down: bool,
    /// Plate amplitude (m) [default: the file's, 0.003].
    #[arg(long)]
    pub amplitude: Option<f64>,
    /// Welch resolution of the tire-force FRF (Hz).
    #[arg(long, default_value_t = 0.25)]
    pub resolution: f64,
    /// Variants simulated per chunk (memory: chunk x 25 s of history).
    #[arg(long, default_value_t = 32)]
    pub chunk: usize,
    /// Variants drawn in the wheel-load and FRF figures.
    #[arg(long, default_value_t = 6)]
    pub plot_variants: usize,
}

/// The road-holding objective.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum HoldingArg {
    /// RMS dynamic tire load / static load.
    Rms,
    /// EUSAMA index.
    Eusama,
}

/// `optimize`.
#[derive(Debug, Clone, Args)]
pub struct OptimizeArgs {
    /// Flags every study shares.
    #[command(flatten)]
    pub common: CommonArgs,
    /// ISO 8608 road class A..H (repeatable; default the file's).
    #[arg(long = "class")]
    pub classes: Vec<String>,
    /// Vehicle speed (m/s) (repeatable; default the file's).
    #[arg(long = "speed")]
    pub speeds: Vec<f64>,
    /// Excitation amplitude (m) for non-road excitations (repeatable).
    #[arg(long = "amplitude")]
    pub amplitudes: Vec<f64>,
    /// Plain RMS sprung acceleration instead of the ISO 2631-1 Wk-weighted one.
    #[arg(long)]
    pub no_weighting: bool,
    /// Skip the EUSAMA test of every damper.
    #[arg(long)]
    pub no_eusama: bool,
    /// Road-holding objective of the Pareto front.
    #[arg(long, value_enum, default_value_t = HoldingArg::Rms)]
    pub road_holding: HoldingArg,
    /// Rattle-space constraint: peak suspension deflection at most this (m).
    #[arg(long)]
    pub max_deflection: Option<f64>,
    /// Rattle-space constraint: bump-stop contact at most this fraction of the time.
    #[arg(long)]
    pub max_bump_stop: Option<f64>,
    /// Welch resolution of the comfort PSD (Hz).
    #[arg(long, default_value_t = 0.25)]
    pub resolution: f64,
    /// Variants per EUSAMA chunk.
    #[arg(long, default_value_t = 32)]
    pub chunk: usize,
    /// Variants integrated at once per road (memory grows with it, about 270 kB each at the
    /// default resolution) [default: 64 per core].
    #[arg(long)]
    pub batch_size: Option<usize>,
}

/// `report`.
#[derive(Debug, Clone, Args)]
pub struct ReportArgs {
    /// A run or study directory (holding manifest.json).
    pub dir: PathBuf,
}

fn file(common: &CommonArgs, default_name: &str, default: &str) -> Result<SweepFile> {
    let f = load_or(common.file.as_deref(), default_name, default)?;
    with_overrides(f, &common.set)
}

fn reference(common: &CommonArgs, r: &ReferenceArgs) -> Result<SweepFile> {
    let f = file(common, "<built-in paper-nonlinear>", super::PAPER_NONLINEAR)?;
    match (r.variant, f.len()) {
        (Some(i), _) => super::single_variant(&f, i),
        (None, 1) => Ok(f),
        (None, n) => Err(Error::Other(format!(
            "{}: {n} variants; the reference is one of them: pass --variant INDEX",
            f.source.name
        ))),
    }
}

fn measured(m: &MeasuredArgs) -> Result<Option<Measured>> {
    let Some(input) = &m.input else {
        if m.input_column.is_some() || !m.output_column.is_empty() || m.fs.is_some() {
            return Err(Error::Other(
                "--input-column, --output-column and --fs go with --input FILE".into(),
            ));
        }
        return Ok(None);
    };
    let input_column = m
        .input_column
        .clone()
        .ok_or_else(|| Error::Other("--input needs --input-column (the road column)".into()))?;
    if m.output_column.is_empty() {
        return Err(Error::Other(
            "--input needs at least one --output-column".into(),
        ));
    }
    let fs =
        m.fs.ok_or_else(|| Error::Other("--input needs --fs (sample rate, Hz)".into()))?;
    let names = if m.response.is_empty() {
        m.output_column.clone()
    } else {
        m.response.clone()
    };
    let responses = names
        .iter()
        .map(|n| {
            Response::from_name(n).ok_or_else(|| {
                let all: Vec<_> = Response::ALL.iter().map(|r| r.name()).collect();
                Error::Other(format!(
                    "--response / --output-column \"{n}\" is not a response; known: {} (name the column's response with --response)",
                    all.join(", ")
                ))
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(Some(Measured {
        input: input.clone(),
        input_column,
        output_columns: m.output_column.clone(),
        responses,
        fs,
        spectral: SpectralSpec {
            preset: m.preset.clone(),
            resolution: m.resolution,
            segment_length: m.segment_length,
            overlap: m.overlap,
            nfft: m.nfft,
            window: m.window.clone(),
            symmetric: false,
            detrend: m.detrend.clone(),
            band: None,
        },
    }))
}

fn pair(flag: &str, v: &[f64]) -> Result<(f64, f64)> {
    match v {
        [a, b] => Ok((*a, *b)),
        _ => Err(Error::Other(format!(
            "{flag}: expected FROM,TO (got {} values)",
            v.len()
        ))),
    }
}

fn bilinear_options(
    file: SweepFile,
    measured: Option<Measured>,
    s: &BilinearSearchArgs,
    band_ratio: f64,
    out: PathBuf,
    formats: Vec<Format>,
) -> Result<FitBilinearOptions> {
    Ok(FitBilinearOptions {
        file,
        measured,
        c_low: pair("--c-low", &s.c_low)?,
        c_high: pair("--c-high", &s.c_high)?,
        knee: s.knee,
        knee_range: s
            .knee_range
            .as_ref()
            .map(|k| pair("--knee-range", k))
            .transpose()?,
        coarse_points: s.coarse_points,
        fine_step: s.fine_step,
        knee_step: s.knee_step,
        objective: match s.objective {
            Objective::Whole => Band::Whole,
            Objective::Sprung => Band::Sprung,
            Objective::Unsprung => Band::Unsprung,
        },
        band_ratio,
        out,
        formats,
    })
}

/// Runs a study command and prints its key numbers; progress goes to stderr
/// ([`crate::run::progress`]) unless `--quiet`.
pub fn dispatch(cmd: StudyCommand) -> Result<()> {
    let (name, quiet) = match &cmd {
        StudyCommand::Fit {
            model: FitCommand::Linear(a),
        } => ("fit linear", a.common.quiet),
        StudyCommand::Fit {
            model: FitCommand::Bilinear(a),
        } => ("fit bilinear", a.common.quiet),
        StudyCommand::Ablate(a) => ("ablate", a.common.quiet),
        StudyCommand::Eusama(a) => ("eusama", a.common.quiet),
        StudyCommand::Optimize(a) => ("optimize", a.common.quiet),
        StudyCommand::Report(_) => ("report", true),
    };
    let mut bar = crate::run::progress::Bar::study(name, quiet);
    let r = run_study(cmd);
    bar.finish();
    r
}

fn run_study(cmd: StudyCommand) -> Result<()> {
    match cmd {
        StudyCommand::Fit {
            model: FitCommand::Linear(a),
        } => fit_linear_cmd(&a),
        StudyCommand::Fit {
            model: FitCommand::Bilinear(a),
        } => fit_bilinear_cmd(&a),
        StudyCommand::Ablate(a) => ablate_cmd(&a),
        StudyCommand::Eusama(a) => eusama_cmd(&a),
        StudyCommand::Optimize(a) => optimize_cmd(&a),
        StudyCommand::Report(a) => report_cmd(&a),
    }
}

/// Runs `fit linear` and prints the fits per band.
fn fit_linear_cmd(a: &FitLinearArgs) -> Result<()> {
    let f = reference(&a.common, &a.reference)?;
    let coarse = match a.coarse.as_slice() {
        [from, to, step] => Grid {
            from: *from,
            to: *to,
            step: *step,
        },
        v => {
            return Err(Error::Other(format!(
                "--coarse: expected FROM,TO,STEP (got {} values)",
                v.len()
            )))
        }
    };
    let out = out_dir(a.common.out.as_deref(), &f, "fit-linear");
    let r = fit_linear::run(&FitLinearOptions {
        file: f,
        measured: measured(&a.measured)?,
        coarse,
        fine_step: a.fine_step,
        band_ratio: a.reference.band_ratio.unwrap_or(BAND_RATIO),
        out,
        formats: crate::commands::parse_formats(&a.common.formats)?,
    })?;
    crate::run::progress::finish_current();
    println!(
        "natural frequencies: body {:.3} Hz, wheel hop {:.3} Hz",
        r.bands.body_hz, r.bands.wheel_hop_hz
    );
    for f in &r.fits {
        println!(
            "  {:<28} {:>6}-{:<6} Hz: c = {:>5} N s/m (coarse {}), residual {} dB",
            f.band.describe(),
            fmt(f.range.0),
            fmt(f.range.1),
            fmt(f.coefficient),
            fmt(f.coarse_best),
            fmt(f.residual)
        );
    }
    if !r.extended.is_empty() {
        println!(
            "  (coarse grid extended to {} - {} N s/m: an optimum sat on the edge of --coarse)",
            fmt(r.extended[0]),
            fmt(r.extended[r.extended.len() - 1])
        );
    }
    println!("{}", fit_linear::verdict(&r));
    println!(
        "{} variants in {:.1} s; wrote {}",
        r.variants,
        r.seconds,
        r.out_dir.display()
    );
    Ok(())
}

/// Runs `fit bilinear` and prints the FRF and static fits.
fn fit_bilinear_cmd(a: &FitBilinearArgs) -> Result<()> {
    let f = reference(&a.common, &a.reference)?;
    let out = out_dir(a.common.out.as_deref(), &f, "fit-bilinear");
    let o = bilinear_options(
        f,
        measured(&a.measured)?,
        &a.search,
        a.reference.band_ratio.unwrap_or(BAND_RATIO),
        out.clone(),
        crate::commands::parse_formats(&a.common.formats)?,
    )?;
    let s = fit_bilinear::run(&o)?;
    crate::run::progress::finish_current();
    let b = s.best;
    println!(
        "FRF fit:  c_low {} N s/m, c_high {} N s/m, knee {} m/s; residual {} dB ({}), {} / {} / {} dB (sprung / unsprung / whole)",
        fmt(b.damper.c_low),
        fmt(b.damper.c_high),
        fmt(b.damper.knee),
        fmt(b.residual[Band::ALL.iter().position(|&x| x == s.objective).unwrap_or(2)]),
        s.objective.describe(),
        fmt(b.residual[0]),
        fmt(b.residual[1]),
        fmt(b.residual[2])
    );
    if let Some(sf) = s.static_fit {
        let r = s
            .static_residual
            .as_ref()
            .map(|x| x.0)
            .unwrap_or([f64::NAN; 3]);
        println!(
            "static fit (table least squares, same knee): c_low {} N s/m, c_high {} N s/m (RMS force error {} N); FRF residual {} / {} / {} dB",
            fmt(sf.damper.c_low),
            fmt(sf.damper.c_high),
            fmt(sf.rms_error),
            fmt(r[0]),
            fmt(r[1]),
            fmt(r[2])
        );
    }
    if let Some(sf) = s.static_fit_free_knee {
        println!(
            "static fit, knee fitted: c_low {} N s/m, c_high {} N s/m, knee {} m/s (RMS force error {} N)",
            fmt(sf.damper.c_low),
            fmt(sf.damper.c_high),
            fmt(sf.damper.knee),
            fmt(sf.rms_error)
        );
    }
    println!(
        "{} variants in {} sweeps, {:.1} s; wrote {}",
        s.variants,
        s.sweeps,
        s.seconds,
        out.display()
    );
    Ok(())
}

/// Runs `ablate` and prints the residual of each ablation.
fn ablate_cmd(a: &AblateArgs) -> Result<()> {
    let f = reference(&a.common, &a.reference)?;
    let out = out_dir(a.common.out.as_deref(), &f, "ablate");
    let band_ratio = a.reference.band_ratio.unwrap_or(BAND_RATIO);
    let bilinear = match a.bilinear.as_deref() {
        None => None,
        Some([l, h]) => Some(Bilinear {
            c_low: *l,
            c_high: *h,
            knee: a.search.knee,
        }),
        Some([l, h, k]) => Some(Bilinear {
            c_low: *l,
            c_high: *h,
            knee: *k,
        }),
        Some(v) => {
            return Err(Error::Other(format!(
                "--bilinear: expected C_LOW,C_HIGH[,KNEE] (got {} values)",
                v.len()
            )))
        }
    };
    if let Some(b) = bilinear {
        if !(b.c_low >= 0.0 && b.c_high >= 0.0 && b.knee > 0.0) {
            return Err(Error::Other(format!(
                "--bilinear: need c_low, c_high >= 0 and knee > 0 (got {}, {}, {})",
                b.c_low, b.c_high, b.knee
            )));
        }
    }
    let fit = bilinear_options(f.clone(), None, &a.search, band_ratio, out.clone(), vec![])?;
    let r = ablate::run(&AblateOptions {
        file: f,
        bilinear,
        fit: Some(fit),
        band_ratio,
        out: out.clone(),
        formats: crate::commands::parse_formats(&a.common.formats)?,
    })?;
    crate::run::progress::finish_current();
    println!(
        "residual [dB] against the full damper (sprung / unsprung / whole band), largest deviation:"
    );
    for row in &r.rows {
        println!(
            "  {:<44} {:>6} / {:>6} / {:>6}   {}",
            row.label,
            fmt(row.vs_full[0]),
            fmt(row.vs_full[1]),
            fmt(row.vs_full[2]),
            row.max_deviation
                .as_ref()
                .map(|(db, f, resp, region)| format!(
                    "{} dB at {} Hz ({resp}, {region})",
                    fmt(*db),
                    fmt(*f)
                ))
                .unwrap_or_else(|| "-".into())
        );
    }
    println!("{:.1} s; wrote {}", r.seconds, out.display());
    Ok(())
}

/// Runs `eusama` and prints the first 40 results.
fn eusama_cmd(a: &EusamaArgs) -> Result<()> {
    let f = file(&a.common, "<built-in paper-eusama>", super::PAPER_EUSAMA)?;
    let out = out_dir(a.common.out.as_deref(), &f, "eusama");
    let r = eusama::run(&EusamaOptions {
        file: f,
        run_down: a.run_down.then_some(true),
        amplitude: a.amplitude,
        resolution: a.resolution,
        chunk: a.chunk,
        plot_variants: a.plot_variants,
        out,
        formats: crate::commands::parse_formats(&a.common.formats)?,
    })?;
    crate::run::progress::finish_current();
    println!(
        "variant  W [N]   F_min [N]  EU [%]  rating              f(F_min) [Hz]  EU from FRF [%]"
    );
    for x in r.results.iter().take(40) {
        println!(
            "{:>7}  {:>6}  {:>9}  {:>6}  {:<18}  {:>13}  {:>15}",
            x.variant,
            fmt(x.static_load),
            fmt(x.min_load),
            fmt(x.eu_percent),
            if x.diverged {
                "diverged"
            } else {
                x.rating().name()
            },
            fmt(x.f_min),
            fmt(x.eu_frf_percent)
        );
    }
    if r.results.len() > 40 {
        println!("... {} variants in all (eusama.csv)", r.results.len());
    }
    println!("{:.1} s; wrote {}", r.seconds, r.out_dir.display());
    Ok(())
}

/// Runs `optimize` and prints each condition's front.
fn optimize_cmd(a: &OptimizeArgs) -> Result<()> {
    let f = file(
        &a.common,
        "<built-in paper-optimize>",
        super::PAPER_OPTIMIZE,
    )?;
    let out = out_dir(a.common.out.as_deref(), &f, "optimize");
    let r = optimize::run(&OptimizeOptions {
        file: f,
        classes: a.classes.clone(),
        speeds: a.speeds.clone(),
        amplitudes: a.amplitudes.clone(),
        weighting: !a.no_weighting,
        eusama: !a.no_eusama,
        road_holding: match a.road_holding {
            HoldingArg::Rms => RoadHolding::Rms,
            HoldingArg::Eusama => RoadHolding::Eusama,
        },
        max_deflection: a.max_deflection,
        max_bump_stop: a.max_bump_stop,
        resolution: a.resolution,
        chunk: a.chunk,
        batch: a.batch_size.unwrap_or(0),
        out: out.clone(),
        formats: crate::commands::parse_formats(&a.common.formats)?,
    })?;
    crate::run::progress::finish_current();
    for (c, cond) in r.conditions.iter().enumerate() {
        println!(
            "{:<24} {} variants, {} feasible, Pareto front {}",
            cond.label,
            r.variants,
            r.feasible[c].iter().filter(|&&x| x).count(),
            r.fronts[c].len()
        );
    }
    if r.conditions.len() > 1 {
        println!("combined front {}", r.combined_front.len());
    }
    println!(
        "{:.3e} variant-steps in {:.1} s; wrote {}",
        r.variant_steps as f64,
        r.seconds,
        out.display()
    );
    Ok(())
}

/// Writes the report of a directory and says where.
fn report_cmd(a: &ReportArgs) -> Result<()> {
    let r = super::report::run(&a.dir)?;
    println!(
        "{} tables, {} figures; wrote {} and {}",
        r.report.tables.len(),
        r.report.figures.len(),
        r.markdown.display(),
        r.html.display()
    );
    Ok(())
}
