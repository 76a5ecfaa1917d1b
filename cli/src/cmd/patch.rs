//! `patch`: the exact (non-Hertzian) contact patches of a real profile pair at one lateral
//! wheelset position ([`railcurve::contact_patch`]); flags in mm and kN as the other contact
//! commands, every input error names its flag (exit 2), a quadratic program that is not solved
//! is exit 1 with its status in words.

use super::contact_cmds::{pair_request, to_json, tool_error, ProfilePairArgs};
use super::{CliError, Out};
use clap::Args;
use railcurve::contact_patch::{self as cp, PatchError, PatchRequest, TangentialRequest, Wheels};
use railcurve::contact_tools::GeometryRequest;
use railcurve::runtime::contact::hertz::{Material, STEEL_POISSON_RATIO, STEEL_YOUNGS_MODULUS};
use railcurve::units::M_PER_MM;
use std::path::PathBuf;

/// `patch` arguments.
#[derive(Debug, Args)]
pub struct PatchArgs {
    /// The profile pair, track and wheelset (as for `geometry`).
    #[command(flatten)]
    pub pair: ProfilePairArgs,
    /// Lateral wheelset displacement, mm (+ = left, toward the left rail's gauge face).
    #[arg(long, value_name = "MM", allow_hyphen_values = true)]
    pub y_mm: f64,
    /// Which wheels to solve: `left`, `right` or `both`.
    #[arg(long, value_name = "WHICH", default_value = "both")]
    pub wheels: String,
    /// Vertical load on each wheel, kN.
    #[arg(
        long,
        value_name = "KN",
        default_value_t = cp::DEFAULT_WHEEL_LOAD_N * 1e-3,
        allow_hyphen_values = true
    )]
    pub load_kn: f64,
    /// Elements of each loaded patch, `NX,NY` (x rolling, y across; at most 4,900 in all).
    #[arg(long, value_name = "NX,NY", default_value = "31,31")]
    pub grid: String,
    /// Longitudinal creepage ξ of the tangential solution (any of --xi, --eta, --spin-per-m
    /// asks for it; the others default to 0). Contact frame of `railcurve creep`, applied to
    /// every loaded patch.
    #[arg(long, value_name = "XI", allow_hyphen_values = true)]
    pub xi: Option<f64>,
    /// Lateral creepage η (in the contact plane, toward the track's +y).
    #[arg(long, value_name = "ETA", allow_hyphen_values = true)]
    pub eta: Option<f64>,
    /// Spin creepage φ about the contact normal, 1/m.
    #[arg(long, value_name = "PHI", allow_hyphen_values = true)]
    pub spin_per_m: Option<f64>,
    /// Coefficient of friction μ of the tangential solution (≥ 0).
    #[arg(
        long,
        value_name = "MU",
        default_value_t = 0.3,
        allow_hyphen_values = true
    )]
    pub mu: f64,
    /// Young's modulus of both bodies, Pa.
    #[arg(long, value_name = "PA", default_value_t = STEEL_YOUNGS_MODULUS, allow_hyphen_values = true)]
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio of both bodies, in [0, 0.5).
    #[arg(long, value_name = "NU", default_value_t = STEEL_POISSON_RATIO, allow_hyphen_values = true)]
    pub poisson: f64,
    /// Half-range of the contact-geometry table, mm (|y| must lie inside).
    #[arg(
        long,
        value_name = "MM",
        default_value_t = GeometryRequest::default().y_max_m / M_PER_MM,
        allow_hyphen_values = true
    )]
    pub y_max_mm: f64,
    /// Step of the contact-geometry table, mm.
    #[arg(
        long,
        value_name = "MM",
        default_value_t = GeometryRequest::default().step_m / M_PER_MM,
        allow_hyphen_values = true
    )]
    pub step_mm: f64,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Write pressure-map (and, with creepages, traction-map) SVGs, elements.csv, summary.md and
    /// index.html into DIR.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

fn msg(s: impl Into<String>) -> CliError {
    CliError::input(s)
}

/// `NX,NY`: two whole numbers (the library checks the range: at least 4 each).
fn parse_grid(text: &str) -> Result<(usize, usize), CliError> {
    let bad = |why: String| {
        msg(format!(
            "--grid `{text}`: {why}; give two whole numbers NX,NY of at least 4, e.g. `31,31` (at most 4,900 elements in all)"
        ))
    };
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != 2 {
        return Err(bad(format!("{} value(s) given", parts.len())));
    }
    let n = |p: &str| {
        p.parse::<usize>()
            .map_err(|_| bad(format!("`{p}` is not a whole number")))
    };
    Ok((n(parts[0])?, n(parts[1])?))
}

fn request(a: &PatchArgs) -> Result<PatchRequest, CliError> {
    let geometry = pair_request(&a.pair, a.y_max_mm, a.step_mm)?;
    if !a.y_mm.is_finite() {
        return Err(msg(format!("--y-mm = {}: must be a finite number", a.y_mm)));
    }
    if a.y_mm.abs() > a.y_max_mm {
        return Err(msg(format!(
            "--y-mm {} lies outside the contact table's ±{} mm: give a larger --y-max-mm",
            a.y_mm, a.y_max_mm
        )));
    }
    if !(a.load_kn.is_finite() && a.load_kn > 0.0) {
        return Err(msg(format!(
            "--load-kn = {}: the vertical wheel load must be a positive finite number (kN)",
            a.load_kn
        )));
    }
    let wheels: Wheels = a.wheels.parse().map_err(|e| msg(format!("--wheels {e}")))?;
    let material = Material::new(a.youngs_modulus_pa, a.poisson).map_err(|e| {
        msg(format!(
            "--youngs-modulus-pa/--poisson: {e} (steel: 2.1e11 Pa, 0.3)"
        ))
    })?;
    Ok(PatchRequest {
        geometry,
        y_m: a.y_mm * M_PER_MM,
        wheels,
        load_n: a.load_kn * 1e3,
        grid: parse_grid(&a.grid)?,
        material,
        tangential: tangential(a)?,
    })
}

/// The tangential request, if any creepage is given.
fn tangential(a: &PatchArgs) -> Result<Option<TangentialRequest>, CliError> {
    if a.xi.is_none() && a.eta.is_none() && a.spin_per_m.is_none() {
        return Ok(None);
    }
    let finite = |flag: &str, v: Option<f64>| match v {
        Some(v) if !v.is_finite() => Err(msg(format!("--{flag} = {v}: must be a finite number"))),
        v => Ok(v.unwrap_or(0.0)),
    };
    if !(a.mu.is_finite() && a.mu >= 0.0) {
        return Err(msg(format!(
            "--mu = {}: the friction coefficient must be zero or positive and finite (dry rail: 0.3–0.4)",
            a.mu
        )));
    }
    Ok(Some(TangentialRequest {
        xi: finite("xi", a.xi)?,
        eta: finite("eta", a.eta)?,
        spin_per_m: finite("spin-per-m", a.spin_per_m)?,
        mu: a.mu,
    }))
}

/// `railcurve patch`: exact contact patches of a profile pair at one lateral position.
pub fn run(a: &PatchArgs, out: &mut Out) -> Result<i32, CliError> {
    let req = request(a)?;
    let r = match cp::patch(&req) {
        Ok(r) => r,
        Err(PatchError::NotSolved { side, status }) => {
            eprintln!("patch: the normal contact of the {side:?} wheel was not solved: {status}");
            return Ok(1);
        }
        Err(PatchError::Tool(e)) => return Err(tool_error(e)),
        Err(PatchError::Invalid { field, message }) => {
            let flag = match field {
                "y_m" => "--y-mm",
                "grid" => "--grid",
                "load_n" => "--load-kn",
                "material" => "--youngs-modulus-pa/--poisson",
                "mu" => "--mu",
                "creepages" => "--xi/--eta/--spin-per-m",
                _ => "--wheel/--rail",
            };
            return Err(msg(format!("{flag}: {message}")));
        }
    };
    if let Some(dir) = &a.out {
        railcurve_report::patch::write(dir, &r).map_err(super::out_error)?;
    }
    if a.json {
        out.push(&format!("{}\n", to_json(&r)?));
    } else {
        let mut text = railcurve_report::patch::text(&r);
        if let Some(dir) = &a.out {
            text.push_str(&format!("\nreport written to {}\n", dir.display()));
        }
        out.push(&text);
    }
    Ok(0)
}
