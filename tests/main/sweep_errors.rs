//! Every bad input gets its own clear error naming the field (and line where the file has it).

use crate::common;
use common::ReplaceOnce;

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
    let text = base().replace_once(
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
    let text = base().replace_once(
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
    let text = base().replace_once("sprung_mass = 300.0", "sprung_mass = -300.0");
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
    let e = err_of(&base().replace_once("unsprung_mass = 40.0", "unsprung_mass = 0.0"));
    assert!(
        e.contains("`vehicle.unsprung_mass`") && e.contains("positive (got 0)"),
        "{e}"
    );
}

#[test]
fn zero_spring_rate() {
    let e = err_of(&base().replace_once("rate = 25000.0", "rate = 0.0"));
    assert!(e.contains("`spring.rate`") && e.contains("positive"), "{e}");
}

#[test]
fn negative_tire_stiffness() {
    let e = err_of(&base().replace_once("stiffness = 200000.0", "stiffness = -5.0"));
    assert!(e.contains("`tire.stiffness`"), "{e}");
}

#[test]
fn non_monotonic_spring_table() {
    let text = base().replace_once(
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
    let text = base().replace_once(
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
    let text = base().replace_once(
        "kind = \"linear\"\ncoefficient = 1500.0",
        "kind = \"table\"\ncompression = { velocity = [0.1, 0.5], force = [200.0, 500.0] }\nrebound = { velocity = [0.3, 0.2], force = [300.0, 900.0] }",
    );
    let e = err_of(&text);
    assert!(
        e.contains("`damper.rebound.velocity`") && e.contains("strictly increase"),
        "{e}"
    );
}

#[test]
fn nan_is_rejected() {
    let e = err_of(&base().replace_once("coefficient = 1500.0", "coefficient = nan"));
    assert!(
        e.contains("`damper.coefficient`") && e.contains("finite"),
        "{e}"
    );
}

#[test]
fn infinity_is_rejected() {
    let e = err_of(&base().replace_once("sprung_mass = 300.0", "sprung_mass = inf"));
    assert!(
        e.contains("`vehicle.sprung_mass`") && e.contains("finite"),
        "{e}"
    );
}

#[test]
fn time_step_too_large_for_the_wheel_hop_mode() {
    let text = base().replace_once(
        "dt = 0.00025\noutput_rate = 1000.0",
        "dt = 0.05\noutput_rate = 20.0",
    );
    let text = text.replace_once("frequency = 2.0", "frequency = 0.5");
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
        .replace_once(
            "rate = 25000.0",
            "rate = 25000.0\nhard_limit = { compression = 0.2, stiffness = 1.0e8 }",
        )
        .replace_once(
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
    let e = err_of(&base().replace_once("output_rate = 1000.0", "output_rate = 1500.0"));
    assert!(
        e.contains("`integration.output_rate`") && e.contains("whole number"),
        "{e}"
    );
}

#[test]
fn missing_required_field_for_the_kind() {
    let e = err_of(&base().replace_once("frequency = 2.0", ""));
    assert!(
        e.contains("`excitation.frequency`") && e.contains("required"),
        "{e}"
    );
}

#[test]
fn unknown_kind() {
    let e = err_of(&base().replace_once("kind = \"stepped-sine\"", "kind = \"square\""));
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
        "[[axis]]\nparameter = \"excitation.amplitude\"\nvalues = [-0.02, 0.01]\n",
    );
    let e = err_of(&text);
    assert!(
        e.contains("`excitation.amplitude`") && e.contains("positive (got -0.02)"),
        "{e}"
    );
    assert!(e.contains("variant 0"), "{e}");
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
    let text = base().replace_once(
        "rate = 25000.0",
        "rate = 25000.0\nbump_stop = { gap = 0.2, stiffness = 30000.0 }\nhard_limit = { compression = 0.15 }",
    );
    let e = err_of(&text);
    assert!(
        e.contains("`spring.hard_limit.compression`") && e.contains("beyond the bump-stop gap"),
        "{e}"
    );
}

/// `err_of`, and the message names `bad.toml:LINE` where LINE is the first line holding
/// `needle`.
fn err_at(text: &str, needle: &str) -> String {
    let e = err_of(text);
    let want = format!("bad.toml:{}:", line_of(text, needle));
    assert!(e.contains(&want), "wanted {want} in: {e}");
    e
}

const AXIS_F: &str = "[[axis]]\nparameter = \"excitation.frequency\"\n";

#[test]
fn a_table_written_as_an_array_is_refused() {
    // read by position, this would swap the masses
    let text = base().replace_once(
        "[vehicle]\nsprung_mass = 300.0\nunsprung_mass = 40.0\n",
        "vehicle = [40.0, 300.0]\n",
    );
    let e = err_at(&text, "vehicle = [");
    assert!(
        e.contains("`vehicle`: is an array, but it is a table"),
        "{e}"
    );
    assert!(e.contains("sprung_mass = ..."), "{e}");

    let text = base().replace_once(
        "rate = 25000.0",
        "rate = 25000.0\nbump_stop = [0.1, 30000.0, 0.0]",
    );
    let e = err_at(&text, "bump_stop = [");
    assert!(e.contains("`spring.bump_stop`: is an array"), "{e}");

    let text = linear_sweep(SINE, &format!("{AXIS_F}log_range = [0.5, 20.0, 4]\n"));
    let e = err_at(&text, "log_range = [");
    assert!(e.contains("`axis[0].log_range`: is an array"), "{e}");

    let text = linear_sweep(SINE, "[outputs]\nhistogram = [10, -0.1, 0.1]\n");
    let e = err_at(&text, "histogram = [");
    assert!(e.contains("`outputs.histogram`: is an array"), "{e}");
}

#[test]
fn recorded_variants_must_exist() {
    let text = linear_sweep(
        SINE,
        &format!("{AXIS_F}values = [1.0, 2.0, 3.0]\n\n[outputs]\nrecord = [0, 3]\n"),
    );
    let e = err_at(&text, "record = [");
    assert!(
        e.contains("`outputs.record[1]`")
            && e.contains("variant 3 does not exist")
            && e.contains("3 variants (0 to 2)"),
        "{e}"
    );
    // the last one is fine
    let ok = text.replace_once("record = [0, 3]", "record = [0, 2]");
    SweepFile::parse("ok.toml", &ok).unwrap();
}

#[test]
fn a_reversed_compare_band_is_refused() {
    let text = linear_sweep(SINE, "[outputs]\ncompare_band = [10.0, 1.0]\n");
    let e = err_at(&text, "compare_band");
    assert!(
        e.contains("`outputs.compare_band`") && e.contains("lo < hi") && e.contains("[10, 1]"),
        "{e}"
    );
    let e = err_of(&linear_sweep(
        SINE,
        "[outputs]\ncompare_band = [-1.0, 1.0]\n",
    ));
    assert!(
        e.contains("`outputs.compare_band`") && e.contains("negative"),
        "{e}"
    );
}

#[test]
fn keys_the_kind_does_not_read_are_refused() {
    // chirp keys in a stepped-sine file
    let text = base().replace_once("frequency = 2.0", "frequency = 2.0\nend_frequency = 20.0");
    let e = err_at(&text, "end_frequency");
    assert!(
        e.contains("`excitation.end_frequency`")
            && e.contains("not read by kind = \"stepped-sine\"")
            && e.contains("\"chirp\""),
        "{e}"
    );
    // a sine key in a chirp file
    let chirp = "kind = \"chirp\"\namplitude = 0.01\nstart_frequency = 0.5\nend_frequency = 20.0\nduration = 10.0\nsettle_cycles = 5";
    let text = linear_sweep(chirp, "");
    let e = err_at(&text, "settle_cycles");
    assert!(
        e.contains("`excitation.settle_cycles`") && e.contains("\"chirp\""),
        "{e}"
    );
    // a bilinear key on a linear damper, a table key on a linear spring
    let text = base().replace_once(
        "coefficient = 1500.0",
        "coefficient = 1500.0\nc_low = 3000.0",
    );
    let e = err_at(&text, "c_low");
    assert!(
        e.contains("`damper.c_low`") && e.contains("\"linear\""),
        "{e}"
    );
    let text = base().replace_once("rate = 25000.0", "rate = 25000.0\nforce = [0.0, 100.0]");
    let e = err_at(&text, "force = [0.0, 100.0]");
    assert!(e.contains("`spring.force`"), "{e}");
    // ... and the same key swept on an axis
    let text = linear_sweep(
        SINE,
        "[[axis]]\nparameter = \"excitation.duration\"\nvalues = [1.0, 2.0]\n",
    );
    let e = err_of(&text);
    assert!(
        e.contains("`excitation.duration`") && e.contains("not read"),
        "{e}"
    );
}

#[test]
fn a_negative_bump_stop_gap_is_refused() {
    let text = base().replace_once(
        "rate = 25000.0",
        "rate = 25000.0\nbump_stop = { gap = -0.05, stiffness = 30000.0 }",
    );
    let e = err_at(&text, "bump_stop =");
    assert!(
        e.contains("`spring.bump_stop.gap`") && e.contains("negative (got -0.05)"),
        "{e}"
    );
}

#[test]
fn a_rebound_stop_beyond_the_hard_limit_is_refused() {
    let text = base().replace_once(
        "rate = 25000.0",
        "rate = 25000.0\nhard_limit = { compression = 0.2 }\nrebound_stop = { compression = 0.25, stiffness = 50000.0 }",
    );
    let e = err_at(&text, "rebound_stop =");
    assert!(
        e.contains("`spring.rebound_stop.compression`")
            && e.contains("beyond the hard limit (0.2 m)"),
        "{e}"
    );
    let text = base().replace_once(
        "rate = 25000.0",
        "rate = 25000.0\nbump_stop = { gap = 0.15, stiffness = 30000.0 }\nrebound_stop = { compression = 0.15, stiffness = 50000.0 }",
    );
    let e = err_at(&text, "rebound_stop =");
    assert!(e.contains("bump-stop gap (0.15 m)"), "{e}");
}

#[test]
fn a_name_that_escapes_the_output_root_is_refused() {
    for bad in ["../../x", "a/b", "..", "", "c:\\\\tmp", "/etc"] {
        let text = base().replace_once("name = \"linear-test\"", &format!("name = \"{bad}\""));
        let e = err_at(&text, "name =");
        assert!(e.contains("`name`"), "{bad}: {e}");
    }
    let ok = base().replace_once("name = \"linear-test\"", "name = \"map v2.1 (soft)\"");
    SweepFile::parse("ok.toml", &ok).unwrap();
}

#[test]
fn a_whole_number_key_given_a_fraction_on_an_axis() {
    let text = linear_sweep(
        SINE,
        "[[axis]]\nparameter = \"excitation.harmonics\"\nvalues = [2.0, 2.5, 3.0]\n",
    );
    let e = err_at(&text, "values = [2.0, 2.5");
    assert!(
        e.contains("`axis[0].values`")
            && e.contains("\"excitation.harmonics\" = 2.5 (value 1)")
            && e.contains("expected usize"),
        "{e}"
    );
    // a negative one
    let text = linear_sweep(
        SINE,
        "[[axis]]\nparameter = \"excitation.harmonics\"\nrange = { from = -2.0, to = 4.0, steps = 4 }\n",
    );
    let e = err_at(&text, "range = {");
    assert!(e.contains("`axis[0].range`") && e.contains("= -2"), "{e}");
}

#[test]
fn batch_size_zero_is_refused() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_frfsweep"))
        .args(["run", "--batch-size", "0", "--out"])
        .arg(std::env::temp_dir().join("frfsweep-batch-zero"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        e.contains("--batch-size") && e.contains("at least 1"),
        "{e}"
    );
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_frfsweep"))
        .args(["check", "--batch-size", "0"])
        .output()
        .unwrap();
    assert!(!out.status.success());
}

#[test]
fn descending_or_repeated_axis_values_are_refused() {
    let e = err_at(
        &linear_sweep(SINE, &format!("{AXIS_F}values = [1.0, 3.0, 2.0]\n")),
        "values = [",
    );
    assert!(
        e.contains("`axis[0].values`") && e.contains("value 2 (2) is below value 1 (3)"),
        "{e}"
    );
    let e = err_at(
        &linear_sweep(SINE, &format!("{AXIS_F}values = [1.0, 2.0, 2.0]\n")),
        "values = [",
    );
    assert!(e.contains("repeats"), "{e}");
    let e = err_at(
        &linear_sweep(
            SINE,
            &format!("{AXIS_F}range = {{ from = 5.0, to = 1.0, steps = 3 }}\n"),
        ),
        "range = {",
    );
    assert!(
        e.contains("`axis[0].range`") && e.contains("from (5) must be below to (1)"),
        "{e}"
    );
    let e = err_of(&linear_sweep(
        SINE,
        &format!("{AXIS_F}log_range = {{ from = 2.0, to = 2.0, steps = 3 }}\n"),
    ));
    assert!(
        e.contains("`axis[0].log_range`") && e.contains("repeated"),
        "{e}"
    );
    // one step of a range is one value: fine
    SweepFile::parse(
        "ok.toml",
        &linear_sweep(
            SINE,
            &format!("{AXIS_F}range = {{ from = 2.0, to = 2.0, steps = 1 }}\n"),
        ),
    )
    .unwrap();
}

#[test]
fn a_frequency_at_nyquist_is_refused() {
    // a chirp ending exactly at Nyquist (output 1000 Hz)
    let chirp = "kind = \"chirp\"\namplitude = 0.01\nstart_frequency = 0.5\nend_frequency = 500.0\nduration = 2.0";
    let e = err_of(&linear_sweep(chirp, ""));
    assert!(
        e.contains("`integration.output_rate`") && e.contains("at or above Nyquist (500 Hz)"),
        "{e}"
    );
    let ok = chirp.replace_once("500.0", "499.0");
    SweepFile::parse("ok.toml", &linear_sweep(&ok, "")).unwrap();
    // a sine exactly at Nyquist, one harmonic
    let sine = "kind = \"stepped-sine\"\namplitude = 0.01\nfrequency = 500.0\nharmonics = 1";
    let e = err_of(&linear_sweep(sine, ""));
    assert!(e.contains("Nyquist"), "{e}");
}

#[test]
fn harmonics_above_nyquist_are_refused() {
    // the case: 300 Hz, 5 harmonics, 1000 Hz output
    let sine = "kind = \"stepped-sine\"\namplitude = 0.001\nfrequency = 300.0\nharmonics = 5";
    let text = linear_sweep(sine, "");
    let e = err_at(&text, "harmonics = 5");
    assert!(
        e.contains("`excitation.harmonics`")
            && e.contains("harmonic 5 of 300 Hz (1500 Hz)")
            && e.contains("Nyquist frequency 500 Hz of `integration.output_rate` = 1000 Hz")
            && e.contains("at most 1 harmonics")
            && e.contains("above 3000 Hz"),
        "{e}"
    );
    // the default (5) counts too, and the frequency may come from an axis
    let text = linear_sweep(SINE, &format!("{AXIS_F}values = [10.0, 99.0, 101.0]\n"));
    let e = err_of(&text);
    assert!(
        e.contains("harmonic 5 of 101 Hz (505 Hz)") && e.contains("variant 2"),
        "{e}"
    );
}

#[test]
fn thd_of_a_valid_case_is_right() {
    use frfsweep::observe::harmonic::FirstHarmonic;
    use frfsweep::observe::Observer;
    // A signal with known harmonics, its fifth just below Nyquist: THD = sqrt(0.1² + 0.05²).
    let (f, fs) = (300.0, 3100.0);
    let mut h = FirstHarmonic::new(f, 5);
    for i in 0..3100 {
        let t = 1.0 + i as f64 / fs;
        let th = std::f64::consts::TAU * f * t;
        let mut s = frfsweep::model::ResponseSample {
            t,
            road: th.sin(),
            ..Default::default()
        };
        s.values[0] = th.sin() + 0.1 * (3.0 * th + 0.3).sin() + 0.05 * (5.0 * th).cos();
        h.observe(&s);
    }
    let fits = h.solve().unwrap();
    let want = (0.1f64 * 0.1 + 0.05 * 0.05).sqrt();
    assert!(
        (fits[1].thd() - want).abs() < 1e-9,
        "{} vs {want}",
        fits[1].thd()
    );
    assert!(fits[0].thd() < 1e-9);

    // The 300 Hz sine through the linear car at an output rate the check accepts:
    // analytic THD 0, and the first harmonic is the analytic FRF.
    // (The body's free transient, at 1.4 Hz, decays over the settling time; the responses are
    // those the 300 Hz input dominates.)
    let sine = "kind = \"stepped-sine\"\namplitude = 0.001\nfrequency = 300.0\nharmonics = 5\nsettle_time = 6.0";
    let text = linear_sweep(
        sine,
        "[outputs]\nresponses = [\"unsprung_displacement\", \"suspension_deflection\", \"tire_force\"]\n",
    )
        .replace_once("dt = 0.00025", "dt = 0.000125")
        .replace_once("output_rate = 1000.0", "output_rate = 4000.0");
    let file = SweepFile::parse("thd.toml", &text).unwrap();
    let res = frfsweep::run::simulate(&file, &Default::default()).unwrap();
    let v = &res.variants[0];
    for (k, thd) in v.thd.iter().enumerate() {
        assert!(*thd < 1e-6, "{}: THD {thd}", res.responses[k].name());
    }
    let val = frfsweep::run::validation::against_analytic(&res.plans, &res, None).unwrap();
    for a in &val.agreement {
        assert!(a.worst_gain_error < 1e-4, "{a:?}");
    }
}

#[test]
fn a_run_where_every_variant_diverged_says_so() {
    // A bump stop beyond the range the time-step check linearises (0.3 m about static), far
    // too stiff for dt: a large input drives the car into it and RK4 blows up in every variant.
    let sine = "kind = \"stepped-sine\"\namplitude = 0.5\nfrequency = 1.3\nsettle_cycles = 10\nmeasure_cycles = 2";
    let text = linear_sweep(
        sine,
        "[[axis]]\nparameter = \"excitation.amplitude\"\nvalues = [0.4, 0.5]\n",
    )
    .replace_once(
        "rate = 25000.0",
        "rate = 25000.0\nbump_stop = { gap = 0.45, stiffness = 1.0e14 }",
    );
    let file = SweepFile::parse("diverge.toml", &text).unwrap();
    let out = std::env::temp_dir().join(format!("frfsweep-diverge-{}", std::process::id()));
    let opts = frfsweep::run::RunOptions {
        out: Some(out.clone()),
        quiet: true,
        ..Default::default()
    };
    let e = frfsweep::run::run(&file, &opts).unwrap_err().to_string();
    std::fs::remove_dir_all(&out).ok();
    assert!(
        e.contains(&format!("diverge.toml:{}:", line_of(&text, "dt = ")))
            && e.contains("`integration.dt`: all 2 variants diverged")
            && e.contains("lower integration.dt"),
        "{e}"
    );
    assert!(!e.contains("no finite data"), "{e}");
}

#[test]
fn sequential_is_a_paper_chirp_key() {
    // accepted on the paper chirp, where it runs the parts one after another
    let chirp = "kind = \"paper-chirp\"\namplitude = 0.01\ntime_scale = 0.01\nsequential = true";
    let text = linear_sweep(chirp, "");
    let f = SweepFile::parse("ok.toml", &text).unwrap();
    let job = f.plan(0).unwrap().job(false).unwrap();
    match &job.excitation {
        frfsweep::excitation::Excitation::Chirp(c) => {
            let s = &c.segments;
            assert_eq!(s.len(), 3);
            assert!(s[0].end_time <= s[1].start_time && s[1].end_time <= s[2].start_time);
            assert!((s[2].end_time - 5.8).abs() < 1e-12, "{}", s[2].end_time);
        }
        other => panic!("not a chirp: {other:?}"),
    }
    // refused on a stepped sine, naming the key and its line
    let text = base().replace_once("frequency = 2.0", "frequency = 2.0\nsequential = true");
    let e = err_at(&text, "sequential");
    assert!(
        e.contains("`excitation.sequential`") && e.contains("\"paper-chirp\""),
        "{e}"
    );
}
