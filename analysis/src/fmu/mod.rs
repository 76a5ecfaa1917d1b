//! FMU export: a railcurve model as a Functional Mock-up Unit (FMI 3.0, model exchange and
//! co-simulation), for other simulation tools.
//!
//! [`export`] takes a [`SetupSpec`] (model, decks, overrides, contact settings) and returns an
//! [`FmuPackage`]: the `modelDescription.xml` text and the `resources/` files; the report
//! crate zips them with the shared library (the `railcurve-fmu` crate, built once for every
//! model) into the archive. The library finds its model at instantiation in
//! `resources/setup.json` ([`FmuSetup`]: a self-contained set-up — a built-in model by name or
//! the DSL text of a model file, decks as TOML text — with the integrator tolerance) and builds
//! it through [`crate::setup`] as every analysis does, then serves [`Instance`]: a built-in
//! model runs its generated code, a model file the interpreter. (A cdylib generated and
//! compiled per model with `include_model!` would give a file model its generated code too;
//! not done, see `docs/export.md`.)
//!
//! # Variables (SI units; `Float64` throughout, flat names)
//!
//! * parameters (tunable): every model parameter, `contact.mu`, `contact.flange_mu`;
//! * inputs (continuous): `speed`, and per body `track.curvature[B]`, `track.curvature_rate[B]`,
//!   `track.cant[B]`, `track.cant_rate[B]` (each body sees the track at its own position),
//!   `acceleration` and the irregularity inputs `irr_*` where the model has them;
//! * outputs: the states `q_i` (DOF names) and `der(q_i)`, the accelerations
//!   `der(der(q_i))`, per wheel `ws[..].left|right.*` (forces, creepages, work, L/V, contact
//!   angle) and `flanging_wheel.*`.
//!
//! The outputs' dependencies in `<ModelStructure>` are the compiler's structural ones
//! ([`structure`]).

pub mod instance;
pub mod layout;
pub mod route;
pub mod structure;
mod xml;

pub use instance::Instance;
pub use layout::{Layout, VarKind, Variable};
pub use route::{route_inputs, InputTable};

use crate::setup::{Assembly, DeckSource, ModelSource, SetupError, SetupSpec, TableCache};
use serde::{Deserialize, Serialize};

/// The resource file holding the [`FmuSetup`].
pub const SETUP_FILE: &str = "setup.json";

/// Version of the [`FmuSetup`] format.
pub const SETUP_FORMAT: u32 = 1;

/// Which FMI interfaces the FMU offers.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FmuKind {
    /// Co-simulation only (the FMU integrates with Rodas3).
    CoSimulation,
    /// Model exchange only (the importer integrates the derivatives).
    ModelExchange,
    /// Both.
    #[default]
    Both,
}

impl std::str::FromStr for FmuKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "cs" => Ok(FmuKind::CoSimulation),
            "me" => Ok(FmuKind::ModelExchange),
            "both" => Ok(FmuKind::Both),
            other => Err(format!("unknown FMU kind `{other}`: use cs, me or both")),
        }
    }
}

/// What the shared library reads at instantiation (`resources/setup.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FmuSetup {
    /// [`SETUP_FORMAT`].
    pub format: u32,
    /// The set-up, self-contained: files replaced by their text.
    pub spec: SetupSpec,
    /// Start value of the `speed` input, m/s.
    pub start_speed_mps: f64,
    /// Default relative tolerance of the co-simulation integrator (the importer's tolerance
    /// replaces it).
    pub tolerance: f64,
}

impl FmuSetup {
    /// The start values of the layout of `assembly`.
    pub(crate) fn starts(&self, assembly: &Assembly) -> layout::Starts {
        let o = assembly.contact.options();
        layout::Starts {
            params: assembly.model.param_values(),
            mu: o.friction,
            flange_mu: o.flange_friction.unwrap_or(o.friction),
            speed_mps: self.start_speed_mps,
            param_docs: assembly
                .params
                .iter()
                .map(|p| {
                    let doc = if p.meaning.is_empty() {
                        "model parameter".to_string()
                    } else {
                        p.meaning.clone()
                    };
                    format!("{doc} (value from {})", p.origin)
                })
                .collect(),
        }
    }
}

/// What to export.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportSpec {
    /// The set-up.
    pub setup: SetupSpec,
    /// Interfaces.
    pub kind: FmuKind,
    /// Start value of the `speed` input, m/s.
    pub start_speed_mps: f64,
    /// Default relative tolerance of co-simulation.
    pub tolerance: f64,
}

impl ExportSpec {
    /// Export `setup` as both interfaces at railcurve's default tolerance, speed 20 m/s.
    pub fn new(setup: SetupSpec) -> Self {
        Self {
            setup,
            kind: FmuKind::Both,
            start_speed_mps: DEFAULT_START_SPEED_MPS,
            tolerance: crate::simulate::DEFAULT_RTOL,
        }
    }
}

/// Default start value of the `speed` input, m/s.
pub const DEFAULT_START_SPEED_MPS: f64 = 20.0;

/// Why an FMU could not be exported or run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FmuError {
    /// The model, a deck or a contact setting is wrong.
    #[error(transparent)]
    Setup(#[from] SetupError),
    /// A file the set-up names cannot be read, or the FMU's resources are missing or bad.
    #[error("cannot read `{path}`: {message}")]
    Resources {
        /// Path.
        path: String,
        /// Why.
        message: String,
    },
    /// A setting is out of range.
    #[error("{name} = {value}: {reason}")]
    Setting {
        /// What.
        name: String,
        /// Value.
        value: f64,
        /// Valid range.
        reason: &'static str,
    },
    /// No variable has this value reference.
    #[error("no variable has value reference {vr}")]
    UnknownVariable {
        /// Value reference.
        vr: u32,
    },
    /// The variable is calculated, it cannot be set.
    #[error("`{name}` cannot be set")]
    NotSettable {
        /// Variable.
        name: String,
    },
    /// A parameter value was refused.
    #[error("parameter `{name}`: {message}")]
    Parameter {
        /// Parameter.
        name: String,
        /// Why.
        message: String,
    },
    /// A value is NaN or infinite.
    #[error("`{name}` is not finite")]
    NotFinite {
        /// Variable.
        name: String,
    },
    /// A vector had the wrong length.
    #[error("{what}: length {found}, expected {expected}")]
    Dimension {
        /// What.
        what: &'static str,
        /// Expected.
        expected: usize,
        /// Found.
        found: usize,
    },
    /// The model could not be evaluated.
    #[error("the model could not be evaluated: {0}")]
    Eval(String),
    /// The mass matrix is singular.
    #[error("the mass matrix is singular")]
    SingularMass,
    /// A co-simulation step failed.
    #[error("the step from t = {t} s failed: {message}")]
    Step {
        /// Start of the step, s.
        t: f64,
        /// The integrator's status.
        message: String,
    },
}

impl From<railcurve_runtime::EvalError> for FmuError {
    fn from(e: railcurve_runtime::EvalError) -> Self {
        FmuError::Eval(e.to_string())
    }
}

/// The parts of an FMU archive besides the shared library.
#[derive(Debug, Clone, PartialEq)]
pub struct FmuPackage {
    /// `modelIdentifier`: the shared library's file stem under `binaries/x86_64-linux/`.
    pub model_identifier: String,
    /// `modelDescription.xml`.
    pub model_description: String,
    /// Files under `resources/` (relative name, contents).
    pub resources: Vec<(String, Vec<u8>)>,
    /// The variable table.
    pub layout: Layout,
}

fn self_contained(spec: &SetupSpec) -> Result<SetupSpec, FmuError> {
    let read = |p: &std::path::Path| {
        std::fs::read_to_string(p).map_err(|e| FmuError::Resources {
            path: p.display().to_string(),
            message: e.to_string(),
        })
    };
    let deck = |d: &DeckSource| -> Result<DeckSource, FmuError> {
        Ok(match d {
            DeckSource::File(p) => DeckSource::Text {
                name: p.display().to_string(),
                text: read(p)?,
            },
            other => other.clone(),
        })
    };
    let mut out = spec.clone();
    if let ModelSource::File(p) = &spec.model {
        out.model = ModelSource::Text {
            name: p.display().to_string(),
            text: read(p)?,
        };
    }
    out.deck = spec.deck.as_ref().map(deck).transpose()?;
    out.extra_decks = spec
        .extra_decks
        .iter()
        .map(deck)
        .collect::<Result<_, _>>()?;
    Ok(out)
}

/// The FMI instantiation token of a set-up: its fingerprint in GUID form, so the shared
/// library can check that `resources/setup.json` belongs to the model description.
pub fn instantiation_token(setup: &FmuSetup) -> String {
    xml::token(&setup.spec.fingerprint())
}

/// A C identifier from a model name (`vehicle-conventional` → `railcurve_vehicle_conventional`).
fn identifier(name: &str) -> String {
    let body: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    format!("railcurve_{body}")
}

/// Export `spec` (module docs). The set-up is built here exactly as the FMU will build it from
/// its resources, so a model, deck or contact error is reported now, not at instantiation.
pub fn export(spec: &ExportSpec) -> Result<FmuPackage, FmuError> {
    if !(spec.start_speed_mps.is_finite()
        && spec.start_speed_mps > 0.0
        && spec.start_speed_mps <= crate::simulate::MAX_SPEED_MPS)
    {
        return Err(FmuError::Setting {
            name: "start speed (m/s) `start_speed_mps` (`--start-speed-mps`)".into(),
            value: spec.start_speed_mps,
            reason: "must be positive, finite and at most 200 m/s",
        });
    }
    if !(spec.tolerance.is_finite() && spec.tolerance > 0.0 && spec.tolerance < 1.0) {
        return Err(FmuError::Setting {
            name: "tolerance (`--tolerance`)".into(),
            value: spec.tolerance,
            reason: "must lie in (0, 1)",
        });
    }
    let setup = FmuSetup {
        format: SETUP_FORMAT,
        spec: self_contained(&spec.setup)?,
        start_speed_mps: spec.start_speed_mps,
        tolerance: spec.tolerance,
    };
    let cache = TableCache::new();
    let assembly = setup.spec.build(&cache)?;
    // The instance the shared library will make, checked now (its start values evaluate).
    let mut inst = Instance::new(&setup)?;
    let calculated: Vec<u32> = inst
        .layout
        .vars
        .iter()
        .filter(|v| v.initial == Some(layout::Initial::Calculated))
        .map(|v| v.vr)
        .collect();
    for vr in calculated {
        inst.get(vr)?;
    }
    let program = setup.spec.model.load_on(setup.spec.rails)?.program()?;
    let structure = structure::structure(&program);
    let layout = inst.layout.clone();
    let model_identifier = identifier(&assembly.model.info().name);
    let model_description = xml::model_description(&xml::Description {
        assembly: &assembly,
        layout: &layout,
        structure: &structure,
        kind: spec.kind,
        model_identifier: &model_identifier,
        tolerance: spec.tolerance,
        fingerprint: &setup.spec.fingerprint(),
        flexible_rails: setup.spec.rails == railcurve_models::Rails::Flexible
            || assembly.model.info().name.ends_with("-flexible-rails"),
    });
    let json = serde_json::to_string_pretty(&setup).map_err(|e| FmuError::Resources {
        path: SETUP_FILE.into(),
        message: e.to_string(),
    })?;
    let mut resources = vec![
        (SETUP_FILE.to_string(), json.into_bytes()),
        (
            "model.rcm".to_string(),
            assembly.source.clone().into_bytes(),
        ),
    ];
    let mut params = String::from("name,value_si,unit,origin,meaning\n");
    for p in &assembly.params {
        let q = |s: &str| format!("\"{}\"", s.replace('"', "\"\""));
        params.push_str(&format!(
            "{},{:e},{},{},{}\n",
            p.name,
            p.value,
            q(&p.unit),
            q(&p.origin.to_string()),
            q(&p.meaning)
        ));
    }
    resources.push(("parameters.csv".into(), params.into_bytes()));
    let mut prov = format!(
        "railcurve {} FMU of model `{}` ({})\nset-up fingerprint {}\ndecks: {}\ncontact: {}\n",
        env!("CARGO_PKG_VERSION"),
        assembly.name(),
        assembly.label,
        setup.spec.fingerprint(),
        assembly.decks.name(),
        assembly.contact.describe()
    );
    for (deck, line) in assembly.decks.provenance() {
        prov.push_str(&format!("provenance of deck `{deck}`: {line}\n"));
    }
    for note in &assembly.notes {
        prov.push_str(&format!("note: {note}\n"));
    }
    resources.push(("provenance.txt".into(), prov.into_bytes()));
    for d in setup.spec.deck.iter().chain(&setup.spec.extra_decks) {
        match d {
            DeckSource::Builtin(name) => {
                if let Some(text) = railcurve_models::deck(name) {
                    resources.push((format!("decks/{name}.toml"), text.as_bytes().to_vec()));
                }
            }
            DeckSource::Text { name, text } => {
                let stem = std::path::Path::new(name)
                    .file_name()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_else(|| "deck.toml".into());
                resources.push((format!("decks/{stem}"), text.as_bytes().to_vec()));
            }
            DeckSource::File(_) => {}
        }
    }
    if setup.spec.deck.is_none() {
        let name = &assembly.decks.name();
        if let Some(text) = railcurve_models::deck(name) {
            resources.push((format!("decks/{name}.toml"), text.as_bytes().to_vec()));
        }
    }
    Ok(FmuPackage {
        model_identifier,
        model_description,
        resources,
        layout,
    })
}

#[cfg(test)]
mod tests;
