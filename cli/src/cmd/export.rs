//! `railcurve export fmu` and `railcurve export equations`.

use super::{CliError, ContactArgs, ModelArgs, ModelSel, Out};
use crate::outln;
use clap::{Args, Subcommand};
use railcurve::fmu::{export, ExportSpec, FmuError, FmuKind};
use std::path::{Path, PathBuf};

/// File name of the FMU shared library that `cargo build --release -p railcurve-fmu` makes.
pub const LIBRARY_FILE: &str = "librailcurve_fmu.so";
/// Environment variable naming the FMU shared library.
pub const LIBRARY_ENV: &str = "RAILCURVE_FMU_LIBRARY";

/// `railcurve export ...`.
#[derive(Debug, Args)]
pub struct ExportArgs {
    /// What to export.
    #[command(subcommand)]
    pub what: ExportCommand,
}

/// Export targets.
#[derive(Debug, Subcommand)]
pub enum ExportCommand {
    /// A Functional Mock-up Unit (FMI 3.0, co-simulation and/or model exchange) for other
    /// simulation tools (docs/export.md).
    #[command(
        after_help = "Example:\n  railcurve export fmu conventional --deck transit-baseline --kind both --out conventional.fmu"
    )]
    Fmu(Box<FmuArgs>),
    /// The derived equations of motion (M and f, before CSE) as a LaTeX or Markdown document.
    #[command(
        after_help = "Example:\n  railcurve export equations conventional --format latex --out conventional.tex"
    )]
    Equations(EquationsArgs),
}

/// `railcurve export fmu`.
#[derive(Debug, Args)]
pub struct FmuArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub contact: ContactArgs,
    /// The FMU to write (`.fmu`).
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// FMI version (only 3.0).
    #[arg(long, default_value = "3.0")]
    pub fmi: String,
    /// Interfaces: `cs` (co-simulation), `me` (model exchange) or `both`.
    #[arg(long, default_value = "both")]
    pub kind: String,
    /// Start value of the `speed` input, m/s.
    #[arg(long, default_value_t = railcurve::fmu::DEFAULT_START_SPEED_MPS)]
    pub start_speed_mps: f64,
    /// Default relative tolerance of the co-simulation integrator (the importer's replaces it).
    #[arg(long, default_value_t = railcurve::simulate::DEFAULT_RTOL)]
    pub tolerance: f64,
    /// The FMU shared library to package (default: `$RAILCURVE_FMU_LIBRARY`, else
    /// `librailcurve_fmu.so` beside the railcurve executable).
    #[arg(long, value_name = "FILE")]
    pub library: Option<PathBuf>,
}

/// `railcurve export equations`.
#[derive(Debug, Args)]
pub struct EquationsArgs {
    #[command(flatten)]
    pub model: ModelSel,
    /// `latex` or `markdown`.
    #[arg(long, default_value = "markdown")]
    pub format: String,
    /// Rails: `rigid` (default) or `flexible`.
    #[arg(long, value_name = "RAILS")]
    pub rails: Option<String>,
    /// Write the document here (default: standard output).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
}

/// Run `railcurve export`.
pub fn run(a: &ExportArgs, out: &mut Out) -> Result<i32, CliError> {
    match &a.what {
        ExportCommand::Fmu(f) => fmu(f, out),
        ExportCommand::Equations(e) => equations(e, out),
    }
}

/// The shared library to package: `--library`, `$RAILCURVE_FMU_LIBRARY`, or beside the
/// executable; a clear error naming what to build otherwise.
fn find_library(flag: Option<&Path>) -> Result<(PathBuf, Vec<u8>), CliError> {
    let mut tried = Vec::new();
    let candidates: Vec<PathBuf> = match (flag, std::env::var_os(LIBRARY_ENV)) {
        (Some(p), _) => vec![p.to_path_buf()],
        (None, Some(p)) => vec![PathBuf::from(p)],
        (None, None) => std::env::current_exe()
            .ok()
            .and_then(|e| e.parent().map(Path::to_path_buf))
            .map(|d| {
                vec![
                    d.join(LIBRARY_FILE),
                    d.join("..").join("lib").join(LIBRARY_FILE),
                ]
            })
            .unwrap_or_default(),
    };
    for c in candidates {
        match std::fs::read(&c) {
            Ok(bytes) => {
                // ELF, 64-bit, little-endian, x86-64 (e_machine 62).
                let elf = bytes.len() > 20
                    && bytes[..4] == [0x7f, b'E', b'L', b'F']
                    && bytes[4] == 2
                    && bytes[5] == 1
                    && u16::from_le_bytes([bytes[18], bytes[19]]) == 62;
                if !elf {
                    return Err(CliError::input(format!(
                        "`{}` is not an x86-64 Linux shared library; rebuild it with `cargo build --release -p railcurve-fmu`",
                        c.display()
                    )));
                }
                return Ok((c, bytes));
            }
            Err(e) => tried.push(format!("{} ({e})", c.display())),
        }
    }
    Err(CliError::input(format!(
        "the FMU shared library {LIBRARY_FILE} was not found (tried: {}); build it with `cargo build --release -p railcurve-fmu` (needs the Rust toolchain: rustup.rs) and run the railcurve beside it, or give its path with --library or {LIBRARY_ENV}",
        if tried.is_empty() { "nothing".to_string() } else { tried.join(", ") }
    )))
}

fn fmu(a: &FmuArgs, out: &mut Out) -> Result<i32, CliError> {
    if a.fmi.trim() != "3.0" && a.fmi.trim() != "3" {
        return Err(CliError::input(format!(
            "--fmi {}: only FMI 3.0 is exported",
            a.fmi
        )));
    }
    let kind: FmuKind = a
        .kind
        .parse()
        .map_err(|e: String| CliError::input(format!("--kind: {e}")))?;
    let setup = a.contact.apply(a.model.spec()?)?;
    if let Some(parent) = a.out.parent() {
        super::check_out_dir(parent)?;
    }
    let spec = ExportSpec {
        setup,
        kind,
        start_speed_mps: a.start_speed_mps,
        tolerance: a.tolerance,
    };
    let package = export(&spec).map_err(|e| match e {
        FmuError::Setup(s) => CliError::from(s),
        other => CliError::input(other.to_string()),
    })?;
    // The input is checked first (it names the field); then the shared library, which is a
    // matter of the installation, not of the input.
    let (lib_path, library) = find_library(a.library.as_deref())?;
    if let Err(e) = railcurve_report::fmu::write_fmu(&a.out, &package, &library) {
        eprintln!("error: {e}");
        return Ok(3);
    }
    let l = &package.layout;
    let count =
        |c: railcurve::fmu::layout::Causality| l.vars.iter().filter(|v| v.causality == c).count();
    use railcurve::fmu::layout::Causality as C;
    outln!(
        out,
        "wrote {} (FMI 3.0 {}, model identifier {}): {} parameters, {} inputs, {} outputs, {} continuous states; library {}",
        a.out.display(),
        match kind {
            FmuKind::Both => "co-simulation and model exchange",
            FmuKind::CoSimulation => "co-simulation",
            FmuKind::ModelExchange => "model exchange",
        },
        package.model_identifier,
        count(C::Parameter),
        count(C::Input),
        count(C::Output),
        2 * l.n_dof,
        lib_path.display()
    );
    Ok(0)
}

fn equations(a: &EquationsArgs, out: &mut Out) -> Result<i32, CliError> {
    let format: railcurve::equations::Format = a
        .format
        .parse()
        .map_err(|e: String| CliError::input(format!("--format: {e}")))?;
    let rails = match a.rails.as_deref().map(|r| r.trim().to_ascii_lowercase()) {
        None => railcurve::models::Rails::Rigid,
        Some(r) if r == "rigid" => railcurve::models::Rails::Rigid,
        Some(r) if r == "flexible" => railcurve::models::Rails::Flexible,
        Some(other) => {
            return Err(CliError::input(format!(
                "--rails {other}: use `rigid` or `flexible`"
            )))
        }
    };
    let doc = railcurve::equations::document(&a.model.source()?, rails, format)?;
    match &a.out {
        Some(path) => {
            if let Err(e) = railcurve_report::write_atomic(path, doc.as_bytes()) {
                eprintln!("error: {e}");
                return Ok(3);
            }
            outln!(out, "wrote {}", path.display());
        }
        None => out.push(&doc),
    }
    Ok(0)
}
