//! `railcurve study [baseline|parametric|tradeoff] [--out DIR]`: report folders of studies.
//! Exit code 1 when cases did not converge (the report is still written and says which).

use super::{CliError, Out};
use crate::outln;
use clap::{Args, ValueEnum};
use railcurve::studies::{baseline, curve_entry, parametric, tradeoff};
use std::path::PathBuf;
use std::time::Instant;

/// Which study.
#[derive(Debug, Clone, Copy, Default, ValueEnum)]
pub enum StudyKind {
    /// Three truck types × two profile families × four curves (the default job).
    #[default]
    Baseline,
    /// The steady-curving parameter studies (the seed's chapter 3).
    #[value(alias = "chapter3")]
    Parametric,
    /// The curving/stability tradeoff and designs tuned to 120 mph (the seed's chapter 4).
    #[value(alias = "chapter4")]
    Tradeoff,
    /// Dynamic curve entry of the full vehicles, spiral length and tangent-track hunting runs
    /// (the seed's chapter 5).
    #[value(alias = "chapter5")]
    CurveEntry,
}

/// `study` arguments.
#[derive(Debug, Clone, Args)]
pub struct StudyArgs {
    /// Study to run (`chapter3`, `chapter4` and `chapter5` are accepted for `parametric`,
    /// `tradeoff` and `curve-entry`;
    /// the Monte Carlo curve-entry study is its own command, `railcurve roughness`).
    #[arg(value_enum, default_value_t = StudyKind::Baseline)]
    pub kind: StudyKind,
    /// Output folder.
    #[arg(long, default_value = "railcurve-report")]
    pub out: PathBuf,
}

impl Default for StudyArgs {
    fn default() -> Self {
        Self {
            kind: StudyKind::Baseline,
            out: PathBuf::from("railcurve-report"),
        }
    }
}

pub fn run(a: &StudyArgs, out: &mut Out) -> Result<i32, CliError> {
    super::check_out_dir(&a.out)?;
    let t = Instant::now();
    let cache = super::table_cache();
    let failed = match a.kind {
        StudyKind::Baseline => {
            eprintln!("railcurve: baseline comparative study (3 trucks × 2 profiles × 4 curves, steady curving) → {}", a.out.display());
            let r = baseline::baseline_study(&cache)?;
            railcurve_report::studies::baseline::write(&a.out, &r)?;
            outln!(
                out,
                "{:<16} {:<10} {:>6} {:>14} {:>12} {:>10}",
                "design",
                "wheel",
                "curve",
                "flanging W (N)",
                "lead AoA mrad",
                "status"
            );
            for row in &r.rows {
                let s = &row.result;
                match (s.flanging_wheel_work_n, s.lead()) {
                    (Some(w), Some(l)) if s.converged => outln!(
                        out,
                        "{:<16} {:<10} {:>5}° {:>14.1} {:>12.3} {:>10}",
                        row.design,
                        row.wheel,
                        row.curve_deg,
                        w,
                        l.angle_of_attack_rad * 1e3,
                        "ok"
                    ),
                    _ => outln!(
                        out,
                        "{:<16} {:<10} {:>5}° {:>14} {:>12} {}",
                        row.design,
                        row.wheel,
                        row.curve_deg,
                        "—",
                        "—",
                        s.status
                    ),
                }
            }
            let nc = r.not_converged();
            outln!(out, "\n{} cases ({} without equilibrium) in {:.2} s; report: {}/index.html, summary: {}/summary.md", r.rows.len(), nc, t.elapsed().as_secs_f64(), a.out.display(), a.out.display());
            nc
        }
        StudyKind::Tradeoff => {
            eprintln!(
                "railcurve: the curving/stability tradeoff (the seed's chapter 4) → {}",
                a.out.display()
            );
            let r = tradeoff::tradeoff_study(&cache)?;
            railcurve_report::studies::tradeoff::write(&a.out, &r)?;
            out.push(&railcurve_report::studies::tradeoff::summary(&r).to_markdown());
            let failures = r.failures();
            outln!(
                out,
                "\n{failures} analyses without a result (see summary.md); done in {:.2} s; report: {}/index.html",
                t.elapsed().as_secs_f64(),
                a.out.display()
            );
            failures
        }
        StudyKind::CurveEntry => {
            eprintln!(
                "railcurve: curve entry of the full vehicles (the seed's chapter 5) → {}",
                a.out.display()
            );
            let r = curve_entry::curve_entry_study(&curve_entry::Config::default(), &cache)?;
            railcurve_report::studies::curve_entry::write(&a.out, &r)?;
            for (i, f) in r.findings.iter().enumerate() {
                outln!(out, "{}", railcurve_report::studies::finding_line(i + 1, f));
            }
            let failures = r.failures();
            outln!(
                out,
                "\n{} runs ({failures} did not complete) in {:.2} s; report: {}/index.html, summary: {}/summary.md",
                r.entries.len() + r.spirals.len() + r.tangent.len(),
                t.elapsed().as_secs_f64(),
                a.out.display(),
                a.out.display()
            );
            failures
        }
        StudyKind::Parametric => {
            eprintln!(
                "railcurve: steady-curving parameter studies (the seed's chapter 3) → {}",
                a.out.display()
            );
            let r = parametric::parametric_study(&cache)?;
            railcurve_report::studies::parametric::write(&a.out, &r)?;
            let nc = r.not_converged();
            outln!(out, "{} steady solves ({nc} without equilibrium) in {:.2} s; report: {}/index.html, summary: {}/summary.md", r.solves(), t.elapsed().as_secs_f64(), a.out.display(), a.out.display());
            nc + r
                .misalignments
                .iter()
                .filter(|m| !m.result.converged)
                .count()
        }
    };
    if failed > 0 {
        eprintln!(
            "{failed} cases did not converge (reported in the summary, no numbers given for them)"
        );
    }
    Ok(if failed == 0 { 0 } else { 1 })
}
