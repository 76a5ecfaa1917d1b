//! Parameter sweeps of steady curving: one parameter over a grid, on several curves, with warm
//! starts along the grid (natural-parameter continuation; the steady solver itself falls back
//! to a curvature homotopy and multi-start), parallel (rayon) with deterministic output.
//!
//! # Tasks
//!
//! A sweep is cut into [`Task`]s: [`CHAIN_LEN`] consecutive grid points of one curve, the first
//! solved cold, each next one warm-started from the previous converged solution. A task
//! depends on nothing but the set-up, the grid and its curve, so the points are bit for bit the
//! same whichever process or thread runs it, and however many there are: [`run`] runs all tasks
//! on rayon's pool, [`run_tasks`] a selection of them (one [`crate::shard::Shard`] of a Slurm
//! job array, one Dask task), and the union of the selections is the whole sweep.
//!
//! Sweeps can be resumed: [`run`] takes the points an interrupted run finished (`done`) and
//! reports each new point to a callback as it finishes, so a caller can checkpoint them
//! (`railcurve_report::sweep` keeps them in `sweep.partial.csv`). A checkpoint belongs to one
//! run: [`fingerprint`] identifies it (model, decks, overrides, swept parameter and grid,
//! curves), and points of another run must not be reused.

use crate::setup::{SetupError, SetupSpec, TableCache};
use crate::shard::Shard;
use crate::steady::{solve_warm, CurveCase, SteadyError, SteadyResult, SteadySettings};
use railcurve_runtime::Model;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// The swept parameter and its grid (SI).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Vary {
    /// Parameter name.
    pub key: String,
    /// Grid values, SI.
    pub values: Vec<f64>,
    /// Logarithmic spacing (and axis).
    pub log: bool,
}

/// Largest number of grid points of one swept parameter.
pub const MAX_GRID_POINTS: usize = 10_000;

/// Errors of a sweep (bad input). Non-convergence is a per-point status.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SweepError {
    /// Bad `--vary`.
    #[error("--vary: {0}")]
    Vary(String),
    /// The model could not be set up.
    #[error(transparent)]
    Setup(#[from] SetupError),
    /// A grid value violates the model's plausibility checks.
    #[error("{key} = {value}: {reason}")]
    NonPhysical {
        /// Parameter.
        key: String,
        /// Value, SI.
        value: f64,
        /// The violated checks.
        reason: String,
    },
    /// The steady solver rejected its input.
    #[error(transparent)]
    Steady(#[from] SteadyError),
}

impl Vary {
    /// Parse `KEY=START:STOP:N` (START and STOP with optional units) against the model's
    /// parameters.
    pub fn parse(spec: &str, model: &dyn Model, log: bool) -> Result<Vary, SweepError> {
        let (key, range) = spec.split_once('=').ok_or_else(|| {
            SweepError::Vary(format!(
                "`{spec}`: expected KEY=START:STOP:N, e.g. `k_px=1e5 lbf/ft:1e7 lbf/ft:50`"
            ))
        })?;
        let key = key.trim();
        let info = model.info();
        let Some(i) = info.param_index(key) else {
            let names: Vec<&str> = info.params.iter().map(|p| p.name.as_str()).collect();
            let hint = railcurve_codegen::diag::suggest(key, names.iter().copied())
                .map(|h| format!(" (did you mean `{h}`?)"))
                .unwrap_or_default();
            return Err(SweepError::Vary(format!(
                "unknown parameter `{key}`{hint}; model `{}` has {}",
                info.name,
                names.join(", ")
            )));
        };
        let parts: Vec<&str> = range.split(':').collect();
        if parts.len() != 3 {
            return Err(SweepError::Vary(format!(
                "`{range}`: expected START:STOP:N"
            )));
        }
        let dim = railcurve_codegen::units::Dim(info.params[i].dim);
        let q = |t: &str, what: &str| {
            railcurve_codegen::units::parse_quantity(t, Some(dim))
                .map_err(|e| SweepError::Vary(format!("{what} `{t}`: {e}")))
        };
        let (a, b) = (q(parts[0], "START")?, q(parts[1], "STOP")?);
        let n: usize = parts[2].trim().parse().map_err(|_| {
            SweepError::Vary(format!("N `{}` must be a whole number ≥ 2", parts[2]))
        })?;
        if !(2..=MAX_GRID_POINTS).contains(&n) {
            return Err(SweepError::Vary(format!(
                "N = {n}: choose 2 to {MAX_GRID_POINTS} points"
            )));
        }
        if log && (a <= 0.0 || b <= 0.0) {
            return Err(SweepError::Vary(
                "--log needs positive START and STOP".into(),
            ));
        }
        // The grid's ends must lie inside the parameter's declared bounds (an interval holds
        // every value between its ends), checked before any point is solved.
        for (v, t, end) in [(a, parts[0], "START"), (b, parts[1], "STOP")] {
            crate::setup::check_bounds(info, i, v, Some(t.trim()), end)
                .map_err(|e| SweepError::Vary(e.to_string()))?;
        }
        Ok(Vary {
            key: key.to_string(),
            values: grid(a, b, n, log),
            log,
        })
    }

    /// The first and last grid values.
    pub fn range(&self) -> (f64, f64) {
        (
            self.values.first().copied().unwrap_or(f64::NAN),
            self.values.last().copied().unwrap_or(f64::NAN),
        )
    }
}

/// `n` values from `a` to `b`, equally spaced (in the logarithm if `log`).
pub fn grid(a: f64, b: f64, n: usize, log: bool) -> Vec<f64> {
    (0..n)
        .map(|k| {
            let t = if n > 1 {
                k as f64 / (n - 1) as f64
            } else {
                0.0
            };
            if log {
                (a.ln() + t * (b.ln() - a.ln())).exp()
            } else {
                a + t * (b - a)
            }
        })
        .collect()
}

/// One swept curve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepCurve {
    /// Label (e.g. `10°`).
    pub label: String,
    /// The case.
    pub case: CurveCase,
}

/// The curves of a sweep from degrees of curve (chord definition, right-hand), all with
/// superelevation `superelevation_in` (over `rail_spacing_m`) and either the speed of cant
/// deficiency `cant_deficiency_in` (0: balance speed) or one fixed speed `speed_mps`. Labels are
/// `{deg}°`.
pub fn curves_from_degrees(
    degrees: &[f64],
    superelevation_in: f64,
    rail_spacing_m: f64,
    cant_deficiency_in: f64,
    speed_mps: Option<f64>,
) -> Result<Vec<SweepCurve>, SweepError> {
    use railcurve_runtime::track::geometry as tg;
    let bad = |flag: &str, e: &dyn std::fmt::Display| SweepError::Vary(format!("--{flag}: {e}"));
    if degrees.is_empty() {
        return Err(SweepError::Vary(
            "--curve-deg: give at least one curve".into(),
        ));
    }
    let cant = tg::superelevation_from_inches(superelevation_in, rail_spacing_m)
        .map_err(|e| bad("superelevation-in", &e))?;
    let phi_d = tg::superelevation_from_inches(cant_deficiency_in, rail_spacing_m)
        .map_err(|e| bad("cant-deficiency-in", &e))?;
    let mut curves = Vec::new();
    for &d in degrees {
        if !(d.is_finite() && d > 0.0) {
            return Err(bad(
                "curve-deg",
                &format!("{d}: curves must be positive degrees"),
            ));
        }
        let k =
            tg::curvature_from_degree(d, tg::DegreeDefinition::Chord, tg::CurveDirection::Right)
                .map_err(|e| bad("curve-deg", &e))?;
        let speed = match speed_mps {
            Some(v) if v.is_finite() && v > 0.0 => v,
            Some(v) => return Err(bad("speed-mps", &format!("{v}: must be positive"))),
            None => tg::speed_from_cant_deficiency(k, cant, phi_d)
                .map_err(|e| bad("cant-deficiency-in", &e))?,
        };
        curves.push(SweepCurve {
            label: format!("{d}°"),
            case: CurveCase {
                curvature: k,
                cant,
                speed,
            },
        });
    }
    Ok(curves)
}

/// One finished point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// Curve index.
    pub curve: usize,
    /// Grid index.
    pub index: usize,
    /// Parameter value (SI).
    pub value: f64,
    /// Whether the steady solve converged.
    pub converged: bool,
    /// The steady status, as text.
    pub status: String,
    /// Work at the flanging wheel, N.
    pub flanging_work_n: Option<f64>,
    /// Total work, N.
    pub total_work_n: Option<f64>,
    /// Leading wheelset angle of attack, rad.
    pub lead_aoa_rad: Option<f64>,
    /// Leading outer wheel lateral force, N.
    pub lead_outer_force_n: Option<f64>,
    /// Leading wheelset L/V.
    pub lead_l_over_v: Option<f64>,
}

impl Point {
    /// The point of a steady result.
    pub fn from_result(curve: usize, index: usize, value: f64, r: &SteadyResult) -> Point {
        let lead = r.lead().filter(|_| r.converged);
        Point {
            curve,
            index,
            value,
            converged: r.converged,
            status: r.status.to_string(),
            flanging_work_n: r.flanging_wheel_work_n,
            total_work_n: r.total_work_n,
            lead_aoa_rad: lead.map(|w| w.angle_of_attack_rad),
            lead_outer_force_n: lead.map(|w| w.outer_wheel_lateral_n),
            lead_l_over_v: lead.map(|w| w.l_over_v_max),
        }
    }
}

/// The fingerprint of a sweep run: the set-up's ([`SetupSpec::fingerprint`]) with the swept
/// parameter, its grid and the curves. Points of a checkpoint with another fingerprint belong
/// to another run.
pub fn fingerprint(setup: &SetupSpec, vary: &Vary, curves: &[SweepCurve]) -> String {
    let text = format!(
        "{}|{}|{}|{:?}|{:?}",
        setup.fingerprint(),
        vary.key,
        vary.log,
        vary.values.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        curves
            .iter()
            .map(|c| (
                c.label.clone(),
                c.case.curvature.to_bits(),
                c.case.cant.to_bits(),
                c.case.speed.to_bits()
            ))
            .collect::<Vec<_>>()
    );
    format!("{:016x}", crate::setup::fnv1a(text.as_bytes()))
}

/// Grid points per [`Task`]: long enough that the warm starts pay (a cold solve costs several
/// warm ones), short enough that a sweep of one curve still spreads over many workers.
pub const CHAIN_LEN: usize = 16;

/// One task of a sweep: grid points `start..end` of curve `curve`, solved in order with warm
/// starts (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Task {
    /// Task number, `0..tasks().len()`.
    pub id: usize,
    /// Curve index.
    pub curve: usize,
    /// First grid index.
    pub start: usize,
    /// One past the last grid index.
    pub end: usize,
}

/// The tasks of a sweep of `n_values` grid points on `n_curves` curves, numbered along the
/// grid first and then across the curves (the first 16 points of every curve, then the next
/// 16, ...), so that dealing them out in turn ([`Shard`]) gives every shard about the same
/// number of points, the short last chunks of the curves included.
pub fn tasks(n_curves: usize, n_values: usize) -> Vec<Task> {
    let mut out = Vec::new();
    for start in (0..n_values).step_by(CHAIN_LEN) {
        for curve in 0..n_curves {
            out.push(Task {
                id: out.len(),
                curve,
                start,
                end: (start + CHAIN_LEN).min(n_values),
            });
        }
    }
    out
}

/// The tasks of shard `shard` of a sweep.
pub fn shard_tasks(shard: Shard, n_curves: usize, n_values: usize) -> Vec<Task> {
    tasks(n_curves, n_values)
        .into_iter()
        .filter(|t| shard.owns(t.id))
        .collect()
}

/// Run a sweep of `vary` on `curves` for the model of `setup` (all its [`tasks`], in parallel,
/// tables from `cache`). Points in `done` (an interrupted run's, same fingerprint) are kept and
/// not recomputed (the next point of their task then starts from the last solution before them); `on_point` is called after
/// every newly finished point. Points come back sorted by curve, then grid index.
pub fn run(
    setup: &SetupSpec,
    cache: &TableCache,
    vary: &Vary,
    curves: &[SweepCurve],
    done: &[Point],
    on_point: &(dyn Fn(&Point) + Sync),
) -> Result<Vec<Point>, SweepError> {
    let all = tasks(curves.len(), vary.values.len());
    run_tasks(setup, cache, vary, curves, &all, done, on_point)
}

/// Run the tasks `selection` of a sweep (see [`run`]), in parallel; the points of each are those
/// the whole sweep gives, bit for bit.
pub fn run_tasks(
    setup: &SetupSpec,
    cache: &TableCache,
    vary: &Vary,
    curves: &[SweepCurve],
    selection: &[Task],
    done: &[Point],
    on_point: &(dyn Fn(&Point) + Sync),
) -> Result<Vec<Point>, SweepError> {
    let done: HashMap<(usize, usize), &Point> = done
        .iter()
        .filter(|p| {
            vary.values
                .get(p.index)
                .is_some_and(|v| (v - p.value).abs() <= 1e-9 * v.abs().max(1e-300))
                && p.curve < curves.len()
        })
        .map(|p| ((p.curve, p.index), p))
        .collect();
    for t in selection {
        if t.curve >= curves.len() || t.start >= t.end || t.end > vary.values.len() {
            return Err(SweepError::Vary(format!(
                "task {} (curve {}, points {}..{}) is not a task of this sweep of {} points on {} curves",
                t.id,
                t.curve,
                t.start,
                t.end,
                vary.values.len(),
                curves.len()
            )));
        }
    }
    let results: Vec<Result<Vec<Point>, SweepError>> = selection
        .par_iter()
        .map(|t| {
            let mut a = setup.build(cache)?;
            let case = &curves[t.curve].case;
            let mut pts = Vec::with_capacity(t.end - t.start);
            let mut warm: Option<Vec<f64>> = None;
            for k in t.start..t.end {
                let v = vary.values[k];
                if let Some(p) = done.get(&(t.curve, k)) {
                    pts.push((*p).clone());
                    continue;
                }
                a.set_param(&vary.key, v)
                    .map_err(|e| SweepError::NonPhysical {
                        key: vary.key.clone(),
                        value: v,
                        reason: e.to_string(),
                    })?;
                let r = solve_warm(
                    a.model.as_ref(),
                    &a.contact,
                    case,
                    warm.as_deref(),
                    &SteadySettings::default(),
                )?;
                if r.converged {
                    warm = Some(r.z());
                }
                let p = Point::from_result(t.curve, k, v, &r);
                on_point(&p);
                pts.push(p);
            }
            Ok(pts)
        })
        .collect();
    let mut points = Vec::new();
    for r in results {
        points.extend(r?);
    }
    points.sort_by_key(|p| (p.curve, p.index));
    Ok(points)
}
