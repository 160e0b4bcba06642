//! Property tests of the similarity laws: identities that hold for every valid factor set.
//!
//! Each identity follows from the definitions in the DLR paper (eq. 1–17):
//! - full → model → full is the identity, because `q_model = q_full/φ_q` and `q_full = q_model·φ_q`;
//! - a model of a model: scaling by (φ_l1, φ_ρ1) then (φ_l2, φ_ρ2) equals scaling by the products,
//!   because every factor is a product of powers of the base factors;
//! - φ_F = φ_m·φ_a, φ_c = φ_F/φ_l, φ_d = φ_F/φ_v, φ_f·φ_t = 1, φ_I = φ_m·φ_l² (eq. 9–10);
//! - dimensionless groups are invariant: ω·√(m/k) has dimension 1, and so do the damping ratio
//!   d/(2√(k·m)) and, when gravity scales (φ_a = 1, the DLR strategy), the Froude number v²/(g·l).

use proptest::prelude::*;
use raildyn_scaling::{Direction, Quantity, SimilarityFactors};

/// Relative error of a chain of a few dozen floating-point products, powers and one cube root.
const CHAIN: f64 = 1e-12;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
}

fn factor() -> impl Strategy<Value = f64> {
    // Scales a rig designer would use, and well beyond: 1/100 … 100.
    (-2.0f64..2.0).prop_map(|e| 10f64.powf(e))
}

fn any_factors() -> impl Strategy<Value = SimilarityFactors> {
    prop_oneof![
        (factor(), factor())
            .prop_map(|(l, r)| SimilarityFactors::dlr(l, r).expect("positive factors")),
        (factor(), factor(), factor(), factor()).prop_map(|(l, t, m, e)| {
            SimilarityFactors::user_defined(l, t, m)
                .expect("positive factors")
                .with_modulus_factor(e)
                .expect("positive factors")
        }),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn full_to_model_to_full_is_identity(f in any_factors(), value in -1e9f64..1e9) {
        for &q in Quantity::ALL {
            let back = f.scale(q, f.scale(q, value, Direction::ToModel), Direction::ToFull);
            prop_assert!((back - value).abs() <= CHAIN * value.abs(), "{q}: {value} → {back}");
        }
    }

    #[test]
    fn dlr_composition_is_the_product(l1 in factor(), r1 in factor(), l2 in factor(), r2 in factor()) {
        let a = SimilarityFactors::dlr(l1, r1).unwrap();
        let b = SimilarityFactors::dlr(l2, r2).unwrap();
        let product = SimilarityFactors::dlr(l1 * l2, r1 * r2).unwrap();
        let chained = a.then(&b);
        prop_assert_eq!(chained.strategy(), raildyn_scaling::Strategy::DlrJaschinski);
        for &q in Quantity::ALL {
            prop_assert!(rel(chained.factor(q), product.factor(q)) <= CHAIN, "{}", q);
            // Scaling twice in sequence equals scaling once by the product.
            let twice = b.scale(q, a.scale(q, 1.0, Direction::ToModel), Direction::ToModel);
            let once = product.scale(q, 1.0, Direction::ToModel);
            prop_assert!(rel(twice, once) <= CHAIN, "{}", q);
        }
    }

    #[test]
    fn derived_factors_obey_their_definitions(f in any_factors()) {
        let t = f.table();
        prop_assert!(rel(t.force, t.mass * t.acceleration) <= CHAIN);
        prop_assert!(rel(t.stiffness, t.force / t.length) <= CHAIN);
        prop_assert!(rel(t.damping, t.force / t.velocity) <= CHAIN);
        prop_assert!((t.frequency * t.time - 1.0).abs() <= CHAIN);
        prop_assert!(rel(t.inertia, t.mass * t.length * t.length) <= CHAIN);
        prop_assert!(rel(t.rotational_stiffness, t.stiffness * t.length * t.length) <= CHAIN);
        prop_assert!(rel(t.rotational_damping, t.damping * t.length * t.length) <= CHAIN);
        prop_assert!(rel(f.inverse().then(&f).factor(Quantity::Inertia), 1.0) <= CHAIN);
    }

    #[test]
    fn dimensionless_groups_are_invariant(
        f in any_factors(),
        m in 1.0f64..1e4, k in 1.0f64..1e8, d in 0.0f64..1e5, omega in 0.1f64..100.0,
    ) {
        let sm = f.scale(Quantity::Mass, m, Direction::ToModel);
        let sk = f.scale(Quantity::Stiffness, k, Direction::ToModel);
        let sd = f.scale(Quantity::Damping, d, Direction::ToModel);
        let sw = f.scale(Quantity::AngularVelocity, omega, Direction::ToModel);
        prop_assert!(rel(sw * (sm / sk).sqrt(), omega * (m / k).sqrt()) <= CHAIN);
        let zeta = d / (2.0 * (k * m).sqrt());
        let s_zeta = sd / (2.0 * (sk * sm).sqrt());
        prop_assert!((s_zeta - zeta).abs() <= CHAIN * zeta.max(1.0));
    }

    #[test]
    fn froude_number_is_invariant_for_dlr(l in factor(), r in factor(), v in 0.1f64..100.0, len in 0.1f64..10.0) {
        let f = SimilarityFactors::dlr(l, r).unwrap();
        let g = raildyn_scaling::STANDARD_GRAVITY;
        let sv = f.scale(Quantity::Velocity, v, Direction::ToModel);
        let sl = f.scale(Quantity::Length, len, Direction::ToModel);
        let sg = f.scale(Quantity::Acceleration, g, Direction::ToModel);
        prop_assert!(rel(sg, g) <= CHAIN, "gravity must not scale: {}", sg);
        prop_assert!(rel(sv * sv / (g * sl), v * v / (g * len)) <= CHAIN);
        prop_assert!((f.similarity().froude_factor - 1.0).abs() <= CHAIN);
    }

    #[test]
    fn perfect_density_is_exact_similarity(l in factor()) {
        let f = SimilarityFactors::dlr(l, 1.0 / l).unwrap();
        let d = f.similarity();
        prop_assert!((d.contact_ellipse_ratio - 1.0).abs() <= CHAIN);
        prop_assert!((d.creep_coefficient_ratio - 1.0).abs() <= CHAIN);
        prop_assert!(d.exact);
    }
}
