//! Composed models equal the hand-written ones they replace.
//!
//! The full vehicles are written from truck components (`rcm/trucks.rcm`), and the single
//! wheelset on flexible rails is the wheelset with the flexible-rails component under it
//! (`rcm/flexible_rails.rcm`). The hand-written versions are kept in `tests/fixtures/` and
//! compiled here; both are generated code. At pseudo-random states, inputs and parameter values
//! (matched by name) the forces, mass matrix, both Jacobians, the steady residual and its
//! Jacobian, the contact block inputs and the body positions agree to 1e-12 relative. Measured:
//! exactly 0 — the composed expressions differ from the hand-written ones only in association
//! order (`(κ_c + κ_f)/2 · (t l_s)` for `(κ_c + κ_f)/2 · t · l_s`, the irregularity input
//! itself for a sum of inputs weighted by 0 and 1), which the simplifying, hash-consed DAG
//! constructors canonicalise; a 1e-9 change of one stiffness in the trucks fails the check.

use railcurve_runtime::external::FnBlock;
use railcurve_runtime::{ExternalBlock, InputSlot, Model};

railcurve_model_dsl::include_model!("tests/fixtures/vehicle_conventional.rcm");
railcurve_model_dsl::include_model!("tests/fixtures/vehicle_self_steered.rcm");
railcurve_model_dsl::include_model!("tests/fixtures/vehicle_forced_steered.rcm");
railcurve_model_dsl::include_model!("tests/fixtures/wheelset_flexible_rails.rcm");

/// A smooth stand-in for the wheel/rail block in which every output depends on every input
/// (so the rail positions, loads and spin rate all reach the forces), with its exact Jacobian:
/// `y_k = Σ_j a_kj tanh(w_j x_j)`.
fn dense_block() -> Box<dyn ExternalBlock> {
    // Scales of the inputs: y, yaw, ẏ, ψ̇, rails (m), rail rates, V, κ, loads (N), spin rate.
    const W: [f64; 13] = [
        100.0, 100.0, 10.0, 10.0, 100.0, 100.0, 10.0, 10.0, 0.05, 1e3, 1e-4, 1e-4, 0.5,
    ];
    Box::new(FnBlock::new(
        "dense",
        13,
        7,
        |x: &[f64], y: &mut [f64], jac: Option<&mut [f64]>| {
            let a = |k: usize, j: usize| 1e4 * (((k * 13 + j) as f64 * 0.618_034).fract() - 0.4);
            let t: Vec<f64> = (0..13).map(|j| (W[j] * x[j]).tanh()).collect();
            for (k, yk) in y.iter_mut().enumerate() {
                *yk = (0..13).map(|j| a(k, j) * t[j]).sum();
            }
            if let Some(jac) = jac {
                for k in 0..7 {
                    for j in 0..13 {
                        jac[k * 13 + j] = a(k, j) * W[j] * (1.0 - t[j] * t[j]);
                    }
                }
            }
            Ok(())
        },
    ))
}

fn with_blocks<M: Model>(mut m: M) -> M {
    for s in 0..m.info().externals.len() {
        m.set_external(s, dense_block()).unwrap();
    }
    m
}

/// A deterministic pseudo-random sequence in (-1, 1) (golden-ratio rotation).
fn seq(seed: usize, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| (((seed * 131 + k) as f64 * 0.618_033_988_7).fract() - 0.5) * 2.0)
        .collect()
}

/// `b`'s vector in `a`'s order, through `name_of`; panics with the names when one is missing.
fn permutation(a: &[String], b: &[String]) -> Vec<usize> {
    a.iter()
        .map(|n| {
            b.iter()
                .position(|m| m == n)
                .unwrap_or_else(|| panic!("`{n}` missing from {b:?}"))
        })
        .collect()
}

fn input_names(m: &dyn Model) -> Vec<String> {
    let info = m.info();
    info.inputs
        .iter()
        .map(|s| match s {
            InputSlot::Speed => "V".to_string(),
            InputSlot::Acceleration => "Vdot".to_string(),
            InputSlot::Curvature { body } => format!("kappa({})", info.bodies[*body].name),
            InputSlot::CurvatureRate { body } => format!("kappa_rate({})", info.bodies[*body].name),
            InputSlot::Cant { body } => format!("cant({})", info.bodies[*body].name),
            InputSlot::CantRate { body } => format!("cant_rate({})", info.bodies[*body].name),
            InputSlot::User { name, .. } => name.clone(),
        })
        .collect()
}

/// Largest `|a − b| / max(|a|_∞, |b|_∞, tiny)` over the entries of one output: the error
/// relative to the output's scale (entries that cancel to nearly zero are judged against it).
fn rel_diff(a: &[f64], b: &[f64]) -> f64 {
    let scale = a
        .iter()
        .chain(b)
        .fold(0.0f64, |m, x| m.max(x.abs()))
        .max(1e-300);
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs() / scale))
}

/// Every function of `composed` against `reference` at `n_states` states; returns the largest
/// relative difference. DOFs, bodies, inputs and the reference's parameters must all exist in
/// `composed` under the same names (the composed model may have more parameters, left at their
/// defaults).
fn compare(reference: &mut dyn Model, composed: &mut dyn Model, n_states: usize) -> f64 {
    let (ri, ci) = (reference.info().clone(), composed.info().clone());
    let dofs = |i: &railcurve_runtime::ModelInfo| -> Vec<String> {
        i.dofs.iter().map(|d| d.name.clone()).collect()
    };
    assert_eq!(dofs(&ri), dofs(&ci), "DOFs (names and order)");
    let bodies = |i: &railcurve_runtime::ModelInfo| -> Vec<String> {
        i.bodies.iter().map(|b| b.name.clone()).collect()
    };
    assert_eq!(bodies(&ri), bodies(&ci), "bodies (names and order)");
    let (rin, cin) = (input_names(reference), input_names(composed));
    assert_eq!(rin.len(), cin.len(), "{rin:?} vs {cin:?}");
    let ip = permutation(&rin, &cin);
    let rp: Vec<String> = ri.params.iter().map(|p| p.name.clone()).collect();
    let cp: Vec<String> = ci.params.iter().map(|p| p.name.clone()).collect();
    let pp = permutation(&rp, &cp);
    for (k, p) in ri.params.iter().enumerate() {
        let c = &ci.params[pp[k]];
        assert_eq!(p.dim, c.dim, "dimension of `{}`", p.name);
        assert_eq!(p.default, c.default, "default of `{}`", p.name);
    }
    let n = ri.n_dof();
    let mut worst = 0.0f64;
    for s in 0..n_states {
        // Parameters: the defaults scaled by 1 ± 30 %, matched by name.
        let r = seq(s + 1, rp.len());
        let rvals: Vec<f64> = reference
            .param_values()
            .iter()
            .zip(&r)
            .map(|(v, r)| v * (1.0 + 0.3 * r))
            .collect();
        let mut cvals = composed.param_values();
        for (k, v) in rvals.iter().enumerate() {
            cvals[pp[k]] = *v;
        }
        reference.set_param_values(&rvals).unwrap();
        composed.set_param_values(&cvals).unwrap();

        let x = seq(s + 17, 2 * n);
        let q: Vec<f64> = x[..n].iter().map(|v| 0.005 * v).collect();
        let qd: Vec<f64> = x[n..].iter().map(|v| 0.05 * v).collect();
        let w = seq(s + 41, rin.len());
        let mut ur: Vec<f64> = w.iter().map(|v| 0.002 * v).collect();
        ur[0] = 20.0 + 5.0 * w[0];
        let mut uc = vec![0.0; cin.len()];
        for (k, v) in ur.iter().enumerate() {
            uc[ip[k]] = *v;
        }

        let (mut fa, mut fb) = (vec![0.0; n], vec![0.0; n]);
        let (mut ja, mut jb, mut ka, mut kb) = (
            vec![0.0; n * n],
            vec![0.0; n * n],
            vec![0.0; n * n],
            vec![0.0; n * n],
        );
        reference
            .jacobians(&q, &qd, &ur, &mut fa, &mut ja, &mut ka)
            .unwrap();
        composed
            .jacobians(&q, &qd, &uc, &mut fb, &mut jb, &mut kb)
            .unwrap();
        let mut f2 = vec![0.0; n];
        composed.forces(&q, &qd, &uc, &mut f2).unwrap();
        let (mut ma, mut mb) = (vec![0.0; n * n], vec![0.0; n * n]);
        reference.mass_matrix(&q, &ur, &mut ma).unwrap();
        composed.mass_matrix(&q, &uc, &mut mb).unwrap();
        // The steady functions at the steady inputs (every rate slot zero).
        let (mut urs, mut ucs) = (ur.clone(), uc.clone());
        for (k, name) in rin.iter().enumerate() {
            if name == "Vdot" || name.contains("_rate") {
                urs[k] = 0.0;
                ucs[ip[k]] = 0.0;
            }
        }
        let (mut ra, mut rb, mut sa, mut sb) = (
            vec![0.0; n],
            vec![0.0; n],
            vec![0.0; n * n],
            vec![0.0; n * n],
        );
        reference
            .steady_jacobian(&q, &urs, &mut ra, &mut sa)
            .unwrap();
        composed
            .steady_jacobian(&q, &ucs, &mut rb, &mut sb)
            .unwrap();
        let (xa, xb) = (
            reference.external_inputs(&q, &qd, &ur).unwrap(),
            composed.external_inputs(&q, &qd, &uc).unwrap(),
        );
        assert_eq!(xa.len(), xb.len());
        for (name, d) in [
            ("forces", rel_diff(&fa, &fb)),
            ("forces (forces())", rel_diff(&fa, &f2)),
            ("df/dq", rel_diff(&ja, &jb)),
            ("df/dqd", rel_diff(&ka, &kb)),
            ("mass matrix", rel_diff(&ma, &mb)),
            ("steady residual", rel_diff(&ra, &rb)),
            ("steady Jacobian", rel_diff(&sa, &sb)),
            (
                "body positions",
                rel_diff(&reference.body_positions(), &composed.body_positions()),
            ),
        ]
        .into_iter()
        .chain(
            xa.iter()
                .zip(&xb)
                .map(|(a, b)| ("contact inputs", rel_diff(a, b))),
        ) {
            assert!(d <= 1e-12, "state {s}: {name} differ by {d:e} (relative)");
            worst = worst.max(d);
        }
        // The comparison is not vacuous: the forces are far from zero.
        assert!(fa.iter().any(|v| v.abs() > 1.0), "{fa:?}");
    }
    worst
}

/// The vehicle with conventional trucks, built from two `conventional_truck` instances, is the
/// hand-written vehicle: same bodies, DOFs, inputs (`irr_left_front_lead`, ...) and parameters,
/// same equations to 1e-12.
#[test]
fn composed_conventional_vehicle_equals_hand_written() {
    let mut r = with_blocks(vehicle_conventional::Model::default());
    let mut c = with_blocks(railcurve_models::vehicle_conventional::Model::default());
    let d = compare(&mut r, &mut c, 5);
    println!("vehicle_conventional: largest relative difference {d:e}");
}

/// The vehicle with self-steered trucks (a component that contains the conventional truck and
/// adds the interaxle shear and bending springs) is the hand-written one, at non-zero k_s2 and
/// k_b2.
#[test]
fn composed_self_steered_vehicle_equals_hand_written() {
    let mut r = with_blocks(vehicle_self_steered::Model::default());
    r.params.k_s2 = 2e6;
    r.params.k_b2 = 3e6;
    let mut c = with_blocks(railcurve_models::vehicle_self_steered::Model::default());
    let d = compare(&mut r, &mut c, 5);
    println!("vehicle_self_steered: largest relative difference {d:e}");
}

/// The vehicle with forced-steered (FSR I) trucks is the hand-written one, with the steering
/// linkage and both gains non-zero (the truck's end `t` reaches the β term).
#[test]
fn composed_forced_steered_vehicle_equals_hand_written() {
    let mut r = with_blocks(vehicle_forced_steered::Model::default());
    r.params.k_s2 = 2e6;
    r.params.k_fs = 5e6;
    r.params.g_fs = 0.3;
    r.params.h_fs = 0.2;
    let mut c = with_blocks(railcurve_models::vehicle_forced_steered::Model::default());
    let d = compare(&mut r, &mut c, 5);
    println!("vehicle_forced_steered: largest relative difference {d:e}");
}

/// `wheelset-flexible-rails`, now the wheelset with the flexible-rails component placed under
/// it by `include_model!(..., rails = ...)`, is the hand-written model of seed §2.3.1 (its extra
/// parameters, the wheelset's dampers and drive torque, are zero there).
#[test]
fn flexible_rails_variant_of_the_wheelset_equals_hand_written() {
    let mut r = with_blocks(wheelset_flexible_rails::Model::default());
    r.params.k_y = 1e5;
    r.params.f_y = 2e4;
    let mut c = with_blocks(railcurve_models::wheelset_flexible_rails::Model::default());
    let d = compare(&mut r, &mut c, 5);
    println!("wheelset_flexible_rails: largest relative difference {d:e}");
}

/// The flexible-rail variant of every built-in with a contact has one pair of rail bodies per
/// wheelset, named like the wheelset, and `variant` finds it from either name.
#[test]
fn every_wheelset_gets_its_rails_in_the_variants() {
    use railcurve_models::{find, variant, Rails, BUILTINS};
    let mut n_variants = 0;
    for b in BUILTINS.iter().filter(|b| b.rails == Rails::Rigid) {
        let base = (b.build)();
        let wheelsets: Vec<String> = base
            .info()
            .bodies
            .iter()
            .filter(|x| x.wheelset)
            .map(|x| x.name.clone())
            .collect();
        let Some(v) = variant(b.name, Rails::Flexible) else {
            assert!(
                wheelsets.is_empty() || b.name == "three-axle",
                "`{}` has wheelsets but no flexible-rail variant",
                b.name
            );
            continue;
        };
        n_variants += 1;
        assert_eq!(v.name, format!("{}-flexible-rails", b.name));
        assert_eq!(variant(v.name, Rails::Rigid).map(|x| x.name), Some(b.name));
        assert_eq!(
            variant(v.name, Rails::Flexible).map(|x| x.name),
            Some(v.name)
        );
        let m = (v.build)();
        let info = m.info();
        assert_eq!(info.n_dof(), base.info().n_dof() + 2 * wheelsets.len());
        for w in &wheelsets {
            let tag = w.strip_prefix("ws").unwrap_or("");
            for side in ["rail_left", "rail_right"] {
                let rail = format!("{side}{tag}");
                assert!(
                    info.dof_index(&format!("{rail}.y")).is_some(),
                    "{}: no `{rail}.y` under `{w}`",
                    v.name
                );
            }
        }
        for p in ["m_r", "k_r", "c_r"] {
            assert!(info.param_index(p).is_some(), "{}: no `{p}`", v.name);
        }
        assert!(v.program().is_ok());
    }
    assert_eq!(n_variants, 10);
    assert!(find("conventional-flexible-rails").is_some());
    assert!(variant("oscillator", Rails::Flexible).is_none());
    assert!(variant("no-such-model", Rails::Rigid).is_none());
}

/// Every built-in's source compiles again at run time (with its includes from the embedded
/// library and its variant's rails) to the model its macro generated: same DOFs and parameters.
#[test]
fn builtin_programs_match_their_generated_models() {
    for b in railcurve_models::BUILTINS {
        let p = b.program().unwrap_or_else(|e| panic!("{}: {e}", b.name));
        let m = (b.build)();
        let names: Vec<&str> = p.dofs.iter().map(|d| d.name.as_str()).collect();
        let want: Vec<&str> = m.info().dofs.iter().map(|d| d.name.as_str()).collect();
        assert_eq!(names, want, "{}", b.name);
        assert_eq!(p.params.len(), m.info().params.len(), "{}", b.name);
    }
}
