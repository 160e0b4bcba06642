//! Evaluators of `raildyn-simulation` cases: static quantities of a vehicle file (the freight
//! paper's Shimms wagon, Appendix A) from the simulator's static equilibrium.

use raildyn_simulation::file::{VehicleOptions, read};
use raildyn_simulation::run::static_equilibrium;
use serde::Deserialize;

/// A static quantity of a vehicle file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StaticsCase {
    /// Vehicle file relative to `fixtures/`.
    pub vehicle: String,
    /// `total_mass_kg`, `mean_wheel_load_kn` (ΣQ over the wheels of the assessed wagon / their
    /// number), `element_force_kn` (the static signal of `element`: a spring's compression, a
    /// stop's force).
    pub quantity: String,
    /// The element, for `element_force_kn`.
    #[serde(default)]
    pub element: Option<String>,
}

/// Evaluate a [`StaticsCase`].
pub(super) fn statics(c: &StaticsCase) -> Result<f64, String> {
    let mut v = read(
        &super::fixtures().join(&c.vehicle),
        &VehicleOptions::default(),
    )
    .map_err(|e| e.to_string())?;
    if c.quantity == "total_mass_kg" {
        return Ok(v.model.total_mass());
    }
    let s = static_equilibrium(&mut v.model).map_err(|e| e.to_string())?;
    match c.quantity.as_str() {
        "mean_wheel_load_kn" => {
            let loads: Vec<f64> = v
                .assessed
                .iter()
                .flat_map(|&w| [s.wheels[w][0].q, s.wheels[w][1].q])
                .collect();
            #[allow(clippy::cast_precision_loss)]
            let mean = loads.iter().sum::<f64>() / loads.len() as f64;
            Ok(mean / 1e3)
        }
        "element_force_kn" => {
            let name = c
                .element
                .as_deref()
                .ok_or("element_force_kn needs element")?;
            let k = v
                .model
                .elements()
                .iter()
                .position(|e| e.name == name)
                .ok_or_else(|| format!("no element '{name}' in {}", c.vehicle))?;
            Ok(v.model.static_signals()[k] / 1e3)
        }
        other => Err(format!(
            "unknown quantity '{other}' (total_mass_kg, mean_wheel_load_kn, element_force_kn)"
        )),
    }
}
