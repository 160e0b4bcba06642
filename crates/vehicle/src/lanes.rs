//! Eigenvalues of [`LANES`] matrices of one size at once: the Francis double-shift QR iteration
//! of [`crate::hqr`] run in lockstep on the matrices of neighbouring speeds, one vector lane per
//! matrix.
//!
//! A root locus solves matrices that differ little from one speed to the next. Their QR
//! iterations take nearly the same course, so they can share it: every entry of the Hessenberg
//! matrix is a vector of [`LANES`] values, one per matrix, and each sweep updates them all with
//! the same vector operations — full vectors whichever way the bulge is chased (a single matrix
//! updates its rows with contiguous vectors but its columns with strided scalars).
//!
//! Each lane keeps the control of its own iteration: its own active window, shifts, starting
//! row and iteration count (EISPACK `hqr`'s tests, lane by lane); only the extent of a sweep is
//! shared, the union of the lanes' windows, and a lane outside its window applies the identity.
//! Eigenvalues are deflated from the bottom when every lane has converged down to a common
//! boundary between its 1×1 and 2×2 blocks; a lane that is ahead keeps its converged blocks
//! and works on the rows above them meanwhile. Every operation a lane sees is a similarity by
//! Householder reflectors of its own matrix (or the identity), so each matrix's eigenvalues are
//! computed as backward-stably as by [`crate::hqr`].
//!
//! Balancing (powers of 2, a lane's factors its own) and the reduction to Hessenberg form
//! (Gaussian elimination, a lane's pivots its own) run in lanes too. Every lane performs the
//! scalar kernel's operations in the scalar kernel's order, so a lane whose iteration takes the
//! scalar kernel's course gives the scalar kernel's bits: always when the lanes hold one matrix
//! (tested), and for the roller rig's 1000 speeds of the benchmark. Where lanes wait for each
//! other (the full vehicle's neighbouring speeds, now and then), a lane sweeps more than it
//! would alone and its eigenvalues differ in the last bits: an eigenvalue is then a function
//! of its whole batch — the same batch gives the same bits.

use crate::error::{Result, VehicleError};
use crate::hqr;
use crate::modal::Complex;
use crate::model::Assembled;

/// Matrices solved together: eight, two AVX2 vectors of four f64 (the width of an AVX-512
/// vector, which this workspace does not enable: `raildyn-simd`).
pub(crate) const LANES: usize = 8;

/// Iterations allowed per eigenvalue before a lane gives up (as [`crate::hqr`]).
const MAX_ITERATIONS: usize = 30;

/// See `hqr::SAFE_MIN`: squared norms of a reflector's (p, q, r) that need no rescaling.
const SAFE_MIN: f64 = 1e-280;
/// See [`SAFE_MIN`].
const SAFE_MAX: f64 = 1e280;

/// One value per lane.
type V = [f64; LANES];

/// Reusable buffers for batches of [`LANES`] n×n matrices: nothing is allocated per batch.
#[derive(Debug, Clone)]
pub(crate) struct Batch {
    n: usize,
    /// Off-diagonal row and column sums during balancing, and one step's Gauss multipliers.
    rows: Vec<V>,
    columns: Vec<V>,
    multipliers: Vec<V>,
    /// The Hessenberg matrices, entry (i, j) at i·n + j, one lane per matrix.
    h: Vec<V>,
    /// Converged block boundaries: `boundary[d·LANES + lane]` when the bottom d rows of the
    /// active part of `lane` are converged 1×1 and 2×2 blocks ending at a block edge.
    boundary: Vec<bool>,
    /// Sweeps allowed per eigenvalue ([`MAX_ITERATIONS`]; lowered by the tests to make a batch
    /// fail).
    limit: usize,
}

impl Batch {
    /// Buffers for batches of n×n matrices.
    #[must_use]
    pub(crate) fn new(n: usize) -> Self {
        Self {
            n,
            rows: vec![[0.0; LANES]; n],
            columns: vec![[0.0; LANES]; n],
            multipliers: vec![[0.0; LANES]; n],
            h: vec![[0.0; LANES]; n * n],
            boundary: vec![false; (n + 1) * LANES],
            limit: MAX_ITERATIONS,
        }
    }

    /// The eigenvalues of the [`LANES`] real n×n matrices `a[lane]` (row-major, left as they
    /// are), written to `out[lane]` (n values each, complex pairs adjacent, positive imaginary
    /// part second), or `false` if a lane's QR iteration does not converge (then `out` is
    /// unspecified).
    ///
    /// # Panics
    /// When a matrix is not n×n (a programming error, not user input).
    pub(crate) fn eigenvalues(
        &mut self,
        a: &[Vec<f64>; LANES],
        out: &mut [Vec<Complex>; LANES],
    ) -> bool {
        let n = self.n;
        for m in a.iter() {
            assert_eq!(m.len(), n * n, "a must be n×n");
        }
        for o in out.iter_mut() {
            o.clear();
            o.resize(n, (0.0, 0.0));
        }
        if n == 0 {
            return true;
        }
        for (lane, m) in a.iter().enumerate() {
            for (v, &x) in self.h.iter_mut().zip(m.iter()) {
                v[lane] = x;
            }
        }
        raildyn_simd::dispatch(Lockstep {
            h: &mut self.h,
            n,
            rows: &mut self.rows,
            columns: &mut self.columns,
            multipliers: &mut self.multipliers,
            boundary: &mut self.boundary,
            limit: self.limit,
            out,
        })
    }
}

/// The eigenvalues of a model's state matrices at a list of speeds, solved [`LANES`] at a time:
/// the speeds `speeds[j·LANES..(j+1)·LANES]` form batch j (the last one padded with its last
/// speed), so that the eigenvalues at a speed are the same bits whichever part of the list is
/// asked for, and on whichever thread.
pub(crate) struct SpeedBatches<'a> {
    model: &'a Assembled,
    lanes: Batch,
    matrices: [Vec<f64>; LANES],
    values: [Vec<Complex>; LANES],
    /// The speeds [m/s] (as bits, padded) whose eigenvalues `values` holds.
    held: Option<[u64; LANES]>,
    /// For a batch that does not converge in lockstep: each speed alone ([`crate::hqr`]).
    single: hqr::Workspace,
}

impl<'a> SpeedBatches<'a> {
    /// Buffers for `model`'s state matrices.
    pub(crate) fn new(model: &'a Assembled) -> Self {
        let m = 2 * model.dof();
        Self {
            model,
            lanes: Batch::new(m),
            matrices: std::array::from_fn(|_| Vec::with_capacity(m * m)),
            values: std::array::from_fn(|_| Vec::with_capacity(m)),
            held: None,
            single: hqr::Workspace::new(m),
        }
    }

    /// The eigenvalues at `speeds[k]`, in the solver's order (complex pairs adjacent), written to
    /// `out`.
    ///
    /// # Errors
    /// [`VehicleError::InvalidSpeed`] for a speed of the batch ≤ 0 or not finite;
    /// [`VehicleError::EigenFailure`] when a speed's QR iteration fails alone too.
    pub(crate) fn solve(&mut self, speeds: &[f64], k: usize, out: &mut Vec<Complex>) -> Result<()> {
        let j = k / LANES;
        let batch = &speeds[j * LANES..speeds.len().min((j + 1) * LANES)];
        let speed = |lane: usize| batch[lane.min(batch.len() - 1)];
        let key: [u64; LANES] = std::array::from_fn(|lane| speed(lane).to_bits());
        if self.held != Some(key) {
            self.held = None;
            for (lane, a) in self.matrices.iter_mut().enumerate() {
                self.model.state_matrix_into(speed(lane), a)?;
            }
            let finite =
                |values: &[Complex]| values.iter().all(|l| l.0.is_finite() && l.1.is_finite());
            if !(self.lanes.eigenvalues(&self.matrices, &mut self.values)
                && self.values.iter().all(|v| finite(v)))
            {
                for (lane, values) in self.values.iter_mut().enumerate() {
                    let a = &mut self.matrices[lane];
                    if !(self.single.eigenvalues(a, values) && finite(values)) {
                        return Err(VehicleError::EigenFailure { speed: speed(lane) });
                    }
                }
            }
            self.held = Some(key);
        }
        out.clear();
        out.extend_from_slice(&self.values[k % LANES]);
        Ok(())
    }
}

/// The lockstep QR iteration, compiled for the instruction set `raildyn-simd` selects.
struct Lockstep<'a> {
    h: &'a mut [V],
    n: usize,
    rows: &'a mut [V],
    columns: &'a mut [V],
    multipliers: &'a mut [V],
    boundary: &'a mut [bool],
    limit: usize,
    out: &'a mut [Vec<Complex>; LANES],
}

impl pulp::WithSimd for Lockstep<'_> {
    type Output = bool;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> bool {
        let Self {
            h,
            n,
            rows,
            columns,
            multipliers,
            boundary,
            limit,
            out,
        } = self;
        balance(h, n, rows, columns);
        hessenberg(h, n, multipliers);
        qr(h, n, boundary, limit, out)
    }
}

/// Balance the [`LANES`] n×n matrices in `h` in place by powers of 2 (as `hqr::balance`, lane by
/// lane: a lane's factors are its own, and a lane already balanced is scaled by 1 while the
/// others go on — its values do not change). Powers of 2 scale without rounding.
#[allow(clippy::float_cmp, clippy::needless_range_loop)]
#[inline(always)]
fn balance(h: &mut [V], n: usize, rows: &mut [V], columns: &mut [V]) {
    // Off-diagonal row and column sums.
    rows.fill([0.0; LANES]);
    columns.fill([0.0; LANES]);
    for i in 0..n {
        let row = &h[i * n..(i + 1) * n];
        let mut r = [0.0; LANES];
        for (c, x) in columns.iter_mut().zip(row) {
            for lane in 0..LANES {
                r[lane] += x[lane].abs();
                c[lane] += x[lane].abs();
            }
        }
        for lane in 0..LANES {
            let d = row[i][lane].abs();
            rows[i][lane] = r[lane] - d;
            columns[i][lane] -= d;
        }
    }
    let mut done = false;
    while !done {
        done = true;
        for i in 0..n {
            let mut f = [1.0; LANES];
            let mut any = false;
            for lane in 0..LANES {
                if let Some(fl) = hqr::balancing_factor(columns[i][lane], rows[i][lane]) {
                    f[lane] = fl;
                    any = true;
                }
            }
            if !any {
                continue;
            }
            done = false;
            let mut g = [1.0; LANES];
            for lane in 0..LANES {
                g[lane] = 1.0 / f[lane];
            }
            // Row i by 1/f: its row sum, and each column sum through a_ij.
            for (j, (x, c)) in h[i * n..(i + 1) * n]
                .iter_mut()
                .zip(columns.iter_mut())
                .enumerate()
            {
                rescale(x, c, &g, j != i);
            }
            for lane in 0..LANES {
                rows[i][lane] *= g[lane];
            }
            // Column i by f: its column sum, and each row sum through a_ji.
            for (j, r) in rows.iter_mut().enumerate() {
                rescale(&mut h[j * n + i], r, &f, j != i);
            }
            for lane in 0..LANES {
                columns[i][lane] *= f[lane];
            }
        }
    }
}

/// x ← k·x lane by lane, and first, for an off-diagonal x, sum ← sum + (k − 1)·|x|: the row or
/// column sum through x kept up to date.
#[inline(always)]
fn rescale(x: &mut V, sum: &mut V, k: &V, off_diagonal: bool) {
    if off_diagonal {
        for lane in 0..LANES {
            sum[lane] += (k[lane] - 1.0) * x[lane].abs();
        }
    }
    for lane in 0..LANES {
        x[lane] *= k[lane];
    }
}

/// Reduce the [`LANES`] n×n matrices in `h` to upper Hessenberg form by Gaussian elimination with
/// pivoting (as `hqr::hessenberg`, EISPACK's `elmhes`; each lane pivots on its own largest
/// entry, and a lane's dot products are summed in the same order).
#[allow(clippy::float_cmp, clippy::needless_range_loop)]
#[inline(always)]
fn hessenberg(h: &mut [V], n: usize, multipliers: &mut [V]) {
    for m in 1..n.saturating_sub(1) {
        let mut x: V = [0.0; LANES];
        let mut pivot = [m; LANES];
        for j in m..n {
            let v = h[j * n + m - 1];
            for lane in 0..LANES {
                let larger = v[lane].abs() > x[lane].abs();
                x[lane] = if larger { v[lane] } else { x[lane] };
                pivot[lane] = if larger { j } else { pivot[lane] };
            }
        }
        for lane in 0..LANES {
            let p = pivot[lane];
            if p != m {
                for c in m - 1..n {
                    let t = h[m * n + c][lane];
                    h[m * n + c][lane] = h[p * n + c][lane];
                    h[p * n + c][lane] = t;
                }
                for r in 0..n {
                    let t = h[r * n + p][lane];
                    h[r * n + p][lane] = h[r * n + m][lane];
                    h[r * n + m][lane] = t;
                }
            }
        }
        // |y| ≤ 1 by the pivoting; the reciprocal is exact enough unless x is subnormal. A lane
        // with nothing to eliminate (x = 0) has multipliers 0.
        let mut inverse = [0.0; LANES];
        let mut finite = [false; LANES];
        for lane in 0..LANES {
            inverse[lane] = 1.0 / x[lane];
            finite[lane] = inverse[lane].is_finite();
        }
        let mut any = false;
        let (head, tail) = h.split_at_mut((m + 1) * n);
        let pivot_row = &head[m * n + m..(m + 1) * n];
        for (row, yi) in tail.chunks_exact_mut(n).zip(&mut multipliers[m + 1..n]) {
            let v = row[m - 1];
            row[m - 1] = [0.0; LANES];
            let mut nonzero = false;
            for lane in 0..LANES {
                let y = if finite[lane] {
                    v[lane] * inverse[lane]
                } else {
                    v[lane] / x[lane]
                };
                yi[lane] = if x[lane] == 0.0 { 0.0 } else { y };
                nonzero |= v[lane] != 0.0;
            }
            if nonzero {
                any = true;
                let t = *yi;
                for (r, p) in row[m..].iter_mut().zip(pivot_row) {
                    for lane in 0..LANES {
                        r[lane] -= t[lane] * p[lane];
                    }
                }
            }
        }
        if !any {
            continue;
        }
        // The column operations, one dot product per row, summed as `hqr::dot` sums.
        let y = &multipliers[m + 1..n];
        for row in h.chunks_exact_mut(n) {
            let (left, right) = row.split_at_mut(m + 1);
            let d = dot(&right[..n - m - 1], y);
            for lane in 0..LANES {
                left[m][lane] += d[lane];
            }
        }
    }
}

/// Σ xᵢ·yᵢ lane by lane with four partial sums, in `hqr::dot`'s order.
#[inline(always)]
fn dot(x: &[V], y: &[V]) -> V {
    let mut s = [[0.0; LANES]; 4];
    let (xc, yc) = (x.chunks_exact(4), y.chunks_exact(4));
    let (xr, yr) = (xc.remainder(), yc.remainder());
    for (a, b) in xc.zip(yc) {
        for k in 0..4 {
            for lane in 0..LANES {
                s[k][lane] += a[k][lane] * b[k][lane];
            }
        }
    }
    let mut t = [0.0; LANES];
    for lane in 0..LANES {
        t[lane] = (s[0][lane] + s[1][lane]) + (s[2][lane] + s[3][lane]);
    }
    for (a, b) in xr.iter().zip(yr) {
        for lane in 0..LANES {
            t[lane] += a[lane] * b[lane];
        }
    }
    t
}

/// One lane's plan for a sweep.
#[derive(Clone, Copy, Default)]
struct Plan {
    /// Whether the lane sweeps at all (it has unconverged rows).
    active: bool,
    /// Top row of its window (a negligible subdiagonal above, or row 0).
    l: usize,
    /// Bottom row of its window: the lowest row not yet converged.
    b: usize,
    /// Row where its bulge starts (two consecutive small subdiagonals, or l).
    m: usize,
    /// The first column of (H − σ₁)(H − σ₂) at row m, normalised.
    start: [f64; 3],
}

/// The double-shift QR iteration on the [`LANES`] upper Hessenberg matrices in `h`; writes each
/// lane's eigenvalues to `out`. `false` when a lane needs more than [`MAX_ITERATIONS`] sweeps
/// for one eigenvalue.
#[allow(
    clippy::float_cmp,
    clippy::many_single_char_names,
    clippy::too_many_lines,
    clippy::similar_names,
    clippy::needless_range_loop
)]
#[inline(always)]
fn qr(
    h: &mut [V],
    n: usize,
    boundary: &mut [bool],
    limit: usize,
    out: &mut [Vec<Complex>; LANES],
) -> bool {
    let at = |i: usize, j: usize| i * n + j;
    let mut anorm = [0.0; LANES];
    for i in 0..n {
        for j in i.saturating_sub(1)..n {
            for (s, x) in anorm.iter_mut().zip(&h[at(i, j)]) {
                *s += x.abs();
            }
        }
    }
    let mut t = [0.0; LANES];
    let mut its = [0_usize; LANES];
    let mut last_b = [usize::MAX; LANES];
    let mut plans = [Plan::default(); LANES];
    // The unconverged part of every lane is rows 0..=nn; below it everything is stored.
    let mut nn = n - 1;
    loop {
        // Each lane's chain of converged blocks up from row nn, and its boundaries.
        let bounds = &mut boundary[..(nn + 2) * LANES];
        bounds.fill(false);
        for lane in 0..LANES {
            bounds[lane] = true;
            let negligible = |h: &[V], p: usize| {
                let mut s = h[at(p - 1, p - 1)][lane].abs() + h[at(p, p)][lane].abs();
                if s == 0.0 {
                    s = anorm[lane];
                }
                h[at(p, p - 1)][lane].abs() + s == s
            };
            // p: the lowest row not yet in the chain, as a count (rows 0..p remain).
            let mut p = nn + 1;
            while p > 0 {
                let row = p - 1;
                if row == 0 {
                    p = 0;
                } else if negligible(h, row) {
                    h[at(row, row - 1)][lane] = 0.0;
                    p -= 1;
                } else if row == 1 || negligible(h, row - 1) {
                    if row > 1 {
                        h[at(row - 1, row - 2)][lane] = 0.0;
                    }
                    p -= 2;
                } else {
                    break;
                }
                bounds[(nn + 1 - p) * LANES + lane] = true;
            }
            plans[lane] = Plan {
                active: p > 0,
                b: p.saturating_sub(1),
                ..Plan::default()
            };
        }
        // Deflate down to the deepest boundary common to all lanes.
        let common = (0..=nn + 1)
            .rev()
            .find(|&d| (0..LANES).all(|lane| bounds[d * LANES + lane]))
            .unwrap_or(0);
        if common > 0 {
            for lane in 0..LANES {
                let w = &mut out[lane];
                let mut row = nn as isize;
                let bottom = nn as isize + 1 - common as isize;
                while row >= bottom {
                    let r = row as usize;
                    let single = r == 0 || h[at(r, r - 1)][lane] == 0.0;
                    if single {
                        w[r] = (h[at(r, r)][lane] + t[lane], 0.0);
                        row -= 1;
                    } else {
                        let x = h[at(r, r)][lane];
                        let y = h[at(r - 1, r - 1)][lane];
                        let ww = h[at(r, r - 1)][lane] * h[at(r - 1, r)][lane];
                        (w[r - 1], w[r]) = hqr::block_eigenvalues(x, y, ww, t[lane]);
                        row -= 2;
                    }
                }
            }
            if common == nn + 1 {
                return true;
            }
            nn -= common;
            continue;
        }
        // Plan each active lane's sweep: shifts, window, starting row.
        let (mut sx, mut sy, mut sw) = ([0.0; LANES], [0.0; LANES], [0.0; LANES]);
        let mut lowest = 0;
        for lane in 0..LANES {
            let plan = &plans[lane];
            if !plan.active {
                continue;
            }
            let b = plan.b;
            lowest = lowest.max(b);
            if last_b[lane] != b {
                last_b[lane] = b;
                its[lane] = 0;
            }
            if its[lane] == limit {
                return false;
            }
            // b is unconverged: h(b, b−1) and h(b−1, b−2) are not negligible, so b ≥ 2.
            let mut x = h[at(b, b)][lane];
            let mut y = h[at(b - 1, b - 1)][lane];
            let mut ww = h[at(b, b - 1)][lane] * h[at(b - 1, b)][lane];
            if its[lane] == 10 || its[lane] == 20 {
                // Exceptional shift, of the whole unconverged part.
                t[lane] += x;
                for i in 0..=nn {
                    h[at(i, i)][lane] -= x;
                }
                let s = h[at(b, b - 1)][lane].abs() + h[at(b - 1, b - 2)][lane].abs();
                x = 0.75 * s;
                y = x;
                ww = -0.4375 * s * s;
            }
            its[lane] += 1;
            (sx[lane], sy[lane], sw[lane]) = (x, y, ww);
        }
        // The window's top l: the first negligible subdiagonal up from b − 2 (set to zero), or
        // row 0 — all lanes at once, row by row.
        let mut bl = [0_usize; LANES];
        let mut open = [false; LANES];
        for lane in 0..LANES {
            bl[lane] = plans[lane].b;
            open[lane] = plans[lane].active;
        }
        let mut top_l = [0_usize; LANES];
        let mut row = lowest.saturating_sub(2);
        while row >= 1 && open.iter().any(|&o| o) {
            let (d0, d1) = (h[at(row - 1, row - 1)], h[at(row, row)]);
            let mut e = h[at(row, row - 1)];
            let mut negligible = [false; LANES];
            for lane in 0..LANES {
                let s = d0[lane].abs() + d1[lane].abs();
                let s = if s == 0.0 { anorm[lane] } else { s };
                negligible[lane] = e[lane].abs() + s == s;
            }
            for lane in 0..LANES {
                let hit = open[lane] && row + 2 <= bl[lane] && negligible[lane];
                top_l[lane] = if hit { row } else { top_l[lane] };
                e[lane] = if hit { 0.0 } else { e[lane] };
                open[lane] = open[lane] && !hit;
            }
            h[at(row, row - 1)] = e;
            row -= 1;
        }
        // The starting row m: down from b − 2, the first where two consecutive subdiagonals
        // are small (or l), with the first column of (H − σ₁)(H − σ₂) there.
        let mut searching = [false; LANES];
        let mut bm = [0_usize; LANES];
        let (mut bp, mut bq, mut br) = ([0.0; LANES], [0.0; LANES], [0.0; LANES]);
        for lane in 0..LANES {
            searching[lane] = plans[lane].active;
        }
        let mut m = lowest.saturating_sub(2);
        loop {
            let (z, hm, hmm1) = (h[at(m, m)], h[at(m + 1, m)], h[at(m, m + 1)]);
            let (h11, h21) = (h[at(m + 1, m + 1)], h[at(m + 2, m + 1)]);
            let (left, corner) = if m > 0 {
                (h[at(m, m - 1)], h[at(m - 1, m - 1)])
            } else {
                ([0.0; LANES], [0.0; LANES])
            };
            let mut p = [0.0; LANES];
            let mut q = [0.0; LANES];
            let mut r = [0.0; LANES];
            let mut split = [false; LANES];
            for lane in 0..LANES {
                let rr = sx[lane] - z[lane];
                let ss = sy[lane] - z[lane];
                p[lane] = (rr * ss - sw[lane]) + hmm1[lane] * hm[lane];
                q[lane] = (h11[lane] - z[lane] - rr - ss) * hm[lane];
                r[lane] = h21[lane] * hm[lane];
                let u = left[lane].abs() * (q[lane].abs() + r[lane].abs());
                let v = p[lane].abs() * (corner[lane].abs() + z[lane].abs() + h11[lane].abs());
                split[lane] = u + v == v;
            }
            for lane in 0..LANES {
                let here = searching[lane] && m + 2 <= bl[lane];
                let stop = here && (m == top_l[lane] || split[lane]);
                bm[lane] = if stop { m } else { bm[lane] };
                bp[lane] = if stop { p[lane] } else { bp[lane] };
                bq[lane] = if stop { q[lane] } else { bq[lane] };
                br[lane] = if stop { r[lane] } else { br[lane] };
                searching[lane] = searching[lane] && !stop;
            }
            if m == 0 || !searching.iter().any(|&s| s) {
                break;
            }
            m -= 1;
        }
        for lane in 0..LANES {
            let plan = &mut plans[lane];
            if plan.active {
                let scale = 1.0 / (bp[lane].abs() + bq[lane].abs() + br[lane].abs());
                plan.l = top_l[lane];
                plan.m = bm[lane];
                plan.start = [bp[lane] * scale, bq[lane] * scale, br[lane] * scale];
            }
        }
        let active = || plans.iter().filter(|p| p.active);
        let top = active().map(|p| p.l).min().unwrap_or(0);
        let first = active().map(|p| p.m).min().unwrap_or(0);
        let bottom = active().map(|p| p.b).max().unwrap_or(0);
        // Entries below the subdiagonal are zero; clear what earlier bulges left there.
        for i in (first + 2)..=bottom {
            h[at(i, i - 2)] = [0.0; LANES];
            if i >= first + 3 {
                h[at(i, i - 3)] = [0.0; LANES];
            }
        }
        // The plans as lanes: an inactive lane's window is empty (m > k ≥ b for every k).
        let mut lm = [usize::MAX; LANES];
        let mut lb = [0_usize; LANES];
        let mut flip = [false; LANES];
        let (mut sp, mut sq, mut sr) = ([0.0; LANES], [0.0; LANES], [0.0; LANES]);
        for (lane, plan) in plans.iter().enumerate() {
            if plan.active {
                lm[lane] = plan.m;
                lb[lane] = plan.b;
                flip[lane] = plan.l != plan.m;
                [sp[lane], sq[lane], sr[lane]] = plan.start;
            }
        }
        for k in first..bottom {
            let third = k + 2 <= bottom;
            // Each lane's reflector at k, P = I − (x, y, z)ᵀ·(1, q, r), from the bulge's column
            // k − 1 (or, at the lane's starting row, from its shifts), all lanes at once.
            let zero = [0.0; LANES];
            let (hp, hq) = if k == 0 {
                (zero, zero)
            } else {
                (h[at(k, k - 1)], h[at(k + 1, k - 1)])
            };
            let hr = if k > 0 && third {
                h[at(k + 2, k - 1)]
            } else {
                zero
            };
            let mut cx = zero;
            let mut cy = zero;
            let mut cz = zero;
            let mut cq = zero;
            let mut cr = zero;
            let mut corner = hp;
            // Lane masks as ±0/1 selections: the loops below are straight-line per lane, so
            // they compile to full-width vector operations.
            let mut live = [false; LANES];
            let mut start = [false; LANES];
            let mut three = [false; LANES];
            for lane in 0..LANES {
                live[lane] = lm[lane] <= k && k < lb[lane];
                start[lane] = k == lm[lane];
                three[lane] = k + 1 != lb[lane];
            }
            let mut squares = zero;
            let mut s = zero;
            let mut p = zero;
            let mut q = zero;
            let mut r = zero;
            for lane in 0..LANES {
                p[lane] = if start[lane] { sp[lane] } else { hp[lane] };
                q[lane] = if start[lane] { sq[lane] } else { hq[lane] };
                let chased = if three[lane] { hr[lane] } else { 0.0 };
                r[lane] = if start[lane] { sr[lane] } else { chased };
                squares[lane] = p[lane] * p[lane] + q[lane] * q[lane] + r[lane] * r[lane];
                s[lane] = squares[lane].sqrt().copysign(p[lane]);
            }
            for lane in 0..LANES {
                let apply = live[lane] && s[lane] != 0.0;
                let flipped = if live[lane] && flip[lane] {
                    -hp[lane]
                } else {
                    hp[lane]
                };
                let chased = if apply { -s[lane] } else { hp[lane] };
                corner[lane] = if start[lane] { flipped } else { chased };
                let pp = p[lane] + s[lane];
                let inv_s = 1.0 / s[lane];
                let inv_p = 1.0 / pp;
                cx[lane] = if apply { pp * inv_s } else { 0.0 };
                cy[lane] = if apply { q[lane] * inv_s } else { 0.0 };
                cz[lane] = if apply { r[lane] * inv_s } else { 0.0 };
                cq[lane] = if apply { q[lane] * inv_p } else { 0.0 };
                cr[lane] = if apply { r[lane] * inv_p } else { 0.0 };
            }
            // Squares out of the normal range (only ever in the chase): rescaled below.
            let rescue = (0..LANES).any(|lane| {
                live[lane]
                    && !start[lane]
                    && !(squares[lane] > SAFE_MIN && squares[lane] < SAFE_MAX)
            });
            if rescue {
                for lane in 0..LANES {
                    let live = lm[lane] <= k && k < lb[lane];
                    if !live || k == lm[lane] {
                        continue;
                    }
                    let (mut p, mut q) = (hp[lane], hq[lane]);
                    let mut r = if k + 1 != lb[lane] { hr[lane] } else { 0.0 };
                    let squares = p * p + q * q + r * r;
                    if squares > SAFE_MIN && squares < SAFE_MAX {
                        continue;
                    }
                    let size = p.abs() + q.abs() + r.abs();
                    if size != 0.0 {
                        let inv = 1.0 / size;
                        p *= inv;
                        q *= inv;
                        r *= inv;
                    }
                    let s = (p * p + q * q + r * r).sqrt().copysign(p);
                    if s == 0.0 {
                        [cx[lane], cy[lane], cz[lane], cq[lane], cr[lane]] = [0.0; 5];
                        corner[lane] = hp[lane];
                        continue;
                    }
                    corner[lane] = -s * size;
                    p += s;
                    cx[lane] = p / s;
                    cy[lane] = q / s;
                    cz[lane] = r / s;
                    cq[lane] = q / p;
                    cr[lane] = r / p;
                }
            }
            if k > 0 {
                h[at(k, k - 1)] = corner;
            }
            // Row update on rows k, k+1 (, k+2), columns k..=bottom.
            let (head, tail) = h.split_at_mut((k + 1) * n);
            let row0 = &mut head[k * n + k..=k * n + bottom];
            if third {
                let (r1, r2) = tail.split_at_mut(n);
                let row1 = &mut r1[k..=bottom];
                let row2 = &mut r2[k..=bottom];
                for ((a0, a1), a2) in row0.iter_mut().zip(row1).zip(row2) {
                    for lane in 0..LANES {
                        let pp = a0[lane] + cq[lane] * a1[lane] + cr[lane] * a2[lane];
                        a2[lane] -= pp * cz[lane];
                        a1[lane] -= pp * cy[lane];
                        a0[lane] -= pp * cx[lane];
                    }
                }
            } else {
                let row1 = &mut tail[k..=bottom];
                for (a0, a1) in row0.iter_mut().zip(row1) {
                    for lane in 0..LANES {
                        let pp = a0[lane] + cq[lane] * a1[lane];
                        a1[lane] -= pp * cy[lane];
                        a0[lane] -= pp * cx[lane];
                    }
                }
            }
            // Column update on rows top..=min(bottom, k+3), columns k, k+1 (, k+2).
            let last = bottom.min(k + 3);
            let rows = &mut h[top * n..(last + 1) * n];
            if third {
                for row in rows.chunks_exact_mut(n) {
                    let c = &mut row[k..k + 3];
                    for lane in 0..LANES {
                        let pp =
                            cx[lane] * c[0][lane] + cy[lane] * c[1][lane] + cz[lane] * c[2][lane];
                        c[2][lane] -= pp * cr[lane];
                        c[1][lane] -= pp * cq[lane];
                        c[0][lane] -= pp;
                    }
                }
            } else {
                for row in rows.chunks_exact_mut(n) {
                    let c = &mut row[k..k + 2];
                    for lane in 0..LANES {
                        let pp = cx[lane] * c[0][lane] + cy[lane] * c[1][lane];
                        c[1][lane] -= pp * cq[lane];
                        c[0][lane] -= pp;
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper_vehicle;

    /// Backward-stable QR on balanced matrices: eigenvalues to ~1e-12 of the spectral scale.
    const AGREEMENT: f64 = 1e-10;

    fn sorted(mut v: Vec<Complex>) -> Vec<Complex> {
        v.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        v
    }

    /// A deterministic LCG on [−1, 1): no RNG dependency in the library.
    fn lcg(seed: u64) -> impl FnMut() -> f64 {
        let mut state = seed;
        move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1);
            ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        }
    }

    /// Solve the batch and compare each lane with the scalar kernel: the same eigenvalues to
    /// [`AGREEMENT`] of the spectral scale. Returns the batch's eigenvalues.
    fn check(mats: &[Vec<f64>; LANES], n: usize) -> [Vec<Complex>; LANES] {
        let mut batch = Batch::new(n);
        let mut out: [Vec<Complex>; LANES] = Default::default();
        assert!(batch.eigenvalues(mats, &mut out), "converges");
        for (lane, (a, ours)) in mats.iter().zip(&out).enumerate() {
            let mut reference = hqr::eigenvalues_in_place(&mut a.clone(), n).expect("hqr");
            let scale = reference.iter().fold(1.0_f64, |m, c| m.max(c.0.hypot(c.1)));
            // Each of ours against the nearest reference value not yet matched (sorting would
            // pair values whose real parts tie in a different order).
            assert_eq!(ours.len(), n);
            for x in ours {
                let distance = |y: &Complex| (x.0 - y.0).hypot(x.1 - y.1);
                let (k, d) = reference
                    .iter()
                    .map(distance)
                    .enumerate()
                    .min_by(|a, b| a.1.total_cmp(&b.1))
                    .expect("a reference value left");
                assert!(
                    d < AGREEMENT * scale,
                    "n = {n}, lane {lane}: {x:?} vs {:?}",
                    reference[k]
                );
                reference.swap_remove(k);
            }
        }
        out
    }

    #[test]
    fn unrelated_matrices_in_one_batch() {
        // Nothing in common between the lanes: they converge in their own order and wait for
        // each other at the deflations.
        let mut next = lcg(0x4c41_4e45_5300_0001);
        for n in [1usize, 2, 3, 4, 7, 14, 18, 34] {
            let mats: [Vec<f64>; LANES] =
                std::array::from_fn(|_| (0..n * n).map(|_| next()).collect());
            check(&mats, n);
        }
    }

    #[test]
    fn lanes_converged_from_the_start_wait_for_the_others() {
        // Triangular and block-triangular lanes (all converged before any sweep) beside random
        // ones, and a lane with zero rows and columns.
        let n = 9;
        let mut next = lcg(0x4c41_4e45_5300_0002);
        let mats: [Vec<f64>; LANES] = std::array::from_fn(|lane| {
            let mut a: Vec<f64> = (0..n * n).map(|_| next()).collect();
            for i in 0..n {
                for j in 0..n {
                    let below = match lane {
                        0 => i > j,
                        1 => i > j + 1 || (i == j + 1 && i % 3 != 1),
                        2 => i > j && (i != 2 || j != 1),
                        _ => false,
                    };
                    if below || (lane == 3 && (i == 4 || j == 6) && i != j) {
                        a[i * n + j] = 0.0;
                    }
                }
            }
            a
        });
        check(&mats, n);
    }

    #[test]
    fn one_matrix_in_every_lane_gives_the_scalar_kernels_bits() {
        // With every lane alike, the lockstep is the scalar iteration, operation for operation.
        let mut next = lcg(0x4c41_4e45_5300_0003);
        for n in [3usize, 18, 34] {
            let a: Vec<f64> = (0..n * n).map(|_| next()).collect();
            let mats: [Vec<f64>; LANES] = std::array::from_fn(|_| a.clone());
            let out = check(&mats, n);
            let scalar = sorted(hqr::eigenvalues_in_place(&mut a.clone(), n).expect("hqr"));
            let bits = |v: &[Complex]| -> Vec<(u64, u64)> {
                v.iter().map(|c| (c.0.to_bits(), c.1.to_bits())).collect()
            };
            for lane in &out {
                assert_eq!(bits(&sorted(lane.clone())), bits(&scalar), "n = {n}");
            }
        }
    }

    #[test]
    fn neighbouring_speeds_of_the_paper_vehicles() {
        for configuration in ["roller-rig", "full-vehicle", "bogie", "wheelset"] {
            let model = paper_vehicle(configuration);
            let n = 2 * model.dof();
            // Creep-dominated, around the critical speeds, fast; and one batch spread wide.
            for speeds in [
                [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8],
                [35.0, 35.1, 35.2, 35.3, 35.4, 35.5, 35.6, 35.7],
                [38.0, 38.05, 38.1, 38.15, 38.2, 38.25, 38.3, 38.35],
                [99.3, 99.4, 99.5, 99.6, 99.7, 99.8, 99.9, 100.0],
                [0.1, 1.0, 3.0, 10.0, 30.0, 50.0, 70.0, 100.0],
            ] {
                let mats: [Vec<f64>; LANES] = std::array::from_fn(|lane| {
                    let mut a = Vec::new();
                    model
                        .state_matrix_into(speeds[lane], &mut a)
                        .expect("matrix");
                    a
                });
                check(&mats, n);
            }
        }
    }

    #[test]
    fn speed_batches_follow_the_speeds_they_are_given() {
        // One buffer over several lists (as a thread of the critical-speed scan takes chunk
        // after chunk): each speed's eigenvalues are its own, never a held batch's.
        let model = paper_vehicle("roller-rig");
        let mut batches = SpeedBatches::new(&model);
        let mut fresh = SpeedBatches::new(&model);
        let (mut got, mut expected) = (Vec::new(), Vec::new());
        let lists: [&[f64]; 3] = [&[1.0, 2.0, 3.0], &[10.0; 11], &[40.0, 41.0]];
        for speeds in lists {
            for k in 0..speeds.len() {
                batches.solve(speeds, k, &mut got).expect("solved");
                fresh = if k == 0 {
                    SpeedBatches::new(&model)
                } else {
                    fresh
                };
                fresh.solve(speeds, k, &mut expected).expect("solved");
                assert_eq!(got, expected, "{speeds:?}[{k}]");
                let mut alone = Vec::new();
                model
                    .state_matrix_into(speeds[k], &mut alone)
                    .expect("matrix");
                let reference =
                    hqr::eigenvalues_in_place(&mut alone, 2 * model.dof()).expect("hqr");
                let (mut a, mut b) = (got.clone(), reference);
                for v in [&mut a, &mut b] {
                    v.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.total_cmp(&y.1)));
                }
                for (x, y) in a.iter().zip(&b) {
                    let scale = x.0.hypot(x.1).max(1.0);
                    assert!(
                        (x.0 - y.0).hypot(x.1 - y.1) < AGREEMENT * scale,
                        "{speeds:?}[{k}]"
                    );
                }
            }
        }
        assert!(matches!(
            batches.solve(&[1.0, -1.0], 0, &mut got),
            Err(VehicleError::InvalidSpeed(_))
        ));
    }

    #[test]
    fn a_batch_that_fails_in_lockstep_is_solved_speed_by_speed() {
        let model = paper_vehicle("roller-rig");
        let mut batches = SpeedBatches::new(&model);
        // No sweep allowed: every lane gives up at once.
        batches.lanes.limit = 0;
        let speeds = [5.0, 6.0, 7.0];
        let mut got = Vec::new();
        for (k, &v) in speeds.iter().enumerate() {
            batches.solve(&speeds, k, &mut got).expect("solved alone");
            let mut alone = Vec::new();
            model.state_matrix_into(v, &mut alone).expect("matrix");
            let reference = hqr::eigenvalues_in_place(&mut alone, 2 * model.dof()).expect("hqr");
            assert_eq!(got, reference, "the scalar kernel's own result at {v} m/s");
        }
    }

    fn seeded() -> proptest::test_runner::Config {
        proptest::test_runner::Config {
            cases: 64,
            rng_seed: proptest::test_runner::RngSeed::Fixed(0x4c41_4e45),
            ..proptest::test_runner::Config::default()
        }
    }

    /// A batch of a matrix and seven perturbations of it (relative size `spread`, from
    /// neighbouring speeds to unrelated matrices), entries zeroed at random (structure, rigid
    /// modes, converged blocks), scaled over many orders of magnitude (balancing).
    fn batch() -> impl proptest::strategy::Strategy<Value = (usize, [Vec<f64>; LANES])> {
        use proptest::prelude::*;
        (1usize..=12).prop_flat_map(|n| {
            (
                Just(n),
                proptest::collection::vec(-1.0..1.0_f64, n * n),
                proptest::collection::vec(-1.0..1.0_f64, LANES * n * n),
                proptest::collection::vec(any::<bool>(), n * n),
                proptest::collection::vec(-6i32..=6, n),
                prop_oneof![Just(0.0), Just(1e-6), Just(1e-2), Just(1.0)],
            )
                .prop_map(|(n, base, noise, zero, exponent, spread)| {
                    let mats = std::array::from_fn(|lane| {
                        (0..n * n)
                            .map(|k| {
                                let (i, j) = (k / n, k % n);
                                if zero[k] && i != j {
                                    return 0.0;
                                }
                                let x = base[k] + spread * noise[lane * n * n + k];
                                x * 10f64.powi(exponent[i] - exponent[j])
                            })
                            .collect()
                    });
                    (n, mats)
                })
        })
    }

    proptest::proptest! {
        #![proptest_config(seeded())]

        /// Whatever the lanes hold, each lane's eigenvalues are its matrix's (against the scalar
        /// kernel, to [`AGREEMENT`] of the spectral scale), and the sum of each lane's eigenvalues
        /// is its trace (to the same relative size).
        #[test]
        fn every_lane_has_its_own_matrix_eigenvalues((n, mats) in batch()) {
            let out = check(&mats, n);
            for (a, values) in mats.iter().zip(&out) {
                let trace: f64 = (0..n).map(|i| a[i * n + i]).sum();
                let sum: f64 = values.iter().map(|c| c.0).sum();
                let imaginary: f64 = values.iter().map(|c| c.1).sum();
                let scale = a.iter().fold(1.0_f64, |m, x| m.max(x.abs())) * n as f64;
                proptest::prop_assert!((sum - trace).abs() <= AGREEMENT * scale);
                proptest::prop_assert!(imaginary.abs() <= AGREEMENT * scale);
            }
        }
    }
}
