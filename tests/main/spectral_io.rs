//! Time-history loading (CSV, .npy) and the atomic writers.

use std::path::{Path, PathBuf};

use frfsweep::io::{
    load, load_csv, load_npy, write_csv_atomic, write_npy_1d_atomic, write_npy_2d_atomic,
    TimeseriesError,
};

fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

/// A hand-made .npy (format 1.0) with the given header fields.
fn npy_bytes(descr: &str, fortran: bool, shape: &str, data: &[u8]) -> Vec<u8> {
    let mut dict = format!(
        "{{'descr': '{descr}', 'fortran_order': {}, 'shape': {shape}, }}",
        if fortran { "True" } else { "False" }
    );
    while (10 + dict.len() + 1) % 64 != 0 {
        dict.push(' ');
    }
    dict.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(dict.len() as u16).to_le_bytes());
    out.extend_from_slice(dict.as_bytes());
    out.extend_from_slice(data);
    out
}

#[test]
fn csv_loads_columns_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(
        dir.path(),
        "m.csv",
        b"t, road ,body\n0.0,1e-3,-2\n0.01, 2.5e-3 ,-1.5\n\n0.02,0,7\n",
    );
    let ts = load(&p).unwrap();
    assert_eq!(ts.names(), ["t", "road", "body"]);
    assert_eq!(ts.n_samples(), 3);
    assert_eq!(ts.n_columns(), 3);
    assert_eq!(ts.column("road").unwrap(), [1e-3, 2.5e-3, 0.0]);
    assert_eq!(ts.column("body").unwrap(), [-2.0, -1.5, 7.0]);
    assert_eq!(ts.source(), p.display().to_string());
}

#[test]
fn csv_missing_column_lists_available() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "m.csv", b"t,x,y\n0,1,2\n");
    let ts = load_csv(&p).unwrap();
    let e = ts.column("z").unwrap_err();
    match &e {
        TimeseriesError::MissingColumn {
            name, available, ..
        } => {
            assert_eq!(name, "z");
            assert_eq!(available, &["t", "x", "y"]);
        }
        other => panic!("{other:?}"),
    }
    let msg = e.to_string();
    assert!(
        msg.contains("\"z\"") && msg.contains("\"t\", \"x\", \"y\""),
        "{msg}"
    );
}

#[test]
fn csv_non_numeric_cell_reports_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "m.csv", b"t,x,y\n0,1,2\n1,2,abc\n");
    let e = load(&p).unwrap_err();
    match &e {
        TimeseriesError::NonNumeric {
            line,
            column,
            value,
            ..
        } => {
            assert_eq!((*line, column.as_str(), value.as_str()), (3, "y", "abc"));
        }
        other => panic!("{other:?}"),
    }
    assert!(e.to_string().contains("line 3") && e.to_string().contains("\"y\""));

    // An empty cell is not a number either; blank lines still count as lines.
    let p = write(dir.path(), "e.csv", b"t,x\n0,1\n\n1,\n");
    match load(&p).unwrap_err() {
        TimeseriesError::NonNumeric { line, column, .. } => {
            assert_eq!((line, column.as_str()), (4, "x"))
        }
        other => panic!("{other:?}"),
    }
    // CRLF line ends.
    let p = write(dir.path(), "crlf.csv", b"t,x\r\n0,1\r\n\r\n1,x1\r\n");
    match load(&p).unwrap_err() {
        TimeseriesError::NonNumeric { line, value, .. } => {
            assert_eq!((line, value.as_str()), (4, "x1"))
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn csv_nan_and_inf_report_line() {
    let dir = tempfile::tempdir().unwrap();
    for (cell, name) in [
        ("NaN", "nan.csv"),
        ("inf", "inf.csv"),
        ("-infinity", "ninf.csv"),
    ] {
        let body = format!("a,b\n1,2\n3,4\n5,{cell}\n");
        let p = write(dir.path(), name, body.as_bytes());
        let e = load(&p).unwrap_err();
        match &e {
            TimeseriesError::NonFinite { line, column, .. } => {
                assert_eq!((*line, column.as_str()), (4, "b"), "{cell}")
            }
            other => panic!("{cell}: {other:?}"),
        }
        assert!(e.to_string().contains("line 4"));
    }
}

#[test]
fn csv_unequal_column_lengths() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "m.csv", b"a,b,c\n1,2,3\n4,5\n");
    let e = load(&p).unwrap_err();
    match &e {
        TimeseriesError::RaggedRow {
            line,
            expected,
            found,
            ..
        } => {
            assert_eq!((*line, *expected, *found), (3, 3, 2))
        }
        other => panic!("{other:?}"),
    }
    assert!(e.to_string().contains("unequal length"));
}

#[test]
fn csv_empty_header_only_duplicate() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "empty.csv", b"");
    assert!(matches!(
        load(&p).unwrap_err(),
        TimeseriesError::Empty { .. }
    ));
    assert!(load(&p).unwrap_err().to_string().contains("empty"));
    let p = write(dir.path(), "hdr.csv", b"a,b\n");
    assert!(matches!(
        load(&p).unwrap_err(),
        TimeseriesError::NoData { .. }
    ));
    let p = write(dir.path(), "dup.csv", b"a,b,a\n1,2,3\n");
    assert!(matches!(
        load(&p).unwrap_err(),
        TimeseriesError::DuplicateColumn { ref name, .. } if name == "a"
    ));
}

#[test]
fn missing_file_and_unknown_extension() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("nope.csv");
    let e = load(&p).unwrap_err();
    assert!(matches!(e, TimeseriesError::Io { .. }));
    assert!(e.to_string().contains("nope.csv"));
    let p = write(dir.path(), "m.txt", b"a\n1\n");
    assert!(matches!(
        load(&p).unwrap_err(),
        TimeseriesError::UnsupportedFormat { .. }
    ));
}

#[test]
fn npy_2d_1d_fortran_f32() {
    let dir = tempfile::tempdir().unwrap();
    // C-order f8 [3, 2]: rows (1, 2), (3, 4), (5, 6).
    let data: Vec<u8> = [1.0f64, 2.0, 3.0, 4.0, 5.0, 6.0]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let p = write(
        dir.path(),
        "c.npy",
        &npy_bytes("<f8", false, "(3, 2)", &data),
    );
    let ts = load(&p).unwrap();
    assert_eq!(ts.names(), ["0", "1"]);
    assert_eq!(ts.column("0").unwrap(), [1.0, 3.0, 5.0]);
    assert_eq!(ts.column("1").unwrap(), [2.0, 4.0, 6.0]);
    // Same bytes in Fortran order: column 0 is (1, 2, 3).
    let p = write(
        dir.path(),
        "f.npy",
        &npy_bytes("<f8", true, "(3, 2)", &data),
    );
    let ts = load_npy(&p).unwrap();
    assert_eq!(ts.column("0").unwrap(), [1.0, 2.0, 3.0]);
    assert_eq!(ts.column("1").unwrap(), [4.0, 5.0, 6.0]);
    // 1-D f4.
    let data: Vec<u8> = [0.5f32, -1.25, 8.0]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let p = write(
        dir.path(),
        "one.npy",
        &npy_bytes("<f4", false, "(3,)", &data),
    );
    let ts = load(&p).unwrap();
    assert_eq!(ts.names(), ["0"]);
    assert_eq!(ts.column("0").unwrap(), [0.5, -1.25, 8.0]);
    let e = ts.column("1").unwrap_err().to_string();
    assert!(e.contains("\"0\""), "{e}");
}

#[test]
fn npy_errors() {
    let dir = tempfile::tempdir().unwrap();
    let data: Vec<u8> = [1.0f64, f64::NAN, 3.0, 4.0]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let p = write(
        dir.path(),
        "nan.npy",
        &npy_bytes("<f8", false, "(2, 2)", &data),
    );
    match load(&p).unwrap_err() {
        TimeseriesError::NonFiniteNpy { row, column, .. } => {
            assert_eq!((row, column.as_str()), (0, "1"))
        }
        other => panic!("{other:?}"),
    }
    let p = write(
        dir.path(),
        "3d.npy",
        &npy_bytes("<f8", false, "(1, 2, 2)", &data),
    );
    let e = load(&p).unwrap_err();
    assert!(
        matches!(e, TimeseriesError::Npy { .. }) && e.to_string().contains("shape"),
        "{e}"
    );
    let p = write(dir.path(), "empty.npy", b"");
    assert!(matches!(
        load(&p).unwrap_err(),
        TimeseriesError::Empty { .. }
    ));
    let p = write(
        dir.path(),
        "zero.npy",
        &npy_bytes("<f8", false, "(0, 2)", &[]),
    );
    assert!(matches!(
        load(&p).unwrap_err(),
        TimeseriesError::NoData { .. }
    ));
    let p = write(dir.path(), "junk.npy", b"not an npy file at all");
    assert!(matches!(load(&p).unwrap_err(), TimeseriesError::Npy { .. }));
    let p = write(
        dir.path(),
        "str.npy",
        &npy_bytes("|S4", false, "(1,)", b"abcd"),
    );
    let e = load(&p).unwrap_err();
    assert!(e.to_string().contains("dtype"), "{e}");
}

fn tricky_values() -> Vec<f64> {
    vec![
        0.1,
        -2.5e20,
        1e-300,
        123456.789,
        0.0,
        -0.0,
        1.0 / 3.0,
        5e-324,
        f64::MAX,
    ]
}

#[test]
fn csv_writer_round_trips_exactly_and_atomically() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("out.csv");
    std::fs::write(&p, "old contents").unwrap();
    let a = tricky_values();
    let b: Vec<f64> = a.iter().map(|v| v * -0.5).collect();
    write_csv_atomic(&p, &["f", "H"], &[&a, &b]).unwrap();
    let ts = load(&p).unwrap();
    assert_eq!(ts.names(), ["f", "H"]);
    let back_a = ts.column("f").unwrap();
    for (x, y) in back_a.iter().zip(&a) {
        assert_eq!(x.to_bits(), y.to_bits(), "{x} vs {y}");
    }
    assert_eq!(ts.column("H").unwrap(), b.as_slice());
    assert!(!dir.path().join("out.csv.tmp").exists());
    let e = write_csv_atomic(&p, &["a", "b"], &[&a[..], &a[..3]]).unwrap_err();
    assert!(
        matches!(e, TimeseriesError::UnequalLengths { len: 3, .. }),
        "{e:?}"
    );
    // The failed write left the previous file intact.
    assert_eq!(load(&p).unwrap().n_samples(), a.len());
}

#[test]
fn npy_writers_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let a = tricky_values();
    let b: Vec<f64> = (0..a.len()).map(|i| i as f64 * 0.25).collect();
    let p2 = dir.path().join("t.npy");
    write_npy_2d_atomic(&p2, &[&a, &b]).unwrap();
    let ts = load(&p2).unwrap();
    assert_eq!(ts.names(), ["0", "1"]);
    assert_eq!(ts.column("0").unwrap(), a.as_slice());
    assert_eq!(ts.column("1").unwrap(), b.as_slice());
    let p1 = dir.path().join("v.npy");
    write_npy_1d_atomic(&p1, &b).unwrap();
    assert_eq!(load(&p1).unwrap().column("0").unwrap(), b.as_slice());
    assert!(!dir.path().join("t.npy.tmp").exists() && !dir.path().join("v.npy.tmp").exists());
    // A directory that does not exist: an I/O error naming the path.
    let bad = dir.path().join("no/such/dir/x.npy");
    let e = write_npy_1d_atomic(&bad, &b).unwrap_err();
    assert!(e.to_string().contains("x.npy"), "{e}");
}

// ------------------------------------------------------------ `frfsweep estimate` as a user runs it

fn frfsweep(args: &[&str]) -> (bool, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_frfsweep"))
        .args(args)
        .output()
        .expect("binary runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A CSV of 2,000 samples at 100 Hz: `x` a pseudo-random input, `y` and `a-b`, `a_b`, `A_B`
/// responses, `zero` all zeros, `const` a constant.
fn measured(dir: &Path) -> String {
    let mut s = String::from("x,y,a-b,a_b,A_B,zero,const\n");
    let mut r: u64 = 0x2545_f491_4f6c_dd1d;
    let mut prev = 0.0;
    for _ in 0..2000 {
        r ^= r << 13;
        r ^= r >> 7;
        r ^= r << 17;
        let x = (r >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
        let y = 0.6 * x + 0.3 * prev;
        prev = x;
        s.push_str(&format!("{x},{y},{y},{},{},0,3.5\n", 2.0 * y, -y));
    }
    write(dir, "m.csv", s.as_bytes()).display().to_string()
}

/// `estimate` of `csv` into `out` at 100 Hz, input column `x` unless `extra` names one.
fn estimate(csv: &str, out: &Path, extra: &[&str]) -> (bool, String, String) {
    let o = out.display().to_string();
    let mut a = vec!["estimate", "--input", csv, "--out", &o];
    if !extra.contains(&"--input-column") {
        a.extend_from_slice(&["--input-column", "x"]);
    }
    if !extra.contains(&"--fs") {
        a.extend_from_slice(&["--fs", "100"]);
    }
    a.extend_from_slice(extra);
    frfsweep(&a)
}

fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map(|r| {
            r.map(|e| e.unwrap().file_name().into_string().unwrap())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

#[test]
fn estimate_refuses_columns_that_share_a_file_name() {
    let dir = tempfile::tempdir().unwrap();
    let csv = measured(dir.path());
    let out = dir.path().join("e");
    for (a, b, shared) in [("a-b", "a_b", "a_b"), ("a_b", "A_B", "a_b"), ("y", "y", "")] {
        let (ok, _, err) = estimate(
            &csv,
            &out,
            &[
                "--output-column",
                a,
                "--output-column",
                b,
                "--segment-length",
                "200",
            ],
        );
        assert!(!ok, "{a} {b}");
        assert!(err.contains("--output-column"), "{err}");
        if shared.is_empty() {
            assert!(err.contains("given twice"), "{err}");
        } else {
            assert!(err.contains(&format!("h1_gain_{shared}.npy")), "{err}");
        }
        assert!(entries(&out).is_empty(), "written: {:?}", entries(&out));
    }
    // Distinct names are fine.
    let (ok, _, err) = estimate(
        &csv,
        &out,
        &[
            "--output-column",
            "a-b",
            "--output-column",
            "y",
            "--formats",
            "none",
        ],
    );
    assert!(ok, "{err}");
}

#[test]
fn estimate_refuses_inputs_that_are_nan_in_every_bin() {
    let dir = tempfile::tempdir().unwrap();
    let csv = measured(dir.path());
    let out = dir.path().join("e");
    let cases: [(&[&str], &str); 6] = [
        (
            &["--input-column", "zero", "--output-column", "y"],
            "input column \"zero\" carries no signal",
        ),
        (
            &["--input-column", "const", "--output-column", "y"],
            "input column \"const\" carries no signal",
        ),
        (
            &["--output-column", "zero"],
            "output column \"zero\" carries no signal",
        ),
        (
            &["--output-column", "y", "--fs", "1e-300"],
            "--detrend: detrend = constant leaves nothing of a segment of 1 sample",
        ),
        (
            &[
                "--output-column",
                "y",
                "--segment-length",
                "2",
                "--symmetric",
            ],
            "--window: the symmetric hann window of 2 samples is all zeros",
        ),
        (
            &[
                "--output-column",
                "y",
                "--segment-length",
                "2",
                "--detrend",
                "linear",
            ],
            "--detrend: detrend = linear leaves nothing",
        ),
    ];
    for (extra, msg) in cases {
        let (ok, _, err) = estimate(&csv, &out, extra);
        assert!(!ok && err.contains(msg), "{extra:?}: {err}");
        assert!(
            entries(&out).is_empty(),
            "{extra:?} wrote {:?}",
            entries(&out)
        );
    }
}

#[test]
#[cfg(feature = "plot")]
fn estimate_of_one_sample_segments_writes_data_and_skips_figures() {
    let dir = tempfile::tempdir().unwrap();
    let csv = measured(dir.path());
    let out = dir.path().join("e");
    let (ok, stdout, err) = estimate(
        &csv,
        &out,
        &[
            "--output-column",
            "y",
            "--segment-length",
            "1",
            "--detrend",
            "none",
        ],
    );
    assert!(ok, "{err}");
    assert!(stdout.contains("1 frequencies, 2000 segments"), "{stdout}");
    assert!(err.contains("note: Bode figure skipped"), "{err}");
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(m["status"], "complete");
    assert_eq!(m["notes"].as_array().unwrap().len(), 2);
    assert!(!out.join("bode.png").exists());
    // One-sample segments: H1 = Σ x y / Σ x², exactly the least-squares gain.
    let ts = load(&csv).unwrap();
    let (x, y) = (ts.column("x").unwrap(), ts.column("y").unwrap());
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| a * b).sum();
    let sxx: f64 = x.iter().map(|a| a * a).sum();
    let (_, g) = frfsweep::output::npy::read_f64(&out.join("h1_gain_y.npy")).unwrap();
    assert!(
        (g[0] - sxy / sxx).abs() <= 1e-12 * g[0],
        "{} vs {}",
        g[0],
        sxy / sxx
    );
}

#[test]
fn estimate_refuses_a_used_out_and_overwrite_replaces_it() {
    let dir = tempfile::tempdir().unwrap();
    let csv = measured(dir.path());
    let out = dir.path().join("e");
    let two = [
        "--output-column",
        "y",
        "--output-column",
        "a_b",
        "--segment-length",
        "200",
    ];
    let (ok, _, err) = estimate(&csv, &out, &two);
    assert!(ok, "{err}");
    let first = entries(&out);
    assert!(
        first.contains(&"h1_gain_a_b.npy".to_string())
            && first.contains(&"bode.png".to_string()) == cfg!(feature = "plot")
    );
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    let mut listed: Vec<String> = m["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap().to_string())
        .collect();
    listed.push("manifest.json".into());
    listed.sort();
    assert_eq!(listed, first, "the manifest lists every file");

    let one = [
        "--output-column",
        "y",
        "--segment-length",
        "100",
        "--formats",
        "none",
    ];
    let (ok, _, err) = estimate(&csv, &out, &one);
    assert!(
        !ok && err.contains("already holds a previous estimate") && err.contains("--overwrite"),
        "{err}"
    );
    assert_eq!(entries(&out), first, "a refused run changes nothing");

    let mut over = one.to_vec();
    over.push("--overwrite");
    let (ok, _, err) = estimate(&csv, &out, &over);
    assert!(ok, "{err}");
    assert_eq!(
        entries(&out),
        [
            "coherence_y.npy",
            "estimate.csv",
            "frequency.npy",
            "h1_gain_y.npy",
            "h1_phase_y.npy",
            "h1_random_error_y.npy",
            "h2_gain_y.npy",
            "manifest.json"
        ],
        "the previous run's files are gone"
    );
    let (_, f) = frfsweep::output::npy::read_f64(&out.join("frequency.npy")).unwrap();
    assert_eq!(f.len(), 51);

    // A file an estimate does not write: refused even with --overwrite, and kept.
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let (ok, _, err) = estimate(&csv, &out, &over);
    assert!(!ok && err.contains("notes.txt"), "{err}");
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine"
    );
    assert!(out.join("manifest.json").exists());
}

#[test]
fn estimate_refuses_conflicting_options() {
    let dir = tempfile::tempdir().unwrap();
    let csv = measured(dir.path());
    let out = dir.path().join("e");
    for (extra, msg) in [
        (
            &["--preset", "tfestimate", "--resolution", "0.5"][..],
            "--resolution: cannot be combined with preset tfestimate",
        ),
        (
            &["--overlap", "0.5", "--noverlap", "10"][..],
            "cannot be used with",
        ),
        (
            &["--segment-length", "100", "--noverlap", "100"][..],
            "--noverlap: noverlap = 100 must be less than nperseg = 100",
        ),
        (&["--window", "kaiser"][..], "unknown window \"kaiser\""),
        (&["--preset", "welch"][..], "unknown preset \"welch\""),
        (
            &["--formats", "pdf"][..],
            "--formats: unknown format \"pdf\"",
        ),
    ] {
        let mut a = vec!["--output-column", "y"];
        a.extend_from_slice(extra);
        let (ok, _, err) = estimate(&csv, &out, &a);
        assert!(!ok && err.contains(msg), "{extra:?}: {err}");
        assert!(entries(&out).is_empty());
    }
}
