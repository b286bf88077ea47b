//! The claims' text follows the fixtures: swapping the paper's fuzzy sets
//! for the variant whose regulator vanishes on the surface changes the
//! chattering verdict and its evidence, with every number recomputed.

use biped_study::Scenario;
use biped_study::claims::{CLAIM_PUSH, CLAIM_ROBUST, CLAIM_ZMP, ControllerKind, Verdict, eta_at_zero};
use biped_study::reproduce::{Overrides, claims, claims_markdown, run_cells};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scenarios(fuzzy: &str) -> Vec<(PathBuf, Scenario)> {
    let dir = root().join("fixtures/scenarios");
    let controller: biped_control::ControllerParams =
        biped_config::load(&root().join("fixtures/control").join(fuzzy)).unwrap();
    ["paper-fuzzy.ron", "smc-bl-nominal.ron", "paper-smc.ron"]
        .iter()
        .map(|f| {
            let path = dir.join(f);
            let mut s = Scenario::load(&path).unwrap();
            if *f == "paper-fuzzy.ron" {
                s.controller = controller.clone();
            }
            (path, s)
        })
        .collect()
}

const CLAIM: &str = biped_study::claims::CLAIM_CHATTER;

#[test]
fn swapping_the_fuzzy_fixture_changes_the_chattering_verdict_text() {
    let overrides = Overrides { cycles: Some(1), ..Overrides::default() };
    let mut texts = Vec::new();
    for fuzzy in ["fuzzy.ron", "fuzzy-zero.ron"] {
        let list = scenarios(fuzzy);
        let cells = run_cells(&list, overrides, false).unwrap();
        let all = claims(&cells);
        let claim =
            all.iter().find(|c| c.claim == CLAIM).unwrap_or_else(|| panic!("{fuzzy}: no chattering claim"));
        assert_eq!(claim.judged.len(), 1, "{fuzzy}");
        let j = &claim.judged[0];
        let params = &list[0].1.controller;
        let e0 = eta_at_zero(params).unwrap();
        let e0_text = format!("η̂(0) = {}", biped_study::reproduce::sig(e0));
        assert!(j.evidence.contains(&e0_text), "{fuzzy}: {e0_text} not in {}", j.evidence);
        let fs = cells[0].summary();
        let hf = format!("HF torque RMS {} N m", biped_study::reproduce::sig(fs.hf_torque_rms_nm));
        assert!(j.evidence.contains(&hf), "{fuzzy}: {hf} not in {}", j.evidence);
        match ControllerKind::of(params) {
            ControllerKind::Fuzzy => {
                assert!(e0 > 0.0 && j.evidence.contains("> 0 leaves a switching gain"), "{}", j.evidence);
                assert_ne!(j.verdict, Verdict::Holds, "the paper's sets keep switching: {}", j.evidence);
            }
            ControllerKind::FuzzyVanishing => {
                assert!(j.evidence.contains("no switching gain is left"), "{}", j.evidence);
                assert!(!j.evidence.contains("> 0 leaves"), "{}", j.evidence);
            }
            k => panic!("{fuzzy}: {k:?}"),
        }
        // the claims on the paper's sets say so when their runs are absent
        let verdict = |name: &str| {
            let c = all.iter().find(|c| c.claim == name).unwrap_or_else(|| panic!("{fuzzy}: {name} missing"));
            assert_eq!(c.judged.len(), 1, "{fuzzy}: {name}");
            c.judged[0].clone()
        };
        let zmp = verdict(CLAIM_ZMP);
        match ControllerKind::of(params) {
            ControllerKind::Fuzzy => assert_ne!(zmp.verdict, Verdict::NotJudged, "{}", zmp.evidence),
            _ => {
                assert_eq!(zmp.verdict, Verdict::NotJudged);
                assert!(zmp.evidence.contains("fuzzy SMC with η̂(0) > 0"), "{}", zmp.evidence);
            }
        }
        // no model-error or push run in this set, whatever the fuzzy fixture
        assert_eq!(verdict(CLAIM_PUSH).verdict, Verdict::NotJudged);
        let robust = all.iter().find(|c| c.claim == CLAIM_ROBUST).unwrap();
        assert_eq!(robust.judged.len(), 2, "both readings");
        assert!(robust.judged.iter().all(|j| j.verdict == Verdict::NotJudged));
        texts.push(claims_markdown(&all));
    }
    assert_ne!(texts[0], texts[1]);
}
