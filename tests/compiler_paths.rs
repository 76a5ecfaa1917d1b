//! The two paths through the compiler — proc-macro generated code and the run-time interpreter of
//! the same `.rcm` source — give the same numbers, and the exact symbolic Jacobians match central
//! finite differences. CSE on and off give the same numbers.

mod common;

use common::with_blocks;
use proptest::prelude::*;
use railcurve::runtime::Model;
use railcurve::InterpretedModel;
use railcurve_models as models;

fn interpreted(name: &str) -> InterpretedModel {
    let src = models::source(name).unwrap();
    with_blocks(InterpretedModel::from_source(src, &format!("{name}.rcm")).unwrap())
}

/// Inputs: V, V̇, then (κ, κ̇, φ, φ̇) per body, then user inputs and their rates.
fn inputs(m: &dyn Model, seed: &[f64]) -> Vec<f64> {
    let n = m.info().n_inputs();
    let mut u = vec![0.0; n];
    u[0] = 10.0 + 20.0 * seed[0].abs();
    for (k, ui) in u.iter_mut().enumerate().skip(1) {
        *ui = 0.01 * seed[k % seed.len()];
    }
    u
}

fn close(a: f64, b: f64, rel: f64, abs: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()) + abs
}

/// Compare every function of two models at one state.
fn compare(a: &dyn Model, b: &dyn Model, q: &[f64], qd: &[f64], u: &[f64]) {
    let n = a.info().n_dof();
    let (mut fa, mut fb) = (vec![0.0; n], vec![0.0; n]);
    let (mut ja, mut jb, mut ka, mut kb) = (
        vec![0.0; n * n],
        vec![0.0; n * n],
        vec![0.0; n * n],
        vec![0.0; n * n],
    );
    a.jacobians(q, qd, u, &mut fa, &mut ja, &mut ka).unwrap();
    b.jacobians(q, qd, u, &mut fb, &mut jb, &mut kb).unwrap();
    for (x, y) in fa
        .iter()
        .zip(&fb)
        .chain(ja.iter().zip(&jb))
        .chain(ka.iter().zip(&kb))
    {
        assert!(close(*x, *y, 1e-12, 1e-9), "{x} vs {y}");
    }
    let (xa, xb) = (
        a.external_inputs(q, qd, u).unwrap(),
        b.external_inputs(q, qd, u).unwrap(),
    );
    assert_eq!(xa.len(), a.info().externals.len());
    for (va, vb) in xa.iter().zip(&xb) {
        for (x, y) in va.iter().zip(vb) {
            assert!(close(*x, *y, 1e-12, 1e-12), "external input {x} vs {y}");
        }
    }
    // The non-allocating variant writes the same inputs, concatenated, bit for bit; a buffer
    // of the wrong length is a dimension error.
    for (m, xs) in [(a, &xa), (b, &xb)] {
        let flat: Vec<f64> = xs.iter().flatten().copied().collect();
        let mut out = vec![f64::NAN; flat.len()];
        m.external_inputs_into(q, qd, u, &mut out).unwrap();
        assert_eq!(out, flat);
        let mut long = vec![0.0; flat.len() + 1];
        assert!(matches!(
            m.external_inputs_into(q, qd, u, &mut long),
            Err(railcurve::runtime::EvalError::Dimension { .. })
        ));
    }
    let (mut ma, mut mb) = (vec![0.0; n * n], vec![0.0; n * n]);
    a.mass_matrix(q, u, &mut ma).unwrap();
    b.mass_matrix(q, u, &mut mb).unwrap();
    assert_eq!(ma, mb);
    let mut us = u.to_vec();
    for (k, slot) in a.info().inputs.iter().enumerate() {
        use railcurve::runtime::InputSlot::*;
        if matches!(slot, Acceleration | CurvatureRate { .. } | CantRate { .. }) {
            us[k] = 0.0;
        }
    }
    let (mut ra, mut rb, mut sa, mut sb) = (
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n * n],
        vec![0.0; n * n],
    );
    a.steady_jacobian(q, &us, &mut ra, &mut sa).unwrap();
    b.steady_jacobian(q, &us, &mut rb, &mut sb).unwrap();
    for (x, y) in ra.iter().zip(&rb).chain(sa.iter().zip(&sb)) {
        assert!(close(*x, *y, 1e-12, 1e-9), "{x} vs {y}");
    }
}

/// Central differences of f with respect to q and q̇ against the exact Jacobians.
fn check_fd(m: &dyn Model, q: &[f64], qd: &[f64], u: &[f64]) {
    let n = m.info().n_dof();
    let mut f = vec![0.0; n];
    let (mut dq, mut dqd) = (vec![0.0; n * n], vec![0.0; n * n]);
    m.jacobians(q, qd, u, &mut f, &mut dq, &mut dqd).unwrap();
    let scale = f.iter().fold(1.0f64, |a, b| a.max(b.abs()));
    for (which, jac) in [(0, &dq), (1, &dqd)] {
        for j in 0..n {
            let base = if which == 0 { q[j] } else { qd[j] };
            let h = 1e-6 * (1.0 + base.abs());
            let mut qp = q.to_vec();
            let mut qdp = qd.to_vec();
            let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
            if which == 0 {
                qp[j] += h
            } else {
                qdp[j] += h
            }
            m.forces(&qp, &qdp, u, &mut fp).unwrap();
            if which == 0 {
                qp[j] -= 2.0 * h
            } else {
                qdp[j] -= 2.0 * h
            }
            m.forces(&qp, &qdp, u, &mut fm).unwrap();
            for i in 0..n {
                let fd = (fp[i] - fm[i]) / (2.0 * h);
                let ex = jac[i * n + j];
                // Relative 1e-7 with an absolute floor set by round-off in the differences.
                assert!(
                    close(fd, ex, 1e-7, 1e-9 * scale / h * 1e-3 + 1e-6),
                    "d f[{i}] / d {}[{j}]: fd {fd} exact {ex}",
                    if which == 0 { "q" } else { "qd" }
                );
            }
        }
    }
}

fn state(n: usize, seed: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let q = (0..n).map(|k| 0.005 * seed[k % seed.len()]).collect();
    let qd = (0..n).map(|k| 0.05 * seed[(k + 3) % seed.len()]).collect();
    (q, qd)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Generated code equals the interpreter of the same source on random states.
    #[test]
    fn generated_equals_interpreter(seed in proptest::collection::vec(-1.0f64..1.0, 8)) {
        let pairs: Vec<(Box<dyn Model>, Box<dyn Model>)> = vec![
            (Box::new(with_blocks(models::oscillator::Model::default())), Box::new(interpreted("oscillator"))),
            (Box::new(with_blocks(models::two_mass::Model::default())), Box::new(interpreted("two_mass"))),
            (Box::new(with_blocks(models::restrained_wheelset::Model::default())), Box::new(interpreted("restrained_wheelset"))),
        ];
        for (g, i) in &pairs {
            let n = g.info().n_dof();
            let (q, qd) = state(n, &seed);
            let u = inputs(g.as_ref(), &seed);
            compare(g.as_ref(), i.as_ref(), &q, &qd, &u);
        }
    }

    /// The symbolic Jacobians equal central finite differences (relative 1e-7).
    #[test]
    fn jacobians_match_finite_differences(seed in proptest::collection::vec(-1.0f64..1.0, 8)) {
        let ms: Vec<Box<dyn Model>> = vec![
            Box::new(with_blocks(models::two_mass::Model::default())),
            Box::new(with_blocks(models::restrained_wheelset::Model::default())),
            Box::new(interpreted("restrained_wheelset")),
        ];
        for m in &ms {
            let n = m.info().n_dof();
            let (q, qd) = state(n, &seed);
            let u = inputs(m.as_ref(), &seed);
            check_fd(m.as_ref(), &q, &qd, &u);
        }
    }

    /// CSE on and CSE off (tree emission, one output per function) give identical numbers.
    #[test]
    fn cse_on_equals_cse_off(seed in proptest::collection::vec(-1.0f64..1.0, 8)) {
        let a = with_blocks(twin::cse_on::Model::default());
        let b = with_blocks(twin::cse_off::Model::default());
        let n = a.info().n_dof();
        let (q, qd) = state(n, &seed);
        let u = inputs(&a, &seed);
        compare(&a, &b, &q, &qd, &u);
    }
}

mod twin {
    macro_rules! twin {
        ($($body:tt)*) => {
            railcurve::model! { model cse_on { $($body)* } }
            railcurve::model_without_cse! { model cse_off { $($body)* } }
        };
    }
    twin! {
        param m_f = 2600 kg;
        param i_f = 3000 kg*m^2;
        param m_w = 1800 kg;
        param i_w = 1100 kg*m^2;
        param a = 1.28 m;
        param d = 1.0 m;
        param k_x = 3e7 N/m;
        param k_y = 4e6 N/m;
        param c_x = 1.5e4 N*s/m;
        param q0 = 55 kN;
        body frame { mass = m_f; inertia_yaw = i_f; dofs = [y, yaw]; }
        for ax in [lead = 1, trail = -1] {
            wheelset ws[ax] { x = ax * a; mass = m_w; inertia_yaw = i_w; inertia_pitch = 100 kg*m^2; spin = V / 0.46 m; dofs = [y, yaw, spin]; }
            for side in [left = 1, right = -1] {
                spring px[ax, side] between frame @ (ax * a, side * d, 0 m) and ws[ax] @ (0 m, side * d, 0 m) along x { k = k_x; c = c_x; }
                spring py[ax, side] between frame @ (ax * a, side * d, 0 m) and ws[ax] @ (0 m, side * d, 0 m) along y {
                    k = k_y;
                    bumpstop(clearance = 5 mm, k = 1e7 N/m);
                }
            }
            contact c[ax] on ws[ax] { load_left = q0 + 1e5 N/m * frame.y; load_right = q0 - 1e5 N/m * frame.y; }
            force roll_link[ax] on frame.y = 1e5 N/m * c[ax].rise - 0.1 * c[ax].force_y;
        }
        element shear { deflection = ws[lead].y - ws[trail].y - a * (ws[lead].yaw + ws[trail].yaw); k = 1e6 N/m; table(x = [-1 mm, 0 mm, 1 mm], f = [-2 kN, 0 kN, 3 kN]); }
        element bend { deflection = ws[lead].yaw - ws[trail].yaw; friction(limit = 5 kN*m, k = 1e6 N*m/rad, smooth = 1); }
        force drive on ws[lead].spin = 100 N*m;
    }
}

/// Every built-in model (trucks, full vehicles, the example topology): the generated code
/// equals the interpreter of its source (1e-12), and its Jacobians equal central differences
/// (1e-7 relative), at a deterministic pseudo-random state.
#[test]
fn every_builtin_generated_equals_interpreted_and_fd() {
    let seed: Vec<f64> = (0..8)
        .map(|k| ((k as f64 * 1.618_033_988_7).fract() - 0.5) * 1.6)
        .collect();
    for b in railcurve_models::BUILTINS {
        let g = with_blocks_boxed((b.build)());
        let i = with_blocks(InterpretedModel::from_program(b.program().unwrap()));
        let n = g.info().n_dof();
        let (q, qd) = state(n, &seed);
        let u = inputs(g.as_ref(), &seed);
        compare(g.as_ref(), &i, &q, &qd, &u);
        check_fd(g.as_ref(), &q, &qd, &u);
    }
}

/// Generated code asks a block only for the Jacobian columns of the inputs that depend on what
/// it differentiates by (`ExternalBlock::eval_columns`), and reads no other: with blocks that
/// return NaN in every column not asked for, every built-in's generated forces, Jacobians and
/// steady residual and Jacobian still equal the interpreter's (which asks for whole Jacobians)
/// to 1e-12, and the masks do leave columns out (the truck's linearisation needs 7 of the 13
/// contact inputs, its steady Jacobian 5).
#[test]
fn generated_code_reads_only_the_block_columns_it_asks_for() {
    let seed = builtin_seed();
    for b in railcurve_models::BUILTINS {
        let mut g = (b.build)();
        for s in 0..g.info().externals.len() {
            g.set_external(s, Box::new(common::NanOutsideColumns(common::test_block())))
                .unwrap();
        }
        let i = with_blocks(InterpretedModel::from_program(b.program().unwrap()));
        let n = g.info().n_dof();
        let (q, qd) = state(n, &seed);
        let u = inputs(g.as_ref(), &seed);
        compare(g.as_ref(), &i, &q, &qd, &u);
    }
    let conventional = railcurve_models::BUILTINS
        .iter()
        .find(|b| b.name == "conventional")
        .unwrap();
    let code = railcurve::codegen::emit(
        &conventional.program().unwrap(),
        railcurve::codegen::EmitOptions::default(),
    )
    .to_string();
    let dynamic = "true , true , true , true , false , false , false , false , false , false , true , true , true";
    let steady = "true , true , false , false , false , false , false , false , false , false , true , true , true";
    assert!(code.contains(dynamic), "linearisation mask");
    assert!(code.contains(steady), "steady mask");
}

/// Both paths see the physical bounds declared in the DSL: generated code and the interpreter
/// of the same source give every parameter the same bounds, every built-in declares bounds for
/// every parameter, and every default lies inside them. A set-up refuses a value outside them
/// whichever path built the model.
#[test]
fn both_paths_carry_the_declared_bounds() {
    for b in railcurve_models::BUILTINS {
        let g = (b.build)();
        let i = InterpretedModel::from_program(b.program().unwrap());
        assert_eq!(g.info().params, i.info().params, "{}", b.name);
        for p in &g.info().params {
            assert!(
                !p.bounds.is_unbounded(),
                "{}: `{}` declares no bounds",
                b.name,
                p.name
            );
            assert!(
                p.bounds.contains(p.default.unwrap()),
                "{}: `{}`",
                b.name,
                p.name
            );
        }
    }
    let mut g = (models::find("conventional").unwrap().build)();
    let mut i =
        InterpretedModel::from_source(models::source("conventional").unwrap(), "conventional.rcm")
            .unwrap();
    for m in [g.as_mut(), &mut i as &mut dyn Model] {
        let e = railcurve::setup::set_param(m, "a", 0.0).unwrap_err();
        assert!(
            matches!(e, railcurve::setup::DeckError::OutOfBounds(ref v) if v.key == "a"),
            "{e}"
        );
        assert!(railcurve::setup::set_param(m, "a", 1.2).is_ok());
        let e = railcurve::setup::set_param(m, "m_c", 1e12).unwrap_err();
        assert!(e.to_string().contains("<= 2e5 kg"), "{e}");
    }
}

fn with_blocks_boxed(mut m: Box<dyn Model>) -> Box<dyn Model> {
    for s in 0..m.info().externals.len() {
        m.set_external(s, common::test_block()).unwrap();
    }
    m
}

// ---------------------------------------------------------------------------------------------
// The steady-state functions, checked independently of each other.
//
// `Model::steady_residual(z, u)` is `f(q, q̇, u)` with `(q, q̇) = split_steady(z)`: `z` holds the
// positions of ordinary DOFs (their rates zero) and the *rates* of cyclic spin DOFs (their angle
// zero), and the rate inputs of `u` (acceleration, curvature and cant rates, and the `NAME_rate`
// companion of every user input) are zero. Generated code and the interpreter do not use the
// trait's default bodies: the compiler derives a separate steady expression by substitution and
// differentiates it, so each of these checks can find a disagreement between compiled outputs.
// ---------------------------------------------------------------------------------------------

/// The deterministic pseudo-random seed of the built-in checks (golden-ratio sequence in ±0.8).
fn builtin_seed() -> Vec<f64> {
    (0..8)
        .map(|k| ((k as f64 * 1.618_033_988_7).fract() - 0.5) * 1.6)
        .collect()
}

/// `true` when input slot `k` is a time rate, which the steady state requires to be zero. The
/// runtime layout marks the acceleration and the curvature and cant rates by kind; the rate of a
/// user input `NAME` is the `User` slot `NAME_rate` that directly follows it (the compiler
/// declares every user input as this value/rate pair).
fn is_rate_slot(info: &railcurve::runtime::ModelInfo, k: usize) -> bool {
    use railcurve::runtime::InputSlot::*;
    match &info.inputs[k] {
        Acceleration | CurvatureRate { .. } | CantRate { .. } => true,
        User { name, .. } => {
            k > 0
                && matches!(&info.inputs[k - 1], User { name: base, .. }
                    if *name == format!("{base}_rate"))
        }
        _ => false,
    }
}

/// The steady input vector: [`inputs`] (speed 10–30 m/s, curvature, cant and user inputs of order
/// 0.01) with every rate slot zeroed, as `fill_inputs_steady` would produce it.
fn steady_inputs(m: &dyn Model, seed: &[f64]) -> Vec<f64> {
    let mut u = inputs(m, seed);
    let info = m.info();
    for (k, uk) in u.iter_mut().enumerate() {
        if is_rate_slot(info, k) {
            *uk = 0.0;
        }
    }
    u
}

/// The steady unknown at the state of [`state`]: positions of ordinary DOFs (order 5 mm / 5 mrad)
/// and rates of the cyclic spin DOFs (order 0.05 rad/s).
fn steady_unknown(m: &dyn Model, seed: &[f64]) -> Vec<f64> {
    let info = m.info();
    let (q, qd) = state(info.n_dof(), seed);
    (0..info.n_dof())
        .map(|j| {
            if info.dofs[j].kind.is_cyclic() {
                qd[j]
            } else {
                q[j]
            }
        })
        .collect()
}

/// Every built-in model twice, generated code and the interpreter of its source, each with the
/// smooth stand-in contact blocks, labelled for messages.
fn builtin_models() -> Vec<(String, Box<dyn Model>)> {
    let mut out: Vec<(String, Box<dyn Model>)> = Vec::new();
    for b in railcurve_models::BUILTINS {
        out.push((
            format!("{} (generated)", b.name),
            with_blocks_boxed((b.build)()),
        ));
        out.push((
            format!("{} (interpreted)", b.name),
            Box::new(with_blocks(InterpretedModel::from_program(
                b.program().unwrap(),
            ))),
        ));
    }
    out
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |a, b| a.max(b.abs()))
}

/// `steady_jacobian` against central differences of `steady_residual`, and its `r` against
/// `steady_residual`'s.
///
/// Column `j` uses `h = 1e-6·max(1, |z_j|)` and entry `(i, j)` must satisfy
/// `|fd − J_ij| ≤ 1e-6·max_k |J_kj| + 1e3·ε·max(1, |r|_∞)/h`. The relative part bounds the
/// truncation error `h²·|r'''|/6` (the sharpest nonlinearity, the stand-in block's `sin(100 y)`,
/// gives `(100 h)²/6 ≈ 2e-9`) and the round-off of the difference relative to the column; the
/// absolute part is the round-off floor of a difference of residuals of size `|r|` and keeps
/// structurally zero columns honest (it is ~1e-2 N/m for |r| ~ 1e5 N, far below any stiffness).
/// Measured worst case over the built-ins: 6.5e-10 of the column maximum, so a wrong sign or a
/// missing term larger than a millionth of its column's largest entry fails.
///
/// Both `r`s evaluate the same residual expressions (only the evaluation schedule differs), so
/// they must agree to a few ulps of `|r|_∞`.
fn check_steady_fd(m: &dyn Model, z: &[f64], u: &[f64]) -> Result<(), String> {
    let n = m.info().n_dof();
    let (mut r, mut rj, mut jac) = (vec![0.0; n], vec![0.0; n], vec![0.0; n * n]);
    m.steady_residual(z, u, &mut r).map_err(|e| e.to_string())?;
    m.steady_jacobian(z, u, &mut rj, &mut jac)
        .map_err(|e| e.to_string())?;
    let rmax = max_abs(&r);
    for i in 0..n {
        if !close(r[i], rj[i], 4.0 * f64::EPSILON, 4.0 * f64::EPSILON * rmax) {
            return Err(format!(
                "r[{i}]: steady_residual {} but steady_jacobian returns {}",
                r[i], rj[i]
            ));
        }
    }
    let name = |j: usize| m.info().dofs[j].name.clone();
    for j in 0..n {
        let h = 1e-6 * z[j].abs().max(1.0);
        let (mut zp, mut zm) = (z.to_vec(), z.to_vec());
        zp[j] += h;
        zm[j] -= h;
        let (mut rp, mut rm) = (vec![0.0; n], vec![0.0; n]);
        m.steady_residual(&zp, u, &mut rp)
            .map_err(|e| e.to_string())?;
        m.steady_residual(&zm, u, &mut rm)
            .map_err(|e| e.to_string())?;
        let col_max = (0..n).fold(0.0f64, |a, i| a.max(jac[i * n + j].abs()));
        let floor = 1e3 * f64::EPSILON * max_abs(&rp).max(max_abs(&rm)).max(1.0) / h;
        for i in 0..n {
            let fd = (rp[i] - rm[i]) / (2.0 * h);
            let ex = jac[i * n + j];
            if (fd - ex).abs() > 1e-6 * col_max + floor {
                return Err(format!(
                    "d r[{i}] ({}) / d z[{j}] ({}): exact {ex:e}, central difference {fd:e} \
                     (column max {col_max:e}, z = {z:?})",
                    name(i),
                    name(j)
                ));
            }
        }
    }
    Ok(())
}

/// The `(q, q̇)` that `z` stands for, built from the [`Model::steady_residual`] docs rather than
/// by calling `split_steady`: ordinary DOFs take their position from `z` and rate 0, cyclic DOFs
/// angle 0 and their rate from `z`.
fn steady_point(m: &dyn Model, z: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let mut q = vec![0.0; z.len()];
    let mut qd = vec![0.0; z.len()];
    for (j, d) in m.info().dofs.iter().enumerate() {
        if d.kind.is_cyclic() {
            qd[j] = z[j];
        } else {
            q[j] = z[j];
        }
    }
    (q, qd)
}

/// `steady_residual(z, u)` against `forces(q, q̇, u)` at `(q, q̇) = split_steady(z)`, after
/// checking that `split_steady` is the split the docs describe.
///
/// Both sides are the same forces, once as compiled (`forces`) and once after the compiler's
/// steady substitution and re-simplification (`steady_residual`), so they differ only by the
/// rounding of re-associated sums and folded constants: measured at most 2.3e-16·`|f|_∞`.
/// Tolerance: `1e-12` relative per entry plus `1e-12·|f|_∞` (the rounding of the largest terms
/// that cancel in a row), ~4000 times the measured worst case; any missing or wrongly substituted term above
/// `1e-12·|f|_∞` (≈ 1e-7 N for |f| ~ 1e5 N) fails.
fn check_steady_is_forces(m: &dyn Model, z: &[f64], u: &[f64]) -> Result<(), String> {
    let n = m.info().n_dof();
    let (q, qd) = steady_point(m, z);
    if m.split_steady(z) != (q.clone(), qd.clone()) {
        return Err(format!(
            "split_steady({z:?}) = {:?}, expected ({q:?}, {qd:?})",
            m.split_steady(z)
        ));
    }
    let (mut r, mut f) = (vec![0.0; n], vec![0.0; n]);
    m.steady_residual(z, u, &mut r).map_err(|e| e.to_string())?;
    m.forces(&q, &qd, u, &mut f).map_err(|e| e.to_string())?;
    let fmax = max_abs(&f);
    for i in 0..n {
        if !close(r[i], f[i], 1e-12, 1e-12 * fmax) {
            return Err(format!(
                "r[{i}] ({}): steady_residual {:e} but forces at the steady point {:e} \
                 (z = {z:?})",
                m.info().dofs[i].name,
                r[i],
                f[i]
            ));
        }
    }
    Ok(())
}

/// `steady_jacobian`'s `∂r/∂z` against the dynamic Jacobians at the steady point: column `j` is
/// `∂f/∂q_j` for an ordinary DOF and `∂f/∂q̇_j` for a cyclic one (chain rule through the split,
/// whose cyclic angle is the constant 0).
///
/// Both are exact symbolic derivatives, of the substituted forces and of the forces before
/// substitution, so they differ only by rounding: tolerance `1e-12` of the column's largest entry
/// (either side) plus `1e-12` relative, the same reasoning as [`check_steady_is_forces`]
/// (measured: identical on every built-in).
fn check_steady_jacobian_columns(m: &dyn Model, z: &[f64], u: &[f64]) -> Result<(), String> {
    let info = m.info();
    let n = info.n_dof();
    let (q, qd) = steady_point(m, z);
    let (mut r, mut jac) = (vec![0.0; n], vec![0.0; n * n]);
    m.steady_jacobian(z, u, &mut r, &mut jac)
        .map_err(|e| e.to_string())?;
    let (mut f, mut dq, mut dqd) = (vec![0.0; n], vec![0.0; n * n], vec![0.0; n * n]);
    m.jacobians(&q, &qd, u, &mut f, &mut dq, &mut dqd)
        .map_err(|e| e.to_string())?;
    for j in 0..n {
        let cyclic = info.dofs[j].kind.is_cyclic();
        let src = if cyclic { &dqd } else { &dq };
        let col_max = (0..n).fold(0.0f64, |a, i| {
            a.max(jac[i * n + j].abs()).max(src[i * n + j].abs())
        });
        for i in 0..n {
            let (s, d) = (jac[i * n + j], src[i * n + j]);
            if !close(s, d, 1e-12, 1e-12 * col_max) {
                return Err(format!(
                    "d r[{i}] ({}) / d z[{j}] ({}): steady_jacobian {s:e} but {} {d:e} \
                     (z = {z:?})",
                    info.dofs[i].name,
                    info.dofs[j].name,
                    if cyclic { "df/dqd" } else { "df/dq" }
                ));
            }
        }
    }
    Ok(())
}

/// Protects the exact steady Jacobian that the curving solver's Newton steps use: for every
/// built-in model, generated and interpreted, `steady_jacobian`'s `∂r/∂z` equals central
/// differences of `steady_residual` — including the spin-rate columns, where `z` is a rate — and
/// its returned `r` equals `steady_residual`'s. Tolerances and what they catch: see
/// [`check_steady_fd`] (1e-6 of the column maximum, measured worst 6.5e-10).
#[test]
fn every_builtin_steady_jacobian_matches_finite_differences() {
    let seed = builtin_seed();
    for (label, m) in builtin_models() {
        let z = steady_unknown(m.as_ref(), &seed);
        let u = steady_inputs(m.as_ref(), &seed);
        if let Err(e) = check_steady_fd(m.as_ref(), &z, &u) {
            panic!("{label}: {e}");
        }
    }
}

/// Protects the meaning of the steady residual: for every built-in model, generated and
/// interpreted, `steady_residual(z, u)` is the dynamic force vector at the steady point
/// `split_steady(z)` (spin angles zero, spin rates from `z`, other rates zero) with the steady
/// inputs — so that a steady solution is an equilibrium of the dynamic equations the stability
/// analysis linearises. A wrongly substituted rate or a term lost in the steady derivation fails
/// at 1e-12 of the largest force (see [`check_steady_is_forces`]).
#[test]
fn every_builtin_steady_residual_is_forces_at_steady_point() {
    let seed = builtin_seed();
    for (label, m) in builtin_models() {
        let z = steady_unknown(m.as_ref(), &seed);
        let u = steady_inputs(m.as_ref(), &seed);
        if let Err(e) = check_steady_is_forces(m.as_ref(), &z, &u) {
            panic!("{label}: {e}");
        }
    }
}

/// Protects the link between the steady and dynamic Jacobians: for every built-in model,
/// generated and interpreted, the columns of `∂r/∂z` are those of `∂f/∂q` (ordinary DOFs) and
/// `∂f/∂q̇` (spin DOFs) at the steady point, as the trait's default `steady_jacobian` assembles
/// them. Complements the finite differences with an exact-against-exact comparison at 1e-12 of
/// the column maximum (see [`check_steady_jacobian_columns`]).
#[test]
fn every_builtin_steady_jacobian_is_dynamic_jacobian_columns() {
    let seed = builtin_seed();
    for (label, m) in builtin_models() {
        let z = steady_unknown(m.as_ref(), &seed);
        let u = steady_inputs(m.as_ref(), &seed);
        if let Err(e) = check_steady_jacobian_columns(m.as_ref(), &z, &u) {
            panic!("{label}: {e}");
        }
    }
}

/// A model whose steady functions are deliberately wrong in one way, to show that the checks
/// above can fail.
struct Faulty {
    inner: Box<dyn Model>,
    fault: Fault,
}

#[derive(Clone, Copy, Debug)]
enum Fault {
    /// Flip the sign of `∂r_i/∂z_j` in `steady_jacobian`.
    JacobianSign(usize, usize),
    /// Add `delta` to `∂r_i/∂z_j` in `steady_jacobian` (a missing or extra term).
    JacobianTerm(usize, usize, f64),
    /// Add `delta` to `r_i` in both steady functions (a steady-only term, consistent with its
    /// own Jacobian but not with the dynamic forces).
    ResidualTerm(usize, f64),
    /// Put the spin rates of `z` into the spin *angles* instead (the classic mix-up of the
    /// cyclic unknown), with a consistent Jacobian.
    SpinAsAngle,
}

impl Model for Faulty {
    fn info(&self) -> &railcurve::runtime::ModelInfo {
        self.inner.info()
    }
    fn param_values(&self) -> Vec<f64> {
        self.inner.param_values()
    }
    fn set_param_values(&mut self, v: &[f64]) -> Result<(), railcurve::runtime::EvalError> {
        self.inner.set_param_values(v)
    }
    fn set_external(
        &mut self,
        slot: usize,
        block: Box<dyn railcurve::runtime::ExternalBlock>,
    ) -> Result<(), railcurve::runtime::EvalError> {
        self.inner.set_external(slot, block)
    }
    fn body_positions(&self) -> Vec<f64> {
        self.inner.body_positions()
    }
    fn mass_matrix(
        &self,
        q: &[f64],
        u: &[f64],
        m: &mut [f64],
    ) -> Result<(), railcurve::runtime::EvalError> {
        self.inner.mass_matrix(q, u, m)
    }
    fn forces(
        &self,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        f: &mut [f64],
    ) -> Result<(), railcurve::runtime::EvalError> {
        self.inner.forces(q, qd, u, f)
    }
    fn jacobians(
        &self,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        f: &mut [f64],
        dfdq: &mut [f64],
        dfdqd: &mut [f64],
    ) -> Result<(), railcurve::runtime::EvalError> {
        self.inner.jacobians(q, qd, u, f, dfdq, dfdqd)
    }
    fn steady_residual(
        &self,
        z: &[f64],
        u: &[f64],
        r: &mut [f64],
    ) -> Result<(), railcurve::runtime::EvalError> {
        match self.fault {
            Fault::SpinAsAngle => self.inner.forces(z, &vec![0.0; z.len()], u, r),
            _ => {
                self.inner.steady_residual(z, u, r)?;
                if let Fault::ResidualTerm(i, d) = self.fault {
                    r[i] += d;
                }
                Ok(())
            }
        }
    }
    fn steady_jacobian(
        &self,
        z: &[f64],
        u: &[f64],
        r: &mut [f64],
        drdz: &mut [f64],
    ) -> Result<(), railcurve::runtime::EvalError> {
        let n = z.len();
        if let Fault::SpinAsAngle = self.fault {
            let mut dqd = vec![0.0; n * n];
            return self.inner.jacobians(z, &vec![0.0; n], u, r, drdz, &mut dqd);
        }
        self.inner.steady_jacobian(z, u, r, drdz)?;
        match self.fault {
            Fault::JacobianSign(i, j) => drdz[i * n + j] = -drdz[i * n + j],
            Fault::JacobianTerm(i, j, d) => drdz[i * n + j] += d,
            Fault::ResidualTerm(i, d) => r[i] += d,
            Fault::SpinAsAngle => unreachable!(),
        }
        Ok(())
    }
}

/// The steady checks are not vacuous: on the conventional truck (generated), each of five
/// injected faults is reported by the checks meant for it (and only by them), and the unmodified
/// model passes all. Faults: the sign of the largest entry of a spin-rate column of `∂r/∂z`; the
/// sign of the entry that is smallest relative to its column maximum among those above 1e-4 of
/// it (a small sign error); an extra term of 1e-5 of the column maximum in one yaw-column entry;
/// a steady-only residual term of 1e-9 of `|r|_∞`; and spin rates taken as spin angles.
#[test]
fn steady_checks_detect_faulty_models() {
    let seed = builtin_seed();
    let base = with_blocks_boxed((railcurve_models::find("conventional").unwrap().build)());
    let z = steady_unknown(base.as_ref(), &seed);
    let u = steady_inputs(base.as_ref(), &seed);
    let n = base.info().n_dof();
    check_steady_fd(base.as_ref(), &z, &u).unwrap();
    check_steady_is_forces(base.as_ref(), &z, &u).unwrap();
    check_steady_jacobian_columns(base.as_ref(), &z, &u).unwrap();

    let (mut r, mut jac) = (vec![0.0; n], vec![0.0; n * n]);
    base.steady_jacobian(&z, &u, &mut r, &mut jac).unwrap();
    let spin = (0..n)
        .find(|&j| base.info().dofs[j].kind.is_cyclic())
        .expect("the conventional truck has spin DOFs");
    let col_max = |j: usize| (0..n).fold(0.0f64, |a, i| a.max(jac[i * n + j].abs()));
    let spin_row = (0..n)
        .max_by(|&a, &b| jac[a * n + spin].abs().total_cmp(&jac[b * n + spin].abs()))
        .unwrap();
    let rel = |k: usize| jac[k].abs() / col_max(k % n);
    let small = (0..n * n)
        .filter(|&k| rel(k) > 1e-4)
        .min_by(|&a, &b| rel(a).total_cmp(&rel(b)))
        .unwrap();
    let yaw = (0..n)
        .find(|&j| base.info().dofs[j].name.ends_with(".yaw"))
        .unwrap();
    let cases = [
        (Fault::JacobianSign(spin_row, spin), true, false, true),
        (Fault::JacobianSign(small / n, small % n), true, false, true),
        (
            Fault::JacobianTerm(0, yaw, 1e-5 * col_max(yaw)),
            true,
            false,
            true,
        ),
        (
            Fault::ResidualTerm(1, 1e-9 * max_abs(&r)),
            false,
            true,
            false,
        ),
        (Fault::SpinAsAngle, false, true, true),
    ];
    for (fault, fd, forces, columns) in cases {
        let inner = with_blocks_boxed((railcurve_models::find("conventional").unwrap().build)());
        let m = Faulty { inner, fault };
        let got = (
            check_steady_fd(&m, &z, &u).is_err(),
            check_steady_is_forces(&m, &z, &u).is_err(),
            check_steady_jacobian_columns(&m, &z, &u).is_err(),
        );
        assert_eq!(
            got,
            (fd, forces, columns),
            "{fault:?}: (fd, forces, columns) detections"
        );
    }
}
