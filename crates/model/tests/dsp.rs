//! The closed-chain DSP: `A Ψ = 0`, `Ψ̇` equals the time derivative of `Ψ`,
//! the KKT and natural-orthogonal-complement forward dynamics agree, the
//! heel constraint holds, torque splits reproduce `τ̂`, and unactuated
//! constrained motion conserves energy with bounded constraint drift.
use crate::common;

use crate::common::{Rng, asymmetric, paper};
use biped_core::Side;
use biped_model::{Baumgarte, DspModel, Landmark, PointForce, TorqueSplit, Vector5, Vector7};
use nalgebra::{SVector, Vector2};

/// A DSP velocity on the constraint manifold.
fn feasible_velocity(dsp: &DspModel, q: &Vector7, rng: &mut Rng) -> Vector7 {
    dsp.orthogonal_complement(q).expect("regular configuration") * rng.vec::<5>(-2.0, 2.0)
}

#[test]
fn complement_annihilates_constraint_and_psi_dot_is_its_derivative() {
    let robot = asymmetric();
    let mut rng = Rng::new(20);
    for side in [Side::Left, Side::Right] {
        let dsp = robot.dsp(side);
        for _ in 0..50 {
            let q = rng.dsp_q();
            let psi = dsp.orthogonal_complement(&q).unwrap();
            let a = dsp.constraint_jacobian(&q);
            assert!((a * psi).abs().max() < 1e-13, "A Ψ = {}", a * psi);
            assert!((psi.transpose() * a.transpose()).abs().max() < 1e-13);
            let qd = feasible_velocity(dsp, &q, &mut rng);
            let red = dsp.reduced(&q, &qd).unwrap();
            let h = 1e-6;
            let fd = (dsp.orthogonal_complement(&(q + qd * h)).unwrap()
                - dsp.orthogonal_complement(&(q - qd * h)).unwrap())
                / (2.0 * h);
            assert!((fd - red.psi_dot).abs().max() < 1e-6 * (1.0 + fd.abs().max()));
            // M̂ symmetric positive definite; M̂̇ − 2Ĉ skew (finite differences of M̂ along q̇)
            assert!((red.mass - red.mass.transpose()).abs().max() < 1e-12);
            assert!(red.mass.cholesky().is_some());
            let mh = |q: &Vector7| {
                let p = dsp.orthogonal_complement(q).unwrap();
                p.transpose() * dsp.mass_matrix(q) * p
            };
            let mdot = (mh(&(q + qd * h)) - mh(&(q - qd * h))) / (2.0 * h);
            let n = mdot - red.coriolis * 2.0;
            assert!((n + n.transpose()).abs().max() < 1e-6 * (1.0 + mdot.abs().max()));
        }
    }
}

#[test]
fn kkt_and_orthogonal_complement_dynamics_agree() {
    let mut rng = Rng::new(21);
    for robot in [paper(), asymmetric()] {
        for side in [Side::Left, Side::Right] {
            let dsp = robot.dsp(side);
            for _ in 0..50 {
                let q = rng.dsp_q();
                let qd = feasible_velocity(dsp, &q, &mut rng);
                let u = rng.vec::<6>(-20.0, 20.0);
                let kkt = dsp.constrained_dynamics(&q, &qd, &u, &[], None, 0.0);
                // the constraint acceleration vanishes
                let acc = dsp.constraint_jacobian(&q) * kkt.qdd + dsp.constraint_jdot_qdot(&q, &qd);
                assert!(acc.norm() < 1e-9 * (1.0 + kkt.qdd.norm()), "heel acceleration {acc}");
                // the equations of motion hold with λ as the heel force
                let res = dsp.inverse_dynamics(&q, &qd, &kkt.qdd)
                    - biped_model_motor(&u)
                    - dsp.constraint_jacobian(&q).transpose() * kkt.heel_force;
                assert!(res.abs().max() < 1e-9 * (1.0 + u.abs().max()), "residual {res}");
                let red = dsp.reduced(&q, &qd).unwrap();
                let beta_dot = Vector5::from_fn(|i, _| qd[biped_model::INDEPENDENT[i]]);
                let bdd = red.forward_dynamics(&beta_dot, &u);
                let qdd = red.psi * bdd + red.psi_dot * beta_dot;
                assert!((qdd - kkt.qdd).abs().max() < 1e-8 * (1.0 + qdd.abs().max()), "{qdd} vs {}", kkt.qdd);
            }
        }
    }
}

/// The reduced-model predictor (`ChainState::predictor`) gives the KKT
/// solution's accelerations and the toe and heel forces and CoP of
/// `ground_reactions`, with and without pushes, on states on the ground
/// whose rates meet the constraint; and it is affine in the torque.
#[test]
fn the_reduced_predictor_agrees_with_the_kkt_dynamics_and_reactions() {
    let mut rng = Rng::new(25);
    for robot in [paper(), asymmetric()] {
        for side in [Side::Left, Side::Right] {
            let dsp = robot.dsp(side);
            for n in 0..50 {
                let toe = rng.uniform(-1.0, 1.0);
                let q = common::dsp_q_on_ground(&mut rng, &robot, side, toe);
                let qd = feasible_velocity(dsp, &q, &mut rng);
                let u = rng.vec::<6>(-30.0, 30.0);
                // a push at the hip, and one at the front ankle (on a dependent segment)
                let pushes = [
                    PointForce { at: Landmark::Hip, force: rng.vec::<2>(-40.0, 40.0) },
                    PointForce { at: Landmark::SwingAnkle, force: rng.vec::<2>(-20.0, 20.0) },
                ];
                let ext: &[PointForce] = if n % 2 == 0 { &[] } else { &pushes };
                let st = dsp.at(&q, &qd);
                let red = st.reduced().unwrap();
                let p = st.predictor(&red, ext, toe).expect("a regular state");
                let kkt = st.constrained_dynamics(&u, ext, None, toe);
                let r = st.ground_reactions(&kkt, ext, toe);
                let qdd = p.accelerations(&u);
                assert!(
                    (qdd - kkt.qdd).abs().max() < 1e-9 * (1.0 + kkt.qdd.abs().max()),
                    "{qdd} vs {}",
                    kkt.qdd
                );
                let pr = p.reactions(&u);
                let scale = 1.0 + r.toe.abs().max() + r.heel.abs().max();
                assert!((pr.toe - r.toe).abs().max() < 1e-9 * scale, "toe {} vs {}", pr.toe, r.toe);
                assert!((pr.heel - r.heel).abs().max() < 1e-9 * scale, "heel {} vs {}", pr.heel, r.heel);
                assert!((pr.cop - r.cop).abs() < 1e-9 * (1.0 + r.cop.abs()), "CoP {} vs {}", pr.cop, r.cop);
                // affine in u: the midpoint's forces are the mean
                let v = rng.vec::<6>(-30.0, 30.0);
                let (a, b, m) = (p.reactions(&u), p.reactions(&v), p.reactions(&((u + v) * 0.5)));
                assert!((m.heel - (a.heel + b.heel) * 0.5).abs().max() < 1e-9 * scale);
                assert!((m.toe - (a.toe + b.toe) * 0.5).abs().max() < 1e-9 * scale);
            }
        }
    }
}

/// One predictor serves the split and the guard: a predictor made without
/// external forces and then given them (`DspPredictor::with_external`)
/// predicts bit for bit what one made with them does, and its
/// friction-balanced split (`balanced_split`) is `split_torque_at`'s.
#[test]
fn a_predictor_given_forces_later_is_the_one_made_with_them_bit_for_bit() {
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let mut rng = Rng::new(26);
    for robot in [paper(), asymmetric()] {
        let dsp = robot.dsp(Side::Left);
        for _ in 0..30 {
            let toe = rng.uniform(-1.0, 1.0);
            let q = common::dsp_q_on_ground(&mut rng, &robot, Side::Left, toe);
            let qd = feasible_velocity(dsp, &q, &mut rng);
            let st = dsp.at(&q, &qd);
            let red = st.reduced().unwrap();
            let pushes = [
                PointForce { at: Landmark::Hip, force: rng.vec::<2>(-40.0, 40.0) },
                PointForce { at: Landmark::SwingAnkle, force: rng.vec::<2>(-20.0, 20.0) },
            ];
            let free = st.predictor(&red, &[], toe).expect("a regular state");
            let made = st.predictor(&red, &pushes, toe).unwrap();
            let given = free.with_external(&pushes);
            let u = rng.vec::<6>(-30.0, 30.0);
            assert_eq!(bits(made.accelerations(&u).as_slice()), bits(given.accelerations(&u).as_slice()));
            let (a, b) = (made.reactions(&u), given.reactions(&u));
            assert_eq!(
                bits(&[a.toe.x, a.toe.y, a.heel.x, a.heel.y, a.cop]),
                bits(&[b.toe.x, b.toe.y, b.heel.x, b.heel.y, b.cop])
            );
            // and the forces matter: without them the prediction differs
            assert_ne!(free.reactions(&u).cop.to_bits(), a.cop.to_bits());
            // the split
            let tau_hat = rng.vec::<5>(-10.0, 10.0);
            let at = st.split_torque_at(&red, &tau_hat, &TorqueSplit::FrictionBalanced, toe).unwrap();
            assert_eq!(bits(free.balanced_split(&tau_hat).unwrap().as_slice()), bits(at.as_slice()));
        }
    }
}

fn biped_model_motor(u: &SVector<f64, 6>) -> Vector7 {
    Vector7::from_fn(|i, _| if i == 0 { 0.0 } else { u[i - 1] })
}

#[test]
fn torque_splits_reproduce_the_reduced_torque() {
    let robot = paper();
    let dsp = robot.dsp(Side::Left);
    let mut rng = Rng::new(22);
    for _ in 0..30 {
        let q = rng.dsp_q();
        let qd = feasible_velocity(dsp, &q, &mut rng);
        let red = dsp.reduced(&q, &qd).unwrap();
        let tau_hat = rng.vec::<5>(-10.0, 10.0);
        for split in [
            TorqueSplit::default(),
            TorqueSplit::MinimumNorm { weights: [1.0, 2.0, 1.0, 3.0, 5.0, 1.0] },
            TorqueSplit::Prescribed { motor: 0, torque: 1.5 },
            TorqueSplit::Prescribed { motor: 4, torque: -2.0 },
        ] {
            let u = dsp
                .split_torque(&red, &tau_hat, &split)
                .unwrap_or_else(|| panic!("{split:?} failed for B = {}", red.input));
            assert!((red.input * u - tau_hat).abs().max() < 1e-9, "{split:?}");
            if let TorqueSplit::Prescribed { motor, torque } = split {
                assert_eq!(u[motor], torque);
            }
        }
        // the minimum-norm split is no larger than any other solution
        let mn = dsp.split_torque(&red, &tau_hat, &TorqueSplit::default()).unwrap();
        let other =
            dsp.split_torque(&red, &tau_hat, &TorqueSplit::Prescribed { motor: 1, torque: 3.0 }).unwrap();
        assert!(mn.norm() <= other.norm() + 1e-12);
        // the trunk motor alone drives the trunk coordinate: it cannot be prescribed
        assert!(red.input.row(4).iter().enumerate().all(|(j, &b)| (j == 5) == (b != 0.0)));
        assert!(
            dsp.split_torque(&red, &tau_hat, &TorqueSplit::Prescribed { motor: 5, torque: 0.0 }).is_none()
        );
    }
    let red = dsp.reduced(&rng.dsp_q(), &Vector7::zeros()).unwrap();
    assert!(
        dsp.split_torque(&red, &Vector5::zeros(), &TorqueSplit::MinimumNorm { weights: [0.0; 6] }).is_none()
    );
    assert!(
        dsp.split_torque(&red, &Vector5::zeros(), &TorqueSplit::Prescribed { motor: 6, torque: 0.0 })
            .is_none()
    );
}

fn rk4_step(dsp: &DspModel, q: &mut Vector7, v: &mut Vector7, h: f64, stab: Option<&Baumgarte>) {
    let f = |q: &Vector7, v: &Vector7| dsp.constrained_dynamics(q, v, &SVector::zeros(), &[], stab, 0.0).qdd;
    let (q0, v0) = (*q, *v);
    let k1 = (v0, f(&q0, &v0));
    let k2 = (v0 + k1.1 * (h / 2.0), f(&(q0 + k1.0 * (h / 2.0)), &(v0 + k1.1 * (h / 2.0))));
    let k3 = (v0 + k2.1 * (h / 2.0), f(&(q0 + k2.0 * (h / 2.0)), &(v0 + k2.1 * (h / 2.0))));
    let k4 = (v0 + k3.1 * h, f(&(q0 + k3.0 * h), &(v0 + k3.1 * h)));
    *q = q0 + (k1.0 + k2.0 * 2.0 + k3.0 * 2.0 + k4.0) * (h / 6.0);
    *v = v0 + (k1.1 + k2.1 * 2.0 + k3.1 * 2.0 + k4.1) * (h / 6.0);
}

#[test]
fn unactuated_dsp_conserves_energy_and_keeps_the_heel() {
    let robot = asymmetric();
    let dsp = robot.dsp(Side::Right);
    let mut rng = Rng::new(23);
    let q0 = Vector7::from_column_slice(&[-0.15, 1.45, 0.35, 2.8, -0.35, 1.7, 0.1]);
    let v0 = feasible_velocity(dsp, &q0, &mut rng) * 0.5;
    let heel0 = dsp.heel(&q0, 0.0);
    let energy = |q: &Vector7, v: &Vector7| dsp.kinetic_energy(q, v) + dsp.potential_energy(q);
    let e0 = energy(&q0, &v0);
    for stab in [None, Some(Baumgarte { heel: heel0, a: 20.0, b: 20.0 })] {
        let (mut q, mut v) = (q0, v0);
        let (mut drift, mut de): (f64, f64) = (0.0, 0.0);
        let h = 2e-4;
        // 0.25 s: the unactuated chain collapses, fast enough to be a real test
        for _ in 0..1250 {
            rk4_step(dsp, &mut q, &mut v, h, stab.as_ref());
            drift = drift.max((dsp.heel(&q, 0.0) - heel0).norm());
            de = de.max((energy(&q, &v) - e0).abs());
        }
        assert!(drift < 1e-8, "heel drift {drift:e} with {stab:?}");
        assert!(de < 1e-6 * e0.abs(), "energy drift {de:e} of {e0} with {stab:?}");
        assert!((q - q0).norm() > 0.05, "the chain did move");
    }
}

#[test]
fn external_force_enters_kkt_as_generalized_force() {
    let robot = paper();
    let dsp = robot.dsp(Side::Left);
    let mut rng = Rng::new(24);
    let q = rng.dsp_q();
    let qd = feasible_velocity(dsp, &q, &mut rng);
    let u = rng.vec::<6>(-5.0, 5.0);
    let push = PointForce { at: Landmark::Hip, force: Vector2::new(20.0, 0.0) };
    let kkt = dsp.constrained_dynamics(&q, &qd, &u, &[push], None, 0.0);
    let res = dsp.inverse_dynamics(&q, &qd, &kkt.qdd)
        - biped_model_motor(&u)
        - dsp.generalized_force(&push, &q)
        - dsp.constraint_jacobian(&q).transpose() * kkt.heel_force;
    assert!(res.abs().max() < 1e-9);
}

#[test]
fn reduced_dsp_in_beta_alone_reproduces_the_closed_chain() {
    use biped_core::Dynamics;
    let mut rng = Rng::new(25);
    for robot in [paper(), asymmetric()] {
        for side in [Side::Left, Side::Right] {
            let dsp = robot.dsp(side);
            for _ in 0..20 {
                let toe = rng.uniform(-0.5, 0.5);
                let q = common::dsp_q_on_ground(&mut rng, &robot, side, toe);
                let red = biped_model::ReducedDsp::new(dsp, &q, toe).expect("a branch reproduces q");
                let beta = Vector5::from_fn(|i, _| q[biped_model::INDEPENDENT[i]]);
                let full = red.full_coordinates(&beta).unwrap();
                assert!((full - q).abs().max() < 1e-9, "{full} vs {q}");
                let bd = rng.vec::<5>(-1.0, 1.0);
                let t = red.terms(&beta, &bd);
                let r = dsp.reduced(&q, &(dsp.orthogonal_complement(&q).unwrap() * bd)).unwrap();
                assert!((t.mass - r.mass).abs().max() < 1e-9 && (t.gravity - r.gravity).abs().max() < 1e-8);
                assert!((t.coriolis - r.coriolis).abs().max() < 1e-8);
                // a perturbed β keeps the heel where it was
                let beta2 = beta + rng.vec::<5>(-0.02, 0.02);
                let q2 = red.full_coordinates(&beta2).unwrap();
                assert!((dsp.heel(&q2, toe) - red.heel()).norm() < 1e-12);
                // M̂(β) is the mass matrix of a 5-DOF system: Ṁ̂ − 2Ĉ skew along β̇
                let h = 1e-6;
                let mdot = (red.terms(&(beta + bd * h), &bd).mass - red.terms(&(beta - bd * h), &bd).mass)
                    / (2.0 * h);
                let n = mdot - t.coriolis * 2.0;
                assert!((n + n.transpose()).abs().max() < 1e-6 * (1.0 + mdot.abs().max()));
            }
        }
    }
}

#[test]
fn the_friction_balanced_split_moves_nothing_and_only_squeezes_the_contacts() {
    // the split's free direction changes only the force the two contacts
    // exert on each other through the robot: the same motion, zero net
    // force change, and the change along the line from the toe to the heel
    // (horizontal when both are on the floor: crates/sim/tests/split.rs)
    let robot = paper();
    let dsp = robot.dsp(Side::Left);
    let mut rng = Rng::new(31);
    for _ in 0..40 {
        let q = rng.dsp_q();
        let qd = feasible_velocity(dsp, &q, &mut rng);
        let red = dsp.reduced(&q, &qd).unwrap();
        let tau_hat = rng.vec::<5>(-10.0, 10.0);
        let st = dsp.at(&q, &qd);
        let u0 = dsp.split_torque(&red, &tau_hat, &TorqueSplit::default()).unwrap();
        let u = st.split_torque_at(&red, &tau_hat, &TorqueSplit::FrictionBalanced, 0.0).unwrap();
        assert!((red.input * u - tau_hat).abs().max() < 1e-9 * (1.0 + tau_hat.abs().max()));
        let (a0, a) =
            (st.constrained_dynamics(&u0, &[], None, 0.0), st.constrained_dynamics(&u, &[], None, 0.0));
        assert!((a0.qdd - a.qdd).abs().max() < 1e-8 * (1.0 + a0.qdd.abs().max()), "{} vs {}", a0.qdd, a.qdd);
        let (r0, r) = (st.ground_reactions(&a0, &[], 0.0), st.ground_reactions(&a, &[], 0.0));
        let (dt, dh) = (r.toe - r0.toe, r.heel - r0.heel);
        assert!((dt + dh).norm() < 1e-8 * (1.0 + dh.norm()), "net {}", dt + dh);
        let toe = Vector2::zeros(); // the chain's origin
        let line = dsp.heel(&q, 0.0) - toe;
        let cross = line.x * dh.y - line.y * dh.x;
        assert!(cross.abs() < 1e-8 * (1.0 + dh.norm()) * line.norm(), "squeeze off the line: {dh} vs {line}");
    }
    // without the state the split is not defined
    let q = rng.dsp_q();
    let red = dsp.reduced(&q, &Vector7::zeros()).unwrap();
    assert!(dsp.split_torque(&red, &Vector5::zeros(), &TorqueSplit::FrictionBalanced).is_none());
}
