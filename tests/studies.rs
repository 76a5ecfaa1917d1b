//! The studies reach the seed's conclusions (checked on their typed reports: the findings'
//! verdicts and the numbers behind them), and sweeps resume from the points an interrupted run
//! finished.

use railcurve::setup::{SetupSpec, TableCache};
use railcurve::steady::CurveCase;
use railcurve::studies::{baseline, parametric, tradeoff, Verdict};
use railcurve::sweep::{run, Point, SweepCurve, Vary};
use railcurve::tradeoff::{RegionClass, RegionMap, TARGET_CRITICAL_SPEED};

/// The main job: every case converges, the soft-primary cases are there, and the seed's
/// conclusions on profiles (single-point needs less flanging work than two-point: seed §3.2.1)
/// and on the softer primary suspension (seed §3.3.1) are found in every comparison; the radial
/// designs are the design decks' (their steering elements are not zero).
#[test]
fn baseline_study_reaches_the_seed_conclusions() {
    let r = baseline::baseline_study(&TableCache::new()).unwrap();
    assert_eq!(r.rows.len(), 3 * 2 * 4);
    assert_eq!(r.soft_rows.len(), 2);
    assert_eq!(
        r.not_converged(),
        0,
        "{:?}",
        r.rows
            .iter()
            .filter(|x| !x.result.converged)
            .map(|x| (&x.design, &x.wheel, x.curve_deg))
            .collect::<Vec<_>>()
    );
    let f = r.finding("single_point_profile").unwrap();
    assert_eq!(
        (f.verdict, f.agree, f.of),
        (Verdict::Agrees, 12, 12),
        "{f:?}"
    );
    let f = r.finding("soft_primary_less_work").unwrap();
    assert_eq!(f.verdict, Verdict::Agrees, "{f:?}");
    let f = r.finding("radial_less_work").unwrap();
    assert_eq!((f.verdict, f.of), (Verdict::Agrees, 16), "{f:?}");
    // The forced-steered design's linkage acts: its 10° work differs from the conventional
    // truck's by far more than solver noise.
    let w = |d: &str| {
        r.find(d, "aar-1in20", 10.0)
            .and_then(|x| x.flanging_wheel_work_n)
            .unwrap()
    };
    assert!(w("forced-steered") < 0.8 * w("conventional"));
}

fn ten_degrees() -> Vec<SweepCurve> {
    vec![SweepCurve {
        label: "10°".into(),
        case: CurveCase {
            curvature: 1.0 / 174.86,
            cant: 0.1,
            speed: 13.2,
        },
    }]
}

/// A sweep given the points of an interrupted run keeps them (here a point with a marker value
/// that a real solve would not give) and computes only the rest; the fingerprint of a run
/// changes with the swept grid, the overrides and the model, so that a checkpoint of another
/// run is recognised.
#[test]
fn interrupted_sweep_resumes_and_runs_are_fingerprinted() {
    let spec = SetupSpec::builtin("conventional");
    let model = spec.configure().unwrap().model;
    let vary = Vary::parse("k_px=1e6:4e6:4", model.as_ref(), false).unwrap();
    let curves = ten_degrees();
    let marker = Point {
        curve: 0,
        index: 0,
        value: 1e6,
        converged: true,
        status: "converged".into(),
        flanging_work_n: Some(1234.5),
        total_work_n: Some(1e3),
        lead_aoa_rad: Some(1e-3),
        lead_outer_force_n: Some(1e4),
        lead_l_over_v: Some(0.5),
    };
    let seen = std::sync::Mutex::new(0usize);
    let points = run(
        &spec,
        &TableCache::new(),
        &vary,
        &curves,
        std::slice::from_ref(&marker),
        &|_| *seen.lock().unwrap() += 1,
    )
    .unwrap();
    assert_eq!(points.len(), 4);
    assert_eq!(points[0], marker, "the finished point must be kept");
    assert_eq!(
        *seen.lock().unwrap(),
        3,
        "only the other three are computed"
    );
    assert!(points[1..]
        .iter()
        .all(|p| p.converged && p.flanging_work_n != Some(1234.5)));
    use railcurve::sweep::fingerprint;
    let f = fingerprint(&spec, &vary, &curves);
    assert_eq!(f, fingerprint(&spec, &vary, &curves));
    let other_grid = Vary::parse("k_px=1e6:4e6:5", model.as_ref(), false).unwrap();
    assert_ne!(f, fingerprint(&spec, &other_grid, &curves));
    assert_ne!(
        f,
        fingerprint(&spec.clone().set("k_py", "1e6"), &vary, &curves)
    );
    assert_ne!(
        f,
        fingerprint(&SetupSpec::builtin("self-steered"), &vary, &curves)
    );
    assert_ne!(
        f,
        fingerprint(&spec.clone().contact("mu", "0.3"), &vary, &curves)
    );
}

/// Bad sweep specifications name the problem.
#[test]
fn bad_vary_is_rejected_with_the_key_named() {
    let model = (railcurve::models::find("conventional").unwrap().build)();
    let e = Vary::parse("kpx=1:2:3", model.as_ref(), false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("kpx") && e.contains("k_px"), "{e}");
    let e = Vary::parse("k_px=1 m:2:3", model.as_ref(), false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("START"), "{e}");
    let e = Vary::parse("k_px=0:2:3", model.as_ref(), true)
        .unwrap_err()
        .to_string();
    assert!(e.contains("--log"), "{e}");
    // A grid reaching outside the declared bounds (`a` in (0 m, 10 m)) is refused before any
    // point is solved, naming the end.
    let e = Vary::parse("a=0.5 m:12 m:3", model.as_ref(), false)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("STOP: parameter `a` = 12 m") && e.contains("< 10 m"),
        "{e}"
    );
}

/// The parametric study reproduces the seed's profile and stiffness conclusions, covers the
/// figure families it names, and the single-wheelset maps and misalignment tables.
#[test]
fn parametric_study_reaches_the_seed_conclusions() {
    let r = parametric::parametric_study(&TableCache::new()).unwrap();
    let (n, nc) = (r.solves(), r.not_converged());
    assert!(
        n > 500 && nc * 100 < n,
        "{n} solves, {nc} without equilibrium"
    );
    let f = r.finding("single_point_profile").unwrap();
    assert_eq!(f.verdict, Verdict::Agrees, "{f:?}");
    assert!(f.of > 150 && f.agree * 10 >= f.of * 9, "{f:?}");
    let f = r.finding("soft_primary_less_work").unwrap();
    assert!(f.agree >= 7 && f.of == 8, "{f:?}");
    for id in [
        "forced_steered_least_work_aar",
        "forced_steered_least_work_heumann",
    ] {
        assert_eq!(r.finding(id).unwrap().verdict, Verdict::Agrees);
    }
    for fig in [
        "figs 3.9, 3.11, 3.13",
        "fig 3.16",
        "fig 3.20",
        "figs 3.30, 3.31",
    ] {
        assert!(
            r.families.iter().any(|f| f.seed.contains(fig)),
            "no family for {fig}"
        );
    }
    assert_eq!(
        r.maps.len(),
        4,
        "force/moment maps: 2 wheels × curve and tangent"
    );
    assert_eq!(r.misalignments.len(), 3 * 5 * 2);
    assert!(r.misalignments.iter().all(|m| m.result.converged));
    // A softer kpx lowers the 10° work of the conventional truck with AAR wheels: the first
    // grid point (1e4 lbf/ft) needs less than the seed's baseline 5e5 lbf/ft.
    let s = r
        .series_of("fig3_09_conventional_kpx", 10.0, "aar-1in20")
        .unwrap()
        .work();
    let near = |x: f64| {
        s.iter()
            .min_by(|a, b| {
                (a.0.ln() - x.ln())
                    .abs()
                    .total_cmp(&(b.0.ln() - x.ln()).abs())
            })
            .unwrap()
            .1
    };
    assert!(near(1e4) < 0.8 * near(5e5), "{s:?}");
}

/// The tradeoff study: the conventional truck's stiffness/stability tradeoff is found, every
/// family is tuned to 120 mph within 0.1 %, the single-point profile needs less work at equal
/// stability, and both design-region boundaries cross the 13×13 grid (a boundary spanning the
/// plane crosses at least 12 cells); no region design is undetermined. (With these
/// representative data no grid design meets both criteria: the stable designs are the stiff-
/// bending ones, which curve worse than half the tuned conventional truck's work.)
#[test]
fn tradeoff_study_tunes_designs_and_finds_the_tradeoff() {
    let r = tradeoff::tradeoff_study(&TableCache::new()).unwrap();
    let f = r.finding("conventional_tradeoff").unwrap();
    assert_eq!((f.verdict, f.of), (Verdict::Agrees, 2), "{f:?}");
    let f = r.finding("single_point_equal_stability").unwrap();
    assert_eq!(f.verdict, Verdict::Agrees, "{f:?}");
    let conv = r.tuned_design("conventional", "aar-1in20").unwrap();
    assert_eq!(conv.key, "k_px");
    for t in &r.tuned {
        assert!(
            (t.critical_speed_mps / TARGET_CRITICAL_SPEED - 1.0).abs() < 1e-3,
            "{} {}: {}",
            t.family,
            t.wheel,
            t.critical_speed_mps
        );
    }
    assert!(r.tuned.len() >= 6, "{:?}", r.untuned);
    let m = &r.regions;
    assert!(RegionMap::segments(&m.stability_boundary) >= 12);
    assert!(RegionMap::segments(&m.curving_boundary) >= 6);
    assert_eq!(m.count(RegionClass::Undetermined), 0);
    assert!(m.count(RegionClass::StableOnly) > 0 && m.count(RegionClass::CurvesWellOnly) > 0);
    assert_eq!(r.failures(), 0);
}

/// A sweep's points do not depend on which of its tasks run together (the property that makes
/// shards and Dask jobs give the unsharded table): the tasks of each of three shards, run on
/// their own, give the whole run's points bit for bit; and warm starts along a task reach the
/// cold solution of each point (to the solver's tolerance).
#[test]
fn sweep_tasks_are_independent_of_their_grouping() {
    use railcurve::shard::Shard;
    use railcurve::steady::{solve, SteadySettings};
    use railcurve::sweep::{run_tasks, shard_tasks, tasks, CHAIN_LEN};
    let spec = SetupSpec::builtin("conventional");
    let model = spec.configure().unwrap().model;
    let vary = Vary::parse("k_px=1e5 lbf/ft:1e7 lbf/ft:40", model.as_ref(), true).unwrap();
    let curves = ten_degrees();
    let cache = TableCache::new();
    let all = run(&spec, &cache, &vary, &curves, &[], &|_| {}).unwrap();
    assert_eq!(tasks(1, 40).len(), 40_usize.div_ceil(CHAIN_LEN));
    let mut merged = Vec::new();
    for i in 0..3 {
        let mine = shard_tasks(Shard::new(i, 3).unwrap(), 1, 40);
        merged.extend(run_tasks(&spec, &cache, &vary, &curves, &mine, &[], &|_| {}).unwrap());
    }
    merged.sort_by_key(|p| (p.curve, p.index));
    assert_eq!(merged, all);
    // The last point of the first task, warm-started 15 times, against a cold solve.
    let mut a = spec.build(&cache).unwrap();
    let k = CHAIN_LEN - 1;
    a.set_param("k_px", vary.values[k]).unwrap();
    let cold = solve(
        a.model.as_ref(),
        &a.contact,
        &curves[0].case,
        None,
        &SteadySettings::default(),
    )
    .unwrap();
    let w = all[k].flanging_work_n.unwrap();
    let c = cold.flanging_wheel_work_n.unwrap();
    assert!((w - c).abs() <= 1e-6 * c.abs(), "warm {w} vs cold {c}");
}

/// The curve-entry study (the seed's chapter 5) on a reduced configuration — the conventional
/// truck with half carbody, new AAR 1:20 wheels, the 10° entry at 45 ft/s with 60 m of curve,
/// spirals of 50 and 300 ft, and tangent runs at 150 ft/s and 1.2 V_cr: every run completes, the
/// entry settles on the steady state (force within 2 % at the end), the shorter spiral gives
/// the larger peak force, and the tangent runs decay below V_cr and hunt above it.
#[test]
fn curve_entry_study_trends_on_a_reduced_configuration() {
    use railcurve::studies::curve_entry::{curve_entry_study, Config, Vehicle};
    use railcurve::studies::Verdict;
    let config = Config {
        vehicles: vec![Vehicle {
            name: "conventional".into(),
            model: "conventional".into(),
            deck: "transit-baseline".into(),
        }],
        wheels: vec!["aar-1in20".into()],
        entries: vec![(10.0, 45.0)],
        spirals_ft: vec![50.0, 300.0],
        tangent_speeds_fps: vec![150.0],
        curve_m: 60.0,
        tangent_run_m: 300.0,
        above_critical: true,
    };
    let r = curve_entry_study(&config, &railcurve::setup::TableCache::new()).unwrap();
    assert_eq!(r.failures(), 0);
    assert_eq!(
        (r.entries.len(), r.spirals.len(), r.tangent.len()),
        (1, 2, 2)
    );
    for id in [
        "settles_on_steady_state",
        "shorter_spiral_larger_peak",
        "tangent_runs_match_critical_speed",
    ] {
        let f = r.finding(id).unwrap();
        assert_eq!(f.verdict, Verdict::Agrees, "{id}: {}", f.detail);
        assert!(f.of >= 1, "{id}");
    }
    assert_eq!(
        r.finding("tangent_runs_match_critical_speed").unwrap().of,
        2
    );
    let e = &r.entries[0];
    assert!(
        e.flange_onset_m().is_some_and(|s| s > 10.0),
        "{:?}",
        e.flange_onset_m()
    );
    let over = e.force_overshoot().unwrap();
    assert!(over > 0.0 && over < 0.25, "{over}");
}
