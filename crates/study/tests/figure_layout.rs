//! Every figure the study writes has a clean text layout: each text box
//! (estimated conservatively per character by `biped_plot::text_boxes`)
//! lies inside its canvas and no two overlap.

use std::path::PathBuf;

#[test]
fn every_study_figure_has_its_texts_inside_the_canvas_and_apart() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let out = tempfile::tempdir().unwrap();
    let written = biped_study::reproduce::write_reproduction(
        &root.join("fixtures/scenarios"),
        biped_study::reproduce::Extras {
            tuned: Some(&root.join("fixtures/control/tuned")),
            maps: Some(&root.join("fixtures/maps")),
            beyond: Some(&root.join("fixtures/beyond")),
        },
        out.path(),
        Some(1),
    )
    .unwrap();
    let figures: Vec<&PathBuf> =
        written.iter().filter(|p| p.extension().is_some_and(|e| e == "svg")).collect();
    assert!(figures.len() >= 9, "{figures:?}");
    let mut problems = Vec::new();
    for f in figures {
        let svg = std::fs::read_to_string(f).unwrap();
        assert!(!biped_plot::text_boxes(&svg).is_empty(), "{} has texts", f.display());
        for p in biped_plot::layout_problems(&svg) {
            problems.push(format!("{}: {p}", f.file_name().unwrap().to_string_lossy()));
        }
    }
    assert!(problems.is_empty(), "{} layout problems:\n{}", problems.len(), problems.join("\n"));
}
