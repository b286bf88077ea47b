//! Parameter validation: every non-physical value is rejected with the
//! field path, the value and what is allowed; the shipped fixture is valid.

use crate::common::paper_params;
use biped_model::{ModelError, Robot, RobotParams};

fn check(mutate: impl Fn(&mut RobotParams), field: &str, allowed: &str) {
    let mut p = paper_params();
    mutate(&mut p);
    match Robot::new(p) {
        Err(ModelError::InvalidParameter(e)) => {
            assert_eq!(e.field, field);
            assert!(e.allowed.contains(allowed), "{field}: {}", e.allowed);
        }
        other => panic!("{field}: expected rejection, got {other:?}"),
    }
}

#[test]
fn non_physical_values_are_rejected() {
    check(|p| p.left.thigh.length = -0.5, "left.thigh.length", "[0.001, 10]");
    check(|p| p.right.shank.length = 0.0, "right.shank.length", "[0.001, 10]");
    check(|p| p.trunk.mass = 0.0, "trunk.mass", "[0.001, 10000]");
    check(|p| p.left.shank.inertia = -1e-3, "left.shank.inertia", "[0, 10000]");
    check(|p| p.right.thigh.com = 0.6, "right.thigh.com", "[0, 0.5]");
    check(|p| p.left.thigh.com = -0.01, "left.thigh.com", "[0, 0.5]");
    check(|p| p.left.foot.inertia = 0.0, "left.foot.inertia", "[1e-6, 10000]");
    check(|p| p.right.foot.heel = -0.05, "right.foot.heel", "[0.001, 10]");
    check(|p| p.right.foot.mass = -0.1, "right.foot.mass", "[0, 10000]");
    // magnitudes that overflow or underflow the dynamics (issue 14)
    check(|p| p.trunk.mass = 1e308, "trunk.mass", "[0.001, 10000]");
    check(|p| p.left.shank.mass = 1e-300, "left.shank.mass", "[0.001, 10000]");
    check(|p| p.right.thigh.length = 1e200, "right.thigh.length", "[0.001, 10]");
    check(|p| p.left.foot.inertia = 1e-300, "left.foot.inertia", "[1e-6, 10000]");
    check(|p| p.trunk.inertia = 1e300, "trunk.inertia", "[0, 10000]");
    check(|p| p.gravity = f64::NAN, "gravity", "[0, 1000]");
    check(|p| p.left.thigh.mass = f64::INFINITY, "left.thigh.mass", "finite");
    let motors = biped_model::MotorLimits::uniform(100.0);
    check(
        |p| p.motors = Some(biped_model::MotorLimits { knee: 0.0, ..motors }),
        "motors.knee",
        "[1e-6, 1000000]",
    );
    check(
        |p| p.motors = Some(biped_model::MotorLimits { hip: f64::NAN, ..motors }),
        "motors.hip",
        "[1e-6, 1000000]",
    );
    check(
        |p| p.motors = Some(biped_model::MotorLimits { ankle: -5.0, ..motors }),
        "motors.ankle",
        "[1e-6, 1000000]",
    );
    check(
        |p| {
            p.trunk.com = 0.0;
            p.trunk.inertia = 0.0;
        },
        "trunk.inertia",
        "no inertia",
    );
}

#[test]
fn the_shipped_robot_is_table_2() {
    let p = paper_params();
    assert_eq!(p.trunk.mass, 10.0);
    assert_eq!(p.trunk.inertia, 0.208);
    for leg in [p.left, p.right] {
        assert_eq!((leg.thigh.length, leg.shank.length), (0.5, 0.5));
        assert_eq!((leg.thigh.mass, leg.shank.mass), (1.0, 1.0));
        assert_eq!((leg.thigh.inertia, leg.shank.inertia), (0.021, 0.021));
        assert_eq!((leg.foot.heel, leg.foot.toe), (0.05, 0.15));
    }
    // the motors are not the paper's (it gives none): docs/model.md
    assert_eq!(p.motors, Some(biped_model::MotorLimits::uniform(100.0)));
    assert!(Robot::new(p).is_ok());
    // a robot file without `motors` has unlimited motors
    let text = include_str!("../../../fixtures/robot/paper.ron");
    let start = text.find("    motors:").expect("paper.ron states its motors");
    let end = start + text[start..].find('\n').unwrap() + 1;
    let without: RobotParams = ron::from_str(&format!("{}{}", &text[..start], &text[end..])).unwrap();
    assert_eq!(without, RobotParams { motors: None, ..p });
}

#[test]
fn torque_splits_are_validated() {
    use biped_core::Validate;
    use biped_model::TorqueSplit;
    let field = |s: TorqueSplit| s.validate().map(|()| String::new()).unwrap_or_else(|e| e.field);
    assert_eq!(field(TorqueSplit::default()), "");
    assert_eq!(field(TorqueSplit::Prescribed { motor: 4, torque: 0.0 }), "");
    assert_eq!(field(TorqueSplit::Prescribed { motor: 0, torque: -2.5 }), "");
    // the trunk motor alone drives θ0: it cannot be prescribed
    let e = TorqueSplit::Prescribed { motor: 5, torque: 0.0 }.validate().unwrap_err();
    assert_eq!(e.field, "motor");
    assert!(e.allowed.contains("0..=4") && e.allowed.contains("trunk"), "{}", e.allowed);
    assert_eq!(field(TorqueSplit::Prescribed { motor: 6, torque: 0.0 }), "motor");
    assert_eq!(field(TorqueSplit::Prescribed { motor: usize::MAX, torque: 0.0 }), "motor");
    for t in [f64::NAN, f64::INFINITY, -1e300] {
        assert_eq!(field(TorqueSplit::Prescribed { motor: 1, torque: t }), "torque");
    }
    for w in [0.0, -1.0, f64::NAN, 1e300, 1e-300] {
        let mut weights = [1.0; 6];
        weights[3] = w;
        assert_eq!(field(TorqueSplit::MinimumNorm { weights }), "weights[3]", "{w}");
    }
}
