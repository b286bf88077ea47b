//! The friction-balanced torque split of the double support
//! (`TorqueSplit::FrictionBalanced`): the two point contacts need the same
//! friction coefficient, the least the pair can need, and the motion is
//! the minimum-norm split's.

use crate::common;

use biped_core::Phase;
use biped_model::TorqueSplit;
use biped_sim::{Outcome, Sample, SimSettings};

fn ratios(s: &Sample) -> Option<(f64, f64, f64)> {
    let c = &s.contact;
    (s.phase == Phase::Dsp && c.rear[1] > 0.0 && c.front[1] > 0.0).then(|| {
        let pair = (c.rear[0] + c.front[0]).abs() / (c.rear[1] + c.front[1]);
        (c.rear[0].abs() / c.rear[1], c.front[0].abs() / c.front[1], pair)
    })
}

#[test]
fn both_contacts_need_the_same_friction_and_the_walk_stays_the_same() {
    for name in ["ctm", "smc-bl", "fuzzy"] {
        let balanced = SimSettings { split: TorqueSplit::FrictionBalanced, ..SimSettings::default() };
        let (o0, m0, s0) = common::samples(name, 1, SimSettings::default());
        let (o, m, s) = common::samples(name, 1, balanced);
        assert_eq!((o0, o), (Outcome::Completed, Outcome::Completed), "{name}");
        let (mut equal, mut dsp, mut worst0, mut worst) = (0, 0, 0.0f64, 0.0f64);
        for (a, b) in s0.iter().zip(&s) {
            let (Some((r0, f0, _)), Some((r, f, pair))) = (ratios(a), ratios(b)) else { continue };
            dsp += 1;
            worst0 = worst0.max(r0.max(f0));
            worst = worst.max(r.max(f));
            if (r - f).abs() < 1e-6 && (r - pair).abs() < 1e-6 {
                equal += 1;
            }
        }
        // the split's free direction moves no coordinate at the sample it
        // is computed for; held over the period it does, a little (the
        // constraint turns with the state): the first double support stays
        // within 0.1 mrad of the minimum-norm split's
        let mut drift = 0.0f64;
        for (a, b) in s0.iter().zip(&s).take_while(|(a, _)| a.t < 0.6) {
            let (qa, qb) = (a.state.q(), b.state.q());
            for (x, y) in qa.iter().zip(qb) {
                drift = drift.max((x - y).abs());
            }
        }
        assert!(drift < 1e-4, "{name}: {drift}");
        let (e0, e) = (m0.tracking.max(), m.tracking.max());
        assert!((e - e0).abs() < 0.1 * e0, "{name}: max error {e0} → {e}");
        assert!(dsp > 500, "{name}: {dsp}");
        assert!(equal as f64 >= 0.95 * dsp as f64, "{name}: {equal} of {dsp}");
        assert!(worst <= worst0 + 1e-9, "{name}: {worst0} → {worst}");
    }
}

#[test]
fn on_the_plans_double_support_states_both_contacts_need_the_pairs_friction() {
    // on the floor the squeeze is horizontal: the normal forces stay and
    // the friction ratios of the rear toe and the front heel are the pair's
    let robot = common::robot();
    let plan = common::plan(&robot, 1);
    let mut n = 0;
    for i in 0..60 {
        let r = plan.reference(0.01 + 0.01 * i as f64).unwrap();
        let biped_gait::Joints::Dsp { q, qd, qdd } = r.joints else { continue };
        let dsp = robot.dsp(r.stance);
        let (st, red) = (dsp.at(&q, &qd), dsp.reduced(&q, &qd).unwrap());
        let pick =
            |v: &biped_model::Vector7| biped_model::Vector5::from_fn(|j, _| v[biped_model::INDEPENDENT[j]]);
        // the plan's own reduced torque, and perturbations of it
        let plan_tau = red.mass * pick(&qdd) + red.bias(&pick(&qd));
        for k in 0..3 {
            let tau_hat =
                plan_tau + biped_model::Vector5::from_fn(|j, _| ((j + k) as f64 * 0.7).sin() * k as f64);
            let u0 = dsp.split_torque(&red, &tau_hat, &TorqueSplit::default()).unwrap();
            let u = st.split_torque_at(&red, &tau_hat, &TorqueSplit::FrictionBalanced, r.origin).unwrap();
            let react =
                |u| st.ground_reactions(&st.constrained_dynamics(u, &[], None, r.origin), &[], r.origin);
            let (a, b) = (react(&u0), react(&u));
            if !(a.toe.y > 0.0 && a.heel.y > 0.0) {
                assert_eq!(u, u0);
                continue;
            }
            assert!((a.toe.y - b.toe.y).abs() < 1e-8 && (a.heel.y - b.heel.y).abs() < 1e-8);
            let pair = (b.toe.x + b.heel.x).abs() / (b.toe.y + b.heel.y);
            assert!((b.toe.x.abs() / b.toe.y - pair).abs() < 1e-9);
            assert!((b.heel.x.abs() / b.heel.y - pair).abs() < 1e-9);
            assert!(pair <= (a.toe.x.abs() / a.toe.y).max(a.heel.x.abs() / a.heel.y) + 1e-12);
            n += 1;
        }
    }
    assert!(n > 150, "{n}");
}
