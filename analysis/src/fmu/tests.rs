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

/// Co-simulation steps of the instance over the route's input table (one step per interval
/// between section crossings, inputs extrapolated by their rates) end where
/// `simulate::drive` ends: the flanging wheel's lateral force after 25 m of the seed's curve
/// entry (through the spiral's start) agrees within 1e-5 of the peak at rtol 1e-8.
#[test]
fn co_simulation_steps_reproduce_the_drive() {
    use crate::simulate::DriveSpec;
    let spec = SetupSpec::builtin("conventional");
    let asm = spec.build(&TableCache::new()).expect("set-up");
    let drive = DriveSpec {
        distance_m: Some(25.0),
        rtol: Some(1e-8),
        atol: Some(1e-10),
        atol_rate: Some(1e-7),
        ..DriveSpec::default()
    }
    .resolve()
    .expect("drive");
    let run = crate::simulate::drive(asm.model.as_ref(), &asm.contact, &drive).expect("run");
    assert!(run.completed());
    let table = route_inputs(asm.model.as_ref(), &drive).expect("inputs");
    let setup = FmuSetup {
        format: SETUP_FORMAT,
        spec,
        start_speed_mps: drive.speed,
        tolerance: 1e-8,
    };
    let mut inst = Instance::new(&setup).expect("instance");
    let input_vr: Vec<u32> = table
        .names
        .iter()
        .map(|n| inst.layout.vr_of(n).expect("input"))
        .collect();
    for k in (0..table.rows.len()).step_by(2) {
        let (ta, tb) = (table.times[k], table.times[k + 1]);
        for (vr, v) in input_vr.iter().zip(&table.rows[k]) {
            inst.set(*vr, *v).expect("set");
        }
        inst.do_step(ta, tb - ta).expect("step");
    }
    let force = inst
        .get(inst.layout.vr_of("flanging_wheel.lateral_force").unwrap())
        .expect("force");
    let last = run.samples.last().expect("samples");
    let reference = last.lead_outer_force_n.expect("force");
    let peak = run
        .samples
        .iter()
        .filter_map(|s| s.lead_outer_force_n)
        .fold(0.0f64, |m, f| m.max(f.abs()));
    assert!(
        (last.t - inst.time()).abs() < 1e-9,
        "{} {}",
        last.t,
        inst.time()
    );
    assert!(
        (force - reference).abs() <= 1e-5 * peak,
        "FMU {force} N, simulate {reference} N (peak {peak} N)"
    );
}
