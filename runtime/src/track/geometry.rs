//! Curve and superelevation relations: degree of curve, radius and signed curvature; rail height
//! difference and superelevation angle; balance speed; cant deficiency.
//!
//! # Degree of curve
//!
//! US practice names a curve by its degree `D`. Two definitions exist (AREMA *Manual for Railway
//! Engineering*, ch. 5):
//!
//! * **chord** (railway) definition, used by Nagurka (1983, nomenclature): `D` is the angle
//!   subtended by a 100 ft *chord*, so `R = 50 ft / sin(D/2)`;
//! * **arc** (highway) definition: `D` is the angle subtended by a 100 ft *arc*, so
//!   `R = (180/π)·100 ft / D = 5729.58 ft / D` (with `D` in degrees).
//!
//! They differ by `(D/2)/sin(D/2) − 1 ≈ D²/24` (D in rad): 0.13 % at 10°, 0.5 % at 20°.
//! [`DegreeDefinition::Chord`] is the project default because it is the seed's.
//!
//! # Superelevation
//!
//! A rail height difference `h` (left rail above right, m) over a rail-centre spacing `b`
//! (m; the distance between the two rail-head contact lines across which `h` is measured) tilts
//! the track plane by `φ_se = asin(h / b)`. The spacing is a parameter of every function that
//! needs it. The project default is [`STANDARD_RAIL_SPACING`] = 1.500 m: the 1435 mm standard
//! gauge plus one rail-head width (about 65–75 mm), rounded as in European practice. US practice
//! (AREMA's `E = 0.0007 D V²`) corresponds to an effective spacing of 60 in = 1.524 m,
//! [`AREMA_RAIL_SPACING`]; some authors measure the height over the gauge itself,
//! [`STANDARD_GAUGE`] = 1.435 m.
//!
//! # Balance speed and cant deficiency
//!
//! A vehicle at speed `V` on curvature `κ` needs the lateral acceleration `V²κ`. In the canted
//! track plane the net (unbalanced) lateral acceleration, positive toward `+y` (outward for
//! `κ > 0`), is
//!
//! ```text
//!     a_u = V²κ cos φ_se − g sin φ_se = √(g² + V⁴κ²) · sin φ_d,
//!     φ_d = atan(V²κ/g) − φ_se            (cant deficiency, exact form),
//! ```
//!
//! which vanishes at the **balance speed** `V_b = √(g R tan φ_se) = √(g tan φ_se / κ)`. The
//! analyses (balance speeds, the steady case's reported cant deficiency) use these exact forms;
//! the DSL's `cant_deficiency(BODY)` built-in, which the truck models use for their quasi-static
//! load transfer, is the small-angle `V²κ/g − φ_se` (see `docs/formulation.md`). The small-angle forms `V_b ≈ √(g R φ_se)` and `φ_d ≈ V²κ/g − φ_se` are
//! offered for comparison ([`balance_speed_small_angle`]); for 6 in over 1.5 m they differ from the
//! exact ones by 0.17 % in speed.
//!
//! The cant deficiency expressed as a rail height is the height that would have to be added to
//! the actual one to balance the curve at `V`: `h_d = b (sin φ_b − sin φ_se)` with
//! `φ_b = atan(V²κ/g)`, so that `h + h_d` is the balancing height.
//!
//! `g` is [`crate::GRAVITY`] (standard gravity).

use super::error::{finite, positive};
use super::units::FOOT;
use super::TrackError;
use crate::GRAVITY;

/// Project default rail-centre spacing, m: 1435 mm standard gauge plus a rail-head width,
/// rounded (the value used by European cant definitions, e.g. EN 13803).
pub const STANDARD_RAIL_SPACING: f64 = 1.5;

/// Effective rail spacing of US practice, m: 60 in, the spacing implied by AREMA's equilibrium
/// elevation formula `E = 0.0007 D V²` (E in inches, D in degrees, V in mph).
pub const AREMA_RAIL_SPACING: f64 = 60.0 * super::units::INCH;

/// Standard track gauge, m (1435 mm = 4 ft 8½ in, measured between the rail-head gauge faces).
pub const STANDARD_GAUGE: f64 = 1.435;

/// Length of the chord or arc that defines the degree of curve, m (100 ft).
const DEGREE_BASE_LENGTH: f64 = 100.0 * FOOT;

/// Which definition of the degree of curve a value uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DegreeDefinition {
    /// Angle subtended by a 100 ft chord: `R = 50 ft / sin(D/2)` (railway practice, Nagurka 1983).
    Chord,
    /// Angle subtended by a 100 ft arc: `R = 5729.58 ft / D` (highway practice).
    Arc,
}

/// Hand of a curve in the direction of travel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CurveDirection {
    /// Curve to the right: `κ > 0`, the left rail is the outer rail.
    Right,
    /// Curve to the left: `κ < 0`, the right rail is the outer rail.
    Left,
}

impl CurveDirection {
    /// `+1` for a right-hand curve, `−1` for a left-hand one.
    pub fn sign(self) -> f64 {
        match self {
            CurveDirection::Right => 1.0,
            CurveDirection::Left => -1.0,
        }
    }
}

/// Radius (m) of a curve of `degrees` degrees under the given definition.
///
/// `degrees` must be finite and in `(0, 180)` for the chord definition (a chord cannot subtend
/// more), `(0, 360)` for the arc definition.
pub fn radius_from_degree(degrees: f64, definition: DegreeDefinition) -> Result<f64, TrackError> {
    let d = positive("degree of curve D (deg)", degrees)?;
    let max = match definition {
        DegreeDefinition::Chord => 180.0,
        DegreeDefinition::Arc => 360.0,
    };
    if d >= max {
        return Err(TrackError::InvalidArgument {
            what: "degree of curve D (deg)",
            value: d,
            reason: "must be below 180 (chord definition) or 360 (arc definition)",
        });
    }
    let half = 0.5 * d.to_radians();
    Ok(match definition {
        DegreeDefinition::Chord => 0.5 * DEGREE_BASE_LENGTH / half.sin(),
        DegreeDefinition::Arc => 0.5 * DEGREE_BASE_LENGTH / half,
    })
}

/// Degree of curve (degrees) of a curve of radius `radius` (m) under the given definition.
pub fn degree_from_radius(radius: f64, definition: DegreeDefinition) -> Result<f64, TrackError> {
    let r = positive("radius R (m)", radius)?;
    let x = 0.5 * DEGREE_BASE_LENGTH / r;
    match definition {
        DegreeDefinition::Chord => {
            if x > 1.0 {
                return Err(TrackError::InvalidArgument {
                    what: "radius R (m)",
                    value: r,
                    reason: "must be at least 50 ft (15.24 m) for the chord definition",
                });
            }
            Ok(2.0 * x.asin().to_degrees())
        }
        DegreeDefinition::Arc => Ok(2.0 * x.to_degrees()),
    }
}

/// Signed curvature (1/m) of a curve of radius `radius` (m) in direction `direction`.
pub fn curvature_from_radius(radius: f64, direction: CurveDirection) -> Result<f64, TrackError> {
    let r = positive("radius R (m)", radius)?;
    Ok(direction.sign() / r)
}

/// Signed curvature (1/m) of a `degrees`-degree curve in direction `direction`.
pub fn curvature_from_degree(
    degrees: f64,
    definition: DegreeDefinition,
    direction: CurveDirection,
) -> Result<f64, TrackError> {
    Ok(direction.sign() / radius_from_degree(degrees, definition)?)
}

/// Superelevation angle (rad) from the height `height` (m) of the left rail above the right one,
/// measured over the rail-centre spacing `rail_spacing` (m): `φ_se = asin(h / b)`. A negative
/// height (right rail higher) gives a negative angle.
pub fn superelevation_from_height(height: f64, rail_spacing: f64) -> Result<f64, TrackError> {
    let h = finite("rail height difference h (m)", height)?;
    let b = positive("rail spacing b (m)", rail_spacing)?;
    if h.abs() >= b {
        return Err(TrackError::InvalidArgument {
            what: "rail height difference h (m)",
            value: h,
            reason: "must be smaller in magnitude than the rail spacing",
        });
    }
    Ok((h / b).asin())
}

/// [`superelevation_from_height`] with the height in inches (US practice, e.g. the seed's 6 in).
pub fn superelevation_from_inches(height_in: f64, rail_spacing: f64) -> Result<f64, TrackError> {
    superelevation_from_height(height_in * super::units::INCH, rail_spacing)
}

/// [`superelevation_from_height`] with the height in millimetres (European practice).
pub fn superelevation_from_mm(height_mm: f64, rail_spacing: f64) -> Result<f64, TrackError> {
    superelevation_from_height(height_mm * super::units::MILLIMETRE, rail_spacing)
}

/// Rail height difference (m, left above right) of a superelevation angle `cant` (rad) over the
/// rail spacing `rail_spacing` (m): `h = b sin φ_se`.
pub fn height_from_superelevation(cant: f64, rail_spacing: f64) -> Result<f64, TrackError> {
    let phi = check_cant(cant)?;
    let b = positive("rail spacing b (m)", rail_spacing)?;
    Ok(b * phi.sin())
}

/// Balance (equilibrium) speed, m/s, exact form `V_b = √(g tan φ_se / κ)`: the speed at which the
/// unbalanced lateral acceleration in the track plane vanishes. This is the form the project
/// uses. Requires `κ ≠ 0` and `φ_se` of the same sign as `κ` (a curve canted toward its inside);
/// `φ_se = 0` gives `V_b = 0`.
pub fn balance_speed(curvature: f64, cant: f64) -> Result<f64, TrackError> {
    let (k, phi) = check_balance(curvature, cant)?;
    Ok((GRAVITY * phi.tan() / k).sqrt())
}

/// Balance speed, m/s, small-angle form `V_b ≈ √(g φ_se / κ)`, for comparison with older
/// references; [`balance_speed`] is the one the project uses.
pub fn balance_speed_small_angle(curvature: f64, cant: f64) -> Result<f64, TrackError> {
    let (k, phi) = check_balance(curvature, cant)?;
    Ok((GRAVITY * phi / k).sqrt())
}

/// Cant deficiency angle, rad, exact form `φ_d = atan(V²κ/g) − φ_se`. Positive when the vehicle
/// runs faster than the balance speed (net lateral acceleration outward).
pub fn cant_deficiency(speed: f64, curvature: f64, cant: f64) -> Result<f64, TrackError> {
    let v = finite("speed V (m/s)", speed)?;
    let k = finite("curvature κ (1/m)", curvature)?;
    let phi = check_cant(cant)?;
    Ok((v * v * k / GRAVITY).atan() - phi)
}

/// Cant deficiency as a rail height, m: `h_d = b (sin φ_b − sin φ_se)` with `φ_b = atan(V²κ/g)`
/// the balancing angle, i.e. the height to add to the actual cant to balance the curve at `V`.
pub fn cant_deficiency_height(
    speed: f64,
    curvature: f64,
    cant: f64,
    rail_spacing: f64,
) -> Result<f64, TrackError> {
    let v = finite("speed V (m/s)", speed)?;
    let k = finite("curvature κ (1/m)", curvature)?;
    let phi = check_cant(cant)?;
    let b = positive("rail spacing b (m)", rail_spacing)?;
    Ok(b * ((v * v * k / GRAVITY).atan().sin() - phi.sin()))
}

/// Speed, m/s, at which a curve of curvature `curvature` and superelevation `cant` runs with the
/// cant deficiency `deficiency` (rad): the inverse of [`cant_deficiency`],
/// `V = √(g tan(φ_se + φ_d) / κ)`.
pub fn speed_from_cant_deficiency(
    curvature: f64,
    cant: f64,
    deficiency: f64,
) -> Result<f64, TrackError> {
    let k = finite("curvature κ (1/m)", curvature)?;
    let phi = check_cant(cant)?;
    let d = finite("cant deficiency φ_d (rad)", deficiency)?;
    let total = phi + d;
    if k == 0.0 {
        return Err(TrackError::InvalidArgument {
            what: "curvature κ (1/m)",
            value: k,
            reason:
                "must be non-zero: on tangent track the cant deficiency does not depend on speed",
        });
    }
    if total.abs() >= 0.5 * std::f64::consts::PI {
        return Err(TrackError::InvalidArgument {
            what: "cant deficiency φ_d (rad)",
            value: d,
            reason: "φ_se + φ_d must lie in (−π/2, π/2)",
        });
    }
    let v2 = GRAVITY * total.tan() / k;
    if v2 < 0.0 {
        return Err(TrackError::InvalidArgument {
            what: "cant deficiency φ_d (rad)",
            value: d,
            reason: "φ_se + φ_d must have the sign of the curvature (no real speed otherwise)",
        });
    }
    Ok(v2.sqrt())
}

/// Unbalanced lateral acceleration in the track plane, m/s², positive toward `+y`:
/// `a_u = V²κ cos φ_se − g sin φ_se`.
pub fn unbalanced_lateral_acceleration(
    speed: f64,
    curvature: f64,
    cant: f64,
) -> Result<f64, TrackError> {
    let v = finite("speed V (m/s)", speed)?;
    let k = finite("curvature κ (1/m)", curvature)?;
    let phi = check_cant(cant)?;
    Ok(v * v * k * phi.cos() - GRAVITY * phi.sin())
}

fn check_cant(cant: f64) -> Result<f64, TrackError> {
    let phi = finite("superelevation φ_se (rad)", cant)?;
    if phi.abs() >= 0.5 * std::f64::consts::PI {
        return Err(TrackError::InvalidArgument {
            what: "superelevation φ_se (rad)",
            value: phi,
            reason: "must lie in (−π/2, π/2)",
        });
    }
    Ok(phi)
}

fn check_balance(curvature: f64, cant: f64) -> Result<(f64, f64), TrackError> {
    let k = finite("curvature κ (1/m)", curvature)?;
    let phi = check_cant(cant)?;
    if k == 0.0 {
        return Err(TrackError::NoBalanceSpeed {
            curvature: k,
            cant: phi,
            reason: "tangent track has no balance speed",
        });
    }
    if phi * k < 0.0 {
        return Err(TrackError::NoBalanceSpeed {
            curvature: k,
            cant: phi,
            reason: "the track is canted toward the outside of the curve",
        });
    }
    Ok((k, phi))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::track::units::{FOOT_PER_SECOND, INCH, MPH};

    fn ft(x_m: f64) -> f64 {
        x_m / FOOT
    }

    /// Degree of curve, chord definition (Nagurka 1983 nomenclature; AREMA ch. 5):
    /// `R = 50 ft / sin(D/2)`. Closed-form values, evaluated independently to 6 digits:
    /// 2.5° → 2292.01 ft, 5° → 1146.28 ft, 10° → 573.686 ft (= 174.859 m, the brief's
    /// 573.69 ft = 174.86 m), 20° → 287.939 ft. Tolerance 0.01 ft (rounding of the reference).
    #[test]
    fn chord_degree_of_curve_matches_closed_form() {
        let cases = [
            (2.5, 2292.013),
            (5.0, 1146.279),
            (10.0, 573.686),
            (20.0, 287.939),
        ];
        for (d, r_ft) in cases {
            let r = radius_from_degree(d, DegreeDefinition::Chord).unwrap();
            assert!((ft(r) - r_ft).abs() < 0.01, "D = {d}: R = {} ft", ft(r));
        }
        let r10 = radius_from_degree(10.0, DegreeDefinition::Chord).unwrap();
        assert!((r10 - 174.86).abs() < 0.005, "10 deg: R = {r10} m");
    }

    /// Arc definition: `R = 5729.58 ft / D` (AREMA ch. 5). 10° → 572.958 ft; it lies below the
    /// chord radius by the factor `(D/2)/sin(D/2)`: 0.127 % at 10°.
    #[test]
    fn arc_degree_of_curve_matches_closed_form() {
        for d in [2.5, 5.0, 10.0, 20.0] {
            let r = radius_from_degree(d, DegreeDefinition::Arc).unwrap();
            // 5729.578 is 18000/π rounded to 7 digits (error 5e-5 ft before division by D).
            assert!(
                (ft(r) - 5729.578 / d).abs() < 1e-4,
                "D = {d}: R = {} ft",
                ft(r)
            );
        }
        let chord = radius_from_degree(10.0, DegreeDefinition::Chord).unwrap();
        let arc = radius_from_degree(10.0, DegreeDefinition::Arc).unwrap();
        assert!((chord / arc - 1.00127).abs() < 1e-5);
    }

    /// `degree_from_radius` inverts `radius_from_degree` (to round-off) for both definitions, and
    /// the curvature sign follows the convention: right-hand curve `κ > 0`.
    #[test]
    fn degree_radius_round_trip_and_sign() {
        for def in [DegreeDefinition::Chord, DegreeDefinition::Arc] {
            for d in [0.5, 2.5, 10.0, 45.0] {
                let r = radius_from_degree(d, def).unwrap();
                assert!((degree_from_radius(r, def).unwrap() - d).abs() < 1e-10);
            }
        }
        let kr = curvature_from_degree(10.0, DegreeDefinition::Chord, CurveDirection::Right);
        let kl = curvature_from_degree(10.0, DegreeDefinition::Chord, CurveDirection::Left);
        assert!((kr.unwrap() - 1.0 / 174.859_39).abs() < 1e-8);
        assert!((kl.unwrap() + 1.0 / 174.859_39).abs() < 1e-8);
    }

    /// Balance speeds with 6 in of superelevation (the seed's case: "about 45 ft/s on a 10° curve
    /// and 90 ft/s on a 2.5° curve"). Closed form `V_b = √(g R tan asin(h/b))`, evaluated
    /// independently: with the project's b = 1.500 m, 43.417 ft/s (10°) and 86.783 ft/s (2.5°);
    /// small-angle form 43.342 and 86.633 ft/s. Tolerance 1e-3 ft/s.
    ///
    /// The seed's rounded values are reproduced within 3 ft/s when the height is referred to the
    /// gauge (b = 1.435 m: 44.401 and 88.748 ft/s), which is what a 1983 US analysis most likely
    /// did; with b = 1.5 m the 2.5° value is 3.2 ft/s below the seed's "90", so the check on the
    /// seed's rounding uses the gauge and the b = 1.5 m values are asserted as closed-form numbers.
    #[test]
    fn balance_speeds_six_inch_superelevation() {
        let h = 6.0 * INCH;
        let k10 =
            curvature_from_degree(10.0, DegreeDefinition::Chord, CurveDirection::Right).unwrap();
        let k25 =
            curvature_from_degree(2.5, DegreeDefinition::Chord, CurveDirection::Right).unwrap();
        let phi = superelevation_from_height(h, STANDARD_RAIL_SPACING).unwrap();
        let v10 = balance_speed(k10, phi).unwrap() / FOOT_PER_SECOND;
        let v25 = balance_speed(k25, phi).unwrap() / FOOT_PER_SECOND;
        assert!((v10 - 43.417).abs() < 1e-3, "10 deg: {v10} ft/s");
        assert!((v25 - 86.783).abs() < 1e-3, "2.5 deg: {v25} ft/s");
        let s10 = balance_speed_small_angle(k10, phi).unwrap() / FOOT_PER_SECOND;
        let s25 = balance_speed_small_angle(k25, phi).unwrap() / FOOT_PER_SECOND;
        assert!((s10 - 43.342).abs() < 1e-3 && (s25 - 86.633).abs() < 1e-3);

        let phi_g = superelevation_from_height(h, STANDARD_GAUGE).unwrap();
        let g10 = balance_speed(k10, phi_g).unwrap() / FOOT_PER_SECOND;
        let g25 = balance_speed(k25, phi_g).unwrap() / FOOT_PER_SECOND;
        assert!((g10 - 44.401).abs() < 1e-3 && (g25 - 88.748).abs() < 1e-3);
        assert!((g10 - 45.0).abs() < 3.0 && (g25 - 90.0).abs() < 3.0);
        // A left-hand curve canted the other way has the same balance speed.
        let vl = balance_speed(-k10, -phi).unwrap() / FOOT_PER_SECOND;
        assert!((vl - v10).abs() < 1e-12);
    }

    /// AREMA equilibrium elevation `E = 0.0007 D V²` (in, arc degrees, mph) is the small-angle
    /// balance relation with a 60 in spacing: `E = b V²κ/g`, whose exact coefficient is
    /// 7.0015e-4. Check 1° at 60 mph (E = 2.52 in) within the rounding of 0.0007 (0.05 %).
    #[test]
    fn arema_equilibrium_elevation() {
        let k = curvature_from_degree(1.0, DegreeDefinition::Arc, CurveDirection::Right).unwrap();
        let v = 60.0 * MPH;
        let phi_b = cant_deficiency(v, k, 0.0).unwrap();
        let e_small = AREMA_RAIL_SPACING * phi_b.tan() / INCH;
        let e_arema = 0.0007 * 1.0 * 60.0 * 60.0;
        assert!((e_small / e_arema - 1.0).abs() < 5e-4, "E = {e_small} in");
    }

    /// Cant deficiency identities: `a_u = √(g² + V⁴κ²) sin φ_d` (exact, from the definitions),
    /// zero deficiency at the balance speed, and `speed_from_cant_deficiency` inverting
    /// `cant_deficiency`; rail-height form `h_d = b (sin φ_b − sin φ_se)` adds to `h` to give the
    /// balancing height. Tolerance 1e-12 relative (round-off).
    #[test]
    fn cant_deficiency_identities() {
        let k = 1.0 / 300.0;
        let phi = superelevation_from_height(0.1, STANDARD_RAIL_SPACING).unwrap();
        let vb = balance_speed(k, phi).unwrap();
        assert!(cant_deficiency(vb, k, phi).unwrap().abs() < 1e-14);
        for v in [0.0, 10.0, 25.0, 40.0] {
            let d = cant_deficiency(v, k, phi).unwrap();
            let a = unbalanced_lateral_acceleration(v, k, phi).unwrap();
            let g = GRAVITY;
            let expect = (g * g + v.powi(4) * k * k).sqrt() * d.sin();
            assert!((a - expect).abs() < 1e-12 * g);
            if v > 0.0 {
                assert!((speed_from_cant_deficiency(k, phi, d).unwrap() - v).abs() < 1e-10 * v);
            }
            let hd = cant_deficiency_height(v, k, phi, STANDARD_RAIL_SPACING).unwrap();
            let hb = 0.1 + hd;
            let phib = superelevation_from_height(hb, STANDARD_RAIL_SPACING).unwrap();
            assert!((cant_deficiency(v, k, phib).unwrap()).abs() < 1e-12);
        }
    }

    /// Unit variants: 150 mm over 1.5 m is asin(0.1) = 0.100 167 rad; 6 in over 60 in likewise.
    #[test]
    fn superelevation_unit_variants() {
        let a = superelevation_from_mm(150.0, STANDARD_RAIL_SPACING).unwrap();
        let b = superelevation_from_inches(6.0, AREMA_RAIL_SPACING).unwrap();
        assert!((a - 0.100_167_421).abs() < 1e-9 && (b - a).abs() < 1e-15);
        let h = height_from_superelevation(a, STANDARD_RAIL_SPACING).unwrap();
        assert!((h - 0.15).abs() < 1e-15);
    }

    /// Bad input is a typed error naming the argument.
    #[test]
    fn invalid_arguments_are_typed_errors() {
        assert!(matches!(
            radius_from_degree(-1.0, DegreeDefinition::Chord),
            Err(TrackError::InvalidArgument {
                what: "degree of curve D (deg)",
                ..
            })
        ));
        assert!(matches!(
            radius_from_degree(200.0, DegreeDefinition::Chord),
            Err(TrackError::InvalidArgument { .. })
        ));
        assert!(matches!(
            superelevation_from_height(2.0, STANDARD_RAIL_SPACING),
            Err(TrackError::InvalidArgument {
                what: "rail height difference h (m)",
                ..
            })
        ));
        assert!(matches!(
            superelevation_from_height(0.1, 0.0),
            Err(TrackError::InvalidArgument {
                what: "rail spacing b (m)",
                ..
            })
        ));
        assert!(matches!(
            balance_speed(0.0, 0.1),
            Err(TrackError::NoBalanceSpeed { .. })
        ));
        assert!(matches!(
            balance_speed(0.01, -0.1),
            Err(TrackError::NoBalanceSpeed { .. })
        ));
        assert!(matches!(
            cant_deficiency(f64::NAN, 0.01, 0.0),
            Err(TrackError::InvalidArgument {
                what: "speed V (m/s)",
                ..
            })
        ));
        assert!(matches!(
            speed_from_cant_deficiency(0.01, 0.0, -0.1),
            Err(TrackError::InvalidArgument { .. })
        ));
        assert!(matches!(
            degree_from_radius(10.0, DegreeDefinition::Chord),
            Err(TrackError::InvalidArgument {
                what: "radius R (m)",
                ..
            })
        ));
    }
}
