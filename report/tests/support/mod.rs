//! A strict check of a report folder's `index.html`, without a browser.
//!
//! The index pages are polyglot markup (HTML5 that is well-formed XML, `railcurve_report::html`),
//! so they are read with quick-xml, a strict XML parser: every element closed and properly
//! nested (end names checked), attribute values quoted and unique, every entity one of XML's
//! (a bare `&` or an HTML-only entity such as `&nbsp;` is an error). On top of XML's rules the
//! check enforces what makes the page read the same in an HTML parser: one `<html>` root after
//! the doctype, self-closing syntax only on HTML's void elements (a `<div/>` would stay open in a
//! browser) and void elements never written with content. Every local `src`/`href` must name a
//! file inside the report folder, and every linked SVG must be well-formed XML too.

#![allow(dead_code)] // Each test binary uses part of it.

use quick_xml::events::Event;
use quick_xml::Reader;
use std::path::{Component, Path, PathBuf};

/// HTML's void elements: the only ones that may (and must) be written `<x …/>`.
const VOID: [&str; 13] = [
    "area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source", "track",
    "wbr",
];

/// A table of the page: its rows (header first), each a list of cell texts.
#[derive(Debug, Default, Clone)]
pub struct Table {
    /// Header cells (`<th>` of the `<thead>`).
    pub header: Vec<String>,
    /// Body rows.
    pub rows: Vec<Vec<String>>,
    /// The `class` of each body cell, row by row.
    pub classes: Vec<Vec<String>>,
}

/// What a well-formed page holds.
#[derive(Debug, Default)]
pub struct Page {
    /// Every `src` and `href`, as written (unescaped).
    pub links: Vec<String>,
    /// The text content (unescaped), outside `<style>`.
    pub text: String,
    /// The tables, in order.
    pub tables: Vec<Table>,
    /// Element names in document order.
    pub elements: Vec<String>,
}

/// Parse `html` strictly. Errors name the byte offset and what is wrong.
pub fn parse(html: &str) -> Result<Page, String> {
    let mut reader = Reader::from_str(html);
    let cfg = reader.config_mut();
    cfg.check_end_names = true;
    cfg.check_comments = true;
    cfg.expand_empty_elements = false;
    let mut page = Page::default();
    let mut stack: Vec<String> = Vec::new();
    let mut seen_doctype = false;
    let mut roots = 0;
    // The table being read, and the cell text being collected.
    let mut tables: Vec<Table> = Vec::new();
    let mut cell: Option<(String, String)> = None;
    let mut in_head_row = false;
    loop {
        let pos = reader.buffer_position();
        let ev = reader
            .read_event()
            .map_err(|e| format!("at byte {pos}: {e}"))?;
        match ev {
            Event::DocType(d) => {
                let d = String::from_utf8_lossy(&d).trim().to_ascii_lowercase();
                if d != "html" || seen_doctype || !page.elements.is_empty() {
                    return Err(format!(
                        "at byte {pos}: doctype `{d}` misplaced or not html"
                    ));
                }
                seen_doctype = true;
            }
            Event::Decl(_) | Event::PI(_) => {
                return Err(format!(
                    "at byte {pos}: XML declaration or processing instruction"
                ))
            }
            Event::Start(ref e) | Event::Empty(ref e) => {
                let empty = matches!(ev, Event::Empty(_));
                let name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
                if empty != VOID.contains(&name.as_str()) {
                    return Err(format!(
                        "at byte {pos}: <{name}> {}",
                        if empty {
                            "is not a void element but is self-closed"
                        } else {
                            "is a void element but is not self-closed"
                        }
                    ));
                }
                if stack.is_empty() {
                    roots += 1;
                    if name != "html" || roots > 1 || !seen_doctype {
                        return Err(format!(
                            "at byte {pos}: root <{name}> (one <html> after the doctype expected)"
                        ));
                    }
                }
                let mut class = String::new();
                for a in e.attributes() {
                    let a = a.map_err(|e| format!("at byte {pos}: <{name}> attribute: {e}"))?;
                    let key = String::from_utf8_lossy(a.key.as_ref()).into_owned();
                    let value = a
                        .unescape_value()
                        .map_err(|e| format!("at byte {pos}: <{name} {key}>: {e}"))?
                        .into_owned();
                    if key == "src" || key == "href" {
                        page.links.push(value.clone());
                    }
                    if key == "class" {
                        class = value;
                    }
                }
                page.elements.push(name.clone());
                match name.as_str() {
                    "table" => tables.push(Table::default()),
                    "thead" => in_head_row = true,
                    "tbody" => in_head_row = false,
                    "tr" if !in_head_row => {
                        if let Some(t) = tables.last_mut() {
                            t.rows.push(Vec::new());
                            t.classes.push(Vec::new());
                        }
                    }
                    "td" | "th" => cell = Some((String::new(), class)),
                    _ => {}
                }
                if !empty {
                    stack.push(name);
                }
            }
            Event::End(e) => {
                let name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
                match stack.pop() {
                    Some(open) if open == name => {}
                    other => {
                        return Err(format!("at byte {pos}: </{name}> closes {other:?}"));
                    }
                }
                match name.as_str() {
                    "td" | "th" => {
                        let (text, class) = cell.take().unwrap_or_default();
                        let text = text.trim().to_string();
                        if let Some(t) = tables.last_mut() {
                            if name == "th" && in_head_row {
                                t.header.push(text);
                            } else if let Some(r) = t.rows.last_mut() {
                                r.push(text);
                                t.classes.last_mut().unwrap().push(class);
                            }
                        }
                    }
                    "table" => page.tables.extend(tables.pop()),
                    _ => {}
                }
            }
            Event::Text(t) => {
                let text = t
                    .unescape()
                    .map_err(|e| format!("at byte {pos}: text: {e}"))?;
                if stack.last().map(String::as_str) != Some("style") {
                    page.text.push_str(&text);
                    if let Some((c, _)) = cell.as_mut() {
                        c.push_str(&text);
                    }
                }
            }
            Event::CData(_) => return Err(format!("at byte {pos}: CDATA is not HTML")),
            Event::Comment(_) => {}
            Event::Eof => break,
        }
    }
    if !stack.is_empty() {
        return Err(format!("unclosed at the end: {stack:?}"));
    }
    if roots != 1 {
        return Err("no <html> root".into());
    }
    Ok(page)
}

/// Check that `xml` (a linked SVG) is well-formed: elements closed and nested, attributes quoted,
/// entities known, one root element.
pub fn check_xml(xml: &str) -> Result<(), String> {
    let mut reader = Reader::from_str(xml);
    reader.config_mut().check_end_names = true;
    let (mut depth, mut roots) = (0usize, 0usize);
    loop {
        let pos = reader.buffer_position();
        let ev = reader
            .read_event()
            .map_err(|e| format!("at byte {pos}: {e}"))?;
        match ev {
            Event::Start(ref e) | Event::Empty(ref e) => {
                if depth == 0 {
                    roots += 1;
                }
                for a in e.attributes() {
                    let a = a.map_err(|e| format!("at byte {pos}: attribute: {e}"))?;
                    a.unescape_value()
                        .map_err(|e| format!("at byte {pos}: attribute value: {e}"))?;
                }
                if matches!(ev, Event::Start(_)) {
                    depth += 1;
                }
            }
            Event::End(_) => depth -= 1,
            Event::Text(t) => {
                t.unescape()
                    .map_err(|e| format!("at byte {pos}: text: {e}"))?;
            }
            Event::Eof => break,
            _ => {}
        }
    }
    match (depth, roots) {
        (0, 1) => Ok(()),
        _ => Err(format!("{depth} element(s) left open, {roots} root(s)")),
    }
}

/// Percent-decode a relative URL's path.
fn percent_decode(s: &str) -> Result<String, String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = s
                .get(i + 1..i + 3)
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .ok_or_else(|| format!("bad percent escape in `{s}`"))?;
            out.push(hex);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).map_err(|e| format!("`{s}`: {e}"))
}

/// Check `dir/index.html`: well-formed, every local link a file inside `dir`. Returns the page
/// and the files it links (relative to `dir`).
pub fn check_report(dir: &Path) -> Result<(Page, Vec<PathBuf>), String> {
    let index = dir.join("index.html");
    let html = std::fs::read_to_string(&index).map_err(|e| format!("{}: {e}", index.display()))?;
    let page = parse(&html).map_err(|e| format!("{}: {e}", index.display()))?;
    let mut files = Vec::new();
    for l in &page.links {
        if l.starts_with('#') || l.contains("://") || l.starts_with("mailto:") {
            continue;
        }
        let path = PathBuf::from(percent_decode(l.split(['#', '?']).next().unwrap_or(""))?);
        if path.is_absolute()
            || path
                .components()
                .any(|c| !matches!(c, Component::Normal(_)))
        {
            return Err(format!("link `{l}` leaves the report folder"));
        }
        let file = dir.join(&path);
        if !file.is_file() {
            return Err(format!("link `{l}`: no file {}", file.display()));
        }
        if path.extension().is_some_and(|x| x == "svg") {
            let svg =
                std::fs::read_to_string(&file).map_err(|e| format!("{}: {e}", file.display()))?;
            check_xml(&svg).map_err(|e| format!("{}: {e}", file.display()))?;
        }
        files.push(path);
    }
    Ok((page, files))
}

/// The files of `dir` (not recursive) with extension `ext`.
pub fn files_with(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| PathBuf::from(e.file_name()))
        .filter(|p| p.extension().is_some_and(|x| x == ext))
        .collect();
    v.sort();
    v
}
