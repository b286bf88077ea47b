//! A map's text is computed from its runs: the count of walked cases and
//! the walked values follow the results table.

use biped_study::maps::{map_text, run_map};
use std::path::Path;

#[test]
fn a_maps_text_follows_its_results() {
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/maps/sgn-rate.ron");
    let dir = tempfile::tempdir().unwrap();
    let run = run_map(&spec, dir.path(), Some(1), 2).unwrap();
    let status = run.table.column("status").unwrap();
    let walked: Vec<&Vec<String>> = run.table.rows.iter().filter(|r| r[status] == "completed").collect();
    let text = map_text(&run);
    assert!(text.starts_with(&format!("walks {} of {} cases", walked.len(), run.table.rows.len())), "{text}");
    // the largest error and applied torque of the walks are the table's
    let largest = |name: &str| {
        let c = run.table.column(name).unwrap();
        walked.iter().map(|r| r[c].parse::<f64>().unwrap()).fold(f64::NEG_INFINITY, f64::max)
    };
    if !walked.is_empty() {
        let (e, tau) = (largest("max_error_mrad"), largest("peak_torque_nm"));
        let sig = biped_study::reproduce::sig;
        let clipped: Vec<f64> = {
            let c = run.table.column("at_limit_s").unwrap();
            walked.iter().map(|r| r[c].parse::<f64>().unwrap()).filter(|c| *c > 0.0).collect()
        };
        let clip = match clipped.iter().copied().reduce(f64::max) {
            Some(m) => {
                format!(", {} of them with a motor at its limit for up to {} s", clipped.len(), sig(m))
            }
            None => ", none with a motor at its limit".to_string(),
        };
        let expected = format!(
            "(largest error of those {} mrad, largest applied motor torque {} N m{clip})",
            sig(e),
            sig(tau)
        );
        assert!(text.contains(&expected), "{expected}: {text}");
    }
    // every walked control period is named, and a period where nothing walked is not
    let dt = run.table.column("control_dt").unwrap();
    for r in &run.table.rows {
        let v: f64 = r[dt].parse().unwrap();
        let named = text.contains(&format!("control_dt = {}:", biped_study::reproduce::sig(v)));
        let any = walked.iter().any(|w| w[dt] == r[dt]);
        assert_eq!(named, any, "control_dt {v}: {text}");
    }
}

/// A layered map's "Beyond the paper" line compares it case by case with
/// the same controller's map without the layer, and follows both tables.
#[test]
fn the_beyond_text_follows_both_maps_case_by_case() {
    use biped_study::maps::{Layers, MapRun, beyond_text};
    use biped_study::sweep::Sweep;
    let maps = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/maps");
    let dir = tempfile::tempdir().unwrap();
    // the layer's map, run for real (one cycle)
    let layered = run_map(&maps.join("layer-push-fuzzy.ron"), dir.path(), Some(1), 2).unwrap();
    assert!(layered.layered());
    let walked = |t: &biped_sweep::Table| {
        let s = t.column("status").unwrap();
        t.rows.iter().filter(|r| r[s] == "completed").count()
    };
    let n = walked(&layered.table);
    // the falls by kind count every case that did not walk, and the text names them
    let falls = biped_study::maps::falls(&layered);
    assert_eq!(falls.iter().map(|(_, k)| k).sum::<usize>(), layered.table.rows.len() - n);
    if let Some((kind, k)) = falls.first() {
        assert!(biped_study::maps::map_text(&layered).contains(&format!("the falls: {k} {kind}")));
    }
    // the same cells without the layer: the layer's table with every status
    // set to a fall but the first case's
    let plain_sweep = Sweep::load(&maps.join("push-fuzzy.ron")).unwrap();
    let mut table = layered.table.clone();
    let s = table.column("status").unwrap();
    for (i, r) in table.rows.iter_mut().enumerate() {
        r[s] = if i == 0 { "completed".into() } else { "fell".into() };
    }
    let first_walked = layered.table.rows[0][s] == "completed";
    let plain =
        MapRun { sweep: plain_sweep, gains: layered.gains, table, csv: dir.path().join("push-fuzzy.csv") };
    assert!(!plain.layered());
    // a layered map judges none of the paper's claims; the plain one does
    let mut judged = Vec::new();
    biped_study::claims::judge_maps(&mut judged, std::slice::from_ref(&layered));
    assert!(judged.is_empty(), "{judged:?}");
    biped_study::claims::judge_maps(&mut judged, std::slice::from_ref(&plain));
    assert_eq!(judged.len(), 1);
    // the layer's parameters come from the base scenario
    let r = layered.sweep.base.settings.replan.expect("a push-response layer");
    let k_o = format!("K_o = {} 1/s", biped_study::reproduce::sig(r.bandwidth));
    // a copy of a map run: its spec loaded again, its table and file
    let copy = |r: &MapRun| MapRun {
        sweep: Sweep::load(&r.sweep.path).unwrap(),
        gains: r.gains,
        table: r.table.clone(),
        csv: r.csv.clone(),
    };
    let mut layers = Layers::default();
    let text = beyond_text(&[copy(&layered), copy(&plain)], &mut layers);
    // the line names the layer by its label, the legend spells it out once
    // with the base's parameters, and the plain map has no layer to name
    assert_eq!(layers.len(), 1, "{layers:?}");
    let base = &layered.sweep.base.name;
    assert!(text.contains(&format!(", with layer A (base `{base}`)")), "{text}");
    let legend = layers.legend();
    assert!(
        legend.starts_with("- **layer A** (run by `layer-push-fuzzy`): the push-response layer ("),
        "{legend}"
    );
    assert!(legend.contains(&k_o) && !text.contains(&k_o), "{legend}\n{text}");
    let g = layered.sweep.base.settings.guard.expect("a support guard");
    let margin = format!("predicted CoP {} mm inside", biped_study::reproduce::sig(g.margin * 1e3));
    assert!(legend.contains(&margin), "{legend}");
    assert_eq!(layers.text("A"), Some(biped_study::maps::layer_text(&layered.sweep.base).as_str()));
    assert!(text.starts_with("- **layer-push-fuzzy**"), "{text}");
    let cases = 30;
    assert!(
        text.contains(&format!("on the {cases} cases both maps ran: 1 walked without it, {n} with it")),
        "{text}"
    );
    let lost = if first_walked { "none".to_string() } else { "(force_n = -10, onset_s = 0.2)".to_string() };
    assert!(text.contains(&format!("walked only without it: {lost}.")), "{text}");
    // the same layer with fewer pieces (re-planning alone: no guard, no
    // clock), doctored to walk every case but the last: the layered map is
    // compared with it too, the missing pieces named
    let fewer_sweep = Sweep::load(&maps.join("replan-push-fuzzy.ron")).unwrap();
    assert!(fewer_sweep.base.settings.guard.is_none() && !fewer_sweep.base.settings.events.retime);
    let mut table = layered.table.clone();
    let last = table.rows.len() - 1;
    for (i, r) in table.rows.iter_mut().enumerate() {
        r[s] = if i == last { "fell".into() } else { "completed".into() };
    }
    let fewer = MapRun {
        sweep: fewer_sweep,
        gains: layered.gains,
        table,
        csv: dir.path().join("replan-push-fuzzy.csv"),
    };
    let text = beyond_text(&[layered, plain, fewer], &mut layers);
    // the layer with fewer pieces is another one, labelled next
    assert_eq!(layers.len(), 2, "{layers:?}");
    assert!(text.contains(", with layer B (base `fuzzy-push-replan`)"), "{text}");
    let line = text.lines().find(|l| l.starts_with("- **layer-push-fuzzy**")).unwrap();
    assert!(
        line.contains(&format!(
            "Without the support guard and the contact-timed clock (`replan-push-fuzzy`), on the {cases} cases \
             both maps ran: {} walked without them, {n} with them",
            cases - 1
        )),
        "{line}"
    );
}

/// The table of the scenarios beyond the paper is computed from their runs
/// and files: a changed adaptation gain changes its layer text, and the
/// final â is the run's.
#[test]
fn the_beyond_table_follows_the_runs_and_the_files() {
    use biped_study::Scenario;
    use biped_study::claims::Gains;
    use biped_study::maps::Layers;
    use biped_study::reproduce::{Overrides, beyond_table, run_tagged, sig};
    let beyond = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/beyond");
    let path = beyond.join("robust-real-heavy.ron");
    let s = Scenario::load(&path).unwrap();
    let mut changed = s.clone();
    changed.adaptation.as_mut().unwrap().gain *= 2.0;
    let runs = run_tagged(
        &[(path.clone(), s.clone(), Gains::Default), (path, changed, Gains::Default)],
        Overrides { cycles: Some(1), ..Overrides::default() },
        false,
    )
    .unwrap();
    let mut layers = Layers::default();
    let table = beyond_table(&runs, &mut layers);
    let rows: Vec<&str> = table.lines().skip(2).collect();
    assert_eq!(rows.len(), 2, "{table}");
    // two gains, two layers: each row names its own, whose text has its gain
    assert_eq!(layers.len(), 2, "{layers:?}");
    for ((row, run), label) in rows.iter().zip(&runs).zip(["A", "B"]) {
        let a = run.report.model_scale.expect("an adapted scale");
        assert!(row.ends_with(&format!("| {} |", sig(a))), "{row}");
        let gain = run.scenario.adaptation.unwrap().gain;
        assert!(row.contains(&format!("| layer {label} |")), "{row}");
        assert!(layers.text(label).unwrap().contains(&format!("γ = {}", sig(gain))), "{layers:?}");
        assert!(row.contains(&run.report.outcome.to_string()), "{row}");
    }
    assert_ne!(rows[0], rows[1]);
}

/// The step adjustment's beyond row is computed from its run and file: a
/// changed step setting changes its layer text, and the step change the
/// row lists is the run's.
#[test]
fn the_step_adjustments_row_follows_its_run_and_file() {
    use biped_study::Scenario;
    use biped_study::claims::Gains;
    use biped_study::maps::Layers;
    use biped_study::reproduce::{Overrides, beyond_table, run_tagged, sig};
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/beyond/robust-push-step.ron");
    let s = Scenario::load(&path).unwrap();
    let mut changed = s.clone();
    if let Some(st) =
        changed.settings.replan.as_mut().and_then(|r| r.capture.as_mut()).and_then(|c| c.step.as_mut())
    {
        st.max_shift = 0.2;
        st.lift = 0.1;
    }
    let runs = run_tagged(
        &[(path.clone(), s, Gains::Default), (path, changed, Gains::Default)],
        Overrides::default(),
        false,
    )
    .unwrap();
    let mut layers = Layers::default();
    let table = beyond_table(&runs, &mut layers);
    let rows: Vec<&str> = table.lines().skip(2).collect();
    assert_eq!(rows.len(), 2, "{table}");
    for ((row, run), label) in rows.iter().zip(&runs).zip(["A", "B"]) {
        let st = run.scenario.settings.replan.and_then(|r| r.capture).and_then(|c| c.step).unwrap();
        assert!(row.contains(&format!("| layer {label} |")), "{row}");
        let text = layers.text(label).unwrap();
        assert!(text.contains(&format!("within ±{} mm", sig(st.max_shift * 1e3))), "{text}");
        assert!(text.contains(&format!("at least {} × |shift|", sig(st.lift))), "{text}");
        let taken: Vec<_> = run.report.metrics.replans.iter().filter_map(|r| r.step).collect();
        assert_eq!(taken.len(), 1, "{row}");
        assert!(
            row.contains(&format!(
                "the heel strike moved from {} s to {} s on the plan's clock",
                sig(taken[0].planned),
                sig(taken[0].landing)
            )),
            "{row}"
        );
        // the step change's time: the run's, and the plan's where the
        // contact-timed clock moved it
        let at = run.report.metrics.replans.iter().find(|r| r.step.is_some()).unwrap();
        let when = if at.t == at.run_t {
            format!("a step change at {} s:", sig(at.run_t))
        } else {
            format!("a step change at {} s (the plan's clock at {} s):", sig(at.run_t), sig(at.t))
        };
        assert!(row.contains(&when), "{row}");
        assert!(row.contains(&format!("{} mm further", sig(taken[0].shift * 1e3))), "{row}");
        assert!(row.contains("| completed |"), "{row}");
    }
    assert_ne!(rows[0], rows[1]);
}

/// A step-adjustment map says why its falls were not saved by a step, from
/// its results' step columns and its base's `min_margin`: a changed table
/// or a changed fixture changes the text.
#[test]
fn a_step_maps_text_says_why_its_steps_were_lost() {
    use biped_study::sweep::Sweep;
    let maps = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/maps");
    let load = |name: &str| Sweep::load(&maps.join(name)).unwrap();
    // (status, searches, taken, best margin [mm], out of reach)
    let columns = ["status", "step_searches", "steps_taken", "step_best_margin_mm", "step_out_of_reach"];
    let cases: [&[&str]; 5] = [
        &["completed", "3", "1", "-2.5", "0"],
        &["fell at 0.8 s: missed contact", "0", "0", "NaN", "0"],
        &["fell at 1.8 s: runaway of theta4", "51", "0", "3.5", "1"],
        &["fell at 2.3 s: runaway of theta4", "46", "0", "-39.5", "0"],
        &["fell at 1.1 s: tipping", "1", "1", "NaN", "0"],
    ];
    let table = pushed_table("30", &columns, &cases);
    let col = |name: &str| table.column(name).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let run = |sweep: Sweep, table: biped_sweep::Table| {
        map_run(sweep, table, dir.path().join("step-push-fuzzy.csv"))
    };
    let text = map_text(&run(load("step-push-fuzzy.ron"), table.clone()));
    let want = "of the 4 falls, 1 without a step search, 2 after refused step searches only (their best \
                candidate's planned CoP from -39.5 to 3.50 mm inside the support, short of the 10.0 mm asked; the \
                closest (force_n = 30, onset_s = 1); 1 of \
                them with candidates out of the legs' reach), 1 after a step taken";
    assert!(text.contains(want), "{text}");
    // the results change the text
    let mut other = table.clone();
    other.rows[2][col("step_out_of_reach")] = "0".into();
    assert!(
        map_text(&run(load("step-push-fuzzy.ron"), other))
            .contains("; 0 of them with candidates out of the legs' reach")
    );
    // the fixture changes the text
    let mut changed = load("step-push-fuzzy.ron");
    let step =
        changed.base.settings.replan.as_mut().and_then(|r| r.capture.as_mut()).and_then(|c| c.step.as_mut());
    step.unwrap().min_margin = 0.02;
    assert!(map_text(&run(changed, table.clone())).contains("short of the 20.0 mm asked"));
    // a map without step adjustment says nothing of steps
    assert!(!map_text(&run(load("capture-push-fuzzy.ron"), table)).contains("step search"));
}

/// A step-adjustment map says what its steps asked of the whole body, from
/// the results' `step_zmp_margin_mm`, `step_min_normal` and
/// `step_capture_zmp_mm` (walks and falls apart) and its base's
/// `min_margin`: a changed table or fixture
/// changes the text; a map without a step taken, or without step
/// adjustment, says nothing of it.
#[test]
fn a_step_maps_text_says_what_its_steps_asked_of_the_whole_body() {
    use biped_study::sweep::Sweep;
    let maps = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/maps");
    let load = |name: &str| Sweep::load(&maps.join(name)).unwrap();
    // (status, least full-model margin of the steps taken [mm], least
    // planned vertical force [weight], best full-model margin of every
    // step the searches accepted [mm]; −inf: a plan that needs the ground
    // to pull)
    let cases: [&[&str]; 6] = [
        &["completed", "-5976", "0.004", "-40"],
        &["completed", "-120", "0.61", "3.5"],
        &["completed", "NaN", "NaN", "NaN"],
        &["fell at 1.6 s: missed contact", "-3220", "0.02", "-25"],
        &["fell at 1.1 s: tipping", "NaN", "NaN", "NaN"],
        &["fell at 2.0 s: missed contact", "-inf", "-0.05", "-inf"],
    ];
    let columns = ["status", "step_zmp_margin_mm", "step_min_normal", "step_capture_zmp_mm"];
    let table = pushed_table("20", &columns, &cases);
    let col = |name: &str| table.column(name).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let run = |sweep: Sweep, table: biped_sweep::Table| {
        map_run(sweep, table, dir.path().join("step-push-fuzzy.csv"))
    };
    let text = map_text(&run(load("step-push-fuzzy.ron"), table.clone()));
    let want = "the steps taken planned a full-model centre of pressure (the reference's multibody ZMP and the \
                push's shift) whose least margin in the support was, in the cases with a step, 2 walks from \
                -5976 to -120 mm; 2 falls from −∞ to -3220 mm (negative: outside), and a least vertical \
                ground force of 2 walks from 0.00400 to 0.610; 2 falls from -0.0500 to 0.0200 of the weight \
                (where it nears zero the margin is a moment over a vanishing force, metres outside: a plan \
                lifting the robot off the floor; 1 of the 4 asked the ground to pull), where the search asked \
                the pendulum's centre of pressure for 10.0 mm inside; of every step the searches accepted \
                (the whole grid's, not only those taken), the best full-model margin was, per case, 2 walks \
                from -40.0 to 3.50 mm; 2 falls from −∞ to -25.0 mm (1 of the 4 cases had one inside the \
                support: a step that captures and that the whole body could follow)";
    assert!(text.contains(want), "{text}");
    // the results change the text
    let mut other = table.clone();
    other.rows[1][col("step_zmp_margin_mm")] = "NaN".into();
    other.rows[1][col("step_min_normal")] = "NaN".into();
    other.rows[5][col("step_min_normal")] = "0.3".into();
    let text = map_text(&run(load("step-push-fuzzy.ron"), other));
    assert!(text.contains("1 walk -5976 mm; 2 falls from −∞ to -3220 mm"), "{text}");
    assert!(text.contains("of 1 walk 0.00400; 2 falls from 0.0200 to 0.300 of the weight"), "{text}");
    assert!(text.contains("0 of the 3 asked the ground to pull"), "{text}");
    let mut other = table.clone();
    other.rows[1][col("step_capture_zmp_mm")] = "-1".into();
    let text = map_text(&run(load("step-push-fuzzy.ron"), other));
    assert!(text.contains("2 walks from -40.0 to -1.00 mm; 2 falls"), "{text}");
    assert!(text.contains("(0 of the 4 cases had one inside the support"), "{text}");
    // the fixture changes the text
    let mut changed = load("step-push-fuzzy.ron");
    let step =
        changed.base.settings.replan.as_mut().and_then(|r| r.capture.as_mut()).and_then(|c| c.step.as_mut());
    step.unwrap().min_margin = 0.02;
    assert!(map_text(&run(changed, table.clone())).contains("centre of pressure for 20.0 mm inside"));
    // no step taken, or no step adjustment: nothing said
    let mut none = table.clone();
    for r in &mut none.rows {
        r[col("step_zmp_margin_mm")] = "NaN".into();
    }
    assert!(!map_text(&run(load("step-push-fuzzy.ron"), none)).contains("full-model centre of pressure"));
    assert!(!map_text(&run(load("capture-push-fuzzy.ron"), table)).contains("full-model centre of pressure"));
}

/// A map with re-planning says which walks were re-planned with the
/// planned CoP outside the support, from the results' `replan_min_margin_mm`:
/// a changed table changes the text; a map without re-planning says nothing.
#[test]
fn a_layered_maps_text_says_which_walks_were_planned_outside_the_support() {
    use biped_study::sweep::Sweep;
    let maps = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/maps");
    let load = |name: &str| Sweep::load(&maps.join(name)).unwrap();
    // (status, least planned margin [mm])
    let cases: [&[&str]; 5] = [
        &["completed", "-49.5"],
        &["completed", "12.5"],
        &["completed", "NaN"],
        &["completed", "-7.25"],
        &["fell at 1.1 s: tipping", "-80"],
    ];
    let table = pushed_table("20", &["status", "replan_min_margin_mm"], &cases);
    let col = |name: &str| table.column(name).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let run = |sweep: Sweep, table: biped_sweep::Table| {
        map_run(sweep, table, dir.path().join("layer-push-fuzzy.csv"))
    };
    let text = map_text(&run(load("layer-push-fuzzy.ron"), table.clone()));
    let want = "2 of the 4 walks were re-planned with the planned CoP outside the support (by up to 49.5 mm)";
    assert!(text.contains(want), "{text}");
    let mut one = table.clone();
    one.rows[3][col("replan_min_margin_mm")] = "3".into();
    let text = map_text(&run(load("layer-push-fuzzy.ron"), one));
    assert!(text.contains("1 of the 4 walks was re-planned with the planned CoP outside"), "{text}");
    let mut inside = table.clone();
    for r in &mut inside.rows {
        r[col("replan_min_margin_mm")] = "3".into();
    }
    let text = map_text(&run(load("layer-push-fuzzy.ron"), inside));
    assert!(text.contains("every walk's re-plans kept the planned CoP inside the support"), "{text}");
    assert!(!map_text(&run(load("push-fuzzy.ron"), table)).contains("planned CoP"));
}

/// Maps compare case by case only on the same robot: a pushed map on the
/// robot twice as heavy is not compared with the exact robot's map of the
/// same axes (it is once its base's model error is the same), and a map
/// whose axis sets the model error compares whatever its base's value.
#[test]
fn maps_on_another_robot_are_not_compared_case_by_case() {
    use biped_study::sweep::Sweep;
    let maps = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/maps");
    let load = |name: &str| Sweep::load(&maps.join(name)).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let table = pushed_table("20", &["status"], &[&["completed"], &["fell at 1.0 s: tipping"]]);
    let run =
        |sweep: Sweep, name: &str| map_run(sweep, table.clone(), dir.path().join(format!("{name}.csv")));
    let exact = run(load("step-push-fuzzy.ron"), "step-push-fuzzy");
    let heavy = run(load("step-push-real-heavy-fuzzy.ron"), "step-push-real-heavy-fuzzy");
    let text = biped_study::maps::beyond_text(&[heavy, exact], &mut Default::default());
    let line = text.lines().find(|l| l.contains("**step-push-real-heavy-fuzzy**")).unwrap();
    assert!(!line.contains("(`step-push-fuzzy`)"), "{line}");
    // the same robot: compared
    let mut same = load("step-push-real-heavy-fuzzy.ron");
    same.base.uncertainty = biped_sim::Uncertainty::default();
    let exact = run(load("step-push-fuzzy.ron"), "step-push-fuzzy");
    let text = biped_study::maps::beyond_text(
        &[run(same, "step-push-real-heavy-fuzzy"), exact],
        &mut Default::default(),
    );
    let line = text.lines().find(|l| l.contains("**step-push-real-heavy-fuzzy**")).unwrap();
    assert!(
        line.contains("Without the scale identification and the adaptation (`step-push-fuzzy`)"),
        "{line}"
    );
    // an axis over the model error: the base's value does not matter
    let header = results_header(&["uncertainty_all"]);
    let model = |name: &str, value: &str| {
        let mut r = vec!["0".to_owned(); header.len()];
        r[2] = value.into();
        r[3] = "completed".into();
        let t = biped_sweep::Table { header: header.clone(), rows: vec![r] };
        map_run(load(&format!("{name}.ron")), t, dir.path().join(format!("{name}.csv")))
    };
    let text = biped_study::maps::beyond_text(
        &[model("layer-model-fuzzy", "0.5"), model("model-error-fuzzy", "0.5")],
        &mut Default::default(),
    );
    assert!(text.contains("Without the layer (`model-error-fuzzy`)"), "{text}");
    // maps without a case in common are not compared
    let text = biped_study::maps::beyond_text(
        &[model("layer-model-fuzzy", "0.5"), model("model-error-fuzzy", "0.25")],
        &mut Default::default(),
    );
    assert!(!text.contains("(`model-error-fuzzy`)"), "{text}");
}

/// The table of the layered maps follows the runs: each map's walks and,
/// on the cases both ran, the walks of the same controller's map without
/// the layer and of the one with fewer pieces; a changed result changes
/// the row, and a map without a layer has no row.
#[test]
fn the_beyond_summary_counts_each_maps_walks_and_its_comparisons() {
    use biped_study::maps::beyond_summary;
    use biped_study::sweep::Sweep;
    let maps = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/maps");
    let load = |name: &str| Sweep::load(&maps.join(name)).unwrap();
    let dir = tempfile::tempdir().unwrap();
    const WALKED: [&str; 1] = ["completed"];
    const FELL: [&str; 1] = ["fell at 1.0 s: tipping"];
    let table = |walks: [bool; 4]| {
        let cases: Vec<&[&str]> = walks.iter().map(|w| if *w { &WALKED[..] } else { &FELL[..] }).collect();
        pushed_table("20", &["status"], &cases)
    };
    let run = |name: &str, walks: [bool; 4]| {
        map_run(load(&format!("{name}.ron")), table(walks), dir.path().join(format!("{name}.csv")))
    };
    let runs = |step: [bool; 4]| {
        [
            run("step-push-fuzzy", step),
            run("push-fuzzy", [true, false, false, false]),
            run("capture-push-fuzzy", [true, true, false, false]),
        ]
    };
    let mut layers = biped_study::maps::Layers::default();
    let text = beyond_summary(&runs([true, true, false, true]), &mut layers);
    let row = |name: &str| {
        text.lines().find(|l| l.starts_with(&format!("| `{name}` |"))).map(str::to_owned).unwrap_or_default()
    };
    let step = row("step-push-fuzzy");
    assert!(
        step.ends_with(
            "| 3 of 4 | 1 of 4 (`push-fuzzy`) | 2 of 4 without the step adjustment (`capture-push-fuzzy`) |"
        ),
        "{text}"
    );
    assert!(
        step.contains(
            "| A: re-planning, capture-point feedback, step adjustment, support guard, contact-timed clock |"
        ),
        "{step}"
    );
    // the map with fewer pieces has its own row, with nothing smaller to compare with
    assert!(row("capture-push-fuzzy").ends_with("| 2 of 4 | 1 of 4 (`push-fuzzy`) | — |"), "{text}");
    assert_eq!(row("push-fuzzy"), "", "{text}");
    // a changed result changes the row
    // the same layers again: the same labels
    let text = beyond_summary(&runs([false, true, false, true]), &mut layers);
    assert_eq!(layers.len(), 2, "{layers:?}");
    assert!(
        row("capture-push-fuzzy").contains("| B: re-planning, capture-point feedback, support guard"),
        "{text}"
    );
    assert!(text.contains("| 2 of 4 | 1 of 4 (`push-fuzzy`) | 2 of 4 without the step adjustment"), "{text}");
    // no layered map: no table
    assert_eq!(beyond_summary(&[run("push-fuzzy", [true; 4])], &mut layers), "");
    assert_eq!(layers.len(), 2, "{layers:?}");
}

/// A map over three axes lists, for each combination of the first two,
/// the values of the last that walked (the swing-clearance map).
#[test]
fn a_three_axis_maps_text_lists_the_last_axis_walked_at_each_of_the_others() {
    use biped_study::maps::MapRun;
    use biped_study::sweep::Sweep;
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/maps/step-lift-fuzzy.ron");
    let sweep = Sweep::load(&spec).unwrap();
    assert_eq!(sweep.spec.param_columns(), ["force_n", "onset_s", "lift"]);
    let header = results_header(&["force_n", "onset_s", "lift"]);
    let width = header.len();
    let mut rows = Vec::new();
    for (force, onset, walks) in [("10", "2.8", [false, true, true, false]), ("20", "2", [false; 4])] {
        for (lift, w) in ["0", "0.1", "0.2", "0.3"].iter().zip(walks) {
            let mut r = vec!["0".to_owned(); width];
            r[2] = force.into();
            r[3] = onset.into();
            r[4] = (*lift).into();
            r[5] = if w { "completed".into() } else { "fell at 3 s: missed contact".into() };
            rows.push(r);
        }
    }
    let dir = tempfile::tempdir().unwrap();
    let run = MapRun {
        sweep,
        gains: biped_study::claims::Gains::Default,
        table: biped_sweep::Table { header, rows },
        csv: dir.path().join("step-lift-fuzzy.csv"),
    };
    let text = map_text(&run);
    assert!(text.starts_with("walks 2 of 8 cases"), "{text}");
    assert!(
        text.contains("; walked at force_n = 10.0, onset_s = 2.80: lift = 0.100…0.200 (nowhere else)"),
        "{text}"
    );
    // (the falls' bounds name their cases later in the text)
    let walked = text.split("(nowhere else)").next().unwrap();
    assert!(!walked.contains("force_n = 20.0, onset_s"), "{text}");
}

/// A pushed map says which of its falls the plan's pendulum cannot
/// capture and whether a walk is beyond it, from its results' capture
/// columns: a step map from the bound with its grid's best step, a map
/// without step adjustment from the bound in place, and both which falls
/// a step within reach and flat feet in the double supports would
/// capture; a changed table or a changed fixture changes the text.
#[test]
fn a_pushed_maps_text_says_which_falls_the_pendulum_cannot_capture() {
    use biped_study::maps::MapRun;
    use biped_study::sweep::Sweep;
    let maps = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/maps");
    let load = |name: &str| Sweep::load(&maps.join(name)).unwrap();
    let header = results_header(&["force_n", "onset_s"]);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    // (force, onset, status, in place [mm], with a step [mm])
    let cases = [
        ("10", "0.2", "completed", "-12.5", "9.9"),
        ("30", "0.7", "fell at 1.8 s: runaway of theta4", "-32.6", "81.3"),
        ("30", "2.8", "fell at 3.5 s: runaway of theta4", "-142", "-8.3"),
        ("-10", "0.2", "fell at 0.8 s: missed contact", "-35.5", "-25.3"),
        ("5", "1.3", "completed", "94.6", "97.0"),
    ];
    let rows: Vec<Vec<String>> = cases
        .iter()
        .map(|(force, onset, status, in_place, step)| {
            let mut r = vec!["0".to_owned(); header.len()];
            r[col("force_n")] = (*force).into();
            r[col("onset_s")] = (*onset).into();
            r[col("status")] = (*status).into();
            r[col("capture_mm")] = (*in_place).into();
            r[col("step_capture_mm")] = (*step).into();
            r
        })
        .collect();
    let mut table = biped_sweep::Table { header: header.clone(), rows };
    let dir = tempfile::tempdir().unwrap();
    let run = |sweep: Sweep, table: biped_sweep::Table| MapRun {
        sweep,
        gains: biped_study::claims::Gains::Default,
        table,
        csv: dir.path().join("map.csv"),
    };
    // with a step anywhere in reach every fall but the first is captured;
    // in place on flat feet only the double support's
    for (i, (v, f)) in
        [("106", "150"), ("151", "-20"), ("206", "-30"), ("-10.5", "90"), ("102", "140")].iter().enumerate()
    {
        let mut t = table.rows[i].clone();
        t[col("reach_capture_mm")] = (*v).into();
        t[col("flat_capture_mm")] = (*f).into();
        table.rows[i] = t;
    }
    let step = map_text(&run(load("step-push-fuzzy.ron"), table.clone()));
    let flat = "; in place, with both feet flat in every double support instead (from the rear heel to the \
                front toe: a contact mode the plan does not have), it captures 1 of the 3 falls (force_n = \
                -10.0: onset_s = 0.200)";
    assert!(step.contains(flat), "{step}");
    let mut wider = table.clone();
    wider.rows[1][col("flat_capture_mm")] = "5".into();
    assert!(
        map_text(&run(load("step-push-fuzzy.ron"), wider.clone())).contains("it captures 2 of the 3 falls")
    );
    wider.rows[1][col("flat_capture_mm")] = "-5".into();
    wider.rows[3][col("flat_capture_mm")] = "-1".into();
    assert!(map_text(&run(load("step-push-fuzzy.ron"), wider)).contains("it captures none of the 3 falls"));
    let reach = "; with any one step within the legs' reach instead (the swing foot lifting at the onset and \
                 landing from 0.150 s after it on), it cannot capture 1 of the 3 falls (force_n = -10.0: \
                 onset_s = 0.200)";
    assert!(step.contains(reach), "{step}");
    let want = "the plan's pendulum, its centre of pressure anywhere in the support from the onset on and one \
                step of the grid decided at the onset (at the lift-off in a double support), cannot capture 2 of \
                the 3 falls (force_n = -10.0: onset_s = 0.200; force_n = 30.0: onset_s = 2.80) and captures the \
                other 1; no walk is beyond it";
    assert!(step.contains(want), "{step}");
    // in place (the same table, a map without step adjustment): every fall
    // is out, and the walk at 10 N from 0.2 s is beyond it
    let in_place = map_text(&run(load("capture-push-fuzzy.ron"), table.clone()));
    let want = "the plan's pendulum, its centre of pressure anywhere in the support from the onset on and the \
                plan's footholds and timing, cannot capture any of the 3 falls (force_n = -10.0: onset_s = 0.200; \
                force_n = 30.0: onset_s = 0.700, 2.80); 1 walk is beyond it \
                (force_n = 10.0: onset_s = 0.200)";
    assert!(in_place.contains(want), "{in_place}");
    // the results change the text
    let mut other = table.clone();
    other.rows[2][col("step_capture_mm")] = "4.0".into();
    other.rows[3][col("step_capture_mm")] = "1.0".into();
    let all = map_text(&run(load("step-push-fuzzy.ron"), other.clone()));
    assert!(all.contains("one step of the grid decided at the onset (at the lift-off in a double support), captures all 3 falls; no walk"), "{all}");
    other.rows[0][col("step_capture_mm")] = "-1.0".into();
    assert!(
        map_text(&run(load("step-push-fuzzy.ron"), other))
            .contains("; 1 walk is beyond it (force_n = 10.0: onset_s = 0.200)")
    );
    // the grid's earliest landing is the reach bound's too (the fixture changes the text)
    let mut later = load("step-push-fuzzy.ron");
    let grid =
        later.base.settings.replan.as_mut().and_then(|r| r.capture.as_mut()).and_then(|c| c.step.as_mut());
    grid.unwrap().earliest = 0.2;
    assert!(map_text(&run(later, table.clone())).contains("landing from 0.200 s after it on"));
    // a grid that lifts early in a double support says so
    let mut lifting = load("step-push-fuzzy.ron");
    let grid =
        lifting.base.settings.replan.as_mut().and_then(|r| r.capture.as_mut()).and_then(|c| c.step.as_mut());
    grid.unwrap().lift_after = 0.05;
    assert!(map_text(&run(lifting, table.clone())).contains(
        "(in a double support at the lift-off, or lifting 0.0500 s after the onset), cannot capture"
    ));
    // without the bound's values (no push of the kind) nothing is said
    let mut none = table;
    for r in &mut none.rows {
        r[col("capture_mm")] = "NaN".into();
        r[col("step_capture_mm")] = "NaN".into();
        r[col("reach_capture_mm")] = "NaN".into();
    }
    // (the steps' text names the pendulum's centre of pressure; the bound's starts so)
    assert!(!map_text(&run(load("step-push-fuzzy.ron"), none)).contains("the plan's pendulum"));
}

/// The sweep's capture columns come from the case's plan, push and grid:
/// 20 N from 1.3 s is out in place, in with the grid's best step and
/// further in with a step anywhere within reach, and a grid of shorter
/// shifts (a changed fixture) captures less.
#[test]
fn a_cases_capture_columns_follow_its_push_and_its_step_grid() {
    use biped_study::sweep::Sweep;
    let maps = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/maps");
    let mut sweep = Sweep::load(&maps.join("step-push-fuzzy.ron")).unwrap();
    let columns = Sweep::columns();
    let at = |name: &str| columns.iter().position(|c| c == name).unwrap();
    let case = biped_sweep::Case::new(
        0,
        vec![
            ("disturbances[0].force[0]".into(), serde_json::Value::from(20.0)),
            ("disturbances[0].start".into(), serde_json::Value::from(1.3)),
        ],
    );
    let r = sweep.run_case(&case);
    let (in_place, step) = (r.values[at("capture_mm")], r.values[at("step_capture_mm")]);
    assert!(in_place < 0.0 && step > 0.0, "{in_place} {step}");
    // a step anywhere within the legs' reach does better than the grid's,
    // and flat feet in the double supports no worse than the plan's in place
    assert!(r.values[at("reach_capture_mm")] > step, "{:?}", r.values);
    assert!(r.values[at("flat_capture_mm")] >= in_place, "{:?}", r.values);
    let grid = sweep
        .base
        .settings
        .replan
        .as_mut()
        .and_then(|r| r.capture.as_mut())
        .and_then(|c| c.step.as_mut())
        .unwrap();
    grid.max_shift = 0.05;
    let shorter = sweep.run_case(&case).values[at("step_capture_mm")];
    assert!(shorter < step && r.values[at("capture_mm")] == in_place, "{shorter} vs {step}");
}

/// A pushed two-axis map's summary figure has a panel of its pushes'
/// capture bound (the grid's best step for a step map, in place
/// otherwise) and one of the bound on flat feet in the double supports;
/// without the bounds' values it has none.
#[test]
fn a_pushed_maps_figure_shows_the_capture_bound() {
    use biped_study::sweep::{Sweep, summary_figure};
    let maps = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/maps");
    let sweep = Sweep::load(&maps.join("step-push-fuzzy.ron")).unwrap();
    let header = results_header(&["force_n", "onset_s"]);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let mut rows = Vec::new();
    for (i, (force, onset)) in [("10", "0.2"), ("30", "0.2"), ("10", "2.8"), ("30", "2.8")].iter().enumerate()
    {
        let mut r = vec!["1".to_owned(); header.len()];
        r[col("force_n")] = (*force).into();
        r[col("onset_s")] = (*onset).into();
        r[col("status")] = if i % 2 == 0 { "completed".into() } else { "fell at 1 s: tipping".into() };
        r[col("capture_mm")] = "-20".into();
        r[col("step_capture_mm")] = format!("{}", 10.0 - 30.0 * i as f64);
        rows.push(r);
    }
    let table = biped_sweep::Table { header: header.clone(), rows };
    let svg = summary_figure(&sweep, &table).unwrap().to_svg();
    assert!(svg.contains("capture bound, grid step [mm]"), "no bound panel");
    // the bound on flat feet in the double supports beside it
    assert!(svg.contains("capture bound on flat feet [mm]"), "no flat-feet panel");
    let mut in_place = table.clone();
    for r in &mut in_place.rows {
        r[col("step_capture_mm")] = "NaN".into();
    }
    let svg = summary_figure(&sweep, &in_place).unwrap().to_svg();
    assert!(svg.contains("capture bound in place [mm]") && !svg.contains("one step of the grid"));
    let mut none = in_place;
    for r in &mut none.rows {
        r[col("capture_mm")] = "NaN".into();
    }
    let svg = summary_figure(&sweep, &none).unwrap().to_svg();
    assert!(svg.contains("capture bound on flat feet") && !svg.contains("capture bound in place"));
    for r in &mut none.rows {
        r[col("flat_capture_mm")] = "NaN".into();
    }
    assert!(!summary_figure(&sweep, &none).unwrap().to_svg().contains("capture bound"));
}

/// A map's figure is titled with its results' name and its gains: the
/// default and the tuned variant of one map differ in their titles.
#[test]
fn a_maps_figure_title_names_its_variant() {
    use biped_study::claims::Gains;
    use biped_study::sweep::Sweep;
    let maps = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/maps");
    let sweep = Sweep::load(&maps.join("step-push-fuzzy.ron")).unwrap();
    let table = pushed_table("10", &["status"], &[&["completed"], &["fell at 1 s: tipping"]]);
    let plain = map_run(sweep, table.clone(), "out/step-push-fuzzy.csv".into());
    let tuned = biped_study::maps::MapRun {
        sweep: Sweep::load(&maps.join("step-push-fuzzy.ron")).unwrap(),
        gains: Gains::Tuned,
        table,
        csv: "out/step-push-fuzzy-tuned.csv".into(),
    };
    let (a, b) = (plain.figure().unwrap(), tuned.figure().unwrap());
    assert_eq!(a.title, "map step-push-fuzzy (default gains)");
    assert_eq!(b.title, "map step-push-fuzzy-tuned (tuned gains)");
    assert!(b.to_svg().contains("step-push-fuzzy-tuned (tuned gains)"));
}

/// A map's results header: case, id, the parameters, status, the metrics.
/// A results table of a `force_n` × `onset_s` map: case `i` at `force` and
/// onset `0.5 i`, each of `columns` set to the case's value, the rest 0.
fn pushed_table(force: &str, columns: &[&str], cases: &[&[&str]]) -> biped_sweep::Table {
    let header = results_header(&["force_n", "onset_s"]);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let rows = cases
        .iter()
        .enumerate()
        .map(|(i, values)| {
            let mut r = vec!["0".to_owned(); header.len()];
            r[col("force_n")] = force.into();
            r[col("onset_s")] = format!("{}", 0.5 * i as f64);
            for (c, v) in columns.iter().zip(values.iter()) {
                r[col(c)] = (*v).into();
            }
            r
        })
        .collect();
    biped_sweep::Table { header, rows }
}

/// A default-gains map run of `sweep` with results `table` (written to `csv`).
fn map_run(
    sweep: biped_study::sweep::Sweep,
    table: biped_sweep::Table,
    csv: std::path::PathBuf,
) -> biped_study::maps::MapRun {
    biped_study::maps::MapRun { sweep, gains: biped_study::claims::Gains::Default, table, csv }
}

fn results_header(params: &[&str]) -> Vec<String> {
    let head = ["case", "id"].iter().chain(params).chain(&["status"]).map(|s| (*s).to_owned());
    head.chain(biped_study::sweep::Sweep::columns()).collect()
}

/// A push map over force × onset says, per direction, up to which force
/// every onset walked, the next force and where it did not, and the
/// largest force walked anywhere: a changed table or a changed fixture
/// changes the text; a map over another parameter, or over three, says
/// nothing of it.
#[test]
fn a_push_maps_text_says_up_to_which_force_every_onset_walked() {
    use biped_study::sweep::Sweep;
    let maps = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/maps");
    let load = |name: &str| Sweep::load(&maps.join(name)).unwrap();
    let header = results_header(&["force_n", "onset_s"]);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    // what falls: (force, onset)
    let falls = [("-5", "0.1"), ("-5", "3.1"), ("10", "3.1"), ("20", "0.1"), ("20", "3.1")];
    let mut rows = Vec::new();
    for force in ["-5", "-2.5", "2.5", "5", "10", "20"] {
        for onset in ["0.1", "1.1", "3.1"] {
            let mut r = vec!["0".to_owned(); header.len()];
            r[col("force_n")] = force.into();
            r[col("onset_s")] = onset.into();
            let fell = falls.contains(&(force, onset));
            r[col("status")] = if fell { "fell at 3.6 s: tipping".into() } else { "completed".into() };
            rows.push(r);
        }
    }
    let table = biped_sweep::Table { header: header.clone(), rows };
    let dir = tempfile::tempdir().unwrap();
    let run = |sweep: Sweep, table: biped_sweep::Table| {
        map_run(sweep, table, dir.path().join("envelope-push-fuzzy.csv"))
    };
    let text = map_text(&run(load("envelope-push-fuzzy.ron"), table.clone()));
    let want = "forward pushes: every one up to 5.00 N walked at every onset_s of the map, 10.0 N not at \
                onset_s = 3.10; the largest walked, 20.0 N, at onset_s = 1.10; backward pushes: every one up \
                to 2.50 N walked at every onset_s of the map, 5.00 N not at onset_s = 0.100, 3.10";
    assert!(text.contains(want), "{text}");
    // the results change the text: 2.5 N now falls at 1.1 s, 10 N walks everywhere
    let mut other = table.clone();
    let at = |t: &biped_sweep::Table, f: &str, o: &str| {
        t.rows.iter().position(|r| r[col("force_n")] == f && r[col("onset_s")] == o).unwrap()
    };
    let (i, j) = (at(&other, "2.5", "1.1"), at(&other, "10", "3.1"));
    other.rows[i][col("status")] = "fell at 2 s: runaway of theta4".into();
    other.rows[j][col("status")] = "completed".into();
    let text = map_text(&run(load("envelope-push-fuzzy.ron"), other.clone()));
    assert!(
        text.contains(
            "forward pushes: none walked at every onset_s of the map, 2.50 N not at onset_s = 1.10; the \
             largest walked, 20.0 N, at onset_s = 1.10"
        ),
        "{text}"
    );
    // every force of a direction walked everywhere
    for r in &mut other.rows {
        r[col("status")] = "completed".into();
    }
    let text = map_text(&run(load("envelope-push-fuzzy.ron"), other.clone()));
    assert!(
        text.contains("forward pushes: every one (up to 20.0 N) walked at every onset_s of the map"),
        "{text}"
    );
    // nothing walked
    for r in &mut other.rows {
        r[col("status")] = "fell at 1 s: tipping".into();
    }
    let text = map_text(&run(load("envelope-push-fuzzy.ron"), other));
    assert!(text.contains("forward pushes: none walked; backward pushes: none walked"), "{text}");
    // the fixture changes the text: an axis that is not the push force
    let mut changed = load("envelope-push-fuzzy.ron");
    changed.spec.axes[0].path = "disturbances[0].force[1]".into();
    assert!(!map_text(&run(changed, table.clone())).contains("pushes:"));
    // and a map over other parameters says nothing of it
    assert!(!map_text(&run(load("sgn-rate.ron"), table)).contains("pushes:"));
}

/// The layer's words follow the step settings of the file: the at-once
/// horizon and the double support's lift-off are named with their values,
/// and only when they are on.
#[test]
fn the_layer_text_names_the_step_triggers_with_their_values() {
    use biped_study::Scenario;
    use biped_study::maps::layer_text;
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/layer/fuzzy-push-step.ron");
    let s = Scenario::load(&path).unwrap();
    let text = layer_text(&s);
    assert!(text.contains("less than 1.00 s before the planned landing"), "{text}");
    assert!(!text.contains("in a double support"), "{text}");
    let mut changed = s.clone();
    let st = changed.settings.replan.as_mut().and_then(|r| r.capture.as_mut()).and_then(|c| c.step.as_mut());
    let st = st.expect("a step adjustment");
    st.force_horizon = 0.0;
    st.lift_after = 0.12;
    let text = layer_text(&changed);
    assert!(!text.contains("at once"), "{text}");
    assert!(text.contains("the rear foot lifting 0.120 s after the decision"), "{text}");
}

/// The report's layers: one label per distinct layer (its words and
/// parameters), shared by every scenario and map that runs it, none for a
/// controller without a layer on top (Slotine–Li), and a changed parameter
/// makes a new layer; the legend spells each out once with its users.
#[test]
fn the_report_labels_each_distinct_layer_once() {
    use biped_study::Scenario;
    use biped_study::maps::{Layers, layer_text};
    let beyond = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/beyond");
    let load = |name: &str| Scenario::load(&beyond.join(name)).unwrap();
    let (push, slotine) = (load("robust-push.ron"), load("slotine-li-model-heavy.ron"));
    let mut layers = Layers::default();
    assert_eq!(layers.label(&slotine, "slotine-li-model-heavy"), None);
    assert_eq!(layers.name(&slotine, "slotine-li-model-heavy"), "no layer on top");
    assert!(layers.is_empty());
    assert_eq!(layers.name(&push, "robust-push"), "layer A");
    assert_eq!(layers.label(&push, "layer-push-fuzzy").as_deref(), Some("A"));
    assert_eq!(layers.label(&push, "robust-push").as_deref(), Some("A"));
    let mut wider = push.clone();
    wider.settings.guard.as_mut().expect("a support guard").margin = 0.005;
    assert_eq!(layers.label(&wider, "wider").as_deref(), Some("B"));
    assert_eq!(layers.len(), 2);
    assert_eq!(layers.text("B"), Some(layer_text(&wider).as_str()));
    assert!(layers.text("B").unwrap().contains("predicted CoP 5.00 mm inside"), "{layers:?}");
    assert_eq!(layers.text("C"), None);
    let legend = layers.legend();
    let lines: Vec<&str> = legend.lines().collect();
    assert_eq!(lines.len(), 2, "{legend}");
    assert_eq!(
        lines[0],
        format!("- **layer A** (run by `robust-push`, `layer-push-fuzzy`): {}.", layer_text(&push))
    );
    assert!(lines[1].starts_with("- **layer B** (run by `wider`): "), "{legend}");
}
