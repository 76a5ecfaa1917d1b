//! Writers of the studies' typed reports: CSV tables, plots, `summary.md` (the findings, trend by
//! trend, with their evidence) and `index.html`.

pub mod baseline;
pub mod curve_entry;
pub mod parametric;
pub mod tradeoff;

use railcurve::studies::Finding;
use std::fmt::Write as _;

/// A finding as one numbered markdown item: `n. **claim** (seed): verdict — detail.`
pub fn finding_line(n: usize, f: &Finding) -> String {
    let mut s = format!("{n}. **{}** ({}): {}", f.claim, f.seed, f.verdict);
    if !f.detail.is_empty() {
        let _ = write!(s, " — {}", f.detail);
    }
    s.push('.');
    s
}

/// The findings as a numbered list.
pub fn findings(fs: &[Finding]) -> String {
    fs.iter()
        .enumerate()
        .map(|(i, f)| finding_line(i + 1, f) + "\n")
        .collect()
}
