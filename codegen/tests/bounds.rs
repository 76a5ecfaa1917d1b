//! Physical bounds declared on parameters (`param a = 3.5 ft in (0 m, 10 m);`): every form of
//! the syntax, the conversion of the bounds to SI, and the compile errors that point at the
//! offending token.

use railcurve_codegen::program::{Bound, Program};
use railcurve_codegen::{compile_str, CompileError};

fn model(params: &str) -> String {
    format!(
        "model osc {{\n{params}\n    body mass {{ mass = 2 kg; dofs = [y]; }}\n    spring s between track and mass along y {{ k = 800 N/m; }}\n}}"
    )
}

fn compile(params: &str) -> Result<Program, CompileError> {
    compile_str(&model(params), "bounds.rcm")
}

fn end(p: &Program, name: &str, lower: bool) -> Option<Bound> {
    let q = p.params.iter().find(|q| q.name == name).unwrap();
    if lower {
        q.bounds.lower.clone()
    } else {
        q.bounds.upper.clone()
    }
}

fn error(params: &str) -> String {
    match compile(params) {
        Ok(_) => panic!("expected a compile error for:\n{params}"),
        Err(e) => e.to_string(),
    }
}

/// An open interval in other units than the default's: the ends are converted to SI once and
/// keep their text as written; `3.5 ft` = 1.0668 m lies inside `(0 m, 10 m)`.
#[test]
fn open_interval_converts_to_si() {
    let p = compile(r#"    param a = 3.5 ft in (0 m, 10 m) "half wheelbase";"#).unwrap();
    let lo = end(&p, "a", true).unwrap();
    let hi = end(&p, "a", false).unwrap();
    assert_eq!(
        (lo.value, lo.inclusive, lo.text.as_str()),
        (0.0, false, "0 m")
    );
    assert_eq!(
        (hi.value, hi.inclusive, hi.text.as_str()),
        (10.0, false, "10 m")
    );
    let q = &p.params[0];
    assert!(q.bounds.contains(1.0668) && !q.bounds.contains(0.0) && !q.bounds.contains(10.0));
    assert_eq!(q.bounds.to_string(), "(0 m, 10 m)");
}

/// Closed ends include the bound itself; a bound in feet becomes metres.
#[test]
fn closed_interval_in_other_units() {
    let p = compile("    param h = 0.5 m in [0 ft, 10 ft];").unwrap();
    let q = &p.params[0];
    assert!((q.bounds.upper.as_ref().unwrap().value - 3.048).abs() < 1e-12);
    assert!(q.bounds.contains(0.0) && q.bounds.contains(3.048) && !q.bounds.contains(3.05));
    assert_eq!(q.bounds.to_string(), "[0 ft, 10 ft]");
}

/// Unbounded sides: left empty or written `inf` / `-inf`.
#[test]
fn unbounded_sides() {
    let p = compile(
        "    param k = 800 N/m in [0 N/m, ];\n    param c = 4 N*s/m in [-inf, 1e9 N*s/m];\n    param d = 0 m in (-inf, inf);\n    param e = 1 m in (, 2 m);",
    )
    .unwrap();
    assert!(end(&p, "k", false).is_none() && end(&p, "k", true).unwrap().inclusive);
    assert!(end(&p, "c", true).is_none() && end(&p, "c", false).unwrap().value == 1e9);
    assert!(p.params[2].bounds.lower.is_none() && p.params[2].bounds.upper.is_none());
    assert!(end(&p, "e", true).is_none() && end(&p, "e", false).unwrap().value == 2.0);
    assert_eq!(p.params[0].bounds.to_string(), "[0 N/m, inf)");
}

/// Half-open intervals as comparison chains, either side optional.
#[test]
fn comparison_chains() {
    let p = compile(
        "    param m = 2 kg in 0 kg < m <= 2e5 kg;\n    param r = 0.4 m in 0.1 m <= r;\n    param t = 1 s in t < 10 s;",
    )
    .unwrap();
    let lo = end(&p, "m", true).unwrap();
    let hi = end(&p, "m", false).unwrap();
    assert!(!lo.inclusive && hi.inclusive && hi.value == 2e5);
    assert_eq!(p.params[0].bounds.to_string(), "(0 kg, 2e5 kg]");
    assert!(end(&p, "r", true).unwrap().inclusive && end(&p, "r", false).is_none());
    assert!(end(&p, "t", true).is_none() && !end(&p, "t", false).unwrap().inclusive);
}

/// `in` is both the inch and the bounds keyword: a default in inches before bounds is `6 in in
/// [...]`, and a default in inches without bounds still reads `in` as the unit.
#[test]
fn inch_default_before_bounds() {
    let p = compile("    param h = 6 in in [0 m, 1 m];\n    param w = 6 in \"width\";").unwrap();
    assert!((p.params[0].default.unwrap() - 0.1524).abs() < 1e-12);
    assert!((p.params[1].default.unwrap() - 0.1524).abs() < 1e-12);
    let e = error("    param h: m = 6 in [0 m, 1 m];");
    assert!(e.contains("6 in in"), "{e}");
}

/// A default outside its bounds is a compile error at the default, naming both.
#[test]
fn default_outside_bounds_is_an_error() {
    let e = error("    param m = 2 kg in 0 kg < m <= 1 kg \"mass\";");
    assert!(e.starts_with("bounds.rcm:2:15: error:"), "{e}");
    assert!(
        e.contains("default 2 kg of parameter `m`") && e.contains("(0 kg, 1 kg]"),
        "{e}"
    );
    // The open end excludes the bound itself.
    let e = error("    param a = 0 m in (0 m, 10 m);");
    assert!(e.contains("outside its bounds (0 m, 10 m)"), "{e}");
}

/// Bounds are checked dimensionally against the parameter's unit.
#[test]
fn bound_with_the_wrong_dimension() {
    let e = error("    param k = 800 N/m in [0 m, 1e9 N/m];");
    assert!(
        e.starts_with("bounds.rcm:2:27: error: the lower bound of parameter `k` has dimension m"),
        "{e}"
    );
}

/// An empty interval, a bound that is not a constant, and the wrong name in a chain.
#[test]
fn malformed_bounds() {
    let e = error("    param c = 4 N*s/m in (5 N*s/m, 1 N*s/m);");
    assert!(
        e.contains("admit no value") && e.contains("swap them"),
        "{e}"
    );
    let e = error("    param x = 1 m;\n    param y = 1 m in (0 m, x);");
    assert!(
        e.contains("upper bound of parameter `y` must be a constant"),
        "{e}"
    );
    let e = error("    param z = 6 m in 0 m < y;");
    assert!(e.contains("bounds of parameter `z` name `y`"), "{e}");
    let e = error("    param z = 6 m in (inf, 1 m);");
    assert!(e.contains("can only be `-inf`"), "{e}");
    let e = error("    param z = 6 m in (0 m 1 m);");
    assert!(e.contains("expected `,`"), "{e}");
    // Every error is reported, not only the first.
    let e = error("    param m = 2 kg in (0 kg, 1 kg);\n    param k = 8 N/m in [0 m, ];");
    assert_eq!(e.lines().count(), 2, "{e}");
}

/// Mixed brackets cannot be tokenized (brackets must pair, in the proc-macro as in a file): the
/// message names both brackets and the comparison chain to write instead.
#[test]
fn mixed_brackets_say_how_to_write_a_half_open_interval() {
    let e = error("    param m = 2 kg in (0 kg, 1e6 kg];");
    assert!(
        e.contains("`(` at line 2, column 23 is closed by `]` at line 2, column 36"),
        "{e}"
    );
    assert!(e.contains("in 0 m < a <= 10 m"), "{e}");
}
