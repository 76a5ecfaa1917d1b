//! What the command line's integration tests (`tests/cli_*.rs`) share: running the `railcurve`
//! binary cargo built for them, checking its exit code (0 done, 1 not converged, 2 bad input,
//! 3 output not written), its messages and its JSON, and scratch folders in the temporary
//! directory named after the test process so that parallel test binaries never share one.
// Each test file uses a part.
#![allow(dead_code)]

use serde_json::Value;
use std::path::PathBuf;
use std::process::{Command, Output};

/// Run `railcurve args…` in the test's environment.
pub fn run(args: &[&str]) -> Output {
    run_env(args, &[])
}

/// Run `railcurve args…` with `env` added to the test's environment.
pub fn run_env(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_railcurve"));
    c.args(args);
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("the railcurve binary runs")
}

/// The standard output of a command that must succeed (exit code 0).
pub fn ok(args: &[&str]) -> String {
    let o = run(args);
    assert_eq!(
        o.status.code(),
        Some(0),
        "railcurve {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The JSON a command that must succeed prints on standard output.
pub fn json(args: &[&str]) -> Value {
    serde_json::from_str(&ok(args))
        .unwrap_or_else(|e| panic!("railcurve {args:?}: stdout is not JSON: {e}"))
}

/// The command must exit with `code`, name every one of `needles` in its standard error, and
/// not panic; returns that standard error.
pub fn fails(args: &[&str], code: i32, needles: &[&str]) -> String {
    let o = run(args);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(
        o.status.code(),
        Some(code),
        "railcurve {args:?}: stderr {err}"
    );
    for n in needles {
        assert!(
            err.contains(n),
            "railcurve {args:?}: expected `{n}` in: {err}"
        );
    }
    assert!(!err.contains("panicked"), "railcurve {args:?}: {err}");
    err
}

/// Bad input: exit code 2, every one of `needles` named, no panic.
pub fn fails_with(args: &[&str], needles: &[&str]) {
    fails(args, 2, needles);
}

/// `railcurve-<tag>-<name>-<pid>` in the temporary directory, removed if it exists (and not
/// created: commands that write a folder create it themselves).
pub fn scratch(tag: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("railcurve-{tag}-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// [`scratch`], created empty.
pub fn scratch_dir(tag: &str, name: &str) -> PathBuf {
    let d = scratch(tag, name);
    std::fs::create_dir_all(&d).unwrap_or_else(|e| panic!("{}: {e}", d.display()));
    d
}
