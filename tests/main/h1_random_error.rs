//! The random-error band of Welch H1 checked by Monte Carlo: `frfsweep estimate` on 60
//! independent noisy records of a known filter; the empirical relative spread of `|H1|` per bin
//! must match the reported `h1_random_error` (Bendat and Piersol's formula with Welch's
//! equivalent number of averages for 50 % overlapped Hann segments).

use crate::common;
use common::ReplaceOnce;

use frfsweep::commands::estimate::{self, EstimateOptions};
use frfsweep::spectral::{WelchRequest, WindowKind};
use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A standard normal draw (Box-Muller).
fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u = |r: &mut ChaCha8Rng| ((r.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
    let (a, b) = (u(rng), u(rng));
    (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
}

#[test]
fn empirical_spread_of_h1_matches_the_reported_random_error() {
    let dir = std::env::temp_dir().join(format!("frfsweep-h1-random-error-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let (n, fs, records) = (8192usize, 1000.0, 60);
    // a resonator y_n = x_n + 1.6 y_{n-1} - 0.8 y_{n-2} (pole radius 0.894), then white output
    // noise of std 2: the coherence spans about 0.2-0.99 over the bins
    let mut gains: Vec<Vec<f64>> = vec![];
    let mut reported: Vec<Vec<f64>> = vec![];
    for r in 0..records {
        let mut rng = ChaCha8Rng::seed_from_u64(1000 + r as u64);
        let x: Vec<f64> = (0..n).map(|_| normal(&mut rng)).collect();
        let mut y = vec![0.0; n];
        for i in 0..n {
            let y1 = if i >= 1 { y[i - 1] } else { 0.0 };
            let y2 = if i >= 2 { y[i - 2] } else { 0.0 };
            y[i] = x[i] + 1.6 * y1 - 0.8 * y2;
        }
        let noisy: Vec<f64> = y.iter().map(|v| v + 2.0 * normal(&mut rng)).collect();
        let csv = dir.join(format!("record{r}.csv"));
        let mut text = String::from("x,y\n");
        for i in 0..n {
            text.push_str(&format!("{:e},{:e}\n", x[i], noisy[i]));
        }
        std::fs::write(&csv, text).unwrap();
        let e = estimate::run(&EstimateOptions {
            input: csv,
            input_column: "x".into(),
            output_columns: vec!["y".into()],
            fs,
            welch: WelchRequest {
                segment_length: Some(256),
                overlap: Some(0.5),
                window: Some(WindowKind::Hann),
                ..Default::default()
            },
            out: dir.join(format!("out{r}")),
            formats: vec![],
            overwrite: true,
        })
        .unwrap();
        assert!(e.files.iter().any(|f| f == "h1_random_error_y.npy"));
        gains.push(e.frfs[0].gain());
        reported.push(e.h1_random_error[0].clone());
    }
    let bins = gains[0].len();
    let mut ratios = vec![];
    // skip DC and Nyquist (real-valued bins have other statistics)
    for j in 1..bins - 1 {
        let m = gains.iter().map(|g| g[j]).sum::<f64>() / records as f64;
        let var = gains.iter().map(|g| (g[j] - m).powi(2)).sum::<f64>() / (records as f64 - 1.0);
        let empirical = var.sqrt() / m;
        let predicted = reported.iter().map(|e| e[j]).sum::<f64>() / records as f64;
        ratios.push(empirical / predicted);
    }
    ratios.sort_by(f64::total_cmp);
    let median = ratios[ratios.len() / 2];
    eprintln!(
        "empirical / reported random error of |H1| over {} bins: median {median:.3}, quartiles {:.3} {:.3}",
        ratios.len(),
        ratios[ratios.len() / 4],
        ratios[3 * ratios.len() / 4]
    );
    assert!((0.75..=1.33).contains(&median), "median ratio {median}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The manifest of a Welch run reports the resolution bias at each resonance against the random
/// error: the paper's chirp at 0.025 Hz Hann resolution (B_e = 0.0375 Hz) on the linear car,
/// whose body mode (1.4 Hz, ζ 0.27) has a 0.78 Hz half-power band: bias -(0.0375/0.78)²/3.
#[test]
fn resolution_bias_at_the_resonances_is_reported() {
    let file = frfsweep::sweep::SweepFile::load(std::path::Path::new(
        "sweeps/paper-linear-validation.toml",
    ))
    .unwrap();
    let text = file
        .source
        .text
        .replace_once("time_scale = 1.0", "time_scale = 0.25");
    let file = frfsweep::sweep::SweepFile::parse("quarter", &text).unwrap();
    let opts = frfsweep::run::RunOptions {
        quiet: true,
        ..Default::default()
    };
    let res = frfsweep::run::simulate(&file, &opts).unwrap();
    let b = frfsweep::run::error_bands::resolution_bias(&res).unwrap();
    assert_eq!(b.len(), 2);
    let body = &b[0];
    let lin = frfsweep::analytic::LinearQuarterCar::from_car(&res.plans[0].car).unwrap();
    let m = frfsweep::analytic::natural_modes(&lin)[0];
    let want = -(0.0375f64 / (2.0 * m.damping_ratio * m.undamped_freq_hz)).powi(2) / 3.0;
    eprintln!("{b:?}");
    assert!((body.resolution_bias - want).abs() < 1e-6 * want.abs());
    assert!(body.random_error.is_finite() && body.random_error >= 0.0);
    assert_eq!(
        body.bias_exceeds_random_error,
        body.resolution_bias.abs() > body.random_error
    );
}
