//! `frfsweep._native`: the Rust side of the Python package. Every function calls the frfsweep
//! library as the command line does (no numerics are re-implemented here); the Python wrapper
//! (`python/frfsweep/__init__.py`) gives them their keyword arguments and result objects.
//!
//! - [`run`]: a sweep file run into a run directory, as `frfsweep run`, the GIL released while
//!   it integrates; Ctrl-C (a pending `KeyboardInterrupt`) abandons the batch in flight at the
//!   engine's next progress point and keeps the finished batches, so `resume=True` continues
//!   ([`frfsweep::run::request_abandon`], what a second Ctrl-C does in the CLI).
//! - [`estimate`]: H1, H2 and coherence of arrays (scipy's Welch semantics).
//! - [`analytic`]: the analytic FRF of a sweep file's car (exact or linearised).

use frfsweep::error::Error;
use frfsweep::select::EngineChoice;
use frfsweep::spectral::{cross_spectra, Detrend, WelchRequest, WindowKind};
use frfsweep::sweep::SweepFile;
use numpy::{Complex64, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::{PyKeyboardInterrupt, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Duration;

pyo3::create_exception!(
    _native,
    FrfsweepError,
    pyo3::exceptions::PyException,
    "An error of frfsweep, with the command line's message (file, line and field where known)."
);

/// The CLI's message of a library error (`error: ` aside): the context and the error on one line.
fn message(e: Error, context: Option<&str>) -> String {
    let e = anyhow::Error::from(e);
    match context {
        Some(c) => format!("{:#}", e.context(c.to_string())),
        None => format!("{e:#}"),
    }
}

fn py_err(e: Error, context: Option<&str>) -> PyErr {
    FrfsweepError::new_err(message(e, context))
}

/// A sweep file from a path, or from TOML text when `is_text`; `sets` are `KEY=VALUE` overrides
/// as `--set` takes them.
fn sweep_file(source: &str, is_text: bool, sets: &[String]) -> PyResult<SweepFile> {
    let f = if is_text {
        SweepFile::parse("<toml text>", source)
    } else {
        SweepFile::load(std::path::Path::new(source))
    }
    .map_err(|e| py_err(e, None))?;
    frfsweep::study::with_overrides(f, sets).map_err(|e| py_err(e, None))
}

/// Runs a sweep file into `out` as `frfsweep run FILE --out OUT` does; returns a summary dict.
/// `progress(done, total)` is called (with the GIL) before the first batch and after each.
#[pyfunction]
#[pyo3(signature = (source, is_text, out, engine="auto", sets=vec![], quiet=true, batch_size=None, resume=false, overwrite=false, allow_large=false, progress=None))]
#[allow(clippy::too_many_arguments)]
fn run<'py>(
    py: Python<'py>,
    source: &str,
    is_text: bool,
    out: PathBuf,
    engine: &str,
    sets: Vec<String>,
    quiet: bool,
    batch_size: Option<usize>,
    resume: bool,
    overwrite: bool,
    allow_large: bool,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let choice: EngineChoice = engine
        .parse()
        .map_err(|e: String| PyValueError::new_err(format!("engine: {e}")))?;
    if batch_size == Some(0) {
        return Err(PyValueError::new_err(
            "batch_size: must be at least 1 (variants per batch)",
        ));
    }
    let file = sweep_file(source, is_text, &sets)?;
    let context = format!("running {}", file.source.name);
    let launch = frfsweep::run::launch::prepare(&file, choice, batch_size, allow_large)
        .map_err(|e| py_err(e, None))?;
    let opts = frfsweep::run::RunOptions {
        out: Some(out),
        quiet,
        batch_size: launch.batch_size,
        resume,
        shard: (0, 1),
        overwrite,
    };
    let engine = launch.engine;
    // The run goes on a worker thread; this thread waits without the GIL, and takes it back
    // every 20 ms to report progress and to look for Ctrl-C.
    let latest: Arc<Mutex<Option<(usize, usize)>>> = Arc::new(Mutex::new(None));
    let mut interrupted: Option<PyErr> = None;
    let mut callback_error: Option<PyErr> = None;
    let result = std::thread::scope(|s| {
        let seen = latest.clone();
        let (engine, file, opts) = (engine.as_ref(), &file, &opts);
        let worker = s.spawn(move || {
            frfsweep::run::run_on_observed(engine, file, opts, &mut |done, total| {
                *seen.lock().unwrap_or_else(|p| p.into_inner()) = Some((done, total));
            })
        });
        loop {
            let finished = py.detach(|| {
                for _ in 0..20 {
                    if worker.is_finished() {
                        return true;
                    }
                    std::thread::sleep(Duration::from_millis(1));
                }
                worker.is_finished()
            });
            let news = latest.lock().unwrap_or_else(|p| p.into_inner()).take();
            if let (Some((done, total)), Some(cb), None) = (news, &progress, &callback_error) {
                if let Err(e) = cb.call1((done, total)) {
                    frfsweep::run::request_abandon();
                    // Ctrl-C while the callback ran (its handler raised there) stops the run as
                    // Ctrl-C does; any other exception of the callback is raised as it is.
                    if e.is_instance_of::<PyKeyboardInterrupt>(py) {
                        interrupted = Some(e);
                    } else {
                        callback_error = Some(e);
                    }
                }
            }
            if interrupted.is_none() {
                if let Err(e) = py.check_signals() {
                    frfsweep::run::request_abandon();
                    interrupted = Some(e);
                }
            }
            if finished {
                break;
            }
        }
        worker.join()
    });
    let result = match result {
        Ok(r) => r,
        Err(panic) => std::panic::resume_unwind(panic),
    };
    if let Some(e) = callback_error {
        return Err(e);
    }
    let summary = match result {
        Ok(s) => s,
        Err(e @ Error::Interrupted { .. }) => {
            return Err(PyKeyboardInterrupt::new_err(message(e, None)));
        }
        Err(e) => return Err(py_err(e, Some(&context))),
    };
    if interrupted.is_some() {
        // Ctrl-C came during the last batch: the run finished and its directory is complete.
        return Err(PyKeyboardInterrupt::new_err(format!(
            "interrupted during the last batch: the run finished; {} is complete",
            summary.out_dir.display()
        )));
    }
    let d = PyDict::new(py);
    d.set_item("out_dir", summary.out_dir.display().to_string())?;
    d.set_item("notice", launch.notice)?;
    d.set_item("variants", summary.variants)?;
    d.set_item("diverged", summary.diverged)?;
    d.set_item("variant_steps", summary.variant_steps)?;
    d.set_item("integrate_seconds", summary.integrate_seconds)?;
    d.set_item("total_seconds", summary.total_seconds)?;
    Ok(d)
}

/// The scipy name of a [`WelchRequest`] option in messages.
fn scipy_option(option: &str) -> &str {
    match option {
        "segment_length" => "nperseg",
        o => o,
    }
}

/// H1, H2 and coherence of every column of `y` (`[samples, outputs]`) against `x`, Welch's
/// method with scipy's `csd`/`welch`/`coherence` semantics (one-sided density, mean average).
/// Returns `(frequency [Hz], h1 [outputs, f], h2 [outputs, f], coherence [outputs, f],
/// options dict)`.
#[pyfunction]
#[pyo3(signature = (x, y, fs, nperseg, noverlap=None, nfft=None, window="hann", symmetric=false, detrend="constant", preset=None))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn estimate<'py>(
    py: Python<'py>,
    x: PyReadonlyArray1<'py, f64>,
    y: PyReadonlyArray2<'py, f64>,
    fs: f64,
    nperseg: Option<usize>,
    noverlap: Option<usize>,
    nfft: Option<usize>,
    window: &str,
    symmetric: bool,
    detrend: &str,
    preset: Option<&str>,
) -> PyResult<(
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray2<Complex64>>,
    Bound<'py, PyArray2<Complex64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyDict>,
)> {
    let bad = |option: &str, e: String| PyValueError::new_err(format!("{option}: {e}"));
    let x: Vec<f64> = x.as_array().iter().copied().collect();
    let y = y.as_array();
    if y.shape()[0] != x.len() {
        return Err(bad(
            "y",
            format!(
                "has {} samples (rows), x has {}: give y as [samples] or [samples, outputs]",
                y.shape()[0],
                x.len()
            ),
        ));
    }
    if y.shape()[1] == 0 {
        return Err(bad("y", "has no columns: give at least one output".into()));
    }
    let ys: Vec<Vec<f64>> = (0..y.shape()[1])
        .map(|k| y.column(k).iter().copied().collect())
        .collect();
    let req = WelchRequest {
        preset: preset
            .map(str::parse)
            .transpose()
            .map_err(|e| bad("preset", format!("{e}")))?,
        resolution: None,
        segment_length: nperseg,
        overlap: None,
        noverlap,
        nfft,
        window: Some(
            window
                .parse::<WindowKind>()
                .map_err(|e| bad("window", format!("{e}")))?,
        ),
        symmetric,
        detrend: Some(
            detrend
                .parse::<Detrend>()
                .map_err(|e| bad("detrend", format!("{e}")))?,
        ),
    };
    let opts = req.resolve(fs, x.len()).map_err(|e| {
        bad(
            scipy_option(e.option),
            format!(
                "{} (the signal holds {} samples at {fs:?} Hz)",
                e.error,
                x.len()
            ),
        )
    })?;
    let spectra = py
        .detach(|| cross_spectra(&x, &ys, &opts))
        .map_err(|e| FrfsweepError::new_err(e.to_string()))?;
    let frfs = spectra.frfs();
    let rows = |f: &dyn Fn(&frfsweep::spectral::Frf) -> Vec<Complex64>| -> Vec<Vec<Complex64>> {
        frfs.iter().map(f).collect()
    };
    let h1 = PyArray2::from_vec2(py, &rows(&|r| r.h1.clone()))
        .map_err(|e| FrfsweepError::new_err(e.to_string()))?;
    let h2 = PyArray2::from_vec2(py, &rows(&|r| r.h2.clone()))
        .map_err(|e| FrfsweepError::new_err(e.to_string()))?;
    let coh: Vec<Vec<f64>> = frfs.iter().map(|r| r.coherence.clone()).collect();
    let coh = PyArray2::from_vec2(py, &coh).map_err(|e| FrfsweepError::new_err(e.to_string()))?;
    let d = PyDict::new(py);
    d.set_item("window", opts.window.kind.name())?;
    d.set_item("symmetry", opts.window.symmetry.name())?;
    d.set_item("nperseg", opts.nperseg)?;
    d.set_item("noverlap", opts.noverlap)?;
    d.set_item("nfft", opts.nfft)?;
    d.set_item("detrend", opts.detrend.name())?;
    d.set_item("n_segments", spectra.n_segments)?;
    d.set_item("fs", fs)?;
    Ok((
        PyArray1::from_vec(py, frfs[0].freqs.clone()),
        h1,
        h2,
        coh,
        d,
    ))
}

/// The analytic FRF of a sweep file's car (variant 0) at `frequencies` (Hz): a dict with
/// `exact`, `model`, `natural_frequencies_hz`, `damping_ratios`, and `frf` {response name:
/// complex array}, as `frfsweep analytic` computes them.
#[pyfunction]
#[pyo3(signature = (source, is_text, frequencies, sets=vec![]))]
fn analytic<'py>(
    py: Python<'py>,
    source: &str,
    is_text: bool,
    frequencies: Vec<f64>,
    sets: Vec<String>,
) -> PyResult<Bound<'py, PyDict>> {
    if frequencies.iter().any(|f| !(f.is_finite() && *f >= 0.0)) {
        return Err(PyValueError::new_err(
            "frequencies: must be finite and non-negative (Hz)",
        ));
    }
    let file = sweep_file(source, is_text, &sets)?;
    let plan = file.plan(0).map_err(|e| py_err(e, None))?;
    let (lin, exact) =
        frfsweep::commands::analytic::linear_model(&plan.car).map_err(|e| py_err(e, None))?;
    lin.validate().map_err(|e| py_err(e.into(), None))?;
    let frf = frfsweep::analytic::frf_all(&lin, &frequencies);
    let modes = frfsweep::analytic::modes::natural_modes(&lin);
    let d = PyDict::new(py);
    let responses = PyDict::new(py);
    let units = PyDict::new(py);
    for r in frfsweep::analytic::Response::ALL {
        responses.set_item(
            r.name(),
            PyArray1::from_slice(py, frf.response(r)).into_any(),
        )?;
        units.set_item(r.name(), r.unit())?;
    }
    d.set_item("frequency", PyArray1::from_vec(py, frequencies))?;
    d.set_item("frf", responses)?;
    d.set_item("units", units)?;
    d.set_item("exact", exact)?;
    d.set_item(
        "model",
        serde_json::to_string(&lin).map_err(|e| FrfsweepError::new_err(e.to_string()))?,
    )?;
    d.set_item(
        "natural_frequencies_hz",
        (modes[0].undamped_freq_hz, modes[1].undamped_freq_hz),
    )?;
    d.set_item(
        "damping_ratios",
        (modes[0].damping_ratio, modes[1].damping_ratio),
    )?;
    d.set_item("name", file.spec.name.clone())?;
    Ok(d)
}

/// The embedded default sweep file (`frfsweep default`).
#[pyfunction]
fn default_sweep() -> &'static str {
    frfsweep::sweep::DEFAULT_SWEEP
}

/// TOML text of a sweep given as JSON (the Python wrapper's dicts); the TOML writer of the
/// crate that reads sweep files.
#[pyfunction]
fn toml_from_json(json: &str) -> PyResult<String> {
    let v: toml::Value = serde_json::from_str(json)
        .map_err(|e| PyValueError::new_err(format!("sweep dict: {e}")))?;
    toml::to_string(&v).map_err(|e| PyValueError::new_err(format!("sweep dict: {e}")))
}

/// TOML text of the default sweep with its axes removed and the top-level tables of `json` (a
/// dict of sections: `vehicle`, `spring`, `damper`, `tire`, ...) in place of its own: a car given
/// as a dict, for [`analytic`].
#[pyfunction]
fn car_sweep(json: &str) -> PyResult<String> {
    let given: toml::Table =
        serde_json::from_str(json).map_err(|e| PyValueError::new_err(format!("car dict: {e}")))?;
    let mut t: toml::Table = toml::from_str(frfsweep::sweep::DEFAULT_SWEEP)
        .map_err(|e| FrfsweepError::new_err(e.to_string()))?;
    t.remove("axis");
    for (k, v) in given {
        t.insert(k, v);
    }
    toml::to_string(&t).map_err(|e| PyValueError::new_err(format!("car dict: {e}")))
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("FrfsweepError", m.py().get_type::<FrfsweepError>())?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(estimate, m)?)?;
    m.add_function(wrap_pyfunction!(analytic, m)?)?;
    m.add_function(wrap_pyfunction!(default_sweep, m)?)?;
    m.add_function(wrap_pyfunction!(toml_from_json, m)?)?;
    m.add_function(wrap_pyfunction!(car_sweep, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
