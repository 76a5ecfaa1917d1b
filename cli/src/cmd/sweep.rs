//! `railcurve sweep`: one parameter over a grid on several curves, CSV + SVG + index.html.

use super::steady::{prepare, ContactArgs};
use super::{CliError, ModelArgs};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use railcurve::report::{index_html, write_atomic};
use railcurve::runtime::track::geometry as tg;
use railcurve::steady::CurveCase;
use railcurve::sweep::{plots, run as run_sweep, SweepCurve, Vary};
use std::path::PathBuf;

/// `sweep` arguments.
#[derive(Debug, Args)]
pub struct SweepArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// The parameter and its grid: `KEY=START:STOP:N` (START/STOP with optional units).
    #[arg(long)]
    pub vary: String,
    /// Logarithmic spacing of the grid.
    #[arg(long)]
    pub log: bool,
    /// Curves, US degrees of curve (chord definition), comma-separated.
    #[arg(long, value_delimiter = ',', default_values_t = [2.5, 5.0, 10.0, 20.0])]
    pub curve_deg: Vec<f64>,
    /// Superelevation, in (over --rail-spacing-m).
    #[arg(long, default_value_t = 6.0, allow_negative_numbers = true)]
    pub superelevation_in: f64,
    /// Rail-centre spacing for converting heights to angles, m.
    #[arg(long, default_value_t = tg::STANDARD_RAIL_SPACING)]
    pub rail_spacing_m: f64,
    /// Cant deficiency on every curve, in (default 0: balance speed).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub cant_deficiency_in: f64,
    /// A fixed speed for every curve, m/s (instead of the cant deficiency).
    #[arg(long, allow_negative_numbers = true)]
    pub speed_mps: Option<f64>,
    #[command(flatten)]
    pub contact: ContactArgs,
    /// Output folder (a partial sweep there is resumed).
    #[arg(long, default_value = "railcurve-sweep")]
    pub out: PathBuf,
}

fn bad(flag: &str, e: impl std::fmt::Display) -> CliError {
    CliError::Msg(format!("--{flag}: {e}"))
}

pub fn run(a: &SweepArgs) -> Result<i32, CliError> {
    let (probe, _) = prepare(&a.model, &a.contact)?;
    let vary = Vary::parse(&a.vary, probe.model.as_ref(), a.log)
        .map_err(|e| CliError::Msg(e.to_string()))?;
    let pi = probe.model.info().param_index(&vary.key).unwrap_or(0);
    let unit = railcurve::deck::si_unit(probe.model.info().params[pi].dim);
    let cant = tg::superelevation_from_inches(a.superelevation_in, a.rail_spacing_m)
        .map_err(|e| bad("superelevation-in", e))?;
    let phi_d = tg::superelevation_from_inches(a.cant_deficiency_in, a.rail_spacing_m)
        .map_err(|e| bad("cant-deficiency-in", e))?;
    let mut curves = Vec::new();
    for &d in &a.curve_deg {
        if !(d.is_finite() && d > 0.0) {
            return Err(bad(
                "curve-deg",
                format!("{d}: curves must be positive degrees"),
            ));
        }
        let k =
            tg::curvature_from_degree(d, tg::DegreeDefinition::Chord, tg::CurveDirection::Right)
                .map_err(|e| bad("curve-deg", e))?;
        let speed = match a.speed_mps {
            Some(v) if v.is_finite() && v > 0.0 => v,
            Some(v) => return Err(bad("speed-mps", format!("{v}: must be positive"))),
            None => tg::speed_from_cant_deficiency(k, cant, phi_d)
                .map_err(|e| bad("cant-deficiency-in", e))?,
        };
        curves.push(SweepCurve {
            label: format!("{d}°"),
            case: CurveCase {
                curvature: k,
                cant,
                speed,
            },
        });
    }
    let total = (curves.len() * vary.values.len()) as u64;
    let bar = ProgressBar::new(total);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} points ({eta} left)")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let build = || {
        prepare(&a.model, &a.contact)
            .map(|(r, s)| (r.model, s))
            .map_err(|e| e.to_string())
    };
    let tick = || bar.inc(1);
    let points = run_sweep(&build, &vary, &curves, &a.out, &tick)
        .map_err(|e| CliError::Msg(e.to_string()))?;
    bar.finish_and_clear();
    let name = probe.model.info().name.clone();
    let figs = plots(
        &points,
        &vary,
        &unit,
        &curves,
        &a.out,
        &format!(
            "— model `{name}`, {} in superelevation, cant deficiency {} in.",
            a.superelevation_in, a.cant_deficiency_in
        ),
    )
    .map_err(|e| CliError::Msg(e.to_string()))?;
    let html = index_html(
        &format!("railcurve sweep of {} ({name})", vary.key),
        "Steady-state curving; SI units; work in N (J/m).",
        &figs,
        &[a.out.join("sweep.csv")],
    );
    let hp = a.out.join("index.html");
    write_atomic(&hp, html.as_bytes()).map_err(|e| CliError::Msg(e.to_string()))?;
    let nc = points.iter().filter(|p| !p.converged).count();
    println!(
        "{} points ({} without equilibrium) → {}",
        points.len(),
        nc,
        a.out.join("sweep.csv").display()
    );
    Ok(if nc == 0 { 0 } else { 1 })
}
