//! End-to-end test of the contact-table disk cache: a second `railcurve steady` with the same
//! profiles reads the table the first one wrote and prints the same result, bit for bit; a
//! damaged cache file is ignored with a warning and rebuilt; `--no-table-cache` and
//! `RAILCURVE_TABLE_CACHE=off` write nothing. Every run uses a fresh temporary cache directory,
//! never the user's.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const STEADY: &[&str] = &[
    "steady",
    "conventional",
    "--curve-deg",
    "10",
    "--superelevation-in",
    "6",
    "--cant-deficiency-in",
    "0",
    "--json",
];

fn run(dir: &Path, extra_env: &[(&str, &str)], extra_args: &[&str]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_railcurve"));
    c.args(STEADY)
        .args(extra_args)
        .env("RAILCURVE_CACHE_DIR", dir)
        .env_remove("RAILCURVE_TABLE_CACHE");
    for (k, v) in extra_env {
        c.env(k, v);
    }
    let out = c.output().expect("the railcurve binary runs");
    assert!(
        out.status.success(),
        "railcurve failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn files(dir: &Path) -> Vec<PathBuf> {
    std::fs::read_dir(dir)
        .map(|d| d.map(|e| e.expect("entry").path()).collect())
        .unwrap_or_default()
}

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("railcurve-cli-cache-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn second_run_reads_the_table_and_damage_is_rebuilt() {
    let dir = temp("warm");
    let cold = run(&dir, &[], &[]);
    let written = files(&dir);
    assert_eq!(
        written.len(),
        1,
        "one table (aar-1in20 on worn-aar): {written:?}"
    );
    let warm = run(&dir, &[], &[]);
    assert_eq!(
        warm.stdout, cold.stdout,
        "same result from the cached table"
    );
    assert!(
        warm.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&warm.stderr)
    );

    let good = std::fs::read(&written[0]).expect("cache file");
    let mut bad = good.clone();
    let mid = bad.len() / 2;
    bad[mid] ^= 1;
    std::fs::write(&written[0], &bad).expect("damage it");
    let rebuilt = run(&dir, &[], &[]);
    let stderr = String::from_utf8_lossy(&rebuilt.stderr);
    assert!(
        stderr.contains("warning: ignoring contact-table cache file")
            && stderr.contains("rebuilding"),
        "{stderr}"
    );
    assert_eq!(rebuilt.stdout, cold.stdout);
    assert_eq!(
        std::fs::read(&written[0]).expect("cache file"),
        good,
        "rewritten"
    );

    let off = temp("off");
    let a = run(&off, &[], &["--no-table-cache"]);
    let b = run(&off, &[("RAILCURVE_TABLE_CACHE", "off")], &[]);
    assert!(files(&off).is_empty(), "nothing written when switched off");
    assert_eq!(a.stdout, cold.stdout);
    assert_eq!(b.stdout, cold.stdout);
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&off);
}
