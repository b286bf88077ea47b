//! Sweep specs as input: the shipped specs with random mutations (dropped
//! fields, swapped types, magnitudes of 1e±300, NaN and inf, negative and
//! zero values, counts of 1e10) load or fail cleanly in bounded time, and
//! the first case of a spec that loads ends as `completed`, `fell` or
//! `error` with finite metrics when it completed. A sweep over `cycles` or
//! the control period cannot skip the scenario's limits.

use crate::mutate;

use biped_study::sweep::Sweep;
use proptest::prelude::*;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures")
}

/// A spec in a fresh scratch folder, its base made absolute.
fn spec(text: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let text = text.replace("base: \"../", &format!("base: \"{}/", fixtures().display()));
    let p = dir.path().join("spec.ron");
    std::fs::write(&p, text).unwrap();
    (dir, p)
}

fn config() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES").ok().and_then(|c| c.parse().ok()).unwrap_or(24);
    ProptestConfig { cases, failure_persistence: None, ..ProptestConfig::default() }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn mutated_specs_load_or_fail_cleanly(m in mutate::mutations(), which in 0usize..3) {
        let name = ["uncertainty.ron", "boundary-layer.ron", "control-rate.ron"][which];
        let text = mutate::apply(&std::fs::read_to_string(fixtures().join("sweeps").join(name)).unwrap(), &m);
        let (_dir, p) = spec(&text);
        let started = Instant::now();
        let Ok(sweep) = Sweep::load(&p) else { return Ok(()) };
        prop_assert!(started.elapsed() < Duration::from_secs(30), "{text}");
        prop_assert!(!sweep.cases.is_empty() && sweep.cases.len() <= biped_sweep::MAX_CASES);
        let r = sweep.run_case(&sweep.cases[0]);
        prop_assert!(started.elapsed() < Duration::from_secs(60), "{text}");
        prop_assert_eq!(r.values.len(), Sweep::columns().len());
        // these sweeps' bases have no layer: no step search, so the step
        // columns are 0 but the best margin, which does not exist (NaN);
        // and no push, so no capture bound (NaN)
        let (summary, rest) = r.values.split_at(biped_study::Summary::COLUMNS.len());
        let (steps, capture) = rest.split_at(biped_study::StepSummary::COLUMNS.len());
        prop_assert!(
            steps[0] == 0.0 && steps[1] == 0.0 && steps[2].is_nan() && steps[3] == 0.0 || r.status.starts_with("error: "),
            "{:?}\n{}", steps, text
        );
        prop_assert!(capture.iter().all(|v| v.is_nan()), "{:?}\n{}", capture, text);
        if r.status == biped_sweep::COMPLETED {
            prop_assert!(summary.iter().all(|v| v.is_finite()), "{:?}\n{}", r.values, text);
        } else {
            prop_assert!(r.status.starts_with("fell") || r.status.starts_with("error: "), "{}", r.status);
        }
    }
}

#[test]
fn sweep_cases_cannot_skip_the_scenario_limits() {
    let (_dir, p) = spec(
        "(base: \"../scenarios/paper-fuzzy.ron\", combine: zip, axes: [\
            (path: \"cycles\", values: list([1, 2000, 1000])),\
            (path: \"settings.control_dt\", values: list([1e-3, 1e-3, 1e-6]))])",
    );
    let sweep = Sweep::load(&p).unwrap();
    let started = Instant::now();
    let r = sweep.run_case(&sweep.cases[1]);
    assert!(
        r.status.contains("cycles") && r.status.contains("2000") && r.status.contains("[1, 1000]"),
        "{}",
        r.status
    );
    let r = sweep.run_case(&sweep.cases[2]);
    assert!(
        r.status.contains("MAX_SAMPLES_PER_RUN") && r.status.contains("settings.control_dt"),
        "{}",
        r.status
    );
    assert!(started.elapsed() < Duration::from_secs(5), "refused before planning");
}

#[test]
fn huge_sweeps_are_refused_when_loaded() {
    let (_dir, p) = spec(
        "(base: \"../scenarios/paper-fuzzy.ron\", axes: [(path: \"uncertainty.all\", values: linspace(0.0, 1.0, 100000000000))])",
    );
    let started = Instant::now();
    let err = Sweep::load(&p).unwrap_err().to_string();
    assert!(err.contains("MAX_CASES") && err.contains("spec.ron"), "{err}");
    assert!(started.elapsed() < Duration::from_secs(5));
}
