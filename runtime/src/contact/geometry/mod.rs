//! Contact geometry tables of a wheelset on its track, and equivalent conicity (EN 15302).
//!
//! A pre-processing step like the contact-point functions of GENSYS (`KPF`) or VAMPIRE's
//! wheel/rail tables: for each net lateral excursion `y` of the wheelset relative to the rails
//! on a grid, the rigid contact problem is solved once; [`ContactTable::evaluate`] then
//! interpolates in O(1).
//!
//! # Assembly (track frame: `x` forward, `y` left, `z` up; see [`crate::contact::profile`])
//!
//! * Taping lines at axial distance `b = flange_back_spacing / 2 + taping_line_offset` from
//!   the wheelset centre (default `0.68 + 0.07 = 0.75 m`). A left-wheel profile point
//!   `(y_w, z_w)` sits at axial `u = b − y_w` and `v = −(r0 + z_w)` below the axle; the right
//!   wheel at `u = −(b − y_w)`. With wheelset lateral position `y`, roll `φ` (positive = left
//!   side up) and centre height `zc`: `Y = y + u cos φ − v sin φ`, `Z = zc + u sin φ + v cos φ`.
//! * Rails are rotated about their reference point by `rail_inclination − built-in inclination`
//!   (head toward the track centre), then placed so that the **gauge point** — by default the
//!   gauge-side point `gauge_depth` (14 mm) below the highest point of the inclined profile;
//!   below the profile's origin, or an explicit point, by [`GaugeReference`] — lies at
//!   `Y = ±gauge/2` ([`ContactTable::gauge_point`] reports where it was). Left rail point `y_r` at `Y = Y_ref − y_r`, right rail at `−(Y_ref − y_r)`.
//!   A knife-edge rail is placed under the taping line (`Y_ref = b`, the textbook
//!   configuration), whatever the gauge.
//!
//! # Rigid contact, yaw neglected
//!
//! The wheelset's yaw (angle of attack) is neglected in the geometry: the cross-sections are
//! taken in the plane of the axle, which is exact at zero yaw and shifts the contact point
//! longitudinally by `O(ψ r0 tan γ)` otherwise (yaw enters through the creepages of the
//! wheel/rail block). For given `(y, φ)` the **vertical gap** `g_s(y_w) = Z_wheel − Z_rail` is
//! scanned along each wheel profile (step [`TableOptions::scan_step`]) and every interior local
//! minimum is refined by safeguarded Newton on `g' = 0`. At a minimum the wheel and rail tangents
//! are parallel, so it is a candidate contact point. The supporting (tread) point of each wheel
//! defines `h_s(φ)`; the roll solves `h_L(φ) = h_R(φ)` by Newton, with `dh/dφ` from the envelope
//! theorem (`∂g/∂φ = (Y − y) + R'(Y)(Z − zc)` at fixed `y_w`; bisection if Newton stalls), and
//! `zc = −h_L`. The reported
//! **rise** is `zc(y) − zc(0)`; roll is absolute (zero at `y = 0` for a symmetric pair).
//!
//! # Tread and flange patches (two-point contact model)
//!
//! Gap minima are classed by their contact angle: below [`TableOptions::flange_angle`] (45°) a
//! minimum is in the *tread region*, above it in the *flange region*.
//!
//! The **tread** patch of each wheel is the branch of the rigid contact point that starts at the
//! global gap minimum at `y = 0` and is followed continuously while `|y|` grows: at each grid
//! point the gap minimum nearest to the previous tread point (linearly extrapolated) is taken.
//! For a conformal profile this runs smoothly up the throat into the flange, and there is never
//! a flange patch. Roll and rise always follow the tread branch. Where another *tread-region*
//! minimum comes into contact (S1002 on UIC60 1:40 does this twice, near `|y| ≈ 0.25 mm` and
//! `4.9 mm`), the tread branch jumps to it as rigid contact does: roll and rise stay continuous
//! (they are the same configuration at the instant both points touch) while the contact point,
//! radius and angle jump; such samples are flagged [`Sample::branch_switch`]. If the tracked
//! minimum disappears at a fold, the nearest remaining minimum is taken (also flagged).
//!
//! A **flange** patch exists where, in addition, a separate *flange-region* local minimum of the
//! gap exists on the flange side of the tread point (`y_w` larger by more than
//! [`TableOptions::separation`]). Its `gap` is the *normal* gap `g · cos γ` (exact for locally
//! parallel straight profiles, first order otherwise) with the wheelset held on the tread
//! branch: positive while separated, zero where rigid two-point contact starts, negative
//! (penetration) beyond, so that the wheel/rail block can apply an elastic flange force. At large
//! penetration the flange minimum moves toward the flange tip and its angle drops: the table is
//! meaningful for penetrations of the order of the elastic approach (well below 1 mm). A flange
//! patch is reported by [`ContactTable::evaluate`] only inside grid cells whose both ends have
//! one.
//!
//! # Output conventions
//!
//! * `rolling_radius`: `r0 + z_w` at the contact point (radius perpendicular to the axle).
//! * `contact_angle` γ: angle of the contact normal from the track vertical, **positive when the
//!   normal force on the wheel points toward the track centre** (flange side); `γ_L` and `γ_R`
//!   are both positive on coned treads. Measured in the track frame, so it includes the roll:
//!   `γ_L = δ_L + φ`, `γ_R = δ_R − φ` with `δ` the angle in the wheelset frame.
//! * `contact_y`: track-frame lateral position of the contact point relative to the wheelset
//!   centre (≈ +0.75 m left, −0.75 m right).
//! * `wheel_lateral_curvature`, `rail_lateral_curvature`: profile curvatures at the contact point
//!   in the lateral plane, 1/m, convex positive (a wheel throat is negative). The wheel's
//!   rolling-direction curvature is `1 / rolling_radius`.
//! * The `d_*` fields are exact derivatives in `y` of the interpolant.
//!
//! # The textbook check: cone on knife edges
//!
//! For wheels `z_w = λ y_w` on knife edges under the taping lines, the rigid
//! solution is closed-form: with `c = cos φ`, `s = sin φ`,
//!
//! ```text
//!     y  = s · ( b c / λ − r0 − λ b (1 − c) ),     Δr = r_L − r_R = 2 b s,
//!     zc = ( r0 + λ b (1 − c) + y s ) / c      (centre height above the knife edges),
//! ```
//!
//! so `Δr ≈ 2 λ* y` with `λ* = λ b / (b − λ r0)`, not exactly `2λy`: the textbook relation
//! `Δr = 2λy` neglects the lateral shift `≈ r0 φ` of the contact points that the rigid roll
//! about the wheelset centre causes (3.2 % for λ = 0.05, b = 0.75 m, r0 = 0.46 m).
//! The wheelset-frame contact angle is exactly `atan λ`. The tests check these to 1e-12. With
//! [`RollKinematics::NoLateralShift`] (roll changes heights only, the linearisation behind the
//! textbook result) the same pair gives exactly `Δr = 2λy` and `tan φ = λy/b`.
//!
//! # Interpolation
//!
//! Every tabulated quantity is interpolated by a piecewise cubic Hermite with monotone
//! ("PCHIP") node slopes — the harmonic mean of the neighbouring secants, zero at data extrema
//! (Fritsch & Carlson, SIAM J. Numer. Anal. 17 (1980) 238; Fritsch & Butland, SIAM J. Sci.
//! Stat. Comput. 5 (1984) 300):
//! C¹, no overshoot at the jumps of contact-point position, and the reported derivatives are the
//! exact derivatives of the interpolant, as Newton solvers need.
//!
//! # Cost
//!
//! Measured (release build, CPU time on the shared 2-core machine): building the default table
//! (±15 mm, 0.05 mm step, 601 points) takes about 10–15 ms for the curved pairs (S1002/UIC60,
//! AAR 1:20 or Heumann on worn AAR; about 43 ms before the scan below), 0.4 ms for a cone on
//! knife edges (no scan: the wheel point above each knife is a 1-D Newton solve, so a separate
//! closed-form path would save little); [`ContactTable::evaluate`] about 45 ns per call.
//! Almost all of a build is the scan for gap minima (about 520 points a wheel at every grid
//! point) and the Newton refinements of the minima. The scan reads the wheel heights at its
//! abscissae from a list made once per table (they do not depend on `y` or `φ`), takes one
//! `sin_cos` a scan and walks the rail's knot interval from the previous point; spline
//! evaluations find their knot interval through a bucket index instead of a binary search. Both
//! give the same floating-point values as the plain evaluation, so tables are bit-identical to
//! the previous builder's (tested: the same minima; the same interval). Built tables can be
//! stored with [`ContactTable::to_bytes`] and read back with [`ContactTable::from_bytes`]
//! (the analysis library's table cache keeps them on disk).
//!
//! # Equivalent conicity
//!
//! See [`equivalent_conicity`].

mod conicity;
mod solve;
mod table;

pub use conicity::{equivalent_conicity, ConicityOptions, ConicityPoint};
pub use table::{
    ContactTable, GaugePoint, PatchSample, Sample, TableDecodeError, WheelSample, TABLE_BUILDER,
    TABLE_ENCODING,
};

use crate::contact::profile::ProfileError;

/// Where the gauge is measured on each rail: the gauge point, the gauge-side point of the
/// placed (inclined) rail profile that [`ContactTable::build`] puts at `Y = ±gauge/2`.
///
/// EN 15302 and UIC 519 measure the gauge 14 mm below the running surface; on an inclined rail
/// the highest point of the head is not the profile's origin, so "below the top" and "below the
/// origin" differ by the rise of the top over the origin, `R (1 − cos α)` for a crown of radius
/// `R` rotated by `α` about a point on the crown (0.094 mm for R300 at 1:40, 0.374 mm at 1:20),
/// and the gauge point moves along the gauge face by that rise over the face's slope.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum GaugeReference {
    /// [`TrackGeometry::gauge_depth`] below the highest point of the placed rail profile
    /// (railcurve's default).
    #[default]
    Top,
    /// [`TrackGeometry::gauge_depth`] below the profile's own origin `(0, 0)` — its reference
    /// point, about which the inclination rotates it, so it stays at `(0, 0)` when placed —
    /// as reference data on inclined rails fix it.
    Origin,
    /// An explicit gauge point in the rail profile's own coordinates (as read, before the
    /// track's inclination rotates it), m; used as given (it need not lie on the surface).
    Point {
        /// Lateral coordinate, m (toward the gauge side).
        y: f64,
        /// Vertical coordinate, m (up).
        z: f64,
    },
}

impl std::fmt::Display for GaugeReference {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            GaugeReference::Top => f.write_str("top"),
            GaugeReference::Origin => f.write_str("origin"),
            GaugeReference::Point { y, z } => write!(f, "point {},{} mm", y * 1e3, z * 1e3),
        }
    }
}

/// Track parameters for the contact geometry.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct TrackGeometry {
    /// Track gauge between the gauge points, m (default 1.435).
    pub gauge: f64,
    /// Depth of the gauge point below the rail's reference level ([`Self::gauge_reference`]:
    /// the highest point of the rail head by default), m (default 0.014).
    pub gauge_depth: f64,
    /// Where the gauge point is (default [`GaugeReference::Top`]).
    pub gauge_reference: GaugeReference,
    /// Rail inclination toward the track centre, rad (default `atan(1/40)`). Profiles that
    /// already include an inclination ([`crate::contact::profile::Profile::built_in_inclination`],
    /// e.g. the benchmark UIC60) are rotated only by the difference.
    pub rail_inclination: f64,
}

impl Default for TrackGeometry {
    fn default() -> Self {
        Self {
            gauge: 1.435,
            gauge_depth: 0.014,
            gauge_reference: GaugeReference::Top,
            rail_inclination: (1.0_f64 / 40.0).atan(),
        }
    }
}

/// Wheelset parameters for the contact geometry.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct WheelsetGeometryParams {
    /// Distance between the flange backs, m (default 1.360).
    pub flange_back_spacing: f64,
    /// Distance of the taping line from the flange back, m (default 0.070, EN 13715).
    pub taping_line_offset: f64,
    /// Rolling radius at the taping line, m (default 0.46): the radius where the wheel profile has
    /// `z = 0` (railcurve's profiles are zeroed there; an imported profile must be too).
    pub nominal_radius: f64,
}

impl Default for WheelsetGeometryParams {
    fn default() -> Self {
        Self {
            flange_back_spacing: 1.360,
            taping_line_offset: 0.070,
            nominal_radius: 0.46,
        }
    }
}

impl WheelsetGeometryParams {
    /// Axial distance of each taping line from the wheelset centre, m.
    pub fn taping_line_half_spacing(&self) -> f64 {
        0.5 * self.flange_back_spacing + self.taping_line_offset
    }
}

/// Grid and search settings of a [`ContactTable`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct TableOptions {
    /// Lowest tabulated excursion, m (default −0.015; must be ≤ 0).
    pub y_min: f64,
    /// Highest tabulated excursion, m (default +0.015; must be ≥ 0).
    pub y_max: f64,
    /// Grid step, m (default 5e-5).
    pub step: f64,
    /// Wheel-profile scan spacing for finding gap minima, m (default 2.5e-4).
    pub scan_step: f64,
    /// Minimum wheel-profile distance between the tread point and a flange minimum for the
    /// latter to count as a separate patch, m (default 1e-3).
    pub separation: f64,
    /// Contact angle (track frame) from which a gap minimum counts as a *flange* minimum, rad
    /// (default 45°). Below it a second minimum is a *tread-region* minimum: when it touches,
    /// the tread branch jumps to it (rigid contact), instead of it becoming a flange patch.
    pub flange_angle: f64,
    /// How the roll moves the wheel profiles (default [`RollKinematics::Rigid`]).
    pub kinematics: RollKinematics,
}

/// How the wheelset roll enters the placement of the wheel profiles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RollKinematics {
    /// Exact rigid rotation about the wheelset centre: a roll `φ` also shifts the contact
    /// points laterally by about `r0 φ`.
    #[default]
    Rigid,
    /// The textbook linearisation: the wheel profiles move laterally with `y` only
    /// (`Y = y ± (b − y_w)`), the roll changes heights only. A cone on knife edges then gives
    /// exactly `Δr = 2λy`, `tan φ = λ y / b` (Wickens 2003, ch. 2). For comparison with linear
    /// theories; not a rigid-body motion.
    NoLateralShift,
}

impl Default for TableOptions {
    fn default() -> Self {
        Self {
            y_min: -0.015,
            y_max: 0.015,
            step: 5e-5,
            scan_step: 2.5e-4,
            separation: 1e-3,
            flange_angle: 45f64.to_radians(),
            kinematics: RollKinematics::Rigid,
        }
    }
}

/// Why a contact table could not be built or a conicity computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GeometryError {
    /// A parameter is out of its physical range.
    #[error("contact geometry: `{name}` = {value} is invalid: {reason}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// Offending value (SI).
        value: f64,
        /// Why.
        reason: &'static str,
    },
    /// A profile is unusable (wrong kind, or the inclined rail overhangs).
    #[error(transparent)]
    Profile(#[from] ProfileError),
    /// The rail profile does not reach the gauge-point depth on its gauge side.
    #[error("rail profile `{rail}` has no gauge point {depth} m below its {reference} on the gauge side (+y); if its gauge face is at -y, read it with --rail-mirror-y")]
    NoGaugePoint {
        /// Rail profile label.
        rail: String,
        /// Gauge-point depth, m.
        depth: f64,
        /// `top` or `origin`.
        reference: &'static str,
    },
    /// An explicit gauge point lies outside the rail profile's lateral range.
    #[error("gauge point y = {y_mm} mm lies outside the rail profile `{rail}` (y from {min_mm} to {max_mm} mm, after its inclination): give a point on the gauge face")]
    GaugePointOutside {
        /// Rail profile label.
        rail: String,
        /// Lateral coordinate of the placed gauge point, mm.
        y_mm: f64,
        /// Lowest `y` of the placed profile, mm.
        min_mm: f64,
        /// Highest `y`, mm.
        max_mm: f64,
    },
    /// No wheel point lies over the rail, or the tracked contact point was lost.
    #[error(
        "no wheel/rail contact on the {side} wheel at y = {y} m (profiles do not overlap there)"
    )]
    NoContact {
        /// Excursion, m.
        y: f64,
        /// `left` or `right`.
        side: &'static str,
    },
    /// The roll iteration did not converge.
    #[error("rigid contact roll iteration did not converge at y = {y} m")]
    NotConverged {
        /// Excursion, m.
        y: f64,
    },
    /// An equivalent-conicity amplitude cannot be evaluated on this table.
    #[error("equivalent conicity: amplitude {amplitude} m needs excursions in [{needed_min}, {needed_max}] m, table covers [{min}, {max}] m")]
    AmplitudeOutOfRange {
        /// Requested amplitude, m.
        amplitude: f64,
        /// Lowest excursion the oscillation reaches, m.
        needed_min: f64,
        /// Highest excursion, m.
        needed_max: f64,
        /// Table minimum, m.
        min: f64,
        /// Table maximum, m.
        max: f64,
    },
    /// The kinematic oscillation does not exist (Δr does not restore the wheelset).
    #[error("equivalent conicity: no kinematic oscillation of amplitude {amplitude} m ({reason})")]
    NoOscillation {
        /// Requested amplitude, m.
        amplitude: f64,
        /// Why.
        reason: &'static str,
    },
}

/// Geometry of one contact patch at a given excursion, with derivatives with respect to `y`.
/// Conventions in the module docs.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PatchGeometry {
    /// Rolling radius, m.
    pub rolling_radius: f64,
    /// Contact angle γ in the track frame, rad (positive toward the track centre).
    pub contact_angle: f64,
    /// Lateral position of the contact point relative to the wheelset centre, m.
    pub contact_y: f64,
    /// Normal gap, m: 0 for the supporting point, > 0 separated, < 0 penetration.
    pub gap: f64,
    /// Wheel profile curvature in the lateral plane, 1/m, convex positive.
    pub wheel_lateral_curvature: f64,
    /// Rail profile curvature in the lateral plane, 1/m, convex positive.
    pub rail_lateral_curvature: f64,
    /// `d rolling_radius / dy`.
    pub d_rolling_radius: f64,
    /// `d contact_angle / dy`, rad/m.
    pub d_contact_angle: f64,
    /// `d contact_y / dy`.
    pub d_contact_y: f64,
    /// `d gap / dy`.
    pub d_gap: f64,
}

/// Contact patches of one wheel.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct WheelGeometry {
    /// The supporting (tread-branch) patch.
    pub tread: PatchGeometry,
    /// A separate flange patch, where one exists.
    pub flange: Option<PatchGeometry>,
}

/// Rigid contact geometry of a wheelset at one excursion.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct WheelsetContact {
    /// Roll angle, rad (positive = left side up).
    pub roll: f64,
    /// `d roll / dy`, rad/m.
    pub d_roll: f64,
    /// Rise of the wheelset centre relative to `y = 0`, m.
    pub rise: f64,
    /// `d rise / dy`.
    pub d_rise: f64,
    /// Left wheel.
    pub left: WheelGeometry,
    /// Right wheel.
    pub right: WheelGeometry,
}

#[cfg(test)]
mod tests;
