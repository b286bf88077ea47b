//! The shipped controller fixtures parse, validate and build for both phase
//! sizes (6 SSP coordinates, 5 reduced DSP coordinates), and are fair: the
//! same Λ for every sliding-mode variant, and the same switching gain
//! outside the boundary layer.
use biped_control::{
    AnyController, Controller, ControllerParams, DynamicsTerms, Setpoint, SlidingMode, State,
};
use biped_core::Validate;
use nalgebra::{SMatrix, SVector};

fn load(name: &str) -> ControllerParams {
    let path = format!("{}/../../fixtures/control/{name}", env!("CARGO_MANIFEST_DIR"));
    let p: ControllerParams =
        ron::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap_or_else(|e| panic!("{path}: {e}"));
    p.validate().unwrap();
    p
}

#[test]
fn fixtures_build_and_are_fair() {
    for name in ["ctm.ron", "smc.ron", "smc-bl.ron", "fuzzy.ron", "slotine-li.ron"] {
        let p = load(name);
        AnyController::<6>::new(&p).unwrap();
        AnyController::<5>::new(&p).unwrap();
    }
    // same gain far outside the layer: a large s for every sliding-mode variant
    let terms = DynamicsTerms::<6> {
        mass: SMatrix::identity(),
        coriolis: SMatrix::zeros(),
        gravity: SVector::repeat(3.0),
    };
    let x = State { q: SVector::repeat(0.0), qd: SVector::repeat(5.0) };
    let r = Setpoint { q: SVector::zeros(), qd: SVector::zeros(), qdd: SVector::zeros() };
    let mut gains = Vec::new();
    for name in ["smc-relative.ron", "smc-bl.ron", "fuzzy.ron", "smc.ron"] {
        let ControllerParams::SlidingMode(p) = load(name) else { panic!("{name}") };
        let mut c = SlidingMode::<6>::new(&p).unwrap();
        c.step(&terms, &x, &r, 0.0);
        gains.push(c.diagnostics().gain);
        assert_eq!(p.lambda, biped_control::PerJoint::All(10.0), "{name}: same Λ");
    }
    assert!(
        (gains[0] - gains[1]).abs().max() < 1e-12 && (gains[0] - gains[2]).abs().max() < 1e-12,
        "{gains:?}"
    );
    // the paper's Fig. 11 law: a constant K = F + η = 1 N m on every joint
    assert!((gains[3] - SVector::<f64, 6>::repeat(1.0)).abs().max() < 1e-12, "{:?}", gains[3]);
}
