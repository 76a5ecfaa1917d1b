//! Lateral rail irregularities: the lateral displacement of each rail head from its design
//! position as a function of distance along the track.
//!
//! # Quantities and signs
//!
//! `y_L(s)` and `y_R(s)` are the lateral offsets (m) of the left and right rail heads, both
//! positive to the **left** (track-frame `y`). They feed the wheel/rail contact block's
//! `rail_left_y` / `rail_right_y` inputs (see [`crate::contact::block`]), whose rates are
//! `ẏ = V dy/ds`. Derived quantities:
//!
//! ```text
//!     alignment        y_a = (y_L + y_R) / 2     (lateral displacement of the centreline)
//!     gauge widening   Δg  = y_L − y_R           (> 0: gauge wider than nominal)
//! ```
//!
//! # File format ([`IrregularityTable::parse`])
//!
//! Plain text, one point per line: distance `s` (m), left-rail offset (m), right-rail offset (m),
//! separated by whitespace and/or commas. `#` starts a comment that runs to the end of the line;
//! blank lines are ignored. Distances must be strictly increasing; at least two points are
//! needed. Between points the offsets are interpolated linearly, so the slopes `dy/ds` are
//! piecewise constant (the slope of the segment to the right of a node is used at the node, and
//! that of the last segment at the last point). Outside the table's range a query is an error.
//!
//! Every error names the 1-based line number and the column.

use super::error::finite;
use super::TrackError;
use std::path::Path;

/// Lateral offsets of both rail heads and their slopes at one position.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct RailOffsets {
    /// Left rail head lateral offset, m (positive left).
    pub left: f64,
    /// Right rail head lateral offset, m (positive left).
    pub right: f64,
    /// `dy_L/ds`, dimensionless.
    pub left_slope: f64,
    /// `dy_R/ds`, dimensionless.
    pub right_slope: f64,
}

impl RailOffsets {
    /// Alignment (centreline lateral displacement) `(y_L + y_R)/2`, m.
    pub fn alignment(&self) -> f64 {
        0.5 * (self.left + self.right)
    }
    /// Gauge widening `y_L − y_R`, m.
    pub fn gauge_widening(&self) -> f64 {
        self.left - self.right
    }
    /// Time rates `(ẏ_L, ẏ_R) = V (dy_L/ds, dy_R/ds)`, m/s, at speed `v` (m/s).
    pub fn rates(&self, v: f64) -> (f64, f64) {
        (v * self.left_slope, v * self.right_slope)
    }
}

/// A source of lateral rail irregularities.
pub trait RailIrregularity: Send + Sync {
    /// Rail offsets and slopes at distance `s` (m).
    fn rails(&self, s: f64) -> Result<RailOffsets, TrackError>;
}

/// An irregularity faded in with a raised-cosine window: zero for `s ≤ start`, the full
/// irregularity for `s ≥ start + length`, `w(s) = (1 − cos(π (s − start)/length))/2` between
/// (slopes include `w'`), so that a run starting on design track starts in equilibrium.
pub struct FadeIn<'a> {
    /// The irregularity.
    pub inner: &'a dyn RailIrregularity,
    /// Where the fade starts, m.
    pub start: f64,
    /// Fade length, m (> 0).
    pub length: f64,
}

impl RailIrregularity for FadeIn<'_> {
    fn rails(&self, s: f64) -> Result<RailOffsets, TrackError> {
        let u = (s - self.start) / self.length;
        if u >= 1.0 {
            return self.inner.rails(s);
        }
        if u <= 0.0 {
            return Ok(RailOffsets {
                left: 0.0,
                right: 0.0,
                left_slope: 0.0,
                right_slope: 0.0,
            });
        }
        let o = self.inner.rails(s)?;
        let pi = std::f64::consts::PI;
        let w = 0.5 * (1.0 - (pi * u).cos());
        let dw = 0.5 * pi / self.length * (pi * u).sin();
        Ok(RailOffsets {
            left: w * o.left,
            right: w * o.right,
            left_slope: w * o.left_slope + dw * o.left,
            right_slope: w * o.right_slope + dw * o.right,
        })
    }
}

/// Largest lateral rail offset an irregularity file may hold, m. Measured alignment and gauge
/// deviations are millimetres (FRA class 1 allows 5 in, 0.127 m, on a 62 ft chord); a larger
/// value is a unit mistake, not track.
pub const MAX_OFFSET_M: f64 = 0.2;

/// Why an irregularity file or table could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IrregularityFileError {
    /// The file could not be read.
    #[error("cannot read irregularity file `{path}`: {message}")]
    Io {
        /// File path.
        path: String,
        /// Operating-system message.
        message: String,
    },
    /// A line does not have three columns.
    #[error(
        "irregularity file line {line}: expected 3 columns (distance, left, right), found {found}"
    )]
    Columns {
        /// 1-based line number.
        line: usize,
        /// Number of columns found.
        found: usize,
    },
    /// A field is not a number.
    #[error("irregularity file line {line}, column `{column}`: `{text}` is not a number")]
    Number {
        /// 1-based line number.
        line: usize,
        /// Column name.
        column: &'static str,
        /// The offending text.
        text: String,
    },
    /// A rail offset beyond [`MAX_OFFSET_M`]: not an irregularity (most often millimetres
    /// written where metres are expected).
    #[error(
        "irregularity file line {line}, column `{column}`: {value} m is beyond ±{MAX_OFFSET_M} m; \
         the offsets are in metres (a measured alignment deviation is a few millimetres: \
         divide millimetres by 1000)"
    )]
    TooLarge {
        /// 1-based line number.
        line: usize,
        /// Column name.
        column: &'static str,
        /// The offending value, m.
        value: f64,
    },
    /// A field is NaN or infinite.
    #[error("irregularity file line {line}, column `{column}`: value {value} is not finite")]
    NotFinite {
        /// 1-based line number.
        line: usize,
        /// Column name.
        column: &'static str,
        /// The offending value.
        value: f64,
    },
    /// Distances do not increase strictly.
    #[error(
        "irregularity file line {line}: distance {s} m does not exceed the previous one ({previous} m); \
         distances must increase strictly"
    )]
    NotIncreasing {
        /// 1-based line number (or 1-based row for tables built from columns).
        line: usize,
        /// Offending distance, m.
        s: f64,
        /// Previous distance, m.
        previous: f64,
    },
    /// Fewer than two points.
    #[error("irregularity table has {found} points; at least 2 are needed")]
    TooFewPoints {
        /// Number of points.
        found: usize,
    },
    /// Column vectors of different lengths.
    #[error("irregularity columns differ in length: distance {s}, left {left}, right {right}")]
    ColumnLengths {
        /// Length of the distance column.
        s: usize,
        /// Length of the left column.
        left: usize,
        /// Length of the right column.
        right: usize,
    },
}

const COLUMNS: [&str; 3] = ["distance", "left", "right"];

/// Unvalidated serialised form of an [`IrregularityTable`].
#[derive(serde::Deserialize)]
struct Columns {
    s: Vec<f64>,
    left: Vec<f64>,
    right: Vec<f64>,
}

impl TryFrom<Columns> for IrregularityTable {
    type Error = IrregularityFileError;
    fn try_from(c: Columns) -> Result<Self, IrregularityFileError> {
        IrregularityTable::from_columns(c.s, c.left, c.right)
    }
}

/// Rail offsets tabulated against distance, linearly interpolated.
///
/// Serialises as its three columns `{"s": […], "left": […], "right": […]}` and is validated
/// again when deserialised.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "Columns")]
pub struct IrregularityTable {
    s: Vec<f64>,
    left: Vec<f64>,
    right: Vec<f64>,
}

impl IrregularityTable {
    /// Parse the three-column text format described in the module docs.
    pub fn parse(text: &str) -> Result<Self, IrregularityFileError> {
        let (mut s, mut left, mut right) = (Vec::new(), Vec::new(), Vec::new());
        for (i, raw) in text.lines().enumerate() {
            let line = i + 1;
            let body = raw.split('#').next().unwrap_or("");
            let fields: Vec<&str> = body
                .split(|c: char| c == ',' || c.is_whitespace())
                .filter(|f| !f.is_empty())
                .collect();
            if fields.is_empty() {
                continue;
            }
            if fields.len() != 3 {
                return Err(IrregularityFileError::Columns {
                    line,
                    found: fields.len(),
                });
            }
            let mut v = [0.0; 3];
            for (k, (field, column)) in fields.iter().zip(COLUMNS).enumerate() {
                let x: f64 = field.parse().map_err(|_| IrregularityFileError::Number {
                    line,
                    column,
                    text: (*field).to_string(),
                })?;
                if !x.is_finite() {
                    return Err(IrregularityFileError::NotFinite {
                        line,
                        column,
                        value: x,
                    });
                }
                if k > 0 && x.abs() > MAX_OFFSET_M {
                    return Err(IrregularityFileError::TooLarge {
                        line,
                        column,
                        value: x,
                    });
                }
                v[k] = x;
            }
            if let Some(&previous) = s.last() {
                if v[0] <= previous {
                    return Err(IrregularityFileError::NotIncreasing {
                        line,
                        s: v[0],
                        previous,
                    });
                }
            }
            s.push(v[0]);
            left.push(v[1]);
            right.push(v[2]);
        }
        if s.len() < 2 {
            return Err(IrregularityFileError::TooFewPoints { found: s.len() });
        }
        Ok(Self { s, left, right })
    }

    /// Read and parse a file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self, IrregularityFileError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| IrregularityFileError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::parse(&text)
    }

    /// Build a table from columns (distances strictly increasing, m; offsets, m). Row numbers in
    /// errors are 1-based.
    pub fn from_columns(
        s: Vec<f64>,
        left: Vec<f64>,
        right: Vec<f64>,
    ) -> Result<Self, IrregularityFileError> {
        if s.len() != left.len() || s.len() != right.len() {
            return Err(IrregularityFileError::ColumnLengths {
                s: s.len(),
                left: left.len(),
                right: right.len(),
            });
        }
        if s.len() < 2 {
            return Err(IrregularityFileError::TooFewPoints { found: s.len() });
        }
        for i in 0..s.len() {
            for (column, value) in COLUMNS.into_iter().zip([s[i], left[i], right[i]]) {
                if !value.is_finite() {
                    return Err(IrregularityFileError::NotFinite {
                        line: i + 1,
                        column,
                        value,
                    });
                }
                if column != COLUMNS[0] && value.abs() > MAX_OFFSET_M {
                    return Err(IrregularityFileError::TooLarge {
                        line: i + 1,
                        column,
                        value,
                    });
                }
            }
            if i > 0 && s[i] <= s[i - 1] {
                return Err(IrregularityFileError::NotIncreasing {
                    line: i + 1,
                    s: s[i],
                    previous: s[i - 1],
                });
            }
        }
        Ok(Self { s, left, right })
    }

    /// Sample another irregularity source every `step` m over `[start, end]` into a table.
    pub fn sample(
        source: &dyn RailIrregularity,
        start: f64,
        end: f64,
        step: f64,
    ) -> Result<Self, TrackError> {
        let start = finite("sample start (m)", start)?;
        let end = finite("sample end (m)", end)?;
        let step = super::error::positive("sample step (m)", step)?;
        if end <= start {
            return Err(TrackError::InvalidArgument {
                what: "sample end (m)",
                value: end,
                reason: "must exceed the sample start",
            });
        }
        let n_f = ((end - start) / step).ceil();
        if n_f > 1.0e8 {
            return Err(TrackError::InvalidArgument {
                what: "sample step (m)",
                value: step,
                reason: "gives more than 1e8 samples",
            });
        }
        // `n_f` is a positive integer-valued float below 1e8, so the cast is exact.
        let n = n_f as usize;
        let (mut s, mut left, mut right) = (Vec::new(), Vec::new(), Vec::new());
        let mut push = |si: f64| -> Result<(), TrackError> {
            let r = source.rails(si)?;
            s.push(si);
            left.push(r.left);
            right.push(r.right);
            Ok(())
        };
        for i in 0..n {
            let si = start + i as f64 * step;
            // Keep the last interior point clear of the end point, which is always included.
            if si < end - 1e-6 * step {
                push(si)?;
            }
        }
        push(end)?;
        Ok(Self::from_columns(s, left, right)?)
    }

    /// Distance range `(first, last)` covered by the table, m.
    pub fn range(&self) -> (f64, f64) {
        (self.s[0], self.s[self.s.len() - 1])
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.s.len()
    }

    /// `false`: a table always has at least two points.
    pub fn is_empty(&self) -> bool {
        self.s.is_empty()
    }
}

impl RailIrregularity for IrregularityTable {
    fn rails(&self, s: f64) -> Result<RailOffsets, TrackError> {
        let (first, last) = self.range();
        if !s.is_finite() || s < first || s > last {
            return Err(TrackError::OutOfRange {
                what: "irregularity position",
                s,
                start: first,
                end: last,
            });
        }
        let n = self.s.len();
        let i = self
            .s
            .partition_point(|&x| x <= s)
            .saturating_sub(1)
            .min(n - 2);
        let ds = self.s[i + 1] - self.s[i];
        let t = (s - self.s[i]) / ds;
        let lerp = |v: &[f64]| v[i] + t * (v[i + 1] - v[i]);
        Ok(RailOffsets {
            left: lerp(&self.left),
            right: lerp(&self.right),
            left_slope: (self.left[i + 1] - self.left[i]) / ds,
            right_slope: (self.right[i + 1] - self.right[i]) / ds,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const EXAMPLE: &str = include_str!("data/lateral_kink_example.txt");

    /// The example file (a 20 m cusp, peak offsets 5 mm left rail / 3 mm right rail at
    /// s = 110 m) interpolates linearly: at s = 107.5 m the offsets are 3.75 mm and 2.25 mm,
    /// alignment 3.0 mm, gauge widening 1.5 mm, slopes 0.5e-3 and 0.3e-3 (exact by construction of
    /// the file; tolerance 1e-15 m).
    #[test]
    fn example_file_interpolates_linearly() {
        let t = IrregularityTable::parse(EXAMPLE).unwrap();
        assert_eq!(t.len(), 7);
        assert_eq!(t.range(), (0.0, 200.0));
        let r = t.rails(107.5).unwrap();
        assert!((r.left - 0.00375).abs() < 1e-15 && (r.right - 0.00225).abs() < 1e-15);
        assert!((r.alignment() - 0.003).abs() < 1e-15);
        assert!((r.gauge_widening() - 0.0015).abs() < 1e-15);
        assert!((r.left_slope - 0.0005).abs() < 1e-15 && (r.right_slope - 0.0003).abs() < 1e-15);
        let (ld, rd) = r.rates(20.0);
        assert!((ld - 0.01).abs() < 1e-15 && (rd - 0.006).abs() < 1e-15);
        // At a node the slope of the following segment applies; the end node uses the last one.
        let node = t.rails(110.0).unwrap();
        assert!((node.left - 0.005).abs() < 1e-15 && (node.left_slope + 0.0005).abs() < 1e-15);
        assert_eq!(t.rails(200.0).unwrap().left_slope, 0.0);
        assert!(matches!(t.rails(200.1), Err(TrackError::OutOfRange { .. })));
    }

    /// Tables round-trip through serde and are re-validated on loading.
    #[test]
    fn table_serde_round_trip_revalidates() {
        let t = IrregularityTable::parse(EXAMPLE).unwrap();
        let back: IrregularityTable =
            serde_json::from_str(&serde_json::to_string(&t).unwrap()).unwrap();
        assert_eq!(back, t);
        let bad = r#"{"s": [0.0, 0.0], "left": [0.0, 0.0], "right": [0.0, 0.0]}"#;
        assert!(serde_json::from_str::<IrregularityTable>(bad).is_err());
    }

    /// Sampling a source into a table reproduces it at the nodes and ends exactly at `end`.
    #[test]
    fn sampling_reproduces_the_source_at_nodes() {
        let t = IrregularityTable::parse(EXAMPLE).unwrap();
        let s = IrregularityTable::sample(&t, 100.0, 120.0, 0.3).unwrap();
        assert_eq!(s.range(), (100.0, 120.0));
        for x in [100.0, 100.3, 109.9, 120.0] {
            assert!((s.rails(x).unwrap().left - t.rails(x).unwrap().left).abs() < 1e-15);
        }
        assert!(matches!(
            IrregularityTable::sample(&t, 100.0, 90.0, 0.3),
            Err(TrackError::InvalidArgument {
                what: "sample end (m)",
                ..
            })
        ));
    }

    /// Each malformed line is reported with its 1-based line number and column.
    #[test]
    fn file_errors_carry_line_numbers() {
        use IrregularityFileError as E;
        assert_eq!(
            IrregularityTable::parse("# c\n0 0 0\n1 0\n"),
            Err(E::Columns { line: 3, found: 2 })
        );
        assert_eq!(
            IrregularityTable::parse("0 0 0\n1 0 x1\n"),
            Err(E::Number {
                line: 2,
                column: "right",
                text: "x1".into()
            })
        );
        assert_eq!(
            IrregularityTable::parse("0 0 0\n\n1 inf 0\n"),
            Err(E::NotFinite {
                line: 3,
                column: "left",
                value: f64::INFINITY
            })
        );
        assert_eq!(
            IrregularityTable::parse("0 0 0\n2 0 0 # ok\n2 0 0\n"),
            Err(E::NotIncreasing {
                line: 3,
                s: 2.0,
                previous: 2.0
            })
        );
        assert_eq!(
            IrregularityTable::parse("# only\n5 0 0\n"),
            Err(E::TooFewPoints { found: 1 })
        );
        assert!(matches!(
            IrregularityTable::from_file("/nonexistent/railcurve/irregularity.txt"),
            Err(E::Io { .. })
        ));
        assert_eq!(
            IrregularityTable::from_columns(vec![0.0, 1.0], vec![0.0], vec![0.0, 0.0]),
            Err(E::ColumnLengths {
                s: 2,
                left: 1,
                right: 2
            })
        );
    }

    /// The faded irregularity is zero before the window, the irregularity after it, and its
    /// slope is the derivative of its offset (central difference, 1e-7 relative).
    #[test]
    fn fade_in_is_smooth_and_consistent() {
        struct Sine;
        impl RailIrregularity for Sine {
            fn rails(&self, s: f64) -> Result<RailOffsets, TrackError> {
                Ok(RailOffsets {
                    left: 0.01 * s.sin(),
                    right: -0.02 * s.cos(),
                    left_slope: 0.01 * s.cos(),
                    right_slope: 0.02 * s.sin(),
                })
            }
        }
        let f = FadeIn {
            inner: &Sine,
            start: 2.0,
            length: 10.0,
        };
        assert_eq!(f.rails(1.0).unwrap().left, 0.0);
        assert_eq!(f.rails(12.5).unwrap(), Sine.rails(12.5).unwrap());
        for s in [2.5, 5.0, 7.0, 11.9] {
            let h = 1e-5;
            let d = (f.rails(s + h).unwrap().left - f.rails(s - h).unwrap().left) / (2.0 * h);
            let d2 = (f.rails(s + h).unwrap().right - f.rails(s - h).unwrap().right) / (2.0 * h);
            let o = f.rails(s).unwrap();
            assert!((d - o.left_slope).abs() < 1e-7 * 0.01, "{s}");
            assert!((d2 - o.right_slope).abs() < 1e-7 * 0.02, "{s}");
        }
    }
}
