//! The `raildyn` command line: parses arguments, calls the crates, prints tables or JSON.
//!
//! Physics never lives here; see the library crates. Non-SI units would be converted here, once.

mod cmd;
mod finite;
mod plot;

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
    /// Root locus and critical speed of a vehicle file (Wickens' linear lateral model).
    Stability(cmd::stability::StabilityArgs),
    /// Calibrate free parameters of a vehicle file to a measured critical speed and frequency.
    Calibrate(cmd::calibrate::CalibrateArgs),
    /// Steady curving of a vehicle file's linear model: offsets, angles of attack, creep forces, Tγ.
    Curving(cmd::curving::CurvingArgs),
    /// Describing-function bifurcation diagram of a vehicle file from profiles or a Δr(y) table.
    Bifurcation(cmd::bifurcation::BifurcationArgs),
    /// Hertz normal contact (semi-axes, pressure, approach) and Kalker creep coefficients.
    Hertz(cmd::hertz::HertzArgs),
    /// Kalker's linear creep coefficients C11, C22, C23, C33.
    Kalker(cmd::kalker::KalkerArgs),
    /// Equivalent conicity from wheel and rail profiles or a Δr table (EN 15302).
    Conicity(cmd::conicity::ConicityArgs),
    /// Nadal's flange-climb limit (Y/Q)lim.
    Nadal(cmd::nadal::NadalArgs),
    /// Designs of experiments: central composite, factorial, Box–Behnken, Latin hypercube.
    Doe(cmd::doe::DoeArgs),
    /// Response surfaces: fit, significance, stepwise selection, optimum.
    Rsm(cmd::rsm::RsmArgs),
    /// EN 14363 running-safety assessment (Y/Q, ΔQ/Q0, ΣY) of wheel–rail force channels.
    Criteria(cmd::criteria::CriteriaArgs),
    /// Butterworth low-pass filtering of CSV columns (zero phase or causal).
    Filter(cmd::filter::FilterArgs),
    /// Welch power spectral density of a CSV column: dominant frequency, rms (scipy `welch`).
    Spectrum(cmd::spectrum::SpectrumArgs),
    /// Track as data: sample a layout with irregularities; EN 13848 quality figures.
    Track(cmd::track::TrackArgs),
    /// Time-domain wagon–track simulation: every wheel's Y and Q; `simulate static`: wheel loads.
    Simulate(cmd::simulate::SimulateArgs),
    /// Nonlinear critical speed in the time domain: runs per speed (parallel), limit cycles, bisection.
    Hunting(cmd::hunting::HuntingArgs),
    /// The derailment study end to end: plan, run (resumable; Slurm arrays), status, collect.
    Study(cmd::study::StudyArgs),
}

// The JSON paths each command documents as nullable, in `finite::check`'s form: a path's tail with
// indices as `[]`, or the whole path after `$.`. Every other null is a NaN or ±∞ that serde wrote.
const NULLABLE_SCALE: &[&str] = &["parameters[].quantity"];
const NULLABLE_STABILITY: &[&str] = &[
    "$.critical_speed",
    "$.frequency_hz",
    "$.mode",
    "$.omega",
    "$.stable_up_to",
    "$.crossings",
    "$.termination",
    "$.full_size.critical_speed",
    "$.full_size.omega",
    "$.full_size.frequency_hz",
    "$.full_size.model_critical_speed_times_velocity_factor",
    "$.full_size.model_omega_over_time_factor",
];
const NULLABLE_CALIBRATE: &[&str] = &[
    "free[].at_bound",
    "free[].lower",
    "free[].upper",
    "$.condition_number",
];
const NULLABLE_CURVING: &[&str] = &[];
const NULLABLE_BIFURCATION: &[&str] = &[
    "$.flange_contact_mm",
    "$.lowest_limit_cycle",
    "branches[].critical_speed",
    "branches[].omega",
    "branches[].stable",
];
const NULLABLE_HERTZ: &[&str] = &[];
const NULLABLE_KALKER: &[&str] = &[];
const NULLABLE_CONICITY: &[&str] = &["$.flange_contact_mm"];
const NULLABLE_NADAL: &[&str] = &[];
const NULLABLE_DOE: &[&str] = &["$.alpha", "$.categorical", "runs[].level", "runs[].natural"];
const NULLABLE_RSM: &[&str] = &["$.optimum", "$.press", "$.pred_r_squared"];
const NULLABLE_CRITERIA: &[&str] = &[
    "$.settings.delta_q_limit",
    "$.settings.stability.f0_hz",
    "$.settings.stability.overlap",
    "$.settings.stability.search_band_hz",
    "$.settings.stability.section_m",
    "$.settings.stability.segment_s",
    "stability.first_exceedance_m",
    "stability.peak_bin_hz",
    "delta_q_over_q0.limit",
    "delta_q_over_q0.limit_source",
    "delta_q_over_q0.margin",
    "delta_q_over_q0.passed",
];
const NULLABLE_FILTER: &[&str] = &[];
const NULLABLE_SPECTRUM: &[&str] = &["$.band_hz"];
const NULLABLE_TRACK: &[&str] = &[];
// `simulate`, `simulate static` and `simulate steady` (one command): a lifted wheel's Y/Q in
// `simulate steady` (Q = 0) is null.
const NULLABLE_SIMULATE: &[&str] = &["y_over_q"];
const NULLABLE_HUNTING: &[&str] = &[
    "$.critical_speed",
    "$.critical_speed_kmh",
    "$.bracket",
    "$.linear_critical_speed",
    "$.linear_frequency_hz",
    "speeds[].stopped",
    "bisection[].stopped",
];
const NULLABLE_STUDY: &[&str] = &[
    "responses[].level",
    "verifications[].level",
    "verifications[].simulated",
    "verifications[].error",
    "verifications[].relative_difference",
];

fn main() -> ExitCode {
    let cli = Cli::parse();
    // A bad RAILDYN_SIMD is refused before any work (raildyn-simd).
    if let Err(e) = raildyn::simd::check() {
        eprintln!("error: {e}");
        return ExitCode::FAILURE;
    }
    // Each command with the JSON paths it documents as nullable (finite.rs): an absent result
    // (no critical speed in the range, a section without flange contact…) or an infinite
    // bound. Any other null, and any NaN or inf in a text report, fails the command.
    let (outcome, nullable): (anyhow::Result<String>, &[&str]) = match cli.command {
        Command::Scale(args) => (cmd::scale::run(&args), NULLABLE_SCALE),
        Command::Stability(args) => (cmd::stability::run(&args), NULLABLE_STABILITY),
        Command::Calibrate(args) => (cmd::calibrate::run(&args), NULLABLE_CALIBRATE),
        Command::Curving(args) => (cmd::curving::run(&args), NULLABLE_CURVING),
        Command::Bifurcation(args) => (cmd::bifurcation::run(&args), NULLABLE_BIFURCATION),
        Command::Hertz(args) => (cmd::hertz::run(&args), NULLABLE_HERTZ),
        Command::Kalker(args) => (cmd::kalker::run(&args), NULLABLE_KALKER),
        Command::Conicity(args) => (cmd::conicity::run(&args), NULLABLE_CONICITY),
        Command::Nadal(args) => (cmd::nadal::run(&args), NULLABLE_NADAL),
        Command::Doe(args) => (cmd::doe::run(&args), NULLABLE_DOE),
        Command::Rsm(args) => (cmd::rsm::run(&args), NULLABLE_RSM),
        Command::Criteria(args) => (cmd::criteria::run(&args), NULLABLE_CRITERIA),
        Command::Filter(args) => (cmd::filter::run(&args), NULLABLE_FILTER),
        Command::Spectrum(args) => (cmd::spectrum::run(&args), NULLABLE_SPECTRUM),
        Command::Track(args) => (cmd::track::run(&args), NULLABLE_TRACK),
        Command::Simulate(args) => (cmd::simulate::run(&args), NULLABLE_SIMULATE),
        Command::Hunting(args) => (cmd::hunting::run(&args), NULLABLE_HUNTING),
        Command::Study(args) => (cmd::study::run(&args), NULLABLE_STUDY),
    };
    let outcome = outcome.and_then(|text| {
        finite::check(&text, nullable)?;
        Ok(text)
    });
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
