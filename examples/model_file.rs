//! A topology none of the built-ins has, loaded from its DSL file at run time (the interpreter
//! path: same parser, checks and numbers as the generated code), with a deck of its own given
//! as TOML text, solved in steady curving.
//!
//! `cargo run -p railcurve --example model_file`

use railcurve::setup::{DeckSource, ModelSource, SetupSpec, TableCache};
use railcurve::steady::{solve, SteadySettings};
use railcurve::studies::balanced_case;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../models/examples/three_axle.rcm"
    );
    let deck = DeckSource::Text {
        name: "my-three-axle.toml".into(),
        text: r#"
name = "my-three-axle"
provenance = "an example: values for illustration"
[params]
k_px = { value = "2e5 lbf/ft", source = "example value" }
[contact]
wheel = "heumann"
mu = 0.4
"#
        .into(),
    };
    let truck = SetupSpec::new(ModelSource::File(file.into()))
        .deck(deck)
        .build(&TableCache::new())?;
    println!(
        "{}: {} DOFs; {}",
        truck.name(),
        truck.model.info().n_dof(),
        truck.contact.describe()
    );
    let r = solve(
        truck.model.as_ref(),
        &truck.contact,
        &balanced_case(5.0)?,
        None,
        &SteadySettings::default(),
    )?;
    println!("5° curve: {}", r.status);
    for w in &r.wheelsets {
        println!(
            "  {:<10} y = {:6.2} mm, angle of attack {:6.2} mrad, outer wheel work {:6.1} N",
            w.name,
            w.lateral_m * 1e3,
            w.angle_of_attack_rad * 1e3,
            w.outer_wheel_work_n
        );
    }
    Ok(())
}
