//! Powell's hybrid (dogleg) trust-region Newton method with a backtracking line-search fallback.
//!
//! Notation (see the [module overview](super)): scaled unknowns `z = D_x⁻¹ x`, scaled residual
//! `F(z) = D_r⁻¹ r(D_x z)`, scaled Jacobian `J̃ = D_r⁻¹ J D_x`, merit `φ = ½‖F‖₂²`.
//!
//! Each iteration uses the exact Jacobian at the current iterate once and factorises `J̃` (LU
//! with partial pivoting, in place; `J̃` counts as singular when
//! `min |u_ii| ≤ singular_tol · max |u_ii|`). Then, reusing that Jacobian:
//!
//! 1. the dogleg step `p(Δ)` is formed from the Newton step `p_N = −J̃⁻¹F` and the Cauchy point
//!    `p_C = −(‖g‖²/‖J̃g‖²) g`, `g = J̃ᵀF` (Nocedal & Wright 2006, §4.1, eq. 4.16): `p_N` if
//!    `‖p_N‖ ≤ Δ`, `−Δ g/‖g‖` if `‖p_C‖ ≥ Δ`, otherwise the point of `p_C + τ (p_N − p_C)` on
//!    the sphere `‖p‖ = Δ`; when `J̃` is singular the path degenerates to steepest descent;
//! 2. with `ρ = (φ(z) − φ(z+p)) / (φ(z) − ½‖F + J̃p‖²)` the step is accepted if `ρ > 10⁻⁴`; the
//!    radius is set to `¼‖p‖` if `ρ < ¼` and doubled (up to `max_trust_radius`) if `ρ > ¾` and the
//!    step reached the boundary (Nocedal & Wright 2006, Alg. 4.1). A trial point where the model
//!    cannot be evaluated (for instance outside a contact table) or gives a non-finite residual
//!    counts as `ρ = −∞`: the region shrinks and the step is retried;
//! 3. after `max_contractions` consecutive rejections, or when the step falls below the step
//!    tolerance, a backtracking line search `z + α d`, `α = 1, ½, ¼, …`, with the Armijo condition
//!    `φ(z + αd) ≤ φ(z) + c₁ α gᵀd` is tried along `d = p_N` (or `d = −g` if `J̃` is singular)
//!    (Dennis & Schnabel 1983, Alg. A6.3.1).
//!
//! Convergence: `‖F‖_∞ ≤ residual_tol` at a point with finite unknowns and residuals. The merit
//! decreases monotonically, so the current iterate is always the best one found (after the
//! pseudo-transient steps, if any, below).
//!
//! Optionally ([`NewtonSettings::pseudo_transient`]) the iteration starts with pseudo-transient
//! continuation (Ψtc; Kelley & Keyes 1998, "Convergence analysis of pseudo-transient
//! continuation", SIAM J. Numer. Anal. 35; Coffey, Kelley & Keyes 2003, SIAM J. Sci. Comput.
//! 25): implicit-Euler steps `(J̃ − I/δ_k) p = −F(z_k)` of the flow `ż = F(z)`, every step
//! taken (no merit test), the pseudo-time step by switched evolution relaxation (SER, Mulder &
//! van Leer 1985) `δ_{k+1} = δ_k ‖F_k‖₂/‖F_{k+1}‖₂`, at least doubled after a decrease
//! ([`PseudoTransient::min_growth`]); a trial that cannot be evaluated, or a singular shifted
//! matrix, quarters `δ` and the step is retried. From `δ ≥` [`PseudoTransient::handover_step`]
//! the dogleg iteration above continues from the last iterate (the merit is monotone from
//! there on, not during the pseudo-transient steps). The shifted matrix has `J̃`'s pattern plus
//! the diagonal, factorised by the same dense or sparse LU.
//!
//! The Jacobian of an iterate reached by a full Newton step is usually evaluated together with
//! the residual at the trial point (see [`solve`], "Evaluations"), so that an iteration costs
//! one residual-with-Jacobian evaluation instead of a residual and a residual with Jacobian.

use super::sparse::{CscMatrix, SparseLu};
use super::{Problem, SolveError};
use crate::EvalError;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// Acceptance threshold on the reduction ratio `ρ` (Nocedal & Wright 2006, Alg. 4.1 uses any
/// `η ∈ [0, ¼)`; a small positive value rejects steps that do not reduce the merit at all).
const ACCEPT_RATIO: f64 = 1e-4;

/// Settings of [`solve`]. All tolerances are in scaled units (see the [module docs](super)).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct NewtonSettings {
    /// Convergence tolerance on `‖D_r⁻¹ r‖_∞`. Default `1e-9`.
    pub residual_tol: f64,
    /// Relative step tolerance: a step with `‖p‖₂ ≤ step_tol · (‖z‖₂ + step_tol)` cannot make
    /// progress. Default `1e-14`.
    pub step_tol: f64,
    /// Maximum number of iterations (Jacobian evaluations). Default `100`.
    pub max_iterations: usize,
    /// Initial trust radius `Δ₀` in scaled unknowns. Default `100` (MINPACK's `factor`).
    pub initial_trust_radius: f64,
    /// Upper bound of the trust radius, scaled units. Default `1e10`.
    pub max_trust_radius: f64,
    /// Consecutive rejected trust-region steps (with one Jacobian) before the line-search
    /// fallback. Default `12` (a contraction of about 4¹² ≈ 1.7·10⁷).
    pub max_contractions: usize,
    /// Maximum number of halvings in the fallback line search; `0` disables it. Default `30`.
    pub max_backtracks: usize,
    /// Armijo sufficient-decrease constant `c₁ ∈ (0, 1)`. Default `1e-4` (Dennis & Schnabel).
    pub armijo: f64,
    /// Reciprocal pivot-ratio threshold below which `J̃` counts as singular. Default `1e-13`.
    pub singular_tol: f64,
    /// The iteration has diverged when `‖z‖₂` exceeds this. Default `1e12`.
    pub divergence_limit: f64,
    /// Stationarity tolerance: the iterate is a stationary point of the merit (no descent
    /// direction left) when `‖g‖₂ ≤ gradient_tol · ‖J̃‖_F · ‖F‖₂`, a scale-free cosine between
    /// the residual and the range of `J̃`. Default `1e-12`.
    pub gradient_tol: f64,
    /// Per-equation scales `s_r` (e.g. a characteristic force, N). Empty means all ones.
    pub residual_scale: Vec<f64>,
    /// Per-unknown scales `s_x` (e.g. 1e-3 m, 1e-3 rad). Empty means all ones.
    pub unknown_scale: Vec<f64>,
    /// The norm of the trust region (and of every radius and step length above). Default
    /// [`TrustNorm::Euclidean`].
    pub trust_norm: TrustNorm,
    /// MINPACK's adaptive scaling of the trust region (hybrj, `mode = 1`; Moré 1978): the
    /// region is `‖D p‖ ≤ Δ` with `D = diag(d)`, `d_j` the largest Euclidean norm of column `j`
    /// of `J̃` seen so far, and `Δ₀ = initial_trust_radius · ‖D z₀‖` (or
    /// `initial_trust_radius` at `z₀ = 0`): unknowns on which the residual depends strongly (a
    /// wheelset in flange contact) take short steps, the others long ones, each by its own
    /// measure instead of one radius for all. Default `false`.
    pub adaptive_scaling: bool,
    /// Evaluate the starting point with its Jacobian ([`Problem::jacobian`], which returns the
    /// residual too) instead of the residual alone: one evaluation less when the start is not
    /// a root (a warm start from a neighbouring case), the Jacobian's extra work unused when it
    /// is. The iterates are the same either way. Default `false`.
    pub jacobian_at_start: bool,
    /// How the Newton step's linear system is factorised. Default [`LinearSolver::Auto`].
    pub linear_solver: LinearSolver,
    /// Pseudo-transient continuation before the dogleg (see [`PseudoTransient`] and [`solve`],
    /// "Pseudo-transient continuation"); `None`, the default, starts with the dogleg.
    pub pseudo_transient: Option<PseudoTransient>,
}

/// Pseudo-transient continuation (Ψtc; Kelley & Keyes 1998, Coffey, Kelley & Keyes 2003): the
/// first iterations of [`solve`] are implicit-Euler steps of the pseudo-time flow `ż = F(z)` in
/// the scaled unknowns, `(J̃ − I/δ_k) p = −F(z_k)`, `z_{k+1} = z_k + p`, with the pseudo-time step
/// `δ` grown by switched evolution relaxation until the dogleg Newton iteration takes over.
///
/// The flow `ż = F` is the overdamped motion under the residual: for a model's steady problem
/// the residual is the generalised force, `r = f(q, q̇, u)`, so every unknown moves the way its
/// force pushes it (the spin rates as `I ω̇ = M`), with a pseudo-mass equal to its scale; near a
/// stable equilibrium the flow settles on it. A residual of the opposite sign (`−f`) makes the
/// flow run away from the root: use the dogleg alone for such a problem.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PseudoTransient {
    /// The first pseudo-time step `δ₀`, in the scaled unknowns' units (a scaled unknown moves
    /// by about `δ₀ F` in the first step while `J̃` is small against `1/δ₀`). Default `10`.
    pub initial_step: f64,
    /// The switched evolution relaxation rule `δ_{k+1} = δ_k ‖F_k‖₂ / ‖F_{k+1}‖₂`, with at
    /// least this factor after a step that reduced `‖F‖₂` (growth by the residual ratio alone
    /// creeps when the residual falls slowly). Default `2`; `1` is the plain rule.
    pub min_growth: f64,
    /// The pseudo-time step from which the dogleg takes over (the shift `I/δ` is then
    /// negligible: the step is Newton's). Default `1e4`.
    pub handover_step: f64,
}

impl Default for PseudoTransient {
    fn default() -> Self {
        Self {
            initial_step: 10.0,
            min_growth: 2.0,
            handover_step: 1e4,
        }
    }
}

/// The factorisation of the Newton step (see [`solve`], "Linear algebra").
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LinearSolver {
    /// The sparse LU when the problem has a [`Problem::jacobian_pattern`], at least
    /// [`SPARSE_MIN_DIM`] unknowns and at most [`SPARSE_MAX_DENSITY`] `n²` structural nonzeros;
    /// the dense LU otherwise.
    #[default]
    Auto,
    /// Always the dense LU with partial pivoting.
    Dense,
    /// The sparse LU whenever the problem has a pattern, whatever its size (for tests and
    /// measurements).
    Sparse,
}

/// The fewest unknowns for which [`LinearSolver::Auto`] uses the sparse LU, from the crossover
/// measured by `benches/scaling.rs` on the rigid-frame and chain models: the sparse LU alone
/// is faster than the dense one from 14–26 unknowns, a whole Newton iteration (whose cost is
/// mostly the model's evaluation) within ±3 % of the dense one at 26 and 32 unknowns and about
/// 5 % faster from 50 (7 % at 64).
pub const SPARSE_MIN_DIM: usize = 40;

/// The largest fraction of structural nonzeros (`nnz / n²`) for which [`LinearSolver::Auto`]
/// uses the sparse LU.
pub const SPARSE_MAX_DENSITY: f64 = 0.25;

/// The norm in which the trust region `‖p‖ ≤ Δ` of [`solve`] is measured (scaled unknowns).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrustNorm {
    /// `‖p‖₂`: the classical dogleg (a ball). For a system of many loosely coupled parts (the
    /// wheelsets of a long vehicle) the step each part may take shrinks like `1/√parts`.
    #[default]
    Euclidean,
    /// `‖p‖∞`: a box, every scaled unknown moves at most `Δ`, whatever the number of unknowns;
    /// the dogleg path is cut where it leaves the box.
    Max,
}

impl TrustNorm {
    /// `‖p‖` in this norm.
    pub fn norm(self, p: &DVector<f64>) -> f64 {
        match self {
            TrustNorm::Euclidean => p.norm(),
            TrustNorm::Max => p.amax(),
        }
    }
}

impl Default for NewtonSettings {
    fn default() -> Self {
        Self {
            residual_tol: 1e-9,
            step_tol: 1e-14,
            max_iterations: 100,
            initial_trust_radius: 100.0,
            max_trust_radius: 1e10,
            max_contractions: 12,
            max_backtracks: 30,
            armijo: 1e-4,
            singular_tol: 1e-13,
            divergence_limit: 1e12,
            gradient_tol: 1e-12,
            residual_scale: Vec::new(),
            unknown_scale: Vec::new(),
            trust_norm: TrustNorm::Euclidean,
            adaptive_scaling: false,
            jacobian_at_start: false,
            linear_solver: LinearSolver::Auto,
            pseudo_transient: None,
        }
    }
}

fn positive(name: &'static str, value: f64) -> Result<(), SolveError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SolveError::InvalidSetting {
            name,
            value,
            reason: "must be positive and finite",
        })
    }
}

/// Check the scale vector `s` (empty: all ones) for `n` unknowns and write it into `out`
/// (resized only if its length differs).
fn scales_into(
    what: &'static str,
    s: &[f64],
    n: usize,
    out: &mut DVector<f64>,
) -> Result<(), SolveError> {
    if !s.is_empty() && s.len() != n {
        return Err(SolveError::Dimension {
            what,
            expected: n,
            found: s.len(),
        });
    }
    for (index, &value) in s.iter().enumerate() {
        if !(value.is_finite() && value > 0.0) {
            return Err(SolveError::InvalidScale { what, index, value });
        }
    }
    if out.len() != n {
        *out = DVector::zeros(n);
    }
    if s.is_empty() {
        out.fill(1.0);
    } else {
        out.copy_from_slice(s);
    }
    Ok(())
}

impl NewtonSettings {
    /// Check every setting; `n` is the number of unknowns (for the scale vectors). Returns the
    /// residual and unknown scale vectors.
    pub fn validate(&self, n: usize) -> Result<(DVector<f64>, DVector<f64>), SolveError> {
        let (mut sr, mut sx) = (DVector::zeros(n), DVector::zeros(n));
        self.validate_into(n, &mut sr, &mut sx)?;
        Ok((sr, sx))
    }

    /// [`NewtonSettings::validate`] writing the scale vectors into `sr` and `sx` (resized if
    /// their length is not `n`), without allocating otherwise.
    fn validate_into(
        &self,
        n: usize,
        sr: &mut DVector<f64>,
        sx: &mut DVector<f64>,
    ) -> Result<(), SolveError> {
        positive("residual_tol", self.residual_tol)?;
        positive("step_tol", self.step_tol)?;
        positive("initial_trust_radius", self.initial_trust_radius)?;
        positive("max_trust_radius", self.max_trust_radius)?;
        positive("singular_tol", self.singular_tol)?;
        positive("divergence_limit", self.divergence_limit)?;
        positive("gradient_tol", self.gradient_tol)?;
        if self.max_trust_radius < self.initial_trust_radius {
            return Err(SolveError::InvalidSetting {
                name: "max_trust_radius",
                value: self.max_trust_radius,
                reason: "must not be below initial_trust_radius",
            });
        }
        if !(self.armijo > 0.0 && self.armijo < 1.0) {
            return Err(SolveError::InvalidSetting {
                name: "armijo",
                value: self.armijo,
                reason: "must lie in (0, 1)",
            });
        }
        if self.singular_tol >= 1.0 {
            return Err(SolveError::InvalidSetting {
                name: "singular_tol",
                value: self.singular_tol,
                reason: "must be below 1",
            });
        }
        if let Some(pt) = &self.pseudo_transient {
            positive("pseudo_transient.initial_step", pt.initial_step)?;
            positive("pseudo_transient.handover_step", pt.handover_step)?;
            if !(pt.min_growth.is_finite() && pt.min_growth >= 1.0) {
                return Err(SolveError::InvalidSetting {
                    name: "pseudo_transient.min_growth",
                    value: pt.min_growth,
                    reason: "must be at least 1 and finite",
                });
            }
        }
        scales_into("residual_scale", &self.residual_scale, n, sr)?;
        scales_into("unknown_scale", &self.unknown_scale, n, sx)
    }
}

/// Outcome of [`solve`].
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum NewtonStatus {
    /// `‖D_r⁻¹ r‖_∞ ≤ residual_tol` at finite unknowns.
    Converged,
    /// The iteration limit was reached first.
    MaxIterations,
    /// No decrease was possible and the Jacobian is numerically singular (for instance an
    /// inconsistent system, or a stationary point of `‖r‖` that is not a root).
    Singular,
    /// No decrease was possible although the Jacobian is regular: a local minimum of `‖r‖`
    /// that is not a root, or a tolerance below the attainable accuracy.
    Stagnated,
    /// The scaled unknowns grew beyond `divergence_limit`.
    Diverged,
    /// The residual or Jacobian could not be evaluated at the current iterate (or at every trial
    /// point of the last attempt).
    EvalFailed {
        /// The evaluation error.
        #[serde(serialize_with = "crate::serialize_display")]
        error: EvalError,
    },
}

impl std::fmt::Display for NewtonStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NewtonStatus::Converged => write!(f, "converged"),
            NewtonStatus::MaxIterations => write!(f, "iteration limit reached"),
            NewtonStatus::Singular => write!(f, "singular Jacobian, no decrease possible"),
            NewtonStatus::Stagnated => write!(
                f,
                "stagnated at a minimum of the residual that is not a root"
            ),
            NewtonStatus::Diverged => write!(f, "diverged"),
            NewtonStatus::EvalFailed { error } => write!(f, "evaluation failed ({error})"),
        }
    }
}

impl NewtonStatus {
    /// `true` for [`NewtonStatus::Converged`].
    pub fn is_converged(&self) -> bool {
        matches!(self, NewtonStatus::Converged)
    }
}

/// Work done by a solve.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Statistics {
    /// Iterations (each factorises the Jacobian of its iterate once).
    pub iterations: usize,
    /// Calls of [`Problem::residual`].
    pub residual_evals: usize,
    /// Jacobians the iterations used (one each): calls of [`Problem::jacobian`] at iterates,
    /// or at the trial points that became them (see [`solve`]).
    pub jacobian_evals: usize,
    /// Further calls of [`Problem::jacobian`]: at trial points that were rejected, or at the
    /// point where the solve ended (see [`solve`]). Each returned the residual the step needed,
    /// so the work beyond a residual evaluation was not used.
    #[serde(default)]
    pub unused_jacobians: usize,
    /// LU factorisations of the Jacobian.
    pub factorisations: usize,
    /// Of these, the factorisations by the sparse LU whose factors gave the step (see
    /// [`solve`], "Linear algebra").
    #[serde(default)]
    pub sparse_factorisations: usize,
    /// Rejected trust-region trial steps.
    pub rejected_steps: usize,
    /// Fallback line searches started.
    pub line_searches: usize,
    /// Of the iterations, the pseudo-transient steps ([`NewtonSettings::pseudo_transient`]).
    #[serde(default)]
    pub pseudo_transient_steps: usize,
}

impl Statistics {
    /// Add another solve's counts to these.
    pub fn accumulate(&mut self, other: &Statistics) {
        self.iterations += other.iterations;
        self.residual_evals += other.residual_evals;
        self.jacobian_evals += other.jacobian_evals;
        self.unused_jacobians += other.unused_jacobians;
        self.factorisations += other.factorisations;
        self.sparse_factorisations += other.sparse_factorisations;
        self.rejected_steps += other.rejected_steps;
        self.line_searches += other.line_searches;
        self.pseudo_transient_steps += other.pseudo_transient_steps;
    }
}

/// Result of [`solve`].
#[derive(Debug, Clone, PartialEq)]
pub struct NewtonReport {
    /// Outcome.
    pub status: NewtonStatus,
    /// Best iterate (the last accepted one), unscaled.
    pub x: DVector<f64>,
    /// Raw residual `r(x)` at [`NewtonReport::x`] (NaN entries if it could not be evaluated).
    pub residual: DVector<f64>,
    /// `‖D_r⁻¹ r(x)‖_∞` (infinite if not evaluated).
    pub residual_norm_scaled: f64,
    /// `‖r(x)‖_∞` in the equations' own units (infinite if not evaluated).
    pub residual_norm: f64,
    /// Work counters.
    pub statistics: Statistics,
}

/// Index of the first non-finite entry.
fn first_non_finite<'a>(v: impl IntoIterator<Item = &'a f64>) -> Option<usize> {
    v.into_iter().position(|x| !x.is_finite())
}

/// The dogleg step on `‖p‖ ≤ delta` (see the module docs) in the norm `norm`, written to
/// `out` (`d` is scratch). Returns `true` when the step is the full Newton step.
fn dogleg(
    newton: Option<&DVector<f64>>,
    cauchy: Option<&DVector<f64>>,
    g: &DVector<f64>,
    delta: f64,
    norm: TrustNorm,
    out: &mut DVector<f64>,
    d: &mut DVector<f64>,
) -> bool {
    if let Some(pn) = newton {
        if norm.norm(pn) <= delta {
            out.copy_from(pn);
            return true;
        }
    }
    let pc = match cauchy {
        Some(pc) if norm.norm(pc) < delta => pc,
        _ => {
            // The boundary point along steepest descent.
            let s = -delta / norm.norm(g);
            out.zip_apply(g, |o, gi| *o = gi * s);
            return false;
        }
    };
    let Some(pn) = newton else {
        out.copy_from(pc);
        return false;
    };
    d.copy_from(pn);
    *d -= pc;
    let tau = if norm == TrustNorm::Max {
        // The first τ ∈ [0, 1] at which a component of pc + τ d reaches ±Δ (|pc_i| < Δ).
        pc.iter()
            .zip(d.iter())
            .filter(|(_, &di)| di != 0.0)
            .map(|(&c, &di)| (delta.copysign(di) - c) / di)
            .fold(1.0f64, f64::min)
    } else {
        // Solve ‖pc + τ d‖ = Δ for τ ∈ [0, 1]; c < 0 so the root is real and positive. The
        // form τ = −2c / (b + √(b² − 4ac)) avoids cancellation for b > 0.
        let a = d.norm_squared();
        let b = 2.0 * pc.dot(d);
        let c = pc.norm_squared() - delta * delta;
        let disc = (b * b - 4.0 * a * c).max(0.0).sqrt();
        if b > 0.0 {
            -2.0 * c / (b + disc)
        } else {
            (disc - b) / (2.0 * a)
        }
    };
    let tau = tau.clamp(0.0, 1.0);
    out.zip_zip_apply(pc, d, |o, c, di| *o = c + di * tau);
    false
}

/// One point of the iteration: scaled unknowns `z`, raw residual `r`, scaled residual
/// `F = D_r⁻¹ r` and merit `φ = ½‖F‖²`.
#[derive(Debug, Clone)]
struct Point {
    z: DVector<f64>,
    r: DVector<f64>,
    f: DVector<f64>,
    phi: f64,
}

impl Point {
    fn new(n: usize) -> Self {
        Self {
            z: DVector::zeros(n),
            r: DVector::zeros(n),
            f: DVector::zeros(n),
            phi: f64::INFINITY,
        }
    }
}

/// The storage of [`solve_with`]: every vector and matrix of the iteration (the iterate and
/// the trial point, the raw and the scaled Jacobian, the dense LU, the dogleg's Newton step,
/// gradient, Cauchy point and trial step, the line search's direction), and the sparse LU's
/// analysis of the last pattern solved ([`solve`], "Linear algebra").
///
/// A workspace is sized for one number of unknowns at a time: a solve of another size resizes
/// it (allocating once), a solve of the same size allocates nothing but its report's two
/// vectors. Nothing but storage is carried from one solve to the next, so a solve with a
/// reused workspace gives bit for bit the result of one with a fresh workspace. [`solve`] and
/// [`super::steady()`] use a workspace kept per thread; hold one yourself for
/// [`solve_with`] when many solves run on a thread that also runs other work.
#[derive(Debug, Clone, Default)]
pub struct NewtonWorkspace {
    n: usize,
    /// The residual and unknown scales `s_r`, `s_x` of the current solve.
    sr: DVector<f64>,
    sx: DVector<f64>,
    /// The unscaled point `x = D_x z` handed to the problem.
    x: DVector<f64>,
    /// The iterate and the trial point.
    points: Option<Box<(Point, Point)>>,
    /// The raw Jacobian (row-major), as the problem writes it.
    jac: Vec<f64>,
    /// `s_x[j] / s_r[i]` (row-major) for the scales in `ratio_sr`, `ratio_sx`; `unit_ratio`
    /// when every entry is 1.
    ratio: Vec<f64>,
    ratio_sr: DVector<f64>,
    ratio_sx: DVector<f64>,
    unit_ratio: bool,
    /// The scaled Jacobian `J̃` (column-major, for the products).
    jt: DMatrix<f64>,
    lu: Option<crate::integrate::linalg::DenseLu>,
    work: Vec<f64>,
    /// The trust region's scaling `d`, the dogleg's pieces and scratch vectors.
    vectors: Vec<DVector<f64>>,
    sparse: Option<SparseStep>,
}

/// The number of vectors of `n` entries in [`NewtonWorkspace::vectors`].
const WORK_VECTORS: usize = 13;

/// The largest problem whose dense storage (four `n × n` matrices: 2 MB at 256 unknowns) the
/// thread's workspace of [`solve`] keeps between solves; a larger one's is allocated per solve,
/// as its factorisation's `O(n³)` work dwarfs the allocation.
pub const SHARED_MAX_DIM: usize = 256;

impl NewtonWorkspace {
    /// An empty workspace; the first solve sizes it.
    pub fn new() -> Self {
        Self::default()
    }

    /// A workspace sized for `n` unknowns.
    pub fn with_dim(n: usize) -> Self {
        let mut ws = Self::new();
        ws.resize(n);
        ws
    }

    /// The number of unknowns the workspace is sized for.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// Size every buffer for `n` unknowns (nothing happens if it already is).
    fn resize(&mut self, n: usize) {
        if self.n == n && self.points.is_some() {
            return;
        }
        self.n = n;
        self.x = DVector::zeros(n);
        self.points = Some(Box::new((Point::new(n), Point::new(n))));
        self.jac = vec![0.0; n * n];
        self.ratio = vec![0.0; n * n];
        self.ratio_sr = DVector::zeros(0);
        self.ratio_sx = DVector::zeros(0);
        self.unit_ratio = false;
        self.jt = DMatrix::zeros(n, n);
        self.lu = Some(crate::integrate::linalg::DenseLu::new(n));
        self.work = vec![0.0; n];
        self.vectors = vec![DVector::zeros(n); WORK_VECTORS];
    }

    /// Drop the dense storage (the `n × n` matrices and the vectors), keeping the sparse
    /// analysis; the next solve sizes the workspace again.
    fn release_dense(&mut self) {
        let sparse = self.sparse.take();
        *self = Self {
            sparse,
            ..Self::default()
        };
    }

    /// Make `ratio` that of the current scales.
    fn update_ratio(&mut self) {
        if self.ratio_sr == self.sr && self.ratio_sx == self.sx {
            return;
        }
        let n = self.n;
        for i in 0..n {
            for j in 0..n {
                self.ratio[i * n + j] = self.sx[j] / self.sr[i];
            }
        }
        self.unit_ratio = self.ratio.iter().all(|&r| r == 1.0);
        self.ratio_sr.clone_from(&self.sr);
        self.ratio_sx.clone_from(&self.sx);
    }
}

thread_local! {
    /// The workspace of [`solve`] on this thread: a sweep's, a continuation's or a study's
    /// solves on one model reuse its storage and its sparse analysis.
    static WORKSPACE: std::cell::RefCell<NewtonWorkspace> =
        std::cell::RefCell::new(NewtonWorkspace::new());
}

struct State<'a, P: Problem + ?Sized> {
    problem: &'a mut P,
    sr: &'a DVector<f64>,
    sx: &'a DVector<f64>,
    stats: Statistics,
    /// The unscaled point `x = D_x z` handed to the problem.
    x: &'a mut DVector<f64>,
}

impl<P: Problem + ?Sized> State<'_, P> {
    fn unscale(&mut self, z: &DVector<f64>) {
        self.x.copy_from(z);
        self.x.component_mul_assign(self.sx);
    }

    /// `F` and `φ` of `p` from its residual (a non-finite residual is `NotFinite`).
    fn scale_residual(&self, p: &mut Point) -> Result<(), EvalError> {
        if let Some(index) = first_non_finite(p.r.iter()) {
            return Err(EvalError::NotFinite {
                what: "residual",
                index,
            });
        }
        p.f.copy_from(&p.r);
        p.f.component_div_assign(self.sr);
        p.phi = 0.5 * p.f.norm_squared();
        Ok(())
    }

    /// The residual at `p.z`, into `p`.
    fn residual(&mut self, p: &mut Point) -> Result<(), EvalError> {
        self.unscale(&p.z);
        self.stats.residual_evals += 1;
        self.problem
            .residual(self.x.as_slice(), p.r.as_mut_slice())?;
        self.scale_residual(p)
    }

    /// The Jacobian of the iterate `z` into `jac`: `known` if the trial that became the
    /// iterate brought it (whether it was finite), else evaluated (`r` is scratch). `Err`:
    /// the iteration cannot go on.
    fn iterate_jacobian(
        &mut self,
        known: Option<Result<(), EvalError>>,
        z: &DVector<f64>,
        r: &mut DVector<f64>,
        jac: &mut [f64],
    ) -> Result<(), EvalError> {
        match known {
            Some(finite) => finite,
            None => self.jacobian(z, r, jac).and_then(|finite| finite),
        }
    }

    /// The residual (into `r`) and the raw row-major Jacobian (into `jac`) at `z`. The outer
    /// error: the evaluation failed (nothing is usable); the inner one: the Jacobian has a
    /// non-finite entry (the residual is usable).
    fn jacobian(
        &mut self,
        z: &DVector<f64>,
        r: &mut DVector<f64>,
        jac: &mut [f64],
    ) -> Result<Result<(), EvalError>, EvalError> {
        self.unscale(z);
        self.stats.jacobian_evals += 1;
        self.problem
            .jacobian(self.x.as_slice(), r.as_mut_slice(), jac)?;
        Ok(match first_non_finite(jac.iter()) {
            Some(index) => Err(EvalError::NotFinite {
                what: "jacobian",
                index,
            }),
            None => Ok(()),
        })
    }
}

/// `a = J̃`, row-major: the raw row-major `jac` times `ratio` entry by entry (`s_x[j] / s_r[i]`),
/// or `jac` itself when every ratio is 1.
fn scale_jacobian(a: &mut [f64], jac: &[f64], ratio: &[f64], unit_ratio: bool) {
    if unit_ratio {
        a.copy_from_slice(jac);
    } else {
        for ((a, &j), &r) in a.iter_mut().zip(jac).zip(ratio) {
            *a = j * r;
        }
    }
}

/// The scaled Jacobian `J̃` of an iteration, dense or sparse.
enum Scaled<'a> {
    Dense(&'a DMatrix<f64>),
    Sparse(&'a CscMatrix),
}

impl Scaled<'_> {
    /// `y = J̃ x`.
    fn mul(&self, x: &DVector<f64>, y: &mut DVector<f64>) {
        match self {
            Scaled::Dense(m) => y.gemv(1.0, m, x, 0.0),
            Scaled::Sparse(a) => a.mul_vec(x.as_slice(), y.as_mut_slice()),
        }
    }

    /// `y = J̃ᵀ x`.
    fn tr_mul(&self, x: &DVector<f64>, y: &mut DVector<f64>) {
        match self {
            Scaled::Dense(m) => y.gemv_tr(1.0, m, x, 0.0),
            Scaled::Sparse(a) => a.tr_mul_vec(x.as_slice(), y.as_mut_slice()),
        }
    }

    fn column_norm(&self, j: usize) -> f64 {
        match self {
            Scaled::Dense(m) => m.column(j).norm(),
            Scaled::Sparse(a) => a.column_norm(j),
        }
    }

    fn norm(&self) -> f64 {
        match self {
            Scaled::Dense(m) => m.norm(),
            Scaled::Sparse(a) => a.norm(),
        }
    }
}

/// The sparse Newton step's matrix and factors (see [`solve`], "Linear algebra").
#[derive(Debug, Clone)]
struct SparseStep {
    /// The problem's pattern, as it gave it.
    pattern: Vec<(usize, usize)>,
    /// `J̃` on the pattern.
    a: CscMatrix,
    /// The scales `entry_scale` was made for.
    sr: DVector<f64>,
    sx: DVector<f64>,
    /// `s_x[j] / s_r[i]` of every entry of `a`.
    entry_scale: Vec<f64>,
    lu: SparseLu,
}

impl SparseStep {
    /// Make `slot` the sparse step for `problem` if `choice` asks for it (see
    /// [`LinearSolver`]), reusing the step already there when its pattern is the problem's;
    /// returns whether this solve uses it. A step that is not used stays in the slot for a
    /// later solve.
    fn prepare<P: Problem + ?Sized>(
        slot: &mut Option<SparseStep>,
        problem: &P,
        sr: &DVector<f64>,
        sx: &DVector<f64>,
        choice: LinearSolver,
        with_diagonal: bool,
    ) -> bool {
        let n = problem.dim();
        if choice == LinearSolver::Dense || (choice == LinearSolver::Auto && n < SPARSE_MIN_DIM) {
            return false;
        }
        let Some(mut pattern) = problem.jacobian_pattern() else {
            return false;
        };
        if with_diagonal {
            // The pseudo-transient shift `−I/δ` needs the diagonal in the pattern.
            pattern.extend((0..n).map(|i| (i, i)));
        }
        let too_dense = |a: &CscMatrix| a.nnz() as f64 > SPARSE_MAX_DENSITY * (n * n) as f64;
        let cached = slot
            .as_ref()
            .is_some_and(|s| s.pattern == pattern && s.a.n() == n);
        if !cached {
            let Some(a) = CscMatrix::from_pattern(n, &pattern) else {
                return false;
            };
            if choice == LinearSolver::Auto && too_dense(&a) {
                return false;
            }
            let lu = SparseLu::new(&a);
            *slot = Some(Self {
                pattern,
                a,
                sr: DVector::zeros(0),
                sx: DVector::zeros(0),
                entry_scale: Vec::new(),
                lu,
            });
        }
        let Some(step) = slot.as_mut() else {
            return false;
        };
        if choice == LinearSolver::Auto && too_dense(&step.a) {
            return false;
        }
        if step.sr != *sr || step.sx != *sx {
            step.entry_scale.clear();
            for j in 0..n {
                for &i in &step.a.row_idx()[step.a.col_ptr()[j]..step.a.col_ptr()[j + 1]] {
                    step.entry_scale.push(sx[j] / sr[i]);
                }
            }
            step.sr.clone_from(sr);
            step.sx.clone_from(sx);
        }
        true
    }
}

/// A full Newton step is expected to converge (so its trial point is evaluated without the
/// Jacobian) when the predicted `‖F(z + p)‖_∞ ≈ c ‖p‖₂²` is below this fraction of
/// `residual_tol`.
pub const PREDICTED_CONVERGENCE: f64 = 0.1;

/// Solve `r(x) = 0` from `x0` with Powell's hybrid dogleg method (see the module docs).
///
/// Returns `Err` only for invalid input (dimensions, settings, non-finite `x0`); the outcome of
/// the iteration itself is [`NewtonReport::status`].
///
/// # Evaluations
///
/// A full Newton step's trial point is usually accepted and becomes the next iterate, whose
/// Jacobian the next iteration needs; so, unless the step is expected to converge, the trial
/// point is evaluated with its Jacobian ([`Problem::jacobian`], which returns the residual too)
/// and that Jacobian is used if the step is accepted, instead of a residual at the trial and a
/// residual with the Jacobian at the new iterate. A step is expected to converge when the
/// quadratic convergence of Newton's method, `‖F(z + p)‖_∞ ≈ c ‖p‖₂²` with `c` measured on the
/// previous full Newton step (`c = 1` before there is one, the scaled variables being of order
/// one), predicts a residual below [`PREDICTED_CONVERGENCE`] × `residual_tol`; its trial point
/// is evaluated without the Jacobian. Truncated (dogleg) steps, which are rejected more often,
/// are always evaluated without. Either way the iterates are those of the plain method (the
/// problem's residual being the same with or without the Jacobian); only the counts of
/// residual and Jacobian evaluations differ.
///
/// # Linear algebra
///
/// The scaled Jacobian is factorised densely in place with partial pivoting (no allocation in
/// the iteration), or, when [`NewtonSettings::linear_solver`] allows it and the problem knows
/// its pattern ([`Problem::jacobian_pattern`]; a model's steady problem does), by the sparse LU
/// of [`super::sparse`]: the pattern's minimum-degree order found once (and kept, with the
/// factors' storage, in the [`NewtonWorkspace`] for its next solve of the same pattern), a numeric
/// factorisation with threshold partial pivoting per iteration; `J̃ᵀF`, `J̃g`, `J̃p` and the
/// norms of `J̃` are then sparse products too. An iteration whose Jacobian has a nonzero
/// outside the pattern, or whose sparse factors look singular (pivot ratio at or below
/// `singular_tol`), is factorised densely instead, so the singularity test is the dense LU's.
/// [`Statistics::sparse_factorisations`] counts the iterations the sparse factors served.
///
/// # Pseudo-transient continuation
///
/// With [`NewtonSettings::pseudo_transient`] the first iterations are pseudo-transient steps
/// (see the [module docs](self) and [`PseudoTransient`]), each one iteration with one
/// factorisation, its trial point evaluated with its Jacobian (the next step's);
/// [`Statistics::pseudo_transient_steps`] counts them. A step whose trial was rejected
/// evaluates its iterate's Jacobian again (a [`Statistics::unused_jacobians`] more). The
/// convergence, divergence and iteration-limit tests are the dogleg's, and a solve that ends
/// during the pseudo-transient steps returns their last iterate (not necessarily the one of
/// least merit). The sparse LU's pattern then includes the diagonal.
///
/// # Storage
///
/// The solve runs in this thread's [`NewtonWorkspace`]: after the first solve of a size on a
/// thread, a solve allocates only its report (and, with the sparse LU, the problem's pattern
/// to compare); beyond [`SHARED_MAX_DIM`] unknowns the dense storage is allocated per solve
/// (the sparse analysis is kept). A solve started from inside another one on the same thread (a problem whose
/// evaluation solves another problem) gets a workspace of its own. [`solve_with`] takes the
/// workspace from the caller; the result is the same bit for bit.
pub fn solve<P: Problem + ?Sized>(
    problem: &mut P,
    x0: &[f64],
    settings: &NewtonSettings,
) -> Result<NewtonReport, SolveError> {
    let mut problem = Some(problem);
    let shared = WORKSPACE.try_with(|ws| match ws.try_borrow_mut() {
        Ok(mut ws) => problem.take().map(|p| solve_with(p, x0, settings, &mut ws)),
        Err(_) => None,
    });
    // A large problem's dense storage is not kept for the thread (its sparse analysis is).
    let _ = WORKSPACE.try_with(|ws| {
        if let Ok(mut ws) = ws.try_borrow_mut() {
            if ws.n > SHARED_MAX_DIM {
                ws.release_dense();
            }
        }
    });
    match (shared, problem) {
        (Ok(Some(report)), _) => report,
        (_, Some(p)) => solve_with(p, x0, settings, &mut NewtonWorkspace::new()),
        // The problem was taken only by a solve that returned.
        (_, None) => unreachable!("the shared workspace's solve returned"),
    }
}

/// [`solve`] in the caller's workspace (see [`NewtonWorkspace`]).
pub fn solve_with<P: Problem + ?Sized>(
    problem: &mut P,
    x0: &[f64],
    settings: &NewtonSettings,
    ws: &mut NewtonWorkspace,
) -> Result<NewtonReport, SolveError> {
    let n = problem.dim();
    if n == 0 {
        return Err(SolveError::Empty);
    }
    if x0.len() != n {
        return Err(SolveError::Dimension {
            what: "x0",
            expected: n,
            found: x0.len(),
        });
    }
    if let Some(index) = first_non_finite(x0) {
        return Err(SolveError::NonFiniteStart {
            index,
            value: x0[index],
        });
    }
    ws.resize(n);
    settings.validate_into(n, &mut ws.sr, &mut ws.sx)?;
    ws.update_ratio();
    let use_sparse_lu = SparseStep::prepare(
        &mut ws.sparse,
        &*problem,
        &ws.sr,
        &ws.sx,
        settings.linear_solver,
        settings.pseudo_transient.is_some(),
    );
    let NewtonWorkspace {
        sr,
        sx,
        x,
        points,
        jac,
        ratio,
        unit_ratio,
        jt,
        lu,
        work,
        vectors,
        sparse,
        ..
    } = ws;
    let (Some(points), Some(lu)) = (points.as_mut(), lu.as_mut()) else {
        unreachable!("resize sized the workspace");
    };
    let (cur, trial) = &mut **points;
    let unit_ratio = *unit_ratio;
    let mut sparse = sparse.as_mut().filter(|_| use_sparse_lu);
    let [d, g, gw, pn, newton_w, jg, cauchy, w, p, lin, scratch, dir, zd] = &mut vectors[..] else {
        unreachable!("resize made {WORK_VECTORS} vectors");
    };
    let mut st = State {
        problem,
        sr,
        sx,
        stats: Statistics::default(),
        x,
    };

    cur.z.copy_from_slice(x0);
    cur.z.component_div_assign(st.sx);
    cur.phi = f64::INFINITY;
    trial.phi = f64::INFINITY;
    // `pending`: a Jacobian evaluated at the final point, which no iteration used.
    let report = |st: &State<'_, P>, status, p: &Point, evaluated: bool, pending: bool| {
        let mut statistics = st.stats;
        if pending {
            statistics.jacobian_evals -= 1;
            statistics.unused_jacobians += 1;
        }
        let x = p.z.component_mul(st.sx);
        let (residual, scaled, raw) = if evaluated {
            let scaled =
                p.r.iter()
                    .zip(st.sr.iter())
                    .fold(0.0f64, |m, (r, s)| m.max((r / s).abs()));
            (p.r.clone(), scaled, p.r.amax())
        } else {
            (
                DVector::from_element(n, f64::NAN),
                f64::INFINITY,
                f64::INFINITY,
            )
        };
        NewtonReport {
            status,
            x,
            residual,
            residual_norm_scaled: scaled,
            residual_norm: raw,
            statistics,
        }
    };

    // The raw Jacobian (`jac`), of the current iterate when `pending` says so.
    // The Jacobian evaluated at the trial point that became the current iterate (or at the
    // start), if any, and whether it was finite.
    let mut pending: Option<Result<(), EvalError>> = None;
    let start = if settings.jacobian_at_start {
        match st.jacobian(&cur.z, &mut cur.r, jac) {
            Ok(finite) => {
                pending = Some(finite);
                st.scale_residual(cur)
            }
            // Whether the residual alone can be had decides, as without the Jacobian.
            Err(_) => st.residual(cur),
        }
    } else {
        st.residual(cur)
    };
    if let Err(error) = start {
        return Ok(report(
            &st,
            NewtonStatus::EvalFailed { error },
            cur,
            false,
            pending.is_some(),
        ));
    }
    let mut delta = settings.initial_trust_radius;
    // The constant `c` of `‖F(z + p)‖_∞ ≈ c ‖p‖₂²` from the last full Newton step.
    let mut contraction: Option<f64> = None;
    // The trust region's scaling `d` (ones unless adaptive; set at the first Jacobian).
    d.fill(1.0);
    let mut first = true;
    // `‖D z‖` in the trust region's norm.
    let scaled_norm = |zd: &mut DVector<f64>, z: &DVector<f64>, d: &DVector<f64>| {
        zd.zip_zip_apply(z, d, |o, zi, di| *o = zi * di);
        settings.trust_norm.norm(zd)
    };

    let failed = |error| NewtonStatus::EvalFailed { error };
    // Pseudo-transient continuation until the dogleg takes over (see the function docs).
    if let Some(pt) = settings.pseudo_transient {
        let mut step = pt.initial_step;
        let mut last_norm = f64::NAN;
        // `jac` holds the Jacobian of `cur` (from the start or the trial that became it).
        let mut have = pending.take();
        'pseudo: while cur.f.amax() > settings.residual_tol
            && cur.z.norm() <= settings.divergence_limit
            && st.stats.iterations < settings.max_iterations
        {
            // Switched evolution relaxation, at least `min_growth` after a decrease.
            let norm = cur.f.norm();
            if last_norm.is_finite() {
                let r = last_norm / norm;
                step *= if r > 1.0 { r.max(pt.min_growth) } else { r };
            }
            last_norm = norm;
            if step.is_nan() || step >= pt.handover_step {
                break;
            }
            st.stats.iterations += 1;
            st.stats.pseudo_transient_steps += 1;
            let mut attempts = 0;
            loop {
                if let Err(error) = st.iterate_jacobian(have.take(), &cur.z, &mut trial.r, jac) {
                    return Ok(report(&st, failed(error), cur, true, false));
                }
                // (J̃ − I/δ) p = −F, sparse when the pattern (with its diagonal) holds J̃.
                st.stats.factorisations += 1;
                let shift = -1.0 / step;
                let mut regular = None;
                if let Some(sp) = sparse.as_deref_mut() {
                    if sp.a.fill_from_row_major(jac, &sp.entry_scale) && sp.a.add_to_diagonal(shift)
                    {
                        let r = sp.lu.factor(&sp.a);
                        if !(r.is_nan() || r <= settings.singular_tol) {
                            st.stats.sparse_factorisations += 1;
                            pn.copy_from(&cur.f);
                            pn.neg_mut();
                            sp.lu.solve(pn.as_mut_slice(), work);
                            regular = Some(true);
                        }
                    }
                }
                if regular.is_none() {
                    let a = lu.matrix_mut();
                    scale_jacobian(a, jac, ratio, unit_ratio);
                    for i in 0..n {
                        a[i * n + i] += shift;
                    }
                    let r = lu.factor();
                    regular = Some(!(r.is_nan() || r <= settings.singular_tol));
                    if regular == Some(true) {
                        pn.copy_from(&cur.f);
                        pn.neg_mut();
                        lu.solve(pn.as_mut_slice(), work);
                    }
                }
                if regular == Some(true) && first_non_finite(pn.iter()).is_none() {
                    // The trial, with its Jacobian (the next step's if it is accepted): a
                    // trial that cannot be evaluated, or whose residual or Jacobian is not
                    // finite, is rejected.
                    trial.z.copy_from(&cur.z);
                    trial.z += &*pn;
                    let accepted = matches!(st.jacobian(&trial.z, &mut trial.r, jac), Ok(Ok(())))
                        && st.scale_residual(trial).is_ok();
                    if accepted {
                        std::mem::swap(cur, trial);
                        have = Some(Ok(()));
                        continue 'pseudo;
                    }
                    // `jac` is now the rejected trial's.
                    st.stats.jacobian_evals -= 1;
                    st.stats.unused_jacobians += 1;
                    st.stats.rejected_steps += 1;
                } else {
                    // Singular: `jac` is still the iterate's.
                    have = Some(Ok(()));
                }
                attempts += 1;
                if attempts > settings.max_contractions {
                    break 'pseudo;
                }
                step *= 0.25;
            }
        }
        pending = have;
    }

    loop {
        if cur.f.amax() <= settings.residual_tol {
            return Ok(report(
                &st,
                NewtonStatus::Converged,
                cur,
                true,
                pending.is_some(),
            ));
        }
        if cur.z.norm() > settings.divergence_limit {
            return Ok(report(
                &st,
                NewtonStatus::Diverged,
                cur,
                true,
                pending.is_some(),
            ));
        }
        if st.stats.iterations >= settings.max_iterations {
            return Ok(report(
                &st,
                NewtonStatus::MaxIterations,
                cur,
                true,
                pending.is_some(),
            ));
        }
        st.stats.iterations += 1;

        // Exact Jacobian at the current iterate (unless the trial that became it brought it),
        // scaled: J̃_ij = J_ij s_x[j] / s_r[i]. The residual it returns is the one already
        // known; `trial.r` takes it as scratch.
        if let Err(error) = st.iterate_jacobian(pending.take(), &cur.z, &mut trial.r, jac) {
            return Ok(report(&st, failed(error), cur, true, false));
        }
        // The scaled Jacobian J̃ and its factors: sparse when the problem's pattern holds this
        // Jacobian and the sparse LU finds it regular, dense otherwise (see the function docs).
        st.stats.factorisations += 1;
        let mut lu_ratio = f64::NAN;
        let mut use_sparse = false;
        if let Some(sp) = sparse.as_deref_mut() {
            if sp.a.fill_from_row_major(jac, &sp.entry_scale) {
                lu_ratio = sp.lu.factor(&sp.a);
                use_sparse = !(lu_ratio.is_nan() || lu_ratio <= settings.singular_tol);
            }
        }
        if use_sparse {
            st.stats.sparse_factorisations += 1;
        } else {
            // J̃ into the LU's row-major storage and, transposed, into the column-major `jt`
            // of the products.
            let a = lu.matrix_mut();
            scale_jacobian(a, jac, ratio, unit_ratio);
            for (j, col) in jt.as_mut_slice().chunks_exact_mut(n).enumerate() {
                for (i, t) in col.iter_mut().enumerate() {
                    *t = a[i * n + j];
                }
            }
            lu_ratio = lu.factor();
        }
        let jm = match (sparse.as_deref(), use_sparse) {
            (Some(sp), true) => Scaled::Sparse(&sp.a),
            _ => Scaled::Dense(jt),
        };

        if settings.adaptive_scaling {
            for j in 0..n {
                let c = jm.column_norm(j);
                let c = if c > 0.0 && c.is_finite() { c } else { 1.0 };
                d[j] = if first { c } else { d[j].max(c) };
            }
            if first {
                let dz = scaled_norm(zd, &cur.z, d);
                if dz > 0.0 {
                    delta = (settings.initial_trust_radius * dz).min(settings.max_trust_radius);
                }
            }
        }
        first = false;

        jm.tr_mul(&cur.f, g);
        let mut singular = lu_ratio.is_nan() || lu_ratio <= settings.singular_tol;
        if !singular {
            pn.copy_from(&cur.f);
            pn.neg_mut();
            match (sparse.as_deref(), use_sparse) {
                (Some(sp), true) => {
                    sp.lu.solve(pn.as_mut_slice(), work);
                }
                _ => lu.solve(pn.as_mut_slice(), work),
            }
            singular = first_non_finite(pn.iter()).is_some();
        }
        let has_newton = !singular;
        // The dogleg in the scaled step w = D p: Newton step D p_N, gradient D⁻¹ g, Cauchy
        // point along −D⁻¹ g of the model ½‖F + J̃ D⁻¹ w‖².
        gw.copy_from(g);
        gw.component_div_assign(d);
        if has_newton {
            newton_w.copy_from(pn);
            newton_w.component_mul_assign(d);
        }
        // The Cauchy point, `Some(exists)` once computed: only when the dogleg needs it (the
        // Newton step is missing or outside the region), as it is the same at every radius.
        let mut has_cauchy: Option<bool> = None;
        if g.norm() <= settings.gradient_tol * jm.norm() * cur.f.norm() {
            let status = if singular {
                NewtonStatus::Singular
            } else {
                NewtonStatus::Stagnated
            };
            return Ok(report(&st, status, cur, true, false));
        }

        // Trust-region steps with this Jacobian.
        let mut accepted = false;
        let mut last_error: Option<EvalError> = None;
        for _ in 0..=settings.max_contractions {
            let inside = has_newton && settings.trust_norm.norm(newton_w) <= delta;
            if !inside && has_cauchy.is_none() {
                scratch.copy_from(gw);
                scratch.component_div_assign(d);
                jm.mul(scratch, jg);
                let exists = jg.norm_squared() > 0.0;
                if exists {
                    let s = -gw.norm_squared() / jg.norm_squared();
                    cauchy.zip_apply(gw, |c, gi| *c = gi * s);
                }
                has_cauchy = Some(exists);
            }
            let full = dogleg(
                has_newton.then_some(&*newton_w),
                (has_cauchy == Some(true)).then_some(&*cauchy),
                gw,
                delta,
                settings.trust_norm,
                w,
                scratch,
            );
            let pnorm = settings.trust_norm.norm(w);
            p.copy_from(w);
            p.component_div_assign(d);
            let znorm = scaled_norm(zd, &cur.z, d);
            if pnorm.is_nan() || pnorm <= settings.step_tol * (znorm + settings.step_tol) {
                break;
            }
            jm.mul(p, lin);
            *lin += &cur.f;
            let predicted = cur.phi - 0.5 * lin.norm_squared();
            trial.z.copy_from(&cur.z);
            trial.z += &*p;
            // Evaluate the trial point with its Jacobian when it will likely be the next
            // iterate and not the last (see the function docs).
            let p2 = p.norm_squared();
            let expected_residual = contraction.unwrap_or(1.0) * p2;
            let with_jacobian = full
                && st.stats.iterations < settings.max_iterations
                && expected_residual > PREDICTED_CONVERGENCE * settings.residual_tol;
            let mut trial_jacobian = None;
            let evaluated = if with_jacobian {
                match st.jacobian(&trial.z, &mut trial.r, jac) {
                    Ok(finite) => {
                        trial_jacobian = Some(finite);
                        st.scale_residual(trial)
                    }
                    // Whether the residual alone can be had decides, as without the Jacobian.
                    Err(_) => st.residual(trial),
                }
            } else {
                st.residual(trial)
            };
            let rho = match evaluated {
                Ok(()) if predicted > 0.0 => {
                    last_error = None;
                    (cur.phi - trial.phi) / predicted
                }
                Ok(()) => {
                    last_error = None;
                    f64::NEG_INFINITY
                }
                Err(e) => {
                    last_error = Some(e);
                    f64::NEG_INFINITY
                }
            };
            if rho > ACCEPT_RATIO {
                if full && p2 > 0.0 {
                    contraction = Some(trial.f.amax() / p2);
                }
                std::mem::swap(cur, trial);
                pending = trial_jacobian;
            } else if trial_jacobian.is_some() {
                st.stats.jacobian_evals -= 1;
                st.stats.unused_jacobians += 1;
            }
            if rho < 0.25 {
                delta = 0.25 * pnorm;
            } else if rho > 0.75 && pnorm >= 0.99 * delta {
                delta = (2.0 * delta).min(settings.max_trust_radius);
            }
            if rho > ACCEPT_RATIO {
                accepted = true;
                break;
            }
            st.stats.rejected_steps += 1;
        }
        if accepted {
            continue;
        }

        // Fallback: backtracking Armijo line search along the Newton (or steepest-descent)
        // direction.
        if settings.max_backtracks > 0 {
            st.stats.line_searches += 1;
            if has_newton {
                dir.copy_from(pn);
            } else {
                dir.copy_from(g);
                dir.neg_mut();
            }
            let slope = g.dot(dir);
            let mut alpha = 1.0;
            if slope < 0.0 {
                for _ in 0..settings.max_backtracks {
                    trial.z.copy_from(&cur.z);
                    trial.z.axpy(alpha, dir, 1.0);
                    match st.residual(trial) {
                        Ok(()) => {
                            last_error = None;
                            if trial.phi <= cur.phi + settings.armijo * alpha * slope {
                                std::mem::swap(cur, trial);
                                // max/min rather than clamp: the bounds may cross for huge z.
                                let dir_norm = scaled_norm(zd, dir, d);
                                let z_norm = scaled_norm(zd, &cur.z, d);
                                delta = (alpha * dir_norm)
                                    .max(settings.step_tol * (z_norm + settings.step_tol))
                                    .min(settings.max_trust_radius);
                                accepted = true;
                                break;
                            }
                        }
                        Err(e) => last_error = Some(e),
                    }
                    alpha *= 0.5;
                }
            }
        }
        if accepted {
            continue;
        }
        let status = match last_error {
            Some(error) => NewtonStatus::EvalFailed { error },
            None if singular => NewtonStatus::Singular,
            None => NewtonStatus::Stagnated,
        };
        return Ok(report(&st, status, cur, true, false));
    }
}
