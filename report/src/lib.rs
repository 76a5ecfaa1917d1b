//! Report output: atomic file writes (temp file + rename, so nothing is half-written), CSV, SVG
//! line plots (plotters) and an HTML index.

use plotters::prelude::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Write `contents` to `path` atomically: into `path.tmp`, then rename.
pub fn write_atomic(path: &Path, contents: &[u8]) -> std::io::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let tmp = path.with_extension(format!(
        "{}.tmp",
        path.extension().and_then(|e| e.to_str()).unwrap_or("")
    ));
    std::fs::write(&tmp, contents)?;
    std::fs::rename(&tmp, path)
}

/// A CSV table under construction.
#[derive(Debug, Clone, Default)]
pub struct Csv {
    /// Header names (with units).
    pub header: Vec<String>,
    /// Rows.
    pub rows: Vec<Vec<String>>,
}

impl Csv {
    /// New table with a header.
    pub fn new(header: &[&str]) -> Self {
        Csv {
            header: header.iter().map(|s| s.to_string()).collect(),
            rows: Vec::new(),
        }
    }
    /// Append a row.
    pub fn push(&mut self, row: Vec<String>) {
        self.rows.push(row);
    }
    /// Render.
    pub fn render(&self) -> String {
        let mut s = self.header.join(",");
        s.push('\n');
        for r in &self.rows {
            s.push_str(&r.join(","));
            s.push('\n');
        }
        s
    }
}

/// Format a number for CSV (empty for non-finite, which marks a non-converged point).
pub fn num(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.6e}")
    } else {
        String::new()
    }
}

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
    pub fn to_svg(&self) -> Result<String, String> {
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

/// The zero contour of a field sampled on a rectangular grid (marching squares): `f[i][j]` is
/// the value at `(xs[i], ys[j])`. Along every cell edge whose end values have opposite signs
/// the crossing is interpolated linearly; each cell contributes one segment (two for a saddle,
/// paired by the sign of the cell-centre mean). Cells with a non-finite corner are skipped.
/// Returns the segments as a point list with a NaN pair after each segment, the format in which
/// [`Series`] draws separate lines. Exact for fields linear in `(x, y)`.
pub fn zero_contour(xs: &[f64], ys: &[f64], f: &[Vec<f64>]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let cross = |(xa, ya, fa): (f64, f64, f64), (xb, yb, fb): (f64, f64, f64)| {
        let t = fa / (fa - fb);
        (xa + t * (xb - xa), ya + t * (yb - ya))
    };
    for i in 0..xs.len().saturating_sub(1) {
        for j in 0..ys.len().saturating_sub(1) {
            // Corners counter-clockwise from (i, j).
            let c = [
                (xs[i], ys[j], f[i][j]),
                (xs[i + 1], ys[j], f[i + 1][j]),
                (xs[i + 1], ys[j + 1], f[i + 1][j + 1]),
                (xs[i], ys[j + 1], f[i][j + 1]),
            ];
            if c.iter().any(|p| !p.2.is_finite()) {
                continue;
            }
            let pos = |p: &(f64, f64, f64)| p.2 > 0.0;
            // Crossings on the edges (k, k+1), in order around the cell.
            let pts: Vec<(f64, f64)> = (0..4)
                .filter(|&k| pos(&c[k]) != pos(&c[(k + 1) % 4]))
                .map(|k| cross(c[k], c[(k + 1) % 4]))
                .collect();
            let mut push = |a: (f64, f64), b: (f64, f64)| {
                out.extend([a, b, (f64::NAN, f64::NAN)]);
            };
            match pts.len() {
                2 => push(pts[0], pts[1]),
                4 => {
                    // Saddle: edges 0-1-2-3 all crossed. If the centre has the sign of corner 0,
                    // the segments cut off corners 1 and 3, else corners 0 and 2.
                    let centre = c.iter().map(|p| p.2).sum::<f64>() / 4.0;
                    if (centre > 0.0) == pos(&c[0]) {
                        push(pts[0], pts[1]);
                        push(pts[2], pts[3]);
                    } else {
                        push(pts[3], pts[0]);
                        push(pts[1], pts[2]);
                    }
                }
                _ => {}
            }
        }
    }
    out
}

/// An HTML index showing the plots with their captions.
pub fn index_html(
    title: &str,
    intro: &str,
    figures: &[(PathBuf, String)],
    tables: &[PathBuf],
) -> String {
    let mut s = String::new();
    let _ = write!(s, "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{title}</title>\n<style>body{{font-family:sans-serif;max-width:1000px;margin:2em auto}} figure{{margin:2em 0}} figcaption{{color:#333}}</style></head><body>\n<h1>{title}</h1>\n<p>{intro}</p>\n");
    for (p, cap) in figures {
        let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
        let _ = writeln!(
            s,
            "<figure><img src=\"{name}\" alt=\"{cap}\"><figcaption>{cap}</figcaption></figure>"
        );
    }
    if !tables.is_empty() {
        s.push_str("<h2>Data</h2><ul>\n");
        for t in tables {
            let name = t.file_name().and_then(|n| n.to_str()).unwrap_or("");
            let _ = writeln!(s, "<li><a href=\"{name}\">{name}</a></li>");
        }
        s.push_str("</ul>\n<p><a href=\"summary.md\">summary.md</a></p>\n");
    }
    s.push_str("</body></html>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::zero_contour;

    fn grid(n: usize, a: f64, b: f64) -> Vec<f64> {
        (0..n)
            .map(|k| a + (b - a) * k as f64 / (n - 1) as f64)
            .collect()
    }

    /// Linear interpolation along edges is exact for a linear field: every contour point of
    /// `f = x + 2y − 1` lies on the line to 1e-12, and the segments chain across the grid.
    #[test]
    fn contour_of_a_linear_field_is_exact() {
        let (xs, ys) = (grid(9, -1.0, 1.0), grid(7, -1.0, 1.0));
        let f: Vec<Vec<f64>> = xs
            .iter()
            .map(|x| ys.iter().map(|y| x + 2.0 * y - 1.0).collect())
            .collect();
        let pts = zero_contour(&xs, &ys, &f);
        let finite: Vec<_> = pts.iter().filter(|p| p.0.is_finite()).collect();
        assert!(finite.len() >= 2 * 8, "{} points", finite.len());
        for (x, y) in finite {
            assert!((x + 2.0 * y - 1.0).abs() < 1e-12, "({x}, {y})");
        }
    }

    /// A circle of radius 0.6 sampled with spacing h = 0.1: contour points lie within h² of it
    /// (second-order error of linear interpolation); a NaN corner removes its four cells.
    #[test]
    fn contour_of_a_circle_and_missing_values() {
        let (xs, ys) = (grid(21, -1.0, 1.0), grid(21, -1.0, 1.0));
        let mut f: Vec<Vec<f64>> = xs
            .iter()
            .map(|x| ys.iter().map(|y| x * x + y * y - 0.36).collect())
            .collect();
        let pts = zero_contour(&xs, &ys, &f);
        let n_full = pts.iter().filter(|p| p.0.is_finite()).count();
        for (x, y) in pts.iter().filter(|p| p.0.is_finite()) {
            assert!(((x * x + y * y).sqrt() - 0.6).abs() < 0.01, "({x}, {y})");
        }
        f[16][10] = f64::NAN; // (0.6, 0.0): on the circle
        let n_gap = zero_contour(&xs, &ys, &f)
            .iter()
            .filter(|p| p.0.is_finite())
            .count();
        assert!(n_gap < n_full && n_gap >= n_full - 8, "{n_gap} vs {n_full}");
    }
}
