//! The `biped` binary end to end: good input gives JSON that obeys the
//! physics (symmetric `M`, `A Ψ = 0`), bad input gives a located message on
//! stderr and a non-zero exit, never a panic.

use std::path::PathBuf;
use std::process::{Command, Output};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn biped(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_biped")).args(args).current_dir(root()).output().expect("runs")
}

fn scratch(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("biped-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn fails_with(out: &Output, needles: &[&str]) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "expected failure, stderr: {err}");
    assert!(!err.contains("panicked"), "panic: {err}");
    for n in needles {
        assert!(err.contains(n), "stderr lacks {n:?}: {err}");
    }
}

#[test]
fn eval_prints_consistent_json() {
    let out = biped(&[
        "model",
        "eval",
        "--robot",
        "fixtures/robot/paper.ron",
        "--states",
        "fixtures/states/example.json",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let states = v["states"].as_array().unwrap();
    assert_eq!(states.len(), 2);
    let m: Vec<Vec<f64>> = serde_json::from_value(states[0]["M"].clone()).unwrap();
    for i in 0..6 {
        for j in 0..6 {
            assert_eq!(m[i][j], m[j][i]);
        }
    }
    assert!(states[0]["zmp"].is_number() && states[0]["qdd_forward"].is_array());
    let a: Vec<Vec<f64>> = serde_json::from_value(states[1]["A"].clone()).unwrap();
    let psi: Vec<Vec<f64>> = serde_json::from_value(states[1]["Psi"].clone()).unwrap();
    for r in 0..2 {
        for c in 0..5 {
            let s: f64 = (0..7).map(|k| a[r][k] * psi[k][c]).sum();
            assert!(s.abs() < 1e-12, "A Ψ = {s}");
        }
    }
    assert_eq!(states[1]["bodies"]["trunk"]["mass"], 10.0);
    assert!(states[1]["lambda"].is_array() && states[1]["M_hat"].is_array());
}

#[test]
fn report_runs_on_the_shipped_robot() {
    let out = biped(&["model", "report"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("Total mass 14.400 kg"), "{text}");
    assert!(text.contains("Motors: each ankle 100.0 N m, knee 100.0 N m, hip 100.0 N m at most"), "{text}");
    let json = biped(&["model", "report", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    assert!(v["double_support"]["cop"].as_f64().unwrap() > 0.0);
    assert_eq!(v["motors"]["knee"], 100.0);
}

/// A robot file without `motors` has unlimited motors: the report says so
/// and its JSON has `motors: null` (docs/cli.md), found by the mutation
/// search (a deleted `motors` line).
#[test]
fn a_robot_without_motors_is_reported_unlimited() {
    let text = std::fs::read_to_string(root().join("fixtures/robot/paper.ron")).unwrap();
    let kept: Vec<&str> = text.lines().filter(|l| !l.trim_start().starts_with("motors:")).collect();
    assert!(kept.len() < text.lines().count(), "the shipped robot has a `motors` line");
    let p = scratch("unlimited.ron", &kept.join("\n"));
    let out = biped(&["model", "report", "--robot", p.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains("Motors: unlimited"));
    let json = biped(&["model", "report", "--robot", p.to_str().unwrap(), "--json"]);
    assert!(json.status.success());
    let v: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    assert!(v["motors"].is_null(), "{}", v["motors"]);
    assert_eq!(v["total_mass"], 14.4);
}

#[test]
fn invalid_robot_value_names_file_field_value_and_rule() {
    let text = std::fs::read_to_string(root().join("fixtures/robot/paper.ron")).unwrap().replacen(
        "thigh: (length: 0.5",
        "thigh: (length: -0.5",
        1,
    );
    let p = scratch("neg.ron", &text);
    let out = biped(&["model", "report", "--robot", p.to_str().unwrap()]);
    fails_with(&out, &["neg.ron", "left.thigh.length", "-0.5", "[0.001, 10]"]);
}

#[test]
fn robot_syntax_error_has_line_and_column() {
    let p = scratch("syntax.ron", "(\n  gravity: 9.81\n  trunk: (),\n)");
    let out = biped(&["model", "report", "--robot", p.to_str().unwrap()]);
    fails_with(&out, &["syntax.ron:3:"]);
}

#[test]
fn bad_states_are_reported_with_their_index_and_field() {
    let p = scratch(
        "states.json",
        r#"[{"phase": "dsp", "stance": "left", "q": [0, 1, 2, 3, 4, 5], "qd": [0, 0, 0, 0, 0, 0, 0]}]"#,
    );
    let out =
        biped(&["model", "eval", "--robot", "fixtures/robot/paper.ron", "--states", p.to_str().unwrap()]);
    fails_with(&out, &["states.json", "state 0", "`q` has 6 entries, expected 7"]);
    let p = scratch("broken.json", "[{\"phase\": \"walk\"}]");
    let out =
        biped(&["model", "eval", "--robot", "fixtures/robot/paper.ron", "--states", p.to_str().unwrap()]);
    fails_with(&out, &["broken.json:1:", "walk"]);
    let out =
        biped(&["model", "eval", "--robot", "fixtures/robot/nope.ron", "--states", p.to_str().unwrap()]);
    fails_with(&out, &["nope.ron", "cannot read"]);
}

#[test]
fn plan_writes_a_csv_with_the_documented_header() {
    let dir = std::env::temp_dir().join(format!("biped-cli-plan-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("plan.csv");
    let out = biped(&["plan", "--steps", "2", "--dt", "0.01", "--out", csv.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header.len(), 42);
    assert_eq!(&header[..6], &["t", "cycle", "phase", "stance", "origin", "phi1"]);
    assert_eq!(header.last(), Some(&"support_hi"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 701, "7 s at 10 ms, both ends");
    assert!(rows.iter().all(|r| r.len() == header.len()));
    assert_eq!(rows[0][2], "dsp");
    assert_eq!(rows[100][2], "ssp");
    let summary = String::from_utf8_lossy(&out.stdout);
    assert!(summary.contains("monotone true"), "{summary}");
}

#[test]
fn infeasible_or_invalid_gaits_are_reported() {
    let text = std::fs::read_to_string(root().join("fixtures/gait/forward.ron")).unwrap();
    let p = scratch("tmax.ron", &text.replace("t_max: 1.9", "t_max: 0.2"));
    let out = biped(&["plan", "--gait", p.to_str().unwrap()]);
    fails_with(&out, &["tmax.ron", "t_max", "0.2"]);
    let p = scratch("tall.ron", &text.replace("hip_height: 0.90", "hip_height: 1.2"));
    let out = biped(&["plan", "--gait", p.to_str().unwrap()]);
    fails_with(&out, &["tall.ron", "unreachable", "t = "]);
    let out = biped(&["plan", "--steps", "0"]);
    fails_with(&out, &["--steps 0"]);
}

#[test]
fn control_eta_prints_the_fuzzy_surface() {
    let out = biped(&[
        "control",
        "eta",
        "--controller",
        "fixtures/control/fuzzy.ron",
        "--s",
        "-1.5,-1,0,0.3,1.2",
        "--json",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let vals: Vec<f64> =
        v["values"].as_array().unwrap().iter().map(|x| x["eta_hat"].as_f64().unwrap()).collect();
    assert_eq!(vals.len(), 5);
    assert!((vals[0] - 1.0).abs() < 1e-12 && (vals[4] - 1.0).abs() < 1e-12, "{vals:?}");
    assert!((vals[2] - (0.2 / 3.0) / (1.0 - 0.2 / 3.0)).abs() < 1e-9);
    let out = biped(&["control", "eta", "--controller", "fixtures/control/smc.ron"]);
    fails_with(&out, &["smc.ron", "constant"]);
}

/// A re-plan whose planned motion needs the ground to pull has no
/// full-model CoP: `--json` prints its margin as `null` beside the least
/// vertical force (negative), rather than refusing a non-finite number.
/// The fuzzy SMC's step under 20 N from 1.3 s plans such a moment.
#[test]
fn simulate_json_prints_a_pulling_plans_margin_as_null() {
    let fixtures = root().join("fixtures");
    let base = std::fs::read_to_string(fixtures.join("layer/fuzzy-push-step.ron")).unwrap();
    let text = base
        .replace("file(\"../", &format!("file(\"{}/", fixtures.display()))
        .replace("force: (20.0, 0.0), start: 0.7", "force: (20.0, 0.0), start: 1.3");
    assert_ne!(text, base);
    let p = scratch("pulling-step.ron", &text);
    let out = biped(&["simulate", p.to_str().unwrap(), "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let steps: Vec<&serde_json::Value> = v["metrics"]["replans"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["accepted"] == true && !r["step"].is_null())
        .collect();
    assert_eq!(steps.len(), 1, "{steps:?}");
    let m = &steps[0]["margins"];
    assert!(m["zmp"].is_null() && m["normal"].as_f64().unwrap() < 0.0, "{m}");
    assert!(m["cop"].as_f64().is_some(), "{m}");
}

#[test]
fn simulate_prints_metrics_writes_a_trace_and_reports_falls_by_exit_status() {
    let trace = std::env::temp_dir().join(format!("biped-cli-trace-{}.csv", std::process::id()));
    let out = biped(&[
        "simulate",
        "fixtures/scenarios/paper-fuzzy.ron",
        "--cycles",
        "1",
        "--json",
        "--trace",
        trace.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["outcome"]["status"], "completed");
    assert_eq!(v["metrics"]["samples"], 3500);
    assert!(v["metrics"]["tracking"]["ssp"]["theta1"]["rms"].as_f64().unwrap() > 0.0);
    assert!(v["metrics"]["contact"]["max_penetration"].as_f64().is_some());
    assert!(v["metrics"]["contact"]["events"].as_array().is_some_and(|e| !e.is_empty()));
    let text = std::fs::read_to_string(&trace).unwrap();
    assert_eq!(text.lines().count(), 3501);
    assert!(text.starts_with("t,phase,stance,event,phi1,theta1,"));
    let _ = std::fs::remove_file(&trace);
    // the sidecar `<trace>.json`: version, command, the resolved scenario
    let sidecar = PathBuf::from(format!("{}.json", trace.display()));
    let meta: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&sidecar).unwrap()).unwrap();
    let _ = std::fs::remove_file(&sidecar);
    assert_eq!(meta["biped"]["version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(meta["command"]["scenario"], "fixtures/scenarios/paper-fuzzy.ron");
    assert_eq!(meta["command"]["cycles"], 1);
    assert_eq!(meta["scenario"]["cycles"], 1, "--cycles applied");
    assert_eq!(meta["scenario"]["name"], v["scenario"]);
    assert!(meta["scenario"]["robot"]["trunk"]["mass"].is_number(), "file references resolved: {meta}");
    assert!(meta["scenario"]["settings"]["control_dt"].is_number(), "settings filled in: {meta}");
    // the ordinary SMC with the relative bound lifts the front heel: exit
    // status 3, outcome printed
    let out = biped(&["simulate", "fixtures/scenarios/smc-relative-nominal.ron"]);
    assert_eq!(out.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&out.stdout).contains("lift-off of the front heel"));
}

/// A pushed run's text ends with the capture bound of its push (the
/// plan's pendulum, docs/robust.md), the grid's best step only where the
/// scenario has step adjustment; an unpushed run has no such line.
#[test]
fn simulate_prints_the_capture_bound_of_a_push() {
    let text = |args: &[&str]| String::from_utf8_lossy(&biped(args).stdout).into_owned();
    let pushed = text(&["simulate", "fixtures/beyond/robust-push-step.ron"]);
    let line = pushed.lines().last().unwrap();
    assert!(line.starts_with("capture bound (the plan's pendulum"), "{pushed}");
    assert!(line.contains("in place -") && line.contains("with the best step of the grid +"), "{line}");
    assert!(line.contains("with the best step within the legs' reach +"), "{line}");
    let layer = text(&["simulate", "fixtures/scenarios/robust-push.ron"]);
    let line = layer.lines().last().unwrap();
    assert!(line.contains("in place +") && !line.contains("of the grid"), "{line}");
    let plain = text(&["simulate", "fixtures/scenarios/paper-fuzzy.ron", "--cycles", "1"]);
    assert!(!plain.contains("capture bound"), "{plain}");
}

#[test]
fn a_decimated_trace_keeps_every_nth_row_and_every_event_row_of_the_full_one() {
    let dir = tempfile::tempdir().unwrap();
    let (full, thin) = (dir.path().join("full.csv"), dir.path().join("thin.csv"));
    let run = |trace: &PathBuf, every: &str| {
        let args = ["simulate", "fixtures/scenarios/paper-fuzzy.ron", "--cycles", "1", "--trace"];
        let out = biped(&[&args[..], &[trace.to_str().unwrap(), "--trace-every", every]].concat());
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        std::fs::read_to_string(trace).unwrap()
    };
    let (full_text, thin_text) = (run(&full, "1"), run(&thin, "10"));
    let full_rows: Vec<&str> = full_text.lines().collect();
    let event = full_rows[0].split(',').position(|c| c == "event").unwrap();
    let want: Vec<&str> = std::iter::once(full_rows[0])
        .chain(
            full_rows[1..]
                .iter()
                .enumerate()
                .filter(|(i, r)| i % 10 == 0 || !r.split(',').nth(event).unwrap().is_empty())
                .map(|(_, r)| *r),
        )
        .collect();
    assert_eq!(thin_text.lines().collect::<Vec<_>>(), want);
    assert!(want.len() > 350 && want.len() < 370, "{}", want.len());
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("thin.csv.json")).unwrap()).unwrap();
    assert_eq!(meta["command"]["trace_every"], 10);
    for bad in ["0", "-3", "1000001"] {
        let out = biped(&[
            "simulate",
            "fixtures/scenarios/paper-fuzzy.ron",
            "--trace",
            thin.to_str().unwrap(),
            "--trace-every",
            bad,
        ]);
        assert_eq!(out.status.code(), Some(1), "{bad}");
        fails_with(&out, &["--trace-every", bad]);
    }
}

#[test]
fn simulate_rejects_bad_scenarios_with_located_messages() {
    let fx = root().join("fixtures");
    let bad = scratch(
        "bad-scenario.ron",
        &format!(
            "(name: \"x\", robot: file(\"{}\"), gait: file(\"{}\"), controller: file(\"{}\"), settings: (delay: 100))",
            fx.join("robot/paper.ron").display(),
            fx.join("gait/forward.ron").display(),
            fx.join("control/fuzzy.ron").display()
        ),
    );
    let out = biped(&["simulate", bad.to_str().unwrap()]);
    fails_with(&out, &["bad-scenario.ron", "settings.delay", "100"]);
    assert_eq!(out.status.code(), Some(1));
    let out = biped(&["simulate", "fixtures/scenarios/paper-fuzzy.ron", "--cycles", "0"]);
    fails_with(&out, &["--cycles"]);
    let out = biped(&["simulate", "no/such/file.ron"]);
    fails_with(&out, &["no/such/file.ron"]);
}
