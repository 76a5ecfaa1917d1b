//! Components, instances and includes: naming rules, parameter sharing and binding, nesting,
//! includes relative to the including file, and the errors of each.

use railcurve_codegen::{compile_str, Program};

fn ok(src: &str) -> Program {
    compile_str(src, "m.rcm").unwrap_or_else(|e| panic!("{e}"))
}

fn err(src: &str) -> String {
    match compile_str(src, "m.rcm") {
        Ok(_) => panic!("compiled:\n{src}"),
        Err(e) => e.to_string(),
    }
}

fn param<'a>(p: &'a Program, name: &str) -> &'a railcurve_codegen::program::ParamDef {
    p.params
        .iter()
        .find(|q| q.name == name)
        .unwrap_or_else(|| panic!("no parameter `{name}`"))
}

const TRUCK: &str = r#"
    component truck(car: body, x_c: m) {
        param m_f = 2500 kg "truck frame mass";
        param k_sy = 3e5 N/m "secondary lateral stiffness";
        let half = m_f / 2;
        body frame { x = x_c; mass = 2 * half; dofs = [y]; }
        spring sy between car @ (x_c, 0 m, 0 m) and frame along y { k = k_sy; }
    }
"#;

/// The model's own declaration of a component's parameter wins (its default is used); a
/// parameter bound in one instance is replaced there and not declared for it.
#[test]
fn component_parameters_are_shared_or_bound() {
    let p = ok(&format!(
        "{TRUCK}
        model m {{
            param m_f = 3000 kg \"the model's frame mass\";
            param k_front = 5e5 N/m;
            body car {{ mass = 30000 kg; dofs = [y]; }}
            use truck[front](car = car, x_c = 7 m, k_sy = k_front);
            use truck[rear](car = car, x_c = -7 m);
        }}"
    ));
    assert_eq!(param(&p, "m_f").default, Some(3000.0));
    assert_eq!(param(&p, "k_sy").default, Some(3e5));
    let names: Vec<&str> = p.params.iter().map(|q| q.name.as_str()).collect();
    assert_eq!(names, ["m_f", "k_front", "k_sy"]);
    // The front truck's spring uses k_front: its force on frame[front].y is −k_front·y.
    let j = p.show(p.dfdq[p.n_dof() + 1]);
    assert!(j.contains("k_front"), "{j}");
    let j = p.show(p.dfdq[2 * p.n_dof() + 2]);
    assert!(j.contains("k_sy"), "{j}");
}

/// A parameter bound to an expression of the wrong dimension is one error, at the binding.
#[test]
fn bound_parameter_of_the_wrong_dimension() {
    let e = err(&format!(
        "{TRUCK}
        model m {{
            body car {{ mass = 30000 kg; dofs = [y]; }}
            use truck[front](car = car, x_c = 7 m, k_sy = 5 N);
        }}"
    ));
    assert!(
        e.contains("parameter `k_sy` of `truck[front]` must have dimension kg/s^2"),
        "{e}"
    );
    assert_eq!(e.lines().count(), 1, "{e}");
}

/// Nested instances: a component using another gets its names with both labels, and refers to
/// them with its own label omitted.
#[test]
fn nested_instances_prefix_both_labels() {
    let p = ok(r#"
        component axle(frame: body, x_a: m) {
            wheelset ws { x = x_a; mass = 1500 kg; dofs = [y]; }
            spring py between frame @ (x_a, 0 m, 0 m) and ws along y { k = 1e6 N/m; }
        }
        component truck(car: body) {
            body frame { mass = 2500 kg; dofs = [y]; }
            spring sy between car and frame along y { k = 3e5 N/m; }
            for ax in [lead = 1, trail = -1] {
                use axle[ax](frame = frame, x_a = ax * 1.25 m);
            }
            spring shear between ws[lead] and ws[trail] along y { k = 1e5 N/m; }
        }
        model m {
            body car { mass = 30000 kg; dofs = [y]; }
            use truck[front](car = car);
        }"#);
    let bodies: Vec<&str> = p.bodies.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(
        bodies,
        ["car", "frame[front]", "ws[front, lead]", "ws[front, trail]"]
    );
}

/// Indexed `let`s inside loops, and an input declared in a loop without an index is an error
/// that says how to index it.
#[test]
fn indexed_lets_and_inputs() {
    let p = ok(r#"
        model m {
            for ax in [lead = 1, trail = -1] {
                let x[ax] = ax * 2 m;
                input irr[ax]: m;
                body b[ax] { x = x[ax]; mass = 1 kg; dofs = [y]; }
                element e[ax] { deflection = b[ax].y - irr[ax]; k = 1 N/m; }
            }
        }"#);
    assert_eq!(p.n_dof(), 2);
    let e = err(r#"
        model m {
            for ax in [lead = 1, trail = -1] {
                input irr: m;
                body b[ax] { mass = 1 kg; dofs = [y]; }
            }
        }"#);
    assert!(e.contains("index it by the loop variable"), "{e}");
}

/// Two unlabelled instances of one component are duplicates; a component defined twice is an
/// error; a body attachment bound to an expression is an error.
#[test]
fn instance_and_definition_errors() {
    let e = err(&format!(
        "{TRUCK}
        model m {{
            body car {{ mass = 1 kg; dofs = [y]; }}
            use truck(car = car, x_c = 1 m);
            use truck(car = car, x_c = 2 m);
        }}"
    ));
    assert!(
        e.contains("m.rcm:13:17: error: duplicate instance `truck`"),
        "{e}"
    );
    let e = err(&format!(
        "{TRUCK}{TRUCK}
        model m {{ body car {{ mass = 1 kg; dofs = [y]; }} }}"
    ));
    assert!(e.contains("duplicate component `truck`"), "{e}");
    let e = err(&format!(
        "{TRUCK}
        model m {{
            body car {{ mass = 1 kg; dofs = [y]; }}
            use truck[a](car = 2 * car, x_c = 1 m);
        }}"
    ));
    assert!(
        e.contains("attachment `car` of `truck[a]` is a body"),
        "{e}"
    );
}

/// Includes are relative to the including file; nested includes relative to theirs; a file
/// included twice (here also through a cycle) is read once; errors inside an included file
/// name that file; a model cannot be included.
#[test]
fn includes_relative_to_the_including_file() {
    let dir = std::env::temp_dir().join(format!("railcurve-include-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("lib")).unwrap();
    std::fs::write(
        dir.join("lib/trucks.rcm"),
        format!("use \"axles.rcm\";\n{TRUCK}"),
    )
    .unwrap();
    std::fs::write(
        dir.join("lib/axles.rcm"),
        "use \"trucks.rcm\";\ncomponent axle(frame: body) { body a { mass = 1 kg; dofs = [y]; } }",
    )
    .unwrap();
    let main = dir.join("vehicle.rcm");
    let src = "use \"lib/trucks.rcm\";\nuse \"lib/trucks.rcm\";\nmodel m {\n    body car { mass = 1 kg; dofs = [y]; }\n    use truck[f](car = car, x_c = 1 m);\n    use axle(frame = car);\n}";
    let p = compile_str(src, &main.display().to_string()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(p.bodies.len(), 3);

    // An error inside the included file is reported with that file's name and line.
    std::fs::write(
        dir.join("lib/axles.rcm"),
        "component axle(frame: body) {\n    body a { mass = 1 s; dofs = [y]; }\n}",
    )
    .unwrap();
    let e = compile_str(src, &main.display().to_string())
        .unwrap_err()
        .to_string();
    assert!(e.contains("lib/axles.rcm:2:21: error:"), "{e}");

    std::fs::write(dir.join("lib/axles.rcm"), "model x { }").unwrap();
    let e = compile_str(src, &main.display().to_string())
        .unwrap_err()
        .to_string();
    assert!(e.contains("an included file holds components only"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}
