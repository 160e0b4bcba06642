//! Least squares by Householder QR (faer) with the significance tests of a response surface:
//! coefficient table, ANOVA with lack of fit, R², adjusted and predicted R², PRESS, VIF and
//! confidence/prediction intervals.
//!
//! # Formulas
//! Freight derailment paper eq. (10)–(11) define β; it is computed from X = QR, never from
//! (XᵀX)⁻¹ (Montgomery, Peck & Vining, *Introduction to Linear Regression Analysis*, §3). The
//! R of a model whose first term is the constant comes, when the centred and scaled columns are
//! well conditioned, from the Cholesky factor of their correlation matrix (see
//! `NormalEquations`: a condition check, one step of iterative refinement, QR otherwise);
//! stepwise selection always uses QR.
//! ```text
//! X = QR,  β = R⁻¹Qᵀy,  (XᵀX)⁻¹ = R⁻¹R⁻ᵀ
//! SS_E = Σ(y − ŷ)², SS_T = Σ(y − ȳ)², SS_R = SS_T − SS_E
//! σ̂² = MS_E = SS_E/(n − p),  F0 = (SS_R/(p − 1))/MS_E,  p-value = P(F_{p−1, n−p} > F0)
//! se(βj) = σ̂·√[(XᵀX)⁻¹]_jj,  t0 = βj/se(βj),  p-value = 2·P(T_{n−p} > |t0|)
//! R² = 1 − SS_E/SS_T,  R²_adj = 1 − (SS_E/(n − p))/(SS_T/(n − 1))
//! h_ii = ‖R⁻ᵀx_i‖²,  PRESS = Σ(e_i/(1 − h_ii))²,  R²_pred = 1 − PRESS/SS_T
//! VIF_j = [(XᵀX)⁻¹]_jj·Σ(x_ij − x̄_j)²   (= 1/(1 − R_j²) when the model has the constant)
//! lack of fit: SS_PE = Σ_groups Σ(y − ȳ_g)² over replicated points, SS_LOF = SS_E − SS_PE
//! ŷ(x0) ± t_{1−a/2, n−p}·σ̂·√(x0ᵀ(XᵀX)⁻¹x0)        confidence interval of the mean
//! ŷ(x0) ± t_{1−a/2, n−p}·σ̂·√(1 + x0ᵀ(XᵀX)⁻¹x0)    prediction interval of a new run
//! ```
//! Without the constant term, SS_T is the uncorrected Σy² and the regression has p degrees of
//! freedom.

use crate::error::{DoeRsmError, Result};
use crate::model::{Model, Term};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::householder;
use faer::linalg::matmul::matmul;
use faer::linalg::qr::no_pivoting::factor as qr_factor;
use faer::reborrow::{Reborrow, ReborrowMut};
use faer::{Accum, Conj, Mat, Par};
use statrs::distribution::{ContinuousCDF, FisherSnedecor, StudentsT};
use statrs::function::gamma::ln_gamma;

/// A column is aliased when the part of it orthogonal to the earlier columns, |R_jj|, is below
/// this fraction of its norm: about 4500 ε, far above QR's rounding (≈ n·ε) yet far below any
/// genuinely independent column of a design (the paper's X has |R_jj|/‖x_j‖ ≥ 0.3).
pub const ALIAS_TOLERANCE: f64 = 1e-12;

/// One row of the coefficient table.
#[derive(Debug, Clone, PartialEq)]
pub struct Coefficient {
    /// The term's name (`1`, `x1`, `x1^2`, `x1:x2`).
    pub term: String,
    /// Estimate βj, in response units per coded unit^degree.
    pub estimate: f64,
    /// Standard error se(βj), same unit.
    pub std_error: f64,
    /// t0 = βj/se(βj) [-].
    pub t: f64,
    /// Two-sided p-value of t0 [-].
    pub p: f64,
    /// Variance inflation factor [-] (`None` for the constant, or without a constant term).
    pub vif: Option<f64>,
}

/// A row of an ANOVA table with a test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TestedSource {
    /// Degrees of freedom.
    pub dof: usize,
    /// Sum of squares, in response units squared.
    pub ss: f64,
    /// Mean square ss/dof.
    pub ms: f64,
    /// F0 statistic [-].
    pub f: f64,
    /// p-value of F0 [-].
    pub p: f64,
}

/// A row of an ANOVA table without a test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Source {
    /// Degrees of freedom.
    pub dof: usize,
    /// Sum of squares, in response units squared.
    pub ss: f64,
    /// Mean square ss/dof (NaN for a zero dof).
    pub ms: f64,
}

/// Lack of fit against pure error, when some points are replicated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LackOfFit {
    /// Lack of fit, tested against pure error.
    pub lack_of_fit: TestedSource,
    /// Pure error (between replicates).
    pub pure_error: Source,
}

/// The analysis of variance of a fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Anova {
    /// Regression (model terms other than the constant).
    pub regression: TestedSource,
    /// Residual.
    pub residual: Source,
    /// Total (corrected for the mean when the model has the constant).
    pub total: Source,
    /// Lack of fit, when replicated points leave pure-error and lack-of-fit degrees of freedom.
    pub lack_of_fit: Option<LackOfFit>,
}

/// A prediction with its intervals.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prediction {
    /// ŷ(x0), in response units.
    pub value: f64,
    /// Standard error of the mean response at x0.
    pub std_error: f64,
    /// Confidence interval of the mean response (low, high).
    pub confidence: (f64, f64),
    /// Prediction interval of a new observation (low, high).
    pub prediction: (f64, f64),
}

/// Householder QR of X by faer, sequential (a 1000×21 problem is far too small to gain from
/// threads): X = QR with the Householder basis below R's diagonal (faer's blocked storage).
pub(crate) struct SeqQr {
    factors: Mat<f64>,
    coeff: Mat<f64>,
}

impl SeqQr {
    fn new(mut a: Mat<f64>) -> Self {
        let (n, p) = (a.nrows(), a.ncols());
        let block = qr_factor::recommended_block_size::<f64>(n, p);
        let mut coeff = Mat::zeros(block, n.min(p));
        let mut buf = MemBuffer::new(qr_factor::qr_in_place_scratch::<f64>(
            n,
            p,
            block,
            Par::Seq,
            Default::default(),
        ));
        qr_factor::qr_in_place(
            a.as_mut(),
            coeff.as_mut(),
            Par::Seq,
            MemStack::new(&mut buf),
            Default::default(),
        );
        Self { factors: a, coeff }
    }

    /// R_ij (i ≤ j).
    fn r(&self, i: usize, j: usize) -> f64 {
        self.factors[(i, j)]
    }

    /// Q·M in place.
    fn apply_q(&self, mut m: faer::MatMut<'_, f64>) {
        let mut buf = MemBuffer::new(
            householder::apply_block_householder_sequence_on_the_left_in_place_scratch::<f64>(
                self.factors.nrows(),
                self.coeff.nrows(),
                m.ncols(),
            ),
        );
        householder::apply_block_householder_sequence_on_the_left_in_place_with_conj(
            self.factors.as_ref(),
            self.coeff.as_ref(),
            Conj::No,
            m.as_mut(),
            Par::Seq,
            MemStack::new(&mut buf),
        );
    }

    /// Qᵀ·M in place.
    fn apply_qt(&self, mut m: faer::MatMut<'_, f64>) {
        let mut buf = MemBuffer::new(
            householder::apply_block_householder_sequence_transpose_on_the_left_in_place_scratch::<
                f64,
            >(self.factors.nrows(), self.coeff.nrows(), m.ncols()),
        );
        householder::apply_block_householder_sequence_transpose_on_the_left_in_place_with_conj(
            self.factors.as_ref(),
            self.coeff.as_ref(),
            Conj::No,
            m.as_mut(),
            Par::Seq,
            MemStack::new(&mut buf),
        );
    }

    /// The first p columns of Q (n×p).
    pub(crate) fn thin_q(&self) -> Mat<f64> {
        let (n, p) = (self.factors.nrows(), self.factors.ncols());
        let mut q = Mat::identity(n, p);
        let mut buf = MemBuffer::new(
            householder::apply_block_householder_sequence_on_the_left_in_place_scratch::<f64>(
                n,
                self.coeff.nrows(),
                p,
            ),
        );
        householder::apply_block_householder_sequence_on_the_left_in_place_with_conj(
            self.factors.as_ref(),
            self.coeff.as_ref(),
            Conj::No,
            q.as_mut(),
            Par::Seq,
            MemStack::new(&mut buf),
        );
        q
    }
}

/// The least-squares core: QR of X, β, residuals and R⁻¹ (shared with stepwise selection).
pub(crate) struct LeastSquares {
    /// Σ(x_ij − x̄_j)² of every column (for the VIF).
    pub(crate) centred_ss: Vec<f64>,
    pub(crate) beta: Vec<f64>,
    pub(crate) residuals: Vec<f64>,
    pub(crate) sse: f64,
    /// R⁻¹, p×p upper triangular.
    pub(crate) rinv: Mat<f64>,
    pub(crate) qr: SeqQr,
}

/// Checks the data against the model: lengths and finiteness.
pub(crate) fn check_data(model: &Model, points: &[Vec<f64>], response: &[f64]) -> Result<()> {
    if points.len() != response.len() {
        return Err(DoeRsmError::DimensionMismatch {
            what: "response vector (one value per run)",
            expected: points.len(),
            got: response.len(),
        });
    }
    let k = model.factors().len();
    for (i, (x, &y)) in points.iter().zip(response).enumerate() {
        if x.len() != k {
            return Err(DoeRsmError::DimensionMismatch {
                what: "run (one coded level per factor)",
                expected: k,
                got: x.len(),
            });
        }
        if let Some((j, &v)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(DoeRsmError::NonFiniteData {
                what: model.factors()[j].clone(),
                run: i + 1,
                value: v,
            });
        }
        if !y.is_finite() {
            return Err(DoeRsmError::NonFiniteData {
                what: "response".into(),
                run: i + 1,
                value: y,
            });
        }
    }
    if let Some(&first) = response.first()
        && response.iter().all(|&y| y.to_bits() == first.to_bits())
    {
        return Err(DoeRsmError::ConstantResponse(first));
    }
    Ok(())
}

/// The model matrix X (eq. 11).
pub(crate) fn model_matrix(terms: &[Term], points: &[Vec<f64>]) -> Mat<f64> {
    let mut x = Mat::<f64>::zeros(points.len(), terms.len());
    for (j, t) in terms.iter().enumerate() {
        fill_column(t, points, x.col_as_slice_mut(j));
    }
    x
}

/// The column of X of one term at the points (the common monomials spelt out, one loop each).
fn fill_column(t: &Term, points: &[Vec<f64>], col: &mut [f64]) {
    match t.factors() {
        [] => col.fill(1.0),
        [(a, 1)] => col.iter_mut().zip(points).for_each(|(c, p)| *c = p[*a]),
        [(a, 2)] => col
            .iter_mut()
            .zip(points)
            .for_each(|(c, p)| *c = p[*a] * p[*a]),
        [(a, 1), (b, 1)] => col
            .iter_mut()
            .zip(points)
            .for_each(|(c, p)| *c = p[*a] * p[*b]),
        _ => col.iter_mut().zip(points).for_each(|(c, p)| *c = t.eval(p)),
    }
}

/// R⁻¹ of an upper-triangular p×p R by back substitution, column by column of the identity.
fn upper_inverse(p: usize, r: impl Fn(usize, usize) -> f64) -> Mat<f64> {
    let mut rinv = Mat::<f64>::zeros(p, p);
    for c in 0..p {
        for i in (0..=c).rev() {
            let mut s = if i == c { 1.0 } else { 0.0 };
            for k in i + 1..=c {
                s -= r(i, k) * rinv[(k, c)];
            }
            rinv[(i, c)] = s / r(i, i);
        }
    }
    rinv
}

/// Largest accepted bound κ = ‖U‖²_F·‖U⁻¹‖²_F ≥ cond₂(C) of the correlation matrix C = UᵀU of
/// the centred, scaled columns on the normal-equations path [-]. Normal equations lose about
/// log₁₀ cond(C) digits, so below 1e6 (with one step of iterative refinement) the estimates
/// agree with QR's to far better than the tests' tolerances; above it the fit is done by QR.
pub const NORMAL_EQUATIONS_CONDITION: f64 = 1e6;

/// Least squares by the normal equations of the centred and scaled non-constant columns, for
/// models whose first term is the constant: the fast path of [`Regression::fit`].
///
/// # Formulas
/// ```text
/// d_i = x_i − x̄ (non-constant terms), s_j = ‖d_·j‖, Z = D·S⁻¹, C = ZᵀZ = UᵀU (Cholesky)
/// γ = C⁻¹·Zᵀ(y − ȳ),  β_j = γ_j/s_j,  β_0 = ȳ − Σ β_j·x̄_j
/// one refinement: e = (y − ȳ) − D·β,  γ ← γ + C⁻¹·Zᵀe
/// R = [[√n, √n·x̄ᵀ], [0, U·S]]  (XᵀX = RᵀR, since Dᵀ1 = 0),  h_ii = 1/n + ‖U⁻ᵀ·S⁻¹·d_i‖²
/// ```
/// Centring removes the near-collinearity of the constant with the squares, scaling equalises
/// the columns; the condition of C is then checked ([`NORMAL_EQUATIONS_CONDITION`]). It is
/// `None` (and the caller uses QR, which also names aliased terms) for a model without the
/// constant first, a constant column, a failed Cholesky pivot or a too large condition.
///
/// ## References
/// - Å. Björck, *Numerical Methods for Least Squares Problems* (SIAM 1996), §2.2 (normal
///   equations, scaling and the condition of XᵀX), §2.9 (iterative refinement).
/// - Montgomery, Peck & Vining, *Introduction to Linear Regression Analysis*, §3.2.6 (centring
///   and unit-length scaling, the correlation form of XᵀX).
struct NormalEquations {
    centred_ss: Vec<f64>,
    beta: Vec<f64>,
    residuals: Vec<f64>,
    sse: f64,
    rinv: Mat<f64>,
    leverage: Vec<f64>,
}

impl NormalEquations {
    fn solve(terms: &[Term], points: &[Vec<f64>], response: &[f64]) -> Option<Self> {
        let (n, p) = (points.len(), terms.len());
        if p < 2 || n <= p || !terms[0].is_constant() || terms[1..].iter().any(Term::is_constant) {
            return None;
        }
        let q = p - 1;
        let nf = n as f64;
        // Columns (column-major, n each): the centred non-constant terms d_j, then y − ȳ, then a
        // zero column if needed for an even count (the Gram kernel takes columns in pairs).
        let width = q + 1;
        // The factors as columns first (one pass over the runs), then each term's column from
        // them by whole-column arithmetic.
        let factors = points.first().map_or(0, Vec::len);
        let mut levels = Vec::with_capacity(n * factors);
        for a in 0..factors {
            levels.extend(points.iter().map(|x| x[a]));
        }
        let level = |a: usize| &levels[a * n..(a + 1) * n];
        // Columns: the centred non-constant terms d_j, then y − ȳ.
        let mut d = Mat::<f64>::zeros(n, width);
        let mut mean = vec![0.0; q];
        for (j, t) in terms[1..].iter().enumerate() {
            let col = d.col_as_slice_mut(j);
            match t.factors() {
                [(a, 1)] => col.copy_from_slice(level(*a)),
                [(a, 2)] => col.iter_mut().zip(level(*a)).for_each(|(c, x)| *c = x * x),
                [(a, 1), (b, 1)] => col
                    .iter_mut()
                    .zip(level(*a).iter().zip(level(*b)))
                    .for_each(|(c, (x, y))| *c = x * y),
                _ => col.iter_mut().zip(points).for_each(|(c, x)| *c = t.eval(x)),
            }
            mean[j] = col.iter().sum::<f64>() / nf;
            col.iter_mut().for_each(|c| *c -= mean[j]);
        }
        let y_mean = response.iter().sum::<f64>() / nf;
        for (c, y) in d.col_as_slice_mut(q).iter_mut().zip(response) {
            *c = y - y_mean;
        }
        // [D, y − ȳ]ᵀ[D, y − ȳ] by faer's matrix product (its kernels use the processor's
        // widest vector instructions, chosen at run time).
        let mut gram = Mat::<f64>::zeros(width, width);
        matmul(
            gram.as_mut(),
            Accum::Replace,
            d.transpose(),
            d.as_ref(),
            1.0,
            Par::Seq,
        );
        let g: Vec<f64> = (0..width * width)
            .map(|i| gram[(i / width, i % width)])
            .collect();
        let column = |j: usize| d.col_as_slice(j);
        let scale: Vec<f64> = (0..q).map(|j| g[j * width + j].sqrt()).collect();
        if scale.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
            return None;
        }
        // Cholesky C = UᵀU of C_jk = g_jk/(s_j·s_k), U upper (row-major q×q).
        let mut u = vec![0.0; q * q];
        for j in 0..q {
            for k in j..q {
                let mut v = g[j * width + k] / (scale[j] * scale[k]);
                for i in 0..j {
                    v -= u[i * q + j] * u[i * q + k];
                }
                if k == j {
                    if v.is_nan() || v <= 0.0 {
                        return None;
                    }
                    u[j * q + j] = v.sqrt();
                } else {
                    u[j * q + k] = v / u[j * q + j];
                }
            }
        }
        let u_inv = upper_inverse(q, |i, k| u[i * q + k]);
        let norm_u: f64 = u.iter().map(|v| v * v).sum();
        let norm_u_inv: f64 = (0..q)
            .map(|i| (i..q).map(|k| u_inv[(i, k)].powi(2)).sum::<f64>())
            .sum();
        let condition = norm_u * norm_u_inv;
        if condition.is_nan() || condition > NORMAL_EQUATIONS_CONDITION {
            return None;
        }
        // Slopes β = S⁻¹U⁻¹U⁻ᵀS⁻¹·r for a right-hand side r = Dᵀ(…).
        let solve = |r: &[f64]| -> Vec<f64> {
            let w: Vec<f64> = (0..q)
                .map(|k| (0..=k).map(|i| u_inv[(i, k)] * r[i] / scale[i]).sum())
                .collect();
            (0..q)
                .map(|i| (i..q).map(|k| u_inv[(i, k)] * w[k]).sum::<f64>() / scale[i])
                .collect()
        };
        let rhs: Vec<f64> = (0..q).map(|j| g[j * width + q]).collect();
        let mut slopes = solve(&rhs);
        // e = (y − ȳ) − D·β, column by column.
        let residuals_of = |slopes: &[f64]| -> Vec<f64> {
            let mut e = column(q).to_vec();
            for (j, b) in slopes.iter().enumerate() {
                for (e, x) in e.iter_mut().zip(column(j)) {
                    *e -= b * x;
                }
            }
            e
        };
        // One step of iterative refinement with the residual of the first solution.
        let first = residuals_of(&slopes);
        let correction: Vec<f64> = (0..q).map(|j| dot(column(j), &first)).collect();
        for (b, c) in slopes.iter_mut().zip(solve(&correction)) {
            *b += c;
        }
        let residuals = residuals_of(&slopes);
        let sse = residuals.iter().map(|e| e * e).sum();
        let intercept = y_mean - slopes.iter().zip(&mean).map(|(b, m)| b * m).sum::<f64>();
        let beta: Vec<f64> = std::iter::once(intercept).chain(slopes).collect();
        // R of X = QR from the factors: R = [[√n, √n·x̄ᵀ], [0, U·S]].
        let root_n = nf.sqrt();
        let r = |i: usize, k: usize| -> f64 {
            match (i, k) {
                (0, 0) => root_n,
                (0, k) => root_n * mean[k - 1],
                (_, 0) => 0.0,
                (i, k) => u[(i - 1) * q + (k - 1)] * scale[k - 1],
            }
        };
        let rinv = upper_inverse(p, r);
        // Leverages h_ii = 1/n + ‖(D·S⁻¹U⁻¹)_i‖²: one matrix product, then the row norms.
        let v = Mat::<f64>::from_fn(q, q, |j, k| {
            if j <= k {
                u_inv[(j, k)] / scale[j]
            } else {
                0.0
            }
        });
        let mut z = Mat::<f64>::zeros(n, q);
        matmul(
            z.as_mut(),
            Accum::Replace,
            d.as_ref().subcols(0, q),
            v.as_ref(),
            1.0,
            Par::Seq,
        );
        let mut leverage = vec![1.0 / nf; n];
        for k in 0..q {
            for (h, z) in leverage.iter_mut().zip(z.col_as_slice(k)) {
                *h += z * z;
            }
        }
        let centred_ss = std::iter::once(0.0)
            .chain((0..q).map(|j| g[j * width + j]))
            .collect();
        Some(Self {
            centred_ss,
            beta,
            residuals,
            sse,
            rinv,
            leverage,
        })
    }
}

/// a·b with four independent partial sums.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    for (x, y) in a.chunks_exact(4).zip(b.chunks_exact(4)) {
        for l in 0..4 {
            acc[l] += x[l] * y[l];
        }
    }
    let tail: f64 = a
        .chunks_exact(4)
        .remainder()
        .iter()
        .zip(b.chunks_exact(4).remainder())
        .map(|(x, y)| x * y)
        .sum();
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

impl LeastSquares {
    /// QR least squares of y on the columns of X (the terms evaluated at the points; X is
    /// factored in place, so no n×p copy is made); `names` name the columns for errors.
    pub(crate) fn new(
        terms: &[Term],
        points: &[Vec<f64>],
        response: &[f64],
        names: &dyn Fn(usize) -> String,
    ) -> Result<Self> {
        let x = model_matrix(terms, points);
        let (n, p) = (x.nrows(), x.ncols());
        if n <= p {
            return Err(DoeRsmError::TooFewRuns { runs: n, terms: p });
        }
        let mut norms = Vec::with_capacity(p);
        let mut centred_ss = Vec::with_capacity(p);
        for j in 0..p {
            let col = x.col_as_slice(j);
            let mean = col.iter().sum::<f64>() / n as f64;
            norms.push(col.iter().map(|v| v * v).sum::<f64>().sqrt());
            centred_ss.push(col.iter().map(|v| (v - mean).powi(2)).sum::<f64>());
        }
        let qr = SeqQr::new(x);
        let aliased: Vec<String> = (0..p)
            .filter(|&j| qr.r(j, j).abs() <= ALIAS_TOLERANCE * norms[j] || norms[j] == 0.0)
            .map(names)
            .collect();
        if !aliased.is_empty() {
            return Err(DoeRsmError::RankDeficient { aliased });
        }
        let rinv = upper_inverse(p, |i, k| qr.r(i, k));
        // β = R⁻¹·(Qᵀy)[..p]; the residual is Q·[0; (Qᵀy)[p..]].
        let mut qty = Mat::from_fn(n, 1, |i, _| response[i]);
        qr.apply_qt(qty.as_mut());
        let beta: Vec<f64> = (0..p)
            .map(|i| (i..p).map(|k| rinv[(i, k)] * qty[(k, 0)]).sum())
            .collect();
        for i in 0..p {
            qty[(i, 0)] = 0.0;
        }
        let sse = (p..n).map(|i| qty[(i, 0)].powi(2)).sum();
        qr.apply_q(qty.as_mut());
        let residuals = (0..n).map(|i| qty[(i, 0)]).collect();
        Ok(Self {
            centred_ss,
            beta,
            residuals,
            sse,
            rinv,
            qr,
        })
    }

    pub(crate) fn terms(&self) -> usize {
        self.beta.len()
    }

    /// Diagonal of (XᵀX)⁻¹ = R⁻¹R⁻ᵀ: the squared norms of R⁻¹'s rows.
    pub(crate) fn inverse_diagonal(&self) -> Vec<f64> {
        inverse_diagonal(&self.rinv)
    }

    /// Leverages h_ii = ‖R⁻ᵀx_i‖², the squared row norms of Z = X·R⁻¹ (= the thin Q), in
    /// blocks of rows so that no n×p matrix is allocated.
    pub(crate) fn leverages(&self, terms: &[Term], points: &[Vec<f64>]) -> Vec<f64> {
        const BLOCK: usize = 128;
        let p = self.terms();
        let mut h = Vec::with_capacity(points.len());
        let mut z = Mat::<f64>::zeros(BLOCK, p);
        for chunk in points.chunks(BLOCK) {
            let xb = model_matrix(terms, chunk);
            let mut zb = z.as_mut().subrows_mut(0, chunk.len());
            matmul(
                zb.rb_mut(),
                Accum::Replace,
                xb.as_ref(),
                self.rinv.as_ref(),
                1.0,
                Par::Seq,
            );
            let start = h.len();
            h.resize(start + chunk.len(), 0.0);
            for c in 0..p {
                for (hi, v) in h[start..].iter_mut().zip(zb.rb().col(c).iter()) {
                    *hi += v * v;
                }
            }
        }
        h
    }
}

/// Diagonal of (XᵀX)⁻¹ = R⁻¹R⁻ᵀ from the upper-triangular R⁻¹: the squared norms of its rows.
fn inverse_diagonal(rinv: &Mat<f64>) -> Vec<f64> {
    let p = rinv.nrows();
    (0..p)
        .map(|j| (j..p).map(|c| rinv[(j, c)].powi(2)).sum())
        .collect()
}

/// What both least-squares algorithms give a [`Regression`].
struct Solution<'a> {
    centred_ss: &'a [f64],
    beta: &'a [f64],
    residuals: Vec<f64>,
    sse: f64,
    rinv: Mat<f64>,
    leverage: Vec<f64>,
}

/// A fitted response surface with its significance tests.
#[derive(Debug, Clone)]
pub struct Regression {
    model: Model,
    coefficients: Vec<Coefficient>,
    anova: Anova,
    r_squared: f64,
    adj_r_squared: f64,
    press: Option<f64>,
    pred_r_squared: Option<f64>,
    leverage: Vec<f64>,
    residuals: Vec<f64>,
    rinv: Mat<f64>,
}

/// Two-sided p-values 2·P(T_ν > |t0|) of many t statistics with one ν.
///
/// # Formula
/// statrs's `StudentsT::sf`: P(T_ν > t) = ½·I_h(ν/2, ½) with h = ν/(ν + t²), and its regularised
/// incomplete beta (the continued fraction of Numerical Recipes §6.4, Lentz's method, the
/// symmetry I_x(a, b) = 1 − I_{1−x}(b, a) for x ≥ (a + 1)/(a + b + 2)),
/// ```text
/// I_x(a, b) = exp(lnΓ(a + b) − lnΓ(a) − lnΓ(b) + a·ln x + b·ln(1 − x))·CF(a, b, x)/a
/// ```
/// with the three lnΓ terms, the same for every coefficient of a fit, evaluated once; the
/// arithmetic is statrs's, so the p-values are the same to the last bit. Arguments next to 0 or
/// 1, where statrs special-cases the prefactor, go to statrs itself.
///
/// ## References
/// - W. H. Press et al., *Numerical Recipes*, 3rd ed., §6.4 (incomplete beta function), §6.14.
/// - statrs 0.19, `function::beta::checked_beta_reg`, `distribution::StudentsT::sf`.
struct StudentTail {
    freedom: f64,
    /// lnΓ(a + b) − lnΓ(a) − lnΓ(b) for a = ν/2, b = ½, in statrs's order of operations.
    ln_beta: f64,
}

impl StudentTail {
    fn new(freedom: f64) -> Self {
        let (a, b) = (freedom / 2.0, 0.5);
        Self {
            freedom,
            ln_beta: ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b),
        }
    }

    /// 2·P(T_ν > |t|) [-].
    fn two_sided(&self, t: f64) -> f64 {
        let k = t.abs();
        let h = self.freedom / (self.freedom + k * k);
        let ib = 0.5 * self.beta_reg(h);
        2.0 * if k <= 0.0 { 1.0 - ib } else { ib }
    }

    /// I_x(ν/2, ½).
    fn beta_reg(&self, x: f64) -> f64 {
        let (mut a, mut b) = (self.freedom / 2.0, 0.5);
        if x <= 1e-10 || x >= 1.0 - 1e-10 || x.is_nan() || !self.ln_beta.is_finite() {
            return statrs::function::beta::checked_beta_reg(a, b, x).unwrap_or(f64::NAN);
        }
        let bt = (self.ln_beta + a * x.ln() + b * (1.0 - x).ln()).exp();
        let symm_transform = x >= (a + 1.0) / (a + b + 2.0);
        let eps = STATRS_F64_PREC;
        let fpmin = f64::MIN_POSITIVE / eps;
        let mut x = x;
        if symm_transform {
            x = 1.0 - x;
            std::mem::swap(&mut a, &mut b);
        }
        let qab = a + b;
        let qap = a + 1.0;
        let qam = a - 1.0;
        let mut c = 1.0;
        let mut d = 1.0 - qab * x / qap;
        if d.abs() < fpmin {
            d = fpmin;
        }
        d = 1.0 / d;
        let mut h = d;
        // One modified-Lentz step of the continued fraction with coefficient aa: d ← 1/(1 + aa·d),
        // c ← 1 + aa/c, each kept off zero (statrs's order of operations, to the bit).
        let lentz = |aa: f64, c: &mut f64, d: &mut f64| {
            *d = 1.0 + aa * *d;
            if d.abs() < fpmin {
                *d = fpmin;
            }
            *c = 1.0 + aa / *c;
            if c.abs() < fpmin {
                *c = fpmin;
            }
            *d = 1.0 / *d;
        };
        for m in 1..141 {
            let m = f64::from(m);
            let m2 = m * 2.0;
            lentz(m * (b - m) * x / ((qam + m2) * (a + m2)), &mut c, &mut d);
            h = h * d * c;
            lentz(
                -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2)),
                &mut c,
                &mut d,
            );
            let del = d * c;
            h *= del;
            if (del - 1.0).abs() <= eps {
                break;
            }
        }
        if symm_transform {
            1.0 - bt * h / a
        } else {
            bt * h / a
        }
    }
}

/// statrs's `prec::F64_PREC`, the convergence tolerance of its continued fractions [-].
const STATRS_F64_PREC: f64 = 0.000_000_000_000_000_111_022_302_462_515_65;

fn f_sf(f: f64, d1: usize, d2: usize) -> f64 {
    if f.is_infinite() {
        return 0.0;
    }
    FisherSnedecor::new(d1 as f64, d2 as f64).map_or(f64::NAN, |d| d.sf(f))
}

/// p-value of an F0 with (d1, d2) degrees of freedom: P(F > F0).
pub(crate) fn f_p_value(f: f64, d1: usize, d2: usize) -> f64 {
    f_sf(f, d1, d2)
}

impl Regression {
    /// Fits `model` to the coded `points` (one per run, one level per factor) and `response`.
    ///
    /// # Errors
    /// [`DoeRsmError::DimensionMismatch`]; [`DoeRsmError::NonFiniteData`] naming the factor (or
    /// `response`) and run; [`DoeRsmError::ConstantResponse`]; [`DoeRsmError::TooFewRuns`] when
    /// n ≤ p; [`DoeRsmError::RankDeficient`] naming the aliased terms.
    ///
    /// # Examples
    /// ```
    /// use raildyn_doe_rsm::{Model, ModelSpec, Regression};
    /// let m = Model::new(&["x1"], &ModelSpec::Linear)?;
    /// let x = vec![vec![-1.0], vec![0.0], vec![1.0], vec![2.0]];
    /// let fit = Regression::fit(&m, &x, &[1.0, 3.1, 4.9, 7.0])?;
    /// assert!((fit.coefficients()[1].estimate - 1.98).abs() < 1e-12);
    /// # Ok::<(), raildyn_doe_rsm::DoeRsmError>(())
    /// ```
    pub fn fit(model: &Model, points: &[Vec<f64>], response: &[f64]) -> Result<Self> {
        check_data(model, points, response)?;
        if let Some(ne) = NormalEquations::solve(model.terms(), points, response) {
            let solution = Solution {
                centred_ss: &ne.centred_ss,
                beta: &ne.beta,
                residuals: ne.residuals,
                sse: ne.sse,
                rinv: ne.rinv,
                leverage: ne.leverage,
            };
            return Ok(Self::assemble(model.clone(), solution, points, response));
        }
        let names = model.term_names();
        let ls = LeastSquares::new(model.terms(), points, response, &|j| names[j].clone())?;
        Ok(Self::from_least_squares(
            model.clone(),
            &ls,
            points,
            response,
        ))
    }

    pub(crate) fn from_least_squares(
        model: Model,
        ls: &LeastSquares,
        points: &[Vec<f64>],
        response: &[f64],
    ) -> Self {
        let solution = Solution {
            centred_ss: &ls.centred_ss,
            beta: &ls.beta,
            residuals: ls.residuals.clone(),
            sse: ls.sse,
            rinv: ls.rinv.clone(),
            leverage: ls.leverages(model.terms(), points),
        };
        Self::assemble(model, solution, points, response)
    }

    /// The tables from a least-squares solution.
    fn assemble(
        model: Model,
        solution: Solution<'_>,
        points: &[Vec<f64>],
        response: &[f64],
    ) -> Self {
        let n = response.len();
        let p = solution.beta.len();
        let has_constant = model.has_constant();
        let mean = response.iter().sum::<f64>() / n as f64;
        let sst: f64 = if has_constant {
            response.iter().map(|y| (y - mean).powi(2)).sum()
        } else {
            response.iter().map(|y| y * y).sum()
        };
        let dof_e = n - p;
        let dof_t = if has_constant { n - 1 } else { n };
        let dof_r = dof_t - dof_e;
        let sse = solution.sse;
        let ssr = sst - sse;
        let mse = sse / dof_e as f64;
        let msr = ssr / dof_r as f64;
        let f = msr / mse;
        let regression = TestedSource {
            dof: dof_r,
            ss: ssr,
            ms: msr,
            f,
            p: f_sf(f, dof_r, dof_e),
        };
        let diag = inverse_diagonal(&solution.rinv);
        // One Student t tail for every coefficient (they share n − p dof).
        let student = StudentTail::new(dof_e as f64);
        let coefficients = model
            .terms()
            .iter()
            .enumerate()
            .map(|(j, term)| {
                let estimate = solution.beta[j];
                let std_error = (mse * diag[j]).sqrt();
                let t = estimate / std_error;
                let vif =
                    (has_constant && !term.is_constant()).then(|| diag[j] * solution.centred_ss[j]);
                Coefficient {
                    term: term.name(model.factors()),
                    estimate,
                    std_error,
                    t,
                    p: student.two_sided(t),
                    vif,
                }
            })
            .collect();
        let leverage = solution.leverage;
        let residuals = solution.residuals;
        let press = leverage
            .iter()
            .zip(&residuals)
            .try_fold(0.0, |acc, (&h, &e)| {
                // A run with h = 1 determines its own fit: its deleted residual is undefined.
                (1.0 - h > ALIAS_TOLERANCE).then(|| acc + (e / (1.0 - h)).powi(2))
            });
        let lack_of_fit = lack_of_fit(points, response, sse, p, dof_e);
        Self {
            coefficients,
            anova: Anova {
                regression,
                residual: Source {
                    dof: dof_e,
                    ss: sse,
                    ms: mse,
                },
                total: Source {
                    dof: dof_t,
                    ss: sst,
                    ms: sst / dof_t as f64,
                },
                lack_of_fit,
            },
            r_squared: 1.0 - sse / sst,
            adj_r_squared: 1.0 - mse / (sst / dof_t as f64),
            press,
            pred_r_squared: press.map(|s| 1.0 - s / sst),
            leverage,
            residuals,
            rinv: solution.rinv,
            model,
        }
    }

    /// The model that was fitted.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The coefficient table, in term order.
    pub fn coefficients(&self) -> &[Coefficient] {
        &self.coefficients
    }

    /// The coefficient of a term by name.
    pub fn coefficient(&self, term: &str) -> Option<&Coefficient> {
        self.coefficients.iter().find(|c| c.term == term)
    }

    /// The ANOVA table.
    pub fn anova(&self) -> &Anova {
        &self.anova
    }

    /// R² [-].
    pub fn r_squared(&self) -> f64 {
        self.r_squared
    }

    /// Adjusted R² [-].
    pub fn adj_r_squared(&self) -> f64 {
        self.adj_r_squared
    }

    /// PRESS, in response units squared (`None` if a run has leverage 1).
    pub fn press(&self) -> Option<f64> {
        self.press
    }

    /// Predicted R² = 1 − PRESS/SS_T [-].
    pub fn pred_r_squared(&self) -> Option<f64> {
        self.pred_r_squared
    }

    /// Leverages h_ii [-], in run order.
    pub fn leverage(&self) -> &[f64] {
        &self.leverage
    }

    /// Residuals y − ŷ, in run order.
    pub fn residuals(&self) -> &[f64] {
        &self.residuals
    }

    /// ŷ at the coded point x0 with confidence and prediction intervals at `level` (0.95 for
    /// 95 %).
    ///
    /// # Errors
    /// [`DoeRsmError::DimensionMismatch`]; [`DoeRsmError::NonFinite`];
    /// [`DoeRsmError::InvalidProbability`] for a level outside (0, 1).
    pub fn predict(&self, x0: &[f64], level: f64) -> Result<Prediction> {
        if x0.len() != self.model.factors().len() {
            return Err(DoeRsmError::DimensionMismatch {
                what: "point (one coded level per factor)",
                expected: self.model.factors().len(),
                got: x0.len(),
            });
        }
        if let Some(&v) = x0.iter().find(|v| !v.is_finite()) {
            return Err(DoeRsmError::NonFinite {
                name: "coded level x",
                value: v,
            });
        }
        if !(level > 0.0 && level < 1.0) {
            return Err(DoeRsmError::InvalidProbability {
                name: "confidence level",
                value: level,
            });
        }
        let row = self.model.row(x0);
        let value: f64 = row
            .iter()
            .zip(&self.coefficients)
            .map(|(r, c)| r * c.estimate)
            .sum();
        let p = row.len();
        let q: f64 = (0..p)
            .map(|c| {
                let z: f64 = (0..=c).map(|j| row[j] * self.rinv[(j, c)]).sum();
                z * z
            })
            .sum();
        let mse = self.anova.residual.ms;
        let dof = self.anova.residual.dof as f64;
        let t = StudentsT::new(0.0, 1.0, dof)
            .map_or(f64::NAN, |d| d.inverse_cdf(1.0 - (1.0 - level) / 2.0));
        let se = (mse * q).sqrt();
        let sp = (mse * (1.0 + q)).sqrt();
        Ok(Prediction {
            value,
            std_error: se,
            confidence: (value - t * se, value + t * se),
            prediction: (value - t * sp, value + t * sp),
        })
    }

    /// ŷ at the coded point x0 (no checks beyond the length; NaN propagates).
    pub fn value_at(&self, x0: &[f64]) -> f64 {
        self.model
            .terms()
            .iter()
            .zip(&self.coefficients)
            .map(|(t, c)| t.eval(x0) * c.estimate)
            .sum()
    }
}

/// Lack of fit against pure error from exactly replicated points.
fn lack_of_fit(
    points: &[Vec<f64>],
    response: &[f64],
    sse: f64,
    p: usize,
    dof_e: usize,
) -> Option<LackOfFit> {
    let n = points.len();
    let cmp = |a: &usize, b: &usize| {
        points[*a]
            .iter()
            .zip(&points[*b])
            .map(|(x, y)| x.total_cmp(y))
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
    };
    // Replicates have equal bits (total_cmp's equality): sort the runs by a hash of the bits,
    // then order each run of equal hashes by the points themselves (a hash collision, or a
    // group of replicates), keeping run order within equal points.
    let hash = |x: &[f64]| {
        x.iter().fold(0xCBF2_9CE4_8422_2325_u64, |h, v| {
            (h ^ v.to_bits())
                .wrapping_mul(0x0000_0100_0000_01B3)
                .rotate_left(29)
        })
    };
    let mut hashes: Vec<u64> = points.iter().map(|x| hash(x)).collect();
    hashes.sort_unstable();
    // Distinct hashes: no point is replicated, so there is no pure error.
    if hashes.windows(2).all(|w| w[0] != w[1]) {
        return None;
    }
    let mut keyed: Vec<(u64, usize)> = points.iter().map(|x| hash(x)).zip(0..n).collect();
    keyed.sort_unstable();
    let mut order: Vec<usize> = keyed.iter().map(|&(_, i)| i).collect();
    let mut start = 0;
    while start < n {
        let mut end = start + 1;
        while end < n && keyed[end].0 == keyed[start].0 {
            end += 1;
        }
        if end - start > 1 {
            order[start..end].sort_by(|a, b| cmp(a, b).then(a.cmp(b)));
        }
        start = end;
    }
    let mut groups = 0;
    let mut sspe = 0.0;
    let mut start = 0;
    while start < n {
        let mut end = start + 1;
        while end < n && cmp(&order[start], &order[end]).is_eq() {
            end += 1;
        }
        let g = &order[start..end];
        let m = g.iter().map(|&i| response[i]).sum::<f64>() / g.len() as f64;
        sspe += g.iter().map(|&i| (response[i] - m).powi(2)).sum::<f64>();
        groups += 1;
        start = end;
    }
    let dof_pe = n - groups;
    if dof_pe == 0 || groups <= p {
        return None;
    }
    let dof_lof = dof_e - dof_pe;
    let sslof = sse - sspe;
    let mspe = sspe / dof_pe as f64;
    let mslof = sslof / dof_lof as f64;
    let f = mslof / mspe;
    Some(LackOfFit {
        lack_of_fit: TestedSource {
            dof: dof_lof,
            ss: sslof,
            ms: mslof,
            f,
            p: f_sf(f, dof_lof, dof_pe),
        },
        pure_error: Source {
            dof: dof_pe,
            ss: sspe,
            ms: mspe,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::{Alpha, Design, Placement};
    use crate::model::ModelSpec;
    use crate::rng::SplitMix64;
    use proptest::prelude::*;
    use proptest::test_runner::RngSeed;

    /// Least squares by QR on well-conditioned designs recovers exact data to a few hundred ε.
    const EXACT_FIT: f64 = 1e-11;

    fn ccd3() -> Vec<Vec<f64>> {
        Design::central_composite(3, Alpha::Rotatable, Placement::Circumscribed, 1)
            .expect("valid design")
            .points()
    }

    fn noise(n: usize, seed: u64) -> Vec<f64> {
        let mut r = SplitMix64::new(seed);
        (0..n).map(|_| r.next_f64() - 0.5).collect()
    }

    /// A textbook check computed by hand: y = 1, 3.1, 4.9, 7 at x = −1, 0, 1, 2 gives
    /// β1 = Sxy/Sxx = 9.9/5 = 1.98, β0 = ȳ − β1·x̄ = 4 − 1.98·0.5 = 3.01, residuals
    /// −0.03, 0.09, −0.09, 0.03, SS_E = 0.018, SS_T = 9 + 0.81 + 0.81 + 9 = 19.62.
    #[test]
    fn simple_regression_by_hand() {
        let m = Model::new(&["x"], &ModelSpec::Linear).unwrap();
        let x = vec![vec![-1.0], vec![0.0], vec![1.0], vec![2.0]];
        let f = Regression::fit(&m, &x, &[1.0, 3.1, 4.9, 7.0]).unwrap();
        assert!((f.coefficients()[0].estimate - 3.01).abs() < EXACT_FIT);
        assert!((f.coefficients()[1].estimate - 1.98).abs() < EXACT_FIT);
        let a = f.anova();
        assert!((a.residual.ss - 0.018).abs() < EXACT_FIT);
        assert!((a.total.ss - 19.62).abs() < EXACT_FIT);
        assert_eq!((a.regression.dof, a.residual.dof, a.total.dof), (1, 2, 3));
        // se(β1) = √(MS_E/Sxx) = √(0.009/5).
        assert!((f.coefficients()[1].std_error - (0.009_f64 / 5.0).sqrt()).abs() < EXACT_FIT);
        // A single linear term has VIF 1.
        assert!((f.coefficients()[1].vif.unwrap() - 1.0).abs() < EXACT_FIT);
        // F0 = t0² for one regressor; the p-values agree.
        let t = f.coefficients()[1].t;
        assert!((a.regression.f - t * t).abs() < 1e-9 * t * t);
        assert!((a.regression.p - f.coefficients()[1].p).abs() < 1e-12);
        // PRESS by brute force: refit without each run.
        let mut press = 0.0;
        for i in 0..4 {
            let xs: Vec<Vec<f64>> = (0..4).filter(|&j| j != i).map(|j| x[j].clone()).collect();
            let ys: Vec<f64> = (0..4)
                .filter(|&j| j != i)
                .map(|j| [1.0, 3.1, 4.9, 7.0][j])
                .collect();
            let g = Regression::fit(&m, &xs, &ys).unwrap();
            press += ([1.0, 3.1, 4.9, 7.0][i] - g.value_at(&x[i])).powi(2);
        }
        assert!((f.press().unwrap() - press).abs() < 1e-10);
        let p = f.predict(&[0.5], 0.95).unwrap();
        assert!(p.confidence.0 < p.value && p.value < p.confidence.1);
        assert!(p.prediction.0 < p.confidence.0 && p.confidence.1 < p.prediction.1);
    }

    #[test]
    fn aliased_terms_are_named() {
        // On a 2-level factorial x1² is the constant: aliased.
        let d = Design::full_factorial(2, 0).unwrap().points();
        let m = Model::new(
            &["a", "b"],
            &ModelSpec::Terms(vec!["1".into(), "a".into(), "a^2".into()]),
        )
        .unwrap();
        let r = Regression::fit(&m, &d, &[1.0, 2.0, 3.0, 5.0]);
        assert!(
            matches!(&r, Err(DoeRsmError::RankDeficient { aliased }) if aliased == &["a^2".to_owned()]),
            "{r:?}"
        );
        let q = Model::new(&["a", "b"], &ModelSpec::Quadratic).unwrap();
        assert!(matches!(
            Regression::fit(&q, &d, &[1.0, 2.0, 3.0, 5.0]),
            Err(DoeRsmError::TooFewRuns { runs: 4, terms: 6 })
        ));
    }

    #[test]
    fn bad_data_is_a_typed_error() {
        let m = Model::new(&["a", "b"], &ModelSpec::Linear).unwrap();
        let x = vec![
            vec![0.0, 1.0],
            vec![1.0, 0.0],
            vec![1.0, 1.0],
            vec![0.0, 0.0],
        ];
        assert!(matches!(
            Regression::fit(&m, &x, &[2.0; 4]),
            Err(DoeRsmError::ConstantResponse(_))
        ));
        assert!(matches!(
            Regression::fit(&m, &x, &[1.0, f64::NAN, 2.0, 3.0]),
            Err(DoeRsmError::NonFiniteData { run: 2, .. })
        ));
        let mut bad = x.clone();
        bad[2][1] = f64::INFINITY;
        assert!(matches!(
            Regression::fit(&m, &bad, &[1.0, 2.0, 3.0, 4.0]),
            Err(DoeRsmError::NonFiniteData { ref what, run: 3, .. }) if what == "b"
        ));
        assert!(matches!(
            Regression::fit(&m, &x, &[1.0, 2.0]),
            Err(DoeRsmError::DimensionMismatch { .. })
        ));
    }

    /// Replicated centre runs give pure error; SS_LOF + SS_PE = SS_E.
    #[test]
    fn lack_of_fit_splits_the_residual() {
        let d = Design::central_composite(2, Alpha::Rotatable, Placement::Circumscribed, 5)
            .unwrap()
            .points();
        let e = noise(d.len(), 3);
        let y: Vec<f64> = d
            .iter()
            .zip(&e)
            .map(|(x, e)| 1.0 + x[0] + 0.5 * x[1] * x[1] + e)
            .collect();
        let m = Model::new(&["a", "b"], &ModelSpec::Linear).unwrap();
        let f = Regression::fit(&m, &d, &y).unwrap();
        let l = f.anova().lack_of_fit.unwrap();
        assert_eq!(l.pure_error.dof, 4);
        assert_eq!(l.lack_of_fit.dof, f.anova().residual.dof - 4);
        assert!((l.lack_of_fit.ss + l.pure_error.ss - f.anova().residual.ss).abs() < 1e-12);
    }

    /// Normal equations on centred, scaled columns against Householder QR: both are backward
    /// stable for these conditions (κ(C) ≤ a few hundred), so the tables agree to a few hundred ε.
    const NORMAL_VS_QR: f64 = 1e-11;

    /// The fast path of `Regression::fit` (normal equations) gives QR's table: random points in
    /// 5 factors (the bench's shape), a rotatable CCD with replicates, and shifted factors
    /// (a correlated quadratic).
    #[test]
    fn normal_equations_agree_with_qr() {
        let mut r = SplitMix64::new(11);
        let cube: Vec<Vec<f64>> = (0..200)
            .map(|_| (0..5).map(|_| 3.4 * (r.next_f64() - 0.5)).collect())
            .collect();
        let ccd = Design::central_composite(3, Alpha::Rotatable, Placement::Circumscribed, 4)
            .unwrap()
            .points();
        let shifted: Vec<Vec<f64>> = ccd
            .iter()
            .map(|x| x.iter().map(|v| 2.0 * v + 3.0).collect())
            .collect();
        for (names, points) in [
            (vec!["a", "b", "c", "d", "e"], cube),
            (vec!["a", "b", "c"], ccd),
            (vec!["a", "b", "c"], shifted),
        ] {
            let model = Model::new(&names, &ModelSpec::Quadratic).unwrap();
            let e = noise(points.len(), 5);
            let y: Vec<f64> = points
                .iter()
                .zip(&e)
                .map(|(x, e)| 1.0 + x[0] - 0.4 * x[1] * x[1] + 0.2 * x[0] * x[2] + e)
                .collect();
            let ne = NormalEquations::solve(model.terms(), &points, &y);
            assert!(
                ne.is_some(),
                "{} runs: normal equations refused",
                points.len()
            );
            let fast = Regression::fit(&model, &points, &y).unwrap();
            let names = model.term_names();
            let ls = LeastSquares::new(model.terms(), &points, &y, &|j| names[j].clone()).unwrap();
            let qr = Regression::from_least_squares(model.clone(), &ls, &points, &y);
            let close = |a: f64, b: f64, what: &str| {
                assert!(
                    (a - b).abs() <= NORMAL_VS_QR * a.abs().max(b.abs()).max(1e-300),
                    "{what}: {a} vs {b}"
                );
            };
            for (f, q) in fast.coefficients().iter().zip(qr.coefficients()) {
                close(f.estimate, q.estimate, &f.term);
                close(f.std_error, q.std_error, &f.term);
                close(f.vif.unwrap_or(0.0), q.vif.unwrap_or(0.0), &f.term);
                // p-values are a continuous function of t; t agrees to NORMAL_VS_QR.
                assert!(
                    (f.p - q.p).abs() <= 1e-9,
                    "{}: p {} vs {}",
                    f.term,
                    f.p,
                    q.p
                );
            }
            close(fast.anova().residual.ss, qr.anova().residual.ss, "SS_E");
            close(fast.press().unwrap(), qr.press().unwrap(), "PRESS");
            for (a, b) in fast.leverage().iter().zip(qr.leverage()) {
                close(*a, *b, "leverage");
            }
            for (a, b) in fast.residuals().iter().zip(qr.residuals()) {
                assert!((a - b).abs() <= NORMAL_VS_QR, "residual {a} vs {b}");
            }
            let x0 = vec![0.3; names.len().min(5).min(points[0].len())];
            let (pf, pq) = (
                fast.predict(&x0, 0.95).unwrap(),
                qr.predict(&x0, 0.95).unwrap(),
            );
            close(pf.std_error, pq.std_error, "prediction se");
            assert_eq!(
                fast.anova().lack_of_fit.is_some(),
                qr.anova().lack_of_fit.is_some()
            );
        }
    }

    /// An ill-conditioned design is refused by the normal equations (and fitted by QR).
    #[test]
    fn ill_conditioned_designs_go_to_qr() {
        // x2 = x1 + 1e-7·noise: nearly aliased, cond(C) ≈ 1e14.
        let mut r = SplitMix64::new(3);
        let points: Vec<Vec<f64>> = (0..40)
            .map(|_| {
                let a = r.next_f64();
                vec![a, a + 1e-7 * r.next_f64()]
            })
            .collect();
        let model = Model::new(&["a", "b"], &ModelSpec::Linear).unwrap();
        let y = noise(points.len(), 9);
        assert!(NormalEquations::solve(model.terms(), &points, &y).is_none());
        assert!(Regression::fit(&model, &points, &y).is_ok());
    }

    /// The shared-dof Student tail is statrs's `2·StudentsT::sf(|t|)` to the last bit.
    #[test]
    fn student_tail_equals_statrs() {
        for dof in [1.0, 2.0, 3.0, 7.0, 12.0, 979.0, 1e5] {
            let tail = StudentTail::new(dof);
            let statrs = StudentsT::new(0.0, 1.0, dof).unwrap();
            for t in [0.0, 1e-9, 0.01, 0.3, 1.0, 2.2, -3.5, 10.0, 35.0, 104.5, 1e4] {
                let expected = 2.0 * statrs.sf(f64::abs(t));
                let got = tail.two_sided(t);
                assert_eq!(
                    got.to_bits(),
                    expected.to_bits(),
                    "dof {dof} t {t}: {got} vs {expected}"
                );
            }
        }
    }

    fn seeded() -> ProptestConfig {
        ProptestConfig {
            rng_seed: RngSeed::Fixed(0x5253_4d31),
            cases: 64,
            ..ProptestConfig::default()
        }
    }

    proptest! {
        #![proptest_config(seeded())]

        /// A response that is exactly a full quadratic is recovered exactly.
        #[test]
        fn exact_quadratic_is_recovered(beta in proptest::collection::vec(-5.0..5.0_f64, 10), seed in 0u64..1000) {
            let d = ccd3();
            let m = Model::new(&["x1", "x2", "x3"], &ModelSpec::Quadratic).unwrap();
            // Tiny noise (1e-13) keeps SS_E > 0 so that the tests are defined, far below EXACT_FIT.
            let e = noise(d.len(), seed);
            let y: Vec<f64> = d.iter().zip(&e).map(|(x, e)| {
                m.row(x).iter().zip(&beta).map(|(a, b)| a * b).sum::<f64>() + 1e-13 * e
            }).collect();
            let f = Regression::fit(&m, &d, &y).unwrap();
            for (c, b) in f.coefficients().iter().zip(&beta) {
                prop_assert!((c.estimate - b).abs() <= EXACT_FIT * (1.0 + b.abs()), "{} {} {}", c.term, c.estimate, b);
            }
        }

        /// R² does not change when the factors are rescaled affinely (a full quadratic spans the
        /// same column space after x → a·x + b).
        #[test]
        fn r_squared_is_affine_invariant(scale in proptest::collection::vec(0.1..10.0_f64, 3),
                                         shift in proptest::collection::vec(-3.0..3.0_f64, 3),
                                         seed in 0u64..1000) {
            let d = ccd3();
            let m = Model::new(&["x1", "x2", "x3"], &ModelSpec::Quadratic).unwrap();
            let e = noise(d.len(), seed);
            let y: Vec<f64> = d.iter().zip(&e).map(|(x, e)| x[0] - 0.3 * x[1] * x[2] + e).collect();
            let moved: Vec<Vec<f64>> = d.iter().map(|x| (0..3).map(|j| scale[j] * x[j] + shift[j]).collect()).collect();
            let r1 = Regression::fit(&m, &d, &y).unwrap().r_squared();
            let r2 = Regression::fit(&m, &moved, &y).unwrap().r_squared();
            prop_assert!((r1 - r2).abs() < 1e-9, "{r1} vs {r2}");
        }

        /// With the rotatable α, the prediction variance x0ᵀ(XᵀX)⁻¹x0 of the full quadratic
        /// depends only on ‖x0‖ (Box & Hunter 1957).
        #[test]
        fn rotatable_variance_depends_on_radius_only(u in proptest::collection::vec(-1.0..1.0_f64, 3),
                                                     v in proptest::collection::vec(-1.0..1.0_f64, 3),
                                                     radius in 0.0..1.7_f64) {
            let d = Design::central_composite(3, Alpha::Rotatable, Placement::Circumscribed, 3).unwrap().points();
            let m = Model::new(&["x1", "x2", "x3"], &ModelSpec::Quadratic).unwrap();
            let e = noise(d.len(), 1);
            let f = Regression::fit(&m, &d, &e).unwrap();
            let on_sphere = |w: &[f64]| -> Option<Vec<f64>> {
                let n = w.iter().map(|a| a * a).sum::<f64>().sqrt();
                (n > 1e-3).then(|| w.iter().map(|a| a * radius / n).collect())
            };
            if let (Some(a), Some(b)) = (on_sphere(&u), on_sphere(&v)) {
                let sa = f.predict(&a, 0.95).unwrap().std_error;
                let sb = f.predict(&b, 0.95).unwrap().std_error;
                prop_assert!((sa - sb).abs() <= 1e-9 * sa.max(1e-300), "{sa} vs {sb}");
            }
        }
    }
}
