//! Closed forms the general model must reproduce exactly, whatever the assembler does inside.
//!
//! 1. A free wheelset (creep forces only) oscillates kinematically: at low speed its eigenvalue is
//!    λ ≈ ±i·V·κ with Klingel's wavenumber κ = √(λ/(r₀·l)), the inertia corrections being of
//!    order m·V²/f₂₂ relative.
//! 2. A rigid bogie — two wheelsets fixed in a frame at x = ±h, mass M, yaw inertia I, a yaw
//!    spring K to ground — has Wickens' closed-form critical speed. With p = 4f₂₂,
//!    q = 4(f₂₂h² + f₁₁l²), r = 4f₁₁λl/r₀ the equations of motion are
//!    ```text
//!    M ÿ + p ẏ/V − p ψ = 0
//!    I ψ̈ + q ψ̇/V + K ψ + r y = 0
//!    ```
//!    (the lateral creep forces 2f₂₂((ẏ ± hψ̇)/V − ψ) of the two wheelsets sum to p(ẏ/V − ψ); their
//!    moments ±h·2f₂₂(…) give the h² part of q; the longitudinal creep moments 2f₁₁l(lψ̇/V + λ(y ±
//!    hψ)/r₀) give the l² part of q and r.) Its characteristic polynomial is
//!    ```text
//!    M I s⁴ + (Mq + Ip)/V s³ + (MK + pq/V²) s² + pK/V s + pr = 0
//!    ```
//!    and the Hurwitz condition a₃a₂a₁ − a₃²a₀ − a₁²a₄ = 0 for the onset of instability gives
//!    ```text
//!    V_c² = K·p·q·(Mq + Ip) / [ (Mq + Ip)²·r − K²·M²·q ],     ω_c² = a₁/a₃ = p·K/(Mq + Ip)
//!    ```
//! 3. E = aᵀka is positive semi-definite, and the full vehicle's null space is exactly the two
//!    rigid-body motions the suspension cannot feel: lateral translation of everything, and a yaw
//!    of everything about the body centre (each point moving laterally by x·θ).

use raildyn_vehicle::model::{Coordinate, CreepWheelset, Element, LinearModel};
use raildyn_vehicle::{SearchOptions, Termination, critical, critical_speed, file, modes};

/// The eigen-based search refines to 1e-6 m/s; relative to speeds of tens of m/s.
const SEARCH: f64 = 1e-7;
/// Eigenvalues from the QR algorithm: backward stable, a few hundred ulps of ‖S‖ here.
const EIGEN: f64 = 1e-9;

fn rig_text() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fixtures/vehicles/iwnicki-roller-rig.toml"
    ))
    .expect("the rig fixture is readable")
}

#[test]
fn free_wheelset_oscillates_at_the_klingel_frequency() {
    let text = rig_text().replace(
        "configuration = \"roller-rig\"",
        "configuration = \"wheelset\"",
    );
    let p = file::parse(&text, &[]).expect("valid file");
    let m = p.model().expect("model").assemble();
    let kappa = (0.01_f64 / (0.1 * 0.143)).sqrt();
    for speed in [0.05, 0.2, 1.0] {
        let hunting = modes(&m, speed)
            .expect("eigen")
            .into_iter()
            .find(|mode| mode.omega() > 0.0)
            .expect("an oscillatory mode");
        let rel = (hunting.omega() / speed - kappa).abs() / kappa;
        // Inertia correction O(m·V²/f): 12.8·1²/7e4 ≈ 2e-4, squared-order effect on ω much less.
        assert!(
            rel < 1e-6,
            "V = {speed}: ω/V = {} vs κ = {kappa}",
            hunting.omega() / speed
        );
    }
}

struct RigidBogie {
    mass: f64,
    inertia: f64,
    yaw_spring: f64,
    h: f64,
    l: f64,
    r0: f64,
    conicity: f64,
    f11: f64,
    f22: f64,
}

impl RigidBogie {
    fn model(&self) -> LinearModel {
        let ws = |name: &str, a: f64| CreepWheelset {
            name: name.into(),
            lateral: vec![(0, 1.0), (1, a)],
            yaw: vec![(1, 1.0)],
            f11: self.f11,
            f22: self.f22,
            conicity: self.conicity,
            rolling_radius: self.r0,
            contact_semi_spacing: self.l,
        };
        LinearModel::new(
            vec![
                Coordinate {
                    name: "y".into(),
                    inertia: self.mass,
                },
                Coordinate {
                    name: "psi".into(),
                    inertia: self.inertia,
                },
            ],
            vec![Element {
                name: "yaw spring".into(),
                strain: vec![(1, 1.0)],
                stiffness: self.yaw_spring,
                damping: 0.0,
            }],
            vec![ws("leading", self.h), ws("trailing", -self.h)],
        )
        .expect("valid rigid bogie")
    }

    fn closed_form(&self) -> (f64, f64) {
        let p = 4.0 * self.f22;
        let q = 4.0 * (self.f22 * self.h * self.h + self.f11 * self.l * self.l);
        let r = 4.0 * self.f11 * self.conicity * self.l / self.r0;
        let (m, i, k) = (self.mass, self.inertia, self.yaw_spring);
        let mqip = m * q + i * p;
        let v2 = k * p * q * mqip / (mqip * mqip * r - k * k * m * m * q);
        (v2.sqrt(), (p * k / mqip).sqrt())
    }
}

#[test]
fn rigid_bogie_has_wickens_closed_form_critical_speed() {
    // The rig's bogie made rigid: M = 2m + m_b, I = 2(I_w + m h²) + I_zb; yaw springs chosen so
    // the critical speed falls inside the search range.
    for yaw_spring in [200.0, 1000.0, 5000.0] {
        let bogie = RigidBogie {
            mass: 2.0 * 12.8 + 20.9,
            inertia: 2.0 * (0.32 + 12.8 * 0.2 * 0.2) + 1.76,
            yaw_spring,
            h: 0.2,
            l: 0.143,
            r0: 0.1,
            conicity: 0.01,
            f11: 7.0e4,
            f22: 7.0e4,
        };
        let (vc, wc) = bogie.closed_form();
        let m = bogie.model().assemble();
        let found = critical_speed(
            &m,
            &SearchOptions {
                to: 4.0 * vc,
                ..SearchOptions::default()
            },
        )
        .expect("search runs");
        assert_eq!(found.termination, Termination::Converged);
        let v = found.speed.expect("a critical speed");
        assert!(
            (v - vc).abs() / vc < SEARCH,
            "K = {yaw_spring}: {v} vs {vc}"
        );
        let w = found.omega().expect("a mode");
        assert!(
            (w - wc).abs() / wc < 1e-6,
            "K = {yaw_spring}: ω {w} vs {wc}"
        );
        let newton = critical::boundary_newton(&m, v * 0.9).expect("newton runs");
        assert!(newton.converged);
        assert!((newton.speed - vc).abs() / vc < 1e-10);
    }
}

#[test]
fn stiffness_matrix_null_space_is_the_rigid_body_motions() {
    let text = rig_text().replace(
        "configuration = \"roller-rig\"",
        "configuration = \"full-vehicle\"",
    );
    // The printed k_yb = 144 N/m: with the rig's k_yb = 0 each bogie and the body would translate
    // laterally on their own, two more null vectors.
    let restore = [(
        "secondary".to_owned(),
        "lateral_stiffness".to_owned(),
        144.0,
    )];
    let p = file::parse(&text, &restore).expect("valid file");
    let model = p.model().expect("model");
    let e = model.stiffness_matrix();
    let n = model.dof();
    assert_eq!(n, 17);
    // E is symmetric: its spectrum by faer's self-adjoint (tridiagonal QR) solver, an
    // algorithm the model does not use elsewhere.
    let eigenvalues = e
        .self_adjoint_eigenvalues(faer::Side::Lower)
        .expect("the symmetric eigenproblem converges");
    let scale = eigenvalues.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let zeros = eigenvalues
        .iter()
        .filter(|x| x.abs() <= EIGEN * scale)
        .count();
    assert!(
        eigenvalues.iter().all(|x| *x >= -EIGEN * scale),
        "E is not PSD"
    );
    assert_eq!(zeros, 2, "eigenvalues of E: {eigenvalues:?}");
    let names: Vec<&str> = model
        .coordinates()
        .iter()
        .map(|c| c.name.as_str())
        .collect();
    let (c, h) = (1.6, 0.2);
    let lateral =
        faer::Col::<f64>::from_fn(n, |i| if names[i].starts_with('y') { 1.0 } else { 0.0 });
    let yaw = faer::Col::<f64>::from_fn(n, |i| match names[i] {
        "y1" => c + h,
        "y2" => c - h,
        "yb" => c,
        "y3" => -c + h,
        "y4" => -c - h,
        "yd" => -c,
        s if s.starts_with("psi") => 1.0,
        _ => 0.0,
    });
    for v in [lateral, yaw] {
        let r = &e * &v;
        assert!(r.norm_max() <= EIGEN * scale * v.norm_max(), "E·v = {r:?}");
    }
}

#[test]
fn scan_and_newton_agree_on_the_rig() {
    for constraint in ["pinned", "clamped"] {
        let text = rig_text().replace(
            "body_constraint = \"pinned\"",
            &format!("body_constraint = \"{constraint}\""),
        );
        let m = file::parse(&text, &[])
            .expect("file")
            .model()
            .expect("model")
            .assemble();
        let scan = critical_speed(&m, &SearchOptions::default()).expect("search");
        let v = scan.speed.expect("unstable in range");
        let newton = critical::boundary_newton(&m, 0.9 * v).expect("newton");
        assert!(newton.converged);
        assert!(
            (newton.speed - v).abs() < 2e-6,
            "{constraint}: {v} vs {}",
            newton.speed
        );
        assert!((newton.omega - scan.omega().expect("mode")).abs() < 1e-5);
    }
}

#[test]
fn tracked_branches_are_continuous() {
    let m = file::parse(&rig_text(), &[])
        .expect("file")
        .model()
        .expect("model")
        .assemble();
    let speeds = raildyn_vehicle::speed_range(1.0, 60.0, 0.25).expect("range");
    let locus = raildyn_vehicle::root_locus(&m, &speeds).expect("locus");
    assert_eq!(locus.branches(), 18);
    for j in 0..locus.branches() {
        let b = locus.branch(j);
        for w in b.windows(2) {
            let jump = (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1);
            let size = w[0].0.hypot(w[0].1).max(1.0);
            // A 0.25 m/s step moves an eigenvalue by a few per cent at most (the 1/V terms).
            assert!(
                jump / size < 0.25,
                "branch {j} jumps by {jump} at |λ| = {size}"
            );
        }
    }
}

#[test]
fn bad_files_name_the_key_and_value() {
    let text = rig_text();
    let neg = text.replace("mass = 12.8 ", "mass = -12.8 ");
    let err = file::parse(&neg, &[]).expect_err("negative mass");
    assert!(
        err.to_string().contains("wheelset.mass") && err.to_string().contains("-12.8"),
        "{err}"
    );
    let unknown = text.replace("f22 = 70000.0", "f22 = 70000.0\nf33 = 1.0");
    assert!(matches!(
        file::parse(&unknown, &[]),
        Err(raildyn_vehicle::VehicleError::UnknownKey { key, .. }) if key == "wheelset.f33"
    ));
    let cfg = text.replace("\"roller-rig\"", "\"tram\"");
    assert!(matches!(
        file::parse(&cfg, &[]),
        Err(raildyn_vehicle::VehicleError::UnknownChoice {
            key: "configuration",
            ..
        })
    ));
    let nan = file::parse(
        &text,
        &[("primary".into(), "yaw_stiffness".into(), f64::NAN)],
    );
    assert!(matches!(
        nan,
        Err(raildyn_vehicle::VehicleError::InvalidParameter { key, .. }) if key == "primary.yaw_stiffness"
    ));
    let neg_k = file::parse(&text, &[("secondary".into(), "yaw_damping".into(), -1.0)]);
    assert!(neg_k.is_err());
    let zero_f = file::parse(&text, &[("wheelset".into(), "f11".into(), 0.0)]);
    assert!(zero_f.is_err());
    assert!(matches!(
        raildyn_vehicle::speed_range(0.0, 10.0, 1.0),
        Err(raildyn_vehicle::VehicleError::InvalidSpeedRange { .. })
    ));
}
