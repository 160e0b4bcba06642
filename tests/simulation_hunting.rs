//! The simulator's time-domain critical speed against the critical speed of its own
//! linearisation, on a vehicle whose suspension and contact are linear: the Manchester coach
//! (spring–dampers and rotational springs; its lateral bumpstops 25 mm away are never reached)
//! on a cone (λ = 0.1: Δr = 2λy within the flangeway) with Kalker's linear creep. For such a
//! vehicle the motion after a small kick grows or decays at the least stable eigenvalue's rate,
//! so the lowest speed at which it does not decay is the linear critical speed: the two must
//! agree to the bisection tolerance (with the time-domain rule's 2 %-per-quarter allowance set
//! to 0, and runs of 2.5 km so that the other modes' transients have died). Both start from
//! the running equilibrium (`hunting::running_equilibrium`); linearising about the static state
//! instead puts the critical speed at 86.2 m/s, since the wheels of a static state creep
//! longitudinally at speed until their spins settle.

use raildyn::simulation::file::{VehicleOptions, parse};
use raildyn::simulation::geometry::{KNOT_SPACING, TrackGeometry};
use raildyn::simulation::hunting::{HuntingOptions, HuntingTrack, linear_critical_speed, search};
use raildyn::simulation::run::static_equilibrium;
use raildyn::track::{Element, Layout};
use raildyn_tests::workspace_root;

/// The time-domain bisection's tolerance [m/s].
const TOLERANCE: f64 = 0.1;
/// The linearisation's bisection tolerance [m/s].
const LINEAR_TOLERANCE: f64 = 0.01;

#[test]
fn time_domain_critical_speed_of_a_linear_vehicle_is_its_linearisations() {
    let text =
        std::fs::read_to_string(workspace_root().join("fixtures/wagons/manchester-vehicle1.toml"))
            .expect("fixture")
            .replace("wheel = \"s1002\"", "wheel = \"cone:0.1\"")
            .replace(
                "creep_law = \"shen-hedrick-elkins\"",
                "creep_law = \"kalker-linear\"",
            );
    let mut v = parse(&text, "manchester (cone)", &VehicleOptions::default()).expect("valid");
    let statics = static_equilibrium(&mut v.model).expect("statics");
    let layout = Layout::new(
        "tangent",
        1.435,
        1.5,
        &[Element::Tangent { length: 3000.0 }],
    )
    .expect("layout");
    let geometry = TrackGeometry::new(&layout, KNOT_SPACING).expect("geometry");
    let speeds: Vec<f64> = (7..=12).map(|k| 10.0 * f64::from(k)).collect();
    let (linear, omega) = linear_critical_speed(
        &v.model,
        &geometry,
        100.0,
        &statics.state,
        &speeds,
        LINEAR_TOLERANCE,
    )
    .expect("linearisation")
    .expect("a linear critical speed in 70–120 m/s");
    // Measured: 89.502 m/s, 3.69 Hz (89.443 m/s before issue 27's contact tables).
    let options = HuntingOptions {
        length: 2500.0,
        kick: 1e-4,
        floor: 1e-7,
        decay: 0.0,
        tolerance: TOLERANCE,
        ..HuntingOptions::default()
    };
    let track = HuntingTrack {
        geometry: &geometry,
        irregularities: None,
        start: 100.0,
    };
    let found = search(&v.model, &track, &statics.state, &speeds, &options).expect("search");
    let (lo, hi) = found.bracket.expect("a bracket");
    // Measured: (89.531, 89.609) m/s, the linearisation 0.029 m/s below it ((89.453, 89.531)
    // and 0.010 m/s before issue 27's contact tables): the two agree within the time domain's
    // bisection tolerance, which is what the two methods' tolerances allow.
    assert!(
        lo - TOLERANCE <= linear && linear <= hi + LINEAR_TOLERANCE,
        "linearisation {linear} m/s outside the time domain's bracket ({lo}, {hi})"
    );
    assert!(hi - lo <= TOLERANCE);
    // The sustained run at the bracket's top oscillates at the linearisation's frequency.
    let top = found
        .runs
        .iter()
        .chain(&found.bisection)
        .find(|r| (r.speed - hi).abs() < 1e-12)
        .expect("the run at the top");
    let f = top.wheelsets[0].frequency;
    let f_linear = omega / std::f64::consts::TAU;
    assert!(
        (f - f_linear).abs() < 5e-3 * f_linear,
        "{f} Hz vs {f_linear} Hz"
    );
}
