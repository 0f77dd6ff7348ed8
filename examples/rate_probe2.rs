// scratch: not committed. Estimator's own sensitivity: K=1 vs K=5 fit, every step sampled.
use frfsweep::engine::block::BlockEngine;
use frfsweep::engine::{Engine, Precision};
use frfsweep::sweep::SweepFile;
fn gains(text: &str, rate: f64, k: usize) -> Vec<f64> {
    let t = text
        .replace("output_rate = 1000.0", &format!("output_rate = {rate:.1}"))
        .replace("harmonics = 1", &format!("harmonics = {k}"));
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
    let g1 = gains(&text, 4000.0, 1);
    let g5 = gains(&text, 4000.0, 5);
    let g1d = gains(&text, 1000.0, 1);
    let mut worst = 0.0f64;
    let mut ratio_min = f64::INFINITY;
    for i in 0..g1.len() {
        let leak = ((g1[i] - g5[i]) / g5[i]).abs();
        let dec = ((g1d[i] - g1[i]) / g1[i]).abs();
        worst = worst.max(leak);
        if dec > 1e-9 {
            ratio_min = ratio_min.min(leak / dec);
        }
    }
    println!("K=1 vs K=5 (every step): worst {worst:.3e}; min over cells of (K1-K5 leakage)/(1000 Hz - every step) = {ratio_min:.1}");
    println!(
        "cell 4058: leak {:.3e}, decimation {:.3e}",
        ((g1[4058] - g5[4058]) / g5[4058]).abs(),
        ((g1d[4058] - g1[4058]) / g1[4058]).abs()
    );
}
