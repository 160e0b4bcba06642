//! Evaluators of `raildyn-study` cases: the freight paper's derailment study (§4–5) run with
//! the embedded simulator, its surfaces and their maxima, against the paper's Tables 5–9.
//!
//! The study runs once per process, into `target/derailment-study/<study file stem>` (or
//! under `$CARGO_TARGET_DIR`): every run whose result is there with its current input hash is
//! reused, so `cargo test` and `cargo xtask validate` share one set of simulations.

use raildyn_study::collect::{Surface, surfaces};
use raildyn_study::execute::{self, Folder, RunResult, read_result};
use raildyn_study::file::Quantity;
use raildyn_study::{Plan, Study};
use serde::Deserialize;
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex, OnceLock};

/// A quantity of a study.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyCase {
    /// Study file relative to `fixtures/`.
    pub study: String,
    /// `surface_max` (the maximum of the selected surface of `quantity` on `wheel` at
    /// `level`), `coefficient` (its coefficient of `term`, 0 when the selection left the term
    /// out), `significant_levels` (the number of levels whose surface has `term` significant),
    /// `max_over_runs` (the largest value of `quantity` on any wheel in any run).
    pub output: String,
    /// `y_over_q` or `delta_q_over_q0`.
    pub quantity: String,
    /// The wheel (`3L`).
    #[serde(default)]
    pub wheel: Option<String>,
    /// The level (`none`, `W2R`, `W4R`).
    #[serde(default)]
    pub level: Option<String>,
    /// The term (`x1`, `x1^2`, `x1:x3`).
    #[serde(default)]
    pub term: Option<String>,
}

/// A study run and analysed.
struct Analysed {
    surfaces: Vec<Surface>,
    results: Vec<RunResult>,
}

type Cache = Mutex<HashMap<String, Result<Arc<Analysed>, String>>>;

fn cache() -> &'static Cache {
    static CACHE: OnceLock<Cache> = OnceLock::new();
    CACHE.get_or_init(|| Mutex::new(HashMap::new()))
}

/// The study directory under the target folder.
fn study_dir(study: &str) -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map_or_else(|| super::fixtures().join("../target"), PathBuf::from);
    let stem = std::path::Path::new(study)
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    target.join("derailment-study").join(stem)
}

fn analyse(study_file: &str) -> Result<Arc<Analysed>, String> {
    let mut cache = cache().lock().map_err(|e| e.to_string())?;
    if let Some(done) = cache.get(study_file) {
        return done.clone();
    }
    let computed = (|| -> Result<Arc<Analysed>, String> {
        let study = Study::read(&super::fixtures().join(study_file)).map_err(|e| e.to_string())?;
        let plan = Plan::new(&study).map_err(|e| e.to_string())?;
        let dir = study_dir(study_file);
        plan.write(&dir).map_err(|e| e.to_string())?;
        let all: Vec<usize> = (0..plan.runs.len()).collect();
        let jobs = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
        let outcomes =
            execute::run(&study, &plan, &dir, &all, jobs, &|_| {}).map_err(|e| e.to_string())?;
        if let Some(failed) = outcomes.iter().find(|o| o.result.is_err()) {
            return Err(format!("run {} failed: {:?}", failed.id, failed.result));
        }
        let fitted = surfaces(&study, &plan, &dir).map_err(|e| e.to_string())?;
        let results = plan
            .runs
            .iter()
            .map(|r| {
                read_result(&dir, Folder::Runs, &r.id).ok_or_else(|| format!("no result {}", r.id))
            })
            .collect::<Result<Vec<_>, String>>()?;
        Ok(Arc::new(Analysed {
            surfaces: fitted,
            results,
        }))
    })();
    cache.insert(study_file.to_owned(), computed.clone());
    computed
}

fn quantity(name: &str) -> Result<Quantity, String> {
    match name {
        "y_over_q" => Ok(Quantity::YOverQ),
        "delta_q_over_q0" => Ok(Quantity::DeltaQOverQ0),
        other => Err(format!(
            "unknown quantity '{other}' (y_over_q, delta_q_over_q0)"
        )),
    }
}

/// Evaluate a [`StudyCase`].
pub(super) fn evaluate(c: &StudyCase) -> Result<f64, String> {
    let analysed = analyse(&c.study)?;
    let q = quantity(&c.quantity)?;
    let surface = |level: Option<&str>| {
        let wheel = c.wheel.as_deref().ok_or("this output needs wheel")?;
        analysed
            .surfaces
            .iter()
            .find(|s| s.quantity == q && s.wheel == wheel && s.level.as_deref() == level)
            .ok_or_else(|| format!("no surface of {} on {wheel} at {level:?}", c.quantity))
    };
    let term = || c.term.as_deref().ok_or("this output needs term");
    match c.output.as_str() {
        "surface_max" => Ok(surface(c.level.as_deref())?.optimum_value),
        "coefficient" => {
            let t = term()?;
            Ok(surface(c.level.as_deref())?
                .selected
                .coefficient(t)
                .map_or(0.0, |k| k.estimate))
        }
        "significant_levels" => {
            let t = term()?;
            let wheel = c.wheel.as_deref().ok_or("significant_levels needs wheel")?;
            #[allow(clippy::cast_precision_loss)]
            let n = analysed
                .surfaces
                .iter()
                .filter(|s| s.quantity == q && s.wheel == wheel)
                .filter(|s| s.significant.iter().any(|x| x == t))
                .count() as f64;
            Ok(n)
        }
        "max_over_runs" => Ok(analysed
            .results
            .iter()
            .flat_map(|r| r.wheels.values())
            .map(|w| match q {
                Quantity::YOverQ => w.y_over_q,
                Quantity::DeltaQOverQ0 => w.delta_q_over_q0,
            })
            .fold(f64::MIN, f64::max)),
        other => Err(format!(
            "unknown output '{other}' (surface_max, coefficient, significant_levels, max_over_runs)"
        )),
    }
}
