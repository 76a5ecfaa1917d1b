//! `critical-speed`, `eigen`: linear stability of a model with its contact blocks about the
//! centred state on tangent track (or, with `--radius-m`, about the steady curving state),
//! printed as a table or JSON. See [`railcurve::linear`] for the mathematics.

use super::steady::ContactArgs;
use super::{CliError, ModelArgs};
use clap::Args;
use railcurve::linear::{
    self, ContactLinearisation, CriticalSpeedResult, EigenResult, Equilibrium, LinearContact,
    LinearSettings, LinearStatus, MPS_PER_MPH,
};
use railcurve::runtime::track::geometry as tg;
use std::path::PathBuf;

/// The equilibrium: tangent track unless a curve radius is given.
#[derive(Debug, Clone, Args)]
pub struct EquilibriumArgs {
    /// Linearise about steady curving on a curve of this radius, m (default or 0: tangent
    /// track).
    #[arg(long, value_name = "M")]
    pub radius_m: Option<f64>,
    /// Curve to the left instead of the right (with `--radius-m`).
    #[arg(long)]
    pub left_hand: bool,
    /// Superelevation as a rail height difference, mm (with `--radius-m`).
    #[arg(long, value_name = "MM")]
    pub superelevation_mm: Option<f64>,
    /// Use the equivalent conicity of the profile pair at this amplitude (mm) instead of the
    /// local contact gradients (cone on knife-edge rails, other contact settings kept).
    #[arg(long, value_name = "MM")]
    pub conicity_amplitude_mm: Option<f64>,
}

/// The speed range of `critical-speed` and `root-locus`.
#[derive(Debug, Args)]
pub struct SpeedRangeArgs {
    /// Lowest speed, m/s.
    #[arg(long, value_name = "V", default_value_t = 1.0)]
    pub v_min_mps: f64,
    /// Highest speed, m/s.
    #[arg(long, value_name = "V", default_value_t = 100.0)]
    pub v_max_mps: f64,
}

impl SpeedRangeArgs {
    /// `(v_min, v_max)`: positive, finite, increasing.
    fn resolve(&self) -> Result<(f64, f64), CliError> {
        let v_min = positive("v-min-mps", self.v_min_mps)?;
        let v_max = positive("v-max-mps", self.v_max_mps)?;
        if v_max <= v_min {
            return Err(CliError::Msg(format!(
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
    #[arg(long, value_name = "N", default_value_t = 11)]
    pub scan_points: usize,
    /// Scan exactly --scan-points equally spaced speeds (no adaptive step shortening).
    #[arg(long)]
    pub uniform_scan: bool,
    /// Also estimate the nonlinear critical speed by a ramp-down simulation on tangent track,
    /// from 1.2 × the linear critical speed (or --v-max-mps) down to --v-min-mps.
    #[arg(long)]
    pub nonlinear: bool,
    /// Deceleration of the ramp-down, m/s².
    #[arg(long, value_name = "A", default_value_t = 0.5)]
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

/// `railcurve root-locus`.
pub fn root_locus(a: &RootLocusArgs) -> Result<i32, CliError> {
    let (v_min, v_max) = a.speeds.resolve()?;
    if a.points < 2 {
        return Err(CliError::Msg("--points must be at least 2".into()));
    }
    let (eq, lin) = a.equilibrium.resolve()?;
    let (r, lc) = prepare(&a.model, &a.contact, lin)?;
    let speeds: Vec<f64> = (0..a.points)
        .map(|k| v_min + (v_max - v_min) * k as f64 / (a.points - 1) as f64)
        .collect();
    let locus = railcurve::locus::root_locus(
        r.model.as_ref(),
        &lc,
        eq,
        &speeds,
        &LinearSettings::default(),
    )
    .map_err(msg)?;
    let name = r.model.info().name.clone();
    railcurve::locus::write_report(&a.out, &name, &locus).map_err(CliError::Msg)?;
    let failed = locus.speeds.iter().filter(|s| s.failure.is_some()).count();
    println!(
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
        println!(
            "least damped: zeta = {:.4} at {v:.2} m/s, {:.3} Hz, {}",
            m.damping_ratio, m.frequency_hz, m.dominant_dof
        );
    }
    match locus.first_unstable_speed() {
        Some(v) => println!(
            "first unstable speed on the grid: {v:.2} m/s (use `railcurve critical-speed` for the crossing)"
        ),
        None => println!("all oscillatory modes stable at every grid speed"),
    }
    if failed > 0 {
        println!("{failed} speeds failed (see the status column of locus.csv)");
    }
    println!("→ {}", a.out.join("index.html").display());
    Ok(if failed == 0 { 0 } else { 1 })
}

fn msg(e: impl std::fmt::Display) -> CliError {
    CliError::Msg(e.to_string())
}

fn positive(flag: &str, v: f64) -> Result<f64, CliError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(CliError::Msg(format!(
            "--{flag} must be a positive finite number, got {v}"
        )))
    }
}

impl EquilibriumArgs {
    fn resolve(&self) -> Result<(Equilibrium, ContactLinearisation), CliError> {
        let eq = match self.radius_m.filter(|&r| r != 0.0) {
            None => {
                if self.superelevation_mm.is_some() || self.left_hand {
                    return Err(CliError::Msg(
                        "--superelevation-mm and --left-hand need --radius-m (a curve)".into(),
                    ));
                }
                Equilibrium::Tangent
            }
            Some(r) => {
                let r = positive("radius-m", r)?;
                let dir = if self.left_hand {
                    tg::CurveDirection::Left
                } else {
                    tg::CurveDirection::Right
                };
                let curvature = tg::curvature_from_radius(r, dir)
                    .map_err(|e| CliError::Msg(format!("--radius-m: {e}")))?;
                let cant = match self.superelevation_mm {
                    None => 0.0,
                    Some(h) if h.is_finite() => {
                        tg::superelevation_from_mm(h, tg::STANDARD_RAIL_SPACING)
                            .map_err(|e| CliError::Msg(format!("--superelevation-mm: {e}")))?
                    }
                    Some(h) => {
                        return Err(CliError::Msg(format!(
                            "--superelevation-mm must be finite, got {h}"
                        )))
                    }
                };
                // Superelevation raises the outer rail: the left one on a right-hand curve.
                let cant = if self.left_hand { -cant } else { cant };
                Equilibrium::Curve { curvature, cant }
            }
        };
        let lin = match self.conicity_amplitude_mm {
            None => ContactLinearisation::LocalGradients,
            Some(a) => ContactLinearisation::EquivalentConicity {
                amplitude_m: positive("conicity-amplitude-mm", a)? * 1e-3,
            },
        };
        Ok((eq, lin))
    }
}

/// Build the model with the deck(s), overrides and the contact blocks for the linearisation.
fn prepare(
    model: &ModelArgs,
    contact: &ContactArgs,
    lin: ContactLinearisation,
) -> Result<(super::Resolved, LinearContact), CliError> {
    let (mut r, deck, _) = model.resolve()?;
    let r0 = r
        .model
        .info()
        .param_index("r0")
        .and_then(|i| r.model.param_values().get(i).copied());
    let lc = LinearContact::new(&deck.contact, &contact.overrides(), r0, lin).map_err(
        |e| match lin {
            ContactLinearisation::EquivalentConicity { .. } => {
                CliError::Msg(format!("--conicity-amplitude-mm: {e}"))
            }
            ContactLinearisation::LocalGradients => msg(e),
        },
    )?;
    lc.install(r.model.as_mut()).map_err(msg)?;
    Ok((r, lc))
}

fn fmt_opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "-".into(), |x| format!("{x:.digits$}"))
}

fn status_line(s: &LinearStatus) -> String {
    match s {
        LinearStatus::Found => "found".into(),
        LinearStatus::StableThroughout => "stable throughout the speed range".into(),
        LinearStatus::UnstableAtMinimum => "already unstable at the lowest speed".into(),
        LinearStatus::EquilibriumFailed { speed_mps, message } => {
            format!("FAILED: equilibrium not solved at V = {speed_mps:.4} m/s ({message})")
        }
        LinearStatus::EigenFailed { speed_mps, message } => {
            format!("FAILED: eigen analysis at V = {speed_mps:.4} m/s ({message})")
        }
        LinearStatus::NoConvergence { speed_mps } => {
            format!("FAILED: Brent iteration did not converge (best estimate {speed_mps:.4} m/s)")
        }
        LinearStatus::TrackingLost { speed_mps } => {
            format!("FAILED: lost track of the crossing mode at V = {speed_mps:.4} m/s")
        }
    }
}

fn equilibrium_line(eq: &Equilibrium) -> String {
    match eq {
        Equilibrium::Tangent => "centred on tangent track".into(),
        Equilibrium::Curve { curvature, cant } => format!(
            "steady curving, R = {:.2} m ({}), superelevation {:.5} rad",
            1.0 / curvature.abs(),
            if *curvature >= 0.0 { "right" } else { "left" },
            cant
        ),
    }
}

/// `railcurve critical-speed`.
pub fn critical_speed(a: &CriticalSpeedArgs) -> Result<i32, CliError> {
    let (v_min, v_max) = a.speeds.resolve()?;
    if a.scan_points < 2 {
        return Err(CliError::Msg("--scan-points must be at least 2".into()));
    }
    let (eq, lin) = a.equilibrium.resolve()?;
    let (r, lc) = prepare(&a.model, &a.contact, lin)?;
    let mut settings = LinearSettings::default();
    settings.critical.scan_points = a.scan_points;
    settings.critical.adaptive_scan = !a.uniform_scan;
    let res =
        linear::critical_speed(r.model.as_ref(), &lc, eq, v_min, v_max, &settings).map_err(msg)?;
    let nonlinear = if a.nonlinear {
        let dec = positive("deceleration", a.deceleration)?;
        let start = res
            .critical_speed_mps
            .map(|v| (1.2 * v).min(v_max))
            .unwrap_or(v_max);
        let ramp = railcurve::hunting::RampDown {
            v_start: start,
            v_end: v_min.max(0.2 * start),
            deceleration: dec,
            ..railcurve::hunting::RampDown::default()
        };
        Some(railcurve::hunting::ramp_down(r.model.as_ref(), &ramp).map_err(CliError::Msg)?)
    } else {
        None
    };
    if a.json {
        let mut v = serde_json::to_value(&res).map_err(msg)?;
        if let (Some(n), Some(obj)) = (&nonlinear, v.as_object_mut()) {
            obj.insert(
                "nonlinear".into(),
                serde_json::json!({"status": n.status, "critical_speed_mps": n.critical_speed_mps, "max_amplitude_m": n.max_amplitude_m}),
            );
        }
        println!("{}", serde_json::to_string_pretty(&v).map_err(msg)?);
    } else {
        print_critical(&r.model.info().name, &res);
        if let Some(n) = &nonlinear {
            match n.critical_speed_mps {
                Some(v) => println!("\nnonlinear critical speed (ramp-down, hunting stops): {v:.3} m/s ({:.2} mph); largest lateral amplitude {:.2} mm", v / MPS_PER_MPH, n.max_amplitude_m * 1e3),
                None => println!("\nnonlinear critical speed (ramp-down): {} (largest lateral amplitude {:.2} mm)", n.status, n.max_amplitude_m * 1e3),
            }
        }
    }
    Ok(if res.status.is_result() { 0 } else { 1 })
}

fn print_critical(model: &str, r: &CriticalSpeedResult) {
    println!(
        "linear critical speed of `{model}`, {}, scan {:.3}..{:.3} m/s",
        equilibrium_line(&r.equilibrium),
        r.speed_range_mps[0],
        r.speed_range_mps[1]
    );
    println!("contact: {}", r.contact);
    println!("status: {}", status_line(&r.status));
    if let Some(v) = r.critical_speed_mps {
        println!(
            "critical speed {v:.4} m/s ({:.3} mph), hunting frequency {} Hz",
            v / MPS_PER_MPH,
            fmt_opt(r.frequency_hz, 4)
        );
    }
    if let Some(v) = r.stable_up_to_mps {
        println!("stable up to {v:.4} m/s ({:.3} mph)", v / MPS_PER_MPH);
    }
    if !r.mode.is_empty() {
        println!("\ncrossing mode (dominant DOFs):");
        println!("{:<20} {:>10} {:>12}", "dof", "magnitude", "phase (deg)");
        for m in &r.mode {
            println!(
                "{:<20} {:>10.4} {:>12.2}",
                m.dof,
                m.magnitude,
                m.phase_rad.to_degrees()
            );
        }
    }
    println!(
        "\n{:>10} {:>14} {:>12} {:>10}",
        "V (m/s)", "max Re (1/s)", "f (Hz)", "zeta"
    );
    for p in &r.scan {
        println!(
            "{:>10.3} {:>14} {:>12} {:>10}",
            p.speed_mps,
            fmt_opt(p.max_real_part, 5),
            fmt_opt(p.frequency_hz, 4),
            fmt_opt(p.damping_ratio, 5)
        );
    }
    let s = &r.statistics;
    println!(
        "\n{} linear systems, {} eigen solves, {} eigenvectors, {} Brent iterations, {} equilibrium solves ({} Newton iterations), {:.3} s",
        s.system_evals,
        s.eigen_solves,
        s.eigenvectors,
        s.brent_iterations,
        r.equilibrium_solves,
        r.equilibrium_iterations,
        r.elapsed_s
    );
}

/// `railcurve eigen`.
pub fn eigen(a: &EigenArgs) -> Result<i32, CliError> {
    let v = positive("speed-mps", a.speed_mps)?;
    let (eq, lin) = a.equilibrium.resolve()?;
    let (r, lc) = prepare(&a.model, &a.contact, lin)?;
    let res =
        linear::eigen_at(r.model.as_ref(), &lc, eq, v, &LinearSettings::default()).map_err(msg)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&res).map_err(msg)?);
    } else {
        print_eigen(&r.model.info().name, &res);
    }
    Ok(if res.status.is_result() { 0 } else { 1 })
}

fn print_eigen(model: &str, r: &EigenResult) {
    println!(
        "eigenvalues of `{model}` at V = {:.4} m/s ({:.3} mph), {}",
        r.speed_mps,
        r.speed_mps / MPS_PER_MPH,
        equilibrium_line(&r.equilibrium)
    );
    println!("contact: {}", r.contact);
    if r.status != LinearStatus::Found {
        println!("status: {}", status_line(&r.status));
        return;
    }
    if let Some(g) = r.max_oscillatory_real_part {
        println!(
            "largest real part of the oscillatory modes {g:.5} 1/s ({})",
            if g < 0.0 { "stable" } else { "UNSTABLE" }
        );
    }
    println!(
        "\n{:>14} {:>14} {:>10} {:>10}  dominant DOFs (magnitude, phase deg)",
        "Re (1/s)", "Im (rad/s)", "f (Hz)", "zeta"
    );
    for m in &r.modes {
        let dom: Vec<String> = m
            .dominant
            .iter()
            .map(|c| {
                format!(
                    "{} {:.3} {:+.1}",
                    c.dof,
                    c.magnitude,
                    c.phase_rad.to_degrees()
                )
            })
            .collect();
        println!(
            "{:>14.6} {:>14.6} {:>10.4} {:>10}  {}",
            m.re,
            m.im,
            m.frequency_hz,
            fmt_opt(m.damping_ratio, 5),
            dom.join(", ")
        );
    }
}
