//! The model interface controllers see: `M(q) q̈ + C(q, q̇) q̇ + G(q) = τ`.
//!
//! Anything with a mass matrix, a Christoffel matrix and a gravity vector
//! in `N` coordinates implements [`Dynamics`] (a biped phase, a manipulator);
//! a controller written against it never names the robot.

use nalgebra::{SMatrix, SVector};

/// `M`, `C` and `G` at one state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynamicsTerms<const N: usize> {
    /// Mass matrix `M(q)`, symmetric positive definite.
    pub mass: SMatrix<f64, N, N>,
    /// Christoffel matrix `C(q, q̇)` (`Ṁ − 2C` skew-symmetric).
    pub coriolis: SMatrix<f64, N, N>,
    /// Gravity vector `G(q)`.
    pub gravity: SVector<f64, N>,
}

impl<const N: usize> DynamicsTerms<N> {
    /// `M a + C v + G`: the torque that gives acceleration `a` when the
    /// velocity-product terms are evaluated with `v` (for computed torque,
    /// `a = q̈_d…`, `v = q̇`; for sliding mode, `a = q̈_r`, `v = q̇_r`).
    #[inline]
    #[must_use]
    pub fn torque(&self, a: &SVector<f64, N>, v: &SVector<f64, N>) -> SVector<f64, N> {
        self.mass * a + self.coriolis * v + self.gravity
    }
}

/// A mechanical model in `N` generalized coordinates.
pub trait Dynamics<const N: usize> {
    /// `M(q)`, `C(q, q̇)`, `G(q)`.
    fn terms(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> DynamicsTerms<N>;
}
