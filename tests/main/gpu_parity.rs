//! Parity of the GPU engine with the CPU f32 mirror (the same arithmetic) and the CPU f64
//! reference: a bilinear stepped-sine map and chirps through the linear and the full nonlinear
//! model. The mirror is held to the f64 reference in every `cargo test`, adapter or not (it is
//! the CPU engine behind a GPU under `--engine auto`); the GPU is held to both where an adapter
//! exists.

use crate::common;
use crate::gpu_support;

use common::rel;
use frfsweep::engine::CpuEngine;
use frfsweep::gpu::MirrorF32Engine;
use frfsweep::model::Response;
use frfsweep::run::{self, SweepResults};
use frfsweep::sweep::SweepFile;
use gpu_support::median;

/// A small version of `sweeps/bench-bilinear-map.toml`: the same car, damper, time step and
/// fixed 100,000 steps (12.5 s settle + 12.5 s fitted), `amps` amplitudes × `freqs` frequencies.
fn bilinear_map(amps: usize, freqs: usize) -> String {
    let car = common::bilinear_car("stiffness = 200000.0\ndamping = 0.0\nlift_off = true");
    format!(
        r#"name = "bilinear-map-small"

{car}
[excitation]
kind = "stepped-sine"
amplitude = 0.01
frequency = 1.0
settle_cycles = 0
settle_time = 12.5
measure_cycles = 0
measure_time = 12.5
harmonics = 5

[integration]
dt = 0.00025
output_rate = 1000.0

[[axis]]
parameter = "excitation.amplitude"
log_range = {{ from = 0.001, to = 0.05, steps = {amps} }}

[[axis]]
parameter = "excitation.frequency"
log_range = {{ from = 0.5, to = 30.0, steps = {freqs} }}

[outputs]
responses = ["sprung_displacement", "unsprung_displacement", "sprung_acceleration",
             "suspension_deflection", "tire_force"]
"#
    )
}

/// Per reported response: relative differences of the first-harmonic gain.
fn gain_diffs(a: &SweepResults, b: &SweepResults, cells: &[usize], r: usize) -> Vec<f64> {
    cells
        .iter()
        .map(|&i| rel(a.variants[i].frf[r].norm(), b.variants[i].frf[r].norm()))
        .collect()
}

/// Reads one array value: (results, variant, response).
type Getter = Box<dyn Fn(&SweepResults, usize, usize) -> f64>;

fn max(v: &[f64]) -> f64 {
    v.iter().cloned().fold(0.0, f64::max)
}

#[test]
fn bilinear_map_agrees_with_the_mirror_and_the_f64_reference() {
    let file = SweepFile::parse("bilinear-map-small", &bilinear_map(8, 24)).unwrap();
    let m = run::simulate_on(&MirrorF32Engine, &file, &common::quiet()).unwrap();
    let c = run::simulate_on(&CpuEngine::default(), &file, &common::quiet()).unwrap();
    // the mirror on its own, on every machine
    assert_eq!(c.variants.len(), 8 * 24);
    assert!(c.variants.iter().all(|v| v.steps == 100_000));
    map_against_f64("mirror", &m, &c, &m);
    let Some(gpu) = gpu_support::engine() else {
        return;
    };
    let g = run::simulate_on(gpu, &file, &common::quiet()).unwrap();
    let calm = calm_cells(&c);
    for (r, resp) in g.responses.iter().enumerate() {
        let mut gm = gain_diffs(&g, &m, &calm, r);
        let gm_max = max(&gm);
        let gm_med = median(&mut gm);
        eprintln!(
            "{:>22}: calm cells {}: gpu/mirror median {gm_med:.2e} max {gm_max:.2e}",
            resp.name(),
            calm.len()
        );
        assert!(gm_max < 1e-5, "{}: gpu vs mirror {gm_max:e}", resp.name());
    }
    map_against_f64("gpu", &g, &c, &m);
}

/// A map no other test uses: a 500 / 60 kg corner with a linear spring, a bump stop and an
/// asymmetric table damper with hysteresis and dry friction, on a stiff tire that can lift
/// off; 6 amplitudes x 16 frequencies, 5 s settled and 5 s fitted.
const HEAVY_TABLE_MAP: &str = r#"name = "heavy-table-map"

[vehicle]
sprung_mass = 500.0
unsprung_mass = 60.0

[spring]
kind = "linear"
rate = 38000.0
bump_stop = { gap = 0.175, stiffness = 40000.0, progression = 3.0e7 }

[damper]
kind = "table"
compression = { velocity = [0.05, 0.15, 0.3, 0.6, 1.2], force = [180.0, 420.0, 640.0, 900.0, 1400.0] }
rebound = { velocity = [0.05, 0.15, 0.3, 0.6, 1.2], force = [260.0, 700.0, 1050.0, 1500.0, 2300.0] }
hysteresis = { time_constant = 0.005 }
friction = { force = 60.0, smoothing_velocity = 0.004 }

[tire]
stiffness = 260000.0
damping = 80.0
lift_off = true

[excitation]
kind = "stepped-sine"
amplitude = 0.01
frequency = 1.0
settle_cycles = 0
settle_time = 5.0
measure_cycles = 0
measure_time = 5.0
harmonics = 3

[integration]
dt = 0.00025
output_rate = 1000.0

[[axis]]
parameter = "excitation.amplitude"
log_range = { from = 0.001, to = 0.04, steps = 6 }

[[axis]]
parameter = "excitation.frequency"
log_range = { from = 0.6, to = 25.0, steps = 16 }

[outputs]
responses = ["sprung_displacement", "unsprung_displacement", "sprung_acceleration",
             "suspension_deflection", "tire_force"]
"#;

#[test]
fn a_table_damper_map_on_a_new_car_agrees_with_the_f64_reference() {
    let file = SweepFile::parse("heavy-table-map", HEAVY_TABLE_MAP).unwrap();
    let m = run::simulate_on(&MirrorF32Engine, &file, &common::quiet()).unwrap();
    let c = run::simulate_on(&CpuEngine::default(), &file, &common::quiet()).unwrap();
    assert_eq!(c.variants.len(), 96);
    map_against_f64("mirror", &m, &c, &m);
    let Some(gpu) = gpu_support::engine() else {
        return;
    };
    let g = run::simulate_on(gpu, &file, &common::quiet()).unwrap();
    map_against_f64("gpu", &g, &c, &m);
}

/// Cells without lift-off or bump-stop contact in the f64 reference `c`.
fn calm_cells(c: &SweepResults) -> Vec<usize> {
    (0..c.variants.len())
        .filter(|&i| {
            c.variants[i].lift_off_fraction == 0.0 && c.variants[i].bump_stop_fraction == 0.0
        })
        .collect()
}

/// The bilinear map of engine `name` (`g`) against the f64 reference `c`, with the f32 mirror
/// `m` as the measure of what f32 rounding alone does in the contact cells.
fn map_against_f64(name: &str, g: &SweepResults, c: &SweepResults, m: &SweepResults) {
    let n = g.variants.len();
    assert_eq!(n, c.variants.len());
    assert!(g
        .variants
        .iter()
        .zip(&c.variants)
        .all(|(v, r)| v.steps == r.steps && v.diverged_at.is_nan()));
    // well-conditioned cells: no lift-off and no bump-stop contact in the f64 reference
    let calm = calm_cells(c);
    let lifted: Vec<usize> = (0..n).filter(|i| !calm.contains(i)).collect();
    assert!(
        calm.len() > n / 2 && !lifted.is_empty(),
        "{} calm of {n}",
        calm.len()
    );
    for (r, resp) in g.responses.iter().enumerate() {
        let mut gc = gain_diffs(g, c, &calm, r);
        let gc_max = max(&gc);
        let gc_med = median(&mut gc);
        eprintln!(
            "{:>22}: calm cells {}: {name}/f64 median {gc_med:.2e} max {gc_max:.2e}",
            resp.name(),
            calm.len()
        );
        assert!(gc_max < 2e-5, "{}: {name} vs f64 {gc_max:e}", resp.name());
    }
    // Cells with lift-off: the contact switch amplifies a rounding difference of 1e-7 into
    // percent near wheel hop, so they are compared as a population. The bound is the measured
    // spread of the CPU f32 mirror against f64 on the same cells (f32 rounding alone) with a
    // factor 2 of margin: the GPU must be no further from f64 than f32 arithmetic itself is.
    for (r, resp) in g.responses.iter().enumerate() {
        let mut gc = gain_diffs(g, c, &lifted, r);
        let mut mc = gain_diffs(m, c, &lifted, r);
        let within =
            |v: &[f64], tol: f64| v.iter().filter(|&&d| d < tol).count() as f64 / v.len() as f64;
        let (g_share, m_share) = (within(&gc, 1e-3), within(&mc, 1e-3));
        let (g_med, m_med) = (median(&mut gc), median(&mut mc));
        eprintln!(
            "{:>22}: lift-off cells {}: {name}/f64 median {g_med:.2e}, within 1e-3 {:.0}%; mirror/f64 median {m_med:.2e}, within 1e-3 {:.0}%",
            resp.name(),
            lifted.len(),
            100.0 * g_share,
            100.0 * m_share
        );
        assert!(
            g_med <= 2.0 * m_med.max(1e-6),
            "{}: median {g_med:e} vs mirror {m_med:e}",
            resp.name()
        );
        assert!(
            g_share >= m_share - 0.1,
            "{}: share {g_share} vs mirror {m_share}",
            resp.name()
        );
    }
    // every output array: median relative difference GPU vs f64 at most 1e-4
    let arrays: Vec<(&str, Getter)> = vec![
        ("gain", Box::new(|s, i, r| s.variants[i].frf[r].norm())),
        (
            "phase",
            Box::new(|s, i, r| s.variants[i].frf[r].arg().abs() + 1.0),
        ),
        ("peak", Box::new(|s, i, r| s.variants[i].peak[r])),
        ("rms", Box::new(|s, i, r| s.variants[i].rms[r])),
    ];
    for (what, get) in &arrays {
        for (r, resp) in g.responses.iter().enumerate() {
            let mut d: Vec<f64> = (0..n).map(|i| rel(get(g, i, r), get(c, i, r))).collect();
            let med = median(&mut d);
            assert!(med <= 1e-4, "{what} of {}: median {med:e}", resp.name());
        }
    }
    // THD: in the linear cells the reference is ~1e-10 and f32 rounding leaves a floor of ~1e-6
    // of the fundamental, so the difference is taken relative to max(THD, 1 %).
    for (r, resp) in g.responses.iter().enumerate() {
        let mut d: Vec<f64> = (0..n)
            .map(|i| {
                let (a, b) = (g.variants[i].thd[r], c.variants[i].thd[r]);
                (a - b).abs() / b.max(1e-2)
            })
            .collect();
        let med = median(&mut d);
        assert!(med <= 1e-4, "thd of {}: median {med:e}", resp.name());
    }
    let mut lf: Vec<f64> = (0..n)
        .map(|i| (g.variants[i].lift_off_fraction - c.variants[i].lift_off_fraction).abs())
        .collect();
    assert!(median(&mut lf) <= 1e-4);
    assert_eq!(g.responses[0], Response::SprungDisplacement);
}

/// A chirp sweep file: `model` is the vehicle part, 30 s of 0.5 → 20 Hz at 5 mm, recorded.
fn chirp_file(model: &str) -> String {
    format!(
        r#"name = "chirp-parity"
{model}

[excitation]
kind = "chirp"
amplitude = 0.005
start_frequency = 0.5
end_frequency = 20.0
duration = 30.0
taper = 1.0

[integration]
dt = 0.00025
output_rate = 1000.0

[[axis]]
parameter = "excitation.amplitude"
values = [0.002, 0.005, 0.02]

[outputs]
responses = ["sprung_displacement", "unsprung_displacement", "sprung_acceleration",
             "suspension_deflection", "tire_force", "total_tire_force", "damper_force"]
record = [0, 1, 2]
histogram = {{ bins = 40, min = -0.1, max = 0.1 }}
"#
    )
}

/// The default sweep's vehicle: table spring with every stop, asymmetric table damper with
/// hysteresis and friction, tire damping and lift-off.
fn default_vehicle() -> String {
    let d = frfsweep::sweep::DEFAULT_SWEEP;
    let a = d.find("[vehicle]").unwrap();
    let b = d.find("[excitation]").unwrap();
    d[a..b].to_string()
}

/// Largest difference of a recorded channel between two runs, relative to its peak.
fn history_diff(a: &SweepResults, b: &SweepResults, v: usize, ch: usize) -> f64 {
    let (ha, hb) = (
        a.variants[v].history.as_ref().unwrap(),
        b.variants[v].history.as_ref().unwrap(),
    );
    assert_eq!(ha.len(), hb.len());
    let peak = hb.iter().map(|s| s.values[ch].abs()).fold(0.0, f64::max);
    ha.iter()
        .zip(hb)
        .map(|(x, y)| {
            assert_eq!(x.t, y.t);
            (x.values[ch] - y.values[ch]).abs() / peak
        })
        .fold(0.0, f64::max)
}

fn chirp_parity(model: &str, hist_tol: f64, stat_tol: f64) {
    let file = SweepFile::parse("chirp", &chirp_file(model)).unwrap();
    let m = run::simulate_on(&MirrorF32Engine, &file, &common::quiet()).unwrap();
    let c = run::simulate_on(&CpuEngine::default(), &file, &common::quiet()).unwrap();
    // the mirror on its own, on every machine
    chirp_against_f64("mirror", &m, &c, hist_tol, stat_tol);
    let Some(gpu) = gpu_support::engine() else {
        return;
    };
    let g = run::simulate_on(gpu, &file, &common::quiet()).unwrap();
    for v in 0..3 {
        for ch in 0..8 {
            let dm = history_diff(&g, &m, v, ch);
            eprintln!(
                "variant {v} {:>22}: history gpu/mirror {dm:.2e} (of peak)",
                Response::ALL[ch].name()
            );
            assert!(
                dm < hist_tol,
                "variant {v} channel {ch}: gpu vs mirror {dm:e}"
            );
        }
    }
    chirp_against_f64("gpu", &g, &c, hist_tol, stat_tol);
}

/// The chirps of engine `name` (`g`) against the f64 reference `c`.
fn chirp_against_f64(name: &str, g: &SweepResults, c: &SweepResults, hist_tol: f64, stat_tol: f64) {
    for v in 0..3 {
        let h = g.variants[v].history.as_ref().unwrap();
        assert_eq!(h.len(), 30_001);
        // road: the exact phase gives the f64 road to f32 precision over the whole run
        let hc = c.variants[v].history.as_ref().unwrap();
        let amp = [0.002, 0.005, 0.02][v];
        let road = h
            .iter()
            .zip(hc)
            .map(|(a, b)| (a.road - b.road).abs())
            .fold(0.0, f64::max);
        assert!(road < 2e-6 * amp, "road differs by {road:e} m");
        for ch in 0..8 {
            let dc = history_diff(g, c, v, ch);
            eprintln!(
                "variant {v} {:>22}: history {name}/f64 {dc:.2e} (of peak)",
                Response::ALL[ch].name()
            );
            assert!(
                dc < 10.0 * hist_tol,
                "variant {v} channel {ch}: {name} vs f64 {dc:e}"
            );
        }
        for r in 0..g.responses.len() {
            let (a, b) = (&g.variants[v], &c.variants[v]);
            assert!(
                rel(a.rms[r], b.rms[r]) < stat_tol,
                "rms {r}: {} vs {}",
                a.rms[r],
                b.rms[r]
            );
            assert!(
                rel(a.peak[r], b.peak[r]) < stat_tol,
                "peak {r}: {} vs {}",
                a.peak[r],
                b.peak[r]
            );
        }
        let (hg, hc) = (
            g.variants[v].histogram.as_ref().unwrap(),
            c.variants[v].histogram.as_ref().unwrap(),
        );
        let moved: u64 = hg.iter().zip(hc).map(|(a, b)| a.abs_diff(*b)).sum();
        assert!(moved <= 4, "histogram counts moved by {moved}");
        assert_eq!(hg.iter().sum::<u64>(), hc.iter().sum::<u64>());
    }
}

#[test]
fn linear_chirp_histories_agree_between_engines() {
    // a linear, well-damped system: measured at most 5e-7 (mirror) and 2e-6 (f64) of the peak;
    // the bounds are 20x and 50x that
    chirp_parity(&common::linear_car(), 1e-5, 1e-5);
}

#[test]
fn nonlinear_chirp_histories_agree_between_engines() {
    // table spring and damper, hysteresis, friction, stops and lift-off at 2 cm: measured at most
    // 1.1e-6 (mirror) and 4.4e-6 (f64) of the peak; contact switching can amplify rounding, so
    // the bounds are 2x the linear ones
    chirp_parity(&default_vehicle(), 2e-5, 2e-5);
}

/// A random-phase multisine runs on every engine as the same harmonic sum the ISO 8608 road is:
/// the FRF at its 19 lines (linear car, two realizations) from the f32 mirror and the GPU
/// agree with the f64 block engine, and the f64 engine with the analytic FRF.
#[test]
fn multisine_lines_agree_between_engines() {
    let text = format!(
        r#"name = "multisine-parity"
{}
[excitation]
kind = "multisine"
amplitude = 0.005
band = [1.0, 10.0]
resolution = 0.5
periods = 2
transient_periods = 4
realizations = 2

[integration]
dt = 0.00025
output_rate = 250.0

[outputs]
responses = ["sprung_displacement", "suspension_deflection", "tire_force"]
"#,
        common::linear_car()
    );
    let file = SweepFile::parse("multisine", &text).unwrap();
    let c = run::simulate_on(&CpuEngine::default(), &file, &common::quiet()).unwrap();
    let v = run::validation::against_analytic(&c.plans, &c, None).unwrap();
    assert_eq!(v.rows.len(), 2 * 19);
    for a in &v.agreement {
        assert!(
            a.worst_gain_error < 1e-6,
            "{}: {:e}",
            a.response,
            a.worst_gain_error
        );
    }
    let worst = |g: &SweepResults| -> f64 {
        let mut w = 0.0f64;
        for (x, y) in g.variants.iter().zip(&c.variants) {
            let (sx, sy) = (x.spectra.as_ref().unwrap(), y.spectra.as_ref().unwrap());
            for k in 0..3 {
                for j in 0..sx.freqs.len() {
                    w = w.max((sx.h1[k][j] - sy.h1[k][j]).norm() / sy.h1[k][j].norm());
                }
            }
        }
        w
    };
    let m = run::simulate_on(&MirrorF32Engine, &file, &common::quiet()).unwrap();
    let wm = worst(&m);
    eprintln!("multisine lines: mirror vs f64 {wm:.2e}");
    assert!(wm < 2e-5, "mirror vs f64: {wm:e}");
    let Some(gpu) = gpu_support::engine() else {
        return;
    };
    let g = run::simulate_on(gpu, &file, &common::quiet()).unwrap();
    let wg = worst(&g);
    eprintln!("multisine lines: gpu vs f64 {wg:.2e}");
    assert!(wg < 2e-5, "gpu vs f64: {wg:e}");
}
