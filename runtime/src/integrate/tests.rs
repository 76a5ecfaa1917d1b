//! Integrator tests against closed-form free responses.

use super::test_models::LinearModel;
use super::*;

/// Mass–spring–damper used throughout: `m = 2 kg`, `k = 800 N/m` (`ω = 20 rad/s`), `ζ = 0.05`
/// (`c = 2ζ√(km) = 4 N·s/m`), released from `x₀ = 10 mm` at rest.
const M: f64 = 2.0;
const K: f64 = 800.0;
const ZETA: f64 = 0.05;
const X0: f64 = 0.01;

fn msd() -> LinearModel {
    LinearModel::oscillator(M, 2.0 * ZETA * (K * M).sqrt(), K, 0.0)
}

/// Free response of the underdamped oscillator (e.g. Meirovitch, *Elements of Vibration
/// Analysis*, 1986, eq. 1.67): `x = e^{−ζωt} x₀ (cos ω_d t + ζω/ω_d sin ω_d t)`,
/// `ω_d = ω√(1−ζ²)`, and its derivative `ẋ = −x₀ (ω²/ω_d) e^{−ζωt} sin ω_d t`.
fn msd_exact(t: f64) -> (f64, f64) {
    let w = (K / M).sqrt();
    let wd = w * (1.0 - ZETA * ZETA).sqrt();
    let e = (-ZETA * w * t).exp();
    let x = e * X0 * ((wd * t).cos() + ZETA * w / wd * (wd * t).sin());
    let v = -X0 * w * w / wd * e * (wd * t).sin();
    (x, v)
}

fn grid(t_end: f64, n: usize) -> Vec<f64> {
    (0..=n).map(|i| t_end * i as f64 / n as f64).collect()
}

/// Largest deviation of the recorded displacement from [`msd_exact`].
fn msd_error(sol: &Solution) -> f64 {
    sol.t
        .iter()
        .zip(&sol.x)
        .map(|(&t, x)| (x[0] - msd_exact(t).0).abs())
        .fold(0.0, f64::max)
}

fn run(method: &Method, output: &Output) -> Solution {
    let model = msd();
    let mut ode = ModelOde::new(&model, |_, u: &mut [f64]| {
        u[0] = 0.0;
        Ok(())
    });
    let x0 = ode.state(&[X0], &[0.0]).unwrap();
    integrate(&mut ode, 0.0, 2.0, &x0, method, output).unwrap()
}

/// Global error bound of RK4 on the damped oscillator: the one-step error of RK4 on
/// `ẋ = λx` is `|e^z − R(z)| ≈ |z|⁵/120`, `z = λh`, `|λ| = ω`, so after `t/h` steps the error is
/// about `(t/h)(ωh)⁵/120 · x₀ e^{−ζωt}`, whose maximum over `t` is
/// `ω⁴h⁴ x₀/(120 ζ e)`. Returned for step `h`.
fn rk4_bound(h: f64) -> f64 {
    let w = (K / M).sqrt();
    (w * h).powi(4) * X0 / (120.0 * ZETA * std::f64::consts::E)
}

/// RK4 with `h = 1 ms` over 2 s (≈ 6 periods) at 41 output times that lie on the step grid:
/// the error must stay within 1.5 × [`rk4_bound`] (≈ 1e-8 x₀). Also checks the work counters
/// (4 evaluations per step plus the initial one) and that the constant mass matrix is
/// factorised once.
#[test]
fn rk4_matches_free_response() {
    let sol = run(
        &Method::Rk4(Rk4Settings { step: 1e-3 }),
        &Output::Times(grid(2.0, 40)),
    );
    assert_eq!(sol.status, IntegrationStatus::Completed);
    assert_eq!(sol.t.len(), 41);
    assert_eq!(sol.statistics.steps, 2000);
    assert_eq!(sol.statistics.rhs_evals, 1 + 4 * 2000);
    assert_eq!(
        sol.statistics.mass_factorisations, 1,
        "constant M is factorised once"
    );
    let err = msd_error(&sol);
    assert!(
        err < 1.5 * rk4_bound(1e-3),
        "RK4 error {err:e}, bound {:e}",
        rk4_bound(1e-3)
    );
}

/// Hermite output between RK4 steps: with `h = 7 ms` the 0.05 s output grid falls inside
/// steps. Cubic Hermite interpolation of the exact solution has error `≤ h⁴ max|x⁗|/384 =
/// h⁴ω⁴x₀/384`; on top of the method's own error (1.5 × [`rk4_bound`]) that is the tolerance.
#[test]
fn rk4_dense_output_is_fourth_order_accurate() {
    let h = 7e-3;
    let sol = run(
        &Method::Rk4(Rk4Settings { step: h }),
        &Output::Times(grid(2.0, 40)),
    );
    let err = msd_error(&sol);
    let bound = h.powi(4) * (K / M).powi(2) * X0 / 384.0 + 1.5 * rk4_bound(h);
    assert!(err < bound, "error {err:e} > {bound:e}");
}

/// Order of convergence of RK4: the global error at `t = 1 s` must fall by `2⁴ = 16` when the
/// step is halved; asymptotically exact, here at `ωh = 0.2 → 0.1` the ratio must lie in
/// `[15, 17]`.
#[test]
fn rk4_has_fourth_order_convergence() {
    let err = |h: f64| {
        let model = msd();
        let mut ode = ModelOde::new(&model, |_, u: &mut [f64]| {
            u[0] = 0.0;
            Ok(())
        });
        let x0 = ode.state(&[X0], &[0.0]).unwrap();
        let s = rk4(
            &mut ode,
            0.0,
            1.0,
            &x0,
            &Rk4Settings { step: h },
            &Output::EveryStep(1000),
        )
        .unwrap();
        (s.x_last[0] - msd_exact(1.0).0).abs()
    };
    let ratio = err(0.01) / err(0.005);
    assert!((15.0..=17.0).contains(&ratio), "error ratio {ratio}");
}

/// Dormand–Prince with `rtol = 1e-10`, `atol = 1e-14`: the global error of a tolerance-
/// proportional method stays within a small multiple of the tolerance over a few periods; the
/// test allows `5e-10 · x₀` (measured 9e-11 x₀), at 81 dense-output times.
#[test]
fn dopri5_matches_free_response() {
    let s = AdaptiveSettings {
        rtol: 1e-10,
        atol: 1e-14,
        ..Default::default()
    };
    let sol = run(&Method::DormandPrince(s), &Output::Times(grid(2.0, 80)));
    assert_eq!(sol.status, IntegrationStatus::Completed);
    assert_eq!(sol.t.len(), 81);
    let err = msd_error(&sol);
    assert!(err < 5e-10 * X0, "DP5 error {err:e}; {:?}", sol.statistics);
    let (xe, ve) = msd_exact(2.0);
    assert!((sol.x_last[0] - xe).abs() < 2e-9 * X0 && (sol.x_last[1] - ve).abs() < 2e-8 * X0);
}

/// Rodas3 with `rtol = 1e-8`, `atol = 1e-12`: order 3 with step control, the global error is
/// allowed `1e-7 · x₀` (measured 1.5e-8 x₀) at the 41 Hermite-interpolated output times.
#[test]
fn rosenbrock_matches_free_response() {
    let s = AdaptiveSettings {
        rtol: 1e-8,
        atol: 1e-12,
        ..Default::default()
    };
    let sol = run(&Method::Rosenbrock(s), &Output::Times(grid(2.0, 40)));
    assert_eq!(sol.status, IntegrationStatus::Completed);
    let err = msd_error(&sol);
    assert!(
        err < 1e-7 * X0,
        "Rodas3 error {err:e}; {:?}",
        sol.statistics
    );
    // One Jacobian per accepted state (reused after a rejection), one LU per attempt.
    assert_eq!(sol.statistics.jacobian_evals, sol.statistics.steps);
    assert_eq!(
        sol.statistics.lu_factorisations,
        sol.statistics.steps + sol.statistics.rejected_steps
    );
}

/// Two equal masses `m` tied to ground by `k` and to each other by `k_c`: modes
/// `(1, 1)` at `ω₁ = √(k/m)` and `(1, −1)` at `ω₂ = √((k + 2k_c)/m)`. Released from
/// `(x₀, 0)` at rest: `x₁,₂ = x₀/2 (cos ω₁t ± cos ω₂t)`. Checked with all three methods
/// (RK4 `h = 1 ms`: 1e-8 x₀; DP5 `rtol 1e-10`: 1e-8 x₀; Rodas3 `rtol 1e-8`: 2e-6 x₀) over 2 s.
#[test]
fn coupled_oscillator_matches_modal_solution() {
    let (m, k, kc): (f64, f64, f64) = (1.0, 100.0, 20.0);
    let (w1, w2) = ((k / m).sqrt(), ((k + 2.0 * kc) / m).sqrt());
    let model = LinearModel::coupled(m, k, kc);
    let methods = [
        (Method::Rk4(Rk4Settings { step: 1e-3 }), 1e-8),
        (
            Method::DormandPrince(AdaptiveSettings {
                rtol: 1e-10,
                atol: 1e-14,
                ..Default::default()
            }),
            1e-8,
        ),
        (
            Method::Rosenbrock(AdaptiveSettings {
                rtol: 1e-8,
                atol: 1e-12,
                ..Default::default()
            }),
            2e-6,
        ),
    ];
    for (method, tol) in methods {
        let mut ode = ModelOde::new(&model, |_, _: &mut [f64]| Ok(()));
        let x0 = ode.state(&[X0, 0.0], &[0.0, 0.0]).unwrap();
        let sol = integrate(
            &mut ode,
            0.0,
            2.0,
            &x0,
            &method,
            &Output::Times(grid(2.0, 50)),
        )
        .unwrap();
        assert_eq!(sol.status, IntegrationStatus::Completed);
        for (&t, x) in sol.t.iter().zip(&sol.x) {
            let (a, b) = ((w1 * t).cos(), (w2 * t).cos());
            let e1 = (x[0] - X0 / 2.0 * (a + b)).abs();
            let e2 = (x[1] - X0 / 2.0 * (a - b)).abs();
            assert!(
                e1.max(e2) < tol * X0,
                "{method:?} at t = {t}: {e1:e}, {e2:e}"
            );
        }
    }
}

/// A stiff, overdamped oscillator (`m = 10⁻⁴ kg`, `c = 100 N·s/m`, `k = 100 N/m`) has
/// eigenvalues `λ = (−c ± √(c² − 4km))/(2m) ≈ −10⁶` and `≈ −1 s⁻¹`. The exact response from
/// `(x₀, 0)` is `x = x₀ (λ₂ e^{λ₁t} − λ₁ e^{λ₂t})/(λ₂ − λ₁)`. L-stable Rodas3 must follow the
/// slow mode with steps limited by accuracy only (fewer than 1000 steps over 5 s where an
/// explicit method would need `5 s · 10⁶ s⁻¹ / 3.3 ≈ 1.5·10⁶`, error
/// `< 1e-5 x₀` at t = 1…5 s), whereas the explicit Dormand–Prince method, whose stability
/// region bounds `h|λ| ≲ 3.3`, runs out of a 10⁴-step budget before 0.05 s.
#[test]
fn rosenbrock_handles_stiff_contact_like_damping() {
    let (m, c, k) = (1e-4, 100.0, 100.0);
    let model = LinearModel::oscillator(m, c, k, 0.0);
    let disc = (c * c - 4.0 * k * m).sqrt();
    let (l1, l2) = ((-c - disc) / (2.0 * m), (-c + disc) / (2.0 * m));
    let exact = |t: f64| X0 * (l2 * (l1 * t).exp() - l1 * (l2 * t).exp()) / (l2 - l1);
    let mut ode = ModelOde::new(&model, |_, u: &mut [f64]| {
        u[0] = 0.0;
        Ok(())
    });
    let x0 = ode.state(&[X0], &[0.0]).unwrap();
    let s = AdaptiveSettings {
        rtol: 1e-7,
        atol: 1e-12,
        ..Default::default()
    };
    let times = vec![1.0, 2.0, 3.0, 4.0, 5.0];
    let sol = rosenbrock(&mut ode, 0.0, 5.0, &x0, &s, &Output::Times(times)).unwrap();
    assert_eq!(sol.status, IntegrationStatus::Completed);
    assert!(sol.statistics.steps < 1000, "{:?}", sol.statistics);
    for (&t, x) in sol.t.iter().zip(&sol.x) {
        assert!(
            (x[0] - exact(t)).abs() < 1e-5 * X0,
            "t = {t}: {} vs {}",
            x[0],
            exact(t)
        );
    }
    let s = AdaptiveSettings {
        max_steps: 10_000,
        ..s
    };
    let sol = dopri5(&mut ode, 0.0, 5.0, &x0, &s, &Output::EveryStep(100)).unwrap();
    assert!(
        matches!(sol.status, IntegrationStatus::MaxSteps { t } if t < 0.05),
        "{:?}",
        sol.status
    );
}

/// A step force `p = P` for `t ≥ 0` (inputs from the closure) on the oscillator at rest gives
/// `x = (P/k)(1 − e^{−ζωt}(cos ω_d t + ζω/ω_d sin ω_d t))`, checked to 1e-9 P/k over 1 s; then
/// an input that turns NaN at `t > 1.5 s` must stop the integration with `EvalFailed` in the
/// step that crosses 1.5 s (its start within 0.1 s of it), not panic.
#[test]
fn time_varying_inputs_and_evaluation_failure() {
    let p = 8.0;
    let model = msd();
    let mut ode = ModelOde::new(&model, |t, u: &mut [f64]| {
        u[0] = if t > 1.5 { f64::NAN } else { p };
        Ok(())
    });
    let x0 = ode.state(&[0.0], &[0.0]).unwrap();
    let s = AdaptiveSettings {
        rtol: 1e-10,
        atol: 1e-14,
        ..Default::default()
    };
    let sol = dopri5(&mut ode, 0.0, 2.0, &x0, &s, &Output::Times(grid(1.0, 20))).unwrap();
    match &sol.status {
        IntegrationStatus::EvalFailed { t, error } => {
            assert!(*t <= 1.5 && *t > 1.4, "t = {t}");
            assert!(matches!(
                error,
                crate::EvalError::NotFinite { what: "forces", .. }
            ));
        }
        other => panic!("expected EvalFailed, got {other:?}"),
    }
    assert_eq!(sol.t.len(), 21, "all outputs up to 1 s recorded");
    let xs = p / K;
    for (&t, x) in sol.t.iter().zip(&sol.x) {
        let exact = xs - msd_exact(t).0 * xs / X0;
        assert!((x[0] - exact).abs() < 1e-9 * xs, "t = {t}");
    }
}

/// An input closure that cannot compute the inputs (here: the vehicle beyond the end of the
/// route after 1.5 s) ends the integration with `InputFailed` in the step that crosses 1.5 s,
/// carrying the closure's error, for every method: the failure is reported, never swallowed.
#[test]
fn failing_inputs_stop_the_integration_with_their_error() {
    let model = msd();
    let fail = |t: f64, u: &mut [f64]| {
        if t > 1.5 {
            return Err(crate::track::TrackError::OutOfRange {
                what: "vehicle position",
                s: t,
                start: 0.0,
                end: 1.5,
            });
        }
        u[0] = 1.0;
        Ok(())
    };
    let s = AdaptiveSettings::default();
    for method in [
        Method::Rk4(Rk4Settings { step: 1e-2 }),
        Method::DormandPrince(s.clone()),
        Method::Rosenbrock(s.clone()),
    ] {
        let mut ode = ModelOde::new(&model, fail);
        let x0 = ode.state(&[0.0], &[0.0]).unwrap();
        let sol = integrate(&mut ode, 0.0, 2.0, &x0, &method, &Output::EveryStep(1)).unwrap();
        match &sol.status {
            IntegrationStatus::InputFailed { t, error } => {
                assert!(*t <= 1.5 && *t > 1.3, "{method:?}: t = {t}");
                assert!(
                    error.to_string().contains("vehicle position"),
                    "{method:?}: {error}"
                );
            }
            other => panic!("{method:?}: expected InputFailed, got {other:?}"),
        }
    }
}

/// Settings are plain data: a method with its settings survives a JSON round trip unchanged.
#[test]
fn method_settings_round_trip_through_json() {
    let m = Method::Rosenbrock(AdaptiveSettings {
        max_step: Some(0.01),
        ..Default::default()
    });
    let json = serde_json::to_string(&m).unwrap();
    assert_eq!(serde_json::from_str::<Method>(&json).unwrap(), m);
    let out = Output::Times(vec![0.0, 0.5]);
    let json = serde_json::to_string(&out).unwrap();
    assert_eq!(serde_json::from_str::<Output>(&json).unwrap(), out);
}

/// Bad input is a typed error, not a panic.
#[test]
fn invalid_input_is_rejected() {
    let model = msd();
    let mut ode = ModelOde::new(&model, |_, u: &mut [f64]| {
        u[0] = 0.0;
        Ok(())
    });
    let out = Output::EveryStep(1);
    let rk = Rk4Settings { step: 1e-3 };
    assert_eq!(
        rk4(&mut ode, 0.0, 1.0, &[0.0], &rk, &out),
        Err(IntegrateError::Dimension {
            what: "x0",
            expected: 2,
            found: 1
        })
    );
    assert_eq!(
        rk4(&mut ode, 1.0, 1.0, &[0.0; 2], &rk, &out),
        Err(IntegrateError::Interval {
            t0: 1.0,
            t_end: 1.0
        })
    );
    assert_eq!(
        rk4(
            &mut ode,
            0.0,
            1.0,
            &[0.0; 2],
            &rk,
            &Output::Times(vec![0.5, 0.2])
        ),
        Err(IntegrateError::OutputTime {
            index: 1,
            time: 0.2
        })
    );
    let s = AdaptiveSettings {
        rtol: -1.0,
        ..Default::default()
    };
    assert!(matches!(
        dopri5(&mut ode, 0.0, 1.0, &[0.0; 2], &s, &out),
        Err(IntegrateError::InvalidSetting { name: "rtol", .. })
    ));
}

/// `ẋ = 4t³` (non-autonomous, explicit `OdeSystem`), exact solution `x = t⁴`.
struct Quartic;

impl OdeSystem for Quartic {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, _: &[f64], dxdt: &mut [f64]) -> Result<(), OdeError> {
        dxdt[0] = 4.0 * t * t * t;
        Ok(())
    }
    fn jacobian(
        &mut self,
        t: f64,
        x: &[f64],
        dxdt: &mut [f64],
        jac: &mut nalgebra::DMatrix<f64>,
    ) -> Result<(), OdeError> {
        jac[(0, 0)] = 0.0;
        self.rhs(t, x, dxdt)
    }
}

/// Polynomial exactness of the continuous extensions. For `ẋ = g(t)` a Runge–Kutta step is a
/// quadrature rule; Dormand–Prince's 5th-order weights integrate `4t³` exactly and its
/// 4th-order dense output (Hairer's `d` coefficients) reproduces the quartic `t⁴` exactly, since
/// its local error is proportional to `x⁽⁵⁾ = 0`. A transcription error in `d` would show up
/// here as an `O(h⁴)` deviation (≈ 1e-2 with these steps). Tolerance: rounding, 1e-13.
#[test]
fn dopri5_dense_output_is_exact_for_quartics() {
    let s = AdaptiveSettings {
        initial_step: Some(0.3),
        rtol: 1.0,
        atol: 1.0,
        ..Default::default()
    };
    let times: Vec<f64> = (0..=37).map(|i| i as f64 / 37.0 * 2.0).collect();
    let sol = dopri5(&mut Quartic, 0.0, 2.0, &[0.0], &s, &Output::Times(times)).unwrap();
    assert_eq!(sol.status, IntegrationStatus::Completed);
    assert!(sol.statistics.steps >= 3, "{:?}", sol.statistics);
    for (&t, x) in sol.t.iter().zip(&sol.x) {
        assert!(
            (x[0] - t.powi(4)).abs() < 1e-13 * 16.0,
            "t = {t}: {} vs {}",
            x[0],
            t.powi(4)
        );
    }
}

/// Cubic Hermite interpolation between RK4 steps is exact for cubics, and RK4 integrates
/// `ẋ = 3t²` exactly (Simpson's rule): the output at 23 interior times must equal `t³` to
/// rounding (1e-13 relative to the end value 8).
#[test]
fn rk4_hermite_output_is_exact_for_cubics() {
    struct Cubic;
    impl OdeSystem for Cubic {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&mut self, t: f64, _: &[f64], dxdt: &mut [f64]) -> Result<(), OdeError> {
            dxdt[0] = 3.0 * t * t;
            Ok(())
        }
        fn jacobian(
            &mut self,
            t: f64,
            x: &[f64],
            dxdt: &mut [f64],
            jac: &mut nalgebra::DMatrix<f64>,
        ) -> Result<(), OdeError> {
            jac[(0, 0)] = 0.0;
            self.rhs(t, x, dxdt)
        }
    }
    let times: Vec<f64> = (0..=23).map(|i| i as f64 / 23.0 * 2.0).collect();
    let sol = rk4(
        &mut Cubic,
        0.0,
        2.0,
        &[0.0],
        &Rk4Settings { step: 0.3 },
        &Output::Times(times),
    )
    .unwrap();
    for (&t, x) in sol.t.iter().zip(&sol.x) {
        assert!(
            (x[0] - t.powi(3)).abs() < 8e-13,
            "t = {t}: {} vs {}",
            x[0],
            t.powi(3)
        );
    }
}

/// The fast path against the obviously right one: the analytic first-order Jacobian
/// `[[0, I], [M⁻¹ ∂f/∂q, M⁻¹ ∂f/∂q̇]]` assembled by [`ModelOde`] must match central finite
/// differences of [`OdeSystem::rhs`] (step `10⁻⁶ · max(1, |x_j|)`, truncation error
/// `O(δ²)`), to 1e-6 relative to the largest entry, for the coupled wheelset (non-symmetric
/// stiffness, speed-dependent damping) and the hardening Duffing oscillator (state-dependent
/// stiffness) at a generic state.
#[test]
fn model_ode_jacobian_matches_finite_differences() {
    let models = [
        (
            LinearModel::wheelset(1813.0, 1120.0, 1e7, 0.75, 0.46, 0.15, 1e6, 1e6),
            vec![30.0],
        ),
        (LinearModel::oscillator(M, 4.0, K, 4e6), vec![1.0]),
    ];
    for (model, u) in &models {
        let mut ode = ModelOde::new(model, |_, uu: &mut [f64]| {
            uu.copy_from_slice(u);
            Ok(())
        });
        let n = ode.dim();
        let x: Vec<f64> = (0..n).map(|i| 0.003 * (i as f64 + 1.0) - 0.004).collect();
        let mut f = vec![0.0; n];
        let mut jac = nalgebra::DMatrix::zeros(n, n);
        ode.jacobian(0.0, &x, &mut f, &mut jac).unwrap();
        let scale = jac.amax();
        for j in 0..n {
            let d = 1e-6 * x[j].abs().max(1.0);
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[j] += d;
            xm[j] -= d;
            let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
            ode.rhs(0.0, &xp, &mut fp).unwrap();
            ode.rhs(0.0, &xm, &mut fm).unwrap();
            for i in 0..n {
                let fd = (fp[i] - fm[i]) / (2.0 * d);
                assert!(
                    (fd - jac[(i, j)]).abs() < 1e-6 * scale,
                    "∂F{i}/∂x{j}: analytic {}, FD {fd}",
                    jac[(i, j)]
                );
            }
        }
    }
}

/// Rodas3 on a nonlinear problem with a state-dependent Jacobian: the hardening Duffing
/// oscillator `m ẍ + c ẋ + k x + k₃ x³ = 0` (`k₃ x₀² = 5 k`, strongly nonlinear) has no
/// elementary closed form, so the reference is Dormand–Prince at `rtol = 1e-12` (global error
/// ~1e-11 x₀). Rodas3 at `rtol = 1e-8` must agree to 1e-6 x₀ at 21 times over 1 s.
#[test]
fn rosenbrock_matches_reference_on_duffing_oscillator() {
    let model = LinearModel::oscillator(M, 4.0, K, 5.0 * K / (X0 * X0));
    let times = grid(1.0, 20);
    let solve_with = |method: &Method| {
        let mut ode = ModelOde::new(&model, |_, u: &mut [f64]| {
            u[0] = 0.0;
            Ok(())
        });
        integrate(
            &mut ode,
            0.0,
            1.0,
            &[X0, 0.0],
            method,
            &Output::Times(times.clone()),
        )
        .unwrap()
    };
    let reference = solve_with(&Method::DormandPrince(AdaptiveSettings {
        rtol: 1e-12,
        atol: 1e-16,
        ..Default::default()
    }));
    let ros = solve_with(&Method::Rosenbrock(AdaptiveSettings {
        rtol: 1e-8,
        atol: 1e-12,
        ..Default::default()
    }));
    assert_eq!(ros.status, IntegrationStatus::Completed);
    for ((t, a), b) in ros.t.iter().zip(&ros.x).zip(&reference.x) {
        assert!(
            (a[0] - b[0]).abs() < 1e-6 * X0,
            "t = {t}: {} vs {}",
            a[0],
            b[0]
        );
    }
}

/// Adaptive settings that make a fixed step `h`: start and cap at `h`, tolerances so loose that
/// every step is accepted (for order-of-convergence tests).
fn fixed_step(h: f64) -> AdaptiveSettings {
    AdaptiveSettings {
        rtol: 1e3,
        atol: 1e3,
        initial_step: Some(h),
        max_step: Some(h),
        ..Default::default()
    }
}

/// Integrate the free response of [`msd`] from `x₀` at rest with `method`, which must accept
/// every step.
fn fixed_step_run(
    method: impl FnOnce(&mut dyn OdeSystem, &[f64]) -> Result<Solution, IntegrateError>,
) -> Solution {
    let model = msd();
    let mut ode = ModelOde::new(&model, |_, u: &mut [f64]| {
        u[0] = 0.0;
        Ok(())
    });
    let x0 = ode.state(&[X0], &[0.0]).unwrap();
    let sol = method(&mut ode, &x0).unwrap();
    assert_eq!(sol.statistics.rejected_steps, 0);
    sol
}

/// Rodas3 with a fixed step (`initial_step = max_step = h`, tolerances so loose that every step
/// is accepted) on the damped oscillator [`msd`], with both stage solves: the global error at
/// `t = 1 s` must fall by `2³ = 8` when the step is halved (order 3; at `ωh = 0.1 → 0.05`
/// the ratio must lie in `[7, 9]`; at `0.2 → 0.1` it is still 6.7), and the two solves must give the same solution to 1e-12 x₀ —
/// the Schur complement is the same linear system as the dense iteration matrix.
#[test]
fn rodas3_has_third_order_convergence_with_either_stage_solve() {
    let solve = |h: f64, linear_solve: LinearSolve| {
        let s = AdaptiveSettings {
            linear_solve,
            ..fixed_step(h)
        };
        fixed_step_run(|ode, x0| rosenbrock(ode, 0.0, 1.0, x0, &s, &Output::EveryStep(1))).x_last[0]
    };
    let exact = msd_exact(1.0).0;
    for ls in [LinearSolve::Structured, LinearSolve::Dense] {
        let e: Vec<f64> = [0.01, 0.005, 0.0025]
            .iter()
            .map(|&h| (solve(h, ls) - exact).abs())
            .collect();
        let ratio = e[1] / e[2];
        assert!(
            (7.0..=9.0).contains(&ratio),
            "{ls:?}: error ratios {} {ratio}",
            e[0] / e[1]
        );
    }
    let d = solve(0.01, LinearSolve::Structured) - solve(0.01, LinearSolve::Dense);
    assert!(d.abs() < 1e-12 * X0, "{d:e}");
}

/// Gustafsson's predictive controller keeps the accuracy of the standard one on the free
/// response (`rtol 1e-8`: error below 1e-7 x₀, as [`rosenbrock_matches_free_response`]).
#[test]
fn gustafsson_controller_matches_free_response() {
    let s = AdaptiveSettings {
        rtol: 1e-8,
        atol: 1e-12,
        controller: StepController::Gustafsson,
        ..Default::default()
    };
    let sol = run(&Method::Rosenbrock(s), &Output::Times(grid(2.0, 40)));
    assert_eq!(sol.status, IntegrationStatus::Completed);
    let err = msd_error(&sol);
    assert!(err < 1e-7 * X0, "error {err:e}; {:?}", sol.statistics);
}

/// `ẋ = 2π cos 2πt`, `x = sin 2πt`, that cannot be evaluated beyond `|x| > 1.5` — as a contact
/// table cannot beyond its lateral range. Started with a 1 s step, Rodas3's stages land far
/// outside (`x ≈ 3`); a stage is a trial point, so the step is halved and retried, and the
/// run completes with the solution (to 1e-5 at `t = 2 s`, `rtol 1e-7`) instead of stopping with
/// `EvalFailed`.
#[test]
fn rosenbrock_retries_a_step_whose_stages_cannot_be_evaluated() {
    struct Bounded;
    impl OdeSystem for Bounded {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&mut self, t: f64, x: &[f64], dxdt: &mut [f64]) -> Result<(), OdeError> {
            if x[0].abs() > 1.5 {
                return Err(EvalError::NotFinite {
                    what: "x",
                    index: 0,
                }
                .into());
            }
            dxdt[0] = 2.0 * std::f64::consts::PI * (2.0 * std::f64::consts::PI * t).cos();
            Ok(())
        }
        fn jacobian(
            &mut self,
            t: f64,
            x: &[f64],
            dxdt: &mut [f64],
            jac: &mut nalgebra::DMatrix<f64>,
        ) -> Result<(), OdeError> {
            jac[(0, 0)] = 0.0;
            self.rhs(t, x, dxdt)
        }
    }
    let s = AdaptiveSettings {
        rtol: 1e-7,
        atol: 1e-9,
        initial_step: Some(1.0),
        ..Default::default()
    };
    let sol = rosenbrock(&mut Bounded, 0.0, 2.0, &[0.0], &s, &Output::EveryStep(1)).unwrap();
    assert_eq!(sol.status, IntegrationStatus::Completed);
    assert!(sol.statistics.rejected_steps >= 1);
    assert!(sol.x_last[0].abs() < 1e-5, "{}", sol.x_last[0]);
}

/// Order of convergence of Dormand–Prince 5(4) with local extrapolation: at a fixed step
/// (`initial_step = max_step = h`, tolerances so loose that every step is accepted) on the
/// damped oscillator [`msd`] the global error at `t = 1 s` must fall by about `2⁵ = 32` when
/// the step is halved (ω = 20 rad/s).
#[test]
fn dopri5_has_fifth_order_convergence() {
    let err = |h: f64| {
        let sol = fixed_step_run(|ode, x0| {
            dopri5(ode, 0.0, 1.0, x0, &fixed_step(h), &Output::EveryStep(1))
        });
        assert!((sol.statistics.steps as f64 - 1.0 / h).abs() <= 1.0);
        (sol.x_last[0] - msd_exact(1.0).0).abs()
    };
    // Observed orders log₂(e(h)/e(h/2)) at ωh = 0.2, 0.1, 0.05: 5.5, 5.4, 5.2 (the sixth-order
    // term still adds to the fifth at the larger steps); the last must lie in [4.8, 5.4] and
    // the sequence approach 5 from above.
    let e: Vec<f64> = [0.01, 0.005, 0.0025, 0.00125]
        .iter()
        .map(|&h| err(h))
        .collect();
    let order: Vec<f64> = e.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    assert!(
        (4.8..=5.4).contains(&order[2]),
        "orders {order:?}, errors {e:?}"
    );
    assert!(order.windows(2).all(|w| w[1] < w[0]), "orders {order:?}");
}
