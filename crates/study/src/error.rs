//! The one error type of `raildyn-study`.

/// Results of this crate.
pub type Result<T, E = StudyError> = std::result::Result<T, E>;

/// What can be wrong with a study file, a study directory or a run. Every variant names the
/// file, key, run or value it is about.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum StudyError {
    /// A key of the study file is out of its range, missing or inconsistent.
    #[error("{file}: {key}: {message}")]
    Invalid {
        /// The study file.
        file: String,
        /// The key (`factor[1].high`, `simulator.vehicle`, …).
        key: String,
        /// What is wrong, with the value given.
        message: String,
    },
    /// A file could not be read, parsed or written.
    #[error("{path}: {message}")]
    File {
        /// The file or directory.
        path: String,
        /// What went wrong (the system's or the parser's words).
        message: String,
    },
    /// A run failed: the simulator's or the criteria's error, or the external command's.
    #[error("run {run}: {message}")]
    Run {
        /// The run's id.
        run: String,
        /// What went wrong.
        message: String,
    },
    /// A run index or range outside the plan.
    #[error("{what}: {value} is outside the plan's runs 0..{runs}")]
    Index {
        /// The option (`--index`, `--range`).
        what: &'static str,
        /// The value given.
        value: String,
        /// Number of runs in the plan.
        runs: usize,
    },
    /// The analysis cannot proceed: runs missing or failed, a fit impossible.
    #[error("{0}")]
    Analysis(String),
    /// An error of the design and response-surface crate.
    #[error(transparent)]
    DoeRsm(#[from] raildyn_doe_rsm::DoeRsmError),
}

impl StudyError {
    /// A file error from an I/O error.
    pub(crate) fn io(path: &std::path::Path, e: impl std::fmt::Display) -> Self {
        Self::File {
            path: path.display().to_string(),
            message: e.to_string(),
        }
    }
}
