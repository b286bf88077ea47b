//! Evaluating a LIPM solution and a ZMP profile allocates nothing (the global allocator
//! aborts the test otherwise; `assert_no_alloc` only checks in debug builds).
use biped_gait::lipm::{Lipm, ZmpProfile};

#[cfg(debug_assertions)]
#[global_allocator]
static ALLOCATOR: assert_no_alloc::AllocDisabler = assert_no_alloc::AllocDisabler;

#[test]
fn evaluation_does_not_allocate() {
    let knots: Vec<(f64, f64)> = (0..=40).map(|i| (0.35 * f64::from(i), 0.15 * f64::from(i / 2))).collect();
    let zmp = ZmpProfile::new(knots).unwrap();
    let (start, end) = zmp.horizon();
    let sol = Lipm::new(9.81, 0.95).unwrap().solve_exact(&zmp, &[(start, 0.0), (end, 3.0)]).unwrap();
    let mut sum = 0.0;
    assert_no_alloc::assert_no_alloc(|| {
        for j in 0..=1000 {
            let t = start - 1.0 + (end - start + 2.0) * f64::from(j) / 1000.0;
            let [x, xd, xdd] = sol.eval(t);
            let (p, pd) = zmp.eval(t);
            sum += x + xd + xdd + p + pd;
        }
        sum += sol.horizon().0 + zmp.horizon().1 + zmp.knots()[3].1;
    });
    assert!(sum.is_finite());
}
