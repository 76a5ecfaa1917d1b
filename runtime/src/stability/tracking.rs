//! Following eigenmodes from one speed to the next: the one matching rule shared by the
//! critical-speed search ([`super::critical`]) and root loci (`railcurve::locus`).
//!
//! A tracked mode is a history of points `(V, λ, φ)`, `φ` the position part of the eigenvector.
//! At a new speed `V` its eigenvalue is predicted by linear interpolation (or extrapolation) in
//! `V` through the two points nearest `V`, and its shape is taken from the nearest point. A
//! candidate eigenpair `(λ, φ)` continues the mode with the *similarity*
//!
//! ```text
//!     s = MAC(φ_ref, φ) − |λ − λ_pred| / (|λ| + |λ_pred|)      ∈ (−1, 1],
//! ```
//!
//! `MAC(a, b) = |aᴴb|² / (‖a‖² ‖b‖²)` the modal assurance criterion (Allemang 2003), so that a
//! mode is matched by its shape first and by eigenvalue proximity second: `s = 1` for the same
//! shape at the predicted eigenvalue, `s ≤ 0` for an orthogonal shape. [`best_match`] picks the
//! candidate of highest similarity for one mode; [`assign`] matches many modes to many
//! candidates greedily, most similar pair first, each mode and candidate used at most once.
//!
//! Where two modes veer or exchange character the rule follows the shapes, which is the usual
//! convention (and can split one physical branch in two).
//!
//! Reference: Allemang, "The modal assurance criterion — twenty years of use and abuse", *Sound
//! and Vibration* 37 (2003) 14–21.

use super::modes::mac;
use nalgebra::{Complex, DVector};

/// How well the eigenpair `(lambda, phi)` continues a mode of shape `reference` whose
/// eigenvalue is predicted to be `predicted` (module docs).
pub fn similarity(
    reference: &DVector<Complex<f64>>,
    predicted: Complex<f64>,
    lambda: Complex<f64>,
    phi: &DVector<Complex<f64>>,
) -> f64 {
    mac(reference, phi)
        - (lambda - predicted).norm() / (lambda.norm() + predicted.norm()).max(f64::MIN_POSITIVE)
}

/// One point of a tracked mode.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackPoint {
    /// Speed, m/s.
    pub speed: f64,
    /// Eigenvalue, 1/s.
    pub lambda: Complex<f64>,
    /// Position part of the eigenvector (any normalisation).
    pub phi: DVector<Complex<f64>>,
}

/// A mode followed over speed: its points in the order they were added.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeTrack {
    points: Vec<TrackPoint>,
}

impl ModeTrack {
    /// A track starting at one point.
    pub fn new(speed: f64, lambda: Complex<f64>, phi: DVector<Complex<f64>>) -> Self {
        Self {
            points: vec![TrackPoint { speed, lambda, phi }],
        }
    }

    /// Add a point.
    pub fn push(&mut self, speed: f64, lambda: Complex<f64>, phi: DVector<Complex<f64>>) {
        self.points.push(TrackPoint { speed, lambda, phi });
    }

    /// The points, in the order they were added.
    pub fn points(&self) -> &[TrackPoint] {
        &self.points
    }

    /// The point nearest `speed` (its shape is the reference there) and the eigenvalue
    /// predicted at `speed` by linear interpolation or extrapolation through the two points
    /// nearest it (the nearest point's eigenvalue if there is only one, or both are at the
    /// same speed).
    pub fn reference(&self, speed: f64) -> (&TrackPoint, Complex<f64>) {
        let mut idx: Vec<usize> = (0..self.points.len()).collect();
        idx.sort_by(|&i, &j| {
            (self.points[i].speed - speed)
                .abs()
                .total_cmp(&(self.points[j].speed - speed).abs())
        });
        let p0 = &self.points[idx[0]];
        let predicted = match idx.get(1).map(|&i| &self.points[i]) {
            Some(p1) if p1.speed != p0.speed => {
                p0.lambda + (p1.lambda - p0.lambda) * ((speed - p0.speed) / (p1.speed - p0.speed))
            }
            _ => p0.lambda,
        };
        (p0, predicted)
    }

    /// The similarity of the candidate `(lambda, phi)` at `speed` to this track.
    pub fn similarity_at(
        &self,
        speed: f64,
        lambda: Complex<f64>,
        phi: &DVector<Complex<f64>>,
    ) -> f64 {
        let (reference, predicted) = self.reference(speed);
        similarity(&reference.phi, predicted, lambda, phi)
    }
}

/// The index of the candidate `(λ, φ)` most similar to the mode of shape `reference` predicted
/// at `predicted` (`None` for no candidates).
pub fn best_match<'a>(
    reference: &DVector<Complex<f64>>,
    predicted: Complex<f64>,
    candidates: impl IntoIterator<Item = (Complex<f64>, &'a DVector<Complex<f64>>)>,
) -> Option<usize> {
    candidates
        .into_iter()
        .enumerate()
        .map(|(i, (l, phi))| (i, similarity(reference, predicted, l, phi)))
        .fold(None, |best: Option<(usize, f64)>, (i, s)| match best {
            Some((_, b)) if b >= s => best,
            _ => Some((i, s)),
        })
        .map(|(i, _)| i)
}

/// Match the candidate eigenpairs at `speed` to `tracks`: every pair (track, candidate) with
/// similarity above `min_similarity` is a possible match; pairs are taken greedily, most
/// similar first, each track and each candidate at most once. Returns, per candidate, the
/// index of the track it continues (`None`: it starts a new mode).
pub fn assign(
    tracks: &[ModeTrack],
    speed: f64,
    candidates: &[(Complex<f64>, &DVector<Complex<f64>>)],
    min_similarity: f64,
) -> Vec<Option<usize>> {
    let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
    for (k, t) in tracks.iter().enumerate() {
        let (reference, predicted) = t.reference(speed);
        for (i, (l, phi)) in candidates.iter().enumerate() {
            let s = similarity(&reference.phi, predicted, *l, phi);
            if s > min_similarity {
                pairs.push((s, i, k));
            }
        }
    }
    // Most similar first; ties in a fixed order so that the result is deterministic.
    pairs.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    let mut out = vec![None; candidates.len()];
    let mut taken = vec![false; tracks.len()];
    for (_, i, k) in pairs {
        if out[i].is_none() && !taken[k] {
            out[i] = Some(k);
            taken[k] = true;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(xs: &[f64]) -> DVector<Complex<f64>> {
        DVector::from_iterator(xs.len(), xs.iter().map(|&x| Complex::new(x, 0.0)))
    }

    /// The same shape at the predicted eigenvalue is a perfect match (1); an orthogonal shape
    /// at the predicted eigenvalue scores 0, and distance lowers the score.
    #[test]
    fn similarity_is_one_for_the_same_mode_and_falls_with_distance() {
        let l = Complex::new(-0.5, 20.0);
        let a = v(&[1.0, 0.5, 0.0]);
        assert!((similarity(&a, l, l, &a) - 1.0).abs() < 1e-15);
        assert!(similarity(&a, l, l, &v(&[0.0, 0.0, 1.0])).abs() < 1e-15);
        let far = Complex::new(-0.5, 30.0);
        let s = similarity(&a, l, far, &a);
        assert!(
            (s - (1.0 - 10.0 / (l.norm() + far.norm()))).abs() < 1e-12,
            "{s}"
        );
    }

    /// The prediction interpolates linearly in speed through the two nearest points.
    #[test]
    fn prediction_is_linear_in_speed() {
        let mut t = ModeTrack::new(10.0, Complex::new(-1.0, 10.0), v(&[1.0]));
        t.push(20.0, Complex::new(-0.5, 12.0), v(&[1.0]));
        let (_, p) = t.reference(30.0);
        assert!((p - Complex::new(0.0, 14.0)).norm() < 1e-12, "{p}");
        let (r, p) = t.reference(12.0);
        assert_eq!(r.speed, 10.0);
        assert!((p - Complex::new(-0.9, 10.4)).norm() < 1e-12, "{p}");
    }

    /// Two modes whose eigenvalues come close are told apart by their shapes, and a candidate
    /// that matches no track starts a new one.
    #[test]
    fn assignment_follows_shapes() {
        let (sa, sb) = (v(&[1.0, 0.0, 0.0]), v(&[0.0, 1.0, 0.0]));
        let tracks = vec![
            ModeTrack::new(10.0, Complex::new(-0.2, 10.0), sa.clone()),
            ModeTrack::new(10.0, Complex::new(-0.2, 10.5), sb.clone()),
        ];
        // At the next speed the eigenvalues have crossed over: shape decides.
        let new = v(&[0.0, 0.0, 1.0]);
        let cands = [
            (Complex::new(-0.2, 10.4), &sa),
            (Complex::new(-0.2, 10.1), &sb),
            (Complex::new(-3.0, 40.0), &new),
        ];
        assert_eq!(
            assign(&tracks, 11.0, &cands, 0.0),
            vec![Some(0), Some(1), None]
        );
        assert_eq!(
            best_match(
                &sb,
                Complex::new(-0.2, 10.5),
                cands.iter().map(|(l, p)| (*l, *p))
            ),
            Some(1)
        );
    }
}
