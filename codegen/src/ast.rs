//! The syntax tree of the model DSL, as written by the user (before loop expansion and name
//! resolution). Every node keeps the span of its token for diagnostics.

use proc_macro2::Span;
use syn::{Ident, LitStr};

/// A whole model file: `model NAME { items }`, with the components it may use (defined in the
/// same file or pulled in by `use "file.rcm";` includes).
#[derive(Debug, Clone)]
pub struct ModelDef {
    /// Model name.
    pub name: Ident,
    /// Documentation from `///` comments or `doc = "...";`.
    pub doc: String,
    /// Items in source order.
    pub items: Vec<Item>,
    /// `use "file.rcm";` includes of the file, not yet resolved (see [`crate::include`]).
    pub includes: Vec<LitStr>,
    /// Components defined in the file, followed (after include resolution) by those of the
    /// included files.
    pub components: Vec<ComponentDef>,
}

/// A file that holds only components (and includes): what `use "file.rcm";` pulls in.
#[derive(Debug, Clone, Default)]
pub struct ComponentFile {
    /// `use "file.rcm";` includes.
    pub includes: Vec<LitStr>,
    /// The components.
    pub components: Vec<ComponentDef>,
}

/// A reusable sub-model: `component NAME(ATTACHMENT, ...) { items }`.
#[derive(Debug, Clone)]
pub struct ComponentDef {
    /// Component name.
    pub name: Ident,
    /// Documentation from `///` comments.
    pub doc: String,
    /// What an instance connects to: bodies of the enclosing model and values passed in.
    pub attachments: Vec<Attachment>,
    /// Items in source order (parameters, inputs, lets, bodies, elements, contacts, forces,
    /// loops and nested instances).
    pub items: Vec<Item>,
}

/// One attachment of a component: `car: body`, `ws: wheelset` or `x_c: m`.
#[derive(Debug, Clone)]
pub struct Attachment {
    /// Name used inside the component.
    pub name: Ident,
    /// What must be bound to it.
    pub kind: AttachKind,
}

/// Kind of an attachment.
#[derive(Debug, Clone)]
pub enum AttachKind {
    /// A body (or wheelset) of the enclosing model, or `track`.
    Body,
    /// A wheelset of the enclosing model.
    Wheelset,
    /// A value: an expression of the enclosing model with the dimension of the unit.
    Value(UnitExpr),
}

/// An instance of a component: `use COMPONENT[LABEL, ...](NAME = EXPR, ...);`.
#[derive(Debug, Clone)]
pub struct UseDecl {
    /// The component.
    pub component: Ident,
    /// Labels prepended to the index of every name the instance declares (`frame` →
    /// `frame[front]`); loop variables are substituted.
    pub labels: Vec<Ident>,
    /// Bindings of attachments and parameters.
    pub bindings: Vec<(Ident, Expr)>,
}

/// A possibly indexed name: `frame`, `ws[lead]`, `kpx[lead, left]`.
#[derive(Debug, Clone)]
pub struct Name {
    /// Base identifier.
    pub base: Ident,
    /// Index labels (loop variables are substituted during expansion).
    pub index: Vec<Ident>,
}

impl Name {
    /// Span of the base identifier.
    pub fn span(&self) -> Span {
        self.base.span()
    }
    /// Display form, e.g. `ws[lead]`.
    pub fn text(&self) -> String {
        if self.index.is_empty() {
            self.base.to_string()
        } else {
            let idx: Vec<String> = self.index.iter().map(|i| i.to_string()).collect();
            format!("{}[{}]", self.base, idx.join(", "))
        }
    }
    /// Flat form for run-time names: `irr_left[front, lead]` → `irr_left_front_lead`.
    pub fn flat(&self) -> String {
        let mut s = self.base.to_string();
        for i in &self.index {
            s.push('_');
            s.push_str(&i.to_string());
        }
        s
    }
    /// This name with `labels` prepended to its index (`ws[lead]` → `ws[front, lead]`).
    pub fn prefixed(&self, labels: &[Ident]) -> Name {
        let mut index = labels.to_vec();
        index.extend(self.index.iter().cloned());
        Name {
            base: self.base.clone(),
            index,
        }
    }
}

/// A unit expression after a number or in a declaration: `lbf/ft`, `kN*m/rad`, `m/s^2`.
#[derive(Debug, Clone)]
pub struct UnitExpr {
    /// `(symbol, power)` factors.
    pub factors: Vec<(Ident, i32)>,
    /// Span of the first symbol.
    pub span: Span,
}

/// Unary operators.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UnOp {
    /// `-e`
    Neg,
}

/// Binary operators.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BinOp {
    /// `+`
    Add,
    /// `-`
    Sub,
    /// `*`
    Mul,
    /// `/`
    Div,
}

/// An expression.
#[derive(Debug, Clone)]
pub enum Expr {
    /// A number with an optional unit: `5e5 lbf/ft`.
    Num {
        /// Value as written.
        value: f64,
        /// Unit, if any.
        unit: Option<UnitExpr>,
        /// Span of the literal.
        span: Span,
    },
    /// A name: parameter, named expression, loop variable or built-in (`V`, `g`, `pi`).
    Var(Name),
    /// `body.dof` or `contact.output`.
    Field {
        /// Body or contact name.
        base: Name,
        /// Field identifier.
        field: Ident,
    },
    /// A function call `f(args)`.
    Call {
        /// Function name.
        func: Ident,
        /// Arguments.
        args: Vec<Expr>,
    },
    /// Unary operation.
    Unary {
        /// Operator.
        op: UnOp,
        /// Operand.
        expr: Box<Expr>,
        /// Span of the operator.
        span: Span,
    },
    /// Binary operation.
    Binary {
        /// Operator.
        op: BinOp,
        /// Left operand.
        lhs: Box<Expr>,
        /// Right operand.
        rhs: Box<Expr>,
        /// Span of the operator.
        span: Span,
    },
    /// `base ^ n` with an integer literal exponent.
    Pow {
        /// Base.
        base: Box<Expr>,
        /// Exponent.
        exp: i32,
        /// Span of the `^`.
        span: Span,
    },
}

impl Expr {
    /// A representative span for messages.
    pub fn span(&self) -> Span {
        match self {
            Expr::Num { span, .. } => *span,
            Expr::Var(n) => n.span(),
            Expr::Field { field, .. } => field.span(),
            Expr::Call { func, .. } => func.span(),
            Expr::Unary { span, .. } | Expr::Binary { span, .. } | Expr::Pow { span, .. } => *span,
        }
    }
}

/// One item of a model body.
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)]
pub enum Item {
    /// `param NAME [: UNIT] [= VALUE] ["doc"];`
    Param(ParamDecl),
    /// `input NAME: UNIT ["doc"];`
    Input(InputDecl),
    /// `let NAME = EXPR;`
    Let(LetDecl),
    /// `body NAME { ... }` or `wheelset NAME { ... }`
    Body(BodyDecl),
    /// `spring NAME between A @ (x,y,z) and B @ (x,y,z) along AXIS { ... }`
    Spring(SpringDecl),
    /// `element NAME { deflection = EXPR; ... }`
    Element(ElementDecl),
    /// `contact NAME on WHEELSET { ... }`
    Contact(ContactDecl),
    /// `force NAME on BODY.DOF = EXPR;`
    Force(ForceDecl),
    /// `for VAR in [LABEL = EXPR, ...] { items }`
    For(ForLoop),
    /// `use COMPONENT[LABELS](BINDINGS);`
    Use(UseDecl),
}

/// A parameter declaration.
#[derive(Debug, Clone)]
pub struct ParamDecl {
    /// Name.
    pub name: Ident,
    /// Declared unit (gives the dimension), if any.
    pub unit: Option<UnitExpr>,
    /// Default value.
    pub default: Option<Expr>,
    /// Physical bounds: `in (0 m, 10 m)`, `in [0 kg, 1e6 kg]`, `in 0 kg < m <= 2e5 kg`.
    pub bounds: Option<BoundsDecl>,
    /// Documentation string.
    pub doc: Option<LitStr>,
}

/// The physical bounds of a parameter as written; each end is optional (unbounded).
#[derive(Debug, Clone)]
pub struct BoundsDecl {
    /// Lower end.
    pub lower: Option<BoundExpr>,
    /// Upper end.
    pub upper: Option<BoundExpr>,
    /// Span of the bounds (the opening bracket or the first token).
    pub span: Span,
}

/// One end of [`BoundsDecl`].
#[derive(Debug, Clone)]
pub struct BoundExpr {
    /// The bound: a constant with the parameter's unit.
    pub value: Expr,
    /// `true` for a closed end (`[`, `]`, `<=`).
    pub inclusive: bool,
}

impl Expr {
    /// The expression as source text (numbers with their units, names, operators), for
    /// messages and for showing a bound as written: `1e6 kg`, `2 * 5 ft`.
    pub fn text(&self) -> String {
        fn unit_text(u: &UnitExpr) -> String {
            let mut s = String::new();
            for (k, (sym, p)) in u.factors.iter().enumerate() {
                if k > 0 {
                    s.push(if *p < 0 { '/' } else { '*' });
                } else if *p < 0 {
                    s.push_str("1/");
                }
                s.push_str(&sym.to_string());
                if p.abs() != 1 {
                    s.push_str(&format!("^{}", p.abs()));
                }
            }
            s
        }
        match self {
            Expr::Num { value, unit, .. } => {
                // Large and small magnitudes as the DSL writes them: `2e5`, not `200000`.
                let v = if *value != 0.0 && !(1e-3..1e5).contains(&value.abs()) {
                    format!("{value:e}")
                } else {
                    format!("{value}")
                };
                match unit {
                    Some(u) => format!("{v} {}", unit_text(u)),
                    None => v,
                }
            }
            Expr::Var(n) => n.text(),
            Expr::Field { base, field } => format!("{}.{field}", base.text()),
            Expr::Call { func, args } => {
                let a: Vec<String> = args.iter().map(Expr::text).collect();
                format!("{func}({})", a.join(", "))
            }
            Expr::Unary { expr, .. } => format!("-{}", expr.text()),
            Expr::Binary { op, lhs, rhs, .. } => {
                let o = match op {
                    BinOp::Add => "+",
                    BinOp::Sub => "-",
                    BinOp::Mul => "*",
                    BinOp::Div => "/",
                };
                let low = |o: &BinOp| matches!(o, BinOp::Add | BinOp::Sub);
                let wrap = |e: &Expr, right: bool| match e {
                    Expr::Binary { op: c, .. }
                        if (!low(op) && low(c))
                            || (right
                                && matches!(op, BinOp::Sub | BinOp::Div)
                                && low(op) == low(c)) =>
                    {
                        format!("({})", e.text())
                    }
                    _ => e.text(),
                };
                format!("{} {o} {}", wrap(lhs, false), wrap(rhs, true))
            }
            Expr::Pow { base, exp, .. } => format!("{}^{exp}", base.text()),
        }
    }
}

/// A user input declaration.
#[derive(Debug, Clone)]
pub struct InputDecl {
    /// Name; an indexed name `irr_left[front, lead]` is the input `irr_left_front_lead`.
    pub name: Name,
    /// Unit giving the dimension.
    pub unit: Option<UnitExpr>,
    /// Documentation string.
    pub doc: Option<LitStr>,
}

/// A named expression.
#[derive(Debug, Clone)]
pub struct LetDecl {
    /// Name (possibly indexed, `dq[lead]`).
    pub name: Name,
    /// Value.
    pub value: Expr,
}

/// Kind of body.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyKind {
    /// Any rigid body.
    Body,
    /// A wheelset: may carry a wheel/rail contact.
    Wheelset,
}

/// `key = value;` inside braces.
#[derive(Debug, Clone)]
pub struct Field {
    /// Key.
    pub key: Ident,
    /// Value.
    pub value: FieldValue,
}

/// Value of a field.
#[derive(Debug, Clone)]
pub enum FieldValue {
    /// An expression.
    Expr(Expr),
    /// `[a, b, c]` of identifiers (DOF lists).
    Idents(Vec<Ident>),
    /// `[e1, e2, ...]` of expressions (tables).
    List(Vec<Expr>),
    /// `"text"`.
    Str(LitStr),
    /// `law(key = value, ...)`.
    Law {
        /// Arguments.
        args: Vec<(Ident, FieldValue)>,
    },
}

/// A body declaration.
#[derive(Debug, Clone)]
pub struct BodyDecl {
    /// Body or wheelset.
    pub kind: BodyKind,
    /// Name.
    pub name: Name,
    /// Fields: `x`, `mass`, `inertia_roll`, `inertia_pitch`, `inertia_yaw`, `dofs`, `spin`.
    pub fields: Vec<Field>,
}

/// An attachment point `BODY @ (x, y, z)`; `track` is the track frame.
#[derive(Debug, Clone)]
pub struct Point {
    /// Body name or `track`.
    pub body: Name,
    /// Offset from the body's reference point in body axes (defaults to the origin).
    pub offset: Option<[Expr; 3]>,
}

/// Direction of a spring.
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)]
pub enum Direction {
    /// Along a coordinate axis of the first body's frame (translational).
    Along(Ident),
    /// Along a given vector `(nx, ny, nz)` (normalised) in the first body's frame.
    AlongVector([Expr; 3], Span),
    /// About a coordinate axis (rotational: relative rotation of the two frames).
    About(Ident),
}

/// A two-point spring/damper.
#[derive(Debug, Clone)]
pub struct SpringDecl {
    /// Name.
    pub name: Name,
    /// First attachment.
    pub a: Point,
    /// Second attachment.
    pub b: Point,
    /// Direction.
    pub dir: Direction,
    /// Constitutive-law fields.
    pub fields: Vec<Field>,
}

/// A generalised element with a user-given deflection.
#[derive(Debug, Clone)]
pub struct ElementDecl {
    /// Name.
    pub name: Name,
    /// Fields (`deflection` plus law fields).
    pub fields: Vec<Field>,
}

/// A wheel/rail contact on a wheelset.
#[derive(Debug, Clone)]
pub struct ContactDecl {
    /// Name of the contact (used to refer to its outputs).
    pub name: Name,
    /// Wheelset it acts on.
    pub body: Name,
    /// Fields: `profile`, `rail_left`, `rail_right`, `load_left`, `load_right`.
    pub fields: Vec<Field>,
}

/// An applied generalised force.
#[derive(Debug, Clone)]
pub struct ForceDecl {
    /// Name.
    pub name: Name,
    /// Body.
    pub body: Name,
    /// DOF of the body.
    pub dof: Ident,
    /// Value.
    pub value: Expr,
}

/// Replication.
#[derive(Debug, Clone)]
pub struct ForLoop {
    /// Loop variable.
    pub var: Ident,
    /// `(label, value)` pairs.
    pub cases: Vec<(Ident, Option<Expr>)>,
    /// Body items.
    pub items: Vec<Item>,
}
