//! The tradeoff study's report: `tradeoff.csv` (every sweep), the tradeoff curves, the tuned
//! designs against curvature, the designs and the region map in the shear/bending plane,
//! `design_regions.csv`, `summary.md` and `index.html`.

use crate::csv::opt;
use crate::tradeoff::{
    critical_cell, regions_plot, regions_table, stability_text, tradeoff_series,
};
use crate::{num, Csv, Plot, ReportDir, ReportError, Series, Summary};
use railcurve::steady::SteadyResult;
use railcurve::studies::tradeoff::{TradeoffReport, WHEELS};
use railcurve::studies::CURVES_DEG;
use railcurve::tradeoff::{RegionClass, RegionMap, TuneOutcome, TARGET_CRITICAL_SPEED, V_RANGE};
use railcurve::units::mph;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn tuned_table(r: &TradeoffReport) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "| design | wheel | tuned parameter | value (SI) | V_cr (mph) | W 2.5° (N) | W 5° (N) | W 10° (N) | W 20° (N) |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
    for t in &r.tuned {
        let _ = write!(
            s,
            "| {} | {} | {}{} | {:.4e} | {:.1} |",
            t.family,
            t.wheel,
            t.key,
            if t.fallback {
                " (own element at mid-range)"
            } else {
                ""
            },
            t.value,
            mph(t.critical_speed_mps)
        );
        for c in &t.curving {
            let _ = write!(
                s,
                " {} |",
                c.flanging_wheel_work_n
                    .map(|w| format!("{w:.0}"))
                    .unwrap_or_else(|| "no equilibrium".into())
            );
        }
        let _ = writeln!(s);
    }
    s
}

fn untuned_text(o: &TuneOutcome) -> String {
    match o {
        TuneOutcome::Tuned { .. } => "tuned".into(),
        TuneOutcome::NotBracketed { low_mps, high_mps } => format!(
            "120 mph is outside the critical speeds {:.1}–{:.1} mph over the swept range",
            mph(*low_mps),
            mph(*high_mps)
        ),
        TuneOutcome::AnalysisFailed { value, status } => format!(
            "the critical-speed analysis failed at {value:.4e} ({})",
            stability_text(status)
        ),
    }
}

fn regions_markdown(r: &TradeoffReport) -> String {
    let m: &RegionMap = &r.regions;
    let n = m.x.values.len();
    let limit = m.criteria.work_limit_n;
    let mut md = format!("\n## Design regions in the shear/bending plane (seed figs 2.18, 4.1, 4.2)\n\nGeneric truck, soft primary suspension, interaxle k_s2 and k_b2 on a {n}×{n} logarithmic grid, AAR 1:20 wheels. Stable: critical speed ≥ 120 mph (or none found up to {} m/s). Curves well: work at the flanging wheel on the 10° curve ≤ {} (half the tuned conventional truck's). A design whose critical-speed analysis or steady solve failed is undetermined, not stable. The region boundaries in `design_regions.svg` are the zero contours of V_cr − 120 mph ({} segments) and of the work margin ({} segments), interpolated linearly in (ln kb, ln ks) between grid designs (marching squares), so they are resolved to about one grid step.\n\n| ks (MN/m) | kb (N·m/rad) | V_cr (m/s) | W 10° (N) | class |\n|---|---|---|---|---|\n",
        V_RANGE.1,
        limit.map(|l| format!("{l:.0} N")).unwrap_or_else(|| "— (no reference: the tuned conventional truck has no 10° equilibrium)".into()),
        RegionMap::segments(&m.stability_boundary),
        RegionMap::segments(&m.curving_boundary));
    // Rows in the order of the old study: k_s2 outer, k_b2 inner (x index fastest).
    for c in &m.cells {
        let (ks, kb) = c.shear_bending.unwrap_or((f64::NAN, f64::NAN));
        let _ = writeln!(
            md,
            "| {:.3} | {:.3e} | {} | {} | {} |",
            ks * 1e-6,
            kb,
            critical_cell(&c.stability),
            c.work_n
                .map(|w| format!("{w:.0}"))
                .unwrap_or_else(|| "no equilibrium".into()),
            c.class.label()
        );
    }
    let counts: Vec<String> = RegionClass::ALL
        .iter()
        .map(|&k| format!("{}: {}", k.label(), m.count(k)))
        .collect();
    let both = if m.count(RegionClass::StableAndCurvesWell) == 0 {
        " With these representative data no grid design meets both criteria."
    } else {
        ""
    };
    let _ = writeln!(md, "\nCounts — {}.{both} The seed's qualitative picture is a low-bending, high-shear region where both hold.", counts.join("; "));
    md
}

fn work_distribution(r: &TradeoffReport) -> String {
    let mut s = String::from("\n## Distribution of work over the contact patches, 10° curve (seed figs 4.15, 4.16)\n\n| design | wheel | total (N) | lead outer tread (N) | lead outer flange (N) | lead inner (N) | trail outer (N) | trail inner (N) |\n|---|---|---|---|---|---|---|---|\n");
    for t in &r.tuned {
        let Some(res) = t.curving.get(2).filter(|x| x.converged) else {
            continue;
        };
        let patch = |ws: usize, wheel: &str, patch: &str| -> f64 {
            res.wheelsets
                .get(ws)
                .map(|w| w.patch_work(wheel, patch))
                .unwrap_or(0.0)
        };
        let inner = |ws: usize| patch(ws, "right", "tread") + patch(ws, "right", "flange");
        let _ = writeln!(
            s,
            "| {} | {} | {:.0} | {:.0} | {:.0} | {:.0} | {:.0} | {:.0} |",
            t.family,
            t.wheel,
            res.total_work_n.unwrap_or(f64::NAN),
            patch(0, "left", "tread"),
            patch(0, "left", "flange"),
            inner(0),
            patch(1, "left", "tread") + patch(1, "left", "flange"),
            inner(1)
        );
    }
    s
}

fn front_rear(r: &TradeoffReport) -> String {
    let mut s = String::from("\n## Front and rear trucks of the full vehicle, 20° curve (seed table 4.5)\n\n| design | wheel | front: flanging work (N) | front: total work (N) | rear: flanging work (N) | rear: total work (N) | power (kW) |\n|---|---|---|---|---|---|---|\n");
    for f in &r.front_rear {
        match (f.truck(true), f.truck(false)) {
            (Some((ff, ft)), Some((rf, rt))) => {
                let _ = writeln!(
                    s,
                    "| {} | {} | {ff:.0} | {ft:.0} | {rf:.0} | {rt:.0} | {:.1} |",
                    f.family,
                    f.wheel,
                    f.result.power_w.unwrap_or(f64::NAN) * 1e-3
                );
            }
            _ => {
                let _ = writeln!(s, "| {} | {} | no equilibrium | | | | |", f.family, f.wheel);
            }
        }
    }
    s
}

/// The markdown summary.
pub fn summary(r: &TradeoffReport) -> Summary {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# railcurve: the curving/stability tradeoff (the seed's chapter 4)\n"
    );
    let _ = writeln!(s, "Linear critical speed on tangent track (contact linearised by its local gradients, range {}–{} m/s) and steady", V_RANGE.0, V_RANGE.1);
    let _ = writeln!(s, "curving work at the flanging wheel at balance speed with 6 in superelevation; transit decks (representative");
    let _ = writeln!(s, "values beyond what the seed states), representative profiles. Magnitudes are not the seed's; trends are compared.\n");
    let _ = writeln!(
        s,
        "## Designs tuned to a 120 mph ({:.1} m/s) critical speed (seed tables 4.1, 4.2)\n",
        TARGET_CRITICAL_SPEED
    );
    s.push_str(&tuned_table(r));
    if !r.untuned.is_empty() {
        let list: Vec<String> = r
            .untuned
            .iter()
            .map(|u| format!("{} ({}): {}", u.family, u.wheel, untuned_text(&u.outcome)))
            .collect();
        let _ = writeln!(s, "\nNot tuned to 120 mph: {}.", list.join("; "));
    }
    let _ = writeln!(s, "\n## Agreement with the seed's conclusions\n");
    let mut sum = Summary::new();
    sum.push_markdown(std::mem::take(&mut s))
        .push_findings(&r.findings);
    let notes: Vec<String> = r
        .trends
        .iter()
        .map(|t| {
            format!(
                "- {} ({}), raising {}: critical speed {:.1} → {:.1} m/s, 10° flanging work {:.0} → {:.0} N ({}).",
                t.family,
                t.wheel,
                t.key,
                t.first.0,
                t.last.0,
                t.first.1,
                t.last.1,
                if t.tradeoff {
                    "a tradeoff"
                } else {
                    "no tradeoff along this parameter"
                }
            )
        })
        .collect();
    let _ = writeln!(
        s,
        "\n## Observed along the sweeps (seed figs 4.3–4.10)\n\n{}",
        notes.join("\n")
    );
    let _ = writeln!(s, "\nThe design-plane plots place the swept and tuned designs in the shear/bending plane; the region boundaries (the seed's figs 2.18, 4.1, 4.2) are drawn in `design_regions.svg` from a grid of generic-truck designs (below).");
    s.push_str(&regions_markdown(r));
    s.push_str(&work_distribution(r));
    s.push_str(&front_rear(r));
    sum.push_markdown(s);
    sum
}

/// Write the study's report into `out`. Returns the index.
pub fn write(out: &Path, r: &TradeoffReport) -> Result<PathBuf, ReportError> {
    let mut dir = ReportDir::create(out)?;
    let mut csv = Csv::new(&[
        "design",
        "wheel",
        "parameter",
        "value_si",
        "critical_speed_mps",
        "stability",
        "work_2.5deg_n",
        "work_5deg_n",
        "work_10deg_n",
        "work_20deg_n",
    ]);
    for sw in &r.sweeps {
        for p in &sw.points {
            let mut row = vec![
                sw.family.clone(),
                sw.wheel.to_string(),
                sw.key.clone(),
                num(p.value),
                opt(p.stability.critical_speed_mps),
                stability_text(&p.stability.status),
            ];
            row.extend(p.work.iter().map(|w| opt(*w)));
            csv.push(row);
        }
        // Figs 4.3–4.10: work at the flanging wheel against critical speed, one series per curve.
        let plot = Plot {
            title: format!(
                "{} ({}): curving/stability tradeoff, varying {}",
                sw.family, sw.wheel, sw.key
            ),
            x_label: "critical speed (mph)".into(),
            y_label: "work at the flanging wheel (N)".into(),
            log_x: false,
            log_y: false,
            series: tradeoff_series(&sw.points, &CURVES_DEG),
        };
        dir.figure(
            &format!("tradeoff_{}_{}.svg", sw.family.replace(' ', "_"), sw.wheel),
            &plot,
            format!("Work at the flanging wheel against critical speed for the {} truck with {} wheels, {} varied: seed figs 4.3–4.10.", sw.family, sw.wheel, sw.key),
        )?;
    }
    dir.csv("tradeoff.csv", &csv)?;
    // Figs 4.11–4.14: tuned designs against curvature.
    for w in WHEELS {
        type M = fn(&SteadyResult) -> Option<f64>;
        let metrics: [(&str, &str, M); 2] = [
            ("work", "work at the flanging wheel (N)", |r| {
                r.flanging_wheel_work_n
            }),
            ("force", "leading outer wheel lateral force (kN)", |r| {
                r.lead().map(|x| x.outer_wheel_lateral_n * 1e-3)
            }),
        ];
        for (key, ylab, f) in metrics {
            let series: Vec<Series> = r
                .tuned
                .iter()
                .filter(|t| t.wheel == w)
                .map(|t| Series {
                    label: t.family.clone(),
                    points: CURVES_DEG
                        .iter()
                        .zip(&t.curving)
                        .map(|(c, x)| (*c, f(x).filter(|_| x.converged).unwrap_or(f64::NAN)))
                        .collect(),
                })
                .collect();
            let plot = Plot {
                title: format!("Designs tuned to 120 mph ({w}): {ylab}"),
                x_label: "curvature (deg)".into(),
                y_label: ylab.into(),
                log_x: false,
                log_y: false,
                series,
            };
            dir.figure(&format!("tuned_{key}_{w}.svg"), &plot, format!("{ylab} against curvature of the designs tuned to a 120 mph critical speed, {w} wheels: seed figs 4.11–4.14."))?;
        }
    }
    // The sweeps' and the tuned designs in the shear/bending plane.
    for w in WHEELS {
        let sb = |p: Option<(f64, f64)>| p.map_or((f64::NAN, f64::NAN), |(ks, kb)| (kb, ks * 1e-6));
        let mut series: Vec<Series> = r
            .sweeps
            .iter()
            .filter(|s| s.wheel == w)
            .map(|s| Series {
                label: s.family.clone(),
                points: s.points.iter().map(|p| sb(p.shear_bending)).collect(),
            })
            .collect();
        series.push(Series {
            label: "tuned to 120 mph".into(),
            points: r
                .tuned
                .iter()
                .filter(|t| t.wheel == w)
                .map(|t| sb(t.shear_bending))
                .collect(),
        });
        let plot = Plot {
            title: format!("Designs in the truck shear/bending stiffness plane ({w})"),
            x_label: "bending stiffness kb (N·m/rad)".into(),
            y_label: "shear stiffness ks (MN/m)".into(),
            log_x: true,
            log_y: false,
            series,
        };
        dir.figure(&format!("design_plane_{w}.svg"), &plot, format!("The swept and the tuned designs in the truck shear/bending stiffness plane, {w} wheels: seed figs 2.18, 4.1, 4.2 (the region boundaries are in design_regions.svg)."))?;
    }
    dir.figure(
        "design_regions.svg",
        &regions_plot(&r.regions, "Design regions in the truck shear/bending plane (generic truck, AAR 1:20)"),
        "Design regions in the truck shear/bending stiffness plane: stability (120 mph) and curving (flanging-wheel work) criteria on a grid of generic-truck designs, with the boundaries interpolated between grid designs: seed figs 2.18, 4.1, 4.2.",
    )?;
    dir.csv("design_regions.csv", &regions_table(&r.regions))?;
    dir.summary(summary(r))?;
    dir.index("railcurve: the curving/stability tradeoff (the seed's chapter 4)", "Critical speed on tangent track against steady curving work; designs tuned to 120 mph. SI inside; speeds in the plots in mph as in the seed; work in N (J/m).")
}
