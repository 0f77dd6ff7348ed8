//! Random-phase multisines (Pintelon and Schoukens, *System Identification: A Frequency Domain
//! Approach*, ch. 2-3): a periodic road of period `T = 1/Δf`,
//!
//! ```text
//! z(t) = Σ_{k ∈ K} A_k sin(2π k Δf t + φ_k),   φ_k ~ U[0, 2π) independently,
//! ```
//!
//! over the excited lines `K ⊂ {⌈f_lo/Δf⌉, …, ⌊f_hi/Δf⌋}` (every line, the odd or even ones, or
//! a random-odd grid: the odd lines less one chosen at random in each group of three). The
//! amplitude profile is flat (`A_k = A`) or falls as a road does (`A_k ∝ 1/f_k`, the
//! displacement of an ISO 8608 road of waviness 2 whose PSD falls as `f^-2`); either is scaled
//! so the road's RMS `sqrt(Σ A_k²/2)` is the requested amplitude (m).
//!
//! A realization is one draw of the phases: draw `r` takes stream `r` of the ChaCha8 generator
//! seeded by `seed`, so every realization is reproducible on every machine and the grid (which
//! depends on `seed` only) is the same for all of them. The road is a [`HarmonicSum`], run by
//! every engine as the ISO 8608 road is.

use super::HarmonicSum;
use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::TAU;

/// Which lines of the band are excited.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LineGrid {
    /// Every line.
    All,
    /// Odd multiples of the resolution (even nonlinear distortion falls between them).
    Odd,
    /// Even multiples of the resolution.
    Even,
    /// The odd lines less one chosen at random in each group of three consecutive ones: the
    /// empty odd lines show odd nonlinear distortion.
    RandomOdd,
}

impl LineGrid {
    /// Parses `all`, `odd`, `even`, `random-odd`.
    pub fn from_name(s: &str) -> Option<Self> {
        Some(match s {
            "all" => Self::All,
            "odd" => Self::Odd,
            "even" => Self::Even,
            "random-odd" => Self::RandomOdd,
            _ => return None,
        })
    }
}

/// The amplitude profile over the lines.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Profile {
    /// Equal amplitude on every line.
    Flat,
    /// `A_k ∝ 1/f_k`: the displacement spectrum of a road (PSD falling as `f^-2`).
    Road,
}

impl Profile {
    /// Parses `flat`, `road`.
    pub fn from_name(s: &str) -> Option<Self> {
        Some(match s {
            "flat" => Self::Flat,
            "road" => Self::Road,
            _ => return None,
        })
    }
}

/// A random-phase multisine road.
#[derive(Debug, Clone, PartialEq)]
pub struct Multisine {
    /// RMS road displacement (m).
    pub rms: f64,
    /// Frequency resolution `Δf` (Hz); the period is `1/Δf`.
    pub resolution: f64,
    /// Excited line numbers `k` (frequency `k Δf`).
    pub lines: Vec<u64>,
    /// Which phase draw this is.
    pub realization: u64,
    sum: HarmonicSum,
}

impl Multisine {
    /// A multisine of RMS `rms` (m) over `band` (Hz) at `resolution` (Hz), lines and profile as
    /// given, phases of realization `realization` of `seed`. No line in the band: no sines.
    pub fn new(
        rms: f64,
        band: (f64, f64),
        resolution: f64,
        grid: LineGrid,
        profile: Profile,
        seed: u64,
        realization: u64,
    ) -> Self {
        let lo = ((band.0 / resolution) - 1e-9).ceil().max(1.0) as u64;
        let hi = ((band.1 / resolution) + 1e-9).floor() as u64;
        let mut grid_rng = ChaCha8Rng::seed_from_u64(seed);
        let mut lines: Vec<u64> = match grid {
            LineGrid::All => (lo..=hi).collect(),
            LineGrid::Odd => (lo..=hi).filter(|k| k % 2 == 1).collect(),
            LineGrid::Even => (lo..=hi).filter(|k| k % 2 == 0).collect(),
            LineGrid::RandomOdd => {
                let odd: Vec<u64> = (lo..=hi).filter(|k| k % 2 == 1).collect();
                let mut keep = vec![];
                for group in odd.chunks(3) {
                    let drop = if group.len() == 3 {
                        (grid_rng.next_u64() % 3) as usize
                    } else {
                        usize::MAX
                    };
                    keep.extend(
                        group
                            .iter()
                            .enumerate()
                            .filter(|&(i, _)| i != drop)
                            .map(|(_, &k)| k),
                    );
                }
                keep
            }
        };
        lines.sort_unstable();
        let shape: Vec<f64> = lines
            .iter()
            .map(|&k| match profile {
                Profile::Flat => 1.0,
                Profile::Road => 1.0 / (k as f64 * resolution),
            })
            .collect();
        let norm = (shape.iter().map(|a| 0.5 * a * a).sum::<f64>()).sqrt();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(realization);
        let phases: Vec<f64> = lines
            .iter()
            .map(|_| TAU * ((rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)))
            .collect();
        let amplitudes = shape.iter().map(|a| rms * a / norm).collect();
        let omegas = lines
            .iter()
            .map(|&k| TAU * (k as f64 * resolution))
            .collect();
        Self {
            rms,
            resolution,
            lines,
            realization,
            sum: HarmonicSum::new(amplitudes, omegas, phases),
        }
    }

    /// The period `1/Δf` (s).
    pub fn period(&self) -> f64 {
        1.0 / self.resolution
    }

    /// Frequencies of the excited lines (Hz).
    pub fn frequencies(&self) -> Vec<f64> {
        self.lines
            .iter()
            .map(|&k| k as f64 * self.resolution)
            .collect()
    }

    /// The road as a sum of sines.
    pub fn harmonics(&self) -> &HarmonicSum {
        &self.sum
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rms_grid_periodicity_and_realizations() {
        let m = Multisine::new(0.01, (0.5, 25.0), 0.05, LineGrid::All, Profile::Flat, 3, 0);
        assert_eq!(m.lines.len(), 491);
        assert_eq!((m.lines[0], *m.lines.last().unwrap()), (10, 500));
        assert!((m.harmonics().variance().sqrt() - 0.01).abs() < 1e-15);
        // periodic: the road one period on, at the end of a 3-period run, is the same
        let (t, p) = (3.217, m.period());
        for n in [1.0, 2.0] {
            let (a, b) = (m.harmonics().eval(t), m.harmonics().eval(t + n * p));
            assert!((a.z - b.z).abs() < 1e-14, "{} vs {}", a.z, b.z);
            assert!((a.v - b.v).abs() < 1e-11);
        }
        // the half-step table a CPU engine runs equals the exact sum over 60 s at 1e-13 m
        let table = m.harmonics().tabulate(1.25e-4, 480_001);
        for n in [0usize, 255, 256, 160_000, 320_001, 480_000] {
            let want = m.harmonics().eval(n as f64 * 1.25e-4);
            assert!((table.z[n] - want.z).abs() < 1e-13, "z at {n}");
            assert!((table.v[n] - want.v).abs() < 1e-10, "v at {n}");
        }
        // another realization: same lines and amplitudes, other phases
        let r = Multisine::new(0.01, (0.5, 25.0), 0.05, LineGrid::All, Profile::Flat, 3, 1);
        assert_eq!(r.lines, m.lines);
        assert_eq!(r.harmonics().components().0, m.harmonics().components().0);
        assert_ne!(r.harmonics().components().2, m.harmonics().components().2);
        // grids and the road profile
        let odd = Multisine::new(0.01, (1.0, 2.0), 0.1, LineGrid::Odd, Profile::Road, 3, 0);
        assert_eq!(odd.lines, vec![11, 13, 15, 17, 19]);
        let a = odd.harmonics().components().0;
        assert!((a[0] / a[4] - 19.0 / 11.0).abs() < 1e-12);
        let ro = Multisine::new(
            0.01,
            (0.1, 3.0),
            0.1,
            LineGrid::RandomOdd,
            Profile::Flat,
            3,
            0,
        );
        // 15 odd lines in 5 groups of three, one dropped from each
        assert_eq!(ro.lines.len(), 10);
        assert!(ro.lines.iter().all(|k| k % 2 == 1));
    }
}
