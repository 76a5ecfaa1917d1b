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
//! Run `cargo bench --bench steady` (`RAILCURVE_BENCH_QUICK=1` for the quick mode).

#[path = "support/mod.rs"]
mod support;

use criterion::{criterion_group, criterion_main, Criterion};
use railcurve::setup::Assembly;
use railcurve::steady::{solve, SteadySettings};
use railcurve::studies::balanced_case;
use railcurve::TableCache;
use std::hint::black_box;
use support::build;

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
