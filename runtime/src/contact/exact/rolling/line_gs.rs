//! The fast path of the steady rolling problem: a nonlinear block Gauss–Seidel iteration over
//! the grid's lines in the rolling direction, with the local Coulomb projection per element.
//! It belongs to the family of Vollebregt's Gauss–Seidel solvers in CONTACT (ConvexGS and
//! SteadyGS, described in Vollebregt's *User guide for CONTACT*, Vortech; his normal solver is
//! in *J. Comput. Phys.* 257, 2014). Here whole lines in the rolling direction are the blocks,
//! and the details below are this implementation's, not a transcription of CONTACT. Its cost is
//! influence products only: no matrix is factorised, and the steady operator `D` is never
//! assembled.
//!
//! # The iteration
//!
//! The steady discrete problem is `s = w + D q` with Coulomb's law on every loaded element
//! (module docs of [`super`]). One *sweep* visits the lines `y = const` of the grid in
//! ascending `y`; on each line it
//!
//! 1. holds the tractions of all other lines fixed, so that the line sees the slip
//!    `s = s_off + D_ll q_l` with its own Toeplitz block `D_ll` (the couplings within the line,
//!    which carry the difference operator's strong upstream term);
//! 2. relaxes the line by up to [`LINE_SWEEPS`] element-by-element Gauss–Seidel passes in
//!    ascending `x` (from the trailing to the leading edge), each element solved exactly for its
//!    own traction with everything else fixed: with `s = s₀ + diag(D_xx⁰, D_yy⁰) q_i` it is in
//!    adhesion if `q_i = −s₀/D⁰` lies inside the bound `μ p_i`, else in slip with
//!    `q_i = −μ p_i t`, `t = s₀/(μ p_i D⁰ + λ)`, `|t| = 1`, `λ ≥ 0` (the slip antiparallel to
//!    the traction), the secular equation of a trust-region step, solved by Newton's method on
//!    `1 − 1/|t(λ)|` (Moré & Sorensen 1983), which is concave and nearly linear in `λ`: from
//!    the element's multiplier of the previous pass, one or two steps;
//! 3. adds the line's change to the slip of every other line (the influence product, as a
//!    one-dimensional Toeplitz convolution along `x` per pair of lines, from the tabulated
//!    offsets; the table fits in the first-level cache). The convolution is blocked: the sums
//!    of 16 (then 8, 4, 1) targets stay in registers while the sources stream past.
//!
//! The slip `s = w + Dq` is carried along incrementally and recomputed from scratch at the end
//! (and every [`REFRESH`] sweeps), so the returned slips and states are those of the returned
//! tractions. Converged when no traction changes by more than the tolerance times `μ p_max` in
//! a sweep (for `μ = ∞`: times the largest traction) **and** every line's last pass changed it
//! by no more than that: a line that uses up its [`LINE_SWEEPS`] passes without settling may
//! cycle, and a cycle whose period divides the passes shows no net change over the sweep (seen
//! with the elements of a line visited from the leading edge, which then "converged" to wrong
//! tractions and now reports [`ExactError::NotConverged`]).
//!
//! On x86-64 processors with AVX2 the sweep runs in a copy compiled for AVX2 (chosen at run
//! time): the same operations in the same order, four lanes wide instead of two and without
//! fused multiply–adds, so the results are identical bit for bit (a test holds them so).
//!
//! Anderson acceleration of the sweep map was tried again (the slip of a mixed iterate is the
//! same combination of the sweeps' slips, so mixing needs no product): depth 2 to 5 took the
//! 20 × 20 case of the bench from 42 to 38–39 sweeps and saved no time; it is not kept.
//!
//! # Why lines, and why this order
//!
//! `D = (A − A⁺)/Δ` is a difference operator: the coefficient of an element's upstream
//! neighbour is minus its own diagonal. An element-by-element Gauss–Seidel converges only with
//! the elements in ascending `x`, and slowly (132 sweeps on 20 × 20); it diverges in the other
//! orders tried. Solving the couplings within a line
//! together removes that term from the splitting; what is left between lines decays like the
//! `x`-derivative of Cerruti's kernel, and the line iteration converges. The order was settled
//! by experiment, not by a proof: lines in ascending `y` with elements in ascending `x`
//! converge in 25–50 sweeps to 1e-10 on the grids and creepages of the tests (8 × 8 to
//! 20 × 20, a/b from 0.5 to 4, partial slip with spin, pure creepages, full sliding; 73 sweeps
//! on 40 × 40: the contraction per sweep weakens slowly with the grid); visiting
//! the lines alternately up and down (symmetric Gauss–Seidel) or the elements from the leading
//! edge diverges. A sweep that produces a non-finite traction, or a sweep limit reached, is
//! reported as [`ExactError::NotConverged`], never returned as a solution.

use super::{assemble, rigid_slip, RollingSettings, RollingSolution, TangentialInfluence};
use crate::contact::creep::Creepages;
use crate::contact::exact::{ExactError, Grid};

/// Gauss–Seidel passes over the elements of one line per sweep (fewer when the line has
/// settled, see [`SETTLE`]).
pub const LINE_SWEEPS: usize = 10;

/// A line is relaxed until its change in a pass falls below this fraction of the previous
/// sweep's largest change (or a tenth of the tolerance): solving a line more exactly than the
/// sweep is converged costs passes and gains no sweeps.
pub const SETTLE: f64 = 0.03;

/// The slip is recomputed from the tractions every this many sweeps (against the drift of the
/// incremental updates).
pub const REFRESH: usize = 50;

/// The steady-operator coefficients `D(di, dj)` for `di ∈ [−(nx − 1), nx − 1]`,
/// `dj ∈ [−(ny − 1), ny − 1]`, row `dj` contiguous in `di`.
struct DTable {
    nx: usize,
    ny: usize,
    xx: Vec<f64>,
    xy: Vec<f64>,
    yy: Vec<f64>,
}

impl DTable {
    fn new(inf: &TangentialInfluence) -> Self {
        let (nx, ny) = (inf.nx, inf.ny);
        let (cols, rows) = (2 * nx - 1, 2 * ny - 1);
        let mut t = Self {
            nx,
            ny,
            xx: Vec::with_capacity(cols * rows),
            xy: Vec::with_capacity(cols * rows),
            yy: Vec::with_capacity(cols * rows),
        };
        for dj in 0..rows {
            for di in 0..cols {
                let (a, b, c) = inf.d(
                    di as isize - (nx as isize - 1),
                    dj as isize - (ny as isize - 1),
                );
                t.xx.push(a);
                t.xy.push(b);
                t.yy.push(c);
            }
        }
        t
    }

    /// Start of row `dj` (field line minus source line).
    #[inline]
    fn row(&self, dj: isize) -> usize {
        (dj + self.ny as isize - 1) as usize * (2 * self.nx - 1)
    }

    /// `(D_xx, D_xy, D_yy)` at offset `(di, dj)`.
    #[inline]
    fn at(&self, di: isize, dj: isize) -> (f64, f64, f64) {
        let k = self.row(dj) + (di + self.nx as isize - 1) as usize;
        (self.xx[k], self.xy[k], self.yy[k])
    }
}

/// The element's own traction with everything else fixed: `s = s0 + diag(dxx, dyy) q`,
/// `|q| ≤ g`, Coulomb (module docs). Returns the traction and whether it slips.
///
/// In slip the multiplier `λ ≥ 0` solves `|u(λ)| = 1`, `u = s0/(g D⁰ + λ)` componentwise, the
/// secular equation of a trust-region step with a diagonal matrix. It is solved by Newton's
/// method on `h(λ) = 1 − 1/|u(λ)|` rather than on `|u|² − 1` (Moré & Sorensen, *SIAM J. Sci.
/// Stat. Comput.* 4, 1983, 553–572): `1/|u|` is concave and increasing in `λ`, and linear when
/// `D⁰_xx = D⁰_yy`, so Newton from below the root stays below it and converges in one to three
/// steps (`D⁰_xx`, `D⁰_yy` differ by the Poisson terms only), where the squared form, convex
/// with a pole, took many.
#[inline(always)]
fn local(s0x: f64, s0y: f64, d: &Diag, g: f64, lam: &mut f64) -> (f64, f64, bool) {
    let (qx, qy) = (-s0x * d.inv_xx, -s0y * d.inv_yy);
    // (No `hypot`: libm's is the slowest part of the sweep; the squares cannot overflow for
    // tractions of physical size, and an infinite bound admits everything.)
    if qx * qx + qy * qy <= g * g {
        return (qx, qy, false);
    }
    let (ax, ay) = (g * d.xx, g * d.yy);
    // From below the root (h < 0, |u| > 1): the previous sweep's multiplier if it is still
    // below, else the lower bound |s0| − max(g D⁰) (there |u| ≥ 1), else 0 (where the adhesion
    // traction exceeds the bound, |u| > 1).
    let s0 = (s0x * s0x + s0y * s0y).sqrt();
    let lo = (s0 - ax.max(ay)).max(0.0);
    // u = s0/(a + λ) and 1/(a + λ), componentwise, and |u|².
    let at = |l: f64| {
        let (rx, ry) = (1.0 / (ax + l), 1.0 / (ay + l));
        let (ux, uy) = (s0x * rx, s0y * ry);
        (ux, uy, rx, ry, ux * ux + uy * uy)
    };
    // From the previous sweep's multiplier (or the lower bound): a Newton step from above the
    // root lands below it too (the tangent of a concave function lies above it), and none
    // is taken below `lo`, where h ≤ 0 still.
    let mut l = if *lam > lo { *lam } else { lo };
    let (mut ux, mut uy, mut rx, mut ry, mut m2) = at(l);
    let mut converged = false;
    for _ in 0..60 {
        let e = m2 - 1.0;
        // |u| = 1 to 1e-14: the direction is normalised below, so this is ample.
        if e.abs() <= 1e-14 {
            converged = true;
            break;
        }
        // h = 1 − 1/|u|, h′ = (Σ u_i²/(a_i + λ))/|u|³: the step −h/h′ = |u|²(|u| − 1)/Σ,
        // with |u| − 1 = √(1 + e) − 1 by its series near the root (relative error below e⁴).
        let root_m1 = if e.abs() < 1e-4 {
            e * (0.5 - e * (0.125 - 0.0625 * e))
        } else {
            m2.sqrt() - 1.0
        };
        let w = ux * ux * rx + uy * uy * ry;
        let mut next = l + m2 * root_m1 / w;
        if next < lo {
            next = lo;
        }
        if !(next != l && next.is_finite()) {
            break;
        }
        l = next;
        (ux, uy, rx, ry, m2) = at(l);
    }
    *lam = l;
    let (tx, ty) = (-ux, -uy);
    if converged {
        // 1/|u| = 1 − e/2 to e² (|e| ≤ 1e-14): on the bound to rounding.
        let f = g * (1.0 - 0.5 * (m2 - 1.0));
        return (f * tx, f * ty, true);
    }
    let tn = m2.sqrt();
    if tn > 0.0 && tn.is_finite() {
        let f = g / tn;
        (f * tx, f * ty, true)
    } else {
        // No slip direction (s0 = 0 cannot exceed the bound); keep the bound's magnitude along
        // the adhesion traction.
        let qn = (qx * qx + qy * qy).sqrt();
        (g * qx / qn, g * qy / qn, true)
    }
}

/// The diagonal `D⁰ = D(0, 0)` of the steady operator and its inverse.
struct Diag {
    xx: f64,
    yy: f64,
    inv_xx: f64,
    inv_yy: f64,
}

/// `s[lo..=hi] += D(i − il, dj) · δq` for one source element at `il` of a line `dj` away, on
/// the full-grid rows `sx`, `sy` of the target line.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn add_source(
    t: &DTable,
    dj: isize,
    il: usize,
    dqx: f64,
    dqy: f64,
    lo: usize,
    hi: usize,
    sx: &mut [f64],
    sy: &mut [f64],
) {
    // Table index of target i: row + i − il + nx − 1.
    let base = t.row(dj) + t.nx - 1 + lo - il;
    let len = hi + 1 - lo;
    let (xx, xy, yy) = (
        &t.xx[base..base + len],
        &t.xy[base..base + len],
        &t.yy[base..base + len],
    );
    let (sx, sy) = (&mut sx[lo..lo + len], &mut sy[lo..lo + len]);
    for k in 0..len {
        sx[k] += xx[k] * dqx + xy[k] * dqy;
        sy[k] += xy[k] * dqx + yy[k] * dqy;
    }
}

/// `s[i] += Σ_l D(i − l, dj) q[l]` over the sources `l ∈ [slo, shi]` of one line for the
/// targets `i ∈ [lo, hi]` of a line `dj` away (`q`, `s` the full-grid rows of the two lines):
/// one Toeplitz block of the influence product. The targets are taken in blocks of [`BLOCK`],
/// whose sums stay in registers while the sources stream past (per source: three table loads and
/// two broadcasts for `2 BLOCK` products; the per-source update of [`add_source`] reads and writes
/// the targets' slip for each source).
#[inline(always)]
// `i + n <= hi + 1` reads as "n more targets fit", also for n = 1.
#[allow(clippy::too_many_arguments, clippy::int_plus_one)]
fn add_line(
    t: &DTable,
    dj: isize,
    qx: &[f64],
    qy: &[f64],
    (slo, shi): (usize, usize),
    (lo, hi): (usize, usize),
    sx: &mut [f64],
    sy: &mut [f64],
) {
    let r = t.row(dj);
    let w = 2 * t.nx - 1;
    let (xx, xy, yy) = (&t.xx[r..r + w], &t.xy[r..r + w], &t.yy[r..r + w]);
    let (qx, qy) = (&qx[slo..=shi], &qy[slo..=shi]);
    let nx1 = t.nx - 1;
    let mut i = lo;
    // Blocks of BLOCK targets, then the rest in blocks of 8, 4 and 1.
    macro_rules! blocks_of {
        ($($n:expr),*) => {$(
            while i + $n <= hi + 1 {
                block::<$n>(xx, xy, yy, qx, qy, nx1 + i - slo, &mut sx[i..], &mut sy[i..]);
                i += $n;
            }
        )*};
    }
    blocks_of!(BLOCK, 8, 4, 1);
}

/// Targets per block of [`add_line`].
const BLOCK: usize = 16;

/// `N` targets of [`add_line`]: the first target's table index for the first source is `b0`
/// (it falls by one per source).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn block<const N: usize>(
    xx: &[f64],
    xy: &[f64],
    yy: &[f64],
    qx: &[f64],
    qy: &[f64],
    b0: usize,
    sx: &mut [f64],
    sy: &mut [f64],
) {
    let (mut ax, mut ay) = ([0.0f64; N], [0.0f64; N]);
    for (l, (px, py)) in qx.iter().zip(qy).enumerate() {
        let b = b0 - l;
        let (a, c, e): (&[f64; N], &[f64; N], &[f64; N]) = match (
            xx[b..b + N].try_into(),
            xy[b..b + N].try_into(),
            yy[b..b + N].try_into(),
        ) {
            (Ok(a), Ok(c), Ok(e)) => (a, c, e),
            _ => unreachable!("slices of length N"),
        };
        for k in 0..N {
            ax[k] += a[k] * px + c[k] * py;
            ay[k] += c[k] * px + e[k] * py;
        }
    }
    for k in 0..N {
        sx[k] += ax[k];
        sy[k] += ay[k];
    }
}

/// The loaded elements of one line `y = const`: `i` from `lo` to `hi` (unloaded ones inside
/// that range are skipped by `loaded`).
struct Line {
    j: usize,
    lo: usize,
    hi: usize,
}

/// Solve the steady problem by the line Gauss–Seidel iteration (module docs).
#[allow(clippy::too_many_arguments)]
pub(super) fn solve(
    influence: &TangentialInfluence,
    grid: &Grid,
    pressure: &[f64],
    c: &Creepages,
    friction: f64,
    settings: &RollingSettings,
    start: Option<&RollingSolution>,
) -> Result<RollingSolution, ExactError> {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") {
        // SAFETY: `solve_avx2` only needs AVX2, which this processor has (checked above).
        return unsafe { solve_avx2(influence, grid, pressure, c, friction, settings, start) };
    }
    solve_impl(influence, grid, pressure, c, friction, settings, start)
}

/// [`solve_impl`] compiled for processors with AVX2: the same operations in the same order
/// (no fused multiply–add), four lanes wide instead of two, so the results are identical.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[allow(clippy::too_many_arguments)]
fn solve_avx2(
    influence: &TangentialInfluence,
    grid: &Grid,
    pressure: &[f64],
    c: &Creepages,
    friction: f64,
    settings: &RollingSettings,
    start: Option<&RollingSolution>,
) -> Result<RollingSolution, ExactError> {
    solve_impl(influence, grid, pressure, c, friction, settings, start)
}

/// The iteration (module docs); inlined into [`solve`] and its AVX2 variant.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn solve_impl(
    influence: &TangentialInfluence,
    grid: &Grid,
    pressure: &[f64],
    c: &Creepages,
    friction: f64,
    settings: &RollingSettings,
    start: Option<&RollingSolution>,
) -> Result<RollingSolution, ExactError> {
    let (nx, ny, n) = (grid.nx, grid.ny, grid.len());
    let loaded: Vec<bool> = pressure.iter().map(|p| *p > 0.0).collect();
    let lines: Vec<Line> = (0..ny)
        .filter_map(|j| {
            let row = &loaded[j * nx..(j + 1) * nx];
            let lo = row.iter().position(|l| *l)?;
            let hi = row.iter().rposition(|l| *l)?;
            Some(Line { j, lo, hi })
        })
        .collect();

    let bound: Vec<f64> = pressure.iter().map(|p| friction * p).collect();
    let zero = || {
        let z = vec![0.0; n];
        assemble(
            grid,
            pressure,
            friction,
            z.clone(),
            z.clone(),
            z.clone(),
            z,
            0,
        )
    };
    if lines.is_empty() || friction == 0.0 {
        return Ok(zero());
    }
    let t = DTable::new(influence);
    let (d0x, d0xy, d0y) = t.at(0, 0);
    let diag = Diag {
        xx: d0x,
        yy: d0y,
        inv_xx: 1.0 / d0x,
        inv_yy: 1.0 / d0y,
    };
    let (wx, wy): (Vec<f64>, Vec<f64>) = (0..n)
        .map(|k| {
            if loaded[k] {
                rigid_slip(grid, c, k)
            } else {
                (0.0, 0.0)
            }
        })
        .unzip();
    let (mut qx, mut qy) = (vec![0.0; n], vec![0.0; n]);
    if let Some(s) = start.filter(|s| s.grid.nx == nx && s.grid.ny == ny) {
        for k in (0..n).filter(|k| loaded[*k]) {
            let (a, b) = (s.traction_x[k], s.traction_y[k]);
            let (qn, g) = (a.hypot(b), bound[k]);
            let f = if qn > g && qn > 0.0 { g / qn } else { 1.0 };
            if (a * f).is_finite() && (b * f).is_finite() {
                qx[k] = a * f;
                qy[k] = b * f;
            }
        }
    }
    // s = w + D q on the loaded elements, from scratch.
    let slip_from_scratch = |qx: &[f64], qy: &[f64], sx: &mut [f64], sy: &mut [f64]| {
        sx.copy_from_slice(&wx);
        sy.copy_from_slice(&wy);
        for src in &lines {
            let rs = src.j * nx;
            for dst in &lines {
                let r = dst.j * nx;
                add_line(
                    &t,
                    dst.j as isize - src.j as isize,
                    &qx[rs..rs + nx],
                    &qy[rs..rs + nx],
                    (src.lo, src.hi),
                    (dst.lo, dst.hi),
                    &mut sx[r..r + nx],
                    &mut sy[r..r + nx],
                );
            }
        }
    };
    let (mut sx, mut sy) = (wx.clone(), wy.clone());
    if qx.iter().chain(&qy).any(|v| *v != 0.0) {
        slip_from_scratch(&qx, &qy, &mut sx, &mut sy);
    }
    let mut slipping = vec![false; n];
    let mut lam = vec![0.0; n];
    let mut last_change = f64::INFINITY;
    let g_max = bound
        .iter()
        .zip(&loaded)
        .filter(|(_, l)| **l)
        .fold(0.0f64, |m, (g, _)| m.max(*g));
    let (mut dqx, mut dqy) = (vec![0.0; nx], vec![0.0; nx]);
    // The traction scale a line's settling is judged by (for μ = ∞ the largest traction of
    // the previous sweep; none before the first).
    let mut settle_scale = if friction.is_finite() { g_max } else { 0.0 };
    let mut sweeps = 0;
    loop {
        sweeps += 1;
        let mut change = 0.0f64;
        // The largest change in the last pass of a line (the line's own residual).
        let mut unsettled = 0.0f64;
        for line in &lines {
            let r = line.j * nx;
            dqx[line.lo..=line.hi].copy_from_slice(&qx[r + line.lo..=r + line.hi]);
            dqy[line.lo..=line.hi].copy_from_slice(&qy[r + line.lo..=r + line.hi]);
            // Relax the line: its slip is kept exact under its own changes.
            let mut line_change = f64::INFINITY;
            let mut pass = 0;
            while pass < LINE_SWEEPS && line_change > 0.0 {
                pass += 1;
                line_change = 0.0;
                for i in line.lo..=line.hi {
                    let k = r + i;
                    if !loaded[k] {
                        continue;
                    }
                    let s0x = sx[k] - d0x * qx[k] - d0xy * qy[k];
                    let s0y = sy[k] - d0xy * qx[k] - d0y * qy[k];
                    let (ax, ay, sl) = local(s0x, s0y, &diag, bound[k], &mut lam[k]);
                    let (ex, ey) = (ax - qx[k], ay - qy[k]);
                    slipping[k] = sl;
                    if ex == 0.0 && ey == 0.0 {
                        continue;
                    }
                    line_change = line_change.max(ex.abs().max(ey.abs()));
                    qx[k] = ax;
                    qy[k] = ay;
                    add_source(
                        &t,
                        0,
                        i,
                        ex,
                        ey,
                        line.lo,
                        line.hi,
                        &mut sx[r..r + nx],
                        &mut sy[r..r + nx],
                    );
                }
                // A line that has settled well below the sweep's tolerance needs no more passes.
                if line_change
                    <= (0.1 * settings.tolerance * settle_scale).max(SETTLE * last_change)
                {
                    break;
                }
            }
            unsettled = unsettled.max(line_change);
            // The line's change, spread to the other lines.
            for i in line.lo..=line.hi {
                dqx[i] = qx[r + i] - dqx[i];
                dqy[i] = qy[r + i] - dqy[i];
                change = change.max(dqx[i].abs().max(dqy[i].abs()));
            }
            for dst in lines.iter().filter(|d| d.j != line.j) {
                let rd = dst.j * nx;
                add_line(
                    &t,
                    dst.j as isize - line.j as isize,
                    &dqx,
                    &dqy,
                    (line.lo, line.hi),
                    (dst.lo, dst.hi),
                    &mut sx[rd..rd + nx],
                    &mut sy[rd..rd + nx],
                );
            }
        }
        let scale = if friction.is_finite() {
            g_max
        } else {
            qx.iter().chain(&qy).fold(0.0f64, |m, v| m.max(v.abs()))
        };
        if !change.is_finite() || !scale.is_finite() {
            return Err(ExactError::NotConverged {
                iterations: sweeps,
                change: f64::INFINITY,
            });
        }
        if change <= settings.tolerance * scale && unsettled <= settings.tolerance * scale {
            break;
        }
        settle_scale = scale;
        last_change = change;
        if sweeps >= settings.max_iterations {
            return Err(ExactError::NotConverged {
                iterations: sweeps,
                change: change.max(unsettled) / scale.max(f64::MIN_POSITIVE),
            });
        }
        if sweeps % REFRESH == 0 {
            slip_from_scratch(&qx, &qy, &mut sx, &mut sy);
        }
    }
    slip_from_scratch(&qx, &qy, &mut sx, &mut sy);
    for k in 0..n {
        if !(loaded[k] && slipping[k]) {
            sx[k] = 0.0;
            sy[k] = 0.0;
        }
        if !loaded[k] {
            qx[k] = 0.0;
            qy[k] = 0.0;
        }
    }
    Ok(assemble(grid, pressure, friction, qx, qy, sx, sy, sweeps))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::exact::rolling::hertz_pressure;
    use crate::contact::hertz::Material;

    /// The blocked product [`add_line`] against the per-source update [`add_source`] (the
    /// straightforward sum), for every pair of lines of a grid with ragged lines and all
    /// block remainders (lines of 1 to 21 elements).
    #[test]
    fn blocked_product_matches_per_source_updates() {
        let grid = Grid::around(6e-3, 4e-3, 23, 9, 1.0).unwrap();
        let inf = TangentialInfluence::new(&grid, &Material::default());
        let t = DTable::new(&inf);
        let nx = grid.nx;
        let q: Vec<f64> = (0..nx).map(|i| ((i * 7919) % 13) as f64 - 6.0).collect();
        let qy: Vec<f64> = (0..nx).map(|i| ((i * 104729) % 11) as f64 - 5.0).collect();
        // The sums' scale: the largest coefficient times the sources' size and count.
        let scale = t.xx.iter().fold(0.0f64, |m, v| m.max(v.abs())) * 6.0 * nx as f64;
        let mut worst = 0.0f64;
        for dj in -(grid.ny as isize - 1)..grid.ny as isize {
            for (slo, shi, lo, hi) in [(0, 22, 0, 22), (3, 19, 1, 21), (5, 5, 0, 22), (2, 9, 7, 7)]
            {
                let (mut ax, mut ay) = (vec![0.5 * scale; nx], vec![-0.5 * scale; nx]);
                let (mut bx, mut by) = (ax.clone(), ay.clone());
                add_line(&t, dj, &q, &qy, (slo, shi), (lo, hi), &mut ax, &mut ay);
                for il in slo..=shi {
                    add_source(&t, dj, il, q[il], qy[il], lo, hi, &mut bx, &mut by);
                }
                for k in 0..nx {
                    let d = (ax[k] - bx[k]).abs().max((ay[k] - by[k]).abs()) / scale;
                    worst = worst.max(d);
                    if k < lo || k > hi {
                        assert_eq!((ax[k], ay[k]), (0.5 * scale, -0.5 * scale), "outside: {k}");
                    }
                }
            }
        }
        assert!(
            worst < 1e-14,
            "largest difference {worst:e} of the sum's scale"
        );
    }

    /// The AVX2 variant of the sweep performs the same operations in the same order as the
    /// portable one, so both give the same solution bit for bit (where the processor has AVX2;
    /// elsewhere both calls take the portable path).
    #[test]
    fn avx2_variant_equals_the_portable_sweep() {
        let (a, b, load, mu) = (6e-3, 4e-3, 80e3, 0.3);
        let grid = Grid::around(a, b, 14, 12, 1.0).unwrap();
        let p = hertz_pressure(&grid, a, b, load);
        let inf = TangentialInfluence::new(&grid, &Material::default());
        let c = Creepages {
            xi: 1e-3,
            eta: 5e-4,
            phi: 0.3,
        };
        let s = RollingSettings::default();
        let dispatched = solve(&inf, &grid, &p, &c, mu, &s, None).unwrap();
        let portable = solve_impl(&inf, &grid, &p, &c, mu, &s, None).unwrap();
        assert!(dispatched.slip_elements > 0 && dispatched.adhesion_elements > 0);
        assert_eq!(dispatched, portable);
    }
}
