//! Dynamic-curving reports: `history.csv`, plots of the wheelsets' lateral displacement and
//! angle of attack, the leading outer wheel's lateral force and the flanging-wheel work against
//! distance (with the steady state of the curve), and `index.html`.

use crate::csv::opt;
use crate::{num, Csv, Plot, ReportDir, ReportError, Series};
use railcurve::simulate::Run;
use std::path::{Path, PathBuf};

/// `history.csv` of a run: time, distance, each wheelset's lateral displacement and angle of
/// attack (leading first), the leading outer wheel's lateral force, the flanging-wheel work and
/// the leading outer wheel's L/V (empty where the contact could not be evaluated). SI units.
pub fn table(run: &Run) -> Csv {
    let mut header: Vec<String> = vec!["t_s".into(), "s_m".into()];
    for n in &run.names {
        header.push(format!("{n}.y_m"));
        header.push(format!("{n}.angle_of_attack_rad"));
    }
    header.push("lead_outer_wheel_lateral_force_n".into());
    header.push("flanging_wheel_work_n".into());
    header.push("lead_outer_wheel_l_over_v".into());
    let mut csv = Csv::new(&header);
    for s in &run.samples {
        let mut row = vec![num(s.t), num(s.s)];
        for (y, a) in &s.wheelsets {
            row.push(num(*y));
            row.push(num(*a));
        }
        row.push(opt(s.lead_outer_force_n));
        row.push(opt(s.flanging_work_n));
        row.push(opt(s.lead_outer_l_over_v));
        csv.push(row);
    }
    csv
}

/// Write `history.csv`, the plots and `index.html` of a run into `out`; `what` describes the
/// run in titles. Returns the CSV's path.
pub fn write(out: &Path, run: &Run, what: &str) -> Result<PathBuf, ReportError> {
    let mut dir = ReportDir::create(out)?;
    let csv = dir.csv("history.csv", &table(run))?;
    let per_ws = |k: usize, scale: f64| -> Vec<Series> {
        run.names
            .iter()
            .enumerate()
            .map(|(i, n)| Series {
                label: n.clone(),
                points: run
                    .samples
                    .iter()
                    .map(|s| {
                        let (y, a) = s.wheelsets[i];
                        (s.s, if k == 0 { y } else { a } * scale)
                    })
                    .collect(),
            })
            .collect()
    };
    let dynamic = |f: &dyn Fn(&railcurve::simulate::Sample) -> Option<f64>| Series {
        label: "dynamic".into(),
        points: run
            .samples
            .iter()
            .map(|s| (s.s, f(s).unwrap_or(f64::NAN)))
            .collect(),
    };
    let steady = run.steady.converged.then_some(&run.steady);
    let plots = [
        (
            "lateral",
            "wheelset lateral displacement (mm)",
            per_ws(0, 1e3),
            None,
            "seed figs 5.2a, 5.4a, 5.6a, 5.9a",
        ),
        (
            "aoa",
            "wheelset angle of attack (mrad)",
            per_ws(1, 1e3),
            None,
            "seed figs 5.2b, 5.4b, 5.6b, 5.9b",
        ),
        (
            "force",
            "leading outer wheel lateral force (kN)",
            vec![dynamic(&|s| s.lead_outer_force_n.map(|f| f * 1e-3))],
            steady.and_then(|r| r.lead().map(|w| w.outer_wheel_lateral_n * 1e-3)),
            "seed figs 5.3a, 5.5a, 5.7a",
        ),
        (
            "work",
            "work at the flanging wheel (N)",
            vec![dynamic(&|s| s.flanging_work_n)],
            steady.and_then(|r| r.flanging_wheel_work_n),
            "seed figs 5.3b, 5.5b, 5.7b",
        ),
    ];
    let first = run.samples.first().map(|s| s.s).unwrap_or(0.0);
    let last = run.samples.last().map(|s| s.s).unwrap_or(0.0);
    for (key, ylab, mut series, steady_value, seed) in plots {
        if let Some(v) = steady_value {
            series.push(Series {
                label: "steady state on the curve".into(),
                points: vec![(first, v), (last, v)],
            });
        }
        let plot = Plot {
            title: format!("{what}: {ylab}"),
            x_label: "distance travelled (m)".into(),
            y_label: ylab.into(),
            log_x: false,
            log_y: false,
            series,
        };
        dir.figure(
            &format!("{key}.svg"),
            &plot,
            format!("{what}: {ylab} against distance ({seed})."),
        )?;
    }
    dir.index(
        &format!("railcurve simulation: {what}"),
        &format!("Rodas3 integration, status {}; SI units.", run.status),
    )?;
    Ok(csv)
}
