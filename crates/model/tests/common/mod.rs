//! Reference robots and random states shared by the model's tests.
#![allow(dead_code, unreachable_pub)]

use biped_model::{Robot, RobotParams, Vector7};
use nalgebra::{SVector, Vector6};

/// The shipped paper robot.
pub fn paper_params() -> RobotParams {
    ron::from_str(include_str!("../../../../fixtures/robot/paper.ron")).expect("paper.ron parses")
}

pub fn paper() -> Robot {
    Robot::new(paper_params()).expect("paper robot is valid")
}

/// An asymmetric robot: every mass, length and offset different, so that
/// index or side mix-ups cannot cancel out.
pub fn asymmetric() -> Robot {
    let mut p = paper_params();
    p.trunk = biped_model::Link { length: 0.62, mass: 8.3, inertia: 0.31, com: 0.21 };
    p.left.thigh = biped_model::Link { length: 0.47, mass: 1.3, inertia: 0.027, com: 0.19 };
    p.left.shank = biped_model::Link { length: 0.52, mass: 0.8, inertia: 0.017, com: 0.29 };
    p.left.foot = biped_model::Foot { heel: 0.06, toe: 0.14, mass: 0.25, inertia: 1.3e-3 };
    p.right.thigh = biped_model::Link { length: 0.51, mass: 1.1, inertia: 0.024, com: 0.23 };
    p.right.shank = biped_model::Link { length: 0.49, mass: 0.9, inertia: 0.019, com: 0.21 };
    p.right.foot = biped_model::Foot { heel: 0.045, toe: 0.16, mass: 0.15, inertia: 0.8e-3 };
    p.gravity = 9.79;
    Robot::new(p).expect("asymmetric robot is valid")
}

/// Deterministic pseudo-random numbers (SplitMix64) for sampled tests.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
    pub fn vec<const N: usize>(&mut self, lo: f64, hi: f64) -> SVector<f64, N> {
        SVector::from_fn(|_, _| self.uniform(lo, hi))
    }
    /// A walking-like SSP configuration (knees forward).
    pub fn ssp_q(&mut self) -> Vector6<f64> {
        Vector6::new(
            self.uniform(1.1, 2.0),
            self.uniform(0.05, 0.9),
            self.uniform(2.6, 3.6),
            self.uniform(-0.9, -0.05),
            self.uniform(1.2, 1.9),
            self.uniform(-0.4, 0.4),
        )
    }
    /// A walking-like DSP configuration (not necessarily on the constraint).
    pub fn dsp_q(&mut self) -> Vector7 {
        let s = self.ssp_q();
        Vector7::from_column_slice(&[self.uniform(-0.4, 0.0), s[0], s[1], s[2], s[3], s[4], s[5]])
    }
}

/// A DSP configuration with the front heel on the ground, via the IK.
pub fn dsp_q_on_ground(rng: &mut Rng, robot: &Robot, rear: biped_core::Side, toe: f64) -> Vector7 {
    let dsp = robot.dsp(rear);
    loop {
        let phi = rng.uniform(-0.3, 0.0);
        let foot = rng.uniform(0.0, 0.3);
        let heel = nalgebra::Vector2::new(toe + rng.uniform(0.2, 0.5), 0.0);
        let target = biped_model::DspTarget {
            rear_foot_angle: phi,
            hip: nalgebra::Vector2::new(toe + rng.uniform(0.0, 0.3), rng.uniform(0.75, 0.9)),
            front_ankle: heel + biped_core::e(foot) * dsp.swing_leg().foot.heel,
            front_foot_angle: foot,
            trunk_angle: rng.uniform(1.3, 1.8),
        };
        if let Ok(q) = dsp.inverse_kinematics(&target, toe, biped_model::KneeBend::Forward) {
            return q;
        }
    }
}
