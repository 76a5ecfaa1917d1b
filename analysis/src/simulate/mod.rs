//! Dynamic curving (the seed's §2.7.1 and chapter 5): time integration of a model with its
//! contact blocks along a route at constant speed — any sequence of tangents, spirals (linear
//! ramps of curvature and superelevation) and constant curves, left or right ([`track`]) — with
//! Rodas3 on the exact Jacobians (the creep forces make the equations stiff at low speed), or
//! Dormand–Prince 5(4) or fixed-step RK4 ([`Integrator`]). A run starts centred at rest relative
//! to the track, or on the steady-state solution of the track at its start ([`Initial`]), plus
//! any [`Perturbation`]s. [`DriveSpec`] is a run as a user states it (the seed's units, the
//! curve-entry shorthand [`EntrySpec`] or a route spec), [`Drive`] the same in SI; see
//! `docs/dynamics.md`.
//!
//! Track irregularities enter through the model's irregularity inputs (the contract of
//! [`crate::contracts::irregularity_inputs`]: `irr_left_front_lead` is sampled at the wheelset
//! `ws[front, lead]`, at its own position along the route). They are faded in with a raised
//! cosine ([`FadeIn`]) over the first section (at least 1 m), from where the leading axle stands
//! at the start, so that the vehicle, started centred on design track, starts in equilibrium
//! (without the fade a rail offset at the first axle is an initial flange penetration: forces
//! of MN at t = 0). An input that cannot be computed — a body beyond the route, an
//! irregularity file that does not cover it — stops the integration with
//! [`IntegrationStatus::InputFailed`], reported, never replaced by zero.
//!
//! Outputs (SI), on a grid of the dense output every [`EventSettings::resolution_m`] (the
//! samples are every output interval): per wheelset lateral displacement and angle of attack,
//! per wheel its lateral force on the rail, vertical load, L/V, work, contact angle and regime,
//! the breakaway elements' demand ratios; the [`events`] located on that grid; the steady-state
//! solution of the final section and the last state compared with it ([`FinalCheck`]); work
//! and speed ([`RunStats`]).

use crate::contracts::{irregularity_inputs, ContractError, IrregularityInput, Rail};
use crate::setup::{ContactError, ContactSetup};
use crate::steady::{solve, CurveCase, SteadyError, SteadyResult, SteadySettings};
use railcurve_runtime::contact::block::{ContactReport, PatchKind, PatchReport, WheelRailBlock};
use railcurve_runtime::contact::creep::Side;
use railcurve_runtime::integrate::{
    integrate, AdaptiveSettings, IntegrateError, IntegrationStatistics, IntegrationStatus, Method,
    ModelOde, Output, Rk4Settings,
};
use railcurve_runtime::track::inputs::fill_inputs;
use railcurve_runtime::track::irregularity::{FadeIn, RailIrregularity};
use railcurve_runtime::track::route::{Route, Section};
use railcurve_runtime::track::TrackError;
use railcurve_runtime::{DofKind, Model, ModelInfo};
use serde::Serialize;
use std::time::Instant;

pub mod events;
pub mod track;

pub use events::{Event, EventKind};
pub use track::{Segment, TrackSpec, TrackSpecError};

/// The seed's baseline curve entry (its chapter 5): a 10° curve (US degree of curve) with 6 in
/// superelevation entered through a 150 ft spiral; with 10 m of tangent before and 60 m of curve
/// after, sampled every 0.5 m.
pub mod baseline {
    /// Curve, degrees (chord definition).
    pub const CURVE_DEG: f64 = 10.0;
    /// Superelevation, in.
    pub const SUPERELEVATION_IN: f64 = 6.0;
    /// Entry spiral, ft.
    pub const SPIRAL_FT: f64 = 150.0;
    /// Tangent before the spiral, m.
    pub const TANGENT_M: f64 = 10.0;
    /// Constant curve after the spiral, m.
    pub const CURVE_M: f64 = 60.0;
    /// Output interval, m.
    pub const OUTPUT_EVERY_M: f64 = 0.5;
}

/// A curve-entry run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct CurveEntry {
    /// Tangent length before the spiral, m.
    pub tangent_m: f64,
    /// Spiral length, m.
    pub spiral_m: f64,
    /// Length of the constant curve, m.
    pub curve_m: f64,
    /// Curvature of the curve, 1/m (> 0: right-hand).
    pub curvature: f64,
    /// Superelevation of the curve, rad.
    pub cant: f64,
    /// Speed, m/s.
    pub speed: f64,
    /// Output interval, m of travel.
    pub output_every_m: f64,
}

/// A curve entry as a user states it, in the seed's units (the fields are the command-line
/// flags: `curve_deg` is `--curve-deg`), resolved once to an SI [`CurveEntry`]. A missing
/// field takes the seed's baseline ([`baseline`]); a missing speed is the balance speed.
#[derive(Debug, Clone, Default, PartialEq, Serialize, serde::Deserialize)]
#[serde(default)]
pub struct EntrySpec {
    /// Curve, US degree of curve (chord definition).
    pub curve_deg: Option<f64>,
    /// Superelevation of the curve, in.
    pub superelevation_in: Option<f64>,
    /// Rail-centre spacing for converting heights to angles, m.
    pub rail_spacing_m: Option<f64>,
    /// Entry spiral length, ft.
    pub spiral_ft: Option<f64>,
    /// Tangent before the spiral, m.
    pub tangent_m: Option<f64>,
    /// Constant curve after the spiral, m.
    pub curve_m: Option<f64>,
    /// Speed, ft/s.
    pub speed_fps: Option<f64>,
    /// Speed, m/s.
    pub speed_mps: Option<f64>,
    /// Output interval, m of travel.
    pub every_m: Option<f64>,
}

/// Largest number of output samples of one run (bounds its memory).
pub const MAX_SAMPLES: f64 = 1e6;

/// Longest route of a curve entry, m (the integration time grows with it).
pub const MAX_ROUTE_M: f64 = 1e5;

/// Largest speed of a curve entry, m/s (720 km/h: above any rail vehicle's; the wheel/rail
/// record is 160 m/s).
pub const MAX_SPEED_MPS: f64 = 200.0;

impl EntrySpec {
    /// The speed as given (`speed_fps` or `speed_mps`), m/s, checked: positive, finite and at
    /// most [`MAX_SPEED_MPS`]; `None` when neither is given.
    fn given_speed(&self) -> Result<Option<f64>, SimulateError> {
        let (name, given, factor) = match (self.speed_fps, self.speed_mps) {
            (Some(_), Some(_)) => {
                return Err(SimulateError::Conflict {
                    message: "give speed_fps or speed_mps, not both".into(),
                })
            }
            (Some(v), None) => ("speed_fps", v, crate::units::MPS_PER_FPS),
            (None, Some(v)) => ("speed_mps", v, 1.0),
            (None, None) => return Ok(None),
        };
        let bad = |reason| SimulateError::InvalidSetting {
            name,
            value: given,
            reason,
        };
        if !(given.is_finite() && given > 0.0) {
            return Err(bad("must be positive and finite"));
        }
        let v = given * factor;
        if v > MAX_SPEED_MPS {
            return Err(bad(
                "is above 200 m/s (656 ft/s, 720 km/h), beyond any rail vehicle",
            ));
        }
        Ok(Some(v))
    }

    /// The SI curve entry; an error names the field and the fix.
    pub fn resolve(&self) -> Result<CurveEntry, SimulateError> {
        use railcurve_runtime::track::geometry as tg;
        let positive = |name: &'static str, v: Option<f64>, default: f64| {
            let v = v.unwrap_or(default);
            if v.is_finite() && v > 0.0 {
                Ok(v)
            } else {
                Err(SimulateError::InvalidSetting {
                    name,
                    value: v,
                    reason: "must be positive and finite",
                })
            }
        };
        let spacing = self.rail_spacing_m.unwrap_or(tg::STANDARD_RAIL_SPACING);
        if !(spacing.is_finite() && (0.5..=3.0).contains(&spacing)) {
            return Err(SimulateError::InvalidSetting {
                name: "rail_spacing_m",
                value: spacing,
                reason: "the rail-centre spacing must lie in [0.5, 3] m (standard gauge: 1.5 m)",
            });
        }
        let k = tg::curvature_from_degree(
            positive("curve_deg", self.curve_deg, baseline::CURVE_DEG)?,
            tg::DegreeDefinition::Chord,
            tg::CurveDirection::Right,
        )
        .map_err(|_| SimulateError::InvalidSetting {
            name: "curve_deg",
            value: self.curve_deg.unwrap_or(baseline::CURVE_DEG),
            reason: "is not a degree of curve (chord definition: give 0 < D < 180)",
        })?;
        if k.abs() > 1.0 / crate::case::MIN_RADIUS_M {
            return Err(SimulateError::InvalidSetting {
                name: "curve_deg",
                value: self.curve_deg.unwrap_or(baseline::CURVE_DEG),
                reason: "gives a radius below 10 m, sharper than any rail curve",
            });
        }
        let se_in = self
            .superelevation_in
            .unwrap_or(baseline::SUPERELEVATION_IN);
        let cant = tg::superelevation_from_inches(se_in, spacing).map_err(|_| {
            SimulateError::InvalidSetting {
                name: "superelevation_in",
                value: se_in,
                reason: "must be finite and smaller in magnitude than the rail spacing",
            }
        })?;
        if cant.abs() > crate::case::MAX_CANT_RAD {
            return Err(SimulateError::InvalidSetting {
                name: "superelevation_in",
                value: se_in,
                reason: "is above 0.2 rad (about 12 in over 1.5 m); lines use at most 7–8 in",
            });
        }
        let speed = match self.given_speed()? {
            Some(v) => v,
            None => tg::balance_speed(k, cant)?,
        };
        let entry = CurveEntry {
            tangent_m: positive("tangent_m", self.tangent_m, baseline::TANGENT_M)?,
            spiral_m: positive("spiral_ft", self.spiral_ft, baseline::SPIRAL_FT)?
                * crate::units::M_PER_FT,
            curve_m: positive("curve_m", self.curve_m, baseline::CURVE_M)?,
            curvature: k,
            cant,
            speed,
            output_every_m: positive("every_m", self.every_m, baseline::OUTPUT_EVERY_M)?,
        };
        let length = entry.tangent_m + entry.spiral_m + entry.curve_m;
        if length > MAX_ROUTE_M {
            // Name the longest segment, with the value as given.
            let segments = [
                ("tangent_m", entry.tangent_m, entry.tangent_m),
                (
                    "spiral_ft",
                    entry.spiral_m,
                    entry.spiral_m / crate::units::M_PER_FT,
                ),
                ("curve_m", entry.curve_m, entry.curve_m),
            ];
            let (name, _, value) =
                segments
                    .into_iter()
                    .fold(segments[0], |m, s| if s.1 > m.1 { s } else { m });
            return Err(SimulateError::InvalidSetting {
                name,
                value,
                reason: "makes the route longer than 100 km: choose shorter segments",
            });
        }
        if length / entry.output_every_m > MAX_SAMPLES {
            return Err(SimulateError::InvalidSetting {
                name: "every_m",
                value: entry.output_every_m,
                reason: "gives more than 1e6 samples over the route: choose a larger interval",
            });
        }
        Ok(entry)
    }
}

/// A run as a user states it: a route (a spec string, a CSV/TOML file, or the curve-entry
/// shorthand of [`EntrySpec`]), how far, the integrator, the start; resolved once to an SI
/// [`Drive`]. Missing fields take the defaults of [`EntrySpec`], [`IntegratorSettings`] and
/// [`EventSettings`]; the route runs to its end unless `distance_m` or `duration_s` is given.
#[derive(Debug, Clone, Default, PartialEq, Serialize, serde::Deserialize)]
#[serde(default)]
pub struct DriveSpec {
    /// The curve-entry shorthand, the speed, the output interval and the superelevation of
    /// curves that do not state one.
    #[serde(flatten)]
    pub entry: EntrySpec,
    /// A route spec string ([`track`] docs); replaces the shorthand's route.
    pub track: Option<String>,
    /// A route file (`.csv` or `.toml`); replaces the shorthand's route.
    pub track_file: Option<std::path::PathBuf>,
    /// Distance to run, m (default: the whole route).
    pub distance_m: Option<f64>,
    /// Time to run, s (default: the whole route).
    pub duration_s: Option<f64>,
    /// Integration method name (`rodas3`, `dopri5`, `rk4`).
    pub integrator: Option<String>,
    /// Relative tolerance (adaptive methods).
    pub rtol: Option<f64>,
    /// Absolute tolerance on positions (adaptive methods).
    pub atol: Option<f64>,
    /// Absolute tolerance on rates (adaptive methods).
    pub atol_rate: Option<f64>,
    /// Largest step, s (adaptive methods).
    pub max_step_s: Option<f64>,
    /// Fixed step, s (`rk4`).
    pub dt: Option<f64>,
    /// Initial state: `centred` or `steady`.
    pub initial: Option<String>,
    /// Initial perturbations, `ws[lead].y=5mm` each ([`Perturbation::parse`]).
    pub perturb: Vec<String>,
    /// Unloading threshold, fraction of the static wheel load.
    pub unload_fraction: Option<f64>,
    /// Event grid spacing, m.
    pub event_resolution_m: Option<f64>,
}

impl DriveSpec {
    /// The SI drive; an error names the field and the fix.
    pub fn resolve(&self) -> Result<Drive, SimulateError> {
        use railcurve_runtime::track::geometry as tg;
        let invalid =
            |name: &'static str, value: f64, reason: &'static str| SimulateError::InvalidSetting {
                name,
                value,
                reason,
            };
        let route = match (&self.track, &self.track_file) {
            (Some(_), Some(_)) => {
                return Err(SimulateError::Conflict {
                    message: "give the route as `track` or as `track_file`, not both".into(),
                })
            }
            (Some(t), None) => Some(TrackSpec::parse(t)?),
            (None, Some(f)) => Some(TrackSpec::from_file(f)?),
            (None, None) => None,
        };
        let mut d = match route {
            None => self.entry.resolve()?.drive(),
            Some(spec) => {
                let spacing = self
                    .entry
                    .rail_spacing_m
                    .unwrap_or(tg::STANDARD_RAIL_SPACING);
                let se_in = self
                    .entry
                    .superelevation_in
                    .unwrap_or(baseline::SUPERELEVATION_IN);
                if !(se_in.is_finite() && se_in >= 0.0) {
                    return Err(invalid(
                        "superelevation_in",
                        se_in,
                        "must be zero or positive and finite",
                    ));
                }
                let sections = spec.sections(se_in * crate::units::M_PER_IN, spacing)?;
                // Speed: as given, else the balance speed of the sharpest curve.
                let speed = match self.entry.given_speed()? {
                    Some(v) => v,
                    None => {
                        let sharpest = sections
                            .iter()
                            .filter_map(|s| match *s {
                                Section::Curve {
                                    curvature, cant, ..
                                } => Some((curvature, cant)),
                                _ => None,
                            })
                            .max_by(|a, b| a.0.abs().total_cmp(&b.0.abs()));
                        match sharpest {
                            Some((k, c)) if c != 0.0 => tg::balance_speed(k, c)?,
                            _ => {
                                return Err(SimulateError::Conflict {
                                    message: "the route has no superelevated curve to take a \
                                              balance speed from: give the speed (`--speed-fps`)"
                                        .into(),
                                })
                            }
                        }
                    }
                };
                let every = self.entry.every_m.unwrap_or(baseline::OUTPUT_EVERY_M);
                Drive {
                    distance_m: spec.length_m(),
                    sections,
                    speed,
                    output_every_m: every,
                    integrator: IntegratorSettings::default(),
                    initial: Initial::Centred,
                    perturb: Vec::new(),
                    events: EventSettings::default(),
                }
            }
        };
        match (self.distance_m, self.duration_s) {
            (Some(_), Some(_)) => {
                return Err(SimulateError::Conflict {
                    message: "give distance_m or duration_s, not both".into(),
                })
            }
            (Some(x), None) => {
                if !(x.is_finite() && x > 0.0) {
                    return Err(invalid("distance_m", x, "must be positive and finite"));
                }
                d.distance_m = x;
            }
            (None, Some(t)) => {
                if !(t.is_finite() && t > 0.0) {
                    return Err(invalid("duration_s", t, "must be positive and finite"));
                }
                let x = t * d.speed;
                let length: f64 = d.sections.iter().map(Section::length).sum();
                if x > length * (1.0 + 1e-12) {
                    return Err(invalid(
                        "duration_s",
                        t,
                        "runs past the end of the route at this speed: lengthen the route or run shorter",
                    ));
                }
                d.distance_m = x;
            }
            (None, None) => {}
        }
        if let Some(m) = &self.integrator {
            let method = m
                .parse()
                .map_err(|message| SimulateError::Conflict { message })?;
            d.integrator = IntegratorSettings::defaults_for(method);
        }
        for (v, slot) in [
            (self.rtol, &mut d.integrator.rtol),
            (self.atol, &mut d.integrator.atol),
            (self.atol_rate, &mut d.integrator.atol_rate),
            (self.atol_rate, &mut d.integrator.rough_atol_rate),
            (self.max_step_s, &mut d.integrator.max_step),
            (self.dt, &mut d.integrator.dt),
        ] {
            if let Some(v) = v {
                *slot = v;
            }
        }
        if let Some(i) = &self.initial {
            d.initial = i
                .parse()
                .map_err(|message| SimulateError::Conflict { message })?;
        }
        for p in &self.perturb {
            for one in split_outside_brackets(p).filter(|s| !s.trim().is_empty()) {
                d.perturb.push(
                    Perturbation::parse(one)
                        .map_err(|message| SimulateError::Conflict { message })?,
                );
            }
        }
        if let Some(f) = self.unload_fraction {
            d.events.unload_fraction = f;
        }
        if let Some(r) = self.event_resolution_m {
            d.events.resolution_m = r;
        }
        // Range checks of everything (the same as a library caller's Drive gets).
        prepare_route(&d, 0.0).map_err(|e| match e {
            SimulateError::InvalidSetting {
                name: "max_step",
                value,
                reason,
            } => invalid("max_step_s", value, reason),
            e => e,
        })?;
        Ok(d)
    }
}

/// Split at commas that are not inside `[...]` (DOF names such as `ws[front, lead].y` contain
/// commas).
fn split_outside_brackets(s: &str) -> impl Iterator<Item = &str> {
    let mut depth = 0i32;
    let mut start = 0;
    let mut parts = Vec::new();
    for (i, c) in s.char_indices() {
        match c {
            '[' => depth += 1,
            ']' => depth -= 1,
            ',' if depth == 0 => {
                parts.push(&s[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    parts.push(&s[start..]);
    parts.into_iter()
}

/// Bad input to a simulation (outcomes are the [`Run::status`] instead).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimulateError {
    /// The route could not be built (a length, curvature or cant out of range).
    #[error("route: {0}")]
    Route(#[from] TrackError),
    /// The model's irregularity inputs do not fit its wheelsets.
    #[error(transparent)]
    Contract(#[from] ContractError),
    /// The integrator rejected its input.
    #[error(transparent)]
    Integrate(#[from] IntegrateError),
    /// A contact block could not be built.
    #[error(transparent)]
    Contact(#[from] ContactError),
    /// The steady reference solve rejected its input.
    #[error(transparent)]
    Steady(#[from] SteadyError),
    /// The route spec could not be read.
    #[error(transparent)]
    Track(#[from] TrackSpecError),
    /// A perturbation names a DOF the model does not have.
    #[error("--perturb: the model has no DOF `{name}`; its DOFs are {known}")]
    UnknownDof {
        /// The name given.
        name: String,
        /// The model's DOF names.
        known: String,
    },
    /// `Initial::Steady` was asked for and the steady solve at the start did not converge
    /// (a solver outcome, not bad input).
    #[error("no steady-state equilibrium at the start of the route to start from ({status})")]
    NoInitialEquilibrium {
        /// How the steady solve ended.
        status: String,
    },
    /// Settings that contradict each other, or a name that is not one of the choices.
    #[error("{message}")]
    Conflict {
        /// What is wrong and the fix.
        message: String,
    },
    /// A setting is out of range.
    #[error("`{name}` = {value} is invalid: {reason}")]
    InvalidSetting {
        /// Setting.
        name: &'static str,
        /// Value.
        value: f64,
        /// Valid range.
        reason: &'static str,
    },
}

/// The state of one wheel at one sample (SI; forces on the rail, outward positive).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WheelSample {
    /// Lateral force of the wheel on its rail, N, positive outward (toward the field side of
    /// that rail: `+y` for the left rail, `−y` for the right).
    pub lateral_n: f64,
    /// Vertical load, N.
    pub vertical_n: f64,
    /// `lateral_n / vertical_n` (`None` when the wheel carries no load).
    pub l_over_v: Option<f64>,
    /// Contact work summed over the wheel's patches, N.
    pub work_n: f64,
    /// Largest contact angle of the wheel's loaded patches, rad.
    pub contact_angle_rad: f64,
    /// In flange contact: a loaded flange patch of two-point contact, or a single patch at a
    /// contact angle of [`FLANGE_ANGLE_RAD`] or more.
    pub flange: bool,
    /// Two-point contact: tread and flange patches both loaded.
    pub two_point: bool,
}

/// Contact angle from which a single contact patch counts as flange contact, rad (30°: tread
/// angles of new and worn profiles are below 0.1 rad, flange flanks above 1 rad).
pub const FLANGE_ANGLE_RAD: f64 = std::f64::consts::FRAC_PI_6;

/// One output sample.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sample {
    /// Time, s.
    pub t: f64,
    /// Distance of the vehicle reference point along the route, m.
    pub s: f64,
    /// Per wheelset (leading first): lateral displacement (m) and angle of attack (rad).
    pub wheelsets: Vec<(f64, f64)>,
    /// Leading outer wheel lateral force on the rail (signed outward), N (`None` if the
    /// contact could not be evaluated there). The outer side is that of the curve under the
    /// leading wheelset (on tangent track, of the last curve passed, else of the next one).
    pub lead_outer_force_n: Option<f64>,
    /// Work at the flanging (leading outer) wheel, N (`None` likewise).
    pub flanging_work_n: Option<f64>,
    /// L/V of the leading outer wheel: its lateral force on the rail over its vertical load
    /// (`None` likewise).
    pub lead_outer_l_over_v: Option<f64>,
    /// Every wheel, leading wheelset first, left wheel before right (empty when a contact
    /// could not be evaluated).
    pub wheels: Vec<WheelSample>,
    /// Each breakaway element's demand over its limit, `|k δ| / limit` (in the order of
    /// [`Run::breakaways`]): at 1 or more the element slips.
    pub breakaway_ratio: Vec<f64>,
}

/// Which integration method a run uses.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    /// Rodas3, linearly implicit (Rosenbrock) on the exact Jacobians, adaptive; for the stiff
    /// creep forces (the default).
    #[default]
    Rodas3,
    /// Dormand–Prince 5(4), explicit, adaptive: a cross-check, slow where creep is stiff.
    Dopri5,
    /// Classical Runge–Kutta at a fixed step (the seed's method).
    Rk4,
}

impl std::str::FromStr for Integrator {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "rodas3" | "rosenbrock" => Ok(Integrator::Rodas3),
            "dopri5" | "dormand-prince" => Ok(Integrator::Dopri5),
            "rk4" => Ok(Integrator::Rk4),
            other => Err(format!(
                "--integrator: unknown integrator `{other}`: use `rodas3`, `dopri5` or `rk4`"
            )),
        }
    }
}

impl std::fmt::Display for Integrator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Integrator::Rodas3 => "rodas3",
            Integrator::Dopri5 => "dopri5",
            Integrator::Rk4 => "rk4",
        })
    }
}

/// The integration method and its settings.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(default)]
pub struct IntegratorSettings {
    /// Method.
    pub method: Integrator,
    /// Relative tolerance of the adaptive methods.
    pub rtol: f64,
    /// Absolute tolerance of the adaptive methods on positions (m, rad).
    pub atol: f64,
    /// Absolute tolerance of the adaptive methods on rates (m/s, rad/s).
    pub atol_rate: f64,
    /// Absolute tolerance on rates over track irregularities (m/s, rad/s): flange impacts
    /// make the peaks sensitive to the rates ([`ROUGH_ATOL_RATE`]).
    pub rough_atol_rate: f64,
    /// Largest step of the adaptive methods, s.
    pub max_step: f64,
    /// Step of `rk4`, s.
    pub dt: f64,
}

/// Default relative tolerance of a run.
pub const DEFAULT_RTOL: f64 = 1e-5;
/// Default absolute tolerance of a run on positions, m or rad.
pub const DEFAULT_ATOL: f64 = 1e-7;
/// Default absolute tolerance of a run on rates, m/s or rad/s. Tighter rate tolerances make
/// the step control resolve lightly damped stiff modes of negligible amplitude (the 65 Hz
/// bolster yaw on its anchor rods, a wheelset against its flange) that the L-stable method
/// damps anyway; at these defaults the baseline entry's peak force and work are within 2.5e-5
/// (full vehicle) and 3.9e-6 (truck) of an rtol 1e-9 reference (`benches/dynamics.rs`; the
/// figure is a draw at the tolerance's level: 1.1e-5–2.5e-5 on the vehicle for rtol
/// 0.8e-5…1.2e-5, and it moves when rounding-level changes of the contact evaluation move
/// the step sequence).
pub const DEFAULT_ATOL_RATE: f64 = 1e-4;
/// Default absolute tolerance on rates over track irregularities, m/s or rad/s. Over FRA
/// class 6 alignment (a 30 ft spiral into 10°, the leading wheel impacting its flange) the
/// peak force at [`DEFAULT_ATOL_RATE`] is up to 1 % off a run at rtol 1e-8; at 1e-6 it is
/// within 1.6e-4, at about five times the steps.
pub const ROUGH_ATOL_RATE: f64 = 1e-6;
/// Default largest adaptive step, s.
pub const DEFAULT_MAX_STEP_S: f64 = 0.05;
/// Default `rk4` step, s.
pub const DEFAULT_RK4_DT_S: f64 = 1e-4;
/// Most `rk4` steps of one run (bounds its time: about a minute on the full vehicle).
pub const MAX_RK4_STEPS: f64 = 2e7;

/// Default absolute tolerance of `dopri5` on positions and rates alike: an explicit method
/// runs at its stability limit where creep is stiff, and its error estimate only keeps the
/// solution right with tight rate tolerances (at 1e-4 on rates the baseline entry's peak force
/// comes out 39 % high; at 1e-8, within 2e-7 of the reference).
pub const DOPRI5_ATOL: f64 = 1e-8;

impl IntegratorSettings {
    /// The default settings of `method` (the tolerances differ between the implicit and the
    /// explicit methods: [`DEFAULT_ATOL_RATE`], [`DOPRI5_ATOL`]).
    pub fn defaults_for(method: Integrator) -> Self {
        let mut s = Self {
            method,
            ..Self::default()
        };
        if method == Integrator::Dopri5 {
            s.atol = DOPRI5_ATOL;
            s.atol_rate = DOPRI5_ATOL;
            s.rough_atol_rate = DOPRI5_ATOL;
        }
        s
    }
}

impl Default for IntegratorSettings {
    fn default() -> Self {
        Self {
            method: Integrator::Rodas3,
            rtol: DEFAULT_RTOL,
            atol: DEFAULT_ATOL,
            atol_rate: DEFAULT_ATOL_RATE,
            rough_atol_rate: ROUGH_ATOL_RATE,
            max_step: DEFAULT_MAX_STEP_S,
            dt: DEFAULT_RK4_DT_S,
        }
    }
}

/// How a run starts.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Initial {
    /// Centred on the track, at rest relative to it (equilibrium on tangent track).
    #[default]
    Centred,
    /// On the steady-state solution of the track at the start (its curvature and cant).
    Steady,
}

impl std::str::FromStr for Initial {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "centred" | "centered" => Ok(Initial::Centred),
            "steady" => Ok(Initial::Steady),
            other => Err(format!(
                "--initial: unknown initial state `{other}`: use `centred` or `steady`"
            )),
        }
    }
}

/// An initial displacement (or rate) of one DOF, added to the initial state.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct Perturbation {
    /// DOF name, as the model lists it (`ws[lead].y`, `frame.yaw`).
    pub dof: String,
    /// Value, SI (m, rad; m/s, rad/s for a rate).
    pub value: f64,
    /// `true` perturbs the rate instead of the position.
    #[serde(default)]
    pub rate: bool,
}

impl Perturbation {
    /// Parse `ws[lead].y=5mm` (a position, with a unit of the DOF's kind or SI without one) or
    /// `ws[lead].y'=0.1m/s` (a rate).
    pub fn parse(text: &str) -> Result<Self, String> {
        let (name, value) = text.split_once('=').ok_or_else(|| {
            format!("--perturb `{text}`: write `DOF=VALUE`, e.g. `ws[lead].y=5mm`")
        })?;
        let name = name.trim();
        let (dof, rate) = match name.strip_suffix('\'') {
            Some(n) => (n.trim(), true),
            None => (name, false),
        };
        if dof.is_empty() {
            return Err(format!("--perturb `{text}`: the DOF name is missing"));
        }
        let v = crate::units::parse_quantity(value.trim(), None)
            .map_err(|e| format!("--perturb `{text}`: {e}"))?;
        if !v.is_finite() {
            return Err(format!("--perturb `{text}`: the value must be finite"));
        }
        Ok(Self {
            dof: dof.to_string(),
            value: v,
            rate,
        })
    }
}

/// Event detection thresholds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
#[serde(default)]
pub struct EventSettings {
    /// A wheel counts as unloading below this fraction of its wheelset's mean wheel load at
    /// the start.
    pub unload_fraction: f64,
    /// Spacing of the grid on which events are sought, m of travel (events are located on it:
    /// a change of contact regime to within one spacing, threshold crossings by linear
    /// interpolation between its points).
    pub resolution_m: f64,
}

impl Default for EventSettings {
    fn default() -> Self {
        Self {
            unload_fraction: 0.1,
            resolution_m: 0.05,
        }
    }
}

/// A general run: a route from its start at constant speed, with the integrator, the initial
/// state and the output interval; SI.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct Drive {
    /// The route, from `s = 0` (the vehicle reference point starts there).
    pub sections: Vec<Section>,
    /// Speed, m/s.
    pub speed: f64,
    /// Distance the reference point travels, m (at most the route's length).
    pub distance_m: f64,
    /// Output interval, m of travel.
    pub output_every_m: f64,
    /// Integration method.
    #[serde(default)]
    pub integrator: IntegratorSettings,
    /// Initial state.
    #[serde(default)]
    pub initial: Initial,
    /// Initial perturbations.
    #[serde(default)]
    pub perturb: Vec<Perturbation>,
    /// Event thresholds.
    #[serde(default)]
    pub events: EventSettings,
}

impl CurveEntry {
    /// This curve entry as a [`Drive`] (tangent, spiral, curve; Rodas3 at the default
    /// tolerances, starting centred).
    pub fn drive(&self) -> Drive {
        Drive {
            sections: vec![
                Section::Tangent {
                    length: self.tangent_m,
                },
                Section::Spiral {
                    length: self.spiral_m,
                },
                Section::Curve {
                    length: self.curve_m,
                    curvature: self.curvature,
                    cant: self.cant,
                },
            ],
            speed: self.speed,
            distance_m: self.tangent_m + self.spiral_m + self.curve_m,
            output_every_m: self.output_every_m,
            integrator: IntegratorSettings::default(),
            initial: Initial::Centred,
            perturb: Vec::new(),
            events: EventSettings::default(),
        }
    }
}

/// Work and speed of a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RunStats {
    /// Integration counters.
    #[serde(flatten)]
    pub integration: IntegrationStatistics,
    /// Wall-clock time of the integration, s.
    pub wall_time_s: f64,
    /// Simulated time over wall-clock time.
    pub real_time_factor: f64,
}

/// The last state compared with the steady-state solution of the final section.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FinalCheck {
    /// Distance the whole vehicle has run on the final (constant) section, m.
    pub settled_over_m: f64,
    /// Largest difference of a position DOF (m or rad) or spin rate (rad/s) from the steady
    /// solution, over the largest steady value of that kind (with a floor of 1e-6).
    pub relative_state_difference: f64,
    /// The DOF with that difference.
    pub worst_dof: String,
    /// Relative difference of the leading outer wheel's lateral force.
    pub relative_force_difference: Option<f64>,
    /// Tolerance of [`FinalCheck::matches`].
    pub tolerance: f64,
    /// Both differences within the tolerance.
    pub matches: bool,
}

/// Relative tolerance of [`FinalCheck::matches`].
pub const FINAL_MATCH_TOLERANCE: f64 = 1e-3;

/// The result of a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Run {
    /// How the integration ended.
    pub status: IntegrationStatus,
    /// Wheelset names, leading first.
    pub names: Vec<String>,
    /// Breakaway element names (the model's memoryless friction elements).
    pub breakaways: Vec<String>,
    /// Samples.
    pub samples: Vec<Sample>,
    /// The steady-state solution of the final section at the run's speed (for comparison).
    pub steady: SteadyResult,
    /// Integration work.
    pub statistics: IntegrationStatistics,
    /// Simulated time, s.
    pub simulated_s: f64,
    /// Wall-clock time of the integration, s.
    pub elapsed_s: f64,
    /// Integration method.
    pub integrator: Integrator,
    /// Events in time order.
    pub events: Vec<Event>,
    /// Largest values over the event grid.
    pub peaks: Peaks,
    /// The last state against the steady solution (`None` when the route does not end on a
    /// constant curve or tangent with the whole vehicle on it, or the run did not finish).
    pub final_check: Option<FinalCheck>,
}

/// The largest values of a run, taken over the event grid (every
/// [`EventSettings::resolution_m`], finer than the output samples).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Peaks {
    /// Leading outer wheel lateral force, N.
    pub lead_outer_force_n: Option<f64>,
    /// Leading outer wheel L/V.
    pub lead_outer_l_over_v: Option<f64>,
    /// Flanging-wheel work, N.
    pub flanging_work_n: Option<f64>,
    /// Lateral force of a wheel in flange contact, N.
    pub flange_force_n: Option<f64>,
    /// L/V of any wheel.
    pub l_over_v: Option<f64>,
}

impl Peaks {
    /// Take the grid point `s` into the maxima (the same values as [`Peaks::of`] of the
    /// points pushed).
    fn push(&mut self, s: &Sample) {
        fn up(m: &mut Option<f64>, v: Option<f64>) {
            if let Some(v) = v {
                *m = Some(m.map_or(v, |a| a.max(v)));
            }
        }
        up(&mut self.lead_outer_force_n, s.lead_outer_force_n);
        up(&mut self.lead_outer_l_over_v, s.lead_outer_l_over_v);
        up(&mut self.flanging_work_n, s.flanging_work_n);
        for w in &s.wheels {
            up(&mut self.flange_force_n, w.flange.then_some(w.lateral_n));
            up(&mut self.l_over_v, w.l_over_v);
        }
    }

    fn of(grid: &[Sample]) -> Self {
        let max = |it: &mut dyn Iterator<Item = f64>| it.reduce(f64::max);
        Self {
            lead_outer_force_n: max(&mut grid.iter().filter_map(|s| s.lead_outer_force_n)),
            lead_outer_l_over_v: max(&mut grid.iter().filter_map(|s| s.lead_outer_l_over_v)),
            flanging_work_n: max(&mut grid.iter().filter_map(|s| s.flanging_work_n)),
            flange_force_n: max(&mut grid
                .iter()
                .flat_map(|s| s.wheels.iter())
                .filter(|w| w.flange)
                .map(|w| w.lateral_n)),
            l_over_v: max(&mut grid
                .iter()
                .flat_map(|s| s.wheels.iter())
                .filter_map(|w| w.l_over_v)),
        }
    }
}

/// What `--json` prints: the run's peaks, checks, events and work, SI.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Status in words.
    pub status: String,
    /// `true` when the run reached the end of its distance.
    pub completed: bool,
    /// Integration method.
    pub integrator: Integrator,
    /// Largest lateral force of a wheel in flange contact on its rail (outward), N.
    pub peak_flange_force_n: Option<f64>,
    /// Largest L/V of any wheel (lateral force outward over vertical load).
    pub peak_l_over_v: Option<f64>,
    /// Largest work at the flanging (leading outer) wheel, N.
    pub max_flanging_work_n: Option<f64>,
    /// Largest lateral force of the leading outer wheel on its rail, N.
    pub peak_lead_outer_force_n: Option<f64>,
    /// Steady state of the final section: leading outer wheel lateral force, N.
    pub steady_lead_outer_force_n: Option<f64>,
    /// Steady state of the final section: flanging-wheel work, N.
    pub steady_flanging_work_n: Option<f64>,
    /// The last state against the steady solution.
    pub final_state_matches_steady: Option<FinalCheck>,
    /// Events.
    pub events: Vec<Event>,
    /// Work and speed.
    pub stats: RunStats,
    /// Simulated time, s.
    pub simulated_s: f64,
}

impl Run {
    /// `true` when the run reached the end of the route.
    pub fn completed(&self) -> bool {
        self.status.is_completed()
    }

    /// Largest leading outer wheel lateral force of the run, N (over the event grid).
    pub fn peak_lead_outer_force_n(&self) -> Option<f64> {
        self.peaks.lead_outer_force_n
    }

    /// Largest L/V of the leading outer wheel in the run (over the event grid).
    pub fn peak_lead_outer_l_over_v(&self) -> Option<f64> {
        self.peaks.lead_outer_l_over_v
    }

    /// Largest work at the flanging wheel of the run, N (over the event grid).
    pub fn peak_flanging_work_n(&self) -> Option<f64> {
        self.peaks.flanging_work_n
    }

    /// Largest lateral force of a wheel in flange contact, N (over the event grid).
    pub fn peak_flange_force_n(&self) -> Option<f64> {
        self.peaks.flange_force_n
    }

    /// Largest L/V of any wheel (over the event grid).
    pub fn peak_l_over_v(&self) -> Option<f64> {
        self.peaks.l_over_v
    }

    /// Work and speed.
    pub fn stats(&self) -> RunStats {
        RunStats {
            integration: self.statistics,
            wall_time_s: self.elapsed_s,
            real_time_factor: self.simulated_s / self.elapsed_s.max(1e-9),
        }
    }

    /// The summary (no result numbers when the run did not complete: a stopped run's peaks
    /// would be those of the part it ran).
    pub fn summary(&self) -> Summary {
        let done = self.completed();
        let keep = |v: Option<f64>| if done { v } else { None };
        Summary {
            status: self.status.to_string(),
            completed: done,
            integrator: self.integrator,
            peak_flange_force_n: keep(self.peak_flange_force_n()),
            peak_l_over_v: keep(self.peak_l_over_v()),
            max_flanging_work_n: keep(self.peak_flanging_work_n()),
            peak_lead_outer_force_n: keep(self.peak_lead_outer_force_n()),
            steady_lead_outer_force_n: self
                .steady
                .converged
                .then(|| self.steady.lead().map(|w| w.outer_wheel_lateral_n))
                .flatten(),
            steady_flanging_work_n: self
                .steady
                .converged
                .then_some(self.steady.flanging_wheel_work_n)
                .flatten(),
            final_state_matches_steady: self.final_check.clone(),
            events: self.events.clone(),
            stats: self.stats(),
            simulated_s: self.simulated_s,
        }
    }
}

/// The irregularity inputs of a run: which slots, sampled where.
struct Irregularities<'a> {
    inputs: Vec<IrregularityInput>,
    source: Option<&'a dyn RailIrregularity>,
}

impl Irregularities<'_> {
    /// Write the irregularity inputs at vehicle position `s`, speed `v` into `u`.
    fn fill(&self, x_body: &[f64], s: f64, v: f64, u: &mut [f64]) -> Result<(), TrackError> {
        let Some(irr) = self.source else {
            for i in &self.inputs {
                u[i.slot] = 0.0;
            }
            return Ok(());
        };
        for i in &self.inputs {
            let o = irr.rails(s + x_body[i.body])?;
            u[i.slot] = match (i.rail, i.rate) {
                (Rail::Left, false) => o.left,
                (Rail::Right, false) => o.right,
                (Rail::Left, true) => v * o.left_slope,
                (Rail::Right, true) => v * o.right_slope,
            };
        }
        Ok(())
    }
}

/// All track inputs of `info` at vehicle position `s`: route, then irregularities (other user
/// inputs zero).
#[allow(clippy::too_many_arguments)]
fn track_inputs(
    route: &Route,
    info: &ModelInfo,
    x_body: &[f64],
    irr: &Irregularities<'_>,
    s: f64,
    v: f64,
    u: &mut [f64],
) -> Result<(), TrackError> {
    fill_inputs(route, info, x_body, s, v, 0.0, &|_| Some(0.0), u)?;
    irr.fill(x_body, s, v, u)
}

/// Integrate a curve entry on smooth track.
pub fn curve_entry(
    model: &dyn Model,
    setup: &ContactSetup,
    run: &CurveEntry,
) -> Result<Run, SimulateError> {
    curve_entry_on(model, setup, run, None)
}

/// Integrate a curve entry over track irregularities, fed into the model's irregularity inputs
/// (module docs).
pub fn curve_entry_on(
    model: &dyn Model,
    setup: &ContactSetup,
    run: &CurveEntry,
    irregularity: Option<&dyn RailIrregularity>,
) -> Result<Run, SimulateError> {
    if !(run.output_every_m.is_finite() && run.output_every_m > 0.0) {
        return Err(SimulateError::InvalidSetting {
            name: "output_every_m",
            value: run.output_every_m,
            reason: "must be positive and finite",
        });
    }
    drive_on(model, setup, &run.drive(), irregularity)
}

/// Integrate a [`Drive`] on smooth track.
pub fn drive(model: &dyn Model, setup: &ContactSetup, drive: &Drive) -> Result<Run, SimulateError> {
    drive_on(model, setup, drive, None)
}

/// Check a drive's settings against the route and the model; the route with room for the
/// whole vehicle at both ends.
pub(crate) fn prepare_route(drive: &Drive, x_max: f64) -> Result<Route, SimulateError> {
    let bad = |name: &'static str, value: f64, reason: &'static str| {
        Err(SimulateError::InvalidSetting {
            name,
            value,
            reason,
        })
    };
    if !(drive.speed.is_finite() && drive.speed > 0.0) {
        return bad(
            "speed_mps",
            drive.speed,
            "must be positive and finite (m/s)",
        );
    }
    if drive.speed > MAX_SPEED_MPS {
        return bad(
            "speed_mps",
            drive.speed,
            "is above 200 m/s (656 ft/s, 720 km/h), beyond any rail vehicle",
        );
    }
    if drive.sections.is_empty() {
        return Err(SimulateError::Route(TrackError::EmptyRoute));
    }
    let length: f64 = drive.sections.iter().map(Section::length).sum();
    if !(length.is_finite() && length <= MAX_ROUTE_M) {
        return bad(
            "track",
            length,
            "is longer than 100 km: choose shorter segments",
        );
    }
    if !(drive.distance_m.is_finite() && drive.distance_m > 0.0) {
        return bad(
            "distance_m",
            drive.distance_m,
            "must be positive and finite",
        );
    }
    if drive.distance_m > length * (1.0 + 1e-12) {
        return bad(
            "distance_m",
            drive.distance_m,
            "is longer than the route: lengthen the last segment or run a shorter distance",
        );
    }
    let every = drive.output_every_m;
    if !(every.is_finite() && every > 0.0) {
        return bad("every_m", every, "must be positive and finite");
    }
    if drive.distance_m / every > MAX_SAMPLES {
        return bad(
            "every_m",
            every,
            "gives more than 1e6 samples over the route: choose a larger interval",
        );
    }
    let ev = &drive.events;
    if !(ev.resolution_m.is_finite() && ev.resolution_m > 0.0) {
        return bad(
            "event_resolution_m",
            ev.resolution_m,
            "must be positive and finite",
        );
    }
    if !(ev.unload_fraction.is_finite() && (0.0..1.0).contains(&ev.unload_fraction)) {
        return bad(
            "unload_fraction",
            ev.unload_fraction,
            "must be at least 0 and below 1 (a fraction of the static wheel load)",
        );
    }
    let it = &drive.integrator;
    for (name, v) in [
        ("rtol", it.rtol),
        ("atol", it.atol),
        ("atol_rate", it.atol_rate),
        ("atol_rate", it.rough_atol_rate),
        ("max_step", it.max_step),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return bad(name, v, "must be positive and finite");
        }
    }
    if it.rtol >= 1.0 {
        return bad("rtol", it.rtol, "must be below 1");
    }
    if it.method == Integrator::Rk4 {
        if !(it.dt.is_finite() && it.dt > 0.0) {
            return bad("dt", it.dt, "must be positive and finite (s)");
        }
        if drive.distance_m / drive.speed / it.dt > MAX_RK4_STEPS {
            return bad(
                "dt",
                it.dt,
                "gives more than 2e7 rk4 steps over the run: choose a larger step or a shorter run",
            );
        }
    }
    // Room for the whole vehicle: the first section extended backwards (a spiral starts from
    // zero curvature, so a tangent is put before it), the last extended forwards (after a
    // spiral, which ends at zero curvature, a tangent).
    let room = x_max + 1.0;
    let mut sections = drive.sections.clone();
    match sections[0] {
        Section::Spiral { .. } => sections.insert(0, Section::Tangent { length: room }),
        Section::Tangent { ref mut length } | Section::Curve { ref mut length, .. } => {
            *length += room
        }
    }
    let last = sections.len() - 1;
    match sections[last] {
        Section::Spiral { .. } => sections.push(Section::Tangent { length: room }),
        Section::Tangent { ref mut length } | Section::Curve { ref mut length, .. } => {
            *length += room
        }
    }
    let mut b = Route::builder().start_at(-room);
    for s in sections {
        b = b.section(s);
    }
    Ok(b.build()?)
}

/// Integrate a [`Drive`] over track irregularities, if given, fed into the model's
/// irregularity inputs (module docs).
pub fn drive_on(
    model: &dyn Model,
    setup: &ContactSetup,
    drive: &Drive,
    irregularity: Option<&dyn RailIrregularity>,
) -> Result<Run, SimulateError> {
    drive_with(model, setup, drive, irregularity, GridPath::Fast)
}

/// How the contact outputs are evaluated at the event-grid points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum GridPath {
    /// The block's outputs and patch states into one reused buffer
    /// ([`WheelRailBlock::outputs_and_patches`], [`wheel_samples_of`]).
    Fast,
    /// The full per-patch report of each block and [`wheel_samples`] (the straightforward
    /// path, kept as the reference of the fast one in the tests).
    #[cfg_attr(not(test), allow(dead_code))]
    Reference,
}

/// [`drive_on`] with the grid evaluated along `path`.
fn drive_with(
    model: &dyn Model,
    setup: &ContactSetup,
    drive: &Drive,
    irregularity: Option<&dyn RailIrregularity>,
    path: GridPath,
) -> Result<Run, SimulateError> {
    let info = model.info().clone();
    let x_body = model.body_positions();
    let x_max = x_body.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let route = prepare_route(drive, x_max)?;
    let first_len = drive.sections[0].length();
    let faded = irregularity.map(|inner| FadeIn {
        inner,
        start: x_max,
        length: first_len.max(1.0),
    });
    let irr = Irregularities {
        inputs: irregularity_inputs(&info)?,
        source: faded.as_ref().map(|f| f as &dyn RailIrregularity),
    };
    let n = info.n_dof();
    let speed = drive.speed;
    let t_end = drive.distance_m / speed;

    // The steady state of the start (for `Initial::Steady`) and of the final section.
    let case_at = |s: f64| -> Result<CurveCase, SimulateError> {
        Ok(CurveCase {
            curvature: route.curvature(s)?,
            cant: route.cant(s)?,
            speed,
        })
    };
    let mut x0 = vec![0.0; 2 * n];
    if drive.initial == Initial::Steady {
        let start = solve(
            model,
            setup,
            &case_at(0.0)?,
            None,
            &SteadySettings::default(),
        )?;
        if !start.converged {
            return Err(SimulateError::NoInitialEquilibrium {
                status: start.status.to_string(),
            });
        }
        let (q, qd) = model.split_steady(&start.z());
        x0[..n].copy_from_slice(&q);
        x0[n..].copy_from_slice(&qd);
    }
    for p in &drive.perturb {
        let Some(i) = info.dof_index(&p.dof) else {
            return Err(SimulateError::UnknownDof {
                name: p.dof.clone(),
                known: info
                    .dofs
                    .iter()
                    .map(|d| d.name.clone())
                    .collect::<Vec<_>>()
                    .join(", "),
            });
        };
        x0[if p.rate { n + i } else { i }] += p.value;
    }

    let fill =
        |t: f64, u: &mut [f64]| track_inputs(&route, &info, &x_body, &irr, speed * t, speed, u);
    let mut ode = ModelOde::new(model, fill);
    // The event grid: the output interval divided evenly to at most the event resolution;
    // samples are every `per`-th grid point.
    let per = (drive.output_every_m / drive.events.resolution_m)
        .ceil()
        .clamp(1.0, 1e6) as usize;
    let per = per
        .min(((2.0 * MAX_SAMPLES) / (drive.distance_m / drive.output_every_m).max(1.0)) as usize)
        .max(1);
    let dt_grid = drive.output_every_m / per as f64 / speed;
    let mut times: Vec<f64> = (0..)
        .map(|k| k as f64 * dt_grid)
        .take_while(|t| *t <= t_end * (1.0 + 1e-12))
        .collect();
    if let Some(last) = times.last_mut() {
        if (t_end - *last).abs() < 1e-9 * t_end {
            *last = t_end;
        }
    }
    let it = &drive.integrator;
    let adaptive = AdaptiveSettings {
        rtol: it.rtol,
        atol: it.atol,
        atol_components: (0..2 * n)
            .map(|i| {
                if i < n {
                    it.atol
                } else if irregularity.is_some() {
                    it.rough_atol_rate
                } else {
                    it.atol_rate
                }
            })
            .collect(),
        max_step: Some(it.max_step),
        ..AdaptiveSettings::default()
    };
    let method = match it.method {
        Integrator::Rodas3 => Method::Rosenbrock(adaptive),
        Integrator::Dopri5 => Method::DormandPrince(adaptive),
        Integrator::Rk4 => Method::Rk4(Rk4Settings { step: it.dt }),
    };
    let clock = Instant::now();
    let sol = integrate(&mut ode, 0.0, t_end, &x0, &method, &Output::Times(times))?;
    let elapsed_s = clock.elapsed().as_secs_f64();

    // Wheelsets ordered leading first, each with its contact block.
    let mut ws: Vec<usize> = (0..info.bodies.len())
        .filter(|&b| info.bodies[b].wheelset)
        .collect();
    ws.sort_by(|a, b| x_body[*b].total_cmp(&x_body[*a]));
    let dof = |b: usize, k: DofKind| info.dofs.iter().position(|d| d.body == b && d.kind == k);
    let mut blocks: Vec<(usize, WheelRailBlock)> = Vec::new();
    for &w in &ws {
        if let Some(i) = info.externals.iter().position(|e| e.body == Some(w)) {
            blocks.push((i, setup.block_for(&info.externals[i])?));
        }
    }
    let outer_side = OuterSide::new(&drive.sections);
    let x_lead = ws.first().map(|&b| x_body[b]).unwrap_or(0.0);
    let mu_flange = {
        let o = setup.options();
        o.flange_friction.unwrap_or(o.friction)
    };
    // Per wheelset (leading first) the indices of its lateral and yaw DOFs.
    let ws_dofs: Vec<(Option<usize>, Option<usize>)> = ws
        .iter()
        .map(|&b| (dof(b, DofKind::Lateral), dof(b, DofKind::Yaw)))
        .collect();
    let wheel_names: Vec<String> = ws
        .iter()
        .filter(|&&b| info.externals.iter().any(|e| e.body == Some(b)))
        .flat_map(|&b| {
            let n = &info.bodies[b].name;
            [format!("{n} left"), format!("{n} right")]
        })
        .collect();
    let wheel_x: Vec<f64> = ws
        .iter()
        .filter(|&&b| info.externals.iter().any(|e| e.body == Some(b)))
        .flat_map(|&b| [x_body[b], x_body[b]])
        .collect();
    // The grid is evaluated one point at a time into one reused `Sample`; the fast path finds
    // the events and peaks as it goes and keeps only the output samples, the reference path
    // keeps every point and finds them over the whole grid afterwards.
    let n_grid = sol.t.len();
    let kept = |k: usize| k.is_multiple_of(per) || k + 1 == n_grid && sol.status.is_completed();
    let mut contact_events =
        events::ContactEvents::new(&wheel_names, &wheel_x, &drive.events, mu_flange);
    let mut breakaway_events = events::BreakawayEvents::new(&info.breakaways);
    let mut peaks = Peaks::default();
    let mut grid: Vec<Sample> = Vec::new();
    let mut samples: Vec<Sample> = Vec::with_capacity(n_grid / per + 2);
    let mut u = vec![0.0; info.n_inputs()];
    // Every slot's block inputs, flat (`Model::external_inputs_into`: no allocation per point),
    // slot `k` at `offsets[k]..offsets[k + 1]`.
    let mut offsets = vec![0usize];
    for e in &info.externals {
        offsets.push(offsets.last().copied().unwrap_or(0) + e.n_inputs);
    }
    let mut xs = vec![0.0; offsets.last().copied().unwrap_or(0)];
    let mut patches = Vec::with_capacity(4);
    let mut cur = Sample {
        t: 0.0,
        s: 0.0,
        wheelsets: Vec::with_capacity(ws_dofs.len()),
        lead_outer_force_n: None,
        flanging_work_n: None,
        lead_outer_l_over_v: None,
        wheels: Vec::with_capacity(2 * blocks.len()),
        breakaway_ratio: Vec::with_capacity(info.breakaways.len()),
    };
    for (k, (t, x)) in sol.t.iter().zip(&sol.x).enumerate() {
        let (q, qd) = x.split_at(n);
        let s = speed * t;
        let outer = outer_side.at(s + x_lead);
        cur.wheels.clear();
        let inputs_ok = track_inputs(&route, &info, &x_body, &irr, s, speed, &mut u).is_ok()
            && model.external_inputs_into(q, qd, &u, &mut xs).is_ok();
        let mut lead = None;
        if inputs_ok {
            for (b, (slot, block)) in blocks.iter().enumerate() {
                let x = &xs[offsets[*slot]..offsets[*slot + 1]];
                let pair = match path {
                    GridPath::Fast => block
                        .outputs_and_patches(x, &mut patches)
                        .map(|out| wheel_samples_of(&out, x, &patches)),
                    GridPath::Reference => block.evaluate_patches(x).map(|rep| wheel_samples(&rep)),
                };
                let Ok(pair) = pair else {
                    cur.wheels.clear();
                    lead = None;
                    break;
                };
                if b == 0 {
                    let w = if outer == Side::Left {
                        pair[0]
                    } else {
                        pair[1]
                    };
                    lead = Some((w.lateral_n, w.work_n, w.l_over_v));
                }
                cur.wheels.extend(pair);
            }
        }
        cur.breakaway_ratio.clear();
        if let Ok(v) = model.breakaway_states(q, qd, &u) {
            cur.breakaway_ratio.extend(v.iter().map(|(d, l)| {
                if *l > 0.0 {
                    d.abs() / l
                } else {
                    f64::INFINITY
                }
            }));
        }
        cur.wheelsets.clear();
        cur.wheelsets.extend(ws_dofs.iter().map(|&(y, yaw)| {
            (
                y.map(|i| q[i]).unwrap_or(0.0),
                yaw.map(|i| q[i]).unwrap_or(0.0),
            )
        }));
        cur.t = *t;
        cur.s = s;
        cur.lead_outer_force_n = lead.map(|l| l.0);
        cur.flanging_work_n = lead.map(|l| l.1);
        cur.lead_outer_l_over_v = lead.and_then(|l| l.2);
        match path {
            GridPath::Fast => {
                contact_events.push(&cur);
                breakaway_events.push(&cur);
                peaks.push(&cur);
                if kept(k) {
                    samples.push(cur.clone());
                }
            }
            GridPath::Reference => grid.push(cur.clone()),
        }
    }
    let mut events = match path {
        GridPath::Fast => {
            let mut events = contact_events.finish();
            events.extend(breakaway_events.finish());
            events
        }
        GridPath::Reference => {
            let mut events =
                events::detect(&grid, &wheel_names, &wheel_x, &drive.events, mu_flange);
            events.extend(events::breakaways(&grid, &info.breakaways));
            peaks = Peaks::of(&grid);
            samples = grid
                .into_iter()
                .enumerate()
                .filter(|(k, _)| kept(*k))
                .map(|(_, s)| s)
                .collect();
            events
        }
    };
    events.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));

    // The steady state of the final section, and the last state against it.
    let final_case = case_at(drive.distance_m)?;
    let steady = solve(model, setup, &final_case, None, &SteadySettings::default())?;
    let final_check = final_check(
        model,
        &drive.sections,
        drive.distance_m,
        x_body.iter().fold(0.0f64, |m, x| m.max(-x)),
        &steady,
        sol.status.is_completed().then_some(sol.x_last.as_slice()),
        samples.last().and_then(|s| s.lead_outer_force_n),
    );
    let simulated_s = if sol.status.is_completed() {
        t_end
    } else {
        sol.t_last
    };
    Ok(Run {
        status: sol.status,
        names: ws.iter().map(|&b| info.bodies[b].name.clone()).collect(),
        breakaways: info.breakaways.clone(),
        samples,
        steady,
        statistics: sol.statistics,
        simulated_s,
        elapsed_s,
        integrator: it.method,
        events,
        peaks,
        final_check,
    })
}

/// Per-wheel states (left, right) from a block's outputs, its inputs `x` and its patch states
/// ([`WheelRailBlock::outputs_and_patches`]): the values of [`wheel_samples`] of the full
/// report (the wheel's lateral force is the block's rail-force output, its vertical load the
/// load input), without the report.
fn wheel_samples_of(outputs: &[f64], x: &[f64], patches: &[PatchReport]) -> [WheelSample; 2] {
    use railcurve_runtime::contact::block::{input, output};
    let one = |side: Side| {
        let (lateral_force, vertical) = if side == Side::Left {
            (outputs[output::RAIL_LEFT_FORCE_Y], x[input::LOAD_LEFT])
        } else {
            (outputs[output::RAIL_RIGHT_FORCE_Y], x[input::LOAD_RIGHT])
        };
        let outward = if side == Side::Left { 1.0 } else { -1.0 };
        let lateral = lateral_force * outward;
        let own = || patches.iter().filter(move |p| p.side == side);
        let (mut has_flange_patch, mut has_tread, mut angle) = (false, false, 0.0f64);
        for p in own() {
            if p.normal_force > 0.0 {
                has_flange_patch |= p.patch == PatchKind::Flange;
                has_tread |= p.patch == PatchKind::Tread && !p.lifted;
                angle = angle.max(p.contact_angle.abs());
            }
        }
        WheelSample {
            lateral_n: lateral + 0.0,
            vertical_n: vertical,
            l_over_v: (vertical > 0.0).then(|| lateral / vertical),
            work_n: own().map(|p| p.work).sum(),
            contact_angle_rad: angle,
            flange: has_flange_patch || angle >= FLANGE_ANGLE_RAD,
            two_point: has_flange_patch && has_tread,
        }
    };
    [one(Side::Left), one(Side::Right)]
}

/// Per-wheel states of a contact report (left, right).
pub(crate) fn wheel_samples(rep: &ContactReport) -> [WheelSample; 2] {
    let one = |side: Side| {
        let w = rep.wheels.iter().find(|w| w.side == side);
        let outward = if side == Side::Left { 1.0 } else { -1.0 };
        let patches = || {
            rep.patches
                .iter()
                .filter(move |p| p.side == side && p.normal_force > 0.0)
        };
        let has_flange_patch = patches().any(|p| p.patch == PatchKind::Flange);
        let has_tread = patches().any(|p| p.patch == PatchKind::Tread && !p.lifted);
        let angle = patches()
            .map(|p| p.contact_angle.abs())
            .fold(0.0f64, f64::max);
        let (lateral, vertical) = w
            .map(|w| (w.lateral_force * outward, w.vertical_load))
            .unwrap_or((0.0, 0.0));
        WheelSample {
            lateral_n: lateral + 0.0,
            vertical_n: vertical,
            l_over_v: (vertical > 0.0).then(|| lateral / vertical),
            work_n: rep
                .patches
                .iter()
                .filter(|p| p.side == side)
                .map(|p| p.work)
                .sum(),
            contact_angle_rad: angle,
            flange: has_flange_patch || angle >= FLANGE_ANGLE_RAD,
            two_point: has_flange_patch && has_tread,
        }
    };
    [one(Side::Left), one(Side::Right)]
}

/// The outer rail along a route: that of the curve at `s`; on tangent track, of the last curve
/// passed, else of the next one (right if the route has no curve).
struct OuterSide {
    curves: Vec<(f64, f64, f64)>,
}

impl OuterSide {
    fn new(sections: &[Section]) -> Self {
        let mut s0 = 0.0;
        let mut curves = Vec::new();
        for s in sections {
            if let Section::Curve { curvature, .. } = s {
                curves.push((s0, s0 + s.length(), curvature.signum()));
            }
            s0 += s.length();
        }
        Self { curves }
    }

    /// The outer side at `s`.
    fn at(&self, s: f64) -> Side {
        let sign = self
            .curves
            .iter()
            .rev()
            .find(|c| c.0 <= s)
            .or(self.curves.first())
            .map_or(1.0, |c| c.2);
        if sign >= 0.0 {
            Side::Left
        } else {
            Side::Right
        }
    }
}

/// [`FinalCheck`] when the route ends on a constant section with the whole vehicle on it.
fn final_check(
    model: &dyn Model,
    sections: &[Section],
    distance_m: f64,
    rear_m: f64,
    steady: &SteadyResult,
    x_last: Option<&[f64]>,
    last_force: Option<f64>,
) -> Option<FinalCheck> {
    let x_last = x_last?;
    if !steady.converged {
        return None;
    }
    // The section under the reference point at the end, and its start.
    let mut s0 = 0.0;
    let mut last = None;
    for s in sections {
        if distance_m <= s0 + s.length() + 1e-9 {
            last = Some((s0, s));
            break;
        }
        s0 += s.length();
    }
    let (start, section) = last?;
    if matches!(section, Section::Spiral { .. }) {
        return None;
    }
    let settled = distance_m - rear_m - start;
    if settled <= 0.0 {
        return None;
    }
    let info = model.info();
    let n = info.n_dof();
    let (q, qd) = model.split_steady(&steady.z());
    // Largest steady value per kind (position m, angle rad, spin rate rad/s), floor 1e-6.
    let kind = |k: DofKind| match k {
        DofKind::Spin => 2,
        k if k.unit() == "m" => 0,
        _ => 1,
    };
    let mut scale = [1e-6f64; 3];
    for (i, d) in info.dofs.iter().enumerate() {
        let v = if d.kind.is_cyclic() { qd[i] } else { q[i] };
        scale[kind(d.kind)] = scale[kind(d.kind)].max(v.abs());
    }
    let (mut worst, mut worst_dof) = (0.0f64, String::new());
    for (i, d) in info.dofs.iter().enumerate() {
        let diff = if d.kind.is_cyclic() {
            (x_last[n + i] - qd[i]).abs()
        } else {
            (x_last[i] - q[i]).abs()
        } / scale[kind(d.kind)];
        if diff > worst {
            worst = diff;
            worst_dof = d.name.clone();
        }
    }
    let force = steady.lead().map(|w| w.outer_wheel_lateral_n);
    let rel_force = match (last_force, force) {
        (Some(a), Some(b)) => Some((a - b).abs() / b.abs().max(1.0)),
        _ => None,
    };
    let tol = FINAL_MATCH_TOLERANCE;
    Some(FinalCheck {
        settled_over_m: settled,
        relative_state_difference: worst,
        worst_dof,
        relative_force_difference: rel_force,
        tolerance: tol,
        matches: worst <= tol && rel_force.is_none_or(|r| r <= tol),
    })
}

impl crate::setup::Assembly {
    /// A curve entry of this model, over `irregularity` if given ([`curve_entry_on`]).
    pub fn curve_entry(
        &self,
        run: &CurveEntry,
        irregularity: Option<&dyn RailIrregularity>,
    ) -> Result<Run, SimulateError> {
        curve_entry_on(self.model.as_ref(), &self.contact, run, irregularity)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use railcurve_runtime::track::irregularity::RailOffsets;
    use railcurve_runtime::InputSlot;

    /// A rail irregularity that is the distance itself (offset = s), to see where each input
    /// is sampled.
    struct Ramp;
    impl RailIrregularity for Ramp {
        fn rails(&self, s: f64) -> Result<RailOffsets, TrackError> {
            Ok(RailOffsets {
                left: s,
                right: -s,
                left_slope: 1.0,
                right_slope: -1.0,
            })
        }
    }

    /// The largest relative difference between two JSON trees of the same shape (numbers
    /// compared as `|a − b| / max(|a|, |b|, 1e-300)`), skipping the keys in `skip`; `None`
    /// when the shapes or any non-number differ.
    fn max_rel_diff(a: &serde_json::Value, b: &serde_json::Value, skip: &[&str]) -> Option<f64> {
        use serde_json::Value as V;
        match (a, b) {
            (V::Number(x), V::Number(y)) => {
                let (x, y) = (x.as_f64()?, y.as_f64()?);
                Some(if x == y {
                    0.0
                } else {
                    (x - y).abs() / x.abs().max(y.abs()).max(1e-300)
                })
            }
            (V::Array(x), V::Array(y)) if x.len() == y.len() => x
                .iter()
                .zip(y)
                .try_fold(0.0f64, |m, (x, y)| Some(m.max(max_rel_diff(x, y, skip)?))),
            (V::Object(x), V::Object(y)) if x.len() == y.len() => {
                x.iter().try_fold(0.0f64, |m, (k, vx)| {
                    if skip.contains(&k.as_str()) {
                        return Some(m);
                    }
                    Some(m.max(max_rel_diff(vx, y.get(k)?, skip)?))
                })
            }
            (x, y) => (x == y).then_some(0.0),
        }
    }

    /// The event grid's fast path (one reused patch buffer, `wheel_samples_of`; events and
    /// peaks found point by point, only the output samples kept) gives the whole run of the
    /// straightforward path (the full contact report of every block at every grid point,
    /// `wheel_samples`, every point kept and the events and peaks found over the whole grid
    /// afterwards) on the seed's baseline entry, truck and full vehicle, and on a reverse
    /// curve (right, then left through a reverse spiral: flange contact taken up, left and
    /// taken up on the other rail) with the truck: every sample, event, peak, the steady
    /// reference and the final check to 1e-9 relative (they are the same arithmetic, so in
    /// fact equal); only the measured wall-clock time differs. The runs pass through
    /// two-point contact, so the flange patches are covered.
    #[test]
    fn fast_event_grid_equals_the_reference_path() {
        let entry = EntrySpec {
            speed_fps: Some(45.0),
            ..EntrySpec::default()
        };
        let reverse = DriveSpec {
            entry: entry.clone(),
            track: Some(
                "tangent:10m,spiral:150ft,curve:10deg:30m:se=6in,spiral:150ft,curve:10deg:40m:left:se=6in"
                    .into(),
            ),
            ..DriveSpec::default()
        }
        .resolve()
        .unwrap();
        let baseline = entry.resolve().unwrap().drive();
        let cases = [
            ("conventional", &baseline),
            ("vehicle-conventional", &baseline),
            ("conventional", &reverse),
        ];
        for (model, drive) in cases {
            let asm = crate::setup::SetupSpec::builtin(model)
                .build(&crate::setup::TableCache::new())
                .unwrap();
            let (m, setup) = (asm.model.as_ref(), &asm.contact);
            let run = |path| drive_with(m, setup, drive, None, path).unwrap();
            let (fast, reference) = (run(GridPath::Fast), run(GridPath::Reference));
            assert!(fast.completed(), "{model}: {}", fast.status);
            assert!(
                fast.samples
                    .iter()
                    .any(|s| s.wheels.iter().any(|w| w.two_point)),
                "{model}: the entry reaches two-point contact"
            );
            assert!(!fast.events.is_empty(), "{model}: events found");
            if std::ptr::eq(drive, &reverse) {
                // Flange contact on both rails: onsets on a left and on a right wheel.
                for side in ["left", "right"] {
                    assert!(
                        fast.events
                            .iter()
                            .any(|e| e.kind == EventKind::FlangeContactOnset
                                && e.wheel.ends_with(side)),
                        "{model}: flange contact on the {side} rail: {:?}",
                        fast.events
                    );
                }
            }
            let (a, b) = (
                serde_json::to_value(&fast).unwrap(),
                serde_json::to_value(&reference).unwrap(),
            );
            let d = max_rel_diff(&a, &b, &["elapsed_s"]);
            assert!(
                d.is_some_and(|d| d <= 1e-9),
                "{model}: fast and reference runs differ ({d:?})"
            );
            // The comparison can fail: a changed peak is seen.
            let mut changed = b.clone();
            changed["peaks"]["lead_outer_force_n"] =
                serde_json::json!(fast.peaks.lead_outer_force_n.unwrap() * (1.0 + 1e-8));
            assert!(max_rel_diff(&a, &changed, &["elapsed_s"]).is_some_and(|d| d > 1e-9));
        }
    }

    /// Every irregularity input of the full vehicle is sampled at its own wheelset's position:
    /// with the offset equal to the distance, `irr_left_front_lead` at vehicle position `s`
    /// equals `s + x(ws[front, lead])` — four different values for the four axles (they were
    /// all sampled at the car centre when the body lookup missed `ws[front, lead]`).
    #[test]
    fn each_axle_sees_the_irregularity_at_its_own_position() {
        let m = (railcurve_models::find("vehicle-conventional")
            .unwrap()
            .build)();
        let info = m.info().clone();
        let x = m.body_positions();
        let route = Route::builder()
            .start_at(-100.0)
            .tangent(400.0)
            .build()
            .unwrap();
        let irr = Irregularities {
            inputs: irregularity_inputs(&info).unwrap(),
            source: Some(&Ramp),
        };
        let mut u = vec![0.0; info.n_inputs()];
        let s = 50.0;
        track_inputs(&route, &info, &x, &irr, s, 10.0, &mut u).unwrap();
        let mut seen = std::collections::BTreeSet::new();
        for i in &irr.inputs {
            let expect = s + x[i.body];
            let got = u[i.slot];
            match (i.rail, i.rate) {
                (Rail::Left, false) => assert_eq!(got, expect),
                (Rail::Right, false) => assert_eq!(got, -expect),
                (Rail::Left, true) => assert_eq!(got, 10.0),
                (Rail::Right, true) => assert_eq!(got, -10.0),
            }
            if i.rail == Rail::Left && !i.rate {
                seen.insert(got.to_bits());
            }
        }
        assert_eq!(seen.len(), 4, "four axles, four positions");
        // The truck centres are ±l_s and the axles ±a about them: the front truck's lead axle
        // leads the vehicle.
        let lead = irr
            .inputs
            .iter()
            .find(|i| matches!(&info.inputs[i.slot], InputSlot::User { name, .. } if name == "irr_left_front_lead"))
            .unwrap();
        assert!(x[lead.body] > 5.0, "{}", x[lead.body]);
    }
}
