//! Steady curving against closed forms of linear theory (conical wheels on knife-edge rails,
//! Kalker's linear law with fixed coefficients, no gravitational stiffness, no spin), plus the
//! seed's balance speeds and left/right mirror symmetry of the nonlinear solution.

use railcurve::runtime::Model;
use railcurve::setup::{ContactSetup, TableCache};
use railcurve::steady::{solve, CurveCase, SteadySettings};

mod common;

use common::linear_truck;

const LAMBDA: f64 = 0.05;
const F: f64 = 1.0e7;
const R0: f64 = 0.46;
/// The knife edges sit under the taping lines: half the flange-back spacing (1.360 m) plus
/// 0.070 m.
const L0: f64 = 0.75;

fn linear_contact() -> ContactSetup {
    ContactSetup::new(common::linear_config(F, LAMBDA, R0), &TableCache::new()).unwrap()
}

fn truck(k_px: f64, k_py: f64) -> linear_truck::linear_truck::Model {
    let mut m = linear_truck::linear_truck::Model::default();
    m.params.k_px = k_px;
    m.params.k_py = k_py;
    linear_contact().install(&mut m).unwrap();
    m
}

/// Balanced running on a curve of radius R: superelevation φ with V² κ = g tan φ, so that the
/// unbalanced lateral force vanishes and the closed forms need no lateral load.
fn balanced(radius: f64) -> CurveCase {
    let cant: f64 = 0.05;
    let speed = (railcurve::runtime::GRAVITY * radius * cant.tan()).sqrt();
    CurveCase {
        curvature: 1.0 / radius,
        cant,
        speed,
    }
}

fn state(m: &dyn Model, r: &railcurve::steady::SteadyResult, name: &str) -> f64 {
    let i = m.info().dof_index(name).unwrap();
    r.state[i].1
}

/// Newton settings for the linear-limit checks: a residual tolerance far below the forces
/// involved (tens of newtons at κ = 1e-6), so that the comparison measures the model, not the
/// stopping rule.
fn tight() -> SteadySettings {
    let mut s = SteadySettings::default();
    s.newton.residual_tol = 1e-14;
    s
}

/// The linear equations, written out by hand (Wickens, *Fundamentals of Rail Vehicle Dynamics*,
/// ch. 4; Newland 1968, Boocock 1969), with the curving-frame terms: for wheelset i at x_i,
/// relative yaw α_i = ψ_i − ψ_f − κ x_i and lateral deflection δ_i = y_i − y_f − ψ_f x_i − κ x_i²/2,
///
/// ```text
///   wheelset lateral:  2 f ψ_i − 2 k_py δ_i = 0
///   wheelset yaw:      2 f l0 (l0 κ − λ y_i / r0) − 2 k_px d² α_i = 0
///   frame lateral:     Σ 2 k_py δ_i = 0
///   frame yaw:         Σ (2 k_py x_i δ_i + 2 k_px d² α_i) = 0
/// ```
///
/// solved as a 6×6 linear system independently of the compiler. Unknowns in the order
/// y_lead, ψ_lead, y_trail, ψ_trail, y_f, ψ_f.
fn linear_theory(k_px: f64, k_py: f64, kappa: f64, a: f64, d: f64) -> [f64; 6] {
    let mut mat = nalgebra::DMatrix::<f64>::zeros(6, 6);
    let mut rhs = nalgebra::DVector::<f64>::zeros(6);
    let kb = 2.0 * k_px * d * d;
    let ky = 2.0 * k_py;
    for (w, x) in [(0usize, a), (1usize, -a)] {
        let (iy, ip) = (2 * w, 2 * w + 1);
        mat[(iy, ip)] += 2.0 * F;
        mat[(iy, iy)] -= ky;
        mat[(iy, 4)] += ky;
        mat[(iy, 5)] += ky * x;
        rhs[iy] -= ky * kappa * x * x / 2.0;
        mat[(ip, iy)] -= 2.0 * F * L0 * LAMBDA / R0;
        mat[(ip, ip)] -= kb;
        mat[(ip, 5)] += kb;
        rhs[ip] -= 2.0 * F * L0 * L0 * kappa + kb * kappa * x;
        mat[(4, iy)] += ky;
        mat[(4, 4)] -= ky;
        mat[(4, 5)] -= ky * x;
        rhs[4] += ky * kappa * x * x / 2.0;
        mat[(5, iy)] += ky * x;
        mat[(5, 4)] -= ky * x;
        mat[(5, 5)] -= ky * x * x + kb;
        mat[(5, ip)] += kb;
        rhs[5] += ky * x * kappa * x * x / 2.0 + kb * kappa * x;
    }
    let sol = mat.lu().solve(&rhs).expect("non-singular linear system");
    [sol[0], sol[1], sol[2], sol[3], sol[4], sol[5]]
}

const NAMES: [&str; 6] = [
    "ws[lead].y",
    "ws[lead].yaw",
    "ws[trail].y",
    "ws[trail].yaw",
    "frame.y",
    "frame.yaw",
];

fn assert_matches(
    m: &dyn Model,
    r: &railcurve::steady::SteadyResult,
    expected: &[f64; 6],
    rel: f64,
) {
    let scale = expected.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    for (k, n) in NAMES.iter().enumerate() {
        let got = state(m, r, n);
        assert!(
            (got - expected[k]).abs() <= rel * scale,
            "{n}: {got} vs {}",
            expected[k]
        );
    }
}

/// The compiled flexible truck (conventional primary suspension) in the linear limit
/// (R = 10⁶ m, where the second-order terms of the nonlinear contact kinematics, O(κ), are
/// below 1e-6 of the first-order ones) equals linear theory to 1e-6 relative.
#[test]
fn flexible_truck_matches_linear_theory() {
    let (k_px, k_py) = (5e6, 3e6);
    let m = truck(k_px, k_py);
    let case = balanced(1.0e6);
    let r = solve(&m, &linear_contact(), &case, None, &tight()).unwrap();
    assert!(r.converged, "{}", r.status);
    assert_matches(
        &m,
        &r,
        &linear_theory(k_px, k_py, case.curvature, m.params.a, m.params.d),
        1e-6,
    );
}

/// Zero bending stiffness (k_px = 0) steers perfectly: both wheelsets radial (zero angle of
/// attack) on the pure-rolling line y0 = r0 l0 κ / λ (`docs/formulation.md` §10; Wickens ch. 4).
#[test]
fn zero_bending_stiffness_steers_perfectly() {
    let m = truck(0.0, 3e6);
    let case = balanced(1.0e6);
    let r = solve(&m, &linear_contact(), &case, None, &tight()).unwrap();
    assert!(r.converged, "{}", r.status);
    let y0 = R0 * L0 * case.curvature / LAMBDA;
    let a_kappa = m.params.a * case.curvature;
    for w in ["ws[lead]", "ws[trail]"] {
        let aoa = state(&m, &r, &format!("{w}.yaw"));
        let y = state(&m, &r, &format!("{w}.y"));
        assert!(aoa.abs() < 1e-6 * a_kappa, "{w}: angle of attack {aoa}");
        assert!(
            (y - y0).abs() < 1e-6 * y0,
            "{w}: y {y} vs pure rolling {y0}"
        );
    }
}

/// A rigid truck cannot steer: its leading wheelset runs at the angle of attack a κ (nose
/// outward), the trailing one at −a κ, both at y = r0 κ (l0² + a²) / (λ l0) (Wickens ch. 4;
/// Newland 1968). Checked in two links: linear theory with k = 1e15 N/m reproduces the closed
/// form to 1e-6 (the flexibility error is O(f/k)); the compiled model with k = 1e10 N/m equals
/// linear theory at the same stiffness to 1e-6, and the closed form to within the flexibility
/// error 10 f/k = 1e-2.
#[test]
fn rigid_truck_runs_at_angle_of_attack_a_kappa() {
    let probe = linear_truck::linear_truck::Params::default();
    let (a, d) = (probe.a, probe.d);
    let case = balanced(1.0e6);
    let k = case.curvature;
    let y = R0 * k * (L0 * L0 + a * a) / (LAMBDA * L0);
    let rigid = [y, a * k, y, -a * k, f64::NAN, 0.0];
    let lt = linear_theory(1e15, 1e15, k, a, d);
    for i in [0, 1, 2, 3, 5] {
        assert!(
            (lt[i] - rigid[i]).abs() <= 1e-6 * y.max(a * k),
            "linear theory {i}: {} vs {}",
            lt[i],
            rigid[i]
        );
    }
    let stiff = 1e10;
    let m = truck(stiff, stiff);
    let r = solve(&m, &linear_contact(), &case, None, &tight()).unwrap();
    assert!(r.converged, "{}", r.status);
    assert_matches(&m, &r, &linear_theory(stiff, stiff, k, a, d), 1e-6);
    let flex = 10.0 * F / stiff;
    assert!((state(&m, &r, "ws[lead].yaw") - a * k).abs() < flex * a * k);
    assert!((state(&m, &r, "ws[trail].yaw") + a * k).abs() < flex * a * k);
}

/// A built-in model on the transit-baseline deck with `wheel`, contact installed.
fn transit(name: &str, wheel: &str) -> railcurve::setup::Assembly {
    railcurve::setup::SetupSpec::builtin(name)
        .deck(railcurve::setup::DeckSource::Builtin(
            "transit-baseline".into(),
        ))
        .contact("wheel", wheel)
        .build(&TableCache::new())
        .unwrap()
}

/// A left-hand curve is the mirror image of a right-hand one (the profiles are symmetric and
/// the model has no handedness): lateral positions, yaws and rolls change sign, spin rates,
/// forces and works are equal, to 1e-9 relative. Conventional truck, transit-baseline deck,
/// AAR 1:20 wheel on worn rail (two-point contact), 10° curve, 6 in superelevation, 2 in cant
/// deficiency.
#[test]
fn left_hand_curve_mirrors_right_hand_curve() {
    let a = transit("conventional", "aar-1in20");
    let (m, setup) = (&a.model, &a.contact);
    let k = 1.0 / 174.8623;
    let cant = (0.1524f64 / 1.5).asin();
    let speed = 15.0;
    let right = solve(
        m.as_ref(),
        setup,
        &CurveCase {
            curvature: k,
            cant,
            speed,
        },
        None,
        &SteadySettings::default(),
    )
    .unwrap();
    let left = solve(
        m.as_ref(),
        setup,
        &CurveCase {
            curvature: -k,
            cant: -cant,
            speed,
        },
        None,
        &SteadySettings::default(),
    )
    .unwrap();
    assert!(
        right.converged && left.converged,
        "{} / {}",
        right.status,
        left.status
    );
    let scale = right.state.iter().fold(0.0f64, |s, (_, v)| s.max(v.abs()));
    for ((name, r), (_, l)) in right.state.iter().zip(&left.state) {
        let mirrored = if name.ends_with(".spin") { *r } else { -r };
        assert!(
            (l - mirrored).abs() <= 1e-9 * scale.max(r.abs()),
            "{name}: right {r}, left {l}"
        );
    }
    let rel = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0);
    let w = |r: &railcurve::steady::SteadyResult| {
        (r.flanging_wheel_work_n.unwrap(), r.total_work_n.unwrap())
    };
    let (wr, wl) = (w(&right), w(&left));
    assert!(rel(wr.0, wl.0) && rel(wr.1, wl.1), "{wr:?} vs {wl:?}");
    assert!(wr.0 > 0.0);
    for (wr, wl) in right.wheelsets.iter().zip(&left.wheelsets) {
        assert!(rel(wr.outer_wheel_lateral_n, wl.outer_wheel_lateral_n));
        assert!(rel(wr.l_over_v_max, wl.l_over_v_max));
        assert!(
            (wr.angle_of_attack_rad + wl.angle_of_attack_rad).abs()
                <= 1e-9 * wr.angle_of_attack_rad.abs().max(1e-12)
        );
    }
}

/// The seed's baseline: 6 in superelevation balances a 10° curve at "about 45 ft/s" and a 2.5°
/// curve at "about 90 ft/s" (rounded in the seed). Balance speed V = √(g R tan φ), φ = asin(h/b):
/// railcurve's default rail-centre spacing b = 1.5 m gives 43.42 and 86.78 ft/s; over the
/// 1435 mm gauge (the spacing the seed's rounding suggests) 44.40 and 88.75 ft/s. At the balance
/// speed the cant deficiency of the case vanishes.
#[test]
fn seed_balance_speeds() {
    use railcurve::runtime::track::geometry as tg;
    let fps = |d: f64, b: f64| {
        let k =
            tg::curvature_from_degree(d, tg::DegreeDefinition::Chord, tg::CurveDirection::Right)
                .unwrap();
        let phi = tg::superelevation_from_inches(6.0, b).unwrap();
        let v = tg::balance_speed(k, phi).unwrap();
        assert!(
            CurveCase {
                curvature: k,
                cant: phi,
                speed: v
            }
            .cant_deficiency()
            .abs()
                < 1e-12
        );
        v / 0.3048
    };
    assert!((fps(10.0, 1.5) - 43.417).abs() < 0.01);
    assert!((fps(2.5, 1.5) - 86.783).abs() < 0.01);
    assert!((fps(10.0, 1.435) - 44.401).abs() < 0.01);
    assert!((fps(2.5, 1.435) - 88.748).abs() < 0.01);
    // The seed's rounded values are within 4 % of either.
    for (got, seed) in [
        (fps(10.0, 1.5), 45.0),
        (fps(2.5, 1.5), 90.0),
        (fps(10.0, 1.435), 45.0),
        (fps(2.5, 1.435), 90.0),
    ] {
        assert!((got - seed).abs() < 0.04 * seed, "{got} vs seed {seed}");
    }
}

/// The seed's central conclusion about profiles (its §3.2.1, Table 3.2): the single-point
/// (Heumann-style) profile needs less work at the flanging wheel than the two-point (new AAR 1:20
/// on worn rail) profile, for the conventional truck on a 10° curve at balance speed.
#[test]
fn single_point_profile_needs_less_flanging_work_than_two_point() {
    let mut works = Vec::new();
    for wheel in ["aar-1in20", "heumann"] {
        let a = transit("conventional", wheel);
        let (m, setup) = (&a.model, &a.contact);
        let k = 1.0 / 174.8623;
        let cant = (0.1524f64 / 1.5).asin();
        let v = railcurve::runtime::track::geometry::balance_speed(k, cant).unwrap();
        let r = solve(
            m.as_ref(),
            setup,
            &CurveCase {
                curvature: k,
                cant,
                speed: v,
            },
            None,
            &SteadySettings::default(),
        )
        .unwrap();
        assert!(r.converged, "{wheel}: {}", r.status);
        works.push((
            wheel,
            r.flanging_wheel_work_n.unwrap(),
            r.wheelsets[0].two_point,
        ));
    }
    assert!(
        works[0].2,
        "AAR 1:20 on worn rail should be in two-point contact: {works:?}"
    );
    assert!(
        !works[1].2,
        "Heumann should stay in single-point contact: {works:?}"
    );
    assert!(works[1].1 < 0.5 * works[0].1, "{works:?}");
}

/// Flexible rails (seed §2.3.1): in equilibrium each rail head deflects by the lateral force the
/// wheel puts on it divided by the rail's lateral stiffness (statics of the rail body), to 1e-9;
/// the wheelset's excursion relative to the rails is what the contact sees.
#[test]
fn flexible_rail_deflects_by_force_over_stiffness() {
    let a = transit("wheelset-flexible-rails", "aar-1in20");
    let (mut m, setup) = (a.model, a.contact);
    let vals = m.param_values();
    let mut v2 = vals.clone();
    v2[m.info().param_index("f_y").unwrap()] = 30e3;
    m.set_param_values(&v2).unwrap();
    let k_r = vals[m.info().param_index("k_r").unwrap()];
    let case = CurveCase {
        curvature: 1.0 / 174.86,
        cant: 0.0,
        speed: 15.0,
    };
    let r = solve(m.as_ref(), &setup, &case, None, &SteadySettings::default()).unwrap();
    assert!(r.converged, "{}", r.status);
    let rail = |n: &str| r.state.iter().find(|(k, _)| k == n).unwrap().1;
    let w = &r.wheelsets[0];
    // Lateral force of the outer (left) wheel on its rail, as the block reports it.
    let on_left = w.outer_wheel_lateral_n;
    assert!(
        (rail("rail_left.y") - on_left / k_r).abs() < 1e-9 * (on_left / k_r).abs(),
        "{} vs {}",
        rail("rail_left.y"),
        on_left / k_r
    );
    assert!(
        rail("rail_left.y") > 1e-4,
        "the flanging (outer) rail is pushed outward"
    );
}

/// The contact table's lateral range is a setting (`[contact] table_y_max_mm`): a free coned
/// wheelset (λ = 0.05 on knife edges, linear law, DSL defaults: no restraint) on a 300 m curve
/// at balance speed settles on the pure-rolling line y0 = r0 l0 κ / λ = 21.6 mm, beyond the
/// default ±15 mm table. With the default the solve fails with a status that says how to widen
/// the table; with ±30 mm it converges to y0 within 1e-3 (the closed form is first order in the
/// curvature, l0 κ = 2.5e-3 here; measured 7e-5) and a small angle of attack. (Before the key
/// existed the range could not be set and the case could not be solved at all.)
#[test]
fn contact_table_range_is_a_setting_and_the_failure_says_so() {
    let case = balanced(300.0);
    let mut m = railcurve::models::wheelset::Model::default();
    let r0 = m.params.r0;
    let y0 = r0 * L0 * case.curvature / LAMBDA;
    assert!(y0 > 0.02, "{y0}");
    let mut settings = common::linear_settings(F, LAMBDA);
    let narrow = railcurve::setup::ContactConfig::resolve(&settings, Some(r0)).unwrap();
    let setup = ContactSetup::new(narrow, &TableCache::new()).unwrap();
    setup.install(&mut m).unwrap();
    let r = solve(&m, &setup, &case, None, &tight()).unwrap();
    assert!(!r.converged);
    let text = r.status.to_string();
    assert!(
        text.contains("table_y_max_mm") && text.contains("15.0 mm"),
        "{text}"
    );
    assert!(r.flanging_wheel_work_n.is_none() && r.wheelsets.is_empty());
    settings.set("table_y_max_mm", "30", "test").unwrap();
    let wide = railcurve::setup::ContactConfig::resolve(&settings, Some(r0)).unwrap();
    assert_eq!(wide.table.y_max, 0.03);
    let setup = ContactSetup::new(wide, &TableCache::new()).unwrap();
    setup.install(&mut m).unwrap();
    let r = solve(&m, &setup, &case, None, &tight()).unwrap();
    assert!(r.converged, "{}", r.status);
    let y = state(&m, &r, "ws.y");
    assert!((y - y0).abs() < 1e-3 * y0, "{y} vs {y0}");
    let yaw = state(&m, &r, "ws.yaw");
    assert!(yaw.abs() < 1e-2 * L0 * case.curvature, "{yaw}");
}

/// The runtime's steady Newton gives bit for bit the same report in a fresh workspace, in a
/// caller's workspace that last served models of other sizes (the single wheelset, the full
/// conventional vehicle), and in the thread's workspace (`steady`), on the built-in models with
/// the AAR 1:20 wheel on worn rail (two-point contact) in a 10° curve at balance speed, each
/// from its equilibrium scaled by 1.01 (unscaled, `max |r| ≤ 1e-6`); each converges to the library's steady solution
/// (`railcurve::steady::solve`) within 1e-6 of its largest unknown.
#[test]
fn newton_workspace_reuse_is_bit_identical_on_builtin_models() {
    use railcurve::runtime::solve::{
        steady as newton_steady, steady_with, NewtonSettings, NewtonWorkspace,
    };
    let cache = TableCache::new();
    let case = railcurve::studies::balanced_case(10.0).unwrap();
    let settings = SteadySettings::default();
    // Unscaled, converged at max |r| <= 1e-6 N (N m), as in the CasADi peer.
    let newton = &NewtonSettings {
        residual_tol: 1e-6,
        max_iterations: 50,
        ..NewtonSettings::default()
    };
    let mut ws = NewtonWorkspace::new();
    for pass in 0..2 {
        for name in ["conventional", "wheelset", "vehicle-conventional"] {
            let a = railcurve::setup::SetupSpec::builtin(name)
                .contact("wheel", "aar-1in20")
                .contact("rail", "worn-aar")
                .build(&cache)
                .unwrap();
            let m = a.model.as_ref();
            let base = solve(m, &a.contact, &case, None, &settings).unwrap();
            assert!(base.converged, "{name}: {}", base.status);
            let z = base.z();
            let near: Vec<f64> = z.iter().map(|v| 1.01 * v).collect();
            let u = railcurve::steady::inputs(m, &case).unwrap();
            let reused = steady_with(m, &near, &u, newton, &mut ws).unwrap();
            let fresh = steady_with(m, &near, &u, newton, &mut NewtonWorkspace::new()).unwrap();
            let shared = newton_steady(m, &near, &u, newton).unwrap();
            assert_eq!(reused, fresh, "pass {pass}, {name}");
            assert_eq!(shared, fresh, "pass {pass}, {name}");
            assert!(reused.status.is_converged(), "{name}: {}", reused.status);
            let scale = z.iter().fold(0.0f64, |s, v| s.max(v.abs()));
            for (i, (x, r)) in reused.x.iter().zip(&z).enumerate() {
                assert!((x - r).abs() <= 1e-6 * scale, "{name}: z[{i}] {x} vs {r}");
            }
        }
    }
}

/// Where the direct Newton solve from the centred state fails on a built-in model (AAR 1:20 or
/// Heumann wheel on worn rail, at balance speed: the conventional truck and the conventional
/// vehicle on the Heumann wheel at 5°, the self-steered truck on the AAR wheel at 5°, the
/// forced-steered trucks on the AAR wheel at 2.5° (FSR I) and 10° (FSR II), the wheelset on
/// the Heumann wheel at 5°), the pseudo-transient fallback from the centred state
/// (strategy 2 of `railcurve::steady`) solves it in the second Newton solve, and finds the
/// equilibrium the curvature homotopy finds without it (at the residual tolerance 1e-12, to
/// 1e-9 of the largest unknown; each method otherwise stops at its own point within the
/// default tolerance), in fewer iterations.
#[test]
fn pseudo_transient_fallback_finds_the_homotopy_equilibrium() {
    let cache = TableCache::new();
    for (name, wheel, deg) in [
        ("conventional", "heumann", 5.0),
        ("vehicle-conventional", "heumann", 5.0),
        ("self-steered", "aar-1in20", 5.0),
        ("forced-steered-i", "aar-1in20", 2.5),
        ("forced-steered-ii", "aar-1in20", 10.0),
        ("wheelset", "heumann", 5.0),
    ] {
        let a = railcurve::setup::SetupSpec::builtin(name)
            .contact("wheel", wheel)
            .contact("rail", "worn-aar")
            .build(&cache)
            .unwrap();
        let m = a.model.as_ref();
        let case = railcurve::studies::balanced_case(deg).unwrap();
        let run = |fallback: bool| {
            let mut s = tight();
            s.newton.residual_tol = 1e-12;
            s.pseudo_transient_fallback = fallback;
            solve(m, &a.contact, &case, None, &s).unwrap()
        };
        let (with, without) = (run(true), run(false));
        println!(
            "{name} {wheel} {deg}°: with the fallback {} iterations in {} solves, without {} in {}",
            with.iterations,
            with.continuation_steps,
            without.iterations,
            without.continuation_steps
        );
        assert!(with.converged && without.converged, "{name} {wheel} {deg}°");
        assert_eq!(with.continuation_steps, 2, "{name} {wheel} {deg}°");
        assert!(without.continuation_steps > 2, "{name} {wheel} {deg}°");
        assert!(with.statistics.pseudo_transient_steps > 0);
        assert!(with.iterations < without.iterations);
        let rel = common::relative_difference(&without.z(), &with.z());
        println!("  difference {rel:.1e} of the largest unknown");
        assert!(rel <= 1e-9, "{name} {wheel} {deg}°: {rel:e}");
    }
}

/// The primary-stiffness sweep of `benches/steady.rs` (the conventional truck on the AAR 1:20
/// and the Heumann wheel on worn rail, 2.5°, 5°, 10° and 20° at balance speed, `k_px` over
/// three decades in 50 steps, each point warm-started from the last converged one) with and
/// without the pseudo-transient fallback: the same points converge, and every one agrees to
/// 1e-9 of its largest unknown (both at the residual tolerance 1e-12, so that the comparison
/// measures the equilibria, not where each method stops within the tolerance); the points
/// that needed a fallback took fewer iterations with it.
#[test]
fn sweep_with_the_pseudo_transient_fallback_finds_the_same_equilibria() {
    let cache = TableCache::new();
    let (mut fallbacks, mut worst, mut its) = (0, 0.0f64, [0usize; 2]);
    for wheel in ["aar-1in20", "heumann"] {
        let mut a = railcurve::setup::SetupSpec::builtin("conventional")
            .contact("wheel", wheel)
            .contact("rail", "worn-aar")
            .build(&cache)
            .unwrap();
        let k = a.model.info().param_index("k_px").unwrap();
        for deg in [2.5, 5.0, 10.0, 20.0] {
            let case = railcurve::studies::balanced_case(deg).unwrap();
            let mut warm: [Option<Vec<f64>>; 2] = [None, None];
            for i in 0..50 {
                let mut p = a.model.param_values();
                p[k] = 1.46e5 * (1000f64).powf(i as f64 / 49.0);
                a.model.set_param_values(&p).unwrap();
                let r: Vec<_> = [true, false]
                    .iter()
                    .zip(&warm)
                    .map(|(&fallback, w)| {
                        let mut s = tight();
                        s.newton.residual_tol = 1e-12;
                        s.pseudo_transient_fallback = fallback;
                        solve(a.model.as_ref(), &a.contact, &case, w.as_deref(), &s).unwrap()
                    })
                    .collect();
                assert_eq!(r[0].converged, r[1].converged, "{wheel} {deg}° point {i}");
                if r[0].statistics.pseudo_transient_steps > 0 {
                    fallbacks += 1;
                    its[0] += r[0].iterations;
                    its[1] += r[1].iterations;
                }
                if r[0].converged {
                    let rel = common::relative_difference(&r[1].z(), &r[0].z());
                    worst = worst.max(rel);
                    assert!(rel <= 1e-9, "{wheel} {deg}° point {i}: {rel:e}");
                    for (w, r) in warm.iter_mut().zip(&r) {
                        *w = Some(r.z());
                    }
                }
            }
        }
    }
    println!(
        "{fallbacks} points by the fallback: {} iterations with it, {} without; largest difference {worst:.1e}",
        its[0], its[1]
    );
    assert!(its[0] < its[1], "{its:?}");
}
