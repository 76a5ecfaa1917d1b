//! `railcurve roughness`: the Monte Carlo curve-entry study over random FRA alignment and
//! friction (percentiles of peak force, L/V and work, with a convergence check); with
//! `--shard I/N` only that share of the realisations, merged by `railcurve sweep-merge`.

use super::{CliError, ContactArgs, EntryArgs, ModelArgs, Out};
use crate::outln;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use railcurve::roughness::{
    run_selection_with, summarize, Realisation, RoughnessReport, RoughnessStudy, BAND_M, COMPONENTS,
};
use railcurve::runtime::track::spectrum::FraClass;
use railcurve::shard::Shard;
use railcurve_report::roughness::RoughnessMeta;
use railcurve_report::shard::ShardFile;
use std::path::{Path, PathBuf};

/// `roughness` arguments.
#[derive(Debug, Args)]
pub struct RoughnessArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Number of realisations N.
    #[arg(long, default_value_t = 64)]
    pub realisations: usize,
    /// FRA track class of the alignment spectrum (1–6).
    #[arg(long, default_value_t = 4)]
    pub fra_class: u8,
    /// Friction coefficient range `MIN:MAX`, drawn uniformly per realisation (default: the
    /// deck's or `--mu`'s value for all).
    #[arg(long, value_name = "MIN:MAX")]
    pub mu_range: Option<String>,
    /// Seed of the study (realisation i depends on the seed and i only).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    #[command(flatten)]
    pub entry: EntryArgs,
    #[command(flatten)]
    pub contact: ContactArgs,
    /// Compute only shard I of N (`I/N`) of the realisations into `shard-I-of-N.json`
    /// (`railcurve sweep-merge DIR` merges them).
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Output folder.
    #[arg(long, default_value = "railcurve-roughness")]
    pub out: PathBuf,
}

/// The kind tag of roughness shard files.
pub const SHARD_KIND: &str = "roughness";

fn parse_mu(s: &str) -> Result<(f64, f64), CliError> {
    let bad = || {
        CliError::input(format!(
            "--mu-range `{s}`: expected MIN:MAX (e.g. 0.3:0.5) or one value"
        ))
    };
    let num = |t: &str| t.trim().parse::<f64>().map_err(|_| bad());
    match s.split_once(':') {
        Some((a, b)) => Ok((num(a)?, num(b)?)),
        None => {
            let v = num(s)?;
            Ok((v, v))
        }
    }
}

pub fn run(a: &RoughnessArgs, out: &mut Out) -> Result<i32, CliError> {
    super::check_out_dir(&a.out)?;
    let spec = a.contact.apply(a.model.spec()?)?;
    let configured = spec.configure()?;
    super::notes(&configured.notes);
    super::profile_warnings(&railcurve::setup::contact::profile_warnings(
        &configured.contact_config()?,
    ));
    let deck_mu = configured.contact_config()?.options.friction;
    let model = configured.model.info().name.clone();
    let entry = a.entry.entry()?;
    let fra_class = FraClass::from_number(a.fra_class).map_err(|_| {
        CliError::input(format!(
            "--fra-class {}: FRA track classes are 1 to 6",
            a.fra_class
        ))
    })?;
    let study = RoughnessStudy {
        entry,
        fra_class,
        band_m: BAND_M,
        components: COMPONENTS,
        mu: match &a.mu_range {
            Some(s) => parse_mu(s)?,
            None => (deck_mu, deck_mu),
        },
        realisations: a.realisations,
        seed: a.seed,
    };
    study.validate()?;
    let meta = RoughnessMeta {
        study: study.clone(),
        model,
    };
    let fp = study.fingerprint(&spec);
    let cache = super::table_cache();
    if let Some(sh) = &a.shard {
        let shard = Shard::parse(sh).map_err(|e| CliError::input(e.to_string()))?;
        let path = a.out.join(railcurve_report::shard::file_name(shard));
        let results = match railcurve_report::shard::existing::<
            RoughnessMeta,
            railcurve::roughness::Realisation,
        >(&a.out, shard, SHARD_KIND, &fp)
        {
            Some(f) if f.meta == meta => {
                eprintln!("shard {shard} is already done in {}", path.display());
                f.results
            }
            _ => {
                let mine = shard.tasks(study.realisations);
                let results = with_progress(mine.len(), |cb| {
                    run_selection_with(&spec, &cache, &study, &mine, cb)
                })?;
                railcurve_report::shard::write(
                    &a.out,
                    &ShardFile {
                        format: railcurve_report::shard::FORMAT.into(),
                        kind: SHARD_KIND.into(),
                        fingerprint: fp.clone(),
                        shard,
                        n_tasks: study.realisations,
                        tasks: mine,
                        meta: meta.clone(),
                        results: results.clone(),
                    },
                )?;
                results
            }
        };
        let failed = results.iter().filter(|r| !r.completed).count();
        outln!(
            out,
            "shard {shard}: {} realisations of {} ({failed} did not complete) → {}",
            results.len(),
            study.realisations,
            path.display()
        );
        return Ok(if failed == 0 { 0 } else { 1 });
    }
    if study.fra_class.number() <= 4 {
        eprintln!(
            "note: the FRA class-{} alignment roughness is quoted from the secondary literature \
             (see the docs of railcurve_runtime::track::spectrum)",
            study.fra_class.number()
        );
    }
    let all: Vec<usize> = (0..study.realisations).collect();
    let results = with_progress(all.len(), |cb| {
        run_selection_with(&spec, &cache, &study, &all, cb)
    })?;
    let report = summarize(&study, results)?;
    write_report(&a.out, &report, &meta.model, out)
}

/// Run `f` with a progress bar of `n` realisations on stderr (drawn only on a terminal).
fn with_progress<T>(n: usize, f: impl FnOnce(&(dyn Fn(&Realisation) + Sync)) -> T) -> T {
    let bar = ProgressBar::new(n as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} realisations ({eta} left)")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let out = f(&|_| bar.inc(1));
    bar.finish_and_clear();
    out
}

/// Write the report of a study and print its summary; exit 1 when a realisation did not
/// complete.
pub fn write_report(
    dir: &Path,
    report: &RoughnessReport,
    model: &str,
    out: &mut Out,
) -> Result<i32, CliError> {
    let pc = railcurve_report::roughness::write(dir, report, model)?;
    outln!(
        out,
        "{model}: {} realisations over FRA class {} alignment, {} completed, {} did not",
        report.study.realisations,
        report.study.fra_class.number(),
        report.completed,
        report.failed
    );
    outln!(
        out,
        "{:<22} {:>5} {:>12} {:>12} {:>12} {:>12} {:>12}  converged",
        "metric (SI)",
        "n",
        "p50",
        "p90",
        "p95",
        "p99",
        "max"
    );
    for m in &report.metrics {
        let p = &m.percentiles;
        outln!(
            out,
            "{:<22} {:>5} {:>12.5e} {:>12.5e} {:>12.5e} {:>12.5e} {:>12.5e}  {}",
            m.name,
            m.n,
            p.p50,
            p.p90,
            p.p95,
            p.p99,
            p.max,
            if m.converged {
                "yes".to_string()
            } else {
                format!(
                    "no (p95 moved {} from N/2 to N, CI ±{:.1} %)",
                    m.p95_change_rel
                        .map(|c| format!("{:.1} %", 100.0 * c))
                        .unwrap_or_else(|| "?".into()),
                    100.0 * m.p95_ci_rel
                )
            }
        );
    }
    outln!(out, "percentiles: {}", pc.display());
    Ok(if report.failed == 0 { 0 } else { 1 })
}
