//! Root locus over speed with the modes tracked continuously.
//!
//! The eigenproblems of the speeds are independent and solved in parallel (rayon); the tracking
//! pass is sequential. Each eigenvalue at speed k+1 is matched to a branch by its distance from
//! the branch's linear prediction in u = 1/V, λ̂ᵢ = λᵢ(k) + (λᵢ(k) − λᵢ(k−1))·Δu_k/Δu_(k−1), relative to the
//! eigenvalues' size; where candidates come within a factor 4 of each other, the loss of
//! eigenvector parallelism (vectors from a full eigendecomposition at the two speeds, computed only
//! then) is added:
//!
//! ```text
//! cost(i, j) = |λ̂ᵢ − λⱼ'| / max(|λ̂ᵢ|, |λⱼ'|, s) [+ (1 − |⟨vᵢ, vⱼ'⟩|) for near ties]
//! ```
//! with s = 1e-6·max|λ|, and pairs are assigned greedily from the lowest cost. Sorting by value
//! would swap branches wherever two modes cross in real or imaginary part; continuity does not.

use crate::error::{Result, VehicleError};
use crate::modal::{Complex, Eigensolver};
use crate::model::Assembled;
use rayon::prelude::*;

/// A root locus: for each speed, the 2n eigenvalues in tracked order, so that index j is the
/// same mode (branch) at every speed.
#[derive(Debug, Clone, PartialEq)]
pub struct RootLocus {
    /// Speeds V [m/s].
    pub speeds: Vec<f64>,
    /// `eigenvalues[k][j]`: branch j at speed k, (σ [1/s], ω [rad/s]).
    pub eigenvalues: Vec<Vec<Complex>>,
}

impl RootLocus {
    /// Number of branches (2n).
    #[must_use]
    pub fn branches(&self) -> usize {
        self.eigenvalues.first().map_or(0, Vec::len)
    }

    /// Branch j over all speeds.
    #[must_use]
    pub fn branch(&self, j: usize) -> Vec<Complex> {
        self.eigenvalues.iter().map(|e| e[j]).collect()
    }
}

/// The speeds `from, from + step, …, ≤ to` [m/s].
///
/// # Errors
/// [`VehicleError::InvalidSpeedRange`] unless 0 < from ≤ to and step > 0, all finite.
pub fn speed_range(from: f64, to: f64, step: f64) -> Result<Vec<f64>> {
    let ok = from.is_finite() && to.is_finite() && step.is_finite();
    if !(ok && from > 0.0 && to >= from && step > 0.0) {
        return Err(VehicleError::InvalidSpeedRange { from, to, step });
    }
    // Count with a relative slack of 1e-9 so that 0.1:100:0.1 includes 100.
    let steps = ((to - from) / step * (1.0 + 1e-12) + 1e-9).floor();
    // Bounded by the range check above; a float-to-int count of steps.
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let count = steps as usize + 1;
    #[allow(clippy::cast_precision_loss)]
    Ok((0..count).map(|k| from + k as f64 * step).collect())
}

/// Root locus of `model` at `speeds` (each > 0), tracked by eigenvalue and eigenvector
/// continuity.
///
/// # Errors
/// [`VehicleError::InvalidSpeed`] for a speed ≤ 0; [`VehicleError::EigenFailure`].
pub fn root_locus(model: &Assembled, speeds: &[f64]) -> Result<RootLocus> {
    let n = 2 * model.dof();
    let solved: Vec<Vec<Complex>> = speeds
        .par_iter()
        .map_init(
            || Eigensolver::new(n, false),
            |solver, &v| solver.eigenvalues(model, v),
        )
        .collect::<Result<_>>()?;
    let mut eigenvalues: Vec<Vec<Complex>> = Vec::with_capacity(speeds.len());
    for (k, values) in solved.into_iter().enumerate() {
        let ordered = if k == 0 {
            values
        } else {
            let prev = &eigenvalues[k - 1];
            // Linear prediction from the last two speeds (constant for the second speed).
            let predicted: Vec<Complex> = if k >= 2 {
                let before = &eigenvalues[k - 2];
                // Predict in u = 1/V: S = S₀ + u·S₁ is affine in u, and the creep-dominated
                // eigenvalues (λ ∝ 1/V at low speed) are nearly linear in it.
                let u = |v: f64| 1.0 / v;
                let ratio =
                    (u(speeds[k]) - u(speeds[k - 1])) / (u(speeds[k - 1]) - u(speeds[k - 2]));
                prev.iter()
                    .zip(before)
                    .map(|(p, b)| (p.0 + ratio * (p.0 - b.0), p.1 + ratio * (p.1 - b.1)))
                    .collect()
            } else {
                prev.clone()
            };
            track(model, (speeds[k - 1], prev), speeds[k], &predicted, values)?
        };
        eigenvalues.push(ordered);
    }
    Ok(RootLocus {
        speeds: speeds.to_vec(),
        eigenvalues,
    })
}

/// A candidate whose cost is within this factor of a branch's best is a near tie, settled by
/// eigenvector parallelism.
const TIE: f64 = 4.0;

/// A relative distance from the prediction below which the match needs no eigenvectors.
const PREDICTED: f64 = 1e-6;

/// Eigenvalues closer than this (relative) are treated as one repeated eigenvalue.
const DEGENERATE: f64 = 1e-6;

/// Reorder `next` so that entry j continues branch j.
fn track(
    model: &Assembled,
    (prev_speed, prev): (f64, &[Complex]),
    speed: f64,
    predicted: &[Complex],
    next: Vec<Complex>,
) -> Result<Vec<Complex>> {
    let m = prev.len();
    let scale = prev
        .iter()
        .chain(next.iter())
        .map(|l| l.0.hypot(l.1))
        .fold(0.0, f64::max);
    let floor = 1e-6 * scale.max(f64::MIN_POSITIVE);
    let mut cost = vec![0.0; m * m];
    for (i, p) in predicted.iter().enumerate() {
        for (j, l) in next.iter().enumerate() {
            let size = p.0.hypot(p.1).max(l.0.hypot(l.1)).max(floor);
            cost[i * m + j] = (p.0 - l.0).hypot(p.1 - l.1) / size;
        }
    }
    // Near ties: add the loss of eigenvector parallelism 1 − |⟨v_i, v_j⟩|, with the vectors of a
    // full eigendecomposition at each of the two speeds, computed only when a tie occurs.
    let mut pairs_prev: Option<Vec<(Complex, Vec<Complex>)>> = None;
    let mut pairs_next: Option<Vec<(Complex, Vec<Complex>)>> = None;
    let vector_of = |pairs: &[(Complex, Vec<Complex>)], l: Complex| -> Vec<Complex> {
        pairs
            .iter()
            .min_by(|a, b| {
                let da = (a.0.0 - l.0).hypot(a.0.1 - l.1);
                let db = (b.0.0 - l.0).hypot(b.0.1 - l.1);
                da.total_cmp(&db)
            })
            .map(|p| p.1.clone())
            .unwrap_or_default()
    };
    for i in 0..m {
        let row = &cost[i * m..(i + 1) * m];
        let best = row.iter().copied().fold(f64::INFINITY, f64::min);
        // A prediction within PREDICTED of an eigenvalue settles the match: repeated eigenvalues
        // (identical wheelsets) are equal to that precision and their vectors are not unique.
        if best <= PREDICTED {
            continue;
        }
        let ties: Vec<usize> = (0..m).filter(|&j| row[j] <= TIE * best).collect();
        if ties.len() < 2 {
            continue;
        }
        // Candidates that coincide to DEGENERATE are one repeated eigenvalue (identical
        // wheelsets, bogies): any assignment among them is continuous, and their vectors span a
        // common subspace, so vectors could not tell them apart anyway.
        let spread = ties
            .iter()
            .flat_map(|&a| ties.iter().map(move |&b| (a, b)))
            .map(|(a, b)| {
                let (x, y) = (next[a], next[b]);
                (x.0 - y.0).hypot(x.1 - y.1) / x.0.hypot(x.1).max(y.0.hypot(y.1)).max(floor)
            })
            .fold(0.0, f64::max);
        if spread <= DEGENERATE {
            continue;
        }
        if pairs_prev.is_none() {
            pairs_prev = Some(Eigensolver::new(m, true).eigenpairs(model, prev_speed)?);
        }
        if pairs_next.is_none() {
            pairs_next = Some(Eigensolver::new(m, true).eigenpairs(model, speed)?);
        }
        let (Some(pp), Some(pn)) = (&pairs_prev, &pairs_next) else {
            continue;
        };
        let vi = vector_of(pp, prev[i]);
        for j in ties {
            let vj = vector_of(pn, next[j]);
            let (mut re, mut im) = (0.0, 0.0);
            for (a, b) in vi.iter().zip(&vj) {
                re += a.0 * b.0 + a.1 * b.1;
                im += a.0 * b.1 - a.1 * b.0;
            }
            cost[i * m + j] += 1.0 - re.hypot(im).min(1.0);
        }
    }
    let mut order: Vec<(f64, usize, usize)> = (0..m * m).map(|k| (cost[k], k / m, k % m)).collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut taken_prev = vec![false; m];
    let mut taken_next = vec![false; m];
    let mut assignment = vec![0; m];
    for (_, i, j) in order {
        if !taken_prev[i] && !taken_next[j] {
            taken_prev[i] = true;
            taken_next[j] = true;
            assignment[i] = j;
        }
    }
    Ok(assignment.into_iter().map(|j| next[j]).collect())
}
