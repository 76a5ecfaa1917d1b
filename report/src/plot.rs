//! SVG line plots (plotters). Non-finite points break a line (non-converged cases leave gaps,
//! never interpolated values); a series of points separated by NaNs is drawn as a scatter.

use crate::ReportError;
use plotters::prelude::*;

/// One plotted series.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Points (non-finite points are skipped: non-converged cases leave gaps).
    pub points: Vec<(f64, f64)>,
}

/// A line plot.
#[derive(Debug, Clone)]
pub struct Plot {
    /// Title.
    pub title: String,
    /// x-axis label with unit.
    pub x_label: String,
    /// y-axis label with unit.
    pub y_label: String,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
    /// Series.
    pub series: Vec<Series>,
}

/// Axis tick text: plain for moderate magnitudes, scientific for very large or small ones.
fn tick(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-2..1e5).contains(&a) {
        format!("{v:.1e}")
    } else if a >= 100.0 || v == v.round() {
        format!("{v:.0}")
    } else {
        format!("{v:.3}")
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string()
    }
}

const COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

impl Plot {
    /// Render to an SVG string.
    pub fn to_svg(&self) -> Result<String, ReportError> {
        self.render().map_err(|message| ReportError::Plot {
            title: self.title.clone(),
            message,
        })
    }

    fn render(&self) -> Result<String, String> {
        let mut out = String::new();
        {
            let root = SVGBackend::with_string(&mut out, (760, 480)).into_drawing_area();
            root.fill(&WHITE).map_err(|e| e.to_string())?;
            let pts: Vec<(f64, f64)> = self
                .series
                .iter()
                .flat_map(|s| s.points.iter().copied())
                .filter(|(x, y)| {
                    x.is_finite()
                        && y.is_finite()
                        && (!self.log_x || *x > 0.0)
                        && (!self.log_y || *y > 0.0)
                })
                .collect();
            let (mut x0, mut x1, mut y0, mut y1) = pts.iter().fold(
                (
                    f64::INFINITY,
                    f64::NEG_INFINITY,
                    f64::INFINITY,
                    f64::NEG_INFINITY,
                ),
                |(a, b, c, d), (x, y)| (a.min(*x), b.max(*x), c.min(*y), d.max(*y)),
            );
            if !x0.is_finite() {
                (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
            }
            if x1 <= x0 {
                x1 = x0 + 1.0;
            }
            if y1 <= y0 {
                y1 = y0 + 1.0;
            }
            let (y0, y1) = if self.log_y {
                (y0 / 1.2, y1 * 1.2)
            } else {
                let pad = 0.05 * (y1 - y0);
                (y0 - pad, y1 + pad)
            };
            let mut chart = ChartBuilder::on(&root);
            chart
                .caption(&self.title, ("sans-serif", 16))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(70);
            macro_rules! draw {
                ($c:expr) => {{
                    let mut c = $c;
                    c.configure_mesh()
                        .x_desc(self.x_label.as_str())
                        .y_desc(self.y_label.as_str())
                        .x_labels(7)
                        .y_labels(8)
                        .x_label_formatter(&|v| tick(*v))
                        .y_label_formatter(&|v| tick(*v))
                        .draw()
                        .map_err(|e| e.to_string())?;
                    for (k, s) in self.series.iter().enumerate() {
                        let col = COLORS[k % COLORS.len()];
                        // Non-finite points (non-converged cases) break the line: gaps, not
                        // interpolated values. A series of points separated by NaNs is a scatter.
                        let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
                        for &(x, y) in &s.points {
                            if x.is_finite() && y.is_finite() {
                                if let Some(r) = runs.last_mut() {
                                    r.push((x, y));
                                }
                            } else if runs.last().is_some_and(|r| !r.is_empty()) {
                                runs.push(Vec::new());
                            }
                        }
                        let mut labelled = false;
                        for run in runs.into_iter().filter(|r| !r.is_empty()) {
                            let drawn = c
                                .draw_series(LineSeries::new(run.clone(), col.stroke_width(2)))
                                .map_err(|e| e.to_string())?;
                            if !labelled {
                                drawn.label(s.label.as_str()).legend(move |(x, y)| {
                                    PathElement::new(vec![(x, y), (x + 18, y)], col.stroke_width(2))
                                });
                                labelled = true;
                            }
                            c.draw_series(
                                run.into_iter().map(|pt| Circle::new(pt, 3, col.filled())),
                            )
                            .map_err(|e| e.to_string())?;
                        }
                    }
                    c.configure_series_labels()
                        .background_style(WHITE.mix(0.85))
                        .border_style(BLACK)
                        .draw()
                        .map_err(|e| e.to_string())?;
                }};
            }
            if self.log_x && self.log_y {
                draw!(chart
                    .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
                    .map_err(|e| e.to_string())?);
            } else if self.log_y {
                draw!(chart
                    .build_cartesian_2d(x0..x1, (y0..y1).log_scale())
                    .map_err(|e| e.to_string())?);
            } else if self.log_x {
                draw!(chart
                    .build_cartesian_2d((x0..x1).log_scale(), y0..y1)
                    .map_err(|e| e.to_string())?);
            } else {
                draw!(chart
                    .build_cartesian_2d(x0..x1, y0..y1)
                    .map_err(|e| e.to_string())?);
            }
            root.present().map_err(|e| e.to_string())?;
        }
        Ok(out)
    }
}
