//! Evaluators of `raildyn-scaling` cases (the DLR paper): factors, scaled parameters, defects.

use super::case::FactorsSpec;
use raildyn_scaling::{Direction, Quantity, SimilarityFactors};

/// The checked factors of a case.
pub(super) fn factors(spec: &FactorsSpec) -> Result<SimilarityFactors, String> {
    let f = match (spec.density_factor, spec.time_factor, spec.mass_factor) {
        (Some(density), None, None) => SimilarityFactors::dlr(spec.length_factor, density),
        (None, Some(time), Some(mass)) => {
            SimilarityFactors::user_defined(spec.length_factor, time, mass)
        }
        _ => {
            return Err(
                "factors need density_factor (DLR) or time_factor and mass_factor (user-defined)"
                    .into(),
            );
        }
    }
    .map_err(|e| e.to_string())?;
    match spec.modulus_factor {
        Some(e) => f.with_modulus_factor(e).map_err(|e| e.to_string()),
        None => Ok(f),
    }
}

/// A similarity factor by quantity key, or the density factor.
pub(super) fn factor(spec: &FactorsSpec, key: &str) -> Result<f64, String> {
    let f = factors(spec)?;
    if key == "density" {
        return Ok(f.density());
    }
    let q = Quantity::from_key(key, "case factor").map_err(|e| e.to_string())?;
    Ok(f.factor(q))
}

/// A value scaled in a direction.
pub(super) fn scaled_parameter(
    spec: &FactorsSpec,
    quantity: &str,
    value: f64,
    direction: Direction,
) -> Result<f64, String> {
    let f = factors(spec)?;
    let q = Quantity::from_key(quantity, "case quantity").map_err(|e| e.to_string())?;
    Ok(f.scale(q, value, direction))
}

/// A measure of the similarity defect.
pub(super) fn similarity(spec: &FactorsSpec, measure: &str) -> Result<f64, String> {
    let d = factors(spec)?.similarity();
    match measure {
        "contact_ellipse_ratio" => Ok(d.contact_ellipse_ratio),
        "creep_coefficient_ratio" => Ok(d.creep_coefficient_ratio),
        "froude_factor" => Ok(d.froude_factor),
        "perfect_density_factor" => Ok(d.perfect_density_factor),
        other => Err(format!(
            "unknown similarity measure '{other}' (known: contact_ellipse_ratio, \
             creep_coefficient_ratio, froude_factor, perfect_density_factor)"
        )),
    }
}
