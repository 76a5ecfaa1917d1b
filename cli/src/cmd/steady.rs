//! `railcurve steady`: one steady curving solve, printed as a table or JSON.

use super::{CliError, ContactArgs, ModelArgs, Out};
use crate::outln;
use clap::Args;
use railcurve::runtime::track::geometry as tg;
use railcurve::setup::TableCache;
use railcurve::steady::{solve, CurveCase, SteadySettings};
use railcurve::units::{MPS_PER_FPS, MPS_PER_MPH};

/// Curve, superelevation and speed of a case, in the units the seed uses or SI.
#[derive(Debug, Clone, Args)]
pub struct CaseArgs {
    /// Curve as a US degree of curve (chord definition, R = 50 ft / sin(D/2)).
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    pub curve_deg: Option<f64>,
    /// Curve radius, m.
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub radius_m: Option<f64>,
    /// Curve to the left instead of the right (mirror image).
    #[arg(long)]
    pub left_hand: bool,
    /// Superelevation as a rail height difference, in.
    #[arg(long, value_name = "IN", allow_negative_numbers = true)]
    pub superelevation_in: Option<f64>,
    /// Superelevation as a rail height difference, mm.
    #[arg(long, value_name = "MM", allow_negative_numbers = true)]
    pub superelevation_mm: Option<f64>,
    /// Rail-centre spacing for converting heights to angles, m.
    #[arg(long, value_name = "M", default_value_t = tg::STANDARD_RAIL_SPACING)]
    pub rail_spacing_m: f64,
    /// Speed, m/s.
    #[arg(long, value_name = "V", allow_negative_numbers = true)]
    pub speed_mps: Option<f64>,
    /// Speed, ft/s.
    #[arg(long, value_name = "V", allow_negative_numbers = true)]
    pub speed_fps: Option<f64>,
    /// Speed, mph.
    #[arg(long, value_name = "V", allow_negative_numbers = true)]
    pub speed_mph: Option<f64>,
    /// Speed given by its cant deficiency, in (0 = balance speed).
    #[arg(long, value_name = "IN", allow_negative_numbers = true)]
    pub cant_deficiency_in: Option<f64>,
}

fn one<T: Copy>(what: &str, opts: &[(&str, Option<T>)]) -> Result<Option<(String, T)>, CliError> {
    let given: Vec<(String, T)> = opts
        .iter()
        .filter_map(|(n, v)| v.map(|x| (n.to_string(), x)))
        .collect();
    if given.len() > 1 {
        let names: Vec<String> = given.iter().map(|(n, _)| format!("--{n}")).collect();
        return Err(CliError::input(format!(
            "give only one {what}, not {}",
            names.join(" and ")
        )));
    }
    Ok(given.into_iter().next())
}

use super::finite;

impl CaseArgs {
    /// Resolve to an SI case. `default_speed`: balance speed if none is given.
    pub fn case(&self) -> Result<CurveCase, CliError> {
        let dir = if self.left_hand {
            tg::CurveDirection::Left
        } else {
            tg::CurveDirection::Right
        };
        let curvature = match one("curve", &[("curve-deg", self.curve_deg), ("radius-m", self.radius_m)])? {
            None => return Err(CliError::input("give the curve: --curve-deg D (US degree of curve) or --radius-m R (0 for tangent track)")),
            Some((n, v)) => {
                let v = finite(&n, v)?;
                if v == 0.0 && n == "curve-deg" {
                    0.0
                } else if n == "curve-deg" {
                    tg::curvature_from_degree(v, tg::DegreeDefinition::Chord, dir).map_err(|e| CliError::input(format!("--curve-deg: {e}")))?
                } else if v == 0.0 {
                    0.0
                } else {
                    tg::curvature_from_radius(v, dir).map_err(|e| CliError::input(format!("--radius-m: {e}")))?
                }
            }
        };
        let cant = match one(
            "superelevation",
            &[
                ("superelevation-in", self.superelevation_in),
                ("superelevation-mm", self.superelevation_mm),
            ],
        )? {
            None => 0.0,
            Some((n, v)) => {
                let v = finite(&n, v)?;
                let r = if n == "superelevation-in" {
                    tg::superelevation_from_inches(v, self.rail_spacing_m)
                } else {
                    tg::superelevation_from_mm(v, self.rail_spacing_m)
                };
                r.map_err(|e| CliError::input(format!("--{n}: {e}")))?
            }
        };
        let speed = match one(
            "speed",
            &[
                ("speed-mps", self.speed_mps),
                ("speed-fps", self.speed_fps),
                ("speed-mph", self.speed_mph),
                ("cant-deficiency-in", self.cant_deficiency_in),
            ],
        )? {
            None => {
                return Err(CliError::input(
                    "give the speed: --speed-mps, --speed-fps, --speed-mph or --cant-deficiency-in",
                ))
            }
            Some((n, v)) => {
                let v = finite(&n, v)?;
                let s = match n.as_str() {
                    "speed-mps" => v,
                    "speed-fps" => v * MPS_PER_FPS,
                    "speed-mph" => v * MPS_PER_MPH,
                    _ => {
                        let phi_d = tg::superelevation_from_inches(v, self.rail_spacing_m)
                            .map_err(|e| CliError::input(format!("--cant-deficiency-in: {e}")))?;
                        tg::speed_from_cant_deficiency(curvature.abs(), cant, phi_d)
                            .map_err(|e| CliError::input(format!("--cant-deficiency-in: {e}")))?
                    }
                };
                if s.is_nan() || s <= 0.0 {
                    return Err(CliError::input(format!(
                        "--{n}: the speed must be positive (the creep model divides by V)"
                    )));
                }
                s
            }
        };
        // Superelevation raises the outer rail: the left one on a right-hand curve.
        let cant = if self.left_hand { -cant } else { cant };
        Ok(CurveCase {
            curvature,
            cant,
            speed,
        })
    }
}

/// `steady` arguments.
#[derive(Debug, Args)]
pub struct SteadyArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub case: CaseArgs,
    #[command(flatten)]
    pub contact: ContactArgs,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: &SteadyArgs, out: &mut Out) -> Result<i32, CliError> {
    let case = a.case.case()?;
    let asm = a.contact.apply(a.model.spec()?).build(&TableCache::new())?;
    super::notes(&asm.notes);
    let res = solve(
        asm.model.as_ref(),
        &asm.contact,
        &case,
        None,
        &SteadySettings::default(),
    )?;
    if a.json {
        outln!(
            out,
            "{}",
            serde_json::to_string_pretty(&res).map_err(|e| CliError::input(e.to_string()))?
        );
    } else {
        out.push(&railcurve_report::text::steady(&res));
    }
    Ok(if res.converged { 0 } else { 1 })
}
