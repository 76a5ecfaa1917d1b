//! Model composition at run time and the flexible-rail variants in use.
//!
//! - a model file that includes a component file beside it, or the built-in truck components
//!   by name, compiles to the same model as the built-in; bad includes and instances are
//!   errors with `file:line:column`;
//! - the flexible-rail variant of the conventional truck reduces to the rigid-rail truck as the
//!   rail stiffness grows (steady curving with the real wheel/rail contact).
//!
//! The generated code of every built-in, composed vehicles and variants included, is checked
//! against the interpreter in `compiler_paths.rs`.

use railcurve::runtime::Model;
use railcurve::setup::{DeckSource, SetupSpec, TableCache};
use railcurve::steady::{solve, CurveCase, SteadySettings};
use railcurve::InterpretedModel;

fn temp_dir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!(
        "railcurve-composition-{tag}-{}",
        std::process::id()
    ));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The composed vehicle's source, moved to another directory, finds `trucks.rcm` in the
/// built-in component library (no such file beside it) and is the built-in model; a copy of
/// `trucks.rcm` beside it is read instead, and a change there shows.
#[test]
fn model_files_include_components_beside_them_or_from_the_library() {
    let b = railcurve_models::find("vehicle-conventional").unwrap();
    let dir = temp_dir("include");
    let file = dir.join("my_vehicle.rcm");
    std::fs::write(&file, b.source).unwrap();
    let m = InterpretedModel::from_source(b.source, &file.display().to_string()).unwrap();
    let g = (b.build)();
    assert_eq!(m.info().dofs.len(), g.info().dofs.len());
    assert_eq!(m.info().params.len(), g.info().params.len());

    // A local trucks.rcm wins over the library.
    let trucks = railcurve_models::LIBRARY
        .iter()
        .find(|(k, _)| k.ends_with("trucks.rcm"))
        .unwrap()
        .1
        .replace("param m_w = 1500 kg in", "param m_w = 1600 kg in");
    std::fs::write(dir.join("trucks.rcm"), trucks).unwrap();
    let local = InterpretedModel::from_source(b.source, &file.display().to_string()).unwrap();
    let i = local.info().param_index("m_w").unwrap();
    assert_eq!(local.param_values()[i], 1600.0);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Errors in composed model files name the file, line and column, and say the fix.
#[test]
fn composition_errors_are_located_and_say_the_fix() {
    let cases: &[(&str, &str)] = &[
        (
            "use \"no_such_file.rcm\";\nmodel m { body b { mass = 1 kg; dofs = [y]; } }",
            "m.rcm:1:5: error: cannot read included file",
        ),
        (
            "component c(car: body) { body f { mass = 1 kg; dofs = [y]; } spring s between car and f along y { k = 1 N/m; } }\nmodel m {\n    body car { mass = 1 kg; dofs = [y]; }\n    use c[a]();\n}",
            "m.rcm:4:9: error: `use c` does not bind attachment `car` (a body)",
        ),
        (
            "component c(car: body) { body f { mass = 1 kg; dofs = [y]; } }\nmodel m {\n    body car { mass = 1 kg; dofs = [y]; }\n    use c[a](car = car, cra = car);\n}",
            "m.rcm:4:25: error: component `c` has no attachment or parameter `cra`",
        ),
        (
            "model m {\n    body car { mass = 1 kg; dofs = [y]; }\n    use truk[a](car = car);\n}",
            "m.rcm:3:9: error: unknown component `truk`",
        ),
        (
            "component c(car: body) { body f { mass = 1 kg; dofs = [y]; } }\nmodel m {\n    body car { mass = 1 kg; dofs = [y]; }\n    use c[a](car = car);\n    use c[a](car = car);\n}",
            "m.rcm:5:9: error: duplicate instance `c[a]`",
        ),
        (
            "component c(car: body) { use d(car = car); }\ncomponent d(car: body) { use c[x](car = car); }\nmodel m {\n    body car { mass = 1 kg; dofs = [y]; }\n    use c(car = car);\n}",
            "contains an instance of itself (c → d → c)",
        ),
    ];
    for (src, want) in cases {
        let e = match InterpretedModel::from_source(src, "m.rcm") {
            Ok(_) => panic!("compiled: {src}"),
            Err(e) => e.to_string(),
        };
        assert!(e.contains(want), "want `{want}` in:\n{e}");
    }
}

/// Seed §2.3.1: the rails are "laterally flexible" through k_r; as k_r → ∞ (with c_r scaled
/// alike) the flexible-rail variant of the conventional truck must reduce to the rigid-rail
/// truck. Steady curving (AAR 1:20 wheel on worn rail, transit-baseline deck, 10° curve, no
/// superelevation, 15 m/s): the difference of every wheelset's lateral position, angle of
/// attack and outer-wheel lateral force falls in proportion to 1/k_r, as the rail deflection
/// F/k_r does. Measured (largest relative difference): 1.3 at the representative 4e7 N/m (the
/// flanging rail gives way by 1.3 mm, which changes the curving visibly), 1.3e-2 at 4e9,
/// 1.3e-4 at 4e11, 1.3e-6 at 4e13 N/m (rail deflection 1.3e-9 m); asserted: each 100-fold
/// stiffer rail at least 30 times closer, and below 2e-6 at 4e13 N/m.
#[test]
fn flexible_rails_reduce_to_rigid_rails_as_the_rail_stiffness_grows() {
    let cache = TableCache::new();
    let build = |name: &str, k_r: Option<f64>| {
        let mut s = SetupSpec::builtin(name)
            .deck(DeckSource::Builtin("transit-baseline".into()))
            .contact("wheel", "aar-1in20");
        if let Some(k) = k_r {
            s = s
                .set("k_r", &format!("{k} N/m"))
                .set("c_r", &format!("{} N*s/m", 2e5 * k / 4e7));
        }
        s.build(&cache).unwrap()
    };
    let case = CurveCase {
        curvature: 1.0 / 174.8623,
        cant: 0.0,
        speed: 15.0,
    };
    let rigid = build("conventional", None);
    let r0 = solve(
        rigid.model.as_ref(),
        &rigid.contact,
        &case,
        None,
        &SteadySettings::default(),
    )
    .unwrap();
    assert!(r0.converged, "{}", r0.status);
    let mut errors = Vec::new();
    for k_r in [4e7, 4e9, 4e11, 4e13] {
        let flex = build("conventional-flexible-rails", Some(k_r));
        let r = solve(
            flex.model.as_ref(),
            &flex.contact,
            &case,
            None,
            &SteadySettings::default(),
        )
        .unwrap();
        assert!(r.converged, "k_r = {k_r}: {}", r.status);
        assert_eq!(r.wheelsets.len(), r0.wheelsets.len());
        let mut worst = 0.0f64;
        for (a, b) in r0.wheelsets.iter().zip(&r.wheelsets) {
            assert_eq!(a.name, b.name);
            for (x, y, scale) in [
                (a.lateral_m, b.lateral_m, 1e-3),
                (a.angle_of_attack_rad, b.angle_of_attack_rad, 1e-4),
                (a.outer_wheel_lateral_n, b.outer_wheel_lateral_n, 1e2),
            ] {
                worst = worst.max((x - y).abs() / x.abs().max(scale));
            }
        }
        // The rail heads deflect by the wheel's lateral force over k_r.
        let rail = r
            .state
            .iter()
            .find(|(n, _)| n == "rail_left[lead].y")
            .unwrap()
            .1;
        assert!(
            rail.abs() < 1e5 / k_r,
            "k_r = {k_r}: rail deflection {rail}"
        );
        println!("k_r = {k_r:e} N/m: rail_left[lead].y = {rail:e} m, largest relative difference {worst:e}");
        errors.push(worst);
    }
    // Representative rails make a visible difference; stiff rails none.
    assert!(errors[0] > 1e-4, "{errors:?}");
    // First order in 1/k_r: a 100-fold stiffer rail, a ~100-fold smaller difference.
    assert!(errors[1] < errors[0] / 30.0, "{errors:?}");
    assert!(errors[2] < errors[1] / 30.0, "{errors:?}");
    assert!(errors[3] < errors[2] / 30.0, "{errors:?}");
    assert!(errors[3] < 2e-6, "{errors:?}");
}
