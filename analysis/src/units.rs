//! Units at the edges: railcurve computes in SI and accepts the US customary units of the seed
//! (lb, lbf, ft, in, ft/s, mph, degree of curve) where values come in — DSL literals, decks,
//! `--set`, command-line flags — converted once.
//!
//! There is one unit table, [`railcurve_codegen::units::UNITS`] (the DSL's), and one parser,
//! [`parse_quantity`]; the named factors below are that table's, so that no analysis, report or
//! command-line front end writes a conversion factor of its own. (The runtime's track
//! constructors keep their own four exact factors, `railcurve_runtime::track::units`, since the
//! runtime does not depend on the compiler; a test checks they agree.)

pub use railcurve_codegen::units::{parse_quantity, parse_unit, Dim, UnitError};
use railcurve_codegen::units::{FT, INCH, LB, LBF, MPH};

/// Metres per millimetre.
pub const M_PER_MM: f64 = 1e-3;
/// Metres per foot (exact).
pub const M_PER_FT: f64 = FT;
/// Metres per inch (exact).
pub const M_PER_IN: f64 = INCH;
/// Metres per second per mile per hour (exact).
pub const MPS_PER_MPH: f64 = MPH;
/// Metres per second per foot per second (exact).
pub const MPS_PER_FPS: f64 = FT;
/// Newtons per pound-force (exact).
pub const N_PER_LBF: f64 = LBF;
/// Kilograms per pound (exact).
pub const KG_PER_LB: f64 = LB;
/// N/m per lbf/ft (stiffness).
pub const N_PER_M_PER_LBF_PER_FT: f64 = LBF / FT;
/// N·m per lbf·ft (moment, torque).
pub const NM_PER_LBF_FT: f64 = LBF * FT;

/// Speed in mph of a speed in m/s.
pub fn mph(v_mps: f64) -> f64 {
    v_mps / MPS_PER_MPH
}

/// Speed in ft/s of a speed in m/s.
pub fn fps(v_mps: f64) -> f64 {
    v_mps / MPS_PER_FPS
}

/// The SI unit railcurve states a value of dimension `dim` in (`N/m`, `N*m`, `kg*m^2`, ...).
pub fn si_unit(dim: [i8; 3]) -> String {
    Dim(dim).si_unit()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The named factors are the unit table's: each equals what the parser gives for one unit
    /// of the symbol (exactly), and the runtime's own track factors agree with them.
    #[test]
    fn named_factors_are_the_unit_tables() {
        for (f, text, dim) in [
            (M_PER_FT, "1 ft", Dim::LENGTH),
            (M_PER_IN, "1 in", Dim::LENGTH),
            (MPS_PER_MPH, "1 mph", Dim::VELOCITY),
            (MPS_PER_FPS, "1 ft/s", Dim::VELOCITY),
            (N_PER_LBF, "1 lbf", Dim::FORCE),
            (KG_PER_LB, "1 lb", Dim::MASS),
            (N_PER_M_PER_LBF_PER_FT, "1 lbf/ft", Dim([1, 0, -2])),
            (NM_PER_LBF_FT, "1 lbf*ft", Dim::ENERGY),
        ] {
            assert_eq!(parse_quantity(text, Some(dim)).unwrap(), f, "{text}");
        }
        use railcurve_runtime::track::units as rt;
        assert_eq!(rt::FOOT, M_PER_FT);
        assert_eq!(rt::INCH, M_PER_IN);
        assert_eq!(rt::MPH, MPS_PER_MPH);
        assert_eq!(rt::FOOT_PER_SECOND, MPS_PER_FPS);
        // 120 mph is 53.6448 m/s exactly (the seed's common critical speed).
        assert!((120.0 * MPS_PER_MPH - 53.6448).abs() < 1e-12);
        assert_eq!(si_unit([1, 0, -2]), "N/m");
        assert_eq!(si_unit([1, 2, 0]), "kg*m^2");
    }
}
