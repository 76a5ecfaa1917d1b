//! Rigid two-dimensional wheel/rail contact of a wheelset at one lateral excursion (yaw
//! neglected). See the parent module for the model; this file holds the numerics.

use super::{GaugeReference, GeometryError, RollKinematics};
use crate::contact::profile::{convex_curvature, CubicSpline, Profile};

/// Which wheel: `+1` left, `−1` right (the sign `s` of the module docs).
pub(super) type SideSign = f64;

/// Placed profiles of one wheelset on its track (left side; the right mirrors it).
#[derive(Debug, Clone)]
pub(super) struct Assembly {
    pub wheel: CubicSpline,
    /// `None` for a knife-edge rail.
    pub rail: Option<CubicSpline>,
    /// Nominal Hertz curvature of a knife-edge rail, 1/m.
    pub knife_curvature: f64,
    /// Axial position of the taping line from the wheelset centre, m.
    pub b: f64,
    /// Nominal rolling radius, m.
    pub r0: f64,
    /// Track lateral position of the left rail's reference point, m.
    pub y_ref: f64,
    /// Wheel-profile scan spacing for the search of local gap minima, m.
    pub scan_step: f64,
    /// Roll kinematics.
    pub kinematics: RollKinematics,
    /// Wheel-profile height `z_w` at the scan abscissae of [`Self::scan_minima`] (`None` where
    /// the spline does not reach), filled by [`Self::prepare_scan`]: the scan points are the
    /// same at every excursion, so the wheel spline is evaluated there once per table.
    pub scan_z: Vec<Option<f64>>,
}

/// A wheel point in the track frame and its derivatives with respect to the wheel-profile
/// abscissa `y_w`.
#[derive(Debug, Clone, Copy)]
struct WheelPoint {
    y: f64,
    z: f64,
    dy: f64,
    dz: f64,
    ddy: f64,
    ddz: f64,
    /// `∂Y/∂φ` at fixed `y_w` (and `zc`).
    py: f64,
    /// `∂Z/∂φ` at fixed `y_w`.
    pz: f64,
    zw: f64,
    zw1: f64,
    zw2: f64,
}

/// One local minimum of the vertical gap on one wheel (at `zc = 0`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct GapMin {
    /// Wheel-profile abscissa, m.
    pub y_w: f64,
    /// Vertical gap with the wheelset centre at `zc = 0`, m.
    pub gap0: f64,
}

/// Everything about one contact point of a converged configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct PointInfo {
    pub y_w: f64,
    pub y_r: f64,
    pub rolling_radius: f64,
    pub contact_angle: f64,
    pub contact_y: f64,
    pub vertical_gap: f64,
    pub wheel_curvature: f64,
    pub rail_curvature: f64,
}

impl Assembly {
    fn wheel_point(&self, s: SideSign, y: f64, phi: f64, y_w: f64) -> Option<WheelPoint> {
        let p = self.wheel.eval(y_w)?;
        let (sn, c) = phi.sin_cos();
        let u = s * (self.b - y_w);
        let v = -(self.r0 + p.z);
        let z = u * sn + v * c;
        let pz = u * c - v * sn;
        let (big_y, dy, ddy, py) = match self.kinematics {
            RollKinematics::Rigid => (y + pz, -s * c + p.slope * sn, p.second * sn, -z),
            RollKinematics::NoLateralShift => (y + u, -s, 0.0, 0.0),
        };
        Some(WheelPoint {
            y: big_y,
            z,
            dy,
            dz: -s * sn - p.slope * c,
            ddy,
            ddz: -p.second * c,
            py,
            pz,
            zw: p.z,
            zw1: p.slope,
            zw2: p.second,
        })
    }

    /// Rail height `R(Y)` and its first two derivatives in the track frame, side `s`.
    fn rail_at(&self, s: SideSign, big_y: f64) -> Option<(f64, f64, f64, f64)> {
        let rail = self.rail.as_ref()?;
        let y_r = self.y_ref - s * big_y;
        let p = rail.eval(y_r)?;
        Some((p.z, -s * p.slope, p.second, y_r))
    }

    /// Vertical gap `g`, `g'`, `g''` (derivatives in `y_w`) at `zc = 0`.
    fn gap(&self, s: SideSign, y: f64, phi: f64, y_w: f64) -> Option<(f64, f64, f64)> {
        let w = self.wheel_point(s, y, phi, y_w)?;
        let (r, r1, r2, _) = self.rail_at(s, w.y)?;
        let g = w.z - r;
        let g1 = w.dz - r1 * w.dy;
        let g2 = w.ddz - r2 * w.dy * w.dy - r1 * w.ddy;
        Some((g, g1, g2))
    }

    /// The scan grid of [`Self::scan_minima`]: first abscissa, spacing and number of intervals.
    fn scan_grid(&self) -> (f64, f64, usize) {
        let (lo, hi) = self.wheel.range();
        let n = ((hi - lo) / self.scan_step).ceil() as usize;
        (lo, (hi - lo) / n as f64, n)
    }

    /// Evaluate the wheel profile at the scan abscissae once ([`Self::scan_z`]).
    pub(super) fn prepare_scan(mut self) -> Self {
        let (lo, h, n) = self.scan_grid();
        self.scan_z = (0..=n)
            .map(|k| self.wheel.eval(lo + h * k as f64).map(|p| p.z))
            .collect();
        self
    }

    /// The vertical gap at `zc = 0` at every scan abscissa (`∞` where the wheel point is off
    /// either profile): bit for bit the value part of [`Self::gap`] there, computed from the
    /// tabulated wheel heights, with one `sin_cos` a scan and the rail interval walked from the
    /// previous point instead of searched.
    fn scan_gaps(&self, s: SideSign, y: f64, phi: f64, lo: f64, h: f64, n: usize) -> Vec<f64> {
        let (Some(rail), true) = (self.rail.as_ref(), self.scan_z.len() == n + 1) else {
            // A knife edge, or not prepared: the plain evaluation (the same values).
            return (0..=n)
                .map(|k| {
                    self.gap(s, y, phi, lo + h * k as f64)
                        .map_or(f64::INFINITY, |v| v.0)
                })
                .collect();
        };
        let (sn, c) = phi.sin_cos();
        let mut hint = 0usize;
        self.scan_z
            .iter()
            .enumerate()
            .map(|(k, zw)| {
                let Some(zw) = *zw else {
                    return f64::INFINITY;
                };
                let y_w = lo + h * k as f64;
                let u = s * (self.b - y_w);
                let v = -(self.r0 + zw);
                let z = u * sn + v * c;
                let big_y = match self.kinematics {
                    RollKinematics::Rigid => y + (u * c - v * sn),
                    RollKinematics::NoLateralShift => y + u,
                };
                let y_r = self.y_ref - s * big_y;
                rail.value_near(y_r, &mut hint)
                    .map_or(f64::INFINITY, |r| z - r)
            })
            .collect()
    }

    /// All interior local minima of the vertical gap on side `s`, refined, in increasing `y_w`.
    pub(super) fn scan_minima(&self, s: SideSign, y: f64, phi: f64) -> Vec<GapMin> {
        let (lo, h, n) = self.scan_grid();
        let g = self.scan_gaps(s, y, phi, lo, h, n);
        let mut out: Vec<GapMin> = Vec::new();
        for k in 1..n {
            if g[k].is_finite()
                && g[k - 1].is_finite()
                && g[k + 1].is_finite()
                && g[k] <= g[k - 1]
                && g[k] < g[k + 1]
            {
                let a = lo + h * (k - 1) as f64;
                let b = lo + h * (k + 1) as f64;
                if let Some(m) = self.refine_min(s, y, phi, lo + h * k as f64, (a, b)) {
                    let distinct = match out.last() {
                        Some(l) => (m.y_w - l.y_w).abs() > 1e-7,
                        None => true,
                    };
                    if distinct {
                        out.push(m);
                    }
                }
            }
        }
        out
    }

    /// Newton on `g'(y_w) = 0` inside `bracket`, safeguarded by bisection on the sign of `g'`.
    /// `None` if no interior minimum is found in the bracket.
    pub(super) fn refine_min(
        &self,
        s: SideSign,
        y: f64,
        phi: f64,
        start: f64,
        bracket: (f64, f64),
    ) -> Option<GapMin> {
        let (mut a, mut b) = bracket;
        let (ga, gb) = (self.gap(s, y, phi, a)?.1, self.gap(s, y, phi, b)?.1);
        if !(ga < 0.0 && gb > 0.0) {
            // Not a bracketed minimum: try plain Newton from `start` and accept only a true
            // minimum inside the bracket.
            let mut x = start;
            for _ in 0..30 {
                let (_, g1, g2) = self.gap(s, y, phi, x)?;
                if g2 <= 0.0 {
                    return None;
                }
                let dx = g1 / g2;
                x -= dx;
                if !(x > a && x < b) {
                    return None;
                }
                if dx.abs() < 1e-13 {
                    let (g0, _, _) = self.gap(s, y, phi, x)?;
                    return Some(GapMin { y_w: x, gap0: g0 });
                }
            }
            return None;
        }
        let mut x = start.clamp(a, b);
        for _ in 0..100 {
            let (_, g1, g2) = self.gap(s, y, phi, x)?;
            if g1 < 0.0 {
                a = x;
            } else {
                b = x;
            }
            let newton = if g2 > 0.0 { x - g1 / g2 } else { f64::NAN };
            let next = if newton > a && newton < b {
                newton
            } else {
                0.5 * (a + b)
            };
            let done = (next - x).abs() < 1e-13 || (b - a) < 1e-13;
            x = next;
            if done {
                break;
            }
        }
        let (g0, _, _) = self.gap(s, y, phi, x)?;
        Some(GapMin { y_w: x, gap0: g0 })
    }

    /// Follow the gap downhill from `start` (steps doubling from 10 µm) until `g'` changes sign,
    /// then refine inside that bracket: the local minimum whose basin contains `start`.
    pub(super) fn descend_min(&self, s: SideSign, y: f64, phi: f64, start: f64) -> Option<GapMin> {
        let (_, g1, _) = self.gap(s, y, phi, start)?;
        if g1 == 0.0 {
            let (g0, _, _) = self.gap(s, y, phi, start)?;
            return Some(GapMin {
                y_w: start,
                gap0: g0,
            });
        }
        let dir = -g1.signum();
        let (mut prev, mut step) = (start, 1e-5);
        for _ in 0..40 {
            let x = prev + dir * step;
            let (_, gx, _) = self.gap(s, y, phi, x)?;
            if gx * dir > 0.0 || gx == 0.0 {
                let bracket = if dir > 0.0 { (prev, x) } else { (x, prev) };
                return self.refine_min(s, y, phi, 0.5 * (prev + x), bracket);
            }
            prev = x;
            step *= 2.0;
            if (prev - start).abs() > 0.05 {
                return None;
            }
        }
        None
    }

    /// Knife edge: the wheel point above the knife (Newton on `Y(y_w) = s·Y_ref`).
    fn knife_point(&self, s: SideSign, y: f64, phi: f64, start: f64) -> Option<f64> {
        let target = s * self.y_ref;
        let mut x = start;
        for _ in 0..50 {
            let w = self.wheel_point(s, y, phi, x)?;
            let dx = (w.y - target) / w.dy;
            x -= dx;
            if dx.abs() < 1e-15 {
                return Some(x);
            }
        }
        Some(x)
    }

    /// Gap `h(φ)` of the supporting point on side `s` at `zc = 0`, its total derivative in `φ`
    /// (envelope theorem for a minimum; chain rule for a knife edge), and the point.
    fn support(&self, s: SideSign, y: f64, phi: f64, y_w: f64) -> Option<(f64, f64, f64)> {
        if self.rail.is_none() {
            let x = self.knife_point(s, y, phi, y_w)?;
            let w = self.wheel_point(s, y, phi, x)?;
            // Chain rule through the wheel abscissa that stays above the knife.
            let dxdphi = -w.py / w.dy;
            return Some((w.z, w.pz + w.dz * dxdphi, x));
        }
        let m = self.descend_min(s, y, phi, y_w)?;
        let w = self.wheel_point(s, y, phi, m.y_w)?;
        let (_, r1, _, _) = self.rail_at(s, w.y)?;
        // Envelope theorem: dh/dφ = ∂g/∂φ at the fixed minimum.
        Some((m.gap0, w.pz - r1 * w.py, m.y_w))
    }

    /// `F(φ) = h_L(φ) − h_R(φ)` and `dF/dφ`, updating the supporting abscissae.
    fn roll_residual(
        &self,
        y: f64,
        phi: f64,
        x: &mut (f64, f64),
    ) -> Result<(f64, f64, f64), GeometryError> {
        let (hl, dl, nl) = self
            .support(1.0, y, phi, x.0)
            .ok_or(GeometryError::NoContact { y, side: "left" })?;
        let (hr, dr, nr) = self
            .support(-1.0, y, phi, x.1)
            .ok_or(GeometryError::NoContact { y, side: "right" })?;
        *x = (nl, nr);
        Ok((hl - hr, dl - dr, hl))
    }

    /// Solve the rigid contact at excursion `y`: roll `φ` such that the supporting points of both
    /// wheels touch, from initial roll `phi0` and supporting wheel abscissae `(yl, yr)`. Newton
    /// on `F(φ) = h_L − h_R` (`F` increases with `φ`), falling back to bracketing and bisection
    /// if Newton stalls. Returns `(φ, zc, yl, yr)`.
    pub(super) fn solve_roll(
        &self,
        y: f64,
        phi0: f64,
        yl: f64,
        yr: f64,
    ) -> Result<(f64, f64, f64, f64), GeometryError> {
        let mut x = (yl, yr);
        let mut phi = phi0;
        for _ in 0..30 {
            let (f, df, hl) = self.roll_residual(y, phi, &mut x)?;
            if f.abs() < 1e-16 {
                return Ok((phi, -hl, x.0, x.1));
            }
            let step = f / df;
            if !step.is_finite() || step.abs() > 0.05 {
                break;
            }
            phi -= step;
            if step.abs() < 1e-15 {
                let (_, _, hl) = self.roll_residual(y, phi, &mut x)?;
                return Ok((phi, -hl, x.0, x.1));
            }
        }
        // Bracket a sign change of F around phi0, then bisect.
        let x0 = (yl, yr);
        let mut xa = x0;
        let fa0 = self.roll_residual(y, phi0, &mut xa)?.0;
        let mut delta = 1e-6;
        let (mut lo, mut hi) = (phi0, phi0);
        let mut found = false;
        while delta < 0.1 {
            let cand = if fa0 > 0.0 {
                phi0 - delta
            } else {
                phi0 + delta
            };
            let mut xc = xa;
            let fc = self.roll_residual(y, cand, &mut xc)?.0;
            if fc * fa0 <= 0.0 {
                (lo, hi) = if fa0 > 0.0 {
                    (cand, phi0)
                } else {
                    (phi0, cand)
                };
                found = true;
                break;
            }
            delta *= 2.0;
        }
        if !found {
            return Err(GeometryError::NotConverged { y });
        }
        let mut xm = xa;
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            let f = self.roll_residual(y, mid, &mut xm)?.0;
            if f > 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
            if hi - lo < 1e-16 {
                break;
            }
        }
        let phi = 0.5 * (lo + hi);
        let (_, _, hl) = self.roll_residual(y, phi, &mut xm)?;
        Ok((phi, -hl, xm.0, xm.1))
    }

    /// Contact quantities at wheel abscissa `y_w` of side `s` in the configuration
    /// `(y, φ, zc)`. For a curve rail `y_w` must be a gap minimum.
    pub(super) fn point_info(
        &self,
        s: SideSign,
        y: f64,
        phi: f64,
        zc: f64,
        y_w: f64,
    ) -> Option<PointInfo> {
        let w = self.wheel_point(s, y, phi, y_w)?;
        let slope = w.dz / w.dy;
        let contact_angle = (s * slope).atan();
        let (vertical_gap, y_r, rail_curvature) = match &self.rail {
            None => (w.z + zc, self.y_ref - s * w.y, self.knife_curvature),
            Some(rail) => {
                let (r, _, _, y_r) = self.rail_at(s, w.y)?;
                let p = rail.eval(y_r)?;
                (w.z + zc - r, y_r, convex_curvature(p.slope, p.second))
            }
        };
        let _ = (w.ddy, w.ddz);
        Some(PointInfo {
            y_w,
            y_r,
            rolling_radius: self.r0 + w.zw,
            contact_angle,
            contact_y: w.y - y,
            vertical_gap,
            wheel_curvature: convex_curvature(w.zw1, w.zw2),
            rail_curvature,
        })
    }
}

/// The gauge point `(y_r, z_r)` of a placed (inclined) rail profile, in its placed
/// coordinates: by `reference`, the gauge-side point `gauge_depth` below the highest point or
/// below the origin, or the explicit point (given before the inclination) rotated by
/// `rotation` as the profile was. `None` for a knife edge.
pub(super) fn gauge_point(
    rail: &Profile,
    gauge_depth: f64,
    reference: GaugeReference,
    rotation: f64,
) -> Result<Option<(f64, f64)>, GeometryError> {
    let Some(spline) = rail.spline() else {
        return Ok(None);
    };
    let (level, name) = match reference {
        GaugeReference::Top => (rail.top().1 - gauge_depth, "top"),
        GaugeReference::Origin => (-gauge_depth, "origin"),
        GaugeReference::Point { y, z } => {
            let (s, c) = rotation.sin_cos();
            let (py, pz) = (y * c + z * s, -y * s + z * c);
            let (lo, hi) = spline.range();
            if !(lo..=hi).contains(&py) {
                return Err(GeometryError::GaugePointOutside {
                    rail: rail.label().to_string(),
                    y_mm: py * 1e3,
                    min_mm: lo * 1e3,
                    max_mm: hi * 1e3,
                });
            }
            return Ok(Some((py, pz)));
        }
    };
    let ys = spline.knots_y();
    let zs = spline.knots_z();
    // Walk from the gauge-side end toward the top; the first upward crossing of the level is on
    // the gauge face.
    for k in (1..ys.len()).rev() {
        let (z_lo, z_hi) = (zs[k], zs[k - 1]);
        if z_lo <= level && z_hi >= level {
            // Bisection on the spline inside the knot interval.
            let (mut a, mut b) = (ys[k - 1], ys[k]);
            for _ in 0..80 {
                let m = 0.5 * (a + b);
                let zm = spline.eval(m).map_or(level, |p| p.z);
                if zm > level {
                    a = m;
                } else {
                    b = m;
                }
            }
            return Ok(Some((0.5 * (a + b), level)));
        }
        if zs[k] > level && k == ys.len() - 1 {
            break;
        }
    }
    Err(GeometryError::NoGaugePoint {
        rail: rail.label().to_string(),
        depth: gauge_depth,
        reference: name,
    })
}
