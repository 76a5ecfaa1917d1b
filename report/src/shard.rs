//! Shard files of a sharded run (`--shard I/N`) and their merge (`railcurve sweep-merge`).
//!
//! A shard writes `shard-IIIII-of-NNNNN.json` into the run's folder: the format tag, the kind
//! of run (`sweep`, `roughness`), the run's fingerprint, its shard, the numbers of the tasks it
//! ran, what the merge needs to write the report (`meta`) and its results at full precision
//! (JSON numbers that read back bit for bit). [`gather`] reads every shard file of a folder
//! and checks that they belong together before anything is merged: one format, kind,
//! fingerprint and shard count; every shard `0..N` exactly once; every task of the run exactly
//! once. Each check names the files and the fix.

use crate::{write_atomic, ReportError};
use railcurve::shard::Shard;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The format tag of shard files.
pub const FORMAT: &str = "railcurve-shard/1";

/// One shard's file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShardFile<M, R> {
    /// [`FORMAT`].
    pub format: String,
    /// Kind of run: `sweep` or `roughness`.
    pub kind: String,
    /// The run's fingerprint.
    pub fingerprint: String,
    /// This shard.
    pub shard: Shard,
    /// Tasks of the whole run.
    pub n_tasks: usize,
    /// The numbers of this shard's tasks.
    pub tasks: Vec<usize>,
    /// What the merge needs to write the report.
    pub meta: M,
    /// The results of this shard's tasks.
    pub results: Vec<R>,
}

/// The file name of shard `s`.
pub fn file_name(s: Shard) -> String {
    format!("shard-{:05}-of-{:05}.json", s.index, s.count)
}

fn shard_error(dir: &Path, message: String) -> ReportError {
    ReportError::Shards {
        dir: dir.display().to_string(),
        message,
    }
}

/// Write a shard file into `dir` (atomically).
pub fn write<M: Serialize, R: Serialize>(
    dir: &Path,
    file: &ShardFile<M, R>,
) -> Result<PathBuf, ReportError> {
    std::fs::create_dir_all(dir).map_err(|e| ReportError::io(dir, e))?;
    let path = dir.join(file_name(file.shard));
    let text = serde_json::to_string(file).map_err(|e| ReportError::io(&path, e))?;
    write_atomic(&path, text.as_bytes())?;
    Ok(path)
}

/// The shard file of shard `s` in `dir` if it exists, is complete and belongs to the run
/// `fingerprint` (a shard run again then has nothing to do).
pub fn existing<M: DeserializeOwned, R: DeserializeOwned>(
    dir: &Path,
    s: Shard,
    kind: &str,
    fingerprint: &str,
) -> Option<ShardFile<M, R>> {
    let text = std::fs::read_to_string(dir.join(file_name(s))).ok()?;
    let f: ShardFile<M, R> = serde_json::from_str(&text).ok()?;
    (f.format == FORMAT && f.kind == kind && f.fingerprint == fingerprint).then_some(f)
}

/// The shard files in `dir`, sorted by name.
pub fn files(dir: &Path) -> Result<Vec<PathBuf>, ReportError> {
    let rd = std::fs::read_dir(dir).map_err(|e| {
        shard_error(
            dir,
            format!("cannot read the folder ({e}); give the --out folder of the sharded run"),
        )
    })?;
    let mut out: Vec<PathBuf> = rd
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("shard-") && n.ends_with(".json"))
        })
        .collect();
    out.sort();
    if out.is_empty() {
        return Err(shard_error(
            dir,
            "no shard files (shard-*-of-*.json) here; run the shards with `--shard I/N --out` this folder first".into(),
        ));
    }
    Ok(out)
}

/// The kind of the run whose shards are in `dir` (from its first shard file).
pub fn kind(dir: &Path) -> Result<String, ReportError> {
    let first = &files(dir)?[0];
    let text = std::fs::read_to_string(first).map_err(|e| ReportError::io(first, e))?;
    let v: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| shard_error(dir, format!("{}: not a shard file: {e}", first.display())))?;
    match (
        v.get("format").and_then(|f| f.as_str()),
        v.get("kind").and_then(|k| k.as_str()),
    ) {
        (Some(FORMAT), Some(k)) => Ok(k.to_string()),
        _ => Err(shard_error(
            dir,
            format!(
                "{}: not a {FORMAT} shard file (written by another version?); run its shard again",
                first.display()
            ),
        )),
    }
}

/// Read and check every shard file of `dir` (module docs): the common `meta`, every result in
/// task order of the shards, and the shard count.
pub fn gather<M, R>(dir: &Path, kind: &str) -> Result<(M, Vec<R>, usize), ReportError>
where
    M: DeserializeOwned + PartialEq,
    R: DeserializeOwned,
{
    let paths = files(dir)?;
    let mut shards: Vec<(PathBuf, ShardFile<M, R>)> = Vec::new();
    for p in paths {
        let text = std::fs::read_to_string(&p).map_err(|e| ReportError::io(&p, e))?;
        let f: ShardFile<M, R> = serde_json::from_str(&text).map_err(|e| {
            shard_error(
                dir,
                format!(
                    "{}: not a readable {kind} shard file ({e}); run that shard again",
                    p.display()
                ),
            )
        })?;
        if f.format != FORMAT || f.kind != kind {
            return Err(shard_error(
                dir,
                format!(
                    "{}: a `{}` shard ({}) among `{kind}` shards; keep one run per folder",
                    p.display(),
                    f.kind,
                    f.format
                ),
            ));
        }
        shards.push((p, f));
    }
    let (p0, f0) = &shards[0];
    for (p, f) in &shards[1..] {
        if f.fingerprint != f0.fingerprint || f.meta != f0.meta {
            return Err(shard_error(
                dir,
                format!(
                    "{} and {} are of different runs (fingerprints {} and {}: another model, deck, \
                     override, grid or setting); keep one run per folder",
                    p0.display(),
                    p.display(),
                    f0.fingerprint,
                    f.fingerprint
                ),
            ));
        }
        if f.shard.count != f0.shard.count || f.n_tasks != f0.n_tasks {
            return Err(shard_error(
                dir,
                format!(
                    "{} is shard {} but {} is shard {}: all shards of a run have the same N",
                    p0.display(),
                    f0.shard,
                    p.display(),
                    f.shard
                ),
            ));
        }
    }
    let count = f0.shard.count;
    let n_tasks = f0.n_tasks;
    let mut have = vec![false; count];
    for (p, f) in &shards {
        if f.shard.index >= count || have[f.shard.index] {
            return Err(shard_error(
                dir,
                format!("{}: shard {} is there twice", p.display(), f.shard),
            ));
        }
        have[f.shard.index] = true;
    }
    let missing: Vec<String> = (0..count)
        .filter(|&i| !have[i])
        .map(|i| format!("{i}/{count}"))
        .collect();
    if !missing.is_empty() {
        return Err(shard_error(
            dir,
            format!(
                "{} of {count} shards missing: {}; run them with `--shard I/N` (the same command) first",
                missing.len(),
                if missing.len() > 10 {
                    format!("{}, …", missing[..10].join(", "))
                } else {
                    missing.join(", ")
                }
            ),
        ));
    }
    let mut seen = vec![false; n_tasks];
    for (p, f) in &shards {
        let expect = f.shard.tasks(n_tasks);
        if f.tasks != expect {
            return Err(shard_error(
                dir,
                format!(
                    "{}: its tasks are not those of shard {} of {n_tasks} tasks; run it again",
                    p.display(),
                    f.shard
                ),
            ));
        }
        for &t in &f.tasks {
            seen[t] = true;
        }
    }
    debug_assert!(seen.iter().all(|&s| s));
    let meta = shards.remove(0).1;
    let mut results = meta.results;
    let meta_m = meta.meta;
    for (_, f) in shards {
        results.extend(f.results);
    }
    Ok((meta_m, results, count))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file(s: Shard, fp: &str, n_tasks: usize) -> ShardFile<String, f64> {
        let tasks = s.tasks(n_tasks);
        ShardFile {
            format: FORMAT.into(),
            kind: "sweep".into(),
            fingerprint: fp.into(),
            shard: s,
            n_tasks,
            results: tasks.iter().map(|&t| t as f64 + 0.1).collect(),
            tasks,
            meta: "m".into(),
        }
    }

    /// Three shards of seven tasks merge into every result once (numbers read back exactly);
    /// a missing shard, a shard of another run and a different N are refused by name.
    #[test]
    fn shards_merge_only_when_complete_and_of_one_run() {
        let d = std::env::temp_dir().join(format!("railcurve-shards-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        for i in 0..2 {
            write(&d, &file(Shard::new(i, 3).unwrap(), "aa", 7)).unwrap();
        }
        let e = gather::<String, f64>(&d, "sweep").unwrap_err().to_string();
        assert!(e.contains("1 of 3 shards missing: 2/3"), "{e}");
        write(&d, &file(Shard::new(2, 3).unwrap(), "aa", 7)).unwrap();
        let (m, mut r, n) = gather::<String, f64>(&d, "sweep").unwrap();
        r.sort_by(f64::total_cmp);
        assert_eq!((m.as_str(), n), ("m", 3));
        assert_eq!(r, (0..7).map(|t| t as f64 + 0.1).collect::<Vec<_>>());
        assert_eq!(kind(&d).unwrap(), "sweep");
        write(&d, &file(Shard::new(2, 3).unwrap(), "bb", 7)).unwrap();
        let e = gather::<String, f64>(&d, "sweep").unwrap_err().to_string();
        assert!(e.contains("different runs"), "{e}");
        write(&d, &file(Shard::new(2, 3).unwrap(), "aa", 7)).unwrap();
        write(&d, &file(Shard::new(0, 4).unwrap(), "aa", 7)).unwrap();
        let e = gather::<String, f64>(&d, "sweep").unwrap_err().to_string();
        assert!(e.contains("the same N"), "{e}");
        let _ = std::fs::remove_dir_all(&d);
        let e = gather::<String, f64>(&d, "sweep").unwrap_err().to_string();
        assert!(e.contains("cannot read the folder"), "{e}");
    }
}
