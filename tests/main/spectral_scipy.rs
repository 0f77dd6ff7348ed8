//! The spectral module against scipy (fixtures from
//! `tests/fixtures/spectral/gen_spectral.py`), streaming against batch, and
//! the error cases.
//!
//! Agreement metric for spectra (`err` below): per bin
//! `|ours - scipy| / max(|scipy|, 1e-6 · max_bins |scipy|)`, i.e. relative
//! error wherever the reference is above a millionth of its maximum, and
//! absolute error relative to `1e-6 · max` at spectral floors (such as DC
//! after detrending, where the value is rounding noise). Required: ≤ 1e-10.

use std::sync::OnceLock;

use frfsweep::spectral::{
    self, cross_spectra, csd, detrend_in_place, median_bias, welch, window, Average, Complex64,
    Detrend, Scaling, Sides, SpectralError, StreamingWelch, Symmetry, WelchOptions, Window,
    WindowKind,
};
use serde_json::Value;

const TOL: f64 = 1e-10;
const FLOOR: f64 = 1e-6;

fn fixture() -> &'static Value {
    static DATA: OnceLock<Value> = OnceLock::new();
    DATA.get_or_init(|| {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/fixtures/spectral/scipy_ref.json"
        );
        let text = std::fs::read_to_string(path).expect("fixture file");
        serde_json::from_str(&text).expect("fixture JSON")
    })
}

fn vf(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|e| e.as_f64().expect("number"))
        .collect()
}

fn vc(v: &Value) -> Vec<Complex64> {
    vf(&v["re"])
        .into_iter()
        .zip(vf(&v["im"]))
        .map(|(r, i)| Complex64::new(r, i))
        .collect()
}

fn signal(name: &str) -> Vec<f64> {
    vf(&fixture()["signals"][name])
}

/// Worst `err` (see the file docs) of `ours` against `theirs`.
fn err_c(ours: &[Complex64], theirs: &[Complex64]) -> f64 {
    assert_eq!(ours.len(), theirs.len(), "length");
    let max = theirs.iter().map(|v| v.norm()).fold(0.0, f64::max);
    ours.iter()
        .zip(theirs)
        .map(|(a, b)| (a - b).norm() / b.norm().max(FLOOR * max))
        .fold(0.0, f64::max)
}

fn err_r(ours: &[f64], theirs: &[f64]) -> f64 {
    let c = |v: &[f64]| {
        v.iter()
            .map(|&r| Complex64::new(r, 0.0))
            .collect::<Vec<_>>()
    };
    err_c(&c(ours), &c(theirs))
}

/// Worst relative error over the bins where `mask` holds.
fn err_masked(ours: &[Complex64], theirs: &[Complex64], mask: &[bool]) -> f64 {
    let mut worst: f64 = 0.0;
    let mut n = 0;
    for ((a, b), &m) in ours.iter().zip(theirs).zip(mask) {
        if m {
            worst = worst.max((a - b).norm() / b.norm());
            n += 1;
        }
    }
    assert!(
        n > ours.len() / 2,
        "too few bins compared: {n} of {}",
        ours.len()
    );
    worst
}

fn kind(name: &str) -> WindowKind {
    match name {
        "hann" => WindowKind::Hann,
        "hamming" => WindowKind::Hamming,
        "boxcar" => WindowKind::Boxcar,
        "flattop" => WindowKind::FlatTop,
        other => panic!("unknown window {other}"),
    }
}

fn options(case: &Value) -> WelchOptions {
    let sym = if case["sym"].as_bool().unwrap() {
        Symmetry::Symmetric
    } else {
        Symmetry::Periodic
    };
    WelchOptions {
        fs: case["fs"].as_f64().unwrap(),
        window: Window::new(kind(case["window"].as_str().unwrap()), sym),
        nperseg: case["nperseg"].as_u64().unwrap() as usize,
        noverlap: case["noverlap"].as_u64().unwrap() as usize,
        nfft: case["nfft"].as_u64().unwrap() as usize,
        detrend: match case["detrend"].as_str().unwrap() {
            "none" => Detrend::None,
            "constant" => Detrend::Constant,
            "linear" => Detrend::Linear,
            d => panic!("detrend {d}"),
        },
        sides: if case["onesided"].as_bool().unwrap() {
            Sides::OneSided
        } else {
            Sides::TwoSided
        },
        scaling: match case["scaling"].as_str().unwrap() {
            "density" => Scaling::Density,
            "spectrum" => Scaling::Spectrum,
            s => panic!("scaling {s}"),
        },
        average: match case["average"].as_str().unwrap() {
            "mean" => Average::Mean,
            "median" => Average::Median,
            a => panic!("average {a}"),
        },
    }
}

fn cases() -> &'static [Value] {
    fixture()["cases"].as_array().unwrap()
}

#[test]
fn fixture_records_versions() {
    let v = &fixture()["versions"];
    assert!(v["scipy"].as_str().unwrap().starts_with('1'));
    assert!(v["numpy"].as_str().is_some());
    assert!(cases().len() >= 15);
}

#[test]
fn windows_match_scipy() {
    let mut worst: f64 = 0.0;
    let entries = fixture()["windows"].as_array().unwrap();
    assert_eq!(entries.len(), 4 * 2 * 8);
    for e in entries {
        let sym = if e["sym"].as_bool().unwrap() {
            Symmetry::Symmetric
        } else {
            Symmetry::Periodic
        };
        let len = e["len"].as_u64().unwrap() as usize;
        let ours = window(kind(e["kind"].as_str().unwrap()), len, sym);
        let theirs = vf(&e["values"]);
        assert_eq!(ours.len(), theirs.len(), "{e:?}");
        for (a, b) in ours.iter().zip(&theirs) {
            worst = worst.max((a - b).abs());
        }
    }
    eprintln!("windows: max |ours - scipy| = {worst:.3e}");
    assert!(worst <= 1e-15, "window max abs error {worst:e}");
}

#[test]
fn detrend_matches_scipy() {
    let d = &fixture()["detrend"];
    let input = vf(&d["input"]);
    let scale = input.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (kind, key) in [(Detrend::Constant, "constant"), (Detrend::Linear, "linear")] {
        let mut ours = input.clone();
        detrend_in_place(&mut ours, kind);
        let theirs = vf(&d[key]);
        let worst = ours
            .iter()
            .zip(&theirs)
            .map(|(a, b)| (a - b).abs() / scale)
            .fold(0.0, f64::max);
        eprintln!("detrend {key}: max abs error / max|input| = {worst:.3e}");
        assert!(worst <= 1e-13, "{key}: {worst:e}");
    }
    let mut none = input.clone();
    detrend_in_place(&mut none, Detrend::None);
    assert_eq!(none, input);
}

#[test]
fn median_bias_matches_scipy() {
    for (i, b) in vf(&fixture()["median_bias"]).iter().enumerate() {
        let ours = median_bias(i + 1);
        assert!((ours - b).abs() <= 1e-15, "n = {}: {ours} vs {b}", i + 1);
    }
}

#[test]
fn welch_csd_coherence_h1_h2_match_scipy() {
    let mut worst_psd: f64 = 0.0;
    let mut worst_csd: f64 = 0.0;
    let mut worst_h: f64 = 0.0;
    let mut worst_coh: f64 = 0.0;
    for case in cases() {
        let name = case["name"].as_str().unwrap();
        let opts = options(case);
        let x = signal(case["x"].as_str().unwrap());
        let exp = &case["expected"];
        let ys: Vec<Vec<f64>> = case["y"]
            .as_array()
            .unwrap()
            .iter()
            .map(|y| signal(y.as_str().unwrap()))
            .collect();

        // Frequencies to the last bit or so.
        let freqs = vf(&exp["freqs"]);
        let psd = welch(&x, &opts).unwrap();
        assert_eq!(psd.freqs.len(), freqs.len(), "{name}: bins");
        for (a, b) in psd.freqs.iter().zip(&freqs) {
            assert!(
                (a - b).abs() <= 1e-15 * b.abs().max(1.0),
                "{name}: f {a} vs {b}"
            );
        }
        let e = err_r(&psd.pxx, &vf(&exp["pxx"]));
        eprintln!("{name}: Pxx err {e:.2e}");
        assert!(e <= TOL, "{name}: Pxx err {e:e}");
        worst_psd = worst_psd.max(e);

        // All outputs in one pass.
        let multi = cross_spectra(&x, &ys, &opts).unwrap();
        assert_eq!(
            multi.n_segments,
            case["n_segments"].as_u64().unwrap() as usize,
            "{name}: segments"
        );
        assert_eq!(opts.n_segments(x.len()), multi.n_segments);
        assert!(err_r(&multi.pxx, &vf(&exp["pxx"])) <= TOL);
        for (k, out) in exp["outputs"].as_array().unwrap().iter().enumerate() {
            let yname = out["y"].as_str().unwrap();
            let pxy_ref = vc(&out["pxy"]);
            let pyy_ref = vf(&out["pyy"]);
            let e_pyy = err_r(&multi.pyy[k], &pyy_ref);
            let e_pxy = err_c(&multi.pxy[k], &pxy_ref);
            let single = csd(&x, &ys[k], &opts).unwrap();
            let e_single = err_c(&single.pxy, &pxy_ref);
            eprintln!("{name}/{yname}: Pyy {e_pyy:.2e} Pxy {e_pxy:.2e} csd() {e_single:.2e}");
            assert!(
                e_pyy <= TOL && e_pxy <= TOL && e_single <= TOL,
                "{name}/{yname}"
            );
            worst_psd = worst_psd.max(e_pyy);
            worst_csd = worst_csd.max(e_pxy).max(e_single);

            // H1, H2 where Pxx, Pyy and |Pxy| are above 1e-6 of their max
            // (elsewhere both sides divide rounding noise).
            let pxx_ref = vf(&exp["pxx"]);
            let mx = |v: &[f64]| v.iter().fold(0.0f64, |m, a| m.max(a.abs()));
            let (mxx, myy) = (mx(&pxx_ref), mx(&pyy_ref));
            let mxy = pxy_ref.iter().fold(0.0f64, |m, a| m.max(a.norm()));
            let mask: Vec<bool> = (0..pxx_ref.len())
                .map(|j| {
                    pxx_ref[j] > FLOOR * mxx
                        && pyy_ref[j] > FLOOR * myy
                        && pxy_ref[j].norm() > FLOOR * mxy
                })
                .collect();
            let e_h1 = err_masked(&multi.h1(k).unwrap(), &vc(&out["h1"]), &mask);
            let e_h2 = err_masked(&multi.h2(k).unwrap(), &vc(&out["h2"]), &mask);
            eprintln!("{name}/{yname}: H1 {e_h1:.2e} H2 {e_h2:.2e}");
            assert!(
                e_h1 <= TOL && e_h2 <= TOL,
                "{name}/{yname}: H1 {e_h1:e} H2 {e_h2:e}"
            );
            worst_h = worst_h.max(e_h1).max(e_h2);

            // scipy.signal.coherence is one-sided, density, mean.
            let copts = opts
                .clone()
                .with_sides(Sides::OneSided)
                .with_scaling(Scaling::Density)
                .with_average(Average::Mean);
            let (cf, coh) = spectral::coherence(&x, &ys[k], &copts).unwrap();
            assert_eq!(cf, copts.frequencies());
            let coh_ref = vf(&out["coherence"]);
            assert_eq!(coh.len(), coh_ref.len());
            let cs = cross_spectra(&x, &ys[k..=k], &copts).unwrap();
            let cmask: Vec<bool> = (0..coh_ref.len())
                .map(|j| cs.pxx[j] > FLOOR * mx(&cs.pxx) && cs.pyy[0][j] > FLOOR * mx(&cs.pyy[0]))
                .collect();
            let to_c = |v: &[f64]| {
                v.iter()
                    .map(|&r| Complex64::new(r, 0.0))
                    .collect::<Vec<_>>()
            };
            let e_coh = err_masked(&to_c(&coh), &to_c(&coh_ref), &cmask);
            eprintln!("{name}/{yname}: coherence {e_coh:.2e}");
            assert!(e_coh <= TOL, "{name}/{yname}: coherence {e_coh:e}");
            assert!(coh
                .iter()
                .zip(&cmask)
                .all(|(c, &m)| !m || (0.0..=1.0 + 1e-12).contains(c)));
            worst_coh = worst_coh.max(e_coh);
        }
    }
    eprintln!(
        "WORST vs scipy: PSD {worst_psd:.2e}, CSD {worst_csd:.2e}, H1/H2 {worst_h:.2e}, \
         coherence {worst_coh:.2e}"
    );
}

#[test]
fn tfestimate_preset_matches_matlab_formulas_and_scipy() {
    let case = cases()
        .iter()
        .find(|c| c["name"] == "tfestimate_preset")
        .unwrap();
    let x = signal("x_pair");
    let fs = case["fs"].as_f64().unwrap();
    let preset = WelchOptions::tfestimate(fs, x.len()).unwrap();
    // The generator computed L = floor(N/4.5), floor(L/2), max(256, 2^ceil(log2 L)) in floats.
    assert_eq!(preset, options(case));
    assert_eq!(preset.nperseg, 910);
    assert_eq!(preset.nfft, 1024);
    assert_eq!(preset.n_segments(x.len()), 8);
    for (k, out) in case["expected"]["outputs"]
        .as_array()
        .unwrap()
        .iter()
        .enumerate()
    {
        let y = signal(out["y"].as_str().unwrap());
        let frf = spectral::tfestimate(&x, &y, fs).unwrap();
        let e = err_c(&frf.h1, &vc(&out["h1"]));
        eprintln!("tfestimate y{k}: H1 err {e:.2e}");
        assert!(e <= TOL, "tfestimate H1 {e:e}");
        assert_eq!(frf.n_segments, 8);
    }
    // Integer and float formulas agree for every length up to 20000.
    for n in 5..20_000usize {
        let o = WelchOptions::tfestimate(1.0, n).unwrap();
        let l = (n as f64 / 4.5).floor() as usize;
        assert_eq!(o.nperseg, l, "N = {n}");
        assert_eq!(o.noverlap, l / 2);
        assert_eq!(
            o.nfft,
            256usize.max(2usize.pow((l as f64).log2().ceil() as u32))
        );
    }
}

#[test]
fn from_resolution_picks_segment_length() {
    let o = WelchOptions::from_resolution(1000.0, 1.0).unwrap();
    assert_eq!((o.nperseg, o.noverlap, o.nfft), (1000, 500, 1000));
    assert_eq!(o.window, Window::HANN_PERIODIC);
    assert_eq!(o.detrend, Detrend::Constant);
    assert_eq!(o.bin_spacing(), 1.0);
    // 100 / 0.1 = 999.9999999999999 in floating point: still 1000.
    assert_eq!(
        WelchOptions::from_resolution(100.0, 0.1).unwrap().nperseg,
        1000
    );
    // Not an integer ratio: rounded up so the spacing is at least as fine.
    let o = WelchOptions::from_resolution(1000.0, 3.0).unwrap();
    assert_eq!(o.nperseg, 334);
    assert!(o.bin_spacing() <= 3.0);
    let o = o.with_overlap_fraction(2.0 / 3.0).unwrap();
    assert_eq!(o.noverlap, 222);
}

/// Small deterministic generator for chunk sizes.
struct XorShift(u64);
impl XorShift {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
}

fn stream(
    opts: &WelchOptions,
    x: &[f64],
    ys: &[Vec<f64>],
    rng: &mut XorShift,
    max_chunk: usize,
) -> spectral::CrossSpectra {
    let mut s = StreamingWelch::new(opts.clone(), ys.len()).unwrap();
    let mut pos = 0;
    let mut saw_one = false;
    let mut saw_big = false;
    while pos < x.len() {
        // Mix single samples, small chunks and chunks larger than nperseg;
        // the first chunk is a single sample, the second longer than nperseg
        // when max_chunk allows.
        let r = rng.next();
        let len = match (pos, r % 4) {
            (0, _) => 1,
            (1, _) if max_chunk > opts.nperseg => {
                opts.nperseg + 1 + (r >> 8) as usize % (max_chunk - opts.nperseg)
            }
            (_, 0) => 1,
            (_, 1) => 1 + (r >> 8) as usize % 7,
            _ => 1 + (r >> 8) as usize % max_chunk,
        }
        .min(x.len() - pos);
        saw_one |= len == 1;
        saw_big |= len > opts.nperseg;
        let chunks: Vec<&[f64]> = ys.iter().map(|y| &y[pos..pos + len]).collect();
        s.push(&x[pos..pos + len], &chunks).unwrap();
        pos += len;
        assert_eq!(s.samples_pushed(), pos);
        assert_eq!(s.segments_done(), opts.n_segments(pos));
    }
    assert!(saw_one);
    assert!(saw_big || max_chunk <= opts.nperseg || x.len() <= opts.nperseg + 1);
    s.finish().unwrap()
}

#[test]
fn streaming_equals_batch_for_random_chunks() {
    let mut rng = XorShift(0x9E37_79B9_7F4A_7C15);
    let mut worst: f64 = 0.0;
    for case in cases() {
        let opts = options(case).with_average(Average::Mean);
        let x = signal(case["x"].as_str().unwrap());
        let ys: Vec<Vec<f64>> = case["y"]
            .as_array()
            .unwrap()
            .iter()
            .map(|y| signal(y.as_str().unwrap()))
            .collect();
        let batch = cross_spectra(&x, &ys, &opts).unwrap();
        for max_chunk in [3 * opts.nperseg, opts.nperseg / 3 + 2] {
            let st = stream(&opts, &x, &ys, &mut rng, max_chunk);
            assert_eq!(st.n_segments, batch.n_segments);
            assert_eq!(st.freqs, batch.freqs);
            let mut e = err_r(&st.pxx, &batch.pxx);
            for k in 0..ys.len() {
                e = e.max(err_r(&st.pyy[k], &batch.pyy[k]));
                e = e.max(err_c(&st.pxy[k], &batch.pxy[k]));
            }
            assert!(e <= 1e-12, "{}: streaming vs batch {e:e}", case["name"]);
            worst = worst.max(e);
        }
    }
    eprintln!("streaming vs batch: worst err {worst:.2e}");
}

#[test]
fn streaming_single_push_and_snapshot() {
    let x = signal("x_pair");
    let y = signal("y1");
    let opts = WelchOptions::scipy(100.0, 256);
    let batch = cross_spectra(&x, &[&y], &opts).unwrap();
    let mut s = StreamingWelch::new(opts.clone(), 1).unwrap();
    assert!(matches!(
        s.snapshot(),
        Err(SpectralError::NoSegments {
            samples: 0,
            nperseg: 256
        })
    ));
    s.push(&x[..1000], &[&y[..1000]]).unwrap();
    let part = s.snapshot().unwrap();
    let part_batch = cross_spectra(&x[..1000], &[&y[..1000]], &opts).unwrap();
    assert!(err_c(&part.pxy[0], &part_batch.pxy[0]) <= 1e-12);
    s.push(&x[1000..], &[&y[1000..]]).unwrap();
    let all = s.finish().unwrap();
    assert!(err_c(&all.pxy[0], &batch.pxy[0]) <= 1e-12);
    assert!(err_r(&all.pxx, &batch.pxx) <= 1e-12);
}

#[test]
fn streaming_is_send_and_sync() {
    fn assert_send_sync<T: Send + Sync>() {}
    assert_send_sync::<StreamingWelch>();
    // And really usable from another thread.
    let mut s = StreamingWelch::new(WelchOptions::scipy(1.0, 8), 0).unwrap();
    let h = std::thread::spawn(move || {
        s.push(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0], &[] as &[&[f64]])
            .unwrap();
        s.segments_done()
    });
    assert_eq!(h.join().unwrap(), 1);
}

#[test]
fn streaming_errors() {
    let opts = WelchOptions::scipy(1.0, 16);
    let e = StreamingWelch::new(opts.clone().with_average(Average::Median), 1).unwrap_err();
    assert_eq!(e, SpectralError::MedianNotStreamable);
    assert!(
        e.to_string().contains("median") && e.to_string().contains("all segments")
            || e.to_string().contains("every segment")
    );

    let mut s = StreamingWelch::new(opts.clone(), 2).unwrap();
    let x = [0.5; 10];
    assert_eq!(
        s.push(&x, &[&x[..]]).unwrap_err(),
        SpectralError::ChannelCount {
            expected: 2,
            got: 1
        }
    );
    assert!(matches!(
        s.push(&x, &[&x[..], &x[..9]]).unwrap_err(),
        SpectralError::LengthMismatch {
            len: 9,
            expected: 10,
            ..
        }
    ));
    s.push(&x, &[&x, &x]).unwrap();
    let mut bad = x;
    bad[3] = f64::NAN;
    // Index counted from the first sample ever pushed.
    match s.push(&x, &[&x[..], &bad[..]]).unwrap_err() {
        SpectralError::NonFinite { channel, index, .. } => {
            assert_eq!(channel, "y[1]");
            assert_eq!(index, 13);
        }
        other => panic!("{other:?}"),
    }
    // The failed pushes consumed nothing.
    assert_eq!(s.samples_pushed(), 10);
    assert!(matches!(
        StreamingWelch::new(opts.with_noverlap(16), 0).unwrap_err(),
        SpectralError::OverlapTooLarge { .. }
    ));
}

#[test]
fn batch_errors_name_their_parameter() {
    let x: Vec<f64> = (0..100).map(|i| (i as f64 * 0.3).sin()).collect();
    let base = WelchOptions::scipy(10.0, 32);

    let e = welch(
        &x,
        &WelchOptions {
            nperseg: 0,
            ..base.clone()
        },
    )
    .unwrap_err();
    assert_eq!(e, SpectralError::ZeroSegmentLength);
    assert!(e.to_string().contains("nperseg"));

    // nfft > nperseg is zero padding, not an error.
    assert!(welch(&x, &base.clone().with_nfft(200)).is_ok());

    let e = welch(&x, &WelchOptions::scipy(10.0, 101)).unwrap_err();
    assert_eq!(
        e,
        SpectralError::SegmentLongerThanSignal {
            nperseg: 101,
            len: 100
        }
    );
    assert!(e.to_string().contains("nperseg = 101") && e.to_string().contains("too short"));

    let e = welch(&x, &base.clone().with_noverlap(32)).unwrap_err();
    assert_eq!(
        e,
        SpectralError::OverlapTooLarge {
            noverlap: 32,
            nperseg: 32
        }
    );
    assert!(e.to_string().contains("noverlap = 32"));

    let e = welch(&x, &base.clone().with_nfft(31)).unwrap_err();
    assert_eq!(
        e,
        SpectralError::NfftTooShort {
            nfft: 31,
            nperseg: 32
        }
    );
    assert!(e.to_string().contains("nfft = 31"));

    for fs in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = welch(&x, &WelchOptions { fs, ..base.clone() }).unwrap_err();
        assert!(matches!(e, SpectralError::InvalidSampleRate { .. }), "{fs}");
        assert!(e.to_string().contains("fs"));
    }

    let e = csd(&x, &x[..99], &base).unwrap_err();
    assert_eq!(
        e,
        SpectralError::LengthMismatch {
            channel: "y[0]".into(),
            len: 99,
            expected: 100
        }
    );
    assert!(e.to_string().contains("y[0]"));

    let mut bad = x.clone();
    bad[42] = f64::INFINITY;
    let e = welch(&bad, &base).unwrap_err();
    assert_eq!(
        e,
        SpectralError::NonFinite {
            channel: "x".into(),
            index: 42,
            value: f64::INFINITY
        }
    );
    assert!(e.to_string().contains("index 42"));
    let e = cross_spectra(&x, &[&x, &bad], &base).unwrap_err();
    assert!(
        matches!(e, SpectralError::NonFinite { ref channel, index: 42, .. } if channel == "y[1]")
    );

    let e = cross_spectra(&x, &[&x], &base).unwrap().h1(1).unwrap_err();
    assert_eq!(e, SpectralError::ChannelIndex { index: 1, count: 1 });

    assert!(matches!(
        WelchOptions::from_resolution(100.0, 0.0),
        Err(SpectralError::InvalidResolution { .. })
    ));
    assert!(matches!(
        WelchOptions::tfestimate(100.0, 4),
        Err(SpectralError::SignalTooShortForPreset { min: 5, len: 4, .. })
    ));
    assert!(matches!(
        base.with_overlap_fraction(1.0),
        Err(SpectralError::InvalidOverlapFraction { .. })
    ));
}

#[test]
fn h1_of_known_system_and_gain_phase() {
    // y[n] = 0.5 x[n-1]: H(f) = 0.5 exp(-2πi f / fs), exact for every bin
    // up to the segment-edge leakage, which boxcar with no overlap and a
    // circular delay removes.
    let n = 4096;
    let x: Vec<f64> = (0..n)
        .map(|i| ((i * 7919 + 13) % 1009) as f64 / 1009.0 - 0.5)
        .collect();
    let nperseg = 256;
    let y: Vec<f64> = (0..n)
        .map(|i| {
            let seg = i / nperseg;
            let j = (i % nperseg + nperseg - 1) % nperseg;
            0.5 * x[seg * nperseg + j]
        })
        .collect();
    let opts = WelchOptions::scipy(1000.0, nperseg)
        .with_window(WindowKind::Boxcar, Symmetry::Periodic)
        .with_noverlap(0)
        .with_detrend(Detrend::None);
    let frf = spectral::estimate_frf(&x, &y, &opts).unwrap();
    let gain = frf.gain();
    let phase = spectral::unwrap_phase(&frf.phase());
    for (k, f) in frf.freqs.iter().enumerate() {
        assert!((gain[k] - 0.5).abs() < 1e-12, "gain at {f} Hz: {}", gain[k]);
        let expected = -std::f64::consts::TAU * f / 1000.0;
        assert!((phase[k] - expected).abs() < 1e-9, "phase at {f} Hz");
        assert!((frf.coherence[k] - 1.0).abs() < 1e-9);
        assert!((frf.h2[k] - frf.h1[k]).norm() < 1e-12);
    }
    let db = spectral::gain_db(&frf.h1);
    assert!((db[10] - 20.0 * 0.5f64.log10()).abs() < 1e-10);
}

// ------------------------------------------------------------ the estimate command

fn estimate_fixture() -> &'static Value {
    static DATA: OnceLock<Value> = OnceLock::new();
    DATA.get_or_init(|| {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/fixtures/spectral/estimate_ref.json"
        );
        serde_json::from_str(&std::fs::read_to_string(path).expect("fixture file"))
            .expect("fixture JSON")
    })
}

const SIGNALS_NPY: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/fixtures/spectral/estimate_signals.npy"
);

/// The fixture's signals as a CSV file with named columns (written with Rust's shortest
/// round-trip formatting, so it reads back to the same bits).
fn signals_csv(dir: &std::path::Path) -> std::path::PathBuf {
    let ts = frfsweep::io::load(SIGNALS_NPY).unwrap();
    let names: Vec<String> = estimate_fixture()["columns"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().to_string())
        .collect();
    let p = dir.join("signals.csv");
    frfsweep::io::write_csv_atomic(&p, &names, ts.columns()).unwrap();
    p
}

/// `frfsweep estimate` with each case's flags, the written arrays against scipy.
///
/// Norm: per bin `|ours - scipy| / max(|scipy|, 1e-6 max_bins |scipy|)` (as `err` above), on
/// the complex H1 rebuilt from `h1_gain` and `h1_phase`, on `h2_gain` and on `coherence`; bins
/// NaN in scipy must be NaN in ours; for the columns far from zero with a detrend the
/// reference is scipy's estimate of exactly detrended segments (rational arithmetic), since
/// scipy's own detrend is up to 3.7e-9 off it there; a bin where scipy's Pxx or Pyy is below 1e-20 of its
/// maximum (rounding noise: at most one, the DC bin of a constant-detrended boxcar segment) is
/// not compared. Required: every case within 1e-9. The resolved options
/// in the manifest must equal the ones the fixture derives from the flags.
#[test]
fn estimate_command_matches_scipy_in_every_case() {
    let fx = estimate_fixture();
    let dir = tempfile::tempdir().unwrap();
    let csv = signals_csv(dir.path());
    let columns: Vec<&str> = fx["columns"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    let fs = fx["fs"].as_f64().unwrap().to_string();
    let cases = fx["cases"].as_array().unwrap();
    assert!(cases.len() >= 40, "{} cases", cases.len());
    let mut worst: (f64, String) = (0.0, String::new());
    // Every case is run; the failures are collected and reported together.
    let mut failures: Vec<String> = Vec::new();
    for (i, c) in cases.iter().enumerate() {
        let name = c["name"].as_str().unwrap();
        let is_csv = c["fmt"] == "csv";
        let col = |n: &str| -> String {
            if is_csv {
                n.to_string()
            } else {
                columns.iter().position(|c| *c == n).unwrap().to_string()
            }
        };
        let out = dir.path().join(format!("case{i}"));
        let mut args: Vec<String> = vec![
            "estimate".into(),
            "--input".into(),
            if is_csv {
                csv.display().to_string()
            } else {
                SIGNALS_NPY.into()
            },
            "--input-column".into(),
            col(c["x"].as_str().unwrap()),
            "--out".into(),
            out.display().to_string(),
            "--formats".into(),
            "none".into(),
        ];
        let ys: Vec<&str> = c["y"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_str().unwrap())
            .collect();
        for y in &ys {
            args.push("--output-column".into());
            args.push(col(y));
        }
        let mut has_fs = false;
        for a in c["args"].as_array().unwrap() {
            let k = a[0].as_str().unwrap();
            has_fs |= k == "--fs";
            args.push(k.into());
            if let Some(v) = a[1].as_str() {
                args.push(v.into());
            }
        }
        if !has_fs {
            args.push("--fs".into());
            args.push(fs.clone());
        }
        let r = std::process::Command::new(env!("CARGO_BIN_EXE_frfsweep"))
            .args(&args)
            .output()
            .unwrap();
        assert!(
            r.status.success(),
            "{name}: {args:?}: {}",
            String::from_utf8_lossy(&r.stderr)
        );
        let m: Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap())
                .unwrap();
        assert_eq!(m["status"], "complete");
        let want = &c["resolved"];
        let w = &m["welch"];
        for k in [
            "nperseg",
            "noverlap",
            "nfft",
            "n_segments",
            "window",
            "detrend",
        ] {
            if w[k] != want[k] {
                failures.push(format!("{name}: {k} {} instead of {}", w[k], want[k]));
            }
        }
        let sym = if want["sym"].as_bool().unwrap() {
            "symmetric"
        } else {
            "periodic"
        };
        if w["symmetry"] != sym {
            failures.push(format!(
                "{name}: symmetry {} instead of {sym}",
                w["symmetry"]
            ));
        }
        let read = |f: String| frfsweep::output::npy::read_f64(&out.join(f)).unwrap().1;
        let freqs = read("frequency.npy".into());
        let ref_f = vf(&c["freqs"]);
        if freqs.len() != ref_f.len() {
            failures.push(format!(
                "{name}: {} bins instead of {}",
                freqs.len(),
                ref_f.len()
            ));
            continue;
        }
        for (a, b) in freqs.iter().zip(&ref_f) {
            assert!(
                (a - b).abs() <= 1e-15 * b.abs().max(1.0),
                "{name}: f {a} {b}"
            );
        }
        for (k, o) in c["outputs"].as_array().unwrap().iter().enumerate() {
            let stem = if is_csv {
                ys[k].to_string()
            } else {
                col(ys[k])
            };
            let g = read(format!("h1_gain_{stem}.npy"));
            let p = read(format!("h1_phase_{stem}.npy"));
            let h1: Vec<Complex64> = g
                .iter()
                .zip(&p)
                .map(|(g, p)| Complex64::from_polar(*g, *p))
                .collect();
            // Bins where scipy's Pxx or Pyy is rounding noise (below 1e-20 of its maximum: the
            // DC bin of a constant-detrended boxcar segment) hold noise / noise: not compared.
            let (pxx, pyy) = (vf(&c["pxx"]), vf(&o["pyy"]));
            let max = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(*x));
            let (mx, my) = (max(&pxx), max(&pyy));
            let keep: Vec<bool> = pxx
                .iter()
                .zip(&pyy)
                .map(|(a, b)| *a > 1e-20 * mx && *b > 1e-20 * my)
                .collect();
            let dropped = keep.iter().filter(|k| !**k).count();
            assert!(dropped <= 1, "{name}: {dropped} noise bins");
            let pick_c = |v: &[Complex64]| -> Vec<Complex64> {
                v.iter().zip(&keep).filter(|p| *p.1).map(|p| *p.0).collect()
            };
            let pick = |v: &[f64]| -> Vec<f64> {
                v.iter().zip(&keep).filter(|p| *p.1).map(|p| *p.0).collect()
            };
            // Far from zero (the offset columns, with a detrend) the reference is the
            // estimate of exactly detrended segments: scipy's own detrend is off by up to
            // 3.7e-9 there (recorded by the fixture; ours against scipy is printed).
            let exact = o.get("exact");
            let r = exact.unwrap_or(o);
            if exact.is_some() {
                let h1s: Vec<Complex64> = vc(&o["h1"]);
                eprintln!(
                    "{name} {}: ours vs scipy {:.2e}, scipy vs exact detrend {:.2e}",
                    ys[k],
                    err_nan(&pick_c(&h1), &pick_c(&h1s)),
                    o["scipy_vs_exact_h1"].as_f64().unwrap()
                );
            }
            let o = r;
            let want_h1 = vc(&o["h1"]);
            let checks = [
                ("h1", err_nan(&pick_c(&h1), &pick_c(&want_h1))),
                (
                    "h2_gain",
                    err_nan_r(
                        &pick(&read(format!("h2_gain_{stem}.npy"))),
                        &pick(&vf(&o["h2_gain"])),
                    ),
                ),
                (
                    "coherence",
                    err_nan_r(
                        &pick(&read(format!("coherence_{stem}.npy"))),
                        &pick(&vf(&o["coherence"])),
                    ),
                ),
            ];
            for (q, e) in checks {
                if e.is_nan() || e > 1e-9 {
                    failures.push(format!("{name} {} {q}: {e:e}", ys[k]));
                }
                if e > worst.0 {
                    worst = (e, format!("{name} {} {q}", ys[k]));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    eprintln!(
        "estimate vs scipy, {} cases: worst {:.2e} ({})",
        cases.len(),
        worst.0,
        worst.1
    );
}

/// [`err_c`] where NaN bins of the reference must be NaN in ours (and are skipped).
fn err_nan(ours: &[Complex64], theirs: &[Complex64]) -> f64 {
    assert_eq!(ours.len(), theirs.len());
    let bad = |v: &Complex64| !(v.re.is_finite() && v.im.is_finite());
    for (a, b) in ours.iter().zip(theirs) {
        assert_eq!(bad(a), bad(b), "non-finite bins differ: {a} vs {b}");
    }
    let keep = |v: &[Complex64]| v.iter().filter(|c| !bad(c)).copied().collect::<Vec<_>>();
    let (a, b) = (keep(ours), keep(theirs));
    if b.is_empty() {
        return 0.0;
    }
    err_c(&a, &b)
}

fn err_nan_r(ours: &[f64], theirs: &[f64]) -> f64 {
    let c = |v: &[f64]| {
        v.iter()
            .map(|&r| Complex64::new(r, 0.0))
            .collect::<Vec<_>>()
    };
    err_nan(&c(ours), &c(theirs))
}

/// The detrend of segments far from zero (offset 1e5 times the noise, and a ramp on it)
/// against the exactly detrended segment (rational arithmetic in the fixture script):
/// within 1e-14 of the largest residual. A one-pass mean is off by ~1e-10 here, scipy by up
/// to 2e-11 (printed).
#[test]
fn detrend_is_exact_at_large_offsets() {
    for d in estimate_fixture()["detrend_exact"].as_array().unwrap() {
        let kind = match d["kind"].as_str().unwrap() {
            "constant" => Detrend::Constant,
            _ => Detrend::Linear,
        };
        // The input from the .npy (exact bits: JSON numbers may parse 1 ulp off).
        let ts = frfsweep::io::load(SIGNALS_NPY).unwrap();
        let col = estimate_fixture()["columns"]
            .as_array()
            .unwrap()
            .iter()
            .position(|c| *c == d["column"])
            .unwrap();
        let rows = |i: usize| d["rows"][i].as_u64().unwrap() as usize;
        let mut ours = ts.columns()[col][rows(0)..rows(1)].to_vec();
        detrend_in_place(&mut ours, kind);
        let exact = vf(&d["exact"]);
        let scale = exact.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let e = ours
            .iter()
            .zip(&exact)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
            / scale;
        eprintln!(
            "detrend {} of {}: ours {e:.2e}, scipy {:.2e} (max |error| / max |residual|)",
            d["kind"],
            d["column"],
            d["scipy_error"].as_f64().unwrap()
        );
        assert!(e <= 1e-14, "{} {}: {e:e}", d["column"], d["kind"]);
    }
}
