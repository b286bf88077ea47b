//! Scenario files: every shipped scenario and sweep loads and prepares;
//! bad scenarios fail with the file, the field, the value and what is
//! allowed; a trace has one row per sample with the documented header.
use biped_study::sweep::Sweep;
use biped_study::{Scenario, StudyError, TraceWriter, trace_header};
use std::path::{Path, PathBuf};

fn fixtures(dir: &str) -> Vec<PathBuf> {
    let d = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures").join(dir);
    let mut v: Vec<PathBuf> = std::fs::read_dir(d).unwrap().map(|e| e.unwrap().path()).collect();
    v.sort();
    v
}

#[test]
fn every_shipped_scenario_and_sweep_loads_and_prepares() {
    let scenarios = fixtures("scenarios");
    assert!(scenarios.len() >= 16);
    let beyond = fixtures("beyond");
    let canonical = |p: &Path| p.canonicalize().unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let mut untagged = Vec::new();
    for p in &scenarios {
        let s = Scenario::load(p).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(p.file_stem().unwrap().to_str().unwrap(), s.name, "name matches the file");
        if s.study.is_none() {
            // a run beyond the paper at the path issue 12 names: the study
            // leaves it out, and `fixtures/beyond/` links to it, so the
            // report's "Beyond the paper" section runs it
            assert!(
                beyond.iter().any(|b| canonical(b) == canonical(p)),
                "{}: untagged, and no file of fixtures/beyond/ is it",
                p.display()
            );
            untagged.push(s.name.clone());
        }
        s.prepare(p).unwrap_or_else(|e| panic!("{e}"));
    }
    assert_eq!(untagged, ["robust-model-heavy", "robust-push", "robust-real-heavy"], "issue 12's three runs");
    // beyond the paper (outside the study: no tags): they load, and walk
    for p in beyond {
        let s = Scenario::load(&p).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(p.file_stem().unwrap().to_str().unwrap(), s.name, "name matches the file");
        assert!(s.study.is_none(), "{}: not in the study", p.display());
        let r = s.prepare(&p).unwrap_or_else(|e| panic!("{e}")).run(|_| {}).unwrap();
        assert_eq!(r.outcome, biped_sim::Outcome::Completed, "{}", p.display());
    }
    for p in fixtures("sweeps") {
        let sweep = Sweep::load(&p).unwrap_or_else(|e| panic!("{e}"));
        assert!(!sweep.cases.is_empty());
        for c in &sweep.cases {
            biped_sweep::apply(&sweep.base, c).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        }
    }
}

fn write_scenario(dir: &Path, text: &str) -> PathBuf {
    let p = dir.join("bad.ron");
    std::fs::write(&p, text).unwrap();
    p
}

fn base(extra: &str) -> String {
    let c = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/control/fuzzy.ron");
    with_controller(&format!("file(\"{}\")", c.display()), extra)
}

fn with_controller(controller: &str, extra: &str) -> String {
    let f = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures");
    format!(
        "(name: \"bad\", robot: file(\"{r}\"), gait: file(\"{g}\"), controller: {controller}, {extra})",
        r = f.join("robot/paper.ron").display(),
        g = f.join("gait/forward.ron").display(),
    )
}

fn error_of(text: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let p = write_scenario(dir.path(), text);
    let e: StudyError = Scenario::load(&p).and_then(|s| s.prepare(&p).map(|_| ())).unwrap_err();
    e.to_string()
}

#[test]
fn bad_scenarios_are_reported_with_file_field_value_and_rule() {
    let e = error_of(&base("settings: (control_dt: -1.0)"));
    assert!(e.contains("bad.ron") && e.contains("settings.control_dt") && e.contains("-1"), "{e}");
    let e = error_of(&base("uncertainty: (all: -2.0)"));
    assert!(e.contains("uncertainty.all") && e.contains("-2"), "{e}");
    let e = error_of(&base("disturbances: [(at: hip, force: (20.0, 0.0), start: 1.0, end: Some(0.5))]"));
    assert!(e.contains("disturbances[0].end"), "{e}");
    let e = error_of(&base("cycles: 0"));
    assert!(e.contains("cycles") && e.contains('0'), "{e}");
    let e = error_of(&base("colour: 3"));
    assert!(e.contains("bad.ron:") && e.contains("colour"), "unknown field: {e}");
    let e =
        error_of("(name: \"bad\", robot: file(\"missing.ron\"), gait: file(\"x\"), controller: file(\"y\"))");
    assert!(e.contains("missing.ron") && e.contains("cannot read"), "{e}");
    let e = error_of(&base("settings: (integrator: rk4(substeps: 0))"));
    assert!(e.contains("settings.integrator.substeps"), "{e}");
    let e = error_of(&base("settings: (replan: Some((identify: scale_only)))"));
    assert!(e.contains("bad.ron:") && e.contains("scale_only") && e.contains("force_and_scale"), "{e}");
}

fn adaptation(fields: &str) -> String {
    base(&format!("adaptation: Some(({fields}))"))
}

#[test]
fn bad_adaptations_are_reported_with_field_value_and_rule() {
    let ok = "gain: 10.0, lambda: 10.0, initial: 1.0, min: 0.1, max: 10.0";
    let dir = tempfile::tempdir().unwrap();
    let p = write_scenario(dir.path(), &adaptation(ok));
    Scenario::load(&p).unwrap().prepare(&p).unwrap();
    for (fields, field, value, rule) in [
        ("gain: -1.0, lambda: 10.0, initial: 1.0, min: 0.1, max: 10.0", "adaptation.gain", "-1", "[0, 1e4]"),
        (
            "gain: 1.0, lambda: 0.0, initial: 1.0, min: 0.1, max: 10.0",
            "adaptation.lambda",
            "0",
            "[1e-3, 1e3]",
        ),
        ("gain: 1.0, lambda: 10.0, initial: 1.0, min: 0.0, max: 10.0", "adaptation.min", "0", "[1e-3, 1e3]"),
        (
            "gain: 1.0, lambda: 10.0, initial: 1.0, min: 2.0, max: 1.5",
            "adaptation.max",
            "1.5",
            "at least `min`",
        ),
        (
            "gain: 1.0, lambda: 10.0, initial: 20.0, min: 0.1, max: 10.0",
            "adaptation.initial",
            "20",
            "[min, max]",
        ),
    ] {
        let e = error_of(&adaptation(fields));
        assert!(e.contains("bad.ron") && e.contains(field) && e.contains(value) && e.contains(rule), "{e}");
    }
    let e = error_of(&adaptation("gain: 1.0, lambda: 10.0, initial: 1.0, min: 0.1"));
    assert!(e.contains("max"), "missing field: {e}");
    // Slotine–Li adapts its own scale: a second estimate would multiply it
    let e = error_of(&adaptation(ok).replace("control/fuzzy.ron", "control/slotine-li.ron"));
    assert!(e.contains("adaptation") && e.contains("slotine_li"), "{e}");
    let sl = "inline(slotine_li((lambda: 10.0, damping: 10.0, eta: 0.5, phi: 0.5, \
              adaptation: (gain: 1.0, initial: 1.0, min: 0.1, max: -1.0))))";
    let e = error_of(&with_controller(sl, ""));
    assert!(e.contains("controller") && e.contains("adaptation.max") && e.contains("-1"), "{e}");
}

/// The adaptive fixtures (fixtures/beyond) meet issue 12's target: two
/// cycles with contacts from the robot, max tracking error below 20 mrad,
/// no penetration beyond 1e-6 m, friction within 0.6; and the observer
/// composes with the adaptation (a heavier trunk needs both).
#[test]
fn the_adaptive_scenarios_meet_the_target() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/beyond");
    let check = |s: &Scenario, p: &Path| {
        let r = s.prepare(p).unwrap().run(|_| {}).unwrap();
        let m = &r.metrics;
        println!("{}: {}, max error {:.2} mrad", s.name, r.outcome, m.tracking.max() * 1e3);
        assert_eq!(r.outcome, biped_sim::Outcome::Completed, "{}", s.name);
        assert!(m.tracking.max() < 0.02, "{}: {}", s.name, m.tracking.max());
        assert!(m.contact.max_penetration <= 1e-6 && m.contact.max_friction <= 0.6, "{}", s.name);
    };
    for name in ["robust-model-heavy", "robust-real-heavy", "slotine-li-model-heavy", "slotine-li-real-heavy"]
    {
        let p = dir.join(format!("{name}.ron"));
        check(&Scenario::load(&p).unwrap(), &p);
    }
    let p = dir.join("robust-real-heavy.ron");
    let mut s = Scenario::load(&p).unwrap();
    s.uncertainty = biped_sim::Uncertainty { trunk: 1.0, ..Default::default() };
    s.observer = Some(biped_study::ObserverSettings { bandwidth: 300.0 });
    check(&s, &p);
}

#[test]
fn a_trace_has_the_documented_header_and_one_row_per_sample() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/scenarios/paper-fuzzy.ron");
    let mut s = Scenario::load(&p).unwrap();
    s.cycles = 1;
    let mut w = TraceWriter::new(Vec::new()).unwrap();
    let mut n = 0;
    let report = s.prepare(&p).unwrap().run(|x| {
        w.push(x).unwrap();
        n += 1;
    });
    assert_eq!(report.unwrap().metrics.samples, n);
    let text = String::from_utf8(w.finish().unwrap()).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), n + 1);
    let header = trace_header();
    assert_eq!(lines[0], header.join(","));
    for l in &lines[1..] {
        assert_eq!(l.split(',').count(), header.len());
    }
    // the first row is the plan's initial state: zero error
    let row: Vec<&str> = lines[1].split(',').collect();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    assert_eq!(row[col("e_phi1")].parse::<f64>().unwrap(), 0.0);
    assert_eq!(row[col("phase")], "dsp");
    // a column keeps its meaning: the DSP controller has no theta4, the SSP no phi1
    assert_eq!(row[col("e_theta4")], "");
    let ssp = lines.iter().find(|l| l.split(',').nth(col("phase")) == Some("ssp")).unwrap();
    let ssp: Vec<&str> = ssp.split(',').collect();
    assert_eq!(ssp[col("phi1")], "");
    assert!(ssp[col("e_theta4")].parse::<f64>().is_ok());
    // without the push-response layer its columns are empty
    assert_eq!(row[col("layer_fx_est")], "");
    // the swing ankle: empty in the double support; in the single support
    // the robot's follows the reference's (the paper's fuzzy SMC tracks to
    // a few mrad) and is in the air, ahead of the stance ankle at the end
    assert_eq!(row[col("swing_ankle_z")], "");
    let ssp_rows: Vec<Vec<&str>> = lines[1..]
        .iter()
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|r| r[col("phase")] == "ssp")
        .collect();
    let num = |r: &Vec<&str>, name: &str| r[col(name)].parse::<f64>().unwrap();
    // (the reference may be in the double support already where the robot's heel is late)
    let both: Vec<&Vec<&str>> = ssp_rows.iter().filter(|r| !r[col("des_swing_ankle_z")].is_empty()).collect();
    assert!(both.len() * 100 >= ssp_rows.len() * 95, "{} of {}", both.len(), ssp_rows.len());
    for r in both {
        let d = ((num(r, "swing_ankle_x") - num(r, "des_swing_ankle_x")).powi(2)
            + (num(r, "swing_ankle_z") - num(r, "des_swing_ankle_z")).powi(2))
        .sqrt();
        assert!(d < 0.01 && num(r, "swing_ankle_z") > -1e-9, "t = {}: {d}", r[col("t")]);
    }
    let (first, last) = (&ssp_rows[0], ssp_rows.last().unwrap());
    assert!(num(last, "swing_ankle_x") - num(first, "swing_ankle_x") > 0.2, "the swing travels the step");
}

#[test]
fn the_layers_trace_columns_carry_its_estimate_and_plan() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/scenarios/robust-push.ron");
    let s = Scenario::load(&p).unwrap();
    let mut w = TraceWriter::new(Vec::new()).unwrap();
    let report = s.prepare(&p).unwrap().run(|x| w.push(x).unwrap()).unwrap();
    let text = String::from_utf8(w.finish().unwrap()).unwrap();
    let header = trace_header();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let rows: Vec<Vec<&str>> = text.lines().skip(1).map(|l| l.split(',').collect()).collect();
    let value = |r: &Vec<&str>, name: &str| r[col(name)].parse::<f64>().unwrap();
    // the plan's force steps to each re-plan's at its instant, the estimate ends at the push
    for r in &rows {
        let t = value(r, "t");
        let planned = report.metrics.replans.iter().rev().find(|x| x.t <= t).map_or(0.0, |x| x.force);
        assert_eq!(value(r, "layer_fx_plan"), planned, "t = {t}");
    }
    let last = rows.last().unwrap();
    assert!((value(last, "layer_fx_est") - 20.0).abs() < 0.2, "{}", value(last, "layer_fx_est"));
    // an estimator of a force alone has no scale estimate
    assert!(rows.iter().all(|r| r[col("layer_scale_est")].is_empty()));
    assert!(report.metrics.layer_scale.is_none());
}

/// A push on a wrong model (`fixtures/beyond/robust-push-{real,model}-heavy.ron`):
/// the push layer with the scale identification and the adaptation walks
/// both cycles to the target; its trace's scale column ends at the
/// true scale, its table says so; the same layer with an estimator of a
/// force alone (`fixtures/layer/fuzzy-push-model-force.ron`) falls before
/// the push starts.
#[test]
fn a_push_on_a_wrong_model_meets_the_target_with_the_scale_identified() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures");
    for (name, truth) in [("robust-push-real-heavy", 2.0), ("robust-push-model-heavy", 0.5)] {
        let p = root.join(format!("beyond/{name}.ron"));
        let s = Scenario::load(&p).unwrap();
        let mut w = TraceWriter::new(Vec::new()).unwrap();
        let r = s.prepare(&p).unwrap().run(|x| w.push(x).unwrap()).unwrap();
        let m = &r.metrics;
        println!(
            "{name}: {}, max error {:.2} mrad, â {:?}",
            r.outcome,
            m.tracking.max() * 1e3,
            m.layer_scale
        );
        assert_eq!(r.outcome, biped_sim::Outcome::Completed, "{name}");
        assert!(m.tracking.max() < 0.02, "{name}: {}", m.tracking.max());
        assert!(m.contact.max_penetration <= 1e-6 && m.contact.max_friction <= 0.6, "{name}");
        let a = m.layer_scale.unwrap();
        assert!((a - truth).abs() < 1e-3 * truth, "{name}: â = {a}");
        let text = String::from_utf8(w.finish().unwrap()).unwrap();
        let header = trace_header();
        let col = header.iter().position(|h| h == "layer_scale_est").unwrap();
        let last = text.lines().last().unwrap().split(',').nth(col).unwrap().parse::<f64>().unwrap();
        assert_eq!(last, a, "{name}");
        let table = biped_study::metrics_table(&r);
        assert!(table.contains(&format!("layer's scale estimate  â = {a:.4}")), "{table}");
    }
    let p = root.join("layer/fuzzy-push-model-force.ron");
    let s = Scenario::load(&p).unwrap();
    let r = s.prepare(&p).unwrap().run(|_| {}).unwrap();
    let start = s.disturbances[0].start;
    assert!(matches!(r.outcome, biped_sim::Outcome::Fell { t, .. } if t < start), "{}", r.outcome);
}

#[test]
fn a_variant_sharing_the_plan_runs_exactly_as_a_fresh_preparation() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/scenarios/paper-fuzzy.ron");
    let mut base = Scenario::load(&p).unwrap();
    base.cycles = 1;
    let prepared = base.prepare(&p).unwrap();
    let mut v = base.clone();
    v.uncertainty.all = 0.3;
    let a = prepared.variant(&v).unwrap().run(|_| {}).unwrap();
    let b = v.prepare(&p).unwrap().run(|_| {}).unwrap();
    assert_eq!(format!("{a:?}"), format!("{b:?}"));
    // a variant with another gait gets its own plan
    v.gait.z_max = 0.09;
    let c = prepared.variant(&v).unwrap();
    assert_eq!(c.plan().params().z_max, 0.09);
}

/// The report's contact-model line is computed from the runs' settings: a
/// changed switching mode, friction coefficient or motor limit changes the
/// words.
#[test]
fn the_contact_model_line_follows_the_settings() {
    use biped_study::reproduce::{Overrides, contact_model, run_cells};
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/scenarios/paper-fuzzy.ron");
    let mut s = Scenario::load(&p).unwrap();
    s.cycles = 1;
    let line =
        |s: &Scenario, o: Overrides| contact_model(&run_cells(&[(p.clone(), s.clone())], o, false).unwrap());
    let events = line(&s, Overrides::default());
    assert!(events.contains("`switching: events`") && events.contains("μ = 0.6"), "{events}");
    let idealised = line(&s, Overrides::idealised(None));
    assert!(
        idealised.contains("`switching: scheduled`") && idealised.contains("`contact: record`"),
        "{idealised}"
    );
    s.settings.friction = 0.8;
    let other = line(&s, Overrides::default());
    assert!(other.contains("μ = 0.8") && !other.contains("μ = 0.6"), "{other}");
    // the motors: the robot file's, the settings' in their place, or none
    assert!(events.contains("every motor limited to 100 N m (the robot's `motors`"), "{events}");
    let mut limited = s.clone();
    limited.settings.torque_limit = Some([40.0, 60.0, 80.0]);
    let text = biped_study::reproduce::motors_text(&limited);
    assert!(
        text.contains("40.0 N m (ankles), 60.0 N m (knees), 80.0 N m (hips) (`settings.torque_limit`"),
        "{text}"
    );
    s.robot.motors = None;
    assert_eq!(biped_study::reproduce::motors_text(&s), "motors unlimited");
    s.robot.motors = Some(biped_model::MotorLimits::uniform(70.0));
    assert!(line(&s, Overrides::default()).contains("every motor limited to 70.0 N m"));
}

/// The motor-limit base (`fuzzy-push-step-limited`) with a limit the walk
/// never reaches is the step map's base on unlimited motors, bit for bit:
/// the limit changes nothing below it. At a limit below what the step
/// needs (20 N from 1.3 s: its stance hip peaks near 129 N·m unlimited)
/// no applied motor torque exceeds the limit.
#[test]
fn a_motor_limit_the_walk_never_reaches_changes_nothing() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/layer");
    let run = |name: &str, limit: Option<f64>| {
        let p = dir.join(format!("{name}.ron"));
        let mut s = Scenario::load(&p).unwrap();
        s.disturbances[0].start = 1.3;
        match limit {
            Some(l) => s.settings.torque_limit = Some([l; 3]),
            None => s.robot.motors = None,
        }
        s.prepare(&p).unwrap().run(|_| {}).unwrap()
    };
    let (free, limited) = (run("fuzzy-push-step", None), run("fuzzy-push-step-limited", Some(150.0)));
    assert_eq!(free.outcome, biped_sim::Outcome::Completed);
    let peak = free.metrics.effort.motor_peak;
    assert!(peak > 100.0 && peak < 150.0, "{peak}");
    assert_eq!(format!("{:?}", free.metrics), format!("{:?}", limited.metrics));
    let clipped = run("fuzzy-push-step-limited", Some(80.0));
    let peak = clipped.metrics.effort.motor_peak;
    assert!(peak <= 80.0 * (1.0 + 1e-12), "{peak}");
    assert!(clipped.metrics.effort.time_at_limit > 0.0);
}

/// The robot's motors (`fixtures/robot/paper.ron`: 100 N m each) bound
/// every applied motor torque, and the support guard keeps within them:
/// the step of `robust-push-step` (20 N from 1.3 s) asks its stance hip for
/// more than the limit. With the guard's motor bounds it walks, a motor at
/// its limit for some milliseconds and none above it; with
/// `guard.motors: false` the actuator's clip after the guard undoes it and
/// the robot tips; with unlimited motors it walks above 100 N m.
#[test]
fn the_guard_keeps_the_step_within_the_motors() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/beyond/robust-push-step.ron");
    let run = |edit: &dyn Fn(&mut Scenario)| {
        let mut s = Scenario::load(&p).unwrap();
        edit(&mut s);
        s.prepare(&p).unwrap().run(|_| {}).unwrap()
    };
    let limit = Scenario::load(&p).unwrap().robot.motors.expect("the shipped robot has motors").hip;
    let guarded = run(&|_| {});
    assert_eq!(guarded.outcome, biped_sim::Outcome::Completed);
    let e = &guarded.metrics.effort;
    assert!(e.motor_peak <= limit * (1.0 + 1e-12), "{}", e.motor_peak);
    assert!(e.time_at_limit > 0.0, "the step holds a motor at its limit");
    let clipped = run(&|s| s.settings.guard.as_mut().unwrap().motors = false);
    assert!(
        matches!(
            clipped.outcome,
            biped_sim::Outcome::Fell { reason: biped_sim::FallReason::Tipping { .. }, .. }
        ),
        "{}",
        clipped.outcome
    );
    assert!(clipped.metrics.effort.motor_peak <= limit * (1.0 + 1e-12));
    let free = run(&|s| s.robot.motors = None);
    assert_eq!(free.outcome, biped_sim::Outcome::Completed);
    assert!(free.metrics.effort.motor_peak > limit, "{}", free.metrics.effort.motor_peak);
    assert_eq!(free.metrics.effort.time_at_limit, 0.0);
}

/// The run's text lists the landings re-anchored (`capture.step.reanchor`):
/// under 10 N from 2.8 s the step's heel strikes short of its landing and
/// is re-anchored, said with how far off it struck; without the option no
/// such line. Each accepted re-plan it lists says the least vertical force
/// its planned motion needs (`PlanMargins::normal`), and a step change how
/// many of its grid's steps capture and their best full-model margin
/// (`StepSearch::accepted`, `best_zmp`).
#[test]
fn the_table_lists_the_landings_reanchored() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/layer/fuzzy-push-step.ron");
    let table = |reanchor: Option<f64>| {
        let mut s = Scenario::load(&p).unwrap();
        s.disturbances[0].force[0] = 10.0;
        s.disturbances[0].start = 2.8;
        let step = s.settings.replan.as_mut().and_then(|r| r.capture.as_mut()).and_then(|c| c.step.as_mut());
        step.unwrap().reanchor = reanchor;
        biped_study::metrics_table(&s.prepare(&p).unwrap().run(|_| {}).unwrap())
    };
    let with = table(Some(0.002));
    // each accepted re-plan says the least vertical force its motion needs
    let run = {
        let mut s = Scenario::load(&p).unwrap();
        s.disturbances[0].force[0] = 10.0;
        s.disturbances[0].start = 2.8;
        s.prepare(&p).unwrap().run(|_| {}).unwrap()
    };
    // (the table lists the first eight re-plans)
    let shown = run.metrics.replans.iter().take(8);
    let accepted: Vec<_> =
        shown.filter(|r| r.accepted).filter_map(|r| Some((r.margins?, r.search))).collect();
    assert!(!accepted.is_empty());
    let text = biped_study::metrics_table(&run);
    let mut steps = 0;
    for (m, search) in &accepted {
        let full = m.zmp.map_or("no full-model CoP: the ground would pull".into(), |z| {
            format!("{:+.1} mm full-model", z * 1e3)
        });
        // a step change also says how many of the grid's steps capture,
        // and the best full-model margin of them
        let grid = match search {
            Some(s) => {
                steps += 1;
                let best = s.best_zmp.map_or("none with a full-model CoP".into(), |z| {
                    format!("the best full-model margin of them {:+.1} mm", z * 1e3)
                });
                format!("; {} steps of the grid capture, {best}", s.accepted)
            }
            None => String::new(),
        };
        let words = format!("{full}; vertical force down to {:.2} of the weight{grid})", m.normal);
        assert!(text.contains(&words), "{words} in {text}");
    }
    assert_eq!(steps, 1, "the step change among the re-plans listed");
    let line = with.lines().find(|l| l.starts_with("landings re-anchored  at ")).expect("a re-anchor line");
    assert!(line.contains(" mm from the plan's heel") && line.contains(": -"), "{line}");
    assert!(with.contains("step changes  at "), "{with}");
    assert!(!table(None).contains("landings re-anchored"));
}
