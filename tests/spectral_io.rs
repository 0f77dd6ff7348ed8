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
