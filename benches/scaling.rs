//! Scaling with axle count (issue 14, suite 6): a long rigid frame on N = 2, 4, 8, 16 wheelsets
//! (`models/examples/axles/rigid_frame_N.rcm`, written in the DSL by replication of the
//! component `rigid_axle`), run-time models on the interpreter with the real wheel/rail contact
//! (the default `[contact]` settings). Per N:
//!
//! * `forces`: one force evaluation `f(q, q̇, u)` at the 1° steady equilibrium;
//! * `jacobian`: one steady Jacobian (residual and `∂r/∂z`, the one Newton uses);
//! * `dense_lu`: a dense LU with partial pivoting of the `n × n` steady Jacobian, as each Newton
//!   iteration factorises it (nalgebra's here, the same algorithm as the solver's in-place one:
//!   `O(n³)`);
//! * `newton_step`: one Newton iteration of the steady solve (Jacobian, scaling, partial-pivoting
//!   LU, dogleg, one trial residual) from the equilibrium displaced by 1 mm / 1 mrad;
//! * `steady_solve`: the cold steady solve of a 1° curve at its balance speed;
//! * `critical_speed`: the linear critical speed on tangent track, 1–100 m/s (default settings).
//!
//! After the criterion groups, each quantity is timed once more (median of repeated runs) and
//! the exponent `p` of `t ∝ N^p` is fitted by least squares on log-log and printed.
//!
//! Run `cargo bench --bench scaling` (`-- --quick` for a short run).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use railcurve::linear::{critical_speed, Equilibrium, LinearContact, LinearSettings};
use railcurve::runtime::solve::{steady as newton_steady, NewtonSettings};
use railcurve::setup::{Assembly, SetupSpec, TableCache};
use railcurve::steady::{inputs, solve, CurveCase, SteadySettings};
use railcurve::studies::balanced_case;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// The axle counts measured.
const AXLES: [usize; 4] = [2, 4, 8, 16];

fn model_path(n: usize) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../models/examples/axles")
        .join(format!("rigid_frame_{n}.rcm"))
}

/// Everything one axle count needs: the model with its contact, the case, its inputs and
/// equilibrium, and the displaced start of one Newton step.
struct Case {
    n: usize,
    asm: Assembly,
    case: CurveCase,
    u: Vec<f64>,
    z: Vec<f64>,
    displaced: Vec<f64>,
    newton: NewtonSettings,
    jac: nalgebra::DMatrix<f64>,
}

fn setup(n: usize, cache: &TableCache) -> Case {
    let asm = SetupSpec::file(model_path(n)).build(cache).unwrap();
    let case = balanced_case(1.0).unwrap();
    let m = asm.model.as_ref();
    let r = solve(m, &asm.contact, &case, None, &SteadySettings::default()).unwrap();
    assert!(r.converged, "{n} axles: {}", r.status);
    let z = r.z();
    let u = inputs(m, &case).unwrap();
    let info = m.info();
    let displaced: Vec<f64> = z
        .iter()
        .zip(&info.dofs)
        .map(|(v, d)| match d.kind {
            railcurve::runtime::DofKind::Spin => *v,
            _ => v + 1e-3,
        })
        .collect();
    let newton = NewtonSettings {
        max_iterations: 1,
        residual_scale: info.dofs.iter().map(|_| 1e5).collect(),
        unknown_scale: info.dofs.iter().map(|_| 1e-3).collect(),
        ..NewtonSettings::default()
    };
    let nd = info.n_dof();
    let mut rr = vec![0.0; nd];
    let mut jj = vec![0.0; nd * nd];
    m.steady_jacobian(&z, &u, &mut rr, &mut jj).unwrap();
    let jac = nalgebra::DMatrix::from_row_slice(nd, nd, &jj);
    Case {
        n,
        jac,
        asm,
        case,
        u,
        z,
        displaced,
        newton,
    }
}

type Op = fn(&Case);

fn forces(c: &Case) {
    let m = c.asm.model.as_ref();
    let nd = m.info().n_dof();
    let (q, qd) = m.split_steady(&c.z);
    let mut f = vec![0.0; nd];
    m.forces(black_box(&q), &qd, &c.u, &mut f).unwrap();
    black_box(&f);
}

fn jacobian(c: &Case) {
    let m = c.asm.model.as_ref();
    let nd = m.info().n_dof();
    let mut r = vec![0.0; nd];
    let mut j = vec![0.0; nd * nd];
    m.steady_jacobian(black_box(&c.z), &c.u, &mut r, &mut j)
        .unwrap();
    black_box(&j);
}

fn dense_lu(c: &Case) {
    let nd = c.jac.nrows();
    let lu = c.jac.clone().lu();
    black_box(lu.u()[(nd - 1, nd - 1)]);
}

fn newton_step(c: &Case) {
    let rep = newton_steady(
        c.asm.model.as_ref(),
        black_box(&c.displaced),
        &c.u,
        &c.newton,
    )
    .unwrap();
    black_box(rep);
}

fn steady_solve(c: &Case) {
    let r = solve(
        c.asm.model.as_ref(),
        &c.asm.contact,
        black_box(&c.case),
        None,
        &SteadySettings::default(),
    )
    .unwrap();
    assert!(r.converged);
}

fn critical(c: &Case) {
    let lc = LinearContact::local(&c.asm.contact);
    let r = critical_speed(
        c.asm.model.as_ref(),
        &lc,
        Equilibrium::Tangent,
        1.0,
        100.0,
        &LinearSettings::default(),
    )
    .unwrap();
    assert!(r.status.is_result(), "{} axles: {:?}", c.n, r.status);
}

const OPS: [(&str, Op); 6] = [
    ("forces", forces),
    ("jacobian", jacobian),
    ("dense_lu", dense_lu),
    ("newton_step", newton_step),
    ("steady_solve", steady_solve),
    ("critical_speed", critical),
];

/// Median time of `op` over repeated runs (at least 3, about `budget` in all).
fn median(op: Op, c: &Case, budget: Duration) -> f64 {
    let mut times = Vec::new();
    let start = Instant::now();
    while times.len() < 3 || (start.elapsed() < budget && times.len() < 10_000) {
        let t = Instant::now();
        op(c);
        times.push(t.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

/// Least-squares slope of `ln t` against `ln N`.
fn exponent(ns: &[usize], ts: &[f64]) -> f64 {
    let xs: Vec<f64> = ns.iter().map(|&n| (n as f64).ln()).collect();
    let ys: Vec<f64> = ts.iter().map(|t| t.ln()).collect();
    let k = xs.len() as f64;
    let (mx, my) = (xs.iter().sum::<f64>() / k, ys.iter().sum::<f64>() / k);
    let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = xs.iter().map(|x| (x - mx) * (x - mx)).sum();
    sxy / sxx
}

fn bench(c: &mut Criterion) {
    let cache = TableCache::new();
    let cases: Vec<Case> = AXLES.iter().map(|&n| setup(n, &cache)).collect();
    for (name, op) in OPS {
        let mut g = c.benchmark_group(format!("scaling_{name}"));
        if matches!(name, "steady_solve" | "critical_speed") {
            g.sample_size(10);
        }
        for case in &cases {
            g.bench_function(format!("{}_axles", case.n), |b| b.iter(|| op(case)));
        }
        g.finish();
    }

    // The exponent of time against axle count, from medians measured here.
    let quick = std::env::args().any(|a| a == "--quick");
    let budget = Duration::from_millis(if quick { 300 } else { 2000 });
    println!(
        "\ntime against axle count N (medians; exponent p of t ∝ N^p by least squares on log-log)"
    );
    print!("{:<16}", "quantity");
    for n in AXLES {
        print!(" {:>12}", format!("N = {n}"));
    }
    println!(" {:>8}", "p");
    for (name, op) in OPS {
        let ts: Vec<f64> = cases.iter().map(|c| median(op, c, budget)).collect();
        print!("{name:<16}");
        for t in &ts {
            print!(" {:>10.1} µs", t * 1e6);
        }
        println!(" {:>8.2}", exponent(&AXLES, &ts));
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
