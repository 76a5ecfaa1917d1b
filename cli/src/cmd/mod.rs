//! Command-line front end: argument parsing and dispatch, one module per command group. The
//! commands parse their flags (units converted once, with the library's factors), call the
//! analysis library, and print its typed reports or hand them to `railcurve-report`; they hold
//! no numerics and no physics defaults of their own.

use clap::{Args, Parser, Subcommand};
use railcurve::setup::{DeckSource, ModelSource, SetupSpec};
use std::fmt;
use std::path::PathBuf;

mod contact_cmds;
mod creep_cmds;
mod export;
mod inspect;
mod merge;
mod out;
mod patch;
mod roughness;
mod simulate;
mod stability;
mod steady;
mod study;
mod sweep;
mod tradeoff;

pub use out::Out;

/// railcurve: rail vehicle curving dynamics (steady curving, stability, dynamic curving) from
/// models compiled to specialised Rust with exact Jacobians.
#[derive(Debug, Parser)]
#[command(name = "railcurve", version, about, long_about = None)]
pub struct Cli {
    /// Command (default: the baseline comparative study).
    #[command(subcommand)]
    pub command: Option<Command>,
    /// Build every contact-geometry table afresh and keep none on disk (by default tables are
    /// kept in `$RAILCURVE_CACHE_DIR`, else `$XDG_CACHE_HOME/railcurve`, else
    /// `~/.cache/railcurve`, keyed by the profiles' points and the table options;
    /// `RAILCURVE_TABLE_CACHE=off` does the same as this flag).
    #[arg(long, global = true)]
    pub no_table_cache: bool,
}

/// Whether `--no-table-cache` was given (set once, before the command runs).
static NO_TABLE_CACHE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();

/// The contact-geometry table cache of this process: on disk unless `--no-table-cache` or
/// `RAILCURVE_TABLE_CACHE=off` (see [`railcurve::setup::TableCache::from_env`]).
pub fn table_cache() -> railcurve::setup::TableCache {
    railcurve::setup::TableCache::from_env(!NO_TABLE_CACHE.get().copied().unwrap_or(false))
}

/// Commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// List the built-in models with their bodies and DOF counts.
    #[command(after_help = "Example:\n  railcurve models")]
    Models,
    /// Print a model's parameters and contact settings with units, values and provenance.
    #[command(
        after_help = "Examples:\n  railcurve params conventional\n  railcurve params conventional --deck manchester-vehicle-1 --set 'k_px=3e5 lbf/ft' --json"
    )]
    Params(inspect::ParamsArgs),
    /// Print the generated Rust of a model, pretty-printed.
    #[command(
        after_help = "Examples:\n  railcurve expand conventional\n  railcurve expand --model-file models/examples/three_axle.rcm --no-cse"
    )]
    Expand {
        #[command(flatten)]
        model: ModelSel,
        /// Emit without common-subexpression elimination (reference form).
        #[arg(long)]
        no_cse: bool,
    },
    /// Compile a model (built-in or `--model-file`) and report its structure or its diagnostics.
    #[command(
        after_help = "Examples:\n  railcurve check conventional\n  railcurve check --model-file models/examples/three_axle.rcm"
    )]
    Check {
        #[command(flatten)]
        model: ModelSel,
    },
    /// Steady-state curving: equilibrium on a constant curve, contact forces and work.
    #[command(
        after_help = "Examples:\n  railcurve steady conventional --curve-deg 10 --superelevation-in 6 --cant-deficiency-in 0\n  railcurve steady conventional --radius-m 300 --superelevation-mm 100 --speed-mps 20 --wheel heumann --json"
    )]
    Steady(steady::SteadyArgs),
    /// Studies: `baseline` (the default job), `parametric`, `tradeoff`, `curve-entry`; writes a report folder.
    #[command(
        after_help = "Examples:\n  railcurve study baseline --out report/\n  railcurve study parametric --out ch3/"
    )]
    Study(study::StudyArgs),
    /// Dynamic runs along a route (curve entry, any tangent/spiral/curve sequence, hunting from a perturbation): time integration with events.
    #[command(
        after_help = "Examples:\n  railcurve simulate vehicle-conventional --curve-deg 10 --spiral-ft 150 --out entry/\n  railcurve simulate conventional --track tangent:400m --speed-fps 373 --perturb 'ws[lead].y=3mm' --out hunt/"
    )]
    Simulate(Box<simulate::SimulateArgs>),
    /// Sweep one parameter over a grid on several curves (CSV, SVG, resumable; `--shard I/N`
    /// for job arrays).
    #[command(
        after_help = "Example:\n  railcurve sweep conventional --vary 'k_px=1e4 lbf/ft:1e7 lbf/ft:50' --log --curve-deg 2.5,5,10,20 --out kpx/"
    )]
    Sweep(sweep::SweepArgs),
    /// Merge the shard files of a sharded `sweep` or `roughness` run in DIR into its report.
    #[command(after_help = "Example:\n  railcurve sweep-merge kpx/")]
    SweepMerge {
        /// The `--out` folder of the shards.
        dir: PathBuf,
    },
    /// Monte Carlo curve entry over random FRA alignment and friction: percentiles of peak
    /// force, L/V and work with a convergence check (`--shard I/N` for job arrays).
    #[command(
        after_help = "Example:\n  railcurve roughness conventional --realisations 200 --fra-class 4 --mu-range 0.3:0.5 --out mc/"
    )]
    Roughness(roughness::RoughnessArgs),
    /// Wheel/rail contact geometry table and equivalent conicity of a profile pair.
    #[command(
        after_help = "Example:\n  railcurve geometry --wheel s1002 --rail uic60 --rail-inclination 0 --out geo/"
    )]
    Geometry(contact_cmds::GeometryArgs),
    /// Creep forces of one contact patch under a creep law.
    #[command(
        after_help = "Example:\n  railcurve creep --a-mm 6 --b-mm 5 --normal-n 60000 --xi 0.001 --eta 0.002 --spin-per-m 0.1 --mu 0.4 --law she"
    )]
    Creep(contact_cmds::CreepArgs),
    /// Hertz contact ellipse from curvatures and normal force.
    #[command(
        after_help = "Example:\n  railcurve hertz --normal-n 60000 --curvatures 2.17,0,0,3.33"
    )]
    Hertz(contact_cmds::HertzArgs),
    /// Exact (non-Hertzian) contact patches of a real profile pair at one lateral position.
    #[command(
        after_help = "Example:\n  railcurve patch --wheel aar-1in20 --rail uic60 --y-mm 6.4 --wheels left --xi 1e-3 --out patch/"
    )]
    Patch(patch::PatchArgs),
    /// Creep-force curves of several creep laws on one patch (CSV, SVG, largest differences).
    #[command(
        after_help = "Example:\n  railcurve creep-curve --law she,polach,fastsim --vary xi=0:0.005:41 --a-mm 3 --b-mm 6 --normal-n 80000 --mu 0.3 --out curves/"
    )]
    CreepCurve(creep_cmds::CreepCurveArgs),
    /// Kalker's creep coefficients recomputed by the exact solver next to the table values.
    #[command(after_help = "Example:\n  railcurve kalker --a-over-b 0.5 --poisson 0.25 --grid 24")]
    Kalker(creep_cmds::KalkerArgs),
    /// Linear critical speed (lowest speed at which a mode's damping reaches zero).
    #[command(
        after_help = "Examples:\n  railcurve critical-speed conventional --v-max-mps 150 --nonlinear\n  railcurve critical-speed conventional --radius-m 300 --superelevation-mm 100"
    )]
    CriticalSpeed(stability::CriticalSpeedArgs),
    /// Curving/stability tradeoff: critical speed against flanging-wheel work as a parameter varies.
    #[command(
        after_help = "Example:\n  railcurve tradeoff conventional --vary 'k_px=2e4 lbf/ft:2e6 lbf/ft:8' --log --out tradeoff/"
    )]
    Tradeoff(tradeoff::TradeoffArgs),
    /// Eigenvalues, frequencies, damping ratios and mode shapes at one speed.
    #[command(after_help = "Example:\n  railcurve eigen conventional --speed-mps 30")]
    Eigen(stability::EigenArgs),
    /// Root locus: damping and frequency of every oscillatory mode against speed (CSV, SVG).
    #[command(
        after_help = "Example:\n  railcurve root-locus conventional --v-max-mps 120 --out locus/"
    )]
    RootLocus(stability::RootLocusArgs),
    /// Export a model for other tools: `fmu` (FMI 3.0 co-simulation / model exchange) or
    /// `equations` (the derived equations of motion as LaTeX or Markdown).
    #[command(
        after_help = "Examples:\n  railcurve export fmu conventional --deck transit-baseline --out conventional.fmu\n  railcurve export equations conventional --format latex --out conventional.tex"
    )]
    Export(export::ExportArgs),
}

/// Which model: a built-in name or a DSL file.
#[derive(Debug, Clone, Args)]
pub struct ModelSel {
    /// Built-in model name (see `railcurve models`).
    pub model: Option<String>,
    /// A DSL model file (`.rcm`), compiled at run time and evaluated by the interpreter.
    #[arg(long, value_name = "FILE")]
    pub model_file: Option<PathBuf>,
}

impl ModelSel {
    /// The model source.
    pub fn source(&self) -> Result<ModelSource, CliError> {
        match (&self.model, &self.model_file) {
            (Some(_), Some(_)) => Err(CliError::input(
                "give either a built-in model name or `--model-file`, not both",
            )),
            (None, None) => Err(CliError::input(
                "which model? give a built-in name (see `railcurve models`) or `--model-file FILE`",
            )),
            (Some(name), None) => Ok(ModelSource::Builtin(name.clone())),
            (None, Some(path)) => Ok(ModelSource::File(path.clone())),
        }
    }
}

/// A model with its parameter values.
#[derive(Debug, Clone, Args)]
pub struct ModelArgs {
    #[command(flatten)]
    pub sel: ModelSel,
    /// Parameter deck: a built-in deck (`transit-baseline`, `transit-self-steered`,
    /// `transit-forced-steered-i`, `transit-forced-steered-ii`, `manchester-vehicle-1`, `none`);
    /// default: the model's own.
    #[arg(long)]
    pub deck: Option<String>,
    /// A parameter deck file (TOML), layered over `--deck` key by key, `[params]` and
    /// `[contact]` alike.
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Override a parameter: `--set k_px=5e5 lbf/ft` (value with or without a unit; SI if none).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Rails: `rigid` (the model as written; default) or `flexible` (laterally flexible rails
    /// under every wheelset: rail mass `m_r`, stiffness `k_r`, damping `c_r` per rail, the
    /// seed's §2.3.1; a built-in's `-flexible-rails` variant).
    #[arg(long, value_name = "RAILS")]
    pub rails: Option<String>,
}

impl ModelArgs {
    /// The set-up these arguments ask for (without contact overrides).
    pub fn spec(&self) -> Result<SetupSpec, CliError> {
        let mut s = SetupSpec::new(self.sel.source()?);
        if let Some(r) = &self.rails {
            s = s.with_rails(match r.trim().to_ascii_lowercase().as_str() {
                "rigid" => railcurve::models::Rails::Rigid,
                "flexible" => railcurve::models::Rails::Flexible,
                other => {
                    return Err(CliError::input(format!(
                        "--rails {other}: use `rigid` or `flexible`"
                    )))
                }
            });
        }
        if let Some(d) = &self.deck {
            s = s.deck(DeckSource::Builtin(d.clone()));
        }
        if let Some(p) = &self.params {
            s = s.extra_deck(DeckSource::File(p.clone()));
        }
        Ok(s.set_all(&self.set)?)
    }
}

/// Contact overrides of the analysis commands.
#[derive(Debug, Clone, Args)]
pub struct ContactArgs {
    /// Wheel profile (`aar-1in20`, `heumann`, `s1002`, `cone:0.05`, a file, ...).
    #[arg(long)]
    pub wheel: Option<String>,
    /// Rail profile (`worn-aar`, `uic60`, `knife-edge`, a file, ...).
    #[arg(long)]
    pub rail: Option<String>,
    /// Creep law: `linear`, `she`, `polach`, `fastsim` (parabolic bound), `fastsim-elliptic`,
    /// `exact` (Kalker's exact theory on a grid: slow, a reference).
    #[arg(long)]
    pub law: Option<String>,
    /// Grid of `--law exact`, `NX,NY` (the `[contact]` key `exact_grid`; default 16,16).
    #[arg(long, value_name = "NX,NY")]
    pub exact_grid: Option<String>,
    /// Coefficient of friction.
    #[arg(long)]
    pub mu: Option<f64>,
    /// Lateral range of the contact-geometry table, ±mm (the `[contact]` key
    /// `table_y_max_mm`; default 15).
    #[arg(long, value_name = "MM")]
    pub table_y_max_mm: Option<f64>,
    /// Conventions of plain-text profile files and where the gauge is measured.
    #[command(flatten)]
    pub import: ImportArgs,
}

/// Conventions of plain-text profile files and the gauge point: the flags of the `[contact]`
/// keys `profile_convention`, `wheel_mirror_y`, `wheel_flip_z`, `rail_mirror_y`,
/// `rail_flip_z`, `gauge_reference` and `gauge_point_mm` (see `docs/formulation.md`,
/// "Profile conventions"). Parsed here; the library applies them when it reads the files.
#[derive(Debug, Clone, Default, Args)]
pub struct ImportArgs {
    /// Convention of plain-text profile files: `railcurve` (default: wheel y toward the flange
    /// back, z radius increment; rail y toward the gauge side, z up) or `en15302` / `uic519`
    /// (wheel y toward the field side, z up; rail gauge side at -y, z up).
    #[arg(long, value_name = "NAME")]
    pub profile_convention: Option<String>,
    /// Negate y of a plain-text wheel file as it is read (`=false` to undo the convention's).
    #[arg(long, value_name = "BOOL", num_args = 0..=1, require_equals = true, default_missing_value = "true")]
    pub wheel_mirror_y: Option<bool>,
    /// Negate z of a plain-text wheel file as it is read (z up in the file).
    #[arg(long, value_name = "BOOL", num_args = 0..=1, require_equals = true, default_missing_value = "true")]
    pub wheel_flip_z: Option<bool>,
    /// Negate y of a plain-text rail file as it is read (gauge side at -y in the file).
    #[arg(long, value_name = "BOOL", num_args = 0..=1, require_equals = true, default_missing_value = "true")]
    pub rail_mirror_y: Option<bool>,
    /// Negate z of a plain-text rail file as it is read (z down in the file).
    #[arg(long, value_name = "BOOL", num_args = 0..=1, require_equals = true, default_missing_value = "true")]
    pub rail_flip_z: Option<bool>,
    /// Where the gauge is measured: `top` (14 mm below the highest point of the inclined rail,
    /// the default) or `origin` (14 mm below the rail profile's origin).
    #[arg(long, value_name = "top|origin")]
    pub gauge_reference: Option<String>,
    /// Explicit gauge point `Y,Z` in mm in the rail profile's own coordinates (as read, before
    /// the inclination); replaces --gauge-reference.
    #[arg(long, value_name = "Y,Z", allow_hyphen_values = true)]
    pub gauge_point_mm: Option<String>,
}

impl ImportArgs {
    /// The flags as `[contact]` keys and values, each checked by the library's parser (a bad
    /// value names its flag and the fix).
    pub fn settings(&self) -> Result<Vec<(&'static str, String)>, CliError> {
        use railcurve::setup::contact as c;
        let mut out = Vec::new();
        if let Some(v) = &self.profile_convention {
            c::parse_convention(v).map_err(flag_setting_error)?;
            out.push(("profile_convention", v.clone()));
        }
        for (k, v) in [
            ("wheel_mirror_y", self.wheel_mirror_y),
            ("wheel_flip_z", self.wheel_flip_z),
            ("rail_mirror_y", self.rail_mirror_y),
            ("rail_flip_z", self.rail_flip_z),
        ] {
            if let Some(b) = v {
                out.push((k, b.to_string()));
            }
        }
        if let Some(v) = &self.gauge_reference {
            c::parse_gauge_reference(v).map_err(flag_setting_error)?;
            out.push(("gauge_reference", v.clone()));
        }
        if let Some(v) = &self.gauge_point_mm {
            c::parse_gauge_point_mm(v).map_err(flag_setting_error)?;
            out.push(("gauge_point_mm", v.clone()));
        }
        Ok(out)
    }

    /// The import switches and gauge reference these flags give (the library's resolution of
    /// the `[contact]` keys, so flags and decks mean the same).
    pub fn resolve(
        &self,
    ) -> Result<
        (
            railcurve::runtime::contact::profile::PairImport,
            railcurve::runtime::contact::geometry::GaugeReference,
        ),
        CliError,
    > {
        let mut settings = railcurve::setup::ContactSettings::default();
        for (k, v) in self.settings()? {
            settings.set(k, &v, "flag").map_err(flag_setting_error)?;
        }
        let config = railcurve::setup::ContactConfig::resolve(&settings, None)
            .map_err(flag_setting_error)?;
        Ok((config.import, config.track.gauge_reference))
    }
}

/// A contact-setting error with the key written as its flag (`gauge_point_mm` is
/// `--gauge-point-mm`).
pub fn flag_setting_error(e: railcurve::setup::ContactError) -> CliError {
    match e {
        railcurve::setup::ContactError::Setting { key, value, reason } => {
            CliError::input(format!("--{} `{value}`: {reason}", key.replace('_', "-")))
        }
        other => CliError::input(other.to_string()),
    }
}

impl ContactArgs {
    /// Add the overrides to a set-up (the import and gauge flags checked first, each error
    /// naming its flag).
    pub fn apply(&self, mut s: SetupSpec) -> Result<SetupSpec, CliError> {
        let pairs = [
            ("wheel", self.wheel.clone()),
            ("rail", self.rail.clone()),
            ("law", self.law.clone()),
            ("exact_grid", self.exact_grid.clone()),
            ("mu", self.mu.map(|m| m.to_string())),
            ("table_y_max_mm", self.table_y_max_mm.map(|m| m.to_string())),
        ];
        for (k, v) in pairs {
            if let Some(v) = v {
                s = s.contact(k, &v);
            }
        }
        for (k, v) in self.import.settings()? {
            s = s.contact(k, &v);
        }
        Ok(s)
    }
}

/// Errors of a command: bad input (exit code 2; every message names the field or flag and the
/// fix) or an output that could not be written (exit code 3).
#[derive(Debug)]
pub enum CliError {
    /// Bad input (exit code 2).
    Input(String),
    /// An output file or folder could not be written (exit code 3).
    Write(String),
}

impl CliError {
    /// A bad-input error.
    pub fn input(m: impl Into<String>) -> Self {
        CliError::Input(m.into())
    }

    /// The exit code: 2 for bad input, 3 for a write failure.
    pub fn exit_code(&self) -> i32 {
        match self {
            CliError::Input(_) => 2,
            CliError::Write(_) => 3,
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::Input(m) | CliError::Write(m) => write!(f, "{m}"),
        }
    }
}

macro_rules! from_error {
    ($($t:ty),*) => {$(
        impl From<$t> for CliError {
            fn from(e: $t) -> Self {
                CliError::Input(e.to_string())
            }
        }
    )*};
}

from_error!(
    railcurve::Error,
    railcurve::case::CaseError,
    railcurve::setup::SetupError,
    railcurve::setup::DeckError,
    railcurve::setup::ContactError,
    railcurve::steady::SteadyError,
    railcurve::linear::LinearError,
    railcurve::simulate::SimulateError,
    railcurve::hunting::HuntingError,
    railcurve::sweep::SweepError,
    railcurve::roughness::RoughnessError,
    railcurve::tradeoff::TradeoffError,
    railcurve::studies::StudyError,
    railcurve::runtime::track::TrackError,
    std::io::Error
);

/// A report error of `--out`, prefixed with the flag (exit 3 for a write failure, see the
/// `From` conversion below).
pub fn out_error(e: railcurve_report::ReportError) -> CliError {
    match CliError::from(e) {
        CliError::Write(m) => CliError::Write(format!("--out: {m}")),
        CliError::Input(m) => CliError::Input(format!("--out: {m}")),
    }
}

/// A report that could not be written is a write failure (exit 3); a report refused for its
/// content (shards of different runs, an unreadable checkpoint, a plot without data) is bad
/// input (exit 2).
impl From<railcurve_report::ReportError> for CliError {
    fn from(e: railcurve_report::ReportError) -> Self {
        match e {
            railcurve_report::ReportError::Io { .. } => CliError::Write(e.to_string()),
            other => CliError::Input(other.to_string()),
        }
    }
}

/// Run a command; returns the exit code (0 success, 1 a solver did not converge).
pub fn run(cli: Cli, out: &mut Out) -> Result<i32, CliError> {
    let _ = NO_TABLE_CACHE.set(cli.no_table_cache);
    match cli.command {
        None => study::run(&study::StudyArgs::default(), out),
        Some(Command::Models) => inspect::models(out),
        Some(Command::Params(a)) => inspect::params(&a, out),
        Some(Command::Expand { model, no_cse }) => inspect::expand(&model, no_cse, out),
        Some(Command::Check { model }) => inspect::check(&model, out),
        Some(Command::Steady(a)) => steady::run(&a, out),
        Some(Command::Study(a)) => study::run(&a, out),
        Some(Command::Sweep(a)) => sweep::run(&a, out),
        Some(Command::SweepMerge { dir }) => merge::run(&dir, out),
        Some(Command::Roughness(a)) => roughness::run(&a, out),
        Some(Command::Tradeoff(a)) => tradeoff::run(&a, out),
        Some(Command::Simulate(a)) => simulate::run(&a, out),
        Some(Command::Geometry(a)) => contact_cmds::geometry(&a, out),
        Some(Command::Creep(a)) => contact_cmds::creep(&a, out),
        Some(Command::Hertz(a)) => contact_cmds::hertz(&a, out),
        Some(Command::Patch(a)) => patch::run(&a, out),
        Some(Command::CreepCurve(a)) => creep_cmds::creep_curve(&a, out),
        Some(Command::Kalker(a)) => creep_cmds::kalker(&a, out),
        Some(Command::CriticalSpeed(a)) => stability::critical_speed(&a, out),
        Some(Command::Eigen(a)) => stability::eigen(&a, out),
        Some(Command::RootLocus(a)) => stability::root_locus(&a, out),
        Some(Command::Export(a)) => export::run(&a, out),
    }
}

/// A number as a message shows it: plain when moderate, in exponent form when huge or tiny
/// (`1e308`, not three hundred digits).
pub fn show(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-4..1e7).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// Fail fast on an output folder that cannot be made: when the nearest existing ancestor of
/// `dir` is not a folder (`--out file.txt/report`), the run would compute for minutes and then
/// fail to write; this says so first (exit 3, naming the path). Creates nothing.
pub fn check_out_dir(dir: &std::path::Path) -> Result<(), CliError> {
    let mut p = dir;
    loop {
        match std::fs::metadata(p) {
            Ok(m) if m.is_dir() => return Ok(()),
            Ok(_) => {
                return Err(CliError::Write(format!(
                    "--out: cannot write `{}`: `{}` is a file, not a folder",
                    dir.display(),
                    p.display()
                )))
            }
            Err(_) => match p.parent() {
                Some(q) if !q.as_os_str().is_empty() => p = q,
                _ => return Ok(()),
            },
        }
    }
}

/// `v` if finite and > 0, else an error naming `--flag`.
pub fn positive(flag: &str, v: f64) -> Result<f64, CliError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(CliError::input(format!(
            "--{flag} must be a positive finite number, got {}",
            show(v)
        )))
    }
}

/// The route and speed of a curve entry (`simulate`, `roughness`), in the seed's units.
#[derive(Debug, Clone, Args)]
pub struct EntryArgs {
    /// Curve, US degree of curve (chord definition).
    #[arg(long, default_value_t = railcurve::simulate::baseline::CURVE_DEG)]
    pub curve_deg: f64,
    /// Superelevation of the curve, in.
    #[arg(long, default_value_t = railcurve::simulate::baseline::SUPERELEVATION_IN)]
    pub superelevation_in: f64,
    /// Rail-centre spacing, m.
    #[arg(long, default_value_t = railcurve::runtime::track::geometry::STANDARD_RAIL_SPACING)]
    pub rail_spacing_m: f64,
    /// Entry spiral length, ft (the seed's baseline is 150 ft).
    #[arg(long, default_value_t = railcurve::simulate::baseline::SPIRAL_FT)]
    pub spiral_ft: f64,
    /// Tangent before the spiral, m.
    #[arg(long, default_value_t = railcurve::simulate::baseline::TANGENT_M)]
    pub tangent_m: f64,
    /// Length of curve after the spiral, m.
    #[arg(long, default_value_t = railcurve::simulate::baseline::CURVE_M)]
    pub curve_m: f64,
    /// Speed, ft/s (default: the balance speed of the curve).
    #[arg(long)]
    pub speed_fps: Option<f64>,
    /// Output interval, m of travel.
    #[arg(long, default_value_t = railcurve::simulate::baseline::OUTPUT_EVERY_M)]
    pub every_m: f64,
}

impl EntryArgs {
    /// The SI curve entry.
    pub fn entry(&self) -> Result<railcurve::simulate::CurveEntry, CliError> {
        entry(&railcurve::simulate::EntrySpec {
            curve_deg: Some(self.curve_deg),
            superelevation_in: Some(self.superelevation_in),
            rail_spacing_m: Some(self.rail_spacing_m),
            spiral_ft: Some(self.spiral_ft),
            tangent_m: Some(self.tangent_m),
            curve_m: Some(self.curve_m),
            speed_fps: self.speed_fps,
            speed_mps: None,
            every_m: Some(self.every_m),
        })
    }
}

/// The SI curve entry of `spec`, a bad field named by its flag (`every_m` is `--every-m`).
pub fn entry(
    spec: &railcurve::simulate::EntrySpec,
) -> Result<railcurve::simulate::CurveEntry, CliError> {
    use railcurve::simulate::SimulateError;
    spec.resolve().map_err(|e| match e {
        SimulateError::InvalidSetting {
            name,
            value,
            reason,
        } => CliError::input(format!(
            "--{} {}: {reason}",
            name.replace('_', "-"),
            show(value)
        )),
        other => CliError::input(other.to_string()),
    })
}

/// Print the set-up's notes (to stderr: they are remarks, not results).
pub fn notes(notes: &[String]) {
    for n in notes {
        eprintln!("note: {n}");
    }
}

/// Print the warnings about the profiles (to stderr).
pub fn profile_warnings(warnings: &[railcurve::setup::contact::ProfileWarning]) {
    for w in warnings {
        eprintln!("warning: {w}");
    }
}
