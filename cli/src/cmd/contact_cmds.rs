//! `geometry`, `creep`, `hertz`: the wheel/rail contact mechanics on their own (the analyses
//! are [`railcurve::contact_tools`]; this module parses their flags, in mm where the seed's
//! practice is mm, and prints).
//!
//! `--rail-inclination` is the rotation applied to the rail profile **as given** (head toward
//! the track centre): `1:40` for upright rail data, `0` for data that are already inclined
//! (see [`railcurve::contact_tools`]). All input errors name the flag and the fix (exit 2).

use super::{CliError, Out};
use clap::Args;
use railcurve::contact_tools::{
    self as ct, ContactToolError, CreepRequest, GeometryRequest, HertzRequest, Kinematics,
    CREEP_DEFAULT_POISSON, CREEP_DEFAULT_SHEAR_MODULUS,
};
use railcurve::runtime::contact::creep::CreepLaw;
use railcurve::runtime::contact::hertz::{STEEL_POISSON_RATIO, STEEL_YOUNGS_MODULUS};
use railcurve::setup::contact::parse_inclination;
use railcurve::units::M_PER_MM;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Append a formatted line to a `String` buffer (formatting into a `String` cannot fail).
macro_rules! w {
    ($out:expr, $($t:tt)*) => {{
        let _ = writeln!($out, $($t)*);
    }};
}

fn msg(s: impl Into<String>) -> CliError {
    CliError::input(s)
}

/// `v` if finite, else an error naming `--flag`.
pub(super) fn finite(flag: &str, v: f64) -> Result<f64, CliError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(msg(format!("--{flag} = {v}: must be a finite number")))
    }
}

/// `v` if finite and > 0, else an error naming `--flag`.
pub(super) fn positive(flag: &str, v: f64, what: &str) -> Result<f64, CliError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(msg(format!(
            "--{flag} = {v}: {what} must be a positive finite number"
        )))
    }
}

/// `v` if finite and ≥ 0, else an error naming `--flag`.
pub(super) fn non_negative(flag: &str, v: f64, what: &str) -> Result<f64, CliError> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(msg(format!(
            "--{flag} = {v}: {what} must be zero or positive and finite"
        )))
    }
}

pub(super) fn to_json<T: Serialize>(v: &T) -> Result<String, CliError> {
    serde_json::to_string_pretty(v)
        .map_err(|e| msg(format!("cannot serialise the result as JSON: {e}")))
}

/// The exact law's grid from `--flag NX,NY`.
pub(super) fn exact_grid(
    flag: &str,
    text: &str,
) -> Result<railcurve::runtime::contact::creep::Exact, CliError> {
    ct::parse_exact_grid(text).map_err(|e| msg(format!("--{flag} `{text}`: {e}")))
}

/// A contact-tool error with the flag it came from.
pub(super) fn tool_error(e: ContactToolError) -> CliError {
    match &e {
        ContactToolError::Profile { field, .. } => msg(format!("--{field} {e}")),
        ContactToolError::Rotation { .. } => msg(format!("--rail-inclination: the rail {e}")),
        ContactToolError::Invalid { field, .. } => {
            let flag = match *field {
                "gauge_m" => "gauge-mm",
                "flange_back_m" => "flange-back-mm",
                "r0_m" => "r0-mm",
                "y_max_m" => "y-max-mm",
                "step_m" => "step-mm",
                "a_m" => "a-mm",
                "b_m" => "b-mm",
                "a_m/b_m" => "a-mm/--b-mm",
                "normal_n" => "normal-n",
                "spin_per_m" => "spin-per-m",
                "shear_modulus_pa" => "shear-modulus-pa",
                "youngs_modulus_pa" | "youngs_modulus_pa/poisson" => "youngs-modulus-pa/--poisson",
                "curvatures/normal_n" => "curvatures/--normal-n",
                "mu*normal_n" => "mu/--normal-n",
                other => other,
            };
            msg(format!("--{flag}: {e}"))
        }
        ContactToolError::Law { .. } => msg(format!("--law: {e}")),
        ContactToolError::NonFinite { .. } => msg(e.to_string()),
        ContactToolError::Geometry(_) => msg(format!(
            "{e} (--wheel, --rail, --gauge-mm, --flange-back-mm, --rail-inclination, --y-max-mm, --gauge-reference, --gauge-point-mm, --profile-convention)"
        )),
    }
}

// ---------------------------------------------------------------------------------------------
// geometry
// ---------------------------------------------------------------------------------------------

/// The profile pair and its track and wheelset: the arguments `geometry` and `patch` share.
#[derive(Debug, Args)]
pub struct ProfilePairArgs {
    /// Wheel profile: `s1002`, `s1002-benchmark`, `aar-1in20`, `heumann`, `cone:λ`,
    /// `cone:λ:flange-clearance-mm=8`, or a profile file (.prw, or two columns in mm).
    #[arg(long, value_name = "SPEC")]
    pub wheel: String,
    /// Rail profile: `uic60` (already inclined 1:40), `worn-aar`, `knife-edge`, or a file (.prr, or
    /// two columns in mm).
    #[arg(long, value_name = "SPEC")]
    pub rail: String,
    /// Track gauge between the gauge points (by default 14 mm below the rail top; see
    /// --gauge-reference), mm.
    #[arg(
        long,
        value_name = "MM",
        default_value_t = GeometryRequest::default().gauge_m / M_PER_MM,
        allow_hyphen_values = true
    )]
    pub gauge_mm: f64,
    /// Distance between the wheel flange backs, mm.
    #[arg(
        long,
        value_name = "MM",
        default_value_t = GeometryRequest::default().flange_back_m / M_PER_MM,
        allow_hyphen_values = true
    )]
    pub flange_back_mm: f64,
    /// Rolling radius at the taping line, mm.
    #[arg(
        long,
        value_name = "MM",
        default_value_t = GeometryRequest::default().r0_m / M_PER_MM,
        allow_hyphen_values = true
    )]
    pub r0_mm: f64,
    /// Rotation applied to the rail profile as given: `1:40` for upright rail data, `0` when
    /// the profile is already inclined (an angle in rad is accepted too). Default: a 1:40
    /// track, i.e. 1:40 minus the inclination built into the profile (none for `uic60`).
    #[arg(long, value_name = "1:N|0|RAD", allow_hyphen_values = true)]
    pub rail_inclination: Option<String>,
    /// Roll kinematics of the table: `auto` (no lateral shift on knife edges, rigid otherwise),
    /// `rigid`, or `no-lateral-shift`.
    #[arg(long, value_name = "KIND", default_value = "auto")]
    pub roll_kinematics: String,
    /// Conventions of plain-text profile files and where the gauge is measured.
    #[command(flatten)]
    pub import: super::ImportArgs,
}

/// `geometry` arguments.
#[derive(Debug, Args)]
pub struct GeometryArgs {
    /// The profile pair, track and wheelset.
    #[command(flatten)]
    pub pair: ProfilePairArgs,
    /// Largest tabulated |y|, mm (the table covers ±this).
    #[arg(
        long,
        value_name = "MM",
        default_value_t = GeometryRequest::default().y_max_m / M_PER_MM,
        allow_hyphen_values = true
    )]
    pub y_max_mm: f64,
    /// Table grid step, mm.
    #[arg(
        long,
        value_name = "MM",
        default_value_t = GeometryRequest::default().step_m / M_PER_MM,
        allow_hyphen_values = true
    )]
    pub step_mm: f64,
    /// Spacing of the rows printed in the text table, mm (the JSON and CSV hold every sample).
    #[arg(
        long,
        value_name = "MM",
        default_value_t = 1.0,
        allow_hyphen_values = true
    )]
    pub print_step_mm: f64,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Write SVG plots, geometry.csv, conicity.csv, summary.md and index.html into DIR.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// The geometry request of a profile pair over a table of ±`y_max_mm` with `step_mm`.
pub(super) fn pair_request(
    a: &ProfilePairArgs,
    y_max_mm: f64,
    step_mm: f64,
) -> Result<GeometryRequest, CliError> {
    let mm = |flag: &str, v: f64, what: &str| positive(flag, v, what).map(|v| v * M_PER_MM);
    let rail_rotation = match &a.rail_inclination {
        None => None,
        Some(text) => Some(parse_inclination(text).map_err(|_| {
            msg(format!(
                "--rail-inclination `{text}`: expected `1:N` (e.g. `1:40`), `0` (profile already inclined), or an angle in rad (|angle| ≤ 0.2)"
            ))
        })?),
    };
    let kinematics: Kinematics = a
        .roll_kinematics
        .parse()
        .map_err(|e| msg(format!("--roll-kinematics {e}")))?;
    let (import, gauge_reference) = a.import.resolve()?;
    let req = GeometryRequest {
        wheel: a.wheel.clone(),
        rail: a.rail.clone(),
        gauge_m: mm("gauge-mm", a.gauge_mm, "the track gauge")?,
        flange_back_m: mm(
            "flange-back-mm",
            a.flange_back_mm,
            "the flange-back spacing",
        )?,
        r0_m: mm("r0-mm", a.r0_mm, "the nominal rolling radius")?,
        rail_rotation,
        kinematics,
        y_max_m: mm("y-max-mm", y_max_mm, "the table half-range")?,
        step_m: mm("step-mm", step_mm, "the grid step")?,
        import,
        gauge_reference,
    };
    if req.step_m > req.y_max_m {
        return Err(msg(format!(
            "--step-mm {step_mm} is larger than --y-max-mm {y_max_mm}: give a finer step (default 0.05 mm)"
        )));
    }
    if req.y_max_m / req.step_m > 0.5 * ct::MAX_TABLE_POINTS {
        return Err(msg(format!(
            "--y-max-mm {y_max_mm} with --step-mm {step_mm} gives more than {} grid points: use a coarser step",
            ct::MAX_TABLE_POINTS
        )));
    }
    Ok(req)
}

fn geometry_request(a: &GeometryArgs) -> Result<GeometryRequest, CliError> {
    positive("print-step-mm", a.print_step_mm, "the printed row spacing")?;
    pair_request(&a.pair, a.y_max_mm, a.step_mm)
}

/// `railcurve geometry`: contact table and equivalent conicity of a profile pair.
pub fn geometry(a: &GeometryArgs, out: &mut Out) -> Result<i32, CliError> {
    let req = geometry_request(a)?;
    let g = ct::geometry(&req).map_err(tool_error)?;
    super::profile_warnings(&g.warnings);
    let built_in = g.built_in_inclination();
    if built_in != 0.0 && g.rotation != 0.0 && a.pair.rail_inclination.is_some() {
        eprintln!(
            "note: rail `{}` is already inclined by {built_in:.5} rad; --rail-inclination rotates it by a further {:.5} rad (total {:.5} rad); give `--rail-inclination 0` to use it as it is",
            a.pair.rail,
            g.rotation,
            g.track.rail_inclination
        );
    }
    if let Some(dir) = &a.out {
        railcurve_report::geometry::write(dir, &g).map_err(super::out_error)?;
    }
    if a.json {
        out.push(&format!("{}\n", to_json(&g.document())?));
    } else {
        let mut text = railcurve_report::text::geometry(&g, a.print_step_mm);
        if let Some(dir) = &a.out {
            w!(text, "\nreport written to {}", dir.display());
        }
        out.push(&text);
    }
    Ok(0)
}

// ---------------------------------------------------------------------------------------------
// creep
// ---------------------------------------------------------------------------------------------

/// `creep` arguments.
#[derive(Debug, Args)]
pub struct CreepArgs {
    /// Contact-ellipse semi-axis in the rolling direction, mm.
    #[arg(long, value_name = "MM", allow_hyphen_values = true)]
    pub a_mm: f64,
    /// Contact-ellipse semi-axis in the lateral direction, mm.
    #[arg(long, value_name = "MM", allow_hyphen_values = true)]
    pub b_mm: f64,
    /// Normal force, N (≥ 0).
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub normal_n: f64,
    /// Longitudinal creepage ξ (dimensionless).
    #[arg(long, value_name = "XI", allow_hyphen_values = true)]
    pub xi: f64,
    /// Lateral creepage η (dimensionless).
    #[arg(long, value_name = "ETA", allow_hyphen_values = true)]
    pub eta: f64,
    /// Spin creepage φ, 1/m.
    #[arg(long, value_name = "PHI", allow_hyphen_values = true)]
    pub spin_per_m: f64,
    /// Coefficient of friction μ (≥ 0).
    #[arg(long, value_name = "MU", allow_hyphen_values = true)]
    pub mu: f64,
    /// Creep law: `linear`, `she` (Shen–Hedrick–Elkins), `polach`, `fastsim` (Kalker's FASTSIM, parabolic traction bound), `fastsim-elliptic` (Hertzian bound), `exact` (Kalker's exact theory on a grid: slow, a reference).
    #[arg(long, value_name = "LAW", default_value = "she")]
    pub law: String,
    /// Grid of `--law exact`: elements in the rolling direction and across (default 16,16).
    #[arg(long, value_name = "NX,NY")]
    pub grid: Option<String>,
    /// Poisson's ratio ν for Kalker's coefficients, in [0, 0.5].
    #[arg(
        long,
        value_name = "NU",
        default_value_t = CREEP_DEFAULT_POISSON,
        allow_hyphen_values = true
    )]
    pub poisson: f64,
    /// Combined shear modulus G, Pa.
    #[arg(
        long,
        value_name = "PA",
        default_value_t = CREEP_DEFAULT_SHEAR_MODULUS,
        allow_hyphen_values = true
    )]
    pub shear_modulus_pa: f64,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

fn creep_request(a: &CreepArgs) -> Result<CreepRequest, CliError> {
    let mut law: CreepLaw = a
        .law
        .parse()
        .map_err(|e| msg(format!("--law `{}`: {e}", a.law)))?;
    if let Some(text) = &a.grid {
        match &mut law {
            CreepLaw::Exact(grid) => *grid = exact_grid("grid", text)?,
            other => {
                return Err(msg(format!(
                    "--grid {text}: the grid is the exact law's, but --law is `{other}`; give --law exact or drop --grid"
                )))
            }
        }
    }
    if !(a.poisson.is_finite() && (0.0..=0.5).contains(&a.poisson)) {
        return Err(msg(format!(
            "--poisson = {}: Poisson's ratio must lie in [0, 0.5] (steel: 0.28–0.30)",
            a.poisson
        )));
    }
    Ok(CreepRequest {
        a_m: positive("a-mm", a.a_mm, "the rolling-direction semi-axis")? * M_PER_MM,
        b_m: positive("b-mm", a.b_mm, "the lateral semi-axis")? * M_PER_MM,
        normal_n: non_negative("normal-n", a.normal_n, "the normal force")?,
        xi: finite("xi", a.xi)?,
        eta: finite("eta", a.eta)?,
        spin_per_m: finite("spin-per-m", a.spin_per_m)?,
        mu: non_negative("mu", a.mu, "the friction coefficient")?,
        law,
        poisson: a.poisson,
        shear_modulus_pa: positive("shear-modulus-pa", a.shear_modulus_pa, "the shear modulus")?,
    })
}

/// `railcurve creep`: creep forces of one contact patch.
pub fn creep(a: &CreepArgs, out: &mut Out) -> Result<i32, CliError> {
    let r = ct::creep(&creep_request(a)?).map_err(tool_error)?;
    for w in &r.warnings {
        eprintln!("warning: {w}");
    }
    if a.json {
        out.push(&format!("{}\n", to_json(&r)?));
    } else {
        out.push(&railcurve_report::text::creep(&r));
    }
    Ok(0)
}

// ---------------------------------------------------------------------------------------------
// hertz
// ---------------------------------------------------------------------------------------------

/// `hertz` arguments.
#[derive(Debug, Args)]
pub struct HertzArgs {
    /// Normal force, N (≥ 0).
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub normal_n: f64,
    /// Principal curvatures `A1,A2,B1,B2` in 1/m, convex positive (concave negative):
    /// A1 wheel and A2 rail in the rolling direction (wheel: 1/rolling radius; a straight rail:
    /// 0), B1 wheel and B2 rail in the lateral plane (a rail crown of radius 0.3 m: 3.33).
    /// Relative curvatures A = (A1 + A2)/2, B = (B1 + B2)/2 must be positive.
    #[arg(long, value_name = "A1,A2,B1,B2", allow_hyphen_values = true)]
    pub curvatures: String,
    /// Young's modulus of both bodies, Pa.
    #[arg(long, value_name = "PA", default_value_t = STEEL_YOUNGS_MODULUS, allow_hyphen_values = true)]
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio of both bodies, in [0, 0.5).
    #[arg(long, value_name = "NU", default_value_t = STEEL_POISSON_RATIO, allow_hyphen_values = true)]
    pub poisson: f64,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

fn parse_curvatures(text: &str) -> Result<[f64; 4], CliError> {
    let bad = |why: String| {
        msg(format!("--curvatures `{text}`: {why}; give four numbers A1,A2,B1,B2 in 1/m, e.g. `2.1739,0,0,3.3333` (wheel r = 0.46 m on a rail crown R = 0.3 m)"))
    };
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != 4 {
        return Err(bad(format!("{} value(s) given", parts.len())));
    }
    let mut out = [0.0; 4];
    for (o, p) in out.iter_mut().zip(&parts) {
        let v: f64 = p
            .parse()
            .map_err(|_| bad(format!("`{p}` is not a number")))?;
        if !v.is_finite() {
            return Err(bad(format!("`{p}` is not finite")));
        }
        *o = v;
    }
    Ok(out)
}

fn hertz_request(a: &HertzArgs) -> Result<HertzRequest, CliError> {
    let n = non_negative("normal-n", a.normal_n, "the normal force")?;
    let c = parse_curvatures(&a.curvatures)?;
    let e = positive("youngs-modulus-pa", a.youngs_modulus_pa, "Young's modulus")?;
    if !(a.poisson.is_finite() && (0.0..0.5).contains(&a.poisson)) {
        return Err(msg(format!(
            "--poisson = {}: Poisson's ratio must lie in [0, 0.5) (steel: 0.3)",
            a.poisson
        )));
    }
    Ok(HertzRequest {
        normal_n: n,
        curvatures: c,
        youngs_modulus_pa: e,
        poisson: a.poisson,
    })
}

/// `railcurve hertz`: Hertz contact ellipse from curvatures and normal force.
pub fn hertz(a: &HertzArgs, out: &mut Out) -> Result<i32, CliError> {
    let h = ct::hertz(&hertz_request(a)?).map_err(|e| match e {
        ContactToolError::Invalid {
            field: "curvatures",
            ..
        } => msg(format!("--curvatures: {e}")),
        e => tool_error(e),
    })?;
    if a.json {
        out.push(&format!("{}\n", to_json(&h)?));
    } else {
        out.push(&railcurve_report::text::hertz(&h));
    }
    Ok(0)
}
