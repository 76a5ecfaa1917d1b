//! The baseline comparative study's report: `baseline.csv`, plots of four performance indices
//! against curvature for each profile family, `summary.md` and `index.html`.

use crate::csv::opt;
use crate::{num, Csv, Plot, ReportDir, ReportError, Series, Summary};
use railcurve::runtime::track::geometry::STANDARD_RAIL_SPACING;
use railcurve::steady::SteadyResult;
use railcurve::studies::baseline::{BaselineReport, Row};
use railcurve::studies::{CURVES_DEG, PROFILES};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The columns of `baseline.csv`.
pub const HEADER: [&str; 15] = [
    "design",
    "profile",
    "curve_deg",
    "radius_m",
    "speed_mps",
    "converged",
    "status",
    "flanging_wheel_work_n",
    "total_work_n",
    "power_w",
    "lead_angle_of_attack_rad",
    "lead_lateral_m",
    "lead_outer_wheel_lateral_force_n",
    "lead_l_over_v",
    "lead_two_point",
];

/// `baseline.csv`: every case (the soft-primary cases last).
pub fn table(r: &BaselineReport) -> Csv {
    let mut csv = Csv::new(&HEADER);
    for row in r.rows.iter().chain(&r.soft_rows) {
        let s = &row.result;
        let lead = s.lead().filter(|_| s.converged);
        let f = |g: &dyn Fn(&railcurve::steady::WheelsetResult) -> f64| opt(lead.map(g));
        csv.push(vec![
            row.design.clone(),
            row.wheel.clone(),
            format!("{}", row.curve_deg),
            num(s.radius_m.unwrap_or(f64::INFINITY)),
            num(s.speed_mps),
            s.converged.to_string(),
            s.status.to_string(),
            opt(s.flanging_wheel_work_n),
            opt(s.total_work_n),
            opt(s.power_w),
            f(&|w| w.angle_of_attack_rad),
            f(&|w| w.lateral_m),
            f(&|w| w.outer_wheel_lateral_n),
            f(&|w| w.l_over_v_max),
            lead.map(|w| w.two_point.to_string()).unwrap_or_default(),
        ]);
    }
    csv
}

/// One figure of a case for the summary's tables: `None` (shown as "not converged" with the
/// solver's status) unless the case converged and the value is finite.
type Figure = fn(&SteadyResult) -> Option<f64>;

/// The per-curve quantities of the summary: heading, unit (for the column headers), decimals and
/// the figure of a case.
const QUANTITIES: [(&str, &str, usize, Figure); 4] = [
    ("Work at the flanging wheel", "N", 0, |s| {
        s.flanging_wheel_work_n
    }),
    ("Leading wheelset angle of attack", "mrad", 2, |s| {
        s.lead().map(|w| w.angle_of_attack_rad * 1e3)
    }),
    (
        "Lateral force of the leading outer (flanging) wheel on the rail",
        "kN",
        2,
        |s| s.lead().map(|w| w.outer_wheel_lateral_n * 1e-3),
    ),
    ("Leading wheelset maximum L/V", "–", 3, |s| {
        s.lead().map(|w| w.l_over_v_max)
    }),
];

/// A case's cell: the figure, "(2-pt)" for two-point contact of the leading outer wheel, or
/// "not converged" (the statuses are listed under the tables). Never a non-finite number.
fn cell(res: &SteadyResult, f: Figure, decimals: usize) -> String {
    match f(res).filter(|v| res.converged && v.is_finite()) {
        Some(v) => format!(
            "{v:.decimals$}{}",
            if res.lead().is_some_and(|w| w.two_point) {
                " (2-pt)"
            } else {
                ""
            }
        ),
        None if !res.converged => "not converged".into(),
        None => "no value".into(),
    }
}

/// The markdown table of one quantity: design × profile rows, one column per curve, the unit
/// in every header.
fn quantity_table(r: &BaselineReport, unit: &str, decimals: usize, f: Figure) -> String {
    let mut s = String::from("| design | profile |");
    for c in CURVES_DEG {
        let _ = write!(s, " {c}° curve ({unit}) |");
    }
    let _ = writeln!(s, "\n|---|---|{}", "---|".repeat(CURVES_DEG.len()));
    for d in &r.designs {
        for p in PROFILES {
            let _ = write!(s, "| {} | {} |", d.name, p.label);
            for c in CURVES_DEG {
                match r
                    .rows
                    .iter()
                    .find(|x| x.design == d.name && x.wheel == p.wheel && x.curve_deg == c)
                {
                    Some(x) => {
                        let _ = write!(s, " {} |", cell(&x.result, f, decimals));
                    }
                    None => {
                        let _ = write!(s, " not run |");
                    }
                }
            }
            let _ = writeln!(s);
        }
    }
    s
}

/// The soft-primary cases (the seed's first conclusion) beside the baseline conventional truck
/// on the same curve, every quantity a column.
fn soft_table(r: &BaselineReport) -> String {
    let mut s = String::from("| design | profile | curve (deg) |");
    for (name, unit, _, _) in QUANTITIES {
        let _ = write!(s, " {name} ({unit}) |");
    }
    let _ = writeln!(s, "\n|---|---|---|{}", "---|".repeat(QUANTITIES.len()));
    for soft in &r.soft_rows {
        let base = r.rows.iter().find(|x| {
            x.design == "conventional" && x.wheel == soft.wheel && x.curve_deg == soft.curve_deg
        });
        for x in base.into_iter().chain([soft]) {
            let _ = write!(s, "| {} | {} | {} |", x.design, x.profile, x.curve_deg);
            for (_, _, d, f) in QUANTITIES {
                let _ = write!(s, " {} |", cell(&x.result, f, d));
            }
            let _ = writeln!(s);
        }
    }
    s
}

/// The summary: the designs, one table per quantity (flanging-wheel work, angle of attack,
/// flanging-wheel lateral force, L/V), the soft-primary cases, the findings and the caveats.
pub fn summary(r: &BaselineReport) -> Summary {
    let mut s = String::new();
    let _ = writeln!(s, "# railcurve baseline comparative study\n");
    let _ = writeln!(s, "Steady-state curving (Nagurka 1983 §2.7.2) of three truck designs with half carbody on their decks");
    let _ = writeln!(s, "(`transit-baseline`: axle load 25,000 lbf and kpx = 5e5 lbf/ft from the seed, every other value representative, see");
    let _ = writeln!(s, "`railcurve params conventional`; the radial designs refine it), two representative profile families, four curves");
    let _ = writeln!(s, "with {} in superelevation (rail-centre spacing {} m) at balance speed. Work in N (J/m), forces in N.\n", r.superelevation_in, STANDARD_RAIL_SPACING);
    let _ = writeln!(s, "Designs:\n");
    for d in &r.designs {
        let _ = writeln!(s, "- **{}** (`{}`): {}", d.name, d.model, d.note);
    }
    let _ = writeln!(s, "\n(2-pt) marks cases whose leading outer wheel is in two-point (tread and flange) contact.");
    for (name, unit, decimals, f) in QUANTITIES {
        let _ = writeln!(s, "\n## {name} ({unit})\n");
        s.push_str(&quantity_table(r, unit, decimals, f));
    }
    let nc: Vec<&Row> = r
        .rows
        .iter()
        .chain(&r.soft_rows)
        .filter(|x| !x.result.converged)
        .collect();
    if !nc.is_empty() {
        let _ = writeln!(s, "\nNo equilibrium was found for {} case(s) (listed as not converged). On sharp curves with a stiff truck this", nc.len());
        let _ = writeln!(s, "is consistent with flange climbing (the required L/V exceeding what the flange angle supports), but railcurve does");
        let _ = writeln!(
            s,
            "not prove it: it reports the solver status and no numbers for those cases:\n"
        );
        for x in nc {
            let _ = writeln!(
                s,
                "- {}, {}, {}°: {}",
                x.design, x.profile, x.curve_deg, x.result.status
            );
        }
    }
    if !r.soft_rows.is_empty() {
        let _ = writeln!(
            s,
            "\n## The conventional truck with its primary longitudinal stiffness halved\n"
        );
        s.push_str(&soft_table(r));
    }
    let _ = writeln!(s, "\n## Agreement with the seed's conclusions\n");
    let mut sum = Summary::new();
    sum.push_markdown(s).push_findings(&r.findings);
    let mut s = String::new();
    let _ = writeln!(s, "\n## Caveats\n");
    let _ = writeln!(s, "- The seed's own parameter table (its Table 2.3) and profile coordinates are not public: the truck, carbody and profile data are representative, so magnitudes are not the seed's; trends are what is compared.");
    let _ = writeln!(s, "- The half-carbody model uses a quasi-static lateral load transfer and a memoryless breakaway law for the secondary yaw friction (exact for monotonic curve entry).");
    let _ = writeln!(s, "- Two-point contact uses an elastic (Hertzian) flange contact on rigid rails; the tread carries the rest of the wheel load.");
    sum.push_markdown(s);
    sum
}

/// Write the study's report into `out`. Returns the index.
pub fn write(out: &Path, r: &BaselineReport) -> Result<PathBuf, ReportError> {
    let mut dir = ReportDir::create(out)?;
    dir.csv("baseline.csv", &table(r))?;
    type Metric = fn(&SteadyResult) -> Option<f64>;
    let metrics: [(&str, &str, &str, Metric); 4] = [
        (
            "flanging_work",
            "work at the flanging wheel (N = J/m)",
            "Work at the flanging wheel vs curvature (seed figs 4.11, 4.13)",
            |s| s.flanging_wheel_work_n,
        ),
        (
            "lead_aoa",
            "leading wheelset angle of attack (mrad)",
            "Leading wheelset angle of attack vs curvature (seed figs 3.11, 3.30-3.31 family)",
            |s| s.lead().map(|w| w.angle_of_attack_rad * 1e3),
        ),
        (
            "lead_outer_force",
            "leading outer wheel lateral force (kN)",
            "Leading outer wheel lateral force vs curvature (seed figs 4.12, 4.14)",
            |s| s.lead().map(|w| w.outer_wheel_lateral_n * 1e-3),
        ),
        (
            "lead_l_over_v",
            "leading wheelset max L/V (-)",
            "Leading wheelset L/V vs curvature (seed fig 3.6 family)",
            |s| s.lead().map(|w| w.l_over_v_max),
        ),
    ];
    let designs = r
        .designs
        .iter()
        .map(|d| format!("{} ({})", d.name, d.note))
        .collect::<Vec<_>>()
        .join("; ");
    for (key, ylab, title, f) in metrics {
        for p in PROFILES {
            let series: Vec<Series> = r
                .designs
                .iter()
                .map(|d| Series {
                    label: d.name.clone(),
                    points: r
                        .rows
                        .iter()
                        .filter(|x| x.design == d.name && x.wheel == p.wheel)
                        .map(|x| {
                            (
                                x.curve_deg,
                                f(&x.result)
                                    .filter(|_| x.result.converged)
                                    .unwrap_or(f64::NAN),
                            )
                        })
                        .collect(),
                })
                .collect();
            let plot = Plot {
                title: format!("{title}: {}", p.label),
                x_label: "curvature (deg, chord definition)".into(),
                y_label: ylab.into(),
                log_x: false,
                log_y: false,
                series,
            };
            dir.figure(
                &format!("{key}_{}.svg", p.wheel),
                &plot,
                format!(
                    "{title} — {} wheel, {} in superelevation, balance speed; designs: {designs}.",
                    p.label, r.superelevation_in
                ),
            )?;
        }
    }
    dir.summary(summary(r))?;
    dir.index(
        "railcurve baseline comparative study",
        "Steady-state curving of conventional, self-steered and forced-steered trucks (with half carbody, on their transit decks) with the two profile families on 2.5°, 5°, 10° and 20° curves at balance speed with 6 in superelevation. All values SI; work in N (J per metre run).",
    )
}
