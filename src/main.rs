//! The `frfsweep` command line: parse arguments, call the library, report.

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use frfsweep::run::{self, RunOptions};
use frfsweep::sweep::SweepFile;
use std::path::PathBuf;

#[derive(Parser)]
#[command(
    name = "frfsweep",
    version,
    about = "Quarter-car suspension variants in bulk, turned into frequency response functions"
)]
struct Cli {
    /// Force the CPU engine's instruction set: avx512, avx2 or portable (as FRFSWEEP_ISA
    /// does); one this CPU cannot run is an error. Default: the best this CPU has.
    #[arg(long, global = true, value_name = "ISA")]
    isa: Option<String>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a sweep file (the embedded default sweep when no file is given).
    Run {
        /// Sweep file (TOML).
        file: Option<PathBuf>,
        /// Output directory (overrides the file's `output`).
        #[arg(long)]
        out: Option<PathBuf>,
        /// No progress output.
        #[arg(long)]
        quiet: bool,
        /// Variants per batch (memory grows with it; batches are the unit of --resume). Default:
        /// the engine's (4096 on the CPU; on a GPU from the adapter, see `frfsweep devices`).
        #[arg(long, value_parser = parse_batch_size)]
        batch_size: Option<usize>,
        /// Run even beyond the soft limits that `check` reports (memory over what is
        /// available, more than 1e14 RK4 steps in all).
        #[arg(long)]
        allow_large: bool,
        /// Continue an interrupted run in the output directory from its last finished batch.
        #[arg(long)]
        resume: bool,
        /// Run shard I of N (0-based), e.g. `--shard $SLURM_ARRAY_TASK_ID/16`; join the shard
        /// directories with `frfsweep merge`.
        #[arg(long, value_parser = parse_shard)]
        shard: Option<(usize, usize)>,
        /// Replace an earlier run in the output directory (removes only the files frfsweep
        /// wrote there); without it such a directory is refused unless --resume.
        #[arg(long, conflicts_with = "resume")]
        overwrite: bool,
        /// auto (a hardware GPU when one exists, else the CPU engine), cpu (block engine, SIMD
        /// across variants), cpu-reference (scalar reference engine) or gpu.
        #[arg(long, default_value = "auto")]
        engine: frfsweep::select::EngineChoice,
        /// Override a key of the file, e.g. `--set excitation.harmonics=3` (repeatable; as the
        /// studies' --set).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Output formats, comma separated: npy, csv, png, svg (or `none`); overrides the
        /// file's `outputs.formats`.
        #[arg(long, value_delimiter = ',')]
        formats: Option<Vec<String>>,
    },
    /// List the GPU adapters wgpu finds (honours WGPU_BACKEND).
    Devices,
    #[command(flatten)]
    Study(frfsweep::study::cli::StudyCommand),
    /// Validate a sweep file and print what a run would take, without running it.
    Check {
        /// Sweep file (TOML); the embedded default when omitted.
        file: Option<PathBuf>,
        /// Variants per batch the estimate assumes (as `run --batch-size`).
        #[arg(long, default_value_t = 4096, value_parser = parse_batch_size)]
        batch_size: usize,
        /// Report the soft limits (memory, RK4 steps in all) without refusing the file.
        #[arg(long)]
        allow_large: bool,
    },
    /// Join the directories of `run --shard I/N` into one run directory.
    Merge {
        /// The shard directories (all N of them).
        #[arg(required = true)]
        shards: Vec<PathBuf>,
        /// The merged run directory (not a shard, nor inside one).
        #[arg(long)]
        out: PathBuf,
        /// Replace an earlier run in the output directory (the files frfsweep wrote only).
        #[arg(long)]
        overwrite: bool,
    },
    /// Compare two run directories array by array; exit 1 beyond tolerance.
    ///
    /// Finite values differ beyond `atol + rtol |b|`. Phase arrays (unit rad in a manifest, or
    /// named phase_* / *_phase_*) are compared by their wrapped difference against
    /// --phase-atol. NaN against NaN and an infinity against the same infinity are equal by
    /// rule (counted in the report); any other pair with a non-finite side is a difference,
    /// located by its grid coordinates.
    Compare {
        /// Run directory A.
        a: PathBuf,
        /// Run directory B (the reference: relative differences are taken against it).
        b: PathBuf,
        /// Relative tolerance (finite, >= 0).
        #[arg(long, default_value_t = 1e-6)]
        rtol: f64,
        /// Absolute tolerance (in each array's unit; finite, >= 0).
        #[arg(long, default_value_t = 0.0)]
        atol: f64,
        /// Tolerance of phase arrays: wrapped |a - b| in rad [default: the value of --rtol].
        #[arg(long)]
        phase_atol: Option<f64>,
    },
    /// Print the embedded default sweep file (a starting point to copy).
    Default,
    /// Analytic FRF (Bode data and plots) of a sweep file's quarter car: exact when the model is
    /// linear, linearised about static equilibrium otherwise.
    Analytic {
        /// Sweep file (TOML); the embedded default when omitted.
        file: Option<PathBuf>,
        /// Output directory (default: the file's output with `-analytic` appended).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Lowest frequency (Hz).
        #[arg(long, default_value_t = 0.1)]
        fmin: f64,
        /// Highest frequency (Hz).
        #[arg(long, default_value_t = 50.0)]
        fmax: f64,
        /// Log-spaced frequencies.
        #[arg(long, default_value_t = 500)]
        points: usize,
    },
    /// Write a copy of a sweep file whose excitation reaches a worst relative FRF error over a
    /// band on the file's car linearised about static equilibrium, as cheaply as it can (a
    /// random-phase multisine); prints the simulated duration and the predicted error.
    DesignExcitation {
        /// The sweep file.
        file: PathBuf,
        /// Worst relative FRF error wanted (e.g. 0.001 for 0.1 %).
        #[arg(long)]
        target: f64,
        /// Band LO,HI (Hz).
        #[arg(long, value_delimiter = ',', required = true)]
        band: Vec<f64>,
        /// The new sweep file.
        #[arg(long)]
        out: PathBuf,
    },
    /// Estimate H1, H2 and coherence from measured time histories (CSV with a header, or .npy
    /// with columns named 0, 1, ...).
    ///
    /// Writes <out>/manifest.json last; an --out holding files is refused unless --overwrite.
    /// Inputs whose estimate would be NaN in every bin are refused before anything is written.
    Estimate {
        /// The file of time histories.
        #[arg(long)]
        input: PathBuf,
        /// Column of the excitation (e.g. road or actuator displacement).
        #[arg(long)]
        input_column: String,
        /// Column(s) of the responses; repeat the flag for several.
        #[arg(long, required = true)]
        output_column: Vec<String>,
        /// Sample rate (Hz).
        #[arg(long)]
        fs: f64,
        /// Output directory.
        #[arg(long, default_value = "out/estimate")]
        out: PathBuf,
        /// Replace a previous estimate in --out (its files are deleted first).
        #[arg(long)]
        overwrite: bool,
        /// `tfestimate` for MATLAB's defaults (symmetric Hamming of floor(N/4.5) samples, 50 %
        /// overlap, nfft max(256, next power of 2), no detrend); --segment-length, --window,
        /// --overlap/--noverlap, --nfft and --detrend given with it override its defaults (a
        /// segment length recomputes the overlap and nfft defaults; the window stays symmetric);
        /// --resolution is refused with it.
        #[arg(long)]
        preset: Option<frfsweep::spectral::Preset>,
        /// Frequency resolution (Hz); segment length = fs / resolution [default 0.05].
        #[arg(long)]
        resolution: Option<f64>,
        /// Segment length (samples); overrides --resolution.
        #[arg(long)]
        segment_length: Option<usize>,
        /// Segment overlap (fraction in [0, 1); noverlap = floor(fraction x length), a product
        /// within 1e-9 of an integer taken as that integer) [default 0.5].
        #[arg(long, conflicts_with = "noverlap")]
        overlap: Option<f64>,
        /// Segment overlap in samples (scipy's noverlap).
        #[arg(long)]
        noverlap: Option<usize>,
        /// FFT length (samples, zero padding).
        #[arg(long)]
        nfft: Option<usize>,
        /// hann, hamming, boxcar, flattop [default hann].
        #[arg(long)]
        window: Option<frfsweep::spectral::WindowKind>,
        /// Symmetric window instead of periodic (applies to the default hann too).
        #[arg(long)]
        symmetric: bool,
        /// none, constant, linear [default constant; none with --preset tfestimate].
        #[arg(long)]
        detrend: Option<frfsweep::spectral::Detrend>,
        /// Figure formats, comma separated: png, svg (or none).
        #[arg(long, value_delimiter = ',', default_value = "png,svg")]
        formats: Vec<String>,
        /// No progress output on stderr (stages: reading, spectra, writing).
        #[arg(long)]
        quiet: bool,
    },
}

fn parse_batch_size(s: &str) -> std::result::Result<usize, String> {
    match s.trim().parse::<usize>() {
        Ok(0) => Err("must be at least 1 (variants per batch)".into()),
        Ok(n) => Ok(n),
        Err(e) => Err(format!("\"{s}\": {e}")),
    }
}

fn parse_shard(s: &str) -> std::result::Result<(usize, usize), String> {
    let (i, n) = s
        .split_once('/')
        .ok_or_else(|| format!("\"{s}\": expected I/N, e.g. 3/16"))?;
    let i: usize = i
        .trim()
        .parse()
        .map_err(|_| format!("\"{s}\": I is not a number"))?;
    let n: usize = n
        .trim()
        .parse()
        .map_err(|_| format!("\"{s}\": N is not a number"))?;
    if n == 0 || i >= n {
        return Err(format!("\"{s}\": need 0 <= I < N"));
    }
    Ok((i, n))
}

/// First Ctrl-C: finish and record the batch in flight, then stop (resumable). Second: abandon
/// the batch in flight at the engine's next progress point (finished batches are kept). Third:
/// exit at once.
fn install_ctrl_c() {
    let _ = ctrlc::set_handler(|| {
        static PRESSED: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        match PRESSED.fetch_add(1, std::sync::atomic::Ordering::SeqCst) {
            0 => {
                eprintln!("\nstopping after the batch in flight (Ctrl-C again to abandon it)");
                frfsweep::run::request_stop();
            }
            1 => {
                eprintln!(
                    "\nabandoning the batch in flight (finished batches are kept; --resume continues)"
                );
                frfsweep::run::request_abandon();
            }
            _ => std::process::exit(130),
        }
    });
}

fn load(file: &Option<PathBuf>) -> Result<SweepFile> {
    Ok(match file {
        Some(p) => SweepFile::load(p)?,
        None => SweepFile::builtin_default()?,
    })
}

fn main() -> std::process::ExitCode {
    // Rust ignores SIGPIPE, so printing into a closed pipe (`frfsweep check F | head`) would
    // panic; restore the default (end quietly), as command-line tools do.
    #[cfg(unix)]
    // SAFETY: called first thing in main, before any thread exists; SIG_DFL is always valid.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    match real_main() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", one_line(&e));
            std::process::ExitCode::FAILURE
        }
    }
}

/// The error's chain on one line (as `{:#}`), each cause once: a message that already ends
/// with its cause's text (`path: No such file` over the same `No such file`) is not repeated.
fn one_line(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain() {
        let c = cause.to_string();
        if out.ends_with(&c) {
            continue;
        }
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(&c);
    }
    out
}

/// Mesa's drivers complain on stderr when `XDG_RUNTIME_DIR` is unset: give them a private one.
fn quiet_gpu_drivers() {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        let dir = std::env::temp_dir().join(format!("frfsweep-xdg-{}", std::process::id()));
        if std::fs::create_dir_all(&dir).is_ok() {
            #[cfg(unix)]
            {
                use std::os::unix::fs::PermissionsExt;
                let _ = std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700));
            }
            // Single-threaded here: no other thread reads the environment yet.
            std::env::set_var("XDG_RUNTIME_DIR", &dir);
        }
    }
}

fn real_main() -> Result<()> {
    quiet_gpu_drivers();
    let cli = Cli::parse();
    if let Some(isa) = &cli.isa {
        use frfsweep::engine::block::isa::{Isa, ISA_ENV};
        let isa = Isa::forced(isa, "--isa")?;
        // Before any thread exists: the engines read the choice where they are built.
        std::env::set_var(ISA_ENV, isa.name());
    }
    match cli.command {
        Command::Run {
            file,
            out,
            quiet,
            batch_size,
            resume,
            shard,
            overwrite,
            engine,
            allow_large,
            set,
            formats,
        } => {
            let f = frfsweep::study::with_overrides(load(&file)?, &set)?;
            let f = match &formats {
                Some(names) => frfsweep::study::with_formats(f, names)?,
                None => f,
            };
            let launch = run::launch::prepare(&f, engine, batch_size, allow_large)?;
            if !quiet {
                eprintln!("{}", launch.notice);
            }
            let opts = RunOptions {
                out,
                quiet,
                batch_size: launch.batch_size,
                resume,
                shard: shard.unwrap_or((0, 1)),
                overwrite,
            };
            run_sweep(launch.engine.as_ref(), &f, &opts)?;
        }
        Command::Check {
            file,
            batch_size,
            allow_large,
        } => check(&file, batch_size, allow_large)?,
        Command::Default => print!("{}", frfsweep::sweep::DEFAULT_SWEEP),
        Command::Study(c) => frfsweep::study::cli::dispatch(c)?,
        Command::Devices => print!("{}", frfsweep::select::devices()),
        Command::Merge {
            shards,
            out,
            overwrite,
        } => merge(&shards, &out, overwrite)?,
        Command::Compare {
            a,
            b,
            rtol,
            atol,
            phase_atol,
        } => {
            let t = frfsweep::commands::compare::Tolerances::new(rtol, atol, phase_atol);
            let c = frfsweep::commands::compare::compare(&a, &b, &t)?;
            print!("{}", c.report());
            if !c.passed() {
                std::process::exit(1);
            }
        }
        Command::Analytic {
            file,
            out,
            fmin,
            fmax,
            points,
        } => analytic(
            &load(&file)?,
            &frfsweep::commands::analytic::AnalyticOptions {
                out,
                f_min: fmin,
                f_max: fmax,
                points,
            },
        )?,
        Command::DesignExcitation {
            file,
            target,
            band,
            out,
        } => design_excitation(file, target, &band, out)?,
        Command::Estimate {
            input,
            input_column,
            output_column,
            fs,
            out,
            overwrite,
            preset,
            resolution,
            segment_length,
            overlap,
            noverlap,
            nfft,
            window,
            symmetric,
            detrend,
            formats,
            quiet,
        } => {
            let welch = frfsweep::spectral::WelchRequest {
                preset,
                resolution,
                segment_length,
                overlap,
                noverlap,
                nfft,
                window,
                symmetric,
                detrend,
            };
            let opts = frfsweep::commands::estimate::EstimateOptions {
                input,
                input_column,
                output_columns: output_column,
                fs,
                welch,
                out,
                formats,
                overwrite,
            };
            estimate(&opts, quiet)?;
        }
    }
    Ok(())
}

/// `frfsweep run`: runs the file on `engine`, prints the analytic comparison and (unless
/// quiet) the throughput.
fn run_sweep(
    engine: &dyn frfsweep::engine::Engine,
    f: &SweepFile,
    opts: &RunOptions,
) -> Result<()> {
    install_ctrl_c();
    let s = run::run_on(engine, f, opts).with_context(|| format!("running {}", f.source.name))?;
    if let Some(v) = &s.validation {
        print_validation(v);
    }
    if !opts.quiet {
        eprintln!(
            "{} variants ({} diverged), {:.3e} variant-steps in {:.2} s ({:.3e} variant-steps/s); wrote {}",
            s.variants,
            s.diverged,
            s.variant_steps as f64,
            s.integrate_seconds,
            s.variant_steps as f64 / s.integrate_seconds.max(1e-9),
            s.out_dir.display()
        );
    }
    Ok(())
}

/// The agreement of a linear run with its analytic FRF, per response.
fn print_validation(v: &frfsweep::run::validation::Validation) {
    println!(
        "linear model vs analytic FRF ({}, {:.2}-{:.2} Hz, {} points):",
        v.method,
        v.band.0,
        v.band.1,
        v.agreement.first().map(|a| a.points).unwrap_or(0)
    );
    for a in &v.agreement {
        // stepped sine has no coherence: say nothing rather than "NaN"
        let coherence = if a.min_coherence.is_finite() {
            format!(", min coherence {:.5}", a.min_coherence)
        } else {
            String::new()
        };
        println!(
            "  {:<24} worst gain error {:.3e} at {:.3} Hz, worst phase error {:.2e} rad{coherence}",
            a.response, a.worst_gain_error, a.at_frequency, a.worst_phase_error,
        );
    }
}

/// `frfsweep check`: validates the file and prints what a run would take.
fn check(file: &Option<PathBuf>, batch_size: usize, allow_large: bool) -> Result<()> {
    use frfsweep::sweep::budget;
    let t = std::time::Instant::now();
    let f = load(file)?;
    let est = budget::estimate(&f, batch_size, rayon::current_num_threads())?;
    let limits = budget::Limits::here(allow_large);
    est.refuse(&f, &limits)?;
    let p0 = f.plan(0)?;
    println!("{}: ok", f.source.name);
    println!("  variants        {} (grid {:?})", f.len(), f.shape());
    for a in &f.axes {
        println!(
            "  axis            {} : {} values, {} .. {}",
            a.parameter,
            a.values.len(),
            a.values[0],
            a.values[a.values.len() - 1]
        );
    }
    println!(
        "  RK4 steps       {} {:.3e} in all, {} .. {} per variant{}",
        if est.exact { "exactly" } else { "about" },
        est.steps_total,
        est.steps_min,
        est.steps_max,
        if est.exact {
            String::new()
        } else {
            format!(
                " ({} plans built and checked: the grid's corners and a random sample)",
                est.plans_built
            )
        }
    );
    print_statics(&p0);
    println!(
        "  memory          about {} (batches of {} variants: {} integrating, {} assembling){}",
        budget::bytes(est.memory()),
        est.batch.min(f.len()),
        budget::bytes(est.integrate_bytes),
        budget::bytes(est.assemble_bytes),
        limits
            .memory
            .map(|m| format!("; {} available", budget::bytes(m as u128)))
            .unwrap_or_default()
    );
    // a rate measured here, on the engine `run --engine cpu` uses
    let engine = frfsweep::select::cpu(f.spec.integration.precision)?;
    let cal = frfsweep::run::calibrate::calibrate(engine.as_ref(), &f, est.batch)?;
    println!(
        "  estimated time: about {} at {:.2e} variant-steps/s, the rate measured here by a calibration run ({} variants, {:.2e} variant-steps on {} in {:.2} s)",
        budget::duration(est.steps_total / cal.rate()),
        cal.rate(),
        cal.variants,
        cal.steps as f64,
        cal.engine,
        cal.seconds
    );
    for e in est.exceeded(&f, &limits) {
        println!("  OVER A LIMIT (--allow-large): {e}");
    }
    println!("  checked in      {:.3} s", t.elapsed().as_secs_f64());
    Ok(())
}

/// The time step and static equilibrium of variant 0, for `check`.
fn print_statics(p0: &frfsweep::sweep::Plan) {
    let eq = p0.solved.system.equilibrium;
    let st = p0.solved.stiffest;
    println!(
        "  time step       {} s; stable below {:.3e} s (|lambda|max {:.1} rad/s)",
        p0.dt, st.dt_limit, st.lambda
    );
    println!(
        "  static          spring compression {:.4} m, tire deflection {:.4} m, wheel load {:.1} N{}",
        eq.spring_compression,
        eq.tire_deflection,
        eq.wheel_load,
        if eq.on_bump_stop { " (ON THE BUMP STOP at rest)" } else { "" }
    );
    if let Some(b) = p0.car.spring.bump_stop {
        println!(
            "  bump stop       {:.4} m of travel above static",
            b.gap - eq.spring_compression
        );
    }
}

/// `frfsweep merge`: joins the shard directories.
fn merge(shards: &[PathBuf], out: &std::path::Path, overwrite: bool) -> Result<()> {
    let s = frfsweep::commands::merge::merge(shards, out, overwrite)?;
    println!(
        "merged {} shards: {} variants; wrote {}",
        shards.len(),
        s.variants,
        s.out_dir.display()
    );
    Ok(())
}

/// `frfsweep analytic`: writes the analytic FRF and prints the modes.
fn analytic(f: &SweepFile, o: &frfsweep::commands::analytic::AnalyticOptions) -> Result<()> {
    let r = frfsweep::commands::analytic::run(f, o)?;
    println!(
        "{} model: body {:.3} Hz (zeta {:.3}), wheel hop {:.3} Hz (zeta {:.3}); wrote {}",
        if r.exact { "linear" } else { "linearised" },
        r.natural_frequencies_hz[0],
        r.damping_ratios[0],
        r.natural_frequencies_hz[1],
        r.damping_ratios[1],
        r.out_dir.display()
    );
    Ok(())
}

/// `frfsweep design-excitation`: writes the designed file and prints the design.
fn design_excitation(file: PathBuf, target: f64, band: &[f64], out: PathBuf) -> Result<()> {
    if band.len() != 2 {
        return Err(frfsweep::Error::InvalidOption {
            option: "--band".into(),
            reason: format!("needs LO,HI in Hz (got {} value(s))", band.len()),
        }
        .into());
    }
    let d = frfsweep::commands::design_excitation::run(
        &frfsweep::commands::design_excitation::DesignOptions {
            input: file,
            target,
            band: (band[0], band[1]),
            out: out.clone(),
        },
    )?;
    for n in &d.notes {
        eprintln!("note: {n}");
    }
    println!(
        "multisine at {:.6} Hz: {} transient + {} measured period(s) x {} realization(s) = {:.3} s \
         simulated per realization; predicted worst relative FRF error {:.2e}; wrote {}",
        d.resolution,
        d.transient_periods,
        d.periods,
        d.realizations,
        d.duration,
        d.predicted_error,
        out.display()
    );
    Ok(())
}

/// `frfsweep estimate`: estimates the FRFs of measured histories, with a progress bar unless
/// quiet.
fn estimate(opts: &frfsweep::commands::estimate::EstimateOptions, quiet: bool) -> Result<()> {
    let mut bar = frfsweep::run::progress::Bar::task("estimate", quiet);
    let e = frfsweep::commands::estimate::run(opts)?;
    bar.finish();
    for n in &e.notes {
        eprintln!("note: {n}");
    }
    println!(
        "{} frequencies, {} segments; wrote {}",
        e.frfs[0].freqs.len(),
        e.frfs[0].n_segments,
        opts.out.display()
    );
    Ok(())
}
