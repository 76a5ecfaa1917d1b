//! Nonlinear equation solvers: Powell's hybrid (dogleg) trust-region Newton method and natural
//! parameter continuation.
//!
//! # Problem
//!
//! Find `x ∈ ℝⁿ` with `r(x) = 0`, where `r: ℝⁿ → ℝⁿ` and its exact Jacobian `J = ∂r/∂x` are
//! supplied through the [`Problem`] trait (or as two closures with [`FnProblem`]). Evaluation
//! failures (an external block out of range, a non-finite force) come back as
//! [`crate::EvalError`] and become a *status* of the solve, never a panic.
//!
//! # Scaling
//!
//! Equations and unknowns of a curving model have mixed units (N, N·m, m, rad, rad/s). The
//! solver works in scaled variables
//!
//! ```text
//!     x̃ = D_x⁻¹ x,   r̃(x̃) = D_r⁻¹ r(D_x x̃),   J̃ = D_r⁻¹ J D_x,
//! ```
//!
//! with per-unknown scales `D_x = diag(s_x)` (a characteristic size: 1 mm, 1 mrad, …) and
//! per-equation scales `D_r = diag(s_r)` (a characteristic force or moment). Convergence is
//! declared when `‖r̃‖_∞ ≤ tol` (default `1e-9`).
//!
//! # Method
//!
//! [`newton::solve`] implements Powell's hybrid method (Powell 1970; Moré, Garbow & Hillstrom,
//! MINPACK-1, 1980): at every iterate the Gauss–Newton step `p_N = −J̃⁻¹ r̃` and the Cauchy
//! (steepest-descent) point `p_C = −(‖g‖²/‖J̃g‖²) g`, `g = J̃ᵀ r̃`, are blended on the dogleg path
//! inside a trust region of radius `Δ` on the merit `φ = ½‖r̃‖²`; the radius is adapted from the
//! ratio of actual to predicted reduction (Nocedal & Wright, *Numerical Optimization*, 2nd ed.,
//! Alg. 4.1 and §11.2). Far from a root the step is close to steepest descent, near it the method
//! is Newton–Raphson with quadratic convergence — the "combined steepest-descent/Newton" method of
//! the seed (Nagurka 1983). When repeated trust-region contractions fail to reduce `φ`, a
//! backtracking Armijo line search along the Newton direction (or the steepest-descent direction
//! if `J̃` is singular) is tried as a fallback (Dennis & Schnabel 1983, Alg. A6.3.1).
//!
//! Optionally the iteration starts with pseudo-transient continuation
//! ([`NewtonSettings::pseudo_transient`], [`PseudoTransient`]; Kelley & Keyes 1998): shifted
//! Newton steps `(J̃ − I/δ) p = −r̃` of the flow `ẋ̃ = r̃`, the pseudo-time step `δ` growing by
//! switched evolution relaxation until the dogleg takes over — the steady curving solver's
//! cold start on many wheelsets, where the dogleg from the centred state needs more iterations
//! the more wheelsets there are.
//!
//! [`steady()`] wraps a [`crate::Model`]'s steady-state residual, and [`continuation()`] sweeps a
//! parameter with warm starts, a secant predictor and step halving.

pub mod continuation;
pub mod newton;
pub mod sparse;
pub mod steady;

pub use continuation::{
    continuation, ContinuationPoint, ContinuationReport, ContinuationSettings, ContinuationStatus,
    Predictor,
};
pub use newton::{
    solve, solve_with, LinearSolver, NewtonReport, NewtonSettings, NewtonStatus, NewtonWorkspace,
    PseudoTransient, Statistics, TrustNorm, SHARED_MAX_DIM, SPARSE_MAX_DENSITY, SPARSE_MIN_DIM,
};
pub use sparse::{CscMatrix, SparseLu};
pub use steady::{steady, steady_with, SteadyProblem};

use crate::EvalError;

/// A square nonlinear system `r(x) = 0` with an exact Jacobian.
///
/// The solver hands the problem its own storage: `x`, `r` and the row-major Jacobian are
/// slices of a [`NewtonWorkspace`], written in place (no copy, no allocation).
pub trait Problem {
    /// Number of unknowns (and of equations).
    fn dim(&self) -> usize;

    /// Evaluate the residual `r(x)` into `r` (length [`Problem::dim`]).
    fn residual(&mut self, x: &[f64], r: &mut [f64]) -> Result<(), EvalError>;

    /// Evaluate the residual and its Jacobian `J_ij = ∂r_i/∂x_j` into `jac`, row-major
    /// (`jac[i * dim + j]`, as [`crate::Model::steady_jacobian`] writes it; every entry must
    /// be written, the storage is reused between calls).
    fn jacobian(&mut self, x: &[f64], r: &mut [f64], jac: &mut [f64]) -> Result<(), EvalError>;

    /// The structural pattern of the Jacobian, if known: `(row, col)` pairs outside which
    /// every entry of [`Problem::jacobian`] is zero at every `x` (repeats allowed). With it,
    /// [`newton::solve`] may factorise the Newton step by the [`sparse`] LU (see
    /// [`LinearSolver`]); a Jacobian with a nonzero outside the pattern is factorised densely
    /// instead, so a pattern that is too small costs time, not correctness. Default: `None`
    /// (dense).
    fn jacobian_pattern(&self) -> Option<Vec<(usize, usize)>> {
        None
    }
}

/// A [`Problem`] made of two closures: the residual and the residual with its (row-major)
/// Jacobian.
pub struct FnProblem<R, J>
where
    R: FnMut(&[f64], &mut [f64]) -> Result<(), EvalError>,
    J: FnMut(&[f64], &mut [f64], &mut [f64]) -> Result<(), EvalError>,
{
    dim: usize,
    residual: R,
    jacobian: J,
    pattern: Option<Vec<(usize, usize)>>,
}

impl<R, J> FnProblem<R, J>
where
    R: FnMut(&[f64], &mut [f64]) -> Result<(), EvalError>,
    J: FnMut(&[f64], &mut [f64], &mut [f64]) -> Result<(), EvalError>,
{
    /// A problem of `dim` unknowns from a residual closure and a residual-plus-Jacobian closure
    /// (the Jacobian row-major, see [`Problem::jacobian`]).
    pub fn new(dim: usize, residual: R, jacobian: J) -> Self {
        Self {
            dim,
            residual,
            jacobian,
            pattern: None,
        }
    }

    /// The same problem with a known Jacobian pattern ([`Problem::jacobian_pattern`]).
    pub fn with_pattern(mut self, pattern: Vec<(usize, usize)>) -> Self {
        self.pattern = Some(pattern);
        self
    }
}

impl<R, J> Problem for FnProblem<R, J>
where
    R: FnMut(&[f64], &mut [f64]) -> Result<(), EvalError>,
    J: FnMut(&[f64], &mut [f64], &mut [f64]) -> Result<(), EvalError>,
{
    fn dim(&self) -> usize {
        self.dim
    }
    fn residual(&mut self, x: &[f64], r: &mut [f64]) -> Result<(), EvalError> {
        (self.residual)(x, r)
    }
    fn jacobian(&mut self, x: &[f64], r: &mut [f64], jac: &mut [f64]) -> Result<(), EvalError> {
        (self.jacobian)(x, r, jac)
    }
    fn jacobian_pattern(&self) -> Option<Vec<(usize, usize)>> {
        self.pattern.clone()
    }
}

/// Invalid input to a solver: reported before any iteration, as an error (not a status).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolveError {
    /// A vector had the wrong length.
    #[error("`{what}` has length {found}, expected {expected}")]
    Dimension {
        /// Which argument.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        found: usize,
    },
    /// A setting is out of its valid range.
    #[error("setting `{name}` = {value} is invalid: {reason}")]
    InvalidSetting {
        /// Setting name.
        name: &'static str,
        /// Offending value.
        value: f64,
        /// What the valid range is.
        reason: &'static str,
    },
    /// A scale factor is not a positive finite number.
    #[error("scale `{what}[{index}]` = {value} must be positive and finite")]
    InvalidScale {
        /// `residual_scale` or `unknown_scale`.
        what: &'static str,
        /// Entry index.
        index: usize,
        /// Offending value.
        value: f64,
    },
    /// An initial guess entry is NaN or infinite.
    #[error("initial guess `x0[{index}]` = {value} is not finite")]
    NonFiniteStart {
        /// Entry index.
        index: usize,
        /// Offending value.
        value: f64,
    },
    /// The problem has no unknowns.
    #[error("the problem has no unknowns")]
    Empty,
}

#[cfg(test)]
mod tests;
