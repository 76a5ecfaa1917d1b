//! What the criterion suites share: the quick mode, the models measured per model, their
//! assembly on the real contact, and a cheap stand-in contact block (so that the model code
//! itself is measured).
//!
//! Quick mode: with `RAILCURVE_BENCH_QUICK=1` every group measures 10 samples after 0.3 s of
//! warm-up within about 0.6 s (criterion extends it when one sample is longer), and suites skip
//! their slowest cases (each says which); the whole set (`benches/quick.sh`) then runs in a few
//! minutes. Command-line options (`-- --measurement-time 3`) still override it.
//!
//! Clock: criterion's wall-clock time by default; with `RAILCURVE_BENCH_CLOCK=cpu` (64-bit
//! Linux) the measuring thread's CPU time (`CLOCK_THREAD_CPUTIME_ID`), which leaves out the time
//! the benchmark waits while other processes run — on a shared, busy machine the figure that
//! says what the code costs. Every measured routine runs on the calling thread (none uses
//! rayon), so its CPU time is all of it. [`time_ns`] (the suites' printed side-by-side ratios)
//! reads the same clock.

// Each suite uses a part.
#![allow(dead_code)]

use criterion::measurement::{Measurement, ValueFormatter};
use criterion::{Criterion, Throughput};
use railcurve::runtime::external::FnBlock;
use railcurve::runtime::{ExternalBlock, InputSlot, Model};
use railcurve::setup::{Assembly, SetupSpec, TableCache};
use std::time::{Duration, Instant};

/// The built-in models measured model by model: the wheelset, the truck types (with half
/// carbody), the generic truck, the full vehicle and the three-axle example.
pub const MODELS: &[&str] = &[
    "wheelset",
    "conventional",
    "self-steered",
    "forced-steered-i",
    "forced-steered-ii",
    "generic",
    "vehicle-conventional",
    "three-axle",
];

/// `true` when `RAILCURVE_BENCH_QUICK` is set to anything but `0` or nothing.
pub fn quick() -> bool {
    std::env::var_os("RAILCURVE_BENCH_QUICK").is_some_and(|v| !v.is_empty() && v != "0")
}

/// The criterion configuration of every suite: criterion's defaults, or the short measurement of
/// the quick mode, on [`Clock::from_env`].
pub fn config() -> Criterion<Clock> {
    let c = Criterion::default().with_measurement(Clock::from_env());
    if quick() {
        c.sample_size(10)
            .warm_up_time(Duration::from_millis(300))
            .measurement_time(Duration::from_millis(600))
    } else {
        c
    }
}

/// A built-in model on its default deck with `wheel` (`aar-1in20`: two-point contact in a
/// 10° curve; `heumann`: single-point) on worn AAR rail, its contact blocks installed.
pub fn build(model: &str, wheel: &str, cache: &TableCache) -> Assembly {
    SetupSpec::builtin(model)
        .contact("wheel", wheel)
        .contact("rail", "worn-aar")
        .build(cache)
        .unwrap_or_else(|e| panic!("{model} with {wheel}: {e}"))
}

/// A linear creep-force law standing in for the wheel/rail block (13 inputs, 7 outputs, with
/// its Jacobian), about as cheap as a block can be: with it installed, a model evaluation
/// measures the generated (or interpreted) code and not the contact mechanics.
pub fn stand_in() -> Box<dyn ExternalBlock> {
    Box::new(FnBlock::new(
        "linear",
        13,
        7,
        |x: &[f64], y: &mut [f64], jac: Option<&mut [f64]>| {
            let f = 8e6;
            y.fill(0.0);
            y[0] = -2.0 * f * (x[2] / x[8] - x[1]);
            y[1] = -2.0 * f * 0.75 * (0.75 * x[3] / x[8] + 0.05 * x[0] / 0.46 - 0.75 * x[9]);
            if let Some(j) = jac {
                j.fill(0.0);
                j[1] = 2.0 * f;
                j[2] = -2.0 * f / x[8];
                j[13] = -2.0 * f * 0.75 * 0.05 / 0.46;
            }
            Ok(())
        },
    ))
}

/// Install [`stand_in`] in every external slot of `m`.
pub fn with_stand_ins<M: Model + ?Sized>(m: &mut M) {
    for s in 0..m.info().externals.len() {
        let slot = &m.info().externals[s];
        assert_eq!(
            (slot.n_inputs, slot.n_outputs),
            (13, 7),
            "the stand-in is a wheel/rail block"
        );
        m.set_external(s, stand_in()).unwrap();
    }
}

/// A state and inputs to evaluate a model at: 1 mm / 1 mrad displacements, 10 mm/s rates,
/// 13.7 m/s (45 ft/s) in a 10° curve (radius 174.6 m) without cant.
pub fn state(m: &dyn Model) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let info = m.info();
    let n = info.n_dof();
    let u = info
        .inputs
        .iter()
        .map(|s| match s {
            InputSlot::Speed => 13.7,
            InputSlot::Curvature { .. } => 1.0 / 174.6,
            _ => 0.0,
        })
        .collect();
    (vec![1e-3; n], vec![1e-2; n], u)
}

/// The clock of the measurements: wall-clock time, or the thread's CPU time
/// (`RAILCURVE_BENCH_CLOCK=cpu`, see the module docs), in ns.
#[derive(Debug, Clone, Copy)]
pub struct Clock {
    cpu: bool,
}

impl Clock {
    /// The clock `RAILCURVE_BENCH_CLOCK` asks for: `cpu`, or wall-clock time.
    pub fn from_env() -> Self {
        let cpu = std::env::var("RAILCURVE_BENCH_CLOCK").is_ok_and(|v| v == "cpu");
        if cpu {
            assert!(
                thread_cpu_ns().is_some(),
                "RAILCURVE_BENCH_CLOCK=cpu needs CLOCK_THREAD_CPUTIME_ID (64-bit Linux)"
            );
        }
        Self { cpu }
    }

    /// Which clock, for the suites' printed lines.
    pub fn name(&self) -> &'static str {
        if self.cpu {
            "thread CPU time"
        } else {
            "wall-clock time"
        }
    }

    /// Now, in ns from an arbitrary origin.
    pub fn now_ns(&self) -> u64 {
        if self.cpu {
            thread_cpu_ns().unwrap_or(0)
        } else {
            static ORIGIN: std::sync::OnceLock<Instant> = std::sync::OnceLock::new();
            ORIGIN.get_or_init(Instant::now).elapsed().as_nanos() as u64
        }
    }
}

/// The calling thread's CPU time so far (ns): `clock_gettime(CLOCK_THREAD_CPUTIME_ID)`, exact
/// to the nanosecond (the scheduler's statistics in `/proc` advance only at ticks).
#[cfg(all(target_os = "linux", target_pointer_width = "64"))]
fn thread_cpu_ns() -> Option<u64> {
    #[repr(C)]
    struct Timespec {
        tv_sec: i64,
        tv_nsec: i64,
    }
    extern "C" {
        fn clock_gettime(clock: i32, tp: *mut Timespec) -> i32;
    }
    const CLOCK_THREAD_CPUTIME_ID: i32 = 3;
    let mut t = Timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `clock_gettime` (the C library std links on Linux) writes one `timespec` (two
    // 64-bit integers on 64-bit Linux) to a valid pointer.
    let rc = unsafe { clock_gettime(CLOCK_THREAD_CPUTIME_ID, &mut t) };
    (rc == 0).then(|| t.tv_sec as u64 * 1_000_000_000 + t.tv_nsec as u64)
}

/// No thread CPU clock here.
#[cfg(not(all(target_os = "linux", target_pointer_width = "64")))]
fn thread_cpu_ns() -> Option<u64> {
    None
}

impl Measurement for Clock {
    type Intermediate = u64;
    type Value = u64;
    fn start(&self) -> u64 {
        self.now_ns()
    }
    fn end(&self, start: u64) -> u64 {
        self.now_ns().saturating_sub(start)
    }
    fn add(&self, a: &u64, b: &u64) -> u64 {
        a + b
    }
    fn zero(&self) -> u64 {
        0
    }
    fn to_f64(&self, v: &u64) -> f64 {
        *v as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        &Nanoseconds
    }
}

/// Times in ns shown as ns, µs, ms or s.
struct Nanoseconds;

impl ValueFormatter for Nanoseconds {
    fn scale_values(&self, typical: f64, values: &mut [f64]) -> &'static str {
        let (factor, unit) = if typical < 1e3 {
            (1.0, "ns")
        } else if typical < 1e6 {
            (1e-3, "µs")
        } else if typical < 1e9 {
            (1e-6, "ms")
        } else {
            (1e-9, "s")
        };
        for v in values {
            *v *= factor;
        }
        unit
    }
    fn scale_throughputs(
        &self,
        _typical: f64,
        _t: &Throughput,
        values: &mut [f64],
    ) -> &'static str {
        // No suite states a throughput; shown per call.
        for v in values {
            *v = 1e9 / *v;
        }
        "calls/s"
    }
    fn scale_for_machines(&self, _values: &mut [f64]) -> &'static str {
        "ns"
    }
}

/// The median time (ns, on [`Clock::from_env`]) of one call of `f`, over 15 batches of calls
/// of about 2 ms each: for the ratios a suite prints, measured side by side in one run.
pub fn time_ns<R>(mut f: impl FnMut() -> R) -> f64 {
    let clock = Clock::from_env();
    let t0 = Instant::now();
    let mut calls = 0u64;
    while t0.elapsed() < Duration::from_millis(2) {
        std::hint::black_box(f());
        calls += 1;
    }
    let mut batches: Vec<f64> = (0..15)
        .map(|_| {
            let t = clock.start();
            for _ in 0..calls {
                std::hint::black_box(f());
            }
            clock.end(t) as f64 / calls as f64
        })
        .collect();
    batches.sort_by(f64::total_cmp);
    batches[batches.len() / 2]
}

/// A time in ns as the suites print it (ns, µs or ms).
pub fn show_ns(t: f64) -> String {
    if t < 1e3 {
        format!("{t:.1} ns")
    } else if t < 1e6 {
        format!("{:.2} µs", t / 1e3)
    } else {
        format!("{:.2} ms", t / 1e6)
    }
}
