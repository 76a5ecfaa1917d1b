//! The exact (non-Hertzian) contact patches of a real wheel/rail profile pair at one lateral
//! wheelset position: the library behind `railcurve patch`.
//!
//! The contact-geometry table of the pair is built as by [`contact_tools::geometry`] (same
//! profile specifications, track and wheelset parameters, roll kinematics); the undeformed gap
//! of every candidate patch is taken from the profile splines along the patch normal and the
//! normal problem of all patches of a wheel is solved in one quadratic program with one
//! vertical approach (`railcurve_runtime::contact::exact::gap`). The report holds, per wheel
//! and per patch, the grid, the element gaps and pressures, the normal force and its vertical
//! and lateral parts, the peak pressure, the contact area and Hertz's ellipse at the same
//! point for comparison. All quantities are SI, with the unit in the field name.

use crate::contact_tools::{self, ContactToolError, GeometryRequest};
use railcurve_runtime::contact::block::PatchKind;
use railcurve_runtime::contact::creep::Side;
use railcurve_runtime::contact::exact::gap::{
    solve_wheel, GapError, PatchSettings, PatchStatistics, ProfilePair, WheelPatches,
};
use railcurve_runtime::contact::exact::{ExactError, Grid};
use railcurve_runtime::contact::hertz::Material;
use serde::Serialize;

/// Which wheels to solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Wheels {
    /// Both wheels.
    #[default]
    Both,
    /// The left wheel only.
    Left,
    /// The right wheel only.
    Right,
}

impl std::str::FromStr for Wheels {
    type Err = String;

    /// `both`, `left` or `right`, any case.
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "both" => Ok(Wheels::Both),
            "left" => Ok(Wheels::Left),
            "right" => Ok(Wheels::Right),
            other => Err(format!("`{other}`: expected left, right or both")),
        }
    }
}

/// What to solve (SI).
#[derive(Debug, Clone, PartialEq)]
pub struct PatchRequest {
    /// Profile pair, track and wheelset, table range (the `geometry` request).
    pub geometry: GeometryRequest,
    /// Lateral wheelset displacement, m (positive to the left).
    pub y_m: f64,
    /// Which wheels.
    pub wheels: Wheels,
    /// Vertical load on each wheel, N.
    pub load_n: f64,
    /// Elements per loaded patch, `(nx, ny)`.
    pub grid: (usize, usize),
    /// Both bodies' material.
    pub material: Material,
}

impl Default for PatchRequest {
    fn default() -> Self {
        let s = PatchSettings::default();
        Self {
            geometry: GeometryRequest::default(),
            y_m: 0.0,
            wheels: Wheels::Both,
            load_n: DEFAULT_WHEEL_LOAD_N,
            grid: (s.nx, s.ny),
            material: Material::default(),
        }
    }
}

/// Vertical wheel load when none is given, N (a 12 t axle).
pub const DEFAULT_WHEEL_LOAD_N: f64 = 60e3;

/// Why [`patch`] gave no report.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PatchError {
    /// Bad profiles or geometry parameters.
    #[error(transparent)]
    Tool(#[from] ContactToolError),
    /// A request field is out of range; `field` names it.
    #[error("{field}: {message}")]
    Invalid {
        /// The request field (`y_m`, `grid`, `load_n`, `material`, `profiles`).
        field: &'static str,
        /// Why, and the fix.
        message: String,
    },
    /// The quadratic program was not solved: a solver outcome, not bad input.
    #[error("the normal-contact quadratic program of the {side:?} wheel was not solved: {status}")]
    NotSolved {
        /// Which wheel.
        side: Side,
        /// The solver's status in words.
        status: String,
    },
}

/// The grid of a patch, in the patch's tangent plane (`x` rolling, `s` across toward the field
/// side).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PatchGrid {
    /// Elements along `x`.
    pub nx: usize,
    /// Elements along `s`.
    pub ns: usize,
    /// Centre of the first element, m.
    pub x0_m: f64,
    /// Centre of the first element, m.
    pub s0_m: f64,
    /// Element length, m.
    pub dx_m: f64,
    /// Element width, m.
    pub ds_m: f64,
}

impl From<Grid> for PatchGrid {
    fn from(g: Grid) -> Self {
        Self {
            nx: g.nx,
            ns: g.ny,
            x0_m: g.x0,
            s0_m: g.y0,
            dx_m: g.dx,
            ds_m: g.dy,
        }
    }
}

/// Hertz's ellipse at a patch's contact point and normal force.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HertzAtPatch {
    /// Relative curvature `A = cos δ_w / 2r`, 1/m.
    pub a_curvature_per_m: f64,
    /// Relative curvature `B = h″(0)/2` of the sampled gap, 1/m.
    pub b_curvature_per_m: f64,
    /// Semi-axis along `x`, m.
    pub a_m: f64,
    /// Semi-axis along `s`, m.
    pub b_m: f64,
    /// Peak pressure, Pa.
    pub max_pressure_pa: f64,
}

/// One loaded patch.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PatchEntry {
    /// Tread or flange.
    pub kind: PatchKind,
    /// Contact angle (track frame, positive toward the track centre), rad.
    pub contact_angle_rad: f64,
    /// Lateral position of the contact point relative to the wheelset centre, m.
    pub contact_y_m: f64,
    /// Wheel radius at the contact point, m.
    pub rolling_radius_m: f64,
    /// Rigid normal gap at the contact point, m (negative: penetration).
    pub rigid_gap_m: f64,
    /// Normal force, N.
    pub normal_force_n: f64,
    /// Its vertical component, N.
    pub vertical_force_n: f64,
    /// Its lateral component, N (positive toward the track centre).
    pub lateral_force_n: f64,
    /// Rigid normal displacement of the wheel at the patch, `δ_z cos γ`, m.
    pub approach_m: f64,
    /// Elastic compression at the contact point, approach less the rigid gap, m.
    pub compression_m: f64,
    /// Peak pressure, Pa.
    pub max_pressure_pa: f64,
    /// Contact area, m².
    pub area_m2: f64,
    /// Extent of the loaded elements along `x` and `s`, m (centre to centre plus one element).
    pub extent_m: (f64, f64),
    /// `true` if pressure reaches the grid's edge (the area may be cut off).
    pub edge_loaded: bool,
    /// Hertz at the same point, where the lateral curvature is positive.
    pub hertz: Option<HertzAtPatch>,
    /// The grid.
    pub grid: PatchGrid,
    /// Undeformed gap per element, m (row-major, `k = j nx + i`, `i` along `x`).
    pub gap_m: Vec<f64>,
    /// Pressure per element, Pa (same order).
    pub pressure_pa: Vec<f64>,
}

/// A candidate patch that carries no load.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SeparatedEntry {
    /// Tread or flange.
    pub kind: PatchKind,
    /// Contact angle, rad.
    pub contact_angle_rad: f64,
    /// Lateral position, m.
    pub contact_y_m: f64,
    /// Rigid normal gap, m.
    pub rigid_gap_m: f64,
}

/// One wheel's patches.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WheelEntry {
    /// Which wheel.
    pub side: Side,
    /// Vertical load, N.
    pub vertical_load_n: f64,
    /// Vertical approach of the wheel, m.
    pub vertical_approach_m: f64,
    /// Loaded patches, tread first.
    pub patches: Vec<PatchEntry>,
    /// Candidates without load.
    pub separated: Vec<SeparatedEntry>,
    /// Work done.
    pub statistics: PatchStatistics,
}

/// The report of [`patch`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PatchReport {
    /// Wheel profile, as given.
    pub wheel: String,
    /// Rail profile, as given.
    pub rail: String,
    /// Lateral displacement, m.
    pub y_m: f64,
    /// Wheelset roll from the table, rad.
    pub roll_rad: f64,
    /// Rotation applied to the rail profile, rad.
    pub rail_rotation_rad: f64,
    /// Young's modulus, Pa.
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio.
    pub poisson: f64,
    /// The wheels.
    pub wheels: Vec<WheelEntry>,
}

fn entry(w: &WheelPatches) -> WheelEntry {
    WheelEntry {
        side: w.side,
        vertical_load_n: w.vertical_load_n,
        vertical_approach_m: w.vertical_approach_m,
        patches: w
            .patches
            .iter()
            .map(|p| {
                let g = p.normal.grid;
                let pmax = p.normal.max_pressure();
                let (mut ex, mut es) = (
                    (f64::INFINITY, f64::NEG_INFINITY),
                    (f64::INFINITY, f64::NEG_INFINITY),
                );
                for (k, v) in p.normal.pressure.iter().enumerate() {
                    if *v > 1e-6 * pmax {
                        let (x, s) = g.centre(k);
                        ex = (ex.0.min(x), ex.1.max(x));
                        es = (es.0.min(s), es.1.max(s));
                    }
                }
                PatchEntry {
                    kind: p.gap.kind,
                    contact_angle_rad: p.gap.contact_angle,
                    contact_y_m: p.gap.contact_y,
                    rolling_radius_m: p.gap.rolling_radius,
                    rigid_gap_m: p.gap.min_gap,
                    normal_force_n: p.normal.load_n,
                    vertical_force_n: p.vertical_n,
                    lateral_force_n: p.lateral_n,
                    approach_m: p.normal.approach_m,
                    compression_m: p.normal.approach_m - p.gap.min_gap,
                    max_pressure_pa: pmax,
                    area_m2: p.area_m2,
                    extent_m: (ex.1 - ex.0 + g.dx, es.1 - es.0 + g.dy),
                    edge_loaded: p.edge_loaded,
                    hertz: p.hertz.map(|h| HertzAtPatch {
                        a_curvature_per_m: h.a_curvature,
                        b_curvature_per_m: h.b_curvature,
                        a_m: h.a_m,
                        b_m: h.b_m,
                        max_pressure_pa: h.max_pressure_pa,
                    }),
                    grid: g.into(),
                    gap_m: p.element_gap.clone(),
                    pressure_pa: p.normal.pressure.clone(),
                }
            })
            .collect(),
        separated: w
            .separated
            .iter()
            .map(|s| SeparatedEntry {
                kind: s.kind,
                contact_angle_rad: s.contact_angle,
                contact_y_m: s.contact_y,
                rigid_gap_m: s.min_gap,
            })
            .collect(),
        statistics: w.statistics,
    }
}

/// Solve the exact normal contact of the requested wheels (module docs).
///
/// Errors: bad profiles or geometry ([`PatchError::Tool`]), a request field out of range
/// ([`PatchError::Invalid`], naming it), and a quadratic program that was not solved
/// ([`PatchError::NotSolved`]).
pub fn patch(req: &PatchRequest) -> Result<PatchReport, PatchError> {
    let invalid = |field, message: String| PatchError::Invalid { field, message };
    if !(req.load_n.is_finite() && req.load_n > 0.0) {
        return Err(invalid(
            "load_n",
            format!(
                "{} N: the vertical wheel load must be positive and finite",
                req.load_n
            ),
        ));
    }
    if !req.y_m.is_finite() {
        return Err(invalid("y_m", format!("{}: must be finite", req.y_m)));
    }
    if req.y_m.abs() > req.geometry.y_max_m {
        return Err(invalid(
            "y_m",
            format!(
                "{} m lies outside the contact table's ±{} m: give a larger table range",
                req.y_m, req.geometry.y_max_m
            ),
        ));
    }
    let settings = PatchSettings {
        nx: req.grid.0,
        ny: req.grid.1,
        material: req.material,
        ..PatchSettings::default()
    };
    settings.validate().map_err(|e| match e {
        GapError::Grid { .. } => invalid("grid", e.to_string()),
        _ => invalid("material", e.to_string()),
    })?;
    let g = contact_tools::geometry(&req.geometry)?;
    // `geometry` parsed them already; a second parse cannot fail differently.
    let (_, wheel) = contact_tools::profile(
        "wheel",
        &req.geometry.wheel,
        railcurve_runtime::contact::profile::ProfileKind::Wheel,
    )?;
    let (_, rail) = contact_tools::profile(
        "rail",
        &req.geometry.rail,
        railcurve_runtime::contact::profile::ProfileKind::Rail,
    )?;
    let pair = ProfilePair::new(&wheel, &rail, &g.table, g.kinematics)
        .map_err(|e| invalid("profiles", e.to_string()))?;
    let sides: &[Side] = match req.wheels {
        Wheels::Both => &[Side::Left, Side::Right],
        Wheels::Left => &[Side::Left],
        Wheels::Right => &[Side::Right],
    };
    let mut wheels = Vec::new();
    let mut roll = 0.0;
    for &side in sides {
        let w = solve_wheel(&pair, req.y_m, side, req.load_n, &settings).map_err(|e| match e {
            GapError::Exact(ExactError::NotSolved { status }) => PatchError::NotSolved {
                side,
                status: status_words(&status),
            },
            GapError::OutOfTable { .. } => invalid("y_m", e.to_string()),
            GapError::Grid { .. } => invalid("grid", e.to_string()),
            GapError::Argument { what: "load", .. } => invalid("load_n", e.to_string()),
            GapError::NoContact { .. } => invalid("y_m", e.to_string()),
            _ => invalid("profiles", e.to_string()),
        })?;
        roll = w.roll;
        wheels.push(entry(&w));
    }
    Ok(PatchReport {
        wheel: req.geometry.wheel.clone(),
        rail: req.geometry.rail.clone(),
        y_m: req.y_m,
        roll_rad: roll,
        rail_rotation_rad: g.rotation,
        youngs_modulus_pa: req.material.youngs_modulus,
        poisson: req.material.poisson_ratio,
        wheels,
    })
}

/// clarabel's status names in words.
fn status_words(status: &str) -> String {
    let words = match status {
        "MaxIterations" => "the iteration limit was reached",
        "MaxTime" => "the time limit was reached",
        "PrimalInfeasible" => "the problem is infeasible",
        "DualInfeasible" => "the problem is unbounded",
        "NumericalError" => "a numerical error stopped the solver",
        "InsufficientProgress" => "the solver made insufficient progress",
        _ => "the solver stopped",
    };
    format!("{words} (clarabel status {status})")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The cone on a knife edge through the library: both wheels, one patch each, each carrying
    /// the vertical load, symmetric at y = 0 (the right wheel mirrors the left to 1e-9 in
    /// normal force and 1e-6 in peak pressure); bad fields are named.
    #[test]
    fn cone_on_knife_edge_both_wheels() {
        let req = PatchRequest {
            geometry: GeometryRequest {
                wheel: "cone:0.05".into(),
                rail: "knife-edge".into(),
                ..GeometryRequest::default()
            },
            grid: (15, 15),
            ..PatchRequest::default()
        };
        let r = patch(&req).unwrap();
        assert_eq!(r.wheels.len(), 2);
        let (l, rt) = (&r.wheels[0].patches[0], &r.wheels[1].patches[0]);
        assert!((l.vertical_force_n - 60e3).abs() < 1e-6);
        assert!((l.normal_force_n - rt.normal_force_n).abs() < 1e-9 * l.normal_force_n);
        assert!((l.max_pressure_pa / rt.max_pressure_pa - 1.0).abs() < 1e-6);
        let bad = |f: &dyn Fn(&mut PatchRequest)| {
            let mut q = req.clone();
            f(&mut q);
            match patch(&q) {
                Err(PatchError::Invalid { field, .. }) => field,
                other => panic!("{other:?}"),
            }
        };
        assert_eq!(bad(&|q| q.y_m = 0.02), "y_m");
        assert_eq!(bad(&|q| q.grid = (100, 100)), "grid");
        assert_eq!(bad(&|q| q.load_n = 0.0), "load_n");
    }
}
