//! Expression nodes and the simplifying arena.

use std::collections::HashMap;

/// Handle of a node in an [`Arena`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ExprId(pub u32);

/// Elementary functions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Func {
    /// sine
    Sin,
    /// cosine
    Cos,
    /// tangent
    Tan,
    /// exponential
    Exp,
    /// natural logarithm
    Ln,
    /// square root
    Sqrt,
    /// absolute value
    Abs,
    /// hyperbolic tangent
    Tanh,
    /// arctangent
    Atan,
    /// sign (−1, 0, 1); derivative zero
    Sign,
    /// Heaviside step: 1 for x > 0, else 0; derivative zero
    Step,
}

impl Func {
    /// Rust method name of the function (`x.sin()`); `Sign` and `Step` are emitted specially.
    pub fn name(self) -> &'static str {
        match self {
            Func::Sin => "sin",
            Func::Cos => "cos",
            Func::Tan => "tan",
            Func::Exp => "exp",
            Func::Ln => "ln",
            Func::Sqrt => "sqrt",
            Func::Abs => "abs",
            Func::Tanh => "tanh",
            Func::Atan => "atan",
            Func::Sign => "sign",
            Func::Step => "step",
        }
    }
    /// Evaluate.
    pub fn apply(self, x: f64) -> f64 {
        match self {
            Func::Sin => x.sin(),
            Func::Cos => x.cos(),
            Func::Tan => x.tan(),
            Func::Exp => x.exp(),
            Func::Ln => x.ln(),
            Func::Sqrt => x.sqrt(),
            Func::Abs => x.abs(),
            Func::Tanh => x.tanh(),
            Func::Atan => x.atan(),
            Func::Sign => {
                if x > 0.0 {
                    1.0
                } else if x < 0.0 {
                    -1.0
                } else {
                    0.0
                }
            }
            Func::Step => {
                if x > 0.0 {
                    1.0
                } else {
                    0.0
                }
            }
        }
    }
}

/// One node of the DAG.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Node {
    /// A constant (stored as bits so that nodes hash; `-0.0` is normalised to `0.0`).
    Const(u64),
    /// Parameter `p[i]`.
    Param(u32),
    /// Input `u[i]`.
    Input(u32),
    /// Generalised coordinate `q[i]`.
    Q(u32),
    /// Generalised velocity `q̇[i]`.
    Qd(u32),
    /// Sum of terms (flattened, sorted, at most one constant, like terms combined).
    Add(Box<[ExprId]>),
    /// Product of factors (flattened, sorted, at most one constant, powers combined).
    Mul(Box<[ExprId]>),
    /// Integer power.
    Pow(ExprId, i32),
    /// Elementary function.
    Func(Func, ExprId),
    /// `if c > 0 { a } else { b }`.
    Select(ExprId, ExprId, ExprId),
    /// Output `out` of external call `call`.
    Ext {
        /// Call index.
        call: u32,
        /// Output index.
        out: u32,
    },
    /// `∂ out / ∂ arg` of external call `call`.
    ExtJac {
        /// Call index.
        call: u32,
        /// Output index.
        out: u32,
        /// Argument index.
        arg: u32,
    },
    /// Piecewise-linear table lookup (linear extrapolation).
    Table {
        /// Table index.
        table: u32,
        /// Argument.
        arg: ExprId,
    },
    /// Slope of a piecewise-linear table at the argument.
    TableSlope {
        /// Table index.
        table: u32,
        /// Argument.
        arg: ExprId,
    },
}

/// A piecewise-linear table `f(x)` with linear extrapolation beyond its ends.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Strictly increasing abscissae.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
}

impl Table {
    fn segment(&self, v: f64) -> usize {
        let n = self.x.len();
        if n < 2 {
            return 0;
        }
        match self.x.partition_point(|&xi| xi <= v) {
            0 => 0,
            k if k >= n => n - 2,
            k => k - 1,
        }
    }
    /// Value at `v`.
    pub fn value(&self, v: f64) -> f64 {
        if self.x.len() == 1 {
            return self.y[0];
        }
        let k = self.segment(v);
        self.y[k] + self.slope(v) * (v - self.x[k])
    }
    /// Slope at `v` (the right-hand segment's slope at a breakpoint).
    pub fn slope(&self, v: f64) -> f64 {
        if self.x.len() < 2 {
            return 0.0;
        }
        let k = self.segment(v);
        (self.y[k + 1] - self.y[k]) / (self.x[k + 1] - self.x[k])
    }
}

/// The arena: owns nodes, hash-conses them, and simplifies on construction.
#[derive(Debug, Clone, Default)]
pub struct Arena {
    nodes: Vec<Node>,
    map: HashMap<Node, ExprId>,
    /// Tables referenced by `Table` nodes.
    pub tables: Vec<Table>,
}

fn bits(c: f64) -> u64 {
    if c == 0.0 {
        0.0f64.to_bits()
    } else {
        c.to_bits()
    }
}

impl Arena {
    /// New empty arena.
    pub fn new() -> Self {
        Self::default()
    }
    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }
    /// `true` when empty.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }
    /// The node behind an id.
    pub fn node(&self, id: ExprId) -> &Node {
        &self.nodes[id.0 as usize]
    }
    fn intern(&mut self, n: Node) -> ExprId {
        if let Some(&id) = self.map.get(&n) {
            return id;
        }
        let id = ExprId(self.nodes.len() as u32);
        self.nodes.push(n.clone());
        self.map.insert(n, id);
        id
    }
    /// The constant value of a node, if it is one.
    pub fn as_const(&self, id: ExprId) -> Option<f64> {
        match self.node(id) {
            Node::Const(b) => Some(f64::from_bits(*b)),
            _ => None,
        }
    }
    /// `true` if the node is the constant 0.
    pub fn is_zero(&self, id: ExprId) -> bool {
        self.as_const(id) == Some(0.0)
    }
    /// A constant.
    pub fn num(&mut self, c: f64) -> ExprId {
        self.intern(Node::Const(bits(c)))
    }
    /// 0.
    pub fn zero(&mut self) -> ExprId {
        self.num(0.0)
    }
    /// 1.
    pub fn one(&mut self) -> ExprId {
        self.num(1.0)
    }
    /// Parameter leaf.
    pub fn param(&mut self, i: usize) -> ExprId {
        self.intern(Node::Param(i as u32))
    }
    /// Input leaf.
    pub fn input(&mut self, i: usize) -> ExprId {
        self.intern(Node::Input(i as u32))
    }
    /// Coordinate leaf.
    pub fn q(&mut self, i: usize) -> ExprId {
        self.intern(Node::Q(i as u32))
    }
    /// Velocity leaf.
    pub fn qd(&mut self, i: usize) -> ExprId {
        self.intern(Node::Qd(i as u32))
    }
    /// External output.
    pub fn ext(&mut self, call: usize, out: usize) -> ExprId {
        self.intern(Node::Ext {
            call: call as u32,
            out: out as u32,
        })
    }
    /// External Jacobian entry.
    pub fn ext_jac(&mut self, call: usize, out: usize, arg: usize) -> ExprId {
        self.intern(Node::ExtJac {
            call: call as u32,
            out: out as u32,
            arg: arg as u32,
        })
    }
    /// Register a table; returns its index.
    pub fn add_table(&mut self, t: Table) -> usize {
        self.tables.push(t);
        self.tables.len() - 1
    }
    /// Table lookup.
    pub fn table(&mut self, table: usize, arg: ExprId) -> ExprId {
        if let Some(c) = self.as_const(arg) {
            let v = self.tables[table].value(c);
            return self.num(v);
        }
        self.intern(Node::Table {
            table: table as u32,
            arg,
        })
    }
    /// Table slope.
    pub fn table_slope(&mut self, table: usize, arg: ExprId) -> ExprId {
        if let Some(c) = self.as_const(arg) {
            let v = self.tables[table].slope(c);
            return self.num(v);
        }
        self.intern(Node::TableSlope {
            table: table as u32,
            arg,
        })
    }

    /// Split a term into `(coefficient, rest)` with `rest` free of a constant factor.
    fn split_coeff(&mut self, id: ExprId) -> (f64, Option<ExprId>) {
        match self.node(id).clone() {
            Node::Const(b) => (f64::from_bits(b), None),
            Node::Mul(fs) => {
                if let Some(c) = self.as_const(fs[0]) {
                    let rest: Vec<ExprId> = fs[1..].to_vec();
                    let r = if rest.len() == 1 {
                        rest[0]
                    } else {
                        self.intern(Node::Mul(rest.into()))
                    };
                    (c, Some(r))
                } else {
                    (1.0, Some(id))
                }
            }
            _ => (1.0, Some(id)),
        }
    }

    /// Sum of terms, simplified.
    pub fn add(&mut self, terms: &[ExprId]) -> ExprId {
        let mut flat = Vec::with_capacity(terms.len());
        for &t in terms {
            match self.node(t) {
                Node::Add(ts) => flat.extend(ts.iter().copied()),
                _ => flat.push(t),
            }
        }
        let mut constant = 0.0;
        let mut coeffs: Vec<(ExprId, f64)> = Vec::new();
        let mut index: HashMap<ExprId, usize> = HashMap::new();
        for t in flat {
            let (c, rest) = self.split_coeff(t);
            match rest {
                None => constant += c,
                Some(r) => {
                    if let Some(&k) = index.get(&r) {
                        coeffs[k].1 += c;
                    } else {
                        index.insert(r, coeffs.len());
                        coeffs.push((r, c));
                    }
                }
            }
        }
        let mut out: Vec<ExprId> = Vec::with_capacity(coeffs.len() + 1);
        for (r, c) in coeffs {
            if c == 0.0 {
                continue;
            }
            let term = if c == 1.0 {
                r
            } else {
                let cc = self.num(c);
                self.mul(&[cc, r])
            };
            out.push(term);
        }
        out.sort();
        if constant != 0.0 {
            let c = self.num(constant);
            out.insert(0, c);
        }
        match out.len() {
            0 => self.zero(),
            1 => out[0],
            _ => self.intern(Node::Add(out.into())),
        }
    }
    /// `a + b`.
    pub fn add2(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.add(&[a, b])
    }
    /// `a - b`.
    pub fn sub(&mut self, a: ExprId, b: ExprId) -> ExprId {
        let nb = self.neg(b);
        self.add(&[a, nb])
    }
    /// `-a`.
    pub fn neg(&mut self, a: ExprId) -> ExprId {
        let m = self.num(-1.0);
        self.mul(&[m, a])
    }

    /// Product of factors, simplified.
    pub fn mul(&mut self, factors: &[ExprId]) -> ExprId {
        let mut flat = Vec::with_capacity(factors.len());
        for &f in factors {
            match self.node(f) {
                Node::Mul(fs) => flat.extend(fs.iter().copied()),
                _ => flat.push(f),
            }
        }
        let mut constant = 1.0;
        let mut powers: Vec<(ExprId, i32)> = Vec::new();
        let mut index: HashMap<ExprId, usize> = HashMap::new();
        for f in flat {
            let (base, p) = match self.node(f).clone() {
                Node::Const(b) => {
                    constant *= f64::from_bits(b);
                    continue;
                }
                Node::Pow(b, p) => (b, p),
                _ => (f, 1),
            };
            if let Some(&k) = index.get(&base) {
                powers[k].1 += p;
            } else {
                index.insert(base, powers.len());
                powers.push((base, p));
            }
        }
        if constant == 0.0 {
            return self.zero();
        }
        let mut out: Vec<ExprId> = Vec::with_capacity(powers.len() + 1);
        for (b, p) in powers {
            match p {
                0 => {}
                1 => out.push(b),
                _ => {
                    let e = self.intern(Node::Pow(b, p));
                    out.push(e)
                }
            }
        }
        out.sort();
        // Distribute a constant over a single sum so that `2*(a+b)` and `2a+2b` coincide.
        if out.len() == 1 && constant != 1.0 {
            if let Node::Add(ts) = self.node(out[0]).clone() {
                let c = self.num(constant);
                let scaled: Vec<ExprId> = ts.iter().map(|&t| self.mul(&[c, t])).collect();
                return self.add(&scaled);
            }
        }
        if constant != 1.0 {
            let c = self.num(constant);
            out.insert(0, c);
        }
        match out.len() {
            0 => self.one(),
            1 => out[0],
            _ => self.intern(Node::Mul(out.into())),
        }
    }
    /// `a * b`.
    pub fn mul2(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.mul(&[a, b])
    }
    /// `a / b`.
    pub fn div(&mut self, a: ExprId, b: ExprId) -> ExprId {
        let ib = self.pow(b, -1);
        self.mul(&[a, ib])
    }
    /// `a ^ n`.
    pub fn pow(&mut self, a: ExprId, n: i32) -> ExprId {
        if n == 0 {
            return self.one();
        }
        if n == 1 {
            return a;
        }
        if let Some(c) = self.as_const(a) {
            return self.num(c.powi(n));
        }
        match self.node(a).clone() {
            Node::Pow(b, m) => self.pow(b, m * n),
            Node::Mul(fs) => {
                let ps: Vec<ExprId> = fs.iter().map(|&f| self.pow(f, n)).collect();
                self.mul(&ps)
            }
            _ => self.intern(Node::Pow(a, n)),
        }
    }
    /// Elementary function, folded for constant arguments.
    pub fn func(&mut self, f: Func, a: ExprId) -> ExprId {
        if let Some(c) = self.as_const(a) {
            return self.num(f.apply(c));
        }
        self.intern(Node::Func(f, a))
    }
    /// `if c > 0 { a } else { b }`.
    pub fn select(&mut self, c: ExprId, a: ExprId, b: ExprId) -> ExprId {
        if a == b {
            return a;
        }
        if let Some(v) = self.as_const(c) {
            return if v > 0.0 { a } else { b };
        }
        self.intern(Node::Select(c, a, b))
    }
    /// `max(a, b)`.
    pub fn max(&mut self, a: ExprId, b: ExprId) -> ExprId {
        let d = self.sub(a, b);
        self.select(d, a, b)
    }
    /// `min(a, b)`.
    pub fn min(&mut self, a: ExprId, b: ExprId) -> ExprId {
        let d = self.sub(b, a);
        self.select(d, a, b)
    }

    /// Children of a node (for traversal).
    pub fn children(&self, id: ExprId) -> Vec<ExprId> {
        match self.node(id) {
            Node::Add(ts) | Node::Mul(ts) => ts.to_vec(),
            Node::Pow(a, _) | Node::Func(_, a) => vec![*a],
            Node::Select(c, a, b) => vec![*c, *a, *b],
            Node::Table { arg, .. } | Node::TableSlope { arg, .. } => vec![*arg],
            _ => vec![],
        }
    }

    /// Substitute leaves: `f` maps a leaf node to a replacement (or `None` to keep it).
    pub fn substitute(
        &mut self,
        id: ExprId,
        f: &dyn Fn(&Node) -> Option<f64>,
        cache: &mut HashMap<ExprId, ExprId>,
    ) -> ExprId {
        self.substitute_with(
            id,
            &mut |a: &mut Arena, n: &Node| f(n).map(|c| a.num(c)),
            cache,
        )
    }

    /// General leaf substitution with a closure that may build new nodes.
    pub fn substitute_with(
        &mut self,
        id: ExprId,
        f: &mut dyn FnMut(&mut Arena, &Node) -> Option<ExprId>,
        cache: &mut HashMap<ExprId, ExprId>,
    ) -> ExprId {
        if let Some(&r) = cache.get(&id) {
            return r;
        }
        let node = self.node(id).clone();
        let r = match &node {
            Node::Const(_) => id,
            Node::Param(_)
            | Node::Input(_)
            | Node::Q(_)
            | Node::Qd(_)
            | Node::Ext { .. }
            | Node::ExtJac { .. } => f(self, &node).unwrap_or(id),
            Node::Add(ts) => {
                let v: Vec<ExprId> = ts
                    .iter()
                    .map(|&t| self.substitute_with(t, f, cache))
                    .collect();
                self.add(&v)
            }
            Node::Mul(ts) => {
                let v: Vec<ExprId> = ts
                    .iter()
                    .map(|&t| self.substitute_with(t, f, cache))
                    .collect();
                self.mul(&v)
            }
            Node::Pow(a, n) => {
                let a = self.substitute_with(*a, f, cache);
                self.pow(a, *n)
            }
            Node::Func(g, a) => {
                let a = self.substitute_with(*a, f, cache);
                self.func(*g, a)
            }
            Node::Select(c, a, b) => {
                let c = self.substitute_with(*c, f, cache);
                let a = self.substitute_with(*a, f, cache);
                let b = self.substitute_with(*b, f, cache);
                self.select(c, a, b)
            }
            Node::Table { table, arg } => {
                let a = self.substitute_with(*arg, f, cache);
                self.table(*table as usize, a)
            }
            Node::TableSlope { table, arg } => {
                let a = self.substitute_with(*arg, f, cache);
                self.table_slope(*table as usize, a)
            }
        };
        cache.insert(id, r);
        r
    }

    /// Render an expression as text (for snapshots and `expand`), with leaf names from `names`.
    pub fn display(&self, id: ExprId, names: &dyn Fn(&Node) -> String) -> String {
        let mut s = String::new();
        self.fmt_into(id, names, &mut s, 0);
        s
    }

    fn fmt_into(&self, id: ExprId, names: &dyn Fn(&Node) -> String, s: &mut String, prec: u8) {
        match self.node(id) {
            Node::Const(b) => {
                let v = f64::from_bits(*b);
                if v < 0.0 && prec > 0 {
                    s.push_str(&format!("({v})"));
                } else {
                    s.push_str(&format!("{v}"));
                }
            }
            Node::Add(ts) => {
                if prec > 1 {
                    s.push('(');
                }
                for (i, &t) in ts.iter().enumerate() {
                    if i > 0 {
                        s.push_str(" + ");
                    }
                    self.fmt_into(t, names, s, 1);
                }
                if prec > 1 {
                    s.push(')');
                }
            }
            Node::Mul(ts) => {
                for (i, &t) in ts.iter().enumerate() {
                    if i > 0 {
                        s.push('*');
                    }
                    self.fmt_into(t, names, s, 2);
                }
            }
            Node::Pow(a, n) => {
                self.fmt_into(*a, names, s, 3);
                s.push_str(&format!("^{n}"));
            }
            Node::Func(f, a) => {
                s.push_str(f.name());
                s.push('(');
                self.fmt_into(*a, names, s, 0);
                s.push(')');
            }
            Node::Select(c, a, b) => {
                s.push_str("select(");
                self.fmt_into(*c, names, s, 0);
                s.push_str(" > 0, ");
                self.fmt_into(*a, names, s, 0);
                s.push_str(", ");
                self.fmt_into(*b, names, s, 0);
                s.push(')');
            }
            Node::Table { table, arg } => {
                s.push_str(&format!("table{table}("));
                self.fmt_into(*arg, names, s, 0);
                s.push(')');
            }
            Node::TableSlope { table, arg } => {
                s.push_str(&format!("table{table}'("));
                self.fmt_into(*arg, names, s, 0);
                s.push(')');
            }
            n => s.push_str(&names(n)),
        }
    }
}

#[cfg(test)]
mod tests {
    //! Unit tests of the simplifying constructors: one test per rule the constructors implement
    //! (checked on the node structure they return), and a property test that simplification
    //! never changes the value of an expression.

    use super::*;
    use crate::eval::{Env, Tape};
    use crate::program::Program;
    use proptest::prelude::*;
    use proptest::test_runner::{Config, TestCaseError, TestRunner};

    /// Five leaves of different kinds: `q[0]`, `q[1]`, `q̇[0]`, `p[0]`, `u[0]`.
    fn leaves(a: &mut Arena) -> [ExprId; 5] {
        [a.q(0), a.q(1), a.qd(0), a.param(0), a.input(0)]
    }

    fn konst(a: &Arena, id: ExprId) -> f64 {
        a.as_const(id)
            .unwrap_or_else(|| panic!("{:?} is not a constant", a.node(id)))
    }

    /// Identical nodes are interned once: building the same leaf, constant or compound
    /// expression again returns the same id and adds no node. This is what makes CSE a matter of
    /// counting uses.
    #[test]
    fn hash_consing_returns_the_same_id() {
        let mut a = Arena::new();
        let [x, y, ..] = leaves(&mut a);
        assert_eq!(a.q(0), x);
        assert_eq!(a.num(2.5), a.num(2.5));
        let build = |a: &mut Arena| {
            let s = a.add2(x, y);
            let c = a.func(Func::Sin, s);
            let t = a.mul(&[c, x]);
            a.pow(t, -2)
        };
        let e1 = build(&mut a);
        let n = a.len();
        let e2 = build(&mut a);
        assert_eq!(e1, e2);
        assert_eq!(a.len(), n, "rebuilding an existing expression adds no node");
        assert_ne!(a.q(1), a.qd(1), "q[1] and q̇[1] are different leaves");
        assert_ne!(a.param(0), a.input(0));
    }

    /// `-0.0` is normalised to `+0.0`, so that there is one zero node and `is_zero` and the
    /// `x·0 → 0` rule see it.
    #[test]
    fn negative_zero_is_normalised() {
        let mut a = Arena::new();
        let z = a.zero();
        assert_eq!(a.num(-0.0), z);
        let nz = a.num(-0.0);
        assert!(konst(&a, nz).is_sign_positive());
        assert!(a.is_zero(z));
        let one = a.one();
        assert!(!a.is_zero(one));
        let m = a.neg(z);
        assert_eq!(m, z, "-(0) folds to the one zero node");
        let x = a.q(0);
        assert_eq!(a.as_const(x), None);
    }

    /// `x + 0 → x`, `0 + x → x`, the empty sum is 0 and a one-term sum is the term.
    #[test]
    fn additive_identity_and_trivial_sums() {
        let mut a = Arena::new();
        let [x, ..] = leaves(&mut a);
        let z = a.zero();
        assert_eq!(a.add2(x, z), x);
        assert_eq!(a.add2(z, x), x);
        assert_eq!(a.add(&[]), z);
        assert_eq!(a.add(&[x]), x);
        assert_eq!(a.add(&[z, z]), z);
    }

    /// `x·1 → x`, `x·0 → 0` (for any non-constant `x`, also a compound one), the empty product
    /// is 1 and a one-factor product is the factor.
    #[test]
    fn multiplicative_identity_zero_and_trivial_products() {
        let mut a = Arena::new();
        let [x, y, ..] = leaves(&mut a);
        let (z, one) = (a.zero(), a.one());
        assert_eq!(a.mul2(x, one), x);
        assert_eq!(a.mul2(one, x), x);
        assert_eq!(a.mul2(x, z), z);
        let s = a.add2(x, y);
        let f = a.func(Func::Exp, s);
        assert_eq!(a.mul(&[f, y, z]), z);
        assert_eq!(a.mul(&[]), one);
        assert_eq!(a.mul(&[x]), x);
        let half = a.num(0.5);
        let two = a.num(2.0);
        assert_eq!(
            a.mul(&[half, x, two]),
            x,
            "constants multiply to 1 and vanish"
        );
    }

    /// Constant folding: constants of a sum are added into one constant and those of a product
    /// multiplied into one, placed first; constant-only sums, products, powers, functions and
    /// table lookups fold to a constant.
    #[test]
    fn constants_fold() {
        let mut a = Arena::new();
        let [x, ..] = leaves(&mut a);
        let (c2, c3) = (a.num(2.0), a.num(3.0));
        let s = a.add(&[c2, x, c3]);
        let c5 = a.num(5.0);
        assert_eq!(a.node(s), &Node::Add(vec![c5, x].into()));
        let p = a.mul(&[c2, x, c3]);
        let c6 = a.num(6.0);
        assert_eq!(a.node(p), &Node::Mul(vec![c6, x].into()));
        assert_eq!(a.add2(c2, c3), c5);
        assert_eq!(a.mul2(c2, c3), c6);
        let e = a.sub(c2, c3);
        assert_eq!(konst(&a, e), -1.0);
        let e = a.div(c3, c2);
        assert_eq!(konst(&a, e), 1.5);
        let e = a.pow(c2, 3);
        assert_eq!(konst(&a, e), 8.0);
        let e = a.pow(c2, -2);
        assert_eq!(konst(&a, e), 0.25);
        for f in [
            Func::Sin,
            Func::Exp,
            Func::Atan,
            Func::Sign,
            Func::Step,
            Func::Abs,
        ] {
            let e = a.func(f, c3);
            assert_eq!(konst(&a, e), f.apply(3.0), "{f:?}(3)");
        }
        let t = a.add_table(Table {
            x: vec![0.0, 1.0, 4.0],
            y: vec![0.0, 2.0, 5.0],
        });
        let e = a.table(t, c2);
        assert_eq!(konst(&a, e), 3.0);
        let e = a.table_slope(t, c2);
        assert_eq!(konst(&a, e), 1.0);
        let e = a.table(t, x);
        assert_eq!(a.node(e), &Node::Table { table: 0, arg: x });
    }

    /// Nested sums and products are flattened into one n-ary node.
    #[test]
    fn sums_and_products_are_flattened() {
        let mut a = Arena::new();
        let [x, y, w, ..] = leaves(&mut a);
        let yw = a.add2(y, w);
        let s = a.add2(x, yw);
        assert_eq!(a.node(s), &Node::Add(vec![x, y, w].into()));
        assert_eq!(a.add(&[x, y, w]), s);
        let yw = a.mul2(y, w);
        let p = a.mul2(yw, x);
        assert_eq!(a.node(p), &Node::Mul(vec![x, y, w].into()));
        assert_eq!(a.mul(&[x, y, w]), p);
    }

    /// Operands of sums and products are sorted (by node id), so every order of the same
    /// operands gives the same node.
    #[test]
    fn commutative_operands_are_canonically_ordered() {
        let mut a = Arena::new();
        let [x, y, w, ..] = leaves(&mut a);
        let perms = [
            [x, y, w],
            [x, w, y],
            [y, x, w],
            [y, w, x],
            [w, x, y],
            [w, y, x],
        ];
        let s = a.add(&perms[0]);
        let p = a.mul(&perms[0]);
        for o in &perms {
            assert_eq!(a.add(o), s, "sum of {o:?}");
            assert_eq!(a.mul(o), p, "product of {o:?}");
        }
        match a.node(s) {
            Node::Add(ts) => assert!(ts.windows(2).all(|w| w[0] < w[1])),
            n => panic!("{n:?}"),
        }
        let (two, sin_x) = (a.num(2.0), a.func(Func::Sin, x));
        let e1 = a.mul(&[sin_x, two, y]);
        let e2 = a.mul(&[y, sin_x, two]);
        assert_eq!(e1, e2);
        assert_eq!(a.node(e1), &Node::Mul(vec![two, y, sin_x].into()));
    }

    /// Like terms combine by adding their constant coefficients: `x + x → 2x`,
    /// `2x + 3x → 5x`, `x − x → 0`, `2xy + 3yx → 5xy`, `x + y − x → y`; a coefficient that sums
    /// to 1 leaves the bare term.
    #[test]
    fn like_terms_combine() {
        let mut a = Arena::new();
        let [x, y, ..] = leaves(&mut a);
        let (c2, c3, c5) = (a.num(2.0), a.num(3.0), a.num(5.0));
        let xx = a.add2(x, x);
        assert_eq!(a.node(xx), &Node::Mul(vec![c2, x].into()));
        let (t2, t3) = (a.mul2(c2, x), a.mul2(c3, x));
        let s = a.add2(t2, t3);
        assert_eq!(s, a.mul2(c5, x));
        assert_eq!(a.sub(x, x), a.zero());
        let (p, q) = (a.mul(&[c2, x, y]), a.mul(&[y, c3, x]));
        let s = a.add2(p, q);
        assert_eq!(a.node(s), &Node::Mul(vec![c5, x, y].into()));
        let s = a.add(&[x, y]);
        assert_eq!(a.sub(s, x), y);
        let m = a.neg(x);
        let s = a.add(&[t2, m]);
        assert_eq!(s, x, "2x − x is x, without a coefficient");
    }

    /// Equal bases in a product combine their integer exponents: `x·x → x²`, `x²·x → x³`,
    /// `x·x⁻¹ → 1`, `x/x → 1`, `x²/x → x`.
    #[test]
    fn powers_of_equal_bases_combine() {
        let mut a = Arena::new();
        let [x, y, ..] = leaves(&mut a);
        let xx = a.mul2(x, x);
        assert_eq!(a.node(xx), &Node::Pow(x, 2));
        let x3 = a.mul2(xx, x);
        assert_eq!(a.node(x3), &Node::Pow(x, 3));
        let ix = a.pow(x, -1);
        assert_eq!(a.mul2(x, ix), a.one());
        assert_eq!(a.div(x, x), a.one());
        assert_eq!(a.div(xx, x), x);
        let xy = a.mul2(x, y);
        let e = a.div(xy, y);
        assert_eq!(e, x);
        let s = a.add2(x, y);
        let ss = a.mul2(s, s);
        assert_eq!(
            a.node(ss),
            &Node::Pow(s, 2),
            "a sum is a base like any other"
        );
    }

    /// Integer powers: `x⁰ → 1`, `x¹ → x`, `(xᵐ)ⁿ → xᵐⁿ`, `(x·y)ⁿ → xⁿ·yⁿ`,
    /// `(2x)² → 4x²`, and a power of a leaf or sum is a `Pow` node.
    #[test]
    fn integer_power_rules() {
        let mut a = Arena::new();
        let [x, y, ..] = leaves(&mut a);
        assert_eq!(a.pow(x, 0), a.one());
        assert_eq!(a.pow(x, 1), x);
        let x2 = a.pow(x, 2);
        assert_eq!(a.node(x2), &Node::Pow(x, 2));
        let x6 = a.pow(x2, 3);
        assert_eq!(a.node(x6), &Node::Pow(x, 6));
        let back = a.pow(x6, -1);
        assert_eq!(a.node(back), &Node::Pow(x, -6));
        let xy = a.mul2(x, y);
        let e = a.pow(xy, 2);
        let (y2, four) = (a.pow(y, 2), a.num(4.0));
        assert_eq!(e, a.mul2(x2, y2));
        let two = a.num(2.0);
        let tx = a.mul2(two, x);
        let e = a.pow(tx, 2);
        assert_eq!(a.node(e), &Node::Mul(vec![four, x2].into()));
        let inv = a.pow(tx, -1);
        let (half, ix) = (a.num(0.5), a.pow(x, -1));
        assert_eq!(a.node(inv), &Node::Mul(vec![half, ix].into()));
    }

    /// Negation is multiplication by −1: `−x` is `(−1)·x`, `−(−x) → x`, `−3 → −3` folded,
    /// `−(x + y) → (−x) + (−y)` (the constant distributes over the sum) and
    /// `a − b = a + (−b)`.
    #[test]
    fn negation_rules() {
        let mut a = Arena::new();
        let [x, y, ..] = leaves(&mut a);
        let m1 = a.num(-1.0);
        let nx = a.neg(x);
        assert_eq!(a.node(nx), &Node::Mul(vec![m1, x].into()));
        assert_eq!(a.neg(nx), x);
        let s = a.add2(x, y);
        let ns = a.neg(s);
        assert_eq!(a.neg(ns), s);
        let c3 = a.num(3.0);
        assert_eq!(a.neg(c3), a.num(-3.0));
        let ny = a.neg(y);
        assert_eq!(ns, a.add2(nx, ny));
        assert_eq!(a.sub(x, y), a.add2(x, ny));
    }

    /// A constant factor of a single sum is distributed over it, so `2·(x + y)` and `2x + 2y`
    /// are one node; a product with further non-constant factors is left alone.
    #[test]
    fn constant_distributes_over_a_single_sum() {
        let mut a = Arena::new();
        let [x, y, w, ..] = leaves(&mut a);
        let two = a.num(2.0);
        let s = a.add2(x, y);
        let d = a.mul2(two, s);
        let (tx, ty) = (a.mul2(two, x), a.mul2(two, y));
        assert_eq!(d, a.add2(tx, ty));
        assert!(matches!(a.node(d), Node::Add(_)));
        let one = a.one();
        let s1 = a.add2(one, x);
        let d1 = a.mul2(two, s1);
        assert_eq!(d1, a.add2(two, tx), "2·(1 + x) = 2 + 2x");
        let e = a.mul(&[two, w, s]);
        assert_eq!(a.node(e), &Node::Mul(vec![two, w, s].into()));
    }

    /// `select(c, a, a) → a`, a constant condition picks its branch (`> 0` the first, `0` and
    /// negative the second), otherwise a `Select` node; `max`/`min` are selects on the
    /// difference and therefore fold for constants and for equal operands.
    #[test]
    fn select_max_min_rules() {
        let mut a = Arena::new();
        let [x, y, w, ..] = leaves(&mut a);
        assert_eq!(a.select(w, x, x), x);
        let (pos, z, neg) = (a.num(0.5), a.zero(), a.num(-2.0));
        assert_eq!(a.select(pos, x, y), x);
        assert_eq!(a.select(z, x, y), y);
        assert_eq!(a.select(neg, x, y), y);
        let s = a.select(w, x, y);
        assert_eq!(a.node(s), &Node::Select(w, x, y));
        assert_eq!(a.max(pos, neg), pos);
        assert_eq!(a.min(pos, neg), neg);
        assert_eq!(a.max(x, x), x);
        assert_eq!(a.min(y, y), y);
        let m = a.max(x, y);
        let d = a.sub(x, y);
        assert_eq!(a.node(m), &Node::Select(d, x, y));
    }

    /// Substitution rebuilds through the simplifying constructors: substituting constants or
    /// expressions for leaves re-simplifies (`x + y·w` with `w := 0` is `x`, `x²` with `x := 3`
    /// is 9, `x + y` with `y := −x` is 0), and unchanged leaves keep their ids.
    #[test]
    fn substitution_resimplifies() {
        let mut a = Arena::new();
        let [x, y, w, ..] = leaves(&mut a);
        let yw = a.mul2(y, w);
        let e = a.add2(x, yw);
        let mut cache = HashMap::new();
        let r = a.substitute(e, &|n| (*n == Node::Qd(0)).then_some(0.0), &mut cache);
        assert_eq!(r, x);
        let x2 = a.pow(x, 2);
        let r = a.substitute(
            x2,
            &|n| (*n == Node::Q(0)).then_some(3.0),
            &mut HashMap::new(),
        );
        assert_eq!(konst(&a, r), 9.0);
        let s = a.add2(x, y);
        let r = a.substitute_with(
            s,
            &mut |a: &mut Arena, n: &Node| {
                (*n == Node::Q(1)).then(|| {
                    let x = a.q(0);
                    a.neg(x)
                })
            },
            &mut HashMap::new(),
        );
        assert!(a.is_zero(r));
        let r = a.substitute(e, &|_| None, &mut HashMap::new());
        assert_eq!(r, e);
    }

    // ---- value preservation --------------------------------------------------------------

    /// A test-side expression tree, built with plain operations and evaluated directly.
    #[derive(Debug, Clone)]
    enum T {
        Leaf(usize),
        Const(f64),
        Add(Vec<T>),
        Mul(Vec<T>),
        Neg(Box<T>),
        Sub(Box<T>, Box<T>),
        Div(Box<T>, Box<T>),
        Pow(Box<T>, i32),
        Func(Func, Box<T>),
        Select(Box<T>, Box<T>, Box<T>),
        Max(Box<T>, Box<T>),
        Min(Box<T>, Box<T>),
        /// The same sub-tree used twice: `e + e`, `e − e`, `e·e`, `e / e` (like terms, exact
        /// cancellation and power combination of compound expressions).
        Twice(u8, Box<T>),
    }

    /// Build a tree in the arena with the simplifying constructors.
    fn build(a: &mut Arena, t: &T) -> ExprId {
        match t {
            T::Leaf(i) => leaves(a)[*i],
            T::Const(c) => a.num(*c),
            T::Add(ts) => {
                let v: Vec<ExprId> = ts.iter().map(|t| build(a, t)).collect();
                a.add(&v)
            }
            T::Mul(ts) => {
                let v: Vec<ExprId> = ts.iter().map(|t| build(a, t)).collect();
                a.mul(&v)
            }
            T::Neg(x) => {
                let x = build(a, x);
                a.neg(x)
            }
            T::Sub(x, y) => {
                let (x, y) = (build(a, x), build(a, y));
                a.sub(x, y)
            }
            T::Div(x, y) => {
                let (x, y) = (build(a, x), build(a, y));
                a.div(x, y)
            }
            T::Pow(x, n) => {
                let x = build(a, x);
                a.pow(x, *n)
            }
            T::Func(f, x) => {
                let x = build(a, x);
                a.func(*f, x)
            }
            T::Select(c, x, y) => {
                let (c, x, y) = (build(a, c), build(a, x), build(a, y));
                a.select(c, x, y)
            }
            T::Max(x, y) => {
                let (x, y) = (build(a, x), build(a, y));
                a.max(x, y)
            }
            T::Min(x, y) => {
                let (x, y) = (build(a, x), build(a, y));
                a.min(x, y)
            }
            T::Twice(op, x) => {
                let x = build(a, x);
                match op {
                    0 => a.add2(x, x),
                    1 => a.sub(x, x),
                    2 => a.mul2(x, x),
                    _ => a.div(x, x),
                }
            }
        }
    }

    /// A value with a first-order bound on its rounding error, in units of `ε`:
    /// `|computed − exact| ≲ ε·err`, also for any re-association of sums and distribution of
    /// constant factors (sums are charged with the magnitudes `mag` of their terms, not with
    /// their possibly cancelled value).
    #[derive(Debug, Clone, Copy)]
    struct V {
        val: f64,
        err: f64,
        mag: f64,
    }

    impl V {
        fn exact(val: f64) -> V {
            V {
                val,
                err: 0.0,
                mag: val.abs(),
            }
        }
    }

    /// Why the reference declined a case: a non-finite value (outside the simplifier's
    /// promise, e.g. `x·0 → 0` at `x = ∞`) or a discontinuity within rounding of its switch.
    struct Skip;

    fn d_func(f: Func, x: f64, y: f64) -> f64 {
        match f {
            Func::Sin => x.cos().abs(),
            Func::Cos => x.sin().abs(),
            Func::Tan => 1.0 / (x.cos() * x.cos()),
            Func::Exp => y,
            Func::Ln => 1.0 / x.abs(),
            Func::Sqrt => 0.5 / y,
            Func::Abs => 1.0,
            Func::Tanh => 1.0 - y * y,
            Func::Atan => 1.0 / (1.0 + x * x),
            Func::Sign | Func::Step => 0.0,
        }
    }

    /// Tolerance of the comparisons: `1e-12·(|v| + err)`, i.e. 1e-12 relative for a
    /// well-conditioned value, widened by the rounding-error bound (which is ~4500 times
    /// smaller) where cancellation or an ill-conditioned function makes the value itself
    /// inaccurate in floating point.
    fn tol(v: &V) -> f64 {
        1e-12 * (v.val.abs() + v.err)
    }

    /// A discontinuous choice on `c` is ambiguous when `c` lies within the tolerance of 0.
    fn ambiguous(c: &V) -> bool {
        c.val.abs() <= tol(c) && c.err > 0.0
    }

    /// The reference: direct evaluation of the test tree in plain floating point, with the
    /// operations' own semantics (independent of the arena and of the crate's evaluator).
    fn reference(t: &T, x: &[f64; 5]) -> Result<V, Skip> {
        let r = match t {
            T::Leaf(i) => V::exact(x[*i]),
            T::Const(c) => V::exact(*c),
            T::Add(ts) => {
                let vs = ts
                    .iter()
                    .map(|t| reference(t, x))
                    .collect::<Result<Vec<_>, _>>()?;
                let val = vs.iter().fold(0.0, |s, v| s + v.val);
                let mag: f64 = vs.iter().map(|v| v.mag).sum();
                let err = vs.iter().map(|v| v.err).sum::<f64>() + vs.len() as f64 * mag;
                V { val, err, mag }
            }
            T::Mul(ts) => {
                let vs = ts
                    .iter()
                    .map(|t| reference(t, x))
                    .collect::<Result<Vec<_>, _>>()?;
                let val = vs.iter().fold(1.0, |s, v| s * v.val);
                let mag: f64 = vs.iter().map(|v| v.mag).product();
                let mut err = vs.len() as f64 * mag;
                for (i, v) in vs.iter().enumerate() {
                    let others: f64 = vs
                        .iter()
                        .enumerate()
                        .filter(|&(j, _)| j != i)
                        .map(|(_, w)| w.mag)
                        .product();
                    err += v.err * others;
                }
                V { val, err, mag }
            }
            T::Neg(a) => {
                let a = reference(a, x)?;
                V { val: -a.val, ..a }
            }
            T::Sub(a, b) => {
                let (a, b) = (reference(a, x)?, reference(b, x)?);
                let mag = a.mag + b.mag;
                V {
                    val: a.val - b.val,
                    err: a.err + b.err + 2.0 * mag,
                    mag,
                }
            }
            T::Div(a, b) => {
                let (a, b) = (reference(a, x)?, reference(b, x)?);
                let val = a.val / b.val;
                let ib = 1.0 / b.val.abs();
                V {
                    val,
                    err: a.err * ib + a.mag * b.err * ib * ib + 2.0 * a.mag * ib,
                    mag: a.mag * ib,
                }
            }
            T::Pow(a, n) => {
                let a = reference(a, x)?;
                let val = a.val.powi(*n);
                let k = n.unsigned_abs() as f64;
                if *n >= 0 {
                    let mag = a.mag.powi(*n);
                    V {
                        val,
                        err: k * a.mag.powi(n - 1) * a.err + (k + 1.0) * mag,
                        mag,
                    }
                } else {
                    V {
                        val,
                        err: k * (val / a.val).abs() * a.err + (k + 1.0) * val.abs(),
                        mag: val.abs(),
                    }
                }
            }
            T::Func(f, a) => {
                let a = reference(a, x)?;
                if matches!(f, Func::Sign | Func::Step) && ambiguous(&a) {
                    return Err(Skip);
                }
                let val = f.apply(a.val);
                V {
                    val,
                    err: d_func(*f, a.val, val) * a.err + 2.0 * val.abs(),
                    mag: val.abs(),
                }
            }
            T::Select(c, a, b) => {
                let c = reference(c, x)?;
                choose(&c, a, b, x)?
            }
            T::Max(a, b) | T::Min(a, b) => {
                let (va, vb) = (reference(a, x)?, reference(b, x)?);
                let mag = va.mag + vb.mag;
                let d = if matches!(t, T::Max(..)) {
                    va.val - vb.val
                } else {
                    vb.val - va.val
                };
                let d = V {
                    val: d,
                    err: va.err + vb.err + 2.0 * mag,
                    mag,
                };
                choose(&d, a, b, x)?
            }
            // `e − e` and `e / e` of one evaluated value are the point of this variant: the
            // reference must compute them in floating point, not know them to be 0 and 1.
            #[allow(clippy::eq_op)]
            T::Twice(op, a) => {
                let v = reference(a, x)?;
                match op {
                    0 => V {
                        val: v.val + v.val,
                        err: 2.0 * v.err + 2.0 * v.mag,
                        mag: 2.0 * v.mag,
                    },
                    1 => V {
                        val: v.val - v.val,
                        err: 2.0 * v.err + 2.0 * v.mag,
                        mag: 2.0 * v.mag,
                    },
                    2 => V {
                        val: v.val * v.val,
                        err: 2.0 * v.err * v.mag + 2.0 * v.mag * v.mag,
                        mag: v.mag * v.mag,
                    },
                    _ => {
                        let ib = 1.0 / v.val.abs();
                        V {
                            val: v.val / v.val,
                            err: 2.0 * v.err * ib + 2.0 * v.mag * ib,
                            mag: v.mag * ib,
                        }
                    }
                }
            }
        };
        if r.val.is_finite() && r.err.is_finite() && r.mag.is_finite() && r.err < 1e200 {
            Ok(r)
        } else {
            Err(Skip)
        }
    }

    /// `if c > 0 { a } else { b }`; when `c` is within rounding of 0 both branches must agree.
    fn choose(c: &V, a: &T, b: &T, x: &[f64; 5]) -> Result<V, Skip> {
        if ambiguous(c) {
            let (va, vb) = (reference(a, x)?, reference(b, x)?);
            return if va.val == vb.val {
                Ok(V {
                    err: va.err.max(vb.err),
                    mag: va.mag.max(vb.mag),
                    ..va
                })
            } else {
                Err(Skip)
            };
        }
        reference(if c.val > 0.0 { a } else { b }, x)
    }

    /// The crate's evaluator (the interpreter's tape) on a program holding only the arena.
    fn eval_dag(arena: &Arena, id: ExprId, x: &[f64; 5]) -> f64 {
        let prog = Program {
            name: "t".into(),
            doc: String::new(),
            arena: arena.clone(),
            params: vec![],
            inputs: vec![],
            bodies: vec![],
            dofs: vec![],
            externals: vec![],
            n_slots: 0,
            mass: vec![],
            forces: vec![],
            dfdq: vec![],
            dfdqd: vec![],
            steady: vec![],
            steady_jac: vec![],
            checks: vec![],
            breakaways: Vec::new(),
        };
        let env = Env {
            q: &x[0..2],
            qd: &x[2..3],
            p: &x[3..4],
            u: &x[4..5],
        };
        let mut out = [0.0];
        Tape::new(&prog, &[id])
            .eval(
                &prog,
                &env,
                &mut |_, _, _, _| Err("no external blocks".into()),
                &mut out,
            )
            .unwrap();
        out[0]
    }

    fn tree() -> impl Strategy<Value = T> {
        let consts = vec![0.0, 1.0, -1.0, 2.0, 0.5, -3.0, 0.1];
        let funcs = vec![
            Func::Sin,
            Func::Cos,
            Func::Tan,
            Func::Exp,
            Func::Ln,
            Func::Sqrt,
            Func::Abs,
            Func::Tanh,
            Func::Atan,
            Func::Sign,
            Func::Step,
        ];
        let leaf = prop_oneof![
            3 => (0usize..5).prop_map(T::Leaf),
            1 => prop::sample::select(consts).prop_map(T::Const),
        ];
        leaf.prop_recursive(4, 24, 3, move |inner| {
            let b = inner.clone().prop_map(Box::new);
            prop_oneof![
                2 => prop::collection::vec(inner.clone(), 1..=3).prop_map(T::Add),
                2 => prop::collection::vec(inner.clone(), 1..=3).prop_map(T::Mul),
                1 => b.clone().prop_map(T::Neg),
                1 => (b.clone(), b.clone()).prop_map(|(x, y)| T::Sub(x, y)),
                1 => (b.clone(), b.clone()).prop_map(|(x, y)| T::Div(x, y)),
                1 => (b.clone(), -3i32..=3).prop_map(|(x, n)| T::Pow(x, n)),
                1 => (prop::sample::select(funcs.clone()), b.clone())
                    .prop_map(|(f, x)| T::Func(f, x)),
                1 => (b.clone(), b.clone(), b.clone()).prop_map(|(c, x, y)| T::Select(c, x, y)),
                1 => (b.clone(), b.clone()).prop_map(|(x, y)| T::Max(x, y)),
                1 => (b.clone(), b.clone()).prop_map(|(x, y)| T::Min(x, y)),
                2 => (0u8..4, b.clone()).prop_map(|(op, x)| T::Twice(op, x)),
            ]
        })
    }

    /// Leaf values with magnitudes in [0.3, 3] and random signs.
    fn leaf_values() -> impl Strategy<Value = [f64; 5]> {
        prop::array::uniform5(
            (0.3f64..3.0, any::<bool>()).prop_map(|(m, s)| if s { m } else { -m }),
        )
    }

    /// Simplification never changes the value: random trees of up to depth 4 over the five
    /// leaves and small constants (including 0 and ±1, so the identity rules fire), with every
    /// constructor, and repeated sub-trees (so like terms, cancellation and power combination
    /// fire on compound expressions) are built with the simplifying constructors and evaluated
    /// by the crate's evaluator at four random leaf points; each value must equal the direct
    /// evaluation of the unsimplified tree to `1e-12·(|v| + err)` (see [`tol`]: 1e-12 relative
    /// unless cancellation makes the value inexact in floating point). Points where the reference
    /// is not finite (`ln`/`sqrt` of a negative number, overflow, `0·∞`) or sits on a
    /// discontinuity within rounding are skipped, and at least 2/3 of all points must have been
    /// compared, so the property cannot pass vacuously. Building the same tree twice must also
    /// give the same node (construction is deterministic, i.e. hash-consing holds for whole
    /// expressions).
    #[test]
    fn simplification_preserves_value() {
        let compared = std::cell::Cell::new(0usize);
        let total = std::cell::Cell::new(0usize);
        let mut runner = TestRunner::new(Config {
            cases: 2000,
            ..Config::default()
        });
        let strategy = (tree(), prop::collection::vec(leaf_values(), 4));
        let result = runner.run(&strategy, |(t, points)| {
            let mut a = Arena::new();
            let id = build(&mut a, &t);
            prop_assert_eq!(build(&mut a, &t), id, "rebuilding gives another node");
            for x in &points {
                total.set(total.get() + 1);
                let Ok(r) = reference(&t, x) else { continue };
                let s = eval_dag(&a, id, x);
                if (s - r.val).abs() > tol(&r) {
                    return Err(TestCaseError::fail(format!(
                        "at leaves {x:?}: simplified {s:e} ({}), reference {:e} \
                         (error bound {:e}·ε)",
                        a.display(id, &|n| format!("{n:?}")),
                        r.val,
                        r.err
                    )));
                }
                compared.set(compared.get() + 1);
            }
            Ok(())
        });
        if let Err(e) = result {
            panic!("{e}");
        }
        assert!(
            3 * compared.get() >= 2 * total.get(),
            "only {} of {} points compared",
            compared.get(),
            total.get()
        );
    }
}
