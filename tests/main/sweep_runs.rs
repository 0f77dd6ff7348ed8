//! Overnight runs that lose nothing: resume after SIGKILL, shards, merge, compare; and the two
//! map methods on the linear model against the analytic FRF.

use crate::common;
use common::ReplaceOnce;

use frfsweep::analytic::{self, LinearQuarterCar};
use frfsweep::model::Response;
use frfsweep::run;
use frfsweep::sweep::SweepFile;
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_frfsweep"));
    c.env_remove("RUST_BACKTRACE");
    c
}

fn npy_bytes(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().map(|e| e == "npy").unwrap_or(false))
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

#[test]
fn resume_after_sigkill_equals_an_uninterrupted_run() {
    let tmp = tempfile::tempdir().unwrap();
    let (full, killed) = (tmp.path().join("full"), tmp.path().join("killed"));
    let ok = bin()
        .args([
            "run",
            "--quiet",
            "--batch-size",
            "10",
            "--out",
            full.to_str().unwrap(),
        ])
        .status()
        .unwrap();
    assert!(ok.success());
    let mut child = bin()
        .args([
            "run",
            "--quiet",
            "--batch-size",
            "10",
            "--out",
            killed.to_str().unwrap(),
        ])
        .spawn()
        .unwrap();
    let t = Instant::now();
    while !killed.join("batches").join("batch_000000010.npy").exists() {
        assert!(t.elapsed() < Duration::from_secs(120), "no batch finished");
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let p = frfsweep::run::store::read_progress(&killed)
        .unwrap()
        .unwrap();
    assert!(!p.complete(), "the run finished before it was killed");
    assert!(
        !killed.join("manifest.json").exists(),
        "a killed run must not look complete"
    );
    let out = bin()
        .args([
            "run",
            "--resume",
            "--batch-size",
            "10",
            "--out",
            killed.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (a, b) = (npy_bytes(&full), npy_bytes(&killed));
    assert_eq!(a.len(), b.len());
    assert!(a.len() > 20);
    for ((na, ba), (nb, bb)) in a.iter().zip(&b) {
        assert_eq!(na, nb);
        assert!(ba == bb, "{na} differs after resume");
    }
    // resuming with another batch size is refused
    let out = bin()
        .args([
            "run",
            "--resume",
            "--batch-size",
            "7",
            "--out",
            killed.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot resume"));
}

#[test]
fn merged_shards_equal_the_unsharded_run_and_compare_says_so() {
    let tmp = tempfile::tempdir().unwrap();
    let d = |n: &str| tmp.path().join(n).to_str().unwrap().to_string();
    let sweep = tmp.path().join("small.toml");
    std::fs::write(
        &sweep,
        frfsweep::sweep::DEFAULT_SWEEP
            .replace_once("steps = 6 }", "steps = 3 }")
            .replace_once("steps = 40 }", "steps = 10 }")
            .replace_once(
                "formats = [\"npy\", \"csv\", \"png\", \"svg\"]",
                "formats = [\"npy\", \"csv\"]",
            ),
    )
    .unwrap();
    let s = sweep.to_str().unwrap();
    let run = |args: &[&str]| {
        let o = bin().args(args).output().unwrap();
        (
            o.status.success(),
            String::from_utf8_lossy(&o.stdout).into_owned() + &String::from_utf8_lossy(&o.stderr),
        )
    };
    assert!(
        run(&[
            "run",
            s,
            "--quiet",
            "--batch-size",
            "10",
            "--out",
            &d("whole")
        ])
        .0
    );
    for i in 0..3 {
        let shard = format!("{i}/3");
        assert!(
            run(&[
                "run",
                s,
                "--quiet",
                "--batch-size",
                "10",
                "--shard",
                &shard,
                "--out",
                &d(&format!("s{i}"))
            ])
            .0
        );
    }
    let (ok, msg) = run(&["merge", &d("s0"), &d("s2"), "--out", &d("m")]);
    assert!(!ok && msg.contains("shards [1] of 3 are missing"), "{msg}");
    let (ok, msg) = run(&["merge", &d("s0"), &d("s1"), &d("s2"), "--out", &d("merged")]);
    assert!(ok, "{msg}");
    let (a, b) = (
        npy_bytes(Path::new(&d("whole"))),
        npy_bytes(Path::new(&d("merged"))),
    );
    assert_eq!(a.len(), b.len());
    for ((na, ba), (_, bb)) in a.iter().zip(&b) {
        assert!(ba == bb, "{na} differs after merge");
    }
    let (ok, msg) = run(&["compare", &d("merged"), &d("whole"), "--rtol", "0"]);
    assert!(ok && msg.contains("PASS"), "{msg}");
    // a different damper moves the map: compare fails and names the arrays
    let changed = tmp.path().join("changed.toml");
    std::fs::write(
        &changed,
        std::fs::read_to_string(&sweep)
            .unwrap()
            .replace_once("time_constant = 0.004", "time_constant = 0.006"),
    )
    .unwrap();
    assert!(
        run(&[
            "run",
            changed.to_str().unwrap(),
            "--quiet",
            "--out",
            &d("other")
        ])
        .0
    );
    let (ok, msg) = run(&["compare", &d("other"), &d("whole"), "--rtol", "1e-3"]);
    assert!(
        !ok && msg.contains("FAIL") && msg.contains("gain_tire_force.npy"),
        "{msg}"
    );
    // shards of another spec are refused
    assert!(
        run(&[
            "run",
            changed.to_str().unwrap(),
            "--quiet",
            "--batch-size",
            "10",
            "--shard",
            "1/3",
            "--out",
            &d("x1")
        ])
        .0
    );
    let (ok, msg) = run(&["merge", &d("s0"), &d("x1"), &d("s2"), "--out", &d("bad")]);
    assert!(!ok && msg.contains("cannot merge: spec"), "{msg}");
}

fn linear() -> LinearQuarterCar {
    LinearQuarterCar {
        sprung_mass: 300.0,
        unsprung_mass: 40.0,
        spring_rate: 25_000.0,
        damping: 1500.0,
        tire_stiffness: 200_000.0,
        tire_damping: 0.0,
    }
}

#[test]
fn linear_map_by_stepped_sine_equals_the_analytic_frf() {
    // amplitude x frequency, amplitude first (rows), frequency last (columns)
    let text = std::fs::read_to_string("sweeps/linear-validation.toml").unwrap().replace_once(
        "[[axis]]\nparameter = \"excitation.frequency\"\nlog_range = { from = 0.5, to = 30.0, steps = 60 }",
        "[[axis]]\nparameter = \"excitation.amplitude\"\nvalues = [0.001, 0.01, 0.05]\n\n\
         [[axis]]\nparameter = \"excitation.frequency\"\nlog_range = { from = 0.5, to = 30.0, steps = 12 }",
    );
    let file = SweepFile::parse("linear-map", &text).unwrap();
    assert_eq!(file.shape(), vec![3, 12]);
    let res = run::simulate(&file, &common::quiet()).unwrap();
    let lin = linear();
    for (i, v) in res.variants.iter().enumerate() {
        let f = file.parameters(i)[1];
        for (k, &r) in res.responses.iter().enumerate() {
            let a = analytic::Response::from_model(r).unwrap();
            let h = analytic::frf(&lin, a, f);
            assert!(
                (v.frf[k].norm() / h.norm() - 1.0).abs() < 1e-5,
                "{} at {f} Hz",
                r.name()
            );
        }
    }
}

#[test]
fn linear_map_by_chirp_per_amplitude_equals_the_analytic_frf() {
    let text = std::fs::read_to_string("sweeps/paper-linear-validation.toml")
        .unwrap()
        .replace_once(
            "[outputs]",
            "[[axis]]\nparameter = \"excitation.amplitude\"\nvalues = [0.002, 0.02]\n\n[outputs]",
        );
    let file = SweepFile::parse("chirp-map", &text).unwrap();
    let res = run::simulate(&file, &common::quiet()).unwrap();
    let lin = linear();
    let k = res
        .responses
        .iter()
        .position(|&r| r == Response::TireForce)
        .unwrap();
    for v in &res.variants {
        let s = v.spectra.as_ref().unwrap();
        for (j, &f) in s.freqs.iter().enumerate() {
            let h = analytic::frf(&lin, analytic::Response::TireForce, f);
            assert!((s.h1[k][j].norm() / h.norm() - 1.0).abs() < 0.01, "{f} Hz");
        }
    }
    // linear: the two amplitude rows are the same FRF
    let (a, b) = (
        res.variants[0].spectra.as_ref().unwrap(),
        res.variants[1].spectra.as_ref().unwrap(),
    );
    for j in 0..a.freqs.len() {
        assert!((a.h1[k][j] - b.h1[k][j]).norm() / b.h1[k][j].norm() < 1e-6);
    }
}
