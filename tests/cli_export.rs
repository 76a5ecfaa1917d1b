//! `railcurve export`: bad input is exit code 2 with no archive left behind; the equation
//! documents render. (The FMU itself is checked by an independent importer in
//! `tests/fmu/test_fmu.py`.)

mod cli_support;
use cli_support::{run_env, scratch_dir};

/// A missing FMU library names the build command, exits 2 and writes nothing.
#[test]
fn a_missing_library_is_bad_input_with_no_archive() {
    let d = scratch_dir("cli-export", "missing");
    let out = d.join("x.fmu");
    let missing = d.join("no-such-lib.so");
    let r = run_env(
        &[
            "export",
            "fmu",
            "conventional",
            "--out",
            out.to_str().unwrap(),
        ],
        &[("RAILCURVE_FMU_LIBRARY", missing.to_str().unwrap())],
    );
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(2), "{err}");
    assert!(
        err.contains("cargo build --release -p railcurve-fmu"),
        "{err}"
    );
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 0);
}

/// An unknown model and a refused parameter value are bad input (exit 2), no archive.
#[test]
fn unknown_models_and_bad_values_are_bad_input() {
    let d = scratch_dir("cli-export", "bad");
    let out = d.join("x.fmu");
    let lib = d.join("fake.so");
    // A file that passes the ELF check, so the set-up is what fails.
    let mut elf = vec![0u8; 64];
    elf[..4].copy_from_slice(&[0x7f, b'E', b'L', b'F']);
    elf[4] = 2;
    elf[5] = 1;
    elf[18] = 62;
    std::fs::write(&lib, &elf).unwrap();
    for args in [
        vec!["export", "fmu", "no-such-truck"],
        vec!["export", "fmu", "conventional", "--set", "m_w=-5"],
        vec!["export", "fmu", "conventional", "--kind", "xx"],
    ] {
        let mut a = args.clone();
        a.extend([
            "--out",
            out.to_str().unwrap(),
            "--library",
            lib.to_str().unwrap(),
        ]);
        let r = run_env(&a, &[]);
        assert_eq!(
            r.status.code(),
            Some(2),
            "{args:?}: {}",
            String::from_utf8_lossy(&r.stderr)
        );
        assert!(!out.exists());
    }
}

/// The Markdown document lists every force row of the truck.
#[test]
fn the_equations_document_has_every_force_row() {
    let r = run_env(
        &[
            "export",
            "equations",
            "conventional",
            "--format",
            "markdown",
        ],
        &[],
    );
    assert_eq!(r.status.code(), Some(0));
    let doc = String::from_utf8_lossy(&r.stdout);
    assert_eq!(doc.matches("\nf[").count(), 10);
    let r = run_env(
        &["export", "equations", "conventional", "--format", "pdf"],
        &[],
    );
    assert_eq!(r.status.code(), Some(2));
}
