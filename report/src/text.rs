//! Reports as plain-text tables (what the command line prints): steady curving, critical speed,
//! eigen analysis, contact geometry, creep forces, Hertz ellipses. Lengths in mm, angles in mrad
//! or degrees, forces in kN where the column says so; every other value SI.

use railcurve::contact_tools::{
    CreepReport, GeometryReport, GeometrySample, HertzReport, TWO_POINT_TOL,
};
use railcurve::linear::{
    CriticalSpeedResult, CriticalStatus, EigenResult, EigenStatus, Equilibrium,
};
use railcurve::runtime::stability::CriticalSpeedStatus;
use railcurve::steady::SteadyResult;
use railcurve::units::{fps, mph};
use std::fmt::Write as _;

/// Append a formatted line (formatting into a `String` cannot fail).
macro_rules! w {
    ($out:expr) => {{
        $out.push('\n');
    }};
    ($out:expr, $($t:tt)*) => {{
        let _ = writeln!($out, $($t)*);
    }};
}

fn fmt_opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "-".into(), |x| format!("{x:.digits$}"))
}

/// A critical-speed status in words.
pub fn status_line(s: &CriticalStatus) -> String {
    match s {
        CriticalSpeedStatus::Found => "found".into(),
        CriticalSpeedStatus::StableThroughout => "stable throughout the speed range".into(),
        CriticalSpeedStatus::UnstableAtMinimum => "already unstable at the lowest speed".into(),
        CriticalSpeedStatus::SystemFailed { speed_mps, error } => {
            format!("FAILED: equilibrium not solved at V = {speed_mps:.4} m/s ({error})")
        }
        CriticalSpeedStatus::StateMatrixFailed { speed_mps, error } => {
            format!("FAILED: state matrix at V = {speed_mps:.4} m/s ({error})")
        }
        CriticalSpeedStatus::EigenFailed { speed_mps } => format!(
            "FAILED: eigen analysis at V = {speed_mps:.4} m/s (neither the fast QR nor its fallbacks converged)"
        ),
        CriticalSpeedStatus::NoConvergence { speed_mps } => {
            format!("FAILED: Brent iteration did not converge (best estimate {speed_mps:.4} m/s)")
        }
        CriticalSpeedStatus::TrackingLost { speed_mps } => {
            format!("FAILED: lost track of the crossing mode at V = {speed_mps:.4} m/s")
        }
    }
}

/// The equilibrium a linearisation is about, in words.
pub fn equilibrium_line(eq: &Equilibrium) -> String {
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

/// A steady curving result as text tables: the case, the status, per wheelset the lateral
/// position, angle of attack, L/V, outer wheel force and work, and per patch the forces,
/// creepages and work (mm, mrad, kN, N).
pub fn steady(r: &SteadyResult) -> String {
    let mut s = String::new();
    w!(s, "steady curving: R = {}, V = {:.3} m/s ({:.2} ft/s), superelevation {:.5} rad, cant deficiency {:.5} rad",
        r.radius_m.map(|x| format!("{x:.2} m")).unwrap_or_else(|| "tangent".into()),
        r.speed_mps,
        fps(r.speed_mps),
        r.superelevation_rad,
        r.cant_deficiency_rad
    );
    w!(s, "contact: {}", r.contact);
    if !r.converged {
        w!(s, "NOT CONVERGED after {} iterations (scaled residual {:.3e}): {}; no results are reported.", r.iterations, r.residual_norm, r.status);
        return s;
    }
    w!(
        s,
        "converged in {} iterations over {} Newton solve{} (the direct one, fallbacks, homotopy steps), scaled residual {:.2e}\n",
        r.iterations,
        r.continuation_steps,
        if r.continuation_steps == 1 { "" } else { "s" },
        r.residual_norm
    );
    w!(
        s,
        "{:<12} {:>12} {:>14} {:>10} {:>14} {:>12} {:>6}",
        "wheelset",
        "lateral mm",
        "AoA mrad",
        "L/V max",
        "outer L (kN)",
        "outer W (N)",
        "2-pt"
    );
    for w in &r.wheelsets {
        w!(
            s,
            "{:<12} {:>12.3} {:>14.3} {:>10.3} {:>14.2} {:>12.1} {:>6}",
            w.name,
            w.lateral_m * 1e3,
            w.angle_of_attack_rad * 1e3,
            w.l_over_v_max,
            w.outer_wheel_lateral_n * 1e-3,
            w.outer_wheel_work_n,
            if w.two_point { "yes" } else { "no" }
        );
    }
    w!(
        s,
        "\nwork at the flanging wheel {:.1} N, total work {:.1} N (J/m), power {:.1} W",
        r.flanging_wheel_work_n.unwrap_or(f64::NAN),
        r.total_work_n.unwrap_or(f64::NAN),
        r.power_w.unwrap_or(f64::NAN)
    );
    w!(
        s,
        "\n{:<12} {:<6} {:<7} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}",
        "wheelset",
        "wheel",
        "patch",
        "N (kN)",
        "Fx (kN)",
        "Fy (kN)",
        "xi",
        "eta",
        "W (N)"
    );
    for w in &r.wheelsets {
        for c in &w.contacts {
            w!(
                s,
                "{:<12} {:<6} {:<7} {:>10.2} {:>10.3} {:>10.3} {:>10.2e} {:>10.2e} {:>10.1}",
                w.name,
                c.wheel,
                c.patch,
                c.normal_n * 1e-3,
                c.longitudinal_n * 1e-3,
                c.lateral_n * 1e-3,
                c.creepage_long,
                c.creepage_lat,
                c.work_n
            );
        }
    }
    s
}

/// A critical-speed result as text: the case, the status, the critical speed and its mode, the
/// scan, and the work done.
pub fn critical_speed(model: &str, r: &CriticalSpeedResult) -> String {
    let mut s = String::new();
    w!(
        s,
        "linear critical speed of `{model}`, {}, scan {:.3}..{:.3} m/s",
        equilibrium_line(&r.equilibrium),
        r.speed_range_mps[0],
        r.speed_range_mps[1]
    );
    w!(s, "contact: {}", r.contact);
    w!(s, "status: {}", status_line(&r.status));
    if let Some(v) = r.critical_speed_mps {
        w!(
            s,
            "critical speed {v:.4} m/s ({:.3} mph), hunting frequency {} Hz",
            mph(v),
            fmt_opt(r.frequency_hz, 4)
        );
    }
    if let Some(v) = r.stable_up_to_mps {
        w!(s, "stable up to {v:.4} m/s ({:.3} mph)", mph(v));
    }
    if !r.mode.is_empty() {
        w!(s, "\ncrossing mode (dominant DOFs):");
        w!(s, "{:<20} {:>10} {:>12}", "dof", "magnitude", "phase (deg)");
        for m in &r.mode {
            w!(
                s,
                "{:<20} {:>10.4} {:>12.2}",
                m.dof,
                m.magnitude,
                m.phase_rad.to_degrees()
            );
        }
    }
    w!(
        s,
        "\n{:>10} {:>14} {:>12} {:>10}",
        "V (m/s)",
        "max Re (1/s)",
        "f (Hz)",
        "zeta"
    );
    for p in &r.scan {
        w!(
            s,
            "{:>10.3} {:>14} {:>12} {:>10}",
            p.speed_mps,
            fmt_opt(p.max_real_part, 5),
            fmt_opt(p.frequency_hz, 4),
            fmt_opt(p.damping_ratio, 5)
        );
    }
    let st = &r.statistics;
    if let Some(w) = &r.spectrum_window {
        w!(s, "\n{} of the eigen solves windowed (shift-and-invert Krylov–Schur; eigenvalues looked for in Re λ ∈ [{:.3}, {:.3}] 1/s and 0–{} Hz only), {} fell back to the dense spectrum",
            st.windowed_spectra,
            w.real_from,
            w.real_to,
            w.max_frequency_hz,
            st.window_fallbacks
        );
    }
    w!(s, "\n{} linear systems, {} eigen solves ({} by the fast QR, {} by a fallback), {} eigenvectors, {} Brent iterations, {} equilibrium solves ({} Newton iterations), {:.3} s",
        st.system_evals,
        st.eigen_solves,
        st.eigen_solves - st.windowed_spectra - st.eigen_fallbacks,
        st.eigen_fallbacks,
        st.eigenvectors,
        st.brent_iterations,
        r.equilibrium_solves,
        r.equilibrium_iterations,
        r.elapsed_s
    );
    s
}

/// An eigen analysis as text: the status and every mode with its dominant DOFs.
pub fn eigen(model: &str, r: &EigenResult) -> String {
    let mut s = String::new();
    w!(
        s,
        "eigenvalues of `{model}` at V = {:.4} m/s ({:.3} mph), {}",
        r.speed_mps,
        mph(r.speed_mps),
        equilibrium_line(&r.equilibrium)
    );
    w!(s, "contact: {}", r.contact);
    match &r.status {
        EigenStatus::Found => {}
        EigenStatus::EquilibriumFailed { speed_mps, failure } => {
            w!(
                s,
                "status: FAILED: equilibrium not solved at V = {speed_mps:.4} m/s ({failure})"
            );
            return s;
        }
        EigenStatus::EigenFailed { speed_mps, error } => {
            w!(
                s,
                "status: FAILED: eigen analysis at V = {speed_mps:.4} m/s ({error})"
            );
            return s;
        }
    }
    if let Some(solver) = r.eigen_solver {
        w!(s, "eigenvalue solver: {solver}");
    }
    if let Some(g) = r.max_oscillatory_real_part {
        w!(
            s,
            "largest real part of the oscillatory modes {g:.5} 1/s ({})",
            if g < 0.0 { "stable" } else { "UNSTABLE" }
        );
    }
    w!(
        s,
        "\n{:>14} {:>14} {:>10} {:>10}  dominant DOFs (magnitude, phase deg)",
        "Re (1/s)",
        "Im (rad/s)",
        "f (Hz)",
        "zeta"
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
        w!(
            s,
            "{:>14.6} {:>14.6} {:>10.4} {:>10}  {}",
            m.re,
            m.im,
            m.frequency_hz,
            fmt_opt(m.damping_ratio, 5),
            dom.join(", ")
        );
    }
    s
}

/// A contact-geometry report as text: the set-up, the table every `print_step_mm` mm, the
/// two-point ranges and the equivalent conicity.
pub fn geometry(g: &GeometryReport, print_step_mm: f64) -> String {
    let mut out = String::new();
    let (ymin, ymax) = g.table.y_range();
    w!(
        out,
        "contact geometry: wheel {} on rail {}",
        g.wheel_spec,
        g.rail_spec
    );
    w!(out,
        "gauge {:.1} mm, flange backs {:.1} mm, r0 {:.1} mm, rail inclination {:.5} rad = {:.5} rad built into the profile + {:.5} rad applied (--rail-inclination), roll kinematics: {}",
        g.track.gauge * 1e3,
        g.wheelset.flange_back_spacing * 1e3,
        g.wheelset.nominal_radius * 1e3,
        g.track.rail_inclination,
        g.built_in_inclination(),
        g.rotation,
        crate::geometry::kinematics_name(g.kinematics)
    );
    for l in crate::geometry::gauge_lines(g) {
        w!(out, "{l}");
    }
    w!(
        out,
        "table: y from {:.2} to {:.2} mm, step {:.3} mm, {} samples\n",
        ymin * 1e3,
        ymax * 1e3,
        g.table.step() * 1e3,
        g.table.samples().len()
    );
    w!(
        out,
        "{:>8} {:>10} {:>9} {:>9} {:>10} {:>10} {:>10} {:>5} {:>5}",
        "y mm",
        "Δr mm",
        "γL deg",
        "γR deg",
        "roll mrad",
        "rL mm",
        "rR mm",
        "2pt L",
        "2pt R"
    );
    let step = print_step_mm * 1e-3;
    let h = g.table.step();
    for s in g.table.samples() {
        let k = (s.y / step).round();
        if (s.y - k * step).abs() > 0.5 * h {
            continue;
        }
        let j = GeometrySample::of(s);
        w!(
            out,
            "{:>8.2} {:>10.4} {:>9.3} {:>9.3} {:>10.4} {:>10.3} {:>10.3} {:>5} {:>5}{}",
            s.y * 1e3,
            j.delta_r_m * 1e3,
            j.contact_angle_left_rad.to_degrees(),
            j.contact_angle_right_rad.to_degrees(),
            j.roll_rad * 1e3,
            j.rolling_radius_left_m * 1e3,
            j.rolling_radius_right_m * 1e3,
            if j.two_point_left { "yes" } else { "no" },
            if j.two_point_right { "yes" } else { "no" },
            if j.branch_switch {
                "  (contact point jumps)"
            } else {
                ""
            }
        );
    }
    let ranges = g.table.two_point_ranges(TWO_POINT_TOL);
    if ranges.is_empty() {
        w!(out, "\ntwo-point contact: none in the table range");
    } else {
        let r: Vec<String> = ranges
            .iter()
            .map(|(a, b)| format!("[{:.2}, {:.2}] mm", a * 1e3, b * 1e3))
            .collect();
        w!(
            out,
            "\ntwo-point contact (flange gap ≤ 0) for y in {}",
            r.join(", ")
        );
    }
    w!(
        out,
        "\nequivalent conicity (EN 15302 integration method, e = {:.1} mm, r0 = {:.1} mm):",
        g.wheelset.taping_line_half_spacing() * 1e3,
        g.wheelset.nominal_radius * 1e3
    );
    w!(
        out,
        "{:>14} {:>12} {:>16}",
        "amplitude mm",
        "conicity",
        "wavelength m"
    );
    for c in &g.conicity {
        match (c.conicity, c.wavelength_m) {
            (Some(k), Some(l)) => w!(out, "{:>14.1} {:>12.5} {:>16.3}", c.amplitude_m * 1e3, k, l),
            _ => w!(
                out,
                "{:>14.1} {:>12} {:>16}  {}",
                c.amplitude_m * 1e3,
                "-",
                "-",
                c.note.as_deref().unwrap_or("")
            ),
        }
    }
    out
}

/// Creep forces of one patch as text: the patch, Kalker's and the creep coefficients, the
/// forces, the work and the adhesion utilisation.
pub fn creep(r: &CreepReport) -> String {
    let mut s = String::new();
    let law = match r.exact_grid {
        Some([nx, ny]) => format!("{} on a {nx} × {ny} grid", r.law),
        None => r.law.clone(),
    };
    w!(s,
        "creep: law {}, ellipse a = {:.3} mm (rolling) × b = {:.3} mm (lateral), N = {:.1} N, μ = {}, G = {:.4e} Pa, ν = {}",
        law,
        r.a_m * 1e3,
        r.b_m * 1e3,
        r.normal_n,
        r.mu,
        r.shear_modulus_pa,
        r.poisson
    );
    w!(
        s,
        "creepages: ξ = {:.6e}, η = {:.6e}, φ = {:.6e} 1/m\n",
        r.xi,
        r.eta,
        r.spin_per_m
    );
    w!(
        s,
        "Kalker coefficients (a/b = {:.4}): C11 = {:.4}, C22 = {:.4}, C23 = {:.4}, C33 = {:.4}",
        r.a_m / r.b_m,
        r.c11,
        r.c22,
        r.c23,
        r.c33
    );
    w!(
        s,
        "creep coefficients: f11 = {:.6e} N, f12 = {:.6e} N·m, f22 = {:.6e} N·m², f33 = {:.6e} N\n",
        r.f11_n,
        r.f12_nm,
        r.f22_nm2,
        r.f33_n
    );
    w!(
        s,
        "forces on the wheel (contact frame): Fx = {:.6e} N, Fy = {:.6e} N, Mz = {:.6e} N·m",
        r.fx_n,
        r.fy_n,
        r.mz_nm
    );
    w!(
        s,
        "contact work W = −(Fx ξ + Fy η + Mz φ) = {:.6e} N (J/m)",
        r.work_n
    );
    match r.adhesion_utilisation {
        Some(u) => w!(s, "adhesion utilisation √(Fx² + Fy²)/(μN) = {u:.6}"),
        None => w!(s, "adhesion utilisation: undefined (μN = 0)"),
    }
    s
}

/// A Hertz ellipse as text: the input, the semi-axes, approach and pressure, and Kalker's
/// coefficients of the ellipse.
pub fn hertz(h: &HertzReport) -> String {
    let mut s = String::new();
    w!(
        s,
        "hertz: N = {:.1} N, E = {:.4e} Pa, ν = {}, E* = E/(2(1 − ν²)) = {:.4e} Pa",
        h.normal_n,
        h.youngs_modulus_pa,
        h.poisson,
        h.contact_modulus_pa
    );
    w!(s,
        "curvatures (1/m): wheel rolling {}, rail rolling {}, wheel lateral {}, rail lateral {}; relative A = {:.6} 1/m, B = {:.6} 1/m\n",
        h.curvatures_per_m[0], h.curvatures_per_m[1], h.curvatures_per_m[2], h.curvatures_per_m[3], h.relative_curvature_a_per_m, h.relative_curvature_b_per_m
    );
    w!(
        s,
        "semi-axis a (rolling) = {:.6} mm = {:.6e} m",
        h.a_mm,
        h.a_m
    );
    w!(
        s,
        "semi-axis b (lateral) = {:.6} mm = {:.6e} m",
        h.b_mm,
        h.b_m
    );
    if h.b_m > 0.0 {
        w!(s, "axis ratio a/b = {:.6}", h.a_m / h.b_m);
    }
    w!(
        s,
        "approach δ = {:.6e} m ({:.3} µm)",
        h.approach_m,
        h.approach_m * 1e6
    );
    w!(
        s,
        "maximum pressure p0 = {:.6e} Pa ({:.1} MPa)",
        h.max_pressure_pa,
        h.max_pressure_mpa
    );
    if let Some(k) = &h.kalker {
        w!(s,
            "\nKalker (G = E/(2(1 + ν)) = {:.4e} Pa): C11 = {:.4}, C22 = {:.4}, C23 = {:.4}, C33 = {:.4}",
            k.shear_modulus_pa,
            k.c11,
            k.c22,
            k.c23,
            k.c33
        );
        w!(s,
            "creep coefficients: f11 = {:.6e} N, f12 = {:.6e} N·m, f22 = {:.6e} N·m², f33 = {:.6e} N",
            k.f11_n,
            k.f12_nm,
            k.f22_nm2,
            k.f33_n
        );
    }
    s
}
