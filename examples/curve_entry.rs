//! Dynamic curve entry of the conventional truck (with half carbody) through the seed's 150 ft
//! spiral into a 10° curve, compared with the steady state of the curve (the seed's Table
//! 5.1); then 30 m of tangent track over an FRA class 6 alignment irregularity; then a route
//! given as a spec (entry spiral, curve, a reverse transition, a left-hand curve), with its
//! events and the summary `railcurve simulate --json` prints.
//!
//! `cargo run -p railcurve --example curve_entry`

use railcurve::runtime::track::spectrum::{FraClass, SyntheticIrregularity};
use railcurve::setup::{SetupSpec, TableCache};
use railcurve::simulate::{curve_entry, curve_entry_on, drive, CurveEntry, DriveSpec};
use railcurve::studies::balanced_case;
use railcurve::units::M_PER_FT;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let truck = SetupSpec::builtin("conventional").build(&TableCache::new())?;
    let case = balanced_case(10.0)?;
    let run = CurveEntry {
        tangent_m: 5.0,
        spiral_m: 150.0 * M_PER_FT,
        curve_m: 40.0,
        curvature: case.curvature,
        cant: case.cant,
        speed: case.speed,
        output_every_m: 1.0,
    };
    let smooth = curve_entry(truck.model.as_ref(), &truck.contact, &run)?;
    println!(
        "smooth track: {} ({}), {:.1} s simulated in {:.2} s",
        smooth.status, smooth.statistics, smooth.simulated_s, smooth.elapsed_s
    );
    let kn = |f: Option<f64>| f.map_or_else(|| "—".into(), |f| format!("{:.2} kN", f * 1e-3));
    println!(
        "peak leading outer wheel force {}; steady state on the curve {}",
        kn(smooth.peak_lead_outer_force_n()),
        kn(smooth.steady.lead().map(|w| w.outer_wheel_lateral_n))
    );
    if let Some(last) = smooth.samples.last() {
        println!(
            "at the end of the curve: force {}, flanging-wheel work {:.0} N (steady {:.0} N)",
            kn(last.lead_outer_force_n),
            last.flanging_work_n.unwrap_or(f64::NAN),
            smooth.steady.flanging_wheel_work_n.unwrap_or(f64::NAN)
        );
    }
    let rough = SyntheticIrregularity::fra_alignment(FraClass::Class6, 1.5, 150.0, 200, 1)?;
    let tangent = CurveEntry {
        tangent_m: 30.0,
        spiral_m: 1.0,
        curve_m: 1.0,
        curvature: 1e-9,
        cant: 0.0,
        ..run
    };
    let r = curve_entry_on(truck.model.as_ref(), &truck.contact, &tangent, Some(&rough))?;
    let y_max = r
        .samples
        .iter()
        .map(|s| s.wheelsets[0].0.abs())
        .fold(0.0, f64::max);
    println!(
        "tangent over FRA class 6 alignment: {}; leading wheelset's largest lateral excursion {:.2} mm (it follows the rails, which the irregularity moves)",
        r.status,
        y_max * 1e3
    );
    // A general route, as `--track` takes it, with the integrator chosen.
    let mut spec = DriveSpec {
        track: Some(
            "tangent:10m,spiral:30m,curve:R=300m:40m,spiral:60m,curve:R=300m:40m:left,superelevation:3in"
                .into(),
        ),
        integrator: Some("rodas3".into()),
        ..Default::default()
    };
    spec.entry.speed_fps = Some(40.0);
    let d = spec.resolve()?;
    let r = drive(truck.model.as_ref(), &truck.contact, &d)?;
    let s = r.summary();
    println!(
        "reverse curves: {}; peak flange force {}, peak L/V {:.3}, {:.0}x real time",
        s.status,
        kn(s.peak_flange_force_n),
        s.peak_l_over_v.unwrap_or(f64::NAN),
        s.stats.real_time_factor
    );
    for e in &r.events {
        println!("  {e}");
    }
    Ok(())
}
