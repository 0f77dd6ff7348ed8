//! Colour maps: perceptual viridis for heat maps and a categorical palette
//! for line series.

use plotters::style::RGBColor;

/// Viridis polynomial coefficients, lowest order first, per channel (r, g, b).
///
/// This is Matt Zucker's ("mattz", CC0, shadertoy.com/view/WlfXRN) 6th-order
/// least-squares fit to the published matplotlib viridis table (van der Walt
/// & Smith); it stays within about 3/255 of the table on every channel.
const VIRIDIS: [[f64; 3]; 7] = [
    [
        0.277_727_327_223_417_7,
        0.005_407_344_544_966_578,
        0.334_099_805_335_306_1,
    ],
    [
        0.105_093_043_108_577_4,
        1.404_613_529_898_575,
        1.384_590_162_594_685,
    ],
    [
        -0.330_861_828_725_556_3,
        0.214_847_559_468_213,
        0.095_095_163_028_236_59,
    ],
    [
        -4.634_230_498_983_486,
        -5.799_100_973_351_585,
        -19.332_440_956_279_87,
    ],
    [
        6.228_269_936_347_081,
        14.179_933_366_805_09,
        56.690_552_600_681_05,
    ],
    [
        4.776_384_997_670_288,
        -13.745_145_377_746_01,
        -65.353_032_633_372_34,
    ],
    [
        -5.435_455_855_934_631,
        4.645_852_612_178_535,
        26.312_435_249_583_2,
    ],
];

/// Viridis colour at `t` in `[0, 1]` (clamped; NaN maps to 0) as 8-bit RGB.
pub fn viridis_rgb(t: f64) -> [u8; 3] {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let mut rgb = [0u8; 3];
    for (ch, out) in rgb.iter_mut().enumerate() {
        let v = VIRIDIS.iter().rev().fold(0.0, |acc, c| acc * t + c[ch]);
        *out = (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    }
    rgb
}

/// Viridis colour at `t` in `[0, 1]` as a plotters colour.
pub fn viridis(t: f64) -> RGBColor {
    let [r, g, b] = viridis_rgb(t);
    RGBColor(r, g, b)
}

/// Categorical palette for line series (matplotlib "tab10" order).
pub const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Colour of the `i`-th series (cycles through [`PALETTE`]).
pub fn series_color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Anchors of matplotlib's viridis table at t = k/7 (as tabulated in
    /// plotters' `colormaps` module).
    const ANCHORS: [[u8; 3]; 8] = [
        [68, 1, 84],
        [70, 50, 127],
        [54, 92, 141],
        [39, 127, 143],
        [31, 162, 136],
        [74, 194, 110],
        [160, 219, 57],
        [254, 232, 37],
    ];

    #[test]
    fn viridis_matches_published_anchors() {
        for (k, want) in ANCHORS.iter().enumerate() {
            let got = viridis_rgb(k as f64 / 7.0);
            for ch in 0..3 {
                let d = (got[ch] as i32 - want[ch] as i32).abs();
                assert!(d <= 4, "t={k}/7 channel {ch}: got {got:?}, want {want:?}");
            }
        }
    }

    #[test]
    fn viridis_lightness_increases() {
        // Perceptual map: luma must rise monotonically from dark to light.
        let luma = |c: [u8; 3]| 0.299 * c[0] as f64 + 0.587 * c[1] as f64 + 0.114 * c[2] as f64;
        let mut prev = -1.0;
        for i in 0..=100 {
            let l = luma(viridis_rgb(i as f64 / 100.0));
            assert!(l > prev - 0.5, "luma not increasing at {i}");
            prev = l;
        }
        assert_eq!(viridis_rgb(-1.0), viridis_rgb(0.0));
        assert_eq!(viridis_rgb(f64::NAN), viridis_rgb(0.0));
        assert_eq!(viridis_rgb(2.0), viridis_rgb(1.0));
    }
}
