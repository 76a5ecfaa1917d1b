//! Pieces shared by the integrators: input checks, output recording, interpolation, error
//! norms, the starting step and the step-size controller.

use super::{
    AdaptiveSettings, IntegrateError, IntegrationStatistics, IntegrationStatus, OdeError,
    OdeSystem, Output, Solution, StepController,
};

/// Check the interval, the initial state and the output specification.
pub(crate) fn check_common(
    n: usize,
    t0: f64,
    t_end: f64,
    x0: &[f64],
    output: &Output,
) -> Result<(), IntegrateError> {
    if !(t0.is_finite() && t_end.is_finite() && t_end > t0) {
        return Err(IntegrateError::Interval { t0, t_end });
    }
    if x0.len() != n {
        return Err(IntegrateError::Dimension {
            what: "x0",
            expected: n,
            found: x0.len(),
        });
    }
    if let Some(index) = x0.iter().position(|v| !v.is_finite()) {
        return Err(IntegrateError::NonFiniteStart {
            index,
            value: x0[index],
        });
    }
    match output {
        Output::Times(times) => {
            let mut prev = t0;
            for (index, &time) in times.iter().enumerate() {
                if !(time.is_finite() && time >= prev && time <= t_end) {
                    return Err(IntegrateError::OutputTime { index, time });
                }
                prev = time;
            }
        }
        Output::EveryStep(k) => {
            if *k == 0 {
                return Err(IntegrateError::InvalidSetting {
                    name: "EveryStep",
                    value: 0.0,
                    reason: "must be at least 1",
                });
            }
        }
    }
    Ok(())
}

/// Check adaptive settings; returns the absolute tolerance vector.
pub(crate) fn check_adaptive(s: &AdaptiveSettings, n: usize) -> Result<Vec<f64>, IntegrateError> {
    let pos = |name, value: f64| {
        if value.is_finite() && value > 0.0 {
            Ok(())
        } else {
            Err(IntegrateError::InvalidSetting {
                name,
                value,
                reason: "must be positive and finite",
            })
        }
    };
    pos("rtol", s.rtol)?;
    pos("min_step", s.min_step)?;
    let max_step = s.max_step.unwrap_or(f64::INFINITY);
    if max_step.is_nan() || max_step <= s.min_step {
        return Err(IntegrateError::InvalidSetting {
            name: "max_step",
            value: max_step,
            reason: "must exceed min_step",
        });
    }
    if let Some(h) = s.initial_step {
        pos("initial_step", h)?;
    }
    if s.max_steps == 0 {
        return Err(IntegrateError::InvalidSetting {
            name: "max_steps",
            value: 0.0,
            reason: "must be at least 1",
        });
    }
    if s.atol_components.is_empty() {
        pos("atol", s.atol)?;
        Ok(vec![s.atol; n])
    } else {
        if s.atol_components.len() != n {
            return Err(IntegrateError::Dimension {
                what: "atol_components",
                expected: n,
                found: s.atol_components.len(),
            });
        }
        for &a in &s.atol_components {
            pos("atol_components", a)?;
        }
        Ok(s.atol_components.clone())
    }
}

/// The status for a failed evaluation at the step starting at `t`.
pub(crate) fn eval_status(t: f64, e: OdeError) -> IntegrationStatus {
    match e {
        OdeError::Eval(error) => IntegrationStatus::EvalFailed { t, error },
        OdeError::SingularMass => IntegrationStatus::SingularMass { t },
        OdeError::Inputs { error, .. } => IntegrationStatus::InputFailed { t, error },
    }
}

/// `true` when every entry is finite.
pub(crate) fn all_finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// Weighted RMS norm of the error estimate `err` (Hairer, Nørsett & Wanner I, eq. II.4.11).
pub(crate) fn error_norm(err: &[f64], x0: &[f64], x1: &[f64], atol: &[f64], rtol: f64) -> f64 {
    let n = err.len().max(1) as f64;
    let s: f64 = err
        .iter()
        .zip(x0.iter().zip(x1))
        .zip(atol)
        .map(|((e, (a, b)), at)| {
            let w = at + rtol * a.abs().max(b.abs());
            (e / w) * (e / w)
        })
        .sum();
    (s / n).sqrt()
}

/// Cubic Hermite interpolation on `[t0, t0 + h]` from end values and end derivatives.
pub(crate) fn hermite(t: f64, t0: f64, h: f64, ends: [&[f64]; 4], out: &mut [f64]) {
    let [x0, f0, x1, f1] = ends;
    let th = (t - t0) / h;
    let th2 = th * th;
    let th3 = th2 * th;
    let h00 = 2.0 * th3 - 3.0 * th2 + 1.0;
    let h10 = th3 - 2.0 * th2 + th;
    let h01 = -2.0 * th3 + 3.0 * th2;
    let h11 = th3 - th2;
    for i in 0..out.len() {
        out[i] = h00 * x0[i] + h10 * h * f0[i] + h01 * x1[i] + h11 * h * f1[i];
    }
}

/// Records the requested output.
pub(crate) struct Recorder<'a> {
    output: &'a Output,
    next: usize,
    /// Accepted steps since the last [`Output::EveryStep`] sample.
    steps: usize,
    pub(crate) t: Vec<f64>,
    pub(crate) x: Vec<Vec<f64>>,
}

impl<'a> Recorder<'a> {
    /// Start recording at `(t0, x0)`.
    pub(crate) fn new(output: &'a Output, t0: f64, x0: &[f64]) -> Self {
        let mut r = Self {
            output,
            next: 0,
            steps: 0,
            t: Vec::new(),
            x: Vec::new(),
        };
        match output {
            Output::Times(times) => {
                while r.next < times.len() && times[r.next] <= t0 {
                    r.t.push(times[r.next]);
                    r.x.push(x0.to_vec());
                    r.next += 1;
                }
            }
            Output::EveryStep(_) => {
                r.t.push(t0);
                r.x.push(x0.to_vec());
            }
        }
        r
    }

    /// `true` when a requested output time lies in `(t0, t1]`.
    pub(crate) fn wants(&self, t1: f64) -> bool {
        match self.output {
            Output::Times(times) => self.next < times.len() && times[self.next] <= t1,
            Output::EveryStep(_) => false,
        }
    }

    /// Record an accepted step ending at `(t1, x1)`; `interp(t, out)` evaluates the continuous
    /// extension inside the step.
    pub(crate) fn step(&mut self, t1: f64, x1: &[f64], mut interp: impl FnMut(f64, &mut [f64])) {
        self.steps += 1;
        match self.output {
            Output::Times(times) => {
                while self.next < times.len() && times[self.next] <= t1 {
                    let t = times[self.next];
                    let mut v = x1.to_vec();
                    if t < t1 {
                        interp(t, &mut v);
                    }
                    self.t.push(t);
                    self.x.push(v);
                    self.next += 1;
                }
            }
            Output::EveryStep(k) => {
                if self.steps == *k {
                    self.steps = 0;
                    self.t.push(t1);
                    self.x.push(x1.to_vec());
                }
            }
        }
    }

    /// Finish with the last accepted state.
    pub(crate) fn finish(
        mut self,
        status: IntegrationStatus,
        t_last: f64,
        x_last: Vec<f64>,
        mut statistics: IntegrationStatistics,
        system: &(impl OdeSystem + ?Sized),
    ) -> Solution {
        if let Output::EveryStep(_) = self.output {
            if self.t.last() != Some(&t_last) {
                self.t.push(t_last);
                self.x.push(x_last.clone());
            }
        }
        statistics.mass_factorisations = system.mass_factorisations();
        Solution {
            status,
            t: self.t,
            x: self.x,
            t_last,
            x_last,
            statistics,
        }
    }
}

/// Hairer's starting step (Hairer, Nørsett & Wanner I, §II.4) for a method of order `order`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn initial_step<S: OdeSystem + ?Sized>(
    system: &mut S,
    t0: f64,
    x0: &[f64],
    f0: &[f64],
    order: u32,
    atol: &[f64],
    rtol: f64,
    stats: &mut IntegrationStatistics,
) -> Result<f64, OdeError> {
    let n = x0.len();
    let w: Vec<f64> = (0..n).map(|i| atol[i] + rtol * x0[i].abs()).collect();
    let norm = |v: &[f64]| {
        (v.iter()
            .zip(&w)
            .map(|(a, b)| (a / b) * (a / b))
            .sum::<f64>()
            / n.max(1) as f64)
            .sqrt()
    };
    let (d0, d1) = (norm(x0), norm(f0));
    let h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    let x1: Vec<f64> = (0..n).map(|i| x0[i] + h0 * f0[i]).collect();
    let mut f1 = vec![0.0; n];
    stats.rhs_evals += 1;
    system.rhs(t0 + h0, &x1, &mut f1)?;
    let diff: Vec<f64> = (0..n).map(|i| f1[i] - f0[i]).collect();
    let d2 = norm(&diff) / h0;
    let h1 = if d1.max(d2) <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / d1.max(d2)).powf(1.0 / (order as f64 + 1.0))
    };
    let h = (100.0 * h0).min(h1);
    Ok(if h.is_finite() && h > 0.0 { h } else { 1e-6 })
}

/// Step-size control of the embedded-pair integrators (Hairer, Nørsett & Wanner I, §II.4,
/// eq. 4.13): after a step with error norm `en`, the step is scaled by
/// `fac = 0.9 · en^(−1/q)` (`q` = order of the error estimate + 1), within `[0.2, 5]`, and not
/// increased directly after a rejection.
pub(crate) struct StepControl {
    /// Current step.
    pub h: f64,
    exponent: f64,
    min_step: f64,
    max_step: f64,
    max_steps: usize,
    attempts: usize,
    rejected_last: bool,
    /// Gustafsson's predictive control: the last accepted step and its error norm.
    predictive: bool,
    last_accepted: Option<(f64, f64)>,
}

/// What [`StepControl::next`] decides.
pub(crate) enum Next {
    /// Attempt a step of `h` ending at `t1` (`t_end` exactly for the last one).
    Step { h: f64, t1: f64 },
    /// Stop with this status.
    Stop(IntegrationStatus),
}

impl StepControl {
    const SAFETY: f64 = 0.9;
    const FAC_MIN: f64 = 0.2;
    const FAC_MAX: f64 = 5.0;

    /// A controller for an error estimate of order `q − 1` (exponent `1/q`), starting at `h0`.
    pub(crate) fn new(h0: f64, q: f64, settings: &AdaptiveSettings) -> Self {
        let max_step = settings.max_step.unwrap_or(f64::INFINITY);
        Self {
            h: h0.clamp(settings.min_step, max_step),
            exponent: 1.0 / q,
            min_step: settings.min_step,
            max_step,
            max_steps: settings.max_steps,
            attempts: 0,
            rejected_last: false,
            predictive: settings.controller == StepController::Gustafsson,
            last_accepted: None,
        }
    }

    /// The next attempt from `t` towards `t_end`, or why to stop (end reached, step budget
    /// spent, step below the minimum).
    pub(crate) fn next(&mut self, t: f64, t_end: f64) -> Next {
        if t >= t_end {
            return Next::Stop(IntegrationStatus::Completed);
        }
        if self.attempts >= self.max_steps {
            return Next::Stop(IntegrationStatus::MaxSteps { t });
        }
        self.attempts += 1;
        if self.h < self.min_step {
            return Next::Stop(IntegrationStatus::StepTooSmall { t });
        }
        let last = t + self.h * (1.0 + 1e-12) >= t_end;
        if last {
            self.h = t_end - t;
        }
        Next::Step {
            h: self.h,
            t1: if last { t_end } else { t + self.h },
        }
    }

    fn factor(&self, en: f64) -> f64 {
        if en > 0.0 {
            Self::SAFETY * en.powf(-self.exponent)
        } else {
            Self::FAC_MAX
        }
    }

    /// After an accepted step with error norm `en ≤ 1`.
    pub(crate) fn accept(&mut self, en: f64) {
        let mut fac = self.factor(en);
        if self.predictive {
            // Gustafsson (1994), as in Hairer's RADAU5 and RODAS codes: the smaller of the
            // standard factor and the one extrapolated from the last two accepted steps; the
            // error norm is floored at 1e-2 for the extrapolation.
            if let Some((h_prev, en_prev)) = self.last_accepted {
                if en > 0.0 {
                    let gus = Self::SAFETY
                        * (self.h / h_prev)
                        * (en_prev / (en * en)).powf(self.exponent);
                    fac = fac.min(gus.clamp(Self::FAC_MIN, Self::FAC_MAX));
                }
            }
            self.last_accepted = Some((self.h, en.max(1e-2)));
        }
        let grow = if self.rejected_last {
            fac.min(1.0)
        } else {
            fac.min(Self::FAC_MAX)
        };
        self.h = (self.h * grow.max(Self::FAC_MIN)).min(self.max_step);
        self.rejected_last = false;
    }

    /// After a step rejected for its error norm `en > 1`.
    pub(crate) fn reject(&mut self, en: f64) {
        self.h *= self.factor(en).clamp(Self::FAC_MIN, 1.0);
        self.rejected_last = true;
    }

    /// After a step that produced non-finite values: shrink by `factor`; `false` if the step
    /// is then below the minimum (the caller stops with `NonFinite`).
    pub(crate) fn reject_non_finite(&mut self, factor: f64) -> bool {
        self.h *= factor;
        self.rejected_last = true;
        self.h >= self.min_step
    }

    /// The shrink factor for a non-finite step of the explicit method.
    pub(crate) const NON_FINITE_FACTOR: f64 = Self::FAC_MIN;
}
