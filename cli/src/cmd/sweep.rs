//! `railcurve sweep`: one parameter over a grid on several curves, CSV + SVG + index.html,
//! resumable from its checkpoint; with `--shard I/N` only that share of the tasks, into a shard
//! file that `railcurve sweep-merge` merges.

use super::{CliError, ContactArgs, ModelArgs, Out};
use crate::outln;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use railcurve::contracts::STEERING_PARAMS;
use railcurve::runtime::track::geometry as tg;
use railcurve::shard::Shard;
use railcurve::studies::{CURVES_DEG, SUPERELEVATION_IN};
use railcurve::sweep::{
    curves_from_degrees, fingerprint, run as run_sweep, run_tasks, shard_tasks, tasks, Point, Vary,
};
use railcurve_report::shard::ShardFile;
use railcurve_report::sweep::{Checkpoint, Resume, SweepMeta};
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
    /// Compute only shard I of N (`I/N`, I from 0) of the sweep's tasks and write
    /// `shard-I-of-N.json` into `--out`; `railcurve sweep-merge DIR` merges the N shards into
    /// the report of the unsharded run (for Slurm job arrays: `--shard $SLURM_ARRAY_TASK_ID/N`).
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Output folder (a partial sweep of the same run there is resumed).
    #[arg(long, default_value = "railcurve-sweep")]
    pub out: PathBuf,
}

pub fn run(a: &SweepArgs, out: &mut Out) -> Result<i32, CliError> {
    let spec = a.contact.apply(a.model.spec()?)?;
    let probe = spec.configure()?;
    super::profile_warnings(&railcurve::setup::contact::profile_warnings(
        &probe.contact_config()?,
    ));
    let vary = Vary::parse(&a.vary, probe.model.as_ref(), a.log)?;
    if !STEERING_PARAMS.contains(&vary.key.as_str()) {
        super::notes(&probe.notes);
    }
    let info = probe.model.info();
    let unit = info
        .param_index(&vary.key)
        .map(|i| railcurve::units::si_unit(info.params[i].dim))
        .unwrap_or_default();
    let curves = curves_from_degrees(
        &a.curve_deg,
        a.superelevation_in,
        a.rail_spacing_m,
        a.cant_deficiency_in,
        a.speed_mps,
    )?;
    let name = info.name.clone();
    let meta = SweepMeta {
        figure_note: format!(
            "— model `{name}`, {} in superelevation, cant deficiency {} in.",
            a.superelevation_in, a.cant_deficiency_in
        ),
        vary,
        unit,
        curves,
        model: name,
    };
    let fp = fingerprint(&spec, &meta.vary, &meta.curves);
    if let Some(sh) = &a.shard {
        let shard = Shard::parse(sh).map_err(|e| CliError::input(e.to_string()))?;
        return run_shard(&spec, &meta, &fp, shard, &a.out, out);
    }
    let (vary, curves) = (&meta.vary, &meta.curves);
    let (checkpoint, done, resume) = Checkpoint::open(&a.out, &fp, curves)?;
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
    let points = run_sweep(&spec, &super::table_cache(), vary, curves, &done, &on_point)?;
    bar.finish_and_clear();
    let csv = railcurve_report::sweep::write_with(&a.out, &points, &meta)?;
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

/// The kind tag of sweep shard files.
pub const SHARD_KIND: &str = "sweep";

fn run_shard(
    spec: &railcurve::SetupSpec,
    meta: &SweepMeta,
    fp: &str,
    shard: Shard,
    dir: &std::path::Path,
    out: &mut Out,
) -> Result<i32, CliError> {
    let (nc, nv) = (meta.curves.len(), meta.vary.values.len());
    let n_tasks = tasks(nc, nv).len();
    let path = dir.join(railcurve_report::shard::file_name(shard));
    let points =
        match railcurve_report::shard::existing::<SweepMeta, Point>(dir, shard, SHARD_KIND, fp) {
            Some(f) if f.meta == *meta => {
                eprintln!("shard {shard} is already done in {}", path.display());
                f.results
            }
            _ => {
                let mine = shard_tasks(shard, nc, nv);
                let points = run_tasks(
                    spec,
                    &super::table_cache(),
                    &meta.vary,
                    &meta.curves,
                    &mine,
                    &[],
                    &|_| {},
                )?;
                railcurve_report::shard::write(
                    dir,
                    &ShardFile {
                        format: railcurve_report::shard::FORMAT.into(),
                        kind: SHARD_KIND.into(),
                        fingerprint: fp.into(),
                        shard,
                        n_tasks,
                        tasks: mine.iter().map(|t| t.id).collect(),
                        meta: meta.clone(),
                        results: points.clone(),
                    },
                )?;
                points
            }
        };
    let failed = points.iter().filter(|p| !p.converged).count();
    outln!(
        out,
        "shard {shard}: {} points of {} ({} tasks of {n_tasks}; {failed} without equilibrium) → {}",
        points.len(),
        nc * nv,
        shard.tasks(n_tasks).len(),
        path.display()
    );
    Ok(if failed == 0 { 0 } else { 1 })
}
