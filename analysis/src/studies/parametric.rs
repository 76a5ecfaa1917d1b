//! The steady-curving parameter studies (the seed's chapter 3: its list of figures 3.3–3.31 and
//! tables 3.1–3.8) on the transit vehicle with both profile families: one parameter (or
//! setting, or the curvature, or the cant deficiency) varied per *family*, on one or more
//! curves; single-wheelset force and moment maps; and wheelset misalignments. Each family names
//! the seed figure it corresponds to; the [`Finding`]s state, trend by trend, whether railcurve
//! agrees with the seed's conclusions.

use super::{balanced_case, design_setup, Finding, StudyError, Verdict, CURVES_DEG};
use crate::contracts::{DRIVE_TORQUE_PARAMS, MISALIGNMENT_PARAMS};
use crate::setup::{SetupSpec, TableCache};
use crate::steady::{solve, solve_warm, CurveCase, SteadyResult, SteadySettings};
use crate::units::{NM_PER_LBF_FT, N_PER_LBF, N_PER_M_PER_LBF_PER_FT};
use railcurve_runtime::contact::block::input;
use railcurve_runtime::track::geometry as tg;
use rayon::prelude::*;
use serde::Serialize;

/// What a family varies.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Knob {
    /// Model parameters (all set to the value), SI.
    Params {
        /// Parameter names.
        keys: Vec<&'static str>,
    },
    /// A `[contact]` setting (the value as its number).
    Contact {
        /// The contact key.
        key: &'static str,
    },
    /// Cant deficiency, in (the speed follows).
    CantDeficiencyIn,
    /// Curvature, degrees, at balance speed.
    CurveDeg,
}

/// A family of steady solves: one knob over a grid.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Family {
    /// Identifier (file names).
    pub id: &'static str,
    /// The seed figures it corresponds to.
    pub seed: &'static str,
    /// Title.
    pub title: &'static str,
    /// Built-in model.
    pub model: &'static str,
    /// Its deck.
    pub deck: &'static str,
    /// What is varied.
    pub knob: Knob,
    /// Axis label (with the display unit).
    pub x_label: &'static str,
    /// Values in the knob's units (SI for parameters).
    pub values: Vec<f64>,
    /// Display factor for the x axis (value × factor).
    pub x_factor: f64,
    /// Logarithmic grid and axis.
    pub log: bool,
    /// Curves (deg); ignored for [`Knob::CurveDeg`].
    pub curves: Vec<f64>,
    /// Wheel profiles (on the worn rail).
    pub wheels: Vec<&'static str>,
}

fn logspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    crate::sweep::grid(a, b, n, true)
}

fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    crate::sweep::grid(a, b, n, false)
}

const BOTH: [&str; 2] = ["aar-1in20", "heumann"];

/// The families of the study.
pub fn families() -> Vec<Family> {
    let lbf_ft = N_PER_M_PER_LBF_PER_FT;
    let kpx = logspace(1e4 * lbf_ft, 1e7 * lbf_ft, 16);
    let f = |id, seed, title, model, deck, knob, x_label, values, x_factor, log, curves, wheels| {
        Family {
            id,
            seed,
            title,
            model,
            deck,
            knob,
            x_label,
            values,
            x_factor,
            log,
            curves,
            wheels,
        }
    };
    let params = |keys: &[&'static str]| Knob::Params {
        keys: keys.to_vec(),
    };
    vec![
        f("fig3_09_conventional_kpx", "figs 3.9, 3.11, 3.13 (new wheels), 3.22 (Heumann)", "Conventional truck: primary longitudinal stiffness", "conventional", "transit-baseline", params(&["k_px"]), "kpx per axlebox (lbf/ft)", kpx.clone(), 1.0 / lbf_ft, true, CURVES_DEG.to_vec(), BOTH.to_vec()),
        f("fig3_15_conventional_kpy", "fig 3.15", "Conventional truck: primary lateral stiffness, 10° curve", "conventional", "transit-baseline", params(&["k_py"]), "kpy per axlebox (lbf/ft)", logspace(1e4 * lbf_ft, 1e7 * lbf_ft, 12), 1.0 / lbf_ft, true, vec![10.0], vec!["aar-1in20"]),
        f("fig3_16_breakaway", "fig 3.16", "Conventional truck: secondary yaw breakaway torque, 10° curve", "conventional", "transit-baseline", params(&["t0"]), "breakaway torque T0 (lbf·ft)", linspace(500.0 * NM_PER_LBF_FT, 20000.0 * NM_PER_LBF_FT, 12), 1.0 / NM_PER_LBF_FT, false, vec![10.0], vec!["aar-1in20"]),
        f("fig3_17_curvature", "fig 3.17", "Conventional truck: curvature at balanced running", "conventional", "transit-baseline", Knob::CurveDeg, "curvature (deg)", linspace(1.0, 20.0, 12), 1.0, false, vec![], BOTH.to_vec()),
        f("fig3_18_cant_deficiency", "fig 3.18", "Conventional truck: cant deficiency, 10° curve", "conventional", "transit-baseline", Knob::CantDeficiencyIn, "cant deficiency (in)", linspace(-3.0, 6.0, 10), 1.0, false, vec![10.0], vec!["aar-1in20"]),
        f("fig3_19_kalker_fraction", "fig 3.19", "Conventional truck: fraction of Kalker's creep coefficients, 10° curve", "conventional", "transit-baseline", Knob::Contact { key: "kalker_factor" }, "fraction of Kalker coefficients (-)", linspace(0.2, 1.0, 9), 1.0, false, vec![10.0], vec!["aar-1in20"]),
        f("fig3_20_friction", "fig 3.20", "Conventional truck: coefficient of friction, 10° curve", "conventional", "transit-baseline", Knob::Contact { key: "mu" }, "coefficient of friction (-)", linspace(0.1, 0.6, 11), 1.0, false, vec![10.0], vec!["aar-1in20"]),
        f("fig3_21_drive_torque", "fig 3.21", "Conventional truck: axle drive torque (both axles), 10° curve", "conventional", "transit-baseline", params(&DRIVE_TORQUE_PARAMS), "drive torque per axle (kN·m)", linspace(-10e3, 10e3, 11), 1e-3, false, vec![10.0], vec!["aar-1in20"]),
        f("table3_1_rail_flexibility", "table 3.1", "Conventional truck: lateral rail (contact) stiffness in series with the flange contact, 10° curve", "conventional", "transit-baseline", Knob::Contact { key: "rail_stiffness_n_per_m" }, "rail lateral stiffness (N/m)", logspace(5e6, 5e9, 10), 1.0, true, vec![10.0], vec!["aar-1in20"]),
        f("fig3_23_self_steered_kpx", "figs 3.23, 3.24, table 3.3", "Self-steered truck (ks2 = 5e5 lbf/ft): primary longitudinal stiffness", "self-steered", "transit-self-steered", params(&["k_px"]), "kpx per axlebox (lbf/ft)", kpx, 1.0 / lbf_ft, true, CURVES_DEG.to_vec(), BOTH.to_vec()),
        f("fig3_25_fsr1_bending", "figs 3.25, 3.27, 3.28, tables 3.4-3.5", "FSR I (G = a/l_s, kpx = 1e5 lbf/ft): steering linkage (effective interaxle bending) stiffness", "forced-steered-i", "transit-forced-steered-i", params(&["k_fs"]), "linkage stiffness (N·m/rad)", logspace(1e5, 1e8, 12), 1.0, true, CURVES_DEG.to_vec(), BOTH.to_vec()),
        f("fig3_26_fsr2_bending", "figs 3.26, 3.27, 3.29, table 3.6", "FSR II (G_b = a/l_s, kpx = 1e5 lbf/ft): effective interaxle bending stiffness", "forced-steered-ii", "transit-forced-steered-ii", params(&["k_b2"]), "interaxle bending stiffness kb2 (N·m/rad)", logspace(1e5, 1e8, 12), 1.0, true, CURVES_DEG.to_vec(), BOTH.to_vec()),
        f("fig3_30_fsr1_gain", "figs 3.30, 3.31", "FSR I: curvature steering gain G (radial gain a/l_s = 0.14)", "forced-steered-i", "transit-forced-steered-i", params(&["g_fs"]), "curvature steering gain G (-)", linspace(0.0, 0.3, 13), 1.0, false, vec![10.0, 20.0], BOTH.to_vec()),
    ]
}

/// One point of a family.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FamilyPoint {
    /// The knob's value in display units (value × `x_factor`).
    pub x: f64,
    /// The steady solution.
    pub result: SteadyResult,
}

/// One series: a family on one curve with one wheel.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FamilySeries {
    /// Index into [`ParametricReport::families`].
    pub family: usize,
    /// Curve, deg (`None` when the curvature is the knob).
    pub curve_deg: Option<f64>,
    /// Wheel profile.
    pub wheel: &'static str,
    /// The points, in grid order.
    pub points: Vec<FamilyPoint>,
}

impl FamilySeries {
    /// `(x, flanging-wheel work)` of the converged points.
    pub fn work(&self) -> Vec<(f64, f64)> {
        self.points
            .iter()
            .filter_map(|p| Some((p.x, p.result.flanging_wheel_work_n?)))
            .collect()
    }
}

fn case_for(f: &Family, curve: f64, v: f64) -> Result<CurveCase, StudyError> {
    match f.knob {
        Knob::CurveDeg => balanced_case(v),
        Knob::CantDeficiencyIn => {
            let mut c = balanced_case(curve)?;
            let phi_d = tg::superelevation_from_inches(v, tg::STANDARD_RAIL_SPACING)?;
            c.speed = tg::speed_from_cant_deficiency(c.curvature, c.cant, phi_d)?;
            Ok(c)
        }
        _ => balanced_case(curve),
    }
}

fn family_setup(f: &Family, wheel: &str) -> SetupSpec {
    design_setup(f.model, f.deck, &[], wheel, "worn-aar")
}

/// One series, values in order with warm starts.
fn series(
    f: &Family,
    curve: f64,
    wheel: &str,
    cache: &TableCache,
) -> Result<Vec<FamilyPoint>, StudyError> {
    let spec = family_setup(f, wheel);
    let mut a = spec.build(cache)?;
    let mut warm: Option<Vec<f64>> = None;
    let mut out = Vec::new();
    for &v in &f.values {
        match &f.knob {
            Knob::Params { keys } => {
                for k in keys {
                    a.set_param(k, v)?;
                }
            }
            Knob::Contact { key } => {
                a = spec.clone().contact(key, &format!("{v}")).build(cache)?;
            }
            Knob::CantDeficiencyIn | Knob::CurveDeg => {}
        }
        let case = case_for(f, curve, v)?;
        let r = solve_warm(
            a.model.as_ref(),
            &a.contact,
            &case,
            warm.as_deref(),
            &SteadySettings::default(),
        )?;
        if r.converged {
            warm = Some(r.z());
        }
        out.push(FamilyPoint {
            x: v * f.x_factor,
            result: r,
        });
    }
    Ok(out)
}

/// One single-wheelset map: the lateral force and yaw moment from the rails against lateral
/// excursion for five angles of attack (seed figs 3.3–3.5), from the contact block alone.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WheelsetMap {
    /// Wheel profile (on the worn rail).
    pub wheel: &'static str,
    /// `curve` (10°, balance speed) or `tangent`.
    pub track: &'static str,
    /// The seed figures.
    pub seed: &'static str,
    /// Angles of attack, mrad.
    pub yaw_mrad: Vec<f64>,
    /// Lateral excursions, m.
    pub y_m: Vec<f64>,
    /// Lateral force from the rails, N, `[yaw][y]` (`None` where the contact cannot be
    /// evaluated).
    pub force_n: Vec<Vec<Option<f64>>>,
    /// Yaw moment from the rails, N·m, `[yaw][y]`.
    pub moment_nm: Vec<Vec<Option<f64>>>,
}

/// The maximum L/V of the flanging wheel over the excursion range against angle of attack
/// (seed fig 3.6), 10° curve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LvCurve {
    /// Wheel profile.
    pub wheel: &'static str,
    /// `(angle of attack mrad, max L/V)`.
    pub points: Vec<(f64, Option<f64>)>,
}

/// The axle load of the single-wheelset maps: 25,000 lbf (the seed's), N.
pub const MAP_AXLE_LOAD_N: f64 = 25_000.0 * N_PER_LBF;

fn wheelset_maps(cache: &TableCache) -> Result<(Vec<WheelsetMap>, Vec<LvCurve>), StudyError> {
    let q = 0.5 * MAP_AXLE_LOAD_N;
    let case = balanced_case(10.0)?;
    let mut maps = Vec::new();
    let mut lv = Vec::new();
    for wheel in BOTH {
        let a =
            design_setup("wheelset", "transit-baseline", &[], wheel, "worn-aar").build(cache)?;
        let slot = a.model.info().externals.first().cloned().ok_or_else(|| {
            StudyError::Tradeoff(crate::tradeoff::TradeoffError::Invalid(
                "the wheelset model has no contact".into(),
            ))
        })?;
        let block = a
            .contact
            .block_for(&slot)
            .map_err(|e| StudyError::Setup(e.into()))?;
        let (y0, y1) = a
            .contact
            .table()
            .map_err(|e| StudyError::Setup(e.into()))?
            .y_range();
        let eval = |y: f64, psi: f64, kappa: f64| {
            let mut x = [0.0; 13];
            x[input::Y] = y;
            x[input::YAW] = psi;
            x[input::SPEED] = case.speed;
            x[input::CURVATURE] = kappa;
            x[input::LOAD_LEFT] = q;
            x[input::LOAD_RIGHT] = q;
            block.evaluate_patches(&x).ok()
        };
        let yaws = vec![-10.0, -5.0, 0.0, 5.0, 10.0];
        let ys = linspace(y0 * 0.9, y1 * 0.9, 61);
        for (track, kappa, seed) in [
            ("curve", case.curvature, "figs 3.3-3.4 (10° curve)"),
            ("tangent", 0.0, "fig 3.5 (tangent track)"),
        ] {
            let rep: Vec<Vec<Option<[f64; 7]>>> = yaws
                .iter()
                .map(|psi| {
                    ys.iter()
                        .map(|&y| eval(y, psi * 1e-3, kappa).map(|r| r.outputs))
                        .collect()
                })
                .collect();
            maps.push(WheelsetMap {
                wheel,
                track,
                seed,
                yaw_mrad: yaws.clone(),
                y_m: ys.clone(),
                force_n: rep
                    .iter()
                    .map(|row| row.iter().map(|o| o.map(|o| o[0])).collect())
                    .collect(),
                moment_nm: rep
                    .iter()
                    .map(|row| row.iter().map(|o| o.map(|o| o[1])).collect())
                    .collect(),
            });
        }
        let points = linspace(0.0, 15.0, 16)
            .into_iter()
            .map(|psi_mrad| {
                let m = linspace(0.0, y1 * 0.95, 80)
                    .into_iter()
                    .filter_map(|y| eval(y, psi_mrad * 1e-3, case.curvature))
                    .map(|r| r.wheels[0].l_over_v)
                    .reduce(f64::max);
                (psi_mrad, m)
            })
            .collect();
        lv.push(LvCurve { wheel, points });
    }
    Ok((maps, lv))
}

/// One wheelset-misalignment case of one design on one track (seed tables 3.7, 3.8).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MisalignmentRow {
    /// Design.
    pub design: &'static str,
    /// The misalignment.
    pub case: &'static str,
    /// `5deg` (balance speed) or `tangent` (same speed).
    pub track: &'static str,
    /// The steady solution.
    pub result: SteadyResult,
}

/// The misalignment cases: yaw of the leading and trailing axle (rad), lateral offset of each
/// (m), in the order of [`MISALIGNMENT_PARAMS`].
pub const MISALIGNMENTS: [(&str, [f64; 4]); 5] = [
    ("aligned", [0.0, 0.0, 0.0, 0.0]),
    ("leading axle yawed 5 mrad", [5e-3, 0.0, 0.0, 0.0]),
    ("both axles yawed 5 mrad (parallel)", [5e-3, 5e-3, 0.0, 0.0]),
    ("axles yawed ±5 mrad (splayed)", [5e-3, -5e-3, 0.0, 0.0]),
    ("leading axle offset 2 mm", [0.0, 0.0, 2e-3, 0.0]),
];

/// The designs of the misalignment tables: `(name, model, deck)`.
pub const MISALIGNMENT_DESIGNS: [(&str, &str, &str); 3] = [
    ("conventional", "conventional", "transit-baseline"),
    ("self-steered", "self-steered", "transit-self-steered"),
    (
        "forced-steered (FSR I)",
        "forced-steered-i",
        "transit-forced-steered-i",
    ),
];

fn misalignments(cache: &TableCache) -> Result<Vec<MisalignmentRow>, StudyError> {
    let mut rows = Vec::new();
    for (name, model, deck) in MISALIGNMENT_DESIGNS {
        let mut a = design_setup(model, deck, &[], "aar-1in20", "worn-aar").build(cache)?;
        for (label, mis) in MISALIGNMENTS {
            for (key, x) in MISALIGNMENT_PARAMS.iter().zip(mis) {
                a.set_param(key, x)?;
            }
            let curve = balanced_case(5.0)?;
            let tangent = CurveCase {
                curvature: 0.0,
                cant: 0.0,
                speed: curve.speed,
            };
            for (track, case) in [("5deg", curve), ("tangent", tangent)] {
                let result = solve(
                    a.model.as_ref(),
                    &a.contact,
                    &case,
                    None,
                    &SteadySettings::default(),
                )?;
                rows.push(MisalignmentRow {
                    design: name,
                    case: label,
                    track,
                    result,
                });
            }
        }
    }
    Ok(rows)
}

/// How the flanging-wheel work of a series changes over its grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// By more than 2 %.
    Rises,
    /// By more than 2 %.
    Falls,
    /// Within 2 %.
    NearlyFlat,
}

/// The trend of one series whose seed text is not public: first and last converged points.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Trend {
    /// Index into [`ParametricReport::series`].
    pub series: usize,
    /// `(x, work N)` at the first converged point.
    pub first: (f64, f64),
    /// `(x, work N)` at the last converged point.
    pub last: (f64, f64),
    /// The direction.
    pub direction: Direction,
}

/// The report of the parametric study.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParametricReport {
    /// The families.
    pub families: Vec<Family>,
    /// Every series (family × curve × wheel).
    pub series: Vec<FamilySeries>,
    /// The single-wheelset maps.
    pub maps: Vec<WheelsetMap>,
    /// The maximum-L/V curves.
    pub lv: Vec<LvCurve>,
    /// The misalignment tables.
    pub misalignments: Vec<MisalignmentRow>,
    /// The seed's conclusions, checked.
    pub findings: Vec<Finding>,
    /// Trends of the families whose seed text is not public.
    pub trends: Vec<Trend>,
    /// Families' series with fewer than two converged points (no trend).
    pub too_few: Vec<usize>,
    /// Seed figures not covered.
    pub not_covered: Vec<&'static str>,
}

impl ParametricReport {
    /// Steady solves of the families.
    pub fn solves(&self) -> usize {
        self.series.iter().map(|s| s.points.len()).sum()
    }

    /// Family solves without equilibrium.
    pub fn not_converged(&self) -> usize {
        self.series
            .iter()
            .flat_map(|s| &s.points)
            .filter(|p| !p.result.converged)
            .count()
    }

    /// The series of family `id` on `curve` (deg) with `wheel`.
    pub fn series_of(&self, id: &str, curve: f64, wheel: &str) -> Option<&FamilySeries> {
        let i = self.families.iter().position(|f| f.id == id)?;
        self.series
            .iter()
            .find(|s| s.family == i && s.curve_deg == Some(curve) && s.wheel == wheel)
    }

    /// The finding `id`.
    pub fn finding(&self, id: &str) -> Option<&Finding> {
        self.findings.iter().find(|f| f.id == id)
    }
}

/// Run the parametric study (the series in parallel).
pub fn parametric_study(cache: &TableCache) -> Result<ParametricReport, StudyError> {
    let families = families();
    let mut jobs: Vec<(usize, Option<f64>, &'static str)> = Vec::new();
    for (i, f) in families.iter().enumerate() {
        let curves: Vec<Option<f64>> = if matches!(f.knob, Knob::CurveDeg) {
            vec![None]
        } else {
            f.curves.iter().copied().map(Some).collect()
        };
        for c in curves {
            for w in &f.wheels {
                jobs.push((i, c, w));
            }
        }
    }
    let mut series_out = Vec::with_capacity(jobs.len());
    for r in jobs
        .par_iter()
        .map(|&(i, c, w)| {
            series(&families[i], c.unwrap_or(f64::NAN), w, cache).map(|points| FamilySeries {
                family: i,
                curve_deg: c,
                wheel: w,
                points,
            })
        })
        .collect::<Vec<_>>()
    {
        series_out.push(r?);
    }
    let (maps, lv) = wheelset_maps(cache)?;
    let misalignments = misalignments(cache)?;
    let findings = findings(&families, &series_out);
    let (trends, too_few) = trends(&families, &series_out);
    Ok(ParametricReport {
        families,
        series: series_out,
        maps,
        lv,
        misalignments,
        findings,
        trends,
        too_few,
        not_covered: vec!["figs 3.7–3.8 (yaw moment vs lateral force; work vs L/V)"],
    })
}

/// `Some(true)` if the flanging-wheel work rises along the series (1 % noise allowed between
/// neighbours), `None` with fewer than three converged points.
fn monotone_increasing(s: &FamilySeries) -> Option<bool> {
    let v: Vec<f64> = s.work().into_iter().map(|p| p.1).collect();
    if v.len() < 3 {
        return None;
    }
    Some(v.windows(2).all(|w| w[1] >= w[0] * 0.99) && v.last() > v.first())
}

fn findings(fams: &[Family], all: &[FamilySeries]) -> Vec<Finding> {
    let find = |id: &str| fams.iter().position(|f| f.id == id);
    let mut out = Vec::new();
    // 1. Softer primary longitudinal stiffness lowers work (fig 3.9).
    if let Some(i) = find("fig3_09_conventional_kpx") {
        let mut lines = Vec::new();
        let (mut agree, mut tot) = (0, 0);
        for s in all.iter().filter(|s| s.family == i) {
            if let Some(m) = monotone_increasing(s) {
                tot += 1;
                if m {
                    agree += 1;
                }
                lines.push(format!(
                    "{}° {}: {}",
                    s.curve_deg.unwrap_or(f64::NAN),
                    s.wheel,
                    if m {
                        "work rises with kpx"
                    } else {
                        "not monotone"
                    }
                ));
            }
        }
        out.push(Finding {
            id: "soft_primary_less_work",
            claim: "Softer primary longitudinal stiffness lowers the work at the flanging wheel"
                .into(),
            seed: "seed §3.3.1, figs 3.9, 3.22".into(),
            verdict: Verdict::count(agree, tot, Verdict::PartlyAgrees),
            agree,
            of: tot,
            detail: format!(
                "{agree} of {tot} curve/profile series: {}",
                lines.join("; ")
            ),
        });
    }
    // 2. Single-point needs less work than two-point (tables 3.2, 3.3, 3.5, 3.6).
    let (mut agree, mut tot) = (0, 0);
    for s in all.iter().filter(|s| s.wheel == "heumann") {
        if let Some(o) = all
            .iter()
            .find(|o| o.family == s.family && o.curve_deg == s.curve_deg && o.wheel == "aar-1in20")
        {
            for (p, q) in s.points.iter().zip(&o.points) {
                if let (Some(h), Some(a)) = (
                    p.result.flanging_wheel_work_n,
                    q.result.flanging_wheel_work_n,
                ) {
                    tot += 1;
                    if h < a {
                        agree += 1;
                    }
                }
            }
        }
    }
    out.push(Finding {
        id: "single_point_profile",
        claim: "The single-point (Heumann) profile needs less work than the two-point (new AAR 1:20) profile".into(),
        seed: "seed §3.2.1, §3.3.7, tables 3.2–3.6".into(),
        verdict: if tot > 0 && agree * 10 >= tot * 9 {
            Verdict::Agrees
        } else if tot == 0 {
            Verdict::NotEstablished
        } else {
            Verdict::PartlyAgrees
        },
        agree,
        of: tot,
        detail: format!("in {agree} of {tot} paired points across all families"),
    });
    // 3. Forced-steered needs the least: compare at the seed baseline-like points on 10°.
    let at = |id: &str, wheel: &str, curve: f64| -> Option<&FamilySeries> {
        let i = find(id)?;
        all.iter()
            .find(|s| s.family == i && s.curve_deg == Some(curve) && s.wheel == wheel)
    };
    let min_work = |s: &FamilySeries| s.work().into_iter().map(|p| p.1).reduce(f64::min);
    // The work at the grid point nearest a kpx value (in lbf/ft, the x unit of the kpx sweeps).
    let near = |s: &FamilySeries, target: f64| -> Option<f64> {
        s.work()
            .into_iter()
            .min_by(|a, b| {
                (a.0.ln() - target.ln())
                    .abs()
                    .total_cmp(&(b.0.ln() - target.ln()).abs())
            })
            .map(|p| p.1)
    };
    for wheel in BOTH {
        let conv = at("fig3_09_conventional_kpx", wheel, 10.0).and_then(|s| near(s, 5e5));
        let ss_series = at("fig3_23_self_steered_kpx", wheel, 10.0);
        let ss = ss_series.and_then(|s| near(s, 1e5));
        let f1 = at("fig3_25_fsr1_bending", wheel, 10.0).and_then(min_work);
        let f2 = at("fig3_26_fsr2_bending", wheel, 10.0).and_then(min_work);
        if let (Some(c), Some(s1), Some(a), Some(b)) = (conv, ss, f1, f2) {
            let fsr = a.min(b);
            let ok = fsr <= c.min(s1);
            out.push(Finding {
                id: if wheel == "heumann" {
                    "forced_steered_least_work_heumann"
                } else {
                    "forced_steered_least_work_aar"
                },
                claim: "The forced-steered truck needs the least work".into(),
                seed: "seed §3.5, figs 3.25–3.29".into(),
                verdict: if ok {
                    Verdict::Agrees
                } else {
                    Verdict::DoesNotAgree
                },
                agree: usize::from(ok),
                of: 1,
                detail: format!(
                    "10° curve, {wheel}: conventional (kpx = 5e5 lbf/ft) {c:.0} N, self-steered (kpx ≈ 1e5 lbf/ft) {s1:.0} N, best FSR I {a:.0} N and FSR II {b:.0} N (kpx = 1e5 lbf/ft). The seed compares designs tuned to a common critical speed; here the radial trucks share the primary stiffness instead, and a self-steered truck with a much softer primary suspension than that can do better still (its sweep reaches {:.0} N), at a cost in stability the steady analysis does not see",
                    ss_series.and_then(min_work).unwrap_or(f64::NAN)
                ),
            });
        }
    }
    out
}

/// The families whose seed text is not public: their trends, stated without a seed verdict.
pub const TREND_FAMILIES: [&str; 9] = [
    "fig3_15_conventional_kpy",
    "fig3_16_breakaway",
    "fig3_17_curvature",
    "fig3_18_cant_deficiency",
    "fig3_19_kalker_fraction",
    "fig3_20_friction",
    "fig3_21_drive_torque",
    "table3_1_rail_flexibility",
    "fig3_30_fsr1_gain",
];

fn trends(fams: &[Family], all: &[FamilySeries]) -> (Vec<Trend>, Vec<usize>) {
    let mut trends = Vec::new();
    let mut too_few = Vec::new();
    for id in TREND_FAMILIES {
        let Some(i) = fams.iter().position(|f| f.id == id) else {
            continue;
        };
        for (k, s) in all.iter().enumerate().filter(|(_, s)| s.family == i) {
            let v = s.work();
            if v.len() < 2 {
                too_few.push(k);
                continue;
            }
            let (first, last) = (v[0], v[v.len() - 1]);
            let direction = if last.1 > first.1 * 1.02 {
                Direction::Rises
            } else if last.1 < first.1 * 0.98 {
                Direction::Falls
            } else {
                Direction::NearlyFlat
            };
            trends.push(Trend {
                series: k,
                first,
                last,
                direction,
            });
        }
    }
    (trends, too_few)
}
