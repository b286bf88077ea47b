//! Running, resuming and merging sweeps.

use biped_sweep::{
    COMPLETED, Case, CaseResult, Progress, RunOptions, Shard, SweepError, SweepSpec, merge, read_results, run,
};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

fn spec() -> SweepSpec {
    SweepSpec::from_ron(
        r#"(base: "doc.ron", axes: [
            (path: "alpha.value", name: "alpha", values: linspace(0.0, 1.0, 6)),
            (path: "beta", values: list(["p", "q,r", 3, 0.1])),
        ])"#,
    )
    .unwrap()
}

fn columns() -> Vec<String> {
    vec!["y".into(), "z \"quoted\"".into()]
}

fn options(jobs: usize) -> RunOptions {
    RunOptions { jobs, param_columns: Some(spec().param_columns()), ..RunOptions::default() }
}

/// A case: a pseudo-random few ms of work, then values with NaN and statuses that need quoting.
fn work(case: &Case) -> CaseResult {
    std::thread::sleep(Duration::from_millis((case.index as u64 * 7919 + 13) % 5));
    let x = case.params[0].1.as_f64().unwrap();
    match case.index % 7 {
        3 => CaseResult {
            status: "fell: tipping at 0.71 s, \"hard\"\nsecond line".into(),
            values: vec![x, f64::NAN],
        },
        5 => CaseResult::failed("error: infeasible plan (Δ < 0)", 2),
        _ => CaseResult::completed(vec![x * 0.1, x / 3.0 + case.index as f64]),
    }
}

fn run_all(
    out: &Path,
    options: &RunOptions,
    calls: &AtomicUsize,
) -> Result<biped_sweep::Summary, SweepError> {
    let cases = spec().cases().unwrap();
    let f = |c: &Case| {
        calls.fetch_add(1, Ordering::Relaxed);
        work(c)
    };
    run(&cases, &columns(), out, options, f, |_| {})
}

fn reference(dir: &Path) -> String {
    let out = dir.join("reference.csv");
    run_all(&out, &options(1), &AtomicUsize::new(0)).unwrap();
    std::fs::read_to_string(out).unwrap()
}

#[test]
fn output_is_byte_identical_for_any_number_of_jobs() {
    let dir = tempfile::tempdir().unwrap();
    let one = reference(dir.path());
    for jobs in [2, 3, 8] {
        let out = dir.path().join(format!("jobs{jobs}.csv"));
        run_all(&out, &options(jobs), &AtomicUsize::new(0)).unwrap();
        assert_eq!(std::fs::read_to_string(&out).unwrap(), one, "jobs = {jobs}");
    }
    let lines: Vec<&str> = one.lines().collect();
    assert_eq!(lines[0], r#"case,id,alpha,beta,status,y,"z ""quoted""""#);
    let id0 = &spec().cases().unwrap()[0].id;
    assert_eq!(lines[1], format!("0,{id0},0,p,completed,0,0"));
    assert!(lines[2].ends_with(",0,\"q,r\",completed,0,1"), "{}", lines[2]);
    assert!(lines[4].ends_with(",0.1,\"fell: tipping at 0.71 s, \"\"hard\"\""), "{}", lines[4]);
    assert_eq!(lines[5], "second line\",0,NaN");
    assert!(lines[7].ends_with(",0.2,\"q,r\",error: infeasible plan (Δ < 0),NaN,NaN"), "{}", lines[7]);
    // Case 9: alpha = 0.4, beta = "q,r"; floats in shortest round-trip form.
    let id9 = &spec().cases().unwrap()[9].id;
    let row9 = format!("\n9,{id9},0.4,\"q,r\",completed,0.04000000000000001,9.133333333333333\n");
    assert!(one.contains(&row9), "{one}");
    assert_eq!(format!("{},{}", 0.4 * 0.1, 0.4 / 3.0 + 9.0), "0.04000000000000001,9.133333333333333");

    let table = read_results(&dir.path().join("jobs2.csv")).unwrap();
    assert_eq!(table.header, ["case", "id", "alpha", "beta", "status", "y", "z \"quoted\""]);
    assert_eq!(table.rows.len(), 24);
    let status = table.column("status").unwrap();
    assert_eq!(table.rows[3][status], "fell: tipping at 0.71 s, \"hard\"\nsecond line");
    assert_eq!(table.rows[1][3], "q,r");
}

#[test]
fn rows_are_on_disk_as_soon_as_their_predecessors_are_done() {
    let dir = tempfile::tempdir().unwrap();
    let cases = spec().cases().unwrap();
    for jobs in [1, 2] {
        let out = dir.path().join(format!("stream{jobs}.csv"));
        let check = |c: &Case| {
            let rows = read_results(&out).unwrap().rows.len();
            // At most 4 * jobs cases are dispatched ahead of the last row written.
            let at_least = (c.index + 1).saturating_sub(4 * jobs);
            assert!(rows >= at_least, "jobs {jobs}, case {}: {rows} rows on disk", c.index);
            if jobs == 1 {
                assert_eq!(rows, c.index);
            }
            work(c)
        };
        let reports = Mutex::new(Vec::new());
        let summary =
            run(&cases, &columns(), &out, &options(jobs), check, |p| reports.lock().unwrap().push(*p))
                .unwrap();
        let reports = reports.into_inner().unwrap();
        assert_eq!(reports.len(), 24);
        assert!(reports.iter().enumerate().all(|(k, p)| p.done == k + 1 && p.total == 24 && p.skipped == 0));
        let failed = cases.iter().filter(|c| work(c).status != COMPLETED).count();
        assert_eq!(summary, Progress { done: 24, failed, skipped: 0, total: 24 });
        assert_eq!(reports.last(), Some(&summary));
    }
}

#[test]
fn a_resumed_shard_is_not_recomputed() {
    let dir = tempfile::tempdir().unwrap();
    let one = reference(dir.path());
    let out = dir.path().join("out.csv");
    let calls = AtomicUsize::new(0);
    let shard = Some(Shard { index: 1, count: 3 });
    let s = run_all(&out, &RunOptions { shard, ..options(2) }, &calls).unwrap();
    assert_eq!((calls.load(Ordering::Relaxed), s.done, s.total), (8, 8, 8));

    let calls = AtomicUsize::new(0);
    let s = run_all(&out, &RunOptions { resume: true, ..options(2) }, &calls).unwrap();
    assert_eq!(calls.load(Ordering::Relaxed), 16, "only the cases not in the file run");
    assert_eq!((s.done, s.skipped, s.total), (16, 8, 24));
    let ids: std::collections::BTreeSet<String> =
        read_results(&out).unwrap().rows.into_iter().map(|r| r[1].clone()).collect();
    assert_eq!(ids.len(), 24);

    // Resuming a complete file does nothing; merging it alone sorts it into the uninterrupted output.
    let calls = AtomicUsize::new(0);
    let s = run_all(&out, &RunOptions { resume: true, ..options(1) }, &calls).unwrap();
    assert_eq!((calls.load(Ordering::Relaxed), s.done, s.skipped), (0, 0, 24));
    let sorted = dir.path().join("sorted.csv");
    merge(&[out], &sorted, &spec().cases().unwrap()).unwrap();
    assert_eq!(std::fs::read_to_string(sorted).unwrap(), one);
}

#[test]
fn resume_after_an_interrupted_write_recomputes_only_the_missing_cases() {
    let dir = tempfile::tempdir().unwrap();
    let one = reference(dir.path());
    // Cut inside row 6 (case 5), and inside the quoted status of case 3 just after its embedded newline.
    let row_start = |k: usize| {
        one.match_indices('\n')
            .filter(|&(i, _)| one[i + 1..].starts_with(&format!("{k},")))
            .map(|(i, _)| i + 1)
            .next()
            .unwrap()
    };
    let embedded = one.find("\nsecond line").unwrap() + 1;
    let mid_char = one.find('Δ').unwrap() + 1;
    for (cut, kept) in
        [(row_start(5) + 9, 5), (embedded, 3), (mid_char, 5), (row_start(10), 10), (one.len(), 24), (10, 0)]
    {
        let out = dir.path().join("cut.csv");
        std::fs::write(&out, &one.as_bytes()[..cut]).unwrap();
        let calls = AtomicUsize::new(0);
        let s = run_all(&out, &RunOptions { resume: true, ..options(2) }, &calls).unwrap();
        assert_eq!((calls.load(Ordering::Relaxed), s.skipped), (24 - kept, kept), "cut at {cut}");
        assert_eq!(std::fs::read_to_string(&out).unwrap(), one, "cut at {cut}");
    }
    // Without resume an existing file is overwritten; resume into a missing file starts it.
    let out = dir.path().join("cut.csv");
    std::fs::write(&out, "junk\n").unwrap();
    run_all(&out, &options(2), &AtomicUsize::new(0)).unwrap();
    assert_eq!(std::fs::read_to_string(&out).unwrap(), one);
    let fresh = dir.path().join("fresh.csv");
    run_all(&fresh, &RunOptions { resume: true, ..options(2) }, &AtomicUsize::new(0)).unwrap();
    assert_eq!(std::fs::read_to_string(&fresh).unwrap(), one);
}

#[test]
fn resume_rejects_a_file_of_another_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let one = reference(dir.path());
    let out = dir.path().join("other.csv");
    std::fs::write(&out, one.replacen("alpha", "gamma", 1)).unwrap();
    let e = run_all(&out, &RunOptions { resume: true, ..options(1) }, &AtomicUsize::new(0)).unwrap_err();
    assert!(matches!(e, SweepError::Header { .. }), "{e}");
    assert!(e.to_string().contains("case,id,gamma,beta"), "{e}");

    let id0 = &spec().cases().unwrap()[0].id;
    std::fs::write(&out, one.replacen(id0.as_str(), "0123456789abcdef", 1)).unwrap();
    let e = run_all(&out, &RunOptions { resume: true, ..options(1) }, &AtomicUsize::new(0)).unwrap_err();
    assert!(
        matches!(e, SweepError::Csv { line: 2, .. }) && e.to_string().contains("0123456789abcdef"),
        "{e}"
    );
}

fn shards(dir: &Path) -> Vec<PathBuf> {
    (0..3)
        .map(|i| {
            let out = dir.join(format!("results-{i}.csv"));
            let shard = Some(Shard { index: i, count: 3 });
            run_all(&out, &RunOptions { shard, ..options(2) }, &AtomicUsize::new(0)).unwrap();
            out
        })
        .collect()
}

#[test]
fn merged_shards_equal_a_single_run() {
    let dir = tempfile::tempdir().unwrap();
    let one = reference(dir.path());
    let cases = spec().cases().unwrap();
    let parts = shards(dir.path());
    let all = dir.path().join("all.csv");
    let s = merge(&[parts[2].clone(), parts[0].clone(), parts[1].clone()], &all, &cases).unwrap();
    assert_eq!(std::fs::read_to_string(&all).unwrap(), one);
    assert_eq!((s.done, s.total), (24, 24));
    assert_eq!(s.failed, cases.iter().filter(|c| work(c).status != COMPLETED).count());
}

#[test]
fn merge_lists_missing_and_duplicated_ids() {
    let dir = tempfile::tempdir().unwrap();
    let cases = spec().cases().unwrap();
    let parts = shards(dir.path());
    let all = dir.path().join("all.csv");
    match merge(&parts[..2], &all, &cases) {
        Err(SweepError::Merge { missing, duplicated, unknown }) => {
            let shard2: Vec<String> =
                cases.iter().filter(|c| c.index % 3 == 2).map(|c| c.id.clone()).collect();
            assert_eq!((missing, duplicated, unknown), (shard2, vec![], vec![]));
        }
        other => panic!("{other:?}"),
    }
    let twice = [parts[0].clone(), parts[1].clone(), parts[2].clone(), parts[1].clone()];
    let e = merge(&twice, &all, &cases).unwrap_err();
    match &e {
        SweepError::Merge { missing, duplicated, .. } => {
            assert!(missing.is_empty());
            assert_eq!(duplicated.len(), 8);
            assert!(duplicated.iter().all(|id| e.to_string().contains(id.as_str())));
        }
        other => panic!("{other:?}"),
    }
    assert!(!all.exists(), "nothing is written on error");
    // A shard still being written (incomplete last row) is refused.
    let text = std::fs::read_to_string(&parts[2]).unwrap();
    std::fs::write(&parts[2], &text[..text.len() - 3]).unwrap();
    assert!(matches!(merge(&parts, &all, &cases), Err(SweepError::Csv { .. })));
}

#[test]
fn a_wrong_length_result_is_an_error_after_the_rows_before_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("short.csv");
    let cases = spec().cases().unwrap();
    let f = |c: &Case| if c.index == 4 { CaseResult::completed(vec![1.0]) } else { work(c) };
    let e = run(&cases, &columns(), &out, &options(1), f, |_| {}).unwrap_err();
    assert!(matches!(e, SweepError::ResultLength { index: 4, expected: 2, found: 1, .. }), "{e}");
    assert_eq!(read_results(&out).unwrap().rows.len(), 4);
    let e = run(&cases, &columns(), &out, &options(3), f, |_| {}).unwrap_err();
    assert!(matches!(e, SweepError::ResultLength { index: 4, .. }), "{e}");
    assert_eq!(read_results(&out).unwrap().rows.len(), 4);
    for jobs in [0, biped_sweep::MAX_JOBS + 1, usize::MAX] {
        assert!(matches!(
            run(&cases, &columns(), &out, &options(jobs), work, |_| {}),
            Err(SweepError::Invalid { ref field, .. }) if field == "jobs"
        ));
    }
}

#[test]
fn a_panicking_case_stops_the_run_and_propagates() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("panic.csv");
    let cases = spec().cases().unwrap();
    let f = |c: &Case| if c.index == 6 { panic!("case 6 blew up") } else { work(c) };
    let result = std::panic::catch_unwind(|| run(&cases, &columns(), &out, &options(3), f, |_| {}));
    assert!(result.is_err());
    assert_eq!(read_results(&out).unwrap().rows.len(), 6, "the rows before it are kept");
}
