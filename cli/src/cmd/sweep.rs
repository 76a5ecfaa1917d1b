//! `railcurve sweep`: one parameter over a grid on several curves, CSV + SVG + index.html,
//! resumable from its checkpoint.

use super::{CliError, ContactArgs, ModelArgs, Out};
use crate::outln;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use railcurve::contracts::STEERING_PARAMS;
use railcurve::runtime::track::geometry as tg;
use railcurve::setup::TableCache;
use railcurve::steady::CurveCase;
use railcurve::studies::{CURVES_DEG, SUPERELEVATION_IN};
use railcurve::sweep::{fingerprint, run as run_sweep, SweepCurve, Vary};
use railcurve_report::sweep::{Checkpoint, Resume};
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
    #[arg(long, value_delimiter = ',', default_values_t = CURVES_DEG)]
    pub curve_deg: Vec<f64>,
    /// Superelevation, in (over --rail-spacing-m).
    #[arg(long, default_value_t = SUPERELEVATION_IN)]
    pub superelevation_in: f64,
    /// Rail-centre spacing for converting heights to angles, m.
    #[arg(long, default_value_t = tg::STANDARD_RAIL_SPACING)]
    pub rail_spacing_m: f64,
    /// Cant deficiency on every curve, in (default 0: balance speed).
    #[arg(long, default_value_t = 0.0)]
    pub cant_deficiency_in: f64,
    /// A fixed speed for every curve, m/s (instead of the cant deficiency).
    #[arg(long)]
    pub speed_mps: Option<f64>,
    #[command(flatten)]
    pub contact: ContactArgs,
    /// Output folder (a partial sweep of the same run there is resumed).
    #[arg(long, default_value = "railcurve-sweep")]
    pub out: PathBuf,
}

fn bad(flag: &str, e: impl std::fmt::Display) -> CliError {
    CliError::input(format!("--{flag}: {e}"))
}

pub fn run(a: &SweepArgs, out: &mut Out) -> Result<i32, CliError> {
    let spec = a.contact.apply(a.model.spec()?);
    let probe = spec.configure()?;
    let vary = Vary::parse(&a.vary, probe.model.as_ref(), a.log)?;
    if !STEERING_PARAMS.contains(&vary.key.as_str()) {
        super::notes(&probe.notes);
    }
    let info = probe.model.info();
    let unit = info
        .param_index(&vary.key)
        .map(|i| railcurve::units::si_unit(info.params[i].dim))
        .unwrap_or_default();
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
    let (checkpoint, done, resume) =
        Checkpoint::open(&a.out, &fingerprint(&spec, &vary, &curves), &curves)?;
    match &resume {
        Resume::Fresh => {}
        Resume::Resumed { points } => eprintln!(
            "resuming the sweep in {}: {points} points already done",
            a.out.display()
        ),
        Resume::Restarted { reason } => eprintln!(
            "note: the partial sweep in {} is not this run's ({reason}): starting afresh",
            a.out.display()
        ),
    }
    let total = (curves.len() * vary.values.len()) as u64;
    let bar = ProgressBar::new(total);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} points ({eta} left)")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.inc(done.len() as u64);
    let failed_writes = std::sync::atomic::AtomicUsize::new(0);
    let on_point = |p: &railcurve::sweep::Point| {
        if checkpoint.record(p).is_err() {
            failed_writes.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        }
        bar.inc(1);
    };
    let points = run_sweep(&spec, &TableCache::new(), &vary, &curves, &done, &on_point)?;
    bar.finish_and_clear();
    let name = info.name.clone();
    let csv = railcurve_report::sweep::write(
        &a.out,
        &points,
        &vary,
        &unit,
        &curves,
        &name,
        &format!(
            "— model `{name}`, {} in superelevation, cant deficiency {} in.",
            a.superelevation_in, a.cant_deficiency_in
        ),
    )?;
    checkpoint.finish()?;
    let lost = failed_writes.into_inner();
    if lost > 0 {
        eprintln!("note: {lost} points could not be written to the checkpoint (the sweep itself completed)");
    }
    let nc = points.iter().filter(|p| !p.converged).count();
    outln!(
        out,
        "{} points ({} without equilibrium) → {}",
        points.len(),
        nc,
        csv.display()
    );
    Ok(if nc == 0 { 0 } else { 1 })
}
