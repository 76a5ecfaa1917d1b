//! The wheel/rail contact mechanics on their own: the contact-geometry table and equivalent
//! conicity of a profile pair, the creep forces of one patch under a creep law, and the Hertz
//! ellipse of two curved bodies.
//!
//! * [`geometry`] builds the rigid contact table of a wheel/rail profile pair
//!   ([`ContactTable`], conventions in `railcurve_runtime::contact::geometry`) and the EN 15302
//!   equivalent conicity ([`equivalent_conicity`]) at amplitudes 1.0, 1.5, …, 7.5 mm.
//! * [`creep`] evaluates one contact patch: Kalker's coefficients `C11, C22, C23, C33` for the
//!   axis ratio `a/b` and Poisson's ratio, the creep coefficients `f33 = G a b C11`,
//!   `f11 = G a b C22`, `f12 = G (ab)^{3/2} C23`, `f22 = G (ab)² C33` (Kalker 1990, App. E; the
//!   seed's notation), and the forces of the chosen law on the wheel, `Fx`, `Fy`, `Mz`, with the
//!   contact work `W = −(Fx ξ + Fy η + Mz φ)` (N = J/m).
//! * [`hertz`] solves the Hertz problem for the principal curvatures of the two bodies:
//!   relative curvatures `A = ½(A1 + A2)` (rolling direction) and `B = ½(B1 + B2)` (lateral),
//!   semi-axes `a`, `b`, approach and maximum pressure (Johnson, *Contact Mechanics*, 1985,
//!   §4.2), with Kalker's coefficients of that ellipse for `G = E/(2(1 + ν))`.
//!
//! # Rail inclination
//!
//! [`GeometryRequest::rail_rotation`] is the rotation applied to the rail profile **as
//! given**: `atan(1/40)` for upright rail data, `0` for data that are already inclined. Built-in
//! profiles may record an inclination already contained in their coordinates (the benchmark
//! `uic60` records 1:40); the track inclination handed to [`TrackGeometry`] is therefore the
//! rotation plus the built-in value. Without a rotation the track is laid at 1:40: upright rails
//! are rotated by 1:40 and `uic60` is used as it is. (The deck key `rail_inclination` is instead
//! the absolute track inclination.)
//!
//! # Profile conventions and the gauge point
//!
//! [`GeometryRequest::import`] converts plain-text profile files as they are read (the
//! switches of `railcurve_runtime::contact::profile::convention`); the report's
//! [`GeometryReport::warnings`] say when a profile still looks as if it were in another
//! convention. [`GeometryRequest::gauge_reference`] chooses where the gauge is measured
//! ([`GaugeReference`]); [`GeometryReport::gauge`] reports where it was: the gauge point on
//! the rail profile (placed and as read), in the track frame, and the resulting rail positions.
//!
//! # Roll kinematics
//!
//! On a knife-edge rail the table uses [`RollKinematics::NoLateralShift`] (the textbook
//! linearisation, which makes a cone of conicity λ give exactly `Δr = 2λy`), as the deck contact
//! setup does; otherwise rigid roll about the wheelset centre. [`Kinematics`] overrides it.

use crate::setup::contact::{warnings_of, ProfileWarning};
use railcurve_runtime::contact::creep::{
    contact_work, CreepForces, CreepLaw, Creepages, Exact, PatchInput,
};
use railcurve_runtime::contact::geometry::{
    equivalent_conicity, ConicityOptions, ContactTable, GaugeReference, RollKinematics, Sample,
    TableOptions, TrackGeometry, WheelSample, WheelsetGeometryParams,
};
use railcurve_runtime::contact::hertz::{hertz as hertz_solve, Material};
use railcurve_runtime::contact::kalker::{creep_coefficients, kalker_coefficients};
use railcurve_runtime::contact::profile::{
    ImportOptions, PairImport, Profile, ProfileKind, ProfileSpec,
};
use serde::Serialize;

/// Which input of a contact tool was bad.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ContactToolError {
    /// A profile spec did not parse or its profile could not be built.
    #[error("`{spec}`: {message}; {fix}")]
    Profile {
        /// Which profile (`wheel` or `rail`).
        field: &'static str,
        /// The spec as given.
        spec: String,
        /// Why.
        message: String,
        /// What to give instead.
        fix: &'static str,
    },
    /// A value is out of range.
    #[error("{field} = {}: {reason}", show(*.value))]
    Invalid {
        /// Field name (SI).
        field: &'static str,
        /// Offending value.
        value: f64,
        /// What it must be.
        reason: String,
    },
    /// The rail profile could not be rotated by the requested inclination.
    #[error("rotated by {rotation:.5} rad: {message}; give a rotation of 0 if the profile is already inclined")]
    Rotation {
        /// Rotation, rad.
        rotation: f64,
        /// Why.
        message: String,
    },
    /// The contact table could not be built.
    #[error("contact geometry: {0}; check the profiles, gauge, flange-back spacing and rail inclination, or reduce the table range")]
    Geometry(String),
    /// A result came out non-finite (an overflow of extreme but finite inputs): refused.
    #[error("{what}: {quantity} = {} is not a finite number for these inputs ({inputs}); bring the inputs into their physical range", show(*.value))]
    NonFinite {
        /// Which tool.
        what: &'static str,
        /// Which quantity.
        quantity: &'static str,
        /// Its value.
        value: f64,
        /// The inputs, for the message.
        inputs: String,
    },
    /// The creep law failed.
    #[error("creep law `{law}`: {message}")]
    Law {
        /// The law.
        law: String,
        /// Why.
        message: String,
    },
}

/// Largest creepage magnitude |ξ|, |η| the creep tool accepts: 1 is a slip speed equal to the
/// rolling speed (a locked or a spinning wheel); beyond it a creepage is not a rolling-contact
/// input, and the laws' products overflow long before their saturation takes over.
pub const MAX_CREEPAGE: f64 = 1.0;

/// Largest spin creepage magnitude |φ| the creep tool accepts, 1/m. A flange contact at a 70°
/// contact angle on a 0.45 m wheel has φ = sin 70° / 0.45 m ≈ 2.1 1/m.
pub const MAX_SPIN_PER_M: f64 = 100.0;

/// Largest normal force the creep and Hertz tools accept, N (wheel loads are 1e4–1e6 N).
pub const MAX_NORMAL_N: f64 = 1e8;

/// Largest principal curvature magnitude the Hertz tool accepts, 1/m (a radius of 0.1 mm).
pub const MAX_CURVATURE_PER_M: f64 = 1e4;

/// Largest contact semi-axis the creep tool accepts, m (wheel/rail patches are millimetres).
pub const MAX_SEMI_AXIS_M: f64 = 0.1;

fn at_most(field: &'static str, v: f64, max: f64, what: &str) -> Result<f64, ContactToolError> {
    if v.abs() <= max {
        Ok(v)
    } else {
        Err(ContactToolError::Invalid {
            field,
            value: v,
            reason: format!("|{field}| ≤ {} is the physical range ({what})", show(max)),
        })
    }
}

/// The first non-finite value among `values` (name, value): a result with one is refused,
/// naming the inputs, never printed.
fn all_finite(
    what: &'static str,
    values: &[(&'static str, f64)],
    inputs: String,
) -> Result<(), ContactToolError> {
    match values.iter().find(|(_, v)| !v.is_finite()) {
        None => Ok(()),
        Some((name, v)) => Err(ContactToolError::NonFinite {
            what,
            quantity: name,
            value: *v,
            inputs,
        }),
    }
}

fn positive(field: &'static str, v: f64) -> Result<f64, ContactToolError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(ContactToolError::Invalid {
            field,
            value: v,
            reason: "must be positive and finite".into(),
        })
    }
}

/// A number for a message: plain when moderate, in exponent form when huge or tiny.
fn show(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-4..1e6).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// The standard rail inclination, 1:40, rad.
pub fn standard_inclination() -> f64 {
    (1.0_f64 / 40.0).atan()
}

/// How the roll moves the wheel profiles in a geometry table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Kinematics {
    /// No lateral shift on knife edges, rigid roll otherwise.
    #[default]
    Auto,
    /// Rigid roll about the wheelset centre.
    Rigid,
    /// The textbook linearisation (no lateral shift).
    NoLateralShift,
}

impl std::str::FromStr for Kinematics {
    type Err = String;

    /// `auto`, `rigid` or `no-lateral-shift` (`no_lateral_shift` too), any case.
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "auto" => Ok(Kinematics::Auto),
            "rigid" => Ok(Kinematics::Rigid),
            "no-lateral-shift" | "no_lateral_shift" => Ok(Kinematics::NoLateralShift),
            other => Err(format!(
                "`{other}`: expected auto, rigid or no-lateral-shift"
            )),
        }
    }
}

/// What to tabulate (SI).
#[derive(Debug, Clone, PartialEq)]
pub struct GeometryRequest {
    /// Wheel profile spec.
    pub wheel: String,
    /// Rail profile spec.
    pub rail: String,
    /// Track gauge, m.
    pub gauge_m: f64,
    /// Flange-back spacing, m.
    pub flange_back_m: f64,
    /// Rolling radius at the taping line, m.
    pub r0_m: f64,
    /// Rotation applied to the rail profile as given, rad (`None`: a 1:40 track, i.e. 1:40
    /// minus the profile's built-in inclination). See the module docs.
    pub rail_rotation: Option<f64>,
    /// Roll kinematics.
    pub kinematics: Kinematics,
    /// Largest tabulated |y|, m.
    pub y_max_m: f64,
    /// Grid step, m.
    pub step_m: f64,
    /// Import switches of plain-text profile files (default: none, railcurve's convention).
    pub import: PairImport,
    /// Where the gauge is measured (default: 14 mm below the top of the inclined rail).
    pub gauge_reference: GaugeReference,
}

impl Default for GeometryRequest {
    fn default() -> Self {
        let w = WheelsetGeometryParams::default();
        let t = TableOptions::default();
        Self {
            wheel: "s1002".into(),
            rail: "uic60".into(),
            gauge_m: TrackGeometry::default().gauge,
            flange_back_m: w.flange_back_spacing,
            r0_m: w.nominal_radius,
            rail_rotation: None,
            kinematics: Kinematics::Auto,
            y_max_m: t.y_max,
            step_m: t.step,
            import: PairImport::default(),
            gauge_reference: GaugeReference::Top,
        }
    }
}

/// Where [`geometry`] measured the gauge (SI), for a curve rail.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GaugeMeasurement {
    /// How the gauge point was chosen.
    pub reference: GaugeReference,
    /// Depth below the reference level (unused for an explicit point), m.
    pub depth_m: f64,
    /// Gauge point on the rail profile as placed (inclined), lateral, m.
    pub rail_y_m: f64,
    /// Gauge point on the rail profile as placed, vertical, m.
    pub rail_z_m: f64,
    /// Gauge point in the rail profile's own coordinates (as read, before the rotation), m.
    pub profile_y_m: f64,
    /// The same, vertical, m.
    pub profile_z_m: f64,
    /// Track-frame lateral position of the left gauge point, m (`+gauge/2`; the right one at
    /// `−gauge/2`).
    pub left_gauge_point_y_m: f64,
    /// Track-frame height of both gauge points, m (the rails' reference points at 0).
    pub gauge_point_z_m: f64,
    /// Track-frame lateral position of the left rail's reference point (profile origin), m.
    pub left_rail_reference_y_m: f64,
    /// The right rail's, m (the mirror image).
    pub right_rail_reference_y_m: f64,
}

/// Largest number of grid points of a geometry table.
pub const MAX_TABLE_POINTS: f64 = 40_000.0;

/// Equivalent conicity at one amplitude; `conicity` is `None` where the oscillation could not
/// be evaluated (`note` says why).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConicityEntry {
    /// Amplitude, m.
    pub amplitude_m: f64,
    /// Equivalent conicity.
    pub conicity: Option<f64>,
    /// Kinematic wavelength, m.
    pub wavelength_m: Option<f64>,
    /// Centre of the oscillation, m.
    pub centre_m: Option<f64>,
    /// Why there is no value.
    pub note: Option<String>,
}

/// One table sample (SI: m, rad).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GeometrySample {
    /// Lateral excursion, m.
    pub y_m: f64,
    /// Rolling-radius difference `r_L − r_R`, m.
    pub delta_r_m: f64,
    /// Left contact angle (track frame), rad.
    pub contact_angle_left_rad: f64,
    /// Right contact angle, rad.
    pub contact_angle_right_rad: f64,
    /// Wheelset roll, rad.
    pub roll_rad: f64,
    /// Rise of the wheelset centre, m.
    pub rise_m: f64,
    /// Left rolling radius, m.
    pub rolling_radius_left_m: f64,
    /// Right rolling radius, m.
    pub rolling_radius_right_m: f64,
    /// Left contact point, lateral, m.
    pub contact_y_left_m: f64,
    /// Right contact point, lateral, m.
    pub contact_y_right_m: f64,
    /// Left flange gap, m.
    pub flange_gap_left_m: Option<f64>,
    /// Right flange gap, m.
    pub flange_gap_right_m: Option<f64>,
    /// Left wheel in two-point contact.
    pub two_point_left: bool,
    /// Right wheel in two-point contact.
    pub two_point_right: bool,
    /// The contact point jumps at this sample.
    pub branch_switch: bool,
}

/// Gap at or below which a flange patch counts as in contact (two-point contact), m.
pub const TWO_POINT_TOL: f64 = 0.0;

fn two_point(w: &WheelSample) -> bool {
    w.flange.is_some_and(|f| f.gap <= TWO_POINT_TOL)
}

impl GeometrySample {
    /// The sample of a table sample.
    pub fn of(s: &Sample) -> Self {
        Self {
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
}

/// Everything [`geometry`] computes.
#[derive(Debug, Clone)]
pub struct GeometryReport {
    /// Wheel spec.
    pub wheel_spec: ProfileSpec,
    /// Rail spec.
    pub rail_spec: ProfileSpec,
    /// Wheel profile.
    pub wheel: Profile,
    /// Rail profile as placed (rotated).
    pub rail_placed: Profile,
    /// Track geometry of the table.
    pub track: TrackGeometry,
    /// Wheelset geometry of the table.
    pub wheelset: WheelsetGeometryParams,
    /// Rotation applied to the rail profile, rad.
    pub rotation: f64,
    /// Roll kinematics used.
    pub kinematics: RollKinematics,
    /// The table.
    pub table: ContactTable,
    /// Equivalent conicity at the standard amplitudes.
    pub conicity: Vec<ConicityEntry>,
    /// Import switches applied to plain-text profile files.
    pub import: PairImport,
    /// Where the gauge was measured (`None` on a knife edge, which sits under the taping line).
    pub gauge: Option<GaugeMeasurement>,
    /// Profiles that look as if they were in another convention, and switches that did not
    /// apply.
    pub warnings: Vec<ProfileWarning>,
}

/// The `geometry` document: the report as data (SI).
#[derive(Debug, Clone, Serialize)]
pub struct GeometryDocument {
    /// Wheel spec.
    pub wheel: String,
    /// Rail spec.
    pub rail: String,
    /// Gauge, m.
    pub gauge_m: f64,
    /// Flange-back spacing, m.
    pub flange_back_spacing_m: f64,
    /// Nominal radius, m.
    pub nominal_radius_m: f64,
    /// Track rail inclination, rad.
    pub track_rail_inclination_rad: f64,
    /// Inclination built into the rail profile, rad.
    pub rail_built_in_inclination_rad: f64,
    /// Rotation applied, rad.
    pub rail_rotation_applied_rad: f64,
    /// Roll kinematics.
    pub roll_kinematics: RollKinematics,
    /// Two-point gap tolerance, m.
    pub two_point_gap_tolerance_m: f64,
    /// Ranges of two-point contact, m.
    pub two_point_ranges_m: Vec<(f64, f64)>,
    /// Every sample.
    pub samples: Vec<GeometrySample>,
    /// Equivalent conicity.
    pub equivalent_conicity: Vec<ConicityEntry>,
    /// Import switches applied to plain-text profile files (`wheel_mirror_y`, ...).
    pub profile_import: Vec<&'static str>,
    /// Where the gauge was measured (absent on a knife edge).
    pub gauge: Option<GaugeMeasurement>,
    /// Warnings about the profiles (messages).
    pub warnings: Vec<String>,
}

impl GeometryReport {
    /// The inclination built into the rail profile, rad.
    pub fn built_in_inclination(&self) -> f64 {
        self.track.rail_inclination - self.rotation
    }

    /// Every sample.
    pub fn samples(&self) -> Vec<GeometrySample> {
        self.table
            .samples()
            .iter()
            .map(GeometrySample::of)
            .collect()
    }

    /// The report as one document.
    pub fn document(&self) -> GeometryDocument {
        GeometryDocument {
            wheel: self.wheel_spec.to_string(),
            rail: self.rail_spec.to_string(),
            gauge_m: self.track.gauge,
            flange_back_spacing_m: self.wheelset.flange_back_spacing,
            nominal_radius_m: self.wheelset.nominal_radius,
            track_rail_inclination_rad: self.track.rail_inclination,
            rail_built_in_inclination_rad: self.built_in_inclination(),
            rail_rotation_applied_rad: self.rotation,
            roll_kinematics: self.kinematics,
            two_point_gap_tolerance_m: TWO_POINT_TOL,
            two_point_ranges_m: self.table.two_point_ranges(TWO_POINT_TOL),
            samples: self.samples(),
            equivalent_conicity: self.conicity.clone(),
            profile_import: self.import.names(),
            gauge: self.gauge,
            warnings: self.warnings.iter().map(ToString::to_string).collect(),
        }
    }
}

/// Parse and build a profile.
pub fn profile(
    field: &'static str,
    spec_text: &str,
    kind: ProfileKind,
) -> Result<(ProfileSpec, Profile), ContactToolError> {
    profile_with(field, spec_text, kind, ImportOptions::default())
}

/// Parse and build a profile, a plain-text file converted by `import` as it is read.
pub fn profile_with(
    field: &'static str,
    spec_text: &str,
    kind: ProfileKind,
    import: ImportOptions,
) -> Result<(ProfileSpec, Profile), ContactToolError> {
    let fix = match kind {
        ProfileKind::Wheel => "use s1002, s1002-benchmark, aar-1in20, heumann, cone:0.05[:flange-clearance-mm=8] or a readable wheel profile file",
        ProfileKind::Rail => "use uic60, worn-aar, knife-edge or a readable rail profile file",
    };
    let err = |message: String| ContactToolError::Profile {
        field,
        spec: spec_text.into(),
        message,
        fix,
    };
    let spec: ProfileSpec = spec_text.parse().map_err(|e| err(format!("{e}")))?;
    let p = spec
        .build_with(kind, import)
        .map_err(|e| err(e.to_string()))?;
    Ok((spec, p))
}

/// The contact table and equivalent conicity of a profile pair (module docs).
pub fn geometry(req: &GeometryRequest) -> Result<GeometryReport, ContactToolError> {
    let gauge = positive("gauge_m", req.gauge_m)?;
    let flange_back = positive("flange_back_m", req.flange_back_m)?;
    let r0 = positive("r0_m", req.r0_m)?;
    let y_max = positive("y_max_m", req.y_max_m)?;
    let step = positive("step_m", req.step_m)?;
    if step > y_max {
        return Err(ContactToolError::Invalid {
            field: "step_m",
            value: step,
            reason: format!(
                "is larger than the table half-range {y_max} m: give a finer step (default 5e-5 m)"
            ),
        });
    }
    if y_max / step > 0.5 * MAX_TABLE_POINTS {
        return Err(ContactToolError::Invalid {
            field: "step_m",
            value: step,
            reason: format!(
                "gives more than {MAX_TABLE_POINTS} grid points over ±{y_max} m: use a coarser step"
            ),
        });
    }
    let (wheel_spec, wheel) =
        profile_with("wheel", &req.wheel, ProfileKind::Wheel, req.import.wheel)?;
    let (rail_spec, rail) = profile_with("rail", &req.rail, ProfileKind::Rail, req.import.rail)?;
    let mut warnings = warnings_of(
        "wheel",
        &wheel_spec,
        ProfileKind::Wheel,
        Some(&wheel),
        &req.import,
    );
    warnings.extend(warnings_of(
        "rail",
        &rail_spec,
        ProfileKind::Rail,
        Some(&rail),
        &req.import,
    ));
    let built_in = rail.built_in_inclination();
    let rotation = match req.rail_rotation {
        None => standard_inclination() - built_in,
        Some(r) if r.is_finite() && r.abs() <= 0.2 => r,
        Some(r) => {
            return Err(ContactToolError::Invalid {
                field: "rail_rotation",
                value: r,
                reason: "must be finite, |angle| ≤ 0.2 rad".into(),
            })
        }
    };
    let track = TrackGeometry {
        gauge,
        rail_inclination: rotation + built_in,
        gauge_reference: req.gauge_reference,
        ..TrackGeometry::default()
    };
    let wheelset = WheelsetGeometryParams {
        flange_back_spacing: flange_back,
        nominal_radius: r0,
        ..WheelsetGeometryParams::default()
    };
    let kinematics = match req.kinematics {
        Kinematics::Auto if rail.is_knife_edge() => RollKinematics::NoLateralShift,
        Kinematics::Auto | Kinematics::Rigid => RollKinematics::Rigid,
        Kinematics::NoLateralShift => RollKinematics::NoLateralShift,
    };
    let options = TableOptions {
        y_min: -y_max,
        y_max,
        step,
        kinematics,
        ..TableOptions::default()
    };
    let rail_placed = if rotation != 0.0 {
        rail.rotated(rotation)
            .map_err(|e| ContactToolError::Rotation {
                rotation,
                message: e.to_string(),
            })?
    } else {
        rail.clone()
    };
    let table = ContactTable::build(&wheel, &rail, &track, &wheelset, &options)
        .map_err(|e| ContactToolError::Geometry(e.to_string()))?;
    let conicity = ConicityOptions::default()
        .amplitudes
        .iter()
        .map(|&amp| {
            let opts = ConicityOptions {
                amplitudes: vec![amp],
                ..ConicityOptions::default()
            };
            let none = |note: String| ConicityEntry {
                amplitude_m: amp,
                conicity: None,
                wavelength_m: None,
                centre_m: None,
                note: Some(note),
            };
            match equivalent_conicity(&table, &opts) {
                Ok(p) => match p.first() {
                    Some(p) => ConicityEntry {
                        amplitude_m: amp,
                        conicity: Some(p.conicity),
                        wavelength_m: Some(p.wavelength),
                        centre_m: Some(p.centre),
                        note: None,
                    },
                    None => none("no result".into()),
                },
                Err(e) => none(e.to_string()),
            }
        })
        .collect();
    let gauge = table.gauge_point().map(|g| {
        let (s, c) = rotation.sin_cos();
        GaugeMeasurement {
            reference: track.gauge_reference,
            depth_m: track.gauge_depth,
            rail_y_m: g.rail_y,
            rail_z_m: g.rail_z,
            profile_y_m: g.rail_y * c - g.rail_z * s,
            profile_z_m: g.rail_y * s + g.rail_z * c,
            left_gauge_point_y_m: 0.5 * track.gauge,
            gauge_point_z_m: g.rail_z,
            left_rail_reference_y_m: table.left_rail_reference(),
            right_rail_reference_y_m: -table.left_rail_reference(),
        }
    });
    Ok(GeometryReport {
        wheel_spec,
        rail_spec,
        wheel,
        rail_placed,
        track,
        wheelset,
        rotation,
        kinematics,
        table,
        conicity,
        import: req.import,
        gauge,
        warnings,
    })
}

/// The exact law's grid from `NX,NY` (elements in the rolling direction, then across; `N` alone
/// is `N,N`), checked against the exact law's limits. The message says what to give.
pub fn parse_exact_grid(text: &str) -> Result<Exact, String> {
    let fix = "give NX,NY, e.g. 16,16 (the default) or 24,24 for a finer reference";
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let n = |p: &str| {
        p.parse::<usize>()
            .map_err(|_| format!("`{p}` is not a whole number of elements; {fix}"))
    };
    let grid = match parts.as_slice() {
        [k] => Exact {
            nx: n(k)?,
            ny: n(k)?,
        },
        [x, y] => Exact {
            nx: n(x)?,
            ny: n(y)?,
        },
        _ => return Err(format!("{} values given; {fix}", parts.len())),
    };
    if grid.validate().is_err() {
        return Err(format!(
            "{} × {} elements: the exact law needs at least 2 × 2 and at most {} elements; {fix}",
            grid.nx,
            grid.ny,
            railcurve_runtime::contact::creep::exact::MAX_ELEMENTS
        ));
    }
    Ok(grid)
}

/// Poisson's ratio of [`creep`] when none is given (wheel and rail steel).
pub const CREEP_DEFAULT_POISSON: f64 = 0.28;
/// Combined shear modulus of [`creep`] when none is given, Pa (wheel and rail steel).
pub const CREEP_DEFAULT_SHEAR_MODULUS: f64 = 8.2e10;

/// One patch for [`creep`] (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CreepRequest {
    /// Semi-axis in the rolling direction, m.
    pub a_m: f64,
    /// Semi-axis in the lateral direction, m.
    pub b_m: f64,
    /// Normal force, N (≥ 0).
    pub normal_n: f64,
    /// Longitudinal creepage.
    pub xi: f64,
    /// Lateral creepage.
    pub eta: f64,
    /// Spin creepage, 1/m.
    pub spin_per_m: f64,
    /// Coefficient of friction (≥ 0).
    pub mu: f64,
    /// Creep law.
    pub law: CreepLaw,
    /// Poisson's ratio, [0, 0.5].
    pub poisson: f64,
    /// Combined shear modulus, Pa.
    pub shear_modulus_pa: f64,
}

/// The creep forces of one patch (SI).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CreepReport {
    /// Creep law.
    pub law: String,
    /// The exact law's grid `[nx, ny]` (elements in the rolling direction, across); absent for
    /// the other laws.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub exact_grid: Option<[usize; 2]>,
    /// Semi-axis (rolling), m.
    pub a_m: f64,
    /// Semi-axis (lateral), m.
    pub b_m: f64,
    /// Normal force, N.
    pub normal_n: f64,
    /// Longitudinal creepage.
    pub xi: f64,
    /// Lateral creepage.
    pub eta: f64,
    /// Spin creepage, 1/m.
    pub spin_per_m: f64,
    /// Friction coefficient.
    pub mu: f64,
    /// Poisson's ratio.
    pub poisson: f64,
    /// Shear modulus, Pa.
    pub shear_modulus_pa: f64,
    /// Kalker's C11 (longitudinal).
    pub c11: f64,
    /// Kalker's C22 (lateral).
    pub c22: f64,
    /// Kalker's C23 (lateral/spin).
    pub c23: f64,
    /// Kalker's C33 (spin).
    pub c33: f64,
    /// Lateral creep coefficient f11 (seed notation), N.
    pub f11_n: f64,
    /// Lateral/spin coefficient f12, N·m.
    pub f12_nm: f64,
    /// Spin coefficient f22, N·m².
    pub f22_nm2: f64,
    /// Longitudinal coefficient f33, N.
    pub f33_n: f64,
    /// Longitudinal creep force on the wheel, N.
    pub fx_n: f64,
    /// Lateral creep force, N.
    pub fy_n: f64,
    /// Spin moment, N·m.
    pub mz_nm: f64,
    /// Contact work, N (J/m).
    pub work_n: f64,
    /// `√(Fx² + Fy²) / (μN)`; `None` when `μN = 0`.
    pub adhesion_utilisation: Option<f64>,
    /// `∂(Fx, Fy, Mz)/∂(ξ, η, φ)`, rows by force.
    pub jacobian: [[f64; 3]; 3],
    /// What the figures rest on beyond the theory's range (an axis ratio outside Kalker's
    /// table); empty when nothing is extrapolated.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
}

/// Axis ratios `a/b` farther than this factor from 1 are refused (`1/100 … 100`): Kalker's
/// slender-ellipse asymptote, which continues his table beyond `0.1 … 10`, is not meant that far.
pub const MAX_AXIS_RATIO: f64 = 100.0;

/// The warning (or the refusal, past [`MAX_AXIS_RATIO`]) of an axis ratio outside Kalker's
/// table (`0.1 ≤ a/b ≤ 10`).
pub fn axis_ratio_warnings(a_over_b: f64) -> Result<Vec<String>, String> {
    let g = a_over_b.min(1.0 / a_over_b);
    if !(g.is_finite() && g >= 1.0 / MAX_AXIS_RATIO) {
        return Err(format!(
            "the axis ratio a/b = {a_over_b:.4e} is beyond 1/{MAX_AXIS_RATIO}…{MAX_AXIS_RATIO}: no creep theory railcurve has covers so slender a patch; check --a-mm and --b-mm"
        ));
    }
    if g < railcurve_runtime::contact::kalker::G_MIN {
        return Ok(vec![format!(
            "a/b = {a_over_b:.4} is outside Kalker's table (0.1 ≤ a/b ≤ 10): the coefficients come from Kalker's slender-ellipse asymptote blended into the table's last node (an extrapolation, not tabulated theory)"
        )]);
    }
    Ok(Vec::new())
}

/// Creep forces of one patch under a creep law (module docs).
pub fn creep(req: &CreepRequest) -> Result<CreepReport, ContactToolError> {
    let am = positive("a_m", req.a_m)?;
    let bm = positive("b_m", req.b_m)?;
    let nonneg = |field, v: f64| {
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err(ContactToolError::Invalid {
                field,
                value: v,
                reason: "must be zero or positive and finite".into(),
            })
        }
    };
    let finite = |field, v: f64| {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(ContactToolError::Invalid {
                field,
                value: v,
                reason: "must be finite".into(),
            })
        }
    };
    let n = at_most(
        "normal_n",
        nonneg("normal_n", req.normal_n)?,
        MAX_NORMAL_N,
        "wheel loads are 1e4–1e6 N",
    )?;
    at_most(
        "a_m",
        am,
        MAX_SEMI_AXIS_M,
        "contact patches are millimetres",
    )?;
    at_most(
        "b_m",
        bm,
        MAX_SEMI_AXIS_M,
        "contact patches are millimetres",
    )?;
    let sliding = "1 is a slip speed equal to the rolling speed";
    let (xi, eta, phi) = (
        at_most("xi", finite("xi", req.xi)?, MAX_CREEPAGE, sliding)?,
        at_most("eta", finite("eta", req.eta)?, MAX_CREEPAGE, sliding)?,
        at_most(
            "spin_per_m",
            finite("spin_per_m", req.spin_per_m)?,
            MAX_SPIN_PER_M,
            "a flange contact spins at about 2 1/m",
        )?,
    );
    let mu = nonneg("mu", req.mu)?;
    let g = positive("shear_modulus_pa", req.shear_modulus_pa)?;
    if !(req.poisson.is_finite() && (0.0..=0.5).contains(&req.poisson)) {
        return Err(ContactToolError::Invalid {
            field: "poisson",
            value: req.poisson,
            reason: "Poisson's ratio must lie in [0, 0.5] (steel: 0.28–0.30)".into(),
        });
    }
    let invalid = |e: String| ContactToolError::Invalid {
        field: "a_m/b_m",
        value: am / bm,
        reason: e,
    };
    let warnings = axis_ratio_warnings(am / bm).map_err(invalid)?;
    let k = kalker_coefficients(am / bm, req.poisson).map_err(|e| invalid(e.to_string()))?;
    let f = creep_coefficients(am, bm, g, req.poisson).map_err(|e| invalid(e.to_string()))?;
    let c = Creepages { xi, eta, phi };
    let patch = PatchInput {
        normal_force: n,
        a: am,
        b: bm,
        coefficients: f,
        friction: mu,
        poisson_ratio: req.poisson,
    };
    let out = req
        .law
        .evaluate(&c, &patch)
        .map_err(|e| ContactToolError::Law {
            law: req.law.to_string(),
            message: e.to_string(),
        })?;
    let work = contact_work(
        &CreepForces {
            fx: out.fx,
            fy: out.fy,
            mz: out.mz,
        },
        &c,
    );
    let mu_n = mu * n;
    let mut values = vec![
        ("f11", f.f11),
        ("f12", f.f12),
        ("f22", f.f22),
        ("f33", f.f33),
        ("Fx", out.fx),
        ("Fy", out.fy),
        ("Mz", out.mz),
        ("W", work),
    ];
    values.extend(out.jacobian.iter().flatten().map(|&v| ("∂F/∂creepage", v)));
    all_finite(
        "creep",
        &values,
        format!(
            "a = {} m, b = {} m, N = {} N, ξ = {}, η = {}, φ = {} 1/m, μ = {}, G = {} Pa",
            show(am),
            show(bm),
            show(n),
            show(xi),
            show(eta),
            show(phi),
            show(mu),
            show(g)
        ),
    )?;
    Ok(CreepReport {
        law: req.law.to_string(),
        exact_grid: match req.law {
            CreepLaw::Exact(e) => Some([e.nx, e.ny]),
            _ => None,
        },
        a_m: am,
        b_m: bm,
        normal_n: n,
        xi,
        eta,
        spin_per_m: phi,
        mu,
        poisson: req.poisson,
        shear_modulus_pa: g,
        c11: k.c11,
        c22: k.c22,
        c23: k.c23,
        c33: k.c33,
        f11_n: f.f11,
        f12_nm: f.f12,
        f22_nm2: f.f22,
        f33_n: f.f33,
        // `+ 0.0` turns a negative zero into zero (a zero force has no sign).
        fx_n: out.fx + 0.0,
        fy_n: out.fy + 0.0,
        mz_nm: out.mz + 0.0,
        work_n: work + 0.0,
        adhesion_utilisation: (mu_n > 0.0).then(|| out.fx.hypot(out.fy) / mu_n),
        jacobian: out.jacobian,
        warnings,
    })
}

/// A Hertz problem (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HertzRequest {
    /// Normal force, N (≥ 0).
    pub normal_n: f64,
    /// Principal curvatures `A1, A2, B1, B2`, 1/m, convex positive: A1 wheel and A2 rail in the
    /// rolling direction, B1 wheel and B2 rail in the lateral plane.
    pub curvatures: [f64; 4],
    /// Young's modulus of both bodies, Pa.
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio of both bodies, [0, 0.5).
    pub poisson: f64,
}

/// Kalker's coefficients of a Hertz ellipse.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HertzKalker {
    /// `G = E/(2(1 + ν))`, Pa.
    pub shear_modulus_pa: f64,
    /// C11.
    pub c11: f64,
    /// C22.
    pub c22: f64,
    /// C23.
    pub c23: f64,
    /// C33.
    pub c33: f64,
    /// f11, N.
    pub f11_n: f64,
    /// f12, N·m.
    pub f12_nm: f64,
    /// f22, N·m².
    pub f22_nm2: f64,
    /// f33, N.
    pub f33_n: f64,
}

/// The Hertz ellipse (SI, with mm and MPa conveniences).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HertzReport {
    /// Normal force, N.
    pub normal_n: f64,
    /// Curvatures, 1/m.
    pub curvatures_per_m: [f64; 4],
    /// Relative curvature A, 1/m.
    pub relative_curvature_a_per_m: f64,
    /// Relative curvature B, 1/m.
    pub relative_curvature_b_per_m: f64,
    /// Young's modulus, Pa.
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio.
    pub poisson: f64,
    /// `E* = E/(2(1 − ν²))`, Pa.
    pub contact_modulus_pa: f64,
    /// Semi-axis (rolling), m.
    pub a_m: f64,
    /// Semi-axis (lateral), m.
    pub b_m: f64,
    /// Semi-axis (rolling), mm.
    pub a_mm: f64,
    /// Semi-axis (lateral), mm.
    pub b_mm: f64,
    /// Approach, m.
    pub approach_m: f64,
    /// Maximum pressure, Pa.
    pub max_pressure_pa: f64,
    /// Maximum pressure, MPa.
    pub max_pressure_mpa: f64,
    /// Kalker's coefficients (absent at zero load).
    pub kalker: Option<HertzKalker>,
}

/// The Hertz ellipse of two bodies (module docs).
pub fn hertz(req: &HertzRequest) -> Result<HertzReport, ContactToolError> {
    if !(req.normal_n.is_finite() && req.normal_n >= 0.0) {
        return Err(ContactToolError::Invalid {
            field: "normal_n",
            value: req.normal_n,
            reason: "must be zero or positive and finite".into(),
        });
    }
    at_most(
        "normal_n",
        req.normal_n,
        MAX_NORMAL_N,
        "wheel loads are 1e4–1e6 N",
    )?;
    if let Some(&c) = req.curvatures.iter().find(|c| !c.is_finite()) {
        return Err(ContactToolError::Invalid {
            field: "curvatures",
            value: c,
            reason: "must be finite".into(),
        });
    }
    if let Some(&c) = req
        .curvatures
        .iter()
        .find(|c| c.abs() > MAX_CURVATURE_PER_M)
    {
        return Err(ContactToolError::Invalid {
            field: "curvatures",
            value: c,
            reason: format!(
                "|curvature| ≤ {MAX_CURVATURE_PER_M:e} 1/m is the physical range (a radius of 0.1 mm)"
            ),
        });
    }
    let e = positive("youngs_modulus_pa", req.youngs_modulus_pa)?;
    if !(req.poisson.is_finite() && (0.0..0.5).contains(&req.poisson)) {
        return Err(ContactToolError::Invalid {
            field: "poisson",
            value: req.poisson,
            reason: "Poisson's ratio must lie in [0, 0.5) (steel: 0.3)".into(),
        });
    }
    let c = req.curvatures;
    let (ca, cb) = (0.5 * (c[0] + c[1]), 0.5 * (c[2] + c[3]));
    for (field, v, parts) in [("A", ca, "A1 + A2"), ("B", cb, "B1 + B2")] {
        if v.is_nan() || v <= 0.0 {
            return Err(ContactToolError::Invalid {
                field: "curvatures",
                value: v,
                reason: format!("relative curvature {field} = ({parts})/2 must be positive (a conformal or saddle contact is outside Hertz theory); check the signs (convex positive)"),
            });
        }
    }
    let material = Material::new(e, req.poisson).map_err(|err| ContactToolError::Invalid {
        field: "youngs_modulus_pa/poisson",
        value: e,
        reason: err.to_string(),
    })?;
    let h =
        hertz_solve(ca, cb, req.normal_n, &material).map_err(|err| ContactToolError::Invalid {
            field: "curvatures/normal_n",
            value: req.normal_n,
            reason: err.to_string(),
        })?;
    let g = material.shear_modulus();
    let kalker = if h.a > 0.0 && h.b > 0.0 {
        let invalid = |err: String| ContactToolError::Invalid {
            field: "curvatures",
            value: h.a / h.b,
            reason: format!("Kalker coefficients of the ellipse: {err}"),
        };
        let k = kalker_coefficients(h.a / h.b, req.poisson).map_err(|e| invalid(e.to_string()))?;
        let f = creep_coefficients(h.a, h.b, g, req.poisson).map_err(|e| invalid(e.to_string()))?;
        Some(HertzKalker {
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
    let mut values = vec![
        ("a", h.a),
        ("b", h.b),
        ("approach", h.approach),
        ("p0", h.max_pressure),
    ];
    if let Some(k) = &kalker {
        values.extend([
            ("f11", k.f11_n),
            ("f12", k.f12_nm),
            ("f22", k.f22_nm2),
            ("f33", k.f33_n),
        ]);
    }
    all_finite(
        "hertz",
        &values,
        format!(
            "N = {} N, curvatures {:?} 1/m, E = {e} Pa, ν = {}",
            req.normal_n, c, req.poisson
        ),
    )?;
    Ok(HertzReport {
        normal_n: req.normal_n,
        curvatures_per_m: c,
        relative_curvature_a_per_m: ca,
        relative_curvature_b_per_m: cb,
        youngs_modulus_pa: e,
        poisson: req.poisson,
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

/// Points of a profile curve, `(y, z)` in m, sampled on at most `n` points (for plots).
pub fn profile_curve(p: &Profile, n: usize) -> Vec<(f64, f64)> {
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
