//! Steady curving of a built-in truck on a named deck: the forced-steered radial truck (FSR I)
//! on its design deck, then the same truck with a softer primary suspension, on the seed's 10°
//! curve with 6 in superelevation at balance speed.
//!
//! `cargo run -p railcurve --example steady_curving`

use railcurve::setup::{DeckSource, SetupSpec, TableCache};
use railcurve::steady::{solve, SteadySettings};
use railcurve::studies::balanced_case;
use railcurve::units::{fps, NM_PER_LBF_FT};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // One cache for every set-up: the contact-geometry table of a profile pair is built once.
    let cache = TableCache::new();
    let case = balanced_case(10.0)?;
    println!(
        "10° curve (R = {:.1} m), 6 in superelevation, balance speed {:.1} ft/s",
        1.0 / case.curvature,
        fps(case.speed)
    );
    for (label, spec) in [
        (
            "FSR I, design deck",
            SetupSpec::builtin("forced-steered-i")
                .deck(DeckSource::Builtin("transit-forced-steered-i".into())),
        ),
        (
            "FSR I, kpx = 5e4 lbf/ft",
            SetupSpec::builtin("forced-steered-i").set("k_px", "5e4 lbf/ft"),
        ),
    ] {
        let truck = spec.build(&cache)?;
        let r = solve(
            truck.model.as_ref(),
            &truck.contact,
            &case,
            None,
            &SteadySettings::default(),
        )?;
        if !r.converged {
            // A solver outcome, not an error: the report says how it ended.
            println!("{label}: {}", r.status);
            continue;
        }
        let lead = r.lead().expect("a converged truck has wheelsets");
        println!(
            "{label}: work at the flanging wheel {:.0} N, leading angle of attack {:.2} mrad, L/V {:.3}, two-point contact: {}",
            r.flanging_wheel_work_n.unwrap_or_default(),
            lead.angle_of_attack_rad * 1e3,
            lead.l_over_v_max,
            lead.two_point
        );
    }
    // Every value knows where it came from.
    let c = SetupSpec::builtin("forced-steered-i").configure()?;
    for p in c
        .params
        .iter()
        .filter(|p| ["k_fs", "g_fs", "t0"].contains(&p.name.as_str()))
    {
        println!("  {} = {:.4e} {} ({})", p.name, p.value, p.unit, p.origin);
    }
    println!(
        "  (t0 in lbf·ft: {:.0})",
        c.params
            .iter()
            .find(|p| p.name == "t0")
            .map_or(0.0, |p| p.value / NM_PER_LBF_FT)
    );
    Ok(())
}
