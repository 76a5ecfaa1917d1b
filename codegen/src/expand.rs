//! Expansion: component instances and `for` loops become one flat list of declarations with
//! concrete names, the input of [`crate::lower`].
//!
//! # Naming rules of an instance
//!
//! `use truck[front](car = car, x_c = l_s);` expands the items of `component truck(car: body,
//! x_c: m) { ... }` with these renamings:
//!
//! - every name the component *declares* — bodies, wheelsets, springs, elements, contacts,
//!   forces, `let`s, inputs, and the names its own instances declare — gets the instance's
//!   labels prepended to its index: `frame` → `frame[front]`, `ws[lead]` → `ws[front, lead]`,
//!   `input irr_left[lead]` → the input `irr_left_front_lead`. An instance without labels
//!   (`use rails(ws = ws);`) keeps the component's names;
//! - an attachment is replaced by what it is bound to: a body attachment by the enclosing
//!   model's body, a value attachment by the bound expression (substituted as a whole);
//! - a component parameter is a parameter of the enclosing model, shared by every instance: the
//!   enclosing model's own declaration of the same name wins, otherwise the first instance's;
//!   binding it in the `use` (`k_px = k_px_front`) replaces it by that expression in this
//!   instance and does not declare it;
//! - loop variables of the enclosing model are not visible inside the component (its bindings
//!   and labels are evaluated where the `use` is written).
//!
//! # Flexible rails under every wheelset
//!
//! [`crate::Options::rails`] instantiates a rails component under the wheelset of every
//! contact, with the wheelset's index as labels, its wheelset attachment bound to the wheelset
//! and its optional `x_ws: m` to the wheelset's position, and adds the lateral displacement of
//! the component's bodies `rail_left` and `rail_right` to the contact's `rail_left` /
//! `rail_right` inputs (after any irregularity already there).

use crate::ast::{
    self, AttachKind, ComponentDef, Direction, Expr, FieldValue, Item, ModelDef, Name, UseDecl,
};
use crate::diag::{list, suggest, Diagnostics};
use std::collections::{BTreeMap, BTreeSet};

/// The flat model: every loop expanded, every instance inlined.
#[derive(Default)]
pub(crate) struct Flat {
    pub params: Vec<ast::ParamDecl>,
    pub inputs: Vec<ast::InputDecl>,
    pub lets: Vec<ast::LetDecl>,
    pub bodies: Vec<ast::BodyDecl>,
    pub springs: Vec<ast::SpringDecl>,
    pub elements: Vec<ast::ElementDecl>,
    pub contacts: Vec<ast::ContactDecl>,
    pub forces: Vec<ast::ForceDecl>,
    /// Body bindings, checked once the bodies are known.
    pub checks: Vec<BindingCheck>,
    /// The `let`s that hold bound values, by name: the declared unit and, for messages, what
    /// was bound ("attachment `x_c` of `truck[front]`").
    pub bound: BTreeMap<String, (ast::UnitExpr, String, proc_macro2::Span)>,
    /// The expansion stopped at [`MAX_LOOP_ITERATIONS`] (the model is not lowered).
    pub too_large: bool,
}

/// A binding of an instance, checked by the lowering.
pub(crate) enum BindingCheck {
    /// A body attachment must be bound to a body (a wheelset if `wheelset`).
    Body {
        /// The bound name.
        name: Name,
        /// Whether a wheelset is required.
        wheelset: bool,
        /// For messages: "attachment `car` of `truck[front]`".
        what: String,
    },
}

/// Expand `def` (its loops and instances; with `rails`, the rails component under every
/// contact's wheelset).
pub(crate) fn expand_model(
    def: &ModelDef,
    rails: Option<&ComponentDef>,
    diags: &mut Diagnostics,
) -> Flat {
    let mut components: BTreeMap<String, &ComponentDef> = BTreeMap::new();
    for c in &def.components {
        let n = c.name.to_string();
        if components.contains_key(&n) {
            diags.error(
                c.name.span(),
                format!("duplicate component `{n}`; rename one of the definitions"),
            );
            continue;
        }
        components.insert(n, c);
    }
    // A model that already includes the rails component uses its own copy.
    let rails = rails.map(|r| *components.entry(r.name.to_string()).or_insert(r));
    let mut model_params = BTreeSet::new();
    collect_params(&def.items, &mut model_params);
    let mut x = Expander {
        components,
        stack: Vec::new(),
        instances: BTreeMap::new(),
        model_params,
        declared_params: BTreeSet::new(),
        out: Flat::default(),
        diags,
        reported_clashes: BTreeSet::new(),
        iterations: 0,
        too_large: false,
    };
    x.items(&def.items, &mut Vec::new(), &Scope::default());
    if let Some(r) = rails {
        x.rails(r);
    }
    x.out.too_large = x.too_large;
    x.out
}

fn collect_params(items: &[Item], out: &mut BTreeSet<String>) {
    for i in items {
        match i {
            Item::Param(p) => {
                out.insert(p.name.to_string());
            }
            Item::For(f) => collect_params(&f.items, out),
            _ => {}
        }
    }
}

struct LoopBinding {
    var: syn::Ident,
    label: syn::Ident,
    value: Option<Expr>,
}

/// The renaming in force inside one instance (empty for the model itself).
#[derive(Default)]
struct Scope {
    /// Prepended to the index of every declared name.
    labels: Vec<syn::Ident>,
    /// Base names the component declares (directly or through its own instances).
    locals: BTreeSet<String>,
    /// Body attachments → the bound body.
    bodies: BTreeMap<String, Name>,
    /// Value attachments and bound parameters → the bound expression.
    values: BTreeMap<String, Expr>,
}

struct Expander<'a, 'd> {
    components: BTreeMap<String, &'a ComponentDef>,
    /// Components being expanded, outermost first (for recursion).
    stack: Vec<String>,
    /// Instances made so far (`truck[front]`), for duplicates.
    instances: BTreeMap<String, proc_macro2::Span>,
    /// Parameters the model declares itself (they win over components').
    model_params: BTreeSet<String>,
    /// Component parameters already declared.
    declared_params: BTreeSet<String>,
    out: Flat,
    diags: &'d mut Diagnostics,
    /// Components whose name clashes were reported (once, not per instance).
    reported_clashes: BTreeSet<String>,
    /// Loop cases expanded so far (see [`MAX_LOOP_ITERATIONS`]).
    iterations: usize,
    /// The loop limit was reported.
    too_large: bool,
}

/// Most loop cases a model may expand, counted over all its `for` loops (every case of a nested
/// loop or of a loop inside a component instance counts each time it is expanded). Compile time
/// is linear in the number of cases; the limit keeps a mistyped or generated loop from taking
/// the compiler's memory (the model's matrices are dense, `n × n` in its DOFs).
pub const MAX_LOOP_ITERATIONS: usize = 10_000;

impl Expander<'_, '_> {
    fn items(&mut self, items: &[Item], env: &mut Vec<LoopBinding>, sc: &Scope) {
        for item in items {
            self.item(item, env, sc);
        }
    }

    fn item(&mut self, item: &Item, env: &mut Vec<LoopBinding>, sc: &Scope) {
        match item {
            Item::Param(p) => {
                if !env.is_empty() {
                    self.diags.error(p.name.span(), format!("parameter `{}` is declared inside a `for` loop; declare parameters at the top level of the model", p.name));
                }
                let name = p.name.to_string();
                let in_component = !self.stack.is_empty();
                if in_component {
                    if sc.values.contains_key(&name) {
                        // Bound by the instance: not a parameter of the model.
                        return;
                    }
                    if self.model_params.contains(&name) || !self.declared_params.insert(name) {
                        // Shared with the model's or an earlier instance's declaration.
                        return;
                    }
                }
                let mut p = p.clone();
                p.default = p.default.map(|e| self.expr(&e, env, sc));
                self.out.params.push(p);
            }
            Item::Input(i) => {
                if !env.is_empty() && i.name.index.is_empty() {
                    self.diags.error(i.name.span(), format!("input `{}` is declared inside a `for` loop; declare it at the top level, or index it by the loop variable (`input {}[VAR]: UNIT;`)", i.name.base, i.name.base));
                }
                let decl = ast::InputDecl {
                    name: self.decl(&i.name, env, sc),
                    unit: i.unit.clone(),
                    doc: i.doc.clone(),
                };
                self.out.inputs.push(decl);
            }
            Item::Let(l) => {
                let decl = ast::LetDecl {
                    name: self.decl(&l.name, env, sc),
                    value: self.expr(&l.value, env, sc),
                };
                self.out.lets.push(decl);
            }
            Item::Body(b) => {
                let decl = ast::BodyDecl {
                    kind: b.kind,
                    name: self.decl(&b.name, env, sc),
                    fields: self.fields(&b.fields, env, sc),
                };
                self.out.bodies.push(decl);
            }
            Item::Spring(s) => {
                let dir = match &s.dir {
                    Direction::AlongVector(v, sp) => Direction::AlongVector(
                        [
                            self.expr(&v[0], env, sc),
                            self.expr(&v[1], env, sc),
                            self.expr(&v[2], env, sc),
                        ],
                        *sp,
                    ),
                    d => d.clone(),
                };
                let decl = ast::SpringDecl {
                    name: self.decl(&s.name, env, sc),
                    a: self.point(&s.a, env, sc),
                    b: self.point(&s.b, env, sc),
                    dir,
                    fields: self.fields(&s.fields, env, sc),
                };
                self.out.springs.push(decl);
            }
            Item::Element(e) => {
                let decl = ast::ElementDecl {
                    name: self.decl(&e.name, env, sc),
                    fields: self.fields(&e.fields, env, sc),
                };
                self.out.elements.push(decl);
            }
            Item::Contact(c) => {
                let decl = ast::ContactDecl {
                    name: self.decl(&c.name, env, sc),
                    body: self.reference(&c.body, env, sc),
                    fields: self.fields(&c.fields, env, sc),
                };
                self.out.contacts.push(decl);
            }
            Item::Force(f) => {
                let decl = ast::ForceDecl {
                    name: self.decl(&f.name, env, sc),
                    body: self.reference(&f.body, env, sc),
                    dof: f.dof.clone(),
                    value: self.expr(&f.value, env, sc),
                };
                self.out.forces.push(decl);
            }
            Item::For(fl) => {
                if fl.cases.is_empty() {
                    self.diags.error(
                        fl.var.span(),
                        format!(
                            "`for {} in []` has no cases; list at least one `label = value`",
                            fl.var
                        ),
                    );
                }
                if env.iter().any(|b| b.var == fl.var) {
                    self.diags.error(fl.var.span(), format!("loop variable `{}` shadows an enclosing loop variable; choose another name", fl.var));
                }
                let mut seen: BTreeSet<String> = BTreeSet::new();
                for (label, value) in &fl.cases {
                    if self.iterations >= MAX_LOOP_ITERATIONS {
                        if !self.too_large {
                            self.too_large = true;
                            self.diags.error(
                                label.span(),
                                format!(
                                    "loop too large (limit {MAX_LOOP_ITERATIONS}): the `for` loops of \
                                     the model expand to more than {MAX_LOOP_ITERATIONS} cases in all \
                                     (nested loops and loops in component instances count every \
                                     case they expand); model fewer cases, or split the model"
                                ),
                            );
                        }
                        return;
                    }
                    self.iterations += 1;
                    if !seen.insert(label.to_string()) {
                        self.diags.error(
                            label.span(),
                            format!("duplicate case `{label}` in `for {}`", fl.var),
                        );
                    }
                    let value = value.as_ref().map(|v| self.expr(v, env, sc));
                    env.push(LoopBinding {
                        var: fl.var.clone(),
                        label: label.clone(),
                        value,
                    });
                    self.items(&fl.items, env, sc);
                    env.pop();
                }
            }
            Item::Use(u) => self.instance(u, env, sc),
        }
    }

    /// Inline one instance of a component.
    fn instance(&mut self, u: &UseDecl, env: &[LoopBinding], sc: &Scope) {
        let cname = u.component.to_string();
        let Some(&comp) = self.components.get(&cname) else {
            let names: Vec<&str> = self.components.keys().map(|s| s.as_str()).collect();
            let hint = suggest(&cname, names.iter().copied())
                .map(|h| format!(" (did you mean `{h}`?)"))
                .unwrap_or_default();
            self.diags.error(
                u.component.span(),
                format!(
                    "unknown component `{cname}`{hint}; declared components: {} (define it with `component {cname}(...) {{ ... }}` or include its file with `use \"FILE.rcm\";`)",
                    list(names)
                ),
            );
            return;
        };
        if let Some(pos) = self.stack.iter().position(|c| *c == cname) {
            let mut path: Vec<&str> = self.stack[pos..].iter().map(|s| s.as_str()).collect();
            path.push(&cname);
            self.diags.error(
                u.component.span(),
                format!(
                    "component `{cname}` contains an instance of itself ({}); components cannot be recursive",
                    path.join(" → ")
                ),
            );
            return;
        }
        // Labels, with the enclosing loop variables substituted, after the enclosing scope's.
        let own = subst_name(
            &Name {
                base: u.component.clone(),
                index: u.labels.clone(),
            },
            env,
        );
        let labels: Vec<syn::Ident> = sc.labels.iter().chain(&own.index).cloned().collect();
        let instance = Name {
            base: u.component.clone(),
            index: labels.clone(),
        }
        .text();
        if self.instances.contains_key(&instance) {
            self.diags.error(
                u.component.span(),
                format!("duplicate instance `{instance}`: `use {cname}` with these labels already appears; give each instance its own labels, e.g. `use {cname}[front](...)` and `use {cname}[rear](...)`"),
            );
            return;
        }
        self.instances.insert(instance.clone(), u.component.span());

        // Bindings.
        let mut inner = Scope {
            labels,
            ..Scope::default()
        };
        let mut params: BTreeMap<String, &ast::ParamDecl> = BTreeMap::new();
        collect_param_decls(&comp.items, &mut params);
        let mut bound: BTreeSet<String> = BTreeSet::new();
        // A binding error stops this instance (its items would only repeat the error).
        let mut failed = false;
        for (key, value) in &u.bindings {
            let k = key.to_string();
            if !bound.insert(k.clone()) {
                self.diags
                    .error(key.span(), format!("`{k}` is bound twice in `use {cname}`"));
                failed = true;
                continue;
            }
            let value = self.expr(value, env, sc);
            if let Some(a) = comp.attachments.iter().find(|a| a.name == *key) {
                let what = format!("attachment `{k}` of `{instance}`");
                match &a.kind {
                    AttachKind::Body | AttachKind::Wheelset => {
                        match value {
                            Expr::Var(n) => {
                                self.out.checks.push(BindingCheck::Body {
                                    name: n.clone(),
                                    wheelset: matches!(a.kind, AttachKind::Wheelset),
                                    what,
                                });
                                inner.bodies.insert(k, n);
                            }
                            _ => {
                                self.diags.error(
                                key.span(),
                                format!("{what} is a body; bind it to a body's name, e.g. `{k} = car`"),
                            );
                                failed = true;
                            }
                        }
                    }
                    AttachKind::Value(unit) => {
                        let v = self.bind(
                            key,
                            value,
                            Some(unit.clone()),
                            what,
                            &inner.labels,
                            &u.component,
                        );
                        inner.values.insert(k, v);
                    }
                }
            } else if let Some(p) = params.get(&k) {
                let unit = p.unit.clone().or_else(|| match &p.default {
                    Some(Expr::Num { unit, .. }) => unit.clone(),
                    _ => None,
                });
                let what = format!("parameter `{k}` of `{instance}`");
                let v = self.bind(key, value, unit, what, &inner.labels, &u.component);
                inner.values.insert(k, v);
            } else {
                let cands: Vec<String> = comp
                    .attachments
                    .iter()
                    .map(|a| a.name.to_string())
                    .chain(params.keys().cloned())
                    .collect();
                let hint = suggest(&k, cands.iter().map(|s| s.as_str()))
                    .map(|h| format!(" (did you mean `{h}`?)"))
                    .unwrap_or_default();
                let atts: Vec<String> = comp
                    .attachments
                    .iter()
                    .map(|a| a.name.to_string())
                    .collect();
                failed = true;
                self.diags.error(
                    key.span(),
                    format!(
                        "component `{cname}` has no attachment or parameter `{k}`{hint}; its attachments are {}",
                        list(atts.iter().map(|s| s.as_str()))
                    ),
                );
            }
        }
        let mut missing = failed;
        for a in &comp.attachments {
            if !bound.contains(&a.name.to_string()) {
                let kind = match &a.kind {
                    AttachKind::Body => "a body".to_string(),
                    AttachKind::Wheelset => "a wheelset".to_string(),
                    AttachKind::Value(_) => "a value".to_string(),
                };
                self.diags.error(
                    u.component.span(),
                    format!(
                        "`use {cname}` does not bind attachment `{}` ({kind}); add `{} = ...` to its bindings",
                        a.name, a.name
                    ),
                );
                missing = true;
            }
        }
        if missing {
            return;
        }
        let mut visiting = vec![cname.clone()];
        collect_locals(
            &comp.items,
            &self.components,
            &mut visiting,
            &mut inner.locals,
        );
        // Names the component declares itself (its instances' names carry their labels).
        let mut own = BTreeSet::new();
        collect_locals(&comp.items, &BTreeMap::new(), &mut Vec::new(), &mut own);
        let mut clash = false;
        for a in &comp.attachments {
            if own.contains(&a.name.to_string()) {
                if self.reported_clashes.insert(cname.clone()) {
                    self.diags.error(a.name.span(), format!(
                        "component `{cname}` declares a name `{}` that is also one of its attachments; rename one of them",
                        a.name
                    ));
                }
                clash = true;
            }
        }
        if clash {
            return;
        }
        self.stack.push(cname);
        self.items(&comp.items, &mut Vec::new(), &inner);
        self.stack.pop();
    }

    /// A bound value becomes a `let` of the enclosing model, `KEY[LABELS, COMPONENT]`, lowered
    /// once and checked against `unit`; the instance refers to it by name, so a binding of the
    /// wrong dimension is reported once, at the binding, and its uses stay silent.
    fn bind(
        &mut self,
        key: &syn::Ident,
        value: Expr,
        unit: Option<ast::UnitExpr>,
        what: String,
        labels: &[syn::Ident],
        component: &syn::Ident,
    ) -> Expr {
        let mut index = labels.to_vec();
        index.push(component.clone());
        let name = Name {
            base: syn::Ident::new(&key.to_string(), value.span()),
            index,
        };
        if let Some(unit) = unit {
            self.out.bound.insert(name.text(), (unit, what, key.span()));
        }
        self.out.lets.push(ast::LetDecl {
            name: name.clone(),
            value,
        });
        Expr::Var(name)
    }

    /// The rails component under the wheelset of every contact.
    fn rails(&mut self, comp: &ComponentDef) {
        let mut has = [false, false];
        collect_rail_bodies(&comp.items, &mut has);
        if has != [true, true] {
            self.diags.error(
                comp.name.span(),
                format!("rails component `{}` must declare the bodies `rail_left` and `rail_right` (each with a `y` DOF): their lateral displacements are added to the contacts' rails", comp.name),
            );
            return;
        }
        let mut ws = None;
        let mut x_ws = None;
        for a in &comp.attachments {
            match a.kind {
                AttachKind::Wheelset | AttachKind::Body if ws.is_none() => ws = Some(&a.name),
                AttachKind::Value(_) if a.name == "x_ws" => x_ws = Some(&a.name),
                _ => {
                    self.diags.error(a.name.span(), format!("a rails component's attachments are a wheelset and, optionally, `x_ws: m` (the wheelset's position); `{}` cannot be bound", a.name));
                    return;
                }
            }
        }
        let Some(ws) = ws else {
            self.diags.error(
                comp.name.span(),
                format!("rails component `{}` needs a wheelset attachment, e.g. `component {}(ws: wheelset)`", comp.name, comp.name),
            );
            return;
        };
        let contacts = std::mem::take(&mut self.out.contacts);
        let mut done = BTreeSet::new();
        let mut out = Vec::with_capacity(contacts.len());
        for mut c in contacts {
            let labels = c.body.index.clone();
            if done.insert(c.body.text()) {
                let mut bindings = vec![(ws.clone(), Expr::Var(c.body.clone()))];
                if let Some(x) = x_ws {
                    bindings.push((x.clone(), self.body_x(&c.body)));
                }
                let u = UseDecl {
                    component: comp.name.clone(),
                    labels: labels.clone(),
                    bindings,
                };
                self.instance(&u, &[], &Scope::default());
            }
            for side in ["rail_left", "rail_right"] {
                let span = c.name.span();
                let rail = Expr::Field {
                    base: Name {
                        base: syn::Ident::new(side, span),
                        index: labels.clone(),
                    },
                    field: syn::Ident::new("y", span),
                };
                match c.fields.iter_mut().find(|f| f.key == side) {
                    Some(f) => {
                        if let FieldValue::Expr(e) = &f.value {
                            f.value = FieldValue::Expr(Expr::Binary {
                                op: ast::BinOp::Add,
                                lhs: Box::new(e.clone()),
                                rhs: Box::new(rail),
                                span,
                            });
                        }
                    }
                    None => c.fields.push(ast::Field {
                        key: syn::Ident::new(side, span),
                        value: FieldValue::Expr(rail),
                    }),
                }
            }
            out.push(c);
        }
        self.out.contacts = out;
    }

    /// The `x` field of the (flat) body `name`, `0 m` if it has none or is unknown.
    fn body_x(&self, name: &Name) -> Expr {
        let t = name.text();
        let span = name.span();
        self.out
            .bodies
            .iter()
            .find(|b| b.name.text() == t)
            .and_then(|b| b.fields.iter().find(|f| f.key == "x"))
            .and_then(|f| match &f.value {
                FieldValue::Expr(e) => Some(e.clone()),
                _ => None,
            })
            .unwrap_or(Expr::Num {
                value: 0.0,
                unit: Some(ast::UnitExpr {
                    factors: vec![(syn::Ident::new("m", span), 1)],
                    span,
                }),
                span,
            })
    }

    // -- renaming -------------------------------------------------------------------------

    /// A name the current scope declares.
    fn decl(&mut self, n: &Name, env: &[LoopBinding], sc: &Scope) -> Name {
        subst_name(n, env).prefixed(&sc.labels)
    }

    /// A name the current scope refers to (a body, contact, `let` or input).
    fn reference(&mut self, n: &Name, env: &[LoopBinding], sc: &Scope) -> Name {
        let base = n.base.to_string();
        if n.index.is_empty() {
            if let Some(b) = sc.bodies.get(&base) {
                return b.clone();
            }
        }
        let s = subst_name(n, env);
        if sc.locals.contains(&base) {
            s.prefixed(&sc.labels)
        } else {
            s
        }
    }

    fn point(&mut self, p: &ast::Point, env: &[LoopBinding], sc: &Scope) -> ast::Point {
        ast::Point {
            body: self.reference(&p.body, env, sc),
            offset: p.offset.as_ref().map(|o| {
                [
                    self.expr(&o[0], env, sc),
                    self.expr(&o[1], env, sc),
                    self.expr(&o[2], env, sc),
                ]
            }),
        }
    }

    fn fields(
        &mut self,
        fields: &[ast::Field],
        env: &[LoopBinding],
        sc: &Scope,
    ) -> Vec<ast::Field> {
        fields
            .iter()
            .map(|f| ast::Field {
                key: f.key.clone(),
                value: self.value(&f.value, env, sc),
            })
            .collect()
    }

    fn value(&mut self, v: &FieldValue, env: &[LoopBinding], sc: &Scope) -> FieldValue {
        match v {
            FieldValue::Expr(e) => FieldValue::Expr(self.expr(e, env, sc)),
            FieldValue::List(es) => {
                FieldValue::List(es.iter().map(|e| self.expr(e, env, sc)).collect())
            }
            FieldValue::Law { args } => FieldValue::Law {
                args: args
                    .iter()
                    .map(|(k, v)| (k.clone(), self.value(v, env, sc)))
                    .collect(),
            },
            other => other.clone(),
        }
    }

    fn expr(&mut self, e: &Expr, env: &[LoopBinding], sc: &Scope) -> Expr {
        match e {
            Expr::Var(n) if n.index.is_empty() => {
                if let Some(b) = env.iter().rev().find(|b| b.var == n.base) {
                    return match &b.value {
                        Some(v) => v.clone(),
                        None => {
                            self.diags.error(n.span(), format!(
                                "loop variable `{}` has no value for case `{}`; give each case a value, e.g. `for {} in [{} = 1.0, ...]`",
                                b.var, b.label, b.var, b.label
                            ));
                            Expr::Num {
                                value: 0.0,
                                unit: None,
                                span: n.span(),
                            }
                        }
                    };
                }
                let base = n.base.to_string();
                if let Some(v) = sc.values.get(&base) {
                    return v.clone();
                }
                Expr::Var(self.reference(n, env, sc))
            }
            Expr::Var(n) => Expr::Var(self.reference(n, env, sc)),
            Expr::Field { base, field } => Expr::Field {
                base: self.reference(base, env, sc),
                field: field.clone(),
            },
            Expr::Call { func, args } => Expr::Call {
                func: func.clone(),
                args: args.iter().map(|a| self.expr(a, env, sc)).collect(),
            },
            Expr::Unary { op, expr, span } => Expr::Unary {
                op: *op,
                expr: Box::new(self.expr(expr, env, sc)),
                span: *span,
            },
            Expr::Binary { op, lhs, rhs, span } => Expr::Binary {
                op: *op,
                lhs: Box::new(self.expr(lhs, env, sc)),
                rhs: Box::new(self.expr(rhs, env, sc)),
                span: *span,
            },
            Expr::Pow { base, exp, span } => Expr::Pow {
                base: Box::new(self.expr(base, env, sc)),
                exp: *exp,
                span: *span,
            },
            Expr::Num { .. } => e.clone(),
        }
    }
}

fn subst_name(n: &Name, env: &[LoopBinding]) -> Name {
    let index = n
        .index
        .iter()
        .map(|i| match env.iter().rev().find(|b| &b.var == i) {
            Some(b) => syn::Ident::new(&b.label.to_string(), i.span()),
            None => i.clone(),
        })
        .collect();
    Name {
        base: n.base.clone(),
        index,
    }
}

fn collect_param_decls<'a>(items: &'a [Item], out: &mut BTreeMap<String, &'a ast::ParamDecl>) {
    for i in items {
        match i {
            Item::Param(p) => {
                out.entry(p.name.to_string()).or_insert(p);
            }
            Item::For(f) => collect_param_decls(&f.items, out),
            _ => {}
        }
    }
}

/// The base names a component declares, including those of its own instances (recursion is
/// reported when the instance is expanded; here it only stops the walk).
fn collect_locals(
    items: &[Item],
    components: &BTreeMap<String, &ComponentDef>,
    visiting: &mut Vec<String>,
    out: &mut BTreeSet<String>,
) {
    for i in items {
        let n = match i {
            Item::Input(d) => &d.name,
            Item::Let(d) => &d.name,
            Item::Body(d) => &d.name,
            Item::Spring(d) => &d.name,
            Item::Element(d) => &d.name,
            Item::Contact(d) => &d.name,
            Item::Force(d) => &d.name,
            Item::For(f) => {
                collect_locals(&f.items, components, visiting, out);
                continue;
            }
            Item::Use(u) => {
                let c = u.component.to_string();
                if let Some(comp) = components.get(&c) {
                    if !visiting.contains(&c) {
                        visiting.push(c);
                        collect_locals(&comp.items, components, visiting, out);
                        visiting.pop();
                    }
                }
                continue;
            }
            Item::Param(_) => continue,
        };
        out.insert(n.base.to_string());
    }
}

fn collect_rail_bodies(items: &[Item], has: &mut [bool; 2]) {
    for i in items {
        match i {
            Item::Body(b) if b.name.base == "rail_left" => has[0] = true,
            Item::Body(b) if b.name.base == "rail_right" => has[1] = true,
            Item::For(f) => collect_rail_bodies(&f.items, has),
            _ => {}
        }
    }
}
