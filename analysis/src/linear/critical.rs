//! The linear critical speed of a model with its contact blocks (module docs of
//! [`crate::linear`]).

use super::{
    check_speed, cyclic_unknowns, dominant, predict_equilibrium, system_at, ContactLinearisation,
    Equilibrium, EquilibriumFailure, LinearContact, LinearError, LinearSettings, ModeEntry,
    SystemFailure,
};
use crate::units::MPS_PER_MPH;
use railcurve_runtime::stability::{
    self as rs, CriticalSpeedStatus, LinearSystem, ScanPoint, SpectrumWindow, StabilityStatistics,
};
use railcurve_runtime::Model;
use serde::Serialize;
use std::time::Instant;

/// The outcome of a critical-speed analysis: the runtime's status, with an equilibrium that
/// could not be solved (or linearised) at a speed as its closure failure.
pub type CriticalStatus = CriticalSpeedStatus<EquilibriumFailure>;

/// Result of [`critical_speed`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CriticalSpeedResult {
    /// Outcome.
    pub status: CriticalStatus,
    /// Critical speed, m/s (`None` unless `status` is `Found`).
    pub critical_speed_mps: Option<f64>,
    /// Critical speed, mph.
    pub critical_speed_mph: Option<f64>,
    /// Frequency of the crossing mode at the critical speed, Hz.
    pub frequency_hz: Option<f64>,
    /// Highest speed known to be stable, m/s (`v_max` if stable throughout; after a failure,
    /// the highest scan speed up to which every scanned speed was stable).
    pub stable_up_to_mps: Option<f64>,
    /// The same, mph.
    pub stable_up_to_mph: Option<f64>,
    /// Dominant components of the crossing mode.
    pub mode: Vec<ModeEntry>,
    /// Speed range scanned, m/s.
    pub speed_range_mps: [f64; 2],
    /// The coarse scan.
    pub scan: Vec<ScanPoint>,
    /// Work of the eigen analysis.
    pub statistics: StabilityStatistics,
    /// The part of the complex plane searched with the windowed spectrum
    /// ([`railcurve_runtime::stability::SpectrumMethod::ShiftInvert`]; `None` with the dense
    /// one): eigenvalues outside it were not seen.
    pub spectrum_window: Option<SpectrumWindow>,
    /// Steady (equilibrium) solves.
    pub equilibrium_solves: usize,
    /// Newton iterations of all equilibrium solves.
    pub equilibrium_iterations: usize,
    /// Wall-clock time, s.
    pub elapsed_s: f64,
    /// Equilibrium linearised about.
    pub equilibrium: Equilibrium,
    /// Contact linearisation.
    pub linearisation: ContactLinearisation,
    /// Equivalent conicity used, if any.
    pub equivalent_conicity: Option<f64>,
    /// Contact description.
    pub contact: String,
}

impl CriticalSpeedResult {
    /// What the analysis says about stability below `speed` (m/s): `Some(true)` if every mode
    /// is stable up to it (no crossing below it, or the whole range stable and `speed` within
    /// it), `Some(false)` if a crossing lies below it, `None` if the analysis failed before
    /// deciding (or `speed` lies beyond the range scanned without a crossing).
    pub fn stable_at(&self, speed: f64) -> Option<bool> {
        match (&self.status, self.critical_speed_mps) {
            (CriticalSpeedStatus::Found, Some(v)) => Some(speed < v),
            (CriticalSpeedStatus::UnstableAtMinimum, _) => Some(false),
            (CriticalSpeedStatus::StableThroughout, _) if speed <= self.speed_range_mps[1] => {
                Some(true)
            }
            // A failure after a stretch known to be stable still decides below it.
            _ => match self.stable_up_to_mps {
                Some(v) if speed <= v => Some(true),
                _ => None,
            },
        }
    }
}

/// Critical speed of `model` (with `contact`'s blocks installed) in `[v_min, v_max]` (m/s) about
/// `eq` (module docs). Errors only for bad input; solver outcomes are in the status.
pub fn critical_speed(
    model: &dyn Model,
    contact: &LinearContact,
    eq: Equilibrium,
    v_min: f64,
    v_max: f64,
    settings: &LinearSettings,
) -> Result<CriticalSpeedResult, LinearError> {
    settings.validate()?;
    check_speed("v_min", v_min)?;
    check_speed("v_max", v_max)?;
    if v_max <= v_min {
        return Err(LinearError::InvalidSetting {
            name: "v_max",
            value: v_max,
            reason: "must exceed v_min",
        });
    }
    let start = Instant::now();
    let mut solved: Vec<(f64, Vec<f64>)> = Vec::new();
    let cyclic = cyclic_unknowns(model);
    let mut iterations = 0usize;
    let report = {
        let closure = |v: f64| -> Result<LinearSystem, SystemFailure> {
            let warm = predict_equilibrium(&solved, v, &cyclic);
            let (sys, st) = system_at(model, contact, eq, v, warm.as_deref(), settings)?;
            iterations += st.iterations;
            solved.push((v, st.z));
            Ok(sys)
        };
        rs::critical_speed(closure, v_min, v_max, &settings.critical)?
    };
    let status = report.status.try_map_error(|f| match f {
        SystemFailure::Failed(f) => Ok(*f),
        SystemFailure::Input(e) => Err(e),
    })?;
    let found = status == CriticalSpeedStatus::Found;
    let crit = if found {
        report.critical_speed_mps
    } else {
        None
    };
    let stable = if status.is_result() {
        report.stable_up_to_mps
    } else {
        // A failure: the scan speeds below the failing one at which every oscillatory mode
        // was stable are still known.
        let mut s = None;
        for p in &report.scan {
            match p.max_real_part {
                Some(g) if g >= 0.0 => break,
                _ => s = Some(p.speed_mps),
            }
        }
        s
    };
    Ok(CriticalSpeedResult {
        critical_speed_mps: crit,
        critical_speed_mph: crit.map(|v| v / MPS_PER_MPH),
        frequency_hz: if found { report.frequency_hz } else { None },
        stable_up_to_mps: stable,
        stable_up_to_mph: stable.map(|v| v / MPS_PER_MPH),
        mode: if found {
            dominant(&report.mode_shape, settings.dominant_threshold)
        } else {
            Vec::new()
        },
        status,
        speed_range_mps: [v_min, v_max],
        scan: report.scan,
        statistics: report.statistics,
        spectrum_window: report.spectrum_window,
        equilibrium_solves: solved.len(),
        equilibrium_iterations: iterations,
        elapsed_s: start.elapsed().as_secs_f64(),
        equilibrium: eq,
        linearisation: contact.linearisation,
        equivalent_conicity: contact.equivalent_conicity,
        contact: contact.describe(),
    })
}

impl crate::setup::Assembly {
    /// The linear critical speed of this model in `[v_min, v_max]` (m/s) about `eq`, the contact
    /// linearised by its local gradients, default settings ([`critical_speed`]).
    pub fn critical_speed(
        &self,
        eq: Equilibrium,
        v_min: f64,
        v_max: f64,
    ) -> Result<CriticalSpeedResult, LinearError> {
        critical_speed(
            self.model.as_ref(),
            &LinearContact::local(&self.contact),
            eq,
            v_min,
            v_max,
            &LinearSettings::default(),
        )
    }
}
