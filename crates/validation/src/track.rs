//! Evaluators of `raildyn-track` cases: curve quantities of a layout file (the freight paper's
//! curve, §2.1), in the unit the case's quantity names.

use raildyn_track::Layout;
use serde::Deserialize;

/// A quantity of a layout file at one distance.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurveCase {
    /// Layout file relative to `fixtures/`.
    pub layout: String,
    /// Distance s [m] along the layout.
    pub distance: f64,
    /// `cant_angle_deg`, `equilibrium_speed_kmh`, `cant_deficiency_mm` (needs `speed_kmh`),
    /// `unbalanced_acceleration` [m/s²] (needs `speed_kmh`), `twist_mm` (needs `base`).
    pub quantity: String,
    /// Speed [km/h], for the deficiency and the acceleration.
    #[serde(default)]
    pub speed_kmh: Option<f64>,
    /// Twist base a [m].
    #[serde(default)]
    pub base: Option<f64>,
}

/// Evaluate a [`CurveCase`].
pub(super) fn curve(c: &CurveCase) -> Result<f64, String> {
    let layout =
        Layout::read_toml(&super::fixtures().join(&c.layout)).map_err(|e| e.to_string())?;
    let speed = || {
        c.speed_kmh
            .map(|v| v / 3.6)
            .ok_or_else(|| format!("{} needs speed_kmh", c.quantity))
    };
    let err = |e: raildyn_track::TrackError| e.to_string();
    match c.quantity.as_str() {
        "cant_angle_deg" => Ok(layout.at(c.distance).map_err(err)?.cant_angle.to_degrees()),
        "equilibrium_speed_kmh" => layout
            .equilibrium_speed(c.distance)
            .map_err(err)?
            .map(|v| v * 3.6)
            .ok_or_else(|| "no equilibrium speed at this distance".to_owned()),
        "cant_deficiency_mm" => {
            Ok(layout.cant_deficiency(c.distance, speed()?).map_err(err)? * 1e3)
        }
        "unbalanced_acceleration" => layout
            .unbalanced_acceleration(c.distance, speed()?)
            .map_err(err),
        "twist_mm" => {
            let base = c.base.ok_or("twist_mm needs base")?;
            Ok(layout.twist(c.distance, base).map_err(err)? * 1e3)
        }
        other => Err(format!(
            "unknown quantity '{other}' (cant_angle_deg, equilibrium_speed_kmh, cant_deficiency_mm, unbalanced_acceleration, twist_mm)"
        )),
    }
}
