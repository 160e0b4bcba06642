//! Benchmark kernel of `raildyn-study` (issue 15).
//!
//! `study/freight-45-runs`: the freight paper's study (`fixtures/studies/freight-derailment.toml`)
//! from nothing to its verified surfaces, as `raildyn study plan`, `run --jobs 2`, `collect` and
//! `verify` do it: the plan, the 45 simulations two at a time, the 18 stepwise surfaces and
//! their maxima, and the 18 simulations at the maxima, into a fresh directory each call. (The
//! report's Markdown and SVG writing, in the command line, takes milliseconds.) The issue asks
//! ≤ 30 s on the 2-core machine.

use super::Kernel;
use anyhow::Result;
use raildyn::study::{Plan, Study, collect, execute};
use std::hint::black_box;

pub(super) fn kernels() -> Result<Vec<Kernel>> {
    let path = super::super::workspace_root().join("fixtures/studies/freight-derailment.toml");
    let study = Study::read(&path)?;
    let scratch = std::env::temp_dir().join(format!("raildyn-bench-study-{}", std::process::id()));
    Ok(vec![Kernel {
        name: "study/freight-45-runs",
        bytes: None,
        run: Box::new(move || {
            let _ = std::fs::remove_dir_all(&scratch);
            let plan = Plan::new(&study).expect("plan");
            plan.write(&scratch).expect("plan.json");
            let all: Vec<usize> = (0..plan.runs.len()).collect();
            let outcomes = execute::run(&study, &plan, &scratch, &all, 2, &|_| {}).expect("runs");
            assert!(outcomes.iter().all(|o| o.result == Ok(true)));
            let verified = collect::verify(&study, &plan, &scratch, 2, &|_| {}).expect("verify");
            black_box(verified);
        }),
    }])
}
