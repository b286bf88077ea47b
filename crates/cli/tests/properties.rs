//! Every input surface of `biped` (robot, gait, controller and scenario
//! RON; `model eval` JSON), fed the shipped fixtures with random mutations
//! (dropped fields, swapped types, magnitudes of 1e±300, NaN and inf,
//! negative and zero values, huge counts), ends in bounded time with either
//! a clean error (exit 1, a message, no panic) or a result in which every
//! number is finite.

use crate::mutate;

use proptest::prelude::*;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Far above any run here (the slowest takes well under a second).
const TIME_LIMIT: Duration = Duration::from_secs(60);

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn fixture(rel: &str) -> String {
    std::fs::read_to_string(root().join("fixtures").join(rel)).unwrap()
}

/// Writes `text` to a fresh file in a per-process scratch folder.
fn scratch(name: &str, text: &str) -> PathBuf {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static N: AtomicUsize = AtomicUsize::new(0);
    let dir = std::env::temp_dir().join(format!("biped-cli-props-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(format!("{}-{name}", N.fetch_add(1, Ordering::Relaxed)));
    std::fs::write(&p, text).unwrap();
    p
}

/// Runs `biped args`, killing it past [`TIME_LIMIT`]; returns (exit code, stdout, stderr).
fn run(args: &[&str]) -> (i32, String, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_biped"))
        .args(args)
        .current_dir(root())
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("runs");
    let (mut out, mut err) = (child.stdout.take().unwrap(), child.stderr.take().unwrap());
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        out.read_to_string(&mut s).map(|_| s).unwrap_or_default()
    });
    let err_reader = std::thread::spawn(move || {
        let mut s = String::new();
        err.read_to_string(&mut s).map(|_| s).unwrap_or_default()
    });
    let started = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if started.elapsed() > TIME_LIMIT {
            let _ = child.kill();
            panic!("`biped {}` still running after {TIME_LIMIT:?}", args.join(" "));
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let (stdout, stderr) = (reader.join().unwrap(), err_reader.join().unwrap());
    (status.code().unwrap_or(-1), stdout, stderr)
}

/// A JSON `null` is allowed only where the output documents one.
/// (`planned_t` of an event is null where the plan has no such instant (docs/simulation.md);
/// `motors` of `model report` is null where the robot file has none, unlimited motors
/// (docs/cli.md).)
const NULLABLE: [&str; 4] = ["Psi", "heel_strike", "planned_t", "motors"];

fn no_null(v: &serde_json::Value, key: &str) -> Result<(), String> {
    match v {
        serde_json::Value::Null if !NULLABLE.contains(&key) => Err(format!("`{key}` is null")),
        serde_json::Value::Array(a) => a.iter().try_for_each(|x| no_null(x, key)),
        serde_json::Value::Object(m) => m.iter().try_for_each(|(k, x)| no_null(x, k)),
        _ => Ok(()),
    }
}

/// The property: a clean error, or a finite result (exit 3 is a fall, a result too).
fn clean(args: &[&str], input: &str) -> Result<(), TestCaseError> {
    let (code, stdout, stderr) = run(args);
    let context = || format!("`biped {}` exit {code}\ninput:\n{input}\nstderr: {stderr}", args.join(" "));
    prop_assert!(!stderr.contains("panicked"), "panic: {}", context());
    match code {
        1 => {
            prop_assert!(stderr.starts_with("error: "), "{}", context());
            prop_assert!(stdout.is_empty(), "output before the error: {}", context());
        }
        0 | 3 => {
            if args.contains(&"--json") || args[..2] == ["model", "eval"] {
                let v: serde_json::Value = serde_json::from_str(&stdout)
                    .map_err(|e| TestCaseError::fail(format!("not JSON ({e}): {}", context())))?;
                no_null(&v, "").map_err(|e| TestCaseError::fail(format!("{e}: {}", context())))?;
            }
            for word in ["NaN", "inf"] {
                prop_assert!(
                    !stdout.split(|c: char| !c.is_alphanumeric()).any(|w| w == word),
                    "`{word}` printed: {}\n{stdout}",
                    context()
                );
            }
        }
        other => prop_assert!(false, "exit status {other}: {}", context()),
    }
    Ok(())
}

/// 40 cases per surface (`PROPTEST_CASES` overrides it for a longer
/// search); the seed is `PROPTEST_RNG_SEED`, fixed for cargo's runs in
/// `.cargo/config.toml` (docs/development.md).
fn config() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES").ok().and_then(|c| c.parse().ok()).unwrap_or(40);
    ProptestConfig { cases, failure_persistence: None, ..ProptestConfig::default() }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn robot_files(m in mutate::mutations()) {
        let text = mutate::apply(&fixture("robot/paper.ron"), &m);
        let p = scratch("robot.ron", &text);
        let p = p.to_str().unwrap();
        clean(&["model", "report", "--robot", p, "--json"], &text)?;
        clean(&["model", "eval", "--robot", p, "--states", "fixtures/states/example.json"], &text)?;
        clean(&["plan", "--robot", p, "--steps", "1", "--json"], &text)?;
    }

    #[test]
    fn gait_files(m in mutate::mutations()) {
        let text = mutate::apply(&fixture("gait/forward.ron"), &m);
        let p = scratch("gait.ron", &text);
        clean(&["plan", "--gait", p.to_str().unwrap(), "--steps", "2", "--json"], &text)?;
    }

    #[test]
    fn controller_files(m in mutate::mutations()) {
        let text = mutate::apply(&fixture("control/fuzzy.ron"), &m);
        let p = scratch("controller.ron", &text);
        clean(&["control", "eta", "--controller", p.to_str().unwrap(), "--json"], &text)?;
        let scenario = fixture("scenarios/paper-fuzzy.ron")
            .replace("file(\"../", &format!("file(\"{}/fixtures/", root().display()))
            .replace(&format!("{}/fixtures/control/fuzzy.ron", root().display()), p.to_str().unwrap());
        let s = scratch("scenario.ron", &scenario);
        clean(&["simulate", s.to_str().unwrap(), "--cycles", "1", "--json"], &text)?;
    }

    #[test]
    fn scenario_files(m in mutate::mutations(), which in 0usize..3) {
        let name = ["paper-fuzzy-push.ron", "smc-bl-real-heavy.ron", "paper-smc.ron"][which];
        let base = fixture(&format!("scenarios/{name}"))
            .replace("file(\"../", &format!("file(\"{}/fixtures/", root().display()));
        let text = mutate::apply(&base, &m);
        let p = scratch("scenario.ron", &text);
        clean(&["simulate", p.to_str().unwrap(), "--json"], &text)?;
    }

    #[test]
    fn eval_states(m in mutate::mutations()) {
        let text = mutate::apply(&fixture("states/example.json"), &m);
        let p = scratch("states.json", &text);
        clean(&["model", "eval", "--states", p.to_str().unwrap()], &text)?;
    }
}

#[test]
fn the_mutator_reaches_numbers_words_and_lines() {
    let text = "(a: 1.5e-3, // 7\n b: \"s 9\", c: left)";
    let m = |kind, at, value| mutate::Mutation::new(kind, at, value);
    assert_eq!(mutate::apply(text, &[m(0, 0, 6)]), "(a: NaN, // 7\n b: \"s 9\", c: left)");
    assert_eq!(mutate::apply(text, &[m(2, 3, 20)]), "(a: 1.5e-3, // 7\n b: \"s 9\", c: true)");
    assert_eq!(mutate::apply(text, &[m(3, 1, 0)]), "(a: 1.5e-3, // 7");
    assert!(Path::new(&root()).join("fixtures").is_dir());
}
