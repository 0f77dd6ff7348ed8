//! The Bode figures draw the error bands: a multisine run's BLA with its distortion band, a
//! Welch run's H1 with its random-error band, and `estimate`'s H1 with its band; each SVG must
//! hold the band's polygon and its legend entry, not only exist.

use crate::common;
use common::ReplaceOnce;

use frfsweep::run::figures::{DISTORTION_BAND, H1_BAND};
use frfsweep::sweep::SweepFile;

/// Runs `file` into `dir/run` quietly.
fn run_into(file: &SweepFile, dir: &std::path::Path) -> std::path::PathBuf {
    let out = dir.join("run");
    frfsweep::run::run(
        file,
        &frfsweep::run::RunOptions {
            out: Some(out.clone()),
            quiet: true,
            ..Default::default()
        },
    )
    .unwrap();
    out
}

/// `svg` holds a filled band polygon and the legend text `label`.
fn assert_band(svg: &std::path::Path, label: &str) {
    let text = std::fs::read_to_string(svg).unwrap_or_else(|e| panic!("{}: {e}", svg.display()));
    let polygons = text.matches("<polygon").count();
    assert!(polygons >= 1, "{}: no band polygon", svg.display());
    assert!(
        text.contains(label),
        "{}: no legend entry {label:?}",
        svg.display()
    );
}

#[test]
fn multisine_run_bode_draws_the_bla_with_its_distortion_band() {
    let dir = tempfile::tempdir().unwrap();
    // the nonlinear BLA map at one amplitude, two realizations, SVG figures
    let text = std::fs::read_to_string("sweeps/multisine-bla-map.toml")
        .unwrap()
        .replace_once("realizations = 8", "realizations = 2")
        .replace_once(
            "values = [0.001, 0.003, 0.01, 0.03]",
            "values = [0.003, 0.01]",
        )
        .replace_once("formats = [\"npy\"]", "formats = [\"npy\", \"svg\"]");
    let file = SweepFile::parse("bla-bands.toml", &text).unwrap();
    let out = run_into(&file, dir.path());
    for r in ["sprung_acceleration", "suspension_deflection", "tire_force"] {
        let svg = out.join(format!("bode_{r}.svg"));
        assert_band(&svg, DISTORTION_BAND);
        let text = std::fs::read_to_string(&svg).unwrap();
        // one band per amplitude, each curve named without the realization axis
        assert!(text.matches("<polygon").count() >= 2, "{r}");
        assert!(text.contains("BLA, road amplitude = 3 mm"), "{r}");
        assert!(!text.contains("realization ="), "{r}");
    }
}

#[test]
fn welch_run_bode_draws_h1_with_its_random_error_band() {
    let dir = tempfile::tempdir().unwrap();
    let file = SweepFile::load(&common::short_linear(dir.path())).unwrap();
    let out = run_into(&file, dir.path());
    assert_band(&out.join("bode_sprung_acceleration.svg"), H1_BAND);
}

#[test]
fn estimate_bode_draws_h1_with_its_random_error_band() {
    use frfsweep::commands::estimate::{self, EstimateOptions};
    let dir = tempfile::tempdir().unwrap();
    // a noisy first-order filter of a deterministic pseudo-random input
    let n = 4096;
    let mut s = 1u64;
    let mut next = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let x: Vec<f64> = (0..n).map(|_| next()).collect();
    let mut y = vec![0.0; n];
    for i in 1..n {
        y[i] = 0.9 * y[i - 1] + x[i];
    }
    let mut csv = String::from("x,y\n");
    for i in 0..n {
        csv.push_str(&format!("{:e},{:e}\n", x[i], y[i] + 0.5 * next()));
    }
    let input = dir.path().join("record.csv");
    std::fs::write(&input, csv).unwrap();
    let e = estimate::run(&EstimateOptions {
        input,
        input_column: "x".into(),
        output_columns: vec!["y".into()],
        fs: 100.0,
        welch: frfsweep::spectral::WelchRequest {
            segment_length: Some(256),
            ..Default::default()
        },
        out: dir.path().join("est"),
        formats: vec!["svg".into()],
        overwrite: true,
    })
    .unwrap();
    assert!(e.files.iter().any(|f| f == "bode.svg"));
    assert_band(&dir.path().join("est/bode.svg"), H1_BAND);
}
