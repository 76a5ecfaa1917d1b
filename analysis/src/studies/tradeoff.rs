//! The curving/stability tradeoff study (the seed's chapter 4): for each design family, the
//! linear critical speed on tangent track against the steady-state work at the flanging wheel
//! on the seed's four curves as one suspension stiffness is varied (figs 4.3–4.10); the four
//! designs tuned to a common critical speed (120 mph in the seed) compared against curvature
//! (tables 4.1–4.4, figs 4.11–4.16); the design regions in the truck shear/bending plane (figs
//! 2.18, 4.1, 4.2); and the front and rear trucks of the full vehicles (table 4.5).

use super::{balanced_case, design_setup, Finding, StudyError, Verdict, CURVES_DEG};
use crate::contracts::shear_bending;
use crate::setup::{ModelSource, SetupSpec, TableCache};
use crate::steady::{solve, SteadyResult, SteadySettings};
use crate::sweep::grid;
use crate::tradeoff::{
    curving, region_map, tradeoff, tune, DesignFamily, RegionAxis, RegionCriteria, RegionMap,
    RegionPlane, TradeoffPoint, TuneOutcome, TARGET_CRITICAL_SPEED,
};
use crate::units::{MPS_PER_MPH, N_PER_M_PER_LBF_PER_FT};
use rayon::prelude::*;
use serde::Serialize;

/// The wheel profiles of the study (on the worn rail).
pub const WHEELS: [&str; 2] = ["aar-1in20", "heumann"];

/// Values per sweep.
pub const SWEEP_POINTS: usize = 8;

/// Grid designs per axis of the design-region plane.
pub const REGION_GRID: usize = 13;

fn lbf_ft(x: f64) -> f64 {
    x * N_PER_M_PER_LBF_PER_FT
}

/// The four design families of the study, with `wheel` on the worn rail: each on its design
/// deck with a softer primary longitudinal stiffness (5e4 lbf/ft) for the radial trucks.
pub fn families(wheel: &str) -> Vec<DesignFamily> {
    let fam = |name: &str, model, deck, ov: &[(&str, &str)], key: &str, range| DesignFamily {
        name: name.into(),
        setup: design_setup(model, deck, ov, wheel, "worn-aar"),
        key: key.into(),
        range,
    };
    let soft = [("k_px", "5e4 lbf/ft")];
    vec![
        fam(
            "conventional",
            "conventional",
            "transit-baseline",
            &[],
            "k_px",
            (lbf_ft(1e4), lbf_ft(2e6)),
        ),
        fam(
            "self-steered",
            "self-steered",
            "transit-self-steered",
            &soft,
            "k_s2",
            (lbf_ft(1e4), lbf_ft(5e6)),
        ),
        fam(
            "FSR I",
            "forced-steered-i",
            "transit-forced-steered-i",
            &soft,
            "k_fs",
            (1e5, 1e8),
        ),
        fam(
            "FSR II",
            "forced-steered-ii",
            "transit-forced-steered-ii",
            &soft,
            "k_b2",
            (1e5, 1e8),
        ),
    ]
}

/// One family's sweep with one wheel.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepSeries {
    /// Family name.
    pub family: String,
    /// Varied parameter.
    pub key: String,
    /// Wheel.
    pub wheel: &'static str,
    /// The points (work on the four curves of [`CURVES_DEG`]).
    pub points: Vec<TradeoffPoint>,
}

/// A design tuned to the common critical speed, with its curving results.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TunedDesign {
    /// Family name.
    pub family: String,
    /// Wheel.
    pub wheel: &'static str,
    /// Tuned parameter.
    pub key: String,
    /// `true` when the family's own element could not reach the target and the primary
    /// longitudinal stiffness was tuned instead (the own element at the middle of its range).
    pub fallback: bool,
    /// Tuned value, SI.
    pub value: f64,
    /// Its critical speed, m/s.
    pub critical_speed_mps: f64,
    /// Steady curving on the four curves of [`CURVES_DEG`].
    pub curving: Vec<SteadyResult>,
    /// The design's set-up (the tuned value included).
    pub setup: SetupSpec,
    /// Truck shear and bending stiffness, N/m and N·m/rad.
    pub shear_bending: Option<(f64, f64)>,
}

impl TunedDesign {
    /// Flanging-wheel work on the 10° curve, N.
    pub fn work_10deg(&self) -> Option<f64> {
        self.curving.get(2).and_then(|r| r.flanging_wheel_work_n)
    }
}

/// A family that could not be tuned, and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Untuned {
    /// Family name.
    pub family: String,
    /// Wheel.
    pub wheel: &'static str,
    /// How the last tuning attempt ended.
    pub outcome: TuneOutcome,
}

/// The front and rear trucks of a full vehicle with a tuned design's trucks, 20° curve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrontRear {
    /// Family name.
    pub family: String,
    /// Wheel.
    pub wheel: &'static str,
    /// The vehicle model.
    pub vehicle: String,
    /// The steady solution.
    pub result: SteadyResult,
}

impl FrontRear {
    /// `(flanging work, total work)` of the front (`true`) or rear truck, N.
    pub fn truck(&self, front: bool) -> Option<(f64, f64)> {
        if !self.result.converged {
            return None;
        }
        let ws: Vec<_> = self
            .result
            .wheelsets
            .iter()
            .filter(|w| (w.x_m > 0.0) == front)
            .collect();
        let flanging = ws.first()?.outer_wheel_work_n;
        Some((flanging, ws.iter().map(|w| w.total_work_n()).sum()))
    }
}

/// The change of critical speed and 10° work along one sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepTrend {
    /// Family name.
    pub family: String,
    /// Wheel.
    pub wheel: &'static str,
    /// Varied parameter.
    pub key: String,
    /// `(critical speed m/s, 10° work N)` at the first and last points with both.
    pub first: (f64, f64),
    /// The same at the last.
    pub last: (f64, f64),
    /// Both rise (or fall) together: a tradeoff.
    pub tradeoff: bool,
}

/// The report of the tradeoff study.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TradeoffReport {
    /// The sweeps (family × wheel).
    pub sweeps: Vec<SweepSeries>,
    /// The designs tuned to [`TARGET_CRITICAL_SPEED`].
    pub tuned: Vec<TunedDesign>,
    /// The families that could not be tuned.
    pub untuned: Vec<Untuned>,
    /// The design regions in the shear/bending plane (generic truck, AAR 1:20).
    pub regions: RegionMap,
    /// The reference of the curving criterion: the tuned conventional truck's 10° work, N.
    pub region_reference_work_n: Option<f64>,
    /// The full vehicles with the tuned trucks, 20° curve.
    pub front_rear: Vec<FrontRear>,
    /// The trends along the sweeps.
    pub trends: Vec<SweepTrend>,
    /// The seed's conclusions, checked.
    pub findings: Vec<Finding>,
}

impl TradeoffReport {
    /// The finding `id`.
    pub fn finding(&self, id: &str) -> Option<&Finding> {
        self.findings.iter().find(|f| f.id == id)
    }

    /// Analyses without a result: sweep points whose critical speed is undetermined or with a
    /// curve without equilibrium, families that could not be tuned (other than by the target
    /// lying outside their range), tuned designs or full vehicles without equilibrium, and
    /// undetermined region-map designs.
    pub fn failures(&self) -> usize {
        let sweeps = self
            .sweeps
            .iter()
            .flat_map(|s| &s.points)
            .filter(|p| {
                p.stability.effective_critical_speed().is_none()
                    || p.work.iter().any(Option::is_none)
            })
            .count();
        let untuned = self
            .untuned
            .iter()
            .filter(|u| matches!(u.outcome, TuneOutcome::AnalysisFailed { .. }))
            .count();
        let tuned = self
            .tuned
            .iter()
            .flat_map(|t| &t.curving)
            .filter(|r| !r.converged)
            .count();
        let vehicles = self
            .front_rear
            .iter()
            .filter(|f| !f.result.converged)
            .count();
        sweeps
            + untuned
            + tuned
            + vehicles
            + self
                .regions
                .count(crate::tradeoff::RegionClass::Undetermined)
    }

    /// The tuned design of a family and wheel.
    pub fn tuned_design(&self, family: &str, wheel: &str) -> Option<&TunedDesign> {
        self.tuned
            .iter()
            .find(|t| t.family == family && t.wheel == wheel)
    }
}

/// Tune a family to the target; if its own element does not bracket the target, tune the
/// primary longitudinal stiffness instead with the element at the middle of its range.
fn tune_design(
    family: &DesignFamily,
    wheel: &'static str,
    cache: &TableCache,
) -> Result<Result<TunedDesign, Untuned>, StudyError> {
    let fallback = {
        let mut f = family.clone();
        f.setup.set.retain(|(k, _)| k != "k_px");
        f.setup.set.push((
            family.key.clone(),
            format!("{}", (family.range.0 * family.range.1).sqrt()),
        ));
        f.key = "k_px".into();
        f.range = (lbf_ft(1e3), lbf_ft(2e6));
        f
    };
    let mut outcome = tune(family, cache, TARGET_CRITICAL_SPEED)?;
    let mut used = family;
    if matches!(outcome, TuneOutcome::NotBracketed { .. }) {
        outcome = tune(&fallback, cache, TARGET_CRITICAL_SPEED)?;
        used = &fallback;
    }
    let TuneOutcome::Tuned {
        value,
        critical_speed_mps,
    } = outcome
    else {
        return Ok(Err(Untuned {
            family: family.name.clone(),
            wheel,
            outcome,
        }));
    };
    let setup = used.setup.clone().set(&used.key, &format!("{value}"));
    let a = setup.build(cache)?;
    let cases = CURVES_DEG
        .iter()
        .map(|&d| balanced_case(d))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Ok(TunedDesign {
        family: family.name.clone(),
        wheel,
        key: used.key.clone(),
        fallback: !std::ptr::eq(used, family),
        value,
        critical_speed_mps,
        curving: curving(&a, &cases)?,
        shear_bending: shear_bending(a.model.as_ref()),
        setup,
    }))
}

/// The full vehicle of a truck model, if there is one.
fn vehicle_of(model: &str) -> Option<&'static str> {
    match model {
        "conventional" => Some("vehicle-conventional"),
        "self-steered" => Some("vehicle-self-steered"),
        "forced-steered-i" => Some("vehicle-forced-steered"),
        _ => None,
    }
}

/// Run the tradeoff study (sweeps, tunings and region-map designs in parallel).
pub fn tradeoff_study(cache: &TableCache) -> Result<TradeoffReport, StudyError> {
    let cases = CURVES_DEG
        .iter()
        .map(|&d| balanced_case(d))
        .collect::<Result<Vec<_>, _>>()?;
    // Family-major order (each family with both wheels), as in the report's tables.
    let n = families(WHEELS[0]).len();
    let jobs: Vec<(DesignFamily, &'static str)> = (0..n)
        .flat_map(|i| WHEELS.iter().map(move |w| (families(w).swap_remove(i), *w)))
        .collect();
    let mut sweeps = Vec::new();
    for r in jobs
        .par_iter()
        .map(|(f, w)| {
            let values = grid(f.range.0, f.range.1, SWEEP_POINTS, true);
            tradeoff(f, cache, &values, &cases).map(|points| SweepSeries {
                family: f.name.clone(),
                key: f.key.clone(),
                wheel: w,
                points,
            })
        })
        .collect::<Vec<_>>()
    {
        sweeps.push(r?);
    }
    let mut tuned = Vec::new();
    let mut untuned = Vec::new();
    for r in jobs
        .par_iter()
        .map(|(f, w)| tune_design(f, w, cache))
        .collect::<Vec<_>>()
    {
        match r? {
            Ok(t) => tuned.push(t),
            Err(u) => untuned.push(u),
        }
    }
    let reference = tuned
        .iter()
        .find(|t| t.family == "conventional" && t.wheel == "aar-1in20")
        .and_then(TunedDesign::work_10deg);
    let axis = |key: &str, a: f64, b: f64| RegionAxis {
        key: key.into(),
        values: grid(a, b, REGION_GRID, true),
        log: true,
    };
    let regions = region_map(
        &design_setup(
            "generic",
            "transit-baseline",
            &[("k_px", "1e4 lbf/ft"), ("k_py", "1e4 lbf/ft")],
            "aar-1in20",
            "worn-aar",
        ),
        cache,
        &axis("k_b2", 1e4, 1e7),
        &axis("k_s2", 1e5, 1e8),
        RegionPlane::ShearBending,
        &RegionCriteria {
            target_critical_speed_mps: TARGET_CRITICAL_SPEED,
            curve: balanced_case(10.0)?,
            work_limit_n: reference.map(|w| 0.5 * w),
        },
    )?;
    let front_rear = front_rear(&tuned, cache)?;
    let trends = trends(&sweeps);
    let findings = findings(&sweeps, &tuned, &trends);
    Ok(TradeoffReport {
        sweeps,
        tuned,
        untuned,
        regions,
        region_reference_work_n: reference,
        front_rear,
        trends,
        findings,
    })
}

fn front_rear(tuned: &[TunedDesign], cache: &TableCache) -> Result<Vec<FrontRear>, StudyError> {
    let case = balanced_case(20.0)?;
    let mut out = Vec::new();
    for t in tuned {
        let ModelSource::Builtin(model) = &t.setup.model else {
            continue;
        };
        let Some(vehicle) = vehicle_of(model) else {
            continue;
        };
        let mut spec = t.setup.clone();
        spec.model = ModelSource::Builtin(vehicle.into());
        let a = spec.build(cache)?;
        let result = solve(
            a.model.as_ref(),
            &a.contact,
            &case,
            None,
            &SteadySettings::default(),
        )?;
        out.push(FrontRear {
            family: t.family.clone(),
            wheel: t.wheel,
            vehicle: vehicle.into(),
            result,
        });
    }
    Ok(out)
}

fn trends(sweeps: &[SweepSeries]) -> Vec<SweepTrend> {
    sweeps
        .iter()
        .filter_map(|s| {
            let v: Vec<(f64, f64)> = s
                .points
                .iter()
                .filter_map(|p| Some((p.stability.critical_speed_mps?, p.work.get(2).copied()??)))
                .collect();
            if v.len() < 3 {
                return None;
            }
            let (first, last) = (v[0], v[v.len() - 1]);
            Some(SweepTrend {
                family: s.family.clone(),
                wheel: s.wheel,
                key: s.key.clone(),
                first,
                last,
                tradeoff: (last.0 - first.0) * (last.1 - first.1) > 0.0,
            })
        })
        .collect()
}

fn mph(v: f64) -> f64 {
    v / MPS_PER_MPH
}

fn findings(sweeps: &[SweepSeries], tuned: &[TunedDesign], trends: &[SweepTrend]) -> Vec<Finding> {
    let mut out = Vec::new();
    // 1. Stiffer → higher critical speed, more work (the tradeoff exists).
    let conv: Vec<&SweepTrend> = trends
        .iter()
        .filter(|t| t.family == "conventional")
        .collect();
    let ok = conv.iter().filter(|t| t.tradeoff).count();
    out.push(Finding {
        id: "conventional_tradeoff",
        claim: "For the conventional truck, better curving costs stability: a stiffer primary suspension raises the critical speed and the work at the flanging wheel together".into(),
        seed: "seed §4.2, figs 4.3–4.4".into(),
        verdict: Verdict::count(ok, conv.len(), Verdict::DoesNotAgree),
        agree: ok,
        of: conv.len(),
        detail: format!("{ok} of {} profile sweeps on the 10° curve", conv.len()),
    });
    // 2. At equal critical speed, forced-steered needs least work.
    for w in WHEELS {
        let at10: Vec<(&str, f64)> = tuned
            .iter()
            .filter(|t| t.wheel == w)
            .filter_map(|t| Some((t.family.as_str(), t.work_10deg()?)))
            .collect();
        if at10.len() < 2 {
            continue;
        }
        let best = at10
            .iter()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|x| x.0)
            .unwrap_or("");
        let list: Vec<String> = at10.iter().map(|(f, x)| format!("{f} {x:.0} N")).collect();
        let has_fsr = at10.iter().any(|(f, _)| f.starts_with("FSR"));
        let (verdict, detail) = if !has_fsr {
            // No forced-steered design hits 120 mph exactly. Compare instead the least-work
            // forced-steered design of the sweeps with at least 120 mph (stable throughout the
            // range counts): equal or better stability.
            let feasible = sweeps
                .iter()
                .filter(|s| s.wheel == w && s.family.starts_with("FSR"))
                .flat_map(|s| s.points.iter().map(move |p| (s, p)))
                .filter(|(_, p)| p.stability.stable_at(TARGET_CRITICAL_SPEED) == Some(true))
                .filter_map(|(s, p)| Some((s, p, p.work.get(2).copied()??)))
                .min_by(|a, b| a.2.total_cmp(&b.2));
            let others = at10.iter().map(|x| x.1).fold(f64::INFINITY, f64::min);
            match feasible {
                None => (
                    Verdict::NotEstablished,
                    "no forced-steered design of the sweeps reaches 120 mph".to_string(),
                ),
                Some((s, p, work)) => (
                    if work < others {
                        Verdict::Agrees
                    } else {
                        Verdict::DoesNotAgree
                    },
                    format!(
                        "at equal or higher stability: no forced-steered design could be tuned to exactly 120 mph (their critical speeds stay above it over part of the sweep), and the least-work one with at least 120 mph, {} with {} = {:.3e} (V_cr {}), needs {work:.0} N",
                        s.family,
                        s.key,
                        p.value,
                        p.stability.critical_speed_mps.map_or_else(
                            || format!("above {:.0} mph", mph(p.stability.range_mps[1])),
                            |v| format!("{:.1} mph", mph(v))
                        ),
                    ),
                ),
            }
        } else if best.starts_with("FSR") {
            (Verdict::Agrees, String::new())
        } else {
            (Verdict::DoesNotAgree, String::new())
        };
        out.push(Finding {
            id: if w == "heumann" {
                "forced_steered_least_work_heumann"
            } else {
                "forced_steered_least_work_aar"
            },
            claim: "At the same critical speed the forced-steered trucks need the least work"
                .into(),
            seed: "seed §4.5, figs 4.11–4.14".into(),
            agree: usize::from(verdict == Verdict::Agrees),
            of: 1,
            verdict,
            detail: if detail.is_empty() {
                format!("{w}, 10° curve: {}", list.join(", "))
            } else {
                format!("{w}, 10° curve: {}; {detail}", list.join(", "))
            },
        });
    }
    // 3. Single-point profile needs less work at equal critical speed.
    let (mut sp_ok, mut sp_n) = (0, 0);
    for family in families(WHEELS[0]) {
        let f = family.name.as_str();
        let w = |wheel: &str| {
            tuned
                .iter()
                .find(|t| t.family == f && t.wheel == wheel)
                .and_then(TunedDesign::work_10deg)
        };
        if let (Some(a), Some(h)) = (w("aar-1in20"), w("heumann")) {
            sp_n += 1;
            if h < a {
                sp_ok += 1;
            }
        }
    }
    out.push(Finding {
        id: "single_point_equal_stability",
        claim:
            "Single-point contact profiles need less work than two-point ones at equal stability"
                .into(),
        seed: "seed abstract, §4.5".into(),
        verdict: Verdict::count(sp_ok, sp_n, Verdict::PartlyAgrees),
        agree: sp_ok,
        of: sp_n,
        detail: format!("{sp_ok} of {sp_n} tuned designs, 10° curve"),
    });
    out
}
