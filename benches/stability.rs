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
//! Run `cargo bench --bench stability` (`RAILCURVE_BENCH_QUICK=1` for the quick mode).

#[path = "support/mod.rs"]
mod support;

use criterion::{criterion_group, criterion_main, Criterion};
use railcurve::linear::{critical_speed, system_at, Equilibrium, LinearContact, LinearSettings};
use railcurve::locus::root_locus;
use railcurve::runtime::stability::{eigenvalues, EigenSettings};
use railcurve::TableCache;
use std::hint::black_box;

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
        println!(
            "{name}: critical speed {found}; {} scan speeds, {} equilibrium solves ({} Newton \
             iterations)",
            r.scan.len(),
            r.equilibrium_solves,
            r.equilibrium_iterations
        );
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
