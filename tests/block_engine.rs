//! The block engine against the scalar reference: the same results to rounding on every model
//! it supports, the scalar path for what it does not, on every instruction set this CPU has.

use frfsweep::engine::block::{BlockEngine, Isa};
use frfsweep::engine::{CpuEngine, Engine, Job, Precision, VariantResult};
use frfsweep::model::Response;
use frfsweep::observe::Observers;
use frfsweep::sweep::SweepFile;

/// The bilinear quarter car of the benchmark map; `tail` sets excitation, integration, axes.
fn bilinear(tire: &str, tail: &str) -> String {
    format!(
        r#"name = "block-test"

[vehicle]
sprung_mass = 300.0
unsprung_mass = 40.0

[spring]
kind = "linear"
rate = 25000.0

[damper]
kind = "bilinear"
c_low = 2800.0
c_high = 1440.0
knee_velocity = 0.2

[tire]
{tire}

{tail}
"#
    )
}

/// Jobs of a sweep file with every step count scaled to `steps` at most.
fn jobs(text: &str, max_steps: Option<u64>) -> Vec<Job> {
    let file = SweepFile::parse("block-test", text).unwrap();
    (0..file.len())
        .map(|i| {
            let mut j = file.plan(i).unwrap().job(false).unwrap();
            if let Some(m) = max_steps {
                if j.steps > m {
                    // keep the measurement window: shift its start by what is cut
                    let cut = (j.steps - m) as f64 * j.dt;
                    j.steps = m;
                    j.measure_start = (j.measure_start - cut).max(0.0);
                }
            }
            j
        })
        .collect()
}

fn engines(p: Precision) -> Vec<BlockEngine> {
    [Isa::Avx512, Isa::Avx2, Isa::Portable]
        .into_iter()
        .filter_map(|i| BlockEngine::with_isa(p, i))
        .collect()
}

/// Largest relative difference of the first-harmonic FRF `Y_1(c)/Y_1(road)` over channels.
fn frf(o: &Observers) -> Vec<(f64, f64)> {
    let fits = o.harmonic.as_ref().unwrap().solve().unwrap();
    let road = fits[0].harmonics[0];
    fits[1..]
        .iter()
        .map(|f| {
            let h = f.harmonics[0] / road;
            (h.norm(), h.arg())
        })
        .collect()
}

fn rel(a: f64, b: f64) -> f64 {
    if a == b {
        0.0
    } else {
        (a - b).abs() / b.abs().max(1e-300)
    }
}

/// Worst relative difference of gains, of statistics (sums, sums of squares, extrema: against
/// the channel's own scale) and worst phase difference (rad) between two results.
fn compare(a: &VariantResult, b: &VariantResult) -> (f64, f64, f64) {
    assert_eq!(a.outcome, b.outcome);
    let (sa, sb) = (&a.observers.stats, &b.observers.stats);
    assert_eq!(sa.count, sb.count);
    assert_eq!(sa.lifted_off, sb.lifted_off);
    assert_eq!(sa.on_bump_stop, sb.on_bump_stop);
    let mut stat: f64 = 0.0;
    for c in 0..8 {
        let (x, y) = (&sa.channels[c], &sb.channels[c]);
        let scale = y.max.abs().max(y.min.abs()).max(1e-300);
        stat = stat
            .max((x.min - y.min).abs() / scale)
            .max((x.max - y.max).abs() / scale)
            .max((x.sum - y.sum).abs() / (scale * sb.count as f64))
            .max(rel(x.sum_sq, y.sum_sq));
    }
    let (mut gain, mut phase): (f64, f64) = (0.0, 0.0);
    if a.observers.harmonic.is_some() {
        let ha = a.observers.harmonic.as_ref().unwrap();
        let hb = b.observers.harmonic.as_ref().unwrap();
        assert_eq!(ha.count, hb.count);
        for (x, y) in frf(&a.observers).iter().zip(frf(&b.observers)) {
            gain = gain.max(rel(x.0, y.0));
            phase = phase.max((x.1 - y.1).abs());
        }
    }
    (gain, stat, phase)
}

fn run_both(jobs: &[Job], p: Precision) -> Vec<(String, Vec<VariantResult>, Vec<VariantResult>)> {
    let reference = CpuEngine::new(p).run(jobs).unwrap();
    engines(p)
        .into_iter()
        .map(|e| (e.name(), e.run(jobs).unwrap(), reference.clone()))
        .collect()
}

const SINE_TAIL: &str = r#"[excitation]
kind = "stepped-sine"
amplitude = 0.001
frequency = 1.0
settle_cycles = 0
settle_time = 0.75
measure_cycles = 0
measure_time = 0.75
harmonics = 3

[integration]
dt = 0.00025
output_rate = 1000.0
"#;

#[test]
fn well_conditioned_cells_agree_with_the_scalar_engine_to_1e_12() {
    // small amplitudes: the tire never lifts off, no stop exists; the knee is crossed at the
    // higher frequencies (bilinear), and a linear damper variant runs alongside
    let axes = r#"
[[axis]]
parameter = "excitation.amplitude"
values = [0.001, 0.004]

[[axis]]
parameter = "excitation.frequency"
log_range = { from = 0.7, to = 25.0, steps = 21 }
"#;
    let tire = "stiffness = 200000.0\ndamping = 0.0\nlift_off = true";
    let mut all = jobs(&bilinear(tire, &format!("{SINE_TAIL}{axes}")), None);
    let linear = bilinear(
        "stiffness = 200000.0\ndamping = 35.0\nlift_off = false",
        &format!("{SINE_TAIL}{axes}"),
    )
    .replace(
        "kind = \"bilinear\"\nc_low = 2800.0\nc_high = 1440.0\nknee_velocity = 0.2",
        "kind = \"linear\"\ncoefficient = 1500.0",
    );
    all.extend(jobs(&linear, None));
    for (name, got, want) in run_both(&all, Precision::F64) {
        let (mut g, mut s, mut ph): (f64, f64, f64) = (0.0, 0.0, 0.0);
        for (a, b) in got.iter().zip(&want) {
            assert_eq!(b.observers.stats.lifted_off, 0);
            let (x, y, z) = compare(a, b);
            g = g.max(x);
            s = s.max(y);
            ph = ph.max(z);
        }
        eprintln!("{name}: gain {g:.2e}, stats {s:.2e}, phase {ph:.2e} rad");
        assert!(g < 1e-12, "{name}: gain differs by {g:e}");
        assert!(ph < 1e-12, "{name}: phase differs by {ph:e} rad");
        assert!(s < 1e-12, "{name}: statistics differ by {s:e}");
    }
}

#[test]
fn debug_worst() {
    let axes = r#"
[[axis]]
parameter = "excitation.amplitude"
values = [0.001, 0.004]

[[axis]]
parameter = "excitation.frequency"
log_range = { from = 0.7, to = 25.0, steps = 21 }
"#;
    let tire = "stiffness = 200000.0\ndamping = 0.0\nlift_off = true";
    let all = jobs(&bilinear(tire, &format!("{SINE_TAIL}{axes}")), None);
    for (name, got, want) in run_both(&all, Precision::F64) {
        for (i, (a, b)) in got.iter().zip(&want).enumerate() {
            let fa = frf(&a.observers);
            let fb = frf(&b.observers);
            let w: Vec<String> = fa
                .iter()
                .zip(&fb)
                .map(|(x, y)| format!("{:.1e}", rel(x.0, y.0)))
                .collect();
            let sa = &a.observers.stats.channels[0];
            let sb = &b.observers.stats.channels[0];
            eprintln!(
                "{name} {i}: {} | zs sum {:.3e} max {:.3e}",
                w.join(" "),
                rel(sa.sum, sb.sum),
                rel(sa.max, sb.max)
            );
        }
    }
}
