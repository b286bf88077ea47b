//! Disturbance compensation for any controller: a generalized-momentum
//! observer ([`MomentumObserver`]) estimates the external generalized force
//! — a push, and the model error lumped with it — and its estimate is
//! subtracted from the wrapped controller's torque (feedforward).
//!
//! `τ = τ_inner(x, r) − r̂`, with `r̂` the observer's residual at this
//! sample, fed with the torque this wrapper commanded over the last period
//! (so it assumes the command is applied as given: no torque limit, delay
//! or motor split that changes it). On the exact model without a push
//! `r̂ ≈ 0` and the wrapped law is unchanged; with a constant external force
//! `r̂ → τ_ext` with time constant `1/K_o`, and the feedforward cancels it.
//! The observer restarts at every phase start (its coordinates change at a
//! switch): for the first sample of a phase `r̂ = 0`.

use crate::{ControlError, Controller, Diagnostics, DynamicsTerms, MomentumObserver, Setpoint, State};
use nalgebra::SVector;

/// A controller with disturbance-observer feedforward.
#[derive(Debug, Clone)]
pub struct Compensated<C, const N: usize> {
    inner: C,
    observer: MomentumObserver<N>,
    /// The torque commanded at the last step (applied since).
    last: SVector<f64, N>,
    estimate: SVector<f64, N>,
}

impl<C: Controller<N>, const N: usize> Compensated<C, N> {
    /// `inner` compensated by an observer of bandwidth `K_o` [1/s] (finite,
    /// `> 0`; `K_o` times the control period must not exceed 1).
    ///
    /// # Errors
    /// A bandwidth that is not finite and positive.
    pub fn new(inner: C, bandwidth: f64) -> Result<Self, ControlError> {
        Ok(Compensated {
            inner,
            observer: MomentumObserver::new(bandwidth)?,
            last: SVector::zeros(),
            estimate: SVector::zeros(),
        })
    }

    /// The current estimate of the external generalized force `r̂`.
    #[must_use]
    pub fn estimate(&self) -> &SVector<f64, N> {
        &self.estimate
    }

    /// The wrapped controller.
    #[must_use]
    pub fn inner(&self) -> &C {
        &self.inner
    }
}

impl<C: Controller<N>, const N: usize> Controller<N> for Compensated<C, N> {
    fn step(&mut self, terms: &DynamicsTerms<N>, x: &State<N>, r: &Setpoint<N>, dt: f64) -> SVector<f64, N> {
        // a period the observer cannot take (dt ≤ 0, or K_o dt > 1) keeps the
        // last estimate rather than failing the step
        if let Ok(e) = self.observer.update(terms, x, &self.last, dt) {
            self.estimate = e;
        }
        let tau = self.inner.step(terms, x, r, dt) - self.estimate;
        self.last = tau;
        tau
    }

    fn reset(&mut self) {
        self.inner.reset();
        self.on_phase_start();
    }

    fn on_phase_start(&mut self) {
        self.inner.on_phase_start();
        self.observer.reset();
        self.last = SVector::zeros();
        self.estimate = SVector::zeros();
    }

    fn diagnostics(&self) -> Diagnostics<N> {
        self.inner.diagnostics()
    }
}
