//! Root-locus reports: `locus.csv`, damping, frequency and root-locus plots, `index.html`.

use crate::{num, Csv, Plot, ReportDir, ReportError, Series};
use railcurve::locus::{LocusMode, RootLocus};
use railcurve::units::mph;
use std::path::{Path, PathBuf};

/// The columns of `locus.csv`: one row per mode and speed; a speed without modes (an
/// equilibrium or eigen failure) has one row with its status and empty values.
pub const HEADER: [&str; 9] = [
    "speed_mps",
    "speed_mph",
    "track",
    "re_per_s",
    "im_rad_per_s",
    "frequency_hz",
    "damping_ratio",
    "dominant_dof",
    "status",
];

/// `locus.csv` of a root locus.
pub fn table(locus: &RootLocus) -> Csv {
    let mut csv = Csv::new(&HEADER);
    for s in &locus.speeds {
        if !s.status.is_found() {
            let mut row = vec![num(s.speed_mps), num(mph(s.speed_mps))];
            row.extend(std::iter::repeat_n(String::new(), 6));
            row.push(format!("failed: {}", status_text(&s.status)));
            csv.push(row);
        }
        for m in &s.modes {
            csv.push(vec![
                num(s.speed_mps),
                num(mph(s.speed_mps)),
                m.track.to_string(),
                num(m.re),
                num(m.im),
                num(m.frequency_hz),
                num(m.damping_ratio),
                m.dominant_dof.clone(),
                "ok".into(),
            ]);
        }
    }
    csv
}

/// The status of one speed in words.
pub fn status_text(s: &railcurve::linear::EigenStatus) -> String {
    use railcurve::linear::EigenStatus;
    match s {
        EigenStatus::Found => "found".into(),
        EigenStatus::EquilibriumFailed { failure, .. } => format!("no equilibrium: {failure}"),
        EigenStatus::EigenFailed { error, .. } => format!("eigen analysis: {error}"),
    }
}

/// Write `locus.csv`, `damping.svg` (damping ratio against speed), `frequency.svg` (damped
/// frequency against speed), `locus.svg` (frequency against real part) and `index.html` to
/// `out`. Returns the index.
pub fn write(out: &Path, title: &str, locus: &RootLocus) -> Result<PathBuf, ReportError> {
    let mut dir = ReportDir::create(out)?;
    dir.csv("locus.csv", &table(locus))?;
    let label = |k: usize| {
        let pts = locus.track(k);
        match pts.last() {
            Some((_, m)) => format!("{} ({:.2} Hz)", m.dominant_dof, m.frequency_hz),
            None => format!("track {k}"),
        }
    };
    let series = |f: &dyn Fn(f64, &LocusMode) -> (f64, f64)| -> Vec<Series> {
        (0..locus.tracks)
            .map(|k| Series {
                label: label(k),
                points: locus.track(k).into_iter().map(|(v, m)| f(v, m)).collect(),
            })
            .collect()
    };
    let plot = |title: String, x: &str, y: &str, s| Plot {
        title,
        x_label: x.into(),
        y_label: y.into(),
        log_x: false,
        log_y: false,
        series: s,
    };
    dir.figure(
        "damping.svg",
        &plot(
            format!("{title}: damping ratio of the oscillatory modes"),
            "speed (m/s)",
            "damping ratio",
            series(&|v, m| (v, m.damping_ratio)),
        ),
        "Damping ratio of every oscillatory mode against speed (the critical speed is where the lowest track reaches 0).",
    )?;
    dir.figure(
        "frequency.svg",
        &plot(
            format!("{title}: damped frequency"),
            "speed (m/s)",
            "frequency (Hz)",
            series(&|v, m| (v, m.frequency_hz)),
        ),
        "Damped natural frequency of every oscillatory mode against speed.",
    )?;
    dir.figure(
        "locus.svg",
        &plot(
            format!("{title}: root locus"),
            "real part (1/s)",
            "frequency (Hz)",
            series(&|_, m| (m.re, m.frequency_hz)),
        ),
        "Root locus: frequency against real part, each track traced with increasing speed.",
    )?;
    dir.index(
        &format!("railcurve root locus: {title}"),
        "Oscillatory eigenvalues of the linearised model against speed, tracked by mode shape.",
    )
}
