//! `creep-curve` and `kalker`: the exact contact reference against the fast creep laws and
//! Kalker's table (the analyses are [`railcurve::creep_curve`] and [`railcurve::kalker`]; the
//! reports [`railcurve_report::creep_curve`] and [`railcurve_report::kalker`]). Bad input exits
//! with code 2 naming the flag, a report that cannot be written with code 3.

use super::contact_cmds::{exact_grid, finite, non_negative, positive, to_json, tool_error};
use super::{CliError, Out};
use clap::Args;
use railcurve::contact_tools::{
    ContactToolError, CREEP_DEFAULT_POISSON, CREEP_DEFAULT_SHEAR_MODULUS,
};
use railcurve::creep_curve::{self as cc, CreepCurveError, CreepCurveRequest, Creepage};
use railcurve::kalker::{self as kk, KalkerError, KalkerRequest};
use railcurve::runtime::contact::creep::CreepLaw;
use railcurve::units::M_PER_MM;
use std::path::PathBuf;

fn msg(s: impl Into<String>) -> CliError {
    CliError::input(s)
}

// ---------------------------------------------------------------------------------------------
// creep-curve
// ---------------------------------------------------------------------------------------------

/// `creep-curve` arguments.
#[derive(Debug, Args)]
pub struct CreepCurveArgs {
    /// Creep laws, comma-separated: `linear`, `she`, `polach`, `fastsim`, `fastsim-elliptic`,
    /// `exact` (the reference when present, else the first law).
    #[arg(long, value_name = "LAW,LAW,...")]
    pub law: String,
    /// The varied creepage and its range, `NAME=START:STOP:COUNT` with NAME `xi`, `eta` (both
    /// dimensionless) or `spin-per-m` (1/m), e.g. `xi=0:0.005:41`.
    #[arg(long, value_name = "NAME=START:STOP:COUNT", allow_hyphen_values = true)]
    pub vary: String,
    /// Contact-ellipse semi-axis in the rolling direction, mm.
    #[arg(long, value_name = "MM", allow_hyphen_values = true)]
    pub a_mm: f64,
    /// Contact-ellipse semi-axis in the lateral direction, mm.
    #[arg(long, value_name = "MM", allow_hyphen_values = true)]
    pub b_mm: f64,
    /// Normal force, N (> 0).
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub normal_n: f64,
    /// Longitudinal creepage ξ when it is not the varied one (dimensionless).
    #[arg(
        long,
        value_name = "XI",
        default_value_t = 0.0,
        allow_hyphen_values = true
    )]
    pub xi: f64,
    /// Lateral creepage η when it is not the varied one (dimensionless).
    #[arg(
        long,
        value_name = "ETA",
        default_value_t = 0.0,
        allow_hyphen_values = true
    )]
    pub eta: f64,
    /// Spin creepage φ when it is not the varied one, 1/m.
    #[arg(
        long,
        value_name = "PHI",
        default_value_t = 0.0,
        allow_hyphen_values = true
    )]
    pub spin_per_m: f64,
    /// Coefficient of friction μ (> 0: the curves are normalised by μN).
    #[arg(long, value_name = "MU", allow_hyphen_values = true)]
    pub mu: f64,
    /// Poisson's ratio ν for Kalker's coefficients and the exact law, in [0, 0.5].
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
    /// Grid of the exact law: elements in the rolling direction and across (default 16,16).
    #[arg(long, value_name = "NX,NY")]
    pub grid: Option<String>,
    /// Add `exact-richardson`, the extrapolation 2 F(grid) − F(grid/2) of the exact law (solved
    /// once more on the halved grid), as the reference: the exact law is first order in the
    /// element size. Needs `exact` in --law and an even --grid.
    #[arg(long)]
    pub richardson: bool,
    /// Write creep_curve.csv, creep_curve.svg, summary.md and index.html into DIR.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Print the report as JSON instead of the summary.
    #[arg(long)]
    pub json: bool,
}

/// `NAME=START:STOP:COUNT`.
fn parse_vary(text: &str) -> Result<(Creepage, f64, f64, usize), CliError> {
    let bad = |why: String| {
        msg(format!(
            "--vary `{text}`: {why}; give NAME=START:STOP:COUNT with NAME xi, eta or spin-per-m, e.g. xi=0:0.005:41"
        ))
    };
    let (name, range) = text.split_once('=').ok_or_else(|| bad("no `=`".into()))?;
    let creepage: Creepage = name.parse().map_err(bad)?;
    let parts: Vec<&str> = range.split(':').map(str::trim).collect();
    let [start, stop, count] = parts.as_slice() else {
        return Err(bad(format!("{} value(s) after `=`", parts.len())));
    };
    let number = |p: &str| -> Result<f64, CliError> {
        match p.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(bad(format!("`{p}` is not a finite number"))),
        }
    };
    let count: usize = count
        .parse()
        .map_err(|_| bad(format!("COUNT `{count}` is not a whole number")))?;
    Ok((creepage, number(start)?, number(stop)?, count))
}

fn creep_curve_request(a: &CreepCurveArgs) -> Result<CreepCurveRequest, CliError> {
    let mut laws = Vec::new();
    for token in a.law.split(',').map(str::trim) {
        let law: CreepLaw = token
            .parse()
            .map_err(|e| msg(format!("--law `{token}`: {e}")))?;
        laws.push(law);
    }
    if let Some(text) = &a.grid {
        let grid = exact_grid("grid", text)?;
        let mut any = false;
        for law in &mut laws {
            if let CreepLaw::Exact(g) = law {
                *g = grid;
                any = true;
            }
        }
        if !any {
            return Err(msg(format!(
                "--grid {text}: the grid is the exact law's, but --law `{}` does not include `exact`; add exact to --law or drop --grid",
                a.law
            )));
        }
    }
    let (vary, start, stop, count) = parse_vary(&a.vary)?;
    if !(a.poisson.is_finite() && (0.0..=0.5).contains(&a.poisson)) {
        return Err(msg(format!(
            "--poisson = {}: Poisson's ratio must lie in [0, 0.5] (steel: 0.28–0.30)",
            a.poisson
        )));
    }
    Ok(CreepCurveRequest {
        a_m: positive("a-mm", a.a_mm, "the rolling-direction semi-axis")? * M_PER_MM,
        b_m: positive("b-mm", a.b_mm, "the lateral semi-axis")? * M_PER_MM,
        normal_n: positive("normal-n", a.normal_n, "the normal force")?,
        xi: finite("xi", a.xi)?,
        eta: finite("eta", a.eta)?,
        spin_per_m: finite("spin-per-m", a.spin_per_m)?,
        mu: positive("mu", a.mu, "the friction coefficient")?,
        poisson: a.poisson,
        shear_modulus_pa: positive("shear-modulus-pa", a.shear_modulus_pa, "the shear modulus")?,
        laws,
        vary,
        start,
        stop,
        count,
        richardson: a.richardson,
    })
}

fn creep_curve_error(e: CreepCurveError, varied: Creepage) -> CliError {
    match e {
        // An end of the range out of bounds is the fault of --vary, not of the fixed creepage.
        CreepCurveError::Patch(e @ ContactToolError::Invalid { field, .. })
            if field == varied.key() =>
        {
            msg(format!("--vary: {e}"))
        }
        CreepCurveError::Patch(e) => tool_error(e),
        e @ CreepCurveError::Vary { .. } => msg(format!("--{e}")),
        e @ CreepCurveError::Laws { .. } => msg(format!("--law: {e}")),
        e @ CreepCurveError::Richardson { .. } => msg(format!("--{e}")),
        e => msg(e.to_string()),
    }
}

/// `railcurve creep-curve`: creep-force curves of several laws.
pub fn creep_curve(a: &CreepCurveArgs, out: &mut Out) -> Result<i32, CliError> {
    let req = creep_curve_request(a)?;
    let r = cc::creep_curve(&req).map_err(|e| creep_curve_error(e, req.vary))?;
    railcurve_report::creep_curve::write(&a.out, &r)
        .map_err(|e| CliError::Write(format!("--out: {e}")))?;
    if a.json {
        out.push(&format!("{}\n", to_json(&r)?));
    } else {
        let mut text = railcurve_report::creep_curve::text(&r);
        text.push_str(&format!("report written to {}\n", a.out.display()));
        out.push(&text);
    }
    Ok(0)
}

// ---------------------------------------------------------------------------------------------
// kalker
// ---------------------------------------------------------------------------------------------

/// `kalker` arguments.
#[derive(Debug, Args)]
pub struct KalkerArgs {
    /// Axis ratio a/b of the contact ellipse (a rolling, b lateral), in [0.1, 10].
    #[arg(long, value_name = "G", allow_hyphen_values = true)]
    pub a_over_b: f64,
    /// Poisson's ratio ν, in [0, 0.5).
    #[arg(long, value_name = "NU", allow_hyphen_values = true)]
    pub poisson: f64,
    /// Elements per side of the fine grid: even, 4 to 60 (the coarse grid has half). The cost
    /// grows steeply: about 0.1 s at 20, 2 s at 32 in a release build.
    #[arg(long, value_name = "N", default_value_t = kk::DEFAULT_GRID)]
    pub grid: usize,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// `railcurve kalker`: Kalker's coefficients recomputed next to the table.
pub fn kalker(a: &KalkerArgs, out: &mut Out) -> Result<i32, CliError> {
    let req = KalkerRequest {
        a_over_b: non_negative("a-over-b", a.a_over_b, "the axis ratio")?,
        poisson: a.poisson,
        grid: a.grid,
    };
    let r = kk::kalker(&req).map_err(|e| match &e {
        KalkerError::Invalid { field, .. } => {
            let flag = match *field {
                "a_over_b" => "a-over-b",
                other => other,
            };
            msg(format!("--{flag}: {e}"))
        }
        _ => msg(e.to_string()),
    })?;
    if a.json {
        out.push(&format!("{}\n", to_json(&r)?));
    } else {
        out.push(&railcurve_report::kalker::text(&r));
    }
    Ok(0)
}
