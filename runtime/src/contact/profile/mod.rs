//! Wheel and rail profiles: representation, readers, generators and the [`ProfileSpec`] names.
//!
//! # Conventions (fixed for all of railcurve)
//!
//! A [`Profile`] is a cross-section curve `z(y)` in its own 2-D coordinates, stored as knots
//! (metres) and interpolated by a natural cubic spline ([`CubicSpline`]), so that slope and
//! curvature are continuous. `y` must be strictly monotonic (a profile is a graph over `y`).
//!
//! * **Wheel profiles** ([`ProfileKind::Wheel`]): `y` is measured from the *taping line* (the
//!   nominal rolling circle, 70 mm from the flange back), positive **toward the flange back**,
//!   i.e. toward the track centre once the wheel is mounted; `z` is the **radius increment**
//!   (positive = larger radius), zero on the taping line. The flange is therefore at `y ≈ +30…+70
//!   mm`, `z > 0`; the field side of the tread at negative `y`. This is the EN 13715 abscissa with
//!   its sign reversed (`y = −S`).
//! * **Rail profiles** ([`ProfileKind::Rail`]): `y` is measured from the rail's reference point,
//!   positive **toward the gauge side** (the track centre); `z` is height, positive up. The
//!   generated rails and the embedded benchmark UIC60 put the reference at the highest point of
//!   the head, `z = 0`.
//!
//! Each profile describes the **left** wheel and the **left** rail as seen in the track frame
//! (`x` forward, `y` left, `z` up). At assembly ([`crate::contact::geometry`]) a point `(y_p, z_p)`
//! of the left wheel with taping line at lateral distance `b` from the wheelset centre sits at
//! track lateral position `b − y_p`; on the right wheel at `−(b − y_p)`: the right side is the
//! mirror image of the left in the track's `x–z` plane, so "toward the flange" is always toward
//! the track centre. Rails likewise: left rail point at `Y_ref − y_p`, right rail at
//! `−(Y_ref − y_p)`.
//!
//! Imported data in other conventions are converted with [`Profile::mirrored_y`] (`y → −y`) and
//! [`Profile::flipped_z`] (`z → −z`), or, once when a plain-text file is read, with the switches
//! of [`ImportOptions`] ([`ProfileSpec::build_with`]); [`convention`] names the common sets of
//! switches ([`ProfileConvention`]: `railcurve`, `en15302`/`uic519`) and warns
//! ([`check_convention`]) when a profile is evidently in another convention. The readers
//! ([`io`]: plain two-column text in mm, SIMPACK `.prw`/`.prr`) document how each format maps
//! onto these conventions.
//!
//! ## Profile curvature
//!
//! The lateral curvature used for Hertz contact is `κ = −z'' / (1 + z'²)^{3/2}` in the profile's
//! own coordinates, **convex positive** for both bodies: a crowned rail head and a convex
//! (bulging) wheel tread give `κ > 0`; a wheel flange root (throat) or a hollow-worn tread give
//! `κ < 0`. For the wheel this follows because the surface lies at `−z` below the axle.
//!
//! ## Knife-edge rails
//!
//! [`Profile::knife_edge`] is the textbook rail that touches the wheel at a single point (its
//! reference point). It has no curve; for Hertz purposes it carries a *nominal* crown radius that
//! the contact-geometry tables report as the rail's lateral curvature (default 0.3 m, the UIC60
//! crown radius R300 of EN 13674-1), while the geometry itself uses the exact point.
//!
//! ## Sources
//!
//! * S1002: EN 13715 section polynomials ([`shapes::s1002`]), verified against the Manchester
//!   contact benchmark v3 file shipped in `runtime/data/profiles/`.
//! * UIC60 (1:40 inclined): Manchester contact benchmark v3 ([`shapes::uic60`]).
//! * AAR-style 1:20 wheel, a worn rail, a Heumann-style worn wheel: *representative*,
//!   parametric shapes built from tangent-continuous lines and circular arcs ([`shapes`]); the
//!   real coordinates are not public.
//! * Conical wheel of conicity λ and knife-edge rail: textbook (e.g. Wickens, *Fundamentals of
//!   Rail Vehicle Dynamics*, 2003, ch. 2).

pub mod convention;
pub mod io;
pub mod shapes;
mod spec;
pub mod spline;

pub use convention::{
    check_convention, ConventionWarning, PairImport, ProfileConvention, UnknownConvention,
    CONVENTION_NAMES,
};
pub use io::{is_plain_text, read_file, read_simpack, read_text, ImportOptions};
pub use spec::ProfileSpec;
pub use spline::{CubicSpline, SplinePoint};

use std::fmt;

/// Which body a profile describes; fixes the meaning of its coordinates (see module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ProfileKind {
    /// Wheel profile: `y` from the taping line toward the flange back, `z` radius increment.
    Wheel,
    /// Rail profile: `y` from the reference point toward the gauge side, `z` up.
    Rail,
}

impl fmt::Display for ProfileKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ProfileKind::Wheel => f.write_str("wheel"),
            ProfileKind::Rail => f.write_str("rail"),
        }
    }
}

/// Why a profile could not be read, parsed or built. `file` is the file path or, for generated
/// and in-memory profiles, a source label; `line` is the 1-based line in that file when known.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProfileError {
    /// The file or text held no profile points at all.
    #[error("{file}: no profile points found")]
    Empty {
        /// File path or source label.
        file: String,
    },
    /// Fewer points than a spline needs.
    #[error("{file}: {found} profile point(s), at least {min} are needed")]
    TooFewPoints {
        /// File path or source label.
        file: String,
        /// Points found.
        found: usize,
        /// Minimum required.
        min: usize,
    },
    /// The abscissae are not strictly monotonic (a profile must be a graph `z(y)`).
    #[error("{file}{}: y = {y} mm does not continue the monotonic order (previous point y = {previous} mm)", line_suffix(*line))]
    NonMonotonic {
        /// File path or source label.
        file: String,
        /// Line of the offending point.
        line: Option<usize>,
        /// Offending abscissa, mm (file units converted to mm).
        y: f64,
        /// Abscissa of the previous point, mm.
        previous: f64,
    },
    /// A coordinate is NaN or infinite.
    #[error("{file}{}: non-finite coordinate ({y}, {z})", line_suffix(*line))]
    NotFinite {
        /// File path or source label.
        file: String,
        /// Line of the offending point.
        line: Option<usize>,
        /// Abscissa as read.
        y: f64,
        /// Ordinate as read.
        z: f64,
    },
    /// A coordinate is beyond [`MAX_COORDINATE`] (a wheel or rail profile spans about
    /// 150 mm): most likely a unit mix-up (metres read as millimetres' thousandfold) or a
    /// corrupt number.
    #[error("{file}{}: coordinate ({y_mm} mm, {z_mm} mm) is beyond ±{limit_mm} mm; profile files hold y z in mm (a profile spans about 150 mm)", line_suffix(*line))]
    OutOfRange {
        /// File path or source label.
        file: String,
        /// Line of the offending point.
        line: Option<usize>,
        /// Abscissa, mm.
        y_mm: f64,
        /// Ordinate, mm.
        z_mm: f64,
        /// The limit, mm.
        limit_mm: f64,
    },
    /// Two non-adjacent segments of the polyline cross.
    #[error("{file}{}: the profile crosses itself (segment ending here crosses the segment ending at line {})", line_suffix(*line), other_line.map_or_else(|| "?".to_string(), |l| l.to_string()))]
    SelfIntersection {
        /// File path or source label.
        file: String,
        /// Line of the end point of the later segment.
        line: Option<usize>,
        /// Line of the end point of the earlier segment.
        other_line: Option<usize>,
    },
    /// A token could not be parsed as a number.
    #[error("{file}{}: cannot parse `{token}` as a number", line_suffix(Some(*line)))]
    Unparsable {
        /// File path or source label.
        file: String,
        /// Line of the token.
        line: usize,
        /// The token.
        token: String,
    },
    /// A line held the wrong number of columns.
    #[error("{file}{}: expected {expected} numbers, found {found}", line_suffix(Some(*line)))]
    Columns {
        /// File path or source label.
        file: String,
        /// Line.
        line: usize,
        /// Expected count (description).
        expected: &'static str,
        /// Count found.
        found: usize,
    },
    /// A SIMPACK header field has a value this reader does not support.
    #[error("{file}{}: unsupported value `{value}` for `{field}`: {reason}", line_suffix(Some(*line)))]
    Unsupported {
        /// File path or source label.
        file: String,
        /// Line of the field.
        line: usize,
        /// Header field name.
        field: String,
        /// Its value.
        value: String,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// The file could not be read.
    #[error("{file}: cannot read: {message}")]
    Io {
        /// File path.
        file: String,
        /// Operating-system message.
        message: String,
    },
    /// A generator parameter is out of its physical range.
    #[error("{file}: parameter `{name}` = {value} is invalid: {reason}")]
    InvalidParameter {
        /// Generator label.
        file: String,
        /// Parameter name.
        name: &'static str,
        /// Offending value (SI).
        value: f64,
        /// Why.
        reason: &'static str,
    },
    /// A profile specification string names no known profile.
    /// A cone specification with a value out of range.
    #[error("profile specification `{token}`: {reason}")]
    BadConeSpec {
        /// The spec as given.
        token: String,
        /// What is out of range and the fix.
        reason: String,
    },
    #[error("unknown profile specification `{token}`: expected one of {known}, `cone:<conicity>[:flange-clearance-mm=<mm>]`, or a path to a .prw/.prr/text file")]
    UnknownSpec {
        /// The offending token.
        token: String,
        /// The known names.
        known: &'static str,
    },
    /// The profile kind does not match its use (e.g. a rail profile given as a wheel).
    #[error("{file}: is a {found} profile, a {expected} profile is needed here")]
    WrongKind {
        /// File path or source label.
        file: String,
        /// Kind required.
        expected: ProfileKind,
        /// Kind found.
        found: ProfileKind,
    },
}

fn line_suffix(line: Option<usize>) -> String {
    line.map_or_else(String::new, |l| format!(" line {l}"))
}

#[derive(Debug, Clone, PartialEq)]
enum Shape {
    Curve(CubicSpline),
    KnifeEdge { nominal_crown_radius: f64 },
}

/// A wheel or rail cross-section profile in the conventions of the module docs.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    label: String,
    kind: ProfileKind,
    shape: Shape,
    inclination: f64,
}

/// Minimum number of points of a curve profile.
pub const MIN_POINTS: usize = 4;

/// Largest coordinate magnitude of a profile point, m: ten times a wheel's or rail's width, so
/// that only unit mix-ups and corrupt numbers are refused (and spline arithmetic on the
/// points cannot overflow).
pub const MAX_COORDINATE: f64 = 1.0;

impl Profile {
    /// Build a profile from points `(y, z)` in **metres** in this module's conventions.
    /// `lines` optionally gives the source line of each point (for error messages). The points
    /// may run in increasing or decreasing `y`; decreasing input is reversed.
    ///
    /// Errors: [`ProfileError::Empty`], [`ProfileError::TooFewPoints`],
    /// [`ProfileError::NotFinite`], [`ProfileError::OutOfRange`],
    /// [`ProfileError::SelfIntersection`], [`ProfileError::NonMonotonic`].
    pub fn from_points(
        label: impl Into<String>,
        kind: ProfileKind,
        points: &[(f64, f64)],
        lines: Option<&[usize]>,
    ) -> Result<Self, ProfileError> {
        let label = label.into();
        let line_of = |i: usize| lines.and_then(|l| l.get(i).copied());
        if points.is_empty() {
            return Err(ProfileError::Empty { file: label });
        }
        for (i, &(y, z)) in points.iter().enumerate() {
            if !y.is_finite() || !z.is_finite() {
                return Err(ProfileError::NotFinite {
                    file: label,
                    line: line_of(i),
                    y,
                    z,
                });
            }
            if y.abs() > MAX_COORDINATE || z.abs() > MAX_COORDINATE {
                return Err(ProfileError::OutOfRange {
                    file: label,
                    line: line_of(i),
                    y_mm: y * 1e3,
                    z_mm: z * 1e3,
                    limit_mm: MAX_COORDINATE * 1e3,
                });
            }
        }
        if points.len() < MIN_POINTS {
            return Err(ProfileError::TooFewPoints {
                file: label,
                found: points.len(),
                min: MIN_POINTS,
            });
        }
        let increasing = points[1].0 > points[0].0;
        let monotonic_break = points.windows(2).position(|w| {
            if increasing {
                w[1].0 <= w[0].0
            } else {
                w[1].0 >= w[0].0
            }
        });
        if let Some(k) = monotonic_break {
            // A non-monotonic polyline that also crosses itself gets the more specific error.
            if let Some((a, b)) = first_self_intersection(points) {
                return Err(ProfileError::SelfIntersection {
                    file: label,
                    line: line_of(b + 1),
                    other_line: line_of(a + 1),
                });
            }
            return Err(ProfileError::NonMonotonic {
                file: label,
                line: line_of(k + 1),
                y: points[k + 1].0 * 1e3,
                previous: points[k].0 * 1e3,
            });
        }
        let mut pts: Vec<(f64, f64)> = points.to_vec();
        if !increasing {
            pts.reverse();
        }
        let (y, z): (Vec<f64>, Vec<f64>) = pts.into_iter().unzip();
        Ok(Self {
            label,
            kind,
            shape: Shape::Curve(CubicSpline::new(y, z)),
            inclination: 0.0,
        })
    }

    /// The textbook knife-edge rail: a single contact point at the rail reference point `(0, 0)`.
    /// `nominal_crown_radius` (m) is reported as the rail's lateral radius for Hertz only.
    pub fn knife_edge(nominal_crown_radius: f64) -> Result<Self, ProfileError> {
        if !(nominal_crown_radius.is_finite() && nominal_crown_radius > 0.0) {
            return Err(ProfileError::InvalidParameter {
                file: "knife-edge".into(),
                name: "nominal_crown_radius",
                value: nominal_crown_radius,
                reason: "must be positive and finite",
            });
        }
        Ok(Self {
            label: "knife-edge".into(),
            kind: ProfileKind::Rail,
            shape: Shape::KnifeEdge {
                nominal_crown_radius,
            },
            inclination: 0.0,
        })
    }

    /// Source label (file path or generator name).
    pub fn label(&self) -> &str {
        &self.label
    }

    /// Wheel or rail.
    pub fn kind(&self) -> ProfileKind {
        self.kind
    }

    /// `true` for the knife-edge rail.
    pub fn is_knife_edge(&self) -> bool {
        matches!(self.shape, Shape::KnifeEdge { .. })
    }

    /// Nominal crown radius of a knife-edge rail (m), `None` for curve profiles.
    pub fn knife_edge_crown_radius(&self) -> Option<f64> {
        match self.shape {
            Shape::KnifeEdge {
                nominal_crown_radius,
            } => Some(nominal_crown_radius),
            Shape::Curve(_) => None,
        }
    }

    /// Rail inclination already built into the coordinates (rad, positive = head tilted toward
    /// the gauge side, e.g. `atan(1/40)` for the benchmark UIC60). The contact-geometry builder
    /// rotates the rail by the track's inclination *minus* this value.
    pub fn built_in_inclination(&self) -> f64 {
        self.inclination
    }

    /// Record that the coordinates already include a rail inclination (rad).
    pub fn with_built_in_inclination(mut self, inclination: f64) -> Self {
        self.inclination = inclination;
        self
    }

    /// Replace the label.
    pub fn with_label(mut self, label: impl Into<String>) -> Self {
        self.label = label.into();
        self
    }

    /// Knot points `(y, z)` in metres, increasing `y` (a single `(0, 0)` for a knife edge).
    pub fn points(&self) -> Vec<(f64, f64)> {
        match &self.shape {
            Shape::Curve(s) => s
                .knots_y()
                .iter()
                .copied()
                .zip(s.knots_z().iter().copied())
                .collect(),
            Shape::KnifeEdge { .. } => vec![(0.0, 0.0)],
        }
    }

    /// The interpolating spline (`None` for a knife edge).
    pub fn spline(&self) -> Option<&CubicSpline> {
        match &self.shape {
            Shape::Curve(s) => Some(s),
            Shape::KnifeEdge { .. } => None,
        }
    }

    /// Range of `y` covered, m.
    pub fn y_range(&self) -> (f64, f64) {
        match &self.shape {
            Shape::Curve(s) => s.range(),
            Shape::KnifeEdge { .. } => (0.0, 0.0),
        }
    }

    /// `z`, `dz/dy`, `d²z/dy²` at `y` (m), `None` outside the profile (or for a knife edge at
    /// `y ≠ 0`).
    pub fn eval(&self, y: f64) -> Option<SplinePoint> {
        match &self.shape {
            Shape::Curve(s) => s.eval(y),
            Shape::KnifeEdge { .. } => (y == 0.0).then_some(SplinePoint {
                z: 0.0,
                slope: 0.0,
                second: 0.0,
            }),
        }
    }

    /// Lateral curvature at `y`, 1/m, convex positive (see module docs).
    pub fn curvature(&self, y: f64) -> Option<f64> {
        match &self.shape {
            Shape::Curve(s) => s.eval(y).map(|p| convex_curvature(p.slope, p.second)),
            Shape::KnifeEdge {
                nominal_crown_radius,
            } => (y == 0.0).then_some(1.0 / nominal_crown_radius),
        }
    }

    /// Highest point `(y, z)` among the knots, m.
    pub fn top(&self) -> (f64, f64) {
        self.points()
            .into_iter()
            .fold((0.0, f64::NEG_INFINITY), |best, p| {
                if p.1 > best.1 {
                    p
                } else {
                    best
                }
            })
    }

    /// The profile mirrored in `y` (`y → −y`), e.g. to convert a right-hand or field-positive
    /// data set into this module's convention.
    pub fn mirrored_y(&self) -> Self {
        self.map_points(|(y, z)| (-y, z))
    }

    /// The profile with `z` flipped (`z → −z`), e.g. for rail data measured downward. A knife edge is returned unchanged.
    pub fn flipped_z(&self) -> Self {
        self.map_points(|(y, z)| (y, -z))
    }

    /// The profile shifted by `(dy, dz)`, m. A knife edge is returned unchanged.
    pub fn shifted(&self, dy: f64, dz: f64) -> Self {
        self.map_points(|(y, z)| (y + dy, z + dz))
    }

    /// A rail profile rotated about its reference point by `angle` (rad, positive tilts the head
    /// toward the gauge side, i.e. `+y`): `(y, z) → (y cos α + z sin α, −y sin α + z cos α)`.
    /// The result records the added built-in inclination.
    ///
    /// Errors: [`ProfileError::NonMonotonic`] if the rotation makes a steep face overhang.
    pub fn rotated(&self, angle: f64) -> Result<Self, ProfileError> {
        let (s, c) = angle.sin_cos();
        match &self.shape {
            Shape::KnifeEdge { .. } => {
                let mut out = self.clone();
                out.inclination += angle;
                Ok(out)
            }
            Shape::Curve(_) => {
                let pts: Vec<(f64, f64)> = self
                    .points()
                    .into_iter()
                    .map(|(y, z)| (y * c + z * s, -y * s + z * c))
                    .collect();
                let mut out = Self::from_points(self.label.clone(), self.kind, &pts, None)?;
                out.inclination = self.inclination + angle;
                Ok(out)
            }
        }
    }

    /// Apply `f` to every knot (a knife edge, having no curve, is returned unchanged).
    fn map_points(&self, f: impl Fn((f64, f64)) -> (f64, f64)) -> Self {
        match &self.shape {
            Shape::KnifeEdge { .. } => self.clone(),
            Shape::Curve(_) => {
                let mut pts: Vec<(f64, f64)> = self.points().into_iter().map(f).collect();
                if pts.len() >= 2 && pts[1].0 < pts[0].0 {
                    pts.reverse();
                }
                let (y, z): (Vec<f64>, Vec<f64>) = pts.into_iter().unzip();
                Self {
                    label: self.label.clone(),
                    kind: self.kind,
                    shape: Shape::Curve(CubicSpline::new(y, z)),
                    inclination: self.inclination,
                }
            }
        }
    }

    /// Check that the profile is of the expected kind.
    pub fn expect_kind(&self, expected: ProfileKind) -> Result<&Self, ProfileError> {
        if self.kind == expected {
            Ok(self)
        } else {
            Err(ProfileError::WrongKind {
                file: self.label.clone(),
                expected,
                found: self.kind,
            })
        }
    }
}

/// Convex-positive curvature `−z''/(1+z'²)^{3/2}` of a graph `z(y)`.
pub fn convex_curvature(slope: f64, second: f64) -> f64 {
    -second / (1.0 + slope * slope).powf(1.5)
}

/// First pair `(a, b)`, `a < b − 1`, of polyline segments `a = (p_a, p_{a+1})`,
/// `b = (p_b, p_{b+1})` that properly cross, by the orientation test (O(n²); only run on
/// non-monotonic input).
fn first_self_intersection(p: &[(f64, f64)]) -> Option<(usize, usize)> {
    let orient = |a: (f64, f64), b: (f64, f64), c: (f64, f64)| {
        (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0)
    };
    let n = p.len();
    for b in 2..n.saturating_sub(1) {
        for a in 0..b - 1 {
            let (p1, p2, q1, q2) = (p[a], p[a + 1], p[b], p[b + 1]);
            let d1 = orient(q1, q2, p1);
            let d2 = orient(q1, q2, p2);
            let d3 = orient(p1, p2, q1);
            let d4 = orient(p1, p2, q2);
            if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
                return Some((a, b));
            }
        }
    }
    None
}

#[cfg(test)]
mod tests;
