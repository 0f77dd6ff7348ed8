//! Forcing the block engine's instruction set (`--isa`, `FRFSWEEP_ISA`) as a user does: every
//! instruction set this host runs gives the default map within 1e-13 of the widest one and says
//! which ran; a name that is not an instruction set, or one this CPU lacks, is refused.

use frfsweep::engine::block::Isa;
use std::path::Path;
use std::process::Command;

fn frfsweep(args: &[&str], isa_env: Option<&str>) -> (bool, String, String) {
    let mut c = Command::new(env!("CARGO_BIN_EXE_frfsweep"));
    c.args(args).env_remove("RUST_BACKTRACE");
    match isa_env {
        Some(v) => c.env("FRFSWEEP_ISA", v),
        None => c.env_remove("FRFSWEEP_ISA"),
    };
    let out = c.output().expect("binary runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn gains(dir: &Path) -> Vec<f64> {
    ["sprung_displacement", "tire_force", "suspension_deflection"]
        .iter()
        .flat_map(|r| {
            frfsweep::output::npy::read_f64(&dir.join(format!("gain_{r}.npy")))
                .unwrap()
                .1
        })
        .collect()
}

#[test]
fn every_runnable_isa_gives_the_default_map_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let mut reference: Option<(Isa, Vec<f64>)> = None;
    for (k, isa) in Isa::runnable().into_iter().enumerate() {
        let out = dir.path().join(isa.name());
        let o = out.to_str().unwrap();
        // the flag for the first, the variable for the others: both paths users have
        let (ok, _, stderr) = if k == 0 {
            frfsweep(
                &["run", "--engine", "cpu", "--isa", isa.name(), "--out", o],
                None,
            )
        } else {
            frfsweep(&["run", "--engine", "cpu", "--out", o], Some(isa.name()))
        };
        assert!(ok, "{}: {stderr}", isa.name());
        let name = format!("block-f64-{}", isa.name());
        assert!(stderr.contains(&name), "{}: {stderr}", isa.name());
        let manifest = std::fs::read_to_string(out.join("manifest.json")).unwrap();
        assert!(manifest.contains(&name), "{}: {manifest}", isa.name());
        let g = gains(&out);
        assert!(g.len() > 100 && g.iter().all(|x| x.is_finite() && *x > 0.0));
        match &reference {
            None => reference = Some((isa, g)),
            Some((r, want)) => {
                let worst = g
                    .iter()
                    .zip(want)
                    .map(|(a, b)| (a - b).abs() / b.abs())
                    .fold(0.0, f64::max);
                eprintln!(
                    "{} against {}: worst relative {worst:e}",
                    isa.name(),
                    r.name()
                );
                assert!(
                    worst < 1e-13,
                    "{} against {}: {worst:e}",
                    isa.name(),
                    r.name()
                );
            }
        }
    }
    assert!(reference.is_some());
}

#[test]
fn an_unknown_or_missing_isa_is_refused_naming_the_variable() {
    let dir = tempfile::tempdir().unwrap();
    let o = dir.path().join("o");
    let o = o.to_str().unwrap();
    let (ok, _, stderr) = frfsweep(&["run", "--engine", "cpu", "--out", o], Some("avx9"));
    assert!(!ok);
    assert!(
        stderr.contains("FRFSWEEP_ISA") && stderr.contains("avx9") && stderr.contains("avx2"),
        "{stderr}"
    );
    assert!(!Path::new(o).join("manifest.json").exists());
    let (ok, _, stderr) = frfsweep(&["run", "--isa", "neon", "--out", o], None);
    assert!(!ok);
    assert!(
        stderr.contains("--isa") && stderr.contains("neon"),
        "{stderr}"
    );
    match Isa::ALL.into_iter().find(|i| !i.supported()) {
        Some(lacking) => {
            let (ok, _, stderr) = frfsweep(
                &["run", "--engine", "cpu", "--out", o],
                Some(lacking.name()),
            );
            assert!(!ok);
            assert!(stderr.contains("lacks"), "{stderr}");
        }
        None => eprintln!(
            "skipped: refusing an instruction set the CPU lacks: this CPU runs every one ({})",
            Isa::runnable()
                .iter()
                .map(|i| i.name())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

#[test]
fn devices_lists_the_cpu_and_its_instruction_sets() {
    let (ok, stdout, stderr) = frfsweep(&["devices"], Some("portable"));
    assert!(ok, "{stderr}");
    assert!(stdout.starts_with("CPU "), "{stdout}");
    assert!(stdout.contains("instruction sets  avx512"), "{stdout}");
    assert!(
        stdout.contains("portable (forced by FRFSWEEP_ISA=portable)"),
        "{stdout}"
    );
}
