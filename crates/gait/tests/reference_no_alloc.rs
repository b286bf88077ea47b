//! Evaluating the reference at a time (what a controller does every step)
//! allocates nothing.
mod common;

use assert_no_alloc::assert_no_alloc;

// `assert_no_alloc` checks in debug builds only (no allocator to install in release).
#[cfg(debug_assertions)]
#[global_allocator]
static ALLOCATOR: assert_no_alloc::AllocDisabler = assert_no_alloc::AllocDisabler;

#[test]
fn reference_evaluation_does_not_allocate() {
    let plan = common::plan(&common::forward_gait(), 2);
    let mut sum = 0.0;
    assert_no_alloc(|| {
        for i in 0..=700 {
            let r = plan.reference(i as f64 * 0.01).unwrap();
            sum += r.as_dsp_coordinates()[2].sum() + plan.multibody_zmp(&r) + plan.support(&r).lo;
        }
    });
    assert!(sum.is_finite());
}

#[test]
fn a_replanned_and_stepped_plan_allocates_nothing_either() {
    let plan = common::plan(&common::forward_gait(), 2);
    let h = plan.params().hip_height;
    let pushed = plan.replanned(0.8, 20.0, h, 1.0).unwrap();
    let change = biped_gait::StepChange { landing: 2.2, shift: 0.1, clearance: 0.0 };
    let stepped = pushed.stepped_from(1.466, change, 20.0, h, [0.0, 0.0]).unwrap();
    let mut sum = 0.0;
    assert_no_alloc(|| {
        for i in 0..=570 {
            let t = i as f64 * 0.01;
            let r = stepped.reference(t).unwrap();
            sum += r.as_dsp_coordinates()[2].sum() + stepped.support(&r).lo + stepped.zmp_rate(t);
            sum += stepped.switch_times().map(|(s, _)| s).sum::<f64>();
        }
    });
    assert!(sum.is_finite());
}
