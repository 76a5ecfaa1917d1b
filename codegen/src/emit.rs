//! Emission of specialised Rust code for a [`Program`].
//!
//! The generated module contains a serde parameter struct, DOF names and sparsity patterns as
//! constants, and a `Model` type implementing `railcurve_runtime::Model`. Expressions are emitted
//! from the hash-consed DAG following a [`Schedule`]: with CSE on, every non-leaf node used more
//! than once is bound to a `let`; with CSE off the expressions are written out as trees (used by
//! tests to check that CSE changes nothing). Functions with many outputs are split into chunks so
//! that rustc stays fast. `emit` never simplifies: what it writes is exactly the program.

use crate::cse::{is_leaf, Schedule};
use crate::program::{InputKind, Program};
use crate::sym::{ExprId, Func, Node};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};
use std::collections::HashMap;

/// Emission options.
#[derive(Debug, Clone, Copy)]
pub struct EmitOptions {
    /// Bind shared sub-expressions to temporaries (default `true`).
    pub cse: bool,
    /// Maximum number of outputs per generated function before splitting (default 96).
    pub chunk: usize,
}

impl Default for EmitOptions {
    fn default() -> Self {
        Self {
            cse: true,
            chunk: 96,
        }
    }
}

fn lit(v: f64) -> TokenStream {
    if v.is_nan() {
        return quote!(f64::NAN);
    }
    if v.is_infinite() {
        return if v > 0.0 {
            quote!(f64::INFINITY)
        } else {
            quote!(f64::NEG_INFINITY)
        };
    }
    let l = Literal::f64_unsuffixed(v.abs());
    if v < 0.0 {
        quote!((-#l))
    } else {
        quote!(#l)
    }
}

struct Writer<'p> {
    prog: &'p Program,
    opts: EmitOptions,
    names: HashMap<ExprId, Ident>,
    sched: Schedule,
    /// Row of each external call's outputs in `ey` (only the calls the function makes).
    ey_row: &'p HashMap<usize, usize>,
    /// Row of each external call's Jacobian in `ej` (only the calls whose Jacobian it needs).
    ej_row: &'p HashMap<usize, usize>,
}

impl<'p> Writer<'p> {
    fn leaf(&self, id: ExprId) -> TokenStream {
        match self.prog.arena.node(id) {
            Node::Const(b) => lit(f64::from_bits(*b)),
            Node::Param(i) => {
                let f = format_ident!("{}", self.prog.params[*i as usize].name);
                quote!(p.#f)
            }
            Node::Input(i) => {
                let i = *i as usize;
                quote!(u[#i])
            }
            Node::Q(i) => {
                let i = *i as usize;
                quote!(q[#i])
            }
            Node::Qd(i) => {
                let i = *i as usize;
                quote!(qd[#i])
            }
            Node::Ext { call, out } => {
                let c = self.ey_row[&(*call as usize)];
                let o = *out as usize;
                quote!(ey[#c][#o])
            }
            Node::ExtJac { call, out, arg } => {
                let c = *call as usize;
                let k = *out as usize * self.prog.externals[c].args.len() + *arg as usize;
                let c = self.ej_row[&c];
                quote!(ej[#c][#k])
            }
            _ => unreachable!("not a leaf"),
        }
    }

    fn r(&self, id: ExprId) -> TokenStream {
        if let Some(n) = self.names.get(&id) {
            return quote!(#n);
        }
        let a = &self.prog.arena;
        match a.node(id) {
            n if is_leaf(n) => self.leaf(id),
            Node::Add(ts) => {
                let parts: Vec<TokenStream> = ts.iter().map(|&t| self.r(t)).collect();
                quote!((#(#parts)+*))
            }
            Node::Mul(fs) => {
                let mut num = Vec::new();
                let mut den = Vec::new();
                for &f in fs.iter() {
                    match a.node(f) {
                        Node::Pow(b, n) if *n < 0 && !self.names.contains_key(&f) => {
                            if *n == -1 {
                                den.push(self.r(*b));
                            } else {
                                let m = -*n;
                                let b = self.r(*b);
                                den.push(quote!(#b.powi(#m)));
                            }
                        }
                        _ => num.push(self.r(f)),
                    }
                }
                if num.is_empty() {
                    num.push(quote!(1.0));
                }
                let prod = |v: Vec<TokenStream>| -> TokenStream {
                    let mut it = v.into_iter();
                    let first = it.next().unwrap_or_else(|| quote!(1.0));
                    it.fold(first, |acc, x| quote!(#acc * #x))
                };
                let n = prod(num);
                if den.is_empty() {
                    quote!((#n))
                } else {
                    let d = prod(den);
                    quote!(((#n) / (#d)))
                }
            }
            Node::Pow(b, n) => {
                let b = self.r(*b);
                match *n {
                    2 => quote!((#b * #b)),
                    -1 => quote!((1.0 / #b)),
                    n => quote!(#b.powi(#n)),
                }
            }
            Node::Func(f, x) => {
                let x = self.r(*x);
                match f {
                    Func::Sign => quote!(::railcurve_runtime::__private::sign(#x)),
                    Func::Step => quote!(::railcurve_runtime::__private::step(#x)),
                    _ => {
                        let m = format_ident!("{}", f.name());
                        quote!(#x.#m())
                    }
                }
            }
            Node::Select(c, x, y) => {
                let (c, x, y) = (self.r(*c), self.r(*x), self.r(*y));
                quote!((if #c > 0.0 { #x } else { #y }))
            }
            Node::Table { table, arg } => {
                let t = format_ident!("TABLE_{}", *table as usize);
                let x = self.r(*arg);
                quote!(::railcurve_runtime::__private::table_value(&#t.0, &#t.1, #x))
            }
            Node::TableSlope { table, arg } => {
                let t = format_ident!("TABLE_{}", *table as usize);
                let x = self.r(*arg);
                quote!(::railcurve_runtime::__private::table_slope(&#t.0, &#t.1, #x))
            }
            _ => unreachable!(),
        }
    }

    /// Statements binding temporaries for every shared node, in order.
    fn lets(&mut self, skip_ext_args: bool) -> Vec<TokenStream> {
        let mut out = Vec::new();
        if !self.opts.cse {
            return out;
        }
        let order = self.sched.order.clone();
        for id in order {
            if self.sched.is_shared(&self.prog.arena, id) {
                let _ = skip_ext_args;
                let e = self.r(id);
                let n = format_ident!("t{}", id.0);
                out.push(quote!(let #n: f64 = #e;));
                self.names.insert(id, n);
            }
        }
        out
    }
}

/// The body of a function evaluating `outputs` into the output slices `segs` (name and length,
/// in order; the lengths sum to `outputs.len()`), with external calls made first.
///
/// The calls' outputs and Jacobians live in `ey: [[f64; MO]; NC]` and `ej: [[f64; MJ]; NJ]`,
/// one row per call this function makes (`NC`) or whose Jacobian it needs (`NJ`), each row as
/// long as the largest block's outputs (`MO`) or Jacobian (`MJ`). The chunk helpers receive them
/// as fixed-size arrays and turn the slices they read (`q`, `q̇`, `u`) and write into fixed-size
/// arrays once (the callers have checked the lengths), so that no index is bounds-checked.
fn function_body(
    prog: &Program,
    outputs: &[ExprId],
    opts: EmitOptions,
    chunk_prefix: &str,
    segs: &[(&str, usize)],
) -> (TokenStream, Vec<TokenStream>) {
    debug_assert_eq!(segs.iter().map(|s| s.1).sum::<usize>(), outputs.len());
    let full = Schedule::new(&prog.arena, &prog.externals, outputs);
    for e in &prog.externals {
        assert!(
            e.n_outputs <= 16 && e.n_outputs * e.args.len() <= 128,
            "external block too large for the emitter"
        );
    }
    let ey_row: HashMap<usize, usize> = full
        .calls
        .iter()
        .enumerate()
        .map(|(k, &c)| (c, k))
        .collect();
    let ej_row: HashMap<usize, usize> = full
        .jac_calls
        .iter()
        .enumerate()
        .map(|(k, &c)| (c, k))
        .collect();
    let mo = full
        .calls
        .iter()
        .map(|&c| prog.externals[c].n_outputs)
        .max()
        .unwrap_or(0)
        .max(1);
    let mj = full
        .jac_calls
        .iter()
        .map(|&c| prog.externals[c].n_outputs * prog.externals[c].args.len())
        .max()
        .unwrap_or(0)
        .max(1);
    let (nc, nj) = (full.calls.len(), full.jac_calls.len());
    // The Jacobian columns of each call that the outputs read.
    let mut columns: HashMap<usize, Vec<bool>> = full
        .jac_calls
        .iter()
        .map(|&c| (c, vec![false; prog.externals[c].args.len()]))
        .collect();
    for &id in &full.order {
        if let Node::ExtJac { call, arg, .. } = prog.arena.node(id) {
            if let Some(read) = columns.get_mut(&(*call as usize)) {
                read[*arg as usize] = true;
            }
        }
    }
    let mut stmts = Vec::new();
    let mut helpers = Vec::new();
    // External calls: evaluate their arguments, call the blocks.
    if nc > 0 {
        stmts.push(quote!(let mut ey = [[0.0f64; #mo]; #nc];));
        if nj > 0 {
            stmts.push(quote!(let mut ej = [[0.0f64; #mj]; #nj];));
        } else {
            stmts.push(quote!(let ej: [[f64; #mj]; 0] = [];));
        }
        let args: Vec<ExprId> = full
            .calls
            .iter()
            .flat_map(|&c| prog.externals[c].args.iter().copied())
            .collect();
        let sched = Schedule::new(&prog.arena, &prog.externals, &args);
        let mut w = Writer {
            prog,
            opts,
            names: HashMap::new(),
            sched,
            ey_row: &ey_row,
            ej_row: &ej_row,
        };
        stmts.extend(w.lets(false));
        for &c in &full.calls {
            let e = &prog.externals[c];
            let argv: Vec<TokenStream> = e.args.iter().map(|&x| w.r(x)).collect();
            let slot = e.slot;
            let n_out = e.n_outputs;
            let n_jac = e.n_outputs * e.args.len();
            let row = ey_row[&c];
            if let Some(&jrow) = ej_row.get(&c) {
                let read = &columns[&c];
                if read.iter().all(|&r| r) {
                    stmts.push(quote! {
                        {
                            let x = [#(#argv),*];
                            self.call(#slot, &x, &mut ey[#row][..#n_out], Some(&mut ej[#jrow][..#n_jac]))?;
                        }
                    });
                } else {
                    // Only the Jacobian columns this function reads (the arguments that depend
                    // on what it differentiates by) are asked for.
                    stmts.push(quote! {
                        {
                            let x = [#(#argv),*];
                            self.call_columns(#slot, &x, &mut ey[#row][..#n_out], &mut ej[#jrow][..#n_jac], &[#(#read),*])?;
                        }
                    });
                }
            } else {
                stmts.push(quote! {
                    {
                        let x = [#(#argv),*];
                        self.call(#slot, &x, &mut ey[#row][..#n_out], None)?;
                    }
                });
            }
        }
    } else {
        stmts.push(quote!(let ey: [[f64; 1]; 0] = []; let ej: [[f64; 1]; 0] = [];));
    }
    let seg_idents: Vec<Ident> = segs.iter().map(|(s, _)| format_ident!("{}", s)).collect();
    // Which segment (and index in it) each output goes to.
    let mut place = Vec::with_capacity(outputs.len());
    for (si, (_, len)) in segs.iter().enumerate() {
        for k in 0..*len {
            place.push((si, k));
        }
    }
    let (n_dof, n_in) = (prog.n_dof(), prog.inputs.len());
    // Outputs, in chunks.
    let chunks: Vec<&[ExprId]> = outputs.chunks(opts.chunk.max(1)).collect();
    let mut offset = 0usize;
    for (ci, chunk) in chunks.iter().enumerate() {
        let sched = Schedule::new(&prog.arena, &prog.externals, chunk);
        let (mut uses_q, mut uses_qd, mut uses_u) = (false, false, false);
        for &id in &sched.order {
            match prog.arena.node(id) {
                Node::Q(_) => uses_q = true,
                Node::Qd(_) => uses_qd = true,
                Node::Input(_) => uses_u = true,
                _ => {}
            }
        }
        let mut w = Writer {
            prog,
            opts,
            names: HashMap::new(),
            sched,
            ey_row: &ey_row,
            ej_row: &ej_row,
        };
        let lets = w.lets(true);
        let mut written = vec![false; segs.len()];
        let assigns: Vec<TokenStream> = chunk
            .iter()
            .enumerate()
            .filter(|(_, &id)| !prog.arena.is_zero(id))
            .map(|(k, &id)| {
                let e = w.r(id);
                let (si, k) = place[offset + k];
                written[si] = true;
                let o = &seg_idents[si];
                quote!(#o[#k] = #e;)
            })
            .collect();
        let mut fixed = Vec::new();
        if uses_q {
            fixed.push(quote!(let q: &[f64; #n_dof] = q.try_into().unwrap();));
        }
        if uses_qd {
            fixed.push(quote!(let qd: &[f64; #n_dof] = qd.try_into().unwrap();));
        }
        if uses_u {
            fixed.push(quote!(let u: &[f64; #n_in] = u.try_into().unwrap();));
        }
        for (si, (_, len)) in segs.iter().enumerate() {
            if written[si] {
                let o = &seg_idents[si];
                fixed.push(quote!(let #o: &mut [f64; #len] = #o.try_into().unwrap();));
            }
        }
        let fname = format_ident!("{}_{}", chunk_prefix, ci);
        helpers.push(quote! {
            #[inline(never)]
            #[allow(unused_variables, unused_parens, clippy::all)]
            fn #fname(p: &Params, q: &[f64], qd: &[f64], u: &[f64], ey: &[[f64; #mo]; #nc], ej: &[[f64; #mj]; #nj], #(#seg_idents: &mut [f64]),*) {
                #(#fixed)*
                #(#lets)*
                #(#assigns)*
            }
        });
        stmts.push(quote!(#fname(p, q, qd, u, &ey, &ej, #(&mut #seg_idents[..]),*);));
        offset += chunk.len();
    }
    (quote!(#(#stmts)*), helpers)
}

/// Emit the Rust module for a program.
pub fn emit(prog: &Program, opts: EmitOptions) -> TokenStream {
    let modname = format_ident!("{}", prog.name);
    let n = prog.n_dof();
    let doc = if prog.doc.is_empty() {
        format!("Generated model `{}`.", prog.name)
    } else {
        prog.doc.clone()
    };
    let fields: Vec<TokenStream> = prog
        .params
        .iter()
        .map(|p| {
            let f = format_ident!("{}", p.name);
            let d = format!(
                " {} [{}]",
                if p.doc.is_empty() {
                    p.name.clone()
                } else {
                    p.doc.clone()
                },
                crate::units::Dim::to_string(&p.dim)
            );
            quote!(#[doc = #d] pub #f: f64,)
        })
        .collect();
    let defaults: Vec<TokenStream> = prog
        .params
        .iter()
        .map(|p| {
            let f = format_ident!("{}", p.name);
            let v = lit(p.default.unwrap_or(f64::NAN));
            quote!(#f: #v,)
        })
        .collect();
    let pnames: Vec<&str> = prog.params.iter().map(|p| p.name.as_str()).collect();
    let pidents: Vec<Ident> = prog
        .params
        .iter()
        .map(|p| format_ident!("{}", p.name))
        .collect();
    let pidx: Vec<usize> = (0..prog.params.len()).collect();
    let n_params = prog.params.len();
    let dof_names: Vec<&str> = prog.dofs.iter().map(|d| d.name.as_str()).collect();
    let pat = |m: &[ExprId]| -> Vec<TokenStream> {
        prog.pattern(m)
            .into_iter()
            .map(|(i, j)| quote!((#i, #j)))
            .collect()
    };
    let dfdq_pat = pat(&prog.dfdq);
    let dfdqd_pat = pat(&prog.dfdqd);
    let bodies: Vec<TokenStream> = prog
        .bodies
        .iter()
        .map(|b| {
            let name = &b.name;
            let w = b.wheelset;
            quote!(::railcurve_runtime::BodyInfo { name: #name.to_string(), x: 0.0, wheelset: #w })
        })
        .collect();
    let dofs: Vec<TokenStream> = prog
        .dofs
        .iter()
        .map(|d| {
            let name = &d.name;
            let b = d.body;
            let k = format_ident!("{}", d.kind.runtime_variant());
            quote!(::railcurve_runtime::DofInfo { name: #name.to_string(), body: #b, kind: ::railcurve_runtime::DofKind::#k })
        })
        .collect();
    let inputs: Vec<TokenStream> = prog
        .inputs
        .iter()
        .map(|i| match i {
            InputKind::Speed => quote!(::railcurve_runtime::InputSlot::Speed),
            InputKind::Acceleration => quote!(::railcurve_runtime::InputSlot::Acceleration),
            InputKind::Curvature(b) => quote!(::railcurve_runtime::InputSlot::Curvature { body: #b }),
            InputKind::CurvatureRate(b) => quote!(::railcurve_runtime::InputSlot::CurvatureRate { body: #b }),
            InputKind::Cant(b) => quote!(::railcurve_runtime::InputSlot::Cant { body: #b }),
            InputKind::CantRate(b) => quote!(::railcurve_runtime::InputSlot::CantRate { body: #b }),
            InputKind::User { name, dim, rate } => {
                let nm = if *rate { format!("{name}_rate") } else { name.clone() };
                let d = dim.0;
                let (d0, d1, d2) = (d[0], d[1], d[2]);
                quote!(::railcurve_runtime::InputSlot::User { name: #nm.to_string(), dim: [#d0, #d1, #d2] })
            }
        })
        .collect();
    let params_info: Vec<TokenStream> = prog
        .params
        .iter()
        .map(|p| {
            let name = &p.name;
            let d = p.dim.0;
            let (d0, d1, d2) = (d[0], d[1], d[2]);
            let def = match p.default {
                Some(v) => {
                    let v = lit(v);
                    quote!(Some(#v))
                }
                None => quote!(None),
            };
            let doc = &p.doc;
            let end = |b: &Option<crate::program::Bound>| match b {
                Some(b) => {
                    let v = lit(b.value);
                    let inc = b.inclusive;
                    let t = &b.text;
                    quote!(Some(::railcurve_runtime::ParamBound { value: #v, inclusive: #inc, text: #t.to_string() }))
                }
                None => quote!(None),
            };
            let (lo, hi) = (end(&p.bounds.lower), end(&p.bounds.upper));
            quote!(::railcurve_runtime::ParamInfo { name: #name.to_string(), dim: [#d0, #d1, #d2], default: #def, doc: #doc.to_string(), bounds: ::railcurve_runtime::ParamBounds { lower: #lo, upper: #hi } })
        })
        .collect();
    let n_slots = prog.n_slots;
    let slots: Vec<TokenStream> = prog.externals[..n_slots]
        .iter()
        .map(|e| {
            let kind = &e.kind;
            let name = &e.name;
            let body = match e.body {
                Some(b) => quote!(Some(#b)),
                None => quote!(None),
            };
            let prof = match &e.profile {
                Some(p) => quote!(Some(#p.to_string())),
                None => quote!(None),
            };
            let ni = e.args.len();
            let no = e.n_outputs;
            quote!(::railcurve_runtime::ExternalSlot { kind: #kind.to_string(), name: #name.to_string(), body: #body, profile: #prof, n_inputs: #ni, n_outputs: #no })
        })
        .collect();
    let tables: Vec<TokenStream> = prog
        .arena
        .tables
        .iter()
        .enumerate()
        .map(|(k, t)| {
            let name = format_ident!("TABLE_{}", k);
            let nx = t.x.len();
            let xs: Vec<TokenStream> = t.x.iter().map(|&v| lit(v)).collect();
            let ys: Vec<TokenStream> = t.y.iter().map(|&v| lit(v)).collect();
            quote!(static #name: ([f64; #nx], [f64; #nx]) = ([#(#xs),*], [#(#ys),*]);)
        })
        .collect();
    let (mass_body, mass_h) =
        function_body(prog, &prog.mass, opts, "mass_chunk", &[("out", n * n)]);
    let (f_body, f_h) = function_body(prog, &prog.forces, opts, "forces_chunk", &[("out", n)]);
    let (j_body, j_h) = function_body(
        prog,
        &jacobian_outputs(prog),
        opts,
        "jac_chunk",
        &[("f", n), ("dfdq", n * n), ("dfdqd", n * n)],
    );
    let (s_body, s_h) = function_body(prog, &prog.steady, opts, "steady_chunk", &[("out", n)]);
    let (sj_body, sj_h) = function_body(
        prog,
        &steady_jacobian_outputs(prog),
        opts,
        "steady_jac_chunk",
        &[("r", n), ("drdz", n * n)],
    );
    let bx: Vec<ExprId> = prog.bodies.iter().map(|b| b.x).collect();
    let (bx_body, bx_h) = function_body(prog, &bx, opts, "body_x_chunk", &[("out", bx.len())]);
    let br: Vec<ExprId> = prog
        .breakaways
        .iter()
        .flat_map(|b| [b.demand, b.limit])
        .collect();
    let (br_body, br_h) = function_body(prog, &br, opts, "breakaway_chunk", &[("out", br.len())]);
    let n_br = br.len();
    let br_names: Vec<&str> = prog.breakaways.iter().map(|b| b.name.as_str()).collect();
    let n_in = prog.inputs.len();
    let breakaway_fn = if n_br == 0 {
        quote!()
    } else {
        quote! {
            fn breakaway_states(&self, q: &[f64], qd: &[f64], u: &[f64]) -> Result<Vec<(f64, f64)>, ::railcurve_runtime::EvalError> {
                Self::check_len("q", q, #n)?; Self::check_len("qd", qd, #n)?; Self::check_len("u", u, #n_in)?;
                let p = &self.params;
                let mut flat = [0.0f64; #n_br];
                { let out = &mut flat[..]; #br_body }
                Ok(flat.chunks(2).map(|c| (c[0], c[1])).collect())
            }
        }
    };
    let ch: Vec<ExprId> = prog.checks.iter().map(|c| c.expr).collect();
    let (ch_body, ch_h) = function_body(prog, &ch, opts, "checks_chunk", &[("out", ch.len())]);
    let slot_args: Vec<ExprId> = prog.externals[..prog.n_slots]
        .iter()
        .flat_map(|e| e.args.iter().copied())
        .collect();
    let (xa_body, xa_h) = function_body(
        prog,
        &slot_args,
        opts,
        "ext_args_chunk",
        &[("out", slot_args.len())],
    );
    let slot_lens: Vec<usize> = prog.externals[..prog.n_slots]
        .iter()
        .map(|e| e.args.len())
        .collect();
    let n_slot_args = slot_args.len();
    let check_what: Vec<&str> = prog.checks.iter().map(|c| c.what.as_str()).collect();
    let check_strict: Vec<bool> = prog.checks.iter().map(|c| c.strict).collect();
    let n_checks = prog.checks.len();
    let n_bodies = prog.bodies.len();
    let n_inputs = prog.inputs.len();
    let nn = n * n;
    let helpers = [mass_h, f_h, j_h, s_h, sj_h, bx_h, ch_h, xa_h, br_h].concat();
    let model_name = &prog.name;
    quote! {
        #[doc = #doc]
        #[allow(clippy::all, clippy::pedantic, unused_parens, unused_mut, unused_variables, non_snake_case, non_upper_case_globals, missing_docs)]
        pub mod #modname {
            use ::railcurve_runtime::__private::serde;

            /// Parameters of the model, in SI units.
            #[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
            #[serde(crate = "::railcurve_runtime::__private::serde", deny_unknown_fields)]
            pub struct Params { #(#fields)* }

            impl Default for Params {
                /// The defaults declared in the DSL (`NaN` where none was given).
                fn default() -> Self { Self { #(#defaults)* } }
            }

            impl Params {
                /// Parameter names in declaration order.
                pub const NAMES: [&'static str; #n_params] = [#(#pnames),*];
                /// Values in declaration order.
                pub fn to_vec(&self) -> Vec<f64> { vec![#(self.#pidents),*] }
                /// Set from values in declaration order.
                pub fn set_from_slice(&mut self, v: &[f64]) { #(self.#pidents = v[#pidx];)* }
            }

            /// Number of DOFs.
            pub const N_DOF: usize = #n;
            /// Number of inputs.
            pub const N_INPUTS: usize = #n_inputs;
            /// DOF names in state order.
            pub const DOF_NAMES: [&str; #n] = [#(#dof_names),*];
            /// Non-zero entries of `∂f/∂q`.
            pub const DFDQ_PATTERN: &[(usize, usize)] = &[#(#dfdq_pat),*];
            /// Non-zero entries of `∂f/∂q̇`.
            pub const DFDQD_PATTERN: &[(usize, usize)] = &[#(#dfdqd_pat),*];

            #(#tables)*

            /// The generated model.
            pub struct Model {
                /// Parameter values.
                pub params: Params,
                blocks: Vec<Option<Box<dyn ::railcurve_runtime::ExternalBlock>>>,
                info: ::railcurve_runtime::ModelInfo,
            }

            impl Default for Model {
                fn default() -> Self { Self::new(Params::default()) }
            }

            impl Model {
                /// Build the model with the given parameters.
                pub fn new(params: Params) -> Self {
                    let info = ::railcurve_runtime::ModelInfo {
                        name: #model_name.to_string(),
                        doc: #doc.to_string(),
                        bodies: vec![#(#bodies),*],
                        dofs: vec![#(#dofs),*],
                        inputs: vec![#(#inputs),*],
                        params: vec![#(#params_info),*],
                        externals: vec![#(#slots),*],
                        dfdq_pattern: DFDQ_PATTERN.to_vec(),
                        dfdqd_pattern: DFDQD_PATTERN.to_vec(),
                        breakaways: vec![#(#br_names.to_string()),*],
                    };
                    let mut m = Model { params, blocks: (0..#n_slots).map(|_| None).collect(), info };
                    m.refresh_positions();
                    m
                }

                fn refresh_positions(&mut self) {
                    let x = self.eval_body_x();
                    for (b, xi) in self.info.bodies.iter_mut().zip(x) { b.x = xi; }
                }

                fn eval_body_x(&self) -> Vec<f64> {
                    let mut out = vec![0.0; #n_bodies];
                    let (q, qd, u): (&[f64], &[f64], &[f64]) = (&[], &[], &[]);
                    let p = &self.params;
                    let r: Result<(), ::railcurve_runtime::EvalError> = (|| { let out = &mut out[..]; #bx_body Ok(()) })();
                    let _ = r;
                    out
                }

                #[inline]
                fn call(&self, slot: usize, x: &[f64], y: &mut [f64], jac: Option<&mut [f64]>) -> Result<(), ::railcurve_runtime::EvalError> {
                    match self.blocks.get(slot).and_then(|b| b.as_ref()) {
                        Some(b) => b.eval(x, y, jac).map_err(::railcurve_runtime::EvalError::from),
                        None => Err(::railcurve_runtime::EvalError::MissingBlock { slot: self.info.externals[slot].name.clone() }),
                    }
                }

                #[inline]
                #[allow(dead_code)]
                fn call_columns(&self, slot: usize, x: &[f64], y: &mut [f64], jac: &mut [f64], columns: &[bool]) -> Result<(), ::railcurve_runtime::EvalError> {
                    match self.blocks.get(slot).and_then(|b| b.as_ref()) {
                        Some(b) => b.eval_columns(x, y, jac, columns).map_err(::railcurve_runtime::EvalError::from),
                        None => Err(::railcurve_runtime::EvalError::MissingBlock { slot: self.info.externals[slot].name.clone() }),
                    }
                }

                fn check_len(what: &'static str, s: &[f64], n: usize) -> Result<(), ::railcurve_runtime::EvalError> {
                    if s.len() != n { Err(::railcurve_runtime::EvalError::Dimension { what, expected: n, found: s.len() }) } else { Ok(()) }
                }
            }

            impl ::railcurve_runtime::Model for Model {
                fn info(&self) -> &::railcurve_runtime::ModelInfo { &self.info }
                fn param_values(&self) -> Vec<f64> { self.params.to_vec() }
                fn set_param_values(&mut self, values: &[f64]) -> Result<(), ::railcurve_runtime::EvalError> {
                    Self::check_len("params", values, #n_params)?;
                    self.params.set_from_slice(values);
                    self.refresh_positions();
                    Ok(())
                }
                fn set_external(&mut self, slot: usize, block: Box<dyn ::railcurve_runtime::ExternalBlock>) -> Result<(), ::railcurve_runtime::EvalError> {
                    if slot >= self.blocks.len() {
                        return Err(::railcurve_runtime::EvalError::Dimension { what: "external slot", expected: self.blocks.len(), found: slot });
                    }
                    self.blocks[slot] = Some(block);
                    Ok(())
                }
                fn body_positions(&self) -> Vec<f64> { self.eval_body_x() }
                fn param_violations(&self) -> Vec<String> {
                    let mut out = vec![0.0f64; #n_checks];
                    let (q, qd, u): (&[f64], &[f64], &[f64]) = (&[], &[], &[]);
                    let p = &self.params;
                    let r: Result<(), ::railcurve_runtime::EvalError> = (|| { let out = &mut out[..]; #ch_body Ok(()) })();
                    let _ = r;
                    let what: [&str; #n_checks] = [#(#check_what),*];
                    let strict: [bool; #n_checks] = [#(#check_strict),*];
                    let mut v = Vec::new();
                    for k in 0..#n_checks {
                        let ok = if strict[k] { out[k] > 0.0 } else { out[k] >= 0.0 };
                        let bad = !ok;
                        if bad { v.push(format!("{} is {}, but must be {}", what[k], out[k], if strict[k] { "positive" } else { "non-negative" })); }
                    }
                    v
                }
                fn external_inputs(&self, q: &[f64], qd: &[f64], u: &[f64]) -> Result<Vec<Vec<f64>>, ::railcurve_runtime::EvalError> {
                    Self::check_len("q", q, #n)?; Self::check_len("qd", qd, #n)?; Self::check_len("u", u, #n_inputs)?;
                    let p = &self.params;
                    let mut flat = vec![0.0f64; #n_slot_args];
                    { let out = &mut flat[..]; #xa_body }
                    let lens: [usize; #n_slots] = [#(#slot_lens),*];
                    let mut res = Vec::with_capacity(#n_slots);
                    let mut k = 0;
                    for l in lens { res.push(flat[k..k + l].to_vec()); k += l; }
                    Ok(res)
                }
                fn external_inputs_into(&self, q: &[f64], qd: &[f64], u: &[f64], out: &mut [f64]) -> Result<(), ::railcurve_runtime::EvalError> {
                    Self::check_len("q", q, #n)?; Self::check_len("qd", qd, #n)?; Self::check_len("u", u, #n_inputs)?; Self::check_len("external inputs", out, #n_slot_args)?;
                    let p = &self.params;
                    out.fill(0.0);
                    #xa_body
                    Ok(())
                }
                #breakaway_fn
                fn mass_matrix(&self, q: &[f64], u: &[f64], out: &mut [f64]) -> Result<(), ::railcurve_runtime::EvalError> {
                    Self::check_len("q", q, #n)?; Self::check_len("u", u, #n_inputs)?; Self::check_len("mass matrix", out, #nn)?;
                    let qd: &[f64] = &[];
                    let p = &self.params;
                    out.fill(0.0);
                    #mass_body
                    Ok(())
                }
                fn forces(&self, q: &[f64], qd: &[f64], u: &[f64], out: &mut [f64]) -> Result<(), ::railcurve_runtime::EvalError> {
                    Self::check_len("q", q, #n)?; Self::check_len("qd", qd, #n)?; Self::check_len("u", u, #n_inputs)?; Self::check_len("f", out, #n)?;
                    let p = &self.params;
                    out.fill(0.0);
                    #f_body
                    Ok(())
                }
                fn jacobians(&self, q: &[f64], qd: &[f64], u: &[f64], f: &mut [f64], dfdq: &mut [f64], dfdqd: &mut [f64]) -> Result<(), ::railcurve_runtime::EvalError> {
                    Self::check_len("q", q, #n)?; Self::check_len("qd", qd, #n)?; Self::check_len("u", u, #n_inputs)?;
                    Self::check_len("f", f, #n)?; Self::check_len("dfdq", dfdq, #nn)?; Self::check_len("dfdqd", dfdqd, #nn)?;
                    let p = &self.params;
                    f.fill(0.0); dfdq.fill(0.0); dfdqd.fill(0.0);
                    #j_body
                    Ok(())
                }
                fn steady_residual(&self, q: &[f64], u: &[f64], out: &mut [f64]) -> Result<(), ::railcurve_runtime::EvalError> {
                    Self::check_len("z", q, #n)?; Self::check_len("u", u, #n_inputs)?; Self::check_len("r", out, #n)?;
                    let qd: &[f64] = &[];
                    let p = &self.params;
                    out.fill(0.0);
                    #s_body
                    Ok(())
                }
                fn steady_jacobian(&self, q: &[f64], u: &[f64], r: &mut [f64], drdz: &mut [f64]) -> Result<(), ::railcurve_runtime::EvalError> {
                    Self::check_len("z", q, #n)?; Self::check_len("u", u, #n_inputs)?; Self::check_len("r", r, #n)?; Self::check_len("drdz", drdz, #nn)?;
                    let qd: &[f64] = &[];
                    let p = &self.params;
                    r.fill(0.0); drdz.fill(0.0);
                    #sj_body
                    Ok(())
                }
            }

            #(#helpers)*
        }
    }
}

/// Pretty-print emitted tokens with prettyplease.
pub fn pretty(tokens: &TokenStream) -> String {
    match syn::parse2::<syn::File>(tokens.clone()) {
        Ok(f) => prettyplease::unparse(&f),
        Err(_) => tokens.to_string(),
    }
}

/// A span-free identifier helper for callers.
pub fn ident(s: &str) -> Ident {
    Ident::new(s, Span::call_site())
}

/// The outputs of the generated `jacobians`: `f`, `∂f/∂q`, `∂f/∂q̇`, in that order.
fn jacobian_outputs(prog: &Program) -> Vec<ExprId> {
    [&prog.forces, &prog.dfdq, &prog.dfdqd]
        .iter()
        .flat_map(|x| x.iter().copied())
        .collect()
}

/// The outputs of the generated `steady_jacobian`: the residual and its Jacobian.
fn steady_jacobian_outputs(prog: &Program) -> Vec<ExprId> {
    [&prog.steady, &prog.steady_jac]
        .iter()
        .flat_map(|x| x.iter().copied())
        .collect()
}

/// The floating-point operations one generated function performs, counted on exactly the
/// schedules and temporaries [`emit`] writes (so after CSE when [`EmitOptions::cse`] is on), not
/// counting the external blocks' own work (the wheel/rail contact) or loads and stores.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Operations {
    /// Additions and subtractions.
    pub add: usize,
    /// Multiplications (squares included).
    pub mul: usize,
    /// Divisions.
    pub div: usize,
    /// Everything else, one each: elementary functions (`sin`, `sqrt`, …, `sign`, `step`),
    /// `powi`, comparisons of `if` selections and table lookups — each costs several to tens
    /// of cycles.
    pub other: usize,
}

impl Operations {
    /// All operations.
    pub fn total(&self) -> usize {
        self.add + self.mul + self.div + self.other
    }
}

impl std::ops::AddAssign for Operations {
    fn add_assign(&mut self, o: Operations) {
        self.add += o.add;
        self.mul += o.mul;
        self.div += o.div;
        self.other += o.other;
    }
}

/// [`Operations`] of each function of the generated `Model`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ModelOperations {
    /// `mass_matrix`.
    pub mass: Operations,
    /// `forces`.
    pub forces: Operations,
    /// `jacobians` (`f`, `∂f/∂q`, `∂f/∂q̇`).
    pub jacobians: Operations,
    /// `steady_residual`.
    pub steady: Operations,
    /// `steady_jacobian` (residual and Jacobian).
    pub steady_jacobian: Operations,
}

/// The operation count of every generated function of `prog` under `opts` (what `emit` writes).
pub fn operation_counts(prog: &Program, opts: EmitOptions) -> ModelOperations {
    ModelOperations {
        mass: operations(prog, &prog.mass, opts),
        forces: operations(prog, &prog.forces, opts),
        jacobians: operations(prog, &jacobian_outputs(prog), opts),
        steady: operations(prog, &prog.steady, opts),
        steady_jacobian: operations(prog, &steady_jacobian_outputs(prog), opts),
    }
}

/// The operations of the function [`emit`] writes for `outputs`: the external blocks'
/// arguments, then every chunk's temporaries and outputs (a node shared between chunks is
/// computed in each, as the emitted code does). Mirrors `function_body` and `Writer::r`.
pub fn operations(prog: &Program, outputs: &[ExprId], opts: EmitOptions) -> Operations {
    let mut total = Operations::default();
    let full = Schedule::new(&prog.arena, &prog.externals, outputs);
    if !full.calls.is_empty() {
        let args: Vec<ExprId> = full
            .calls
            .iter()
            .flat_map(|&c| prog.externals[c].args.iter().copied())
            .collect();
        let mut c = Counter::new(prog, opts, &args);
        total += c.lets();
        for &a in &args {
            total += c.r(a);
        }
    }
    for chunk in outputs.chunks(opts.chunk.max(1)) {
        let mut c = Counter::new(prog, opts, chunk);
        total += c.lets();
        for &id in chunk.iter().filter(|&&id| !prog.arena.is_zero(id)) {
            total += c.r(id);
        }
    }
    total
}

/// [`Writer`]'s arithmetic without the tokens.
struct Counter<'p> {
    prog: &'p Program,
    opts: EmitOptions,
    named: std::collections::HashSet<ExprId>,
    sched: Schedule,
}

impl<'p> Counter<'p> {
    fn new(prog: &'p Program, opts: EmitOptions, outputs: &[ExprId]) -> Self {
        Self {
            prog,
            opts,
            named: Default::default(),
            sched: Schedule::new(&prog.arena, &prog.externals, outputs),
        }
    }

    fn lets(&mut self) -> Operations {
        let mut ops = Operations::default();
        if !self.opts.cse {
            return ops;
        }
        for id in self.sched.order.clone() {
            if self.sched.is_shared(&self.prog.arena, id) {
                ops += self.r(id);
                self.named.insert(id);
            }
        }
        ops
    }

    fn r(&self, id: ExprId) -> Operations {
        let mut ops = Operations::default();
        if self.named.contains(&id) {
            return ops;
        }
        let a = &self.prog.arena;
        match a.node(id) {
            n if is_leaf(n) => {}
            Node::Add(ts) => {
                ops.add += ts.len().saturating_sub(1);
                for &t in ts.iter() {
                    ops += self.r(t);
                }
            }
            Node::Mul(fs) => {
                let (mut num, mut den) = (0usize, 0usize);
                for &f in fs.iter() {
                    match a.node(f) {
                        Node::Pow(b, n) if *n < 0 && !self.named.contains(&f) => {
                            den += 1;
                            if *n != -1 {
                                ops.other += 1;
                            }
                            ops += self.r(*b);
                        }
                        _ => {
                            num += 1;
                            ops += self.r(f);
                        }
                    }
                }
                ops.mul += num.max(1) - 1;
                if den > 0 {
                    ops.mul += den - 1;
                    ops.div += 1;
                }
            }
            Node::Pow(b, n) => {
                match *n {
                    // `(b * b)`: the base is written (and, unless bound, computed) twice.
                    2 => {
                        ops.mul += 1;
                        ops += self.r(*b);
                    }
                    -1 => ops.div += 1,
                    _ => ops.other += 1,
                }
                ops += self.r(*b);
            }
            Node::Func(_, x) => {
                ops.other += 1;
                ops += self.r(*x);
            }
            Node::Select(c, x, y) => {
                ops.other += 1;
                ops += self.r(*c);
                ops += self.r(*x);
                ops += self.r(*y);
            }
            Node::Table { arg, .. } | Node::TableSlope { arg, .. } => {
                ops.other += 1;
                ops += self.r(*arg);
            }
            _ => unreachable!(),
        }
        ops
    }
}
