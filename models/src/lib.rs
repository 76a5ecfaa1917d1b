//! # railcurve-models
//!
//! The library of reference models written in railcurve's DSL, each compiled by the
//! `railcurve-model-dsl` proc-macro into specialised Rust, with the parameter decks of the
//! vehicles they describe. The `.rcm` sources live in `models/rcm/` so that the same files can be
//! loaded at run time by the interpreter (`railcurve --model-file`) and checked against the
//! generated code; the decks live in `models/decks/`.
//!
//! Built-in model names (used by every command) map to modules as `self-steered` →
//! [`self_steered`]; see [`BUILTINS`].

use railcurve_codegen::{CompileError, Program, RailsComponent, Sources};
use railcurve_runtime::Model;
use std::path::Path;

railcurve_model_dsl::include_model!("rcm/oscillator.rcm");
railcurve_model_dsl::include_model!("rcm/two_mass.rcm");
railcurve_model_dsl::include_model!("rcm/restrained_wheelset.rcm");
railcurve_model_dsl::include_model!("rcm/wheelset.rcm");
railcurve_model_dsl::include_model!("rcm/conventional.rcm");
railcurve_model_dsl::include_model!("rcm/self_steered.rcm");
railcurve_model_dsl::include_model!("rcm/forced_steered_i.rcm");
railcurve_model_dsl::include_model!("rcm/forced_steered_ii.rcm");
railcurve_model_dsl::include_model!("rcm/generic.rcm");
railcurve_model_dsl::include_model!("examples/three_axle.rcm");
railcurve_model_dsl::include_model!("rcm/vehicle_conventional.rcm");
railcurve_model_dsl::include_model!("rcm/vehicle_self_steered.rcm");
railcurve_model_dsl::include_model!("rcm/vehicle_forced_steered.rcm");

// The flexible-rail variants: the component `flexible_rails` under every wheelset.
railcurve_model_dsl::include_model!("rcm/wheelset.rcm", rails = "rcm/flexible_rails.rcm");
railcurve_model_dsl::include_model!(
    "rcm/restrained_wheelset.rcm",
    rails = "rcm/flexible_rails.rcm"
);
railcurve_model_dsl::include_model!("rcm/conventional.rcm", rails = "rcm/flexible_rails.rcm");
railcurve_model_dsl::include_model!("rcm/self_steered.rcm", rails = "rcm/flexible_rails.rcm");
railcurve_model_dsl::include_model!("rcm/forced_steered_i.rcm", rails = "rcm/flexible_rails.rcm");
railcurve_model_dsl::include_model!(
    "rcm/forced_steered_ii.rcm",
    rails = "rcm/flexible_rails.rcm"
);
railcurve_model_dsl::include_model!("rcm/generic.rcm", rails = "rcm/flexible_rails.rcm");
railcurve_model_dsl::include_model!(
    "rcm/vehicle_conventional.rcm",
    rails = "rcm/flexible_rails.rcm"
);
railcurve_model_dsl::include_model!(
    "rcm/vehicle_self_steered.rcm",
    rails = "rcm/flexible_rails.rcm"
);
railcurve_model_dsl::include_model!(
    "rcm/vehicle_forced_steered.rcm",
    rails = "rcm/flexible_rails.rcm"
);

/// The rails a model runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Rails {
    /// Rigid rails: the rail heads follow the track geometry (and its irregularities).
    #[default]
    Rigid,
    /// Laterally flexible rails under every wheelset: the component `flexible_rails` of
    /// [`FLEXIBLE_RAILS_FILE`] (rail mass `m_r`, stiffness `k_r`, damping `c_r` per rail).
    Flexible,
}

/// The component files of the built-in library, by path under `models/`: what the built-in
/// models include, and what a model file's `use "trucks.rcm";` finds when no such file lies
/// beside it (see [`Library`]).
pub const LIBRARY: &[(&str, &str)] = &[
    ("rcm/trucks.rcm", include_str!("../rcm/trucks.rcm")),
    (
        FLEXIBLE_RAILS_FILE,
        include_str!("../rcm/flexible_rails.rcm"),
    ),
];

/// The file of the flexible-rails component, a key of [`LIBRARY`].
pub const FLEXIBLE_RAILS_FILE: &str = "rcm/flexible_rails.rcm";

/// The rails component of [`Rails::Flexible`].
pub const FLEXIBLE_RAILS: RailsComponent<'static> = RailsComponent {
    file: FLEXIBLE_RAILS_FILE,
    component: "flexible_rails",
};

/// Where included files are read from: the built-in [`LIBRARY`], and, if `file_system`, the
/// file system first (a model file's own neighbours win over the library; the library is
/// matched by file name, so `use "trucks.rcm";` works from any directory).
#[derive(Debug, Clone, Copy)]
pub struct Library {
    /// Read the file system before the library.
    pub file_system: bool,
}

impl Sources for Library {
    fn read(&self, path: &Path) -> Result<String, String> {
        let fs_err = if self.file_system {
            match std::fs::read_to_string(path) {
                Ok(s) => return Ok(s),
                Err(e) => Some(e.to_string()),
            }
        } else {
            None
        };
        let shown = path.to_string_lossy().replace('\\', "/");
        let by_path = LIBRARY.iter().find(|(k, _)| *k == shown);
        let by_name = || {
            let name = path.file_name()?.to_str()?;
            LIBRARY
                .iter()
                .find(|(k, _)| Path::new(k).file_name().and_then(|n| n.to_str()) == Some(name))
        };
        match by_path.or_else(by_name) {
            Some((_, text)) => Ok((*text).to_string()),
            None => {
                let known: Vec<&str> = LIBRARY.iter().map(|(k, _)| *k).collect();
                Err(format!(
                    "{}no such file in the built-in library ({})",
                    fs_err.map(|e| format!("{e}; ")).unwrap_or_default(),
                    known.join(", ")
                ))
            }
        }
    }
}

/// Compile model source text at run time (for the interpreter): includes from the file system
/// beside `file`, then from the built-in [`LIBRARY`]; with [`Rails::Flexible`], the
/// flexible-rails component under every wheelset.
pub fn compile(src: &str, file: &str, rails: Rails) -> Result<Program, CompileError> {
    let opts = railcurve_codegen::Options {
        sources: &Library { file_system: true },
        rails: (rails == Rails::Flexible).then_some(FLEXIBLE_RAILS),
    };
    railcurve_codegen::compile_str_with(src, file, &opts)
}

/// A built-in model: its command-line name, DSL source, and a constructor of its generated code
/// at the DSL defaults.
pub struct BuiltIn {
    /// Name used on the command line (`self-steered`).
    pub name: &'static str,
    /// One-line description.
    pub summary: &'static str,
    /// DSL source of the model file (its includes are in [`LIBRARY`]; a flexible-rails
    /// variant's source is its base model's, see [`BuiltIn::rails`]).
    pub source: &'static str,
    /// The model file, relative to `models/` (`rcm/conventional.rcm`).
    pub file: &'static str,
    /// The rails: [`Rails::Flexible`] for the generated variants `NAME-flexible-rails`.
    pub rails: Rails,
    /// Build the generated model with the DSL defaults.
    pub build: fn() -> Box<dyn Model>,
    /// Name of the deck it runs on by default.
    pub default_deck: &'static str,
}

impl BuiltIn {
    /// Compile the model's source as the macro did (includes from [`LIBRARY`], the variant's
    /// rails), for the interpreter or to inspect the program. Built-in sources compile; an error
    /// here is a bug of this crate, reported rather than panicking.
    pub fn program(&self) -> Result<Program, CompileError> {
        let opts = railcurve_codegen::Options {
            sources: &Library { file_system: false },
            rails: (self.rails == Rails::Flexible).then_some(FLEXIBLE_RAILS),
        };
        railcurve_codegen::compile_str_with(self.source, self.file, &opts)
    }
}

macro_rules! builtin {
    ($name:literal, $module:ident, $file:literal, $deck:literal, $summary:literal) => {
        builtin!($name, $module, $file, Rigid, $deck, $summary)
    };
    ($name:literal, $module:ident, $file:literal, $rails:ident, $deck:literal, $summary:literal) => {
        BuiltIn {
            name: $name,
            summary: $summary,
            source: include_str!(concat!("../", $file)),
            file: $file,
            rails: Rails::$rails,
            build: || Box::new($module::Model::default()),
            default_deck: $deck,
        }
    };
}

/// All built-in models.
pub const BUILTINS: &[BuiltIn] = &[
    builtin!(
        "wheelset",
        wheelset,
        "rcm/wheelset.rcm",
        "transit-baseline",
        "single wheelset, free or restrained laterally and in yaw"
    ),
    builtin!(
        "conventional",
        conventional,
        "rcm/conventional.rcm",
        "transit-baseline",
        "conventional truck with half carbody"
    ),
    builtin!(
        "self-steered",
        self_steered,
        "rcm/self_steered.rcm",
        "transit-self-steered",
        "self-steered radial truck (interaxle shear and bending) with half carbody"
    ),
    builtin!(
        "forced-steered-i",
        forced_steered_i,
        "rcm/forced_steered_i.rcm",
        "transit-forced-steered-i",
        "forced-steered radial truck FSR I (steering linkage per wheelset) with half carbody"
    ),
    builtin!(
        "forced-steered-ii",
        forced_steered_ii,
        "rcm/forced_steered_ii.rcm",
        "transit-forced-steered-ii",
        "forced-steered radial truck FSR II (steered interaxle bending) with half carbody"
    ),
    builtin!(
        "generic",
        generic,
        "rcm/generic.rcm",
        "transit-baseline",
        "generic truck (primary, interaxle and forced-steering elements) with half carbody"
    ),
    builtin!(
        "vehicle-conventional",
        vehicle_conventional,
        "rcm/vehicle_conventional.rcm",
        "transit-baseline",
        "full vehicle: carbody, two bolsters, two conventional trucks, four wheelsets"
    ),
    builtin!(
        "vehicle-self-steered",
        vehicle_self_steered,
        "rcm/vehicle_self_steered.rcm",
        "transit-self-steered",
        "full vehicle with self-steered radial trucks"
    ),
    builtin!(
        "vehicle-forced-steered",
        vehicle_forced_steered,
        "rcm/vehicle_forced_steered.rcm",
        "transit-forced-steered-i",
        "full vehicle with forced-steered (FSR I) radial trucks"
    ),
    builtin!(
        "restrained-wheelset",
        restrained_wheelset,
        "rcm/restrained_wheelset.rcm",
        "transit-baseline",
        "wheelset restrained laterally and in yaw (textbook stability case)"
    ),
    builtin!(
        "three-axle",
        three_axle,
        "examples/three_axle.rcm",
        "none",
        "example topology: three-axle truck with half carbody (models/examples)"
    ),
    builtin!(
        "oscillator",
        oscillator,
        "rcm/oscillator.rcm",
        "none",
        "mass–spring–damper (compiler check)"
    ),
    builtin!(
        "two-mass",
        two_mass,
        "rcm/two_mass.rcm",
        "none",
        "two-DOF chain (compiler check)"
    ),
    builtin!(
        "wheelset-flexible-rails",
        wheelset_flexible_rails,
        "rcm/wheelset.rcm",
        Flexible,
        "transit-baseline",
        "single wheelset on laterally flexible rails (rail mass, stiffness, damping)"
    ),
    builtin!(
        "restrained-wheelset-flexible-rails",
        restrained_wheelset_flexible_rails,
        "rcm/restrained_wheelset.rcm",
        Flexible,
        "transit-baseline",
        "restrained wheelset on laterally flexible rails"
    ),
    builtin!(
        "conventional-flexible-rails",
        conventional_flexible_rails,
        "rcm/conventional.rcm",
        Flexible,
        "transit-baseline",
        "conventional truck with half carbody on laterally flexible rails"
    ),
    builtin!(
        "self-steered-flexible-rails",
        self_steered_flexible_rails,
        "rcm/self_steered.rcm",
        Flexible,
        "transit-self-steered",
        "self-steered radial truck with half carbody on laterally flexible rails"
    ),
    builtin!(
        "forced-steered-i-flexible-rails",
        forced_steered_i_flexible_rails,
        "rcm/forced_steered_i.rcm",
        Flexible,
        "transit-forced-steered-i",
        "forced-steered radial truck FSR I with half carbody on laterally flexible rails"
    ),
    builtin!(
        "forced-steered-ii-flexible-rails",
        forced_steered_ii_flexible_rails,
        "rcm/forced_steered_ii.rcm",
        Flexible,
        "transit-forced-steered-ii",
        "forced-steered radial truck FSR II with half carbody on laterally flexible rails"
    ),
    builtin!(
        "generic-flexible-rails",
        generic_flexible_rails,
        "rcm/generic.rcm",
        Flexible,
        "transit-baseline",
        "generic truck with half carbody on laterally flexible rails"
    ),
    builtin!(
        "vehicle-conventional-flexible-rails",
        vehicle_conventional_flexible_rails,
        "rcm/vehicle_conventional.rcm",
        Flexible,
        "transit-baseline",
        "full vehicle with conventional trucks on laterally flexible rails"
    ),
    builtin!(
        "vehicle-self-steered-flexible-rails",
        vehicle_self_steered_flexible_rails,
        "rcm/vehicle_self_steered.rcm",
        Flexible,
        "transit-self-steered",
        "full vehicle with self-steered radial trucks on laterally flexible rails"
    ),
    builtin!(
        "vehicle-forced-steered-flexible-rails",
        vehicle_forced_steered_flexible_rails,
        "rcm/vehicle_forced_steered.rcm",
        Flexible,
        "transit-forced-steered-i",
        "full vehicle with forced-steered (FSR I) radial trucks on laterally flexible rails"
    ),
];

/// The suffix of the flexible-rail variants' names.
const FLEXIBLE_SUFFIX: &str = "-flexible-rails";

/// The built-in model `name` on `rails`: `variant("conventional", Rails::Flexible)` is
/// `conventional-flexible-rails`, `variant("conventional-flexible-rails", Rails::Rigid)` is
/// `conventional`. `None` if there is no such model or no such variant (models without a
/// wheelset have no flexible-rail variant).
pub fn variant(name: &str, rails: Rails) -> Option<&'static BuiltIn> {
    let b = find(name)?;
    let base = b.name.strip_suffix(FLEXIBLE_SUFFIX).unwrap_or(b.name);
    match rails {
        Rails::Rigid => BUILTINS
            .iter()
            .find(|v| v.name == base && v.rails == Rails::Rigid),
        Rails::Flexible => {
            let want = format!("{base}{FLEXIBLE_SUFFIX}");
            BUILTINS
                .iter()
                .find(|v| v.name == want && v.rails == Rails::Flexible)
        }
    }
}

/// Look a built-in model up by its command-line name (underscores are accepted for hyphens).
pub fn find(name: &str) -> Option<&'static BuiltIn> {
    let n = name.replace('_', "-");
    BUILTINS.iter().find(|b| b.name == n)
}

/// DSL source of a built-in model.
pub fn source(name: &str) -> Option<&'static str> {
    find(name).map(|b| b.source)
}

/// Built-in parameter decks (TOML), by name. A deck may refine another (`base = "..."`): the
/// design decks of the radial trucks refine `transit-baseline`.
pub const DECKS: &[(&str, &str)] = &[
    (
        "transit-baseline",
        include_str!("../decks/transit-baseline.toml"),
    ),
    (
        "transit-self-steered",
        include_str!("../decks/transit-self-steered.toml"),
    ),
    (
        "transit-forced-steered-i",
        include_str!("../decks/transit-forced-steered-i.toml"),
    ),
    (
        "transit-forced-steered-ii",
        include_str!("../decks/transit-forced-steered-ii.toml"),
    ),
    (
        "manchester-vehicle-1",
        include_str!("../decks/manchester-vehicle-1.toml"),
    ),
];

/// Text of a built-in deck.
pub fn deck(name: &str) -> Option<&'static str> {
    DECKS.iter().find(|(n, _)| *n == name).map(|(_, s)| *s)
}
