//! `models`, `params`, `expand`, `check`: inspecting models and their parameters.

use super::{CliError, ModelArgs, ModelSel};
use railcurve::codegen::{emit, pretty, EmitOptions};
use railcurve::deck::si_unit;

pub fn models() -> Result<i32, CliError> {
    println!(
        "{:<22} {:>6} {:>6} {:>7}  description",
        "model", "bodies", "DOFs", "params"
    );
    for b in railcurve::models::BUILTINS {
        let m = (b.build)();
        let i = m.info();
        println!(
            "{:<22} {:>6} {:>6} {:>7}  {}",
            b.name,
            i.bodies.len(),
            i.n_dof(),
            i.params.len(),
            b.summary
        );
    }
    println!("\nDOF counts include the spin perturbation of each wheelset. `railcurve params MODEL` lists parameters;");
    println!("`railcurve check MODEL` lists bodies and DOFs.");
    Ok(0)
}

pub fn params(a: &ModelArgs) -> Result<i32, CliError> {
    let (r, deck, origins) = a.resolve()?;
    let info = r.model.info();
    let values = r.model.param_values();
    println!("model `{}`, deck `{}`", info.name, deck.name);
    if !deck.provenance.is_empty() {
        println!("deck provenance: {}", deck.provenance);
    }
    println!(
        "\n{:<10} {:>14} {:<14} {:<40} source",
        "parameter", "value (SI)", "unit", "meaning"
    );
    for (k, p) in info.params.iter().enumerate() {
        println!(
            "{:<10} {:>14.6e} {:<14} {:<40} {}",
            p.name,
            values[k],
            si_unit(p.dim),
            p.doc,
            origins[k]
        );
    }
    if !deck.contact.entries.is_empty() {
        println!("\ncontact settings:");
        for (k, v) in &deck.contact.entries {
            println!("  {k} = {v}");
        }
    }
    Ok(0)
}

pub fn expand(sel: &ModelSel, no_cse: bool) -> Result<i32, CliError> {
    let r = sel.resolve()?;
    let prog = railcurve::codegen::compile_str(&r.source, &r.file)
        .map_err(|e| CliError::Msg(e.to_string()))?;
    let opts = if no_cse {
        EmitOptions {
            cse: false,
            chunk: 1,
        }
    } else {
        EmitOptions::default()
    };
    println!("{}", pretty(&emit(&prog, opts)));
    Ok(0)
}

pub fn check(sel: &ModelSel) -> Result<i32, CliError> {
    let r = sel.resolve()?;
    let prog = railcurve::codegen::compile_str(&r.source, &r.file)
        .map_err(|e| CliError::Msg(e.to_string()))?;
    let info = r.model.info();
    println!(
        "model `{}` ({}): {} bodies, {} DOFs, {} parameters, {} contacts",
        info.name,
        r.file,
        info.bodies.len(),
        info.n_dof(),
        info.params.len(),
        info.externals.len()
    );
    for b in &info.bodies {
        let dofs: Vec<&str> = info
            .dofs
            .iter()
            .filter(|d| info.body_index(&b.name) == Some(d.body))
            .map(|d| d.name.as_str())
            .collect();
        println!(
            "  {:<12} x = {:>8.4} m  {}  [{}]",
            b.name,
            b.x,
            if b.wheelset { "wheelset" } else { "body    " },
            dofs.join(", ")
        );
    }
    let n = info.n_dof();
    println!(
        "sparsity: df/dq {} of {} entries, df/dqd {} of {}; expression DAG: {} nodes",
        info.dfdq_pattern.len(),
        n * n,
        info.dfdqd_pattern.len(),
        n * n,
        prog.arena.len()
    );
    Ok(0)
}
