//! MATLAB Level 5 files: `.mat` inputs as scipy's `savemat` (and MATLAB's `save`) write them,
//! compressed or not (fixtures from tests/fixtures/mat/make_mat.py), and the run writer's
//! `.mat` read back by the same reader.

use frfsweep::io::timeseries::load;
use std::path::Path;

fn fixture(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/mat")
        .join(name)
}

#[test]
fn mat_inputs_give_their_vectors_and_matrix_columns() {
    for name in ["timeseries_compressed.mat", "timeseries_plain.mat"] {
        let ts = load(fixture(name)).unwrap();
        let mut names: Vec<&str> = ts.names().iter().map(String::as_str).collect();
        names.sort();
        // fs (1 x 1) is not a column; the n x 2 matrix gives data_1, data_2.
        assert_eq!(names, ["accel", "data_1", "data_2", "road"], "{name}");
        assert_eq!(ts.n_samples(), 50);
        for i in 0..50 {
            let x = i as f64;
            assert_eq!(
                ts.column("road").unwrap()[i],
                (0.1 * x).sin(),
                "{name} row {i}"
            );
            assert_eq!(ts.column("accel").unwrap()[i], 0.5 * x - 3.0);
            assert_eq!(ts.column("data_1").unwrap()[i], x);
            assert_eq!(ts.column("data_2").unwrap()[i], x * x);
        }
    }
}

#[test]
fn the_run_writers_mat_reads_back_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("w.mat");
    let x: Vec<f64> = (0..7).map(|i| (i as f64).exp() * 1e-3).collect();
    let m: Vec<f64> = (0..14).map(|i| i as f64 * 0.25 - 1.0).collect();
    frfsweep::output::mat::write(
        &p,
        &[
            frfsweep::output::mat::Variable {
                name: "x".into(),
                shape: vec![7],
                data: x.clone(),
            },
            frfsweep::output::mat::Variable {
                name: "m".into(),
                shape: vec![7, 2],
                data: m.clone(),
            },
        ],
    )
    .unwrap();
    let ts = load(&p).unwrap();
    assert_eq!(ts.column("x").unwrap(), &x[..]);
    // C-order [7, 2]: column j of the matrix is m[i * 2 + j].
    for j in 0..2 {
        let col: Vec<f64> = (0..7).map(|i| m[i * 2 + j]).collect();
        assert_eq!(ts.column(&format!("m_{}", j + 1)).unwrap(), &col[..]);
    }
}
