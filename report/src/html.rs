//! HTML index pages of report folders.
//!
//! The page is *polyglot* markup: HTML5 that is also well-formed XML (every element closed, void
//! elements written `<img …/>`, attribute values double-quoted, text escaped with the five XML
//! entities only). Browsers read it as HTML; the tests read it with a strict XML parser, which
//! checks nesting, quoting and escaping far more thoroughly than a hand-written checker would.
//!
//! Order on the page: the title and introduction, the summary (its tables and the findings, when
//! the report has one), the figures (each SVG scaled to the page width, linked to itself at full
//! size), then the data files and sub-reports.

use crate::markdown;
use crate::summary::Summary;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Escape text for HTML (and XML) content and double-quoted attribute values.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            // Control characters other than tab and newline are not allowed in XML at all.
            c if c.is_control() && c != '\n' && c != '\t' => out.push('\u{fffd}'),
            c => out.push(c),
        }
    }
    out
}

/// A relative link to a file of the report folder: each path segment percent-encoded (RFC 3986:
/// unreserved characters kept), then escaped for the attribute, so that a file name with spaces,
/// `#`, `?`, `&` or quotes still names its file.
pub fn href(relative: &Path) -> String {
    let mut out = String::new();
    for (k, seg) in relative.components().enumerate() {
        if k > 0 {
            out.push('/');
        }
        for b in seg.as_os_str().to_string_lossy().bytes() {
            if b.is_ascii_alphanumeric() || b"-._~".contains(&b) {
                out.push(b as char);
            } else {
                let _ = write!(out, "%{b:02X}");
            }
        }
    }
    escape(&out)
}

/// The style sheet: the page at a readable measure, figures at its full width, tables with
/// right-aligned numbers, missing results in italics, verdicts coloured (and written out, so
/// colour is never the only cue).
const STYLE: &str = "body{font-family:sans-serif;font-size:16px;line-height:1.4;max-width:1100px;margin:1.5em auto;padding:0 1em;color:#111}\
h1{font-size:1.7em}h2{margin-top:1.8em;border-bottom:1px solid #ccc}\
figure{margin:1.5em 0}figure img{display:block;width:100%;height:auto;border:1px solid #ddd}\
figcaption{color:#333;margin-top:.4em}\
div.table{overflow-x:auto;margin:1em 0}\
table{border-collapse:collapse;font-size:15px}\
th,td{border:1px solid #bbb;padding:.25em .6em;vertical-align:top;text-align:left}\
thead th{background:#eef1f5}\
td.n{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}\
td.nc{color:#8a1c1c;font-style:italic}\
td.verdict{font-weight:bold;white-space:nowrap}\
td.agrees{background:#e3f4e1}td.partly{background:#fdf3d7}td.disagrees{background:#f9dede}td.unknown{background:#eee}\
code{font-size:.92em;background:#f4f4f4;padding:0 .2em}\
pre{background:#f4f4f4;padding:.6em;overflow-x:auto;font-size:14px}pre code{padding:0}";

/// What an index page shows.
#[derive(Debug, Clone, Copy)]
pub struct Index<'a> {
    /// The report folder (links are relative to it).
    pub dir: &'a Path,
    /// Page title.
    pub title: &'a str,
    /// Introduction.
    pub intro: &'a str,
    /// The summary, shown on the page (and linked as `summary.md` when `summary_file` is set).
    pub summary: Option<&'a Summary>,
    /// The summary's file.
    pub summary_file: Option<&'a Path>,
    /// Figures and their captions.
    pub figures: &'a [(PathBuf, String)],
    /// Data tables (CSV).
    pub tables: &'a [PathBuf],
    /// Other linked files and sub-reports, with their labels.
    pub links: &'a [(PathBuf, String)],
}

impl Index<'_> {
    /// A path relative to the report folder (paths outside it are kept as given).
    fn rel<'p>(&self, p: &'p Path) -> &'p Path {
        p.strip_prefix(self.dir).unwrap_or(p)
    }

    /// The page.
    pub fn render(&self) -> String {
        let mut s = String::new();
        let title = escape(self.title);
        let _ = write!(
            s,
            "<!DOCTYPE html>\n<html xmlns=\"http://www.w3.org/1999/xhtml\" lang=\"en\"><head><meta charset=\"utf-8\"/><meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"/><title>{title}</title>\n<style>{STYLE}</style></head>\n<body>\n<h1>{title}</h1>\n<p>{}</p>\n",
            markdown::inline(self.intro)
        );
        if let Some(sum) = self.summary {
            s.push_str("<div class=\"summary\">\n");
            s.push_str(&sum.to_html());
            s.push_str("</div>\n");
        }
        if !self.figures.is_empty() {
            s.push_str("<h2>Figures</h2>\n");
            for (p, cap) in self.figures {
                // Captions may quote names in markdown code spans (`transit-baseline`).
                let link = href(self.rel(p));
                let alt = escape(&cap.replace('`', ""));
                let _ = writeln!(
                    s,
                    "<figure><a href=\"{link}\"><img src=\"{link}\" alt=\"{alt}\"/></a><figcaption>{}</figcaption></figure>",
                    markdown::inline(cap)
                );
            }
        }
        if !self.tables.is_empty() || self.summary_file.is_some() || !self.links.is_empty() {
            s.push_str("<h2>Data</h2>\n<ul>\n");
            for t in self.tables {
                let r = self.rel(t);
                let _ = writeln!(
                    s,
                    "<li><a href=\"{}\">{}</a></li>",
                    href(r),
                    escape(&r.display().to_string())
                );
            }
            if let Some(m) = self.summary_file {
                let r = self.rel(m);
                let _ = writeln!(
                    s,
                    "<li><a href=\"{}\">{}</a> (the summary above, as markdown)</li>",
                    href(r),
                    escape(&r.display().to_string())
                );
            }
            for (p, label) in self.links {
                let _ = writeln!(
                    s,
                    "<li><a href=\"{}\">{}</a></li>",
                    href(self.rel(p)),
                    escape(label)
                );
            }
            s.push_str("</ul>\n");
        }
        s.push_str("</body></html>\n");
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Everything that goes into the page is escaped, and links are percent-encoded per segment.
    #[test]
    fn text_and_links_are_escaped() {
        assert_eq!(escape("a<b>&\"c\"'"), "a&lt;b&gt;&amp;&quot;c&quot;&#39;");
        assert_eq!(
            href(Path::new("runs/a b&c/x#1.svg")),
            "runs/a%20b%26c/x%231.svg"
        );
        let dir = Path::new("/out");
        let figures = vec![(
            dir.join("w <1>.svg"),
            "caption with <b> & \"quotes\"".to_string(),
        )];
        let page = Index {
            dir,
            title: "model `<x>`",
            intro: "a & b",
            summary: None,
            summary_file: None,
            figures: &figures,
            tables: &[],
            links: &[],
        }
        .render();
        assert!(page.contains("<title>model `&lt;x&gt;`</title>"), "{page}");
        assert!(page.contains("<img src=\"w%20%3C1%3E.svg\" alt=\"caption with &lt;b&gt; &amp; &quot;quotes&quot;\"/>"), "{page}");
        assert!(!page.contains("<b>"), "{page}");
    }
}
