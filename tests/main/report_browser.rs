//! `report.html` in a real browser: headless Chromium renders a run's report, takes a
//! screenshot, and a check script reports how many images decoded and whether the page asked
//! for anything outside itself.
//!
//! The check runs on a copy of the page whose Content-Security-Policy also allows one inline
//! script (the report itself has none); the script listens for `securitypolicyviolation`
//! (every request the policy refuses: a linked file, a remote font) and, after `load`, counts
//! the images with `complete && naturalWidth > 0` and the resources the Performance API saw.
//! Chromium's `--dump-dom` prints the DOM after the script wrote its verdict into it.
//!
//! Chromium is Debian's `chromium` (or `FRFSWEEP_CHROMIUM`). Without it the test skips and says
//! why, unless `FRFSWEEP_REQUIRE_BROWSER=1` (set by `.ci/run`, which installs it): then it fails.

use crate::common;
use common::ReplaceOnce;

use frfsweep::study::report;
use frfsweep::sweep::SweepFile;
use std::path::PathBuf;
use std::process::Command;

fn chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("FRFSWEEP_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    for name in ["chromium", "chromium-browser", "google-chrome"] {
        if let Ok(out) = Command::new("which").arg(name).output() {
            if out.status.success() {
                let p = String::from_utf8_lossy(&out.stdout).trim().to_string();
                if !p.is_empty() {
                    return Some(PathBuf::from(p));
                }
            }
        }
    }
    None
}

const CHECK: &str = r#"<script>
var violations = [];
document.addEventListener('securitypolicyviolation', function (e) {
  violations.push(e.blockedURI + ' ' + e.violatedDirective);
});
window.addEventListener('load', function () {
  var imgs = Array.prototype.slice.call(document.images);
  var ok = imgs.filter(function (i) { return i.complete && i.naturalWidth > 0; }).length;
  var res = performance.getEntriesByType('resource').map(function (r) { return r.name; });
  var d = document.createElement('pre');
  d.id = 'frfsweep-check';
  d.textContent = 'CHECK images=' + imgs.length + ' decoded=' + ok +
    ' resources=' + res.length + ' violations=' + violations.length + ' END ' +
    res.concat(violations).join(' | ');
  document.body.appendChild(d);
});
</script>"#;

#[test]
fn report_html_renders_in_headless_chromium_with_nothing_outside_it() {
    let Some(browser) = chromium() else {
        if std::env::var("FRFSWEEP_REQUIRE_BROWSER").as_deref() == Ok("1") {
            panic!("FRFSWEEP_REQUIRE_BROWSER=1 but no chromium on PATH (apt-get install chromium, or set FRFSWEEP_CHROMIUM)");
        }
        eprintln!("SKIPPED report_html_renders_in_headless_chromium: no chromium on PATH (apt-get install chromium; FRFSWEEP_REQUIRE_BROWSER=1 makes this a failure)");
        return;
    };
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
    let figures = r.report.figures.len();
    assert!(figures >= 3, "{figures} figures");
    // moved away from its directory, as a mailed report is: it must still be whole
    let alone = tempfile::tempdir().unwrap();
    let page = alone.path().join("report.html");
    let html = std::fs::read_to_string(&r.html).unwrap();
    std::fs::write(&page, &html).unwrap();
    let checked = alone.path().join("checked.html");
    let with_script = html
        .replace_once(
            report::CSP,
            &format!("{}; script-src 'unsafe-inline'", report::CSP),
        )
        .replace_once("</head>", &format!("{CHECK}\n</head>"));
    assert_ne!(with_script, html, "the check script went in");
    std::fs::write(&checked, with_script).unwrap();
    let profile = alone.path().join("profile");
    let common = |c: &mut Command| {
        c.args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--disable-extensions",
            "--virtual-time-budget=10000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()));
    };
    let mut dump = Command::new(&browser);
    common(&mut dump);
    let out = dump
        .arg("--dump-dom")
        .arg(format!("file://{}", checked.display()))
        .output()
        .expect("chromium runs");
    let dom = String::from_utf8_lossy(&out.stdout);
    // the verdict the script wrote (the script's own text holds the marker too: skip it)
    let verdict = dom
        .split("id=\"frfsweep-check\">CHECK ")
        .nth(1)
        .and_then(|s| s.split(" END").next())
        .unwrap_or_else(|| {
            panic!(
                "no verdict in the DOM (status {:?}); stderr: {}",
                out.status,
                String::from_utf8_lossy(&out.stderr)
            )
        })
        .to_string();
    eprintln!("chromium: {verdict}");
    assert_eq!(
        verdict,
        format!("images={figures} decoded={figures} resources=0 violations=0"),
        "every figure decodes and nothing outside the page is requested: {dom}"
    );
    // the page as written (no script) renders: a screenshot of it
    let shot = alone.path().join("report.png");
    let mut sc = Command::new(&browser);
    common(&mut sc);
    let out = sc
        .arg(format!("--screenshot={}", shot.display()))
        .arg("--window-size=1200,2400")
        .arg(format!("file://{}", page.display()))
        .output()
        .expect("chromium runs");
    let png = std::fs::read(&shot).unwrap_or_else(|e| {
        panic!(
            "no screenshot ({e}); stderr: {}",
            String::from_utf8_lossy(&out.stderr)
        )
    });
    assert_eq!(&png[1..4], b"PNG");
    // a rendered page of tables and figures is far from a blank one (a blank 1200x2400 PNG
    // compresses to a few KiB)
    assert!(png.len() > 50_000, "screenshot of {} bytes", png.len());
    if let Some(keep) = std::env::var_os("FRFSWEEP_KEEP_SCREENSHOT") {
        std::fs::copy(&shot, keep).unwrap();
    }
}
