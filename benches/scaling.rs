//! Scaling with axle count (issue 14, suite 6): a long rigid frame on N = 2, 4, 8, 16 wheelsets
//! (`models/examples/axles/rigid_frame_N.rcm`, written in the DSL by replication of the
//! component `rigid_axle`; an arrowhead steady Jacobian) and a chain of N/2 two-axle trucks,
//! N = 4, 8, 16 (`chain_N.rcm`; a banded one), run-time models on the interpreter with the real
//! wheel/rail contact (the default `[contact]` settings). Per model:
//!
//! * `forces`: one force evaluation `f(q, q̇, u)` at the 1° steady equilibrium;
//! * `jacobian`: one steady Jacobian (residual and `∂r/∂z`, the one Newton uses);
//! * `dense_lu`: a dense LU with partial pivoting of the `n × n` steady Jacobian (nalgebra's,
//!   the same algorithm as the solver's in-place one: `O(n³)`);
//! * `sparse_lu`: the Newton's sparse LU of the same matrix (`railcurve_runtime::solve::sparse`:
//!   the values gathered onto the model's pattern and the numeric factorisation); the
//!   minimum-degree order, found once per solve, is timed apart as `sparse_order`;
//! * `newton_dense`, `newton_sparse`, `newton_step`: one Newton iteration of the steady solve
//!   (Jacobian, scaling, LU, dogleg, one trial residual; the sparse one with its ordering) from
//!   the equilibrium displaced by 1 mm / 1 mrad, with the dense LU, the sparse LU, and the
//!   default choice (`LinearSolver::Auto`: sparse from `SPARSE_MIN_DIM` unknowns);
//! * `steady_solve`: the cold steady solve of a 1° curve at its balance speed (the library's
//!   default settings, `ColdStart::Auto`: Newton up to four wheelsets, pseudo-transient
//!   continuation from five; its iterations are printed), `steady_newton` the same by Newton
//!   alone (`ColdStart::Newton`, the default before; its iterations printed as `by Newton`),
//!   `steady_pseudo` by pseudo-transient continuation on every model
//!   (`ColdStart::PseudoTransient`; `by Ψtc`), and `steady_dense` the default with the dense
//!   LU (`LinearSolver::Dense`);
//! * `critical_speed`: the linear critical speed on tangent track, 1–100 m/s (default settings:
//!   the dense spectrum at every scan speed), and `critical_window` the same with the windowed
//!   spectrum (`SpectrumMethod::ShiftInvert` at its defaults: shift-and-invert Krylov–Schur on
//!   the sparse pencil, `railcurve_runtime::stability::krylov`), with its crossover: the fewest
//!   states from which it is faster than the dense spectrum on every larger model measured.
//!
//! After the criterion groups, each quantity is timed once more (median of repeated runs, the
//! quantities of one model interleaved so that they see the same load: the light ones among
//! themselves, the two whole solves among themselves) and the exponent `p` of `t ∝ N^p` is fitted by least squares on log-log and printed per family,
//! with the crossover: the fewest unknowns from which the sparse LU and the sparse Newton
//! iteration are faster than the dense ones on every larger model measured.
//!
//! Run `cargo bench --bench scaling` (`-- --quick` or `RAILCURVE_BENCH_QUICK=1` for a short
//! run; `SCALING_OPS=dense_lu,sparse_lu` restricts the medians to the quantities named;
//! `SCALING_DEG=4` takes a 4° curve instead of 1° for everything at the equilibrium). Like
//! the other suites it measures on the clock `RAILCURVE_BENCH_CLOCK` names (`cpu`: the thread's
//! CPU time; otherwise wall-clock time), the criterion groups and the medians alike.

mod support;

use criterion::measurement::Measurement;
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use railcurve::linear::{critical_speed, Equilibrium, LinearContact, LinearSettings};
use railcurve::runtime::solve::{
    steady as newton_steady, CscMatrix, LinearSolver, NewtonSettings, Problem, SparseLu,
    SteadyProblem, SPARSE_MIN_DIM,
};
use railcurve::runtime::stability::{ShiftInvertSettings, SpectrumMethod};
use railcurve::setup::{Assembly, SetupSpec, TableCache};
use railcurve::steady::{inputs, solve, ColdStart, CurveCase, SteadySettings};
use railcurve::studies::balanced_case;
use std::cell::RefCell;
use std::path::PathBuf;
use std::time::{Duration, Instant};
use support::Clock;

/// The model families and the axle counts measured.
const FAMILIES: [(&str, &[usize]); 2] = [("rigid_frame", &[2, 4, 8, 16]), ("chain", &[4, 8, 16])];

/// The degree of the curve of the equilibrium, the Newton step and the steady solves:
/// `SCALING_DEG` if set, else 1°.
fn curve_deg() -> f64 {
    std::env::var("SCALING_DEG")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1.0)
}

fn model_path(family: &str, n: usize) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../models/examples/axles")
        .join(format!("{family}_{n}.rcm"))
}

/// Everything one model needs: the model with its contact, the case, its inputs and
/// equilibrium, the displaced start of one Newton step, the steady Jacobian there (dense, and on
/// its pattern with the symbolic analysis), and the cold solve's iterations.
struct Case {
    family: &'static str,
    n: usize,
    asm: Assembly,
    case: CurveCase,
    u: Vec<f64>,
    z: Vec<f64>,
    displaced: Vec<f64>,
    newton: NewtonSettings,
    jac: nalgebra::DMatrix<f64>,
    csc: RefCell<(CscMatrix, SparseLu)>,
    iterations: usize,
    newton_iterations: usize,
    pseudo_iterations: usize,
}

fn setup(family: &'static str, n: usize, cache: &TableCache) -> Case {
    let asm = SetupSpec::file(model_path(family, n)).build(cache).unwrap();
    let case = balanced_case(curve_deg()).unwrap();
    let m = asm.model.as_ref();
    let r = solve(m, &asm.contact, &case, None, &SteadySettings::default()).unwrap();
    assert!(r.converged, "{family} {n}: {}", r.status);
    let iterations = r.iterations;
    let rn = solve(m, &asm.contact, &case, None, &cold_start(ColdStart::Newton)).unwrap();
    assert!(rn.converged, "{family} {n} by Newton: {}", rn.status);
    let newton_iterations = rn.iterations;
    let rp = solve(
        m,
        &asm.contact,
        &case,
        None,
        &cold_start(ColdStart::PseudoTransient),
    )
    .unwrap();
    assert!(rp.converged, "{family} {n} by Ψtc: {}", rp.status);
    let pseudo_iterations = rp.iterations;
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
    let pattern = SteadyProblem::new(m, &u)
        .unwrap()
        .jacobian_pattern()
        .unwrap();
    let mut a = CscMatrix::from_pattern(nd, &pattern).unwrap();
    assert!(a.fill_from_dense(&jac, &[]), "{family} {n}: pattern");
    let lu = SparseLu::new(&a);
    Case {
        family,
        n,
        asm,
        case,
        u,
        z,
        displaced,
        newton,
        jac,
        csc: RefCell::new((a, lu)),
        iterations,
        newton_iterations,
        pseudo_iterations,
    }
}

type Op = fn(&Case);
/// A named quantity.
type Named = (&'static str, Op);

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

fn sparse_lu(c: &Case) {
    let (a, lu) = &mut *c.csc.borrow_mut();
    a.fill_from_dense(black_box(&c.jac), &[]);
    black_box(lu.factor(a));
}

fn sparse_order(c: &Case) {
    let (a, _) = &*c.csc.borrow();
    black_box(SparseLu::new(black_box(a)));
}

fn newton_with(c: &Case, solver: LinearSolver) {
    let settings = NewtonSettings {
        linear_solver: solver,
        ..c.newton.clone()
    };
    let rep = newton_steady(
        c.asm.model.as_ref(),
        black_box(&c.displaced),
        &c.u,
        &settings,
    )
    .unwrap();
    black_box(rep);
}

fn newton_dense(c: &Case) {
    newton_with(c, LinearSolver::Dense);
}

fn newton_sparse(c: &Case) {
    newton_with(c, LinearSolver::Sparse);
}

fn newton_step(c: &Case) {
    newton_with(c, LinearSolver::Auto);
}

fn steady_with(c: &Case, settings: &SteadySettings) {
    let r = solve(
        c.asm.model.as_ref(),
        &c.asm.contact,
        black_box(&c.case),
        None,
        settings,
    )
    .unwrap();
    assert!(r.converged);
}

fn steady_solve(c: &Case) {
    steady_with(c, &SteadySettings::default());
}

/// The steady settings with the cold start `cold`.
fn cold_start(cold: ColdStart) -> SteadySettings {
    SteadySettings {
        cold_start: cold,
        ..SteadySettings::default()
    }
}

fn steady_newton(c: &Case) {
    steady_with(c, &cold_start(ColdStart::Newton));
}

fn steady_pseudo(c: &Case) {
    steady_with(c, &cold_start(ColdStart::PseudoTransient));
}

fn steady_dense(c: &Case) {
    let mut s = SteadySettings::default();
    s.newton.linear_solver = LinearSolver::Dense;
    steady_with(c, &s);
}

fn critical_with(c: &Case, settings: &LinearSettings) {
    let lc = LinearContact::local(&c.asm.contact);
    let r = critical_speed(
        c.asm.model.as_ref(),
        &lc,
        Equilibrium::Tangent,
        1.0,
        100.0,
        settings,
    )
    .unwrap();
    assert!(r.status.is_result(), "{} {}: {:?}", c.family, c.n, r.status);
}

fn critical(c: &Case) {
    critical_with(c, &LinearSettings::default());
}

fn critical_window(c: &Case) {
    let mut s = LinearSettings::default();
    s.critical.spectrum = SpectrumMethod::ShiftInvert(ShiftInvertSettings::default());
    critical_with(c, &s);
}

const OPS: [(&str, Op); 14] = [
    ("forces", forces),
    ("jacobian", jacobian),
    ("dense_lu", dense_lu),
    ("sparse_lu", sparse_lu),
    ("sparse_order", sparse_order),
    ("newton_dense", newton_dense),
    ("newton_sparse", newton_sparse),
    ("newton_step", newton_step),
    ("steady_dense", steady_dense),
    ("steady_solve", steady_solve),
    ("steady_newton", steady_newton),
    ("steady_pseudo", steady_pseudo),
    ("critical_speed", critical),
    ("critical_window", critical_window),
];

/// The ops that are whole solves (milliseconds): fewer criterion samples, and timed among
/// themselves in the printed medians.
const HEAVY: [&str; 6] = [
    "steady_dense",
    "steady_solve",
    "steady_newton",
    "steady_pseudo",
    "critical_speed",
    "critical_window",
];

/// Median times of every op on `c`, the ops interleaved (one run of each in turn, so that all
/// see the same load of a shared machine), at least 3 runs each and about `budget` of wall-clock
/// time in all, each run timed on `clock` (s).
fn medians(ops: &[(&str, Op)], c: &Case, budget: Duration, clock: Clock) -> Vec<f64> {
    if ops.is_empty() {
        return Vec::new();
    }
    let mut times = vec![Vec::new(); ops.len()];
    let start = Instant::now();
    while times[0].len() < 3 || (start.elapsed() < budget && times[0].len() < 10_000) {
        for ((_, op), ts) in ops.iter().zip(&mut times) {
            let t = clock.start();
            op(c);
            ts.push(clock.end(t) as f64 * 1e-9);
        }
    }
    times
        .into_iter()
        .map(|mut ts| {
            ts.sort_by(f64::total_cmp);
            ts[ts.len() / 2]
        })
        .collect()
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

/// The fewest unknowns from which `fast` is below `slow` on every model measured with as many
/// unknowns or more (`None` if not even on the largest).
fn crossover(dims: &[usize], fast: &[f64], slow: &[f64]) -> Option<usize> {
    let mut idx: Vec<usize> = (0..dims.len()).collect();
    idx.sort_by_key(|&k| dims[k]);
    let mut from = None;
    for &k in idx.iter().rev() {
        if fast[k] < slow[k] {
            from = Some(dims[k]);
        } else {
            break;
        }
    }
    from
}

fn bench(c: &mut Criterion<Clock>) {
    let cache = TableCache::new();
    let cases: Vec<Case> = FAMILIES
        .iter()
        .flat_map(|&(family, ns)| ns.iter().map(move |&n| (family, n)))
        .map(|(family, n)| setup(family, n, &cache))
        .collect();
    for (name, op) in &OPS {
        let mut g = c.benchmark_group(format!("scaling_{name}"));
        if HEAVY.contains(name) {
            g.sample_size(10);
        }
        for case in &cases {
            g.bench_function(format!("{}_{}", case.family, case.n), |b| {
                b.iter(|| op(case))
            });
        }
        g.finish();
    }

    // The exponent of time against axle count, from medians measured here.
    let quick = support::quick() || std::env::args().any(|a| a == "--quick");
    let clock = Clock::from_env();
    let budget = Duration::from_millis(if quick { 1500 } else { 10_000 });
    // `SCALING_OPS=a,b`: only these quantities in the medians (and no crossover line unless
    // all four LU and Newton quantities are among them).
    let only: Option<Vec<String>> = std::env::var("SCALING_OPS")
        .ok()
        .map(|v| v.split(',').map(|s| s.trim().to_string()).collect());
    let ops: Vec<(&str, Op)> = OPS
        .iter()
        .copied()
        .filter(|(n, _)| only.as_ref().is_none_or(|o| o.iter().any(|x| x == n)))
        .collect();
    let ops = &ops[..];
    println!(
        "\ntime against axle count N (medians, {}; exponent p of t ∝ N^p by least squares on \
         log-log)",
        clock.name()
    );
    // Per model: unknowns and the median of every quantity.
    let mut all: Vec<(usize, Vec<f64>)> = Vec::new();
    for (family, ns) in FAMILIES {
        let fam: Vec<&Case> = cases.iter().filter(|c| c.family == family).collect();
        println!();
        print!("{family:<16}");
        for c in &fam {
            let nd = c.asm.model.info().n_dof();
            print!(" {:>13}", format!("N = {} ({nd})", c.n));
        }
        println!(" {:>8}", "p");
        // The light quantities interleaved among themselves, the whole solves among
        // themselves (a solve of milliseconds between two microsecond runs would evict their
        // data from the caches).
        let heavy = |n: &str| HEAVY.contains(&n);
        let (light_ops, heavy_ops): (Vec<Named>, Vec<Named>) =
            ops.iter().copied().partition(|(n, _)| !heavy(n));
        let per_case: Vec<Vec<f64>> = fam
            .iter()
            .map(|c| {
                let (mut l, mut h) = (
                    medians(&light_ops, c, budget, clock).into_iter(),
                    medians(&heavy_ops, c, budget, clock).into_iter(),
                );
                ops.iter()
                    .map(|(n, _)| if heavy(n) { h.next() } else { l.next() }.unwrap())
                    .collect()
            })
            .collect();
        let mut rows = Vec::new();
        for (o, (name, _)) in ops.iter().enumerate() {
            let ts: Vec<f64> = per_case.iter().map(|m| m[o]).collect();
            print!("{name:<16}");
            for t in &ts {
                print!(" {:>10.1} µs", t * 1e6);
            }
            println!(" {:>8.2}", exponent(ns, &ts));
            rows.push(ts);
        }
        print!("{:<16}", "iterations");
        for c in &fam {
            print!(" {:>13}", c.iterations);
        }
        println!();
        for (label, its) in [
            (
                "  by Newton",
                fam.iter().map(|c| c.newton_iterations).collect::<Vec<_>>(),
            ),
            (
                "  by Ψtc",
                fam.iter().map(|c| c.pseudo_iterations).collect(),
            ),
        ] {
            print!("{label:<16}");
            for it in its {
                print!(" {it:>13}");
            }
            println!();
        }
        for (k, c) in fam.iter().enumerate() {
            let (a, lu) = &*c.csc.borrow();
            println!(
                "  {family}_{}: {} unknowns, {} nonzeros in J, {} in L + U",
                c.n,
                a.n(),
                a.nnz(),
                lu.factor_nnz()
            );
            all.push((a.n(), rows.iter().map(|r| r[k]).collect()));
        }
    }
    let col = |name: &str| ops.iter().position(|(n, _)| *n == name).unwrap();
    let dims: Vec<usize> = all.iter().map(|(d, _)| *d).collect();
    let pick = |name: &str| -> Vec<f64> { all.iter().map(|(_, t)| t[col(name)]).collect() };
    let show = |x: Option<usize>| x.map_or("none".to_string(), |d| format!("{d} unknowns"));
    let has = |names: &[&str]| names.iter().all(|q| ops.iter().any(|(n, _)| n == q));
    if has(&["critical_speed", "critical_window"]) {
        println!(
            "\ncrossover (the windowed spectrum's critical speed faster on every model from): {} \
             (the state has twice as many)",
            show(crossover(
                &dims,
                &pick("critical_window"),
                &pick("critical_speed")
            ))
        );
    }
    if !has(&["sparse_lu", "dense_lu", "newton_sparse", "newton_dense"]) {
        return;
    }
    println!(
        "\ncrossover (sparse faster on every model from): LU {}, Newton iteration {} \
         (LinearSolver::Auto: sparse from {SPARSE_MIN_DIM} unknowns)",
        show(crossover(&dims, &pick("sparse_lu"), &pick("dense_lu"))),
        show(crossover(
            &dims,
            &pick("newton_sparse"),
            &pick("newton_dense")
        )),
    );
}

criterion_group! {
    name = benches;
    config = support::config();
    targets = bench
}
criterion_main!(benches);
