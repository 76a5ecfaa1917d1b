//! The parametric study's report: one CSV and three plots per family, the single-wheelset maps,
//! the maximum-L/V curve, `misalignment.csv`, `summary.md` and `index.html`. Each caption names
//! the seed figure it corresponds to.

use crate::csv::opt;
use crate::{num, Csv, Plot, ReportDir, ReportError, Series, Summary};
use railcurve::steady::{SteadyResult, WheelsetResult};
use railcurve::studies::parametric::{Direction, ParametricReport, MAP_AXLE_LOAD_N};
use railcurve::units::N_PER_LBF;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn series_label(curve: Option<f64>, wheel: &str) -> String {
    match curve {
        None => wheel.to_string(),
        Some(c) => format!("{c}° {wheel}"),
    }
}

/// The markdown summary.
pub fn summary(r: &ParametricReport) -> Summary {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# railcurve: steady-curving parameter studies (the seed's chapter 3)\n"
    );
    let _ = writeln!(s, "{} steady solves, {} without equilibrium (reported as gaps, never as numbers). Transit decks (axle load", r.solves(), r.not_converged());
    let _ = writeln!(s, "and kpx from the seed, the rest representative), representative profiles, 6 in superelevation at balance speed unless");
    let _ = writeln!(
        s,
        "varied. Magnitudes are therefore not the seed's; the trends are compared.\n"
    );
    let _ = writeln!(
        s,
        "## Agreement with the seed's conclusions, trend by trend\n"
    );
    let mut sum = Summary::new();
    sum.push_markdown(std::mem::take(&mut s))
        .push_findings(&r.findings);
    let _ = writeln!(
        s,
        "\n## Other trends (the seed's figures exist but its text on them is not public)\n"
    );
    for t in &r.trends {
        let ser = &r.series[t.series];
        let f = &r.families[ser.family];
        let curve = ser.curve_deg.map(|c| format!(" {c}°")).unwrap_or_default();
        let dir = match t.direction {
            Direction::Rises => "rises",
            Direction::Falls => "falls",
            Direction::NearlyFlat => "is nearly flat",
        };
        let _ = writeln!(s, "- {} ({}{curve}, {}): the flanging-wheel work {dir} from {:.0} N at {} = {:.3} to {:.0} N at {:.3}.", f.title, f.seed, ser.wheel, t.first.1, f.x_label, t.first.0, t.last.1, t.last.0);
    }
    for &k in &r.too_few {
        let f = &r.families[r.series[k].family];
        let _ = writeln!(s, "- {} ({}): too few converged points.", f.title, f.seed);
    }
    let _ = writeln!(s, "\nNot covered: the seed's {}.", r.not_covered.join("; "));
    s.push_str(&misalignment_markdown(r));
    sum.push_markdown(s);
    sum
}

fn misalignment_markdown(r: &ParametricReport) -> String {
    let mut md = String::from("\n## Wheelset misalignments (seed tables 3.7, 3.8)\n\nAAR 1:20 wheel on worn rail; yaw misalignments in the sense of the wheelset's yaw (nose toward +y), lateral offsets toward +y. Work in N, forces in kN, excursions in mm.\n\n| design | misalignment | 5° curve: work (N) | 5° curve: lead outer L (kN) | tangent: lead y (mm) | tangent: trail y (mm) | tangent: lead L (kN) |\n|---|---|---|---|---|---|---|\n");
    let fmt = |x: Option<f64>, k: f64, d: usize| {
        x.map(|x| format!("{:.*}", d, x * k))
            .unwrap_or_else(|| "no equilibrium".into())
    };
    let ws = |res: &SteadyResult, i: usize, f: fn(&WheelsetResult) -> f64| {
        res.wheelsets.get(i).filter(|_| res.converged).map(f)
    };
    for pair in r.misalignments.chunks(2) {
        let [curve, tangent] = pair else { continue };
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} |",
            curve.design,
            curve.case,
            fmt(curve.result.flanging_wheel_work_n, 1.0, 0),
            fmt(ws(&curve.result, 0, |w| w.outer_wheel_lateral_n), 1e-3, 2),
            fmt(ws(&tangent.result, 0, |w| w.lateral_m), 1e3, 2),
            fmt(ws(&tangent.result, 1, |w| w.lateral_m), 1e3, 2),
            fmt(ws(&tangent.result, 0, |w| w.outer_wheel_lateral_n), 1e-3, 2)
        );
    }
    md
}

/// Write the study's report into `out`. Returns the index.
pub fn write(out: &Path, r: &ParametricReport) -> Result<PathBuf, ReportError> {
    let mut dir = ReportDir::create(out)?;
    for (i, f) in r.families.iter().enumerate() {
        let mine: Vec<_> = r.series.iter().filter(|s| s.family == i).collect();
        let mut csv = Csv::new(&[
            "curve_deg",
            "wheel",
            "x",
            "converged",
            "flanging_wheel_work_n",
            "total_work_n",
            "lead_angle_of_attack_rad",
            "lead_outer_wheel_lateral_force_n",
            "lead_l_over_v",
        ]);
        for s in &mine {
            for p in &s.points {
                let lead = p.result.lead().filter(|_| p.result.converged);
                csv.push(vec![
                    s.curve_deg.map(|c| c.to_string()).unwrap_or_default(),
                    s.wheel.to_string(),
                    num(p.x),
                    p.result.converged.to_string(),
                    opt(p.result.flanging_wheel_work_n),
                    opt(p.result.total_work_n),
                    opt(lead.map(|w| w.angle_of_attack_rad)),
                    opt(lead.map(|w| w.outer_wheel_lateral_n)),
                    opt(lead.map(|w| w.l_over_v_max)),
                ]);
            }
        }
        dir.csv(&format!("{}.csv", f.id), &csv)?;
        type M = fn(&SteadyResult) -> Option<f64>;
        let metrics: [(&str, &str, M); 3] = [
            ("work", "work at the flanging wheel (N)", |r| {
                r.flanging_wheel_work_n
            }),
            ("aoa", "leading wheelset angle of attack (mrad)", |r| {
                r.lead().map(|w| w.angle_of_attack_rad * 1e3)
            }),
            ("force", "leading outer wheel lateral force (kN)", |r| {
                r.lead().map(|w| w.outer_wheel_lateral_n * 1e-3)
            }),
        ];
        for (key, ylab, m) in metrics {
            let series = mine
                .iter()
                .map(|s| Series {
                    label: series_label(s.curve_deg, s.wheel),
                    points: s
                        .points
                        .iter()
                        .map(|p| {
                            (
                                p.x,
                                m(&p.result)
                                    .filter(|_| p.result.converged)
                                    .unwrap_or(f64::NAN),
                            )
                        })
                        .collect(),
                })
                .collect();
            let plot = Plot {
                title: f.title.to_string(),
                x_label: f.x_label.to_string(),
                y_label: ylab.to_string(),
                log_x: f.log,
                log_y: false,
                series,
            };
            dir.figure(&format!("{}_{key}.svg", f.id), &plot, format!("{} — {ylab}. Corresponds to the seed's {}. Transit decks, 6 in superelevation, balance speed unless varied.", f.title, f.seed))?;
        }
    }
    // Single-wheelset maps (seed figs 3.3–3.6): the contact block on its own.
    let load_lbf = MAP_AXLE_LOAD_N / N_PER_LBF;
    for m in &r.maps {
        for (what, values, ylab, scale) in [
            (
                "force",
                &m.force_n,
                "wheelset lateral force from the rails (kN)",
                1e-3,
            ),
            (
                "moment",
                &m.moment_nm,
                "wheelset yaw moment from the rails (kN·m)",
                1e-3,
            ),
        ] {
            let series = m
                .yaw_mrad
                .iter()
                .zip(values)
                .map(|(psi, row)| Series {
                    label: format!("ψ = {psi} mrad"),
                    points: m
                        .y_m
                        .iter()
                        .zip(row)
                        .map(|(y, v)| (y * 1e3, v.map_or(f64::NAN, |v| v * scale)))
                        .collect(),
                })
                .collect();
            let plot = Plot {
                title: format!("Single wheelset, {}: {what} map, {}", m.wheel, m.track),
                x_label: "lateral excursion (mm)".into(),
                y_label: ylab.into(),
                log_x: false,
                log_y: false,
                series,
            };
            dir.figure(
                &format!("fig3_03_wheelset_{what}_{}_{}.svg", m.track, m.wheel),
                &plot,
                format!("Single wheelset {what} against lateral excursion for five angles of attack, {} wheel on worn rail, axle load {load_lbf:.0} lbf, rigid rails: seed {}.", m.wheel, m.seed),
            )?;
        }
    }
    let plot = Plot {
        title: "Maximum L/V at the flanging wheel vs angle of attack".into(),
        x_label: "angle of attack (mrad)".into(),
        y_label: "max L/V over the excursion range (-)".into(),
        log_x: false,
        log_y: false,
        series: r
            .lv
            .iter()
            .map(|c| Series {
                label: c.wheel.into(),
                points: c
                    .points
                    .iter()
                    .map(|(p, v)| (*p, v.unwrap_or(f64::NAN)))
                    .collect(),
            })
            .collect(),
    };
    dir.figure("fig3_06_max_l_over_v.svg", &plot, format!("Maximum L/V of the flanging wheel over the lateral excursion range against angle of attack, 10° curve, axle load {load_lbf:.0} lbf, rigid rails: seed fig 3.6."))?;
    let mut csv = Csv::new(&[
        "design",
        "case",
        "track",
        "converged",
        "flanging_wheel_work_n",
        "lead_outer_wheel_lateral_force_n",
        "lead_lateral_m",
        "trail_lateral_m",
    ]);
    for m in &r.misalignments {
        let res = &m.result;
        let ws = |i: usize| res.wheelsets.get(i).filter(|_| res.converged);
        csv.push(vec![
            m.design.into(),
            m.case.into(),
            m.track.into(),
            res.converged.to_string(),
            opt(res.flanging_wheel_work_n),
            opt(ws(0).map(|w| w.outer_wheel_lateral_n)),
            opt(ws(0).map(|w| w.lateral_m)),
            opt(ws(1).map(|w| w.lateral_m)),
        ]);
    }
    dir.csv("misalignment.csv", &csv)?;
    dir.summary(summary(r))?;
    dir.index("railcurve: steady-curving parameter studies (the seed's chapter 3)", "Each caption names the seed figure it corresponds to. SI units; work in N (J/m). The agreement with the seed's conclusions, trend by trend, is tabulated below (and in summary.md).")
}
