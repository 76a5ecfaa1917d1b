//! Symbolic differentiation.
//!
//! Rules are the textbook ones; external blocks contribute through the chain rule with their
//! supplied Jacobians: `∂ ext_k / ∂v = Σ_j J_kj · ∂ arg_j / ∂v`. Second derivatives of external
//! outputs are not available; asking for one is reported as an error by the caller.

use super::expr::{Arena, ExprId, Func, Node};
use std::collections::HashMap;
use std::rc::Rc;

/// Variable of differentiation. The order (all `Q`, then all `Qd`, then all `Input`, each by
/// index) is the order of [`Diff::vars`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Var {
    /// `q[i]`
    Q(u32),
    /// `q̇[i]`
    Qd(u32),
    /// `u[i]`
    Input(u32),
}

/// A differentiation context with memoisation and access to external-call arguments.
///
/// It also knows which variables each expression depends on ([`Diff::vars`]): a derivative with
/// respect to a variable the expression does not contain is zero without a walk, and callers
/// differentiate only with respect to the variables an expression contains. This keeps the
/// Jacobians of a model with `n` DOFs linear in its size rather than `n` walks of every
/// expression (a 1,000-case `for` loop once took 37 s to compile for that reason).
pub struct Diff<'a> {
    /// Arguments of each external call (`args[call][j]`).
    pub ext_args: &'a [Vec<ExprId>],
    memo: HashMap<(ExprId, Var), ExprId>,
    support: HashMap<ExprId, Rc<[Var]>>,
    /// Set when a second derivative of an external output was requested.
    pub needs_second_derivative: bool,
}

impl<'a> Diff<'a> {
    /// New context.
    pub fn new(ext_args: &'a [Vec<ExprId>]) -> Self {
        Self {
            ext_args,
            memo: HashMap::new(),
            support: HashMap::new(),
            needs_second_derivative: false,
        }
    }

    /// The variables `id` depends on (through external calls' arguments too), sorted and
    /// without repeats; memoised per node.
    pub fn vars(&mut self, a: &Arena, id: ExprId) -> Rc<[Var]> {
        if let Some(v) = self.support.get(&id) {
            return Rc::clone(v);
        }
        let own = match a.node(id) {
            Node::Q(i) => Some(Var::Q(*i)),
            Node::Qd(i) => Some(Var::Qd(*i)),
            Node::Input(i) => Some(Var::Input(*i)),
            _ => None,
        };
        let children = match a.node(id) {
            Node::Ext { call, .. } | Node::ExtJac { call, .. } => {
                self.ext_args[*call as usize].clone()
            }
            _ => a.children(id),
        };
        let r: Rc<[Var]> = match (own, children.len()) {
            (Some(v), _) => Rc::from(vec![v]),
            (None, 0) => Rc::from(Vec::new()),
            (None, 1) => self.vars(a, children[0]),
            _ => {
                let mut all: Vec<Var> = Vec::new();
                for c in children {
                    all.extend(self.vars(a, c).iter().copied());
                }
                all.sort_unstable();
                all.dedup();
                Rc::from(all)
            }
        };
        self.support.insert(id, Rc::clone(&r));
        r
    }

    /// `true` when `id` depends on `v`.
    pub fn depends(&mut self, a: &Arena, id: ExprId, v: Var) -> bool {
        self.vars(a, id).binary_search(&v).is_ok()
    }

    /// `∂ id / ∂ v`.
    pub fn d(&mut self, a: &mut Arena, id: ExprId, v: Var) -> ExprId {
        if let Some(&r) = self.memo.get(&(id, v)) {
            return r;
        }
        if !self.depends(a, id, v) {
            return a.zero();
        }
        let node = a.node(id).clone();
        let r = match node {
            Node::Const(_) | Node::Param(_) => a.zero(),
            Node::Q(i) => {
                if v == Var::Q(i) {
                    a.one()
                } else {
                    a.zero()
                }
            }
            Node::Qd(i) => {
                if v == Var::Qd(i) {
                    a.one()
                } else {
                    a.zero()
                }
            }
            Node::Input(i) => {
                if v == Var::Input(i) {
                    a.one()
                } else {
                    a.zero()
                }
            }
            Node::Add(ts) => {
                let ds: Vec<ExprId> = ts.iter().map(|&t| self.d(a, t, v)).collect();
                a.add(&ds)
            }
            Node::Mul(fs) => {
                let mut terms = Vec::new();
                for k in 0..fs.len() {
                    let dk = self.d(a, fs[k], v);
                    if a.is_zero(dk) {
                        continue;
                    }
                    let mut f: Vec<ExprId> = fs
                        .iter()
                        .enumerate()
                        .filter(|&(j, _)| j != k)
                        .map(|(_, &x)| x)
                        .collect();
                    f.push(dk);
                    terms.push(a.mul(&f));
                }
                a.add(&terms)
            }
            Node::Pow(b, n) => {
                let db = self.d(a, b, v);
                if a.is_zero(db) {
                    a.zero()
                } else {
                    let c = a.num(n as f64);
                    let p = a.pow(b, n - 1);
                    a.mul(&[c, p, db])
                }
            }
            Node::Func(f, x) => {
                let dx = self.d(a, x, v);
                if a.is_zero(dx) {
                    a.zero()
                } else {
                    let outer = match f {
                        Func::Sin => a.func(Func::Cos, x),
                        Func::Cos => {
                            let s = a.func(Func::Sin, x);
                            a.neg(s)
                        }
                        Func::Tan => {
                            let c = a.func(Func::Cos, x);
                            a.pow(c, -2)
                        }
                        Func::Exp => id,
                        Func::Ln => a.pow(x, -1),
                        Func::Sqrt => {
                            let h = a.num(0.5);
                            let ir = a.pow(id, -1);
                            a.mul(&[h, ir])
                        }
                        Func::Abs => a.func(Func::Sign, x),
                        Func::Tanh => {
                            let t2 = a.pow(id, 2);
                            let one = a.one();
                            a.sub(one, t2)
                        }
                        Func::Atan => {
                            let x2 = a.pow(x, 2);
                            let one = a.one();
                            let s = a.add2(one, x2);
                            a.pow(s, -1)
                        }
                        Func::Sign | Func::Step => a.zero(),
                    };
                    a.mul(&[outer, dx])
                }
            }
            Node::Select(c, x, y) => {
                let dx = self.d(a, x, v);
                let dy = self.d(a, y, v);
                a.select(c, dx, dy)
            }
            Node::Table { table, arg } => {
                let darg = self.d(a, arg, v);
                if a.is_zero(darg) {
                    a.zero()
                } else {
                    let s = a.table_slope(table as usize, arg);
                    a.mul(&[s, darg])
                }
            }
            // The slope of a piecewise-linear table is piecewise constant.
            Node::TableSlope { .. } => a.zero(),
            Node::Ext { call, out } => {
                let args = self.ext_args[call as usize].clone();
                let mut terms = Vec::new();
                for (j, &arg) in args.iter().enumerate() {
                    let dj = self.d(a, arg, v);
                    if a.is_zero(dj) {
                        continue;
                    }
                    let jac = a.ext_jac(call as usize, out as usize, j);
                    terms.push(a.mul(&[jac, dj]));
                }
                a.add(&terms)
            }
            Node::ExtJac { call, .. } => {
                // Zero only if no argument depends on v.
                let args = self.ext_args[call as usize].clone();
                let depends = args.iter().any(|&arg| {
                    let dj = self.d(a, arg, v);
                    !a.is_zero(dj)
                });
                if depends {
                    self.needs_second_derivative = true;
                }
                a.zero()
            }
        };
        self.memo.insert((id, v), r);
        r
    }
}
