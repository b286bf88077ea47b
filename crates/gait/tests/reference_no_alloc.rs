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
