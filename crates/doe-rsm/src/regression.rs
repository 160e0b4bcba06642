//! Least squares by Householder QR (faer) with the significance tests of a response surface:
//! coefficient table, ANOVA with lack of fit, R², adjusted and predicted R², PRESS, VIF and
//! confidence/prediction intervals.
//!
//! # Formulas
//! Freight derailment paper eq. (10)–(11) define β; it is computed from X = QR, never from
//! (XᵀX)⁻¹ (Montgomery, Peck & Vining, *Introduction to Linear Regression Analysis*, §3):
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
    if let Some(&first) = response.first() {
        if response.iter().all(|&y| y.to_bits() == first.to_bits()) {
            return Err(DoeRsmError::ConstantResponse(first));
        }
    }
    Ok(())
}

/// The model matrix X (eq. 11).
pub(crate) fn model_matrix(terms: &[Term], points: &[Vec<f64>]) -> Mat<f64> {
    let mut x = Mat::<f64>::zeros(points.len(), terms.len());
    for (j, t) in terms.iter().enumerate() {
        let col = x.col_as_slice_mut(j);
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
    x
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
        // R⁻¹ by back substitution, column by column of the identity.
        let mut rinv = Mat::<f64>::zeros(p, p);
        for c in 0..p {
            for i in (0..=c).rev() {
                let mut s = if i == c { 1.0 } else { 0.0 };
                for k in i + 1..=c {
                    s -= qr.r(i, k) * rinv[(k, c)];
                }
                rinv[(i, c)] = s / qr.r(i, i);
            }
        }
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
        let p = self.terms();
        (0..p)
            .map(|j| (j..p).map(|c| self.rinv[(j, c)].powi(2)).sum())
            .collect()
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

fn t_sf(t: f64, dof: usize) -> f64 {
    StudentsT::new(0.0, 1.0, dof as f64).map_or(f64::NAN, |d| d.sf(t))
}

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
        let n = response.len();
        let p = ls.terms();
        let has_constant = model.has_constant();
        let names = model.term_names();
        let mean = response.iter().sum::<f64>() / n as f64;
        let sst: f64 = if has_constant {
            response.iter().map(|y| (y - mean).powi(2)).sum()
        } else {
            response.iter().map(|y| y * y).sum()
        };
        let dof_e = n - p;
        let dof_t = if has_constant { n - 1 } else { n };
        let dof_r = dof_t - dof_e;
        let sse = ls.sse;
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
        let diag = ls.inverse_diagonal();
        let coefficients = (0..p)
            .map(|j| {
                let estimate = ls.beta[j];
                let std_error = (mse * diag[j]).sqrt();
                let t = estimate / std_error;
                let vif = (has_constant && !model.terms()[j].is_constant())
                    .then(|| diag[j] * ls.centred_ss[j]);
                Coefficient {
                    term: names[j].clone(),
                    estimate,
                    std_error,
                    t,
                    p: 2.0 * t_sf(t.abs(), dof_e),
                    vif,
                }
            })
            .collect();
        let leverage = ls.leverages(model.terms(), points);
        let press = leverage
            .iter()
            .zip(&ls.residuals)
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
            residuals: ls.residuals.clone(),
            rinv: ls.rinv.clone(),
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
    let mut order: Vec<usize> = (0..n).collect();
    let cmp = |a: &usize, b: &usize| {
        points[*a]
            .iter()
            .zip(&points[*b])
            .map(|(x, y)| x.total_cmp(y))
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
    };
    order.sort_by(cmp);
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
