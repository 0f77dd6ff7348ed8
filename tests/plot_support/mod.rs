//! Helpers shared by the `plot_*` modules of `tests/main`: realistic quarter-car
//! data and PNG / SVG inspection.

use std::path::Path;

/// Quarter-car body transmissibility z_s/z_r at `f_hz` as (gain, phase rad).
pub fn transmissibility(f_hz: f64, cs: f64) -> (f64, f64) {
    let (ms, mu, ks, kt) = (400.0, 40.0, 20e3, 200e3);
    let w = 2.0 * std::f64::consts::PI * f_hz;
    // k = ks + j w cs; den = (k - ms w²)(k + kt - mu w²) - k²; num = kt k.
    let k = (ks, w * cs);
    let a = (k.0 - ms * w * w, k.1);
    let b = (k.0 + kt - mu * w * w, k.1);
    let mul = |x: (f64, f64), y: (f64, f64)| (x.0 * y.0 - x.1 * y.1, x.0 * y.1 + x.1 * y.0);
    let ab = mul(a, b);
    let kk = mul(k, k);
    let den = (ab.0 - kk.0, ab.1 - kk.1);
    let num = (kt * k.0, kt * k.1);
    let d2 = den.0 * den.0 + den.1 * den.1;
    let h = (
        (num.0 * den.0 + num.1 * den.1) / d2,
        (num.1 * den.0 - num.0 * den.1) / d2,
    );
    (h.0.hypot(h.1), h.1.atan2(h.0))
}

/// `n` log-spaced values from `lo` to `hi`.
pub fn logspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64))
        .collect()
}

/// Deterministic pseudo-random numbers in [0, 1).
pub struct Lcg(pub u64);
impl Lcg {
    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Asserts `bytes` is a PNG of `w` x `h`: signature, IHDR chunk, and that it
/// decodes to that size with more than one colour.
pub fn assert_png(bytes: &[u8], w: u32, h: u32) {
    assert!(bytes.len() > 33, "PNG too short: {} bytes", bytes.len());
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    assert_eq!(&bytes[8..12], &13u32.to_be_bytes(), "IHDR length");
    assert_eq!(&bytes[12..16], b"IHDR", "first chunk is IHDR");
    assert_eq!(
        u32::from_be_bytes(bytes[16..20].try_into().unwrap()),
        w,
        "IHDR width"
    );
    assert_eq!(
        u32::from_be_bytes(bytes[20..24].try_into().unwrap()),
        h,
        "IHDR height"
    );
    let img = image::load_from_memory(bytes)
        .expect("PNG decodes")
        .to_rgb8();
    assert_eq!(img.dimensions(), (w, h));
    let first = img.get_pixel(0, 0);
    assert!(img.pixels().any(|p| p != first), "PNG is a single colour");
}

/// Reads `path` and asserts it is a PNG of `w` x `h`.
pub fn assert_png_file(path: &Path, w: u32, h: u32) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_png(&bytes, w, h);
}

/// Text content of every `<text>` element of an SVG document.
pub fn svg_texts(svg: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = svg;
    while let Some(i) = rest.find("<text") {
        rest = &rest[i..];
        let Some(open_end) = rest.find('>') else {
            break;
        };
        let Some(close) = rest.find("</text>") else {
            break;
        };
        out.push(rest[open_end + 1..close].trim().to_string());
        rest = &rest[close + 7..];
    }
    out
}

/// Asserts `svg` is an SVG document with a `<text>` element reading each
/// of `texts` (as XML-escaped by the writer).
pub fn assert_svg_has_texts(svg: &str, texts: &[&str]) {
    assert!(svg.trim_start().starts_with("<svg"), "not an SVG document");
    assert!(svg.trim_end().ends_with("</svg>"), "SVG not closed");
    let found = svg_texts(svg);
    for t in texts {
        assert!(
            found.iter().any(|f| f == t),
            "no <text> element {t:?} in SVG; texts: {found:?}"
        );
    }
}
