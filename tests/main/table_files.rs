//! Measured tables from files (`compression = { file = "dyno.csv", velocity = ..., force = ... }`,
//! `spring.table = { file = ..., compression = ..., force = ... }`): the same numbers as inline
//! give the same bits; a malformed file names its file, column and row; a changed table stops a
//! resume.

use crate::common;
use common::ReplaceOnce;

use frfsweep::run::{self, RunOptions};
use frfsweep::sweep::SweepFile;
use std::path::Path;

const COMP_V: [f64; 6] = [0.05, 0.1, 0.2, 0.3, 0.5, 1.0];
const COMP_F: [f64; 6] = [115.0, 230.0, 460.0, 578.0, 814.0, 1404.0];
const REB_V: [f64; 6] = [0.05, 0.1, 0.2, 0.3, 0.5, 1.0];
const REB_F: [f64; 6] = [165.0, 330.0, 660.0, 830.0, 1170.0, 2020.0];

/// The default sweep (nonlinear corner, table damper) on a 2 x 3 grid, with its damper's
/// `compression`/`rebound` lines and spring `compression`/`force` lines replaced.
fn sweep(damper: &str, spring: &str) -> String {
    let d = frfsweep::sweep::DEFAULT_SWEEP;
    let head = &d[..d.find("[[axis]]").expect("default has axes")];
    let mut out = String::new();
    for line in head.lines() {
        if line.starts_with("compression = { velocity") {
            out.push_str(damper);
            out.push('\n');
        } else if line.starts_with("rebound = { velocity") {
        } else if line.starts_with("compression = [0.0") {
            out.push_str(spring);
            out.push('\n');
        } else if line.starts_with("force = [0.0") {
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    out.push_str(
        r#"
[[axis]]
parameter = "excitation.amplitude"
values = [0.005, 0.03]

[[axis]]
parameter = "excitation.frequency"
values = [1.2, 4.0, 11.0]

[outputs]
responses = ["sprung_acceleration", "suspension_deflection", "tire_force"]
formats = ["npy", "csv"]
"#,
    );
    out
}

fn list(v: &[f64]) -> String {
    format!(
        "[{}]",
        v.iter()
            .map(|x| format!("{x:?}"))
            .collect::<Vec<_>>()
            .join(", ")
    )
}

fn inline_damper() -> String {
    format!(
        "compression = {{ velocity = {}, force = {} }}\nrebound = {{ velocity = {}, force = {} }}",
        list(&COMP_V),
        list(&COMP_F),
        list(&REB_V),
        list(&REB_F)
    )
}

const INLINE_SPRING: &str =
    "compression = [0.0, 0.05, 0.10, 0.15, 0.20]\nforce = [0.0, 1230.0, 2480.0, 3760.0, 5060.0]";

const FILE_DAMPER: &str = r#"compression = { file = "dyno.csv", velocity = "v_comp_mps", force = "F_comp_N" }
rebound = { file = "dyno.csv", velocity = "v_reb_mps", force = "F_reb_N" }"#;

/// A dyno export: compression and rebound branches side by side, SI units.
fn dyno_csv(comp_f: &[f64]) -> String {
    let mut s = String::from("v_comp_mps,F_comp_N,v_reb_mps,F_reb_N\n");
    for i in 0..6 {
        s.push_str(&format!(
            "{:?},{:?},{:?},{:?}\n",
            COMP_V[i], comp_f[i], REB_V[i], REB_F[i]
        ));
    }
    s
}

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn damper_table_from_csv_gives_the_bits_of_the_same_numbers_inline() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "dyno.csv", &dyno_csv(&COMP_F));
    let from_file = SweepFile::load(&write(
        dir.path(),
        "file.toml",
        &sweep(FILE_DAMPER, INLINE_SPRING),
    ))
    .unwrap();
    let inline = SweepFile::parse("inline.toml", &sweep(&inline_damper(), INLINE_SPRING)).unwrap();
    assert_eq!(from_file.spec, inline.spec);
    assert_eq!(from_file.table_files.len(), 2);
    assert_eq!(from_file.table_files[0].field, "damper.compression");
    assert_eq!(from_file.table_files[0].columns, ["v_comp_mps", "F_comp_N"]);
    let opts = common::quiet();
    let a = run::simulate(&from_file, &opts).unwrap();
    let b = run::simulate(&inline, &opts).unwrap();
    assert_eq!(a.variants.len(), 6);
    let mut compared = 0;
    for (va, vb) in a.variants.iter().zip(&b.variants) {
        for (x, y) in va.frf.iter().zip(&vb.frf) {
            assert_eq!(x.re.to_bits(), y.re.to_bits());
            assert_eq!(x.im.to_bits(), y.im.to_bits());
            compared += 1;
        }
        for (x, y) in va.rms.iter().zip(&vb.rms) {
            assert_eq!(x.to_bits(), y.to_bits());
        }
    }
    assert_eq!(compared, 18);
    // The table matters: a softer compression branch gives other numbers.
    let soft: Vec<f64> = COMP_F.iter().map(|f| 0.5 * f).collect();
    write(dir.path(), "dyno.csv", &dyno_csv(&soft));
    let changed = SweepFile::load(&dir.path().join("file.toml")).unwrap();
    let c = run::simulate(&changed, &opts).unwrap();
    assert_ne!(c.variants[0].frf[0], a.variants[0].frf[0]);
}

#[test]
fn spring_table_from_npy_equals_inline() {
    let dir = tempfile::tempdir().unwrap();
    let x = [0.0, 0.05, 0.10, 0.15, 0.20];
    let f = [0.0, 1230.0, 2480.0, 3760.0, 5060.0];
    // [rows, columns]: column 0 compression (m), column 1 force (N).
    let cols = [x.to_vec(), f.to_vec()];
    frfsweep::io::timeseries::write_npy_2d_atomic(dir.path().join("spring.npy"), &cols).unwrap();
    let text = sweep(
        &inline_damper(),
        r#"table = { file = "spring.npy", compression = "0", force = "1" }"#,
    );
    let from_file = SweepFile::load(&write(dir.path(), "s.toml", &text)).unwrap();
    let inline = SweepFile::parse("inline.toml", &sweep(&inline_damper(), INLINE_SPRING)).unwrap();
    assert_eq!(from_file.spec, inline.spec);
    assert_eq!(from_file.table_files[0].field, "spring.table");
}

/// The message of loading `file.toml` next to a `dyno.csv` holding `csv`.
fn error_of(csv: &str, damper: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "dyno.csv", csv);
    let p = write(dir.path(), "file.toml", &sweep(damper, INLINE_SPRING));
    let e = SweepFile::load(&p).expect_err("a malformed table must be refused");
    e.to_string()
}

#[test]
fn malformed_table_files_name_file_column_and_row() {
    // Force falls at data row 4 (line 5 of the file) of the compression branch.
    let mut bad = COMP_F;
    bad[3] = 400.0;
    let m = error_of(&dyno_csv(&bad), FILE_DAMPER);
    for want in [
        "dyno.csv",
        "column \"F_comp_N\"",
        "row 4 (line 5)",
        "not monotonic",
        "damper.compression",
        "file.toml",
    ] {
        assert!(m.contains(want), "{want:?} missing from: {m}");
    }
    // A velocity that does not increase: the velocity column is named.
    let csv = dyno_csv(&COMP_F).replace_once("0.3,578.0", "0.2,578.0");
    let m = error_of(&csv, FILE_DAMPER);
    assert!(m.contains("column \"v_comp_mps\", row 4 (line 5)"), "{m}");
    // A cell that is not a number: the reader's line and column.
    let csv = dyno_csv(&COMP_F).replace_once("1404.0", "1.4kN");
    let m = error_of(&csv, FILE_DAMPER);
    assert!(
        m.contains("dyno.csv: line 7, column \"F_comp_N\"") && m.contains("not a number"),
        "{m}"
    );
    // A column the file lacks.
    let m = error_of(
        &dyno_csv(&COMP_F),
        &FILE_DAMPER.replace_once("\"F_comp_N\"", "\"F_N\""),
    );
    assert!(
        m.contains("damper.compression.force") && m.contains("no column named \"F_N\""),
        "{m}"
    );
    // A key the reference does not know.
    let m = error_of(
        &dyno_csv(&COMP_F),
        &FILE_DAMPER.replace_once("velocity = \"v_comp_mps\"", "speed = \"v_comp_mps\""),
    );
    assert!(m.contains("damper.compression.speed"), "{m}");
    // A missing file.
    let m = error_of(
        &dyno_csv(&COMP_F),
        &FILE_DAMPER.replace_each("dyno.csv", "nope.csv", 2),
    );
    assert!(
        m.contains("nope.csv") && m.contains("damper.compression.file"),
        "{m}"
    );
}

/// The manifest of the run in `out` lists the two table files (the damper's branches), the
/// first `dyno.csv` in `dir` with its FNV-1a hash; returns the manifest.
fn manifest_names_the_table_files(out: &Path, dir: &Path) -> serde_json::Value {
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    let tf = m["table_files"].as_array().unwrap();
    assert_eq!(tf.len(), 2);
    assert_eq!(tf[0]["file"], "dyno.csv");
    let hash = frfsweep::sweep::table_files::fnv1a(&std::fs::read(dir.join("dyno.csv")).unwrap());
    assert_eq!(tf[0]["hash"], hash.as_str());
    m
}

#[test]
fn a_changed_table_file_is_recorded_and_refused_on_resume() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "dyno.csv", &dyno_csv(&COMP_F));
    let p = write(dir.path(), "file.toml", &sweep(FILE_DAMPER, INLINE_SPRING));
    let out = dir.path().join("run");
    let f = SweepFile::load(&p).unwrap();
    let opts = RunOptions {
        out: Some(out.clone()),
        ..common::quiet()
    };
    run::run(&f, &opts).unwrap();
    let m = manifest_names_the_table_files(&out, dir.path());
    assert_eq!(m["spec_hash"], f.spec_hash().as_str());
    // The same file resumes (nothing to do); a changed table does not.
    let resume = RunOptions {
        resume: true,
        ..opts.clone()
    };
    run::run(&f, &resume).unwrap();
    let mut soft = COMP_F;
    soft[5] = 1500.0;
    write(dir.path(), "dyno.csv", &dyno_csv(&soft));
    let g = SweepFile::load(&p).unwrap();
    assert_ne!(g.spec_hash(), f.spec_hash());
    let e = run::run(&g, &resume).expect_err("a changed table must not resume");
    assert!(e.to_string().contains("cannot resume"), "{e}");
}

#[test]
fn a_run_with_set_keeps_its_table_files_in_the_manifest() {
    // `run --set` (and Python's `set=`) derives the file from its resolved table: the numbers
    // are the file's, and the manifest still names the file and its hash.
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "dyno.csv", &dyno_csv(&COMP_F));
    let p = write(dir.path(), "file.toml", &sweep(FILE_DAMPER, INLINE_SPRING));
    let base = SweepFile::load(&p).unwrap();
    let f =
        frfsweep::study::with_overrides(base.clone(), &["excitation.harmonics=2".into()]).unwrap();
    assert_eq!(f.table_files.len(), 2);
    assert_eq!(f.spec.damper, base.spec.damper);
    let out = dir.path().join("run");
    let opts = RunOptions {
        out: Some(out.clone()),
        ..common::quiet()
    };
    run::run(&f, &opts).unwrap();
    manifest_names_the_table_files(&out, dir.path());
}
