//! `railcurve simulate`: dynamic curve entry (tangent → spiral → curve) at constant speed.

use super::{show, CliError, ContactArgs, EntryArgs, ModelArgs, Out};
use crate::outln;
use clap::Args;
use railcurve::contracts::has_flexible_rails;
use railcurve::runtime::track::irregularity::{IrregularityTable, RailIrregularity};
use railcurve::runtime::track::spectrum::{FraClass, SyntheticIrregularity};
use railcurve::simulate::track::describe;
use railcurve::simulate::{drive_on, DriveSpec, EntrySpec, SimulateError};
use railcurve::units::fps;
use std::path::PathBuf;

/// `simulate` arguments.
#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  railcurve simulate vehicle-conventional --speed-fps 45\n  \
railcurve simulate conventional --track 'tangent:50ft,spiral:150ft,curve:10deg:600ft,spiral:150ft,tangent:50ft,superelevation:6in' --speed-fps 45 --json\n  \
railcurve simulate conventional --track tangent:400m --speed-fps 175 --perturb 'ws[lead].y=5mm' --every-m 1\n\n\
Units: SI in every output (m, rad, N, s); the route flags take the units they name. Without \
--track the route is the curve-entry shorthand (--tangent-m, --spiral-ft, --curve-deg, \
--curve-m) with --superelevation-in (default 6 in) on the curve; with --track, curves without \
their own `se=` take the spec's `superelevation:`, else --superelevation-in."
)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub entry: EntryArgs,
    /// Route as a spec: `tangent:50ft,spiral:150ft,curve:10deg:600ft[:left][:se=4in],...,superelevation:6in`
    /// (curves by degree of curve `10deg` or radius `R=175m`; every length with its unit).
    #[arg(long, value_name = "SPEC", conflicts_with_all = ["track_file", "tangent_m", "spiral_ft", "curve_deg", "curve_m"])]
    pub track: Option<String>,
    /// Route from a file: CSV (`kind,length,curve,direction,superelevation`) or TOML (`[[segment]]` tables).
    #[arg(long, value_name = "FILE", conflicts_with_all = ["tangent_m", "spiral_ft", "curve_deg", "curve_m"])]
    pub track_file: Option<PathBuf>,
    /// Distance to run, m (default: the whole route).
    #[arg(long, value_name = "M", conflicts_with = "duration_s")]
    pub distance_m: Option<f64>,
    /// Time to run, s (default: the whole route).
    #[arg(long, value_name = "S")]
    pub duration_s: Option<f64>,
    /// Integrator: `rodas3` (linearly implicit, exact Jacobians; default), `dopri5` (explicit
    /// adaptive) or `rk4` (fixed step, the seed's).
    #[arg(long, value_name = "METHOD")]
    pub integrator: Option<String>,
    /// Relative tolerance of the adaptive integrators [default: 1e-5].
    #[arg(long, allow_negative_numbers = true)]
    pub rtol: Option<f64>,
    /// Absolute tolerance of the adaptive integrators on positions, m or rad [default: 1e-7].
    #[arg(long, allow_negative_numbers = true)]
    pub atol: Option<f64>,
    /// Absolute tolerance of the adaptive integrators on rates, m/s or rad/s [default: 1e-4].
    #[arg(long, allow_negative_numbers = true)]
    pub atol_rate: Option<f64>,
    /// Largest step of the adaptive integrators, s [default: 0.05].
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub max_step_s: Option<f64>,
    /// Step of `rk4`, s [default: 1e-4].
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub dt: Option<f64>,
    /// Initial state: `centred` (on the track, at rest relative to it; default) or `steady` (the
    /// steady-state solution of the track at the start).
    #[arg(long, value_name = "STATE")]
    pub initial: Option<String>,
    /// Initial perturbation of a DOF, `ws[lead].y=5mm` (a rate: `ws[lead].y'=0.1m/s`);
    /// repeatable or comma-separated. `railcurve params MODEL` lists the DOFs.
    #[arg(long, value_name = "DOF=VALUE", allow_hyphen_values = true)]
    pub perturb: Vec<String>,
    /// Wheel-unloading event threshold, fraction of the static wheel load [default: 0.1].
    #[arg(long, value_name = "FRACTION", allow_negative_numbers = true)]
    pub unload_fraction: Option<f64>,
    /// Spacing of the event grid, m of travel [default: 0.05].
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub event_resolution_m: Option<f64>,
    /// Print the summary as JSON (SI units) instead of words.
    #[arg(long)]
    pub json: bool,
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
    /// Also write the inputs of the model's FMU along this route as CSV (`time` then the FMU
    /// input names; a repeated time marks a jump of the rates): the table that drives
    /// `railcurve export fmu`'s FMU over the same route (docs/export.md).
    #[arg(long, value_name = "FILE")]
    pub fmu_inputs: Option<PathBuf>,
    /// Output folder.
    #[arg(long, default_value = "railcurve-simulation")]
    pub out: PathBuf,
}

impl SimulateArgs {
    /// The library's run spec.
    fn spec(&self) -> DriveSpec {
        let e = &self.entry;
        DriveSpec {
            entry: EntrySpec {
                curve_deg: Some(e.curve_deg),
                superelevation_in: Some(e.superelevation_in),
                rail_spacing_m: Some(e.rail_spacing_m),
                spiral_ft: Some(e.spiral_ft),
                tangent_m: Some(e.tangent_m),
                curve_m: Some(e.curve_m),
                speed_fps: e.speed_fps,
                speed_mps: None,
                every_m: Some(e.every_m),
            },
            track: self.track.clone(),
            track_file: self.track_file.clone(),
            distance_m: self.distance_m,
            duration_s: self.duration_s,
            integrator: self.integrator.clone(),
            rtol: self.rtol,
            atol: self.atol,
            atol_rate: self.atol_rate,
            max_step_s: self.max_step_s,
            dt: self.dt,
            initial: self.initial.clone(),
            perturb: self.perturb.clone(),
            unload_fraction: self.unload_fraction,
            event_resolution_m: self.event_resolution_m,
        }
    }
}

/// A bad run setting, named by its flag (`every_m` is `--every-m`).
fn flag_error(e: SimulateError) -> CliError {
    match e {
        SimulateError::InvalidSetting {
            name,
            value,
            reason,
        } => CliError::input(format!(
            "--{} {}: {reason}",
            name.replace('_', "-"),
            show(value)
        )),
        SimulateError::Track(e) => CliError::input(format!("--track: {e}")),
        other => CliError::input(other.to_string()),
    }
}

/// Wavelength band and number of components of the synthetic FRA irregularity.
const FRA_BAND_M: (f64, f64) = (1.5, 150.0);
const FRA_COMPONENTS: usize = 200;

fn irregularity(a: &SimulateArgs) -> Result<Option<Box<dyn RailIrregularity>>, CliError> {
    match (&a.irregularity_file, a.fra_class) {
        (Some(_), Some(_)) => Err(CliError::input(
            "give either --irregularity-file or --fra-class, not both",
        )),
        (Some(f), None) => Ok(Some(Box::new(IrregularityTable::from_file(f).map_err(
            |e| CliError::input(format!("--irregularity-file {}: {e}", f.display())),
        )?))),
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
    super::check_out_dir(&a.out)?;
    let drive = a.spec().resolve().map_err(flag_error)?;
    let speed = drive.speed;
    let irregularity = irregularity(a)?;
    let asm = a
        .contact
        .apply(a.model.spec()?)?
        .build(&super::table_cache())?;
    super::notes(&asm.notes);
    super::profile_warnings(asm.contact.warnings());
    if let Some(path) = &a.fmu_inputs {
        let table = railcurve::fmu::route_inputs(asm.model.as_ref(), &drive).map_err(flag_error)?;
        if let Err(e) = railcurve_report::fmu::write_inputs(path, &table) {
            eprintln!("error: {e}");
            return Ok(3);
        }
    }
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
    let res = match drive_on(
        asm.model.as_ref(),
        &asm.contact,
        &drive,
        irregularity.as_deref(),
    ) {
        Ok(r) => r,
        Err(SimulateError::NoInitialEquilibrium { status }) => {
            outln!(
                out,
                "no run: `--initial steady` needs the steady state at the start of the route, \
                 and the steady solve did not converge ({status}); start `--initial centred` instead"
            );
            return Ok(1);
        }
        Err(e) => return Err(flag_error(e)),
    };
    let what = format!(
        "{} on {} at {:.1} ft/s ({:.2} m/s)",
        asm.name(),
        describe(&drive.sections),
        fps(speed),
        speed
    );
    let history = railcurve_report::simulate::write(&a.out, &res, &what)?;
    let summary = res.summary();
    if a.json {
        let mut v = serde_json::to_value(&summary).map_err(|e| CliError::input(e.to_string()))?;
        if let Some(o) = v.as_object_mut() {
            o.insert("model".into(), asm.name().into());
            o.insert("route".into(), describe(&drive.sections).into());
            o.insert("speed_mps".into(), speed.into());
            o.insert("history".into(), history.display().to_string().into());
        }
        outln!(
            out,
            "{}",
            serde_json::to_string_pretty(&v).map_err(|e| CliError::input(e.to_string()))?
        );
        return Ok(if res.completed() { 0 } else { 1 });
    }
    outln!(out, "{what}");
    outln!(
        out,
        "{} ({}): {:.1} s simulated in {:.2} s of wall time, {:.0}× real time",
        res.status,
        res.integrator,
        res.simulated_s,
        res.elapsed_s,
        summary.stats.real_time_factor
    );
    outln!(out, "integration work: {}", res.statistics);
    if !res.completed() {
        outln!(
            out,
            "no results: the run did not reach the end of its distance; the history up to \
             where it stopped is in {}",
            history.display()
        );
        return Ok(1);
    }
    let kn = |f: Option<f64>| f.map_or_else(|| "none".into(), |f| format!("{:.2} kN", f * 1e-3));
    let n = |w: Option<f64>| w.map_or_else(|| "none".into(), |w| format!("{w:.1} N"));
    outln!(
        out,
        "peak flange force {} (largest lateral force of a flanging wheel on its rail)",
        match summary.peak_flange_force_n {
            Some(f) => format!("{:.2} kN", f * 1e-3),
            None => "none: no wheel came into flange contact".into(),
        }
    );
    outln!(
        out,
        "peak L/V {}; peak leading outer wheel lateral force {}; peak flanging-wheel work {}",
        summary
            .peak_l_over_v
            .map_or_else(|| "none".into(), |v| format!("{v:.3}")),
        kn(summary.peak_lead_outer_force_n),
        n(summary.max_flanging_work_n)
    );
    if res.steady.converged {
        outln!(
            out,
            "steady state at the end of the route: leading outer wheel force {}, flanging-wheel work {}",
            kn(summary.steady_lead_outer_force_n),
            n(summary.steady_flanging_work_n)
        );
    } else {
        outln!(
            out,
            "steady state at the end of the route: no equilibrium found ({})",
            res.steady.status
        );
    }
    match &res.final_check {
        Some(c) => outln!(
            out,
            "final state {} the steady state: largest relative difference {:.2e} (in {}){}, \
             tolerance {:.0e}, after {:.1} m with the whole vehicle on the final section",
            if c.matches {
                "matches"
            } else {
                "does not match"
            },
            c.relative_state_difference,
            c.worst_dof,
            c.relative_force_difference
                .map_or_else(String::new, |f| format!(
                    ", leading outer wheel force {f:.2e}"
                )),
            c.tolerance,
            c.settled_over_m
        ),
        None => outln!(
            out,
            "final state not compared with the steady state: the route does not end on a \
             constant curve or tangent with the whole vehicle on it"
        ),
    }
    const SHOWN: usize = 20;
    outln!(out, "events: {}", res.events.len());
    for e in res.events.iter().take(SHOWN) {
        outln!(out, "  {e}");
    }
    if res.events.len() > SHOWN {
        outln!(
            out,
            "  ... {} more in {}",
            res.events.len() - SHOWN,
            history.with_file_name("events.csv").display()
        );
    }
    outln!(out, "history: {}", history.display());
    Ok(0)
}
