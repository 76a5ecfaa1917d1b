//! Natural-parameter continuation with warm starts, a secant predictor and step halving.
//!
//! For a family `r(x; p) = 0` the solution is followed through the requested parameter values
//! `p_0, p_1, …` (for example curvatures of increasing severity, or speeds). From the last
//! converged point `(p_a, x_a)` toward the next target `p_b` the solver tries the step
//! `h = p_b − p_a` first; the initial guess is `x_a` (warm start) or, with
//! [`Predictor::Secant`] and two converged points, the linear extrapolation
//! `x_a + (x_a − x_prev) h / (p_a − p_prev)`. If Newton fails the step is halved and retried from
//! `(p_a, x_a)`; after a success the step grows by `growth` again (never beyond the target, nor
//! beyond `max_step`). The first step toward each target can be limited with `initial_step`
//! (a homotopy from an easy problem at `p = 0` to the real one at `p = 1` takes a few short
//! steps rather than trying the whole way at once). When `|h|` falls below
//! `min_step · max(1, |p_b|)` the sweep stops with [`ContinuationStatus::StepTooSmall`]; after
//! `max_failures` failed solves in all, with [`ContinuationStatus::FailureLimit`]. This is the simplest continuation (Allgower & Georg,
//! *Introduction to Numerical Continuation Methods*, 2003, ch. 1); it cannot pass turning points,
//! where the solution branch folds back in `p`.

use super::{newton, NewtonReport, NewtonSettings, Problem, SolveError, Statistics};
use serde::{Deserialize, Serialize};

/// How the initial guess at a new parameter value is formed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Predictor {
    /// The last converged solution.
    Constant,
    /// Linear extrapolation through the last two converged solutions (falls back to
    /// [`Predictor::Constant`] at the first step).
    Secant,
}

/// Settings of [`continuation`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ContinuationSettings {
    /// Newton settings used at every parameter value.
    pub newton: NewtonSettings,
    /// Predictor. Default [`Predictor::Secant`].
    pub predictor: Predictor,
    /// Smallest step relative to `max(1, |target|)` before giving up. Default `1e-10`.
    pub min_step: f64,
    /// Maximum number of Newton solves in the whole sweep. Default `10 000`.
    pub max_solves: usize,
    /// Largest first step toward each target (absolute, in the parameter's units); `None` (the
    /// default) tries the whole interval first.
    pub initial_step: Option<f64>,
    /// Largest step (absolute); `None` (the default): no limit.
    pub max_step: Option<f64>,
    /// Factor by which the step grows after a success, ≥ 1. Default `2`.
    pub growth: f64,
    /// Failed Newton solves (step halvings) allowed in the whole sweep before giving up.
    /// Default `usize::MAX` (limited by `min_step` and `max_solves` only).
    pub max_failures: usize,
}

impl Default for ContinuationSettings {
    fn default() -> Self {
        Self {
            newton: NewtonSettings::default(),
            predictor: Predictor::Secant,
            min_step: 1e-10,
            max_solves: 10_000,
            initial_step: None,
            max_step: None,
            growth: 2.0,
            max_failures: usize::MAX,
        }
    }
}

/// One requested parameter value of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct ContinuationPoint {
    /// Parameter value.
    pub parameter: f64,
    /// The Newton report of the final solve at this parameter value.
    pub report: NewtonReport,
    /// Intermediate parameter values that had to be inserted to reach it.
    pub substeps: usize,
    /// Failed Newton solves (each followed by a step halving) on the way to it.
    pub halvings: usize,
}

/// Outcome of [`continuation`].
#[derive(Debug, Clone, PartialEq)]
pub enum ContinuationStatus {
    /// Every requested parameter value converged.
    Completed,
    /// The step had to be reduced below `min_step` between the last converged parameter value
    /// and the target.
    StepTooSmall {
        /// Last converged parameter value.
        parameter: f64,
        /// The target that could not be reached.
        target: f64,
        /// The report of the last failed solve.
        last: Box<NewtonReport>,
    },
    /// The solve budget `max_solves` was exhausted.
    SolveLimit {
        /// Last converged parameter value.
        parameter: f64,
    },
    /// `max_failures` Newton solves failed.
    FailureLimit {
        /// Last converged parameter value.
        parameter: f64,
        /// The target that could not be reached.
        target: f64,
        /// The report of the last failed solve.
        last: Box<NewtonReport>,
    },
    /// The solution at the first parameter value (from the user's guess) did not converge.
    StartFailed {
        /// The report of that solve.
        report: Box<NewtonReport>,
    },
}

/// Result of [`continuation`].
#[derive(Debug, Clone, PartialEq)]
pub struct ContinuationReport {
    /// Outcome of the sweep.
    pub status: ContinuationStatus,
    /// Converged requested points, in order.
    pub points: Vec<ContinuationPoint>,
    /// Total work of all Newton solves.
    pub statistics: Statistics,
    /// Number of Newton solves.
    pub solves: usize,
}

/// Follow the solution of the problems `build(p)` through `targets` (monotonic or not; each is
/// reached from the previous converged one), starting from `x0` at `targets[0]`. An error of
/// `build` (a problem that cannot be posed at `p`) ends the sweep with that error.
pub fn continuation<P, B>(
    mut build: B,
    targets: &[f64],
    x0: &[f64],
    settings: &ContinuationSettings,
) -> Result<ContinuationReport, SolveError>
where
    P: Problem,
    B: FnMut(f64) -> Result<P, SolveError>,
{
    if targets.is_empty() {
        return Err(SolveError::Dimension {
            what: "targets",
            expected: 1,
            found: 0,
        });
    }
    if let Some(i) = targets.iter().position(|p| !p.is_finite()) {
        return Err(SolveError::InvalidSetting {
            name: "targets",
            value: targets[i],
            reason: "parameter values must be finite",
        });
    }
    if !(settings.min_step.is_finite() && settings.min_step > 0.0 && settings.min_step < 1.0) {
        return Err(SolveError::InvalidSetting {
            name: "min_step",
            value: settings.min_step,
            reason: "must lie in (0, 1)",
        });
    }
    if !(settings.growth.is_finite() && settings.growth >= 1.0) {
        return Err(SolveError::InvalidSetting {
            name: "growth",
            value: settings.growth,
            reason: "must be finite and at least 1",
        });
    }
    for (name, v) in [
        ("initial_step", settings.initial_step),
        ("max_step", settings.max_step),
    ] {
        if let Some(h) = v {
            if !(h.is_finite() && h > 0.0) {
                return Err(SolveError::InvalidSetting {
                    name,
                    value: h,
                    reason: "must be positive and finite",
                });
            }
        }
    }
    // The step toward `target` from `from`, limited to `limit` in magnitude.
    let limited = |h: f64, limit: Option<f64>| match limit {
        Some(l) if h.abs() > l => l.copysign(h),
        _ => h,
    };
    let mut failures = 0usize;
    let mut stats = Statistics::default();
    let mut solves = 0usize;
    let mut points = Vec::with_capacity(targets.len());

    let mut problem = build(targets[0])?;
    let first = newton::solve(&mut problem, x0, &settings.newton)?;
    solves += 1;
    stats.accumulate(&first.statistics);
    if !first.status.is_converged() {
        return Ok(ContinuationReport {
            status: ContinuationStatus::StartFailed {
                report: Box::new(first),
            },
            points,
            statistics: stats,
            solves,
        });
    }
    let mut pa = targets[0];
    let mut xa = first.x.clone();
    let mut prev: Option<(f64, nalgebra::DVector<f64>)> = None;
    points.push(ContinuationPoint {
        parameter: pa,
        report: first,
        substeps: 0,
        halvings: 0,
    });

    for &target in &targets[1..] {
        let mut h = limited(
            limited(target - pa, settings.initial_step),
            settings.max_step,
        );
        let mut substeps = 0;
        let mut halvings = 0;
        loop {
            if solves >= settings.max_solves {
                return Ok(ContinuationReport {
                    status: ContinuationStatus::SolveLimit { parameter: pa },
                    points,
                    statistics: stats,
                    solves,
                });
            }
            let p = if (pa + h - target).abs() <= f64::EPSILON * target.abs() {
                target
            } else {
                pa + h
            };
            let guess = match (&prev, settings.predictor) {
                (Some((pp, xp)), Predictor::Secant) if pa != *pp => {
                    &xa + (&xa - xp) * ((p - pa) / (pa - pp))
                }
                _ => xa.clone(),
            };
            let mut problem = build(p)?;
            let rep = newton::solve(&mut problem, guess.as_slice(), &settings.newton)?;
            solves += 1;
            stats.accumulate(&rep.statistics);
            if rep.status.is_converged() {
                prev = Some((pa, xa));
                pa = p;
                xa = rep.x.clone();
                if p == target {
                    points.push(ContinuationPoint {
                        parameter: p,
                        report: rep,
                        substeps,
                        halvings,
                    });
                    break;
                }
                substeps += 1;
                // Grow again after a success, without overshooting the target.
                let remaining = target - pa;
                let grown = limited(settings.growth * h, settings.max_step);
                h = if grown.abs() >= remaining.abs() {
                    remaining
                } else {
                    grown
                };
            } else {
                halvings += 1;
                failures += 1;
                if failures >= settings.max_failures {
                    return Ok(ContinuationReport {
                        status: ContinuationStatus::FailureLimit {
                            parameter: pa,
                            target,
                            last: Box::new(rep),
                        },
                        points,
                        statistics: stats,
                        solves,
                    });
                }
                h *= 0.5;
                if h.abs() < settings.min_step * target.abs().max(1.0) {
                    return Ok(ContinuationReport {
                        status: ContinuationStatus::StepTooSmall {
                            parameter: pa,
                            target,
                            last: Box::new(rep),
                        },
                        points,
                        statistics: stats,
                        solves,
                    });
                }
            }
        }
    }
    Ok(ContinuationReport {
        status: ContinuationStatus::Completed,
        points,
        statistics: stats,
        solves,
    })
}
