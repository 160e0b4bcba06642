//! Eigenvalues of a small dense real matrix, fast: balancing, reduction to upper Hessenberg form
//! by stabilised elementary similarity transformations, and the Francis double-shift QR
//! iteration — EISPACK's `balanc`/`elmhes`/`hqr` as given in Press et al., *Numerical Recipes*
//! (2nd ed., §11.5–11.6).
//!
//! The state matrices of rail vehicles are small (14 to 34 rows) and solved thousands of times in
//! a root locus or a critical-speed search; this allocation-free path is several times faster
//! there than a general blocked eigensolver. Eigenvectors, when needed, come from
//! [`inverse_iteration`]. Results are cross-checked against faer's solver in the tests.

use crate::modal::Complex;

/// Iterations allowed per eigenvalue before the QR sweep gives up (EISPACK uses 30).
const MAX_ITERATIONS: usize = 30;

/// Balance `a` (n×n, row-major) in place by powers of 2 so rows and columns have similar norms
/// (Parlett–Reinsch). Eigenvalues are unchanged; their sensitivity to rounding drops.
fn balance(a: &mut [f64], n: usize) {
    const RADIX: f64 = 2.0;
    let sqrdx = RADIX * RADIX;
    let mut done = false;
    while !done {
        done = true;
        for i in 0..n {
            let (mut c, mut r) = (0.0, 0.0);
            for j in 0..n {
                if j != i {
                    c += a[j * n + i].abs();
                    r += a[i * n + j].abs();
                }
            }
            if c > 0.0 && r > 0.0 {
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
                if (c + r) / f < 0.95 * s {
                    done = false;
                    let g = 1.0 / f;
                    for j in 0..n {
                        a[i * n + j] *= g;
                    }
                    for j in 0..n {
                        a[j * n + i] *= f;
                    }
                }
            }
        }
    }
}

/// Reduce to upper Hessenberg form by Gaussian elimination with pivoting (similarity
/// transformations); entries below the subdiagonal are set to zero.
fn hessenberg(a: &mut [f64], n: usize) {
    for m in 1..n.saturating_sub(1) {
        let mut x: f64 = 0.0;
        let mut i = m;
        for j in m..n {
            if a[j * n + m - 1].abs() > x.abs() {
                x = a[j * n + m - 1];
                i = j;
            }
        }
        if i != m {
            for j in (m - 1)..n {
                a.swap(i * n + j, m * n + j);
            }
            for j in 0..n {
                a.swap(j * n + i, j * n + m);
            }
        }
        if x != 0.0 {
            for i in (m + 1)..n {
                let mut y = a[i * n + m - 1];
                if y != 0.0 {
                    y /= x;
                    a[i * n + m - 1] = y;
                    for j in m..n {
                        a[i * n + j] -= y * a[m * n + j];
                    }
                    for j in 0..n {
                        a[j * n + m] += y * a[j * n + i];
                    }
                }
            }
        }
    }
    for i in 2..n {
        for j in 0..i - 1 {
            a[i * n + j] = 0.0;
        }
    }
}

/// The eigenvalues of the real n×n matrix `a` (row-major, overwritten), or `None` if the QR
/// iteration does not converge. Complex pairs are adjacent, positive imaginary part second.
#[must_use]
#[allow(
    clippy::float_cmp,
    clippy::many_single_char_names,
    clippy::too_many_lines
)]
pub fn eigenvalues_in_place(a: &mut [f64], n: usize) -> Option<Vec<Complex>> {
    assert_eq!(a.len(), n * n, "a must be n×n");
    balance(a, n);
    hessenberg(a, n);
    let mut wr = vec![0.0; n];
    let mut wi = vec![0.0; n];
    let mut anorm = 0.0;
    for i in 0..n {
        for j in i.saturating_sub(1)..n {
            anorm += a[i * n + j].abs();
        }
    }
    // Indices are signed to follow the published algorithm's loops closely.
    let mut nn = n as isize - 1;
    let mut t = 0.0;
    let idx = |i: isize, j: isize| i as usize * n + j as usize;
    while nn >= 0 {
        let mut its = 0;
        loop {
            // Look for a single small subdiagonal element.
            let mut l = nn;
            while l >= 1 {
                let mut s = a[idx(l - 1, l - 1)].abs() + a[idx(l, l)].abs();
                if s == 0.0 {
                    s = anorm;
                }
                // Deflation test: the subdiagonal entry is negligible against its neighbours.
                if a[idx(l, l - 1)].abs() + s == s {
                    a[idx(l, l - 1)] = 0.0;
                    break;
                }
                l -= 1;
            }
            let mut x = a[idx(nn, nn)];
            if l == nn {
                wr[nn as usize] = x + t;
                wi[nn as usize] = 0.0;
                nn -= 1;
                break;
            }
            let mut y = a[idx(nn - 1, nn - 1)];
            let mut w = a[idx(nn, nn - 1)] * a[idx(nn - 1, nn)];
            if l == nn - 1 {
                let p = 0.5 * (y - x);
                let q = p * p + w;
                let mut z = q.abs().sqrt();
                x += t;
                let (i1, i0) = (nn as usize, nn as usize - 1);
                if q >= 0.0 {
                    z = p + z.copysign(p);
                    wr[i0] = x + z;
                    wr[i1] = if z != 0.0 { x - w / z } else { x + z };
                    wi[i0] = 0.0;
                    wi[i1] = 0.0;
                } else {
                    wr[i0] = x + p;
                    wr[i1] = x + p;
                    wi[i0] = -z;
                    wi[i1] = z;
                }
                nn -= 2;
                break;
            }
            if its == MAX_ITERATIONS {
                return None;
            }
            if its == 10 || its == 20 {
                // Exceptional shift.
                t += x;
                for i in 0..=nn {
                    a[idx(i, i)] -= x;
                }
                let s = a[idx(nn, nn - 1)].abs() + a[idx(nn - 1, nn - 2)].abs();
                x = 0.75 * s;
                y = x;
                w = -0.4375 * s * s;
            }
            its += 1;
            // Form the shift and look for two consecutive small subdiagonal elements.
            let mut m = nn - 2;
            let (mut p, mut q, mut r);
            loop {
                let z = a[idx(m, m)];
                r = x - z;
                let s = y - z;
                p = (r * s - w) / a[idx(m + 1, m)] + a[idx(m, m + 1)];
                q = a[idx(m + 1, m + 1)] - z - r - s;
                r = a[idx(m + 2, m + 1)];
                let s = p.abs() + q.abs() + r.abs();
                p /= s;
                q /= s;
                r /= s;
                if m == l {
                    break;
                }
                let u = a[idx(m, m - 1)].abs() * (q.abs() + r.abs());
                let v =
                    p.abs() * (a[idx(m - 1, m - 1)].abs() + z.abs() + a[idx(m + 1, m + 1)].abs());
                if u + v == v {
                    break;
                }
                m -= 1;
            }
            for i in (m + 2)..=nn {
                a[idx(i, i - 2)] = 0.0;
                if i != m + 2 {
                    a[idx(i, i - 3)] = 0.0;
                }
            }
            // Double QR step on rows l..nn and columns m..nn.
            let mut k = m;
            while k < nn {
                if k != m {
                    p = a[idx(k, k - 1)];
                    q = a[idx(k + 1, k - 1)];
                    r = if k != nn - 1 {
                        a[idx(k + 2, k - 1)]
                    } else {
                        0.0
                    };
                    x = p.abs() + q.abs() + r.abs();
                    if x != 0.0 {
                        p /= x;
                        q /= x;
                        r /= x;
                    }
                }
                let s = (p * p + q * q + r * r).sqrt().copysign(p);
                if s != 0.0 {
                    if k == m {
                        if l != m {
                            a[idx(k, k - 1)] = -a[idx(k, k - 1)];
                        }
                    } else {
                        a[idx(k, k - 1)] = -s * x;
                    }
                    p += s;
                    x = p / s;
                    y = q / s;
                    let z = r / s;
                    q /= p;
                    r /= p;
                    // Row update on rows k, k+1 (, k+2), columns k..=nn: disjoint row slices
                    // so the loop runs without bounds checks.
                    let (ku, nu) = (k as usize, nn as usize);
                    let (head, tail) = a.split_at_mut((ku + 1) * n);
                    let row_k = &mut head[ku * n + ku..ku * n + nu + 1];
                    if k != nn - 1 {
                        let (r1, r2) = tail.split_at_mut(n);
                        let row_k1 = &mut r1[ku..=nu];
                        let row_k2 = &mut r2[ku..=nu];
                        for ((a0, a1), a2) in row_k.iter_mut().zip(row_k1).zip(row_k2) {
                            let pp = *a0 + q * *a1 + r * *a2;
                            *a2 -= pp * z;
                            *a1 -= pp * y;
                            *a0 -= pp * x;
                        }
                    } else {
                        let row_k1 = &mut tail[ku..=nu];
                        for (a0, a1) in row_k.iter_mut().zip(row_k1) {
                            let pp = *a0 + q * *a1;
                            *a1 -= pp * y;
                            *a0 -= pp * x;
                        }
                    }
                    let mmin = if nn < k + 3 { nn } else { k + 3 };
                    let ku = k as usize;
                    if k != nn - 1 {
                        for row in a[l as usize * n..(mmin as usize + 1) * n].chunks_exact_mut(n) {
                            let c = &mut row[ku..ku + 3];
                            let pp = x * c[0] + y * c[1] + z * c[2];
                            c[2] -= pp * r;
                            c[1] -= pp * q;
                            c[0] -= pp;
                        }
                    } else {
                        for row in a[l as usize * n..(mmin as usize + 1) * n].chunks_exact_mut(n) {
                            let c = &mut row[ku..ku + 2];
                            let pp = x * c[0] + y * c[1];
                            c[1] -= pp * q;
                            c[0] -= pp;
                        }
                    }
                }
                k += 1;
            }
            if l >= nn - 1 {
                break;
            }
        }
    }
    Some(wr.into_iter().zip(wi).collect())
}

/// An eigenvector of the real n×n matrix `a` (row-major) for the eigenvalue estimate `mu`, by
/// inverse iteration: solve (A − μI)·x = b by complex Gaussian elimination with partial
/// pivoting, twice, and normalise to unit 2-norm.
#[must_use]
pub fn inverse_iteration(a: &[f64], n: usize, mu: Complex) -> Vec<Complex> {
    // Perturb μ by a relative 1e-10 so A − μI is not exactly singular.
    let scale = a
        .iter()
        .fold(0.0_f64, |m, x| m.max(x.abs()))
        .max(f64::MIN_POSITIVE);
    let shift = (mu.0 + 1e-10 * scale, mu.1 + 1e-10 * scale);
    let mut m: Vec<Complex> = a.iter().map(|&x| (x, 0.0)).collect();
    for i in 0..n {
        m[i * n + i].0 -= shift.0;
        m[i * n + i].1 -= shift.1;
    }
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
            let m = faer::Mat::from_fn(n, n, |i, j| a[i * n + j]);
            let reference = sorted(
                m.eigenvalues()
                    .unwrap()
                    .into_iter()
                    .map(|c| (c.re, c.im))
                    .collect(),
            );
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
            for i in 0..n {
                let (mut re, mut im) = (
                    -lambda.0 * v[i].0 + lambda.1 * v[i].1,
                    -lambda.0 * v[i].1 - lambda.1 * v[i].0,
                );
                for j in 0..n {
                    re += a[i * n + j] * v[j].0;
                    im += a[i * n + j] * v[j].1;
                }
                assert!(re.hypot(im) < 1e-8 * scale, "n = {n}: residual {re} {im}");
            }
        }
    }
}
