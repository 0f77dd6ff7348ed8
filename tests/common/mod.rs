//! Shared helpers of the integration tests.
#![allow(dead_code)]

/// A small, fully linear sweep file (linear spring and damper, bonded tire without damping):
/// the model of the paper's eq. (6). `extra` is appended (axes, outputs).
pub fn linear_sweep(excitation: &str, extra: &str) -> String {
    format!(
        r#"name = "linear-test"

[vehicle]
sprung_mass = 300.0
unsprung_mass = 40.0

[spring]
kind = "linear"
rate = 25000.0

[damper]
kind = "linear"
coefficient = 1500.0

[tire]
stiffness = 200000.0
damping = 0.0
lift_off = false

[excitation]
{excitation}

[integration]
dt = 0.00025
output_rate = 1000.0

{extra}
"#
    )
}

/// Relative difference `|a - b| / |b|`.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}
