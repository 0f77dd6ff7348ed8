// scratch: not committed. Gain of sprung displacement at several output rates vs every step.
use frfsweep::engine::block::BlockEngine;
use frfsweep::engine::{Engine, Precision};
use frfsweep::sweep::SweepFile;
fn gains(text: &str, rate: f64) -> Vec<f64> {
    let t = text.replace("output_rate = 1000.0", &format!("output_rate = {rate:.1}"));
    let file = SweepFile::parse("x", &t).unwrap();
    let jobs: Vec<_> = (0..file.len())
        .map(|i| file.plan(i).unwrap().job(false).unwrap())
        .collect();
    let res = BlockEngine::new(Precision::F64).run(&jobs).unwrap();
    res.iter()
        .map(|r| {
            let f = r.observers.harmonic.as_ref().unwrap().solve().unwrap();
            (f[1].harmonics[0] / f[0].harmonics[0]).norm()
        })
        .collect()
}
fn main() {
    let text = std::fs::read_to_string("sweeps/bench-bilinear-map.toml").unwrap();
    let full = gains(&text, 4000.0);
    for &r in &[2000.0, 1000.0, 800.0, 500.0, 400.0, 250.0] {
        let g = gains(&text, r);
        let worst = g
            .iter()
            .zip(&full)
            .map(|(a, b)| ((a - b) / b).abs())
            .fold(0.0f64, f64::max);
        let rms = (g
            .iter()
            .zip(&full)
            .map(|(a, b)| ((a - b) / b).powi(2))
            .sum::<f64>()
            / g.len() as f64)
            .sqrt();
        let i = g
            .iter()
            .zip(&full)
            .enumerate()
            .max_by(|x, y| {
                ((x.1 .0 - x.1 .1) / x.1 .1)
                    .abs()
                    .total_cmp(&((y.1 .0 - y.1 .1) / y.1 .1).abs())
            })
            .unwrap()
            .0;
        println!("{r} Hz: worst rel diff vs every step {worst:.3e} (cell {i}, gain {:.5}), rms {rms:.3e}", full[i]);
    }
}
