//! The compiled program: everything the emitter and the interpreter need, with no reference to
//! the DSL syntax.

use crate::sym::{Arena, ExprId};
use crate::units::Dim;

/// Coordinate kind (mirrors `railcurve_runtime::DofKind`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum DofKind {
    /// x, m
    Longitudinal,
    /// y, m
    Lateral,
    /// z, m
    Vertical,
    /// roll, rad
    Roll,
    /// pitch, rad
    Pitch,
    /// yaw, rad
    Yaw,
    /// spin perturbation (cyclic), rad
    Spin,
}

impl DofKind {
    /// All kinds with their DSL spellings (first is canonical; the rest are accepted aliases).
    pub const ALL: [(DofKind, &'static [&'static str]); 7] = [
        (DofKind::Longitudinal, &["x", "longitudinal"]),
        (DofKind::Lateral, &["y", "lateral"]),
        (DofKind::Vertical, &["z", "vertical"]),
        (DofKind::Roll, &["roll"]),
        (DofKind::Pitch, &["pitch"]),
        (DofKind::Yaw, &["yaw"]),
        (DofKind::Spin, &["spin"]),
    ];
    /// Parse a DSL spelling.
    pub fn from_name(s: &str) -> Option<DofKind> {
        Self::ALL
            .iter()
            .find(|(_, names)| names.contains(&s))
            .map(|(k, _)| *k)
    }
    /// Canonical DSL spelling.
    pub fn name(self) -> &'static str {
        Self::ALL
            .iter()
            .find(|(k, _)| *k == self)
            .map(|(_, n)| n[0])
            .unwrap_or("?")
    }
    /// Dimension of the coordinate.
    pub fn dim(self) -> Dim {
        match self {
            DofKind::Longitudinal | DofKind::Lateral | DofKind::Vertical => Dim::LENGTH,
            _ => Dim::ONE,
        }
    }
    /// Cyclic coordinates: their rate is the steady-state unknown.
    pub fn is_cyclic(self) -> bool {
        self == DofKind::Spin
    }
    /// Variant name in `railcurve_runtime::DofKind`.
    pub fn runtime_variant(self) -> &'static str {
        match self {
            DofKind::Longitudinal => "Longitudinal",
            DofKind::Lateral => "Lateral",
            DofKind::Vertical => "Vertical",
            DofKind::Roll => "Roll",
            DofKind::Pitch => "Pitch",
            DofKind::Yaw => "Yaw",
            DofKind::Spin => "Spin",
        }
    }
}

/// A parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamDef {
    /// Name.
    pub name: String,
    /// Dimension.
    pub dim: Dim,
    /// Default SI value.
    pub default: Option<f64>,
    /// Documentation.
    pub doc: String,
    /// Physical bounds, SI (mirrors `railcurve_runtime::ParamBounds`).
    pub bounds: Bounds,
}

/// One end of a parameter's bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct Bound {
    /// SI value.
    pub value: f64,
    /// `true` for a closed end.
    pub inclusive: bool,
    /// As written, with its unit (`10 m`).
    pub text: String,
}

impl Bound {
    /// `true` when `v` is on the allowed side of this end, `lower` telling which end it is.
    pub fn admits(&self, v: f64, lower: bool) -> bool {
        match (lower, self.inclusive) {
            (true, true) => v >= self.value,
            (true, false) => v > self.value,
            (false, true) => v <= self.value,
            (false, false) => v < self.value,
        }
    }
}

/// The physical bounds of a parameter; `None` ends are unbounded.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Bounds {
    /// Lower end.
    pub lower: Option<Bound>,
    /// Upper end.
    pub upper: Option<Bound>,
}

impl Bounds {
    /// `true` when `v` lies inside.
    pub fn contains(&self, v: f64) -> bool {
        self.lower.as_ref().is_none_or(|b| b.admits(v, true))
            && self.upper.as_ref().is_none_or(|b| b.admits(v, false))
    }
}

/// Interval notation with the bounds as written: `(0 m, 10 m]`, `[0 kg, inf)`.
impl std::fmt::Display for Bounds {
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

/// Meaning of an input slot (mirrors `railcurve_runtime::InputSlot`).
#[derive(Debug, Clone, PartialEq)]
pub enum InputKind {
    /// V
    Speed,
    /// dV/dt
    Acceleration,
    /// κ at body
    Curvature(usize),
    /// dκ/dt at body
    CurvatureRate(usize),
    /// φ_se at body
    Cant(usize),
    /// dφ_se/dt at body
    CantRate(usize),
    /// A user input (value) and its rate (`NAME_rate`).
    User {
        /// Name.
        name: String,
        /// Dimension.
        dim: Dim,
        /// `true` for the rate companion.
        rate: bool,
    },
}

impl InputKind {
    /// `true` for slots that are time rates (zero in steady state).
    pub fn is_rate(&self) -> bool {
        matches!(
            self,
            InputKind::Acceleration
                | InputKind::CurvatureRate(_)
                | InputKind::CantRate(_)
                | InputKind::User { rate: true, .. }
        )
    }
}

/// A body.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyDef {
    /// Name, e.g. `ws[lead]`.
    pub name: String,
    /// Longitudinal position (parameter expression).
    pub x: ExprId,
    /// `true` for wheelsets.
    pub wheelset: bool,
}

/// A DOF.
#[derive(Debug, Clone, PartialEq)]
pub struct DofDef {
    /// Name `body.kind`.
    pub name: String,
    /// Owning body.
    pub body: usize,
    /// Kind.
    pub kind: DofKind,
}

/// An external call site (one block instance).
#[derive(Debug, Clone, PartialEq)]
pub struct ExtCall {
    /// Block slot (index into the model's external-block slots); steady-state copies of a call
    /// share the slot of the original.
    pub slot: usize,
    /// Block kind (`wheel_rail`).
    pub kind: String,
    /// Instance name.
    pub name: String,
    /// Body it acts on.
    pub body: Option<usize>,
    /// Profile-pair name.
    pub profile: Option<String>,
    /// Argument expressions.
    pub args: Vec<ExprId>,
    /// Number of outputs.
    pub n_outputs: usize,
}

/// A plausibility check on parameters: `expr` must be positive (or non-negative).
#[derive(Debug, Clone, PartialEq)]
pub struct ParamCheck {
    /// Expression of parameters.
    pub expr: ExprId,
    /// `true`: must be > 0; `false`: must be ≥ 0.
    pub strict: bool,
    /// What it is, e.g. "mass of body `frame`".
    pub what: String,
}

/// A breakaway element (the DSL's memoryless `friction(limit = .., k = ..)`, such as the
/// secondary yaw friction): its elastic demand `k δ` and its limit; it slips while
/// `|k δ| ≥ limit`.
#[derive(Debug, Clone, PartialEq)]
pub struct Breakaway {
    /// Element name.
    pub name: String,
    /// `k δ`.
    pub demand: ExprId,
    /// The limit.
    pub limit: ExprId,
}

/// The compiled model.
#[derive(Debug, Clone)]
pub struct Program {
    /// Model name.
    pub name: String,
    /// Documentation.
    pub doc: String,
    /// The expression arena.
    pub arena: Arena,
    /// Parameters.
    pub params: Vec<ParamDef>,
    /// Input layout.
    pub inputs: Vec<InputKind>,
    /// Bodies.
    pub bodies: Vec<BodyDef>,
    /// DOFs.
    pub dofs: Vec<DofDef>,
    /// External calls: the first `n_slots` are the dynamic calls (one per block slot), followed
    /// by their steady-state copies (rates zeroed).
    pub externals: Vec<ExtCall>,
    /// Number of external-block slots.
    pub n_slots: usize,
    /// Mass matrix, row-major `n × n`.
    pub mass: Vec<ExprId>,
    /// Force vector.
    pub forces: Vec<ExprId>,
    /// `∂f/∂q`, row-major.
    pub dfdq: Vec<ExprId>,
    /// `∂f/∂q̇`, row-major.
    pub dfdqd: Vec<ExprId>,
    /// Steady-state residual (in terms of `q`, holding rates for cyclic DOFs).
    pub steady: Vec<ExprId>,
    /// Its Jacobian.
    pub steady_jac: Vec<ExprId>,
    /// Parameter checks.
    pub checks: Vec<ParamCheck>,
    /// Breakaway elements.
    pub breakaways: Vec<Breakaway>,
}

impl Program {
    /// Number of DOFs.
    pub fn n_dof(&self) -> usize {
        self.dofs.len()
    }
    /// Structurally non-zero entries of a row-major matrix of expressions.
    pub fn pattern(&self, m: &[ExprId]) -> Vec<(usize, usize)> {
        let n = self.n_dof();
        (0..n * n)
            .filter(|&k| !self.arena.is_zero(m[k]))
            .map(|k| (k / n, k % n))
            .collect()
    }
    /// A readable name for a leaf node (for snapshots and the symbolic display).
    pub fn leaf_name(&self, node: &crate::sym::Node) -> String {
        use crate::sym::Node;
        match node {
            Node::Param(i) => self.params[*i as usize].name.clone(),
            Node::Q(i) => self.dofs[*i as usize].name.clone(),
            Node::Qd(i) => format!("{}_dot", self.dofs[*i as usize].name),
            Node::Input(i) => match &self.inputs[*i as usize] {
                InputKind::Speed => "V".into(),
                InputKind::Acceleration => "V_dot".into(),
                InputKind::Curvature(b) => format!("kappa({})", self.bodies[*b].name),
                InputKind::CurvatureRate(b) => format!("kappa_dot({})", self.bodies[*b].name),
                InputKind::Cant(b) => format!("cant({})", self.bodies[*b].name),
                InputKind::CantRate(b) => format!("cant_dot({})", self.bodies[*b].name),
                InputKind::User { name, rate, .. } => {
                    if *rate {
                        format!("{name}_rate")
                    } else {
                        name.clone()
                    }
                }
            },
            Node::Ext { call, out } => {
                format!("{}.out{}", self.externals[*call as usize].name, out)
            }
            Node::ExtJac { call, out, arg } => {
                format!(
                    "d({}.out{})/d(arg{})",
                    self.externals[*call as usize].name, out, arg
                )
            }
            _ => "?".into(),
        }
    }
    /// Render an expression for humans.
    pub fn show(&self, id: ExprId) -> String {
        self.arena.display(id, &|n| self.leaf_name(n))
    }
}
