//! Dynamic curving (the seed's §2.7.1 and chapter 5): time integration of a model with its
//! contact blocks along a route — tangent, entry spiral (linear ramps of curvature and
//! superelevation), constant curve — at constant speed, with the linearly implicit Rosenbrock
//! method Rodas3 on the exact Jacobians (the creep forces make the equations stiff at low speed).
//! The vehicle starts centred at rest relative to the track on the tangent.
//!
//! Track irregularities enter through the model's irregularity inputs (the contract of
//! [`crate::contracts::irregularity_inputs`]: `irr_left_front_lead` is sampled at the wheelset
//! `ws[front, lead]`, at its own position along the route). They are faded in with a raised
//! cosine ([`FadeIn`]) over the tangent (at least 1 m), from where the leading axle stands at the start, so that
//! the vehicle, started centred on design track, starts in equilibrium (without the fade a rail
//! offset at the first axle is an initial flange penetration: forces of MN at t = 0). An input that cannot be computed —
//! a body beyond the route, an irregularity file that does not cover it — stops the integration
//! with [`IntegrationStatus::InputFailed`], reported, never replaced by zero.
//!
//! Outputs (SI): per wheelset lateral displacement and angle of attack, the leading outer wheel's
//! lateral force on the rail and the work at the flanging wheel, against distance; and the
//! steady-state solution on the curve for comparison (the seed's Table 5.1).

use crate::contracts::{irregularity_inputs, ContractError, IrregularityInput, Rail};
use crate::setup::{ContactError, ContactSetup};
use crate::steady::{solve, CurveCase, SteadyError, SteadyResult, SteadySettings};
use railcurve_runtime::contact::block::WheelRailBlock;
use railcurve_runtime::integrate::{
    rosenbrock, AdaptiveSettings, IntegrateError, IntegrationStatistics, IntegrationStatus,
    ModelOde, Output,
};
use railcurve_runtime::track::inputs::fill_inputs;
use railcurve_runtime::track::irregularity::{FadeIn, RailIrregularity};
use railcurve_runtime::track::route::Route;
use railcurve_runtime::track::TrackError;
use railcurve_runtime::{DofKind, Model, ModelInfo};
use serde::Serialize;
use std::time::Instant;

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
        let k = tg::curvature_from_degree(
            positive("curve_deg", self.curve_deg, baseline::CURVE_DEG)?,
            tg::DegreeDefinition::Chord,
            tg::CurveDirection::Right,
        )?;
        let cant = tg::superelevation_from_inches(
            self.superelevation_in
                .unwrap_or(baseline::SUPERELEVATION_IN),
            self.rail_spacing_m.unwrap_or(tg::STANDARD_RAIL_SPACING),
        )?;
        let speed = match (self.speed_fps, self.speed_mps) {
            (Some(_), Some(_)) => {
                return Err(SimulateError::InvalidSetting {
                    name: "speed_fps",
                    value: f64::NAN,
                    reason: "give speed_fps or speed_mps, not both",
                })
            }
            (Some(v), None) => positive("speed_fps", Some(v), 0.0)? * crate::units::MPS_PER_FPS,
            (None, Some(v)) => positive("speed_mps", Some(v), 0.0)?,
            (None, None) => tg::balance_speed(k, cant)?,
        };
        if speed > MAX_SPEED_MPS {
            return Err(SimulateError::InvalidSetting {
                name: if self.speed_fps.is_some() {
                    "speed_fps"
                } else {
                    "speed_mps"
                },
                value: self.speed_fps.or(self.speed_mps).unwrap_or(speed),
                reason: "is above 200 m/s (656 ft/s, 720 km/h), beyond any rail vehicle",
            });
        }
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
    /// contact could not be evaluated there).
    pub lead_outer_force_n: Option<f64>,
    /// Work at the flanging (leading outer) wheel, N (`None` likewise).
    pub flanging_work_n: Option<f64>,
    /// L/V of the leading outer wheel: its lateral force on the rail over its vertical load
    /// (`None` likewise).
    pub lead_outer_l_over_v: Option<f64>,
}

/// The result of a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Run {
    /// How the integration ended.
    pub status: IntegrationStatus,
    /// Wheelset names, leading first.
    pub names: Vec<String>,
    /// Samples.
    pub samples: Vec<Sample>,
    /// The steady-state solution of the curve at the run's speed (for comparison).
    pub steady: SteadyResult,
    /// Integration work.
    pub statistics: IntegrationStatistics,
    /// Simulated time, s.
    pub simulated_s: f64,
    /// Wall-clock time of the integration, s.
    pub elapsed_s: f64,
}

impl Run {
    /// `true` when the run reached the end of the route.
    pub fn completed(&self) -> bool {
        self.status.is_completed()
    }

    /// Largest leading outer wheel lateral force of the run, N.
    pub fn peak_lead_outer_force_n(&self) -> Option<f64> {
        self.samples
            .iter()
            .filter_map(|s| s.lead_outer_force_n)
            .reduce(f64::max)
    }

    /// Largest L/V of the leading outer wheel in the run.
    pub fn peak_lead_outer_l_over_v(&self) -> Option<f64> {
        self.samples
            .iter()
            .filter_map(|s| s.lead_outer_l_over_v)
            .reduce(f64::max)
    }

    /// Largest work at the flanging wheel of the run, N.
    pub fn peak_flanging_work_n(&self) -> Option<f64> {
        self.samples
            .iter()
            .filter_map(|s| s.flanging_work_n)
            .reduce(f64::max)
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
    if !(run.speed.is_finite() && run.speed > 0.0) {
        return Err(SimulateError::InvalidSetting {
            name: "speed",
            value: run.speed,
            reason: "must be positive and finite (m/s)",
        });
    }
    let info = model.info().clone();
    let x_body = model.body_positions();
    let x_max = x_body.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let faded = irregularity.map(|inner| FadeIn {
        inner,
        start: x_max,
        length: run.tangent_m.max(1.0),
    });
    let irr = Irregularities {
        inputs: irregularity_inputs(&info)?,
        source: faded.as_ref().map(|f| f as &dyn RailIrregularity),
    };
    let route = Route::builder()
        .start_at(-x_max - 1.0)
        .tangent(run.tangent_m + x_max + 1.0)
        .spiral(run.spiral_m)
        .curve(run.curve_m + x_max + 1.0, run.curvature, run.cant)
        .build()?;
    let t_end = (run.tangent_m + run.spiral_m + run.curve_m) / run.speed;
    let n = info.n_dof();
    let speed = run.speed;
    let fill =
        |t: f64, u: &mut [f64]| track_inputs(&route, &info, &x_body, &irr, speed * t, speed, u);
    let mut ode = ModelOde::new(model, fill);
    // Centred at rest relative to the track, spin perturbations zero.
    let x0 = vec![0.0; 2 * n];
    let dt = run.output_every_m / run.speed;
    let times: Vec<f64> = (0..)
        .map(|k| k as f64 * dt)
        .take_while(|t| *t <= t_end + 1e-12)
        .collect();
    let settings = AdaptiveSettings {
        rtol: 1e-5,
        atol: 1e-8,
        max_step: Some(0.02),
        ..AdaptiveSettings::default()
    };
    let clock = Instant::now();
    let sol = rosenbrock(&mut ode, 0.0, t_end, &x0, &settings, &Output::Times(times))?;
    let elapsed_s = clock.elapsed().as_secs_f64();
    // Wheelsets ordered leading first.
    let mut ws: Vec<usize> = (0..info.bodies.len())
        .filter(|&b| info.bodies[b].wheelset)
        .collect();
    ws.sort_by(|a, b| x_body[*b].total_cmp(&x_body[*a]));
    let dof = |b: usize, k: DofKind| info.dofs.iter().position(|d| d.body == b && d.kind == k);
    let lead_slot = ws
        .first()
        .and_then(|&w| info.externals.iter().position(|e| e.body == Some(w)));
    let block: Option<WheelRailBlock> = match lead_slot {
        Some(i) => Some(setup.block_for(&info.externals[i])?),
        None => None,
    };
    let case = CurveCase {
        curvature: run.curvature,
        cant: run.cant,
        speed: run.speed,
    };
    let (outer, outward) = (case.outer(), case.outward());
    let mut samples = Vec::with_capacity(sol.t.len());
    let mut u = vec![0.0; info.n_inputs()];
    for (t, x) in sol.t.iter().zip(&sol.x) {
        let (q, qd) = x.split_at(n);
        let mut force = None;
        let mut work = None;
        let mut l_over_v = None;
        if let (Some(slot), Some(block)) = (lead_slot, &block) {
            let rep = track_inputs(&route, &info, &x_body, &irr, speed * t, speed, &mut u)
                .ok()
                .and_then(|_| model.external_inputs(q, qd, &u).ok())
                .and_then(|xs| block.evaluate_patches(&xs[slot]).ok());
            if let Some(rep) = rep {
                work = Some(
                    rep.patches
                        .iter()
                        .filter(|p| p.side == outer)
                        .map(|p| p.work)
                        .sum(),
                );
                if let Some(w) = rep.wheels.iter().find(|w| w.side == outer) {
                    force = Some(w.lateral_force * outward);
                    l_over_v = (w.vertical_load > 0.0)
                        .then(|| w.lateral_force * outward / w.vertical_load);
                }
            }
        }
        let wsv = ws
            .iter()
            .map(|&b| {
                (
                    dof(b, DofKind::Lateral).map(|i| q[i]).unwrap_or(0.0),
                    dof(b, DofKind::Yaw).map(|i| q[i]).unwrap_or(0.0),
                )
            })
            .collect();
        samples.push(Sample {
            t: *t,
            s: speed * t,
            wheelsets: wsv,
            lead_outer_force_n: force,
            flanging_work_n: work,
            lead_outer_l_over_v: l_over_v,
        });
    }
    let steady = solve(model, setup, &case, None, &SteadySettings::default())?;
    Ok(Run {
        status: sol.status,
        names: ws.iter().map(|&b| info.bodies[b].name.clone()).collect(),
        samples,
        steady,
        statistics: sol.statistics,
        simulated_s: t_end,
        elapsed_s,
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
