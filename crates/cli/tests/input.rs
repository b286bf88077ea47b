//! Bad input and hostile surroundings (issue 14, issue 13 "Command line"),
//! one test per category: a closed stdout ends quietly; unbounded work is
//! refused against a named limit; non-physical values are refused with
//! their range; outputs appear whole or not at all; every message is
//! printed once and names what it is about; a double-support state off its
//! constraint is refused; exit codes, `-` for stdout, the built-in
//! fixtures and shell completions.

use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn biped_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_biped"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .output()
        .expect("runs")
}

fn biped(args: &[&str]) -> Output {
    biped_in(&root(), args)
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Exit 1 with one `error: ` message holding every needle, no panic.
fn fails_with(out: &Output, needles: &[&str]) -> String {
    let err = stderr(out);
    assert_eq!(out.status.code(), Some(1), "stderr: {err}");
    assert!(err.starts_with("error: ") && !err.contains("panicked"), "{err}");
    for n in needles {
        assert!(err.contains(n), "stderr lacks {n:?}: {err}");
    }
    err
}

fn fixture(rel: &str) -> String {
    std::fs::read_to_string(root().join("fixtures").join(rel)).unwrap()
}

/// A scenario in `dir` with the shipped parts (absolute paths) and `extra` fields.
fn scenario(dir: &Path, extra: &str) -> PathBuf {
    let f = root().join("fixtures");
    let text = format!(
        "(name: \"limits\", robot: file(\"{}\"), gait: file(\"{}\"), controller: file(\"{}\"), {extra})",
        f.join("robot/paper.ron").display(),
        f.join("gait/forward.ron").display(),
        f.join("control/fuzzy.ron").display()
    );
    let p = dir.join("scenario.ron");
    std::fs::write(&p, text).unwrap();
    p
}

/// Runs `args` with stdout piped to `read`, which may read some of it; the
/// pipe is closed when `read` returns (`biped … | head -1`). The exit code,
/// what `read` returned and stderr.
fn closing_stdout<T>(
    args: &[&str],
    read: impl FnOnce(std::process::ChildStdout) -> T,
) -> (Option<i32>, T, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_biped"))
        .args(args)
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let got = read(child.stdout.take().unwrap());
    let status = child.wait().unwrap();
    let mut err = String::new();
    child.stderr.take().unwrap().read_to_string(&mut err).unwrap();
    (status.code(), got, err)
}

/// Reads one line of `args`'s stdout, then closes it (`biped … | head -1`).
fn head_1(args: &[&str]) -> (Option<i32>, String, String) {
    closing_stdout(args, |out| {
        let mut first = String::new();
        BufReader::new(out).read_line(&mut first).unwrap();
        first
    })
}

#[test]
fn a_closed_stdout_ends_quietly() {
    // megabytes of CSV: the writes after `head -1` hit a closed pipe
    for args in [
        &["plan", "--out", "-"][..],
        &["simulate", "fixtures/scenarios/paper-fuzzy.ron", "--cycles", "1", "--trace", "-"],
        &["model", "report"],
        &["completions", "zsh"],
    ] {
        let (code, first, err) = head_1(args);
        assert!(!first.is_empty(), "{args:?}");
        assert_eq!(code, Some(0), "{args:?}: {err}");
        assert!(!err.contains("Broken pipe") && !err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn a_stdout_closed_before_the_first_write_ends_quietly() {
    // the reader is gone before the command writes anything: every write fails
    // (short outputs that fit a pipe buffer would otherwise race `head -1`)
    for args in [&["completions", "zsh"][..], &["model", "report"], &["control", "eta"]] {
        let (code, (), err) = closing_stdout(args, drop);
        assert_eq!(code, Some(0), "{args:?}: {err}");
        assert!(!err.contains("Broken pipe") && !err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn unbounded_work_is_refused_against_a_named_limit() {
    let dir = tempfile::tempdir().unwrap();
    let started = Instant::now();
    // 1000 cycles at 1 MHz: 3.5e9 samples
    let s = scenario(dir.path(), "cycles: 1000, settings: (control_dt: 1e-6)");
    let s = s.to_str().unwrap();
    fails_with(
        &biped(&["simulate", s]),
        &["3500000000 control samples", "limit of 4000000", "MAX_SAMPLES_PER_RUN", "settings.control_dt"],
    );
    fails_with(&biped(&["plan", "--dt", "1e-12"]), &["--dt 1e-12", "MAX_PLAN_SAMPLES", "limit of 1000000"]);
    fails_with(&biped(&["plan", "--steps", "1000000"]), &["--steps 1000000", "MAX_CYCLES", "limit of 1000"]);
    fails_with(&biped(&["simulate", s, "--cycles", "1000000"]), &["--cycles 1000000", "limit of 1000"]);
    // one more than the scenario limit of 1000 cycles, by flag or by file
    fails_with(&biped(&["simulate", s, "--cycles", "1001"]), &["--cycles 1001", "limit of 1000"]);
    let big = scenario(dir.path(), "cycles: 1001");
    fails_with(&biped(&["simulate", big.to_str().unwrap()]), &["cycles", "1001", "[1, 1000]"]);
    // a ZMP correction sampled every nanosecond
    let gait = dir.path().join("gait.ron");
    let text =
        fixture("gait/forward.ron").replace("(iterations: 0, step: 0.05)", "(iterations: 1, step: 1e-9)");
    std::fs::write(&gait, text).unwrap();
    fails_with(
        &biped(&["plan", "--gait", gait.to_str().unwrap()]),
        &["MAX_ZMP_CORRECTION_SAMPLES", "zmp_correction.step"],
    );
    // gait cycles of 1e9 s
    std::fs::write(&gait, fixture("gait/forward.ron").replace("cycle: 3.5", "cycle: 1e9")).unwrap();
    fails_with(&biped(&["plan", "--gait", gait.to_str().unwrap()]), &["cycle", "= 1000000000", "[0.1, 60]"]);
    assert!(started.elapsed() < Duration::from_secs(30), "refused before the work: {:?}", started.elapsed());
}

#[cfg(unix)]
#[test]
fn a_fifo_or_a_huge_file_is_not_read() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("robot.ron");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let started = Instant::now();
    // no writer: opening it would block forever
    let out = biped(&["model", "report", "--robot", fifo.to_str().unwrap()]);
    fails_with(&out, &["robot.ron", "not a regular file (a FIFO)"]);
    assert!(started.elapsed() < Duration::from_secs(10));
    let huge = dir.path().join("states.json");
    std::fs::File::create(&huge).unwrap().set_len(1 << 30).unwrap();
    let out = biped(&["model", "eval", "--states", huge.to_str().unwrap()]);
    fails_with(
        &out,
        &["states.json", "1073741824 bytes exceed the input limit of 16777216 bytes", "MAX_INPUT_BYTES"],
    );
}

#[test]
fn non_physical_values_are_refused_with_their_range() {
    let dir = tempfile::tempdir().unwrap();
    let robot = fixture("robot/paper.ron");
    for (from, to, field, range) in [
        (
            "trunk: (length: 0.5, mass: 10.0",
            "trunk: (length: 0.5, mass: 1e308",
            "trunk.mass",
            "[0.001, 10000]",
        ),
        (
            "trunk: (length: 0.5, mass: 10.0",
            "trunk: (length: 0.5, mass: 1e-300",
            "trunk.mass",
            "[0.001, 10000]",
        ),
        ("thigh: (length: 0.5", "thigh: (length: 1e200", "left.thigh.length", "[0.001, 10]"),
        ("inertia: 1.0e-3", "inertia: 1e-300", "left.foot.inertia", "[1e-6, 10000]"),
    ] {
        let p = dir.path().join("robot.ron");
        std::fs::write(&p, robot.replacen(from, to, 1)).unwrap();
        for args in [&["model", "report", "--json"][..], &["plan", "--json"]] {
            let mut args = args.to_vec();
            args.extend(["--robot", p.to_str().unwrap()]);
            fails_with(&biped(&args), &["robot.ron", field, range]);
        }
    }
    // rates of 1e200 rad/s overflow C q̇: refused, not printed as null
    let states = dir.path().join("states.json");
    let text = fixture("states/example.json").replacen("\"qd\": [0.3,", "\"qd\": [1e200,", 1);
    std::fs::write(&states, text).unwrap();
    fails_with(
        &biped(&["model", "eval", "--states", states.to_str().unwrap()]),
        &["state 0", "`qd[0]` = 1e200", "[-1000, 1000]"],
    );
    // a sampling step longer than the phases gave `inf` in the summary
    fails_with(&biped(&["plan", "--dt", "100"]), &["--dt 100", "at most 0.175 s"]);
    // λ = 1e300 diverges at t = 0: nothing non-finite is printed as a result
    // (an error naming the non-finite metric, or, once the gain has bounds, the gain)
    let c = dir.path().join("lambda.ron");
    std::fs::write(&c, fixture("control/fuzzy.ron").replace("lambda: 10.0", "lambda: 1e300")).unwrap();
    let f = root().join("fixtures");
    let s = dir.path().join("lambda-scenario.ron");
    std::fs::write(
        &s,
        format!(
            "(name: \"lambda\", robot: file(\"{}\"), gait: file(\"{}\"), controller: file(\"lambda.ron\"))",
            f.join("robot/paper.ron").display(),
            f.join("gait/forward.ron").display()
        ),
    )
    .unwrap();
    for json in [false, true] {
        let mut args = vec!["simulate", s.to_str().unwrap()];
        if json {
            args.push("--json");
        }
        let out = biped(&args);
        let err = fails_with(&out, &["lambda"]);
        assert!(out.stdout.is_empty(), "printed: {}", String::from_utf8_lossy(&out.stdout));
        assert!(
            err.contains("lambda")
                && (err.contains(" is inf")
                    || err.contains(" is NaN")
                    || err.contains("`lambda[0]` = 1e300")),
            "{err}"
        );
    }
    // a prescribed trunk motor in a scenario's torque split
    let s = scenario(dir.path(), "settings: (split: Prescribed(motor: 5, torque: 0.0))");
    fails_with(
        &biped(&["simulate", s.to_str().unwrap()]),
        &["settings.split.motor", "5", "cannot be prescribed"],
    );
}

/// Names in `dir`, sorted.
fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn outputs_appear_whole_or_not_at_all() {
    let dir = tempfile::tempdir().unwrap();
    // a killed run leaves no trace file that looks like a short run
    let trace = dir.path().join("run.csv");
    let mut child = Command::new(env!("CARGO_BIN_EXE_biped"))
        .args(["simulate", "fixtures/scenarios/paper-fuzzy.ron", "--cycles", "50", "--trace"])
        .arg(&trace)
        .current_dir(root())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let started = Instant::now();
    let partial = loop {
        let found = entries(dir.path()).into_iter().find(|n| n.ends_with(".partial"));
        if let Some(name) = found.filter(|n| std::fs::metadata(dir.path().join(n)).is_ok_and(|m| m.len() > 0))
        {
            break name;
        }
        assert!(started.elapsed() < Duration::from_secs(60), "no temporary appeared");
        assert!(child.try_wait().unwrap().is_none(), "the 50-cycle run ended before it was killed");
        std::thread::sleep(Duration::from_millis(10));
    };
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(partial.starts_with(".run.csv."), "{partial}");
    assert!(!trace.exists(), "a killed run left {}", trace.display());
    // a finished run renames its temporary into place, and leaves nothing else
    let out = biped(&[
        "simulate",
        "fixtures/scenarios/paper-fuzzy.ron",
        "--cycles",
        "1",
        "--trace",
        trace.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(std::fs::read_to_string(&trace).unwrap().lines().count(), 3501);
    std::fs::remove_file(dir.path().join(&partial)).unwrap();
    assert_eq!(entries(dir.path()), ["run.csv", "run.csv.json"], "the trace and its sidecar");
    // a failed write removes its temporary and keeps what was there
    let blocked = dir.path().join("plan.csv");
    std::fs::create_dir(&blocked).unwrap();
    std::fs::write(blocked.join("keep"), "x").unwrap();
    fails_with(&biped(&["plan", "--out", blocked.to_str().unwrap()]), &["plan.csv"]);
    assert_eq!(entries(dir.path()), ["plan.csv", "run.csv", "run.csv.json"]);
    assert_eq!(entries(&blocked), ["keep"]);
    // a device is written in place, never renamed over
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let out = biped(&["plan", "--steps", "1", "--out", "/dev/null"]);
        assert!(out.status.success(), "{}", stderr(&out));
        assert!(std::fs::metadata("/dev/null").unwrap().file_type().is_char_device());
        // and gets no sidecar (`/dev/null.json`)
        let out = biped(&[
            "simulate",
            "fixtures/scenarios/paper-fuzzy.ron",
            "--cycles",
            "1",
            "--trace",
            "/dev/null",
        ]);
        assert!(out.status.success(), "{}", stderr(&out));
        assert!(!Path::new("/dev/null.json").exists());
    }
}

#[test]
fn each_message_is_printed_once_and_names_its_subject() {
    // negative numbers reach validation and are refused by name (not "unexpected argument")
    fails_with(&biped(&["plan", "--steps", "-1"]), &["--steps -1", "at least 1"]);
    fails_with(&biped(&["plan", "--dt", "-0.005"]), &["--dt -0.005", "positive"]);
    fails_with(
        &biped(&["simulate", "fixtures/scenarios/paper-fuzzy.ron", "--cycles", "-2"]),
        &["--cycles -2"],
    );
    // an OS error once
    let err =
        fails_with(&biped(&["model", "report", "--robot", "no/such.ron"]), &["no/such.ron", "cannot read"]);
    assert_eq!(err.matches("No such file").count(), 1, "{err}");
    // an unreachable pose once
    let dir = tempfile::tempdir().unwrap();
    let gait = dir.path().join("tall.ron");
    std::fs::write(&gait, fixture("gait/forward.ron").replace("hip_height: 0.90", "hip_height: 1.2"))
        .unwrap();
    let err =
        fails_with(&biped(&["plan", "--gait", gait.to_str().unwrap()]), &["tall.ron", "unreachable", "t = "]);
    let detail = err.rsplit(": ").next().unwrap();
    assert_eq!(err.matches(detail).count(), 1, "{err}");
    // a nested (fuzzy) message without "is not allowed … is not allowed"
    let c = dir.path().join("fuzzy.ron");
    std::fs::write(
        &c,
        fixture("control/fuzzy.ron").replace("output_centres: (0.0,", "output_centres: (0.5,"),
    )
    .unwrap();
    let err = fails_with(&biped(&["control", "eta", "--controller", c.to_str().unwrap()]), &["fuzzy.ron"]);
    assert!(err.matches("is not allowed").count() <= 1, "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
}

#[test]
fn double_support_states_off_the_constraint_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    // the front heel lifted off the floor (one joint turned by 0.1 rad)
    let text = fixture("states/example.json");
    let good: serde_json::Value = serde_json::from_str(&text).unwrap();
    let mut bad = good.clone();
    bad[1]["q"][5] = serde_json::json!(good[1]["q"][5].as_f64().unwrap() + 0.1);
    let p = dir.path().join("states.json");
    std::fs::write(&p, bad.to_string()).unwrap();
    let err = fails_with(
        &biped(&["model", "eval", "--states", p.to_str().unwrap()]),
        &["state 1", "front heel", "tolerance 1e-6 m"],
    );
    assert!(err.contains("m off the floor"), "{err}");
    // the shipped states are on it, and the residual is reported
    let out = biped(&["model", "eval", "--states", "fixtures/states/example.json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["states"][1]["constraint_residual"].as_f64().unwrap().abs() <= 1e-6);
}

#[test]
fn exit_codes_are_documented_and_kept() {
    let help = biped(&["--help"]);
    let text = String::from_utf8_lossy(&help.stdout);
    assert!(text.contains("Exit status: 0 success") && text.contains("3 the robot fell"), "{text}");
    let help = String::from_utf8_lossy(&biped(&["simulate", "--help"]).stdout).into_owned();
    assert!(help.contains("Exit status"), "{help}");
    assert_eq!(biped(&["plan", "--no-such-flag"]).status.code(), Some(2), "usage");
    assert_eq!(
        biped(&["simulate", "fixtures/scenarios/smc-relative-nominal.ron", "--cycles", "1"]).status.code(),
        Some(3),
        "fell"
    );
    assert_eq!(biped(&["plan", "--steps", "0"]).status.code(), Some(1), "bad input");
}

#[test]
fn a_dash_is_stdout_for_every_output_flag() {
    let dir = tempfile::tempdir().unwrap();
    let out = biped_in(dir.path(), &["plan", "--steps", "1", "--dt", "0.05", "--out", "-"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let csv = String::from_utf8_lossy(&out.stdout);
    assert!(csv.starts_with("t,cycle,phase,") && csv.lines().count() == 72, "{csv}");
    assert!(stderr(&out).contains("# Plan:"), "the summary goes to stderr");
    let out = biped_in(
        dir.path(),
        &[
            "simulate",
            root().join("fixtures/scenarios/paper-fuzzy.ron").to_str().unwrap(),
            "--cycles",
            "1",
            "--trace",
            "-",
            "--json",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(String::from_utf8_lossy(&out.stdout).starts_with("t,phase,stance,event,"));
    assert_eq!(String::from_utf8_lossy(&out.stdout).lines().count(), 3501);
    let report: serde_json::Value = serde_json::from_slice(&out.stderr).unwrap();
    assert_eq!(report["outcome"]["status"], "completed");
    assert!(entries(dir.path()).is_empty(), "no file named `-`: {:?}", entries(dir.path()));
}

#[test]
fn the_default_fixtures_are_built_in() {
    let dir = tempfile::tempdir().unwrap();
    let out = biped_in(dir.path(), &["model", "report"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("(built-in fixtures/robot/paper.ron)") && text.contains("Total mass 14.400 kg"),
        "{text}"
    );
    let out = biped_in(dir.path(), &["plan", "--steps", "1"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(String::from_utf8_lossy(&out.stdout).contains("(built-in fixtures/gait/forward.ron)"));
    let out = biped_in(dir.path(), &["control", "eta", "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    // and they are the shipped files
    let built_in = biped_in(dir.path(), &["model", "report", "--json"]);
    let shipped = biped(&["model", "report", "--json", "--robot", "fixtures/robot/paper.ron"]);
    let (a, b): (serde_json::Value, serde_json::Value) =
        (serde_json::from_slice(&built_in.stdout).unwrap(), serde_json::from_slice(&shipped.stdout).unwrap());
    assert_eq!(a["double_support"], b["double_support"]);
}

#[test]
fn the_built_in_copies_are_the_workspace_fixtures() {
    // `crates/cli/defaults/` holds copies so the package builds on its own
    // (`cargo package`); they must stay byte-identical to `fixtures/`.
    let defaults = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("defaults");
    for (copy, original) in [
        ("robot-paper.ron", "robot/paper.ron"),
        ("gait-forward.ron", "gait/forward.ron"),
        ("control-fuzzy.ron", "control/fuzzy.ron"),
    ] {
        assert_eq!(
            std::fs::read_to_string(defaults.join(copy)).unwrap(),
            fixture(original),
            "crates/cli/defaults/{copy} differs from fixtures/{original}: copy it again"
        );
    }
}

#[test]
fn shell_completions_are_printed() {
    for shell in ["bash", "zsh", "fish"] {
        let out = biped(&["completions", shell]);
        assert!(out.status.success(), "{shell}: {}", stderr(&out));
        let script = String::from_utf8_lossy(&out.stdout);
        assert!(
            script.contains("biped") && script.contains("simulate") && script.contains("trace"),
            "{shell}"
        );
    }
    assert_eq!(biped(&["completions", "tcsh"]).status.code(), Some(2));
}
