//! Every plot kind writes a valid PNG and SVG atomically, and bad input is
//! a clear error naming the file, with nothing written.

use crate::plot_support;

use std::path::Path;

use frfsweep::plot::{
    bode, heatmap, lines, render_rgb, save, scatter, series_color, viridis_rgb, BodePlot,
    DrawError, Format, HeatMap, LinePlot, LineStyle, Output, PlotError, ScatterPlot, Series,
    XySeries, DEFAULT_SIZE,
};
use plot_support::{assert_png_file, assert_svg_has_texts, logspace, svg_texts, transmissibility};

const NAN: f64 = f64::NAN;

fn bode_plot() -> BodePlot {
    let f = logspace(0.5, 50.0, 100);
    let (g, p): (Vec<f64>, Vec<f64>) = f.iter().map(|&f| transmissibility(f, 1500.0)).unzip();
    BodePlot {
        title: "Bode test".into(),
        x_label: "Frequency [Hz]".into(),
        gain_label: "Gain [m/m]".into(),
        series: vec![
            Series::new("analytic", f.clone(), g.clone()).phase(p),
            Series::new("estimated", f, g).style(LineStyle::Markers),
        ],
        log_gain: false,
    }
}

fn heat_map() -> HeatMap {
    let x = logspace(0.5, 20.0, 40);
    let y = vec![1.0, 2.0, 5.0, 10.0];
    let z = y
        .iter()
        .flat_map(|&a| x.iter().map(move |&f| transmissibility(f, 3000.0 / a).0))
        .collect();
    HeatMap {
        title: "Heat map test".into(),
        x,
        y,
        z,
        x_label: "Frequency [Hz]".into(),
        y_label: "Amplitude [mm]".into(),
        z_label: "Gain [-]".into(),
        log_x: true,
        log_y: false,
        log_z: false,
        outlines: vec![],
    }
}

fn line_plot() -> LinePlot {
    let x: Vec<f64> = (0..100).map(|i| i as f64 * 0.1).collect();
    let y: Vec<f64> = x.iter().map(|v| (-v).exp()).collect();
    LinePlot {
        title: "Line test".into(),
        x_label: "Deflection [mm]".into(),
        y_label: "Density [1/mm]".into(),
        series: vec![XySeries::new("pdf", x, y).style(LineStyle::Dashed)],
        log_x: false,
        log_y: true,
        bands: vec![],
    }
}

fn scatter_plot() -> ScatterPlot {
    let x: Vec<f64> = (0..30).map(|i| 1.0 + i as f64).collect();
    let y: Vec<f64> = x
        .iter()
        .map(|v| 100.0 / v + (v * 7.0).sin() * 5.0)
        .collect();
    ScatterPlot {
        title: "Scatter test".into(),
        x_label: "Comfort [m/s2]".into(),
        y_label: "Tyre load [N]".into(),
        x,
        y,
        label: "variants".into(),
        highlight: vec![0, 5, 10, 29],
        highlight_label: "front".into(),
        connect_highlight: true,
        log_x: false,
        log_y: false,
    }
}

/// PNG + SVG exist at `<stem>.png/.svg`, are valid, have the texts, and
/// no `.tmp` file is left behind.
fn check_written(files: &[std::path::PathBuf], stem: &Path, texts: &[&str]) {
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    assert_eq!(files, [png.clone(), svg.clone()]);
    assert_png_file(&png, DEFAULT_SIZE.0, DEFAULT_SIZE.1);
    assert_svg_has_texts(&std::fs::read_to_string(&svg).unwrap(), texts);
    assert_no_tmp(stem.parent().unwrap());
}

fn assert_no_tmp(dir: &Path) {
    for e in std::fs::read_dir(dir).unwrap() {
        let name = e.unwrap().file_name();
        assert!(
            !name.to_string_lossy().ends_with(".tmp"),
            "left over {name:?}"
        );
    }
}

fn assert_no_files(dir: &Path) {
    let left: Vec<_> = std::fs::read_dir(dir).unwrap().collect();
    assert!(left.is_empty(), "files written on error: {left:?}");
}

/// The error is a `Draw` error of the expected kind naming `<stem>.png`.
fn assert_draw_error(err: PlotError, stem: &Path, no_data: bool) {
    let msg = err.to_string();
    let png = stem.with_extension("png");
    assert_eq!(err.path(), png, "{msg}");
    assert!(
        msg.contains(&png.display().to_string()),
        "path missing in {msg:?}"
    );
    match err.draw_error() {
        Some(DrawError::NoData(_)) if no_data => {}
        Some(DrawError::InvalidInput(_)) if !no_data => {}
        other => panic!("unexpected error {other:?}: {msg}"),
    }
}

#[test]
fn bode_writes_png_and_svg() {
    let dir = tempfile::tempdir().unwrap();
    let stem = dir.path().join("bode");
    let files = bode(&stem, &bode_plot()).unwrap();
    check_written(
        &files,
        &stem,
        &[
            "Bode test",
            "Frequency [Hz]",
            "Gain [m/m]",
            "Phase [deg]",
            "1 Hz",
            "10 Hz",
            "analytic",
        ],
    );
}

#[test]
fn bode_without_phase_has_one_panel() {
    let dir = tempfile::tempdir().unwrap();
    let mut p = bode_plot();
    p.series.iter_mut().for_each(|s| s.phase_rad = None);
    let files = bode(dir.path().join("g"), &p).unwrap();
    let texts = svg_texts(&std::fs::read_to_string(&files[1]).unwrap());
    assert!(texts.iter().any(|t| t == "Gain [m/m]"));
    assert!(!texts.iter().any(|t| t == "Phase [deg]"), "{texts:?}");
}

#[test]
fn bode_short_span_gets_125_ticks() {
    // Under one decade there is no decade pair: 1-2-5 ticks label the axis.
    let f = logspace(1.5, 9.0, 50);
    let g = vec![1.0; 50];
    let p = BodePlot {
        series: vec![Series::new("", f, g)],
        ..BodePlot::default()
    };
    let svg = frfsweep::plot::render_svg(&p, DEFAULT_SIZE).unwrap();
    assert_svg_has_texts(&svg, &["2 Hz", "5 Hz", "Frequency [Hz]", "Gain [-]"]);
}

#[test]
fn bode_skips_nan_and_rejects_all_nan_or_empty() {
    let dir = tempfile::tempdir().unwrap();
    let mut p = bode_plot();
    p.series[0].gain[3] = NAN;
    p.series[0].freq_hz[7] = NAN;
    p.series[1].phase_rad = Some(vec![NAN; 100]);
    bode(dir.path().join("partial"), &p).expect("partial NaN is fine");

    let dir = tempfile::tempdir().unwrap();
    let stem = dir.path().join("nan");
    let mut p = bode_plot();
    p.series
        .iter_mut()
        .for_each(|s| s.gain.iter_mut().for_each(|g| *g = NAN));
    assert_draw_error(bode(&stem, &p).unwrap_err(), &stem, true);

    let p = BodePlot {
        series: vec![],
        ..bode_plot()
    };
    assert_draw_error(bode(&stem, &p).unwrap_err(), &stem, true);
    let p = BodePlot {
        series: vec![Series::new("empty", vec![], vec![])],
        ..bode_plot()
    };
    assert_draw_error(bode(&stem, &p).unwrap_err(), &stem, true);

    let mut p = bode_plot();
    p.series[0].gain.pop();
    assert_draw_error(bode(&stem, &p).unwrap_err(), &stem, false);
    let mut p = bode_plot();
    p.series[0].phase_rad = Some(vec![0.0; 3]);
    assert_draw_error(bode(&stem, &p).unwrap_err(), &stem, false);
    assert_no_files(dir.path());
}

#[test]
fn heatmap_writes_png_and_svg() {
    let dir = tempfile::tempdir().unwrap();
    let stem = dir.path().join("map");
    let files = heatmap(&stem, &heat_map()).unwrap();
    check_written(
        &files,
        &stem,
        &[
            "Heat map test",
            "Frequency [Hz]",
            "Amplitude [mm]",
            "Gain [-]",
            "1",
            "10",
        ],
    );
}

#[test]
fn heatmap_errors() {
    let dir = tempfile::tempdir().unwrap();
    let stem = dir.path().join("map");
    let mut m = heat_map();
    m.z.iter_mut().for_each(|z| *z = NAN);
    assert_draw_error(heatmap(&stem, &m).unwrap_err(), &stem, true);
    let m = HeatMap {
        x: vec![],
        y: vec![],
        z: vec![],
        ..heat_map()
    };
    assert_draw_error(heatmap(&stem, &m).unwrap_err(), &stem, true);
    let mut m = heat_map();
    m.z.pop();
    assert_draw_error(heatmap(&stem, &m).unwrap_err(), &stem, false);
    let mut m = heat_map();
    m.y.swap(0, 1);
    assert_draw_error(heatmap(&stem, &m).unwrap_err(), &stem, false);
    let mut m = heat_map();
    m.log_y = true;
    m.y[0] = 0.0;
    assert_draw_error(heatmap(&stem, &m).unwrap_err(), &stem, false);
    assert_no_files(dir.path());
}

/// Pixels of exactly viridis(t), left of the colour bar (which starts near x = 868).
fn count_colour(buf: &[u8], rgb: [u8; 3]) -> usize {
    let (w, h) = DEFAULT_SIZE;
    (0..h)
        .flat_map(|y| (0..850).map(move |x| ((y * w + x) * 3) as usize))
        .filter(|&i| buf[i..i + 3] == rgb)
        .count()
}

#[test]
fn heatmap_cells_span_midpoints() {
    // Cells around 0, 1, 3 reach to midpoints 0.5 and 2 and mirror at the
    // ends: widths 1 : 1.5 : 2. Around 1, 10, 1000 on a log axis the
    // geometric midpoints give 1 : 1.5 : 2 decades.
    for (x, log_x) in [
        (vec![0.0, 1.0, 3.0], false),
        (vec![1.0, 10.0, 1000.0], true),
    ] {
        let m = HeatMap {
            x,
            y: vec![1.0],
            z: vec![0.0, 0.5, 1.0],
            log_x,
            ..heat_map()
        };
        let buf = render_rgb(&m, DEFAULT_SIZE).unwrap();
        let n: Vec<f64> = [0.0, 0.5, 1.0]
            .iter()
            .map(|&t| count_colour(&buf, viridis_rgb(t)) as f64)
            .collect();
        assert!(n[0] > 10_000.0, "log_x={log_x}: cells missing: {n:?}");
        for (got, want) in [(n[1] / n[0], 1.5), (n[2] / n[0], 2.0)] {
            assert!(
                (got - want).abs() < 0.03,
                "log_x={log_x}: area ratios {n:?}"
            );
        }
        // A NaN cell is left blank.
        let blank = HeatMap {
            z: vec![0.0, NAN, 1.0],
            ..m
        };
        let buf = render_rgb(&blank, DEFAULT_SIZE).unwrap();
        assert_eq!(count_colour(&buf, viridis_rgb(0.5)), 0);
        assert!(count_colour(&buf, viridis_rgb(1.0)) > 10_000);
    }
}

#[test]
fn lines_write_png_and_svg_and_skip_bad_points() {
    let dir = tempfile::tempdir().unwrap();
    let stem = dir.path().join("lines");
    let mut p = line_plot();
    p.series[0].y[0] = 0.0; // not on a log axis: skipped
    p.series[0].y[5] = NAN;
    let files = lines(&stem, &p).unwrap();
    check_written(
        &files,
        &stem,
        &["Line test", "Deflection [mm]", "Density [1/mm]", "pdf"],
    );
}

#[test]
fn lines_errors() {
    let dir = tempfile::tempdir().unwrap();
    let stem = dir.path().join("lines");
    let mut p = line_plot();
    p.series[0].y.iter_mut().for_each(|y| *y = NAN);
    assert_draw_error(lines(&stem, &p).unwrap_err(), &stem, true);
    let mut p = line_plot();
    p.series.clear();
    assert_draw_error(lines(&stem, &p).unwrap_err(), &stem, true);
    let mut p = line_plot();
    p.series[0].y.iter_mut().for_each(|y| *y = -1.0); // log y: nothing usable
    assert_draw_error(lines(&stem, &p).unwrap_err(), &stem, true);
    let mut p = line_plot();
    p.series[0].x.push(1.0);
    assert_draw_error(lines(&stem, &p).unwrap_err(), &stem, false);
    assert_no_files(dir.path());
}

#[test]
fn scatter_writes_and_highlights() {
    let dir = tempfile::tempdir().unwrap();
    let stem = dir.path().join("pareto");
    let files = scatter(&stem, &scatter_plot()).unwrap();
    check_written(
        &files,
        &stem,
        &["Scatter test", "Comfort [m/s2]", "Tyre load [N]", "front"],
    );

    let red = {
        let c = series_color(3);
        [c.0, c.1, c.2]
    };
    let count = |p: &ScatterPlot| {
        let buf = render_rgb(p, DEFAULT_SIZE).unwrap();
        buf.chunks(3).filter(|c| *c == red).count()
    };
    let none = ScatterPlot {
        highlight: vec![],
        highlight_label: String::new(),
        ..scatter_plot()
    };
    assert_eq!(count(&none), 0);
    assert!(count(&scatter_plot()) > 200, "highlighted points not drawn");
}

#[test]
fn scatter_errors() {
    let dir = tempfile::tempdir().unwrap();
    let stem = dir.path().join("pareto");
    let mut p = scatter_plot();
    p.x.iter_mut().for_each(|x| *x = NAN);
    assert_draw_error(scatter(&stem, &p).unwrap_err(), &stem, true);
    let p = ScatterPlot::default();
    assert_draw_error(scatter(&stem, &p).unwrap_err(), &stem, true);
    let mut p = scatter_plot();
    p.highlight.push(30);
    assert_draw_error(scatter(&stem, &p).unwrap_err(), &stem, false);
    let mut p = scatter_plot();
    p.y.pop();
    assert_draw_error(scatter(&stem, &p).unwrap_err(), &stem, false);
    assert_no_files(dir.path());
}

#[test]
fn output_formats_size_and_stem() {
    let dir = tempfile::tempdir().unwrap();
    let stem = dir.path().join("sub").join("gain.v2");
    let out = Output::new(&stem).formats(&[Format::Svg]);
    let files = save(&line_plot(), out).unwrap();
    assert_eq!(files, [dir.path().join("sub").join("gain.v2.svg")]);
    assert!(!dir.path().join("sub").join("gain.v2.png").exists());

    let out = Output::new(&stem).formats(&[Format::Png]).size(640, 480);
    let files = save(&line_plot(), out).unwrap();
    assert_eq!(files, [dir.path().join("sub").join("gain.v2.png")]);
    assert_png_file(&files[0], 640, 480);

    let err = save(&line_plot(), Output::new(&stem).formats(&[])).unwrap_err();
    assert!(matches!(err, PlotError::NoFormats { .. }), "{err}");
    assert!(err.to_string().contains("gain.v2"), "{err}");
}

#[test]
fn failed_plot_leaves_existing_files_untouched() {
    let dir = tempfile::tempdir().unwrap();
    let stem = dir.path().join("keep");
    std::fs::write(stem.with_extension("png"), b"old png").unwrap();
    std::fs::write(stem.with_extension("svg"), b"old svg").unwrap();
    let mut p = line_plot();
    p.series[0].y.iter_mut().for_each(|y| *y = NAN);
    assert!(lines(&stem, &p).is_err());
    assert_eq!(
        std::fs::read(stem.with_extension("png")).unwrap(),
        b"old png"
    );
    assert_eq!(
        std::fs::read(stem.with_extension("svg")).unwrap(),
        b"old svg"
    );
    // A successful plot replaces them.
    lines(&stem, &line_plot()).unwrap();
    assert_png_file(&stem.with_extension("png"), DEFAULT_SIZE.0, DEFAULT_SIZE.1);
    assert_no_tmp(dir.path());
}

#[test]
fn unwritable_target_is_an_io_error_with_path() {
    let dir = tempfile::tempdir().unwrap();
    let blocker = dir.path().join("file");
    std::fs::write(&blocker, b"x").unwrap();
    let stem = blocker.join("plot"); // parent is a regular file
    let err = lines(&stem, &line_plot()).unwrap_err();
    assert!(matches!(err, PlotError::Io { .. }), "{err}");
    assert!(
        err.to_string().contains(&blocker.display().to_string()),
        "{err}"
    );
}

#[test]
fn svg_escapes_markup_in_text() {
    let p = LinePlot {
        title: "a < b & c".into(),
        ..line_plot()
    };
    let svg = frfsweep::plot::render_svg(&p, DEFAULT_SIZE).unwrap();
    assert_svg_has_texts(&svg, &["a &lt; b &amp; c"]);
}

#[test]
fn line_plot_rating_bands_are_in_the_legend_and_on_the_axis() {
    use frfsweep::plot::YBand;
    let x: Vec<f64> = (0..20).map(|i| i as f64).collect();
    let y: Vec<f64> = x.iter().map(|v| 50.0 + 1.5 * v).collect();
    let p = LinePlot {
        title: "Rated".into(),
        x_label: "Damper scale".into(),
        y_label: "EU [%]".into(),
        series: vec![XySeries::new("EU", x, y)],
        log_x: false,
        log_y: false,
        bands: vec![
            YBand::new("good", 40.0, f64::INFINITY, (44, 160, 44)),
            YBand::new("acceptable", 20.0, 40.0, (255, 160, 0)),
            YBand::new("poor", f64::NEG_INFINITY, 20.0, (230, 25, 25)),
        ],
    };
    let svg = frfsweep::plot::render_svg(&p, DEFAULT_SIZE).unwrap();
    // every band named, and the y axis reaches down to the 20 % edge although the data
    // stays above 50 %
    assert_svg_has_texts(&svg, &["good", "acceptable", "poor", "EU", "20", "40"]);
    let dir = tempfile::tempdir().unwrap();
    let written = lines(Output::new(dir.path().join("rated")), &p).unwrap();
    assert_eq!(written.len(), 2);
    assert_png_file(
        &dir.path().join("rated.png"),
        DEFAULT_SIZE.0,
        DEFAULT_SIZE.1,
    );
}
