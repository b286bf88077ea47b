//! A user-written control law in the simulator: a joint-space PD with
//! gravity compensation from the nominal model (not one of
//! `biped-control`'s laws), walking one cycle of the forward gait with the
//! contacts located from the robot's state.
//!
//! Run with `cargo run -p biped-sim --example custom_controller`.
use biped_control::{Controller, Diagnostics, DynamicsTerms, Setpoint, State};
use biped_gait::{GaitParams, GaitPlan};
use biped_model::Robot;
use biped_sim::{SimSettings, Simulation};
use nalgebra::SVector;

/// `τ = M (q̈_d + K_v ė + K_p e) + C q̇ + G` with `e = q_d − q`.
struct Pd<const N: usize> {
    kp: f64,
    kv: f64,
}

impl<const N: usize> Controller<N> for Pd<N> {
    fn step(&mut self, t: &DynamicsTerms<N>, x: &State<N>, r: &Setpoint<N>, _dt: f64) -> SVector<f64, N> {
        let a = r.qdd + (r.qd - x.qd) * self.kv + (r.q - x.q) * self.kp;
        t.mass * a + t.coriolis * x.qd + t.gravity
    }
    fn reset(&mut self) {}
    fn diagnostics(&self) -> Diagnostics<N> {
        Diagnostics::default()
    }
}

fn main() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures");
    let read = |p: &str| std::fs::read_to_string(format!("{dir}/{p}")).expect("fixture");
    let robot = Robot::new(ron::from_str(&read("robot/paper.ron")).expect("robot")).expect("valid robot");
    let gait: GaitParams = ron::from_str(&read("gait/forward.ron")).expect("gait");
    let plan = GaitPlan::new(&robot, &gait, 1).expect("plan");
    let sim = Simulation::new(&plan, &robot, &robot, SimSettings::default(), vec![]).expect("settings");
    let (outcome, m) = sim.run(Pd::<6> { kp: 400.0, kv: 40.0 }, Pd::<5> { kp: 400.0, kv: 40.0 }, |_| {});
    println!("{outcome}");
    println!("max tracking error {:.3} mrad", 1e3 * m.tracking.max());
    println!("deepest foot point below the floor {:.2e} m", m.contact.max_penetration);
    for e in &m.contact.events {
        println!("  {:<20} t = {:.4} s (planned {:?})", e.kind.name(), e.t, e.planned_t);
    }
}
