#[test]
fn probe() {
    let p = std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fixtures/scenarios/fuzzy-model-heavy.ron"
    ));
    let mut s = biped_study::Scenario::load(p).unwrap();
    s.uncertainty.all = 0.2;
    s.cycles = 1;
    let r = s
        .prepare(p)
        .unwrap()
        .run(|x| {
            if x.t > 0.69 && x.t < 0.71 {
                println!(
                    "t {:.3} {:?} e {:?}\n   cmd {:?}\n   cop {:.4} sup {:?} rear {:?} front {:?} q0 {:.4}",
                    x.t,
                    x.phase,
                    x.error.map(|v| (v * 1e4).round() / 10.0),
                    x.command.map(|v| (v * 100.0).round() / 100.0),
                    x.contact.cop,
                    x.contact.support,
                    x.contact.rear,
                    x.contact.front,
                    x.q[0]
                );
            }
        })
        .unwrap();
    println!(
        "{} toe angle {:e} height {:e}",
        r.outcome, r.metrics.contact.max_toe_off_foot_angle, r.metrics.contact.max_toe_off_ankle_height
    );
}
