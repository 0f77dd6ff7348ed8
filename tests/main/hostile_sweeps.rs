//! A corpus of hostile sweep files, generated from `sweeps/*.toml` (the embedded default is
//! `sweeps/default.toml`): wrong types, arrays for tables, NaN, unknown and duplicate keys,
//! missing sections, keys the kind ignores, reversed ranges, out-of-range indices, path escapes,
//! overflowing grids, step counts beyond any machine, Nyquist violations. Each goes through the
//! library's check path (parse, every plan or the grid's corners, the size and time limits); a
//! sample also through the `frfsweep check` binary. Every file must be refused, without a panic
//! and quickly, by an error that names the field and, where the file has the field, its line.

use crate::common;
use common::ReplaceOnce;

use frfsweep::sweep::budget::{self, Limits};
use frfsweep::sweep::SweepFile;
use std::time::{Duration, Instant};

/// What the check path refuses on a 64 GiB machine.
fn limits() -> Limits {
    Limits {
        memory: Some(64 << 30),
        total_steps: budget::MAX_TOTAL_STEPS,
        allow_large: false,
    }
}

/// The library's check path: parse, estimate (building and checking plans), the soft limits.
fn check(name: &str, text: &str) -> Result<(), String> {
    let f = SweepFile::parse(name, text).map_err(|e| e.to_string())?;
    let est = budget::estimate(&f, 4096, 2).map_err(|e| e.to_string())?;
    est.refuse(&f, &limits()).map_err(|e| e.to_string())
}

/// One hostile file.
struct Case {
    /// What was done, for messages.
    what: String,
    /// The base file it came from.
    base: String,
    /// Its text.
    text: String,
    /// 1-based lines the error may point at (empty: any line, or none, is fine).
    lines: Vec<usize>,
    /// Text the message must contain (the field, or the key for a parser error).
    field: String,
}

fn bases() -> Vec<(String, String)> {
    let mut out: Vec<(String, String)> = std::fs::read_dir("sweeps")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read_to_string(&p).unwrap(),
            )
        })
        .collect();
    out.sort();
    assert!(out.len() >= 10, "sweeps/ holds {} files", out.len());
    out
}

/// Line `i` (0-based) replaced by `new` (which may hold several lines).
fn with_line(text: &str, i: usize, new: &str) -> String {
    let mut lines: Vec<&str> = text.lines().collect();
    lines[i] = new;
    lines.join("\n") + "\n"
}

/// The lines (1-based) of the section holding 0-based line `i`: its header to the next one.
fn block(lines: &[&str], i: usize) -> Vec<usize> {
    let is_header = |l: &str| l.trim_start().starts_with('[');
    let start = (0..=i).rev().find(|&j| is_header(lines[j])).unwrap_or(0);
    let end = (i + 1..lines.len())
        .find(|&j| is_header(lines[j]))
        .unwrap_or(lines.len());
    (start + 1..=end).collect()
}

/// The value of a `key = value  # comment` line, without the comment.
fn split_key(line: &str) -> Option<(&str, &str)> {
    let (k, v) = line.split_once(" = ")?;
    if !k.chars().all(|c| c.is_ascii_lowercase() || c == '_') || k.is_empty() {
        return None;
    }
    let v = match v.find(" #") {
        Some(i) => &v[..i],
        None => v,
    };
    Some((k, v.trim()))
}

/// The first number in `v` (a bare token of digits, '.', 'e', '-', '+'), as a byte range.
fn first_number(v: &str) -> Option<(usize, usize)> {
    let b = v.as_bytes();
    let mut i = 0;
    while i < b.len() {
        let starts =
            b[i].is_ascii_digit() || (b[i] == b'-' && i + 1 < b.len() && b[i + 1].is_ascii_digit());
        let after_sep = i == 0 || matches!(b[i - 1], b' ' | b'[' | b'=' | b',');
        if starts && after_sep {
            let mut j = i + 1;
            while j < b.len() && (b[j].is_ascii_alphanumeric() || b".-+_".contains(&b[j])) {
                j += 1;
            }
            return Some((i, j));
        }
        i += 1;
    }
    None
}

/// Keys that take whole numbers: the format's (`frfsweep::sweep::INTEGER_KEYS`) and the axes'
/// `steps` and `count`.
fn integer_keys() -> impl Iterator<Item = &'static str> {
    frfsweep::sweep::INTEGER_KEYS
        .into_iter()
        .chain(["steps", "count"])
}

fn integer_key(key: &str) -> bool {
    integer_keys().any(|k| k == key)
}

/// Mutations of every key line of every base file, and of every section.
fn generated(bases: &[(String, String)]) -> Vec<Case> {
    let mut out = Vec::new();
    for (name, text) in bases {
        let lines: Vec<&str> = text.lines().collect();
        for (i, line) in lines.iter().enumerate() {
            let Some((key, v)) = split_key(line) else {
                continue;
            };
            let opens = v.matches('[').count() + v.matches('{').count();
            let closes = v.matches(']').count() + v.matches('}').count();
            if opens != closes {
                continue; // a multi-line array
            }
            let here = block(&lines, i);
            let mut add = |what: String, new: String, field: &str| {
                out.push(Case {
                    what: format!("line {}: {what}", i + 1),
                    base: name.clone(),
                    text: with_line(text, i, &new),
                    lines: here.clone(),
                    field: field.to_string(),
                });
            };
            let is_float = first_number(v) == Some((0, v.len())) && !integer_key(key);
            let is_int = first_number(v) == Some((0, v.len())) && integer_key(key);
            if is_float {
                add(format!("{key} = nan"), format!("{key} = nan"), key);
                add(format!("{key} = -inf"), format!("{key} = -inf"), key);
                add(
                    format!("{key} as a string"),
                    format!("{key} = \"{v}\""),
                    key,
                );
                add(
                    format!("{key} as an array"),
                    format!("{key} = [{v}, {v}]"),
                    key,
                );
            } else if is_int {
                add(format!("{key} = 2.5"), format!("{key} = 2.5"), key);
                add(format!("{key} = -3"), format!("{key} = -3"), key);
            } else if v.starts_with('"') && !["name", "description", "output"].contains(&key) {
                add(
                    format!("{key} = \"oops\""),
                    format!("{key} = \"oops\""),
                    key,
                );
            } else if v == "true" || v == "false" {
                add(format!("{key} = 3"), format!("{key} = 3"), key);
            } else if v.starts_with('{') {
                // an inline table as an array of its values: read by position if accepted
                let inner = &v[1..v.len() - 1];
                let vals: Vec<String> = inner
                    .split(", ")
                    .filter_map(|kv| kv.split_once(" = ").map(|(_, x)| x.trim().to_string()))
                    .collect();
                if !vals.iter().any(|x| x.contains('[')) {
                    add(
                        format!("{key} as an array"),
                        format!("{key} = [{}]", vals.join(", ")),
                        key,
                    );
                }
                if let Some((a, b)) = first_number(v) {
                    let nan = if integer_keys().any(|k| v[..a].ends_with(&format!("{k} = "))) {
                        "1.5"
                    } else {
                        "nan"
                    };
                    add(
                        format!("{key}: first number {nan}"),
                        format!("{key} = {}{nan}{}", &v[..a], &v[b..]),
                        key,
                    );
                }
            } else if v.starts_with('[') {
                if let Some((a, b)) = first_number(v) {
                    let nan = if ["record"].contains(&key) {
                        "0.5"
                    } else {
                        "nan"
                    };
                    add(
                        format!("{key}: first number {nan}"),
                        format!("{key} = {}{nan}{}", &v[..a], &v[b..]),
                        key,
                    );
                }
            }
        }
        // an unknown key and a duplicated key in every section
        for (i, line) in lines.iter().enumerate() {
            if !line.starts_with('[') {
                continue;
            }
            let first = (i + 1..lines.len()).find(|&j| split_key(lines[j]).is_some());
            out.push(Case {
                what: format!("line {}: unknown key in {line}", i + 2),
                base: name.clone(),
                text: with_line(text, i, &format!("{line}\nsurprise_key = 1.0")),
                lines: vec![i + 2],
                field: "surprise_key".into(),
            });
            if let (Some(j), false) = (first, line.starts_with("[[")) {
                let (key, _) = split_key(lines[j]).unwrap();
                out.push(Case {
                    what: format!("line {}: {key} twice", i + 2),
                    base: name.clone(),
                    text: with_line(text, i, &format!("{line}\n{}", lines[j])),
                    lines: vec![],
                    field: key.to_string(),
                });
            }
        }
        // every required section missing
        for section in [
            "vehicle",
            "spring",
            "damper",
            "tire",
            "excitation",
            "integration",
        ] {
            let Some(h) = lines.iter().position(|l| *l == format!("[{section}]")) else {
                continue;
            };
            let end = (h + 1..lines.len())
                .find(|&j| lines[j].starts_with('['))
                .unwrap_or(lines.len());
            let mut kept: Vec<&str> = lines[..h].to_vec();
            kept.extend(&lines[end..]);
            out.push(Case {
                what: format!("[{section}] removed"),
                base: name.clone(),
                text: kept.join("\n") + "\n",
                lines: vec![],
                field: section.into(),
            });
        }
    }
    out
}

/// A hand-written case: `from` replaced by `to` (once) in `base`; the error names `field` at
/// the line holding `at` (in the mutated text) when given.
fn hand(
    bases: &[(String, String)],
    base: &str,
    from: &str,
    to: &str,
    field: &str,
    at: Option<&str>,
) -> Case {
    let text = &bases.iter().find(|b| b.0 == base).expect(base).1;
    assert!(
        text.contains(from),
        "{base}: `{from}` not found: the mutation applies nothing"
    );
    let new = text.replacen(from, to, 1);
    assert_ne!(&new, text, "{base}: `{from}` -> `{to}` changes nothing");
    let lines = match at {
        Some(needle) => vec![
            new.lines()
                .position(|l| l.contains(needle))
                .unwrap_or_else(|| panic!("{base}: `{needle}` not in the mutated text"))
                + 1,
        ],
        None => vec![],
    };
    Case {
        what: format!("`{from}` -> `{to}`"),
        base: base.into(),
        text: new,
        lines,
        field: field.into(),
    }
}

const D: &str = "default.toml";

fn handwritten(b: &[(String, String)]) -> Vec<Case> {
    let amp = "log_range = { from = 0.002, to = 0.04, steps = 6 }     # m";
    let freq = "log_range = { from = 0.5, to = 25.0, steps = 40 }      # Hz";
    let axis = |p: &str, spec: &str| format!("[[axis]]\nparameter = \"{p}\"\n{spec}\n\n[outputs]");
    vec![
        // arrays in place of tables (issue item 9)
        hand(b, D, "output = \"out/default-map\"\n\n[vehicle]\nsprung_mass = 300.0            # kg\nunsprung_mass = 40.0           # kg\ngravity = 9.80665              # m/s^2\n", "output = \"out/default-map\"\nvehicle = [40.0, 300.0, 9.8]\n", "`vehicle`", Some("vehicle = [")),
        hand(b, D, "bump_stop = { gap = 0.178, stiffness = 30000.0, progression = 2.0e7 }", "bump_stop = [0.178, 30000.0, 2.0e7]", "`spring.bump_stop`", Some("bump_stop = [")),
        hand(b, D, amp, "log_range = [0.002, 0.04, 6]", "`axis[0].log_range`", Some("log_range = [0.002")),
        hand(b, D, "histogram = { bins = 60, min = -0.12, max = 0.12 }", "histogram = [60, -0.12, 0.12]", "`outputs.histogram`", Some("histogram = [")),
        hand(b, D, "hysteresis = { time_constant = 0.004 }", "hysteresis = [0.004]", "`damper.hysteresis`", Some("hysteresis = [")),
        hand(b, D, "[vehicle]", "[[vehicle]]", "vehicle", None),
        // out-of-range indices, reversed bands, ignored keys, stops, names
        hand(b, D, "[outputs]\n", "[outputs]\nrecord = [0, 240]\n", "`outputs.record[1]`", Some("record = [")),
        hand(b, D, "[outputs]\n", "[outputs]\ncompare_band = [20.0, 1.0]\n", "`outputs.compare_band`", Some("compare_band")),
        hand(b, D, "[outputs]\n", "[outputs]\ncompare_band = [1.0, nan]\n", "`outputs.compare_band`", Some("compare_band")),
        hand(b, D, "harmonics = 5  ", "start_frequency = 1.0\nharmonics = 5  ", "`excitation.start_frequency`", Some("start_frequency")),
        hand(b, D, "harmonics = 5  ", "duration = 10.0\nharmonics = 5  ", "`excitation.duration`", Some("duration")),
        hand(b, D, "harmonics = 5  ", "measure_start = 1.0\nharmonics = 5  ", "`excitation.measure_start`", Some("measure_start")),
        hand(b, D, "[damper]\nkind = \"table\"", "[damper]\nkind = \"table\"\ncoefficient = 1500.0", "`damper.coefficient`", Some("coefficient")),
        hand(b, D, "kind = \"table\"                                       #", "kind = \"table\"\nrate = 20000.0 #", "`spring.rate`", Some("rate = 20000")),
        hand(b, D, "gap = 0.178", "gap = -0.05", "`spring.bump_stop.gap`", Some("bump_stop =")),
        hand(b, D, "rebound_stop = { compression = 0.038", "rebound_stop = { compression = 0.3", "`spring.rebound_stop.compression`", Some("rebound_stop =")),
        hand(b, D, "rebound_stop = { compression = 0.038", "rebound_stop = { compression = 0.2", "`spring.rebound_stop.compression`", Some("rebound_stop =")),
        hand(b, D, "hard_limit = { compression = 0.228", "hard_limit = { compression = 0.1", "`spring.hard_limit.compression`", Some("hard_limit =")),
        hand(b, D, "name = \"default-map\"", "name = \"../../x\"", "`name`", Some("name =")),
        hand(b, D, "name = \"default-map\"", "name = \"/tmp/x\"", "`name`", Some("name =")),
        hand(b, D, "name = \"default-map\"", "name = \"..\"", "`name`", Some("name =")),
        hand(b, D, "name = \"default-map\"", "name = \"\"", "`name`", Some("name =")),
        hand(b, D, "[outputs]", &axis("excitation.harmonics", "values = [2.0, 2.5]"), "`axis[2].values`", Some("values = [2.0, 2.5]")),
        hand(b, D, "[outputs]", &axis("excitation.harmonics", "values = [-1.0, 2.0]"), "`axis[2].values`", Some("values = [-1.0")),
        // sizes (item 5)
        hand(b, D, "harmonics = 5  ", "harmonics = 100000  ", "`excitation.harmonics`", Some("harmonics = 100000")),
        hand(b, D, "bins = 60", "bins = 2000000000", "`outputs.histogram.bins`", Some("histogram =")),
        hand(b, D, "steps = 6 }", "steps = 1000000000000 }", "`axis[0].log_range.steps`", Some("steps = 1000000000000")),
        hand(b, D, "[outputs]", &format!("{}\n\n{}\n\n{}", axis("vehicle.sprung_mass", "range = { from = 250.0, to = 350.0, steps = 1000000 }").trim_end_matches("\n\n[outputs]"), axis("tire.stiffness", "range = { from = 1.5e5, to = 2.5e5, steps = 1000000 }").trim_end_matches("\n\n[outputs]"), axis("damper.scale", "range = { from = 0.5, to = 1.5, steps = 1000000 }")), "`axis[4].range.steps`", Some("to = 1.5, steps = 1000000")),
        // a 1e9-variant grid: refused for memory, quickly
        hand(b, D, "[outputs]", &axis("damper.scale", "range = { from = 0.5, to = 1.5, steps = 4166667 }"), "`axis[2].range.steps`", None),
        hand(b, D, "steps = 6 }", "steps = 1000 }", "`axis`", None).chain_replace(freq, "log_range = { from = 0.5, to = 25.0, steps = 1000 }").chain_replace("[outputs]", &axis("damper.scale", "range = { from = 0.5, to = 1.5, steps = 1000 }")),
        hand(b, D, "dt = 0.00025 ", "dt = 1.0e-12 ", "`integration.dt`", Some("dt = 1.0e-12")),
        hand(b, D, "dt = 0.00025 ", "dt = 1.0e-15 ", "`integration.output_rate`", Some("output_rate =")),
        hand(b, D, "from = 0.5, to = 25.0", "from = 1.0e-15, to = 25.0", "`integration.dt`", Some("dt =")),
        hand(b, D, "settle_cycles = 20 ", "settle_cycles = 1.0e300 ", "`integration.dt`", Some("dt =")),
        hand(b, D, "settle_time = 8.0 ", "settle_time = 1.0e12 ", "`integration.dt`", Some("dt =")),
        hand(b, D, "output_rate = 1000.0 ", "output_rate = 1.0e-7 ", "`integration.output_rate`", Some("output_rate =")),
        hand(b, "damper-design-lhs.toml", "count = 64, seed = 5, from = 0.5", "count = 1000000000000, seed = 5, from = 0.5", "`axis[0].samples.count`", Some("count = 1000000000000")),
        hand(b, "iso8608-road.toml", "road_harmonics = 300", "road_harmonics = 1000000000", "`excitation.road_harmonics`", Some("road_harmonics =")),
        hand(b, "paper-linear-validation.toml", "window = \"hann\"", "window = \"hann\"\nnfft = 100000000000", "`spectral.nfft`", Some("nfft")),
        hand(b, "paper-linear-validation.toml", "resolution = 0.025 ", "resolution = 1.0e-12 ", "`spectral.resolution`", Some("resolution")),
        hand(b, "paper-linear-validation.toml", "resolution = 0.025 ", "segment_length = 100000000000 ", "`spectral.segment_length`", Some("segment_length")),
        hand(b, "paper-linear-validation.toml", "time_scale = 1.0 ", "time_scale = 1.0e12 ", "`integration.dt`", Some("dt =")),
        hand(b, "iso8608-road.toml", "duration = 60.0 ", "duration = 1.0e13 ", "`integration.dt`", Some("dt =")),
        // ordering and Nyquist (items 6 and 8)
        hand(b, D, freq, "log_range = { from = 25.0, to = 0.5, steps = 40 }", "`axis[1].log_range`", Some("from = 25.0, to = 0.5")),
        hand(b, D, freq, "values = [0.5, 2.0, 1.0]", "`axis[1].values`", Some("values = [0.5, 2.0, 1.0]")),
        hand(b, D, freq, "values = [0.5, 2.0, 2.0]", "`axis[1].values`", Some("values = [0.5, 2.0, 2.0]")),
        hand(b, D, amp, "range = { from = 0.01, to = 0.01, steps = 3 }", "`axis[0].range`", Some("range = { from = 0.01")),
        hand(b, D, "to = 25.0, steps = 40", "to = 300.0, steps = 40", "`excitation.harmonics`", Some("harmonics = 5")),
        hand(b, D, "to = 25.0, steps = 40", "to = 500.0, steps = 40", "`integration.output_rate`", Some("output_rate =")),
        hand(b, D, "harmonics = 5  ", "harmonics = 21  ", "`excitation.harmonics`", Some("harmonics = 21")),
        hand(b, "paper-linear-validation.toml", "output_rate = 250.0 ", "output_rate = 70.0 ", "`integration.output_rate`", Some("output_rate =")),
        hand(b, "iso8608-road.toml", "output_rate = 500.0 ", "output_rate = 100.0 ", "`integration.output_rate`", Some("output_rate =")),
        // axes
        hand(b, D, "[outputs]", &axis("outputs.histogram.bins", "values = [10.0]"), "`axis[2].parameter`", Some("outputs.histogram.bins")),
        hand(b, D, "[outputs]", &axis("vehicle", "values = [10.0]"), "`axis[2].parameter`", Some("parameter = \"vehicle\"")),
        hand(b, D, "[outputs]", &axis("excitation.amplitude\"  # again\nvalues = [0.01]\n#\"", ""), "`axis[2].parameter`", Some("# again")),
        hand(b, D, "[outputs]", &axis("damper.c_low", "values = [1000.0]"), "`damper.c_low`", None),
        hand(b, D, "[outputs]", &axis("tire.stiffness", "values = [-1.0, 2.0e5]"), "`tire.stiffness`", Some("stiffness = 200000.0")),
        hand(b, D, "[outputs]", &axis("excitation.frequency_typo", "values = [1.0]"), "`axis[2].parameter`", Some("frequency_typo")),
        hand(b, D, amp, &format!("{amp}\nvalues = [0.01]"), "`axis[0].parameter`", None),
        hand(b, D, "[outputs]", &axis("damper.scale", "samples = { method = \"random\", count = 0, from = 0.5, to = 1.5 }"), "`axis[2].samples.count`", Some("count = 0")),
        hand(b, D, "[outputs]", &axis("damper.scale", "samples = { method = \"random\", count = 4, from = 1.5, to = 0.5 }"), "`axis[2].samples`", Some("samples = {")),
        // assorted physical nonsense
        hand(b, D, "measure_cycles = 10 ", "measure_cycles = 0 ", "`excitation.measure_cycles`", Some("measure_cycles = 0")),
        hand(b, D, "formats = [\"npy\", \"csv\", \"png\", \"svg\"]", "formats = [\"pdf\"]", "`outputs.formats[0]`", Some("formats = [\"pdf\"]")),
        hand(b, D, "responses = [\"sprung_displacement\",", "responses = [\"body_roll\",", "`outputs.responses[0]`", Some("body_roll")),
        hand(b, D, "min = -0.12, max = 0.12 }     # m of suspension", "min = 0.12, max = -0.12 }     # m of suspension", "`outputs.histogram.max`", Some("histogram =")),
        hand(b, D, "precision = \"f64\"", "precision = \"f16\"", "precision", Some("precision")),
        hand(b, D, "lift_off = true", "lift_off = \"yes\"", "lift_off", Some("lift_off")),
        hand(b, D, "sprung_mass = 300.0", "sprung_mass = \"300", "sprung_mass", None),
        hand(b, D, "force = [0.0, 1230.0, 2480.0, 3760.0, 5060.0]", "force = [0.0, 1230.0, 1000.0, 3760.0, 5060.0]", "`spring.force`", Some("force = [0.0, 1230.0, 1000.0")),
        hand(b, D, "force = [115.0,", "force = [-115.0,", "`damper.compression.force`", Some("force = [-115.0")),
        hand(b, D, "time_constant = 0.004", "time_constant = 0.0", "`damper.hysteresis.time_constant`", Some("hysteresis =")),
        hand(b, D, "smoothing_velocity = 0.005", "smoothing_velocity = -1.0", "`damper.friction.smoothing_velocity`", Some("friction =")),
        hand(b, D, "stiffness = 200000.0 ", "stiffness = 1.0e30 ", "`integration.dt`", Some("dt =")),
        hand(b, "iso8608-road.toml", "class = \"C\"", "class = \"Z\"", "`excitation.class`", Some("class = \"Z\"")),
        hand(b, "iso8608-road.toml", "max_spatial_frequency = 2.83", "max_spatial_frequency = 0.001", "`excitation.max_spatial_frequency`", Some("max_spatial_frequency")),
        hand(b, "paper-linear-validation.toml", "overlap = 0.875", "overlap = 1.0", "`spectral.overlap`", Some("overlap")),
        hand(b, "paper-linear-validation.toml", "band = [0.5, 25.0]             # Hz written", "band = [25.0, 0.5]", "`spectral.band`", Some("band = [25.0")),
        hand(b, "paper-linear-validation.toml", "window = \"hann\"", "window = \"blackman\"", "`spectral.window`", Some("blackman")),
        hand(b, "paper-linear-validation.toml", "time_scale = 1.0 ", "time_scale = 0.0 ", "`excitation.time_scale`", Some("time_scale")),
        hand(b, "paper-linear-validation.toml", "tail = 20.0 ", "tail = -1.0 ", "`excitation.tail`", Some("tail")),
        hand(b, "iso8608-road.toml", "measure_start = 5.0 ", "tail = 5.0 ", "`excitation.tail`", Some("tail")),
        hand(b, "eusama.toml", "kind = \"eusama\"", "kind = \"eusama\"\nfrequency = 3.0", "`excitation.frequency`", Some("frequency = 3.0")),
    ]
}

trait Chain {
    fn chain_replace(self, from: &str, to: &str) -> Self;
}

impl Chain for Case {
    fn chain_replace(mut self, from: &str, to: &str) -> Self {
        assert!(
            self.text.contains(from),
            "{}: `{from}` not found",
            self.base
        );
        self.text = self.text.replacen(from, to, 1);
        self.what = format!("{}, `{from}` -> `{to}`", self.what);
        self
    }
}

/// The line numbers a message cites: `file:N:` and `line N` (the TOML parser's).
fn cited_lines(file: &str, msg: &str) -> Vec<usize> {
    let mut out = Vec::new();
    for (pre, post) in [(format!("{file}:"), ":"), ("line ".to_string(), ",")] {
        for (i, _) in msg.match_indices(&pre) {
            let rest = &msg[i + pre.len()..];
            let digits: String = rest.chars().take_while(|c| c.is_ascii_digit()).collect();
            if !digits.is_empty() && rest[digits.len()..].starts_with(post) {
                out.push(digits.parse().unwrap());
            }
        }
    }
    out
}

#[test]
fn every_hostile_file_is_refused_with_its_field_and_line() {
    let bases = bases();
    // the bases themselves pass the same path
    for (name, text) in &bases {
        check(name, text).unwrap_or_else(|e| panic!("{name} is refused: {e}"));
    }
    let mut cases = generated(&bases);
    let n_generated = cases.len();
    cases.extend(handwritten(&bases));
    assert!(cases.len() >= 150, "only {} cases", cases.len());
    // HOSTILE_DUMP=DIR writes the corpus out (to try it on another build of `frfsweep check`)
    if let Some(dir) = std::env::var_os("HOSTILE_DUMP") {
        std::fs::create_dir_all(&dir).unwrap();
        for (k, c) in cases.iter().enumerate() {
            std::fs::write(
                std::path::Path::new(&dir).join(format!("{k:04}.toml")),
                &c.text,
            )
            .unwrap();
        }
    }
    let t0 = Instant::now();
    let mut failures = Vec::new();
    let mut slowest = (Duration::ZERO, String::new());
    for c in &cases {
        let original = &bases.iter().find(|b| b.0 == c.base).unwrap().1;
        assert_ne!(
            &c.text, original,
            "{} {}: the mutation changed nothing",
            c.base, c.what
        );
        let name = format!("hostile-{}", c.base);
        let t = Instant::now();
        let got = std::panic::catch_unwind(|| check(&name, &c.text));
        let dt = t.elapsed();
        if dt > slowest.0 {
            slowest = (dt, format!("{} {}", c.base, c.what));
        }
        let msg = match got {
            Err(_) => {
                failures.push(format!("{} {}: PANIC", c.base, c.what));
                continue;
            }
            Ok(Ok(())) => {
                failures.push(format!("{} {}: ACCEPTED", c.base, c.what));
                continue;
            }
            Ok(Err(m)) => m,
        };
        if dt > Duration::from_secs(2) {
            failures.push(format!("{} {}: took {dt:?}", c.base, c.what));
        }
        if !msg.contains(&c.field) {
            failures.push(format!("{} {}: no `{}` in: {msg}", c.base, c.what, c.field));
        }
        let cited = cited_lines(&name, &msg);
        if !c.lines.is_empty() && !cited.iter().any(|l| c.lines.contains(l)) {
            failures.push(format!(
                "{} {}: cites lines {cited:?}, wanted one of {:?}: {msg}",
                c.base, c.what, c.lines
            ));
        }
    }
    let total = t0.elapsed();
    println!(
        "{} hostile files ({n_generated} generated, {} hand-written) checked in {total:?}; slowest {:?} ({})",
        cases.len(),
        cases.len() - n_generated,
        slowest.0,
        slowest.1
    );
    assert!(
        failures.is_empty(),
        "{} of {} failed:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
    assert!(total < Duration::from_secs(60), "{total:?}");
}

/// Runs `frfsweep ARGS`, killing it after `limit`; (exit code, stderr, stdout, time).
fn frfsweep(args: &[&str], limit: Duration) -> (Option<i32>, String, String, Duration) {
    use std::process::{Command, Stdio};
    let t = Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_frfsweep"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if t.elapsed() > limit {
            child.kill().unwrap();
            panic!("frfsweep {args:?} ran past {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let out = child.wait_with_output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        t.elapsed(),
    )
}

#[test]
fn the_binary_refuses_a_sample_with_exit_code_1() {
    let bases = bases();
    let cases = handwritten(&bases);
    let dir = std::env::temp_dir().join(format!("frfsweep-hostile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // every fourth hand-written case
    for (k, c) in cases.iter().enumerate().filter(|(k, _)| k % 4 == 0) {
        let path = dir.join(format!("case-{k}.toml"));
        std::fs::write(&path, &c.text).unwrap();
        let (code, err, _, _) =
            frfsweep(&["check", path.to_str().unwrap()], Duration::from_secs(30));
        // 1: a clean error (101 would be a panic, None a signal such as an abort)
        assert_eq!(code, Some(1), "{} {}: {err}", c.base, c.what);
        assert!(
            err.starts_with("error: ") && err.contains(&c.field),
            "{} {}: {err}",
            c.base,
            c.what
        );
        assert!(!err.contains("panicked"), "{err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn check_on_a_billion_variants_is_quick_and_refuses_without_the_flag() {
    let text = std::fs::read_to_string("sweeps/default.toml")
        .unwrap()
        .replace_once("steps = 6 }", "steps = 1000 }")
        .replace_once("steps = 40 }", "steps = 1000 }")
        .replace_once(
            "[outputs]",
            "[[axis]]\nparameter = \"damper.scale\"\nrange = { from = 0.5, to = 1.5, steps = 1000 }\n\n[outputs]",
        );
    let f = SweepFile::parse("billion.toml", &text).unwrap();
    assert_eq!(f.len(), 1_000_000_000);
    let t = Instant::now();
    let est = budget::estimate(&f, 4096, 2).unwrap();
    let dt = t.elapsed();
    assert!(!est.exact);
    assert_eq!(est.plans_built, 8 + budget::RANDOM_VARIANTS);
    // the default's shortest variant is 40 Hz ... no: 25 Hz, settle 8 s + 10 periods; the
    // longest 0.5 Hz, 40 s + 20 s = 60 s = 240,000 steps
    assert_eq!(est.steps_max, 240_000);
    assert_eq!(
        est.steps_min,
        ((8.0 + 10.0 / 25.0) / 0.00025f64).round() as u64
    );
    assert!(est.steps_total > 1e9 * est.steps_min as f64 && est.steps_total < 1e9 * 240_000.0);
    // a row and a plan per variant to assemble: terabytes
    assert!(
        est.assemble_bytes > 1 << 40,
        "{}",
        budget::bytes(est.assemble_bytes)
    );
    assert_eq!(est.memory_field, "axis");
    let e = est.refuse(&f, &limits()).unwrap_err().to_string();
    assert!(
        e.contains("`axis`") && e.contains("--allow-large") && e.contains("TiB"),
        "{e}"
    );
    assert!(est
        .refuse(
            &f,
            &Limits {
                allow_large: true,
                ..limits()
            }
        )
        .is_ok());
    assert!(dt < Duration::from_secs(2), "{dt:?}");

    // the binary: refused without the flag, estimates printed with it
    let path = std::env::temp_dir().join(format!("frfsweep-billion-{}.toml", std::process::id()));
    std::fs::write(&path, &text).unwrap();
    let p = path.to_str().unwrap();
    let (code, err, _, took) = frfsweep(&["check", p], Duration::from_secs(20));
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("`axis`") && err.contains("--allow-large"),
        "{err}"
    );
    println!("check on 1e9 variants (refused): {took:?}");
    let (code, err, out, took) = frfsweep(&["check", p, "--allow-large"], Duration::from_secs(20));
    assert_eq!(code, Some(0), "{err}");
    assert!(
        out.contains("variants        1000000000")
            && out.contains("RK4 steps       about")
            && out.contains("memory          about")
            && out.contains("estimated time: about")
            && out.contains("OVER A LIMIT"),
        "{out}"
    );
    println!("check on 1e9 variants (--allow-large): {took:?}\n{out}");
    std::fs::remove_file(&path).ok();
}
