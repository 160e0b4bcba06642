//! `cargo xtask`: the project's task runner (rust-analyzer's xtask pattern, few dependencies).
//!
//! ```text
//! cargo xtask validate [--only GROUP|CRATE] [--json FILE]   reproduce the papers' tables
//! cargo xtask bench    [--only PREFIX]      [--json FILE]   time the named kernels (release)
//! ```

mod bench;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// raildyn's task runner.
#[derive(Parser)]
#[command(name = "cargo xtask", about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    task: Task,
}

#[derive(Subcommand)]
enum Task {
    /// Reproduce the papers' tables: every case of `fixtures/cases/` (exit 1 on a FAIL).
    Validate(Options),
    /// Time the named kernels in a release build (median of 21 samples).
    Bench(Options),
}

/// Options shared by the tasks.
#[derive(clap::Args, Default)]
struct Options {
    /// Only this paper group or crate (validate), or kernels with this name prefix (bench).
    #[arg(long, value_name = "GROUP|CRATE|PREFIX")]
    only: Option<String>,
    /// Also write the rows or timings as JSON to FILE.
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
}

/// The workspace root: xtask's manifest folder is `<root>/xtask`.
fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map_or_else(|| PathBuf::from("."), Path::to_path_buf)
}

fn main() -> ExitCode {
    // Usage errors exit with 2, `--help` with 0 (clap's convention).
    let cli = Cli::parse();
    // A bad RAILDYN_SIMD is refused before any work (raildyn-simd).
    if let Err(e) = raildyn::simd::check() {
        eprintln!("error: {e}");
        return ExitCode::FAILURE;
    }
    let result = match &cli.task {
        Task::Validate(options) => validate(options),
        Task::Bench(options) => {
            // The arguments after `bench`, passed on to a release re-run.
            let raw: Vec<String> = std::env::args().skip(2).collect();
            bench::run(options, &raw)
        }
    };
    match result {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}

/// Print the paper cases as a table; `Ok(false)` when any case is `FAIL`.
fn validate(options: &Options) -> Result<bool> {
    let dir = workspace_root().join("fixtures").join("cases");
    let rows = raildyn_validation::run(&dir, options.only.as_deref())?;
    print!("{}", raildyn_validation::render_table(&rows));
    if let Some(path) = &options.json {
        // The folder may not exist yet (`target/` under another CARGO_TARGET_DIR).
        if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent)
                .with_context(|| format!("cannot create {}", parent.display()))?;
        }
        std::fs::write(path, serde_json::to_string_pretty(&rows)? + "\n")
            .with_context(|| format!("cannot write {}", path.display()))?;
        println!("rows written to {}", path.display());
    }
    let (_, _, fail) = raildyn_validation::tally(&rows);
    Ok(fail == 0)
}
