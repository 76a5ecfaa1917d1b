//! Nonlinear critical speed by ramp-down simulation (a second estimate beside the linear,
//! eigenvalue critical speed): the model runs on tangent track from a speed above the critical
//! speed with its leading wheelset displaced laterally (a hunting state develops or persists),
//! and decelerates slowly; the nonlinear critical speed is the speed at which the hunting
//! oscillation dies out — the lowest speed at which a limit cycle exists, which for a nonlinear
//! contact (flange, saturation) is usually below the linear critical speed.
//!
//! Integration by Rodas3 on the exact Jacobians; the speed and deceleration enter the model as
//! inputs. The leading wheelset's lateral displacement `y(t)` is sampled every 2 ms and cut into
//! windows of **two periods** of the oscillation: a window ends at every second upward zero
//! crossing of `y` (hunting on tangent track oscillates about the centred state), or after
//! [`RampDown::max_window_s`] without two crossings (an oscillation that has died out or never
//! started). The amplitude of a window is its half peak-to-peak; the envelope is the amplitude
//! against the speed at the window's middle. The nonlinear critical speed is the speed between
//! the last window at or above the threshold and the next one; hunting that dies out within the
//! first two seconds is the initial transient, not a limit cycle.

use railcurve_runtime::integrate::{
    rosenbrock, AdaptiveSettings, IntegrateError, IntegrationStatistics, IntegrationStatus,
    ModelOde, Output,
};
use railcurve_runtime::{DofKind, InputSlot, Model};
use serde::Serialize;

/// Settings of the ramp-down.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RampDown {
    /// Starting speed, m/s.
    pub v_start: f64,
    /// Final speed, m/s.
    pub v_end: f64,
    /// Deceleration, m/s² (> 0).
    pub deceleration: f64,
    /// Initial lateral displacement of the leading wheelset, m.
    pub initial_y: f64,
    /// Amplitude below which the motion counts as settled, m.
    pub threshold: f64,
    /// Longest envelope window when the displacement does not cross zero twice, s.
    pub max_window_s: f64,
}

impl Default for RampDown {
    fn default() -> Self {
        Self {
            v_start: 80.0,
            v_end: 5.0,
            deceleration: 0.5,
            initial_y: 5e-3,
            threshold: 0.2e-3,
            max_window_s: 1.0,
        }
    }
}

impl RampDown {
    /// The ramp-down that brackets a linear analysis's result: from 1.2 × the linear critical
    /// speed (or `v_max` when none was found; never above `v_max`) down to `v_min` (or a fifth
    /// of the start speed, if higher), at `deceleration` (m/s²).
    pub fn around_linear(linear: Option<f64>, v_min: f64, v_max: f64, deceleration: f64) -> Self {
        let v_start = linear.map_or(v_max, |v| (1.2 * v).min(v_max));
        Self {
            v_start,
            v_end: v_min.max(0.2 * v_start),
            deceleration,
            ..Self::default()
        }
    }
}

/// Bad input to a ramp-down (solver outcomes are a [`RampDownStatus`] instead).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HuntingError {
    /// The settings are inconsistent.
    #[error("ramp-down needs v_start > v_end > 0 and a positive deceleration, threshold and window (got v_start = {v_start}, v_end = {v_end}, deceleration = {deceleration}, threshold = {threshold}, window = {window})")]
    Settings {
        /// Start speed, m/s.
        v_start: f64,
        /// End speed, m/s.
        v_end: f64,
        /// Deceleration, m/s².
        deceleration: f64,
        /// Threshold, m.
        threshold: f64,
        /// Longest window, s.
        window: f64,
    },
    /// The model has no wheelset with a lateral DOF to displace and watch.
    #[error("model `{0}` has no wheelset with a lateral DOF: the ramp-down watches the leading wheelset's lateral motion")]
    NoWheelset(String),
    /// The integrator rejected its input.
    #[error(transparent)]
    Integrate(#[from] IntegrateError),
}

/// How a ramp-down ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum RampDownStatus {
    /// The hunting died out: the nonlinear critical speed was found.
    Found,
    /// No hunting beyond the initial transient: the start speed is below the nonlinear
    /// critical speed (start higher).
    NoHuntingAtStart,
    /// Hunting persisted to the end speed (end lower).
    HuntingToTheEnd,
    /// The integration stopped early.
    IntegrationFailed {
        /// How it stopped.
        status: IntegrationStatus,
    },
}

impl std::fmt::Display for RampDownStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RampDownStatus::Found => write!(f, "found"),
            RampDownStatus::NoHuntingAtStart => {
                write!(f, "no hunting at the start speed (start higher)")
            }
            RampDownStatus::HuntingToTheEnd => {
                write!(f, "hunting persisted to the end speed (end lower)")
            }
            RampDownStatus::IntegrationFailed { status } => write!(f, "integration {status}"),
        }
    }
}

/// One envelope window.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EnvelopePoint {
    /// Time at the window's middle, s.
    pub time_s: f64,
    /// Speed at the window's middle, m/s.
    pub speed_mps: f64,
    /// Half peak-to-peak lateral displacement of the leading wheelset over the window, m.
    pub amplitude_m: f64,
    /// Window length, s.
    pub window_s: f64,
}

/// Result of a ramp-down.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RampDownResult {
    /// Outcome.
    pub status: RampDownStatus,
    /// Nonlinear critical speed, m/s (the speed at which the amplitude fell below the threshold
    /// for good), when found.
    pub critical_speed_mps: Option<f64>,
    /// Largest amplitude seen, m.
    pub max_amplitude_m: f64,
    /// The envelope, window by window.
    pub envelope: Vec<EnvelopePoint>,
    /// Work of the integration.
    pub statistics: IntegrationStatistics,
}

/// Sampling interval of the watched displacement, s.
const SAMPLE_DT: f64 = 2e-3;
/// Oscillation that ends within this time is the initial transient, s.
const TRANSIENT_S: f64 = 2.0;

/// Cut `(t, v, y)` samples into windows of two periods (module docs).
fn envelope(samples: &[(f64, f64, f64)], max_window: f64) -> Vec<EnvelopePoint> {
    let mut out = Vec::new();
    let mut start = 0usize;
    let mut crossings = 0;
    for k in 1..samples.len() {
        let (t, _, y) = samples[k];
        if samples[k - 1].2 < 0.0 && y >= 0.0 {
            crossings += 1;
        }
        let last = k + 1 == samples.len();
        if crossings >= 2 || t - samples[start].0 >= max_window || last {
            let w = &samples[start..=k];
            let (lo, hi) = w
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), s| {
                    (a.min(s.2), b.max(s.2))
                });
            let mid = w[w.len() / 2];
            out.push(EnvelopePoint {
                time_s: mid.0,
                speed_mps: mid.1,
                amplitude_m: 0.5 * (hi - lo),
                window_s: t - samples[start].0,
            });
            start = k;
            crossings = 0;
        }
    }
    out
}

/// Run a ramp-down on tangent track.
pub fn ramp_down(model: &dyn Model, r: &RampDown) -> Result<RampDownResult, HuntingError> {
    let ok = |x: f64| x.is_finite() && x > 0.0;
    if !(r.v_start.is_finite()
        && r.v_start > r.v_end
        && ok(r.v_end)
        && ok(r.deceleration)
        && ok(r.threshold)
        && ok(r.max_window_s)
        && r.initial_y.is_finite())
    {
        return Err(HuntingError::Settings {
            v_start: r.v_start,
            v_end: r.v_end,
            deceleration: r.deceleration,
            threshold: r.threshold,
            window: r.max_window_s,
        });
    }
    let info = model.info().clone();
    let n = info.n_dof();
    let x = model.body_positions();
    let lead = (0..info.bodies.len())
        .filter(|&b| info.bodies[b].wheelset)
        .max_by(|a, b| x[*a].total_cmp(&x[*b]));
    let iy = lead
        .and_then(|lead| {
            info.dofs
                .iter()
                .position(|d| d.body == lead && d.kind == DofKind::Lateral)
        })
        .ok_or_else(|| HuntingError::NoWheelset(info.name.clone()))?;
    let slots = info.inputs.clone();
    let (v0, dec) = (r.v_start, r.deceleration);
    let fill = move |t: f64, u: &mut [f64]| {
        for (k, s) in slots.iter().enumerate() {
            u[k] = match s {
                InputSlot::Speed => (v0 - dec * t).max(1e-3),
                InputSlot::Acceleration => -dec,
                _ => 0.0,
            };
        }
        Ok(())
    };
    let mut ode = ModelOde::new(model, fill);
    let mut x0 = vec![0.0; 2 * n];
    x0[iy] = r.initial_y;
    let t_end = (r.v_start - r.v_end) / r.deceleration;
    let times: Vec<f64> = (0..)
        .map(|k| k as f64 * SAMPLE_DT)
        .take_while(|t| *t <= t_end)
        .collect();
    let settings = AdaptiveSettings {
        rtol: 1e-5,
        atol: 1e-9,
        max_step: Some(5e-3),
        ..AdaptiveSettings::default()
    };
    let sol = rosenbrock(&mut ode, 0.0, t_end, &x0, &settings, &Output::Times(times))?;
    let ys: Vec<(f64, f64, f64)> = sol
        .t
        .iter()
        .zip(&sol.x)
        .map(|(t, x)| (*t, r.v_start - r.deceleration * t, x[iy]))
        .collect();
    let envelope = envelope(&ys, r.max_window_s);
    let max_amplitude_m = envelope.iter().map(|e| e.amplitude_m).fold(0.0, f64::max);
    let (status, critical_speed_mps) = if !sol.status.is_completed() {
        (
            RampDownStatus::IntegrationFailed {
                status: sol.status.clone(),
            },
            None,
        )
    } else {
        // The first window after which every window stays below the threshold.
        match envelope.iter().rposition(|e| e.amplitude_m >= r.threshold) {
            None => (RampDownStatus::NoHuntingAtStart, None),
            Some(k) if envelope[k].time_s + 0.5 * envelope[k].window_s < TRANSIENT_S => {
                (RampDownStatus::NoHuntingAtStart, None)
            }
            Some(k) if k + 1 >= envelope.len() => (RampDownStatus::HuntingToTheEnd, None),
            Some(k) => (
                RampDownStatus::Found,
                Some(0.5 * (envelope[k].speed_mps + envelope[k + 1].speed_mps)),
            ),
        }
    };
    Ok(RampDownResult {
        status,
        critical_speed_mps,
        max_amplitude_m,
        envelope,
        statistics: sol.statistics,
    })
}

#[cfg(test)]
mod tests {
    use super::envelope;

    /// A sine of frequency 3 Hz and amplitude 2 mm gives windows of two periods (2/3 s) and
    /// amplitude 2 mm; a signal that stops crossing zero is cut after the longest window
    /// (here 1 s).
    #[test]
    fn envelope_windows_span_two_periods() {
        let f = 3.0;
        let s: Vec<(f64, f64, f64)> = (0..3000)
            .map(|k| {
                let t = k as f64 * 1e-3;
                let y = if t < 2.0 {
                    2e-3 * (2.0 * std::f64::consts::PI * f * t + 0.3).sin()
                } else {
                    1e-4
                };
                (t, 10.0, y)
            })
            .collect();
        let e = envelope(&s, 1.0);
        let full: Vec<_> = e
            .iter()
            .filter(|p| p.time_s > 0.7 && p.time_s < 1.6)
            .collect();
        assert!(!full.is_empty());
        for p in full {
            assert!((p.window_s - 2.0 / f).abs() < 2e-3, "{p:?}");
            assert!((p.amplitude_m - 2e-3).abs() < 1e-5, "{p:?}");
        }
        let tail = e.last().unwrap();
        assert!(
            tail.window_s <= 0.4 + 1e-9 && tail.amplitude_m < 1e-9,
            "{tail:?}"
        );
    }
}
