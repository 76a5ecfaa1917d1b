//! Creep-curve reports (`railcurve creep-curve --out DIR`): `creep_curve.csv` (the varied
//! creepage, then per law `Fx`, `Fy` in N, `Mz` in N·m and the utilisation `|F|/(μN)`),
//! `creep_curve.svg` (the utilisation of every law against the creepage), `summary.md` (inputs
//! with units and the largest difference of each law from the reference) and `index.html`,
//! every file written atomically. Also the text printed by the command.

use crate::{num, Csv, Plot, ReportDir, ReportError, Series};
use railcurve::creep_curve::{CreepCurveReport, Creepage, RICHARDSON};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The varied creepage's CSV column (`xi`, `eta`, `spin_per_m`: the unit in the name).
fn column(c: Creepage) -> &'static str {
    c.key()
}

/// The creepage in its unit, for text (`ξ = 0.0025`, `φ = 0.5 1/m`).
fn at(c: Creepage, v: f64) -> String {
    match c {
        Creepage::Xi => format!("ξ = {v:.6}"),
        Creepage::Eta => format!("η = {v:.6}"),
        Creepage::SpinPerM => format!("φ = {v:.6} 1/m"),
    }
}

/// The CSV table.
pub fn csv(r: &CreepCurveReport) -> Csv {
    let mut header = vec![column(r.varied).to_string()];
    for c in &r.curves {
        for q in ["fx_n", "fy_n", "mz_nm", "utilisation"] {
            header.push(format!("{}.{q}", c.law));
        }
    }
    let mut t = Csv::new(&header);
    for (k, v) in r.creepage.iter().enumerate() {
        let mut row = vec![num(*v)];
        for c in &r.curves {
            let p = c.points[k];
            row.extend([p.fx_n, p.fy_n, p.mz_nm, p.utilisation].map(num));
        }
        t.push(row);
    }
    t
}

/// The plot: `|F|/(μN)` against the varied creepage, one line per law.
pub fn plot(r: &CreepCurveReport) -> Plot {
    Plot {
        title: format!(
            "Creep curves, a = {:.2} mm, b = {:.2} mm, N = {:.1} kN, μ = {}",
            r.a_m * 1e3,
            r.b_m * 1e3,
            r.normal_n * 1e-3,
            r.mu
        ),
        x_label: r.varied.label().into(),
        y_label: "tangential force |F| / (μN) (-)".into(),
        log_x: false,
        log_y: false,
        series: r
            .curves
            .iter()
            .map(|c| Series {
                label: law_label(r, &c.law),
                points: r
                    .creepage
                    .iter()
                    .zip(&c.points)
                    .map(|(v, p)| (*v, p.utilisation))
                    .collect(),
            })
            .collect(),
    }
}

fn law_label(r: &CreepCurveReport, law: &str) -> String {
    match (law, r.exact_grid, r.richardson_grid) {
        ("exact", Some((nx, ny)), _) => format!("exact ({nx} × {ny})"),
        (RICHARDSON, Some((nx, ny)), Some((cx, cy))) => {
            format!("exact, Richardson {nx} × {ny} / {cx} × {cy}")
        }
        _ => law.to_string(),
    }
}

fn fixed(r: &CreepCurveReport) -> String {
    let mut parts = Vec::new();
    if r.varied != Creepage::Xi {
        parts.push(format!("ξ = {}", r.xi));
    }
    if r.varied != Creepage::Eta {
        parts.push(format!("η = {}", r.eta));
    }
    if r.varied != Creepage::SpinPerM {
        parts.push(format!("φ = {} 1/m", r.spin_per_m));
    }
    parts.join(", ")
}

/// The markdown summary: inputs with units and the largest differences.
pub fn summary(r: &CreepCurveReport) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Creep curves\n");
    let _ = writeln!(
        s,
        "Patch: a = {} mm (rolling), b = {} mm (lateral), a/b = {:.4}, N = {} N, μ = {}, μN = {} N, \
         G = {:e} Pa, ν = {}.",
        r.a_m * 1e3,
        r.b_m * 1e3,
        r.a_m / r.b_m,
        r.normal_n,
        r.mu,
        r.mu_n,
        r.shear_modulus_pa,
        r.poisson
    );
    let (first, last) = (r.creepage[0], r.creepage[r.creepage.len() - 1]);
    let _ = writeln!(
        s,
        "Varied: {} from {first} to {last} ({} points); fixed: {}.",
        r.varied.label(),
        r.creepage.len(),
        fixed(r)
    );
    if let Some((nx, ny)) = r.exact_grid {
        let _ = writeln!(
            s,
            "The exact law (Kalker's exact theory) is solved on a {nx} × {ny} grid over the patch."
        );
    }
    if let Some((cx, cy)) = r.richardson_grid {
        let _ = writeln!(
            s,
            "`{RICHARDSON}` is the first-order Richardson extrapolation 2 F(fine) − F(coarse) of \
             the exact forces from that grid and a {cx} × {cy} one (the exact law is first order \
             in the element size)."
        );
    }
    let _ = writeln!(
        s,
        "\nUnits in `creep_curve.csv`: the creepage column `{}` ({}), `LAW.fx_n` and `LAW.fy_n` \
         in N, `LAW.mz_nm` in N·m (forces and moment on the wheel), `LAW.utilisation` = \
         √(Fx² + Fy²)/(μN) (-). The plot shows the utilisation.\n",
        column(r.varied),
        if r.varied == Creepage::SpinPerM {
            "1/m"
        } else {
            "-"
        }
    );
    let _ = writeln!(
        s,
        "## Largest differences from `{}`\n",
        law_label(r, r.reference_law())
    );
    let _ = writeln!(
        s,
        "|ΔF| = √(ΔFx² + ΔFy²), the tangential force difference from the reference at the same \
         creepage (the spin moment is not included).\n"
    );
    if r.differences.is_empty() {
        let _ = writeln!(s, "Only one law: nothing to compare.");
    } else {
        let _ = writeln!(
            s,
            "| law | max \\|ΔF\\|/(μN) | at | \\|F\\|/(μN) there | reference \\|F\\|/(μN) |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|");
        for d in &r.differences {
            let _ = writeln!(
                s,
                "| {} | {:.4} | {} | {:.4} | {:.4} |",
                law_label(r, &r.curves[d.law_index].law),
                d.max_force_difference_over_mu_n,
                at(r.varied, d.at_creepage),
                d.utilisation,
                d.reference_utilisation
            );
        }
    }
    s
}

/// Write the report of `r` into `out`. Returns the index.
pub fn write(out: &Path, r: &CreepCurveReport) -> Result<PathBuf, ReportError> {
    let mut dir = ReportDir::create(out)?;
    dir.csv("creep_curve.csv", &csv(r))?;
    dir.figure(
        "creep_curve.svg",
        &plot(r),
        format!(
            "Tangential force |F|/(μN) against {} for every law",
            r.varied.label()
        ),
    )?;
    dir.summary(summary(r))?;
    dir.index(
        "Creep curves",
        "Creep-force curves of several creep laws on one Hertzian patch.",
    )
}

/// The text printed by `railcurve creep-curve` (without `--json`).
pub fn text(r: &CreepCurveReport) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "creep curves: a = {:.3} mm × b = {:.3} mm, N = {:.1} N, μ = {} (μN = {:.1} N), G = {:.4e} Pa, ν = {}",
        r.a_m * 1e3,
        r.b_m * 1e3,
        r.normal_n,
        r.mu,
        r.mu_n,
        r.shear_modulus_pa,
        r.poisson
    );
    let (first, last) = (r.creepage[0], r.creepage[r.creepage.len() - 1]);
    let _ = writeln!(
        s,
        "varied {} from {first} to {last} ({} points); fixed {}",
        r.varied.label(),
        r.creepage.len(),
        fixed(r)
    );
    let laws: Vec<String> = r.curves.iter().map(|c| law_label(r, &c.law)).collect();
    let _ = writeln!(s, "laws: {}", laws.join(", "));
    let _ = writeln!(
        s,
        "largest tangential force differences |ΔF|/(μN) from {}:",
        law_label(r, r.reference_law())
    );
    if r.differences.is_empty() {
        let _ = writeln!(s, "  (only one law)");
    }
    for d in &r.differences {
        let _ = writeln!(
            s,
            "  {:<17} {:.4} at {} (|F|/μN {:.4} vs {:.4})",
            law_label(r, &r.curves[d.law_index].law),
            d.max_force_difference_over_mu_n,
            at(r.varied, d.at_creepage),
            d.utilisation,
            d.reference_utilisation
        );
    }
    s
}
