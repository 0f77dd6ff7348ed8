//! One realistic example of every plot kind, written as PNG + SVG.
//!
//! Files go to a temporary directory, or to `$FRFSWEEP_PLOT_EXAMPLES` when
//! set (for looking at them: `FRFSWEEP_PLOT_EXAMPLES=/tmp/plot-examples
//! cargo test --release --test main plot_examples::`).

use crate::plot_support;

use std::path::PathBuf;

use frfsweep::plot::{
    bode, heatmap, lines, scatter, BodePlot, HeatMap, LinePlot, LineStyle, ScatterPlot, Series,
    XySeries, DEFAULT_SIZE,
};
use plot_support::{assert_png_file, assert_svg_has_texts, logspace, transmissibility, Lcg};

fn out_dir() -> (Option<tempfile::TempDir>, PathBuf) {
    match std::env::var_os("FRFSWEEP_PLOT_EXAMPLES") {
        Some(d) => {
            let d = PathBuf::from(d);
            std::fs::create_dir_all(&d).unwrap();
            (None, d)
        }
        None => {
            let t = tempfile::tempdir().unwrap();
            let p = t.path().to_path_buf();
            (Some(t), p)
        }
    }
}

fn check(files: &[PathBuf], texts: &[&str]) {
    assert_eq!(files.len(), 2);
    assert!(files[0].extension().unwrap() == "png");
    assert_png_file(&files[0], DEFAULT_SIZE.0, DEFAULT_SIZE.1);
    let svg = std::fs::read_to_string(&files[1]).unwrap();
    assert_svg_has_texts(&svg, texts);
}

#[test]
fn example_bode_estimated_vs_analytic() {
    let (_keep, dir) = out_dir();
    let f = logspace(0.3, 30.0, 400);
    let (g, p): (Vec<f64>, Vec<f64>) = f.iter().map(|&f| transmissibility(f, 1500.0)).unzip();
    let fe = logspace(0.3, 30.0, 60);
    let mut rng = Lcg(7);
    let (mut ge, mut pe) = (Vec::new(), Vec::new());
    for &f in &fe {
        let (g, p) = transmissibility(f, 1500.0);
        ge.push(g * (1.0 + 0.06 * (rng.next() - 0.5)));
        pe.push(p + 0.05 * (rng.next() - 0.5));
    }
    ge[10] = f64::NAN; // a dropped estimate must just be skipped
    let plot = BodePlot {
        title: "Body transmissibility: estimated vs analytic".into(),
        x_label: "Frequency [Hz]".into(),
        gain_label: "|z_s / z_r| [-]".into(),
        series: vec![
            Series::new("analytic", f, g)
                .phase(p)
                .style(LineStyle::Dashed),
            Series::new("estimated (H1)", fe, ge)
                .phase(pe)
                .style(LineStyle::Markers),
        ],
        log_gain: true,
    };
    let files = bode(dir.join("bode"), &plot).unwrap();
    check(
        &files,
        &[
            &plot.title,
            "Frequency [Hz]",
            "|z_s / z_r| [-]",
            "Phase [deg]",
            "1 Hz",
            "10 Hz",
        ],
    );
}

#[test]
fn example_bode_amplitude_overlay() {
    let (_keep, dir) = out_dir();
    let f = logspace(0.5, 20.0, 300);
    let series = [1.0, 3.0, 10.0, 30.0]
        .iter()
        .map(|&a: &f64| {
            let cs = 3000.0 / (1.0 + a / 5.0).sqrt();
            let g = f.iter().map(|&f| transmissibility(f, cs).0).collect();
            Series::new(format!("{a} mm"), f.clone(), g)
        })
        .collect();
    let plot = BodePlot {
        title: "FRF by road amplitude".into(),
        gain_label: "|z_s / z_r| [-]".into(),
        series,
        ..BodePlot::default()
    };
    let files = bode(dir.join("bode_overlay"), &plot).unwrap();
    check(
        &files,
        &[
            &plot.title,
            "Frequency [Hz]",
            "|z_s / z_r| [-]",
            "1 Hz",
            "10 Hz",
        ],
    );
}

#[test]
fn example_heatmap_gain_over_amplitude_and_frequency() {
    let (_keep, dir) = out_dir();
    let x = logspace(0.3, 30.0, 120);
    let y = logspace(1.0, 50.0, 30);
    let mut z = Vec::with_capacity(x.len() * y.len());
    for &a in &y {
        let cs = 3000.0 / (1.0 + a / 5.0).sqrt();
        z.extend(x.iter().map(|&f| transmissibility(f, cs).0));
    }
    let map = HeatMap {
        title: "Body gain over road amplitude and frequency".into(),
        x,
        y,
        z,
        x_label: "Frequency [Hz]".into(),
        y_label: "Road amplitude [mm]".into(),
        z_label: "|z_s / z_r| [-]".into(),
        log_x: true,
        log_y: true,
        log_z: true,
        outlines: vec![],
    };
    let files = heatmap(dir.join("heatmap"), &map).unwrap();
    check(
        &files,
        &[
            &map.title,
            "Frequency [Hz]",
            "Road amplitude [mm]",
            "|z_s / z_r| [-]",
        ],
    );
}

#[test]
fn example_lines_deflection_pdf() {
    let (_keep, dir) = out_dir();
    let x: Vec<f64> = (0..=400).map(|i| -60.0 + 0.3 * i as f64).collect();
    let pdf = |s: f64, m: f64| -> Vec<f64> {
        x.iter()
            .map(|&d| {
                (-(d - m).powi(2) / (2.0 * s * s)).exp() / (s * (2.0 * std::f64::consts::PI).sqrt())
            })
            .collect()
    };
    let plot = LinePlot {
        title: "Suspension deflection PDF".into(),
        x_label: "Deflection [mm]".into(),
        y_label: "Probability density [1/mm]".into(),
        series: vec![
            XySeries::new("soft (c = 1.0 kNs/m)", x.clone(), pdf(14.0, 0.0)),
            XySeries::new("medium (c = 2.0 kNs/m)", x.clone(), pdf(10.0, 1.0)),
            XySeries::new("Gaussian fit", x.clone(), pdf(7.0, 0.0)).style(LineStyle::Dashed),
        ],
        log_x: false,
        log_y: false,
        bands: vec![],
    };
    let files = lines(dir.join("lines"), &plot).unwrap();
    check(
        &files,
        &[&plot.title, "Deflection [mm]", "Probability density [1/mm]"],
    );
}

#[test]
fn example_scatter_pareto_front() {
    let (_keep, dir) = out_dir();
    let mut rng = Lcg(42);
    let (mut x, mut y) = (Vec::new(), Vec::new());
    for _ in 0..400 {
        let c = rng.next();
        let k = rng.next();
        // Comfort (RMS body acceleration) vs road holding (RMS tyre load).
        x.push(0.6 + 0.8 * c + 0.5 * k * k + 0.15 * rng.next());
        y.push(250.0 + 300.0 / (0.3 + c) * (0.6 + 0.4 * k) + 40.0 * rng.next());
    }
    let highlight: Vec<usize> = (0..x.len())
        .filter(|&i| {
            !(0..x.len()).any(|j| x[j] <= x[i] && y[j] <= y[i] && (x[j] < x[i] || y[j] < y[i]))
        })
        .collect();
    let plot = ScatterPlot {
        title: "Comfort vs road holding, 400 variants".into(),
        x_label: "RMS body acceleration [m/s²]".into(),
        y_label: "RMS dynamic tyre load [N]".into(),
        x,
        y,
        label: "variant".into(),
        highlight,
        highlight_label: "Pareto front".into(),
        connect_highlight: true,
        log_x: false,
        log_y: false,
    };
    let files = scatter(dir.join("scatter"), &plot).unwrap();
    check(
        &files,
        &[
            &plot.title,
            "RMS body acceleration [m/s²]",
            "RMS dynamic tyre load [N]",
        ],
    );
}
