//! A steady curving case as a user states it — curve as a degree of curve or a radius,
//! superelevation as a rail height in inches or millimetres, speed in m/s, ft/s, mph or as a
//! cant deficiency — resolved once to an SI [`CurveCase`]. The field names are those of the
//! command-line flags (`curve_deg` is `--curve-deg`).

use crate::steady::CurveCase;
use crate::units::{MPS_PER_FPS, MPS_PER_MPH};
use railcurve_runtime::track::geometry as tg;
use serde::{Deserialize, Serialize};

/// A case in the seed's units or SI; give one curve, at most one superelevation, one speed.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CaseSpec {
    /// Curve as a US degree of curve (chord definition, R = 50 ft / sin(D/2)); 0: tangent.
    pub curve_deg: Option<f64>,
    /// Curve radius, m; 0: tangent.
    pub radius_m: Option<f64>,
    /// Curve to the left instead of the right (the mirror image).
    pub left_hand: bool,
    /// Superelevation as a rail height difference, in.
    pub superelevation_in: Option<f64>,
    /// Superelevation as a rail height difference, mm.
    pub superelevation_mm: Option<f64>,
    /// Rail-centre spacing for converting heights to angles, m (default
    /// [`tg::STANDARD_RAIL_SPACING`]).
    pub rail_spacing_m: Option<f64>,
    /// Speed, m/s.
    pub speed_mps: Option<f64>,
    /// Speed, ft/s.
    pub speed_fps: Option<f64>,
    /// Speed, mph.
    pub speed_mph: Option<f64>,
    /// Speed given by its cant deficiency, in (0: the balance speed).
    pub cant_deficiency_in: Option<f64>,
}

/// Smallest curve radius accepted, m (tram curves go down to about 15 m; below this the
/// small-angle wheelset kinematics no longer hold).
pub const MIN_RADIUS_M: f64 = 10.0;
/// Largest superelevation accepted, rad (about 12 in over 1.5 m; lines use at most 7–8 in).
pub const MAX_CANT_RAD: f64 = 0.2;
/// Largest cant deficiency accepted, rad (about 20 in over 1.5 m; tilting trains run up to
/// about 12 in). Beyond it the case is not a curving case but an overturning one.
pub const MAX_CANT_DEFICIENCY_RAD: f64 = 0.35;

/// A field of a [`CaseSpec`] that is missing, doubled or out of range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct CaseError {
    /// The field (or fields) concerned, e.g. `curve_deg`.
    pub fields: Vec<&'static str>,
    /// What is wrong and how to fix it; fields are named `--curve-deg` style.
    pub message: String,
}

fn err(fields: &[&'static str], message: String) -> CaseError {
    CaseError {
        fields: fields.to_vec(),
        message,
    }
}

fn flag(field: &str) -> String {
    format!("--{}", field.replace('_', "-"))
}

/// The one given value among `opts`, if any; two or more is an error naming them.
fn one(
    what: &str,
    opts: &[(&'static str, Option<f64>)],
) -> Result<Option<(&'static str, f64)>, CaseError> {
    let given: Vec<(&'static str, f64)> = opts
        .iter()
        .filter_map(|(n, v)| v.map(|x| (*n, x)))
        .collect();
    if given.len() > 1 {
        let names: Vec<&'static str> = given.iter().map(|(n, _)| *n).collect();
        return Err(err(
            &names,
            format!(
                "give only one {what}, not {}",
                names
                    .iter()
                    .map(|n| flag(n))
                    .collect::<Vec<_>>()
                    .join(" and ")
            ),
        ));
    }
    match given.first() {
        Some((n, v)) if !v.is_finite() => Err(err(
            &[n],
            format!("{} must be a finite number, got {v}", flag(n)),
        )),
        other => Ok(other.copied()),
    }
}

impl CaseSpec {
    /// The SI case (κ > 0 turns right; superelevation raises the outer rail).
    pub fn resolve(&self) -> Result<CurveCase, CaseError> {
        let dir = if self.left_hand {
            tg::CurveDirection::Left
        } else {
            tg::CurveDirection::Right
        };
        let spacing = self.rail_spacing_m.unwrap_or(tg::STANDARD_RAIL_SPACING);
        if !(spacing.is_finite() && (0.5..=3.0).contains(&spacing)) {
            return Err(err(
                &["rail_spacing_m"],
                format!(
                    "--rail-spacing-m {spacing}: the rail-centre spacing must lie in [0.5, 3] m \
                     (standard gauge: 1.5 m)"
                ),
            ));
        }
        let curvature = match one(
            "curve",
            &[("curve_deg", self.curve_deg), ("radius_m", self.radius_m)],
        )? {
            None => {
                return Err(err(
                    &["curve_deg", "radius_m"],
                    "give the curve: --curve-deg D (US degree of curve) or --radius-m R (0 for tangent track)".into(),
                ))
            }
            Some((_, 0.0)) => 0.0,
            Some((n @ "curve_deg", v)) => {
                tg::curvature_from_degree(v, tg::DegreeDefinition::Chord, dir)
                    .map_err(|e| err(&[n], format!("{}: {e}", flag(n))))?
            }
            Some((n, v)) => tg::curvature_from_radius(v, dir)
                .map_err(|e| err(&[n], format!("{}: {e}", flag(n))))?,
        };
        let cant = match one(
            "superelevation",
            &[
                ("superelevation_in", self.superelevation_in),
                ("superelevation_mm", self.superelevation_mm),
            ],
        )? {
            None => 0.0,
            Some((n, v)) => if n == "superelevation_in" {
                tg::superelevation_from_inches(v, spacing)
            } else {
                tg::superelevation_from_mm(v, spacing)
            }
            .map_err(|e| err(&[n], format!("{}: {e}", flag(n))))?,
        };
        let speed = match one(
            "speed",
            &[
                ("speed_mps", self.speed_mps),
                ("speed_fps", self.speed_fps),
                ("speed_mph", self.speed_mph),
                ("cant_deficiency_in", self.cant_deficiency_in),
            ],
        )? {
            None => {
                return Err(err(
                    &["speed_mps", "speed_fps", "speed_mph", "cant_deficiency_in"],
                    "give the speed: --speed-mps, --speed-fps, --speed-mph or --cant-deficiency-in"
                        .into(),
                ))
            }
            Some((n, v)) => {
                let s = match n {
                    "speed_mps" => v,
                    "speed_fps" => v * MPS_PER_FPS,
                    "speed_mph" => v * MPS_PER_MPH,
                    _ => {
                        let e = |e: railcurve_runtime::track::TrackError| {
                            err(&[n], format!("{}: {e}", flag(n)))
                        };
                        let phi_d = tg::superelevation_from_inches(v, spacing).map_err(e)?;
                        tg::speed_from_cant_deficiency(curvature.abs(), cant, phi_d).map_err(e)?
                    }
                };
                if s.is_nan() || s <= 0.0 {
                    return Err(err(
                        &[n],
                        format!(
                            "{}: the speed must be positive (the creep model divides by V)",
                            flag(n)
                        ),
                    ));
                }
                s
            }
        };
        // Physical bounds, each naming the flag that set the value.
        let curve_flag = if self.curve_deg.is_some() {
            "curve_deg"
        } else {
            "radius_m"
        };
        if curvature.abs() > 1.0 / MIN_RADIUS_M {
            return Err(err(
                &[curve_flag],
                format!(
                    "{}: the radius {:.4e} m is below {MIN_RADIUS_M} m, the smallest railcurve's small-angle wheelset kinematics allow (tram curves go down to about 15 m)",
                    flag(curve_flag),
                    1.0 / curvature.abs()
                ),
            ));
        }
        let se_flag = if self.superelevation_in.is_some() {
            "superelevation_in"
        } else {
            "superelevation_mm"
        };
        if cant.abs() > MAX_CANT_RAD {
            return Err(err(
                &[se_flag],
                format!(
                    "{}: the superelevation {:.3} rad is above {MAX_CANT_RAD} rad (about 12 in over 1.5 m; lines use at most 7–8 in)",
                    flag(se_flag),
                    cant.abs()
                ),
            ));
        }
        let speed_flag = [
            ("speed_mps", self.speed_mps),
            ("speed_fps", self.speed_fps),
            ("speed_mph", self.speed_mph),
            ("cant_deficiency_in", self.cant_deficiency_in),
        ]
        .into_iter()
        .find(|(_, v)| v.is_some())
        .map_or("speed_mps", |(n, _)| n);
        if speed > crate::simulate::MAX_SPEED_MPS {
            return Err(err(
                &[speed_flag],
                format!(
                    "{}: the speed {:.4e} m/s is above {} m/s (the rail speed record is 160 m/s)",
                    flag(speed_flag),
                    speed,
                    crate::simulate::MAX_SPEED_MPS
                ),
            ));
        }
        let deficiency =
            (speed * speed * curvature.abs() / railcurve_runtime::GRAVITY).atan() - cant;
        if deficiency.abs() > MAX_CANT_DEFICIENCY_RAD {
            return Err(err(
                &[speed_flag],
                format!(
                    "{}: the cant deficiency {:.3} rad ({:.1} in over {spacing} m) is beyond {MAX_CANT_DEFICIENCY_RAD} rad (about 20 in; tilting trains run up to about 12 in): lower the speed or raise the superelevation",
                    flag(speed_flag),
                    deficiency,
                    deficiency.sin() * spacing / 0.0254,
                ),
            ));
        }
        // Superelevation raises the outer rail: the left one on a right-hand curve.
        let cant = if self.left_hand { -cant } else { cant };
        Ok(CurveCase {
            curvature,
            cant,
            speed,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The seed's case, 10° with 6 in at balance speed (cant deficiency 0), resolves to
    /// R = 174.86 m and 43.42 ft/s (over the standard 1.5 m rail-centre spacing); a left-hand
    /// curve mirrors it; doubled, missing and non-finite fields are errors naming the flags.
    #[test]
    fn cases_resolve_in_the_seeds_units() {
        let c = CaseSpec {
            curve_deg: Some(10.0),
            superelevation_in: Some(6.0),
            cant_deficiency_in: Some(0.0),
            ..CaseSpec::default()
        };
        let r = c.resolve().unwrap();
        assert!((1.0 / r.curvature - 174.86).abs() < 0.01);
        assert!((r.speed / MPS_PER_FPS - 43.42).abs() < 0.01);
        assert!(r.cant_deficiency().abs() < 1e-12);
        let l = CaseSpec {
            left_hand: true,
            ..c.clone()
        }
        .resolve()
        .unwrap();
        assert_eq!(
            (l.curvature, l.cant, l.speed),
            (-r.curvature, -r.cant, r.speed)
        );
        let two = CaseSpec {
            speed_mps: Some(10.0),
            ..c.clone()
        };
        let e = two.resolve().unwrap_err();
        assert_eq!(e.fields, ["speed_mps", "cant_deficiency_in"]);
        assert!(
            e.message.contains("--speed-mps and --cant-deficiency-in"),
            "{e}"
        );
        let e = CaseSpec {
            curve_deg: Some(f64::NAN),
            speed_mps: Some(10.0),
            ..CaseSpec::default()
        }
        .resolve()
        .unwrap_err();
        assert!(e.message.contains("--curve-deg must be a finite"), "{e}");
        let e = CaseSpec {
            radius_m: Some(300.0),
            ..CaseSpec::default()
        }
        .resolve()
        .unwrap_err();
        assert!(e.message.contains("give the speed"), "{e}");
    }
}
