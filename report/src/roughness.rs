//! Reports of the Monte Carlo curve-entry study (`railcurve roughness`): `realisations.csv`
//! (one row per realisation), `percentiles.csv` (per metric), `convergence.csv` and its plot
//! (the 95th percentile against the number of realisations), `summary.md` and `index.html`.

use crate::csv::opt;
use crate::{num, Csv, Plot, ReportDir, ReportError, Series};
use railcurve::roughness::{RoughnessReport, CONVERGENCE_TOLERANCE};
use std::path::{Path, PathBuf};

/// `realisations.csv`: every realisation with its draws, status and peaks (empty cells for a
/// run that did not complete). SI units.
pub fn realisations(r: &RoughnessReport) -> Csv {
    let mut csv = Csv::new(&[
        "realisation",
        "irregularity_seed",
        "mu",
        "completed",
        "status",
        "peak_lateral_force_n",
        "peak_l_over_v",
        "peak_flanging_work_n",
        "steps",
    ]);
    for x in &r.realisations {
        csv.push(vec![
            x.index.to_string(),
            x.irregularity_seed.to_string(),
            num(x.mu),
            x.completed.to_string(),
            x.status.clone(),
            opt(x.peak_lateral_force_n),
            opt(x.peak_l_over_v),
            opt(x.peak_flanging_work_n),
            x.steps.to_string(),
        ]);
    }
    csv
}

/// `percentiles.csv`: per metric, its distribution and convergence check.
pub fn percentiles(r: &RoughnessReport) -> Csv {
    let mut csv = Csv::new(&[
        "metric",
        "unit",
        "n",
        "mean",
        "std",
        "p50",
        "p90",
        "p95",
        "p99",
        "max",
        "p95_ci_low",
        "p95_ci_high",
        "p95_first_half",
        "p95_change_rel",
        "p95_ci_rel",
        "converged",
    ]);
    for m in &r.metrics {
        let p = &m.percentiles;
        csv.push(vec![
            m.name.clone(),
            m.unit.clone(),
            m.n.to_string(),
            num(m.mean),
            num(m.std),
            num(p.p50),
            num(p.p90),
            num(p.p95),
            num(p.p99),
            num(p.max),
            num(m.p95_ci.0),
            num(m.p95_ci.1),
            opt(m.p95_first_half),
            opt(m.p95_change_rel),
            num(m.p95_ci_rel),
            m.converged.to_string(),
        ]);
    }
    csv
}

/// The plain-words summary.
pub fn summary(r: &RoughnessReport, model: &str) -> String {
    let s = &r.study;
    let e = &s.entry;
    let mut t = format!(
        "# Monte Carlo curve entry over random track: `{model}`\n\n\
         {} realisations of FRA class {} alignment ({}–{} m wavelengths, {} cosines), friction \
         uniform on [{}, {}], seed {}; curve {:.6} 1/m (radius {:.1} m), superelevation {:.4} rad, \
         {:.3} m/s, {} m tangent, {} m spiral, {} m curve.\n\n\
         {} completed, {} did not (left out of the statistics).\n\n\
         | metric | unit | n | mean | p50 | p90 | p95 (95 % CI) | p99 | max | converged |\n\
         |---|---|---|---|---|---|---|---|---|---|\n",
        s.realisations,
        s.fra_class.number(),
        s.band_m.0,
        s.band_m.1,
        s.components,
        s.mu.0,
        s.mu.1,
        s.seed,
        e.curvature,
        1.0 / e.curvature.abs(),
        e.cant,
        e.speed,
        e.tangent_m,
        e.spiral_m,
        e.curve_m,
        r.completed,
        r.failed,
    );
    for m in &r.metrics {
        let p = &m.percentiles;
        t += &format!(
            "| {} | {} | {} | {:.4} | {:.4} | {:.4} | {:.4} ({:.4}–{:.4}) | {:.4} | {:.4} | {} |\n",
            m.name,
            m.unit,
            m.n,
            m.mean,
            p.p50,
            p.p90,
            p.p95,
            m.p95_ci.0,
            m.p95_ci.1,
            p.p99,
            p.max,
            if m.converged { "yes" } else { "no" }
        );
    }
    t += &format!(
        "\nConvergence: the 95th percentile of the first half of the realisations against all of \
         them, and the half-width of its distribution-free 95 % confidence interval, both within \
         {:.0} % of its value, say that N is enough. Percentiles interpolate between order \
         statistics (NumPy's default).\n",
        CONVERGENCE_TOLERANCE * 100.0
    );
    for m in r.metrics.iter().filter(|m| !m.converged) {
        t += &format!(
            "- `{}` is not converged (change {} , CI half-width {:.1} %): run more realisations.\n",
            m.name,
            m.p95_change_rel
                .map(|c| format!("{:.1} %", 100.0 * c))
                .unwrap_or_else(|| "not available".into()),
            100.0 * m.p95_ci_rel
        );
    }
    t
}

/// Write the report folder of `r` into `out`; returns the path of `percentiles.csv`.
pub fn write(out: &Path, r: &RoughnessReport, model: &str) -> Result<PathBuf, ReportError> {
    let mut dir = ReportDir::create(out)?;
    dir.csv("realisations.csv", &realisations(r))?;
    let pc = dir.csv("percentiles.csv", &percentiles(r))?;
    let mut conv = Csv::new(&["metric", "realisations", "p95", "p95_over_final"]);
    let mut series = Vec::new();
    for m in &r.metrics {
        let fin = m.percentiles.p95;
        for (n, p) in &m.p95_against_n {
            conv.push(vec![m.name.clone(), n.to_string(), num(*p), num(p / fin)]);
        }
        series.push(Series {
            label: m.name.clone(),
            points: m
                .p95_against_n
                .iter()
                .map(|(n, p)| (*n as f64, p / fin))
                .collect(),
        });
    }
    dir.csv("convergence.csv", &conv)?;
    if series.iter().any(|s| s.points.len() >= 2) {
        dir.figure(
            "p95_convergence.svg",
            &Plot {
                title: "95th percentile against the number of realisations".into(),
                x_label: "realisations".into(),
                y_label: "p95 / p95 of all (-)".into(),
                log_x: false,
                log_y: false,
                series,
            },
            "95th percentile of each metric over the first n realisations, relative to all N",
        )?;
    }
    dir.summary(summary(r, model))?;
    dir.index(
        &format!("railcurve roughness study ({model})"),
        "Monte Carlo curve entry over FRA alignment and friction; SI units; work in N (J/m).",
    )?;
    Ok(pc)
}

/// What the merge of a sharded study needs (the `meta` of its shard files).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RoughnessMeta {
    /// The study.
    pub study: railcurve::roughness::RoughnessStudy,
    /// The model's name.
    pub model: String,
}
