//! Wheel/rail contact settings: the `[contact]` keys of a deck (one table, [`CONTACT_KEYS`],
//! with unit, default and meaning), their layering ([`ContactSettings`]), the typed and
//! validated configuration they resolve to ([`ContactConfig`]), and the contact blocks built
//! from it ([`ContactSetup`]), one geometry table per profile pair, taken from a
//! [`super::TableCache`].
//!
//! # Profile pairs
//!
//! The deck's `wheel` and `rail` are the pair `main`. A deck may name more pairs under
//! `[contact.pairs.NAME]` (keys `wheel` and `rail`, each defaulting to the main pair's), and a
//! DSL contact chooses its pair with `profile = "NAME"` (default `main`): a worn wheel on one
//! axle, a new one on the others. Every other setting (law, friction, material, track gauge,
//! table range) is shared by all pairs.

use super::cache::TableCache;
use railcurve_runtime::contact::block::{WheelRailBlock, WheelRailOptions, KIND};
use railcurve_runtime::contact::creep::CreepLaw;
use railcurve_runtime::contact::geometry::{
    ContactTable, GaugeReference, RollKinematics, TableOptions, TrackGeometry,
    WheelsetGeometryParams,
};
use railcurve_runtime::contact::kalker::CreepCoefficients;
use railcurve_runtime::contact::profile::{
    check_convention, ConventionWarning, PairImport, Profile, ProfileConvention, ProfileKind,
    ProfileSpec, CONVENTION_NAMES,
};
use railcurve_runtime::{ExternalSlot, Model};
use serde::Serialize;
use std::collections::BTreeMap;
use std::sync::{Arc, OnceLock};

/// One `[contact]` key: its unit, default and meaning.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct ContactKey {
    /// Key.
    pub key: &'static str,
    /// Unit of the value (`-` for dimensionless, `spec` for a profile, `switch` for true/false).
    pub unit: &'static str,
    /// Default when no deck sets it.
    pub default: &'static str,
    /// What it means.
    pub meaning: &'static str,
}

/// The pair every contact uses unless it names another with `profile = "..."`.
pub const MAIN_PAIR: &str = "main";

/// Keys of a named profile pair, `[contact.pairs.NAME]`.
pub const PAIR_KEYS: &[&str] = &["wheel", "rail"];

/// Default lateral range of the contact-geometry table, ±mm.
pub const DEFAULT_TABLE_Y_MAX_MM: f64 = 15.0;

/// Every `[contact]` key. The creep-coefficient keys use the seed's index convention (`f11`
/// lateral, `f12` lateral/spin, `f22` spin, `f33` longitudinal), which differs from Kalker's
/// (`C11` longitudinal, `C22` lateral, `C23` lateral/spin, `C33` spin): `f33 = G a b C11`,
/// `f11 = G a b C22`, `f12 = G (ab)^{3/2} C23`, `f22 = G (ab)² C33` (Kalker 1990, App. E).
pub const CONTACT_KEYS: &[ContactKey] = &[
    ContactKey { key: "wheel", unit: "spec", default: "aar-1in20", meaning: "wheel profile of the main pair (aar-1in20, heumann, s1002, s1002-benchmark, cone:LAMBDA, or a profile file)" },
    ContactKey { key: "rail", unit: "spec", default: "worn-aar", meaning: "rail profile of the main pair (worn-aar, uic60, knife-edge, or a profile file)" },
    ContactKey { key: "law", unit: "-", default: "she", meaning: "creep-force law: linear, she (Shen-Hedrick-Elkins), polach, fastsim (Kalker's, parabolic bound), fastsim-elliptic, exact (Kalker's exact theory on a grid: slow, a reference)" },
    ContactKey { key: "exact_grid", unit: "NX,NY", default: "16,16", meaning: "grid of law = exact: elements in the rolling direction and across (only with law = exact)" },
    ContactKey { key: "mu", unit: "-", default: "0.5", meaning: "tread coefficient of friction" },
    ContactKey { key: "flange_mu", unit: "-", default: "= mu", meaning: "flange coefficient of friction" },
    ContactKey { key: "kalker_factor", unit: "-", default: "1", meaning: "factor on Kalker's creep coefficients (the seed's fraction of Kalker)" },
    ContactKey { key: "gauge_mm", unit: "mm", default: "1435", meaning: "track gauge between the gauge points (by default 14 mm below the rail top; see gauge_reference)" },
    ContactKey { key: "flange_back_mm", unit: "mm", default: "1360", meaning: "distance between the wheel flange backs" },
    ContactKey { key: "rail_inclination", unit: "1:N or rad", default: "1:40", meaning: "inclination of the rails in the track (absolute; a profile with a built-in inclination is rotated by the difference)" },
    ContactKey { key: "poisson", unit: "-", default: "0.3", meaning: "Poisson's ratio of wheel and rail" },
    ContactKey { key: "youngs_modulus_pa", unit: "Pa", default: "2.1e11", meaning: "Young's modulus of wheel and rail" },
    ContactKey { key: "shear_modulus_pa", unit: "Pa", default: "E/(2(1+nu))", meaning: "combined shear modulus for Kalker's coefficients" },
    ContactKey { key: "f11_n", unit: "N", default: "Hertz + Kalker", meaning: "fixed lateral creep coefficient f11 (seed notation; Kalker's C22: f11 = G a b C22); any fixed coefficient replaces Hertz/Kalker on the treads, unset ones are 0" },
    ContactKey { key: "f12_nm", unit: "N*m", default: "Hertz + Kalker", meaning: "fixed lateral/spin creep coefficient f12 (Kalker's C23: f12 = G (ab)^1.5 C23)" },
    ContactKey { key: "f22_nm2", unit: "N*m^2", default: "Hertz + Kalker", meaning: "fixed spin creep coefficient f22 (Kalker's C33: f22 = G (ab)^2 C33)" },
    ContactKey { key: "f33_n", unit: "N", default: "Hertz + Kalker", meaning: "fixed longitudinal creep coefficient f33 (Kalker's C11: f33 = G a b C11)" },
    ContactKey { key: "gravitational_stiffness", unit: "switch", default: "true", meaning: "include the lateral components of the tread normal forces" },
    ContactKey { key: "spin", unit: "switch", default: "true", meaning: "include spin creepage and spin moments" },
    ContactKey { key: "rail_stiffness_n_per_m", unit: "N/m", default: "rigid", meaning: "rail support stiffness along the flange contact normal, in series with the Hertzian flange spring" },
    ContactKey { key: "table_y_max_mm", unit: "mm", default: "15", meaning: "lateral range of the contact-geometry table, +-this (widen it for large excursions, e.g. a cone of small conicity on knife edges on a tight curve)" },
    ContactKey { key: "table_step_mm", unit: "mm", default: "0.05", meaning: "grid step of the contact-geometry table" },
    ContactKey { key: "profile_convention", unit: "name", default: "railcurve", meaning: "convention of plain-text profile files: railcurve (wheel y toward the flange back, z radius increment; rail y toward the gauge side, z up) or en15302 / uic519 (wheel y toward the field side, z up: mirror y and flip z; rail gauge side at -y, z up: mirror y); gives the defaults of the four switches below" },
    ContactKey { key: "wheel_mirror_y", unit: "switch", default: "= profile_convention", meaning: "negate y of a plain-text wheel file as it is read (y toward the field side in the file)" },
    ContactKey { key: "wheel_flip_z", unit: "switch", default: "= profile_convention", meaning: "negate z of a plain-text wheel file as it is read (z up in the file instead of the radius increment)" },
    ContactKey { key: "rail_mirror_y", unit: "switch", default: "= profile_convention", meaning: "negate y of a plain-text rail file as it is read (gauge side at -y in the file)" },
    ContactKey { key: "rail_flip_z", unit: "switch", default: "= profile_convention", meaning: "negate z of a plain-text rail file as it is read (z down in the file)" },
    ContactKey { key: "gauge_reference", unit: "name", default: "top", meaning: "where the gauge point is: top (gauge_depth 14 mm below the highest point of the inclined rail profile) or origin (14 mm below the rail profile's own origin, as reference data on inclined rails fix it)" },
    ContactKey { key: "gauge_point_mm", unit: "Y,Z mm", default: "none", meaning: "explicit gauge point in the rail profile's own coordinates (as read, before the track's inclination), replacing gauge_reference" },
];

/// Largest coordinate magnitude of an explicit gauge point, mm (a rail head is about 75 mm
/// wide and 40 mm deep).
pub const MAX_GAUGE_POINT_MM: f64 = 100.0;

/// Keys that were renamed, with their new names.
const RENAMED: &[(&str, &str)] = &[("f12_n", "f12_nm"), ("f22_n", "f22_nm2")];

/// `Ok` for a known `[contact]` key; otherwise `(hint, list of keys)` for the message.
pub(crate) fn check_contact_key(key: &str) -> Result<(), (String, String)> {
    if CONTACT_KEYS.iter().any(|k| k.key == key) {
        return Ok(());
    }
    if let Some((_, new)) = RENAMED.iter().find(|(old, _)| *old == key) {
        return Err((
            format!(" (renamed `{new}`: the key carries the unit of the value)"),
            "see `railcurve params MODEL` for every contact key with its unit".into(),
        ));
    }
    let hint = railcurve_codegen::diag::suggest(key, CONTACT_KEYS.iter().map(|k| k.key))
        .map(|h| format!(" (did you mean `{h}`?)"))
        .unwrap_or_default();
    Err((
        hint,
        format!(
            "contact keys are {}",
            CONTACT_KEYS
                .iter()
                .map(|k| k.key)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    ))
}

/// Largest coefficient of friction accepted (`mu`, `flange_mu`).
pub const MAX_FRICTION: f64 = 2.0;

/// The command-line flag of a contact key that has one, as a parenthesis for messages: the
/// same setting comes from `--mu` or from `mu` under `[contact]` in a deck.
fn flag_of(key: &str) -> String {
    match key {
        "wheel" | "rail" | "law" | "exact_grid" | "mu" | "table_y_max_mm" => {
            format!(
                " (`--{}`, or `[contact] {key}` in a deck)",
                key.replace('_', "-")
            )
        }
        _ => String::new(),
    }
}

/// Why contact settings could not become blocks. Names the setting and the fix.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ContactError {
    /// A key is not a contact setting.
    #[error("unknown contact setting `{key}`{hint}; {known}")]
    UnknownKey {
        /// Key.
        key: String,
        /// "did you mean" or "renamed" hint.
        hint: String,
        /// Which keys exist.
        known: String,
    },
    /// A setting has a bad value.
    #[error("contact setting `{key}`{} = `{value}`: {reason}", flag_of(key))]
    Setting {
        /// Key.
        key: String,
        /// Value as given.
        value: String,
        /// Why and how to fix it.
        reason: String,
    },
    /// Building a geometry table failed.
    #[error("contact geometry ({wheel} on {rail}): {message}")]
    Geometry {
        /// Wheel spec.
        wheel: String,
        /// Rail spec.
        rail: String,
        /// Message.
        message: String,
    },
    /// A contact of the model names a profile pair the settings do not define.
    #[error("contact `{slot}` uses profile pair `{pair}`, which the deck does not define; define it under `[contact.pairs.{pair}]` (keys `wheel`, `rail`) or use one of: {known}")]
    UnknownPair {
        /// Contact slot.
        slot: String,
        /// Pair name.
        pair: String,
        /// Defined pairs.
        known: String,
    },
    /// The model rejected a block.
    #[error("installing contact blocks: {0}")]
    Install(String),
}

/// One setting value with its origin (the deck or flag it came from).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Setting {
    /// The value as written.
    pub text: String,
    /// Where it comes from (`deck `transit-baseline``, `--mu`, ...).
    pub origin: String,
}

/// Contact settings as layered from decks and overrides: later layers win key by key.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct ContactSettings {
    /// Settings by key.
    pub entries: BTreeMap<String, Setting>,
    /// Named profile pairs: name → key (`wheel`, `rail`) → setting.
    pub pairs: BTreeMap<String, BTreeMap<String, Setting>>,
}

impl ContactSettings {
    /// Settings from `(key, value)` pairs (origin `given`), each key checked.
    pub fn from_pairs(pairs: &[(&str, &str)]) -> Result<Self, ContactError> {
        let mut s = Self::default();
        for (k, v) in pairs {
            s.set(k, v, "given")?;
        }
        Ok(s)
    }

    /// Set `key` (checked) to `value` from `origin`, replacing an earlier value.
    pub fn set(&mut self, key: &str, value: &str, origin: &str) -> Result<(), ContactError> {
        check_contact_key(key).map_err(|(hint, known)| ContactError::UnknownKey {
            key: key.into(),
            hint,
            known,
        })?;
        self.entries.insert(
            key.into(),
            Setting {
                text: value.into(),
                origin: origin.into(),
            },
        );
        Ok(())
    }

    /// Set a key of a named profile pair (`wheel` or `rail`).
    pub fn set_pair(
        &mut self,
        pair: &str,
        key: &str,
        value: &str,
        origin: &str,
    ) -> Result<(), ContactError> {
        if !PAIR_KEYS.contains(&key) {
            return Err(ContactError::UnknownKey {
                key: format!("pairs.{pair}.{key}"),
                hint: String::new(),
                known: format!("a profile pair has {}", PAIR_KEYS.join(" and ")),
            });
        }
        self.pairs.entry(pair.into()).or_default().insert(
            key.into(),
            Setting {
                text: value.into(),
                origin: origin.into(),
            },
        );
        Ok(())
    }

    /// The value of `key`, if set.
    pub fn get(&self, key: &str) -> Option<&str> {
        self.entries.get(key).map(|s| s.text.as_str())
    }
}

/// Parse a rail inclination: `1:40`, `1/20`, `0`, or an angle in rad (|angle| ≤ 0.2).
pub fn parse_inclination(v: &str) -> Result<f64, ContactError> {
    let t = v.trim();
    let bad = || ContactError::Setting {
        key: "rail_inclination".into(),
        value: v.into(),
        reason: "expected `1:N` (e.g. `1:40`), `0`, or an angle in rad".into(),
    };
    if let Some((a, b)) = t.split_once(':').or_else(|| t.split_once('/')) {
        let (a, b): (f64, f64) = (
            a.trim().parse().map_err(|_| bad())?,
            b.trim().parse().map_err(|_| bad())?,
        );
        if !(b > 0.0 && a >= 0.0 && a.is_finite() && b.is_finite()) {
            return Err(bad());
        }
        return Ok((a / b).atan());
    }
    let x: f64 = t.parse().map_err(|_| bad())?;
    if !x.is_finite() || x.abs() > 0.2 {
        return Err(bad());
    }
    Ok(x)
}

/// Parse a profile convention (`profile_convention`, `--profile-convention`): `railcurve`,
/// `en15302` or `uic519`; the error lists the names.
pub fn parse_convention(v: &str) -> Result<ProfileConvention, ContactError> {
    v.parse::<ProfileConvention>().map_err(|_| {
        setting_error(
            "profile_convention",
            v,
            format!("unknown convention; the conventions are {CONVENTION_NAMES}"),
        )
    })
}

/// Parse a gauge reference (`gauge_reference`, `--gauge-reference`): `top` or `origin`.
pub fn parse_gauge_reference(v: &str) -> Result<GaugeReference, ContactError> {
    match v.trim().to_ascii_lowercase().as_str() {
        "top" => Ok(GaugeReference::Top),
        "origin" => Ok(GaugeReference::Origin),
        _ => Err(setting_error(
            "gauge_reference",
            v,
            "expected `top` (14 mm below the highest point of the inclined rail, the default) or `origin` (14 mm below the rail profile's origin); for an explicit point give gauge_point_mm = \"Y,Z\" (--gauge-point-mm Y,Z)",
        )),
    }
}

/// Parse an explicit gauge point (`gauge_point_mm`, `--gauge-point-mm`): `Y,Z` in mm in the rail
/// profile's own coordinates, each finite and within ±[`MAX_GAUGE_POINT_MM`].
pub fn parse_gauge_point_mm(v: &str) -> Result<GaugeReference, ContactError> {
    let bad = |why: String| {
        setting_error(
            "gauge_point_mm",
            v,
            format!("{why}; give two numbers Y,Z in mm, the gauge point on the rail profile as read (y toward the gauge side, z up), e.g. `32.3,-14`, each within ±{MAX_GAUGE_POINT_MM} mm"),
        )
    };
    let parts: Vec<&str> = v.split(',').map(str::trim).collect();
    let [y, z] = parts.as_slice() else {
        return Err(bad(format!("{} value(s) given", parts.len())));
    };
    let num = |t: &str| -> Result<f64, ContactError> {
        let x: f64 = t
            .parse()
            .map_err(|_| bad(format!("`{t}` is not a number")))?;
        if !(x.is_finite() && x.abs() <= MAX_GAUGE_POINT_MM) {
            return Err(bad(format!("{t} mm is out of range")));
        }
        Ok(x)
    };
    Ok(GaugeReference::Point {
        y: num(y)? * 1e-3,
        z: num(z)? * 1e-3,
    })
}

/// A wheel/rail profile pair.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProfilePair {
    /// Wheel profile.
    pub wheel: ProfileSpec,
    /// Rail profile.
    pub rail: ProfileSpec,
}

/// The typed, validated contact configuration (SI).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContactConfig {
    /// Profile pairs by name; [`MAIN_PAIR`] is always present.
    pub pairs: BTreeMap<String, ProfilePair>,
    /// Track gauge and rail inclination of the geometry.
    pub track: TrackGeometry,
    /// Wheelset geometry (flange-back spacing, nominal radius).
    pub wheelset: WheelsetGeometryParams,
    /// Table grid (its kinematics is chosen per pair: no lateral shift on knife edges).
    pub table: TableOptions,
    /// Block options (law, friction, coefficients, switches).
    pub options: WheelRailOptions,
    /// The named convention of plain-text profile files (`profile_convention`).
    pub convention: ProfileConvention,
    /// The import switches, the convention's with any switch set explicitly replacing its
    /// value; applied to every pair's plain-text files as they are read.
    pub import: PairImport,
}

fn setting_error(key: &str, value: &str, reason: impl Into<String>) -> ContactError {
    ContactError::Setting {
        key: key.into(),
        value: value.into(),
        reason: reason.into(),
    }
}

impl ContactConfig {
    /// Resolve `settings` (defaults for keys not set) for a model with nominal rolling radius
    /// `r0` (m; the model's [`crate::contracts::NOMINAL_RADIUS`] parameter, so that the spin
    /// reference `V/r0` is the same in the model and the block; the geometry default when
    /// `None`).
    pub fn resolve(settings: &ContactSettings, r0: Option<f64>) -> Result<Self, ContactError> {
        let get_f64 = |key: &str| -> Result<Option<f64>, ContactError> {
            match settings.get(key) {
                None => Ok(None),
                Some(v) => match v.trim().parse::<f64>() {
                    Ok(x) if x.is_finite() => Ok(Some(x)),
                    _ => Err(setting_error(key, v, "expected a finite number")),
                },
            }
        };
        let positive = |key: &str| -> Result<Option<f64>, ContactError> {
            match get_f64(key)? {
                Some(x) if x <= 0.0 => Err(setting_error(
                    key,
                    settings.get(key).unwrap_or(""),
                    "must be positive",
                )),
                other => Ok(other),
            }
        };
        let get_bool = |key: &str| -> Result<Option<bool>, ContactError> {
            match settings.get(key).map(str::trim) {
                None => Ok(None),
                Some("true") => Ok(Some(true)),
                Some("false") => Ok(Some(false)),
                Some(v) => Err(setting_error(key, v, "expected true or false")),
            }
        };
        let spec = |key: &str,
                    text: &str,
                    kind: ProfileKind|
         -> Result<ProfileSpec, ContactError> {
            let s = text
                .parse::<ProfileSpec>()
                .map_err(|e| setting_error(key, text, e.to_string()))?;
            if let Some(k) = s.kind() {
                if k != kind {
                    return Err(setting_error(
                        key,
                        text,
                        format!("`{text}` is a {k} profile, but `{key}` needs a {kind} profile"),
                    ));
                }
            }
            Ok(s)
        };
        let wheel_text = settings.get("wheel").unwrap_or("aar-1in20");
        let rail_text = settings.get("rail").unwrap_or("worn-aar");
        let main = ProfilePair {
            wheel: spec("wheel", wheel_text, ProfileKind::Wheel)?,
            rail: spec("rail", rail_text, ProfileKind::Rail)?,
        };
        let mut pairs = BTreeMap::new();
        for (name, keys) in &settings.pairs {
            let w = keys.get("wheel").map_or(wheel_text, |s| s.text.as_str());
            let r = keys.get("rail").map_or(rail_text, |s| s.text.as_str());
            let key = |k: &str| format!("pairs.{name}.{k}");
            pairs.insert(
                name.clone(),
                ProfilePair {
                    wheel: spec(&key("wheel"), w, ProfileKind::Wheel)?,
                    rail: spec(&key("rail"), r, ProfileKind::Rail)?,
                },
            );
        }
        pairs.insert(MAIN_PAIR.to_string(), main);

        let convention = match settings.get("profile_convention") {
            Some(v) => parse_convention(v)?,
            None => ProfileConvention::default(),
        };
        let mut import = convention.import();
        for (key, switch) in [
            ("wheel_mirror_y", &mut import.wheel.mirror_y),
            ("wheel_flip_z", &mut import.wheel.flip_z),
            ("rail_mirror_y", &mut import.rail.mirror_y),
            ("rail_flip_z", &mut import.rail.flip_z),
        ] {
            if let Some(b) = get_bool(key)? {
                *switch = b;
            }
        }
        let mut track = TrackGeometry::default();
        if let Some(g) = positive("gauge_mm")? {
            track.gauge = g * 1e-3;
        }
        if let Some(r) = settings.get("gauge_reference") {
            track.gauge_reference = parse_gauge_reference(r)?;
        }
        if let Some(p) = settings.get("gauge_point_mm") {
            track.gauge_reference = parse_gauge_point_mm(p)?;
        }
        if let Some(i) = settings.get("rail_inclination") {
            track.rail_inclination = parse_inclination(i)?;
        }
        let mut wheelset = WheelsetGeometryParams::default();
        if let Some(f) = positive("flange_back_mm")? {
            wheelset.flange_back_spacing = f * 1e-3;
        }
        if let Some(r) = r0 {
            wheelset.nominal_radius = r;
        }
        let mut table = TableOptions::default();
        if let Some(y) = positive("table_y_max_mm")? {
            if y > 100.0 {
                return Err(setting_error(
                    "table_y_max_mm",
                    &y.to_string(),
                    "at most 100 mm (the flange and the rail head lie within a few tens of mm)",
                ));
            }
            table.y_min = -y * 1e-3;
            table.y_max = y * 1e-3;
        }
        if let Some(h) = positive("table_step_mm")? {
            table.step = h * 1e-3;
        }
        if (table.y_max - table.y_min) / table.step > 40_000.0 {
            return Err(setting_error(
                "table_step_mm",
                &(table.step * 1e3).to_string(),
                "gives more than 40 000 grid points over the table range: use a coarser step",
            ));
        }

        let mut options = WheelRailOptions::default();
        if let Some(l) = settings.get("law") {
            options.creep_law = l.parse::<CreepLaw>().map_err(|e| {
                setting_error(
                    "law",
                    l,
                    format!("{e}; choose linear, she, polach, fastsim, fastsim-elliptic or exact"),
                )
            })?;
        }
        if let Some(g) = settings.get("exact_grid") {
            match &mut options.creep_law {
                CreepLaw::Exact(grid) => {
                    *grid = crate::contact_tools::parse_exact_grid(g)
                        .map_err(|e| setting_error("exact_grid", g, e))?;
                }
                other => {
                    return Err(setting_error(
                        "exact_grid",
                        g,
                        format!("the grid is the exact law's, but the law is `{other}`; set law = exact (--law exact) or drop exact_grid"),
                    ))
                }
            }
        }
        if let Some(m) = get_f64("mu")? {
            if m.is_finite() && m > MAX_FRICTION {
                return Err(setting_error(
                    "mu",
                    &m.to_string(),
                    format!("wheel/rail friction coefficients lie in 0–1 (dry steel about 0.5–0.6); at most {MAX_FRICTION} is accepted"),
                ));
            }
            options.friction = m;
        }
        if let Some(m) = get_f64("flange_mu")? {
            options.flange_friction = Some(m);
        }
        if let Some(k) = get_f64("kalker_factor")? {
            options.kalker_factor = k;
        }
        if let Some(p) = get_f64("poisson")? {
            options.material.poisson_ratio = p;
        }
        if let Some(e) = get_f64("youngs_modulus_pa")? {
            options.material.youngs_modulus = e;
        }
        if let Some(g) = get_f64("shear_modulus_pa")? {
            options.shear_modulus = Some(g);
        }
        let fixed = [
            get_f64("f11_n")?,
            get_f64("f12_nm")?,
            get_f64("f22_nm2")?,
            get_f64("f33_n")?,
        ];
        if fixed.iter().any(Option::is_some) {
            let c = CreepCoefficients {
                f11: fixed[0].unwrap_or(0.0),
                f12: fixed[1].unwrap_or(0.0),
                f22: fixed[2].unwrap_or(0.0),
                f33: fixed[3].unwrap_or(0.0),
            };
            options.fixed_coefficients = Some([c, c]);
        }
        if let Some(b) = get_bool("gravitational_stiffness")? {
            options.gravitational_stiffness = b;
        }
        if let Some(k) = get_f64("rail_stiffness_n_per_m")? {
            options.rail_contact_stiffness = Some(k);
        }
        if let Some(b) = get_bool("spin")? {
            options.spin = b;
        }
        options.validate().map_err(|e| ContactError::Setting {
            key: option_key(e.option).into(),
            value: e.value.to_string(),
            reason: e.reason.into(),
        })?;
        Ok(Self {
            pairs,
            track,
            wheelset,
            table,
            options,
            convention,
            import,
        })
    }

    /// The main profile pair.
    pub fn main(&self) -> &ProfilePair {
        &self.pairs[MAIN_PAIR]
    }

    /// The same configuration with the main pair (and every named pair) replaced by
    /// `wheel` on `rail`.
    pub fn with_profiles(&self, wheel: ProfileSpec, rail: ProfileSpec) -> Self {
        let mut c = self.clone();
        for p in c.pairs.values_mut() {
            *p = ProfilePair {
                wheel: wheel.clone(),
                rail: rail.clone(),
            };
        }
        c
    }

    /// The table options of a pair: on a knife-edge rail the textbook kinematics
    /// (`Δr = 2λy` for a cone), otherwise rigid roll about the wheelset centre.
    pub fn table_options(&self, pair: &ProfilePair) -> TableOptions {
        let mut t = self.table;
        if pair.rail.to_string() == "knife-edge" {
            t.kinematics = RollKinematics::NoLateralShift;
        }
        t
    }

    /// One-line description for reports: `aar-1in20 wheel on worn-aar rail, she creep law,
    /// mu = 0.5` (the import switches, a gauge reference other than the top, and other pairs
    /// appended).
    pub fn describe(&self) -> String {
        let m = self.main();
        let mut s = format!(
            "{} wheel on {} rail, {} creep law, mu = {}",
            m.wheel, m.rail, self.options.creep_law, self.options.friction
        );
        if !self.import.is_identity() {
            s.push_str(&format!(
                ", profile files read with {}",
                self.import.names().join(", ")
            ));
        }
        if self.track.gauge_reference != GaugeReference::Top {
            s.push_str(&format!(", gauge at {}", self.track.gauge_reference));
        }
        for (name, p) in self.pairs.iter().filter(|(n, _)| *n != MAIN_PAIR) {
            s.push_str(&format!("; pair `{name}`: {} on {}", p.wheel, p.rail));
        }
        s
    }
}

/// The deck key of a runtime option name (for messages).
fn option_key(option: &str) -> &str {
    match option {
        "friction" => "mu",
        "flange_friction" => "flange_mu",
        "material" => "poisson",
        "shear_modulus" => "shear_modulus_pa",
        "rail_contact_stiffness" => "rail_stiffness_n_per_m",
        o if o.starts_with("fixed_coefficients") => "f11_n/f12_nm/f22_nm2/f33_n",
        o => o,
    }
}

/// The geometry table of one pair, built on first use (clones share it).
type LazyTable = Arc<OnceLock<Result<Arc<ContactTable>, ContactError>>>;

/// A contact configuration with its geometry tables: the blocks of every pair.
///
/// Tables are built lazily, each the first time it is needed — by a block for a contact of
/// that pair ([`Self::block_for`], [`Self::install`]) or by [`Self::table`] — and taken from
/// the [`TableCache`] given to [`Self::new`]: a model without wheel/rail contacts, or a pair no
/// contact uses, costs no table. Clones share the tables, built or not.
#[derive(Debug, Clone)]
pub struct ContactSetup {
    /// The configuration.
    pub config: ContactConfig,
    tables: BTreeMap<String, LazyTable>,
    cache: TableCache,
    warnings: Vec<ProfileWarning>,
}

/// Something about a pair's profiles the user should check: a profile evidently in another
/// convention than the one it is read in, or import switches that do not apply to it.
/// Warnings, not errors: the set-up goes ahead with the profiles as read.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProfileWarning {
    /// The deck key of the profile (`wheel`, `rail`, `pairs.NAME.wheel`, ...).
    pub key: String,
    /// The profile spec.
    pub spec: String,
    /// What is wrong.
    pub what: ProfileWarningKind,
}

/// What a [`ProfileWarning`] is about.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ProfileWarningKind {
    /// The profile looks as if it were in another convention.
    Convention(ConventionWarning),
    /// Import switches are set but this profile is not a plain-text file, so they do not
    /// apply to it.
    SwitchesIgnored {
        /// The switches set.
        switches: Vec<&'static str>,
    },
}

impl std::fmt::Display for ProfileWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.what {
            ProfileWarningKind::Convention(c) => write!(f, "`{}`: {c}", self.key),
            ProfileWarningKind::SwitchesIgnored { switches } => write!(
                f,
                "`{}` = `{}`: {} {} only to plain-text profile files (a named profile is railcurve's own, a SIMPACK file's header gives its frame) and {} ignored for it",
                self.key,
                self.spec,
                switches.join(", "),
                if switches.len() == 1 { "applies" } else { "apply" },
                if switches.len() == 1 { "is" } else { "are" },
            ),
        }
    }
}

/// The warnings of one profile, `profile` being the spec as read through `import` (`None`
/// when it could not be read): import switches of its kind that do not apply to the spec, and
/// its convention checks. `key` names it (`wheel`, `pairs.NAME.rail`).
pub fn warnings_of(
    key: &str,
    spec: &ProfileSpec,
    kind: ProfileKind,
    profile: Option<&Profile>,
    import: &PairImport,
) -> Vec<ProfileWarning> {
    let mut out = Vec::new();
    let prefix = kind.to_string();
    let switches: Vec<&'static str> = import
        .names()
        .into_iter()
        .filter(|n| n.starts_with(&prefix))
        .collect();
    if !switches.is_empty() && !spec.takes_import_options() {
        out.push(ProfileWarning {
            key: key.to_string(),
            spec: spec.to_string(),
            what: ProfileWarningKind::SwitchesIgnored { switches },
        });
    }
    if let Some(p) = profile {
        out.extend(check_convention(p).into_iter().map(|c| ProfileWarning {
            key: key.to_string(),
            spec: spec.to_string(),
            what: ProfileWarningKind::Convention(c),
        }));
    }
    out
}

/// The warnings of every profile of `config` (each spec once): convention checks of the
/// profiles as read, and import switches that do not apply. A profile that cannot be read
/// gives none here (its error arises where its table is first built).
pub fn profile_warnings(config: &ContactConfig) -> Vec<ProfileWarning> {
    let mut out = Vec::new();
    let mut seen = std::collections::BTreeSet::new();
    // The main pair first, so that a profile it shares with a named pair is reported as its.
    let pairs = std::iter::once((MAIN_PAIR, config.main())).chain(
        config
            .pairs
            .iter()
            .filter(|(n, _)| *n != MAIN_PAIR)
            .map(|(n, p)| (n.as_str(), p)),
    );
    for (name, pair) in pairs {
        for (kind, spec) in [
            (ProfileKind::Wheel, &pair.wheel),
            (ProfileKind::Rail, &pair.rail),
        ] {
            if !seen.insert((kind == ProfileKind::Wheel, spec.to_string())) {
                continue;
            }
            let key = if name == MAIN_PAIR {
                kind.to_string()
            } else {
                format!("pairs.{name}.{kind}")
            };
            let profile = spec.build_with(kind, config.import.of(kind)).ok();
            out.extend(warnings_of(
                &key,
                spec,
                kind,
                profile.as_ref(),
                &config.import,
            ));
        }
    }
    out
}

impl ContactSetup {
    /// The set-up of `config`, its tables to come from `cache` when first needed (a handle to
    /// `cache` is kept). Building a table is deferred, so geometry errors (an unreadable
    /// profile file, profiles that do not touch) arise where a table is first used; the
    /// profiles are read once here for their warnings ([`Self::warnings`]).
    pub fn new(config: ContactConfig, cache: &TableCache) -> Result<Self, ContactError> {
        let tables = config
            .pairs
            .keys()
            .map(|name| (name.clone(), LazyTable::default()))
            .collect();
        let warnings = profile_warnings(&config);
        Ok(Self {
            config,
            tables,
            cache: cache.clone(),
            warnings,
        })
    }

    /// The warnings about the profiles ([`profile_warnings`], found when the set-up was made).
    pub fn warnings(&self) -> &[ProfileWarning] {
        &self.warnings
    }

    /// The table of pair `name`, built (or taken from the cache) on first use.
    fn lazy(&self, name: &str) -> Option<Result<Arc<ContactTable>, ContactError>> {
        let cell = self.tables.get(name)?;
        let pair = self.config.pairs.get(name)?;
        Some(
            cell.get_or_init(|| {
                self.cache
                    .table_with(
                        &pair.wheel,
                        &pair.rail,
                        &self.config.import,
                        &self.config.track,
                        &self.config.wheelset,
                        &self.config.table_options(pair),
                    )
                    .map_err(|message| ContactError::Geometry {
                        wheel: pair.wheel.to_string(),
                        rail: pair.rail.to_string(),
                        message,
                    })
            })
            .clone(),
        )
    }

    /// The geometry table of the main pair (built on first use).
    pub fn table(&self) -> Result<Arc<ContactTable>, ContactError> {
        self.lazy(MAIN_PAIR).unwrap_or_else(|| {
            Err(ContactError::UnknownPair {
                slot: "the main pair".into(),
                pair: MAIN_PAIR.into(),
                known: self.pair_names(),
            })
        })
    }

    /// The geometry table of pair `name` (built on first use); `None` for an unknown pair.
    pub fn pair_table(&self, name: &str) -> Option<Result<Arc<ContactTable>, ContactError>> {
        self.lazy(name)
    }

    /// `true` once the table of pair `name` has been built or taken from the cache.
    pub fn is_built(&self, name: &str) -> bool {
        self.tables.get(name).is_some_and(|c| c.get().is_some())
    }

    fn pair_names(&self) -> String {
        self.tables
            .keys()
            .map(|k| format!("`{k}`"))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The block options.
    pub fn options(&self) -> &WheelRailOptions {
        &self.config.options
    }

    /// One-line description (see [`ContactConfig::describe`]).
    pub fn describe(&self) -> String {
        self.config.describe()
    }

    /// The block for a wheel/rail slot of a model (its pair from the slot's `profile`).
    pub fn block_for(&self, slot: &ExternalSlot) -> Result<WheelRailBlock, ContactError> {
        let pair = slot.profile.as_deref().unwrap_or(MAIN_PAIR);
        let table = self.lazy(pair).ok_or_else(|| ContactError::UnknownPair {
            slot: slot.name.clone(),
            pair: pair.into(),
            known: self.pair_names(),
        })??;
        WheelRailBlock::new(&slot.name, table, self.config.options)
            .map_err(|e| ContactError::Install(e.to_string()))
    }

    /// Install a block in every wheel/rail slot of `model`.
    pub fn install(&self, model: &mut dyn Model) -> Result<(), ContactError> {
        let slots: Vec<(usize, ExternalSlot)> = model
            .info()
            .externals
            .iter()
            .enumerate()
            .filter(|(_, e)| e.kind == KIND)
            .map(|(i, e)| (i, e.clone()))
            .collect();
        for (i, slot) in slots {
            let b = self.block_for(&slot)?;
            model
                .set_external(i, Box::new(b))
                .map_err(|e| ContactError::Install(e.to_string()))?;
        }
        Ok(())
    }
}
