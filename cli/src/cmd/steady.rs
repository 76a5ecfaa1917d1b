//! `railcurve steady`: one steady curving solve, printed as a table or JSON.

use super::{CliError, ContactArgs, ModelArgs, Out};
use crate::outln;
use clap::Args;
use railcurve::case::CaseSpec;
use railcurve::runtime::track::geometry as tg;
use railcurve::steady::{solve, CurveCase, SteadySettings};

/// Curve, superelevation and speed of a case, in the units the seed uses or SI.
#[derive(Debug, Clone, Args)]
pub struct CaseArgs {
    /// Curve as a US degree of curve (chord definition, R = 50 ft / sin(D/2)).
    #[arg(long, value_name = "DEG")]
    pub curve_deg: Option<f64>,
    /// Curve radius, m.
    #[arg(long, value_name = "M")]
    pub radius_m: Option<f64>,
    /// Curve to the left instead of the right (mirror image).
    #[arg(long)]
    pub left_hand: bool,
    /// Superelevation as a rail height difference, in (default: none, 0 in; `simulate`, `sweep`
    /// and `roughness` default to the seed's 6 in).
    #[arg(long, value_name = "IN")]
    pub superelevation_in: Option<f64>,
    /// Superelevation as a rail height difference, mm (default: none, 0 mm).
    #[arg(long, value_name = "MM")]
    pub superelevation_mm: Option<f64>,
    /// Rail-centre spacing for converting heights to angles, m.
    #[arg(long, value_name = "M", default_value_t = tg::STANDARD_RAIL_SPACING)]
    pub rail_spacing_m: f64,
    /// Speed, m/s.
    #[arg(long, value_name = "V")]
    pub speed_mps: Option<f64>,
    /// Speed, ft/s.
    #[arg(long, value_name = "V")]
    pub speed_fps: Option<f64>,
    /// Speed, mph.
    #[arg(long, value_name = "V")]
    pub speed_mph: Option<f64>,
    /// Speed given by its cant deficiency, in (0 = balance speed).
    #[arg(long, value_name = "IN")]
    pub cant_deficiency_in: Option<f64>,
}

impl CaseArgs {
    /// The SI case.
    pub fn case(&self) -> Result<CurveCase, CliError> {
        Ok(CaseSpec {
            curve_deg: self.curve_deg,
            radius_m: self.radius_m,
            left_hand: self.left_hand,
            superelevation_in: self.superelevation_in,
            superelevation_mm: self.superelevation_mm,
            rail_spacing_m: Some(self.rail_spacing_m),
            speed_mps: self.speed_mps,
            speed_fps: self.speed_fps,
            speed_mph: self.speed_mph,
            cant_deficiency_in: self.cant_deficiency_in,
        }
        .resolve()?)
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
    let asm = a
        .contact
        .apply(a.model.spec()?)?
        .build(&super::table_cache())?;
    super::notes(&asm.notes);
    super::profile_warnings(asm.contact.warnings());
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
