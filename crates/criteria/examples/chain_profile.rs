//! Times the EN 14363 chain on one wheelset-hour (4 channels × 3.6 M samples at 1 kHz,
//! 100 km/h) with a reused workspace, to see where `criteria/en14363-chain-1h-8wheels` spends
//! its time: `cargo run --release -p raildyn-criteria --example chain_profile`.

use raildyn_criteria::{Run, Sampling, Settings, WheelChannels, WheelId, Workspace, assess_with};
use std::time::Instant;

fn main() -> Result<(), raildyn_criteria::CriteriaError> {
    let n = 3_600_000;
    let q: Vec<f64> = (0..n)
        .map(|i| 6e4 + 5e3 * (i as f64 * 1e-3).sin())
        .collect();
    let sampling = Sampling::time_at_speed(n, 1000.0, 100.0 / 3.6, 0.0)?;
    let wheel = |name: &str| -> Result<WheelChannels, raildyn_criteria::CriteriaError> {
        Ok(WheelChannels {
            wheel: WheelId::parse(name)?,
            lateral: q.iter().map(|v| 0.2 * v).collect(),
            vertical: q.clone(),
            static_load: 6e4,
        })
    };
    let run = Run::new(sampling, vec![wheel("1L")?, wheel("1R")?])?;
    let mut workspace = Workspace::new();
    // The machine may be shared: the fastest of five repetitions.
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let t = Instant::now();
        let a = assess_with(&mut workspace, &run, &Settings::default())?;
        best = best.min(t.elapsed().as_secs_f64());
        assert!(a.passed);
    }
    println!(
        "one wheelset-hour: {best:.4} s, {:.0} M input samples/s",
        4.0 * n as f64 / best / 1e6
    );
    Ok(())
}
