//! # railcurve-report
//!
//! Writers of the analysis library's typed reports: CSV (RFC 4180 quoting), SVG line plots
//! (plotters), HTML indexes and markdown summaries. Every file is written atomically — to a
//! temporary file in the same folder, then renamed — so that an interrupted run never leaves a
//! half-written file behind. Non-converged cases are empty CSV cells and gaps in plots, never
//! numbers.
//!
//! One module per analysis report: [`sweep`] (with the resumable checkpoint), [`roughness`]
//! (the Monte Carlo curve-entry study), [`shard`] (shard files of sharded runs and their
//! merge), [`locus`],
//! [`simulate`], [`geometry`], [`creep_curve`] and [`kalker`] (the exact contact reference's
//! creep curves and coefficients), [`tradeoff`] (the `tradeoff` command's curves and region maps),
//! and [`studies`] (the baseline, parametric and tradeoff studies). The building blocks are
//! [`csv`], [`plot`], [`html`] (the index page, polyglot HTML5/XML), [`summary`] (markdown text
//! plus the checked findings, written as `summary.md` and shown on the index), [`markdown`]
//! (the summaries' markdown subset as HTML) and [`dir`] (a report folder that collects its
//! figures, tables and summary for the index).

#![warn(missing_docs)]

pub mod creep_curve;
pub mod csv;
pub mod dir;
pub mod fmu;
pub mod geometry;
pub mod html;
pub mod kalker;
pub mod locus;
pub mod markdown;
pub mod patch;
pub mod plot;
pub mod roughness;
pub mod shard;
pub mod simulate;
pub mod studies;
pub mod summary;
pub mod sweep;
pub mod text;
pub mod tradeoff;

pub use csv::{num, Csv};
pub use dir::{write_atomic, ReportDir};
pub use plot::{Plot, Series};
pub use summary::Summary;

/// Why a report could not be written.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A file or folder could not be written.
    #[error("cannot write `{path}`: {message}")]
    Io {
        /// The path.
        path: String,
        /// The OS message.
        message: String,
    },
    /// A plot could not be drawn.
    #[error("plot `{title}`: {message}")]
    Plot {
        /// Its title.
        title: String,
        /// Why.
        message: String,
    },
    /// The shard files of a sharded run do not make one complete run.
    #[error("shards in `{dir}`: {message}")]
    Shards {
        /// The folder.
        dir: String,
        /// What is wrong and the fix.
        message: String,
    },
    /// A checkpoint file could not be read.
    #[error("checkpoint `{path}`: {message}")]
    Checkpoint {
        /// The path.
        path: String,
        /// Why.
        message: String,
    },
}

impl ReportError {
    pub(crate) fn io(path: &std::path::Path, e: impl std::fmt::Display) -> Self {
        ReportError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        }
    }
}
