//! Suite 7 of issue 14, compile cost (criterion):
//!
//! * first, a table of every rigid-rail built-in model: DOFs, DAG nodes, and the operations of
//!   each generated function after CSE (`railcurve::codegen::emit::operation_counts`: what
//!   `emit` writes, external blocks excluded), with CSE's temporaries of `jacobians`;
//! * `macro_expansion`: `include_model!`'s whole expansion for each model of `support::MODELS`
//!   through the codegen library (`railcurve_codegen::expand_include`: read the file and its
//!   includes, parse, expand, lower, differentiate, schedule, emit the tokens) — the proc-macro's
//!   share of a build;
//! * `compile`: the same without emission (`BuiltIn::program`: what `railcurve check` and the
//!   interpreter pay).
//!
//! rustc's share — the incremental `cargo build --release` after touching one model file — is
//! measured by `benches/incremental.sh`, not here.
//!
//! Run `cargo bench --bench compile` (`RAILCURVE_BENCH_QUICK=1` for the quick mode).

#[path = "support/mod.rs"]
mod support;

use criterion::{criterion_group, criterion_main, Criterion};
use railcurve::codegen::cse::Schedule;
use railcurve::codegen::emit::{operation_counts, EmitOptions};
use railcurve::models::{Rails, BUILTINS};
use std::hint::black_box;

/// `models/`, where `include_model!` resolves the models crate's paths.
const MODELS_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../models");

fn bench(c: &mut Criterion<support::Clock>) {
    println!(
        "{:<24} {:>4} {:>7} {:>7} {:>9} {:>7} {:>15} {:>6}",
        "model", "DOFs", "nodes", "forces", "jacobians", "steady", "steady_jacobian", "temps"
    );
    for b in BUILTINS.iter().filter(|b| b.rails == Rails::Rigid) {
        let p = b.program().unwrap();
        let ops = operation_counts(&p, EmitOptions::default());
        let jac: Vec<_> = [&p.forces, &p.dfdq, &p.dfdqd]
            .iter()
            .flat_map(|x| x.iter().copied())
            .collect();
        let temps = Schedule::new(&p.arena, &p.externals, &jac).n_temporaries(&p.arena);
        println!(
            "{:<24} {:>4} {:>7} {:>7} {:>9} {:>7} {:>15} {:>6}",
            b.name,
            p.n_dof(),
            p.arena.len(),
            ops.forces.total(),
            ops.jacobians.total(),
            ops.steady.total(),
            ops.steady_jacobian.total(),
            temps
        );
    }

    let mut g = c.benchmark_group("macro_expansion");
    g.sample_size(10);
    for &name in support::MODELS {
        let b = railcurve::models::find(name).unwrap();
        let path = syn::LitStr::new(b.file, proc_macro2::Span::call_site());
        let tokens = railcurve::codegen::expand_include(&path, None, MODELS_DIR);
        assert!(
            !tokens.to_string().contains("compile_error"),
            "{name} does not expand"
        );
        g.bench_function(name, |bch| {
            bch.iter(|| railcurve::codegen::expand_include(black_box(&path), None, MODELS_DIR))
        });
    }
    g.finish();

    let mut g = c.benchmark_group("compile");
    g.sample_size(10);
    for &name in support::MODELS {
        let b = railcurve::models::find(name).unwrap();
        g.bench_function(name, |bch| bch.iter(|| b.program().unwrap()));
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = support::config();
    targets = bench
}
criterion_main!(benches);
