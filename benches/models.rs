//! Suite 1 of issue 14, model evaluation per model (criterion): for each model of
//! `support::MODELS` (wheelset, the four truck types with half carbody, the generic truck, the
//! full conventional vehicle, the three-axle example), at its steady equilibrium in a 10° curve
//! with 6 in superelevation at balance speed (AAR 1:20 wheel on worn rail):
//!
//! * `forces`: `f(q, q̇, u)`, generated and interpreted;
//! * `jacobians`: `f`, `∂f/∂q`, `∂f/∂q̇` — generated, interpreted, and a central
//!   finite-difference Jacobian over the generated forces (`4 n` force evaluations);
//! * `steady_jacobian`: the steady residual with its Jacobian, generated and interpreted, and
//!   generated with the real wheel/rail blocks installed (what one Newton iteration of a steady
//!   solve pays for its evaluation; alternating between two points, so that the blocks' memo of
//!   identical evaluations does not answer).
//!
//! Everything but the last runs with a linear stand-in for every contact block
//! (`support::stand_in`), so that the model code itself is measured. Before measuring, each
//! model prints its DOF count, the operations of its generated `forces` and `jacobians` after
//! CSE (`railcurve::codegen::emit::operation_counts`) and those functions' times measured side
//! by side (`support::time_ns`, median of 15 batches): operations per ns, and the
//! interpreter's and the finite differences' ratios.
//!
//! Run `cargo bench --bench models` (`RAILCURVE_BENCH_QUICK=1` for the quick mode).

#[path = "support/mod.rs"]
mod support;

use criterion::{criterion_group, criterion_main, Criterion};
use railcurve::codegen::emit::{operation_counts, EmitOptions};
use railcurve::runtime::Model;
use railcurve::steady::{inputs, solve, SteadySettings};
use railcurve::studies::balanced_case;
use railcurve::{InterpretedModel, TableCache};
use std::hint::black_box;
use support::{show_ns, time_ns};

/// A central finite-difference `∂f/∂q`, `∂f/∂q̇` over `m`'s forces (step 1e-6 relative, at
/// least 1e-8), with `f` at the point; `fp`, `fm` are scratch vectors of length `n`.
#[allow(clippy::too_many_arguments)]
fn fd_jacobians(
    m: &dyn Model,
    q: &mut [f64],
    qd: &mut [f64],
    u: &[f64],
    f: &mut [f64],
    dfdq: &mut [f64],
    dfdqd: &mut [f64],
    fp: &mut [f64],
    fm: &mut [f64],
) {
    let n = q.len();
    m.forces(q, qd, u, f).unwrap();
    for rate in [false, true] {
        for j in 0..n {
            let x0 = if rate { qd[j] } else { q[j] };
            let h = (1e-6 * x0.abs()).max(1e-8);
            for (v, out) in [(x0 + h, &mut *fp), (x0 - h, &mut *fm)] {
                if rate {
                    qd[j] = v;
                } else {
                    q[j] = v;
                }
                m.forces(q, qd, u, out).unwrap();
            }
            if rate {
                qd[j] = x0;
            } else {
                q[j] = x0;
            }
            let jac = if rate { &mut *dfdqd } else { &mut *dfdq };
            for i in 0..n {
                jac[i * n + j] = (fp[i] - fm[i]) / (2.0 * h);
            }
        }
    }
}

fn bench(c: &mut Criterion<support::Clock>) {
    let cache = TableCache::new();
    let case = balanced_case(10.0).unwrap();
    for &name in support::MODELS {
        let b = railcurve::models::find(name).unwrap();
        let program = b.program().unwrap();
        let ops = operation_counts(&program, EmitOptions::default());
        // The equilibrium on the real contact, the point every evaluation is made at.
        let real = support::build(name, "aar-1in20", &cache);
        let m_real = real.model.as_ref();
        let u = inputs(m_real, &case).unwrap();
        let r = solve(
            m_real,
            &real.contact,
            &case,
            None,
            &SteadySettings::default(),
        )
        .unwrap();
        let z = if r.converged {
            r.z()
        } else {
            println!("{name}: steady solve {}; evaluating at 1 mm", r.status);
            support::state(m_real).0
        };
        let (q, qd) = m_real.split_steady(&z);
        let mut generated = (b.build)();
        generated.set_param_values(&m_real.param_values()).unwrap();
        support::with_stand_ins(generated.as_mut());
        let mut interpreted = InterpretedModel::from_program(program);
        interpreted
            .set_param_values(&m_real.param_values())
            .unwrap();
        support::with_stand_ins(&mut interpreted);
        let gen: &dyn Model = generated.as_ref();
        let int: &dyn Model = &interpreted;
        let n = gen.info().n_dof();
        let (mut f, mut a, mut bm) = (vec![0.0; n], vec![0.0; n * n], vec![0.0; n * n]);
        let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
        let (mut qv, mut qdv) = (q.clone(), qd.clone());

        // Side by side, for the printed ratios.
        let tf_gen = time_ns(|| gen.forces(black_box(&q), &qd, &u, &mut f).unwrap());
        let tf_int = time_ns(|| int.forces(black_box(&q), &qd, &u, &mut f).unwrap());
        let tj_gen = time_ns(|| {
            gen.jacobians(black_box(&q), &qd, &u, &mut f, &mut a, &mut bm)
                .unwrap()
        });
        let tj_int = time_ns(|| {
            int.jacobians(black_box(&q), &qd, &u, &mut f, &mut a, &mut bm)
                .unwrap()
        });
        let tj_fd = time_ns(|| {
            fd_jacobians(
                gen, &mut qv, &mut qdv, &u, &mut f, &mut a, &mut bm, &mut fp, &mut fm,
            )
        });
        println!(
            "{name}: {n} DOFs; forces {} ops ({} add, {} mul, {} div, {} other) in {} \
             ({:.2} ops/ns), interpreted {} ({:.1}x); jacobians {} ops in {} ({:.2} ops/ns), \
             interpreted {} ({:.1}x), central differences {} ({:.1}x)",
            ops.forces.total(),
            ops.forces.add,
            ops.forces.mul,
            ops.forces.div,
            ops.forces.other,
            show_ns(tf_gen),
            ops.forces.total() as f64 / tf_gen,
            show_ns(tf_int),
            tf_int / tf_gen,
            ops.jacobians.total(),
            show_ns(tj_gen),
            ops.jacobians.total() as f64 / tj_gen,
            show_ns(tj_int),
            tj_int / tj_gen,
            show_ns(tj_fd),
            tj_fd / tj_gen,
        );

        let mut g = c.benchmark_group(format!("model_{name}"));
        g.bench_function("forces_generated", |bch| {
            bch.iter(|| gen.forces(black_box(&q), &qd, &u, &mut f).unwrap())
        });
        g.bench_function("forces_interpreted", |bch| {
            bch.iter(|| int.forces(black_box(&q), &qd, &u, &mut f).unwrap())
        });
        g.bench_function("jacobians_generated", |bch| {
            bch.iter(|| {
                gen.jacobians(black_box(&q), &qd, &u, &mut f, &mut a, &mut bm)
                    .unwrap()
            })
        });
        g.bench_function("jacobians_interpreted", |bch| {
            bch.iter(|| {
                int.jacobians(black_box(&q), &qd, &u, &mut f, &mut a, &mut bm)
                    .unwrap()
            })
        });
        g.bench_function("jacobians_central_differences", |bch| {
            bch.iter(|| {
                fd_jacobians(
                    gen, &mut qv, &mut qdv, &u, &mut f, &mut a, &mut bm, &mut fp, &mut fm,
                )
            })
        });
        let mut drdz = vec![0.0; n * n];
        g.bench_function("steady_jacobian_generated", |bch| {
            bch.iter(|| {
                gen.steady_jacobian(black_box(&z), &u, &mut f, &mut drdz)
                    .unwrap()
            })
        });
        g.bench_function("steady_jacobian_interpreted", |bch| {
            bch.iter(|| {
                int.steady_jacobian(black_box(&z), &u, &mut f, &mut drdz)
                    .unwrap()
            })
        });
        // Alternating between the equilibrium and a point 1e-9 (relative) off it: the
        // wheel/rail block reuses its thread's last Jacobian evaluation for identical inputs,
        // which repeating one point would time for a one-wheelset model.
        let z2: Vec<f64> = z.iter().map(|x| x * (1.0 + 1e-9) + 1e-12).collect();
        let points = [&z, &z2];
        let mut turn = 0;
        g.bench_function("steady_jacobian_generated_real_contact", |bch| {
            bch.iter(|| {
                turn ^= 1;
                m_real
                    .steady_jacobian(black_box(points[turn]), &u, &mut f, &mut drdz)
                    .unwrap()
            })
        });
        g.finish();
    }
}

criterion_group! {
    name = benches;
    config = support::config();
    targets = bench
}
criterion_main!(benches);
