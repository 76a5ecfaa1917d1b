//! The wheel/rail contact external block: fixed input and output layout shared with the
//! compiler's `contact` construct (`railcurve-codegen` keeps a copy; a workspace test checks that
//! the two agree).
//!
//! Inputs (all SI, track frame of the wheelset, see the crate-level conventions):
//!
//! | # | name | meaning |
//! |---|------|---------|
//! | 0 | `y` | wheelset lateral displacement from the track centreline, m |
//! | 1 | `yaw` | wheelset yaw relative to the radial direction (angle of attack), rad |
//! | 2 | `y_dot` | lateral velocity, m/s |
//! | 3 | `yaw_dot` | yaw rate relative to the track frame, rad/s |
//! | 4 | `rail_left_y` | lateral displacement of the left rail head, m |
//! | 5 | `rail_right_y` | lateral displacement of the right rail head, m |
//! | 6 | `rail_left_y_dot` | its rate, m/s |
//! | 7 | `rail_right_y_dot` | its rate, m/s |
//! | 8 | `speed` | vehicle speed V, m/s |
//! | 9 | `curvature` | track curvature κ at the wheelset, 1/m |
//! | 10 | `load_left` | vertical load Q_L carried by the left wheel, N |
//! | 11 | `load_right` | vertical load Q_R carried by the right wheel, N |
//! | 12 | `spin_rate` | wheelset spin perturbation (rate above V/r0), rad/s |
//!
//! Outputs:
//!
//! | # | name | meaning |
//! |---|------|---------|
//! | 0 | `force_y` | lateral force of the rails on the wheelset (creep + normal), N |
//! | 1 | `moment_z` | yaw moment of the rails on the wheelset, N·m |
//! | 2 | `moment_spin` | moment about the axle from the longitudinal creep forces, N·m |
//! | 3 | `rail_left_force_y` | lateral force of the wheel on the left rail, N |
//! | 4 | `rail_right_force_y` | lateral force of the wheel on the right rail, N |
//! | 5 | `roll` | wheelset roll angle from rigid contact geometry, rad |
//! | 6 | `rise` | vertical rise of the wheelset centre from rigid contact geometry, m |

//!
//! ## The model ([`WheelRailBlock`])
//!
//! For each wheel `i` (side sign `s_L = +1`, `s_R = −1`) the rigid contact geometry
//! ([`GeometrySource`], normally a [`ContactTable`]) is evaluated at the wheel's excursion
//! relative to its own rail, `y − y_rail,i`, giving the tread patch and, in two-point contact, a
//! flange patch: rolling radius `r`, contact angle `γ` (positive toward the track centre),
//! contact-point lateral position `l` and lateral profile curvatures, with `d/dy`.
//!
//! * **Normal forces.** The flange patch, where its normal gap is negative (penetration
//!   `δ = −gap`), carries the elastic force `N_f` of the Hertzian spring `N = K_H δ^{3/2}`
//!   ([`hertz::penetration_stiffness`] at the flange curvatures), optionally in series with a
//!   linear rail contact stiffness ([`WheelRailOptions::rail_contact_stiffness`]). The tread
//!   carries the rest of the vertical wheel load: `N_t cos γ_t + N_f cos γ_f = Q_i` (the vertical
//!   components of the creep forces are neglected). If the flange alone would carry more than
//!   `Q_i` the tread unloads (`N_t = 0`, reported as `lifted`: incipient flange climb).
//! * **Contact ellipses** by Hertz for each patch, with relative curvatures
//!   `A = cos γ/(2r)` (the wheel's normal curvature in the rolling direction, Meusnier; straight
//!   rail) and `B = (κ_wheel + κ_rail)/2` from the lateral profile curvatures. **Creep
//!   coefficients** by Kalker ([`kalker::creep_coefficients`]) times
//!   [`WheelRailOptions::kalker_factor`], or fixed per wheel for the tread patches
//!   ([`WheelRailOptions::fixed_coefficients`]).
//! * **Creepages** per patch ([`creep::creepages`]), **creep forces** by the selected
//!   [`CreepLaw`], with friction `μ` (tread) and `μ_f` (flange).
//! * **Resultants on the wheelset** (forces of the rails on the wheels, track frame):
//!
//! ```text
//!   force_y   = Σ_patches [ F'y cos γ − s_i N sin γ ]          (the N term: see below)
//!   moment_z  = Σ_patches [ −l Fx + M'z cos γ ]
//!   moment_spin = Σ_patches [ −r Fx ]                         (about the axle, +y)
//!   rail_i_force_y = −Σ_{patches of wheel i} [ F'y cos γ − s_i N sin γ ]
//! ```
//!
//!   The lateral components `−s_i N sin γ` of the tread normal forces are the gravitational
//!   stiffness; [`WheelRailOptions::gravitational_stiffness`] = `false` drops them (flange normal
//!   forces are always kept). [`WheelRailOptions::spin`] = `false` sets the spin creepage and the
//!   spin moments `M'z` to zero. With both off, linear creep and a coned wheelset on knife-edge
//!   rails the outputs are the textbook forces `Fy = −2 f11 (ẏ/V − ψ)`,
//!   `Mz = −2 f33 l0 (l0 ψ̇/V + λ y/r0 − l0 κ)` (tested).
//! * **Roll and rise** from the geometry. If the two rails are displaced differently, each
//!   wheel uses its own relative excursion and roll and rise are the mean of the two
//!   evaluations (exact when the rails move together).
//!
//! ## Derivatives
//!
//! The whole chain is evaluated generically: with `f64` when no Jacobian is requested and with
//! forward-mode [`Dual`] numbers over the 13 inputs otherwise, so the Jacobian is exact (to
//! rounding) wherever the model is smooth. The geometry's `d/dy` enter through the chain rule.
//! The contact table does not report the slopes of the lateral profile curvatures, so
//! [`GeometrySource::lateral_curvature_slopes`] obtains them by differencing the table (only on
//! the Jacobian path); that one term is accurate to ~1e-6 relative rather than to rounding.
//!
//! A caller that reads only some Jacobian columns ([`ExternalBlock::eval_columns`]: generated
//! code asks for the inputs that depend on the unknowns it differentiates by) gets them from
//! duals over just those inputs (5 or 8 slots instead of 13), bit-identical to the full
//! Jacobian's columns.
//!
//! **Reuse of identical evaluations.** Each thread keeps its last Jacobian evaluation (the
//! outputs and the columns computed) with the geometry (a strong reference, so that its address
//! cannot be reused by another table), the options and the inputs' bits. An evaluation with the
//! same geometry, options, inputs and columns returns that copy, bit for bit what it would
//! compute. It pays when the blocks of one model evaluation see the same state: on tangent
//! track the wheelsets of a symmetric vehicle sit centred with equal loads and spin rates, so
//! every linearisation of a critical-speed search, root locus or eigen analysis evaluates one
//! wheelset's contact and reuses it for the others. A miss costs the comparison and a copy of
//! about 800 bytes.
//!
//! Units: SI throughout. References: Nagurka (1983) ch. 2; Kalker (1990); Johnson (1985).

use crate::contact::creep::dual::{Dual, Real};
use crate::contact::creep::{
    self, contact_work, CreepLaw, Creepages, PatchInput, PatchPoint, Side, WearIndices,
    WheelsetMotion,
};
use crate::contact::geometry::{ContactTable, PatchGeometry, WheelsetContact};
use crate::contact::hertz::{self, Material};
use crate::contact::kalker::{self, CreepCoefficients};
use crate::external::{BlockError, ExternalBlock};
use std::sync::Arc;

/// Input names, in order.
pub const INPUTS: [&str; 13] = [
    "y",
    "yaw",
    "y_dot",
    "yaw_dot",
    "rail_left_y",
    "rail_right_y",
    "rail_left_y_dot",
    "rail_right_y_dot",
    "speed",
    "curvature",
    "load_left",
    "load_right",
    "spin_rate",
];

/// Output names, in order.
pub const OUTPUTS: [&str; 7] = [
    "force_y",
    "moment_z",
    "moment_spin",
    "rail_left_force_y",
    "rail_right_force_y",
    "roll",
    "rise",
];

/// Block kind name used in [`crate::ExternalSlot::kind`].
pub const KIND: &str = "wheel_rail";

/// Input indices (positions in [`INPUTS`]).
pub mod input {
    /// `y`.
    pub const Y: usize = 0;
    /// `yaw`.
    pub const YAW: usize = 1;
    /// `y_dot`.
    pub const Y_DOT: usize = 2;
    /// `yaw_dot`.
    pub const YAW_DOT: usize = 3;
    /// `rail_left_y`.
    pub const RAIL_LEFT_Y: usize = 4;
    /// `rail_right_y`.
    pub const RAIL_RIGHT_Y: usize = 5;
    /// `rail_left_y_dot`.
    pub const RAIL_LEFT_Y_DOT: usize = 6;
    /// `rail_right_y_dot`.
    pub const RAIL_RIGHT_Y_DOT: usize = 7;
    /// `speed`.
    pub const SPEED: usize = 8;
    /// `curvature`.
    pub const CURVATURE: usize = 9;
    /// `load_left`.
    pub const LOAD_LEFT: usize = 10;
    /// `load_right`.
    pub const LOAD_RIGHT: usize = 11;
    /// `spin_rate`.
    pub const SPIN_RATE: usize = 12;
}

/// Output indices (positions in [`OUTPUTS`]).
pub mod output {
    /// `force_y`.
    pub const FORCE_Y: usize = 0;
    /// `moment_z`.
    pub const MOMENT_Z: usize = 1;
    /// `moment_spin`.
    pub const MOMENT_SPIN: usize = 2;
    /// `rail_left_force_y`.
    pub const RAIL_LEFT_FORCE_Y: usize = 3;
    /// `rail_right_force_y`.
    pub const RAIL_RIGHT_FORCE_Y: usize = 4;
    /// `roll`.
    pub const ROLL: usize = 5;
    /// `rise`.
    pub const RISE: usize = 6;
}

const N_IN: usize = 13;
const N_OUT: usize = 7;

/// A rigid contact geometry as a function of the wheelset's lateral excursion relative to the
/// rails (conventions of [`crate::contact::geometry`]).
pub trait GeometrySource: Send + Sync {
    /// Geometry and its `y`-derivatives at excursion `y` (m).
    fn evaluate(&self, y: f64) -> Result<WheelsetContact, BlockError>;
    /// Nominal rolling radius `r0` (m) that defines the spin reference `V/r0`.
    fn nominal_radius(&self) -> f64;
    /// `d(κ_wheel + κ_rail)/dy` of the lateral profile curvatures at excursion `y`, indexed
    /// `[wheel (left, right)][patch (tread, flange)]` (0 where there is no patch). Used only for
    /// the Jacobian. The default differences [`Self::evaluate`] at `y ± 1e-7 m` (one-sided at the
    /// ends of the range), which is accurate to ~1e-6 relative for a cubic-Hermite table with
    /// cells of 0.1 mm; sources that know the slopes should override it.
    fn lateral_curvature_slopes(&self, y: f64) -> Result<[[f64; 2]; 2], BlockError> {
        const H: f64 = 1e-7;
        let (lo, hi, span) = match (self.evaluate(y - H), self.evaluate(y + H)) {
            (Ok(a), Ok(b)) => (a, b, 2.0 * H),
            (Err(_), Ok(b)) => (self.evaluate(y)?, b, H),
            (Ok(a), Err(_)) => (a, self.evaluate(y)?, H),
            (Err(e), Err(_)) => return Err(e),
        };
        let sum = |p: &PatchGeometry| p.wheel_lateral_curvature + p.rail_lateral_curvature;
        let wheel = |l: &crate::contact::geometry::WheelGeometry,
                     h: &crate::contact::geometry::WheelGeometry| {
            let flange = match (&l.flange, &h.flange) {
                (Some(a), Some(b)) => (sum(b) - sum(a)) / span,
                _ => 0.0,
            };
            [(sum(&h.tread) - sum(&l.tread)) / span, flange]
        };
        Ok([wheel(&lo.left, &hi.left), wheel(&lo.right, &hi.right)])
    }
}

impl GeometrySource for ContactTable {
    fn evaluate(&self, y: f64) -> Result<WheelsetContact, BlockError> {
        ContactTable::evaluate(self, y)
    }
    fn nominal_radius(&self) -> f64 {
        self.wheelset().nominal_radius
    }
}

/// The textbook geometry: coned wheels (conicity `λ`) on knife-edge (point) rails, with an
/// optional flange modelled as a plane flank.
///
/// Tread: `r_L = r0 + λy`, `r_R = r0 − λy`, `γ = atan λ` on both wheels, contact points fixed
/// under the rails at `l = ±l0`; roll `λy/l0`, rise 0 (second order neglected). The rail head's
/// crown radius gives the lateral curvature (the cone's is zero). Flange (when set): on the left
/// wheel for `y > c − 2 mm` (right: `y < −(c − 2 mm)`) a patch at `l = ±l0`, radius
/// `r0 + Δr_f`, angle `γ_f`, with normal gap `(c − |y|) sin γ_f`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConeOnKnifeEdge {
    /// Nominal rolling radius `r0`, m.
    pub nominal_radius: f64,
    /// Half the lateral distance between the contact points `l0`, m.
    pub half_spacing: f64,
    /// Conicity `λ`.
    pub conicity: f64,
    /// Lateral radius of the rail head at the contact point, m.
    pub rail_crown_radius: f64,
    /// Optional flange: `(clearance c (m), flank angle γ_f (rad), radius increment Δr_f (m))`.
    pub flange: Option<(f64, f64, f64)>,
}

impl GeometrySource for ConeOnKnifeEdge {
    fn evaluate(&self, y: f64) -> Result<WheelsetContact, BlockError> {
        if !y.is_finite() {
            return Err(BlockError::NotFinite {
                block: "cone_on_knife_edge".into(),
                input: "y",
                value: y,
            });
        }
        let (r0, l0, lam) = (self.nominal_radius, self.half_spacing, self.conicity);
        let kr = 1.0 / self.rail_crown_radius;
        let tread = |s: f64| PatchGeometry {
            rolling_radius: r0 + s * lam * y,
            contact_angle: lam.atan(),
            contact_y: s * l0,
            gap: 0.0,
            wheel_lateral_curvature: 0.0,
            rail_lateral_curvature: kr,
            d_rolling_radius: s * lam,
            d_contact_angle: 0.0,
            d_contact_y: 0.0,
            d_gap: 0.0,
        };
        let flange = |s: f64| {
            self.flange.and_then(|(c, gf, dr)| {
                (s * y > c - 2e-3).then(|| PatchGeometry {
                    rolling_radius: r0 + dr,
                    contact_angle: gf,
                    contact_y: s * l0,
                    gap: (c - s * y) * gf.sin(),
                    wheel_lateral_curvature: 0.0,
                    rail_lateral_curvature: kr,
                    d_rolling_radius: 0.0,
                    d_contact_angle: 0.0,
                    d_contact_y: 0.0,
                    d_gap: -s * gf.sin(),
                })
            })
        };
        use crate::contact::geometry::WheelGeometry;
        Ok(WheelsetContact {
            roll: lam * y / l0,
            d_roll: lam / l0,
            rise: 0.0,
            d_rise: 0.0,
            left: WheelGeometry {
                tread: tread(1.0),
                flange: flange(1.0),
            },
            right: WheelGeometry {
                tread: tread(-1.0),
                flange: flange(-1.0),
            },
        })
    }
    fn nominal_radius(&self) -> f64 {
        self.nominal_radius
    }
    fn lateral_curvature_slopes(&self, _y: f64) -> Result<[[f64; 2]; 2], BlockError> {
        Ok([[0.0; 2]; 2])
    }
}

/// Options of the wheel/rail block. Defaults: SHE law, `μ = 0.5` on tread and flange, full
/// Kalker coefficients, gravitational stiffness and spin on, steel (`E = 210 GPa`, `ν = 0.3`,
/// `G = E/(2(1 + ν))`), rigid rail support.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WheelRailOptions {
    /// Creep-force law.
    pub creep_law: CreepLaw,
    /// Tread coefficient of friction `μ`.
    pub friction: f64,
    /// Flange coefficient of friction `μ_f` (`None`: same as the tread).
    pub flange_friction: Option<f64>,
    /// Factor on Kalker's coefficients (the seed's "fraction of Kalker"), `> 0`.
    pub kalker_factor: f64,
    /// Fixed tread creep coefficients `[left, right]` (N, N·m, N·m²) overriding Hertz/Kalker
    /// (the factor is then not applied); flange patches keep Hertz/Kalker.
    pub fixed_coefficients: Option<[CreepCoefficients<f64>; 2]>,
    /// Include the lateral components of the tread normal forces.
    pub gravitational_stiffness: bool,
    /// Include spin creepage and spin moments.
    pub spin: bool,
    /// Elastic constants (`E`, `ν`) of wheel and rail.
    pub material: Material,
    /// Shear modulus `G` (Pa) for Kalker's coefficients; `None`: `E/(2(1 + ν))`.
    pub shear_modulus: Option<f64>,
    /// Stiffness (N/m) of the rail support along the flange contact normal, in series with the
    /// flange's Hertzian spring (lateral rail and fastening compliance); `None`: rigid rail.
    pub rail_contact_stiffness: Option<f64>,
}

impl Default for WheelRailOptions {
    fn default() -> Self {
        Self {
            creep_law: CreepLaw::ShenHedrickElkins,
            friction: 0.5,
            flange_friction: None,
            kalker_factor: 1.0,
            fixed_coefficients: None,
            gravitational_stiffness: true,
            spin: true,
            material: Material::default(),
            shear_modulus: None,
            rail_contact_stiffness: None,
        }
    }
}

/// A rejected [`WheelRailOptions`] field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("wheel/rail option `{option}` = {value}: {reason}")]
pub struct OptionError {
    /// Option name.
    pub option: &'static str,
    /// Offending value.
    pub value: f64,
    /// Why it is rejected.
    pub reason: &'static str,
}

impl WheelRailOptions {
    /// Check every field.
    pub fn validate(&self) -> Result<(), OptionError> {
        let nonneg = |option, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(OptionError {
                    option,
                    value: v,
                    reason: "must be non-negative and finite",
                })
            }
        };
        let pos = |option, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(OptionError {
                    option,
                    value: v,
                    reason: "must be positive and finite",
                })
            }
        };
        nonneg("friction", self.friction)?;
        if let Some(m) = self.flange_friction {
            nonneg("flange_friction", m)?;
        }
        pos("kalker_factor", self.kalker_factor)?;
        if let Some(f) = &self.fixed_coefficients {
            for c in f {
                nonneg("fixed_coefficients.f11", c.f11)?;
                nonneg("fixed_coefficients.f12", c.f12)?;
                nonneg("fixed_coefficients.f22", c.f22)?;
                nonneg("fixed_coefficients.f33", c.f33)?;
            }
        }
        self.material.validate().map_err(|_| OptionError {
            option: "material",
            value: self.material.poisson_ratio,
            reason: "needs E > 0 and 0 ≤ ν < 0.5",
        })?;
        if let Some(g) = self.shear_modulus {
            pos("shear_modulus", g)?;
        }
        if let Some(k) = self.rail_contact_stiffness {
            pos("rail_contact_stiffness", k)?;
        }
        if let CreepLaw::Polach(p) = self.creep_law {
            pos("polach.k_a", p.k_a)?;
            pos("polach.k_s", p.k_s)?;
        }
        if let CreepLaw::Exact(e) = self.creep_law {
            e.validate().map_err(|_| OptionError {
                option: "exact grid",
                value: (e.nx * e.ny) as f64,
                reason: "at least 2 × 2 and at most 2,500 elements",
            })?;
        }
        if let CreepLaw::Fastsim(f) = self.creep_law {
            if !(2..=creep::fastsim::MAX_GRID).contains(&f.nx)
                || !(1..=creep::fastsim::MAX_GRID).contains(&f.ny)
            {
                return Err(OptionError {
                    option: "fastsim grid",
                    value: (f.nx.min(f.ny)) as f64,
                    reason: "nx in 2..=400, ny in 1..=400",
                });
            }
        }
        Ok(())
    }
    fn shear(&self) -> f64 {
        self.shear_modulus
            .unwrap_or_else(|| self.material.shear_modulus())
    }
}

/// Which patch of a wheel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PatchKind {
    /// The supporting tread patch.
    Tread,
    /// The flange patch of two-point contact.
    Flange,
}

/// Diagnostic state of one contact patch (see [`WheelRailBlock::evaluate_patches`]).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PatchReport {
    /// Wheel.
    pub side: Side,
    /// Patch.
    pub patch: PatchKind,
    /// Normal force, N.
    pub normal_force: f64,
    /// Longitudinal creep force on the wheel, N.
    pub fx: f64,
    /// Lateral creep force on the wheel in the contact plane, N.
    pub fy: f64,
    /// Spin moment on the wheel about the contact normal, N·m.
    pub mz: f64,
    /// Creepages (spin in 1/m).
    pub creepages: Creepages<f64>,
    /// Contact work `W`, N (J/m).
    pub work: f64,
    /// Semi-axis in the rolling direction, m.
    pub a: f64,
    /// Lateral semi-axis, m.
    pub b: f64,
    /// Contact angle, rad.
    pub contact_angle: f64,
    /// Lateral force of this patch on the rail (track frame), N.
    pub rail_force_y: f64,
    /// `true` if the tread is unloaded because the flange carries the whole wheel load.
    pub lifted: bool,
}

/// Per-wheel summary.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WheelReport {
    /// Wheel.
    pub side: Side,
    /// Vertical load `Q`, N.
    pub vertical_load: f64,
    /// Lateral force of the wheel on its rail `L`, N.
    pub lateral_force: f64,
    /// `L/V = lateral_force / vertical_load` (derailment quotient, signed).
    pub l_over_v: f64,
    /// Wear indices (the seed's Table 2.1).
    pub wear: WearIndices,
}

/// Everything [`WheelRailBlock::evaluate_patches`] reports.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ContactReport {
    /// The patches in contact (tread first, then flange, left wheel first).
    pub patches: Vec<PatchReport>,
    /// Left and right wheel summaries.
    pub wheels: [WheelReport; 2],
    /// The seven block outputs.
    pub outputs: [f64; 7],
}

/// The wheel/rail external block; see the module docs.
pub struct WheelRailBlock {
    name: String,
    geometry: Arc<dyn GeometrySource>,
    options: WheelRailOptions,
}

impl std::fmt::Debug for WheelRailBlock {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WheelRailBlock")
            .field("name", &self.name)
            .field("options", &self.options)
            .finish()
    }
}

fn failed(block: &str, e: impl std::fmt::Display) -> BlockError {
    BlockError::Failed {
        block: block.to_string(),
        reason: e.to_string(),
    }
}

/// A geometry quantity `q(y_rel)` with slope `dq`, as a function of the input-dependent `y_rel`.
fn lift<T: Real>(y_rel: T, q: f64, dq: f64) -> T {
    (y_rel - y_rel.val()) * dq + q
}

struct PatchState<T> {
    report: PatchReport,
    force_y: T,
    moment_z: T,
    moment_spin: T,
}

impl WheelRailBlock {
    /// A block named `name` (e.g. `wheel_rail[lead]`) on `geometry` with `options`.
    pub fn new(
        name: impl Into<String>,
        geometry: Arc<dyn GeometrySource>,
        options: WheelRailOptions,
    ) -> Result<Self, OptionError> {
        options.validate()?;
        let r0 = geometry.nominal_radius();
        if !(r0.is_finite() && r0 > 0.0) {
            return Err(OptionError {
                option: "nominal_radius",
                value: r0,
                reason: "must be positive",
            });
        }
        Ok(Self {
            name: name.into(),
            geometry,
            options,
        })
    }

    /// The options.
    pub fn options(&self) -> &WheelRailOptions {
        &self.options
    }

    fn check_inputs(&self, x: &[f64]) -> Result<(), BlockError> {
        if x.len() != N_IN {
            return Err(failed(
                &self.name,
                format!("expected {N_IN} inputs, got {}", x.len()),
            ));
        }
        for (k, &v) in x.iter().enumerate() {
            if !v.is_finite() {
                return Err(BlockError::NotFinite {
                    block: self.name.clone(),
                    input: INPUTS[k],
                    value: v,
                });
            }
        }
        if x[input::SPEED] <= 0.0 {
            return Err(BlockError::OutOfRange {
                block: self.name.clone(),
                input: "speed",
                value: x[input::SPEED],
                min: f64::MIN_POSITIVE,
                max: f64::INFINITY,
            });
        }
        for (k, side) in [(input::LOAD_LEFT, "left"), (input::LOAD_RIGHT, "right")] {
            if x[k] < 0.0 {
                return Err(BlockError::WheelUnloaded {
                    block: self.name.clone(),
                    side,
                    load: x[k],
                });
            }
        }
        Ok(())
    }

    /// One patch: Hertz, coefficients, creepages, law, resultants.
    #[allow(clippy::too_many_arguments)]
    fn patch<T: Real>(
        &self,
        side: Side,
        kind: PatchKind,
        g: &PatchGeometry,
        y_rel: T,
        normal: T,
        motion: &WheelsetMotion<T>,
        fixed: Option<&CreepCoefficients<f64>>,
        lifted: bool,
        b_slope: f64,
        unit: Option<&hertz::HertzContact<T>>,
    ) -> Result<PatchState<T>, BlockError> {
        let o = &self.options;
        let s = side.sign();
        let r = lift(y_rel, g.rolling_radius, g.d_rolling_radius);
        let gamma = lift(y_rel, g.contact_angle, g.d_contact_angle);
        let l = lift(y_rel, g.contact_y, g.d_contact_y);
        let (cg, sg) = (gamma.cos(), gamma.sin());
        let mut c = creep::creepages(
            motion,
            &PatchPoint {
                side,
                rolling_radius: r,
                contact_angle: gamma,
                contact_y: l,
            },
        )
        .map_err(|e| failed(&self.name, e))?;
        if !o.spin {
            c.phi = T::cst(0.0);
        }
        let normal_y = if kind == PatchKind::Flange || o.gravitational_stiffness {
            -(normal * sg) * s
        } else {
            T::cst(0.0)
        };
        let zero = T::cst(0.0);
        let (mut fx, mut fy, mut mz, mut a, mut b) = (zero, zero, zero, zero, zero);
        if normal.val() > 0.0 {
            let a_curv = cg / (r * 2.0);
            let b_curv = lift(
                y_rel,
                0.5 * (g.wheel_lateral_curvature + g.rail_lateral_curvature),
                0.5 * b_slope,
            );
            // The semi-axes grow as `∛N` at fixed curvatures: a patch whose ellipse at unit
            // load is known (the flange's, from its stiffness) scales it.
            (a, b) = match unit {
                Some(u) => {
                    let c = normal.cbrt();
                    (u.a * c, u.b * c)
                }
                None => {
                    let h = hertz::hertz(a_curv, b_curv, normal, &o.material)
                        .map_err(|e| failed(&self.name, format!("{side:?} {kind:?} patch: {e}")))?;
                    (h.a, h.b)
                }
            };
            let coefficients = match fixed {
                Some(f) => CreepCoefficients::constant(f),
                None => kalker::creep_coefficients(a, b, o.shear(), o.material.poisson_ratio)
                    .map_err(|e| failed(&self.name, e))?
                    .scaled(o.kalker_factor),
            };
            let friction = match kind {
                PatchKind::Tread => o.friction,
                PatchKind::Flange => o.flange_friction.unwrap_or(o.friction),
            };
            let f = o
                .creep_law
                .forces(
                    &c,
                    &PatchInput {
                        normal_force: normal,
                        a,
                        b,
                        coefficients,
                        friction,
                        poisson_ratio: o.material.poisson_ratio,
                    },
                )
                .map_err(|e| failed(&self.name, e))?;
            fx = f.fx;
            fy = f.fy;
            mz = if o.spin { f.mz } else { zero };
        }
        let force_y = fy * cg + normal_y;
        let cv = Creepages {
            xi: c.xi.val(),
            eta: c.eta.val(),
            phi: c.phi.val(),
        };
        let fv = creep::CreepForces {
            fx: fx.val(),
            fy: fy.val(),
            mz: mz.val(),
        };
        Ok(PatchState {
            report: PatchReport {
                side,
                patch: kind,
                normal_force: normal.val(),
                fx: fv.fx,
                fy: fv.fy,
                mz: fv.mz,
                creepages: cv,
                work: contact_work(&fv, &cv),
                a: a.val(),
                b: b.val(),
                contact_angle: gamma.val(),
                rail_force_y: -force_y.val(),
                lifted,
            },
            force_y,
            moment_z: -(l * fx) + mz * cg,
            moment_spin: -(r * fx),
        })
    }

    /// The generic evaluation: outputs, and the patch states when `reports` is given.
    fn compute<T: Real>(
        &self,
        x: &[T; N_IN],
        mut reports: Option<&mut Vec<PatchReport>>,
    ) -> Result<[T; N_OUT], BlockError> {
        let o = &self.options;
        let r0 = self.geometry.nominal_radius();
        let mut out = [T::cst(0.0); N_OUT];
        let y_rel = [
            x[input::Y] - x[input::RAIL_LEFT_Y],
            x[input::Y] - x[input::RAIL_RIGHT_Y],
        ];
        let geo_l = self.geometry.evaluate(y_rel[0].val())?;
        let same = y_rel[1].val() == y_rel[0].val();
        let geo_r = if same {
            geo_l
        } else {
            self.geometry.evaluate(y_rel[1].val())?
        };
        // Curvature slopes are needed only for derivatives; one evaluation serves both wheels
        // when they share the excursion (rails not displaced relative to each other).
        let mut slopes_l = None;
        if T::has_derivatives() {
            slopes_l = Some(self.geometry.lateral_curvature_slopes(y_rel[0].val())?);
        }
        for (w, (side, geo)) in [(Side::Left, &geo_l), (Side::Right, &geo_r)]
            .into_iter()
            .enumerate()
        {
            let yr = y_rel[w];
            let wheel = if w == 0 { &geo.left } else { &geo.right };
            let slopes = match slopes_l {
                Some(sl) if w == 0 || same => sl[w],
                Some(_) => self.geometry.lateral_curvature_slopes(yr.val())?[w],
                None => [0.0; 2],
            };
            let (rail_rate, load) = if w == 0 {
                (x[input::RAIL_LEFT_Y_DOT], x[input::LOAD_LEFT])
            } else {
                (x[input::RAIL_RIGHT_Y_DOT], x[input::LOAD_RIGHT])
            };
            let motion = WheelsetMotion {
                y_dot: x[input::Y_DOT],
                rail_y_dot: rail_rate,
                yaw: x[input::YAW],
                yaw_rate: x[input::YAW_DOT],
                speed: x[input::SPEED],
                curvature: x[input::CURVATURE],
                spin_rate: x[input::SPIN_RATE],
                nominal_radius: r0,
            };
            // Flange normal force from the penetration.
            let mut flange = None;
            if let Some(fg) = wheel.flange.as_ref().filter(|f| f.gap < 0.0) {
                let pen = -lift(yr, fg.gap, fg.d_gap);
                let r_f = lift(yr, fg.rolling_radius, fg.d_rolling_radius);
                let g_f = lift(yr, fg.contact_angle, fg.d_contact_angle);
                let a_curv = g_f.cos() / (r_f * 2.0);
                let b_curv = lift(
                    yr,
                    0.5 * (fg.wheel_lateral_curvature + fg.rail_lateral_curvature),
                    0.5 * slopes[1],
                );
                // The ellipse at unit load gives the penetration stiffness
                // (`hertz::penetration_stiffness`, `δ₁^{−3/2}`) and, scaled by `∛N`, the
                // patch's ellipse (the same curvatures): one Hertz solution per flange.
                let unit = hertz::hertz(a_curv, b_curv, T::cst(1.0), &o.material)
                    .map_err(|e| failed(&self.name, format!("{side:?} flange patch: {e}")))?;
                let kh = (unit.approach * unit.approach.sqrt()).recip();
                let n_f = hertz::series_normal_force(kh, o.rail_contact_stiffness, pen)
                    .map_err(|e| failed(&self.name, e))?;
                flange = Some((fg, n_f, g_f, unit));
            }
            let tg = &wheel.tread;
            let gamma_t = lift(yr, tg.contact_angle, tg.d_contact_angle);
            let mut carried = load;
            if let Some((_, n_f, g_f, _)) = &flange {
                carried = carried - *n_f * g_f.cos();
            }
            let lifted = carried.val() < 0.0;
            let n_t = if lifted {
                T::cst(0.0)
            } else {
                carried / gamma_t.cos()
            };
            let fixed = o.fixed_coefficients.as_ref().map(|f| &f[w]);
            let tread = self.patch(
                side,
                PatchKind::Tread,
                tg,
                yr,
                n_t,
                &motion,
                fixed,
                lifted,
                slopes[0],
                None,
            )?;
            let flange = match flange {
                Some((fg, n_f, _, unit)) => Some(self.patch(
                    side,
                    PatchKind::Flange,
                    fg,
                    yr,
                    n_f,
                    &motion,
                    None,
                    false,
                    slopes[1],
                    Some(&unit),
                )?),
                None => None,
            };
            for st in std::iter::once(tread).chain(flange) {
                out[output::FORCE_Y] = out[output::FORCE_Y] + st.force_y;
                out[output::MOMENT_Z] = out[output::MOMENT_Z] + st.moment_z;
                out[output::MOMENT_SPIN] = out[output::MOMENT_SPIN] + st.moment_spin;
                let rail = if w == 0 {
                    output::RAIL_LEFT_FORCE_Y
                } else {
                    output::RAIL_RIGHT_FORCE_Y
                };
                out[rail] = out[rail] - st.force_y;
                if let Some(r) = reports.as_deref_mut() {
                    r.push(st.report);
                }
            }
        }
        let roll = (lift(y_rel[0], geo_l.roll, geo_l.d_roll)
            + lift(y_rel[1], geo_r.roll, geo_r.d_roll))
            * 0.5;
        let rise = (lift(y_rel[0], geo_l.rise, geo_l.d_rise)
            + lift(y_rel[1], geo_r.rise, geo_r.d_rise))
            * 0.5;
        out[output::ROLL] = roll;
        out[output::RISE] = rise;
        Ok(out)
    }

    /// Outputs without derivatives: the fast path (all-`f64`), convenient to benchmark.
    pub fn outputs(&self, x: &[f64; N_IN]) -> Result<[f64; N_OUT], BlockError> {
        self.check_inputs(x)?;
        self.compute(x, None)
    }

    /// Outputs and the exact Jacobian `∂y_k/∂x_j` (forward mode), row-major 7 × 13.
    pub fn outputs_with_jacobian(
        &self,
        x: &[f64; N_IN],
    ) -> Result<([f64; N_OUT], [[f64; N_IN]; N_OUT]), BlockError> {
        self.check_inputs(x)?;
        self.full_jacobian(x)
    }

    /// Outputs and the whole Jacobian, inputs already checked.
    fn full_jacobian(
        &self,
        x: &[f64; N_IN],
    ) -> Result<([f64; N_OUT], [[f64; N_IN]; N_OUT]), BlockError> {
        let xd: [Dual<N_IN>; N_IN] = std::array::from_fn(|k| Dual::var(x[k], k));
        let yd = self.compute(&xd, None)?;
        Ok((yd.map(|d| d.v), yd.map(|d| d.d)))
    }

    /// Outputs and the Jacobian columns `cols` (input indices, at most `K` of them, each once)
    /// by forward mode with `K` derivative slots instead of [`N_IN`]; the other columns are
    /// zero. Each derivative component is computed by the same operations as in
    /// [`WheelRailBlock::outputs_with_jacobian`], so the requested columns are bit-identical to
    /// its.
    fn outputs_with_columns<const K: usize>(
        &self,
        x: &[f64; N_IN],
        cols: &[usize],
    ) -> Result<([f64; N_OUT], [[f64; N_IN]; N_OUT]), BlockError> {
        debug_assert!(cols.len() <= K);
        // `Dual::var` with an index past `K` is a constant.
        let mut xd: [Dual<K>; N_IN] = std::array::from_fn(|k| Dual::var(x[k], usize::MAX));
        for (slot, &j) in cols.iter().enumerate() {
            xd[j] = Dual::var(x[j], slot);
        }
        let yd = self.compute(&xd, None)?;
        let mut d = [[0.0; N_IN]; N_OUT];
        for (row, y) in d.iter_mut().zip(&yd) {
            for (slot, &j) in cols.iter().enumerate() {
                row[j] = y.d[slot];
            }
        }
        Ok((yd.map(|y| y.v), d))
    }

    /// Outputs and the Jacobian columns `j` with `columns[j]` set, the others zero, without
    /// computing the derivatives with respect to the other inputs. A linearisation or a steady
    /// Jacobian needs only the inputs that depend on its unknowns (for a rigid-rail truck's
    /// linearisation the lateral displacement, yaw, their rates, the spin rate and the two
    /// loads: 7 of the 13), and forward mode costs in proportion to its derivative slots.
    /// The requested columns are bit-identical to those of
    /// [`WheelRailBlock::outputs_with_jacobian`].
    ///
    /// # Errors
    ///
    /// As [`WheelRailBlock::outputs_with_jacobian`].
    pub fn outputs_with_jacobian_columns(
        &self,
        x: &[f64; N_IN],
        columns: &[bool; N_IN],
    ) -> Result<([f64; N_OUT], [[f64; N_IN]; N_OUT]), BlockError> {
        self.check_inputs(x)?;
        self.outputs_with_jacobian_columns_unchecked(x, columns)
    }

    fn outputs_with_jacobian_columns_unchecked(
        &self,
        x: &[f64; N_IN],
        columns: &[bool; N_IN],
    ) -> Result<([f64; N_OUT], [[f64; N_IN]; N_OUT]), BlockError> {
        let mut cols = [0usize; N_IN];
        let mut m = 0;
        for (j, _) in columns.iter().enumerate().filter(|(_, &c)| c) {
            cols[m] = j;
            m += 1;
        }
        let cols = &cols[..m];
        // Three widths, so that only three copies of the evaluation are compiled.
        match m {
            0..=5 => self.outputs_with_columns::<5>(x, cols),
            6..=8 => self.outputs_with_columns::<8>(x, cols),
            _ => {
                let (v, mut d) = self.full_jacobian(x)?;
                for row in d.iter_mut() {
                    for (e, &c) in row.iter_mut().zip(columns) {
                        if !c {
                            *e = 0.0;
                        }
                    }
                }
                Ok((v, d))
            }
        }
    }

    /// The outputs at inputs `x` and the patch states, written into `patches` (cleared first):
    /// the values of [`WheelRailBlock::evaluate_patches`] without its per-wheel summary (wear
    /// indices) and without allocating once `patches` has room for four patches — for callers
    /// that evaluate many states (the dynamics' event grid).
    pub fn outputs_and_patches(
        &self,
        x: &[f64],
        patches: &mut Vec<PatchReport>,
    ) -> Result<[f64; N_OUT], BlockError> {
        self.check_inputs(x)?;
        let xa: [f64; N_IN] = std::array::from_fn(|k| x[k]);
        patches.clear();
        self.compute(&xa, Some(patches))
    }

    /// Per-patch diagnostics (forces, creepages, work, ellipse, L/V, wear indices) at inputs `x`.
    pub fn evaluate_patches(&self, x: &[f64]) -> Result<ContactReport, BlockError> {
        let mut patches = Vec::with_capacity(4);
        let outputs = self.outputs_and_patches(x, &mut patches)?;
        let xa: [f64; N_IN] = std::array::from_fn(|k| x[k]);
        let wheel = |side: Side, w: usize| {
            let q = xa[if w == 0 {
                input::LOAD_LEFT
            } else {
                input::LOAD_RIGHT
            }];
            let lateral = outputs[if w == 0 {
                output::RAIL_LEFT_FORCE_Y
            } else {
                output::RAIL_RIGHT_FORCE_Y
            }];
            let own: Vec<&PatchReport> = patches.iter().filter(|p| p.side == side).collect();
            let tread = own
                .iter()
                .find(|p| p.patch == PatchKind::Tread)
                .map(|p| p.creepages)
                .unwrap_or(Creepages {
                    xi: 0.0,
                    eta: 0.0,
                    phi: 0.0,
                });
            let flange_force: f64 = own
                .iter()
                .filter(|p| p.patch == PatchKind::Flange)
                .map(|p| p.rail_force_y.abs())
                .sum();
            let works: Vec<(f64, f64, f64)> = own.iter().map(|p| (p.work, p.a, p.b)).collect();
            WheelReport {
                side,
                vertical_load: q,
                lateral_force: lateral,
                l_over_v: if q > 0.0 { lateral / q } else { 0.0 },
                wear: WearIndices::new(
                    xa[input::YAW],
                    xa[input::SPEED],
                    q,
                    &tread,
                    flange_force,
                    &works,
                ),
            }
        };
        let wheels = [wheel(Side::Left, 0), wheel(Side::Right, 1)];
        Ok(ContactReport {
            patches,
            wheels,
            outputs,
        })
    }
}

/// The last Jacobian evaluation on this thread (see the module docs: reuse of identical
/// evaluations).
struct Memo {
    geometry: Arc<dyn GeometrySource>,
    options: WheelRailOptions,
    x: [u64; N_IN],
    columns: [bool; N_IN],
    out: [f64; N_OUT],
    jac: [[f64; N_IN]; N_OUT],
}

thread_local! {
    static MEMO: std::cell::RefCell<Option<Box<Memo>>> = const { std::cell::RefCell::new(None) };
}

impl WheelRailBlock {
    /// Outputs and Jacobian columns `columns` at `x`, from this thread's last evaluation when it
    /// had the same geometry, options, inputs (bit for bit) and columns, else computed and
    /// kept. Inputs already checked.
    fn jacobian_memo(
        &self,
        x: &[f64; N_IN],
        columns: &[bool; N_IN],
    ) -> Result<([f64; N_OUT], [[f64; N_IN]; N_OUT]), BlockError> {
        let bits = x.map(f64::to_bits);
        let same = |m: &Memo| {
            Arc::ptr_eq(&m.geometry, &self.geometry)
                && m.x == bits
                && m.columns == *columns
                && m.options == self.options
        };
        let hit = MEMO.with(|cell| {
            cell.try_borrow()
                .ok()
                .and_then(|m| m.as_deref().filter(|m| same(m)).map(|m| (m.out, m.jac)))
        });
        if let Some(r) = hit {
            return Ok(r);
        }
        let (out, jac) = self.outputs_with_jacobian_columns_unchecked(x, columns)?;
        MEMO.with(|cell| {
            if let Ok(mut slot) = cell.try_borrow_mut() {
                match slot.as_deref_mut() {
                    Some(m) => {
                        if !Arc::ptr_eq(&m.geometry, &self.geometry) {
                            m.geometry = Arc::clone(&self.geometry);
                        }
                        m.options = self.options;
                        m.x = bits;
                        m.columns = *columns;
                        m.out = out;
                        m.jac = jac;
                    }
                    None => {
                        *slot = Some(Box::new(Memo {
                            geometry: Arc::clone(&self.geometry),
                            options: self.options,
                            x: bits,
                            columns: *columns,
                            out,
                            jac,
                        }))
                    }
                }
            }
        });
        Ok((out, jac))
    }

    /// The lengths of the caller's slices (`jac` when given), as [`ExternalBlock`] requires.
    fn check_slices(&self, y: &[f64], jac: Option<&[f64]>) -> Result<(), BlockError> {
        if y.len() != N_OUT {
            return Err(failed(
                &self.name,
                format!("output slice has length {}, expected {N_OUT}", y.len()),
            ));
        }
        if let Some(j) = jac.filter(|j| j.len() != N_OUT * N_IN) {
            return Err(failed(
                &self.name,
                format!(
                    "Jacobian slice has length {}, expected {}",
                    j.len(),
                    N_OUT * N_IN
                ),
            ));
        }
        Ok(())
    }
}

/// Writes the outputs `v` and the row-major Jacobian `d` into the caller's slices.
fn write_out(v: &[f64; N_OUT], d: &[[f64; N_IN]; N_OUT], y: &mut [f64], jac: &mut [f64]) {
    y.copy_from_slice(v);
    for (k, row) in d.iter().enumerate() {
        jac[k * N_IN..(k + 1) * N_IN].copy_from_slice(row);
    }
}

impl ExternalBlock for WheelRailBlock {
    fn name(&self) -> &str {
        &self.name
    }
    fn n_inputs(&self) -> usize {
        N_IN
    }
    fn n_outputs(&self) -> usize {
        N_OUT
    }
    fn eval(&self, x: &[f64], y: &mut [f64], jac: Option<&mut [f64]>) -> Result<(), BlockError> {
        self.check_inputs(x)?;
        self.check_slices(y, jac.as_deref())?;
        let xa: [f64; N_IN] = std::array::from_fn(|k| x[k]);
        match jac {
            None => y.copy_from_slice(&self.compute(&xa, None)?),
            Some(j) => {
                let (v, d) = self.jacobian_memo(&xa, &[true; N_IN])?;
                write_out(&v, &d, y, j);
            }
        }
        Ok(())
    }
    fn eval_columns(
        &self,
        x: &[f64],
        y: &mut [f64],
        jac: &mut [f64],
        columns: &[bool],
    ) -> Result<(), BlockError> {
        self.check_inputs(x)?;
        self.check_slices(y, Some(jac))?;
        let Ok(columns) = <&[bool; N_IN]>::try_from(columns) else {
            return Err(failed(
                &self.name,
                format!("column mask has length {}, expected {N_IN}", columns.len()),
            ));
        };
        let xa: [f64; N_IN] = std::array::from_fn(|k| x[k]);
        let (v, d) = self.jacobian_memo(&xa, columns)?;
        write_out(&v, &d, y, jac);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::geometry::WheelGeometry;

    const R0: f64 = 0.46;
    const L0: f64 = 0.75;
    const LAMBDA: f64 = 0.05;

    fn cone() -> Arc<dyn GeometrySource> {
        Arc::new(ConeOnKnifeEdge {
            nominal_radius: R0,
            half_spacing: L0,
            conicity: LAMBDA,
            rail_crown_radius: 0.3,
            flange: None,
        })
    }

    fn inputs(y: f64, yaw: f64, y_dot: f64, yaw_dot: f64, v: f64, kappa: f64) -> [f64; 13] {
        [
            y, yaw, y_dot, yaw_dot, 0.0, 0.0, 0.0, 0.0, v, kappa, 60e3, 60e3, 0.0,
        ]
    }

    fn fixed() -> [CreepCoefficients<f64>; 2] {
        let c = CreepCoefficients {
            f11: 7.5e6,
            f12: 2.0e4,
            f22: 150.0,
            f33: 8.5e6,
        };
        [c, c]
    }

    /// Textbook check (Wickens; Nagurka 1983 §2.3; Garg & Dukkipati 1984): coned wheels on
    /// knife-edge rails, linear creep, no spin, no gravitational stiffness:
    /// `Fy = −2 f11 (ẏ/V − ψ)` and `Mz = −2 f33 l0 (l0 ψ̇/V + λ y/r0 − l0 κ)` (the creepages
    /// neglect the `κy` term, see `creep/mod.rs`), each rail taking half of `−Fy`; 1e-9 relative.
    #[test]
    fn coned_wheelset_on_knife_edges_gives_textbook_forces() {
        let opts = WheelRailOptions {
            creep_law: CreepLaw::Linear,
            spin: false,
            gravitational_stiffness: false,
            fixed_coefficients: Some(fixed()),
            ..Default::default()
        };
        let block = WheelRailBlock::new("ws", cone(), opts).expect("valid options");
        let (y, yaw, y_dot, yaw_dot, v, kappa) = (3e-3, 1.5e-3, 0.02, 0.01, 30.0, 1.0 / 500.0);
        let out = block
            .outputs(&inputs(y, yaw, y_dot, yaw_dot, v, kappa))
            .expect("valid");
        let f = fixed()[0];
        let fy = -2.0 * f.f11 * (y_dot / v - yaw);
        let mz = -2.0 * f.f33 * L0 * (L0 * yaw_dot / v + LAMBDA * y / R0 - L0 * kappa);
        assert!(
            (out[output::FORCE_Y] - fy).abs() < 1e-9 * fy.abs(),
            "{} vs {fy}",
            out[0]
        );
        assert!(
            (out[output::MOMENT_Z] - mz).abs() < 1e-9 * mz.abs(),
            "{} vs {mz}",
            out[1]
        );
        for k in [output::RAIL_LEFT_FORCE_Y, output::RAIL_RIGHT_FORCE_Y] {
            assert!((out[k] + 0.5 * fy).abs() < 1e-9 * fy.abs());
        }
        assert!((out[output::ROLL] - LAMBDA * y / L0).abs() < 1e-15);
    }

    /// Signs that check themselves (`docs/formulation.md`, §10): on the pure-rolling line
    /// `y0 = r0 l0 κ/λ` a radial wheelset has no yaw moment (1e-9 of `f33 l0² κ`, f33 ≈ 1e7 N)
    /// and no lateral force; outside it
    /// the moment turns the nose inward (negative for κ > 0), and a nose-out yaw gives a lateral
    /// force the way the nose points (+y), with Kalker coefficients and the SHE law.
    #[test]
    fn pure_rolling_line_and_self_checking_signs() {
        let opts = WheelRailOptions {
            spin: false,
            gravitational_stiffness: false,
            ..Default::default()
        };
        let block = WheelRailBlock::new("ws", cone(), opts).expect("valid options");
        let kappa = 1.0 / 600.0;
        let y0 = R0 * L0 * kappa / LAMBDA;
        let out = block
            .outputs(&inputs(y0, 0.0, 0.0, 0.0, 25.0, kappa))
            .expect("valid");
        // Kalker's f33 for this patch is about 1e7 N.
        assert!(
            out[output::MOMENT_Z].abs() < 1e-9 * 1e7 * L0 * L0 * kappa,
            "{}",
            out[1]
        );
        assert!(out[output::FORCE_Y].abs() < 1e-6);
        let out = block
            .outputs(&inputs(y0 + 2e-3, 0.0, 0.0, 0.0, 25.0, kappa))
            .expect("valid");
        assert!(out[output::MOMENT_Z] < 0.0);
        let out = block
            .outputs(&inputs(y0, 1e-3, 0.0, 0.0, 25.0, kappa))
            .expect("valid");
        assert!(out[output::FORCE_Y] > 0.0);
    }

    /// A geometry with y-dependent radius, angle and contact position and a flange on the left
    /// wheel, to exercise every chain-rule path of the block.
    struct Wavy;
    impl GeometrySource for Wavy {
        fn evaluate(&self, y: f64) -> Result<WheelsetContact, BlockError> {
            let tread = |s: f64| PatchGeometry {
                rolling_radius: R0 + s * 0.08 * y + 3.0 * y * y,
                contact_angle: 0.04 + s * 12.0 * y + 400.0 * y * y,
                contact_y: s * L0 - 0.2 * y,
                gap: 0.0,
                wheel_lateral_curvature: -1.0 / 0.6,
                rail_lateral_curvature: 1.0 / 0.3,
                d_rolling_radius: s * 0.08 + 6.0 * y,
                d_contact_angle: s * 12.0 + 800.0 * y,
                d_contact_y: -0.2,
                d_gap: 0.0,
            };
            let gf = 1.2_f64;
            let flange = (y > 4e-3).then(|| PatchGeometry {
                rolling_radius: R0 + 0.02 + 0.5 * (y - 6e-3),
                contact_angle: gf - 3.0 * (y - 6e-3),
                contact_y: 0.72 - 0.3 * y,
                gap: (6.1e-3 - y) * gf.sin(),
                wheel_lateral_curvature: 0.0,
                rail_lateral_curvature: 1.0 / 0.013,
                d_rolling_radius: 0.5,
                d_contact_angle: -3.0,
                d_contact_y: -0.3,
                d_gap: -gf.sin(),
            });
            Ok(WheelsetContact {
                roll: 0.06 * y + 2.0 * y * y,
                d_roll: 0.06 + 4.0 * y,
                rise: 0.01 * y * y,
                d_rise: 0.02 * y,
                left: WheelGeometry {
                    tread: tread(1.0),
                    flange,
                },
                right: WheelGeometry {
                    tread: tread(-1.0),
                    flange: None,
                },
            })
        }
        fn nominal_radius(&self) -> f64 {
            R0
        }
    }

    fn flanging_inputs() -> [f64; 13] {
        // Left wheel 0.1 mm beyond flange contact; rails displaced differently.
        [
            6.5e-3,
            4e-3,
            0.015,
            0.02,
            3e-4,
            -2e-4,
            0.004,
            -0.003,
            27.0,
            1.0 / 300.0,
            70e3,
            50e3,
            0.3,
        ]
    }

    /// The Jacobian restricted to some columns (duals over those inputs only: 5, 8 or 13
    /// slots) gives the full Jacobian's entries in those columns bit for bit, zeros in the
    /// others, and the same outputs — in two-point contact with unequal rail displacements,
    /// for every creep law, with masks of 1–13 columns (the truck's linearisation mask among
    /// them).
    #[test]
    fn jacobian_columns_are_the_full_jacobians_columns() {
        let x0 = flanging_inputs();
        let mut rnd = {
            let mut state = 0x9e37_79b9_7f4a_7c15u64;
            move || {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                state
            }
        };
        let truck = {
            let mut m = [false; N_IN];
            for j in [
                input::Y,
                input::YAW,
                input::Y_DOT,
                input::YAW_DOT,
                input::LOAD_LEFT,
                input::LOAD_RIGHT,
                input::SPIN_RATE,
            ] {
                m[j] = true;
            }
            m
        };
        for law in ["linear", "she", "polach", "fastsim"] {
            let opts = WheelRailOptions {
                creep_law: law.parse().expect("known"),
                rail_contact_stiffness: Some(2e8),
                ..Default::default()
            };
            let block = WheelRailBlock::new("ws", Arc::new(Wavy), opts).expect("valid");
            let (v_full, d_full) = block.outputs_with_jacobian(&x0).expect("valid");
            let mut masks = vec![truck, [true; N_IN]];
            for _ in 0..24 {
                let bits = rnd();
                let mut m: [bool; N_IN] = std::array::from_fn(|j| bits >> j & 1 == 1);
                m[(bits >> 20) as usize % N_IN] = true;
                masks.push(m);
            }
            for m in masks {
                let (v, d) = block.outputs_with_jacobian_columns(&x0, &m).expect("valid");
                assert_eq!(v, v_full, "{law}");
                for (row, full) in d.iter().zip(&d_full) {
                    for j in 0..N_IN {
                        let want = if m[j] { full[j] } else { 0.0 };
                        assert_eq!(row[j].to_bits(), want.to_bits(), "{law}, column {j}");
                    }
                }
                let (mut y, mut jac) = ([0.0; N_OUT], [0.0; N_OUT * N_IN]);
                block
                    .eval_columns(&x0, &mut y, &mut jac, &m)
                    .expect("valid");
                assert_eq!(y, v_full);
                for (k, full) in d_full.iter().enumerate() {
                    for j in (0..N_IN).filter(|&j| m[j]) {
                        assert_eq!(jac[k * N_IN + j].to_bits(), full[j].to_bits());
                    }
                }
            }
        }
    }

    /// The thread's memo of the last Jacobian evaluation is used only for the same geometry,
    /// options, inputs and columns: two blocks on one geometry share it (the second returns
    /// the first's values); a block on another geometry of the same kind (a steeper cone), with
    /// other options (friction) or at inputs one ulp apart computes its own, which differ.
    #[test]
    fn memo_is_reused_only_for_identical_evaluations() {
        let geometry = cone();
        let x = inputs(1e-3, 2e-3, 0.01, 0.02, 30.0, 1.0 / 500.0);
        let eval = |b: &WheelRailBlock, x: &[f64; N_IN]| {
            let (mut y, mut jac) = ([0.0; N_OUT], [0.0; N_OUT * N_IN]);
            b.eval(x, &mut y, Some(&mut jac)).expect("valid");
            (y, jac)
        };
        let lead = WheelRailBlock::new("lead", Arc::clone(&geometry), WheelRailOptions::default())
            .expect("valid");
        let trail =
            WheelRailBlock::new("trail", Arc::clone(&geometry), WheelRailOptions::default())
                .expect("valid");
        let first = eval(&lead, &x);
        assert_eq!(eval(&trail, &x), first);
        let fresh = lead.full_jacobian(&x).expect("valid");
        assert_eq!(first.0, fresh.0);
        let steeper: Arc<dyn GeometrySource> = Arc::new(ConeOnKnifeEdge {
            nominal_radius: R0,
            half_spacing: L0,
            conicity: 2.0 * LAMBDA,
            rail_crown_radius: 0.3,
            flange: None,
        });
        let other = WheelRailBlock::new("other", steeper, WheelRailOptions::default()).expect("ok");
        eval(&lead, &x);
        assert_ne!(eval(&other, &x).0, first.0);
        let slippery = WheelRailBlock::new(
            "slippery",
            Arc::clone(&geometry),
            WheelRailOptions {
                friction: 0.1,
                ..Default::default()
            },
        )
        .expect("valid");
        eval(&lead, &x);
        assert_ne!(eval(&slippery, &x).0, first.0);
        let mut nudged = x;
        nudged[input::Y] = f64::from_bits(x[input::Y].to_bits() + 1);
        eval(&lead, &x);
        let (y, _) = eval(&trail, &nudged);
        let reference = lead.full_jacobian(&nudged).expect("valid").0;
        assert_ne!(reference, first.0, "one ulp moves the outputs");
        assert_eq!(y, reference);
    }

    /// The block Jacobian (forward mode) equals central differences of the outputs for all 7 ×
    /// 13 entries, in two-point contact with spin, gravitational stiffness, a rail series
    /// stiffness and unequal rail displacements: 1e-6 relative to the largest entry of each
    /// output row for Linear, SHE and Polach; 1e-4 for FASTSIM, whose discrete stick/slip switches
    /// make central differences straddle kinks.
    #[test]
    fn block_jacobian_matches_central_differences() {
        let x0 = flanging_inputs();
        let scale = [
            1e-3, 1e-3, 1e-2, 1e-2, 1e-3, 1e-3, 1e-2, 1e-2, 10.0, 1e-3, 1e4, 1e4, 1.0,
        ];
        for (law, tol) in [
            ("linear", 1e-6),
            ("she", 1e-6),
            ("polach", 1e-6),
            ("fastsim", 1e-4),
        ] {
            let opts = WheelRailOptions {
                creep_law: law.parse().expect("known"),
                friction: 0.4,
                flange_friction: Some(0.25),
                rail_contact_stiffness: Some(2e8),
                ..Default::default()
            };
            let block = WheelRailBlock::new("ws", Arc::new(Wavy), opts).expect("valid");
            let mut y = [0.0; 7];
            let mut jac = [0.0; 91];
            block.eval(&x0, &mut y, Some(&mut jac)).expect("valid");
            let rep = block.evaluate_patches(&x0).expect("valid");
            assert!(rep
                .patches
                .iter()
                .any(|p| p.patch == PatchKind::Flange && p.normal_force > 1e3));
            assert!(rep
                .patches
                .iter()
                .all(|p| !p.lifted && p.normal_force > 1e3));
            let mut fd = [[0.0; 13]; 7];
            for j in 0..13 {
                let h = 1e-6 * scale[j];
                let (mut xp, mut xm) = (x0, x0);
                xp[j] += h;
                xm[j] -= h;
                let (yp, ym) = (
                    block.outputs(&xp).expect("valid"),
                    block.outputs(&xm).expect("valid"),
                );
                for k in 0..7 {
                    fd[k][j] = (yp[k] - ym[k]) / (2.0 * h);
                }
            }
            for k in 0..7 {
                let row_max = (0..13).fold(0.0_f64, |m, j| m.max(jac[k * 13 + j].abs()));
                for j in 0..13 {
                    let err = (jac[k * 13 + j] - fd[k][j]).abs();
                    assert!(
                        err <= tol * row_max,
                        "{law}: d{}/d{} = {} vs fd {}",
                        OUTPUTS[k],
                        INPUTS[j],
                        jac[k * 13 + j],
                        fd[k][j]
                    );
                }
            }
        }
    }

    /// Two-point contact load split: the flange force is the Hertzian `K_H δ^{3/2}` at the
    /// flange curvatures (rigid rail; 1e-12 relative), the tread carries the rest of the vertical
    /// load (`N_t cos γ_t + N_f cos γ_f = Q`, 1e-9 relative), and the flange normal force pushes
    /// the wheelset away from the left rail. L/V is the left rail force over the left load.
    #[test]
    fn two_point_contact_load_split() {
        let block =
            WheelRailBlock::new("ws", Arc::new(Wavy), WheelRailOptions::default()).expect("valid");
        let x = flanging_inputs();
        let rep = block.evaluate_patches(&x).expect("valid");
        let g = Wavy.evaluate(x[0] - x[4]).expect("valid");
        let (t, f) = (g.left.tread, g.left.flange.expect("flange"));
        let nf = rep
            .patches
            .iter()
            .find(|p| p.patch == PatchKind::Flange)
            .expect("flange")
            .normal_force;
        let nt = rep
            .patches
            .iter()
            .find(|p| p.patch == PatchKind::Tread && p.side == Side::Left)
            .expect("tread");
        let kh = hertz::penetration_stiffness(
            f.contact_angle.cos() / (2.0 * f.rolling_radius),
            0.5 * (f.wheel_lateral_curvature + f.rail_lateral_curvature),
            &Material::default(),
        )
        .expect("valid");
        assert!((nf - kh * (-f.gap).powf(1.5)).abs() < 1e-12 * nf);
        let q = x[input::LOAD_LEFT];
        assert!(
            (nt.normal_force * t.contact_angle.cos() + nf * f.contact_angle.cos() - q).abs()
                < 1e-9 * q
        );
        assert!(rep.outputs[output::RAIL_LEFT_FORCE_Y] > 0.5 * nf * f.contact_angle.sin());
        let lv = rep.wheels[0].l_over_v;
        assert!((lv - rep.outputs[output::RAIL_LEFT_FORCE_Y] / q).abs() < 1e-15);
        assert!(rep.wheels[0].wear.flange_force > 0.0 && rep.wheels[1].wear.flange_force == 0.0);
        assert!(rep.patches.iter().all(|p| p.work >= 0.0));
    }

    /// On a real contact table (new AAR 1:20 wheel on worn AAR rail, the seed's two-point
    /// pair, built by [`crate::contact::geometry`]) the block evaluates across the whole table,
    /// carries an elastic flange force beyond the two-point onset (≈ 5.9 mm; checked outside
    /// 5.5–6.2 mm) and none before, and
    /// its Jacobian equals central differences to 1e-6 (relative to each row's largest entry)
    /// in two-point contact, away from table nodes (where the C¹ interpolant's second derivative
    /// jumps and central differences lose accuracy).
    #[test]
    fn real_table_two_point_contact_and_jacobian() {
        use crate::contact::geometry::{TableOptions, TrackGeometry, WheelsetGeometryParams};
        use crate::contact::profile::shapes;
        let table = ContactTable::build(
            &shapes::aar_1in20(),
            &shapes::worn_aar_rail(),
            &TrackGeometry::default(),
            &WheelsetGeometryParams::default(),
            &TableOptions {
                step: 1e-4,
                ..TableOptions::default()
            },
        )
        .expect("table builds");
        let block =
            WheelRailBlock::new("ws", Arc::new(table), WheelRailOptions::default()).expect("valid");
        let x_at = |y: f64| {
            [
                y,
                2e-3,
                0.01,
                0.01,
                0.0,
                0.0,
                0.0,
                0.0,
                20.0,
                1.0 / 350.0,
                60e3,
                60e3,
                0.1,
            ]
        };
        for k in -28..=28 {
            let y = k as f64 * 0.5e-3 + 0.25e-4;
            let rep = block.evaluate_patches(&x_at(y)).expect("inside the table");
            let flange = rep
                .patches
                .iter()
                .any(|p| p.patch == PatchKind::Flange && p.normal_force > 0.0);
            if y.abs() < 5.5e-3 || y.abs() > 6.2e-3 {
                assert_eq!(flange, y.abs() > 6.2e-3, "y = {y}");
            }
        }
        let x0 = x_at(6.35e-3);
        let (_, jac) = block.outputs_with_jacobian(&x0).expect("valid");
        let scale = [
            1e-3, 1e-3, 1e-2, 1e-2, 1e-3, 1e-3, 1e-2, 1e-2, 10.0, 1e-3, 1e4, 1e4, 1.0,
        ];
        for j in 0..13 {
            let h = 1e-6 * scale[j];
            let (mut xp, mut xm) = (x0, x0);
            xp[j] += h;
            xm[j] -= h;
            let (yp, ym) = (
                block.outputs(&xp).expect("valid"),
                block.outputs(&xm).expect("valid"),
            );
            for k in 0..7 {
                let fd = (yp[k] - ym[k]) / (2.0 * h);
                let row_max = jac[k].iter().fold(0.0_f64, |m, v| m.max(v.abs()));
                assert!(
                    (fd - jac[k][j]).abs() <= 1e-6 * row_max,
                    "d{}/d{}",
                    OUTPUTS[k],
                    INPUTS[j]
                );
            }
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(24))]
        /// Property: at random curving states of a coned wheelset (SHE law, spin and
        /// gravitational stiffness on, Kalker coefficients from Hertz) the forward-mode Jacobian
        /// equals central differences to 1e-6 relative to each row's largest entry (plus the
        /// difference quotient's rounding noise, 1e-14 |y|/h, which matters in saturated states
        /// where the derivatives are small).
        #[test]
        fn jacobian_matches_central_differences_at_random_states(
            y in -5e-3..5e-3_f64, yaw in -5e-3..5e-3_f64, y_dot in -0.05..0.05_f64,
            yaw_dot in -0.05..0.05_f64, v in 5.0..60.0_f64, kappa in -6e-3..6e-3_f64,
            ql in 3e4..9e4_f64, qr in 3e4..9e4_f64, spin in -1.0..1.0_f64,
        ) {
            let block = WheelRailBlock::new("ws", cone(), WheelRailOptions::default()).expect("valid");
            let x0 = [y, yaw, y_dot, yaw_dot, 1e-4, -1e-4, 0.0, 0.0, v, kappa, ql, qr, spin];
            let (_, jac) = block.outputs_with_jacobian(&x0).expect("valid");
            let scale = [1e-3, 1e-3, 1e-2, 1e-2, 1e-3, 1e-3, 1e-2, 1e-2, 10.0, 1e-3, 1e4, 1e4, 1.0];
            let quotient = |j: usize, h: f64| {
                let (mut xp, mut xm) = (x0, x0);
                xp[j] += h;
                xm[j] -= h;
                let (yp, ym) = (block.outputs(&xp).expect("valid"), block.outputs(&xm).expect("valid"));
                let fd: Vec<f64> = (0..7).map(|k| (yp[k] - ym[k]) / (2.0 * h)).collect();
                (fd, yp, ym)
            };
            for j in 0..13 {
                let h = 1e-6 * scale[j];
                let (fd, yp, ym) = quotient(j, h);
                // The same quotient with a 10× larger step: where the outputs are differences of
                // large per-wheel terms (the spin moment), rounding dominates the small-step
                // quotient, and the two steps disagree by about that error. A wrong Jacobian
                // entry disagrees with both. (Proptest found such a state — y = 0, spin 0.94 —
                // where h = 1e-9 m was 0.5 % off and h = 1e-6 m agreed to 3e-6.)
                let (fd10, _, _) = quotient(j, 10.0 * h);
                for k in 0..7 {
                    let row_max = jac[k].iter().fold(1e-300_f64, |m, v| m.max(v.abs()));
                    let noise = 1e-14 * yp[k].abs().max(ym[k].abs()) / h;
                    let spread = (fd[k] - fd10[k]).abs();
                    let err = (fd[k] - jac[k][j]).abs().min((fd10[k] - jac[k][j]).abs());
                    proptest::prop_assert!(err <= 1e-6 * row_max + noise + 2.0 * spread,
                        "d{}/d{}: {} vs {} (h) and {} (10 h)", OUTPUTS[k], INPUTS[j], jac[k][j], fd[k], fd10[k]);
                }
            }
        }
    }

    /// Bad inputs and options are typed errors naming the offender.
    #[test]
    fn bad_inputs_and_options_are_rejected() {
        let block = WheelRailBlock::new("ws", cone(), WheelRailOptions::default()).expect("valid");
        let mut x = inputs(0.0, 0.0, 0.0, 0.0, 20.0, 0.0);
        x[input::YAW] = f64::NAN;
        assert!(matches!(
            block.outputs(&x),
            Err(BlockError::NotFinite { input: "yaw", .. })
        ));
        let mut x = inputs(0.0, 0.0, 0.0, 0.0, 20.0, 0.0);
        x[input::LOAD_RIGHT] = -5.0;
        assert!(matches!(
            block.outputs(&x),
            Err(BlockError::WheelUnloaded {
                side: "right",
                load: -5.0,
                ..
            })
        ));
        let mut y = [0.0; 6];
        assert!(matches!(
            block.eval(&x[..12], &mut y, None),
            Err(BlockError::Failed { .. })
        ));
        // The column mask and the slices of `eval_columns` must have the block's lengths; a
        // non-finite input is refused there as in `eval`.
        let good = inputs(0.0, 0.0, 0.0, 0.0, 20.0, 0.0);
        let (mut y7, mut jac) = ([0.0; N_OUT], [0.0; N_OUT * N_IN]);
        let short = [true; N_IN - 1];
        match block.eval_columns(&good, &mut y7, &mut jac, &short) {
            Err(BlockError::Failed { reason, .. }) => {
                assert!(reason.contains("column mask"), "{reason}")
            }
            other => panic!("{other:?}"),
        }
        assert!(matches!(
            block.eval_columns(&good, &mut y7, &mut jac[..90], &[true; N_IN]),
            Err(BlockError::Failed { .. })
        ));
        let mut nan = good;
        nan[input::YAW] = f64::NAN;
        assert!(matches!(
            block.eval_columns(&nan, &mut y7, &mut jac, &[true; N_IN]),
            Err(BlockError::NotFinite { input: "yaw", .. })
        ));
        let bad = WheelRailOptions {
            friction: -0.1,
            ..Default::default()
        };
        assert!(matches!(
            WheelRailBlock::new("ws", cone(), bad),
            Err(OptionError {
                option: "friction",
                ..
            })
        ));
        assert_eq!(block.n_inputs(), INPUTS.len());
        assert_eq!(block.n_outputs(), OUTPUTS.len());
    }
}
