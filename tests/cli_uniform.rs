//! The command line is uniform and matches its documentation: every command of the README's
//! CLI tour exists with every flag the tour uses; every analysis command takes the same model,
//! deck and contact flags (one shared argument group each); every command's `--help` ends with
//! an example.

use std::process::Command;

fn help(sub: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_railcurve"))
        .args(sub)
        .arg("--help")
        .output()
        .expect("run railcurve");
    assert!(o.status.success(), "railcurve {sub:?} --help failed");
    String::from_utf8_lossy(&o.stdout).to_string()
}

/// The commands `railcurve --help` lists, with the subcommands of `study`-like groups left out.
fn commands() -> Vec<String> {
    let top = help(&[]);
    let mut out = Vec::new();
    let mut inside = false;
    for line in top.lines() {
        if line.starts_with("Commands:") {
            inside = true;
            continue;
        }
        if inside {
            if line.trim().is_empty() || !line.starts_with("  ") {
                break;
            }
            let name = line.split_whitespace().next().unwrap_or("");
            if name != "help" {
                out.push(name.to_string());
            }
        }
    }
    out
}

/// The README's CLI tour: each `railcurve …` command, continuation lines joined.
fn tour() -> Vec<String> {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../README.md"))
        .expect("README.md");
    let start = readme.find("## CLI tour").expect("a CLI tour in README.md");
    let block = &readme[start..];
    let open = block.find("```sh").expect("the tour's code block") + 5;
    let close = open + block[open..].find("```").expect("end of the tour's block");
    let mut cmds = Vec::new();
    let mut cur = String::new();
    for line in block[open..close].lines() {
        let line = line.split(" #").next().unwrap_or("").trim_end();
        let cont = line.ends_with('\\');
        cur.push_str(line.trim_end_matches('\\'));
        cur.push(' ');
        if !cont {
            if cur.trim().starts_with("railcurve ") {
                cmds.push(cur.trim().to_string());
            }
            cur.clear();
        }
    }
    cmds
}

#[test]
fn readme_tour_commands_and_flags_exist() {
    let tour = tour();
    assert!(tour.len() >= 30, "the tour has {} commands", tour.len());
    for line in &tour {
        let words: Vec<&str> = line.split_whitespace().collect();
        let mut sub = vec![words[1]];
        // `export` is a group of commands (`study KIND` takes its kind as an argument).
        if words[1] == "export" && words.len() > 2 && !words[2].starts_with('-') {
            sub.push(words[2]);
        }
        let text = help(&sub);
        for w in &words[2..] {
            if let Some(flag) = w.strip_prefix("--") {
                let flag = flag.split('=').next().unwrap();
                assert!(
                    text.contains(&format!("--{flag}")),
                    "README tour `{line}`: `railcurve {} --help` has no --{flag}",
                    sub.join(" ")
                );
            }
        }
    }
}

#[test]
fn analysis_commands_share_model_deck_and_contact_flags() {
    let shared = [
        "--model-file",
        "--deck",
        "--params",
        "--set",
        "--rails",
        "--wheel",
        "--rail",
        "--law",
        "--exact-grid",
        "--mu",
        "--table-y-max-mm",
        "--no-table-cache",
    ];
    let analyses: [&[&str]; 10] = [
        &["steady"],
        &["simulate"],
        &["sweep"],
        &["roughness"],
        &["tradeoff"],
        &["critical-speed"],
        &["eigen"],
        &["root-locus"],
        &["params"],
        &["export", "fmu"],
    ];
    for sub in analyses {
        let text = help(sub);
        for f in shared {
            assert!(
                text.contains(f),
                "`railcurve {} --help` lacks {f}",
                sub.join(" ")
            );
        }
    }
}

#[test]
fn every_command_help_has_an_example() {
    let cmds = commands();
    assert!(cmds.len() >= 20, "found {} commands: {cmds:?}", cmds.len());
    for c in &cmds {
        let text = help(&[c]);
        assert!(
            text.contains("Example"),
            "`railcurve {c} --help` has no example"
        );
    }
    for sub in ["fmu", "equations"] {
        assert!(help(&["export", sub]).contains("Example"), "export {sub}");
    }
}

#[test]
fn superelevation_defaults_are_stated() {
    // `steady` has no superelevation unless given; `simulate`, `sweep` and `roughness` take the
    // seed's 6 in. Both must be said in the help.
    assert!(help(&["steady"]).contains("default: none, 0 in"));
    for c in ["simulate", "sweep", "roughness"] {
        let t = help(&[c]);
        let at = t.find("--superelevation-in").expect(c);
        assert!(t[at..].contains("[default: 6]"), "{c}");
    }
}
