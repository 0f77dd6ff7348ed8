//! Per-segment detrending, as `scipy.signal.detrend`.

/// What is removed from each segment before it is windowed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Detrend {
    /// Nothing (scipy `detrend=False`; MATLAB's `pwelch`/`tfestimate`).
    None,
    /// The mean, `x[n] - x̄` (scipy `'constant'`, its default).
    Constant,
    /// The least-squares straight line, `x[n] - (x̄ + b (n - n̄))` with
    /// `n̄ = (N-1)/2` and `b = Σ (n - n̄)(x[n] - x̄) / Σ (n - n̄)²`
    /// (scipy `'linear'`).
    Linear,
}

/// Remove the trend `kind` from `data` in place.
///
/// Units are those of `data`. A segment of one sample detrends to `0` for
/// [`Detrend::Constant`] and [`Detrend::Linear`].
pub fn detrend_in_place(data: &mut [f64], kind: Detrend) {
    let n = data.len();
    if n == 0 {
        return;
    }
    match kind {
        Detrend::None => {}
        Detrend::Constant => {
            let mean = data.iter().sum::<f64>() / n as f64;
            data.iter_mut().for_each(|v| *v -= mean);
        }
        Detrend::Linear => {
            let mean = data.iter().sum::<f64>() / n as f64;
            let tbar = (n as f64 - 1.0) * 0.5;
            let mut stt = 0.0;
            let mut sty = 0.0;
            for (i, &v) in data.iter().enumerate() {
                let t = i as f64 - tbar;
                stt += t * t;
                sty += t * (v - mean);
            }
            let slope = if stt > 0.0 { sty / stt } else { 0.0 };
            for (i, v) in data.iter_mut().enumerate() {
                *v -= mean + slope * (i as f64 - tbar);
            }
        }
    }
}
