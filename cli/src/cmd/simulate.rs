//! `railcurve simulate`: dynamic curve entry (tangent → spiral → curve) at constant speed.

use super::{CliError, ContactArgs, EntryArgs, ModelArgs, Out};
use crate::outln;
use clap::Args;
use railcurve::contracts::has_flexible_rails;
use railcurve::runtime::track::irregularity::{IrregularityTable, RailIrregularity};
use railcurve::runtime::track::spectrum::{FraClass, SyntheticIrregularity};
use railcurve::setup::TableCache;
use railcurve::simulate::curve_entry_on;
use railcurve::units::fps;
use std::path::PathBuf;

/// `simulate` arguments.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub entry: EntryArgs,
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

/// Wavelength band and number of components of the synthetic FRA irregularity.
const FRA_BAND_M: (f64, f64) = (1.5, 150.0);
const FRA_COMPONENTS: usize = 200;

fn irregularity(a: &SimulateArgs) -> Result<Option<Box<dyn RailIrregularity>>, CliError> {
    match (&a.irregularity_file, a.fra_class) {
        (Some(_), Some(_)) => Err(CliError::input(
            "give either --irregularity-file or --fra-class, not both",
        )),
        (Some(f), None) => Ok(Some(Box::new(
            IrregularityTable::from_file(f)
                .map_err(|e| CliError::input(format!("--irregularity-file: {e}")))?,
        ))),
        (None, Some(c)) => {
            let class = match c {
                1 => FraClass::Class1,
                2 => FraClass::Class2,
                3 => FraClass::Class3,
                4 => FraClass::Class4,
                5 => FraClass::Class5,
                6 => FraClass::Class6,
                _ => {
                    return Err(CliError::input(format!(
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
            Ok(Some(Box::new(
                SyntheticIrregularity::fra_alignment(
                    class,
                    FRA_BAND_M.0,
                    FRA_BAND_M.1,
                    FRA_COMPONENTS,
                    a.irregularity_seed,
                )
                .map_err(|e| CliError::input(format!("--fra-class: {e}")))?,
            )))
        }
        (None, None) => Ok(None),
    }
}

pub fn run(a: &SimulateArgs, out: &mut Out) -> Result<i32, CliError> {
    let entry = a.entry.entry()?;
    let speed = entry.speed;
    let irregularity = irregularity(a)?;
    let asm = a.contact.apply(a.model.spec()?).build(&TableCache::new())?;
    super::notes(&asm.notes);
    if irregularity.is_some() && !has_flexible_rails(asm.model.as_ref()) {
        let flexible = railcurve::models::variant(asm.name(), railcurve::models::Rails::Flexible)
            .map(|v| format!("the model `{}` has laterally flexible rails", v.name))
            .unwrap_or_else(|| {
                "see the `*-flexible-rails` models for lateral rail flexibility".into()
            });
        eprintln!(
            "note: `{}` runs on rigid rails: flange-contact force peaks over irregularities are \
             upper bounds ({flexible})",
            asm.name()
        );
    }
    let res = curve_entry_on(
        asm.model.as_ref(),
        &asm.contact,
        &entry,
        irregularity.as_deref(),
    )?;
    let what = format!(
        "{} entering a {}° curve through a {} ft spiral at {:.1} ft/s",
        asm.name(),
        a.entry.curve_deg,
        a.entry.spiral_ft,
        fps(speed)
    );
    let history = railcurve_report::simulate::write(&a.out, &res, &what)?;
    outln!(
        out,
        "{what}: {} in {:.2} s ({:.1} s simulated, {:.0}× real time)",
        res.status,
        res.elapsed_s,
        res.simulated_s,
        res.simulated_s / res.elapsed_s.max(1e-9)
    );
    outln!(out, "work: {}", res.statistics);
    if !res.completed() {
        outln!(
            out,
            "no results: the run did not reach the end of the route ({}); the history up to \
             where it stopped is in {}",
            res.status,
            history.display()
        );
        return Ok(1);
    }
    let kn = |f: Option<f64>| f.map_or_else(|| "—".into(), |f| format!("{:.2} kN", f * 1e-3));
    let n = |w: Option<f64>| w.map_or_else(|| "—".into(), |w| format!("{w:.1} N"));
    outln!(
        out,
        "peak leading outer wheel lateral force {}, peak flanging-wheel work {}",
        kn(res.peak_lead_outer_force_n()),
        n(res.peak_flanging_work_n())
    );
    if res.steady.converged {
        outln!(
            out,
            "steady state on the curve: force {}, work {}",
            kn(res.steady.lead().map(|w| w.outer_wheel_lateral_n)),
            n(res.steady.flanging_wheel_work_n)
        );
    } else {
        outln!(
            out,
            "steady state on the curve: no equilibrium found ({})",
            res.steady.status
        );
    }
    outln!(out, "history: {}", history.display());
    Ok(if res.completed() { 0 } else { 1 })
}
