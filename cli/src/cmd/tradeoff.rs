//! `railcurve tradeoff`: critical speed against curving work as one parameter varies (the
//! seed's figs 4.3–4.10), or the design regions over two parameters (`--vary2`).

use super::{CliError, ContactArgs, ModelArgs, Out};
use crate::outln;
use clap::Args;
use railcurve::studies::{balanced_case, CURVES_DEG};
use railcurve::sweep::Vary;
use railcurve::tradeoff::{
    region_map, tradeoff, DesignFamily, RegionAxis, RegionClass, RegionCriteria, RegionPlane,
    TARGET_CRITICAL_SPEED,
};
use railcurve::units::{mph, MPS_PER_MPH};
use railcurve_report::tradeoff::critical_cell;
use std::path::PathBuf;

/// `tradeoff` arguments.
#[derive(Debug, Args)]
pub struct TradeoffArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub contact: ContactArgs,
    /// The parameter and its grid: `KEY=START:STOP:N` (START/STOP with optional units).
    #[arg(long)]
    pub vary: String,
    /// Logarithmic spacing.
    #[arg(long)]
    pub log: bool,
    /// A second parameter and its grid, `KEY=START:STOP:N`: map the design regions over the
    /// `--vary` × `--vary2` grid (stability and curving boundaries, seed figs 2.18, 4.1, 4.2).
    #[arg(long)]
    pub vary2: Option<String>,
    /// Logarithmic spacing of `--vary2`.
    #[arg(long)]
    pub log2: bool,
    /// Stability criterion of the region map: critical speed at least this, mph.
    #[arg(long, value_name = "MPH", default_value_t = mph(TARGET_CRITICAL_SPEED))]
    pub target_mph: f64,
    /// Curving criterion of the region map: work at the flanging wheel on the 10° curve at most
    /// this, N (no curving boundary without it).
    #[arg(long, value_name = "N")]
    pub work_limit_n: Option<f64>,
    /// Output folder.
    #[arg(long, default_value = "railcurve-tradeoff")]
    pub out: PathBuf,
}

pub fn run(a: &TradeoffArgs, out: &mut Out) -> Result<i32, CliError> {
    super::check_out_dir(&a.out)?;
    let spec = a.contact.apply(a.model.spec()?)?;
    let probe = spec.configure()?;
    super::profile_warnings(&railcurve::setup::contact::profile_warnings(
        &probe.contact_config()?,
    ));
    let vary = Vary::parse(&a.vary, probe.model.as_ref(), a.log)?;
    let wheel = probe.contact_config()?.main().wheel.to_string();
    let name = probe.label.clone();
    if !(a.target_mph.is_finite() && a.target_mph > 0.0) {
        return Err(CliError::input(format!(
            "--target-mph {}: must be a positive speed",
            a.target_mph
        )));
    }
    if let Some(w) = a.work_limit_n {
        if !(w.is_finite() && w > 0.0) {
            return Err(CliError::input(format!(
                "--work-limit-n {w}: must be a positive work, N"
            )));
        }
    }
    let target = a.target_mph * MPS_PER_MPH;
    let cache = super::table_cache();
    if let Some(v2) = &a.vary2 {
        let vary2 = Vary::parse(v2, probe.model.as_ref(), a.log2).map_err(|e| {
            let m = e.to_string();
            CliError::input(if m.starts_with("--vary") {
                m.replacen("--vary", "--vary2", 1)
            } else {
                format!("--vary2: {m}")
            })
        })?;
        if vary2.key == vary.key {
            return Err(CliError::input(format!(
                "--vary2 varies `{}` again; choose a second parameter",
                vary.key
            )));
        }
        let axis = |v: &Vary| RegionAxis {
            key: v.key.clone(),
            values: v.values.clone(),
            log: v.log,
        };
        let map = region_map(
            &spec,
            &cache,
            &axis(&vary),
            &axis(&vary2),
            RegionPlane::Parameters,
            &RegionCriteria {
                target_critical_speed_mps: target,
                curve: balanced_case(10.0)?,
                work_limit_n: a.work_limit_n,
            },
        )?;
        let csv = railcurve_report::tradeoff::write_regions(
            &a.out,
            &map,
            &format!("{name} ({wheel}): design regions"),
        )?;
        let undetermined = map.count(RegionClass::Undetermined);
        outln!(
            out,
            "{} designs: stable and curves well {}, stable only {}, curves well only {}, neither {}{} (stable: V_cr ≥ {} mph{})",
            map.cells.len(),
            map.count(RegionClass::StableAndCurvesWell),
            map.count(RegionClass::StableOnly),
            map.count(RegionClass::CurvesWellOnly),
            map.count(RegionClass::Neither),
            if undetermined > 0 {
                format!(", undetermined {undetermined}")
            } else {
                String::new()
            },
            a.target_mph,
            a.work_limit_n
                .map(|l| format!("; curves well: W 10° ≤ {l} N"))
                .unwrap_or_default()
        );
        outln!(out, "→ {}", csv.display());
        return Ok(if undetermined == 0 { 0 } else { 1 });
    }
    let family = DesignFamily {
        name: name.clone(),
        setup: spec,
        key: vary.key.clone(),
        range: vary.range(),
    };
    let cases = CURVES_DEG
        .iter()
        .map(|&d| balanced_case(d))
        .collect::<Result<Vec<_>, _>>()?;
    let pts = tradeoff(&family, &cache, &vary.values, &cases)?;
    let csv = railcurve_report::tradeoff::write_tradeoff(
        &a.out,
        &name,
        &wheel,
        &vary.key,
        &pts,
        &CURVES_DEG,
        target,
    )?;
    outln!(
        out,
        "{:>14} {:>12} {:>10} {:>10} {:>10} {:>10}",
        vary.key,
        "Vcr (m/s)",
        "W 2.5° (N)",
        "W 5°",
        "W 10°",
        "W 20°"
    );
    for p in &pts {
        let w: Vec<String> = p
            .work
            .iter()
            .map(|w| w.map(|x| format!("{x:.0}")).unwrap_or_else(|| "—".into()))
            .collect();
        outln!(
            out,
            "{:>14.4e} {:>12} {:>10} {:>10} {:>10} {:>10}",
            p.value,
            critical_cell(&p.stability),
            w[0],
            w[1],
            w[2],
            w[3]
        );
    }
    outln!(out, "→ {}", csv.display());
    let failed = pts
        .iter()
        .filter(|p| p.stability.effective_critical_speed().is_none())
        .count();
    if failed > 0 {
        eprintln!("{failed} critical-speed analyses failed (\"failed\" in the table; the stability column of tradeoff.csv says why)");
    }
    Ok(if failed == 0 { 0 } else { 1 })
}
