//! The sbatch script of a study: a Slurm array job with one task per run of the plan, each
//! task `raildyn study run DIR --index $SLURM_ARRAY_TASK_ID`. The engine schedules; raildyn
//! only runs what one index names (skipping it when done), so a resubmitted array finishes what
//! a killed one left and any indexed-job engine (Kubernetes Indexed Jobs'
//! `$JOB_COMPLETION_INDEX`, HyperQueue task arrays) can drive the same command. `DIR` must be on
//! a filesystem every node shares; `collect` then runs anywhere that sees it.

use crate::error::{Result, StudyError};
use crate::plan::{Plan, write_atomically};
use std::path::Path;

/// Options of the sbatch script.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct SlurmOptions {
    /// `--partition`, if given.
    pub partition: Option<String>,
    /// `--time` (HH:MM:SS), if given.
    pub time: Option<String>,
}

/// Checks a Slurm time limit `HH:MM:SS` (hours any number of digits, minutes and seconds < 60).
fn valid_time(text: &str) -> bool {
    let parts: Vec<&str> = text.split(':').collect();
    parts.len() == 3
        && parts
            .iter()
            .all(|p| !p.is_empty() && p.bytes().all(|b| b.is_ascii_digit()))
        && parts[1].len() == 2
        && parts[2].len() == 2
        && parts[1] < "60"
        && parts[2] < "60"
}

/// The text of the sbatch script for `plan` in `dir`, calling `executable`.
///
/// # Errors
/// [`StudyError::Invalid`] for a time limit that is not HH:MM:SS or a partition with
/// whitespace; [`StudyError::Analysis`] for an empty plan.
pub fn script(
    plan: &Plan,
    dir: &Path,
    executable: &Path,
    options: &SlurmOptions,
) -> Result<String> {
    if plan.runs.is_empty() {
        return Err(StudyError::Analysis("the plan has no runs".into()));
    }
    let bad = |key: &str, message: String| StudyError::Invalid {
        file: "slurm options".into(),
        key: key.into(),
        message,
    };
    if let Some(t) = &options.time
        && !valid_time(t)
    {
        return Err(bad("--time", format!("expected HH:MM:SS, got '{t}'")));
    }
    if let Some(p) = &options.partition
        && (p.is_empty() || p.chars().any(char::is_whitespace))
    {
        return Err(bad(
            "--partition",
            format!("expected a partition name, got '{p}'"),
        ));
    }
    let dir = std::path::absolute(dir).map_err(|e| StudyError::io(dir, e))?;
    let quote = |p: &Path| format!("'{}'", p.display().to_string().replace('\'', r"'\''"));
    let mut s = String::from("#!/bin/bash\n");
    s += &format!(
        "# raildyn study \"{}\": one array task per run of the plan ({} runs).\n",
        plan.study,
        plan.runs.len()
    );
    s += "# Submit with `sbatch slurm.sbatch` where the study directory is on a shared filesystem;\n";
    s += "# resubmitting runs only what is not done. Then `raildyn study collect DIR`.\n";
    s += "#SBATCH --job-name=raildyn-study\n";
    s += &format!("#SBATCH --array=0-{}\n", plan.runs.len() - 1);
    s += "#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=1\n";
    s += &format!("#SBATCH --output={}/slurm/%A_%a.out\n", dir.display());
    if let Some(p) = &options.partition {
        s += &format!("#SBATCH --partition={p}\n");
    }
    if let Some(t) = &options.time {
        s += &format!("#SBATCH --time={t}\n");
    }
    s += "set -euo pipefail\n";
    s += &format!(
        "exec {} study run {} --index \"$SLURM_ARRAY_TASK_ID\" --jobs 1\n",
        quote(executable),
        quote(&dir)
    );
    Ok(s)
}

/// Writes `DIR/slurm.sbatch` (and creates `DIR/slurm/` for the tasks' logs); returns its path.
///
/// # Errors
/// As [`script`]; [`StudyError::File`] if it cannot be written.
pub fn write(
    plan: &Plan,
    dir: &Path,
    executable: &Path,
    options: &SlurmOptions,
) -> Result<std::path::PathBuf> {
    let text = script(plan, dir, executable, options)?;
    std::fs::create_dir_all(dir.join("slurm")).map_err(|e| StudyError::io(dir, e))?;
    let path = dir.join("slurm.sbatch");
    write_atomically(&path, text.as_bytes())?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_limits_are_checked() {
        for ok in ["00:10:00", "100:59:59"] {
            assert!(valid_time(ok), "{ok}");
        }
        for bad in ["10:00", "1:60:00", "01:00:5", "a:00:00", "00:00:00:00"] {
            assert!(!valid_time(bad), "{bad}");
        }
    }
}
