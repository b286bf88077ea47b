//! A plant whose answer is known: the two-link planar arm in a vertical
//! plane (Spong's textbook model, Christoffel C), shared by the tests and
//! the bench. It has nothing to do with the biped: the controllers only see
//! `Dynamics`.
#![allow(dead_code, unreachable_pub)]

use biped_control::{Dynamics, DynamicsTerms};
use nalgebra::{Matrix2, Vector2};

#[derive(Debug, Clone, Copy)]
pub struct Arm {
    pub m: [f64; 2],
    pub l1: f64,
    pub lc: [f64; 2],
    pub i: [f64; 2],
    pub g: f64,
}

impl Arm {
    pub fn nominal() -> Self {
        Arm { m: [1.0, 0.8], l1: 0.5, lc: [0.25, 0.2], i: [0.02, 0.015], g: 9.81 }
    }

    /// Every mass and inertia scaled by `k` (M, C, G scale by `k`).
    pub fn scaled(k: f64) -> Self {
        let a = Self::nominal();
        Arm { m: [a.m[0] * k, a.m[1] * k], i: [a.i[0] * k, a.i[1] * k], ..a }
    }

    pub fn forward(&self, q: &Vector2<f64>, qd: &Vector2<f64>, tau: &Vector2<f64>) -> Vector2<f64> {
        let t = self.terms(q, qd);
        t.mass.try_inverse().unwrap() * (tau - t.coriolis * qd - t.gravity)
    }
}

impl Dynamics<2> for Arm {
    fn terms(&self, q: &Vector2<f64>, qd: &Vector2<f64>) -> DynamicsTerms<2> {
        let [m1, m2] = self.m;
        let [lc1, lc2] = self.lc;
        let [i1, i2] = self.i;
        let l1 = self.l1;
        let c2 = q[1].cos();
        let m11 = m1 * lc1 * lc1 + i1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2) + i2;
        let m12 = m2 * (lc2 * lc2 + l1 * lc2 * c2) + i2;
        let m22 = m2 * lc2 * lc2 + i2;
        let h = -m2 * l1 * lc2 * q[1].sin();
        let c12 = (q[0] + q[1]).cos();
        DynamicsTerms {
            mass: Matrix2::new(m11, m12, m12, m22),
            coriolis: Matrix2::new(h * qd[1], h * (qd[0] + qd[1]), -h * qd[0], 0.0),
            gravity: Vector2::new(
                (m1 * lc1 + m2 * l1) * self.g * q[0].cos() + m2 * lc2 * self.g * c12,
                m2 * lc2 * self.g * c12,
            ),
        }
    }
}

/// One RK4 step of the arm under `tau(t, q, q̇)` (evaluated at every stage).
pub fn rk4(
    arm: &Arm,
    t: f64,
    q: &mut Vector2<f64>,
    v: &mut Vector2<f64>,
    h: f64,
    mut tau: impl FnMut(f64, &Vector2<f64>, &Vector2<f64>) -> Vector2<f64>,
) {
    let mut f = |t: f64, q: &Vector2<f64>, v: &Vector2<f64>| arm.forward(q, v, &tau(t, q, v));
    let (q0, v0) = (*q, *v);
    let a1 = f(t, &q0, &v0);
    let (q2, v2) = (q0 + v0 * (h / 2.0), v0 + a1 * (h / 2.0));
    let a2 = f(t + h / 2.0, &q2, &v2);
    let (q3, v3) = (q0 + v2 * (h / 2.0), v0 + a2 * (h / 2.0));
    let a3 = f(t + h / 2.0, &q3, &v3);
    let (q4, v4) = (q0 + v3 * h, v0 + a3 * h);
    let a4 = f(t + h, &q4, &v4);
    *q = q0 + (v0 + v2 * 2.0 + v3 * 2.0 + v4) * (h / 6.0);
    *v = v0 + (a1 + a2 * 2.0 + a3 * 2.0 + a4) * (h / 6.0);
}

/// A smooth reference: `q_d = a sin(ω t) + c`.
pub fn reference(t: f64) -> biped_control::Setpoint<2> {
    let w = [1.3, 2.1];
    let a = [0.4, 0.6];
    let c = [0.3, 0.8];
    let f = |k: usize| {
        (
            a[k] * (w[k] * t).sin() + c[k],
            a[k] * w[k] * (w[k] * t).cos(),
            -a[k] * w[k] * w[k] * (w[k] * t).sin(),
        )
    };
    let (p0, v0, a0) = f(0);
    let (p1, v1, a1) = f(1);
    biped_control::Setpoint { q: Vector2::new(p0, p1), qd: Vector2::new(v0, v1), qdd: Vector2::new(a0, a1) }
}
