//! The seed's baseline curve entry (`railcurve simulate MODEL --speed-fps 45`: 10 m tangent,
//! 150 ft spiral, 60 m of a 10° curve with 6 in superelevation) integrated by calling the
//! runtime directly, so that integrator settings can be varied; shared by `benches/dynamics.rs`
//! and `tests/dynamics.rs`.
//!
//! It follows `railcurve::simulate::curve_entry_on` on smooth track step for step — the same
//! route, inputs (`fill_inputs`), initial state, output times and peak extraction — with the
//! settings as an argument; [`driver`] gives the settings that function uses. When the driver
//! gains an integrator choice, [`run`] can be replaced by a call to it.

// Each including target uses a part.
#![allow(dead_code)]

use railcurve::runtime::contact::block::WheelRailBlock;
use railcurve::runtime::integrate::{
    rosenbrock, AdaptiveSettings, IntegrationStatistics, IntegrationStatus, ModelOde, Output,
};
use railcurve::runtime::track::inputs::fill_inputs;
use railcurve::runtime::track::route::Route;
use railcurve::runtime::Model;
use railcurve::setup::{Assembly, SetupSpec, TableCache};
use railcurve::simulate::{CurveEntry, EntrySpec};
use railcurve::steady::CurveCase;
use std::time::Instant;

/// The settings `railcurve::simulate::curve_entry_on` used before the library adopted
/// [`recommended`] (kept as the baseline of the measurements).
pub fn driver() -> AdaptiveSettings {
    AdaptiveSettings {
        rtol: 1e-5,
        atol: 1e-8,
        max_step: Some(0.02),
        ..AdaptiveSettings::default()
    }
}

/// The settings this crate's measurements propose for the driver (`benches/dynamics.rs`):
/// Rodas3 with `rtol 1e-5`, `atol 1e-7` on positions (m, rad) and `1e-4` on rates (m/s, rad/s),
/// `max_step 0.05 s`. The driver's `atol 1e-8` on rates makes the error control resolve
/// lightly damped stiff modes of negligible amplitude (the 65 Hz bolster yaw on its anchor
/// rods, the wheelset against its flange) that the L-stable method otherwise damps.
pub fn recommended(c: &Case) -> AdaptiveSettings {
    AdaptiveSettings {
        rtol: 1e-5,
        atol: 1e-7,
        atol_components: split_atol(c, 1e-7, 1e-4),
        max_step: Some(0.05),
        ..AdaptiveSettings::default()
    }
}

/// A model on its default deck with the baseline entry at 45 ft/s.
pub struct Case {
    /// The assembled model.
    pub asm: Assembly,
    /// The entry.
    pub entry: CurveEntry,
}

/// The baseline case for a built-in model.
pub fn case(model: &str) -> Case {
    let asm = SetupSpec::builtin(model)
        .build(&TableCache::new())
        .expect("built-in model");
    let entry = EntrySpec {
        speed_fps: Some(45.0),
        ..EntrySpec::default()
    }
    .resolve()
    .expect("baseline entry");
    Case { asm, entry }
}

/// What one run gives.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// How it ended.
    pub status: IntegrationStatus,
    /// Peak leading outer wheel lateral force, N.
    pub peak_force_n: f64,
    /// Peak flanging-wheel work, N.
    pub peak_work_n: f64,
    /// Work counters.
    pub statistics: IntegrationStatistics,
    /// Wall-clock time of the integration, s.
    pub elapsed_s: f64,
    /// Simulated time, s.
    pub simulated_s: f64,
}

impl Outcome {
    /// Simulated over wall-clock time.
    pub fn real_time_factor(&self) -> f64 {
        self.simulated_s / self.elapsed_s.max(1e-12)
    }
    /// Largest relative deviation of the two peaks from `reference`'s.
    pub fn peak_error(&self, reference: &Outcome) -> f64 {
        let rel = |a: f64, b: f64| ((a - b) / b).abs();
        rel(self.peak_force_n, reference.peak_force_n)
            .max(rel(self.peak_work_n, reference.peak_work_n))
    }
}

/// Per-component absolute tolerances: `atol_q` on every position, `atol_v` on every rate.
pub fn split_atol(c: &Case, atol_q: f64, atol_v: f64) -> Vec<f64> {
    let n = c.asm.model.info().n_dof();
    (0..2 * n)
        .map(|i| if i < n { atol_q } else { atol_v })
        .collect()
}

/// Integrate the case with `settings` and extract the peaks as the driver does.
pub fn run(c: &Case, settings: &AdaptiveSettings) -> Outcome {
    let model: &dyn Model = c.asm.model.as_ref();
    let run = &c.entry;
    let info = model.info().clone();
    let x_body = model.body_positions();
    let x_max = x_body.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let route = Route::builder()
        .start_at(-x_max - 1.0)
        .tangent(run.tangent_m + x_max + 1.0)
        .spiral(run.spiral_m)
        .curve(run.curve_m + x_max + 1.0, run.curvature, run.cant)
        .build()
        .expect("route");
    let t_end = (run.tangent_m + run.spiral_m + run.curve_m) / run.speed;
    let n = info.n_dof();
    let v = run.speed;
    let fill = |t: f64, u: &mut [f64]| {
        fill_inputs(&route, &info, &x_body, v * t, v, 0.0, &|_| Some(0.0), u)
    };
    let mut ode = ModelOde::new(model, fill);
    let x0 = vec![0.0; 2 * n];
    let dt = run.output_every_m / run.speed;
    let times: Vec<f64> = (0..)
        .map(|k| k as f64 * dt)
        .take_while(|t| *t <= t_end + 1e-12)
        .collect();
    let clock = Instant::now();
    let sol = rosenbrock(&mut ode, 0.0, t_end, &x0, settings, &Output::Times(times))
        .expect("valid settings");
    let elapsed_s = clock.elapsed().as_secs_f64();
    // The leading wheelset's contact block, as the driver picks it.
    let lead = (0..info.bodies.len())
        .filter(|&b| info.bodies[b].wheelset)
        .max_by(|a, b| x_body[*a].total_cmp(&x_body[*b]))
        .expect("a wheelset");
    let slot = info
        .externals
        .iter()
        .position(|e| e.body == Some(lead))
        .expect("a contact on the leading wheelset");
    let block: WheelRailBlock = c.asm.contact.block_for(&info.externals[slot]).unwrap();
    let case = CurveCase {
        curvature: run.curvature,
        cant: run.cant,
        speed: run.speed,
    };
    let (outer, outward) = (case.outer(), case.outward());
    let mut u = vec![0.0; info.n_inputs()];
    let (mut peak_force_n, mut peak_work_n) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    for (t, x) in sol.t.iter().zip(&sol.x) {
        let (q, qd) = x.split_at(n);
        fill(*t, &mut u).unwrap();
        let xs = model.external_inputs(q, qd, &u).unwrap();
        let rep = block.evaluate_patches(&xs[slot]).unwrap();
        let work: f64 = rep
            .patches
            .iter()
            .filter(|p| p.side == outer)
            .map(|p| p.work)
            .sum();
        peak_work_n = peak_work_n.max(work);
        if let Some(w) = rep.wheels.iter().find(|w| w.side == outer) {
            peak_force_n = peak_force_n.max(w.lateral_force * outward);
        }
    }
    Outcome {
        status: sol.status,
        peak_force_n,
        peak_work_n,
        statistics: sol.statistics,
        elapsed_s,
        simulated_s: t_end,
    }
}
