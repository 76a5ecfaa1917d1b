//! Command-line front end: argument parsing and dispatch. Each command lives in its own module.

use clap::{Args, Parser, Subcommand};
use railcurve::deck::{Deck, DeckError};
use railcurve::runtime::Model;
use railcurve::InterpretedModel;
use std::fmt;

mod contact_cmds;
mod inspect;
mod simulate;
mod stability;
mod steady;
mod study;
mod sweep;
mod tradeoff;

/// railcurve: rail vehicle curving dynamics (steady curving, stability, dynamic curving) from
/// models compiled to specialised Rust with exact Jacobians.
#[derive(Debug, Parser)]
#[command(name = "railcurve", version, about, long_about = None)]
pub struct Cli {
    /// Command (default: the baseline comparative study).
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// Commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// List the built-in models with their bodies and DOF counts.
    Models,
    /// Print a model's parameters with units, values and provenance.
    Params(ModelArgs),
    /// Print the generated Rust of a model, pretty-printed.
    Expand {
        #[command(flatten)]
        model: ModelSel,
        /// Emit without common-subexpression elimination (reference form).
        #[arg(long)]
        no_cse: bool,
    },
    /// Compile a model (built-in or `--model-file`) and report its structure or its diagnostics.
    Check {
        #[command(flatten)]
        model: ModelSel,
    },
    /// Steady-state curving: equilibrium on a constant curve, contact forces and work.
    Steady(steady::SteadyArgs),
    /// Studies: `baseline` (the default job) and more; writes a report folder.
    Study(study::StudyArgs),
    /// Dynamic curve entry: time integration through a spiral into a curve.
    Simulate(simulate::SimulateArgs),
    /// Sweep one parameter over a grid on several curves (CSV, SVG, resumable).
    Sweep(sweep::SweepArgs),
    /// Wheel/rail contact geometry table and equivalent conicity of a profile pair.
    Geometry(contact_cmds::GeometryArgs),
    /// Creep forces of one contact patch under a creep law.
    Creep(contact_cmds::CreepArgs),
    /// Hertz contact ellipse from curvatures and normal force.
    Hertz(contact_cmds::HertzArgs),
    /// Linear critical speed (lowest speed at which a mode's damping reaches zero).
    CriticalSpeed(stability::CriticalSpeedArgs),
    /// Curving/stability tradeoff: critical speed against flanging-wheel work as a parameter varies.
    Tradeoff(tradeoff::TradeoffArgs),
    /// Eigenvalues, frequencies, damping ratios and mode shapes at one speed.
    Eigen(stability::EigenArgs),
    /// Root locus: damping and frequency of every oscillatory mode against speed (CSV, SVG).
    RootLocus(stability::RootLocusArgs),
}

/// Which model: a built-in name or a DSL file.
#[derive(Debug, Clone, Args)]
pub struct ModelSel {
    /// Built-in model name (see `railcurve models`).
    pub model: Option<String>,
    /// A DSL model file (`.rcm`), compiled at run time and evaluated by the interpreter.
    #[arg(long, value_name = "FILE")]
    pub model_file: Option<String>,
}

/// A model with its parameter values.
#[derive(Debug, Clone, Args)]
pub struct ModelArgs {
    #[command(flatten)]
    pub sel: ModelSel,
    /// Built-in parameter deck (`transit-baseline`, `manchester-vehicle-1`, `none`).
    #[arg(long)]
    pub deck: Option<String>,
    /// A parameter deck file (TOML); applied after `--deck`.
    #[arg(long, value_name = "FILE")]
    pub params: Option<String>,
    /// Override a parameter: `--set k_px=5e5 lbf/ft` (value with or without a unit; SI if none).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

/// Errors reported with exit code 2.
#[derive(Debug)]
pub enum CliError {
    /// A message.
    Msg(String),
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::Msg(m) => write!(f, "{m}"),
        }
    }
}

impl From<DeckError> for CliError {
    fn from(e: DeckError) -> Self {
        CliError::Msg(e.to_string())
    }
}

impl From<std::io::Error> for CliError {
    fn from(e: std::io::Error) -> Self {
        CliError::Msg(e.to_string())
    }
}

/// A resolved model: boxed, with its source and the deck name it ran on.
pub struct Resolved {
    pub model: Box<dyn Model>,
    pub source: String,
    pub file: String,
    pub default_deck: &'static str,
}

impl ModelSel {
    /// Build the selected model (generated code for built-ins, the interpreter for files).
    pub fn resolve(&self) -> Result<Resolved, CliError> {
        match (&self.model, &self.model_file) {
            (Some(_), Some(_)) => Err(CliError::Msg(
                "give either a built-in model name or `--model-file`, not both".into(),
            )),
            (None, None) => Err(CliError::Msg(
                "which model? give a built-in name (see `railcurve models`) or `--model-file FILE`"
                    .into(),
            )),
            (Some(name), None) => match railcurve::models::find(name) {
                Some(b) => Ok(Resolved {
                    model: (b.build)(),
                    source: b.source.to_string(),
                    file: format!("{}.rcm", b.name),
                    default_deck: b.default_deck,
                }),
                None => {
                    let names: Vec<&str> =
                        railcurve::models::BUILTINS.iter().map(|b| b.name).collect();
                    let hint = railcurve::codegen::diag::suggest(name, names.iter().copied())
                        .map(|h| format!(" (did you mean `{h}`?)"))
                        .unwrap_or_default();
                    Err(CliError::Msg(format!("unknown model `{name}`{hint}; built-in models are: {}; or load a file with `--model-file`", names.join(", "))))
                }
            },
            (None, Some(path)) => {
                let src = std::fs::read_to_string(path)
                    .map_err(|e| CliError::Msg(format!("cannot read model file `{path}`: {e}")))?;
                let m = InterpretedModel::from_source(&src, path)
                    .map_err(|e| CliError::Msg(format!("model file has errors:\n{e}")))?;
                Ok(Resolved {
                    model: Box::new(m),
                    source: src,
                    file: path.clone(),
                    default_deck: "none",
                })
            }
        }
    }
}

impl ModelArgs {
    /// Build the model and apply the deck(s) and overrides. Returns the model, the deck and the
    /// origin of each parameter value.
    pub fn resolve(&self) -> Result<(Resolved, Deck, Vec<String>), CliError> {
        let mut r = self.sel.resolve()?;
        let deck_name = self
            .deck
            .clone()
            .unwrap_or_else(|| r.default_deck.to_string());
        let deck = Deck::builtin(&deck_name)?;
        let mut origins = deck.apply(r.model.as_mut(), &[])?;
        let deck = match &self.params {
            Some(path) => {
                let d = Deck::from_file(path)?;
                let o2 = d.apply(r.model.as_mut(), &[])?;
                for (o, n) in origins.iter_mut().zip(o2) {
                    if n != "model default" {
                        *o = n;
                    }
                }
                d
            }
            None => deck,
        };
        if !self.set.is_empty() {
            let o3 = Deck::empty().apply(r.model.as_mut(), &self.set)?;
            for (o, n) in origins.iter_mut().zip(o3) {
                if n == "--set" {
                    *o = n;
                }
            }
        }
        Ok((r, deck, origins))
    }
}

/// Run a command; returns the exit code.
pub fn run(cli: Cli) -> Result<i32, CliError> {
    match cli.command {
        None => study::run(&study::StudyArgs::default()),
        Some(Command::Models) => inspect::models(),
        Some(Command::Params(a)) => inspect::params(&a),
        Some(Command::Expand { model, no_cse }) => inspect::expand(&model, no_cse),
        Some(Command::Check { model }) => inspect::check(&model),
        Some(Command::Steady(a)) => steady::run(&a),
        Some(Command::Study(a)) => study::run(&a),
        Some(Command::Sweep(a)) => sweep::run(&a),
        Some(Command::Tradeoff(a)) => tradeoff::run(&a),
        Some(Command::Simulate(a)) => simulate::run(&a),
        Some(Command::Geometry(a)) => contact_cmds::geometry(&a),
        Some(Command::Creep(a)) => contact_cmds::creep(&a),
        Some(Command::Hertz(a)) => contact_cmds::hertz(&a),
        Some(Command::CriticalSpeed(a)) => stability::critical_speed(&a),
        Some(Command::Eigen(a)) => stability::eigen(&a),
        Some(Command::RootLocus(a)) => stability::root_locus(&a),
    }
}
