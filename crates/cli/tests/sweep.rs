//! `biped sweep`, `biped sweep merge`, `biped reproduce`, `biped tune` end to
//! end: three shards run as separate processes at once (as `xargs -P 3` or
//! GNU parallel would) merge into the unsharded run's bytes; the binary
//! writes what `biped_study::batch` (the code `cargo xtask sweep` calls)
//! writes; `--shard auto` reads the scheduler's variables; progress comes
//! as lines when stderr is not a terminal; bad input exits 1.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `biped` in `dir`, with no scheduler variables inherited.
fn command(dir: &Path, args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_biped"));
    c.args(args).current_dir(dir);
    for v in [
        "SLURM_ARRAY_TASK_ID",
        "SLURM_ARRAY_TASK_COUNT",
        "SLURM_ARRAY_TASK_MIN",
        "SLURM_ARRAY_TASK_STEP",
        "JOB_COMPLETION_INDEX",
    ] {
        c.env_remove(v);
    }
    c
}

fn biped(dir: &Path, args: &[&str]) -> Output {
    command(dir, args).output().expect("runs")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn ok(out: &Output) {
    assert!(out.status.success(), "{}", stderr(out));
}

fn fails_with(out: &Output, needles: &[&str]) {
    let err = stderr(out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    for n in needles {
        assert!(err.contains(n), "stderr lacks {n:?}: {err}");
    }
}

/// A six-case, one-cycle sweep in `dir` (the five with a model error fall
/// within a second: quick); returns the spec's path.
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
        "(base: \"tiny.ron\", axes: [(path: \"uncertainty.all\", name: \"e\", \
         values: list([0.0, 0.05, 0.1, 0.15, 0.2, 0.3]))])",
    )
    .unwrap();
    spec
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn three_parallel_shards_merge_into_the_unsharded_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    tiny_sweep(d);
    // unsharded; the default output is `<spec name>.csv` in the current folder
    let whole = biped(d, &["sweep", "--spec", "spec.ron", "--jobs", "1"]);
    ok(&whole);
    let err = stderr(&whole);
    // stderr is a pipe here: progress as lines, one per case for six cases
    assert_eq!(err.matches(" cases (").count(), 6, "{err}");
    assert!(err.contains("6/6 cases (5 did not complete, 0 skipped)"), "{err}");
    assert!(err.contains("-> spec.csv"), "{err}");
    let expected = read(&d.join("spec.csv"));
    assert_eq!(String::from_utf8_lossy(&expected).lines().count(), 7);
    // three shards as three processes at once, each its own file
    let shards: Vec<_> = (0..3)
        .map(|i| {
            command(d, &["sweep", "--spec", "spec.ron", "--jobs", "1", "--shard", &format!("{i}/3"), "--out"])
                .arg(format!("shard-{i}.csv"))
                .stdout(Stdio::null())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    for child in shards {
        ok(&child.wait_with_output().unwrap());
    }
    assert!(!d.join("shard-0.svg").exists(), "a shard has no summary plot");
    let merged = biped(
        d,
        &[
            "sweep",
            "merge",
            "--spec",
            "spec.ron",
            "--out",
            "all.csv",
            "shard-2.csv",
            "shard-0.csv",
            "shard-1.csv",
        ],
    );
    ok(&merged);
    assert!(stderr(&merged).contains("6 rows (5 did not complete) -> all.csv"), "{}", stderr(&merged));
    assert_eq!(read(&d.join("all.csv")), expected, "merged shards = the unsharded run, byte for byte");
    // the summary plot of a results file depends only on the results (and its name)
    // (its first line names the results file)
    let body =
        |name: &str| String::from_utf8(read(&d.join(name))).unwrap().split_once('\n').unwrap().1.to_owned();
    assert_eq!(body("all.svg"), body("spec.svg"));
    // a missing shard is an error naming it, and writes nothing
    let out = biped(
        d,
        &["sweep", "merge", "--spec", "spec.ron", "--out", "part.csv", "shard-0.csv", "shard-1.csv"],
    );
    fails_with(&out, &["missing"]);
    assert!(!d.join("part.csv").exists());
}

#[test]
fn the_binary_writes_what_the_library_writes() {
    // `cargo xtask sweep` calls `biped_study::batch::run_sweep` too
    // (xtask/tests/sweep.rs checks that side)
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let spec = tiny_sweep(d);
    std::fs::create_dir(d.join("lib")).unwrap();
    let job = biped_study::batch::SweepJob {
        spec: spec.clone(),
        out: d.join("lib/r.csv"),
        jobs: 2,
        resume: false,
        shard: None,
    };
    let done = biped_study::batch::run_sweep(&job, |_| {}).unwrap();
    assert_eq!(done.summary.done, 6);
    ok(&biped(d, &["sweep", "--spec", "spec.ron", "--out", "r.csv", "--jobs", "3"]));
    assert_eq!(read(&d.join("r.csv")), read(&d.join("lib/r.csv")));
    assert_eq!(read(&d.join("r.svg")), read(&d.join("lib/r.svg")));
}

#[test]
fn shard_auto_reads_the_scheduler_and_refuses_bad_values() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    tiny_sweep(d);
    let run = |vars: &[(&str, &str)], shard: &str, out: &str| {
        let mut c = command(d, &["sweep", "--spec", "spec.ron", "--shard", shard, "--out", out]);
        c.envs(vars.iter().copied());
        c.output().unwrap()
    };
    // Slurm: task 1 of 3 runs cases 1 and 4
    let out = run(&[("SLURM_ARRAY_TASK_ID", "1"), ("SLURM_ARRAY_TASK_COUNT", "3")], "auto", "s.csv");
    ok(&out);
    let text = String::from_utf8(read(&d.join("s.csv"))).unwrap();
    let cases: Vec<&str> = text.lines().skip(1).map(|l| l.split(',').next().unwrap()).collect();
    assert_eq!(cases, ["1", "4"]);
    // Kubernetes: the index from the environment, the count given
    ok(&run(&[("JOB_COMPLETION_INDEX", "1")], "auto/3", "k.csv"));
    assert_eq!(read(&d.join("k.csv")), read(&d.join("s.csv")));
    // bad values: exit 1, naming the variable, the value and what is allowed
    fails_with(
        &run(&[("SLURM_ARRAY_TASK_ID", "one"), ("SLURM_ARRAY_TASK_COUNT", "3")], "auto", "x.csv"),
        &["SLURM_ARRAY_TASK_ID=\"one\"", "non-negative integer"],
    );
    fails_with(
        &run(&[("JOB_COMPLETION_INDEX", "1")], "auto", "x.csv"),
        &["JOB_COMPLETION_INDEX=1", "auto/N"],
    );
    fails_with(
        &run(&[("JOB_COMPLETION_INDEX", "5")], "auto/3", "x.csv"),
        &["JOB_COMPLETION_INDEX=5", "does not exist"],
    );
    fails_with(
        &run(&[], "auto", "x.csv"),
        &["neither SLURM_ARRAY_TASK_ID", "JOB_COMPLETION_INDEX", "--shard i/N"],
    );
    assert!(!d.join("x.csv").exists());
    // a malformed flag is a usage error
    let out = run(&[], "auto/zero", "x.csv");
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("auto/N"), "{}", stderr(&out));
}

#[test]
fn batch_commands_refuse_bad_input_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // without --spec or the subcommand: a usage error
    assert_eq!(biped(d, &["sweep"]).status.code(), Some(2));
    assert_eq!(biped(d, &["sweep", "merge", "--spec", "s.ron", "--out", "m.csv"]).status.code(), Some(2));
    fails_with(&biped(d, &["sweep", "--spec", "no/such/spec.ron"]), &["no/such/spec.ron", "cannot read"]);
    fails_with(&biped(d, &["tune", "--spec", "no/such/tuning.ron"]), &["no/such/tuning.ron", "cannot read"]);
    // away from a checkout, reproduce names the missing folder and the flag
    fails_with(&biped(d, &["reproduce"]), &["fixtures/scenarios: no such folder", "--scenarios DIR"]);
    let scenarios = root().join("fixtures/scenarios");
    let s = scenarios.to_str().unwrap();
    fails_with(
        &biped(d, &["reproduce", "--scenarios", s]),
        &["fixtures/control/tuned", "--tuned DIR (or `none`)"],
    );
    fails_with(
        &biped(d, &["reproduce", "--scenarios", s, "--tuned", "none"]),
        &["fixtures/maps", "--maps DIR (or `none`)"],
    );
    fails_with(&biped(d, &["reproduce", "--scenarios", s, "--cycles", "0"]), &["--cycles 0"]);
    assert!(std::fs::read_dir(d).unwrap().next().is_none(), "nothing written");
}

/// Every file under `dir`, relative, sorted, with its bytes.
fn tree(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    let mut todo = vec![dir.to_owned()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                todo.push(p);
            } else {
                out.push((p.strip_prefix(dir).unwrap().to_owned(), read(&p)));
            }
        }
    }
    out.sort();
    out
}

#[test]
fn reproduce_writes_what_the_library_writes() {
    // `cargo xtask reproduce` is `biped_study::batch::reproduce` too
    let dir = tempfile::tempdir().unwrap();
    let f = root().join("fixtures").canonicalize().unwrap();
    let (scenarios, tuned, beyond) = (f.join("scenarios"), f.join("control/tuned"), f.join("beyond"));
    // two of the shipped maps (a push map and the same map with the layer,
    // which the report compares case by case), their bases made absolute:
    // the whole folder is `cargo xtask reproduce`'s test and would double
    // this test's time for no more of the binary's code
    let maps = dir.path().join("maps");
    std::fs::create_dir(&maps).unwrap();
    for name in ["push-fuzzy.ron", "layer-push-fuzzy.ron"] {
        let text = std::fs::read_to_string(f.join("maps").join(name)).unwrap();
        let absolute = text.replace("base: \"../", &format!("base: \"{}/", f.display()));
        assert_ne!(absolute, text, "{name} names its base relative to the maps folder");
        std::fs::write(maps.join(name), absolute).unwrap();
    }
    let extras =
        biped_study::reproduce::Extras { tuned: Some(&tuned), maps: Some(&maps), beyond: Some(&beyond) };
    let lib = dir.path().join("lib");
    biped_study::batch::reproduce(&lib, &scenarios, extras, Some(1), false).unwrap();
    let s = |p: &Path| p.to_str().unwrap().to_owned();
    let (sc, tu, ma, be) = (s(&scenarios), s(&tuned), s(&maps), s(&beyond));
    let args = [
        "reproduce",
        "--out",
        "bin",
        "--cycles",
        "1",
        "--scenarios",
        &sc,
        "--tuned",
        &tu,
        "--maps",
        &ma,
        "--beyond",
        &be,
    ];
    let out = biped(dir.path(), &args);
    ok(&out);
    assert!(stderr(&out).contains("open bin/report.md"), "{}", stderr(&out));
    let (a, b) = (tree(&lib), tree(&dir.path().join("bin")));
    assert!(a.iter().any(|(p, _)| p == Path::new("report.md")) && a.len() > 10, "{:?}", a.len());
    assert!(
        a.iter().any(|(p, _)| p == Path::new("maps/layer-push-fuzzy.csv")),
        "{:?}",
        a.iter().map(|(p, _)| p).collect::<Vec<_>>()
    );
    assert_eq!(a.iter().map(|(p, _)| p).collect::<Vec<_>>(), b.iter().map(|(p, _)| p).collect::<Vec<_>>());
    for ((p, x), (_, y)) in a.iter().zip(&b) {
        assert!(x == y, "{} differs", p.display());
    }
}
