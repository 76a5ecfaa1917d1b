//! The curving/stability tradeoff (the seed's chapter 4): the linear critical speed on tangent
//! track (eigenvalues of the linearised model, contact linearised by its local gradients)
//! against the steady-state work at the flanging wheel, as suspension stiffnesses vary.
//!
//! * [`tradeoff`]: one parameter of a design family over a grid (the seed's figs 4.3–4.10);
//! * [`tune`]: the value of a family's parameter that gives a target critical speed (the seed
//!   tunes its designs to 120 mph);
//! * [`region_map`]: the design regions over a grid of two parameters — which designs are
//!   stable, which curve well, and the boundaries between (the seed's figs 2.18, 4.1, 4.2), in
//!   the plane of the two parameters or in the truck's shear/bending stiffness plane.
//!
//! A critical-speed analysis that fails (no equilibrium at some speed, an eigenvalue iteration
//! that does not converge) decides nothing: it is carried as its status
//! ([`StabilityVerdict`]), a tuning that meets one stops with [`TuneOutcome::AnalysisFailed`],
//! and a region-map cell that meets one is [`RegionClass::Undetermined`] — never "stable".

use crate::contracts::shear_bending;
use crate::linear::{
    critical_speed, CriticalSpeedResult, CriticalStatus, Equilibrium, LinearContact, LinearError,
    LinearSettings,
};
use crate::setup::{Assembly, DeckError, SetupError, SetupSpec, TableCache};
use crate::steady::{solve, CurveCase, SteadyError, SteadyResult, SteadySettings};
use crate::units::MPS_PER_MPH;
use railcurve_runtime::stability::CriticalSpeedStatus;
use rayon::prelude::*;
use serde::Serialize;

/// The seed's common critical speed of its baseline designs, 120 mph, in m/s.
pub const TARGET_CRITICAL_SPEED: f64 = 120.0 * MPS_PER_MPH;

/// Speed range of the critical-speed searches, m/s.
pub const V_RANGE: (f64, f64) = (5.0, 150.0);

/// Why a tradeoff analysis could not run (bad input); solver outcomes are statuses.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TradeoffError {
    /// The design could not be set up.
    #[error(transparent)]
    Setup(#[from] SetupError),
    /// A parameter value could not be set.
    #[error(transparent)]
    Param(#[from] DeckError),
    /// The linear analysis rejected its input.
    #[error(transparent)]
    Linear(#[from] LinearError),
    /// The steady solver rejected its input.
    #[error(transparent)]
    Steady(#[from] SteadyError),
    /// A setting is out of range.
    #[error("{0}")]
    Invalid(String),
}

/// A design family: a set-up and the stiffness that is varied over a range (SI).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DesignFamily {
    /// Display name.
    pub name: String,
    /// The design's set-up (model, deck, overrides, profiles).
    pub setup: SetupSpec,
    /// Varied parameter.
    pub key: String,
    /// Its range (SI), swept or searched logarithmically.
    pub range: (f64, f64),
}

/// What a critical-speed analysis decided (module docs).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StabilityVerdict {
    /// The analysis status.
    pub status: CriticalStatus,
    /// Critical speed, m/s, when found.
    pub critical_speed_mps: Option<f64>,
    /// Highest speed known to be stable, m/s.
    pub stable_up_to_mps: Option<f64>,
    /// Speed range analysed, m/s.
    pub range_mps: [f64; 2],
}

impl StabilityVerdict {
    /// The verdict of a critical-speed result.
    pub fn of(r: &CriticalSpeedResult) -> Self {
        Self {
            status: r.status.clone(),
            critical_speed_mps: r.critical_speed_mps,
            stable_up_to_mps: r.stable_up_to_mps,
            range_mps: r.speed_range_mps,
        }
    }

    /// The effective critical speed, m/s: the crossing when found, the top of the range when
    /// stable throughout (a lower bound), the bottom when already unstable there (an upper
    /// bound); `None` when the analysis failed.
    pub fn effective_critical_speed(&self) -> Option<f64> {
        match self.status {
            CriticalSpeedStatus::Found => self.critical_speed_mps,
            CriticalSpeedStatus::StableThroughout => Some(self.range_mps[1]),
            CriticalSpeedStatus::UnstableAtMinimum => Some(self.range_mps[0]),
            _ => None,
        }
    }

    /// Whether the design is stable up to `speed` (m/s): `None` when the analysis could not
    /// decide (it failed below `speed`, or `speed` is beyond a range found stable throughout).
    pub fn stable_at(&self, speed: f64) -> Option<bool> {
        match self.status {
            CriticalSpeedStatus::Found => self.critical_speed_mps.map(|v| speed < v),
            CriticalSpeedStatus::UnstableAtMinimum => Some(false),
            CriticalSpeedStatus::StableThroughout => (speed <= self.range_mps[1]).then_some(true),
            // A failure after a stretch known to be stable still decides below it.
            _ => match self.stable_up_to_mps {
                Some(v) if speed <= v => Some(true),
                _ => None,
            },
        }
    }

    /// `V_cr,eff − target`, m/s (positive: stable at the target): `None` when undecided.
    pub fn margin(&self, target: f64) -> Option<f64> {
        match self.stable_at(target) {
            None => None,
            Some(_) => self.effective_critical_speed().map(|v| v - target),
        }
    }
}

/// The critical speed of an assembled design on tangent track over [`V_RANGE`].
pub fn stability(a: &Assembly) -> Result<StabilityVerdict, TradeoffError> {
    let r = critical_speed(
        a.model.as_ref(),
        &LinearContact::local(&a.contact),
        Equilibrium::Tangent,
        V_RANGE.0,
        V_RANGE.1,
        &LinearSettings::default(),
    )?;
    Ok(StabilityVerdict::of(&r))
}

/// Steady curving of an assembled design on each case (from the centred state).
pub fn curving(a: &Assembly, cases: &[CurveCase]) -> Result<Vec<SteadyResult>, TradeoffError> {
    cases
        .iter()
        .map(|c| {
            Ok(solve(
                a.model.as_ref(),
                &a.contact,
                c,
                None,
                &SteadySettings::default(),
            )?)
        })
        .collect()
}

/// One point of a tradeoff curve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TradeoffPoint {
    /// Parameter value, SI.
    pub value: f64,
    /// The stability analysis.
    pub stability: StabilityVerdict,
    /// Flanging-wheel work per curve, N (`None` without equilibrium).
    pub work: Vec<Option<f64>>,
    /// Truck shear and bending stiffness (N/m, N·m/rad), if the model is a two-axle truck
    /// ([`shear_bending`]).
    pub shear_bending: Option<(f64, f64)>,
}

/// Sweep `family`'s parameter over `values`: critical speed and the flanging-wheel work on
/// each of `cases`.
pub fn tradeoff(
    family: &DesignFamily,
    cache: &TableCache,
    values: &[f64],
    cases: &[CurveCase],
) -> Result<Vec<TradeoffPoint>, TradeoffError> {
    let mut a = family.setup.build(cache)?;
    let mut out = Vec::with_capacity(values.len());
    for &v in values {
        a.set_param(&family.key, v)?;
        let stability = stability(&a)?;
        let work = curving(&a, cases)?
            .into_iter()
            .map(|r| r.flanging_wheel_work_n)
            .collect();
        out.push(TradeoffPoint {
            value: v,
            stability,
            work,
            shear_bending: shear_bending(a.model.as_ref()),
        });
    }
    Ok(out)
}

/// How a tuning ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum TuneOutcome {
    /// The value giving the target critical speed.
    Tuned {
        /// Parameter value, SI.
        value: f64,
        /// Its (effective) critical speed, m/s.
        critical_speed_mps: f64,
    },
    /// The target is not between the critical speeds at the ends of the range.
    NotBracketed {
        /// Effective critical speed at the low end, m/s.
        low_mps: f64,
        /// Effective critical speed at the high end, m/s.
        high_mps: f64,
    },
    /// A critical-speed analysis failed at this value: nothing can be said.
    AnalysisFailed {
        /// Parameter value, SI.
        value: f64,
        /// Its status.
        status: CriticalStatus,
    },
}

/// Tune `family`'s parameter so that the critical speed is `target` (m/s): bisection in the
/// logarithm of the parameter over the family's range, assuming the critical speed is monotone
/// in it there, to a relative bracket of 1e-3 (at most 30 steps).
pub fn tune(
    family: &DesignFamily,
    cache: &TableCache,
    target: f64,
) -> Result<TuneOutcome, TradeoffError> {
    let (a0, b0) = family.range;
    if !(a0 > 0.0 && b0 > a0 && b0.is_finite()) {
        return Err(TradeoffError::Invalid(format!(
            "tuning range of `{}` must be 0 < low < high, got {a0}..{b0}",
            family.key
        )));
    }
    let mut a = family.setup.build(cache)?;
    // The effective critical speed at `v`, or the failure.
    let mut at = |v: f64| -> Result<Result<f64, TuneOutcome>, TradeoffError> {
        a.set_param(&family.key, v)?;
        let s = stability(&a)?;
        Ok(s.effective_critical_speed()
            .ok_or(TuneOutcome::AnalysisFailed {
                value: v,
                status: s.status,
            }))
    };
    let (mut lo, mut hi) = (a0.ln(), b0.ln());
    let vlo = match at(lo.exp())? {
        Ok(v) => v,
        Err(o) => return Ok(o),
    };
    let vhi = match at(hi.exp())? {
        Ok(v) => v,
        Err(o) => return Ok(o),
    };
    if (vlo - target) * (vhi - target) > 0.0 {
        return Ok(TuneOutcome::NotBracketed {
            low_mps: vlo,
            high_mps: vhi,
        });
    }
    let rising = vhi > vlo;
    for _ in 0..30 {
        let mid = 0.5 * (lo + hi);
        let g = match at(mid.exp())? {
            Ok(v) => v - target,
            Err(o) => return Ok(o),
        };
        if (g > 0.0) == rising {
            hi = mid;
        } else {
            lo = mid;
        }
        if hi - lo < 1e-3 {
            break;
        }
    }
    let value = (0.5 * (lo + hi)).exp();
    Ok(match at(value)? {
        Ok(v) => TuneOutcome::Tuned {
            value,
            critical_speed_mps: v,
        },
        Err(o) => o,
    })
}

/// One axis of a region map: a parameter and its grid (SI).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RegionAxis {
    /// Parameter.
    pub key: String,
    /// Grid values, SI.
    pub values: Vec<f64>,
    /// Logarithmic grid (the boundaries are interpolated in the logarithm).
    pub log: bool,
}

/// The plane a region map is drawn in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RegionPlane {
    /// The two parameters' values.
    Parameters,
    /// The truck's effective bending (x) and shear (y) stiffness ([`shear_bending`]); needs a
    /// two-axle truck whose bending stiffness varies with the x parameter only and shear with
    /// the y parameter only (the interaxle `k_b2` and `k_s2`, say).
    ShearBending,
}

/// The criteria of a region map.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RegionCriteria {
    /// Stable: critical speed at least this, m/s.
    pub target_critical_speed_mps: f64,
    /// The curve of the curving criterion.
    pub curve: CurveCase,
    /// Curves well: flanging-wheel work on `curve` at most this, N (`None`: no curving
    /// criterion).
    pub work_limit_n: Option<f64>,
}

/// The class of a region-map design.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RegionClass {
    /// Stable at the target and within the work limit.
    StableAndCurvesWell,
    /// Stable, above the work limit (or no limit given).
    StableOnly,
    /// Within the work limit, unstable.
    CurvesWellOnly,
    /// Neither.
    Neither,
    /// A criterion could not be evaluated (a failed critical-speed analysis, no steady
    /// equilibrium on the curve).
    Undetermined,
}

impl RegionClass {
    /// Every class, in display order.
    pub const ALL: [RegionClass; 5] = [
        RegionClass::StableAndCurvesWell,
        RegionClass::StableOnly,
        RegionClass::CurvesWellOnly,
        RegionClass::Neither,
        RegionClass::Undetermined,
    ];

    /// Human label.
    pub fn label(self) -> &'static str {
        match self {
            RegionClass::StableAndCurvesWell => "stable and curves well",
            RegionClass::StableOnly => "stable only",
            RegionClass::CurvesWellOnly => "curves well only",
            RegionClass::Neither => "neither",
            RegionClass::Undetermined => "undetermined (an analysis failed)",
        }
    }
}

/// One design of a region map.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RegionCell {
    /// Index along the x axis.
    pub i: usize,
    /// Index along the y axis.
    pub j: usize,
    /// x parameter value, SI.
    pub x_value: f64,
    /// y parameter value, SI.
    pub y_value: f64,
    /// Shear and bending stiffness of the design, if a two-axle truck.
    pub shear_bending: Option<(f64, f64)>,
    /// Stability.
    pub stability: StabilityVerdict,
    /// Flanging-wheel work on the criterion curve, N.
    pub work_n: Option<f64>,
    /// Class.
    pub class: RegionClass,
}

/// A region map (module docs).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RegionMap {
    /// x axis (the parameter).
    pub x: RegionAxis,
    /// y axis.
    pub y: RegionAxis,
    /// The plane of the coordinates and boundaries.
    pub plane: RegionPlane,
    /// Criteria.
    pub criteria: RegionCriteria,
    /// The designs, x index fastest.
    pub cells: Vec<RegionCell>,
    /// Plane coordinates of the x grid (the parameter values, or the bending stiffness).
    pub x_coords: Vec<f64>,
    /// Plane coordinates of the y grid (the parameter values, or the shear stiffness).
    pub y_coords: Vec<f64>,
    /// The stability boundary (critical speed = target) as segments in plane coordinates, each
    /// followed by a `(NaN, NaN)` separator.
    pub stability_boundary: Vec<(f64, f64)>,
    /// The curving boundary (work = limit), likewise (empty without a work limit).
    pub curving_boundary: Vec<(f64, f64)>,
}

impl RegionMap {
    /// Number of designs of a class.
    pub fn count(&self, class: RegionClass) -> usize {
        self.cells.iter().filter(|c| c.class == class).count()
    }

    /// Number of segments of a boundary.
    pub fn segments(boundary: &[(f64, f64)]) -> usize {
        boundary.iter().filter(|p| p.0.is_nan()).count()
    }
}

/// The region map of `setup` over the grid `x` × `y` (module docs): every design's critical
/// speed and flanging-wheel work on the criterion curve (in parallel), its class, and the
/// boundaries — the zero contours of `V_cr,eff − target` and of `limit − W`, interpolated
/// linearly between grid designs in the plane coordinates (in their logarithm for log axes;
/// [`zero_contour`]). Cells that could not be evaluated are left out of the contours.
pub fn region_map(
    setup: &SetupSpec,
    cache: &TableCache,
    x: &RegionAxis,
    y: &RegionAxis,
    plane: RegionPlane,
    criteria: &RegionCriteria,
) -> Result<RegionMap, TradeoffError> {
    if x.key == y.key {
        return Err(TradeoffError::Invalid(format!(
            "both axes vary `{}`; choose a second parameter",
            x.key
        )));
    }
    let (nx, ny) = (x.values.len(), y.values.len());
    if nx < 2 || ny < 2 {
        return Err(TradeoffError::Invalid(
            "a region map needs at least 2 × 2 designs".into(),
        ));
    }
    let target = criteria.target_critical_speed_mps;
    let cells: Vec<Result<RegionCell, TradeoffError>> = (0..nx * ny)
        .into_par_iter()
        .map(|idx| {
            let (i, j) = (idx % nx, idx / nx);
            let mut a = setup.build(cache)?;
            a.set_param(&x.key, x.values[i])?;
            a.set_param(&y.key, y.values[j])?;
            let stability = stability(&a)?;
            let work_n =
                curving(&a, std::slice::from_ref(&criteria.curve))?[0].flanging_wheel_work_n;
            let stable = stability.stable_at(target);
            let curves = match criteria.work_limit_n {
                Some(l) => work_n.map(|w| w <= l),
                None => Some(false),
            };
            let class = match (stable, curves) {
                (Some(true), Some(true)) => RegionClass::StableAndCurvesWell,
                (Some(true), Some(false)) => RegionClass::StableOnly,
                (Some(false), Some(true)) => RegionClass::CurvesWellOnly,
                (Some(false), Some(false)) => RegionClass::Neither,
                _ => RegionClass::Undetermined,
            };
            Ok(RegionCell {
                i,
                j,
                x_value: x.values[i],
                y_value: y.values[j],
                shear_bending: shear_bending(a.model.as_ref()),
                stability,
                work_n,
                class,
            })
        })
        .collect();
    let cells = cells.into_iter().collect::<Result<Vec<_>, _>>()?;
    let cell = |i: usize, j: usize| &cells[j * nx + i];
    let (x_coords, y_coords): (Vec<f64>, Vec<f64>) = match plane {
        RegionPlane::Parameters => (x.values.clone(), y.values.clone()),
        RegionPlane::ShearBending => {
            let sb = |i, j| {
                cell(i, j).shear_bending.ok_or_else(|| {
                    TradeoffError::Invalid(format!(
                        "model `{}` is not a two-axle truck: no shear/bending plane",
                        setup_name(setup)
                    ))
                })
            };
            (
                (0..nx)
                    .map(|i| sb(i, 0).map(|s| s.1))
                    .collect::<Result<_, _>>()?,
                (0..ny)
                    .map(|j| sb(0, j).map(|s| s.0))
                    .collect::<Result<_, _>>()?,
            )
        }
    };
    let axis = |v: &[f64], log: bool| -> Vec<f64> {
        v.iter().map(|&c| if log { c.ln() } else { c }).collect()
    };
    let (lx, ly) = (axis(&x_coords, x.log), axis(&y_coords, y.log));
    let field = |f: &dyn Fn(&RegionCell) -> Option<f64>| -> Vec<Vec<f64>> {
        (0..nx)
            .map(|i| (0..ny).map(|j| f(cell(i, j)).unwrap_or(f64::NAN)).collect())
            .collect()
    };
    let back = |pts: Vec<(f64, f64)>| -> Vec<(f64, f64)> {
        pts.into_iter()
            .map(|(a, b)| {
                (
                    if x.log { a.exp() } else { a },
                    if y.log { b.exp() } else { b },
                )
            })
            .collect()
    };
    let stability_boundary = back(zero_contour(
        &lx,
        &ly,
        &field(&|c| c.stability.margin(target)),
    ));
    let curving_boundary = match criteria.work_limit_n {
        Some(l) => back(zero_contour(&lx, &ly, &field(&|c| c.work_n.map(|w| l - w)))),
        None => Vec::new(),
    };
    Ok(RegionMap {
        x: x.clone(),
        y: y.clone(),
        plane,
        criteria: criteria.clone(),
        cells,
        x_coords,
        y_coords,
        stability_boundary,
        curving_boundary,
    })
}

fn setup_name(s: &SetupSpec) -> String {
    match &s.model {
        crate::setup::ModelSource::Builtin(n) => n.clone(),
        crate::setup::ModelSource::File(p) => p.display().to_string(),
        crate::setup::ModelSource::Text { name, .. } => name.clone(),
    }
}

/// The zero contour of a field sampled on a rectangular grid (marching squares): `f[i][j]` is
/// the value at `(xs[i], ys[j])`. Along every cell edge whose end values have opposite signs
/// the crossing is interpolated linearly; each cell contributes one segment (two for a saddle,
/// paired by the sign of the cell-centre mean). Cells with a non-finite corner are skipped.
/// Returns the segments as a point list with a NaN pair after each segment (the form in which
/// plots draw separate lines). Exact for fields linear in `(x, y)`.
pub fn zero_contour(xs: &[f64], ys: &[f64], f: &[Vec<f64>]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let cross = |(xa, ya, fa): (f64, f64, f64), (xb, yb, fb): (f64, f64, f64)| {
        let t = fa / (fa - fb);
        (xa + t * (xb - xa), ya + t * (yb - ya))
    };
    for i in 0..xs.len().saturating_sub(1) {
        for j in 0..ys.len().saturating_sub(1) {
            // Corners counter-clockwise from (i, j).
            let c = [
                (xs[i], ys[j], f[i][j]),
                (xs[i + 1], ys[j], f[i + 1][j]),
                (xs[i + 1], ys[j + 1], f[i + 1][j + 1]),
                (xs[i], ys[j + 1], f[i][j + 1]),
            ];
            if c.iter().any(|p| !p.2.is_finite()) {
                continue;
            }
            let pos = |p: &(f64, f64, f64)| p.2 > 0.0;
            // Crossings on the edges (k, k+1), in order around the cell.
            let pts: Vec<(f64, f64)> = (0..4)
                .filter(|&k| pos(&c[k]) != pos(&c[(k + 1) % 4]))
                .map(|k| cross(c[k], c[(k + 1) % 4]))
                .collect();
            let mut push = |a: (f64, f64), b: (f64, f64)| {
                out.extend([a, b, (f64::NAN, f64::NAN)]);
            };
            match pts.len() {
                2 => push(pts[0], pts[1]),
                4 => {
                    // Saddle: edges 0-1-2-3 all crossed. If the centre has the sign of corner 0,
                    // the segments cut off corners 1 and 3, else corners 0 and 2.
                    let centre = c.iter().map(|p| p.2).sum::<f64>() / 4.0;
                    if (centre > 0.0) == pos(&c[0]) {
                        push(pts[0], pts[1]);
                        push(pts[2], pts[3]);
                    } else {
                        push(pts[3], pts[0]);
                        push(pts[1], pts[2]);
                    }
                }
                _ => {}
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(n: usize, a: f64, b: f64) -> Vec<f64> {
        (0..n)
            .map(|k| a + (b - a) * k as f64 / (n - 1) as f64)
            .collect()
    }

    /// Linear interpolation along edges is exact for a linear field: every contour point of
    /// `f = x + 2y − 1` lies on the line to 1e-12, and the segments chain across the grid.
    #[test]
    fn contour_of_a_linear_field_is_exact() {
        let (xs, ys) = (grid(9, -1.0, 1.0), grid(7, -1.0, 1.0));
        let f: Vec<Vec<f64>> = xs
            .iter()
            .map(|x| ys.iter().map(|y| x + 2.0 * y - 1.0).collect())
            .collect();
        let pts = zero_contour(&xs, &ys, &f);
        let finite: Vec<_> = pts.iter().filter(|p| p.0.is_finite()).collect();
        assert!(finite.len() >= 2 * 8, "{} points", finite.len());
        for (x, y) in finite {
            assert!((x + 2.0 * y - 1.0).abs() < 1e-12, "({x}, {y})");
        }
    }

    /// A circle of radius 0.6 sampled with spacing h = 0.1: contour points lie within h² of it
    /// (second-order error of linear interpolation); a NaN corner removes its four cells.
    #[test]
    fn contour_of_a_circle_and_missing_values() {
        let (xs, ys) = (grid(21, -1.0, 1.0), grid(21, -1.0, 1.0));
        let mut f: Vec<Vec<f64>> = xs
            .iter()
            .map(|x| ys.iter().map(|y| x * x + y * y - 0.36).collect())
            .collect();
        let pts = zero_contour(&xs, &ys, &f);
        let n_full = pts.iter().filter(|p| p.0.is_finite()).count();
        for (x, y) in pts.iter().filter(|p| p.0.is_finite()) {
            assert!(((x * x + y * y).sqrt() - 0.6).abs() < 0.01, "({x}, {y})");
        }
        f[16][10] = f64::NAN; // (0.6, 0.0): on the circle
        let n_gap = zero_contour(&xs, &ys, &f)
            .iter()
            .filter(|p| p.0.is_finite())
            .count();
        assert!(n_gap < n_full && n_gap >= n_full - 8, "{n_gap} vs {n_full}");
    }

    fn verdict(status: CriticalStatus, v: Option<f64>, up_to: Option<f64>) -> StabilityVerdict {
        StabilityVerdict {
            status,
            critical_speed_mps: v,
            stable_up_to_mps: up_to,
            range_mps: [5.0, 150.0],
        }
    }

    /// A failed analysis decides nothing (it was once taken as "stable up to 150 m/s"): below
    /// the stretch its scan found stable it still says stable, above it nothing; a range found
    /// stable throughout says stable up to its top only.
    #[test]
    fn a_failed_critical_speed_analysis_is_not_stability() {
        let failed = verdict(
            CriticalSpeedStatus::EigenFailed { speed_mps: 40.0 },
            None,
            Some(30.0),
        );
        assert_eq!(failed.stable_at(20.0), Some(true));
        assert_eq!(failed.stable_at(TARGET_CRITICAL_SPEED), None);
        assert_eq!(failed.margin(TARGET_CRITICAL_SPEED), None);
        assert_eq!(failed.effective_critical_speed(), None);
        let stable = verdict(CriticalSpeedStatus::StableThroughout, None, Some(150.0));
        assert_eq!(stable.stable_at(TARGET_CRITICAL_SPEED), Some(true));
        assert_eq!(stable.stable_at(200.0), None);
        assert!((stable.margin(TARGET_CRITICAL_SPEED).unwrap() - (150.0 - 53.6448)).abs() < 1e-9);
        let found = verdict(CriticalSpeedStatus::Found, Some(50.0), Some(50.0));
        assert_eq!(found.stable_at(TARGET_CRITICAL_SPEED), Some(false));
        assert!((found.margin(TARGET_CRITICAL_SPEED).unwrap() + 3.6448).abs() < 1e-9);
        let unstable = verdict(CriticalSpeedStatus::UnstableAtMinimum, None, None);
        assert_eq!(unstable.stable_at(10.0), Some(false));
    }
}
