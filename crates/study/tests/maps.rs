//! A map's text is computed from its runs: the count of walked cases and
//! the walked values follow the results table.

use biped_study::maps::{map_text, run_map};
use std::path::Path;

#[test]
fn a_maps_text_follows_its_results() {
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/maps/sgn-rate.ron");
    let dir = tempfile::tempdir().unwrap();
    let run = run_map(&spec, dir.path(), Some(1), 2).unwrap();
    let status = run.table.column("status").unwrap();
    let walked: Vec<&Vec<String>> = run.table.rows.iter().filter(|r| r[status] == "completed").collect();
    let text = map_text(&run);
    assert!(text.starts_with(&format!("walks {} of {} cases", walked.len(), run.table.rows.len())), "{text}");
    // every walked control period is named, and a period where nothing walked is not
    let dt = run.table.column("control_dt").unwrap();
    for r in &run.table.rows {
        let v: f64 = r[dt].parse().unwrap();
        let named = text.contains(&format!("control_dt = {}:", biped_study::reproduce::sig(v)));
        let any = walked.iter().any(|w| w[dt] == r[dt]);
        assert_eq!(named, any, "control_dt {v}: {text}");
    }
}
