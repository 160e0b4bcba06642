//! `raildyn filter`: low-pass filter every column of a CSV but `time` with the Butterworth filter
//! of `raildyn-criteria` (scipy `butter` + `sosfiltfilt`, or causal), and write a CSV back.

use super::criteria::read_csv;
use anyhow::{Context, Result, anyhow, bail};
use clap::Args;
use raildyn::criteria::{Butterworth, CriteriaError, FilterMode};
use raildyn::io::format::significant;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Relative tolerance between --sample-rate and the rate of a `time` column [-]: times written
/// with six or more significant digits.
const RATE_MATCH: f64 = 1e-6;

/// The low-pass options `raildyn criteria` and `raildyn filter` share (EN 14363: 4th order,
/// 20 Hz, zero phase by default).
#[derive(Args)]
pub(crate) struct LowPassArgs {
    /// Low-pass cut-off fc [Hz].
    #[arg(
        long,
        value_name = "HZ",
        default_value_t = 20.0,
        allow_negative_numbers = true
    )]
    pub(crate) cutoff_hz: f64,
    /// Butterworth order N.
    #[arg(long, value_name = "N", default_value_t = 4)]
    pub(crate) order: usize,
    /// Filter causally (forward only, from the steady state of the first sample) instead of zero
    /// phase.
    #[arg(long)]
    pub(crate) causal: bool,
}

/// Options of `raildyn filter`.
#[derive(Args)]
pub(crate) struct FilterArgs {
    /// CSV file with a header row; every column but `time` is filtered.
    #[arg(long, value_name = "FILE.csv")]
    input: PathBuf,
    /// Sample rate fs [Hz] (checked against the `time` column if there is one).
    #[arg(long, value_name = "HZ", allow_negative_numbers = true)]
    sample_rate: f64,
    #[command(flatten)]
    pub(crate) low_pass: LowPassArgs,
    /// CSV file to write (same header; numbers with full precision).
    #[arg(long, value_name = "FILE.csv")]
    output: PathBuf,
}

/// Run `raildyn filter`: a one-line summary to print.
pub(crate) fn run(args: &FilterArgs) -> Result<String> {
    let filter = Butterworth::new(
        args.low_pass.order,
        args.low_pass.cutoff_hz,
        args.sample_rate,
    )
    .map_err(|e| match e {
        CriteriaError::InvalidFilterOrder(_) => anyhow!("--order: {e}"),
        CriteriaError::NonPositive { name, .. } if name.contains("fs") => {
            anyhow!("--sample-rate: {e}")
        }
        other => anyhow!("--cutoff-hz: {other}"),
    })?;
    let table = read_csv("--input", &args.input)?;
    let rows = table.rows();
    if let Some(time) = table.get("time")
        && rows >= 2
    {
        let rate = (rows - 1) as f64 / (time[rows - 1] - time[0]);
        // A NaN rate (a constant time column) fails too.
        let matches = (rate - args.sample_rate).abs() <= RATE_MATCH * args.sample_rate;
        if !matches {
            bail!(
                "--sample-rate: {} Hz, but the time column is sampled at {} Hz",
                args.sample_rate,
                significant(rate)
            );
        }
    }
    let mode = if args.low_pass.causal {
        FilterMode::Causal
    } else {
        FilterMode::ZeroPhase
    };
    let mut columns = Vec::with_capacity(table.names().len());
    for (name, column) in table.numeric_columns() {
        if name == "time" {
            columns.push(column.to_vec());
            continue;
        }
        let y = filter.apply(column, mode).map_err(|e| match e {
            CriteriaError::NonFiniteSample { row, value, .. } => anyhow!(
                "--input: {}: line {}, column {name} (data row {row}): sample is not finite ({value})",
                table.file(),
                table.line(row).unwrap_or(0)
            ),
            other => anyhow!("--input: column {name}: {other}"),
        })?;
        columns.push(y);
    }
    let mut out = table.names().join(",");
    out.push('\n');
    for i in 0..rows {
        for (k, c) in columns.iter().enumerate() {
            if k > 0 {
                out.push(',');
            }
            let _ = write!(out, "{}", c[i]);
        }
        out.push('\n');
    }
    std::fs::write(&args.output, out)
        .with_context(|| format!("--output: cannot write {}", args.output.display()))?;
    let filtered = table.names().iter().filter(|n| *n != "time").count();
    Ok(format!(
        "filtered {filtered} columns × {rows} rows: Butterworth N = {}, fc = {} Hz, fs = {} Hz, {} → {}\n",
        args.low_pass.order,
        significant(args.low_pass.cutoff_hz),
        significant(args.sample_rate),
        if args.low_pass.causal {
            "causal"
        } else {
            "zero phase"
        },
        args.output.display()
    ))
}
