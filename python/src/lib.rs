//! `railcurve._core`: the Python extension module over the railcurve analysis library.
//!
//! Deliberately thin: every function takes plain values and JSON documents of the library's
//! own serde types (`SetupSpec`, `CaseSpec`, `EntrySpec`, `Vary`, `SweepCurve`, `Task`,
//! `RoughnessStudy`) and returns the JSON of the library's typed report, which the pure-Python
//! package (`python/railcurve`) turns into result objects with NumPy arrays. The JSON numbers
//! are the shortest strings that read back to the same `f64`, so nothing is lost on the way.
//!
//! Every call releases the GIL while it runs (`Python::detach`), so threads run analyses in
//! parallel; a bad input is a `railcurve.InputError` carrying the library's message; a panic
//! (a bug) is caught at the boundary and becomes `railcurve.InternalError`, never an abort.
//! Contact tables are cached for the life of the process, keyed by the profiles' content.

use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use railcurve::contact_tools::{self as ct, CreepRequest, GeometryRequest, Kinematics};
use railcurve::linear::Equilibrium;
use railcurve::roughness::{self, Realisation, RoughnessStudy};
use railcurve::runtime::track::spectrum::{FraClass, SyntheticIrregularity};
use railcurve::setup::{SetupSpec, TableCache};
use railcurve::shard::Shard;
use railcurve::sweep::{self, SweepCurve, Task, Vary};
use serde::de::DeserializeOwned;
use serde::Serialize;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::OnceLock;

create_exception!(
    railcurve,
    InputError,
    PyValueError,
    "Bad input: the message names the field and the fix (the command line's exit code 2)."
);
create_exception!(
    railcurve,
    InternalError,
    PyRuntimeError,
    "A bug in railcurve (a Rust panic caught at the boundary); please report it with the input."
);

/// The process-wide contact-table cache.
fn cache() -> &'static TableCache {
    static CACHE: OnceLock<TableCache> = OnceLock::new();
    CACHE.get_or_init(TableCache::new)
}

fn parse<T: DeserializeOwned>(what: &str, json: &str) -> Result<T, String> {
    serde_json::from_str(json).map_err(|e| format!("{what}: {e}"))
}

fn to_json<T: Serialize>(v: &T) -> Result<String, String> {
    serde_json::to_string(v).map_err(|e| format!("cannot encode the result: {e}"))
}

/// Run `f` without the GIL, turning its error into `InputError` and a panic into
/// `InternalError`.
fn guarded<F>(py: Python<'_>, f: F) -> PyResult<String>
where
    F: FnOnce() -> Result<String, String> + Send,
{
    let r = py.detach(|| catch_unwind(AssertUnwindSafe(f)));
    match r {
        Ok(Ok(s)) => Ok(s),
        Ok(Err(m)) => Err(InputError::new_err(m)),
        Err(p) => {
            let m = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "unknown panic".into());
            Err(InternalError::new_err(format!(
                "internal error in railcurve (a bug, please report it with the input): {m}"
            )))
        }
    }
}

fn setup(json: &str) -> Result<SetupSpec, String> {
    parse("model set-up", json)
}

fn equilibrium(curve: Option<&str>) -> Result<Equilibrium, String> {
    match curve {
        None => Ok(Equilibrium::Tangent),
        Some(c) => {
            let case: railcurve::case::CaseSpec = parse("curve", c)?;
            let c = case.resolve().map_err(|e| e.to_string())?;
            Ok(Equilibrium::Curve {
                curvature: c.curvature,
                cant: c.cant,
            })
        }
    }
}

/// The built-in models: name, summary, default deck, bodies, DOFs, parameters.
#[pyfunction]
fn models(py: Python<'_>) -> PyResult<String> {
    guarded(py, || {
        let v: Vec<serde_json::Value> = railcurve::models::BUILTINS
            .iter()
            .map(|b| {
                let m = (b.build)();
                let i = m.info();
                serde_json::json!({
                    "name": b.name,
                    "summary": b.summary,
                    "default_deck": b.default_deck,
                    "bodies": i.bodies.len(),
                    "dofs": i.n_dof(),
                    "params": i.params.len(),
                })
            })
            .collect();
        to_json(&v)
    })
}

/// Configure a set-up (no contact tables): model name, parameters with units and origins,
/// notes, deck keys the model does not use, and the fingerprint.
#[pyfunction]
fn configure(py: Python<'_>, setup_json: &str) -> PyResult<String> {
    let s = setup_json.to_string();
    guarded(py, move || {
        let spec = setup(&s)?;
        let c = spec.configure().map_err(|e| e.to_string())?;
        let cc = c.contact_config().map_err(|e| e.to_string())?;
        to_json(&serde_json::json!({
            "mu": cc.options.friction,
            "name": c.model.info().name,
            "label": c.label,
            "deck": c.decks.name(),
            "params": c.params,
            "contact": c.contact_settings,
            "notes": c.notes,
            "unused_deck_keys": c.unused_deck_keys,
            "fingerprint": spec.fingerprint(),
        }))
    })
}

/// Steady curving on a case (`CaseSpec` JSON): the `SteadyResult` JSON (what `railcurve
/// steady --json` prints).
#[pyfunction]
fn steady(py: Python<'_>, setup_json: &str, case_json: &str) -> PyResult<String> {
    let (s, c) = (setup_json.to_string(), case_json.to_string());
    guarded(py, move || {
        let case: railcurve::case::CaseSpec = parse("case", &c)?;
        let case = case.resolve().map_err(|e| e.to_string())?;
        let a = setup(&s)?.build(cache()).map_err(|e| e.to_string())?;
        to_json(&a.steady(&case).map_err(|e| e.to_string())?)
    })
}

/// The Rust-side time of [`steady`]'s work, for the overhead benchmark: seconds spent setting
/// the model up (tables from the cache), solving, and encoding the result, as JSON.
#[pyfunction]
fn timed_steady(py: Python<'_>, setup_json: &str, case_json: &str) -> PyResult<String> {
    let (s, c) = (setup_json.to_string(), case_json.to_string());
    guarded(py, move || {
        let t0 = std::time::Instant::now();
        let case: railcurve::case::CaseSpec = parse("case", &c)?;
        let case = case.resolve().map_err(|e| e.to_string())?;
        let a = setup(&s)?.build(cache()).map_err(|e| e.to_string())?;
        let t1 = std::time::Instant::now();
        let r = a.steady(&case).map_err(|e| e.to_string())?;
        let t2 = std::time::Instant::now();
        let text = to_json(&r)?;
        let t3 = std::time::Instant::now();
        to_json(&serde_json::json!({
            "setup_s": (t1 - t0).as_secs_f64(),
            "solve_s": (t2 - t1).as_secs_f64(),
            "encode_s": (t3 - t2).as_secs_f64(),
            "bytes": text.len(),
        }))
    })
}

/// Linear critical speed in `[v_min, v_max]` m/s about tangent track or a curve.
#[pyfunction]
#[pyo3(signature = (setup_json, v_min, v_max, curve_json=None))]
fn critical_speed(
    py: Python<'_>,
    setup_json: &str,
    v_min: f64,
    v_max: f64,
    curve_json: Option<&str>,
) -> PyResult<String> {
    let (s, c) = (setup_json.to_string(), curve_json.map(str::to_string));
    guarded(py, move || {
        let eq = equilibrium(c.as_deref())?;
        let a = setup(&s)?.build(cache()).map_err(|e| e.to_string())?;
        to_json(
            &a.critical_speed(eq, v_min, v_max)
                .map_err(|e| e.to_string())?,
        )
    })
}

/// Eigenvalues at one speed (m/s) about tangent track or a curve.
#[pyfunction]
#[pyo3(signature = (setup_json, speed_mps, curve_json=None))]
fn eigen(
    py: Python<'_>,
    setup_json: &str,
    speed_mps: f64,
    curve_json: Option<&str>,
) -> PyResult<String> {
    let (s, c) = (setup_json.to_string(), curve_json.map(str::to_string));
    guarded(py, move || {
        let eq = equilibrium(c.as_deref())?;
        let a = setup(&s)?.build(cache()).map_err(|e| e.to_string())?;
        to_json(&a.eigen(eq, speed_mps).map_err(|e| e.to_string())?)
    })
}

/// A run (`DriveSpec` JSON: the curve-entry shorthand or a route spec, the integrator, the
/// start), over FRA-class alignment (class, seed) if given; the run's JSON with its
/// `summary` added.
#[pyfunction]
#[pyo3(signature = (setup_json, entry_json, fra_class=None, irregularity_seed=1))]
fn simulate(
    py: Python<'_>,
    setup_json: &str,
    entry_json: &str,
    fra_class: Option<u8>,
    irregularity_seed: u64,
) -> PyResult<String> {
    let (s, e) = (setup_json.to_string(), entry_json.to_string());
    guarded(py, move || {
        let spec: railcurve::simulate::DriveSpec = parse("run", &e)?;
        let drive = spec.resolve().map_err(|e| e.to_string())?;
        let irr = match fra_class {
            None => None,
            Some(c) => {
                let class = FraClass::from_number(c)
                    .map_err(|_| format!("fra_class = {c}: FRA track classes are 1 to 6"))?;
                Some(
                    SyntheticIrregularity::fra_alignment(
                        class,
                        roughness::BAND_M.0,
                        roughness::BAND_M.1,
                        roughness::COMPONENTS,
                        irregularity_seed,
                    )
                    .map_err(|e| e.to_string())?,
                )
            }
        };
        let a = setup(&s)?.build(cache()).map_err(|e| e.to_string())?;
        let run = railcurve::simulate::drive_on(
            a.model.as_ref(),
            &a.contact,
            &drive,
            irr.as_ref().map(|i| i as _),
        )
        .map_err(|e| e.to_string())?;
        let mut v = serde_json::to_value(&run).map_err(|e| e.to_string())?;
        if let Some(o) = v.as_object_mut() {
            o.insert(
                "summary".into(),
                serde_json::to_value(run.summary()).map_err(|e| e.to_string())?,
            );
        }
        to_json(&v)
    })
}

/// Resolve a curve entry (`EntrySpec` JSON, the seed's units) to the SI `CurveEntry` JSON.
#[pyfunction]
fn resolve_entry(py: Python<'_>, entry_json: &str) -> PyResult<String> {
    let e = entry_json.to_string();
    guarded(py, move || {
        let spec: railcurve::simulate::EntrySpec = parse("curve entry", &e)?;
        to_json(&spec.resolve().map_err(|e| e.to_string())?)
    })
}

/// Contact geometry of a profile pair (lengths in mm as the command line takes them).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (wheel, rail, gauge_mm=None, flange_back_mm=None, r0_mm=None, rail_rotation_rad=None, roll_kinematics="auto", y_max_mm=None, step_mm=None, import_settings=None))]
fn geometry(
    py: Python<'_>,
    wheel: &str,
    rail: &str,
    gauge_mm: Option<f64>,
    flange_back_mm: Option<f64>,
    r0_mm: Option<f64>,
    rail_rotation_rad: Option<f64>,
    roll_kinematics: &str,
    y_max_mm: Option<f64>,
    step_mm: Option<f64>,
    import_settings: Option<String>,
) -> PyResult<String> {
    let (w, r, k) = (
        wheel.to_string(),
        rail.to_string(),
        roll_kinematics.to_string(),
    );
    guarded(py, move || {
        let d = GeometryRequest::default();
        let mm = |v: Option<f64>, default: f64| v.map_or(default, |v| v * 1e-3);
        let kinematics: Kinematics = k.parse().map_err(|e| format!("roll_kinematics {e}"))?;
        // The profile-convention and gauge-point keys, resolved as the `[contact]` keys of a
        // deck are (`profile_convention`, `wheel_mirror_y`, ..., `gauge_point_mm`).
        let mut settings = railcurve::setup::ContactSettings::default();
        if let Some(text) = &import_settings {
            let keys: std::collections::BTreeMap<String, String> =
                parse("geometry keywords", text)?;
            for (key, value) in &keys {
                settings
                    .set(key, value, "keyword")
                    .map_err(|e| e.to_string())?;
            }
        }
        let config =
            railcurve::setup::ContactConfig::resolve(&settings, None).map_err(|e| e.to_string())?;
        let req = GeometryRequest {
            wheel: w,
            rail: r,
            gauge_m: mm(gauge_mm, d.gauge_m),
            flange_back_m: mm(flange_back_mm, d.flange_back_m),
            r0_m: mm(r0_mm, d.r0_m),
            rail_rotation: rail_rotation_rad,
            kinematics,
            y_max_m: mm(y_max_mm, d.y_max_m),
            step_m: mm(step_mm, d.step_m),
            import: config.import,
            gauge_reference: config.track.gauge_reference,
        };
        let g = ct::geometry(&req).map_err(|e| e.to_string())?;
        to_json(&g.document())
    })
}

/// Creep forces of one patch (semi-axes in mm as the command line takes them).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (a_mm, b_mm, normal_n, xi, eta, spin_per_m, mu, law="she", poisson=ct::CREEP_DEFAULT_POISSON, shear_modulus_pa=ct::CREEP_DEFAULT_SHEAR_MODULUS))]
fn creep(
    py: Python<'_>,
    a_mm: f64,
    b_mm: f64,
    normal_n: f64,
    xi: f64,
    eta: f64,
    spin_per_m: f64,
    mu: f64,
    law: &str,
    poisson: f64,
    shear_modulus_pa: f64,
) -> PyResult<String> {
    let law = law.to_string();
    guarded(py, move || {
        let req = CreepRequest {
            a_m: a_mm * 1e-3,
            b_m: b_mm * 1e-3,
            normal_n,
            xi,
            eta,
            spin_per_m,
            mu,
            law: law.parse().map_err(|e| format!("law `{law}`: {e}"))?,
            poisson,
            shear_modulus_pa,
        };
        to_json(&ct::creep(&req).map_err(|e| e.to_string())?)
    })
}

/// Plan a sweep: the grid (`Vary`), the curves, the tasks, the parameter's unit, the model
/// name and the run's fingerprint.
#[pyfunction]
#[pyo3(signature = (setup_json, vary, log, curve_deg, superelevation_in, rail_spacing_m, cant_deficiency_in, speed_mps=None))]
#[allow(clippy::too_many_arguments)]
fn sweep_plan(
    py: Python<'_>,
    setup_json: &str,
    vary: &str,
    log: bool,
    curve_deg: Vec<f64>,
    superelevation_in: f64,
    rail_spacing_m: f64,
    cant_deficiency_in: f64,
    speed_mps: Option<f64>,
) -> PyResult<String> {
    let (s, v) = (setup_json.to_string(), vary.to_string());
    guarded(py, move || {
        let spec = setup(&s)?;
        let c = spec.configure().map_err(|e| e.to_string())?;
        let vary = Vary::parse(&v, c.model.as_ref(), log).map_err(|e| e.to_string())?;
        let info = c.model.info();
        let unit = info
            .param_index(&vary.key)
            .map(|i| railcurve::units::si_unit(info.params[i].dim))
            .unwrap_or_default();
        let curves = sweep::curves_from_degrees(
            &curve_deg,
            superelevation_in,
            rail_spacing_m,
            cant_deficiency_in,
            speed_mps,
        )
        .map_err(|e| e.to_string())?;
        let tasks = sweep::tasks(curves.len(), vary.values.len());
        to_json(&serde_json::json!({
            "fingerprint": sweep::fingerprint(&spec, &vary, &curves),
            "model": info.name,
            "unit": unit,
            "vary": vary,
            "curves": curves,
            "tasks": tasks,
        }))
    })
}

/// Run tasks of a planned sweep (all of them on rayon's pool when `tasks_json` is `None`):
/// the points, sorted by curve and grid index.
#[pyfunction]
#[pyo3(signature = (setup_json, vary_json, curves_json, tasks_json=None))]
fn sweep_run(
    py: Python<'_>,
    setup_json: &str,
    vary_json: &str,
    curves_json: &str,
    tasks_json: Option<&str>,
) -> PyResult<String> {
    let (s, v, c, t) = (
        setup_json.to_string(),
        vary_json.to_string(),
        curves_json.to_string(),
        tasks_json.map(str::to_string),
    );
    guarded(py, move || {
        let spec = setup(&s)?;
        let vary: Vary = parse("vary", &v)?;
        let curves: Vec<SweepCurve> = parse("curves", &c)?;
        let tasks: Vec<Task> = match t {
            Some(t) => parse("tasks", &t)?,
            None => sweep::tasks(curves.len(), vary.values.len()),
        };
        let pts = sweep::run_tasks(&spec, cache(), &vary, &curves, &tasks, &[], &|_| {})
            .map_err(|e| e.to_string())?;
        to_json(&pts)
    })
}

/// Check a roughness study (`RoughnessStudy` JSON) on a set-up: its fingerprint.
#[pyfunction]
fn roughness_plan(py: Python<'_>, setup_json: &str, study_json: &str) -> PyResult<String> {
    let (s, st) = (setup_json.to_string(), study_json.to_string());
    guarded(py, move || {
        let spec = setup(&s)?;
        let study: RoughnessStudy = parse("study", &st)?;
        study.validate().map_err(|e| e.to_string())?;
        let c = spec.configure().map_err(|e| e.to_string())?;
        let mu = c
            .contact_config()
            .map_err(|e| e.to_string())?
            .options
            .friction;
        to_json(&serde_json::json!({
            "fingerprint": study.fingerprint(&spec),
            "model": c.model.info().name,
            "deck_mu": mu,
        }))
    })
}

/// Run realisations of a roughness study (all when `indices` is `None`), in parallel.
#[pyfunction]
#[pyo3(signature = (setup_json, study_json, indices=None))]
fn roughness_run(
    py: Python<'_>,
    setup_json: &str,
    study_json: &str,
    indices: Option<Vec<usize>>,
) -> PyResult<String> {
    let (s, st) = (setup_json.to_string(), study_json.to_string());
    guarded(py, move || {
        let spec = setup(&s)?;
        let study: RoughnessStudy = parse("study", &st)?;
        let idx = indices.unwrap_or_else(|| (0..study.realisations).collect());
        to_json(&roughness::run_selection(&spec, cache(), &study, &idx).map_err(|e| e.to_string())?)
    })
}

/// Summarise every realisation of a study: the `RoughnessReport` JSON.
#[pyfunction]
fn roughness_summary(
    py: Python<'_>,
    study_json: &str,
    realisations_json: &str,
) -> PyResult<String> {
    let (st, r) = (study_json.to_string(), realisations_json.to_string());
    guarded(py, move || {
        let study: RoughnessStudy = parse("study", &st)?;
        let rs: Vec<Realisation> = parse("realisations", &r)?;
        to_json(&roughness::summarize(&study, rs).map_err(|e| e.to_string())?)
    })
}

/// The task numbers of shard `index` of `count` among `n_tasks`.
#[pyfunction]
fn shard_tasks(index: usize, count: usize, n_tasks: usize) -> PyResult<Vec<usize>> {
    let s = Shard::new(index, count).map_err(|e| InputError::new_err(e.to_string()))?;
    Ok(s.tasks(n_tasks))
}

/// A deliberate panic, to test that none crosses the boundary.
#[pyfunction]
fn _panic_for_tests(py: Python<'_>) -> PyResult<String> {
    guarded(py, || panic!("deliberate test panic"))
}

/// The extension module.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("InputError", m.py().get_type::<InputError>())?;
    m.add("InternalError", m.py().get_type::<InternalError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add(
        "STANDARD_RAIL_SPACING_M",
        railcurve::runtime::track::geometry::STANDARD_RAIL_SPACING,
    )?;
    for f in [
        wrap_pyfunction!(models, m)?,
        wrap_pyfunction!(configure, m)?,
        wrap_pyfunction!(steady, m)?,
        wrap_pyfunction!(timed_steady, m)?,
        wrap_pyfunction!(critical_speed, m)?,
        wrap_pyfunction!(eigen, m)?,
        wrap_pyfunction!(simulate, m)?,
        wrap_pyfunction!(resolve_entry, m)?,
        wrap_pyfunction!(geometry, m)?,
        wrap_pyfunction!(creep, m)?,
        wrap_pyfunction!(sweep_plan, m)?,
        wrap_pyfunction!(sweep_run, m)?,
        wrap_pyfunction!(roughness_plan, m)?,
        wrap_pyfunction!(roughness_run, m)?,
        wrap_pyfunction!(roughness_summary, m)?,
        wrap_pyfunction!(shard_tasks, m)?,
        wrap_pyfunction!(_panic_for_tests, m)?,
    ] {
        m.add_function(f)?;
    }
    Ok(())
}
