//! Import conventions of profile files, and the checks that warn when a profile is evidently
//! in another convention than the one it was read in.
//!
//! # Conventions
//!
//! railcurve's own convention is fixed in [`super`]: a **wheel** has `y` from the taping line
//! toward the flange back and `z` the radius increment (the flange at `y ≈ +30…+70 mm`,
//! `z > 0`); a **rail** has `y` from its reference point toward the gauge side and `z` up.
//! A plain-text file in another convention is converted once, when it is read, by the four
//! switches of a [`PairImport`] — `y → −y` ([`ImportOptions::mirror_y`]) and `z → −z`
//! ([`ImportOptions::flip_z`]) for each body — which a [`ProfileConvention`] names:
//!
//! | convention | wheel file | rail file | switches |
//! |---|---|---|---|
//! | `railcurve` | `y` toward the flange back, `z` radius increment | `y` toward the gauge side, `z` up | none |
//! | `en15302` (alias `uic519`) | `y` toward the field side, `z` up (the flange at `z < 0`) | `y` toward the field side (gauge side at `−y`), `z` up | wheel: mirror `y`, flip `z`; rail: mirror `y` |
//!
//! The `en15302` convention is the one of the EN 15302 / UIC 519 reference data sets as
//! railcurve reads them: both bodies drawn in the track's cross-section with `z` up and `y`
//! positive away from the track centre. SIMPACK `.prw`/`.prr` files carry their frame in their
//! header and are never converted by these switches.
//!
//! # Checks
//!
//! [`check_convention`] looks at a profile *after* conversion and reports, as
//! [`ConventionWarning`]s, shapes that railcurve's convention rules out: a wheel whose flange
//! lies at negative `y` or points to negative `z`, a rail whose crown is a minimum (upside down)
//! or whose gauge face lies at negative `y`, and a wheel given as a rail or a rail as a wheel.
//! They are warnings, not errors — a worn or unusual profile may trip them — and each names the
//! switch that would fix it. The thresholds:
//!
//! * a **flange** is an extreme of `z` at least [`FLANGE_MIN_HEIGHT`] (15 mm) from the tread
//!   level at the taping line, in the outer quarter of the profile's lateral range (EN 13715
//!   flange heights are 26–36 mm; AAR flanges about 25 mm);
//! * a **rail crown** is an extreme in the middle half of the range with both ends at least
//!   [`HEAD_MIN_DROP`] (8 mm) below (above, upside down) it;
//! * a rail's **gauge face is at −y** when only the −y side falls 14 mm below the top, or when
//!   both do and the head leans toward −y (its middle at that depth more than 3 mm from the
//!   top on the −y side: an inclined rail leans toward its gauge side). A symmetric upright
//!   head mirrored is the same head, and gives no warning.

use super::{ImportOptions, Profile, ProfileKind};
use std::fmt;
use std::str::FromStr;

/// Smallest flange height the checks recognise, m (half the EN 13715 minimum of about 28 mm
/// for S1002, so that worn and AAR flanges count).
pub const FLANGE_MIN_HEIGHT: f64 = 0.015;

/// Smallest drop from a rail crown to the ends of the profile that the checks recognise as a
/// rail head, m (the UIC60 benchmark drops 38.5 mm on the gauge side and 15 mm on the field
/// side; a worn head profile at least this much).
pub const HEAD_MIN_DROP: f64 = 0.008;

/// A named import convention (module docs). Parsed from `railcurve`, `en15302` or `uic519`
/// (any case; `en-15302`, `uic-519` too).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ProfileConvention {
    /// railcurve's own convention: no conversion.
    #[default]
    Railcurve,
    /// EN 15302 / UIC 519 reference data: wheel `y` toward the field side and `z` up, rail
    /// gauge side at `−y` and `z` up.
    En15302,
}

/// The names [`ProfileConvention`] parses from, for messages.
pub const CONVENTION_NAMES: &str = "railcurve (the default: wheel y toward the flange back, z radius increment; rail y toward the gauge side, z up), en15302 or uic519 (wheel y toward the field side, z up; rail gauge side at -y, z up)";

impl ProfileConvention {
    /// Every convention.
    pub const ALL: [ProfileConvention; 2] =
        [ProfileConvention::Railcurve, ProfileConvention::En15302];

    /// The switches of this convention.
    pub fn import(self) -> PairImport {
        match self {
            ProfileConvention::Railcurve => PairImport::default(),
            ProfileConvention::En15302 => PairImport {
                wheel: ImportOptions {
                    mirror_y: true,
                    flip_z: true,
                },
                rail: ImportOptions {
                    mirror_y: true,
                    flip_z: false,
                },
            },
        }
    }
}

impl fmt::Display for ProfileConvention {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            ProfileConvention::Railcurve => "railcurve",
            ProfileConvention::En15302 => "en15302",
        })
    }
}

/// A name that is no [`ProfileConvention`]; the message lists the names.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown profile convention `{name}`; the conventions are {CONVENTION_NAMES}")]
pub struct UnknownConvention {
    /// The name as given.
    pub name: String,
}

impl FromStr for ProfileConvention {
    type Err = UnknownConvention;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "railcurve" => Ok(ProfileConvention::Railcurve),
            "en15302" | "en-15302" | "uic519" | "uic-519" => Ok(ProfileConvention::En15302),
            _ => Err(UnknownConvention {
                name: s.trim().to_string(),
            }),
        }
    }
}

/// The import switches of a wheel/rail pair: applied once, when a plain-text profile file is
/// read ([`super::ProfileSpec::build_with`]).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(default)]
pub struct PairImport {
    /// Switches of the wheel file.
    pub wheel: ImportOptions,
    /// Switches of the rail file.
    pub rail: ImportOptions,
}

impl PairImport {
    /// The switches of the profile of `kind`.
    pub fn of(&self, kind: ProfileKind) -> ImportOptions {
        match kind {
            ProfileKind::Wheel => self.wheel,
            ProfileKind::Rail => self.rail,
        }
    }

    /// `true` when no switch is set (railcurve's convention).
    pub fn is_identity(&self) -> bool {
        *self == Self::default()
    }

    /// The switches as `wheel_mirror_y`-style names, for reports (empty for none).
    pub fn names(&self) -> Vec<&'static str> {
        let mut v = Vec::new();
        for (on, name) in [
            (self.wheel.mirror_y, "wheel_mirror_y"),
            (self.wheel.flip_z, "wheel_flip_z"),
            (self.rail.mirror_y, "rail_mirror_y"),
            (self.rail.flip_z, "rail_flip_z"),
        ] {
            if on {
                v.push(name);
            }
        }
        v
    }
}

/// A profile that is evidently not in railcurve's convention (module docs). `fix` of each
/// variant is the switch that would convert it; its `Display` is the whole message.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ConventionWarning {
    /// A wheel whose flange lies at negative `y` (the file's `y` runs toward the field side).
    WheelFlangeOnFieldSide {
        /// Profile label.
        profile: String,
        /// Lateral position of the flange tip, m (as read).
        flange_y: f64,
    },
    /// A wheel whose flange points to negative `z` (the file's `z` is up, not the radius
    /// increment).
    WheelFlangeDown {
        /// Profile label.
        profile: String,
        /// Height of the flange tip relative to the taping line, m (negative).
        flange_z: f64,
        /// Lateral position of the flange tip, m.
        flange_y: f64,
    },
    /// A wheel profile that has the shape of a rail head.
    WheelLooksLikeRail {
        /// Profile label.
        profile: String,
    },
    /// A rail whose head is a minimum of `z`: the file's `z` points down.
    RailUpsideDown {
        /// Profile label.
        profile: String,
    },
    /// A rail whose gauge face (the side reaching 14 mm below the top) lies at negative `y`.
    RailGaugeSideNegative {
        /// Profile label.
        profile: String,
    },
    /// A rail profile that has the shape of a wheel (a flange rising at one end).
    RailLooksLikeWheel {
        /// Profile label.
        profile: String,
    },
}

impl ConventionWarning {
    /// The switch (deck key; the command-line flag is the same with dashes) that would fix
    /// it, or `None` where the fix is another profile.
    pub fn fix(&self) -> Option<&'static str> {
        match self {
            ConventionWarning::WheelFlangeOnFieldSide { .. } => Some("wheel_mirror_y"),
            ConventionWarning::WheelFlangeDown { flange_y, .. } if *flange_y < 0.0 => {
                Some("wheel_mirror_y and wheel_flip_z (or profile_convention = en15302)")
            }
            ConventionWarning::WheelFlangeDown { .. } => Some("wheel_flip_z"),
            ConventionWarning::RailUpsideDown { .. } => Some("rail_flip_z"),
            ConventionWarning::RailGaugeSideNegative { .. } => Some("rail_mirror_y"),
            ConventionWarning::WheelLooksLikeRail { .. }
            | ConventionWarning::RailLooksLikeWheel { .. } => None,
        }
    }

    /// The label of the profile.
    pub fn profile(&self) -> &str {
        match self {
            ConventionWarning::WheelFlangeOnFieldSide { profile, .. }
            | ConventionWarning::WheelFlangeDown { profile, .. }
            | ConventionWarning::WheelLooksLikeRail { profile }
            | ConventionWarning::RailUpsideDown { profile }
            | ConventionWarning::RailGaugeSideNegative { profile }
            | ConventionWarning::RailLooksLikeWheel { profile } => profile,
        }
    }
}

impl fmt::Display for ConventionWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let flag = |k: &str| format!("`--{}` (deck key `{k}`)", k.replace('_', "-"));
        match self {
            ConventionWarning::WheelFlangeOnFieldSide { profile, flange_y } => write!(
                f,
                "wheel profile `{profile}` has its flange at y = {:.1} mm, on the field side: railcurve's wheel y runs toward the flange back, so the file's y evidently runs toward the field side; read it with {}",
                flange_y * 1e3,
                flag("wheel_mirror_y")
            ),
            ConventionWarning::WheelFlangeDown {
                profile,
                flange_z,
                flange_y,
            } => {
                write!(
                    f,
                    "wheel profile `{profile}` has its flange pointing to z = {:.1} mm (at y = {:.1} mm): railcurve's wheel z is the radius increment, so the file's z evidently points up; read it with ",
                    flange_z * 1e3,
                    flange_y * 1e3
                )?;
                if *flange_y < 0.0 {
                    write!(
                        f,
                        "{} and {} (or `--profile-convention en15302`)",
                        flag("wheel_mirror_y"),
                        flag("wheel_flip_z")
                    )
                } else {
                    f.write_str(&flag("wheel_flip_z"))
                }
            }
            ConventionWarning::WheelLooksLikeRail { profile } => write!(
                f,
                "wheel profile `{profile}` has the shape of a rail head (a crown with both sides falling away): is a rail profile given as the wheel?"
            ),
            ConventionWarning::RailUpsideDown { profile } => write!(
                f,
                "rail profile `{profile}` is upside down (its head is a minimum of z; railcurve's rail z is up): read it with {}",
                flag("rail_flip_z")
            ),
            ConventionWarning::RailGaugeSideNegative { profile } => write!(
                f,
                "rail profile `{profile}` reaches 14 mm below its top only at negative y, so its gauge face evidently lies at -y (railcurve's rail y runs toward the gauge side): read it with {}",
                flag("rail_mirror_y")
            ),
            ConventionWarning::RailLooksLikeWheel { profile } => write!(
                f,
                "rail profile `{profile}` has the shape of a wheel (a flange rising at one end, no crown): is a wheel profile given as the rail?"
            ),
        }
    }
}

/// Shape features of a curve profile used by the checks: knots, the lateral range and the
/// extremes of `z`.
struct Features {
    pts: Vec<(f64, f64)>,
    y_lo: f64,
    y_hi: f64,
    max: (f64, f64),
    min: (f64, f64),
}

impl Features {
    fn of(p: &Profile) -> Option<Self> {
        p.spline()?;
        let pts = p.points();
        let (y_lo, y_hi) = p.y_range();
        if y_hi <= y_lo || y_hi.is_nan() || y_lo.is_nan() {
            return None;
        }
        let max = pts.iter().copied().fold(
            (0.0, f64::NEG_INFINITY),
            |b, q| {
                if q.1 > b.1 {
                    q
                } else {
                    b
                }
            },
        );
        let min = pts
            .iter()
            .copied()
            .fold((0.0, f64::INFINITY), |b, q| if q.1 < b.1 { q } else { b });
        Some(Self {
            pts,
            y_lo,
            y_hi,
            max,
            min,
        })
    }

    /// Position of `y` in the lateral range, 0 at the low end, 1 at the high end.
    fn fraction(&self, y: f64) -> f64 {
        (y - self.y_lo) / (self.y_hi - self.y_lo)
    }

    fn z_ends(&self) -> (f64, f64) {
        let first = self.pts.first().map_or(0.0, |p| p.1);
        let last = self.pts.last().map_or(0.0, |p| p.1);
        (first, last)
    }

    /// `true` for a crown: an extreme of `sign · z` in the middle half of the range with both
    /// ends at least [`HEAD_MIN_DROP`] beyond it.
    fn crown(&self, sign: f64) -> bool {
        let (y, z) = if sign > 0.0 { self.max } else { self.min };
        let (a, b) = self.z_ends();
        let f = self.fraction(y);
        (0.25..=0.75).contains(&f)
            && sign * (z - a) >= HEAD_MIN_DROP
            && sign * (z - b) >= HEAD_MIN_DROP
    }

    /// The tread level: `z` at `y = 0` where the profile covers it, else the median knot.
    fn tread_level(&self) -> f64 {
        if (self.y_lo..=self.y_hi).contains(&0.0) {
            // Nearest knot to y = 0 (the knots are dense; no spline needed for a threshold).
            self.pts
                .iter()
                .min_by(|a, b| a.0.abs().total_cmp(&b.0.abs()))
                .map_or(0.0, |p| p.1)
        } else {
            let mut z: Vec<f64> = self.pts.iter().map(|p| p.1).collect();
            z.sort_by(f64::total_cmp);
            z[z.len() / 2]
        }
    }

    /// The flange: an extreme of `z` at least [`FLANGE_MIN_HEIGHT`] from the tread level in the
    /// outer quarter of the range, as `(y, z − tread level)`; the larger one if both qualify.
    fn flange(&self) -> Option<(f64, f64)> {
        let level = self.tread_level();
        let outer = |y: f64| {
            let f = self.fraction(y);
            !(0.25..=0.75).contains(&f)
        };
        [self.max, self.min]
            .into_iter()
            .map(|(y, z)| (y, z - level))
            .filter(|&(y, dz)| dz.abs() >= FLANGE_MIN_HEIGHT && outer(y))
            .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
    }

    /// Where the profile first falls `depth` below its highest point on the side `sign` of it
    /// (linear between knots; a threshold, not the gauge point), `None` if it never does.
    fn below_top(&self, depth: f64, sign: f64) -> Option<f64> {
        let level = self.max.1 - depth;
        let i_top = self.pts.iter().position(|p| *p == self.max)?;
        let walk: Box<dyn Iterator<Item = usize>> = if sign > 0.0 {
            Box::new(i_top..self.pts.len())
        } else {
            Box::new((0..=i_top).rev())
        };
        let mut prev = self.max;
        for i in walk {
            let q = self.pts[i];
            if q.1 <= level {
                let t = (prev.1 - level) / (prev.1 - q.1);
                return Some(prev.0 + t * (q.0 - prev.0));
            }
            prev = q;
        }
        None
    }
}

/// Depth below the top at which railcurve measures the gauge by default, m (EN 15302, UIC 519).
const GAUGE_DEPTH: f64 = 0.014;

/// Lateral offset of the head's middle (at the gauge depth) from its highest point beyond which
/// a rail head counts as leaning, m. An inclined rail leans toward its gauge side by about
/// `R sin α` (7.5 mm for the R300 crown at 1:40; 6.9 mm measured on the benchmark UIC60); an
/// upright one hardly at all.
const LEAN_MIN: f64 = 0.003;

/// The convention warnings of a profile as railcurve will use it (module docs); empty for a
/// profile that looks right, and always for a knife edge.
pub fn check_convention(p: &Profile) -> Vec<ConventionWarning> {
    let Some(f) = Features::of(p) else {
        return Vec::new();
    };
    let profile = p.label().to_string();
    let mut out = Vec::new();
    match p.kind() {
        ProfileKind::Wheel => {
            if f.crown(1.0) || f.crown(-1.0) {
                out.push(ConventionWarning::WheelLooksLikeRail { profile });
            } else if let Some((y, dz)) = f.flange() {
                if dz < 0.0 {
                    out.push(ConventionWarning::WheelFlangeDown {
                        profile,
                        flange_z: dz,
                        flange_y: y,
                    });
                } else if y < 0.0 {
                    out.push(ConventionWarning::WheelFlangeOnFieldSide {
                        profile,
                        flange_y: y,
                    });
                }
            }
        }
        ProfileKind::Rail => {
            if f.crown(1.0) {
                let mirrored = match (
                    f.below_top(GAUGE_DEPTH, -1.0),
                    f.below_top(GAUGE_DEPTH, 1.0),
                ) {
                    // Only the -y side reaches the gauge-point depth: the gauge face is there.
                    (Some(_), None) => true,
                    // Both do: a head leaning toward -y (its middle at the gauge depth more
                    // than LEAN_MIN beyond the top on the -y side) is an inclined rail mirrored.
                    (Some(a), Some(b)) => 0.5 * (a + b) - f.max.0 < -LEAN_MIN,
                    _ => false,
                };
                if mirrored {
                    out.push(ConventionWarning::RailGaugeSideNegative { profile });
                }
            } else if f.crown(-1.0) {
                out.push(ConventionWarning::RailUpsideDown { profile });
            } else if f.flange().is_some() {
                out.push(ConventionWarning::RailLooksLikeWheel { profile });
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::{read_text, shapes, ProfileError};
    use super::*;

    /// A map of profile points, as another tool's convention would write them.
    type PointMap = fn((f64, f64)) -> (f64, f64);

    /// Every built-in curve profile, with the kind it is.
    fn built_ins() -> Vec<Profile> {
        vec![
            shapes::s1002(),
            shapes::s1002_benchmark(),
            shapes::aar_1in20(),
            shapes::heumann(),
            shapes::cone(0.05, None).expect("cone"),
            shapes::cone(0.05, Some(0.008)).expect("flanged cone"),
            shapes::uic60(),
            shapes::worn_aar_rail(),
        ]
    }

    /// The profile's knots as a plain-text file in mm, each point mapped by `f` first.
    fn text_of(p: &Profile, f: impl Fn((f64, f64)) -> (f64, f64)) -> String {
        p.points()
            .into_iter()
            .map(f)
            .map(|(y, z)| format!("{} {}\n", y * 1e3, z * 1e3))
            .collect()
    }

    fn read_as(
        p: &Profile,
        kind: ProfileKind,
        f: impl Fn((f64, f64)) -> (f64, f64),
        import: ImportOptions,
    ) -> Result<Profile, ProfileError> {
        read_text(&text_of(p, f), p.label(), kind, import)
    }

    fn kinds(w: &[ConventionWarning]) -> Vec<String> {
        w.iter()
            .map(|w| {
                serde_json::to_value(w).expect("serialisable")["kind"]
                    .as_str()
                    .expect("tagged")
                    .to_string()
            })
            .collect()
    }

    /// The built-in profiles are in railcurve's convention, so the checks are silent on them:
    /// a check that fires on S1002 or UIC60 would cry wolf on every run.
    #[test]
    fn built_in_profiles_raise_no_convention_warning() {
        for p in built_ins() {
            let w = check_convention(&p);
            assert!(w.is_empty(), "{}: {w:?}", p.label());
        }
        assert!(check_convention(&shapes::knife_edge()).is_empty());
    }

    /// Mirrored and flipped copies of the built-in wheels, written to text as another tool
    /// would, are recognised and the warning names the switch that fixes them; read with that
    /// switch they are silent again and have the original knots.
    #[test]
    fn mirrored_or_flipped_wheels_are_recognised_and_the_fix_works() {
        for p in [
            shapes::s1002(),
            shapes::s1002_benchmark(),
            shapes::aar_1in20(),
            shapes::heumann(),
        ] {
            let none = ImportOptions::default();
            let cases: [(PointMap, &str, ImportOptions); 3] = [
                (
                    |(y, z)| (-y, z),
                    "wheel_flange_on_field_side",
                    ImportOptions {
                        mirror_y: true,
                        flip_z: false,
                    },
                ),
                (
                    |(y, z)| (y, -z),
                    "wheel_flange_down",
                    ImportOptions {
                        mirror_y: false,
                        flip_z: true,
                    },
                ),
                (
                    |(y, z)| (-y, -z),
                    "wheel_flange_down",
                    ProfileConvention::En15302.import().wheel,
                ),
            ];
            for (map, expected, fix) in cases {
                let read = read_as(&p, ProfileKind::Wheel, map, none).expect("readable");
                let w = check_convention(&read);
                assert_eq!(kinds(&w), [expected], "{}", p.label());
                let message = w[0].to_string();
                for switch in [
                    ("--wheel-mirror-y", fix.mirror_y),
                    ("--wheel-flip-z", fix.flip_z),
                ] {
                    assert_eq!(message.contains(switch.0), switch.1, "{message}");
                }
                let fixed = read_as(&p, ProfileKind::Wheel, map, fix).expect("readable");
                assert!(check_convention(&fixed).is_empty(), "{}", p.label());
                for (a, b) in fixed.points().iter().zip(p.points()) {
                    assert!((a.0 - b.0).abs() < 1e-15 && (a.1 - b.1).abs() < 1e-15);
                }
            }
        }
    }

    /// A rail upside down (its crown a minimum) or mirrored (its gauge face at −y) is
    /// recognised; the EN 15302 rail switch (mirror `y`) restores the benchmark UIC60.
    #[test]
    fn upside_down_or_mirrored_rails_are_recognised() {
        let none = ImportOptions::default();
        for p in [shapes::uic60(), shapes::worn_aar_rail()] {
            let flipped = read_as(&p, ProfileKind::Rail, |(y, z)| (y, -z), none).expect("read");
            let w = check_convention(&flipped);
            assert_eq!(kinds(&w), ["rail_upside_down"], "{}", p.label());
            assert!(w[0].to_string().contains("--rail-flip-z"));
            let mirrored = read_as(&p, ProfileKind::Rail, |(y, z)| (-y, z), none).expect("read");
            let w = check_convention(&mirrored);
            assert_eq!(kinds(&w), ["rail_gauge_side_negative"], "{}", p.label());
            assert_eq!(w[0].fix(), Some("rail_mirror_y"));
            let fixed = read_as(
                &p,
                ProfileKind::Rail,
                |(y, z)| (-y, z),
                ProfileConvention::En15302.import().rail,
            )
            .expect("read");
            assert!(check_convention(&fixed).is_empty());
        }
    }

    /// A wheel file given as the rail, or a rail file as the wheel, is recognised.
    #[test]
    fn a_wheel_given_as_rail_and_a_rail_as_wheel_are_recognised() {
        let none = ImportOptions::default();
        for p in [shapes::s1002(), shapes::aar_1in20(), shapes::heumann()] {
            let as_rail = read_as(&p, ProfileKind::Rail, |q| q, none).expect("read");
            assert_eq!(
                kinds(&check_convention(&as_rail)),
                ["rail_looks_like_wheel"],
                "{}",
                p.label()
            );
        }
        for p in [shapes::uic60(), shapes::worn_aar_rail()] {
            let as_wheel = read_as(&p, ProfileKind::Wheel, |q| q, none).expect("read");
            assert_eq!(
                kinds(&check_convention(&as_wheel)),
                ["wheel_looks_like_rail"],
                "{}",
                p.label()
            );
        }
    }

    /// The names parse (any case, aliases) and an unknown one lists the valid names.
    #[test]
    fn convention_names_parse_and_unknown_ones_list_the_valid_names() {
        for (text, c) in [
            ("railcurve", ProfileConvention::Railcurve),
            ("EN15302", ProfileConvention::En15302),
            ("uic519", ProfileConvention::En15302),
            (" uic-519 ", ProfileConvention::En15302),
        ] {
            assert_eq!(text.parse::<ProfileConvention>(), Ok(c));
        }
        for c in ProfileConvention::ALL {
            assert_eq!(c.to_string().parse::<ProfileConvention>(), Ok(c));
        }
        let e = "nosuch".parse::<ProfileConvention>().unwrap_err();
        let m = e.to_string();
        assert!(m.contains("`nosuch`") && m.contains("railcurve") && m.contains("en15302"));
        assert!(ProfileConvention::Railcurve.import().is_identity());
        assert_eq!(
            ProfileConvention::En15302.import().names(),
            ["wheel_mirror_y", "wheel_flip_z", "rail_mirror_y"]
        );
    }
}
