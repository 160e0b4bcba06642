//! Benchmark kernels of `raildyn-vehicle` (issue 4): root loci at 1000 speeds and one critical
//! speed search, on the paper's roller rig and on the full 17-DOF vehicle made from it.
//!
//! The kernels also write the assembled matrices to `target/bench/vehicle-*.json`, so that
//! `fixtures/vehicles/bench_numpy.py` can time the same problems with numpy on the same machine.

use super::Kernel;
use anyhow::{Context, Result};
use raildyn::vehicle::{self, Assembled, SearchOptions, file};
use std::hint::black_box;

fn load(configuration: Option<&str>) -> Result<(Assembled, Vec<f64>)> {
    let path = super::super::workspace_root().join("fixtures/vehicles/iwnicki-roller-rig.toml");
    let mut text = std::fs::read_to_string(&path).with_context(|| format!("{}", path.display()))?;
    if let Some(c) = configuration {
        text = text.replace(
            "configuration = \"roller-rig\"",
            &format!("configuration = \"{c}\""),
        );
    }
    let model = file::parse(&text, &[])?.model()?;
    export(configuration.unwrap_or("roller-rig"), &model)?;
    let speeds = vehicle::speed_range(0.1, 100.0, 0.1)?;
    Ok((model.assemble(), speeds))
}

/// Write A (diagonal), E + C, D and B for the numpy comparison.
fn export(name: &str, model: &vehicle::LinearModel) -> Result<()> {
    let dir = super::super::workspace_root().join("target/bench");
    std::fs::create_dir_all(&dir)?;
    let n = model.dof();
    let mut k = dense(&model.stiffness_matrix(), n);
    let c = dense(&model.creep_stiffness_matrix(), n);
    for (row, crow) in k.iter_mut().zip(&c) {
        for (x, y) in row.iter_mut().zip(crow) {
            *x += y;
        }
    }
    let json = serde_json::json!({
        "inertia": model.coordinates().iter().map(|c| c.inertia).collect::<Vec<_>>(),
        "stiffness": k,
        "damping": dense(&model.damping_matrix(), n),
        "creep_damping": dense(&model.creep_damping_matrix(), n),
    });
    std::fs::write(dir.join(format!("vehicle-{name}.json")), json.to_string())?;
    Ok(())
}

fn dense<M: std::ops::Index<(usize, usize), Output = f64>>(m: &M, n: usize) -> Vec<Vec<f64>> {
    (0..n)
        .map(|i| (0..n).map(|j| m[(i, j)]).collect())
        .collect()
}

/// `vehicle/root-locus-rig-1000`, `vehicle/root-locus-full-1000` (0.1–100 m/s, both cores) and
/// `vehicle/critical-speed-rig` (scan and regula falsi to 1e-6 m/s).
pub(super) fn kernels() -> Result<Vec<Kernel>> {
    let (rig, speeds) = load(None)?;
    let (full, full_speeds) = load(Some("full-vehicle"))?;
    let rig2 = rig.clone();
    Ok(vec![
        Kernel {
            name: "vehicle/root-locus-rig-1000",
            bytes: None,
            run: Box::new(move || {
                black_box(vehicle::root_locus(black_box(&rig), &speeds).ok());
            }),
        },
        Kernel {
            name: "vehicle/root-locus-full-1000",
            bytes: None,
            run: Box::new(move || {
                black_box(vehicle::root_locus(black_box(&full), &full_speeds).ok());
            }),
        },
        Kernel {
            name: "vehicle/critical-speed-rig",
            bytes: None,
            run: Box::new(move || {
                black_box(
                    vehicle::critical_speed(black_box(&rig2), &SearchOptions::default()).ok(),
                );
            }),
        },
    ])
}
