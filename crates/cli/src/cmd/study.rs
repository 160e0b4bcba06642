//! `raildyn study`: the derailment study end to end (`raildyn-study`, freight paper §4–5):
//! `plan`, `run` (resumable; `--index` is an array task's contract), `status`, `collect`
//! (surfaces, significance, optima: the Table 5 analogue) and `slurm` (the sbatch script).

use anyhow::{Context, Result, anyhow, bail};
use clap::{Args, Subcommand};
use raildyn::io::format::significant;
use raildyn::study::execute::{self, Outcome, State, Status};
use raildyn::study::slurm::{self, SlurmOptions};
use raildyn::study::{Plan, Study, collect};
use serde_json::{Map, Value, json};
use std::io::IsTerminal as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Options of `raildyn study`.
#[derive(Args)]
pub(crate) struct StudyArgs {
    #[command(subcommand)]
    command: StudyCommand,
}

#[derive(Subcommand)]
enum StudyCommand {
    /// Writes DIR/plan.json: every run with its id, coded and natural levels and input hash.
    Plan(PlanArgs),
    /// Runs what is missing, failed or stale (a progress line on a terminal).
    Run(RunArgs),
    /// Done / missing / failed / stale, per run.
    Status(StatusArgs),
    /// Responses → surfaces, significance, optima (the paper's Table 5).
    Collect(CollectArgs),
    /// Simulates at each optimum: predicted vs simulated (the paper's Table 9).
    Verify(VerifyArgs),
    /// Markdown with SVG figures: design, bars per run, maxima, contours, verification.
    Report(ReportArgs),
    /// Writes DIR/slurm.sbatch, an array job over the runs.
    Slurm(SlurmArgs),
}

#[derive(Args)]
struct ReportArgs {
    /// The study directory.
    dir: PathBuf,
    /// The Markdown report; its figures go into a folder beside it named after it.
    #[arg(long, value_name = "REPORT.md")]
    output: PathBuf,
    /// Runs at a time for the verification runs (default: the machine's cores).
    #[arg(long, value_name = "N")]
    jobs: Option<usize>,
}

#[derive(Args)]
struct VerifyArgs {
    /// The study directory.
    dir: PathBuf,
    /// Runs at a time (default: the machine's cores).
    #[arg(long, value_name = "N")]
    jobs: Option<usize>,
    /// Print JSON: {"verifications": [{"quantity", "wheel", "level", "natural", "predicted",
    /// "simulated", "relative_difference"}]}.
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
struct PlanArgs {
    /// The study file (TOML).
    study: PathBuf,
    /// The study directory.
    #[arg(long, value_name = "DIR")]
    dir: PathBuf,
}

#[derive(Args)]
struct RunArgs {
    /// The study directory (with plan.json).
    dir: PathBuf,
    /// Only the run at this index of the plan (0-based; a Slurm array task's
    /// $SLURM_ARRAY_TASK_ID).
    #[arg(long, value_name = "I", conflicts_with = "range")]
    index: Option<usize>,
    /// Only the runs I..J of the plan (J excluded).
    #[arg(long, value_name = "I:J")]
    range: Option<String>,
    /// Runs at a time (default: the machine's cores).
    #[arg(long, value_name = "N")]
    jobs: Option<usize>,
}

#[derive(Args)]
struct StatusArgs {
    /// The study directory.
    dir: PathBuf,
    /// Print JSON: {"runs", "done", "missing", "failed", "stale"}.
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
struct CollectArgs {
    /// The study directory.
    dir: PathBuf,
    /// Print JSON: {"responses": [{"quantity", "wheel", "level", "terms", "significant",
    /// "optimum"}]}.
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
struct SlurmArgs {
    /// The study directory.
    dir: PathBuf,
    /// The partition to submit to.
    #[arg(long, value_name = "P")]
    partition: Option<String>,
    /// Time limit of each task.
    #[arg(long, value_name = "HH:MM:SS")]
    time: Option<String>,
}

/// Run `raildyn study`.
pub(crate) fn run(args: &StudyArgs) -> Result<String> {
    match &args.command {
        StudyCommand::Plan(a) => plan(a),
        StudyCommand::Run(a) => run_command(a),
        StudyCommand::Status(a) => status(a),
        StudyCommand::Collect(a) => collect_command(a),
        StudyCommand::Verify(a) => verify_command(a),
        StudyCommand::Report(a) => report_command(a),
        StudyCommand::Slurm(a) => slurm_command(a),
    }
}

/// The study of a directory's plan, re-read from its file, and the plan it gives now (whose
/// hashes decide what is stale).
fn load(dir: &Path) -> Result<(Study, Plan)> {
    let recorded = Plan::read(dir)?;
    let study = Study::read(Path::new(&recorded.study_file))
        .with_context(|| format!("the study file of {}", dir.display()))?;
    let plan = Plan::new(&study)?;
    if plan.runs.len() != recorded.runs.len() {
        bail!(
            "{}: the study file now gives {} runs, the plan {}; write the plan again (`raildyn study plan {} --dir {}`)",
            dir.display(),
            plan.runs.len(),
            recorded.runs.len(),
            recorded.study_file,
            dir.display()
        );
    }
    Ok((study, plan))
}

fn plan(a: &PlanArgs) -> Result<String> {
    let study = Study::read(&a.study)?;
    let plan = Plan::new(&study)?;
    plan.write(&a.dir)?;
    let status = Status::of(&plan, &a.dir);
    Ok(format!(
        "{}: {} runs ({} factors, {} levels) in {}/plan.json; {} done, {} stale\n",
        study.name,
        plan.runs.len(),
        plan.factors.len(),
        study.levels().len(),
        a.dir.display(),
        status.count(State::Done),
        status.count(State::Stale)
    ))
}

fn range(text: &str, runs: usize) -> Result<Vec<usize>> {
    let (a, b) = text
        .split_once(':')
        .ok_or_else(|| anyhow!("--range: expected I:J, got '{text}'"))?;
    let number = |x: &str| {
        x.trim()
            .parse::<usize>()
            .map_err(|_| anyhow!("--range: '{}' is not a run index", x.trim()))
    };
    let (i, j) = (number(a)?, number(b)?);
    if i >= j || j > runs {
        bail!("--range: {text} must satisfy I < J ≤ {runs} (the plan's runs)");
    }
    Ok((i..j).collect())
}

fn run_command(a: &RunArgs) -> Result<String> {
    let (study, plan) = load(&a.dir)?;
    let n = plan.runs.len();
    let indices: Vec<usize> = match (a.index, &a.range) {
        (Some(i), _) if i >= n => bail!("--index: {i} is outside the plan's runs 0..{n}"),
        (Some(i), _) => vec![i],
        (None, Some(r)) => range(r, n)?,
        (None, None) => (0..n).collect(),
    };
    let jobs = jobs(a.jobs)?;
    let terminal = std::io::stderr().is_terminal();
    let finished = AtomicUsize::new(0);
    let total = indices.len();
    let progress = |o: &Outcome| {
        let k = finished.fetch_add(1, Ordering::Relaxed) + 1;
        if terminal {
            let what = match &o.result {
                Ok(true) => format!("{} simulated in {:.1} s", o.id, o.seconds),
                Ok(false) => format!("{} done already", o.id),
                Err(_) => format!("{} FAILED", o.id),
            };
            eprint!("\r\x1b[2K[{k}/{total}] {what}");
        }
    };
    let started = std::time::Instant::now();
    let outcomes = execute::run(&study, &plan, &a.dir, &indices, jobs, &progress)?;
    if terminal {
        eprintln!();
    }
    let simulated = outcomes.iter().filter(|o| o.result == Ok(true)).count();
    let skipped = outcomes.iter().filter(|o| o.result == Ok(false)).count();
    let failed: Vec<&Outcome> = outcomes.iter().filter(|o| o.result.is_err()).collect();
    let mut out = format!(
        "{simulated} simulated, {skipped} done already, {} failed ({} s, {jobs} at a time)\n",
        failed.len(),
        significant(started.elapsed().as_secs_f64())
    );
    for o in &failed {
        if let Err(e) = &o.result {
            out += &format!("  {}: {e}\n", o.id);
        }
    }
    if failed.is_empty() {
        Ok(out)
    } else {
        // The finished runs are kept; the exit status says that some failed.
        bail!(
            "{out}failed runs are recorded in {}/runs/<id>.failed.json",
            a.dir.display()
        )
    }
}

/// `--jobs`, by default the machine's cores.
fn jobs(given: Option<usize>) -> Result<usize> {
    match given {
        Some(0) => bail!("--jobs: must be at least 1"),
        Some(j) => Ok(j),
        None => Ok(std::thread::available_parallelism().map_or(1, std::num::NonZero::get)),
    }
}

fn verify_command(a: &VerifyArgs) -> Result<String> {
    let (study, plan) = load(&a.dir)?;
    let rows = collect::verify(&study, &plan, &a.dir, jobs(a.jobs)?, &|_| {})?;
    if a.json {
        let list: Vec<Value> = rows
            .iter()
            .map(|v| {
                let mut natural = Map::new();
                for (f, x) in study.factors.iter().zip(&v.natural) {
                    natural.insert(f.name.clone(), json!(x));
                }
                json!({
                    "quantity": v.quantity.key(),
                    "wheel": v.wheel,
                    "level": v.level,
                    "natural": natural,
                    "predicted": v.predicted,
                    "simulated": v.simulated.as_ref().ok(),
                    "error": v.simulated.as_ref().err(),
                    "relative_difference": v.relative_difference(),
                })
            })
            .collect();
        return Ok(format!(
            "{}\n",
            serde_json::to_string_pretty(&json!({ "verifications": list }))?
        ));
    }
    let mut out = format!(
        "{}: the surfaces' maxima against simulations at their conditions (the paper's Table 9)\n\n{:<8} {:<6} {:<6} ",
        study.name, "quantity", "wheel", "level"
    );
    for f in &study.factors {
        out += &format!("{:>14} ", f.name);
    }
    out += &format!(
        "{:>10} {:>10} {:>9}\n",
        "predicted", "simulated", "rel.diff"
    );
    for v in &rows {
        out += &format!(
            "{:<8} {:<6} {:<6} ",
            v.quantity.label(),
            v.wheel,
            v.level.as_deref().unwrap_or("-")
        );
        for x in &v.natural {
            out += &format!("{:>14} ", significant(*x));
        }
        match &v.simulated {
            Ok(simulated) => {
                let d = (v.predicted - simulated) / simulated;
                out += &format!(
                    "{:>10} {:>10} {:>+8.1}%\n",
                    significant(v.predicted),
                    significant(*simulated),
                    100.0 * d
                );
            }
            Err(e) => {
                out += &format!("{:>10}  failed: {e}\n", significant(v.predicted));
            }
        }
    }
    Ok(out)
}

fn report_command(a: &ReportArgs) -> Result<String> {
    let (study, plan) = load(&a.dir)?;
    let stem = a
        .output
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .ok_or_else(|| anyhow!("--output: expected a file name such as REPORT.md"))?;
    let parent = a.output.parent().unwrap_or_else(|| Path::new(""));
    let figures = parent.join(&stem);
    let md = super::study_report::report(&study, &plan, &a.dir, &figures, &stem, jobs(a.jobs)?)?;
    std::fs::write(&a.output, md)
        .with_context(|| format!("--output: cannot write {}", a.output.display()))?;
    Ok(format!(
        "{}: the report, with its figures in {}\n",
        a.output.display(),
        figures.display()
    ))
}

fn status(a: &StatusArgs) -> Result<String> {
    let (_, plan) = load(&a.dir)?;
    let status = Status::of(&plan, &a.dir);
    let counts =
        [State::Done, State::Missing, State::Failed, State::Stale].map(|s| status.count(s));
    if a.json {
        return Ok(format!(
            "{}\n",
            serde_json::to_string_pretty(&json!({
                "runs": plan.runs.len(),
                "done": counts[0],
                "missing": counts[1],
                "failed": counts[2],
                "stale": counts[3],
            }))?
        ));
    }
    let mut out = format!(
        "{} runs: {} done, {} missing, {} failed, {} stale\n\nindex  id        state    error\n",
        plan.runs.len(),
        counts[0],
        counts[1],
        counts[2],
        counts[3]
    );
    for (i, id, s, e) in &status.runs {
        out += &format!(
            "{i:<6} {id:<9} {:<8} {}\n",
            s.name(),
            e.as_deref().unwrap_or("")
        );
    }
    Ok(out)
}

fn collect_command(a: &CollectArgs) -> Result<String> {
    let (study, plan) = load(&a.dir)?;
    let surfaces = collect::surfaces(&study, &plan, &a.dir)?;
    if a.json {
        let responses: Vec<Value> = surfaces
            .iter()
            .map(|s| {
                let mut terms = Map::new();
                for c in s.selected.coefficients() {
                    terms.insert(c.term.clone(), json!(c.estimate));
                }
                let mut natural = Map::new();
                for (f, v) in study.factors.iter().zip(&s.optimum_natural) {
                    natural.insert(f.name.clone(), json!(v));
                }
                json!({
                    "quantity": s.quantity.key(),
                    "wheel": s.wheel,
                    "level": s.level,
                    "terms": terms,
                    "significant": s.significant,
                    "r_squared": s.selected.r_squared(),
                    "full_r_squared": s.full.r_squared(),
                    "optimum": {
                        "coded": s.optimum_coded,
                        "natural": natural,
                        "value": s.optimum_value,
                    },
                })
            })
            .collect();
        return Ok(format!(
            "{}\n",
            serde_json::to_string_pretty(&json!({ "responses": responses }))?
        ));
    }
    let mut out = format!(
        "{}: maxima of the stepwise-selected surfaces on the box ±{} (the paper's Table 5)\n\n",
        study.name,
        significant(plan.extreme)
    );
    let heads: Vec<String> = study
        .factors
        .iter()
        .map(|f| {
            if f.unit.is_empty() {
                f.name.clone()
            } else {
                format!("{} [{}]", f.name, f.unit)
            }
        })
        .collect();
    out += &format!("{:<8} {:<6} {:<6} ", "quantity", "wheel", "level");
    for h in &heads {
        out += &format!("{h:>20} ");
    }
    out += &format!(
        "{:>9}  {:>6}  significant (p < {})\n",
        "maximum", "R²", study.analysis.significance
    );
    for s in &surfaces {
        out += &format!(
            "{:<8} {:<6} {:<6} ",
            s.quantity.label(),
            s.wheel,
            s.level.as_deref().unwrap_or("-")
        );
        for v in &s.optimum_natural {
            out += &format!("{:>20} ", significant(*v));
        }
        out += &format!(
            "{:>9}  {:>6}  {}\n",
            significant(s.optimum_value),
            format!("{:.3}", s.selected.r_squared()),
            if s.significant.is_empty() {
                "none".to_owned()
            } else {
                s.significant.join(" ")
            }
        );
    }
    Ok(out)
}

fn slurm_command(a: &SlurmArgs) -> Result<String> {
    let (_, plan) = load(&a.dir)?;
    let executable = std::env::current_exe().context("the path of this raildyn executable")?;
    let options = SlurmOptions {
        partition: a.partition.clone(),
        time: a.time.clone(),
    };
    let path = slurm::write(&plan, &a.dir, &executable, &options)?;
    Ok(format!(
        "{}: an array of {} tasks; submit with `sbatch {}` (DIR on a filesystem the nodes share), then `raildyn study collect {}`\n",
        path.display(),
        plan.runs.len(),
        path.display(),
        a.dir.display()
    ))
}
