//! Suite 4 of issue 14, linear stability per model (criterion), on tangent track with the
//! contact linearised by the profile pair's local gradients (AAR 1:20 wheel on worn rail, each
//! model on its default deck, default `LinearSettings`):
//!
//! * `critical_speed`: the linear critical speed in 1…150 m/s (adaptive scan, mode tracking,
//!   Brent on the tracked mode) of every model of `support::MODELS`; each prints its result
//!   (critical speed and frequency, or the status) and its scan and solve counts first;
//! * `root_locus`: the root locus at 12.5, 25, …, 100 m/s (8 speeds, every mode tracked) of the
//!   same models;
//! * `state_matrix_eigenvalues`: the eigenvalues of the conventional truck's and the full
//!   vehicle's state matrices at 50 m/s by railcurve's eigenvalue-only QR (`hqr`) and by
//!   nalgebra's Schur form, side by side.
//!
//! Before the groups, one speed of the conventional truck's search (50 m/s) is taken apart and
//! printed: the time of the linear system (`system_at`: equilibrium and linearisation), of the
//! equilibrium's steady solve and of the linearisation alone, of the state matrix and of its
//! eigenvalues, on the suite's clock. The linear system and the linearisation alternate between
//! 50 and 50.5 m/s: the wheel/rail block keeps its thread's last Jacobian evaluation and reuses
//! it for identical inputs (the trailing wheelset of a centred truck reuses the leading one's),
//! so repeating one speed would time the reuse only; alternating, each linear system evaluates
//! one wheelset's contact, as in a search.
//!
//! Run `cargo bench --bench stability` (`RAILCURVE_BENCH_QUICK=1` for the quick mode).

#[path = "support/mod.rs"]
mod support;

use criterion::{criterion_group, criterion_main, Criterion};
use railcurve::linear::{critical_speed, system_at, Equilibrium, LinearContact, LinearSettings};
use railcurve::locus::root_locus;
use railcurve::runtime::stability::{eigenvalues, EigenSettings};
use railcurve::TableCache;
use std::hint::black_box;

/// The parts of one speed of the critical-speed search (module docs).
fn breakdown(m: &dyn railcurve::runtime::Model, lc: &LinearContact, settings: &LinearSettings) {
    use support::{show_ns, time_ns};
    let eq = Equilibrium::Tangent;
    let speeds = [50.0, 50.5];
    let turn = std::cell::Cell::new(0usize);
    let next = || {
        turn.set(turn.get() ^ 1);
        turn.get()
    };
    let t_system =
        time_ns(|| system_at(m, lc, eq, black_box(speeds[next()]), None, settings).unwrap());
    let (sys, st) = system_at(m, lc, eq, 50.0, None, settings).unwrap();
    let (_, st2) = system_at(m, lc, eq, 50.5, None, settings).unwrap();
    let states = [&st, &st2];
    let t_eq = time_ns(|| {
        railcurve::linear::equilibrium(m, &lc.setup, eq, black_box(50.0), None, &settings.steady)
            .unwrap()
    });
    let t_lin = time_ns(|| {
        let st = states[next()];
        railcurve::runtime::stability::linearise(m, black_box(&st.q), &st.qd, &st.u).unwrap()
    });
    let t_a = time_ns(|| black_box(&sys).state_matrix().unwrap());

    let a = sys.state_matrix().unwrap();
    let es = EigenSettings::default();
    let t_eig = time_ns(|| eigenvalues(black_box(&a), &es).unwrap());
    println!(
        "one speed ({}): linear system {} (equilibrium {}, linearisation {}), state matrix {}, \
         eigenvalues {}",
        support::Clock::from_env().name(),
        show_ns(t_system),
        show_ns(t_eq),
        show_ns(t_lin),
        show_ns(t_a),
        show_ns(t_eig)
    );
}

fn bench(c: &mut Criterion<support::Clock>) {
    let cache = TableCache::new();
    let settings = LinearSettings::default();
    let speeds: Vec<f64> = (1..=8).map(|k| 12.5 * k as f64).collect();
    let assemblies: Vec<_> = support::MODELS
        .iter()
        .map(|&name| (name, support::build(name, "aar-1in20", &cache)))
        .collect();

    let mut g = c.benchmark_group("critical_speed");
    g.sample_size(10);
    for (name, a) in &assemblies {
        let (m, lc) = (a.model.as_ref(), LinearContact::local(&a.contact));
        let r = critical_speed(m, &lc, Equilibrium::Tangent, 1.0, 150.0, &settings).unwrap();
        let found = match (r.critical_speed_mps, r.frequency_hz) {
            (Some(v), Some(f)) => format!("{v:.2} m/s at {f:.2} Hz"),
            _ => format!("{:?}", r.status),
        };
        let st = &r.statistics;
        println!(
            "{name}: critical speed {found}; {} scan speeds, {} equilibrium solves ({} Newton \
             iterations), {} eigenvalue computations, {} Brent iterations, {} eigenvectors, {} \
             tracking fallbacks",
            r.scan.len(),
            r.equilibrium_solves,
            r.equilibrium_iterations,
            st.eigen_solves,
            st.brent_iterations,
            st.eigenvectors,
            st.tracking_fallbacks,
        );
        if *name == "conventional" {
            if let Some(v) = r.critical_speed_mps {
                println!("{name}: critical speed {v:.12} m/s");
            }
            breakdown(m, &lc, &settings);
        }
        g.bench_function(*name, |b| {
            b.iter(|| {
                critical_speed(
                    m,
                    &lc,
                    Equilibrium::Tangent,
                    black_box(1.0),
                    150.0,
                    &settings,
                )
                .unwrap()
            })
        });
    }
    g.finish();

    let mut g = c.benchmark_group("root_locus");
    g.sample_size(10);
    for (name, a) in &assemblies {
        let (m, lc) = (a.model.as_ref(), LinearContact::local(&a.contact));
        g.bench_function(*name, |b| {
            b.iter(|| root_locus(m, &lc, Equilibrium::Tangent, black_box(&speeds), &settings))
        });
    }
    g.finish();

    let mut g = c.benchmark_group("state_matrix_eigenvalues");
    for (name, a) in assemblies
        .iter()
        .filter(|(n, _)| ["conventional", "vehicle-conventional"].contains(n))
    {
        let (m, lc) = (a.model.as_ref(), LinearContact::local(&a.contact));
        let (sys, _) = system_at(m, &lc, Equilibrium::Tangent, 50.0, None, &settings).unwrap();
        let sm = sys.state_matrix().unwrap();
        let es = EigenSettings::default();
        g.bench_function(format!("{name}_hqr"), |b| {
            b.iter(|| eigenvalues(black_box(&sm), &es).unwrap())
        });
        g.bench_function(format!("{name}_nalgebra_schur"), |b| {
            b.iter(|| {
                nalgebra::Schur::try_new(black_box(sm.clone()), f64::EPSILON, 10_000)
                    .unwrap()
                    .complex_eigenvalues()
            })
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = support::config();
    targets = bench
}
criterion_main!(benches);
