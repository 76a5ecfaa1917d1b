//! Large `for` loops: compile time linear in the number of cases, and a clean error beyond
//! [`MAX_LOOP_ITERATIONS`] instead of a compile that never ends.

use railcurve_codegen::compile_str;
use railcurve_codegen::expand::MAX_LOOP_ITERATIONS;
use railcurve_codegen::lower::MAX_DOFS;
use std::time::{Duration, Instant};

/// `n` masses in a row, each on its own spring and damper to the track: `n` uncoupled
/// oscillators, so `∂f/∂q` and `∂f/∂q̇` are diagonal with entries `-k` and `-c`.
fn row(n: usize) -> String {
    let cases: Vec<String> = (0..n).map(|i| format!("c{i} = {i}")).collect();
    format!(
        "model row {{\n    param m = 1 kg;\n    param k = 1000 N/m;\n    param c = 10 N*s/m;\n    param dx = 1 m;\n    for i in [{}] {{\n        body b[i] {{ x = i * dx; mass = m; dofs = [y]; }}\n        spring s[i] between track and b[i] along y {{ k = k; c = c; }}\n    }}\n}}",
        cases.join(", ")
    )
}

/// Below the loop limit, a loop of forces on one body compiles (one term per case).
#[test]
fn a_loop_just_under_the_limit_compiles() {
    let cases: Vec<String> = (0..MAX_LOOP_ITERATIONS)
        .map(|i| format!("c{i} = {i}"))
        .collect();
    let src = format!(
        "model m {{ body b {{ mass = 1 kg; dofs = [y]; }} for i in [{}] {{ force f[i] on b.y = i * 1 N; }} }}",
        cases.join(", ")
    );
    let p = compile_str(&src, "m.rcm").unwrap();
    assert_eq!(p.n_dof(), 1);
    // Σ i N for i = 0..10,000 is one constant term, n(n-1)/2 = 49,995,000 N, beside the
    // moving frame's inertia and gravity terms.
    let f = p.show(p.forces[0]);
    assert!(f.contains("49995000"), "{f}");
}

/// A moderately large loop compiles to the expected equations: one DOF per case and only the
/// diagonal Jacobian entries, each exactly `-k` (differentiation visits only the variables an
/// equation contains, so this takes a fraction of a second in a release build).
#[test]
fn a_two_thousand_case_loop_compiles_to_uncoupled_oscillators() {
    let n = 2000;
    let p = compile_str(&row(n), "row.rcm").unwrap();
    assert_eq!(p.n_dof(), n);
    let pattern = p.pattern(&p.dfdq);
    assert_eq!(pattern.len(), n, "one entry per row");
    assert!(pattern.iter().all(|&(i, j)| i == j));
    assert_eq!(p.show(p.dfdq[0]), "(-1)*k");
    assert_eq!(p.show(p.dfdq[(n - 1) * n + n - 1]), "(-1)*k");
    assert_eq!(p.show(p.dfdqd[7 * n + 7]), "(-1)*c");
    assert_eq!(p.pattern(&p.steady_jac).len(), n);
}

/// Compile time grows linearly: four times the cases take far less than the sixteen times a
/// quadratic compiler would (the bound, 10×, leaves room for a loaded machine).
#[test]
fn compile_time_is_linear_in_the_loop_size() {
    let time = |n: usize| {
        let src = row(n);
        let t = Instant::now();
        compile_str(&src, "row.rcm").unwrap();
        t.elapsed()
    };
    let _warm = time(100);
    let small = time(500).max(Duration::from_millis(1));
    let large = time(2000);
    assert!(
        large < small * 10,
        "500 cases: {small:?}, 2000 cases: {large:?} (a quadratic compiler takes 16×)"
    );
}

/// More DOFs than [`MAX_DOFS`] (dense `n × n` matrices) is a spanned error at the body that
/// crosses the limit, before any matrix is built.
#[test]
fn a_model_past_the_dof_limit_is_a_clean_error() {
    let e = compile_str(&row(MAX_DOFS + 1), "row.rcm").unwrap_err();
    let msg = e.to_string();
    assert_eq!(e.diagnostics.len(), 1, "{msg}");
    assert!(
        msg.starts_with("row.rcm:7:14: error: model too large: body `b[c4000]`"),
        "{msg}"
    );
    assert!(msg.contains(&format!("past {MAX_DOFS} DOFs")), "{msg}");
    assert!(compile_str(&row(MAX_DOFS), "row.rcm").is_ok());
}

/// One case past the loop limit is a spanned error naming the limit and the fix, reported at
/// once (the model is one body with a force per case, so only the loop limit applies).
#[test]
fn a_loop_over_the_limit_is_a_clean_error() {
    let cases: Vec<String> = (0..=MAX_LOOP_ITERATIONS)
        .map(|i| format!("c{i} = {i}"))
        .collect();
    let src = format!(
        "model m {{\n    body b {{ mass = 1 kg; dofs = [y]; }}\n    for i in [{}] {{\n        force f[i] on b.y = i * 1 N;\n    }}\n}}",
        cases.join(", ")
    );
    let t = Instant::now();
    let e = compile_str(&src, "row.rcm").unwrap_err();
    let msg = e.to_string();
    assert!(
        t.elapsed() < Duration::from_secs(60),
        "took {:?}",
        t.elapsed()
    );
    assert_eq!(e.diagnostics.len(), 1, "{msg}");
    assert!(
        msg.starts_with("row.rcm:3:")
            && msg.contains(&format!("loop too large (limit {MAX_LOOP_ITERATIONS})")),
        "{msg}"
    );
    assert!(msg.contains("model fewer cases"), "{msg}");
    // Nested loops count every case they expand: 100 × 100 inner cases plus 100 outer ones are
    // over the limit, 10 × 99 plus 10 are well within it.
    let nested = |outer: usize, inner: usize| {
        let o: Vec<String> = (0..outer).map(|i| format!("o{i} = {i}")).collect();
        let i: Vec<String> = (0..inner).map(|i| format!("i{i} = {i}")).collect();
        format!(
            "model m {{ body b {{ mass = 1 kg; dofs = [y]; }} for a in [{}] {{ for c in [{}] {{ force f[a, c] on b.y = 0 N; }} }} }}",
            o.join(", "),
            i.join(", ")
        )
    };
    let e = compile_str(&nested(100, 100), "nested.rcm").unwrap_err();
    assert!(e.to_string().contains("loop too large"), "{e}");
    let p = compile_str(&nested(10, 99), "nested.rcm").unwrap();
    assert_eq!(p.n_dof(), 1);
}
