//! From the runs' results to the paper's analysis (freight paper §4.3–5): for every response
//! (quantity, wheel) and categorical level, the full second-order fit (eq. 8–10) with its ANOVA,
//! the stepwise selection of the significant terms, and the maximum of the selected surface on
//! the design region (the box ±α; the paper's Table 5).

use crate::error::{Result, StudyError};
use crate::execute::{Folder, RunResult, State, Status, read_result};
use crate::file::{Quantity, Study};
use crate::plan::Plan;
use raildyn_doe_rsm::{
    Model, ModelSpec, QuadraticSurface, Region, Regression, Sense, StepwiseOptions, stepwise,
};
use std::path::Path;

/// The fitted surface of one response at one level.
#[derive(Debug, Clone)]
pub struct Surface {
    /// The quantity.
    pub quantity: Quantity,
    /// The wheel (`3L`).
    pub wheel: String,
    /// The categorical level (`none`, `W2R` …), if any.
    pub level: Option<String>,
    /// The responses the fits are of, in design order [-].
    pub values: Vec<f64>,
    /// The full quadratic fit.
    pub full: Regression,
    /// The stepwise-selected fit.
    pub selected: Regression,
    /// The selected model's terms with p below the study's significance level, other than
    /// the constant (`x1`, `x3`, `x1^2` …).
    pub significant: Vec<String>,
    /// The maximum of the selected surface on the box ±α: coded point.
    pub optimum_coded: Vec<f64>,
    /// Its natural values (the factors' units).
    pub optimum_natural: Vec<f64>,
    /// The surface's value there [-].
    pub optimum_value: f64,
}

/// The results of every run of the plan, in plan order.
///
/// # Errors
/// [`StudyError::Analysis`] naming the runs that are missing, failed or stale.
pub fn results(plan: &Plan, dir: &Path) -> Result<Vec<RunResult>> {
    let status = Status::of(plan, dir);
    let not_done: Vec<String> = status
        .runs
        .iter()
        .filter(|r| r.2 != State::Done)
        .map(|r| format!("{} ({})", r.1, r.2.name()))
        .collect();
    if !not_done.is_empty() {
        let shown: Vec<&str> = not_done.iter().take(8).map(String::as_str).collect();
        return Err(StudyError::Analysis(format!(
            "{} of {} runs are not done: {}{}; run `raildyn study run {}` first",
            not_done.len(),
            plan.runs.len(),
            shown.join(", "),
            if not_done.len() > shown.len() {
                ", …"
            } else {
                ""
            },
            dir.display()
        )));
    }
    plan.runs
        .iter()
        .map(|r| {
            read_result(dir, Folder::Runs, &r.id).ok_or_else(|| {
                StudyError::Analysis(format!("run {}: its result vanished while reading", r.id))
            })
        })
        .collect()
}

/// Fits every response of the study at every level.
///
/// # Errors
/// [`StudyError::Analysis`] if a run is not done or lacks a response's wheel; fit errors of
/// `raildyn-doe-rsm` (a design too small for the quadratic model).
pub fn surfaces(study: &Study, plan: &Plan, dir: &Path) -> Result<Vec<Surface>> {
    let results = results(plan, dir)?;
    let names: Vec<String> = (1..=study.factors.len()).map(|i| format!("x{i}")).collect();
    let upper = Model::new(&names, &ModelSpec::Quadratic)?;
    let options = StepwiseOptions::new(study.analysis.p_enter, study.analysis.p_remove)?
        .with_hierarchy(study.analysis.hierarchy);
    let region = Region::Box(plan.extreme);
    let mut out = Vec::new();
    for response in &study.responses {
        for wheel in &response.wheels {
            for level in study.levels() {
                let runs: Vec<&RunResult> = results.iter().filter(|r| r.level == level).collect();
                let points: Vec<Vec<f64>> = runs.iter().map(|r| r.coded.clone()).collect();
                let values = runs
                    .iter()
                    .map(|r| {
                        r.wheels
                            .get(wheel)
                            .map(|w| match response.quantity {
                                Quantity::YOverQ => w.y_over_q,
                                Quantity::DeltaQOverQ0 => w.delta_q_over_q0,
                            })
                            .ok_or_else(|| {
                                StudyError::Analysis(format!(
                                    "run {}: no wheel {wheel} in its result (wheels: {})",
                                    r.id,
                                    r.wheels.keys().cloned().collect::<Vec<_>>().join(", ")
                                ))
                            })
                    })
                    .collect::<Result<Vec<f64>>>()?;
                let full = Regression::fit(&upper, &points, &values)?;
                let selected = stepwise(&upper, &points, &values, options)?.fit;
                let significant = selected
                    .coefficients()
                    .iter()
                    .filter(|c| c.term != "1" && c.p < study.analysis.significance)
                    .map(|c| c.term.clone())
                    .collect();
                let surface = QuadraticSurface::from_regression(&selected)?;
                let optimum = surface.optimize_exact(region, Sense::Maximize)?;
                let optimum_natural = study
                    .factors
                    .iter()
                    .zip(&optimum.coded)
                    .map(|(f, &x)| f.coding.to_natural(x))
                    .collect::<raildyn_doe_rsm::Result<Vec<f64>>>()?;
                out.push(Surface {
                    quantity: response.quantity,
                    wheel: wheel.clone(),
                    level: level.clone(),
                    values,
                    full,
                    selected,
                    significant,
                    optimum_coded: optimum.coded,
                    optimum_natural,
                    optimum_value: optimum.value,
                });
            }
        }
    }
    Ok(out)
}

/// A surface's maximum checked by a simulation at its conditions (the paper's Table 9).
#[derive(Debug, Clone, PartialEq)]
pub struct Verification {
    /// The quantity.
    pub quantity: Quantity,
    /// The wheel.
    pub wheel: String,
    /// The level.
    pub level: Option<String>,
    /// The optimum's natural values.
    pub natural: Vec<f64>,
    /// The surface's maximum [-].
    pub predicted: f64,
    /// The simulated value at the optimum, or the run's error.
    pub simulated: std::result::Result<f64, String>,
}

impl Verification {
    /// (predicted − simulated)/simulated [-], as the paper's "relative difference".
    pub fn relative_difference(&self) -> Option<f64> {
        self.simulated
            .as_ref()
            .ok()
            .map(|s| (self.predicted - s) / s)
    }
}

/// Simulates each surface's optimum (one run per distinct level and point, results in
/// `DIR/verify/`, resumable as the plan's runs) and compares the simulated value with the
/// surface's maximum.
///
/// # Errors
/// As [`surfaces`]; [`StudyError::File`] if the results cannot be written.
pub fn verify(
    study: &Study,
    plan: &Plan,
    dir: &Path,
    jobs: usize,
    progress: &(dyn Fn(&crate::execute::Outcome) + Sync),
) -> Result<Vec<Verification>> {
    let fitted = surfaces(study, plan, dir)?;
    let mut runs: Vec<crate::plan::PlannedRun> = Vec::new();
    let mut of_surface = Vec::new();
    for s in &fitted {
        let existing = runs
            .iter()
            .position(|r| r.level == s.level && r.natural == s.optimum_natural);
        let k = match existing {
            Some(k) => k,
            None => {
                let id = format!(
                    "{}-{}-{}",
                    s.level.as_deref().unwrap_or("all"),
                    s.quantity.key(),
                    s.wheel
                );
                runs.push(crate::plan::point(
                    study,
                    runs.len(),
                    id,
                    s.level.clone(),
                    s.optimum_coded.clone(),
                    s.optimum_natural.clone(),
                )?);
                runs.len() - 1
            }
        };
        of_surface.push(k);
    }
    let refs: Vec<&crate::plan::PlannedRun> = runs.iter().collect();
    let outcomes = crate::execute::run_in(study, &refs, dir, Folder::Verify, jobs, progress)?;
    Ok(fitted
        .iter()
        .zip(of_surface)
        .map(|(s, k)| {
            let simulated = match &outcomes[k].result {
                Err(e) => Err(e.clone()),
                Ok(_) => read_result(dir, Folder::Verify, &runs[k].id)
                    .and_then(|r| r.wheels.get(&s.wheel).copied())
                    .map(|w| match s.quantity {
                        Quantity::YOverQ => w.y_over_q,
                        Quantity::DeltaQOverQ0 => w.delta_q_over_q0,
                    })
                    .ok_or_else(|| format!("no wheel {} in the verification run", s.wheel)),
            };
            Verification {
                quantity: s.quantity,
                wheel: s.wheel.clone(),
                level: s.level.clone(),
                natural: s.optimum_natural.clone(),
                predicted: s.optimum_value,
                simulated,
            }
        })
        .collect())
}
