//! The fits and the ablation on references whose answer is known: a linear or bilinear
//! "nonlinear" model must come back with its own coefficients (within one fine-grid step,
//! 10 N s/m), whether the reference is simulated or measured time histories; the static
//! bilinear fit of the default damper table is the hand-computed 2800 / 1440 N s/m; switching
//! friction off changes the sprung-mass resonance most, switching hysteresis off the
//! unsprung-mass resonance (the paper's Fig. 14 finding).

use crate::common;
use common::ReplaceOnce;

use frfsweep::model::Response;
use frfsweep::study::ablate::{self, AblateOptions};
use frfsweep::study::fit_bilinear::{self, Bilinear, FitBilinearOptions};
use frfsweep::study::fit_linear::{self, FitLinearOptions, Grid, Measured};
use frfsweep::study::frf::{Band, BAND_RATIO};
use frfsweep::sweep::spec::SpectralSpec;
use frfsweep::sweep::SweepFile;

/// The paper's chirp at a tenth of its length on the default masses, linear spring, bonded
/// tire, and the damper given as TOML.
fn reference(damper: &str) -> SweepFile {
    let car = common::car(
        damper,
        "stiffness = 200000.0\ndamping = 0.0\nlift_off = false",
    );
    let text = format!(
        r#"
name = "short-reference"
{car}
[excitation]
kind = "paper-chirp"
amplitude = 0.005
time_scale = 0.1
tail = 4.0
[integration]
dt = 0.001
output_rate = 250.0
[spectral]
resolution = 0.1
overlap = 0.75
band = [0.5, 25.0]
[outputs]
formats = []
"#
    );
    SweepFile::parse("short-reference.toml", &text).unwrap()
}

fn tmp() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

#[test]
fn linear_fit_recovers_the_coefficient_of_a_linear_reference_in_every_band() {
    let dir = tmp();
    let r = fit_linear::run(&FitLinearOptions {
        file: reference("kind = \"linear\"\ncoefficient = 1730.0"),
        measured: None,
        coarse: Grid {
            from: 1000.0,
            to: 3000.0,
            step: 200.0,
        },
        fine_step: 10.0,
        band_ratio: BAND_RATIO,
        out: dir.path().to_path_buf(),
        formats: vec![],
    })
    .unwrap();
    // Undamped 2-DOF: det([k - M w², -k], [-k, k + kt - m w²]) = 0, i.e.
    // M m w⁴ - (M (k + kt) + m k) w² + k kt = 0.
    let (mm, m, k, kt): (f64, f64, f64, f64) = (300.0, 40.0, 25000.0, 200000.0);
    let (a, b, c) = (mm * m, -(mm * (k + kt) + m * k), k * kt);
    let disc: f64 = (b * b - 4.0 * a * c).sqrt();
    let tau = std::f64::consts::TAU;
    let body = ((-b - disc) / (2.0 * a)).sqrt() / tau;
    let wheel = ((-b + disc) / (2.0 * a)).sqrt() / tau;
    assert!(
        (r.bands.body_hz - body).abs() < 1e-9,
        "{} vs {body}",
        r.bands.body_hz
    );
    assert!((r.bands.wheel_hop_hz - wheel).abs() < 1e-9);
    assert!(
        (body - 1.3686).abs() < 1e-3 && (wheel - 11.9466).abs() < 1e-3,
        "{body} {wheel}"
    );
    let s2 = std::f64::consts::SQRT_2;
    assert!(
        (r.bands.sprung.0 - body / s2).abs() < 1e-9
            && (r.bands.unsprung.1 - wheel * s2).abs() < 1e-9
    );
    for f in &r.fits {
        assert!(
            (f.coefficient - 1730.0).abs() <= 10.0,
            "{:?}: {} N s/m",
            f.band,
            f.coefficient
        );
        assert!(f.residual < 1e-9, "{:?}: {} dB", f.band, f.residual);
    }
    // The coarse optimum is the nearest coarse point in every band.
    assert!(r.fits.iter().all(|f| f.coarse_best == 1800.0));
    assert!(r.single_coefficient_suffices);
    assert!(r.extended.is_empty());
    let csv = std::fs::read_to_string(dir.path().join("candidates.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + r.candidates.len());
    assert!(dir.path().join("manifest.json").exists());
}

#[test]
fn linear_fit_extends_the_coarse_grid_when_the_optimum_is_on_its_edge() {
    let dir = tmp();
    let r = fit_linear::run(&FitLinearOptions {
        file: reference("kind = \"linear\"\ncoefficient = 3470.0"),
        measured: None,
        coarse: Grid {
            from: 1000.0,
            to: 3000.0,
            step: 200.0,
        },
        fine_step: 10.0,
        band_ratio: BAND_RATIO,
        out: dir.path().to_path_buf(),
        formats: vec![],
    })
    .unwrap();
    assert_eq!(r.extended, vec![3200.0, 3400.0, 3600.0, 3800.0, 4000.0]);
    for f in &r.fits {
        assert!((f.coefficient - 3470.0).abs() <= 10.0, "{}", f.coefficient);
    }
}

#[test]
fn linear_fit_from_measured_histories_of_another_excitation() {
    // "Measurements": the linear car with c = 2130 N s/m on a class C road at 20 m/s, written
    // as CSV; the candidates run under the paper chirp of the model file.
    let dir = tmp();
    let car = common::car(
        "kind = \"linear\"\ncoefficient = 2130.0",
        "stiffness = 200000.0\nlift_off = false",
    );
    let text = &format!(
        r#"
name = "measured"
{car}
[excitation]
kind = "iso8608"
class = "C"
speed = 20.0
duration = 300.0
seed = 11
[integration]
dt = 0.001
output_rate = 250.0
[outputs]
responses = ["sprung_acceleration", "tire_force", "suspension_deflection"]
record = [0]
formats = ["csv"]
"#
    );
    let m = SweepFile::parse("measured.toml", text).unwrap();
    let run_dir = dir.path().join("measured");
    frfsweep::run::run(
        &m,
        &frfsweep::run::RunOptions {
            out: Some(run_dir.clone()),
            quiet: true,
            ..Default::default()
        },
    )
    .unwrap();
    let out = dir.path().join("fit");
    let r = fit_linear::run(&FitLinearOptions {
        file: reference("kind = \"linear\"\ncoefficient = 1500.0"),
        measured: Some(Measured {
            input: run_dir.join("history_0.csv"),
            input_column: "road_displacement".into(),
            output_columns: vec!["sprung_acceleration".into(), "tire_force".into()],
            responses: vec![Response::SprungAcceleration, Response::TireForce],
            fs: 250.0,
            spectral: SpectralSpec {
                preset: None,
                resolution: Some(0.1),
                segment_length: None,
                overlap: Some(0.75),
                nfft: None,
                window: None,
                symmetric: false,
                detrend: None,
                band: None,
            },
        }),
        coarse: Grid {
            from: 1000.0,
            to: 3000.0,
            step: 200.0,
        },
        fine_step: 10.0,
        band_ratio: BAND_RATIO,
        out,
        formats: vec![],
    })
    .unwrap();
    assert_eq!(
        r.responses,
        vec![Response::SprungAcceleration, Response::TireForce]
    );
    for f in &r.fits {
        // The road's Welch estimate scatters by about 0.1 dB over the ten bins of the sprung
        // band (a random input, 0.1 Hz resolution), worth some 40 N s/m there; the unsprung and
        // whole bands pin the coefficient to the fine step.
        let tol = if f.band == Band::Sprung { 50.0 } else { 10.0 };
        assert!(
            (f.coefficient - 2130.0).abs() <= tol,
            "{:?}: {} N s/m (residual {} dB)",
            f.band,
            f.coefficient,
            f.residual
        );
        assert!(f.residual < 0.2, "{:?}: {} dB", f.band, f.residual);
    }
}

fn bilinear_options(file: SweepFile, out: &std::path::Path) -> FitBilinearOptions {
    FitBilinearOptions {
        file,
        measured: None,
        c_low: (1000.0, 4000.0),
        c_high: (500.0, 3000.0),
        knee: 0.2,
        knee_range: None,
        coarse_points: 5,
        fine_step: 10.0,
        knee_step: 0.005,
        objective: Band::Whole,
        band_ratio: BAND_RATIO,
        out: out.to_path_buf(),
        formats: vec![],
    }
}

#[test]
fn bilinear_fit_recovers_c_low_and_c_high_of_a_bilinear_reference() {
    let dir = tmp();
    let s = fit_bilinear::run(&bilinear_options(
        reference("kind = \"bilinear\"\nc_low = 2600.0\nc_high = 1300.0\nknee_velocity = 0.2"),
        dir.path(),
    ))
    .unwrap();
    let b = s.best.damper;
    assert!((b.c_low - 2600.0).abs() <= 10.0, "c_low {}", b.c_low);
    assert!((b.c_high - 1300.0).abs() <= 10.0, "c_high {}", b.c_high);
    assert_eq!(b.knee, 0.2);
    assert!(s.best.residual[2] < 0.05, "{} dB", s.best.residual[2]);
    // The reference is bilinear: its "table" is sampled from the curve, and the static fit
    // gives the curve back.
    let sf = s.static_fit.unwrap();
    assert!((sf.damper.c_low - 2600.0).abs() < 1e-6 && (sf.damper.c_high - 1300.0).abs() < 1e-6);
    assert!(sf.rms_error < 1e-9);
    assert!(s.sweeps >= 3, "{} sweeps", s.sweeps);
}

#[test]
fn static_fit_of_the_default_damper_table_is_2800_over_1440() {
    // Both branches, signed, at the 0.2 m/s knee; by hand:
    //   Σa² = 0.345, Σab = 0.48, Σb² = 1.48, ΣaF = 1657.2, ΣbF = 3475.2 (SI)
    //   c_low = (1657.2·1.48 - 3475.2·0.48) / 0.2802 = 2800, c_high = (0.345·3475.2 - 0.48·1657.2) / 0.2802 = 1440
    let d = frfsweep::model::defaults::damper();
    let pts = fit_bilinear::characteristic_points(&d.curve);
    assert_eq!(pts.len(), 13);
    let f = fit_bilinear::static_fit(&pts, 0.2).unwrap();
    assert!((f.damper.c_low - 2800.0).abs() < 1e-9, "{}", f.damper.c_low);
    assert!(
        (f.damper.c_high - 1440.0).abs() < 1e-9,
        "{}",
        f.damper.c_high
    );
    // Residuals: compression 100 N low at the knee (460 vs 560), rebound 100 N high.
    let want = Bilinear {
        c_low: 2800.0,
        c_high: 1440.0,
        knee: 0.2,
    };
    assert!((want.force(0.2) - 560.0).abs() < 1e-9);
    let free = fit_bilinear::static_fit_free_knee(&pts).unwrap();
    assert!((free.damper.knee - 0.2).abs() < 1e-9);
    assert!(free.rms_error <= f.rms_error + 1e-12);
    assert!(fit_bilinear::static_fit(&[(0.1, 100.0)], 0.2).is_none());
}

#[test]
fn ablation_friction_matters_at_the_body_resonance_hysteresis_at_wheel_hop() {
    let dir = tmp();
    let text = std::fs::read_to_string("sweeps/paper-nonlinear.toml")
        .unwrap()
        .replace_once("time_scale = 1.0", "time_scale = 0.1")
        .replace_once("tail = 20.0", "tail = 4.0")
        .replace_once("resolution = 0.025", "resolution = 0.1")
        .replace_once("overlap = 0.875", "overlap = 0.75");
    let file = SweepFile::parse("short-nonlinear.toml", &text).unwrap();
    let r = ablate::run(&AblateOptions {
        file,
        bilinear: Some(Bilinear {
            c_low: 3000.0,
            c_high: 1350.0,
            knee: 0.2,
        }),
        fit: None,
        band_ratio: BAND_RATIO,
        out: dir.path().to_path_buf(),
        formats: vec![],
    })
    .unwrap();
    assert_eq!(r.rows.len(), 5);
    assert_eq!(r.rows[0].vs_full, [0.0; 3]);
    let no_friction = &r.rows[1];
    let no_hysteresis = &r.rows[2];
    assert!(
        no_friction.vs_full[0] > 2.0 * no_friction.vs_full[1],
        "without friction: {:?}",
        no_friction.vs_full
    );
    assert!(
        no_hysteresis.vs_full[1] > 2.0 * no_hysteresis.vs_full[0],
        "without hysteresis: {:?}",
        no_hysteresis.vs_full
    );
    // Friction drops the low-frequency deflection most (the paper's "lower FRF gains at low
    // frequencies"); its largest effect lies below the wheel-hop band.
    let (db, f, _, _) = no_friction.max_deviation.clone().unwrap();
    assert!(db > 3.0 && f < r.bands.unsprung.0, "{db} dB at {f} Hz");
    let csv = std::fs::read_to_string(dir.path().join("ablation.csv")).unwrap();
    assert_eq!(csv.lines().count(), 6);
}

#[test]
fn bad_inputs_are_errors_that_name_the_flag() {
    let dir = tmp();
    let lin = reference("kind = \"linear\"\ncoefficient = 1500.0");
    let mut o = FitLinearOptions {
        file: lin.clone(),
        measured: None,
        coarse: Grid {
            from: 3000.0,
            to: 1000.0,
            step: 200.0,
        },
        fine_step: 10.0,
        band_ratio: BAND_RATIO,
        out: dir.path().to_path_buf(),
        formats: vec![],
    };
    let e = fit_linear::run(&o).unwrap_err().to_string();
    assert!(e.contains("--coarse"), "{e}");
    o.coarse = Grid {
        from: 1000.0,
        to: 3000.0,
        step: 200.0,
    };
    o.fine_step = 300.0;
    let e = fit_linear::run(&o).unwrap_err().to_string();
    assert!(e.contains("--fine-step"), "{e}");
    let mut b = bilinear_options(lin.clone(), dir.path());
    b.c_high = (2000.0, 1000.0);
    let e = fit_bilinear::run(&b).unwrap_err().to_string();
    assert!(e.contains("--c-high"), "{e}");
    let e = ablate::run(&AblateOptions {
        file: lin,
        bilinear: None,
        fit: None,
        band_ratio: BAND_RATIO,
        out: dir.path().to_path_buf(),
        formats: vec![],
    })
    .unwrap_err()
    .to_string();
    assert!(e.contains("damper.kind"), "{e}");
}
