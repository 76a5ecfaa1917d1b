//! The reference interpreter of the IR. It evaluates any output set of a [`Program`] directly
//! from the expression DAG; the CLI uses it to run model files without recompiling, and tests use
//! it as the obviously-right evaluator that the generated code must match.

use crate::cse::Schedule;
use crate::program::Program;
use crate::sym::{ExprId, Node};

/// Values of the leaves.
#[derive(Debug, Clone, Copy)]
pub struct Env<'a> {
    /// Parameters (SI).
    pub p: &'a [f64],
    /// Coordinates.
    pub q: &'a [f64],
    /// Velocities.
    pub qd: &'a [f64],
    /// Inputs.
    pub u: &'a [f64],
}

/// Callback for external blocks: `(slot, args, outputs, jacobian)`; the Jacobian is row-major
/// `n_outputs × n_args`. An error string is passed through.
pub type ExtFn<'a> =
    dyn FnMut(usize, &[f64], &mut [f64], Option<&mut [f64]>) -> Result<(), String> + 'a;

/// A prepared evaluation of an output set.
#[derive(Debug, Clone)]
pub struct Tape {
    sched: Schedule,
    pos: Vec<u32>,
}

impl Tape {
    /// Prepare the evaluation of `outputs`.
    pub fn new(prog: &Program, outputs: &[ExprId]) -> Tape {
        let sched = Schedule::new(&prog.arena, &prog.externals, outputs);
        let mut pos = vec![u32::MAX; prog.arena.len()];
        for (k, id) in sched.order.iter().enumerate() {
            pos[id.0 as usize] = k as u32;
        }
        Tape { sched, pos }
    }

    /// Number of outputs.
    pub fn n_outputs(&self) -> usize {
        self.sched.outputs.len()
    }

    /// Evaluate into `out` (length `n_outputs`).
    pub fn eval(
        &self,
        prog: &Program,
        env: &Env,
        ext: &mut ExtFn,
        out: &mut [f64],
    ) -> Result<(), String> {
        let a = &prog.arena;
        let mut vals = vec![0.0f64; self.sched.order.len()];
        let mut ext_y: Vec<Vec<f64>> = vec![Vec::new(); prog.externals.len()];
        let mut ext_j: Vec<Vec<f64>> = vec![Vec::new(); prog.externals.len()];
        let v = |vals: &[f64], id: ExprId| vals[self.pos[id.0 as usize] as usize];
        for (k, &id) in self.sched.order.iter().enumerate() {
            let x = match a.node(id) {
                Node::Const(b) => f64::from_bits(*b),
                Node::Param(i) => env.p[*i as usize],
                Node::Input(i) => env.u[*i as usize],
                Node::Q(i) => env.q[*i as usize],
                Node::Qd(i) => env.qd[*i as usize],
                Node::Add(ts) => ts.iter().map(|&t| v(&vals, t)).sum(),
                Node::Mul(fs) => fs.iter().map(|&f| v(&vals, f)).product(),
                Node::Pow(b, n) => v(&vals, *b).powi(*n),
                Node::Func(f, x) => f.apply(v(&vals, *x)),
                Node::Select(c, x, y) => {
                    if v(&vals, *c) > 0.0 {
                        v(&vals, *x)
                    } else {
                        v(&vals, *y)
                    }
                }
                Node::Table { table, arg } => a.tables[*table as usize].value(v(&vals, *arg)),
                Node::TableSlope { table, arg } => a.tables[*table as usize].slope(v(&vals, *arg)),
                Node::Ext { call, out } | Node::ExtJac { call, out, .. } => {
                    let c = *call as usize;
                    if ext_y[c].is_empty() {
                        let e = &prog.externals[c];
                        let args: Vec<f64> = e.args.iter().map(|&x| v(&vals, x)).collect();
                        let mut y = vec![0.0; e.n_outputs];
                        let mut j = vec![0.0; e.n_outputs * e.args.len()];
                        let want_jac = self.sched.jac_calls.contains(&c);
                        ext(
                            e.slot,
                            &args,
                            &mut y,
                            if want_jac { Some(&mut j) } else { None },
                        )?;
                        ext_y[c] = y;
                        ext_j[c] = j;
                    }
                    match a.node(id) {
                        Node::ExtJac { arg, .. } => {
                            ext_j[c][*out as usize * prog.externals[c].args.len() + *arg as usize]
                        }
                        _ => ext_y[c][*out as usize],
                    }
                }
            };
            vals[k] = x;
        }
        for (o, &id) in out.iter_mut().zip(&self.sched.outputs) {
            *o = v(&vals, id);
        }
        Ok(())
    }
}

/// The tapes of every function a model provides.
#[derive(Debug, Clone)]
pub struct Tapes {
    /// Mass matrix.
    pub mass: Tape,
    /// Forces.
    pub forces: Tape,
    /// Forces, `∂f/∂q`, `∂f/∂q̇` (concatenated).
    pub jacobians: Tape,
    /// Steady residual.
    pub steady: Tape,
    /// Steady residual and Jacobian (concatenated).
    pub steady_jacobian: Tape,
    /// Body positions.
    pub body_x: Tape,
    /// Parameter checks.
    pub checks: Tape,
    /// Arguments of the external calls, slot by slot (concatenated).
    pub external_args: Tape,
    /// Breakaway elements: demand and limit, interleaved.
    pub breakaways: Tape,
}

impl Tapes {
    /// Prepare all tapes of a program.
    pub fn new(p: &Program) -> Tapes {
        let cat = |xs: &[&[ExprId]]| -> Vec<ExprId> {
            xs.iter().flat_map(|x| x.iter().copied()).collect()
        };
        let bx: Vec<ExprId> = p.bodies.iter().map(|b| b.x).collect();
        let ch: Vec<ExprId> = p.checks.iter().map(|c| c.expr).collect();
        Tapes {
            mass: Tape::new(p, &p.mass),
            forces: Tape::new(p, &p.forces),
            jacobians: Tape::new(p, &cat(&[&p.forces, &p.dfdq, &p.dfdqd])),
            steady: Tape::new(p, &p.steady),
            steady_jacobian: Tape::new(p, &cat(&[&p.steady, &p.steady_jac])),
            body_x: Tape::new(p, &bx),
            breakaways: Tape::new(
                p,
                &p.breakaways
                    .iter()
                    .flat_map(|b| [b.demand, b.limit])
                    .collect::<Vec<_>>(),
            ),
            checks: Tape::new(p, &ch),
            external_args: Tape::new(
                p,
                &p.externals[..p.n_slots]
                    .iter()
                    .flat_map(|e| e.args.iter().copied())
                    .collect::<Vec<_>>(),
            ),
        }
    }
}
