//! Checks of `biped_gait::lipm`, the linear inverted pendulum `ẍ = ω²(x − p(t))` with a
//! piecewise-linear ZMP `p`:
//!
//! * the closed form ([`Lipm::solve_exact`]) satisfies the ODE (4th-order finite differences of
//!   the returned `x` and `ẋ`, and `ẍ = ω²(x − p)` to rounding), is continuous at the knots
//!   (`ẋ` only where no BC sits), meets its BCs to 1e-12 and obeys the maximum principle, on
//!   random profiles (proptest);
//! * the paper's linear shooting with RK4 converges to it at 4th order on one cycle;
//! * finite differences converge to it at 2nd order over three cycles, with BCs at every cycle
//!   boundary and at the ends only, and agree with shooting cycle by cycle;
//! * hand-checkable cases (constant ZMP, `cosh`), per-cycle independence of interior BCs,
//!   long horizons without overflow, the ZMP profile itself, and the error cases.
use biped_gait::lipm::{Lipm, LipmError, LipmSolution, ZmpProfile};
use proptest::prelude::*;

/// Paper-like pendulum: g = 9.81 m/s², z_c = 0.95 m (ω ≈ 3.21 1/s).
fn lipm() -> Lipm {
    Lipm::new(9.81, 0.95).unwrap()
}

const CYCLE: f64 = 3.5;
const DSP: f64 = 0.7;
const STEP: f64 = 0.3;

/// `cycles` walking cycles of 3.5 s: the ZMP moves by one step length during the 0.7 s DSP
/// at the start of each cycle and stays on the stance foot for the rest of it.
fn gait_profile(cycles: usize) -> ZmpProfile {
    let mut knots = Vec::new();
    for k in 0..cycles {
        let t = CYCLE * k as f64;
        knots.push((t, STEP * k as f64));
        knots.push((t + DSP, STEP * (k + 1) as f64));
    }
    knots.push((CYCLE * cycles as f64, STEP * cycles as f64));
    ZmpProfile::new(knots).unwrap()
}

/// CoM BC at every cycle boundary (the paper's use).
fn cycle_bcs(cycles: usize) -> Vec<(f64, f64)> {
    (0..=cycles).map(|k| (CYCLE * k as f64, STEP * k as f64 + 0.1)).collect()
}

/// CoM BCs at the two ends of the horizon only (smooth use).
fn end_bcs(cycles: usize) -> Vec<(f64, f64)> {
    let bcs = cycle_bcs(cycles);
    vec![bcs[0], bcs[cycles]]
}

/// Largest of `f(i)` over `0..n`.
fn max_over(n: usize, f: impl Fn(usize) -> f64) -> f64 {
    (0..n).map(f).fold(0.0, f64::max)
}

/// Checks the closed form on `zmp` with BCs `bcs` (given at knot indices): ODE, continuity, BCs,
/// maximum principle.
fn check_closed_form(lipm: &Lipm, zmp: &ZmpProfile, sol: &LipmSolution, bcs: &[(usize, f64)]) {
    let w = lipm.omega;
    let w2 = w * w;
    let knots = zmp.knots();
    let at = |t: f64| sol.eval(t);
    // BCs (right-hand limit; the left one is covered by the continuity of x below).
    for &(k, value) in bcs {
        let x = at(knots[k].0)[0];
        assert!((x - value).abs() <= 1e-12, "BC at knot {k}: x = {x}, want {value}");
    }
    // Maximum principle: x stays within the range of p and of the BC values.
    let values = knots.iter().map(|k| k.1).chain(bcs.iter().map(|b| b.1));
    let lo = values.clone().fold(f64::INFINITY, f64::min) - 1e-12;
    let hi = values.fold(f64::NEG_INFINITY, f64::max) + 1e-12;
    for i in 0..knots.len() - 1 {
        let (ta, tb) = (knots[i].0, knots[i + 1].0);
        for j in 0..=16 {
            let t = ta + (tb - ta) * j as f64 / 16.0;
            let [x, xd, xdd] = at(t);
            let (p, _) = zmp.eval(t);
            assert!(x.is_finite() && xd.is_finite() && xdd.is_finite());
            assert!(lo <= x && x <= hi, "x({t}) = {x} outside [{lo}, {hi}]");
            // ẍ = ω²(x − p) up to rounding.
            let tol = 8.0 * f64::EPSILON * w2 * (1.0 + x.abs() + p.abs());
            assert!((xdd - w2 * (x - p)).abs() <= tol, "ẍ({t}) = {xdd} vs ω²(x − p) = {}", w2 * (x - p));
        }
        // 4th-order central differences of x and ẋ at interior points (stencils stay in the
        // piece). Step 2^-10 and t on its grid: the stencil times are exact.
        let d = 1.0 / 1024.0;
        for f in [0.1, 0.3, 0.5, 0.7, 0.9] {
            let t = ((ta + (tb - ta) * f) / d).round() * d;
            let s: Vec<[f64; 3]> = (-2..=2).map(|o| at(t + d * o as f64)).collect();
            let c = |q: usize, w: [f64; 5], den: f64| (0..5).map(|o| w[o] * s[o][q]).sum::<f64>() / den;
            let xdd_fd = c(0, [-1.0, 16.0, -30.0, 16.0, -1.0], 12.0 * d * d);
            let xd_fd = c(0, [1.0, -8.0, 0.0, 8.0, -1.0], 12.0 * d);
            let xdd_from_xd = c(1, [1.0, -8.0, 0.0, 8.0, -1.0], 12.0 * d);
            let [x, xd, xdd] = s[2];
            let (p, pd) = zmp.eval(t);
            let ode = w2 * (x - p);
            // Rounding of the stencils: ~6e-10 |x| for ẍ. Truncation: the
            // stencils' error terms, d⁴/30 f⁽⁵⁾ for a first derivative and
            // d⁴/90 f⁽⁶⁾ for a second, with x⁽⁵⁾ = ω⁴ (ẋ − ṗ) and x⁽⁶⁾ = ω⁴ ẍ
            // on a piece (x − p a sum of exponentials), twice over for their
            // change across the stencil (e^{2ωd} ≈ 1.01).
            let scale = 1.0 + x.abs();
            let w4d4 = 2.0 * w2 * w2 * d.powi(4);
            let (t5, t6) = (w4d4 * (xd - pd).abs(), w4d4 * xdd.abs());
            assert!(
                (xdd_fd - ode).abs() <= 5e-9 * scale + t6 / 90.0,
                "FD ẍ({t}) = {xdd_fd} vs ω²(x − p) = {ode}"
            );
            assert!((xd_fd - xd).abs() <= 1e-10 * scale + t5 / 30.0, "FD ẋ({t}) = {xd_fd} vs ẋ = {xd}");
            assert!(
                (xdd_from_xd - xdd).abs() <= 5e-10 * scale + t6 / 30.0,
                "FD of ẋ ({t}) = {xdd_from_xd} vs ẍ = {xdd}"
            );
        }
    }
    // Continuity at interior knots: left limits from a point δ before, Taylor-corrected.
    for k in 1..knots.len() - 1 {
        let tk = knots[k].0;
        let tl = tk - 1e-7;
        let delta = tk - tl;
        let [xl, xdl, xddl] = at(tl);
        let [xr, xdr, xddr] = at(tk);
        let slope_left = (knots[k].1 - knots[k - 1].1) / (tk - knots[k - 1].0);
        let has_bc = bcs.iter().any(|b| b.0 == k);
        assert!((xl + delta * xdl - xr).abs() <= 1e-11, "x jumps at knot {k}: {xl} → {xr}");
        let xddd_l = w2 * (xdl - slope_left);
        assert!((xddl + delta * xddd_l - xddr).abs() <= 1e-10, "ẍ jumps at knot {k}: {xddl} → {xddr}");
        if !has_bc {
            assert!((xdl + delta * xddl - xdr).abs() <= 1e-10, "ẋ jumps at knot {k}: {xdl} → {xdr}");
        }
    }
}

proptest! {
    #[test]
    fn closed_form_satisfies_the_ode_on_random_profiles(
        start in -5.0..5.0f64,
        pieces in prop::collection::vec((0.1..3.0f64, -1.0..1.0f64, any::<bool>(), -1.0..1.0f64), 1..10),
        p0 in -1.0..1.0f64,
        x0 in -1.0..1.0f64,
        xn in -1.0..1.0f64,
    ) {
        let mut knots = vec![(start, p0)];
        let mut bcs = vec![(0, x0)];
        for (i, &(dt, p, bc, x)) in pieces.iter().enumerate() {
            knots.push((knots[i].0 + dt, p));
            if bc && i + 1 < pieces.len() {
                bcs.push((i + 1, x));
            }
        }
        bcs.push((pieces.len(), xn));
        let zmp = ZmpProfile::new(knots.clone()).unwrap();
        let lipm = lipm();
        // BCs in reverse order: the order must not matter.
        let timed: Vec<(f64, f64)> = bcs.iter().rev().map(|&(k, x)| (knots[k].0, x)).collect();
        let sol = lipm.solve_exact(&zmp, &timed).unwrap();
        prop_assert_eq!(sol.horizon(), zmp.horizon());
        check_closed_form(&lipm, &zmp, &sol, &bcs);
    }
}

/// Max error of shooting on `[0, 3.5]` vs the closed form, over the grid: (x, ẋ).
fn shooting_error(steps: usize) -> (f64, f64) {
    let lipm = lipm();
    let zmp = ZmpProfile::new(vec![(0.0, 0.0), (DSP, STEP), (CYCLE, STEP)]).unwrap();
    let (x0, x1) = (0.1, 0.4);
    let exact = lipm.solve_exact(&zmp, &[(0.0, x0), (CYCLE, x1)]).unwrap();
    let shot = lipm.solve_shooting(&zmp, 0.0, x0, CYCLE, x1, steps).unwrap();
    assert_eq!(shot.len(), steps + 1);
    assert_eq!((shot[0][0], shot[0][1], shot[steps][0], shot[steps][1]), (0.0, x0, CYCLE, x1));
    for s in &shot {
        // Returned ẍ is the ODE's right-hand side.
        assert!((s[3] - lipm.omega.powi(2) * (s[1] - zmp.eval(s[0]).0)).abs() <= 1e-12);
    }
    let ex = max_over(shot.len(), |i| (shot[i][1] - exact.eval(shot[i][0])[0]).abs());
    let exd = max_over(shot.len(), |i| (shot[i][2] - exact.eval(shot[i][0])[1]).abs());
    (ex, exd)
}

/// One cycle (knots at 0, 0.7, 3.5 s, the DSP knot on the grid): RK4 shooting converges at 4th
/// order: halving h divides the error by 16 ± 2; with 400 steps (h = 8.75 ms) the error is
/// below 1e-9 m in x and 1e-8 m/s in ẋ.
#[test]
fn shooting_converges_to_the_closed_form_at_fourth_order() {
    let errors: Vec<(f64, f64)> = [50, 100, 200, 400].into_iter().map(shooting_error).collect();
    for pair in errors.windows(2) {
        let (rx, rxd) = (pair[0].0 / pair[1].0, pair[0].1 / pair[1].1);
        assert!((14.0..18.0).contains(&rx), "x error ratio {rx}, errors {errors:?}");
        assert!((14.0..18.0).contains(&rxd), "ẋ error ratio {rxd}, errors {errors:?}");
    }
    let (ex, exd) = errors[3];
    assert!(ex < 1e-9 && exd < 1e-8, "errors at 400 steps: {ex}, {exd}");
}

/// Max |x_FD − x_exact| over the FD grid of `n` intervals.
fn fd_error(zmp: &ZmpProfile, bcs: &[(f64, f64)], n: usize) -> f64 {
    let lipm = lipm();
    let exact = lipm.solve_exact(zmp, bcs).unwrap();
    let fd = lipm.solve_finite_difference(zmp, bcs, n).unwrap();
    assert_eq!(fd.len(), n + 1);
    assert_eq!((fd[0].0, fd[n].0), zmp.horizon());
    max_over(fd.len(), |i| (fd[i].1 - exact.eval(fd[i].0)[0]).abs())
}

/// Halving h divides the error by 4 ± 0.3.
fn assert_second_order(errors: &[f64]) {
    for pair in errors.windows(2) {
        let r = pair[0] / pair[1];
        assert!((3.7..4.3).contains(&r), "error ratio {r}, errors {errors:?}");
    }
}

/// Three cycles, n = 150·2^j intervals (h = 70 ms … 8.75 ms): FD error O(h²), below 2e-5 m at
/// the finest grid, with BCs at every cycle boundary and at the ends only.
#[test]
fn finite_differences_converge_at_second_order() {
    let zmp = gait_profile(3);
    for bcs in [cycle_bcs(3), end_bcs(3)] {
        let errors: Vec<f64> = [150, 300, 600, 1200].into_iter().map(|n| fd_error(&zmp, &bcs, n)).collect();
        assert_second_order(&errors);
        assert!(errors[3] < 2e-5, "errors {errors:?}");
    }
}

/// With BCs at every cycle boundary the whole-horizon FD solve splits into the paper's
/// per-cycle BVPs: it agrees with shooting (RK4, same grid) cycle by cycle, the difference
/// being the FD error, O(h²).
#[test]
fn finite_differences_agree_with_shooting_cycle_by_cycle() {
    let lipm = lipm();
    let zmp = gait_profile(3);
    let bcs = cycle_bcs(3);
    let mut diffs = Vec::new();
    for per_cycle in [50, 100, 200, 400] {
        let fd = lipm.solve_finite_difference(&zmp, &bcs, 3 * per_cycle).unwrap();
        let mut diff: f64 = 0.0;
        for k in 0..3 {
            let (t0, x0, t1, x1) = (bcs[k].0, bcs[k].1, bcs[k + 1].0, bcs[k + 1].1);
            let shot = lipm.solve_shooting(&zmp, t0, x0, t1, x1, per_cycle).unwrap();
            for (j, s) in shot.iter().enumerate() {
                let (t, x) = fd[k * per_cycle + j];
                assert!((t - s[0]).abs() < 1e-12, "grids differ: {t} vs {}", s[0]);
                diff = diff.max((x - s[1]).abs());
            }
        }
        diffs.push(diff);
    }
    assert_second_order(&diffs);
    assert!(diffs[3] < 2e-5, "differences {diffs:?}");
}

/// Interior BCs decouple the cycles: the full solution equals the single-cycle solutions.
#[test]
fn interior_bcs_make_independent_cycles() {
    let lipm = lipm();
    let zmp = gait_profile(3);
    let bcs = cycle_bcs(3);
    let full = lipm.solve_exact(&zmp, &bcs).unwrap();
    for k in 0..3 {
        let knots: Vec<(f64, f64)> =
            zmp.knots().iter().copied().filter(|&(t, _)| bcs[k].0 <= t && t <= bcs[k + 1].0).collect();
        let one = lipm.solve_exact(&ZmpProfile::new(knots).unwrap(), &bcs[k..k + 2]).unwrap();
        for j in 0..=100 {
            let t = bcs[k].0 + CYCLE * j as f64 / 100.0;
            let (a, b) = (full.eval(t), one.eval(t));
            for q in 0..3 {
                // At the cycle end `full` returns the next cycle's ẋ (right-hand limit).
                if !(j == 100 && q == 1) {
                    assert!((a[q] - b[q]).abs() < 1e-13, "cycle {k}, t = {t}, q = {q}: {a:?} vs {b:?}");
                }
            }
        }
    }
    // ẋ does jump at an interior BC here, while end-only BCs give a C² CoM.
    let [_, left, _] = full.eval(CYCLE - 1e-12);
    let [_, right, _] = full.eval(CYCLE);
    assert!((left - right).abs() > 1e-3, "no velocity jump: {left} vs {right}");
    let smooth = lipm.solve_exact(&zmp, &end_bcs(3)).unwrap();
    let (l, r) = (smooth.eval(CYCLE - 1e-12), smooth.eval(CYCLE));
    assert!((l[1] - r[1]).abs() < 1e-10);
}

/// p ≡ c and x(0) = x(T) = c give x ≡ c for all three solvers.
#[test]
fn constant_zmp_keeps_the_com_still() {
    let lipm = lipm();
    let c = 0.37;
    let zmp = ZmpProfile::new(vec![(0.0, c), (1.3, c), (CYCLE, c)]).unwrap();
    let bcs = [(0.0, c), (CYCLE, c)];
    let exact = lipm.solve_exact(&zmp, &bcs).unwrap();
    for j in 0..=70 {
        let [x, xd, xdd] = exact.eval(CYCLE * j as f64 / 70.0);
        assert!((x - c).abs() < 1e-15 && xd.abs() < 1e-14 && xdd.abs() < 1e-13, "{x} {xd} {xdd}");
    }
    for (_, x) in lipm.solve_finite_difference(&zmp, &bcs, 70).unwrap() {
        assert!((x - c).abs() < 1e-13);
    }
    for s in lipm.solve_shooting(&zmp, 0.0, c, CYCLE, c, 70).unwrap() {
        assert!((s[1] - c).abs() < 1e-12 && s[2].abs() < 1e-11);
    }
}

/// p ≡ 0, x(0) = x(T) = 1: x = cosh(ω(t − T/2)) / cosh(ωT/2), through an interior knot.
#[test]
fn zero_zmp_gives_the_cosh_solution() {
    let lipm = lipm();
    let w = lipm.omega;
    let big_t = CYCLE;
    let zmp = ZmpProfile::new(vec![(0.0, 0.0), (DSP, 0.0), (big_t, 0.0)]).unwrap();
    let sol = lipm.solve_exact(&zmp, &[(0.0, 1.0), (big_t, 1.0)]).unwrap();
    let ch = (w * big_t / 2.0).cosh();
    for j in 0..=350 {
        let t = big_t * j as f64 / 350.0;
        let u = w * (t - big_t / 2.0);
        let want = [u.cosh() / ch, w * u.sinh() / ch, w * w * u.cosh() / ch];
        let got = sol.eval(t);
        for q in 0..3 {
            assert!((got[q] - want[q]).abs() < 1e-14 * w.powi(q as i32 + 1), "t = {t}: {got:?} vs {want:?}");
        }
    }
}

/// 20 cycles of 3.5 s with end-only BCs: finite, inside the range of p and the BCs, the ODE
/// holds, and FD (h = 35 ms, 17.5 ms) converges to it at 2nd order. 200 cycles (ωT ≈ 2250,
/// where e^{ωT} overflows) solve too.
#[test]
fn long_horizons_do_not_blow_up() {
    let lipm = lipm();
    for cycles in [20, 200] {
        let zmp = gait_profile(cycles);
        let bcs = end_bcs(cycles);
        let sol = lipm.solve_exact(&zmp, &bcs).unwrap();
        let at_knots: Vec<(usize, f64)> = vec![(0, bcs[0].1), (zmp.knots().len() - 1, bcs[1].1)];
        check_closed_form(&lipm, &zmp, &sol, &at_knots);
        let (start, end) = sol.horizon();
        assert_eq!((start, end), (0.0, CYCLE * cycles as f64));
        // Mid-horizon the CoM follows the ZMP, well inside the range of p.
        let [x, _, _] = sol.eval(CYCLE * (cycles / 2) as f64);
        assert!((x - STEP * (cycles / 2) as f64).abs() < STEP, "x = {x}");
    }
    let zmp = gait_profile(20);
    let errors: Vec<f64> = [2000, 4000].into_iter().map(|n| fd_error(&zmp, &end_bcs(20), n)).collect();
    assert_second_order(&errors);
}

#[test]
fn zmp_profile_evaluates_and_clamps() {
    let zmp = ZmpProfile::new(vec![(0.0, 0.0), (1.0, 2.0), (3.0, 1.0)]).unwrap();
    assert_eq!(zmp.knots().len(), 3);
    assert_eq!(zmp.horizon(), (0.0, 3.0));
    assert_eq!(zmp.eval(0.5), (1.0, 2.0));
    assert_eq!(zmp.eval(1.0), (2.0, -0.5));
    assert_eq!(zmp.eval(2.0), (1.5, -0.5));
    assert_eq!(zmp.eval(3.0), (1.0, -0.5));
    assert_eq!(zmp.eval(-1.0), (0.0, 0.0));
    assert_eq!(zmp.eval(4.0), (1.0, 0.0));
}

#[test]
fn solution_clamps_to_its_horizon_and_tolerates_rounded_bc_times() {
    let lipm = lipm();
    let zmp = gait_profile(3);
    // Fifteen DSP durations summed: 10.499999999999998, within 1e-9 of the knot at 10.5.
    let end = (0..15).fold(0.0, |t, _| t + DSP);
    assert_ne!(end, 10.5);
    let bcs = [(0.0, 0.1), (end, 1.0), (2.0 * CYCLE + 1e-12, 0.5)];
    let sol = lipm.solve_exact(&zmp, &bcs).unwrap();
    assert_eq!(sol.eval(-1.0), sol.eval(0.0));
    assert_eq!(sol.eval(11.0), sol.eval(10.5));
    assert!((sol.eval(10.5)[0] - 1.0).abs() < 1e-12 && (sol.eval(7.0)[0] - 0.5).abs() < 1e-12);
    let fd = lipm.solve_finite_difference(&zmp, &bcs, 150).unwrap();
    assert!((fd[150].1 - 1.0).abs() < 1e-15 && (fd[100].1 - 0.5).abs() < 1e-15);
    // 1 µs off is not a knot.
    assert!(matches!(
        lipm.solve_exact(&zmp, &[(0.0, 0.1), (7.0 + 1e-6, 0.5), (10.5, 1.0)]),
        Err(LipmError::BcNotAKnot { index: 1, nearest: 7.0, .. })
    ));
}

#[test]
fn invalid_parameters_are_rejected() {
    for (g, z) in
        [(0.0, 1.0), (-9.81, 1.0), (f64::NAN, 1.0), (9.81, 0.0), (9.81, f64::INFINITY), (f64::INFINITY, 1.0)]
    {
        assert!(matches!(Lipm::new(g, z), Err(LipmError::InvalidParameter { .. })), "g = {g}, z = {z}");
    }
    let err = Lipm::new(9.81, -1.0).unwrap_err();
    assert_eq!(err, LipmError::InvalidParameter { name: "com_height", value: -1.0 });
    assert!(err.to_string().contains("com_height"));
    let zmp = gait_profile(1);
    let bad = Lipm { omega: f64::NAN };
    assert!(matches!(
        bad.solve_exact(&zmp, &end_bcs(1)),
        Err(LipmError::InvalidParameter { name: "omega", .. })
    ));
    assert!(matches!(
        bad.solve_finite_difference(&zmp, &end_bcs(1), 10),
        Err(LipmError::InvalidParameter { name: "omega", .. })
    ));
    assert!(matches!(
        Lipm { omega: 0.0 }.solve_shooting(&zmp, 0.0, 0.0, 1.0, 0.0, 10),
        Err(LipmError::InvalidParameter { name: "omega", .. })
    ));
}

#[test]
fn invalid_profiles_are_rejected() {
    assert_eq!(ZmpProfile::new(vec![(0.0, 0.0)]), Err(LipmError::TooFewKnots { count: 1 }));
    assert_eq!(ZmpProfile::new(vec![]), Err(LipmError::TooFewKnots { count: 0 }));
    assert_eq!(
        ZmpProfile::new(vec![(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)]),
        Err(LipmError::KnotsNotIncreasing { index: 2, previous: 1.0, time: 1.0 })
    );
    assert_eq!(
        ZmpProfile::new(vec![(0.0, 0.0), (2.0, 0.0), (1.0, 1.0)]),
        Err(LipmError::KnotsNotIncreasing { index: 2, previous: 2.0, time: 1.0 })
    );
    assert!(matches!(
        ZmpProfile::new(vec![(0.0, 0.0), (1.0, f64::NAN)]),
        Err(LipmError::NonFiniteKnot { index: 1, .. })
    ));
    assert!(matches!(
        ZmpProfile::new(vec![(f64::NEG_INFINITY, 0.0), (1.0, 0.0)]),
        Err(LipmError::NonFiniteKnot { index: 0, .. })
    ));
}

#[test]
fn invalid_bcs_are_rejected() {
    let lipm = lipm();
    let zmp = gait_profile(2); // knots 0, 0.7, 3.5, 4.2, 7
    let check = |bcs: &[(f64, f64)], want: LipmError| {
        assert_eq!(lipm.solve_exact(&zmp, bcs).unwrap_err(), want);
        assert_eq!(lipm.solve_finite_difference(&zmp, bcs, 70).unwrap_err(), want);
    };
    check(&[(0.0, 0.0), (2.0, 0.1), (7.0, 0.0)], LipmError::BcNotAKnot { index: 1, time: 2.0, nearest: 0.7 });
    check(
        &[(0.0, 0.0), (7.5, 0.0)],
        LipmError::BcOutsideHorizon { index: 1, time: 7.5, start: 0.0, end: 7.0 },
    );
    check(
        &[(-0.1, 0.0), (7.0, 0.0)],
        LipmError::BcOutsideHorizon { index: 0, time: -0.1, start: 0.0, end: 7.0 },
    );
    check(
        &[(0.0, 0.0), (3.5, 0.1), (7.0, 0.0), (3.5, 0.2)],
        LipmError::DuplicateBc { first: 1, second: 3, time: 3.5 },
    );
    check(&[(0.0, 0.0), (3.5, 0.1)], LipmError::MissingEndBc { time: 7.0 });
    check(&[(3.5, 0.1), (7.0, 0.0)], LipmError::MissingEndBc { time: 0.0 });
    check(&[], LipmError::MissingEndBc { time: 0.0 });
    assert!(matches!(
        lipm.solve_exact(&zmp, &[(0.0, 0.0), (7.0, f64::NAN)]),
        Err(LipmError::NonFiniteBc { index: 1, time: 7.0, .. })
    ));
    assert!(matches!(
        lipm.solve_finite_difference(&zmp, &[(f64::NAN, 0.0), (0.0, 0.0), (7.0, 0.0)], 70),
        Err(LipmError::NonFiniteBc { index: 0, .. })
    ));
}

#[test]
fn solver_specific_errors() {
    let lipm = lipm();
    let zmp = gait_profile(2);
    // The knot 0.7 is a grid point of 10 or 50 intervals (h = 0.7, 0.14) but not of 4 (h = 1.75).
    let bcs = [(0.0, 0.0), (3.5, 0.1), (DSP, 0.05), (7.0, 0.0)];
    let err = lipm.solve_finite_difference(&zmp, &bcs, 4).unwrap_err();
    assert_eq!(err, LipmError::BcOffGrid { index: 2, time: DSP, nearest: 0.0, h: 1.75 });
    assert!(err.to_string().contains("t = 0.7"), "{err}");
    assert!(matches!(
        lipm.solve_finite_difference(&zmp, &bcs, 6),
        Err(LipmError::BcOffGrid { index: 2, time: DSP, .. })
    ));
    assert!(lipm.solve_finite_difference(&zmp, &bcs, 10).is_ok());
    assert!(lipm.solve_finite_difference(&zmp, &bcs, 50).is_ok());
    assert_eq!(
        lipm.solve_finite_difference(&zmp, &end_bcs(2), 1).unwrap_err(),
        LipmError::TooFewSteps { min: 2, got: 1 }
    );
    assert_eq!(
        lipm.solve_shooting(&zmp, 0.0, 0.0, 3.5, 0.1, 0).unwrap_err(),
        LipmError::TooFewSteps { min: 1, got: 0 }
    );
    assert_eq!(
        lipm.solve_shooting(&zmp, 1.0, 0.0, 1.0, 0.1, 10).unwrap_err(),
        LipmError::EmptyInterval { t0: 1.0, t1: 1.0 }
    );
    assert!(matches!(
        lipm.solve_shooting(&zmp, 0.0, f64::NAN, 1.0, 0.1, 10),
        Err(LipmError::NonFiniteInput { name: "x0", .. })
    ));
    // A 3-step shooting still works (and returns 4 samples).
    assert_eq!(lipm.solve_shooting(&zmp, 0.0, 0.0, 1.0, 0.1, 3).unwrap().len(), 4);
}
