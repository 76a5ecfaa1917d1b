//! # railcurve-codegen — the equation compiler
//!
//! Turns a declarative description of a rail vehicle (bodies in moving track frames, suspension
//! elements, wheel/rail contacts) into equations of motion `M q̈ = f(q, q̇, u)`, their exact
//! Jacobians `∂f/∂q`, `∂f/∂q̇`, and the steady-state curving residual, and then either emits
//! specialised Rust (for the `railcurve-model-dsl` proc-macro) or evaluates them with a reference
//! interpreter (for model files loaded at run time). Both paths share the parser, the checks and
//! the IR, so they give the same numbers.
//!
//! Pipeline (one module per stage):
//!
//! ```text
//! parse (syn) → ast → lower (expand loops, resolve, check dimensions, derive EOM) → sym (DAG,
//! diff, simplify) → program → cse (schedule) → emit (quote) | eval (interpreter)
//! ```
//!
//! This crate never names `proc_macro`; it is an ordinary library.
//!
//! ```
//! let prog = railcurve_codegen::compile_str(r#"
//!     model oscillator {
//!         param m = 2 kg;
//!         param k = 800 N/m;
//!         body mass { mass = m; dofs = [y]; }
//!         spring s between track and mass along y { k = k; }
//!     }"#, "oscillator.rcm").unwrap();
//! assert_eq!(prog.n_dof(), 1);
//! // f = -k y: the exact Jacobian entry is -k, symbolically in the parameter `k`.
//! assert_eq!(prog.show(prog.dfdq[0]), "(-1)*k");
//! assert_eq!(prog.params[1].default, Some(800.0));
//! ```

#![warn(missing_docs)]

pub mod ast;
pub mod cse;
pub mod diag;
pub mod emit;
pub mod eval;
pub mod expand;
pub mod guide;
pub mod include;
pub mod lower;
pub mod parse;
pub mod program;
pub mod signature;
pub mod sym;
pub mod units;

pub use diag::{CompileError, Diagnostics};
pub use emit::{emit, pretty, EmitOptions};
pub use include::{FileSystem, NoSources, Sources};
pub use program::Program;

use proc_macro2::TokenStream;
use std::path::{Path, PathBuf};

/// Flexible rails for a model that has none: the component `component` of the file `file`
/// (read through [`Options::sources`]) is instantiated under the wheelset of every contact, and
/// the lateral displacement of its bodies `rail_left` / `rail_right` is added to the contact's
/// rails (see [`expand`]). The compiled model is named `MODEL_COMPONENT`, e.g.
/// `conventional_flexible_rails`.
#[derive(Debug, Clone, Copy)]
pub struct RailsComponent<'a> {
    /// The component file.
    pub file: &'a str,
    /// The component's name.
    pub component: &'a str,
}

/// How a model is compiled.
#[derive(Clone, Copy)]
pub struct Options<'a> {
    /// Where `use "file.rcm";` includes are read from.
    pub sources: &'a dyn Sources,
    /// Flexible rails under every wheelset, if given.
    pub rails: Option<RailsComponent<'a>>,
}

impl Default for Options<'_> {
    fn default() -> Self {
        Self {
            sources: &FileSystem,
            rails: None,
        }
    }
}

/// Compile a model from tokens (the proc-macro input); includes are read from the file system
/// relative to `dir`.
pub fn compile_tokens(tokens: TokenStream) -> Result<Program, CompileError> {
    compile_tokens_in(tokens, Path::new("."))
}

/// [`compile_tokens`] with includes relative to `dir` (the crate's manifest directory).
pub fn compile_tokens_in(tokens: TokenStream, dir: &Path) -> Result<Program, CompileError> {
    let def = parse::parse_tokens(tokens).map_err(|e| syn_error(e, None))?;
    let here = dir.join("model.rcm").display().to_string();
    compile_def(def, &here, None, &Options::default()).map(|(p, _)| p)
}

/// Compile a model from source text; `file` names it in messages (`file:line:column`) and
/// locates its includes on the file system.
pub fn compile_str(src: &str, file: &str) -> Result<Program, CompileError> {
    compile_str_with(src, file, &Options::default())
}

/// Compile a model from source text with explicit [`Options`] (where includes come from,
/// flexible rails).
pub fn compile_str_with(src: &str, file: &str, opts: &Options) -> Result<Program, CompileError> {
    compile_files(src, file, opts).map(|(p, _)| p)
}

/// [`compile_str_with`], also returning every file read (includes and the rails component).
pub fn compile_files(
    src: &str,
    file: &str,
    opts: &Options,
) -> Result<(Program, Vec<PathBuf>), CompileError> {
    let def = parse::parse_str(src).map_err(|e| syn_error(e, Some(file)))?;
    compile_def(def, file, Some(file), opts)
}

fn compile_def(
    mut def: ast::ModelDef,
    here: &str,
    shown: Option<&str>,
    opts: &Options,
) -> Result<(Program, Vec<PathBuf>), CompileError> {
    let mut diags = Diagnostics::default();
    let mut files = Vec::new();
    let mut read = include::resolve(&mut def, here, opts.sources, &mut diags, &mut files);
    let mut rails_def = None;
    if let Some(r) = opts.rails {
        match load_rails(r, opts.sources, &mut files) {
            Ok((c, path)) => {
                read.push(path);
                def.name =
                    syn::Ident::new(&format!("{}_{}", def.name, r.component), def.name.span());
                def.doc = format!(
                    "{}\n\nWith laterally flexible rails under every wheelset (component `{}` of `{}`).",
                    def.doc, r.component, r.file
                );
                rails_def = Some(c);
            }
            Err(message) => diags.error(def.name.span(), message),
        }
    }
    let err = |diagnostics, files| CompileError {
        diagnostics,
        file: shown.map(str::to_string),
        files,
    };
    if !diags.is_empty() {
        return Err(err(diags, files));
    }
    match lower::compile_with_rails(&def, rails_def.as_ref()) {
        Ok(p) => Ok((p, read)),
        Err(d) => Err(err(d, files)),
    }
}

fn load_rails(
    r: RailsComponent,
    sources: &dyn Sources,
    files: &mut include::FileNames,
) -> Result<(ast::ComponentDef, PathBuf), String> {
    let path = PathBuf::from(r.file);
    let text = sources
        .read(&path)
        .map_err(|e| format!("cannot read the rails component file `{}`: {e}", r.file))?;
    let f = parse::parse_component_file(&text)
        .map_err(|e| format!("in the rails component file `{}`: {e}", r.file))?;
    let names: Vec<String> = f.components.iter().map(|c| c.name.to_string()).collect();
    let c = f
        .components
        .into_iter()
        .find(|c| c.name == r.component)
        .ok_or_else(|| {
            format!(
                "the rails component file `{}` has no component `{}`; it defines {}",
                r.file,
                r.component,
                diag::list(names.iter().map(|s| s.as_str()))
            )
        })?;
    files.push((c.name.span().file(), r.file.to_string()));
    Ok((c, path))
}

fn syn_error(e: syn::Error, file: Option<&str>) -> CompileError {
    let mut d = Diagnostics::default();
    d.syn(e);
    CompileError {
        diagnostics: d,
        file: file.map(str::to_string),
        files: Vec::new(),
    }
}

/// The proc-macro expansion of `model! { ... }`: generated code, or `compile_error!`s at the
/// offending tokens.
pub fn expand_model(tokens: TokenStream) -> TokenStream {
    expand_model_with(tokens, EmitOptions::default())
}

/// [`expand_model`] with explicit emission options (tests compare CSE on and off).
pub fn expand_model_with(tokens: TokenStream, opts: EmitOptions) -> TokenStream {
    expand_model_in(tokens, Path::new("."), opts)
}

/// [`expand_model_with`] with `use "file.rcm";` includes relative to `dir` (the including
/// crate's manifest directory).
pub fn expand_model_in(tokens: TokenStream, dir: &Path, opts: EmitOptions) -> TokenStream {
    match compile_tokens_in(tokens, dir) {
        Ok(p) => emit(&p, opts),
        Err(e) => match e.diagnostics.to_syn_error() {
            Some(se) => se.to_compile_error(),
            None => TokenStream::new(),
        },
    }
}

/// The proc-macro expansion of `include_model!("file.rcm")` and `include_model!("file.rcm",
/// rails = "rails.rcm")`: paths are resolved against `manifest_dir` (the including crate's
/// `CARGO_MANIFEST_DIR`), includes inside the file against the file's directory. With `rails`
/// the model gets the component `flexible_rails` of that file under every wheelset (see
/// [`RailsComponent`]). Errors inside the files are reported at the macro call with
/// `file:line:column` prefixes.
pub fn expand_include(
    path: &syn::LitStr,
    rails: Option<&syn::LitStr>,
    manifest_dir: &str,
) -> TokenStream {
    let rel = path.value();
    let full = Path::new(manifest_dir).join(&rel);
    let src = match std::fs::read_to_string(&full) {
        Ok(s) => s,
        Err(e) => {
            return syn::Error::new(
                path.span(),
                format!("cannot read model file `{}`: {e}", full.display()),
            )
            .to_compile_error();
        }
    };
    let full_str = full.display().to_string();
    let rails_file = rails.map(|r| {
        Path::new(manifest_dir)
            .join(r.value())
            .display()
            .to_string()
    });
    let opts = Options {
        sources: &FileSystem,
        rails: rails_file.as_deref().map(|file| RailsComponent {
            file,
            component: "flexible_rails",
        }),
    };
    match compile_files(&src, &full_str, &opts) {
        Ok((p, read)) => {
            let code = emit(&p, EmitOptions::default());
            // Make cargo rebuild when the model file or a file it includes changes.
            let read: Vec<String> = read.iter().map(|p| p.display().to_string()).collect();
            quote::quote! {
                const _: &str = include_str!(#full_str);
                #(const _: &str = include_str!(#read);)*
                #code
            }
        }
        Err(mut e) => {
            e.file = Some(rel);
            let dir = format!("{}/", manifest_dir.trim_end_matches('/'));
            for (_, shown) in &mut e.files {
                if let Some(r) = shown.strip_prefix(&dir) {
                    *shown = r.to_string();
                }
            }
            let span = rails
                .filter(|_| e.to_string().contains("rails component"))
                .map_or(path.span(), |r| r.span());
            syn::Error::new(span, e.to_string()).to_compile_error()
        }
    }
}
