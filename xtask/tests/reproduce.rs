//! `cargo xtask reproduce` writes its report, CSVs and figures whole or not
//! at all: a failed study leaves the previous outputs and no staging folder.
//! The whole shipped study at one cycle is run once in the test command, by
//! the study's figure-layout test (`crates/study/tests/figure_layout.rs`);
//! here a small study of every kind of input (paper scenarios, a map, a
//! scenario beyond the paper) shows the command's own behaviour, and the
//! defaults are checked to be the shipped folders.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn xtask(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_xtask")).args(args).current_dir(root()).output().expect("runs")
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into()).collect();
    v.sort();
    v
}

/// Copies `fixtures/<kind>/<name>.ron` into `dir/<kind>/`, its `file("../…")`
/// references pointed at the repository's fixtures.
fn copy_fixture(dir: &Path, kind: &str, name: &str) {
    let to = dir.join(kind);
    std::fs::create_dir_all(&to).unwrap();
    let from = root().join("fixtures").join(kind).join(format!("{name}.ron"));
    let text = std::fs::read_to_string(&from)
        .unwrap()
        .replace("file(\"../", &format!("file(\"{}/fixtures/", root().display()));
    std::fs::write(to.join(format!("{name}.ron")), text).unwrap();
}

#[test]
fn the_defaults_are_the_shipped_folders() {
    let help = xtask(&["reproduce", "--help"]);
    assert!(help.status.success());
    let text = String::from_utf8_lossy(&help.stdout);
    let defaults: Vec<&str> = text
        .split("[default: ")
        .skip(1)
        .map(|s| s.split(']').next().unwrap())
        .filter(|d| d.starts_with("fixtures/"))
        .collect();
    assert_eq!(
        defaults,
        ["fixtures/scenarios", "fixtures/control/tuned", "fixtures/maps", "fixtures/beyond"],
        "{text}"
    );
    for d in defaults {
        let dir = root().join(d);
        assert!(dir.is_dir(), "{}", dir.display());
        assert!(
            std::fs::read_dir(&dir).unwrap().any(|e| e
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "ron"))
        );
    }
}

#[test]
fn outputs_are_replaced_whole_or_kept() {
    let dir = tempfile::tempdir().unwrap();
    for s in ["paper-smc", "paper-fuzzy"] {
        copy_fixture(dir.path(), "scenarios", s);
    }
    // the map's base, "../scenarios/paper-smc.ron", is the copy above
    copy_fixture(dir.path(), "maps", "sgn-rate");
    copy_fixture(dir.path(), "beyond", "robust-push");
    let folder = |k: &str| dir.path().join(k).to_str().unwrap().to_owned();
    let (scenarios, maps, beyond) = (folder("scenarios"), folder("maps"), folder("beyond"));
    let out = dir.path().join("out");
    let o = out.to_str().unwrap();
    let study = |o: &str, scenarios: &str| {
        xtask(&[
            "reproduce",
            "--out",
            o,
            "--cycles",
            "1",
            "--scenarios",
            scenarios,
            "--maps",
            &maps,
            "--beyond",
            &beyond,
        ])
    };
    let ok = study(o, &scenarios);
    assert!(ok.status.success(), "{}", String::from_utf8_lossy(&ok.stderr));
    assert_eq!(names(&out), ["comparison-glued.csv", "comparison.csv", "figures", "maps", "report.md"]);
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.starts_with("# Reproduction"));
    for part in ["| SMC sgn |", "| fuzzy SMC |", "sgn-rate", "robust-push", "## Beyond the paper"] {
        assert!(report.contains(part), "{part} in the report");
    }
    // a study that fails part way (a broken scenario file) changes nothing
    std::fs::write(dir.path().join("scenarios/zz-broken.ron"), "(name: \"zz-broken\", cycles: 1,").unwrap();
    let failed = study(o, &scenarios);
    let err = String::from_utf8_lossy(&failed.stderr);
    assert_eq!(failed.status.code(), Some(1), "{err}");
    assert!(err.contains("zz-broken.ron"), "{err}");
    assert_eq!(
        names(&out),
        ["comparison-glued.csv", "comparison.csv", "figures", "maps", "report.md"],
        "no staging left"
    );
    assert_eq!(std::fs::read_to_string(out.join("report.md")).unwrap(), report);
    // a missing scenario folder is unreadable, not unwritable
    let missing = study(o, "no/such/folder");
    let err = String::from_utf8_lossy(&missing.stderr);
    assert!(err.contains("no/such/folder: cannot read") && !err.contains("cannot write"), "{err}");
}
