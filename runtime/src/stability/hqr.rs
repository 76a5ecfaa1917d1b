//! Eigenvalues (only) of a small dense real matrix: balancing, Householder reduction to upper
//! Hessenberg form and the Francis implicit double-shift QR iteration.
//!
//! The critical-speed scan needs nothing but the eigenvalues of the `2n × 2n` state matrix at
//! each speed (shapes are computed later, for a few modes only). nalgebra's `Schur` always forms
//! the orthogonal factor when an iteration limit is wanted, updates whole rows and columns
//! outside the active window and has no exceptional shifts; this routine does the
//! eigenvalues-only work — every similarity transformation is applied only to the active,
//! undeflated window `[lo, hi]` — with exceptional shifts, on one flat column-major array.
//!
//! Algorithms (no code is taken from elsewhere):
//! * balancing: Parlett & Reinsch, *Numer. Math.* 13 (1969) 293–304 — diagonal similarity by
//!   powers of 2 (exact in binary floating point) so that each row and column have comparable
//!   1-norms, which reduces the rounding error of the eigenvalues of badly scaled matrices
//!   (state matrices mix m, rad, N/m and kg);
//! * Hessenberg reduction: Golub & Van Loan, *Matrix Computations*, 4th ed., Alg. 7.4.2;
//! * Francis double-shift step: ibid., Alg. 7.5.1, with deflation when
//!   `|h(k, k−1)| ≤ tol (|h(k−1, k−1)| + |h(k, k)|)` (§7.5.1) and the ad hoc exceptional shift
//!   `s = 1.5 w, t = w²`, `w = |h(hi, hi−1)| + |h(hi−1, hi−2)|`, after 10 and 20 iterations
//!   without deflation (Wilkinson & Reinsch, *Handbook for Automatic Computation* II (1971),
//!   procedure hqr; §7.5.6).
//!
//! The result is checked against nalgebra's `Schur` in the tests below.

use nalgebra::{Complex, DMatrix};
use std::cell::RefCell;

/// Column-major square matrix with `(row, col)` indexing.
struct Square {
    n: usize,
    a: Vec<f64>,
}

impl Square {
    #[inline(always)]
    fn at(&self, i: usize, j: usize) -> f64 {
        self.a[i + j * self.n]
    }
    #[inline(always)]
    fn at_mut(&mut self, i: usize, j: usize) -> &mut f64 {
        &mut self.a[i + j * self.n]
    }
}

/// `Σ |a[start + k·stride]|` over `k < count`, in four interleaved partial sums (so that the
/// additions overlap instead of waiting on one another).
#[inline(always)]
fn abs_sum(a: &[f64], start: usize, stride: usize, count: usize) -> f64 {
    let mut acc = [0.0f64; 4];
    let mut k = 0;
    while k + 4 <= count {
        for (m, s) in acc.iter_mut().enumerate() {
            *s += a[start + (k + m) * stride].abs();
        }
        k += 4;
    }
    for k in k..count {
        acc[0] += a[start + k * stride].abs();
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3])
}

/// Diagonal similarity `D⁻¹ A D` by powers of 2 balancing row and column norms (Parlett &
/// Reinsch's iteration; the off-diagonal 1-norms are summed in four partial sums, so they
/// may differ from a sequential sum by rounding, which can only move a power-of-2 factor at a
/// threshold — the balanced matrix is a similarity of `A` exactly either way).
fn balance(m: &mut Square) {
    const RADIX: f64 = 2.0;
    let n = m.n;
    let a = &mut m.a[..n * n];
    let mut done = false;
    let mut sweeps = 0;
    while !done && sweeps < 100 {
        done = true;
        sweeps += 1;
        for i in 0..n {
            // Column i (contiguous) and row i (stride n), without the diagonal.
            let c0 = abs_sum(a, i * n, 1, i) + abs_sum(a, i * n + i + 1, 1, n - i - 1);
            let r = abs_sum(a, i, n, i) + abs_sum(a, i + (i + 1) * n, n, n - i - 1);
            let mut c = c0;
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let s = c + r;
            let mut f = 1.0;
            let mut g = r / RADIX;
            while c < g {
                f *= RADIX;
                c *= RADIX * RADIX;
            }
            g = r * RADIX;
            while c > g {
                f /= RADIX;
                c /= RADIX * RADIX;
            }
            if (c + r) / f < 0.95 * s {
                done = false;
                let inv = 1.0 / f;
                for x in a[i..].iter_mut().step_by(n) {
                    *x *= inv;
                }
                for x in &mut a[i * n..(i + 1) * n] {
                    *x *= f;
                }
            }
        }
    }
}

/// Householder vector of `x` (length 2 or 3): `(v, β)` with `(I − β v vᵀ) x = ∓‖x‖ e₁`, or
/// `None` if `x` already has that form.
#[inline(always)]
fn householder<const K: usize>(x: [f64; K]) -> Option<([f64; K], f64)> {
    let tail: f64 = x[1..].iter().map(|v| v * v).sum();
    if tail == 0.0 {
        return None;
    }
    let norm = (x[0] * x[0] + tail).sqrt();
    let alpha = if x[0] >= 0.0 { -norm } else { norm };
    let mut v = x;
    v[0] -= alpha;
    let vv = v[0] * v[0] + tail;
    Some((v, 2.0 / vv))
}

/// Apply `I − β v vᵀ` from the left to rows `r0..r0+K`, columns `c0..=c1`.
#[inline(always)]
fn reflect_left<const K: usize>(
    m: &mut Square,
    v: &[f64; K],
    beta: f64,
    r0: usize,
    c0: usize,
    c1: usize,
) {
    let n = m.n;
    for j in c0..=c1 {
        let col: &mut [f64; K] = (&mut m.a[j * n + r0..j * n + r0 + K]).try_into().unwrap();
        let s = beta * v.iter().zip(col.iter()).map(|(a, b)| a * b).sum::<f64>();
        for (c, &vk) in col.iter_mut().zip(v) {
            *c -= s * vk;
        }
    }
}

/// Apply `I − β v vᵀ` from the right to columns `c0..c0+K` (`K` = 2 or 3), rows `r0..=r1`:
/// one pass over the rows, each row's `w = Σ_k a(i, c0+k) v_k` (summed in the order of `k`)
/// and then `a(i, c0+k) −= w (β v_k)`, the `K` columns as disjoint slices (no bounds checks in
/// the loop, which the compiler vectorises over the rows).
#[inline(always)]
fn reflect_right<const K: usize>(
    m: &mut Square,
    v: &[f64; K],
    beta: f64,
    c0: usize,
    r0: usize,
    r1: usize,
) {
    let n = m.n;
    let cols = &mut m.a[c0 * n..(c0 + K) * n];
    let (a0, rest) = cols.split_at_mut(n);
    let a0 = &mut a0[r0..=r1];
    let bv: [f64; K] = std::array::from_fn(|k| beta * v[k]);
    if K == 2 {
        let a1 = &mut rest[r0..=r1];
        for (x0, x1) in a0.iter_mut().zip(a1.iter_mut()) {
            let w = *x0 * v[0] + *x1 * v[1];
            *x0 -= w * bv[0];
            *x1 -= w * bv[1];
        }
    } else {
        let (a1, a2) = rest.split_at_mut(n);
        let (a1, a2) = (&mut a1[r0..=r1], &mut a2[r0..=r1]);
        for ((x0, x1), x2) in a0.iter_mut().zip(a1.iter_mut()).zip(a2.iter_mut()) {
            let w = *x0 * v[0] + *x1 * v[1] + *x2 * v[2];
            *x0 -= w * bv[0];
            *x1 -= w * bv[1];
            *x2 -= w * bv[2];
        }
    }
}

/// Reduce to upper Hessenberg form in place (the orthogonal factor is not formed); `v` and `w`
/// are scratch.
fn hessenberg(m: &mut Square, v: &mut Vec<f64>, w: &mut Vec<f64>) {
    let n = m.n;
    if n < 3 {
        return;
    }
    v.clear();
    v.resize(n, 0.0);
    w.clear();
    w.resize(n, 0.0);
    for k in 0..n - 2 {
        // x = A[k+1.., k]
        let len = n - k - 1;
        let x = &m.a[k * n + k + 1..(k + 1) * n];
        let tail: f64 = x[1..].iter().map(|t| t * t).sum();
        if tail == 0.0 {
            continue;
        }
        let x0 = x[0];
        let norm = (x0 * x0 + tail).sqrt();
        let alpha = if x0 >= 0.0 { -norm } else { norm };
        let v = &mut v[..len];
        v.copy_from_slice(x);
        v[0] = x0 - alpha;
        let beta = 2.0 / (v[0] * v[0] + tail);
        // Left: rows k+1.., columns k+1.. (column k is set exactly below). Four columns at a
        // time: their dot products with v are four independent sums (each still summed in
        // row order), which the processor overlaps.
        let mut j = k + 1;
        while j + 4 <= n {
            let block = &mut m.a[j * n..(j + 4) * n];
            let (c0, rest) = block.split_at_mut(n);
            let (c1, rest) = rest.split_at_mut(n);
            let (c2, c3) = rest.split_at_mut(n);
            let (c0, c1, c2, c3) = (
                &mut c0[k + 1..],
                &mut c1[k + 1..],
                &mut c2[k + 1..],
                &mut c3[k + 1..],
            );
            let (mut s0, mut s1, mut s2, mut s3) = (-0.0, -0.0, -0.0, -0.0);
            for i in 0..len {
                let vi = v[i];
                s0 += c0[i] * vi;
                s1 += c1[i] * vi;
                s2 += c2[i] * vi;
                s3 += c3[i] * vi;
            }
            let (s0, s1, s2, s3) = (beta * s0, beta * s1, beta * s2, beta * s3);
            for i in 0..len {
                let vi = v[i];
                c0[i] -= s0 * vi;
                c1[i] -= s1 * vi;
                c2[i] -= s2 * vi;
                c3[i] -= s3 * vi;
            }
            j += 4;
        }
        for j in j..n {
            let col = &mut m.a[j * n + k + 1..(j + 1) * n];
            let s: f64 = beta * col.iter().zip(v.iter()).map(|(a, b)| a * b).sum::<f64>();
            for (c, &vi) in col.iter_mut().zip(v.iter()) {
                *c -= s * vi;
            }
        }
        // Right: all rows, columns k+1..: A ← A − β (A v) vᵀ.
        w.fill(0.0);
        for (jj, &vj) in v.iter().enumerate() {
            let col = &m.a[(k + 1 + jj) * n..(k + 2 + jj) * n];
            for (wi, &c) in w.iter_mut().zip(col) {
                *wi += c * vj;
            }
        }
        for (jj, &vj) in v.iter().enumerate() {
            let col = &mut m.a[(k + 1 + jj) * n..(k + 2 + jj) * n];
            let bv = beta * vj;
            for (c, &wi) in col.iter_mut().zip(w.iter()) {
                *c -= wi * bv;
            }
        }
        // Column k: α on the subdiagonal, exact zeros below.
        let col = &mut m.a[k * n + k + 1..(k + 1) * n];
        col[0] = alpha;
        col[1..].fill(0.0);
    }
}

/// Isolate eigenvalues exposed by structure (the permutation step of balancing; Parlett &
/// Reinsch 1969): while some index `i` has an exactly zero row or column off the diagonal
/// (within the indices still kept), `A` is block triangular after a permutation that moves `i`
/// first or last, so `a(i, i)` is an eigenvalue and the others are those of `A` without row and
/// column `i`. Pushes the isolated eigenvalues to `out` and returns the indices kept.
///
/// State matrices `[[0, I], [M⁻¹K, M⁻¹C]]` of models with cyclic coordinates (wheelset spin
/// angles, which no force depends on) have such zero columns: each cyclic coordinate removes
/// one dimension before the `O(n³)` reduction.
fn isolate(a: &DMatrix<f64>, out: &mut Vec<Complex<f64>>, s: &mut Scratch) {
    let n = a.nrows();
    let x = a.as_slice();
    let Scratch {
        active,
        row_nz,
        col_nz,
        stack,
        keep,
        ..
    } = s;
    active.clear();
    active.resize(n, true);
    // Off-diagonal non-zeros of each row and column among the active indices.
    row_nz.clear();
    row_nz.resize(n, 0);
    col_nz.clear();
    col_nz.resize(n, 0);
    // Counted without a branch per entry (a state matrix's zeros follow no pattern a branch
    // predictor learns); the diagonal is taken off afterwards.
    for (j, col) in x.chunks_exact(n).enumerate() {
        let mut count = 0;
        for (r, &x) in row_nz.iter_mut().zip(col) {
            let nz = usize::from(x != 0.0);
            *r += nz;
            count += nz;
        }
        col_nz[j] = count;
    }
    for i in 0..n {
        let nz = usize::from(x[i + i * n] != 0.0);
        row_nz[i] -= nz;
        col_nz[i] -= nz;
    }
    stack.clear();
    stack.extend((0..n).filter(|&i| row_nz[i] == 0 || col_nz[i] == 0));
    while let Some(k) = stack.pop() {
        if !active[k] {
            continue;
        }
        active[k] = false;
        out.push(Complex::new(x[k + k * n], 0.0));
        for i in 0..n {
            if !active[i] {
                continue;
            }
            if x[i + k * n] != 0.0 {
                row_nz[i] -= 1;
            }
            if x[k + i * n] != 0.0 {
                col_nz[i] -= 1;
            }
            if row_nz[i] == 0 || col_nz[i] == 0 {
                stack.push(i);
            }
        }
    }
    keep.clear();
    keep.extend((0..n).filter(|&i| active[i]));
}

/// Buffers of one eigenvalue computation, kept per thread between calls (the scan of a
/// critical-speed search computes many spectra of one size).
#[derive(Default)]
struct Scratch {
    /// The isolated and balanced block, then its Hessenberg form.
    a: Vec<f64>,
    v: Vec<f64>,
    w: Vec<f64>,
    active: Vec<bool>,
    row_nz: Vec<usize>,
    col_nz: Vec<usize>,
    stack: Vec<usize>,
    keep: Vec<usize>,
}

thread_local! {
    static SCRATCH: RefCell<Scratch> = RefCell::new(Scratch::default());
}

/// Runs `f` with this thread's scratch (a fresh one if it is in use).
fn with_scratch<R>(f: impl FnOnce(&mut Scratch) -> R) -> R {
    SCRATCH.with(|cell| match cell.try_borrow_mut() {
        Ok(mut s) => f(&mut s),
        Err(_) => f(&mut Scratch::default()),
    })
}

/// The eigenvalues that permutations isolate (pushed to `out`) and the balanced block that
/// remains, shared by the QR and the Schur fallback; `None` when nothing remains. The block's
/// storage is `s.a`, taken (give it back with [`Scratch::give_back`]).
fn isolated_balanced(
    a: &DMatrix<f64>,
    out: &mut Vec<Complex<f64>>,
    s: &mut Scratch,
) -> Option<Square> {
    isolate(a, out, s);
    if s.keep.is_empty() {
        return None;
    }
    let n = a.nrows();
    let x = a.as_slice();
    let mut buf = std::mem::take(&mut s.a);
    buf.clear();
    for &j in &s.keep {
        let col = &x[j * n..(j + 1) * n];
        buf.extend(s.keep.iter().map(|&i| col[i]));
    }
    let mut m = Square {
        n: s.keep.len(),
        a: buf,
    };
    balance(&mut m);
    Some(m)
}

impl Scratch {
    /// Keeps the storage of `m` for the next call.
    fn give_back(&mut self, m: Square) {
        self.a = m.a;
    }
}

/// Eigenvalues of the 2×2 block `[[a, b], [c, d]]`.
fn eig2(a: f64, b: f64, c: f64, d: f64) -> (Complex<f64>, Complex<f64>) {
    let p = 0.5 * (a - d);
    let bc = b * c;
    let disc = p * p + bc;
    if disc >= 0.0 {
        let sq = disc.sqrt();
        let z = p + if p >= 0.0 { sq } else { -sq };
        let l1 = d + z;
        let l2 = if z != 0.0 { d - bc / z } else { d };
        (Complex::new(l1, 0.0), Complex::new(l2, 0.0))
    } else {
        let re = d + p;
        let im = (-disc).sqrt();
        (Complex::new(re, im), Complex::new(re, -im))
    }
}

/// All eigenvalues of the square matrix `a` (any order; complex ones in conjugate pairs), or
/// `None` if `a` has a non-finite entry or the QR iteration needs more than `max_iterations`
/// double-shift steps in total. `tol` is the relative deflation tolerance (e.g. `f64::EPSILON`).
pub(crate) fn eigenvalues(
    a: &DMatrix<f64>,
    tol: f64,
    max_iterations: usize,
) -> Option<Vec<Complex<f64>>> {
    qr(a, tol, max_iterations, false)
}

/// As [`eigenvalues`], with the normwise deflation test
/// `|h(k, k−1)| ≤ tol · max(|h(k−1, k−1)| + |h(k, k)|, ‖H‖_max)` (EISPACK's hqr uses `‖H‖` only
/// where the two diagonal entries vanish), for the fallback with a `tol` above `ε`. The relative
/// test cannot be met next to a (nearly) defective cluster of eigenvalues — a long chain of
/// identical trucks at low speed has a fourfold real eigenvalue near −3·10⁴ 1/s whose 4 × 4
/// block stalls with subdiagonal entries near 10⁻⁹ ‖H‖, the level to which rounding errors
/// spread a Jordan block's eigenvalues (`ε^(1/4)`). Backward stable with backward error about
/// `tol ‖H‖` (the eigenvalues of `A + E`, `‖E‖ ≈ tol ‖A‖`): well-separated eigenvalues keep
/// their accuracy, a defective cluster's spread grows to about `tol^(1/k)` relative.
pub(crate) fn eigenvalues_normwise(
    a: &DMatrix<f64>,
    tol: f64,
    max_iterations: usize,
) -> Option<Vec<Complex<f64>>> {
    qr(a, tol, max_iterations, true)
}

fn qr(
    a: &DMatrix<f64>,
    tol: f64,
    max_iterations: usize,
    normwise: bool,
) -> Option<Vec<Complex<f64>>> {
    let n = a.nrows();
    assert_eq!(n, a.ncols(), "eigenvalues of a non-square matrix");
    if super::first_non_finite(a.as_slice()).is_some() {
        return None;
    }
    with_scratch(|s| {
        let mut out = Vec::with_capacity(n);
        let Some(mut m) = isolated_balanced(a, &mut out, s) else {
            return Some(out);
        };
        hessenberg(&mut m, &mut s.v, &mut s.w);
        let converged = francis(&mut m, tol, max_iterations, normwise, &mut out);
        s.give_back(m);
        (converged && out.iter().all(|z| z.re.is_finite() && z.im.is_finite())).then_some(out)
    })
}

/// The Francis double-shift iteration on the Hessenberg matrix `m`, pushing its eigenvalues to
/// `out`; `false` if it needs more than `max_iterations` steps.
fn francis(
    m: &mut Square,
    tol: f64,
    max_iterations: usize,
    normwise: bool,
    out: &mut Vec<Complex<f64>>,
) -> bool {
    let n = m.n;
    let norm = m.a.iter().map(|x| x.abs()).fold(0.0, f64::max);
    let small = f64::MIN_POSITIVE / f64::EPSILON;

    let mut hi = n as isize - 1;
    let mut its = 0usize;
    let mut total = 0usize;
    while hi >= 0 {
        let h = hi as usize;
        // Find the start of the unreduced block ending at `h`.
        let mut l = h;
        while l > 0 {
            let s = m.at(l - 1, l - 1).abs() + m.at(l, l).abs();
            let s = if s == 0.0 || normwise { s.max(norm) } else { s };
            if m.at(l, l - 1).abs() <= (tol * s).max(small) {
                *m.at_mut(l, l - 1) = 0.0;
                break;
            }
            l -= 1;
        }
        if l == h {
            out.push(Complex::new(m.at(h, h), 0.0));
            hi -= 1;
            its = 0;
            continue;
        }
        if l + 1 == h {
            let (l1, l2) = eig2(
                m.at(h - 1, h - 1),
                m.at(h - 1, h),
                m.at(h, h - 1),
                m.at(h, h),
            );
            out.push(l1);
            out.push(l2);
            hi -= 2;
            its = 0;
            continue;
        }
        if total >= max_iterations {
            return false;
        }
        total += 1;
        its += 1;
        // Shifts: eigenvalues of the trailing 2×2 block (sum s, product t), or exceptional.
        let (s, t) = if its.is_multiple_of(10) {
            let w = m.at(h, h - 1).abs() + m.at(h - 1, h - 2).abs();
            (1.5 * w, w * w)
        } else {
            let (p, q) = (m.at(h - 1, h - 1), m.at(h, h));
            (p + q, p * q - m.at(h - 1, h) * m.at(h, h - 1))
        };
        // First column of (H − σ₁I)(H − σ₂I).
        let (h00, h01, h10, h11, h21) = (
            m.at(l, l),
            m.at(l, l + 1),
            m.at(l + 1, l),
            m.at(l + 1, l + 1),
            m.at(l + 2, l + 1),
        );
        let mut x = h00 * h00 + h01 * h10 - s * h00 + t;
        let mut y = h10 * (h00 + h11 - s);
        let mut z = h10 * h21;
        // Chase the bulge down the window [l, h].
        for k in l..h - 1 {
            if let Some((v, beta)) = householder([x, y, z]) {
                let c0 = if k > l { k - 1 } else { l };
                reflect_left(m, &v, beta, k, c0, h);
                let r1 = (k + 3).min(h);
                reflect_right(m, &v, beta, k, l, r1);
            }
            if k > l {
                // Exact zeros of the chased bulge.
                *m.at_mut(k + 1, k - 1) = 0.0;
                *m.at_mut(k + 2, k - 1) = 0.0;
            }
            x = m.at(k + 1, k);
            y = m.at(k + 2, k);
            if k + 3 <= h {
                z = m.at(k + 3, k);
            }
        }
        if let Some((v, beta)) = householder([x, y]) {
            reflect_left(m, &v, beta, h - 1, h - 2, h);
            reflect_right(m, &v, beta, h - 1, l, h);
        }
        *m.at_mut(h, h - 2) = 0.0;
    }
    true
}

/// All eigenvalues of `a` by nalgebra's real Schur decomposition (Francis double-shift QR with
/// the orthogonal factor, whole rows and columns updated), after the same isolation of
/// structurally decoupled eigenvalues and the same balancing as [`eigenvalues`]: the dense
/// fallback when the fast iteration does not converge. `None` for a non-finite entry, or when
/// the Schur iteration needs more than `max_iterations` steps.
pub(crate) fn eigenvalues_dense_schur(
    a: &DMatrix<f64>,
    max_iterations: usize,
) -> Option<Vec<Complex<f64>>> {
    let n = a.nrows();
    if n != a.ncols() || super::first_non_finite(a.as_slice()).is_some() {
        return None;
    }
    let mut out = Vec::with_capacity(n);
    let Some(m) = with_scratch(|s| {
        let m = isolated_balanced(a, &mut out, s)?;
        let b = DMatrix::from_column_slice(m.n, m.n, &m.a);
        s.give_back(m);
        Some(b)
    }) else {
        return Some(out);
    };
    let b = m;
    let schur = nalgebra::Schur::try_new(b, f64::EPSILON, max_iterations.max(1))?;
    out.extend(schur.complex_eigenvalues().iter().copied());
    out.iter()
        .all(|z| z.re.is_finite() && z.im.is_finite())
        .then_some(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Schur;

    /// Parlett & Reinsch's balancing written index by index, the reference of [`balance`].
    fn balance_by_index(m: &mut Square) {
        const RADIX: f64 = 2.0;
        let n = m.n;
        let mut done = false;
        let mut sweeps = 0;
        while !done && sweeps < 100 {
            done = true;
            sweeps += 1;
            for i in 0..n {
                let (mut c, mut r) = (0.0, 0.0);
                for j in 0..n {
                    if j != i {
                        c += m.at(j, i).abs();
                        r += m.at(i, j).abs();
                    }
                }
                if c == 0.0 || r == 0.0 {
                    continue;
                }
                let s = c + r;
                let mut f = 1.0;
                let mut g = r / RADIX;
                while c < g {
                    f *= RADIX;
                    c *= RADIX * RADIX;
                }
                g = r * RADIX;
                while c > g {
                    f /= RADIX;
                    c /= RADIX * RADIX;
                }
                if (c + r) / f < 0.95 * s {
                    done = false;
                    let inv = 1.0 / f;
                    for j in 0..n {
                        *m.at_mut(i, j) *= inv;
                    }
                    for j in 0..n {
                        *m.at_mut(j, i) *= f;
                    }
                }
            }
        }
    }

    /// The balancing (partial sums in four lanes) is a diagonal similarity by powers of 2 of
    /// the input — every entry `a(i, j) d_j / d_i` exactly — with the textbook form's
    /// factors or, where rounding moved a threshold, within one power of 2 of them, and it
    /// leaves no row/column pair that another power of 2 would improve by 5 %; random matrices
    /// with entries over twelve decades, sizes 1–30.
    #[test]
    fn balance_is_an_exact_power_of_two_similarity() {
        let mut rnd = crate::stability::tests::uniform(11);
        for n in 1..=30 {
            let a: Vec<f64> = (0..n * n)
                .map(|k| rnd() * 10f64.powi(((k * 7) % 13) as i32 - 6))
                .collect();
            let mut fast = Square { n, a: a.clone() };
            let mut reference = Square { n, a: a.clone() };
            balance(&mut fast);
            balance_by_index(&mut reference);
            // d_j / d_0 from row 0 (all entries non-zero), then every entry checked.
            let d: Vec<f64> = (0..n).map(|j| fast.at(0, j) / a[j * n]).collect();
            let dr: Vec<f64> = (0..n).map(|j| reference.at(0, j) / a[j * n]).collect();
            for j in 0..n {
                assert_eq!(d[j].log2().fract(), 0.0, "n = {n}: factor {}", d[j]);
                let ratio = (d[j] / dr[j]).log2();
                assert!(ratio.abs() <= 1.0, "n = {n}, j = {j}: {ratio}");
                for i in 0..n {
                    assert_eq!(fast.at(i, j), a[i + j * n] * d[j] / d[i], "n = {n}");
                }
            }
            for i in 0..n {
                let (c, r): (f64, f64) = (0..n)
                    .filter(|&j| j != i)
                    .map(|j| (fast.at(j, i).abs(), fast.at(i, j).abs()))
                    .fold((0.0, 0.0), |(x, y), (u, v)| (x + u, y + v));
                if c > 0.0 && r > 0.0 {
                    for f in [2.0, 0.5] {
                        assert!(c * f + r / f >= 0.95 * (c + r) * (1.0 - 1e-12), "n = {n}");
                    }
                }
            }
        }
    }

    fn sorted(mut v: Vec<Complex<f64>>) -> Vec<Complex<f64>> {
        v.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
        v
    }

    /// Each eigenvalue of `ours` has a partner in `reference` within `tol · ‖A‖`, and vice
    /// versa (a matching by nearest neighbour, robust to ordering of close pairs).
    fn assert_same(ours: &[Complex<f64>], reference: &[Complex<f64>], scale: f64, tol: f64) {
        assert_eq!(ours.len(), reference.len());
        for (xs, ys) in [(ours, reference), (reference, ours)] {
            for x in xs {
                let d = ys
                    .iter()
                    .map(|y| (x - y).norm())
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    d <= tol * scale,
                    "{x} has no partner within {} (nearest {d:e})",
                    tol * scale
                );
            }
        }
    }

    /// Random dense matrices of sizes 1–45 and state-matrix-like `[[0, I], [K, C]]` ones with
    /// entries spread over twelve decades: eigenvalues agree with nalgebra's Schur form to
    /// 1e-10 ‖A‖ (both are backward stable; the matrices are well conditioned on average).
    #[test]
    fn matches_nalgebra_schur() {
        let mut rnd = crate::stability::tests::uniform(7);
        for n in 1..=45 {
            let a = DMatrix::from_fn(n, n, |_, _| rnd());
            let ours = eigenvalues(&a, f64::EPSILON, 10_000).unwrap();
            let reference: Vec<_> = Schur::new(a.clone())
                .complex_eigenvalues()
                .iter()
                .copied()
                .collect();
            assert_same(&ours, &reference, a.norm(), 1e-10);
        }
        for h in [1usize, 5, 10, 21] {
            let n = 2 * h;
            let mut a = DMatrix::zeros(n, n);
            for i in 0..h {
                a[(i, h + i)] = 1.0;
            }
            for i in h..n {
                for j in 0..n {
                    let scale = 10f64.powi(((i * 7 + j * 3) % 13) as i32 - 2);
                    a[(i, j)] = rnd() * scale;
                }
            }
            let ours = eigenvalues(&a, f64::EPSILON, 10_000).unwrap();
            let reference: Vec<_> = Schur::new(a.clone())
                .complex_eigenvalues()
                .iter()
                .copied()
                .collect();
            // Balancing makes ours the more accurate; compare by the characteristic residual
            // det-free check: each eigenvalue of ours makes A − λI nearly singular.
            for &l in &ours {
                let mut b: DMatrix<Complex<f64>> = a.map(|x| Complex::new(x, 0.0));
                for i in 0..n {
                    b[(i, i)] -= l;
                }
                let s = b.svd(false, false).singular_values;
                let smin = s.iter().copied().fold(f64::INFINITY, f64::min);
                assert!(
                    smin <= 1e-9 * a.norm(),
                    "n = {n}: σ_min(A − λI) = {smin:e} for λ = {l}"
                );
            }
            assert_eq!(ours.len(), reference.len());
        }
    }

    /// Structurally isolated eigenvalues: a state matrix `[[0, I], [K, C]]` with two cyclic
    /// coordinates (zero columns of `K`) and a triangular block has the same eigenvalues as by
    /// nalgebra's Schur form (1e-10 ‖A‖), and a diagonal matrix returns its diagonal exactly.
    #[test]
    fn isolated_eigenvalues() {
        let mut rnd = crate::stability::tests::uniform(11);
        let h = 8;
        let n = 2 * h;
        let mut a = DMatrix::zeros(n, n);
        for i in 0..h {
            a[(i, h + i)] = 1.0;
        }
        for i in h..n {
            for j in 0..n {
                if j != 2 && j != 5 {
                    a[(i, j)] = rnd() * 100.0;
                }
            }
        }
        let mut out = Vec::new();
        let mut scratch = Scratch::default();
        isolate(&a, &mut out, &mut scratch);
        assert_eq!((scratch.keep.len(), out.len()), (n - 2, 2));
        assert!(out.iter().all(|z| z.norm() == 0.0));
        let ours = eigenvalues(&a, f64::EPSILON, 10_000).unwrap();
        let reference: Vec<_> = Schur::new(a.clone())
            .complex_eigenvalues()
            .iter()
            .copied()
            .collect();
        assert_same(&ours, &reference, a.norm(), 1e-10);

        let d = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![3.0, -1.0, 2.5]));
        let ev = sorted(eigenvalues(&d, f64::EPSILON, 10).unwrap());
        assert_eq!(
            ev.iter().map(|z| z.re).collect::<Vec<_>>(),
            vec![-1.0, 2.5, 3.0]
        );
        let mut t = DMatrix::from_fn(5, 5, |_, _| rnd());
        for j in 0..5 {
            for i in j + 1..5 {
                t[(i, j)] = 0.0;
            }
        }
        let ev = sorted(eigenvalues(&t, f64::EPSILON, 10).unwrap());
        let mut diag: Vec<f64> = (0..5).map(|i| t[(i, i)]).collect();
        diag.sort_by(f64::total_cmp);
        assert_eq!(ev.iter().map(|z| z.re).collect::<Vec<_>>(), diag);
    }

    /// Companion matrix of `(x − 1)(x − 2)(x − 3)(x² + 1)`: roots 1, 2, 3, ±i to 1e-12.
    #[test]
    fn companion_roots() {
        // x⁵ − 6x⁴ + 12x³ − 12x² + 11x − 6
        let c = [-6.0, 11.0, -12.0, 12.0, -6.0];
        let n = 5;
        let mut a = DMatrix::zeros(n, n);
        for i in 1..n {
            a[(i, i - 1)] = 1.0;
        }
        for i in 0..n {
            a[(i, n - 1)] = -c[i];
        }
        let ev = sorted(eigenvalues(&a, f64::EPSILON, 1000).unwrap());
        let expected = sorted(vec![
            Complex::new(1.0, 0.0),
            Complex::new(2.0, 0.0),
            Complex::new(3.0, 0.0),
            Complex::new(0.0, 1.0),
            Complex::new(0.0, -1.0),
        ]);
        for (x, y) in ev.iter().zip(&expected) {
            assert!((x - y).norm() < 1e-12, "{x} vs {y}");
        }
    }

    /// Special cases: zero matrix, a Jordan block (defective), a rotation (the unshifted QR
    /// fixed point that needs the exceptional shift: the 4×4 cyclic permutation), non-finite
    /// input, and the iteration limit.
    #[test]
    fn special_cases() {
        let z = eigenvalues(&DMatrix::zeros(4, 4), f64::EPSILON, 100).unwrap();
        assert!(z.iter().all(|l| l.norm() == 0.0));
        let mut j = DMatrix::zeros(3, 3);
        j[(0, 1)] = 1.0;
        j[(1, 2)] = 1.0;
        let ev = eigenvalues(&j, f64::EPSILON, 100).unwrap();
        assert!(ev.iter().all(|l| l.norm() < 1e-5), "{ev:?}");
        // Cyclic permutation: eigenvalues are the 4th roots of unity.
        let mut p = DMatrix::zeros(4, 4);
        for i in 0..4 {
            p[((i + 1) % 4, i)] = 1.0;
        }
        let ev = eigenvalues(&p, f64::EPSILON, 100).unwrap();
        for l in &ev {
            assert!((l.powu(4) - Complex::new(1.0, 0.0)).norm() < 1e-12, "{l}");
        }
        let mut bad = DMatrix::zeros(3, 3);
        bad[(1, 1)] = f64::NAN;
        assert!(eigenvalues(&bad, f64::EPSILON, 100).is_none());
        let mut rnd = crate::stability::tests::uniform(3);
        let a = DMatrix::from_fn(20, 20, |_, _| rnd());
        assert!(eigenvalues(&a, f64::EPSILON, 1).is_none());
    }
}
