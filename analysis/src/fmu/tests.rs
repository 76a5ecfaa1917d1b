//! FMU export: the variable table, the model description and the instance against the
//! library's own evaluation.

use super::*;

fn conventional() -> FmuPackage {
    export(&ExportSpec::new(SetupSpec::builtin("conventional"))).expect("export")
}

/// Every model variable is listed once, value references are dense, and the per-body track
/// inputs, the states and the wheel outputs of the truck are there.
#[test]
fn the_conventional_truck_has_its_variables() {
    let p = conventional();
    for (k, v) in p.layout.vars.iter().enumerate() {
        assert_eq!(v.vr as usize, k);
    }
    for name in [
        "time",
        "k_px",
        "contact.mu",
        "speed",
        "track.curvature[ws[lead]]",
        "track.cant_rate[car]",
        "ws[lead].y",
        "der(ws[lead].y)",
        "der(der(ws[lead].yaw))",
        "ws[lead].left.lateral_force",
        "ws[trail].right.work",
        "flanging_wheel.work",
    ] {
        assert!(p.layout.vr_of(name).is_some(), "missing {name}");
    }
    assert!(p.model_description.contains(r#"fmiVersion="3.0""#));
    assert!(p.resources.iter().any(|(n, _)| n == SETUP_FILE));
}

/// Unknown models are a setup error (the CLI's exit 2), not a panic.
#[test]
fn an_unknown_model_is_a_setup_error() {
    let e = export(&ExportSpec::new(SetupSpec::builtin("no-such-truck"))).unwrap_err();
    assert!(matches!(e, FmuError::Setup(_)), "{e}");
}
