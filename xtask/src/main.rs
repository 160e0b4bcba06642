//! `cargo xtask`: the project's task runner (rust-analyzer's xtask pattern, few dependencies).
//!
//! ```text
//! cargo xtask validate [--only GROUP|CRATE] [--json FILE]   reproduce the papers' tables
//! cargo xtask bench    [--only PREFIX]      [--json FILE]   time the named kernels (release)
//! ```

mod bench;

use anyhow::{Context, Result, bail};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

const USAGE: &str = "usage:
  cargo xtask validate [--only GROUP|CRATE] [--json FILE]
  cargo xtask bench [--only PREFIX] [--json FILE]";

/// The workspace root: xtask's manifest folder is `<root>/xtask`.
fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map_or_else(|| PathBuf::from("."), Path::to_path_buf)
}

/// Options shared by the subcommands.
#[derive(Default)]
struct Options {
    only: Option<String>,
    json: Option<PathBuf>,
}

fn parse_options(args: &[String]) -> Result<Options> {
    let mut options = Options::default();
    let mut it = args.iter();
    while let Some(arg) = it.next() {
        match arg.as_str() {
            "--only" => {
                options.only = Some(it.next().context("--only needs a value")?.clone());
            }
            "--json" => {
                options.json = Some(PathBuf::from(it.next().context("--json needs a FILE")?));
            }
            other => bail!("unknown option '{other}'\n{USAGE}"),
        }
    }
    Ok(options)
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("validate") => parse_options(&args[1..]).and_then(|o| validate(&o)),
        Some("bench") => parse_options(&args[1..]).and_then(|o| bench::run(&o, &args[1..])),
        Some("-h" | "--help") | None => {
            println!("{USAGE}");
            Ok(true)
        }
        Some(other) => Err(anyhow::anyhow!("unknown task '{other}'\n{USAGE}")),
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
    let rows = raildyn::validation::run(&dir, options.only.as_deref())?;
    print!("{}", raildyn::validation::render_table(&rows));
    if let Some(path) = &options.json {
        std::fs::write(path, serde_json::to_string_pretty(&rows)? + "\n")
            .with_context(|| format!("cannot write {}", path.display()))?;
        println!("rows written to {}", path.display());
    }
    let (_, _, fail) = raildyn::validation::tally(&rows);
    Ok(fail == 0)
}
