//! Run-time models with many axles (issue 14), on the interpreter with the default contact:
//! `models/examples/axles/rigid_frame_N.rcm` (a long rigid frame on N wheelsets) and
//! `chain_N.rcm` (a chain of N/2 two-axle trucks).
//!
//! * the fast QR does not converge on the 16-axle chain at 0.5 m/s, and the fallback answers;
//! * the eigen analysis at 0.2–1 m/s answers on 10–16 axles (the fast QR or a fallback, named
//!   in the report), and its eigenvalues are eigenvalues;
//! * the linear critical speed from 0.2 m/s answers on 10–16 axles;
//! * the steady solve of a 1° curve converges by the direct solve for N = 2…16, and how its
//!   iterations grow with N is printed (and bounded); at 1°, 2° and 4° the cold solve (by
//!   pseudo-transient continuation from five wheelsets, `ColdStart::Auto`) converges directly
//!   in at most 32 iterations on every model, the 16-axle frame at 4° included, and finds the
//!   equilibrium plain Newton finds (1e-9 of the largest unknown);
//! * the Newton step by the sparse LU agrees with the dense one (the LU solve and one Newton
//!   iteration, 1e-12 relative) on 16 axles, and the steady solutions by the sparse and the
//!   dense LU agree (1e-9 of the largest unknown) on 8 and 16 axles.
//!
//! Run with `cargo test --release -p railcurve --test axles -- --nocapture` to see the figures.

use nalgebra::{Complex, DMatrix};
use railcurve::linear::{
    critical_speed, eigen_at, system_at, EigenSolver, Equilibrium, LinearContact, LinearSettings,
};
use railcurve::runtime::stability::{
    krylov, spectrum, EigenSettings, LinearSystem, ShiftInvertSettings, SpectrumMethod,
};
use railcurve::setup::{Assembly, SetupSpec, TableCache};
use railcurve::steady::{solve, SteadyResult, SteadySettings};
use railcurve::studies::balanced_case;
use std::path::PathBuf;

mod common;

/// The scaling models of `benches/scaling.rs`: the rigid frame on 2–16 axles and the chain
/// of 4–16.
const SCALING_MODELS: [&str; 7] = [
    "rigid_frame_2",
    "rigid_frame_4",
    "rigid_frame_8",
    "rigid_frame_16",
    "chain_4",
    "chain_8",
    "chain_16",
];

fn model(name: &str, cache: &TableCache) -> Assembly {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../models/examples/axles")
        .join(format!("{name}.rcm"));
    SetupSpec::file(path)
        .build(cache)
        .unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The library's steady solve of `case` from the centred state, default settings.
fn cold_solve(asm: &Assembly, case: &railcurve::steady::CurveCase) -> SteadyResult {
    solve(
        asm.model.as_ref(),
        &asm.contact,
        case,
        None,
        &SteadySettings::default(),
    )
    .unwrap()
}

/// `σ_min(A − λI) / ‖A‖_F`: zero for an exact eigenvalue, about the backward error otherwise.
fn eigen_residual(a: &DMatrix<f64>, l: Complex<f64>) -> f64 {
    let n = a.nrows();
    let mut b: DMatrix<Complex<f64>> = a.map(|x| Complex::new(x, 0.0));
    for i in 0..n {
        b[(i, i)] -= l;
    }
    let s = b.svd(false, false).singular_values;
    s.iter().copied().fold(f64::INFINITY, f64::min) / a.norm()
}

/// The linear system on tangent track at `v` (the default settings).
fn linear_system(asm: &Assembly, v: f64) -> LinearSystem {
    let lc = LinearContact::local(&asm.contact);
    let (sys, _) = system_at(
        asm.model.as_ref(),
        &lc,
        Equilibrium::Tangent,
        v,
        None,
        &LinearSettings::default(),
    )
    .unwrap();
    sys
}

fn state_matrix(asm: &Assembly, v: f64) -> DMatrix<f64> {
    linear_system(asm, v).state_matrix().unwrap()
}

/// The fast QR alone, without fallbacks.
fn fast_only() -> EigenSettings {
    EigenSettings {
        dense_fallback: false,
        ..EigenSettings::default()
    }
}

/// The reproduction: on the chain of eight trucks (16 axles) on tangent track at 0.5 m/s the
/// fast QR does not converge within its 10,000 steps (and the error is a typed error, not a
/// panic); the spectrum comes from the normwise-deflation fallback.
#[test]
fn fast_qr_fails_on_16_axles_at_low_speed_and_the_fallback_answers() {
    let cache = TableCache::new();
    let asm = model("chain_16", &cache);
    let a = state_matrix(&asm, 0.5);
    assert!(railcurve::runtime::stability::eigenvalues(&a, &fast_only()).is_none());
    assert!(matches!(
        spectrum(&a, &fast_only()),
        Err(railcurve::runtime::stability::StabilityError::EigenNotConverged { .. })
    ));
    let sp = spectrum(&a, &EigenSettings::default()).unwrap();
    assert_ne!(sp.solver, EigenSolver::FastQr);
    assert_eq!(sp.eigenvalues.len(), a.nrows());
}

/// At 0.2, 0.5 and 1 m/s on tangent track the spectrum of 10, 12 and 16 axles on a rigid frame
/// and of 16 axles in a chain of trucks is found (by whichever solver), has 2n eigenvalues
/// whose sum is the trace of the state matrix (to 1e-9 ‖A‖_F), and its ten least damped
/// oscillatory eigenvalues make `A − λI` singular to 1e-10 ‖A‖_F. The eigen analysis reports
/// `Found` and the same solver.
#[test]
fn low_speed_spectrum_of_many_axles() {
    let cache = TableCache::new();
    let settings = LinearSettings::default();
    for name in [
        "rigid_frame_10",
        "rigid_frame_12",
        "rigid_frame_16",
        "chain_16",
    ] {
        let asm = model(name, &cache);
        let lc = LinearContact::local(&asm.contact);
        for v in [0.2, 0.5, 1.0] {
            let a = state_matrix(&asm, v);
            let sp = spectrum(&a, &EigenSettings::default())
                .unwrap_or_else(|e| panic!("{name} at {v} m/s: {e}"));
            println!("{name} at {v} m/s: {}", sp.solver);
            assert_eq!(sp.eigenvalues.len(), a.nrows());
            let sum: Complex<f64> = sp.eigenvalues.iter().sum();
            assert!(
                (sum.re - a.trace()).abs() <= 1e-9 * a.norm() && sum.im.abs() <= 1e-9 * a.norm(),
                "{name} at {v} m/s: Σλ = {sum}, trace {}",
                a.trace()
            );
            let mut osc: Vec<Complex<f64>> = sp
                .eigenvalues
                .iter()
                .copied()
                .filter(|z| z.im > 2.0 * std::f64::consts::PI * 1e-3)
                .collect();
            osc.sort_by(|x, y| y.re.total_cmp(&x.re));
            assert!(!osc.is_empty(), "{name} at {v} m/s: no oscillatory mode");
            for &l in osc.iter().take(10) {
                let r = eigen_residual(&a, l);
                assert!(r <= 1e-10, "{name} at {v} m/s: λ = {l}, residual {r:e}");
            }
            let e = eigen_at(asm.model.as_ref(), &lc, Equilibrium::Tangent, v, &settings).unwrap();
            assert!(e.status.is_found(), "{name} at {v} m/s: {:?}", e.status);
            assert_eq!(e.eigen_solver, Some(sp.solver));
        }
    }
}

/// The critical speed from 0.2 m/s answers (a result, not a failure) on 10, 12 and 16 axles on
/// a rigid frame and on the chain of trucks, and the statistics count the fallbacks.
#[test]
fn critical_speed_of_many_axles() {
    let cache = TableCache::new();
    for name in [
        "rigid_frame_10",
        "rigid_frame_12",
        "rigid_frame_16",
        "chain_16",
    ] {
        let asm = model(name, &cache);
        let lc = LinearContact::local(&asm.contact);
        let r = critical_speed(
            asm.model.as_ref(),
            &lc,
            Equilibrium::Tangent,
            0.2,
            100.0,
            &LinearSettings::default(),
        )
        .unwrap();
        println!(
            "{name}: {:?}, critical speed {:?} m/s, {} eigen solves, {} by a fallback",
            r.status, r.critical_speed_mps, r.statistics.eigen_solves, r.statistics.eigen_fallbacks
        );
        assert!(r.status.is_result(), "{name}: {:?}", r.status);
        if name == "chain_16" {
            assert!(r.statistics.eigen_fallbacks >= 1, "{:?}", r.statistics);
        }
    }
}

/// A 1° curve at its balance speed converges for N = 2, 4, 8, 16 on the rigid frame and
/// N = 4, 8, 16 on the chain of trucks, by the direct solve alone (no fallback, no homotopy, no
/// displaced starts), and the iterations grow at most threefold from the fewest axles to 16
/// (measured with the default cold start — Newton up to four wheelsets, pseudo-transient
/// continuation from five: 18, 18, 15, 25 on the rigid frame and 18, 14, 14 on the chain; by
/// Newton alone 18, 18, 37, 38 and 18, 33, 49).
#[test]
fn steady_iterations_against_axle_count() {
    let cache = TableCache::new();
    let case = balanced_case(1.0).unwrap();
    for family in [
        &[
            "rigid_frame_2",
            "rigid_frame_4",
            "rigid_frame_8",
            "rigid_frame_16",
        ][..],
        &["chain_4", "chain_8", "chain_16"][..],
    ] {
        let mut iterations = Vec::new();
        for name in family {
            let asm = model(name, &cache);
            let r = cold_solve(&asm, &case);
            println!(
                "{name}: {} iterations, {} solves, {}",
                r.iterations, r.continuation_steps, r.status
            );
            assert!(r.converged, "{name}: {}", r.status);
            assert_eq!(r.continuation_steps, 1, "{name}: not by the direct solve");
            iterations.push(r.iterations);
        }
        println!("iterations vs N ({}): {iterations:?}", family.join(", "));
        for &it in &iterations {
            assert!(it <= 3 * iterations[0], "{iterations:?}");
        }
    }
}

/// The scaling models at 1°, 2° and 4° at balance speed, cold, default settings: every one
/// converges by the direct solve (one Newton solve) in at most 32 iterations, the 16-axle rigid
/// frame at 4° included. Before the pseudo-transient cold start (plain Newton from the centred
/// state) the 8- and 16-axle models took 28–49 iterations, and the 16-axle frame at 4° did not
/// converge at all (1007 iterations over 17 solves, every strategy failing). Measured now:
/// 14–26 on 8 and 16 axles (pseudo-transient), 12–31 on 2 and 4 (Newton, unchanged; 31 the
/// 4-axle frame at 4°).
#[test]
fn cold_steady_iterations_stay_bounded_and_the_16_axle_frame_converges_at_4_degrees() {
    let cache = TableCache::new();
    let names = SCALING_MODELS;
    let assemblies: Vec<_> = names.iter().map(|n| model(n, &cache)).collect();
    for deg in [1.0, 2.0, 4.0] {
        let case = balanced_case(deg).unwrap();
        for (name, asm) in names.iter().zip(&assemblies) {
            let r = cold_solve(asm, &case);
            println!(
                "{deg}° {name}: {} iterations ({} pseudo-transient), {} solves, {}",
                r.iterations, r.statistics.pseudo_transient_steps, r.continuation_steps, r.status
            );
            assert!(r.converged, "{deg}° {name}: {}", r.status);
            assert_eq!(
                r.continuation_steps, 1,
                "{deg}° {name}: not by the direct solve"
            );
            assert!(
                r.iterations <= 32,
                "{deg}° {name}: {} iterations",
                r.iterations
            );
        }
    }
}

/// Pseudo-transient continuation and plain Newton from the centred state find the same
/// equilibrium of every scaling model at 1°, 2° and 4° where both converge (all but the
/// 16-axle frame at 4°, where Newton alone fails): at the residual tolerance 1e-12 the
/// solutions agree to 1e-9 of the largest unknown (measured: 8e-13 at most), and at the
/// default tolerance 1e-9 — what `ColdStart::Auto` uses on these models from five wheelsets —
/// so do those of the 8- and 16-axle models (4e-10 at most; on 2–4 axles each stops at its own
/// point within the tolerance, up to 6e-9 apart, and `Auto` keeps Newton there).
#[test]
fn pseudo_transient_and_newton_cold_starts_agree() {
    use railcurve::steady::ColdStart;
    let cache = TableCache::new();
    let names = SCALING_MODELS;
    let mut compared = 0;
    for name in names {
        let asm = model(name, &cache);
        let m = asm.model.as_ref();
        let many = !name.ends_with("_2") && !name.ends_with("_4");
        for deg in [1.0, 2.0, 4.0] {
            let case = balanced_case(deg).unwrap();
            for tol in [1e-12, 1e-9] {
                if tol == 1e-9 && !many {
                    continue;
                }
                let run = |cold| {
                    let mut s = SteadySettings {
                        cold_start: cold,
                        pseudo_transient_fallback: false,
                        ..SteadySettings::default()
                    };
                    s.newton.residual_tol = tol;
                    solve(m, &asm.contact, &case, None, &s).unwrap()
                };
                let (rn, rp) = (run(ColdStart::Newton), run(ColdStart::PseudoTransient));
                assert_eq!(rn.statistics.pseudo_transient_steps, 0);
                assert!(rp.statistics.pseudo_transient_steps > 0, "{name}");
                assert!(rp.converged, "{deg}° {name}: {}", rp.status);
                if !rn.converged || rn.continuation_steps > 1 {
                    assert!(name == "rigid_frame_16" && deg == 4.0, "{deg}° {name}");
                    continue;
                }
                let rel = common::relative_difference(&rn.z(), &rp.z());
                println!(
                    "{deg}° {name}, tolerance {tol:e}: difference {rel:.1e} of the largest unknown"
                );
                assert!(rel <= 1e-9, "{deg}° {name} at {tol:e}: {rel:e}");
                compared += 1;
            }
        }
    }
    // 21 cases at 1e-12 and the 12 of the 8- and 16-axle models at 1e-9, less the 16-axle
    // frame at 4° at each tolerance.
    assert_eq!(compared, 21 + 12 - 2);
}

/// The sparse Newton step against the dense one on the 16-axle models (the rigid frame's
/// arrowhead and the chain's band), at the 1° equilibrium displaced by 1 mm / 1 mrad: the linear
/// solve `J p = −r` by the sparse LU agrees with nalgebra's dense LU to 1e-12 relative (2-norm),
/// and one Newton iteration with `LinearSolver::Sparse` (which the default `Auto` chooses here:
/// 50 and 64 unknowns) takes the same step as with `LinearSolver::Dense` to 1e-12 relative,
/// its factorisation counted as sparse.
#[test]
fn sparse_and_dense_newton_steps_agree_on_16_axles() {
    use railcurve::runtime::solve::{
        steady as newton_steady, CscMatrix, LinearSolver, NewtonSettings, Problem, SparseLu,
        SteadyProblem, SPARSE_MIN_DIM,
    };
    let cache = TableCache::new();
    let case = balanced_case(1.0).unwrap();
    for name in ["rigid_frame_16", "chain_16"] {
        let asm = model(name, &cache);
        let m = asm.model.as_ref();
        let r = solve(m, &asm.contact, &case, None, &SteadySettings::default()).unwrap();
        assert!(r.converged, "{name}: {}", r.status);
        let u = railcurve::steady::inputs(m, &case).unwrap();
        let info = m.info();
        let n = info.n_dof();
        assert!(n >= SPARSE_MIN_DIM, "{name}: {n} unknowns");
        let z0: Vec<f64> = r
            .z()
            .iter()
            .zip(&info.dofs)
            .map(|(v, d)| match d.kind {
                railcurve::runtime::DofKind::Spin => *v,
                _ => v + 1e-3,
            })
            .collect();

        // The linear solve alone.
        let (mut res, mut jj) = (vec![0.0; n], vec![0.0; n * n]);
        m.steady_jacobian(&z0, &u, &mut res, &mut jj).unwrap();
        let jac = DMatrix::from_row_slice(n, n, &jj);
        let pattern = SteadyProblem::new(m, &u)
            .unwrap()
            .jacobian_pattern()
            .unwrap();
        let mut a = CscMatrix::from_pattern(n, &pattern).unwrap();
        assert!(
            a.fill_from_dense(&jac, &[]),
            "{name}: a nonzero outside the pattern"
        );
        let mut lu = SparseLu::new(&a);
        assert!(lu.factor(&a) > 1e-13, "{name}: singular");
        let mut p: Vec<f64> = res.iter().map(|v| -v).collect();
        assert!(lu.solve(&mut p, &mut vec![0.0; n]));
        let pd = jac
            .clone()
            .lu()
            .solve(&nalgebra::DVector::from_iterator(n, res.iter().map(|v| -v)))
            .unwrap();
        let ps = nalgebra::DVector::from_column_slice(&p);
        let rel = (&ps - &pd).norm() / pd.norm();
        println!("{name}: sparse vs dense LU solve, relative difference {rel:.2e}");
        assert!(rel <= 1e-12, "{name}: {rel:e}");

        // One Newton iteration.
        let step = |solver| {
            let settings = NewtonSettings {
                max_iterations: 1,
                residual_scale: vec![1e5; n],
                unknown_scale: vec![1e-3; n],
                linear_solver: solver,
                ..NewtonSettings::default()
            };
            let rep = newton_steady(m, &z0, &u, &settings).unwrap();
            let dx: Vec<f64> = rep.x.iter().zip(&z0).map(|(x, z)| x - z).collect();
            (nalgebra::DVector::from_vec(dx), rep.statistics)
        };
        let (dense, sd) = step(LinearSolver::Dense);
        let (sparse, ss) = step(LinearSolver::Sparse);
        let (auto, sa) = step(LinearSolver::Auto);
        assert_eq!(sd.sparse_factorisations, 0);
        assert_eq!(ss.sparse_factorisations, 1, "{ss:?}");
        assert_eq!(sa.sparse_factorisations, 1, "{sa:?}");
        assert!(dense.norm() > 0.0, "{name}: no step");
        let rel = (&sparse - &dense).norm() / dense.norm();
        println!("{name}: one Newton iteration, sparse vs dense step {rel:.2e}");
        assert!(rel <= 1e-12, "{name}: {rel:e}");
        assert_eq!(auto, sparse);
    }
}

/// The steady solutions of the scaling models with the sparse LU (`LinearSolver::Sparse`; the
/// default `Auto` chooses it from 40 unknowns) and with the dense LU agree to 1e-9 of the largest unknown (both converge to the residual
/// tolerance 1e-9, the Jacobians are the same), and the solves by the sparse LU did use it.
#[test]
fn sparse_and_dense_steady_solutions_agree() {
    use railcurve::runtime::solve::LinearSolver;
    let cache = TableCache::new();
    let case = balanced_case(1.0).unwrap();
    for name in ["rigid_frame_8", "rigid_frame_16", "chain_8", "chain_16"] {
        let asm = model(name, &cache);
        let m = asm.model.as_ref();
        let mut dense = SteadySettings::default();
        dense.newton.linear_solver = LinearSolver::Dense;
        let rd = solve(m, &asm.contact, &case, None, &dense).unwrap();
        let mut sparse = SteadySettings::default();
        sparse.newton.linear_solver = LinearSolver::Sparse;
        let rs = solve(m, &asm.contact, &case, None, &sparse).unwrap();
        assert!(
            rd.converged && rs.converged,
            "{name}: {} / {}",
            rd.status,
            rs.status
        );
        assert_eq!(rd.statistics.sparse_factorisations, 0);
        assert!(
            rs.statistics.sparse_factorisations > 0,
            "{name}: {:?}",
            rs.statistics
        );
        let (zd, zs) = (rd.z(), rs.z());
        let scale = zd.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let diff = zd
            .iter()
            .zip(&zs)
            .fold(0.0f64, |a, (x, y)| a.max((x - y).abs()));
        println!(
            "{name}: dense {} iterations, sparse {} ({} sparse factorisations), max difference {:.2e} of {:.2e}",
            rd.iterations, rs.iterations, rs.statistics.sparse_factorisations, diff, scale
        );
        assert!(diff <= 1e-9 * scale, "{name}: {diff:e} of {scale:e}");
    }
}

/// The models an experiment runs: `MODELS` (space-separated names of
/// `models/examples/axles/*.rcm`) if set, else `default`.
fn experiment_models(default: &str) -> Vec<String> {
    std::env::var("MODELS")
        .unwrap_or_else(|_| default.to_string())
        .split_whitespace()
        .map(str::to_string)
        .collect()
}

/// The curve an experiment runs, in degrees: `DEG` if set, else 1°.
fn experiment_deg() -> f64 {
    std::env::var("DEG")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1.0)
}

/// Experiment (not part of the suite): steady iterations against N for trust-region variants.
/// `cargo test --release -p railcurve --test axles experiment -- --ignored --nocapture`.
#[test]
#[ignore]
fn experiment_steady_variants() {
    use railcurve::runtime::solve::TrustNorm;
    let cache = TableCache::new();
    let case = balanced_case(experiment_deg()).unwrap();
    let models = experiment_models("rigid_frame_2 rigid_frame_4 rigid_frame_8 rigid_frame_16");
    for name in &models {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../models/examples/axles")
            .join(format!("{name}.rcm"));
        let asm = SetupSpec::file(path).build(&cache).unwrap();
        for (label, norm, radius, adaptive) in [
            ("2-norm, 100", TrustNorm::Euclidean, 100.0, false),
            ("max-norm, 100", TrustNorm::Max, 100.0, false),
            ("2-norm, adapt", TrustNorm::Euclidean, 100.0, true),
            ("2-norm, adapt1", TrustNorm::Euclidean, 1.0, true),
            ("max, adapt", TrustNorm::Max, 100.0, true),
            ("max, adapt1", TrustNorm::Max, 1.0, true),
        ] {
            let mut s = SteadySettings::default();
            s.newton.trust_norm = norm;
            s.newton.initial_trust_radius = radius;
            s.newton.adaptive_scaling = adaptive;
            let t = std::time::Instant::now();
            let r = solve(asm.model.as_ref(), &asm.contact, &case, None, &s).unwrap();
            println!(
                "{name:<16} {label:<14} {:>4} iterations {:>3} solves {:>8.1} ms  rejected {:>4}  {}",
                r.iterations,
                r.continuation_steps,
                t.elapsed().as_secs_f64() * 1e3,
                r.statistics.rejected_steps,
                r.status
            );
        }
    }
}

/// Experiment (not part of the suite): where the fast QR alone fails.
#[test]
#[ignore]
fn experiment_fast_qr() {
    let cache = TableCache::new();
    let models = experiment_models(
        "rigid_frame_8 rigid_frame_10 rigid_frame_12 rigid_frame_16 chain_8 chain_16",
    );
    let fast = EigenSettings {
        dense_fallback: false,
        ..EigenSettings::default()
    };
    for name in &models {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../models/examples/axles")
            .join(format!("{name}.rcm"));
        let asm = SetupSpec::file(path).build(&cache).unwrap();
        let lc = LinearContact::local(&asm.contact);
        for eq in [
            Equilibrium::Tangent,
            Equilibrium::Curve {
                curvature: 1.0 / 500.0,
                cant: 0.0,
            },
        ] {
            let mut line = format!(
                "{name:<16} {:<8}",
                if eq == Equilibrium::Tangent {
                    "tangent"
                } else {
                    "R500"
                }
            );
            for v in [0.2, 0.5, 1.0, 2.0, 3.0, 5.0, 10.0] {
                let s = match system_at(
                    asm.model.as_ref(),
                    &lc,
                    eq,
                    v,
                    None,
                    &LinearSettings::default(),
                ) {
                    Ok((sys, _)) => {
                        let a = sys.state_matrix().unwrap();
                        match spectrum(&a, &fast) {
                            Ok(_) => "ok".to_string(),
                            Err(_) => match spectrum(&a, &EigenSettings::default()) {
                                Ok(sp) => format!("FAIL/{:?}", sp.solver),
                                Err(_) => "FAIL/all".into(),
                            },
                        }
                    }
                    Err(_) => "eq-fail".into(),
                };
                line += &format!(" {v}:{s}");
            }
            println!("{line}");
        }
    }
}

/// Experiment (not part of the suite): the cold steady solve against a curvature (and cant)
/// continuation from tangent track in `K` equal steps, each solve warm-started from the
/// previous one. `K=1` is the direct solve. Prints the total iterations and rejected steps.
/// `cargo test --release -p railcurve --test axles experiment_cold -- --ignored --nocapture`.
#[test]
#[ignore]
fn experiment_cold_start_continuation() {
    let cache = TableCache::new();
    let case = balanced_case(1.0).unwrap();
    let models = experiment_models(
        "rigid_frame_2 rigid_frame_4 rigid_frame_8 rigid_frame_16 chain_4 chain_8 chain_16",
    );
    for name in &models {
        let asm = model(name, &cache);
        let m = asm.model.as_ref();
        let mut line = format!("{name:<16}");
        for k in [1usize, 2, 3, 4, 8] {
            let (mut its, mut rej) = (0, 0);
            let mut z: Option<Vec<f64>> = None;
            let mut ok = true;
            for s in 1..=k {
                let l = s as f64 / k as f64;
                let c = railcurve::steady::CurveCase {
                    curvature: case.curvature * l,
                    cant: case.cant * l,
                    speed: case.speed,
                };
                let r = solve(
                    m,
                    &asm.contact,
                    &c,
                    z.as_deref(),
                    &SteadySettings::default(),
                )
                .unwrap();
                its += r.statistics.iterations;
                rej += r.statistics.rejected_steps;
                ok &= r.converged;
                z = Some(r.z());
            }
            line += &format!(
                "  K={k}: {its:>3} it {rej:>3} rej{}",
                if ok { "" } else { " FAIL" }
            );
        }
        println!("{line}");
    }
}

/// Experiment (not part of the suite): the cold steady solve from displaced starts, every
/// wheelset moved outward by `y0` (the library's own multi-start uses 2–12 mm), against the
/// centred start. Prints the iterations (and solves, if the direct one failed).
#[test]
#[ignore]
fn experiment_cold_start_displaced() {
    use railcurve::runtime::DofKind;
    let cache = TableCache::new();
    let case = balanced_case(experiment_deg()).unwrap();
    let models = experiment_models(
        "rigid_frame_2 rigid_frame_4 rigid_frame_8 rigid_frame_16 chain_4 chain_8 chain_16",
    );
    for name in &models {
        let asm = model(name, &cache);
        let m = asm.model.as_ref();
        let info = m.info();
        let mut line = format!("{name:<16}");
        for mm in [0.0, 1.0, 2.0, 4.0, 6.0, 8.0] {
            let z: Vec<f64> = info
                .dofs
                .iter()
                .map(|d| {
                    if d.kind == DofKind::Lateral && info.bodies[d.body].wheelset {
                        case.outward() * mm * 1e-3
                    } else {
                        0.0
                    }
                })
                .collect();
            let r = solve(m, &asm.contact, &case, Some(&z), &SteadySettings::default()).unwrap();
            line += &format!(
                "  {mm} mm: {:>3} it/{:>2}{}",
                r.statistics.iterations,
                r.continuation_steps,
                if r.converged { "" } else { " FAIL" }
            );
        }
        println!("{line}");
    }
}

/// Experiment (not part of the suite): the cold start by pseudo-transient continuation
/// against plain Newton, every model and curve (`MODELS`, the scaling models or built-ins as
/// `b:MODEL:WHEEL` on worn rail; `DEGS`, default `1 2 4`; `TOL`, the residual tolerance;
/// `NOFALLBACK`, no pseudo-transient fallback after a failed Newton solve): iterations, solves,
/// single-run times and the largest difference of the two solutions relative to the largest
/// unknown. `cargo test --release -p railcurve --test axles experiment_cold_start_pseudo --
/// --ignored --nocapture`.
#[test]
#[ignore]
fn experiment_cold_start_pseudo_transient() {
    use railcurve::steady::ColdStart;
    let cache = TableCache::new();
    let models = experiment_models(
        "rigid_frame_2 rigid_frame_4 rigid_frame_8 rigid_frame_16 chain_4 chain_8 chain_16",
    );
    let degs: Vec<f64> = std::env::var("DEGS")
        .unwrap_or_else(|_| "1 2 4".into())
        .split_whitespace()
        .map(|s| s.parse().unwrap())
        .collect();
    for &deg in &degs {
        let case = balanced_case(deg).unwrap();
        for name in &models {
            let asm = if let Some(b) = name.strip_prefix("b:") {
                let (mname, wheel) = b.split_once(':').unwrap();
                SetupSpec::builtin(mname)
                    .contact("wheel", wheel)
                    .contact("rail", "worn-aar")
                    .build(&cache)
                    .unwrap()
            } else {
                model(name, &cache)
            };
            let m = asm.model.as_ref();
            let run = |cold| {
                let mut s = SteadySettings {
                    cold_start: cold,
                    pseudo_transient_fallback: std::env::var("NOFALLBACK").is_err(),
                    ..SteadySettings::default()
                };
                if let Some(tol) = std::env::var("TOL").ok().and_then(|t| t.parse().ok()) {
                    s.newton.residual_tol = tol;
                }
                let t = std::time::Instant::now();
                let r = solve(m, &asm.contact, &case, None, &s).unwrap();
                (r, t.elapsed().as_secs_f64() * 1e3)
            };
            let (rn, tn) = run(ColdStart::Newton);
            let (rp, tp) = run(ColdStart::PseudoTransient);
            let mut line = format!(
                "{deg}° {name:<28} newton {:>4} it/{:>2} {:>7.2} ms {:<5} | ptc {:>4} it/{:>2} ({} ptc) {:>7.2} ms {:<5}",
                rn.iterations,
                rn.continuation_steps,
                tn,
                rn.converged,
                rp.iterations,
                rp.continuation_steps,
                rp.statistics.pseudo_transient_steps,
                tp,
                rp.converged
            );
            if rn.converged && rp.converged {
                let rel = common::relative_difference(&rn.z(), &rp.z());
                line += &format!(" diff {rel:.1e}");
            }
            println!("{line}");
        }
    }
}

/// The linear settings with the windowed spectrum (shift-and-invert Krylov–Schur on the sparse
/// pencil, `railcurve_runtime::stability::krylov`) at its defaults.
fn windowed_settings() -> LinearSettings {
    let mut s = LinearSettings::default();
    let mut k = ShiftInvertSettings::default();
    // Experiments only: `KWANTED`, `KSUBSPACE`, `KTOL` override the defaults.
    let env = |name: &str| std::env::var(name).ok().and_then(|v| v.parse::<f64>().ok());
    if let Some(x) = env("KWANTED") {
        k.wanted = x as usize;
    }
    if let Some(x) = env("KSUBSPACE") {
        k.subspace = x as usize;
    }
    if let Some(x) = env("KTOL") {
        k.tolerance = x;
    }
    if let Some(x) = env("KMAXWANTED") {
        k.max_wanted = x as usize;
    }
    s.critical.spectrum = SpectrumMethod::ShiftInvert(k);
    s
}

/// The windowed spectrum on 8 and 16 axles (rigid frame and chain of trucks) at 0.2–100 m/s:
/// where it covers its window, every eigenvalue of the dense spectrum in the window is found and
/// every eigenvalue found is one of the dense spectrum's, to 1e-9 relative, and the rightmost
/// oscillatory eigenvalue is the dense one's; where it cannot (walking speed, a dense cluster
/// of creep modes near the origin), it says so. Prints what it did.
#[test]
fn windowed_spectrum_matches_the_dense_one_on_many_axles() {
    let cache = TableCache::new();
    // Shifts repeated with up to 16 eigenvalues wanted, so that the clusters are covered.
    let ks = ShiftInvertSettings {
        max_wanted: 16,
        ..ShiftInvertSettings::default()
    };
    let wmin = 2.0 * std::f64::consts::PI * 1e-3;
    let mut covered = 0;
    for name in ["rigid_frame_8", "rigid_frame_16", "chain_8", "chain_16"] {
        let asm = model(name, &cache);
        for v in [0.2, 1.0, 5.0, 10.0, 30.0, 60.0, 100.0] {
            let sys = linear_system(&asm, v);
            let a = sys.state_matrix().unwrap();
            let sp = spectrum(&a, &EigenSettings::default()).unwrap();
            // 1e-9 against the fast QR; a fallback's backward error is up to 1e-10 ‖A‖ (the
            // normwise QR on the nearly defective clusters at walking speed), and its
            // eigenvalues there are good to about 1e-6 only.
            let tol = if sp.solver == EigenSolver::FastQr {
                1e-9
            } else {
                1e-6
            };
            let dense: Vec<Complex<f64>> =
                sp.eigenvalues.into_iter().filter(|z| z.im >= 0.0).collect();
            let w = krylov::rightmost(&sys, &ks, 1e-3, None).unwrap();
            let near = |z: Complex<f64>, set: &[Complex<f64>]| {
                set.iter().any(|x| (x - z).norm() <= tol * z.norm() + 1e-12)
            };
            // The oscillatory ones (the real ones near the origin at walking speed sit in
            // nearly defective clusters that neither solver resolves to 1e-9, and the
            // critical-speed search does not use them). One that differs from the dense
            // spectrum's by more lies in a cluster of nearly equal modes (the identical trucks
            // of the chain, whose eigenvalues are ill-conditioned): it must then be an
            // eigenvalue to the backward error of the QR itself, σ_min(A − λI) ≤ 1e-12 ‖A‖,
            // and a dense eigenvalue lie within 1e-6 of it.
            let mut by_residual = 0;
            for z in w.eigenvalues.iter().filter(|z| z.im > wmin) {
                if !near(*z, &dense) {
                    let r = eigen_residual(&a, *z);
                    assert!(
                        r <= 1e-12 && dense.iter().any(|x| (x - z).norm() <= 1e-6 * z.norm()),
                        "{name} at {v} m/s: {z} is not an eigenvalue (residual {r:e})"
                    );
                    by_residual += 1;
                }
            }
            // Those outside the window converge at the square root of the tolerance only.
            for z in w.outside.iter().filter(|z| z.im > wmin) {
                assert!(
                    dense.iter().any(|x| (x - z).norm() <= 1e-4 * z.norm()),
                    "{name} at {v} m/s: {z} (outside) is not an eigenvalue"
                );
            }
            let Some(window) = w.window else {
                println!(
                    "{name} at {v} m/s: window not covered ({} shifts)",
                    w.shifts
                );
                continue;
            };
            covered += 1;
            let inside: Vec<Complex<f64>> = dense
                .iter()
                .copied()
                .filter(|z| window.contains(*z) && z.im > wmin)
                .collect();
            for z in &inside {
                let found = near(*z, &w.eigenvalues)
                    || (by_residual > 0
                        && w.eigenvalues
                            .iter()
                            .any(|x| (x - z).norm() <= 1e-6 * z.norm()));
                assert!(found, "{name} at {v} m/s: {z} missed");
            }
            let top = |set: &[Complex<f64>]| {
                set.iter()
                    .copied()
                    .filter(|z| z.im > wmin && window.contains(*z))
                    .max_by(|x, y| x.re.total_cmp(&y.re))
                    .unwrap()
            };
            let (tw, td) = (top(&w.eigenvalues), top(&dense));
            assert!(
                (tw - td).norm() <= tol * td.norm(),
                "{name} at {v} m/s: rightmost {tw} vs {td}"
            );
            // The window holds the rightmost oscillatory eigenvalue below its frequency cap.
            let all_top = dense
                .iter()
                .copied()
                .filter(|z| {
                    z.im > wmin && z.im <= 2.0 * std::f64::consts::PI * window.max_frequency_hz
                })
                .max_by(|x, y| x.re.total_cmp(&y.re))
                .unwrap();
            assert_eq!(all_top, td, "{name} at {v} m/s");
            println!(
                "{name} at {v} m/s: rightmost {tw:.6}, {} eigenvalues in Re [{:.2}, {:.2}] × [0, {} Hz] ({by_residual} checked by residual), {} shifts, {} solves",
                w.eigenvalues.len(),
                window.real_from,
                window.real_to,
                window.max_frequency_hz,
                w.shifts,
                w.solves
            );
        }
    }
    assert!(covered >= 20, "only {covered} of 28 windows covered");
}

/// The critical speed by the windowed spectrum equals the dense one to 1e-8 m/s on 8 and 16
/// axles (rigid frame and chain of trucks, 0.2–100 m/s and 1–100 m/s), with the same outcome,
/// and the report names the window searched.
#[test]
fn windowed_critical_speed_equals_the_dense_one() {
    let cache = TableCache::new();
    for name in ["rigid_frame_8", "rigid_frame_16", "chain_8", "chain_16"] {
        let asm = model(name, &cache);
        let lc = LinearContact::local(&asm.contact);
        for v_min in [0.2, 1.0] {
            let run = |s: &LinearSettings| {
                critical_speed(
                    asm.model.as_ref(),
                    &lc,
                    Equilibrium::Tangent,
                    v_min,
                    100.0,
                    s,
                )
                .unwrap()
            };
            let (d, w) = (run(&LinearSettings::default()), run(&windowed_settings()));
            println!(
                "{name} from {v_min} m/s: dense {:?} {:?} ({} spectra); windowed {:?} {:?} ({} spectra, {} windowed, {} fell back), window {:?}",
                d.status,
                d.critical_speed_mps,
                d.statistics.eigen_solves,
                w.status,
                w.critical_speed_mps,
                w.statistics.eigen_solves,
                w.statistics.windowed_spectra,
                w.statistics.window_fallbacks,
                w.spectrum_window
            );
            assert_eq!(d.status, w.status, "{name} from {v_min} m/s");
            match (d.critical_speed_mps, w.critical_speed_mps) {
                (Some(a), Some(b)) => assert!((a - b).abs() <= 1e-8, "{name}: {a} vs {b}"),
                (None, None) => {}
                other => panic!("{name} from {v_min} m/s: {other:?}"),
            }
            assert!(
                w.statistics.windowed_spectra > 0,
                "{name}: {:?}",
                w.statistics
            );
            let window = w.spectrum_window.expect("a window");
            assert_eq!(window.max_frequency_hz, 20.0);
            assert_eq!(d.spectrum_window, None);
        }
    }
}

/// Experiment (not part of the suite): the critical-speed time by the dense and the windowed
/// spectrum per model, alternating (the benches' `critical_speed` rows are the measurement).
#[test]
#[ignore]
fn experiment_windowed_critical_speed_time() {
    let cache = TableCache::new();
    for name in
        &experiment_models("rigid_frame_4 rigid_frame_8 rigid_frame_16 chain_4 chain_8 chain_16")
    {
        // A path (`….rcm`) for a model written elsewhere by `gen.sh` (N = 32, 64).
        let asm = if name.ends_with(".rcm") {
            SetupSpec::file(PathBuf::from(name)).build(&cache).unwrap()
        } else {
            model(name, &cache)
        };
        let lc = LinearContact::local(&asm.contact);
        let mut times = [Vec::new(), Vec::new()];
        for _ in 0..15 {
            for (k, s) in [LinearSettings::default(), windowed_settings()]
                .iter()
                .enumerate()
            {
                let t = std::time::Instant::now();
                let r =
                    critical_speed(asm.model.as_ref(), &lc, Equilibrium::Tangent, 1.0, 100.0, s)
                        .unwrap();
                times[k].push(t.elapsed().as_secs_f64() * 1e3);
                assert!(r.status.is_result());
            }
        }
        for t in &mut times {
            t.sort_by(f64::total_cmp);
        }
        println!(
            "{name}: dense {:.3} ms, windowed {:.3} ms",
            times[0][7], times[1][7]
        );
    }
}
