//! `models`, `params`, `expand`, `check`: inspecting models, their parameters and contact
//! settings.

use super::{CliError, ContactArgs, ModelArgs, ModelSel, Out};
use crate::outln;
use clap::Args;
use railcurve::codegen::{emit, pretty, EmitOptions};
use railcurve::setup::{ContactKey, ParamEntry, CONTACT_KEYS};
use serde::Serialize;

pub fn models(out: &mut Out) -> Result<i32, CliError> {
    let w = railcurve::models::BUILTINS
        .iter()
        .map(|b| b.name.len())
        .max()
        .unwrap_or(5);
    outln!(
        out,
        "{:<w$} {:>6} {:>6} {:>7}  {:<26} description",
        "model",
        "bodies",
        "DOFs",
        "params",
        "default deck"
    );
    for b in railcurve::models::BUILTINS {
        let m = (b.build)();
        let i = m.info();
        outln!(
            out,
            "{:<w$} {:>6} {:>6} {:>7}  {:<26} {}",
            b.name,
            i.bodies.len(),
            i.n_dof(),
            i.params.len(),
            b.default_deck,
            b.summary
        );
    }
    outln!(out, "\nDOF counts include the spin perturbation of each wheelset. `railcurve params MODEL` lists parameters;");
    outln!(out, "`railcurve check MODEL` lists bodies and DOFs.");
    Ok(0)
}

/// `params` arguments.
#[derive(Debug, Args)]
pub struct ParamsArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub contact: ContactArgs,
    /// Print JSON: every parameter and contact setting with value, unit, meaning and source.
    #[arg(long)]
    pub json: bool,
}

/// One contact setting in the listing.
#[derive(Debug, Serialize)]
struct ContactEntry {
    key: &'static str,
    value: String,
    unit: &'static str,
    meaning: &'static str,
    source: String,
}

#[derive(Debug, Serialize)]
struct ParamsJson<'a> {
    model: String,
    deck: String,
    provenance: Vec<(String, String)>,
    params: &'a [ParamEntry],
    contact: Vec<ContactEntry>,
    contact_pairs: Vec<(String, String, String)>,
    unused_deck_keys: &'a [String],
    creep_coefficient_convention: &'static str,
}

/// The seed's and Kalker's index conventions of the creep coefficients.
const CONVENTION: &str = "creep coefficients in the seed's notation: f11 lateral (= G a b C22), f12 lateral/spin (= G (ab)^1.5 C23), f22 spin (= G (ab)^2 C33), f33 longitudinal (= G a b C11); Kalker's C11 is longitudinal, C22 lateral (as `railcurve creep --json` prints them)";

pub fn params(a: &ParamsArgs, out: &mut Out) -> Result<i32, CliError> {
    let c = a.contact.apply(a.model.spec()?)?.configure()?;
    // Resolving checks every contact setting (the listing shows what the analyses would use).
    let config = c.contact_config()?;
    super::profile_warnings(&railcurve::setup::contact::profile_warnings(&config));
    let contact: Vec<ContactEntry> = CONTACT_KEYS
        .iter()
        .map(|k: &ContactKey| {
            let s = c.contact_settings.entries.get(k.key);
            ContactEntry {
                key: k.key,
                value: s.map_or_else(|| k.default.to_string(), |s| s.text.clone()),
                unit: k.unit,
                meaning: k.meaning,
                source: s.map_or_else(|| "default".to_string(), |s| s.origin.clone()),
            }
        })
        .collect();
    let pairs: Vec<(String, String, String)> = config
        .pairs
        .iter()
        .map(|(n, p)| (n.clone(), p.wheel.to_string(), p.rail.to_string()))
        .collect();
    let info = c.model.info();
    if a.json {
        let j = ParamsJson {
            model: info.name.clone(),
            deck: c.decks.name(),
            provenance: c.decks.provenance(),
            params: &c.params,
            contact,
            contact_pairs: pairs,
            unused_deck_keys: &c.unused_deck_keys,
            creep_coefficient_convention: CONVENTION,
        };
        outln!(
            out,
            "{}",
            serde_json::to_string_pretty(&j).map_err(|e| CliError::input(e.to_string()))?
        );
        return Ok(0);
    }
    super::notes(&c.notes);
    outln!(out, "model `{}`, deck `{}`", info.name, c.decks.name());
    for (d, p) in c.decks.provenance() {
        outln!(out, "deck provenance ({d}): {p}");
    }
    let width = |f: &dyn Fn(&ParamEntry) -> usize, min: usize| {
        c.params.iter().map(f).max().unwrap_or(0).max(min)
    };
    // Bounds as declared in the model (`-` when it declares none).
    let bounds = |p: &ParamEntry| {
        if p.bounds.is_unbounded() {
            "-".to_string()
        } else {
            p.bounds.to_string()
        }
    };
    let (wn, wu, wb, wm) = (
        width(&|p| p.name.chars().count(), 9),
        width(&|p| p.unit.chars().count(), 4),
        width(&|p| bounds(p).chars().count(), 6),
        width(&|p| p.meaning.chars().count(), 7),
    );
    outln!(
        out,
        "\n{:<wn$} {:>14} {:<wu$} {:<wb$} {:<wm$} source",
        "parameter",
        "value (SI)",
        "unit",
        "bounds",
        "meaning"
    );
    for p in &c.params {
        outln!(
            out,
            "{:<wn$} {:>14.6e} {:<wu$} {:<wb$} {:<wm$} {}",
            p.name,
            p.value,
            p.unit,
            bounds(p),
            p.meaning,
            p.origin
        );
    }
    if !c.unused_deck_keys.is_empty() {
        outln!(
            out,
            "\ndeck parameters this model does not have (other models' parameters): {}",
            c.unused_deck_keys.join(", ")
        );
    }
    let wk = contact.iter().map(|e| e.key.len()).max().unwrap_or(3);
    let wv = contact
        .iter()
        .map(|e| e.value.chars().count())
        .max()
        .unwrap_or(5);
    let wu = contact.iter().map(|e| e.unit.len()).max().unwrap_or(4);
    outln!(out, "\ncontact settings (`[contact]` keys of a deck):");
    outln!(
        out,
        "{:<wk$} {:<wv$} {:<wu$} {:<24} meaning",
        "key",
        "value",
        "unit",
        "source"
    );
    for e in &contact {
        outln!(
            out,
            "{:<wk$} {:<wv$} {:<wu$} {:<24} {}",
            e.key,
            e.value,
            e.unit,
            e.source,
            e.meaning
        );
    }
    outln!(out, "\nprofile pairs (a contact chooses one with `profile = \"NAME\"`; more under `[contact.pairs.NAME]`):");
    for (n, w, r) in &pairs {
        outln!(out, "  {n}: {w} wheel on {r} rail");
    }
    outln!(out, "\nNote: {CONVENTION}.");
    Ok(0)
}

pub fn expand(sel: &ModelSel, no_cse: bool, out: &mut Out) -> Result<i32, CliError> {
    let m = sel.source()?.load()?;
    let prog = m.program()?;
    let opts = if no_cse {
        EmitOptions {
            cse: false,
            chunk: 1,
        }
    } else {
        EmitOptions::default()
    };
    outln!(out, "{}", pretty(&emit(&prog, opts)));
    Ok(0)
}

pub fn check(sel: &ModelSel, out: &mut Out) -> Result<i32, CliError> {
    let m = sel.source()?.load()?;
    let prog = m.program()?;
    let info = m.model.info();
    outln!(
        out,
        "model `{}` ({}): {} bodies, {} DOFs, {} parameters, {} contacts",
        info.name,
        m.file,
        info.bodies.len(),
        info.n_dof(),
        info.params.len(),
        info.externals.len()
    );
    for (bi, b) in info.bodies.iter().enumerate() {
        let dofs: Vec<&str> = info
            .dofs
            .iter()
            .filter(|d| d.body == bi)
            .map(|d| d.name.as_str())
            .collect();
        outln!(
            out,
            "  {:<12} x = {:>8.4} m  {}  [{}]",
            b.name,
            b.x,
            if b.wheelset { "wheelset" } else { "body    " },
            dofs.join(", ")
        );
    }
    let n = info.n_dof();
    outln!(
        out,
        "sparsity: df/dq {} of {} entries, df/dqd {} of {}; expression DAG: {} nodes",
        info.dfdq_pattern.len(),
        n * n,
        info.dfdqd_pattern.len(),
        n * n,
        prog.arena.len()
    );
    Ok(0)
}
