//! Unit tests of the Newton solver, the steady-state wrapper and continuation.

use super::*;
use crate::integrate::test_models::LinearModel;

/// Rosenbrock's function as a system (Moré, Garbow & Hillstrom 1981, problem 1):
/// `r = (10 (x₁ − x₀²), 1 − x₀)`, start `(−1.2, 1)`, unique root `(1, 1)`.
fn rosenbrock() -> impl Problem {
    FnProblem::new(
        2,
        |x: &[f64], r: &mut [f64]| {
            r[0] = 10.0 * (x[1] - x[0] * x[0]);
            r[1] = 1.0 - x[0];
            Ok(())
        },
        |x: &[f64], r: &mut [f64], j: &mut [f64]| {
            r[0] = 10.0 * (x[1] - x[0] * x[0]);
            r[1] = 1.0 - x[0];
            j[0] = -20.0 * x[0];
            j[1] = 10.0;
            j[2] = -1.0;
            j[3] = 0.0;
            Ok(())
        },
    )
}

/// The root of Rosenbrock's system is exactly `(1, 1)`; with the default tolerance (scaled
/// residual ≤ 1e-9, and the Jacobian at the root has unit-order inverse) the iterate must agree
/// to 1e-9.
#[test]
fn rosenbrock_converges_to_unit_root() {
    let rep = solve(&mut rosenbrock(), &[-1.2, 1.0], &NewtonSettings::default()).unwrap();
    assert_eq!(rep.status, NewtonStatus::Converged);
    assert!(
        (rep.x[0] - 1.0).abs() < 1e-9 && (rep.x[1] - 1.0).abs() < 1e-9,
        "{:?}",
        rep.x
    );
    assert!(rep.residual_norm_scaled <= 1e-9);
    assert_eq!(rep.statistics.jacobian_evals, rep.statistics.iterations);
    assert!(rep.statistics.iterations < 20, "{:?}", rep.statistics);
}

/// Powell's badly scaled function (Moré, Garbow & Hillstrom 1981, problem 3):
/// `r = (10⁴ x₀ x₁ − 1, e^{−x₀} + e^{−x₁} − 1.0001)` from `(0, 1)`; the published root is
/// `(1.098159…e−5, 9.106146…)`. Checked: the residual tolerance 1e-12, and the root against the
/// published six-digit values to their rounding (5e-7 relative).
#[test]
fn powell_badly_scaled_converges() {
    let res = |x: &[f64], r: &mut [f64]| {
        r[0] = 1e4 * x[0] * x[1] - 1.0;
        r[1] = (-x[0]).exp() + (-x[1]).exp() - 1.0001;
    };
    let mut p = FnProblem::new(
        2,
        |x: &[f64], r: &mut [f64]| {
            res(x, r);
            Ok(())
        },
        |x: &[f64], r: &mut [f64], j: &mut [f64]| {
            res(x, r);
            j[0] = 1e4 * x[1];
            j[1] = 1e4 * x[0];
            j[2] = -(-x[0]).exp();
            j[3] = -(-x[1]).exp();
            Ok(())
        },
    );
    let settings = NewtonSettings {
        residual_tol: 1e-12,
        ..Default::default()
    };
    let rep = solve(&mut p, &[0.0, 1.0], &settings).unwrap();
    assert_eq!(rep.status, NewtonStatus::Converged, "{rep:?}");
    assert!(
        ((rep.x[0] - 1.098159e-5) / 1.098159e-5).abs() < 5e-7,
        "{:?}",
        rep.x
    );
    assert!(
        ((rep.x[1] - 9.106146) / 9.106146).abs() < 5e-7,
        "{:?}",
        rep.x
    );
}

/// An inconsistent linear system `x₀ + x₁ = 1`, `2x₀ + 2x₁ = 3` has a singular Jacobian and no
/// root: the least-squares point is reached and the status must be `Singular` (no panic, no
/// spurious convergence).
#[test]
fn singular_jacobian_reports_singular() {
    let res = |x: &[f64], r: &mut [f64]| {
        r[0] = x[0] + x[1] - 1.0;
        r[1] = 2.0 * x[0] + 2.0 * x[1] - 3.0;
    };
    let mut p = FnProblem::new(
        2,
        |x: &[f64], r: &mut [f64]| {
            res(x, r);
            Ok(())
        },
        |x: &[f64], r: &mut [f64], j: &mut [f64]| {
            res(x, r);
            j.copy_from_slice(&[1.0, 1.0, 2.0, 2.0]);
            Ok(())
        },
    );
    let rep = solve(&mut p, &[0.0, 0.0], &NewtonSettings::default()).unwrap();
    assert_eq!(rep.status, NewtonStatus::Singular, "{rep:?}");
    // The least-squares solution has x₀ + x₁ = (1·1 + 2·3)/5 = 7/5, residual (0.4, −0.2).
    assert!((rep.x[0] + rep.x[1] - 1.4).abs() < 1e-8, "{:?}", rep.x);
}

/// One iteration cannot solve Rosenbrock's system from (−1.2, 1) (the second Newton step is
/// needed to fix `x₁`): the status is `MaxIterations` with exactly one Jacobian evaluation.
#[test]
fn iteration_limit_reports_max_iterations() {
    let settings = NewtonSettings {
        max_iterations: 1,
        ..Default::default()
    };
    let rep = solve(&mut rosenbrock(), &[-1.2, 1.0], &settings).unwrap();
    assert_eq!(rep.status, NewtonStatus::MaxIterations);
    assert_eq!(rep.statistics.iterations, 1);
    assert_eq!(rep.statistics.jacobian_evals, 1);
    assert!(rep.residual_norm.is_finite());
}

/// Smallest real root of `δ + β δ³ = P/k` (Cardano, one real root since the cubic is
/// monotonic): depressed cubic `δ³ + pδ − q = 0` with `p = 1/β`, `q = P/(kβ)`.
fn cardano(k: f64, beta: f64, load: f64) -> f64 {
    let (p, q) = (1.0 / beta, load / (k * beta));
    let s = (q * q / 4.0 + p * p * p / 27.0).sqrt();
    (q / 2.0 + s).cbrt() + (q / 2.0 - s).cbrt()
}

/// Three hardening springs in series, `s_i(δ) = k_i (δ + β_i δ³)`, wall–node1–node2–node3, end
/// load `P` on node 3: the problem, its settings (residual scaled by `P`, unknowns by 1 cm) and
/// the closed-form node displacements. Equilibrium: every spring carries `P`, so the
/// elongations solve `k_i(δ_i + β_i δ_i³) = P` in closed form (Cardano) and the node
/// displacements are their partial sums.
fn spring_chain() -> (impl Problem, NewtonSettings, [f64; 3]) {
    let k = [2.0e5, 1.0e5, 5.0e4];
    let beta = [4.0e2, 1.0e3, 2.5e3];
    let load = 3.0e3;
    let s = move |i: usize, d: f64| k[i] * (d + beta[i] * d * d * d);
    let ds = move |i: usize, d: f64| k[i] * (1.0 + 3.0 * beta[i] * d * d);
    let res = move |x: &[f64], r: &mut [f64]| {
        let d = [x[0], x[1] - x[0], x[2] - x[1]];
        r[0] = s(0, d[0]) - s(1, d[1]);
        r[1] = s(1, d[1]) - s(2, d[2]);
        r[2] = s(2, d[2]) - load;
    };
    let p = FnProblem::new(
        3,
        move |x: &[f64], r: &mut [f64]| {
            res(x, r);
            Ok(())
        },
        move |x: &[f64], r: &mut [f64], j: &mut [f64]| {
            res(x, r);
            let d = [x[0], x[1] - x[0], x[2] - x[1]];
            let (a, b, c) = (ds(0, d[0]), ds(1, d[1]), ds(2, d[2]));
            j.fill(0.0);
            j[0] = a + b;
            j[1] = -b;
            j[3] = -b;
            j[4] = b + c;
            j[5] = -c;
            j[7] = -c;
            j[8] = c;
            Ok(())
        },
    );
    let settings = NewtonSettings {
        residual_scale: vec![load; 3],
        unknown_scale: vec![1e-2; 3],
        ..Default::default()
    };
    let mut expected = [0.0; 3];
    let mut sum = 0.0;
    for i in 0..3 {
        sum += cardano(k[i], beta[i], load);
        expected[i] = sum;
    }
    (p, settings, expected)
}

/// The spring chain's node displacements match Cardano's to 1e-9 relative (residual tolerance
/// 1e-9 of the load).
#[test]
fn three_spring_chain_matches_cardano() {
    let (mut p, settings, expected) = spring_chain();
    let rep = solve(&mut p, &[0.0; 3], &settings).unwrap();
    assert_eq!(rep.status, NewtonStatus::Converged, "{rep:?}");
    for (i, e) in expected.iter().enumerate() {
        assert!(((rep.x[i] - e) / e).abs() < 1e-9, "node {i}: {:?}", rep.x);
    }
}

/// The error `reciprocal` returns for `x ≤ 0`.
fn reciprocal_error() -> EvalError {
    EvalError::NotFinite {
        what: "residual",
        index: 0,
    }
}

/// `r(x) = 1/x − 3`, an error ([`reciprocal_error`]) for `x ≤ 0`; root `1/3`.
fn reciprocal() -> impl Problem {
    let res = |x: &[f64], r: &mut [f64]| {
        if x[0] <= 0.0 {
            return Err(reciprocal_error());
        }
        r[0] = 1.0 / x[0] - 3.0;
        Ok(())
    };
    FnProblem::new(1, res, move |x: &[f64], r: &mut [f64], j: &mut [f64]| {
        res(x, r)?;
        j[0] = -1.0 / (x[0] * x[0]);
        Ok(())
    })
}

/// `r(x) = 1/x − 3` is undefined for `x ≤ 0` (the closure returns an error there). From
/// `x = 2` the full Newton step lands at `x = −8`: the solver must shrink the region and
/// converge to the root `1/3` (to 1e-12), counting the rejected trials.
#[test]
fn evaluation_error_at_trial_point_shrinks_the_step() {
    let mut p = reciprocal();
    let rep = solve(&mut p, &[2.0], &NewtonSettings::default()).unwrap();
    assert_eq!(rep.status, NewtonStatus::Converged);
    assert!((rep.x[0] - 1.0 / 3.0).abs() < 1e-12);
    assert!(rep.statistics.rejected_steps >= 1, "{:?}", rep.statistics);

    // An error at the starting point is a status, not a panic.
    let rep = solve(&mut p, &[-1.0], &NewtonSettings::default()).unwrap();
    assert_eq!(
        rep.status,
        NewtonStatus::EvalFailed {
            error: reciprocal_error()
        }
    );
    assert!(rep.residual_norm.is_infinite());
}

/// `r(x) = 1 + 1/x` (`x > 0`) has no root; its merit decreases monotonically, and
/// representably in floating point up to `x ≈ 10¹⁶`, as `x → ∞`. Each accepted step multiplies
/// `x` by about 1.3 (the trust region keeps `ρ` near ¼), so with a divergence limit of 1e6
/// the iterate must be reported as `Diverged` within the 100 default iterations, not
/// `Converged` or a stall. (For `1 + e^{−x}`
/// the residual rounds to 1 at `x ≈ 37` and the correct report is `Stagnated`, also checked.)
#[test]
fn rootless_decreasing_residual_reports_diverged() {
    let bad = || EvalError::NotFinite {
        what: "residual",
        index: 0,
    };
    let mut p = FnProblem::new(
        1,
        |x: &[f64], r: &mut [f64]| {
            if x[0] <= 0.0 {
                return Err(bad());
            }
            r[0] = 1.0 + 1.0 / x[0];
            Ok(())
        },
        |x: &[f64], r: &mut [f64], j: &mut [f64]| {
            if x[0] <= 0.0 {
                return Err(bad());
            }
            r[0] = 1.0 + 1.0 / x[0];
            j[0] = -1.0 / (x[0] * x[0]);
            Ok(())
        },
    );
    let settings = NewtonSettings {
        divergence_limit: 1e6,
        ..Default::default()
    };
    let rep = solve(&mut p, &[1.0], &settings).unwrap();
    assert_eq!(rep.status, NewtonStatus::Diverged, "{rep:?}");
    assert!(rep.x[0] > 1e6 && rep.residual_norm > 1.0);

    let mut p = FnProblem::new(
        1,
        |x: &[f64], r: &mut [f64]| {
            r[0] = 1.0 + (-x[0]).exp();
            Ok(())
        },
        |x: &[f64], r: &mut [f64], j: &mut [f64]| {
            r[0] = 1.0 + (-x[0]).exp();
            j[0] = -(-x[0]).exp();
            Ok(())
        },
    );
    let rep = solve(&mut p, &[0.0], &NewtonSettings::default()).unwrap();
    assert_eq!(rep.status, NewtonStatus::Stagnated, "{rep:?}");
    assert_eq!(rep.residual_norm, 1.0);
}

/// Bad input is a typed error.
#[test]
fn invalid_input_is_rejected() {
    let mut p = rosenbrock();
    assert_eq!(
        solve(&mut p, &[1.0], &NewtonSettings::default()),
        Err(SolveError::Dimension {
            what: "x0",
            expected: 2,
            found: 1
        })
    );
    let s = NewtonSettings {
        unknown_scale: vec![1.0, -1.0],
        ..Default::default()
    };
    assert_eq!(
        solve(&mut p, &[1.0, 1.0], &s),
        Err(SolveError::InvalidScale {
            what: "unknown_scale",
            index: 1,
            value: -1.0
        })
    );
    let s = NewtonSettings {
        armijo: 1.5,
        ..Default::default()
    };
    assert!(matches!(
        solve(&mut p, &[1.0, 1.0], &s),
        Err(SolveError::InvalidSetting { name: "armijo", .. })
    ));
    assert!(matches!(
        solve(&mut p, &[f64::NAN, 1.0], &NewtonSettings::default()),
        Err(SolveError::NonFiniteStart { index: 0, .. })
    ));
}

/// Steady state of the Duffing oscillator `k x + k₃ x³ = p` through the `Model` interface
/// matches Cardano's root to 1e-10 relative.
#[test]
fn steady_duffing_matches_cardano() {
    let (k, k3, p) = (1.0e5, 4.0e9, 2.0e3);
    let model = LinearModel::oscillator(100.0, 10.0, k, k3);
    let settings = NewtonSettings {
        residual_scale: vec![p],
        unknown_scale: vec![1e-3],
        ..Default::default()
    };
    let rep = steady(&model, &[0.0], &[p], &settings).unwrap();
    assert_eq!(rep.status, NewtonStatus::Converged);
    let exact = cardano(k, k3 / k, p);
    assert!(
        ((rep.x[0] - exact) / exact).abs() < 1e-10,
        "{} vs {exact}",
        rep.x[0]
    );
    assert_eq!(
        steady(&model, &[0.0], &[], &settings).err(),
        Some(SolveError::Dimension {
            what: "u",
            expected: 1,
            found: 0
        })
    );
    let json = serde_json::to_string(&rep.statistics).unwrap();
    assert!(json.contains("\"factorisations\""));
}

/// `x³ = p` swept from `p = 1` to `p = 10⁶` with a deliberately small trust radius and only 6
/// iterations per solve: the direct jump fails (`MaxIterations`), continuation with step
/// halving reaches every target, and each point equals `∛p` to 1e-10 relative.
#[test]
fn continuation_sweeps_through_hard_region() {
    let build = |p: f64| {
        Ok(FnProblem::new(
            1,
            move |x: &[f64], r: &mut [f64]| {
                r[0] = x[0].powi(3) - p;
                Ok(())
            },
            move |x: &[f64], r: &mut [f64], j: &mut [f64]| {
                r[0] = x[0].powi(3) - p;
                j[0] = 3.0 * x[0] * x[0];
                Ok(())
            },
        ))
    };
    let newton = NewtonSettings {
        initial_trust_radius: 1.0,
        max_iterations: 6,
        residual_scale: vec![1e3],
        ..Default::default()
    };
    let direct = solve(&mut build(1e6).unwrap(), &[1.0], &newton).unwrap();
    assert_eq!(direct.status, NewtonStatus::MaxIterations);

    let settings = ContinuationSettings {
        newton,
        ..Default::default()
    };
    let targets = [1.0, 1e3, 1e6];
    let rep = continuation(build, &targets, &[1.0], &settings).unwrap();
    assert_eq!(rep.status, ContinuationStatus::Completed);
    assert_eq!(rep.points.len(), 3);
    for (pt, &p) in rep.points.iter().zip(&targets) {
        assert_eq!(pt.parameter, p);
        assert!(
            ((pt.report.x[0] - p.cbrt()) / p.cbrt()).abs() < 1e-10,
            "{pt:?}"
        );
    }
    assert!(rep.points.iter().map(|p| p.halvings).sum::<usize>() > 0);
}

/// Natural continuation cannot pass a turning point: `r(x; p) = x² + p − 1` has the roots
/// `±√(1 − p)` only for `p ≤ 1` (a fold at `p = 1`). Swept from `(p, x) = (0, 1)` through 0.5 to
/// 2, the point at 0.5 must equal `√0.5` (1e-10) and the sweep must then stop with
/// `StepTooSmall`, its last converged parameter within 1e-3 of the fold: below it, or beyond it
/// by at most the residual tolerance 1e-9 (there `|r(0)| = p − 1 ≤ tol` counts as converged).
#[test]
fn continuation_stops_at_a_fold() {
    let build = |p: f64| {
        Ok(FnProblem::new(
            1,
            move |x: &[f64], r: &mut [f64]| {
                r[0] = x[0] * x[0] + p - 1.0;
                Ok(())
            },
            move |x: &[f64], r: &mut [f64], j: &mut [f64]| {
                r[0] = x[0] * x[0] + p - 1.0;
                j[0] = 2.0 * x[0];
                Ok(())
            },
        ))
    };
    let settings = ContinuationSettings::default();
    let rep = continuation(build, &[0.0, 0.5, 2.0], &[1.0], &settings).unwrap();
    assert_eq!(rep.points.len(), 2);
    assert!((rep.points[1].report.x[0] - 0.5f64.sqrt()).abs() < 1e-10);
    match rep.status {
        ContinuationStatus::StepTooSmall {
            parameter, target, ..
        } => {
            assert_eq!(target, 2.0);
            let tol = settings.newton.residual_tol;
            assert!(
                parameter <= 1.0 + tol && parameter > 0.999,
                "stopped at p = {parameter}"
            );
        }
        other => panic!("expected StepTooSmall, got {other:?}"),
    }
}

/// A homotopy with a limited first step and a step cap (the steady solver's curvature
/// homotopy): on `x² + p − 1 = 0` from `p = 0` to the fold-free target `0.75`, a first step of
/// 0.25 growing by 1.5 up to at most 0.3 visits exactly the parameters 0.25, 0.55 (0.25 + 0.3)
/// and 0.75, i.e. two substeps; at the fold, the failure budget ends the sweep with
/// `FailureLimit` (not `StepTooSmall`, which needs many more halvings), reporting the last
/// converged parameter, below the fold.
#[test]
fn continuation_step_limits_and_failure_budget() {
    let build = |p: f64| {
        Ok(FnProblem::new(
            1,
            move |x: &[f64], r: &mut [f64]| {
                r[0] = x[0] * x[0] + p - 1.0;
                Ok(())
            },
            move |x: &[f64], r: &mut [f64], j: &mut [f64]| {
                r[0] = x[0] * x[0] + p - 1.0;
                j[0] = 2.0 * x[0];
                Ok(())
            },
        ))
    };
    let settings = ContinuationSettings {
        initial_step: Some(0.25),
        max_step: Some(0.3),
        growth: 1.5,
        max_failures: 3,
        ..Default::default()
    };
    let rep = continuation(build, &[0.0, 0.75], &[1.0], &settings).unwrap();
    assert_eq!(rep.status, ContinuationStatus::Completed);
    assert_eq!(rep.points[1].substeps, 2);
    assert_eq!(rep.solves, 4, "p = 0, 0.25, 0.55, 0.75");
    assert!((rep.points[1].report.x[0] - 0.5).abs() < 1e-10);

    let rep = continuation(build, &[0.0, 2.0], &[1.0], &settings).unwrap();
    match rep.status {
        ContinuationStatus::FailureLimit {
            parameter, target, ..
        } => {
            assert_eq!(target, 2.0);
            assert!(parameter < 1.0 + 1e-9, "{parameter}");
        }
        other => panic!("expected FailureLimit, got {other:?}"),
    }
    for bad in [0.5, f64::NAN] {
        let s = ContinuationSettings {
            growth: bad,
            ..Default::default()
        };
        assert!(matches!(
            continuation(build, &[0.0, 1.0], &[1.0], &s),
            Err(SolveError::InvalidSetting { name: "growth", .. })
        ));
    }
}

/// The trust-region variants (the box `TrustNorm::Max`, MINPACK's adaptive scaling, both)
/// solve Rosenbrock's system from (−1.2, 1) and Powell's badly scaled one from (0, 1) to
/// their roots (1e-8, and the published six digits to 5e-7 relative), and the box cuts the
/// first step to the radius in every component: with Δ₀ = 0.1 no unknown moves more than 0.1.
#[test]
fn trust_region_variants_converge() {
    for (norm, adaptive) in [
        (TrustNorm::Max, false),
        (TrustNorm::Euclidean, true),
        (TrustNorm::Max, true),
    ] {
        let settings = NewtonSettings {
            trust_norm: norm,
            adaptive_scaling: adaptive,
            residual_tol: 1e-12,
            ..Default::default()
        };
        let rep = solve(&mut rosenbrock(), &[-1.2, 1.0], &settings).unwrap();
        assert_eq!(
            rep.status,
            NewtonStatus::Converged,
            "{norm:?} {adaptive}: {rep:?}"
        );
        assert!((rep.x[0] - 1.0).abs() < 1e-8 && (rep.x[1] - 1.0).abs() < 1e-8);
        let res = |x: &[f64], r: &mut [f64]| {
            r[0] = 1e4 * x[0] * x[1] - 1.0;
            r[1] = (-x[0]).exp() + (-x[1]).exp() - 1.0001;
        };
        let mut p = FnProblem::new(
            2,
            |x: &[f64], r: &mut [f64]| {
                res(x, r);
                Ok(())
            },
            |x: &[f64], r: &mut [f64], j: &mut [f64]| {
                res(x, r);
                j[0] = 1e4 * x[1];
                j[1] = 1e4 * x[0];
                j[2] = -(-x[0]).exp();
                j[3] = -(-x[1]).exp();
                Ok(())
            },
        );
        let rep = solve(&mut p, &[0.0, 1.0], &settings).unwrap();
        assert_eq!(
            rep.status,
            NewtonStatus::Converged,
            "{norm:?} {adaptive}: {rep:?}"
        );
        assert!(
            ((rep.x[0] - 1.098159e-5) / 1.098159e-5).abs() < 5e-7,
            "{:?}",
            rep.x
        );
        assert!(
            ((rep.x[1] - 9.106146) / 9.106146).abs() < 5e-7,
            "{:?}",
            rep.x
        );
    }
    let one_step = NewtonSettings {
        trust_norm: TrustNorm::Max,
        initial_trust_radius: 0.1,
        max_iterations: 1,
        ..Default::default()
    };
    let rep = solve(&mut rosenbrock(), &[-1.2, 1.0], &one_step).unwrap();
    assert!(
        (rep.x[0] + 1.2).abs() <= 0.1 + 1e-15 && (rep.x[1] - 1.0).abs() <= 0.1 + 1e-15,
        "{:?}",
        rep.x
    );
}

/// Rosenbrock's system with call counters, to check the solver's work counts against the calls
/// it really makes.
fn counted_rosenbrock(
    residuals: std::rc::Rc<std::cell::Cell<usize>>,
    jacobians: std::rc::Rc<std::cell::Cell<usize>>,
) -> impl Problem {
    let res = |x: &[f64], r: &mut [f64]| {
        r[0] = 10.0 * (x[1] - x[0] * x[0]);
        r[1] = 1.0 - x[0];
    };
    FnProblem::new(
        2,
        move |x: &[f64], r: &mut [f64]| {
            residuals.set(residuals.get() + 1);
            res(x, r);
            Ok(())
        },
        move |x: &[f64], r: &mut [f64], j: &mut [f64]| {
            jacobians.set(jacobians.get() + 1);
            res(x, r);
            j[0] = -20.0 * x[0];
            j[1] = 10.0;
            j[2] = -1.0;
            j[3] = 0.0;
            Ok(())
        },
    )
}

/// Evaluating a trial point (or the start) together with its Jacobian changes the work, not the
/// iterates: from Rosenbrock's start the solution, the residual and the iteration count are
/// bit-for-bit the same with and without `jacobian_at_start`, every iteration uses one Jacobian
/// (`jacobian_evals == iterations`), the statistics count exactly the calls made
/// (`jacobian_evals + unused_jacobians` Jacobian calls), and the solve makes fewer calls than the
/// plain scheme (a residual at every trial point, a residual with Jacobian at every iterate:
/// `1 + trials + iterations`). Near the root, where every step is a full Newton step, it makes
/// at most one call per iteration plus the start and the final point.
#[test]
fn trial_jacobians_change_the_work_not_the_iterates() {
    use std::cell::Cell;
    use std::rc::Rc;
    let mut reports = Vec::new();
    for at_start in [false, true] {
        let (nr, nj) = (Rc::new(Cell::new(0)), Rc::new(Cell::new(0)));
        let mut p = counted_rosenbrock(nr.clone(), nj.clone());
        let settings = NewtonSettings {
            jacobian_at_start: at_start,
            ..NewtonSettings::default()
        };
        let rep = solve(&mut p, &[-1.2, 1.0], &settings).unwrap();
        assert_eq!(rep.status, NewtonStatus::Converged);
        let s = rep.statistics;
        assert_eq!(s.jacobian_evals, s.iterations, "{s:?}");
        assert_eq!(nr.get(), s.residual_evals, "{s:?}");
        assert_eq!(nj.get(), s.jacobian_evals + s.unused_jacobians, "{s:?}");
        let calls = nr.get() + nj.get();
        assert!(calls < 2 * s.iterations + 1 + s.rejected_steps, "{s:?}");
        reports.push(rep);

        let (nr, nj) = (Rc::new(Cell::new(0)), Rc::new(Cell::new(0)));
        let mut p = counted_rosenbrock(nr.clone(), nj.clone());
        let near = solve(&mut p, &[0.9, 0.8], &settings).unwrap();
        assert_eq!(near.status, NewtonStatus::Converged);
        let s = near.statistics;
        assert_eq!(s.rejected_steps, 0, "{s:?}");
        assert!(nr.get() + nj.get() <= s.iterations + 2, "{s:?}");
    }
    assert_eq!(reports[0].x, reports[1].x);
    assert_eq!(reports[0].residual, reports[1].residual);
    assert_eq!(
        reports[0].statistics.iterations,
        reports[1].statistics.iterations
    );
    assert_eq!(
        reports[0].statistics.residual_evals,
        reports[1].statistics.residual_evals + 1
    );
}

/// A sparse nonlinear system of 60 unknowns, `r_i = Σ_j A_ij x_j + x_i³/10 − b_i` with `A` an
/// arrowhead (blocks of 3 whose antidiagonal dominates, so that threshold pivoting leaves the
/// diagonal, coupled to 3 border unknowns), with its pattern (`with_pattern`) or a pattern that
/// misses one entry.
fn sparse_system(complete_pattern: bool) -> impl Problem {
    let (m, border) = (19, 3);
    let n = 3 * m + border;
    let mut rng = crate::track::SplitMix64::new(11);
    let mut entries = Vec::new();
    for b in 0..m {
        for i in 0..3 {
            for j in 0..3 {
                let anti = (i + j) % 3 == 2 || (i == 1 && j == 1);
                let v = if anti { 20.0 } else { 1.0 } * (0.5 + rng.next_f64());
                entries.push((3 * b + i, 3 * b + j, v));
            }
            for f in 0..border {
                entries.push((3 * b + i, 3 * m + f, 0.2 * rng.next_f64()));
                entries.push((3 * m + f, 3 * b + i, 0.2 * rng.next_f64()));
            }
        }
    }
    for f in 0..border {
        entries.push((3 * m + f, 3 * m + f, 50.0));
    }
    let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).sin() * 30.0).collect();
    let mut pattern: Vec<(usize, usize)> = entries.iter().map(|&(i, j, _)| (i, j)).collect();
    pattern.extend((0..n).map(|i| (i, i)));
    if !complete_pattern {
        pattern.retain(|&e| e != (0, 3 * m));
    }
    let (e1, b1) = (entries.clone(), b.clone());
    FnProblem::new(
        n,
        move |x: &[f64], r: &mut [f64]| {
            for i in 0..n {
                r[i] = 0.1 * x[i].powi(3) - b1[i];
            }
            for &(i, j, v) in &e1 {
                r[i] += v * x[j];
            }
            Ok(())
        },
        move |x: &[f64], r: &mut [f64], jac: &mut [f64]| {
            jac.fill(0.0);
            for i in 0..n {
                r[i] = 0.1 * x[i].powi(3) - b[i];
                jac[i * n + i] = 0.3 * x[i] * x[i];
            }
            for &(i, j, v) in &entries {
                r[i] += v * x[j];
                jac[i * n + j] += v;
            }
            Ok(())
        },
    )
    .with_pattern(pattern)
}

/// The Newton solve of the sparse system from `x = 0` by the sparse LU (`Auto`: 60 unknowns)
/// and by the dense one: both converge, every iteration of the sparse solve used the sparse
/// factors, and the roots agree to 1e-12 relative (the iterates differ by rounding only). With
/// a pattern missing an entry that the Jacobian has, every iteration falls back to the dense
/// LU (no sparse factorisation) and the root is the dense solve's to 1e-12.
#[test]
fn sparse_newton_matches_dense_and_survives_a_wrong_pattern() {
    let x0 = vec![0.0; 60];
    let with = |solver, complete| {
        let settings = NewtonSettings {
            linear_solver: solver,
            ..NewtonSettings::default()
        };
        solve(&mut sparse_system(complete), &x0, &settings).unwrap()
    };
    let dense = with(LinearSolver::Dense, true);
    let sparse = with(LinearSolver::Auto, true);
    let wrong = with(LinearSolver::Sparse, false);
    for r in [&dense, &sparse, &wrong] {
        assert_eq!(r.status, NewtonStatus::Converged, "{:?}", r.statistics);
    }
    assert_eq!(dense.statistics.sparse_factorisations, 0);
    assert_eq!(
        sparse.statistics.sparse_factorisations,
        sparse.statistics.factorisations
    );
    assert!(sparse.statistics.factorisations >= 2);
    assert_eq!(wrong.statistics.sparse_factorisations, 0);
    for r in [&sparse, &wrong] {
        let rel = (&r.x - &dense.x).norm() / dense.x.norm();
        assert!(rel <= 1e-12, "{rel:e}");
    }
}

/// One workspace reused across problems of different sizes and settings — Rosenbrock's (2
/// unknowns, unscaled; again with the box and adaptive scaling), the spring chain (3, scaled),
/// the sparse system (60, by the sparse LU; again with a pattern that misses an entry, by the
/// dense LU), and back — gives bit for bit the report of a fresh workspace for every solve, in
/// two passes (the second finds the workspace sized for another problem and the sparse
/// analysis of the last pattern kept); the thread's workspace of `solve` gives the same; and
/// the solutions are right: Rosenbrock's root (1, 1) to 1e-9, the chain's Cardano
/// displacements to 1e-9 relative, the sparse system converged on its sparse factors.
#[test]
fn reused_workspace_across_sizes_matches_fresh_solves() {
    type Case = (Box<dyn Problem>, Vec<f64>, NewtonSettings);
    let box_adaptive = NewtonSettings {
        trust_norm: TrustNorm::Max,
        adaptive_scaling: true,
        residual_tol: 1e-12,
        ..Default::default()
    };
    let cases = || -> Vec<(&'static str, Case)> {
        let (chain, chain_settings, _) = spring_chain();
        vec![
            (
                "rosenbrock",
                (
                    Box::new(rosenbrock()),
                    vec![-1.2, 1.0],
                    NewtonSettings::default(),
                ),
            ),
            ("chain", (Box::new(chain), vec![0.0; 3], chain_settings)),
            (
                "sparse",
                (
                    Box::new(sparse_system(true)),
                    vec![0.0; 60],
                    NewtonSettings::default(),
                ),
            ),
            (
                "rosenbrock box",
                (
                    Box::new(rosenbrock()),
                    vec![-1.2, 1.0],
                    box_adaptive.clone(),
                ),
            ),
            (
                "sparse, wrong pattern",
                (
                    Box::new(sparse_system(false)),
                    vec![0.0; 60],
                    NewtonSettings {
                        linear_solver: LinearSolver::Sparse,
                        ..Default::default()
                    },
                ),
            ),
        ]
    };
    let mut ws = NewtonWorkspace::new();
    for pass in 0..2 {
        for ((name, (mut p, x0, settings)), (_, (mut q, _, _))) in cases().into_iter().zip(cases())
        {
            let reused = solve_with(&mut *p, &x0, &settings, &mut ws).unwrap();
            assert_eq!(ws.dim(), x0.len());
            let fresh = solve_with(&mut *q, &x0, &settings, &mut NewtonWorkspace::new()).unwrap();
            assert_eq!(reused, fresh, "pass {pass}, {name}");
            let shared = solve(&mut *q, &x0, &settings).unwrap();
            assert_eq!(shared, fresh, "pass {pass}, {name}");
            assert_eq!(reused.status, NewtonStatus::Converged, "{name}: {reused:?}");
            match name {
                "rosenbrock" | "rosenbrock box" => assert!(
                    (reused.x[0] - 1.0).abs() < 1e-9 && (reused.x[1] - 1.0).abs() < 1e-9,
                    "{name}: {:?}",
                    reused.x
                ),
                "chain" => {
                    let (_, _, expected) = spring_chain();
                    for (i, e) in expected.iter().enumerate() {
                        let rel = ((reused.x[i] - e) / e).abs();
                        assert!(rel < 1e-9, "node {i}: {rel:e}");
                    }
                }
                "sparse" => {
                    let s = reused.statistics;
                    assert!(s.sparse_factorisations >= 2, "{s:?}");
                    assert_eq!(s.sparse_factorisations, s.factorisations, "{s:?}");
                }
                _ => assert_eq!(reused.statistics.sparse_factorisations, 0),
            }
        }
    }
    // Invalid input leaves the workspace usable.
    let mut p = rosenbrock();
    assert!(solve_with(
        &mut p,
        &[f64::NAN, 1.0],
        &NewtonSettings::default(),
        &mut ws
    )
    .is_err());
    let rep = solve_with(&mut p, &[-1.2, 1.0], &NewtonSettings::default(), &mut ws).unwrap();
    assert_eq!(rep.status, NewtonStatus::Converged);
}

/// A problem whose residual runs a solve of its own on the same thread (the inner solve gets a
/// workspace of its own while the thread's is in use): `r(x) = y(x)² − 2` with `y(x)` the root
/// of `y³ = x`, solved by an inner Newton, has the root `x = 2^{3/2}`; found to 1e-9 relative
/// without a panic, and with as many inner solves as residual and Jacobian calls.
#[test]
fn nested_solves_get_their_own_workspace() {
    use std::cell::Cell;
    let inner_solves = Cell::new(0usize);
    let cube_root = |x: f64| -> Result<f64, EvalError> {
        inner_solves.set(inner_solves.get() + 1);
        let mut p = FnProblem::new(
            1,
            move |y: &[f64], r: &mut [f64]| {
                r[0] = y[0].powi(3) - x;
                Ok(())
            },
            move |y: &[f64], r: &mut [f64], j: &mut [f64]| {
                r[0] = y[0].powi(3) - x;
                j[0] = 3.0 * y[0] * y[0];
                Ok(())
            },
        );
        let settings = NewtonSettings {
            residual_tol: 1e-14,
            ..Default::default()
        };
        let rep = solve(&mut p, &[1.0], &settings).map_err(|_| EvalError::NotFinite {
            what: "inner",
            index: 0,
        })?;
        if rep.status.is_converged() {
            Ok(rep.x[0])
        } else {
            Err(EvalError::NotFinite {
                what: "inner",
                index: 0,
            })
        }
    };
    let mut outer = FnProblem::new(
        1,
        |x: &[f64], r: &mut [f64]| {
            r[0] = cube_root(x[0])?.powi(2) - 2.0;
            Ok(())
        },
        |x: &[f64], r: &mut [f64], j: &mut [f64]| {
            let y = cube_root(x[0])?;
            r[0] = y * y - 2.0;
            j[0] = 2.0 / (3.0 * y);
            Ok(())
        },
    );
    let rep = solve(&mut outer, &[1.0], &NewtonSettings::default()).unwrap();
    assert_eq!(rep.status, NewtonStatus::Converged, "{rep:?}");
    let exact = 2f64.powf(1.5);
    assert!(((rep.x[0] - exact) / exact).abs() < 1e-9, "{}", rep.x[0]);
    let s = rep.statistics;
    assert_eq!(
        inner_solves.get(),
        s.residual_evals + s.jacobian_evals + s.unused_jacobians
    );
}

/// A problem larger than `SHARED_MAX_DIM` through `solve` (whose thread workspace then drops
/// its dense storage) gives the fresh workspace's report bit for bit, solves its tridiagonal
/// linear system `2x_i − x_{i−1} − x_{i+1} = 1` (with `x_0 = x_{n+1} = 0`) to its closed form
/// `x_i = i (n + 1 − i) / 2` within 1e-9 relative, and the next, small solve is right too.
#[test]
fn large_problems_do_not_keep_dense_storage_and_stay_right() {
    let n = SHARED_MAX_DIM + 44;
    let res = move |x: &[f64], r: &mut [f64]| {
        for i in 0..n {
            let left = if i > 0 { x[i - 1] } else { 0.0 };
            let right = if i + 1 < n { x[i + 1] } else { 0.0 };
            r[i] = 2.0 * x[i] - left - right - 1.0;
        }
    };
    let make = move || {
        FnProblem::new(
            n,
            move |x: &[f64], r: &mut [f64]| {
                res(x, r);
                Ok(())
            },
            move |x: &[f64], r: &mut [f64], j: &mut [f64]| {
                res(x, r);
                j.fill(0.0);
                for i in 0..n {
                    j[i * n + i] = 2.0;
                    if i > 0 {
                        j[i * n + i - 1] = -1.0;
                    }
                    if i + 1 < n {
                        j[i * n + i + 1] = -1.0;
                    }
                }
                Ok(())
            },
        )
    };
    let settings = NewtonSettings::default();
    let x0 = vec![0.0; n];
    let shared = solve(&mut make(), &x0, &settings).unwrap();
    let fresh = solve_with(&mut make(), &x0, &settings, &mut NewtonWorkspace::new()).unwrap();
    assert_eq!(shared, fresh);
    assert_eq!(shared.status, NewtonStatus::Converged);
    for (i, x) in shared.x.iter().enumerate() {
        let k = (i + 1) as f64;
        let exact = k * ((n + 1) as f64 - k) / 2.0;
        assert!(
            ((x - exact) / exact).abs() < 1e-9,
            "x[{i}] = {x}, exact {exact}"
        );
    }
    let rep = solve(&mut rosenbrock(), &[-1.2, 1.0], &settings).unwrap();
    assert_eq!(rep.status, NewtonStatus::Converged);
    assert!((rep.x[0] - 1.0).abs() < 1e-9 && (rep.x[1] - 1.0).abs() < 1e-9);
}

/// A line of `n` nodes on hardening springs `s_i(δ) = k_i (δ + β_i δ³)` (wall–node 0–…–node
/// `n−1`), end load `P` on the last node, in the force convention: `r_i` is the force on node
/// `i` (`s_{i+1}(δ_{i+1}) − s_i(δ_i)`, plus `P` on the last), so `∂r/∂x` is minus the
/// tangent stiffness and the pseudo-time flow `ẋ = r` settles on the equilibrium. Every spring
/// carries `P`: the elongations are Cardano's roots and the node displacements their partial
/// sums. Returns the problem (with its tridiagonal pattern), its scaled settings and the
/// closed-form displacements.
fn spring_line(n: usize) -> (impl Problem, NewtonSettings, Vec<f64>) {
    let k: Vec<f64> = (0..n)
        .map(|i| 1e5 * (1.0 + 0.5 * (i as f64).sin()))
        .collect();
    let beta: Vec<f64> = (0..n).map(|i| 5e2 * (1.0 + (i % 3) as f64)).collect();
    let load = 4.0e3;
    let (k1, b1) = (k.clone(), beta.clone());
    let res = move |x: &[f64], r: &mut [f64], jac: Option<&mut [f64]>| {
        let d = |i: usize| if i == 0 { x[0] } else { x[i] - x[i - 1] };
        let s = |i: usize| k1[i] * (d(i) + b1[i] * d(i).powi(3));
        let ds = |i: usize| k1[i] * (1.0 + 3.0 * b1[i] * d(i) * d(i));
        for (i, r) in r.iter_mut().enumerate() {
            let next = if i + 1 < n { s(i + 1) } else { load };
            *r = next - s(i);
        }
        if let Some(j) = jac {
            j.fill(0.0);
            for i in 0..n {
                j[i * n + i] = -ds(i);
                if i + 1 < n {
                    j[i * n + i] -= ds(i + 1);
                    j[i * n + i + 1] = ds(i + 1);
                    j[(i + 1) * n + i] = ds(i + 1);
                }
            }
        }
    };
    let res2 = res.clone();
    let mut pattern = Vec::new();
    for i in 0..n {
        pattern.push((i, i));
        if i + 1 < n {
            pattern.push((i, i + 1));
            pattern.push((i + 1, i));
        }
    }
    let p = FnProblem::new(
        n,
        move |x: &[f64], r: &mut [f64]| {
            res(x, r, None);
            Ok(())
        },
        move |x: &[f64], r: &mut [f64], j: &mut [f64]| {
            res2(x, r, Some(j));
            Ok(())
        },
    )
    .with_pattern(pattern);
    let settings = NewtonSettings {
        residual_scale: vec![load; n],
        unknown_scale: vec![1e-2; n],
        ..NewtonSettings::default()
    };
    let mut expected = Vec::with_capacity(n);
    let mut sum = 0.0;
    for i in 0..n {
        sum += cardano(k[i], beta[i], load);
        expected.push(sum);
    }
    (p, settings, expected)
}

/// Pseudo-transient continuation on the spring line (3 unknowns, dense LU; 60, the sparse LU
/// of `Auto`, and 60 with the dense LU forced): it converges to the closed-form displacements
/// (1e-9 relative, as the dogleg alone does), its first iterations are pseudo-transient steps
/// and the dogleg finishes; the sparse and the dense LU give the same root to 1e-12, every
/// factorisation of the 60-unknown solve sparse (the pattern with its diagonal).
#[test]
fn pseudo_transient_continuation_finds_the_closed_form_equilibrium() {
    for (n, solver) in [
        (3, LinearSolver::Auto),
        (60, LinearSolver::Auto),
        (60, LinearSolver::Dense),
    ] {
        let (mut p, settings, expected) = spring_line(n);
        let plain = solve(&mut p, &vec![0.0; n], &settings).unwrap();
        let settings = NewtonSettings {
            pseudo_transient: Some(PseudoTransient::default()),
            linear_solver: solver,
            ..settings
        };
        let rep = solve(&mut p, &vec![0.0; n], &settings).unwrap();
        for r in [&plain, &rep] {
            assert_eq!(r.status, NewtonStatus::Converged, "{n}: {:?}", r.statistics);
            for (i, e) in expected.iter().enumerate() {
                assert!(((r.x[i] - e) / e).abs() < 1e-9, "{n}, node {i}: {}", r.x[i]);
            }
        }
        let s = rep.statistics;
        assert_eq!(plain.statistics.pseudo_transient_steps, 0);
        assert!(
            s.pseudo_transient_steps >= 2 && s.pseudo_transient_steps < s.iterations,
            "{n}: {s:?}"
        );
        if n == 60 && solver == LinearSolver::Auto {
            assert_eq!(s.sparse_factorisations, s.factorisations, "{s:?}");
            let (mut p, settings, _) = spring_line(n);
            let dense = solve(
                &mut p,
                &vec![0.0; n],
                &NewtonSettings {
                    pseudo_transient: Some(PseudoTransient::default()),
                    linear_solver: LinearSolver::Dense,
                    ..settings
                },
            )
            .unwrap();
            assert_eq!(dense.statistics.sparse_factorisations, 0);
            let rel = (&rep.x - &dense.x).norm() / dense.x.norm();
            assert!(rel <= 1e-12, "{rel:e}");
        }
    }
}

/// A pseudo-transient step into the region where the residual cannot be evaluated (`r(x) =
/// 1/x − 3`, undefined for `x ≤ 0`, from `x = 2` with `δ₀ = 10`: the first steps land at `x <
/// 0`) is rejected and retried with a quarter of the pseudo-time step, and the solve converges
/// to `1/3` to what the residual tolerance allows (`|r| ≤ 1e-9` means `|x − 1/3| ≤ 1e-9 x²`,
/// 1.2e-10), counting the rejections; invalid pseudo-transient settings are errors.
#[test]
fn pseudo_transient_steps_shrink_on_evaluation_errors_and_settings_are_checked() {
    let mut p = reciprocal();
    let settings = NewtonSettings {
        pseudo_transient: Some(PseudoTransient::default()),
        ..NewtonSettings::default()
    };
    let rep = solve(&mut p, &[2.0], &settings).unwrap();
    assert_eq!(rep.status, NewtonStatus::Converged, "{:?}", rep.statistics);
    assert!((rep.x[0] - 1.0 / 3.0).abs() < 1.2e-10, "{}", rep.x[0]);
    assert!(rep.statistics.rejected_steps >= 2, "{:?}", rep.statistics);
    assert!(rep.statistics.pseudo_transient_steps >= 1);

    for (pt, name) in [
        (
            PseudoTransient {
                initial_step: 0.0,
                ..PseudoTransient::default()
            },
            "pseudo_transient.initial_step",
        ),
        (
            PseudoTransient {
                handover_step: f64::NAN,
                ..PseudoTransient::default()
            },
            "pseudo_transient.handover_step",
        ),
        (
            PseudoTransient {
                min_growth: 0.5,
                ..PseudoTransient::default()
            },
            "pseudo_transient.min_growth",
        ),
    ] {
        let settings = NewtonSettings {
            pseudo_transient: Some(pt),
            ..NewtonSettings::default()
        };
        match solve(&mut p, &[2.0], &settings) {
            Err(SolveError::InvalidSetting { name: got, .. }) => assert_eq!(got, name),
            other => panic!("{name}: {other:?}"),
        }
    }
}
