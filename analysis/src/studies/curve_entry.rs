//! The curve-entry study (the seed's chapter 5): the full vehicles with conventional,
//! self-steered and forced-steered (FSR I) trucks, with the two profile families, through the
//! seed's 150 ft spiral into a 10° curve at its 45 ft/s balance speed and into a 2.5° curve at
//! 90 ft/s (6 in superelevation; figs 5.2–5.16: wheelset lateral excursions, angles of attack,
//! flanging-wheel lateral force and work against distance); the dynamic peaks against the
//! steady state of the curve (its tables 5.1, 5.5, 5.6); the effect of the spiral length on the
//! peak lateral wheel force (fig 5.8); and runs on tangent track from a 3 mm lateral
//! perturbation of the leading wheelset at 150, 175 and 200 ft/s (fig 5.1) and at 1.2 times the
//! vehicle's linear critical speed, each compared with that critical speed.
//!
//! Each entry runs on a further [`CURVE_M`] of curve after the spiral, so that the final state
//! can be compared with the steady state. The vehicles are railcurve's representative ones
//! (the decks `transit-baseline`, `transit-self-steered`, `transit-forced-steered-i`), not the
//! seed's (whose parameter table is not public): magnitudes differ, the trends are compared.

use super::{design_setup, Finding, StudyError, Verdict, PROFILES, SUPERELEVATION_IN};
use crate::linear::Equilibrium;
use crate::setup::TableCache;
use crate::simulate::{drive, Drive, DriveSpec, EntrySpec, EventKind, Run};
use crate::units::MPS_PER_FPS;
use rayon::prelude::*;
use serde::Serialize;

/// Constant curve after the spiral, m.
pub const CURVE_M: f64 = 100.0;
/// Tangent before the spiral, m.
pub const TANGENT_M: f64 = 10.0;
/// The entries: (curve, degrees; speed, ft/s), the seed's balance speeds for 6 in.
pub const ENTRIES: [(f64, f64); 2] = [(10.0, 45.0), (2.5, 90.0)];
/// Spiral lengths of the spiral-length study, ft (the seed's baseline is 150 ft).
pub const SPIRALS_FT: [f64; 5] = [50.0, 100.0, 150.0, 250.0, 400.0];
/// Speeds of the tangent-track runs, ft/s.
pub const TANGENT_SPEEDS_FPS: [f64; 3] = [150.0, 175.0, 200.0];
/// Length of the tangent-track runs, m.
pub const TANGENT_RUN_M: f64 = 400.0;
/// Tolerances of the study's runs (rtol, atol on positions, atol on rates), tighter than the
/// command line's defaults: the findings compare differences of a few per cent at forces of
/// 2 kN (the 2.5° entries with single-point wheels), where the defaults' integration error,
/// about 1e-3 of the force, can move a case across the 2 % threshold of "settles on the steady
/// state"; at these the force is within 1e-6 of a run at rtol 1e-8.
pub const TOLERANCES: (f64, f64, f64) = (1e-6, 1e-9, 1e-6);

/// Factor on the linear critical speed of the extra tangent run of each vehicle.
pub const ABOVE_CRITICAL: f64 = 1.2;
/// Initial lateral perturbation of the leading wheelset in the tangent runs, m.
pub const PERTURBATION_M: f64 = 3e-3;

/// A vehicle of the study.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Vehicle {
    /// Display name.
    pub name: String,
    /// Built-in model.
    pub model: String,
    /// Deck.
    pub deck: String,
}

/// The three vehicles.
pub fn vehicles() -> Vec<Vehicle> {
    let v = |name: &str, model: &str, deck: &str| Vehicle {
        name: name.into(),
        model: model.into(),
        deck: deck.into(),
    };
    vec![
        v("conventional", "vehicle-conventional", "transit-baseline"),
        v(
            "self-steered",
            "vehicle-self-steered",
            "transit-self-steered",
        ),
        v(
            "forced-steered",
            "vehicle-forced-steered",
            "transit-forced-steered-i",
        ),
    ]
}

/// What the study runs (the default is the whole study; tests run parts of it).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Config {
    /// Vehicles.
    pub vehicles: Vec<Vehicle>,
    /// Wheel profiles (on the worn AAR rail), from [`PROFILES`].
    pub wheels: Vec<String>,
    /// Entries: (curve deg, speed ft/s).
    pub entries: Vec<(f64, f64)>,
    /// Spiral lengths (conventional vehicle, first wheel, first entry), ft.
    pub spirals_ft: Vec<f64>,
    /// Tangent-run speeds, ft/s.
    pub tangent_speeds_fps: Vec<f64>,
    /// Curve after the spiral, m.
    pub curve_m: f64,
    /// Tangent-run length, m.
    pub tangent_run_m: f64,
    /// Also run each vehicle on tangent track at [`ABOVE_CRITICAL`] × its linear critical
    /// speed.
    pub above_critical: bool,
}

impl Default for Config {
    fn default() -> Self {
        Self {
            vehicles: vehicles(),
            wheels: PROFILES.iter().map(|p| p.wheel.to_string()).collect(),
            entries: ENTRIES.to_vec(),
            spirals_ft: SPIRALS_FT.to_vec(),
            tangent_speeds_fps: TANGENT_SPEEDS_FPS.to_vec(),
            curve_m: CURVE_M,
            tangent_run_m: TANGENT_RUN_M,
            above_critical: true,
        }
    }
}

/// One curve entry.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EntryRow {
    /// Vehicle name.
    pub vehicle: String,
    /// Wheel profile.
    pub wheel: String,
    /// Curve, deg.
    pub curve_deg: f64,
    /// Speed, ft/s.
    pub speed_fps: f64,
    /// Spiral, ft.
    pub spiral_ft: f64,
    /// The run.
    pub run: Run,
}

impl EntryRow {
    /// Track position of the leading wheelset where one of its wheels first came into flange
    /// contact, m (the spiral starts at [`TANGENT_M`]).
    pub fn flange_onset_m(&self) -> Option<f64> {
        let lead = self.run.names.first()?;
        self.run
            .events
            .iter()
            .find(|e| e.kind == EventKind::FlangeContactOnset && e.wheel.starts_with(lead.as_str()))
            .map(|e| e.wheel_s_m)
    }

    /// `(peak − steady) / steady` of the leading outer wheel's lateral force (`None` without
    /// both).
    pub fn force_overshoot(&self) -> Option<f64> {
        let r = &self.run;
        let steady = r.summary().steady_lead_outer_force_n?;
        Some((r.peak_lead_outer_force_n()? - steady) / steady.abs().max(1.0))
    }

    /// `(peak − steady) / steady` of the flanging-wheel work.
    pub fn work_overshoot(&self) -> Option<f64> {
        let r = &self.run;
        let steady = r.summary().steady_flanging_work_n?;
        Some((r.peak_flanging_work_n()? - steady) / steady.abs().max(1.0))
    }
}

/// One tangent-track run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TangentRow {
    /// Vehicle name.
    pub vehicle: String,
    /// Wheel profile.
    pub wheel: String,
    /// Speed, ft/s.
    pub speed_fps: f64,
    /// The vehicle's linear critical speed, m/s (`None` if not found in 1–150 m/s).
    pub critical_speed_mps: Option<f64>,
    /// Largest |lateral displacement| of the leading wheelset over the last fifth of the run, m.
    pub final_amplitude_m: Option<f64>,
    /// The run.
    pub run: Run,
}

impl TangentRow {
    /// `Some(true)` when the perturbation grew (final amplitude above the perturbation),
    /// `Some(false)` when it decayed below a tenth of it.
    pub fn hunts(&self) -> Option<bool> {
        let a = self.final_amplitude_m?;
        if a > PERTURBATION_M {
            Some(true)
        } else if a < 0.1 * PERTURBATION_M {
            Some(false)
        } else {
            None
        }
    }
}

/// The report of the study.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CurveEntryReport {
    /// What ran.
    pub config: Config,
    /// Every vehicle × wheel × entry with the 150 ft spiral.
    pub entries: Vec<EntryRow>,
    /// The spiral-length series.
    pub spirals: Vec<EntryRow>,
    /// The tangent runs.
    pub tangent: Vec<TangentRow>,
    /// The seed's conclusions, checked.
    pub findings: Vec<Finding>,
}

impl CurveEntryReport {
    /// Runs that did not complete.
    pub fn failures(&self) -> usize {
        self.entries
            .iter()
            .chain(&self.spirals)
            .map(|r| &r.run)
            .chain(self.tangent.iter().map(|r| &r.run))
            .filter(|r| !r.completed())
            .count()
    }

    /// The finding `id`.
    pub fn finding(&self, id: &str) -> Option<&Finding> {
        self.findings.iter().find(|f| f.id == id)
    }
}

fn entry_drive(
    deg: f64,
    speed_fps: f64,
    spiral_ft: f64,
    curve_m: f64,
) -> Result<Drive, StudyError> {
    DriveSpec {
        entry: EntrySpec {
            curve_deg: Some(deg),
            superelevation_in: Some(SUPERELEVATION_IN),
            spiral_ft: Some(spiral_ft),
            tangent_m: Some(TANGENT_M),
            curve_m: Some(curve_m),
            speed_fps: Some(speed_fps),
            ..Default::default()
        },
        rtol: Some(TOLERANCES.0),
        atol: Some(TOLERANCES.1),
        atol_rate: Some(TOLERANCES.2),
        ..Default::default()
    }
    .resolve()
    .map_err(|e| StudyError::Model(e.to_string()))
}

/// Run the study (runs in parallel).
pub fn curve_entry_study(
    config: &Config,
    cache: &TableCache,
) -> Result<CurveEntryReport, StudyError> {
    let assembly = |v: &Vehicle, wheel: &str| {
        design_setup(&v.model, &v.deck, &[], wheel, "worn-aar").build(cache)
    };
    let run_entry = |v: &Vehicle,
                     wheel: &str,
                     deg: f64,
                     fps: f64,
                     spiral: f64|
     -> Result<EntryRow, StudyError> {
        let a = assembly(v, wheel)?;
        let d = entry_drive(deg, fps, spiral, config.curve_m)?;
        let run = drive(a.model.as_ref(), &a.contact, &d)
            .map_err(|e| StudyError::Model(e.to_string()))?;
        Ok(EntryRow {
            vehicle: v.name.clone(),
            wheel: wheel.into(),
            curve_deg: deg,
            speed_fps: fps,
            spiral_ft: spiral,
            run,
        })
    };
    let jobs: Vec<(&Vehicle, &String, (f64, f64))> = config
        .vehicles
        .iter()
        .flat_map(|v| {
            config
                .wheels
                .iter()
                .flat_map(move |w| config.entries.iter().map(move |e| (v, w, *e)))
        })
        .collect();
    let entries = jobs
        .par_iter()
        .map(|(v, w, (deg, fps))| run_entry(v, w, *deg, *fps, 150.0))
        .collect::<Result<Vec<_>, _>>()?;
    let spirals = match (
        config.vehicles.first(),
        config.wheels.first(),
        config.entries.first(),
    ) {
        (Some(v), Some(w), Some((deg, fps))) => config
            .spirals_ft
            .par_iter()
            .map(|s| run_entry(v, w, *deg, *fps, *s))
            .collect::<Result<Vec<_>, _>>()?,
        _ => Vec::new(),
    };
    // Tangent runs with the first wheel profile, each vehicle's critical speed once.
    let tangent = match config.wheels.first() {
        None => Vec::new(),
        Some(w) => {
            let crit: Vec<Option<f64>> = config
                .vehicles
                .par_iter()
                .map(|v| -> Result<Option<f64>, StudyError> {
                    let a = assembly(v, w)?;
                    Ok(a.critical_speed(Equilibrium::Tangent, 1.0, 150.0)
                        .map_err(|e| StudyError::Model(e.to_string()))?
                        .critical_speed_mps)
                })
                .collect::<Result<Vec<_>, _>>()?;
            // The given speeds, and each vehicle at `ABOVE_CRITICAL` × its critical speed.
            let mut jobs: Vec<(usize, f64)> = Vec::new();
            for (i, c) in crit.iter().enumerate() {
                jobs.extend(config.tangent_speeds_fps.iter().map(|s| (i, *s)));
                if let Some(v) = c.filter(|_| config.above_critical) {
                    let fps = (ABOVE_CRITICAL * v / MPS_PER_FPS).round();
                    if fps * MPS_PER_FPS <= crate::simulate::MAX_SPEED_MPS {
                        jobs.push((i, fps));
                    }
                }
            }
            jobs.par_iter()
                .map(|&(i, fps)| -> Result<TangentRow, StudyError> {
                    let v = &config.vehicles[i];
                    let a = assembly(v, w)?;
                    let mut spec = DriveSpec {
                        track: Some(format!("tangent:{}m", config.tangent_run_m)),
                        perturb: vec![format!("ws[front, lead].y={PERTURBATION_M}m")],
                        rtol: Some(TOLERANCES.0),
                        atol: Some(TOLERANCES.1),
                        atol_rate: Some(TOLERANCES.2),
                        ..Default::default()
                    };
                    spec.entry.speed_fps = Some(fps);
                    spec.entry.every_m = Some(1.0);
                    // Single-truck models name their leading wheelset `ws[lead]`.
                    if a.model.info().dof_index("ws[front, lead].y").is_none() {
                        spec.perturb = vec![format!("ws[lead].y={PERTURBATION_M}m")];
                    }
                    let d = spec
                        .resolve()
                        .map_err(|e| StudyError::Model(e.to_string()))?;
                    let run = drive(a.model.as_ref(), &a.contact, &d)
                        .map_err(|e| StudyError::Model(e.to_string()))?;
                    let final_amplitude_m = run.completed().then(|| {
                        let n = run.samples.len();
                        run.samples[n - n / 5..]
                            .iter()
                            .map(|s| s.wheelsets[0].0.abs())
                            .fold(0.0f64, f64::max)
                    });
                    Ok(TangentRow {
                        vehicle: v.name.clone(),
                        wheel: w.clone(),
                        speed_fps: fps,
                        critical_speed_mps: crit[i],
                        final_amplitude_m,
                        run,
                    })
                })
                .collect::<Result<Vec<_>, _>>()?
        }
    };
    let findings = findings(&entries, &spirals, &tangent);
    Ok(CurveEntryReport {
        config: config.clone(),
        entries,
        spirals,
        tangent,
        findings,
    })
}

/// Largest overshoot tolerated by "transients are limited": the dynamic peak of the flanging
/// wheel's lateral force at most 25 % above its steady value.
pub const LIMITED_OVERSHOOT: f64 = 0.25;

fn findings(entries: &[EntryRow], spirals: &[EntryRow], tangent: &[TangentRow]) -> Vec<Finding> {
    let mut out = Vec::new();
    let done: Vec<&EntryRow> = entries.iter().filter(|e| e.run.completed()).collect();
    // 1. Transients are limited.
    let over: Vec<(&EntryRow, f64)> = done
        .iter()
        .filter_map(|e| e.force_overshoot().map(|o| (*e, o)))
        .collect();
    let agree = over.iter().filter(|(_, o)| *o <= LIMITED_OVERSHOOT).count();
    let worst = over.iter().max_by(|a, b| a.1.total_cmp(&b.1));
    out.push(Finding {
        id: "transients_limited",
        claim: "Curve-entry transients are limited: the dynamic peak of the flanging wheel's lateral force stays close to (here: within 25 % of) its steady-state value".into(),
        seed: "seed §1 (introduction) and §5.5, tables 5.5–5.6".into(),
        verdict: Verdict::count(agree, over.len(), Verdict::MostlyAgrees),
        agree,
        of: over.len(),
        detail: match worst {
            Some((e, o)) => format!(
                "{agree} of {} entries within 25 %; largest overshoot {:+.1} % ({} with {} wheels, {}° at {} ft/s)",
                over.len(),
                o * 100.0,
                e.vehicle,
                e.wheel,
                e.curve_deg,
                e.speed_fps
            ),
            None => "no completed entry with a steady state to compare".into(),
        },
    });
    // 2. Most evident for forced-steered vehicles with single-point wheels (10° entries).
    let sharp: Vec<&(&EntryRow, f64)> = over
        .iter()
        .filter(|(e, _)| e.curve_deg == ENTRIES[0].0)
        .collect();
    let top = sharp.iter().max_by(|a, b| a.1.total_cmp(&b.1));
    let is_fsr_sp = top.is_some_and(|(e, _)| e.vehicle == "forced-steered" && e.wheel == "heumann");
    out.push(Finding {
        id: "transients_most_evident_fsr_single_point",
        claim: "Transients are most evident for the forced-steered vehicle with single-point-contact (Heumann) wheels".into(),
        seed: "seed §1 (introduction), §5.4.1".into(),
        verdict: if sharp.len() < 2 {
            Verdict::NotEstablished
        } else if is_fsr_sp {
            Verdict::Agrees
        } else {
            Verdict::DoesNotAgree
        },
        agree: usize::from(is_fsr_sp),
        of: usize::from(sharp.len() >= 2),
        detail: match top {
            Some((e, o)) => format!(
                "largest force overshoot on the 10° entry: {} with {} wheels, {:+.1} %",
                e.vehicle,
                e.wheel,
                o * 100.0
            ),
            None => "no 10° entries".into(),
        },
    });
    // 3. The dynamic solution settles on the steady state of the curve.
    let checked: Vec<&&EntryRow> = done
        .iter()
        .filter(|e| e.run.final_check.is_some())
        .collect();
    let settled = checked
        .iter()
        .filter(|e| {
            e.run
                .final_check
                .as_ref()
                .and_then(|c| c.relative_force_difference)
                .is_some_and(|d| d < 0.02)
        })
        .count();
    out.push(Finding {
        id: "settles_on_steady_state",
        claim: "After the spiral the dynamic solution settles on the steady-state solution of the curve (the steady analysis predicts the constant-curve behaviour)".into(),
        seed: "seed §5.1.1, table 5.1".into(),
        verdict: Verdict::count(settled, checked.len(), Verdict::MostlyAgrees),
        agree: settled,
        of: checked.len(),
        detail: format!(
            "{settled} of {} entries end with the flanging wheel's lateral force within 2 % of steady after {CURVE_M} m of curve",
            checked.len()
        ),
    });
    // 4. Shorter spirals give a more violent response (Smith; fig 5.8).
    let peaks: Vec<(f64, f64)> = spirals
        .iter()
        .filter(|e| e.run.completed())
        .filter_map(|e| e.run.peak_lead_outer_force_n().map(|p| (e.spiral_ft, p)))
        .collect();
    let pairs = peaks.len().saturating_sub(1);
    let falling = peaks
        .windows(2)
        .filter(|w| w[1].1 <= w[0].1 * (1.0 + 1e-3))
        .count();
    out.push(Finding {
        id: "shorter_spiral_larger_peak",
        claim:
            "The shorter the entry spiral, the larger the peak lateral force of the flanging wheel"
                .into(),
        seed: "seed §5.2.3, fig 5.8 (after Smith [22])".into(),
        verdict: Verdict::count(falling, pairs, Verdict::MostlyAgrees),
        agree: falling,
        of: pairs,
        detail: peaks
            .iter()
            .map(|(s, p)| format!("{s} ft: {:.2} kN", p * 1e-3))
            .collect::<Vec<_>>()
            .join(", "),
    });
    // 5. Tangent runs agree with the linear critical speed.
    let (mut agree, mut of) = (0, 0);
    let mut lines = Vec::new();
    for t in tangent {
        let (Some(h), Some(vcr)) = (t.hunts(), t.critical_speed_mps) else {
            continue;
        };
        of += 1;
        let above = t.speed_fps * MPS_PER_FPS > vcr;
        if h == above {
            agree += 1;
        }
        lines.push(format!(
            "{} at {} ft/s ({}, V_cr {:.0} ft/s): {}",
            t.vehicle,
            t.speed_fps,
            if above { "above" } else { "below" },
            vcr / MPS_PER_FPS,
            if h { "hunts" } else { "decays" }
        ));
    }
    out.push(Finding {
        id: "tangent_runs_match_critical_speed",
        claim: "On tangent track a perturbation decays below the linear critical speed and grows into flange-limited hunting above it".into(),
        seed: "seed §2.1 (stability), fig 5.1".into(),
        verdict: Verdict::count(agree, of, Verdict::PartlyAgrees),
        agree,
        of,
        detail: if lines.is_empty() {
            "no tangent run decided".into()
        } else {
            lines.join("; ")
        },
    });
    out
}
