//! The derived equations of motion as a document a reviewer can check by hand against the DSL:
//! `M(q, u) q̈ = f(q, q̇, u)` entry by entry, after the compiler's construction-time
//! simplification and before common-subexpression elimination, with the arguments of every
//! external (wheel/rail contact) block. Parameters appear as symbols (their names in the DSL),
//! so the document holds for every deck.

use crate::setup::{ModelSource, SetupError};
use railcurve_codegen::program::InputKind;
use railcurve_codegen::sym::{ExprId, Func, Node};
use railcurve_codegen::Program;

/// The document format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// A LaTeX document (`amsmath`, `breqn`-free: long sums break at their terms).
    Latex,
    /// Markdown with the expressions in code blocks (the compiler's plain notation).
    Markdown,
}

impl std::str::FromStr for Format {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "latex" | "tex" => Ok(Format::Latex),
            "markdown" | "md" => Ok(Format::Markdown),
            other => Err(format!("unknown format `{other}`: use latex or markdown")),
        }
    }
}

/// Nodes a single printed expression may expand to (the DAG is printed as a tree, without
/// sharing; beyond this an entry is shown as its size instead of its text).
pub const MAX_PRINTED_NODES: usize = 200_000;

/// The equations of `source` (on `rails`) as a document.
pub fn document(
    source: &ModelSource,
    rails: railcurve_models::Rails,
    format: Format,
) -> Result<String, SetupError> {
    let program = source.load_on(rails)?.program()?;
    Ok(render(&program, format))
}

fn latex_name(s: &str) -> String {
    // Names like `ws[lead].y`, `k_px`, `kappa(frame)`: set in \mathrm with escaped specials.
    let mut o = String::new();
    for c in s.chars() {
        match c {
            '_' => o.push_str("\\_"),
            '#' | '%' | '&' | '$' | '{' | '}' => {
                o.push('\\');
                o.push(c);
            }
            '^' => o.push_str("\\hat{}"),
            c => o.push(c),
        }
    }
    format!("\\mathrm{{{o}}}")
}

struct Printer<'p> {
    p: &'p Program,
    latex: bool,
    budget: usize,
}

impl Printer<'_> {
    fn leaf(&self, n: &Node) -> String {
        let name = self.p.leaf_name(n);
        if !self.latex {
            return name;
        }
        match n {
            Node::Qd(i) => format!("\\dot{{{}}}", latex_name(&self.p.dofs[*i as usize].name)),
            _ => latex_name(&name),
        }
    }

    /// `prec`: 0 top, 1 sum term, 2 factor, 3 base of a power.
    fn expr(&mut self, id: ExprId, prec: u8, s: &mut String) {
        if self.budget == 0 {
            return;
        }
        self.budget -= 1;
        let arena = &self.p.arena;
        match arena.node(id) {
            Node::Const(b) => {
                let v = f64::from_bits(*b);
                let t = if v.fract() == 0.0 && v.abs() < 1e15 {
                    format!("{}", v as i64)
                } else {
                    format!("{v}")
                };
                if v < 0.0 && prec > 1 {
                    s.push_str(&format!("({t})"));
                } else {
                    s.push_str(&t);
                }
            }
            Node::Add(ts) => {
                let paren = prec > 1;
                if paren {
                    s.push_str(if self.latex { "\\left(" } else { "(" });
                }
                for (i, &t) in ts.iter().enumerate() {
                    let mut term = String::new();
                    self.expr(t, 1, &mut term);
                    if i > 0 {
                        if let Some(rest) = term.strip_prefix('-') {
                            s.push_str(" - ");
                            s.push_str(rest);
                            continue;
                        }
                        s.push_str(" + ");
                    }
                    s.push_str(&term);
                }
                if paren {
                    s.push_str(if self.latex { "\\right)" } else { ")" });
                }
            }
            Node::Mul(ts) => {
                let mut first = true;
                let mut rest: &[ExprId] = ts;
                if let Some(&c) = ts.first() {
                    if arena.as_const(c) == Some(-1.0) && ts.len() > 1 {
                        s.push('-');
                        rest = &ts[1..];
                    }
                }
                for &t in rest {
                    if !first {
                        s.push_str(if self.latex { " \\, " } else { "*" });
                    }
                    first = false;
                    self.expr(t, 2, s);
                }
            }
            Node::Pow(a, n) => {
                if self.latex && *n < 0 {
                    s.push_str("\\frac{1}{");
                    let mut inner = String::new();
                    self.expr(*a, 3, &mut inner);
                    s.push_str(&inner);
                    if *n != -1 {
                        s.push_str(&format!("^{{{}}}", -n));
                    }
                    s.push('}');
                } else {
                    self.expr(*a, 3, s);
                    if self.latex {
                        s.push_str(&format!("^{{{n}}}"));
                    } else {
                        s.push_str(&format!("^{n}"));
                    }
                }
            }
            Node::Func(f, a) => {
                let name = match (self.latex, f) {
                    (true, Func::Sin) => "\\sin",
                    (true, Func::Cos) => "\\cos",
                    (true, Func::Tan) => "\\tan",
                    (true, Func::Exp) => "\\exp",
                    (true, Func::Ln) => "\\ln",
                    (true, Func::Tanh) => "\\tanh",
                    (true, Func::Atan) => "\\arctan",
                    (true, Func::Abs) => "\\operatorname{abs}",
                    (true, Func::Sign) => "\\operatorname{sign}",
                    (true, Func::Step) => "\\operatorname{step}",
                    (true, Func::Sqrt) => "",
                    (false, f) => f.name(),
                };
                if self.latex && *f == Func::Sqrt {
                    s.push_str("\\sqrt{");
                    self.expr(*a, 0, s);
                    s.push('}');
                } else {
                    s.push_str(name);
                    s.push_str(if self.latex { "\\left(" } else { "(" });
                    self.expr(*a, 0, s);
                    s.push_str(if self.latex { "\\right)" } else { ")" });
                }
            }
            Node::Select(c, a, b) => {
                s.push_str(if self.latex {
                    "\\operatorname{if}\\left("
                } else {
                    "if("
                });
                self.expr(*c, 0, s);
                s.push_str(" > 0, ");
                self.expr(*a, 0, s);
                s.push_str(", ");
                self.expr(*b, 0, s);
                s.push_str(if self.latex { "\\right)" } else { ")" });
            }
            Node::Table { table, arg } | Node::TableSlope { table, arg } => {
                let slope = matches!(arena.node(id), Node::TableSlope { .. });
                s.push_str(&format!(
                    "{}table{}{}(",
                    if slope { "d" } else { "" },
                    table,
                    if slope { "/dx" } else { "" }
                ));
                self.expr(*arg, 0, s);
                s.push(')');
            }
            n @ (Node::Param(_)
            | Node::Input(_)
            | Node::Q(_)
            | Node::Qd(_)
            | Node::Ext { .. }
            | Node::ExtJac { .. }) => {
                s.push_str(&self.leaf(n));
            }
        }
    }

    fn show(&mut self, id: ExprId) -> String {
        self.budget = MAX_PRINTED_NODES;
        let mut s = String::new();
        match self.p.arena.node(id) {
            // A LaTeX `multline` breaks only where told: after each term of a top-level sum
            // (no `\left( ... \right)` is open there).
            Node::Add(ts) if self.latex => {
                for (i, &t) in ts.iter().enumerate() {
                    let mut term = String::new();
                    self.expr(t, 1, &mut term);
                    if i > 0 {
                        s.push_str(" \\\\\n");
                        match term.strip_prefix('-') {
                            Some(rest) => {
                                s.push_str("- ");
                                s.push_str(rest);
                                continue;
                            }
                            None => s.push_str("+ "),
                        }
                    }
                    s.push_str(&term);
                }
            }
            _ => self.expr(id, 0, &mut s),
        }
        if self.budget == 0 {
            format!("(expression of more than {MAX_PRINTED_NODES} printed nodes, omitted)")
        } else {
            s
        }
    }
}

fn input_meaning(p: &Program, k: &InputKind) -> String {
    let body = |b: &usize| p.bodies[*b].name.clone();
    match k {
        InputKind::Speed => "vehicle speed V, m/s".into(),
        InputKind::Acceleration => "vehicle acceleration dV/dt, m/s²".into(),
        InputKind::Curvature(b) => format!("track curvature at body `{}`, 1/m", body(b)),
        InputKind::CurvatureRate(b) => {
            format!("time rate of the curvature at `{}`, 1/(m·s)", body(b))
        }
        InputKind::Cant(b) => format!("cant angle at `{}`, rad", body(b)),
        InputKind::CantRate(b) => format!("time rate of the cant at `{}`, rad/s", body(b)),
        InputKind::User { name, rate, .. } => {
            if *rate {
                format!("time rate of the user input `{name}`")
            } else {
                format!("user input `{name}`")
            }
        }
    }
}

/// Render `program` (module docs).
pub fn render(program: &Program, format: Format) -> String {
    let latex = format == Format::Latex;
    let mut pr = Printer {
        p: program,
        latex,
        budget: 0,
    };
    let n = program.n_dof();
    let mut o = String::new();
    let title = format!("Equations of motion of `{}`", program.name);
    let intro = format!(
        "Derived by railcurve {} from the DSL model `{}`: M(q, u) q̈ = f(q, q̇, u), {} DOFs, in the moving track frames with small rotations. \
         Entries are as the compiler holds them after construction-time simplification (constants folded, like terms combined), before common-subexpression elimination. \
         Parameters are the DSL's symbols (SI); `NAME.outK` is output K of an external block (the wheel/rail contact: its forces and moments on the wheelset in the track frame), whose arguments are listed below.",
        env!("CARGO_PKG_VERSION"),
        program.name,
        n
    );
    if latex {
        o.push_str("\\documentclass{article}\n\\usepackage{amsmath}\n\\usepackage[margin=2cm,landscape]{geometry}\n\\allowdisplaybreaks\n\\begin{document}\n");
        o.push_str(&format!(
            "\\section*{{{}}}\n",
            title.replace('`', "").replace('_', "\\_")
        ));
        o.push_str(
            &intro
                .replace('_', "\\_")
                .replace('`', "")
                .replace("q̈", "$\\ddot q$")
                .replace("q̇", "$\\dot q$"),
        );
        o.push_str("\n\n");
    } else {
        o.push_str(&format!("# {title}\n\n{intro}\n\n"));
    }
    // Coordinates and inputs.
    if latex {
        o.push_str(
            "\\subsection*{Coordinates}\n\\begin{tabular}{lll}\n$i$ & $q_i$ & body \\\\\n\\hline\n",
        );
        for (i, d) in program.dofs.iter().enumerate() {
            o.push_str(&format!(
                "{} & ${}$ & {} \\\\\n",
                i + 1,
                latex_name(&d.name),
                program.bodies[d.body].name.replace('_', "\\_")
            ));
        }
        o.push_str("\\end{tabular}\n\n\\subsection*{Inputs}\n\\begin{itemize}\n");
        for (k, inp) in program.inputs.iter().enumerate() {
            o.push_str(&format!(
                "\\item ${}$: {}\n",
                pr.leaf(&Node::Input(k as u32)),
                input_meaning(program, inp)
                    .replace('_', "\\_")
                    .replace('`', "")
            ));
        }
        o.push_str("\\end{itemize}\n\n\\subsection*{Parameters}\n\\begin{itemize}\n");
        for p in &program.params {
            o.push_str(&format!(
                "\\item ${}$: {}\n",
                latex_name(&p.name),
                p.doc.replace('_', "\\_").replace('`', "")
            ));
        }
        o.push_str("\\end{itemize}\n\n");
    } else {
        o.push_str("## Coordinates\n\n| i | q_i | body |\n|---|---|---|\n");
        for (i, d) in program.dofs.iter().enumerate() {
            o.push_str(&format!(
                "| {} | `{}` | `{}` |\n",
                i + 1,
                d.name,
                program.bodies[d.body].name
            ));
        }
        o.push_str("\n`NAME_dot` is the rate of coordinate NAME.\n\n## Inputs\n\n");
        for (k, inp) in program.inputs.iter().enumerate() {
            o.push_str(&format!(
                "* `{}`: {}\n",
                pr.leaf(&Node::Input(k as u32)),
                input_meaning(program, inp)
            ));
        }
        o.push_str("\n## Parameters\n\n");
        for p in &program.params {
            o.push_str(&format!("* `{}`: {}\n", p.name, p.doc));
        }
        o.push('\n');
    }
    // Mass matrix: the structurally non-zero entries.
    let heading = |o: &mut String, t: &str| {
        if latex {
            o.push_str(&format!("\\subsection*{{{t}}}\n"));
        } else {
            o.push_str(&format!("## {t}\n\n"));
        }
    };
    heading(&mut o, "Mass matrix M (non-zero entries; M is symmetric)");
    for i in 0..n {
        for j in i..n {
            let id = program.mass[i * n + j];
            if program.arena.is_zero(id) {
                continue;
            }
            let e = pr.show(id);
            if latex {
                o.push_str(&format!(
                    "\\begin{{multline*}}\nM_{{{},{}}} = {e}\n\\end{{multline*}}\n",
                    i + 1,
                    j + 1
                ));
            } else {
                o.push_str(&format!(
                    "M[{}][{}] (`{}`, `{}`):\n\n```text\n{e}\n```\n\n",
                    i + 1,
                    j + 1,
                    program.dofs[i].name,
                    program.dofs[j].name
                ));
            }
        }
    }
    heading(&mut o, "Force vector f");
    for i in 0..n {
        let e = pr.show(program.forces[i]);
        if latex {
            o.push_str(&format!(
                "\\begin{{multline*}}\nf_{{{}}} \\; ({}) = {e}\n\\end{{multline*}}\n",
                i + 1,
                latex_name(&program.dofs[i].name)
            ));
        } else {
            o.push_str(&format!(
                "f[{}] (`{}`):\n\n```text\n{e}\n```\n\n",
                i + 1,
                program.dofs[i].name
            ));
        }
    }
    heading(&mut o, "External blocks (wheel/rail contact): arguments");
    for call in program.externals.iter().take(program.n_slots) {
        if latex {
            o.push_str(&format!(
                "\\paragraph{{{} ({})}}\n",
                call.name.replace('_', "\\_"),
                call.kind.replace('_', "\\_")
            ));
        } else {
            o.push_str(&format!(
                "### `{}` ({}, {} outputs)\n\n",
                call.name, call.kind, call.n_outputs
            ));
        }
        for (k, a) in call.args.iter().enumerate() {
            let e = pr.show(*a);
            if latex {
                o.push_str(&format!(
                    "\\begin{{multline*}}\n\\mathrm{{arg}}_{{{k}}} = {e}\n\\end{{multline*}}\n"
                ));
            } else {
                o.push_str(&format!("arg{k}:\n\n```text\n{e}\n```\n\n"));
            }
        }
    }
    if latex {
        o.push_str("\\end{document}\n");
    }
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The conventional truck's document names every DOF, has one force entry per DOF and
    /// both formats render.
    #[test]
    fn the_documents_list_every_coordinate_and_force() {
        let src = ModelSource::Builtin("conventional".into());
        let md = document(&src, railcurve_models::Rails::Rigid, Format::Markdown).unwrap();
        let tex = document(&src, railcurve_models::Rails::Rigid, Format::Latex).unwrap();
        for d in ["ws[lead].y", "frame.yaw", "car.roll"] {
            assert!(md.contains(&format!("`{d}`")), "{d}");
        }
        assert_eq!(md.matches("f[").count(), 10);
        assert!(tex.starts_with("\\documentclass"));
        assert!(tex.trim_end().ends_with("\\end{document}"));
        assert_eq!(tex.matches("\\begin{multline*}\nf_{").count(), 10);
    }
}
