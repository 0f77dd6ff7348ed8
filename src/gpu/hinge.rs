//! A piecewise-linear table every variant of a batch shares, as a sum of hinges written into the
//! kernel as constants: no per-lane gathered look-ups (a binary search of 7 storage loads per
//! evaluation), a few multiply-adds on constants instead.
//!
//! With points `(x_i, y_i)`, segment slopes `s_i` (segment `i` from `x_i` to `x_{i+1}`, the end
//! segments extended) and an anchor point `k` (the point of smallest `|y|`, so that forces near
//! rest are computed from small terms):
//!
//! ```text
//! f(x) = y_k + s_k (x - x_k) + Σ_{i>k} (s_i - s_{i-1}) max(x - x_i, 0)
//!                            + Σ_{1<=i<=k} (s_i - s_{i-1}) max(x_i - x, 0)
//! ```
//!
//! A point whose neighbouring slopes agree to 16 ulp gives no hinge. The CPU mirror evaluates
//! the same terms in the same order ([`HingeTable::eval`]).

/// One hinge: `c · max(x - at, 0)` (`right`) or `c · max(at - x, 0)` (left of the anchor).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Hinge {
    /// Break point (m or m/s), f32 bits.
    pub at: u32,
    /// Slope change (N/m or N s/m), f32 bits.
    pub c: u32,
    /// Whether the hinge opens to the right of its break point.
    pub right: bool,
}

/// A table as anchor and hinges, every value an f32 (kept as bits, so that the kernel
/// specialisation can be hashed).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct HingeTable {
    /// Anchor abscissa `x_k`.
    pub x0: u32,
    /// Anchor value `y_k`.
    pub y0: u32,
    /// Slope `s_k` of the segment right of the anchor.
    pub s0: u32,
    /// The hinges, in evaluation order.
    pub hinges: Vec<Hinge>,
}

fn f(b: u32) -> f32 {
    f32::from_bits(b)
}

impl HingeTable {
    /// The hinge form of packed table points `(x, y, slope, 0)` (at least 2).
    pub fn new(points: &[[f32; 4]]) -> Self {
        let n = points.len();
        let last_segment = n.saturating_sub(2);
        let slope = |i: usize| points[i.min(last_segment)][2];
        let k = (0..=last_segment)
            .min_by(|&a, &b| points[a][1].abs().total_cmp(&points[b][1].abs()))
            .unwrap_or(0);
        let mut hinges = Vec::new();
        for (i, p) in points.iter().enumerate().take(last_segment + 1).skip(1) {
            let (a, b) = (slope(i - 1) as f64, slope(i) as f64);
            let c = (b - a) as f32;
            let ulp = 16.0 * f32::EPSILON as f64 * a.abs().max(b.abs());
            if (b - a).abs() <= ulp {
                continue;
            }
            hinges.push(Hinge {
                at: p[0].to_bits(),
                c: c.to_bits(),
                right: i > k,
            });
        }
        Self {
            x0: points[k][0].to_bits(),
            y0: points[k][1].to_bits(),
            s0: slope(k).to_bits(),
            hinges,
        }
    }

    /// `f(x)` in f32, term by term as the kernel's generated function.
    pub fn eval(&self, x: f32) -> f32 {
        let mut y = f(self.y0) + f(self.s0) * (x - f(self.x0));
        for h in &self.hinges {
            let d = if h.right { x - f(h.at) } else { f(h.at) - x };
            y += f(h.c) * d.max(0.0);
        }
        y
    }

    /// The kernel's WGSL function `name(x: f32) -> f32` for this table.
    pub fn wgsl(&self, name: &str) -> String {
        let lit = |b: u32| format!("bitcast<f32>({b:#010x}u)");
        let mut s = format!(
            "fn {name}(x: f32) -> f32 {{\n    var y = {} + {} * (x - {});\n",
            lit(self.y0),
            lit(self.s0),
            lit(self.x0)
        );
        for h in &self.hinges {
            let d = if h.right {
                format!("x - {}", lit(h.at))
            } else {
                format!("{} - x", lit(h.at))
            };
            s += &format!("    y = y + {} * max({d}, 0.0);\n", lit(h.c));
        }
        s + "    return y;\n}\n"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn packed(x: &[f64], y: &[f64]) -> Vec<[f32; 4]> {
        (0..x.len())
            .map(|i| {
                let s = if i + 1 < x.len() {
                    (y[i + 1] - y[i]) / (x[i + 1] - x[i])
                } else {
                    0.0
                };
                [x[i] as f32, y[i] as f32, s as f32, 0.0]
            })
            .collect()
    }

    /// The segment interpolation the generic kernel path computes (end segments extended).
    fn interpolate(p: &[[f32; 4]], x: f32) -> f64 {
        let last = p.len() - 2;
        let i = (0..=last).rev().find(|&i| p[i][0] <= x).unwrap_or(0);
        p[i][1] as f64 + p[i][2] as f64 * (x as f64 - p[i][0] as f64)
    }

    #[test]
    fn the_hinge_form_is_the_tables_interpolation() {
        // an asymmetric damper of 13 points on two lines per side (3 hinges), a progressive
        // spring (4), and a line (none)
        let v = [
            -1.0, -0.5, -0.3, -0.2, -0.1, -0.05, 0.0, 0.05, 0.1, 0.2, 0.3, 0.5, 1.0,
        ];
        let fd = [
            -2020.0, -1170.0, -830.0, -660.0, -330.0, -165.0, 0.0, 115.0, 230.0, 460.0, 578.0,
            814.0, 1404.0,
        ];
        let xs = [-0.04, 0.0, 0.05, 0.1, 0.15, 0.2];
        let fs = [-1000.0, 0.0, 1230.0, 2480.0, 3760.0, 5060.0];
        let line = [0.0, 1.0, 2.0, 3.0];
        let ly = [0.0, 2.0, 4.0, 6.0];
        for (x, y, hinges) in [
            (&v[..], &fd[..], 3),
            (&xs[..], &fs[..], 4),
            (&line[..], &ly[..], 0),
        ] {
            let p = packed(x, y);
            let t = HingeTable::new(&p);
            assert_eq!(t.hinges.len(), hinges);
            let scale = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let (lo, hi) = (x[0] - 0.5, x[x.len() - 1] + 0.5);
            for i in 0..=20_000 {
                let xi = (lo + (hi - lo) * i as f64 / 20_000.0) as f32;
                let e = (t.eval(xi) as f64 - interpolate(&p, xi)).abs();
                assert!(
                    e <= 2e-6 * scale,
                    "x {xi}: {} vs {}",
                    t.eval(xi),
                    interpolate(&p, xi)
                );
            }
            // the anchor is the point nearest zero force: exact there
            assert_eq!(t.eval(f32::from_bits(t.x0)), f32::from_bits(t.y0));
        }
    }

    #[test]
    fn the_generated_function_is_valid_wgsl() {
        let p = packed(&[-1.0, 0.0, 0.5, 1.0], &[-800.0, 0.0, 900.0, 1200.0]);
        let src = HingeTable::new(&p).wgsl("damper_uniform");
        assert!(src.contains("max(x - bitcast<f32>("), "{src}");
        crate::gpu::pipeline::validate("hinge", &src).unwrap_or_else(|e| panic!("{e}"));
    }
}
