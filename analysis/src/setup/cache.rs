//! An explicit, content-keyed cache of contact-geometry tables.
//!
//! Building the table of a profile pair takes tens of milliseconds (a contact search at every
//! grid point), solving on it microseconds; studies that set up many designs on the same
//! profiles should build each table once. The cache is keyed by the *content* of what the table
//! depends on — the profiles' points (not their names or file paths: a profile file edited
//! between two runs is a different profile), their kind, built-in inclination and knife-edge
//! crown radius, the track and wheelset geometry and the grid options — compared exactly, bit
//! for bit. It is an object the caller owns and passes in (`TableCache::new()`, shared by
//! reference between threads), not hidden global state.

use railcurve_runtime::contact::geometry::{
    ContactTable, RollKinematics, TableOptions, TrackGeometry, WheelsetGeometryParams,
};
use railcurve_runtime::contact::profile::{Profile, ProfileKind, ProfileSpec};
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// Counters of a [`TableCache`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CacheStatistics {
    /// Tables built.
    pub built: usize,
    /// Requests served from the cache.
    pub hits: usize,
}

/// A cache of contact-geometry tables keyed by content (module docs).
#[derive(Debug, Default)]
pub struct TableCache {
    tables: Mutex<HashMap<Vec<u64>, Arc<ContactTable>>>,
    stats: Mutex<CacheStatistics>,
}

fn push_profile(key: &mut Vec<u64>, p: &Profile) {
    key.push(match p.kind() {
        ProfileKind::Wheel => 1,
        ProfileKind::Rail => 2,
    });
    key.push(p.built_in_inclination().to_bits());
    key.push(p.knife_edge_crown_radius().map_or(u64::MAX, f64::to_bits));
    let pts = p.points();
    key.push(pts.len() as u64);
    for (y, z) in pts {
        key.push(y.to_bits());
        key.push(z.to_bits());
    }
}

/// The content key of a table.
fn content_key(
    wheel: &Profile,
    rail: &Profile,
    track: &TrackGeometry,
    wheelset: &WheelsetGeometryParams,
    options: &TableOptions,
) -> Vec<u64> {
    let mut key = Vec::new();
    push_profile(&mut key, wheel);
    push_profile(&mut key, rail);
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
    key
}

impl TableCache {
    /// An empty cache.
    pub fn new() -> Self {
        Self::default()
    }

    /// The table of `wheel` on `rail` (built from the specs, then looked up by content, built
    /// on a miss). The error is the profile or geometry message.
    pub fn table(
        &self,
        wheel: &ProfileSpec,
        rail: &ProfileSpec,
        track: &TrackGeometry,
        wheelset: &WheelsetGeometryParams,
        options: &TableOptions,
    ) -> Result<Arc<ContactTable>, String> {
        let w = wheel.build(ProfileKind::Wheel).map_err(|e| e.to_string())?;
        let r = rail.build(ProfileKind::Rail).map_err(|e| e.to_string())?;
        let key = content_key(&w, &r, track, wheelset, options);
        if let Some(t) = self.tables.lock().ok().and_then(|c| c.get(&key).cloned()) {
            if let Ok(mut s) = self.stats.lock() {
                s.hits += 1;
            }
            return Ok(t);
        }
        let t = Arc::new(
            ContactTable::build(&w, &r, track, wheelset, options).map_err(|e| e.to_string())?,
        );
        if let Ok(mut c) = self.tables.lock() {
            c.insert(key, t.clone());
        }
        if let Ok(mut s) = self.stats.lock() {
            s.built += 1;
        }
        Ok(t)
    }

    /// Tables built and requests served so far.
    pub fn statistics(&self) -> CacheStatistics {
        self.stats.lock().map(|s| *s).unwrap_or_default()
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
        assert_eq!(cache.statistics(), CacheStatistics { built: 1, hits: 1 });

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
