//! `frfsweep run --set KEY=VALUE --formats ...` through the binary: the overrides reach the
//! run (its manifest's resolved spec), `--formats` replaces the file's `outputs.formats`, and a
//! file-system error prints its OS message once.

use std::process::Command;

fn frfsweep() -> Command {
    Command::new(env!("CARGO_BIN_EXE_frfsweep"))
}

#[test]
fn run_set_and_formats_reach_the_run_directory() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let r = frfsweep()
        .args([
            "run",
            "sweeps/default.toml",
            "--engine",
            "cpu",
            "--quiet",
            "--set",
            "excitation.harmonics=3",
            "--set",
            "excitation.settle_cycles=5",
            "--formats",
            "npy,csv",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(
        m["spec"]["excitation"]["harmonics"], 3,
        "{}",
        m["spec"]["excitation"]
    );
    assert_eq!(m["spec"]["excitation"]["settle_cycles"], 5.0);
    assert_eq!(
        m["spec"]["outputs"]["formats"],
        serde_json::json!(["npy", "csv"])
    );
    // the default's 6 amplitudes x 40 frequencies
    assert_eq!(m["variants"], 240);
    let names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().any(|n| n.ends_with(".csv")), "{names:?}");
    assert!(!names.iter().any(|n| n.ends_with(".png")), "{names:?}");
    // the summary the report reads: resonances per response, lift-off share in [0, 1]
    let res = &m["results"];
    assert!(res["resonances"].as_array().is_some_and(|a| !a.is_empty()));
    let lo = res["lift_off"]["max_fraction_of_time"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&lo), "{lo}");
}

#[test]
fn a_missing_file_prints_its_os_message_once() {
    let r = frfsweep()
        .args(["run", "no/such/file.toml", "--engine", "cpu"])
        .output()
        .unwrap();
    assert!(!r.status.success());
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(err.matches("No such file or directory").count(), 1, "{err}");
    assert!(err.contains("no/such/file.toml"), "{err}");
}
