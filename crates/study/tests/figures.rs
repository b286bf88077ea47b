//! The reproduction's figures on a real one-cycle run of the paper robot
//! (forward gait, fuzzy SMC): well-formed, labelled with units,
//! deterministic and bounded SVG; stick-figure geometry equal to the
//! robot's (link lengths, feet on the ground); the fuzzy η surface; and
//! empty or truncated runs do not panic.
use biped_control::{AnyController, ControllerParams};
use biped_core::Phase;
use biped_gait::{GaitParams, GaitPlan};
use biped_model::{Landmark, Robot};
use biped_plot::{Figure, Panel, Style};
use biped_sim::{ContactPolicy, Disturbance, Outcome, SimSettings, Simulation, Switching};
use biped_study::figures::{
    MAX_POINTS, RunTrace, ZOOM_WINDOW, decimate, eta_curve, eta_surface, push_figure, skeleton,
    stick_figures, swing_foot_figure, torque_figure, tracking_figure, walking_animation,
};
use std::sync::OnceLock;

const MB: usize = 1 << 20;

fn fixture(path: &str) -> String {
    std::fs::read_to_string(format!("{}/../../fixtures/{path}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

fn robot() -> &'static Robot {
    static ROBOT: OnceLock<Robot> = OnceLock::new();
    ROBOT.get_or_init(|| Robot::new(ron::from_str(&fixture("robot/paper.ron")).unwrap()).unwrap())
}

fn plan() -> &'static GaitPlan {
    static PLAN: OnceLock<GaitPlan> = OnceLock::new();
    PLAN.get_or_init(|| {
        let p: GaitParams = ron::from_str(&fixture("gait/forward.ron")).unwrap();
        GaitPlan::new(robot(), &p, 1).unwrap()
    })
}

fn controller(name: &str) -> ControllerParams {
    ron::from_str(&fixture(&format!("control/{name}.ron"))).unwrap()
}

/// A one-cycle run at 1 kHz; `glued`: at 5 kHz with the feet kept on the
/// ground whatever the contact forces (`ContactPolicy::Record`).
fn simulate(label: &str, control: &str, pushes: Vec<Disturbance>, glued: bool) -> (Outcome, RunTrace) {
    let c = controller(control);
    let (ssp, dsp) = (AnyController::new(&c).unwrap(), AnyController::new(&c).unwrap());
    // the paper's scheduled switching (these figures are its idealisation)
    let scheduled = SimSettings { switching: Switching::Scheduled, ..SimSettings::default() };
    let settings = if glued {
        SimSettings { contact: ContactPolicy::Record, control_dt: 2e-4, ..scheduled }
    } else {
        scheduled
    };
    let mut samples = Vec::new();
    let (outcome, _) =
        Simulation::new(plan(), robot(), robot(), settings, pushes.clone())
            .unwrap()
            .run(ssp, dsp, |s| samples.push(*s));
    (outcome, RunTrace::new(label, samples).with_disturbances(pushes))
}

fn fuzzy() -> &'static RunTrace {
    static RUN: OnceLock<RunTrace> = OnceLock::new();
    RUN.get_or_init(|| {
        let (outcome, run) = simulate("fuzzy SMC", "fuzzy", vec![], false);
        assert_eq!(outcome, Outcome::Completed);
        run
    })
}

fn smc() -> &'static RunTrace {
    static RUN: OnceLock<RunTrace> = OnceLock::new();
    // The sampled sgn law lifts the front heel off at once and runs away
    // in 12 ms at 1 kHz; glued at 5 kHz it walks the cycle (17 500 samples).
    RUN.get_or_init(|| {
        let (outcome, run) = simulate("SMC", "smc", vec![], true);
        assert_eq!(outcome, Outcome::Completed);
        run
    })
}

fn pushed() -> &'static RunTrace {
    static RUN: OnceLock<RunTrace> = OnceLock::new();
    RUN.get_or_init(|| {
        let push = Disturbance { at: Landmark::Hip, force: [20.0, 0.0], start: 0.7, end: None };
        // It tips forward before the end of the cycle: a run that ended early.
        let (outcome, run) = simulate("fuzzy SMC, 20 N push", "fuzzy", vec![push], false);
        assert!(matches!(outcome, Outcome::Fell { .. }), "{outcome:?}");
        run
    })
}

/// Well-formed SVG under `max` bytes, containing every `needle`.
fn check_svg(svg: &str, max: usize, needles: &[&str]) {
    assert!(svg.starts_with("<svg") && svg.ends_with("</svg>\n"), "not an SVG document");
    assert!(svg.len() < max, "{} bytes", svg.len());
    assert!(!svg.contains("NaN") && !svg.contains("inf"), "non-finite number printed");
    for n in needles {
        assert!(svg.contains(n), "missing {n:?}");
    }
}

/// Every series of every panel has at most about `MAX_POINTS` points.
fn check_series_sizes(fig: &Figure) {
    for p in &fig.panels {
        if let Panel::Axes(a) = p {
            for s in &a.series {
                assert!(s.points.len() <= MAX_POINTS + 16, "{}: {} points", a.title, s.points.len());
            }
        }
    }
}

fn dist(a: (f64, f64), b: (f64, f64)) -> f64 {
    (a.0 - b.0).hypot(a.1 - b.1)
}

#[test]
fn swing_foot_figure_has_four_labelled_panels_and_is_deterministic() {
    let fig = swing_foot_figure(plan());
    assert_eq!(fig.panels.len(), 4);
    let svg = fig.to_svg();
    check_svg(
        &svg,
        MB,
        &[
            "(a) ankle x",
            "(b) ankle z",
            "(c) foot angle",
            "(d) ankle vertical speed",
            "x [m]",
            "z [m]",
            "angle [rad]",
            "[m/s]",
            "time [s]",
            "DSP",
        ],
    );
    assert_eq!(svg, swing_foot_figure(plan()).to_svg());
    // The plotted ankle of the first swing starts and ends flat and on the ground.
    let Panel::Axes(z) = &fig.panels[1] else { panic!("not axes") };
    // From flat on the ground to heel strike at q_e (one cycle planned: no heel pivot).
    let pts = &z.series[0].points;
    let (foot, q_e) = (robot().params().right.foot, plan().params().strike_angle);
    assert!(pts[0].1.abs() < 1e-9);
    assert!((pts.last().unwrap().1 - foot.heel * q_e.sin()).abs() < 1e-9);
    let top = pts.iter().map(|p| p.1).fold(f64::MIN, f64::max);
    assert!((top - plan().params().z_max).abs() < 5e-3, "highest ankle {top}");
}

#[test]
fn skeleton_links_have_the_robot_lengths_and_the_support_feet_touch_the_ground() {
    let run = fuzzy();
    let p = robot().params();
    let (leg, trunk) = (p.left.thigh.length, p.trunk.length);
    assert_eq!((leg, p.left.shank.length, trunk), (0.5, 0.5, 0.5));
    let foot = p.left.foot.heel + p.left.foot.toe;
    let (mut ssp, mut dsp) = (0, 0);
    for s in &run.samples {
        let k = skeleton(robot(), s);
        for (a, b, l) in [
            (k.stance_ankle, k.stance_knee, leg),
            (k.stance_knee, k.hip, leg),
            (k.hip, k.swing_knee, leg),
            (k.swing_knee, k.swing_ankle, leg),
            (k.hip, k.trunk_top, trunk),
            (k.stance_heel, k.stance_toe, foot),
            (k.swing_heel, k.swing_toe, foot),
        ] {
            assert!((dist(a, b) - l).abs() < 1e-9, "t = {}: link {} instead of {l}", s.t, dist(a, b));
        }
        match s.phase {
            Phase::Ssp => {
                ssp += 1;
                assert!(dist(k.stance_ankle, (s.origin, 0.0)) < 1e-12);
                assert!(k.stance_heel.1.abs() < 1e-9 && k.stance_toe.1.abs() < 1e-9, "t = {}", s.t);
            }
            Phase::Dsp => {
                dsp += 1;
                assert!(dist(k.stance_toe, (s.origin, 0.0)) < 1e-12);
                assert!(k.swing_heel.1.abs() < 1e-4, "t = {}: front heel at z = {}", s.t, k.swing_heel.1);
            }
        }
        assert!(k.hip.1 > 0.5 && k.trunk_top.1 > k.hip.1 && k.com.1 > 0.5);
    }
    assert!(ssp > 0 && dsp > 0);
    let links = skeleton(robot(), &run.samples[0]).links();
    assert_eq!(links.iter().map(Vec::len).collect::<Vec<_>>(), [2, 3, 3, 2, 2]);
}

#[test]
fn stick_figures_and_animation_are_bounded_and_deterministic() {
    let run = fuzzy();
    let strip = stick_figures(robot(), run, 0.25);
    check_svg(&strip, MB, &["fuzzy SMC: stick figures every 0.25 s", "x [m]", "z [m]"]);
    assert_eq!(strip, stick_figures(robot(), run, 0.25));
    // 0.25 s over 3.5 s: 14 or 15 frames.
    let frames = strip.matches("<g opacity=").count();
    assert!((14..=15).contains(&frames), "{frames} frames");
    let movie = walking_animation(robot(), run, 20.0);
    check_svg(&movie, 2 * MB, &["<animate", "t = 0.00 s"]);
    assert_eq!(movie, walking_animation(robot(), run, 20.0));
    let shown = movie.matches("<animate ").count();
    assert!((69..=71).contains(&shown), "{shown} animation frames");
    // Pushes are drawn while active.
    let pushed = walking_animation(robot(), pushed(), 10.0);
    check_svg(&pushed, 2 * MB, &["<animate"]);
}

#[test]
fn tracking_figure_has_a_panel_per_coordinate_and_phase_and_a_zmp_panel() {
    let runs = [smc(), fuzzy()];
    let fig = tracking_figure("SMC vs fuzzy SMC (Fig. 11, 12)", &runs);
    assert_eq!(fig.panels.len(), 12);
    check_series_sizes(&fig);
    let svg = fig.to_svg();
    check_svg(
        &svg,
        2 * MB,
        &[
            "SSP θ1 (stance ankle)",
            "SSP θ0 (trunk)",
            "DSP φ1 (rear foot)",
            "DSP θ0 (trunk)",
            "θ1 error [mrad]",
            "ZMP: centre of pressure vs plan",
            "CoP − plan ZMP [mm]",
            "time [s]",
            "fuzzy SMC",
            "plan ZMP",
            "SMC",
        ],
    );
    assert_eq!(svg, tracking_figure("SMC vs fuzzy SMC (Fig. 11, 12)", &runs).to_svg());
    // The SSP panels hold only SSP samples, the DSP panels only DSP samples.
    let Panel::Axes(a) = &fig.panels[6] else { panic!("not axes") };
    let intervals = fuzzy().dsp_intervals();
    assert_eq!(intervals.len(), 1);
    let (lo, hi) = intervals[0];
    assert!(lo.abs() < 1e-12 && (hi - 0.7).abs() < 1e-6, "DSP interval {lo}..{hi}");
    assert!(a.series[1].points.iter().filter(|p| p.0.is_finite()).all(|p| p.0 < hi));
    let Panel::Axes(a) = &fig.panels[0] else { panic!("not axes") };
    assert!(a.series[1].points.iter().filter(|p| p.0.is_finite()).all(|p| p.0 >= hi));
    // The ZMP panel shows deviations from the plan on the support margin's
    // range (a foot is a few tens of cm), whatever the centres of pressure.
    let Panel::Axes(z) = &fig.panels[11] else { panic!("not axes") };
    let (lo, hi) = z.y_range.expect("fixed by the margin");
    assert!(lo < 0.0 && hi > 0.0 && hi - lo < 600.0, "{lo}..{hi} mm");
    // A run that fell ends with a marker and says so in the legend.
    let fell = fuzzy().clone().with_fall(0.5, "test");
    let fig = tracking_figure("fell", &[&fell]);
    let Panel::Axes(z) = &fig.panels[11] else { panic!("not axes") };
    assert!(z.series[0].label.ends_with("(fell 0.500 s)"), "{}", z.series[0].label);
    assert_eq!(z.series[1].style, Style::Markers);
    assert_eq!(z.series[1].points, [*z.series[0].points.last().unwrap()]);
    assert_eq!(biped_plot::layout_problems(&fig.to_svg()), Vec::<String>::new());
}

#[test]
fn torque_figure_shows_every_motor_and_a_zoom() {
    let runs = [smc(), fuzzy()];
    let fig = torque_figure("Commanded torques", &runs);
    assert_eq!(fig.panels.len(), 7);
    check_series_sizes(&fig);
    let svg = fig.to_svg();
    check_svg(&svg, 2 * MB, &["τ1 [N m]", "τ5 [N m]", "τ0 [N m]", "τ0 (trunk)", "zoom", "time [s]"]);
    assert_eq!(svg, torque_figure("Commanded torques", &runs).to_svg());
    let Panel::Axes(zoom) = &fig.panels[6] else { panic!("not axes") };
    let xs: Vec<f64> = zoom.series[0].points.iter().map(|p| p.0).filter(|x| x.is_finite()).collect();
    let span = xs.last().unwrap() - xs[0];
    assert!((ZOOM_WINDOW - 2e-3..=ZOOM_WINDOW + 1e-9).contains(&span), "zoom spans {span} s");
}

#[test]
fn push_figure_shows_the_force_errors_zmp_and_ground_reactions() {
    let run = pushed();
    let fig = push_figure(run);
    assert_eq!(fig.panels.len(), 6);
    check_series_sizes(&fig);
    let svg = fig.to_svg();
    check_svg(
        &svg,
        2 * MB,
        &[
            "(a) disturbance force",
            "(b) tracking errors in the SSP",
            "(c) ZMP",
            "(d) ground reaction forces",
            "force [N]",
            "error [mrad]",
            "|F_t|/F_n [-]",
            "rear/stance F_z",
        ],
    );
    assert_eq!(svg, push_figure(run).to_svg());
    let Panel::Axes(force) = &fig.panels[0] else { panic!("not axes") };
    for &(t, f) in force.series[0].points.iter().filter(|p| p.0.is_finite()) {
        assert_eq!(f, if t >= 0.7 { 20.0 } else { 0.0 }, "t = {t}");
    }
}

#[test]
fn eta_surface_exists_for_the_fuzzy_sliding_mode_only() {
    let fuzzy = controller("fuzzy");
    let svg = eta_surface(&fuzzy).expect("fuzzy sliding mode").to_svg();
    check_svg(&svg, MB, &["η̂(s/φ)", "s/φ [-]", "η̂ [-]", "normalised"]);
    assert_eq!(svg, eta_surface(&fuzzy).unwrap().to_svg());
    for other in ["ctm", "smc", "smc-bl"] {
        assert!(eta_surface(&controller(other)).is_none(), "{other}");
        assert!(eta_curve(&controller(other)).is_none(), "{other}");
    }
    let curve = eta_curve(&fuzzy).unwrap();
    assert_eq!(curve.len(), 601);
    assert!((curve[0].0 + 1.5).abs() < 1e-12 && (curve[600].0 - 1.5).abs() < 1e-12);
    let n = curve.len();
    for i in 0..n {
        let (x, y) = curve[i];
        assert!(y > 0.0 && y <= 1.0 + 1e-12, "η̂({x}) = {y}");
        assert!((y - curve[n - 1 - i].1).abs() < 1e-12, "asymmetric at {x}");
    }
    let (x0, y0) = curve[300];
    assert!(x0.abs() < 1e-12);
    assert!((y0 - 0.0714).abs() < 5e-4, "η̂(0) = {y0}");
    assert!(curve.iter().all(|&(x, y)| x.abs() < 1.0 || (y - 1.0).abs() < 1e-9), "normalised outside φ");
}

#[test]
fn empty_and_truncated_runs_do_not_panic() {
    let empty = RunTrace::default();
    let short = RunTrace::new("fell", fuzzy().samples[..5].to_vec());
    let one = RunTrace::new("one", fuzzy().samples[..1].to_vec());
    for run in [&empty, &short, &one] {
        check_svg(&stick_figures(robot(), run, 0.1), MB, &[]);
        check_svg(&stick_figures(robot(), run, 0.0), MB, &[]);
        check_svg(&stick_figures(robot(), run, f64::NAN), MB, &[]);
        check_svg(&walking_animation(robot(), run, 25.0), MB, &[]);
        check_svg(&walking_animation(robot(), run, -1.0), MB, &[]);
        check_svg(&tracking_figure("t", &[run]).to_svg(), MB, &[]);
        check_svg(&torque_figure("t", &[run]).to_svg(), MB, &[]);
        check_svg(&push_figure(run).to_svg(), MB, &[]);
    }
    check_svg(&tracking_figure("none", &[]).to_svg(), MB, &[]);
    check_svg(&torque_figure("none", &[]).to_svg(), MB, &[]);
    assert!(empty.dsp_intervals().is_empty());
}

#[test]
fn decimate_bounds_the_points_and_keeps_extremes_and_breaks() {
    let wave: Vec<(f64, f64)> = (0..10_000)
        .map(|i| {
            let t = f64::from(i) * 1e-3;
            (t, if i % 2 == 0 { 1.0 } else { -1.0 } + t.sin())
        })
        .collect();
    let d = decimate(&wave, 1000);
    assert!(d.len() <= 1003, "{} points", d.len());
    assert!(d.windows(2).all(|w| w[1].0 > w[0].0), "order kept");
    let max = |v: &[(f64, f64)]| v.iter().map(|p| p.1).fold(f64::MIN, f64::max);
    let min = |v: &[(f64, f64)]| v.iter().map(|p| p.1).fold(f64::MAX, f64::min);
    assert_eq!((max(&d), min(&d)), (max(&wave), min(&wave)));
    // Every 10 ms stretch still spans the chattering band (±1).
    for w in d.chunks(20) {
        assert!(max(w) - min(w) > 1.5);
    }
    // Breaks survive; short inputs come back unchanged.
    let mut gapped = wave.clone();
    gapped[5000] = (f64::NAN, f64::NAN);
    let d = decimate(&gapped, 1000);
    assert_eq!(d.iter().filter(|p| p.0.is_nan()).count(), 1);
    assert!(d.len() <= 1000 + 7);
    assert_eq!(decimate(&wave[..500], 1000), wave[..500].to_vec());
    assert!(decimate(&[], 10).is_empty());
    assert_eq!(decimate(&wave, 0).len(), 2);
}
