//! HTML index pages of report folders.

use std::fmt::Write as _;
use std::path::PathBuf;

/// Escape text for HTML content and attribute values.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// An HTML index showing the figures with their captions and linking the tables (and the
/// summary, when there is one).
pub fn index_html(
    title: &str,
    intro: &str,
    figures: &[(PathBuf, String)],
    tables: &[PathBuf],
    summary: Option<&str>,
) -> String {
    let name = |p: &PathBuf| escape(p.file_name().and_then(|n| n.to_str()).unwrap_or_default());
    let mut s = String::new();
    let (title, intro) = (escape(title), escape(intro));
    let _ = write!(s, "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{title}</title>\n<style>body{{font-family:sans-serif;max-width:1000px;margin:2em auto}} figure{{margin:2em 0}} figcaption{{color:#333}}</style></head><body>\n<h1>{title}</h1>\n<p>{intro}</p>\n");
    for (p, cap) in figures {
        let cap = escape(cap);
        let _ = writeln!(
            s,
            "<figure><img src=\"{}\" alt=\"{cap}\"><figcaption>{cap}</figcaption></figure>",
            name(p)
        );
    }
    if !tables.is_empty() || summary.is_some() {
        s.push_str("<h2>Data</h2><ul>\n");
        for t in tables {
            let n = name(t);
            let _ = writeln!(s, "<li><a href=\"{n}\">{n}</a></li>");
        }
        s.push_str("</ul>\n");
        if let Some(m) = summary {
            let m = escape(m);
            let _ = writeln!(s, "<p><a href=\"{m}\">{m}</a></p>");
        }
    }
    s.push_str("</body></html>\n");
    s
}
