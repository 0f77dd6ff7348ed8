//! The designer on a nonlinear car sizes the realizations from a pilot run: the R it prints and
//! writes is `⌈(σ_s / REL)²⌉` of the pilot's worst distortion level, and the pilot is the
//! written design's own first realizations on the file's car.

use crate::common;
use common::ReplaceOnce;

use frfsweep::commands::design_excitation;
use frfsweep::commands::design_pilot::{MAX_REALIZATIONS, PILOT_REALIZATIONS};
use frfsweep::run::{self, bla};
use frfsweep::sweep::SweepFile;
use std::path::Path;

#[test]
fn nonlinear_design_writes_the_realizations_its_pilot_needs() {
    let file = SweepFile::load(Path::new("sweeps/paper-nonlinear.toml")).unwrap();
    let target = 0.05;
    let d = design_excitation::design(&file, target, (1.0, 10.0)).unwrap();
    for n in &d.notes {
        eprintln!("note: {n}");
    }
    assert!(!d.car_is_linear);
    let p = d.pilot.clone().expect("a nonlinear car runs a pilot");
    eprintln!("{p:?}");
    assert_eq!(p.realizations, PILOT_REALIZATIONS);
    assert!(p.wall_seconds > 0.0 && p.simulated_seconds > 0.0);
    // the friction-dominated car: a distortion level of several per cent at its worst line
    assert!(
        p.worst_distortion > 0.01 && p.worst_distortion < 5.0,
        "{p:?}"
    );
    let needed = ((p.worst_distortion / target).powi(2).ceil() as usize).max(2);
    assert_eq!(p.needed, needed);
    assert_eq!(p.written, needed.min(MAX_REALIZATIONS));
    assert_eq!(d.realizations, p.written);
    assert!(d
        .notes
        .iter()
        .any(|n| n.contains("pilot") && n.contains("R = ")));
    // the written file carries R, and its first realizations are the pilot: the same worst
    // distortion level when it is run with the pilot's count
    let written = SweepFile::parse("designed.toml", &d.text).unwrap();
    assert_eq!(written.spec.excitation.realizations, Some(p.written));
    let again = SweepFile::parse(
        "again.toml",
        &d.text.replace_once(
            &format!("realizations = {}", p.written),
            &format!("realizations = {PILOT_REALIZATIONS}"),
        ),
    )
    .unwrap();
    let res = run::simulate(&again, &common::quiet()).unwrap();
    let b = bla::of_run(&again, &res).unwrap();
    let worst = b
        .responses
        .iter()
        .flat_map(|x| x.distortion.iter().flatten())
        .copied()
        .filter(|d| d.is_finite())
        .fold(0.0f64, f64::max);
    assert!(
        (worst - p.worst_distortion).abs() <= 1e-12 * worst,
        "{worst} vs {}",
        p.worst_distortion
    );
    // the prediction: the BLA's standard error with R realizations at the target (unless capped)
    if !p.capped() {
        assert!(p.predicted_bla_error <= target * (1.0 + 1e-12), "{p:?}");
    }
}
