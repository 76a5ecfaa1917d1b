//! An explicit, content-keyed cache of contact-geometry tables.
//!
//! Building the table of a profile pair takes tens of milliseconds (a contact search at every
//! grid point), solving on it microseconds; studies that set up many designs on the same
//! profiles should build each table once. The cache is keyed by the *content* of what the table
//! depends on — the profiles' points (not their names or file paths: a profile file edited
//! between two runs is a different profile), their kind, built-in inclination and knife-edge
//! crown radius, the import switches that converted a plain-text profile file as it was read
//! (so a mirrored profile never reuses an unmirrored table, even where the points happen to
//! agree), the track geometry with its gauge reference, the wheelset geometry and the grid
//! options — compared exactly, bit for bit. It is an object the caller owns and passes in (`TableCache::new()`, shared by
//! reference between threads, or cloned: clones share their tables), not hidden global state.
//!
//! # On disk
//!
//! [`TableCache::with_disk`] adds a directory of built tables, so that a second *process* with
//! the same profiles starts without building ([`default_cache_dir`]: `$RAILCURVE_CACHE_DIR`,
//! else `$XDG_CACHE_HOME/railcurve`, else `~/.cache/railcurve`; the command line uses it unless
//! `--no-table-cache` or `RAILCURVE_TABLE_CACHE=off`). A file is named after a 64-bit hash of
//! the content key above, extended by the disk format, the table encoding
//! ([`railcurve_runtime::contact::geometry::TABLE_ENCODING`]) and the builder's version
//! ([`railcurve_runtime::contact::geometry::TABLE_BUILDER`]), and holds a magic tag, the
//! *whole* key (compared word for word on reading, so a hash collision is a miss, not another
//! table), the encoded table and an FNV-1a checksum of all of it. It is written to a temporary
//! file in the same directory and renamed into place, so a reader never sees half a file. A file
//! that is unreadable, truncated, of another version, for another key or failing its checksum or
//! decoding is ignored with a warning ([`TableCache::warnings`]) and replaced by a fresh build;
//! a directory that cannot be written only costs a warning. Files are never deleted: the
//! directory can be removed at any time.

use railcurve_runtime::contact::geometry::{
    ContactTable, GaugeReference, RollKinematics, TableOptions, TrackGeometry,
    WheelsetGeometryParams, TABLE_BUILDER, TABLE_ENCODING,
};
use railcurve_runtime::contact::profile::{
    ImportOptions, PairImport, Profile, ProfileKind, ProfileSpec,
};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// Version of the cache-file layout (module docs).
pub const DISK_FORMAT: u32 = 1;

/// Magic tag at the start of a cache file.
const MAGIC: &[u8; 8] = b"RCURVTBL";

/// Environment variable naming the cache directory.
pub const CACHE_DIR_ENV: &str = "RAILCURVE_CACHE_DIR";

/// Environment variable that switches the command line's disk cache off (`off`, `0`, `false`
/// or `no`).
pub const CACHE_SWITCH_ENV: &str = "RAILCURVE_TABLE_CACHE";

/// Counters of a [`TableCache`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CacheStatistics {
    /// Tables built.
    pub built: usize,
    /// Requests served from memory.
    pub hits: usize,
    /// Tables read from the disk cache.
    pub disk_hits: usize,
    /// Tables written to the disk cache.
    pub disk_writes: usize,
    /// Cache files ignored (damaged, another version or key) and rebuilt.
    pub disk_rejected: usize,
}

#[derive(Debug, Default)]
struct Inner {
    tables: Mutex<HashMap<Vec<u64>, Arc<ContactTable>>>,
    stats: Mutex<CacheStatistics>,
    disk: Option<PathBuf>,
    warnings: Mutex<Vec<String>>,
    print_warnings: bool,
}

/// A cache of contact-geometry tables keyed by content (module docs), in memory and optionally
/// on disk. Clones share one cache.
#[derive(Debug, Default, Clone)]
pub struct TableCache {
    inner: Arc<Inner>,
}

/// The cache directory from the environment: `$RAILCURVE_CACHE_DIR`, else
/// `$XDG_CACHE_HOME/railcurve`, else `$HOME/.cache/railcurve` (empty variables count as unset;
/// `None` without any of them).
pub fn default_cache_dir() -> Option<PathBuf> {
    let var = |k: &str| {
        std::env::var_os(k)
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
    };
    var(CACHE_DIR_ENV)
        .or_else(|| var("XDG_CACHE_HOME").map(|d| d.join("railcurve")))
        .or_else(|| var("HOME").map(|h| h.join(".cache").join("railcurve")))
}

/// `false` when [`CACHE_SWITCH_ENV`] says `off`, `0`, `false` or `no`.
pub fn disk_cache_enabled_by_env() -> bool {
    !std::env::var(CACHE_SWITCH_ENV).is_ok_and(|v| {
        matches!(
            v.trim().to_ascii_lowercase().as_str(),
            "off" | "0" | "false" | "no"
        )
    })
}

/// A resolved request: the profiles built from their specs and the content key.
struct Request {
    wheel: Profile,
    rail: Profile,
    key: Vec<u64>,
}

fn push_profile(key: &mut Vec<u64>, p: &Profile, import: ImportOptions) {
    key.push(match p.kind() {
        ProfileKind::Wheel => 1,
        ProfileKind::Rail => 2,
    });
    key.push(u64::from(import.mirror_y) | (u64::from(import.flip_z) << 1));
    key.push(p.built_in_inclination().to_bits());
    key.push(p.knife_edge_crown_radius().map_or(u64::MAX, f64::to_bits));
    let pts = p.points();
    key.push(pts.len() as u64);
    for (y, z) in pts {
        key.push(y.to_bits());
        key.push(z.to_bits());
    }
}

/// The content key of a table. `import` holds the switches that were applied (none for a
/// profile that is not a plain-text file).
fn content_key(
    wheel: &Profile,
    rail: &Profile,
    import: &PairImport,
    track: &TrackGeometry,
    wheelset: &WheelsetGeometryParams,
    options: &TableOptions,
) -> Vec<u64> {
    let mut key = Vec::new();
    push_profile(&mut key, wheel, import.wheel);
    push_profile(&mut key, rail, import.rail);
    let (kind, gy, gz) = match track.gauge_reference {
        GaugeReference::Top => (0, 0.0, 0.0),
        GaugeReference::Origin => (1, 0.0, 0.0),
        GaugeReference::Point { y, z } => (2, y, z),
    };
    key.extend([kind, f64::to_bits(gy), f64::to_bits(gz)]);
    for x in [
        track.gauge,
        track.gauge_depth,
        track.rail_inclination,
        wheelset.flange_back_spacing,
        wheelset.taping_line_offset,
        wheelset.nominal_radius,
        options.y_min,
        options.y_max,
        options.step,
        options.scan_step,
        options.separation,
        options.flange_angle,
    ] {
        key.push(x.to_bits());
    }
    key.push(match options.kinematics {
        RollKinematics::Rigid => 0,
        RollKinematics::NoLateralShift => 1,
    });
    key.extend([
        u64::from(DISK_FORMAT),
        u64::from(TABLE_ENCODING),
        u64::from(TABLE_BUILDER),
    ]);
    key
}

/// FNV-1a over 64-bit words (the key hash and the file checksum).
fn fnv1a_words(words: impl IntoIterator<Item = u64>) -> u64 {
    words.into_iter().fold(0xcbf2_9ce4_8422_2325u64, |h, w| {
        (h ^ w).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// Checksum of file bytes: FNV-1a over little-endian words (the tail zero-padded) and the length.
fn checksum(bytes: &[u8]) -> u64 {
    let chunks = bytes.chunks(8).map(|c| {
        let mut w = [0u8; 8];
        w[..c.len()].copy_from_slice(c);
        u64::from_le_bytes(w)
    });
    fnv1a_words(chunks.chain([bytes.len() as u64]))
}

/// The file of `key` in `dir`.
fn file_of(dir: &Path, key: &[u64]) -> PathBuf {
    dir.join(format!(
        "contact-table-{:016x}.bin",
        fnv1a_words(key.iter().copied())
    ))
}

/// A cache file: magic, format, key length and key, table length and table, checksum.
fn encode_file(key: &[u64], table: &ContactTable) -> Vec<u8> {
    let body = table.to_bytes();
    let mut out = Vec::with_capacity(32 + 8 * key.len() + body.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&DISK_FORMAT.to_le_bytes());
    out.extend_from_slice(&(key.len() as u32).to_le_bytes());
    for w in key {
        out.extend_from_slice(&w.to_le_bytes());
    }
    out.extend_from_slice(&(body.len() as u64).to_le_bytes());
    out.extend_from_slice(&body);
    let sum = checksum(&out);
    out.extend_from_slice(&sum.to_le_bytes());
    out
}

/// Decode a cache file for `key`; the reason when it is not one.
fn decode_file(bytes: &[u8], key: &[u64], name: &str) -> Result<ContactTable, String> {
    let n = bytes.len();
    if n < 32 || &bytes[..8] != MAGIC {
        return Err("not a railcurve contact-table cache file".into());
    }
    let word = |at: usize| -> Option<u64> {
        let b: [u8; 8] = bytes.get(at..at + 8)?.try_into().ok()?;
        Some(u64::from_le_bytes(b))
    };
    let sum = word(n - 8).ok_or("truncated")?;
    if checksum(&bytes[..n - 8]) != sum {
        return Err("checksum mismatch (damaged or truncated)".into());
    }
    let half = |at: usize| -> Option<u32> {
        let b: [u8; 4] = bytes.get(at..at + 4)?.try_into().ok()?;
        Some(u32::from_le_bytes(b))
    };
    let format = half(8).ok_or("truncated")?;
    if format != DISK_FORMAT {
        return Err(format!(
            "cache format {format}, this build uses {DISK_FORMAT}"
        ));
    }
    let len = half(12).ok_or("truncated")? as usize;
    let stored: Option<Vec<u64>> = (0..len).map(|i| word(16 + 8 * i)).collect();
    if stored.as_deref() != Some(key) {
        return Err("written for other profiles or options (key mismatch)".into());
    }
    let at = 16 + 8 * len;
    let body_len = word(at).ok_or("truncated")? as usize;
    let body = bytes
        .get(at + 8..n - 8)
        .filter(|b| b.len() == body_len)
        .ok_or("table length mismatch")?;
    ContactTable::from_bytes(body, name).map_err(|e| e.to_string())
}

/// Write `bytes` to `path` atomically: a temporary file in the same directory, renamed.
fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path.parent().unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)?;
    static COUNTER: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let tmp = dir.join(format!(
        ".tmp-{}-{}-{}",
        std::process::id(),
        COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
        path.file_name()
            .map_or_else(String::new, |f| f.to_string_lossy().into_owned())
    ));
    let result = std::fs::write(&tmp, bytes).and_then(|()| std::fs::rename(&tmp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

impl TableCache {
    /// An empty cache in memory only.
    pub fn new() -> Self {
        Self::default()
    }

    /// An empty cache backed by the directory `dir` (created when first written; module docs).
    pub fn with_disk(dir: impl Into<PathBuf>) -> Self {
        Self {
            inner: Arc::new(Inner {
                disk: Some(dir.into()),
                ..Inner::default()
            }),
        }
    }

    /// The command line's cache: backed by [`default_cache_dir`] unless `enabled` is `false`,
    /// [`CACHE_SWITCH_ENV`] switches it off, or no directory is known; warnings are printed to
    /// standard error as they arise (`warning: ...`) as well as kept.
    pub fn from_env(enabled: bool) -> Self {
        let disk = (enabled && disk_cache_enabled_by_env())
            .then(default_cache_dir)
            .flatten();
        Self {
            inner: Arc::new(Inner {
                disk,
                print_warnings: true,
                ..Inner::default()
            }),
        }
    }

    /// The disk directory, if the cache has one.
    pub fn disk_dir(&self) -> Option<&Path> {
        self.inner.disk.as_deref()
    }

    /// The cache file a table of these specs would have (`None` without a disk directory).
    /// The error is the profile message.
    pub fn file_for(
        &self,
        wheel: &ProfileSpec,
        rail: &ProfileSpec,
        track: &TrackGeometry,
        wheelset: &WheelsetGeometryParams,
        options: &TableOptions,
    ) -> Result<Option<PathBuf>, String> {
        self.file_for_with(
            wheel,
            rail,
            &PairImport::default(),
            track,
            wheelset,
            options,
        )
    }

    /// [`Self::file_for`] with plain-text profile files read through `import`.
    pub fn file_for_with(
        &self,
        wheel: &ProfileSpec,
        rail: &ProfileSpec,
        import: &PairImport,
        track: &TrackGeometry,
        wheelset: &WheelsetGeometryParams,
        options: &TableOptions,
    ) -> Result<Option<PathBuf>, String> {
        let req = Self::request(wheel, rail, import, track, wheelset, options)?;
        Ok(self.disk_dir().map(|d| file_of(d, &req.key)))
    }

    fn request(
        wheel: &ProfileSpec,
        rail: &ProfileSpec,
        import: &PairImport,
        track: &TrackGeometry,
        wheelset: &WheelsetGeometryParams,
        options: &TableOptions,
    ) -> Result<Request, String> {
        // The switches that take effect: a named profile or a SIMPACK file ignores them.
        let applied = |spec: &ProfileSpec, o: ImportOptions| {
            if spec.takes_import_options() {
                o
            } else {
                ImportOptions::default()
            }
        };
        let import = PairImport {
            wheel: applied(wheel, import.wheel),
            rail: applied(rail, import.rail),
        };
        let w = wheel
            .build_with(ProfileKind::Wheel, import.wheel)
            .map_err(|e| e.to_string())?;
        let r = rail
            .build_with(ProfileKind::Rail, import.rail)
            .map_err(|e| e.to_string())?;
        let key = content_key(&w, &r, &import, track, wheelset, options);
        Ok(Request {
            wheel: w,
            rail: r,
            key,
        })
    }

    fn count(&self, f: impl FnOnce(&mut CacheStatistics)) {
        if let Ok(mut s) = self.inner.stats.lock() {
            f(&mut s);
        }
    }

    fn warn(&self, message: String) {
        if self.inner.print_warnings {
            eprintln!("warning: {message}");
        }
        if let Ok(mut w) = self.inner.warnings.lock() {
            w.push(message);
        }
    }

    /// The table of `wheel` on `rail` (built from the specs, then looked up by content in
    /// memory, then on disk, built on a miss). The error is the profile or geometry message.
    pub fn table(
        &self,
        wheel: &ProfileSpec,
        rail: &ProfileSpec,
        track: &TrackGeometry,
        wheelset: &WheelsetGeometryParams,
        options: &TableOptions,
    ) -> Result<Arc<ContactTable>, String> {
        self.table_with(
            wheel,
            rail,
            &PairImport::default(),
            track,
            wheelset,
            options,
        )
    }

    /// [`Self::table`] with plain-text profile files converted by `import` as they are read
    /// (the switches are part of the key).
    pub fn table_with(
        &self,
        wheel: &ProfileSpec,
        rail: &ProfileSpec,
        import: &PairImport,
        track: &TrackGeometry,
        wheelset: &WheelsetGeometryParams,
        options: &TableOptions,
    ) -> Result<Arc<ContactTable>, String> {
        let req = Self::request(wheel, rail, import, track, wheelset, options)?;
        if let Some(t) = self
            .inner
            .tables
            .lock()
            .ok()
            .and_then(|c| c.get(&req.key).cloned())
        {
            self.count(|s| s.hits += 1);
            return Ok(t);
        }
        let name = format!(
            "contact_table[{} on {}]",
            req.wheel.label(),
            req.rail.label()
        );
        let file = self.disk_dir().map(|d| file_of(d, &req.key));
        let from_disk = file.as_deref().and_then(|f| match std::fs::read(f) {
            Ok(bytes) => match decode_file(&bytes, &req.key, &name) {
                Ok(t) => Some(t),
                Err(reason) => {
                    self.count(|s| s.disk_rejected += 1);
                    self.warn(format!(
                        "ignoring contact-table cache file {}: {reason}; rebuilding it",
                        f.display()
                    ));
                    None
                }
            },
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
            Err(e) => {
                self.warn(format!(
                    "cannot read contact-table cache file {}: {e}; building the table",
                    f.display()
                ));
                None
            }
        });
        let t = match from_disk {
            Some(t) => {
                self.count(|s| s.disk_hits += 1);
                Arc::new(t)
            }
            None => {
                let t = Arc::new(
                    ContactTable::build(&req.wheel, &req.rail, track, wheelset, options)
                        .map_err(|e| e.to_string())?,
                );
                self.count(|s| s.built += 1);
                if let Some(f) = &file {
                    match write_atomically(f, &encode_file(&req.key, &t)) {
                        Ok(()) => self.count(|s| s.disk_writes += 1),
                        Err(e) => self.warn(format!(
                            "cannot write contact-table cache file {}: {e} (the table is used, not kept)",
                            f.display()
                        )),
                    }
                }
                t
            }
        };
        if let Ok(mut c) = self.inner.tables.lock() {
            c.insert(req.key, t.clone());
        }
        Ok(t)
    }

    /// Tables built and requests served so far.
    pub fn statistics(&self) -> CacheStatistics {
        self.inner.stats.lock().map(|s| *s).unwrap_or_default()
    }

    /// The warnings so far (damaged cache files, unwritable directory).
    pub fn warnings(&self) -> Vec<String> {
        self.inner
            .warnings
            .lock()
            .map(|w| w.clone())
            .unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The same profiles give the same table from the cache (one build); a profile file whose
    /// content changes between two requests is a different profile (a second build), even
    /// though its path — the spec — is the same.
    #[test]
    fn tables_are_keyed_by_content_not_by_name() {
        let cache = TableCache::new();
        let (t, w) = (TrackGeometry::default(), WheelsetGeometryParams::default());
        let o = TableOptions::default();
        let spec = |s: &str| s.parse::<ProfileSpec>().unwrap();
        let a = cache
            .table(&spec("aar-1in20"), &spec("worn-aar"), &t, &w, &o)
            .unwrap();
        let b = cache
            .table(&spec("aar-1in20"), &spec("worn-aar"), &t, &w, &o)
            .unwrap();
        assert!(Arc::ptr_eq(&a, &b));
        assert_eq!(
            cache.statistics(),
            CacheStatistics {
                built: 1,
                hits: 1,
                ..CacheStatistics::default()
            }
        );

        let dir = std::env::temp_dir().join(format!("railcurve-cache-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("wheel.txt");
        let cone = |lambda: f64| -> String {
            (0..=100)
                .map(|k| {
                    let y = -60.0 + 1.2 * k as f64; // mm, + toward the flange back
                    format!("{y} {}\n", lambda * y)
                })
                .collect()
        };
        std::fs::write(&file, cone(0.05)).unwrap();
        let fs = spec(file.to_str().unwrap());
        let knife = spec("knife-edge");
        let t1 = cache.table(&fs, &knife, &t, &w, &o).unwrap();
        std::fs::write(&file, cone(0.10)).unwrap();
        let t2 = cache.table(&fs, &knife, &t, &w, &o).unwrap();
        assert!(!Arc::ptr_eq(&t1, &t2), "edited file must not hit the cache");
        assert_eq!(cache.statistics().built, 3);
        let _ = std::fs::remove_dir_all(&dir);
    }
}

#[cfg(test)]
mod disk_tests {
    use super::*;

    fn temp_dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!(
            "railcurve-table-cache-{}-{name}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    fn spec(s: &str) -> ProfileSpec {
        s.parse().unwrap()
    }

    fn options() -> TableOptions {
        TableOptions {
            y_min: -0.01,
            y_max: 0.01,
            step: 1e-4,
            ..TableOptions::default()
        }
    }

    fn get(cache: &TableCache, o: &TableOptions) -> Arc<ContactTable> {
        let (t, w) = (TrackGeometry::default(), WheelsetGeometryParams::default());
        cache
            .table(&spec("aar-1in20"), &spec("worn-aar"), &t, &w, o)
            .unwrap()
    }

    fn same_lookups(a: &ContactTable, b: &ContactTable) {
        assert_eq!(a.samples(), b.samples());
        let (lo, hi) = a.y_range();
        for k in 0..=500 {
            let y = lo + (hi - lo) * k as f64 / 500.0;
            assert_eq!(a.evaluate(y), b.evaluate(y), "y = {y}");
        }
    }

    /// A second cache on the same directory (a second process) reads the table instead of
    /// building it, and every lookup is bit-identical (tolerance 0); no temporary file is left.
    #[test]
    fn disk_round_trip_gives_identical_lookups() {
        let dir = temp_dir("round-trip");
        let o = options();
        let first = TableCache::with_disk(&dir);
        let built = get(&first, &o);
        assert_eq!(first.statistics().built, 1);
        assert_eq!(first.statistics().disk_writes, 1);
        let second = TableCache::with_disk(&dir);
        let read = get(&second, &o);
        let s = second.statistics();
        assert_eq!((s.built, s.disk_hits, s.disk_rejected), (0, 1, 0));
        same_lookups(&built, &read);
        assert_eq!(read.name(), built.name());
        let files: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(files.len(), 1, "{files:?}");
        assert!(files[0].starts_with("contact-table-"), "{files:?}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// A damaged file (a flipped byte, a truncation, garbage, an empty file) or one written for
    /// another key is ignored with a warning and rebuilt, and the rebuilt table is the right
    /// one; the file is then replaced by a good one.
    #[test]
    fn damaged_or_foreign_files_are_rebuilt() {
        let dir = temp_dir("damaged");
        let o = options();
        let reference = get(&TableCache::with_disk(&dir), &o);
        let (t, w) = (TrackGeometry::default(), WheelsetGeometryParams::default());
        let file = TableCache::with_disk(&dir)
            .file_for(&spec("aar-1in20"), &spec("worn-aar"), &t, &w, &o)
            .unwrap()
            .unwrap();
        let good = std::fs::read(&file).unwrap();
        let mut flipped = good.clone();
        flipped[good.len() / 2] ^= 0x10;
        // A valid file for other options under this name: a key mismatch.
        let other = TableOptions { step: 2e-4, ..o };
        get(&TableCache::with_disk(&dir), &other);
        let other_file = TableCache::with_disk(&dir)
            .file_for(&spec("aar-1in20"), &spec("worn-aar"), &t, &w, &other)
            .unwrap()
            .unwrap();
        let foreign = std::fs::read(&other_file).unwrap();
        for damaged in [
            flipped,
            good[..good.len() - 100].to_vec(),
            b"not a table".to_vec(),
            Vec::new(),
            foreign,
        ] {
            std::fs::write(&file, &damaged).unwrap();
            let cache = TableCache::with_disk(&dir);
            let table = get(&cache, &o);
            let s = cache.statistics();
            assert_eq!((s.disk_rejected, s.built, s.disk_writes), (1, 1, 1));
            assert_eq!(cache.warnings().len(), 1);
            assert!(
                cache.warnings()[0].contains("rebuilding"),
                "{:?}",
                cache.warnings()
            );
            same_lookups(&reference, &table);
            assert_eq!(std::fs::read(&file).unwrap(), good, "the good file is back");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// The key, and so the file, changes with one profile point, with each option and with the
    /// track; a directory that cannot be written costs a warning, not the table.
    #[test]
    fn key_follows_content_and_unwritable_dir_only_warns() {
        let dir = temp_dir("keys");
        std::fs::create_dir_all(&dir).unwrap();
        let profile = dir.join("wheel.txt");
        let write = |last_z: f64| {
            let mut text: String = (0..=100)
                .map(|k| {
                    let y = -60.0 + 1.2 * k as f64;
                    format!("{y} {}\n", 0.05 * y)
                })
                .collect();
            text.push_str(&format!("61.2 {last_z}\n"));
            std::fs::write(&profile, text).unwrap();
        };
        let cache = TableCache::with_disk(dir.join("cache"));
        let (t, w) = (TrackGeometry::default(), WheelsetGeometryParams::default());
        let o = options();
        let wheel = spec(profile.to_str().unwrap());
        let file = |wheel: &ProfileSpec, t: &TrackGeometry, o: &TableOptions| {
            cache
                .file_for(wheel, &spec("knife-edge"), t, &w, o)
                .unwrap()
                .unwrap()
        };
        write(3.06);
        let base = file(&wheel, &t, &o);
        write(3.0600001);
        let moved = file(&wheel, &t, &o);
        assert_ne!(base, moved, "one profile point");
        let mut seen = vec![base, moved];
        let variants = [
            TableOptions { step: 5e-5, ..o },
            TableOptions { y_max: 0.012, ..o },
            TableOptions {
                scan_step: 2e-4,
                ..o
            },
            TableOptions {
                separation: 2e-3,
                ..o
            },
            TableOptions {
                flange_angle: 0.7,
                ..o
            },
            TableOptions {
                kinematics: RollKinematics::NoLateralShift,
                ..o
            },
        ];
        for v in variants {
            seen.push(file(&wheel, &t, &v));
        }
        seen.push(file(&wheel, &TrackGeometry { gauge: 1.4351, ..t }, &o));
        for gauge_reference in [
            GaugeReference::Origin,
            GaugeReference::Point { y: 0.03, z: -0.014 },
            GaugeReference::Point {
                y: 0.03,
                z: -0.0141,
            },
        ] {
            seen.push(file(
                &wheel,
                &TrackGeometry {
                    gauge_reference,
                    ..t
                },
                &o,
            ));
        }
        let n = seen.len();
        seen.sort();
        seen.dedup();
        assert_eq!(seen.len(), n, "every change gives another file");

        // A file where the directory should be: the cache cannot be written.
        let blocked = dir.join("blocked");
        std::fs::write(&blocked, b"x").unwrap();
        let cache = TableCache::with_disk(&blocked);
        get(&cache, &o);
        let s = cache.statistics();
        assert_eq!((s.built, s.disk_writes), (1, 0));
        let warnings = cache.warnings();
        assert!(
            warnings.iter().any(|w| w.contains("cannot write")),
            "{warnings:?}"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// The import switches are part of the key: a symmetric plain-text wheel read mirrored has
    /// bit-for-bit the same points, yet gets its own file; switches that do not apply (the rail
    /// switches on a knife edge, which is no file) leave the key alone.
    #[test]
    fn import_switches_are_part_of_the_key() {
        let dir = temp_dir("import-keys");
        std::fs::create_dir_all(&dir).unwrap();
        let profile = dir.join("symmetric.txt");
        // y = ±0.6, ±1.8, … ±59.4 mm: the products are exact negatives of each other, and no
        // knot sits at y = 0 (whose mirror would be −0.0, another bit pattern).
        let text: String = (-50..50)
            .map(|j: i32| {
                let y = 0.6 * f64::from(2 * j + 1);
                format!("{y} {}\n", 1e-3 * y * y)
            })
            .collect();
        std::fs::write(&profile, text).unwrap();
        let wheel = spec(profile.to_str().unwrap());
        let cache = TableCache::with_disk(dir.join("cache"));
        let (t, w, o) = (
            TrackGeometry::default(),
            WheelsetGeometryParams::default(),
            options(),
        );
        let mirrored = PairImport {
            wheel: ImportOptions {
                mirror_y: true,
                flip_z: false,
            },
            ..PairImport::default()
        };
        let plain = wheel.build(ProfileKind::Wheel).unwrap();
        let read = wheel
            .build_with(ProfileKind::Wheel, mirrored.wheel)
            .unwrap();
        let bits = |p: &Profile| -> Vec<(u64, u64)> {
            p.points()
                .iter()
                .map(|(y, z)| (y.to_bits(), z.to_bits()))
                .collect()
        };
        assert_eq!(
            bits(&plain),
            bits(&read),
            "a symmetric profile mirrors onto itself"
        );
        let file = |import: &PairImport| {
            cache
                .file_for_with(&wheel, &spec("knife-edge"), import, &t, &w, &o)
                .unwrap()
                .unwrap()
        };
        let base = file(&PairImport::default());
        assert_ne!(base, file(&mirrored));
        let rail_only = PairImport {
            rail: ImportOptions {
                mirror_y: true,
                flip_z: true,
            },
            ..PairImport::default()
        };
        assert_eq!(base, file(&rail_only), "knife-edge takes no switches");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
