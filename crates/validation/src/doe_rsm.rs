//! Evaluators of `raildyn-doe-rsm` cases (the freight derailment paper, §4–5, Tables 3–9):
//! design levels, natural values of the 45 runs, and the chain full quadratic fit → stepwise →
//! reduced model → ANOVA → optimum on the W3L response vectors of `fixtures/doe-rsm/`.

use raildyn_doe_rsm::{
    Alpha, DataTable, Design, FactorCoding, Model, ModelSpec, Placement, QuadraticSurface, Region,
    Regression, Selection, Sense, StepwiseOptions, Termination, stepwise,
};
use serde::Deserialize;

/// A rotatable (or other) central composite design, as a case names it.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CcdSpec {
    /// Number of continuous factors k.
    pub factors: usize,
    /// `rotatable`, `orthogonal`, `face-centred`, `spherical` or a number.
    pub alpha: String,
    /// Centre points n0.
    pub center_points: usize,
}

impl CcdSpec {
    fn design(&self) -> Result<Design, String> {
        let alpha = match self.alpha.as_str() {
            "rotatable" => Alpha::Rotatable,
            "orthogonal" => Alpha::Orthogonal,
            "face-centred" => Alpha::FaceCentred,
            "spherical" => Alpha::Spherical,
            other => Alpha::Value(
                other
                    .parse()
                    .map_err(|_| format!("unknown alpha '{other}'"))?,
            ),
        };
        Design::central_composite(
            self.factors,
            alpha,
            Placement::Circumscribed,
            self.center_points,
        )
        .map_err(|e| e.to_string())
    }
}

/// `doe-ccd-alpha`: the axial distance α of a design.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AlphaCase {
    /// The design.
    pub design: CcdSpec,
}

/// `doe-coding`: the natural value (SI) of a coded level x = `coded` + `alphas`·α, the factor's
/// range [low, high] mapped onto the design's extreme levels ±α (Table 3).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CodingCase {
    /// The design.
    pub design: CcdSpec,
    /// Lower end t_min (SI).
    pub low: f64,
    /// Upper end t_max (SI).
    pub high: f64,
    /// Coded part in units [-].
    #[serde(default)]
    pub coded: f64,
    /// Coded part in multiples of α [-].
    #[serde(default)]
    pub alphas: f64,
}

/// `doe-categorical-run`: the natural value (SI) of one factor in the runs `ids` of the design
/// replicated over `levels` (Table 4); all the runs must agree.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CategoricalRunCase {
    /// The design.
    pub design: CcdSpec,
    /// The categorical levels, in ID order.
    pub levels: Vec<String>,
    /// Run IDs (1-based), one per level.
    pub ids: Vec<usize>,
    /// Factor index, 1-based.
    pub factor: usize,
    /// Lower end t_min of the factor (SI).
    pub low: f64,
    /// Upper end t_max of the factor (SI).
    pub high: f64,
}

/// The stepwise chain on a response file: full quadratic over `factors`, stepwise with
/// `stepwiselm`'s defaults from the constant, the selection checked against `expected_terms`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChainSpec {
    /// CSV file under `fixtures/`.
    pub data: String,
    /// Factor columns (coded).
    pub factors: Vec<String>,
    /// Response column.
    pub response: String,
    /// The terms the selection must keep, in model order.
    pub expected_terms: Vec<String>,
}

/// `rsm-stepwise-fit`: a statistic of the reduced model (`anova.regression.ss`, …,
/// `coef.<term>.estimate|std_error|t|p`, `selected-terms`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StepwiseFitCase {
    /// The chain.
    pub chain: ChainSpec,
    /// Which statistic.
    pub statistic: String,
}

/// `rsm-stepwise-optimum`: the maximum of the reduced surface on the box [−α, α]^k, by
/// `interior-point` or `exact`; `output` is `value` or the natural value (SI) of a factor given
/// its range (`natural-factor`, `low`, `high`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StepwiseOptimumCase {
    /// The chain.
    pub chain: ChainSpec,
    /// The design whose α bounds the box.
    pub design: CcdSpec,
    /// `interior-point` or `exact`.
    pub method: String,
    /// `value` or `natural`.
    pub output: String,
    /// For `natural`: the factor's column name.
    #[serde(default)]
    pub natural_factor: Option<String>,
    /// For `natural`: t_min (SI).
    #[serde(default)]
    pub low: Option<f64>,
    /// For `natural`: t_max (SI).
    #[serde(default)]
    pub high: Option<f64>,
}

pub(super) fn alpha(c: &AlphaCase) -> Result<f64, String> {
    c.design
        .design()?
        .alpha()
        .ok_or_else(|| "not a central composite design".into())
}

pub(super) fn coding(c: &CodingCase) -> Result<f64, String> {
    let d = c.design.design()?;
    let a = d.alpha().unwrap_or(1.0);
    let coding = FactorCoding::new(c.low, c.high, d.extreme()).map_err(|e| e.to_string())?;
    coding
        .to_natural(c.coded + c.alphas * a)
        .map_err(|e| e.to_string())
}

pub(super) fn categorical_run(c: &CategoricalRunCase) -> Result<f64, String> {
    let base = c.design.design()?;
    let d = base.replicate_over(&c.levels).map_err(|e| e.to_string())?;
    let j = c
        .factor
        .checked_sub(1)
        .filter(|&j| j < d.factors())
        .ok_or_else(|| format!("factor {} out of 1..={}", c.factor, d.factors()))?;
    let coding = FactorCoding::new(c.low, c.high, d.extreme()).map_err(|e| e.to_string())?;
    let mut value: Option<f64> = None;
    for (&id, level) in c.ids.iter().zip(&c.levels) {
        let run = d
            .runs()
            .iter()
            .find(|r| r.id == id)
            .ok_or_else(|| format!("no run with ID {id}"))?;
        if run.level.as_deref() != Some(level.as_str()) {
            return Err(format!(
                "run {id} has level {:?}, the case expects {level}",
                run.level
            ));
        }
        let t = coding.to_natural(run.coded[j]).map_err(|e| e.to_string())?;
        if let Some(v) = value
            && v.to_bits() != t.to_bits()
        {
            return Err(format!("runs {:?} disagree: {v} vs {t}", c.ids));
        }
        value = Some(t);
    }
    value.ok_or_else(|| "no run IDs".into())
}

/// Full quadratic fit (must succeed), then stepwise; the selection must be `expected_terms`.
fn chain(c: &ChainSpec) -> Result<(Selection, Vec<Vec<f64>>), String> {
    let path = super::fixtures().join(&c.data);
    let table = DataTable::read_csv(&path).map_err(|e| e.to_string())?;
    let points = table.points(&c.factors).map_err(|e| e.to_string())?;
    let y = table.column(&c.response).map_err(|e| e.to_string())?;
    let full = Model::new(&c.factors, &ModelSpec::Quadratic).map_err(|e| e.to_string())?;
    Regression::fit(&full, &points, y).map_err(|e| format!("full quadratic fit: {e}"))?;
    let s = stepwise(&full, &points, y, StepwiseOptions::default()).map_err(|e| e.to_string())?;
    if s.termination != Termination::Converged {
        return Err("stepwise did not converge".into());
    }
    let names = s.fit.model().term_names();
    if names != c.expected_terms {
        return Err(format!(
            "stepwise selected {names:?}, the case expects {:?}",
            c.expected_terms
        ));
    }
    Ok((s, points))
}

pub(super) fn stepwise_fit(c: &StepwiseFitCase) -> Result<f64, String> {
    let (s, _) = chain(&c.chain)?;
    let f = &s.fit;
    let a = f.anova();
    let parts: Vec<&str> = c.statistic.split('.').collect();
    match parts.as_slice() {
        ["selected-terms"] => Ok(f.coefficients().len() as f64),
        ["anova", "regression", "dof"] => Ok(a.regression.dof as f64),
        ["anova", "regression", "ss"] => Ok(a.regression.ss),
        ["anova", "regression", "ms"] => Ok(a.regression.ms),
        ["anova", "regression", "f"] => Ok(a.regression.f),
        ["anova", "regression", "p"] => Ok(a.regression.p),
        ["anova", "residual", "dof"] => Ok(a.residual.dof as f64),
        ["anova", "residual", "ss"] => Ok(a.residual.ss),
        ["anova", "residual", "ms"] => Ok(a.residual.ms),
        ["anova", "total", "dof"] => Ok(a.total.dof as f64),
        ["anova", "total", "ss"] => Ok(a.total.ss),
        ["coef", term, what] => {
            let k = f
                .coefficient(term)
                .ok_or_else(|| format!("no term '{term}' in the reduced model"))?;
            match *what {
                "estimate" => Ok(k.estimate),
                "std_error" => Ok(k.std_error),
                "t" => Ok(k.t),
                "p" => Ok(k.p),
                other => Err(format!("unknown coefficient statistic '{other}'")),
            }
        }
        _ => Err(format!("unknown statistic '{}'", c.statistic)),
    }
}

pub(super) fn stepwise_optimum(c: &StepwiseOptimumCase) -> Result<f64, String> {
    let (s, _) = chain(&c.chain)?;
    let d = c.design.design()?;
    let a = d.extreme();
    let surface = QuadraticSurface::from_regression(&s.fit).map_err(|e| e.to_string())?;
    let region = Region::Box(a);
    let opt = match c.method.as_str() {
        "interior-point" => surface
            .optimize_interior_point(region, Sense::Maximize)
            .map_err(|e| e.to_string())?,
        "exact" => surface
            .optimize_exact(region, Sense::Maximize)
            .map_err(|e| e.to_string())?,
        other => return Err(format!("unknown method '{other}'")),
    };
    if !opt.converged {
        return Err("optimisation did not converge".into());
    }
    match c.output.as_str() {
        "value" => Ok(opt.value),
        "natural" => {
            let name = c
                .natural_factor
                .as_deref()
                .ok_or("natural needs natural_factor")?;
            let j = c
                .chain
                .factors
                .iter()
                .position(|f| f == name)
                .ok_or_else(|| format!("no factor '{name}'"))?;
            let (low, high) = c.low.zip(c.high).ok_or("natural needs low and high")?;
            FactorCoding::new(low, high, a)
                .and_then(|k| k.to_natural(opt.coded[j]))
                .map_err(|e| e.to_string())
        }
        other => Err(format!("unknown output '{other}'")),
    }
}
