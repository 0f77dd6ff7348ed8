//! Text is really rasterised into PNGs from the embedded font (no system
//! font library involved): titles and axis labels change the pixels.

use frfsweep::plot::{Figure, LinePlot, XySeries};
use plotters::prelude::*;

const W: u32 = 1000;
const H: u32 = 700;
/// Height of the title band at 1000 x 700 px.
const BAND: u32 = 52;

fn plot(title: &str, y_label: &str) -> LinePlot {
    let x: Vec<f64> = (0..50).map(|i| i as f64).collect();
    let y: Vec<f64> = x.iter().map(|v| (v / 8.0).sin()).collect();
    LinePlot {
        title: title.into(),
        x_label: "Deflection [mm]".into(),
        y_label: y_label.into(),
        series: vec![XySeries::new("sine", x, y)],
        ..LinePlot::default()
    }
}

/// Renders through plotters' in-memory bitmap backend.
fn render(fig: &impl Figure) -> Vec<u8> {
    let mut buf = vec![0u8; (W * H * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (W, H)).into_drawing_area();
        fig.draw(&root).expect("draws");
        root.present().expect("presents");
    }
    buf
}

fn px(buf: &[u8], x: u32, y: u32) -> [u8; 3] {
    let i = ((y * W + x) * 3) as usize;
    [buf[i], buf[i + 1], buf[i + 2]]
}

/// Dark pixels in the rectangle [x0, x1) x [y0, y1) and their x extent.
fn dark(buf: &[u8], (x0, x1): (u32, u32), (y0, y1): (u32, u32)) -> (usize, u32, u32) {
    let (mut n, mut lo, mut hi) = (0, u32::MAX, 0);
    for y in y0..y1 {
        for x in x0..x1 {
            if px(buf, x, y).iter().all(|c| *c < 110) {
                n += 1;
                lo = lo.min(x);
                hi = hi.max(x);
            }
        }
    }
    (n, lo, hi)
}

#[test]
fn title_is_rendered_into_the_title_band() {
    let with = render(&plot("Suspension deflection PDF", "Density [1/mm]"));
    let without = render(&plot("", "Density [1/mm]"));
    let band = |b: &[u8]| b[..(W * BAND * 3) as usize].to_vec();
    assert_ne!(
        band(&with),
        band(&without),
        "title band identical with and without title"
    );
    // Without a title the band is blank; with one it holds dark glyph pixels.
    assert!(
        band(&without).iter().all(|c| *c == 255),
        "band not blank without title"
    );
    let (n, lo, hi) = dark(&with, (0, W), (0, BAND));
    assert!(n > 300, "only {n} dark pixels in the title band");
    let centre = (lo + hi) / 2;
    assert!(centre.abs_diff(W / 2) < 25, "title not centred: {lo}..{hi}");
    // The title is all that changes: the rest of the figure is identical.
    assert_eq!(
        with[(W * BAND * 3) as usize..],
        without[(W * BAND * 3) as usize..]
    );
}

#[test]
fn title_width_follows_font_metrics() {
    let short = render(&plot("PDF", ""));
    let long = render(&plot("Suspension deflection PDF, front axle", ""));
    let (_, s0, s1) = dark(&short, (0, W), (0, BAND));
    let (_, l0, l1) = dark(&long, (0, W), (0, BAND));
    let (ws, wl) = (s1 - s0, l1 - l0);
    assert!(
        ws > 20 && wl > 8 * ws,
        "title widths: short {ws} px, long {wl} px"
    );
}

#[test]
fn y_axis_label_is_rendered() {
    let with = render(&plot("t", "Probability density [1/mm]"));
    let without = render(&plot("t", ""));
    // The rotated y label sits in the leftmost ~40 px column strip.
    let (n_with, _, _) = dark(&with, (0, 40), (BAND, H));
    let (n_without, _, _) = dark(&without, (0, 40), (BAND, H));
    assert_eq!(n_without, 0, "left strip not blank without y label");
    assert!(n_with > 200, "only {n_with} dark pixels for the y label");
}
