//! `cargo xtask bench`: times the kernels the issues name, in a release build.
//!
//! Method: each kernel runs once to warm up, then the number of calls per sample is chosen so a
//! sample lasts at least [`MIN_SAMPLE`]; [`SAMPLES`] samples are timed ([`LONG_SAMPLES`] for a
//! kernel whose call lasts over [`LONG_CALL`]) and the median time per call is reported. A debug xtask re-runs itself with `--release` first, so numbers are always
//! from optimised code.

use super::Options;
use anyhow::{Context, Result, bail};
use serde::Serialize;
use std::time::{Duration, Instant};

mod contact;
mod criteria;
mod doe_rsm;
mod io;
mod scaling;
mod simulation;
mod study;
mod track;
mod vehicle;

/// Timed samples per kernel.
const SAMPLES: usize = 21;
/// Timed samples of a kernel whose one call lasts longer than [`LONG_CALL`] (a whole study).
const LONG_SAMPLES: usize = 5;
/// A call this long is timed [`LONG_SAMPLES`] times, not [`SAMPLES`].
const LONG_CALL: Duration = Duration::from_secs(6);
/// Shortest sample: long enough that the clock's resolution is < 0.1 % of it.
const MIN_SAMPLE: Duration = Duration::from_millis(20);

/// One kernel: a stable name `crate/what` and a closure doing one call.
pub(super) struct Kernel {
    /// The stable name, `crate/what`.
    pub(super) name: &'static str,
    /// Bytes one call reads, for a throughput in MB/s (`None`: no throughput).
    pub(super) bytes: Option<u64>,
    /// One call of the kernel; its result must go through `black_box`.
    pub(super) run: Box<dyn FnMut()>,
}

/// One row of the report and of its JSON: `{"kernel", "median_s", "runs"}` (and
/// `"megabytes_per_s"` for kernels that read bytes).
#[derive(Serialize)]
struct Timing {
    kernel: &'static str,
    /// Median wall time of one call [s].
    median_s: f64,
    /// Number of timed samples the median is taken over.
    runs: usize,
    /// Throughput at the median, 10⁶ bytes per second.
    #[serde(skip_serializing_if = "Option::is_none")]
    megabytes_per_s: Option<f64>,
}

/// A crate's kernels: the crate prefix of their names and the function that sets them up.
type Group = (&'static str, fn() -> Result<Vec<Kernel>>);

/// Every kernel group, crate by crate. Kernel names are stable identifiers `crate/what`.
/// A group is set up only when selected, timed, and dropped before the next is set up, so one
/// crate's fixtures (large buffers, thread pools) cannot slow another's kernels.
const GROUPS: &[Group] = &[
    ("scaling/", scaling::kernels),
    ("vehicle/", vehicle::kernels),
    ("contact/", contact::kernels),
    ("doe-rsm/", doe_rsm::kernels),
    ("criteria/", criteria::kernels),
    ("io/", io::kernels),
    ("track/", track::kernels),
    ("simulation/", simulation::kernels),
    ("study/", study::kernels),
];

fn time(kernel: &mut Kernel) -> Timing {
    let warm = Instant::now();
    (kernel.run)();
    let warm = warm.elapsed();
    let samples = if warm > LONG_CALL {
        LONG_SAMPLES
    } else {
        SAMPLES
    };
    let mut calls: u32 = 1;
    // One call as long as a sample needs no calibration.
    if warm < MIN_SAMPLE {
        loop {
            let start = Instant::now();
            for _ in 0..calls {
                (kernel.run)();
            }
            if start.elapsed() >= MIN_SAMPLE || calls >= 1 << 30 {
                break;
            }
            calls *= 2;
        }
    }
    let mut per_call: Vec<f64> = (0..samples)
        .map(|_| {
            let start = Instant::now();
            for _ in 0..calls {
                (kernel.run)();
            }
            start.elapsed().as_secs_f64() / f64::from(calls)
        })
        .collect();
    per_call.sort_by(f64::total_cmp);
    let median_s = per_call[samples / 2];
    Timing {
        kernel: kernel.name,
        median_s,
        runs: samples,
        #[allow(clippy::cast_precision_loss)]
        megabytes_per_s: kernel.bytes.map(|b| b as f64 / median_s / 1e6),
    }
}

/// Run the benchmarks; `raw` are the arguments after `bench`, passed on to a release re-run.
pub(super) fn run(options: &Options, raw: &[String]) -> Result<bool> {
    if cfg!(debug_assertions) {
        let status = std::process::Command::new(env!("CARGO"))
            .args([
                "run",
                "--quiet",
                "--release",
                "--package",
                "xtask",
                "--",
                "bench",
            ])
            .args(raw)
            .current_dir(super::workspace_root())
            .status()
            .context("cannot start the release build of xtask")?;
        return Ok(status.success());
    }
    let selects = |name: &str| options.only.as_deref().is_none_or(|p| name.starts_with(p));
    let groups: Vec<&Group> = GROUPS
        .iter()
        // A group may hold a selected kernel when either prefix extends the other.
        .filter(|(prefix, _)| {
            options
                .only
                .as_deref()
                .is_none_or(|p| prefix.starts_with(p) || p.starts_with(prefix))
        })
        .collect();
    println!("{:<36}  {:>14}  {:>5}", "kernel", "median", "runs");
    let mut timings = Vec::new();
    for (_, make) in groups {
        let mut kernels = make()?;
        for kernel in kernels.iter_mut().filter(|k| selects(k.name)) {
            let t = time(kernel);
            let rate = t
                .megabytes_per_s
                .map_or_else(String::new, |r| format!("  {r:.0} MB/s"));
            println!(
                "{:<36}  {:>14}  {:>5}{rate}",
                t.kernel,
                human(t.median_s),
                t.runs
            );
            timings.push(t);
        }
    }
    if timings.is_empty() {
        bail!("--only {:?} matches no kernel", options.only);
    }
    if let Some(path) = &options.json {
        // The folder may not exist yet (`target/` under another CARGO_TARGET_DIR).
        if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent)
                .with_context(|| format!("cannot create {}", parent.display()))?;
        }
        std::fs::write(path, serde_json::to_string_pretty(&timings)? + "\n")
            .with_context(|| format!("cannot write {}", path.display()))?;
        println!("timings written to {}", path.display());
    }
    Ok(true)
}

/// A duration in s, ms, µs or ns with four significant digits.
fn human(seconds: f64) -> String {
    let (value, unit) = if seconds >= 1.0 {
        (seconds, "s")
    } else if seconds >= 1e-3 {
        (seconds * 1e3, "ms")
    } else if seconds >= 1e-6 {
        (seconds * 1e6, "µs")
    } else {
        (seconds * 1e9, "ns")
    };
    format!("{value:.4} {unit}")
}
