//! Physics of the closed-form dynamics: `M` symmetric positive definite,
//! `Ṁ − 2C` skew-symmetric, agreement with an independent recursive
//! Newton–Euler formulation to 1e-10, forward/inverse dynamics round trips,
//! external forces as `JᵀF`, and energy conservation of unactuated motion.

use crate::common::{Rng, asymmetric, paper};
use biped_core::Side;
use biped_model::{Chain, Landmark, PointForce, Robot, rnea};
use nalgebra::{SMatrix, SVector, Vector2, Vector6};

const SIDES: [Side; 2] = [Side::Left, Side::Right];

fn robots() -> [Robot; 2] {
    [paper(), asymmetric()]
}

fn check_spd<const N: usize>(m: &SMatrix<f64, N, N>) {
    let asym = (m - m.transpose()).abs().max();
    assert!(asym < 1e-14 * m.abs().max(), "M not symmetric: {asym:e}");
    let chol = m.cholesky().expect("M positive definite");
    let pivots = chol.l().diagonal();
    assert!(pivots.min() > 1e-4, "M nearly singular: Cholesky pivots {pivots}");
}

fn check_skew<const N: usize>(chain: &Chain<N>, q: &SVector<f64, N>, qd: &SVector<f64, N>) {
    let h = 1e-6;
    let mdot = (chain.mass_matrix(&(q + qd * h)) - chain.mass_matrix(&(q - qd * h))) / (2.0 * h);
    let c = chain.coriolis_matrix(q, qd);
    let n = mdot - c * 2.0;
    let skew = (n + n.transpose()).abs().max();
    assert!(skew < 1e-7 * (1.0 + mdot.abs().max()), "Ṁ − 2C not skew: {skew:e}");
    let t = chain.terms(q, qd);
    assert_eq!((t.mass, t.coriolis, t.gravity), (chain.mass_matrix(q), c, chain.gravity(q)));
    // and C is consistent with the velocity-product vector
    let cv = (c * qd - chain.coriolis(q, qd)).abs().max();
    assert!(cv < 1e-12 * (1.0 + chain.coriolis(q, qd).abs().max()), "C q̇ mismatch {cv:e}");
}

#[test]
fn mass_matrix_spd_and_christoffel_skew_both_phases() {
    let mut rng = Rng::new(1);
    for robot in robots() {
        for side in SIDES {
            for _ in 0..50 {
                let q = rng.ssp_q();
                let qd = rng.vec::<6>(-3.0, 3.0);
                check_spd(&robot.ssp(side).mass_matrix(&q));
                check_skew(robot.ssp(side), &q, &qd);
                let q7 = rng.dsp_q();
                let qd7 = rng.vec::<7>(-3.0, 3.0);
                check_spd(&robot.dsp(side).mass_matrix(&q7));
                check_skew(robot.dsp(side), &q7, &qd7);
            }
        }
    }
}

fn close<const N: usize>(a: &SVector<f64, N>, b: &SVector<f64, N>, tol: f64, what: &str) {
    let err = (a - b).abs().max();
    assert!(err <= tol * (1.0 + b.abs().max()), "{what}: {a} vs {b} (err {err:e})");
}

#[test]
fn closed_form_agrees_with_newton_euler_ssp() {
    let mut rng = Rng::new(2);
    for robot in robots() {
        for side in SIDES {
            let ssp = robot.ssp(side);
            for _ in 0..100 {
                let q = rng.ssp_q();
                let qd = rng.vec::<6>(-4.0, 4.0);
                let qdd = rng.vec::<6>(-20.0, 20.0);
                let zero = Vector6::zeros();
                let ne = |qd: &Vector6<f64>, qdd: &Vector6<f64>| {
                    rnea::ssp_inverse_dynamics(robot.params(), side, &q, qd, qdd).tau
                };
                let g = ne(&zero, &zero);
                close(&ssp.gravity(&q), &g, 1e-10, "G");
                close(&ssp.coriolis(&q, &qd), &(ne(&qd, &zero) - g), 1e-10, "C q̇");
                let m = ssp.mass_matrix(&q);
                for j in 0..6 {
                    let col = ne(&zero, &Vector6::ith(j, 1.0)) - g;
                    close(&m.column(j).into_owned(), &col, 1e-10, "M column");
                }
                close(&ssp.inverse_dynamics(&q, &qd, &qdd), &ne(&qd, &qdd), 1e-10, "inverse dynamics");
            }
        }
    }
}

#[test]
fn closed_form_agrees_with_newton_euler_dsp() {
    let mut rng = Rng::new(3);
    for robot in robots() {
        for side in SIDES {
            let dsp = robot.dsp(side);
            for _ in 0..100 {
                let q = rng.dsp_q();
                let qd = rng.vec::<7>(-4.0, 4.0);
                let qdd = rng.vec::<7>(-20.0, 20.0);
                let zero = SVector::<f64, 7>::zeros();
                let ne = |qd: &SVector<f64, 7>, qdd: &SVector<f64, 7>| {
                    rnea::dsp_inverse_dynamics(robot.params(), side, &q, qd, qdd).tau
                };
                let g = ne(&zero, &zero);
                close(&dsp.gravity(&q), &g, 1e-10, "G");
                close(&dsp.coriolis(&q, &qd), &(ne(&qd, &zero) - g), 1e-10, "C q̇");
                let m = dsp.mass_matrix(&q);
                for j in 0..7 {
                    let col = ne(&zero, &SVector::<f64, 7>::ith(j, 1.0)) - g;
                    close(&m.column(j).into_owned(), &col, 1e-10, "M column");
                }
                close(&dsp.inverse_dynamics(&q, &qd, &qdd), &ne(&qd, &qdd), 1e-10, "inverse dynamics");
            }
        }
    }
}

#[test]
fn forward_dynamics_inverts_inverse_dynamics_with_external_force() {
    let mut rng = Rng::new(4);
    for robot in robots() {
        for side in SIDES {
            let ssp = robot.ssp(side);
            for _ in 0..50 {
                let q = rng.ssp_q();
                let qd = rng.vec::<6>(-3.0, 3.0);
                let tau = rng.vec::<6>(-30.0, 30.0);
                let push =
                    PointForce { at: Landmark::Hip, force: Vector2::new(rng.uniform(-30.0, 30.0), 5.0) };
                let qdd = ssp.forward_dynamics(&q, &qd, &tau, &[push]);
                let back = ssp.inverse_dynamics(&q, &qd, &qdd) - ssp.generalized_force(&push, &q);
                close(&back, &tau, 1e-10, "M q̈ + C q̇ + G − JᵀF = τ");
            }
        }
    }
}

#[test]
fn generalized_force_is_virtual_work_of_the_push() {
    // Jᵀ F agrees with the work done per unit joint motion (finite differences).
    let robot = asymmetric();
    let ssp = robot.ssp(Side::Right);
    let q = Vector6::new(1.4, 0.3, 2.9, -0.4, 1.8, 0.05);
    let f = PointForce { at: Landmark::TrunkTop, force: Vector2::new(20.0, -7.0) };
    let generalized = ssp.generalized_force(&f, &q);
    for j in 0..6 {
        let h = 1e-6;
        let dq = Vector6::ith(j, h);
        let dp = ssp.landmark(f.at, &(q + dq), 0.0) - ssp.landmark(f.at, &(q - dq), 0.0);
        let work = dp.dot(&f.force) / (2.0 * h);
        assert!((work - generalized[j]).abs() < 1e-7, "joint {j}: {work} vs {}", generalized[j]);
    }
}

fn rk4<const N: usize>(
    f: impl Fn(&SVector<f64, N>, &SVector<f64, N>) -> SVector<f64, N>,
    q: &mut SVector<f64, N>,
    v: &mut SVector<f64, N>,
    h: f64,
) {
    let (q0, v0) = (*q, *v);
    let k1v = f(&q0, &v0);
    let k1q = v0;
    let k2v = f(&(q0 + k1q * (h / 2.0)), &(v0 + k1v * (h / 2.0)));
    let k2q = v0 + k1v * (h / 2.0);
    let k3v = f(&(q0 + k2q * (h / 2.0)), &(v0 + k2v * (h / 2.0)));
    let k3q = v0 + k2v * (h / 2.0);
    let k4v = f(&(q0 + k3q * h), &(v0 + k3v * h));
    let k4q = v0 + k3v * h;
    *q = q0 + (k1q + k2q * 2.0 + k3q * 2.0 + k4q) * (h / 6.0);
    *v = v0 + (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (h / 6.0);
}

#[test]
fn unactuated_ssp_conserves_energy() {
    let robot = asymmetric();
    let ssp = robot.ssp(Side::Left);
    let mut q = Vector6::new(1.4, 0.3, 2.9, -0.4, 1.8, 0.05);
    let mut v = Vector6::new(0.5, -0.3, 0.8, -0.2, 1.0, -0.4);
    let energy = |q: &Vector6<f64>, v: &Vector6<f64>| ssp.kinetic_energy(q, v) + ssp.potential_energy(q);
    let e0 = energy(&q, &v);
    let mut worst: f64 = 0.0;
    let h = 2e-4;
    for _ in 0..2500 {
        rk4(|q, v| ssp.forward_dynamics(q, v, &Vector6::zeros(), &[]), &mut q, &mut v, h);
        worst = worst.max((energy(&q, &v) - e0).abs());
    }
    // 0.5 s of free fall and flailing; RK4 at 0.2 ms
    assert!(worst < 1e-6 * e0.abs(), "energy drift {worst:e} of {e0}");
    // and the motion was not trivial
    assert!(v.norm() > 1.0);
}

#[test]
fn kinetic_energy_matches_quadratic_form() {
    let mut rng = Rng::new(5);
    let robot = asymmetric();
    for side in SIDES {
        let ssp = robot.ssp(side);
        let q = rng.ssp_q();
        let v = rng.vec::<6>(-2.0, 2.0);
        let t = 0.5 * (v.transpose() * ssp.mass_matrix(&q) * v)[0];
        assert!((t - ssp.kinetic_energy(&q, &v)).abs() < 1e-12 * t);
        // gravity is the gradient of the potential energy
        let g = ssp.gravity(&q);
        for j in 0..6 {
            let h = 1e-6;
            let dq = Vector6::ith(j, h);
            let fd = (ssp.potential_energy(&(q + dq)) - ssp.potential_energy(&(q - dq))) / (2.0 * h);
            assert!((fd - g[j]).abs() < 1e-6, "∂V/∂q{j} = {fd} vs G = {}", g[j]);
        }
    }
}
