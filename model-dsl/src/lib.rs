//! # railcurve-model-dsl
//!
//! The proc-macro entry points of railcurve's model DSL. This crate is a thin shell: it parses
//! the macro input, calls `railcurve-codegen`, and returns the generated code or
//! `compile_error!`s pointing at the offending tokens. All logic (grammar, checks, symbolic
//! derivation, emission) lives in `railcurve-codegen`; the grammar is documented in `docs/dsl.md`.
//!
//! Generated code refers to `::railcurve_runtime`, so the using crate depends on
//! `railcurve-runtime` (or on the `railcurve` facade, which re-exports these macros).

use proc_macro::TokenStream;

/// Compile a model written inline:
///
/// ```text
/// railcurve_model_dsl::model! {
///     model oscillator {
///         param m = 2 kg;
///         param k = 800 N/m;
///         body mass { mass = m; dofs = [y]; }
///         spring s between track and mass along y { k = k; }
///     }
/// }
/// // generates `pub mod oscillator { pub struct Params; pub struct Model; ... }`
/// ```
///
/// Components may be defined before or after the model, and `use "file.rcm";` includes are
/// relative to the including crate's manifest directory.
#[proc_macro]
pub fn model(input: TokenStream) -> TokenStream {
    let dir = manifest_dir();
    railcurve_codegen::expand_model_in(
        input.into(),
        std::path::Path::new(&dir),
        railcurve_codegen::EmitOptions::default(),
    )
    .into()
}

/// Compile a model from a `.rcm` file, given relative to the including crate's manifest
/// directory: `include_model!("models/conventional.rcm");`. Includes inside the file are
/// relative to the file. `include_model!("rcm/conventional.rcm", rails = "rcm/flexible_rails.rcm")`
/// compiles the variant with the component `flexible_rails` of the second file under every
/// wheelset (module `conventional_flexible_rails`).
#[proc_macro]
pub fn include_model(input: TokenStream) -> TokenStream {
    let args = match syn::parse::<IncludeArgs>(input) {
        Ok(a) => a,
        Err(e) => return e.to_compile_error().into(),
    };
    railcurve_codegen::expand_include(&args.path, args.rails.as_ref(), &manifest_dir()).into()
}

fn manifest_dir() -> String {
    std::env::var("CARGO_MANIFEST_DIR").unwrap_or_else(|_| ".".to_string())
}

/// `"file.rcm"` or `"file.rcm", rails = "rails.rcm"`.
struct IncludeArgs {
    path: syn::LitStr,
    rails: Option<syn::LitStr>,
}

impl syn::parse::Parse for IncludeArgs {
    fn parse(input: syn::parse::ParseStream) -> syn::Result<Self> {
        let path = input.parse()?;
        let mut rails = None;
        if input.peek(syn::Token![,]) {
            input.parse::<syn::Token![,]>()?;
            let key: syn::Ident = input.parse()?;
            if key != "rails" {
                return Err(syn::Error::new(
                    key.span(),
                    "unknown option; `include_model!(\"FILE\", rails = \"RAILS_FILE\")` is the only one",
                ));
            }
            input.parse::<syn::Token![=]>()?;
            rails = Some(input.parse()?);
        }
        Ok(Self { path, rails })
    }
}

/// `model!` with common-subexpression elimination switched off and one output per generated
/// function: the reference emission that tests compare the default one against.
#[doc(hidden)]
#[proc_macro]
pub fn model_without_cse(input: TokenStream) -> TokenStream {
    let opts = railcurve_codegen::EmitOptions {
        cse: false,
        chunk: 1,
    };
    railcurve_codegen::expand_model_in(input.into(), std::path::Path::new(&manifest_dir()), opts)
        .into()
}
