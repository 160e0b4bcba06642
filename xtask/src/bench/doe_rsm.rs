//! Benchmark kernels of `raildyn-doe-rsm` (issue 6): a 5-factor full quadratic (21 terms) on 1000
//! runs, fitted with every test, and the whole stepwise selection over it.
//!
//! The data are deterministic: factors uniform on [−1.682, 1.682] from a fixed linear
//! congruential sequence, the response a quadratic in them plus a noise of the same sequence, so
//! the same problem is timed on every run (the statsmodels comparison in
//! `fixtures/doe-rsm/bench_statsmodels.py` builds the identical data).

use super::Kernel;
use anyhow::Result;
use raildyn::doe_rsm::{Model, ModelSpec, Regression, StepwiseOptions, stepwise};
use std::hint::black_box;

/// Runs of the benchmark problem.
const RUNS: usize = 1000;
/// Factors of the benchmark problem.
const FACTORS: usize = 5;

/// Uniform on [0, 1): the 64-bit LCG of Knuth's MMIX, top 53 bits.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The benchmark data: 1000 points in 5 coded factors and a response
/// y = 1 + 0.5·x1 − 0.3·x2 + 0.2·x1² − 0.1·x3·x4 + 0.05·x5 + noise (uniform, ±0.25).
pub(crate) fn problem() -> (Vec<Vec<f64>>, Vec<f64>) {
    let mut r = Lcg(20_231);
    let points: Vec<Vec<f64>> = (0..RUNS)
        .map(|_| {
            (0..FACTORS)
                .map(|_| 1.682 * (2.0 * r.next() - 1.0))
                .collect()
        })
        .collect();
    let y = points
        .iter()
        .map(|x| {
            1.0 + 0.5 * x[0] - 0.3 * x[1] + 0.2 * x[0] * x[0] - 0.1 * x[2] * x[3]
                + 0.05 * x[4]
                + 0.5 * (r.next() - 0.5)
        })
        .collect();
    (points, y)
}

/// `doe-rsm/fit-quadratic-5f-1000` and `doe-rsm/stepwise-5f-1000`.
pub(super) fn kernels() -> Result<Vec<Kernel>> {
    let names = ["x1", "x2", "x3", "x4", "x5"];
    let model = Model::new(&names, &ModelSpec::Quadratic)?;
    let (points, y) = problem();
    // Fail here, not inside the timed closure, if the problem is ill-posed.
    Regression::fit(&model, &points, &y)?;
    let (m2, p2, y2) = (model.clone(), points.clone(), y.clone());
    Ok(vec![
        Kernel {
            name: "doe-rsm/fit-quadratic-5f-1000",
            bytes: None,
            run: Box::new(move || {
                black_box(Regression::fit(black_box(&model), &points, &y).ok());
            }),
        },
        Kernel {
            name: "doe-rsm/stepwise-5f-1000",
            bytes: None,
            run: Box::new(move || {
                black_box(stepwise(black_box(&m2), &p2, &y2, StepwiseOptions::default()).ok());
            }),
        },
    ])
}
