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

use railcurve_runtime::Model;

railcurve_model_dsl::include_model!("rcm/oscillator.rcm");
railcurve_model_dsl::include_model!("rcm/two_mass.rcm");
railcurve_model_dsl::include_model!("rcm/restrained_wheelset.rcm");
railcurve_model_dsl::include_model!("rcm/wheelset.rcm");
railcurve_model_dsl::include_model!("rcm/wheelset_flexible_rails.rcm");
railcurve_model_dsl::include_model!("rcm/conventional.rcm");
railcurve_model_dsl::include_model!("rcm/self_steered.rcm");
railcurve_model_dsl::include_model!("rcm/forced_steered_i.rcm");
railcurve_model_dsl::include_model!("rcm/forced_steered_ii.rcm");
railcurve_model_dsl::include_model!("rcm/generic.rcm");
railcurve_model_dsl::include_model!("examples/three_axle.rcm");
railcurve_model_dsl::include_model!("rcm/vehicle_conventional.rcm");
railcurve_model_dsl::include_model!("rcm/vehicle_self_steered.rcm");
railcurve_model_dsl::include_model!("rcm/vehicle_forced_steered.rcm");

/// A built-in model: its command-line name, DSL source, and a constructor of its generated code
/// at the DSL defaults.
pub struct BuiltIn {
    /// Name used on the command line (`self-steered`).
    pub name: &'static str,
    /// One-line description.
    pub summary: &'static str,
    /// DSL source.
    pub source: &'static str,
    /// Build the generated model with the DSL defaults.
    pub build: fn() -> Box<dyn Model>,
    /// Name of the deck it runs on by default.
    pub default_deck: &'static str,
}

macro_rules! builtin {
    ($name:literal, $module:ident, $file:literal, $deck:literal, $summary:literal) => {
        BuiltIn {
            name: $name,
            summary: $summary,
            source: include_str!(concat!("../rcm/", $file)),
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
        "wheelset.rcm",
        "transit-baseline",
        "single wheelset, free or restrained laterally and in yaw"
    ),
    builtin!(
        "wheelset-flexible-rails",
        wheelset_flexible_rails,
        "wheelset_flexible_rails.rcm",
        "transit-baseline",
        "single wheelset on laterally flexible rails (rail mass, stiffness, damping)"
    ),
    builtin!(
        "conventional",
        conventional,
        "conventional.rcm",
        "transit-baseline",
        "conventional truck with half carbody"
    ),
    builtin!(
        "self-steered",
        self_steered,
        "self_steered.rcm",
        "transit-self-steered",
        "self-steered radial truck (interaxle shear and bending) with half carbody"
    ),
    builtin!(
        "forced-steered-i",
        forced_steered_i,
        "forced_steered_i.rcm",
        "transit-forced-steered-i",
        "forced-steered radial truck FSR I (steering linkage per wheelset) with half carbody"
    ),
    builtin!(
        "forced-steered-ii",
        forced_steered_ii,
        "forced_steered_ii.rcm",
        "transit-forced-steered-ii",
        "forced-steered radial truck FSR II (steered interaxle bending) with half carbody"
    ),
    builtin!(
        "generic",
        generic,
        "generic.rcm",
        "transit-baseline",
        "generic truck (primary, interaxle and forced-steering elements) with half carbody"
    ),
    builtin!(
        "vehicle-conventional",
        vehicle_conventional,
        "vehicle_conventional.rcm",
        "transit-baseline",
        "full vehicle: carbody, two bolsters, two conventional trucks, four wheelsets"
    ),
    builtin!(
        "vehicle-self-steered",
        vehicle_self_steered,
        "vehicle_self_steered.rcm",
        "transit-self-steered",
        "full vehicle with self-steered radial trucks"
    ),
    builtin!(
        "vehicle-forced-steered",
        vehicle_forced_steered,
        "vehicle_forced_steered.rcm",
        "transit-forced-steered-i",
        "full vehicle with forced-steered (FSR I) radial trucks"
    ),
    builtin!(
        "restrained-wheelset",
        restrained_wheelset,
        "restrained_wheelset.rcm",
        "transit-baseline",
        "wheelset restrained laterally and in yaw (textbook stability case)"
    ),
    builtin!(
        "three-axle",
        three_axle,
        "../examples/three_axle.rcm",
        "none",
        "example topology: three-axle truck with half carbody (models/examples)"
    ),
    builtin!(
        "oscillator",
        oscillator,
        "oscillator.rcm",
        "none",
        "mass–spring–damper (compiler check)"
    ),
    builtin!(
        "two-mass",
        two_mass,
        "two_mass.rcm",
        "none",
        "two-DOF chain (compiler check)"
    ),
];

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
