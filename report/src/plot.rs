//! SVG line plots (plotters). Non-finite points break a line (non-converged cases leave gaps,
//! never interpolated values); a series of points separated by NaNs is drawn as a scatter.
//!
//! The legend is drawn *below* the plot area, in rows that wrap at the figure's width, so that it
//! never covers data (a legend inside the axes covered the sharp-curve end of the baseline
//! study's curves). Text sizes are chosen for the index page, which scales the SVG to its width
//! (about 1,070 px at most): tick labels of [`TICK_PX`] in a [`WIDTH`]-wide figure stay at 14 px
//! or more down to a display width of about 750 px.

use crate::ReportError;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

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

/// plotters' font size is the line height, 1.24 em (plotters-svg writes `font-size` as the size
/// divided by 1.24): the sizes below are em sizes, given to plotters multiplied by this.
const LINE_HEIGHT_PER_EM: f64 = 1.24;

/// A plotters font size for text at least `px` high (em); whole numbers, because plotters
/// truncates the sizes of axis text to them.
fn font(px: u32) -> f64 {
    (px as f64 * LINE_HEIGHT_PER_EM).ceil()
}

/// Width of the figure, SVG user units (px at scale 1).
pub const WIDTH: u32 = 900;
/// Height of the plot (title, axes and plot area), without the legend below it.
pub const PLOT_HEIGHT: u32 = 540;
/// Tick-label size, px.
pub const TICK_PX: u32 = 17;
/// Axis-label size, px.
const AXIS_PX: u32 = 19;
/// Title size, px.
const TITLE_PX: u32 = 21;
/// Legend text size, px.
const LEGEND_PX: u32 = 17;
/// Height of one legend row, px.
const LEGEND_ROW: u32 = 28;
/// Length of a legend entry's line sample, px.
const LEGEND_SWATCH: i32 = 30;

/// An estimate of the width of `text` in the sans-serif font at `px` (0.55 em per character on
/// average; wide enough for the labels the reports use, which are mostly lower case).
fn text_width(text: &str, px: u32) -> i32 {
    (text.chars().count() as f64 * px as f64 * 0.55).ceil() as i32
}

/// Words of `text` in lines of at most `width` px at `px` (a word longer than a line stands alone).
fn wrap(text: &str, px: u32, width: i32) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in text.split_whitespace() {
        match lines.last_mut() {
            Some(l) if text_width(&format!("{l} {word}"), px) <= width => {
                l.push(' ');
                l.push_str(word);
            }
            _ => lines.push(word.to_string()),
        }
    }
    lines
}

/// Height of one title line, px.
const TITLE_LINE: u32 = TITLE_PX * 13 / 10;

/// Legend entries laid out in rows below the plot: the top-left corner of each entry (relative
/// to the legend area) and the number of rows.
fn legend_layout(labels: &[&str]) -> (Vec<(i32, i32)>, u32) {
    let (left, right, gap) = (70, WIDTH as i32 - 20, 28);
    let (mut x, mut row) = (left, 0);
    let mut at = Vec::with_capacity(labels.len());
    for l in labels {
        let w = LEGEND_SWATCH + 8 + text_width(l, LEGEND_PX);
        if x > left && x + w > right {
            x = left;
            row += 1;
        }
        at.push((x, row * LEGEND_ROW as i32));
        x += w + gap;
    }
    let rows = if labels.is_empty() { 0 } else { row as u32 + 1 };
    (at, rows)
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
        let labels: Vec<&str> = self
            .series
            .iter()
            .filter(|s| !s.label.is_empty())
            .map(|s| s.label.as_str())
            .collect();
        let (legend_at, legend_rows) = legend_layout(&labels);
        let legend_h = if legend_rows == 0 {
            0
        } else {
            legend_rows * LEGEND_ROW + 16
        };
        {
            let root = SVGBackend::with_string(&mut out, (WIDTH, PLOT_HEIGHT + legend_h))
                .into_drawing_area();
            root.fill(&WHITE).map_err(|e| e.to_string())?;
            let (root, legend) = root.split_vertically(PLOT_HEIGHT);
            // The title, wrapped onto as many lines as it needs (a long title would otherwise run
            // off both sides of the figure), centred above the chart.
            let title_lines = wrap(&self.title, TITLE_PX, WIDTH as i32 - 40);
            let (title_area, root) =
                root.split_vertically(title_lines.len() as u32 * TITLE_LINE + 12);
            let title_font = ("sans-serif", font(TITLE_PX))
                .into_font()
                .color(&BLACK)
                .pos(Pos::new(HPos::Center, VPos::Top));
            for (k, line) in title_lines.iter().enumerate() {
                title_area
                    .draw(&Text::new(
                        line.clone(),
                        (WIDTH as i32 / 2, 10 + (k as u32 * TITLE_LINE) as i32),
                        title_font.clone(),
                    ))
                    .map_err(|e| e.to_string())?;
            }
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
                .margin(14)
                .margin_top(4)
                .margin_right(28)
                .x_label_area_size(64)
                .y_label_area_size(96);
            macro_rules! draw {
                ($c:expr) => {{
                    let mut c = $c;
                    c.configure_mesh()
                        .x_desc(self.x_label.as_str())
                        .y_desc(self.y_label.as_str())
                        .x_labels(7)
                        .y_labels(7)
                        .label_style(("sans-serif", font(TICK_PX)))
                        .axis_desc_style(("sans-serif", font(AXIS_PX)))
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
                        for run in runs.into_iter().filter(|r| !r.is_empty()) {
                            c.draw_series(LineSeries::new(run.clone(), col.stroke_width(2)))
                                .map_err(|e| e.to_string())?;
                            c.draw_series(
                                run.into_iter().map(|pt| Circle::new(pt, 3, col.filled())),
                            )
                            .map_err(|e| e.to_string())?;
                        }
                    }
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
            // The legend, below the plot area: a line sample with its marker, then the label.
            let font = ("sans-serif", font(LEGEND_PX))
                .into_font()
                .color(&BLACK)
                .pos(Pos::new(HPos::Left, VPos::Center));
            let labelled = self
                .series
                .iter()
                .enumerate()
                .filter(|(_, s)| !s.label.is_empty());
            for ((k, s), &(x, y)) in labelled.zip(&legend_at) {
                let col = COLORS[k % COLORS.len()];
                let y = y + LEGEND_ROW as i32 / 2 + 4;
                legend
                    .draw(&PathElement::new(
                        vec![(x, y), (x + LEGEND_SWATCH, y)],
                        col.stroke_width(2),
                    ))
                    .map_err(|e| e.to_string())?;
                legend
                    .draw(&Circle::new((x + LEGEND_SWATCH / 2, y), 3, col.filled()))
                    .map_err(|e| e.to_string())?;
                legend
                    .draw(&Text::new(
                        s.label.clone(),
                        (x + LEGEND_SWATCH + 8, y),
                        font.clone(),
                    ))
                    .map_err(|e| e.to_string())?;
            }
            root.present().map_err(|e| e.to_string())?;
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plot(labels: &[&str]) -> Plot {
        Plot {
            title: "work vs curvature".into(),
            x_label: "curvature (deg)".into(),
            y_label: "work (N)".into(),
            log_x: false,
            log_y: false,
            series: labels
                .iter()
                .enumerate()
                .map(|(k, l)| Series {
                    label: l.to_string(),
                    points: vec![(2.5, 1.0 + k as f64), (20.0, 100.0 * (k + 1) as f64)],
                })
                .collect(),
        }
    }

    /// The `y` of every `<text>` element whose content is `label`.
    fn text_ys(svg: &str, label: &str) -> Vec<f64> {
        svg.split("<text")
            .skip(1)
            .filter(|t| {
                t.split_once('>')
                    .is_some_and(|(_, c)| c.trim_start().starts_with(label))
            })
            .filter_map(|t| {
                let y = t.split("y=\"").nth(1)?.split('"').next()?;
                y.parse().ok()
            })
            .collect()
    }

    /// Legend labels are drawn below the plot area (whose bottom is `PLOT_HEIGHT`), never over
    /// the data, and the figure grows by one legend row per wrapped row; without labels there is
    /// no legend area at all.
    #[test]
    fn legends_are_below_the_plot_area() {
        let svg = plot(&["conventional", "self-steered", "forced-steered"])
            .to_svg()
            .unwrap();
        for l in ["conventional", "self-steered", "forced-steered"] {
            let ys = text_ys(&svg, l);
            assert_eq!(ys.len(), 1, "{l}: {ys:?}");
            assert!(ys[0] > PLOT_HEIGHT as f64, "{l} at y = {}", ys[0]);
        }
        let one_row = PLOT_HEIGHT + LEGEND_ROW + 16;
        assert!(
            svg.contains(&format!("viewBox=\"0 0 {WIDTH} {one_row}\"")),
            "{svg:.300}"
        );
        // Twelve long labels wrap onto several rows.
        let long: Vec<String> = (0..12)
            .map(|k| format!("a rather long label {k}"))
            .collect();
        let refs: Vec<&str> = long.iter().map(String::as_str).collect();
        let (_, rows) = legend_layout(&refs);
        assert!(rows >= 3, "{rows}");
        let svg = plot(&refs).to_svg().unwrap();
        let h = PLOT_HEIGHT + rows * LEGEND_ROW + 16;
        assert!(
            svg.contains(&format!("viewBox=\"0 0 {WIDTH} {h}\"")),
            "{svg:.300}"
        );
        let svg = plot(&[""]).to_svg().unwrap();
        assert!(svg.contains(&format!("viewBox=\"0 0 {WIDTH} {PLOT_HEIGHT}\"")));
    }

    /// A title too long for one line is wrapped onto several, each within the figure's width,
    /// and every word of it is drawn.
    #[test]
    fn long_titles_wrap_within_the_figure() {
        let title = "Leading wheelset angle of attack vs curvature (seed figs 3.11, 3.30-3.31 family): new AAR 1:20 (two-point)";
        let lines = wrap(title, TITLE_PX, WIDTH as i32 - 40);
        assert!(lines.len() >= 2, "{lines:?}");
        assert!(lines
            .iter()
            .all(|l| text_width(l, TITLE_PX) <= WIDTH as i32 - 40));
        assert_eq!(lines.join(" "), title);
        let mut p = plot(&["a"]);
        p.title = title.into();
        let svg = p.to_svg().unwrap();
        for l in &lines {
            assert_eq!(text_ys(&svg, l).len(), 1, "{l}");
        }
    }

    /// No text of the figure is smaller than the tick labels' `TICK_PX` (the size the page's
    /// scaling is designed around), and the smallest (the tick labels) are within 1 px of it.
    #[test]
    fn text_is_at_least_the_readable_size() {
        let svg = plot(&["a"]).to_svg().unwrap();
        let sizes: Vec<f64> = svg
            .split("font-size=\"")
            .skip(1)
            .filter_map(|t| t.split('"').next()?.parse().ok())
            .collect();
        assert!(sizes.len() > 10, "{sizes:?}");
        assert!(
            sizes.iter().all(|&s| s >= TICK_PX as f64 - 1e-6),
            "{sizes:?}"
        );
        assert!(sizes.iter().any(|&s| s < TICK_PX as f64 + 1.0), "{sizes:?}");
    }
}
