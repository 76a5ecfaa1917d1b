//! Diagnostics: every error points at the user's token and says the fix.
//!
//! Stages push into a [`Diagnostics`] collector and keep going, so one run reports every problem;
//! a stage that finds errors leaves poisoned placeholders behind instead of cascading.

use proc_macro2::Span;
use std::fmt;

/// One error at a source location.
#[derive(Debug, Clone)]
pub struct Diagnostic {
    /// Where.
    pub span: Span,
    /// What is wrong and how to fix it.
    pub message: String,
}

/// An ordered collection of diagnostics.
#[derive(Debug, Default, Clone)]
pub struct Diagnostics {
    items: Vec<Diagnostic>,
}

impl Diagnostics {
    /// Record an error.
    pub fn error(&mut self, span: Span, message: impl Into<String>) {
        self.items.push(Diagnostic {
            span,
            message: message.into(),
        });
    }
    /// Record a `syn` parse error (which may carry several messages).
    pub fn syn(&mut self, e: syn::Error) {
        for e in e {
            self.items.push(Diagnostic {
                span: e.span(),
                message: e.to_string(),
            });
        }
    }
    /// `true` when nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }
    /// Number of diagnostics.
    pub fn len(&self) -> usize {
        self.items.len()
    }
    /// The diagnostics.
    pub fn iter(&self) -> impl Iterator<Item = &Diagnostic> {
        self.items.iter()
    }
    /// Convert to a single `syn::Error` (for `compile_error!`).
    pub fn to_syn_error(&self) -> Option<syn::Error> {
        let mut it = self.items.iter();
        let first = it.next()?;
        let mut e = syn::Error::new(first.span, &first.message);
        for d in it {
            e.combine(syn::Error::new(d.span, &d.message));
        }
        Some(e)
    }
    /// Render with `file:line:column:` prefixes (spans must come from `syn::parse_str` with
    /// proc-macro2's `span-locations`).
    pub fn render(&self, file: &str) -> String {
        self.render_files(file, &[])
    }
    /// [`Diagnostics::render`] for a model spread over several files: a span whose source
    /// (`Span::file()`) is listed in `files` is printed with that file's name, any other with
    /// `file`.
    pub fn render_files(&self, file: &str, files: &[(String, String)]) -> String {
        let mut s = String::new();
        for d in &self.items {
            let lc = d.span.start();
            let source = d.span.file();
            let shown = files
                .iter()
                .find(|(k, _)| *k == source)
                .map_or(file, |(_, v)| v.as_str());
            s.push_str(&format!(
                "{shown}:{}:{}: error: {}\n",
                lc.line,
                lc.column + 1,
                d.message
            ));
        }
        s
    }
}

/// Errors returned by the compiler's entry points.
#[derive(Debug, Clone)]
pub struct CompileError {
    /// All diagnostics.
    pub diagnostics: Diagnostics,
    /// File name for rendering, if the source came from a file.
    pub file: Option<String>,
    /// Included files: span source → file name (see [`crate::include::FileNames`]).
    pub files: Vec<(String, String)>,
}

impl fmt::Display for CompileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let file = self.file.as_deref().unwrap_or("<model>");
        write!(
            f,
            "{}",
            self.diagnostics.render_files(file, &self.files).trim_end()
        )
    }
}

impl std::error::Error for CompileError {}

/// Closest candidate by edit distance, for "did you mean" hints.
pub fn suggest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let mut best: Option<(usize, &str)> = None;
    for c in candidates {
        let d = edit_distance(name, c);
        if d <= (name.len().max(2) / 2).max(1) && best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, c));
        }
    }
    best.map(|(_, c)| c)
}

fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for i in 1..=a.len() {
        let mut cur = vec![i; b.len() + 1];
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            cur[j] = (prev[j] + 1).min(cur[j - 1] + 1).min(prev[j - 1] + cost);
        }
        prev = cur;
    }
    prev[b.len()]
}

/// Join names as `` `a`, `b`, `c` `` for messages.
pub fn list<'a>(names: impl IntoIterator<Item = &'a str>) -> String {
    let v: Vec<String> = names.into_iter().map(|n| format!("`{n}`")).collect();
    if v.is_empty() {
        "(none)".to_string()
    } else {
        v.join(", ")
    }
}
