//! Steady-state curving (the seed's §2.7.2 and Appendix C): force and moment equilibrium of a
//! model on a smooth curve of constant radius, superelevation and speed, solved by Newton's
//! method blended with steepest descent (Powell's dogleg, [`railcurve_runtime::solve`]) on the
//! exact generated Jacobians; then the performance indices at every contact patch.
//!
//! # Strategy
//!
//! 1. **Direct**: Newton from the warm start; from the centred state (no warm start), the
//!    [`ColdStart`] of the settings: by default pseudo-transient continuation (Ψtc, see below)
//!    for a model of at least [`PSEUDO_TRANSIENT_MIN_WHEELSETS`] (five) wheelsets, the dogleg
//!    Newton iteration alone otherwise.
//! 2. **Pseudo-transient continuation** from the centred state if that fails (and was not
//!    already that), unless [`SteadySettings::pseudo_transient_fallback`] is off.
//! 3. **Homotopy** if that fails too: the runtime's natural-parameter continuation
//!    ([`railcurve_runtime::solve::continuation()`]) in the fraction `λ` of the curvature and
//!    superelevation, from tangent track (`λ = 0`, solved from the centred state) to the curve
//!    (`λ = 1`): first step 0.25, steps growing by 1.5 up to 0.5 after successes, halved after
//!    failures, at most nine failures. The inputs are linear in `λ` (every body sees `λκ` and
//!    `λφ`, the speed is unchanged).
//! 4. **Multi-start** if the homotopy stalls (typically at a fold of the equilibrium branch,
//!    where the contact runs onto a strongly curved gauge corner): Newton from the wheelsets
//!    displaced toward the outer rail by 2, 4, …, 12 mm; the first that converges is kept.
//!
//! Pseudo-transient continuation ([`railcurve_runtime::solve::PseudoTransient`]; Kelley &
//! Keyes 1998, Coffey, Kelley & Keyes 2003) replaces the first Newton steps by implicit-Euler
//! steps of the overdamped motion under the residual forces, `(J̃ − I/δ) p = −F`, the
//! pseudo-time step `δ` growing by switched evolution relaxation until Newton's step takes
//! over. From the centred state the plain Newton step is dominated by the leading wheelsets'
//! lateral and spin-rate unknowns, whose linearisation there does not see the flange, and the
//! dogleg spends iterations shrinking and regrowing its region; the shift keeps every step a
//! short move of each unknown toward its own force balance, so the wheelsets reach the flange
//! one step at a time. Measured on the scaling models of `models/examples/axles/` (1°, 2°, 4°
//! curves at balance speed): 12–26 iterations for 2–16 axles where plain Newton takes 12–49 and
//! fails on the 16-axle frame at 4° (`tests/axles.rs`). It is not the cold start of the
//! built-in models (at most four wheelsets): on them it takes fewer iterations as a rule, but
//! where the equations have several equilibria it may settle on another one than Newton from
//! the centred state (the three-axle truck on the Heumann wheel at 2.5° and 10°), and their
//! results are kept as they were validated; where their direct solve fails, it is the first
//! fallback (strategy 2), before the much longer homotopy.
//!
//! A case that no strategy solves is reported with [`SteadyStatus::NotConverged`], which says
//! how each strategy ended (and, when the iterate ran to the edge of the contact table, how to
//! widen it); no numbers are reported for it.
//!
//! Units: all results SI (m, rad, N, N·m, W); contact work `W` in N (= J per metre run).

use crate::setup::ContactSetup;
use railcurve_runtime::contact::block::{ContactReport, PatchKind, KIND};
use railcurve_runtime::contact::creep::Side;
use railcurve_runtime::solve::{
    continuation, steady as solve_at, ContinuationSettings, ContinuationStatus, NewtonReport,
    NewtonSettings, NewtonStatus, Predictor, SolveError, Statistics, SteadyProblem,
};
use railcurve_runtime::track::inputs::fill_inputs_steady;
use railcurve_runtime::track::TrackError;
use railcurve_runtime::{DofKind, EvalError, Model};
use serde::Serialize;
use std::fmt;

/// A steady curving case (SI): signed curvature (κ > 0 turns right), signed superelevation
/// (φ > 0 raises the left rail, so a right-hand curve has φ ≥ 0 and a left-hand one φ ≤ 0),
/// speed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct CurveCase {
    /// Curvature, 1/m (0 on tangent track).
    pub curvature: f64,
    /// Superelevation angle, rad.
    pub cant: f64,
    /// Speed, m/s.
    pub speed: f64,
}

impl CurveCase {
    /// Cant deficiency `atan(V²|κ|/g) − φ sign(κ)` (rad): positive when the unbalanced
    /// lateral acceleration points outward, whichever way the curve turns.
    pub fn cant_deficiency(&self) -> f64 {
        (self.speed * self.speed * self.curvature.abs() / railcurve_runtime::GRAVITY).atan()
            - self.cant * self.curvature.signum()
    }

    /// The outer rail's side: left on a right-hand curve (and on tangent track).
    pub fn outer(&self) -> Side {
        if self.curvature >= 0.0 {
            Side::Left
        } else {
            Side::Right
        }
    }

    /// `+1` if `+y` points outward (right-hand curve or tangent), `−1` otherwise.
    pub fn outward(&self) -> f64 {
        if self.curvature >= 0.0 {
            1.0
        } else {
            -1.0
        }
    }
}

/// One contact patch at equilibrium.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PatchResult {
    /// `left` or `right`.
    pub wheel: &'static str,
    /// `tread` or `flange`.
    pub patch: &'static str,
    /// Normal force, N.
    pub normal_n: f64,
    /// Lateral creep force on the wheel (contact plane), N.
    pub lateral_n: f64,
    /// Longitudinal creep force on the wheel, N.
    pub longitudinal_n: f64,
    /// Spin creep moment, N·m.
    pub spin_moment_nm: f64,
    /// Longitudinal creepage.
    pub creepage_long: f64,
    /// Lateral creepage.
    pub creepage_lat: f64,
    /// Spin creepage, 1/m.
    pub spin_per_m: f64,
    /// Contact patch work `W = −F·ξ`, N (J/m).
    pub work_n: f64,
    /// Contact angle, rad.
    pub contact_angle_rad: f64,
    /// Lateral force of this patch on the rail (track frame), N.
    pub rail_force_y_n: f64,
    /// Semi-axes of the contact ellipse (rolling, lateral), m.
    pub semi_axes_m: [f64; 2],
}

/// One wheelset at equilibrium.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WheelsetResult {
    /// Body name.
    pub name: String,
    /// Longitudinal position in the model, m.
    pub x_m: f64,
    /// Lateral displacement from the track centreline, m (+ left; outward for κ > 0).
    pub lateral_m: f64,
    /// Yaw relative to radial alignment (angle of attack), rad (+ nose left).
    pub angle_of_attack_rad: f64,
    /// Largest L/V of its two wheels (lateral force on the rail over vertical load, signed
    /// outward), dimensionless.
    pub l_over_v_max: f64,
    /// Lateral force of the outer wheel on the outer rail (signed outward), N.
    pub outer_wheel_lateral_n: f64,
    /// Vertical loads of the left and right wheels, N.
    pub vertical_loads_n: [f64; 2],
    /// Contact work of the outer wheel (tread + flange), N.
    pub outer_wheel_work_n: f64,
    /// `true` if the outer wheel is in two-point (tread + flange) contact.
    pub two_point: bool,
    /// The contact patches.
    pub contacts: Vec<PatchResult>,
}

impl WheelsetResult {
    /// Work of the patches of one wheel (`left` or `right`) and patch kind (`tread`, `flange`),
    /// N (0 without such a patch).
    pub fn patch_work(&self, wheel: &str, patch: &str) -> f64 {
        self.contacts
            .iter()
            .filter(|c| c.wheel == wheel && c.patch == patch)
            .map(|c| c.work_n)
            .sum::<f64>()
            // `+ 0.0` turns a zero work of −0 into 0.
            + 0.0
    }

    /// Work summed over all its patches, N.
    pub fn total_work_n(&self) -> f64 {
        self.contacts.iter().map(|c| c.work_n).sum()
    }
}

/// How a steady solve ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum SteadyStatus {
    /// An equilibrium was found (scaled residual ≤ tolerance) and its contact evaluated.
    Converged,
    /// No strategy found an equilibrium (module docs).
    NotConverged {
        /// How the direct Newton solve ended.
        direct: NewtonStatus,
        /// How the pseudo-transient continuation from the centred state ended, when it was
        /// tried after the direct solve (strategy 2 of the module docs); boxed, as the
        /// status is large.
        pseudo_transient: Option<Box<NewtonStatus>>,
        /// Fraction of the curvature and superelevation the homotopy reached, 0–1.
        homotopy_reached: f64,
        /// How the homotopy's last solve ended.
        homotopy: NewtonStatus,
        /// Displaced starts tried after the homotopy stalled (all failed).
        starts_tried: usize,
        /// What may help, when something can be said (e.g. the contact table's range).
        hint: Option<String>,
    },
    /// The equilibrium was found but its contact patches could not be evaluated.
    ContactReportFailed {
        /// Why.
        message: String,
    },
}

impl SteadyStatus {
    /// `true` for [`SteadyStatus::Converged`].
    pub fn is_converged(&self) -> bool {
        matches!(self, SteadyStatus::Converged)
    }
}

impl fmt::Display for SteadyStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SteadyStatus::Converged => write!(f, "converged"),
            SteadyStatus::NotConverged {
                direct,
                pseudo_transient,
                homotopy_reached,
                homotopy,
                starts_tried,
                hint,
            } => {
                write!(f, "not converged: direct solve: {direct}; ")?;
                if let Some(p) = pseudo_transient {
                    write!(f, "pseudo-transient continuation: {p}; ")?;
                }
                write!(
                    f,
                    "curvature homotopy reached {:.0} % of the curve ({homotopy}); {starts_tried} displaced starts failed",
                    100.0 * homotopy_reached
                )?;
                if let Some(h) = hint {
                    write!(f, "; {h}")?;
                }
                Ok(())
            }
            SteadyStatus::ContactReportFailed { message } => {
                write!(
                    f,
                    "equilibrium found, but its contact report failed: {message}"
                )
            }
        }
    }
}

/// The result of a steady curving solve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SteadyResult {
    /// `true` when `status` is [`SteadyStatus::Converged`].
    pub converged: bool,
    /// How the solve ended.
    pub status: SteadyStatus,
    /// Newton iterations (all strategies).
    pub iterations: usize,
    /// Newton solves in all: the direct one, the pseudo-transient fallback, the homotopy's
    /// and the multi-start's (1 = direct solve only).
    pub continuation_steps: usize,
    /// Scaled residual norm at the returned point.
    pub residual_norm: f64,
    /// Speed, m/s.
    pub speed_mps: f64,
    /// Curve radius, m (`null` on tangent track).
    pub radius_m: Option<f64>,
    /// Superelevation, rad.
    pub superelevation_rad: f64,
    /// Cant deficiency, rad.
    pub cant_deficiency_rad: f64,
    /// DOF names and values at equilibrium (positions in m or rad, spin rates in rad/s); the
    /// best iterate when not converged.
    pub state: Vec<(String, f64)>,
    /// Wheelsets, leading first (empty when not converged).
    pub wheelsets: Vec<WheelsetResult>,
    /// Work at the flanging (leading outer) wheel, N.
    pub flanging_wheel_work_n: Option<f64>,
    /// Work summed over all patches, N.
    pub total_work_n: Option<f64>,
    /// Power dissipated at all patches `V · W_total`, W.
    pub power_w: Option<f64>,
    /// Wheel/rail contact: wheel and rail profiles and creep law.
    pub contact: String,
    /// Work of all Newton solves.
    pub statistics: Statistics,
}

impl SteadyResult {
    /// The equilibrium state `z` (positions and cyclic rates), for warm starts.
    pub fn z(&self) -> Vec<f64> {
        self.state.iter().map(|(_, v)| *v).collect()
    }

    /// The leading wheelset, when converged.
    pub fn lead(&self) -> Option<&WheelsetResult> {
        self.wheelsets.first()
    }
}

/// Solver settings of steady curving.
#[derive(Debug, Clone)]
pub struct SteadySettings {
    /// Newton settings (scales are filled in from the model if empty). Default: at most 60
    /// iterations, the start evaluated with its Jacobian
    /// ([`NewtonSettings::jacobian_at_start`]), otherwise [`NewtonSettings::default`].
    pub newton: NewtonSettings,
    /// Failed solves the curvature homotopy may take before the multi-start is tried.
    pub max_homotopy_failures: usize,
    /// How the direct solve from the centred state (no warm start) is made (module docs).
    /// Default [`ColdStart::Auto`]. The pseudo-transient settings are
    /// `newton.pseudo_transient`'s, or [`railcurve_runtime::solve::PseudoTransient::default`] if it is
    /// `None`; a
    /// `newton.pseudo_transient` that is set applies to every solve of every strategy.
    pub cold_start: ColdStart,
    /// Try pseudo-transient continuation from the centred state when the direct solve fails,
    /// before the homotopy (strategy 2 of the module docs). Default `true`.
    pub pseudo_transient_fallback: bool,
}

/// The direct steady solve from the centred state (see the [module docs](self)).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ColdStart {
    /// The dogleg Newton iteration alone.
    Newton,
    /// Pseudo-transient continuation, then the dogleg.
    PseudoTransient,
    /// [`ColdStart::PseudoTransient`] for a model with at least
    /// [`PSEUDO_TRANSIENT_MIN_WHEELSETS`] wheelsets, [`ColdStart::Newton`] otherwise.
    #[default]
    Auto,
}

/// The fewest wheelsets for which [`ColdStart::Auto`] starts with pseudo-transient
/// continuation: one more than any built-in model has (module docs).
pub const PSEUDO_TRANSIENT_MIN_WHEELSETS: usize = 5;

impl ColdStart {
    /// Whether the cold start of `model` is by pseudo-transient continuation.
    pub fn pseudo_transient(self, model: &dyn Model) -> bool {
        match self {
            ColdStart::Newton => false,
            ColdStart::PseudoTransient => true,
            ColdStart::Auto => {
                model.info().bodies.iter().filter(|b| b.wheelset).count()
                    >= PSEUDO_TRANSIENT_MIN_WHEELSETS
            }
        }
    }
}

impl Default for SteadySettings {
    fn default() -> Self {
        Self {
            newton: NewtonSettings {
                max_iterations: 60,
                // A curving case's start (centred, or a neighbouring case's equilibrium) is
                // rarely its root.
                jacobian_at_start: true,
                ..NewtonSettings::default()
            },
            max_homotopy_failures: 9,
            cold_start: ColdStart::Auto,
            pseudo_transient_fallback: true,
        }
    }
}

/// Why a steady solve could not even start (bad input). Non-convergence is a status instead.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SteadyError {
    /// The case's track inputs could not be filled (curvature, cant or speed invalid).
    #[error("track inputs: {0}")]
    Inputs(#[from] TrackError),
    /// The solver rejected its settings or dimensions.
    #[error("solver: {0}")]
    Solver(#[from] SolveError),
}

/// The steady input vector of a case.
pub fn inputs(model: &dyn Model, case: &CurveCase) -> Result<Vec<f64>, SteadyError> {
    let info = model.info();
    let mut u = vec![0.0; info.n_inputs()];
    fill_inputs_steady(
        info,
        case.curvature,
        case.cant,
        case.speed,
        &|_| Some(0.0),
        &mut u,
    )?;
    Ok(u)
}

/// `true` when the steady residual `r` of `model` at inputs `u` meets the convergence test of
/// [`solve`]'s Newton iteration, `‖D_r⁻¹ r‖_∞ ≤ residual_tol` with the same scales (for a
/// caller that evaluated the residual at a candidate point anyway).
pub(crate) fn meets_tolerance(
    model: &dyn Model,
    u: &[f64],
    r: &[f64],
    settings: &SteadySettings,
) -> bool {
    let computed;
    let sr = if settings.newton.residual_scale.is_empty() {
        computed = scales(model, u).0;
        &computed
    } else {
        &settings.newton.residual_scale
    };
    sr.len() == r.len()
        && r.iter().zip(sr).all(|(r, s)| {
            let f = r / s;
            f.is_finite() && f.abs() <= settings.newton.residual_tol
        })
}

/// Residual and unknown scales: the largest static wheel load for forces (from the wheel/rail
/// blocks' load inputs at the centred state), 1 mm / 1 mrad for positions, 0.01 rad/s for spin
/// rates.
fn scales(model: &dyn Model, u: &[f64]) -> (Vec<f64>, Vec<f64>) {
    use railcurve_runtime::contact::block::input::{LOAD_LEFT, LOAD_RIGHT};
    let info = model.info();
    let n = info.n_dof();
    let z = vec![0.0; n];
    // Every slot's inputs, flat (`Model::external_inputs_into`), slot after slot.
    let mut xs = vec![0.0; info.externals.iter().map(|e| e.n_inputs).sum()];
    let load = model
        .external_inputs_into(&z, &z, u, &mut xs)
        .ok()
        .and_then(|()| {
            let mut at = 0;
            info.externals
                .iter()
                .filter_map(|e| {
                    let x = &xs[at..at + e.n_inputs];
                    at += e.n_inputs;
                    (e.kind == KIND).then(|| {
                        x.get(LOAD_LEFT).copied().unwrap_or(0.0)
                            + x.get(LOAD_RIGHT).copied().unwrap_or(0.0)
                    })
                })
                .reduce(f64::max)
        })
        .filter(|w| w.is_finite() && *w > 0.0)
        .unwrap_or(1e5);
    let mut rs = Vec::with_capacity(n);
    let mut us = Vec::with_capacity(n);
    for d in &info.dofs {
        match d.kind {
            DofKind::Spin => {
                rs.push(load * 0.5);
                us.push(1e-2);
            }
            _ => {
                rs.push(load);
                us.push(1e-3);
            }
        }
    }
    (rs, us)
}

/// The equilibrium search of [`solve`] without the contact report: the strategies of the module
/// docs, ending in the best Newton report.
pub(crate) struct Equilibrium {
    /// The last (best) Newton report.
    pub report: NewtonReport,
    /// The steady inputs of the case.
    pub u: Vec<f64>,
    /// `None` when converged; else how each strategy ended.
    pub failure: Option<SteadyStatus>,
    /// Work of all Newton solves.
    pub statistics: Statistics,
    /// Newton solves (1 = direct solve only).
    pub steps: usize,
}

impl Equilibrium {
    /// The equilibrium state `z` (the best iterate when not converged).
    pub fn z(&self) -> Vec<f64> {
        self.report.x.iter().copied().collect()
    }
}

/// Find the equilibrium of `model` for `case` from `z0` or the centred state (module docs),
/// without evaluating its contact report.
pub(crate) fn equilibrium(
    model: &dyn Model,
    setup: &ContactSetup,
    case: &CurveCase,
    z0: Option<&[f64]>,
    settings: &SteadySettings,
) -> Result<Equilibrium, SteadyError> {
    let info = model.info();
    let n = info.n_dof();
    let u_target = inputs(model, case)?;
    let mut ns = settings.newton.clone();
    if ns.residual_scale.is_empty() {
        let (rs, us) = scales(model, &u_target);
        ns.residual_scale = rs;
        ns.unknown_scale = us;
    }
    let zeros;
    let start = match z0 {
        Some(z) => z,
        None => {
            zeros = vec![0.0; n];
            &zeros
        }
    };
    // Newton settings with pseudo-transient continuation.
    let pseudo = NewtonSettings {
        pseudo_transient: Some(ns.pseudo_transient.unwrap_or_default()),
        ..ns.clone()
    };
    let cold_pseudo = z0.is_none() && settings.cold_start.pseudo_transient(model);
    let mut statistics = Statistics::default();
    let mut steps = 1;
    let mut report = solve_at(
        model,
        start,
        &u_target,
        if cold_pseudo { &pseudo } else { &ns },
    )?;
    statistics.accumulate(&report.statistics);
    let mut failure = None;
    let mut pseudo_status = None;
    if !report.status.is_converged()
        && settings.pseudo_transient_fallback
        && !(cold_pseudo || (z0.is_none() && ns.pseudo_transient.is_some()))
    {
        // 2. Pseudo-transient continuation from the centred state.
        let r = solve_at(model, &vec![0.0; n], &u_target, &pseudo)?;
        statistics.accumulate(&r.statistics);
        steps += 1;
        pseudo_status = Some(Box::new(r.status.clone()));
        if r.status.is_converged() {
            report = r;
        }
    }
    if !report.status.is_converged() {
        let direct = report.clone();
        // 2. Homotopy from tangent track: u(λ) = u(0) + λ (u(1) − u(0)).
        let u_tangent = inputs(
            model,
            &CurveCase {
                curvature: 0.0,
                cant: 0.0,
                speed: case.speed,
            },
        )?;
        let cs = ContinuationSettings {
            newton: ns.clone(),
            predictor: Predictor::Constant,
            initial_step: Some(0.25),
            max_step: Some(0.5),
            growth: 1.5,
            max_failures: settings.max_homotopy_failures.max(1),
            ..ContinuationSettings::default()
        };
        let build = |lambda: f64| {
            let u: Vec<f64> = u_tangent
                .iter()
                .zip(&u_target)
                .map(|(a, b)| a + lambda * (b - a))
                .collect();
            SteadyProblem::new(model, &u)
        };
        let h = continuation(build, &[0.0, 1.0], &vec![0.0; n], &cs)?;
        statistics.accumulate(&h.statistics);
        steps = steps - 1 + h.solves;
        let (reached, last) = match h.status {
            ContinuationStatus::Completed => (1.0, None),
            ContinuationStatus::StepTooSmall {
                parameter, last, ..
            }
            | ContinuationStatus::FailureLimit {
                parameter, last, ..
            } => (parameter, Some(*last)),
            ContinuationStatus::SolveLimit { parameter } => (parameter, None),
            ContinuationStatus::StartFailed { report } => (0.0, Some(*report)),
        };
        match (reached, last) {
            (r, _) if r >= 1.0 => {
                if let Some(p) = h.points.into_iter().last() {
                    report = p.report;
                }
            }
            (r, last) => {
                // 3. Multi-start from displaced wheelsets.
                let homotopy = last
                    .as_ref()
                    .map_or(NewtonStatus::MaxIterations, |l| l.status.clone());
                let wheelset_lateral: Vec<usize> = info
                    .dofs
                    .iter()
                    .enumerate()
                    .filter(|(_, d)| d.kind == DofKind::Lateral && info.bodies[d.body].wheelset)
                    .map(|(i, _)| i)
                    .collect();
                let mut tried = 0;
                let mut best = last.unwrap_or_else(|| direct.clone());
                for mm in [2.0, 4.0, 6.0, 8.0, 10.0, 12.0] {
                    let mut z = vec![0.0; n];
                    for &i in &wheelset_lateral {
                        z[i] = case.outward() * mm * 1e-3;
                    }
                    let r = solve_at(model, &z, &u_target, &ns)?;
                    statistics.accumulate(&r.statistics);
                    steps += 1;
                    tried += 1;
                    if r.status.is_converged() {
                        best = r;
                        break;
                    }
                }
                if !best.status.is_converged() {
                    failure = Some((direct.status.clone(), r, homotopy, tried));
                }
                report = best;
            }
        }
    }
    let converged = report.status.is_converged() && report.x.iter().all(|x| x.is_finite());
    let failure = match failure {
        None if converged => None,
        None => Some(SteadyStatus::NotConverged {
            direct: report.status.clone(),
            pseudo_transient: pseudo_status,
            homotopy_reached: 0.0,
            homotopy: report.status.clone(),
            starts_tried: 0,
            hint: None,
        }),
        Some((direct, reached, homotopy, starts_tried)) => {
            let z: Vec<f64> = report.x.iter().copied().collect();
            Some(SteadyStatus::NotConverged {
                hint: table_hint(model, setup, &z, &[&direct, &homotopy]),
                direct,
                pseudo_transient: pseudo_status,
                homotopy_reached: reached,
                homotopy,
                starts_tried,
            })
        }
    };
    Ok(Equilibrium {
        report,
        u: u_target,
        failure,
        statistics,
        steps,
    })
}

/// Solve the equilibrium of `model` (with contact blocks installed from `setup`) for `case`,
/// starting from `z0` (a warm start) or from the centred position (module docs).
pub fn solve(
    model: &dyn Model,
    setup: &ContactSetup,
    case: &CurveCase,
    z0: Option<&[f64]>,
    settings: &SteadySettings,
) -> Result<SteadyResult, SteadyError> {
    let info = model.info();
    let eq = equilibrium(model, setup, case, z0, settings)?;
    let z = eq.z();
    let converged = eq.failure.is_none();
    let mut result = SteadyResult {
        converged,
        status: eq.failure.unwrap_or(SteadyStatus::Converged),
        iterations: eq.statistics.iterations,
        continuation_steps: eq.steps,
        residual_norm: eq.report.residual_norm_scaled,
        speed_mps: case.speed,
        radius_m: (case.curvature != 0.0).then(|| 1.0 / case.curvature.abs()),
        superelevation_rad: case.cant,
        cant_deficiency_rad: case.cant_deficiency(),
        state: info
            .dofs
            .iter()
            .zip(&z)
            .map(|(d, v)| (d.name.clone(), *v))
            .collect(),
        wheelsets: Vec::new(),
        flanging_wheel_work_n: None,
        total_work_n: None,
        power_w: None,
        contact: setup.describe(),
        statistics: eq.statistics,
    };
    if converged {
        if let Err(message) = post_process(model, setup, case, &z, &eq.u, &mut result) {
            result.converged = false;
            result.status = SteadyStatus::ContactReportFailed { message };
            result.wheelsets.clear();
        }
    }
    Ok(result)
}

/// A hint when a failed solve ran to the edge of the contact table: an evaluation that failed
/// on the table's lateral range, or a wheelset at 90 % of it.
fn table_hint(
    model: &dyn Model,
    setup: &ContactSetup,
    z: &[f64],
    statuses: &[&NewtonStatus],
) -> Option<String> {
    let (_, y_max) = setup.table().ok()?.y_range();
    let info = model.info();
    let out_of_range = statuses.iter().any(|s| {
        matches!(
            s,
            NewtonStatus::EvalFailed {
                error: EvalError::Block(railcurve_runtime::BlockError::OutOfRange {
                    input: "y",
                    ..
                })
            }
        )
    });
    let at_edge = info.dofs.iter().zip(z).any(|(d, y)| {
        d.kind == DofKind::Lateral && info.bodies[d.body].wheelset && y.abs() >= 0.9 * y_max
    });
    (out_of_range || at_edge).then(|| {
        format!(
            "the iterate reached the edge of the contact table (±{:.1} mm): widen it with the `[contact]` key `table_y_max_mm` (command line: `--table-y-max-mm`) if a larger lateral excursion is expected",
            y_max * 1e3
        )
    })
}

fn post_process(
    model: &dyn Model,
    setup: &ContactSetup,
    case: &CurveCase,
    z: &[f64],
    u: &[f64],
    out: &mut SteadyResult,
) -> Result<(), String> {
    let info = model.info();
    let (q, qd) = model.split_steady(z);
    let xs = model
        .external_inputs(&q, &qd, u)
        .map_err(|e| e.to_string())?;
    let outer = case.outer();
    let outward = case.outward();
    let positions = model.body_positions();
    let mut total = 0.0;
    for (slot, x) in info.externals.iter().zip(&xs) {
        let Some(body) = slot.body else { continue };
        if slot.kind != KIND {
            continue;
        }
        let block = setup.block_for(slot).map_err(|e| e.to_string())?;
        let rep: ContactReport = block.evaluate_patches(x).map_err(|e| e.to_string())?;
        let dof = |k: DofKind| {
            info.dofs
                .iter()
                .position(|d| d.body == body && d.kind == k)
                .map(|i| q[i])
                .unwrap_or(0.0)
        };
        let mut contacts = Vec::new();
        let mut outer_work = 0.0;
        let mut two_point = false;
        for p in &rep.patches {
            total += p.work;
            if p.side == outer {
                outer_work += p.work;
                if p.patch == PatchKind::Flange {
                    two_point = two_point
                        || rep
                            .patches
                            .iter()
                            .any(|o| o.side == outer && o.patch == PatchKind::Tread && !o.lifted);
                }
            }
            contacts.push(PatchResult {
                wheel: if p.side == Side::Left {
                    "left"
                } else {
                    "right"
                },
                patch: if p.patch == PatchKind::Tread {
                    "tread"
                } else {
                    "flange"
                },
                normal_n: p.normal_force,
                lateral_n: p.fy,
                longitudinal_n: p.fx,
                spin_moment_nm: p.mz,
                creepage_long: p.creepages.xi,
                creepage_lat: p.creepages.eta,
                spin_per_m: p.creepages.phi,
                work_n: p.work,
                contact_angle_rad: p.contact_angle,
                rail_force_y_n: p.rail_force_y,
                semi_axes_m: [p.a, p.b],
            });
        }
        let wo = rep.wheels.iter().find(|w| w.side == outer).copied();
        let lv = rep
            .wheels
            .iter()
            .map(|w| w.l_over_v * outward)
            .fold(f64::NEG_INFINITY, f64::max);
        out.wheelsets.push(WheelsetResult {
            name: info.bodies[body].name.clone(),
            x_m: positions.get(body).copied().unwrap_or(0.0),
            lateral_m: dof(DofKind::Lateral),
            angle_of_attack_rad: dof(DofKind::Yaw),
            l_over_v_max: lv,
            outer_wheel_lateral_n: wo.map(|w| w.lateral_force * outward).unwrap_or(0.0),
            vertical_loads_n: [rep.wheels[0].vertical_load, rep.wheels[1].vertical_load],
            outer_wheel_work_n: outer_work,
            two_point,
            contacts,
        });
    }
    out.wheelsets.sort_by(|a, b| b.x_m.total_cmp(&a.x_m));
    out.flanging_wheel_work_n = Some(
        out.wheelsets
            .first()
            .map(|w| w.outer_wheel_work_n)
            .unwrap_or(0.0),
    );
    out.total_work_n = Some(total);
    out.power_w = Some(total * case.speed);
    Ok(())
}

/// Solve `case` from the warm start `warm`; if that fails, once more from the centred state
/// (a warm start from a distant equilibrium can lead Newton astray where a cold start does
/// not). The solver that sweeps, studies and tunings use for a sequence of related cases.
pub fn solve_warm(
    model: &dyn Model,
    setup: &ContactSetup,
    case: &CurveCase,
    warm: Option<&[f64]>,
    settings: &SteadySettings,
) -> Result<SteadyResult, SteadyError> {
    let r = solve(model, setup, case, warm, settings)?;
    if r.converged || warm.is_none() {
        Ok(r)
    } else {
        solve(model, setup, case, None, settings)
    }
}

impl crate::setup::Assembly {
    /// Steady curving of this model on `case` from the centred state, default settings
    /// ([`solve`]).
    pub fn steady(&self, case: &CurveCase) -> Result<SteadyResult, SteadyError> {
        solve(
            self.model.as_ref(),
            &self.contact,
            case,
            None,
            &SteadySettings::default(),
        )
    }
}
