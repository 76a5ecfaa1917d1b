//! Eigenvalues and eigenvectors of the state matrix, and mode descriptions.
//!
//! Eigenvalues: balancing, Hessenberg reduction and the Francis double-shift QR iteration,
//! eigenvalues only (module `hqr`); when that iteration does not converge within its limit, the
//! same QR with normwise deflation ([`EigenSolver::NormwiseQr`]), then nalgebra's dense real
//! Schur decomposition of the same isolated and balanced matrix ([`EigenSolver::DenseSchur`]);
//! [`spectrum`] says which one answered.
//! Eigenvectors: inverse iteration `v ← (A − σI)⁻¹ v / ‖·‖` with a complex LU of the state
//! matrix, `σ = λ + δ(1 + i)`, `δ = 10⁻¹⁰ (|λ| + ‖A‖_F / dim)`, from a fixed start vector; two
//! or three iterations converge because `σ` is within rounding distance of `λ` (Golub & Van
//! Loan, §7.6.1). The relative residual `‖Av − λv‖ / (‖A‖_F ‖v‖)` is reported with each mode.
//! The critical-speed search instead refines single eigenpairs on the `n × n` quadratic
//! eigenproblem by Newton's method (`refine_quadratic`).

use super::{LinearSystem, StabilityError};
use nalgebra::{Complex, DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// Settings of [`modes`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct EigenSettings {
    /// Convergence tolerance of the QR iteration. Default `f64::EPSILON`.
    pub schur_tol: f64,
    /// Maximum QR iterations (for the whole matrix). Default `10 000`.
    pub max_schur_iterations: usize,
    /// Inverse-iteration sweeps per eigenvector. Default `3`.
    pub inverse_iterations: usize,
    /// When the fast QR does not converge within `max_schur_iterations`, compute the spectrum
    /// by the fallbacks instead (each with the same limit): the same QR with normwise deflation
    /// ([`EigenSolver::NormwiseQr`]), then nalgebra's dense real Schur decomposition
    /// ([`EigenSolver::DenseSchur`]). Default `true`.
    pub dense_fallback: bool,
}

impl Default for EigenSettings {
    fn default() -> Self {
        Self {
            schur_tol: f64::EPSILON,
            max_schur_iterations: 10_000,
            inverse_iterations: 3,
            dense_fallback: true,
        }
    }
}

impl EigenSettings {
    /// Check the settings.
    pub fn validate(&self) -> Result<(), StabilityError> {
        if !(self.schur_tol.is_finite() && self.schur_tol > 0.0) {
            return Err(StabilityError::InvalidSetting {
                name: "schur_tol",
                value: self.schur_tol,
                reason: "must be positive and finite",
            });
        }
        if self.max_schur_iterations == 0 || self.inverse_iterations == 0 {
            return Err(StabilityError::InvalidSetting {
                name: if self.max_schur_iterations == 0 {
                    "max_schur_iterations"
                } else {
                    "inverse_iterations"
                },
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        Ok(())
    }
}

/// One DOF's part in a mode shape.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModeComponent {
    /// DOF index.
    pub dof: usize,
    /// DOF name.
    pub name: String,
    /// Magnitude relative to the largest position component (1 for the largest).
    pub magnitude: f64,
    /// Phase relative to the largest component, rad, in `(−π, π]`.
    pub phase_rad: f64,
}

/// One eigenmode (one of each conjugate pair: `Im λ ≥ 0`).
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// Eigenvalue `λ`, 1/s.
    pub eigenvalue: Complex<f64>,
    /// Damping ratio `ζ = −Re λ / |λ|` (0 for `λ = 0`).
    pub damping_ratio: f64,
    /// Damped natural frequency `|Im λ| / 2π`, Hz.
    pub frequency_hz: f64,
    /// Position part of the eigenvector, normalised so that its largest entry is `1 + 0i`.
    pub shape_vector: DVector<Complex<f64>>,
    /// Mode shape, all DOFs, sorted by decreasing magnitude.
    pub shape: Vec<ModeComponent>,
    /// Relative eigen-residual `‖Av − λv‖ / (‖A‖_F ‖v‖)`.
    pub residual: f64,
}

impl Mode {
    /// The components whose relative magnitude is at least `threshold` (e.g. 0.1).
    pub fn dominant(&self, threshold: f64) -> impl Iterator<Item = &ModeComponent> {
        self.shape.iter().filter(move |c| c.magnitude >= threshold)
    }
}

/// Which eigenvalue solver produced a spectrum.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EigenSolver {
    /// railcurve's eigenvalue-only QR (balancing, Hessenberg form, Francis double-shift QR
    /// with exceptional shifts on the active window only).
    #[default]
    FastQr,
    /// The same QR with the normwise deflation test `|h(k, k−1)| ≤ tol ‖H‖` at the first of
    /// [`NORMWISE_TOLERANCES`] that converges (the first fallback: the fast QR's relative test
    /// cannot be met next to a nearly defective cluster of eigenvalues; the tolerance used is
    /// [`Spectrum::deflation_tol`]).
    NormwiseQr,
    /// nalgebra's dense real Schur decomposition of the same isolated and balanced matrix (the
    /// last fallback).
    DenseSchur,
}

impl std::fmt::Display for EigenSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            EigenSolver::FastQr => "fast QR",
            EigenSolver::NormwiseQr => {
                "QR with normwise deflation (fallback: the fast QR did not converge)"
            }
            EigenSolver::DenseSchur => {
                "dense Schur (fallback: neither the fast QR nor the normwise QR converged)"
            }
        })
    }
}

/// All eigenvalues of a matrix and the solver that produced them ([`spectrum`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrum {
    /// The eigenvalues, in no particular order, complex ones in conjugate pairs.
    pub eigenvalues: Vec<Complex<f64>>,
    /// The solver that converged.
    pub solver: EigenSolver,
    /// Its deflation tolerance, relative (the backward error is about this times `‖A‖`):
    /// `schur_tol` for the fast QR and the dense Schur form, the tolerance used by the
    /// normwise QR.
    pub deflation_tol: f64,
}

/// The deflation tolerances the normwise-QR fallback tries, in order (backward errors of
/// 10⁻¹⁴ to 10⁻¹⁰ ‖A‖; the defective clusters that need them are that sensitive anyway).
pub const NORMWISE_TOLERANCES: [f64; 3] = [1e-14, 1e-12, 1e-10];

/// All eigenvalues of the square real matrix `a`: the fast QR ([`eigenvalues`]) and, if it
/// does not converge within `settings.max_schur_iterations` double-shift steps and
/// `settings.dense_fallback` is set, the fallbacks, each with the same limit: the QR with
/// normwise deflation at the tolerances [`NORMWISE_TOLERANCES`] in turn, then nalgebra's dense
/// real Schur decomposition of the same isolated and balanced matrix.
///
/// # Errors
///
/// [`StabilityError::Dimension`] if `a` is not square, [`StabilityError::NonFinite`] for a
/// non-finite entry, [`StabilityError::EigenNotConverged`] if no solver converged.
pub fn spectrum(a: &DMatrix<f64>, settings: &EigenSettings) -> Result<Spectrum, StabilityError> {
    if a.nrows() != a.ncols() {
        return Err(StabilityError::Dimension {
            what: "state matrix",
            expected: a.nrows(),
            found: a.ncols(),
        });
    }
    if let Some(k) = super::first_non_finite(a.as_slice()) {
        return Err(StabilityError::NonFinite {
            what: "state matrix",
            row: k % a.nrows(),
            col: k / a.nrows(),
        });
    }
    if let Some(eigenvalues) = eigenvalues(a, settings) {
        return Ok(Spectrum {
            eigenvalues,
            solver: EigenSolver::FastQr,
            deflation_tol: settings.schur_tol,
        });
    }
    let failed = StabilityError::EigenNotConverged {
        iterations: settings.max_schur_iterations,
    };
    if !settings.dense_fallback {
        return Err(failed);
    }
    for tol in NORMWISE_TOLERANCES {
        let tol = tol.max(settings.schur_tol);
        if let Some(eigenvalues) =
            super::hqr::eigenvalues_normwise(a, tol, settings.max_schur_iterations)
        {
            return Ok(Spectrum {
                eigenvalues,
                solver: EigenSolver::NormwiseQr,
                deflation_tol: tol,
            });
        }
    }
    super::hqr::eigenvalues_dense_schur(a, settings.max_schur_iterations)
        .map(|eigenvalues| Spectrum {
            eigenvalues,
            solver: EigenSolver::DenseSchur,
            deflation_tol: settings.schur_tol,
        })
        .ok_or(failed)
}

/// Result of [`modes`].
#[derive(Debug, Clone, PartialEq)]
pub struct ModalAnalysis {
    /// All `2n` eigenvalues of the state matrix.
    pub eigenvalues: Vec<Complex<f64>>,
    /// The solver that produced them.
    pub solver: EigenSolver,
    /// Modes (`Im λ ≥ 0`), sorted by increasing damped frequency, then decreasing real part.
    pub modes: Vec<Mode>,
}

/// All eigenvalues of a square real matrix by the fast QR only (balancing, Hessenberg form and
/// the Francis double-shift QR iteration, eigenvalues only), in no particular order, complex
/// ones in conjugate pairs; `None` for a non-finite entry or when the QR iteration exceeds
/// `settings.max_schur_iterations` double-shift steps. [`spectrum`] falls back to a dense Schur
/// decomposition instead.
///
/// # Panics
///
/// If `a` is not square.
pub fn eigenvalues(a: &DMatrix<f64>, settings: &EigenSettings) -> Option<Vec<Complex<f64>>> {
    super::hqr::eigenvalues(a, settings.schur_tol, settings.max_schur_iterations)
}

/// Eigenvector of `a` for eigenvalue `lambda` by inverse iteration; returns `(v, residual)`.
pub(crate) fn eigenvector(
    a: &DMatrix<f64>,
    lambda: Complex<f64>,
    iterations: usize,
) -> (DVector<Complex<f64>>, f64) {
    let dim = a.nrows();
    let anorm = a.norm().max(f64::MIN_POSITIVE);
    let ac: DMatrix<Complex<f64>> = a.map(|x| Complex::new(x, 0.0));
    // A fixed, generic start vector (not orthogonal to any particular eigenvector in practice).
    let start = DVector::from_fn(dim, |i, _| {
        Complex::new(1.0 + 0.1 * i as f64, 0.3 - 0.05 * i as f64)
    });
    let mut best = (start.normalize(), f64::INFINITY);
    let mut delta = 1e-10 * (lambda.norm() + anorm / dim as f64);
    for _ in 0..4 {
        let sigma = lambda + Complex::new(delta, delta);
        let mut b = ac.clone();
        for i in 0..dim {
            b[(i, i)] -= sigma;
        }
        let lu = b.lu();
        let mut v = start.normalize();
        let mut ok = true;
        for _ in 0..iterations {
            match lu.solve(&v) {
                Some(w) if w.iter().all(|z| z.re.is_finite() && z.im.is_finite()) => {
                    let norm = w.norm();
                    if norm == 0.0 {
                        ok = false;
                        break;
                    }
                    v = w.unscale(norm);
                }
                _ => {
                    ok = false;
                    break;
                }
            }
        }
        if ok {
            let r = (&ac * &v - &v * lambda).norm() / anorm;
            if r < best.1 {
                best = (v, r);
            }
            if best.1 < 1e-8 {
                break;
            }
        }
        // Exactly singular (σ hit an eigenvalue) or poor: move the shift further away.
        delta *= 1e3;
    }
    best
}

/// An eigenpair refined by [`refine_quadratic`].
pub(crate) struct RefinedPair {
    /// Eigenvalue.
    pub lambda: Complex<f64>,
    /// Unit position eigenvector.
    pub phi: DVector<Complex<f64>>,
    /// Relative residual.
    pub residual: f64,
}

/// Refine an eigenpair of the quadratic eigenvalue problem of `sys`,
/// `Q(λ) φ = (λ² M − λ ∂f/∂q̇ − ∂f/∂q) φ = 0` (the position part of `A`'s eigenproblem, of
/// size `n` instead of `2n`), from the estimate `(lambda0, phi0)` by Newton's method on
/// `(Q(λ) φ = 0, cᴴφ = 1)` with `c = phi0` (Ruhe 1973, *SIAM J. Numer. Anal.* 10, "Algorithms
/// for the nonlinear eigenvalue problem", inverse iteration): `u = Q(λ)⁻¹ Q′(λ) φ`,
/// `λ ← λ − 1/(cᴴu)`, `φ ← u/(cᴴu)`, with `Q′(λ) = 2λM − ∂f/∂q̇`. Converges quadratically to
/// a simple eigenvalue near `lambda0`; the caller checks that it is the intended one.
///
/// Stops when the relative residual `‖Q(λ)φ‖ / ((|λ|²‖M‖ + |λ|‖∂f/∂q̇‖ + ‖∂f/∂q‖) ‖φ‖)` is
/// below `1e-14`, or after `max_iter` factorisations. Returns the best iterate, or `None` if no
/// residual could be formed.
pub(crate) fn refine_quadratic(
    sys: &LinearSystem,
    lambda0: Complex<f64>,
    phi0: &DVector<Complex<f64>>,
    max_iter: usize,
) -> Option<RefinedPair> {
    let n = sys.n_dof();
    let c = if phi0.len() == n && phi0.norm() > 0.0 {
        phi0.normalize()
    } else {
        DVector::from_fn(n, |i, _| {
            Complex::new(1.0 + 0.1 * i as f64, 0.3 - 0.05 * i as f64)
        })
        .normalize()
    };
    let (mn, cn, kn) = (sys.mass.norm(), sys.dfdqd.norm(), sys.dfdq.norm());
    // Q(λ) and its LU factors, column-major, overwritten at every step.
    let mut q = vec![Complex::new(0.0, 0.0); n * n];
    let mut perm = vec![0usize; n];
    let mut u = DVector::from_element(n, Complex::new(0.0, 0.0));
    let mut lambda = lambda0;
    let mut phi = c.clone();
    let mut best: Option<(Complex<f64>, DVector<Complex<f64>>, f64)> = None;
    let mut factorisations = 0;
    // The three matrices as column-major slices (the same entries as `(i, j)` indexing).
    let (ms, cs, ks) = (
        sys.mass.as_slice(),
        sys.dfdqd.as_slice(),
        sys.dfdq.as_slice(),
    );
    loop {
        for (((qe, &m), &c), &k) in q.iter_mut().zip(ms).zip(cs).zip(ks) {
            *qe = m * lambda * lambda - c * lambda - k;
        }
        let scale = (lambda.norm_sqr() * mn + lambda.norm() * cn + kn).max(f64::MIN_POSITIVE);
        // ‖Q(λ) φ‖.
        let mut qphi = 0.0;
        for i in 0..n {
            let mut s = Complex::new(0.0, 0.0);
            for j in 0..n {
                s += q[i + j * n] * phi[j];
            }
            qphi += s.norm_sqr();
        }
        let residual = qphi.sqrt() / (scale * phi.norm());
        if !residual.is_finite() {
            break;
        }
        let improved = best.as_ref().is_none_or(|b| residual < b.2);
        if improved {
            best = Some((lambda, phi.clone(), residual));
        }
        // Converged, out of steps, or at the rounding floor (Newton's quadratic convergence
        // made no progress).
        if residual < 1e-14 || factorisations >= max_iter || (factorisations > 0 && !improved) {
            break;
        }
        factorisations += 1;
        // u = Q(λ)⁻¹ Q′(λ) φ, Q′(λ) = 2λM − ∂f/∂q̇.
        let two_l = lambda * 2.0;
        for i in 0..n {
            let mut s = Complex::new(0.0, 0.0);
            for j in 0..n {
                s += (ms[i + j * n] * two_l - cs[i + j * n]) * phi[j];
            }
            u[i] = s;
        }
        if !complex_lu_solve(&mut q, &mut perm, n, u.as_mut_slice()) {
            break; // Q(λ) exactly singular: λ is an eigenvalue to working precision.
        }
        let cu = c.dotc(&u);
        if (cu.re == 0.0 && cu.im == 0.0) || !cu.re.is_finite() || !cu.im.is_finite() {
            break;
        }
        lambda -= cu.inv();
        phi.copy_from(&u);
        phi /= cu;
    }
    best.map(|(lambda, phi, residual)| RefinedPair {
        lambda,
        phi: phi.normalize(),
        residual,
    })
}

/// Solve `A x = b` in place (`b` becomes `x`) by LU with partial pivoting (Golub & Van Loan
/// 2013, Alg. 3.4.1) of the column-major `n × n` complex `a`, which is overwritten by its
/// factors; `perm` is scratch of length `n`. `false` if a pivot is exactly zero.
pub(crate) fn complex_lu_solve(
    a: &mut [Complex<f64>],
    perm: &mut [usize],
    n: usize,
    b: &mut [Complex<f64>],
) -> bool {
    for k in 0..n {
        let mut p = k;
        let norm1 = |z: Complex<f64>| z.re.abs() + z.im.abs();
        let mut best = norm1(a[k + k * n]);
        for i in k + 1..n {
            let v = norm1(a[i + k * n]);
            if v > best {
                best = v;
                p = i;
            }
        }
        if best == 0.0 {
            return false;
        }
        perm[k] = p;
        if p != k {
            for j in 0..n {
                a.swap(k + j * n, p + j * n);
            }
        }
        let inv = a[k + k * n].inv();
        for i in k + 1..n {
            a[i + k * n] *= inv;
        }
        for j in k + 1..n {
            let akj = a[k + j * n];
            if akj.re == 0.0 && akj.im == 0.0 {
                continue;
            }
            for i in k + 1..n {
                let l = a[i + k * n];
                a[i + j * n] -= l * akj;
            }
        }
    }
    for (k, &p) in perm.iter().enumerate() {
        b.swap(k, p);
    }
    for j in 0..n {
        let bj = b[j];
        for i in j + 1..n {
            b[i] -= a[i + j * n] * bj;
        }
    }
    for j in (0..n).rev() {
        b[j] /= a[j + j * n];
        let bj = b[j];
        for i in 0..j {
            b[i] -= a[i + j * n] * bj;
        }
    }
    true
}

/// Modal assurance criterion `MAC(a, b) = |aᴴb|² / (‖a‖² ‖b‖²)` ∈ [0, 1] of two mode shapes
/// (0 if either is zero).
pub fn mac(a: &DVector<Complex<f64>>, b: &DVector<Complex<f64>>) -> f64 {
    let d = a.dotc(b).norm();
    let den = a.norm_squared() * b.norm_squared();
    if den > 0.0 {
        d * d / den
    } else {
        0.0
    }
}

/// Describe the position part `phi` of an eigenvector: normalised vector and components.
pub(crate) fn describe_shape(
    phi: DVector<Complex<f64>>,
    names: &[String],
) -> (DVector<Complex<f64>>, Vec<ModeComponent>) {
    let (imax, _) = phi.iter().enumerate().fold((0, -1.0), |(bi, bm), (i, z)| {
        if z.norm() > bm {
            (i, z.norm())
        } else {
            (bi, bm)
        }
    });
    let pivot = phi[imax];
    let phi = if pivot.norm() > 0.0 {
        phi.map(|z| z / pivot)
    } else {
        phi
    };
    let mut shape: Vec<ModeComponent> = phi
        .iter()
        .enumerate()
        .map(|(i, z)| ModeComponent {
            dof: i,
            name: names.get(i).cloned().unwrap_or_else(|| format!("q{i}")),
            magnitude: z.norm(),
            phase_rad: if z.norm() > 0.0 { z.arg() } else { 0.0 },
        })
        .collect();
    shape.sort_by(|a, b| b.magnitude.total_cmp(&a.magnitude).then(a.dof.cmp(&b.dof)));
    (phi, shape)
}

/// Build a [`Mode`] for eigenvalue `lambda` of state matrix `a` (of a system with `n` DOFs).
pub(crate) fn mode_of(
    a: &DMatrix<f64>,
    lambda: Complex<f64>,
    names: &[String],
    settings: &EigenSettings,
) -> Mode {
    let n = names.len();
    let (v, residual) = eigenvector(a, lambda, settings.inverse_iterations);
    let phi = v.rows(0, n).into_owned();
    let (shape_vector, shape) = describe_shape(phi, names);
    let mag = lambda.norm();
    Mode {
        eigenvalue: lambda,
        damping_ratio: if mag > 0.0 { -lambda.re / mag } else { 0.0 },
        frequency_hz: lambda.im.abs() / (2.0 * std::f64::consts::PI),
        shape_vector,
        shape,
        residual,
    }
}

/// Eigen analysis of a linear system (see the module docs).
pub fn modes(
    sys: &LinearSystem,
    settings: &EigenSettings,
) -> Result<ModalAnalysis, StabilityError> {
    settings.validate()?;
    let a = sys.state_matrix()?;
    let Spectrum {
        eigenvalues: eig,
        solver,
        ..
    } = spectrum(&a, settings)?;
    let mut modes: Vec<Mode> = eig
        .iter()
        .filter(|z| z.im >= 0.0)
        .map(|&z| mode_of(&a, z, &sys.dof_names, settings))
        .collect();
    modes.sort_by(|a, b| {
        a.frequency_hz
            .total_cmp(&b.frequency_hz)
            .then(b.eigenvalue.re.total_cmp(&a.eigenvalue.re))
    });
    Ok(ModalAnalysis {
        eigenvalues: eig,
        solver,
        modes,
    })
}
