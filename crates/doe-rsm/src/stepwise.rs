//! Stepwise selection of response-surface terms by partial F-tests, and backward elimination.
//!
//! # Method
//! MATLAB `stepwiselm`'s rule (Draper & Smith, *Applied Regression Analysis*, §15.2), from the
//! constant model (freight paper §5: "a stepwise regression method is used to determine which of
//! the regression coefficients are statistically significant"):
//! ```text
//! 1. for every candidate c not in the model: F_c = ΔSS_c/(SS_E,new/(n − p − 1)),
//!    ΔSS_c = (zᵀr)²/(zᵀz), z = c − Q Qᵀ c, r the current residual;
//!    if the smallest p-value P(F_{1, n−p−1} > F_c) < p_enter, add that term and repeat 1.
//! 2. for every term in the model (not the constant): F_j = t_j² = β_j²/(σ̂²·[(XᵀX)⁻¹]_jj);
//!    if the largest p-value P(F_{1, n−p} > F_j) > p_remove, remove that term and go to 1.
//! 3. stop.
//! ```
//! With `hierarchy`, a term enters only when all its divisors are in the model (x1^2 and x1:x2
//! need x1) and a term leaves only when no other model term contains it. Backward elimination is
//! step 2 alone, from the full model. Every step is reported; the loop is bounded and reports
//! whether it stopped by itself.

use crate::error::{DoeRsmError, Result};
use crate::model::{Model, Term};
use crate::regression::{LeastSquares, Regression, check_data, f_p_value, model_matrix};
use faer::Mat;

/// A candidate whose part orthogonal to the model, ‖z‖, is below this fraction of its norm is
/// aliased with the model on this design and cannot enter: z is formed as c − Q(Qᵀc), which
/// loses about κ·ε of ‖c‖, so the bound sits well above that (1e3 × the QR alias tolerance).
pub const ENTRY_ALIAS_TOLERANCE: f64 = 1e-9;

/// Defaults of MATLAB `stepwiselm`: p-to-enter 0.05, p-to-remove 0.10.
pub const DEFAULT_P_ENTER: f64 = 0.05;
/// See [`DEFAULT_P_ENTER`].
pub const DEFAULT_P_REMOVE: f64 = 0.10;

/// Options of a stepwise selection, checked at construction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepwiseOptions {
    p_enter: f64,
    p_remove: f64,
    hierarchy: bool,
    max_steps: usize,
}

impl Default for StepwiseOptions {
    fn default() -> Self {
        Self {
            p_enter: DEFAULT_P_ENTER,
            p_remove: DEFAULT_P_REMOVE,
            hierarchy: false,
            max_steps: 200,
        }
    }
}

impl StepwiseOptions {
    /// p-to-enter and p-to-remove, both in (0, 1), enter < remove (else the rule can cycle).
    ///
    /// # Errors
    /// [`DoeRsmError::InvalidProbability`]; [`DoeRsmError::InconsistentThresholds`].
    pub fn new(p_enter: f64, p_remove: f64) -> Result<Self> {
        for (name, value) in [("p-to-enter", p_enter), ("p-to-remove", p_remove)] {
            if !(value > 0.0 && value < 1.0) {
                return Err(DoeRsmError::InvalidProbability { name, value });
            }
        }
        if p_enter >= p_remove {
            return Err(DoeRsmError::InconsistentThresholds {
                enter: p_enter,
                remove: p_remove,
            });
        }
        Ok(Self {
            p_enter,
            p_remove,
            ..Self::default()
        })
    }

    /// Enforce the term hierarchy (default off, as `stepwiselm`).
    #[must_use]
    pub fn with_hierarchy(self, hierarchy: bool) -> Self {
        Self { hierarchy, ..self }
    }

    /// p-to-enter [-].
    pub fn p_enter(&self) -> f64 {
        self.p_enter
    }

    /// p-to-remove [-].
    pub fn p_remove(&self) -> f64 {
        self.p_remove
    }
}

/// Whether a step added or removed a term.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Action {
    /// The term entered the model.
    Add,
    /// The term left the model.
    Remove,
}

/// One step of the path.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// Added or removed.
    pub action: Action,
    /// The term's name.
    pub term: String,
    /// Its partial F statistic [-].
    pub f: f64,
    /// Its p-value [-].
    pub p: f64,
}

/// Why the selection stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Termination {
    /// No term passes p-to-enter and none fails p-to-remove.
    Converged,
    /// The step limit was reached (a cycle); the last model is reported.
    StepLimit,
}

/// The result of a selection: the final fit, the path and why it stopped.
#[derive(Debug, Clone)]
pub struct Selection {
    /// The final model's fit with its tests.
    pub fit: Regression,
    /// The steps, in order.
    pub steps: Vec<Step>,
    /// Why it stopped.
    pub termination: Termination,
}

fn fit_terms(
    model: &Model,
    terms: &[Term],
    points: &[Vec<f64>],
    response: &[f64],
) -> Result<LeastSquares> {
    LeastSquares::new(terms, points, response, &|j| terms[j].name(model.factors()))
}

/// Removal candidate with the largest p-value: (index in `terms`, F, p).
fn worst_term(
    terms: &[Term],
    ls: &LeastSquares,
    n: usize,
    hierarchy: bool,
) -> Option<(usize, f64, f64)> {
    let p = terms.len();
    let dof = n - p;
    let mse = ls.sse / dof as f64;
    let diag = ls.inverse_diagonal();
    (0..p)
        .filter(|&j| !terms[j].is_constant())
        .filter(|&j| {
            !hierarchy
                || !terms
                    .iter()
                    .enumerate()
                    .any(|(i, t)| i != j && terms[j].divides(t))
        })
        .map(|j| {
            let f = ls.beta[j].powi(2) / (mse * diag[j]);
            (j, f, f_p_value(f, 1, dof))
        })
        .max_by(|a, b| a.2.total_cmp(&b.2))
}

/// Entry candidate with the smallest p-value: (index in `candidates`, F, p).
fn best_candidate(
    terms: &[Term],
    candidates: &[Term],
    ls: &LeastSquares,
    points: &[Vec<f64>],
    hierarchy: bool,
) -> Option<(usize, f64, f64)> {
    let n = points.len();
    let p = terms.len();
    if n <= p + 1 {
        return None;
    }
    let dof = n - p - 1;
    let eligible: Vec<usize> = (0..candidates.len())
        .filter(|&c| !hierarchy || terms_divisors_present(&candidates[c], terms))
        .collect();
    if eligible.is_empty() {
        return None;
    }
    let chosen: Vec<Term> = eligible.iter().map(|&c| candidates[c].clone()).collect();
    let cmat = model_matrix(&chosen, points);
    let q = ls.qr.thin_q();
    let qtc = q.transpose() * &cmat;
    let z: Mat<f64> = &cmat - &q * &qtc;
    eligible
        .iter()
        .enumerate()
        .filter_map(|(col, &c)| {
            let zc = z.col_as_slice(col);
            let norm_c = cmat.col(col).norm_l2();
            let zz: f64 = zc.iter().map(|v| v * v).sum();
            if zz.sqrt() <= ENTRY_ALIAS_TOLERANCE * norm_c {
                return None; // aliased with the model on this design: it cannot enter
            }
            let zr: f64 = zc.iter().zip(&ls.residuals).map(|(a, b)| a * b).sum();
            let gain = (zr * zr / zz).min(ls.sse);
            let sse_new = ls.sse - gain;
            let f = if sse_new > 0.0 {
                gain / (sse_new / dof as f64)
            } else {
                f64::INFINITY
            };
            Some((c, f, f_p_value(f, 1, dof)))
        })
        .min_by(|a, b| a.2.total_cmp(&b.2))
}

fn terms_divisors_present(term: &Term, terms: &[Term]) -> bool {
    term.factors().iter().all(|&(j, p)| {
        // Every proper divisor obtained by lowering one power by one must be present.
        let mut lower: Vec<(usize, u32)> = term.factors().to_vec();
        let idx = lower.iter().position(|f| f.0 == j).unwrap_or(0);
        if p == 1 {
            lower.remove(idx);
        } else {
            lower[idx].1 -= 1;
        }
        let parent = Term::from_factors(lower);
        parent.is_constant() || terms.contains(&parent)
    })
}

/// Stepwise selection over the terms of `upper` (the largest model, e.g. the full quadratic),
/// starting from the constant model.
///
/// # Errors
/// As [`Regression::fit`] for the data; [`DoeRsmError::Empty`] if `upper` has no constant.
///
/// # Examples
/// ```
/// use raildyn_doe_rsm::{Alpha, Design, Model, ModelSpec, Placement, StepwiseOptions, stepwise};
/// let d = Design::central_composite(2, Alpha::Rotatable, Placement::Circumscribed, 3)?;
/// let y: Vec<f64> = d.points().iter().enumerate()
///     .map(|(i, x)| 1.0 + 2.0 * x[0] + 0.01 * ((i * 7 % 5) as f64 - 2.0)).collect();
/// let m = Model::new(&["a", "b"], &ModelSpec::Quadratic)?;
/// let s = stepwise(&m, &d.points(), &y, StepwiseOptions::default())?;
/// assert_eq!(s.fit.model().term_names(), ["1", "a"]);
/// # Ok::<(), raildyn_doe_rsm::DoeRsmError>(())
/// ```
pub fn stepwise(
    upper: &Model,
    points: &[Vec<f64>],
    response: &[f64],
    options: StepwiseOptions,
) -> Result<Selection> {
    check_data(upper, points, response)?;
    if !upper.has_constant() {
        return Err(DoeRsmError::Empty {
            what: "constant term of the upper model (stepwise starts from it)",
        });
    }
    let n = points.len();
    let mut terms = vec![Term::constant()];
    let mut candidates: Vec<Term> = upper
        .terms()
        .iter()
        .filter(|t| !t.is_constant())
        .cloned()
        .collect();
    let mut steps = Vec::new();
    let mut termination = Termination::StepLimit;
    let mut ls = fit_terms(upper, &terms, points, response)?;
    for _ in 0..options.max_steps {
        // Move term `index` of `from` to `to` and record the step.
        let mut shift = |action, from: &mut Vec<Term>, index, to: &mut Vec<Term>, f, p| {
            let t: Term = from.remove(index);
            let term = t.name(upper.factors());
            steps.push(Step { action, term, f, p });
            to.push(t);
        };
        if let Some((c, f, p)) = best_candidate(&terms, &candidates, &ls, points, options.hierarchy)
            && p < options.p_enter
        {
            shift(Action::Add, &mut candidates, c, &mut terms, f, p);
            ls = fit_terms(upper, &terms, points, response)?;
            continue;
        }
        if let Some((j, f, p)) = worst_term(&terms, &ls, n, options.hierarchy)
            && p > options.p_remove
        {
            shift(Action::Remove, &mut terms, j, &mut candidates, f, p);
            ls = fit_terms(upper, &terms, points, response)?;
            continue;
        }
        termination = Termination::Converged;
        break;
    }
    let model = upper.with_terms(order_like(upper, terms));
    let ls = fit_terms(&model, model.terms(), points, response)?;
    Ok(Selection {
        fit: Regression::from_least_squares(model, &ls, points, response),
        steps,
        termination,
    })
}

/// Terms in the order of the upper model (constant, linear, quadratic, interactions).
fn order_like(upper: &Model, terms: Vec<Term>) -> Vec<Term> {
    upper
        .terms()
        .iter()
        .filter(|t| terms.contains(t))
        .cloned()
        .collect()
}

/// Backward elimination from the full `model`: remove the term with the largest p-value while it
/// exceeds `p_remove` (the constant stays).
///
/// # Errors
/// As [`Regression::fit`]; [`DoeRsmError::InvalidProbability`] for `p_remove` outside (0, 1).
pub fn backward(
    model: &Model,
    points: &[Vec<f64>],
    response: &[f64],
    p_remove: f64,
    hierarchy: bool,
) -> Result<Selection> {
    if !(p_remove > 0.0 && p_remove < 1.0) {
        return Err(DoeRsmError::InvalidProbability {
            name: "p-to-remove",
            value: p_remove,
        });
    }
    check_data(model, points, response)?;
    let n = points.len();
    let mut terms = model.terms().to_vec();
    let mut steps = Vec::new();
    let mut ls = fit_terms(model, &terms, points, response)?;
    while let Some((j, f, p)) = worst_term(&terms, &ls, n, hierarchy) {
        if p <= p_remove {
            break;
        }
        let t = terms.remove(j);
        steps.push(Step {
            action: Action::Remove,
            term: t.name(model.factors()),
            f,
            p,
        });
        ls = fit_terms(model, &terms, points, response)?;
    }
    let reduced = model.with_terms(terms);
    Ok(Selection {
        fit: Regression::from_least_squares(reduced, &ls, points, response),
        steps,
        termination: Termination::Converged,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::{Alpha, Design, Placement};
    use crate::model::ModelSpec;
    use crate::rng::SplitMix64;

    /// y = 1 + 2·a + 0.8·b² + noise(±0.05) on a rotatable CCD with 4 centre runs, k = 3.
    fn data() -> (Model, Vec<Vec<f64>>, Vec<f64>) {
        let d = Design::central_composite(3, Alpha::Rotatable, Placement::Circumscribed, 4)
            .expect("valid design")
            .points();
        let mut r = SplitMix64::new(11);
        let y = d
            .iter()
            .map(|x| 1.0 + 2.0 * x[0] + 0.8 * x[1] * x[1] + 0.1 * (r.next_f64() - 0.5))
            .collect();
        let m = Model::new(&["a", "b", "c"], &ModelSpec::Quadratic).expect("valid model");
        (m, d, y)
    }

    #[test]
    fn stepwise_finds_the_active_terms() {
        let (m, d, y) = data();
        let s = stepwise(&m, &d, &y, StepwiseOptions::default()).unwrap();
        assert_eq!(s.termination, Termination::Converged);
        assert_eq!(s.fit.model().term_names(), ["1", "a", "b^2"]);
        assert_eq!(s.steps.len(), 2);
        assert_eq!(s.steps[0].term, "a"); // the strongest effect enters first
        assert!(s.steps.iter().all(|st| st.p < DEFAULT_P_ENTER));
        // Every term left out would have p ≥ p-to-enter; every kept term p ≤ p-to-remove.
        assert!(s.fit.coefficients().iter().all(|c| c.p <= DEFAULT_P_REMOVE));
    }

    #[test]
    fn backward_elimination_agrees() {
        let (m, d, y) = data();
        let b = backward(&m, &d, &y, DEFAULT_P_REMOVE, false).unwrap();
        let names = b.fit.model().term_names();
        assert!(names.contains(&"a".to_owned()) && names.contains(&"b^2".to_owned()));
        assert!(
            b.steps
                .iter()
                .all(|s| s.action == Action::Remove && s.p > DEFAULT_P_REMOVE)
        );
    }

    /// With the hierarchy, b² cannot enter without b; the final model is hierarchical.
    #[test]
    fn hierarchy_is_respected() {
        let (m, d, y) = data();
        let s = stepwise(&m, &d, &y, StepwiseOptions::default().with_hierarchy(true)).unwrap();
        let terms = s.fit.model().terms();
        for t in terms {
            for &(j, p) in t.factors() {
                if p == 2 {
                    assert!(terms.contains(&Term::linear(j)));
                }
            }
        }
    }

    #[test]
    fn options_are_checked() {
        assert!(matches!(
            StepwiseOptions::new(0.0, 0.1),
            Err(DoeRsmError::InvalidProbability { .. })
        ));
        assert!(matches!(
            StepwiseOptions::new(0.1, 0.05),
            Err(DoeRsmError::InconsistentThresholds { .. })
        ));
        let o = StepwiseOptions::new(0.01, 0.02).unwrap();
        assert!((o.p_enter() - 0.01).abs() < f64::EPSILON);
    }
}
