//! The block engine against the scalar reference: the same results to rounding on every model
//! it supports, the scalar path for what it does not, on every instruction set this CPU has.

use frfsweep::engine::block::{BlockEngine, Blocks, Isa};
use frfsweep::engine::{CpuEngine, Engine, Job, Precision, VariantResult};
use frfsweep::observe::Observers;
use frfsweep::sweep::SweepFile;

use crate::common;
use common::ReplaceOnce;

/// The bilinear quarter car of the benchmark map; `tail` sets excitation, integration, axes.
fn bilinear(tire: &str, tail: &str) -> String {
    format!(
        "name = \"block-test\"\n\n{}\n{tail}\n",
        common::bilinear_car(tire)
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

/// Every instruction set this CPU has, with full blocks and with one-register blocks.
fn engines(p: Precision) -> Vec<BlockEngine> {
    Isa::ALL
        .into_iter()
        .filter(|i| i.testable("block engine parity with the scalar reference"))
        .filter_map(|i| BlockEngine::with_isa(p, i))
        .flat_map(|e| [e.with_blocks(Blocks::Full), e.with_blocks(Blocks::Register)])
        .fold(vec![], |mut v: Vec<BlockEngine>, e| {
            // f32 keeps full blocks: one of each label
            if v.iter().all(|x| x.label() != e.label()) {
                v.push(e);
            }
            v
        })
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
    if let Some(ha) = &a.observers.harmonic {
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
    engines(p)
        .into_iter()
        .map(|e| {
            let reference = CpuEngine::new(p).run(jobs).unwrap();
            (e.label(), e.run(jobs).unwrap(), reference)
        })
        .collect()
}

const SINE_TAIL: &str = r#"[excitation]
kind = "stepped-sine"
amplitude = 0.001
frequency = 1.0
settle_cycles = 2
settle_time = 0.5
measure_cycles = 3
measure_time = 0.0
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
    .replace_once(
        common::BILINEAR_DAMPER,
        "kind = \"linear\"\ncoefficient = 1500.0",
    );
    assert!(linear.contains("coefficient = 1500.0"), "{linear}");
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
        // sums over ~10^4 samples carry ~10^4 roundings each: 1e-11 of the channel scale
        assert!(s < 1e-11, "{name}: statistics differ by {s:e}");
    }
}

/// The paper's nonlinear corner of `sweeps/bench-nonlinear-map.toml` (table spring with bump
/// stop, hard limit and rebound stop; asymmetric table damper with hysteresis and friction;
/// tire damping and lift-off), everything before its `[excitation]`; `tail` sets excitation,
/// integration and axes.
fn nonlinear(tail: &str) -> String {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/sweeps/bench-nonlinear-map.toml"
    );
    let text = std::fs::read_to_string(path).expect("sweeps/bench-nonlinear-map.toml");
    let car = text.split("[excitation]").next().expect("a car section");
    format!("{car}\n{tail}")
}

/// Worst (gain, statistics, phase) differences over a batch, with a line on stderr.
fn worst(name: &str, got: &[VariantResult], want: &[VariantResult]) -> (f64, f64, f64) {
    let (mut g, mut s, mut ph): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for (a, b) in got.iter().zip(want) {
        let (x, y, z) = compare(a, b);
        g = g.max(x);
        s = s.max(y);
        ph = ph.max(z);
    }
    eprintln!("{name}: gain {g:.2e}, stats {s:.2e}, phase {ph:.2e} rad");
    (g, s, ph)
}

/// The map of [`full_nonlinear_model_agrees_with_the_scalar_engine`]: two amplitudes (4 mm
/// stays clear of the stops, 30 mm reaches the bump stop near wheel hop) at 13 frequencies.
fn nonlinear_map_tail() -> String {
    format!(
        "{SINE_TAIL}
[[axis]]
parameter = \"excitation.amplitude\"
values = [0.004, 0.03]

[[axis]]
parameter = \"excitation.frequency\"
log_range = {{ from = 0.8, to = 20.0, steps = 13 }}
"
    )
}

/// Every block engine against the scalar one on the nonlinear map of `car` (the text before
/// `[excitation]`), which must reach lift-off and the bump stop.
fn check_nonlinear_map(car: &str) {
    let all = jobs(&format!("{car}\n{}", nonlinear_map_tail()), None);
    for (name, got, want) in run_both(&all, Precision::F64) {
        let lifted = want
            .iter()
            .filter(|r| r.observers.stats.lifted_off > 0)
            .count();
        let bumped = want
            .iter()
            .filter(|r| r.observers.stats.on_bump_stop > 0)
            .count();
        assert!(
            lifted > 0 && bumped > 0,
            "the map reaches lift-off and the stop"
        );
        let (g, s, ph) = worst(&name, &got, &want);
        assert!(g < 1e-12, "{name}: gain differs by {g:e}");
        assert!(ph < 1e-12, "{name}: phase differs by {ph:e} rad");
        assert!(s < 1e-11, "{name}: statistics differ by {s:e}");
    }
}

#[test]
fn full_nonlinear_model_agrees_with_the_scalar_engine() {
    // every part of the general kernel: table hinges, stops (the bump stop is reached at the
    // larger amplitudes near wheel hop), hysteresis lag, friction tanh, tire damping, lift-off
    check_nonlinear_map(&nonlinear(""));
}

#[test]
fn damper_table_of_distinct_slopes_agrees_with_the_scalar_engine() {
    // the bench damper's points lie on two lines per side (3 hinges); here every one of its 12
    // points changes the slope: 11 hinges, which AVX-512 f64 blocks evaluate as 12 segments by
    // a binary search of table look-ups, the other instruction sets as a hinge sum
    let car = nonlinear("")
        .replace_once(
            "force = [115.0, 230.0, 460.0, 578.0, 814.0, 1404.0]",
            "force = [120.0, 225.0, 430.0, 560.0, 800.0, 1390.0]",
        )
        .replace_once(
            "force = [165.0, 330.0, 660.0, 830.0, 1170.0, 2020.0]",
            "force = [170.0, 325.0, 620.0, 805.0, 1150.0, 2000.0]",
        );
    assert_ne!(car, nonlinear(""), "the damper table was replaced");
    check_nonlinear_map(&car);
}

#[test]
fn a_lane_gives_the_same_bits_whichever_lanes_share_its_block() {
    // A block of up to N/8 frequencies shares one road rotation per frequency, a block of more
    // rotates per lane: both must give a lane the same bits, or a run's arrays would depend on
    // its batch size and a merged set of shards on how the sweep was cut. Every frequency
    // alone (one shared rotation), against all 24 frequencies x 3 amplitudes in one batch (72
    // lanes: per-lane rotations in the full blocks).
    let tail = format!(
        "{SINE_TAIL}
[[axis]]
parameter = \"excitation.amplitude\"
values = [0.002, 0.01, 0.03]

[[axis]]
parameter = \"excitation.frequency\"
log_range = {{ from = 0.8, to = 22.0, steps = 24 }}
"
    );
    let all = jobs(&nonlinear(&tail), Some(40_000));
    assert_eq!(all.len(), 72);
    // bits, so that the NaN of a response not asked for compares too
    let bits = |o: &Observers| -> Vec<(u64, u64)> {
        frf(o)
            .iter()
            .map(|(a, b)| (a.to_bits(), b.to_bits()))
            .collect()
    };
    for e in engines(Precision::F64) {
        let together = e.run(&all).unwrap();
        for (i, j) in all.iter().enumerate() {
            let alone = e.run(std::slice::from_ref(j)).unwrap();
            assert_eq!(
                bits(&alone[0].observers),
                bits(&together[i].observers),
                "{}: variant {i} alone and in the batch",
                e.label()
            );
            // Debug prints each f64 to the shortest text that reads back to its bits (NaN too)
            assert_eq!(
                format!("{:?}", alone[0].observers.stats.channels),
                format!("{:?}", together[i].observers.stats.channels),
                "{}: variant {i}",
                e.label()
            );
        }
    }
}

#[test]
fn a_lane_gives_the_same_bits_beside_lanes_in_the_stops() {
    // A chunk skips the stops' terms only when none of its lanes is in a stop; those terms are
    // exact zeros for a lane clear of the stops, so its results may not depend on whether a
    // neighbour in its chunk is in one. The small amplitudes run alone, then beside two large
    // ones, and must agree to the bit. One frequency for all, so that every block shares one
    // road rotation either way (a block's road generator depends on its frequencies, and
    // with it the road's last bit).
    let tail = format!(
        "{SINE_TAIL}
[[axis]]
parameter = \"excitation.amplitude\"
values = [0.002, 0.003, 0.004, 0.005, 0.035, 0.05]

[[axis]]
parameter = \"excitation.frequency\"
values = [8.0]
"
    );
    let both = jobs(&nonlinear(&tail), None);
    let small: Vec<Job> = both
        .iter()
        .filter(|j| j.excitation.max_amplitude() < 0.01)
        .cloned()
        .collect();
    assert_eq!(small.len(), 4);
    for e in engines(Precision::F64) {
        let alone = e.run(&small).unwrap();
        assert!(
            alone.iter().all(|r| r.observers.stats.on_bump_stop == 0),
            "{}: the small amplitudes stay clear of the stops",
            e.label()
        );
        let beside = e.run(&both).unwrap();
        let bumped = beside
            .iter()
            .filter(|r| r.observers.stats.on_bump_stop > 0)
            .count();
        assert!(bumped > 0, "{}: a neighbour reaches the stop", e.label());
        let mut matched = 0;
        for (j, r) in both.iter().zip(&beside) {
            if let Some(k) = small.iter().position(|s| s.excitation == j.excitation) {
                let (g, s, ph) = compare(r, &alone[k]);
                assert!(
                    g == 0.0 && s == 0.0 && ph == 0.0,
                    "{}: lane {k} differs beside the stops: gain {g:e}, stats {s:e}, phase {ph:e}",
                    e.label()
                );
                matched += 1;
            }
        }
        assert_eq!(matched, 4, "{}", e.label());
    }
}

#[test]
fn chirp_and_random_roads_agree_with_the_scalar_engine() {
    // roads that are not sines: evaluated exactly per step (once per block when shared)
    let eusama = r#"[excitation]
kind = "eusama"
amplitude = 0.003
duration = 4.0

[integration]
dt = 0.00025
output_rate = 1000.0

[[axis]]
parameter = "damper.scale"
values = [0.4, 1.0, 1.6]
"#;
    let road = r#"[excitation]
kind = "iso8608"
class = "D"
speed = 20.0
duration = 3.0
seed = 11
measure_start = 0.5

[integration]
dt = 0.00025
output_rate = 500.0

[[axis]]
parameter = "damper.scale"
values = [0.5, 1.0, 1.5]
"#;
    let mut all = jobs(&nonlinear(eusama), None);
    all.extend(jobs(&nonlinear(road), None));
    for (name, got, want) in run_both(&all, Precision::F64) {
        let (_, s, _) = worst(&name, &got, &want);
        assert!(s < 1e-10, "{name}: statistics differ by {s:e}");
    }
}

#[test]
fn a_diverging_lane_stops_at_the_references_step_and_spares_its_block() {
    // one block: a soft and an absurdly stiff tire; at dt = 2 ms the stiff one is outside
    // RK4's stability region (|λ| dt = 3.2) and runs away, the soft one is not
    let tail = format!(
        "{SINE_TAIL}
[[axis]]
parameter = \"tire.stiffness\"
values = [200000.0, 1.0e8]

[[axis]]
parameter = \"excitation.frequency\"
values = [2.0, 5.0, 9.0]
"
    );
    let base = jobs(
        &bilinear("stiffness = 200000.0\nlift_off = false", &tail),
        None,
    );
    // measured after the runaway, and from the start (the runaway inside the first buffer of
    // samples: the block's lanes stop observing together no more)
    for (measure_start, decimation) in [(2.0, 1), (0.0, 4)] {
        let mut all = base.clone();
        for j in &mut all {
            j.dt = 0.002;
            j.steps = 2000;
            j.measure_start = measure_start;
            j.decimation = decimation;
        }
        diverging_block_agrees(&all);
    }
}

fn diverging_block_agrees(all: &[Job]) {
    for (name, got, want) in run_both(all, Precision::F64) {
        let diverged: Vec<Option<f64>> = want.iter().map(|r| r.outcome.diverged_at).collect();
        assert_eq!(
            diverged.iter().filter(|d| d.is_some()).count(),
            3,
            "{diverged:?}"
        );
        for (a, b) in got.iter().zip(&want) {
            assert_eq!(a.outcome, b.outcome, "{name}");
            // the samples a lane observed before it ran away, and no more
            assert_eq!(a.observers.stats.count, b.observers.stats.count, "{name}");
        }
        let keep: Vec<usize> = (0..want.len())
            .filter(|&i| want[i].outcome.diverged_at.is_none())
            .collect();
        let (g, s, _) = worst(
            &name,
            &keep
                .iter()
                .map(|&i| clone_result(&got[i]))
                .collect::<Vec<_>>(),
            &keep
                .iter()
                .map(|&i| clone_result(&want[i]))
                .collect::<Vec<_>>(),
        );
        assert!(g < 1e-12 && s < 1e-11, "{name}: gain {g:e}, stats {s:e}");
    }
}

/// A copy of a result's outcome, statistics and harmonic sums (what [`compare`] reads).
fn clone_result(r: &VariantResult) -> VariantResult {
    VariantResult {
        outcome: r.outcome,
        observers: Observers {
            stats: r.observers.stats.clone(),
            harmonic: r.observers.harmonic.clone(),
            histogram: None,
            recorder: None,
            spectral: None,
        },
    }
}

#[test]
fn unsupported_jobs_run_on_the_scalar_engine_bit_for_bit() {
    // recorded histories and the adjustable damper are the scalar engine's: the same bits
    let tail = format!(
        "{SINE_TAIL}
[[axis]]
parameter = \"excitation.frequency\"
values = [1.5, 4.0, 11.0]
"
    );
    let mut all = jobs(
        &bilinear("stiffness = 200000.0\nlift_off = true", &tail),
        None,
    );
    all[1].observers.record = true;
    let engine = BlockEngine::new(Precision::F64);
    let got = engine.run(&all).unwrap();
    let want = CpuEngine::new(Precision::F64).run(&all).unwrap();
    let (a, b) = (&got[1].observers, &want[1].observers);
    assert_eq!(
        a.recorder.as_ref().unwrap().samples.len(),
        b.recorder.as_ref().unwrap().samples.len()
    );
    assert_eq!(compare(&got[1], &want[1]), (0.0, 0.0, 0.0));
    let (s1, s2) = (
        &a.recorder.as_ref().unwrap().samples,
        &b.recorder.as_ref().unwrap().samples,
    );
    assert!(s1
        .iter()
        .zip(s2)
        .all(|(x, y)| x.values == y.values && x.t == y.t));
    // and the others did run in blocks (rounding differs, slightly)
    assert!(BlockEngine::supports(&all[0]) && !BlockEngine::supports(&all[1]));
}

#[test]
fn unrequested_responses_are_skipped_and_requested_ones_keep_their_bits() {
    use frfsweep::model::Response;
    let tail = format!(
        "{SINE_TAIL}
[[axis]]
parameter = \"excitation.frequency\"
values = [1.5, 4.0, 11.0]
"
    );
    let all = jobs(
        &bilinear("stiffness = 200000.0\nlift_off = true", &tail),
        None,
    );
    let mut masked = all.clone();
    for j in &mut masked {
        j.observers.responses = Some(vec![Response::SprungDisplacement]);
    }
    for e in engines(Precision::F64) {
        let full = e.run(&all).unwrap();
        let part = e.run(&masked).unwrap();
        for (a, b) in part.iter().zip(&full) {
            let (sa, sb) = (&a.observers.stats, &b.observers.stats);
            let zs = Response::SprungDisplacement as usize;
            assert_eq!(sa.channels[zs], sb.channels[zs]);
            assert_eq!((sa.count, sa.lifted_off), (sb.count, sb.lifted_off));
            assert!(sa.channels[Response::TireForce as usize].sum.is_nan());
            let fa = a.observers.harmonic.as_ref().unwrap().solve().unwrap();
            let fb = b.observers.harmonic.as_ref().unwrap().solve().unwrap();
            assert_eq!(fa[0].harmonics, fb[0].harmonics, "road");
            assert_eq!(fa[zs + 1].harmonics, fb[zs + 1].harmonics, "z_M");
        }
    }
}

#[test]
fn f32_lanes_agree_with_the_scalar_f32_engine() {
    let tail = format!(
        "{SINE_TAIL}
[[axis]]
parameter = \"excitation.amplitude\"
values = [0.002, 0.02]

[[axis]]
parameter = \"excitation.frequency\"
log_range = {{ from = 0.8, to = 20.0, steps = 9 }}
"
    );
    let mut all = jobs(&nonlinear(&tail), None);
    all.extend(jobs(
        &bilinear("stiffness = 200000.0\nlift_off = true", &tail),
        None,
    ));
    for (name, got, want) in run_both(&all, Precision::F32) {
        let (g, _, ph) = worst(&name, &got, &want);
        assert!(
            g < 1e-3 && ph < 1e-3,
            "{name}: gain {g:e}, phase {ph:e} rad"
        );
    }
}

#[test]
fn welch_spectra_agree_with_the_scalar_engine() {
    // a chirp map's H1 estimates, accumulated from the block's samples lane by lane
    let tail = r#"[excitation]
kind = "eusama"
amplitude = 0.003
duration = 12.0

[integration]
dt = 0.00025
output_rate = 250.0

[spectral]
resolution = 0.5
overlap = 0.5
band = [1.0, 25.0]

[outputs]
responses = ["sprung_displacement", "tire_force", "suspension_deflection"]

[[axis]]
parameter = "damper.scale"
values = [0.5, 1.0, 1.5]
"#;
    let all = jobs(&nonlinear(tail), None);
    for (name, got, want) in run_both(&all, Precision::F64) {
        let mut worst: f64 = 0.0;
        for (a, b) in got.into_iter().zip(want) {
            assert_eq!(a.outcome, b.outcome);
            let sa = a.observers.spectral.expect("spectra").finish().unwrap();
            let sb = b.observers.spectral.expect("spectra").finish().unwrap();
            assert_eq!(sa.n_segments, sb.n_segments);
            for k in 0..3 {
                let (ha, hb) = (sa.h1(k).unwrap(), sb.h1(k).unwrap());
                for (f, (x, y)) in sa.freqs.iter().zip(ha.iter().zip(&hb)) {
                    if (1.0..=25.0).contains(f) {
                        worst = worst.max((x - y).norm() / y.norm());
                    }
                }
            }
        }
        eprintln!("{name}: H1 differs by {worst:.2e}");
        assert!(worst < 1e-12, "{name}: H1 differs by {worst:e}");
    }
}
