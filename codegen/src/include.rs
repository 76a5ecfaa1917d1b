//! Includes: `use "trucks.rcm";` at the top of a file pulls in the components of another file.
//!
//! A path is relative to the directory of the file that includes it. Each file is read once
//! (a file included twice, or a cycle of includes, adds its components once). Where files come
//! from is the caller's choice ([`Sources`]): the file system for `include_model!` and
//! `--model-file`, an embedded library for built-in models.

use crate::ast::{ComponentDef, ModelDef};
use crate::diag::Diagnostics;
use std::collections::BTreeSet;
use std::path::{Component, Path, PathBuf};

/// Where included files are read from.
pub trait Sources {
    /// The text of the file at `path` (the include joined to the including file's directory,
    /// normalised), or a message saying why it cannot be read.
    fn read(&self, path: &Path) -> Result<String, String>;
}

/// Included files are read from the file system.
#[derive(Debug, Clone, Copy, Default)]
pub struct FileSystem;

impl Sources for FileSystem {
    fn read(&self, path: &Path) -> Result<String, String> {
        std::fs::read_to_string(path).map_err(|e| e.to_string())
    }
}

/// No file can be included (a model given as text with nowhere to read from).
#[derive(Debug, Clone, Copy, Default)]
pub struct NoSources;

impl Sources for NoSources {
    fn read(&self, path: &Path) -> Result<String, String> {
        Err(format!(
            "this model is compiled from text without a file system; `{}` cannot be read",
            path.display()
        ))
    }
}

/// `rel` relative to the directory of `including`, with `.` and `..` resolved lexically.
pub fn join(including: &str, rel: &str) -> PathBuf {
    let base = Path::new(including).parent().unwrap_or(Path::new(""));
    normalise(&base.join(rel))
}

fn normalise(p: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in p.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                if !out.pop() {
                    out.push("..");
                }
            }
            other => out.push(other.as_os_str()),
        }
    }
    out
}

/// Files whose spans appear in diagnostics: the span's source name (`Span::file()`) and the
/// file name to print.
pub type FileNames = Vec<(String, String)>;

/// Load the includes of `def` (parsed from `file`) recursively and append their components to
/// `def.components`. Unreadable or malformed files are errors at the `use` that names them.
/// Returns every file read (including `file`), for [`FileNames`] and rebuild tracking.
pub fn resolve(
    def: &mut ModelDef,
    file: &str,
    sources: &dyn Sources,
    diags: &mut Diagnostics,
    names: &mut FileNames,
) -> Vec<PathBuf> {
    let mut seen = BTreeSet::new();
    let main = normalise(Path::new(file));
    seen.insert(main.clone());
    let mut read = Vec::new();
    let includes = std::mem::take(&mut def.includes);
    let mut components = Vec::new();
    for inc in &includes {
        load(
            inc,
            file,
            sources,
            diags,
            names,
            &mut seen,
            &mut read,
            &mut components,
        );
    }
    def.includes = includes;
    def.components.extend(components);
    read
}

#[allow(clippy::too_many_arguments)]
fn load(
    inc: &syn::LitStr,
    including: &str,
    sources: &dyn Sources,
    diags: &mut Diagnostics,
    names: &mut FileNames,
    seen: &mut BTreeSet<PathBuf>,
    read: &mut Vec<PathBuf>,
    out: &mut Vec<ComponentDef>,
) {
    let path = join(including, &inc.value());
    if !seen.insert(path.clone()) {
        return;
    }
    let text = match sources.read(&path) {
        Ok(t) => t,
        Err(e) => {
            diags.error(
                inc.span(),
                format!(
                    "cannot read included file `{}` (paths are relative to the including file's directory): {e}",
                    inc.value()
                ),
            );
            return;
        }
    };
    read.push(path.clone());
    let shown = path.display().to_string();
    let f = match crate::parse::parse_component_file(&text) {
        Ok(f) => f,
        Err(e) => {
            // The error's span is in the included file: name it in the message too, since a
            // macro can only point at its own call.
            for e in e {
                let lc = e.span().start();
                diags.error(
                    inc.span(),
                    format!("in `{shown}` at {}:{}: {e}", lc.line, lc.column + 1),
                );
            }
            return;
        }
    };
    if let Some(c) = f.components.first() {
        names.push((c.name.span().file(), shown.clone()));
    }
    let sub = path.display().to_string();
    for i in &f.includes {
        load(i, &sub, sources, diags, names, seen, read, out);
    }
    out.extend(f.components);
}
