//! Random-phase multisines and the best linear approximation (BLA): exact FRFs at the excited
//! lines of a linear car, and the BLA and its distortion level on the nonlinear paper car
//! against the stepped-sine describing function.

use crate::common;
use common::ReplaceOnce;

use frfsweep::run::{self, bla, validation};
use frfsweep::sweep::SweepFile;
use std::path::Path;

/// Must-show 1: 0.5-25 Hz at 0.05 Hz, 2 measured periods after 1 transient period (60 s): every
/// response within 1e-5 of the analytic FRF at every excited line, through the run's own
/// analytic comparison.
#[test]
fn flat_multisine_matches_the_analytic_frf_within_1e_5_at_every_line() {
    let file = SweepFile::load(Path::new("sweeps/multisine-linear-validation.toml")).unwrap();
    let p = file.plan(0).unwrap();
    assert!((p.duration() - 60.0).abs() < 1e-9, "{} s", p.duration());
    let res = run::simulate(&file, &common::quiet()).unwrap();
    let v = validation::against_analytic(&res.plans, &res, Some([0.5, 25.0])).unwrap();
    assert_eq!(v.method, "multisine lines");
    assert_eq!(v.agreement.len(), 5);
    // every excited line, 10..=500 times 0.05 Hz
    assert_eq!(v.rows.len(), 491);
    for a in &v.agreement {
        eprintln!(
            "{}: worst gain error {:.2e} at {} Hz, phase {:.2e} rad",
            a.response, a.worst_gain_error, a.at_frequency, a.worst_phase_error
        );
        assert!(a.worst_gain_error < 1e-5, "{}", a.response);
        assert!(a.worst_phase_error < 1e-5, "{}", a.response);
    }
    // one realization: a BLA with its noise (two periods) and no distortion estimate
    let b = bla::of_run(&file, &res).unwrap();
    assert_eq!(b.frequency.len(), 491);
    assert_eq!(b.realizations, 1);
    assert!(b.responses[0].distortion[0].iter().all(|d| d.is_nan()));
    let worst_noise = b.responses[0].noise[0]
        .iter()
        .fold(0.0f64, |a, &n| a.max(n));
    assert!(worst_noise < 1e-6, "noise between periods {worst_noise:e}");
}

/// The paper's nonlinear car (`sweeps/paper-nonlinear.toml`) under a multisine of `rms` values
/// (m), 8 realizations, lines 1-10 Hz at 0.5 Hz (a 2 s period), 4 transient and 2 measured
/// periods; `car` replaces its `[vehicle]`..`[tire]` tables when given.
fn nonlinear_multisine(rms: &[f64], car: Option<&str>) -> SweepFile {
    let text = std::fs::read_to_string("sweeps/paper-nonlinear.toml").unwrap();
    let (head, rest) = text.split_at(text.find("[excitation]").unwrap());
    let head = match car {
        Some(c) => format!("name = \"linear-multisine\"\n{c}"),
        None => head.to_string(),
    };
    let outputs = &rest[rest.find("[outputs]").unwrap()..];
    let outputs = outputs
        .replace_once("histogram = { bins = 60, min = -0.12, max = 0.12 }", "")
        .replace_once(
            "formats = [\"npy\", \"csv\", \"png\", \"svg\"]",
            "formats = [\"npy\"]",
        );
    let values: Vec<String> = rms.iter().map(|a| format!("{a}")).collect();
    let text = format!(
        r#"{head}
[excitation]
kind = "multisine"
amplitude = 0.001
band = [1.0, 10.0]
resolution = 0.5
periods = 2
transient_periods = 4
realizations = 8
seed = 7

[integration]
dt = 0.00025
output_rate = 250.0

[[axis]]
parameter = "excitation.amplitude"
values = [{}]

{outputs}"#,
        values.join(", ")
    );
    SweepFile::parse("nonlinear-multisine.toml", &text).unwrap()
}

/// Must-show 3: the distortion level is below 1e-6 on a linear car; on the nonlinear one it is
/// large already at 1 mm RMS (the damper's 40 N friction) and grows from 10 to 50 mm (stops,
/// lift-off). The BLA agrees with the stepped-sine describing function of the same car (a sine
/// of the same RMS) within twice the distortion level the run reports at 5 and 8 Hz, 1 and
/// 10 mm; at 2 Hz (friction-dominated: the multisine's damper velocity is set by its upper
/// lines, the sine's by 2 Hz alone) and at 50 mm they differ by more, which the test prints.
#[test]
fn bla_distortion_grows_with_amplitude_and_matches_the_describing_function() {
    let rms = [0.001, 0.01, 0.05];
    let lin = nonlinear_multisine(&rms[..1], Some(&common::linear_car()));
    assert_eq!(lin.shape(), vec![1, 8]);
    let res = run::simulate(&lin, &common::quiet()).unwrap();
    let b = bla::of_run(&lin, &res).unwrap();
    assert_eq!((b.realizations, b.shape.clone()), (8, vec![1]));
    assert_eq!(b.frequency.len(), 19);
    for (r, x) in res.responses.iter().zip(&b.responses) {
        let worst = x.distortion[0].iter().fold(0.0f64, |a, &d| a.max(d));
        eprintln!("linear car, {}: distortion {worst:.2e}", r.name());
        assert!(worst < 1e-6, "{}: {worst:e}", r.name());
    }

    let file = nonlinear_multisine(&rms, None);
    let res = run::simulate(&file, &common::quiet()).unwrap();
    let b = bla::of_run(&file, &res).unwrap();
    assert_eq!(b.shape, vec![3]);
    // the describing function at three lines, sine amplitude sqrt(2) rms (the same RMS)
    let lines = [2.0, 5.0, 8.0];
    let df = describing_function(&rms, &lines);
    for (k, r) in res.responses.iter().enumerate() {
        let x = &b.responses[k];
        let level: Vec<f64> = (0..3)
            .map(|a| x.distortion[a].iter().sum::<f64>() / x.distortion[a].len() as f64)
            .collect();
        eprintln!("{}: mean distortion over the lines {level:.3?}", r.name());
        // friction (40 N) already distorts at 1 mm; stops and lift-off take over at 50 mm
        assert!(level[0] > 0.01, "{}: {level:?}", r.name());
        assert!(level[2] > level[1], "{}: {level:?}", r.name());
        for (a, &amp) in rms.iter().enumerate() {
            for (i, &f) in lines.iter().enumerate() {
                let j = b
                    .frequency
                    .iter()
                    .position(|&x| (x - f).abs() < 1e-9)
                    .unwrap();
                let g = x.bla[a][j];
                let d = df.variants[a * lines.len() + i].frf[k];
                let diff = (g - d).norm() / g.norm();
                eprintln!(
                    "  rms {amp} m, {f} Hz: |BLA| {:.4e} |DF| {:.4e} rel diff {diff:.3e} distortion {:.3e} bla_std {:.3e}",
                    g.norm(),
                    d.norm(),
                    x.distortion[a][j],
                    x.std[a][j]
                );
                // where the car is near linear in the band's upper half: the BLA is the
                // describing function within twice one realization's distortion level
                if amp <= 0.01 && f >= 5.0 {
                    assert!(
                        diff < 2.0 * x.distortion[a][j],
                        "{} at {amp} m, {f} Hz: BLA and DF differ by {diff}, distortion {}",
                        r.name(),
                        x.distortion[a][j]
                    );
                }
            }
        }
    }
}

/// The stepped-sine describing function of the paper car at the sine amplitudes of the same
/// RMS as `rms` (m; amplitude sqrt(2) rms) and the frequencies `lines` (Hz), 20 settling and
/// 10 fitted cycles: variants in `[amplitude, frequency]` order.
fn describing_function(rms: &[f64], lines: &[f64]) -> run::SweepResults {
    let (head, outputs) = paper_car_and_outputs();
    let amps: Vec<String> = rms.iter().map(|a| format!("{}", a * 2f64.sqrt())).collect();
    let fs: Vec<String> = lines.iter().map(|f| format!("{f}")).collect();
    let df_file = SweepFile::parse(
        "df.toml",
        &format!(
            "{head}\n[excitation]\nkind = \"stepped-sine\"\namplitude = 0.001\nfrequency = 1.0\n\
             settle_cycles = 20\nmeasure_cycles = 10\n\n[integration]\ndt = 0.00025\noutput_rate = 250.0\n\n\
             [[axis]]\nparameter = \"excitation.amplitude\"\nvalues = [{}]\n\n\
             [[axis]]\nparameter = \"excitation.frequency\"\nvalues = [{}]\n\n{outputs}",
            amps.join(", "),
            fs.join(", ")
        ),
    )
    .unwrap();
    run::simulate(&df_file, &common::quiet()).unwrap()
}

/// The paper car's `[vehicle]`..`[tire]` text and its `[outputs]` table with npy only.
fn paper_car_and_outputs() -> (String, String) {
    let text = std::fs::read_to_string("sweeps/paper-nonlinear.toml").unwrap();
    let (head, rest) = text.split_at(text.find("[excitation]").unwrap());
    let outputs = rest[rest.find("[outputs]").unwrap()..]
        .replace_once("histogram = { bins = 60, min = -0.12, max = 0.12 }", "")
        .replace_once(
            "formats = [\"npy\", \"csv\", \"png\", \"svg\"]",
            "formats = [\"npy\"]",
        );
    (head.to_string(), outputs)
}

/// Must-show 3, the fair comparison: the BLA depends on the input's power spectrum (Pintelon
/// and Schoukens, sec. 3.4), so a sine's describing function is matched by a multisine whose
/// power sits where the sine's does: a narrow-band multisine of the same RMS, lines
/// `f ± 0.2 Hz` at 0.1 Hz (five lines, a 10 s period, 1 transient + 2 measured periods,
/// 8 realizations). At 2 Hz, where the flat 1-10 Hz multisine's BLA is 0.51-0.53 off the
/// describing function (its damper velocity is set by its upper lines), the narrow-band BLA is
/// within 0.03-0.12 of it, inside twice the distortion level the run reports at every line
/// (2, 5, 8 Hz), amplitude (1, 10 mm RMS) and response. What is left is the difference between
/// a Gaussian-like input (Rayleigh envelope) and a constant-amplitude sine, which the
/// distortion level measures.
#[test]
fn narrow_band_bla_matches_the_describing_function_within_the_distortion_level() {
    let (head, outputs) = paper_car_and_outputs();
    let rms = [0.001, 0.01];
    let lines = [2.0, 5.0, 8.0];
    let df = describing_function(&rms, &lines);
    let values: Vec<String> = rms.iter().map(|a| format!("{a}")).collect();
    for (i, &f) in lines.iter().enumerate() {
        let text = format!(
            "{head}\n[excitation]\nkind = \"multisine\"\namplitude = 0.001\nband = [{}, {}]\n\
             resolution = 0.1\nperiods = 2\ntransient_periods = 1\nrealizations = 8\nseed = 7\n\n\
             [integration]\ndt = 0.00025\noutput_rate = 250.0\n\n\
             [[axis]]\nparameter = \"excitation.amplitude\"\nvalues = [{}]\n\n{outputs}",
            f - 0.2,
            f + 0.2,
            values.join(", ")
        );
        let file = SweepFile::parse("narrow.toml", &text).unwrap();
        let res = run::simulate(&file, &common::quiet()).unwrap();
        let b = bla::of_run(&file, &res).unwrap();
        assert_eq!(b.frequency.len(), 5);
        let j = b
            .frequency
            .iter()
            .position(|&x| (x - f).abs() < 1e-6)
            .unwrap();
        for (k, r) in res.responses.iter().enumerate() {
            let x = &b.responses[k];
            for (a, &amp) in rms.iter().enumerate() {
                let g = x.bla[a][j];
                let d = df.variants[a * lines.len() + i].frf[k];
                let diff = (g - d).norm() / g.norm();
                eprintln!(
                    "{} rms {amp} m, {f} Hz: narrow-band BLA against DF {diff:.3} (distortion {:.3})",
                    r.name(),
                    x.distortion[a][j]
                );
                assert!(
                    diff < 2.0 * x.distortion[a][j],
                    "{} at {amp} m, {f} Hz: narrow-band BLA and DF differ by {diff}, distortion {}",
                    r.name(),
                    x.distortion[a][j]
                );
            }
        }
    }
}

/// Must-show 2: `design-excitation --target 0.001 --band 0.5,25` on the paper's linear car
/// writes a file whose run meets 0.1 % at every line of the band, in less simulated time than
/// the paper's 580 s chirp.
#[test]
fn designed_excitation_meets_0_1_percent_faster_than_the_paper_chirp() {
    use frfsweep::commands::design_excitation::{self, DesignOptions};
    let out = std::env::temp_dir().join(format!("frfsweep-designed-{}.toml", std::process::id()));
    let d = design_excitation::run(&DesignOptions {
        input: "sweeps/paper-linear-validation.toml".into(),
        target: 0.001,
        band: (0.5, 25.0),
        out: out.clone(),
    })
    .unwrap();
    eprintln!(
        "designed: {} Hz, {} + {} periods, {} s, predicted {:.2e}",
        d.resolution, d.transient_periods, d.periods, d.duration, d.predicted_error
    );
    assert!(d.car_is_linear);
    assert!(d.duration < 580.0, "{} s", d.duration);
    assert!(d.predicted_error < 0.001);
    let file = SweepFile::load(&out).unwrap();
    assert!((file.plan(0).unwrap().duration() - d.duration).abs() < 1e-9);
    let res = run::simulate(&file, &common::quiet()).unwrap();
    let v = validation::against_analytic(&res.plans, &res, Some([0.5, 25.0])).unwrap();
    assert!(v.rows.len() > 10);
    for a in &v.agreement {
        assert!(
            a.worst_gain_error < 0.001 && a.worst_phase_error < 0.001,
            "{}: {} at {} Hz",
            a.response,
            a.worst_gain_error,
            a.at_frequency
        );
    }
    let _ = std::fs::remove_file(&out);
}

/// Must-show 3 over the issue's 1-50 mm: the shipped BLA map (`sweeps/multisine-bla-map.toml`,
/// the paper's nonlinear car, 0.5-20 Hz at 0.25 Hz, 8 realizations) at six RMS amplitudes. The
/// distortion level, the median over the excited lines of σ_s/|G|, grows strictly with the
/// amplitude for every response (measured: sprung acceleration 0.068, 0.075, 0.12, 0.23, 0.40,
/// 1.0 at 1, 2, 5, 10, 20, 50 mm). The friction keeps it above 0.05 even at 1 mm.
#[test]
fn bla_map_distortion_level_grows_with_amplitude_from_1_to_50_mm() {
    let text = std::fs::read_to_string("sweeps/multisine-bla-map.toml")
        .unwrap()
        .replace_once(
            "values = [0.001, 0.003, 0.01, 0.03]",
            "values = [0.001, 0.002, 0.005, 0.01, 0.02, 0.05]",
        );
    let file = SweepFile::parse("multisine-bla-map.toml", &text).unwrap();
    let res = run::simulate(&file, &common::quiet()).unwrap();
    let b = bla::of_run(&file, &res).unwrap();
    assert_eq!((b.realizations, b.shape.clone()), (8, vec![6]));
    for (r, x) in res.responses.iter().zip(&b.responses) {
        let level: Vec<f64> = x
            .distortion
            .iter()
            .map(|d| {
                let mut d = d.clone();
                d.sort_by(f64::total_cmp);
                d[d.len() / 2]
            })
            .collect();
        eprintln!("{}: median distortion at 1-50 mm {level:.4?}", r.name());
        assert!(level[0] > 0.05, "{}: {level:?}", r.name());
        assert!(
            level.windows(2).all(|w| w[1] > w[0]),
            "{}: the distortion level does not grow with amplitude: {level:?}",
            r.name()
        );
    }
}
