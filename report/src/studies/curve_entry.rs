//! The curve-entry study's report (the seed's chapter 5): `entries.csv` (dynamic against steady
//! peaks, the seed's tables 5.5–5.6), `spirals.csv` and the peak force against spiral length
//! (fig 5.8), `tangent.csv` and the leading wheelset's lateral displacement on tangent track
//! (fig 5.1), the flanging-wheel force and work of the three vehicles against distance, one
//! folder per entry with its full history (figs 5.2–5.16), `summary.md` and `index.html`.

use crate::csv::opt;
use crate::{num, Csv, Plot, ReportDir, ReportError, Series, Summary};
use railcurve::studies::curve_entry::{CurveEntryReport, EntryRow, CURVE_M, PERTURBATION_M};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The columns of `entries.csv` and `spirals.csv`.
pub const ENTRY_HEADER: [&str; 16] = [
    "vehicle",
    "wheel",
    "curve_deg",
    "speed_fps",
    "spiral_ft",
    "status",
    "peak_lead_outer_force_n",
    "steady_lead_outer_force_n",
    "force_overshoot",
    "peak_flanging_work_n",
    "steady_flanging_work_n",
    "work_overshoot",
    "peak_l_over_v",
    "flange_onset_track_m",
    "final_state_matches_steady",
    "real_time_factor",
];

fn entry_table(rows: &[EntryRow]) -> Csv {
    let mut csv = Csv::new(&ENTRY_HEADER);
    for e in rows {
        let s = e.run.summary();
        csv.push(vec![
            e.vehicle.clone(),
            e.wheel.clone(),
            num(e.curve_deg),
            num(e.speed_fps),
            num(e.spiral_ft),
            s.status.clone(),
            opt(s.peak_lead_outer_force_n),
            opt(s.steady_lead_outer_force_n),
            opt(e.force_overshoot().filter(|_| s.completed)),
            opt(s.max_flanging_work_n),
            opt(s.steady_flanging_work_n),
            opt(e.work_overshoot().filter(|_| s.completed)),
            opt(s.peak_l_over_v),
            opt(e.flange_onset_m()),
            s.final_state_matches_steady
                .map(|c| c.matches.to_string())
                .unwrap_or_default(),
            num(s.stats.real_time_factor),
        ]);
    }
    csv
}

fn slug(e: &EntryRow) -> String {
    format!(
        "{}-{}-{}deg-{}fps-{}ft",
        e.vehicle, e.wheel, e.curve_deg, e.speed_fps, e.spiral_ft
    )
    .replace('.', "_")
}

/// Write the report into `out`; returns `summary.md`'s path.
pub fn write(out: &Path, r: &CurveEntryReport) -> Result<PathBuf, ReportError> {
    let mut dir = ReportDir::create(out)?;
    dir.csv("entries.csv", &entry_table(&r.entries))?;
    dir.csv("spirals.csv", &entry_table(&r.spirals))?;
    let mut t = Csv::new(&[
        "vehicle",
        "wheel",
        "speed_fps",
        "critical_speed_mps",
        "status",
        "final_amplitude_m",
        "hunts",
        "peak_flange_force_n",
    ]);
    for row in &r.tangent {
        t.push(vec![
            row.vehicle.clone(),
            row.wheel.clone(),
            num(row.speed_fps),
            opt(row.critical_speed_mps),
            row.run.status.to_string(),
            opt(row.final_amplitude_m),
            row.hunts().map(|h| h.to_string()).unwrap_or_default(),
            opt(row.run.summary().peak_flange_force_n),
        ]);
    }
    dir.csv("tangent.csv", &t)?;

    // Each entry's history in its own folder (figs 5.2–5.16).
    for e in r.entries.iter().chain(&r.spirals) {
        let what = format!(
            "{} vehicle, {} wheels, {} ft spiral into a {}° curve at {} ft/s",
            e.vehicle, e.wheel, e.spiral_ft, e.curve_deg, e.speed_fps
        );
        let run_dir = out.join("runs").join(slug(e));
        crate::simulate::write(&run_dir, &e.run, &what)?;
        dir.link(&run_dir.join("index.html"), format!("run report: {what}"));
    }
    // The three vehicles' flanging-wheel force and work per wheel and curve (tables 5.5–5.6 as
    // histories).
    let mut keys: Vec<(String, f64, f64)> = Vec::new();
    for e in &r.entries {
        let k = (e.wheel.clone(), e.curve_deg, e.speed_fps);
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    for (wheel, deg, fps) in &keys {
        let rows: Vec<&EntryRow> = r
            .entries
            .iter()
            .filter(|e| &e.wheel == wheel && e.curve_deg == *deg && e.speed_fps == *fps)
            .collect();
        for (key, ylab, f) in [
            (
                "force",
                "leading outer wheel lateral force (kN)",
                (|s: &railcurve::simulate::Sample| s.lead_outer_force_n.map(|f| f * 1e-3))
                    as fn(&railcurve::simulate::Sample) -> Option<f64>,
            ),
            ("work", "work at the flanging wheel (N)", |s| {
                s.flanging_work_n
            }),
        ] {
            let series = rows
                .iter()
                .map(|e| Series {
                    label: e.vehicle.clone(),
                    points: e
                        .run
                        .samples
                        .iter()
                        .map(|s| (s.s, f(s).unwrap_or(f64::NAN)))
                        .collect(),
                })
                .collect();
            let name = format!("compare-{key}-{wheel}-{deg}deg").replace('.', "_");
            dir.figure(
                &format!("{name}.svg"),
                &Plot {
                    title: format!("{ylab}: three vehicles, {wheel} wheels, 150 ft spiral into {deg}° at {fps} ft/s"),
                    x_label: "distance travelled (m)".into(),
                    y_label: ylab.into(),
                    log_x: false,
                    log_y: false,
                    series,
                },
                format!("{ylab} of the conventional, self-steered and forced-steered vehicles with {wheel} wheels entering a {deg}° curve at {fps} ft/s (seed tables 5.5–5.6, figs 5.3, 5.10, 5.14)."),
            )?;
        }
    }
    // Fig 5.8: peak force against spiral length.
    if !r.spirals.is_empty() {
        let pts = |f: &dyn Fn(&EntryRow) -> Option<f64>| -> Vec<(f64, f64)> {
            r.spirals
                .iter()
                .filter(|e| e.run.completed())
                .filter_map(|e| f(e).map(|v| (e.spiral_ft, v * 1e-3)))
                .collect()
        };
        dir.figure(
            "spiral_length.svg",
            &Plot {
                title: "peak leading outer wheel lateral force against spiral length".into(),
                x_label: "entry spiral length (ft)".into(),
                y_label: "lateral force (kN)".into(),
                log_x: false,
                log_y: false,
                series: vec![
                    Series {
                        label: "dynamic peak".into(),
                        points: pts(&|e| e.run.peak_lead_outer_force_n()),
                    },
                    Series {
                        label: "steady state on the curve".into(),
                        points: pts(&|e| e.run.summary().steady_lead_outer_force_n),
                    },
                ],
            },
            format!(
                "Effect of the entry spiral length on the peak lateral force of the flanging wheel, {} vehicle with {} wheels (seed fig 5.8).",
                r.spirals[0].vehicle, r.spirals[0].wheel
            ),
        )?;
    }
    // Fig 5.1: tangent runs.
    let mut vehicles: Vec<&str> = Vec::new();
    for t in &r.tangent {
        if !vehicles.contains(&t.vehicle.as_str()) {
            vehicles.push(&t.vehicle);
        }
    }
    for v in vehicles {
        let series = r
            .tangent
            .iter()
            .filter(|t| t.vehicle == v)
            .map(|t| Series {
                label: format!("{} ft/s", t.speed_fps),
                points: t
                    .run
                    .samples
                    .iter()
                    .map(|s| (s.s, s.wheelsets[0].0 * 1e3))
                    .collect(),
            })
            .collect();
        let vcr = r
            .tangent
            .iter()
            .find(|t| t.vehicle == v)
            .and_then(|t| t.critical_speed_mps);
        dir.figure(
            &format!("tangent-{v}.svg"),
            &Plot {
                title: format!("{v} vehicle on tangent track from a {} mm perturbation", PERTURBATION_M * 1e3),
                x_label: "distance travelled (m)".into(),
                y_label: "leading wheelset lateral displacement (mm)".into(),
                log_x: false,
                log_y: false,
                series,
            },
            format!(
                "Leading wheelset lateral displacement of the {v} vehicle on tangent track at three speeds (linear critical speed {}; seed fig 5.1).",
                vcr.map_or_else(|| "not found".into(), |v| format!("{:.0} ft/s", v / 0.3048))
            ),
        )?;
    }
    dir.summary(summary(r))?;
    dir.index(
        "railcurve: curve-entry study (seed chapter 5)",
        &format!(
            "{} curve entries, {} spiral lengths, {} tangent runs; {} did not complete. SI units; per-run histories under runs/.",
            r.entries.len(),
            r.spirals.len(),
            r.tangent.len(),
            r.failures()
        ),
    )?;
    Ok(out.join("summary.md"))
}

/// `summary.md`: the findings against the seed, then the tables.
pub fn summary(r: &CurveEntryReport) -> Summary {
    let mut s = String::from("# Curve entry (the seed's chapter 5)\n\n");
    let _ = writeln!(
        s,
        "Full vehicles (carbody, bolsters, truck frames, four wheelsets) on railcurve's representative decks, worn AAR rail, 6 in superelevation, {} m of tangent before and {CURVE_M} m of curve after the spiral; Rodas3 on the exact Jacobians. Rigid rails: force peaks are upper bounds. Magnitudes are not the seed's (its parameters are not public); the trends are compared.\n",
        railcurve::studies::curve_entry::TANGENT_M
    );
    s.push_str("## Findings\n\n");
    let mut sum = Summary::new();
    sum.push_markdown(std::mem::take(&mut s))
        .push_findings(&r.findings);
    s.push_str("\n## Dynamic against steady (150 ft spiral)\n\n| vehicle | wheel | curve (deg) | speed (ft/s) | peak force (kN) | steady (kN) | overshoot (%) | peak work (N) | steady (N) | flange onset, leading axle at (m) | status |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
    let kn = |v: Option<f64>| v.map_or_else(|| "—".into(), |v| format!("{:.2}", v * 1e-3));
    let n1 = |v: Option<f64>| v.map_or_else(|| "—".into(), |v| format!("{v:.1}"));
    let pc = |v: Option<f64>| v.map_or_else(|| "—".into(), |v| format!("{:+.1}", v * 100.0));
    for e in &r.entries {
        let m = e.run.summary();
        let done = m.completed;
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            e.vehicle,
            e.wheel,
            e.curve_deg,
            e.speed_fps,
            kn(m.peak_lead_outer_force_n),
            kn(m.steady_lead_outer_force_n),
            pc(e.force_overshoot().filter(|_| done)),
            n1(m.max_flanging_work_n),
            n1(m.steady_flanging_work_n),
            n1(e.flange_onset_m()),
            m.status
        );
    }
    if !r.spirals.is_empty() {
        s.push_str("\n## Spiral length (seed fig 5.8)\n\n| spiral (ft) | peak force (kN) | steady (kN) |\n|---|---|---|\n");
        for e in &r.spirals {
            let m = e.run.summary();
            let _ = writeln!(
                s,
                "| {} | {} | {} |",
                e.spiral_ft,
                kn(m.peak_lead_outer_force_n),
                kn(m.steady_lead_outer_force_n)
            );
        }
    }
    if !r.tangent.is_empty() {
        s.push_str("\n## Tangent track (seed fig 5.1)\n\n| vehicle | speed (ft/s) | linear critical speed (ft/s) | final amplitude (mm) | outcome |\n|---|---|---|---|---|\n");
        for t in &r.tangent {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} |",
                t.vehicle,
                t.speed_fps,
                t.critical_speed_mps
                    .map_or_else(|| "not found".into(), |v| format!("{:.0}", v / 0.3048)),
                t.final_amplitude_m
                    .map_or_else(|| "—".into(), |a| format!("{:.3}", a * 1e3)),
                match t.hunts() {
                    Some(true) => "hunts".to_string(),
                    Some(false) => "decays".into(),
                    None => format!("undecided ({})", t.run.status),
                }
            );
        }
    }
    sum.push_markdown(s);
    sum
}
