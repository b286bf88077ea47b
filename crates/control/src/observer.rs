//! A generalized-momentum disturbance observer (De Luca and Mattone,
//! ICRA 2003; Haddadin, De Luca and Albu-Schäffer, IEEE T-RO 2017).
//!
//! For `M(q) q̈ + C(q, q̇) q̇ + G(q) = τ + τ_ext` the generalized momentum
//! `p = M q̇` obeys `ṗ = τ + Cᵀ q̇ − G + τ_ext` (because `Ṁ = C + Cᵀ`). The
//! residual
//!
//! `r(t) = K_o [p(t) − p(0) − ∫₀ᵗ (τ + Cᵀ q̇ − G + r) ds]`
//!
//! then obeys `ṙ = K_o (τ_ext − r)`: a first-order, decoupled estimate of
//! the external generalized force with bandwidth `K_o` [1/s], from
//! positions, velocities and the applied torque only (no acceleration, no
//! inverse of `M`). On an exact model without external force it stays at
//! zero up to the integration error; with a model error it estimates the
//! model error as a force too (which is what a feedforward wants).
//!
//! Sampled form (sample-and-hold torque over each period `dt`): the model
//! part `Cᵀ q̇ − G` is integrated by the trapezoidal rule between samples,
//! the held torque and the residual by its value over the period; stable for
//! `K_o dt < 2`, and `K_o dt ≤ 1` is enforced.

use crate::{ControlError, State};
use biped_core::DynamicsTerms;
use nalgebra::SVector;

/// The observer of an `N`-coordinate system.
#[derive(Debug, Clone, PartialEq)]
pub struct MomentumObserver<const N: usize> {
    gain: SVector<f64, N>,
    /// `p(0)`, the momentum at the first update.
    p0: Option<SVector<f64, N>>,
    /// `∫ (τ + Cᵀ q̇ − G + r)` so far.
    integral: SVector<f64, N>,
    /// `Cᵀ q̇ − G` at the last update.
    model: SVector<f64, N>,
    residual: SVector<f64, N>,
}

impl<const N: usize> MomentumObserver<N> {
    /// An observer with the same bandwidth `K_o` [1/s] on every coordinate
    /// (finite, `> 0`).
    pub fn new(bandwidth: f64) -> Result<Self, ControlError> {
        Self::with_gains(SVector::repeat(bandwidth))
    }

    /// An observer with bandwidth `gains[i]` on coordinate `i`.
    pub fn with_gains(gains: SVector<f64, N>) -> Result<Self, ControlError> {
        if let Some(&g) = gains.iter().find(|g| !(g.is_finite() && **g > 0.0)) {
            return Err(ControlError::InvalidGain {
                field: "bandwidth".into(),
                value: g,
                allowed: "a finite value > 0 [1/s]",
            });
        }
        Ok(MomentumObserver {
            gain: gains,
            p0: None,
            integral: SVector::zeros(),
            model: SVector::zeros(),
            residual: SVector::zeros(),
        })
    }

    /// Forgets the past: the next update starts a new estimate at zero.
    pub fn reset(&mut self) {
        self.p0 = None;
        self.integral = SVector::zeros();
        self.residual = SVector::zeros();
    }

    /// The current estimate of the external generalized force.
    #[must_use]
    pub fn estimate(&self) -> SVector<f64, N> {
        self.residual
    }

    /// Updates the estimate at a new sample: the model `terms` and the
    /// measured state `x` at this sample, `tau` the generalized torque that
    /// was applied (held) over the period `dt` \[s\] that ends here. The first
    /// call only starts the estimate (`p(0)`) and returns zero; `tau` and
    /// `dt` are then ignored. Errors if `K_o dt > 1` or `dt` is not
    /// positive.
    pub fn update(
        &mut self,
        terms: &DynamicsTerms<N>,
        x: &State<N>,
        tau: &SVector<f64, N>,
        dt: f64,
    ) -> Result<SVector<f64, N>, ControlError> {
        let p = terms.mass * x.qd;
        let model = terms.coriolis.transpose() * x.qd - terms.gravity;
        let Some(p0) = self.p0 else {
            self.p0 = Some(p);
            self.model = model;
            self.residual = SVector::zeros();
            return Ok(self.residual);
        };
        let fastest = self.gain.max();
        if !(dt > 0.0 && dt.is_finite() && fastest * dt <= 1.0) {
            return Err(ControlError::InvalidGain {
                field: "dt".into(),
                value: dt,
                allowed: "a positive period with K_o dt ≤ 1 for the largest bandwidth K_o",
            });
        }
        self.integral += (tau + (self.model + model) * 0.5 + self.residual) * dt;
        self.model = model;
        self.residual = self.gain.component_mul(&(p - p0 - self.integral));
        Ok(self.residual)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use biped_core::Dynamics;
    use nalgebra::{Matrix2, Vector2};

    /// A two-link arm in a vertical plane (Spong), as in the crate's example.
    struct Arm;

    impl Dynamics<2> for Arm {
        fn terms(&self, q: &Vector2<f64>, qd: &Vector2<f64>) -> DynamicsTerms<2> {
            let ([m1, m2], [lc1, lc2], [i1, i2], l1, g) = ([1.0, 0.8], [0.25, 0.2], [0.02, 0.015], 0.5, 9.81);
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

    /// Simulates the arm under a PD law plus `external` (1 µs RK4 steps
    /// inside each 1 ms sample), observing with bandwidth `k`; returns the
    /// estimate at each sample.
    fn run(external: Vector2<f64>, k: f64, samples: usize) -> Vec<Vector2<f64>> {
        let dt = 1e-3;
        let sub = 100;
        let h = dt / sub as f64;
        let mut obs = MomentumObserver::<2>::new(k).unwrap();
        let (mut q, mut qd) = (Vector2::new(0.3, -0.4), Vector2::new(0.0, 0.5));
        let mut tau = Vector2::zeros();
        let mut out = Vec::new();
        for n in 0..samples {
            let t = n as f64 * dt;
            let terms = Arm.terms(&q, &qd);
            out.push(obs.update(&terms, &State { q, qd }, &tau, dt).unwrap());
            // a moving reference so that every term of the dynamics matters
            let qr = Vector2::new(0.3 + 0.4 * (2.0 * t).sin(), -0.4 + 0.3 * (3.0 * t).cos());
            tau = terms.gravity + (qr - q) * 80.0 - qd * 12.0;
            let f = |q: &Vector2<f64>, v: &Vector2<f64>| {
                let m = Arm.terms(q, v);
                m.mass.try_inverse().unwrap() * (tau + external - m.coriolis * v - m.gravity)
            };
            for _ in 0..sub {
                let (a1, v1) = (f(&q, &qd), qd);
                let (a2, v2) = (f(&(q + v1 * (h / 2.0)), &(qd + a1 * (h / 2.0))), qd + a1 * (h / 2.0));
                let (a3, v3) = (f(&(q + v2 * (h / 2.0)), &(qd + a2 * (h / 2.0))), qd + a2 * (h / 2.0));
                let (a4, v4) = (f(&(q + v3 * h), &(qd + a3 * h)), qd + a3 * h);
                q += (v1 + v2 * 2.0 + v3 * 2.0 + v4) * (h / 6.0);
                qd += (a1 + a2 * 2.0 + a3 * 2.0 + a4) * (h / 6.0);
            }
        }
        out
    }

    #[test]
    fn a_constant_external_torque_is_estimated_within_one_percent_after_five_time_constants() {
        let external = Vector2::new(1.5, -0.7);
        let k = 50.0;
        // 5 / K_o = 0.1 s = 100 samples; check every sample after it, for 2 s
        let est = run(external, k, 2100);
        for (n, r) in est.iter().enumerate().skip(101) {
            let err = (r - external).norm() / external.norm();
            assert!(err < 0.01, "sample {n}: estimate {r:?}, error {err:.2e}");
        }
        // and it is first order: after one time constant about 1 − 1/e of the way
        let one = est[20].dot(&external) / external.norm_squared();
        assert!((one - (1.0 - (-1.0f64).exp())).abs() < 0.03, "{one}");
    }

    #[test]
    fn without_external_force_on_the_exact_model_the_estimate_stays_near_zero() {
        let est = run(Vector2::zeros(), 50.0, 2000);
        let worst = est.iter().map(|r| r.norm()).fold(0.0, f64::max);
        // only the trapezoidal error of the model terms over 1 ms (6e-5 N m here, against a PD torque of
        // several N m)
        assert!(worst < 2e-4, "largest residual {worst:.2e} N m");
    }

    #[test]
    fn bad_bandwidths_and_periods_are_refused() {
        assert!(MomentumObserver::<2>::new(0.0).is_err());
        assert!(MomentumObserver::<2>::new(f64::NAN).is_err());
        let mut obs = MomentumObserver::<2>::new(2000.0).unwrap();
        let terms = Arm.terms(&Vector2::zeros(), &Vector2::zeros());
        let x = State { q: Vector2::zeros(), qd: Vector2::zeros() };
        obs.update(&terms, &x, &Vector2::zeros(), 1e-3).unwrap();
        assert!(obs.update(&terms, &x, &Vector2::zeros(), 1e-3).is_err(), "K_o dt = 2");
        assert!(obs.update(&terms, &x, &Vector2::zeros(), -1e-3).is_err());
    }
}
