//! Deterministic partitions of a study's tasks, for running one study as many processes (Slurm
//! job arrays, any batch system) or many Dask tasks.
//!
//! A study (a [`crate::sweep`], a [`crate::roughness`] Monte Carlo run) is cut into tasks
//! whose results do not depend on which process runs them, or on how many there are: each task
//! starts from nothing but its own inputs. Shard `I/N` owns the tasks whose number `t`
//! satisfies `t mod N = I` (round robin, so that neighbouring tasks — which cost about the same
//! — spread over the shards). The union of the `N` shards is the whole study, every task
//! exactly once, and the merged results are bit for bit those of the unsharded run.

use serde::{Deserialize, Serialize};
use std::fmt;

/// Largest number of shards of one run.
pub const MAX_SHARDS: usize = 100_000;

/// One share `index` of `count` of a study's tasks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Shard {
    /// Which share, `0..count`.
    pub index: usize,
    /// How many shares.
    pub count: usize,
}

/// A shard specification that cannot be used.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("--shard `{spec}`: {reason}")]
pub struct ShardError {
    /// What was given.
    pub spec: String,
    /// What is wrong and the fix.
    pub reason: String,
}

impl Shard {
    /// The whole study as one shard.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Shard `index` of `count`, checked.
    pub fn new(index: usize, count: usize) -> Result<Shard, ShardError> {
        let err = |reason: String| ShardError {
            spec: format!("{index}/{count}"),
            reason,
        };
        if count == 0 || count > MAX_SHARDS {
            return Err(err(format!("N must be 1 to {MAX_SHARDS}")));
        }
        if index >= count {
            return Err(err(format!(
                "I must be 0 to N − 1 = {} (shards count from 0, as Slurm's SLURM_ARRAY_TASK_ID \
                 does with --array=0-{})",
                count - 1,
                count - 1
            )));
        }
        Ok(Shard { index, count })
    }

    /// Parse `I/N` (e.g. `3/8`).
    pub fn parse(spec: &str) -> Result<Shard, ShardError> {
        let err = |reason: &str| ShardError {
            spec: spec.to_string(),
            reason: reason.to_string(),
        };
        let (i, n) = spec
            .split_once('/')
            .ok_or_else(|| err("expected I/N, e.g. `0/4` for the first of four shards"))?;
        let i: usize = i
            .trim()
            .parse()
            .map_err(|_| err("I must be a whole number ≥ 0"))?;
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| err("N must be a whole number ≥ 1"))?;
        Shard::new(i, n).map_err(|e| ShardError {
            spec: spec.to_string(),
            reason: e.reason,
        })
    }

    /// Whether task number `task` belongs to this shard.
    pub fn owns(&self, task: usize) -> bool {
        task % self.count == self.index
    }

    /// The numbers of this shard's tasks among `n_tasks`.
    pub fn tasks(&self, n_tasks: usize) -> Vec<usize> {
        (self.index..n_tasks).step_by(self.count).collect()
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shards of a partition are disjoint and cover every task once, for task counts that
    /// do and do not divide evenly (and more shards than tasks).
    #[test]
    fn shards_partition_the_tasks() {
        for n_tasks in [0, 1, 7, 16, 101] {
            for count in [1, 2, 3, 8, 200] {
                let mut seen = vec![0u32; n_tasks];
                for index in 0..count {
                    let s = Shard::new(index, count).unwrap();
                    for t in s.tasks(n_tasks) {
                        assert!(s.owns(t));
                        seen[t] += 1;
                    }
                }
                assert!(
                    seen.iter().all(|&c| c == 1),
                    "{n_tasks} tasks, {count} shards"
                );
            }
        }
    }

    #[test]
    fn bad_shards_name_the_fix() {
        assert_eq!(
            Shard::parse(" 2 / 4").unwrap(),
            Shard { index: 2, count: 4 }
        );
        let e = Shard::parse("4/4").unwrap_err().to_string();
        assert!(e.contains("`4/4`") && e.contains("0 to N − 1 = 3"), "{e}");
        for bad in ["4", "a/4", "1/0", "-1/4", "1/x"] {
            let e = Shard::parse(bad).unwrap_err().to_string();
            assert!(e.starts_with(&format!("--shard `{bad}`")), "{e}");
        }
    }
}
