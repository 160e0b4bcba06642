//! Eigenvalues of a small dense real matrix, fast: balancing, reduction to upper Hessenberg form
//! by stabilised elementary similarity transformations, and the Francis double-shift QR
//! iteration — EISPACK's `balanc`/`elmhes`/`hqr` as given in Press et al., *Numerical Recipes*
//! (2nd ed., §11.5–11.6).
//!
//! The state matrices of rail vehicles are small (14 to 34 rows) and solved thousands of times in
//! a root locus or a critical-speed search; this path, with its buffers in a reusable
//! [`Workspace`], allocates nothing per matrix and is several times faster there than a general
//! blocked eigensolver. The balancing keeps its row and column sums up to date instead of
//! recomputing them, and the elimination applies each step's column operations as one
//! contiguous dot product per row; the QR sweeps are EISPACK's, touching the active block only.
//! Divisions are kept off the hot paths: a Householder reflector is that of any multiple of its
//! vector, so the shift search (the first column of (H − σ₁)(H − σ₂) at each candidate row)
//! divides nothing and the bulge's column is rescaled only when its squares leave the normal
//! range; the elimination multiplies by the pivot's reciprocal. The whole kernel is compiled
//! again for AVX2 and chosen at run time (`raildyn-simd`, `RAILDYN_SIMD`): the same operations
//! in the same order, so the same bits, on wider vectors. Eigenvectors, when needed, come from
//! [`inverse_iteration`]. Results are cross-checked against faer's solver in the tests. A root
//! locus runs these same steps on eight neighbouring speeds at once, in lockstep, one vector
//! lane per matrix (the crate's private `lanes` module, [`crate::locus`]).

use crate::modal::Complex;

/// Iterations allowed per eigenvalue before the QR sweep gives up (EISPACK uses 30).
const MAX_ITERATIONS: usize = 30;

/// The radix of the balancing factors: powers of 2 scale without rounding error.
const RADIX: f64 = 2.0;

/// Squared norms of a reflector's (p, q, r) within which it needs no rescaling: far from the
/// underflow and overflow of the squares.
const SAFE_MIN: f64 = 1e-280;
/// See [`SAFE_MIN`].
const SAFE_MAX: f64 = 1e280;

/// Reusable buffers for the eigenvalues of n×n matrices, so that a speed sweep allocates nothing
/// per matrix.
///
/// Every call starts afresh (the balancing is not carried over), so an eigenvalue is a function
/// of its matrix alone, whatever was solved before and on whichever thread.
#[derive(Debug, Clone)]
pub struct Workspace {
    n: usize,
    /// Off-diagonal row sums Σ_j≠i |a_ij| during balancing.
    rows: Vec<f64>,
    /// Off-diagonal column sums Σ_i≠j |a_ij| during balancing.
    columns: Vec<f64>,
    /// Gauss multipliers of one elimination step.
    multipliers: Vec<f64>,
}

impl Workspace {
    /// Buffers for n×n matrices.
    #[must_use]
    pub fn new(n: usize) -> Self {
        Self {
            n,
            rows: vec![0.0; n],
            columns: vec![0.0; n],
            multipliers: vec![0.0; n],
        }
    }

    /// The matrix size n.
    #[must_use]
    pub fn size(&self) -> usize {
        self.n
    }

    /// The eigenvalues of the real n×n matrix `a` (row-major, overwritten) written to `out`, or
    /// `false` if the QR iteration does not converge. Complex pairs are adjacent, positive
    /// imaginary part second. No allocation once `out` has room for n values.
    ///
    /// # Panics
    /// When `a` is not n×n (a programming error, not user input).
    pub fn eigenvalues(&mut self, a: &mut [f64], out: &mut Vec<Complex>) -> bool {
        let n = self.n;
        assert_eq!(a.len(), n * n, "a must be n×n");
        out.clear();
        if n == 0 {
            return true;
        }
        out.resize(n, (0.0, 0.0));
        raildyn_simd::dispatch(Reduce {
            a,
            n,
            workspace: self,
            out,
        })
    }
}

/// The balancing, the reduction to Hessenberg form and the QR iteration of one matrix, compiled
/// for the instruction set `raildyn-simd` selects (AVX2 where the processor has it and
/// `RAILDYN_SIMD` allows it, scalar otherwise): the same arithmetic, wider vectors.
struct Reduce<'a> {
    a: &'a mut [f64],
    n: usize,
    workspace: &'a mut Workspace,
    out: &'a mut [Complex],
}

impl pulp::WithSimd for Reduce<'_> {
    type Output = bool;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> bool {
        let Self {
            a,
            n,
            workspace: w,
            out,
        } = self;
        sums(a, n, &mut w.rows, &mut w.columns);
        balance(a, n, &mut w.rows, &mut w.columns);
        hessenberg(a, n, &mut w.multipliers);
        hqr(a, n, out)
    }
}

/// Off-diagonal row and column sums Σ_j≠i |a_ij|, Σ_i≠j |a_ij| of the m×m matrix `a`, in one
/// contiguous pass.
#[inline(always)]
fn sums(a: &[f64], m: usize, rows: &mut [f64], columns: &mut [f64]) {
    let (rows, columns) = (&mut rows[..m], &mut columns[..m]);
    rows.fill(0.0);
    columns.fill(0.0);
    for (i, row) in a.chunks_exact(m).enumerate() {
        let mut r = 0.0;
        for (c, &x) in columns.iter_mut().zip(row) {
            r += x.abs();
            *c += x.abs();
        }
        let d = row[i].abs();
        rows[i] = r - d;
        columns[i] -= d;
    }
}

/// Balance the m×m matrix `a` in place by powers of 2 so that rows and columns have similar
/// norms (Parlett–Reinsch, as EISPACK's `balanc`), from its off-diagonal sums ([`sums`]), kept
/// up to date as rows and columns are scaled. Powers of 2 scale without rounding: the
/// eigenvalues are exactly those of the input.
#[inline(always)]
fn balance(a: &mut [f64], m: usize, rows: &mut [f64], columns: &mut [f64]) {
    let mut done = false;
    while !done {
        done = true;
        for i in 0..m {
            if let Some(f) = balancing_factor(columns[i], rows[i]) {
                done = false;
                let g = 1.0 / f;
                // Row i by 1/f: its row sum, and each column sum through a_ij.
                let row = &mut a[i * m..(i + 1) * m];
                for (j, x) in row.iter_mut().enumerate() {
                    if j != i {
                        columns[j] += (g - 1.0) * x.abs();
                    }
                    *x *= g;
                }
                rows[i] *= g;
                // Column i by f: its column sum, and each row sum through a_ji.
                for (j, row) in a.chunks_exact_mut(m).enumerate() {
                    let x = &mut row[i];
                    if j != i {
                        rows[j] += (f - 1.0) * x.abs();
                    }
                    *x *= f;
                }
                columns[i] *= f;
            }
        }
    }
}

/// The power of 2, f, by which balancing scales column i (and row i by 1/f), from its
/// off-diagonal column and row sums c and r: the f that brings c·f and r/f within a factor 2 of
/// each other (EISPACK's `balanc`), or `None` when that changes c + r by less than 5 % or a sum
/// is zero.
#[inline(always)]
pub(crate) fn balancing_factor(mut c: f64, r: f64) -> Option<f64> {
    let sqrdx = RADIX * RADIX;
    if !(c > 0.0 && r > 0.0) {
        return None;
    }
    let mut g = r / RADIX;
    let mut f = 1.0;
    let s = c + r;
    while c < g {
        f *= RADIX;
        c *= sqrdx;
    }
    g = r * RADIX;
    while c > g {
        f /= RADIX;
        c /= sqrdx;
    }
    ((c + r) / f < 0.95 * s).then_some(f)
}

/// Reduce the m×m matrix `a` to upper Hessenberg form by Gaussian elimination with pivoting
/// (EISPACK's `elmhes`): per column, N⁻¹·A·N with N = I + Σᵢ yᵢ·eᵢ·eₘᵀ, the row operations
/// first, then the column operations as one dot product per row (the Gauss transforms of one
/// step commute). Entries below the subdiagonal are set to zero.
#[inline(always)]
fn hessenberg(a: &mut [f64], n: usize, multipliers: &mut [f64]) {
    for m in 1..n.saturating_sub(1) {
        let mut x: f64 = 0.0;
        let mut pivot = m;
        for j in m..n {
            let v = a[j * n + m - 1];
            if v.abs() > x.abs() {
                x = v;
                pivot = j;
            }
        }
        if pivot != m {
            let (head, tail) = a.split_at_mut(pivot * n);
            head[m * n + m - 1..(m + 1) * n].swap_with_slice(&mut tail[m - 1..n]);
            for row in a.chunks_exact_mut(n) {
                row.swap(pivot, m);
            }
        }
        if x == 0.0 {
            continue;
        }
        let mut any = false;
        // |y| ≤ 1 by the pivoting; the reciprocal is exact enough unless x is subnormal.
        let inverse = 1.0 / x;
        let finite = inverse.is_finite();
        let (head, tail) = a.split_at_mut((m + 1) * n);
        let pivot_row = &head[m * n + m..(m + 1) * n];
        for (row, yi) in tail.chunks_exact_mut(n).zip(&mut multipliers[m + 1..n]) {
            let v = row[m - 1];
            row[m - 1] = 0.0;
            *yi = if finite { v * inverse } else { v / x };
            if v != 0.0 {
                any = true;
                let t = *yi;
                for (r, &p) in row[m..].iter_mut().zip(pivot_row) {
                    *r -= t * p;
                }
            }
        }
        if !any {
            continue;
        }
        let y = &multipliers[m + 1..n];
        for row in a.chunks_exact_mut(n) {
            let (left, right) = row.split_at_mut(m + 1);
            left[m] += dot(&right[..n - m - 1], y);
        }
    }
}

/// Σ xᵢ·yᵢ with four partial sums (independent chains the processor can overlap).
#[inline(always)]
fn dot(x: &[f64], y: &[f64]) -> f64 {
    let mut s = [0.0; 4];
    let (xc, yc) = (x.chunks_exact(4), y.chunks_exact(4));
    let (xr, yr) = (xc.remainder(), yc.remainder());
    for (a, b) in xc.zip(yc) {
        s[0] += a[0] * b[0];
        s[1] += a[1] * b[1];
        s[2] += a[2] * b[2];
        s[3] += a[3] * b[3];
    }
    let mut t = (s[0] + s[1]) + (s[2] + s[3]);
    for (a, b) in xr.iter().zip(yr) {
        t += a * b;
    }
    t
}

/// The eigenvalues of the real n×n matrix `a` (row-major, overwritten), or `None` if the QR
/// iteration does not converge. Complex pairs are adjacent, positive imaginary part second.
/// For many matrices of one size, [`Workspace::eigenvalues`] reuses its buffers.
#[must_use]
pub fn eigenvalues_in_place(a: &mut [f64], n: usize) -> Option<Vec<Complex>> {
    let mut out = Vec::with_capacity(n);
    Workspace::new(n).eigenvalues(a, &mut out).then_some(out)
}

/// Francis double-shift QR on the upper Hessenberg `a` (EISPACK's `hqr`, eigenvalues only: the
/// sweeps touch the active block alone). Writes the eigenvalues to `w`; `false` when an
/// eigenvalue needs more than [`MAX_ITERATIONS`] sweeps.
#[allow(
    clippy::float_cmp,
    clippy::many_single_char_names,
    clippy::too_many_lines,
    clippy::similar_names
)]
#[inline(always)]
fn hqr(a: &mut [f64], n: usize, w: &mut [Complex]) -> bool {
    if n == 0 {
        return true;
    }
    let mut anorm = 0.0;
    for (i, row) in a.chunks_exact(n).enumerate() {
        for x in &row[i.saturating_sub(1)..] {
            anorm += x.abs();
        }
    }
    let mut nn = n - 1;
    let mut t = 0.0;
    // `nn` counts down; the loop ends after the last (row 0) eigenvalue is stored.
    loop {
        let mut its = 0;
        loop {
            // Look for a single small subdiagonal element.
            let mut l = nn;
            while l >= 1 {
                let mut s = a[(l - 1) * n + l - 1].abs() + a[l * n + l].abs();
                if s == 0.0 {
                    s = anorm;
                }
                // Deflation test: the subdiagonal entry is negligible against its neighbours.
                if a[l * n + l - 1].abs() + s == s {
                    a[l * n + l - 1] = 0.0;
                    break;
                }
                l -= 1;
            }
            let mut x = a[nn * n + nn];
            if l == nn {
                w[nn] = (x + t, 0.0);
                if nn == 0 {
                    return true;
                }
                nn -= 1;
                break;
            }
            let mut y = a[(nn - 1) * n + nn - 1];
            let mut ww = a[nn * n + nn - 1] * a[(nn - 1) * n + nn];
            if l + 1 == nn {
                (w[nn - 1], w[nn]) = block_eigenvalues(x, y, ww, t);
                if nn < 2 {
                    return true;
                }
                nn -= 2;
                break;
            }
            if its == MAX_ITERATIONS {
                return false;
            }
            if its == 10 || its == 20 {
                // Exceptional shift.
                t += x;
                for i in 0..=nn {
                    a[i * n + i] -= x;
                }
                let s = a[nn * n + nn - 1].abs() + a[(nn - 1) * n + nn - 2].abs();
                x = 0.75 * s;
                y = x;
                ww = -0.4375 * s * s;
            }
            its += 1;
            // Form the shift and look for two consecutive small subdiagonal elements.
            let mut m = nn - 2;
            let (mut p, mut q, mut r);
            // The first column of (H − σ₁)(H − σ₂) at row m, times h_(m+1,m): the direction
            // is what matters, so the search divides nothing, and only the chosen (p, q, r) is
            // normalised.
            loop {
                let z = a[m * n + m];
                r = x - z;
                let s = y - z;
                let h = a[(m + 1) * n + m];
                p = (r * s - ww) + a[m * n + m + 1] * h;
                q = (a[(m + 1) * n + m + 1] - z - r - s) * h;
                r = a[(m + 2) * n + m + 1] * h;
                if m == l {
                    break;
                }
                let u = a[m * n + m - 1].abs() * (q.abs() + r.abs());
                let v = p.abs()
                    * (a[(m - 1) * n + m - 1].abs() + z.abs() + a[(m + 1) * n + m + 1].abs());
                if u + v == v {
                    break;
                }
                m -= 1;
            }
            let scale = 1.0 / (p.abs() + q.abs() + r.abs());
            p *= scale;
            q *= scale;
            r *= scale;
            for i in (m + 2)..=nn {
                a[i * n + i - 2] = 0.0;
                if i != m + 2 {
                    a[i * n + i - 3] = 0.0;
                }
            }
            // Double QR step on rows l..nn and columns m..nn.
            for k in m..nn {
                let three = k + 1 != nn;
                // The reflector of (p, q, r) is that of any multiple: the bulge's column is
                // used as it is, rescaled only when its squares would leave the normal range.
                let s;
                if k == m {
                    s = (p * p + q * q + r * r).sqrt().copysign(p);
                    if s == 0.0 {
                        continue;
                    }
                    if l != m {
                        a[k * n + k - 1] = -a[k * n + k - 1];
                    }
                } else {
                    p = a[k * n + k - 1];
                    q = a[(k + 1) * n + k - 1];
                    r = if three { a[(k + 2) * n + k - 1] } else { 0.0 };
                    let squares = p * p + q * q + r * r;
                    if squares > SAFE_MIN && squares < SAFE_MAX {
                        s = squares.sqrt().copysign(p);
                        a[k * n + k - 1] = -s;
                    } else {
                        x = p.abs() + q.abs() + r.abs();
                        if x != 0.0 {
                            let inv = 1.0 / x;
                            p *= inv;
                            q *= inv;
                            r *= inv;
                        }
                        s = (p * p + q * q + r * r).sqrt().copysign(p);
                        if s == 0.0 {
                            continue;
                        }
                        a[k * n + k - 1] = -s * x;
                    }
                }
                // Reciprocals: one division each on the sweep's serial path.
                p += s;
                let inv_s = 1.0 / s;
                x = p * inv_s;
                y = q * inv_s;
                let z = r * inv_s;
                let inv_p = 1.0 / p;
                q *= inv_p;
                r *= inv_p;
                // Row update on rows k, k+1 (, k+2), columns k..=nn: disjoint row slices.
                let (head, tail) = a.split_at_mut((k + 1) * n);
                let row_k = &mut head[k * n + k..=k * n + nn];
                if three {
                    let (r1, r2) = tail.split_at_mut(n);
                    let row_k1 = &mut r1[k..=nn];
                    let row_k2 = &mut r2[k..=nn];
                    for ((a0, a1), a2) in row_k.iter_mut().zip(row_k1).zip(row_k2) {
                        let pp = *a0 + q * *a1 + r * *a2;
                        *a2 -= pp * z;
                        *a1 -= pp * y;
                        *a0 -= pp * x;
                    }
                } else {
                    let row_k1 = &mut tail[k..=nn];
                    for (a0, a1) in row_k.iter_mut().zip(row_k1) {
                        let pp = *a0 + q * *a1;
                        *a1 -= pp * y;
                        *a0 -= pp * x;
                    }
                }
                // Column update on rows l..=min(nn, k+3), columns k, k+1 (, k+2).
                let last = nn.min(k + 3);
                let rows = &mut a[l * n..(last + 1) * n];
                if three {
                    for row in rows.chunks_exact_mut(n) {
                        let c = &mut row[k..k + 3];
                        let pp = x * c[0] + y * c[1] + z * c[2];
                        c[2] -= pp * r;
                        c[1] -= pp * q;
                        c[0] -= pp;
                    }
                } else {
                    for row in rows.chunks_exact_mut(n) {
                        let c = &mut row[k..k + 2];
                        let pp = x * c[0] + y * c[1];
                        c[1] -= pp * q;
                        c[0] -= pp;
                    }
                }
            }
        }
    }
}

/// The eigenvalues of a converged 2×2 diagonal block [[y, b], [c, x]] of the Schur form, ww = b·c,
/// plus the accumulated exceptional shift t (EISPACK's `hqr`): a real pair, the larger in size
/// first, or a complex pair, positive imaginary part second.
#[inline(always)]
pub(crate) fn block_eigenvalues(mut x: f64, y: f64, ww: f64, t: f64) -> (Complex, Complex) {
    let p = 0.5 * (y - x);
    let q = p * p + ww;
    let mut z = q.abs().sqrt();
    x += t;
    if q >= 0.0 {
        z = p + z.copysign(p);
        let second = if z != 0.0 { x - ww / z } else { x + z };
        ((x + z, 0.0), (second, 0.0))
    } else {
        ((x + p, -z), (x + p, z))
    }
}

/// An eigenvector of the real n×n matrix `a` (row-major) for the eigenvalue estimate `mu`, by
/// inverse iteration: solve (A − μI)·x = b by complex Gaussian elimination with partial
/// pivoting, twice, and normalise to unit 2-norm.
#[must_use]
pub fn inverse_iteration(a: &[f64], n: usize, mu: Complex) -> Vec<Complex> {
    let scale = a.iter().fold(0.0_f64, |s, x| s.max(x.abs()));
    let mut m: Vec<Complex> = a.iter().map(|&x| (x, 0.0)).collect();
    for i in 0..n {
        m[i * n + i].0 -= mu.0;
        m[i * n + i].1 -= mu.1;
    }
    null_vector(m, n, scale)
}

/// A unit vector x with M·x ≈ 0 for the nearly singular complex n×n matrix `m` (row-major):
/// LU with partial pivoting, then two solves M·x = b from b = (1, …, 1) (inverse iteration at
/// a shift already within rounding of an eigenvalue). An exactly zero pivot is replaced by
/// ε·`scale` (the size of the entries of the matrix before the shift; 1 if zero), as in
/// EISPACK's `invit`.
pub(crate) fn null_vector(mut m: Vec<Complex>, n: usize, scale: f64) -> Vec<Complex> {
    let scale = if scale > 0.0 && scale.is_finite() {
        scale
    } else {
        1.0
    };
    let mul = |p: Complex, q: Complex| (p.0 * q.0 - p.1 * q.1, p.0 * q.1 + p.1 * q.0);
    let div = |p: Complex, q: Complex| {
        let d = q.0 * q.0 + q.1 * q.1;
        ((p.0 * q.0 + p.1 * q.1) / d, (p.1 * q.0 - p.0 * q.1) / d)
    };
    // LU in place with row pivots.
    let mut piv: Vec<usize> = (0..n).collect();
    for k in 0..n {
        let (mut best, mut bi) = (-1.0, k);
        for i in k..n {
            let v = m[i * n + k].0.hypot(m[i * n + k].1);
            if v > best {
                best = v;
                bi = i;
            }
        }
        if bi != k {
            for j in 0..n {
                m.swap(k * n + j, bi * n + j);
            }
            piv.swap(k, bi);
        }
        if best == 0.0 {
            m[k * n + k] = (f64::EPSILON * scale, 0.0);
        }
        for i in (k + 1)..n {
            let f = div(m[i * n + k], m[k * n + k]);
            m[i * n + k] = f;
            for j in (k + 1)..n {
                let t = mul(f, m[k * n + j]);
                m[i * n + j].0 -= t.0;
                m[i * n + j].1 -= t.1;
            }
        }
    }
    let solve = |b: &[Complex]| -> Vec<Complex> {
        let mut x: Vec<Complex> = piv.iter().map(|&p| b[p]).collect();
        for i in 0..n {
            for j in 0..i {
                let t = mul(m[i * n + j], x[j]);
                x[i].0 -= t.0;
                x[i].1 -= t.1;
            }
        }
        for i in (0..n).rev() {
            for j in (i + 1)..n {
                let t = mul(m[i * n + j], x[j]);
                x[i].0 -= t.0;
                x[i].1 -= t.1;
            }
            x[i] = div(x[i], m[i * n + i]);
        }
        let norm = x.iter().map(|c| c.0 * c.0 + c.1 * c.1).sum::<f64>().sqrt();
        x.into_iter().map(|c| (c.0 / norm, c.1 / norm)).collect()
    };
    let b = vec![(1.0, 0.0); n];
    let x = solve(&b);
    solve(&x)
}

/// The largest |(A·v − λ·v)ᵢ| of the real n×n matrix `a` (row-major) and a complex pair
/// (λ, v): how far (λ, v) is from an eigenpair (the tests' check; NaN if any entry is).
#[cfg(test)]
pub(crate) fn residual(a: &[f64], n: usize, lambda: Complex, v: &[Complex]) -> f64 {
    (0..n)
        .map(|i| {
            let (mut re, mut im) = (
                -lambda.0 * v[i].0 + lambda.1 * v[i].1,
                -lambda.0 * v[i].1 - lambda.1 * v[i].0,
            );
            for j in 0..n {
                re += a[i * n + j] * v[j].0;
                im += a[i * n + j] * v[j].1;
            }
            re.hypot(im)
        })
        // A NaN entry makes the whole residual NaN, so that no bound passes it.
        .fold(0.0, |m: f64, r| if r > m || r.is_nan() { r } else { m })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Backward-stable QR on balanced matrices: eigenvalues to ~1e-12 of the spectral scale.
    const AGREEMENT: f64 = 1e-10;

    fn sorted(mut v: Vec<Complex>) -> Vec<Complex> {
        v.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        v
    }

    #[test]
    fn known_spectra() {
        // Rotation-scaling block and a triangular part: eigenvalues 1 ± 2i, 3, −4.
        let mut a = vec![
            1.0, -2.0, 5.0, 7.0, //
            2.0, 1.0, -1.0, 0.5, //
            0.0, 0.0, 3.0, 9.0, //
            0.0, 0.0, 0.0, -4.0,
        ];
        let e = sorted(eigenvalues_in_place(&mut a, 4).unwrap());
        let expect = [(-4.0, 0.0), (1.0, -2.0), (1.0, 2.0), (3.0, 0.0)];
        for (x, y) in e.iter().zip(expect) {
            assert!(
                (x.0 - y.0).abs() < AGREEMENT && (x.1 - y.1).abs() < AGREEMENT,
                "{e:?}"
            );
        }
    }

    #[test]
    fn zero_rows_and_columns_keep_the_spectrum() {
        // A zero off-diagonal row and column (a coordinate without stiffness, a free rigid-body
        // motion): balancing leaves them alone, the reduction and QR split there.
        let n = 9;
        let mut state: u64 = 0x1234_5678_9abc_def0;
        let mut next = || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1);
            ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let mut a: Vec<f64> = (0..n * n).map(|_| next()).collect();
        for j in 0..n {
            if j != 2 {
                a[2 * n + j] = 0.0;
            }
            if j != 5 {
                a[j * n + 5] = 0.0;
            }
        }
        let reference = faer_reference(&a, n);
        let ours = sorted(eigenvalues_in_place(&mut a.clone(), n).unwrap());
        assert_eq!(ours.len(), n);
        for (x, y) in ours.iter().zip(&reference) {
            assert!((x.0 - y.0).hypot(x.1 - y.1) < AGREEMENT, "{x:?} vs {y:?}");
        }
    }

    /// faer's eigenvalues of the row-major n×n `a`, sorted.
    fn faer_reference(a: &[f64], n: usize) -> Vec<(f64, f64)> {
        let m = faer::Mat::from_fn(n, n, |i, j| a[i * n + j]);
        sorted(
            m.eigenvalues()
                .unwrap()
                .into_iter()
                .map(|c| (c.re, c.im))
                .collect(),
        )
    }

    #[test]
    fn agrees_with_faer_on_random_matrices() {
        // A deterministic LCG: no RNG dependency in the library.
        let mut state: u64 = 0x5241_494c_4459_4e00;
        let mut next = || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1);
            ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        for n in [1usize, 2, 3, 7, 14, 18, 34] {
            let a: Vec<f64> = (0..n * n).map(|_| next()).collect();
            let reference = faer_reference(&a, n);
            let mut work = a.clone();
            let ours = sorted(eigenvalues_in_place(&mut work, n).unwrap());
            let scale = reference.iter().fold(1.0_f64, |m, c| m.max(c.0.hypot(c.1)));
            for (x, y) in ours.iter().zip(&reference) {
                assert!(
                    (x.0 - y.0).hypot(x.1 - y.1) < AGREEMENT * scale,
                    "n = {n}: {x:?} vs {y:?}"
                );
            }
            // Inverse iteration returns an eigenvector: ‖A v − λ v‖ small.
            let lambda = ours[n - 1];
            let v = inverse_iteration(&a, n, lambda);
            let worst = residual(&a, n, lambda, &v);
            assert!(worst < 1e-8 * scale, "n = {n}: residual {worst}");
        }
    }
}
