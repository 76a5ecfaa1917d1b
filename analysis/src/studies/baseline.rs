//! The baseline comparative study (the main job): steady-state curving of the three truck
//! designs (with half carbody) on their decks, with the two profile families, on the seed's
//! four curves with 6 in superelevation at balance speed; plus the conventional truck with its
//! primary longitudinal stiffness halved on the 10° curve, for the seed's first conclusion.

use super::{
    balanced_case, design_setup, Finding, StudyError, Verdict, CURVES_DEG, PROFILES,
    SUPERELEVATION_IN,
};
use crate::setup::TableCache;
use crate::steady::{solve_warm, SteadyResult, SteadySettings};
use rayon::prelude::*;
use serde::Serialize;

/// A truck design of the study: a built-in model on its design deck.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Design {
    /// Display name.
    pub name: String,
    /// Built-in model name.
    pub model: String,
    /// Its deck.
    pub deck: String,
    /// Overrides on the deck.
    pub overrides: Vec<(String, String)>,
    /// What the design is.
    pub note: String,
}

impl Design {
    fn new(name: &str, model: &str, deck: &str, note: &str) -> Self {
        Self {
            name: name.into(),
            model: model.into(),
            deck: deck.into(),
            overrides: Vec::new(),
            note: note.into(),
        }
    }
}

/// The three designs of the comparative study: the seed's baseline conventional truck
/// (kpx = 5e5 lb/ft) and the *representative* radial designs of the decks
/// `transit-self-steered` and `transit-forced-steered-i`. They are not tuned to the seed's
/// common 120 mph critical speed (that is [`super::tradeoff`]'s job).
pub fn designs() -> Vec<Design> {
    vec![
        Design::new(
            "conventional",
            "conventional",
            "transit-baseline",
            "seed baseline kpx = 5e5 lbf/ft (deck `transit-baseline`)",
        ),
        Design::new(
            "self-steered",
            "self-steered",
            "transit-self-steered",
            "kpx = 1e5 lbf/ft, ks2 = 5e5 lbf/ft, kb2 = 0 (representative, deck `transit-self-steered`)",
        ),
        Design::new(
            "forced-steered",
            "forced-steered-i",
            "transit-forced-steered-i",
            "FSR I, kpx = 1e5 lbf/ft, ks2 = 5e5 lbf/ft, k_fs = 2e6 N·m/rad, G = 0.14 ≈ a/l_s (representative, deck `transit-forced-steered-i`)",
        ),
    ]
}

/// One solved case.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// Design name.
    pub design: String,
    /// Profile family label.
    pub profile: String,
    /// Wheel spec.
    pub wheel: String,
    /// Curve, deg.
    pub curve_deg: f64,
    /// The steady solution.
    pub result: SteadyResult,
}

/// The report of the baseline study.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BaselineReport {
    /// The designs.
    pub designs: Vec<Design>,
    /// Every design × profile × curve, in that order.
    pub rows: Vec<Row>,
    /// The conventional truck with kpx halved, 10° curve, per profile.
    pub soft_rows: Vec<Row>,
    /// The seed's conclusions, checked.
    pub findings: Vec<Finding>,
    /// Superelevation, in.
    pub superelevation_in: f64,
}

impl BaselineReport {
    /// The converged result of a design, wheel and curve.
    pub fn find(&self, design: &str, wheel: &str, deg: f64) -> Option<&SteadyResult> {
        find(&self.rows, design, wheel, deg)
    }

    /// Cases without equilibrium.
    pub fn not_converged(&self) -> usize {
        self.rows
            .iter()
            .chain(&self.soft_rows)
            .filter(|r| !r.result.converged)
            .count()
    }

    /// The finding `id`.
    pub fn finding(&self, id: &str) -> Option<&Finding> {
        self.findings.iter().find(|f| f.id == id)
    }
}

fn find<'a>(rows: &'a [Row], design: &str, wheel: &str, deg: f64) -> Option<&'a SteadyResult> {
    rows.iter()
        .find(|r| r.design == design && r.wheel == wheel && r.curve_deg == deg)
        .map(|r| &r.result)
        .filter(|r| r.converged)
}

/// Solve the curves of one design and profile in order, each warm-started from the last.
fn curve_series(
    d: &Design,
    profile: &super::ProfileFamily,
    curves: &[f64],
    cache: &TableCache,
) -> Result<Vec<Row>, StudyError> {
    let ov: Vec<(&str, &str)> = d
        .overrides
        .iter()
        .map(|(k, v)| (k.as_str(), v.as_str()))
        .collect();
    let a = design_setup(&d.model, &d.deck, &ov, profile.wheel, profile.rail).build(cache)?;
    let mut rows = Vec::new();
    let mut warm: Option<Vec<f64>> = None;
    for &deg in curves {
        let case = balanced_case(deg)?;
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
        rows.push(Row {
            design: d.name.clone(),
            profile: profile.label.into(),
            wheel: profile.wheel.into(),
            curve_deg: deg,
            result: r,
        });
    }
    Ok(rows)
}

/// Run the baseline comparative study (the series in parallel).
pub fn baseline_study(cache: &TableCache) -> Result<BaselineReport, StudyError> {
    let designs = designs();
    let jobs: Vec<(&Design, &super::ProfileFamily)> = designs
        .iter()
        .flat_map(|d| PROFILES.iter().map(move |p| (d, p)))
        .collect();
    let mut rows = Vec::new();
    for r in jobs
        .par_iter()
        .map(|(d, p)| curve_series(d, p, &CURVES_DEG, cache))
        .collect::<Vec<_>>()
    {
        rows.extend(r?);
    }
    // The conventional truck with kpx halved, for the seed's first conclusion (its §3.3.1).
    let mut soft = Design::new("conventional kpx/2", "conventional", "transit-baseline", "");
    soft.overrides.push(("k_px".into(), "2.5e5 lbf/ft".into()));
    let mut soft_rows = Vec::new();
    for r in PROFILES
        .par_iter()
        .map(|p| curve_series(&soft, p, &[10.0], cache))
        .collect::<Vec<_>>()
    {
        soft_rows.extend(r?);
    }
    let findings = findings(&designs, &rows, &soft_rows);
    Ok(BaselineReport {
        designs,
        rows,
        soft_rows,
        findings,
        superelevation_in: SUPERELEVATION_IN,
    })
}

fn work(r: &SteadyResult) -> f64 {
    r.flanging_wheel_work_n.unwrap_or(f64::NAN)
}

fn findings(designs: &[Design], rows: &[Row], soft_rows: &[Row]) -> Vec<Finding> {
    let mut out = Vec::new();
    // 1. Single-point profile needs less work than two-point.
    let (mut agree, mut total) = (0, 0);
    for d in designs {
        for c in CURVES_DEG {
            if let (Some(a), Some(h)) = (
                find(rows, &d.name, "aar-1in20", c),
                find(rows, &d.name, "heumann", c),
            ) {
                total += 1;
                if work(h) < work(a) {
                    agree += 1;
                }
            }
        }
    }
    out.push(Finding {
        id: "single_point_profile",
        claim: "The single-point (Heumann) profile needs less work at the flanging wheel than the two-point (new AAR 1:20) profile".into(),
        seed: "seed §3.2.1, tables 3.2–3.6".into(),
        verdict: if total > 0 && agree == total {
            Verdict::Agrees
        } else if agree * 2 > total {
            Verdict::MostlyAgrees
        } else {
            Verdict::DoesNotAgree
        },
        agree,
        of: total,
        detail: format!("in {agree} of {total} converged design/curve pairs"),
    });
    // 2. Forced-steered needs the least.
    let (mut least, mut cmp) = (0, 0);
    for p in PROFILES {
        for c in CURVES_DEG {
            let vals: Vec<(&str, f64)> = designs
                .iter()
                .filter_map(|d| find(rows, &d.name, p.wheel, c).map(|r| (d.name.as_str(), work(r))))
                .collect();
            if vals.len() == designs.len() {
                cmp += 1;
                if vals
                    .iter()
                    .min_by(|a, b| a.1.total_cmp(&b.1))
                    .is_some_and(|m| m.0 == "forced-steered")
                {
                    least += 1;
                }
            }
        }
    }
    out.push(Finding {
        id: "forced_steered_least_work",
        claim: "The forced-steered truck needs the least work".into(),
        seed: "seed §4.5, figs 4.11–4.16".into(),
        verdict: if cmp > 0 && least == cmp {
            Verdict::Agrees
        } else if least * 2 > cmp {
            Verdict::MostlyAgrees
        } else {
            Verdict::DoesNotAgree
        },
        agree: least,
        of: cmp,
        detail: format!("least in {least} of {cmp} profile/curve cases where all three designs converged. With these representative designs the self-steered and forced-steered trucks are close; the seed compares designs tuned to the same critical speed, which this study does not do"),
    });
    // 3. Radial trucks need less work than the conventional one.
    let (mut rad, mut radn) = (0, 0);
    for p in PROFILES {
        for c in CURVES_DEG {
            if let Some(cv) = find(rows, "conventional", p.wheel, c) {
                for d in ["self-steered", "forced-steered"] {
                    if let Some(r) = find(rows, d, p.wheel, c) {
                        radn += 1;
                        if work(r) < work(cv) {
                            rad += 1;
                        }
                    }
                }
            }
        }
    }
    out.push(Finding {
        id: "radial_less_work",
        claim:
            "Radial (self- and forced-steered) trucks need less work than the conventional truck"
                .into(),
        seed: "seed abstract, ch. 4".into(),
        verdict: Verdict::count(rad, radn, Verdict::PartlyAgrees),
        agree: rad,
        of: radn,
        detail: format!("{rad} of {radn} comparisons"),
    });
    // 4. Softer primary longitudinal stiffness lowers work.
    let mut lines = Vec::new();
    let (mut ok, mut n) = (0, 0);
    for p in PROFILES {
        let base = find(rows, "conventional", p.wheel, 10.0);
        let soft = soft_rows
            .iter()
            .find(|r| r.wheel == p.wheel)
            .map(|r| &r.result)
            .filter(|r| r.converged);
        n += 1;
        match (base, soft) {
            (Some(b), Some(sft)) => {
                if work(sft) < work(b) {
                    ok += 1;
                }
                lines.push(format!(
                    "{}: {:.0} N at kpx = 5e5 lbf/ft, {:.0} N at 2.5e5 lbf/ft",
                    p.label,
                    work(b),
                    work(sft)
                ));
            }
            _ => lines.push(format!("{}: a case did not converge", p.label)),
        }
    }
    out.push(Finding {
        id: "soft_primary_less_work",
        claim: "Softer primary longitudinal stiffness lowers the work".into(),
        seed: "seed §3.3.1, fig 3.9".into(),
        verdict: if ok == n {
            Verdict::Agrees
        } else {
            Verdict::DoesNotAgree
        },
        agree: ok,
        of: n,
        detail: format!("conventional truck on the 10° curve: {}", lines.join("; ")),
    });
    out
}
