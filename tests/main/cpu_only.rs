//! The CPU-only build (`cargo test --release --no-default-features`): what a user of a binary
//! without the `gpu` and `plot` features sees. Every test here is compiled only where its
//! feature is off (the module only where one is off, `main.rs`), so the default build runs
//! none of them.

use std::path::Path;
use std::process::Command;

/// The message of every refused feature (`frfsweep::Error::FeatureMissing`).
#[cfg(not(feature = "gpu"))]
const NO_GPU: &str =
    "this frfsweep was built without the `gpu` feature; rebuild with default features";

fn frfsweep(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_frfsweep"))
        .args(args)
        .env_remove("RUST_BACKTRACE")
        .env_remove("FRFSWEEP_ISA")
        .output()
        .expect("binary runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The embedded default cut to 2 x 3 variants (its outputs ask for npy, csv, png and svg),
/// written to `dir/small.toml`.
fn small(dir: &Path) -> std::path::PathBuf {
    let p = dir.join("small.toml");
    let text = frfsweep::sweep::DEFAULT_SWEEP
        .replace("steps = 6 }", "steps = 2 }")
        .replace("steps = 40 }", "steps = 3 }");
    assert!(text.contains("formats = [\"npy\", \"csv\", \"png\", \"svg\"]"));
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
#[cfg(not(feature = "gpu"))]
fn engine_gpu_is_an_error_naming_the_feature() {
    use frfsweep::engine::job::Precision;
    use frfsweep::select::{select, EngineChoice};
    let err = select(EngineChoice::Gpu, Precision::F64)
        .err()
        .expect("refused");
    assert!(
        matches!(err, frfsweep::Error::FeatureMissing { feature: "gpu", .. }),
        "{err:?}"
    );
    let dir = tempfile::tempdir().unwrap();
    let sweep = small(dir.path());
    let out = dir.path().join("run");
    let (ok, _, stderr) = frfsweep(&[
        "run",
        sweep.to_str().unwrap(),
        "--engine",
        "gpu",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(
        stderr.contains(&format!("--engine gpu: {NO_GPU}")),
        "{stderr}"
    );
    assert!(!out.join("manifest.json").exists());
}

#[test]
#[cfg(not(feature = "gpu"))]
fn engine_auto_is_the_cpu_and_devices_says_the_gpu_is_absent() {
    use frfsweep::engine::job::Precision;
    use frfsweep::select::{select, EngineChoice};
    let (engine, notice) = select(EngineChoice::Auto, Precision::F64).unwrap();
    assert!(engine.name().starts_with("block-f64"), "{}", engine.name());
    assert!(
        notice.contains("(auto: built without the `gpu` feature)"),
        "{notice}"
    );
    let (ok, stdout, stderr) = frfsweep(&["devices"]);
    assert!(ok, "{stderr}");
    assert!(stdout.starts_with("CPU "), "{stdout}");
    assert!(
        stdout.contains("built without the `gpu` feature"),
        "{stdout}"
    );
}

#[test]
#[cfg(not(feature = "plot"))]
fn a_run_asking_for_png_writes_every_array_and_records_the_skipped_figures() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = small(dir.path());
    let out = dir.path().join("run");
    let (ok, _, stderr) = frfsweep(&[
        "run",
        sweep.to_str().unwrap(),
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    // one line on stderr, the same note in the manifest
    let line = "figures (png, svg) skipped: this frfsweep was built without the `plot` feature";
    assert_eq!(stderr.matches(line).count(), 1, "{stderr}");
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(m["status"], "complete");
    assert!(
        m["figures_skipped"].as_str().unwrap().starts_with(line),
        "{}",
        m["figures_skipped"]
    );
    // every array, shaped like the grid, on disk; every listed file present; no figure
    let arrays = m["arrays"].as_array().unwrap();
    let names: Vec<&str> = arrays.iter().map(|a| a["name"].as_str().unwrap()).collect();
    for want in [
        "gain_tire_force",
        "phase_tire_force",
        "gain_sprung_displacement",
        "axis_excitation_frequency",
    ] {
        assert!(names.contains(&want), "{want} not in {names:?}");
    }
    for a in arrays {
        let f = a["file"].as_str().expect("npy on");
        let (shape, _) = frfsweep::output::npy::read_f64(&out.join(f)).unwrap();
        assert_eq!(serde_json::json!(shape), a["shape"], "{f}");
    }
    for f in m["files"].as_array().unwrap() {
        let f = f.as_str().unwrap();
        assert!(out.join(f).exists(), "{f} listed but missing");
        assert!(!f.ends_with(".png") && !f.ends_with(".svg"), "{f}");
    }
    assert!(out.join("variants.csv").exists());
    // the report is written, without figures, and says why
    let (ok, _, stderr) = frfsweep(&["report", out.to_str().unwrap()]);
    assert!(ok, "{stderr}");
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("<h2>Figures</h2>\n<p>None: figures (png, svg) skipped"));
    assert!(!html.contains("<img"));
}
