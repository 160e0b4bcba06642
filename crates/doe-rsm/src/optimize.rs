//! Optimum of a fitted first- or second-order surface within the design region, and canonical
//! analysis of its quadratic form.
//!
//! # Formulas
//! A surface of degree ≤ 2 in the coded factors is written (freight paper eq. 8–9)
//! ```text
//! y(x) = c + gᵀx + xᵀBx,   B_jj = β_jj,  B_ij = B_ji = β_ij/2
//! ```
//! Regions: the box [−a, a]^k (default a = α; the paper's maxima sit on its corner) or the ball
//! ‖x‖ ≤ a. Maximising y is minimising h(x) = −y(x) (and minimising y is minimising y).
//!
//! * **Exact, box** (KKT / active-face enumeration; Nocedal & Wright, *Numerical Optimization*,
//!   §16.5): every point of a box lies in the relative interior of exactly one face (each
//!   coordinate at −a, free, or +a). The global minimum of h is a stationary point of h on its
//!   face: 2B_FF·x_F = −(g_F + 2B_F,A·x_A). All 3^k faces are enumerated (k ≤ 10); a face with a
//!   singular system holds no isolated minimum that a smaller face does not also hold.
//! * **Exact, ball** (trust-region subproblem; Moré & Sorensen 1983, Nocedal & Wright §4.3): with
//!   H = ∇²h = QΛQᵀ, the minimiser is x(λ) = −(H + λI)⁻¹∇h(0) for the λ ≥ max(0, −λ_min) with
//!   λ·(a − ‖x(λ)‖) = 0, found by bisection on ‖x(λ)‖ = a; the hard case adds a multiple of the
//!   eigenvector of λ_min.
//! * **Interior point** (log barrier with Newton steps; Boyd & Vandenberghe, *Convex
//!   Optimization*, §11.3 — the paper's method): minimise h(x) − μ·Σ ln(slack) for μ = μ0,
//!   μ0/10, … from the centre; slacks a ∓ x_i (box) or a² − ‖x‖² (ball). A Hessian that is not
//!   positive definite is shifted until it is (a local method for indefinite surfaces: it finds a
//!   local optimum, which the exact methods check).
//! * **Canonical analysis** (Myers et al., *Response Surface Methodology*, §6.3): stationary point
//!   x_s = −½B⁻¹g, eigenvalues of B; all < 0 maximum, all > 0 minimum, mixed signs saddle.

use crate::error::{DoeRsmError, Result};
use crate::regression::Regression;

/// An eigenvalue of B smaller than this fraction of the largest |eigenvalue| (or absolutely, for
/// B = 0) counts as zero: the surface is a ridge in that direction.
pub const EIGEN_ZERO: f64 = 1e-10;
/// A face's stationary point counts as inside the box when |x_i| ≤ a·(1 + this): a few ulps of
/// the dense solve.
const FACE_SLACK: f64 = 1e-12;
/// A pivot below this fraction of the largest entry makes a face's system singular (no isolated
/// stationary point on that face).
const SINGULAR_PIVOT: f64 = 1e-12;
/// The gradient is orthogonal to λ_min's eigenspace (the trust-region hard case) when its
/// component there is below this fraction of ‖g‖: rounding of the eigenvector products.
const HARD_CASE: f64 = 1e-14;
/// Newton iterations stop when the decrement λ²/2 falls below this, per barrier stage.
const NEWTON_TOLERANCE: f64 = 1e-12;
/// Barrier stages end when the duality-gap bound m·μ is below this, relative to max(1, |h|).
pub const BARRIER_GAP: f64 = 1e-10;

/// Maximise or minimise.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sense {
    /// Largest y.
    Maximize,
    /// Smallest y.
    Minimize,
}

/// The region of the coded factors to search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Region {
    /// The box [−a, a]^k, a [-] > 0.
    Box(f64),
    /// The ball ‖x‖ ≤ a, a [-] > 0.
    Sphere(f64),
}

impl Region {
    fn size(self) -> f64 {
        match self {
            Region::Box(a) | Region::Sphere(a) => a,
        }
    }
}

/// y(x) = c + gᵀx + xᵀBx in coded units.
#[derive(Debug, Clone, PartialEq)]
pub struct QuadraticSurface {
    /// Constant c, in response units.
    pub constant: f64,
    /// Linear coefficients g, one per factor.
    pub linear: Vec<f64>,
    /// Symmetric B, row-major k×k.
    pub quadratic: Vec<f64>,
}

/// An optimum found by a method.
#[derive(Debug, Clone, PartialEq)]
pub struct Optimum {
    /// The coded point x* [-].
    pub coded: Vec<f64>,
    /// y(x*), in response units.
    pub value: f64,
    /// Newton iterations (interior point) or faces/λ steps examined (exact).
    pub iterations: usize,
    /// Whether the method met its tolerance (always true for the exact box method).
    pub converged: bool,
}

/// The nature of a stationary point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StationaryKind {
    /// All eigenvalues of B < 0.
    Maximum,
    /// All eigenvalues of B > 0.
    Minimum,
    /// Eigenvalues of both signs.
    Saddle,
    /// Some eigenvalue is zero: a ridge (or a plane, for a first-order surface).
    Ridge,
}

/// Canonical analysis of a quadratic surface.
#[derive(Debug, Clone, PartialEq)]
pub struct Canonical {
    /// Stationary point x_s = −½B⁻¹g (`None` when B is singular).
    pub stationary_point: Option<Vec<f64>>,
    /// y(x_s), when it exists.
    pub stationary_value: Option<f64>,
    /// Eigenvalues of B, ascending.
    pub eigenvalues: Vec<f64>,
    /// Eigenvectors (column j belongs to eigenvalue j), row-major k×k.
    pub eigenvectors: Vec<f64>,
    /// Maximum, minimum, saddle or ridge.
    pub kind: StationaryKind,
}

impl QuadraticSurface {
    /// The surface of a fitted regression (terms of degree ≤ 2).
    ///
    /// # Errors
    /// [`DoeRsmError::NotQuadratic`] naming a term of degree > 2.
    pub fn from_regression(fit: &Regression) -> Result<Self> {
        let k = fit.model().factors().len();
        let mut s = Self {
            constant: 0.0,
            linear: vec![0.0; k],
            quadratic: vec![0.0; k * k],
        };
        for (t, c) in fit.model().terms().iter().zip(fit.coefficients()) {
            let b = c.estimate;
            match t.factors() {
                [] => s.constant += b,
                [(j, 1)] => s.linear[*j] += b,
                [(j, 2)] => s.quadratic[j * k + j] += b,
                [(i, 1), (j, 1)] => {
                    s.quadratic[i * k + j] += 0.5 * b;
                    s.quadratic[j * k + i] += 0.5 * b;
                }
                _ => return Err(DoeRsmError::NotQuadratic(c.term.clone())),
            }
        }
        Ok(s)
    }

    /// Number of factors k.
    pub fn factors(&self) -> usize {
        self.linear.len()
    }

    /// y(x).
    pub fn value(&self, x: &[f64]) -> f64 {
        let k = self.factors();
        let mut v = self.constant;
        for i in 0..k {
            v += self.linear[i] * x[i];
            for j in 0..k {
                v += x[i] * self.quadratic[i * k + j] * x[j];
            }
        }
        v
    }

    /// ∇y(x) = g + 2Bx.
    pub fn gradient(&self, x: &[f64]) -> Vec<f64> {
        let k = self.factors();
        (0..k)
            .map(|i| {
                self.linear[i]
                    + 2.0
                        * (0..k)
                            .map(|j| self.quadratic[i * k + j] * x[j])
                            .sum::<f64>()
            })
            .collect()
    }

    /// Canonical analysis: stationary point, eigenvalues and kind.
    pub fn canonical(&self) -> Canonical {
        let k = self.factors();
        let (values, vectors) = symmetric_eigen(&self.quadratic, k);
        let scale = values.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let zero = |v: f64| v.abs() <= EIGEN_ZERO * scale.max(f64::MIN_POSITIVE) || scale == 0.0;
        let kind = if values.iter().any(|&v| zero(v)) {
            StationaryKind::Ridge
        } else if values.iter().all(|&v| v < 0.0) {
            StationaryKind::Maximum
        } else if values.iter().all(|&v| v > 0.0) {
            StationaryKind::Minimum
        } else {
            StationaryKind::Saddle
        };
        let stationary_point = (kind != StationaryKind::Ridge).then(|| {
            // x_s = −½ Q Λ⁻¹ Qᵀ g
            let w: Vec<f64> = (0..k)
                .map(|j| {
                    (0..k)
                        .map(|i| vectors[i * k + j] * self.linear[i])
                        .sum::<f64>()
                        / values[j]
                })
                .collect();
            (0..k)
                .map(|i| -0.5 * (0..k).map(|j| vectors[i * k + j] * w[j]).sum::<f64>())
                .collect::<Vec<f64>>()
        });
        Canonical {
            stationary_value: stationary_point.as_ref().map(|x| self.value(x)),
            stationary_point,
            eigenvalues: values,
            eigenvectors: vectors,
            kind,
        }
    }

    /// The global optimum on the region by the exact method for quadratics (module docs).
    ///
    /// # Errors
    /// [`DoeRsmError::InvalidRegion`] for a size that is not finite and > 0.
    ///
    /// # Examples
    /// ```
    /// use raildyn_doe_rsm::{QuadraticSurface, Region, Sense};
    /// // Table 6's reduced surface: 0.532843 + 0.041371·x1 + 0.071462·x3 on [−α, α]³.
    /// let s = QuadraticSurface { constant: 0.532843, linear: vec![0.041371, 0.0, 0.071462],
    ///                            quadratic: vec![0.0; 9] };
    /// let a = 8f64.powf(0.25);
    /// let opt = s.optimize_exact(Region::Box(a), Sense::Maximize)?;
    /// assert!((opt.value - 0.723).abs() < 5e-4); // Table 9
    /// # Ok::<(), raildyn_doe_rsm::DoeRsmError>(())
    /// ```
    pub fn optimize_exact(&self, region: Region, sense: Sense) -> Result<Optimum> {
        check_region(region)?;
        let sign = match sense {
            Sense::Maximize => -1.0,
            Sense::Minimize => 1.0,
        };
        // h = sign·y: minimise h.
        let h = QuadraticSurface {
            constant: sign * self.constant,
            linear: self.linear.iter().map(|v| sign * v).collect(),
            quadratic: self.quadratic.iter().map(|v| sign * v).collect(),
        };
        let (mut x, iterations) = match region {
            Region::Box(a) => h.box_minimum(a),
            Region::Sphere(a) => h.ball_minimum(a),
        };
        // A factor the surface does not depend on (g_j = 0 and row j of B zero) is left at the
        // centre rather than at an arbitrary vertex: every value of it is optimal.
        let k = self.factors();
        for (j, xj) in x.iter_mut().enumerate() {
            if self.linear[j] == 0.0 && (0..k).all(|i| self.quadratic[j * k + i] == 0.0) {
                *xj = 0.0;
            }
        }
        Ok(Optimum {
            value: self.value(&x),
            coded: x,
            iterations,
            converged: true,
        })
    }

    fn box_minimum(&self, a: f64) -> (Vec<f64>, usize) {
        let k = self.factors();
        let mut best: Option<(f64, Vec<f64>)> = None;
        let faces = 3usize.pow(k as u32);
        for face in 0..faces {
            // state per coordinate: 0 = −a, 1 = free, 2 = +a
            let mut code = face;
            let mut state = vec![0u8; k];
            for s in &mut state {
                *s = (code % 3) as u8;
                code /= 3;
            }
            let free: Vec<usize> = (0..k).filter(|&i| state[i] == 1).collect();
            let mut x: Vec<f64> = state
                .iter()
                .map(|&s| match s {
                    0 => -a,
                    2 => a,
                    _ => 0.0,
                })
                .collect();
            if !free.is_empty() {
                let m = free.len();
                let mut mat = vec![0.0; m * m];
                let mut rhs = vec![0.0; m];
                for (r, &i) in free.iter().enumerate() {
                    rhs[r] = -self.linear[i];
                    for (j, &xj) in x.iter().enumerate() {
                        let b = 2.0 * self.quadratic[i * k + j];
                        match free.iter().position(|&f| f == j) {
                            Some(c) => mat[r * m + c] = b,
                            None => rhs[r] -= b * xj,
                        }
                    }
                }
                let Some(sol) = solve_dense(mat, rhs, m) else {
                    continue;
                };
                if sol.iter().any(|v| v.abs() > a * (1.0 + FACE_SLACK)) {
                    continue;
                }
                for (&i, v) in free.iter().zip(sol) {
                    x[i] = v;
                }
            }
            let v = self.value(&x);
            if best.as_ref().is_none_or(|(b, _)| v < *b) {
                best = Some((v, x));
            }
        }
        // The 2^k vertices are always candidates, so `best` is set.
        (best.map(|b| b.1).unwrap_or_else(|| vec![0.0; k]), faces)
    }

    fn ball_minimum(&self, a: f64) -> (Vec<f64>, usize) {
        let k = self.factors();
        // h = c + gᵀx + ½xᵀHx with H = 2B.
        let hess: Vec<f64> = self.quadratic.iter().map(|v| 2.0 * v).collect();
        let (lam, q) = symmetric_eigen(&hess, k);
        let gq: Vec<f64> = (0..k)
            .map(|j| (0..k).map(|i| q[i * k + j] * self.linear[i]).sum())
            .collect();
        let x_of = |shift: f64| -> Vec<f64> {
            let w: Vec<f64> = (0..k).map(|j| -gq[j] / (lam[j] + shift)).collect();
            (0..k)
                .map(|i| (0..k).map(|j| q[i * k + j] * w[j]).sum())
                .collect()
        };
        let norm = |x: &[f64]| x.iter().map(|v| v * v).sum::<f64>().sqrt();
        let scale = lam
            .iter()
            .fold(0.0_f64, |m, v| m.max(v.abs()))
            .max(f64::MIN_POSITIVE);
        let lmin = lam[0];
        if lmin > EIGEN_ZERO * scale {
            let x = x_of(0.0);
            if norm(&x) <= a {
                return (x, 1);
            }
        }
        let low = (-lmin).max(0.0);
        let gnorm = norm(&gq);
        // The hard case: g has no component along λ_min's eigenvectors.
        let along_min: f64 = (0..k)
            .filter(|&j| (lam[j] - lmin).abs() <= EIGEN_ZERO * scale)
            .map(|j| gq[j] * gq[j])
            .sum::<f64>()
            .sqrt();
        if along_min <= HARD_CASE * gnorm.max(f64::MIN_POSITIVE) || gnorm == 0.0 {
            let w: Vec<f64> = (0..k)
                .map(|j| {
                    if (lam[j] - lmin).abs() <= EIGEN_ZERO * scale {
                        0.0
                    } else {
                        -gq[j] / (lam[j] - lmin)
                    }
                })
                .collect();
            let mut x: Vec<f64> = (0..k)
                .map(|i| (0..k).map(|j| q[i * k + j] * w[j]).sum())
                .collect();
            let r = norm(&x);
            if r <= a && lmin <= EIGEN_ZERO * scale {
                let tau = (a * a - r * r).max(0.0).sqrt();
                // Both signs of the eigenvector give a minimiser of the same h: take the one
                // that does not decrease xᵀv (deterministic choice).
                for i in 0..k {
                    x[i] += tau * q[i * k];
                }
                return (x, 1);
            }
        }
        // Bisection on ‖x(λ)‖ = a over λ ∈ (low, high]: ‖x(λ)‖ decreases in λ.
        let mut lo = low;
        let mut hi = low + gnorm / a + scale;
        let mut it = 0;
        while norm(&x_of(hi)) > a {
            hi *= 2.0;
            it += 1;
        }
        for _ in 0..200 {
            it += 1;
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if norm(&x_of(mid)) > a {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        (x_of(hi), it)
    }

    /// The optimum on the region by the log-barrier interior-point method with Newton steps
    /// (module docs), from the centre x = 0.
    ///
    /// # Errors
    /// [`DoeRsmError::InvalidRegion`] for a size that is not finite and > 0.
    pub fn optimize_interior_point(&self, region: Region, sense: Sense) -> Result<Optimum> {
        check_region(region)?;
        let k = self.factors();
        let sign = match sense {
            Sense::Maximize => -1.0,
            Sense::Minimize => 1.0,
        };
        let a = region.size();
        let constraints = match region {
            Region::Box(_) => 2 * k,
            Region::Sphere(_) => 1,
        } as f64;
        let feasible = |x: &[f64]| match region {
            Region::Box(_) => x.iter().all(|v| v.abs() < a),
            Region::Sphere(_) => x.iter().map(|v| v * v).sum::<f64>() < a * a,
        };
        let barrier_value = |x: &[f64], mu: f64| -> f64 {
            let b = match region {
                Region::Box(_) => x.iter().map(|v| (a - v).ln() + (a + v).ln()).sum::<f64>(),
                Region::Sphere(_) => (a * a - x.iter().map(|v| v * v).sum::<f64>()).ln(),
            };
            sign * self.value(x) - mu * b
        };
        let mut x = vec![0.0; k];
        let scale = self
            .linear
            .iter()
            .chain(&self.quadratic)
            .fold(0.0_f64, |m, v| m.max(v.abs()))
            .max(f64::MIN_POSITIVE);
        let mut mu = scale * a;
        let mut iterations = 0;
        let mut converged = false;
        for _stage in 0..60 {
            for _ in 0..100 {
                iterations += 1;
                let g0 = self.gradient(&x);
                let mut grad: Vec<f64> = g0.iter().map(|v| sign * v).collect();
                let mut hess: Vec<f64> = self.quadratic.iter().map(|v| 2.0 * sign * v).collect();
                match region {
                    Region::Box(_) => {
                        for i in 0..k {
                            let (u, l) = (a - x[i], a + x[i]);
                            grad[i] += mu * (1.0 / u - 1.0 / l);
                            hess[i * k + i] += mu * (1.0 / (u * u) + 1.0 / (l * l));
                        }
                    }
                    Region::Sphere(_) => {
                        let s = a * a - x.iter().map(|v| v * v).sum::<f64>();
                        for i in 0..k {
                            grad[i] += mu * 2.0 * x[i] / s;
                            for j in 0..k {
                                let d = if i == j { 2.0 / s } else { 0.0 };
                                hess[i * k + j] += mu * (d + 4.0 * x[i] * x[j] / (s * s));
                            }
                        }
                    }
                }
                let step = newton_step(&hess, &grad, k);
                let decrement: f64 = -grad.iter().zip(&step).map(|(g, s)| g * s).sum::<f64>();
                if decrement / 2.0 <= NEWTON_TOLERANCE * scale.max(1e-300) {
                    break;
                }
                // Backtracking line search, staying strictly inside.
                let f0 = barrier_value(&x, mu);
                let mut t = 1.0;
                let mut moved = false;
                for _ in 0..60 {
                    let trial: Vec<f64> = x.iter().zip(&step).map(|(v, s)| v + t * s).collect();
                    if feasible(&trial) && barrier_value(&trial, mu) <= f0 - 0.25 * t * decrement {
                        x = trial;
                        moved = true;
                        break;
                    }
                    t *= 0.5;
                }
                if !moved {
                    break;
                }
            }
            if constraints * mu <= BARRIER_GAP * self.value(&x).abs().max(1.0) {
                converged = true;
                break;
            }
            mu *= 0.1;
        }
        Ok(Optimum {
            value: self.value(&x),
            coded: x,
            iterations,
            converged,
        })
    }
}

fn check_region(region: Region) -> Result<()> {
    let a = region.size();
    if a.is_finite() && a > 0.0 {
        Ok(())
    } else {
        Err(DoeRsmError::InvalidRegion(a))
    }
}

/// Newton step −(H + τI)⁻¹g with the smallest τ ≥ 0 (from 0, then growing) that makes the
/// Cholesky factorisation succeed.
fn newton_step(hess: &[f64], grad: &[f64], k: usize) -> Vec<f64> {
    let diag_scale = (0..k)
        .fold(0.0_f64, |m, i| m.max(hess[i * k + i].abs()))
        .max(1e-300);
    let mut tau = 0.0;
    loop {
        let mut m = hess.to_vec();
        for i in 0..k {
            m[i * k + i] += tau;
        }
        if let Some(l) = cholesky(&m, k) {
            // Solve L Lᵀ s = −g.
            let mut y = vec![0.0; k];
            for i in 0..k {
                let s: f64 = (0..i).map(|j| l[i * k + j] * y[j]).sum();
                y[i] = (-grad[i] - s) / l[i * k + i];
            }
            let mut s = vec![0.0; k];
            for i in (0..k).rev() {
                let t: f64 = (i + 1..k).map(|j| l[j * k + i] * s[j]).sum();
                s[i] = (y[i] - t) / l[i * k + i];
            }
            return s;
        }
        tau = if tau == 0.0 {
            1e-8 * diag_scale
        } else {
            tau * 10.0
        };
    }
}

fn cholesky(m: &[f64], k: usize) -> Option<Vec<f64>> {
    let mut l = vec![0.0; k * k];
    for i in 0..k {
        for j in 0..=i {
            let s: f64 = m[i * k + j] - (0..j).map(|p| l[i * k + p] * l[j * k + p]).sum::<f64>();
            if i == j {
                if s.is_nan() || s <= 0.0 {
                    return None;
                }
                l[i * k + i] = s.sqrt();
            } else {
                l[i * k + j] = s / l[j * k + j];
            }
        }
    }
    Some(l)
}

/// Gaussian elimination with partial pivoting; `None` if singular (relative pivot ≤
/// [`SINGULAR_PIVOT`]) or if an entry or the solution is NaN or infinite.
fn solve_dense(mut a: Vec<f64>, mut b: Vec<f64>, m: usize) -> Option<Vec<f64>> {
    // A NaN or infinite entry makes no pivot test meaningful (the max fold would skip a NaN).
    if a.iter().chain(&b).any(|v| !v.is_finite()) {
        return None;
    }
    let scale = a.iter().fold(0.0_f64, |s, v| s.max(v.abs()));
    if scale == 0.0 {
        return None;
    }
    for c in 0..m {
        let p = (c..m).max_by(|&i, &j| a[i * m + c].abs().total_cmp(&a[j * m + c].abs()))?;
        if a[p * m + c].abs() <= SINGULAR_PIVOT * scale {
            return None;
        }
        if p != c {
            for j in 0..m {
                a.swap(c * m + j, p * m + j);
            }
            b.swap(c, p);
        }
        for r in c + 1..m {
            let f = a[r * m + c] / a[c * m + c];
            for j in c..m {
                a[r * m + j] -= f * a[c * m + j];
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = vec![0.0; m];
    for r in (0..m).rev() {
        let s: f64 = (r + 1..m).map(|j| a[r * m + j] * x[j]).sum();
        x[r] = (b[r] - s) / a[r * m + r];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// Eigen-decomposition of a symmetric k×k matrix by cyclic Jacobi rotations (Golub & Van Loan,
/// §8.5): eigenvalues ascending, eigenvectors as columns (row-major).
pub(crate) fn symmetric_eigen(m: &[f64], k: usize) -> (Vec<f64>, Vec<f64>) {
    let mut a = m.to_vec();
    let mut v = vec![0.0; k * k];
    for i in 0..k {
        v[i * k + i] = 1.0;
    }
    for _sweep in 0..100 {
        let off: f64 = (0..k)
            .flat_map(|i| (0..k).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[i * k + j].powi(2))
            .sum();
        let total: f64 = a.iter().map(|x| x * x).sum();
        if off <= 1e-30 * total || off == 0.0 {
            break;
        }
        for p in 0..k {
            for q in p + 1..k {
                let apq = a[p * k + q];
                if apq == 0.0 {
                    continue;
                }
                let theta = (a[q * k + q] - a[p * k + p]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for r in 0..k {
                    let (arp, arq) = (a[r * k + p], a[r * k + q]);
                    a[r * k + p] = c * arp - s * arq;
                    a[r * k + q] = s * arp + c * arq;
                }
                for r in 0..k {
                    let (apr, aqr) = (a[p * k + r], a[q * k + r]);
                    a[p * k + r] = c * apr - s * aqr;
                    a[q * k + r] = s * apr + c * aqr;
                }
                for r in 0..k {
                    let (vrp, vrq) = (v[r * k + p], v[r * k + q]);
                    v[r * k + p] = c * vrp - s * vrq;
                    v[r * k + q] = s * vrp + c * vrq;
                }
            }
        }
    }
    let mut order: Vec<usize> = (0..k).collect();
    order.sort_by(|&i, &j| a[i * k + i].total_cmp(&a[j * k + j]));
    let values = order.iter().map(|&i| a[i * k + i]).collect();
    let mut vectors = vec![0.0; k * k];
    for (newj, &j) in order.iter().enumerate() {
        for r in 0..k {
            vectors[r * k + newj] = v[r * k + j];
        }
    }
    (values, vectors)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    /// Exact and interior-point optima agree to this (the barrier's final gap is 1e-10).
    const CROSS_CHECK: f64 = 1e-7;

    #[test]
    fn the_dense_solve_reports_a_nan_rather_than_solving_past_it() {
        let x = solve_dense(vec![2.0, 1.0, 1.0, 3.0], vec![3.0, 5.0], 2).expect("regular");
        assert!(
            (x[0] - 0.8).abs() < 1e-15 && (x[1] - 1.4).abs() < 1e-15,
            "{x:?}"
        );
        // The NaN sits off the pivot column: a max fold over |a| skips it, the pivots pass.
        assert_eq!(
            solve_dense(vec![2.0, f64::NAN, 1.0, 3.0], vec![3.0, 5.0], 2),
            None
        );
        assert_eq!(
            solve_dense(vec![2.0, 1.0, 1.0, 3.0], vec![f64::NAN, 5.0], 2),
            None
        );
        assert_eq!(
            solve_dense(vec![1.0, 2.0, 2.0, 4.0], vec![1.0, 1.0], 2),
            None
        );
    }

    fn random_surface(k: usize, seed: u64, concave: bool) -> QuadraticSurface {
        let mut r = SplitMix64::new(seed);
        let mut u = || 2.0 * r.next_f64() - 1.0;
        let linear: Vec<f64> = (0..k).map(|_| u()).collect();
        let mut m: Vec<f64> = (0..k * k).map(|_| u()).collect();
        let mut b = vec![0.0; k * k];
        for i in 0..k {
            for j in 0..k {
                b[i * k + j] = if concave {
                    // −MᵀM: negative semidefinite.
                    -(0..k).map(|p| m[p * k + i] * m[p * k + j]).sum::<f64>()
                        - if i == j { 0.1 } else { 0.0 }
                } else {
                    0.5 * (m[i * k + j] + m[j * k + i])
                };
            }
        }
        m.clear();
        QuadraticSurface {
            constant: u(),
            linear,
            quadratic: b,
        }
    }

    #[test]
    fn interior_point_matches_exact_on_concave_surfaces() {
        for seed in 0..20 {
            for k in [2, 3, 5] {
                let s = random_surface(k, seed, true);
                for region in [Region::Box(1.682), Region::Sphere(1.682)] {
                    let e = s.optimize_exact(region, Sense::Maximize).unwrap();
                    let ip = s.optimize_interior_point(region, Sense::Maximize).unwrap();
                    assert!(ip.converged);
                    assert!(
                        (e.value - ip.value).abs() <= CROSS_CHECK * e.value.abs().max(1.0),
                        "seed {seed} k {k} {region:?}: exact {} ip {}",
                        e.value,
                        ip.value
                    );
                }
            }
        }
    }

    /// On indefinite surfaces the exact optimum is never beaten by a local method, nor by any
    /// of a grid of feasible points.
    #[test]
    fn exact_is_global_on_indefinite_surfaces() {
        for seed in 0..10 {
            let s = random_surface(2, seed, false);
            for region in [Region::Box(1.0), Region::Sphere(1.0)] {
                let e = s.optimize_exact(region, Sense::Minimize).unwrap();
                let ip = s.optimize_interior_point(region, Sense::Minimize).unwrap();
                assert!(e.value <= ip.value + CROSS_CHECK);
                for i in 0..=40 {
                    for j in 0..=40 {
                        let x = [-1.0 + 0.05 * i as f64, -1.0 + 0.05 * j as f64];
                        let inside = match region {
                            Region::Box(_) => true,
                            Region::Sphere(a) => x[0].hypot(x[1]) <= a,
                        };
                        if inside {
                            assert!(e.value <= s.value(&x) + 1e-12, "seed {seed} {region:?}");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn linear_surface_optimum_is_the_corner() {
        let s = QuadraticSurface {
            constant: 0.5,
            linear: vec![0.04, 0.0, 0.07],
            quadratic: vec![0.0; 9],
        };
        let a = 8f64.powf(0.25);
        let ip = s
            .optimize_interior_point(Region::Box(a), Sense::Maximize)
            .unwrap();
        assert!((ip.coded[0] - a).abs() < 1e-6 && (ip.coded[2] - a).abs() < 1e-6);
        assert!(ip.coded[1].abs() < 1e-6);
        let e = s.optimize_exact(Region::Box(a), Sense::Maximize).unwrap();
        assert!((e.value - (0.5 + 0.11 * a)).abs() < 1e-12);
        let sphere = s
            .optimize_exact(Region::Sphere(a), Sense::Maximize)
            .unwrap();
        let g = 0.04_f64.hypot(0.07);
        assert!((sphere.value - (0.5 + g * a)).abs() < 1e-9);
    }

    #[test]
    fn canonical_analysis_kinds() {
        let s = QuadraticSurface {
            constant: 1.0,
            linear: vec![2.0, -4.0],
            quadratic: vec![-1.0, 0.0, 0.0, -2.0],
        };
        let c = s.canonical();
        assert_eq!(c.kind, StationaryKind::Maximum);
        let xs = c.stationary_point.unwrap();
        assert!((xs[0] - 1.0).abs() < 1e-12 && (xs[1] + 1.0).abs() < 1e-12);
        let saddle = QuadraticSurface {
            quadratic: vec![1.0, 0.0, 0.0, -2.0],
            ..s.clone()
        };
        assert_eq!(saddle.canonical().kind, StationaryKind::Saddle);
        let plane = QuadraticSurface {
            quadratic: vec![0.0; 4],
            ..s
        };
        assert_eq!(plane.canonical().kind, StationaryKind::Ridge);
        assert!(matches!(
            plane.optimize_exact(Region::Box(0.0), Sense::Maximize),
            Err(DoeRsmError::InvalidRegion(_))
        ));
    }
}
