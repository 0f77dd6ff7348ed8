//! The observers of a block, lane by lane: the same sums as [`crate::observe`], accumulated
//! over `N` lanes at once and handed back as ordinary [`Observers`].
//!
//! Per output sample and lane (masked lanes are left untouched):
//!
//! ```text
//! stats:    min_c, max_c, Σ y_c, Σ y_c²   (c over the 8 responses), counts of samples, lift-off
//!           (W + ΔF_t <= 0 with lift-off on) and bump contact (x > min(gap, hard limit))
//! harmonic: G_ij += φ_i φ_j (i <= j),  P_ic += φ_i y_c,  φ = [1, cos θ, sin θ, …, cos Kθ, sin Kθ]
//! ```
//!
//! with `cos kθ`, `sin kθ` by the same angle-addition recurrence the reference uses.
//!
//! The kernel only stores each sample's values ([`SAMPLED`] of them, in the lane type) into a
//! buffer of [`BUFFER`] samples; the buffer is then folded into the sums channel by channel,
//! so that one channel's accumulators stay in registers while the samples stream past. Every
//! channel is formed in f64 exactly as the reference forms it (the lane values widened, the
//! total tire force `W + ΔF_t` summed in f64), and every sum runs in sample order: the results
//! equal the reference's to rounding (the products here are fused). The projections on
//! `φ_0 = 1` of the responses are the statistics' sums (the reference adds `1.0 · y`, which is
//! `y`): they are not accumulated twice.

use super::lanes::{Real, Simd, Vx};
use super::road::Basis;
use crate::model::ResponseSample;
use crate::observe::{
    ChannelStats, FirstHarmonic, Histogram, Observer, Observers, SpectralObserver, Stats,
};

/// Responses per sample (as [`crate::model::Response::ALL`]).
pub const RESPONSES: usize = 8;
/// Channels per sample: the road, then the responses.
pub const CHANNELS: usize = RESPONSES + 1;
/// Samples buffered before they are folded into the sums.
pub const BUFFER: usize = 8;
/// Values the kernel stores per sample, in the lane type: road (m), `z_M` (m), `z_m` (m),
/// `z̈_M` (m/s²), `z̈_m` (m/s²), deflection (m), `ΔF_t` (N), damper force (N).
pub const SAMPLED: usize = 8;

/// The sample value and the wheel-load flag each channel is formed from: channel `c` is
/// `value[SOURCE[c]]`, plus `W` for the total tire force.
const SOURCE: [(usize, bool); CHANNELS] = [
    (0, false),
    (1, false),
    (2, false),
    (3, false),
    (4, false),
    (5, false),
    (6, false),
    (6, true),
    (7, false),
];

/// Deflection histograms of the lanes.
#[derive(Debug, Clone)]
pub struct LaneHistogram<const N: usize> {
    lo: [f64; N],
    hi: [f64; N],
    /// `counts[i][bin]`.
    counts: Vec<Vec<u64>>,
    under: [u64; N],
    over: [u64; N],
}

/// Harmonic sums of the lanes.
#[derive(Debug, Clone)]
pub struct LaneHarmonic<const N: usize> {
    frequency: [f64; N],
    harmonics: usize,
    /// Upper triangle of the Gram matrix, row-major (`i <= j`).
    gram: Vec<[f64; N]>,
    /// `proj[i * CHANNELS + c]`; for `i = 0` only the road (`c = 0`) is kept.
    proj: Vec<[f64; N]>,
    /// Basis rotation.
    pub basis: Basis<N>,
}

/// Samples waiting to be folded in.
#[derive(Debug, Clone)]
struct Buffer<E, const N: usize> {
    len: usize,
    /// `y[j][k]`: value `k` of sample `j`.
    y: Box<[[[E; N]; SAMPLED]; BUFFER]>,
    /// `phi[i - 1][j]`: `φ_i` of sample `j`.
    phi: Vec<[[f64; N]; BUFFER]>,
    /// Observing lanes (1) per sample; not written while every lane observes every buffered
    /// sample (`full`).
    mask: Box<[[u64; N]; BUFFER]>,
    /// Every lane observed every buffered sample.
    full: bool,
}

/// Everything the observers of `N` lanes accumulate.
#[derive(Debug, Clone)]
pub struct LaneObservers<E, const N: usize> {
    min: [[f64; N]; RESPONSES],
    max: [[f64; N]; RESPONSES],
    sum: [[f64; N]; RESPONSES],
    sum_sq: [[f64; N]; RESPONSES],
    /// Samples, lift-off samples and bump-contact samples (exact integers).
    counts: [[f64; N]; 3],
    /// Harmonic fit, when configured.
    pub harmonic: Option<LaneHarmonic<N>>,
    histogram: Option<LaneHistogram<N>>,
    buf: Buffer<E, N>,
    /// Tire may lift off (1).
    lift_off: [u64; N],
    /// Static wheel load `W` (N), widened to f64 as the reference widens it.
    wheel_load: [f64; N],
    /// Bump-contact threshold (m), widened to f64.
    contact: [f64; N],
    /// Responses whose statistics and projections are accumulated (the others stay NaN).
    active: [bool; RESPONSES],
    /// The sampled values ([`SAMPLED`]) some sum reads: the road, the deflection and the
    /// tire force always (the road's fit, the bump and lift-off counts), the others for the
    /// active responses, the histogram and the Welch observers. The kernel stores only these.
    pub need: [bool; SAMPLED],
    /// Samples (road, then the responses, in f64) waiting for lane `i`'s Welch observer, for
    /// the lanes that have one (`None` for the others). They stay here until the chunk they
    /// belong to is accepted ([`LaneObservers::drain_spectra`]): a replayed chunk replays them.
    pending: Vec<Option<Vec<[f64; CHANNELS]>>>,
}

/// What fixes the observers of `N` lanes.
pub struct ObserverSetup<const N: usize> {
    /// Harmonic fit at these frequencies (Hz) with this many harmonics.
    pub harmonic: Option<([f64; N], usize)>,
    /// Time between samples (s).
    pub interval: f64,
    /// Histograms: bins, lower and upper edges (m).
    pub histogram: Option<(usize, [f64; N], [f64; N])>,
    /// Tire may lift off (1).
    pub lift_off: [u64; N],
    /// Static wheel load (N), widened to f64.
    pub wheel_load: [f64; N],
    /// Bump-contact threshold (m), widened to f64.
    pub contact: [f64; N],
    /// Responses to accumulate (indexed like [`crate::model::Response::ALL`]).
    pub active: [bool; RESPONSES],
    /// Lanes with a Welch observer.
    pub spectral: [bool; N],
}

impl<E: Real, const N: usize> LaneObservers<E, N> {
    /// Fresh observers.
    pub fn new(s: ObserverSetup<N>) -> Self {
        let nb = s.harmonic.map(|(_, k)| 2 * k.max(1)).unwrap_or(0);
        let spectral = s.spectral.iter().any(|&on| on);
        let mut need = [spectral; SAMPLED];
        // road (harmonic fit of the road), deflection (bump counts, histogram), tire force
        // (lift-off counts)
        for k in [0, 5, 6] {
            need[k] = true;
        }
        for (c, &(k, _)) in SOURCE.iter().enumerate().skip(1) {
            need[k] |= s.active[c - 1];
        }
        Self {
            min: [[f64::INFINITY; N]; RESPONSES],
            max: [[f64::NEG_INFINITY; N]; RESPONSES],
            sum: [[0.0; N]; RESPONSES],
            sum_sq: [[0.0; N]; RESPONSES],
            counts: [[0.0; N]; 3],
            harmonic: s.harmonic.map(|(f, k)| {
                let k = k.max(1);
                let n = 2 * k + 1;
                LaneHarmonic {
                    frequency: f,
                    harmonics: k,
                    gram: vec![[0.0; N]; n * (n + 1) / 2],
                    proj: vec![[0.0; N]; n * CHANNELS],
                    basis: Basis::new(f, s.interval),
                }
            }),
            histogram: s.histogram.map(|(bins, lo, hi)| LaneHistogram {
                lo,
                hi,
                counts: vec![vec![0; bins]; N],
                under: [0; N],
                over: [0; N],
            }),
            buf: Buffer {
                len: 0,
                y: Box::new([[[E::ZERO; N]; SAMPLED]; BUFFER]),
                phi: vec![[[0.0; N]; BUFFER]; nb],
                mask: Box::new([[0; N]; BUFFER]),
                full: true,
            },
            lift_off: s.lift_off,
            wheel_load: s.wheel_load,
            contact: s.contact,
            active: s.active,
            need,
            pending: s.spectral.iter().map(|&on| on.then(Vec::new)).collect(),
        }
    }

    /// A sample no lane observes: only the harmonic basis advances.
    #[inline(always)]
    pub fn skip_sample<D: Simd<E = f64>>(&mut self) {
        if let Some(h) = &mut self.harmonic {
            h.basis.next::<D>();
        }
    }

    /// Where the kernel stores the values of the next sample (see [`SAMPLED`]).
    #[inline(always)]
    pub fn slot(&mut self) -> &mut [[E; N]; SAMPLED] {
        &mut self.buf.y[self.buf.len]
    }

    /// Takes the sample in [`LaneObservers::slot`] for the lanes of `m` (1; every lane when
    /// `None`): its harmonic basis (the reference's angle addition, `(k+1)θ` from `kθ` and
    /// `θ`); folds the buffer in when it is full.
    #[inline(always)]
    pub fn commit<D: Simd<E = f64>>(&mut self, m: Option<&[u64; N]>) {
        let j = self.buf.len;
        match m {
            None if self.buf.full => {}
            None => self.buf.mask[j] = [1; N],
            Some(m) => {
                if self.buf.full {
                    // the masks of the samples before, not written while every lane observed
                    self.buf.mask[..j].fill([1; N]);
                }
                self.buf.mask[j] = *m;
                self.buf.full &= m.iter().all(|&b| b != 0);
            }
        }
        if let Some(h) = &mut self.harmonic {
            let phi = &mut self.buf.phi;
            for u in 0..N / D::W {
                let (c1, s1) = h.basis.current::<D>(u);
                let (mut ck, mut sk) = (c1, s1);
                for k in 0..h.harmonics {
                    ck.store(&mut phi[2 * k][j], u);
                    sk.store(&mut phi[2 * k + 1][j], u);
                    let c = ck * c1 - sk * s1;
                    sk = sk * c1 + ck * s1;
                    ck = c;
                }
            }
            h.basis.next::<D>();
        }
        self.buf.len = j + 1;
        if self.buf.len == BUFFER {
            self.flush::<D>();
        }
    }

    /// Folds the buffered samples into the sums, a register of `D` at a time.
    #[inline(always)]
    pub fn flush<D: Simd<E = f64>>(&mut self) {
        if self.buf.len == 0 {
            return;
        }
        if self.buf.full {
            self.fold::<D, false>();
        } else {
            self.fold::<D, true>();
        }
        if self.histogram.is_some() {
            self.fold_histogram();
        }
        if self.pending.iter().any(Option::is_some) {
            self.stage_spectra();
        }
        self.buf.len = 0;
        self.buf.full = true;
    }

    /// Channel `c` of buffered sample `j`, lanes `u W ..` (f64).
    #[inline(always)]
    fn channel<D: Simd<E = f64>>(&self, j: usize, c: usize, u: usize, w: Vx<D>) -> Vx<D> {
        let (k, add_w) = SOURCE[c];
        let v = E::widen::<D, N>(&self.buf.y[j][k], u);
        if add_w {
            w + v
        } else {
            v
        }
    }

    /// [`LaneObservers::flush`], masked or (every lane observing) not.
    #[inline(always)]
    fn fold<D: Simd<E = f64>, const MASKED: bool>(&mut self) {
        // With the first harmonic only (two basis functions besides 1), a response's
        // projections are folded in the same pass as its statistics.
        let fused = self.harmonic.as_ref().is_some_and(|h| h.harmonics == 1);
        self.fold_statistics::<D, MASKED>(fused);
        self.fold_counts::<D, MASKED>();
        self.fold_harmonic::<D, MASKED>(fused);
    }

    /// The buffered samples into each reported response's min, max, `Σy` and `Σy²` (and,
    /// `fused`, its projections on the first harmonic's two basis functions).
    #[inline(always)]
    fn fold_statistics<D: Simd<E = f64>, const MASKED: bool>(&mut self, fused: bool) {
        let len = self.buf.len;
        let chunks = N / D::W;
        let mut proj = if fused {
            std::mem::take(&mut self.harmonic.as_mut().expect("checked").proj)
        } else {
            vec![]
        };
        for c in (0..RESPONSES).filter(|&c| self.active[c]) {
            let (pa, pb) = (CHANNELS + c + 1, 2 * CHANNELS + c + 1);
            for u in 0..chunks {
                let w = Vx::<D>::load(&self.wheel_load, u);
                let mut mn = Vx::<D>::load(&self.min[c], u);
                let mut mx = Vx::<D>::load(&self.max[c], u);
                let mut s = Vx::<D>::load(&self.sum[c], u);
                let mut q = Vx::<D>::load(&self.sum_sq[c], u);
                if fused {
                    let b = &self.buf;
                    let mut a = Vx::<D>::load(&proj[pa], u);
                    let mut z = Vx::<D>::load(&proj[pb], u);
                    for j in 0..len {
                        let v = self.channel::<D>(j, c + 1, u, w);
                        let m = mask::<D, N, MASKED>(&b.mask[j], u);
                        mn = Vx::select(m, v.min(mn), mn);
                        mx = Vx::select(m, v.max(mx), mx);
                        s = Vx::select(m, s + v, s);
                        q = Vx::select(m, v.mad(v, q), q);
                        a = Vx::select(m, Vx::<D>::load(&b.phi[0][j], u).mad(v, a), a);
                        z = Vx::select(m, Vx::<D>::load(&b.phi[1][j], u).mad(v, z), z);
                    }
                    a.store(&mut proj[pa], u);
                    z.store(&mut proj[pb], u);
                } else {
                    for j in 0..len {
                        let v = self.channel::<D>(j, c + 1, u, w);
                        let m = mask::<D, N, MASKED>(&self.buf.mask[j], u);
                        // reference: min.min(v), max.max(v) (v is finite in an observed lane)
                        mn = Vx::select(m, v.min(mn), mn);
                        mx = Vx::select(m, v.max(mx), mx);
                        s = Vx::select(m, s + v, s);
                        q = Vx::select(m, v.mad(v, q), q);
                    }
                }
                mn.store(&mut self.min[c], u);
                mx.store(&mut self.max[c], u);
                s.store(&mut self.sum[c], u);
                q.store(&mut self.sum_sq[c], u);
            }
        }
        if fused {
            self.harmonic.as_mut().expect("checked").proj = proj;
        }
    }

    /// The buffered samples into the sample, lift-off and bump-stop counts.
    #[inline(always)]
    fn fold_counts<D: Simd<E = f64>, const MASKED: bool>(&mut self) {
        let len = self.buf.len;
        let chunks = N / D::W;
        let one = Vx::<D>::splat(1.0);
        let zero = Vx::<D>::splat(0.0);
        for u in 0..chunks {
            let w = Vx::<D>::load(&self.wheel_load, u);
            let lo = D::kload(&self.lift_off, u);
            let thr = Vx::<D>::load(&self.contact, u);
            let mut n = Vx::<D>::load(&self.counts[0], u);
            let mut l = Vx::<D>::load(&self.counts[1], u);
            let mut b = Vx::<D>::load(&self.counts[2], u);
            for j in 0..len {
                let m = mask::<D, N, MASKED>(&self.buf.mask[j], u);
                n = Vx::select(m, n + one, n);
                let total = self.channel::<D>(j, 7, u, w);
                let lifted = D::kand(m, D::kand(lo, total.le(zero)));
                l = Vx::select(lifted, l + one, l);
                let defl = self.channel::<D>(j, 5, u, w);
                b = Vx::select(D::kand(m, defl.gt(thr)), b + one, b);
            }
            n.store(&mut self.counts[0], u);
            l.store(&mut self.counts[1], u);
            b.store(&mut self.counts[2], u);
        }
    }

    /// The buffered samples into the harmonic fit's Gram matrix and projections (those that
    /// [`LaneObservers::fold_statistics`] did not fold, `fused`).
    #[inline(always)]
    fn fold_harmonic<D: Simd<E = f64>, const MASKED: bool>(&mut self, fused: bool) {
        let len = self.buf.len;
        let chunks = N / D::W;
        let Some(h) = &self.harmonic else {
            return;
        };
        let one = Vx::<D>::splat(1.0);
        let nb = 2 * h.harmonics; // basis functions besides φ_0
        let n = nb + 1;
        let mut gram = std::mem::take(&mut self.harmonic.as_mut().expect("checked").gram);
        let mut proj = std::mem::take(&mut self.harmonic.as_mut().expect("checked").proj);
        let b = &self.buf;
        for u in 0..chunks {
            // Gram row 0: Σ 1, Σ φ_k
            let mut g0 = Vx::<D>::load(&gram[0], u);
            for j in 0..len {
                g0 = Vx::select(mask::<D, N, MASKED>(&b.mask[j], u), g0 + one, g0);
            }
            g0.store(&mut gram[0], u);
            for k in 0..nb {
                let mut a = Vx::<D>::load(&gram[1 + k], u);
                for j in 0..len {
                    let m = mask::<D, N, MASKED>(&b.mask[j], u);
                    a = Vx::select(m, a + Vx::load(&b.phi[k][j], u), a);
                }
                a.store(&mut gram[1 + k], u);
            }
            // rows 1..: Σ φ_i φ_k, i <= k
            let mut g = n;
            for i in 0..nb {
                for k in i..nb {
                    let mut a = Vx::<D>::load(&gram[g], u);
                    for j in 0..len {
                        let m = mask::<D, N, MASKED>(&b.mask[j], u);
                        let pi = Vx::<D>::load(&b.phi[i][j], u);
                        let pk = Vx::<D>::load(&b.phi[k][j], u);
                        a = Vx::select(m, pi.mad(pk, a), a);
                    }
                    a.store(&mut gram[g], u);
                    g += 1;
                }
            }
            // the road on φ_0
            let w = Vx::<D>::load(&self.wheel_load, u);
            let mut r = Vx::<D>::load(&proj[0], u);
            for j in 0..len {
                let m = mask::<D, N, MASKED>(&b.mask[j], u);
                r = Vx::select(m, r + self.channel::<D>(j, 0, u, w), r);
            }
            r.store(&mut proj[0], u);
        }
        // every channel on φ_1.. (only the road left when fused above)
        let channels = if fused { 1 } else { CHANNELS };
        for c in (0..channels).filter(|&c| c == 0 || self.active[c - 1]) {
            for u in 0..chunks {
                let w = Vx::<D>::load(&self.wheel_load, u);
                let mut i = 0;
                while i < nb {
                    let two = i + 1 < nb;
                    let pa = (1 + i) * CHANNELS + c;
                    let pb = (2 + i) * CHANNELS + c;
                    let mut a = Vx::<D>::load(&proj[pa], u);
                    let mut z = if two {
                        Vx::load(&proj[pb], u)
                    } else {
                        Vx::splat(0.0)
                    };
                    for j in 0..len {
                        let y = self.channel::<D>(j, c, u, w);
                        let m = mask::<D, N, MASKED>(&b.mask[j], u);
                        let p0 = Vx::<D>::load(&b.phi[i][j], u);
                        a = Vx::select(m, p0.mad(y, a), a);
                        if two {
                            let p1 = Vx::<D>::load(&b.phi[i + 1][j], u);
                            z = Vx::select(m, p1.mad(y, z), z);
                        }
                    }
                    a.store(&mut proj[pa], u);
                    if two {
                        z.store(&mut proj[pb], u);
                    }
                    i += 2;
                }
            }
        }
        let h = self.harmonic.as_mut().expect("checked");
        h.gram = gram;
        h.proj = proj;
    }

    /// The buffered samples of the lanes with Welch observers, staged in sample order, each
    /// value formed in f64 as the reference forms it.
    fn stage_spectra(&mut self) {
        for j in 0..self.buf.len {
            let (m, full) = (&self.buf.mask[j], self.buf.full);
            let y = &self.buf.y[j];
            for (i, p) in self.pending.iter_mut().enumerate() {
                let Some(p) = p else { continue };
                if !full && m[i] == 0 {
                    continue;
                }
                p.push(std::array::from_fn(|c| {
                    let (k, add_w) = SOURCE[c];
                    let x = y[k][i].to_f64();
                    if add_w {
                        self.wheel_load[i] + x
                    } else {
                        x
                    }
                }));
            }
        }
    }

    /// Feeds the staged samples to the lanes' Welch observers (after a chunk is accepted).
    pub fn drain_spectra(&mut self, observers: &mut [Option<SpectralObserver>]) {
        for (p, w) in self.pending.iter_mut().zip(observers) {
            let (Some(p), Some(w)) = (p, w) else { continue };
            for v in p.drain(..) {
                w.observe(&ResponseSample {
                    t: f64::NAN, // the spectra need no time stamp
                    road: v[0],
                    values: std::array::from_fn(|c| v[c + 1]),
                    lifted_off: false,
                    on_bump_stop: false,
                });
            }
        }
    }

    /// The buffered deflections into the histograms (the reference's binning, lane by lane).
    fn fold_histogram(&mut self) {
        let Some(hg) = &mut self.histogram else {
            return;
        };
        for j in 0..self.buf.len {
            let (m, full) = (&self.buf.mask[j], self.buf.full);
            let defl = &self.buf.y[j][5];
            for i in 0..N {
                if !full && m[i] == 0 {
                    continue;
                }
                let v = defl[i].to_f64();
                let (lo, hi) = (hg.lo[i], hg.hi[i]);
                if v < lo {
                    hg.under[i] += 1;
                } else if v >= hi {
                    hg.over[i] += 1;
                } else {
                    let n = hg.counts[i].len();
                    let b = (((v - lo) / (hi - lo)) * n as f64) as usize;
                    hg.counts[i][b.min(n - 1)] += 1;
                }
            }
        }
    }

    /// Lane `i`'s observers, as the scalar engine would have left them (call after
    /// [`LaneObservers::flush`]).
    pub fn extract(&self, i: usize) -> Observers {
        debug_assert_eq!(self.buf.len, 0);
        let mut stats = Stats::default();
        for c in 0..RESPONSES {
            stats.channels[c] = if self.active[c] {
                ChannelStats {
                    min: self.min[c][i],
                    max: self.max[c][i],
                    sum: self.sum[c][i],
                    sum_sq: self.sum_sq[c][i],
                }
            } else {
                ChannelStats {
                    min: f64::NAN,
                    max: f64::NAN,
                    sum: f64::NAN,
                    sum_sq: f64::NAN,
                }
            };
        }
        stats.count = self.counts[0][i] as u64;
        stats.lifted_off = self.counts[1][i] as u64;
        stats.on_bump_stop = self.counts[2][i] as u64;
        let harmonic = self.harmonic.as_ref().map(|h| {
            let mut fh = FirstHarmonic::new(h.frequency[i], h.harmonics);
            let n = 2 * h.harmonics + 1;
            let mut g = 0;
            for r in 0..n {
                for c in r..n {
                    fh.gram[r * n + c] = h.gram[g][i];
                    g += 1;
                }
            }
            fh.proj[0][0] = h.proj[0][i];
            for c in 0..RESPONSES {
                fh.proj[0][c + 1] = stats.channels[c].sum;
            }
            for r in 1..n {
                for c in 0..CHANNELS {
                    fh.proj[r][c] = if c == 0 || self.active[c - 1] {
                        h.proj[r * CHANNELS + c][i]
                    } else {
                        f64::NAN
                    };
                }
            }
            fh.count = stats.count;
            fh
        });
        let histogram = self.histogram.as_ref().map(|hg| {
            let mut h = Histogram::new(hg.counts[i].len(), hg.lo[i], hg.hi[i]);
            h.counts.clone_from(&hg.counts[i]);
            h.underflow = hg.under[i];
            h.overflow = hg.over[i];
            h
        });
        Observers {
            stats,
            harmonic,
            histogram,
            recorder: None,
            spectral: None,
        }
    }
}

/// The observing lanes `u W ..` of a buffered sample; all of them when not `MASKED`.
#[inline(always)]
fn mask<D: Simd, const N: usize, const MASKED: bool>(m: &[u64; N], u: usize) -> D::K {
    if MASKED {
        D::kload(m, u)
    } else {
        D::ktrue()
    }
}
