//! Data windows, exactly as `scipy.signal.windows` defines them.
//!
//! All windows here are *generalised cosine* windows (the boxcar being the
//! trivial one),
//!
//! ```text
//! w[n] = Σ_k a_k cos(k φ_n),   φ_n = -π + 2π n / (M' - 1),   n = 0 .. M'-1
//! ```
//!
//! with `M' = M` for a [`Symmetry::Symmetric`] window and `M' = M + 1` for a
//! [`Symmetry::Periodic`] ("DFT-even", scipy `sym=False`) one, whose last
//! sample is then dropped. `φ_n` is computed as numpy's
//! `linspace(-π, π, M')` does (`-π + n·step`, last point exactly `π`), so the
//! values agree with scipy to the last bit or two. Windows of length 0 or 1
//! are all ones (`[]` and `[1.0]`), as in scipy.
//!
//! Windows are dimensionless.

/// Shape of a data window.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum WindowKind {
    /// Hann: `a = [0.5, 0.5]` (`scipy.signal.windows.hann`).
    Hann,
    /// Hamming: `a = [0.54, 1 - 0.54]` (`scipy.signal.windows.hamming`).
    Hamming,
    /// Rectangular, all ones (`scipy.signal.windows.boxcar`).
    Boxcar,
    /// Flat top: `a = [0.21557895, 0.41663158, 0.277263158, 0.083578947,
    /// 0.006947368]` (`scipy.signal.windows.flattop`), for amplitude-accurate
    /// spectra of sinusoids.
    FlatTop,
}

/// Whether a window is symmetric or periodic.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Symmetry {
    /// DFT-even (scipy `sym=False`): the first `M` samples of a symmetric
    /// window of length `M + 1`. This is what `scipy.signal.welch` and
    /// `scipy.signal.csd` use (through `get_window`).
    Periodic,
    /// Symmetric (scipy `sym=True`, MATLAB's default `hamming(L)`):
    /// `w[n] = w[M-1-n]`. Used for filter design and by MATLAB `tfestimate`.
    Symmetric,
}

/// A window kind together with its symmetry.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Window {
    /// Shape.
    pub kind: WindowKind,
    /// Symmetric or periodic.
    pub symmetry: Symmetry,
}

impl Window {
    /// A window of the given kind and symmetry.
    pub const fn new(kind: WindowKind, symmetry: Symmetry) -> Self {
        Self { kind, symmetry }
    }

    /// Periodic Hann, scipy's default for `welch`/`csd`.
    pub const HANN_PERIODIC: Window = Window::new(WindowKind::Hann, Symmetry::Periodic);

    /// Symmetric Hamming, MATLAB's default for `tfestimate`/`pwelch`.
    pub const HAMMING_SYMMETRIC: Window = Window::new(WindowKind::Hamming, Symmetry::Symmetric);

    /// The `len` window samples.
    pub fn values(&self, len: usize) -> Vec<f64> {
        window(self.kind, len, self.symmetry)
    }
}

impl WindowKind {
    /// The name used on the command line and in sweep files.
    pub fn name(self) -> &'static str {
        match self {
            WindowKind::Hann => "hann",
            WindowKind::Hamming => "hamming",
            WindowKind::Boxcar => "boxcar",
            WindowKind::FlatTop => "flattop",
        }
    }

    /// The cosine-series coefficients `a_k` of this window.
    pub fn coefficients(self) -> &'static [f64] {
        const HANN: [f64; 2] = [0.5, 0.5];
        // scipy: general_hamming(M, 0.54) = general_cosine(M, [0.54, 1. - 0.54]).
        const HAMMING: [f64; 2] = [0.54, 1.0 - 0.54];
        const BOXCAR: [f64; 1] = [1.0];
        const FLATTOP: [f64; 5] = [
            0.21557895,
            0.41663158,
            0.277263158,
            0.083578947,
            0.006947368,
        ];
        match self {
            WindowKind::Hann => &HANN,
            WindowKind::Hamming => &HAMMING,
            WindowKind::Boxcar => &BOXCAR,
            WindowKind::FlatTop => &FLATTOP,
        }
    }
}

impl std::fmt::Display for WindowKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for WindowKind {
    type Err = super::error::SpectralError;
    /// `hann`, `hamming`, `boxcar` (or `rectangular`), `flattop`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "hann" => Ok(WindowKind::Hann),
            "hamming" => Ok(WindowKind::Hamming),
            "boxcar" | "rectangular" => Ok(WindowKind::Boxcar),
            "flattop" => Ok(WindowKind::FlatTop),
            _ => Err(super::error::SpectralError::UnknownName {
                what: "window",
                name: s.to_string(),
                known: "hann, hamming, boxcar, flattop",
            }),
        }
    }
}

impl Symmetry {
    /// `periodic` or `symmetric`.
    pub fn name(self) -> &'static str {
        match self {
            Symmetry::Periodic => "periodic",
            Symmetry::Symmetric => "symmetric",
        }
    }
}

/// The `len` samples of a window of the given kind and symmetry.
///
/// Matches `scipy.signal.windows.<kind>(len, sym=...)`.
pub fn window(kind: WindowKind, len: usize, symmetry: Symmetry) -> Vec<f64> {
    if kind == WindowKind::Boxcar {
        return vec![1.0; len];
    }
    general_cosine(len, kind.coefficients(), symmetry)
}

/// Generalised cosine window `w[n] = Σ_k a[k] cos(k φ_n)` (see the module
/// docs), as `scipy.signal.windows.general_cosine(len, a, sym)`.
pub fn general_cosine(len: usize, a: &[f64], symmetry: Symmetry) -> Vec<f64> {
    if len <= 1 {
        return vec![1.0; len];
    }
    let m = match symmetry {
        Symmetry::Symmetric => len,
        Symmetry::Periodic => len + 1,
    };
    let pi = std::f64::consts::PI;
    // numpy.linspace(-pi, pi, m): step = (stop - start) / (m - 1),
    // y[n] = n * step + start, y[m-1] = stop.
    let step = (pi - -pi) / (m - 1) as f64;
    let mut w = vec![0.0; len];
    for (n, wn) in w.iter_mut().enumerate() {
        let phi = if n == m - 1 {
            pi
        } else {
            n as f64 * step + -pi
        };
        // Same summation order as scipy: w = 0; w += a[k] * cos(k * fac).
        let mut acc = 0.0;
        for (k, ak) in a.iter().enumerate() {
            acc += ak * (k as f64 * phi).cos();
        }
        *wn = acc;
    }
    w
}
