//! Axes: grids, jointly sampled Latin hypercubes, and the index <-> parameter mapping.

use crate::common;
use common::ReplaceOnce;

use frfsweep::sweep::SweepFile;
use std::path::Path;

#[test]
fn latin_hypercube_axes_are_drawn_jointly_and_reproducibly() {
    let f = SweepFile::load(Path::new("sweeps/damper-design-lhs.toml")).unwrap();
    assert_eq!(f.len(), 64);
    assert_eq!(f.shape(), vec![64]);
    assert!(!f.is_grid());
    let again = SweepFile::load(Path::new("sweeps/damper-design-lhs.toml")).unwrap();
    for i in [0, 17, 63] {
        assert_eq!(f.parameters(i), again.parameters(i));
    }
    // one sample in each 1/64 stratum of every axis
    for (a, (lo, hi, log)) in
        f.axes
            .iter()
            .zip([(0.5, 1.6, false), (0.0, 150.0, false), (0.001, 0.02, true)])
    {
        let mut strata: Vec<usize> = a
            .values
            .iter()
            .map(|&v| {
                assert!(v >= lo && v <= hi, "{} = {v}", a.parameter);
                let u = if log {
                    (v / lo).ln() / (hi / lo).ln()
                } else {
                    (v - lo) / (hi - lo)
                };
                (u * 64.0) as usize
            })
            .collect();
        strata.sort();
        assert_eq!(strata, (0..64).collect::<Vec<_>>(), "{}", a.parameter);
    }
    // the variant's spec carries its sample
    let spec = f.variant_spec(17).unwrap();
    let p = f.parameters(17);
    assert_eq!(spec.damper.scale, p[0]);
    assert_eq!(spec.damper.friction.unwrap().force, p[1]);
    assert_eq!(spec.damper.hysteresis.unwrap().time_constant, p[2]);
    // samples are not all the same
    assert_ne!(f.parameters(0), f.parameters(1));
}

#[test]
fn a_grid_axis_times_a_sample_set() {
    let text = std::fs::read_to_string("sweeps/damper-design-lhs.toml")
        .unwrap()
        .replace_once(
            "[outputs]",
            "[[axis]]\nparameter = \"excitation.speed\"\nvalues = [10.0, 20.0, 30.0]\n\n[outputs]",
        );
    let f = SweepFile::parse("grid-x-samples", &text).unwrap();
    // grid dimensions first, the joint sample dimension last; axes listed grid first, then
    // the sampled ones
    assert_eq!(f.shape(), vec![3, 64]);
    assert_eq!(f.axes[0].parameter, "excitation.speed");
    assert_eq!(f.parameters(64 + 5)[0], 20.0);
    assert_eq!(f.parameters(64 + 5)[1..], f.parameters(5)[1..]);
}

#[test]
fn sampled_axes_with_different_counts_are_refused() {
    let text = std::fs::read_to_string("sweeps/damper-design-lhs.toml")
        .unwrap()
        .replacen(
            "count = 64, seed = 5, from = 0.0",
            "count = 32, seed = 5, from = 0.0",
            1,
        );
    let e = SweepFile::parse("bad.toml", &text).unwrap_err().to_string();
    assert!(
        e.contains("`axis[1].samples`") && e.contains("drawn jointly"),
        "{e}"
    );
}
