//! `cargo xtask reproduce` writes its report, CSVs and figures whole or not
//! at all: a failed study leaves the previous outputs and no staging folder.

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

#[test]
fn outputs_are_replaced_whole_or_kept() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = out.to_str().unwrap();
    let ok = xtask(&["reproduce", "--out", o, "--cycles", "1"]);
    assert!(ok.status.success(), "{}", String::from_utf8_lossy(&ok.stderr));
    assert_eq!(names(&out), ["comparison-glued.csv", "comparison.csv", "figures", "maps", "report.md"]);
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.starts_with("# Reproduction"));
    // a study that fails part way (a broken scenario file) changes nothing
    let scenarios = dir.path().join("scenarios");
    std::fs::create_dir(&scenarios).unwrap();
    for e in std::fs::read_dir(root().join("fixtures/scenarios")).unwrap() {
        let p = e.unwrap().path();
        let text = std::fs::read_to_string(&p)
            .unwrap()
            .replace("file(\"../", &format!("file(\"{}/fixtures/", root().display()));
        std::fs::write(scenarios.join(p.file_name().unwrap()), text).unwrap();
    }
    std::fs::write(scenarios.join("zz-broken.ron"), "(name: \"zz-broken\", cycles: 1,").unwrap();
    let failed =
        xtask(&["reproduce", "--out", o, "--cycles", "1", "--scenarios", scenarios.to_str().unwrap()]);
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
    let missing = xtask(&["reproduce", "--out", o, "--scenarios", "no/such/folder"]);
    let err = String::from_utf8_lossy(&missing.stderr);
    assert!(err.contains("no/such/folder: cannot read") && !err.contains("cannot write"), "{err}");
}
