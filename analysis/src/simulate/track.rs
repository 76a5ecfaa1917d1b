//! Routes as a user writes them: a comma-separated spec string, a CSV file or a TOML file of
//! segments, with lengths, curves and superelevations in any of the unit table's length units,
//! resolved once to the runtime's SI [`Section`]s.
//!
//! # Spec string
//!
//! ```text
//! tangent:50ft,spiral:150ft,curve:10deg:600ft,spiral:150ft,tangent:50ft,superelevation:6in
//! ```
//!
//! * `tangent:LENGTH`, `spiral:LENGTH` — a spiral (clothoid: curvature linear in distance, with
//!   the superelevation ramped linearly) joins the values of its neighbours, so a spiral between
//!   a tangent and a curve is an entry, between a curve and a tangent an exit, and between two
//!   curves a compound or reverse transition.
//! * `curve:CURVE:LENGTH[:left|:right][:se=HEIGHT]` — `CURVE` is a US degree of curve (chord
//!   definition, `10deg`) or a radius (`R=175m`, `R175m`); curves turn right unless `left` is
//!   given; `se=` sets this curve's superelevation (rail height difference, outer rail raised).
//! * `superelevation:HEIGHT` — the superelevation of every curve without its own `se=` (anywhere
//!   in the list; default: the caller's, 6 in for `railcurve simulate`).
//!
//! Every length needs its unit (`50ft`, `15.24 m`, `600 ft`): a bare number is refused rather
//! than guessed. Whitespace around tokens is ignored.
//!
//! # Files
//!
//! CSV, one segment per line, `#` comments, header `kind,length,curve,direction,superelevation`
//! (the last three may be empty; a line `superelevation,6in` sets the default):
//!
//! ```text
//! kind,length,curve,direction,superelevation
//! tangent,50 ft,,,
//! spiral,150 ft,,,
//! curve,600 ft,10deg,left,4 in
//! ```
//!
//! TOML, the same fields:
//!
//! ```toml
//! superelevation = "6 in"
//! [[segment]]
//! kind = "tangent"
//! length = "50 ft"
//! [[segment]]
//! kind = "curve"
//! length = "600 ft"
//! curve = "R=175 m"
//! direction = "left"
//! ```

use crate::units::{parse_quantity, Dim};
use railcurve_runtime::track::geometry as tg;
use railcurve_runtime::track::route::Section;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One segment of a route, SI.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum Segment {
    /// Straight track.
    Tangent {
        /// Length, m.
        length_m: f64,
    },
    /// Transition between its neighbours' curvature and superelevation.
    Spiral {
        /// Length, m.
        length_m: f64,
    },
    /// Constant curve.
    Curve {
        /// Length, m.
        length_m: f64,
        /// Curvature, 1/m, signed (`> 0` turns right).
        curvature_per_m: f64,
        /// Superelevation as a rail height difference, m (outer rail raised); `None` takes
        /// [`TrackSpec::superelevation_m`].
        superelevation_m: Option<f64>,
    },
}

impl Segment {
    /// Length, m.
    pub fn length_m(&self) -> f64 {
        match *self {
            Segment::Tangent { length_m }
            | Segment::Spiral { length_m }
            | Segment::Curve { length_m, .. } => length_m,
        }
    }
}

/// A route of segments with the default superelevation of its curves.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrackSpec {
    /// Segments in travel order.
    pub segments: Vec<Segment>,
    /// Superelevation of curves that do not state their own, m; `None` leaves it to the caller
    /// ([`TrackSpec::sections`]).
    pub superelevation_m: Option<f64>,
}

/// A route spec that could not be read: where, and what to write instead.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("track {at}: {message}")]
pub struct TrackSpecError {
    /// Where: `item 3 (`curve:10:600ft`)`, `line 4, field `length``.
    pub at: String,
    /// What is wrong and the fix.
    pub message: String,
}

fn err(at: impl Into<String>, message: impl Into<String>) -> TrackSpecError {
    TrackSpecError {
        at: at.into(),
        message: message.into(),
    }
}

/// A length with its unit (`50ft`, `15.24 m`), positive and finite.
fn length(at: &str, what: &str, text: &str) -> Result<f64, TrackSpecError> {
    let t = text.trim();
    if t.is_empty() {
        return Err(err(
            at,
            format!("the {what} is missing: give it with a unit, `50ft` or `15 m`"),
        ));
    }
    if !t.chars().any(|c| c.is_ascii_alphabetic()) {
        return Err(err(
            at,
            format!("the {what} `{t}` has no unit: write `{t}ft` or `{t}m`"),
        ));
    }
    let v = parse_quantity(t, Some(Dim::LENGTH))
        .map_err(|e| err(at, format!("the {what} `{t}`: {e}")))?;
    if !(v.is_finite() && v > 0.0) {
        return Err(err(
            at,
            format!("the {what} `{t}` must be positive and finite"),
        ));
    }
    Ok(v)
}

/// A superelevation height (`6in`, `150mm`), non-negative and finite.
fn height(at: &str, text: &str) -> Result<f64, TrackSpecError> {
    let t = text.trim();
    if t.is_empty() || !t.chars().any(|c| c.is_ascii_alphabetic()) {
        return Err(err(
            at,
            format!("the superelevation `{t}` needs a unit: `6in` or `150mm`"),
        ));
    }
    let v = parse_quantity(t, Some(Dim::LENGTH))
        .map_err(|e| err(at, format!("the superelevation `{t}`: {e}")))?;
    if !(v.is_finite() && v >= 0.0) {
        return Err(err(
            at,
            format!("the superelevation `{t}` must be zero or positive (the outer rail is the raised one)"),
        ));
    }
    Ok(v)
}

/// A curve's magnitude: `10deg` (US degree of curve, chord definition) or `R=175m` / `R175m`
/// (radius), as a curvature in 1/m.
fn curvature(at: &str, text: &str) -> Result<f64, TrackSpecError> {
    let t = text.trim();
    let lower = t.to_ascii_lowercase();
    if let Some(d) = lower
        .strip_suffix("deg")
        .or_else(|| lower.strip_suffix('°'))
    {
        let d: f64 = d.trim().parse().map_err(|_| {
            err(
                at,
                format!("the degree of curve `{t}` is not a number followed by `deg`"),
            )
        })?;
        if !(d.is_finite() && d > 0.0 && d < 180.0) {
            return Err(err(
                at,
                format!("the degree of curve `{t}` must be above 0 and below 180 degrees"),
            ));
        }
        let r = tg::radius_from_degree(d, tg::DegreeDefinition::Chord)
            .map_err(|e| err(at, e.to_string()))?;
        return Ok(1.0 / r);
    }
    if let Some(r) = lower.strip_prefix("r=").or_else(|| lower.strip_prefix('r')) {
        let r = length(at, "curve radius", &t[t.len() - r.len()..])?;
        return Ok(1.0 / r);
    }
    Err(err(
        at,
        format!("`{t}` is not a curve: give a degree of curve (`10deg`) or a radius (`R=175m`)"),
    ))
}

fn direction(at: &str, text: &str) -> Result<f64, TrackSpecError> {
    match text.trim().to_ascii_lowercase().as_str() {
        "" | "right" => Ok(1.0),
        "left" => Ok(-1.0),
        other => Err(err(
            at,
            format!("the direction `{other}` is neither `left` nor `right`"),
        )),
    }
}

/// A curve segment from its fields as text.
fn curve_segment(
    at: &str,
    length_text: &str,
    curve_text: &str,
    direction_text: &str,
    se_text: Option<&str>,
) -> Result<Segment, TrackSpecError> {
    let k = curvature(at, curve_text)? * direction(at, direction_text)?;
    Ok(Segment::Curve {
        length_m: length(at, "curve length", length_text)?,
        curvature_per_m: k,
        superelevation_m: se_text.map(|s| height(at, s)).transpose()?,
    })
}

fn plain_segment(at: &str, kind: &str, length_text: &str) -> Result<Segment, TrackSpecError> {
    let l = length(at, &format!("{kind} length"), length_text)?;
    Ok(if kind == "tangent" {
        Segment::Tangent { length_m: l }
    } else {
        Segment::Spiral { length_m: l }
    })
}

const KINDS: &str = "`tangent:LENGTH`, `spiral:LENGTH`, `curve:CURVE:LENGTH[:left|:right][:se=HEIGHT]` or `superelevation:HEIGHT`";

impl TrackSpec {
    /// Parse a spec string (module docs).
    pub fn parse(spec: &str) -> Result<Self, TrackSpecError> {
        let mut out = TrackSpec {
            segments: Vec::new(),
            superelevation_m: None,
        };
        if spec.trim().is_empty() {
            return Err(err(
                "spec",
                format!("is empty: give segments such as {KINDS}"),
            ));
        }
        for (i, item) in spec.split(',').enumerate() {
            let item = item.trim();
            let at = format!("item {} (`{item}`)", i + 1);
            let parts: Vec<&str> = item.split(':').map(str::trim).collect();
            match parts[0].to_ascii_lowercase().as_str() {
                k @ ("tangent" | "spiral") => {
                    if parts.len() != 2 {
                        return Err(err(&at, format!("write `{k}:LENGTH`, e.g. `{k}:150ft`")));
                    }
                    out.segments.push(plain_segment(&at, k, parts[1])?);
                }
                "curve" => {
                    if parts.len() < 3 {
                        return Err(err(
                            &at,
                            "write `curve:CURVE:LENGTH[:left|:right][:se=HEIGHT]`, e.g. `curve:10deg:600ft`",
                        ));
                    }
                    let (mut dir, mut se) = ("", None);
                    for opt in &parts[3..] {
                        let lower = opt.to_ascii_lowercase();
                        if lower == "left" || lower == "right" {
                            dir = opt;
                        } else if let Some(h) = lower
                            .strip_prefix("se=")
                            .or_else(|| lower.strip_prefix("superelevation="))
                        {
                            se = Some(&opt[opt.len() - h.len()..]);
                        } else {
                            return Err(err(
                                &at,
                                format!("unknown curve option `{opt}`: use `left`, `right` or `se=HEIGHT`"),
                            ));
                        }
                    }
                    out.segments
                        .push(curve_segment(&at, parts[2], parts[1], dir, se)?);
                }
                "superelevation" | "se" => {
                    if parts.len() != 2 {
                        return Err(err(
                            &at,
                            "write `superelevation:HEIGHT`, e.g. `superelevation:6in`",
                        ));
                    }
                    out.superelevation_m = Some(height(&at, parts[1])?);
                }
                "" => return Err(err(&at, "is empty (two commas in a row?)")),
                other => {
                    return Err(err(
                        &at,
                        format!("unknown segment kind `{other}`: use {KINDS}"),
                    ))
                }
            }
        }
        out.check()?;
        Ok(out)
    }

    /// Read a CSV (`.csv`) or TOML (`.toml`) file of segments (module docs).
    pub fn from_file(path: &Path) -> Result<Self, TrackSpecError> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| err(format!("file {name}"), format!("cannot be read: {e}")))?;
        match path.extension().and_then(|e| e.to_str()) {
            Some(e) if e.eq_ignore_ascii_case("toml") => Self::from_toml(&text, &name),
            Some(e) if e.eq_ignore_ascii_case("csv") => Self::from_csv(&text, &name),
            _ => Err(err(
                format!("file {name}"),
                "has neither a `.csv` nor a `.toml` extension: name it after its format",
            )),
        }
    }

    /// Parse CSV text (`name` for messages).
    pub fn from_csv(text: &str, name: &str) -> Result<Self, TrackSpecError> {
        let mut out = TrackSpec {
            segments: Vec::new(),
            superelevation_m: None,
        };
        let mut header: Option<Vec<String>> = None;
        for (ln, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let fields: Vec<&str> = line
                .split(',')
                .map(|f| f.trim().trim_matches('"'))
                .collect();
            let Some(h) = &header else {
                let h: Vec<String> = fields.iter().map(|f| f.to_ascii_lowercase()).collect();
                for need in ["kind", "length"] {
                    if !h.iter().any(|f| f == need) {
                        return Err(err(
                            format!("{name}, line {}", ln + 1),
                            format!("the header has no `{need}` column: the header is `kind,length,curve,direction,superelevation`"),
                        ));
                    }
                }
                if let Some(bad) = h.iter().find(|f| {
                    !["kind", "length", "curve", "direction", "superelevation"]
                        .contains(&f.as_str())
                }) {
                    return Err(err(
                        format!("{name}, line {}", ln + 1),
                        format!("unknown column `{bad}`: the columns are kind, length, curve, direction, superelevation"),
                    ));
                }
                header = Some(h);
                continue;
            };
            let get = |col: &str| -> &str {
                h.iter()
                    .position(|c| c == col)
                    .and_then(|i| fields.get(i).copied())
                    .unwrap_or("")
            };
            let at = format!("{name}, line {}", ln + 1);
            let kind = get("kind").to_ascii_lowercase();
            match kind.as_str() {
                "tangent" | "spiral" => {
                    out.segments.push(plain_segment(&at, &kind, get("length"))?)
                }
                "curve" => {
                    let se = get("superelevation");
                    out.segments.push(curve_segment(
                        &at,
                        get("length"),
                        get("curve"),
                        get("direction"),
                        (!se.is_empty()).then_some(se),
                    )?)
                }
                "superelevation" => {
                    // `superelevation,6in`: the default, in the second field.
                    let v = fields.get(1).copied().unwrap_or("");
                    out.superelevation_m = Some(height(&at, v)?);
                }
                other => {
                    return Err(err(
                        at,
                        format!(
                            "unknown kind `{other}`: use tangent, spiral, curve or superelevation"
                        ),
                    ))
                }
            }
        }
        if header.is_none() {
            return Err(err(
                name,
                "has no header line `kind,length,curve,direction,superelevation`",
            ));
        }
        out.check()?;
        Ok(out)
    }

    /// Parse TOML text (`name` for messages).
    pub fn from_toml(text: &str, name: &str) -> Result<Self, TrackSpecError> {
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct File {
            superelevation: Option<String>,
            #[serde(default)]
            segment: Vec<Seg>,
        }
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct Seg {
            kind: String,
            length: String,
            curve: Option<String>,
            direction: Option<String>,
            superelevation: Option<String>,
        }
        let f: File = toml::from_str(text).map_err(|e| err(name, e.message().to_string()))?;
        let mut out = TrackSpec {
            segments: Vec::new(),
            superelevation_m: f
                .superelevation
                .as_deref()
                .map(|s| height(&format!("{name}, `superelevation`"), s))
                .transpose()?,
        };
        for (i, s) in f.segment.iter().enumerate() {
            let at = format!("{name}, segment {}", i + 1);
            let kind = s.kind.to_ascii_lowercase();
            match kind.as_str() {
                "tangent" | "spiral" => out.segments.push(plain_segment(&at, &kind, &s.length)?),
                "curve" => out.segments.push(curve_segment(
                    &at,
                    &s.length,
                    s.curve.as_deref().unwrap_or(""),
                    s.direction.as_deref().unwrap_or(""),
                    s.superelevation.as_deref(),
                )?),
                other => {
                    return Err(err(
                        at,
                        format!("unknown kind `{other}`: use tangent, spiral or curve"),
                    ))
                }
            }
        }
        out.check()?;
        Ok(out)
    }

    /// Route-level checks: at least one segment, no two spirals in a row.
    fn check(&self) -> Result<(), TrackSpecError> {
        if self.segments.is_empty() {
            return Err(err(
                "spec",
                format!("has no segments: give at least one of {KINDS}"),
            ));
        }
        for (i, w) in self.segments.windows(2).enumerate() {
            if matches!(w, [Segment::Spiral { .. }, Segment::Spiral { .. }]) {
                return Err(err(
                    format!("segments {} and {}", i + 1, i + 2),
                    "are both spirals: the curvature between them is undefined; put a curve or tangent between them",
                ));
            }
        }
        Ok(())
    }

    /// Total length, m.
    pub fn length_m(&self) -> f64 {
        self.segments.iter().map(Segment::length_m).sum()
    }

    /// The runtime's sections: each curve's superelevation (its own, else this spec's, else
    /// `default_superelevation_m`) as an angle over `rail_spacing_m`, raised on the outer rail
    /// (signed like the curvature).
    pub fn sections(
        &self,
        default_superelevation_m: f64,
        rail_spacing_m: f64,
    ) -> Result<Vec<Section>, TrackSpecError> {
        self.segments
            .iter()
            .enumerate()
            .map(|(i, s)| {
                Ok(match *s {
                    Segment::Tangent { length_m } => Section::Tangent { length: length_m },
                    Segment::Spiral { length_m } => Section::Spiral { length: length_m },
                    Segment::Curve {
                        length_m,
                        curvature_per_m,
                        superelevation_m,
                    } => {
                        let h = superelevation_m
                            .or(self.superelevation_m)
                            .unwrap_or(default_superelevation_m);
                        let cant = tg::superelevation_from_height(h, rail_spacing_m)
                            .map_err(|e| err(format!("segment {}", i + 1), e.to_string()))?;
                        Section::Curve {
                            length: length_m,
                            curvature: curvature_per_m,
                            cant: cant * curvature_per_m.signum(),
                        }
                    }
                })
            })
            .collect()
    }
}

/// A route in words, SI with the degree of curve: `tangent 10 m, spiral 45.7 m, 10.00° right
/// curve (R 174.6 m, cant 0.102 rad) 60 m`.
pub fn describe(sections: &[Section]) -> String {
    // Lengths to the millimetre, without trailing zeros.
    let m = |x: f64| {
        let t = format!("{x:.3}");
        let t = t.trim_end_matches('0').trim_end_matches('.');
        format!("{t} m")
    };
    sections
        .iter()
        .map(|s| match *s {
            Section::Tangent { length } => format!("tangent {}", m(length)),
            Section::Spiral { length } => format!("spiral {}", m(length)),
            Section::Curve {
                length,
                curvature,
                cant,
            } => {
                let r = 1.0 / curvature.abs();
                let deg = tg::degree_from_radius(r, tg::DegreeDefinition::Chord)
                    .map(|d| format!("{d:.2}° "))
                    .unwrap_or_default();
                let dir = if curvature >= 0.0 { "right" } else { "left" };
                format!(
                    "{deg}{dir} curve (R {r:.1} m, cant {:.4} rad) {}",
                    cant.abs(),
                    m(length)
                )
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

impl std::str::FromStr for TrackSpec {
    type Err = TrackSpecError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::parse(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::{M_PER_FT, M_PER_IN};

    /// The issue's example route: lengths in feet converted exactly, the 10° curve's radius is
    /// the chord definition's 573.69 ft (R = 50 ft / sin 5°), superelevation applied to the
    /// curve only and signed with it.
    #[test]
    fn the_example_route_resolves_to_si_sections() {
        let t = TrackSpec::parse("tangent:50ft,spiral:150ft,curve:10deg:600ft,spiral:150ft,tangent:50ft,superelevation:6in").unwrap();
        assert_eq!(t.segments.len(), 5);
        assert!((t.length_m() - 1000.0 * M_PER_FT).abs() < 1e-9);
        let s = t.sections(0.0, 1.5).unwrap();
        let Section::Curve {
            length,
            curvature,
            cant,
        } = s[2]
        else {
            panic!("{s:?}")
        };
        assert!((length - 600.0 * M_PER_FT).abs() < 1e-12);
        let r = 50.0 / (5.0f64.to_radians()).sin() * M_PER_FT;
        assert!((1.0 / curvature - r).abs() < 1e-9, "{}", 1.0 / curvature);
        assert!((cant - (6.0 * M_PER_IN / 1.5).asin()).abs() < 1e-12);
        // A left-hand curve by radius with its own superelevation: negative curvature and cant.
        let t = TrackSpec::parse("tangent:10 m, curve:R=175m:50m:left:se=100mm").unwrap();
        let s = t.sections(6.0 * M_PER_IN, 1.5).unwrap();
        let Section::Curve {
            curvature, cant, ..
        } = s[1]
        else {
            panic!()
        };
        assert!((curvature + 1.0 / 175.0).abs() < 1e-15);
        assert!((cant + (0.1f64 / 1.5).asin()).abs() < 1e-15);
    }

    /// The three forms give the same route.
    #[test]
    fn string_csv_and_toml_agree() {
        let a = TrackSpec::parse(
            "tangent:50ft,spiral:150ft,curve:10deg:600ft:left:se=4in,superelevation:6in",
        )
        .unwrap();
        let b = TrackSpec::from_csv(
            "# a comment\nkind,length,curve,direction,superelevation\ntangent,50 ft,,,\nspiral,150 ft,,,\ncurve,600 ft,10deg,left,4 in\nsuperelevation,6 in\n",
            "t.csv",
        )
        .unwrap();
        let c = TrackSpec::from_toml(
            "superelevation = \"6 in\"\n[[segment]]\nkind = \"tangent\"\nlength = \"50 ft\"\n[[segment]]\nkind = \"spiral\"\nlength = \"150 ft\"\n[[segment]]\nkind = \"curve\"\nlength = \"600 ft\"\ncurve = \"10deg\"\ndirection = \"left\"\nsuperelevation = \"4 in\"\n",
            "t.toml",
        )
        .unwrap();
        assert_eq!(a, b);
        assert_eq!(a, c);
    }

    /// Bad specs name the item and say what to write.
    #[test]
    fn bad_specs_name_the_item_and_the_fix() {
        for (spec, needle) in [
            ("", "empty"),
            ("tangent:50", "has no unit: write `50ft`"),
            ("tangent:-5m", "positive"),
            ("curve:10:600ft", "not a curve"),
            ("curve:10deg", "write `curve:CURVE:LENGTH"),
            ("curve:10deg:600ft:up", "unknown curve option `up`"),
            ("curve:200deg:10m", "below 180"),
            ("tangent:5m,,spiral:5m", "item 2"),
            ("bend:5m", "unknown segment kind `bend`"),
            ("spiral:5m,spiral:5m", "both spirals"),
            ("tangent:5kg", "tangent length `5kg`"),
            ("superelevation:-2in", "zero or positive"),
        ] {
            let e = TrackSpec::parse(spec).unwrap_err().to_string();
            assert!(e.contains(needle), "{spec}: {e}");
        }
        let e = TrackSpec::from_csv("kind,len\n", "t.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("no `length` column"), "{e}");
        let e = TrackSpec::from_toml(
            "[[segment]]\nkind = \"curve\"\nlength = \"5 m\"\nradius = \"1 m\"\n",
            "t.toml",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("radius"), "{e}");
    }
}
