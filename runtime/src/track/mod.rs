//! Track geometry and track inputs: curvature and superelevation along a route, the derived
//! balance-speed and cant-deficiency relations, rail irregularities (from a file or synthesised
//! from the FRA track-class spectra), wheelset misalignments, and the filling of a model's input
//! vector `u` from all of these.
//!
//! # Conventions
//!
//! SI units inside (metres, radians, seconds); the `units` submodule holds the US-customary
//! conversion factors used by the constructors that accept feet, inches or degrees of curve. The
//! track frame is the crate-wide one: `x` forward, `y` lateral positive to the **left**, `z` up.
//! Curvature `κ > 0` is a curve to the **right** (the left rail is then the outer rail and `+y`
//! points outward); superelevation `φ_se > 0` raises the left rail. So on a properly canted curve
//! `κ` and `φ_se` have the same sign.
//!
//! # The track model
//!
//! Following Nagurka (1983, §2.3), the track is described by its curvature `κ(s)` and
//! superelevation (bank) angle `φ_se(s)`, known functions of the distance `s` along the
//! centreline, built from tangents, constant curves and spirals. A spiral ramps `κ` and `φ_se`
//! *linearly* in `s` between the values of the adjoining sections (the linear-curvature
//! "clothoid" transition of railway practice; its centreline heading is quadratic in `s`). See
//! [`route`].
//!
//! Each body of a model is described in the track frame at its own position along the track
//! (see `docs/formulation.md`): a body at longitudinal offset `x_i` (m, positive forward) from
//! the vehicle reference point, when that point is at `s`, sees `κ(s + x_i)` and `φ_se(s + x_i)`.
//! Time rates follow from `d/dt = V d/ds` for a vehicle moving forward at speed `V`. See
//! [`inputs`].
//!
//! # Submodules
//!
//! * [`geometry`]: degree of curve ⇄ radius ⇄ curvature, rail height ⇄ superelevation angle,
//!   balance speed, cant deficiency (angle and rail-height forms), speed from cant deficiency.
//! * [`route`]: sections, the [`Route`] builder, queries `κ, dκ/ds, φ_se, dφ_se/ds`, heading and
//!   lateral offset of the centreline, relative pose of two local track frames, exact integrals
//!   of `κ` and `φ_se`.
//! * [`inputs`]: [`fill_inputs`] and [`fill_inputs_steady`] for a model's input vector.
//! * [`irregularity`]: lateral rail irregularities read from a three-column file, linearly
//!   interpolated.
//! * [`spectrum`]: the FRA track-class alignment spectra and their synthesis as a sum of cosines
//!   with seeded pseudo-random phases (SplitMix64).
//! * [`misalignment`]: wheelset yaw and lateral misalignment in the truck.
//!
//! # References
//!
//! * M. L. Nagurka, *Curving Performance of Rail Passenger Vehicles*, PhD thesis, MIT (1983),
//!   §2.3 and nomenclature (degree of curve `R = 50 / sin(D/2)` ft).
//! * AREMA, *Manual for Railway Engineering*, ch. 5 (degree of curve, chord and arc definitions;
//!   equilibrium elevation `E = 0.0007 D V²` in inches, degrees and mph, i.e. a 60 in effective
//!   rail spacing).
//! * A. Hamid, K. Rasmussen, M. Baluja, T.-L. Yang, *Analytical Descriptions of Track Geometry
//!   Variations*, Federal Railroad Administration final report (work of May 1976 – July 1981;
//!   FRA eLib L16793), with A. Hamid and T.-L. Yang's summary paper of the same title: the
//!   track-class spectra (parameters as quoted in the secondary literature, see [`spectrum`]).

pub mod geometry;
pub mod inputs;
pub mod irregularity;
pub mod misalignment;
pub mod route;
pub mod spectrum;
pub mod units;

mod error;

pub use error::TrackError;
pub use geometry::{CurveDirection, DegreeDefinition};
pub use inputs::{fill_inputs, fill_inputs_steady};
pub use irregularity::{IrregularityFileError, IrregularityTable, RailIrregularity, RailOffsets};
pub use misalignment::{AxleMisalignment, TruckMisalignment};
pub use route::{RelativePose, Route, RouteBuilder, Section, TrackPoint, TrackState};
pub use spectrum::{CosineSum, FraClass, FraSpectrum, SplitMix64, SyntheticIrregularity};
