//! `critical-speed`, `eigen`, `root-locus`: linear stability of a model with its contact blocks
//! about the centred state on tangent track (or, with `--radius-m`, about the steady curving
//! state), printed as a table or JSON. See [`railcurve::linear`] for the mathematics.

use super::{positive, CliError, ContactArgs, ModelArgs, Out};
use crate::outln;
use clap::Args;
use railcurve::hunting::{ramp_down, RampDown};
use railcurve::linear::{
    self, ContactLinearisation, Equilibrium, LinearContact, LinearSettings, DEFAULT_SPEED_RANGE,
};
use railcurve::runtime::track::geometry as tg;
use railcurve::runtime::Model;
use railcurve::units::{mph, M_PER_MM};
use std::path::PathBuf;

/// The equilibrium: tangent track unless a curve radius is given.
#[derive(Debug, Clone, Args)]
pub struct EquilibriumArgs {
    /// Linearise about steady curving on a curve of this radius, m (default or 0: tangent
    /// track).
    #[arg(long, value_name = "M", conflicts_with = "curve_deg")]
    pub radius_m: Option<f64>,
    /// The curve as a US degree of curve (chord definition), instead of `--radius-m`.
    #[arg(long, value_name = "DEG")]
    pub curve_deg: Option<f64>,
    /// Curve to the left instead of the right (with a curve).
    #[arg(long)]
    pub left_hand: bool,
    /// Superelevation as a rail height difference, mm (with a curve; default 0).
    #[arg(long, value_name = "MM", conflicts_with = "superelevation_in")]
    pub superelevation_mm: Option<f64>,
    /// Superelevation as a rail height difference, in (with a curve; default 0).
    #[arg(long, value_name = "IN")]
    pub superelevation_in: Option<f64>,
    /// Use the equivalent conicity of the profile pair at this amplitude (mm) instead of the
    /// local contact gradients (cone on knife-edge rails, other contact settings kept).
    #[arg(long, value_name = "MM")]
    pub conicity_amplitude_mm: Option<f64>,
}

/// The speed range of `critical-speed` and `root-locus`.
#[derive(Debug, Args)]
pub struct SpeedRangeArgs {
    /// Lowest speed, m/s.
    #[arg(long, value_name = "V", default_value_t = DEFAULT_SPEED_RANGE.0)]
    pub v_min_mps: f64,
    /// Highest speed, m/s.
    #[arg(long, value_name = "V", default_value_t = DEFAULT_SPEED_RANGE.1)]
    pub v_max_mps: f64,
}

impl SpeedRangeArgs {
    /// `(v_min, v_max)`: positive, finite, increasing.
    fn resolve(&self) -> Result<(f64, f64), CliError> {
        let v_min = speed("v-min-mps", self.v_min_mps)?;
        let v_max = speed("v-max-mps", self.v_max_mps)?;
        if v_max <= v_min {
            return Err(CliError::input(format!(
                "--v-max-mps ({v_max}) must exceed --v-min-mps ({v_min})"
            )));
        }
        Ok((v_min, v_max))
    }
}

/// `critical-speed` arguments.
#[derive(Debug, Args)]
pub struct CriticalSpeedArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub contact: ContactArgs,
    #[command(flatten)]
    pub equilibrium: EquilibriumArgs,
    #[command(flatten)]
    pub speeds: SpeedRangeArgs,
    /// Sets the largest scan step, (v_max − v_min)/(N − 1); steps shorten ahead of predicted
    /// crossings unless --uniform-scan.
    #[arg(long, value_name = "N", default_value_t = LinearSettings::default().critical.scan_points)]
    pub scan_points: usize,
    /// Scan exactly --scan-points equally spaced speeds (no adaptive step shortening).
    #[arg(long)]
    pub uniform_scan: bool,
    /// The adaptive scan's first step as a fraction of the largest step, in (0, 1]: larger is
    /// faster and misses more narrow instability bands at low speed.
    #[arg(long, value_name = "FRACTION", default_value_t = LinearSettings::default().critical.first_step)]
    pub first_step: f64,
    /// Also estimate the nonlinear critical speed by a ramp-down simulation on tangent track,
    /// from 1.2 × the linear critical speed (or --v-max-mps) down to --v-min-mps.
    #[arg(long)]
    pub nonlinear: bool,
    /// Deceleration of the ramp-down, m/s².
    #[arg(long, value_name = "A", default_value_t = RampDown::default().deceleration)]
    pub deceleration: f64,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// `eigen` arguments.
#[derive(Debug, Args)]
pub struct EigenArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub contact: ContactArgs,
    #[command(flatten)]
    pub equilibrium: EquilibriumArgs,
    /// Speed, m/s.
    #[arg(long, value_name = "V")]
    pub speed_mps: f64,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// `root-locus` arguments.
#[derive(Debug, Args)]
pub struct RootLocusArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub contact: ContactArgs,
    #[command(flatten)]
    pub equilibrium: EquilibriumArgs,
    #[command(flatten)]
    pub speeds: SpeedRangeArgs,
    /// Number of equally spaced speeds, both ends included.
    #[arg(long, value_name = "N", default_value_t = 50)]
    pub points: usize,
    /// Output folder (locus.csv, damping.svg, frequency.svg, locus.svg, index.html).
    #[arg(long, default_value = "railcurve-locus")]
    pub out: PathBuf,
}

/// Largest number of speeds of a root locus.
const MAX_LOCUS_POINTS: usize = 10_000;

/// `railcurve root-locus`.
pub fn root_locus(a: &RootLocusArgs, out: &mut Out) -> Result<i32, CliError> {
    super::check_out_dir(&a.out)?;
    let (v_min, v_max) = a.speeds.resolve()?;
    if !(2..=MAX_LOCUS_POINTS).contains(&a.points) {
        return Err(CliError::input(format!(
            "--points {}: choose 2 to {MAX_LOCUS_POINTS} speeds",
            a.points
        )));
    }
    let (eq, lin) = a.equilibrium.resolve()?;
    let (model, lc) = prepare(&a.model, &a.contact, lin)?;
    let speeds = railcurve::sweep::grid(v_min, v_max, a.points, false);
    let locus =
        railcurve::locus::root_locus(model.as_ref(), &lc, eq, &speeds, &LinearSettings::default())?;
    let name = model.info().name.clone();
    let index = railcurve_report::locus::write(&a.out, &name, &locus)?;
    let failed = locus.failures();
    outln!(
        out,
        "root locus of `{name}`: {} speeds {v_min}–{v_max} m/s, {} mode tracks; contact: {}",
        a.points,
        locus.tracks,
        lc.describe()
    );
    let least = locus
        .speeds
        .iter()
        .flat_map(|s| s.modes.iter().map(move |m| (s.speed_mps, m)))
        .min_by(|x, y| x.1.damping_ratio.total_cmp(&y.1.damping_ratio));
    if let Some((v, m)) = least {
        outln!(
            out,
            "least damped: zeta = {:.4} at {v:.2} m/s, {:.3} Hz, {}",
            m.damping_ratio,
            m.frequency_hz,
            m.dominant_dof
        );
    }
    match locus.first_unstable_speed() {
        Some(v) => outln!(
            out,
            "first unstable speed on the grid: {v:.2} m/s (use `railcurve critical-speed` for the crossing)"
        ),
        None => outln!(out, "all oscillatory modes stable at every grid speed"),
    }
    if failed > 0 {
        outln!(
            out,
            "{failed} speeds failed (see the status column of locus.csv)"
        );
    }
    outln!(out, "→ {}", index.display());
    Ok(if failed == 0 { 0 } else { 1 })
}

impl EquilibriumArgs {
    fn resolve(&self) -> Result<(Equilibrium, ContactLinearisation), CliError> {
        let radius = match self.curve_deg {
            None => self.radius_m,
            Some(0.0) => None,
            Some(d) => {
                let k = tg::curvature_from_degree(
                    positive("curve-deg", d)?,
                    tg::DegreeDefinition::Chord,
                    tg::CurveDirection::Right,
                )
                .map_err(|e| CliError::input(format!("--curve-deg: {e}")))?;
                Some(1.0 / k.abs())
            }
        };
        let superelevation_mm = match self.superelevation_in {
            Some(h) => Some(h * railcurve::units::M_PER_IN / M_PER_MM),
            None => self.superelevation_mm,
        };
        let eq = match radius.filter(|&r| r != 0.0) {
            None => {
                if superelevation_mm.is_some() || self.left_hand {
                    return Err(CliError::input(
                        "--superelevation-mm/--superelevation-in and --left-hand need a curve \
                         (--radius-m or --curve-deg)",
                    ));
                }
                Equilibrium::Tangent
            }
            Some(r) => {
                let r = positive("radius-m", r)?;
                if r < railcurve::case::MIN_RADIUS_M {
                    return Err(CliError::input(format!(
                        "--radius-m {}: the radius is below {} m, the smallest railcurve's \
                         small-angle wheelset kinematics allow (tram curves go down to about 15 m)",
                        super::show(r),
                        railcurve::case::MIN_RADIUS_M
                    )));
                }
                let dir = if self.left_hand {
                    tg::CurveDirection::Left
                } else {
                    tg::CurveDirection::Right
                };
                let curvature = tg::curvature_from_radius(r, dir)
                    .map_err(|e| CliError::input(format!("--radius-m: {e}")))?;
                let cant = match superelevation_mm {
                    None => 0.0,
                    Some(h) if h.is_finite() => {
                        tg::superelevation_from_mm(h, tg::STANDARD_RAIL_SPACING)
                            .map_err(|e| CliError::input(format!("--superelevation-mm: {e}")))?
                    }
                    Some(h) => {
                        return Err(CliError::input(format!(
                            "--superelevation-mm must be finite, got {h}"
                        )))
                    }
                };
                // Superelevation raises the outer rail: the left one on a right-hand curve.
                if cant.abs() > railcurve::case::MAX_CANT_RAD {
                    return Err(CliError::input(format!(
                        "--superelevation-mm: the superelevation {cant:.3} rad is above {} rad \
                         (about 12 in, 300 mm, over 1.5 m)",
                        railcurve::case::MAX_CANT_RAD
                    )));
                }
                let cant = if self.left_hand { -cant } else { cant };
                Equilibrium::Curve { curvature, cant }
            }
        };
        let lin = match self.conicity_amplitude_mm {
            None => ContactLinearisation::LocalGradients,
            Some(a) => ContactLinearisation::EquivalentConicity {
                amplitude_m: positive("conicity-amplitude-mm", a)? * M_PER_MM,
            },
        };
        Ok((eq, lin))
    }
}

/// The model with its decks and overrides, and the contact blocks for the linearisation
/// installed.
fn prepare(
    model: &ModelArgs,
    contact: &ContactArgs,
    lin: ContactLinearisation,
) -> Result<(Box<dyn Model>, LinearContact), CliError> {
    let c = contact.apply(model.spec()?)?.configure()?;
    super::notes(&c.notes);
    let config = c.contact_config()?;
    super::profile_warnings(&railcurve::setup::contact::profile_warnings(&config));
    let lc = LinearContact::new(&config, &super::table_cache(), lin).map_err(|e| match lin {
        ContactLinearisation::EquivalentConicity { .. } => {
            CliError::input(format!("--conicity-amplitude-mm: {e}"))
        }
        ContactLinearisation::LocalGradients => e.into(),
    })?;
    let mut m = c.model;
    lc.install(m.as_mut())?;
    Ok((m, lc))
}

/// `railcurve critical-speed`.
pub fn critical_speed(a: &CriticalSpeedArgs, out: &mut Out) -> Result<i32, CliError> {
    let (v_min, v_max) = a.speeds.resolve()?;
    let max = railcurve::runtime::stability::critical::MAX_SCAN_POINTS;
    if !(2..=max).contains(&a.scan_points) {
        return Err(CliError::input(format!(
            "--scan-points {}: choose 2 to {max} (each scan point is an eigen analysis)",
            a.scan_points
        )));
    }
    if !(a.first_step > 0.0 && a.first_step <= 1.0) {
        return Err(CliError::input(format!(
            "--first-step {}: give a fraction of the largest scan step in (0, 1] (default {})",
            a.first_step,
            LinearSettings::default().critical.first_step
        )));
    }
    let (eq, lin) = a.equilibrium.resolve()?;
    let (model, lc) = prepare(&a.model, &a.contact, lin)?;
    let mut settings = LinearSettings::default();
    settings.critical.scan_points = a.scan_points;
    settings.critical.first_step = a.first_step;
    settings.critical.adaptive_scan = !a.uniform_scan;
    let res = linear::critical_speed(model.as_ref(), &lc, eq, v_min, v_max, &settings)?;
    let nonlinear = if a.nonlinear {
        let ramp = RampDown::around_linear(
            res.critical_speed_mps,
            v_min,
            v_max,
            positive("deceleration", a.deceleration)?,
        );
        Some(ramp_down(model.as_ref(), &ramp)?)
    } else {
        None
    };
    if a.json {
        let mut v = serde_json::to_value(&res).map_err(|e| CliError::input(e.to_string()))?;
        if let (Some(n), Some(obj)) = (&nonlinear, v.as_object_mut()) {
            obj.insert(
                "nonlinear".into(),
                serde_json::json!({"status": n.status, "critical_speed_mps": n.critical_speed_mps, "max_amplitude_m": n.max_amplitude_m}),
            );
        }
        outln!(
            out,
            "{}",
            serde_json::to_string_pretty(&v).map_err(|e| CliError::input(e.to_string()))?
        );
    } else {
        out.push(&railcurve_report::text::critical_speed(
            &model.info().name,
            &res,
        ));
        if let Some(n) = &nonlinear {
            match n.critical_speed_mps {
                Some(v) => outln!(out, "\nnonlinear critical speed (ramp-down, hunting stops): {v:.3} m/s ({:.2} mph); largest lateral amplitude {:.2} mm", mph(v), n.max_amplitude_m * 1e3),
                None => outln!(out, "\nnonlinear critical speed (ramp-down): {} (largest lateral amplitude {:.2} mm)", n.status, n.max_amplitude_m * 1e3),
            }
        }
    }
    let nonlinear_ok = nonlinear.as_ref().is_none_or(|n| {
        !matches!(
            n.status,
            railcurve::hunting::RampDownStatus::IntegrationFailed { .. }
        )
    });
    Ok(if res.status.is_result() && nonlinear_ok {
        0
    } else {
        1
    })
}

/// `railcurve eigen`.
pub fn eigen(a: &EigenArgs, out: &mut Out) -> Result<i32, CliError> {
    let v = speed("speed-mps", a.speed_mps)?;
    let (eq, lin) = a.equilibrium.resolve()?;
    let (model, lc) = prepare(&a.model, &a.contact, lin)?;
    let res = linear::eigen_at(model.as_ref(), &lc, eq, v, &LinearSettings::default())?;
    if a.json {
        outln!(
            out,
            "{}",
            serde_json::to_string_pretty(&res).map_err(|e| CliError::input(e.to_string()))?
        );
    } else {
        out.push(&railcurve_report::text::eigen(&model.info().name, &res));
    }
    Ok(if res.status.is_found() { 0 } else { 1 })
}

/// A speed flag's value: positive, finite and at most the linear analyses' largest speed
/// (1000 m/s, [`railcurve::linear::MAX_SPEED_MPS`]).
fn speed(flag: &str, v: f64) -> Result<f64, CliError> {
    let v = positive(flag, v)?;
    let max = railcurve::linear::MAX_SPEED_MPS;
    if v > max {
        return Err(CliError::input(format!(
            "--{flag} {}: is above {max} m/s, the largest speed of a stability scan (five times \
             any rail vehicle's)",
            super::show(v)
        )));
    }
    Ok(v)
}
