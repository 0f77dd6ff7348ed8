//! Linear chirps and their sums: the paper's three-part chirp and the EUSAMA sweep.
//!
//! A segment active on `[t_0, t_1]` sweeps linearly from `f_0` to `f_1`:
//!
//! ```text
//! τ = t - t_0,  T = t_1 - t_0,  φ(τ) = 2π (f_0 τ + (f_1 - f_0) τ² / (2T))
//! z(t) = A w(τ) sin φ(τ),  ż(t) = A (w'(τ) sin φ + w(τ) φ'(τ) cos φ),  φ' = 2π (f_0 + (f_1 - f_0) τ / T)
//! ```
//!
//! with an optional raised-cosine taper `w` of length `T_w` at both ends (w = 1 in between), so
//! that a segment can start and stop without a step in displacement. Outside `[t_0, t_1]` the
//! segment is zero.

use crate::model::Road;
use std::f64::consts::{PI, TAU};

/// One linear chirp segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChirpSegment {
    /// Amplitude `A` (m).
    pub amplitude: f64,
    /// Start time `t_0` (s).
    pub start_time: f64,
    /// End time `t_1` (s).
    pub end_time: f64,
    /// Frequency at the start (Hz).
    pub start_frequency: f64,
    /// Frequency at the end (Hz).
    pub end_frequency: f64,
    /// Raised-cosine taper length at both ends (s); 0 for none.
    pub taper: f64,
}

impl ChirpSegment {
    /// Instantaneous frequency (Hz) at `t` (s) inside the segment.
    pub fn frequency_at(&self, t: f64) -> f64 {
        let tau = (t - self.start_time).clamp(0.0, self.end_time - self.start_time);
        self.start_frequency
            + (self.end_frequency - self.start_frequency) * tau / (self.end_time - self.start_time)
    }

    /// Displacement (m) and velocity (m/s) at `t` (s).
    #[inline]
    pub fn eval(&self, t: f64) -> Road<f64> {
        if t < self.start_time || t > self.end_time {
            return Road { z: 0.0, v: 0.0 };
        }
        let tau = t - self.start_time;
        let dur = self.end_time - self.start_time;
        let rate = (self.end_frequency - self.start_frequency) / dur;
        // Phase in cycles, reduced before scaling by 2π to keep precision at large τ.
        let cycles = self.start_frequency * tau + 0.5 * rate * tau * tau;
        let ang = TAU * (cycles - cycles.floor());
        let dang = TAU * (self.start_frequency + rate * tau);
        let (s, c) = ang.sin_cos();
        let (w, dw) = taper(tau, dur, self.taper);
        Road {
            z: self.amplitude * w * s,
            v: self.amplitude * (dw * s + w * dang * c),
        }
    }
}

/// Raised-cosine taper value and derivative (1/s) at `tau` in a segment of length `dur`.
fn taper(tau: f64, dur: f64, len: f64) -> (f64, f64) {
    if len <= 0.0 {
        return (1.0, 0.0);
    }
    let edge = if tau < len {
        tau
    } else if tau > dur - len {
        dur - tau
    } else {
        return (1.0, 0.0);
    };
    let sign = if tau < len { 1.0 } else { -1.0 };
    let a = PI * edge / len;
    (0.5 * (1.0 - a.cos()), sign * 0.5 * PI / len * a.sin())
}

/// A sum of chirp segments.
#[derive(Debug, Clone, PartialEq)]
pub struct CompositeChirp {
    /// The segments, summed.
    pub segments: Vec<ChirpSegment>,
}

impl CompositeChirp {
    /// A single linear chirp from `f0` to `f1` (Hz) over `[0, duration]` (s), amplitude (m).
    pub fn linear(amplitude: f64, f0: f64, f1: f64, duration: f64) -> Self {
        Self {
            segments: vec![ChirpSegment {
                amplitude,
                start_time: 0.0,
                end_time: duration,
                start_frequency: f0,
                end_frequency: f1,
                taper: 0.0,
            }],
        }
    }

    /// The paper's three-part chirp (Sec. 7.2): 0-3 Hz over 0-300 s; 3-10 Hz and 10-35 Hz
    /// together over 300-580 s; every part with amplitude `amplitude` (m). `time_scale` shrinks
    /// the times (1 for the paper's 580 s) to make short test signals of the same shape.
    pub fn paper(amplitude: f64, time_scale: f64) -> Self {
        let seg = |t0: f64, t1: f64, f0: f64, f1: f64| ChirpSegment {
            amplitude,
            start_time: t0 * time_scale,
            end_time: t1 * time_scale,
            start_frequency: f0,
            end_frequency: f1,
            taper: 0.0,
        };
        Self {
            segments: vec![
                seg(0.0, 300.0, 0.0, 3.0),
                seg(300.0, 580.0, 3.0, 10.0),
                seg(300.0, 580.0, 10.0, 35.0),
            ],
        }
    }

    /// The paper's three parts one after another: 0-3 Hz over 0-300 s, 3-10 Hz over 300-440 s,
    /// 10-35 Hz over 440-580 s (times scaled by `time_scale`), each with amplitude `amplitude`
    /// (m). The same duration and frequencies as [`CompositeChirp::paper`], but never two
    /// parts at once, so the road has one amplitude at every frequency.
    pub fn paper_sequential(amplitude: f64, time_scale: f64) -> Self {
        let mut c = Self::paper(amplitude, time_scale);
        c.segments[1].end_time = 440.0 * time_scale;
        c.segments[2].start_time = 440.0 * time_scale;
        c
    }

    /// The EUSAMA test excitation: 3 mm plate amplitude swept linearly between 0 and 25 Hz over
    /// `duration` (s), upward or (`run_down`) from 25 Hz down as a test stand's motor runs down.
    pub fn eusama(amplitude: f64, duration: f64, run_down: bool) -> Self {
        let (f0, f1) = if run_down { (25.0, 0.0) } else { (0.0, 25.0) };
        Self::linear(amplitude, f0, f1, duration)
    }

    /// Displacement (m) and velocity (m/s) at `t` (s).
    #[inline]
    pub fn eval(&self, t: f64) -> Road<f64> {
        let mut r = Road { z: 0.0, v: 0.0 };
        for s in &self.segments {
            let p = s.eval(t);
            r.z += p.z;
            r.v += p.v;
        }
        r
    }

    /// End of the last segment (s).
    pub fn duration(&self) -> f64 {
        self.segments.iter().map(|s| s.end_time).fold(0.0, f64::max)
    }

    /// Largest frequency of any segment (Hz).
    pub fn max_frequency(&self) -> f64 {
        self.segments
            .iter()
            .map(|s| s.start_frequency.max(s.end_frequency))
            .fold(0.0, f64::max)
    }

    /// Sum of the segment amplitudes (m): a bound on the displacement.
    pub fn max_amplitude(&self) -> f64 {
        self.segments.iter().map(|s| s.amplitude).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn velocity_is_the_derivative_with_taper() {
        let c = ChirpSegment {
            amplitude: 0.01,
            start_time: 1.0,
            end_time: 101.0,
            start_frequency: 0.5,
            end_frequency: 20.0,
            taper: 2.0,
        };
        for &t in &[1.5, 2.7, 50.0, 100.2] {
            let h = 1e-6;
            let fd = (c.eval(t + h).z - c.eval(t - h).z) / (2.0 * h);
            assert!(
                (c.eval(t).v - fd).abs() < 1e-6,
                "t {t}: {} vs {fd}",
                c.eval(t).v
            );
        }
        assert_eq!(c.eval(0.5).z, 0.0);
        assert!(c.eval(1.0).z.abs() < 1e-15);
    }

    #[test]
    fn sequential_paper_chirp_drives_one_part_at_a_time() {
        let (a, scale) = (0.004, 0.5);
        let p = CompositeChirp::paper(a, scale);
        let q = CompositeChirp::paper_sequential(a, scale);
        assert_eq!(q.duration(), p.duration());
        assert_eq!(q.max_frequency(), p.max_frequency());
        // exactly one part active at every time inside the chirp, and the road bounded by one
        // part's amplitude (the paper's two parts reach 2a together)
        let mut peak: f64 = 0.0;
        for k in 1..58_000 {
            let t = k as f64 * 0.01 * scale;
            let active = q
                .segments
                .iter()
                .filter(|s| s.start_time <= t && t < s.end_time)
                .count();
            assert_eq!(active, 1, "t = {t}");
            peak = peak.max(q.eval(t).z.abs());
        }
        assert!(peak <= a * (1.0 + 1e-12), "{peak}");
        assert!(peak > 0.99 * a, "{peak}");
        // the parts meet in frequency: 3 Hz at 300 s, 10 Hz at 440 s (scaled)
        assert!((q.segments[1].frequency_at(440.0 * scale - 1e-9) - 10.0).abs() < 1e-6);
        assert!((q.segments[2].frequency_at(440.0 * scale) - 10.0).abs() < 1e-12);
    }

    #[test]
    fn phase_has_no_drift_at_600_s() {
        // At the end of the paper's 10-35 Hz part the phase is 2π·(10·280 + 25·280/2) = 2π·6300.
        let p = CompositeChirp::paper(0.01, 1.0);
        let s = &p.segments[2];
        let r = s.eval(580.0);
        assert!(r.z.abs() < 1e-12, "{}", r.z);
        assert!((r.v - 0.01 * TAU * 35.0).abs() < 1e-9);
    }
}
