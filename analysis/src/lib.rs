//! # railcurve — the analysis library
//!
//! Rail vehicle curving dynamics built as a symbolic-to-generated-code equation compiler. This
//! crate is the library every front end (the `railcurve` command line, bindings, exporters)
//! calls: it sets models up with their parameter decks and wheel/rail contact, runs the
//! analyses, and returns typed reports. It never prints, plots or writes files (that is
//! `railcurve-report` and the command line); a bad input is a typed error naming the field and
//! the fix, a solver outcome is a status in the report, never a number.
//!
//! ```text
//!   setup::SetupSpec ──build──▶ setup::Assembly (model + parameters + contact blocks)
//!        │                           │
//!        │        steady · linear (critical speed, eigen) · locus · simulate · hunting
//!        │                           │
//!        └──── sweep · tradeoff · studies (baseline, parametric, tradeoff) ──▶ typed reports
//! ```
//!
//! ```no_run
//! use railcurve::linear::Equilibrium;
//! use railcurve::setup::{SetupSpec, TableCache};
//! use railcurve::studies::balanced_case;
//!
//! let cache = TableCache::new();
//! let truck = SetupSpec::builtin("conventional").set("k_px", "3e5 lbf/ft").build(&cache)?;
//! let case = balanced_case(10.0)?; // 10° curve, 6 in superelevation, balance speed
//! let r = truck.steady(&case)?;
//! println!("{}: work at the flanging wheel {:?} N", r.status, r.flanging_wheel_work_n);
//! let v = truck.critical_speed(Equilibrium::Tangent, 1.0, 150.0)?;
//! println!("critical speed {:?} m/s ({:?})", v.critical_speed_mps, v.status);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! The analyses are functions of the model and its contact setup (`steady::solve`,
//! `linear::critical_speed`, …) with their settings; [`Assembly`] also offers each with its
//! default settings (`steady`, `critical_speed`, `eigen`, `curve_entry`).
//!
//! The crate also re-exports the layers beneath it:
//!
//! * [`model!`] / [`include_model!`]: compile a DSL model into specialised Rust at build time;
//! * [`InterpretedModel`]: load a DSL model file at run time and evaluate it through the
//!   compiler's reference interpreter (same parser, checks and numbers as the macro path);
//! * [`runtime`]: the `Model` trait, contact mechanics, solvers, integrators, stability;
//! * [`codegen`]: the compiler itself; [`models`]: the built-in models and decks.
//!
//! Units: SI everywhere; [`units`] converts the seed's US customary units at the edges. The
//! curving-frame conventions are in `docs/formulation.md`; the DSL in `docs/dsl.md`.

#![warn(missing_docs)]

pub use railcurve_codegen as codegen;
#[doc(hidden)]
pub use railcurve_model_dsl::model_without_cse;
pub use railcurve_model_dsl::{include_model, model};
pub use railcurve_models as models;
pub use railcurve_runtime as runtime;

pub mod case;
pub mod contact_patch;
pub mod contact_tools;
pub mod contracts;
pub mod creep_curve;
pub mod equations;
pub mod fmu;
pub mod hunting;
pub mod interp;
pub mod kalker;
pub mod linear;
pub mod locus;
pub mod roughness;
pub mod setup;
pub mod shard;
pub mod simulate;
pub mod steady;
pub mod studies;
pub mod sweep;
pub mod tradeoff;
pub mod units;

pub use interp::InterpretedModel;
pub use setup::{Assembly, SetupSpec, TableCache};

/// Any error of the library, for callers that handle them alike (each analysis has its own
/// typed error; they all convert into this).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// Setting a model up.
    #[error(transparent)]
    Setup(#[from] setup::SetupError),
    /// A deck or parameter.
    #[error(transparent)]
    Deck(#[from] setup::DeckError),
    /// Contact settings.
    #[error(transparent)]
    Contact(#[from] setup::ContactError),
    /// Steady curving.
    #[error(transparent)]
    Steady(#[from] steady::SteadyError),
    /// Linear stability.
    #[error(transparent)]
    Linear(#[from] linear::LinearError),
    /// Dynamic curving.
    #[error(transparent)]
    Simulate(#[from] simulate::SimulateError),
    /// Ramp-down.
    #[error(transparent)]
    Hunting(#[from] hunting::HuntingError),
    /// Sweeps.
    #[error(transparent)]
    Sweep(#[from] sweep::SweepError),
    /// Tradeoffs.
    #[error(transparent)]
    Tradeoff(#[from] tradeoff::TradeoffError),
    /// Studies.
    #[error(transparent)]
    Study(#[from] studies::StudyError),
    /// Contact tools.
    #[error(transparent)]
    ContactTool(#[from] contact_tools::ContactToolError),
    /// Model contracts.
    #[error(transparent)]
    Contract(#[from] contracts::ContractError),
    /// A steady case.
    #[error(transparent)]
    Case(#[from] case::CaseError),
    /// Track geometry.
    #[error("track: {0}")]
    Track(#[from] runtime::track::TrackError),
}
