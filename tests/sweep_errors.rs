//! Every bad input gets its own clear error naming the field (and line where the file has it).

mod common;

use common::linear_sweep;
use frfsweep::sweep::SweepFile;

const SINE: &str = "kind = \"stepped-sine\"\namplitude = 0.01\nfrequency = 2.0";

fn err_of(text: &str) -> String {
    match SweepFile::parse("bad.toml", text) {
        Ok(_) => panic!("accepted a bad file:\n{text}"),
        Err(e) => e.to_string(),
    }
}

fn line_of(text: &str, needle: &str) -> usize {
    text.lines()
        .position(|l| l.contains(needle))
        .expect("needle in text")
        + 1
}

fn base() -> String {
    linear_sweep(SINE, "")
}

#[test]
fn the_base_file_is_accepted() {
    let f = SweepFile::parse("ok.toml", &base()).unwrap();
    assert_eq!(f.len(), 1);
}

#[test]
fn unknown_key_names_key_and_line() {
    let text = base().replace(
        "unsprung_mass = 40.0",
        "unsprung_mass = 40.0\nunsprung_mas = 41.0",
    );
    let e = err_of(&text);
    assert!(e.contains("unsprung_mas"), "{e}");
    assert!(
        e.contains(&format!("line {}", line_of(&text, "unsprung_mas ="))),
        "{e}"
    );
}

#[test]
fn unknown_key_in_a_nested_table() {
    let text = base().replace(
        "coefficient = 1500.0",
        "coefficient = 1500.0\nfriction = { force = 40.0, smoothing = 0.01 }",
    );
    let e = err_of(&text);
    assert!(e.contains("smoothing"), "{e}");
    assert!(
        e.contains(&format!("line {}", line_of(&text, "smoothing"))),
        "{e}"
    );
}

#[test]
fn negative_sprung_mass() {
    let text = base().replace("sprung_mass = 300.0", "sprung_mass = -300.0");
    let e = err_of(&text);
    assert!(
        e.contains("`vehicle.sprung_mass`") && e.contains("positive") && e.contains("-300"),
        "{e}"
    );
    assert!(
        e.contains(&format!(
            "bad.toml:{}",
            line_of(&text, "sprung_mass = -300")
        )),
        "{e}"
    );
}

#[test]
fn zero_unsprung_mass() {
    let e = err_of(&base().replace("unsprung_mass = 40.0", "unsprung_mass = 0.0"));
    assert!(
        e.contains("`vehicle.unsprung_mass`") && e.contains("positive (got 0)"),
        "{e}"
    );
}

#[test]
fn zero_spring_rate() {
    let e = err_of(&base().replace("rate = 25000.0", "rate = 0.0"));
    assert!(e.contains("`spring.rate`") && e.contains("positive"), "{e}");
}

#[test]
fn negative_tire_stiffness() {
    let e = err_of(&base().replace("stiffness = 200000.0", "stiffness = -5.0"));
    assert!(e.contains("`tire.stiffness`"), "{e}");
}

#[test]
fn non_monotonic_spring_table() {
    let text = base().replace(
        "kind = \"linear\"\nrate = 25000.0",
        "kind = \"table\"\ncompression = [0.0, 0.1, 0.2]\nforce = [0.0, 3000.0, 2500.0]",
    );
    let e = err_of(&text);
    assert!(
        e.contains("`spring.force`") && e.contains("not monotonic"),
        "{e}"
    );
    assert!(
        e.contains(&format!(":{}", line_of(&text, "force = [0.0, 3000.0"))),
        "{e}"
    );
}

#[test]
fn non_monotonic_damper_table() {
    let text = base().replace(
        "kind = \"linear\"\ncoefficient = 1500.0",
        "kind = \"table\"\ncompression = { velocity = [0.1, 0.2, 0.3], force = [200.0, 500.0, 400.0] }\nrebound = { velocity = [0.1, 0.5], force = [300.0, 900.0] }",
    );
    let e = err_of(&text);
    assert!(
        e.contains("`damper.compression.force`") && e.contains("not monotonic"),
        "{e}"
    );
}

#[test]
fn unsorted_damper_velocities() {
    let text = base().replace(
        "kind = \"linear\"\ncoefficient = 1500.0",
        "kind = \"table\"\ncompression = { velocity = [0.1, 0.5], force = [200.0, 500.0] }\nrebound = { velocity = [0.3, 0.2], force = [300.0, 900.0] }",
    );
    let e = err_of(&text);
    assert!(
        e.contains("`damper.rebound.force`") && e.contains("strictly increase"),
        "{e}"
    );
}

#[test]
fn nan_is_rejected() {
    let e = err_of(&base().replace("coefficient = 1500.0", "coefficient = nan"));
    assert!(
        e.contains("`damper.coefficient`") && e.contains("finite"),
        "{e}"
    );
}

#[test]
fn infinity_is_rejected() {
    let e = err_of(&base().replace("sprung_mass = 300.0", "sprung_mass = inf"));
    assert!(
        e.contains("`vehicle.sprung_mass`") && e.contains("finite"),
        "{e}"
    );
}

#[test]
fn time_step_too_large_for_the_wheel_hop_mode() {
    let text = base().replace(
        "dt = 0.00025\noutput_rate = 1000.0",
        "dt = 0.05\noutput_rate = 20.0",
    );
    let text = text.replace("frequency = 2.0", "frequency = 0.5");
    let e = err_of(&text);
    assert!(e.contains("`integration.dt` = 0.05 s is unstable"), "{e}");
    // wheel hop of the linear car: |λ| ≈ 75 rad/s, so the limit is about 2.6 / 75 s
    assert!(e.contains("dt < 3.4") || e.contains("dt < 3.5"), "{e}");
    assert!(
        e.contains(&format!(":{}", line_of(&text, "dt = 0.05"))),
        "{e}"
    );
}

#[test]
fn time_step_too_large_once_the_hard_limit_is_included() {
    // 2 ms is fine for the tire and spring but not for a 1e8 N/m hard limit
    let text = base()
        .replace(
            "rate = 25000.0",
            "rate = 25000.0\nhard_limit = { compression = 0.2, stiffness = 1.0e8 }",
        )
        .replace(
            "dt = 0.00025\noutput_rate = 1000.0",
            "dt = 0.002\noutput_rate = 500.0",
        );
    let e = err_of(&text);
    assert!(
        e.contains("unstable") && e.contains("spring 1.000e8 N/m"),
        "{e}"
    );
}

#[test]
fn output_rate_must_divide_the_integration_rate() {
    let e = err_of(&base().replace("output_rate = 1000.0", "output_rate = 1500.0"));
    assert!(
        e.contains("`integration.output_rate`") && e.contains("whole number"),
        "{e}"
    );
}

#[test]
fn missing_required_field_for_the_kind() {
    let e = err_of(&base().replace("frequency = 2.0", ""));
    assert!(
        e.contains("`excitation.frequency`") && e.contains("required"),
        "{e}"
    );
}

#[test]
fn unknown_kind() {
    let e = err_of(&base().replace("kind = \"stepped-sine\"", "kind = \"square\""));
    assert!(e.contains("square") && e.contains("line"), "{e}");
}

#[test]
fn empty_axis_range() {
    let text = linear_sweep(SINE, "[[axis]]\nparameter = \"excitation.frequency\"\nrange = { from = 1.0, to = 2.0, steps = 0 }\n");
    let e = err_of(&text);
    assert!(
        e.contains("`axis[0].range.steps`") && e.contains("empty"),
        "{e}"
    );
}

#[test]
fn unknown_axis_parameter() {
    let text = linear_sweep(
        SINE,
        "[[axis]]\nparameter = \"damper.c_lo\"\nvalues = [1000.0]\n",
    );
    let e = err_of(&text);
    assert!(
        e.contains("`axis[0].parameter`") && e.contains("unknown parameter \"damper.c_lo\""),
        "{e}"
    );
    assert!(
        e.contains(&format!(":{}", line_of(&text, "damper.c_lo"))),
        "{e}"
    );
}

#[test]
fn negative_amplitude_from_an_axis() {
    let text = linear_sweep(
        SINE,
        "[[axis]]\nparameter = \"excitation.amplitude\"\nvalues = [0.01, -0.02]\n",
    );
    let e = err_of(&text);
    assert!(
        e.contains("`excitation.amplitude`") && e.contains("positive (got -0.02)"),
        "{e}"
    );
    assert!(e.contains("variant 1"), "{e}");
}

#[test]
fn log_range_needs_positive_ends() {
    let text = linear_sweep(SINE, "[[axis]]\nparameter = \"excitation.amplitude\"\nlog_range = { from = 0.0, to = 0.05, steps = 4 }\n");
    let e = err_of(&text);
    assert!(
        e.contains("`axis[0].log_range`") && e.contains("positive ends"),
        "{e}"
    );
}

#[test]
fn unknown_response() {
    let e = err_of(&linear_sweep(
        SINE,
        "[outputs]\nresponses = [\"body_roll\"]\n",
    ));
    assert!(
        e.contains("`outputs.responses[0]`") && e.contains("body_roll"),
        "{e}"
    );
}

#[test]
fn hard_limit_inside_the_bump_stop_gap() {
    let text = base().replace(
        "rate = 25000.0",
        "rate = 25000.0\nbump_stop = { gap = 0.2, stiffness = 30000.0 }\nhard_limit = { compression = 0.15 }",
    );
    let e = err_of(&text);
    assert!(
        e.contains("`spring.hard_limit.compression`") && e.contains("beyond the bump-stop gap"),
        "{e}"
    );
}
