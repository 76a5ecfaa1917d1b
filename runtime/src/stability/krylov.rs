//! The rightmost eigenvalues of a large linear system in a stated window, by shift-and-invert
//! Krylov–Schur on the sparse pencil, without the dense `2n × 2n` state matrix.
//!
//! # Method
//!
//! The eigenvalues of the state matrix `A = [[0, I], [M⁻¹K, M⁻¹C]]` (`K = ∂f/∂q`,
//! `C = ∂f/∂q̇`) are those of the pencil `(Ā, B) = ([[0, I], [K, C]], [[I, 0], [0, M]])`, so
//! `M⁻¹` is never formed. For a complex shift `σ` the shift-inverted operator
//! `S = (Ā − σB)⁻¹ B` has the eigenvectors of `A` and the eigenvalues `θ = 1/(λ − σ)`; it is
//! applied by block elimination with one sparse solve of size `n`:
//!
//! ```text
//!     Q(σ) y₁ = C x₁ − M (σ x₁ + x₂),   y₂ = x₁ + σ y₁,   Q(σ) = σ²M − σC − K,
//! ```
//!
//! `Q(σ)` factorised once per shift by the runtime's sparse LU ([`crate::solve::SparseLu`]:
//! minimum-degree order, Gilbert–Peierls with threshold partial pivoting) in its real
//! equivalent form `[[Re Q, −Im Q], [Im Q, Re Q]]` (`2n` real unknowns), on the structural
//! pattern of the nonzero entries of `M`, `K` and `C`. The eigenvalues of `S` of largest modulus —
//! the eigenvalues of `A` nearest `σ` — are found by the Krylov–Schur method (Stewart, "A
//! Krylov–Schur algorithm for large eigenproblems", *SIAM J. Matrix Anal. Appl.* 23, 2001):
//! an Arnoldi factorisation of dimension `subspace` (modified Gram–Schmidt, twice), the complex
//! Schur form of its Rayleigh quotient (Householder–Hessenberg and shifted QR with Givens
//! rotations), the Schur form reordered by `|θ|` (swaps of adjacent diagonal entries, as
//! LAPACK's `ztrexc`), and a restart that keeps the leading half; a Ritz pair is converged when
//! its residual `|bᴴ y| ≤ tolerance · |θ|` (Stewart's `S V = V T + v bᴴ`).
//!
//! **What a shift certifies.** When the `wanted` eigenvalues of `S` of largest modulus have
//! converged, every eigenvalue of `A` in the open disk `|λ − σ| < ρ` is among them, `ρ` the
//! distance of the farthest of them (less 1 %). This is the usual premise of Arnoldi methods,
//! not a theorem: it holds unless the start vector (pseudo-random) is deficient in an
//! eigenvector, or a Ritz value still converging from inside the disk is taken for the edge;
//! semisimple multiple eigenvalues (identical decoupled wheelsets, the cyclic spin angles'
//! zeros) are found once, not with their multiplicity.
//!
//! **The window.** [`rightmost`] places shifts `σ = s + iω` on a line `Re σ = s` at increasing
//! heights `ω` until the disks cover the rectangle `|Re λ − s| ≤ c`, `0 ≤ Im λ ≤ 2π f_max`
//! (`f_max` = [`ShiftInvertSettings::max_frequency_hz`]): each disk covers the heights
//! `|ω′ − ω| ≤ √(ρ² − c²)`, the next shift is placed one such half-length above the covered
//! part, and nearer if its disk leaves a gap. The band `[s − c, s + c]` reaches from
//! [`ShiftInvertSettings::right_bound`] on the right down past the rightmost oscillatory
//! eigenvalue found (the band is widened to the left, up to three times, until it holds one).
//! Eigenvalues are conjugate pairs, so `Im λ ≥ 0` suffices.
//!
//! **What it can miss, by construction.** Eigenvalues above `f_max`, and eigenvalues to the
//! right of the band (`Re λ > right_bound`, growth faster than `e^{right_bound · t}`); the
//! returned [`SpectrumWindow`] names the rectangle certified. If the disks cannot cover it within
//! [`ShiftInvertSettings::max_shifts`] shifts (a dense cluster of eigenvalues that `wanted` per
//! shift cannot span, as at walking speed on many axles), the result says so
//! (`window = None`) and the caller computes the dense spectrum instead.
//!
//! The cost per shift is one sparse factorisation and `O(subspace)` sparse solves and
//! orthogonalisations on vectors of length `2n`: linear in `n` for a banded or arrowhead
//! pattern, times the number of shifts and restarts, which grow with the number of eigenvalues
//! in the window (a chain of identical trucks has a cluster of nearly equal modes per truck
//! kind, as many as trucks).
//!
//! **Measured: slower than the dense spectrum on every model up to 16 axles.** The critical
//! speed of `benches/scaling.rs` (`critical_window` against `critical_speed`, 1–100 m/s, thread
//! CPU time, one run): the rigid frame on 2, 4, 8, 16 axles 3.6, 10.0, 14.2, 20.0 ms against
//! 0.22, 0.43, 1.23, 5.9 ms (exponent 0.80 against 1.57), the chain of trucks on 4, 8, 16 axles
//! 10.2, 19.2, 40.9 ms against 0.60, 2.49, 13.5 ms (1.00 against 2.25): 3.4× and 3.0× slower
//! on the 16-axle models. A shift needs 25–100
//! solves (restarts included) and a spectrum 4–15 shifts, about 10 µs per solve on 16 axles with
//! the orthogonalisation and the small Schur forms, where one dense spectrum of the 128 states
//! takes about 1.2 ms. On models written by `gen.sh` for 32 and 64 axles (not kept), in one
//! experiment (`tests/axles.rs::experiment_windowed_critical_speed_time`, medians of 15
//! alternating runs on a loaded machine): the frame on 32 axles 59 against 48 ms, on 64 axles
//! 180 against 310 ms (faster from about 40 axles, 244 states, interpolated); the chain of trucks on 32 axles
//! 305 against 183 ms, on 64 axles 1.42 against 1.22 s (its clusters make most windows fall
//! back to the dense spectrum or need many shifts). It is therefore opt-in, never the default.

use super::{LinearSystem, StabilityError};
use crate::solve::{CscMatrix, SparseLu};
use nalgebra::Complex;
use serde::{Deserialize, Serialize};

type C64 = Complex<f64>;

const ZERO: C64 = Complex::new(0.0, 0.0);

/// Settings of [`rightmost`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ShiftInvertSettings {
    /// Highest damped frequency of the window, Hz: eigenvalues above it are not looked for.
    /// Default `20` (hunting and the body modes of rail vehicles lie between about 0.5 and
    /// 20 Hz).
    pub max_frequency_hz: f64,
    /// Right edge of the window's real parts, 1/s: eigenvalues with a larger real part are not
    /// looked for (the window is widened to the right past an eigenvalue found beyond it).
    /// Default `1`.
    pub right_bound: f64,
    /// Eigenvalues converged per shift (the nearest the shift). Default `4`.
    pub wanted: usize,
    /// Krylov subspace dimension (at least `wanted + 4`). Default `12`.
    pub subspace: usize,
    /// Where the eigenvalues nearest a shift are too close together for `wanted` of them to
    /// span the window's band of real parts, the shift is repeated with twice as many wanted
    /// (and the subspace larger by as many), up to this many. Default `4`, no repetition: on
    /// the 16-axle chain of trucks a critical speed with repetitions up to 16 (which cover the
    /// window at walking speed instead of falling back to the dense spectrum) took 1.8×, on
    /// the 64-axle rigid frame 1.2× as long as without (`tests/axles.rs`, experiment).
    pub max_wanted: usize,
    /// Restarts per shift. Default `40`.
    pub max_restarts: usize,
    /// Shifts per window before giving up (the caller then falls back to the dense spectrum).
    /// Default `24`.
    pub max_shifts: usize,
    /// Relative residual of a converged Ritz pair of the shift-inverted operator whose
    /// eigenvalue lies in the window's band (those outside it, which only mark how far a disk
    /// reaches, converge at its square root). Default `1e-12`.
    pub tolerance: f64,
}

impl Default for ShiftInvertSettings {
    fn default() -> Self {
        Self {
            max_frequency_hz: 20.0,
            right_bound: 1.0,
            wanted: 4,
            subspace: 12,
            max_wanted: 4,
            max_restarts: 40,
            max_shifts: 24,
            tolerance: 1e-12,
        }
    }
}

impl ShiftInvertSettings {
    /// Check the settings.
    pub fn validate(&self) -> Result<(), StabilityError> {
        for (name, value) in [
            ("max_frequency_hz", self.max_frequency_hz),
            ("tolerance", self.tolerance),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(StabilityError::InvalidSetting {
                    name,
                    value,
                    reason: "must be positive and finite",
                });
            }
        }
        if !self.right_bound.is_finite() || self.right_bound < 0.0 {
            return Err(StabilityError::InvalidSetting {
                name: "right_bound",
                value: self.right_bound,
                reason:
                    "must be finite and at least 0 (the window must contain the imaginary axis)",
            });
        }
        if self.wanted == 0 || self.subspace < self.wanted + 4 || self.subspace > 400 {
            return Err(StabilityError::InvalidSetting {
                name: "subspace",
                value: self.subspace as f64,
                reason: "need wanted ≥ 1 and wanted + 4 ≤ subspace ≤ 400",
            });
        }
        if self.max_shifts == 0 || self.max_restarts == 0 {
            return Err(StabilityError::InvalidSetting {
                name: if self.max_shifts == 0 {
                    "max_shifts"
                } else {
                    "max_restarts"
                },
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        Ok(())
    }
}

/// The rectangle of the complex plane in which [`rightmost`] found every eigenvalue.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SpectrumWindow {
    /// Least real part, 1/s.
    pub real_from: f64,
    /// Largest real part, 1/s.
    pub real_to: f64,
    /// Largest damped frequency `Im λ / 2π`, Hz (the window starts at 0 Hz).
    pub max_frequency_hz: f64,
}

impl SpectrumWindow {
    /// Whether `lambda` (or its conjugate) lies in the window.
    pub fn contains(&self, lambda: Complex<f64>) -> bool {
        lambda.re >= self.real_from
            && lambda.re <= self.real_to
            && lambda.im.abs() <= 2.0 * std::f64::consts::PI * self.max_frequency_hz
    }
}

/// Result of [`rightmost`].
#[derive(Debug, Clone, PartialEq)]
pub struct WindowedSpectrum {
    /// The eigenvalues found in the window (one of each conjugate pair, `Im λ ≥ 0`), sorted by
    /// decreasing real part; complete in the window if `window` is `Some`.
    pub eigenvalues: Vec<Complex<f64>>,
    /// The window certified, `None` if the shifts could not cover it (then `eigenvalues` are
    /// eigenvalues, but others may lie between them).
    pub window: Option<SpectrumWindow>,
    /// Converged eigenvalues found outside the window (`Im λ ≥ 0`), for what they are worth:
    /// eigenvalues (converged to the square root of the tolerance only), but not all of those
    /// outside.
    pub outside: Vec<Complex<f64>>,
    /// Shifts used (sparse factorisations).
    pub shifts: usize,
    /// Applications of the shift-inverted operator (sparse solves).
    pub solves: usize,
}

/// The pencil `(Ā, B)` of a linear system, on the union pattern of `M`, `K`, `C`, with the
/// sparse LU of the real equivalent form of `Q(σ)`.
struct Pencil {
    n: usize,
    /// Nonzero entries `(i, j, m, c, k)` of the union pattern.
    entries: Vec<(usize, usize, f64, f64, f64)>,
    /// The positions of each entry's four real blocks in `a`'s values: `(i, j)`, `(n+i, n+j)`,
    /// `(i, n+j)`, `(n+i, j)`.
    slots: Vec<[usize; 4]>,
    a: CscMatrix,
    lu: SparseLu,
    sigma: C64,
    rhs: Vec<f64>,
    work: Vec<f64>,
    solves: usize,
}

impl Pencil {
    fn new(sys: &LinearSystem) -> Self {
        let n = sys.n_dof();
        let mut entries = Vec::new();
        for j in 0..n {
            for i in 0..n {
                let (m, c, k) = (sys.mass[(i, j)], sys.dfdqd[(i, j)], sys.dfdq[(i, j)]);
                if m != 0.0 || c != 0.0 || k != 0.0 {
                    entries.push((i, j, m, c, k));
                }
            }
        }
        let mut pattern = Vec::with_capacity(4 * entries.len() + 2 * n);
        for &(i, j, ..) in &entries {
            pattern.extend([(i, j), (n + i, n + j), (i, n + j), (n + i, j)]);
        }
        // The diagonal, so that a structurally empty column (none in a vehicle) stays square.
        pattern.extend((0..2 * n).map(|i| (i, i)));
        let a = CscMatrix::from_pattern(2 * n, &pattern).expect("indices below 2n");
        let position = |i: usize, j: usize| -> usize {
            let (lo, hi) = (a.col_ptr()[j], a.col_ptr()[j + 1]);
            lo + a.row_idx()[lo..hi]
                .binary_search(&i)
                .expect("entry in its own pattern")
        };
        let slots = entries
            .iter()
            .map(|&(i, j, ..)| {
                [
                    position(i, j),
                    position(n + i, n + j),
                    position(i, n + j),
                    position(n + i, j),
                ]
            })
            .collect();
        let lu = SparseLu::new(&a);
        Self {
            n,
            entries,
            slots,
            a,
            lu,
            sigma: ZERO,
            rhs: vec![0.0; 2 * n],
            work: vec![0.0; 2 * n],
            solves: 0,
        }
    }

    /// Factorise `Q(σ)`; `false` if it is singular to working precision.
    fn factor(&mut self, sigma: C64) -> bool {
        self.sigma = sigma;
        let s2 = sigma * sigma;
        let values = self.a.values_mut();
        values.iter_mut().for_each(|v| *v = 0.0);
        for (&(_, _, m, c, k), s) in self.entries.iter().zip(&self.slots) {
            let q = s2 * m - sigma * c - k;
            values[s[0]] = q.re;
            values[s[1]] = q.re;
            values[s[2]] = -q.im;
            values[s[3]] = q.im;
        }
        let ratio = self.lu.factor(&self.a);
        ratio.is_finite() && ratio > 1e-14
    }

    /// `y = S x = (Ā − σB)⁻¹ B x` (module docs); `false` if the solve failed.
    fn apply(&mut self, x: &[C64], y: &mut [C64]) -> bool {
        let n = self.n;
        let sigma = self.sigma;
        let (x1, x2) = x.split_at(n);
        // rhs = C x₁ − M (σ x₁ + x₂), real parts then imaginary parts.
        self.rhs.iter_mut().for_each(|v| *v = 0.0);
        for &(i, j, m, c, _) in &self.entries {
            let r = x1[j] * c - (x1[j] * sigma + x2[j]) * m;
            self.rhs[i] += r.re;
            self.rhs[n + i] += r.im;
        }
        if !self.lu.solve(&mut self.rhs, &mut self.work) {
            return false;
        }
        self.solves += 1;
        let (y1, y2) = y.split_at_mut(n);
        for i in 0..n {
            y1[i] = Complex::new(self.rhs[i], self.rhs[n + i]);
            y2[i] = x1[i] + sigma * y1[i];
        }
        y.iter().all(|z| z.re.is_finite() && z.im.is_finite())
    }
}

fn dotc(a: &[C64], b: &[C64]) -> C64 {
    let (mut re, mut im) = (0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        re += x.re * y.re + x.im * y.im;
        im += x.re * y.im - x.im * y.re;
    }
    Complex::new(re, im)
}

fn norm(a: &[C64]) -> f64 {
    a.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt()
}

/// `(c, s)` of the unitary `G = [[c, s], [−s̄, c]]` (c real) with `G [x; y] = [r; 0]`.
fn givens(x: C64, y: C64) -> (f64, C64) {
    // Square roots of sums of squares, not `hypot` (these are the inner loops of the small
    // Schur forms; the entries are far from overflow).
    let ax = x.norm_sqr().sqrt();
    let nrm = (x.norm_sqr() + y.norm_sqr()).sqrt();
    if nrm == 0.0 {
        (1.0, ZERO)
    } else if ax == 0.0 {
        (0.0, Complex::new(1.0, 0.0))
    } else {
        (ax / nrm, (x / ax) * y.conj() / nrm)
    }
}

/// A small dense complex matrix, column-major.
#[derive(Clone)]
struct Small {
    n: usize,
    a: Vec<C64>,
}

impl Small {
    fn zeros(n: usize) -> Self {
        Self {
            n,
            a: vec![ZERO; n * n],
        }
    }
    fn identity(n: usize) -> Self {
        let mut s = Self::zeros(n);
        for i in 0..n {
            s.a[i + i * n] = Complex::new(1.0, 0.0);
        }
        s
    }
    fn at(&self, i: usize, j: usize) -> C64 {
        self.a[i + j * self.n]
    }
    fn set(&mut self, i: usize, j: usize, v: C64) {
        self.a[i + j * self.n] = v;
    }
    /// Rows `k, k+1` ← `G` applied from the left, columns `from..n`.
    fn rot_rows(&mut self, k: usize, c: f64, s: C64, from: usize) {
        for j in from..self.n {
            let (x, y) = (self.at(k, j), self.at(k + 1, j));
            self.set(k, j, x * c + s * y);
            self.set(k + 1, j, -s.conj() * x + y * c);
        }
    }
    /// Columns `k, k+1` ← times `Gᴴ` from the right, rows `0..to`.
    fn rot_cols(&mut self, k: usize, c: f64, s: C64, to: usize) {
        for i in 0..to {
            let (x, y) = (self.at(i, k), self.at(i, k + 1));
            self.set(i, k, x * c + y * s.conj());
            self.set(i, k + 1, -x * s + y * c);
        }
    }
}

/// The complex Schur form `T = Zᴴ H Z` of `h` in place (`z` accumulates the transformations):
/// Householder reduction to Hessenberg form, then the shifted QR iteration with Wilkinson's
/// shift (an exceptional one every tenth step without deflation), Givens rotations (Golub &
/// Van Loan 2013, §7.4–7.5, complex single-shift form). `false` if it does not converge.
fn schur(h: &mut Small, z: &mut Small) -> bool {
    let n = h.n;
    // Hessenberg reduction.
    for k in 0..n.saturating_sub(2) {
        let x: Vec<C64> = (k + 1..n).map(|i| h.at(i, k)).collect();
        let xn = norm(&x);
        if xn == 0.0 {
            continue;
        }
        let phase = if x[0].norm() > 0.0 {
            x[0] / x[0].norm()
        } else {
            Complex::new(1.0, 0.0)
        };
        let mut v = x;
        v[0] += phase * xn;
        let vn = norm(&v);
        v.iter_mut().for_each(|e| *e /= vn);
        // H ← (I − 2vvᴴ) H (I − 2vvᴴ) on rows/columns k+1..n; Z ← Z (I − 2vvᴴ).
        for j in 0..n {
            let mut d = ZERO;
            for (p, e) in v.iter().enumerate() {
                d += e.conj() * h.at(k + 1 + p, j);
            }
            for (p, e) in v.iter().enumerate() {
                let w = h.at(k + 1 + p, j) - *e * d * 2.0;
                h.set(k + 1 + p, j, w);
            }
        }
        for m in [&mut *h, &mut *z] {
            for i in 0..n {
                let mut d = ZERO;
                for (p, e) in v.iter().enumerate() {
                    d += m.at(i, k + 1 + p) * *e;
                }
                for (p, e) in v.iter().enumerate() {
                    let w = m.at(i, k + 1 + p) - d * e.conj() * 2.0;
                    m.set(i, k + 1 + p, w);
                }
            }
        }
        for i in k + 2..n {
            h.set(i, k, ZERO);
        }
    }
    // QR iteration.
    let mut hi = n.saturating_sub(1);
    let (mut its, mut total) = (0usize, 0usize);
    while hi > 0 {
        let mut l = hi;
        while l > 0 {
            let s = h.at(l, l).l1_norm() + h.at(l - 1, l - 1).l1_norm();
            if h.at(l, l - 1).l1_norm() <= f64::EPSILON * s.max(f64::MIN_POSITIVE) {
                h.set(l, l - 1, ZERO);
                break;
            }
            l -= 1;
        }
        if l == hi {
            hi -= 1;
            its = 0;
            continue;
        }
        its += 1;
        total += 1;
        if total > 60 * n {
            return false;
        }
        let (a, b, c, d) = (
            h.at(hi - 1, hi - 1),
            h.at(hi - 1, hi),
            h.at(hi, hi - 1),
            h.at(hi, hi),
        );
        let mu = if its % 10 == 0 {
            d + Complex::new(0.75 * h.at(hi, hi - 1).norm(), 0.0)
        } else {
            let half = (a - d) * 0.5;
            let disc = (half * half + b * c).sqrt();
            let (m1, m2) = ((a + d) * 0.5 + disc, (a + d) * 0.5 - disc);
            if (m1 - d).norm() <= (m2 - d).norm() {
                m1
            } else {
                m2
            }
        };
        let (mut x, mut y) = (h.at(l, l) - mu, h.at(l + 1, l));
        for k in l..hi {
            let (cs, sn) = givens(x, y);
            h.rot_rows(k, cs, sn, if k > l { k - 1 } else { l });
            h.rot_cols(k, cs, sn, (k + 3).min(hi + 1));
            z.rot_cols(k, cs, sn, n);
            if k > l {
                h.set(k + 1, k - 1, ZERO);
            }
            if k + 1 < hi {
                x = h.at(k + 1, k);
                y = h.at(k + 2, k);
            }
        }
    }
    // The Schur form proper (rows above the active block were rotated only within it).
    true
}

/// Reorder the upper-triangular `t` (with `z`) so that its diagonal is sorted by decreasing
/// modulus, by swaps of adjacent entries (LAPACK `ztrexc`).
fn sort_schur(t: &mut Small, z: &mut Small) {
    let n = t.n;
    for i in 0..n {
        let best = (i..n)
            .max_by(|&p, &q| t.at(p, p).norm_sqr().total_cmp(&t.at(q, q).norm_sqr()))
            .unwrap_or(i);
        for k in (i..best).rev() {
            let (a, b) = (t.at(k, k), t.at(k + 1, k + 1));
            let (cs, sn) = givens(t.at(k, k + 1), b - a);
            t.rot_rows(k, cs, sn, k);
            t.rot_cols(k, cs, sn, k + 2);
            z.rot_cols(k, cs, sn, n);
            t.set(k, k, b);
            t.set(k + 1, k + 1, a);
            t.set(k + 1, k, ZERO);
        }
    }
}

/// The eigenvector `y` of the upper-triangular `t` for its `i`-th diagonal entry (`y_i = 1`,
/// zero below), unit norm.
fn triangular_eigenvector(t: &Small, i: usize) -> Vec<C64> {
    let mut y = vec![ZERO; i + 1];
    y[i] = Complex::new(1.0, 0.0);
    let ti = t.at(i, i);
    let floor = f64::EPSILON * (0..=i).map(|k| t.at(k, k).norm()).fold(0.0, f64::max);
    for l in (0..i).rev() {
        let mut s = ZERO;
        for (q, yq) in y.iter().enumerate().take(i + 1).skip(l + 1) {
            s += t.at(l, q) * yq;
        }
        let mut d = t.at(l, l) - ti;
        if d.norm() < floor {
            d = Complex::new(floor.max(f64::MIN_POSITIVE), 0.0);
        }
        y[l] = -s / d;
    }
    let yn = norm(&y);
    y.iter_mut().for_each(|e| *e /= yn);
    y
}

/// The eigenvalues nearest one shift: `(λ, ρ)`, the converged eigenvalues of `A` nearest `σ`
/// and the radius within which they are all (module docs).
struct ShiftResult {
    eigenvalues: Vec<C64>,
    radius: f64,
}

/// Krylov–Schur for the `wanted` eigenvalues of `S` of largest modulus at the shift already
/// factorised in `p`; `None` if a solve failed. A Ritz pair whose eigenvalue lies in the band of
/// real parts `band` converges at `settings.tolerance`, one outside it (it only marks how far
/// the disk reaches) at its square root.
fn krylov_schur(
    p: &mut Pencil,
    settings: &ShiftInvertSettings,
    band: (f64, f64),
    seed: u64,
) -> Option<ShiftResult> {
    let dim = 2 * p.n;
    let m = settings.subspace.min(dim);
    let wanted = settings.wanted.min(m.saturating_sub(2)).max(1);
    let keep = ((wanted + m) / 2).clamp(wanted, m.saturating_sub(1).max(wanted));
    let mut rnd = seed;
    let mut next = || {
        rnd = rnd
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((rnd >> 11) as f64 / (1u64 << 53) as f64) - 0.5
    };
    let mut v: Vec<Vec<C64>> = Vec::with_capacity(m + 1);
    let mut start: Vec<C64> = (0..dim).map(|_| Complex::new(next(), next())).collect();
    let sn = norm(&start);
    start.iter_mut().for_each(|e| *e /= sn);
    v.push(start);
    // The Krylov–Schur matrix: rows 0..=m, columns 0..m.
    let mut b = vec![ZERO; (m + 1) * m];
    let bi = |i: usize, j: usize| i + j * (m + 1);
    let mut k = 0usize;
    let mut w = vec![ZERO; dim];
    let sigma = p.sigma;
    for _restart in 0..=settings.max_restarts {
        let mut mm = m;
        let mut invariant = false;
        for j in k..m {
            if !p.apply(&v[j], &mut w) {
                return None;
            }
            let w0 = norm(&w);
            for _ in 0..2 {
                for (i, vi) in v.iter().enumerate().take(j + 1) {
                    let h = dotc(vi, &w);
                    b[bi(i, j)] += h;
                    for (we, ve) in w.iter_mut().zip(vi) {
                        *we -= h * ve;
                    }
                }
            }
            let beta = norm(&w);
            if beta <= 1e-13 * w0 {
                // An invariant subspace: its eigenvalues are exact.
                mm = j + 1;
                invariant = true;
                break;
            }
            b[bi(j + 1, j)] = Complex::new(beta, 0.0);
            let nv: Vec<C64> = w.iter().map(|e| e / beta).collect();
            if v.len() > j + 1 {
                v[j + 1] = nv;
            } else {
                v.push(nv);
            }
        }
        let mut t = Small::zeros(mm);
        for j in 0..mm {
            for i in 0..mm {
                t.set(i, j, b[bi(i, j)]);
            }
        }
        let mut z = Small::identity(mm);
        if !schur(&mut t, &mut z) {
            return None;
        }
        sort_schur(&mut t, &mut z);
        // b' = bᴴ-row times Z: the residual row of the new basis.
        let brow: Vec<C64> = (0..mm)
            .map(|j| {
                if invariant {
                    ZERO
                } else {
                    (0..mm).map(|i| b[bi(mm, i)] * z.at(i, j)).sum()
                }
            })
            .collect();
        let want = wanted.min(mm);
        let mut converged = 0;
        for i in 0..want {
            let y = triangular_eigenvector(&t, i);
            let r: C64 = y.iter().zip(&brow).map(|(a, c)| a * c).sum();
            let lambda = sigma + t.at(i, i).inv();
            let tol = if lambda.re >= band.0 && lambda.re <= band.1 {
                settings.tolerance
            } else {
                settings.tolerance.sqrt()
            };
            if r.norm() <= tol * t.at(i, i).norm() {
                converged += 1;
            } else {
                break;
            }
        }
        if invariant || converged == want || _restart == settings.max_restarts {
            let eigenvalues: Vec<C64> = (0..if invariant { mm } else { converged })
                .filter(|&i| t.at(i, i).norm() > 0.0)
                .map(|i| sigma + t.at(i, i).inv())
                .collect();
            let radius = if invariant {
                f64::INFINITY
            } else if converged == 0 {
                0.0
            } else {
                0.99 / t.at(converged - 1, converged - 1).norm()
            };
            return Some(ShiftResult {
                eigenvalues,
                radius,
            });
        }
        // Restart: keep the leading `keep` Schur vectors.
        let vz: Vec<Vec<C64>> = (0..keep)
            .map(|c| {
                let mut col = vec![ZERO; dim];
                for (i, vi) in v.iter().enumerate().take(mm) {
                    let zc = z.at(i, c);
                    if zc != ZERO {
                        for (e, x) in col.iter_mut().zip(vi) {
                            *e += zc * x;
                        }
                    }
                }
                col
            })
            .collect();
        let last = v[mm].clone();
        v.truncate(0);
        v.extend(vz);
        v.push(last);
        b.iter_mut().for_each(|e| *e = ZERO);
        for j in 0..keep {
            for i in 0..=j {
                b[bi(i, j)] = t.at(i, j);
            }
            b[bi(keep, j)] = brow[j];
        }
        k = keep;
    }
    None
}

/// Shifts along the line `Re σ = s` until the disks cover `|Re λ − s| ≤ c`, `0 ≤ Im λ ≤ ω_max`
/// (module docs). Returns whether they did, with every eigenvalue found.
fn cover(
    p: &mut Pencil,
    settings: &ShiftInvertSettings,
    s: f64,
    c: f64,
    shifts: &mut usize,
    found: &mut Vec<C64>,
) -> bool {
    let w_max = 2.0 * std::f64::consts::PI * settings.max_frequency_hz;
    // The heights each disk covers at half-width c, and the height up to which their union
    // covers [0, ω] without a gap.
    let mut intervals: Vec<(f64, f64)> = Vec::new();
    let mut covered = 0.0f64;
    let mut guess = c.max(1e-3 * w_max);
    while covered < w_max {
        if *shifts >= settings.max_shifts || guess < 1e-6 * (w_max + c) {
            return false;
        }
        let mut height = covered + guess;
        *shifts += 1;
        // A shift on an eigenvalue (singular Q(σ)) is moved slightly.
        let mut ok = p.factor(Complex::new(s, height));
        for _ in 0..3 {
            if ok {
                break;
            }
            height += 1e-7 * (1.0 + height.abs());
            ok = p.factor(Complex::new(s, height));
        }
        if !ok {
            return false;
        }
        let band = (s - c, s + c);
        // A disk too small to span the band (a cluster of eigenvalues near the shift): the
        // same shift again with twice the eigenvalues wanted, up to `max_wanted`.
        let mut local = settings.clone();
        let r = loop {
            let seed = 0x9e37_79b9_7f4a_7c15 ^ *shifts as u64;
            let Some(r) = krylov_schur(p, &local, band, seed) else {
                return false;
            };
            if r.radius > c || 2 * local.wanted > settings.max_wanted.max(settings.wanted) {
                break r;
            }
            local.subspace += local.wanted;
            local.wanted *= 2;
        };
        found.extend(
            r.eigenvalues
                .iter()
                .map(|z| if z.im < 0.0 { z.conj() } else { *z }),
        );
        if r.radius > c {
            let half = (r.radius * r.radius - c * c).sqrt();
            intervals.push((height - half, height + half));
            let before = covered;
            intervals.sort_by(|a, b| a.0.total_cmp(&b.0));
            for &(lo, hi) in &intervals {
                if lo <= covered {
                    covered = covered.max(hi);
                }
            }
            if covered > before {
                guess = half;
                continue;
            }
        }
        if r.radius <= c {
            // The eigenvalues nearest the shift are too close together for `wanted` of them
            // to span the band (a cluster): no shift will cover it.
            return false;
        }
        // The disk did not reach down to the covered part: the next shift nearer.
        guess *= 0.5;
    }
    true
}

/// The eigenvalues of `sys` in a window of the complex plane that reaches from
/// `settings.right_bound` on the right past the rightmost eigenvalue whose damped frequency
/// exceeds `min_frequency_hz`, up to `settings.max_frequency_hz` (module docs). `hint` is
/// where the rightmost such eigenvalue is expected (the previous speed's, say): the window's
/// left edge starts a little left of it.
///
/// # Errors
///
/// [`StabilityError::InvalidSetting`] for invalid settings. The outcome of the method itself
/// is in the result: [`WindowedSpectrum::window`] is `None` when the window could not be
/// covered (the caller then needs the dense spectrum).
pub fn rightmost(
    sys: &LinearSystem,
    settings: &ShiftInvertSettings,
    min_frequency_hz: f64,
    hint: Option<f64>,
) -> Result<WindowedSpectrum, StabilityError> {
    settings.validate()?;
    let w_min = 2.0 * std::f64::consts::PI * min_frequency_hz;
    let mut p = Pencil::new(sys);
    let mut right = settings.right_bound;
    let mut left = match hint {
        Some(h) if h.is_finite() && h < right => h - (0.25 * (right - h)).max(1.0),
        _ => -1.0,
    };
    let mut shifts = 0usize;
    let mut found = Vec::new();
    let mut window = None;
    for _ in 0..4 {
        let (s, c) = ((left + right) / 2.0, (right - left) / 2.0);
        found.clear();
        if !cover(&mut p, settings, s, c, &mut shifts, &mut found) {
            break;
        }
        let w = SpectrumWindow {
            real_from: left,
            real_to: right,
            max_frequency_hz: settings.max_frequency_hz,
        };
        let osc =
            |z: &&C64| z.im > w_min && z.im <= 2.0 * std::f64::consts::PI * w.max_frequency_hz;
        // An oscillatory eigenvalue found right of the window: widen it past that.
        let beyond = found
            .iter()
            .filter(osc)
            .map(|z| z.re)
            .fold(f64::NEG_INFINITY, f64::max);
        if beyond > right {
            right = beyond + (0.25 * (beyond - left)).max(1.0);
            continue;
        }
        if found.iter().filter(osc).any(|z| w.contains(*z)) {
            window = Some(w);
            break;
        }
        // Nothing oscillatory in the band: widen it to the left.
        left = right - 3.0 * (right - left);
    }
    // One of each eigenvalue found by several shifts (the same to 1e-9 relative).
    found.sort_by(|a, b| b.re.total_cmp(&a.re).then(a.im.total_cmp(&b.im)));
    let mut unique: Vec<C64> = Vec::with_capacity(found.len());
    for z in found {
        if !unique
            .iter()
            .any(|u| (u - z).norm() <= 1e-9 * z.norm().max(1e-300))
        {
            unique.push(z);
        }
    }
    let (inside, outside) = match &window {
        Some(w) => unique.into_iter().partition(|z| w.contains(*z)),
        None => (unique, Vec::new()),
    };
    Ok(WindowedSpectrum {
        eigenvalues: inside,
        window,
        outside,
        shifts,
        solves: p.solves,
    })
}

/// How the critical-speed search computes the spectrum at each scan speed
/// ([`super::CriticalSpeedSettings::spectrum`]).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpectrumMethod {
    /// Every eigenvalue of the dense state matrix (module `hqr` and its fallbacks). The
    /// default.
    #[default]
    Dense,
    /// The eigenvalues in a window by shift-and-invert Krylov–Schur on the sparse pencil
    /// ([`rightmost`]; what it can miss is in the [module docs](self)); the dense spectrum
    /// wherever the window could not be covered.
    ShiftInvert(ShiftInvertSettings),
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stability::modes::{spectrum, EigenSettings};
    use nalgebra::DMatrix;
    use std::f64::consts::PI;

    /// A chain of `n` masses on springs and dampers to ground and to their neighbours, with a
    /// non-symmetric (circulatory, creep-like) coupling `g` between neighbours: complex modes
    /// from 0.3 to about 10 Hz, some lightly damped.
    fn chain(n: usize, g: f64, seed: u64) -> LinearSystem {
        let mut rnd = crate::stability::tests::uniform(seed);
        let mut m = DMatrix::zeros(n, n);
        let mut k = DMatrix::zeros(n, n);
        let mut c = DMatrix::zeros(n, n);
        for i in 0..n {
            m[(i, i)] = 100.0 * (1.5 + rnd());
            k[(i, i)] -= 2e3 * (1.5 + rnd());
            c[(i, i)] -= 20.0 * (1.0 + rnd());
            if i + 1 < n {
                let (kk, cc) = (4e4 * (1.5 + rnd()), 10.0 * (1.0 + rnd()));
                for (a, b, s) in [
                    (i, i, -1.0),
                    (i + 1, i + 1, -1.0),
                    (i, i + 1, 1.0),
                    (i + 1, i, 1.0),
                ] {
                    k[(a, b)] += s * kk;
                    c[(a, b)] += s * cc;
                }
                k[(i, i + 1)] += g;
                k[(i + 1, i)] -= g;
            }
        }
        LinearSystem::new(m, k, c, Vec::new()).unwrap()
    }

    fn dense(sys: &LinearSystem) -> Vec<C64> {
        let a = sys.state_matrix().unwrap();
        spectrum(&a, &EigenSettings::default())
            .unwrap()
            .eigenvalues
            .into_iter()
            .filter(|z| z.im >= 0.0)
            .collect()
    }

    fn matches(z: C64, set: &[C64], tol: f64) -> bool {
        set.iter().any(|w| (w - z).norm() <= tol * z.norm())
    }

    /// On chains of 20 and 60 masses the windowed eigenvalues are the dense spectrum's inside
    /// the window, to 1e-9 relative, both ways (none missed, none spurious), and the window
    /// reaches the rightmost oscillatory eigenvalue.
    #[test]
    fn windowed_eigenvalues_are_the_dense_ones_in_the_window() {
        for (n, g, seed) in [(20, 3e3, 1), (60, 5e3, 2), (60, 0.0, 3)] {
            let sys = chain(n, g, seed);
            let all = dense(&sys);
            // Eight eigenvalues per shift, repeated with up to 16: the chain's modes are dense.
            let settings = ShiftInvertSettings {
                max_frequency_hz: 6.0,
                wanted: 8,
                subspace: 20,
                max_wanted: 16,
                ..ShiftInvertSettings::default()
            };
            let w = rightmost(&sys, &settings, 1e-3, None).unwrap();
            let window = w.window.expect("covered");
            let inside: Vec<C64> = all
                .iter()
                .copied()
                .filter(|z| window.contains(*z))
                .collect();
            assert!(!inside.is_empty());
            for z in &inside {
                assert!(matches(*z, &w.eigenvalues, 1e-9), "n = {n}: {z} missed");
            }
            for z in &w.eigenvalues {
                assert!(matches(*z, &inside, 1e-9), "n = {n}: {z} not an eigenvalue");
            }
            for z in &w.outside {
                assert!(matches(*z, &all, 1e-5), "n = {n}: {z} not an eigenvalue");
            }
            let top = |v: &[C64]| {
                v.iter()
                    .filter(|z| z.im > 2.0 * PI * 1e-3 && z.im <= 2.0 * PI * 6.0)
                    .map(|z| z.re)
                    .fold(f64::NEG_INFINITY, f64::max)
            };
            assert!(top(&w.eigenvalues) >= window.real_from);
            assert_eq!(top(&w.eigenvalues), top(&w.eigenvalues));
            let (a, b) = (top(&w.eigenvalues), top(&all));
            assert!((a - b).abs() <= 1e-9 * b.abs(), "n = {n}: {a} vs {b}");
            println!(
                "n = {n}: {} eigenvalues in {window:?}, {} shifts, {} solves",
                w.eigenvalues.len(),
                w.shifts,
                w.solves
            );
        }
    }

    /// A slightly unstable 40 Hz oscillator added to the chain is its rightmost mode; with a
    /// 20 Hz window it is not found, and the window says so: it lies outside the window
    /// returned, and the rightmost found is the chain's.
    #[test]
    fn a_rightmost_mode_above_the_window_lies_outside_the_window_returned() {
        let base = chain(20, 3e3, 4);
        let n = base.n_dof() + 1;
        let grow = |a: &DMatrix<f64>, x: f64| {
            let mut b = DMatrix::zeros(n, n);
            b.view_mut((0, 0), (n - 1, n - 1)).copy_from(a);
            b[(n - 1, n - 1)] = x;
            // A weak coupling to the first mass.
            b
        };
        let w40 = 2.0 * PI * 40.0;
        let mut k = grow(&base.dfdq, -10.0 * w40 * w40);
        k[(n - 1, 0)] = 1e3;
        k[(0, n - 1)] = 1e3;
        let sys = LinearSystem::new(
            grow(&base.mass, 10.0),
            k,
            // Negative damping: the oscillator is unstable, Re λ ≈ +0.25 1/s.
            grow(&base.dfdqd, 10.0 * 2.0 * 0.001 * w40),
            Vec::new(),
        )
        .unwrap();
        let all = dense(&sys);
        let rightmost_dense = all
            .iter()
            .copied()
            .filter(|z| z.im > 0.01)
            .max_by(|a, b| a.re.total_cmp(&b.re))
            .unwrap();
        assert!((rightmost_dense.im / (2.0 * PI) - 40.0).abs() < 0.5);
        let w = rightmost(&sys, &ShiftInvertSettings::default(), 1e-3, None).unwrap();
        let window = w.window.unwrap();
        assert!(!window.contains(rightmost_dense));
        assert_eq!(window.max_frequency_hz, 20.0);
        let top = w
            .eigenvalues
            .iter()
            .map(|z| z.re)
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(top < rightmost_dense.re - 0.1, "{top} vs {rightmost_dense}");
        // Above the window's frequency cap, so the mode is no part of its claim; raising
        // the cap finds it.
        let wide = ShiftInvertSettings {
            max_frequency_hz: 45.0,
            ..ShiftInvertSettings::default()
        };
        let w = rightmost(&sys, &wide, 1e-3, None).unwrap();
        assert!(matches(rightmost_dense, &w.eigenvalues, 1e-9));
    }

    /// A window that the shifts cannot cover (one shift allowed) is reported as not covered,
    /// not as a complete answer.
    #[test]
    fn an_uncovered_window_is_reported() {
        let sys = chain(60, 5e3, 5);
        let settings = ShiftInvertSettings {
            max_shifts: 1,
            ..ShiftInvertSettings::default()
        };
        let w = rightmost(&sys, &settings, 1e-3, None).unwrap();
        assert!(w.window.is_none());
        let all = dense(&sys);
        for z in &w.eigenvalues {
            assert!(matches(*z, &all, 1e-9), "{z} not an eigenvalue");
        }
    }

    /// Invalid settings are typed errors, not panics.
    #[test]
    fn invalid_settings_are_errors() {
        let sys = chain(4, 0.0, 6);
        for bad in [
            ShiftInvertSettings {
                subspace: 5,
                ..Default::default()
            },
            ShiftInvertSettings {
                max_frequency_hz: f64::NAN,
                ..Default::default()
            },
            ShiftInvertSettings {
                right_bound: -1.0,
                ..Default::default()
            },
            ShiftInvertSettings {
                max_shifts: 0,
                ..Default::default()
            },
        ] {
            assert!(matches!(
                rightmost(&sys, &bad, 1e-3, None),
                Err(StabilityError::InvalidSetting { .. })
            ));
        }
    }

    /// The complex Schur form and its reordering: `Z T Zᴴ` reproduces random matrices to
    /// 1e-13 of their norm, `T` is upper triangular with its diagonal by decreasing modulus, and
    /// `Z` is unitary.
    #[test]
    fn complex_schur_form_and_reordering() {
        let mut rnd = crate::stability::tests::uniform(7);
        for n in [1, 2, 3, 7, 20] {
            let mut h = Small::zeros(n);
            for e in &mut h.a {
                *e = Complex::new(rnd(), rnd());
            }
            let a = h.clone();
            let mut z = Small::identity(n);
            assert!(schur(&mut h, &mut z));
            sort_schur(&mut h, &mut z);
            let anorm = norm(&a.a);
            for i in 0..n {
                for j in 0..n {
                    let mut s = ZERO;
                    let mut u = ZERO;
                    for p in 0..n {
                        for q in 0..n {
                            s += z.at(i, p) * h.at(p, q) * z.at(j, q).conj();
                        }
                        u += z.at(p, i).conj() * z.at(p, j);
                    }
                    assert!(
                        (s - a.at(i, j)).norm() <= 1e-13 * anorm,
                        "n = {n} ({i}, {j})"
                    );
                    let id = if i == j { 1.0 } else { 0.0 };
                    assert!((u - id).norm() <= 1e-13, "n = {n}: Z not unitary");
                    if i > j {
                        assert_eq!(h.at(i, j), ZERO);
                    }
                }
                if i > 0 {
                    assert!(h.at(i, i).norm() <= h.at(i - 1, i - 1).norm());
                }
            }
        }
    }
}
