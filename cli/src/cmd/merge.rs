//! `railcurve sweep-merge DIR`: merge the shard files of a sharded sweep or roughness study
//! into the report of the unsharded run, after checking that every shard is there and that
//! all are of one run.

use super::{roughness, sweep, CliError, Out};
use crate::outln;
use railcurve::roughness::{summarize, Realisation};
use railcurve::sweep::Point;
use railcurve_report::roughness::RoughnessMeta;
use railcurve_report::shard::{gather, kind};
use railcurve_report::sweep::SweepMeta;
use std::path::Path;

pub fn run(dir: &Path, out: &mut Out) -> Result<i32, CliError> {
    match kind(dir)?.as_str() {
        sweep::SHARD_KIND => {
            let (meta, mut points, n): (SweepMeta, Vec<Point>, usize) =
                gather(dir, sweep::SHARD_KIND)?;
            points.sort_by_key(|p| (p.curve, p.index));
            let csv = railcurve_report::sweep::write_with(dir, &points, &meta)?;
            let nc = points.iter().filter(|p| !p.converged).count();
            outln!(
                out,
                "merged {n} shards: {} points ({nc} without equilibrium) → {}",
                points.len(),
                csv.display()
            );
            Ok(if nc == 0 { 0 } else { 1 })
        }
        roughness::SHARD_KIND => {
            let (meta, results, n): (RoughnessMeta, Vec<Realisation>, usize) =
                gather(dir, roughness::SHARD_KIND)?;
            let report = summarize(&meta.study, results)?;
            outln!(out, "merged {n} shards");
            roughness::write_report(dir, &report, &meta.model, out)
        }
        other => Err(CliError::input(format!(
            "shards in `{}` are of a `{other}` run, which this version cannot merge",
            dir.display()
        ))),
    }
}
