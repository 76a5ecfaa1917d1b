//! Parsing the DSL with `syn`. The same parser serves the proc-macro (token stream) and run-time
//! model files (`syn::parse_str`, with proc-macro2 span locations for `file:line:column`).
//!
//! The grammar is documented in `docs/dsl.md`.

use crate::ast::*;
use proc_macro2::{Span, TokenStream};
use syn::ext::IdentExt;
use syn::parse::{Parse, ParseStream};
use syn::{braced, bracketed, parenthesized, Ident, LitFloat, LitInt, LitStr, Token};

mod kw {
    syn::custom_keyword!(model);
    syn::custom_keyword!(param);
    syn::custom_keyword!(input);
    syn::custom_keyword!(body);
    syn::custom_keyword!(wheelset);
    syn::custom_keyword!(spring);
    syn::custom_keyword!(element);
    syn::custom_keyword!(contact);
    syn::custom_keyword!(force);
    syn::custom_keyword!(between);
    syn::custom_keyword!(and);
    syn::custom_keyword!(along);
    syn::custom_keyword!(about);
    syn::custom_keyword!(on);
    syn::custom_keyword!(doc);
    syn::custom_keyword!(component);
}

/// Largest magnitude of an exponent after `^` in an expression (differentiation takes it down
/// by one per derivative; real models use small powers).
pub const MAX_EXPONENT: i32 = 1000;

/// Deepest nesting of brackets `(`, `[`, `{` a model may use: tokenizing, parsing, lowering and
/// differentiation recurse on it, and an input nested thousands deep would exhaust the stack.
/// Real models nest a few levels; a deeper one is refused with its position.
pub const MAX_NESTING: usize = 256;

fn too_deep(span: proc_macro2::Span, at: &str) -> syn::Error {
    syn::Error::new(
        span,
        format!(
            "expression too deep{at}: brackets nested more than {MAX_NESTING} levels (the limit); \
             split the expression into `let`s"
        ),
    )
}

/// Refuse source text nested deeper than [`MAX_NESTING`] before it is tokenized (the tokenizer
/// itself recurses on groups), skipping comments and string literals.
///
/// Also diagnoses brackets that do not pair (`(0 m, 10 m]`): the returned error, if any, is
/// reported when the tokenizer then fails (its own message names no position or pair).
fn check_text_nesting(src: &str) -> syn::Result<Option<syn::Error>> {
    let (mut depth, mut line, mut col) = (0usize, 1usize, 0usize);
    // Open brackets with their line and column, to name a mismatched pair.
    let mut open: Vec<(char, usize, usize)> = Vec::new();
    let mut it = src.chars().peekable();
    while let Some(c) = it.next() {
        col += 1;
        match c {
            '\n' => {
                line += 1;
                col = 0;
            }
            '"' => {
                while let Some(d) = it.next() {
                    match d {
                        '\\' => {
                            it.next();
                        }
                        '"' => break,
                        '\n' => {
                            line += 1;
                            col = 0;
                        }
                        _ => {}
                    }
                }
            }
            '/' if it.peek() == Some(&'/') => {
                while it.peek().is_some_and(|d| *d != '\n') {
                    it.next();
                }
            }
            '/' if it.peek() == Some(&'*') => {
                it.next();
                let mut prev = ' ';
                for d in it.by_ref() {
                    if d == '\n' {
                        line += 1;
                        col = 0;
                    }
                    if prev == '*' && d == '/' {
                        break;
                    }
                    prev = d;
                }
            }
            '(' | '[' | '{' => {
                depth += 1;
                if depth > MAX_NESTING {
                    return Err(too_deep(
                        proc_macro2::Span::call_site(),
                        &format!(" at line {line}, column {col}"),
                    ));
                }
                open.push((c, line, col));
            }
            ')' | ']' | '}' => {
                depth = depth.saturating_sub(1);
                let want = match c {
                    ')' => '(',
                    ']' => '[',
                    _ => '{',
                };
                match open.pop() {
                    Some((o, _, _)) if o == want => {}
                    Some((o, l, k)) => {
                        return Ok(Some(syn::Error::new(
                            proc_macro2::Span::call_site(),
                            format!(
                                "`{o}` at line {l}, column {k} is closed by `{c}` at line {line}, column {col}; \
                                 brackets must pair (a half-open interval such as `(0 m, 10 m]` is \
                                 written as a comparison chain, `in 0 m < a <= 10 m`)"
                            ),
                        )))
                    }
                    None => {
                        return Ok(Some(syn::Error::new(
                            proc_macro2::Span::call_site(),
                            format!("unmatched `{c}` at line {line}, column {col}; remove it or open it first"),
                        )))
                    }
                }
            }
            _ => {}
        }
    }
    Ok(open.pop().map(|(o, l, k)| {
        syn::Error::new(
            proc_macro2::Span::call_site(),
            format!("`{o}` at line {l}, column {k} is never closed; close it"),
        )
    }))
}

/// Refuse a token stream nested deeper than [`MAX_NESTING`] (an explicit stack, no recursion),
/// pointing at the first group beyond the limit.
fn check_token_nesting(tokens: &TokenStream) -> syn::Result<()> {
    let mut stack = vec![tokens.clone().into_iter()];
    while let Some(top) = stack.last_mut() {
        match top.next() {
            Some(proc_macro2::TokenTree::Group(g)) => {
                if stack.len() >= MAX_NESTING {
                    return Err(too_deep(g.span(), ""));
                }
                stack.push(g.stream().into_iter());
            }
            Some(_) => {}
            None => {
                stack.pop();
            }
        }
    }
    Ok(())
}

/// The inner docs (`//!`-style `doc` items) of a braced body appended to the outer `doc`, and
/// the body's items.
fn doc_and_items(content: ParseStream, mut doc: String) -> syn::Result<(String, Vec<Item>)> {
    let inner_doc = collect_docs(content)?;
    if !inner_doc.is_empty() {
        if !doc.is_empty() {
            doc.push('\n');
        }
        doc.push_str(&inner_doc);
    }
    Ok((doc, parse_items(content)?))
}

/// Parse a model from a token stream (macro input).
pub fn parse_tokens(tokens: TokenStream) -> syn::Result<ModelDef> {
    check_token_nesting(&tokens)?;
    syn::parse2::<ModelDef>(tokens)
}

/// Parse a model from source text (a `.rcm` file). Line comments `//` and `///` docs are
/// handled by the Rust tokenizer.
pub fn parse_str(src: &str) -> syn::Result<ModelDef> {
    let brackets = check_text_nesting(src)?;
    let tokens: TokenStream = src.parse().map_err(|e: proc_macro2::LexError| {
        brackets
            .unwrap_or_else(|| syn::Error::new(e.span(), format!("cannot tokenize the model: {e}")))
    })?;
    parse_tokens(tokens)
}

/// Parse a file of components (what `use "file.rcm";` pulls in).
pub fn parse_component_file(src: &str) -> syn::Result<ComponentFile> {
    let brackets = check_text_nesting(src)?;
    let tokens: TokenStream = src.parse().map_err(|e: proc_macro2::LexError| {
        brackets
            .unwrap_or_else(|| syn::Error::new(e.span(), format!("cannot tokenize the file: {e}")))
    })?;
    syn::parse2::<ComponentFile>(tokens)
}

/// The items a file may hold at its top level.
enum TopItem {
    Include(LitStr),
    Component(ComponentDef),
    Model(Ident, String, Vec<Item>),
}

fn parse_top_items(input: ParseStream) -> syn::Result<Vec<TopItem>> {
    let mut out = Vec::new();
    loop {
        let doc = collect_docs(input)?;
        if input.is_empty() {
            break;
        }
        if input.peek(Token![use]) {
            input.parse::<Token![use]>()?;
            if !input.peek(LitStr) {
                return Err(input.error(
                    "at the top of a file, `use` includes a file of components: `use \"trucks.rcm\";` (instances `use COMPONENT[...](...);` go inside the model)",
                ));
            }
            out.push(TopItem::Include(input.parse()?));
            input.parse::<Token![;]>()?;
        } else if input.peek(kw::component) {
            out.push(TopItem::Component(parse_component(input, doc)?));
        } else if input.peek(kw::model) {
            input.parse::<kw::model>()?;
            let name: Ident = input.parse()?;
            let content;
            braced!(content in input);
            let (doc, items) = doc_and_items(&content, doc)?;
            out.push(TopItem::Model(name, doc, items));
        } else {
            return Err(input.error(
                "expected `model NAME { ... }`, `component NAME(...) { ... }` or `use \"file.rcm\";`",
            ));
        }
    }
    Ok(out)
}

impl Parse for ModelDef {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let span = input.span();
        let mut includes = Vec::new();
        let mut components = Vec::new();
        let mut model: Option<(Ident, String, Vec<Item>)> = None;
        for item in parse_top_items(input)? {
            match item {
                TopItem::Include(l) => includes.push(l),
                TopItem::Component(c) => components.push(c),
                TopItem::Model(name, doc, items) => {
                    if model.is_some() {
                        return Err(syn::Error::new(
                            name.span(),
                            "a file holds one model; put other models in their own files",
                        ));
                    }
                    model = Some((name, doc, items));
                }
            }
        }
        let Some((name, doc, items)) = model else {
            return Err(syn::Error::new(span, "expected `model NAME { ... }`"));
        };
        Ok(ModelDef {
            name,
            doc,
            items,
            includes,
            components,
        })
    }
}

impl Parse for ComponentFile {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let mut f = ComponentFile::default();
        for item in parse_top_items(input)? {
            match item {
                TopItem::Include(l) => f.includes.push(l),
                TopItem::Component(c) => f.components.push(c),
                TopItem::Model(name, _, _) => {
                    return Err(syn::Error::new(
                        name.span(),
                        "an included file holds components only; a `model` cannot be included (write the shared parts as a `component`)",
                    ))
                }
            }
        }
        Ok(f)
    }
}

/// `component NAME(ATTACHMENT, ...) { items }`; attachments are `NAME: body`, `NAME: wheelset`
/// or `NAME: UNIT`.
fn parse_component(input: ParseStream, doc: String) -> syn::Result<ComponentDef> {
    input.parse::<kw::component>()?;
    let name: Ident = input.parse()?;
    let mut attachments = Vec::new();
    if input.peek(syn::token::Paren) {
        let list;
        parenthesized!(list in input);
        while !list.is_empty() {
            let aname: Ident = list.parse()?;
            list.parse::<Token![:]>()?;
            let kind = if list.peek(kw::body) && (list.peek2(Token![,]) || peek_end(&list)) {
                list.parse::<kw::body>()?;
                AttachKind::Body
            } else if list.peek(kw::wheelset) && (list.peek2(Token![,]) || peek_end(&list)) {
                list.parse::<kw::wheelset>()?;
                AttachKind::Wheelset
            } else {
                AttachKind::Value(parse_unit_expr(&list)?)
            };
            attachments.push(Attachment { name: aname, kind });
            if list.is_empty() {
                break;
            }
            list.parse::<Token![,]>()?;
        }
    }
    let content;
    braced!(content in input);
    let (doc, items) = doc_and_items(&content, doc)?;
    Ok(ComponentDef {
        name,
        doc,
        attachments,
        items,
    })
}

/// Is the keyword just read followed by the end of the attachment list?
fn peek_end(list: ParseStream) -> bool {
    let fork = list.fork();
    let _ = fork.call(Ident::parse_any);
    fork.is_empty()
}

/// `///` comments arrive as `#[doc = "..."]` attributes; `doc = "...";` is also accepted.
fn collect_docs(input: ParseStream) -> syn::Result<String> {
    let mut lines = Vec::new();
    loop {
        if input.peek(Token![#]) {
            let attrs = syn::Attribute::parse_outer(input)?;
            for a in attrs {
                if let syn::Meta::NameValue(nv) = &a.meta {
                    if nv.path.is_ident("doc") {
                        if let syn::Expr::Lit(syn::ExprLit {
                            lit: syn::Lit::Str(s),
                            ..
                        }) = &nv.value
                        {
                            lines.push(s.value().trim().to_string());
                            continue;
                        }
                    }
                }
                return Err(syn::Error::new_spanned(
                    a,
                    "only `///` doc comments are allowed here",
                ));
            }
        } else if input.peek(kw::doc) && input.peek2(Token![=]) {
            input.parse::<kw::doc>()?;
            input.parse::<Token![=]>()?;
            let s: LitStr = input.parse()?;
            input.parse::<Token![;]>()?;
            lines.push(s.value());
        } else {
            break;
        }
    }
    Ok(lines.join("\n"))
}

fn parse_items(input: ParseStream) -> syn::Result<Vec<Item>> {
    let mut items = Vec::new();
    while !input.is_empty() {
        // Doc comments on items are accepted and ignored (the model doc is taken at the top).
        let _ = collect_docs(input)?;
        if input.is_empty() {
            break;
        }
        items.push(parse_item(input)?);
    }
    Ok(items)
}

fn parse_item(input: ParseStream) -> syn::Result<Item> {
    let la = input.lookahead1();
    if la.peek(kw::param) {
        input.parse::<kw::param>()?;
        let name: Ident = input.parse()?;
        let unit = if input.peek(Token![:]) {
            input.parse::<Token![:]>()?;
            Some(parse_unit_expr(input)?)
        } else {
            None
        };
        let default = if input.peek(Token![=]) {
            input.parse::<Token![=]>()?;
            Some(parse_expr(input)?)
        } else {
            None
        };
        let bounds = if input.peek(Token![in]) {
            Some(parse_bounds(input, &name)?)
        } else {
            None
        };
        let doc = if input.peek(LitStr) {
            Some(input.parse()?)
        } else {
            None
        };
        input.parse::<Token![;]>()?;
        Ok(Item::Param(ParamDecl {
            name,
            unit,
            default,
            bounds,
            doc,
        }))
    } else if la.peek(kw::input) {
        input.parse::<kw::input>()?;
        let name = parse_name(input)?;
        let unit = if input.peek(Token![:]) {
            input.parse::<Token![:]>()?;
            Some(parse_unit_expr(input)?)
        } else {
            None
        };
        let doc = if input.peek(LitStr) {
            Some(input.parse()?)
        } else {
            None
        };
        input.parse::<Token![;]>()?;
        Ok(Item::Input(InputDecl { name, unit, doc }))
    } else if la.peek(Token![let]) {
        input.parse::<Token![let]>()?;
        let name = parse_name(input)?;
        input.parse::<Token![=]>()?;
        let value = parse_expr(input)?;
        input.parse::<Token![;]>()?;
        Ok(Item::Let(LetDecl { name, value }))
    } else if la.peek(kw::body) || la.peek(kw::wheelset) {
        let kind = if input.peek(kw::body) {
            input.parse::<kw::body>()?;
            BodyKind::Body
        } else {
            input.parse::<kw::wheelset>()?;
            BodyKind::Wheelset
        };
        let name = parse_name(input)?;
        let fields = parse_fields(input)?;
        Ok(Item::Body(BodyDecl { kind, name, fields }))
    } else if la.peek(kw::spring) {
        input.parse::<kw::spring>()?;
        let name = parse_name(input)?;
        input.parse::<kw::between>()?;
        let a = parse_point(input)?;
        input.parse::<kw::and>()?;
        let b = parse_point(input)?;
        let dir = if input.peek(kw::along) {
            input.parse::<kw::along>()?;
            if input.peek(syn::token::Paren) {
                let span = input.span();
                let v = parse_triple(input)?;
                Direction::AlongVector(v, span)
            } else {
                Direction::Along(input.parse()?)
            }
        } else if input.peek(kw::about) {
            input.parse::<kw::about>()?;
            Direction::About(input.parse()?)
        } else {
            return Err(
                input.error("expected `along x|y|z`, `along (nx, ny, nz)` or `about x|y|z`")
            );
        };
        let fields = parse_fields(input)?;
        Ok(Item::Spring(SpringDecl {
            name,
            a,
            b,
            dir,
            fields,
        }))
    } else if la.peek(kw::element) {
        input.parse::<kw::element>()?;
        let name = parse_name(input)?;
        let fields = parse_fields(input)?;
        Ok(Item::Element(ElementDecl { name, fields }))
    } else if la.peek(kw::contact) {
        input.parse::<kw::contact>()?;
        let name = parse_name(input)?;
        input.parse::<kw::on>()?;
        let body = parse_name(input)?;
        let fields = if input.peek(Token![;]) {
            input.parse::<Token![;]>()?;
            Vec::new()
        } else {
            parse_fields(input)?
        };
        Ok(Item::Contact(ContactDecl { name, body, fields }))
    } else if la.peek(kw::force) {
        input.parse::<kw::force>()?;
        let name = parse_name(input)?;
        input.parse::<kw::on>()?;
        let body = parse_name(input)?;
        input.parse::<Token![.]>()?;
        let dof: Ident = input.parse()?;
        input.parse::<Token![=]>()?;
        let value = parse_expr(input)?;
        input.parse::<Token![;]>()?;
        Ok(Item::Force(ForceDecl {
            name,
            body,
            dof,
            value,
        }))
    } else if la.peek(Token![use]) {
        input.parse::<Token![use]>()?;
        if input.peek(LitStr) {
            return Err(input.error(
                "`use \"file.rcm\";` includes a file and belongs at the top of the file, before the model",
            ));
        }
        let component: Ident = input.parse()?;
        let mut labels = Vec::new();
        if input.peek(syn::token::Bracket) {
            let content;
            bracketed!(content in input);
            labels.extend(content.parse_terminated(Ident::parse, Token![,])?);
            if labels.is_empty() {
                return Err(syn::Error::new(
                    component.span(),
                    "an instance's label list `[...]` needs at least one label",
                ));
            }
        }
        let mut bindings = Vec::new();
        if input.peek(syn::token::Paren) {
            let list;
            parenthesized!(list in input);
            while !list.is_empty() {
                let key: Ident = list.parse()?;
                list.parse::<Token![=]>()?;
                let value = parse_expr(&list)?;
                bindings.push((key, value));
                if list.is_empty() {
                    break;
                }
                list.parse::<Token![,]>()?;
            }
        }
        input.parse::<Token![;]>()?;
        Ok(Item::Use(UseDecl {
            component,
            labels,
            bindings,
        }))
    } else if la.peek(Token![for]) {
        input.parse::<Token![for]>()?;
        let var: Ident = input.parse()?;
        input.parse::<Token![in]>()?;
        let list;
        bracketed!(list in input);
        let mut cases = Vec::new();
        while !list.is_empty() {
            let label: Ident = list.parse()?;
            let value = if list.peek(Token![=]) {
                list.parse::<Token![=]>()?;
                Some(parse_expr(&list)?)
            } else {
                None
            };
            cases.push((label, value));
            if list.is_empty() {
                break;
            }
            list.parse::<Token![,]>()?;
        }
        let content;
        braced!(content in input);
        let items = parse_items(&content)?;
        Ok(Item::For(ForLoop { var, cases, items }))
    } else {
        Err(la.error())
    }
}

fn parse_name(input: ParseStream) -> syn::Result<Name> {
    let base: Ident = input.parse()?;
    let mut index = Vec::new();
    if input.peek(syn::token::Bracket) {
        let content;
        bracketed!(content in input);
        let list = content.parse_terminated(Ident::parse, Token![,])?;
        index.extend(list);
        if index.is_empty() {
            return Err(syn::Error::new(
                base.span(),
                "an index list `[...]` needs at least one label",
            ));
        }
    }
    Ok(Name { base, index })
}

fn parse_point(input: ParseStream) -> syn::Result<Point> {
    let body = parse_name(input)?;
    let offset = if input.peek(Token![@]) {
        input.parse::<Token![@]>()?;
        Some(parse_triple(input)?)
    } else {
        None
    };
    Ok(Point { body, offset })
}

fn parse_triple(input: ParseStream) -> syn::Result<[Expr; 3]> {
    let content;
    let paren = parenthesized!(content in input);
    let list = content.parse_terminated(parse_expr, Token![,])?;
    let v: Vec<Expr> = list.into_iter().collect();
    match <[Expr; 3]>::try_from(v) {
        Ok(a) => Ok(a),
        Err(v) => Err(syn::Error::new(
            paren.span.join(),
            format!("expected three coordinates `(x, y, z)`, found {}", v.len()),
        )),
    }
}

fn parse_fields(input: ParseStream) -> syn::Result<Vec<Field>> {
    let content;
    braced!(content in input);
    let mut fields = Vec::new();
    while !content.is_empty() {
        let key: Ident = content.call(Ident::parse_any)?;
        let value = if content.peek(syn::token::Paren) {
            let args;
            parenthesized!(args in content);
            FieldValue::Law {
                args: parse_law_args(&args)?,
            }
        } else {
            content.parse::<Token![=]>()?;
            parse_field_value(&content)?
        };
        content.parse::<Token![;]>()?;
        fields.push(Field { key, value });
    }
    Ok(fields)
}

fn parse_law_args(input: ParseStream) -> syn::Result<Vec<(Ident, FieldValue)>> {
    let mut args = Vec::new();
    while !input.is_empty() {
        let key: Ident = input.call(Ident::parse_any)?;
        input.parse::<Token![=]>()?;
        let v = parse_field_value(input)?;
        args.push((key, v));
        if input.is_empty() {
            break;
        }
        input.parse::<Token![,]>()?;
    }
    Ok(args)
}

fn parse_field_value(input: ParseStream) -> syn::Result<FieldValue> {
    if input.peek(LitStr) {
        return Ok(FieldValue::Str(input.parse()?));
    }
    if input.peek(syn::token::Bracket) {
        let content;
        bracketed!(content in input);
        // A list of bare identifiers is a DOF list; otherwise expressions.
        let fork = content.fork();
        let idents = fork.parse_terminated(Ident::parse, Token![,]);
        if let Ok(list) = idents {
            if fork.is_empty() {
                let _ = content.parse_terminated(Ident::parse, Token![,])?;
                return Ok(FieldValue::Idents(list.into_iter().collect()));
            }
        }
        let list = content.parse_terminated(parse_expr, Token![,])?;
        return Ok(FieldValue::List(list.into_iter().collect()));
    }
    Ok(FieldValue::Expr(parse_expr(input)?))
}

/// Parse a unit expression: `SYM (('*'|'/') SYM)* ` with optional `^N` powers.
pub fn parse_unit_expr(input: ParseStream) -> syn::Result<UnitExpr> {
    let span = input.span();
    let mut factors = Vec::new();
    let mut sign = 1;
    loop {
        let sym = if input.peek(LitInt) {
            // `1/s` style: a leading `1` is allowed.
            let lit: LitInt = input.parse()?;
            if lit.base10_digits() != "1" {
                return Err(syn::Error::new(lit.span(), "expected a unit symbol"));
            }
            None
        } else {
            Some(input.call(Ident::parse_any)?)
        };
        let mut power = 1;
        if input.peek(Token![^]) {
            input.parse::<Token![^]>()?;
            power = parse_int(input)?;
        }
        if let Some(sym) = sym {
            factors.push((sym, sign * power));
        }
        if input.peek(Token![*]) {
            input.parse::<Token![*]>()?;
            sign = 1;
        } else if input.peek(Token![/]) {
            input.parse::<Token![/]>()?;
            sign = -1;
        } else {
            break;
        }
    }
    Ok(UnitExpr { factors, span })
}

fn parse_int(input: ParseStream) -> syn::Result<i32> {
    let neg = if input.peek(Token![-]) {
        input.parse::<Token![-]>()?;
        true
    } else {
        false
    };
    let lit: LitInt = input.parse()?;
    let v: i32 = lit.base10_parse()?;
    Ok(if neg { -v } else { v })
}

/// Is the next token a known unit symbol (so that it belongs to the preceding number)?
///
/// `in` is both the inch and the keyword before a parameter's bounds: it is the keyword when an
/// interval, a number or a name follows it (`param h = 6 in [0 m, 1 m]` is a plain `6` with
/// bounds; a default in inches before bounds is `6 in in [0 m, 1 m]`).
fn peek_unit(input: ParseStream) -> bool {
    let fork = input.fork();
    match fork.call(Ident::parse_any) {
        Ok(id) if id == "in" => {
            !(fork.peek(syn::token::Paren)
                || fork.peek(syn::token::Bracket)
                || fork.peek(LitInt)
                || fork.peek(LitFloat)
                || fork.peek(Ident))
        }
        Ok(id) => crate::units::unit(&id.to_string()).is_some(),
        Err(_) => false,
    }
}

/// After a number's unit symbol, is `* SYM` or `/ SYM` a continuation of the unit?
fn peek_unit_continuation(input: ParseStream) -> bool {
    if !(input.peek(Token![*]) || input.peek(Token![/])) {
        return false;
    }
    let fork = input.fork();
    let _ = fork.parse::<proc_macro2::Punct>();
    peek_unit(&fork)
}

fn parse_number_unit(input: ParseStream) -> syn::Result<Option<UnitExpr>> {
    if !peek_unit(input) {
        // An identifier right after a number can only be a (misspelt) unit.
        if input.peek(Ident) {
            let id: Ident = input.fork().parse()?;
            let s = id.to_string();
            let hint = crate::diag::suggest(&s, crate::units::UNITS.iter().map(|u| u.symbol))
                .map(|h| format!(" (did you mean `{h}`?)"))
                .unwrap_or_default();
            return Err(syn::Error::new(
                id.span(),
                format!(
                    "unknown unit `{s}`{hint}; known units: {}",
                    crate::units::unit_symbols()
                ),
            ));
        }
        return Ok(None);
    }
    let span = input.span();
    let mut factors = Vec::new();
    let mut sign = 1;
    loop {
        let sym = input.call(Ident::parse_any)?;
        let mut power = 1;
        if input.peek(Token![^]) {
            input.parse::<Token![^]>()?;
            power = parse_int(input)?;
        }
        factors.push((sym, sign * power));
        if peek_unit_continuation(input) {
            if input.peek(Token![*]) {
                input.parse::<Token![*]>()?;
                sign = 1;
            } else {
                input.parse::<Token![/]>()?;
                sign = -1;
            }
        } else {
            break;
        }
    }
    Ok(Some(UnitExpr { factors, span }))
}

/// The bounds of parameter `name` after `in`: an interval `(LO, HI)` (open) or `[LO, HI]`
/// (closed), either end `inf`/`-inf` or left empty for an unbounded side; or a comparison chain
/// `LO < NAME <= HI` (any mix of `<` and `<=`, either side optional) for a half-open interval.
fn parse_bounds(input: ParseStream, name: &Ident) -> syn::Result<BoundsDecl> {
    input.parse::<Token![in]>()?;
    let span = input.span();
    if input.peek(syn::token::Paren) || input.peek(syn::token::Bracket) {
        let content;
        let inclusive = if input.peek(syn::token::Bracket) {
            bracketed!(content in input);
            true
        } else {
            parenthesized!(content in input);
            false
        };
        let lower = parse_bound_end(&content, inclusive, "-inf")?;
        if !content.peek(Token![,]) {
            return Err(content.error(format!(
                "expected `,` between the lower and the upper bound of `{name}`, e.g. `in (0 m, 10 m)`"
            )));
        }
        content.parse::<Token![,]>()?;
        let upper = parse_bound_end(&content, inclusive, "inf")?;
        if !content.is_empty() {
            return Err(content.error(format!(
                "expected the end of the bounds of `{name}` after the upper bound; an interval is \
                 `(LO, HI)` (open) or `[LO, HI]` (closed), a half-open one `LO < {name} <= HI`"
            )));
        }
        return Ok(BoundsDecl { lower, upper, span });
    }
    // Comparison chain: [LO (<|<=)] NAME [(<|<=) HI].
    let starts_with_name =
        input.fork().parse::<Ident>().is_ok_and(|i| i == *name) && !input.peek2(syn::token::Paren);
    let lower = if starts_with_name {
        None
    } else {
        let value = parse_expr(input)?;
        let inclusive = parse_comparison(input, name)?;
        Some(BoundExpr { value, inclusive })
    };
    let n: Ident = input.parse().map_err(|e| {
        syn::Error::new(
            e.span(),
            format!("expected the parameter's name `{name}` in its bounds, e.g. `in 0 m < {name} <= 10 m`"),
        )
    })?;
    if n != *name {
        return Err(syn::Error::new(
            n.span(),
            format!(
                "the bounds of parameter `{name}` name `{n}`; write `{name}` between the bounds"
            ),
        ));
    }
    let upper = if input.peek(Token![<]) {
        let inclusive = parse_comparison(input, name)?;
        Some(BoundExpr {
            value: parse_expr(input)?,
            inclusive,
        })
    } else {
        None
    };
    if lower.is_none() && upper.is_none() {
        return Err(syn::Error::new(
            n.span(),
            format!("the bounds of `{name}` give no bound; write e.g. `in 0 m < {name}` or `in (0 m, 10 m)`"),
        ));
    }
    Ok(BoundsDecl { lower, upper, span })
}

/// `<` (open, `false`) or `<=` (closed, `true`) in a comparison chain.
fn parse_comparison(input: ParseStream, name: &Ident) -> syn::Result<bool> {
    if input.peek(Token![<=]) {
        input.parse::<Token![<=]>()?;
        Ok(true)
    } else if input.peek(Token![<]) {
        input.parse::<Token![<]>()?;
        Ok(false)
    } else {
        Err(input.error(format!(
            "expected `<` or `<=` in the bounds of `{name}`, e.g. `in 0 m < {name} <= 10 m`"
        )))
    }
}

/// One end of an interval: empty or `inf`/`-inf` (unbounded; `infinite` names which one is
/// meant), or a constant expression.
fn parse_bound_end(
    input: ParseStream,
    inclusive: bool,
    infinite: &str,
) -> syn::Result<Option<BoundExpr>> {
    if input.is_empty() || input.peek(Token![,]) {
        return Ok(None);
    }
    let fork = input.fork();
    let neg = fork.parse::<Token![-]>().is_ok();
    if fork.peek(Ident) && fork.parse::<Ident>().is_ok_and(|i| i == "inf") {
        if neg != infinite.starts_with('-') {
            return Err(input.error(format!(
                "this end of the interval can only be `{infinite}` if unbounded"
            )));
        }
        if neg {
            input.parse::<Token![-]>()?;
        }
        input.parse::<Ident>()?;
        return Ok(None);
    }
    Ok(Some(BoundExpr {
        value: parse_expr(input)?,
        inclusive,
    }))
}

/// Parse an expression (precedence: `+ -` < `* /` < unary `-` < `^`).
pub fn parse_expr(input: ParseStream) -> syn::Result<Expr> {
    parse_left_assoc(input, parse_term, |i| {
        if i.peek(Token![+]) {
            Some(BinOp::Add)
        } else if i.peek(Token![-]) {
            Some(BinOp::Sub)
        } else {
            None
        }
    })
}

fn parse_term(input: ParseStream) -> syn::Result<Expr> {
    parse_left_assoc(input, parse_unary, |i| {
        if i.peek(Token![*]) {
            Some(BinOp::Mul)
        } else if i.peek(Token![/]) {
            Some(BinOp::Div)
        } else {
            None
        }
    })
}

/// A left-associative chain `operand (op operand)*`, with `op` recognised by `peek_op`.
fn parse_left_assoc(
    input: ParseStream,
    operand: fn(ParseStream) -> syn::Result<Expr>,
    peek_op: fn(ParseStream) -> Option<BinOp>,
) -> syn::Result<Expr> {
    let mut lhs = operand(input)?;
    while let Some(op) = peek_op(input) {
        let span = input.span();
        let _ = input.parse::<proc_macro2::Punct>()?;
        let rhs = operand(input)?;
        lhs = Expr::Binary {
            op,
            lhs: Box::new(lhs),
            rhs: Box::new(rhs),
            span,
        };
    }
    Ok(lhs)
}

fn parse_unary(input: ParseStream) -> syn::Result<Expr> {
    if input.peek(Token![-]) {
        let span = input.span();
        input.parse::<Token![-]>()?;
        let e = parse_unary(input)?;
        return Ok(Expr::Unary {
            op: UnOp::Neg,
            expr: Box::new(e),
            span,
        });
    }
    if input.peek(Token![+]) {
        input.parse::<Token![+]>()?;
        return parse_unary(input);
    }
    parse_power(input)
}

fn parse_power(input: ParseStream) -> syn::Result<Expr> {
    let base = parse_atom(input)?;
    if input.peek(Token![^]) {
        let span = input.span();
        input.parse::<Token![^]>()?;
        let exp = parse_int(input).map_err(|_| {
            syn::Error::new(span, "the exponent after `^` must be an integer literal, e.g. `x^2` or `x^-1`; use `sqrt(x)` for a square root")
        })?;
        if exp.abs() > MAX_EXPONENT {
            return Err(syn::Error::new(
                span,
                format!("the exponent {exp} after `^` is beyond ±{MAX_EXPONENT} (the limit; differentiation lowers it further)"),
            ));
        }
        return Ok(Expr::Pow {
            base: Box::new(base),
            exp,
            span,
        });
    }
    Ok(base)
}

fn parse_atom(input: ParseStream) -> syn::Result<Expr> {
    if input.peek(syn::token::Paren) {
        let content;
        parenthesized!(content in input);
        let e = parse_expr(&content)?;
        if !content.is_empty() {
            return Err(content.error("expected `)`"));
        }
        return Ok(e);
    }
    if input.peek(LitInt) {
        let lit: LitInt = input.parse()?;
        let value: f64 = lit
            .base10_digits()
            .parse()
            .map_err(|_| syn::Error::new(lit.span(), "bad number"))?;
        finite_literal(value, lit.span())?;
        if !lit.suffix().is_empty() {
            return Err(syn::Error::new(
                lit.span(),
                "write units with a space: `10 m`, not `10m`",
            ));
        }
        let unit = parse_number_unit(input)?;
        return Ok(Expr::Num {
            value,
            unit,
            span: lit.span(),
        });
    }
    if input.peek(LitFloat) {
        let lit: LitFloat = input.parse()?;
        if !lit.suffix().is_empty() {
            return Err(syn::Error::new(
                lit.span(),
                "write units with a space: `2.5 m`, not `2.5m`",
            ));
        }
        let value: f64 = lit.base10_parse()?;
        finite_literal(value, lit.span())?;
        let unit = parse_number_unit(input)?;
        return Ok(Expr::Num {
            value,
            unit,
            span: lit.span(),
        });
    }
    if input.peek(Ident) {
        let name = parse_name(input)?;
        if input.peek(syn::token::Paren) && name.index.is_empty() {
            let content;
            parenthesized!(content in input);
            let args = content.parse_terminated(parse_expr, Token![,])?;
            return Ok(Expr::Call {
                func: name.base,
                args: args.into_iter().collect(),
            });
        }
        if input.peek(Token![.]) {
            input.parse::<Token![.]>()?;
            let field: Ident = input.call(Ident::parse_any)?;
            return Ok(Expr::Field { base: name, field });
        }
        return Ok(Expr::Var(name));
    }
    Err(input.error("expected an expression: a number (with optional unit), a name, `body.dof`, a call `f(x)` or `( ... )`"))
}

/// A span for "whole model" errors.
pub fn call_site() -> Span {
    Span::call_site()
}

/// A number literal beyond `f64` (`1e999`) would become infinity: refuse it where it is written.
fn finite_literal(value: f64, span: proc_macro2::Span) -> syn::Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(syn::Error::new(
            span,
            "number out of range: the largest finite number is about 1.8e308",
        ))
    }
}
