//! Studies: collections of analyses that answer one of the seed's questions, returning typed
//! reports — every number, and a [`Finding`] per conclusion of the seed that the study checks,
//! with its verdict. Writing them as CSV, plots and a summary is `railcurve_report`'s job.
//!
//! * [`baseline`]: the baseline comparative study (the main job) — three truck designs × two
//!   profile families × four curves, steady curving at balance speed;
//! * [`parametric`]: the steady-curving parameter studies (the seed's chapter 3: stiffnesses,
//!   curvature, cant deficiency, friction, creep coefficients, drive torque, rail flexibility,
//!   steering gains, misalignments, single-wheelset force maps);
//! * [`tradeoff`]: the curving/stability tradeoff (the seed's chapter 4: sweeps of critical
//!   speed against work, designs tuned to 120 mph, design regions);
//! * [`curve_entry`]: dynamic curve entry of the full vehicles (the seed's chapter 5: histories,
//!   dynamic against steady peaks, spiral length, tangent-track runs against the critical speed).
//!
//! Magnitudes are not the seed's (its parameter table and profile coordinates are not public;
//! railcurve's are representative); the trends are what the findings compare.

pub mod baseline;
pub mod curve_entry;
pub mod parametric;
pub mod tradeoff;

use crate::setup::{DeckError, DeckSource, SetupError, SetupSpec};
use crate::steady::{CurveCase, SteadyError};
use crate::tradeoff::TradeoffError;
use railcurve_runtime::track::geometry as tg;
use railcurve_runtime::track::TrackError;
use serde::Serialize;
use std::fmt;

/// Why a study could not run (bad input); solver failures are statuses in its report.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StudyError {
    /// A design could not be set up.
    #[error(transparent)]
    Setup(#[from] SetupError),
    /// A parameter value could not be set.
    #[error(transparent)]
    Param(#[from] DeckError),
    /// A steady solve rejected its input.
    #[error(transparent)]
    Steady(#[from] SteadyError),
    /// A tradeoff analysis rejected its input.
    #[error(transparent)]
    Tradeoff(#[from] TradeoffError),
    /// A curve could not be built.
    #[error("track: {0}")]
    Track(#[from] TrackError),
    /// A model does not have what the study needs.
    #[error("{0}")]
    Model(String),
}

/// How a finding compares with the seed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Every comparison agrees.
    Agrees,
    /// More than half agree.
    MostlyAgrees,
    /// Some agree.
    PartlyAgrees,
    /// The comparison contradicts the seed.
    DoesNotAgree,
    /// Not enough converged cases to compare.
    NotEstablished,
}

impl Verdict {
    /// `agree` of `of` comparisons: all → agrees; none compared → not established; otherwise
    /// `partial` (the study's wording for a partial agreement).
    pub fn count(agree: usize, of: usize, partial: Verdict) -> Verdict {
        if of == 0 {
            Verdict::NotEstablished
        } else if agree == of {
            Verdict::Agrees
        } else {
            partial
        }
    }
}

impl fmt::Display for Verdict {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Verdict::Agrees => "agrees",
            Verdict::MostlyAgrees => "mostly agrees",
            Verdict::PartlyAgrees => "partly agrees",
            Verdict::DoesNotAgree => "does not agree",
            Verdict::NotEstablished => "not established",
        })
    }
}

/// One conclusion of the seed, checked.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Finding {
    /// Short identifier (stable across versions, for tests and tools).
    pub id: &'static str,
    /// The seed's conclusion, in words.
    pub claim: String,
    /// Where the seed states it.
    pub seed: String,
    /// The verdict.
    pub verdict: Verdict,
    /// Comparisons that agree.
    pub agree: usize,
    /// Comparisons made.
    pub of: usize,
    /// The evidence, in words.
    pub detail: String,
}

/// A wheel/rail profile family of the studies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct ProfileFamily {
    /// Wheel profile spec.
    pub wheel: &'static str,
    /// Rail profile spec.
    pub rail: &'static str,
    /// Label.
    pub label: &'static str,
}

/// The seed's two profile families: the new AAR 1:20 wheel on worn rail (two-point contact)
/// and a Heumann-style wheel (single-point). Both are representative parametric shapes.
pub const PROFILES: [ProfileFamily; 2] = [
    ProfileFamily {
        wheel: "aar-1in20",
        rail: "worn-aar",
        label: "new AAR 1:20 (two-point)",
    },
    ProfileFamily {
        wheel: "heumann",
        rail: "worn-aar",
        label: "Heumann (single-point)",
    },
];

/// The seed's four curves, degrees (chord definition).
pub const CURVES_DEG: [f64; 4] = [2.5, 5.0, 10.0, 20.0];

/// Superelevation of the studies, in, over the standard rail-centre spacing.
pub const SUPERELEVATION_IN: f64 = 6.0;

/// A balanced case on a curve of `deg` degrees (chord definition, right-hand) with
/// [`SUPERELEVATION_IN`] superelevation.
pub fn balanced_case(deg: f64) -> Result<CurveCase, StudyError> {
    let k = tg::curvature_from_degree(deg, tg::DegreeDefinition::Chord, tg::CurveDirection::Right)?;
    let cant = tg::superelevation_from_inches(SUPERELEVATION_IN, tg::STANDARD_RAIL_SPACING)?;
    let speed = tg::balance_speed(k, cant)?;
    Ok(CurveCase {
        curvature: k,
        cant,
        speed,
    })
}

/// The set-up of a study design: a built-in model on a built-in deck with overrides, on one
/// profile pair.
pub fn design_setup(
    model: &str,
    deck: &str,
    overrides: &[(&str, &str)],
    wheel: &str,
    rail: &str,
) -> SetupSpec {
    let mut s = SetupSpec::builtin(model)
        .deck(DeckSource::Builtin(deck.into()))
        .contact("wheel", wheel)
        .contact("rail", rail);
    for (k, v) in overrides {
        s = s.set(k, v);
    }
    s
}
