//! The plan of a study: its design replicated over the categorical levels, each run with its id,
//! coded and natural levels and its input hash (`DIR/plan.json`).
//!
//! The input hash is SHA-256 over everything that decides a run's result: the simulator's
//! settings with the contents (not the names) of the vehicle and layout files, the criteria
//! settings, the run's natural values (with what each drives and its scale) and its level, and
//! the crate's version. The responses and the analysis are not in it: a result holds every
//! wheel's values, so changing what `collect` reports re-runs nothing. Changing a factor's range
//! changes the natural values of the runs off the centre only, so only those become stale.

use crate::error::{Result, StudyError};
use crate::file::{Drive, Simulator, Study};
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};
use sha2::{Digest, Sha256};
use std::path::Path;

/// One run of the plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlannedRun {
    /// Position in the plan, 0-based: the index of `run --index` and of an array task.
    pub index: usize,
    /// Id: the level and the design's run number (`W2R-07`), or `r07` without levels.
    pub id: String,
    /// The categorical level, if any.
    pub level: Option<String>,
    /// The design's run number within its level, 1-based (the paper's simulation ID).
    pub design_run: usize,
    /// Coded levels x1 … xk [-].
    pub coded: Vec<f64>,
    /// Natural values, in the factors' order and units.
    pub natural: Vec<f64>,
    /// SHA-256 of the run's inputs (hex).
    pub hash: String,
}

/// The plan of a study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// The study's name.
    pub study: String,
    /// The study file, as given to `plan` (made absolute).
    pub study_file: String,
    /// Factor names x1 … xk, in order.
    pub factors: Vec<String>,
    /// Their units.
    pub units: Vec<String>,
    /// The design's extreme coded level (α of a CCD) [-].
    pub extreme: f64,
    /// The runs, level by level, each level in design order.
    pub runs: Vec<PlannedRun>,
}

/// SHA-256 of a file's bytes (hex).
fn file_hash(path: &Path) -> Result<String> {
    let bytes = std::fs::read(path).map_err(|e| StudyError::io(path, e))?;
    Ok(hex(&Sha256::digest(&bytes)))
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// The inputs shared by every run (simulator, files by content, criteria).
fn shared_inputs(study: &Study) -> Result<Value> {
    let simulator = match &study.simulator {
        Simulator::Embedded(e) => json!({
            "kind": "embedded",
            "vehicle_sha256": file_hash(&e.vehicle)?,
            "layout_sha256": file_hash(&e.layout)?,
            "irregularity": e.irregularity,
            "seed": e.seed,
            "scale": e.scale,
            "band_m": [e.band.0, e.band.1],
            "step_s": e.step,
            "sample_hz": e.sample_rate,
            "fade_in_m": e.fade_in,
            "speed_m_per_s": e.speed,
            "set": e.set,
        }),
        Simulator::Command(c) => json!({
            "kind": "command",
            "template": c.template,
            "static_load_n": c.static_load,
            "speed_m_per_s": c.speed,
        }),
    };
    let c = &study.criteria;
    Ok(json!({
        "raildyn_study": env!("CARGO_PKG_VERSION"),
        "simulator": simulator,
        "criteria": {
            "order": c.order,
            "cutoff_hz": c.cutoff,
            "grid_m": c.grid,
            "window_m": c.window,
            "step_m": c.step,
            "section_m": c.section.map(|(a, b)| [a, b]),
        },
    }))
}

/// The input hash of a run of `study` at natural values `natural` and level `level`.
fn run_hash(study: &Study, shared: &Value, natural: &[f64], level: Option<&str>) -> Result<String> {
    let factors: Vec<Value> = study
        .factors
        .iter()
        .zip(natural)
        .map(|(f, v)| {
            let drive = match &f.drive {
                Drive::CargoOffset => "cargo-offset-m".to_owned(),
                Drive::BrakingTorque => "braking-torque-nm".to_owned(),
                Drive::Speed => "speed-kmh".to_owned(),
                Drive::Set(p) => format!("set:{p}"),
                Drive::Placeholder => format!("placeholder:{}", f.name),
            };
            json!({ "drives": drive, "scale": f.simulator_scale, "value": v })
        })
        .collect();
    let inputs = json!({
        "shared": shared,
        "factors": factors,
        "level": level,
        "categorical": study.categorical.as_ref().map(|c| c.lenoir_failure),
    });
    let text = serde_json::to_string(&inputs).map_err(|e| StudyError::File {
        path: study.path.display().to_string(),
        message: e.to_string(),
    })?;
    Ok(hex(&Sha256::digest(text.as_bytes())))
}

/// A run of `study` outside its design (a verification at an optimum): id, level, coded and
/// natural values, and its input hash as a planned run's.
///
/// # Errors
/// As [`Plan::new`].
pub fn point(
    study: &Study,
    index: usize,
    id: String,
    level: Option<String>,
    coded: Vec<f64>,
    natural: Vec<f64>,
) -> Result<PlannedRun> {
    let shared = shared_inputs(study)?;
    let hash = run_hash(study, &shared, &natural, level.as_deref())?;
    Ok(PlannedRun {
        index,
        id,
        level,
        design_run: 0,
        coded,
        natural,
        hash,
    })
}

impl Plan {
    /// The plan of a study: its design (in standard order) for each level, the natural values
    /// by the factors' codings, and each run's input hash.
    ///
    /// # Errors
    /// [`StudyError::File`] if the vehicle or layout file cannot be read (for the hash);
    /// design and coding errors of `raildyn-doe-rsm`.
    pub fn new(study: &Study) -> Result<Self> {
        let shared = shared_inputs(study)?;
        let codings: Vec<_> = study.factors.iter().map(|f| f.coding).collect();
        let natural = study.design.natural(&codings)?;
        let mut runs = Vec::new();
        for level in study.levels() {
            for (run, values) in study.design.runs().iter().zip(&natural) {
                let id = match &level {
                    Some(l) => format!("{l}-{:02}", run.id),
                    None => format!("r{:02}", run.id),
                };
                let hash = run_hash(study, &shared, values, level.as_deref())?;
                runs.push(PlannedRun {
                    index: runs.len(),
                    id,
                    level: level.clone(),
                    design_run: run.id,
                    coded: run.coded.clone(),
                    natural: values.clone(),
                    hash,
                });
            }
        }
        let study_file = std::path::absolute(&study.path)
            .unwrap_or_else(|_| study.path.clone())
            .display()
            .to_string();
        Ok(Self {
            study: study.name.clone(),
            study_file,
            factors: study.factors.iter().map(|f| f.name.clone()).collect(),
            units: study.factors.iter().map(|f| f.unit.clone()).collect(),
            extreme: study.design.extreme(),
            runs,
        })
    }

    /// Reads `DIR/plan.json`.
    ///
    /// # Errors
    /// [`StudyError::File`] if it is missing or not a plan.
    pub fn read(dir: &Path) -> Result<Self> {
        let path = dir.join("plan.json");
        let text = std::fs::read_to_string(&path).map_err(|e| {
            StudyError::io(
                &path,
                format!("{e} (write it with `raildyn study plan STUDY.toml --dir DIR`)"),
            )
        })?;
        serde_json::from_str(&text).map_err(|e| StudyError::io(&path, e))
    }

    /// Writes `DIR/plan.json` (atomically), creating `DIR` and `DIR/runs`.
    ///
    /// # Errors
    /// [`StudyError::File`] if the directory or file cannot be written.
    pub fn write(&self, dir: &Path) -> Result<()> {
        std::fs::create_dir_all(dir.join("runs")).map_err(|e| StudyError::io(dir, e))?;
        let text = serde_json::to_string_pretty(self).map_err(|e| StudyError::io(dir, e))?;
        write_atomically(&dir.join("plan.json"), text.as_bytes())
    }
}

/// Writes `bytes` to `path` through a temporary file in the same directory and a rename, so a
/// process killed at any moment leaves either the old file or the new one, never half of one.
///
/// # Errors
/// [`StudyError::File`] if the file cannot be written or renamed.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    use std::io::Write as _;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
    let mut file = std::fs::File::create(&tmp).map_err(|e| StudyError::io(&tmp, e))?;
    file.write_all(bytes)
        .and_then(|()| file.sync_all())
        .map_err(|e| StudyError::io(&tmp, e))?;
    drop(file);
    std::fs::rename(&tmp, path).map_err(|e| StudyError::io(path, e))
}
