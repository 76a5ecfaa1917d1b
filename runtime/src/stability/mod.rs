//! Linear stability: linearisation about an equilibrium, eigen analysis and critical speed.
//!
//! # Linearisation
//!
//! About an equilibrium `(q*, q̇*, u)` of `M(q,u) q̈ = f(q, q̇, u)` (usually `q̇* = 0`; the steady
//! spin rate of cyclic DOFs may be non-zero) small motions `δx = (δq, δq̇)` obey `δẋ = A δx` with
//!
//! ```text
//!     A = [[0, I], [M⁻¹ ∂f/∂q, M⁻¹ ∂f/∂q̇]],
//! ```
//!
//! where the term `(∂M/∂q) q̈*` vanishes because `q̈* = 0` at equilibrium. [`LinearSystem`] holds
//! `(M, ∂f/∂q, ∂f/∂q̇)`; [`linearise`] fills it from a [`crate::Model`]'s exact Jacobians.
//!
//! # Modes
//!
//! [`modes::modes`] computes all `2n` eigenvalues of `A` (balancing, Hessenberg form and the
//! Francis double-shift QR iteration, eigenvalues only: `hqr`; if it does not converge,
//! nalgebra's dense Schur decomposition, [`EigenSolver::DenseSchur`]), and the eigenvector of each by
//! inverse iteration with a complex LU of `A − σI`, `σ` next to the eigenvalue. For each mode
//! (one of each conjugate pair) it reports
//! the damping ratio `ζ = −Re λ / |λ|`, the damped frequency `|Im λ| / 2π` and the mode shape:
//! the position part of the eigenvector, magnitudes normalised to the largest component and
//! phases relative to it (the normalisation compares m and rad directly, so for mixed DOF kinds
//! the ranking depends on units).
//!
//! # Critical speed
//!
//! [`critical::critical_speed`] scans (adaptively) `max Re λ` over the *oscillatory* modes (damped frequency
//! above [`critical::CriticalSpeedSettings::min_frequency_hz`]; this excludes the rigid-body zero
//! eigenvalues, the cyclic spin DOFs' zero eigenvalues and real, aperiodic modes, including the
//! near-zero pairs into which a defective zero eigenvalue splits numerically), then refines the
//! first sign change with Brent's method while tracking the crossing mode by eigenvalue and
//! eigenvector continuity, so that the reported speed is the lowest Hopf crossing (hunting
//! onset). Modes are followed from speed to speed by one rule, [`tracking`] (shape first, then
//! eigenvalue proximity), which root loci use as well. The speed enters through a closure that returns the [`LinearSystem`] at speed `V`;
//! [`speed_closure`] builds it for a model whose input vector has an [`crate::InputSlot::Speed`]
//! slot.
//!
//! References: Wickens, *Fundamentals of Rail Vehicle Dynamics* (Swets & Zeitlinger, 2003),
//! ch. 2–3; Brent, *Algorithms for Minimization without Derivatives* (1973), ch. 4; Golub & Van
//! Loan, *Matrix Computations*, 4th ed., §7.5 (QR) and §7.6.1 (inverse iteration).

pub mod critical;
mod hqr;
pub mod krylov;
pub mod modes;
pub mod tracking;

pub use critical::{
    critical_speed, CriticalSpeedReport, CriticalSpeedSettings, CriticalSpeedStatus, ScanPoint,
    StabilityStatistics,
};
pub use krylov::{ShiftInvertSettings, SpectrumMethod, SpectrumWindow, WindowedSpectrum};
pub use modes::{
    eigenvalues, mac, modes, spectrum, EigenSettings, EigenSolver, ModalAnalysis, Mode,
    ModeComponent, Spectrum, NORMWISE_TOLERANCES,
};

use crate::{EvalError, InputSlot, Model, ModelInfo};
use nalgebra::DMatrix;
use std::cell::RefCell;
use std::sync::Arc;

/// Invalid input to the stability analysis.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StabilityError {
    /// A matrix or vector had the wrong size.
    #[error("`{what}` has size {found}, expected {expected}")]
    Dimension {
        /// Which argument.
        what: &'static str,
        /// Expected size.
        expected: usize,
        /// Actual size.
        found: usize,
    },
    /// A matrix entry is NaN or infinite.
    #[error("`{what}` entry ({row}, {col}) is not finite")]
    NonFinite {
        /// Which matrix.
        what: &'static str,
        /// Row.
        row: usize,
        /// Column.
        col: usize,
    },
    /// The mass matrix is numerically singular.
    #[error("the mass matrix is singular (pivot ratio {ratio:e})")]
    SingularMass {
        /// Smallest over largest LU pivot magnitude.
        ratio: f64,
    },
    /// The model could not be evaluated at the equilibrium.
    #[error(transparent)]
    Eval(#[from] EvalError),
    /// A setting is out of range.
    #[error("setting `{name}` = {value} is invalid: {reason}")]
    InvalidSetting {
        /// Setting name.
        name: &'static str,
        /// Offending value.
        value: f64,
        /// Valid range.
        reason: &'static str,
    },
    /// The model's input vector has no speed slot.
    #[error("model `{model}` has no `speed` input slot")]
    NoSpeedInput {
        /// Model name.
        model: String,
    },
    /// The QR iteration for the eigenvalues did not converge (nor, if enabled, the dense Schur
    /// fallback).
    #[error("the eigenvalue iteration did not converge within {iterations} iterations (the fast QR, then the dense Schur fallback unless disabled)")]
    EigenNotConverged {
        /// Iteration limit used.
        iterations: usize,
    },
    /// The system has no DOFs.
    #[error("the linear system has no degrees of freedom")]
    Empty,
}

/// Pivot-ratio threshold for a singular mass matrix (see [`crate::integrate::ModelOde`]).
const MASS_SINGULAR_RATIO: f64 = 1e-14;

/// Linearised equations of motion `M δq̈ = (∂f/∂q) δq + (∂f/∂q̇) δq̇` about an equilibrium.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearSystem {
    /// Mass matrix `M`, `n × n`.
    pub mass: DMatrix<f64>,
    /// Stiffness Jacobian `∂f/∂q`, `n × n` (the negative of the stiffness matrix).
    pub dfdq: DMatrix<f64>,
    /// Damping Jacobian `∂f/∂q̇`, `n × n` (the negative of the damping matrix).
    pub dfdqd: DMatrix<f64>,
    /// DOF names (length `n`), shared by the systems [`linearise`] builds for one model.
    pub dof_names: Arc<[String]>,
}

/// The index of the first non-finite entry of `xs`. A product `x · 0` is NaN exactly for a
/// non-finite `x`, so four lanes of such sums tell whether there is one (without a branch per
/// entry, which the compiler vectorises); only then is it located.
pub(crate) fn first_non_finite(xs: &[f64]) -> Option<usize> {
    let mut acc = [0.0f64; 4];
    let chunks = xs.chunks_exact(4);
    let tail = chunks.remainder();
    for c in chunks {
        for (a, x) in acc.iter_mut().zip(c) {
            *a += x * 0.0;
        }
    }
    for x in tail {
        acc[0] += x * 0.0;
    }
    if acc.iter().all(|a| *a == 0.0) {
        None
    } else {
        xs.iter().position(|x| !x.is_finite())
    }
}

fn check_matrix(what: &'static str, m: &DMatrix<f64>, n: usize) -> Result<(), StabilityError> {
    if m.nrows() != n || m.ncols() != n {
        let found = if m.nrows() != n { m.nrows() } else { m.ncols() };
        return Err(StabilityError::Dimension {
            what,
            expected: n,
            found,
        });
    }
    // Column-major storage: the first non-finite entry by column, then row.
    match first_non_finite(m.as_slice()) {
        Some(k) => Err(StabilityError::NonFinite {
            what,
            row: k % n,
            col: k / n,
        }),
        None => Ok(()),
    }
}

impl LinearSystem {
    /// Build and check a linear system; `dof_names` may be empty (then `q0`, `q1`, … are used).
    pub fn new(
        mass: DMatrix<f64>,
        dfdq: DMatrix<f64>,
        dfdqd: DMatrix<f64>,
        dof_names: Vec<String>,
    ) -> Result<Self, StabilityError> {
        let n = mass.nrows();
        let dof_names: Arc<[String]> = if dof_names.is_empty() {
            (0..n).map(|i| format!("q{i}")).collect()
        } else {
            dof_names.into()
        };
        Self::with_names(mass, dfdq, dfdqd, dof_names)
    }

    /// [`Self::new`] with shared names (checked like the matrices: `n` of them).
    fn with_names(
        mass: DMatrix<f64>,
        dfdq: DMatrix<f64>,
        dfdqd: DMatrix<f64>,
        dof_names: Arc<[String]>,
    ) -> Result<Self, StabilityError> {
        let n = mass.nrows();
        if n == 0 {
            return Err(StabilityError::Empty);
        }
        check_matrix("mass", &mass, n)?;
        check_matrix("dfdq", &dfdq, n)?;
        check_matrix("dfdqd", &dfdqd, n)?;
        if dof_names.len() != n {
            return Err(StabilityError::Dimension {
                what: "dof_names",
                expected: n,
                found: dof_names.len(),
            });
        }
        Ok(Self {
            mass,
            dfdq,
            dfdqd,
            dof_names,
        })
    }

    /// Number of DOFs `n`.
    pub fn n_dof(&self) -> usize {
        self.mass.nrows()
    }

    /// The state matrix `A = [[0, I], [M⁻¹ ∂f/∂q, M⁻¹ ∂f/∂q̇]]` (`2n × 2n`).
    ///
    /// `M⁻¹` is applied by an LU factorisation with partial pivoting (Golub & Van Loan 2013,
    /// Alg. 3.4.1), the triangular solves written straight into the lower half of `A` and run
    /// over the factors' non-zero entries only (a mass matrix is usually block diagonal, often
    /// diagonal). `M` is singular if the smallest pivot is at most `10⁻¹⁴` of the largest.
    pub fn state_matrix(&self) -> Result<DMatrix<f64>, StabilityError> {
        let n = self.n_dof();
        let mut lu = self.mass.as_slice().to_vec();
        let mut perm = vec![0usize; n];
        for k in 0..n {
            let mut p = k;
            let mut best = lu[k + k * n].abs();
            for i in k + 1..n {
                let v = lu[i + k * n].abs();
                if v > best {
                    best = v;
                    p = i;
                }
            }
            perm[k] = p;
            if p != k {
                for j in 0..n {
                    lu.swap(k + j * n, p + j * n);
                }
            }
            let pivot = lu[k + k * n];
            if pivot == 0.0 {
                continue;
            }
            for i in k + 1..n {
                lu[i + k * n] /= pivot;
            }
            for j in k + 1..n {
                let akj = lu[k + j * n];
                if akj != 0.0 {
                    for i in k + 1..n {
                        lu[i + j * n] -= lu[i + k * n] * akj;
                    }
                }
            }
        }
        let (dmin, dmax) = (0..n)
            .map(|k| lu[k + k * n].abs())
            .fold((f64::INFINITY, 0.0f64), |(lo, hi), d| {
                (lo.min(d), hi.max(d))
            });
        let ratio = if dmax > 0.0 { dmin / dmax } else { 0.0 };
        if ratio.is_nan() || ratio <= MASS_SINGULAR_RATIO {
            return Err(StabilityError::SingularMass { ratio });
        }
        // The non-zero entries of the strict lower (unit) and upper triangles, by column.
        let mut lower: Vec<(usize, usize, f64)> = Vec::new();
        let mut upper: Vec<(usize, usize, f64)> = Vec::new();
        for k in 0..n {
            for i in k + 1..n {
                if lu[i + k * n] != 0.0 {
                    lower.push((k, i, lu[i + k * n]));
                }
            }
        }
        for k in (0..n).rev() {
            for i in (0..k).rev() {
                if lu[i + k * n] != 0.0 {
                    upper.push((k, i, lu[i + k * n]));
                }
            }
        }
        let diag: Vec<f64> = (0..n).map(|k| lu[k + k * n]).collect();
        // No row was exchanged (always so for a diagonal mass matrix): `P b = b`.
        let unpermuted = perm.iter().enumerate().all(|(k, &p)| p == k);
        let dim = 2 * n;
        let mut a = DMatrix::zeros(dim, dim);
        let out = a.as_mut_slice();
        for i in 0..n {
            out[i + (n + i) * dim] = 1.0;
        }
        for (block, rhs) in [(0, &self.dfdq), (n, &self.dfdqd)] {
            for j in 0..n {
                let x = &mut out[(block + j) * dim + n..(block + j + 1) * dim];
                x.copy_from_slice(rhs.column(j).as_slice());
                if !unpermuted {
                    for (k, &p) in perm.iter().enumerate() {
                        x.swap(k, p);
                    }
                }
                // L y = P b (unit diagonal), column by column.
                for &(k, i, l) in &lower {
                    x[i] -= l * x[k];
                }
                // U x = y, from the last column: each x[k] final before it is used.
                let mut next = 0;
                for k in (0..n).rev() {
                    x[k] /= diag[k];
                    let xk = x[k];
                    while next < upper.len() && upper[next].0 == k {
                        let (_, i, u) = upper[next];
                        x[i] -= u * xk;
                        next += 1;
                    }
                }
            }
        }
        Ok(a)
    }
}

/// Linearise `model` about `(q, q̇, u)` from its exact Jacobians (row-major in the model,
/// converted here).
pub fn linearise<M: Model + ?Sized>(
    model: &M,
    q: &[f64],
    qd: &[f64],
    u: &[f64],
) -> Result<LinearSystem, StabilityError> {
    linearise_with_forces(model, q, qd, u).map(|(sys, _)| sys)
}

/// [`linearise`], with the forces `f(q, q̇, u)` that the Jacobian evaluation returns as well
/// (for a caller that checks the equilibrium at the same point).
pub fn linearise_with_forces<M: Model + ?Sized>(
    model: &M,
    q: &[f64],
    qd: &[f64],
    u: &[f64],
) -> Result<(LinearSystem, Vec<f64>), StabilityError> {
    let info = model.info();
    let n = info.n_dof();
    for (what, v, expected) in [("q", q, n), ("qd", qd, n), ("u", u, info.n_inputs())] {
        if v.len() != expected {
            return Err(StabilityError::Dimension {
                what,
                expected,
                found: v.len(),
            });
        }
    }
    // The model writes row-major into the matrices' own storage; an in-place transpose then
    // makes them the column-major matrices (no second buffer).
    let mut m = DMatrix::zeros(n, n);
    let mut f = vec![0.0; n];
    let mut dfdq = DMatrix::zeros(n, n);
    let mut dfdqd = DMatrix::zeros(n, n);
    model.mass_matrix(q, u, m.as_mut_slice())?;
    model.jacobians(q, qd, u, &mut f, dfdq.as_mut_slice(), dfdqd.as_mut_slice())?;
    for a in [&mut m, &mut dfdq, &mut dfdqd] {
        a.transpose_mut();
    }
    let sys = LinearSystem::with_names(m, dfdq, dfdqd, shared_dof_names(info))?;
    Ok((sys, f))
}

thread_local! {
    /// The DOF names of the model linearised last on this thread.
    static DOF_NAMES: RefCell<Option<Arc<[String]>>> = const { RefCell::new(None) };
}

/// The DOF names of `info`, shared between linearisations: the names of the last model
/// linearised on this thread if they are the same names (compared by content), else a new
/// shared copy (a scan linearises one model at many speeds; copying its names each time
/// costs one allocation per DOF).
fn shared_dof_names(info: &ModelInfo) -> Arc<[String]> {
    DOF_NAMES.with(|cell| {
        let mut cell = cell.borrow_mut();
        if let Some(names) = cell.as_ref() {
            if names.len() == info.dofs.len()
                && names.iter().zip(&info.dofs).all(|(a, d)| *a == d.name)
            {
                return names.clone();
            }
        }
        let names: Arc<[String]> = info.dofs.iter().map(|d| d.name.clone()).collect();
        *cell = Some(names.clone());
        names
    })
}

/// A closure `V ↦ LinearSystem` for [`critical_speed`]: linearises `model` about the fixed
/// equilibrium `(q, q̇)` with the inputs `u` in which the [`InputSlot::Speed`] entry is replaced
/// by `V`. (For equilibria that move with speed, e.g. on a curve, write the closure yourself and
/// solve the steady state at each `V` first.)
pub fn speed_closure<'m, M: Model + ?Sized>(
    model: &'m M,
    q: &[f64],
    qd: &[f64],
    u: &[f64],
) -> Result<impl FnMut(f64) -> Result<LinearSystem, StabilityError> + 'm, StabilityError> {
    let info = model.info();
    let slot = info
        .inputs
        .iter()
        .position(|s| matches!(s, InputSlot::Speed))
        .ok_or_else(|| StabilityError::NoSpeedInput {
            model: info.name.clone(),
        })?;
    // Validate the dimensions once, up front (not the values: the speed slot may hold 0).
    let n = info.n_dof();
    for (what, v, expected) in [("q", q, n), ("qd", qd, n), ("u", u, info.n_inputs())] {
        if v.len() != expected {
            return Err(StabilityError::Dimension {
                what,
                expected,
                found: v.len(),
            });
        }
    }
    let (q, qd, mut u) = (q.to_vec(), qd.to_vec(), u.to_vec());
    Ok(move |v: f64| {
        u[slot] = v;
        linearise(model, &q, &qd, &u)
    })
}

#[cfg(test)]
mod tests;
