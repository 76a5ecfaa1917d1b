//! Small dense linear algebra for the integrators' inner loop: an LU factorisation with partial
//! pivoting that works in place on preallocated row-major storage (no allocation per step), and
//! the stage solver of the Rosenbrock methods, which solves `(I/(hγ) − J) u = r` either densely
//! (`2n × 2n`) or, for a second-order system, by the `n × n` Schur complement below.
//!
//! # Second-order reduction
//!
//! For `x = (q, v)`, `F = (v, M⁻¹ f(q, v))` the Jacobian is `J = [[0, I], [M⁻¹F_q, M⁻¹F_v]]`
//! (`F_q = ∂f/∂q`, `F_v = ∂f/∂v`). With `α = 1/(hγ)` and `u = (u₁, u₂)`, `r = (r₁, r₂)`, the
//! first block row of `(αI − J) u = r` gives `u₂ = α u₁ − r₁`; substituted into the second row
//! multiplied by `M`:
//!
//! ```text
//!   (α² M − α F_v − F_q) u₁ = M (r₂ + α r₁) − F_v r₁,    u₂ = α u₁ − r₁.
//! ```
//!
//! One `n × n` factorisation (`≈ (2/3) n³` flops, an eighth of the `2n × 2n` one) and two
//! matrix–vector products per stage, with the model's own `M`, `F_q`, `F_v`: no `M⁻¹ F_q`,
//! `M⁻¹ F_v` products are formed. It is the same linear system, so the stages agree with the
//! dense solve to rounding (tested in `tests.rs`).

use super::{OdeError, OdeSystem, SecondOrderJacobian};
use nalgebra::DMatrix;

/// LU factors `P A = L U` of a square matrix, row-major, unit lower `L` and `U` stored in one
/// array.
#[derive(Debug, Clone)]
pub(crate) struct DenseLu {
    n: usize,
    lu: Vec<f64>,
    perm: Vec<usize>,
}

impl DenseLu {
    /// Storage for an `n × n` matrix.
    pub(crate) fn new(n: usize) -> Self {
        Self {
            n,
            lu: vec![0.0; n * n],
            perm: (0..n).collect(),
        }
    }

    /// The row-major storage to fill with the matrix before [`DenseLu::factor`].
    pub(crate) fn matrix_mut(&mut self) -> &mut [f64] {
        &mut self.lu
    }

    /// Factor the matrix in [`DenseLu::matrix_mut`] in place (Golub & Van Loan, *Matrix
    /// Computations*, 4th ed., Alg. 3.4.1, row pivoting). Returns `min |uᵢᵢ| / max |uᵢᵢ|`
    /// (0 for an exactly singular matrix, NaN if an entry is not finite).
    pub(crate) fn factor(&mut self) -> f64 {
        let n = self.n;
        let a = &mut self.lu;
        for (i, p) in self.perm.iter_mut().enumerate() {
            *p = i;
        }
        let (mut umin, mut umax) = (f64::INFINITY, 0.0f64);
        for k in 0..n {
            let mut p = k;
            let mut best = a[k * n + k].abs();
            for i in k + 1..n {
                let v = a[i * n + k].abs();
                if v > best {
                    best = v;
                    p = i;
                }
            }
            if best.is_nan() {
                return f64::NAN;
            }
            if p != k {
                for j in 0..n {
                    a.swap(k * n + j, p * n + j);
                }
                self.perm.swap(k, p);
            }
            umin = umin.min(best);
            umax = umax.max(best);
            if best == 0.0 {
                continue;
            }
            let pivot = a[k * n + k];
            let (top, rest) = a.split_at_mut((k + 1) * n);
            let row_k = &top[k * n..];
            for row in rest.chunks_exact_mut(n) {
                let l = row[k] / pivot;
                row[k] = l;
                if l != 0.0 {
                    for j in k + 1..n {
                        row[j] -= l * row_k[j];
                    }
                }
            }
        }
        if n == 0 {
            1.0
        } else if umax > 0.0 && umax.is_finite() {
            umin / umax
        } else if umax == 0.0 {
            0.0
        } else {
            f64::NAN
        }
    }

    /// Solve `A x = b` in place with the factors; `work` has length `n`.
    pub(crate) fn solve(&self, b: &mut [f64], work: &mut [f64]) {
        let n = self.n;
        let a = &self.lu;
        for (w, &p) in work.iter_mut().zip(&self.perm) {
            *w = b[p];
        }
        for i in 0..n {
            let row = &a[i * n..i * n + i];
            let s: f64 = row.iter().zip(&work[..i]).map(|(l, y)| l * y).sum();
            work[i] -= s;
        }
        for i in (0..n).rev() {
            let row = &a[i * n + i + 1..(i + 1) * n];
            let s: f64 = row.iter().zip(&work[i + 1..]).map(|(u, y)| u * y).sum();
            work[i] = (work[i] - s) / a[i * n + i];
        }
        b.copy_from_slice(work);
    }
}

/// How the stage equations `(I/(hγ) − J) u = r` of a Rosenbrock method are solved.
pub(crate) enum StageSolver {
    /// LU of the `2n × 2n` (or `dim × dim`) iteration matrix from the dense Jacobian.
    Dense {
        jac: DMatrix<f64>,
        lu: DenseLu,
        work: Vec<f64>,
    },
    /// The `n × n` Schur complement of a second-order system (module docs).
    SecondOrder {
        n: usize,
        blocks: SecondOrderJacobian,
        lu: DenseLu,
        work: Vec<f64>,
        tmp: Vec<f64>,
        alpha: f64,
    },
}

impl StageSolver {
    /// The second-order solver when `use_structure` and the system offers the structure, the
    /// dense one otherwise.
    pub(crate) fn for_system<S: OdeSystem + ?Sized>(system: &S, use_structure: bool) -> Self {
        let dim = system.dim();
        match system.second_order().filter(|_| use_structure) {
            Some(n) if 2 * n == dim => Self::SecondOrder {
                n,
                blocks: SecondOrderJacobian::new(n),
                lu: DenseLu::new(n),
                work: vec![0.0; n],
                tmp: vec![0.0; n],
                alpha: 0.0,
            },
            _ => Self::Dense {
                jac: DMatrix::zeros(dim, dim),
                lu: DenseLu::new(dim),
                work: vec![0.0; dim],
            },
        }
    }

    /// Evaluate `F(t, x)` into `f` and the Jacobian at `(t, x)`; `false` if the Jacobian has a
    /// non-finite entry.
    pub(crate) fn evaluate<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t: f64,
        x: &[f64],
        f: &mut [f64],
    ) -> Result<bool, OdeError> {
        match self {
            Self::Dense { jac, .. } => {
                system.jacobian(t, x, f, jac)?;
                Ok(super::common::all_finite(jac.as_slice()))
            }
            Self::SecondOrder { blocks, .. } => {
                system.second_order_jacobian(t, x, f, blocks)?;
                Ok(super::common::all_finite(&blocks.mass)
                    && super::common::all_finite(&blocks.dfdq)
                    && super::common::all_finite(&blocks.dfdqd))
            }
        }
    }

    /// Factor the iteration matrix for `α = 1/(hγ)`; `false` if it is singular.
    pub(crate) fn factor(&mut self, alpha: f64) -> bool {
        let ratio = match self {
            Self::Dense { jac, lu, .. } => {
                let dim = jac.nrows();
                let w = lu.matrix_mut();
                for i in 0..dim {
                    for j in 0..dim {
                        w[i * dim + j] = -jac[(i, j)];
                    }
                    w[i * dim + i] += alpha;
                }
                lu.factor()
            }
            Self::SecondOrder {
                blocks,
                lu,
                alpha: a,
                ..
            } => {
                *a = alpha;
                let a2 = alpha * alpha;
                let s = lu.matrix_mut();
                for (k, s) in s.iter_mut().enumerate() {
                    *s = a2 * blocks.mass[k] - alpha * blocks.dfdqd[k] - blocks.dfdq[k];
                }
                lu.factor()
            }
        };
        ratio > 0.0
    }

    /// Solve `(αI − J) u = r` in place (`r` of length `dim`).
    pub(crate) fn solve(&mut self, r: &mut [f64]) {
        match self {
            Self::Dense { lu, work, .. } => lu.solve(r, work),
            Self::SecondOrder {
                n,
                blocks,
                lu,
                work,
                tmp,
                alpha,
            } => {
                let (n, alpha) = (*n, *alpha);
                let (r1, r2) = r.split_at_mut(n);
                // tmp = M (r₂ + α r₁) − F_v r₁.
                let rows = blocks
                    .mass
                    .chunks_exact(n)
                    .zip(blocks.dfdqd.chunks_exact(n));
                for (ti, (m, c)) in tmp.iter_mut().zip(rows) {
                    let mut acc = 0.0;
                    for j in 0..n {
                        acc += m[j] * (r2[j] + alpha * r1[j]) - c[j] * r1[j];
                    }
                    *ti = acc;
                }
                lu.solve(tmp, work);
                for i in 0..n {
                    r2[i] = alpha * tmp[i] - r1[i];
                    r1[i] = tmp[i];
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The in-place LU solves a pivoting-dependent system (zero leading entry) to rounding, and
    /// reports an exactly singular matrix by a zero pivot ratio.
    #[test]
    fn lu_solves_with_pivoting_and_reports_singularity() {
        let a = [0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1.0];
        let x = [1.0, -2.0, 0.5];
        let mut b: Vec<f64> = (0..3)
            .map(|i| (0..3).map(|j| a[i * 3 + j] * x[j]).sum())
            .collect();
        let mut lu = DenseLu::new(3);
        lu.matrix_mut().copy_from_slice(&a);
        assert!(lu.factor() > 0.0);
        lu.solve(&mut b, &mut [0.0; 3]);
        for i in 0..3 {
            assert!((b[i] - x[i]).abs() < 1e-15, "{b:?}");
        }
        lu.matrix_mut()
            .copy_from_slice(&[1.0, 2.0, 0.0, 2.0, 4.0, 0.0, 0.0, 0.0, 1.0]);
        assert_eq!(lu.factor(), 0.0);
    }

    /// The fast path against the obviously right one: for the linear wheelset with a
    /// non-diagonal mass matrix (a [`super::super::ModelOde`], second order) the Schur-complement
    /// stage solve gives the dense `2n × 2n` solve's `u` to rounding, at a small and a large
    /// `α = 1/(hγ)` (`h = 10 s` and `h = 10 µs` with `γ = ½`): to `1e-12 ‖u‖ + 1e-14 ‖r‖`, the
    /// second term the rounding of `u₂ = α u₁ − r₁`, which cancels in the stiff limit.
    #[test]
    fn schur_complement_solve_matches_the_dense_solve() {
        use super::super::test_models::LinearModel;
        use super::super::ModelOde;
        let model = LinearModel::wheelset(1813.0, 1120.0, 1e7, 0.75, 0.46, 0.15, 1e6, 1e6)
            .with_mass_coupling(0.3);
        let mut ode = ModelOde::new(&model, |_, u: &mut [f64]| {
            u[0] = 30.0;
            Ok(())
        });
        let dim = ode.dim();
        let x: Vec<f64> = (0..dim).map(|i| 1e-3 * (i as f64 + 1.0)).collect();
        let r: Vec<f64> = (0..dim).map(|i| (i as f64 - 1.5).sin()).collect();
        let mut f = vec![0.0; dim];
        let mut dense = StageSolver::for_system(&ode, false);
        let mut fast = StageSolver::for_system(&ode, true);
        assert!(matches!(fast, StageSolver::SecondOrder { .. }));
        assert!(dense.evaluate(&mut ode, 0.0, &x, &mut f).unwrap());
        assert!(fast.evaluate(&mut ode, 0.0, &x, &mut f).unwrap());
        for alpha in [0.2, 2e5] {
            assert!(dense.factor(alpha) && fast.factor(alpha));
            let (mut a, mut b) = (r.clone(), r.clone());
            dense.solve(&mut a);
            fast.solve(&mut b);
            let norm = |v: &[f64]| v.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let tol = 1e-12 * norm(&a) + 1e-14 * norm(&r);
            for (p, q) in a.iter().zip(&b) {
                assert!((p - q).abs() < tol, "α = {alpha}: {a:?} vs {b:?}");
            }
        }
    }
}
