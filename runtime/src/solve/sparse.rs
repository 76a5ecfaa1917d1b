//! A sparse LU factorisation for the Newton step of large models, driven by the structural
//! pattern of the Jacobian that the compiler knows ([`crate::ModelInfo::dfdq_pattern`],
//! [`crate::ModelInfo::dfdqd_pattern`]).
//!
//! # Method
//!
//! *Symbolic analysis*, once per pattern ([`SparseLu::new`]): a fill-reducing column order by
//! minimum degree on the graph of `A + Aᵀ` (Tinney & Walker 1967; George & Liu, *Computer
//! Solution of Large Sparse Positive Definite Systems*, 1981, ch. 5), on the explicit
//! elimination graph: the node of least degree (ties: the lowest index) is eliminated and its
//! neighbours joined into a clique. It is the exact minimum-degree rule, not an approximation
//! of it, and its cost grows with the fill it predicts (quadratic in the number of unknowns for
//! a dense row such as the arrowhead's frame), which is small beside one factorisation for the
//! patterns of vehicle models. A long rigid frame on many wheelsets (an arrowhead) and a
//! chain of trucks (a band) are ordered so that they factorise with little or no fill: the
//! wheelsets first, the frames last.
//!
//! *Numeric factorisation*, at every Newton iteration ([`SparseLu::factor`]): the left-looking
//! LU of Gilbert & Peierls ("Sparse partial pivoting in time proportional to arithmetic
//! operations", SIAM J. Sci. Stat. Comput. 9, 1988), as in CSparse's `cs_lu` (Davis, *Direct
//! Methods for Sparse Linear Systems*, SIAM 2006, §6.3): column `k` of the reordered matrix is
//! solved against the `L` found so far (a sparse triangular solve whose nonzero pattern is the
//! set reached by a depth-first search in the graph of `L`), and the pivot is chosen among the
//! rows not yet pivotal by *threshold partial pivoting*: the diagonal row of the symmetric order
//! if its magnitude is at least [`PIVOT_THRESHOLD`] times the largest candidate, otherwise the
//! largest (UMFPACK's and KLU's rule). The growth of the entries is then bounded by
//! `(1 + 1/u)` per elimination step, as partial pivoting's by 2. The factors' storage is kept
//! between factorisations (no allocation once it has grown to the fill of the pivot sequence).
//!
//! The factorisation is exact in exact arithmetic; in floating point it is backward stable in
//! the same sense as dense partial pivoting with the threshold's growth bound. The Newton solver
//! (see [`super::newton`]) uses it above a size where it is faster than the dense LU, checks
//! that the Jacobian has no nonzero outside the pattern (and factorises densely when it has),
//! and confirms a sparse factorisation that looks singular with the dense one.

use nalgebra::DMatrix;

/// The threshold `u` of the partial pivoting: the preferred (diagonal) pivot is kept if its
/// magnitude is at least `u` times the column's largest candidate (UMFPACK's default, 0.1).
pub const PIVOT_THRESHOLD: f64 = 0.1;

/// A square matrix in compressed-column form: the structure is fixed at construction, the
/// values change.
#[derive(Debug, Clone, PartialEq)]
pub struct CscMatrix {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    values: Vec<f64>,
}

impl CscMatrix {
    /// The `n × n` matrix whose structurally nonzero entries are `pattern`'s `(row, col)` pairs
    /// (in any order, repeats allowed), with zero values. `None` if an index is not below `n`.
    pub fn from_pattern(n: usize, pattern: &[(usize, usize)]) -> Option<Self> {
        if pattern.iter().any(|&(i, j)| i >= n || j >= n) {
            return None;
        }
        let mut cols: Vec<Vec<usize>> = vec![Vec::new(); n];
        for &(i, j) in pattern {
            cols[j].push(i);
        }
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::with_capacity(pattern.len());
        col_ptr.push(0);
        for c in &mut cols {
            c.sort_unstable();
            c.dedup();
            row_idx.extend_from_slice(c);
            col_ptr.push(row_idx.len());
        }
        let values = vec![0.0; row_idx.len()];
        Some(Self {
            n,
            col_ptr,
            row_idx,
            values,
        })
    }

    /// Dimension.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Number of structural nonzeros.
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }

    /// Column pointers (length `n + 1`): column `j`'s entries are `col_ptr[j]..col_ptr[j + 1]`.
    pub fn col_ptr(&self) -> &[usize] {
        &self.col_ptr
    }

    /// Row index of every entry (ascending within a column).
    pub fn row_idx(&self) -> &[usize] {
        &self.row_idx
    }

    /// Values of the entries.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Values of the entries, to fill.
    pub fn values_mut(&mut self) -> &mut [f64] {
        &mut self.values
    }

    /// Fill the values from the dense matrix `a` (`n × n`), entry `p` (in the order of
    /// [`CscMatrix::values`]) multiplied by `entry_scale[p]` (all ones if `entry_scale` is
    /// empty). Returns `false` if `a` has a nonzero outside the pattern (the values are then
    /// incomplete and the matrix must not be used in place of `a`).
    pub fn fill_from_dense(&mut self, a: &DMatrix<f64>, entry_scale: &[f64]) -> bool {
        debug_assert_eq!(a.nrows(), self.n);
        debug_assert_eq!(a.ncols(), self.n);
        debug_assert!(entry_scale.is_empty() || entry_scale.len() == self.values.len());
        let mut inside = true;
        for (j, col) in a.as_slice().chunks_exact(self.n.max(1)).enumerate() {
            let (lo, hi) = (self.col_ptr[j], self.col_ptr[j + 1]);
            let mut gathered = 0usize;
            for p in lo..hi {
                let v = col[self.row_idx[p]];
                gathered += usize::from(v != 0.0);
                self.values[p] = match entry_scale.get(p) {
                    Some(s) => v * s,
                    None => v,
                };
            }
            // The gathered entries are a subset of the column: every nonzero is inside the
            // pattern iff the column has no more nonzeros than were gathered.
            let nonzero = col.iter().filter(|v| **v != 0.0).count();
            inside &= nonzero == gathered;
        }
        inside
    }

    /// [`CscMatrix::fill_from_dense`] from a row-major `n × n` slice (`a[i * n + j]`, the
    /// storage of [`super::Problem::jacobian`]): the same values, the same answer.
    pub fn fill_from_row_major(&mut self, a: &[f64], entry_scale: &[f64]) -> bool {
        let n = self.n;
        debug_assert_eq!(a.len(), n * n);
        debug_assert!(entry_scale.is_empty() || entry_scale.len() == self.values.len());
        let mut gathered = 0usize;
        for j in 0..n {
            for p in self.col_ptr[j]..self.col_ptr[j + 1] {
                let v = a[self.row_idx[p] * n + j];
                gathered += usize::from(v != 0.0);
                self.values[p] = match entry_scale.get(p) {
                    Some(s) => v * s,
                    None => v,
                };
            }
        }
        // The gathered entries (distinct positions) are a subset of the matrix's nonzeros:
        // every nonzero is inside the pattern iff there are no more than were gathered.
        let nonzero = a.iter().filter(|v| **v != 0.0).count();
        nonzero == gathered
    }

    /// Add `s` to every diagonal entry the pattern holds; returns `false` (and changes
    /// nothing) if a diagonal entry is missing from it.
    pub fn add_to_diagonal(&mut self, s: f64) -> bool {
        let diagonal =
            |j: usize| (self.col_ptr[j]..self.col_ptr[j + 1]).find(|&p| self.row_idx[p] == j);
        if !(0..self.n).all(|j| diagonal(j).is_some()) {
            return false;
        }
        for j in 0..self.n {
            if let Some(p) = diagonal(j) {
                self.values[p] += s;
            }
        }
        true
    }

    /// The matrix as a dense one (for tests and checks).
    pub fn to_dense(&self) -> DMatrix<f64> {
        let mut a = DMatrix::zeros(self.n, self.n);
        for j in 0..self.n {
            for p in self.col_ptr[j]..self.col_ptr[j + 1] {
                a[(self.row_idx[p], j)] = self.values[p];
            }
        }
        a
    }

    /// `y = A x`.
    pub fn mul_vec(&self, x: &[f64], y: &mut [f64]) {
        y.iter_mut().for_each(|v| *v = 0.0);
        for (j, &xj) in x.iter().enumerate().take(self.n) {
            if xj == 0.0 {
                continue;
            }
            for p in self.col_ptr[j]..self.col_ptr[j + 1] {
                y[self.row_idx[p]] += self.values[p] * xj;
            }
        }
    }

    /// `y = Aᵀ x`.
    pub fn tr_mul_vec(&self, x: &[f64], y: &mut [f64]) {
        for (j, yj) in y.iter_mut().enumerate().take(self.n) {
            let mut s = 0.0;
            for p in self.col_ptr[j]..self.col_ptr[j + 1] {
                s += self.values[p] * x[self.row_idx[p]];
            }
            *yj = s;
        }
    }

    /// The Euclidean norm of column `j`.
    pub fn column_norm(&self, j: usize) -> f64 {
        self.values[self.col_ptr[j]..self.col_ptr[j + 1]]
            .iter()
            .map(|v| v * v)
            .sum::<f64>()
            .sqrt()
    }

    /// The Frobenius norm.
    pub fn norm(&self) -> f64 {
        self.values.iter().map(|v| v * v).sum::<f64>().sqrt()
    }
}

/// The minimum-degree order of the graph of `A + Aᵀ` (the diagonal ignored): `order[k]` is
/// the `k`-th unknown eliminated. See the [module docs](self).
pub fn minimum_degree(a: &CscMatrix) -> Vec<usize> {
    let n = a.n;
    let mut adj: Vec<Vec<usize>> = vec![Vec::new(); n];
    for j in 0..n {
        for &i in &a.row_idx[a.col_ptr[j]..a.col_ptr[j + 1]] {
            if i != j {
                adj[i].push(j);
                adj[j].push(i);
            }
        }
    }
    for l in &mut adj {
        l.sort_unstable();
        l.dedup();
    }
    let mut eliminated = vec![false; n];
    let mut order = Vec::with_capacity(n);
    let mut merged = Vec::new();
    for _ in 0..n {
        let v = (0..n)
            .filter(|&v| !eliminated[v])
            .min_by_key(|&v| (adj[v].len(), v))
            .expect("an unknown is left");
        eliminated[v] = true;
        order.push(v);
        let nbrs = std::mem::take(&mut adj[v]);
        for &u in &nbrs {
            // adj[u] ← (adj[u] ∪ nbrs) \ {u, v}, both sorted.
            merged.clear();
            let (a, b) = (&adj[u], &nbrs);
            let (mut p, mut q) = (0, 0);
            while p < a.len() || q < b.len() {
                let next = match (a.get(p), b.get(q)) {
                    (Some(&x), Some(&y)) if x == y => {
                        p += 1;
                        q += 1;
                        x
                    }
                    (Some(&x), Some(&y)) if x < y => {
                        p += 1;
                        x
                    }
                    (Some(_), Some(&y)) => {
                        q += 1;
                        y
                    }
                    (Some(&x), None) => {
                        p += 1;
                        x
                    }
                    (None, Some(&y)) => {
                        q += 1;
                        y
                    }
                    (None, None) => unreachable!(),
                };
                if next != u && next != v {
                    merged.push(next);
                }
            }
            std::mem::swap(&mut adj[u], &mut merged);
        }
    }
    order
}

const NONE: usize = usize::MAX;

/// The sparse LU factorisation `P A Q = L U` of a matrix with a fixed [`CscMatrix`] pattern
/// (see the [module docs](self)): `Q` the minimum-degree column order found once by
/// [`SparseLu::new`], `P` the row order chosen by threshold partial pivoting at each
/// [`SparseLu::factor`].
#[derive(Debug, Clone)]
pub struct SparseLu {
    n: usize,
    /// Column order: column `k` of `A Q` is column `q[k]` of `A`.
    q: Vec<usize>,
    /// `pinv[i]`: the step at which row `i` of `A` became pivotal (`NONE` before).
    pinv: Vec<usize>,
    /// `L` by columns, unit diagonal first in each column (row indices in the pivot order once
    /// factorised).
    lp: Vec<usize>,
    li: Vec<usize>,
    lx: Vec<f64>,
    /// `U` by columns, the diagonal last in each column.
    up: Vec<usize>,
    ui: Vec<usize>,
    ux: Vec<f64>,
    /// Dense work vector of the column solve (zero between columns).
    x: Vec<f64>,
    /// Reach of the column (in `xi[top..n]`), the depth-first search's stacks and marks.
    xi: Vec<usize>,
    stack: Vec<usize>,
    pstack: Vec<usize>,
    mark: Vec<bool>,
    /// Whether the last factorisation completed.
    factored: bool,
}

impl SparseLu {
    /// The symbolic analysis of `a`'s pattern (its minimum-degree order) and the storage.
    pub fn new(a: &CscMatrix) -> Self {
        Self::with_order(a, minimum_degree(a))
    }

    fn with_order(a: &CscMatrix, q: Vec<usize>) -> Self {
        let n = a.n;
        Self {
            n,
            q,
            pinv: vec![NONE; n],
            lp: vec![0; n + 1],
            li: Vec::with_capacity(a.nnz() + n),
            lx: Vec::with_capacity(a.nnz() + n),
            up: vec![0; n + 1],
            ui: Vec::with_capacity(a.nnz() + n),
            ux: Vec::with_capacity(a.nnz() + n),
            x: vec![0.0; n],
            xi: vec![0; n],
            stack: vec![0; n],
            pstack: vec![0; n],
            mark: vec![false; n],
            factored: false,
        }
    }

    /// Dimension.
    pub fn n(&self) -> usize {
        self.n
    }

    /// The column order `q` (the `k`-th column factorised is column `q[k]`).
    pub fn column_order(&self) -> &[usize] {
        &self.q
    }

    /// Nonzeros of `L` and `U` of the last factorisation (each diagonal counted once).
    pub fn factor_nnz(&self) -> usize {
        (self.li.len() + self.ui.len()).saturating_sub(self.n)
    }

    /// The depth-first search from `j` in the graph of `L` (Davis 2006, `cs_dfs`): the nodes
    /// reached are pushed onto `xi` below `top`, in reverse topological order. Returns the new
    /// `top`.
    fn dfs(&mut self, j: usize, mut top: usize) -> usize {
        let mut head = 0usize;
        self.stack[0] = j;
        loop {
            let j = self.stack[head];
            let col = self.pinv[j];
            if !self.mark[j] {
                self.mark[j] = true;
                self.pstack[head] = if col == NONE { 0 } else { self.lp[col] };
            }
            let end = if col == NONE { 0 } else { self.lp[col + 1] };
            let mut done = true;
            let mut p = self.pstack[head];
            while p < end {
                let i = self.li[p];
                p += 1;
                if !self.mark[i] {
                    self.pstack[head] = p;
                    head += 1;
                    self.stack[head] = i;
                    done = false;
                    break;
                }
            }
            if done {
                top -= 1;
                self.xi[top] = j;
                if head == 0 {
                    return top;
                }
                head -= 1;
            }
        }
    }

    /// Factorise `a`, which must have the pattern given to [`SparseLu::new`]. Returns
    /// `min |uᵢᵢ| / max |uᵢᵢ|` as the dense LU does: `0` if a column has no nonzero candidate
    /// pivot (the matrix is singular; the factors are then incomplete and must not be used),
    /// NaN if an entry is not finite.
    pub fn factor(&mut self, a: &CscMatrix) -> f64 {
        let n = self.n;
        debug_assert_eq!(a.n, n);
        self.factored = false;
        if a.values.iter().any(|v| !v.is_finite()) {
            return f64::NAN;
        }
        self.pinv.iter_mut().for_each(|p| *p = NONE);
        self.li.clear();
        self.lx.clear();
        self.ui.clear();
        self.ux.clear();
        let (mut umin, mut umax) = (f64::INFINITY, 0.0f64);
        for k in 0..n {
            self.lp[k] = self.li.len();
            self.up[k] = self.ui.len();
            let col = self.q[k];
            let (lo, hi) = (a.col_ptr[col], a.col_ptr[col + 1]);
            // The reach of A(:, col) in the graph of L: the pattern of L \ A(:, col).
            let mut top = n;
            for p in lo..hi {
                let i = a.row_idx[p];
                if !self.mark[i] {
                    top = self.dfs(i, top);
                }
            }
            for p in top..n {
                self.mark[self.xi[p]] = false;
            }
            for p in lo..hi {
                self.x[a.row_idx[p]] = a.values[p];
            }
            // The triangular solve in topological order.
            for px in top..n {
                let j = self.xi[px];
                let c = self.pinv[j];
                if c == NONE {
                    continue;
                }
                let xj = self.x[j];
                if xj == 0.0 {
                    continue;
                }
                for p in self.lp[c] + 1..self.lp[c + 1] {
                    self.x[self.li[p]] -= self.lx[p] * xj;
                }
            }
            // U(:, k) above the diagonal; the pivot among the other rows.
            let (mut ipiv, mut best) = (NONE, -1.0f64);
            for px in top..n {
                let i = self.xi[px];
                if self.pinv[i] == NONE {
                    let t = self.x[i].abs();
                    if t > best {
                        best = t;
                        ipiv = i;
                    }
                } else {
                    self.ui.push(self.pinv[i]);
                    self.ux.push(self.x[i]);
                }
            }
            if ipiv == NONE || best <= 0.0 {
                for px in top..n {
                    self.x[self.xi[px]] = 0.0;
                }
                return 0.0;
            }
            if self.pinv[col] == NONE && self.x[col].abs() >= PIVOT_THRESHOLD * best {
                ipiv = col;
            }
            let pivot = self.x[ipiv];
            umin = umin.min(pivot.abs());
            umax = umax.max(pivot.abs());
            self.ui.push(k);
            self.ux.push(pivot);
            self.pinv[ipiv] = k;
            self.li.push(ipiv);
            self.lx.push(1.0);
            for px in top..n {
                let i = self.xi[px];
                if self.pinv[i] == NONE {
                    self.li.push(i);
                    self.lx.push(self.x[i] / pivot);
                }
                self.x[i] = 0.0;
            }
        }
        self.lp[n] = self.li.len();
        self.up[n] = self.ui.len();
        for i in &mut self.li {
            *i = self.pinv[*i];
        }
        self.factored = true;
        if n == 0 {
            1.0
        } else if umax.is_finite() {
            umin / umax
        } else {
            f64::NAN
        }
    }

    /// Solve `A x = b` in place with the factors of the last complete [`SparseLu::factor`];
    /// `work` has length `n`. Returns `false` (and leaves `b`) if there are none.
    pub fn solve(&self, b: &mut [f64], work: &mut [f64]) -> bool {
        if !self.factored {
            return false;
        }
        let n = self.n;
        for (i, &bi) in b.iter().enumerate().take(n) {
            work[self.pinv[i]] = bi;
        }
        for j in 0..n {
            let xj = work[j];
            if xj != 0.0 {
                for p in self.lp[j] + 1..self.lp[j + 1] {
                    work[self.li[p]] -= self.lx[p] * xj;
                }
            }
        }
        for j in (0..n).rev() {
            let d = self.up[j + 1] - 1;
            let xj = work[j] / self.ux[d];
            work[j] = xj;
            if xj != 0.0 {
                for p in self.up[j]..d {
                    work[self.ui[p]] -= self.ux[p] * xj;
                }
            }
        }
        for (k, &c) in self.q.iter().enumerate() {
            b[c] = work[k];
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::track::SplitMix64;

    /// A random `n × n` matrix on a random pattern of about `per_col` entries per column plus
    /// the diagonal, whose diagonal entries are scaled by `diag` (small: pivoting needed).
    fn random(n: usize, per_col: usize, diag: f64, seed: u64) -> CscMatrix {
        let mut rng = SplitMix64::new(seed);
        let mut pattern = Vec::new();
        for j in 0..n {
            pattern.push((j, j));
            for _ in 0..per_col {
                pattern.push(((rng.next_u64() % n as u64) as usize, j));
            }
        }
        let mut a = CscMatrix::from_pattern(n, &pattern).unwrap();
        for j in 0..n {
            for p in a.col_ptr[j]..a.col_ptr[j + 1] {
                let v = 2.0 * rng.next_f64() - 1.0;
                a.values[p] = if a.row_idx[p] == j { diag * v } else { v };
            }
        }
        a
    }

    /// Solve by the sparse LU and by nalgebra's dense LU; returns the relative difference and
    /// the sparse solution's relative backward error `‖Ax − b‖ / (‖A‖_F ‖x‖)`.
    fn compare(a: &CscMatrix, seed: u64) -> (f64, f64) {
        let n = a.n();
        let mut rng = SplitMix64::new(seed);
        let b: Vec<f64> = (0..n).map(|_| 2.0 * rng.next_f64() - 1.0).collect();
        let dense = a.to_dense();
        let xd = dense
            .clone()
            .lu()
            .solve(&nalgebra::DVector::from_column_slice(&b))
            .unwrap();
        let mut lu = SparseLu::new(a);
        let ratio = lu.factor(a);
        assert!(ratio > 0.0 && ratio.is_finite(), "ratio {ratio}");
        let mut x = b.clone();
        let mut work = vec![0.0; n];
        assert!(lu.solve(&mut x, &mut work));
        let xs = nalgebra::DVector::from_column_slice(&x);
        let rel = (&xs - &xd).norm() / xd.norm();
        let back = (&dense * &xs - nalgebra::DVector::from_column_slice(&b)).norm()
            / (dense.norm() * xs.norm());
        (rel, back)
    }

    /// Random sparse matrices of 10–200 unknowns, with diagonals of full size and of 10⁻³ (so
    /// that threshold pivoting must leave the diagonal): the sparse solution agrees with the
    /// dense LU's to 1e-12 relative when the matrix is well conditioned (estimated from the
    /// dense solution's sensitivity: the cases whose condition number exceeds 10³ are bounded
    /// by 1e-15·κ instead), and its backward error is below 1e-14.
    #[test]
    fn sparse_lu_agrees_with_dense_on_random_matrices() {
        let mut checked = 0;
        for (case, &(n, per_col, diag)) in [
            (10, 2, 1.0),
            (10, 2, 1e-3),
            (50, 3, 1.0),
            (50, 3, 1e-3),
            (200, 4, 1.0),
            (200, 4, 1e-3),
            (120, 1, 1e-3),
        ]
        .iter()
        .enumerate()
        {
            for seed in 0..8u64 {
                let a = random(n, per_col, diag, 1000 * case as u64 + seed);
                let dense = a.to_dense();
                let sv = dense.clone().svd(false, false).singular_values;
                let kappa = sv.max() / sv.min();
                if !kappa.is_finite() || kappa > 1e10 {
                    continue;
                }
                let (rel, back) = compare(&a, seed + 77);
                let bound = 1e-12f64.max(1e-15 * kappa);
                assert!(
                    rel <= bound,
                    "n {n}, diag {diag}, seed {seed}: rel {rel:e}, κ {kappa:e}"
                );
                assert!(back <= 1e-14, "n {n}, seed {seed}: backward {back:e}");
                checked += 1;
            }
        }
        assert!(checked >= 40, "only {checked} cases checked");
    }

    /// An arrowhead (`m` blocks of 3 with antidiagonal-dominant 2 × 2 parts, coupled to 2
    /// border unknowns) and a block band: the minimum-degree order puts the border last, and
    /// the factors have no fill beyond the matrix's own nonzeros (exactly `nnz(A)` entries in
    /// `L + U`) although the pivots leave the diagonal; the solutions agree with the dense
    /// LU's to 1e-12.
    #[test]
    fn arrowhead_and_band_factorise_without_fill() {
        let m = 16;
        let n = 3 * m + 2;
        let mut pattern = Vec::new();
        for b in 0..m {
            for i in 0..3 {
                for j in 0..3 {
                    pattern.push((3 * b + i, 3 * b + j));
                }
                for f in 0..2 {
                    pattern.push((3 * b + i, 3 * m + f));
                    pattern.push((3 * m + f, 3 * b + i));
                }
            }
        }
        for f in 0..2 {
            for g in 0..2 {
                pattern.push((3 * m + f, 3 * m + g));
            }
        }
        let mut a = CscMatrix::from_pattern(n, &pattern).unwrap();
        let mut rng = SplitMix64::new(7);
        for j in 0..n {
            for p in a.col_ptr[j]..a.col_ptr[j + 1] {
                let i = a.row_idx[p];
                let antidiagonal = i < 3 * m && j < 3 * m && i / 3 == j / 3 && i % 3 + j % 3 == 1;
                let v = 0.5 + rng.next_f64();
                a.values[p] = if antidiagonal {
                    100.0 * v
                } else if i == j {
                    if i >= 3 * m {
                        1e3 * v
                    } else {
                        v
                    }
                } else {
                    0.1 * v
                };
            }
        }
        let lu = SparseLu::new(&a);
        let q = lu.column_order();
        assert!(q[n - 2..].contains(&(3 * m)) && q[n - 2..].contains(&(3 * m + 1)));
        let mut lu = lu;
        assert!(lu.factor(&a) > 0.0);
        assert_eq!(lu.factor_nnz(), a.nnz());
        let (rel, _) = compare(&a, 3);
        assert!(rel <= 1e-12, "{rel:e}");

        // A block tridiagonal band of 3 × 3 blocks.
        let mut pattern = Vec::new();
        for b in 0..m {
            for c in b.saturating_sub(1)..(b + 2).min(m) {
                for i in 0..3 {
                    for j in 0..3 {
                        pattern.push((3 * b + i, 3 * c + j));
                    }
                }
            }
        }
        let mut a = CscMatrix::from_pattern(3 * m, &pattern).unwrap();
        for j in 0..3 * m {
            for p in a.col_ptr[j]..a.col_ptr[j + 1] {
                let v = rng.next_f64();
                a.values[p] = if a.row_idx[p] == j { 10.0 + v } else { v };
            }
        }
        let mut lu = SparseLu::new(&a);
        assert!(lu.factor(&a) > 0.0);
        assert_eq!(lu.factor_nnz(), a.nnz());
        let (rel, _) = compare(&a, 4);
        assert!(rel <= 1e-12, "{rel:e}");
    }

    /// A structurally singular matrix (an empty column) gives ratio 0 and no solve; a
    /// numerically singular one (two equal columns) ratio 0 or below 1e-15; a non-finite entry
    /// NaN; an index outside the matrix no pattern; a nonzero outside the pattern is detected.
    #[test]
    fn singular_and_bad_input() {
        let mut a = CscMatrix::from_pattern(3, &[(0, 0), (1, 1), (2, 0)]).unwrap();
        a.values_mut().copy_from_slice(&[1.0, 2.0, 3.0]);
        let mut lu = SparseLu::new(&a);
        assert_eq!(lu.factor(&a), 0.0);
        let mut b = vec![1.0; 3];
        assert!(!lu.solve(&mut b, &mut [0.0; 3]));
        assert_eq!(b, vec![1.0; 3]);

        let pattern = [(0, 0), (1, 0), (0, 1), (1, 1), (2, 2)];
        let mut a = CscMatrix::from_pattern(3, &pattern).unwrap();
        a.values_mut().copy_from_slice(&[1.0, 2.0, 1.0, 2.0, 1.0]);
        let mut lu = SparseLu::new(&a);
        assert!(lu.factor(&a) <= 1e-15);
        a.values_mut()[4] = f64::NAN;
        assert!(lu.factor(&a).is_nan());

        assert!(CscMatrix::from_pattern(3, &[(0, 3)]).is_none());
        let mut d = DMatrix::from_element(3, 3, 0.0);
        d[(2, 2)] = 1.0;
        assert!(a.fill_from_dense(&d, &[]));
        d[(2, 0)] = 1.0;
        assert!(!a.fill_from_dense(&d, &[]));
    }

    /// `A x`, `Aᵀ x`, column and Frobenius norms against the dense matrix's, to 1e-14.
    #[test]
    fn products_and_norms_match_dense() {
        let a = random(40, 3, 1.0, 5);
        let d = a.to_dense();
        let x: Vec<f64> = (0..40).map(|i| (i as f64 * 0.37).sin()).collect();
        let xv = nalgebra::DVector::from_column_slice(&x);
        let mut y = vec![0.0; 40];
        a.mul_vec(&x, &mut y);
        assert!((nalgebra::DVector::from_column_slice(&y) - &d * &xv).amax() <= 1e-14);
        a.tr_mul_vec(&x, &mut y);
        assert!((nalgebra::DVector::from_column_slice(&y) - d.transpose() * &xv).amax() <= 1e-14);
        assert!((a.norm() - d.norm()).abs() <= 1e-14 * d.norm());
        for j in 0..40 {
            assert!((a.column_norm(j) - d.column(j).norm()).abs() <= 1e-14);
        }
    }
}
