//! Computed torque.

use crate::{ComputedTorqueParams, ControlError, Controller, Diagnostics, DynamicsTerms, Setpoint, State};
use nalgebra::SVector;

/// `τ = M(q̈_d − K_v ė − K_p e) + C q̇ + G` with `e = q − q_d`: on the exact
/// model the error obeys `ë + K_v ė + K_p e = 0`.
#[derive(Debug, Clone, PartialEq)]
pub struct ComputedTorque<const N: usize> {
    kp: SVector<f64, N>,
    kv: SVector<f64, N>,
    last: Diagnostics<N>,
}

impl<const N: usize> ComputedTorque<N> {
    /// Validates the gains (`K_p`, `K_v` > 0).
    pub fn new(p: &ComputedTorqueParams) -> Result<Self, ControlError> {
        Ok(ComputedTorque {
            kp: p.kp.resolve("kp", crate::params::bounds::KP)?,
            kv: p.kv.resolve("kv", crate::params::bounds::KV)?,
            last: Diagnostics::default(),
        })
    }
}

impl<const N: usize> Controller<N> for ComputedTorque<N> {
    fn step(&mut self, terms: &DynamicsTerms<N>, x: &State<N>, r: &Setpoint<N>, _dt: f64) -> SVector<f64, N> {
        let e = x.q - r.q;
        let ed = x.qd - r.qd;
        let a = r.qdd - self.kv.component_mul(&ed) - self.kp.component_mul(&e);
        let tau = terms.torque(&a, &x.qd);
        self.last.equivalent = tau;
        tau
    }

    fn reset(&mut self) {
        self.last = Diagnostics::default();
    }

    fn diagnostics(&self) -> Diagnostics<N> {
        self.last
    }
}
