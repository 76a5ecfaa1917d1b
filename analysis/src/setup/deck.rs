//! Parameter decks: one source of truth per vehicle.
//!
//! A deck is TOML with a `name`, a `description`, a `provenance`, an optional `base` (the name
//! of a built-in deck it refines), a `[params]` table and a `[contact]` table (which may hold
//! named profile pairs under `[contact.pairs.NAME]`). A value is a number (SI), a string with
//! a unit (`"5e5 lbf/ft"`), or a table `{ value = "...", source = "..." }` that records where
//! it comes from.
//!
//! ```toml
//! name = "transit-forced-steered-i"
//! base = "transit-baseline"
//! provenance = "..."
//! [params]
//! k_fs = { value = "2e6 N*m/rad", source = "representative" }
//! [contact]
//! mu = 0.4
//! [contact.pairs.worn]
//! wheel = "heumann"
//! ```
//!
//! Decks *stack*: the model's DSL defaults, then each deck in order (a deck's `base` first),
//! then `--set`; for `[params]` and for `[contact]` alike, a later layer wins key by key
//! ([`super::DeckStack`]). Keys are checked when the stack is applied to a model: a `[params]`
//! key must be a parameter of that model or of a built-in model (a vehicle deck serves several
//! models, each taking what it has), a `[contact]` key one of [`super::contact::CONTACT_KEYS`].

use super::contact::{check_contact_key, PAIR_KEYS};
use std::collections::BTreeMap;
use std::path::Path;

/// Why a deck or an override could not be read or applied. Each variant names the key and the
/// fix.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DeckError {
    /// The TOML did not parse.
    #[error("{file}: {message}")]
    Toml {
        /// Deck file or name.
        file: String,
        /// Parser message (with line and column).
        message: String,
    },
    /// No built-in deck of that name.
    #[error("unknown deck `{name}`{hint}; built-in decks are: {known}")]
    UnknownDeck {
        /// Name asked for.
        name: String,
        /// "did you mean" hint.
        hint: String,
        /// Known decks.
        known: String,
    },
    /// A deck's `base` chain returns to itself.
    #[error("deck `{name}`: its `base` chain {chain} returns to itself; remove one `base`")]
    BaseCycle {
        /// Deck name.
        name: String,
        /// The chain, `a → b → a`.
        chain: String,
    },
    /// A key names no parameter or setting.
    #[error("{file}: unknown {what} `{key}`{hint}; {known}")]
    UnknownKey {
        /// Where.
        file: String,
        /// What kind of key (`parameter`, `contact setting`, `deck key`).
        what: &'static str,
        /// Key.
        key: String,
        /// "did you mean" hint.
        hint: String,
        /// Which keys exist.
        known: String,
    },
    /// A value did not parse or has the wrong unit.
    #[error("{file}: parameter `{key}`: {source}")]
    Unit {
        /// Where.
        file: String,
        /// Key.
        key: String,
        /// Unit error.
        source: railcurve_codegen::units::UnitError,
    },
    /// A value has the wrong TOML type.
    #[error("{file}: `{key}` must be {expected}")]
    Type {
        /// Where.
        file: String,
        /// Key.
        key: String,
        /// Expected form.
        expected: &'static str,
    },
    /// A parameter has no value after the decks and overrides.
    #[error(
        "parameter `{key}` has no value; give it in a deck's [params] or with `--set {key}=VALUE`"
    )]
    Missing {
        /// Key.
        key: String,
    },
    /// A value is outside its physical range.
    #[error("non-physical parameters: {0}")]
    NonPhysical(String),
    /// A value lies outside the physical bounds the model declares for the parameter
    /// (`param a = 3.5 ft in (0 m, 10 m);`).
    #[error("{0}")]
    OutOfBounds(Box<OutOfBounds>),
    /// A `--set` argument is not `key=value`.
    #[error("`--set {0}`: expected `key=value`, e.g. `--set k_px=5e5 lbf/ft`")]
    SetSyntax(String),
    /// The deck file could not be read.
    #[error("cannot read deck `{file}`: {message}")]
    Io {
        /// Path.
        file: String,
        /// OS message.
        message: String,
    },
}

/// A parameter value outside the physical bounds its model declares: what, where from, and the
/// fix ([`DeckError::OutOfBounds`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "{origin}: parameter `{key}` = {given} ({value} {unit} in SI) is outside its physical bounds {bounds}: it must be {requirement}; give a value inside the bounds (declared by model `{model}`, see `railcurve params {model}`)"
)]
pub struct OutOfBounds {
    /// Where the value came from (`--set`, deck `NAME`, `parameter` for a study or sweep).
    pub origin: String,
    /// Parameter.
    pub key: String,
    /// The value as given (with its unit, if it had one).
    pub given: String,
    /// The value in SI.
    pub value: f64,
    /// The SI unit.
    pub unit: String,
    /// The bounds as declared, in interval notation (`(0 m, 10 m)`).
    pub bounds: String,
    /// The violated end as a condition (`> 0 m`, `<= 2e5 kg`).
    pub requirement: String,
    /// The model.
    pub model: String,
}

/// One value of a deck: its text as written and where it comes from.
#[derive(Debug, Clone, PartialEq)]
pub struct DeckValue {
    /// The value as written (a number or a number with a unit).
    pub text: String,
    /// Where it comes from (`source = "..."`), if the deck says.
    pub source: Option<String>,
}

/// A parsed deck (one layer of a [`super::DeckStack`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Deck {
    /// Deck name.
    pub name: String,
    /// One-line description.
    pub description: String,
    /// Overall provenance.
    pub provenance: String,
    /// The built-in deck this one refines, applied before it.
    pub base: Option<String>,
    /// Parameter values by key.
    pub params: BTreeMap<String, DeckValue>,
    /// `[contact]` settings by key.
    pub contact: BTreeMap<String, DeckValue>,
    /// Named profile pairs, `[contact.pairs.NAME]` (keys `wheel`, `rail`).
    pub pairs: BTreeMap<String, BTreeMap<String, DeckValue>>,
    /// File or built-in name, for messages.
    pub origin: String,
}

/// Known top-level keys of a deck.
const DECK_KEYS: &[&str] = &[
    "name",
    "description",
    "provenance",
    "base",
    "params",
    "contact",
];

fn hint<'a>(key: &str, known: impl Iterator<Item = &'a str>) -> String {
    railcurve_codegen::diag::suggest(key, known)
        .map(|h| format!(" (did you mean `{h}`?)"))
        .unwrap_or_default()
}

/// A deck value from TOML: a string, a number, or `{ value, source }`.
fn value(origin: &str, key: &str, v: &toml::Value) -> Result<DeckValue, DeckError> {
    let text = |v: &toml::Value| match v {
        toml::Value::String(s) => Some(s.clone()),
        toml::Value::Float(f) => Some(f.to_string()),
        toml::Value::Integer(i) => Some(i.to_string()),
        toml::Value::Boolean(b) => Some(b.to_string()),
        _ => None,
    };
    match v {
        toml::Value::Table(t) => {
            let text = t.get("value").and_then(text).ok_or(DeckError::Type {
                file: origin.into(),
                key: key.into(),
                expected: "`{ value = \"NUMBER UNIT\", source = \"...\" }`",
            })?;
            Ok(DeckValue {
                text,
                source: t.get("source").and_then(|x| x.as_str()).map(str::to_string),
            })
        }
        other => Ok(DeckValue {
            text: text(other).ok_or(DeckError::Type {
                file: origin.into(),
                key: key.into(),
                expected: "a number, a string with a unit, or a table with `value`",
            })?,
            source: None,
        }),
    }
}

fn table<'a>(origin: &str, key: &str, v: &'a toml::Value) -> Result<&'a toml::Table, DeckError> {
    v.as_table().ok_or(DeckError::Type {
        file: origin.into(),
        key: key.into(),
        expected: "a table",
    })
}

impl Deck {
    /// An empty deck (the model's DSL defaults only).
    pub fn empty() -> Deck {
        Deck {
            name: "none".into(),
            description: "DSL defaults".into(),
            provenance: "defaults written in the model source".into(),
            base: None,
            params: BTreeMap::new(),
            contact: BTreeMap::new(),
            pairs: BTreeMap::new(),
            origin: "none".into(),
        }
    }

    /// A built-in deck by name (`none` or `defaults`: the empty deck).
    pub fn builtin(name: &str) -> Result<Deck, DeckError> {
        if name == "none" || name == "defaults" {
            return Ok(Deck::empty());
        }
        match railcurve_models::deck(name) {
            Some(text) => Deck::parse(text, name),
            None => Err(DeckError::UnknownDeck {
                name: name.into(),
                hint: hint(name, railcurve_models::DECKS.iter().map(|(n, _)| *n)),
                known: railcurve_models::DECKS
                    .iter()
                    .map(|(n, _)| format!("`{n}`"))
                    .chain(std::iter::once("`none`".to_string()))
                    .collect::<Vec<_>>()
                    .join(", "),
            }),
        }
    }

    /// A deck from a TOML file.
    pub fn from_file(path: &Path) -> Result<Deck, DeckError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| DeckError::Io {
            file: file.clone(),
            message: e.to_string(),
        })?;
        Deck::parse(&text, &file)
    }

    /// Parse deck text; `origin` names it in messages. Checks the deck's own structure and its
    /// `[contact]` keys; `[params]` keys are checked against the model the deck is applied to.
    pub fn parse(text: &str, origin: &str) -> Result<Deck, DeckError> {
        let v: toml::Table = text.parse().map_err(|e: toml::de::Error| DeckError::Toml {
            file: origin.into(),
            message: e.to_string(),
        })?;
        for key in v.keys() {
            if !DECK_KEYS.contains(&key.as_str()) {
                return Err(DeckError::UnknownKey {
                    file: origin.into(),
                    what: "deck key",
                    key: key.clone(),
                    hint: hint(key, DECK_KEYS.iter().copied()),
                    known: "a deck has `name`, `description`, `provenance`, `base`, `[params]` and `[contact]`".into(),
                });
            }
        }
        let s = |k: &str| -> Result<String, DeckError> {
            match v.get(k) {
                None => Ok(String::new()),
                Some(toml::Value::String(s)) => Ok(s.clone()),
                Some(_) => Err(DeckError::Type {
                    file: origin.into(),
                    key: k.into(),
                    expected: "a string",
                }),
            }
        };
        let mut params = BTreeMap::new();
        if let Some(p) = v.get("params") {
            for (k, val) in table(origin, "params", p)? {
                params.insert(k.clone(), value(origin, k, val)?);
            }
        }
        let mut contact = BTreeMap::new();
        let mut pairs = BTreeMap::new();
        if let Some(c) = v.get("contact") {
            for (k, val) in table(origin, "contact", c)? {
                if k == "pairs" {
                    for (name, pair) in table(origin, "contact.pairs", val)? {
                        let mut entries = BTreeMap::new();
                        for (pk, pv) in table(origin, &format!("contact.pairs.{name}"), pair)? {
                            if !PAIR_KEYS.contains(&pk.as_str()) {
                                return Err(DeckError::UnknownKey {
                                    file: origin.into(),
                                    what: "profile-pair key",
                                    key: format!("contact.pairs.{name}.{pk}"),
                                    hint: hint(pk, PAIR_KEYS.iter().copied()),
                                    known: format!(
                                        "a profile pair has {}",
                                        PAIR_KEYS.join(" and ")
                                    ),
                                });
                            }
                            entries.insert(pk.clone(), value(origin, pk, pv)?);
                        }
                        pairs.insert(name.clone(), entries);
                    }
                    continue;
                }
                check_contact_key(k).map_err(|(hint, known)| DeckError::UnknownKey {
                    file: origin.into(),
                    what: "contact setting",
                    key: format!("contact.{k}"),
                    hint,
                    known,
                })?;
                contact.insert(k.clone(), value(origin, k, val)?);
            }
        }
        let base = match s("base")? {
            b if b.is_empty() => None,
            b => Some(b),
        };
        Ok(Deck {
            name: match s("name")? {
                n if n.is_empty() => origin.to_string(),
                n => n,
            },
            description: s("description")?,
            provenance: s("provenance")?,
            base,
            params,
            contact,
            pairs,
            origin: origin.into(),
        })
    }
}

/// Names of the parameters of all built-in models.
pub fn builtin_param_names() -> std::collections::BTreeSet<String> {
    let mut s = std::collections::BTreeSet::new();
    for b in railcurve_models::BUILTINS {
        let m = (b.build)();
        for p in &m.info().params {
            s.insert(p.name.clone());
        }
    }
    s
}

/// Split a `--set` argument `key=value`.
pub fn split_set(arg: &str) -> Result<(String, String), DeckError> {
    let (k, v) = arg
        .split_once('=')
        .ok_or_else(|| DeckError::SetSyntax(arg.to_string()))?;
    let k = k.trim();
    if k.is_empty() {
        return Err(DeckError::SetSyntax(arg.to_string()));
    }
    Ok((k.to_string(), v.trim().to_string()))
}
