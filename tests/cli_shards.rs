//! Sharded runs (`--shard I/N`, one process per shard, as a Slurm job array runs them) merge
//! with `railcurve sweep-merge` into the report of the unsharded run, byte for byte; a merge
//! of an incomplete or mixed set of shards is refused by name (exit 2), never half-done.

mod cli_support;
use cli_support::{ok, run, scratch};

use std::path::Path;

fn read(d: &Path, f: &str) -> String {
    std::fs::read_to_string(d.join(f)).unwrap_or_else(|e| panic!("{}/{f}: {e}", d.display()))
}

const SWEEP: [&str; 7] = [
    "sweep",
    "conventional",
    "--vary",
    "k_px=1e4 lbf/ft:1e7 lbf/ft:40",
    "--log",
    "--curve-deg",
    "2.5,10",
];

fn sweep_args<'a>(out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut v: Vec<&str> = SWEEP.to_vec();
    v.extend_from_slice(&["--out", out]);
    v.extend_from_slice(extra);
    v
}

/// Three shards of a sweep of 40 grid points on two curves (six tasks: 16 + 16 + 8 points per
/// curve), run as three processes and merged, give the unsharded `sweep.csv` byte for byte.
/// Running a finished shard again does nothing; merging without one of them, or with a shard
/// of another run in the folder, is refused with exit code 2 and says which.
#[test]
fn sharded_sweeps_merge_into_the_unsharded_table() {
    let whole = scratch("shards", "sweep-whole");
    let parts = scratch("shards", "sweep-parts");
    let (w, p) = (whole.to_str().unwrap(), parts.to_str().unwrap());
    ok(&sweep_args(w, &[]));
    for i in 0..3 {
        let s = format!("{i}/3");
        let out = ok(&sweep_args(p, &["--shard", &s]));
        assert!(out.contains(&format!("shard {i}/3")), "{out}");
    }
    // Merging with a shard missing is refused, and names it.
    let two = parts.join("shard-00002-of-00003.json");
    let keep = std::fs::read(&two).unwrap();
    std::fs::remove_file(&two).unwrap();
    let o = run(&["sweep-merge", p]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("1 of 3 shards missing: 2/3"), "{err}");
    assert!(
        !parts.join("sweep.csv").exists(),
        "nothing is written by a refused merge"
    );
    std::fs::write(&two, keep).unwrap();
    // A finished shard is not recomputed.
    let again = run(&sweep_args(p, &["--shard", "1/3"]));
    assert!(String::from_utf8_lossy(&again.stderr).contains("already done"));
    let out = ok(&["sweep-merge", p]);
    assert!(out.contains("merged 3 shards: 80 points"), "{out}");
    assert_eq!(read(&whole, "sweep.csv"), read(&parts, "sweep.csv"));
    assert!(parts.join("index.html").exists() && parts.join("flanging_work.svg").exists());
    // A shard of another run (another grid) among them: refused.
    let other = scratch("shards", "sweep-other");
    let o = other.to_str().unwrap();
    let mut a = sweep_args(o, &["--shard", "0/3"]);
    a[3] = "k_px=1e4 lbf/ft:1e7 lbf/ft:41";
    ok(&a);
    std::fs::copy(
        other.join("shard-00000-of-00003.json"),
        parts.join("shard-00000-of-00003.json"),
    )
    .unwrap();
    let o = run(&["sweep-merge", p]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("different runs"), "{err}");
    for d in [whole, parts, other] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// Bad shard specifications name the flag and the fix.
#[test]
fn bad_shards_are_refused() {
    let d = scratch("shards", "bad");
    let s = d.to_str().unwrap();
    for (spec, needle) in [
        ("3/3", "0 to N − 1 = 2"),
        ("x", "expected I/N"),
        ("0/0", "N must be"),
    ] {
        let o = run(&sweep_args(s, &["--shard", spec]));
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{spec}: {err}");
        assert!(
            err.contains("--shard") && err.contains(needle),
            "{spec}: {err}"
        );
    }
    let o = run(&["sweep-merge", s]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("cannot read the folder"));
}

/// The Monte Carlo study (short route, FRA class 6, four realisations) sharded in two and
/// merged writes the same realisation and percentile tables as the one-process run.
#[test]
fn sharded_roughness_studies_merge_into_the_same_percentiles() {
    let whole = scratch("shards", "rough-whole");
    let parts = scratch("shards", "rough-parts");
    let common = [
        "roughness",
        "conventional",
        "--realisations",
        "4",
        "--fra-class",
        "6",
        "--mu-range",
        "0.3:0.5",
        "--tangent-m",
        "5",
        "--spiral-ft",
        "30",
        "--curve-m",
        "5",
        "--every-m",
        "1",
    ];
    let run = |out: &Path, extra: &[&str]| {
        let mut a: Vec<&str> = common.to_vec();
        a.extend_from_slice(&["--out", out.to_str().unwrap()]);
        a.extend_from_slice(extra);
        ok(&a)
    };
    let text = run(&whole, &[]);
    assert!(text.contains("4 completed, 0 did not"), "{text}");
    run(&parts, &["--shard", "0/2"]);
    run(&parts, &["--shard", "1/2"]);
    let merged = ok(&["sweep-merge", parts.to_str().unwrap()]);
    assert!(merged.contains("merged 2 shards"), "{merged}");
    for f in [
        "realisations.csv",
        "percentiles.csv",
        "convergence.csv",
        "summary.md",
    ] {
        assert_eq!(read(&whole, f), read(&parts, f), "{f}");
    }
    for d in [whole, parts] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// Bad settings of the Monte Carlo study name the flag and the fix (exit 2, nothing run).
#[test]
fn bad_roughness_settings_are_refused() {
    let d = scratch("shards", "rough-bad");
    let s = d.to_str().unwrap();
    for (args, needle) in [
        (vec!["--realisations", "0"], "--realisations 0"),
        (vec!["--fra-class", "9"], "--fra-class 9"),
        (vec!["--mu-range", "0.5:0.3"], "--mu-range 0.5:0.3"),
        (vec!["--mu-range", "lots"], "--mu-range `lots`"),
        (vec!["--every-m", "1e-9"], "--every-m"),
        (vec!["--shard", "2/2"], "--shard `2/2`"),
    ] {
        let mut a = vec!["roughness", "conventional", "--out", s];
        a.extend(args.iter().copied());
        let o = run(&a);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{a:?}: {err}");
        assert!(err.contains(needle), "{a:?}: expected `{needle}` in {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    assert!(!d.join("percentiles.csv").exists());
}

/// A sweep started again in the same `--out` resumes only its own run: the checkpoint of the
/// same model, decks, overrides, grid and curves is reused (its marker row survives into the
/// report), one of another run (here another `--set`) is discarded with a note, never mixed in.
#[test]
fn sweep_resumes_only_its_own_checkpoint() {
    use railcurve::setup::{ModelSource, SetupSpec};
    use railcurve::sweep::{curves_from_degrees, fingerprint, Vary};
    let dir = std::env::temp_dir().join(format!("railcurve-resume-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    // The fingerprint of `sweep conventional --vary k_px=1e6:2e6:2 --curve-deg 10`, built as the
    // command builds it.
    let spec = SetupSpec::new(ModelSource::Builtin("conventional".into()));
    let model = spec.configure().unwrap().model;
    let vary = Vary::parse("k_px=1e6:2e6:2", model.as_ref(), false).unwrap();
    let curves = curves_from_degrees(&[10.0], 6.0, 1.5, 0.0, None).unwrap();
    let fp = fingerprint(&spec, &vary, &curves);
    // A checkpoint of that run with its first point done, marked by a work no solve gives.
    let seed = |dir: &Path| {
        std::fs::create_dir_all(dir).unwrap();
        std::fs::write(
            dir.join("sweep.partial.csv"),
            format!(
                "# railcurve sweep checkpoint {fp}\n{}\n10°,0,1.000000e6,true,converged,9.876543e3,1.0e3,1.0e-3,1.0e4,5.0e-1\n",
                railcurve_report::sweep::HEADER.join(",")
            ),
        )
        .unwrap();
    };
    let args = |d: &Path, extra: &[&str]| {
        let mut v: Vec<String> = [
            "sweep",
            "conventional",
            "--vary",
            "k_px=1e6:2e6:2",
            "--curve-deg",
            "10",
            "--out",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        v.push(d.display().to_string());
        v.extend(extra.iter().map(|s| s.to_string()));
        v
    };
    // The same run resumes: the marker is kept (so the check below can tell).
    let same = dir.join("same");
    seed(&same);
    let a = args(&same, &[]);
    let o = run(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("resuming"));
    let csv = std::fs::read_to_string(same.join("sweep.csv")).unwrap();
    assert!(
        csv.contains("9.876543e3"),
        "the run's own checkpoint is reused:\n{csv}"
    );
    // Another run (one more override) in a folder holding that checkpoint starts afresh.
    let other = dir.join("other");
    seed(&other);
    let b = args(&other, &["--set", "k_py=1e6"]);
    let o = run(&b.iter().map(String::as_str).collect::<Vec<_>>());
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(err.contains("is not this run's"), "{err}");
    let csv = std::fs::read_to_string(other.join("sweep.csv")).unwrap();
    assert!(
        !csv.contains("9.876543e3"),
        "another run's rows were mixed in:\n{csv}"
    );
    assert_eq!(csv.lines().count(), 3, "{csv}");
    let _ = std::fs::remove_dir_all(&dir);
}
