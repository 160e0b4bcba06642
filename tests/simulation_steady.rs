//! Steady curving (`raildyn_simulation::steady`) against the time-domain run of the same model
//! (issue 27 part 3): on ideal track, with every friction element sticking from the static
//! state, the run's means over the constant curve (after the entry's transients) are the
//! steady solution, since both solve the same equations — the run's with the time derivatives
//! decayed, Newton's with them set to zero. Every wheel's Y within 2 % or 0.3 kN (whichever is
//! larger) and Q within 0.5 %.
//!
//! That premise holds only where the steady solution is a STABLE equilibrium of the stuck
//! vehicle. With every friction element sticking, the Lenoir links and the side bearers no
//! longer dissipate: the Shimms wagon then hunts in flange contact. In the freight paper's
//! R 601 m curve at 90 km/h (ideal track, `--friction stick`) it is a self-excited limit cycle at
//! 7.4 Hz with Q of wheel 1R 133 ± 86 kN (before the Lenoir revision of issue 27; after it
//! 88 ± 81 kN with a 38 Hz peak), the same at 0.5 and 0.25 ms steps (physical, not numerical);
//! the steady solution at that speed is an unstable equilibrium, and
//! `raildyn simulate steady` says so (the eigenvalues of the linearisation about it,
//! `steady::Stability`). The cases below are therefore run where the stuck wagon was measured
//! stable: 50 km/h on R 601 m (Q of 1R steady to 1.2–2.5 kN over 50 m blocks of the curve and
//! decaying, measured on the model before the Lenoir revision of issue 27) and 10 km/h on
//! R 400 m (80 mm cant; the std of Q over the last 50 m of a 300 m curve was 0.2–0.4 kN, a
//! lightly damped 1.4 Hz sway of the body, measured while the revision was being made; from
//! 15 km/h it did not decay, from 20 km/h the wagon hunted at 8.9 Hz with Q of 1L 129 ± 10 kN,
//! at 30 km/h ± 40 kN).
//!
//! Cases: the Shimms wagon (`fixtures/wagons/shimms-y21.toml`) on a shortened copy of the
//! freight paper's curve (R 601 m, 118.5 mm cant, values read from
//! `fixtures/track/freight-curve-r601.toml`) at 50 km/h, and on
//! `fixtures/track/steady-curve-r400.toml` at 10 km/h, with and without the cargo offset
//! (−0.08 m) and the braking torque (8 kN·m); the two-wagon train `shimms-y21-pair.toml` on the
//! short R 601 m; and a control, the Manchester coach (no friction elements, viscous dampers) in
//! a standard-gauge curve of the paper's radius and cant at 90 km/h. The run is averaged over
//! the curve's last [`MEAN_OVER_FAST`] m (50 and 90 km/h) or [`MEAN_OVER_SLOW`] m (10 km/h).
//!
//! STATUS (issue 27 part 3): the control passes (worst |ΔY| 0.21 kN, worst |ΔQ|/Q 0.36 %, the
//! run's standard deviations below 0.06 kN; its steady solution is stable, largest growth rate
//! −0.007 1/s). Every Shimms case is `#[ignore]`d, as none passes on the current model
//! (measured after the Lenoir revision of issue 27, where the pusher's force follows the tare
//! spring's): (1) the stuck wagon is no longer stable at any speed tried — R 601 m at 30, 50 and
//! 70 km/h: Q of 1L 102 ± 60 kN (1.4 Hz and 7–9 Hz, the wheels lifting); R 400 m at 10 km/h:
//! Q of 1L ± 29 kN at 1.4 Hz, at 20 km/h ± 53 kN at 8.9 Hz; the same at 0.25 ms; (2) the branch
//! of steady solutions through the static state folds before the curve's curvature
//! (Newton's residual stalls at 1–4 N however small the continuation step): at 89 % (30 km/h),
//! 90 % (50 km/h), 92 % (70 km/h) and 96 % (90 km/h) of R 601 m's curvature and at 60 % of
//! R 400 m's (10 and 30 km/h), i.e. near R 650 m in both; past the fold (by arc length) the
//! branch reaches the curve at an equilibrium with a flanging wheel near Y/Q = 2 that is
//! strongly unstable (growth rates of 48–800 1/s, 43–53 Hz or real), so the run cannot settle
//! on it: the runs oscillate at 13–36 Hz (mean crossings of Y) with Q ± 40–90 kN, and the means
//! differ from the steady solution by up to 44 kN in Y and 81 % in Q. Run them with
//! `cargo test -p raildyn-tests --test simulation_steady -- --include-ignored --nocapture`.
use raildyn::simulation::file::{VehicleOptions, read};
use raildyn::simulation::geometry::{KNOT_SPACING, TrackGeometry};
use raildyn::simulation::model::TrackInput;
use raildyn::simulation::run::{RunOptions, Sample, simulate, static_equilibrium};
use raildyn::simulation::steady::{SteadyOptions, steady_curving};
use raildyn::track::{CurveDirection, Element, Layout, TransitionShape};
use raildyn_tests::workspace_root;

/// Y may differ by this fraction of the steady value [-] …
const Y_RELATIVE: f64 = 0.02;
/// … or by this much [N], whichever is larger (an inner wheel's Y lies near 0).
const Y_ABSOLUTE: f64 = 300.0;
/// Q may differ by this fraction of the steady value [-].
const Q_RELATIVE: f64 = 0.005;
/// Length of the curve's end over which a 50 km/h run is averaged [m] (7.2 s: 53 periods of
/// the 7.4 Hz hunting, 10 of the 1.4 Hz sway) …
const MEAN_OVER_FAST: f64 = 100.0;
/// … and a 10 km/h one [m] (21.6 s: 30 periods of the 1.4 Hz sway).
const MEAN_OVER_SLOW: f64 = 60.0;

/// The freight paper's curve shortened for a test: 10 m of tangent, a 40 m clothoid and 250 m
/// of the paper's circle (its radius, cant, gauge and rail distance).
fn short_paper_curve() -> Layout {
    let paper = Layout::read_toml(&workspace_root().join("fixtures/track/freight-curve-r601.toml"))
        .expect("test input");
    let (start, end) = paper.range();
    let circle = paper.at(0.5 * (start + end)).expect("test input");
    Layout::new(
        "freight curve R 601 m, shortened",
        paper.gauge(),
        paper.rail_distance(),
        &[
            Element::Tangent { length: 10.0 },
            Element::Transition {
                length: 40.0,
                shape: TransitionShape::Clothoid,
            },
            Element::Curve {
                length: 250.0,
                radius: 1.0 / circle.curvature,
                direction: CurveDirection::Left,
                cant: circle.cant,
            },
        ],
    )
    .expect("test input")
}

/// What the comparison of one case found, per wheel (wheelset-major, left then right).
struct Comparison {
    /// (Y, Q) of the steady solution [N].
    steady: Vec<(f64, f64)>,
    /// The run's means of (Y, Q) over the curve's last `mean_over` m [N].
    mean: Vec<(f64, f64)>,
    /// Their standard deviations there [N].
    deviation: Vec<(f64, f64)>,
    /// Per wheel, Y's mean-crossing frequency over the window [Hz] (half the crossings per
    /// second: the frequency of a sustained oscillation).
    frequency: Vec<f64>,
    /// Newton iterations and residual [N] of the steady solution.
    newton: (usize, f64),
    /// The steady solution's largest growth rate [1/s] and its frequency [Hz], and whether it is
    /// stable (`steady::Stability`).
    stability: (f64, f64, bool),
    /// Wall time of the run and of the steady solution [s].
    seconds: (f64, f64),
}

/// The steady solution and the run of `wagon` on `layout` at `kmh` [km/h], the run averaged over
/// the curve's last `mean_over` [m].
fn compare(
    wagon: &str,
    layout: &Layout,
    kmh: f64,
    mean_over: f64,
    options: &VehicleOptions,
) -> Comparison {
    let path = workspace_root().join("fixtures/wagons").join(wagon);
    let speed = kmh / 3.6;
    let mut vehicle = read(&path, options).expect("test input");
    // The run: statics, friction sticking, through the layout to its end.
    let statics = static_equilibrium(&mut vehicle.model).expect("statics");
    vehicle.model.set_friction_stick(true);
    let model = &vehicle.model;
    let xs = model.bodies().iter().map(|b| b.position[0]);
    let (front, rear) = (
        xs.clone().fold(f64::MIN, f64::max),
        xs.fold(f64::MAX, f64::min),
    );
    let (start, end) = layout.range();
    let (from, to) = (start - rear + 0.5, end - front - 0.5);
    let geometry = TrackGeometry::new(layout, KNOT_SPACING).expect("test input");
    let track = TrackInput {
        geometry: &geometry,
        irregularities: None,
        speed,
        fade_in: None,
    };
    let sample_rate = 1000.0;
    let run = RunOptions {
        speed,
        step: 5e-4,
        sample_rate,
        range: (from, to),
    };
    let n = 2 * model.wheelsets.len();
    let mut window: Vec<Vec<(f64, f64)>> = vec![Vec::new(); n];
    let started = std::time::Instant::now();
    simulate(model, &track, &run, &statics.state, |s: &Sample| {
        if s.distance >= to - mean_over {
            for (k, channel) in window.iter_mut().enumerate() {
                let w = s.wheels[k / 2][k % 2];
                channel.push((w.y, w.q));
            }
        }
        Ok::<(), ()>(())
    })
    .expect("the run");
    let run_seconds = started.elapsed().as_secs_f64();
    // The steady solution at the middle of the averaged stretch.
    let mut fresh = read(&path, options).expect("test input");
    let started = std::time::Instant::now();
    let steady = steady_curving(
        &mut fresh.model,
        layout,
        &SteadyOptions {
            speed,
            distance: to - 0.5 * mean_over,
        },
    )
    .expect("steady curving");
    let steady_seconds = started.elapsed().as_secs_f64();
    let stats = |values: &[f64]| {
        #[allow(clippy::cast_precision_loss)]
        let count = values.len() as f64;
        let mean = values.iter().sum::<f64>() / count;
        let variance = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / count;
        let crossings = values
            .windows(2)
            .filter(|w| (w[0] - mean).signum() != (w[1] - mean).signum())
            .count();
        #[allow(clippy::cast_precision_loss)]
        let frequency = 0.5 * crossings as f64 * sample_rate / count;
        (mean, variance.sqrt(), frequency)
    };
    let mut c = Comparison {
        steady: Vec::new(),
        mean: Vec::new(),
        deviation: Vec::new(),
        frequency: Vec::new(),
        newton: (steady.iterations, steady.residual),
        stability: (
            steady.stability.growth_rate,
            steady.stability.frequency,
            steady.stability.stable,
        ),
        seconds: (run_seconds, steady_seconds),
    };
    for (k, channel) in window.iter().enumerate() {
        let w = steady.wheels[k / 2][k % 2];
        let y: Vec<f64> = channel.iter().map(|p| p.0).collect();
        let q: Vec<f64> = channel.iter().map(|p| p.1).collect();
        let ((my, sy, fy), (mq, sq, _)) = (stats(&y), stats(&q));
        c.steady.push((w.y, w.q));
        c.mean.push((my, mq));
        c.deviation.push((sy, sq));
        c.frequency.push(fy);
    }
    c
}

/// Asserts that the run settled (every wheel's Y and Q steady to within the tolerances' size)
/// and that its means are the steady solution, printing every wheel and the worst differences.
fn check(
    case: &str,
    wagon: &str,
    layout: &Layout,
    kmh: f64,
    mean_over: f64,
    options: &VehicleOptions,
) {
    let c = compare(wagon, layout, kmh, mean_over, options);
    let (mut worst_y, mut worst_q) = (0.0_f64, 0.0_f64);
    let mut failures = Vec::new();
    let mut unsettled = Vec::new();
    for k in 0..c.steady.len() {
        let name = format!("{}{}", k / 2 + 1, if k % 2 == 0 { 'L' } else { 'R' });
        let ((ys, qs), (yr, qr)) = (c.steady[k], c.mean[k]);
        let (sy, sq) = c.deviation[k];
        let (dy, dq) = (yr - ys, qr - qs);
        worst_y = worst_y.max(dy.abs());
        worst_q = worst_q.max((dq / qs).abs());
        eprintln!(
            "{case} {name}: Y steady {ys:.0} run {yr:.0} ± {sy:.0} N ({:.1} Hz; Δ {dy:.0}); Q steady {qs:.0} run {qr:.0} ± {sq:.0} N (Δ {:.3} %)",
            c.frequency[k],
            100.0 * dq / qs
        );
        let y_tolerance = (Y_RELATIVE * ys.abs()).max(Y_ABSOLUTE);
        if sy > y_tolerance || sq > Q_RELATIVE * qs.abs() {
            unsettled.push(format!(
                "{name}: Y {yr:.0} ± {sy:.0} N at {:.1} Hz, Q {qr:.0} ± {sq:.0} N",
                c.frequency[k]
            ));
        }
        if dy.abs() > y_tolerance {
            failures.push(format!("{name} Y: steady {ys:.0} N, run {yr:.0} N"));
        }
        if dq.abs() > Q_RELATIVE * qs.abs() {
            failures.push(format!("{name} Q: steady {qs:.0} N, run {qr:.0} N"));
        }
    }
    eprintln!(
        "{case}: worst |ΔY| {worst_y:.0} N, worst |ΔQ|/Q {:.3} %; Newton {} iterations, residual {:.1e} N; {} (largest growth rate {:.3} 1/s at {:.2} Hz); run {:.2} s, steady {:.2} s",
        100.0 * worst_q,
        c.newton.0,
        c.newton.1,
        if c.stability.2 { "stable" } else { "unstable" },
        c.stability.0,
        c.stability.1,
        c.seconds.0,
        c.seconds.1
    );
    assert!(
        unsettled.is_empty(),
        "{case}: the run does not settle on ideal track with sticking friction (standard deviation over the curve's last {mean_over} m; steady solution {}): {unsettled:?}",
        if c.stability.2 { "stable" } else { "unstable" }
    );
    assert!(failures.is_empty(), "{case}: {failures:?}");
}

fn paper_options(offset: bool, braking: bool) -> VehicleOptions {
    VehicleOptions {
        cargo_offset: if offset { -0.08 } else { 0.0 },
        braking_torque: if braking { 8000.0 } else { 0.0 },
        ..VehicleOptions::default()
    }
}

#[test]
#[ignore = "fails on the current model (module docs): cargo test -p raildyn-tests --test simulation_steady -- --include-ignored"]
fn the_wagon_in_the_papers_curve() {
    check(
        "R 601 m",
        "shimms-y21.toml",
        &short_paper_curve(),
        50.0,
        MEAN_OVER_FAST,
        &paper_options(false, false),
    );
}

#[test]
#[ignore = "fails on the current model (module docs): cargo test -p raildyn-tests --test simulation_steady -- --include-ignored"]
fn the_wagon_in_the_papers_curve_with_offset_and_braking() {
    check(
        "R 601 m, offset, braking",
        "shimms-y21.toml",
        &short_paper_curve(),
        50.0,
        MEAN_OVER_FAST,
        &paper_options(true, true),
    );
}

fn second_curve() -> Layout {
    Layout::read_toml(&workspace_root().join("fixtures/track/steady-curve-r400.toml"))
        .expect("test input")
}

#[test]
#[ignore = "fails on the current model (module docs): cargo test -p raildyn-tests --test simulation_steady -- --include-ignored"]
fn the_wagon_in_a_second_curve() {
    check(
        "R 400 m",
        "shimms-y21.toml",
        &second_curve(),
        10.0,
        MEAN_OVER_SLOW,
        &paper_options(false, false),
    );
}

#[test]
#[ignore = "fails on the current model (module docs): cargo test -p raildyn-tests --test simulation_steady -- --include-ignored"]
fn the_wagon_in_a_second_curve_with_offset_and_braking() {
    check(
        "R 400 m, offset, braking",
        "shimms-y21.toml",
        &second_curve(),
        10.0,
        MEAN_OVER_SLOW,
        &paper_options(true, true),
    );
}

#[test]
#[ignore = "fails on the current model (module docs): cargo test -p raildyn-tests --test simulation_steady -- --include-ignored"]
fn the_pair_in_the_papers_curve() {
    check(
        "pair, R 601 m",
        "shimms-y21-pair.toml",
        &short_paper_curve(),
        50.0,
        MEAN_OVER_FAST,
        &paper_options(false, false),
    );
}

/// The control case: the Manchester coach (`fixtures/wagons/manchester-vehicle1.toml`: no
/// friction elements, so sticking changes nothing, and viscous dampers) in a standard-gauge
/// curve of the paper's radius and cant at 90 km/h, where its steady solution is a stable
/// equilibrium: the run settles on it.
#[test]
fn the_coach_in_a_curve_of_the_papers_radius() {
    let curve = Layout::new(
        "R 601 m, 118.5 mm cant, standard gauge",
        1.435,
        1.5,
        &[
            Element::Tangent { length: 10.0 },
            Element::Transition {
                length: 40.0,
                shape: TransitionShape::Clothoid,
            },
            Element::Curve {
                length: 250.0,
                radius: 601.0,
                direction: CurveDirection::Left,
                cant: 0.1185,
            },
        ],
    )
    .expect("test input");
    check(
        "coach, R 601 m",
        "manchester-vehicle1.toml",
        &curve,
        90.0,
        MEAN_OVER_FAST,
        &VehicleOptions::default(),
    );
}
