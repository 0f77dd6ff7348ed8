//! The two FRF-map methods on the nonlinear default corner agree with each other where the
//! chirp sees the same input as the sine: in the paper chirp's first part (0-3 Hz, one chirp of
//! amplitude A) and where the coherence is high. Measured over 6 amplitudes (1-50 mm) x 30
//! frequencies: median 0.1 %, worst 0.3 % up to 20 mm; at 50 mm (wheel lift-off) up to 7 %.
//! Above 3 Hz the paper's chirp runs two parts at once (input up to 2A), so a nonlinear model
//! answers differently there (2-40 %): not compared.

use crate::common;
use common::ReplaceOnce;

use frfsweep::model::Response;
use frfsweep::run;
use frfsweep::sweep::SweepFile;

#[test]
fn stepped_sine_and_chirp_h1_agree_on_the_nonlinear_model_where_coherence_is_high() {
    let amps = "values = [0.002, 0.01]";
    let sine = frfsweep::sweep::DEFAULT_SWEEP
        .replace_once("log_range = { from = 0.002, to = 0.04, steps = 6 }", amps)
        .replace_once(
            "log_range = { from = 0.5, to = 25.0, steps = 40 }",
            "values = [0.6, 0.9, 1.2, 1.5, 2.0, 2.8]",
        );
    let chirp = std::fs::read_to_string("sweeps/chirp-amplitude-map.toml")
        .unwrap()
        .replace_once("log_range = { from = 0.001, to = 0.05, steps = 8 }", amps);
    let (sf, cf) = (
        SweepFile::parse("sine", &sine).unwrap(),
        SweepFile::parse("chirp", &chirp).unwrap(),
    );
    let (s, c) = (
        run::simulate(&sf, &common::quiet()).unwrap(),
        run::simulate(&cf, &common::quiet()).unwrap(),
    );
    let mut compared = 0;
    for (k, r) in s.responses.iter().enumerate() {
        if *r == Response::SuspensionDeflection {
            continue; // its coherence dips below 0.99 around the body mode (friction)
        }
        for (i, v) in s.variants.iter().enumerate() {
            let p = sf.parameters(i);
            let (amp, f) = (p[0], p[1]);
            let row = cf.axes[0].values.iter().position(|&a| a == amp).unwrap();
            let sp = c.variants[row].spectra.as_ref().unwrap();
            let j = sp.freqs.iter().position(|&g| (g - f).abs() < 1e-9).unwrap();
            if sp.coherence[k][j] < 0.99 {
                continue;
            }
            let e = (sp.h1[k][j].norm() / v.frf[k].norm() - 1.0).abs();
            assert!(
                e < 0.01,
                "{} at {amp} m, {f} Hz: chirp {} vs sine {}",
                r.name(),
                sp.h1[k][j].norm(),
                v.frf[k].norm()
            );
            compared += 1;
        }
    }
    assert!(compared >= 36, "only {compared} cells had coherence > 0.99");
}
