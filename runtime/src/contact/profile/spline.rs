//! Natural cubic interpolating spline `z(y)` through strictly increasing abscissae.
//!
//! The spline is the unique C² piecewise cubic through the knots `(y_i, z_i)` with zero second
//! derivative at both ends (de Boor, *A Practical Guide to Splines*, 1978, ch. IV). Its second
//! derivatives `M_i` solve the tridiagonal system
//!
//! ```text
//!     h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1} = 6 (d_i − d_{i-1}),
//!     h_i = y_{i+1} − y_i,   d_i = (z_{i+1} − z_i) / h_i,   M_0 = M_{n-1} = 0,
//! ```
//!
//! solved by the Thomas algorithm (diagonally dominant, so no pivoting is needed). Collinear
//! knots give `M ≡ 0` up to rounding, so straight-line data are reproduced exactly: the conical
//! wheel of [`super::shapes::cone`] relies on this.

/// Value, first and second derivative of a spline at one abscissa.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SplinePoint {
    /// `z(y)`.
    pub z: f64,
    /// `dz/dy`.
    pub slope: f64,
    /// `d²z/dy²`.
    pub second: f64,
}

/// A natural cubic spline through strictly increasing, finite abscissae (at least two knots).
/// Built only by [`super::Profile`]'s constructors, which check those conditions.
///
/// Evaluation finds the knot interval through a uniform bucket index (one bucket a knot, each
/// holding the interval of its left edge) and a short walk from there, instead of a binary
/// search over the knots: the same interval, so the same value bit for bit, in O(1) for
/// roughly even knot spacing (generated shapes are sampled every 0.1 mm, some 1,500 knots).
#[derive(Debug, Clone)]
pub struct CubicSpline {
    y: Vec<f64>,
    z: Vec<f64>,
    m: Vec<f64>,
    /// Interval of the left edge of each bucket of width `(y_last − y_first) / buckets.len()`.
    buckets: Vec<u32>,
    /// `buckets.len() / (y_last − y_first)`.
    bucket_scale: f64,
}

impl PartialEq for CubicSpline {
    /// Equal knots and second derivatives (the bucket index follows from the knots).
    fn eq(&self, other: &Self) -> bool {
        self.y == other.y && self.z == other.z && self.m == other.m
    }
}

impl CubicSpline {
    /// Build the spline. Requires `y.len() == z.len() >= 2` and strictly increasing `y`
    /// (debug-asserted; guaranteed by the profile constructors).
    pub(crate) fn new(y: Vec<f64>, z: Vec<f64>) -> Self {
        debug_assert!(y.len() == z.len() && y.len() >= 2);
        let n = y.len();
        let mut m = vec![0.0; n];
        if n > 2 {
            // Thomas algorithm on the interior unknowns M_1 .. M_{n-2}.
            let k = n - 2;
            let mut diag = vec![0.0; k];
            let mut upper = vec![0.0; k];
            let mut rhs = vec![0.0; k];
            for j in 0..k {
                let i = j + 1;
                let h0 = y[i] - y[i - 1];
                let h1 = y[i + 1] - y[i];
                let d0 = (z[i] - z[i - 1]) / h0;
                let d1 = (z[i + 1] - z[i]) / h1;
                diag[j] = 2.0 * (h0 + h1);
                upper[j] = h1;
                rhs[j] = 6.0 * (d1 - d0);
                if j > 0 {
                    let lower = h0;
                    let w = lower / diag[j - 1];
                    diag[j] -= w * upper[j - 1];
                    rhs[j] -= w * rhs[j - 1];
                }
            }
            m[k] = rhs[k - 1] / diag[k - 1];
            for j in (0..k - 1).rev() {
                m[j + 1] = (rhs[j] - upper[j] * m[j + 2]) / diag[j];
            }
        }
        let (lo, hi) = (y[0], y[n - 1]);
        let count = n.min(u32::MAX as usize);
        let bucket_scale = count as f64 / (hi - lo);
        let mut buckets = Vec::with_capacity(count);
        let mut i = 0usize;
        for j in 0..count {
            let edge = lo + j as f64 / bucket_scale;
            while i + 1 < n - 1 && y[i + 1] <= edge {
                i += 1;
            }
            buckets.push(i as u32);
        }
        Self {
            y,
            z,
            m,
            buckets,
            bucket_scale,
        }
    }

    /// The interval `eval` uses at `y` (inside the range): the largest `i ≤ n − 2` with
    /// `y_i ≤ y`, found by walking from `start` (any start gives the same answer).
    #[inline]
    fn walk(&self, y: f64, start: usize) -> usize {
        let n = self.y.len();
        let mut i = start.min(n - 2);
        while i + 1 < n - 1 && self.y[i + 1] <= y {
            i += 1;
        }
        while i > 0 && self.y[i] > y {
            i -= 1;
        }
        i
    }

    /// The bucket-index start of [`Self::walk`] for `y` inside the range.
    #[inline]
    fn bucket_start(&self, y: f64) -> usize {
        let j = ((y - self.y[0]) * self.bucket_scale) as usize;
        self.buckets
            .get(j.min(self.buckets.len().saturating_sub(1)))
            .map_or(0, |&i| i as usize)
    }

    /// Knot abscissae.
    pub fn knots_y(&self) -> &[f64] {
        &self.y
    }

    /// Knot ordinates.
    pub fn knots_z(&self) -> &[f64] {
        &self.z
    }

    /// Abscissa range `[y_first, y_last]`.
    pub fn range(&self) -> (f64, f64) {
        (self.y[0], self.y[self.y.len() - 1])
    }

    /// Evaluate at `y`, or `None` outside the knot range (no extrapolation: outside the profile
    /// there is no material).
    pub fn eval(&self, y: f64) -> Option<SplinePoint> {
        let (lo, hi) = self.range();
        if !(y >= lo && y <= hi) {
            return None;
        }
        let i = self.walk(y, self.bucket_start(y));
        Some(self.eval_in(i, y))
    }

    /// `z(y)` alone, bit-identical to [`Self::eval`]`(y).z`, with the knot interval found by
    /// walking from `*hint` (the interval of the previous call) instead of a binary search: for
    /// the monotone scans of the contact-geometry builder this is O(1) a point. `*hint` is
    /// updated; any value is valid (it is clamped). `None` outside the knot range.
    pub(crate) fn value_near(&self, y: f64, hint: &mut usize) -> Option<f64> {
        let (lo, hi) = self.range();
        if !(y >= lo && y <= hi) {
            return None;
        }
        let i = self.walk(y, *hint);
        *hint = i;
        let h = self.y[i + 1] - self.y[i];
        let a = (self.y[i + 1] - y) / h;
        let b = (y - self.y[i]) / h;
        let (m0, m1) = (self.m[i], self.m[i + 1]);
        Some(
            a * self.z[i]
                + b * self.z[i + 1]
                + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * h * h / 6.0,
        )
    }

    fn eval_in(&self, i: usize, y: f64) -> SplinePoint {
        let h = self.y[i + 1] - self.y[i];
        let a = (self.y[i + 1] - y) / h;
        let b = (y - self.y[i]) / h;
        let (m0, m1) = (self.m[i], self.m[i + 1]);
        let z = a * self.z[i]
            + b * self.z[i + 1]
            + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * h * h / 6.0;
        let slope = (self.z[i + 1] - self.z[i]) / h - (3.0 * a * a - 1.0) * h * m0 / 6.0
            + (3.0 * b * b - 1.0) * h * m1 / 6.0;
        let second = a * m0 + b * m1;
        SplinePoint { z, slope, second }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bucket index and the hinted walk find the interval a binary search finds, so
    /// evaluation is bit-identical to it: checked on unevenly spaced knots (clustered, with a
    /// wide gap), at every knot, just beside each knot and at random points, from arbitrary
    /// hints.
    #[test]
    fn interval_search_matches_binary_search() {
        let mut y = vec![0.0];
        let mut state = 12345u64;
        let mut rnd = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for k in 0..400 {
            let step = if (100..110).contains(&k) {
                0.5
            } else {
                1e-3 * (0.1 + rnd())
            };
            y.push(y[y.len() - 1] + step);
        }
        let z: Vec<f64> = y.iter().map(|v| (3.0 * v).sin()).collect();
        let s = CubicSpline::new(y.clone(), z);
        let reference = |t: f64| {
            let n = y.len();
            let i = y.partition_point(|&k| k <= t).clamp(1, n - 1) - 1;
            s.eval_in(i, t)
        };
        let (lo, hi) = s.range();
        let mut points: Vec<f64> = Vec::new();
        for &k in &y {
            points.extend([k, k.next_up(), k.next_down()]);
        }
        points.extend((0..2000).map(|_| lo + (hi - lo) * rnd()));
        let mut hint = 0;
        for (j, &t) in points.iter().enumerate() {
            if !(lo..=hi).contains(&t) {
                assert!(s.eval(t).is_none());
                continue;
            }
            let r = reference(t);
            assert_eq!(s.eval(t), Some(r), "at {t}");
            if j % 7 == 0 {
                hint = (j * 31) % 500;
            }
            assert_eq!(
                s.value_near(t, &mut hint).map(f64::to_bits),
                Some(r.z.to_bits())
            );
        }
    }

    /// A natural spline reproduces a straight line exactly (its second derivatives vanish), and
    /// a cubic `y³` is reproduced to the interpolation error bound `5/384 h⁴ max|z''''|` plus the
    /// end-condition error that decays geometrically (de Boor 1978, ch. IV); we check the
    /// interior to 1e-6 for h = 0.05.
    #[test]
    fn reproduces_line_and_smooth_data() {
        let y: Vec<f64> = (0..50).map(|i| i as f64 * 0.1).collect();
        let z: Vec<f64> = y.iter().map(|v| 0.3 * v - 1.0).collect();
        let s = CubicSpline::new(y, z);
        let p = s.eval(2.345).expect("inside");
        assert!((p.z - (0.3 * 2.345 - 1.0)).abs() < 1e-14);
        assert!((p.slope - 0.3).abs() < 1e-13);
        assert!(p.second.abs() < 1e-12);
        assert!(s.eval(5.0).is_none());

        let y: Vec<f64> = (0..=200).map(|i| i as f64 * 0.05).collect();
        let z: Vec<f64> = y.iter().map(|v| v.sin()).collect();
        let s = CubicSpline::new(y, z);
        for &t in &[3.0_f64, 4.321, 6.5] {
            let p = s.eval(t).expect("inside");
            assert!((p.z - t.sin()).abs() < 1e-6);
            assert!((p.slope - t.cos()).abs() < 1e-5);
            assert!((p.second + t.sin()).abs() < 1e-3);
        }
    }
}
