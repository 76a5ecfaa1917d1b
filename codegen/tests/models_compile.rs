//! Every `.rcm` file shipped in `models/rcm` and `models/examples` compiles without diagnostics
//! (with its includes); a file of components only (`trucks.rcm`, `flexible_rails.rcm`) parses,
//! and its components are compiled through the models that use them.

#[test]
fn shipped_models_compile() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../models");
    let mut n = 0;
    let mut n_components = 0;
    for dir in ["rcm", "examples"] {
        let Ok(rd) = std::fs::read_dir(format!("{root}/{dir}")) else {
            continue;
        };
        for e in rd {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "rcm") {
                let src = std::fs::read_to_string(&p).unwrap();
                if !src.lines().any(|l| l.starts_with("model ")) {
                    let f = railcurve_codegen::parse::parse_component_file(&src)
                        .unwrap_or_else(|e| panic!("{}: {e}", p.display()));
                    assert!(!f.components.is_empty(), "{}", p.display());
                    n_components += 1;
                    continue;
                }
                match railcurve_codegen::compile_str(&src, &p.display().to_string()) {
                    Ok(prog) => {
                        n += 1;
                        assert!(prog.n_dof() > 0);
                    }
                    Err(e) => panic!("{e}"),
                }
            }
        }
    }
    assert!(n >= 9, "found only {n} models");
    assert!(
        n_components >= 2,
        "found only {n_components} component files"
    );
}
