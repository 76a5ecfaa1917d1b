//! A report's summary: its markdown, with the checked findings as structured data, written both
//! as `summary.md` and onto the report's `index.html`.
//!
//! The text of a summary is markdown ([`crate::markdown`] says which subset); its findings — the
//! seed's conclusions checked one by one — are kept as [`Finding`]s, so that `summary.md` lists
//! them as numbered lines ([`crate::studies::finding_line`]) and the HTML page shows them as a
//! table with the verdict, the seed's statement and railcurve's figures in columns of their own.

use crate::html::escape;
use crate::markdown;
use railcurve::studies::{Finding, Verdict};
use std::fmt::Write as _;

#[derive(Debug, Clone, PartialEq)]
enum Part {
    Markdown(String),
    Findings(Vec<Finding>),
}

/// A summary: markdown text and findings, in order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Summary {
    parts: Vec<Part>,
}

impl Summary {
    /// An empty summary.
    pub fn new() -> Self {
        Self::default()
    }

    /// Append markdown text.
    pub fn push_markdown(&mut self, md: impl Into<String>) -> &mut Self {
        self.parts.push(Part::Markdown(md.into()));
        self
    }

    /// Append the findings (a numbered list in markdown, a table in HTML).
    pub fn push_findings(&mut self, findings: &[Finding]) -> &mut Self {
        self.parts.push(Part::Findings(findings.to_vec()));
        self
    }

    /// The findings of the summary, in order.
    pub fn findings(&self) -> impl Iterator<Item = &Finding> {
        self.parts.iter().flat_map(|p| match p {
            Part::Findings(f) => f.as_slice(),
            Part::Markdown(_) => &[],
        })
    }

    /// `summary.md`.
    pub fn to_markdown(&self) -> String {
        self.parts
            .iter()
            .map(|p| match p {
                Part::Markdown(m) => m.clone(),
                Part::Findings(f) => crate::studies::findings(f),
            })
            .collect()
    }

    /// The summary as an HTML fragment for the index page.
    pub fn to_html(&self) -> String {
        let mut out = String::new();
        for (k, p) in self.parts.iter().enumerate() {
            match p {
                Part::Markdown(m) if k == 0 => out.push_str(&markdown::to_html(m)),
                // Only the summary's first part holds its title heading.
                Part::Markdown(m) => out.push_str(&markdown::part_to_html(m)),
                Part::Findings(f) => out.push_str(&findings_table(f)),
            }
        }
        out
    }
}

impl From<String> for Summary {
    fn from(md: String) -> Self {
        let mut s = Summary::new();
        s.push_markdown(md);
        s
    }
}

impl From<&str> for Summary {
    fn from(md: &str) -> Self {
        md.to_string().into()
    }
}

impl From<&String> for Summary {
    fn from(md: &String) -> Self {
        md.clone().into()
    }
}

/// The CSS class of a verdict's cell.
fn verdict_class(v: Verdict) -> &'static str {
    match v {
        Verdict::Agrees => "agrees",
        Verdict::MostlyAgrees | Verdict::PartlyAgrees => "partly",
        Verdict::DoesNotAgree => "disagrees",
        Verdict::NotEstablished => "unknown",
    }
}

/// The findings as a table: the seed's conclusion and where it states it, the verdict, how many
/// comparisons agree, and railcurve's figures.
pub fn findings_table(fs: &[Finding]) -> String {
    let mut s = String::from(
        "<div class=\"table\"><table class=\"findings\">\n<thead><tr><th scope=\"col\">#</th><th scope=\"col\">the seed's conclusion</th><th scope=\"col\">where the seed states it</th><th scope=\"col\">verdict</th><th scope=\"col\">comparisons agreeing</th><th scope=\"col\">railcurve's figures</th></tr></thead>\n<tbody>\n",
    );
    for (k, f) in fs.iter().enumerate() {
        let detail = if f.detail.is_empty() {
            "—".to_string()
        } else {
            markdown::inline(&f.detail)
        };
        let _ = writeln!(
            s,
            "<tr id=\"finding-{}\"><td class=\"n\">{}</td><td>{}</td><td>{}</td><td class=\"verdict {}\">{}</td><td class=\"n\">{} of {}</td><td>{detail}</td></tr>",
            escape(f.id),
            k + 1,
            markdown::inline(&f.claim),
            markdown::inline(&f.seed),
            verdict_class(f.verdict),
            escape(&f.verdict.to_string()),
            f.agree,
            f.of,
        );
    }
    s.push_str("</tbody></table></div>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn finding(verdict: Verdict, detail: &str) -> Finding {
        Finding {
            id: "softer_kpx",
            claim: "Softer **kpx** lowers the work".into(),
            seed: "seed §3.3".into(),
            verdict,
            agree: 1,
            of: 2,
            detail: detail.into(),
        }
    }

    /// The markdown lists the findings as the numbered lines of `finding_line`; the HTML shows
    /// them as table rows with the verdict in a classed cell, and no list.
    #[test]
    fn findings_are_a_list_in_markdown_and_a_table_in_html() {
        let f = [
            finding(Verdict::PartlyAgrees, "W = 12 N < 20 N <b>"),
            finding(Verdict::DoesNotAgree, ""),
        ];
        let mut s = Summary::new();
        s.push_markdown("# T\n\n## Findings\n\n")
            .push_findings(&f)
            .push_markdown("\n## After\n\ntext\n");
        let md = s.to_markdown();
        assert!(md.contains(&crate::studies::finding_line(1, &f[0])), "{md}");
        assert!(md.contains(&crate::studies::finding_line(2, &f[1])), "{md}");
        let h = s.to_html();
        assert!(!h.contains("<ol>"), "{h}");
        assert!(h.contains("<td class=\"verdict partly\">partly agrees</td><td class=\"n\">1 of 2</td><td>W = 12 N &lt; 20 N &lt;b&gt;</td>"), "{h}");
        assert!(
            h.contains("<td class=\"verdict disagrees\">does not agree</td>"),
            "{h}"
        );
        assert!(
            h.contains("Softer <strong>kpx</strong> lowers the work"),
            "{h}"
        );
        assert!(
            h.contains("<h2>Findings</h2>") && h.contains("<h2>After</h2>"),
            "{h}"
        );
        assert_eq!(s.findings().count(), 2);
    }
}
