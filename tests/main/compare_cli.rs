//! `frfsweep compare` on hand-made run directories: non-finite cells located and judged by its
//! stated rule, tolerances checked, phases compared by wrapped difference.

use std::path::Path;

use frfsweep::commands::compare::{compare, wrapped_difference, ArrayKind, Tolerances};
use frfsweep::output::npy::write_f64;

fn frfsweep(args: &[&str]) -> (Option<i32>, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_frfsweep"))
        .args(args)
        .output()
        .expect("binary runs");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A finished directory holding `arrays` (name, shape, values) and a manifest with `extra`.
fn run_dir(dir: &Path, arrays: &[(&str, &[usize], Vec<f64>)], extra: serde_json::Value) {
    std::fs::create_dir_all(dir).unwrap();
    for (name, shape, v) in arrays {
        write_f64(&dir.join(name), shape, v).unwrap();
    }
    let mut m = serde_json::json!({"status": "complete"});
    if let serde_json::Value::Object(e) = extra {
        m.as_object_mut().unwrap().extend(e);
    }
    std::fs::write(dir.join("manifest.json"), m.to_string()).unwrap();
}

fn grid(f: impl Fn(usize) -> f64) -> Vec<f64> {
    (0..12).map(f).collect()
}

const NAN: f64 = f64::NAN;
const INF: f64 = f64::INFINITY;

#[test]
fn non_finite_cells_are_located_and_judged_by_the_rule() {
    let d = tempfile::tempdir().unwrap();
    let base = grid(|i| 1.0 + i as f64);
    // A: NaN at [1, 2] where B has a number; NaN at [0, 0] in both; +inf at [2, 3] in both;
    // -inf at [0, 1] in A where B has +inf; +inf at [2, 0] in A where B has a number.
    let mut a = base.clone();
    let mut b = base.clone();
    a[6] = NAN;
    a[0] = NAN;
    b[0] = NAN;
    a[11] = INF;
    b[11] = INF;
    a[1] = -INF;
    b[1] = INF;
    a[8] = INF;
    run_dir(
        &d.path().join("a"),
        &[("gain_x.npy", &[3, 4], a)],
        serde_json::json!({}),
    );
    run_dir(
        &d.path().join("b"),
        &[("gain_x.npy", &[3, 4], b)],
        serde_json::json!({}),
    );
    let c = compare(
        &d.path().join("a"),
        &d.path().join("b"),
        &Tolerances::new(1e-6, 0.0, None),
    )
    .unwrap();
    assert!(!c.passed());
    let g = &c.arrays[0];
    assert_eq!((g.nan_equal, g.inf_equal, g.nonfinite_mismatch), (1, 1, 3));
    assert_eq!(g.compared, 7);
    assert_eq!(g.violations, 0);
    let at: Vec<Vec<usize>> = g.nonfinite_cells.iter().map(|c| c.coords.clone()).collect();
    assert_eq!(at, vec![vec![0, 1], vec![1, 2], vec![2, 0]]);
    let (code, stdout, _) = frfsweep(&[
        "compare",
        d.path().join("a").to_str().unwrap(),
        d.path().join("b").to_str().unwrap(),
    ]);
    assert_eq!(code, Some(1), "{stdout}");
    assert!(
        stdout.contains("gain_x.npy: 3 non-finite cells differ: [0, 1] (a -inf, b inf), [1, 2] (a NaN, b 7), [2, 0] (a inf, b 9)"),
        "{stdout}"
    );
    assert!(
        stdout.contains("1 cells NaN in both runs, 1 the same infinity in both: equal by rule"),
        "{stdout}"
    );

    // Only the rule's pairs: equal, and said so.
    let mut a = base.clone();
    a[0] = NAN;
    a[3] = -INF;
    let b = a.clone();
    run_dir(
        &d.path().join("c"),
        &[("gain_x.npy", &[3, 4], a)],
        serde_json::json!({}),
    );
    run_dir(
        &d.path().join("e"),
        &[("gain_x.npy", &[3, 4], b)],
        serde_json::json!({}),
    );
    let (code, stdout, _) = frfsweep(&[
        "compare",
        d.path().join("c").to_str().unwrap(),
        d.path().join("e").to_str().unwrap(),
        "--rtol",
        "0",
    ]);
    assert_eq!(code, Some(0), "{stdout}");
    assert!(
        stdout.contains("equal by rule") && stdout.contains("PASS"),
        "{stdout}"
    );
}

#[test]
fn tolerances_must_be_finite_and_non_negative() {
    let d = tempfile::tempdir().unwrap();
    run_dir(
        &d.path().join("a"),
        &[("gain_x.npy", &[3, 4], grid(|i| i as f64))],
        serde_json::json!({}),
    );
    let a = d.path().join("a");
    let a = a.to_str().unwrap();
    for (flag, v) in [
        ("--rtol", "nan"),
        ("--rtol=-1", ""),
        ("--atol", "NaN"),
        ("--atol", "inf"),
        ("--phase-atol=-1e-3", ""),
        ("--phase-atol", "nan"),
    ] {
        let mut args = vec!["compare", a, a, flag];
        if !v.is_empty() {
            args.push(v);
        }
        let (code, stdout, stderr) = frfsweep(&args);
        let name = flag.split('=').next().unwrap();
        assert_eq!(code, Some(1), "{args:?}");
        assert!(
            stderr.contains(&format!("{name}: must be a finite number >= 0")),
            "{args:?}: {stderr}"
        );
        assert!(stdout.is_empty(), "{stdout}");
    }
    let (code, stdout, _) = frfsweep(&["compare", a, a, "--rtol", "0"]);
    assert_eq!(code, Some(0), "{stdout}");
}

#[test]
fn phases_are_compared_by_wrapped_absolute_difference() {
    let pi = std::f64::consts::PI;
    assert_eq!(wrapped_difference(0.5, 0.5), 0.0);
    assert!((wrapped_difference(pi - 1e-9, -pi + 1e-9) - 2e-9).abs() < 1e-15);
    assert!((wrapped_difference(-3.0, 3.0) - (2.0 * pi - 6.0)).abs() < 1e-15);
    assert!((wrapped_difference(0.1, -0.2) - 0.3).abs() < 1e-15);

    let d = tempfile::tempdir().unwrap();
    // Phases near zero 7e-7 rad apart, and across the ±π cut; a gain with the same numbers
    // still compared relatively; `angle_x.npy` is a phase by the manifest's unit.
    let pa = grid(|i| if i < 6 { 7e-7 } else { pi - 1e-8 });
    let pb = grid(|i| if i < 6 { 0.0 } else { -pi + 1e-8 });
    let arrays = |p: Vec<f64>, g: Vec<f64>| {
        vec![
            ("phase_x.npy", &[3usize, 4][..], p.clone()),
            ("h1_phase_x.npy", &[3, 4][..], p.clone()),
            ("angle_x.npy", &[3, 4][..], p),
            ("gain_x.npy", &[3, 4][..], g),
        ]
    };
    let units = serde_json::json!({"arrays": [{"file": "angle_x.npy", "unit": "rad"}]});
    run_dir(
        &d.path().join("a"),
        &arrays(pa.clone(), grid(|i| 1.0 + i as f64)),
        units.clone(),
    );
    run_dir(
        &d.path().join("b"),
        &arrays(pb, grid(|i| 1.0 + i as f64)),
        units.clone(),
    );
    let (a, b) = (d.path().join("a"), d.path().join("b"));
    let c = compare(&a, &b, &Tolerances::new(1e-6, 0.0, None)).unwrap();
    for n in ["angle_x.npy", "h1_phase_x.npy", "phase_x.npy"] {
        let x = c.arrays.iter().find(|x| x.name == n).unwrap();
        assert_eq!(x.kind, ArrayKind::Phase, "{n}");
        assert!((x.max_abs - 7e-7).abs() < 1e-12, "{n}: {}", x.max_abs);
        assert_eq!(x.violations, 0, "{n}");
    }
    assert!(c.passed());
    let g = c.arrays.iter().find(|x| x.name == "gain_x.npy").unwrap();
    assert_eq!(g.kind, ArrayKind::Value);

    // Their own tolerance: 7e-7 rad is beyond 1e-7 rad, located at the first cell.
    let (code, stdout, _) = frfsweep(&[
        "compare",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--phase-atol",
        "1e-7",
    ]);
    assert_eq!(code, Some(1), "{stdout}");
    let line = stdout
        .lines()
        .find(|l| l.starts_with("phase_x.npy"))
        .unwrap();
    assert!(
        line.contains("phase") && line.contains("7.000e-7") && line.ends_with("[0, 0]"),
        "{line}"
    );
    assert!(line.contains(" 6 "), "6 cells over: {line}");
    // rtol does not apply to phases: a loose rtol does not pass them.
    let c = compare(&a, &b, &Tolerances::new(1.0, 0.0, Some(1e-7))).unwrap();
    assert!(!c.passed());
    // The gain is still relative: 1e-3 relative off fails at rtol 1e-6, passes at 1e-2.
    run_dir(
        &d.path().join("c"),
        &arrays(pa, grid(|i| (1.0 + i as f64) * 1.001)),
        units,
    );
    let c = compare(&d.path().join("c"), &b, &Tolerances::new(1e-6, 0.0, None)).unwrap();
    let g = c.arrays.iter().find(|x| x.name == "gain_x.npy").unwrap();
    assert_eq!(g.violations, 12);
    assert!((g.max_rel - 1e-3).abs() < 1e-12);
    assert!(
        compare(&d.path().join("c"), &b, &Tolerances::new(1e-2, 0.0, None))
            .unwrap()
            .passed()
    );
}
