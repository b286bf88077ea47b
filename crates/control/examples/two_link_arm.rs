//! `biped-control` without the biped: the paper's fuzzy-regulated sliding
//! mode on a two-link planar arm in a vertical plane (Spong's model), the
//! real arm 50 % heavier than the controller's model, tracking a
//! sinusoid at 1 kHz sample-and-hold. Only the `Dynamics` trait connects
//! the law to the plant.
//!
//! ```sh
//! cargo run -p biped-control --example two_link_arm
//! ```
use biped_control::{AnyController, Controller, ControllerParams, Dynamics, DynamicsTerms, Setpoint, State};
use nalgebra::{Matrix2, Vector2};

/// The arm: link masses, first length, centre-of-mass offsets, inertias.
struct Arm {
    m: [f64; 2],
    l1: f64,
    lc: [f64; 2],
    i: [f64; 2],
}

impl Dynamics<2> for Arm {
    fn terms(&self, q: &Vector2<f64>, qd: &Vector2<f64>) -> DynamicsTerms<2> {
        let ([m1, m2], [lc1, lc2], [i1, i2], l1, g) = (self.m, self.lc, self.i, self.l1, 9.81);
        let c2 = q[1].cos();
        let m11 = m1 * lc1 * lc1 + i1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2) + i2;
        let m12 = m2 * (lc2 * lc2 + l1 * lc2 * c2) + i2;
        let h = -m2 * l1 * lc2 * q[1].sin();
        let c12 = (q[0] + q[1]).cos();
        DynamicsTerms {
            mass: Matrix2::new(m11, m12, m12, m2 * lc2 * lc2 + i2),
            coriolis: Matrix2::new(h * qd[1], h * (qd[0] + qd[1]), -h * qd[0], 0.0),
            gravity: Vector2::new(
                (m1 * lc1 + m2 * l1) * g * q[0].cos() + m2 * lc2 * g * c12,
                m2 * lc2 * g * c12,
            ),
        }
    }
}

fn main() {
    let model = Arm { m: [1.0, 0.8], l1: 0.5, lc: [0.25, 0.2], i: [0.02, 0.015] };
    let real = Arm { m: [1.5, 1.2], i: [0.03, 0.0225], ..model };
    let params: ControllerParams = ron::from_str(
        "sliding_mode((lambda: 10.0, eta: 0.5, bound: relative(0.6), switching: sign,
           eta_rule: fuzzy(phi: 0.5, sets: (input_centres: (-1.0, -0.8, -0.6, -0.4, -0.2, 0.0, 0.2, 0.4, 0.6, 0.8, 1.0),
             output_centres: (0.0, 0.2, 0.4, 0.6, 0.8, 1.0), phi: 1.0, fallback: 0.0), normalize: true, scope: gain)))",
    )
    .expect("controller parameters");
    let mut ctl = AnyController::<2>::new(&params).expect("valid gains");
    let (dt, steps) = (1e-3, 4000);
    let reference = |t: f64| {
        let w = 2.0;
        Setpoint {
            q: Vector2::new(0.5 * (w * t).sin(), 0.3 * (w * t).cos()),
            qd: Vector2::new(0.5 * w * (w * t).cos(), -0.3 * w * (w * t).sin()),
            qdd: Vector2::new(-0.5 * w * w * (w * t).sin(), -0.3 * w * w * (w * t).cos()),
        }
    };
    let (mut q, mut qd) = (reference(0.0).q, reference(0.0).qd);
    let mut worst: f64 = 0.0;
    for k in 0..steps {
        let t = k as f64 * dt;
        let r = reference(t);
        let tau = ctl.control(&model, &State { q, qd }, &r, dt);
        if t > 1.0 {
            worst = worst.max((q - r.q).abs().max());
        }
        // the real arm over the period, torque held (RK4)
        let f = |q: &Vector2<f64>, v: &Vector2<f64>| {
            let m = real.terms(q, v);
            m.mass.try_inverse().expect("SPD") * (tau - m.coriolis * v - m.gravity)
        };
        let (a1, v1) = (f(&q, &qd), qd);
        let (a2, v2) = (f(&(q + v1 * (dt / 2.0)), &(qd + a1 * (dt / 2.0))), qd + a1 * (dt / 2.0));
        let (a3, v3) = (f(&(q + v2 * (dt / 2.0)), &(qd + a2 * (dt / 2.0))), qd + a2 * (dt / 2.0));
        let (a4, v4) = (f(&(q + v3 * dt), &(qd + a3 * dt)), qd + a3 * dt);
        q += (v1 + v2 * 2.0 + v3 * 2.0 + v4) * (dt / 6.0);
        qd += (a1 + a2 * 2.0 + a3 * 2.0 + a4) * (dt / 6.0);
    }
    let d = ctl.diagnostics();
    println!("fuzzy SMC on a two-link arm 50 % heavier than its model, 1 kHz, 4 s");
    println!("largest tracking error after 1 s: {:.3} mrad", 1e3 * worst);
    println!(
        "last switching gain K = [{:.3}, {:.3}] N m, η = [{:.3}, {:.3}] N m",
        d.gain[0], d.gain[1], d.eta[0], d.eta[1]
    );
    assert!(worst < 0.05, "the law should track within 50 mrad, got {worst}");
}
