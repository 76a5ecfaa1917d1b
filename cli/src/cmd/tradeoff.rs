//! `railcurve tradeoff`: critical speed against curving work as one parameter varies (the seed's
//! figs 4.3–4.10).

use super::CliError;
use clap::Args;
use railcurve::chapter4::{tradeoff, tradeoff_series, DesignFamily};
use railcurve::report::{index_html, num, write_atomic, zero_contour, Csv, Plot, Series};
use railcurve::sweep::Vary;
use rayon::prelude::*;
use std::path::PathBuf;

/// `tradeoff` arguments.
#[derive(Debug, Args)]
pub struct TradeoffArgs {
    /// Built-in model.
    pub model: String,
    /// The parameter and its grid: `KEY=START:STOP:N` (START/STOP with optional units).
    #[arg(long)]
    pub vary: String,
    /// Logarithmic spacing.
    #[arg(long)]
    pub log: bool,
    /// Parameter overrides on the model's deck.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// A second parameter and its grid, `KEY=START:STOP:N`: map the design regions over the
    /// `--vary` × `--vary2` grid (stability and curving boundaries, seed figs 2.18, 4.1, 4.2).
    #[arg(long)]
    pub vary2: Option<String>,
    /// Logarithmic spacing of `--vary2`.
    #[arg(long)]
    pub log2: bool,
    /// Stability criterion of the region map: critical speed at least this, mph.
    #[arg(long, value_name = "MPH", default_value_t = 120.0)]
    pub target_mph: f64,
    /// Curving criterion of the region map: work at the flanging wheel on the 10° curve at most
    /// this, N (no curving boundary without it).
    #[arg(long, value_name = "N")]
    pub work_limit_n: Option<f64>,
    /// Wheel profile (the rail is the worn rail).
    #[arg(long, default_value = "aar-1in20")]
    pub wheel: String,
    /// Output folder.
    #[arg(long, default_value = "railcurve-tradeoff")]
    pub out: PathBuf,
}

pub fn run(a: &TradeoffArgs) -> Result<i32, CliError> {
    let b = railcurve::models::find(&a.model).ok_or_else(|| {
        CliError::Msg(format!(
            "unknown model `{}`; see `railcurve models`",
            a.model
        ))
    })?;
    let probe = (b.build)();
    let vary = railcurve::sweep::Vary::parse(&a.vary, probe.as_ref(), a.log)
        .map_err(|e| CliError::Msg(e.to_string()))?;
    let fam = DesignFamily {
        name: b.name.to_string(),
        model: b.name.to_string(),
        overrides: a.set.clone(),
        key: vary.key.clone(),
        range: (
            vary.values[0],
            *vary.values.last().unwrap_or(&vary.values[0]),
        ),
    };
    if !(a.target_mph.is_finite() && a.target_mph > 0.0) {
        return Err(CliError::Msg(format!(
            "--target-mph {}: must be a positive speed",
            a.target_mph
        )));
    }
    if let Some(w) = a.work_limit_n {
        if !(w.is_finite() && w > 0.0) {
            return Err(CliError::Msg(format!(
                "--work-limit-n {w}: must be a positive work, N"
            )));
        }
    }
    if let Some(v2) = &a.vary2 {
        let vary2 = railcurve::sweep::Vary::parse(v2, probe.as_ref(), a.log2).map_err(|e| {
            let m = e.to_string();
            CliError::Msg(if m.starts_with("--vary") {
                m.replacen("--vary", "--vary2", 1)
            } else {
                format!("--vary2: {m}")
            })
        })?;
        if vary2.key == vary.key {
            return Err(CliError::Msg(format!(
                "--vary2 varies `{}` again; choose a second parameter",
                vary.key
            )));
        }
        return regions(a, &fam, &vary, &vary2);
    }
    let pts = tradeoff(&fam, &a.wheel, &vary.values).map_err(|e| CliError::Msg(e.to_string()))?;
    let mut csv = Csv::new(&[
        "value_si",
        "critical_speed_mps",
        "work_2.5deg_n",
        "work_5deg_n",
        "work_10deg_n",
        "work_20deg_n",
    ]);
    for p in &pts {
        let mut row = vec![num(p.value), num(p.critical_speed.unwrap_or(f64::NAN))];
        row.extend(p.work.iter().map(|w| num(w.unwrap_or(f64::NAN))));
        csv.push(row);
    }
    std::fs::create_dir_all(&a.out)?;
    let cp = a.out.join("tradeoff.csv");
    write_atomic(&cp, csv.render().as_bytes())?;
    let series = tradeoff_series(&pts);
    let plot = Plot {
        title: format!(
            "{} ({}): work vs critical speed, varying {}",
            a.model, a.wheel, vary.key
        ),
        x_label: "critical speed (mph)".into(),
        y_label: "work at the flanging wheel (N)".into(),
        log_x: false,
        log_y: false,
        series,
    };
    let sp = a.out.join("tradeoff.svg");
    write_atomic(&sp, plot.to_svg().map_err(CliError::Msg)?.as_bytes())?;
    // The swept designs in the truck shear/bending plane, split by the 120 mph stability
    // criterion (seed figs 2.18, 4.1, 4.2); points separated by NaN are drawn unconnected.
    let target = railcurve::chapter4::TARGET_CRITICAL_SPEED;
    let mut stable = Vec::new();
    let mut unstable = Vec::new();
    for p in &pts {
        let (ks, kb) = p.shear_bending;
        let dest = if p.critical_speed.is_none_or(|v| v >= target) {
            &mut stable
        } else {
            &mut unstable
        };
        dest.push((kb, ks * 1e-6));
        dest.push((f64::NAN, f64::NAN));
    }
    let plane = Plot {
        title: format!("{}: designs in the shear/bending plane", a.model),
        x_label: "bending stiffness kb (N·m/rad)".into(),
        y_label: "shear stiffness ks (MN/m)".into(),
        log_x: true,
        log_y: false,
        series: vec![
            railcurve::report::Series {
                label: "critical speed ≥ 120 mph".into(),
                points: stable,
            },
            railcurve::report::Series {
                label: "critical speed < 120 mph".into(),
                points: unstable,
            },
        ],
    };
    let pp = a.out.join("design_plane.svg");
    write_atomic(&pp, plane.to_svg().map_err(CliError::Msg)?.as_bytes())?;
    let html = index_html(
        "railcurve tradeoff",
        "Linear critical speed on tangent track against steady curving work (seed figs 4.3–4.10), and the designs in the truck shear/bending plane (figs 2.18, 4.1, 4.2).",
        &[
            (sp, format!("Work at the flanging wheel against critical speed, {} varied.", vary.key)),
            (pp, "The swept designs in the truck shear/bending stiffness plane, by the 120 mph stability criterion.".into()),
        ],
        std::slice::from_ref(&cp),
    );
    write_atomic(&a.out.join("index.html"), html.as_bytes())?;
    println!(
        "{:>14} {:>12} {:>10} {:>10} {:>10} {:>10}",
        vary.key, "Vcr (m/s)", "W 2.5° (N)", "W 5°", "W 10°", "W 20°"
    );
    for p in &pts {
        let w: Vec<String> = p
            .work
            .iter()
            .map(|w| w.map(|x| format!("{x:.0}")).unwrap_or_else(|| "—".into()))
            .collect();
        println!(
            "{:>14.4e} {:>12} {:>10} {:>10} {:>10} {:>10}",
            p.value,
            p.critical_speed
                .map(|v| format!("{v:.2}"))
                .unwrap_or_else(|| "none".into()),
            w[0],
            w[1],
            w[2],
            w[3]
        );
    }
    println!("→ {}", cp.display());
    Ok(0)
}

/// `tradeoff --vary2`: the design regions over a two-parameter grid. Every grid design gets its
/// critical speed and 10° flanging-wheel work ([`tradeoff`] per `--vary2` value, in parallel);
/// the stability boundary is the zero contour of `V_cr − target` (`V_cr` = the top of the scan
/// range when no crossing is found) and the curving boundary that of `limit − W`, interpolated
/// linearly between grid designs (in the logarithm of a log-spaced parameter; marching
/// squares), drawn in the plane of the two parameters.
fn regions(a: &TradeoffArgs, fam: &DesignFamily, v1: &Vary, v2: &Vary) -> Result<i32, CliError> {
    let target = a.target_mph * 0.44704;
    let rows: Vec<Result<Vec<railcurve::chapter4::TradeoffPoint>, String>> = v2
        .values
        .par_iter()
        .map(|&y| {
            let mut f = fam.clone();
            f.overrides.push(format!("{}={y:e}", v2.key));
            tradeoff(&f, &a.wheel, &v1.values).map_err(|e| e.to_string())
        })
        .collect();
    let mut grid = Vec::with_capacity(rows.len());
    for r in rows {
        grid.push(r.map_err(CliError::Msg)?);
    }
    let (n1, n2) = (v1.values.len(), v2.values.len());
    let v_top = railcurve::chapter4::V_RANGE.1;
    let mut stab = vec![vec![f64::NAN; n2]; n1];
    let mut curv = vec![vec![f64::NAN; n2]; n1];
    let mut csv = Csv::new(&[
        &format!("{}_si", v1.key),
        &format!("{}_si", v2.key),
        "critical_speed_mps",
        "work_10deg_n",
        "stable",
        "curves_well",
    ]);
    let labels = [
        "stable and curves well",
        "stable only",
        "curves well only",
        "neither",
    ];
    let mut classes: [Vec<(f64, f64)>; 4] = Default::default();
    for (j, row) in grid.iter().enumerate() {
        for (i, p) in row.iter().enumerate() {
            let w10 = p.work.get(2).copied().flatten();
            stab[i][j] = p.critical_speed.unwrap_or(v_top) - target;
            let stable = stab[i][j] >= 0.0;
            let curves = match (a.work_limit_n, w10) {
                (Some(l), Some(w)) => {
                    curv[i][j] = l - w;
                    w <= l
                }
                _ => false,
            };
            let c = match (stable, curves) {
                (true, true) => 0,
                (true, false) => 1,
                (false, true) => 2,
                (false, false) => 3,
            };
            classes[c].extend([(v1.values[i], v2.values[j]), (f64::NAN, f64::NAN)]);
            csv.push(vec![
                num(v1.values[i]),
                num(v2.values[j]),
                num(p.critical_speed.unwrap_or(f64::NAN)),
                num(w10.unwrap_or(f64::NAN)),
                stable.to_string(),
                if a.work_limit_n.is_some() {
                    curves.to_string()
                } else {
                    String::new()
                },
            ]);
        }
    }
    let axis = |v: &Vary| -> Vec<f64> {
        v.values
            .iter()
            .map(|&x| if v.log { x.ln() } else { x })
            .collect()
    };
    let back = |pts: Vec<(f64, f64)>| -> Vec<(f64, f64)> {
        pts.into_iter()
            .map(|(x, y)| {
                (
                    if v1.log { x.exp() } else { x },
                    if v2.log { y.exp() } else { y },
                )
            })
            .collect()
    };
    let (x1, x2) = (axis(v1), axis(v2));
    let mut series: Vec<Series> = classes
        .iter()
        .zip(labels)
        .filter(|(pts, _)| !pts.is_empty())
        .map(|(pts, l)| Series {
            label: l.into(),
            points: pts.clone(),
        })
        .collect();
    series.push(Series {
        label: format!("stability boundary (V_cr = {} mph)", a.target_mph),
        points: back(zero_contour(&x1, &x2, &stab)),
    });
    if let Some(l) = a.work_limit_n {
        series.push(Series {
            label: format!("curving boundary (W 10° = {l} N)"),
            points: back(zero_contour(&x1, &x2, &curv)),
        });
    }
    let plot = Plot {
        title: format!("{} ({}): design regions", a.model, a.wheel),
        x_label: format!("{} (SI)", v1.key),
        y_label: format!("{} (SI)", v2.key),
        log_x: v1.log,
        log_y: v2.log,
        series,
    };
    std::fs::create_dir_all(&a.out)?;
    let cp = a.out.join("regions.csv");
    write_atomic(&cp, csv.render().as_bytes())?;
    let rp = a.out.join("regions.svg");
    write_atomic(&rp, plot.to_svg().map_err(CliError::Msg)?.as_bytes())?;
    let html = index_html(
        "railcurve tradeoff: design regions",
        "Stability (linear critical speed on tangent track) and curving (work at the flanging wheel on the 10° curve at balance speed) over a grid of two parameters; boundaries interpolated linearly between grid designs (seed figs 2.18, 4.1, 4.2).",
        &[(rp, format!("Design regions over {} × {}.", v1.key, v2.key))],
        std::slice::from_ref(&cp),
    );
    write_atomic(&a.out.join("index.html"), html.as_bytes())?;
    let count = |c: usize| classes[c].len() / 2;
    println!(
        "{} designs: stable and curves well {}, stable only {}, curves well only {}, neither {} (stable: V_cr ≥ {} mph{})",
        n1 * n2,
        count(0),
        count(1),
        count(2),
        count(3),
        a.target_mph,
        a.work_limit_n
            .map(|l| format!("; curves well: W 10° ≤ {l} N"))
            .unwrap_or_default()
    );
    println!("→ {}", cp.display());
    Ok(0)
}
