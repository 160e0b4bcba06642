//! Named parameter sets (a vehicle's masses, inertias, stiffnesses, …), read from TOML and scaled
//! between full size and model.
//!
//! File layout, values in SI:
//!
//! ```toml
//! [[parameter]]
//! name = "frame mass"
//! quantity = "mass"
//! value = 487.5
//! description = "optional free text"
//! ```

use crate::error::{Result, ScalingError};
use crate::factors::{Direction, SimilarityFactors};
use crate::quantity::{Quantity, Sign};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// One named value of a known quantity, checked (finite; not negative where the quantity forbids).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Parameter {
    name: String,
    quantity: Quantity,
    value: f64,
}

impl Parameter {
    /// A parameter `name` of `quantity` with `value` in the quantity's SI unit.
    ///
    /// # Errors
    /// [`ScalingError::NonFiniteParameter`] for NaN or ±∞, [`ScalingError::NegativeParameter`]
    /// for a negative mass, inertia, stiffness, … (see [`Quantity::sign`]), and
    /// [`ScalingError::EmptyParameterName`] for a blank name.
    ///
    /// # Examples
    /// ```
    /// use raildyn_scaling::{Parameter, Quantity};
    /// let p = Parameter::new("frame mass", Quantity::Mass, 487.5)?;
    /// assert_eq!(p.value(), 487.5);
    /// assert!(Parameter::new("frame mass", Quantity::Mass, -1.0).is_err());
    /// # Ok::<(), raildyn_scaling::ScalingError>(())
    /// ```
    pub fn new(name: impl Into<String>, quantity: Quantity, value: f64) -> Result<Self> {
        Self::checked(name.into(), quantity, value, 0)
    }

    fn checked(name: String, quantity: Quantity, value: f64, index: usize) -> Result<Self> {
        if name.trim().is_empty() {
            return Err(ScalingError::EmptyParameterName { index });
        }
        if !value.is_finite() {
            return Err(ScalingError::NonFiniteParameter {
                parameter: name,
                value,
            });
        }
        if quantity.sign() == Sign::NonNegative && value < 0.0 {
            return Err(ScalingError::NegativeParameter {
                parameter: name,
                quantity: quantity.key(),
                value,
            });
        }
        Ok(Self {
            name,
            quantity,
            value,
        })
    }

    /// The parameter's name.
    #[must_use]
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The parameter's quantity.
    #[must_use]
    pub const fn quantity(&self) -> Quantity {
        self.quantity
    }

    /// The value in the quantity's SI unit ([`Quantity::unit`]).
    #[must_use]
    pub const fn value(&self) -> f64 {
        self.value
    }
}

/// A parameter and its scaled value; serialises as `{"name", "quantity", "value", "scaled"}`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScaledParameter {
    /// The parameter's name.
    pub name: String,
    /// The parameter's quantity.
    pub quantity: Quantity,
    /// The given value, in the quantity's SI unit.
    pub value: f64,
    /// The scaled value, in the quantity's SI unit.
    pub scaled: f64,
}

/// An ordered set of parameters with unique names.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ParameterSet {
    parameters: Vec<Parameter>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    #[serde(default)]
    parameter: Vec<RawParameter>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawParameter {
    name: String,
    quantity: String,
    value: f64,
    #[serde(default)]
    #[allow(dead_code)]
    description: Option<String>,
}

impl ParameterSet {
    /// A set from checked parameters.
    ///
    /// # Errors
    /// [`ScalingError::DuplicateParameter`] when two parameters share a name.
    pub fn new(parameters: Vec<Parameter>) -> Result<Self> {
        let mut seen: HashMap<&str, usize> = HashMap::with_capacity(parameters.len());
        for (i, p) in parameters.iter().enumerate() {
            if let Some(&first) = seen.get(p.name()) {
                return Err(ScalingError::DuplicateParameter {
                    name: p.name.clone(),
                    first,
                    second: i,
                });
            }
            seen.insert(p.name(), i);
        }
        Ok(Self { parameters })
    }

    /// Parse a TOML parameter file (see the module docs for the layout).
    ///
    /// # Errors
    /// [`ScalingError::Toml`] for malformed TOML, missing or unknown keys;
    /// [`ScalingError::UnknownQuantity`], [`ScalingError::NonFiniteParameter`],
    /// [`ScalingError::NegativeParameter`], [`ScalingError::EmptyParameterName`] naming the
    /// parameter; [`ScalingError::DuplicateParameter`]; [`ScalingError::EmptyParameterSet`].
    ///
    /// # Examples
    /// ```
    /// use raildyn_scaling::{Direction, ParameterSet, SimilarityFactors};
    /// let set = ParameterSet::from_toml_str(r#"
    ///     [[parameter]]
    ///     name = "frame mass"
    ///     quantity = "mass"
    ///     value = 487.5
    /// "#)?;
    /// let scaled = set.scale(&SimilarityFactors::dlr(5.0, 0.5)?, Direction::ToModel);
    /// assert!((scaled[0].scaled - 7.8).abs() < 1e-12); // DLR paper, Table 1
    /// # Ok::<(), raildyn_scaling::ScalingError>(())
    /// ```
    pub fn from_toml_str(text: &str) -> Result<Self> {
        let raw: RawFile = toml::from_str(text)?;
        if raw.parameter.is_empty() {
            return Err(ScalingError::EmptyParameterSet);
        }
        let parameters = raw
            .parameter
            .into_iter()
            .enumerate()
            .map(|(i, p)| {
                let quantity = Quantity::from_key(p.quantity.trim(), &p.name)?;
                Parameter::checked(p.name, quantity, p.value, i)
            })
            .collect::<Result<Vec<_>>>()?;
        Self::new(parameters)
    }

    /// The parameters in file order.
    #[must_use]
    pub fn parameters(&self) -> &[Parameter] {
        &self.parameters
    }

    /// Number of parameters.
    #[must_use]
    pub fn len(&self) -> usize {
        self.parameters.len()
    }

    /// True when the set holds no parameter.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.parameters.is_empty()
    }

    /// Scale every parameter in `direction`; the order of the set is kept.
    #[must_use]
    pub fn scale(&self, factors: &SimilarityFactors, direction: Direction) -> Vec<ScaledParameter> {
        self.parameters
            .iter()
            .map(|p| ScaledParameter {
                name: p.name.clone(),
                quantity: p.quantity,
                value: p.value,
                scaled: factors.scale(p.quantity, p.value, direction),
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One division by an exactly representable factor.
    const ONE_DIVISION: f64 = 1e-15;

    #[test]
    fn reads_and_scales_a_file() {
        let set = ParameterSet::from_toml_str(
            r#"
            [[parameter]]
            name = "gauge"
            quantity = "length"
            value = 1.435
            [[parameter]]
            name = "primary lateral"
            quantity = "stiffness"
            value = 830000
            description = "per axlebox"
            "#,
        )
        .unwrap();
        assert_eq!(set.len(), 2);
        let f = SimilarityFactors::dlr(5.0, 0.5).unwrap();
        let out = set.scale(&f, Direction::ToModel);
        assert!((out[0].scaled - 0.287).abs() < ONE_DIVISION);
        assert!((out[1].scaled / 6.64e4 - 1.0).abs() < ONE_DIVISION);
        assert_eq!(out[1].name, "primary lateral");
    }

    #[test]
    fn bad_entries_are_named() {
        let unknown = "[[parameter]]\nname = \"x\"\nquantity = \"mas\"\nvalue = 1.0\n";
        assert!(matches!(
            ParameterSet::from_toml_str(unknown),
            Err(ScalingError::UnknownQuantity { parameter, .. }) if parameter == "x"
        ));
        let nan = "[[parameter]]\nname = \"x\"\nquantity = \"mass\"\nvalue = nan\n";
        assert!(matches!(
            ParameterSet::from_toml_str(nan),
            Err(ScalingError::NonFiniteParameter { parameter, .. }) if parameter == "x"
        ));
        let negative = "[[parameter]]\nname = \"m\"\nquantity = \"mass\"\nvalue = -2\n";
        assert!(matches!(
            ParameterSet::from_toml_str(negative),
            Err(ScalingError::NegativeParameter { parameter, value, .. })
                if parameter == "m" && (value + 2.0).abs() < f64::EPSILON
        ));
        let twice = "[[parameter]]\nname = \"m\"\nquantity = \"mass\"\nvalue = 2\n\
                     [[parameter]]\nname = \"m\"\nquantity = \"mass\"\nvalue = 3\n";
        assert!(matches!(
            ParameterSet::from_toml_str(twice),
            Err(ScalingError::DuplicateParameter {
                first: 0,
                second: 1,
                ..
            })
        ));
        let typo = "[[parameter]]\nname = \"m\"\nquantity = \"mass\"\nvaleu = 2\n";
        assert!(matches!(
            ParameterSet::from_toml_str(typo),
            Err(ScalingError::Toml(_))
        ));
        assert!(matches!(
            ParameterSet::from_toml_str(""),
            Err(ScalingError::EmptyParameterSet)
        ));
        let blank = "[[parameter]]\nname = \" \"\nquantity = \"mass\"\nvalue = 2\n";
        assert!(matches!(
            ParameterSet::from_toml_str(blank),
            Err(ScalingError::EmptyParameterName { index: 0 })
        ));
    }

    #[test]
    fn signed_quantities_accept_negative_values() {
        let p = Parameter::new("height below axle", Quantity::Length, -0.1).unwrap();
        assert_eq!(p.quantity(), Quantity::Length);
    }
}
