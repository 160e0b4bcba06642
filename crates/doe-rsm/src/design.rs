//! Designs of experiments in coded units: 2^k full factorial (Yates order), central composite,
//! Box–Behnken and seeded Latin hypercube designs; categorical replication and seeded run order.
//!
//! # Formulas
//! Freight derailment paper §4.2, eq. (4) and (7); Montgomery, *Design and Analysis of
//! Experiments*, §14.4 (CCD); Myers, Montgomery & Anderson-Cook, *Response Surface Methodology*,
//! §7.4 (choice of α):
//! ```text
//! factorial run i (0-based), factor j:  x_ij = +1 if bit j of i is set, else −1   (Yates order, eq. 7)
//! CCD runs  n = 2^k + 2k + n0                                                   (eq. 4 with n0 = 1)
//! axial runs (2j, 2j+1): x_j = −α, +α, other factors 0                          (eq. 7)
//! α rotatable   = (2^k)^¼                    (1.682 for k = 3)
//! α orthogonal  = [F·(√(F + T) − √F)²/4]^¼,  F = 2^k, T = 2k + n0
//! α spherical   = √k,   face-centred = 1
//! inscribed: every run divided by α, so the axial runs sit at ±1
//! Box–Behnken: for every pair i < j the 2² factorial in (x_i, x_j), other factors 0, then n0 centres
//! Latin hypercube: x_ij = −1 + 2·(π_j(i) + u_ij)/n, π_j a seeded permutation, u_ij ∈ [0, 1)
//! ```

use crate::coding::FactorCoding;
use crate::error::{DoeRsmError, Result};
use crate::rng::SplitMix64;

/// Smallest number of continuous factors of any design.
pub const MIN_FACTORS: usize = 2;
/// Largest number of continuous factors of any design (2^10 = 1024 factorial runs).
pub const MAX_FACTORS: usize = 10;

/// How a central composite design's axial distance α is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Alpha {
    /// α = (2^k)^¼: the prediction variance depends only on ‖x‖ (1.682 for k = 3, eq. 7).
    Rotatable,
    /// α = [F·(√(F + T) − √F)²/4]^¼: the quadratic columns are orthogonal (depends on n0).
    Orthogonal,
    /// α = 1: axial runs on the faces of the cube.
    FaceCentred,
    /// α = √k: every non-centre run on the sphere of radius √k.
    Spherical,
    /// A given α [-], finite and > 0.
    Value(f64),
}

/// Whether the factorial cube or the axial runs sit at ±1.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Placement {
    /// Factorial runs at ±1, axial runs at ±α (the paper's design).
    Circumscribed,
    /// Axial runs at ±1, factorial runs at ±1/α.
    Inscribed,
}

/// What a run of a design is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunKind {
    /// A vertex of the factorial cube (or a Box–Behnken edge midpoint).
    Factorial,
    /// An axial (star) run.
    Axial,
    /// A centre run x = 0.
    Centre,
    /// A Latin-hypercube sample.
    Sample,
}

/// One run of a design.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// Run identifier, 1-based, in run order (the paper's simulation ID).
    pub id: usize,
    /// Position in the design's standard order, 1-based (equal to `id` unless randomised).
    pub standard_order: usize,
    /// Coded levels x [-], one per continuous factor.
    pub coded: Vec<f64>,
    /// What kind of run it is.
    pub kind: RunKind,
    /// The level of the categorical factor, when the design was replicated over one.
    pub level: Option<String>,
}

/// A design in coded units: its runs, in run order, and the extreme coded level.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    runs: Vec<Run>,
    factors: usize,
    alpha: Option<f64>,
    extreme: f64,
}

fn check_factors(design: &'static str, k: usize, min: usize, max: usize) -> Result<()> {
    if (min..=max).contains(&k) {
        Ok(())
    } else {
        Err(DoeRsmError::InvalidFactorCount {
            design,
            k,
            min,
            max,
        })
    }
}

fn numbered(points: Vec<(Vec<f64>, RunKind)>) -> Vec<Run> {
    points
        .into_iter()
        .enumerate()
        .map(|(i, (coded, kind))| Run {
            id: i + 1,
            standard_order: i + 1,
            coded,
            kind,
            level: None,
        })
        .collect()
}

/// The 2^k vertices in standard (Yates) order: factor 1 changes fastest (eq. 7).
fn yates(k: usize, level: f64) -> Vec<Vec<f64>> {
    (0..1usize << k)
        .map(|i| {
            (0..k)
                .map(|j| if (i >> j) & 1 == 1 { level } else { -level })
                .collect()
        })
        .collect()
}

impl Alpha {
    /// The axial distance α [-] for k factors and n0 centre points (formulas in the module docs).
    ///
    /// # Errors
    /// [`DoeRsmError::InvalidAlpha`] for a given value that is not finite and > 0.
    pub fn value(self, k: usize, center_points: usize) -> Result<f64> {
        let f = (1u64 << k.min(62)) as f64;
        let a = match self {
            Alpha::Rotatable => f.powf(0.25),
            Alpha::Orthogonal => {
                let t = (2 * k + center_points) as f64;
                let q = ((f + t).sqrt() - f.sqrt()).powi(2);
                (f * q / 4.0).powf(0.25)
            }
            Alpha::FaceCentred => 1.0,
            Alpha::Spherical => (k as f64).sqrt(),
            Alpha::Value(a) => a,
        };
        if a.is_finite() && a > 0.0 {
            Ok(a)
        } else {
            Err(DoeRsmError::InvalidAlpha(a))
        }
    }
}

impl Design {
    /// The 2^k full factorial at ±1 in standard (Yates) order, factor 1 fastest.
    ///
    /// `factors`: k, in 2..=10. `center_points`: n0 centre runs appended after the vertices.
    ///
    /// # Errors
    /// [`DoeRsmError::InvalidFactorCount`] for k outside 2..=10.
    ///
    /// # Examples
    /// ```
    /// use raildyn_doe_rsm::Design;
    /// let d = Design::full_factorial(3, 0)?;
    /// assert_eq!(d.runs()[1].coded, vec![1.0, -1.0, -1.0]); // eq. (7), second row of D
    /// # Ok::<(), raildyn_doe_rsm::DoeRsmError>(())
    /// ```
    pub fn full_factorial(factors: usize, center_points: usize) -> Result<Self> {
        check_factors("a full factorial", factors, MIN_FACTORS, MAX_FACTORS)?;
        let mut points: Vec<_> = yates(factors, 1.0)
            .into_iter()
            .map(|x| (x, RunKind::Factorial))
            .collect();
        points.extend((0..center_points).map(|_| (vec![0.0; factors], RunKind::Centre)));
        Ok(Self {
            runs: numbered(points),
            factors,
            alpha: None,
            extreme: 1.0,
        })
    }

    /// A central composite design: the 2^k factorial (Yates order), the 2k axial runs (−α, +α
    /// for factor 1, then factor 2, …), then n0 centre runs, as the paper's matrix D (eq. 7).
    ///
    /// `factors`: k in 2..=10; `alpha`: how α is chosen; `placement`: circumscribed or
    /// inscribed; `center_points`: n0.
    ///
    /// # Errors
    /// [`DoeRsmError::InvalidFactorCount`]; [`DoeRsmError::InvalidAlpha`].
    ///
    /// # Examples
    /// ```
    /// use raildyn_doe_rsm::{Alpha, Design, Placement};
    /// // The paper's design: k = 3, rotatable, one centre run, 15 runs (eq. 4).
    /// let d = Design::central_composite(3, Alpha::Rotatable, Placement::Circumscribed, 1)?;
    /// assert_eq!(d.runs().len(), 15);
    /// assert!((d.alpha().unwrap_or(0.0) - 1.682).abs() < 5e-4);
    /// # Ok::<(), raildyn_doe_rsm::DoeRsmError>(())
    /// ```
    pub fn central_composite(
        factors: usize,
        alpha: Alpha,
        placement: Placement,
        center_points: usize,
    ) -> Result<Self> {
        check_factors(
            "a central composite design",
            factors,
            MIN_FACTORS,
            MAX_FACTORS,
        )?;
        let a = alpha.value(factors, center_points)?;
        let scale = match placement {
            Placement::Circumscribed => 1.0,
            Placement::Inscribed => 1.0 / a,
        };
        let mut points: Vec<_> = yates(factors, scale)
            .into_iter()
            .map(|x| (x, RunKind::Factorial))
            .collect();
        for j in 0..factors {
            for sign in [-1.0, 1.0] {
                let mut x = vec![0.0; factors];
                x[j] = sign * a * scale;
                points.push((x, RunKind::Axial));
            }
        }
        points.extend((0..center_points).map(|_| (vec![0.0; factors], RunKind::Centre)));
        Ok(Self {
            runs: numbered(points),
            factors,
            alpha: Some(a),
            extreme: (a * scale).max(scale),
        })
    }

    /// A Box–Behnken design: for every pair of factors i < j the 2² factorial at ±1 in (x_i, x_j)
    /// with the others at 0 (the pairwise construction, as pyDOE's `bbdesign`), then n0 centres.
    ///
    /// # Errors
    /// [`DoeRsmError::InvalidFactorCount`] for k outside 3..=7.
    pub fn box_behnken(factors: usize, center_points: usize) -> Result<Self> {
        check_factors("a Box-Behnken design", factors, 3, 7)?;
        let mut points = Vec::new();
        for i in 0..factors {
            for j in i + 1..factors {
                for corner in yates(2, 1.0) {
                    let mut x = vec![0.0; factors];
                    x[i] = corner[0];
                    x[j] = corner[1];
                    points.push((x, RunKind::Factorial));
                }
            }
        }
        points.extend((0..center_points).map(|_| (vec![0.0; factors], RunKind::Centre)));
        Ok(Self {
            runs: numbered(points),
            factors,
            alpha: None,
            extreme: 1.0,
        })
    }

    /// A Latin hypercube of `runs` samples on [−1, 1]^k: every factor's range is cut into `runs`
    /// equal strata, each stratum sampled once, strata paired by seeded random permutations.
    ///
    /// # Errors
    /// [`DoeRsmError::InvalidFactorCount`]; [`DoeRsmError::InvalidRunCount`] for zero runs.
    pub fn latin_hypercube(factors: usize, runs: usize, seed: u64) -> Result<Self> {
        check_factors("a Latin hypercube", factors, MIN_FACTORS, MAX_FACTORS)?;
        if runs == 0 {
            return Err(DoeRsmError::InvalidRunCount { runs, min: 1 });
        }
        let mut rng = SplitMix64::new(seed);
        let n = runs as f64;
        let mut columns = Vec::with_capacity(factors);
        for _ in 0..factors {
            let strata = rng.permutation(runs);
            columns.push(
                strata
                    .into_iter()
                    .map(|s| -1.0 + 2.0 * (s as f64 + rng.next_f64()) / n)
                    .collect::<Vec<_>>(),
            );
        }
        let points = (0..runs)
            .map(|i| (columns.iter().map(|c| c[i]).collect(), RunKind::Sample))
            .collect();
        Ok(Self {
            runs: numbered(points),
            factors,
            alpha: None,
            extreme: 1.0,
        })
    }

    /// The runs, in run order.
    pub fn runs(&self) -> &[Run] {
        &self.runs
    }

    /// Number of continuous factors k.
    pub fn factors(&self) -> usize {
        self.factors
    }

    /// The axial distance α [-] of a central composite design (`None` for other designs).
    pub fn alpha(&self) -> Option<f64> {
        self.alpha
    }

    /// The largest coded level |x| of any single factor [-] (α for a circumscribed CCD, 1
    /// otherwise): the level a factor's natural range ends map to by default (Table 3).
    pub fn extreme(&self) -> f64 {
        self.extreme
    }

    /// The coded points, in run order.
    pub fn points(&self) -> Vec<Vec<f64>> {
        self.runs.iter().map(|r| r.coded.clone()).collect()
    }

    /// The design replicated once per level of a categorical factor, level by level (Table 4:
    /// IDs 01–15 W2R, 16–30 none, 31–45 W4R); IDs run on through the replicates.
    ///
    /// # Errors
    /// [`DoeRsmError::Empty`] for no levels or an empty name; [`DoeRsmError::DuplicateName`].
    pub fn replicate_over<S: AsRef<str>>(&self, levels: &[S]) -> Result<Self> {
        if levels.is_empty() {
            return Err(DoeRsmError::Empty {
                what: "list of categorical levels",
            });
        }
        for (i, l) in levels.iter().enumerate() {
            if l.as_ref().trim().is_empty() {
                return Err(DoeRsmError::Empty {
                    what: "categorical level name",
                });
            }
            if levels[..i].iter().any(|m| m.as_ref() == l.as_ref()) {
                return Err(DoeRsmError::DuplicateName {
                    what: "level",
                    name: l.as_ref().to_owned(),
                });
            }
        }
        let n = self.runs.len();
        let runs = levels
            .iter()
            .enumerate()
            .flat_map(|(li, level)| {
                self.runs.iter().map(move |r| Run {
                    id: li * n + r.id,
                    standard_order: li * n + r.standard_order,
                    coded: r.coded.clone(),
                    kind: r.kind,
                    level: Some(level.as_ref().to_owned()),
                })
            })
            .collect();
        Ok(Self {
            runs,
            ..self.clone()
        })
    }

    /// The same runs in a seeded random order (Fisher–Yates); IDs are renumbered in the new order,
    /// `standard_order` keeps each run's place in the standard order.
    #[must_use]
    pub fn randomized(&self, seed: u64) -> Self {
        let mut rng = SplitMix64::new(seed);
        let order = rng.permutation(self.runs.len());
        let runs = order
            .into_iter()
            .enumerate()
            .map(|(i, src)| Run {
                id: i + 1,
                ..self.runs[src].clone()
            })
            .collect();
        Self {
            runs,
            ..self.clone()
        }
    }

    /// The natural values of every run, one [`FactorCoding`] per factor (eq. 5).
    ///
    /// # Errors
    /// [`DoeRsmError::DimensionMismatch`] if `codings` does not have one entry per factor;
    /// [`DoeRsmError::NonFinite`] as [`FactorCoding::to_natural`].
    pub fn natural(&self, codings: &[FactorCoding]) -> Result<Vec<Vec<f64>>> {
        if codings.len() != self.factors {
            return Err(DoeRsmError::DimensionMismatch {
                what: "list of factor codings",
                expected: self.factors,
                got: codings.len(),
            });
        }
        self.runs
            .iter()
            .map(|r| {
                r.coded
                    .iter()
                    .zip(codings)
                    .map(|(&x, c)| c.to_natural(x))
                    .collect()
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rotatable α for k = 3 as the paper rounds it (eq. 7).
    const PAPER_ALPHA: f64 = 1.682;
    /// Half a unit of the paper's fourth decimal.
    const PRINTED_ALPHA: f64 = 5e-4;
    /// A few roundings of a closed form.
    const CLOSED_FORM: f64 = 1e-12;

    /// Freight derailment paper, eq. (7): the transpose of matrix D, row by row.
    #[test]
    fn ccd_k3_is_matrix_d_of_eq_7() {
        let d =
            Design::central_composite(3, Alpha::Rotatable, Placement::Circumscribed, 1).unwrap();
        let a = d.alpha().unwrap();
        assert!((a - PAPER_ALPHA).abs() < PRINTED_ALPHA);
        let dt = [
            [
                -1., 1., -1., 1., -1., 1., -1., 1., -a, a, 0., 0., 0., 0., 0.,
            ],
            [
                -1., -1., 1., 1., -1., -1., 1., 1., 0., 0., -a, a, 0., 0., 0.,
            ],
            [
                -1., -1., -1., -1., 1., 1., 1., 1., 0., 0., 0., 0., -a, a, 0.,
            ],
        ];
        for (i, run) in d.runs().iter().enumerate() {
            for (j, row) in dt.iter().enumerate() {
                assert!(
                    (run.coded[j] - row[i]).abs() <= CLOSED_FORM,
                    "run {i}, x{j}"
                );
            }
        }
        assert_eq!(d.runs()[14].kind, RunKind::Centre);
        assert!((d.extreme() - a).abs() <= CLOSED_FORM);
    }

    #[test]
    fn alpha_kinds() {
        let rot = Alpha::Rotatable.value(3, 1).unwrap();
        assert!((rot - 8f64.powf(0.25)).abs() <= CLOSED_FORM);
        // Orthogonal, k = 2, n0 = 1: F = 4, T = 5, (3 − 2)² = 1, α = 1 (Myers et al., Table 7.x).
        assert!((Alpha::Orthogonal.value(2, 1).unwrap() - 1.0).abs() <= CLOSED_FORM);
        assert!((Alpha::Spherical.value(3, 1).unwrap() - 3f64.sqrt()).abs() <= CLOSED_FORM);
        assert!((Alpha::FaceCentred.value(5, 0).unwrap() - 1.0).abs() <= CLOSED_FORM);
        for bad in [0.0, -1.0, f64::NAN] {
            assert!(matches!(
                Alpha::Value(bad).value(3, 1),
                Err(DoeRsmError::InvalidAlpha(_))
            ));
        }
    }

    /// With the orthogonal α the centred pure-quadratic columns are mutually orthogonal.
    #[test]
    fn orthogonal_alpha_makes_quadratic_columns_orthogonal() {
        for (k, n0) in [(2, 1), (3, 1), (3, 4), (4, 2)] {
            let d = Design::central_composite(k, Alpha::Orthogonal, Placement::Circumscribed, n0)
                .unwrap();
            let n = d.runs().len() as f64;
            let col = |j: usize| -> Vec<f64> {
                let c: Vec<f64> = d.runs().iter().map(|r| r.coded[j].powi(2)).collect();
                let m = c.iter().sum::<f64>() / n;
                c.into_iter().map(|v| v - m).collect()
            };
            let (a, b) = (col(0), col(1));
            let dot: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
            assert!(dot.abs() < 1e-10, "k = {k}, n0 = {n0}: {dot}");
        }
    }

    #[test]
    fn inscribed_puts_axial_runs_at_one() {
        let d = Design::central_composite(3, Alpha::Rotatable, Placement::Inscribed, 2).unwrap();
        let max = d
            .runs()
            .iter()
            .flat_map(|r| r.coded.iter())
            .fold(0.0_f64, |m, v| m.max(v.abs()));
        assert!((max - 1.0).abs() <= CLOSED_FORM);
        assert!((d.runs()[0].coded[0] + 1.0 / d.alpha().unwrap()).abs() <= CLOSED_FORM);
        assert_eq!(d.runs().len(), 8 + 6 + 2);
    }

    #[test]
    fn factor_counts_are_checked() {
        assert!(matches!(
            Design::full_factorial(1, 0),
            Err(DoeRsmError::InvalidFactorCount { k: 1, .. })
        ));
        assert!(matches!(
            Design::full_factorial(11, 0),
            Err(DoeRsmError::InvalidFactorCount { k: 11, .. })
        ));
        assert!(matches!(
            Design::box_behnken(2, 1),
            Err(DoeRsmError::InvalidFactorCount { .. })
        ));
        assert!(matches!(
            Design::latin_hypercube(3, 0, 1),
            Err(DoeRsmError::InvalidRunCount { .. })
        ));
        assert_eq!(Design::full_factorial(10, 0).unwrap().runs().len(), 1024);
    }

    #[test]
    fn box_behnken_k3_has_twelve_edges_and_centres() {
        let d = Design::box_behnken(3, 3).unwrap();
        assert_eq!(d.runs().len(), 15);
        for r in &d.runs()[..12] {
            let zeros = r.coded.iter().filter(|v| v.abs() < CLOSED_FORM).count();
            assert_eq!(zeros, 1);
        }
        assert_eq!(Design::box_behnken(7, 0).unwrap().runs().len(), 21 * 4);
    }

    #[test]
    fn latin_hypercube_fills_every_stratum_once() {
        let n = 17;
        let d = Design::latin_hypercube(4, n, 42).unwrap();
        for j in 0..4 {
            let mut hit = vec![false; n];
            for r in d.runs() {
                let s = ((r.coded[j] + 1.0) / 2.0 * n as f64).floor() as usize;
                assert!(!hit[s]);
                hit[s] = true;
            }
        }
        assert_eq!(d, Design::latin_hypercube(4, n, 42).unwrap());
        assert_ne!(d, Design::latin_hypercube(4, n, 43).unwrap());
    }

    /// Table 4: the 15 runs replicated for W2R (01–15), none (16–30), W4R (31–45).
    #[test]
    fn categorical_replication_numbers_runs_on() {
        let d = Design::central_composite(3, Alpha::Rotatable, Placement::Circumscribed, 1)
            .unwrap()
            .replicate_over(&["W2R", "none", "W4R"])
            .unwrap();
        assert_eq!(d.runs().len(), 45);
        assert_eq!(d.runs()[15].id, 16);
        assert_eq!(d.runs()[15].level.as_deref(), Some("none"));
        assert_eq!(d.runs()[15].coded, d.runs()[0].coded);
        assert!(matches!(
            d.replicate_over(&["a", "a"]),
            Err(DoeRsmError::DuplicateName { .. })
        ));
        let none: [&str; 0] = [];
        assert!(matches!(
            d.replicate_over(&none),
            Err(DoeRsmError::Empty { .. })
        ));
    }

    #[test]
    fn randomized_is_a_seeded_permutation() {
        let d =
            Design::central_composite(3, Alpha::Rotatable, Placement::Circumscribed, 1).unwrap();
        let r = d.randomized(7);
        assert_eq!(r, d.randomized(7));
        let mut orders: Vec<usize> = r.runs().iter().map(|x| x.standard_order).collect();
        assert_ne!(orders, (1..=15).collect::<Vec<_>>());
        orders.sort_unstable();
        assert_eq!(orders, (1..=15).collect::<Vec<_>>());
        for run in r.runs() {
            assert_eq!(run.coded, d.runs()[run.standard_order - 1].coded);
        }
    }
}
