//! Suite 2 of issue 14, contact per wheel (criterion), on the conventional truck's contact
//! (AAR 1:20 wheel on worn AAR rail, the default deck: SHE law, μ = 0.5):
//!
//! * `contact_per_wheel`: the geometry-table lookup (at 1 mm, tread contact, and at 5.3 mm,
//!   two-point), the Hertz ellipse of a tread patch (60 kN, 0.46 m wheel on a 0.3 m crowned
//!   rail) and Kalker's creep coefficients for it;
//! * `creep_laws`: each production creep law — `linear`, `she`, `polach`, `fastsim`,
//!   `fastsim-elliptic` (their defaults; FASTSIM on its 20 × 20 grid) — on that patch in partial
//!   slip with spin (ξ = 2e-3, η = −1e-3, φ = 0.1 1/m), forces only (`CreepLaw::forces` on
//!   `f64`) and with the 3 × 3 Jacobian in the creepages (`CreepLaw::evaluate`, dual numbers);
//! * `contact_block_both_wheels`: the whole wheel/rail block (both wheels: geometry lookup,
//!   Hertz, Kalker, SHE law per patch) in single-point contact (y = 1 mm: two tread patches) and
//!   two-point contact (y = 6 mm, yaw 8 mrad: the left flange too), outputs only and with the
//!   7 × 13 Jacobian (alternating between two states, so that it is computed every time), and
//!   with the Jacobian of the same state again (`_jacobian_reused`: the block's memo of its
//!   thread's last Jacobian evaluation).
//!
//! `benches/contact.rs` keeps the exact theory's groups (and FASTSIM on the exact-contact
//! reference patch). Run `cargo bench --bench contact_wheel` (`RAILCURVE_BENCH_QUICK=1` for
//! the quick mode).

#[path = "support/mod.rs"]
mod support;

use criterion::{criterion_group, criterion_main, Criterion};
use railcurve::runtime::contact::block::input;
use railcurve::runtime::contact::creep::{CreepLaw, Creepages, PatchInput};
use railcurve::runtime::contact::hertz::{hertz, Material};
use railcurve::runtime::contact::kalker::creep_coefficients;
use railcurve::runtime::ExternalBlock;
use railcurve::studies::balanced_case;
use railcurve::TableCache;
use std::hint::black_box;

fn bench(c: &mut Criterion<support::Clock>) {
    let cache = TableCache::new();
    let a = support::build("conventional", "aar-1in20", &cache);
    let setup = &a.contact;
    let case = balanced_case(10.0).unwrap();

    let mat = Material::default();
    let (curv_wheel, curv_rail, load) = (0.5 / 0.46, 0.5 / 0.3, 60e3);
    let h = hertz(curv_wheel, curv_rail, load, &mat).unwrap();
    let f = creep_coefficients(h.a, h.b, mat.shear_modulus(), mat.poisson_ratio).unwrap();
    let patch = PatchInput {
        normal_force: load,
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
    let table = setup.table().expect("the main contact table");
    let mut g = c.benchmark_group("contact_per_wheel");
    for (name, y) in [("tread", 1e-3), ("two_point", 5.3e-3)] {
        g.bench_function(format!("geometry_lookup_{name}"), |b| {
            b.iter(|| table.evaluate(black_box(y)).unwrap())
        });
    }
    g.bench_function("hertz_ellipse", |b| {
        b.iter(|| hertz(black_box(curv_wheel), black_box(curv_rail), load, &mat).unwrap())
    });
    g.bench_function("kalker_coefficients", |b| {
        b.iter(|| {
            creep_coefficients(
                black_box(h.a),
                black_box(h.b),
                mat.shear_modulus(),
                mat.poisson_ratio,
            )
            .unwrap()
        })
    });
    g.finish();

    let mut g = c.benchmark_group("creep_laws");
    for name in ["linear", "she", "polach", "fastsim", "fastsim-elliptic"] {
        let law: CreepLaw = name.parse().unwrap();
        let id = name.replace('-', "_");
        g.bench_function(format!("{id}_forces"), |b| {
            b.iter(|| law.forces(black_box(&cr), &patch).unwrap())
        });
        g.bench_function(format!("{id}_with_jacobian"), |b| {
            b.iter(|| law.evaluate(black_box(&cr), &patch).unwrap())
        });
    }
    g.finish();

    let block = setup.block_for(&a.model.info().externals[0]).unwrap();
    let mut g = c.benchmark_group("contact_block_both_wheels");
    for (name, y, yaw, patches) in [("single_point", 1e-3, 0.0, 2), ("two_point", 6e-3, 8e-3, 3)] {
        let mut x = [0.0; 13];
        x[input::Y] = y;
        x[input::YAW] = yaw;
        x[input::SPEED] = case.speed;
        x[input::CURVATURE] = case.curvature;
        x[input::LOAD_LEFT] = 60e3;
        x[input::LOAD_RIGHT] = 50e3;
        let report = block.evaluate_patches(&x).unwrap();
        assert_eq!(report.patches.len(), patches, "{name}: {report:?}");
        let mut out = [0.0; 7];
        let mut jac = [0.0; 91];
        g.bench_function(format!("{name}_outputs"), |b| {
            b.iter(|| block.eval(black_box(&x), &mut out, None).unwrap())
        });
        // Alternating between two states 1 nm apart: the block reuses its last Jacobian
        // evaluation for identical inputs, which repeating one state would time instead.
        let mut x2 = x;
        x2[input::Y] += 1e-9;
        let states = [x, x2];
        let mut turn = 0;
        g.bench_function(format!("{name}_outputs_and_jacobian"), |b| {
            b.iter(|| {
                turn ^= 1;
                block
                    .eval(black_box(&states[turn]), &mut out, Some(&mut jac))
                    .unwrap()
            })
        });
        g.bench_function(format!("{name}_jacobian_reused"), |b| {
            b.iter(|| block.eval(black_box(&x), &mut out, Some(&mut jac)).unwrap())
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
