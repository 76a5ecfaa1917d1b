//! The linear critical speed of the conventional truck on tangent track, with the contact
//! linearised by the profile pair's local gradients and by its equivalent conicity at 3 mm,
//! and the root locus of its hunting mode.
//!
//! `cargo run -p railcurve --example critical_speed`

use railcurve::linear::{
    critical_speed, ContactLinearisation, Equilibrium, LinearContact, LinearSettings,
};
use railcurve::locus::root_locus;
use railcurve::runtime::stability::CriticalSpeedStatus;
use railcurve::setup::{SetupSpec, TableCache};
use railcurve::units::mph;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let cache = TableCache::new();
    let settings = LinearSettings::default();
    for lin in [
        ContactLinearisation::LocalGradients,
        ContactLinearisation::EquivalentConicity { amplitude_m: 3e-3 },
    ] {
        let c = SetupSpec::builtin("conventional").configure()?;
        let contact = LinearContact::new(&c.contact_config()?, &cache, lin)?;
        let mut model = c.model;
        contact.install(model.as_mut())?;
        let r = critical_speed(
            model.as_ref(),
            &contact,
            Equilibrium::Tangent,
            1.0,
            150.0,
            &settings,
        )?;
        match (&r.status, r.critical_speed_mps, r.frequency_hz) {
            (CriticalSpeedStatus::Found, Some(v), Some(f)) => println!(
                "{}: critical speed {v:.2} m/s ({:.1} mph), hunting at {f:.2} Hz",
                contact.describe(),
                mph(v)
            ),
            (status, ..) => println!("{}: {status:?}", contact.describe()),
        }
    }
    // The damping of the oscillatory modes over speed, tracked mode by mode.
    let truck = SetupSpec::builtin("conventional").build(&cache)?;
    let speeds: Vec<f64> = (1..=8).map(|k| 12.5 * k as f64).collect();
    let locus = root_locus(
        truck.model.as_ref(),
        &LinearContact::local(&truck.contact),
        Equilibrium::Tangent,
        &speeds,
        &settings,
    )?;
    let least = |k: usize| {
        locus.speeds[k]
            .modes
            .iter()
            .map(|m| m.damping_ratio)
            .fold(f64::INFINITY, f64::min)
    };
    for (k, v) in speeds.iter().enumerate() {
        println!("V = {v:5.1} m/s: least damping ratio {:.4}", least(k));
    }
    Ok(())
}
