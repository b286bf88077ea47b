//! Disturbance-observer feedforward (`biped_control::Compensated`) in the
//! closed loop: on the exact model it leaves the walk as it was; with the
//! real robot twice as heavy as the controllers' model it turns a fall into
//! a walk with a small tracking error.

use crate::common;

use biped_control::{AnyController, Compensated};
use biped_model::Robot;
use biped_sim::{Metrics, Outcome, SimSettings, Simulation, Uncertainty};

fn run(name: &str, real: &Robot, bandwidth: Option<f64>) -> (Outcome, Metrics) {
    let robot = common::robot();
    let plan = common::plan(&robot, 2);
    let sim = Simulation::new(&plan, real, &robot, SimSettings::default(), vec![]).unwrap();
    let (ssp, dsp): (AnyController<6>, AnyController<5>) = common::controllers(name);
    match bandwidth {
        None => sim.run(ssp, dsp, |_| {}),
        Some(k) => sim.run(Compensated::new(ssp, k).unwrap(), Compensated::new(dsp, k).unwrap(), |_| {}),
    }
}

#[test]
fn on_the_exact_model_the_walk_stays_a_walk_with_millirad_errors() {
    // Not zero: early in each single support the old rear toe is still held
    // on the floor (docs/simulation.md), a constraint the SSP model does not
    // have, so the observer takes its force for a disturbance and the
    // feedforward pushes against it until the toe lifts.
    let robot = common::robot();
    for name in ["ctm", "smc-bl", "fuzzy"] {
        let (o0, m0) = run(name, &robot, None);
        let (o1, m1) = run(name, &robot, Some(100.0));
        assert_eq!((o0, o1), (Outcome::Completed, Outcome::Completed), "{name}");
        let (e0, e1) = (m0.tracking.max(), m1.tracking.max());
        println!("{name}: max error {:.3} → {:.3} mrad", e0 * 1e3, e1 * 1e3);
        assert!(e1 < 2e-3, "{name}: max error {e0} → {e1}");
        assert!(m1.contact.max_penetration <= 1e-6 && m1.contact.max_friction <= 0.6, "{name}");
    }
}

#[test]
fn with_the_robot_twice_as_heavy_the_feedforward_makes_the_walk() {
    let robot = common::robot();
    let heavy = Robot::new(Uncertainty { all: 1.0, ..Uncertainty::default() }.apply(robot.params())).unwrap();
    for name in ["ctm", "smc-bl", "fuzzy"] {
        let (plain, _) = run(name, &heavy, None);
        assert!(matches!(plain, Outcome::Fell { .. }), "{name}: {plain}");
        let (o, m) = run(name, &heavy, Some(300.0));
        assert_eq!(o, Outcome::Completed, "{name}: {o}");
        assert!(m.tracking.max() < 0.02, "{name}: max error {} rad", m.tracking.max());
        assert!(m.contact.max_penetration <= 1e-6 && m.contact.max_friction <= 0.6, "{name}");
    }
}
