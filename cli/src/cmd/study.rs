//! `railcurve study [baseline] [--out DIR]`: report folders of studies.

use super::CliError;
use clap::{Args, ValueEnum};
use std::path::PathBuf;
use std::time::Instant;

/// Which study.
#[derive(Debug, Clone, Copy, Default, ValueEnum)]
pub enum StudyKind {
    /// Three truck types × two profile families × four curves (the default job).
    #[default]
    Baseline,
    /// The figure families of the seed's chapter 3 (steady-state curving studies).
    Chapter3,
    /// The seed's chapter 4: curving/stability tradeoff and designs tuned to 120 mph.
    Chapter4,
}

/// `study` arguments.
#[derive(Debug, Clone, Args)]
pub struct StudyArgs {
    /// Study to run.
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

pub fn run(a: &StudyArgs) -> Result<i32, CliError> {
    let t = Instant::now();
    match a.kind {
        StudyKind::Baseline => {
            eprintln!("railcurve: baseline comparative study (3 trucks × 2 profiles × 4 curves, steady curving) → {}", a.out.display());
            let rows = railcurve::study::baseline_study(&a.out)
                .map_err(|e| CliError::Msg(e.to_string()))?;
            let nc = rows.iter().filter(|r| !r.result.converged).count();
            println!(
                "{:<16} {:<10} {:>6} {:>14} {:>12} {:>10}",
                "design", "wheel", "curve", "flanging W (N)", "lead AoA mrad", "status"
            );
            for r in &rows {
                let s = &r.result;
                if s.converged {
                    println!(
                        "{:<16} {:<10} {:>5}° {:>14.1} {:>12.3} {:>10}",
                        r.design,
                        r.wheel,
                        r.curve_deg,
                        s.flanging_wheel_work_n,
                        s.wheelsets
                            .first()
                            .map(|w| w.angle_of_attack_rad * 1e3)
                            .unwrap_or(f64::NAN),
                        "ok"
                    );
                } else {
                    println!(
                        "{:<16} {:<10} {:>5}° {:>14} {:>12} {:>10}",
                        r.design, r.wheel, r.curve_deg, "—", "—", s.status
                    );
                }
            }
            println!("\n{} cases ({} without equilibrium) in {:.2} s; report: {}/index.html, summary: {}/summary.md", rows.len(), nc, t.elapsed().as_secs_f64(), a.out.display(), a.out.display());
        }
        StudyKind::Chapter4 => {
            eprintln!(
                "railcurve: the seed's chapter 4 (curving/stability tradeoff) → {}",
                a.out.display()
            );
            let summary =
                railcurve::chapter4::chapter4(&a.out).map_err(|e| CliError::Msg(e.to_string()))?;
            println!("{summary}");
            println!(
                "done in {:.2} s; report: {}/index.html",
                t.elapsed().as_secs_f64(),
                a.out.display()
            );
        }
        StudyKind::Chapter3 => {
            eprintln!(
                "railcurve: the seed's chapter 3 figure families → {}",
                a.out.display()
            );
            let (n, nc) =
                railcurve::chapter3::chapter3(&a.out).map_err(|e| CliError::Msg(e.to_string()))?;
            println!("{n} steady solves ({nc} without equilibrium) in {:.2} s; report: {}/index.html, summary: {}/summary.md", t.elapsed().as_secs_f64(), a.out.display(), a.out.display());
        }
    }
    Ok(0)
}
