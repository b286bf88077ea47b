//! A control step of every controller allocates nothing.
mod common;

use assert_no_alloc::assert_no_alloc;
use biped_control::{
    Adaptive, AnyController, Compensated, Controller, ControllerParams, PerJoint, ScaleAdaptation,
    SharedScale, State,
};

// `assert_no_alloc` checks in debug builds only (no allocator to install in release).
#[cfg(debug_assertions)]
#[global_allocator]
static ALLOCATOR: assert_no_alloc::AllocDisabler = assert_no_alloc::AllocDisabler;

#[test]
fn control_steps_do_not_allocate() {
    let arm = common::Arm::nominal();
    let mut controllers: Vec<AnyController<2>> =
        ["ctm.ron", "smc.ron", "smc-bl.ron", "fuzzy.ron", "slotine-li.ron"]
            .iter()
            .map(|n| {
                let path = format!("{}/../../fixtures/control/{n}", env!("CARGO_MANIFEST_DIR"));
                let p: ControllerParams = ron::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
                AnyController::new(&p).unwrap()
            })
            .collect();
    // the scale-adaptation wrapper, in the observer as scenarios compose them
    let law = ScaleAdaptation { gain: 10.0, initial: 1.0, min: 0.1, max: 10.0 };
    let inner = controllers[3].clone();
    let adapted = Adaptive::new(inner, &law, &PerJoint::All(10.0), SharedScale::new(1.0)).unwrap();
    let mut wrapped = Compensated::new(adapted, 100.0).unwrap();
    let mut sum = 0.0;
    assert_no_alloc(|| {
        for c in controllers.iter_mut() {
            for k in 0..100 {
                let t = k as f64 * 1e-3;
                let r = common::reference(t);
                let x = State { q: r.q * 1.01, qd: r.qd };
                sum += c.control(&arm, &x, &r, 1e-3).sum();
            }
        }
        for k in 0..100 {
            let r = common::reference(k as f64 * 1e-3);
            sum += wrapped.control(&arm, &State { q: r.q * 1.01, qd: r.qd }, &r, 1e-3).sum();
        }
    });
    assert!(sum.is_finite());
}
