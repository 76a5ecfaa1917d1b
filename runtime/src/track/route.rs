//! Routes: tangents, spirals and constant curves joined end to end, and the track quantities
//! along them.
//!
//! # Sections
//!
//! * [`Section::Tangent`]: `κ = 0`, `φ_se = 0`.
//! * [`Section::Curve`]: constant curvature `κ` (1/m, `> 0` to the right) and superelevation
//!   `φ_se` (rad, `> 0` raises the left rail).
//! * [`Section::Spiral`]: a transition over which `κ` and `φ_se` vary **linearly** in `s` from the
//!   end values of the preceding section to the start values of the following one (a tangent, or
//!   nothing at either end of the route, counts as `κ = φ_se = 0`). Two spirals may not follow
//!   each other, since the value between them would be undefined.
//!
//! # Quantities
//!
//! On a piece `s ∈ [s₀, s₀ + L]` with end values `κ₀, κ₁` and `φ₀, φ₁`, with `t = s − s₀`:
//!
//! ```text
//!     κ(s)     = κ₀ + (κ₁ − κ₀) t / L,          dκ/ds = (κ₁ − κ₀) / L,
//!     φ_se(s)  = φ₀ + (φ₁ − φ₀) t / L,          dφ_se/ds = (φ₁ − φ₀) / L,
//!     ∫ κ ds   = κ₀ t + (κ₁ − κ₀) t² / (2L)     (exact, piecewise quadratic),
//!     θ(s)     = −∫_{start}^{s} κ ds             (heading of the centreline),
//!     X(s)     = ∫ cos θ ds,   Y(s) = ∫ sin θ ds.
//! ```
//!
//! The heading `θ` and the centreline position `(X, Y)` are expressed in the ground frame of the
//! route's start: `X` along the initial tangent, `Y` to its left, `θ` positive when the
//! centreline has turned toward `+Y` (the sign of a yaw angle). A right-hand curve (`κ > 0`)
//! therefore turns the heading negative and moves the centreline to negative `Y`. The position
//! integrals have no elementary closed form on spirals (they are Fresnel integrals); they are
//! evaluated by composite 8-point Gauss–Legendre quadrature on sub-intervals over which the
//! heading changes by at most 0.25 rad, which is exact to round-off for these entire integrands.
//!
//! The rates `dκ/ds` and `dφ_se/ds` jump at section joints; at a joint the value of the
//! *following* section is returned (right-continuous), and at the route end that of the last.
//!
//! Positions outside `[start, end]` are an error ([`TrackError::OutOfRange`]): add a lead-in
//! tangent and use [`RouteBuilder::start_at`] so that every body of the vehicle lies on the route.

use super::error::finite;
use super::TrackError;
use serde::{Deserialize, Serialize};

/// One section of a route.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum Section {
    /// Straight track, no superelevation.
    Tangent {
        /// Length, m.
        length: f64,
    },
    /// Transition with curvature and superelevation ramped linearly between the adjoining
    /// sections' values.
    Spiral {
        /// Length, m.
        length: f64,
    },
    /// Constant curve.
    Curve {
        /// Length, m.
        length: f64,
        /// Curvature, 1/m (`> 0` to the right).
        curvature: f64,
        /// Superelevation angle, rad (`> 0` raises the left rail).
        cant: f64,
    },
}

impl Section {
    /// Length of the section, m.
    pub fn length(&self) -> f64 {
        match *self {
            Section::Tangent { length }
            | Section::Spiral { length }
            | Section::Curve { length, .. } => length,
        }
    }

    fn kind(&self) -> &'static str {
        match self {
            Section::Tangent { .. } => "tangent",
            Section::Spiral { .. } => "spiral",
            Section::Curve { .. } => "curve",
        }
    }

    /// `(κ, φ_se)` of a non-spiral section.
    fn fixed_values(&self) -> Option<(f64, f64)> {
        match *self {
            Section::Tangent { .. } => Some((0.0, 0.0)),
            Section::Curve {
                curvature, cant, ..
            } => Some((curvature, cant)),
            Section::Spiral { .. } => None,
        }
    }
}

/// Builder for a [`Route`]: add sections in travel order, then [`RouteBuilder::build`].
///
/// It is also the serialised form of a route (`{"start": …, "sections": [{"kind": "curve",
/// "length": …, "curvature": …, "cant": …}, …]}`, `start` optional), validated on loading.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct RouteBuilder {
    #[serde(default)]
    start: f64,
    sections: Vec<Section>,
}

impl RouteBuilder {
    /// An empty route starting at `s = 0`.
    pub fn new() -> Self {
        Self::default()
    }

    /// Set the distance coordinate of the route's start, m (default 0). A negative start gives
    /// room for the rear bodies of a vehicle whose reference point starts at `s = 0`.
    pub fn start_at(mut self, start: f64) -> Self {
        self.start = start;
        self
    }

    /// Append a tangent of `length` m.
    pub fn tangent(self, length: f64) -> Self {
        self.section(Section::Tangent { length })
    }

    /// Append a spiral of `length` m.
    pub fn spiral(self, length: f64) -> Self {
        self.section(Section::Spiral { length })
    }

    /// Append a constant curve of `length` m, curvature `curvature` (1/m) and superelevation
    /// `cant` (rad).
    pub fn curve(self, length: f64, curvature: f64, cant: f64) -> Self {
        self.section(Section::Curve {
            length,
            curvature,
            cant,
        })
    }

    /// Append any section.
    pub fn section(mut self, section: Section) -> Self {
        self.sections.push(section);
        self
    }

    /// Validate the sections and build the route.
    pub fn build(self) -> Result<Route, TrackError> {
        let start = finite("route start (m)", self.start)?;
        if self.sections.is_empty() {
            return Err(TrackError::EmptyRoute);
        }
        for (index, sec) in self.sections.iter().enumerate() {
            let bad = |field, value, reason| TrackError::InvalidSection {
                index,
                kind: sec.kind(),
                field,
                value,
                reason,
            };
            let length = sec.length();
            if !(length.is_finite() && length > 0.0) {
                return Err(bad("length (m)", length, "must be finite and > 0"));
            }
            if let Section::Curve {
                curvature, cant, ..
            } = *sec
            {
                if !curvature.is_finite() {
                    return Err(bad("curvature (1/m)", curvature, "must be finite"));
                }
                if !(cant.is_finite() && cant.abs() < 0.5 * std::f64::consts::PI) {
                    return Err(bad(
                        "cant (rad)",
                        cant,
                        "must be finite and within (−π/2, π/2)",
                    ));
                }
            }
            if index > 0 {
                let prev = &self.sections[index - 1];
                if matches!(prev, Section::Spiral { .. }) && matches!(sec, Section::Spiral { .. }) {
                    return Err(TrackError::AdjacentSpirals { index: index - 1 });
                }
            }
        }

        let n = self.sections.len();
        let mut pieces = Vec::with_capacity(n);
        let (mut s0, mut heading, mut x, mut y) = (start, 0.0, 0.0, 0.0);
        for (i, sec) in self.sections.iter().enumerate() {
            let ((k0, p0), (k1, p1)) = match sec.fixed_values() {
                Some(v) => (v, v),
                None => {
                    let before = if i == 0 {
                        (0.0, 0.0)
                    } else {
                        self.sections[i - 1].fixed_values().unwrap_or((0.0, 0.0))
                    };
                    let after = if i + 1 == n {
                        (0.0, 0.0)
                    } else {
                        self.sections[i + 1].fixed_values().unwrap_or((0.0, 0.0))
                    };
                    (before, after)
                }
            };
            let piece = Piece {
                s0,
                length: sec.length(),
                k0,
                k1,
                p0,
                p1,
                heading0: heading,
                x0: x,
                y0: y,
            };
            let l = piece.length;
            heading = piece.heading(l);
            let (px, py) = piece.position(l);
            x = px;
            y = py;
            s0 += l;
            pieces.push(piece);
        }
        Ok(Route {
            start,
            end: s0,
            sections: self.sections,
            pieces,
        })
    }
}

/// Curvature, superelevation and their slopes at one position.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrackState {
    /// Curvature `κ`, 1/m.
    pub curvature: f64,
    /// `dκ/ds`, 1/m².
    pub curvature_slope: f64,
    /// Superelevation `φ_se`, rad.
    pub cant: f64,
    /// `dφ_se/ds`, rad/m.
    pub cant_slope: f64,
}

/// Position and heading of the centreline in the ground frame of the route's start.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrackPoint {
    /// Distance along the initial tangent, m.
    pub x: f64,
    /// Lateral offset from the initial tangent line, m, positive to its left.
    pub y: f64,
    /// Heading relative to the initial tangent, rad, positive toward `+y`.
    pub heading: f64,
}

/// Pose of the local track frame at one position seen from the local track frame at another
/// (see [`Route::relative_pose`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RelativePose {
    /// Longitudinal position of the other frame's origin, m (along the reference frame's `x`).
    pub x: f64,
    /// Lateral position of the other frame's origin, m (along the reference frame's `y`, left).
    pub y: f64,
    /// Yaw of the other frame relative to the reference frame, rad (positive toward `+y`).
    pub yaw: f64,
}

/// One compiled section with linear curvature and cant.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Piece {
    s0: f64,
    length: f64,
    k0: f64,
    k1: f64,
    p0: f64,
    p1: f64,
    heading0: f64,
    x0: f64,
    y0: f64,
}

/// Gauss–Legendre 8-point nodes on [−1, 1] (positive half) and weights (Abramowitz & Stegun,
/// Table 25.4).
const GL8_X: [f64; 4] = [
    0.183_434_642_495_649_8,
    0.525_532_409_916_329,
    0.796_666_477_413_626_7,
    0.960_289_856_497_536_3,
];
const GL8_W: [f64; 4] = [
    0.362_683_783_378_362,
    0.313_706_645_877_887_3,
    0.222_381_034_453_374_5,
    0.101_228_536_290_376_3,
];

/// Largest heading change over one quadrature sub-interval, rad.
const MAX_HEADING_STEP: f64 = 0.25;

impl Piece {
    fn curvature(&self, t: f64) -> f64 {
        self.k0 + (self.k1 - self.k0) * t / self.length
    }
    fn cant(&self, t: f64) -> f64 {
        self.p0 + (self.p1 - self.p0) * t / self.length
    }
    /// `∫₀ᵗ κ ds`.
    fn curvature_integral(&self, t: f64) -> f64 {
        self.k0 * t + 0.5 * (self.k1 - self.k0) * t * t / self.length
    }
    /// `∫₀ᵗ φ_se ds`.
    fn cant_integral(&self, t: f64) -> f64 {
        self.p0 * t + 0.5 * (self.p1 - self.p0) * t * t / self.length
    }
    fn heading(&self, t: f64) -> f64 {
        self.heading0 - self.curvature_integral(t)
    }
    fn position(&self, t: f64) -> (f64, f64) {
        if t <= 0.0 {
            return (self.x0, self.y0);
        }
        let turn = (self.k0.abs() + self.k1.abs()) * t;
        // The cast is of a small positive integer: `turn` is finite and the count is capped.
        let n = ((turn / MAX_HEADING_STEP).ceil().min(1.0e6) as usize).max(1);
        let h = t / n as f64;
        let (mut sx, mut sy) = (0.0, 0.0);
        for j in 0..n {
            let mid = (j as f64 + 0.5) * h;
            for (xi, wi) in GL8_X.iter().zip(GL8_W.iter()) {
                for sgn in [-1.0, 1.0] {
                    let th = self.heading(mid + sgn * xi * 0.5 * h);
                    sx += wi * th.cos();
                    sy += wi * th.sin();
                }
            }
        }
        (self.x0 + 0.5 * h * sx, self.y0 + 0.5 * h * sy)
    }
}

/// A validated route: sections in travel order with their compiled linear pieces.
///
/// Serialises as its [`RouteBuilder`] and is validated again when deserialised.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RouteBuilder", into = "RouteBuilder")]
pub struct Route {
    start: f64,
    end: f64,
    sections: Vec<Section>,
    pieces: Vec<Piece>,
}

impl TryFrom<RouteBuilder> for Route {
    type Error = TrackError;
    fn try_from(builder: RouteBuilder) -> Result<Self, TrackError> {
        builder.build()
    }
}

impl From<Route> for RouteBuilder {
    fn from(route: Route) -> Self {
        RouteBuilder {
            start: route.start,
            sections: route.sections,
        }
    }
}

impl Route {
    /// Start a [`RouteBuilder`].
    pub fn builder() -> RouteBuilder {
        RouteBuilder::new()
    }

    /// Distance coordinate of the route's start, m.
    pub fn start(&self) -> f64 {
        self.start
    }

    /// Distance coordinate of the route's end, m.
    pub fn end(&self) -> f64 {
        self.end
    }

    /// The sections, as given to the builder.
    pub fn sections(&self) -> &[Section] {
        &self.sections
    }

    /// Distance coordinate at which section `index` starts, m (`None` past the last section).
    pub fn section_start(&self, index: usize) -> Option<f64> {
        self.pieces.get(index).map(|p| p.s0)
    }

    fn locate(&self, what: &'static str, s: f64) -> Result<(&Piece, f64), TrackError> {
        let out = || TrackError::OutOfRange {
            what,
            s,
            start: self.start,
            end: self.end,
        };
        if !s.is_finite() || s < self.start || s > self.end {
            return Err(out());
        }
        // The last piece whose start is at or before `s`.
        let i = self.pieces.partition_point(|p| p.s0 <= s).saturating_sub(1);
        let p = self.pieces.get(i).ok_or_else(out)?;
        Ok((p, (s - p.s0).clamp(0.0, p.length)))
    }

    /// Curvature, superelevation and their slopes at `s`.
    pub fn state(&self, s: f64) -> Result<TrackState, TrackError> {
        let (p, t) = self.locate("s", s)?;
        Ok(TrackState {
            curvature: p.curvature(t),
            curvature_slope: (p.k1 - p.k0) / p.length,
            cant: p.cant(t),
            cant_slope: (p.p1 - p.p0) / p.length,
        })
    }

    /// Curvature `κ(s)`, 1/m.
    pub fn curvature(&self, s: f64) -> Result<f64, TrackError> {
        Ok(self.state(s)?.curvature)
    }

    /// `dκ/ds` at `s`, 1/m².
    pub fn curvature_slope(&self, s: f64) -> Result<f64, TrackError> {
        Ok(self.state(s)?.curvature_slope)
    }

    /// Superelevation `φ_se(s)`, rad.
    pub fn cant(&self, s: f64) -> Result<f64, TrackError> {
        Ok(self.state(s)?.cant)
    }

    /// `dφ_se/ds` at `s`, rad/m.
    pub fn cant_slope(&self, s: f64) -> Result<f64, TrackError> {
        Ok(self.state(s)?.cant_slope)
    }

    /// Heading `θ(s) = −∫_{start}^{s} κ ds` of the centreline, rad (exact).
    pub fn heading(&self, s: f64) -> Result<f64, TrackError> {
        let (p, t) = self.locate("s", s)?;
        Ok(p.heading(t))
    }

    /// Position and heading of the centreline at `s`.
    pub fn point(&self, s: f64) -> Result<TrackPoint, TrackError> {
        let (p, t) = self.locate("s", s)?;
        let (x, y) = p.position(t);
        Ok(TrackPoint {
            x,
            y,
            heading: p.heading(t),
        })
    }

    /// Lateral offset `Y(s)` of the centreline from the initial tangent line, m (positive left).
    pub fn lateral_offset(&self, s: f64) -> Result<f64, TrackError> {
        Ok(self.point(s)?.y)
    }

    /// Pose of the local track frame at `s_to` seen from the local track frame at `s_from`:
    /// `yaw = θ(s_to) − θ(s_from)` and the origin offset rotated into the `s_from` frame,
    /// `(x, y) = R(−θ(s_from)) (P(s_to) − P(s_from))`.
    ///
    /// The exact relation between bodies described in their own track frames
    /// (`docs/formulation.md`, §3; compiled models use a first-order form of it, derived in the
    /// compiler): on a constant curve with `d = s_to − s_from`,
    /// `yaw = −κd`, `x = sin(κd)/κ`, `y = −(1 − cos κd)/κ ≈ −κd²/2` (toward the inside of a
    /// right-hand curve); on spirals it follows from the integrated heading.
    pub fn relative_pose(&self, s_from: f64, s_to: f64) -> Result<RelativePose, TrackError> {
        let a = self.point(s_from)?;
        let b = self.point(s_to)?;
        let (dx, dy) = (b.x - a.x, b.y - a.y);
        let (sn, cs) = a.heading.sin_cos();
        Ok(RelativePose {
            x: cs * dx + sn * dy,
            y: -sn * dx + cs * dy,
            yaw: b.heading - a.heading,
        })
    }

    /// Exact `∫_{s1}^{s2} κ ds`, rad: the change of heading toward the right between the two
    /// positions (negative when `s2 < s1`).
    pub fn curvature_integral(&self, s1: f64, s2: f64) -> Result<f64, TrackError> {
        let (p1, t1) = self.locate("s1", s1)?;
        let (p2, t2) = self.locate("s2", s2)?;
        // Heading is −∫κ, accumulated exactly piece by piece.
        Ok(p1.heading(t1) - p2.heading(t2))
    }

    /// Exact `∫_{s1}^{s2} φ_se ds`, rad·m.
    pub fn cant_integral(&self, s1: f64, s2: f64) -> Result<f64, TrackError> {
        let a = self.cant_integral_from_start("s1", s1)?;
        let b = self.cant_integral_from_start("s2", s2)?;
        Ok(b - a)
    }

    fn cant_integral_from_start(&self, what: &'static str, s: f64) -> Result<f64, TrackError> {
        let (p, t) = self.locate(what, s)?;
        let before: f64 = self
            .pieces
            .iter()
            .take_while(|q| q.s0 < p.s0)
            .map(|q| q.cant_integral(q.length))
            .sum();
        Ok(before + p.cant_integral(t))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::track::geometry::{
        curvature_from_degree, superelevation_from_height, CurveDirection, DegreeDefinition,
        STANDARD_RAIL_SPACING,
    };
    use crate::track::units::{FOOT, INCH};

    /// The seed's dynamic-curving route: 150 ft entry spiral into a 10° curve with 6 in of
    /// superelevation, then an exit spiral.
    fn seed_route() -> (Route, f64, f64, f64) {
        let k =
            curvature_from_degree(10.0, DegreeDefinition::Chord, CurveDirection::Right).unwrap();
        let phi = superelevation_from_height(6.0 * INCH, STANDARD_RAIL_SPACING).unwrap();
        let ls = 150.0 * FOOT;
        let r = Route::builder()
            .start_at(-30.0)
            .tangent(50.0)
            .spiral(ls)
            .curve(100.0, k, phi)
            .spiral(ls)
            .tangent(50.0)
            .build()
            .unwrap();
        (r, k, phi, ls)
    }

    /// Spiral continuity: κ, φ_se, heading and position are continuous at every joint (the
    /// values at ε = 1e-9 m on either side differ by the change over 2ε, plus round-off), the
    /// spiral rates are the
    /// closed-form ramps `κ/L_s` and `φ/L_s`, and the rates are right-continuous at joints.
    #[test]
    fn spiral_continuity() {
        let (r, k, phi, ls) = seed_route();
        let eps = 1e-9;
        for i in 1..r.sections().len() {
            let sj = r.section_start(i).unwrap();
            let a = r.state(sj - eps).unwrap();
            let b = r.state(sj + eps).unwrap();
            assert!(
                (a.curvature - b.curvature).abs() < 1e-12,
                "κ jump at joint {i}"
            );
            assert!((a.cant - b.cant).abs() < 1e-11, "φ jump at joint {i}");
            let pa = r.point(sj - eps).unwrap();
            let pb = r.point(sj + eps).unwrap();
            assert!((pa.heading - pb.heading).abs() < 2.0 * eps * a.curvature.abs() + 1e-14);
            // Across the 2ε gap the centreline advances 2ε along its heading.
            assert!(
                (pb.x - pa.x - 2.0 * eps * pa.heading.cos()).abs() < 1e-11,
                "x at joint {i}"
            );
            assert!(
                (pb.y - pa.y - 2.0 * eps * pa.heading.sin()).abs() < 1e-11,
                "y at joint {i}"
            );
        }
        let s_sp = r.section_start(1).unwrap();
        assert_eq!(s_sp, 20.0);
        let st = r.state(s_sp).unwrap();
        assert!((st.curvature_slope - k / ls).abs() < 1e-15);
        assert!((st.cant_slope - phi / ls).abs() < 1e-15);
        let mid = r.state(s_sp + 0.5 * ls).unwrap();
        assert!((mid.curvature - 0.5 * k).abs() < 1e-14);
        assert!((mid.cant - 0.5 * phi).abs() < 1e-14);
        let exit = r.state(r.section_start(3).unwrap()).unwrap();
        assert!((exit.curvature_slope + k / ls).abs() < 1e-15);
        assert!((exit.curvature - k).abs() < 1e-15);
        assert_eq!(r.state(r.end()).unwrap().curvature, 0.0);
    }

    /// `∫κ ds` over a linear spiral from 0 to κ in L is κL/2 (closed form); over a part of it,
    /// `κ₀ t + (κ₁ − κ₀) t²/(2L)` between the two ends; over the whole route, κ(L_s + L_c).
    /// Tolerance 1e-14 rad (round-off).
    #[test]
    fn curvature_integral_over_spiral_matches_closed_form() {
        let (r, k, phi, ls) = seed_route();
        let s1 = r.section_start(1).unwrap();
        let s2 = r.section_start(2).unwrap();
        assert!((r.curvature_integral(s1, s2).unwrap() - 0.5 * k * ls).abs() < 1e-14);
        let (t1, t2) = (10.0, 30.0);
        let expect = 0.5 * k * (t2 * t2 - t1 * t1) / ls;
        assert!((r.curvature_integral(s1 + t1, s1 + t2).unwrap() - expect).abs() < 1e-14);
        assert!((r.curvature_integral(s1 + t2, s1 + t1).unwrap() + expect).abs() < 1e-14);
        let total = r.curvature_integral(r.start(), r.end()).unwrap();
        assert!((total - k * (ls + 100.0)).abs() < 1e-13);
        assert!((r.heading(r.end()).unwrap() + total).abs() < 1e-13);
        let c = r.cant_integral(s1, s2 + 100.0).unwrap();
        assert!((c - phi * (0.5 * ls + 100.0)).abs() < 1e-13);
    }

    /// Centreline of a constant curve starting on the axis: `X = sin(κs)/κ`,
    /// `Y = −(1 − cos κs)/κ` (circle of radius 1/κ to the right). Checked over half a circle
    /// of R = 100 m to 1e-9 m.
    #[test]
    fn circular_arc_position_matches_closed_form() {
        let k = 0.01;
        let len = std::f64::consts::PI / k;
        let r = Route::builder().curve(len, k, 0.0).build().unwrap();
        for s in [0.0, 1.0, 37.5, 100.0, 250.0, len] {
            let p = r.point(s).unwrap();
            assert!((p.x - (k * s).sin() / k).abs() < 1e-9, "x at {s}");
            assert!((p.y + (1.0 - (k * s).cos()) / k).abs() < 1e-9, "y at {s}");
            assert!((p.heading + k * s).abs() < 1e-14);
        }
    }

    /// Centreline of a linear spiral from tangent (clothoid, κ = c t): Fresnel-integral series
    /// `X = t − c²t⁵/40 + c⁴t⁹/3456 − c⁶t¹³/599040 + …`,
    /// `Y = −(c t³/6 − c³t⁷/336 + c⁵t¹¹/42240 − c⁷t¹⁵/9676800 + …)` (the Euler-spiral expansion,
    /// term n of `∫cos(ct²/2)` being `(−1)ⁿ c²ⁿ t⁴ⁿ⁺¹ / (2²ⁿ (2n)! (4n+1))`). For the seed spiral
    /// (κ from 0 to 1/174.86 m in 45.72 m, end heading 0.131 rad) the omitted terms are below
    /// 1e-11 m; tolerance 1e-9 m.
    #[test]
    fn spiral_position_matches_fresnel_series() {
        let (r, k, _, ls) = seed_route();
        let s1 = r.section_start(1).unwrap();
        let p0 = r.point(s1).unwrap();
        assert!(p0.y.abs() < 1e-15 && (p0.x - 50.0).abs() < 1e-12);
        let c = k / ls;
        for t in [5.0, 20.0, ls] {
            let p = r.point(s1 + t).unwrap();
            let x = t - c * c * t.powi(5) / 40.0 + c.powi(4) * t.powi(9) / 3456.0
                - c.powi(6) * t.powi(13) / 599_040.0;
            let y = -(c * t.powi(3) / 6.0 - c.powi(3) * t.powi(7) / 336.0
                + c.powi(5) * t.powi(11) / 42240.0
                - c.powi(7) * t.powi(15) / 9_676_800.0);
            assert!(
                (p.x - 50.0 - x).abs() < 1e-9,
                "x at t = {t}: {} vs {x}",
                p.x - 50.0
            );
            assert!((p.y - y).abs() < 1e-9, "y at t = {t}: {} vs {y}", p.y);
        }
    }

    /// Route validation: every invalid field is a typed error naming the section and field.
    #[test]
    fn route_errors_name_the_field() {
        assert_eq!(Route::builder().build(), Err(TrackError::EmptyRoute));
        assert!(matches!(
            Route::builder().tangent(10.0).tangent(-1.0).build(),
            Err(TrackError::InvalidSection {
                index: 1,
                kind: "tangent",
                field: "length (m)",
                ..
            })
        ));
        assert!(matches!(
            Route::builder().curve(10.0, f64::NAN, 0.0).build(),
            Err(TrackError::InvalidSection {
                index: 0,
                field: "curvature (1/m)",
                ..
            })
        ));
        assert!(matches!(
            Route::builder().curve(10.0, 0.01, 2.0).build(),
            Err(TrackError::InvalidSection {
                index: 0,
                field: "cant (rad)",
                ..
            })
        ));
        assert!(matches!(
            Route::builder().spiral(f64::INFINITY).build(),
            Err(TrackError::InvalidSection {
                kind: "spiral",
                field: "length (m)",
                ..
            })
        ));
        assert_eq!(
            Route::builder()
                .tangent(5.0)
                .spiral(10.0)
                .spiral(10.0)
                .build(),
            Err(TrackError::AdjacentSpirals { index: 1 })
        );
        assert!(matches!(
            Route::builder().start_at(f64::NAN).tangent(1.0).build(),
            Err(TrackError::InvalidArgument {
                what: "route start (m)",
                ..
            })
        ));
        let r = Route::builder().tangent(10.0).build().unwrap();
        assert!(matches!(
            r.curvature(10.5),
            Err(TrackError::OutOfRange { what: "s", .. })
        ));
        assert!(matches!(
            r.curvature(f64::NAN),
            Err(TrackError::OutOfRange { .. })
        ));
        assert!(matches!(
            r.curvature_integral(0.0, -1.0),
            Err(TrackError::OutOfRange { what: "s2", .. })
        ));
    }

    /// Relative pose of local frames on a constant curve (R = 174.86 m, frames 1.3 m and 9.5 m
    /// apart, the half wheelbase and half truck-centre distance of a typical car) against the
    /// closed form `yaw = −κd`, `x = sin(κd)/κ`, `y = −(1 − cos κd)/κ`, to 1e-10; and the
    /// first-order lateral offset `−κd²/2` of `docs/formulation.md` within its `κ³d⁴/24` remainder.
    /// The frames are placed after a tangent and a spiral so the reference frame is not the
    /// route's start.
    #[test]
    fn relative_pose_on_curve_matches_closed_form() {
        let (r, k, _, _) = seed_route();
        let s0 = r.section_start(2).unwrap() + 20.0;
        for d in [1.3, -1.3, 9.5, -9.5] {
            let p = r.relative_pose(s0, s0 + d).unwrap();
            assert!((p.yaw + k * d).abs() < 1e-12);
            assert!((p.x - (k * d).sin() / k).abs() < 1e-10, "x for d = {d}");
            assert!(
                (p.y + (1.0 - (k * d).cos()) / k).abs() < 1e-10,
                "y for d = {d}"
            );
            let first_order = -0.5 * k * d * d;
            assert!((p.y - first_order).abs() <= k.powi(3) * d.powi(4) / 24.0 * 1.01 + 1e-12);
        }
    }

    /// A route serialises as its sections and is re-validated on loading.
    #[test]
    fn route_serde_round_trip_revalidates() {
        let (r, ..) = seed_route();
        let json = serde_json::to_string(&r).unwrap();
        let back: Route = serde_json::from_str(&json).unwrap();
        assert_eq!(back, r);
        let bad = r#"{"sections": [{"kind": "tangent", "length": -3.0}]}"#;
        let err = serde_json::from_str::<Route>(bad).unwrap_err().to_string();
        assert!(err.contains("route section 0 (tangent)"), "{err}");
    }

    proptest::proptest! {
        /// Slow-path check of the compiled route: on random routes, central differences of the
        /// heading and of the position (h = 1e-4 m) reproduce `dθ/ds = −κ`,
        /// `dX/ds = cos θ`, `dY/ds = sin θ` (truncation `h²κ'` below 1e-9), and `∫κ` is
        /// additive over an intermediate point.
        #[test]
        fn route_derivatives_match_integrals(
            lens in proptest::collection::vec(5.0..200.0f64, 3),
            k in -0.02..0.02f64,
            phi in -0.1..0.1f64,
            frac in 0.0..1.0f64,
            frac2 in 0.0..1.0f64,
        ) {
            let r = Route::builder()
                .tangent(lens[0]).spiral(lens[1]).curve(lens[2], k, phi).spiral(lens[1])
                .build().unwrap();
            let h = 1e-4;
            let s = h + frac * (r.end() - 2.0 * h);
            let (a, b, c) = (r.point(s - h).unwrap(), r.point(s).unwrap(), r.point(s + h).unwrap());
            let kap = r.curvature(s).unwrap();
            proptest::prop_assert!(((c.heading - a.heading) / (2.0 * h) + kap).abs() < 1e-9);
            proptest::prop_assert!(((c.x - a.x) / (2.0 * h) - b.heading.cos()).abs() < 1e-8);
            proptest::prop_assert!(((c.y - a.y) / (2.0 * h) - b.heading.sin()).abs() < 1e-8);
            let s2 = frac2 * r.end();
            let whole = r.curvature_integral(0.0, r.end()).unwrap();
            let parts = r.curvature_integral(0.0, s2).unwrap() + r.curvature_integral(s2, r.end()).unwrap();
            proptest::prop_assert!((whole - parts).abs() < 1e-13);
        }
    }

    /// A spiral at either end of the route ramps from or to tangent values.
    #[test]
    fn spirals_at_route_ends_adjoin_tangent_values() {
        let r = Route::builder()
            .spiral(20.0)
            .curve(10.0, 0.01, 0.05)
            .spiral(40.0)
            .build()
            .unwrap();
        assert_eq!(r.curvature(0.0).unwrap(), 0.0);
        assert!((r.curvature(10.0).unwrap() - 0.005).abs() < 1e-15);
        assert!((r.cant(50.0).unwrap() - 0.025).abs() < 1e-15);
        assert_eq!(r.cant(r.end()).unwrap(), 0.0);
    }
}
