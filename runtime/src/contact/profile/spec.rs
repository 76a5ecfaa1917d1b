//! [`ProfileSpec`]: profile names as written in decks, the DSL and on the command line.

use super::{shapes, ImportOptions, Profile, ProfileError, ProfileKind};
use std::fmt;
use std::path::PathBuf;
use std::str::FromStr;

/// Known profile names (for error messages).
const KNOWN: &str =
    "`s1002`, `s1002-benchmark`, `aar-1in20`, `heumann`, `uic60`, `worn-aar`, `knife-edge`";

/// A named or file-based wheel or rail profile. Serialises as its string form.
///
/// Parsed from strings (case-insensitive names):
///
/// | string | profile |
/// |---|---|
/// | `s1002` | S1002 wheel from the EN 13715 polynomials ([`shapes::s1002`]) |
/// | `s1002-benchmark` | S1002 wheel from the embedded benchmark `.prw` |
/// | `aar-1in20` | representative new AAR-style 1:20 wheel ([`shapes::aar_1in20`]) |
/// | `heumann` | representative Heumann-style conformal wheel ([`shapes::heumann`]) |
/// | `cone:0.05` | conical wheel, conicity 0.05, no flange ([`shapes::cone`]) |
/// | `cone:0.05:flange-clearance-mm=8` | the same with a flange 8 mm from the taping line |
/// | `uic60` | UIC60 rail, 1:40 inclined (benchmark, [`shapes::uic60`]) |
/// | `worn-aar` | representative worn rail ([`shapes::worn_aar_rail`]) |
/// | `knife-edge` | knife-edge rail ([`shapes::knife_edge`]) |
/// | anything containing `/` or `.`, or an existing file | a profile file ([`super::read_file`]) |
#[derive(Debug, Clone, PartialEq)]
pub enum ProfileSpec {
    /// S1002 from the EN 13715 polynomials.
    S1002,
    /// S1002 from the Manchester benchmark v3 file.
    S1002Benchmark,
    /// Representative new AAR-style 1:20 wheel.
    Aar1in20,
    /// Representative Heumann-style conformal wheel.
    Heumann,
    /// Textbook conical wheel.
    Cone {
        /// Conicity λ.
        conicity: f64,
        /// Optional flange clearance, m.
        flange_clearance: Option<f64>,
    },
    /// UIC60 rail inclined 1:40 (benchmark file).
    Uic60,
    /// Representative worn rail.
    WornAar,
    /// Knife-edge rail.
    KnifeEdge,
    /// A profile file (`.prw`/`.prr` SIMPACK, anything else plain text in mm).
    File(PathBuf),
}

impl ProfileSpec {
    /// The kind of body the spec describes; `None` for files (decided by the caller or the
    /// file header).
    pub fn kind(&self) -> Option<ProfileKind> {
        match self {
            ProfileSpec::S1002
            | ProfileSpec::S1002Benchmark
            | ProfileSpec::Aar1in20
            | ProfileSpec::Heumann
            | ProfileSpec::Cone { .. } => Some(ProfileKind::Wheel),
            ProfileSpec::Uic60 | ProfileSpec::WornAar | ProfileSpec::KnifeEdge => {
                Some(ProfileKind::Rail)
            }
            ProfileSpec::File(_) => None,
        }
    }

    /// Build the profile. `kind` is the body the caller needs; a spec of the other kind is a
    /// [`ProfileError::WrongKind`]. Plain-text files are read in railcurve's conventions.
    pub fn build(&self, kind: ProfileKind) -> Result<Profile, ProfileError> {
        self.build_with(kind, ImportOptions::default())
    }

    /// `true` for a plain-text profile file, the one spec [`ImportOptions`] convert (named
    /// profiles are railcurve's own, SIMPACK files carry their frame in their header).
    pub fn takes_import_options(&self) -> bool {
        matches!(self, ProfileSpec::File(p) if super::is_plain_text(p))
    }

    /// [`Self::build`], a plain-text file converted by `import` as it is read (`y → −y`, then
    /// `z → −z`, before the spline is made). Other specs ignore `import`
    /// ([`Self::takes_import_options`]).
    pub fn build_with(
        &self,
        kind: ProfileKind,
        import: ImportOptions,
    ) -> Result<Profile, ProfileError> {
        let profile = match self {
            ProfileSpec::S1002 => shapes::s1002(),
            ProfileSpec::S1002Benchmark => shapes::s1002_benchmark(),
            ProfileSpec::Aar1in20 => shapes::aar_1in20(),
            ProfileSpec::Heumann => shapes::heumann(),
            ProfileSpec::Cone {
                conicity,
                flange_clearance,
            } => shapes::cone(*conicity, *flange_clearance)?,
            ProfileSpec::Uic60 => shapes::uic60(),
            ProfileSpec::WornAar => shapes::worn_aar_rail(),
            ProfileSpec::KnifeEdge => shapes::knife_edge(),
            ProfileSpec::File(p) => super::read_file(p, kind, import)?,
        };
        profile.expect_kind(kind)?;
        Ok(profile)
    }
}

impl fmt::Display for ProfileSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ProfileSpec::S1002 => f.write_str("s1002"),
            ProfileSpec::S1002Benchmark => f.write_str("s1002-benchmark"),
            ProfileSpec::Aar1in20 => f.write_str("aar-1in20"),
            ProfileSpec::Heumann => f.write_str("heumann"),
            ProfileSpec::Cone {
                conicity,
                flange_clearance: None,
            } => write!(f, "cone:{conicity}"),
            ProfileSpec::Cone {
                conicity,
                flange_clearance: Some(c),
            } => {
                write!(f, "cone:{conicity}:flange-clearance-mm={}", c * 1e3)
            }
            ProfileSpec::Uic60 => f.write_str("uic60"),
            ProfileSpec::WornAar => f.write_str("worn-aar"),
            ProfileSpec::KnifeEdge => f.write_str("knife-edge"),
            ProfileSpec::File(p) => write!(f, "{}", p.display()),
        }
    }
}

impl FromStr for ProfileSpec {
    type Err = ProfileError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let token = s.trim();
        let unknown = || ProfileError::UnknownSpec {
            token: token.to_string(),
            known: KNOWN,
        };
        let lower = token.to_ascii_lowercase();
        match lower.as_str() {
            "s1002" => return Ok(ProfileSpec::S1002),
            "s1002-benchmark" => return Ok(ProfileSpec::S1002Benchmark),
            "aar-1in20" | "aar" => return Ok(ProfileSpec::Aar1in20),
            "heumann" => return Ok(ProfileSpec::Heumann),
            "uic60" => return Ok(ProfileSpec::Uic60),
            "worn-aar" => return Ok(ProfileSpec::WornAar),
            "knife-edge" => return Ok(ProfileSpec::KnifeEdge),
            _ => {}
        }
        if let Some(rest) = lower.strip_prefix("cone:") {
            let bad = |reason: String| ProfileError::BadConeSpec {
                token: token.to_string(),
                reason,
            };
            let mut parts = rest.split(':');
            let first = parts.next().unwrap_or("").trim();
            let conicity: f64 = first.parse().map_err(|_| {
                bad(format!(
                    "the conicity `{first}` is not a number; give e.g. `cone:0.05` (a 1:20 cone)"
                ))
            })?;
            let mut flange_clearance = None;
            for part in parts {
                let (key, value) = part.split_once('=').ok_or_else(unknown)?;
                match key.trim() {
                    "flange-clearance-mm" => {
                        let mm: f64 = value.trim().parse().map_err(|_| {
                            bad(format!(
                                "flange-clearance-mm `{}` is not a number; give e.g. `flange-clearance-mm=8`",
                                value.trim()
                            ))
                        })?;
                        if !(mm.is_finite() && mm > 0.0 && mm <= 50.0) {
                            return Err(bad(format!(
                                "flange-clearance-mm = {mm} is out of range: give 0 < clearance ≤ 50 mm"
                            )));
                        }
                        flange_clearance = Some(mm * 1e-3);
                    }
                    other => {
                        return Err(bad(format!(
                            "unknown cone option `{other}`; the one option is `flange-clearance-mm=<mm>`"
                        )))
                    }
                }
            }
            if !(conicity.is_finite() && conicity > 0.0 && conicity <= 0.5) {
                return Err(bad(format!(
                    "the conicity {conicity} is out of range: give 0 < conicity ≤ 0.5 (1:20 is 0.05, 1:40 is 0.025)"
                )));
            }
            return Ok(ProfileSpec::Cone {
                conicity,
                flange_clearance,
            });
        }
        let path = PathBuf::from(token);
        if token.contains('/') || token.contains('\\') || token.contains('.') || path.exists() {
            return Ok(ProfileSpec::File(path));
        }
        Err(unknown())
    }
}

impl serde::Serialize for ProfileSpec {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(&self.to_string())
    }
}

impl<'de> serde::Deserialize<'de> for ProfileSpec {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let s = <String as serde::Deserialize>::deserialize(deserializer)?;
        s.parse().map_err(serde::de::Error::custom)
    }
}
