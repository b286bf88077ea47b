//! Snapshot regression of the study's results, on a one-cycle horizon
//! (the full two-cycle study is `cargo xtask reproduce`): the comparison
//! table with the claims, the glued-feet table, and the summary of every
//! shipped sweep. Numbers are rounded to three significant digits, so the
//! snapshots are stable across machines while any change of the physics,
//! the controllers or the metrics shows up in review.
use biped_study::claims::Gains;
use biped_study::reproduce::{
    Overrides, claims, claims_markdown, comparison_table, contact_model, run_tagged, sig, study_scenarios,
    tuned_gains, tuned_scenarios, tuning_markdown,
};
use biped_study::sweep::Sweep;
use biped_sweep::RunOptions;
use std::path::{Path, PathBuf};

fn fixtures(dir: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures").join(dir)
}

#[test]
fn comparison_table_and_claims_one_cycle() {
    let list = study_scenarios(&fixtures("scenarios")).unwrap();
    let tuned = tuned_gains(&fixtures("control/tuned")).unwrap();
    let mut all: Vec<_> = list.iter().map(|(p, s)| (p.clone(), s.clone(), Gains::Default)).collect();
    all.extend(tuned_scenarios(&list, &tuned).unwrap());
    let cells = run_tagged(&all, Overrides { cycles: Some(1), ..Overrides::default() }, false).unwrap();
    let text = format!(
        "{}\n{}\n{}",
        tuning_markdown(&tuned),
        comparison_table(&cells),
        claims_markdown(&claims(&cells))
    );
    insta::assert_snapshot!("comparison_one_cycle", text);
    // the paper's idealisation: scheduled switches, glued feet
    let glued = run_tagged(&all, Overrides::idealised(Some(1)), false).unwrap();
    let text = format!("{}\n{}", contact_model(&glued), comparison_table(&glued));
    insta::assert_snapshot!("comparison_glued_one_cycle", text);
}

/// A sweep's results, one line per case: parameters, status and the
/// headline metrics, rounded.
fn summary(sweep: &Sweep, csv: &Path) -> String {
    let t = biped_sweep::read_results(csv).unwrap();
    let keep =
        ["completed", "t_end_s", "rms_error_mrad", "max_error_mrad", "hf_torque_rms_nm", "zmp_min_margin_mm"];
    let params = sweep.spec.param_columns();
    let mut out = format!("{} | status | {}\n", params.join(" | "), keep.join(" | "));
    for row in &t.rows {
        let mut line: Vec<String> = params.iter().map(|p| row[t.column(p).unwrap()].clone()).collect();
        let status = &row[t.column("status").unwrap()];
        // the reason's numbers are in the metrics; keep the kind only
        line.push(status.split(" (").next().unwrap_or(status).to_owned());
        for k in keep {
            let v: f64 = row[t.column(k).unwrap()].parse().unwrap();
            line.push(sig(v));
        }
        out.push_str(&line.join(" | "));
        out.push('\n');
    }
    out
}

#[test]
fn every_shipped_sweep_one_cycle() {
    let dir = tempfile::tempdir().unwrap();
    for spec in ["uncertainty", "boundary-layer", "control-rate"] {
        let mut sweep = Sweep::load(&fixtures("sweeps").join(format!("{spec}.ron"))).unwrap();
        sweep.set_cycles(1).unwrap();
        let columns = Sweep::columns();
        let mut files = Vec::new();
        for jobs in [1, 2] {
            let out = dir.path().join(format!("{spec}-{jobs}.csv"));
            let options =
                RunOptions { jobs, param_columns: Some(sweep.spec.param_columns()), ..Default::default() };
            biped_sweep::run(&sweep.cases, &columns, &out, &options, |c| sweep.run_case(c), |_| {}).unwrap();
            files.push(std::fs::read(&out).unwrap());
        }
        assert_eq!(files[0], files[1], "{spec}: results differ between 1 and 2 jobs");
        let text = summary(&sweep, &dir.path().join(format!("{spec}-1.csv")));
        insta::assert_snapshot!(format!("sweep_{}", spec.replace('-', "_")), text);
    }
}
