//! Setting a model up for an analysis: the model (built-in or a DSL file), its parameter decks
//! with provenance, overrides, and the wheel/rail contact blocks — assembled in one place.
//!
//! ```text
//!   SetupSpec ──configure()──▶ Configured ──assemble(contact, cache)──▶ Assembly
//!   (what is asked for)        (model with parameter values,            (+ contact blocks
//!                               contact settings layered)                installed)
//! ```
//!
//! [`SetupSpec::build`] does both steps with the deck's contact configuration. A
//! [`SetupSpec`] is plain data (model source, decks, `key = value` overrides), so it can be
//! stored, compared and fingerprinted ([`SetupSpec::fingerprint`]).
//!
//! # Layering
//!
//! Parameter values come from the model's DSL defaults, then each deck of the stack in order
//! (a deck's `base` before it), then the `set` overrides; contact settings from the decks'
//! `[contact]` tables in the same order, then the `contact` overrides. In both, a later layer
//! wins key by key, and every value remembers where it came from ([`Origin`]).
//!
//! ```no_run
//! use railcurve::setup::{SetupSpec, TableCache};
//! let cache = TableCache::new();
//! let truck = SetupSpec::builtin("conventional")
//!     .set("k_px", "3e5 lbf/ft")
//!     .contact("wheel", "heumann")
//!     .build(&cache)?;
//! println!("{}", truck.contact.describe());
//! # Ok::<(), railcurve::setup::SetupError>(())
//! ```

pub mod cache;
pub mod contact;
pub mod deck;

pub use cache::{
    default_cache_dir, disk_cache_enabled_by_env, CacheStatistics, TableCache, CACHE_DIR_ENV,
    CACHE_SWITCH_ENV, DISK_FORMAT,
};
pub use contact::{
    ContactConfig, ContactError, ContactKey, ContactSettings, ContactSetup, ProfilePair,
    CONTACT_KEYS, MAIN_PAIR,
};
pub use deck::{Deck, DeckError, DeckValue, OutOfBounds};

use crate::contracts;
use crate::interp::InterpretedModel;
use railcurve_runtime::Model;
use serde::Serialize;
use std::collections::BTreeSet;
use std::fmt;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::OnceLock;

/// Where a model comes from.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ModelSource {
    /// A built-in model by name (`railcurve models`): its generated code.
    Builtin(String),
    /// A DSL file, compiled at run time and evaluated by the interpreter.
    File(PathBuf),
    /// DSL source text (`name` labels it in diagnostics).
    Text {
        /// Label, e.g. a file name.
        name: String,
        /// The DSL source.
        text: String,
    },
}

/// Where a deck comes from.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DeckSource {
    /// A built-in deck by name (`none` for the DSL defaults only).
    Builtin(String),
    /// A TOML file.
    File(PathBuf),
    /// TOML text (`name` labels it in messages).
    Text {
        /// Label.
        name: String,
        /// The TOML.
        text: String,
    },
}

/// Why a model could not be set up. Names the model, deck, key or setting and the fix.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SetupError {
    /// Flexible rails were asked for a built-in model that has no wheelsets to put them under.
    #[error("model `{name}` has no flexible-rail variant (it has no wheel/rail contact); use `rails = rigid`")]
    NoFlexibleVariant {
        /// The model.
        name: String,
    },
    /// No built-in model of that name.
    #[error("unknown model `{name}`{hint}; built-in models are: {known}; or load a file with `--model-file`")]
    UnknownModel {
        /// Name asked for.
        name: String,
        /// "did you mean" hint.
        hint: String,
        /// Built-in model names.
        known: String,
    },
    /// The model file could not be read.
    #[error("cannot read model file `{path}`: {message}")]
    ModelFile {
        /// Path.
        path: String,
        /// OS message.
        message: String,
    },
    /// The model source has errors (all diagnostics, with `file:line:column`).
    #[error("model file has errors:\n{0}")]
    Compile(String),
    /// A deck or an override could not be applied.
    #[error(transparent)]
    Deck(#[from] DeckError),
    /// The contact settings could not become blocks.
    #[error(transparent)]
    Contact(#[from] ContactError),
}

/// A model loaded from its source, at its DSL defaults, without contact blocks.
pub struct LoadedModel {
    /// The model.
    pub model: Box<dyn Model>,
    /// How the user named it (built-in name or file path).
    pub label: String,
    /// DSL source.
    pub source: String,
    /// File name for diagnostics.
    pub file: String,
    /// The deck it runs on when none is given.
    pub default_deck: String,
    /// The built-in it is, if any (its source compiles with the built-in component library
    /// and its rails variant, see [`railcurve_models::BuiltIn::program`]).
    pub builtin: Option<&'static railcurve_models::BuiltIn>,
    /// The rails a file or text was compiled for (a built-in's are its variant's).
    pub rails: railcurve_models::Rails,
    /// The program a file or text was compiled to (the interpreter's own; `None` for a
    /// built-in, whose generated code carries no program).
    pub compiled: Option<Arc<railcurve_codegen::Program>>,
}

impl LoadedModel {
    /// The model's compiled program (to inspect or emit it): for a file or text the one it was
    /// loaded from (not compiled again); a built-in's source compiled as its macro did.
    pub fn program(&self) -> Result<Arc<railcurve_codegen::Program>, SetupError> {
        if let Some(p) = &self.compiled {
            return Ok(Arc::clone(p));
        }
        match self.builtin {
            Some(b) => b.program(),
            None => railcurve_models::compile(&self.source, &self.file, self.rails),
        }
        .map(Arc::new)
        .map_err(|e| SetupError::Compile(e.to_string()))
    }
}

impl ModelSource {
    /// Load the model: generated code for a built-in, the interpreter for a file or text.
    pub fn load(&self) -> Result<LoadedModel, SetupError> {
        self.load_on(railcurve_models::Rails::Rigid)
    }

    /// Load the model on `rails`: a built-in's flexible-rail variant, or a file or text
    /// compiled with flexible rails under every wheelset.
    pub fn load_on(&self, rails: railcurve_models::Rails) -> Result<LoadedModel, SetupError> {
        use railcurve_models::Rails;
        if let (ModelSource::Builtin(name), Rails::Flexible) = (self, rails) {
            if railcurve_models::find(name).is_some() {
                let v = railcurve_models::variant(name, Rails::Flexible)
                    .ok_or_else(|| SetupError::NoFlexibleVariant { name: name.clone() })?;
                return ModelSource::Builtin(v.name.to_string()).load_on(Rails::Rigid);
            }
        }
        match self {
            ModelSource::Builtin(name) => match railcurve_models::find(name) {
                Some(b) => Ok(LoadedModel {
                    model: (b.build)(),
                    label: b.name.to_string(),
                    source: b.source.to_string(),
                    file: format!("{}.rcm", b.name),
                    default_deck: b.default_deck.to_string(),
                    builtin: Some(b),
                    rails: b.rails,
                    compiled: None,
                }),
                None => {
                    let names: Vec<&str> =
                        railcurve_models::BUILTINS.iter().map(|b| b.name).collect();
                    Err(SetupError::UnknownModel {
                        name: name.clone(),
                        hint: railcurve_codegen::diag::suggest(name, names.iter().copied())
                            .map(|h| format!(" (did you mean `{h}`?)"))
                            .unwrap_or_default(),
                        known: names.join(", "),
                    })
                }
            },
            ModelSource::File(path) => {
                let file = path.display().to_string();
                let text = std::fs::read_to_string(path).map_err(|e| SetupError::ModelFile {
                    path: file.clone(),
                    message: e.to_string(),
                })?;
                Self::from_text(&text, &file, rails)
            }
            ModelSource::Text { name, text } => Self::from_text(text, name, rails),
        }
    }

    fn from_text(
        text: &str,
        file: &str,
        rails: railcurve_models::Rails,
    ) -> Result<LoadedModel, SetupError> {
        let program = railcurve_models::compile(text, file, rails)
            .map_err(|e| SetupError::Compile(e.to_string()))?;
        let m = InterpretedModel::from_program(program);
        let compiled = Some(m.shared_program());
        Ok(LoadedModel {
            model: Box::new(m),
            label: file.to_string(),
            source: text.to_string(),
            file: file.to_string(),
            default_deck: "none".into(),
            builtin: None,
            rails,
            compiled,
        })
    }
}

impl DeckSource {
    fn load(&self) -> Result<Deck, DeckError> {
        match self {
            DeckSource::Builtin(name) => Deck::builtin(name),
            DeckSource::File(path) => Deck::from_file(path),
            DeckSource::Text { name, text } => Deck::parse(text, name),
        }
    }
}

/// The decks of a set-up, in the order they are applied (each deck's `base` before it).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DeckStack {
    /// The layers, first applied first.
    pub layers: Vec<Deck>,
}

impl DeckStack {
    /// Load `sources` in order, each preceded by its chain of `base` decks.
    pub fn resolve(sources: &[DeckSource]) -> Result<Self, DeckError> {
        let mut layers = Vec::new();
        for s in sources {
            let deck = s.load()?;
            let mut chain = vec![deck];
            while let Some(base) = chain.last().and_then(|d| d.base.clone()) {
                if chain.iter().any(|d| d.name == base) {
                    let mut names: Vec<&str> = chain.iter().map(|d| d.name.as_str()).collect();
                    names.push(&base);
                    return Err(DeckError::BaseCycle {
                        name: chain[0].name.clone(),
                        chain: names.join(" → "),
                    });
                }
                chain.push(Deck::builtin(&base)?);
            }
            layers.extend(chain.into_iter().rev());
        }
        Ok(Self { layers })
    }

    /// The name of the stack: the last deck's, with the earlier ones it refines
    /// (`transit-forced-steered-i (on transit-baseline)`).
    pub fn name(&self) -> String {
        match self.layers.split_last() {
            None => "none".into(),
            Some((last, [])) => last.name.clone(),
            Some((last, rest)) => format!(
                "{} (on {})",
                last.name,
                rest.iter()
                    .rev()
                    .map(|d| d.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        }
    }

    /// The provenance lines of the layers that state one.
    pub fn provenance(&self) -> Vec<(String, String)> {
        self.layers
            .iter()
            .filter(|d| !d.provenance.is_empty())
            .map(|d| (d.name.clone(), d.provenance.clone()))
            .collect()
    }

    /// The layered `[contact]` settings (later decks win key by key).
    pub fn contact_settings(&self) -> ContactSettings {
        let mut s = ContactSettings::default();
        for d in &self.layers {
            let origin = format!("deck `{}`", d.name);
            for (k, v) in &d.contact {
                s.entries.insert(
                    k.clone(),
                    contact::Setting {
                        text: v.text.clone(),
                        origin: origin.clone(),
                    },
                );
            }
            for (name, keys) in &d.pairs {
                let p = s.pairs.entry(name.clone()).or_default();
                for (k, v) in keys {
                    p.insert(
                        k.clone(),
                        contact::Setting {
                            text: v.text.clone(),
                            origin: origin.clone(),
                        },
                    );
                }
            }
        }
        s
    }
}

/// Where a parameter value came from.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Origin {
    /// The default written in the model source.
    ModelDefault,
    /// A deck, with the source it cites for the value.
    Deck {
        /// Deck name.
        deck: String,
        /// The value's own source, if the deck gives one.
        source: Option<String>,
    },
    /// An override (`--set`).
    Set,
}

impl fmt::Display for Origin {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Origin::ModelDefault => write!(f, "model default"),
            Origin::Deck { deck, source: None } => write!(f, "deck `{deck}`"),
            Origin::Deck {
                deck,
                source: Some(s),
            } => write!(f, "deck `{deck}`: {s}"),
            Origin::Set => write!(f, "--set"),
        }
    }
}

/// One parameter of a configured model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParamEntry {
    /// Name.
    pub name: String,
    /// Value, SI.
    pub value: f64,
    /// Its SI unit.
    pub unit: String,
    /// What it is (the DSL's doc string).
    pub meaning: String,
    /// Where the value came from.
    pub origin: Origin,
    /// The physical bounds the model declares (SI values, ends as written).
    #[serde(skip_serializing_if = "railcurve_runtime::ParamBounds::is_unbounded")]
    pub bounds: railcurve_runtime::ParamBounds,
}

/// Names of the parameters of all built-in models (computed once).
fn builtin_params() -> &'static BTreeSet<String> {
    static NAMES: OnceLock<BTreeSet<String>> = OnceLock::new();
    NAMES.get_or_init(deck::builtin_param_names)
}

/// Apply `stack` and then `set` to `model` (module docs); check that every parameter has a
/// finite value inside its declared bounds ([`check_bounds`]) and the model's plausibility
/// checks hold. Returns the parameters with their
/// origins and the deck keys this model does not use (parameters of other built-in models).
pub fn apply_params(
    model: &mut dyn Model,
    stack: &DeckStack,
    set: &[(String, String)],
) -> Result<(Vec<ParamEntry>, Vec<String>), DeckError> {
    let info = model.info().clone();
    let mut values = model.param_values();
    let mut origin = vec![Origin::ModelDefault; values.len()];
    let mut given: Vec<Option<String>> = vec![None; values.len()];
    let mut unused = BTreeSet::new();
    let parse = |file: &str, i: usize, text: &str| {
        railcurve_codegen::units::parse_quantity(
            text,
            Some(railcurve_codegen::units::Dim(info.params[i].dim)),
        )
        .map_err(|source| DeckError::Unit {
            file: file.into(),
            key: info.params[i].name.clone(),
            source,
        })
    };
    for d in &stack.layers {
        for (k, v) in &d.params {
            match info.param_index(k) {
                Some(i) => {
                    values[i] = parse(&d.origin, i, &v.text)?;
                    given[i] = Some(v.text.clone());
                    origin[i] = Origin::Deck {
                        deck: d.name.clone(),
                        source: v.source.clone(),
                    };
                }
                None if builtin_params().contains(k) => {
                    unused.insert(k.clone());
                }
                None => {
                    let known = info
                        .params
                        .iter()
                        .map(|p| p.name.as_str())
                        .chain(builtin_params().iter().map(String::as_str));
                    return Err(DeckError::UnknownKey {
                        file: d.origin.clone(),
                        what: "parameter",
                        key: k.clone(),
                        hint: railcurve_codegen::diag::suggest(k, known)
                            .map(|h| format!(" (did you mean `{h}`?)"))
                            .unwrap_or_default(),
                        known: format!(
                            "deck parameters must be parameters of model `{}` or of a built-in model (see `railcurve params MODEL`)",
                            info.name
                        ),
                    });
                }
            }
        }
    }
    for (k, v) in set {
        let Some(i) = info.param_index(k) else {
            let names: Vec<&str> = info.params.iter().map(|p| p.name.as_str()).collect();
            return Err(DeckError::UnknownKey {
                file: "--set".into(),
                what: "parameter",
                key: k.clone(),
                hint: railcurve_codegen::diag::suggest(k, names.iter().copied())
                    .map(|h| format!(" (did you mean `{h}`?)"))
                    .unwrap_or_default(),
                known: format!("model `{}` has parameters {}", info.name, names.join(", ")),
            });
        };
        values[i] = parse("--set", i, v)?;
        given[i] = Some(v.clone());
        origin[i] = Origin::Set;
    }
    for (i, p) in info.params.iter().enumerate() {
        if !values[i].is_finite() {
            return Err(DeckError::Missing {
                key: p.name.clone(),
            });
        }
        let from = match &origin[i] {
            Origin::ModelDefault => "model default".to_string(),
            Origin::Deck { deck, .. } => format!("deck `{deck}`"),
            Origin::Set => "--set".to_string(),
        };
        check_bounds(&info, i, values[i], given[i].as_deref(), &from)?;
    }
    model
        .set_param_values(&values)
        .map_err(|e| DeckError::NonPhysical(e.to_string()))?;
    let v = model.param_violations();
    if !v.is_empty() {
        return Err(DeckError::NonPhysical(v.join("; ")));
    }
    let entries = info
        .params
        .iter()
        .zip(values)
        .zip(origin)
        .map(|((p, value), origin)| ParamEntry {
            name: p.name.clone(),
            value,
            unit: crate::units::si_unit(p.dim),
            meaning: p.doc.clone(),
            origin,
            bounds: p.bounds.clone(),
        })
        .collect();
    Ok((entries, unused.into_iter().collect()))
}

/// What to set up: the model, its decks, overrides (module docs). Plain data.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct SetupSpec {
    /// The model.
    pub model: ModelSource,
    /// The deck (`None`: the model's default deck).
    pub deck: Option<DeckSource>,
    /// Further decks applied after it, in order (e.g. a user's file).
    pub extra_decks: Vec<DeckSource>,
    /// Parameter overrides `(key, value)`, value with or without a unit (SI if none).
    pub set: Vec<(String, String)>,
    /// Contact overrides `(key, value)` (the keys of [`CONTACT_KEYS`]).
    pub contact: Vec<(String, String)>,
    /// The rails: rigid (the model as written) or laterally flexible under every wheelset
    /// (the built-in's `-flexible-rails` variant; a model file compiled with the
    /// `flexible_rails` component under each contact's wheelset).
    #[serde(default, skip_serializing_if = "is_rigid")]
    pub rails: railcurve_models::Rails,
}

fn is_rigid(r: &railcurve_models::Rails) -> bool {
    *r == railcurve_models::Rails::Rigid
}

impl SetupSpec {
    /// A set-up of `model` on its default deck.
    pub fn new(model: ModelSource) -> Self {
        Self {
            model,
            deck: None,
            extra_decks: Vec::new(),
            set: Vec::new(),
            contact: Vec::new(),
            rails: railcurve_models::Rails::Rigid,
        }
    }

    /// Run on these rails (flexible: see [`SetupSpec::rails`]).
    pub fn with_rails(mut self, rails: railcurve_models::Rails) -> Self {
        self.rails = rails;
        self
    }

    /// A built-in model by name on its default deck.
    pub fn builtin(name: &str) -> Self {
        Self::new(ModelSource::Builtin(name.into()))
    }

    /// A DSL model file on the DSL defaults.
    pub fn file(path: impl Into<PathBuf>) -> Self {
        Self::new(ModelSource::File(path.into()))
    }

    /// Use this deck instead of the model's default one.
    pub fn deck(mut self, deck: DeckSource) -> Self {
        self.deck = Some(deck);
        self
    }

    /// Apply a further deck after the others.
    pub fn extra_deck(mut self, deck: DeckSource) -> Self {
        self.extra_decks.push(deck);
        self
    }

    /// Override a parameter (`value` with or without a unit).
    pub fn set(mut self, key: &str, value: &str) -> Self {
        self.set.push((key.into(), value.into()));
        self
    }

    /// Override parameters given as `key=value` strings.
    pub fn set_all(mut self, overrides: &[String]) -> Result<Self, DeckError> {
        for o in overrides {
            self.set.push(deck::split_set(o)?);
        }
        Ok(self)
    }

    /// Override a contact setting.
    pub fn contact(mut self, key: &str, value: &str) -> Self {
        self.contact.push((key.into(), value.into()));
        self
    }

    /// A fingerprint of the set-up: equal specs give equal fingerprints, and any change of
    /// model source, decks or overrides changes it. Built from the serialised spec and the
    /// *contents* of the model and deck files it names (an edited file is a different run).
    pub fn fingerprint(&self) -> String {
        let mut text = format!("{self:?}");
        let mut file = |p: &PathBuf| {
            text.push('\n');
            text.push_str(&std::fs::read_to_string(p).unwrap_or_default());
        };
        if let ModelSource::File(p) = &self.model {
            file(p);
        }
        for d in self.deck.iter().chain(&self.extra_decks) {
            if let DeckSource::File(p) = d {
                file(p);
            }
        }
        format!("{:016x}", fnv1a(text.as_bytes()))
    }

    /// Load the model and apply decks and overrides; lay out the contact settings.
    pub fn configure(&self) -> Result<Configured, SetupError> {
        let mut loaded = self.model.load_on(self.rails)?;
        let mut sources = vec![self
            .deck
            .clone()
            .unwrap_or_else(|| DeckSource::Builtin(loaded.default_deck.clone()))];
        sources.extend(self.extra_decks.iter().cloned());
        let decks = DeckStack::resolve(&sources)?;
        let (params, unused_deck_keys) = apply_params(loaded.model.as_mut(), &decks, &self.set)?;
        let mut contact_settings = decks.contact_settings();
        for (k, v) in &self.contact {
            if let Some(rest) = k.strip_prefix("pairs.") {
                let (pair, key) = rest.split_once('.').unwrap_or((rest, ""));
                contact_settings.set_pair(pair, key, v, "override")?;
            } else {
                contact_settings.set(k, v, "override")?;
            }
        }
        let mut notes = Vec::new();
        if let Some(idle) = contracts::idle_steering(loaded.model.as_ref()) {
            notes.push(format!(
                "model `{}` on deck `{}`: its steering elements {} are all zero, so it behaves as a conventional truck{}",
                loaded.label,
                decks.name(),
                idle.join(", "),
                if decks.layers.last().is_some_and(|d| d.name != loaded.default_deck)
                    && loaded.default_deck != "none"
                {
                    format!(" (its representative design is the deck `{}`)", loaded.default_deck)
                } else {
                    String::new()
                }
            ));
        }
        Ok(Configured {
            model: loaded.model,
            label: loaded.label,
            source: loaded.source,
            file: loaded.file,
            decks,
            params,
            unused_deck_keys,
            contact_settings,
            notes,
        })
    }

    /// [`Self::configure`], then the contact blocks of the resolved contact settings.
    pub fn build(&self, cache: &TableCache) -> Result<Assembly, SetupError> {
        let c = self.configure()?;
        let config = c.contact_config()?;
        c.assemble(config, cache)
    }
}

/// 64-bit FNV-1a hash (Fowler, Noll, Vo), for fingerprints.
pub(crate) fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// A model with its parameter values and its (unresolved) contact settings.
pub struct Configured {
    /// The model, parameters set, no contact blocks yet.
    pub model: Box<dyn Model>,
    /// How the model was named (built-in name or file path).
    pub label: String,
    /// DSL source.
    pub source: String,
    /// File name for diagnostics.
    pub file: String,
    /// The decks applied.
    pub decks: DeckStack,
    /// Every parameter with value, unit, meaning and origin.
    pub params: Vec<ParamEntry>,
    /// Deck keys this model does not have (parameters of other built-in models).
    pub unused_deck_keys: Vec<String>,
    /// The layered contact settings.
    pub contact_settings: ContactSettings,
    /// Things the user should know about this set-up (e.g. steering elements all zero).
    pub notes: Vec<String>,
}

impl Configured {
    /// The nominal rolling radius of the model ([`contracts::NOMINAL_RADIUS`]), if it has one.
    pub fn nominal_radius(&self) -> Option<f64> {
        contracts::param(self.model.as_ref(), contracts::NOMINAL_RADIUS)
    }

    /// The typed contact configuration of the settings, for this model's nominal radius.
    pub fn contact_config(&self) -> Result<ContactConfig, ContactError> {
        ContactConfig::resolve(&self.contact_settings, self.nominal_radius())
    }

    /// Build the contact blocks of `config` (tables from `cache`) and install them.
    pub fn assemble(
        mut self,
        config: ContactConfig,
        cache: &TableCache,
    ) -> Result<Assembly, SetupError> {
        let contact = ContactSetup::new(config, cache)?;
        contact.install(self.model.as_mut())?;
        Ok(Assembly {
            model: self.model,
            contact,
            label: self.label,
            source: self.source,
            file: self.file,
            decks: self.decks,
            params: self.params,
            notes: self.notes,
        })
    }
}

/// A model with parameter values and contact blocks installed: ready for every analysis.
pub struct Assembly {
    /// The model.
    pub model: Box<dyn Model>,
    /// Its contact blocks.
    pub contact: ContactSetup,
    /// How the model was named (built-in name or file path).
    pub label: String,
    /// DSL source.
    pub source: String,
    /// File name for diagnostics.
    pub file: String,
    /// The decks applied.
    pub decks: DeckStack,
    /// Every parameter with value, unit, meaning and origin.
    pub params: Vec<ParamEntry>,
    /// Things the user should know about this set-up.
    pub notes: Vec<String>,
}

impl Assembly {
    /// The model's name (`info().name`).
    pub fn name(&self) -> &str {
        &self.model.info().name
    }

    /// Set parameter `key` to `value` (SI) and re-check the model's plausibility checks.
    pub fn set_param(&mut self, key: &str, value: f64) -> Result<(), DeckError> {
        set_param(self.model.as_mut(), key, value)
    }
}

/// Check `value` (SI) of parameter `i` against the physical bounds the model declares for it
/// ([`railcurve_runtime::ParamInfo::bounds`]); `given` is the value as the user wrote it,
/// `origin` where it came from, both for the message.
pub fn check_bounds(
    info: &railcurve_runtime::ModelInfo,
    i: usize,
    value: f64,
    given: Option<&str>,
    origin: &str,
) -> Result<(), DeckError> {
    let p = &info.params[i];
    let Some((side, b)) = p.bounds.violated(value) else {
        return Ok(());
    };
    let op = match (side, b.inclusive) {
        (railcurve_runtime::BoundSide::Lower, true) => ">=",
        (railcurve_runtime::BoundSide::Lower, false) => ">",
        (railcurve_runtime::BoundSide::Upper, true) => "<=",
        (railcurve_runtime::BoundSide::Upper, false) => "<",
    };
    Err(DeckError::OutOfBounds(Box::new(deck::OutOfBounds {
        origin: origin.to_string(),
        key: p.name.clone(),
        given: given.map_or_else(|| format!("{value}"), str::to_string),
        value,
        unit: crate::units::si_unit(p.dim),
        bounds: p.bounds.to_string(),
        requirement: format!("{op} {}", b.text),
        model: info.name.clone(),
    })))
}

/// Set parameter `key` of `model` to `value` (SI), checking that it exists, that it lies inside
/// the parameter's declared bounds and that the model's plausibility checks still hold.
pub fn set_param(model: &mut dyn Model, key: &str, value: f64) -> Result<(), DeckError> {
    let info = model.info();
    let Some(i) = info.param_index(key) else {
        let names: Vec<&str> = info.params.iter().map(|p| p.name.as_str()).collect();
        return Err(DeckError::UnknownKey {
            file: "parameter".into(),
            what: "parameter",
            key: key.into(),
            hint: railcurve_codegen::diag::suggest(key, names.iter().copied())
                .map(|h| format!(" (did you mean `{h}`?)"))
                .unwrap_or_default(),
            known: format!("model `{}` has parameters {}", info.name, names.join(", ")),
        });
    };
    check_bounds(info, i, value, None, "parameter")?;
    let mut v = model.param_values();
    v[i] = value;
    model
        .set_param_values(&v)
        .map_err(|e| DeckError::NonPhysical(e.to_string()))?;
    let viol = model.param_violations();
    if viol.is_empty() {
        Ok(())
    } else {
        Err(DeckError::NonPhysical(format!(
            "{key} = {value}: {}",
            viol.join("; ")
        )))
    }
}

#[cfg(test)]
mod tests;
