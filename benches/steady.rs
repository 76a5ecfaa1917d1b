//! Suite 3 of issue 14, steady curving solves (criterion), of the conventional truck with half
//! carbody on its default deck in a 10° curve with 6 in superelevation at balance speed:
//!
//! * `steady`: two-point contact (AAR 1:20 wheel on worn rail) and single-point contact
//!   (Heumann wheel on worn rail), each solved
//!   - `cold`: from the library's default start (no initial state: direct Newton from the
//!     centred state, then its fall-backs if needed), what a single `railcurve steady` pays;
//!   - `warm_start_sweep_step`: from the previous point of a sweep — the solution at primary
//!     longitudinal stiffness `k_px`, solved at `1.05 k_px`;
//!   - and, two-point only, `from_1pc_perturbed_state`: from the solution with every unknown
//!     scaled by 1.01;
//! * `sweep`: the primary-stiffness sweep, 4 curves (2.5°, 5°, 10°, 20°) × 50 values of `k_px`
//!   (log-spaced over three decades) × 2 profiles, warm-started along each curve, one thread.
//!
//! Before the groups, the two-point warm step is taken apart and printed: its Newton work
//! (iterations, residual and Jacobian evaluations) and the time of each part measured alone
//! (one residual, one residual with Jacobian, the contact report of the equilibrium, the whole
//! solve), on the suite's clock.
//!
//! Run `cargo bench --bench steady` (`RAILCURVE_BENCH_QUICK=1` for the quick mode).

#[path = "support/mod.rs"]
mod support;

use criterion::{criterion_group, criterion_main, Criterion};
use railcurve::setup::Assembly;
use railcurve::steady::{solve, SteadySettings};
use railcurve::studies::balanced_case;
use railcurve::TableCache;
use std::hint::black_box;
use support::{build, show_ns, time_ns};

/// The work and the cost of the parts of one warm-started solve (see the module docs).
fn breakdown(a: &Assembly, case: &railcurve::steady::CurveCase, z: &[f64]) {
    let m = a.model.as_ref();
    let settings = SteadySettings::default();
    let r = solve(m, &a.contact, case, Some(z), &settings).unwrap();
    let s = &r.statistics;
    let u = railcurve::steady::inputs(m, case).unwrap();
    let n = m.info().n_dof();
    let (mut res, mut jac) = (vec![0.0; n], vec![0.0; n * n]);
    let t_res = time_ns(|| m.steady_residual(black_box(z), &u, &mut res).unwrap());
    let t_jac = time_ns(|| {
        m.steady_jacobian(black_box(z), &u, &mut res, &mut jac)
            .unwrap()
    });
    let (q, qd) = m.split_steady(z);
    let xs = m.external_inputs(&q, &qd, &u).unwrap();
    let blocks: Vec<_> = m
        .info()
        .externals
        .iter()
        .map(|slot| a.contact.block_for(slot).unwrap())
        .collect();
    let t_report = time_ns(|| {
        for (b, x) in blocks.iter().zip(&xs) {
            black_box(b.evaluate_patches(black_box(x)).unwrap());
        }
    });
    let t_solve = time_ns(|| solve(m, &a.contact, case, Some(black_box(z)), &settings).unwrap());
    println!(
        "two-point warm step ({}): {} iterations, {} residual and {} Jacobian evaluations ({} \
         more unused), {} factorisations; residual {}, residual + Jacobian {}, contact report {}, whole solve {} \
         ({} of it outside the evaluations and the report); lead wheelset y = {:.15e} m",
        support::Clock::from_env().name(),
        s.iterations,
        s.residual_evals,
        s.jacobian_evals,
        s.unused_jacobians,
        s.factorisations,
        show_ns(t_res),
        show_ns(t_jac),
        show_ns(t_report),
        show_ns(t_solve),
        show_ns(
            t_solve
                - s.residual_evals as f64 * t_res
                - (s.jacobian_evals + s.unused_jacobians) as f64 * t_jac
                - t_report
        ),
        r.lead().map_or(f64::NAN, |w| w.lateral_m),
    );
}

fn bench(c: &mut Criterion<support::Clock>) {
    let cache = TableCache::new();
    let case = balanced_case(10.0).unwrap();
    let settings = SteadySettings::default();
    let mut g = c.benchmark_group("steady");
    for (contact, wheel, two_point) in [
        ("two_point", "aar-1in20", true),
        ("single_point", "heumann", false),
    ] {
        let a = build("conventional", wheel, &cache);
        let (m, setup) = (a.model.as_ref(), &a.contact);
        let base = solve(m, setup, &case, None, &settings).unwrap();
        assert!(base.converged, "{wheel}: {}", base.status);
        assert_eq!(base.wheelsets[0].two_point, two_point, "{wheel}");
        let z = base.z();
        g.bench_function(format!("conventional_{contact}_cold"), |b| {
            b.iter(|| solve(m, setup, black_box(&case), None, &settings).unwrap())
        });
        // A sweep's step: the previous point's solution, k_px 5 % higher.
        let mut a2 = build("conventional", wheel, &cache);
        let k_px = railcurve::contracts::param(a2.model.as_ref(), "k_px").unwrap();
        a2.set_param("k_px", 1.05 * k_px).unwrap();
        let (m2, setup2) = (a2.model.as_ref(), &a2.contact);
        if two_point {
            breakdown(&a2, &case, &z);
        }
        g.bench_function(
            format!("conventional_{contact}_warm_start_sweep_step"),
            |b| b.iter(|| solve(m2, setup2, &case, Some(black_box(&z)), &settings).unwrap()),
        );
        if two_point {
            let near: Vec<f64> = z.iter().map(|v| 1.01 * v).collect();
            g.bench_function(
                format!("conventional_{contact}_from_1pc_perturbed_state"),
                |b| b.iter(|| solve(m, setup, &case, Some(black_box(&near)), &settings).unwrap()),
            );
        }
    }
    g.finish();

    let mut g = c.benchmark_group("sweep");
    g.sample_size(10);
    g.bench_function("kpx_4_curves_x_50_values_x_2_profiles_one_thread", |b| {
        b.iter(|| {
            let mut n = 0;
            for wheel in ["aar-1in20", "heumann"] {
                let Assembly {
                    model: mut m,
                    contact: setup,
                    ..
                } = build("conventional", wheel, &cache);
                let k = m.info().param_index("k_px").unwrap();
                for deg in [2.5, 5.0, 10.0, 20.0] {
                    let case = balanced_case(deg).unwrap();
                    let mut warm: Option<Vec<f64>> = None;
                    for i in 0..50 {
                        let mut p = m.param_values();
                        p[k] = 1.46e5 * (1000f64).powf(i as f64 / 49.0);
                        m.set_param_values(&p).unwrap();
                        let r =
                            solve(m.as_ref(), &setup, &case, warm.as_deref(), &settings).unwrap();
                        if r.converged {
                            warm = Some(r.z());
                            n += 1;
                        }
                    }
                }
            }
            n
        })
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = support::config();
    targets = bench
}
criterion_main!(benches);
