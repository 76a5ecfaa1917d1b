//! Eigen analysis at one speed: every mode of the linearised model, classified as zero, real
//! or oscillatory, with damping, frequency and dominant DOFs (module docs of
//! [`crate::linear`]).

use super::{
    check_speed, dominant, system_at, ContactLinearisation, Equilibrium, EquilibriumFailure,
    LinearContact, LinearError, LinearSettings, ModeEntry, SystemFailure,
};
use railcurve_runtime::stability::{self as rs, StabilityError};
use railcurve_runtime::Model;
use serde::Serialize;

/// What kind of eigenvalue a mode has.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ModeKind {
    /// Numerically zero, `|λ| ≤ 1e-9 · max(1, max |λ|)`: a cyclic (spin) coordinate or a
    /// rigid-body motion without restoring force.
    Zero,
    /// Real (aperiodic), or below the oscillatory frequency threshold.
    Real,
    /// Oscillatory: damped frequency above the critical-speed settings' `min_frequency_hz`.
    Oscillatory,
}

/// Relative size below which an eigenvalue counts as zero (see [`ModeKind::Zero`]).
pub const ZERO_EIGENVALUE_RATIO: f64 = 1e-9;

/// One mode at one speed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EigenEntry {
    /// Zero, real or oscillatory.
    pub kind: ModeKind,
    /// Real part of the eigenvalue, 1/s.
    pub re: f64,
    /// Imaginary part (≥ 0: one of each conjugate pair), rad/s.
    pub im: f64,
    /// Damped frequency `Im λ / 2π`, Hz.
    pub frequency_hz: f64,
    /// Damping ratio `−Re λ / |λ|` (`None` for a zero eigenvalue, where it is undefined).
    pub damping_ratio: Option<f64>,
    /// Dominant DOFs of the mode shape.
    pub dominant: Vec<ModeEntry>,
    /// Relative eigen-residual of the eigenvector.
    pub residual: f64,
}

pub use railcurve_runtime::stability::EigenSolver;

/// How an eigen analysis at one speed ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum EigenStatus {
    /// The modes were found.
    Found,
    /// No equilibrium (or no linearisation) at this speed.
    EquilibriumFailed {
        /// Speed, m/s.
        speed_mps: f64,
        /// Why.
        failure: EquilibriumFailure,
    },
    /// The eigenvalues could not be computed.
    EigenFailed {
        /// Speed, m/s.
        speed_mps: f64,
        /// Why.
        #[serde(serialize_with = "railcurve_runtime::serialize_display")]
        error: StabilityError,
    },
}

impl EigenStatus {
    /// `true` for [`EigenStatus::Found`].
    pub fn is_found(&self) -> bool {
        matches!(self, EigenStatus::Found)
    }
}

/// Result of [`eigen_at`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EigenResult {
    /// `Found`, or the failure.
    pub status: EigenStatus,
    /// Speed, m/s.
    pub speed_mps: f64,
    /// Modes, by increasing frequency (real modes first).
    pub modes: Vec<EigenEntry>,
    /// Largest real part over the oscillatory modes (frequency above the critical-speed
    /// settings' `min_frequency_hz`), 1/s.
    pub max_oscillatory_real_part: Option<f64>,
    /// The eigenvalue solver that produced the modes (`None` if none was run): the fast QR,
    /// or the dense Schur fallback when the fast QR did not converge.
    pub eigen_solver: Option<EigenSolver>,
    /// Equilibrium linearised about, with the state there.
    pub equilibrium: Equilibrium,
    /// DOF names and equilibrium values (positions, cyclic rates).
    pub state: Vec<(String, f64)>,
    /// Contact linearisation.
    pub linearisation: ContactLinearisation,
    /// Equivalent conicity used, if any.
    pub equivalent_conicity: Option<f64>,
    /// Contact description.
    pub contact: String,
}

/// Eigen analysis of `model` (blocks installed) at speed `speed` (m/s) about `eq`.
pub fn eigen_at(
    model: &dyn Model,
    contact: &LinearContact,
    eq: Equilibrium,
    speed: f64,
    settings: &LinearSettings,
) -> Result<EigenResult, LinearError> {
    settings.validate()?;
    check_speed("speed", speed)?;
    let mut out = EigenResult {
        status: EigenStatus::Found,
        speed_mps: speed,
        modes: Vec::new(),
        max_oscillatory_real_part: None,
        eigen_solver: None,
        equilibrium: eq,
        state: Vec::new(),
        linearisation: contact.linearisation,
        equivalent_conicity: contact.equivalent_conicity,
        contact: contact.describe(),
    };
    let (sys, st) = match system_at(model, contact, eq, speed, None, settings) {
        Ok(x) => x,
        Err(SystemFailure::Input(e)) => return Err(e),
        Err(SystemFailure::Failed(failure)) => {
            out.status = EigenStatus::EquilibriumFailed {
                speed_mps: speed,
                failure: *failure,
            };
            return Ok(out);
        }
    };
    out.state = sys
        .dof_names
        .iter()
        .cloned()
        .zip(st.z.iter().copied())
        .collect();
    let analysis = match rs::modes(&sys, &settings.critical.eigen) {
        Ok(a) => a,
        Err(error) => {
            out.status = EigenStatus::EigenFailed {
                speed_mps: speed,
                error,
            };
            return Ok(out);
        }
    };
    out.eigen_solver = Some(analysis.solver);
    let fmin = settings.critical.min_frequency_hz;
    out.max_oscillatory_real_part = analysis
        .modes
        .iter()
        .filter(|m| m.frequency_hz > fmin)
        .map(|m| m.eigenvalue.re)
        .reduce(f64::max);
    let scale = analysis
        .eigenvalues
        .iter()
        .map(|z| z.norm())
        .fold(1.0f64, f64::max);
    out.modes = analysis
        .modes
        .iter()
        .map(|m| {
            let kind = if m.eigenvalue.norm() <= ZERO_EIGENVALUE_RATIO * scale {
                ModeKind::Zero
            } else if m.frequency_hz > fmin {
                ModeKind::Oscillatory
            } else {
                ModeKind::Real
            };
            (m, kind)
        })
        .map(|(m, kind)| EigenEntry {
            kind,
            re: m.eigenvalue.re,
            im: m.eigenvalue.im,
            frequency_hz: m.frequency_hz,
            damping_ratio: (kind != ModeKind::Zero).then_some(m.damping_ratio),
            dominant: dominant(&m.shape, settings.dominant_threshold),
            residual: m.residual,
        })
        .collect();
    Ok(out)
}

impl crate::setup::Assembly {
    /// The modes of this model at `speed` (m/s) about `eq`, the contact linearised by its local
    /// gradients, default settings ([`eigen_at`]).
    pub fn eigen(&self, eq: Equilibrium, speed: f64) -> Result<EigenResult, LinearError> {
        eigen_at(
            self.model.as_ref(),
            &LinearContact::local(&self.contact),
            eq,
            speed,
            &LinearSettings::default(),
        )
    }
}
