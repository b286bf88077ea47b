//! `cargo xtask sweep` never loses data: a results path with a plot
//! extension is refused, the summary plot replaces only its own earlier
//! plot, a merge writes a new file and overwrites none, and a missing spec
//! is reported as unreadable (once), not as unwritable.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn xtask(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_xtask")).args(args).current_dir(root()).output().expect("runs")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn fails_with(out: &Output, needles: &[&str]) {
    let err = stderr(out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    for n in needles {
        assert!(err.contains(n), "stderr lacks {n:?}: {err}");
    }
}

/// A two-case, one-cycle sweep in `dir`; returns the spec's path.
fn tiny_sweep(dir: &Path) -> PathBuf {
    let f = root().join("fixtures");
    let scenario = format!(
        "(name: \"tiny\", robot: file(\"{}\"), gait: file(\"{}\"), controller: file(\"{}\"), cycles: 1)",
        f.join("robot/paper.ron").display(),
        f.join("gait/forward.ron").display(),
        f.join("control/fuzzy.ron").display()
    );
    std::fs::write(dir.join("tiny.ron"), scenario).unwrap();
    let spec = dir.join("spec.ron");
    std::fs::write(
        &spec,
        "(base: \"tiny.ron\", axes: [(path: \"uncertainty.all\", name: \"e\", values: list([0.0, 0.1]))])",
    )
    .unwrap();
    spec
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn results_and_plots_are_never_overwritten() {
    let dir = tempfile::tempdir().unwrap();
    let spec = tiny_sweep(dir.path());
    // `--out results.svg` would get its summary plot written over it
    let svg_out = dir.path().join("results.svg");
    fails_with(
        &xtask(&["sweep", "--spec", s(&spec), "--out", s(&svg_out)]),
        &["results.svg", "plot extension"],
    );
    assert!(!svg_out.exists());
    // a file the sweep did not write is in the plot's place: kept, and an error
    let csv = dir.path().join("r.csv");
    let svg = dir.path().join("r.svg");
    std::fs::write(&svg, "my drawing").unwrap();
    fails_with(&xtask(&["sweep", "--spec", s(&spec), "--out", s(&csv)]), &["r.svg", "not overwritten"]);
    assert_eq!(std::fs::read_to_string(&svg).unwrap(), "my drawing");
    assert_eq!(std::fs::read_to_string(&csv).unwrap().lines().count(), 3, "the results are written");
    // without it the plot is written, and a later run replaces its own plot
    std::fs::remove_file(&svg).unwrap();
    for _ in 0..2 {
        let out = xtask(&["sweep", "--spec", s(&spec), "--out", s(&csv), "--resume"]);
        assert!(out.status.success(), "{}", stderr(&out));
        assert!(
            std::fs::read_to_string(&svg).unwrap().starts_with("<!-- biped sweep summary plot of r.csv -->")
        );
    }
    // merge: never into a plot path, an input or an existing file
    let merge = |out: &Path, inputs: &[&Path]| {
        let mut args = vec!["sweep", "merge", "--spec", s(&spec), "--out", s(out)];
        args.extend(inputs.iter().map(|p| s(p)));
        xtask(&args)
    };
    fails_with(&merge(&dir.path().join("m.svg"), &[&csv]), &["m.svg", "plot extension"]);
    fails_with(&merge(&csv, &[&csv]), &["r.csv", "also the input"]);
    let before = std::fs::read_to_string(&csv).unwrap();
    let merged = dir.path().join("m.csv");
    let out = merge(&merged, &[&csv]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(std::fs::read_to_string(&merged).unwrap(), before);
    assert!(dir.path().join("m.svg").exists());
    fails_with(&merge(&merged, &[&csv]), &["m.csv", "exists"]);
    assert_eq!(std::fs::read_to_string(&csv).unwrap(), before, "the results are untouched");
    let mut names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into())
        .collect();
    names.sort();
    assert_eq!(names, ["m.csv", "m.svg", "r.csv", "r.svg", "spec.ron", "tiny.ron"], "no temporaries left");
}

#[test]
fn a_missing_spec_cannot_be_read_and_says_so_once() {
    let out = xtask(&["sweep", "--spec", "no/such/spec.ron"]);
    fails_with(&out, &["no/such/spec.ron", "cannot read"]);
    let err = stderr(&out);
    assert!(!err.contains("cannot write"), "{err}");
    assert_eq!(err.matches("No such file").count(), 1, "{err}");
}

#[test]
fn xtask_writes_what_the_library_and_so_biped_sweep_writes() {
    // `biped sweep` calls `biped_study::batch::run_sweep` too
    // (crates/cli/tests/sweep.rs checks that side)
    let dir = tempfile::tempdir().unwrap();
    let spec = tiny_sweep(dir.path());
    let lib = dir.path().join("lib");
    std::fs::create_dir(&lib).unwrap();
    let job = biped_study::batch::SweepJob {
        spec: spec.clone(),
        out: lib.join("r.csv"),
        jobs: 1,
        resume: false,
        shard: None,
    };
    biped_study::batch::run_sweep(&job, |_| {}).unwrap();
    let csv = dir.path().join("r.csv");
    let out = xtask(&["sweep", "--spec", s(&spec), "--out", s(&csv), "--jobs", "2"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("2/2 cases (1 did not complete, 0 skipped)"),
        "progress lines: {}",
        stderr(&out)
    );
    assert_eq!(std::fs::read(&csv).unwrap(), std::fs::read(lib.join("r.csv")).unwrap());
    assert_eq!(std::fs::read(dir.path().join("r.svg")).unwrap(), std::fs::read(lib.join("r.svg")).unwrap());
    // `--shard auto` resolves like biped's
    let mut c = Command::new(env!("CARGO_BIN_EXE_xtask"));
    c.args(["sweep", "--spec", s(&spec), "--out", s(&dir.path().join("k.csv")), "--shard", "auto"]);
    let out = c.env_remove("SLURM_ARRAY_TASK_ID").env("JOB_COMPLETION_INDEX", "0").output().unwrap();
    fails_with(&out, &["JOB_COMPLETION_INDEX=0", "auto/N"]);
}
