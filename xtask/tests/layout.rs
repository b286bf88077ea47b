//! Every integration-test file of the workspace is built. A crate whose
//! tests are one binary (`autotests = false`, `tests/main.rs` declaring a
//! module per file) would otherwise drop a new file silently: each `.rs`
//! file directly in its `tests/` must be a `[[test]]` target of its
//! Cargo.toml or a module that such a target declares.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The `path = "tests/…"` of the manifest's `[[test]]` targets.
fn test_targets(manifest: &str) -> Vec<String> {
    let mut targets = Vec::new();
    let mut in_test = false;
    for line in manifest.lines().map(str::trim) {
        if line.starts_with('[') {
            in_test = line == "[[test]]";
        } else if in_test && let Some(p) = line.strip_prefix("path = \"") {
            targets.push(p.trim_end_matches('"').to_owned());
        }
    }
    targets
}

/// The file names (`x.rs`) of the modules `mod x;` a target declares
/// without a `#[path]` (those are shared helpers outside the folder); a
/// module may also be a folder (`x/mod.rs`).
fn modules(target: &Path) -> BTreeSet<String> {
    let text = std::fs::read_to_string(target).unwrap_or_else(|e| panic!("{}: {e}", target.display()));
    let mut out = BTreeSet::new();
    let mut pathed = false;
    for line in text.lines().map(str::trim) {
        if let Some(m) = line.strip_prefix("mod ").and_then(|m| m.strip_suffix(';'))
            && !pathed
        {
            out.insert(format!("{m}.rs"));
        }
        pathed = line.starts_with("#[path");
    }
    out
}

#[test]
fn every_test_file_is_a_target_or_a_module_of_one() {
    let mut checked = 0;
    let crates = std::fs::read_dir(root().join("crates")).unwrap().map(|e| e.unwrap().path());
    for dir in crates.chain([root().join("xtask")]) {
        let manifest = std::fs::read_to_string(dir.join("Cargo.toml")).unwrap();
        if !manifest.lines().any(|l| l.trim() == "autotests = false") {
            continue;
        }
        let targets = test_targets(&manifest);
        assert!(!targets.is_empty(), "{}: autotests = false and no [[test]]", dir.display());
        let tests = dir.join("tests");
        let mut built = BTreeSet::new();
        for t in &targets {
            let file = dir.join(t);
            assert!(file.is_file(), "{}: [[test]] path {t} is not a file", dir.display());
            built.insert(file.file_name().unwrap().to_string_lossy().into_owned());
            for m in modules(&file) {
                let folder = tests.join(m.trim_end_matches(".rs")).join("mod.rs");
                assert!(
                    tests.join(&m).is_file() || folder.is_file(),
                    "{t} declares a module {m} with no file"
                );
                built.insert(m);
            }
        }
        for e in std::fs::read_dir(&tests).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "rs") {
                let name = p.file_name().unwrap().to_string_lossy().into_owned();
                assert!(built.contains(&name), "{} is neither a [[test]] nor a module of one", p.display());
                checked += 1;
            }
        }
    }
    // the nine crates with one test binary and their files (a lower bound:
    // more files may come, none may be lost from the check)
    assert!(checked >= 60, "{checked} files checked");
}
