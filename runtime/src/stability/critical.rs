//! Critical (hunting) speed: the lowest speed at which an oscillatory mode becomes unstable.
//!
//! # Method
//!
//! 1. **Scan.** From `v_min` upwards the state matrix `A(V)` is built from the user's closure
//!    and its eigenvalues computed (eigenvalues only: module `hqr`). The stability indicator
//!    is `g(V) = max Re λ` over the oscillatory modes, i.e. those with damped frequency
//!    `Im λ / 2π > min_frequency_hz`. Real eigenvalues — rigid-body and cyclic-coordinate zeros,
//!    aperiodic creep modes — and the tiny imaginary parts into which a defective zero
//!    eigenvalue splits in floating point are thereby ignored. `g(V) = −∞` if no mode is
//!    oscillatory. Steps are at most `h_max = (v_max − v_min)/(scan_points − 1)`. With
//!    `adaptive_scan` (the default) they are shortened ahead of predicted crossings: each
//!    oscillatory eigenvalue is matched to the nearest one at the previous speed; for every
//!    mode whose real part rises the next step is at most 1.1 × the distance to its linearly
//!    extrapolated zero, and for every other one at most twice the distance over which the
//!    eigenvalue, moving at its last rate `|Δλ/ΔV|`, could reach the imaginary axis (lightly
//!    damped modes whose frequency changes quickly can cross and re-stabilise within a few
//!    m/s: the FSR trucks of `study chapter4` have such 0.5 Hz bands, 3 m/s wide); no step is
//!    shorter than `h_max/8`; the first step is `first_step · h_max` (default `h_max/4`),
//!    and steps grow by at most 2× per point; a mode without a close predecessor stops the
//!    step from growing. Without `adaptive_scan` the scan visits exactly `scan_points` equally
//!    spaced speeds.
//! 2. **Bracket.** The first scan interval `[V_a, V_b]` with `g(V_a) < 0 ≤ g(V_b)` brackets the
//!    lowest crossing resolved by the scan. A mode that becomes unstable and re-stabilises
//!    between two scan speeds without its damping falling at the earlier ones is not seen:
//!    raise `scan_points` if modes interact strongly. What the adaptive scan detects, then:
//!    every crossing whose band (the speeds at which the mode is unstable) contains a scan
//!    speed; from the second step on, a band that the matched eigenvalues approach at their
//!    last rate is met by a step shortened to its predicted edge; a band lying
//!    wholly inside the first step `[v_min, v_min + first_step · h_max]`, where no trend is
//!    known yet, or opening and closing within one later step without the mode's damping
//!    falling at the speeds before it, is missed.
//!
//!    The first step trades speed for detection. A first step of `h_max/2` saves the trucks of
//!    the stability suite two of their eleven spectra (about 15 % of a search), but on the FSR
//!    II truck's 0.5 Hz band of `tests/stability.rs` (3.4 m/s wide, near 12–15 m/s) it missed
//!    the band on 20 of 40 scan ranges (`v_min` 1…10 m/s × `v_max` 100, 120, 150, 200 m/s)
//!    against 10 of 40 at `h_max/4` (`tests/stability.rs::experiment_first_step_against_a_narrow_band`,
//!    ignored, prints the table), so the default stays `h_max/4`; neither is a guarantee:
//!    raise `scan_points` where narrow bands are expected.
//! 3. **Track.** Each oscillatory mode that is unstable at `V_b` is followed back to `V_a` by
//!    continuity: among the (at most four) eigenvalues at `V_a` nearest it, the one maximising
//!    `MAC(φ_ref, φ) − |λ − λ_pred| / (|λ| + |λ_pred|)` is taken, with `φ` the position part of
//!    the eigenvector, `MAC = |φ_refᴴ φ|² / (‖φ_ref‖² ‖φ‖²)` (modal assurance criterion) and
//!    `λ_pred` interpolated linearly in `V` from the two nearest tracked points. A candidate's
//!    shape is computed only if its bound `1 − |λ − λ_pred| / (|λ| + |λ_pred|)` (the MAC is at
//!    most 1) exceeds the best value found so far, which leaves the pick unchanged.
//! 4. **Refine.** For every such mode that is stable at `V_a`, Brent's method (Brent 1973, ch. 4:
//!    inverse quadratic interpolation safeguarded by bisection) solves `Re λ_tracked(V) = 0` to
//!    `speed_tol`. At each Brent speed the tracked eigenpair is obtained without any Schur
//!    form: Newton's method on the quadratic eigenproblem `(λ²M − λ∂f/∂q̇ − ∂f/∂q)φ = 0`
//!    (size `n`, not `2n`) from `(λ_pred, φ_ref)`; it is accepted if its
//!    relative residual is ≤ 1e-10 and `MAC(φ_ref, φ) ≥ 0.9`, otherwise the full spectrum is
//!    computed and the mode picked as in step 3 (counted in
//!    [`StabilityStatistics::tracking_fallbacks`]). The lowest root is the critical speed. If
//!    tracking fails to find a mode that is stable at `V_a`, Brent is applied to the continuous
//!    function `g` itself.
//!
//! The report gives the critical speed, the frequency and shape of the crossing mode, the highest
//! speed known to be stable (`stable_up_to_mps`: the lower end of the final Brent bracket, or
//! `v_max` if no crossing was found) and the scan itself.

use super::krylov::{SpectrumMethod, SpectrumWindow};
use super::modes::{
    describe_shape, eigenvector, mac, refine_quadratic, spectrum, EigenSettings, EigenSolver,
    ModeComponent,
};
use super::tracking::{similarity, ModeTrack};
use super::{LinearSystem, StabilityError};
use nalgebra::{Complex, DVector};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Largest `scan_points` of a critical-speed search (each point is an equilibrium, a
/// linearisation and an eigen analysis; 10,000 of them take seconds to minutes).
pub const MAX_SCAN_POINTS: usize = 10_000;

/// Settings of [`critical_speed`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CriticalSpeedSettings {
    /// Sets the largest scan step, `(v_max − v_min) / (scan_points − 1)` (at least 2). With
    /// `adaptive_scan = false` the scan visits exactly these equally spaced speeds. Default `11`.
    pub scan_points: usize,
    /// Shorten scan steps ahead of predicted crossings (see the module docs). Default `true`.
    pub adaptive_scan: bool,
    /// The adaptive scan's first step as a fraction of the largest step, in (0, 1]. Larger is
    /// faster and misses more narrow instability bands at low speed (module docs). Default
    /// `0.25`.
    pub first_step: f64,
    /// Modes with damped frequency at or below this are not oscillatory, Hz. Default `1e-3`
    /// (hunting of rail vehicles lies between about 0.5 and 20 Hz).
    pub min_frequency_hz: f64,
    /// Absolute tolerance of the critical speed, m/s. Default `1e-9`.
    pub speed_tol: f64,
    /// Maximum Brent iterations per crossing. Default `200`.
    pub max_brent_iterations: usize,
    /// Eigenvalue settings.
    pub eigen: EigenSettings,
    /// How the spectrum at each scan speed is computed: all eigenvalues of the dense state
    /// matrix (the default), or those in a window by shift-and-invert Krylov–Schur on the
    /// sparse pencil ([`super::krylov`], opt-in, for many-axle models; its window is named in
    /// [`CriticalSpeedReport::spectrum_window`]).
    pub spectrum: SpectrumMethod,
}

impl Default for CriticalSpeedSettings {
    fn default() -> Self {
        Self {
            scan_points: 11,
            adaptive_scan: true,
            first_step: 0.25,
            min_frequency_hz: 1e-3,
            speed_tol: 1e-9,
            max_brent_iterations: 200,
            eigen: EigenSettings::default(),
            spectrum: SpectrumMethod::Dense,
        }
    }
}

/// One scan speed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScanPoint {
    /// Speed, m/s.
    pub speed_mps: f64,
    /// Largest real part over the oscillatory modes, 1/s (`None` if no mode is oscillatory).
    pub max_real_part: Option<f64>,
    /// Damped frequency of that mode, Hz.
    pub frequency_hz: Option<f64>,
    /// Damping ratio of that mode.
    pub damping_ratio: Option<f64>,
}

/// Outcome of [`critical_speed`]. `E` is the error type of the caller's system closure (so that
/// a caller's failure — an equilibrium that could not be solved, say — comes back as itself).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum CriticalSpeedStatus<E = StabilityError> {
    /// A crossing was found and refined.
    Found,
    /// All oscillatory modes are stable at every scan speed.
    StableThroughout,
    /// An oscillatory mode is already unstable at `v_min`.
    UnstableAtMinimum,
    /// The caller's closure failed at this speed.
    SystemFailed {
        /// Speed, m/s.
        speed_mps: f64,
        /// The closure's error.
        error: E,
    },
    /// The state matrix of the closure's system could not be formed at this speed.
    StateMatrixFailed {
        /// Speed, m/s.
        speed_mps: f64,
        /// Why.
        #[serde(serialize_with = "crate::serialize_display")]
        error: StabilityError,
    },
    /// The eigenvalue iteration did not converge at this speed.
    EigenFailed {
        /// Speed, m/s.
        speed_mps: f64,
    },
    /// Brent's method did not reach `speed_tol` in `max_brent_iterations`.
    NoConvergence {
        /// Best estimate, m/s.
        speed_mps: f64,
    },
    /// No oscillatory mode was left to track at this speed.
    TrackingLost {
        /// Speed, m/s.
        speed_mps: f64,
    },
}

impl<E> CriticalSpeedStatus<E> {
    /// `true` for the outcomes that are results (`Found`, `StableThroughout`,
    /// `UnstableAtMinimum`), `false` for failures.
    pub fn is_result(&self) -> bool {
        matches!(
            self,
            Self::Found | Self::StableThroughout | Self::UnstableAtMinimum
        )
    }

    /// The same status with the closure's error mapped by `f`, which may instead give up with
    /// an error of its own (a caller whose closure error mixes bad input, to be returned as an
    /// error, with solver outcomes, to be kept in the status).
    pub fn try_map_error<F, E2, X>(self, f: F) -> Result<CriticalSpeedStatus<E2>, X>
    where
        F: FnOnce(E) -> Result<E2, X>,
    {
        Ok(match self {
            Self::Found => CriticalSpeedStatus::Found,
            Self::StableThroughout => CriticalSpeedStatus::StableThroughout,
            Self::UnstableAtMinimum => CriticalSpeedStatus::UnstableAtMinimum,
            Self::SystemFailed { speed_mps, error } => CriticalSpeedStatus::SystemFailed {
                speed_mps,
                error: f(error)?,
            },
            Self::StateMatrixFailed { speed_mps, error } => {
                CriticalSpeedStatus::StateMatrixFailed { speed_mps, error }
            }
            Self::EigenFailed { speed_mps } => CriticalSpeedStatus::EigenFailed { speed_mps },
            Self::NoConvergence { speed_mps } => CriticalSpeedStatus::NoConvergence { speed_mps },
            Self::TrackingLost { speed_mps } => CriticalSpeedStatus::TrackingLost { speed_mps },
        })
    }
}

/// Work done by [`critical_speed`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct StabilityStatistics {
    /// Calls of the system closure.
    pub system_evals: usize,
    /// Eigenvalue computations.
    pub eigen_solves: usize,
    /// Of those, the spectra the fast QR did not converge on, computed by a fallback instead
    /// ([`EigenSolver::NormwiseQr`] or [`EigenSolver::DenseSchur`]).
    pub eigen_fallbacks: usize,
    /// Eigenvectors computed (inverse iterations).
    pub eigenvectors: usize,
    /// Brent iterations (all crossings).
    pub brent_iterations: usize,
    /// Brent iterations at which the refined eigenpair did not match the tracked mode, so the
    /// full spectrum was computed instead.
    pub tracking_fallbacks: usize,
    /// Of the eigenvalue computations, the windowed ones ([`SpectrumMethod::ShiftInvert`]).
    pub windowed_spectra: usize,
    /// Windowed computations whose window could not be covered, so that the dense spectrum was
    /// computed instead.
    pub window_fallbacks: usize,
}

/// Result of [`critical_speed`].
#[derive(Debug, Clone, PartialEq)]
pub struct CriticalSpeedReport<E = StabilityError> {
    /// Outcome.
    pub status: CriticalSpeedStatus<E>,
    /// Lowest speed at which an oscillatory mode has `Re λ = 0`, m/s.
    pub critical_speed_mps: Option<f64>,
    /// Damped frequency of the crossing mode at the critical speed, Hz.
    pub frequency_hz: Option<f64>,
    /// Shape of the crossing mode (sorted by magnitude, relative to the largest).
    pub mode_shape: Vec<ModeComponent>,
    /// Highest speed known to be stable, m/s.
    pub stable_up_to_mps: Option<f64>,
    /// The coarse scan.
    pub scan: Vec<ScanPoint>,
    /// Work counters.
    pub statistics: StabilityStatistics,
    /// With [`SpectrumMethod::ShiftInvert`], the part of the complex plane searched at every
    /// windowed scan speed (the least left edge reached by all of them; `None` for the dense
    /// spectrum or if no windowed spectrum answered): eigenvalues outside it were not seen.
    pub spectrum_window: Option<SpectrumWindow>,
}

/// An oscillatory eigenpair: eigenvalue and unit position part `phi` of the eigenvector.
#[derive(Debug, Clone)]
struct Osc {
    lambda: Complex<f64>,
    phi: DVector<Complex<f64>>,
}

/// One scanned speed: the linear system and its oscillatory eigenvalues.
struct Sample {
    v: f64,
    sys: LinearSystem,
    osc: Vec<Complex<f64>>,
}

impl Sample {
    fn top(&self) -> Option<Complex<f64>> {
        self.osc
            .iter()
            .copied()
            .max_by(|a, b| a.re.total_cmp(&b.re))
    }
}

/// Accept a refined eigenpair as the tracked mode if its shape has at least this MAC with the
/// reference shape (otherwise the full spectrum is computed and the mode picked from it).
const TRACK_MAC: f64 = 0.9;
/// ... and its relative residual is at most this.
const TRACK_RESIDUAL: f64 = 1e-10;
/// Newton steps per refined eigenpair.
const REFINE_STEPS: usize = 8;
/// Eigenvectors computed at a fallback spectrum (the candidates nearest the prediction).
const FALLBACK_CANDIDATES: usize = 4;

struct Analyser<'s, F> {
    build: F,
    settings: &'s CriticalSpeedSettings,
    stats: StabilityStatistics,
    names: Arc<[String]>,
    /// The last windowed spectrum's rightmost oscillatory real part, and the window searched by
    /// all windowed spectra.
    hint: Option<f64>,
    window: Option<SpectrumWindow>,
}

impl<F, E> Analyser<'_, F>
where
    F: FnMut(f64) -> Result<LinearSystem, E>,
{
    fn wmin(&self) -> f64 {
        2.0 * std::f64::consts::PI * self.settings.min_frequency_hz
    }

    /// The linear system at speed `v`.
    fn system(&mut self, v: f64) -> Result<LinearSystem, CriticalSpeedStatus<E>> {
        self.stats.system_evals += 1;
        let sys = (self.build)(v).map_err(|error| CriticalSpeedStatus::SystemFailed {
            speed_mps: v,
            error,
        })?;
        if self.names.len() != sys.n_dof() {
            self.names = sys.dof_names.clone();
        }
        Ok(sys)
    }

    /// Oscillatory eigenvalues (`Im λ > 2π f_min`) of `sys` (Schur form of its state matrix).
    fn spectrum(&mut self, v: f64, sys: LinearSystem) -> Result<Sample, CriticalSpeedStatus<E>> {
        if let SpectrumMethod::ShiftInvert(k) = &self.settings.spectrum {
            let wmin = self.wmin();
            let w = super::krylov::rightmost(&sys, k, self.settings.min_frequency_hz, self.hint);
            if let Ok(super::krylov::WindowedSpectrum {
                eigenvalues,
                window: Some(window),
                ..
            }) = w
            {
                let osc: Vec<_> = eigenvalues.into_iter().filter(|z| z.im > wmin).collect();
                self.hint = osc.iter().map(|z| z.re).reduce(f64::max);
                self.window = Some(match self.window {
                    Some(w) => SpectrumWindow {
                        real_from: w.real_from.max(window.real_from),
                        ..window
                    },
                    None => window,
                });
                self.stats.eigen_solves += 1;
                self.stats.windowed_spectra += 1;
                return Ok(Sample { v, sys, osc });
            }
            self.stats.window_fallbacks += 1;
        }
        let a = sys
            .state_matrix()
            .map_err(|error| CriticalSpeedStatus::StateMatrixFailed {
                speed_mps: v,
                error,
            })?;
        self.stats.eigen_solves += 1;
        let sp = spectrum(&a, &self.settings.eigen)
            .map_err(|_| CriticalSpeedStatus::EigenFailed { speed_mps: v })?;
        if sp.solver != EigenSolver::FastQr {
            self.stats.eigen_fallbacks += 1;
        }
        let eig = sp.eigenvalues;
        let wmin = self.wmin();
        let osc: Vec<Complex<f64>> = eig.into_iter().filter(|z| z.im > wmin).collect();
        if matches!(self.settings.spectrum, SpectrumMethod::ShiftInvert(_)) {
            // A dense spectrum in place of a window: the next window starts from its top.
            self.hint = osc.iter().map(|z| z.re).reduce(f64::max);
        }
        Ok(Sample { v, sys, osc })
    }

    /// System and oscillatory eigenvalues at speed `v`.
    fn sample(&mut self, v: f64) -> Result<Sample, CriticalSpeedStatus<E>> {
        let sys = self.system(v)?;
        self.spectrum(v, sys)
    }

    /// Mode shape of the eigenvalue `lambda` (from the Schur form) of `sample`: Newton on the
    /// quadratic problem from `lambda`; inverse iteration on the state matrix if Newton drifts
    /// to another eigenvalue.
    fn vector(&mut self, sample: &Sample, lambda: Complex<f64>) -> Osc {
        self.stats.eigenvectors += 1;
        let none = DVector::zeros(0);
        if let Some(r) = refine_quadratic(&sample.sys, lambda, &none, REFINE_STEPS) {
            if r.residual <= TRACK_RESIDUAL && (r.lambda - lambda).norm() <= 1e-6 * lambda.norm() {
                return Osc { lambda, phi: r.phi };
            }
        }
        let n = sample.sys.n_dof();
        let phi = match sample.sys.state_matrix() {
            Ok(a) => eigenvector(&a, lambda, self.settings.eigen.inverse_iterations)
                .0
                .rows(0, n)
                .into_owned(),
            Err(_) => DVector::zeros(n),
        };
        let norm = phi.norm();
        let phi = if norm > 0.0 { phi.unscale(norm) } else { phi };
        Osc { lambda, phi }
    }

    /// The member of `sample`'s spectrum continuing the tracked mode: of the candidates
    /// nearest `predicted`, the most similar one ([`super::tracking::similarity`]). A
    /// candidate's shape is computed only if it could beat the best so far: the similarity is
    /// at most `1 − |λ − λ_pred| / (|λ| + |λ_pred|)` (a MAC is at most 1), so a candidate whose
    /// bound does not exceed the best similarity found cannot be picked (the pick is the one of
    /// comparing all of them, ties to the nearer candidate included).
    fn pick_from(
        &mut self,
        sample: &Sample,
        reference: &Osc,
        predicted: Complex<f64>,
    ) -> Option<Osc> {
        let mut cand = sample.osc.clone();
        cand.sort_by(|a, b| (a - predicted).norm().total_cmp(&(b - predicted).norm()));
        cand.truncate(FALLBACK_CANDIDATES);
        let mut best: Option<(f64, Osc)> = None;
        for lambda in cand {
            if let Some((s, _)) = &best {
                if similarity_bound(predicted, lambda) <= *s {
                    continue;
                }
            }
            let o = self.vector(sample, lambda);
            let s = similarity(&reference.phi, predicted, o.lambda, &o.phi);
            // As `best_match`: a later candidate replaces the best unless that is at least as
            // similar.
            if best.as_ref().is_none_or(|(b, _)| {
                matches!(b.partial_cmp(&s), None | Some(std::cmp::Ordering::Less))
            }) {
                best = Some((s, o));
            }
        }
        best.map(|(_, o)| o)
    }

    /// The tracked mode at speed `v`: the eigenpair refined from the prediction by Newton on
    /// the quadratic problem (no Schur form) if its shape matches the reference, else picked
    /// from the full spectrum.
    fn track_at(
        &mut self,
        v: f64,
        reference: &Osc,
        predicted: Complex<f64>,
    ) -> Result<Osc, CriticalSpeedStatus<E>> {
        let sys = self.system(v)?;
        self.stats.eigenvectors += 1;
        if let Some(r) = refine_quadratic(&sys, predicted, &reference.phi, REFINE_STEPS) {
            let o = Osc {
                lambda: r.lambda,
                phi: r.phi,
            };
            if r.residual <= TRACK_RESIDUAL
                && o.lambda.im > self.wmin()
                && mac(&reference.phi, &o.phi) >= TRACK_MAC
            {
                return Ok(o);
            }
        }
        self.stats.tracking_fallbacks += 1;
        let sample = self.spectrum(v, sys)?;
        self.pick_from(&sample, reference, predicted)
            .ok_or(CriticalSpeedStatus::TrackingLost { speed_mps: v })
    }
}

/// An upper bound of [`similarity`] for the eigenvalue `lambda` against the prediction
/// `predicted`, whatever the shapes (the MAC term at most 1, with a margin for its rounding).
fn similarity_bound(predicted: Complex<f64>, lambda: Complex<f64>) -> f64 {
    1.0 + 1e-12
        - (lambda - predicted).norm() / (lambda.norm() + predicted.norm()).max(f64::MIN_POSITIVE)
}

/// The next scan step after `cur` (previous sample `prev`), adaptive variant: at most twice the
/// last step `h` and at most `h_max`; for every stable oscillatory mode, matched to the nearest
/// eigenvalue at `prev`,
/// * whose real part rises, at most 1.1 × the distance to its linearly extrapolated crossing;
/// * otherwise, at most twice the distance over which the eigenvalue, moving at its last rate
///   `|Δλ/ΔV|` in the complex plane, could reach the imaginary axis (its motion may turn
///   towards the axis: a lightly damped mode whose frequency changes quickly can cross and
///   re-stabilise within a few m/s);
///
/// and never below `h_min`. A mode without a close predecessor keeps the step from growing.
fn adaptive_step(prev: &Sample, cur: &Sample, h: f64, h_min: f64, h_max: f64) -> f64 {
    let mut next = (2.0 * h).min(h_max);
    let dv = cur.v - prev.v;
    for &mu in &cur.osc {
        // Nearest by squared distance (the same order as the distance, without a `hypot` per
        // comparison).
        let nearest = prev
            .osc
            .iter()
            .copied()
            .min_by(|a, b| (a - mu).norm_sqr().total_cmp(&(b - mu).norm_sqr()));
        match nearest {
            Some(l) if (l - mu).norm() <= 0.5 * mu.norm() => {
                if mu.re >= 0.0 {
                    continue;
                }
                let slope = (mu.re - l.re) / dv;
                let rate = (mu - l).norm() / dv;
                if slope > 0.0 {
                    next = next.min(1.1 * -mu.re / slope);
                } else if rate > 0.0 {
                    next = next.min(2.0 * -mu.re / rate);
                }
            }
            // No close predecessor (e.g. a real pair that became complex): no trend yet.
            _ => next = next.min(h),
        }
    }
    next.max(h_min)
}

/// The reference shape and predicted eigenvalue of `track` at speed `v`.
fn reference(track: &ModeTrack, v: f64) -> (Osc, Complex<f64>) {
    let (p, predicted) = track.reference(v);
    (
        Osc {
            lambda: p.lambda,
            phi: p.phi.clone(),
        },
        predicted,
    )
}

/// Brent's root finder on `[a, b]` with `f(a)·f(b) ≤ 0` (Brent 1973, ch. 4, `zero`).
/// Returns `(root, other end of the final bracket, iterations)`.
fn brent<E>(
    mut f: impl FnMut(f64) -> Result<f64, E>,
    a0: f64,
    b0: f64,
    fa0: f64,
    fb0: f64,
    tol: f64,
    max_iter: usize,
) -> Result<Option<(f64, f64, usize)>, E> {
    let (mut a, mut b, mut fa, mut fb) = (a0, b0, fa0, fb0);
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for iter in 0..max_iter {
        if (fb > 0.0 && fc > 0.0) || (fb < 0.0 && fc < 0.0) {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol1 = 2.0 * f64::EPSILON * b.abs() + 0.5 * tol;
        let xm = 0.5 * (c - b);
        if xm.abs() <= tol1 || fb == 0.0 {
            return Ok(Some((b, c, iter)));
        }
        if e.abs() >= tol1 && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * xm * s;
                q = 1.0 - s;
            } else {
                let qq = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * xm * qq * (qq - r) - (b - a) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            }
            p = p.abs();
            let min1 = 3.0 * xm * q - (tol1 * q).abs();
            let min2 = (e * q).abs();
            if 2.0 * p < min1.min(min2) {
                e = d;
                d = p / q;
            } else {
                d = xm;
                e = d;
            }
        } else {
            d = xm;
            e = d;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol1 { d } else { tol1.copysign(xm) };
        fb = f(b)?;
    }
    Ok(None)
}

/// Lowest speed in `[v_min, v_max]` at which an oscillatory mode of `system_at(V)` becomes
/// unstable (see the module docs). Returns `Err` only for invalid settings or speed range.
pub fn critical_speed<F, E>(
    system_at: F,
    v_min: f64,
    v_max: f64,
    settings: &CriticalSpeedSettings,
) -> Result<CriticalSpeedReport<E>, StabilityError>
where
    F: FnMut(f64) -> Result<LinearSystem, E>,
{
    if !(v_min.is_finite() && v_max.is_finite() && v_min > 0.0 && v_max > v_min) {
        return Err(StabilityError::InvalidSetting {
            name: "v_max",
            value: v_max,
            reason: "need finite speeds with 0 < v_min < v_max",
        });
    }
    if !(2..=MAX_SCAN_POINTS).contains(&settings.scan_points) {
        return Err(StabilityError::InvalidSetting {
            name: "scan_points",
            value: settings.scan_points as f64,
            reason: "must be 2 to 10000 (each scan point is an eigen analysis)",
        });
    }
    for (name, value) in [
        ("min_frequency_hz", settings.min_frequency_hz),
        ("speed_tol", settings.speed_tol),
    ] {
        if !(value.is_finite() && value > 0.0) {
            return Err(StabilityError::InvalidSetting {
                name,
                value,
                reason: "must be positive and finite",
            });
        }
    }
    if !(settings.first_step > 0.0 && settings.first_step <= 1.0) {
        return Err(StabilityError::InvalidSetting {
            name: "first_step",
            value: settings.first_step,
            reason: "the first scan step is a fraction of the largest step, in (0, 1]",
        });
    }
    settings.eigen.validate()?;
    if let SpectrumMethod::ShiftInvert(k) = &settings.spectrum {
        k.validate()?;
    }

    let mut an = Analyser {
        build: system_at,
        settings,
        stats: StabilityStatistics::default(),
        names: Arc::from(Vec::new()),
        hint: None,
        window: None,
    };
    let mut report = CriticalSpeedReport {
        status: CriticalSpeedStatus::StableThroughout,
        critical_speed_mps: None,
        frequency_hz: None,
        mode_shape: Vec::new(),
        stable_up_to_mps: None,
        scan: Vec::new(),
        statistics: StabilityStatistics::default(),
        spectrum_window: None,
    };
    macro_rules! bail {
        ($status:expr) => {{
            report.status = $status;
            report.statistics = an.stats;
            report.spectrum_window = an.window;
            return Ok(report);
        }};
    }

    // 1–2. Scan and bracket.
    let np = settings.scan_points;
    let span = v_max - v_min;
    let h_max = span / (np - 1) as f64;
    let h_min = h_max / 8.0;
    let mut prev: Option<Sample> = None;
    let mut bracket = None;
    // The adaptive scan starts with a shorter step, so that the trends are known early.
    let h0 = if settings.adaptive_scan {
        settings.first_step * h_max
    } else {
        h_max
    };
    let (mut v, mut h, mut k) = (v_min, h0, 0usize);
    loop {
        let cur = match an.sample(v) {
            Ok(s) => s,
            Err(status) => bail!(status),
        };
        let top = cur.top();
        report.scan.push(ScanPoint {
            speed_mps: v,
            max_real_part: top.map(|z| z.re),
            frequency_hz: top.map(|z| z.im / (2.0 * std::f64::consts::PI)),
            damping_ratio: top.map(|z| -z.re / z.norm()),
        });
        if top.is_some_and(|z| z.re >= 0.0) {
            match prev {
                None => {
                    report.stable_up_to_mps = None;
                    bail!(CriticalSpeedStatus::UnstableAtMinimum);
                }
                Some(a) => {
                    bracket = Some((a, cur));
                    break;
                }
            }
        }
        if v >= v_max {
            break;
        }
        k += 1;
        let next = if settings.adaptive_scan {
            if let Some(p) = &prev {
                h = adaptive_step(p, &cur, h, h_min, h_max);
            }
            let next = v + h;
            // Do not leave a sliver before v_max.
            if next >= v_max - 0.25 * h_min {
                v_max
            } else {
                next
            }
        } else if k + 1 >= np {
            v_max
        } else {
            v_min + span * k as f64 / (np - 1) as f64
        };
        h = next - v;
        v = next;
        prev = Some(cur);
    }
    let Some((sa, sb)) = bracket else {
        report.stable_up_to_mps = Some(v_max);
        bail!(CriticalSpeedStatus::StableThroughout);
    };
    let (va, vb) = (sa.v, sb.v);

    // 3–4. Track each mode unstable at V_b back to V_a and refine its crossing.
    let mut best: Option<(f64, f64, Osc)> = None;
    let unstable: Vec<Complex<f64>> = sb.osc.iter().copied().filter(|z| z.re >= 0.0).collect();
    for mu in unstable {
        let ob = an.vector(&sb, mu);
        let Some(oa) = an.pick_from(&sa, &ob, ob.lambda) else {
            continue;
        };
        if oa.lambda.re >= 0.0 {
            continue;
        }
        let mut track = ModeTrack::new(va, oa.lambda, oa.phi.clone());
        track.push(vb, ob.lambda, ob.phi.clone());
        let result = brent(
            |v| {
                let (reference, predicted) = reference(&track, v);
                let o = an.track_at(v, &reference, predicted)?;
                let re = o.lambda.re;
                track.push(v, o.lambda, o.phi);
                an.stats.brent_iterations += 1;
                Ok::<f64, CriticalSpeedStatus<E>>(re)
            },
            va,
            vb,
            oa.lambda.re,
            ob.lambda.re,
            settings.speed_tol,
            settings.max_brent_iterations,
        );
        match result {
            Ok(Some((root, other, _))) => {
                let mode = track
                    .points()
                    .iter()
                    .min_by(|a, b| (a.speed - root).abs().total_cmp(&(b.speed - root).abs()))
                    .map_or_else(
                        || ob.clone(),
                        |p| Osc {
                            lambda: p.lambda,
                            phi: p.phi.clone(),
                        },
                    );
                let lower = match &best {
                    Some((r, _, _)) => root < *r,
                    None => true,
                };
                if lower {
                    best = Some((root, root.min(other), mode));
                }
            }
            // Evaluation failures end the analysis; a lost track or a stalled Brent iteration
            // falls back to refining the indicator g below.
            Err(status @ CriticalSpeedStatus::SystemFailed { .. })
            | Err(status @ CriticalSpeedStatus::StateMatrixFailed { .. })
            | Err(status @ CriticalSpeedStatus::EigenFailed { .. }) => bail!(status),
            Ok(None) | Err(_) => {}
        }
    }

    if best.is_none() {
        // Tracking found no mode stable at V_a: refine the continuous indicator g instead.
        let mut last: Option<Sample> = None;
        let ga = sa.top().map_or(f64::NEG_INFINITY, |z| z.re).max(-1e300);
        let gb = sb.top().map_or(0.0, |z| z.re);
        let result = brent(
            |v| {
                let s = an.sample(v)?;
                an.stats.brent_iterations += 1;
                let g = s.top().map_or(f64::NEG_INFINITY, |z| z.re).max(-1e300);
                last = Some(s);
                Ok::<f64, CriticalSpeedStatus<E>>(g)
            },
            va,
            vb,
            ga,
            gb,
            settings.speed_tol,
            settings.max_brent_iterations,
        );
        match result {
            Ok(Some((root, other, _))) => {
                let s = last.unwrap_or(sb);
                match s.top() {
                    Some(z) => {
                        let mode = an.vector(&s, z);
                        best = Some((root, root.min(other), mode));
                    }
                    None => bail!(CriticalSpeedStatus::TrackingLost { speed_mps: root }),
                }
            }
            Ok(None) => bail!(CriticalSpeedStatus::NoConvergence { speed_mps: vb }),
            Err(status) => bail!(status),
        }
    }

    if let Some((root, stable, mode)) = best {
        report.critical_speed_mps = Some(root);
        report.stable_up_to_mps = Some(stable);
        report.frequency_hz = Some(mode.lambda.im / (2.0 * std::f64::consts::PI));
        report.mode_shape = describe_shape(mode.phi, &an.names).1;
        report.status = CriticalSpeedStatus::Found;
    }
    report.statistics = an.stats;
    report.spectrum_window = an.window;
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bound that lets `pick_from` skip a candidate's shape is never below the similarity
    /// itself (random shapes and eigenvalues, complex and real, near and far), and it is
    /// attained, to its 1e-12 margin, by the reference shape itself.
    #[test]
    fn similarity_bound_bounds_similarity() {
        let mut rnd = crate::stability::tests::uniform(9);
        for case in 0..2000 {
            let n = 1 + case % 9;
            let mut shape = || {
                DVector::from_fn(n, |_, _| {
                    Complex::new(rnd(), if case % 3 == 0 { 0.0 } else { rnd() })
                })
            };
            let (a, b) = (shape(), shape());
            let scale = 10f64.powi((case % 7) as i32 - 3);
            let predicted = Complex::new(rnd(), rnd()) * scale;
            let lambda = predicted + Complex::new(rnd(), rnd()) * scale * (case % 5) as f64;
            let bound = similarity_bound(predicted, lambda);
            for phi in [&a, &b] {
                let s = similarity(&a, predicted, lambda, phi);
                assert!(
                    s <= bound,
                    "case {case}: similarity {s} above bound {bound}"
                );
            }
            let s = similarity(&a, predicted, lambda, &a);
            assert!(bound - s <= 2e-12, "case {case}: {s} vs {bound}");
        }
    }
}
