//! Piecewise-linear characteristics: the shared shape of measured spring and damper curves.

use num_traits::Float;

/// A piecewise-linear curve `y(x)` through sorted points, extrapolated beyond both ends with
/// the slope of the end segments (as a measured characteristic is usually continued).
///
/// The points are strictly increasing in `x`. With `n` points the curve has `n - 1` segments;
/// evaluation is a binary search, `O(log n)`.
#[derive(Debug, Clone, PartialEq)]
pub struct PiecewiseLinear<T> {
    x: Vec<T>,
    y: Vec<T>,
}

impl<T: Float> PiecewiseLinear<T> {
    /// Builds the curve; the caller has checked `x` strictly increasing, `x.len() == y.len() >= 2`
    /// and all values finite (see [`check_points`]).
    pub fn new(x: Vec<T>, y: Vec<T>) -> Self {
        debug_assert!(x.len() >= 2 && x.len() == y.len());
        Self { x, y }
    }

    /// Abscissae of the points.
    pub fn x(&self) -> &[T] {
        &self.x
    }

    /// Ordinates of the points.
    pub fn y(&self) -> &[T] {
        &self.y
    }

    /// Index `i` of the segment `[x_i, x_{i+1}]` used for `x` (end segments extend outwards).
    fn segment(&self, x: T) -> usize {
        let n = self.x.len();
        // partition_point: first index with x_i > x; segment is the one before it.
        let p = self.x.partition_point(|&xi| xi <= x);
        p.clamp(1, n - 1) - 1
    }

    /// Value `y(x)`.
    pub fn eval(&self, x: T) -> T {
        let i = self.segment(x);
        let (x0, x1, y0, y1) = (self.x[i], self.x[i + 1], self.y[i], self.y[i + 1]);
        y0 + (y1 - y0) * (x - x0) / (x1 - x0)
    }

    /// Slope `dy/dx` at `x` (of the segment holding `x`).
    pub fn slope(&self, x: T) -> T {
        let i = self.segment(x);
        (self.y[i + 1] - self.y[i]) / (self.x[i + 1] - self.x[i])
    }

    /// Largest segment slope.
    pub fn max_slope(&self) -> T {
        (0..self.x.len() - 1)
            .map(|i| (self.y[i + 1] - self.y[i]) / (self.x[i + 1] - self.x[i]))
            .fold(T::neg_infinity(), T::max)
    }

    /// The same curve with both axes shifted: `y'(x') = y(x' + dx) - dy`.
    pub fn shifted(&self, dx: T, dy: T) -> Self {
        Self {
            x: self.x.iter().map(|&v| v - dx).collect(),
            y: self.y.iter().map(|&v| v - dy).collect(),
        }
    }

    /// The curve with `y` scaled by `s`.
    pub fn scaled(&self, s: T) -> Self {
        Self {
            x: self.x.clone(),
            y: self.y.iter().map(|&v| v * s).collect(),
        }
    }

    /// Converts the point values to another float type.
    pub fn cast<U: Float>(&self) -> PiecewiseLinear<U> {
        let c = |v: &T| U::from(*v).expect("finite float converts");
        PiecewiseLinear {
            x: self.x.iter().map(c).collect(),
            y: self.y.iter().map(c).collect(),
        }
    }
}

/// Why a set of points cannot make a characteristic.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PointsProblem {
    /// Fewer than two points.
    TooFew,
    /// `x` and `y` have different lengths.
    LengthMismatch,
    /// A value is NaN or infinite (index given).
    NotFinite(usize),
    /// `x` does not strictly increase at this index.
    XNotIncreasing(usize),
    /// `y` decreases at this index (a spring or damper force must not fall as travel grows).
    YDecreasing(usize),
}

impl std::fmt::Display for PointsProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::TooFew => write!(f, "needs at least two points"),
            Self::LengthMismatch => write!(f, "the two point lists have different lengths"),
            Self::NotFinite(i) => write!(f, "point {i} is NaN or infinite"),
            Self::XNotIncreasing(i) => write!(f, "abscissa must strictly increase (at point {i})"),
            Self::YDecreasing(i) => write!(
                f,
                "force must not decrease (at point {i}): the table is not monotonic"
            ),
        }
    }
}

/// Checks points for a monotonic characteristic: `x` strictly increasing, `y` non-decreasing.
pub fn check_points(x: &[f64], y: &[f64]) -> Result<(), PointsProblem> {
    if x.len() != y.len() {
        return Err(PointsProblem::LengthMismatch);
    }
    if x.len() < 2 {
        return Err(PointsProblem::TooFew);
    }
    for i in 0..x.len() {
        if !x[i].is_finite() || !y[i].is_finite() {
            return Err(PointsProblem::NotFinite(i));
        }
        if i > 0 && x[i] <= x[i - 1] {
            return Err(PointsProblem::XNotIncreasing(i));
        }
        if i > 0 && y[i] < y[i - 1] {
            return Err(PointsProblem::YDecreasing(i));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_and_extrapolates_with_end_slopes() {
        let c = PiecewiseLinear::new(vec![0.0, 1.0, 3.0], vec![0.0, 10.0, 14.0]);
        assert_eq!(c.eval(0.5), 5.0);
        assert_eq!(c.eval(2.0), 12.0);
        assert_eq!(c.eval(-1.0), -10.0);
        assert_eq!(c.eval(5.0), 18.0);
        assert_eq!(c.slope(4.0), 2.0);
        assert_eq!(c.max_slope(), 10.0);
        let s = c.shifted(1.0, 10.0);
        assert_eq!(s.eval(0.0), 0.0);
        assert_eq!(s.eval(1.0), 2.0);
    }

    #[test]
    fn point_checks() {
        assert_eq!(check_points(&[0.0], &[0.0]), Err(PointsProblem::TooFew));
        assert_eq!(
            check_points(&[0.0, 0.0], &[0.0, 1.0]),
            Err(PointsProblem::XNotIncreasing(1))
        );
        assert_eq!(
            check_points(&[0.0, 1.0], &[1.0, 0.0]),
            Err(PointsProblem::YDecreasing(1))
        );
        assert_eq!(
            check_points(&[0.0, f64::NAN], &[0.0, 1.0]),
            Err(PointsProblem::NotFinite(1))
        );
        assert!(check_points(&[0.0, 1.0], &[0.0, 1.0]).is_ok());
    }
}
