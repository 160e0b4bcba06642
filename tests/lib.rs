//! Shared helpers of raildyn's cross-crate tests: where the workspace and its fixtures are.
//!
//! The tests themselves are the `[[test]]` targets of this package: `paper_cases.rs` asserts every
//! published number in `fixtures/cases/`, `tidy.rs` checks the workspace's conventions.

use std::path::{Path, PathBuf};

/// The workspace root, located from this package's manifest folder (never the cwd).
#[must_use]
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map_or_else(|| PathBuf::from(".."), Path::to_path_buf)
}

/// The folder of paper-case files, `fixtures/cases`.
#[must_use]
pub fn cases_dir() -> PathBuf {
    workspace_root().join("fixtures").join("cases")
}
