//! Speed of the analyses on real models with the real wheel/rail contact (criterion).
//!
//! * contact: one wheel/rail block evaluation (both wheels: geometry lookup + Hertz + Kalker +
//!   SHE law) with and without its 7×13 Jacobian;
//! * steady: a warm-started steady solve of the conventional truck in two-point contact (10°
//!   curve, AAR 1:20 wheel on worn rail), from the previous point of a sweep and from a
//!   perturbed state;
//! * critical_speed: the linear critical speed of the conventional truck and the full vehicle
//!   (tangent track, 1…150 m/s, default settings), and the eigenvalues of their state matrices
//!   by railcurve's eigenvalue-only QR and by nalgebra's Schur form;
//! * sweep: the primary-stiffness sweep, 4 curves × 50 values × 2 profiles, on one thread.
//!
//! Run `cargo bench --bench analysis` (`-- --quick` for a short run).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use railcurve::runtime::contact::block::input;
use railcurve::runtime::ExternalBlock;
use railcurve::setup::{Assembly, SetupSpec, TableCache};
use railcurve::steady::{solve, SteadySettings};
use railcurve::studies::balanced_case;

/// A built-in model on its default deck with `wheel` on worn AAR rail.
fn build(model: &str, wheel: &str, cache: &TableCache) -> Assembly {
    SetupSpec::builtin(model)
        .contact("wheel", wheel)
        .contact("rail", "worn-aar")
        .build(cache)
        .unwrap()
}

fn bench(c: &mut Criterion) {
    let cache = TableCache::new();
    let a = build("conventional", "aar-1in20", &cache);
    let (m, setup) = (&a.model, &a.contact);
    let case = balanced_case(10.0).unwrap();
    let base = solve(m.as_ref(), setup, &case, None, &SteadySettings::default()).unwrap();
    assert!(base.converged && base.wheelsets[0].two_point);
    let z: Vec<f64> = base.z();

    let block = setup.block_for(&m.info().externals[0]).unwrap();
    let mut x = [0.0; 13];
    x[input::Y] = 6.0e-3;
    x[input::YAW] = 8e-3;
    x[input::SPEED] = case.speed;
    x[input::CURVATURE] = case.curvature;
    x[input::LOAD_LEFT] = 60e3;
    x[input::LOAD_RIGHT] = 50e3;
    let mut y = [0.0; 7];
    let mut j = [0.0; 91];
    let mut g = c.benchmark_group("contact_block_both_wheels");
    g.bench_function("outputs", |b| {
        b.iter(|| block.eval(black_box(&x), &mut y, None).unwrap())
    });
    g.bench_function("outputs_and_jacobian", |b| {
        b.iter(|| block.eval(black_box(&x), &mut y, Some(&mut j)).unwrap())
    });
    g.finish();

    // The per-wheel figure: geometry lookup plus creep law with derivatives (the tread
    // patch, SHE law), without the Hertz ellipse and Kalker coefficients of the full block.
    {
        use railcurve::runtime::contact::creep::{CreepLaw, Creepages, PatchInput};
        use railcurve::runtime::contact::hertz::{hertz, Material};
        use railcurve::runtime::contact::kalker::creep_coefficients;
        let mat = Material::default();
        let h = hertz(0.5 / 0.46, 0.5 / 0.3, 60e3, &mat).unwrap();
        let f = creep_coefficients(h.a, h.b, mat.shear_modulus(), mat.poisson_ratio).unwrap();
        let patch = PatchInput {
            normal_force: 60e3,
            a: h.a,
            b: h.b,
            coefficients: f,
            friction: 0.5,
            poisson_ratio: mat.poisson_ratio,
        };
        let cr = Creepages {
            xi: 2e-3,
            eta: -1e-3,
            phi: 0.1,
        };
        let table = setup.table().expect("table");
        let mut g = c.benchmark_group("contact_per_wheel");
        g.bench_function("geometry_lookup", |b| {
            b.iter(|| table.evaluate(black_box(5.3e-3)).unwrap())
        });
        g.bench_function("she_law_with_jacobian", |b| {
            b.iter(|| {
                CreepLaw::ShenHedrickElkins
                    .evaluate(black_box(&cr), black_box(&patch))
                    .unwrap()
            })
        });
        g.bench_function("hertz_ellipse", |b| {
            b.iter(|| hertz(black_box(1.087), black_box(1.6667), black_box(60e3), &mat).unwrap())
        });
        g.finish();
    }

    // A warm start as a sweep has it: the previous point's solution, primary longitudinal
    // stiffness 5 % higher.
    let mut g = c.benchmark_group("steady");
    let mut a2 = build("conventional", "aar-1in20", &cache);
    let k_px = railcurve::contracts::param(a2.model.as_ref(), "k_px").unwrap();
    a2.set_param("k_px", 1.05 * k_px).unwrap();
    let (m2, setup2) = (&a2.model, &a2.contact);
    g.bench_function("conventional_two_point_warm_start_sweep_step", |b| {
        b.iter(|| {
            solve(
                m2.as_ref(),
                setup2,
                &case,
                Some(black_box(&z)),
                &SteadySettings::default(),
            )
            .unwrap()
        })
    });
    let mut near = z.clone();
    for v in near.iter_mut() {
        *v *= 1.01;
    }
    g.bench_function("conventional_two_point_from_1pc_perturbed_state", |b| {
        b.iter(|| {
            solve(
                m.as_ref(),
                setup,
                &case,
                Some(black_box(&near)),
                &SteadySettings::default(),
            )
            .unwrap()
        })
    });
    g.finish();

    // Linear critical speed on tangent track (scan, mode tracking, Brent), truck and full vehicle.
    {
        use railcurve::linear::{critical_speed, Equilibrium, LinearContact, LinearSettings};
        let mut g = c.benchmark_group("critical_speed");
        g.sample_size(10);
        for model in ["conventional", "vehicle-conventional"] {
            let a = build(model, "aar-1in20", &cache);
            let m = &a.model;
            let lc = LinearContact::local(&a.contact);
            let settings = LinearSettings::default();
            // The eigenvalues of the state matrix at 50 m/s, railcurve's eigenvalue-only QR
            // against nalgebra's Schur form, measured in the same run.
            {
                use railcurve::linear::system_at;
                use railcurve::runtime::stability::{eigenvalues, EigenSettings};
                let (sys, _) =
                    system_at(m.as_ref(), &lc, Equilibrium::Tangent, 50.0, None, &settings)
                        .unwrap();
                let a = sys.state_matrix().unwrap();
                let es = EigenSettings::default();
                g.bench_function(format!("{model}_state_matrix_eigenvalues_hqr"), |bch| {
                    bch.iter(|| eigenvalues(black_box(&a), &es).unwrap())
                });
                g.bench_function(
                    format!("{model}_state_matrix_eigenvalues_nalgebra_schur"),
                    |bch| {
                        bch.iter(|| {
                            nalgebra::Schur::try_new(black_box(a.clone()), f64::EPSILON, 10_000)
                                .unwrap()
                                .complex_eigenvalues()
                        })
                    },
                );
            }
            g.bench_function(model, |bch| {
                bch.iter(|| {
                    critical_speed(m.as_ref(), &lc, Equilibrium::Tangent, 1.0, 150.0, &settings)
                        .unwrap()
                })
            });
        }
        g.finish();
    }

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
                        let r = solve(
                            m.as_ref(),
                            &setup,
                            &case,
                            warm.as_deref(),
                            &SteadySettings::default(),
                        )
                        .unwrap();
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

criterion_group!(benches, bench);
criterion_main!(benches);
