//! Semantic checks and lowering: expand replication, resolve names, check dimensions, derive the
//! equations of motion, differentiate, and produce a [`Program`].
//!
//! # Mechanics (first-order kinematics in moving track frames)
//!
//! Each body `b` is described in the track frame at its own longitudinal position `s + X_b`
//! (curvature `κ_b`, superelevation `φ_b`). Its DOFs are small displacements and rotations in that
//! frame. An attachment point with body-axis offset `r = (rx, ry, rz)` lies, in the body's frame, at
//!
//! ```text
//! p = (rx + x + θ rz − ψ ry,  ry + y + ψ rx − φ rz,  rz + z + φ ry − θ rx)
//! ```
//!
//! (rotations linearised). The frame of body `B` seen from the frame of body `A`, at track distance
//! `d = X_B − X_A`, is yawed by `Δθ = −(κ_A + κ_B) d / 2` (a right-hand curve, `κ > 0`, turns the
//! heading clockwise), rolled by `Δφ = φ_B − φ_A`, and its origin is displaced laterally by
//! `−d² (κ_A/3 + κ_B/6)` — first order in the heading change, for curvature varying linearly between
//! the two bodies (`−κd²/2` on a constant curve, where the exact offset differs by at most
//! `κ³d⁴/24`; across a section joint the curvature is not linear and the offset is an
//! approximation of the same order). The frame rotation is applied to the nominal offsets only (products of
//! small quantities are dropped). A spring's deflection is the projection of the relative
//! displacement of its two attachment points on its direction (in the first body's frame), less
//! its value in the reference configuration (all DOFs zero on straight, level track). Rotational
//! springs use relative rotations, including `Δθ` and `Δφ`.
//!
//! Generalised forces follow from virtual work: an element with deflection `δ(q, u)` and force
//! law `F(δ, δ̇)` contributes `−F ∂δ/∂q_k` to equation `k`, with `δ̇ = Σ ∂δ/∂q_k q̇_k + Σ ∂δ/∂u_j u̇_j`.
//!
//! Inertia and body forces, per body of mass `m` and inertias `I_x, I_y, I_z` (DOFs at the centre of
//! mass, principal axes): lateral `m (V² κ cos φ − g sin φ)` (unbalanced centrifugal and gravity
//! force in the canted track plane), vertical `−m (g cos φ + V² κ sin φ)`, longitudinal `−m V̇`, yaw
//! `I_z d(Vκ)/dt` (the frame turns at `−Vκ`), and, for a body spinning at `Ω` about its `y` axis
//! (`spin = V / r0` for a wheelset), the gyroscopic moments `I_y Ω (ψ̇ − Vκ)` on roll and `−I_y Ω φ̇`
//! on yaw. A spin (cyclic) DOF adds `−I_y dΩ/dt`. The second time derivatives of the track inputs
//! (roll acceleration of the canted frame) are neglected.

use crate::ast::{self, BinOp, BodyKind, Direction, Expr, FieldValue, ModelDef, Name, UnOp};
use crate::diag::{list, suggest, Diagnostics};
use crate::expand::{expand_model, BindingCheck, Flat};
use crate::program::*;
use crate::signature::{WHEEL_RAIL, WHEEL_RAIL_INPUTS, WHEEL_RAIL_OUTPUTS};
use crate::sym::{Arena, Diff, ExprId, Func, Node, Var};
use crate::units::{self, Compound, Dim};
use proc_macro2::Span;
use std::collections::{BTreeMap, HashMap};

/// Standard gravity used by the `g` built-in, m/s² (CGPM 1901).
pub const GRAVITY: f64 = 9.80665;

/// Compile a parsed model (its includes already resolved, see [`crate::include`]).
pub fn compile(def: &ModelDef) -> Result<Program, Diagnostics> {
    compile_with_rails(def, None)
}

/// Compile a parsed model, with `rails` (a component with bodies `rail_left` and `rail_right`)
/// instantiated under the wheelset of every contact (see [`crate::expand`]).
pub fn compile_with_rails(
    def: &ModelDef,
    rails: Option<&ast::ComponentDef>,
) -> Result<Program, Diagnostics> {
    let mut diags = Diagnostics::default();
    let flat = expand_model(def, rails, &mut diags);
    if flat.too_large {
        // A truncated expansion would only add errors about what is missing.
        return Err(diags);
    }
    let mut l = Lowerer::new(&mut diags);
    l.run(&flat);
    let prog = l.finish(def);
    if diags.is_empty() {
        Ok(prog.expect("no diagnostics implies a program"))
    } else {
        Err(diags)
    }
}

// ---------------------------------------------------------------------------------------------
// Lowering.

#[derive(Clone, Copy, PartialEq, Eq)]
enum Ctx {
    /// Only parameters and constants (body positions, masses, inertias).
    Params,
    /// Anything but rates.
    Any,
}

struct BodyRec {
    name: String,
    kind: BodyKind,
    x: ExprId,
    dofs: BTreeMap<DofKind, usize>,
}

/// Most DOFs a model may have. Its mass matrix and Jacobians are dense `n × n` (in the
/// program, the interpreter's tapes and the runtime's `Model` interface), so memory grows with
/// `n²`: about 0.4 GB at 3,000 DOFs, 0.75 GB at this limit.
pub const MAX_DOFS: usize = 4000;

/// Longest chain of `let`s each defined through the next (they resolve recursively).
pub const MAX_LET_CHAIN: usize = 1000;

enum LetState {
    Pending(usize),
    Busy,
    Done(Option<(ExprId, Dim)>),
}

struct Lowerer<'d> {
    diags: &'d mut Diagnostics,
    a: Arena,
    params: Vec<ParamDef>,
    param_index: BTreeMap<String, usize>,
    /// Parameters whose dimension is unknown because of an earlier error (uses are poisoned).
    poisoned_params: std::collections::HashSet<usize>,
    inputs: Vec<InputKind>,
    user_inputs: BTreeMap<String, (usize, usize, Dim)>,
    lets: BTreeMap<String, LetState>,
    let_decls: Vec<ast::LetDecl>,
    bodies: Vec<BodyRec>,
    body_index: BTreeMap<String, usize>,
    dofs: Vec<DofDef>,
    contacts: BTreeMap<String, usize>,
    externals: Vec<ExtCall>,
    gen: Vec<Vec<ExprId>>,
    mass_diag: Vec<Option<ExprId>>,
    checks: Vec<ParamCheck>,
    breakaways: Vec<crate::program::Breakaway>,
    /// Depth of the `let` being resolved (they resolve recursively).
    let_depth: usize,
    speed: usize,
    accel: usize,
    track_slot0: usize,
    element_names: BTreeMap<String, Span>,
    /// Bound bodies already reported unknown (their uses are not reported again).
    silent_bodies: std::collections::BTreeSet<String>,
    /// `let`s holding bound values: the unit they must have and what was bound.
    bound: BTreeMap<String, (ast::UnitExpr, String, Span)>,
    /// The external calls' arguments, for differentiation (see [`Lowerer::ext_args`]).
    ext_args: std::rc::Rc<Vec<Vec<ExprId>>>,
}

impl<'d> Lowerer<'d> {
    fn new(diags: &'d mut Diagnostics) -> Self {
        Self {
            diags,
            a: Arena::new(),
            params: Vec::new(),
            param_index: BTreeMap::new(),
            poisoned_params: std::collections::HashSet::new(),
            inputs: Vec::new(),
            user_inputs: BTreeMap::new(),
            lets: BTreeMap::new(),
            let_decls: Vec::new(),
            bodies: Vec::new(),
            body_index: BTreeMap::new(),
            dofs: Vec::new(),
            contacts: BTreeMap::new(),
            externals: Vec::new(),
            gen: Vec::new(),
            mass_diag: Vec::new(),
            checks: Vec::new(),
            breakaways: Vec::new(),
            let_depth: 0,
            speed: 0,
            accel: 1,
            track_slot0: 2,
            element_names: BTreeMap::new(),
            silent_bodies: std::collections::BTreeSet::new(),
            bound: BTreeMap::new(),
            ext_args: std::rc::Rc::new(Vec::new()),
        }
    }

    fn err(&mut self, span: Span, msg: impl Into<String>) {
        self.diags.error(span, msg);
    }

    fn run(&mut self, flat: &Flat) {
        self.bound = flat.bound.clone();
        self.declare_params(&flat.params);
        self.declare_bodies(&flat.bodies);
        self.declare_inputs(&flat.inputs);
        for l in &flat.lets {
            let name = l.name.text();
            if self.lets.contains_key(&name)
                || self.param_index.contains_key(&name)
                || self.user_inputs.contains_key(&name)
            {
                self.err(
                    l.name.span(),
                    format!("duplicate name `{name}`: it is already a parameter, input or `let`"),
                );
                continue;
            }
            self.lets
                .insert(name, LetState::Pending(self.let_decls.len()));
            self.let_decls.push(l.clone());
        }
        self.param_defaults(&flat.params);
        self.binding_checks(&flat.checks);
        self.body_properties(&flat.bodies);
        self.declare_contacts(&flat.contacts);
        for s in &flat.springs {
            self.spring(s);
        }
        for e in &flat.elements {
            self.element(e);
        }
        for f in &flat.forces {
            self.force(f);
        }
        // Lower any `let` never used, so that its errors are reported too.
        let names: Vec<String> = self.lets.keys().cloned().collect();
        for n in names {
            if let Some(LetState::Pending(_)) = self.lets.get(&n) {
                let span = Span::call_site();
                let _ = self.let_value(&n, span);
            }
        }
    }

    // -- declarations ---------------------------------------------------------------------

    /// The body bindings of component instances name bodies (wheelsets where required). An
    /// unknown body is reported here, once, and its uses inside the instance stay silent.
    fn binding_checks(&mut self, checks: &[BindingCheck]) {
        for c in checks {
            match c {
                BindingCheck::Body {
                    name,
                    wheelset,
                    what,
                } => {
                    let t = name.text();
                    if t == "track" && !wheelset {
                        continue;
                    }
                    match self.body_index.get(&t) {
                        Some(&bi) => {
                            if *wheelset && self.bodies[bi].kind != BodyKind::Wheelset {
                                self.err(name.span(), format!("{what} must be a wheelset, but `{t}` is a body; declare it with `wheelset {t} {{ ... }}`"));
                            }
                        }
                        None => {
                            if !self.silent_bodies.insert(t.clone()) {
                                continue;
                            }
                            let names: Vec<&str> =
                                self.body_index.keys().map(|s| s.as_str()).collect();
                            let s = suggest(&t, names.iter().copied());
                            let msg = format!(
                                "{what} is bound to `{t}`, which is not a body{}; declared bodies are: {}",
                                did_you_mean(s),
                                list(names)
                            );
                            self.err(name.span(), msg);
                        }
                    }
                }
            }
        }
    }

    fn declare_params(&mut self, ps: &[ast::ParamDecl]) {
        for p in ps {
            let name = p.name.to_string();
            if self.param_index.contains_key(&name) {
                self.err(p.name.span(), format!("duplicate parameter `{name}`"));
                continue;
            }
            if is_builtin(&name) {
                self.err(p.name.span(), format!("`{name}` is a built-in name (speed `V`, gravity `g`, `pi`); rename the parameter"));
            }
            let dim = p.unit.as_ref().and_then(|u| self.unit(u)).map(|c| c.dim);
            let doc = p.doc.as_ref().map(|d| d.value()).unwrap_or_default();
            self.param_index.insert(name.clone(), self.params.len());
            // The dimension may be fixed later from the default's unit.
            self.params.push(ParamDef {
                name,
                dim: dim.unwrap_or(Dim::ONE),
                default: None,
                doc,
                bounds: Bounds::default(),
            });
        }
    }

    /// Lower the bounds of parameter `i` (declared by `p`, its dimension already known):
    /// constants of the parameter's dimension, the lower below the upper, the default inside.
    fn param_bounds(&mut self, i: usize, p: &ast::ParamDecl, b: &ast::BoundsDecl) {
        let want = self.params[i].dim;
        let poisoned = self.poisoned_params.contains(&i);
        let end = |s: &mut Self, e: &ast::BoundExpr, which: &str| -> Option<Bound> {
            let (id, dim) = s.expr(&e.value, Ctx::Params)?;
            let Some(v) = s.a.as_const(id).filter(|_| s.is_constant(id)) else {
                s.err(e.value.span(), format!("the {which} bound of parameter `{}` must be a constant (a number with a unit)", p.name));
                return None;
            };
            if !poisoned && dim != want {
                s.err(e.value.span(), format!(
                    "the {which} bound of parameter `{}` has dimension {dim}, but the parameter has dimension {want}{}{}",
                    p.name,
                    pound_hint_expr(&e.value, dim, want),
                    inch_hint(p),
                ));
                return None;
            }
            if !v.is_finite() {
                s.err(e.value.span(), format!("the {which} bound of parameter `{}` is not a finite number; leave the side empty or write `inf` for no bound", p.name));
                return None;
            }
            Some(Bound {
                value: v,
                inclusive: e.inclusive,
                text: e.value.text(),
            })
        };
        let lower = b.lower.as_ref().and_then(|e| end(self, e, "lower"));
        let upper = b.upper.as_ref().and_then(|e| end(self, e, "upper"));
        if (b.lower.is_some() && lower.is_none()) || (b.upper.is_some() && upper.is_none()) {
            return;
        }
        let bounds = Bounds { lower, upper };
        if let (Some(lo), Some(hi)) = (&bounds.lower, &bounds.upper) {
            let empty = if lo.inclusive && hi.inclusive {
                lo.value > hi.value
            } else {
                lo.value >= hi.value
            };
            if empty {
                self.err(b.span, format!(
                    "the bounds {bounds} of parameter `{}` admit no value (in SI the lower bound is {} {u}, the upper {} {u}); swap them or widen the interval",
                    p.name, lo.value, hi.value, u = want.si_unit()
                ));
                return;
            }
        }
        if let (Some(v), Some(d)) = (self.params[i].default, &p.default) {
            if !bounds.contains(v) {
                self.err(d.span(), format!(
                    "the default {} of parameter `{}` ({v} {}) lies outside its bounds {bounds}; change the default or the bounds",
                    d.text(),
                    p.name,
                    want.si_unit(),
                ));
            }
        }
        self.params[i].bounds = bounds;
    }

    fn param_defaults(&mut self, ps: &[ast::ParamDecl]) {
        for p in ps {
            let Some(&i) = self.param_index.get(&p.name.to_string()) else {
                continue;
            };
            let declared = p.unit.as_ref().and_then(|u| self.unit(u)).map(|c| c.dim);
            if let Some(d) = &p.default {
                let lowered = self.expr(d, Ctx::Params);
                if lowered.is_none() {
                    self.poisoned_params.insert(i);
                }
                if let Some((id, dim)) = lowered {
                    if !self.is_constant(id) {
                        self.err(d.span(), format!("the default of parameter `{}` must be a constant (a number with a unit, or an expression of numbers)", p.name));
                        continue;
                    }
                    let v = self.a.as_const(id).unwrap_or(f64::NAN);
                    if let Some(decl) = declared {
                        if decl != dim {
                            self.err(d.span(), format!(
                                "parameter `{}` is declared in units of dimension {decl} but its default has dimension {dim}{}{}",
                                p.name,
                                pound_hint_expr(d, dim, decl),
                                if p.bounds.is_some() { inch_hint(p) } else { "" },
                            ));
                            continue;
                        }
                    }
                    self.params[i].dim = dim;
                    self.params[i].default = Some(v);
                }
            } else if declared.is_none() {
                self.poisoned_params.insert(i);
                self.err(p.name.span(), format!(
                    "parameter `{}` has neither a unit nor a default; write `param {}: UNIT;` (value supplied by the deck) or `param {} = VALUE UNIT;`",
                    p.name, p.name, p.name
                ));
            }
            if let Some(b) = &p.bounds {
                self.param_bounds(i, p, b);
            }
        }
    }

    fn declare_inputs(&mut self, is: &[ast::InputDecl]) {
        self.inputs.push(InputKind::Speed);
        self.inputs.push(InputKind::Acceleration);
        self.track_slot0 = self.inputs.len();
        for b in 0..self.bodies.len() {
            self.inputs.push(InputKind::Curvature(b));
            self.inputs.push(InputKind::CurvatureRate(b));
            self.inputs.push(InputKind::Cant(b));
            self.inputs.push(InputKind::CantRate(b));
        }
        let mut flat_names = std::collections::BTreeSet::new();
        for i in is {
            let name = i.name.text();
            let flat = i.name.flat();
            if self.user_inputs.contains_key(&name)
                || self.param_index.contains_key(&name)
                || !flat_names.insert(flat.clone())
            {
                self.err(
                    i.name.span(),
                    format!("duplicate name `{name}`: already a parameter or input"),
                );
                continue;
            }
            let dim = match &i.unit {
                Some(u) => self.unit(u).map(|c| c.dim).unwrap_or(Dim::ONE),
                None => Dim::ONE,
            };
            let v = self.inputs.len();
            self.inputs.push(InputKind::User {
                name: flat.clone(),
                dim,
                rate: false,
            });
            let r = self.inputs.len();
            self.inputs.push(InputKind::User {
                name: flat,
                dim: dim.div(Dim::TIME),
                rate: true,
            });
            self.user_inputs.insert(name, (v, r, dim));
        }
    }

    fn declare_bodies(&mut self, bs: &[ast::BodyDecl]) {
        for b in bs {
            let name = b.name.text();
            if name == "track" {
                self.err(b.name.span(), "`track` is the track frame and cannot be declared as a body; choose another name");
                continue;
            }
            if self.body_index.contains_key(&name) {
                self.err(b.name.span(), format!("duplicate body `{name}`"));
                continue;
            }
            let bi = self.bodies.len();
            let mut dofs = BTreeMap::new();
            let mut seen_dofs = false;
            for f in &b.fields {
                if f.key != "dofs" {
                    continue;
                }
                seen_dofs = true;
                match &f.value {
                    FieldValue::Idents(ids) => {
                        for id in ids {
                            match DofKind::from_name(&id.to_string()) {
                                Some(k) => {
                                    if dofs.contains_key(&k) {
                                        self.diags.error(id.span(), format!("DOF `{id}` listed twice for body `{name}`"));
                                        continue;
                                    }
                                    let di = self.dofs.len();
                                    if di == MAX_DOFS {
                                        self.diags.error(b.name.span(), format!(
                                            "model too large: body `{name}` takes the model past {MAX_DOFS} DOFs (the limit; its matrices are dense, n × n); model fewer bodies or DOFs, or split the model"
                                        ));
                                    }
                                    self.dofs.push(DofDef { name: format!("{name}.{}", k.name()), body: bi, kind: k });
                                    self.gen.push(Vec::new());
                                    self.mass_diag.push(None);
                                    dofs.insert(k, di);
                                }
                                None => self.diags.error(id.span(), format!(
                                    "unknown DOF `{id}`; choose from x (longitudinal), y (lateral), z (vertical), roll, pitch, yaw, spin"
                                )),
                            }
                        }
                    }
                    _ => self
                        .diags
                        .error(f.key.span(), "`dofs` takes a list such as `[y, yaw]`"),
                }
            }
            if !seen_dofs {
                self.diags.error(
                    b.name.span(),
                    format!("body `{name}` declares no `dofs`; add e.g. `dofs = [y, yaw];`"),
                );
            }
            let zero = self.a.zero();
            self.body_index.insert(name.clone(), bi);
            self.bodies.push(BodyRec {
                name,
                kind: b.kind,
                x: zero,
                dofs,
            });
        }
    }

    fn body_properties(&mut self, bs: &[ast::BodyDecl]) {
        let mut done = std::collections::HashSet::new();
        for b in bs {
            let name = b.name.text();
            let Some(&bi) = self.body_index.get(&name) else {
                continue;
            };
            if !done.insert(bi) {
                // A duplicate declaration; already reported.
                continue;
            }
            let mut mass = None;
            let mut inertia: [Option<ExprId>; 3] = [None, None, None];
            let mut spin = None;
            let mut frame_forces = true;
            let present: Vec<String> = b.fields.iter().map(|f| f.key.to_string()).collect();
            for f in &b.fields {
                let key = f.key.to_string();
                let (want, ctx) = match key.as_str() {
                    "dofs" => continue,
                    "x" => (Dim::LENGTH, Ctx::Params),
                    "mass" => (Dim::MASS, Ctx::Params),
                    "inertia_roll" | "inertia_pitch" | "inertia_yaw" => (Dim::INERTIA, Ctx::Params),
                    "spin" => (Dim::RATE, Ctx::Any),
                    "moving_frame_forces" => (Dim::ONE, Ctx::Params),
                    _ => {
                        let s = suggest(
                            &key,
                            [
                                "x",
                                "mass",
                                "inertia_roll",
                                "inertia_pitch",
                                "inertia_yaw",
                                "dofs",
                                "spin",
                                "moving_frame_forces",
                            ],
                        );
                        self.err(f.key.span(), format!(
                            "unknown body field `{key}`{}; body fields are `x`, `mass`, `inertia_roll`, `inertia_pitch`, `inertia_yaw`, `dofs`, `spin`, `moving_frame_forces`",
                            did_you_mean(s)
                        ));
                        continue;
                    }
                };
                let Some(id) = self.field_expr(f, want, ctx, &format!("`{key}` of body `{name}`"))
                else {
                    continue;
                };
                match key.as_str() {
                    "x" => self.bodies[bi].x = id,
                    "mass" => mass = Some(id),
                    "inertia_roll" => inertia[0] = Some(id),
                    "inertia_pitch" => inertia[1] = Some(id),
                    "inertia_yaw" => inertia[2] = Some(id),
                    "spin" => spin = Some(id),
                    "moving_frame_forces" => match self.a.as_const(id) {
                        Some(v) if v == 0.0 || v == 1.0 => frame_forces = v == 1.0,
                        _ => self.err(f.key.span(), "`moving_frame_forces` takes 0 (a track body such as a rail head: no centrifugal, gravity or frame-rotation forces) or 1 (the default)"),
                    },
                    _ => {}
                }
            }
            let dofs = self.bodies[bi].dofs.clone();
            for (&k, &di) in &dofs {
                let m = match k {
                    DofKind::Longitudinal | DofKind::Lateral | DofKind::Vertical => ("mass", mass),
                    DofKind::Roll => ("inertia_roll", inertia[0]),
                    DofKind::Pitch | DofKind::Spin => ("inertia_pitch", inertia[1]),
                    DofKind::Yaw => ("inertia_yaw", inertia[2]),
                };
                match m.1 {
                    Some(e) => {
                        self.mass_diag[di] = Some(e);
                        self.check(e, true, format!("{} of body `{name}`", m.0));
                    }
                    None if present.iter().any(|p| p == m.0) => {}
                    None => self.err(
                        b.name.span(),
                        format!(
                            "body `{name}` has a `{}` DOF but no `{}`; add `{} = ...;`",
                            k.name(),
                            m.0,
                            m.0
                        ),
                    ),
                }
            }
            if spin.is_some() && inertia[1].is_none() {
                self.err(b.name.span(), format!("body `{name}` has a `spin` speed but no `inertia_pitch` for its gyroscopic terms"));
            }
            if frame_forces {
                self.inertia_terms(bi, mass, inertia, spin);
            }
        }
    }

    fn declare_contacts(&mut self, cs: &[ast::ContactDecl]) {
        for c in cs {
            let name = c.name.text();
            if self.contacts.contains_key(&name) || self.body_index.contains_key(&name) {
                self.err(
                    c.name.span(),
                    format!("duplicate name `{name}`: a body or contact already has it"),
                );
                continue;
            }
            let Some(bi) = self.body_ref(&c.body) else {
                continue;
            };
            if self.bodies[bi].kind != BodyKind::Wheelset {
                self.err(c.body.span(), format!(
                    "contact `{name}` is on `{}`, which is not a wheelset; declare it with `wheelset {} {{ ... }}` or put the contact on a wheelset",
                    self.bodies[bi].name, self.bodies[bi].name
                ));
                continue;
            }
            let mut profile = None;
            let mut fields: BTreeMap<String, ExprId> = BTreeMap::new();
            for f in &c.fields {
                let key = f.key.to_string();
                let want = match key.as_str() {
                    "profile" => {
                        match &f.value {
                            FieldValue::Str(s) => profile = Some(s.value()),
                            _ => self.err(f.key.span(), "`profile` takes a string naming a profile pair of the deck, e.g. `profile = \"main\";`"),
                        }
                        continue;
                    }
                    "rail_left" | "rail_right" => Dim::LENGTH,
                    "load_left" | "load_right" => Dim::FORCE,
                    _ => {
                        let s = suggest(
                            &key,
                            [
                                "profile",
                                "rail_left",
                                "rail_right",
                                "load_left",
                                "load_right",
                            ],
                        );
                        self.err(f.key.span(), format!(
                            "unknown contact field `{key}`{}; contact fields are `profile`, `rail_left`, `rail_right`, `load_left`, `load_right`",
                            did_you_mean(s)
                        ));
                        continue;
                    }
                };
                if let Some(id) =
                    self.field_expr(f, want, Ctx::Any, &format!("`{key}` of contact `{name}`"))
                {
                    fields.insert(key, id);
                }
            }
            let present: Vec<String> = c.fields.iter().map(|f| f.key.to_string()).collect();
            for req in ["load_left", "load_right"] {
                if !present.iter().any(|p| p == req) {
                    self.err(c.name.span(), format!("contact `{name}` needs `{req} = ...;` (the vertical wheel load, a force)"));
                }
            }
            let y = self.dof_leaf(bi, DofKind::Lateral);
            let yaw = self.dof_leaf(bi, DofKind::Yaw);
            let zero = self.a.zero();
            let rl = fields.get("rail_left").copied().unwrap_or(zero);
            let rr = fields.get("rail_right").copied().unwrap_or(zero);
            let yd = self.rate(y);
            let yawd = self.rate(yaw);
            let rld = self.rate(rl);
            let rrd = self.rate(rr);
            let v = self.a.input(self.speed);
            let kappa = self.a.input(self.track_slot(bi, 0));
            let ql = fields.get("load_left").copied().unwrap_or(zero);
            let qr = fields.get("load_right").copied().unwrap_or(zero);
            let spin_rate = match self.bodies[bi].dofs.get(&DofKind::Spin) {
                Some(&d) => self.a.qd(d),
                None => zero,
            };
            let args = vec![
                y, yaw, yd, yawd, rl, rr, rld, rrd, v, kappa, ql, qr, spin_rate,
            ];
            debug_assert_eq!(args.len(), WHEEL_RAIL_INPUTS.len());
            for (k, &arg) in args.iter().enumerate() {
                if self.contains_ext(arg) {
                    self.err(c.name.span(), format!(
                        "input `{}` of contact `{name}` depends on the output of a contact; contact inputs must be expressions of DOFs, parameters and inputs",
                        WHEEL_RAIL_INPUTS[k].0
                    ));
                }
            }
            let call = self.externals.len();
            self.externals.push(ExtCall {
                slot: call,
                kind: WHEEL_RAIL.to_string(),
                name: name.clone(),
                body: Some(bi),
                profile: Some(profile.unwrap_or_else(|| "main".to_string())),
                args,
                n_outputs: WHEEL_RAIL_OUTPUTS.len(),
            });
            self.contacts.insert(name, call);
            // Virtual work of the contact forces on the wheelset and the rails.
            let spin_angle = match self.bodies[bi].dofs.get(&DofKind::Spin) {
                Some(&d) => self.a.q(d),
                None => zero,
            };
            let pairs = [(y, 0usize), (yaw, 1), (spin_angle, 2), (rl, 3), (rr, 4)];
            for (coord, out) in pairs {
                let force = self.a.ext(call, out);
                self.virtual_work(coord, force, 1.0);
            }
        }
    }

    // -- elements ---------------------------------------------------------------------------

    fn register_element(&mut self, name: &Name) -> bool {
        let t = name.text();
        if self.element_names.contains_key(&t) {
            self.err(name.span(), format!("duplicate element name `{t}`"));
            return false;
        }
        self.element_names.insert(t, name.span());
        true
    }

    fn spring(&mut self, s: &ast::SpringDecl) {
        let name = s.name.text();
        if !self.register_element(&s.name) {
            return;
        }
        let ba = self.point_body(&s.a.body);
        let bb = self.point_body(&s.b.body);
        let (Some(ba), Some(bb)) = (ba, bb) else {
            return;
        };
        if ba == bb {
            let what = match ba {
                Some(i) => format!("body `{}`", self.bodies[i].name),
                None => "the track frame".to_string(),
            };
            self.err(s.b.body.span(), format!("spring `{name}` joins {what} to itself; connect two different bodies (or a body and `track`)"));
            return;
        }
        let ra = self.offset(&s.a, &name);
        let rb = self.offset(&s.b, &name);
        let (Some(ra), Some(rb)) = (ra, rb) else {
            return;
        };
        let (delta, ddim) = match &s.dir {
            Direction::Along(axis) => {
                let Some(n) = self.axis(axis) else { return };
                (
                    self.translational_deflection(ba, ra, bb, rb, n),
                    Dim::LENGTH,
                )
            }
            Direction::AlongVector(v, span) => {
                let mut n = [self.a.zero(); 3];
                for k in 0..3 {
                    match self.expr(&v[k], Ctx::Params) {
                        Some((id, d)) if d.is_one() => n[k] = id,
                        Some((_, d)) => {
                            self.err(
                                v[k].span(),
                                format!("direction components must be dimensionless, found {d}"),
                            );
                            return;
                        }
                        None => return,
                    }
                }
                let sq: Vec<ExprId> = n.iter().map(|&c| self.a.pow(c, 2)).collect();
                let s2 = self.a.add(&sq);
                if self.a.as_const(s2) == Some(0.0) {
                    self.err(*span, "the direction vector is zero");
                    return;
                }
                let norm = self.a.func(Func::Sqrt, s2);
                let inv = self.a.pow(norm, -1);
                let n = [
                    self.a.mul2(n[0], inv),
                    self.a.mul2(n[1], inv),
                    self.a.mul2(n[2], inv),
                ];
                (
                    self.translational_deflection(ba, ra, bb, rb, n),
                    Dim::LENGTH,
                )
            }
            Direction::About(axis) => {
                let ax = axis.to_string();
                let k = match ax.as_str() {
                    "x" => 0,
                    "y" => 1,
                    "z" => 2,
                    _ => {
                        self.err(
                            axis.span(),
                            format!("unknown axis `{ax}`; use `x`, `y` or `z`"),
                        );
                        return;
                    }
                };
                (self.rotational_deflection(ba, bb, k), Dim::ONE)
            }
        };
        self.apply_laws(&name, s.name.span(), &s.fields, delta, ddim, &[]);
    }

    fn element(&mut self, e: &ast::ElementDecl) {
        let name = e.name.text();
        if !self.register_element(&e.name) {
            return;
        }
        let Some(f) = e.fields.iter().find(|f| f.key == "deflection") else {
            self.err(e.name.span(), format!("element `{name}` needs `deflection = EXPR;` (an expression of DOFs and inputs)"));
            return;
        };
        let FieldValue::Expr(de) = &f.value else {
            self.err(f.key.span(), "`deflection` takes an expression");
            return;
        };
        let Some((delta, ddim)) = self.expr(de, Ctx::Any) else {
            return;
        };
        if self.contains_rate_leaf(delta) {
            self.err(de.span(), "a deflection cannot depend on velocities");
            return;
        }
        if self.contains_ext(delta) {
            self.err(de.span(), format!(
                "the deflection of `{name}` uses a contact output; the exact Jacobian would need second derivatives of the contact block. Use contact outputs in `force` values instead, or write the deflection in terms of DOFs"
            ));
            return;
        }
        self.apply_laws(
            &name,
            e.name.span(),
            &e.fields,
            delta,
            ddim,
            &["deflection"],
        );
    }

    fn force(&mut self, f: &ast::ForceDecl) {
        let name = f.name.text();
        if !self.register_element(&f.name) {
            return;
        }
        let Some(bi) = self.body_ref(&f.body) else {
            return;
        };
        let Some(kind) = DofKind::from_name(&f.dof.to_string()) else {
            self.err(
                f.dof.span(),
                format!(
                    "unknown DOF `{}`; choose from x, y, z, roll, pitch, yaw, spin",
                    f.dof
                ),
            );
            return;
        };
        let Some(&di) = self.bodies[bi].dofs.get(&kind) else {
            let declared: Vec<&str> = self.bodies[bi].dofs.keys().map(|k| k.name()).collect();
            self.err(f.dof.span(), format!(
                "force `{name}` acts on `{}.{}`, but body `{}` has no `{}` DOF (declared: {}); add it to the body's `dofs`",
                self.bodies[bi].name, kind.name(), self.bodies[bi].name, kind.name(), list(declared)
            ));
            return;
        };
        let Some((v, d)) = self.expr(&f.value, Ctx::Any) else {
            return;
        };
        let want = Dim::ENERGY.div(kind.dim());
        if d != want {
            self.err(
                f.value.span(),
                format!(
                    "force `{name}` on a {} DOF must have dimension {want}, found {d}",
                    kind.name()
                ),
            );
            return;
        }
        self.gen[di].push(v);
    }

    fn apply_laws(
        &mut self,
        name: &str,
        span: Span,
        fields: &[ast::Field],
        delta: ExprId,
        ddim: Dim,
        skip: &[&str],
    ) {
        let fdim = Dim::ENERGY.div(ddim);
        let kdim = fdim.div(ddim);
        let cdim = kdim.mul(Dim::TIME);
        let delta_dot = self.rate(delta);
        let mut terms: Vec<ExprId> = Vec::new();
        let errors_before = self.diags.len();
        let mut failed = false;
        for f in fields {
            let key = f.key.to_string();
            if skip.contains(&key.as_str()) {
                continue;
            }
            let what = format!("`{key}` of element `{name}`");
            match (key.as_str(), &f.value) {
                ("k", FieldValue::Expr(_)) => {
                    if let Some(k) = self.field_expr(f, kdim, Ctx::Any, &what) {
                        self.check_if_params(k, false, format!("stiffness `k` of `{name}`"));
                        terms.push(self.a.mul2(k, delta));
                    } else {
                        failed = true;
                    }
                }
                ("c", FieldValue::Expr(_)) => {
                    if let Some(c) = self.field_expr(f, cdim, Ctx::Any, &what) {
                        self.check_if_params(c, false, format!("damping `c` of `{name}`"));
                        terms.push(self.a.mul2(c, delta_dot));
                    } else {
                        failed = true;
                    }
                }
                ("preload", FieldValue::Expr(_)) => {
                    if let Some(p) = self.field_expr(f, fdim, Ctx::Any, &what) {
                        terms.push(p);
                    } else {
                        failed = true;
                    }
                }
                ("bumpstop", FieldValue::Law { args }) => {
                    let Some(a) =
                        self.law_args(name, "bumpstop", args, &[("clearance", ddim), ("k", kdim)])
                    else {
                        failed = true;
                        continue;
                    };
                    let (clr, k) = (a[0], a[1]);
                    self.check_if_params(clr, false, format!("bump-stop clearance of `{name}`"));
                    let over = self.a.sub(delta, clr);
                    let ndelta = self.a.neg(delta);
                    let under = self.a.sub(ndelta, clr);
                    let fo = self.a.mul2(k, over);
                    let plus = self.a.add2(delta, clr);
                    let fu = self.a.mul2(k, plus);
                    let zero = self.a.zero();
                    let inner = self.a.select(under, fu, zero);
                    terms.push(self.a.select(over, fo, inner));
                }
                ("table", FieldValue::Law { args }) => {
                    if let Some(t) = self.table_law(name, args, ddim, fdim) {
                        terms.push(self.a.table(t, delta));
                    }
                }
                ("friction", FieldValue::Law { args }) => {
                    let smooth = args.iter().any(|(k, _)| k == "smooth");
                    let spec: &[(&str, Dim)] = if smooth {
                        &[("limit", fdim), ("k", kdim), ("smooth", Dim::ONE)]
                    } else {
                        &[("limit", fdim), ("k", kdim)]
                    };
                    let Some(a) = self.law_args(name, "friction", args, spec) else {
                        continue;
                    };
                    let (lim, k) = (a[0], a[1]);
                    self.check_if_params(lim, true, format!("breakaway limit of `{name}`"));
                    let kd = self.a.mul2(k, delta);
                    self.breakaways.push(crate::program::Breakaway {
                        name: name.to_string(),
                        demand: kd,
                        limit: lim,
                    });
                    if smooth {
                        // lim * tanh(k δ / lim): elastic at small deflection, saturating at ±lim.
                        let il = self.a.pow(lim, -1);
                        let arg = self.a.mul2(kd, il);
                        let th = self.a.func(Func::Tanh, arg);
                        terms.push(self.a.mul2(lim, th));
                    } else {
                        let nl = self.a.neg(lim);
                        let lo = self.a.max(kd, nl);
                        terms.push(self.a.min(lo, lim));
                    }
                }
                ("coulomb", FieldValue::Law { args }) => {
                    let Some(a) = self.law_args(
                        name,
                        "coulomb",
                        args,
                        &[("limit", fdim), ("speed", ddim.div(Dim::TIME))],
                    ) else {
                        continue;
                    };
                    let (lim, v) = (a[0], a[1]);
                    self.check_if_params(v, true, format!("regularisation speed of `{name}`"));
                    let iv = self.a.pow(v, -1);
                    let arg = self.a.mul2(delta_dot, iv);
                    let th = self.a.func(Func::Tanh, arg);
                    terms.push(self.a.mul2(lim, th));
                }
                _ => {
                    let s = suggest(
                        &key,
                        [
                            "k", "c", "preload", "bumpstop", "table", "friction", "coulomb",
                        ],
                    );
                    self.err(f.key.span(), format!(
                        "unknown element field `{key}`{}; use `k = ...;`, `c = ...;`, `preload = ...;`, `bumpstop(clearance = .., k = ..);`, `table(x = [..], f = [..]);`, `friction(limit = .., k = ..[, smooth = 1]);` or `coulomb(limit = .., speed = ..);`",
                        did_you_mean(s)
                    ));
                }
            }
        }
        if terms.is_empty() {
            if failed || self.diags.len() > errors_before {
                return;
            }
            self.err(span, format!("element `{name}` has no constitutive law; add e.g. `k = ...;` and/or `c = ...;`"));
            return;
        }
        let force = self.a.add(&terms);
        self.virtual_work(delta, force, -1.0);
    }

    fn law_args(
        &mut self,
        name: &str,
        law: &str,
        args: &[(syn::Ident, FieldValue)],
        spec: &[(&str, Dim)],
    ) -> Option<Vec<ExprId>> {
        let mut out = vec![None; spec.len()];
        let mut ok = true;
        for (k, v) in args {
            let key = k.to_string();
            let Some(pos) = spec.iter().position(|(n, _)| *n == key) else {
                let names: Vec<&str> = spec.iter().map(|(n, _)| *n).collect();
                self.err(
                    k.span(),
                    format!(
                        "`{law}` of `{name}` has no argument `{key}`; its arguments are {}",
                        list(names)
                    ),
                );
                ok = false;
                continue;
            };
            let FieldValue::Expr(e) = v else {
                self.err(k.span(), format!("`{key}` takes an expression"));
                ok = false;
                continue;
            };
            match self.expr(e, Ctx::Any) {
                Some((id, d)) if d == spec[pos].1 => out[pos] = Some(id),
                Some((_, d)) => {
                    self.err(
                        e.span(),
                        format!(
                            "`{key}` of `{law}` in `{name}` must have dimension {}, found {d}{}",
                            spec[pos].1,
                            pound_hint_expr(e, d, spec[pos].1)
                        ),
                    );
                    ok = false;
                }
                None => ok = false,
            }
        }
        for (i, (n, _)) in spec.iter().enumerate() {
            if out[i].is_none() && ok {
                self.err(
                    args.first()
                        .map(|a| a.0.span())
                        .unwrap_or_else(Span::call_site),
                    format!("`{law}` of `{name}` is missing `{n} = ...`"),
                );
                ok = false;
            }
        }
        if ok {
            Some(out.into_iter().map(|x| x.expect("checked")).collect())
        } else {
            None
        }
    }

    fn table_law(
        &mut self,
        name: &str,
        args: &[(syn::Ident, FieldValue)],
        ddim: Dim,
        fdim: Dim,
    ) -> Option<usize> {
        let mut xs = None;
        let mut fs = None;
        for (k, v) in args {
            let key = k.to_string();
            let want = match key.as_str() {
                "x" => ddim,
                "f" => fdim,
                _ => {
                    self.err(k.span(), format!("`table` of `{name}` takes `x = [..]` (deflections) and `f = [..]` (forces)"));
                    return None;
                }
            };
            let FieldValue::List(es) = v else {
                self.err(
                    k.span(),
                    format!(
                        "`{key}` takes a list of numbers with units, e.g. `[0 mm, 25 mm, 65 mm]`"
                    ),
                );
                return None;
            };
            let mut vals = Vec::new();
            for e in es {
                let (id, d) = self.expr(e, Ctx::Params)?;
                if d != want {
                    self.err(e.span(), format!("table `{key}` values of `{name}` must have dimension {want}, found {d}"));
                    return None;
                }
                match self.a.as_const(id) {
                    Some(c) => vals.push(c),
                    None => {
                        self.err(e.span(), "table entries must be constants");
                        return None;
                    }
                }
            }
            if key == "x" {
                xs = Some((vals, k.span()));
            } else {
                fs = Some((vals, k.span()));
            }
        }
        let (Some((x, xspan)), Some((f, _))) = (xs, fs) else {
            self.err(
                Span::call_site(),
                format!("`table` of `{name}` needs both `x = [..]` and `f = [..]`"),
            );
            return None;
        };
        if x.len() != f.len() || x.len() < 2 {
            self.err(xspan, format!("`table` of `{name}` needs at least two points and as many `x` as `f` values (found {} and {})", x.len(), f.len()));
            return None;
        }
        if x.windows(2).any(|w| w[1] <= w[0]) {
            self.err(
                xspan,
                format!("`table` of `{name}`: `x` must be strictly increasing"),
            );
            return None;
        }
        Some(self.a.add_table(crate::sym::expr_table(x, f)))
    }

    // -- kinematics -------------------------------------------------------------------------

    fn point_body(&mut self, n: &Name) -> Option<Option<usize>> {
        if n.text() == "track" {
            return Some(None);
        }
        self.body_ref(n).map(Some)
    }

    fn offset(&mut self, p: &ast::Point, name: &str) -> Option<[ExprId; 3]> {
        let Some(o) = &p.offset else {
            let z = self.a.zero();
            return Some([z, z, z]);
        };
        let mut r = [self.a.zero(); 3];
        for k in 0..3 {
            let (id, d) = self.expr(&o[k], Ctx::Params)?;
            if d != Dim::LENGTH {
                self.err(
                    o[k].span(),
                    format!(
                        "attachment coordinates of `{name}` must be lengths, found {d}{}",
                        zero_hint(&o[k])
                    ),
                );
                return None;
            }
            r[k] = id;
        }
        Some(r)
    }

    fn axis(&mut self, axis: &syn::Ident) -> Option<[ExprId; 3]> {
        let (z, o) = (self.a.zero(), self.a.one());
        match axis.to_string().as_str() {
            "x" => Some([o, z, z]),
            "y" => Some([z, o, z]),
            "z" => Some([z, z, o]),
            other => {
                self.err(
                    axis.span(),
                    format!("unknown axis `{other}`; use `x`, `y`, `z` or a vector `(nx, ny, nz)`"),
                );
                None
            }
        }
    }

    fn track_slot(&self, body: usize, k: usize) -> usize {
        self.track_slot0 + 4 * body + k
    }

    fn dof_leaf(&mut self, body: usize, k: DofKind) -> ExprId {
        match self.bodies[body].dofs.get(&k) {
            Some(&d) => self.a.q(d),
            None => self.a.zero(),
        }
    }

    /// Point of body `b` with offset `r` in `b`'s own track frame.
    fn local_point(&mut self, b: Option<usize>, r: [ExprId; 3]) -> [ExprId; 3] {
        let Some(b) = b else { return r };
        let x = self.dof_leaf(b, DofKind::Longitudinal);
        let y = self.dof_leaf(b, DofKind::Lateral);
        let z = self.dof_leaf(b, DofKind::Vertical);
        let ph = self.dof_leaf(b, DofKind::Roll);
        let th = self.dof_leaf(b, DofKind::Pitch);
        let ps = self.dof_leaf(b, DofKind::Yaw);
        let a = &mut self.a;
        let t1 = a.mul2(th, r[2]);
        let t2 = a.mul2(ps, r[1]);
        let nt2 = a.neg(t2);
        let px = a.add(&[r[0], x, t1, nt2]);
        let t3 = a.mul2(ps, r[0]);
        let t4 = a.mul2(ph, r[2]);
        let nt4 = a.neg(t4);
        let py = a.add(&[r[1], y, t3, nt4]);
        let t5 = a.mul2(ph, r[1]);
        let t6 = a.mul2(th, r[0]);
        let nt6 = a.neg(t6);
        let pz = a.add(&[r[2], z, t5, nt6]);
        [px, py, pz]
    }

    /// Relative yaw `Δθ`, roll `Δφ` and lateral origin offset of frame `b` seen from frame `a`.
    fn frame_relation(&mut self, fa: usize, fb: usize) -> (ExprId, ExprId, ExprId, ExprId) {
        let xa = self.bodies[fa].x;
        let xb = self.bodies[fb].x;
        let d = self.a.sub(xb, xa);
        let ka = self.a.input(self.track_slot(fa, 0));
        let kb = self.a.input(self.track_slot(fb, 0));
        let pa = self.a.input(self.track_slot(fa, 2));
        let pb = self.a.input(self.track_slot(fb, 2));
        let a = &mut self.a;
        let ksum = a.add2(ka, kb);
        let m = a.num(-0.5);
        let dtheta = a.mul(&[m, ksum, d]);
        let dphi = a.sub(pb, pa);
        let c3 = a.num(1.0 / 3.0);
        let c6 = a.num(1.0 / 6.0);
        let ka3 = a.mul2(c3, ka);
        let kb6 = a.mul2(c6, kb);
        let kk = a.add2(ka3, kb6);
        let d2 = a.pow(d, 2);
        let neg = a.num(-1.0);
        let oy = a.mul(&[neg, d2, kk]);
        (dtheta, dphi, oy, d)
    }

    fn translational_deflection(
        &mut self,
        ba: Option<usize>,
        ra: [ExprId; 3],
        bb: Option<usize>,
        rb: [ExprId; 3],
        n: [ExprId; 3],
    ) -> ExprId {
        let pa = self.local_point(ba, ra);
        let pb_local = self.local_point(bb, rb);
        let (pb, nominal_dx) = match (ba, bb) {
            (Some(fa), Some(fb)) => {
                let (dth, dph, oy, d) = self.frame_relation(fa, fb);
                let a = &mut self.a;
                let t = a.mul2(dth, rb[1]);
                let nt = a.neg(t);
                let px = a.add(&[d, pb_local[0], nt]);
                let t1 = a.mul2(dth, rb[0]);
                let t2 = a.mul2(dph, rb[2]);
                let nt2 = a.neg(t2);
                let py = a.add(&[oy, pb_local[1], t1, nt2]);
                let t3 = a.mul2(dph, rb[1]);
                let pz = a.add2(pb_local[2], t3);
                ([px, py, pz], d)
            }
            _ => (pb_local, self.a.zero()),
        };
        // Deflection less its reference value.
        let a = &mut self.a;
        let mut terms = Vec::new();
        for k in 0..3 {
            let diff = a.sub(pb[k], pa[k]);
            let nomb = if k == 0 {
                a.add2(nominal_dx, rb[0])
            } else {
                rb[k]
            };
            let nom = a.sub(nomb, ra[k]);
            let rel = a.sub(diff, nom);
            terms.push(a.mul2(n[k], rel));
        }
        a.add(&terms)
    }

    fn rotational_deflection(
        &mut self,
        ba: Option<usize>,
        bb: Option<usize>,
        axis: usize,
    ) -> ExprId {
        let kinds: &[DofKind] = match axis {
            0 => &[DofKind::Roll],
            1 => &[DofKind::Pitch, DofKind::Spin],
            _ => &[DofKind::Yaw],
        };
        let rot = |s: &mut Self, b: Option<usize>| -> ExprId {
            let Some(b) = b else { return s.a.zero() };
            let leaves: Vec<ExprId> = kinds.iter().map(|&k| s.dof_leaf(b, k)).collect();
            s.a.add(&leaves)
        };
        let ra = rot(self, ba);
        let rb = rot(self, bb);
        let frame = match (ba, bb) {
            (Some(fa), Some(fb)) => {
                let (dth, dph, _, _) = self.frame_relation(fa, fb);
                match axis {
                    0 => dph,
                    2 => dth,
                    _ => self.a.zero(),
                }
            }
            _ => self.a.zero(),
        };
        let s = self.a.add2(rb, frame);
        self.a.sub(s, ra)
    }

    // -- forces -----------------------------------------------------------------------------

    /// Add `sign · F · ∂coord/∂q_k` to every equation `k`.
    /// The arguments of the external calls declared so far, for [`Diff`] (cached: the calls are
    /// all declared before the first element, and copying them per element would make a model
    /// with many contacts quadratic).
    fn ext_args(&mut self) -> std::rc::Rc<Vec<Vec<ExprId>>> {
        if self.ext_args.len() != self.externals.len() {
            self.ext_args =
                std::rc::Rc::new(self.externals.iter().map(|e| e.args.clone()).collect());
        }
        std::rc::Rc::clone(&self.ext_args)
    }

    /// Add `sign · F · ∂coord/∂q_k` to every equation `k` (only the DOFs `coord` contains).
    fn virtual_work(&mut self, coord: ExprId, force: ExprId, sign: f64) {
        let args = self.ext_args();
        let mut diff = Diff::new(&args);
        for v in diff.vars(&self.a, coord).iter() {
            let Var::Q(k) = *v else { continue };
            let dk = diff.d(&mut self.a, coord, *v);
            if self.a.is_zero(dk) {
                continue;
            }
            let s = self.a.num(sign);
            let t = self.a.mul(&[s, force, dk]);
            self.gen[k as usize].push(t);
        }
    }

    /// Time derivative of an expression along the motion and the track inputs (only the
    /// variables it contains are visited, in the order DOFs, then inputs).
    fn rate(&mut self, e: ExprId) -> ExprId {
        let args = self.ext_args();
        let mut diff = Diff::new(&args);
        let mut terms = Vec::new();
        let vars = diff.vars(&self.a, e);
        for v in vars.iter() {
            let Var::Q(k) = *v else { continue };
            let dk = diff.d(&mut self.a, e, *v);
            if !self.a.is_zero(dk) {
                let qd = self.a.qd(k as usize);
                terms.push(self.a.mul2(dk, qd));
            }
        }
        for v in vars.iter() {
            let Var::Input(j) = *v else { continue };
            let j = j as usize;
            let rate_slot = match &self.inputs[j] {
                InputKind::Speed => Some(self.accel),
                InputKind::Curvature(b) => Some(self.track_slot(*b, 1)),
                InputKind::Cant(b) => Some(self.track_slot(*b, 3)),
                // Each user input's rate slot follows it (see `declare_inputs`).
                InputKind::User { rate: false, .. } => Some(j + 1),
                _ => None,
            };
            let Some(rs) = rate_slot else { continue };
            let dj = diff.d(&mut self.a, e, Var::Input(j as u32));
            if !self.a.is_zero(dj) {
                let r = self.a.input(rs);
                terms.push(self.a.mul2(dj, r));
            }
        }
        self.a.add(&terms)
    }

    fn inertia_terms(
        &mut self,
        bi: usize,
        mass: Option<ExprId>,
        inertia: [Option<ExprId>; 3],
        spin: Option<ExprId>,
    ) {
        let dofs = self.bodies[bi].dofs.clone();
        let v = self.a.input(self.speed);
        let vdot = self.a.input(self.accel);
        let kappa = self.a.input(self.track_slot(bi, 0));
        let kdot = self.a.input(self.track_slot(bi, 1));
        let phi = self.a.input(self.track_slot(bi, 2));
        let g = self.a.num(GRAVITY);
        let v2 = self.a.pow(v, 2);
        let cphi = self.a.func(Func::Cos, phi);
        let sphi = self.a.func(Func::Sin, phi);
        if let Some(m) = mass {
            if let Some(&d) = dofs.get(&DofKind::Lateral) {
                let a = &mut self.a;
                let cf = a.mul(&[v2, kappa, cphi]);
                let gs = a.mul2(g, sphi);
                let s = a.sub(cf, gs);
                let t = a.mul2(m, s);
                self.gen[d].push(t);
            }
            if let Some(&d) = dofs.get(&DofKind::Vertical) {
                let a = &mut self.a;
                let gc = a.mul2(g, cphi);
                let cs = a.mul(&[v2, kappa, sphi]);
                let s = a.add2(gc, cs);
                let m1 = a.num(-1.0);
                let t = a.mul(&[m1, m, s]);
                self.gen[d].push(t);
            }
            if let Some(&d) = dofs.get(&DofKind::Longitudinal) {
                let m1 = self.a.num(-1.0);
                let t = self.a.mul(&[m1, m, vdot]);
                self.gen[d].push(t);
            }
        }
        if let (Some(iz), Some(&d)) = (inertia[2], dofs.get(&DofKind::Yaw)) {
            let a = &mut self.a;
            let t1 = a.mul2(vdot, kappa);
            let t2 = a.mul2(v, kdot);
            let s = a.add2(t1, t2);
            let t = a.mul2(iz, s);
            self.gen[d].push(t);
        }
        if let (Some(om), Some(iy)) = (spin, inertia[1]) {
            if let Some(&d) = dofs.get(&DofKind::Roll) {
                let yawd = match dofs.get(&DofKind::Yaw) {
                    Some(&y) => self.a.qd(y),
                    None => self.a.zero(),
                };
                let a = &mut self.a;
                let vk = a.mul2(v, kappa);
                let abs_yaw_rate = a.sub(yawd, vk);
                let t = a.mul(&[iy, om, abs_yaw_rate]);
                self.gen[d].push(t);
            }
            if let (Some(&d), Some(&r)) = (dofs.get(&DofKind::Yaw), dofs.get(&DofKind::Roll)) {
                let rd = self.a.qd(r);
                let m1 = self.a.num(-1.0);
                let t = self.a.mul(&[m1, iy, om, rd]);
                self.gen[d].push(t);
            }
            if let Some(&d) = dofs.get(&DofKind::Spin) {
                let omd = self.rate(om);
                let m1 = self.a.num(-1.0);
                let t = self.a.mul(&[m1, iy, omd]);
                self.gen[d].push(t);
            }
        }
    }

    // -- expressions ------------------------------------------------------------------------

    fn unit(&mut self, u: &ast::UnitExpr) -> Option<Compound> {
        let mut c = Compound::ONE;
        for (sym, p) in &u.factors {
            let s = sym.to_string();
            match units::unit(&s) {
                Some(unit) => match c.times(unit, *p) {
                    Some(t) => c = t,
                    None => {
                        self.err(sym.span(), format!("the power of unit `{s}` is out of range (dimension exponents must stay within ±127)"));
                        return None;
                    }
                },
                None => {
                    let sg = suggest(&s, units::UNITS.iter().map(|u| u.symbol));
                    self.err(
                        sym.span(),
                        format!(
                            "unknown unit `{s}`{}; known units: {}",
                            did_you_mean(sg),
                            units::unit_symbols()
                        ),
                    );
                    return None;
                }
            }
        }
        Some(c)
    }

    fn field_expr(&mut self, f: &ast::Field, want: Dim, ctx: Ctx, what: &str) -> Option<ExprId> {
        let FieldValue::Expr(e) = &f.value else {
            self.err(f.key.span(), format!("{what} takes an expression"));
            return None;
        };
        let (id, d) = self.expr(e, ctx)?;
        if d != want {
            self.err(
                e.span(),
                format!(
                    "{what} must have dimension {want}, found {d}{}",
                    pound_hint_expr(e, d, want)
                ),
            );
            return None;
        }
        Some(id)
    }

    fn body_ref(&mut self, n: &Name) -> Option<usize> {
        let t = n.text();
        if let Some(&b) = self.body_index.get(&t) {
            return Some(b);
        }
        if self.silent_bodies.contains(&t) {
            return None;
        }
        let names: Vec<&str> = self.body_index.keys().map(|s| s.as_str()).collect();
        let mut sorted = names.clone();
        sorted.sort();
        let s = suggest(&t, names.iter().copied());
        let msg = format!(
            "unknown body `{t}`{}; declared bodies are: {}",
            did_you_mean(s),
            list(sorted)
        );
        self.err(n.span(), msg);
        None
    }

    fn is_constant(&self, id: ExprId) -> bool {
        self.a.as_const(id).is_some()
    }

    fn leaves(&self, id: ExprId, pred: &dyn Fn(&Node) -> bool) -> bool {
        let mut stack = vec![id];
        let mut seen = std::collections::HashSet::new();
        while let Some(n) = stack.pop() {
            if !seen.insert(n) {
                continue;
            }
            if pred(self.a.node(n)) {
                return true;
            }
            stack.extend(self.a.children(n));
        }
        false
    }

    fn contains_ext(&self, id: ExprId) -> bool {
        self.leaves(id, &|n| matches!(n, Node::Ext { .. } | Node::ExtJac { .. }))
    }

    fn contains_rate_leaf(&self, id: ExprId) -> bool {
        self.leaves(id, &|n| matches!(n, Node::Qd(_)))
    }

    fn params_only(&self, id: ExprId) -> bool {
        !self.leaves(id, &|n| {
            !matches!(
                n,
                Node::Const(_)
                    | Node::Param(_)
                    | Node::Add(_)
                    | Node::Mul(_)
                    | Node::Pow(..)
                    | Node::Func(..)
                    | Node::Select(..)
            )
        })
    }

    fn check(&mut self, e: ExprId, strict: bool, what: String) {
        let mut used: Vec<String> = Vec::new();
        let mut stack = vec![e];
        while let Some(n) = stack.pop() {
            if let Node::Param(i) = self.a.node(n) {
                let name = format!("`{}`", self.params[*i as usize].name);
                if !used.contains(&name) {
                    used.push(name);
                }
            }
            stack.extend(self.a.children(n));
        }
        let what = if used.is_empty() {
            what
        } else {
            format!("{what} (from {})", used.join(", "))
        };
        if self.params_only(e) && !self.is_constant(e) {
            self.checks.push(ParamCheck {
                expr: e,
                strict,
                what,
            });
        } else if let Some(c) = self.a.as_const(e) {
            let bad = if strict { c <= 0.0 } else { c < 0.0 };
            if bad {
                let span = Span::call_site();
                self.err(
                    span,
                    format!(
                        "{what} is {c}, but must be {}",
                        if strict { "positive" } else { "non-negative" }
                    ),
                );
            }
        }
    }

    fn check_if_params(&mut self, e: ExprId, strict: bool, what: String) {
        if self.params_only(e) {
            self.check(e, strict, what);
        }
    }

    fn let_value(&mut self, name: &str, span: Span) -> Option<(ExprId, Dim)> {
        match self.lets.get(name) {
            Some(LetState::Done(v)) => *v,
            Some(LetState::Busy) => {
                self.err(
                    span,
                    format!("`let {name}` refers to itself (directly or through other `let`s)"),
                );
                None
            }
            Some(LetState::Pending(i)) => {
                let i = *i;
                if self.let_depth >= MAX_LET_CHAIN {
                    self.err(
                        span,
                        format!(
                            "`let {name}` ends a chain of more than {MAX_LET_CHAIN} `let`s, each \
                             defined by the next (the limit): shorten the chain"
                        ),
                    );
                    return None;
                }
                self.lets.insert(name.to_string(), LetState::Busy);
                let decl = self.let_decls[i].clone();
                self.let_depth += 1;
                let mut v = self.expr(&decl.value, Ctx::Any);
                self.let_depth -= 1;
                if let (Some((_, d)), Some((unit, what, key))) = (v, self.bound.get(name).cloned())
                {
                    if let Some(want) = self.unit(&unit).map(|c| c.dim) {
                        if d != want {
                            self.err(
                                key,
                                format!(
                                    "{what} must have dimension {want}, found {d}{}",
                                    pound_hint_expr(&decl.value, d, want)
                                ),
                            );
                            v = None;
                        }
                    }
                }
                self.lets.insert(name.to_string(), LetState::Done(v));
                v
            }
            None => None,
        }
    }

    fn expr(&mut self, e: &Expr, ctx: Ctx) -> Option<(ExprId, Dim)> {
        match e {
            Expr::Num { value, unit, .. } => {
                let c = match unit {
                    Some(u) => self.unit(u)?,
                    None => Compound::ONE,
                };
                Some((self.a.num(value * c.factor), c.dim))
            }
            Expr::Var(n) => self.var(n, ctx),
            Expr::Field { base, field } => self.field(base, field, ctx),
            Expr::Call { func, args } => self.call(func, args, ctx),
            Expr::Unary {
                op: UnOp::Neg,
                expr,
                ..
            } => {
                let (x, d) = self.expr(expr, ctx)?;
                Some((self.a.neg(x), d))
            }
            Expr::Binary { op, lhs, rhs, span } => {
                let l = self.expr(lhs, ctx);
                let r = self.expr(rhs, ctx);
                let ((l, dl), (r, dr)) = (l?, r?);
                match op {
                    BinOp::Add | BinOp::Sub => {
                        if dl != dr {
                            self.err(
                                *span,
                                format!(
                                    "dimension mismatch: cannot {} {dl} and {dr}{}",
                                    if *op == BinOp::Add { "add" } else { "subtract" },
                                    zero_hint(rhs)
                                ),
                            );
                            return None;
                        }
                        let v = if *op == BinOp::Add {
                            self.a.add2(l, r)
                        } else {
                            self.a.sub(l, r)
                        };
                        Some((v, dl))
                    }
                    BinOp::Mul => match dl.checked_mul(dr) {
                        Some(d) => Some((self.a.mul2(l, r), d)),
                        None => {
                            self.err(*span, format!("the dimension of this product ({dl} times {dr}) is out of range (exponents must stay within ±127)"));
                            None
                        }
                    },
                    BinOp::Div => {
                        if self.a.as_const(r) == Some(0.0) {
                            self.err(*span, "division by zero");
                            return None;
                        }
                        match dl.checked_div(dr) {
                            Some(d) => Some((self.a.div(l, r), d)),
                            None => {
                                self.err(*span, format!("the dimension of this quotient ({dl} over {dr}) is out of range (exponents must stay within ±127)"));
                                None
                            }
                        }
                    }
                }
            }
            Expr::Pow { base, exp, span } => {
                let (b, d) = self.expr(base, ctx)?;
                match d.checked_pow(*exp) {
                    Some(dp) => Some((self.a.pow(b, *exp), dp)),
                    None => {
                        self.err(*span, format!("the dimension of `({d})^{exp}` is out of range (exponents must stay within ±127)"));
                        None
                    }
                }
            }
        }
    }

    fn var(&mut self, n: &Name, ctx: Ctx) -> Option<(ExprId, Dim)> {
        let span = n.span();
        if !n.index.is_empty() {
            let t = n.text();
            if self.lets.contains_key(&t) {
                let v = self.let_value(&t, span)?;
                if ctx == Ctx::Params && !self.params_only(v.0) {
                    self.err(span, format!("`{t}` depends on DOFs or inputs, but this field must be a parameter expression"));
                    return None;
                }
                return Some(v);
            }
            if let Some(&(i, _, d)) = self.user_inputs.get(&t) {
                if ctx == Ctx::Params {
                    self.err(span, format!("`{t}` is an input, but this field must be a parameter expression (body positions, masses and inertias are constant)"));
                    return None;
                }
                return Some((self.a.input(i), d));
            }
            if self.body_index.contains_key(&t) || self.contacts.contains_key(&t) {
                self.err(span, format!("`{t}` is a body or contact; refer to one of its coordinates or outputs, e.g. `{t}.y`"));
            } else {
                self.err(
                    span,
                    format!("unknown name `{t}`; only bodies, contacts, elements, `let`s and inputs are indexed"),
                );
            }
            return None;
        }
        let name = n.base.to_string();
        if self.lets.contains_key(&name) {
            let v = self.let_value(&name, span)?;
            if ctx == Ctx::Params && !self.params_only(v.0) {
                self.err(span, format!("`{name}` depends on DOFs or inputs, but this field must be a parameter expression"));
                return None;
            }
            return Some(v);
        }
        if let Some(&i) = self.param_index.get(&name) {
            if self.poisoned_params.contains(&i) {
                return None;
            }
            return Some((self.a.param(i), self.params[i].dim));
        }
        match name.as_str() {
            "g" => return Some((self.a.num(GRAVITY), Dim::ACCELERATION)),
            "pi" => return Some((self.a.num(std::f64::consts::PI), Dim::ONE)),
            _ => {}
        }
        if ctx == Ctx::Params && (name == "V" || self.user_inputs.contains_key(&name)) {
            self.err(span, format!("`{name}` is an input, but this field must be a parameter expression (body positions, masses and inertias are constant)"));
            return None;
        }
        if name == "V" {
            return Some((self.a.input(self.speed), Dim::VELOCITY));
        }
        if let Some(&(i, _, d)) = self.user_inputs.get(&name) {
            return Some((self.a.input(i), d));
        }
        if self.body_index.contains_key(&name) || self.contacts.contains_key(&name) {
            self.err(span, format!("`{name}` is a body or contact; refer to one of its coordinates or outputs, e.g. `{name}.y`"));
            return None;
        }
        let mut cands: Vec<&str> = self.param_index.keys().map(|s| s.as_str()).collect();
        cands.extend(self.lets.keys().map(|s| s.as_str()));
        cands.extend(self.user_inputs.keys().map(|s| s.as_str()));
        cands.extend(["V", "g", "pi"]);
        let s = suggest(&name, cands.iter().copied());
        let mut params: Vec<&str> = self.param_index.keys().map(|s| s.as_str()).collect();
        params.sort();
        let msg = format!(
            "unknown parameter or name `{name}`{}; declare it with `param {name}: UNIT;` (declared parameters: {})",
            did_you_mean(s),
            list(params)
        );
        self.err(span, msg);
        None
    }

    fn field(&mut self, base: &Name, field: &syn::Ident, ctx: Ctx) -> Option<(ExprId, Dim)> {
        let t = base.text();
        let fname = field.to_string();
        if ctx == Ctx::Params {
            self.err(field.span(), format!("`{t}.{fname}` is a coordinate or output, but this field must be a parameter expression"));
            return None;
        }
        if let Some(&call) = self.contacts.get(&t) {
            return match WHEEL_RAIL_OUTPUTS.iter().position(|(n, _)| *n == fname) {
                Some(k) => Some((self.a.ext(call, k), WHEEL_RAIL_OUTPUTS[k].1)),
                None => {
                    let names: Vec<&str> = WHEEL_RAIL_OUTPUTS.iter().map(|(n, _)| *n).collect();
                    self.err(
                        field.span(),
                        format!(
                            "contact `{t}` has no output `{fname}`; its outputs are {}",
                            list(names)
                        ),
                    );
                    None
                }
            };
        }
        let bi = self.body_ref(base)?;
        let Some(kind) = DofKind::from_name(&fname) else {
            self.err(
                field.span(),
                format!("`{fname}` is not a coordinate; use x, y, z, roll, pitch, yaw or spin"),
            );
            return None;
        };
        match self.bodies[bi].dofs.get(&kind) {
            Some(&d) => Some((self.a.q(d), kind.dim())),
            None => {
                let mut declared: Vec<&str> =
                    self.bodies[bi].dofs.keys().map(|k| k.name()).collect();
                declared.sort();
                let msg = format!(
                    "body `{t}` has no `{}` DOF (declared: {}); add `{}` to its `dofs` list",
                    kind.name(),
                    list(declared),
                    kind.name()
                );
                self.err(field.span(), msg);
                None
            }
        }
    }

    fn call(&mut self, func: &syn::Ident, args: &[Expr], ctx: Ctx) -> Option<(ExprId, Dim)> {
        let f = func.to_string();
        let span = func.span();
        let arity = |s: &mut Self, n: usize| -> bool {
            if args.len() != n {
                s.err(
                    span,
                    format!(
                        "`{f}` takes {n} argument{}, found {}",
                        if n == 1 { "" } else { "s" },
                        args.len()
                    ),
                );
                false
            } else {
                true
            }
        };
        match f.as_str() {
            "kappa" | "cant" | "cant_deficiency" => {
                if !arity(self, 1) {
                    return None;
                }
                if ctx == Ctx::Params {
                    self.err(span, format!("`{f}(..)` is a track input, but this field must be a parameter expression"));
                    return None;
                }
                let Expr::Var(n) = &args[0] else {
                    self.err(
                        args[0].span(),
                        format!("`{f}` takes a body name, e.g. `{f}(frame)`"),
                    );
                    return None;
                };
                let b = self.body_ref(n)?;
                let kappa = self.a.input(self.track_slot(b, 0));
                let phi = self.a.input(self.track_slot(b, 2));
                match f.as_str() {
                    "kappa" => Some((kappa, Dim::CURVATURE)),
                    "cant" => Some((phi, Dim::ONE)),
                    _ => {
                        let v = self.a.input(self.speed);
                        let v2 = self.a.pow(v, 2);
                        let ig = self.a.num(1.0 / GRAVITY);
                        let t = self.a.mul(&[v2, kappa, ig]);
                        Some((self.a.sub(t, phi), Dim::ONE))
                    }
                }
            }
            "sin" | "cos" | "tan" | "exp" | "ln" | "tanh" | "atan" | "sqrt" | "abs" | "sign"
            | "step" => {
                if !arity(self, 1) {
                    return None;
                }
                let (x, d) = self.expr(&args[0], ctx)?;
                let func = match f.as_str() {
                    "sin" => Func::Sin,
                    "cos" => Func::Cos,
                    "tan" => Func::Tan,
                    "exp" => Func::Exp,
                    "ln" => Func::Ln,
                    "tanh" => Func::Tanh,
                    "atan" => Func::Atan,
                    "sqrt" => Func::Sqrt,
                    "abs" => Func::Abs,
                    "sign" => Func::Sign,
                    _ => Func::Step,
                };
                let out_dim = match func {
                    Func::Sqrt => match d.sqrt() {
                        Some(h) => h,
                        None => {
                            self.err(args[0].span(), format!("cannot take the square root of {d}: its exponents are not all even"));
                            return None;
                        }
                    },
                    Func::Abs => d,
                    Func::Sign | Func::Step => Dim::ONE,
                    _ => {
                        if !d.is_one() {
                            self.err(
                                args[0].span(),
                                format!("`{f}` needs a dimensionless argument, found {d}"),
                            );
                            return None;
                        }
                        Dim::ONE
                    }
                };
                Some((self.a.func(func, x), out_dim))
            }
            "min" | "max" => {
                if !arity(self, 2) {
                    return None;
                }
                let a = self.expr(&args[0], ctx);
                let b = self.expr(&args[1], ctx);
                let ((a, da), (b, db)) = (a?, b?);
                if da != db {
                    self.err(
                        span,
                        format!("`{f}` needs arguments of the same dimension, found {da} and {db}"),
                    );
                    return None;
                }
                let v = if f == "min" {
                    self.a.min(a, b)
                } else {
                    self.a.max(a, b)
                };
                Some((v, da))
            }
            _ => {
                let known = [
                    "sin",
                    "cos",
                    "tan",
                    "exp",
                    "ln",
                    "tanh",
                    "atan",
                    "sqrt",
                    "abs",
                    "sign",
                    "step",
                    "min",
                    "max",
                    "kappa",
                    "cant",
                    "cant_deficiency",
                ];
                let s = suggest(&f, known);
                self.err(
                    span,
                    format!(
                        "unknown function `{f}`{}; available: {}",
                        did_you_mean(s),
                        list(known)
                    ),
                );
                None
            }
        }
    }

    // -- finishing --------------------------------------------------------------------------

    fn finish(mut self, def: &ModelDef) -> Option<Program> {
        if self.dofs.is_empty() && self.diags.is_empty() {
            self.err(
                def.name.span(),
                format!(
                    "model `{}` has no DOFs; declare at least one body with `dofs = [...]`",
                    def.name
                ),
            );
        }
        if !self.diags.is_empty() {
            return None;
        }
        let n = self.dofs.len();
        let forces: Vec<ExprId> = (0..n)
            .map(|k| {
                let terms = std::mem::take(&mut self.gen[k]);
                self.a.add(&terms)
            })
            .collect();
        let zero = self.a.zero();
        let mut mass = vec![zero; n * n];
        for k in 0..n {
            mass[k * n + k] = self.mass_diag[k].unwrap_or(zero);
        }
        // Steady-state copies of the external calls, with rates zeroed.
        let n_ext = self.externals.len();
        let cyclic: Vec<bool> = self.dofs.iter().map(|d| d.kind.is_cyclic()).collect();
        let rate_inputs: Vec<bool> = self.inputs.iter().map(|i| i.is_rate()).collect();
        let mut cache = HashMap::new();
        let mut steady_sub = |a: &mut Arena, node: &Node| -> Option<ExprId> {
            match node {
                Node::Qd(i) => Some(if cyclic[*i as usize] {
                    a.q(*i as usize)
                } else {
                    a.zero()
                }),
                Node::Q(i) if cyclic[*i as usize] => Some(a.zero()),
                Node::Input(i) if rate_inputs[*i as usize] => Some(a.zero()),
                Node::Ext { call, out } => Some(a.ext(*call as usize + n_ext, *out as usize)),
                Node::ExtJac { call, out, arg } => {
                    Some(a.ext_jac(*call as usize + n_ext, *out as usize, *arg as usize))
                }
                _ => None,
            }
        };
        let mut steady_ext = Vec::new();
        for e in &self.externals {
            let args: Vec<ExprId> = e
                .args
                .iter()
                .map(|&x| self.a.substitute_with(x, &mut steady_sub, &mut cache))
                .collect();
            steady_ext.push(ExtCall { args, ..e.clone() });
        }
        let steady: Vec<ExprId> = forces
            .iter()
            .map(|&f| self.a.substitute_with(f, &mut steady_sub, &mut cache))
            .collect();
        self.externals.extend(steady_ext);
        let all_args: Vec<Vec<ExprId>> = self.externals.iter().map(|e| e.args.clone()).collect();
        let mut diff = Diff::new(&all_args);
        let mut dfdq = vec![zero; n * n];
        let mut dfdqd = vec![zero; n * n];
        let mut steady_jac = vec![zero; n * n];
        // Only the variables an equation contains give non-zero entries: differentiating with
        // respect to those alone keeps this linear in the model's size (not `n²` walks).
        for i in 0..n {
            for v in diff.vars(&self.a, forces[i]).iter() {
                match *v {
                    Var::Q(j) => dfdq[i * n + j as usize] = diff.d(&mut self.a, forces[i], *v),
                    Var::Qd(j) => dfdqd[i * n + j as usize] = diff.d(&mut self.a, forces[i], *v),
                    Var::Input(_) => {}
                }
            }
            for v in diff.vars(&self.a, steady[i]).iter() {
                if let Var::Q(j) = *v {
                    steady_jac[i * n + j as usize] = diff.d(&mut self.a, steady[i], *v);
                }
            }
        }
        if diff.needs_second_derivative {
            self.err(def.name.span(), "the Jacobian needs second derivatives of a contact output (a damper or rate term on a deflection that uses `contact.roll`/`contact.rise`); use those outputs only in undamped springs");
            return None;
        }
        let bodies = self
            .bodies
            .iter()
            .map(|b| BodyDef {
                name: b.name.clone(),
                x: b.x,
                wheelset: b.kind == BodyKind::Wheelset,
            })
            .collect();
        Some(Program {
            name: def.name.to_string(),
            doc: def.doc.clone(),
            arena: self.a,
            params: self.params,
            inputs: self.inputs,
            bodies,
            dofs: self.dofs,
            externals: self.externals,
            n_slots: n_ext,
            mass,
            forces,
            dfdq,
            dfdqd,
            steady,
            steady_jac,
            checks: self.checks,
            breakaways: self.breakaways,
        })
    }
}

/// A hint for a dimensionless default before bounds that was meant in inches (`6 in [..]` reads
/// `in` as the bounds keyword).
fn inch_hint(p: &ast::ParamDecl) -> &'static str {
    match &p.default {
        Some(Expr::Num { unit: None, .. }) => {
            " (a default in inches before bounds is written `6 in in [...]`: the first `in` is the unit)"
        }
        _ => "",
    }
}

fn is_builtin(n: &str) -> bool {
    matches!(n, "V" | "g" | "pi" | "track")
}

fn did_you_mean(s: Option<&str>) -> String {
    match s {
        Some(s) => format!(" (did you mean `{s}`?)"),
        None => String::new(),
    }
}

fn zero_hint(e: &Expr) -> String {
    match e {
        Expr::Num {
            value, unit: None, ..
        } if *value == 0.0 => " (write zero with a unit, e.g. `0 m`)".to_string(),
        _ => String::new(),
    }
}

fn pound_hint_expr(e: &Expr, found: Dim, want: Dim) -> String {
    let mut text = String::new();
    collect_units(e, &mut text);
    let h = units::pound_hint(found, want, &text);
    if !h.is_empty() {
        return h;
    }
    if want.div(found) == Dim::ACCELERATION {
        return " (a mass where a force is expected: `lb` is the pound-mass, write `lbf` for pound-force)".to_string();
    }
    zero_hint(e)
}

fn collect_units(e: &Expr, out: &mut String) {
    match e {
        Expr::Num { unit: Some(u), .. } => {
            for (s, _) in &u.factors {
                out.push_str(&s.to_string());
                out.push(' ');
            }
        }
        Expr::Binary { lhs, rhs, .. } => {
            collect_units(lhs, out);
            collect_units(rhs, out);
        }
        Expr::Unary { expr, .. } | Expr::Pow { base: expr, .. } => collect_units(expr, out),
        _ => {}
    }
}
