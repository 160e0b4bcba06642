//! The `raildyn` command line: parses arguments, calls the crates, prints tables or JSON.
//!
//! Physics never lives here; see the library crates. Non-SI units would be converted here, once.

mod cmd;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// raildyn: railway vehicle dynamics from the command line.
#[derive(Parser)]
#[command(name = "raildyn", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Similarity factors of a scaled roller rig, and scaling of parameter files.
    Scale(cmd::scale::ScaleArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let outcome = match cli.command {
        Command::Scale(args) => cmd::scale::run(&args),
    };
    match outcome {
        Ok(text) => {
            print!("{text}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
