//! The wheel–rail contact's convergence and steadiness (issue 27): the Shimms wagon (and the
//! two-wagon train) through the freight paper's curve (R 601 m, 118.5 mm cant) on ideal track.
//!
//! * Convergence in the contact table's spacing: with every friction element sticking
//!   (`Model::set_friction_stick`: the curve's equilibrium is then unique — with Coulomb
//!   friction any state inside the friction band is one, and the run's path picks it), each
//!   wheel's mean Y and Q over the curve's body (250–450 m) at the default spacing 0.05 mm and
//!   halved three times (0.025, 0.0125, 0.00625 mm).
//! * Steadiness: with Coulomb friction at 90, 100 and 110 km/h, the standard deviation of each
//!   wheel's raw Q over the curve's body is at most 2 % of its static load Q0: no
//!   self-excited oscillation (the tables' former gap ramp between rows drove the leading
//!   bogie at 50–60 Hz with ±30 kN).
use raildyn::simulation::file::{VehicleOptions, parse};
use raildyn::simulation::geometry::{KNOT_SPACING, TrackGeometry};
use raildyn::simulation::model::TrackInput;
use raildyn::simulation::run::{RunOptions, Sample, simulate, static_equilibrium};
use raildyn::track::Layout;
use raildyn_tests::workspace_root;

/// Per assessed wheel (1L, 1R, 2L, …): mean Y [N], mean Q [N], standard deviation of Q [N],
/// and the static load Q0 [N].
struct Wheel {
    y: f64,
    q: f64,
    q_std: f64,
    q0: f64,
}

/// The wagon of `file` through the paper's curve on ideal track at `kmh`, the contact table's
/// spacing `spacing_mm` (None: the file's), every friction element sticking or not; its assessed
/// wheels' means over 250–450 m.
fn run(file: &str, spacing_mm: Option<f64>, kmh: f64, stick: bool) -> Vec<Wheel> {
    let root = workspace_root().join("fixtures");
    let text = std::fs::read_to_string(root.join("wagons").join(file)).expect("test input");
    let options = VehicleOptions {
        overrides: spacing_mm
            .map(|h| vec![("contact.table_mm[2]".to_owned(), h)])
            .unwrap_or_default(),
        ..VehicleOptions::default()
    };
    let mut v = parse(&text, file, &options).expect("test input");
    let statics = static_equilibrium(&mut v.model).expect("test input");
    v.model.set_friction_stick(stick);
    let layout =
        Layout::read_toml(&root.join("track/freight-curve-r601.toml")).expect("test input");
    let geometry = TrackGeometry::new(&layout, KNOT_SPACING).expect("test input");
    let speed = kmh / 3.6;
    let track = TrackInput {
        geometry: &geometry,
        irregularities: None,
        speed,
        fade_in: None,
    };
    let reach = v
        .model
        .bodies()
        .iter()
        .map(|b| b.position[0].abs())
        .fold(0.0, f64::max);
    let options = RunOptions {
        speed,
        step: 0.5e-3,
        sample_rate: 1000.0,
        range: (reach + 1.0, 450.0),
    };
    let wheels: Vec<(usize, usize)> = v.assessed.iter().flat_map(|&w| [(w, 0), (w, 1)]).collect();
    let mut samples: Vec<Vec<(f64, f64)>> = vec![Vec::new(); wheels.len()];
    simulate(&v.model, &track, &options, &statics.state, |x: &Sample| {
        if x.distance >= 250.0 {
            for (k, &(w, side)) in wheels.iter().enumerate() {
                let f = x.wheels[w][side];
                samples[k].push((f.y, f.q));
            }
        }
        Ok::<(), ()>(())
    })
    .expect("the run completes");
    wheels
        .iter()
        .zip(&samples)
        .map(|(&(w, side), s)| {
            #[allow(clippy::cast_precision_loss)]
            let n = s.len() as f64;
            let y = s.iter().map(|p| p.0).sum::<f64>() / n;
            let q = s.iter().map(|p| p.1).sum::<f64>() / n;
            let var = s.iter().map(|p| (p.1 - q).powi(2)).sum::<f64>() / n;
            Wheel {
                y,
                q,
                q_std: var.sqrt(),
                q0: statics.wheels[w][side].q,
            }
        })
        .collect()
}

fn label(k: usize) -> String {
    format!(
        "{}{}",
        k / 2 + 1,
        if k.is_multiple_of(2) { "L" } else { "R" }
    )
}

/// Each wheel's mean Y and Q at the default spacing and halved three times, Coulomb friction
/// (the model of every run): the first halving moves them by at most 0.8 kN (0.9 % of Q0), the
/// next two by at most 0.3 kN. Measured (leading outer wheel 1R, Y and Q): −28.30, −28.96,
/// −28.90, −29.05 kN and 104.07, 103.84, 103.89, 103.84 kN — 0.66 kN, then 0.05–0.15 kN, which
/// then stop falling: a floor of about 0.2 % of Q0 (where the primary suspension's friction
/// elements stick on the way into the curve moves with any change), so no clean order can be
/// read; the default spacing's error is below 1 % of Q0. Before the tables kept their zones'
/// real edges, the leading outer wheel's Y moved by 6 kN from 0.1 to 0.05 mm, and by 1 kN from
/// 0.05 to 0.025 mm.
#[test]
fn contact_table_spacing_converges() {
    let spacings = [0.05, 0.025, 0.0125, 0.00625];
    let runs: Vec<Vec<Wheel>> = spacings
        .iter()
        .map(|&h| run("shimms-y21.toml", Some(h), 100.0, false))
        .collect();
    for k in 0..runs[0].len() {
        let ys: Vec<f64> = runs.iter().map(|r| r[k].y / 1e3).collect();
        let qs: Vec<f64> = runs.iter().map(|r| r[k].q / 1e3).collect();
        eprintln!("{}: Y {ys:.3?} Q {qs:.3?} kN", label(k));
        for (values, what) in [(&ys, "Y"), (&qs, "Q")] {
            for (i, pair) in values.windows(2).enumerate() {
                let limit = if i == 0 { 0.8 } else { 0.3 };
                assert!(
                    (pair[1] - pair[0]).abs() <= limit,
                    "wheel {}: {what} moved by {:.3} kN from {} mm to {} mm (limit {limit} kN): {values:.3?}",
                    label(k),
                    pair[1] - pair[0],
                    spacings[i],
                    spacings[i + 1]
                );
            }
        }
    }
}

/// The standard deviation of every wheel's raw Q over the curve's body is at most 2 % of Q0 at
/// 90, 100 and 110 km/h, for the single wagon and the train's assessed wagon (measured: at most
/// 1.2 %, the bodies' 2.9 Hz bounce and roll excited by the transition dying away).
#[test]
fn forces_are_steady_on_ideal_track() {
    for file in ["shimms-y21.toml", "shimms-y21-pair.toml"] {
        for kmh in [90.0, 100.0, 110.0] {
            let wheels = run(file, None, kmh, false);
            for (k, w) in wheels.iter().enumerate() {
                let share = w.q_std / w.q0;
                assert!(
                    share <= 0.02,
                    "{file} at {kmh} km/h, wheel {}: std of Q {:.2} kN = {:.2} % of Q0 (mean Y {:.2} kN, Q {:.2} kN)",
                    label(k),
                    w.q_std / 1e3,
                    100.0 * share,
                    w.y / 1e3,
                    w.q / 1e3
                );
            }
        }
    }
}
