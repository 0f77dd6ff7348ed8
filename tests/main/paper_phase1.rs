//! The paper's phase 1 (Sec. 7.3): the linear model under the three-part chirp, all five FRFs
//! by Welch H1 against the analytic FRF. The paper reports 99 % agreement and 5 % low at the
//! first resonance; we hold every response within 1 % over 0.5-25 Hz with coherence > 0.99.

use crate::common;
use common::ReplaceOnce;

use frfsweep::model::Response;
use frfsweep::run::{self, validation};
use frfsweep::spectral::cross_spectra;
use frfsweep::sweep::SweepFile;
use std::path::Path;

#[test]
fn paper_chirp_h1_matches_the_analytic_frf_within_1_percent_over_0_5_to_25_hz() {
    let file = SweepFile::load(Path::new("sweeps/paper-linear-validation.toml")).unwrap();
    let res = run::simulate(&file, &common::quiet()).unwrap();
    let v = validation::against_analytic(&res.plans, &res, Some([0.5, 25.0])).unwrap();
    assert_eq!(v.method, "Welch H1");
    assert_eq!(v.agreement.len(), 5);
    // 0.5-25 Hz at 0.025 Hz resolution
    assert!(v.rows.len() > 900, "{} points", v.rows.len());
    for a in &v.agreement {
        assert!(
            a.worst_gain_error < 0.01,
            "{}: gain off by {:.3} % at {} Hz",
            a.response,
            100.0 * a.worst_gain_error,
            a.at_frequency
        );
        assert!(
            a.worst_phase_error < 0.01,
            "{}: phase off by {} rad",
            a.response,
            a.worst_phase_error
        );
        assert!(
            a.min_coherence > 0.99,
            "{}: coherence {}",
            a.response,
            a.min_coherence
        );
    }
}

#[test]
fn streaming_welch_in_the_engine_equals_batch_welch_of_the_recorded_history() {
    let text = std::fs::read_to_string("sweeps/paper-linear-validation.toml")
        .unwrap()
        .replace_once("time_scale = 1.0", "time_scale = 0.1")
        .replace_once("resolution = 0.025", "resolution = 0.1")
        .replace_once(
            "compare_band = [0.5, 25.0]",
            "compare_band = [0.5, 25.0]\nrecord = [0]",
        );
    let file = SweepFile::parse("short.toml", &text).unwrap();
    let res = run::simulate(&file, &common::quiet()).unwrap();
    let v = &res.variants[0];
    let hist = v.history.as_ref().unwrap();
    let spectra = v.spectra.as_ref().unwrap();
    let x: Vec<f64> = hist.iter().map(|s| s.road).collect();
    let ys: Vec<Vec<f64>> = res
        .responses
        .iter()
        .map(|&r| hist.iter().map(|s| s.get(r)).collect())
        .collect();
    let opts = res.plans[0].spectral.as_ref().unwrap().options.clone();
    let batch = cross_spectra(&x, &ys, &opts).unwrap();
    assert_eq!(batch.n_segments, spectra.segments);
    let k = res
        .responses
        .iter()
        .position(|&r| r == Response::TireForce)
        .unwrap();
    let h1 = batch.h1(k).unwrap();
    let mut compared = 0;
    for (j, &f) in spectra.freqs.iter().enumerate() {
        let i = batch.freqs.iter().position(|&g| g == f).unwrap();
        let d = (spectra.h1[k][j] - h1[i]).norm() / h1[i].norm();
        assert!(
            d < 1e-12,
            "{f} Hz: streaming {} vs batch {}",
            spectra.h1[k][j],
            h1[i]
        );
        compared += 1;
    }
    assert!(compared > 200);
}
