//! Benchmark kernel of `raildyn-criteria` (issue 5): the whole EN 14363 chain on one hour of a
//! four-wheelset vehicle sampled at 1 kHz.
//!
//! `criteria/en14363-chain-1h-8wheels`: 8 wheels × (Y, Q) × 3.6 M samples = 57.6 M input
//! samples at 100 km/h (100 km of track): zero-phase 4th-order 20 Hz filter, Y/Q, ΔQ/Q0, Q and ΣY,
//! resampling on the 0.05 m grid, 2 m means every 0.5 m, percentiles, limits. The throughput in
//! input samples per second is 57.6 M / median time. The SciPy + NumPy comparison is
//! `fixtures/criteria/bench_scipy_chain.py`.

use super::Kernel;
use anyhow::Result;
use raildyn::criteria::{Run, Sampling, Settings, WheelChannels, WheelId, Workspace, assess_with};
use std::hint::black_box;

/// Samples per channel: one hour at 1 kHz.
const SAMPLES: usize = 3_600_000;

/// A deterministic pseudo-random sequence in [−1, 1) (xorshift64), seeded per channel.
fn noise(seed: u64, n: usize) -> Vec<f64> {
    let mut state = seed | 1;
    (0..n)
        .map(|_| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        })
        .collect()
}

pub(super) fn kernels() -> Result<Vec<Kernel>> {
    let speed = 100.0 / 3.6;
    let sampling = Sampling::time_at_speed(SAMPLES, 1000.0, speed, 0.0)?;
    let names = ["1L", "1R", "2L", "2R", "3L", "3R", "4L", "4R"];
    let mut wheels = Vec::new();
    for (k, name) in names.iter().enumerate() {
        let seed = k as u64 + 1;
        let n_q = noise(seed * 7919, SAMPLES);
        let n_y = noise(seed * 104_729, SAMPLES);
        let phase = k as f64;
        let vertical: Vec<f64> = (0..SAMPLES)
            .map(|i| {
                let t = i as f64 / 1000.0;
                60e3 + 5e3 * (2.0 * std::f64::consts::PI * 1.3 * t + phase).sin()
                    + 2e3 * (2.0 * std::f64::consts::PI * 45.0 * t).sin()
                    + 3e3 * n_q[i]
            })
            .collect();
        let lateral: Vec<f64> = vertical
            .iter()
            .zip(&n_y)
            .map(|(q, e)| 0.2 * q + 5e3 * e)
            .collect();
        wheels.push(WheelChannels {
            wheel: WheelId::parse(name)?,
            lateral,
            vertical,
            static_load: 60e3,
        });
    }
    let run = Run::new(sampling, wheels)?;
    let settings = Settings::default();
    // One workspace for all calls, as for the runs of an acceptance programme.
    let mut workspace = Workspace::new();
    Ok(vec![Kernel {
        name: "criteria/en14363-chain-1h-8wheels",
        bytes: None,
        run: Box::new(move || {
            black_box(assess_with(&mut workspace, black_box(&run), &settings).ok());
        }),
    }])
}
