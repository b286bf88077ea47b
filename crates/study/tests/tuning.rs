//! Gain tuning: the shipped specs are a fair comparison (same robustness
//! set, objective and budget), the shipped tuned fixtures are what their
//! specs give (hash, values, every case re-run), and a search is the same
//! for any number of jobs and after an interruption.

use biped_study::Scenario;
use biped_study::tune::{Provenance, TuneOptions, TuneSpec, Tuning, provenance_path};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

const SPECS: [&str; 4] = ["ctm", "smc", "smc-bl", "fuzzy"];

fn spec(name: &str) -> (PathBuf, TuneSpec) {
    let path = root().join("fixtures/tuning").join(format!("{name}.ron"));
    let text = std::fs::read_to_string(&path).unwrap();
    (path.clone(), biped_config::parse(&text, &path).unwrap())
}

#[test]
fn every_controller_is_tuned_on_the_same_set_objective_and_budget() {
    let (_, first) = spec(SPECS[0]);
    for name in &SPECS[1..] {
        let (_, s) = spec(name);
        assert_eq!(s.cases, first.cases, "{name}: robustness set");
        assert_eq!(s.objective, first.objective, "{name}: objective");
        assert_eq!(s.search, first.search, "{name}: search");
    }
}

fn provenance(name: &str) -> (PathBuf, Provenance) {
    let (spec_path, s) = spec(name);
    let controller = spec_path.parent().unwrap().join(&s.output);
    let path = provenance_path(&controller);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    (controller, ron::from_str(&text).unwrap())
}

#[test]
fn tuned_fixtures_are_what_their_specs_give() {
    for name in SPECS {
        let (spec_path, s) = spec(name);
        let (controller, p) = provenance(name);
        // not stale: the spec is the one that was run
        assert_eq!(
            p.spec_hash,
            biped_sweep::fnv1a_hex(&std::fs::read(&spec_path).unwrap()),
            "{name}: spec changed since tuning"
        );
        assert_eq!((p.objective, p.search), (s.objective, s.search), "{name}");
        // the tuned controller file is the base controller with the tuned values
        let base_path = spec_path.parent().unwrap().join(&s.base);
        let base = Scenario::load(&base_path).unwrap();
        assert_eq!(p.base, base.controller, "{name}: base controller");
        let params = p.set.iter().map(|(k, v)| (k.clone(), serde_json::Value::from(*v))).collect();
        let tuned: Scenario = biped_sweep::apply(&base, &biped_sweep::Case::new(0, params)).unwrap();
        let file: biped_control::ControllerParams = biped_config::load(&controller).unwrap();
        assert_eq!(file, tuned.controller, "{name}: {}", controller.display());
        // the tuned gains' score is no worse than the defaults'
        assert!(p.tuned.cost <= p.default.cost, "{name}: {} > {}", p.tuned.cost, p.default.cost);
        assert_eq!(p.cases.len(), p.tuned.cases);
    }
}

#[test]
fn every_recorded_case_of_a_tuned_fixture_reruns_to_its_record() {
    for name in SPECS {
        let (spec_path, s) = spec(name);
        let (_, p) = provenance(name);
        let base = Scenario::load(&spec_path.parent().unwrap().join(&s.base)).unwrap();
        let sweep = biped_sweep::SweepSpec {
            base: s.base.clone(),
            combine: biped_sweep::Combine::Product,
            axes: s.cases.clone(),
        };
        let cases = sweep.cases().unwrap();
        assert_eq!(cases.len(), p.cases.len(), "{name}");
        for (case, record) in cases.iter().zip(&p.cases) {
            assert_eq!(biped_sweep::canonical_params(&case.params), record.params, "{name}");
            let mut params = case.params.clone();
            params.extend(p.set.iter().map(|(k, v)| (k.clone(), serde_json::Value::from(*v))));
            let scenario: Scenario = biped_sweep::apply(&base, &biped_sweep::Case::new(0, params)).unwrap();
            let report = scenario.prepare(&spec_path).unwrap().run(|_| {}).unwrap();
            let status = match &report.outcome {
                biped_sim::Outcome::Completed => biped_sweep::COMPLETED.to_owned(),
                o => o.to_string(),
            };
            assert_eq!(status, record.status, "{name} {}", record.params);
            let err = report.metrics.tracking.max() * 1e3;
            assert!(
                (err - record.max_error_mrad).abs() <= 1e-9 * record.max_error_mrad.abs().max(1.0),
                "{name} {}: max error {err} mrad, recorded {}",
                record.params,
                record.max_error_mrad
            );
        }
    }
}

/// A small spec over a one-cycle scenario, in `dir`.
fn small_spec(dir: &Path) -> PathBuf {
    let base = root().join("fixtures/scenarios/ctm-nominal.ron");
    let scenario = std::fs::read_to_string(&base).unwrap().replace("cycles: 2,", "cycles: 1,");
    let scenarios = root().join("fixtures/scenarios");
    // the scenario's references resolve against its folder: keep it there by making them absolute
    let scenario = scenario.replace("file(\"../", &format!("file(\"{}/../", scenarios.display()));
    std::fs::write(dir.join("base.ron"), scenario).unwrap();
    let spec = r#"(
        base: "base.ron",
        cases: [(path: "uncertainty.all", name: "model_error", values: list([0.0, 0.5]))],
        parameters: [
            (path: "controller.computed_torque.kp", name: "kp", min: 10.0, max: 1000.0, scale: log),
            (path: "controller.computed_torque.kv", name: "kv", min: 2.0, max: 60.0),
        ],
        search: (particles: 3, iterations: 2, seed: 7),
        output: "out/ctm.ron",
    )"#;
    std::fs::write(dir.join("spec.ron"), spec).unwrap();
    dir.join("spec.ron")
}

fn run(spec: &Path, out: &Path, jobs: usize, resume: bool) -> Vec<u8> {
    let tuning = Tuning::load(spec).unwrap();
    let options = TuneOptions { jobs, resume, out: out.to_owned() };
    let result = tuning.run(&options, |_| {}).unwrap();
    let mut bytes = std::fs::read(out.join("history.csv")).unwrap();
    for f in &result.written[1..] {
        bytes.extend(std::fs::read(f).unwrap());
    }
    bytes
}

#[test]
fn a_search_is_the_same_for_any_jobs_and_after_an_interruption() {
    let dir = tempfile::tempdir().unwrap();
    let spec = small_spec(dir.path());
    let one = run(&spec, &dir.path().join("ev1"), 1, false);
    let two = run(&spec, &dir.path().join("ev2"), 2, false);
    assert_eq!(one, two, "1 and 2 jobs differ");
    // interrupted: the last batch lost its last rows, a later one never written
    let ev = dir.path().join("ev2");
    let last = ev.join("batch-0003.csv");
    let text = std::fs::read_to_string(&last).unwrap();
    let keep: String = text.lines().take(3).map(|l| format!("{l}\n")).collect();
    std::fs::write(&last, keep).unwrap();
    let resumed = run(&spec, &ev, 2, true);
    assert_eq!(one, resumed, "a resumed search differs");
}

#[test]
fn bad_specs_are_refused_by_field() {
    let dir = tempfile::tempdir().unwrap();
    let spec = small_spec(dir.path());
    let good = std::fs::read_to_string(&spec).unwrap();
    for (from, to, field) in [
        ("particles: 3", "particles: 1", "search.particles"),
        ("min: 10.0, max: 1000.0, scale: log", "min: 0.0, max: 1000.0, scale: log", "parameters[0].min"),
        ("min: 2.0, max: 60.0", "min: 2.0, max: 1.0", "parameters[1].max"),
        ("name: \"kv\"", "name: \"kp\"", "parameters[1].path"),
    ] {
        let bad = dir.path().join("bad.ron");
        std::fs::write(&bad, good.replace(from, to)).unwrap();
        let e = Tuning::load(&bad).unwrap_err().to_string();
        assert!(e.contains(field) && e.contains("bad.ron"), "{field}: {e}");
    }
    // a path that is not in the scenario
    let bad = dir.path().join("bad.ron");
    std::fs::write(&bad, good.replace("computed_torque.kv", "computed_torque.kd")).unwrap();
    let e = Tuning::load(&bad).unwrap_err().to_string();
    assert!(e.contains("kd"), "{e}");
}
