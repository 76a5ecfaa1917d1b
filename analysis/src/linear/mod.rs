//! Linear stability of a model with its wheel/rail contact blocks: linearisation about an
//! equilibrium, eigen analysis at one speed, and the critical (hunting) speed.
//!
//! # Equilibrium
//!
//! The state is linearised about an equilibrium of `M(q,u) q̈ = f(q, q̇, u)` at constant speed
//! `V` ([`Equilibrium`]):
//!
//! * [`Equilibrium::Tangent`] (the default): tangent track, `κ = 0`, no superelevation. The
//!   equilibrium is found by the steady solver ([`crate::steady::solve`], without its contact
//!   report) started at the centred state with each wheelset's spin perturbation set to the
//!   rate of zero longitudinal creepage on its tread, `β̇ = V (1/r(0) − 1/r0)` (`r(0)` the
//!   centred rolling radius of the contact table, `r0` its nominal radius); for a left/right
//!   symmetric vehicle and profile pair without drive torques that is the root itself (zero
//!   Newton iterations), otherwise the solver moves to the true root.
//!   Spin (cyclic) DOFs enter through their steady *rate* (the steady unknown), their angle is
//!   arbitrary (it does not appear in `f`), which makes one zero eigenvalue per spin DOF.
//! * [`Equilibrium::Curve`]: steady curving on a constant curve; the equilibrium moves with
//!   speed (cant deficiency), so it is re-solved at every speed, warm-started from the nearest
//!   speed solved before.
//!
//! # Linearisation
//!
//! Small motions `δx = (δq, δq̇)` about `(q*, q̇*, u)` obey `δẋ = A δx`,
//! `A = [[0, I], [M⁻¹ ∂f/∂q, M⁻¹ ∂f/∂q̇]]` (see [`railcurve_runtime::stability`]); the
//! Jacobians are the model's exact ones, assembled by the chain rule from the contact blocks'
//! exact Jacobians. How the contact enters is chosen by [`ContactLinearisation`]:
//!
//! * [`ContactLinearisation::LocalGradients`] (the default): the blocks of the actual profile
//!   pair, i.e. the local slopes at the equilibrium of the contact geometry table (rolling-radius
//!   difference, contact angles, lateral curvatures: the effective conicity `½ dΔr/dy` at the
//!   equilibrium, and the gravitational stiffness if enabled) and of the creep law (Kalker's
//!   linear coefficients at zero creepage for a saturating law).
//! * [`ContactLinearisation::EquivalentConicity`]: the quasi-linear description of a hunting
//!   cycle of amplitude `ŷ` (Wickens 2003, ch. 5; EN 15302): the profile pair is replaced by a
//!   cone of conicity `λ_eq = tan γ_e(ŷ)` ([`equivalent_conicity_of`], EN 15302 integration
//!   method on the actual pair's contact table) running on knife-edge rails, keeping every other
//!   contact setting of the deck (law, friction, fixed coefficients, switches, gauge,
//!   flange-back spacing, rail inclination). On a cone with knife edges the contact angle is
//!   constant, so this linearisation has no gravitational stiffness and the rolling-radius
//!   difference is exactly `2 λ_eq y` (textbook kinematics, `RollKinematics::NoLateralShift`),
//!   with the knife edges under the taping lines (`l0` = flange-back spacing / 2 + 70 mm).
//!
//! # Critical speed
//!
//! [`critical::critical_speed`] hands a closure `V ↦ LinearSystem` (equilibrium at `V`, warm-started by
//! linear extrapolation in speed from the two nearest solved speeds — with one solved speed, its
//! state with the spin rates scaled by the ratio of the speeds, exact on tangent track — then
//! [`linearise`]) to
//! [`railcurve_runtime::stability::critical_speed`], which scans `max Re λ` over the
//! oscillatory modes (adaptively by default) and refines the lowest Hopf crossing with Brent's
//! method while tracking the crossing mode. Real eigenvalues are ignored there, which disposes of the zero eigenvalue of
//! each spin DOF and of the fast, real spin-perturbation creep mode
//! `λ ≈ −2 f33 r0² / (I_wy V)`, f33 the longitudinal creep coefficient (both checked in `tests/stability.rs`). A failed equilibrium solve
//! is reported in the status (`SystemFailed` with the [`EquilibriumFailure`] and the speed),
//! never as numbers.
//!
//! The module is split by analysis: [`critical`] (the critical speed), [`eigen`] (the modes at
//! one speed), and this file (the contact linearisation, the equilibrium, the linear system).
//!
//! Units: SI throughout (m/s, Hz, 1/s); mph figures use [`crate::units::MPS_PER_MPH`] (exact).
//!
//! References: Wickens, *Fundamentals of Rail Vehicle Dynamics* (Swets & Zeitlinger, 2003),
//! ch. 2–5; EN 15302:2008+A1:2010, *Method for determining the equivalent conicity*; Nagurka,
//! *Curving Performance of Rail Passenger Vehicles* (MIT, 1983), ch. 2 (linear stability of the
//! truck models).

pub mod critical;
pub mod eigen;

pub use critical::{critical_speed, CriticalSpeedResult, CriticalStatus};
pub use eigen::{
    eigen_at, EigenEntry, EigenResult, EigenSolver, EigenStatus, ModeKind, ZERO_EIGENVALUE_RATIO,
};

use crate::setup::{ContactConfig, ContactError, ContactSetup, TableCache};
use crate::steady::{self, CurveCase, SteadyError, SteadySettings, SteadyStatus};
use railcurve_runtime::contact::geometry::{equivalent_conicity, ConicityOptions};
use railcurve_runtime::contact::profile::ProfileSpec;
use railcurve_runtime::stability::{
    linearise, linearise_with_forces, CriticalSpeedSettings, LinearSystem, ModeComponent,
    StabilityError,
};
use railcurve_runtime::Model;
use serde::Serialize;
use std::fmt;

/// How the wheel/rail contact is linearised (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum ContactLinearisation {
    /// The actual profile pair's local geometry gradients at the equilibrium (the blocks' exact
    /// Jacobians). The default.
    #[default]
    LocalGradients,
    /// A cone of the pair's equivalent conicity at this amplitude, on knife-edge rails.
    EquivalentConicity {
        /// Amplitude `ŷ` of the hunting cycle (half peak-to-peak), m.
        amplitude_m: f64,
    },
}

/// The equilibrium the model is linearised about (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum Equilibrium {
    /// Tangent track, centred running (the default).
    #[default]
    Tangent,
    /// Steady curving, re-solved at every speed.
    Curve {
        /// Curvature, 1/m (κ > 0 turns right).
        curvature: f64,
        /// Superelevation, rad (φ > 0 raises the left rail).
        cant: f64,
    },
}

/// Bad input to the linear analysis (solver outcomes are statuses instead).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LinearError {
    /// A setting or argument is out of range.
    #[error("`{name}` = {value} is invalid: {reason}")]
    InvalidSetting {
        /// Setting name.
        name: &'static str,
        /// Offending value.
        value: f64,
        /// Valid range.
        reason: &'static str,
    },
    /// The contact settings could not be turned into blocks.
    #[error(transparent)]
    Contact(#[from] ContactError),
    /// The equivalent conicity of the profile pair could not be computed.
    #[error("equivalent conicity of {wheel} on {rail} at amplitude {amplitude_m} m: {message}")]
    Conicity {
        /// Wheel profile.
        wheel: String,
        /// Rail profile.
        rail: String,
        /// Requested amplitude, m.
        amplitude_m: f64,
        /// Why.
        message: String,
    },
    /// The stability analysis rejected its input (settings, dimensions).
    #[error(transparent)]
    Stability(#[from] StabilityError),
    /// The steady solver rejected its input (not a convergence failure).
    #[error("steady equilibrium: {0}")]
    Steady(#[from] SteadyError),
}

/// Why no linear system could be had at a speed: a solver outcome, reported in the statuses.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum EquilibriumFailure {
    /// The steady solver found no equilibrium.
    NotConverged {
        /// How the steady solve ended.
        status: SteadyStatus,
        /// Its Newton iterations.
        iterations: usize,
        /// Scaled residual at its best iterate.
        residual: f64,
    },
    /// The model could not be linearised at the equilibrium.
    Linearisation {
        /// Why.
        #[serde(serialize_with = "railcurve_runtime::serialize_display")]
        error: StabilityError,
    },
}

impl fmt::Display for EquilibriumFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EquilibriumFailure::NotConverged {
                status,
                iterations,
                residual,
            } => write!(
                f,
                "{status} after {iterations} iterations (scaled residual {residual:.3e})"
            ),
            EquilibriumFailure::Linearisation { error } => write!(f, "linearisation: {error}"),
        }
    }
}

/// A contact configuration ready for linearisation: the blocks to install and how they came
/// about.
#[derive(Debug, Clone)]
pub struct LinearContact {
    /// The contact setup whose blocks the model uses (the cone/knife-edge one for the
    /// equivalent-conicity linearisation).
    pub setup: ContactSetup,
    /// How the contact is linearised.
    pub linearisation: ContactLinearisation,
    /// The actual profile pair, `wheel on rail`.
    pub profile_pair: String,
    /// Equivalent conicity used (equivalent-conicity linearisation only).
    pub equivalent_conicity: Option<f64>,
}

impl LinearContact {
    /// Build from a contact configuration (tables from `cache`).
    pub fn new(
        config: &ContactConfig,
        cache: &TableCache,
        linearisation: ContactLinearisation,
    ) -> Result<Self, LinearError> {
        let actual = ContactSetup::new(config.clone(), cache)?;
        let main = config.main();
        let profile_pair = format!("{} on {}", main.wheel, main.rail);
        match linearisation {
            ContactLinearisation::LocalGradients => Ok(Self {
                setup: actual,
                linearisation,
                profile_pair,
                equivalent_conicity: None,
            }),
            ContactLinearisation::EquivalentConicity { amplitude_m } => {
                let lambda = equivalent_conicity_of(&actual, amplitude_m)?;
                let parse = |s: &str| -> Result<ProfileSpec, LinearError> {
                    s.parse()
                        .map_err(|e: railcurve_runtime::contact::profile::ProfileError| {
                            LinearError::Conicity {
                                wheel: main.wheel.to_string(),
                                rail: main.rail.to_string(),
                                amplitude_m,
                                message: e.to_string(),
                            }
                        })
                };
                let cone =
                    config.with_profiles(parse(&format!("cone:{lambda}"))?, parse("knife-edge")?);
                let setup = ContactSetup::new(cone, cache)?;
                Ok(Self {
                    setup,
                    linearisation,
                    profile_pair,
                    equivalent_conicity: Some(lambda),
                })
            }
        }
    }

    /// The local-gradient linearisation of an installed contact setup.
    pub fn local(setup: &ContactSetup) -> Self {
        let main = setup.config.main();
        Self {
            profile_pair: format!("{} on {}", main.wheel, main.rail),
            setup: setup.clone(),
            linearisation: ContactLinearisation::LocalGradients,
            equivalent_conicity: None,
        }
    }

    /// Install the blocks in every wheel/rail slot of `model`.
    pub fn install(&self, model: &mut dyn Model) -> Result<(), LinearError> {
        Ok(self.setup.install(model)?)
    }

    /// One-line description for reports.
    pub fn describe(&self) -> String {
        let o = self.setup.options();
        match self.equivalent_conicity {
            None => format!(
                "{} (local gradients), {} creep law, mu = {}",
                self.profile_pair, o.creep_law, o.friction
            ),
            Some(l) => format!(
                "{}: equivalent conicity {l:.5} (cone on knife edges), {} creep law, mu = {}",
                self.profile_pair, o.creep_law, o.friction
            ),
        }
    }
}

/// Equivalent conicity of a setup's main profile pair at amplitude `amplitude_m` (m) by the
/// EN 15302 integration method on its contact table, with the table's own taping-line half
/// spacing and nominal radius.
pub fn equivalent_conicity_of(setup: &ContactSetup, amplitude_m: f64) -> Result<f64, LinearError> {
    if !(amplitude_m.is_finite() && amplitude_m > 0.0) {
        return Err(LinearError::InvalidSetting {
            name: "conicity amplitude",
            value: amplitude_m,
            reason: "must be positive and finite (m)",
        });
    }
    let main = setup.config.main();
    let err = |message: String| LinearError::Conicity {
        wheel: main.wheel.to_string(),
        rail: main.rail.to_string(),
        amplitude_m,
        message,
    };
    let opts = ConicityOptions {
        amplitudes: vec![amplitude_m],
        ..ConicityOptions::default()
    };
    let table = setup.table().map_err(|e| err(e.to_string()))?;
    let pts = equivalent_conicity(&table, &opts).map_err(|e| err(e.to_string()))?;
    match pts.first() {
        Some(p) if p.conicity.is_finite() && p.conicity > 0.0 => Ok(p.conicity),
        Some(p) => Err(err(format!(
            "conicity {} is not positive: the pair does not steer",
            p.conicity
        ))),
        None => Err(err("no result".into())),
    }
}

/// An equilibrium at one speed.
#[derive(Debug, Clone, PartialEq)]
pub struct EquilibriumState {
    /// Positions `q*` (m, rad).
    pub q: Vec<f64>,
    /// Rates `q̇*` (zero except the steady spin rates of cyclic DOFs), rad/s.
    pub qd: Vec<f64>,
    /// Inputs `u`.
    pub u: Vec<f64>,
    /// Steady unknowns `z` (positions and cyclic rates), for warm starts.
    pub z: Vec<f64>,
    /// Newton iterations the steady solve took.
    pub iterations: usize,
}

/// Why [`system_at`] gave no linear system: bad input (an error for the caller) or a solver
/// outcome (a status).
#[derive(Debug, Clone, PartialEq)]
pub enum SystemFailure {
    /// Bad input.
    Input(LinearError),
    /// No equilibrium, or no linearisation at it.
    Failed(Box<EquilibriumFailure>),
}

/// Largest speed of the linear analyses, m/s. Above the 200 m/s of steady curving and dynamics
/// ([`crate::simulate::MAX_SPEED_MPS`]): a stability scan may look past any service speed to
/// find a critical speed, but not without limit.
pub const MAX_SPEED_MPS: f64 = 1000.0;

pub(crate) fn check_speed(name: &'static str, v: f64) -> Result<(), LinearError> {
    if !(v.is_finite() && v > 0.0) {
        Err(LinearError::InvalidSetting {
            name,
            value: v,
            reason: "must be positive and finite (m/s; the creep model divides by V)",
        })
    } else if v > MAX_SPEED_MPS {
        Err(LinearError::InvalidSetting {
            name,
            value: v,
            reason: "is above 1000 m/s, the largest speed of a stability scan (five times any rail vehicle's)",
        })
    } else {
        Ok(())
    }
}

/// Solve the equilibrium of `model` (blocks from `setup` installed) at speed `speed` (m/s),
/// starting from `warm` or the centred state.
pub fn equilibrium(
    model: &dyn Model,
    setup: &ContactSetup,
    eq: Equilibrium,
    speed: f64,
    warm: Option<&[f64]>,
    settings: &SteadySettings,
) -> Result<EquilibriumState, SystemFailure> {
    let case = case_at(eq, speed)?;
    let n = model.info().n_dof();
    let predicted;
    let warm = match warm.filter(|z| z.len() == n) {
        Some(z) => Some(z),
        None if matches!(eq, Equilibrium::Tangent) => {
            predicted = tangent_start(model, setup, speed);
            predicted.as_deref()
        }
        None => None,
    };
    // The equilibrium alone: the linearisation needs no contact report.
    let r = steady::equilibrium(model, setup, &case, warm, settings)
        .map_err(|e| SystemFailure::Input(e.into()))?;
    if let Some(status) = r.failure {
        return Err(SystemFailure::Failed(Box::new(
            EquilibriumFailure::NotConverged {
                status,
                iterations: r.statistics.iterations,
                residual: r.report.residual_norm_scaled,
            },
        )));
    }
    let z = r.z();
    let (q, qd) = model.split_steady(&z);
    Ok(EquilibriumState {
        q,
        qd,
        u: r.u,
        z,
        iterations: r.statistics.iterations,
    })
}

/// The steady case of equilibrium `eq` at `speed` (checked).
fn case_at(eq: Equilibrium, speed: f64) -> Result<CurveCase, SystemFailure> {
    check_speed("speed", speed).map_err(SystemFailure::Input)?;
    let (curvature, cant) = match eq {
        Equilibrium::Tangent => (0.0, 0.0),
        Equilibrium::Curve { curvature, cant } => {
            if !(curvature.is_finite() && cant.is_finite()) {
                return Err(SystemFailure::Input(LinearError::InvalidSetting {
                    name: "curvature/cant",
                    value: if curvature.is_finite() {
                        cant
                    } else {
                        curvature
                    },
                    reason: "must be finite",
                }));
            }
            (curvature, cant)
        }
    };
    Ok(CurveCase {
        curvature,
        cant,
        speed,
    })
}

/// The speed range of a critical-speed search or root locus when none is given, m/s.
pub const DEFAULT_SPEED_RANGE: (f64, f64) = (1.0, 100.0);

/// Settings of the linear analyses.
#[derive(Debug, Clone)]
pub struct LinearSettings {
    /// Critical-speed settings (scan, tolerances, eigen settings).
    pub critical: CriticalSpeedSettings,
    /// Steady solver settings for the equilibrium (the default: [`SteadySettings::default`]
    /// with the residual alone evaluated at the start).
    pub steady: SteadySettings,
    /// Mode-shape components at least this fraction of the largest are listed as dominant.
    /// Default `0.05`.
    pub dominant_threshold: f64,
}

impl Default for LinearSettings {
    fn default() -> Self {
        let mut steady = SteadySettings::default();
        // The equilibria of a speed scan start from the prediction of the speeds solved before,
        // which is usually the root already (exactly so on tangent track for a symmetric
        // vehicle): the residual alone decides.
        steady.newton.jacobian_at_start = false;
        Self {
            critical: CriticalSpeedSettings::default(),
            steady,
            dominant_threshold: 0.05,
        }
    }
}

impl LinearSettings {
    pub(crate) fn validate(&self) -> Result<(), LinearError> {
        let t = self.dominant_threshold;
        if !(t.is_finite() && (0.0..=1.0).contains(&t)) {
            return Err(LinearError::InvalidSetting {
                name: "dominant_threshold",
                value: t,
                reason: "must lie in [0, 1]",
            });
        }
        self.critical.eigen.validate()?;
        Ok(())
    }
}

/// One DOF's part in a reported mode shape.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModeEntry {
    /// DOF name.
    pub dof: String,
    /// Magnitude relative to the largest position component (m and rad compared directly).
    pub magnitude: f64,
    /// Phase relative to the largest component, rad.
    pub phase_rad: f64,
}

pub(crate) fn dominant(shape: &[ModeComponent], threshold: f64) -> Vec<ModeEntry> {
    shape
        .iter()
        .filter(|c| c.magnitude >= threshold)
        .map(|c| ModeEntry {
            dof: c.name.clone(),
            magnitude: c.magnitude,
            phase_rad: c.phase_rad,
        })
        .collect()
}

/// The linear system of `model` at speed `speed` about `eq` (equilibrium solved first).
pub fn system_at(
    model: &dyn Model,
    contact: &LinearContact,
    eq: Equilibrium,
    speed: f64,
    warm: Option<&[f64]>,
    settings: &LinearSettings,
) -> Result<(LinearSystem, EquilibriumState), SystemFailure> {
    // On tangent track the equilibrium moves with speed only through the spin rates, which the
    // warm start (extrapolated in speed) predicts exactly, so the warm start usually is the
    // equilibrium and needs no solve: the linearisation evaluates the forces there anyway, and
    // they are the steady residual (the steady solver's test decides). A curving equilibrium
    // moves with the cant deficiency and is solved.
    let n = model.info().n_dof();
    let tangent = matches!(eq, Equilibrium::Tangent);
    // Without a warm start, tangent track starts from the centred state with the spin rates of
    // zero longitudinal creepage ([`tangent_start`]), usually the equilibrium itself.
    let predicted;
    let warm = match warm.filter(|z| z.len() == n) {
        Some(z) => Some(z),
        None if tangent && speed.is_finite() && speed > 0.0 => {
            predicted = tangent_start(model, &contact.setup, speed);
            predicted.as_deref()
        }
        None => None,
    };
    if let Some(z) = warm.filter(|z| tangent && z.len() == n) {
        let case = case_at(eq, speed)?;
        let u = steady::inputs(model, &case).map_err(|e| SystemFailure::Input(e.into()))?;
        let (q, qd) = model.split_steady(z);
        if let Ok((sys, f)) = linearise_with_forces(model, &q, &qd, &u) {
            if steady::meets_tolerance(model, &u, &f, &settings.steady) {
                let z = z.to_vec();
                return Ok((
                    sys,
                    EquilibriumState {
                        q,
                        qd,
                        u,
                        z,
                        iterations: 0,
                    },
                ));
            }
        }
    }
    let st = equilibrium(model, &contact.setup, eq, speed, warm, &settings.steady)?;
    let sys = linearise(model, &st.q, &st.qd, &st.u).map_err(|error| {
        SystemFailure::Failed(Box::new(EquilibriumFailure::Linearisation { error }))
    })?;
    Ok((sys, st))
}

/// The start of a tangent-track equilibrium solve without a warm start: the centred state
/// (every position zero) with each wheelset's spin perturbation `β̇ = V (1/r(0) − 1/r0)`, which
/// makes the longitudinal creepage `ξ = 1 − r (β̇/V + 1/r0)` of its tread patches vanish
/// (`railcurve_runtime::contact::creep::creepages`; `r(0)` the tread rolling radius of the
/// centred wheelset, `r0` the nominal radius of the block's spin reference `V/r0`, both from the
/// contact table of the wheelset's profile pair). For a left/right symmetric vehicle and
/// profile pair without drive torques this is the equilibrium to rounding, so the steady solve
/// (or the critical-speed search's check of the start) takes no Newton iteration; otherwise it
/// is only a start, and the solver moves to the root. A spin DOF keeps the rate 0 where the
/// prediction does not apply: not exactly one wheel/rail contact on its body, a table that
/// cannot be had or evaluated at `y = 0`, left and right rolling radii that differ, or a
/// flange patch in contact at the centred position. `None` if the model has no spin DOF to
/// predict (the centred state is then the start).
pub(crate) fn tangent_start(
    model: &dyn Model,
    setup: &ContactSetup,
    speed: f64,
) -> Option<Vec<f64>> {
    use railcurve_runtime::contact::block::KIND;
    let info = model.info();
    let mut z = vec![0.0; info.n_dof()];
    let mut any = false;
    for (i, dof) in info.dofs.iter().enumerate() {
        if dof.kind != railcurve_runtime::DofKind::Spin {
            continue;
        }
        let mut slots = info
            .externals
            .iter()
            .filter(|e| e.kind == KIND && e.body == Some(dof.body));
        let (Some(slot), None) = (slots.next(), slots.next()) else {
            continue;
        };
        let pair = slot
            .profile
            .as_deref()
            .unwrap_or(crate::setup::contact::MAIN_PAIR);
        let Some(Ok(table)) = setup.pair_table(pair) else {
            continue;
        };
        let Ok(g) = table.evaluate(0.0) else {
            continue;
        };
        let (r, r_right) = (g.left.tread.rolling_radius, g.right.tread.rolling_radius);
        let flange = [&g.left, &g.right]
            .iter()
            .any(|w| w.flange.as_ref().is_some_and(|f| f.gap <= 0.0));
        let r0 = table.wheelset().nominal_radius;
        if r != r_right || flange || !(r > 0.0 && r0 > 0.0) {
            continue;
        }
        let rate = speed * (1.0 / r - 1.0 / r0);
        if rate.is_finite() {
            z[i] = rate;
            any = true;
        }
    }
    any.then_some(z)
}

/// Warm start for the equilibrium at speed `v` from those solved at other speeds: the linear
/// interpolation or extrapolation in speed through the two nearest (a secant predictor, exact
/// for the spin rates, which are proportional to speed), or, with one speed solved, its state
/// with the cyclic (spin) rates scaled by the ratio of the speeds (exact on tangent track,
/// where the spin rates are the only part of the equilibrium that moves with speed).
/// `cyclic[i]` says whether unknown `i` is a cyclic rate (an empty slice: none is).
pub(crate) fn predict_equilibrium(
    solved: &[(f64, Vec<f64>)],
    v: f64,
    cyclic: &[bool],
) -> Option<Vec<f64>> {
    let mut idx: Vec<usize> = (0..solved.len()).collect();
    idx.sort_by(|&i, &j| (solved[i].0 - v).abs().total_cmp(&(solved[j].0 - v).abs()));
    let (v0, z0) = &solved[*idx.first()?];
    match idx.get(1).map(|&i| &solved[i]) {
        Some((v1, z1)) if v1 != v0 && z1.len() == z0.len() => {
            let t = (v - v0) / (v1 - v0);
            Some(z0.iter().zip(z1).map(|(a, b)| a + t * (b - a)).collect())
        }
        _ => {
            let ratio = v / v0;
            Some(
                z0.iter()
                    .enumerate()
                    .map(|(i, &x)| {
                        if cyclic.get(i).copied().unwrap_or(false) && ratio.is_finite() {
                            x * ratio
                        } else {
                            x
                        }
                    })
                    .collect(),
            )
        }
    }
}

/// Which steady unknowns of `model` are cyclic rates (for [`predict_equilibrium`]).
pub(crate) fn cyclic_unknowns(model: &dyn Model) -> Vec<bool> {
    model
        .info()
        .dofs
        .iter()
        .map(|d| d.kind.is_cyclic())
        .collect()
}
