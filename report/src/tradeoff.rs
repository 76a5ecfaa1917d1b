//! Tradeoff reports of the `tradeoff` command: a design family's critical speed against its
//! curving work (`tradeoff.csv`, `tradeoff.svg`, the designs in the shear/bending plane), and
//! region maps over two parameters (`regions.csv`, `regions.svg`).

use crate::csv::opt;
use crate::{num, Csv, Plot, ReportDir, ReportError, Series};
use railcurve::linear::CriticalStatus;
use railcurve::runtime::stability::CriticalSpeedStatus;
use railcurve::tradeoff::{RegionClass, RegionMap, RegionPlane, StabilityVerdict, TradeoffPoint};
use railcurve::units::mph;
use std::path::{Path, PathBuf};

/// A critical-speed status in a few words (for tables).
pub fn stability_text(s: &CriticalStatus) -> String {
    match s {
        CriticalSpeedStatus::Found => "found".into(),
        CriticalSpeedStatus::StableThroughout => "stable throughout".into(),
        CriticalSpeedStatus::UnstableAtMinimum => "unstable at the lowest speed".into(),
        CriticalSpeedStatus::SystemFailed { speed_mps, error } => {
            format!("failed: no equilibrium at {speed_mps:.3} m/s ({error})")
        }
        CriticalSpeedStatus::StateMatrixFailed { speed_mps, error } => {
            format!("failed at {speed_mps:.3} m/s: {error}")
        }
        CriticalSpeedStatus::EigenFailed { speed_mps } => {
            format!("failed: eigenvalues did not converge at {speed_mps:.3} m/s")
        }
        CriticalSpeedStatus::NoConvergence { speed_mps } => {
            format!("failed: Brent did not converge (near {speed_mps:.3} m/s)")
        }
        CriticalSpeedStatus::TrackingLost { speed_mps } => {
            format!("failed: lost the crossing mode at {speed_mps:.3} m/s")
        }
    }
}

/// The critical speed of a verdict for a table cell: the value when found, else `none` (no
/// crossing in the range) or `failed`.
pub fn critical_cell(v: &StabilityVerdict) -> String {
    match (&v.status, v.critical_speed_mps) {
        (CriticalSpeedStatus::Found, Some(c)) => format!("{c:.2}"),
        (s, _) if s.is_result() => "none".into(),
        _ => "failed".into(),
    }
}

/// The seed's figs 4.3–4.10 as plot series: work at the flanging wheel against critical speed
/// (mph), one series per curve (points without a found critical speed are left out).
pub fn tradeoff_series(pts: &[TradeoffPoint], curves_deg: &[f64]) -> Vec<Series> {
    curves_deg
        .iter()
        .enumerate()
        .map(|(ci, c)| Series {
            label: format!("{c}°"),
            points: pts
                .iter()
                .map(|p| {
                    (
                        p.stability.critical_speed_mps.map_or(f64::NAN, mph),
                        p.work.get(ci).copied().flatten().unwrap_or(f64::NAN),
                    )
                })
                .collect(),
        })
        .collect()
}

/// `tradeoff.csv` of a sweep.
pub fn tradeoff_table(pts: &[TradeoffPoint], curves_deg: &[f64]) -> Csv {
    let mut header = vec![
        "value_si".to_string(),
        "critical_speed_mps".into(),
        "stability".into(),
    ];
    header.extend(curves_deg.iter().map(|c| format!("work_{c}deg_n")));
    let mut csv = Csv::new(&header);
    for p in pts {
        let mut row = vec![
            num(p.value),
            opt(p.stability.critical_speed_mps),
            stability_text(&p.stability.status),
        ];
        row.extend(p.work.iter().map(|w| opt(*w)));
        csv.push(row);
    }
    csv
}

/// Write a tradeoff sweep of `key` for `model` with `wheel` into `out`. Returns the CSV path.
pub fn write_tradeoff(
    out: &Path,
    model: &str,
    wheel: &str,
    key: &str,
    pts: &[TradeoffPoint],
    curves_deg: &[f64],
    target_mps: f64,
) -> Result<PathBuf, ReportError> {
    let mut dir = ReportDir::create(out)?;
    let cp = dir.csv("tradeoff.csv", &tradeoff_table(pts, curves_deg))?;
    let plot = Plot {
        title: format!("{model} ({wheel}): work vs critical speed, varying {key}"),
        x_label: "critical speed (mph)".into(),
        y_label: "work at the flanging wheel (N)".into(),
        log_x: false,
        log_y: false,
        series: tradeoff_series(pts, curves_deg),
    };
    dir.figure(
        "tradeoff.svg",
        &plot,
        format!("Work at the flanging wheel against critical speed, {key} varied."),
    )?;
    // The swept designs in the truck shear/bending plane, split by the stability criterion
    // (seed figs 2.18, 4.1, 4.2); points separated by NaN are drawn unconnected.
    let target = mph(target_mps);
    let mut classes: [Vec<(f64, f64)>; 3] = Default::default();
    for p in pts {
        let Some((ks, kb)) = p.shear_bending else {
            continue;
        };
        let k = match p.stability.stable_at(target_mps) {
            Some(true) => 0,
            Some(false) => 1,
            None => 2,
        };
        classes[k].extend([(kb, ks * 1e-6), (f64::NAN, f64::NAN)]);
    }
    if classes.iter().any(|c| !c.is_empty()) {
        let labels = [
            format!("critical speed ≥ {target:.0} mph"),
            format!("critical speed < {target:.0} mph"),
            "critical speed not determined".to_string(),
        ];
        let plane = Plot {
            title: format!("{model}: designs in the shear/bending plane"),
            x_label: "bending stiffness kb (N·m/rad)".into(),
            y_label: "shear stiffness ks (MN/m)".into(),
            log_x: true,
            log_y: false,
            series: classes
                .into_iter()
                .zip(labels)
                .filter(|(p, _)| !p.is_empty())
                .map(|(points, label)| Series { label, points })
                .collect(),
        };
        dir.figure(
            "design_plane.svg",
            &plane,
            format!(
                "The swept designs in the truck shear/bending stiffness plane, by the {target:.0} mph stability criterion."
            ),
        )?;
    }
    dir.index(
        "railcurve tradeoff",
        "Linear critical speed on tangent track against steady curving work (seed figs 4.3–4.10), and the designs in the truck shear/bending plane (figs 2.18, 4.1, 4.2).",
    )?;
    Ok(cp)
}

/// `regions.csv` of a region map: one row per design.
pub fn regions_table(map: &RegionMap) -> Csv {
    let mut csv = Csv::new(&[
        format!("{}_si", map.x.key),
        format!("{}_si", map.y.key),
        "critical_speed_mps".into(),
        "stability".into(),
        "work_n".into(),
        "stable".into(),
        "curves_well".into(),
        "class".into(),
    ]);
    let target = map.criteria.target_critical_speed_mps;
    for c in &map.cells {
        let curves = match (map.criteria.work_limit_n, c.work_n) {
            (Some(l), Some(w)) => (w <= l).to_string(),
            _ => String::new(),
        };
        csv.push(vec![
            num(c.x_value),
            num(c.y_value),
            opt(c.stability.critical_speed_mps),
            stability_text(&c.stability.status),
            opt(c.work_n),
            c.stability
                .stable_at(target)
                .map(|s| s.to_string())
                .unwrap_or_default(),
            curves,
            c.class.label().into(),
        ]);
    }
    csv
}

/// The plot of a region map: the designs by class and the two boundaries, in the map's plane
/// (shear stiffness in MN/m in the shear/bending plane).
pub fn regions_plot(map: &RegionMap, title: &str) -> Plot {
    let sb = map.plane == RegionPlane::ShearBending;
    let y_scale = if sb { 1e-6 } else { 1.0 };
    let coords = |c: &railcurve::tradeoff::RegionCell| -> (f64, f64) {
        (map.x_coords[c.i], map.y_coords[c.j] * y_scale)
    };
    let mut series: Vec<Series> = RegionClass::ALL
        .iter()
        .map(|&class| Series {
            label: class.label().into(),
            points: map
                .cells
                .iter()
                .filter(|c| c.class == class)
                .flat_map(|c| [coords(c), (f64::NAN, f64::NAN)])
                .collect(),
        })
        .filter(|s| !s.points.is_empty())
        .collect();
    let scale = |pts: &[(f64, f64)]| -> Vec<(f64, f64)> {
        pts.iter().map(|&(x, y)| (x, y * y_scale)).collect()
    };
    series.push(Series {
        label: format!(
            "stability boundary (V_cr = {:.0} mph)",
            mph(map.criteria.target_critical_speed_mps)
        ),
        points: scale(&map.stability_boundary),
    });
    if let Some(l) = map.criteria.work_limit_n {
        series.push(Series {
            label: format!("curving boundary (W = {l:.0} N)"),
            points: scale(&map.curving_boundary),
        });
    }
    let (x_label, y_label) = if sb {
        (
            "bending stiffness kb (N·m/rad)".to_string(),
            "shear stiffness ks (MN/m)".to_string(),
        )
    } else {
        (format!("{} (SI)", map.x.key), format!("{} (SI)", map.y.key))
    };
    Plot {
        title: title.into(),
        x_label,
        y_label,
        log_x: map.x.log,
        log_y: map.y.log,
        series,
    }
}

/// Write a region map into `out` (`regions.csv`, `regions.svg`, `index.html`). Returns the CSV.
pub fn write_regions(out: &Path, map: &RegionMap, title: &str) -> Result<PathBuf, ReportError> {
    let mut dir = ReportDir::create(out)?;
    let cp = dir.csv("regions.csv", &regions_table(map))?;
    dir.figure(
        "regions.svg",
        &regions_plot(map, title),
        format!("Design regions over {} × {}.", map.x.key, map.y.key),
    )?;
    dir.index(
        "railcurve tradeoff: design regions",
        "Stability (linear critical speed on tangent track) and curving (work at the flanging wheel on the criterion curve at balance speed) over a grid of two parameters; boundaries interpolated linearly between grid designs (seed figs 2.18, 4.1, 4.2).",
    )?;
    Ok(cp)
}
