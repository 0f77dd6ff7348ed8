//! The binary as a user runs it: exit codes, messages, files.

use crate::common;
use common::ReplaceOnce;

use std::path::Path;
use std::process::Command;

fn frfsweep(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_frfsweep"))
        .args(args)
        .env_remove("RUST_BACKTRACE")
        .output()
        .expect("binary runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn check_reports_the_default_without_running_it() {
    let (ok, stdout, _) = frfsweep(&["check"]);
    assert!(ok);
    assert!(
        stdout.contains("variants        240 (grid [6, 40])"),
        "{stdout}"
    );
    assert!(stdout.contains("spring compression 0.1180 m"), "{stdout}");
}

#[test]
fn a_bad_file_fails_with_one_line_naming_field_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.toml");
    let text =
        frfsweep::sweep::DEFAULT_SWEEP.replace_once("sprung_mass = 300.0", "sprung_mass = 0.0");
    std::fs::write(&p, &text).unwrap();
    let (ok, _, stderr) = frfsweep(&[
        "run",
        p.to_str().unwrap(),
        "--out",
        dir.path().join("o").to_str().unwrap(),
    ]);
    assert!(!ok);
    let line = text
        .lines()
        .position(|l| l.starts_with("sprung_mass"))
        .unwrap()
        + 1;
    assert!(
        stderr.contains(&format!(
            "bad.toml:{line}: `vehicle.sprung_mass`: must be positive"
        )),
        "{stderr}"
    );
    assert!(!stderr.contains("backtrace"), "{stderr}");
    assert!(!dir.path().join("o").join("manifest.json").exists());
}

#[test]
fn run_writes_a_complete_directory_listed_in_its_manifest() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = dir.path().join("small.toml");
    std::fs::write(
        &sweep,
        frfsweep::sweep::DEFAULT_SWEEP
            .replace_once("steps = 6 }", "steps = 2 }")
            .replace_once("steps = 40 }", "steps = 3 }"),
    )
    .unwrap();
    let out = dir.path().join("run");
    let (ok, _, stderr) = frfsweep(&[
        "run",
        sweep.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(m["status"], "complete");
    assert_eq!(m["variants"], 6);
    assert_eq!(m["shape"], serde_json::json!([2, 3]));
    for f in m["files"].as_array().unwrap() {
        assert!(
            out.join(f.as_str().unwrap()).exists(),
            "{f} listed but missing"
        );
    }
    let (shape, gain) =
        frfsweep::output::npy::read_f64(&out.join("gain_sprung_displacement.npy")).unwrap();
    assert_eq!(shape, vec![2, 3]);
    assert!(gain.iter().all(|g| g.is_finite() && *g > 0.0));
    // figures only in a build with the `plot` feature (tests/main/cpu_only.rs: without it)
    assert_eq!(
        out.join("map_gain_tire_force.png").exists(),
        cfg!(feature = "plot")
    );
    // no temporary file left behind
    for e in std::fs::read_dir(&out).unwrap() {
        let name = e.unwrap().file_name().into_string().unwrap();
        assert!(!name.ends_with(".tmp"), "{name}");
    }
}

#[test]
fn estimate_reports_missing_columns_and_short_signals() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("m.csv");
    let mut text = String::from("t,x,y\n");
    for i in 0..2000 {
        let t = i as f64 / 100.0;
        text.push_str(&format!(
            "{t},{},{}\n",
            (3.0 * t).sin(),
            2.0 * (3.0 * t).sin()
        ));
    }
    std::fs::write(&csv, &text).unwrap();
    let out = dir.path().join("e");
    let o = out.to_str().unwrap();
    let c = csv.to_str().unwrap();
    let (ok, _, stderr) = frfsweep(&[
        "estimate",
        "--input",
        c,
        "--input-column",
        "x",
        "--output-column",
        "z",
        "--fs",
        "100",
        "--out",
        o,
    ]);
    assert!(
        !ok && stderr.contains("no column named \"z\"") && stderr.contains("\"y\""),
        "{stderr}"
    );
    let (ok, _, stderr) = frfsweep(&[
        "estimate",
        "--input",
        c,
        "--input-column",
        "x",
        "--output-column",
        "y",
        "--fs",
        "100",
        "--resolution",
        "0.001",
        "--out",
        o,
    ]);
    assert!(!ok && stderr.contains("--resolution"), "{stderr}");
    let (ok, stdout, stderr) = frfsweep(&[
        "estimate",
        "--input",
        c,
        "--input-column",
        "x",
        "--output-column",
        "y",
        "--fs",
        "100",
        "--resolution",
        "0.5",
        "--out",
        o,
    ]);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("101 frequencies"), "{stdout}");
    // y = 2 x exactly: H1 = 2 where x has energy (3 rad/s = 0.477 Hz -> bin 0.5 Hz)
    let (_, g) = frfsweep::output::npy::read_f64(&Path::new(o).join("h1_gain_y.npy")).unwrap();
    assert!((g[1] - 2.0).abs() < 1e-9, "{}", g[1]);
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "x,y\n1,2\n3,abc\n").unwrap();
    let (ok, _, stderr) = frfsweep(&[
        "estimate",
        "--input",
        bad.to_str().unwrap(),
        "--input-column",
        "x",
        "--output-column",
        "y",
        "--fs",
        "100",
        "--out",
        o,
    ]);
    assert!(!ok && stderr.contains("line 3"), "{stderr}");
}

#[test]
fn analytic_writes_bode_data_of_a_linear_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("a");
    let (ok, stdout, stderr) = frfsweep(&[
        "analytic",
        "sweeps/linear-validation.toml",
        "--out",
        out.to_str().unwrap(),
        "--points",
        "50",
    ]);
    assert!(ok, "{stderr}");
    assert!(
        stdout.starts_with("linear model: body 1.388 Hz"),
        "{stdout}"
    );
    let (shape, g) =
        frfsweep::output::npy::read_f64(&out.join("gain_sprung_displacement.npy")).unwrap();
    assert_eq!(shape, vec![50]);
    assert!((g[0] - 1.0).abs() < 0.01, "static gain {}", g[0]);
    assert_eq!(
        out.join("bode_tire_force.png").exists(),
        cfg!(feature = "plot")
    );
}
