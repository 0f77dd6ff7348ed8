//! `frfsweep report` on a run and on a study directory, and the study subcommands' flags as
//! the binary will parse them (`StudyCommand` flattened into a command enum).

use crate::common;

use clap::Parser;
use frfsweep::study::cli::{dispatch, StudyCommand};
use frfsweep::study::report;
use frfsweep::sweep::SweepFile;

#[derive(Parser)]
struct Cli {
    #[command(subcommand)]
    command: StudyCommand,
}

fn parse(args: &[&str]) -> Result<StudyCommand, clap::Error> {
    let mut v = vec!["frfsweep"];
    v.extend(args);
    Cli::try_parse_from(v).map(|c| c.command)
}

#[test]
fn report_of_a_run_directory() {
    let dir = tempfile::tempdir().unwrap();
    let file = SweepFile::load(&common::short_linear(dir.path())).unwrap();
    let run_dir = dir.path().join("run");
    frfsweep::run::run(
        &file,
        &frfsweep::run::RunOptions {
            out: Some(run_dir.clone()),
            quiet: true,
            ..Default::default()
        },
    )
    .unwrap();
    let r = report::run(&run_dir).unwrap();
    assert_eq!(r.report.kind, "run");
    let titles: Vec<&str> = r.report.tables.iter().map(|t| t.title.as_str()).collect();
    assert!(titles.contains(&"Run"), "{titles:?}");
    assert!(
        titles
            .iter()
            .any(|t| t.starts_with("Against the analytic FRF")),
        "{titles:?}"
    );
    let md = std::fs::read_to_string(&r.markdown).unwrap();
    let html = std::fs::read_to_string(&r.html).unwrap();
    // without the `plot` feature: no figures, and the report says why
    assert_eq!(r.report.figures.is_empty(), !cfg!(feature = "plot"));
    assert_eq!(
        html.contains("<h2>Figures</h2>\n<p>None: figures (png, svg) skipped"),
        !cfg!(feature = "plot"),
        "{html}"
    );
    for f in &r.report.figures {
        assert!(f.ends_with(".png"));
        assert!(md.contains(&format!("]({f})")), "{f} not in report.md");
        // embedded, not linked: the SVG twin as a data: URI
        assert!(
            html.contains("<img src=\"data:image/svg+xml;base64,")
                && html.contains(&format!("alt=\"{f}\"")),
            "{f} not embedded in report.html"
        );
    }
    assert_eq!(
        html.matches("<img src=\"data:image/").count(),
        r.report.figures.len(),
        "every figure is a data: URI"
    );
    assert!(md.contains("| sprung_displacement |"));
    assert!(html.starts_with("<!DOCTYPE html>") && html.trim_end().ends_with("</html>"));
    assert!(!html.contains("<script") && !html.contains("://") && !html.contains("href="));
    assert!(html.contains(report::CSP));
    // result numbers: the resonances of the linear car (body about 1.2 Hz in the paper's car)
    // and the shares of lift-off, and the sweep file itself
    assert!(html.contains("Resonances"), "no resonance table");
    assert!(html.contains("Lift-off and bump-stop shares"));
    assert!(html.contains("<h2>Sweep file</h2>"));
    // The report does not list itself.
    let again = report::run(&run_dir).unwrap();
    assert!(again
        .report
        .files
        .iter()
        .all(|(n, _)| !n.starts_with("report.")));
}

#[test]
fn study_commands_run_from_their_flags_and_report() {
    let dir = tempfile::tempdir().unwrap();
    let file = common::short_linear(dir.path());
    let out = dir.path().join("fit");
    let f = file.to_str().unwrap();
    let o = out.to_str().unwrap();
    let cmd = parse(&[
        "fit",
        "linear",
        f,
        "--out",
        o,
        "--coarse",
        "1200,2000,200",
        "--formats",
        "png",
    ])
    .unwrap();
    dispatch(cmd).unwrap();
    let fit: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("fit.json")).unwrap()).unwrap();
    // The file's damper is linear, 1500 N s/m.
    for b in fit["fits"].as_array().unwrap() {
        assert_eq!(b["coefficient_n_s_per_m"].as_f64().unwrap(), 1500.0, "{b}");
    }
    assert_eq!(
        out.join("fig11_tire_force.png").exists(),
        cfg!(feature = "plot")
    );
    assert!(!out.join("fig11_tire_force.svg").exists());
    dispatch(parse(&["report", o]).unwrap()).unwrap();
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        md.contains("Best linear damping coefficient per band"),
        "{md}"
    );
    assert_eq!(
        md.contains("![fig11_tire_force.png](fig11_tire_force.png)"),
        cfg!(feature = "plot")
    );
    assert!(
        md.contains("| whole band | 0.5 - 25 | 1600 | 1500 | 0 |"),
        "{md}"
    );
}

#[test]
fn flags_are_checked_with_messages_that_name_them() {
    assert!(parse(&["fit", "linear", "--coarse", "1000,3000,200"]).is_ok());
    assert!(parse(&[
        "fit",
        "bilinear",
        "--objective",
        "sprung",
        "--knee-range",
        "0.1,0.3"
    ])
    .is_ok());
    assert!(parse(&["fit", "bilinear", "--objective", "nowhere"]).is_err());
    assert!(parse(&["optimize", "--class", "C", "--class", "D", "--speed", "20"]).is_ok());
    assert!(parse(&["eusama", "--run-down", "--amplitude", "0.003"]).is_ok());
    assert!(parse(&["report"]).is_err());
    let err = |args: &[&str]| dispatch(parse(args).unwrap()).unwrap_err().to_string();
    let e = err(&["fit", "linear", "--coarse", "1000,3000"]);
    assert!(e.contains("--coarse"), "{e}");
    let e = err(&["fit", "linear", "--set", "novalue"]);
    assert!(e.contains("--set"), "{e}");
    let e = err(&["fit", "linear", "--set", "vehicle.sprung_mass=-3"]);
    assert!(e.contains("vehicle.sprung_mass"), "{e}");
    let e = err(&["fit", "linear", "--input", "x.csv"]);
    assert!(e.contains("--input-column"), "{e}");
    let e = err(&["fit", "linear", "--formats", "gif"]);
    assert!(e.contains("--formats"), "{e}");
    let e = err(&["ablate", "--bilinear", "1,2,3,4"]);
    assert!(e.contains("--bilinear"), "{e}");
    let e = err(&["optimize", "--amplitude", "0.01"]);
    assert!(e.contains("--amplitude"), "{e}");
    let e = err(&["eusama", "sweeps/iso8608-road.toml"]);
    assert!(e.contains("excitation.kind"), "{e}");
    let e = err(&["report", "/nonexistent/dir"]);
    assert!(e.contains("manifest.json"), "{e}");
}
