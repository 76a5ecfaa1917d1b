use railcurve_codegen::{compile_str, emit, pretty, EmitOptions};

#[test]
fn smoke() {
    let src = r#"
        model tiny {
            param m = 2 kg;
            param k = 800 N/m;
            param c = 3 N*s/m;
            param a = 1 m;
            body frame { mass = m; inertia_yaw = 4 kg*m^2; dofs = [y, yaw]; }
            for s in [left = 1, right = -1] {
                spring k[s] between track @ (a, 0 m, 0 m) and frame @ (a, s * 0.5 m, 0 m) along y { k = k; c = c; }
            }
        }"#;
    let p = match compile_str(src, "tiny.rcm") {
        Ok(p) => p,
        Err(e) => panic!("{e}"),
    };
    for i in 0..p.n_dof() {
        println!("f[{i}] = {}", p.show(p.forces[i]));
    }
    let code = pretty(&emit(&p, EmitOptions::default()));
    println!("{code}");
}

/// The macro path refuses token trees nested deeper than `MAX_NESTING` (256) too, pointing at
/// the group; 200 levels compile.
#[test]
fn nesting_limit_on_tokens() {
    let model = |depth: usize| {
        format!(
            "model deep {{ param k0 = 1 N/m; let k = {}k0{}; body b {{ mass = 1 kg; dofs = [y]; }} spring s between track and b along y {{ k = k; }} }}",
            "(".repeat(depth),
            ")".repeat(depth)
        )
    };
    let tokens: proc_macro2::TokenStream = model(300).parse().unwrap();
    let e = railcurve_codegen::compile_tokens(tokens)
        .unwrap_err()
        .to_string();
    assert!(e.contains("nested more than 256 levels"), "{e}");
    let tokens: proc_macro2::TokenStream = model(200).parse().unwrap();
    if let Err(e) = railcurve_codegen::compile_tokens(tokens) {
        panic!("{e}");
    }
}

/// `emit::operations` counts exactly the arithmetic the emitted functions contain: the binary
/// operators of the pretty-printed `forces` and `jacobians` chunks of a small model with CSE on
/// and off, and a trigonometric function.
#[test]
fn operation_counts_match_the_emitted_code() {
    let src = r#"
        model tiny {
            param m = 2 kg;
            param k = 800 N/m;
            param c = 3 N*s/m;
            param a = 1 m;
            body frame { mass = m; inertia_yaw = 4 kg*m^2; dofs = [y, yaw]; }
            for s in [left = 1, right = -1] {
                spring k[s] between track @ (a, 0 m, 0 m) and frame @ (a, s * 0.5 m, 0 m) along y { k = k; c = c; }
            }
            element g { deflection = a * sin(frame.yaw) + max(frame.y, 0 m); k = k; }
        }"#;
    let p = match compile_str(src, "tiny.rcm") {
        Ok(p) => p,
        Err(e) => panic!("{e}"),
    };
    for cse in [true, false] {
        let opts = EmitOptions {
            cse,
            ..EmitOptions::default()
        };
        let code = pretty(&emit(&p, opts));
        let ops = railcurve_codegen::emit::operation_counts(&p, opts);
        for (prefix, counted) in [("forces_chunk_", ops.forces), ("jac_chunk_", ops.jacobians)] {
            let mut text = String::new();
            for part in code.split("fn ").skip(1) {
                if part.starts_with(prefix) {
                    text.push_str(part.split("\n    }\n").next().unwrap());
                }
            }
            assert!(!text.is_empty(), "no {prefix} in\n{code}");
            let binary = [" + ", " - ", " * ", " / "]
                .iter()
                .map(|op| text.matches(op).count())
                .sum::<usize>();
            let other = [".sin(", ".cos(", ".powi(", ".sqrt(", "if "]
                .iter()
                .map(|f| text.matches(f).count())
                .sum::<usize>();
            assert_eq!(
                counted.add + counted.mul + counted.div,
                binary,
                "{prefix} (cse {cse}):\n{text}"
            );
            assert_eq!(counted.other, other, "{prefix} (cse {cse}):\n{text}");
            assert!(counted.total() > 0);
        }
    }
}
