//! Physical dimensions and units.
//!
//! Every quantity in railcurve is stored in SI. A dimension is a vector of integer exponents of
//! mass, length and time `[M, L, T]`; angles are dimensionless (the radian is the SI coherent
//! unit of plane angle), so `deg` is simply the number `π/180`. Units are accepted at the edges —
//! in DSL literals (`25000 lbf`, `5e5 lbf/ft`, `45 ft/s`, `6 in`, `10 deg`), parameter decks and
//! command-line overrides — and converted once.
//!
//! Note on pounds: following the seed's US practice, loads and stiffnesses are pound-*force*
//! (`lbf`, `kip`); `lb`/`lbm` is the pound-*mass*. A dimension error that mixes them says so.

use std::fmt;

/// Dimension exponents `[M, L, T]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Dim(pub [i8; 3]);

impl Dim {
    /// Dimensionless.
    pub const ONE: Dim = Dim([0, 0, 0]);
    /// Mass, kg.
    pub const MASS: Dim = Dim([1, 0, 0]);
    /// Length, m.
    pub const LENGTH: Dim = Dim([0, 1, 0]);
    /// Time, s.
    pub const TIME: Dim = Dim([0, 0, 1]);
    /// Velocity, m/s.
    pub const VELOCITY: Dim = Dim([0, 1, -1]);
    /// Acceleration, m/s².
    pub const ACCELERATION: Dim = Dim([0, 1, -2]);
    /// Force, N.
    pub const FORCE: Dim = Dim([1, 1, -2]);
    /// Energy or moment, J = N·m.
    pub const ENERGY: Dim = Dim([1, 2, -2]);
    /// Moment of inertia, kg·m².
    pub const INERTIA: Dim = Dim([1, 2, 0]);
    /// Curvature, 1/m.
    pub const CURVATURE: Dim = Dim([0, -1, 0]);
    /// Frequency or angular rate, 1/s.
    pub const RATE: Dim = Dim([0, 0, -1]);

    /// Product of two dimensions.
    #[allow(clippy::should_implement_trait)]
    pub fn mul(self, o: Dim) -> Dim {
        Dim([self.0[0] + o.0[0], self.0[1] + o.0[1], self.0[2] + o.0[2]])
    }
    /// Quotient of two dimensions.
    #[allow(clippy::should_implement_trait)]
    pub fn div(self, o: Dim) -> Dim {
        Dim([self.0[0] - o.0[0], self.0[1] - o.0[1], self.0[2] - o.0[2]])
    }
    /// Integer power.
    pub fn pow(self, n: i32) -> Dim {
        let n = n as i8;
        Dim([self.0[0] * n, self.0[1] * n, self.0[2] * n])
    }
    /// Product, `None` when an exponent leaves the range a dimension holds (±127): user input
    /// such as `(1 m^100)^2` must be an error, not an overflow.
    pub fn checked_mul(self, o: Dim) -> Option<Dim> {
        let e = |i: usize| self.0[i].checked_add(o.0[i]);
        Some(Dim([e(0)?, e(1)?, e(2)?]))
    }
    /// Quotient, `None` when an exponent leaves the range (see [`Dim::checked_mul`]).
    pub fn checked_div(self, o: Dim) -> Option<Dim> {
        let e = |i: usize| self.0[i].checked_sub(o.0[i]);
        Some(Dim([e(0)?, e(1)?, e(2)?]))
    }
    /// Integer power, `None` when an exponent leaves the range (see [`Dim::checked_mul`]).
    pub fn checked_pow(self, n: i32) -> Option<Dim> {
        let n = i8::try_from(n).ok()?;
        let e = |i: usize| self.0[i].checked_mul(n);
        Some(Dim([e(0)?, e(1)?, e(2)?]))
    }
    /// Square root, if every exponent is even.
    pub fn sqrt(self) -> Option<Dim> {
        if self.0.iter().all(|e| e % 2 == 0) {
            Some(Dim([self.0[0] / 2, self.0[1] / 2, self.0[2] / 2]))
        } else {
            None
        }
    }
    /// `true` for a dimensionless quantity.
    pub fn is_one(self) -> bool {
        self == Dim::ONE
    }
    /// The SI unit in which railcurve states a value of this dimension, for display: a named
    /// unit where one is usual (`N`, `N/m`, `N*m`, `Pa`, `W`, ...), else the base-unit product
    /// (`kg*m^2`, `m/s`).
    pub fn si_unit(self) -> String {
        let named = match self.0 {
            [0, 0, 0] => "1",
            [1, 1, -2] => "N",
            [1, 0, -2] => "N/m",
            [1, 0, -1] => "N*s/m",
            [1, 2, -2] => "N*m",
            [1, 2, -1] => "N*m*s/rad",
            [1, -1, -2] => "Pa",
            [1, 2, -3] => "W",
            _ => "",
        };
        if !named.is_empty() {
            return named.to_string();
        }
        let s = self.to_string();
        match s.split_once(' ') {
            Some((u, _)) => u.to_string(),
            None => s,
        }
    }

    /// A common name for the dimension, if it has one.
    pub fn name(self) -> Option<&'static str> {
        Some(match self.0 {
            [0, 0, 0] => "dimensionless",
            [1, 0, 0] => "mass",
            [0, 1, 0] => "length",
            [0, 0, 1] => "time",
            [0, 1, -1] => "velocity",
            [0, 1, -2] => "acceleration",
            [1, 1, -2] => "force",
            [1, 2, -2] => "moment or energy",
            [1, 2, 0] => "moment of inertia",
            [0, -1, 0] => "curvature",
            [0, 0, -1] => "rate",
            [1, 0, -2] => "stiffness (force/length)",
            [1, 0, -1] => "damping (force·time/length)",
            [1, 2, -1] => "rotational damping (moment·time/rad)",
            [1, -1, -2] => "pressure",
            _ => return None,
        })
    }
}

impl fmt::Display for Dim {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let names = ["kg", "m", "s"];
        let mut num = Vec::new();
        let mut den = Vec::new();
        for (i, &e) in self.0.iter().enumerate() {
            match e.cmp(&0) {
                std::cmp::Ordering::Greater => num.push(if e == 1 {
                    names[i].to_string()
                } else {
                    format!("{}^{}", names[i], e)
                }),
                std::cmp::Ordering::Less => den.push(if e == -1 {
                    names[i].to_string()
                } else {
                    format!("{}^{}", names[i], -e)
                }),
                std::cmp::Ordering::Equal => {}
            }
        }
        let mut s = if num.is_empty() {
            "1".to_string()
        } else {
            num.join("*")
        };
        if !den.is_empty() {
            s.push('/');
            if den.len() > 1 {
                s.push_str(&format!("({})", den.join("*")));
            } else {
                s.push_str(&den[0]);
            }
        }
        match self.name() {
            Some(n) => write!(f, "{s} ({n})"),
            None => write!(f, "{s}"),
        }
    }
}

/// A named unit: SI factor and dimension.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unit {
    /// Symbol as written.
    pub symbol: &'static str,
    /// Multiply a value in this unit by `factor` to get SI.
    pub factor: f64,
    /// Dimension.
    pub dim: Dim,
}

/// One pound-force, N: exact by definition (0.45359237 kg × 9.80665 m/s²).
pub const LBF: f64 = 4.448_221_615_260_5;
/// One international foot, m (exact, 1959).
pub const FT: f64 = 0.3048;
/// One inch, m (exact, 1959).
pub const INCH: f64 = 0.0254;
/// One pound (mass), kg (exact, 1959).
pub const LB: f64 = 0.453_592_37;
/// One statute mile, m (exact: 5280 ft).
pub const MILE: f64 = 1609.344;
/// One mile per hour, m/s (exact).
pub const MPH: f64 = MILE / 3600.0;

/// The unit table. Symbols are case-sensitive.
pub const UNITS: &[Unit] = &[
    Unit {
        symbol: "m",
        factor: 1.0,
        dim: Dim::LENGTH,
    },
    Unit {
        symbol: "mm",
        factor: 1e-3,
        dim: Dim::LENGTH,
    },
    Unit {
        symbol: "cm",
        factor: 1e-2,
        dim: Dim::LENGTH,
    },
    Unit {
        symbol: "km",
        factor: 1e3,
        dim: Dim::LENGTH,
    },
    Unit {
        symbol: "in",
        factor: INCH,
        dim: Dim::LENGTH,
    },
    Unit {
        symbol: "ft",
        factor: FT,
        dim: Dim::LENGTH,
    },
    Unit {
        symbol: "mi",
        factor: MILE,
        dim: Dim::LENGTH,
    },
    Unit {
        symbol: "kg",
        factor: 1.0,
        dim: Dim::MASS,
    },
    Unit {
        symbol: "t",
        factor: 1e3,
        dim: Dim::MASS,
    },
    Unit {
        symbol: "lb",
        factor: LB,
        dim: Dim::MASS,
    },
    Unit {
        symbol: "lbm",
        factor: LB,
        dim: Dim::MASS,
    },
    Unit {
        symbol: "slug",
        factor: LBF / FT,
        dim: Dim::MASS,
    },
    Unit {
        symbol: "s",
        factor: 1.0,
        dim: Dim::TIME,
    },
    Unit {
        symbol: "ms",
        factor: 1e-3,
        dim: Dim::TIME,
    },
    Unit {
        symbol: "min",
        factor: 60.0,
        dim: Dim::TIME,
    },
    Unit {
        symbol: "h",
        factor: 3600.0,
        dim: Dim::TIME,
    },
    Unit {
        symbol: "N",
        factor: 1.0,
        dim: Dim::FORCE,
    },
    Unit {
        symbol: "kN",
        factor: 1e3,
        dim: Dim::FORCE,
    },
    Unit {
        symbol: "MN",
        factor: 1e6,
        dim: Dim::FORCE,
    },
    Unit {
        symbol: "lbf",
        factor: LBF,
        dim: Dim::FORCE,
    },
    Unit {
        symbol: "kip",
        factor: 1e3 * LBF,
        dim: Dim::FORCE,
    },
    Unit {
        symbol: "J",
        factor: 1.0,
        dim: Dim::ENERGY,
    },
    Unit {
        symbol: "W",
        factor: 1.0,
        dim: Dim([1, 2, -3]),
    },
    Unit {
        symbol: "kW",
        factor: 1e3,
        dim: Dim([1, 2, -3]),
    },
    Unit {
        symbol: "Pa",
        factor: 1.0,
        dim: Dim([1, -1, -2]),
    },
    Unit {
        symbol: "kPa",
        factor: 1e3,
        dim: Dim([1, -1, -2]),
    },
    Unit {
        symbol: "MPa",
        factor: 1e6,
        dim: Dim([1, -1, -2]),
    },
    Unit {
        symbol: "GPa",
        factor: 1e9,
        dim: Dim([1, -1, -2]),
    },
    Unit {
        symbol: "psi",
        factor: LBF / (INCH * INCH),
        dim: Dim([1, -1, -2]),
    },
    Unit {
        symbol: "rad",
        factor: 1.0,
        dim: Dim::ONE,
    },
    Unit {
        symbol: "mrad",
        factor: 1e-3,
        dim: Dim::ONE,
    },
    Unit {
        symbol: "deg",
        factor: std::f64::consts::PI / 180.0,
        dim: Dim::ONE,
    },
    Unit {
        symbol: "percent",
        factor: 0.01,
        dim: Dim::ONE,
    },
    Unit {
        symbol: "Hz",
        factor: 1.0,
        dim: Dim::RATE,
    },
    Unit {
        symbol: "rpm",
        factor: 2.0 * std::f64::consts::PI / 60.0,
        dim: Dim::RATE,
    },
    Unit {
        symbol: "mph",
        factor: MPH,
        dim: Dim::VELOCITY,
    },
    Unit {
        symbol: "kph",
        factor: 1.0 / 3.6,
        dim: Dim::VELOCITY,
    },
    Unit {
        symbol: "fps",
        factor: FT,
        dim: Dim::VELOCITY,
    },
    Unit {
        symbol: "g0",
        factor: 9.80665,
        dim: Dim::ACCELERATION,
    },
];

/// Look a unit symbol up.
pub fn unit(symbol: &str) -> Option<&'static Unit> {
    UNITS.iter().find(|u| u.symbol == symbol)
}

/// All unit symbols, for messages.
pub fn unit_symbols() -> String {
    UNITS
        .iter()
        .map(|u| u.symbol)
        .collect::<Vec<_>>()
        .join(", ")
}

/// A compound unit: SI factor and dimension (e.g. `lbf/ft` → 14.5939 N/m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Compound {
    /// SI factor.
    pub factor: f64,
    /// Dimension.
    pub dim: Dim,
}

impl Compound {
    /// The dimensionless unit 1.
    pub const ONE: Compound = Compound {
        factor: 1.0,
        dim: Dim::ONE,
    };
    /// Multiply by a unit raised to a power.
    ///
    /// `None` when the dimension's exponents leave their range (`m^200`).
    pub fn times(self, u: &Unit, power: i32) -> Option<Compound> {
        Some(Compound {
            factor: self.factor * u.factor.powi(power),
            dim: self.dim.checked_mul(u.dim.checked_pow(power)?)?,
        })
    }
}

/// Errors of unit parsing in strings (decks, command line).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum UnitError {
    /// The unit symbol is not known.
    #[error("unknown unit `{0}`; known units are: {list}", list = unit_symbols())]
    Unknown(String),
    /// A unit's power is beyond what a dimension holds (exponents within ±127).
    #[error("`{0}`: a unit power is out of range (dimension exponents must stay within ±127)")]
    Exponent(String),
    /// The string is not `NUMBER [UNIT]`.
    #[error("cannot read `{0}` as a number with an optional unit (e.g. `5e5 lbf/ft`, `6 in`, `45 ft/s`)")]
    Syntax(String),
    /// The unit has the wrong dimension for the quantity.
    #[error("`{text}` has dimension {found}, expected {expected}{hint}")]
    Dimension {
        /// Text given.
        text: String,
        /// Expected dimension.
        expected: Dim,
        /// Dimension found.
        found: Dim,
        /// A hint for the fix.
        hint: String,
    },
    /// The number is NaN or infinite.
    #[error("`{0}` is not a finite number")]
    NotFinite(String),
}

/// Parse a unit expression such as `lbf/ft`, `kN*m/rad`, `kg*m^2`, `m/s^2`.
pub fn parse_unit(text: &str) -> Result<Compound, UnitError> {
    let t = text.trim();
    if t.is_empty() {
        return Ok(Compound::ONE);
    }
    let mut c = Compound::ONE;
    let mut sign = 1;
    let mut cur = String::new();
    let push = |cur: &mut String, sign: i32, c: &mut Compound| -> Result<(), UnitError> {
        let s = cur.trim();
        if s.is_empty() {
            return Err(UnitError::Syntax(text.to_string()));
        }
        let (sym, pow) = match s.split_once('^') {
            Some((a, b)) => (
                a.trim(),
                b.trim()
                    .parse::<i32>()
                    .map_err(|_| UnitError::Syntax(text.to_string()))?,
            ),
            None => (s, 1),
        };
        let u = unit(sym).ok_or_else(|| UnitError::Unknown(sym.to_string()))?;
        *c = pow
            .checked_mul(sign)
            .and_then(|p| c.times(u, p))
            .ok_or_else(|| UnitError::Exponent(text.to_string()))?;
        cur.clear();
        Ok(())
    };
    for ch in t.chars() {
        match ch {
            '*' | '·' => {
                push(&mut cur, sign, &mut c)?;
                sign = 1;
            }
            '/' => {
                push(&mut cur, sign, &mut c)?;
                sign = -1;
            }
            _ => cur.push(ch),
        }
    }
    push(&mut cur, sign, &mut c)?;
    Ok(c)
}

/// Parse `NUMBER [UNIT]` (e.g. `5e5 lbf/ft`, `6in`, `0.46`) into an SI value, checking the
/// dimension when `expected` is given. A bare number is taken as SI.
pub fn parse_quantity(text: &str, expected: Option<Dim>) -> Result<f64, UnitError> {
    let t = text.trim();
    let split = t
        .char_indices()
        .find(|&(i, ch)| {
            !(ch.is_ascii_digit()
                || ch == '.'
                || ch == '+'
                || ch == '-'
                || ((ch == 'e' || ch == 'E')
                    && t[i + 1..]
                        .chars()
                        .next()
                        .is_some_and(|n| n.is_ascii_digit() || n == '-' || n == '+')))
        })
        .map(|(i, _)| i)
        .unwrap_or(t.len());
    let (num, unit_text) = t.split_at(split);
    let value: f64 = num.trim().parse().map_err(|_| {
        if num.trim().eq_ignore_ascii_case("nan") || t.eq_ignore_ascii_case("nan") {
            UnitError::NotFinite(text.to_string())
        } else {
            UnitError::Syntax(text.to_string())
        }
    })?;
    if !value.is_finite() {
        return Err(UnitError::NotFinite(text.to_string()));
    }
    let c = parse_unit(unit_text)?;
    if let Some(exp) = expected {
        let bare = unit_text.trim().is_empty();
        if !bare && c.dim != exp {
            return Err(UnitError::Dimension {
                text: text.to_string(),
                expected: exp,
                found: c.dim,
                hint: pound_hint(c.dim, exp, unit_text),
            });
        }
    }
    Ok(value * c.factor)
}

/// A hint when a dimension mismatch is the classic pound-mass/pound-force confusion.
pub fn pound_hint(found: Dim, expected: Dim, unit_text: &str) -> String {
    let diff = expected.div(found);
    if (unit_text.contains("lb") && !unit_text.contains("lbf")) && diff == Dim::ACCELERATION {
        "; `lb` is the pound-mass here: write `lbf` for pound-force".to_string()
    } else {
        String::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Conversion factors are the exact international definitions (NIST SP 811, appendix B).
    #[test]
    fn us_customary_conversions_are_exact_definitions() {
        let k = parse_quantity("5e5 lbf/ft", Some(Dim([1, 0, -2]))).unwrap();
        assert!((k - 5e5 * 4.4482216152605 / 0.3048).abs() < 1e-6);
        assert!((parse_quantity("6 in", Some(Dim::LENGTH)).unwrap() - 0.1524).abs() < 1e-15);
        assert!((parse_quantity("45 ft/s", Some(Dim::VELOCITY)).unwrap() - 13.716).abs() < 1e-12);
        assert!((parse_quantity("10deg", None).unwrap() - 10f64.to_radians()).abs() < 1e-15);
        assert!(
            (parse_quantity("25000 lbf", Some(Dim::FORCE)).unwrap() - 111_205.540_381_5).abs()
                < 1e-6
        );
        assert!((parse_quantity("1 kN*m/rad", Some(Dim::ENERGY)).unwrap() - 1000.0).abs() < 1e-12);
        assert!((parse_quantity("2 kg*m^2", Some(Dim::INERTIA)).unwrap() - 2.0).abs() < 1e-12);
        assert_eq!(parse_quantity("-1.5e-3", None).unwrap(), -1.5e-3);
    }

    #[test]
    fn bad_quantities_name_the_problem() {
        assert!(
            matches!(parse_quantity("5 furlong", None), Err(UnitError::Unknown(u)) if u == "furlong")
        );
        assert!(matches!(
            parse_quantity("abc", None),
            Err(UnitError::Syntax(_))
        ));
        assert!(matches!(
            parse_quantity("NaN", None),
            Err(UnitError::NotFinite(_))
        ));
        let e = parse_quantity("25000 lb", Some(Dim::FORCE)).unwrap_err();
        assert!(e.to_string().contains("lbf"), "{e}");
    }

    #[test]
    fn dimension_display_is_readable() {
        assert_eq!(
            Dim([1, 0, -2]).to_string(),
            "kg/s^2 (stiffness (force/length))"
        );
        assert_eq!(Dim::VELOCITY.to_string(), "m/s (velocity)");
    }
}
