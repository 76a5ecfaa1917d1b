//! `railcurve simulate`: dynamic curve entry (tangent → spiral → curve) at constant speed.

use super::steady::{prepare, ContactArgs};
use super::{CliError, ModelArgs};
use clap::Args;
use railcurve::report::{index_html, write_atomic};
use railcurve::runtime::track::geometry as tg;
use railcurve::simulate::{write, CurveEntry};
use std::path::PathBuf;

/// `simulate` arguments.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Curve, US degree of curve (chord definition).
    #[arg(long, default_value_t = 10.0, allow_negative_numbers = true)]
    pub curve_deg: f64,
    /// Superelevation of the curve, in.
    #[arg(long, default_value_t = 6.0, allow_negative_numbers = true)]
    pub superelevation_in: f64,
    /// Rail-centre spacing, m.
    #[arg(long, default_value_t = tg::STANDARD_RAIL_SPACING)]
    pub rail_spacing_m: f64,
    /// Entry spiral length, ft (the seed's baseline is 150 ft).
    #[arg(long, default_value_t = 150.0, allow_negative_numbers = true)]
    pub spiral_ft: f64,
    /// Tangent before the spiral, m.
    #[arg(long, default_value_t = 10.0, allow_negative_numbers = true)]
    pub tangent_m: f64,
    /// Length of curve after the spiral, m.
    #[arg(long, default_value_t = 60.0, allow_negative_numbers = true)]
    pub curve_m: f64,
    /// Speed, ft/s (default: the balance speed of the curve).
    #[arg(long, allow_negative_numbers = true)]
    pub speed_fps: Option<f64>,
    /// Output interval, m of travel.
    #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
    pub every_m: f64,
    /// Lateral rail irregularities from a file (columns: distance m, left rail m, right rail m).
    #[arg(long, value_name = "FILE")]
    pub irregularity_file: Option<PathBuf>,
    /// Synthetic alignment irregularity from the FRA track-class spectrum (1–6), wavelengths
    /// 1.5–150 m (the class 1–4 roughness values are not corroborated; see the track docs).
    #[arg(long, value_name = "CLASS")]
    pub fra_class: Option<u8>,
    /// Seed of the synthetic irregularity's random phases.
    #[arg(long, default_value_t = 1)]
    pub irregularity_seed: u64,
    #[command(flatten)]
    pub contact: ContactArgs,
    /// Output folder.
    #[arg(long, default_value = "railcurve-simulation")]
    pub out: PathBuf,
}

fn positive(flag: &str, v: f64) -> Result<f64, CliError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(CliError::Msg(format!(
            "--{flag} must be a positive number, got {v}"
        )))
    }
}

pub fn run(a: &SimulateArgs) -> Result<i32, CliError> {
    let k = tg::curvature_from_degree(
        positive("curve-deg", a.curve_deg)?,
        tg::DegreeDefinition::Chord,
        tg::CurveDirection::Right,
    )
    .map_err(|e| CliError::Msg(format!("--curve-deg: {e}")))?;
    let cant = tg::superelevation_from_inches(a.superelevation_in, a.rail_spacing_m)
        .map_err(|e| CliError::Msg(format!("--superelevation-in: {e}")))?;
    let speed = match a.speed_fps {
        Some(v) => positive("speed-fps", v)? * 0.3048,
        None => {
            tg::balance_speed(k, cant).map_err(|e| CliError::Msg(format!("balance speed: {e}")))?
        }
    };
    let entry = CurveEntry {
        tangent_m: positive("tangent-m", a.tangent_m)?,
        spiral_m: positive("spiral-ft", a.spiral_ft)? * 0.3048,
        curve_m: positive("curve-m", a.curve_m)?,
        curvature: k,
        cant,
        speed,
        output_every_m: positive("every-m", a.every_m)?,
    };
    use railcurve::runtime::track::irregularity::{IrregularityTable, RailIrregularity};
    use railcurve::runtime::track::spectrum::{FraClass, SyntheticIrregularity};
    let irregularity: Option<Box<dyn RailIrregularity>> = match (&a.irregularity_file, a.fra_class)
    {
        (Some(_), Some(_)) => {
            return Err(CliError::Msg(
                "give either --irregularity-file or --fra-class, not both".into(),
            ))
        }
        (Some(f), None) => {
            Some(Box::new(IrregularityTable::from_file(f).map_err(|e| {
                CliError::Msg(format!("--irregularity-file: {e}"))
            })?))
        }
        (None, Some(c)) => {
            let class = match c {
                1 => FraClass::Class1,
                2 => FraClass::Class2,
                3 => FraClass::Class3,
                4 => FraClass::Class4,
                5 => FraClass::Class5,
                6 => FraClass::Class6,
                _ => {
                    return Err(CliError::Msg(format!(
                        "--fra-class {c}: FRA track classes are 1 to 6"
                    )))
                }
            };
            if c <= 4 {
                eprintln!(
                    "note: the FRA class-{c} alignment roughness A_a is quoted from the secondary \
                     literature and not corroborated (classes 5 and 6 and the break wavenumber \
                     are); see the docs of railcurve_runtime::track::spectrum"
                );
            }
            Some(Box::new(
                SyntheticIrregularity::fra_alignment(class, 1.5, 150.0, 200, a.irregularity_seed)
                    .map_err(|e| CliError::Msg(format!("--fra-class: {e}")))?,
            ))
        }
        (None, None) => None,
    };
    let (r, setup) = prepare(&a.model, &a.contact)?;
    if irregularity.is_some() && r.model.info().body_index("rail_left").is_none() {
        eprintln!(
            "note: `{}` runs on rigid rails: flange-contact force peaks over irregularities are \
             upper bounds (see `wheelset-flexible-rails` for lateral rail flexibility)",
            r.model.info().name
        );
    }
    let t = std::time::Instant::now();
    let res = railcurve::simulate::curve_entry_on(
        r.model.as_ref(),
        &setup,
        &entry,
        irregularity.as_deref(),
    )
    .map_err(CliError::Msg)?;
    std::fs::create_dir_all(&a.out)?;
    let what = format!(
        "{} entering a {}° curve through a {} ft spiral at {:.1} ft/s",
        r.model.info().name,
        a.curve_deg,
        a.spiral_ft,
        speed / 0.3048
    );
    let figs = write(&res, &a.out, &what).map_err(CliError::Msg)?;
    let html = index_html(
        &format!("railcurve simulation: {what}"),
        &format!("Rodas3 integration, status {}; SI units.", res.status),
        &figs,
        &[a.out.join("history.csv")],
    );
    write_atomic(&a.out.join("index.html"), html.as_bytes())?;
    let peak_f = res
        .samples
        .iter()
        .map(|s| s.lead_outer_force_n)
        .fold(f64::NAN, f64::max);
    let peak_w = res
        .samples
        .iter()
        .map(|s| s.flanging_work_n)
        .fold(f64::NAN, f64::max);
    println!(
        "{what}: status {} in {:.2} s ({})",
        res.status,
        t.elapsed().as_secs_f64(),
        res.statistics
    );
    println!(
        "peak leading outer wheel lateral force {:.2} kN, peak flanging-wheel work {:.1} N",
        peak_f * 1e-3,
        peak_w
    );
    match res.steady {
        Some((w, f)) => println!(
            "steady state on the curve: force {:.2} kN, work {:.1} N",
            f * 1e-3,
            w
        ),
        None => println!("steady state on the curve: no equilibrium found"),
    }
    println!("history: {}", a.out.join("history.csv").display());
    Ok(if res.completed { 0 } else { 1 })
}
