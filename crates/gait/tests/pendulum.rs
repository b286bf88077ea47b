//! The plan's CoM against the paper's method and a second discretisation:
//! per-cycle linear shooting from the plan's cycle-boundary CoM values
//! reproduces the closed-form plan to RK4 accuracy, and one sparse finite-
//! difference system over the whole horizon (faer) agrees with both.
use crate::common;

use biped_gait::ComBoundary;

#[test]
fn shooting_and_sparse_finite_differences_reproduce_the_plan() {
    for boundary in [ComBoundary::Periodic, ComBoundary::EveryCycle, ComBoundary::Ends] {
        let mut p = common::forward_gait();
        p.com.boundary = boundary;
        let plan = common::plan(&p, 3);
        let lipm = plan.pendulum().unwrap();
        let mut worst_shoot: f64 = 0.0;
        for k in 0..3 {
            let (t0, t1) = (k as f64 * p.cycle, (k + 1) as f64 * p.cycle);
            let samples = lipm
                .solve_shooting(plan.drive_profile(), t0, plan.com(t0)[0], t1, plan.com(t1)[0], 3500)
                .unwrap();
            for s in &samples {
                let c = plan.com(s[0].clamp(t0 + 1e-12, t1 - 1e-12));
                worst_shoot = worst_shoot.max((s[1] - c[0]).abs()).max((s[2] - c[1]).abs() * 0.1);
            }
        }
        assert!(worst_shoot < 1e-8, "{boundary:?}: shooting differs by {worst_shoot:e}");
        // the whole horizon as one sparse system, with the same boundary values
        let bcs: Vec<(f64, f64)> =
            (0..=3).map(|k| (k as f64 * p.cycle, plan.com(k as f64 * p.cycle)[0])).collect();
        let mut errs = Vec::new();
        for n in [1050, 2100] {
            let fd = lipm.solve_finite_difference(plan.drive_profile(), &bcs, n).unwrap();
            errs.push(fd.iter().map(|(t, x)| (x - plan.com(*t)[0]).abs()).fold(0.0, f64::max));
        }
        assert!(errs[0] < 1e-4, "{boundary:?}: finite differences off by {:e}", errs[0]);
        let order = (errs[0] / errs[1]).log2();
        assert!((1.7..2.3).contains(&order), "{boundary:?}: second order expected, got {order} ({errs:?})");
    }
}

#[test]
fn zmp_correction_shrinks_the_multibody_zmp_error() {
    let mut p = common::forward_gait();
    let base = biped_gait::summarize(&common::plan(&p, 3), 0.005).unwrap();
    p.zmp_correction.iterations = 3;
    let plan = common::plan(&p, 3);
    let fixed = biped_gait::summarize(&plan, 0.005).unwrap();
    for (a, b, what) in [(&base.ssp, &fixed.ssp, "ssp"), (&base.dsp, &fixed.dsp, "dsp")] {
        assert!(
            b.zmp_error_max < 0.5 * a.zmp_error_max,
            "{what}: {} -> {}",
            a.zmp_error_max,
            b.zmp_error_max
        );
        assert!(
            b.zmp_error_rms < 0.5 * a.zmp_error_rms,
            "{what}: rms {} -> {}",
            a.zmp_error_rms,
            b.zmp_error_rms
        );
    }
    assert!(fixed.com_velocity_jump < 1e-9, "the corrected CoM is smooth");
    // the desired ZMP reported by the plan is still the uncorrected one
    assert_eq!(plan.zmp(1.0), common::plan(&common::forward_gait(), 3).zmp(1.0));
    println!(
        "ZMP error max ssp {:.5} -> {:.5}, dsp {:.5} -> {:.5}",
        base.ssp.zmp_error_max, fixed.ssp.zmp_error_max, base.dsp.zmp_error_max, fixed.dsp.zmp_error_max
    );
    println!(
        "ZMP error rms ssp {:.5} -> {:.5}, dsp {:.5} -> {:.5}",
        base.ssp.zmp_error_rms, fixed.ssp.zmp_error_rms, base.dsp.zmp_error_rms, fixed.dsp.zmp_error_rms
    );
    println!("trunk {:?} -> {:?}", base.trunk_angle, fixed.trunk_angle);
}
