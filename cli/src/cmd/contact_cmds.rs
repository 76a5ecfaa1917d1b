//! `geometry`, `creep`, `hertz`: the wheel/rail contact mechanics on their own.
//!
//! * `railcurve geometry` builds the rigid contact table of a wheel/rail profile pair
//!   ([`ContactTable`], conventions in `railcurve_runtime::contact::geometry`) and the EN 15302
//!   equivalent conicity ([`equivalent_conicity`]) at amplitudes 1.0, 1.5, …, 7.5 mm. It prints
//!   a readable subset of the table (lateral excursion `y` in mm, rolling-radius difference
//!   `Δr = r_L − r_R` in mm, track-frame contact angles in degrees, wheelset roll in mrad,
//!   rolling radii in mm, two-point flags), or all samples as JSON, and with `--out DIR` writes
//!   SVG plots, `geometry.csv`, `conicity.csv`, `summary.md` and an `index.html`.
//! * `railcurve creep` evaluates one contact patch: Kalker's coefficients `C11, C22, C23, C33`
//!   for the axis ratio `a/b` and Poisson's ratio, the creep coefficients
//!   `f33 = G a b C11`, `f11 = G a b C22`, `f12 = G (ab)^{3/2} C23`, `f22 = G (ab)² C33`
//!   (Kalker 1990, App. E; the seed's notation), and the forces of the chosen law on the wheel,
//!   `Fx`, `Fy`, `Mz`, with the contact work `W = −(Fx ξ + Fy η + Mz φ)` (N = J/m).
//! * `railcurve hertz` solves the Hertz problem for the principal curvatures of the two bodies:
//!   relative curvatures `A = ½(A1 + A2)` (rolling direction) and `B = ½(B1 + B2)` (lateral),
//!   semi-axes `a`, `b`, approach and maximum pressure (Johnson, *Contact Mechanics*, 1985, §4.2).
//!   It also reports Kalker's coefficients of that ellipse with `G = E/(2(1 + ν))`, the input
//!   of `creep`.
//!
//! # The rail inclination flag
//!
//! `--rail-inclination` is the rotation applied to the rail profile **as given** (head toward
//! the track centre): `1:40` for upright rail data, `0` for data that are already inclined.
//! Built-in profiles may record an inclination already contained in their coordinates (the
//! benchmark `uic60` records 1:40); the track inclination handed to [`TrackGeometry`] (which
//! rotates the rail by *track inclination − built-in inclination*) is therefore the flag plus
//! the built-in value. Without the flag the track is laid at 1:40: upright rails are rotated
//! by 1:40 and `uic60` is used as it is.
//! (The deck key `rail_inclination`, read by `railcurve::contact::ContactSetup`, is instead the
//! absolute track inclination: there `"0"` with `uic60` rotates the rail back to upright.)
//!
//! # Roll kinematics
//!
//! On a knife-edge rail the table uses [`RollKinematics::NoLateralShift`] (the textbook
//! linearisation, which makes a cone of conicity λ give exactly `Δr = 2λy`), as the deck
//! contact setup does; otherwise rigid roll about the wheelset centre. `--roll-kinematics`
//! overrides the choice.
//!
//! All input errors come back as [`CliError::Msg`] naming the flag and the fix (exit code 2).

use super::CliError;
use clap::Args;
use railcurve::contact::parse_inclination;
use railcurve::report::{self, Csv, Plot, Series};
use railcurve::runtime::contact::creep::{
    contact_work, CreepForces, CreepLaw, Creepages, PatchInput,
};
use railcurve::runtime::contact::geometry::{
    equivalent_conicity, ConicityOptions, ContactTable, RollKinematics, Sample, TableOptions,
    TrackGeometry, WheelsetGeometryParams,
};
use railcurve::runtime::contact::hertz::{
    hertz as hertz_solve, Material, STEEL_POISSON_RATIO, STEEL_YOUNGS_MODULUS,
};
use railcurve::runtime::contact::kalker::{creep_coefficients, kalker_coefficients};
use railcurve::runtime::contact::profile::{Profile, ProfileKind, ProfileSpec};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The standard rail inclination, 1:40, rad.
fn standard_inclination() -> f64 {
    (1.0_f64 / 40.0).atan()
}

/// Append a formatted line to a `String` buffer (formatting into a `String` cannot fail).
macro_rules! w {
    ($out:expr, $($t:tt)*) => {{
        let _ = writeln!($out, $($t)*);
    }};
}

/// Write the text to stdout; a closed pipe (`| head`) ends the output quietly.
fn emit(text: &str) {
    use std::io::Write as _;
    let mut o = std::io::stdout().lock();
    let _ = o.write_all(text.as_bytes()).and_then(|_| o.flush());
}

fn msg(s: impl Into<String>) -> CliError {
    CliError::Msg(s.into())
}

/// `v` if finite, else an error naming `--flag`.
fn finite(flag: &str, v: f64) -> Result<f64, CliError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(msg(format!("--{flag} = {v}: must be a finite number")))
    }
}

/// `v` if finite and > 0, else an error naming `--flag`.
fn positive(flag: &str, v: f64, what: &str) -> Result<f64, CliError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(msg(format!(
            "--{flag} = {v}: {what} must be a positive finite number"
        )))
    }
}

/// `v` if finite and ≥ 0, else an error naming `--flag`.
fn non_negative(flag: &str, v: f64, what: &str) -> Result<f64, CliError> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(msg(format!(
            "--{flag} = {v}: {what} must be zero or positive and finite"
        )))
    }
}

fn to_json<T: Serialize>(v: &T) -> Result<String, CliError> {
    serde_json::to_string_pretty(v)
        .map_err(|e| msg(format!("cannot serialise the result as JSON: {e}")))
}

// ---------------------------------------------------------------------------------------------
// geometry
// ---------------------------------------------------------------------------------------------

/// `geometry` arguments.
#[derive(Debug, Args)]
pub struct GeometryArgs {
    /// Wheel profile: `s1002`, `s1002-benchmark`, `aar-1in20`, `heumann`, `cone:λ`,
    /// `cone:λ:flange-clearance-mm=8`, or a profile file (.prw, or two columns in mm).
    #[arg(long, value_name = "SPEC")]
    pub wheel: String,
    /// Rail profile: `uic60` (already inclined 1:40), `worn-aar`, `knife-edge`, or a file (.prr, or
    /// two columns in mm).
    #[arg(long, value_name = "SPEC")]
    pub rail: String,
    /// Track gauge between the gauge points (14 mm below the rail top), mm.
    #[arg(
        long,
        value_name = "MM",
        default_value_t = 1435.0,
        allow_hyphen_values = true
    )]
    pub gauge_mm: f64,
    /// Distance between the wheel flange backs, mm.
    #[arg(
        long,
        value_name = "MM",
        default_value_t = 1360.0,
        allow_hyphen_values = true
    )]
    pub flange_back_mm: f64,
    /// Rolling radius at the taping line, mm.
    #[arg(
        long,
        value_name = "MM",
        default_value_t = 460.0,
        allow_hyphen_values = true
    )]
    pub r0_mm: f64,
    /// Rotation applied to the rail profile as given: `1:40` for upright rail data, `0` when
    /// the profile is already inclined (an angle in rad is accepted too). Default: a 1:40
    /// track, i.e. 1:40 minus the inclination built into the profile (none for `uic60`).
    #[arg(long, value_name = "1:N|0|RAD", allow_hyphen_values = true)]
    pub rail_inclination: Option<String>,
    /// Roll kinematics of the table: `auto` (no lateral shift on knife edges, rigid otherwise),
    /// `rigid`, or `no-lateral-shift`.
    #[arg(long, value_name = "KIND", default_value = "auto")]
    pub roll_kinematics: String,
    /// Largest tabulated |y|, mm (the table covers ±this).
    #[arg(
        long,
        value_name = "MM",
        default_value_t = 15.0,
        allow_hyphen_values = true
    )]
    pub y_max_mm: f64,
    /// Table grid step, mm.
    #[arg(
        long,
        value_name = "MM",
        default_value_t = 0.05,
        allow_hyphen_values = true
    )]
    pub step_mm: f64,
    /// Spacing of the rows printed in the text table, mm (the JSON and CSV hold every sample).
    #[arg(
        long,
        value_name = "MM",
        default_value_t = 1.0,
        allow_hyphen_values = true
    )]
    pub print_step_mm: f64,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Write SVG plots, geometry.csv, conicity.csv, summary.md and index.html into DIR.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// One table sample in the JSON output (SI: m, rad).
#[derive(Debug, Serialize)]
struct SampleJson {
    y_m: f64,
    delta_r_m: f64,
    contact_angle_left_rad: f64,
    contact_angle_right_rad: f64,
    roll_rad: f64,
    rise_m: f64,
    rolling_radius_left_m: f64,
    rolling_radius_right_m: f64,
    contact_y_left_m: f64,
    contact_y_right_m: f64,
    flange_gap_left_m: Option<f64>,
    flange_gap_right_m: Option<f64>,
    two_point_left: bool,
    two_point_right: bool,
    branch_switch: bool,
}

/// Equivalent conicity at one amplitude; `conicity` is `null` where the oscillation could not
/// be evaluated (`note` says why).
#[derive(Debug, Serialize)]
struct ConicityJson {
    amplitude_m: f64,
    conicity: Option<f64>,
    wavelength_m: Option<f64>,
    centre_m: Option<f64>,
    note: Option<String>,
}

/// The whole `geometry --json` document.
#[derive(Debug, Serialize)]
struct GeometryJson {
    wheel: String,
    rail: String,
    gauge_m: f64,
    flange_back_spacing_m: f64,
    nominal_radius_m: f64,
    track_rail_inclination_rad: f64,
    rail_built_in_inclination_rad: f64,
    rail_rotation_applied_rad: f64,
    roll_kinematics: RollKinematics,
    two_point_gap_tolerance_m: f64,
    two_point_ranges_m: Vec<(f64, f64)>,
    samples: Vec<SampleJson>,
    equivalent_conicity: Vec<ConicityJson>,
}

/// Gap at or below which a flange patch counts as in contact (two-point contact), m.
const TWO_POINT_TOL: f64 = 0.0;

fn two_point(w: &railcurve::runtime::contact::geometry::WheelSample) -> bool {
    w.flange.is_some_and(|f| f.gap <= TWO_POINT_TOL)
}

fn sample_json(s: &Sample) -> SampleJson {
    SampleJson {
        y_m: s.y,
        delta_r_m: s.left.tread.rolling_radius - s.right.tread.rolling_radius,
        contact_angle_left_rad: s.left.tread.contact_angle,
        contact_angle_right_rad: s.right.tread.contact_angle,
        roll_rad: s.roll,
        rise_m: s.rise,
        rolling_radius_left_m: s.left.tread.rolling_radius,
        rolling_radius_right_m: s.right.tread.rolling_radius,
        contact_y_left_m: s.left.tread.contact_y,
        contact_y_right_m: s.right.tread.contact_y,
        flange_gap_left_m: s.left.flange.map(|f| f.gap),
        flange_gap_right_m: s.right.flange.map(|f| f.gap),
        two_point_left: two_point(&s.left),
        two_point_right: two_point(&s.right),
        branch_switch: s.branch_switch,
    }
}

/// Everything `geometry` computes, before formatting.
struct GeometryRun {
    wheel: Profile,
    rail_placed: Profile,
    wheel_spec: ProfileSpec,
    rail_spec: ProfileSpec,
    track: TrackGeometry,
    wheelset: WheelsetGeometryParams,
    rotation: f64,
    kinematics: RollKinematics,
    table: ContactTable,
    conicity: Vec<ConicityJson>,
}

fn build_profile(
    flag: &str,
    spec_text: &str,
    kind: ProfileKind,
) -> Result<(ProfileSpec, Profile), CliError> {
    let fix = match kind {
        ProfileKind::Wheel => "use s1002, s1002-benchmark, aar-1in20, heumann, cone:0.05[:flange-clearance-mm=8] or a readable wheel profile file",
        ProfileKind::Rail => "use uic60, worn-aar, knife-edge or a readable rail profile file",
    };
    let spec: ProfileSpec = spec_text
        .parse()
        .map_err(|e| msg(format!("--{flag} `{spec_text}`: {e}; {fix}")))?;
    let profile = spec
        .build(kind)
        .map_err(|e| msg(format!("--{flag} `{spec_text}`: {e}; {fix}")))?;
    Ok((spec, profile))
}

fn run_geometry(a: &GeometryArgs) -> Result<GeometryRun, CliError> {
    let gauge = positive("gauge-mm", a.gauge_mm, "the track gauge")? * 1e-3;
    let flange_back = positive(
        "flange-back-mm",
        a.flange_back_mm,
        "the flange-back spacing",
    )? * 1e-3;
    let r0 = positive("r0-mm", a.r0_mm, "the nominal rolling radius")? * 1e-3;
    let y_max = positive("y-max-mm", a.y_max_mm, "the table half-range")? * 1e-3;
    let step = positive("step-mm", a.step_mm, "the grid step")? * 1e-3;
    positive("print-step-mm", a.print_step_mm, "the printed row spacing")?;
    if step > y_max {
        return Err(msg(format!(
            "--step-mm {} is larger than --y-max-mm {}: give a finer step (default 0.05 mm)",
            a.step_mm, a.y_max_mm
        )));
    }
    if y_max / step > 20_000.0 {
        return Err(msg(format!(
            "--y-max-mm {} with --step-mm {} gives more than 40 000 grid points: use a coarser step",
            a.y_max_mm, a.step_mm
        )));
    }
    let (wheel_spec, wheel) = build_profile("wheel", &a.wheel, ProfileKind::Wheel)?;
    let (rail_spec, rail) = build_profile("rail", &a.rail, ProfileKind::Rail)?;

    let built_in = rail.built_in_inclination();
    let rotation = match &a.rail_inclination {
        None => standard_inclination() - built_in,
        Some(text) => parse_inclination(text).map_err(|_| {
            msg(format!(
                "--rail-inclination `{text}`: expected `1:N` (e.g. `1:40`), `0` (profile already inclined), or an angle in rad (|angle| ≤ 0.2)"
            ))
        })?,
    };
    if built_in != 0.0 && rotation != 0.0 && a.rail_inclination.is_some() {
        eprintln!(
            "note: rail `{}` is already inclined by {built_in:.5} rad; --rail-inclination rotates it by a further {rotation:.5} rad (total {:.5} rad); give `--rail-inclination 0` to use it as it is",
            a.rail,
            rotation + built_in
        );
    }
    let track = TrackGeometry {
        gauge,
        rail_inclination: rotation + built_in,
        ..TrackGeometry::default()
    };
    let wheelset = WheelsetGeometryParams {
        flange_back_spacing: flange_back,
        nominal_radius: r0,
        ..WheelsetGeometryParams::default()
    };
    let kinematics = match a.roll_kinematics.trim().to_ascii_lowercase().as_str() {
        "auto" => {
            if rail.is_knife_edge() {
                RollKinematics::NoLateralShift
            } else {
                RollKinematics::Rigid
            }
        }
        "rigid" => RollKinematics::Rigid,
        "no-lateral-shift" => RollKinematics::NoLateralShift,
        other => {
            return Err(msg(format!(
                "--roll-kinematics `{other}`: expected auto, rigid or no-lateral-shift"
            )))
        }
    };
    let options = TableOptions {
        y_min: -y_max,
        y_max,
        step,
        kinematics,
        ..TableOptions::default()
    };
    let rail_placed = if rotation != 0.0 {
        rail.rotated(rotation).map_err(|e| {
            msg(format!("--rail `{}` rotated by --rail-inclination ({rotation:.5} rad): {e}; give `--rail-inclination 0` if the profile is already inclined", a.rail))
        })?
    } else {
        rail.clone()
    };
    let table = ContactTable::build(&wheel, &rail, &track, &wheelset, &options).map_err(|e| {
        msg(format!(
            "contact geometry of --wheel `{}` on --rail `{}`: {e}; check the profiles, --gauge-mm, --flange-back-mm and --rail-inclination, or reduce --y-max-mm",
            a.wheel, a.rail
        ))
    })?;
    let conicity = ConicityOptions::default()
        .amplitudes
        .iter()
        .map(|&amp| {
            let opts = ConicityOptions {
                amplitudes: vec![amp],
                ..ConicityOptions::default()
            };
            match equivalent_conicity(&table, &opts) {
                Ok(p) => match p.first() {
                    Some(p) => ConicityJson {
                        amplitude_m: amp,
                        conicity: Some(p.conicity),
                        wavelength_m: Some(p.wavelength),
                        centre_m: Some(p.centre),
                        note: None,
                    },
                    None => ConicityJson {
                        amplitude_m: amp,
                        conicity: None,
                        wavelength_m: None,
                        centre_m: None,
                        note: Some("no result".into()),
                    },
                },
                Err(e) => ConicityJson {
                    amplitude_m: amp,
                    conicity: None,
                    wavelength_m: None,
                    centre_m: None,
                    note: Some(e.to_string()),
                },
            }
        })
        .collect();
    Ok(GeometryRun {
        wheel,
        rail_placed,
        wheel_spec,
        rail_spec,
        track,
        wheelset,
        rotation,
        kinematics,
        table,
        conicity,
    })
}

fn kinematics_name(k: RollKinematics) -> &'static str {
    match k {
        RollKinematics::Rigid => "rigid roll about the wheelset centre",
        RollKinematics::NoLateralShift => "no lateral shift (textbook linearisation)",
    }
}

fn print_geometry(g: &GeometryRun, print_step: f64) -> String {
    let mut out = String::new();
    let (ymin, ymax) = g.table.y_range();
    w!(
        out,
        "contact geometry: wheel {} on rail {}",
        g.wheel_spec,
        g.rail_spec
    );
    w!(out,
        "gauge {:.1} mm, flange backs {:.1} mm, r0 {:.1} mm, rail inclination {:.5} rad = {:.5} rad built into the profile + {:.5} rad applied (--rail-inclination), roll kinematics: {}",
        g.track.gauge * 1e3,
        g.wheelset.flange_back_spacing * 1e3,
        g.wheelset.nominal_radius * 1e3,
        g.track.rail_inclination,
        g.track.rail_inclination - g.rotation,
        g.rotation,
        kinematics_name(g.kinematics)
    );
    w!(
        out,
        "table: y from {:.2} to {:.2} mm, step {:.3} mm, {} samples\n",
        ymin * 1e3,
        ymax * 1e3,
        g.table.step() * 1e3,
        g.table.samples().len()
    );
    w!(
        out,
        "{:>8} {:>10} {:>9} {:>9} {:>10} {:>10} {:>10} {:>5} {:>5}",
        "y mm",
        "Δr mm",
        "γL deg",
        "γR deg",
        "roll mrad",
        "rL mm",
        "rR mm",
        "2pt L",
        "2pt R"
    );
    let step = print_step * 1e-3;
    let h = g.table.step();
    for s in g.table.samples() {
        let k = (s.y / step).round();
        if (s.y - k * step).abs() > 0.5 * h {
            continue;
        }
        let j = sample_json(s);
        w!(
            out,
            "{:>8.2} {:>10.4} {:>9.3} {:>9.3} {:>10.4} {:>10.3} {:>10.3} {:>5} {:>5}{}",
            s.y * 1e3,
            j.delta_r_m * 1e3,
            j.contact_angle_left_rad.to_degrees(),
            j.contact_angle_right_rad.to_degrees(),
            j.roll_rad * 1e3,
            j.rolling_radius_left_m * 1e3,
            j.rolling_radius_right_m * 1e3,
            if j.two_point_left { "yes" } else { "no" },
            if j.two_point_right { "yes" } else { "no" },
            if j.branch_switch {
                "  (contact point jumps)"
            } else {
                ""
            }
        );
    }
    let ranges = g.table.two_point_ranges(TWO_POINT_TOL);
    if ranges.is_empty() {
        w!(out, "\ntwo-point contact: none in the table range");
    } else {
        let r: Vec<String> = ranges
            .iter()
            .map(|(a, b)| format!("[{:.2}, {:.2}] mm", a * 1e3, b * 1e3))
            .collect();
        w!(
            out,
            "\ntwo-point contact (flange gap ≤ 0) for y in {}",
            r.join(", ")
        );
    }
    w!(
        out,
        "\nequivalent conicity (EN 15302 integration method, e = {:.1} mm, r0 = {:.1} mm):",
        g.wheelset.taping_line_half_spacing() * 1e3,
        g.wheelset.nominal_radius * 1e3
    );
    w!(
        out,
        "{:>14} {:>12} {:>16}",
        "amplitude mm",
        "conicity",
        "wavelength m"
    );
    for c in &g.conicity {
        match (c.conicity, c.wavelength_m) {
            (Some(k), Some(l)) => w!(out, "{:>14.1} {:>12.5} {:>16.3}", c.amplitude_m * 1e3, k, l),
            _ => w!(
                out,
                "{:>14.1} {:>12} {:>16}  {}",
                c.amplitude_m * 1e3,
                "-",
                "-",
                c.note.as_deref().unwrap_or("")
            ),
        }
    }
    out
}

/// Points of a profile curve, `(y, z)` in mm, sampled on at most `n` points.
fn profile_curve(p: &Profile, n: usize) -> Vec<(f64, f64)> {
    let (y0, y1) = p.y_range();
    if y1 <= y0 || n < 2 {
        return p.points();
    }
    (0..n)
        .filter_map(|k| {
            let y = y0 + (y1 - y0) * k as f64 / (n - 1) as f64;
            p.eval(y).map(|e| (y, e.z))
        })
        .collect()
}

fn write_file(dir: &Path, name: &str, contents: &[u8]) -> Result<PathBuf, CliError> {
    let path = dir.join(name);
    report::write_atomic(&path, contents)
        .map_err(|e| msg(format!("--out: cannot write `{}`: {e}", path.display())))?;
    Ok(path)
}

fn svg(plot: &Plot) -> Result<String, CliError> {
    plot.to_svg()
        .map_err(|e| msg(format!("plot `{}`: {e}", plot.title)))
}

fn write_geometry_report(g: &GeometryRun, dir: &Path) -> Result<(), CliError> {
    let samples = g.table.samples();
    let js: Vec<SampleJson> = samples.iter().map(sample_json).collect();
    let pts = |f: &dyn Fn(&SampleJson) -> f64| -> Vec<(f64, f64)> {
        js.iter().map(|s| (s.y_m * 1e3, f(s))).collect()
    };
    let delta_r = Plot {
        title: format!(
            "Rolling-radius difference, {} on {}",
            g.wheel_spec, g.rail_spec
        ),
        x_label: "lateral excursion y (mm, + = left)".into(),
        y_label: "Δr = r_L − r_R (mm)".into(),
        log_x: false,
        log_y: false,
        series: vec![Series {
            label: "Δr".into(),
            points: pts(&|s| s.delta_r_m * 1e3),
        }],
    };
    let angles = Plot {
        title: format!(
            "Contact angles (track frame), {} on {}",
            g.wheel_spec, g.rail_spec
        ),
        x_label: "lateral excursion y (mm, + = left)".into(),
        y_label: "contact angle γ (deg, + = normal toward track centre)".into(),
        log_x: false,
        log_y: false,
        series: vec![
            Series {
                label: "left wheel γ_L".into(),
                points: pts(&|s| s.contact_angle_left_rad.to_degrees()),
            },
            Series {
                label: "right wheel γ_R".into(),
                points: pts(&|s| s.contact_angle_right_rad.to_degrees()),
            },
        ],
    };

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
    let profiles = Plot {
        title: format!(
            "Contact points on the left wheel and rail, {} on {}",
            g.wheel_spec, g.rail_spec
        ),
        x_label: "wheel abscissa y_w (mm from the taping line, + toward the flange back)".into(),
        y_label: "height (mm), profiles in the centred position".into(),
        log_x: false,
        log_y: false,
        series,
    };
    let conicity_points: Vec<(f64, f64)> = g
        .conicity
        .iter()
        .filter_map(|c| c.conicity.map(|k| (c.amplitude_m * 1e3, k)))
        .collect();
    let conicity_plot = Plot {
        title: format!(
            "Equivalent conicity (EN 15302), {} on {}",
            g.wheel_spec, g.rail_spec
        ),
        x_label: "amplitude ŷ (mm)".into(),
        y_label: "equivalent conicity tan γ_e".into(),
        log_x: false,
        log_y: false,
        series: vec![Series {
            label: "tan γ_e".into(),
            points: conicity_points,
        }],
    };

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
        let opt = |v: Option<f64>| v.map(|x| report::num(x * 1e3)).unwrap_or_default();
        csv.push(vec![
            report::num(j.y_m * 1e3),
            report::num(j.delta_r_m * 1e3),
            report::num(j.roll_rad * 1e3),
            report::num(j.rise_m * 1e3),
            report::num(j.rolling_radius_left_m * 1e3),
            report::num(j.rolling_radius_right_m * 1e3),
            report::num(j.contact_angle_left_rad.to_degrees()),
            report::num(j.contact_angle_right_rad.to_degrees()),
            report::num(j.contact_y_left_m * 1e3),
            report::num(j.contact_y_right_m * 1e3),
            report::num(s.left.tread.wheel_y * 1e3),
            report::num(s.left.tread.rail_y * 1e3),
            opt(j.flange_gap_left_m),
            opt(j.flange_gap_right_m),
            j.two_point_left.to_string(),
            j.two_point_right.to_string(),
            j.branch_switch.to_string(),
        ]);
    }
    let mut ccsv = Csv::new(&[
        "amplitude_mm",
        "equivalent_conicity",
        "wavelength_m",
        "centre_mm",
        "note",
    ]);
    for c in &g.conicity {
        ccsv.push(vec![
            report::num(c.amplitude_m * 1e3),
            c.conicity.map(report::num).unwrap_or_default(),
            c.wavelength_m.map(report::num).unwrap_or_default(),
            c.centre_m.map(|x| report::num(x * 1e3)).unwrap_or_default(),
            c.note
                .as_deref()
                .map(|n| format!("\"{}\"", n.replace('"', "'")))
                .unwrap_or_default(),
        ]);
    }
    let mut summary = format!(
        "# Contact geometry: {} on {}\n\nGauge {:.1} mm, flange backs {:.1} mm, r0 {:.1} mm, rail inclination {:.5} rad \
         ({:.5} rad built into the profile + {:.5} rad applied), roll kinematics: {}.\n\n\
         ## Equivalent conicity (EN 15302 integration method)\n\n| amplitude (mm) | conicity | wavelength (m) |\n|---:|---:|---:|\n",
        g.wheel_spec,
        g.rail_spec,
        g.track.gauge * 1e3,
        g.wheelset.flange_back_spacing * 1e3,
        g.wheelset.nominal_radius * 1e3,
        g.track.rail_inclination,
        g.track.rail_inclination - g.rotation,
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
    let ranges = g.table.two_point_ranges(TWO_POINT_TOL);
    summary.push_str("\n## Two-point contact\n\n");
    if ranges.is_empty() {
        summary.push_str("None in the table range.\n");
    } else {
        for (a, b) in ranges {
            summary.push_str(&format!("- y in [{:.2}, {:.2}] mm\n", a * 1e3, b * 1e3));
        }
    }

    let figs = [
        ("delta_r.svg", &delta_r, "Rolling-radius difference Δr = r_L − r_R against the lateral excursion y."),
        ("contact_angles.svg", &angles, "Track-frame contact angles of the left and right tread patches."),
        (
            "contact_points.svg",
            &profiles,
            "Left wheel and rail profiles in the centred position; for five excursions the contact point on the wheel and on the rail are marked and joined.",
        ),
        ("conicity.svg", &conicity_plot, "Equivalent conicity against the amplitude (EN 15302 integration method)."),
    ];
    let mut figures = Vec::new();
    for (name, plot, caption) in figs {
        figures.push((
            write_file(dir, name, svg(plot)?.as_bytes())?,
            caption.to_string(),
        ));
    }
    let tables = vec![
        write_file(dir, "geometry.csv", csv.render().as_bytes())?,
        write_file(dir, "conicity.csv", ccsv.render().as_bytes())?,
    ];
    write_file(dir, "summary.md", summary.as_bytes())?;
    let intro = format!("Rigid wheel/rail contact geometry of {} on {} and its equivalent conicity, written by `railcurve geometry`.", g.wheel_spec, g.rail_spec);
    write_file(
        dir,
        "index.html",
        report::index_html("railcurve geometry", &intro, &figures, &tables).as_bytes(),
    )?;
    Ok(())
}

/// `railcurve geometry`: contact table and equivalent conicity of a profile pair.
pub fn geometry(a: &GeometryArgs) -> Result<i32, CliError> {
    let g = run_geometry(a)?;
    if let Some(dir) = &a.out {
        write_geometry_report(&g, dir)?;
    }
    if a.json {
        let doc = GeometryJson {
            wheel: g.wheel_spec.to_string(),
            rail: g.rail_spec.to_string(),
            gauge_m: g.track.gauge,
            flange_back_spacing_m: g.wheelset.flange_back_spacing,
            nominal_radius_m: g.wheelset.nominal_radius,
            track_rail_inclination_rad: g.track.rail_inclination,
            rail_built_in_inclination_rad: g.track.rail_inclination - g.rotation,
            rail_rotation_applied_rad: g.rotation,
            roll_kinematics: g.kinematics,
            two_point_gap_tolerance_m: TWO_POINT_TOL,
            two_point_ranges_m: g.table.two_point_ranges(TWO_POINT_TOL),
            samples: g.table.samples().iter().map(sample_json).collect(),
            equivalent_conicity: g.conicity,
        };
        emit(&format!("{}\n", to_json(&doc)?));
    } else {
        let mut out = print_geometry(&g, a.print_step_mm);
        if let Some(dir) = &a.out {
            w!(out, "\nreport written to {}", dir.display());
        }
        emit(&out);
    }
    Ok(0)
}

// ---------------------------------------------------------------------------------------------
// creep
// ---------------------------------------------------------------------------------------------

/// `creep` arguments.
#[derive(Debug, Args)]
pub struct CreepArgs {
    /// Contact-ellipse semi-axis in the rolling direction, mm.
    #[arg(long, value_name = "MM", allow_hyphen_values = true)]
    pub a_mm: f64,
    /// Contact-ellipse semi-axis in the lateral direction, mm.
    #[arg(long, value_name = "MM", allow_hyphen_values = true)]
    pub b_mm: f64,
    /// Normal force, N (≥ 0).
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub normal_n: f64,
    /// Longitudinal creepage ξ (dimensionless).
    #[arg(long, value_name = "XI", allow_hyphen_values = true)]
    pub xi: f64,
    /// Lateral creepage η (dimensionless).
    #[arg(long, value_name = "ETA", allow_hyphen_values = true)]
    pub eta: f64,
    /// Spin creepage φ, 1/m.
    #[arg(long, value_name = "PHI", allow_hyphen_values = true)]
    pub spin_per_m: f64,
    /// Coefficient of friction μ (≥ 0).
    #[arg(long, value_name = "MU", allow_hyphen_values = true)]
    pub mu: f64,
    /// Creep law: `linear`, `she` (Shen–Hedrick–Elkins), `polach`, `fastsim`.
    #[arg(long, value_name = "LAW", default_value = "she")]
    pub law: String,
    /// Poisson's ratio ν for Kalker's coefficients, in [0, 0.5].
    #[arg(
        long,
        value_name = "NU",
        default_value_t = 0.28,
        allow_hyphen_values = true
    )]
    pub poisson: f64,
    /// Combined shear modulus G, Pa.
    #[arg(
        long,
        value_name = "PA",
        default_value_t = 8.2e10,
        allow_hyphen_values = true
    )]
    pub shear_modulus_pa: f64,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// `creep --json` document (SI).
#[derive(Debug, Serialize)]
struct CreepJson {
    law: String,
    a_m: f64,
    b_m: f64,
    normal_n: f64,
    xi: f64,
    eta: f64,
    spin_per_m: f64,
    mu: f64,
    poisson: f64,
    shear_modulus_pa: f64,
    c11: f64,
    c22: f64,
    c23: f64,
    c33: f64,
    f11_n: f64,
    f12_nm: f64,
    f22_nm2: f64,
    f33_n: f64,
    fx_n: f64,
    fy_n: f64,
    mz_nm: f64,
    work_n: f64,
    /// `√(Fx² + Fy²) / (μN)`; `null` when `μN = 0`.
    adhesion_utilisation: Option<f64>,
    /// `∂(Fx, Fy, Mz)/∂(ξ, η, φ)`, rows by force.
    jacobian: [[f64; 3]; 3],
}

fn run_creep(a: &CreepArgs) -> Result<CreepJson, CliError> {
    let am = positive("a-mm", a.a_mm, "the rolling-direction semi-axis")? * 1e-3;
    let bm = positive("b-mm", a.b_mm, "the lateral semi-axis")? * 1e-3;
    let n = non_negative("normal-n", a.normal_n, "the normal force")?;
    let xi = finite("xi", a.xi)?;
    let eta = finite("eta", a.eta)?;
    let phi = finite("spin-per-m", a.spin_per_m)?;
    let mu = non_negative("mu", a.mu, "the friction coefficient")?;
    let g = positive("shear-modulus-pa", a.shear_modulus_pa, "the shear modulus")?;
    if !(a.poisson.is_finite() && (0.0..=0.5).contains(&a.poisson)) {
        return Err(msg(format!(
            "--poisson = {}: Poisson's ratio must lie in [0, 0.5] (steel: 0.28–0.30)",
            a.poisson
        )));
    }
    let law: CreepLaw = a
        .law
        .parse()
        .map_err(|e| msg(format!("--law `{}`: {e}", a.law)))?;
    let k = kalker_coefficients(am / bm, a.poisson)
        .map_err(|e| msg(format!("--a-mm/--b-mm/--poisson: {e}")))?;
    let f = creep_coefficients(am, bm, g, a.poisson)
        .map_err(|e| msg(format!("--a-mm/--b-mm/--shear-modulus-pa: {e}")))?;
    let c = Creepages { xi, eta, phi };
    let patch = PatchInput {
        normal_force: n,
        a: am,
        b: bm,
        coefficients: f,
        friction: mu,
    };
    let out = law
        .evaluate(&c, &patch)
        .map_err(|e| msg(format!("creep law `{law}`: {e}")))?;
    let work = contact_work(
        &CreepForces {
            fx: out.fx,
            fy: out.fy,
            mz: out.mz,
        },
        &c,
    );
    let mu_n = mu * n;
    Ok(CreepJson {
        law: law.to_string(),
        a_m: am,
        b_m: bm,
        normal_n: n,
        xi,
        eta,
        spin_per_m: phi,
        mu,
        poisson: a.poisson,
        shear_modulus_pa: g,
        c11: k.c11,
        c22: k.c22,
        c23: k.c23,
        c33: k.c33,
        f11_n: f.f11,
        f12_nm: f.f12,
        f22_nm2: f.f22,
        f33_n: f.f33,
        fx_n: out.fx,
        fy_n: out.fy,
        mz_nm: out.mz,
        work_n: work,
        adhesion_utilisation: (mu_n > 0.0).then(|| out.fx.hypot(out.fy) / mu_n),
        jacobian: out.jacobian,
    })
}

/// `railcurve creep`: creep forces of one contact patch.
pub fn creep(a: &CreepArgs) -> Result<i32, CliError> {
    let r = run_creep(a)?;
    if a.json {
        emit(&format!("{}\n", to_json(&r)?));
        return Ok(0);
    }
    let mut out = String::new();
    w!(out,
        "creep: law {}, ellipse a = {:.3} mm (rolling) × b = {:.3} mm (lateral), N = {:.1} N, μ = {}, G = {:.4e} Pa, ν = {}",
        r.law,
        r.a_m * 1e3,
        r.b_m * 1e3,
        r.normal_n,
        r.mu,
        r.shear_modulus_pa,
        r.poisson
    );
    w!(
        out,
        "creepages: ξ = {:.6e}, η = {:.6e}, φ = {:.6e} 1/m\n",
        r.xi,
        r.eta,
        r.spin_per_m
    );
    w!(
        out,
        "Kalker coefficients (a/b = {:.4}): C11 = {:.4}, C22 = {:.4}, C23 = {:.4}, C33 = {:.4}",
        r.a_m / r.b_m,
        r.c11,
        r.c22,
        r.c23,
        r.c33
    );
    w!(
        out,
        "creep coefficients: f11 = {:.6e} N, f12 = {:.6e} N·m, f22 = {:.6e} N·m², f33 = {:.6e} N\n",
        r.f11_n,
        r.f12_nm,
        r.f22_nm2,
        r.f33_n
    );
    w!(
        out,
        "forces on the wheel (contact frame): Fx = {:.6e} N, Fy = {:.6e} N, Mz = {:.6e} N·m",
        r.fx_n,
        r.fy_n,
        r.mz_nm
    );
    w!(
        out,
        "contact work W = −(Fx ξ + Fy η + Mz φ) = {:.6e} N (J/m)",
        r.work_n
    );
    match r.adhesion_utilisation {
        Some(u) => w!(out, "adhesion utilisation √(Fx² + Fy²)/(μN) = {u:.6}"),
        None => w!(out, "adhesion utilisation: undefined (μN = 0)"),
    }
    emit(&out);
    Ok(0)
}

// ---------------------------------------------------------------------------------------------
// hertz
// ---------------------------------------------------------------------------------------------

/// `hertz` arguments.
#[derive(Debug, Args)]
pub struct HertzArgs {
    /// Normal force, N (≥ 0).
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub normal_n: f64,
    /// Principal curvatures `A1,A2,B1,B2` in 1/m, convex positive (concave negative):
    /// A1 wheel and A2 rail in the rolling direction (wheel: 1/rolling radius; a straight rail:
    /// 0), B1 wheel and B2 rail in the lateral plane (a rail crown of radius 0.3 m: 3.33).
    /// Relative curvatures A = (A1 + A2)/2, B = (B1 + B2)/2 must be positive.
    #[arg(long, value_name = "A1,A2,B1,B2", allow_hyphen_values = true)]
    pub curvatures: String,
    /// Young's modulus of both bodies, Pa.
    #[arg(long, value_name = "PA", default_value_t = STEEL_YOUNGS_MODULUS, allow_hyphen_values = true)]
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio of both bodies, in [0, 0.5).
    #[arg(long, value_name = "NU", default_value_t = STEEL_POISSON_RATIO, allow_hyphen_values = true)]
    pub poisson: f64,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// `hertz --json` document (SI plus mm/MPa conveniences).
#[derive(Debug, Serialize)]
struct HertzJson {
    normal_n: f64,
    curvatures_per_m: [f64; 4],
    relative_curvature_a_per_m: f64,
    relative_curvature_b_per_m: f64,
    youngs_modulus_pa: f64,
    poisson: f64,
    contact_modulus_pa: f64,
    a_m: f64,
    b_m: f64,
    a_mm: f64,
    b_mm: f64,
    approach_m: f64,
    max_pressure_pa: f64,
    max_pressure_mpa: f64,
    /// Kalker's linear creep coefficients of this ellipse with `G = E/(2(1 + ν))` (absent at
    /// zero load).
    kalker: Option<HertzKalkerJson>,
}

/// Kalker's coefficients for the Hertz ellipse (the input `creep` needs).
#[derive(Debug, Serialize)]
struct HertzKalkerJson {
    shear_modulus_pa: f64,
    c11: f64,
    c22: f64,
    c23: f64,
    c33: f64,
    f11_n: f64,
    f12_nm: f64,
    f22_nm2: f64,
    f33_n: f64,
}

fn parse_curvatures(text: &str) -> Result<[f64; 4], CliError> {
    let bad = |why: String| {
        msg(format!("--curvatures `{text}`: {why}; give four numbers A1,A2,B1,B2 in 1/m, e.g. `2.1739,0,0,3.3333` (wheel r = 0.46 m on a rail crown R = 0.3 m)"))
    };
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != 4 {
        return Err(bad(format!("{} value(s) given", parts.len())));
    }
    let mut out = [0.0; 4];
    for (o, p) in out.iter_mut().zip(&parts) {
        let v: f64 = p
            .parse()
            .map_err(|_| bad(format!("`{p}` is not a number")))?;
        if !v.is_finite() {
            return Err(bad(format!("`{p}` is not finite")));
        }
        *o = v;
    }
    Ok(out)
}

fn run_hertz(a: &HertzArgs) -> Result<HertzJson, CliError> {
    let n = non_negative("normal-n", a.normal_n, "the normal force")?;
    let c = parse_curvatures(&a.curvatures)?;
    let e = positive("youngs-modulus-pa", a.youngs_modulus_pa, "Young's modulus")?;
    if !(a.poisson.is_finite() && (0.0..0.5).contains(&a.poisson)) {
        return Err(msg(format!(
            "--poisson = {}: Poisson's ratio must lie in [0, 0.5) (steel: 0.3)",
            a.poisson
        )));
    }
    let (ca, cb) = (0.5 * (c[0] + c[1]), 0.5 * (c[2] + c[3]));
    for (name, v, parts) in [("A", ca, "A1 + A2"), ("B", cb, "B1 + B2")] {
        if v.is_nan() || v <= 0.0 {
            return Err(msg(format!(
                "--curvatures: relative curvature {name} = ({parts})/2 = {v} 1/m must be positive (a conformal or saddle contact is outside Hertz theory); check the signs (convex positive)"
            )));
        }
    }
    let material = Material::new(e, a.poisson)
        .map_err(|e| msg(format!("--youngs-modulus-pa/--poisson: {e}")))?;
    let h = hertz_solve(ca, cb, n, &material)
        .map_err(|e| msg(format!("--curvatures/--normal-n: {e}")))?;
    let g = material.shear_modulus();
    let kalker = if h.a > 0.0 && h.b > 0.0 {
        let k = kalker_coefficients(h.a / h.b, a.poisson)
            .map_err(|e| msg(format!("Kalker coefficients of the ellipse: {e}")))?;
        let f = creep_coefficients(h.a, h.b, g, a.poisson)
            .map_err(|e| msg(format!("Kalker coefficients of the ellipse: {e}")))?;
        Some(HertzKalkerJson {
            shear_modulus_pa: g,
            c11: k.c11,
            c22: k.c22,
            c23: k.c23,
            c33: k.c33,
            f11_n: f.f11,
            f12_nm: f.f12,
            f22_nm2: f.f22,
            f33_n: f.f33,
        })
    } else {
        None
    };
    Ok(HertzJson {
        normal_n: n,
        curvatures_per_m: c,
        relative_curvature_a_per_m: ca,
        relative_curvature_b_per_m: cb,
        youngs_modulus_pa: e,
        poisson: a.poisson,
        contact_modulus_pa: material.contact_modulus(),
        a_m: h.a,
        b_m: h.b,
        a_mm: h.a * 1e3,
        b_mm: h.b * 1e3,
        approach_m: h.approach,
        max_pressure_pa: h.max_pressure,
        max_pressure_mpa: h.max_pressure * 1e-6,
        kalker,
    })
}

/// `railcurve hertz`: Hertz contact ellipse from curvatures and normal force.
pub fn hertz(a: &HertzArgs) -> Result<i32, CliError> {
    let h = run_hertz(a)?;
    if a.json {
        emit(&format!("{}\n", to_json(&h)?));
        return Ok(0);
    }
    let mut out = String::new();
    w!(
        out,
        "hertz: N = {:.1} N, E = {:.4e} Pa, ν = {}, E* = E/(2(1 − ν²)) = {:.4e} Pa",
        h.normal_n,
        h.youngs_modulus_pa,
        h.poisson,
        h.contact_modulus_pa
    );
    w!(out,
        "curvatures (1/m): wheel rolling {}, rail rolling {}, wheel lateral {}, rail lateral {}; relative A = {:.6} 1/m, B = {:.6} 1/m\n",
        h.curvatures_per_m[0], h.curvatures_per_m[1], h.curvatures_per_m[2], h.curvatures_per_m[3], h.relative_curvature_a_per_m, h.relative_curvature_b_per_m
    );
    w!(
        out,
        "semi-axis a (rolling) = {:.6} mm = {:.6e} m",
        h.a_mm,
        h.a_m
    );
    w!(
        out,
        "semi-axis b (lateral) = {:.6} mm = {:.6e} m",
        h.b_mm,
        h.b_m
    );
    if h.b_m > 0.0 {
        w!(out, "axis ratio a/b = {:.6}", h.a_m / h.b_m);
    }
    w!(
        out,
        "approach δ = {:.6e} m ({:.3} µm)",
        h.approach_m,
        h.approach_m * 1e6
    );
    w!(
        out,
        "maximum pressure p0 = {:.6e} Pa ({:.1} MPa)",
        h.max_pressure_pa,
        h.max_pressure_mpa
    );
    if let Some(k) = &h.kalker {
        w!(
            out,
            "\nKalker (G = E/(2(1 + ν)) = {:.4e} Pa): C11 = {:.4}, C22 = {:.4}, C23 = {:.4}, C33 = {:.4}",
            k.shear_modulus_pa,
            k.c11,
            k.c22,
            k.c23,
            k.c33
        );
        w!(
            out,
            "creep coefficients: f11 = {:.6e} N, f12 = {:.6e} N·m, f22 = {:.6e} N·m², f33 = {:.6e} N",
            k.f11_n,
            k.f12_nm,
            k.f22_nm2,
            k.f33_n
        );
    }
    emit(&out);
    Ok(0)
}
