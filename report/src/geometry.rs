//! Contact-geometry reports: `geometry.csv` (every table sample, mm and degrees),
//! `conicity.csv`, plots of the rolling-radius difference, contact angles, contact points and
//! equivalent conicity, `summary.md` and `index.html`.

use crate::csv::opt;
use crate::{num, Csv, Plot, ReportDir, ReportError, Series};
use railcurve::contact_tools::{profile_curve, GeometryReport, GeometrySample, TWO_POINT_TOL};
use railcurve::runtime::contact::geometry::RollKinematics;
use std::path::{Path, PathBuf};

/// The roll kinematics in words.
pub fn kinematics_name(k: RollKinematics) -> &'static str {
    match k {
        RollKinematics::Rigid => "rigid roll about the wheelset centre",
        RollKinematics::NoLateralShift => "no lateral shift (textbook linearisation)",
    }
}

/// Where the gauge was measured, as sentences (one per line): the reference, the gauge point
/// on the rail profile (as placed and as read) and in the track frame, and the rail positions;
/// the profile import switches. Shared by the text output and `summary.md`.
pub fn gauge_lines(g: &GeometryReport) -> Vec<String> {
    let mut out = Vec::new();
    if !g.import.is_identity() {
        out.push(format!(
            "profile files read with {}",
            g.import.names().join(", ")
        ));
    }
    match &g.gauge {
        None => out.push(format!(
            "gauge: not used (knife-edge rails under the taping lines, at y = ±{:.3} mm)",
            g.table.left_rail_reference() * 1e3
        )),
        Some(m) => {
            use railcurve::runtime::contact::geometry::GaugeReference;
            let how = match m.reference {
                GaugeReference::Top => format!(
                    "{:.1} mm below the highest point of the inclined rail profile (--gauge-reference top)",
                    m.depth_m * 1e3
                ),
                GaugeReference::Origin => format!(
                    "{:.1} mm below the rail profile's origin (--gauge-reference origin)",
                    m.depth_m * 1e3
                ),
                GaugeReference::Point { .. } => "at the explicit point (--gauge-point-mm)".into(),
            };
            out.push(format!("gauge measured {how}"));
            out.push(format!(
                "gauge point on the rail profile: ({:.4}, {:.4}) mm as placed, ({:.4}, {:.4}) mm as read; in the track frame at y = ±{:.4} mm, z = {:.4} mm",
                m.rail_y_m * 1e3,
                m.rail_z_m * 1e3,
                m.profile_y_m * 1e3,
                m.profile_z_m * 1e3,
                m.left_gauge_point_y_m * 1e3,
                m.gauge_point_z_m * 1e3
            ));
            out.push(format!(
                "rail positions (profile origins): left y = {:.4} mm, right y = {:.4} mm",
                m.left_rail_reference_y_m * 1e3,
                m.right_rail_reference_y_m * 1e3
            ));
        }
    }
    out
}

/// Write the report of `g` into `out`. Returns the index.
pub fn write(out: &Path, g: &GeometryReport) -> Result<PathBuf, ReportError> {
    let mut dir = ReportDir::create(out)?;
    let samples = g.table.samples();
    let js: Vec<GeometrySample> = g.samples();
    let pts = |f: &dyn Fn(&GeometrySample) -> f64| -> Vec<(f64, f64)> {
        js.iter().map(|s| (s.y_m * 1e3, f(s))).collect()
    };
    let pair = format!("{} on {}", g.wheel_spec, g.rail_spec);
    let plot = |title: String, x: &str, y: &str, series| Plot {
        title,
        x_label: x.into(),
        y_label: y.into(),
        log_x: false,
        log_y: false,
        series,
    };
    let delta_r = plot(
        format!("Rolling-radius difference, {pair}"),
        "lateral excursion y (mm, + = left)",
        "Δr = r_L − r_R (mm)",
        vec![Series {
            label: "Δr".into(),
            points: pts(&|s| s.delta_r_m * 1e3),
        }],
    );
    let angles = plot(
        format!("Contact angles (track frame), {pair}"),
        "lateral excursion y (mm, + = left)",
        "contact angle γ (deg, + = normal toward track centre)",
        vec![
            Series {
                label: "left wheel γ_L".into(),
                points: pts(&|s| s.contact_angle_left_rad.to_degrees()),
            },
            Series {
                label: "right wheel γ_R".into(),
                points: pts(&|s| s.contact_angle_right_rad.to_degrees()),
            },
        ],
    );
    // Profiles in the centred position: the left wheel as surface height −z_w over its own
    // abscissa y_w (mm from the taping line, + toward the flange back), the placed left rail
    // shifted so that the two touch at the centred contact point.
    let centre = samples
        .iter()
        .min_by(|p, q| p.y.abs().total_cmp(&q.y.abs()));
    let mut series = Vec::new();
    if let Some(c) = centre {
        let (wy0, ry0) = (c.left.tread.wheel_y, c.left.tread.rail_y);
        let wz = |y: f64| g.wheel.eval(y).map(|e| e.z);
        let rz = |y: f64| {
            if g.rail_placed.is_knife_edge() {
                Some(0.0)
            } else {
                g.rail_placed.eval(y).map(|e| e.z)
            }
        };
        let (dy, dz) = (wy0 - ry0, -wz(wy0).unwrap_or(0.0) - rz(ry0).unwrap_or(0.0));
        series.push(Series {
            label: "left wheel profile".into(),
            points: profile_curve(&g.wheel, 160)
                .into_iter()
                .map(|(y, z)| (y * 1e3, -z * 1e3))
                .collect(),
        });
        series.push(Series {
            label: "left rail profile (as placed)".into(),
            points: profile_curve(&g.rail_placed, 120)
                .into_iter()
                .map(|(y, z)| ((y + dy) * 1e3, (z + dz) * 1e3))
                .collect(),
        });
        let (ymin, ymax) = g.table.y_range();
        let reach = ymax.min(-ymin);
        for frac in [-1.0, -0.5, 0.0, 0.5, 1.0] {
            let target = frac * 0.8 * reach;
            let Some(s) = samples
                .iter()
                .min_by(|p, q| (p.y - target).abs().total_cmp(&(q.y - target).abs()))
            else {
                continue;
            };
            let t = &s.left.tread;
            let mut points = Vec::new();
            if let Some(z) = wz(t.wheel_y) {
                points.push((t.wheel_y * 1e3, -z * 1e3));
            }
            if let Some(z) = rz(t.rail_y) {
                points.push(((t.rail_y + dy) * 1e3, (z + dz) * 1e3));
            }
            series.push(Series {
                label: format!("y = {:+.1} mm: wheel point – rail point", s.y * 1e3),
                points,
            });
        }
    }
    let profiles = plot(
        format!("Contact points on the left wheel and rail, {pair}"),
        "wheel abscissa y_w (mm from the taping line, + toward the flange back)",
        "height (mm), profiles in the centred position",
        series,
    );
    let conicity_plot = plot(
        format!("Equivalent conicity (EN 15302), {pair}"),
        "amplitude ŷ (mm)",
        "equivalent conicity tan γ_e",
        vec![Series {
            label: "tan γ_e".into(),
            points: g
                .conicity
                .iter()
                .filter_map(|c| c.conicity.map(|k| (c.amplitude_m * 1e3, k)))
                .collect(),
        }],
    );
    for (name, p, caption) in [
        ("delta_r.svg", &delta_r, "Rolling-radius difference Δr = r_L − r_R against the lateral excursion y."),
        ("contact_angles.svg", &angles, "Track-frame contact angles of the left and right tread patches."),
        (
            "contact_points.svg",
            &profiles,
            "Left wheel and rail profiles in the centred position; for five excursions the contact point on the wheel and on the rail are marked and joined.",
        ),
        ("conicity.svg", &conicity_plot, "Equivalent conicity against the amplitude (EN 15302 integration method)."),
    ] {
        dir.figure(name, p, caption)?;
    }
    let mm = |v: Option<f64>| opt(v.map(|x| x * 1e3));
    let mut csv = Csv::new(&[
        "y_mm",
        "delta_r_mm",
        "roll_mrad",
        "rise_mm",
        "rolling_radius_left_mm",
        "rolling_radius_right_mm",
        "contact_angle_left_deg",
        "contact_angle_right_deg",
        "contact_y_left_mm",
        "contact_y_right_mm",
        "wheel_point_left_mm",
        "rail_point_left_mm",
        "flange_gap_left_mm",
        "flange_gap_right_mm",
        "two_point_left",
        "two_point_right",
        "branch_switch",
    ]);
    for (s, j) in samples.iter().zip(&js) {
        csv.push(vec![
            num(j.y_m * 1e3),
            num(j.delta_r_m * 1e3),
            num(j.roll_rad * 1e3),
            num(j.rise_m * 1e3),
            num(j.rolling_radius_left_m * 1e3),
            num(j.rolling_radius_right_m * 1e3),
            num(j.contact_angle_left_rad.to_degrees()),
            num(j.contact_angle_right_rad.to_degrees()),
            num(j.contact_y_left_m * 1e3),
            num(j.contact_y_right_m * 1e3),
            num(s.left.tread.wheel_y * 1e3),
            num(s.left.tread.rail_y * 1e3),
            mm(j.flange_gap_left_m),
            mm(j.flange_gap_right_m),
            j.two_point_left.to_string(),
            j.two_point_right.to_string(),
            j.branch_switch.to_string(),
        ]);
    }
    dir.csv("geometry.csv", &csv)?;
    let mut ccsv = Csv::new(&[
        "amplitude_mm",
        "equivalent_conicity",
        "wavelength_m",
        "centre_mm",
        "note",
    ]);
    for c in &g.conicity {
        ccsv.push(vec![
            num(c.amplitude_m * 1e3),
            opt(c.conicity),
            opt(c.wavelength_m),
            mm(c.centre_m),
            c.note.clone().unwrap_or_default(),
        ]);
    }
    dir.csv("conicity.csv", &ccsv)?;
    let mut summary = format!(
        "# Contact geometry: {pair}\n\nGauge {:.1} mm, flange backs {:.1} mm, r0 {:.1} mm, rail inclination {:.5} rad \
         ({:.5} rad built into the profile + {:.5} rad applied), roll kinematics: {}.\n\n\
         ## Equivalent conicity (EN 15302 integration method)\n\n| amplitude (mm) | conicity | wavelength (m) |\n|---:|---:|---:|\n",
        g.track.gauge * 1e3,
        g.wheelset.flange_back_spacing * 1e3,
        g.wheelset.nominal_radius * 1e3,
        g.track.rail_inclination,
        g.built_in_inclination(),
        g.rotation,
        kinematics_name(g.kinematics)
    );
    for c in &g.conicity {
        match (c.conicity, c.wavelength_m) {
            (Some(k), Some(l)) => summary.push_str(&format!(
                "| {:.1} | {:.5} | {:.3} |\n",
                c.amplitude_m * 1e3,
                k,
                l
            )),
            _ => summary.push_str(&format!(
                "| {:.1} | – | – ({}) |\n",
                c.amplitude_m * 1e3,
                c.note.as_deref().unwrap_or("")
            )),
        }
    }
    summary.push_str("\n## Gauge\n\n");
    for l in gauge_lines(g) {
        summary.push_str(&format!("- {l}\n"));
    }
    if !g.warnings.is_empty() {
        summary.push_str("\n## Warnings\n\n");
        for w in &g.warnings {
            summary.push_str(&format!("- {w}\n"));
        }
    }
    let ranges = g.table.two_point_ranges(TWO_POINT_TOL);
    summary.push_str("\n## Two-point contact\n\n");
    if ranges.is_empty() {
        summary.push_str("None in the table range.\n");
    } else {
        for (a, b) in ranges {
            summary.push_str(&format!("- y in [{:.2}, {:.2}] mm\n", a * 1e3, b * 1e3));
        }
    }
    dir.summary(&summary)?;
    dir.index(
        "railcurve geometry",
        &format!("Rigid wheel/rail contact geometry of {pair} and its equivalent conicity, written by `railcurve geometry`."),
    )
}
