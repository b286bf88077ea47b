//! The closed loop on the shipped fixtures, with the paper's scheduled
//! switching: on the exact model, computed torque walks the whole plan and
//! tracks it closely (the only error is the sample-and-hold), the
//! boundary-layer and fuzzy sliding modes walk a cycle, and a run (outcome,
//! metrics, peak torque) is bit-for-bit repeatable.

use crate::common::{scheduled, simulate_with};
use biped_sim::{Integrator, Metrics, Outcome, SimSettings};

fn simulate(
    name: &str,
    cycles: usize,
    settings: SimSettings,
    observe: impl FnMut(&biped_sim::Sample),
) -> (Outcome, Metrics) {
    simulate_with(name, cycles, settings, vec![], observe)
}

fn run(name: &str, cycles: usize) -> (Outcome, Metrics, f64) {
    let mut peak: f64 = 0.0;
    let (o, m) =
        simulate(name, cycles, scheduled(), |s| peak = s.torque.iter().fold(peak, |a, t| a.max(t.abs())));
    (o, m, peak)
}

#[test]
fn computed_torque_on_the_exact_model_walks_the_plan() {
    let (outcome, m, peak) = run("ctm", 2);
    println!("ctm: {outcome:?}, max error {:.3e} rad, peak torque {peak:.2} N m", m.tracking.max());
    assert_eq!(outcome, Outcome::Completed);
    assert!(m.tracking.max() < 1e-3, "max tracking error {}", m.tracking.max());
    // the integrated closed chain keeps its heel (Baumgarte-stabilised KKT)
    assert!(m.tracking.max_heel_drift < 1e-9, "heel drift {:e} m", m.tracking.max_heel_drift);
    println!("heel drift {:e} m", m.tracking.max_heel_drift);
}

#[test]
fn smooth_sliding_mode_variants_walk_a_cycle_on_the_exact_model() {
    for name in ["smc-bl", "fuzzy"] {
        let (outcome, m, peak) = run(name, 1);
        println!("{name}: {outcome:?}, max error {:.3e} rad, peak torque {peak:.2} N m", m.tracking.max());
        assert_eq!(outcome, Outcome::Completed, "{name}");
        assert!(m.tracking.max() < 5e-3, "{name}: max tracking error {}", m.tracking.max());
    }
}

#[test]
fn runs_are_repeatable_to_the_bit() {
    let a = run("smc", 1);
    let b = run("smc", 1);
    assert_eq!(format!("{a:?}"), format!("{b:?}"));
}

#[test]
fn centre_of_pressure_equals_the_zmp_of_the_simulated_motion() {
    let (mut worst, mut n, mut min_margin): (f64, usize, f64) = (0.0, 0, f64::INFINITY);
    let (outcome, _) = simulate("smc-bl", 1, scheduled(), |s| {
        worst = worst.max((s.contact.zmp - s.contact.cop).abs());
        min_margin =
            min_margin.min((s.contact.cop - s.contact.support[0]).min(s.contact.support[1] - s.contact.cop));
        n += 1;
    });
    assert_eq!(outcome, Outcome::Completed);
    assert_eq!(n, 3500);
    assert!(worst < 1e-9, "ZMP and CoP differ by {worst:e} m");
    assert!(min_margin > 0.0);
}

/// The last sample of a one-cycle run (tracking errors and torques).
fn last_sample(name: &str, substeps: usize) -> Vec<f64> {
    let mut last = Vec::new();
    let settings = SimSettings { integrator: Integrator::Rk4 { substeps }, ..scheduled() };
    let (outcome, _) = simulate(name, 1, settings, |s| {
        last = s.control.error().to_vec();
        last.extend_from_slice(&s.torque);
    });
    assert_eq!(outcome, Outcome::Completed);
    last
}

#[test]
fn halving_the_integration_step_converges_at_fourth_order() {
    let diff = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    for name in ["ctm", "fuzzy"] {
        let (s1, s2, s4) = (last_sample(name, 1), last_sample(name, 2), last_sample(name, 4));
        let (d12, d24) = (diff(&s1, &s2), diff(&s2, &s4));
        // one RK4 step per 1 ms control period is already converged
        assert!(d12 < 1e-8, "{name}: halving the step changes the final sample by {d12:e}");
        assert!(d12 > 4.0 * d24, "{name}: no convergence ({d12:e} then {d24:e})");
    }
}
