//! The Shimms coil wagon on Y21-Cse bogies (freight derailment paper, Appendix A):
//! `fixtures/wagons/shimms-y21.toml` and the two-wagon train `shimms-y21-pair.toml`.
//!
//! Static checks of the fixtures: mass, static wheel loads and their symmetry, the elements'
//! static forces (which check the fixture's sign conventions), the warp of a Lenoir-link
//! failure (research note §1.5) and the roll of a cargo offset. The figures are printed
//! (`--nocapture`) for the closing note.
//!
//! All with the crate's [`static_equilibrium`] (longitudinal displacements solved: a pusher's
//! preload is balanced by the primary shear springs, see `static_element_forces_match_appendix_a`).

use raildyn_simulation::file::{Vehicle, VehicleOptions, read};
use raildyn_simulation::model::{DOF, GRAVITY};
use raildyn_simulation::run::static_equilibrium;
use std::path::PathBuf;

/// Research note §0: body 14 100, 2 coils 23 880, 2 × (frame 1 900 and 2 side-bearer bodies 10)
/// and 4 wheelsets 1 440 kg. The fixture merges the side-bearer bodies into their frames
/// (`rigid_to`): they stop being degrees of freedom but keep their mass, so the total stays
/// 71 460 kg (dropping them would give 71 420 kg and Q0 0.06 % lower).
const MASS: f64 = 71_460.0;
/// Q0 of the research note (g = 9.81 m/s²) [N].
const Q0: f64 = 87_630.0;
/// Wheel names in the order of the static wheel loads (leading wheelset first; left, right).
const WHEELS: [&str; 8] = ["1L", "1R", "2L", "2R", "3L", "3R", "4L", "4R"];

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/wagons")
        .join(name)
}

/// A static solution: wheel loads per wheelset (left, right) [N], body displacements, element
/// forces.
struct Solution {
    q: Vec<[f64; 2]>,
    positions: Vec<f64>,
    signals: Vec<f64>,
    iterations: usize,
}

impl Solution {
    /// Q [N] in the order of `WHEELS` for wheelsets `first..first + 4`.
    fn wheels(&self, first: usize) -> [f64; 8] {
        std::array::from_fn(|k| self.q[first + k / 2][k % 2])
    }

    fn total(&self) -> f64 {
        self.q.iter().flatten().sum()
    }

    /// The static force of element `name` [N].
    fn signal(&self, v: &Vehicle, name: &str) -> f64 {
        let k = v
            .model
            .elements()
            .iter()
            .position(|e| e.name == name)
            .unwrap_or_else(|| panic!("no element {name}"));
        self.signals[k]
    }
}

type Solver = fn(&mut Vehicle) -> Result<Solution, String>;

/// The crate's static equilibrium.
fn crate_statics(v: &mut Vehicle) -> Result<Solution, String> {
    let s = static_equilibrium(&mut v.model).map_err(|e| e.to_string())?;
    let nb = v.model.bodies().len();
    Ok(Solution {
        q: s.wheels.iter().map(|[l, r]| [l.q, r.q]).collect(),
        positions: s.state[..DOF * nb].to_vec(),
        signals: v.model.static_signals().to_vec(),
        iterations: s.iterations,
    })
}

fn load(name: &str, options: &VehicleOptions, solver: Solver) -> (Vehicle, Solution) {
    let mut v = read(&fixture(name), options).unwrap_or_else(|e| panic!("{name}: {e}"));
    let s = solver(&mut v).unwrap_or_else(|e| panic!("{name} {options:?}: {e}"));
    (v, s)
}

#[test]
fn mass_is_that_of_appendix_a() {
    let v = read(&fixture("shimms-y21.toml"), &VehicleOptions::default()).unwrap();
    let m = v.model.total_mass();
    assert!((m / MASS - 1.0).abs() < 1e-6, "{m}");
    // 7 bodies: body (+ coils), 2 frames (+ side-bearer caps), 4 wheelsets; 117 elements.
    assert_eq!(v.model.bodies().len(), 7);
    assert_eq!(v.model.wheelsets.len(), 4);
    assert_eq!(v.model.elements().len(), 117);
    // The merged body: 61 860 kg at h 2.043 m (research note §0).
    let body = &v.model.bodies()[0];
    assert!(
        (body.mass - 61_860.0).abs() < 1e-9 && (body.position[2] - 2.0428).abs() < 1e-3,
        "{body:?}"
    );
}

#[test]
fn static_wheel_loads_are_an_eighth_of_the_weight_and_symmetric() {
    let (v, s) = load("shimms-y21.toml", &VehicleOptions::default(), crate_statics);
    let weight = v.model.total_mass() * GRAVITY;
    let total = s.total();
    let q = s.wheels(0);
    eprintln!(
        "statics: {} iterations; ΣQ {total:.3} N vs M·g {weight:.3} N",
        s.iterations
    );
    for (name, q) in WHEELS.iter().zip(q) {
        eprintln!(
            "  Q{name} = {:.3} kN ({:+.4} % of Q0 {:.2} kN)",
            q / 1e3,
            100.0 * (q / Q0 - 1.0),
            Q0 / 1e3
        );
    }
    assert!((total - weight).abs() < 0.1, "ΣQ {total} vs {weight}");
    for (name, q) in WHEELS.iter().zip(q) {
        assert!((q / Q0 - 1.0).abs() < 0.01, "Q{name} {q} vs Q0 {Q0}");
        assert!(
            (q / (weight / 8.0) - 1.0).abs() < 1e-4,
            "Q{name} {q} vs M·g/8 {}",
            weight / 8.0
        );
    }
    // Left/right (k, k + 1) and front/rear (wheelset 1 ↔ 4, 2 ↔ 3) symmetry.
    for w in 0..4 {
        assert!(
            (q[2 * w] - q[2 * w + 1]).abs() < 0.5,
            "wheelset {}: {} {}",
            w + 1,
            q[2 * w],
            q[2 * w + 1]
        );
    }
    for (a, b) in [(0, 6), (1, 7), (2, 4), (3, 5)] {
        assert!(
            (q[a] - q[b]).abs() < 0.5,
            "Q{} {} vs Q{} {}",
            WHEELS[a],
            q[a],
            WHEELS[b],
            q[b]
        );
    }
}

/// The elements' static forces are those Appendix A and the research note give (this checks
/// the fixture's signs: shear springs in compression, the pusher closed, side bearers and pivot
/// carrying the body, laden springs engaged).
#[test]
fn static_element_forces_match_appendix_a() {
    let (v, s) = load("shimms-y21.toml", &VehicleOptions::default(), crate_statics);
    let f = |name: &str| s.signal(&v, name);
    for name in [
        "tare 1L end",
        "laden 1L end",
        "tare 4R centre",
        "pusher 1L",
        "pusher 4R",
        "side bearer 1L",
        "side bearer 2R",
        "pivot 1",
        "pivot 2",
    ] {
        eprintln!("  {name}: {:.3} kN", f(name) / 1e3);
    }
    // Primary springs: within 1 % of their installed preloads 24.99 kN and 15.49 kN (the frame
    // rises 0.1 mm: the springs carry 80.96 kN against 80.56 kN of sprung weight per axlebox).
    for w in WHEELS {
        for stack in ["end", "centre"] {
            let (tare, laden) = (
                f(&format!("tare {w} {stack}")),
                f(&format!("laden {w} {stack}")),
            );
            assert!(
                (tare / 24_990.0 - 1.0).abs() < 0.01,
                "tare {w} {stack} {tare}"
            );
            assert!(
                (laden / 15_488.0 - 1.0).abs() < 0.02,
                "laden {w} {stack} {laden}"
            );
        }
        // The lateral stops are open.
        assert!(f(&format!("lateral stop {w}")).abs() < 1e-6, "{w}");
        // The pusher carries the Lenoir link's horizontal component tan 21° × the tare spring
        // on the link ([P] §2.2 eq. 1; A.4 prints 9.6 kN): it does not relax as the axlebox
        // moves. Over the guide's 4 mm clearance the primary shear springs take
        // 4 × 1 024 kN/m × 4 mm = 16.4 kN of a wheelset's 2 × 9.6 kN, so the guides close and
        // carry the rest, about 1.4 kN each.
        let (pusher, tare) = (f(&format!("pusher {w}")), f(&format!("tare {w} end")));
        assert!(
            (pusher - 21f64.to_radians().tan() * tare).abs() < 1e-6 * tare
                && (pusher / 9.6e3 - 1.0).abs() < 0.01,
            "pusher {w} {pusher} vs tan 21° × {tare}"
        );
        let guide = f(&format!("guide {w}"));
        assert!(guide > 1.0e3 && guide < 1.8e3, "guide {w} {guide}");
    }
    let (_, solved) = load("shimms-y21.toml", &VehicleOptions::default(), crate_statics);
    // Every pusher pushes its axlebox towards its bogie's centre (x = ±3.5 m): the sign of each
    // pusher's clearance side.
    let x = |name: &str| {
        let b = v
            .model
            .bodies()
            .iter()
            .position(|b| b.name == name)
            .unwrap();
        solved.positions[DOF * b]
    };
    for (ws, frame, towards) in [
        ("wheelset-1", "frame-1", -1.0),
        ("wheelset-2", "frame-1", 1.0),
        ("wheelset-3", "frame-2", -1.0),
        ("wheelset-4", "frame-2", 1.0),
    ] {
        let dx = x(ws) - x(frame);
        eprintln!("  {ws} x relative to {frame}: {:+.4} mm", dx * 1e3);
        // Past the guide's 4 mm clearance, by the guide's 1.4 kN over 60 000 kN/m.
        assert!(dx * towards > 4.0e-3 && dx * towards < 4.1e-3, "{ws}: {dx}");
    }
    // Secondary: the sprung weight per bogie (61 860 kg × g / 2 = 303.4 kN) on two side bearers
    // at their 16 kN preload and the pivot at 271.4 kN.
    for b in [1, 2] {
        let (sl, sr, p) = (
            f(&format!("side bearer {b}L")),
            f(&format!("side bearer {b}R")),
            f(&format!("pivot {b}")),
        );
        assert!(
            (sl / 16e3 - 1.0).abs() < 0.05 && (sl - sr).abs() < 1.0,
            "side bearers {b}: {sl} {sr}"
        );
        assert!((p / 271.4e3 - 1.0).abs() < 0.01, "pivot {b}: {p}");
        assert!(
            (sl + sr + p - 61_860.0 * GRAVITY / 2.0).abs() < 1.0,
            "bogie {b}: {}",
            sl + sr + p
        );
    }
}

/// A Lenoir-link failure at W4R removes that axlebox's tare spring on the link (24.99 kN) and
/// its friction elements; the rear bogie's frame cannot absorb the lost corner force in heave,
/// roll or pitch, only in warp: W4R and its diagonal W3L unload, W4L and W3R load (research note
/// §1.5, [P] Fig. 13). ΣQ is unchanged.
fn check_lenoir_failure_w4r(solver: Solver) {
    let (_, intact) = load("shimms-y21.toml", &VehicleOptions::default(), solver);
    let options = VehicleOptions {
        lenoir_failure: Some("W4R".into()),
        ..VehicleOptions::default()
    };
    let (v, failed) = load("shimms-y21.toml", &options, solver);
    let mut removed = v.removed.clone();
    removed.sort();
    assert_eq!(
        removed,
        [
            "friction 4R guide y",
            "friction 4R guide z",
            "friction 4R pusher y",
            "friction 4R pusher z",
            "pusher 4R",
            "tare 4R end"
        ]
    );
    let (q0, q1) = (intact.wheels(0), failed.wheels(0));
    let dq: [f64; 8] = std::array::from_fn(|k| q1[k] - q0[k]);
    eprintln!(
        "Lenoir failure W4R ({} iterations), body roll {:+.3} mrad, frame-2 roll {:+.3} mrad:",
        failed.iterations,
        failed.positions[3] * 1e3,
        failed.positions[DOF * 2 + 3] * 1e3
    );
    for k in 0..8 {
        eprintln!(
            "  W{}: Q {:.3} kN, ΔQ {:+.3} kN ({:+.2} % Q0)",
            WHEELS[k],
            q1[k] / 1e3,
            dq[k] / 1e3,
            100.0 * dq[k] / Q0
        );
    }
    let closed_form = 2.0 * (24_990.0 / 4.0) * 1.085 / 1.735;
    eprintln!(
        "  closed form of the research note §1.5, 2·(F_t/4)·y_s/(2b0): {:.3} kN",
        closed_form / 1e3
    );
    assert!(
        (failed.total() - intact.total()).abs() < 0.1,
        "ΣQ {} vs {}",
        failed.total(),
        intact.total()
    );
    // Rear bogie: [3L, 3R, 4L, 4R] = indices 4..8.
    assert!(dq[7] < 0.0, "W4R (failed) must unload: {}", dq[7]);
    assert!(dq[4] < 0.0, "W3L (diagonal) must unload: {}", dq[4]);
    assert!(dq[6] > 0.0, "W4L must load: {}", dq[6]);
    assert!(dq[5] > 0.0, "W3R must load: {}", dq[5]);
}

/// A cargo offset of +0.08 m (raildyn's y: to the LEFT; [P]'s t1 = −0.08 m) rolls the body to
/// the left: the left wheels load, the right ones unload, ΣQ unchanged.
fn check_cargo_offset(solver: Solver, solid_travel_mm: Option<f64>) {
    let overrides: Vec<(String, f64)> = match solid_travel_mm {
        Some(t) => ["1L", "1R", "2L", "2R"]
            .iter()
            .map(|b| (format!("element.side bearer {b}.solid_travel_mm"), t))
            .collect(),
        None => Vec::new(),
    };
    let (_, centred) = load(
        "shimms-y21.toml",
        &VehicleOptions {
            overrides: overrides.clone(),
            ..VehicleOptions::default()
        },
        solver,
    );
    let options = VehicleOptions {
        cargo_offset: 0.08,
        overrides,
        ..VehicleOptions::default()
    };
    let (v, offset) = load("shimms-y21.toml", &options, solver);
    let (q0, q1) = (centred.wheels(0), offset.wheels(0));
    let dq: [f64; 8] = std::array::from_fn(|k| q1[k] - q0[k]);
    eprintln!(
        "cargo offset +0.08 m (left), side bearers solid after {} mm ({} iterations): body roll {:+.2} mrad, frame-1 roll {:+.2} mrad",
        solid_travel_mm.unwrap_or(11.93),
        offset.iterations,
        offset.positions[3] * 1e3,
        offset.positions[DOF + 3] * 1e3
    );
    for k in 0..8 {
        eprintln!(
            "  W{}: Q {:.3} kN, ΔQ {:+.3} kN ({:+.2} % Q0)",
            WHEELS[k],
            q1[k] / 1e3,
            dq[k] / 1e3,
            100.0 * dq[k] / Q0
        );
    }
    for name in [
        "side bearer 1L",
        "side bearer 1R",
        "side bearer 2L",
        "side bearer 2R",
        "pivot 1",
        "pivot 2",
    ] {
        eprintln!("  {name}: {:.3} kN", offset.signal(&v, name) / 1e3);
    }
    assert!(
        (offset.total() - centred.total()).abs() < 0.1,
        "ΣQ {} vs {}",
        offset.total(),
        centred.total()
    );
    for w in 0..4 {
        assert!(
            dq[2 * w] > 0.0,
            "W{} must load: {}",
            WHEELS[2 * w],
            dq[2 * w]
        );
        assert!(
            dq[2 * w + 1] < 0.0,
            "W{} must unload: {}",
            WHEELS[2 * w + 1],
            dq[2 * w + 1]
        );
    }
}

#[test]
fn lenoir_failure_w4r_warps_the_rear_bogie() {
    check_lenoir_failure_w4r(crate_statics);
}

#[test]
fn cargo_offset_loads_the_left_wheels() {
    check_cargo_offset(crate_statics, None);
}

/// The other reading of the side bearers' "+40 mm" (40 mm beyond the static position).
#[test]
fn cargo_offset_loads_the_left_wheels_40_mm_side_bearer_travel() {
    check_cargo_offset(crate_statics, Some(40.0));
}

/// The two-wagon train: twice the mass; the assessed (trailing) wagon's wheelsets are the last
/// four, named as in the single wagon and listed as assessed; its static loads equal the single
/// wagon's; a failure and a cargo offset change only the assessed wagon.
#[test]
fn pair_has_the_assessed_wagon_trailing() {
    let (v, s) = load(
        "shimms-y21-pair.toml",
        &VehicleOptions::default(),
        crate_statics,
    );
    assert!(
        (v.model.total_mass() / (2.0 * MASS) - 1.0).abs() < 1e-6,
        "{}",
        v.model.total_mass()
    );
    let names: Vec<&str> = v
        .model
        .wheelsets
        .iter()
        .map(|&b| v.model.bodies()[b].name.as_str())
        .collect();
    assert_eq!(
        names,
        [
            "lead-wheelset-1",
            "lead-wheelset-2",
            "lead-wheelset-3",
            "lead-wheelset-4",
            "wheelset-1",
            "wheelset-2",
            "wheelset-3",
            "wheelset-4"
        ]
    );
    assert_eq!(v.assessed, [4, 5, 6, 7]);
    let weight = v.model.total_mass() * GRAVITY;
    assert!(
        (s.total() - weight).abs() < 0.2,
        "ΣQ {} vs {weight}",
        s.total()
    );
    let (_, single) = load("shimms-y21.toml", &VehicleOptions::default(), crate_statics);
    let (lead, trail, alone) = (s.wheels(0), s.wheels(4), single.wheels(0));
    for k in 0..8 {
        assert!(
            (lead[k] - alone[k]).abs() < 1.0 && (trail[k] - alone[k]).abs() < 1.0,
            "W{}: {} {} {}",
            WHEELS[k],
            lead[k],
            trail[k],
            alone[k]
        );
    }
    let options = VehicleOptions {
        lenoir_failure: Some("W4R".into()),
        cargo_offset: 0.08,
        ..VehicleOptions::default()
    };
    let (v2, s2) = load("shimms-y21-pair.toml", &options, crate_statics);
    assert_eq!(v2.removed.len(), 6);
    assert!(
        v2.removed.iter().all(|n| !n.starts_with("lead")),
        "{:?}",
        v2.removed
    );
    let (lead2, trail2) = (s2.wheels(0), s2.wheels(4));
    eprintln!("pair, W4R failed and cargo +0.08 m (trailing wagon): ΔQ leading / trailing [kN]");
    for k in 0..8 {
        eprintln!(
            "  W{}: {:+.3} / {:+.3}",
            WHEELS[k],
            (lead2[k] - lead[k]) / 1e3,
            (trail2[k] - trail[k]) / 1e3
        );
        // The buffers and the coupling act along x (their heads' friction is left out of the
        // statics): the leading wagon notices only the pitch moment of their longitudinal
        // forces (0.54 m below the bodies' centres of gravity).
        assert!(
            (lead2[k] - lead[k]).abs() < 1e-3 * Q0,
            "lead W{}: {} vs {}",
            WHEELS[k],
            lead2[k],
            lead[k]
        );
    }
    // Both the offset and the failure unload W4R.
    assert!(trail2[7] < trail[7], "trailing W4R must unload");
    assert!(
        (s2.total() - s.total()).abs() < 0.2,
        "ΣQ {} vs {}",
        s2.total(),
        s.total()
    );
}

/// The buffers and the screw coupling of the two-wagon train: at rest each buffer carries half
/// the coupling's pretension (5 kN each, 10 kN in the coupling: no net force between the
/// wagons); a yaw ψ of the trailing body moves its buffer heads by ∓0.875·ψ along x, so the
/// left buffer unloads and the right one loads by k·0.875·ψ (k = 1 000 kN/m) while the coupling
/// on the centre line keeps its force: the couple that resists the bodies' relative yaw.
/// Tolerance 1 mN (1e-7 of the coupling's force): the stops' ramps are exact beyond their
/// 0.1 mm smoothing band and the attachments' motion is linear in the small rotation, so only
/// rounding and the static solution's residual remain.
#[test]
fn pair_buffers_resist_relative_yaw() {
    use raildyn_simulation::geometry::{KNOT_SPACING, TrackGeometry};
    use raildyn_simulation::model::TrackInput;
    use raildyn_track::{Element as TrackElement, Layout};
    let (v, s) = load(
        "shimms-y21-pair.toml",
        &VehicleOptions::default(),
        crate_statics,
    );
    for (name, expected) in [
        ("buffer L", 5e3),
        ("buffer R", 5e3),
        ("screw coupling", 10e3),
    ] {
        let f = s.signal(&v, name);
        assert!((f - expected).abs() < 1e-3, "{name}: {f} N");
    }
    let model = &v.model;
    let layout = Layout::new(
        "straight",
        1.668,
        1.735,
        &[TrackElement::Tangent { length: 60.0 }],
    )
    .expect("layout");
    let geometry = TrackGeometry::new(&layout, KNOT_SPACING).expect("geometry");
    let track = TrackInput {
        geometry: &geometry,
        irregularities: None,
        speed: 0.0,
        fade_in: None,
    };
    let body = model
        .bodies()
        .iter()
        .position(|b| b.name == "body")
        .expect("trailing body");
    let psi = 1e-3;
    let mut state = vec![0.0; model.state_len()];
    let nb = model.bodies().len();
    state[..DOF * nb].copy_from_slice(&s.positions);
    state[DOF * body + 5] += psi;
    let mut ws = model.workspace();
    model
        .forces(&track, 30.0, &state, true, &mut ws)
        .expect("forces");
    let signal = |name: &str| {
        let k = model
            .elements()
            .iter()
            .position(|e| e.name == name)
            .expect("element");
        model.signals(&ws)[k]
    };
    let change = 1e6 * 0.875 * psi;
    for (name, expected) in [
        ("buffer L", 5e3 - change),
        ("buffer R", 5e3 + change),
        ("screw coupling", 10e3),
    ] {
        let f = signal(name);
        eprintln!("yaw {psi} rad: {name} {f:.3} N (expected {expected:.3})");
        assert!((f - expected).abs() < 1e-3, "{name}: {f} N vs {expected}");
    }
}
