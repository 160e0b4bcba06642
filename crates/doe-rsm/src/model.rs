//! Polynomial model terms and the model matrix X (freight derailment paper, eq. (8)–(11)).
//!
//! A term is a monomial in the coded factors: the constant `1`, `x1`, `x1^2`, `x1:x2`. Names
//! use the factors' names. A full quadratic in k factors has 1 + 2k + k(k−1)/2 terms in the
//! paper's order (eq. 9): constant, linear, pure quadratic, interactions.
//!
//! ```text
//! y(x) = β0 + Σ βj·xj + Σ βjj·xj² + Σ_{i<j} βij·xi·xj         (8)
//! X = [1, D_i1, …, D_i1², …, D_i1·D_i2, …]  (one row per run)   (11)
//! ```

use crate::error::{DoeRsmError, Result};

/// A monomial term: (factor index, power) pairs, sorted by factor, powers ≥ 1; empty = constant.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Term(Vec<(usize, u32)>);

impl Term {
    /// The constant term `1`.
    pub fn constant() -> Self {
        Self(Vec::new())
    }

    /// The linear term x_j (factor index j, 0-based).
    pub fn linear(j: usize) -> Self {
        Self(vec![(j, 1)])
    }

    /// The pure quadratic term x_j².
    pub fn square(j: usize) -> Self {
        Self(vec![(j, 2)])
    }

    /// The two-factor interaction x_i·x_j (i ≠ j).
    pub fn interaction(i: usize, j: usize) -> Self {
        let mut f = vec![(i.min(j), 1), (i.max(j), 1)];
        f.dedup_by(|a, b| {
            if a.0 == b.0 {
                b.1 += a.1;
                true
            } else {
                false
            }
        });
        Self(f)
    }

    /// A term from (factor index, power) pairs (sorted here; zero powers dropped).
    pub(crate) fn from_factors(mut factors: Vec<(usize, u32)>) -> Self {
        factors.retain(|f| f.1 > 0);
        factors.sort_unstable();
        Self(factors)
    }

    /// The (factor index, power) pairs of the monomial.
    pub fn factors(&self) -> &[(usize, u32)] {
        &self.0
    }

    /// Total degree (0 for the constant).
    pub fn degree(&self) -> u32 {
        self.0.iter().map(|f| f.1).sum()
    }

    /// Whether this is the constant term.
    pub fn is_constant(&self) -> bool {
        self.0.is_empty()
    }

    /// The term's value at the coded point `x`.
    pub fn eval(&self, x: &[f64]) -> f64 {
        self.0.iter().fold(1.0, |acc, &(j, p)| match p {
            1 => acc * x[j],
            2 => acc * x[j] * x[j],
            _ => acc * x[j].powi(p as i32),
        })
    }

    /// Whether every factor power of `self` is ≤ that of `other` (`self` divides `other`):
    /// the hierarchy relation (x1 is a parent of x1^2 and of x1:x2).
    pub fn divides(&self, other: &Term) -> bool {
        self.0
            .iter()
            .all(|&(j, p)| other.0.iter().any(|&(oj, op)| oj == j && op >= p))
    }

    /// The name with the given factor names: `1`, `x1`, `x1^2`, `x1:x2`.
    pub fn name<S: AsRef<str>>(&self, factors: &[S]) -> String {
        if self.0.is_empty() {
            return "1".into();
        }
        self.0
            .iter()
            .map(|&(j, p)| {
                let n = factors.get(j).map_or("?", AsRef::as_ref);
                if p == 1 {
                    n.to_owned()
                } else {
                    format!("{n}^{p}")
                }
            })
            .collect::<Vec<_>>()
            .join(":")
    }

    /// Reads a term name (`1`, `x1`, `x1^2`, `x1:x2`) over the given factor names.
    ///
    /// # Errors
    /// [`DoeRsmError::UnknownTerm`] naming the term and why.
    pub fn parse<S: AsRef<str>>(text: &str, factors: &[S]) -> Result<Self> {
        let t = text.trim();
        if t == "1" {
            return Ok(Self::constant());
        }
        let bad = |reason: String| DoeRsmError::UnknownTerm {
            term: text.to_owned(),
            reason,
        };
        let mut parts: Vec<(usize, u32)> = Vec::new();
        for piece in t.split(':') {
            let (name, power) = match piece.split_once('^') {
                Some((n, p)) => {
                    let p: u32 = p
                        .trim()
                        .parse()
                        .map_err(|_| bad(format!("power '{p}' is not a positive integer")))?;
                    if p == 0 {
                        return Err(bad("power 0".into()));
                    }
                    (n.trim(), p)
                }
                None => (piece.trim(), 1),
            };
            let j = factors
                .iter()
                .position(|f| f.as_ref() == name)
                .ok_or_else(|| {
                    bad(format!(
                        "no factor named '{name}' (factors: {})",
                        factors
                            .iter()
                            .map(AsRef::as_ref)
                            .collect::<Vec<_>>()
                            .join(", ")
                    ))
                })?;
            match parts.iter_mut().find(|f| f.0 == j) {
                Some(f) => f.1 += power,
                None => parts.push((j, power)),
            }
        }
        parts.sort_unstable();
        Ok(Self(parts))
    }
}

/// Which terms a model has.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ModelSpec {
    /// 1, x1 … xk.
    Linear,
    /// 1, x1 … xk, then every xi:xj (i < j).
    Interaction,
    /// 1, x1 … xk, then x1² … xk².
    PureQuadratic,
    /// The full quadratic of eq. (9): 1, linear, pure quadratic, interactions.
    Quadratic,
    /// An explicit list of term names (`1`, `x1`, `x1^2`, `x1:x2`).
    Terms(Vec<String>),
}

/// A polynomial model over named factors: the factor names and the terms in column order.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    factors: Vec<String>,
    terms: Vec<Term>,
}

impl Model {
    /// Builds the model's terms for the named factors.
    ///
    /// # Errors
    /// [`DoeRsmError::Empty`] for no factors or an empty name; [`DoeRsmError::DuplicateName`];
    /// [`DoeRsmError::UnknownTerm`] for a term list entry that cannot be read or repeats.
    ///
    /// # Examples
    /// ```
    /// use raildyn_doe_rsm::{Model, ModelSpec};
    /// let m = Model::new(&["x1", "x2", "x3"], &ModelSpec::Quadratic)?;
    /// assert_eq!(m.term_names()[4], "x1^2");
    /// assert_eq!(m.term_names()[7], "x1:x2");
    /// assert_eq!(m.terms().len(), 10); // eq. (9)
    /// # Ok::<(), raildyn_doe_rsm::DoeRsmError>(())
    /// ```
    pub fn new<S: AsRef<str>>(factors: &[S], spec: &ModelSpec) -> Result<Self> {
        let factors: Vec<String> = factors
            .iter()
            .map(|f| f.as_ref().trim().to_owned())
            .collect();
        if factors.is_empty() {
            return Err(DoeRsmError::Empty {
                what: "list of factors",
            });
        }
        for (i, f) in factors.iter().enumerate() {
            if f.is_empty() {
                return Err(DoeRsmError::Empty {
                    what: "factor name",
                });
            }
            if f.contains([':', '^']) || f == "1" {
                return Err(DoeRsmError::UnknownTerm {
                    term: f.clone(),
                    reason: "a factor name must not be '1' or contain ':' or '^'".into(),
                });
            }
            if factors[..i].contains(f) {
                return Err(DoeRsmError::DuplicateName {
                    what: "factor",
                    name: f.clone(),
                });
            }
        }
        let k = factors.len();
        let mut terms = vec![Term::constant()];
        let linear = (0..k).map(Term::linear);
        let squares = (0..k).map(Term::square);
        let pairs = (0..k).flat_map(|i| (i + 1..k).map(move |j| Term::interaction(i, j)));
        match spec {
            ModelSpec::Linear => terms.extend(linear),
            ModelSpec::Interaction => terms.extend(linear.chain(pairs)),
            ModelSpec::PureQuadratic => terms.extend(linear.chain(squares)),
            ModelSpec::Quadratic => terms.extend(linear.chain(squares).chain(pairs)),
            ModelSpec::Terms(list) => {
                terms.clear();
                for name in list {
                    let t = Term::parse(name, &factors)?;
                    if terms.contains(&t) {
                        return Err(DoeRsmError::UnknownTerm {
                            term: name.clone(),
                            reason: "term listed twice".into(),
                        });
                    }
                    terms.push(t);
                }
                if terms.is_empty() {
                    return Err(DoeRsmError::Empty {
                        what: "list of terms",
                    });
                }
            }
        }
        Ok(Self { factors, terms })
    }

    /// A model over the same factors with the given terms.
    pub(crate) fn with_terms(&self, terms: Vec<Term>) -> Self {
        Self {
            factors: self.factors.clone(),
            terms,
        }
    }

    /// The factor names.
    pub fn factors(&self) -> &[String] {
        &self.factors
    }

    /// The terms, in column order.
    pub fn terms(&self) -> &[Term] {
        &self.terms
    }

    /// The term names, in column order.
    pub fn term_names(&self) -> Vec<String> {
        self.terms.iter().map(|t| t.name(&self.factors)).collect()
    }

    /// Whether the model has the constant term.
    pub fn has_constant(&self) -> bool {
        self.terms.iter().any(Term::is_constant)
    }

    /// One row of X (eq. 11) at the coded point `x`.
    pub fn row(&self, x: &[f64]) -> Vec<f64> {
        self.terms.iter().map(|t| t.eval(x)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        let f = ["x1", "x2", "x3"];
        let m = Model::new(&f, &ModelSpec::Quadratic).unwrap();
        for (t, n) in m.terms().iter().zip(m.term_names()) {
            assert_eq!(&Term::parse(&n, &f).unwrap(), t);
        }
        assert_eq!(
            m.term_names(),
            [
                "1", "x1", "x2", "x3", "x1^2", "x2^2", "x3^2", "x1:x2", "x1:x3", "x2:x3"
            ]
        );
        assert_eq!(Term::parse("x2:x1", &f).unwrap(), Term::interaction(0, 1));
        assert_eq!(Term::parse("x1:x1", &f).unwrap(), Term::square(0));
    }

    #[test]
    fn bad_names_are_typed_errors() {
        let f = ["a", "b"];
        assert!(matches!(
            Term::parse("c", &f),
            Err(DoeRsmError::UnknownTerm { .. })
        ));
        assert!(matches!(
            Term::parse("a^x", &f),
            Err(DoeRsmError::UnknownTerm { .. })
        ));
        assert!(matches!(
            Model::new(&["a", "a"], &ModelSpec::Linear),
            Err(DoeRsmError::DuplicateName { .. })
        ));
        assert!(matches!(
            Model::new(&f, &ModelSpec::Terms(vec!["a".into(), "a".into()])),
            Err(DoeRsmError::UnknownTerm { .. })
        ));
    }

    #[test]
    fn hierarchy_relation() {
        assert!(Term::linear(0).divides(&Term::square(0)));
        assert!(Term::linear(1).divides(&Term::interaction(0, 1)));
        assert!(!Term::square(0).divides(&Term::interaction(0, 1)));
        assert!(Term::constant().divides(&Term::linear(3)));
    }
}
