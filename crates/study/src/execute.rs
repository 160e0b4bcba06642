//! Running a study's runs: one simulation per run (the embedded simulator or an external
//! command), EN 14363 processing of its wheel forces, the result written atomically to
//! `DIR/runs/<id>.json` with the run's input hash; a failure to `DIR/runs/<id>.failed.json`.
//!
//! A run is *done* when its result exists with the current hash, *stale* when it exists with
//! another, *failed* when only a failure record with the current hash exists, else *missing*.
//! [`run`] runs everything that is not done; a study killed at any moment and restarted loses no
//! finished run, and since each run depends only on its inputs, its results are the bits of an
//! uninterrupted one.

use crate::error::{Result, StudyError};
use crate::file::{Command, CriteriaSettings, Drive, Embedded, Simulator, Study};
use crate::plan::{Plan, PlannedRun, write_atomically};
use raildyn_criteria::{Run as Forces, Sampling, Settings, WheelChannels, WheelId, WindowSettings};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Track simulated beyond the end of the assessed section [m].
pub const AFTER_SECTION: f64 = 20.0;

/// One wheel's assessment in a run's result.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WheelValues {
    /// Y/Q at the 99.85 % percentile of the 2 m means [-].
    pub y_over_q: f64,
    /// ΔQ/Q0 at the 99.85 % percentile [-].
    pub delta_q_over_q0: f64,
    /// Largest 2 m mean of Y/Q [-].
    pub y_over_q_max: f64,
    /// Largest 2 m mean of ΔQ/Q0 [-].
    pub delta_q_over_q0_max: f64,
    /// Static wheel load Q0 [N].
    pub static_load: f64,
    /// Lift events in the run.
    pub lift_events: usize,
}

/// A run's result, `DIR/runs/<id>.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    /// The run's id.
    pub id: String,
    /// Its input hash.
    pub hash: String,
    /// Its categorical level.
    pub level: Option<String>,
    /// Coded levels [-].
    pub coded: Vec<f64>,
    /// Natural values (the factors' units).
    pub natural: Vec<f64>,
    /// The assessed section (from, to) [m].
    pub section: (f64, f64),
    /// Per wheel (`1L` …).
    pub wheels: BTreeMap<String, WheelValues>,
}

/// A failed run's record, `DIR/runs/<id>.failed.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Failure {
    /// The run's id.
    pub id: String,
    /// Its input hash.
    pub hash: String,
    /// The error.
    pub error: String,
}

/// The state of a run in a study directory.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum State {
    /// Its result exists with the current input hash.
    Done,
    /// No result.
    Missing,
    /// Its last attempt with the current inputs failed.
    Failed,
    /// Its result was computed from other inputs (the study file or its files changed).
    Stale,
}

impl State {
    /// Lower-case name (`done`, `missing`, `failed`, `stale`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Done => "done",
            Self::Missing => "missing",
            Self::Failed => "failed",
            Self::Stale => "stale",
        }
    }
}

/// Where a study directory keeps its results: the plan's runs, or the verification runs at
/// the optima.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Folder {
    /// `DIR/runs`.
    Runs,
    /// `DIR/verify`.
    Verify,
}

impl Folder {
    fn path(self, dir: &Path) -> PathBuf {
        dir.join(match self {
            Self::Runs => "runs",
            Self::Verify => "verify",
        })
    }
}

fn result_path(dir: &Path, folder: Folder, id: &str) -> PathBuf {
    folder.path(dir).join(format!("{id}.json"))
}

fn failure_path(dir: &Path, folder: Folder, id: &str) -> PathBuf {
    folder.path(dir).join(format!("{id}.failed.json"))
}

/// Reads a run's result, if any (an unreadable one counts as absent).
pub fn read_result(dir: &Path, folder: Folder, id: &str) -> Option<RunResult> {
    let text = std::fs::read_to_string(result_path(dir, folder, id)).ok()?;
    serde_json::from_str(&text).ok()
}

fn read_failure(dir: &Path, folder: Folder, id: &str) -> Option<Failure> {
    let text = std::fs::read_to_string(failure_path(dir, folder, id)).ok()?;
    serde_json::from_str(&text).ok()
}

/// A run's state and, when it failed, the error.
pub fn state(dir: &Path, folder: Folder, run: &PlannedRun) -> (State, Option<String>) {
    match read_result(dir, folder, &run.id) {
        Some(r) if r.hash == run.hash => (State::Done, None),
        other => match read_failure(dir, folder, &run.id) {
            Some(f) if f.hash == run.hash => (State::Failed, Some(f.error)),
            _ if other.is_some() => (State::Stale, None),
            _ => (State::Missing, None),
        },
    }
}

/// What happened to one run of [`run`].
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The run's index.
    pub index: usize,
    /// Its id.
    pub id: String,
    /// `Ok(true)`: simulated now; `Ok(false)`: done already, skipped; `Err`: it failed (the
    /// failure is recorded).
    pub result: std::result::Result<bool, String>,
    /// Wall time of the run [s] (0 when skipped).
    pub seconds: f64,
}

/// Runs every run of `indices` (positions in `plan`) that is not done, `jobs` at a time, and
/// records each result or failure as it ends; `progress` is told of every run as it ends.
///
/// # Errors
/// [`StudyError::File`] if the study directory cannot be written; [`StudyError::Index`] for
/// an index outside the plan. A run's own failure is not an error here: it is recorded and
/// returned in its [`Outcome`].
pub fn run(
    study: &Study,
    plan: &Plan,
    dir: &Path,
    indices: &[usize],
    jobs: usize,
    progress: &(dyn Fn(&Outcome) + Sync),
) -> Result<Vec<Outcome>> {
    for &i in indices {
        if i >= plan.runs.len() {
            return Err(StudyError::Index {
                what: "run index",
                value: i.to_string(),
                runs: plan.runs.len(),
            });
        }
    }
    let runs: Vec<&PlannedRun> = indices.iter().map(|&i| &plan.runs[i]).collect();
    run_in(study, &runs, dir, Folder::Runs, jobs, progress)
}

/// Runs `runs` (results in `folder` of `dir`), `jobs` at a time; as [`run`].
///
/// # Errors
/// As [`run`].
pub fn run_in(
    study: &Study,
    runs: &[&PlannedRun],
    dir: &Path,
    folder: Folder,
    jobs: usize,
    progress: &(dyn Fn(&Outcome) + Sync),
) -> Result<Vec<Outcome>> {
    use rayon::prelude::*;
    std::fs::create_dir_all(folder.path(dir)).map_err(|e| StudyError::io(dir, e))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()
        .map_err(|e| StudyError::io(dir, e))?;
    pool.install(|| {
        runs.par_iter()
            .map(|&planned| {
                let outcome = run_one(study, planned, dir, folder)?;
                progress(&outcome);
                Ok(outcome)
            })
            .collect()
    })
}

/// Runs one planned run unless it is done; records the result or the failure.
fn run_one(study: &Study, planned: &PlannedRun, dir: &Path, folder: Folder) -> Result<Outcome> {
    if state(dir, folder, planned).0 == State::Done {
        return Ok(Outcome {
            index: planned.index,
            id: planned.id.clone(),
            result: Ok(false),
            seconds: 0.0,
        });
    }
    let started = std::time::Instant::now();
    let computed = simulate_and_assess(study, planned, dir);
    let seconds = started.elapsed().as_secs_f64();
    let result = match computed {
        Ok(result) => {
            let text = serde_json::to_string_pretty(&result)
                .map_err(|e| StudyError::io(&result_path(dir, folder, &planned.id), e))?;
            write_atomically(&result_path(dir, folder, &planned.id), text.as_bytes())?;
            let stale_failure = failure_path(dir, folder, &planned.id);
            if stale_failure.exists() {
                std::fs::remove_file(&stale_failure)
                    .map_err(|e| StudyError::io(&stale_failure, e))?;
            }
            Ok(true)
        }
        Err(e) => {
            let failure = Failure {
                id: planned.id.clone(),
                hash: planned.hash.clone(),
                error: e.to_string(),
            };
            let text = serde_json::to_string_pretty(&failure)
                .map_err(|e| StudyError::io(&failure_path(dir, folder, &planned.id), e))?;
            write_atomically(&failure_path(dir, folder, &planned.id), text.as_bytes())?;
            Err(failure.error)
        }
    };
    Ok(Outcome {
        index: planned.index,
        id: planned.id.clone(),
        result,
        seconds,
    })
}

/// The run's values of the factors, by what they drive: (cargo offset [m], braking [N·m],
/// speed [m/s], overrides).
struct Drives {
    cargo_offset: f64,
    braking: f64,
    speed: Option<f64>,
    overrides: Vec<(String, f64)>,
}

fn drives(study: &Study, planned: &PlannedRun) -> Drives {
    let mut s = Drives {
        cargo_offset: 0.0,
        braking: 0.0,
        speed: None,
        overrides: Vec::new(),
    };
    for (f, &v) in study.factors.iter().zip(&planned.natural) {
        let v = f.simulator_scale * v;
        match &f.drive {
            Drive::CargoOffset => s.cargo_offset = v,
            Drive::BrakingTorque => s.braking = v,
            Drive::Speed => s.speed = Some(v / 3.6),
            Drive::Set(path) => s.overrides.push((path.clone(), v)),
            Drive::Placeholder => {}
        }
    }
    s
}

fn run_error(planned: &PlannedRun, e: impl std::fmt::Display) -> StudyError {
    StudyError::Run {
        run: planned.id.clone(),
        message: e.to_string(),
    }
}

/// Simulates one run and assesses its wheel forces.
fn simulate_and_assess(study: &Study, planned: &PlannedRun, dir: &Path) -> Result<RunResult> {
    let forces = match &study.simulator {
        Simulator::Embedded(e) => embedded(study, e, planned)?,
        Simulator::Command(c) => command(study, c, planned, dir)?,
    };
    let settings = criteria_settings(&study.criteria).map_err(|e| run_error(planned, e))?;
    let assessment =
        raildyn_criteria::assess(&forces, &settings).map_err(|e| run_error(planned, e))?;
    let wheels = assessment
        .wheels
        .iter()
        .map(|w| {
            (
                w.wheel.to_string(),
                WheelValues {
                    y_over_q: w.y_over_q.statistics.p99_85,
                    delta_q_over_q0: w.delta_q_over_q0.statistics.p99_85,
                    y_over_q_max: w.y_over_q.statistics.max,
                    delta_q_over_q0_max: w.delta_q_over_q0.statistics.max,
                    static_load: w.static_load,
                    lift_events: w.lift_events,
                },
            )
        })
        .collect();
    Ok(RunResult {
        id: planned.id.clone(),
        hash: planned.hash.clone(),
        level: planned.level.clone(),
        coded: planned.coded.clone(),
        natural: planned.natural.clone(),
        section: assessment.section,
        wheels,
    })
}

/// The criteria crate's settings from the study's.
fn criteria_settings(c: &CriteriaSettings) -> raildyn_criteria::Result<Settings> {
    Ok(Settings {
        order: c.order,
        cutoff: c.cutoff,
        window: WindowSettings::new(c.grid, c.window, c.step)?,
        section: c.section,
        ..Settings::default()
    })
}

/// One run of the embedded simulator: the vehicle with the run's settings, its static
/// equilibrium, Q0 from the nominal wagon's, the layout with synthesised irregularities faded in from the start, and the
/// assessed wagon's wheel forces at the output rate (as `raildyn simulate`).
fn embedded(study: &Study, e: &Embedded, planned: &PlannedRun) -> Result<Forces> {
    use raildyn_simulation::file::{VehicleOptions, parse_override, read};
    use raildyn_simulation::geometry::{KNOT_SPACING, TrackGeometry};
    use raildyn_simulation::model::TrackInput;
    use raildyn_simulation::run::{
        IRREGULARITY_STEP, RunOptions, Sample, Travel, simulate, static_equilibrium, travel,
    };
    use raildyn_track::{Irregularities, Layout, Spectrum, SynthesisOptions, synthesize};
    let err = |e: &dyn std::fmt::Display| run_error(planned, e);
    let s = drives(study, planned);
    let mut overrides = e
        .set
        .iter()
        .map(|t| parse_override(t))
        .collect::<std::result::Result<Vec<_>, _>>()
        .map_err(|x| err(&x))?;
    overrides.extend(s.overrides);
    let lenoir_failure = match (&study.categorical, &planned.level) {
        (Some(c), Some(l)) if c.lenoir_failure && l != "none" => Some(l.clone()),
        _ => None,
    };
    let options = VehicleOptions {
        cargo_offset: s.cargo_offset,
        lenoir_failure,
        braking_torque: s.braking,
        overrides,
    };
    // Q0 is the nominal static wheel load: of the wagon as built (the file and `set`, no cargo
    // offset, no failure), so that the static redistribution of an offset or a failure counts
    // as unloading (freight paper §5, Fig. 13: a failed link unloads W3L statically).
    let nominal_options = VehicleOptions {
        overrides: options.overrides.clone(),
        ..VehicleOptions::default()
    };
    let mut nominal = read(&e.vehicle, &nominal_options).map_err(|x| err(&x))?;
    let nominal_statics = static_equilibrium(&mut nominal.model).map_err(|x| err(&x))?;
    let mut v = read(&e.vehicle, &options).map_err(|x| err(&x))?;
    let statics = static_equilibrium(&mut v.model).map_err(|x| err(&x))?;
    let layout = Layout::read_toml(&e.layout).map_err(|x| err(&x))?;
    let speed = s
        .speed
        .or(e.speed)
        .ok_or_else(|| err(&"no speed: neither a factor nor simulator.speed_kmh gives one"))?;
    // The reference point's travel keeps every body on the layout.
    let (start, end) = layout.range();
    let Some(Travel {
        range: (from, mut to),
        front,
        rear,
    }) = travel(&v.model, (start, end))
    else {
        return Err(err(&format!(
            "the layout ({} m) is shorter than the vehicle",
            end - start
        )));
    };
    // A run ends AFTER_SECTION beyond the assessed section: the track after it cannot change
    // the section's windows (2 m) beyond the zero-phase filter's edge transient (a few metres
    // at 20 Hz and these speeds).
    if let Some((_, section_end)) = study.criteria.section {
        to = to.min(section_end + AFTER_SECTION);
    }
    if from >= to {
        return Err(err(&format!(
            "the section ends at {} m, before the run starts ({} m; the vehicle spans {} m)",
            to - AFTER_SECTION,
            from,
            front - rear
        )));
    }
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let count = ((end - start) / IRREGULARITY_STEP).floor() as usize + 1;
    #[allow(clippy::cast_precision_loss)]
    let hi = start + IRREGULARITY_STEP * (count - 1) as f64;
    let irregularities = if e.irregularity == "none" {
        Irregularities::zero(start, IRREGULARITY_STEP, count)
    } else {
        let spectrum = Spectrum::from_name(&e.irregularity, e.scale).map_err(|x| err(&x))?;
        let synthesis = SynthesisOptions {
            seed: e.seed,
            band: e.band,
            ..SynthesisOptions::default()
        };
        synthesize(&spectrum, start, hi, IRREGULARITY_STEP, &synthesis).map_err(|x| err(&x))?
    };
    let geometry = TrackGeometry::new(&layout, KNOT_SPACING).map_err(|x| err(&x))?;
    let track = TrackInput {
        geometry: &geometry,
        irregularities: Some(&irregularities),
        speed,
        fade_in: Some((from + front, e.fade_in)),
    };
    let run_options = RunOptions {
        speed,
        step: e.step,
        sample_rate: e.sample_rate,
        range: (from, to),
    };
    let assessed = v.assessed.clone();
    let mut time = Vec::new();
    let mut distance = Vec::new();
    let mut channels: Vec<(Vec<f64>, Vec<f64>)> =
        vec![(Vec::new(), Vec::new()); 2 * assessed.len()];
    simulate(
        &v.model,
        &track,
        &run_options,
        &statics.state,
        |sample: &Sample| -> std::result::Result<(), std::convert::Infallible> {
            time.push(sample.time);
            distance.push(sample.distance);
            for (k, &w) in assessed.iter().enumerate() {
                for side in 0..2 {
                    let f = sample.wheels[w][side];
                    channels[2 * k + side].0.push(f.y);
                    channels[2 * k + side].1.push(f.q);
                }
            }
            Ok(())
        },
    )
    .map_err(|x| err(&x))?;
    let sampling = Sampling::from_time_and_distance(&time, &distance).map_err(|x| err(&x))?;
    let mut wheels = Vec::new();
    for k in 0..assessed.len() {
        for (side, letter) in ["L", "R"].iter().enumerate() {
            let (lateral, vertical) = std::mem::take(&mut channels[2 * k + side]);
            wheels.push(WheelChannels {
                wheel: WheelId::parse(&format!("{}{letter}", k + 1)).map_err(|x| err(&x))?,
                lateral,
                vertical,
                static_load: nominal_statics.wheels[nominal.assessed[k]][side].q,
            });
        }
    }
    Forces::new(sampling, wheels).map_err(|x| err(&x))
}

/// The command line of an external run: the template split on whitespace, every `{name}`
/// replaced (factors by their simulator values, the level, `{id}`, `{output}`, `{dir}`).
pub fn command_line(
    study: &Study,
    template: &str,
    planned: &PlannedRun,
    output: &Path,
    dir: &Path,
) -> Vec<String> {
    let mut values: Vec<(String, String)> = study
        .factors
        .iter()
        .zip(&planned.natural)
        .map(|(f, v)| (f.name.clone(), format!("{}", f.simulator_scale * v)))
        .collect();
    if let (Some(c), Some(l)) = (&study.categorical, &planned.level) {
        values.push((c.name.clone(), l.clone()));
    }
    values.push(("id".into(), planned.id.clone()));
    values.push(("output".into(), output.display().to_string()));
    values.push(("dir".into(), dir.display().to_string()));
    template
        .split_whitespace()
        .map(|word| {
            let mut w = word.to_owned();
            for (name, value) in &values {
                w = w.replace(&format!("{{{name}}}"), value);
            }
            w
        })
        .collect()
}

/// One run of an external command: it must write a forces CSV (`time,distance,Y_1L,Q_1L,…`
/// or without `distance` when the speed is known) at `DIR/work/<id>.csv`.
fn command(study: &Study, c: &Command, planned: &PlannedRun, dir: &Path) -> Result<Forces> {
    let err = |e: &dyn std::fmt::Display| run_error(planned, e);
    let work = dir.join("work");
    std::fs::create_dir_all(&work).map_err(|e| StudyError::io(&work, e))?;
    let output = std::path::absolute(work.join(format!("{}.csv", planned.id)))
        .map_err(|e| StudyError::io(&work, e))?;
    let _ = std::fs::remove_file(&output);
    let dir_abs = std::path::absolute(dir).map_err(|e| StudyError::io(dir, e))?;
    let args = command_line(study, &c.template, planned, &output, &dir_abs);
    let Some((program, rest)) = args.split_first() else {
        return Err(err(&"the command is empty"));
    };
    let cwd = study.path.parent().filter(|p| !p.as_os_str().is_empty());
    let mut process = std::process::Command::new(program);
    process.args(rest);
    if let Some(cwd) = cwd {
        process.current_dir(cwd);
    }
    let out = process
        .output()
        .map_err(|e| err(&format!("cannot start '{program}': {e}")))?;
    if !out.status.success() {
        let stderr = String::from_utf8_lossy(&out.stderr);
        let tail: Vec<&str> = stderr.lines().rev().take(5).collect();
        let tail: Vec<&str> = tail.into_iter().rev().collect();
        return Err(err(&format!(
            "'{}' exited with {}: {}",
            args.join(" "),
            out.status,
            tail.join(" | ")
        )));
    }
    let speed = drives(study, planned).speed.or(c.speed);
    read_forces(&output, c.static_load, speed).map_err(|e| err(&e))
}

/// A wheel's Y and Q columns as they are found.
type Pair = (Option<Vec<f64>>, Option<Vec<f64>>);

/// Reads a forces CSV in the `criteria` input format: `time` and/or `distance`, then
/// `Y_<wheel>`, `Q_<wheel>` per wheel [s, m, N]; every wheel's Q0 is `static_load`.
///
/// # Errors
/// A message naming the file and the column for a missing or malformed column.
pub fn read_forces(
    path: &Path,
    static_load: f64,
    speed: Option<f64>,
) -> std::result::Result<Forces, String> {
    let table = raildyn_io::NumericTable::from_path(path).map_err(|e| e.to_string())?;
    let at = |e: raildyn_criteria::CriteriaError| format!("{}: {e}", path.display());
    let (names, columns) = table.into_numeric_columns();
    let mut time = None;
    let mut distance = None;
    let mut pairs: BTreeMap<WheelId, Pair> = BTreeMap::new();
    for (name, column) in names.iter().zip(columns) {
        match name.as_str() {
            "time" => time = Some(column),
            "distance" => distance = Some(column),
            other => {
                let (kind, wheel) = other
                    .split_once('_')
                    .filter(|(k, _)| *k == "Y" || *k == "Q")
                    .ok_or_else(|| {
                        format!(
                            "{}: column '{other}' is not time, distance, Y_<wheel> or Q_<wheel>",
                            path.display()
                        )
                    })?;
                let wheel = WheelId::parse(wheel).map_err(at)?;
                let entry = pairs.entry(wheel).or_default();
                if kind == "Y" {
                    entry.0 = Some(column);
                } else {
                    entry.1 = Some(column);
                }
            }
        }
    }
    let sampling = match (time, distance, speed) {
        (Some(t), Some(d), _) => Sampling::from_time_and_distance(&t, &d).map_err(at)?,
        (Some(t), None, Some(v)) => Sampling::from_time(&t, v).map_err(at)?,
        (None, Some(d), Some(v)) => Sampling::from_distance(&d, v).map_err(at)?,
        _ => {
            return Err(format!(
                "{}: needs time and distance columns (or one of them and a known speed)",
                path.display()
            ));
        }
    };
    let mut wheels = Vec::new();
    for (wheel, pair) in pairs {
        let (Some(lateral), Some(vertical)) = pair else {
            return Err(format!(
                "{}: wheel {wheel} lacks its Y_ or Q_ column",
                path.display()
            ));
        };
        wheels.push(WheelChannels {
            wheel,
            lateral,
            vertical,
            static_load,
        });
    }
    Forces::new(sampling, wheels).map_err(at)
}

/// Counts of a study directory's runs by state, and each run's state.
#[derive(Debug, Clone, PartialEq)]
pub struct Status {
    /// Per run of the plan: (index, id, state, error of a failed run).
    pub runs: Vec<(usize, String, State, Option<String>)>,
}

impl Status {
    /// The state of every run of `plan` in `dir`.
    pub fn of(plan: &Plan, dir: &Path) -> Self {
        Self {
            runs: plan
                .runs
                .iter()
                .map(|r| {
                    let (s, e) = state(dir, Folder::Runs, r);
                    (r.index, r.id.clone(), s, e)
                })
                .collect(),
        }
    }

    /// Number of runs in state `s`.
    pub fn count(&self, s: State) -> usize {
        self.runs.iter().filter(|r| r.2 == s).count()
    }
}
