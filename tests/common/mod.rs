//! Shared helpers of the integration tests.

/// The `[vehicle]` to `[tire]` tables of the test car (M 300 kg, m 40 kg, linear spring
/// 25 kN/m) with the damper table `damper` and the tire table `tire`.
pub fn car(damper: &str, tire: &str) -> String {
    format!(
        r#"[vehicle]
sprung_mass = 300.0
unsprung_mass = 40.0

[spring]
kind = "linear"
rate = 25000.0

[damper]
{damper}

[tire]
{tire}
"#
    )
}

/// The fully linear car: linear damper 1500 N s/m, bonded tire 200 kN/m without damping (the
/// model of the paper's eq. (6)).
pub fn linear_car() -> String {
    car(
        "kind = \"linear\"\ncoefficient = 1500.0",
        "stiffness = 200000.0\ndamping = 0.0\nlift_off = false",
    )
}

/// A small, fully linear sweep file ([`linear_car`]). `extra` is appended (axes, outputs).
pub fn linear_sweep(excitation: &str, extra: &str) -> String {
    format!(
        r#"name = "linear-test"

{}
[excitation]
{excitation}

[integration]
dt = 0.00025
output_rate = 1000.0

{extra}
"#,
        linear_car()
    )
}

/// The quarter car of `sweeps/bench-bilinear-map.toml` (bilinear damper 2800 / 1440 N s/m
/// below / above its 0.2 m/s knee) with the tire table `tire`.
pub fn bilinear_car(tire: &str) -> String {
    car(BILINEAR_DAMPER, tire)
}

/// The damper table of [`bilinear_car`], for tests that swap it for another.
pub const BILINEAR_DAMPER: &str =
    "kind = \"bilinear\"\nc_low = 2800.0\nc_high = 1440.0\nknee_velocity = 0.2";

/// Run options without progress output.
pub fn quiet() -> frfsweep::run::RunOptions {
    frfsweep::run::RunOptions {
        quiet: true,
        ..Default::default()
    }
}

/// Relative difference `|a - b| / |b|`.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// `sweeps/paper-linear-validation.toml` cut short for tests (a twentieth of the chirp, 2 s
/// tail, 0.2 Hz resolution, 1 ms step), written to `dir/short.toml`.
pub fn short_linear(dir: &std::path::Path) -> std::path::PathBuf {
    let text = std::fs::read_to_string("sweeps/paper-linear-validation.toml")
        .unwrap()
        .replace_once("time_scale = 1.0", "time_scale = 0.05")
        .replace_once("tail = 20.0", "tail = 2.0")
        .replace_once("resolution = 0.025", "resolution = 0.2")
        .replace_once("dt = 0.00025", "dt = 0.001");
    let p = dir.join("short.toml");
    std::fs::write(&p, text).unwrap();
    p
}

/// Edits of sweep-file text that must apply: a test whose edit silently misses tests nothing.
pub trait ReplaceOnce {
    /// `self` with the one occurrence of `from` replaced by `to`; panics, naming `from`, when
    /// it occurs zero times or more than once.
    fn replace_once(&self, from: &str, to: &str) -> String;
    /// `self` with every occurrence of `from` replaced by `to`; panics unless there are
    /// exactly `n`.
    fn replace_each(&self, from: &str, to: &str, n: usize) -> String;
}

impl ReplaceOnce for str {
    #[track_caller]
    fn replace_once(&self, from: &str, to: &str) -> String {
        let n = self.matches(from).count();
        assert!(
            n == 1,
            "replace_once: {from:?} occurs {n} times in the text (expected once)"
        );
        self.replacen(from, to, 1)
    }

    #[track_caller]
    fn replace_each(&self, from: &str, to: &str, n: usize) -> String {
        let found = self.matches(from).count();
        assert!(
            found == n,
            "replace_each: {from:?} occurs {found} times in the text (expected {n})"
        );
        self.replace(from, to)
    }
}
