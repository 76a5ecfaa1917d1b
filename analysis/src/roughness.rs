//! Monte Carlo curve entry over random track: the distribution of the leading outer wheel's
//! peak lateral force, peak L/V and peak flanging-wheel work over `N` realisations of the FRA
//! alignment spectrum of a track class and of the friction coefficient.
//!
//! Realisation `i` of a study with seed `S` draws its irregularity seed and its friction
//! coefficient from SplitMix64 seeded with `S + i·φ` (φ = 2⁶⁴/golden ratio), so it depends on
//! `(S, i)` alone: the realisations are the same whether one process runs them on rayon's pool
//! ([`run`]), a Slurm job array runs them by [`crate::shard::Shard`], or Dask runs them one task
//! each, and the summaries are bit for bit the same.
//!
//! The friction coefficient is uniform on `[μ_min, μ_max]` (a fixed value when they are equal).
//! The alignment is the FRA spectrum of the class synthesised as a sum of cosines over a
//! wavelength band (`runtime::track::spectrum`); both rails move together (no gauge variation).
//!
//! # Summary statistics
//!
//! Percentiles interpolate linearly between order statistics (Hyndman & Fan's definition 7,
//! NumPy's and R's default). The 95 % confidence interval of a percentile is distribution-free:
//! the order statistics at ranks `n p ∓ 1.96 √(n p (1 − p))` (the normal approximation of the
//! binomial count below the quantile; Conover, *Practical Nonparametric Statistics*, §3.2).
//! The convergence check compares the 95th percentile of the first half of the realisations
//! with that of all of them, and the width of its confidence interval with its value: both
//! within [`CONVERGENCE_TOLERANCE`] say that `N` is enough for the 95th percentile. Runs that did
//! not complete are counted and left out of the statistics (their numbers are not results).

use crate::setup::{SetupError, SetupSpec, TableCache};
use crate::simulate::{CurveEntry, SimulateError};
use railcurve_runtime::track::spectrum::{FraClass, SplitMix64, SyntheticIrregularity};
use railcurve_runtime::track::TrackError;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Largest number of realisations of one study.
pub const MAX_REALISATIONS: usize = 1_000_000;

/// Relative tolerance of the convergence check of the 95th percentile (module docs).
pub const CONVERGENCE_TOLERANCE: f64 = 0.05;

/// The wavelength band of the synthetic alignment, m (the band of the FRA fits that matters
/// for curving: below 1.5 m the wheel filters it out, above 150 m it is track geometry).
pub const BAND_M: (f64, f64) = (1.5, 150.0);

/// Cosines of the synthetic alignment.
pub const COMPONENTS: usize = 200;

/// A Monte Carlo curve-entry study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RoughnessStudy {
    /// The curve entry every realisation drives.
    pub entry: CurveEntry,
    /// FRA track class of the alignment spectrum.
    pub fra_class: FraClass,
    /// Wavelength band of the synthesis, m.
    pub band_m: (f64, f64),
    /// Cosines of the synthesis.
    pub components: usize,
    /// Friction coefficient range `(min, max)`, uniform.
    pub mu: (f64, f64),
    /// Number of realisations `N`.
    pub realisations: usize,
    /// Seed of the study.
    pub seed: u64,
}

/// Bad input to a study (a run that does not complete is a [`Realisation`] status instead).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RoughnessError {
    /// A setting is out of range.
    #[error("{0}")]
    Invalid(String),
    /// The model could not be set up (for a realisation's friction coefficient, too).
    #[error(transparent)]
    Setup(#[from] SetupError),
    /// The irregularity could not be synthesised.
    #[error("irregularity: {0}")]
    Track(#[from] TrackError),
    /// The simulation rejected its input.
    #[error(transparent)]
    Simulate(#[from] SimulateError),
}

/// One realisation's outcome.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Realisation {
    /// Realisation number `0..N`.
    pub index: usize,
    /// Seed of its irregularity's random phases.
    pub irregularity_seed: u64,
    /// Its friction coefficient.
    pub mu: f64,
    /// Whether the integration reached the end of the route.
    pub completed: bool,
    /// How the integration ended, in words.
    pub status: String,
    /// Peak lateral force of the leading outer wheel on the rail, N (`None` unless completed).
    pub peak_lateral_force_n: Option<f64>,
    /// Peak L/V of the leading outer wheel (`None` unless completed).
    pub peak_l_over_v: Option<f64>,
    /// Peak work at the flanging wheel, N (`None` unless completed).
    pub peak_flanging_work_n: Option<f64>,
    /// Integration steps.
    pub steps: usize,
}

/// Percentiles of one metric.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Percentiles {
    /// Median.
    pub p50: f64,
    /// 90th percentile.
    pub p90: f64,
    /// 95th percentile.
    pub p95: f64,
    /// 99th percentile.
    pub p99: f64,
    /// Largest value.
    pub max: f64,
}

/// The distribution of one metric over the completed realisations.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MetricSummary {
    /// Metric name (a column of the realisation table).
    pub name: String,
    /// Unit.
    pub unit: String,
    /// Completed realisations it is computed from.
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (0 for one value).
    pub std: f64,
    /// Percentiles.
    pub percentiles: Percentiles,
    /// Distribution-free 95 % confidence interval of the 95th percentile (module docs).
    pub p95_ci: (f64, f64),
    /// 95th percentile of the first half of the realisations (by number).
    pub p95_first_half: Option<f64>,
    /// 95th percentile against the number of realisations: `(n, p95 of realisations 0..n)` for
    /// n = N/8, N/4, N/2, N (those with at least 2 completed runs).
    pub p95_against_n: Vec<(usize, f64)>,
    /// `|p95(first half) − p95| / |p95|`.
    pub p95_change_rel: Option<f64>,
    /// Half-width of the confidence interval over `|p95|`.
    pub p95_ci_rel: f64,
    /// Both within [`CONVERGENCE_TOLERANCE`].
    pub converged: bool,
}

/// The report of a study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RoughnessReport {
    /// The study.
    pub study: RoughnessStudy,
    /// Every realisation, by number.
    pub realisations: Vec<Realisation>,
    /// Realisations that completed.
    pub completed: usize,
    /// Realisations that did not (left out of the statistics).
    pub failed: usize,
    /// Per metric: peak lateral force, peak L/V, peak flanging work.
    pub metrics: Vec<MetricSummary>,
}

impl RoughnessStudy {
    /// Check the settings.
    pub fn validate(&self) -> Result<(), RoughnessError> {
        let bad = |m: String| Err(RoughnessError::Invalid(m));
        if !(1..=MAX_REALISATIONS).contains(&self.realisations) {
            return bad(format!(
                "--realisations {}: choose 1 to {MAX_REALISATIONS}",
                self.realisations
            ));
        }
        let (a, b) = self.mu;
        if !(a.is_finite() && b.is_finite() && a > 0.0 && a <= b && b <= 2.0) {
            return bad(format!(
                "--mu-range {a}:{b}: give MIN:MAX with 0 < MIN ≤ MAX ≤ 2 (or one value)"
            ));
        }
        let (l0, l1) = self.band_m;
        if !(l0.is_finite() && l1.is_finite() && l0 > 0.0 && l0 < l1) {
            return bad(format!(
                "wavelength band {l0}..{l1} m: give 0 < shortest < longest"
            ));
        }
        if !(1..=100_000).contains(&self.components) {
            return bad(format!("{} cosines: choose 1 to 100000", self.components));
        }
        Ok(())
    }

    /// The irregularity seed and friction coefficient of realisation `index` (module docs).
    pub fn draw(&self, index: usize) -> (u64, f64) {
        let mut rng = SplitMix64::new(
            self.seed
                .wrapping_add((index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)),
        );
        let irregularity_seed = rng.next_u64();
        let (a, b) = self.mu;
        let mu = if a == b {
            a
        } else {
            a + (b - a) * rng.next_f64()
        };
        (irregularity_seed, mu)
    }

    /// The fingerprint of the study on `setup`: shards of one run carry the same one.
    pub fn fingerprint(&self, setup: &SetupSpec) -> String {
        let e = &self.entry;
        let text = format!(
            "roughness|{}|{:?}|{}|{:?}|{}|{:?}|{}|{}",
            setup.fingerprint(),
            [
                e.tangent_m,
                e.spiral_m,
                e.curve_m,
                e.curvature,
                e.cant,
                e.speed,
                e.output_every_m
            ]
            .map(f64::to_bits),
            self.fra_class.number(),
            [self.band_m.0, self.band_m.1, self.mu.0, self.mu.1].map(f64::to_bits),
            self.components,
            self.realisations,
            self.seed,
            "v1"
        );
        format!("{:016x}", crate::setup::fnv1a(text.as_bytes()))
    }
}

/// Run realisation `index` of `study` on `setup`.
pub fn run_realisation(
    setup: &SetupSpec,
    cache: &TableCache,
    study: &RoughnessStudy,
    index: usize,
) -> Result<Realisation, RoughnessError> {
    let (irregularity_seed, mu) = study.draw(index);
    let a = setup.clone().contact("mu", &mu.to_string()).build(cache)?;
    let irr = SyntheticIrregularity::fra_alignment(
        study.fra_class,
        study.band_m.0,
        study.band_m.1,
        study.components,
        irregularity_seed,
    )?;
    let run = a.curve_entry(&study.entry, Some(&irr))?;
    let ok = run.completed();
    let keep = |x: Option<f64>| x.filter(|v| ok && v.is_finite());
    Ok(Realisation {
        index,
        irregularity_seed,
        mu,
        completed: ok,
        status: run.status.to_string(),
        peak_lateral_force_n: keep(run.peak_lead_outer_force_n()),
        peak_l_over_v: keep(run.peak_lead_outer_l_over_v()),
        peak_flanging_work_n: keep(run.peak_flanging_work_n()),
        steps: run.statistics.steps,
    })
}

/// Run the realisations `indices` of `study` in parallel (rayon), in the order given.
pub fn run_selection(
    setup: &SetupSpec,
    cache: &TableCache,
    study: &RoughnessStudy,
    indices: &[usize],
) -> Result<Vec<Realisation>, RoughnessError> {
    run_selection_with(setup, cache, study, indices, &|_| {})
}

/// [`run_selection`], calling `on_done` after each realisation finishes (for progress).
pub fn run_selection_with(
    setup: &SetupSpec,
    cache: &TableCache,
    study: &RoughnessStudy,
    indices: &[usize],
    on_done: &(dyn Fn(&Realisation) + Sync),
) -> Result<Vec<Realisation>, RoughnessError> {
    study.validate()?;
    if let Some(i) = indices.iter().find(|&&i| i >= study.realisations) {
        return Err(RoughnessError::Invalid(format!(
            "realisation {i} is not one of this study's {}",
            study.realisations
        )));
    }
    // Set the model up once before the parallel part, so that bad input is one error.
    setup.build(cache)?;
    indices
        .par_iter()
        .map(|&i| {
            let r = run_realisation(setup, cache, study, i)?;
            on_done(&r);
            Ok(r)
        })
        .collect()
}

/// Run the whole study on one machine and summarise it.
pub fn run(
    setup: &SetupSpec,
    cache: &TableCache,
    study: &RoughnessStudy,
) -> Result<RoughnessReport, RoughnessError> {
    let all: Vec<usize> = (0..study.realisations).collect();
    let r = run_selection(setup, cache, study, &all)?;
    summarize(study, r)
}

/// Percentile `p` (0–100) of sorted `x` by linear interpolation between order statistics
/// (Hyndman & Fan definition 7, NumPy's default). `x` must be non-empty and sorted.
pub fn percentile_sorted(x: &[f64], p: f64) -> f64 {
    let h = (x.len() - 1) as f64 * p / 100.0;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(x.len() - 1);
    x[lo] + (h - lo as f64) * (x[hi] - x[lo])
}

/// The distribution-free 95 % confidence interval of percentile `p` of sorted `x` (module docs).
pub fn percentile_ci_sorted(x: &[f64], p: f64) -> (f64, f64) {
    let n = x.len() as f64;
    let q = p / 100.0;
    let half = 1.96 * (n * q * (1.0 - q)).sqrt();
    // 1-based ranks, clamped to the sample.
    let lo = ((n * q - half).floor() as isize).clamp(1, x.len() as isize) as usize;
    let hi = ((n * q + half).ceil() as isize + 1).clamp(1, x.len() as isize) as usize;
    (x[lo - 1], x[hi - 1])
}

fn sorted(v: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = v.collect();
    v.sort_by(f64::total_cmp);
    v
}

/// Summarise the realisations of `study` (all of them, any order; sorted by number here).
pub fn summarize(
    study: &RoughnessStudy,
    mut realisations: Vec<Realisation>,
) -> Result<RoughnessReport, RoughnessError> {
    realisations.sort_by_key(|r| r.index);
    let complete: Vec<usize> = realisations.iter().map(|r| r.index).collect();
    if complete != (0..study.realisations).collect::<Vec<_>>() {
        return Err(RoughnessError::Invalid(format!(
            "{} realisations given for a study of {}, or some twice: every realisation 0..{} exactly once is needed",
            realisations.len(),
            study.realisations,
            study.realisations
        )));
    }
    type Get = fn(&Realisation) -> Option<f64>;
    let metrics: [(&str, &str, Get); 3] = [
        ("peak_lateral_force_n", "N", |r| r.peak_lateral_force_n),
        ("peak_l_over_v", "-", |r| r.peak_l_over_v),
        ("peak_flanging_work_n", "N", |r| r.peak_flanging_work_n),
    ];
    let mut out = Vec::new();
    for (name, unit, get) in metrics {
        let all = sorted(realisations.iter().filter_map(get));
        if all.is_empty() {
            continue;
        }
        let n = all.len();
        let mean = all.iter().sum::<f64>() / n as f64;
        let std = if n > 1 {
            (all.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
        } else {
            0.0
        };
        let pc = |p| percentile_sorted(&all, p);
        let percentiles = Percentiles {
            p50: pc(50.0),
            p90: pc(90.0),
            p95: pc(95.0),
            p99: pc(99.0),
            max: all[n - 1],
        };
        let p95_of_first = |m: usize| {
            let s = sorted(realisations[..m].iter().filter_map(get));
            (s.len() >= 2).then(|| percentile_sorted(&s, 95.0))
        };
        let big_n = study.realisations;
        let mut p95_against_n = Vec::new();
        for m in [big_n / 8, big_n / 4, big_n / 2, big_n] {
            if m >= 2 && p95_against_n.last().is_none_or(|(k, _)| *k != m) {
                if let Some(p) = p95_of_first(m) {
                    p95_against_n.push((m, p));
                }
            }
        }
        let p95_first_half = p95_of_first(big_n / 2);
        let scale = percentiles.p95.abs().max(f64::MIN_POSITIVE);
        let p95_change_rel = p95_first_half.map(|h| (h - percentiles.p95).abs() / scale);
        let p95_ci = percentile_ci_sorted(&all, 95.0);
        let p95_ci_rel = 0.5 * (p95_ci.1 - p95_ci.0) / scale;
        out.push(MetricSummary {
            name: name.into(),
            unit: unit.into(),
            n,
            mean,
            std,
            percentiles,
            p95_ci,
            p95_first_half,
            p95_against_n,
            p95_change_rel,
            p95_ci_rel,
            converged: p95_change_rel.is_some_and(|c| c <= CONVERGENCE_TOLERANCE)
                && p95_ci_rel <= CONVERGENCE_TOLERANCE,
        });
    }
    let completed = realisations.iter().filter(|r| r.completed).count();
    Ok(RoughnessReport {
        study: study.clone(),
        failed: realisations.len() - completed,
        completed,
        realisations,
        metrics: out,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Definition-7 percentiles of 1..=10 (NumPy: `np.percentile(np.arange(1, 11), p)` gives
    /// 5.5, 9.1, 9.55, 9.91): exact to rounding.
    #[test]
    fn percentiles_are_numpys_default() {
        let x: Vec<f64> = (1..=10).map(f64::from).collect();
        for (p, want) in [
            (50.0, 5.5),
            (90.0, 9.1),
            (95.0, 9.55),
            (99.0, 9.91),
            (0.0, 1.0),
            (100.0, 10.0),
        ] {
            assert!((percentile_sorted(&x, p) - want).abs() < 1e-12, "p{p}");
        }
        assert_eq!(percentile_sorted(&[3.0], 95.0), 3.0);
        // The 95 % interval of the median of 100 values spans ranks 50 ∓ 9.8 → 40 and 61.
        let y: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!(percentile_ci_sorted(&y, 50.0), (40.0, 61.0));
    }

    fn study(n: usize) -> RoughnessStudy {
        RoughnessStudy {
            entry: CurveEntry {
                tangent_m: 5.0,
                spiral_m: 10.0,
                curve_m: 10.0,
                curvature: 1.0 / 175.0,
                cant: 0.1,
                speed: 13.0,
                output_every_m: 0.5,
            },
            fra_class: FraClass::Class4,
            band_m: BAND_M,
            components: COMPONENTS,
            mu: (0.3, 0.5),
            realisations: n,
            seed: 7,
        }
    }

    /// Draws depend on the seed and the number alone; friction stays in its range.
    #[test]
    fn draws_are_per_realisation() {
        let s = study(100);
        let d: Vec<(u64, f64)> = (0..100).map(|i| s.draw(i)).collect();
        assert!(d.iter().all(|(_, mu)| (0.3..0.5).contains(mu)));
        assert_eq!(d[37], study(5).draw(37));
        let mut seeds: Vec<u64> = d.iter().map(|x| x.0).collect();
        seeds.sort_unstable();
        seeds.dedup();
        assert_eq!(seeds.len(), 100);
        let mut fixed = study(3);
        fixed.mu = (0.4, 0.4);
        assert_eq!(fixed.draw(2).1, 0.4);
    }

    #[test]
    fn bad_settings_name_the_flag() {
        let mut s = study(0);
        assert!(s
            .validate()
            .unwrap_err()
            .to_string()
            .contains("--realisations 0"));
        s.realisations = 4;
        s.mu = (0.5, 0.3);
        assert!(s
            .validate()
            .unwrap_err()
            .to_string()
            .contains("--mu-range 0.5:0.3"));
    }

    /// A summary needs every realisation once.
    #[test]
    fn summaries_need_every_realisation() {
        let r = |index| Realisation {
            index,
            irregularity_seed: 1,
            mu: 0.4,
            completed: index != 2,
            status: "completed".into(),
            peak_lateral_force_n: (index != 2).then_some(1e4 * (index + 1) as f64),
            peak_l_over_v: (index != 2).then_some(0.1),
            peak_flanging_work_n: (index != 2).then_some(100.0),
            steps: 10,
        };
        let s = study(4);
        assert!(summarize(&s, vec![r(0), r(1), r(3)]).is_err());
        assert!(summarize(&s, vec![r(0), r(1), r(1), r(3)]).is_err());
        let rep = summarize(&s, vec![r(3), r(1), r(2), r(0)]).unwrap();
        assert_eq!((rep.completed, rep.failed), (3, 1));
        let f = &rep.metrics[0];
        assert_eq!(f.n, 3);
        assert_eq!(f.percentiles.max, 4e4);
        assert_eq!(f.percentiles.p50, 2e4);
        assert!((f.mean - 7e4 / 3.0).abs() < 1e-9);
    }
}
