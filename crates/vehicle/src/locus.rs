//! Root locus over speed with the modes tracked continuously.
//!
//! Each eigenvalue at speed k+1 is matched to a branch by its distance from the branch's
//! predicted value, relative to the eigenvalues' size; where candidates come within a factor 4 of
//! each other, the loss of eigenvector parallelism (state eigenvectors at the two speeds,
//! computed only then) is added:
//!
//! ```text
//! λ̂ᵢ = Σ_b Lᵦ(u_(k+1))·λᵢ(u_b)     Lagrange extrapolation in u = 1/V through the last
//!                                    (up to) four speeds b: cubic from the fifth speed on
//! cost(i, j) = |λ̂ᵢ − λⱼ'| / max(|λ̂ᵢ|, |λⱼ'|, s) [+ (1 − |⟨vᵢ, vⱼ'⟩|) for near ties]
//! ```
//! with s = 1e-6·max|λ|, and pairs are assigned greedily from the lowest cost. Sorting by value
//! would swap branches wherever two modes cross in real or imaginary part; continuity does not.
//! The prediction is in u because S = S₀ + u·S₁ is affine in u; it is cubic because the two
//! bogies of a full vehicle give pairs of real eigenvalues a few parts in 10⁶ apart, which a
//! linear prediction at a 0.1 m/s step cannot tell apart without eigenvectors at most speeds.
//!
//! # Work
//! Most speeds need eigenvalues only, solved eight neighbouring speeds at a time: the QR
//! iteration of [`crate::hqr`] run in lockstep, one vector lane per speed, so that every update
//! of a sweep is a full vector operation (no allocation per speed). A branch whose
//! nearest eigenvalue is clear of rivals (within 1e-6 of the prediction, or no other within the
//! factor 4) and wanted by no other branch takes it — what the greedy assignment would give it.
//! The rest are assigned among themselves; eigenvectors are computed only for near ties, by
//! inverse iteration on the second-order form (an n×n complex solve per vector); those of the
//! new speed are kept, by branch, for the next speed's ties, where they are the previous
//! speed's.
//!
//! The speed range is cut into one contiguous chunk per thread (rayon), each tracked on its own,
//! at a multiple of eight speeds. A chunk also solves the eight speeds before its first one; the
//! eigenvalues there are the previous chunk's, to the bit (an eigenvalue is a function of its
//! batch of eight speeds, `speeds[8j..8j + 8]`, whichever chunk solves it), and matching the
//! branches over the last four of them — the history its predictions go on from — stitches the
//! chunk to the previous one. The result is
//! the single sweep's wherever the tracking is unambiguous; eigenvalues closer than 1e-6
//! (relative), matched without eigenvectors, may take each other's branches.

use crate::error::{Result, VehicleError};
use crate::lanes::{LANES, SpeedBatches};
use crate::modal::{Complex, state_eigenvector};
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
/// [`VehicleError::InvalidSpeed`] for a speed ≤ 0 or not finite; [`VehicleError::EigenFailure`].
pub fn root_locus(model: &Assembled, speeds: &[f64]) -> Result<RootLocus> {
    if let Some(&v) = speeds.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
        return Err(VehicleError::InvalidSpeed(v));
    }
    let count = speeds.len();
    let chunks = rayon::current_num_threads().min(count / MIN_CHUNK).max(1);
    // Chunks begin on batch boundaries: no batch straddles two chunks.
    let edge = |c: usize| {
        if c == chunks {
            count
        } else {
            c * count / chunks / LANES * LANES
        }
    };
    let bounds: Vec<(usize, usize)> = (0..chunks).map(|c| (edge(c), edge(c + 1))).collect();
    let parts: Vec<Chunk> = bounds
        .par_iter()
        .map(|&(start, end)| solve_chunk(model, speeds, start, end))
        .collect::<Result<_>>()?;
    let mut eigenvalues: Vec<Vec<Complex>> = Vec::with_capacity(count);
    for part in parts {
        if part.lead.is_empty() {
            eigenvalues.extend(part.values);
            continue;
        }
        let known = &eigenvalues[eigenvalues.len() - part.lead.len()..];
        let order = stitch(known, &part.lead);
        eigenvalues.extend(
            part.values
                .into_iter()
                .map(|v| order.iter().map(|&j| v[j]).collect::<Vec<_>>()),
        );
    }
    Ok(RootLocus {
        speeds: speeds.to_vec(),
        eigenvalues,
    })
}

/// Fewest speeds per chunk: below this, a thread costs more than it saves.
const MIN_CHUNK: usize = 32;

/// Previous speeds a prediction uses: four, a cubic.
const HISTORY: usize = 4;

/// Speeds solved before a chunk's first one: twice the history, so that the chunk's own
/// tracking has settled (its first steps predict from fewer speeds) before the last
/// [`HISTORY`] of them, by which it is stitched to the previous chunk.
const LEAD: usize = 2 * HISTORY;

/// A candidate whose cost is within this factor of a branch's best is a near tie, settled by
/// eigenvector parallelism.
const TIE: f64 = 4.0;

/// A relative distance from the prediction below which the match needs no eigenvectors.
const PREDICTED: f64 = 1e-6;

/// Eigenvalues closer than this (relative) are treated as one repeated eigenvalue.
const DEGENERATE: f64 = 1e-6;

/// One chunk's result: the lead-in speeds and its own, in the chunk's branch order.
struct Chunk {
    lead: Vec<Vec<Complex>>,
    values: Vec<Vec<Complex>>,
}

/// Solve and track `speeds[start..end]`, starting [`LEAD`] speeds earlier when there are any.
fn solve_chunk(model: &Assembled, speeds: &[f64], start: usize, end: usize) -> Result<Chunk> {
    let first = start.saturating_sub(LEAD);
    let mut tracker = Tracker::new(model);
    let mut out: Vec<Vec<Complex>> = Vec::with_capacity(end - first);
    let mut raw = Vec::with_capacity(2 * model.dof());
    let mut batch = SpeedBatches::new(model);
    for k in first..end {
        batch.solve(speeds, k, &mut raw)?;
        let ordered = if out.is_empty() {
            raw.clone()
        } else {
            // Up to the last HISTORY speeds, oldest first.
            let depth = out.len().min(HISTORY);
            let history: Vec<(f64, &[Complex])> = (1..=depth)
                .rev()
                .map(|back| (speeds[k - back], out[out.len() - back].as_slice()))
                .collect();
            tracker.track(&history, speeds[k], &raw)?
        };
        out.push(ordered);
    }
    let values = out.split_off(start - first);
    Ok(Chunk { lead: out, values })
}

/// The chunk-local branch that continues each branch already placed: `known` and `lead` hold the
/// same speeds' eigenvalues (equal, as each is a function of its batch alone), and branches are
/// matched by their summed distance over the last [`HISTORY`] of those speeds — the history the
/// chunk's predictions go on from.
fn stitch(known: &[Vec<Complex>], lead: &[Vec<Complex>]) -> Vec<usize> {
    let m = lead.last().map_or(0, Vec::len);
    let depth = lead.len().min(HISTORY);
    let mut cost = vec![(0.0, 0.0); m * m];
    for (a, b) in known.iter().zip(lead).rev().take(depth) {
        let floor = spectral_floor(a, b);
        for (i, p) in a.iter().enumerate() {
            for (j, l) in b.iter().enumerate() {
                cost[i * m + j].0 += relative_distance(*p, *l, floor);
            }
        }
    }
    match (known.last(), lead.last()) {
        (Some(a), Some(b)) => greedy(&cost, a, b),
        _ => Vec::new(),
    }
}

/// The smallest of `values` (∞ for none; NaN ignored), over four independent running minima.
fn smallest(values: &[f64]) -> f64 {
    let mut lanes = [f64::INFINITY; 4];
    let chunks = values.chunks_exact(4);
    for &c in chunks.remainder() {
        if c < lanes[0] {
            lanes[0] = c;
        }
    }
    for chunk in chunks {
        for (l, &c) in lanes.iter_mut().zip(chunk) {
            if c < *l {
                *l = c;
            }
        }
    }
    lanes
        .iter()
        .fold(f64::INFINITY, |b, &l| if l < b { l } else { b })
}

/// 1e-6 of the largest |λ| of two spectra: the distance scale of eigenvalues near zero.
fn spectral_floor(a: &[Complex], b: &[Complex]) -> f64 {
    let scale = a
        .iter()
        .chain(b)
        .map(|l| l.0 * l.0 + l.1 * l.1)
        .fold(0.0, f64::max)
        .sqrt();
    1e-6 * scale.max(f64::MIN_POSITIVE)
}

/// |p − l| / max(|p|, |l|, floor).
fn relative_distance(p: Complex, l: Complex, floor: f64) -> f64 {
    let size = (p.0 * p.0 + p.1 * p.1)
        .max(l.0 * l.0 + l.1 * l.1)
        .sqrt()
        .max(floor);
    ((p.0 - l.0) * (p.0 - l.0) + (p.1 - l.1) * (p.1 - l.1)).sqrt() / size
}

/// Assign rows to columns greedily from the lowest cost (`cost` is r×c, row-major, r ≤ c; pairs
/// compare lexicographically, the second entry breaking ties of the first): `result[i]` is the
/// column of row i. Exact ties — a complex pair turning into two real eigenvalues is one, as a
/// prediction and its conjugate are equally far from a real eigenvalue — are broken by the
/// values `rows[i]` and `columns[j]` (real part, then imaginary), so the result does not depend
/// on the order the branches happen to be stored in.
fn greedy(cost: &[(f64, f64)], rows: &[Complex], columns: &[Complex]) -> Vec<usize> {
    let c = columns.len();
    let value = |a: Complex, b: Complex| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1));
    let mut order: Vec<usize> = (0..cost.len()).collect();
    order.sort_unstable_by(|&a, &b| {
        let (x, y) = (cost[a], cost[b]);
        x.0.total_cmp(&y.0)
            .then(x.1.total_cmp(&y.1))
            .then_with(|| value(rows[a / c], rows[b / c]))
            .then_with(|| value(columns[a % c], columns[b % c]))
            .then(a.cmp(&b))
    });
    let mut taken_row = vec![false; rows.len()];
    let mut taken_column = vec![false; c];
    let mut assignment = vec![0; rows.len()];
    let mut left = rows.len();
    for k in order {
        let (i, j) = (k / c, k % c);
        if !taken_row[i] && !taken_column[j] {
            taken_row[i] = true;
            taken_column[j] = true;
            assignment[i] = j;
            left -= 1;
            if left == 0 {
                break;
            }
        }
    }
    assignment
}

/// State eigenvectors by branch or by eigenvalue, where computed.
type Vectors = Vec<Option<Vec<Complex>>>;

/// Buffers of one chunk's sweep.
struct Tracker<'a> {
    model: &'a Assembled,
    predicted: Vec<Complex>,
    /// 1/|λⱼ|² of the eigenvalues being assigned (infinite for λ = 0).
    inverse_sizes: Vec<f64>,
    /// Squared relative distances from the predictions, m×m.
    cost: Vec<f64>,
    /// Each branch's nearest eigenvalue.
    nearest: Vec<usize>,
    /// Whether that nearest eigenvalue is clear of rivals.
    settled: Vec<bool>,
    /// How many branches have each eigenvalue as their nearest.
    claims: Vec<usize>,
    /// State eigenvectors computed for near ties at the last speed tracked, by branch, and that
    /// speed [m/s]: the next speed's ties need them again, at what is then the previous speed.
    vectors: (f64, Vectors),
}

impl<'a> Tracker<'a> {
    fn new(model: &'a Assembled) -> Self {
        let m = 2 * model.dof();
        Self {
            model,
            predicted: Vec::with_capacity(m),
            inverse_sizes: Vec::with_capacity(m),
            cost: vec![0.0; m * m],
            nearest: vec![0; m],
            settled: vec![false; m],
            claims: vec![0; m],
            vectors: (f64::NAN, vec![None; m]),
        }
    }

    /// Reorder `next` (the eigenvalues at `speed`) so that entry i continues branch i of the
    /// last entry of `history` (the previous speeds and their tracked eigenvalues, oldest first).
    fn track(
        &mut self,
        history: &[(f64, &[Complex])],
        speed: f64,
        next: &[Complex],
    ) -> Result<Vec<Complex>> {
        let Some(&(prev_speed, prev)) = history.last() else {
            return Ok(next.to_vec());
        };
        let m = prev.len();
        // Lagrange extrapolation in u = 1/V through the previous speeds (cubic from the fifth
        // speed on): S = S₀ + u·S₁ is affine in u, and the creep-dominated eigenvalues
        // (λ ∝ 1/V at low speed) are nearly linear in it.
        let u: Vec<f64> = history.iter().map(|h| 1.0 / h.0).collect();
        let target = 1.0 / speed;
        let weights: Vec<f64> = (0..u.len())
            .map(|a| {
                (0..u.len())
                    .filter(|&b| b != a)
                    .map(|b| (target - u[b]) / (u[a] - u[b]))
                    .product()
            })
            .collect();
        self.predicted.clear();
        if weights.iter().all(|w| w.is_finite()) {
            self.predicted.extend((0..m).map(|i| {
                history.iter().zip(&weights).fold((0.0, 0.0), |s, (h, w)| {
                    (s.0 + w * h.1[i].0, s.1 + w * h.1[i].1)
                })
            }));
        } else {
            // A speed repeated in the history: no extrapolation through it.
            self.predicted.extend_from_slice(prev);
        }
        let floor = spectral_floor(prev, next);
        let floor2 = floor * floor;
        // d/max(|p|², |λ|²) as d·min(1/|p|², 1/|λ|²): 2m divisions per speed instead of m².
        self.inverse_sizes.clear();
        self.inverse_sizes
            .extend(next.iter().map(|l| 1.0 / (l.0 * l.0 + l.1 * l.1)));
        // Each branch's nearest eigenvalue by squared relative distance, and whether it is clear:
        // within PREDICTED of the prediction, or no rival within TIE of it.
        self.claims.fill(0);
        for (i, p) in self.predicted.iter().enumerate() {
            let row = &mut self.cost[i * m..(i + 1) * m];
            let inverse_pp = 1.0 / (p.0 * p.0 + p.1 * p.1).max(floor2);
            // Three branch-free passes (they vectorise): the costs, the smallest and its first
            // index, the smallest of the others.
            let candidates = next.iter().zip(row.iter_mut()).zip(&self.inverse_sizes);
            for ((l, c), inverse_s) in candidates {
                let d = (p.0 - l.0) * (p.0 - l.0) + (p.1 - l.1) * (p.1 - l.1);
                *c = d * inverse_pp.min(*inverse_s);
            }
            let best = smallest(row);
            #[allow(clippy::float_cmp)]
            let at = row.iter().position(|&c| c == best).unwrap_or(0);
            let second = smallest(&row[..at]).min(smallest(&row[at + 1..]));
            self.nearest[i] = at;
            self.settled[i] = best <= PREDICTED * PREDICTED || second > TIE * TIE * best;
            self.claims[at] += 1;
        }
        // A branch whose clear nearest eigenvalue no other branch wants takes it: that is also
        // what the greedy assignment gives it. The rest (rivals for one eigenvalue, near ties)
        // are settled among themselves.
        let mut assignment: Vec<usize> = vec![usize::MAX; m];
        let mut rows = Vec::new();
        let mut taken = vec![false; m];
        for (i, slot) in assignment.iter_mut().enumerate() {
            let j = self.nearest[i];
            if self.settled[i] && self.claims[j] == 1 {
                *slot = j;
                taken[j] = true;
            } else {
                rows.push(i);
            }
        }
        // The vectors of the previous speed, if those are what the cache holds.
        #[allow(clippy::float_cmp)]
        if self.vectors.0 != prev_speed {
            self.vectors.1.iter_mut().for_each(|v| *v = None);
        }
        let mut cached = std::mem::replace(&mut self.vectors.1, vec![None; m]);
        self.vectors.0 = speed;
        if !rows.is_empty() {
            let columns: Vec<usize> = (0..m).filter(|&j| !taken[j]).collect();
            let (local, mut next_vectors) = self.settle(
                (prev_speed, prev),
                speed,
                next,
                (&rows, &columns),
                floor,
                &mut cached,
            )?;
            for (&i, j) in rows.iter().zip(local) {
                assignment[i] = columns[j];
                self.vectors.1[i] = next_vectors[j].take();
            }
        }
        Ok(assignment.into_iter().map(|j| next[j]).collect())
    }

    /// Assign the branches `rows` to the eigenvalues `columns` of `next`: relative costs, the
    /// eigenvector parallelism of near ties added, greedy from the lowest cost. Returns, per
    /// row, its index into `columns`, and the state eigenvectors computed at `speed`, per
    /// column. `previous_vectors` holds, by branch, those known at the previous speed; the
    /// ones computed here are added to it.
    fn settle(
        &mut self,
        (prev_speed, prev): (f64, &[Complex]),
        speed: f64,
        next: &[Complex],
        (rows, columns): (&[usize], &[usize]),
        floor: f64,
        previous_vectors: &mut [Option<Vec<Complex>>],
    ) -> Result<(Vec<usize>, Vectors)> {
        let (m, r) = (prev.len(), rows.len());
        let dof = self.model.dof();
        let mut cost: Vec<(f64, f64)> = rows
            .iter()
            .flat_map(|&i| columns.iter().map(move |&j| (i, j)))
            .map(|(i, j)| (self.cost[i * m + j].sqrt(), 0.0))
            .collect();
        // Near ties: add the loss of eigenvector parallelism 1 − |⟨v_i, v_j⟩|, with the state
        // eigenvectors at the two speeds, computed only when a tie occurs.
        let (mut previous_matrix, mut next_matrix) = (Vec::new(), Vec::new());
        let mut next_vectors: Vec<Option<Vec<Complex>>> = vec![None; r];
        for (a, &i) in rows.iter().enumerate() {
            let row: Vec<f64> = cost[a * r..(a + 1) * r].iter().map(|c| c.0).collect();
            let best = row.iter().copied().fold(f64::INFINITY, f64::min);
            // A prediction within PREDICTED of an eigenvalue settles the match: repeated
            // eigenvalues (identical wheelsets) are equal to that precision and their vectors
            // are not unique.
            if best <= PREDICTED {
                continue;
            }
            let ties: Vec<usize> = (0..r).filter(|&b| row[b] <= TIE * best).collect();
            if ties.len() < 2 {
                continue;
            }
            // Candidates that coincide to DEGENERATE are one repeated eigenvalue (identical
            // wheelsets, bogies): any assignment among them is continuous, and their vectors
            // span a common subspace, so vectors could not tell them apart anyway.
            let spread = ties
                .iter()
                .flat_map(|&x| ties.iter().map(move |&y| (x, y)))
                .map(|(x, y)| relative_distance(next[columns[x]], next[columns[y]], floor))
                .fold(0.0, f64::max);
            if spread <= DEGENERATE {
                continue;
            }
            if previous_vectors[i].is_none() {
                if previous_matrix.is_empty() {
                    self.model
                        .state_matrix_into(prev_speed, &mut previous_matrix)?;
                }
                previous_vectors[i] = Some(state_eigenvector(&previous_matrix, dof, prev[i]));
            }
            if next_matrix.is_empty() {
                self.model.state_matrix_into(speed, &mut next_matrix)?;
            }
            let Some(vi) = &previous_vectors[i] else {
                continue;
            };
            for b in ties {
                let vj = next_vectors[b]
                    .get_or_insert_with(|| state_eigenvector(&next_matrix, dof, next[columns[b]]));
                let (mut re, mut im) = (0.0, 0.0);
                for (x, y) in vi.iter().zip(vj.iter()) {
                    re += x.0 * y.0 + x.1 * y.1;
                    im += x.0 * y.1 - x.1 * y.0;
                }
                cost[a * r + b].0 += 1.0 - re.hypot(im).min(1.0);
            }
        }
        let row_values: Vec<Complex> = rows.iter().map(|&i| self.predicted[i]).collect();
        let column_values: Vec<Complex> = columns.iter().map(|&j| next[j]).collect();
        Ok((greedy(&cost, &row_values, &column_values), next_vectors))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper_vehicle as model;

    fn on_threads(threads: usize, model: &Assembled, speeds: &[f64]) -> RootLocus {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a thread pool")
            .install(|| root_locus(model, speeds))
            .expect("locus")
    }

    /// |λ(k+1) − λ(k)| / max(|λ(k)|, 1) of every branch at every step.
    fn jumps(locus: &RootLocus) -> Vec<Vec<f64>> {
        locus
            .eigenvalues
            .windows(2)
            .map(|w| {
                w[0].iter()
                    .zip(&w[1])
                    .map(|(a, b)| (b.0 - a.0).hypot(b.1 - a.1) / a.0.hypot(a.1).max(1.0))
                    .collect()
            })
            .collect()
    }

    #[test]
    fn chunks_stitch_into_one_continuous_locus() {
        // An eigenvalue is a function of its batch of eight speeds alone, so each speed's
        // eigenvalues are the same bits however the range is cut. The stitch must not add a jump: at every step no
        // branch of the chunked locus moves further than the furthest-moving branch of the
        // single sweep. (Branch by branch the two may differ where the tracking is ambiguous:
        // pairs of eigenvalues closer than PREDICTED, 1e-6 relative — the two bogies of the full
        // vehicle give such pairs — are matched to either branch, and a chunk's lead-in need not
        // repeat the single sweep's choices.)
        let speeds = speed_range(0.1, 100.0, 0.1).expect("range");
        let bits = |l: &[Complex]| {
            let mut v: Vec<(u64, u64)> = l.iter().map(|c| (c.0.to_bits(), c.1.to_bits())).collect();
            v.sort_unstable();
            v
        };
        for configuration in ["roller-rig", "full-vehicle"] {
            let m = model(configuration);
            let single = on_threads(1, &m, &speeds);
            let bound = jumps(&single);
            for threads in [2, 3, 7] {
                let chunked = on_threads(threads, &m, &speeds);
                assert_eq!(chunked.speeds, single.speeds);
                for (a, b) in chunked.eigenvalues.iter().zip(&single.eigenvalues) {
                    assert_eq!(bits(a), bits(b), "{configuration}: eigenvalues differ");
                }
                for (k, (step, limit)) in jumps(&chunked).iter().zip(&bound).enumerate() {
                    let largest = limit.iter().copied().fold(0.0, f64::max);
                    for (j, jump) in step.iter().enumerate() {
                        assert!(
                            *jump <= largest,
                            "{configuration}, {threads} chunks: branch {j} jumps by {jump} at {} m/s \
                             (single sweep: {largest})",
                            speeds[k + 1]
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn bad_speeds_are_rejected() {
        let m = model("roller-rig");
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                root_locus(&m, &[1.0, bad]),
                Err(VehicleError::InvalidSpeed(_))
            ));
        }
        assert_eq!(root_locus(&m, &[]).expect("empty").branches(), 0);
        // A repeated speed is no error and no NaN: the prediction does not extrapolate through it.
        let repeated = root_locus(&m, &[1.0, 1.0, 2.0, 2.0, 3.0]).expect("locus");
        assert!(
            repeated
                .eigenvalues
                .iter()
                .flatten()
                .all(|l| l.0.is_finite() && l.1.is_finite())
        );
    }
}
