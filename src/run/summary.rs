//! The result numbers of a run, as the manifest's `results` object (and so the report's
//! tables): per response and FRF curve the resonances (local maxima of the gain: frequency in
//! Hz, gain in the response's FRF unit), and the lift-off and bump-stop shares of the time.
//!
//! A curve is one Welch H1 estimate (a chirp variant) or, for stepped sines, the variants that
//! differ only in `excitation.frequency`. At most [`MAX_CURVES`] curves per response are listed
//! (evenly spread over the others); a resonance is one of the two largest interior local maxima
//! of the gain, `|H(f_j)| >= |H(f_j±1)|`.

use super::SweepResults;
use crate::sweep::SweepFile;
use serde_json::{json, Value};

/// Curves listed per response, at most.
pub const MAX_CURVES: usize = 6;

/// The two largest interior local maxima of `gain` over `freqs`, in frequency order.
pub fn resonances(freqs: &[f64], gain: &[f64]) -> Vec<(f64, f64)> {
    let mut peaks: Vec<(f64, f64)> = (1..gain.len().saturating_sub(1))
        .filter(|&j| {
            gain[j].is_finite() && gain[j] >= gain[j - 1] && gain[j] >= gain[j + 1] && gain[j] > 0.0
        })
        .map(|j| (freqs[j], gain[j]))
        .collect();
    peaks.sort_by(|a, b| b.1.total_cmp(&a.1));
    peaks.truncate(2);
    peaks.sort_by(|a, b| a.0.total_cmp(&b.0));
    peaks
}

fn spread(len: usize, n: usize) -> Vec<usize> {
    if len <= n {
        return (0..len).collect();
    }
    (0..n).map(|k| k * (len - 1) / (n - 1)).collect()
}

/// The FRF curves of the run: label, frequencies (Hz), gain per response.
fn curves(file: &SweepFile, res: &SweepResults) -> Vec<(String, Vec<f64>, Vec<Vec<f64>>)> {
    let nr = res.responses.len();
    let label = |i: usize, skip: Option<usize>| -> String {
        let p = file.parameters(i);
        let parts: Vec<String> = file
            .axes
            .iter()
            .zip(p)
            .enumerate()
            .filter(|(k, _)| Some(*k) != skip)
            .map(|(_, (a, v))| super::names::assignment(&a.parameter, v))
            .collect();
        if parts.is_empty() {
            "the run".into()
        } else {
            parts.join(", ")
        }
    };
    let mut out = vec![];
    if res.variants.iter().any(|v| v.spectra.is_some()) {
        for (i, v) in res.variants.iter().enumerate() {
            if let Some(s) = &v.spectra {
                let g = (0..nr)
                    .map(|k| s.h1[k].iter().map(|h| h.norm()).collect())
                    .collect();
                out.push((label(i, None), s.freqs.clone(), g));
            }
        }
        return out;
    }
    let Some(fa) = file
        .axes
        .iter()
        .position(|a| a.parameter == "excitation.frequency")
    else {
        return out;
    };
    // group the variants by their other coordinates, in index order
    let mut groups: Vec<(Vec<u64>, Vec<usize>)> = vec![];
    for i in 0..res.variants.len() {
        if res.variants[i].frf.is_empty() {
            continue;
        }
        let key: Vec<u64> = file
            .parameters(i)
            .iter()
            .enumerate()
            .filter(|(k, _)| *k != fa)
            .map(|(_, v)| v.to_bits())
            .collect();
        match groups.iter_mut().find(|g| g.0 == key) {
            Some(g) => g.1.push(i),
            None => groups.push((key, vec![i])),
        }
    }
    for (_, mut idx) in groups {
        let f = |i: usize| file.parameters(i)[fa];
        idx.sort_by(|&a, &b| f(a).total_cmp(&f(b)));
        let freqs = idx.iter().map(|&i| f(i)).collect();
        let g = (0..nr)
            .map(|k| idx.iter().map(|&i| res.variants[i].frf[k].norm()).collect())
            .collect();
        out.push((label(idx[0], Some(fa)), freqs, g));
    }
    out
}

/// The manifest's `results` object.
pub fn results(file: &SweepFile, res: &SweepResults) -> Value {
    let cs = curves(file, res);
    let pick = spread(cs.len(), MAX_CURVES);
    let mut resonance = vec![];
    for (k, r) in res.responses.iter().enumerate() {
        for &c in &pick {
            let (label, freqs, g) = &cs[c];
            let peaks = resonances(freqs, &g[k]);
            resonance.push(json!({
                "response": r.name(),
                "frf_unit": r.frf_unit(),
                "curve": label,
                "peaks": peaks.iter().map(|(f, g)| json!({"frequency_hz": f, "gain": g})).collect::<Vec<_>>(),
            }));
        }
    }
    let share = |x: &dyn Fn(&super::VariantMetrics) -> f64| {
        let v: Vec<f64> = res
            .variants
            .iter()
            .map(x)
            .filter(|x| x.is_finite())
            .collect();
        let n = v.len().max(1) as f64;
        json!({
            "mean_fraction_of_time": v.iter().sum::<f64>() / n,
            "max_fraction_of_time": v.iter().copied().fold(0.0, f64::max),
            "variants_with_any": v.iter().filter(|&&x| x > 0.0).count(),
            "variants": res.variants.len(),
        })
    };
    json!({
        "curves": cs.len(),
        "curves_listed": pick.len(),
        "resonances": resonance,
        "lift_off": share(&|v| v.lift_off_fraction),
        "bump_stop": share(&|v| v.bump_stop_fraction),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resonances_are_the_two_largest_local_maxima() {
        let f = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0];
        let g = [1.0, 3.0, 1.0, 2.0, 1.5, 5.0, 4.0];
        assert_eq!(resonances(&f, &g), vec![(2.0, 3.0), (6.0, 5.0)]);
        assert!(resonances(&f[..2], &g[..2]).is_empty());
    }
}
