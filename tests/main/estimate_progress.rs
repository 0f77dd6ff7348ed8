//! `frfsweep estimate` on a long file reports its stages on stderr: with stderr redirected
//! (not a terminal) as plain lines naming the stage (reading the input, the spectra, writing),
//! nothing with `--quiet`. `FRFSWEEP_PROGRESS_INTERVAL` shortens the 5 s between two plain
//! lines so that a file of a few MB shows them; no wall-clock assert.

use std::fmt::Write as _;
use std::process::Command;

/// A CSV of `n` samples at 1 kHz: a pseudo-random input `x` and two responses of it.
fn long_csv(path: &std::path::Path, n: usize) {
    let mut text = String::with_capacity(n * 60);
    text.push_str("t,x,y1,y2\n");
    let mut state = 12345u64;
    let (mut y1, mut y2) = (0.0f64, 0.0f64);
    for i in 0..n {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let x = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
        y1 = 0.9 * y1 + x;
        y2 = 0.5 * y2 + 2.0 * x;
        writeln!(text, "{:.4},{x:.6},{y1:.6},{y2:.6}", i as f64 * 1e-3).unwrap();
    }
    std::fs::write(path, text).unwrap();
}

fn estimate(dir: &std::path::Path, input: &std::path::Path, out: &str, quiet: bool) -> String {
    let mut c = Command::new(env!("CARGO_BIN_EXE_frfsweep"));
    c.args(["estimate", "--input"])
        .arg(input)
        .args([
            "--input-column",
            "x",
            "--output-column",
            "y1",
            "--output-column",
            "y2",
            "--fs",
            "1000",
            "--resolution",
            "1",
            "--formats",
            // a build without figures would print that it skips them, even with --quiet
            if cfg!(feature = "plot") {
                "png"
            } else {
                "none"
            },
            "--out",
        ])
        .arg(dir.join(out))
        .env("FRFSWEEP_PROGRESS_INTERVAL", "0.02");
    if quiet {
        c.arg("--quiet");
    }
    let r = c.output().unwrap();
    let err = String::from_utf8_lossy(&r.stderr).into_owned();
    assert!(r.status.success(), "{err}");
    assert!(String::from_utf8_lossy(&r.stdout).contains("segments; wrote"));
    err
}

#[test]
fn estimate_writes_plain_progress_lines_when_redirected_and_none_with_quiet() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("long.csv");
    // 150 000 rows, about 6 MB: parsing alone takes well over the 0.02 s between two lines
    long_csv(&input, 150_000);

    let err = estimate(dir.path(), &input, "plain", false);
    let lines: Vec<&str> = err
        .lines()
        .filter(|l| l.starts_with("estimate: "))
        .collect();
    assert!(!lines.is_empty(), "no plain progress line:\n{err}");
    for l in &lines {
        // `estimate: <stage>: <share> % (<done>/<total> <unit>, <rate>, ETA ...), <t> elapsed`
        assert!(
            l.contains(" % (") && l.contains("ETA") && l.ends_with("elapsed"),
            "not a progress line: {l}"
        );
        // each stage counts its own units
        let unit = [
            ("estimate: reading long.csv", " MB, "),
            ("estimate: spectra of 2 column(s)", " segments, "),
            ("estimate: writing ", " files, "),
        ]
        .iter()
        .find(|(stage, _)| l.starts_with(stage))
        .map(|(_, unit)| *unit);
        match unit {
            Some(u) => assert!(l.contains(u), "{l} does not count in{u}"),
            None => panic!("no stage named: {l}"),
        }
    }
    // bars are for terminals: no carriage returns or escape codes in a log
    assert!(!err.contains('\r') && !err.contains('\u{1b}'), "{err:?}");

    let quiet = estimate(dir.path(), &input, "quiet", true);
    assert!(quiet.is_empty(), "--quiet printed: {quiet}");
}
