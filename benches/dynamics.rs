//! Speed and accuracy of dynamic curve entry (criterion): the seed's baseline entry
//! (`railcurve simulate MODEL --speed-fps 45`: 10 m tangent, 150 ft spiral, 60 m of a 10° curve
//! with 6 in superelevation; 8.4 s simulated) of the conventional truck with half carbody and of
//! the full vehicle, per integrator configuration:
//!
//! * `driver`: the settings `railcurve::simulate::curve_entry` used before this bench (Rodas3,
//!   `rtol 1e-5`, `atol 1e-8` on every component, `max_step 0.02 s`), with the `n × n`
//!   Schur-complement stage solve;
//! * `driver_dense`: the same with the reference `2n × 2n` stage solve;
//! * `recommended`: `rtol 1e-5`, `atol 1e-7` on positions (m, rad) and `1e-4` on rates (m/s,
//!   rad/s), `max_step 0.05 s` — the settings this bench proposed, now the library's default;
//! * `library_rodas3`, `library_dopri5`, `library_rk4`: the library call
//!   `railcurve::simulate::drive` with each integrator at its defaults
//!   (`IntegratorSettings::defaults_for`), the run `railcurve simulate MODEL --speed-fps 45
//!   --integrator M` makes; its real-time factor (integration time only, as the command line
//!   reports it) and peak error against a library run at `rtol 1e-9`, `atol 1e-12`, rates
//!   `1e-11` are printed; criterion times the whole call (events, steady reference included).
//!
//! Before measuring, each configuration is run once and its real-time factor (simulated over
//! integration wall-clock time) and the relative deviation of its peak leading-outer-wheel lateral
//! force and peak flanging-wheel work from a tight reference (`rtol 1e-9`, `atol 1e-12`) are
//! printed. The configurations are a list of `(name, settings)`: when the driver gains an
//! integrator choice, add its variants there.
//!
//! Issue 14's targets, printed with the library's Rodas3 line: at least 2000× real time for
//! the truck and 300× for the full vehicle; each library line also gives the whole call's time
//! on the suites' clock (`support::Clock`: thread CPU time with `RAILCURVE_BENCH_CLOCK=cpu`,
//! which a busy machine does not inflate) and the real-time factor it means.
//!
//! Run `cargo bench -p railcurve --bench dynamics -- --warm-up-time 1 --measurement-time 3`
//! (`RAILCURVE_BENCH_QUICK=1` for the quick mode of `benches/support`, which times only
//! `recommended` and `library_rodas3` with criterion and prints every line).

#[path = "../tests/support/curve_entry.rs"]
mod curve_entry;
#[path = "support/mod.rs"]
mod support;

use criterion::{criterion_group, criterion_main, Criterion};
use curve_entry::{case, driver, recommended, run, Case};
use railcurve::runtime::integrate::{AdaptiveSettings, LinearSolve};
use railcurve::simulate::{Drive, Integrator, IntegratorSettings};

/// The library's run of the case with `integrator`.
fn library_drive(c: &Case, integrator: IntegratorSettings) -> Drive {
    Drive {
        integrator,
        ..c.entry.drive()
    }
}

/// The configurations measured, by name.
fn configurations(c: &Case) -> Vec<(&'static str, AdaptiveSettings)> {
    vec![
        ("driver", driver()),
        (
            "driver_dense",
            AdaptiveSettings {
                linear_solve: LinearSolve::Dense,
                ..driver()
            },
        ),
        ("recommended", recommended(c)),
    ]
}

fn bench(cr: &mut Criterion<support::Clock>) {
    for model in ["conventional", "vehicle-conventional"] {
        let c = case(model);
        let reference = run(
            &c,
            &AdaptiveSettings {
                rtol: 1e-9,
                atol: 1e-12,
                ..driver()
            },
        );
        assert!(reference.status.is_completed(), "{}", reference.status);
        println!(
            "{model}: reference peak force {:.3} N, peak work {:.4} N ({})",
            reference.peak_force_n, reference.peak_work_n, reference.statistics
        );
        let configs = configurations(&c);
        for (name, s) in &configs {
            // The best of three runs, against the noise of a shared machine.
            let o = (0..3)
                .map(|_| run(&c, s))
                .min_by(|a, b| a.elapsed_s.total_cmp(&b.elapsed_s))
                .unwrap();
            println!(
                "{model} {name}: {:.0}x real time ({:.2} ms), peak error {:.1e} vs reference; {}",
                o.real_time_factor(),
                o.elapsed_s * 1e3,
                o.peak_error(&reference),
                o.statistics
            );
        }
        let mut g = cr.benchmark_group(format!("curve_entry_{model}"));
        g.sample_size(10);
        // The quick mode times only the library's default settings (`recommended`, `rodas3`);
        // the slower configurations' lines above still give their real-time factors.
        let timed =
            |name: &str| !support::quick() || ["recommended", "library_rodas3"].contains(&name);
        for (name, s) in configs.iter().filter(|(name, _)| timed(name)) {
            g.bench_function(*name, |b| b.iter(|| run(&c, s)));
        }
        // The library's runs, per integrator, against its own tight reference.
        let (m, setup) = (c.asm.model.as_ref(), &c.asm.contact);
        let tight = library_drive(
            &c,
            IntegratorSettings {
                rtol: 1e-9,
                atol: 1e-12,
                atol_rate: 1e-11,
                ..IntegratorSettings::default()
            },
        );
        let r0 = railcurve::simulate::drive(m, setup, &tight).unwrap();
        let (f0, w0) = (
            r0.peak_lead_outer_force_n().unwrap(),
            r0.peak_flanging_work_n().unwrap(),
        );
        let methods = [Integrator::Rodas3, Integrator::Dopri5, Integrator::Rk4];
        for method in methods {
            let d = library_drive(&c, IntegratorSettings::defaults_for(method));
            // The best of three runs: the library's integration time (wall clock) and the
            // whole call's time on the suites' clock (events and steady reference included).
            let clock = support::Clock::from_env();
            let runs: Vec<_> = (0..3)
                .map(|_| {
                    let t = clock.now_ns();
                    let r = railcurve::simulate::drive(m, setup, &d).unwrap();
                    (r, (clock.now_ns() - t) as f64 * 1e-9)
                })
                .collect();
            let r = &runs
                .iter()
                .min_by(|a, b| a.0.elapsed_s.total_cmp(&b.0.elapsed_s))
                .unwrap()
                .0;
            let whole_s = runs.iter().map(|x| x.1).fold(f64::INFINITY, f64::min);
            let err = ((r.peak_lead_outer_force_n().unwrap() - f0) / f0)
                .abs()
                .max(((r.peak_flanging_work_n().unwrap() - w0) / w0).abs());
            let rtf = r.stats().real_time_factor;
            let simulated_s = rtf * r.elapsed_s;
            let rtf_whole = simulated_s / whole_s;
            let target = match (method, model) {
                (Integrator::Rodas3, "conventional") => Some(2000.0),
                (Integrator::Rodas3, "vehicle-conventional") => Some(300.0),
                _ => None,
            };
            let verdict = |x: f64| {
                target
                    .map(|t| {
                        let met = if x >= t { "met" } else { "not met" };
                        format!(" (target >= {t:.0}x: {met})")
                    })
                    .unwrap_or_default()
            };
            println!(
                "{model} library {method}: {rtf:.0}x real time{} ({:.2} ms integration, wall clock); whole call {:.2} ms on {}: {rtf_whole:.0}x{}; peak error {err:.1e} vs the library at rtol 1e-9; {}",
                verdict(rtf),
                r.elapsed_s * 1e3,
                whole_s * 1e3,
                clock.name(),
                verdict(rtf_whole),
                r.statistics
            );
        }
        for method in methods
            .into_iter()
            .filter(|m| timed(&format!("library_{m}")))
        {
            let d = library_drive(&c, IntegratorSettings::defaults_for(method));
            g.bench_function(format!("library_{method}"), |b| {
                b.iter(|| railcurve::simulate::drive(m, setup, &d).unwrap())
            });
        }
        g.finish();
    }
}

criterion_group! {
    name = benches;
    config = support::config();
    targets = bench
}
criterion_main!(benches);
