//! The [`Model`] trait that generated code (and the run-time interpreter) implements.
//!
//! A model is a set of rigid bodies described in moving track frames, with equations of motion
//!
//! ```text
//!     M(q, u) q̈ = f(q, q̇, u)
//! ```
//!
//! where `q` are the generalised coordinates (DOFs), `u` the inputs (speed, track curvature and
//! superelevation at each body, user inputs) and `f` collects suspension, contact, gravity and
//! moving-frame inertia forces. Generated code never inverts `M`; it supplies `M`, `f`, the exact
//! Jacobians `∂f/∂q` and `∂f/∂q̇`, and the steady-state residual.
//!
//! All matrices are dense, row-major, `n × n` with `n = info().n_dof()`.

use crate::external::{BlockError, ExternalBlock};
use serde::{Deserialize, Serialize};

/// What kind of coordinate a DOF is. Determines its units and the steady-state unknown.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DofKind {
    /// Longitudinal displacement `x`, m.
    Longitudinal,
    /// Lateral displacement `y`, m (positive left).
    Lateral,
    /// Vertical displacement `z`, m (positive up).
    Vertical,
    /// Roll `φ` about `x`, rad.
    Roll,
    /// Pitch `θ` about `y`, rad.
    Pitch,
    /// Yaw `ψ` about `z`, rad.
    Yaw,
    /// Spin perturbation about the body's `y` axis (a cyclic coordinate): its *rate*, rad/s, is
    /// the steady-state unknown, since the angle itself grows without bound.
    Spin,
}

impl DofKind {
    /// `true` for the cyclic spin coordinate, whose rate (not its value) is solved for in steady
    /// state.
    pub fn is_cyclic(self) -> bool {
        matches!(self, DofKind::Spin)
    }
    /// SI unit of the coordinate.
    pub fn unit(self) -> &'static str {
        match self {
            DofKind::Longitudinal | DofKind::Lateral | DofKind::Vertical => "m",
            DofKind::Roll | DofKind::Pitch | DofKind::Yaw | DofKind::Spin => "rad",
        }
    }
}

/// One degree of freedom.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DofInfo {
    /// Full name, `body.kind`, e.g. `ws[lead].yaw`.
    pub name: String,
    /// Index of the owning body in [`ModelInfo::bodies`].
    pub body: usize,
    /// Coordinate kind.
    pub kind: DofKind,
}

/// One body of the model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BodyInfo {
    /// Body name, e.g. `ws[lead]`.
    pub name: String,
    /// Longitudinal position of the body's reference point in the vehicle, m (positive forward),
    /// as an expression already evaluated at the current parameters.
    pub x: f64,
    /// `true` when the body carries a wheel/rail contact.
    pub wheelset: bool,
}

/// The meaning of one entry of the input vector `u`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum InputSlot {
    /// Vehicle speed `V`, m/s.
    Speed,
    /// Vehicle acceleration `dV/dt`, m/s².
    Acceleration,
    /// Track curvature `κ` at a body's longitudinal position, 1/m.
    Curvature {
        /// Body index.
        body: usize,
    },
    /// Time rate of the curvature at a body, `dκ/dt = V dκ/ds`, 1/(m·s).
    CurvatureRate {
        /// Body index.
        body: usize,
    },
    /// Superelevation angle `φ_se` at a body, rad.
    Cant {
        /// Body index.
        body: usize,
    },
    /// Time rate of the superelevation at a body, rad/s.
    CantRate {
        /// Body index.
        body: usize,
    },
    /// A user-declared input (`input NAME: UNIT;` in the DSL), SI.
    User {
        /// Input name.
        name: String,
        /// SI dimension exponents `[M, L, T]`.
        dim: [i8; 3],
    },
}

/// One model parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParamInfo {
    /// Parameter name as written in the DSL.
    pub name: String,
    /// SI dimension exponents `[M, L, T]` (angles are dimensionless).
    pub dim: [i8; 3],
    /// Default value in SI, if the DSL gives one.
    pub default: Option<f64>,
    /// Documentation string from the DSL.
    pub doc: String,
    /// Physical bounds declared in the DSL (`param a = 3.5 ft in (0 m, 10 m);`), in SI; every
    /// value a deck, `--set` or a sweep gives the parameter must lie inside them.
    #[serde(default, skip_serializing_if = "ParamBounds::is_unbounded")]
    pub bounds: ParamBounds,
}

/// One end of a parameter's physical bounds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParamBound {
    /// The bound in SI.
    pub value: f64,
    /// `true` when the bound itself is allowed (`[`, `]`, `<=`), `false` for an open end.
    pub inclusive: bool,
    /// The bound as written in the DSL, with its unit (`10 m`, `1e6 kg`).
    pub text: String,
}

/// The physical bounds of a parameter: an interval, each end optional (unbounded).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ParamBounds {
    /// Lower end, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lower: Option<ParamBound>,
    /// Upper end, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub upper: Option<ParamBound>,
}

/// Which end of [`ParamBounds`] a value violates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BoundSide {
    /// Below (or at an open) lower end.
    Lower,
    /// Above (or at an open) upper end.
    Upper,
}

impl ParamBounds {
    /// No bound on either side.
    pub const NONE: ParamBounds = ParamBounds {
        lower: None,
        upper: None,
    };

    /// `true` when neither end is bounded.
    pub fn is_unbounded(&self) -> bool {
        self.lower.is_none() && self.upper.is_none()
    }

    /// The end that `value` (SI) violates, if any. NaN violates every bounded interval.
    pub fn violated(&self, value: f64) -> Option<(BoundSide, &ParamBound)> {
        if let Some(b) = &self.lower {
            let ok = if b.inclusive {
                value >= b.value
            } else {
                value > b.value
            };
            if !ok {
                return Some((BoundSide::Lower, b));
            }
        }
        if let Some(b) = &self.upper {
            let ok = if b.inclusive {
                value <= b.value
            } else {
                value < b.value
            };
            if !ok {
                return Some((BoundSide::Upper, b));
            }
        }
        None
    }

    /// `true` when `value` lies inside.
    pub fn contains(&self, value: f64) -> bool {
        self.violated(value).is_none()
    }
}

/// Interval notation with the bounds as written: `(0 m, 10 m)`, `[0 kg, 1e6 kg]`,
/// `(0 N/m, inf)`; `(-inf, inf)` when unbounded.
impl std::fmt::Display for ParamBounds {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.lower {
            Some(b) => write!(f, "{}{}", if b.inclusive { "[" } else { "(" }, b.text)?,
            None => write!(f, "(-inf")?,
        }
        match &self.upper {
            Some(b) => write!(f, ", {}{}", b.text, if b.inclusive { "]" } else { ")" }),
            None => write!(f, ", inf)"),
        }
    }
}

/// One external-block slot of a model: the runtime must install a block here before evaluation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExternalSlot {
    /// Block kind, e.g. `wheel_rail`.
    pub kind: String,
    /// Name of the instance, e.g. `contact[lead]`.
    pub name: String,
    /// Body the block acts on (for `wheel_rail`, the wheelset).
    pub body: Option<usize>,
    /// Profile-pair name requested in the DSL (for `wheel_rail`).
    pub profile: Option<String>,
    /// Number of inputs.
    pub n_inputs: usize,
    /// Number of outputs.
    pub n_outputs: usize,
}

/// Static description of a model: names, layout, sparsity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelInfo {
    /// Model name.
    pub name: String,
    /// Documentation string.
    pub doc: String,
    /// Bodies in declaration order.
    pub bodies: Vec<BodyInfo>,
    /// DOFs in state order.
    pub dofs: Vec<DofInfo>,
    /// Layout of the input vector `u`.
    pub inputs: Vec<InputSlot>,
    /// Parameters in declaration order.
    pub params: Vec<ParamInfo>,
    /// External-block slots.
    pub externals: Vec<ExternalSlot>,
    /// Structurally non-zero entries `(row, col)` of `∂f/∂q`.
    pub dfdq_pattern: Vec<(usize, usize)>,
    /// Structurally non-zero entries `(row, col)` of `∂f/∂q̇`.
    pub dfdqd_pattern: Vec<(usize, usize)>,
    /// Names of the breakaway elements (memoryless friction such as the secondary yaw
    /// friction), in the order of [`Model::breakaway_states`].
    #[serde(default)]
    pub breakaways: Vec<String>,
}

impl ModelInfo {
    /// Number of DOFs.
    pub fn n_dof(&self) -> usize {
        self.dofs.len()
    }
    /// Number of inputs.
    pub fn n_inputs(&self) -> usize {
        self.inputs.len()
    }
    /// Index of a DOF by name.
    pub fn dof_index(&self, name: &str) -> Option<usize> {
        self.dofs.iter().position(|d| d.name == name)
    }
    /// Index of a parameter by name.
    pub fn param_index(&self, name: &str) -> Option<usize> {
        self.params.iter().position(|p| p.name == name)
    }
    /// Index of a body by name.
    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }
}

/// Why a model evaluation failed. Solvers report it as a status.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EvalError {
    /// An external block slot is empty.
    #[error("external block slot `{slot}` has no block installed")]
    MissingBlock {
        /// Slot name.
        slot: String,
    },
    /// An external block failed.
    #[error(transparent)]
    Block(#[from] BlockError),
    /// A slice had the wrong length.
    #[error("`{what}` has length {found}, expected {expected}")]
    Dimension {
        /// Which argument.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        found: usize,
    },
    /// A non-finite number appeared in the result.
    #[error("non-finite value in `{what}` at index {index}")]
    NotFinite {
        /// Which output.
        what: &'static str,
        /// Entry index.
        index: usize,
    },
}

/// Equations of motion `M(q,u) q̈ = f(q, q̇, u)` with exact Jacobians.
///
/// Implemented by code that `railcurve-codegen` emits and by its interpreter. All output slices
/// are overwritten completely.
pub trait Model: Send + Sync {
    /// Static description.
    fn info(&self) -> &ModelInfo;

    /// Current parameter values (SI) in [`ModelInfo::params`] order.
    fn param_values(&self) -> Vec<f64>;

    /// Replace the parameter values (SI), in [`ModelInfo::params`] order. The caller validates
    /// physical plausibility; the model only stores them.
    fn set_param_values(&mut self, values: &[f64]) -> Result<(), EvalError>;

    /// Install an external block in slot `slot` (index into [`ModelInfo::externals`]).
    fn set_external(&mut self, slot: usize, block: Box<dyn ExternalBlock>)
        -> Result<(), EvalError>;

    /// Longitudinal body positions (m) at the current parameters (they may depend on them).
    fn body_positions(&self) -> Vec<f64>;

    /// Plausibility checks on the current parameters that the model's author implied (positive
    /// masses and inertias, non-negative stiffnesses, dampings and clearances): one message per
    /// violation, naming the quantity. Empty when all hold.
    fn param_violations(&self) -> Vec<String> {
        Vec::new()
    }

    /// The input vectors the external blocks receive at a state, one per slot (for reports:
    /// per-patch contact forces, creepages, work).
    /// The default (for hand-written models without external blocks) returns no vectors.
    fn external_inputs(
        &self,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
    ) -> Result<Vec<Vec<f64>>, EvalError> {
        let _ = (q, qd, u);
        Ok(Vec::new())
    }

    /// [`Model::external_inputs`] without allocating: every slot's input vector, concatenated
    /// in slot order (slot `k` has [`ModelInfo::externals`]`[k].n_inputs` entries), written
    /// into `out`, whose length must be their sum (otherwise [`EvalError::Dimension`]). The
    /// generated models write them in place without allocating; the interpreted ones evaluate
    /// their tape into `out` (the tape allocates its registers per evaluation, as for every
    /// interpreted function); the default (for hand-written models) copies
    /// [`Model::external_inputs`].
    fn external_inputs_into(
        &self,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        out: &mut [f64],
    ) -> Result<(), EvalError> {
        let xs = self.external_inputs(q, qd, u)?;
        let total: usize = xs.iter().map(Vec::len).sum();
        if out.len() != total {
            return Err(EvalError::Dimension {
                what: "external inputs",
                expected: total,
                found: out.len(),
            });
        }
        for (o, x) in out.iter_mut().zip(xs.iter().flatten()) {
            *o = *x;
        }
        Ok(())
    }

    /// The elastic demand `k δ` and the limit of each breakaway element
    /// ([`ModelInfo::breakaways`]); the element slips while `|k δ| ≥ limit`. The default (for
    /// hand-written models without such elements) returns none.
    fn breakaway_states(
        &self,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
    ) -> Result<Vec<(f64, f64)>, EvalError> {
        let _ = (q, qd, u);
        Ok(Vec::new())
    }

    /// Mass matrix `M` (row-major `n × n`).
    fn mass_matrix(&self, q: &[f64], u: &[f64], m: &mut [f64]) -> Result<(), EvalError>;

    /// Force vector `f(q, q̇, u)`.
    fn forces(&self, q: &[f64], qd: &[f64], u: &[f64], f: &mut [f64]) -> Result<(), EvalError>;

    /// `f` together with the exact Jacobians `∂f/∂q` and `∂f/∂q̇` (row-major `n × n`).
    fn jacobians(
        &self,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        f: &mut [f64],
        dfdq: &mut [f64],
        dfdqd: &mut [f64],
    ) -> Result<(), EvalError>;

    /// Steady-state residual `r(z) = f(q, q̇, u)` for constant speed, curvature and cant, where
    /// the unknown `z` holds the positions of ordinary DOFs and the *rates* of cyclic (spin) DOFs;
    /// the other rates are zero. Rate inputs in `u` (curvature and cant rates, acceleration) must
    /// be zero.
    fn steady_residual(&self, z: &[f64], u: &[f64], r: &mut [f64]) -> Result<(), EvalError> {
        let n = self.info().n_dof();
        let (q, qd) = self.split_steady(z);
        let _ = n;
        self.forces(&q, &qd, u, r)
    }

    /// Steady-state residual and its exact Jacobian `∂r/∂z` (row-major).
    fn steady_jacobian(
        &self,
        z: &[f64],
        u: &[f64],
        r: &mut [f64],
        drdz: &mut [f64],
    ) -> Result<(), EvalError> {
        let info = self.info();
        let n = info.n_dof();
        let (q, qd) = self.split_steady(z);
        // ∂f/∂q straight into `drdz`; the cyclic DOFs' columns are then those of ∂f/∂q̇.
        let mut dfdqd = vec![0.0; n * n];
        self.jacobians(&q, &qd, u, r, drdz, &mut dfdqd)?;
        for (j, dof) in info.dofs.iter().enumerate() {
            if dof.kind.is_cyclic() {
                for i in 0..n {
                    drdz[i * n + j] = dfdqd[i * n + j];
                }
            }
        }
        Ok(())
    }

    /// Split a steady-state unknown vector into `(q, q̇)`.
    fn split_steady(&self, z: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let info = self.info();
        let mut q = vec![0.0; info.n_dof()];
        let mut qd = vec![0.0; info.n_dof()];
        for (i, dof) in info.dofs.iter().enumerate() {
            if dof.kind.is_cyclic() {
                qd[i] = z[i];
            } else {
                q[i] = z[i];
            }
        }
        (q, qd)
    }
}
