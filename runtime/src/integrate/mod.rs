//! ODE integrators for dynamic curving: fixed-step RK4, adaptive Dormand–Prince 5(4) and the
//! linearly implicit Rosenbrock method Rodas3 with step control.
//!
//! # First-order form
//!
//! A [`crate::Model`] `M(q,u) q̈ = f(q, q̇, u)` is integrated as `ẋ = F(t, x)` with
//! `x = (q, q̇)` and `F = (q̇, M⁻¹ f(q, q̇, u(t)))`, where `M` is factorised by LU at every
//! evaluation unless it is bit-for-bit equal to the last factorised one (then the factors are
//! reused; constant mass matrices are thus factorised once). Inputs `u(t)` (speed, curvature and
//! cant along the route) come from a closure. See [`ModelOde`]. Any other first-order system can
//! implement [`OdeSystem`] directly.
//!
//! The Jacobian used by the Rosenbrock method is
//! `∂F/∂x = [[0, I], [M⁻¹ ∂f/∂q, M⁻¹ ∂f/∂q̇]]`. It is exact when `M` does not depend on `q`;
//! otherwise the term `−M⁻¹ (∂M/∂q) q̈` is neglected (the model interface supplies no `∂M/∂q`).
//! A Rosenbrock method needs the exact Jacobian for its full order, so for a strongly
//! configuration-dependent `M` the local order of Rodas3 may drop; its error estimate still
//! controls the step, at the price of smaller steps.
//!
//! A [`ModelOde`] is a second-order system ([`OdeSystem::second_order`]): it hands the
//! Rosenbrock method `M`, `∂f/∂q` and `∂f/∂q̇`, and the stage equations
//! `(I/(hγ) − J) u = r` are solved through the `n × n` Schur complement
//! `α² M − α ∂f/∂q̇ − ∂f/∂q` (`α = 1/(hγ)`) instead of the `2n × 2n` iteration matrix — the
//! same linear system, an eighth of the factorisation work, and no `M⁻¹ ∂f/∂q` products
//! ([`LinearSolve`]; `linalg.rs` has the algebra). The inner loop allocates nothing.
//!
//! # Methods
//!
//! * [`rk4()`]: the classical 4th-order Runge–Kutta method (Kutta 1901; Hairer, Nørsett & Wanner,
//!   *Solving ODEs I*, 2nd ed., Table II.1.1), fixed step, as used by the seed (Nagurka 1983).
//! * [`dopri5()`]: Dormand & Prince (1980) 5(4) embedded pair with FSAL, local extrapolation and
//!   Hairer's 4th-order continuous extension (Hairer, Nørsett & Wanner, *Solving ODEs I*,
//!   Table II.5.2 and §II.6).
//! * [`rosenbrock()`]: Rodas3 (Sandu, Verwer, Blom, Spee, Carmichael & Potra 1997, *Atmos.
//!   Environ.* 31, 3459), a 4-stage, stiffly accurate, L-stable Rosenbrock method of order 3
//!   with an embedded order-2 solution, using the exact Jacobian `∂F/∂x`; implemented in the
//!   transformed form of Hairer & Wanner, *Solving ODEs II*, 2nd ed., §IV.7, eq. (7.25).
//!
//! Adaptive methods control the RMS norm of the local error estimate weighted by
//! `atol_i + rtol · max(|x_i|, |x̂_i|)` (Hairer, Nørsett & Wanner I, eq. II.4.11) with the step
//! factor `0.9 · err^{−1/(q+1)}` clamped to `[0.2, 5]` (`q` the lower order of the pair), or
//! Gustafsson's predictive controller ([`StepController`]), and Hairer's starting-step
//! heuristic (ibid., §II.4).
//!
//! The weights decide the work. For a model in first-order form the rates are components too,
//! and one `atol` for positions (m, rad) and rates (m/s, rad/s) alike makes a rate tolerance of
//! `1e-8 m/s` force the resolution of stiff, lightly damped modes of negligible amplitude (a
//! bolster on stiff anchor rods, a wheelset against its flange) that the L-stable Rosenbrock
//! method would otherwise damp: give rates their own `atol_components` (for curve entry,
//! `1e-7` on positions and `1e-4` on rates keep the peak wheel forces within 1e-4 of a
//! tight reference with a twentieth of the steps; `benches/dynamics.rs`).
//!
//! # Output
//!
//! [`Output::Times`] samples the solution at requested times — by the method's continuous
//! extension for Dormand–Prince, and by cubic Hermite interpolation between the step's end points
//! and end derivatives for RK4 and Rodas3 (locally `O(h⁴)`, consistent with both methods'
//! orders; Rodas3 takes the end derivative from the next step's Jacobian evaluation, so output
//! costs no evaluation); [`Output::EveryStep`] records every `k`-th accepted step and the final point.
//! Integration runs forward in time, `t_end > t0`.

pub mod dopri5;
pub mod model_ode;
pub mod rk4;
pub mod rosenbrock;

mod common;
pub(crate) mod linalg;

pub use dopri5::dopri5;
pub use model_ode::ModelOde;
pub use rk4::rk4;
pub use rosenbrock::rosenbrock;

use crate::EvalError;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// Why a first-order system could not be evaluated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OdeError {
    /// The model evaluation failed.
    #[error(transparent)]
    Eval(#[from] EvalError),
    /// The mass matrix is numerically singular.
    #[error("the mass matrix is singular")]
    SingularMass,
    /// The inputs `u(t)` could not be computed.
    #[error("inputs at t = {t} s: {error}")]
    Inputs {
        /// Time, s.
        t: f64,
        /// Why.
        error: crate::track::TrackError,
    },
}

/// A first-order system `ẋ = F(t, x)` with its Jacobian `∂F/∂x`.
pub trait OdeSystem {
    /// Dimension of `x`.
    fn dim(&self) -> usize;

    /// Evaluate `F(t, x)` into `dxdt`.
    fn rhs(&mut self, t: f64, x: &[f64], dxdt: &mut [f64]) -> Result<(), OdeError>;

    /// Evaluate `F(t, x)` into `dxdt` and `∂F/∂x` into `jac` (`dim × dim`; every entry must be
    /// written, the matrix is reused between calls).
    fn jacobian(
        &mut self,
        t: f64,
        x: &[f64],
        dxdt: &mut [f64],
        jac: &mut DMatrix<f64>,
    ) -> Result<(), OdeError>;

    /// Number of mass-matrix factorisations done so far (zero for explicit systems).
    fn mass_factorisations(&self) -> usize {
        0
    }

    /// `∂F/∂t` at `(t, x)` into `ft`, given `f = F(t, x)`, by the forward difference
    /// `(F(t + dt, x) − f)/dt`. Returns the number of evaluations of `F` it made (the
    /// default: one). A system that knows when it is locally autonomous may skip the
    /// evaluation ([`ModelOde`] does when its inputs do not change over `dt`).
    fn time_derivative(
        &mut self,
        t: f64,
        x: &[f64],
        f: &[f64],
        dt: f64,
        ft: &mut [f64],
    ) -> Result<usize, OdeError> {
        self.rhs(t + dt, x, ft)?;
        for (d, f) in ft.iter_mut().zip(f) {
            *d = (*d - f) / dt;
        }
        Ok(1)
    }

    /// `Some(n)` when the system is second order: `x = (q, v)` with `n` positions and `n` rates,
    /// `F = (v, M⁻¹ f(t, q, v))`, and [`OdeSystem::second_order_jacobian`] supplies `M`,
    /// `∂f/∂q`, `∂f/∂v`. The Rosenbrock methods then solve their stage equations by an `n × n`
    /// Schur complement instead of the `2n × 2n` iteration matrix (see `linalg.rs`). The
    /// default is `None`.
    fn second_order(&self) -> Option<usize> {
        None
    }

    /// Evaluate `F(t, x)` into `dxdt` and the blocks of the second-order Jacobian into `blocks`
    /// (so that `∂F/∂x = [[0, I], [M⁻¹ ∂f/∂q, M⁻¹ ∂f/∂v]]`). Called only when
    /// [`OdeSystem::second_order`] is `Some`; the default builds the blocks from
    /// [`OdeSystem::jacobian`] with `M = I`.
    fn second_order_jacobian(
        &mut self,
        t: f64,
        x: &[f64],
        dxdt: &mut [f64],
        blocks: &mut SecondOrderJacobian,
    ) -> Result<(), OdeError> {
        let n = blocks.n;
        let mut jac = DMatrix::zeros(2 * n, 2 * n);
        self.jacobian(t, x, dxdt, &mut jac)?;
        for i in 0..n {
            for j in 0..n {
                blocks.mass[i * n + j] = if i == j { 1.0 } else { 0.0 };
                blocks.dfdq[i * n + j] = jac[(n + i, j)];
                blocks.dfdqd[i * n + j] = jac[(n + i, n + j)];
            }
        }
        Ok(())
    }
}

/// The blocks of a second-order system's Jacobian (row-major `n × n` each):
/// `∂F/∂x = [[0, I], [M⁻¹ dfdq, M⁻¹ dfdqd]]`.
#[derive(Debug, Clone, PartialEq)]
pub struct SecondOrderJacobian {
    /// Number of positions.
    pub n: usize,
    /// Mass matrix `M` at the evaluation point.
    pub mass: Vec<f64>,
    /// `∂f/∂q`.
    pub dfdq: Vec<f64>,
    /// `∂f/∂v`.
    pub dfdqd: Vec<f64>,
}

impl SecondOrderJacobian {
    /// Zeroed blocks for `n` positions.
    pub fn new(n: usize) -> Self {
        Self {
            n,
            mass: vec![0.0; n * n],
            dfdq: vec![0.0; n * n],
            dfdqd: vec![0.0; n * n],
        }
    }
}

/// Invalid input to an integrator (reported before any step).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IntegrateError {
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
    /// The time interval is empty, reversed or not finite.
    #[error("time interval [{t0}, {t_end}] must be finite with t_end > t0")]
    Interval {
        /// Start time.
        t0: f64,
        /// End time.
        t_end: f64,
    },
    /// A requested output time is outside the interval, not finite, or out of order.
    #[error("output time #{index} = {time} must be finite, non-decreasing and within [t0, t_end]")]
    OutputTime {
        /// Index in [`Output::Times`].
        index: usize,
        /// Offending value.
        time: f64,
    },
    /// The initial state has a NaN or infinite entry.
    #[error("initial state entry x0[{index}] = {value} is not finite")]
    NonFiniteStart {
        /// Entry index.
        index: usize,
        /// Offending value.
        value: f64,
    },
}

/// Which solution values are recorded.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Output {
    /// At these times (finite, non-decreasing, within `[t0, t_end]`), interpolated.
    Times(Vec<f64>),
    /// The initial point, every `k`-th accepted step (`k ≥ 1`) and the final point.
    EveryStep(usize),
}

/// Settings of [`rk4()`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Rk4Settings {
    /// Requested step, s. The step actually used is `(t_end − t0)/N` with the smallest `N` that
    /// makes it not larger than this, so that the last step ends exactly at `t_end`.
    pub step: f64,
}

/// Settings of the adaptive methods [`dopri5()`] and [`rosenbrock()`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct AdaptiveSettings {
    /// Relative tolerance. Default `1e-6`.
    pub rtol: f64,
    /// Absolute tolerance applied to every component, in the component's units. Default `1e-9`.
    pub atol: f64,
    /// Per-component absolute tolerances (overrides `atol` when not empty; length `dim`).
    pub atol_components: Vec<f64>,
    /// Initial step, s; `None` selects it automatically (Hairer's heuristic).
    pub initial_step: Option<f64>,
    /// Smallest step, s, before giving up with [`IntegrationStatus::StepTooSmall`]. Default
    /// `1e-12`.
    pub min_step: f64,
    /// Largest step, s; `None` (the default) leaves it unbounded.
    pub max_step: Option<f64>,
    /// Maximum number of attempted steps. Default `1 000 000`.
    pub max_steps: usize,
    /// How the Rosenbrock methods solve their stage equations (ignored by explicit methods).
    /// Default [`LinearSolve::Structured`].
    pub linear_solve: LinearSolve,
    /// The step-size controller. Default [`StepController::Standard`].
    pub controller: StepController,
}

/// How a Rosenbrock method solves its stage equations `(I/(hγ) − J) u = r`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LinearSolve {
    /// By the `n × n` Schur complement `α² M − α ∂f/∂v − ∂f/∂q` when the system is second
    /// order ([`OdeSystem::second_order`]; a [`ModelOde`] is), densely otherwise.
    #[default]
    Structured,
    /// Always by LU of the full `dim × dim` iteration matrix (the reference path).
    Dense,
}

/// The step-size controller of the adaptive methods.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StepController {
    /// `h · clamp(0.9 err^{−1/q}, 0.2, 5)`, no growth right after a rejection (Hairer, Nørsett
    /// & Wanner I, eq. II.4.13).
    #[default]
    Standard,
    /// Gustafsson's predictive PI controller (Gustafsson 1994, *ACM TOMS* 20, 496; Hairer &
    /// Wanner II, eq. IV.8.21): after an accepted step the factor is multiplied by
    /// `(h/h_prev) · (err_prev/err)^{1/q}`, which damps the accept/reject cycling of the
    /// standard controller when the error is dominated by stiff, rapidly varying components.
    Gustafsson,
}

impl Default for AdaptiveSettings {
    fn default() -> Self {
        Self {
            rtol: 1e-6,
            atol: 1e-9,
            atol_components: Vec::new(),
            initial_step: None,
            min_step: 1e-12,
            max_step: None,
            max_steps: 1_000_000,
            linear_solve: LinearSolve::Structured,
            controller: StepController::Standard,
        }
    }
}

/// An integration method with its settings, for [`integrate`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Fixed-step classical Runge–Kutta.
    Rk4(Rk4Settings),
    /// Adaptive Dormand–Prince 5(4).
    DormandPrince(AdaptiveSettings),
    /// Adaptive Rosenbrock Rodas3 with the exact Jacobian.
    Rosenbrock(AdaptiveSettings),
}

/// How an integration ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum IntegrationStatus {
    /// Reached `t_end`.
    Completed,
    /// The step size fell below `min_step` at time `t`.
    StepTooSmall {
        /// Time of the last accepted state, s.
        t: f64,
    },
    /// The model could not be evaluated in the step starting at `t`.
    EvalFailed {
        /// Time of the last accepted state, s.
        t: f64,
        /// The evaluation error.
        #[serde(serialize_with = "crate::serialize_display")]
        error: EvalError,
    },
    /// The inputs `u(t)` could not be computed in the step starting at `t`.
    InputFailed {
        /// Time of the last accepted state, s.
        t: f64,
        /// Why.
        #[serde(serialize_with = "crate::serialize_display")]
        error: crate::track::TrackError,
    },
    /// The mass matrix was singular in the step starting at `t`.
    SingularMass {
        /// Time of the last accepted state, s.
        t: f64,
    },
    /// A non-finite value appeared in the step starting at `t` (fixed-step method), or in
    /// every trial down to the minimum step (adaptive methods).
    NonFinite {
        /// Time of the last accepted state, s.
        t: f64,
    },
    /// `max_steps` attempted steps were used up at time `t`.
    MaxSteps {
        /// Time of the last accepted state, s.
        t: f64,
    },
}

impl IntegrationStatus {
    /// `true` when the integration reached `t_end`.
    pub fn is_completed(&self) -> bool {
        matches!(self, IntegrationStatus::Completed)
    }
}

impl std::fmt::Display for IntegrationStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            IntegrationStatus::Completed => write!(f, "completed"),
            IntegrationStatus::StepTooSmall { t } => {
                write!(
                    f,
                    "stopped at t = {t:.4} s: the step size fell below the minimum"
                )
            }
            IntegrationStatus::EvalFailed { t, error } => {
                write!(
                    f,
                    "stopped at t = {t:.4} s: the model could not be evaluated ({error})"
                )
            }
            IntegrationStatus::InputFailed { t, error } => {
                write!(
                    f,
                    "stopped at t = {t:.4} s: the track inputs could not be computed ({error})"
                )
            }
            IntegrationStatus::SingularMass { t } => {
                write!(f, "stopped at t = {t:.4} s: the mass matrix is singular")
            }
            IntegrationStatus::NonFinite { t } => {
                write!(f, "stopped at t = {t:.4} s: a non-finite value appeared")
            }
            IntegrationStatus::MaxSteps { t } => {
                write!(f, "stopped at t = {t:.4} s: the step limit was reached")
            }
        }
    }
}

/// Work done by an integration.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct IntegrationStatistics {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps.
    pub rejected_steps: usize,
    /// Evaluations of `F` (excluding those made inside Jacobian evaluations).
    pub rhs_evals: usize,
    /// Jacobian evaluations.
    pub jacobian_evals: usize,
    /// LU factorisations of the Rosenbrock iteration matrix `I/(hγ) − J`.
    pub lu_factorisations: usize,
    /// LU factorisations of the mass matrix (reported by the system).
    pub mass_factorisations: usize,
}

impl std::fmt::Display for IntegrationStatistics {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} steps ({} rejected), {} right-hand-side and {} Jacobian evaluations, {} LU factorisations, {} mass-matrix factorisations",
            self.steps,
            self.rejected_steps,
            self.rhs_evals,
            self.jacobian_evals,
            self.lu_factorisations,
            self.mass_factorisations
        )
    }
}

/// Result of an integration.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// How it ended.
    pub status: IntegrationStatus,
    /// Sample times, s (only those reached: after a failure the samples end at `t_last`).
    pub t: Vec<f64>,
    /// Sampled states (each of length `dim`).
    pub x: Vec<Vec<f64>>,
    /// Time of the last accepted state, s.
    pub t_last: f64,
    /// The last accepted state.
    pub x_last: Vec<f64>,
    /// Work counters.
    pub statistics: IntegrationStatistics,
}

/// Integrate `system` from `(t0, x0)` to `t_end` with `method`, recording `output`.
pub fn integrate<S: OdeSystem + ?Sized>(
    system: &mut S,
    t0: f64,
    t_end: f64,
    x0: &[f64],
    method: &Method,
    output: &Output,
) -> Result<Solution, IntegrateError> {
    match method {
        Method::Rk4(s) => rk4(system, t0, t_end, x0, s, output),
        Method::DormandPrince(s) => dopri5(system, t0, t_end, x0, s, output),
        Method::Rosenbrock(s) => rosenbrock(system, t0, t_end, x0, s, output),
    }
}

#[cfg(test)]
pub(crate) mod test_models;

#[cfg(test)]
mod tests;
