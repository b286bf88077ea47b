//! Single support: the stance foot flat and fixed, six actuated coordinates.

use crate::chain::{ChainState, Landmark, PointForce, SspModel, SupportPolygon};
use biped_core::linalg::SmallCholesky;
use nalgebra::{SVector, Vector2, Vector6};

impl<'a> ChainState<'a, 6> {
    /// Forward dynamics at this state (see [`SspModel::forward_dynamics`]).
    #[must_use]
    pub fn forward_dynamics(&self, tau: &Vector6<f64>, external: &[PointForce]) -> Vector6<f64> {
        let (c, kin) = (self.chain, &self.kin);
        let d = c.tree.d_matrix(kin);
        let rhs = c.tree.segment_torques(tau) + c.external_alpha(kin, external)
            - c.tree.coriolis_alpha(kin)
            - c.tree.gravity_alpha(kin);
        match SmallCholesky::new(&d) {
            Some(ch) => c.tree.relative(&ch.solve(&rhs)),
            None => SVector::repeat(f64::NAN),
        }
    }

    /// The forward dynamics and the ground reaction at this state as
    /// functions of the motor torques alone, with the mass matrix factored
    /// and the torque-free terms computed once: for a guard or a search
    /// that tries several torques at one state. Where the mass matrix is
    /// not positive definite its accelerations are NaN, as
    /// [`Self::forward_dynamics`]'s.
    #[inline]
    #[must_use]
    pub fn predictor<'s>(&'s self, external: &'s [PointForce], origin: f64) -> SspPredictor<'s, 'a> {
        let (c, kin) = (self.chain, &self.kin);
        SspPredictor {
            state: self,
            mass: SmallCholesky::new(&c.tree.d_matrix(kin)),
            external_alpha: c.external_alpha(kin, external),
            coriolis: c.tree.coriolis_alpha(kin),
            gravity: c.tree.gravity_alpha(kin),
            external,
            origin,
        }
    }

    /// Ground reaction on the stance foot (see [`SspModel::ground_reaction`]).
    #[must_use]
    pub fn ground_reaction(&self, qdd: &Vector6<f64>, external: &[PointForce], origin: f64) -> SspReaction {
        let add = self.chain.tree.absolute(qdd);
        let force = self.total_ground_force(qdd, external);
        let ankle_moment = self.chain.ground_moment_about(&self.kin, &add, Vector2::zeros(), external);
        SspReaction { force, ankle_moment, cop: origin + ankle_moment / force.y }
    }

    /// [`Self::ground_reaction`] for the motion `q̈` that the motor torques
    /// `tau` give (`q̈ = forward_dynamics(tau, external)`), with the moment
    /// about the ankle from the stance foot's own balance instead of the
    /// whole body's: the foot is at rest, so the ground's moment about the
    /// ankle is the ankle torque `τ1`, plus the foot's weight's moment
    /// (none with its centre of mass above the ankle, as the model has it),
    /// less the moments of the external forces on the foot. The same up to
    /// rounding (tested in `tests/zmp.rs`), without the sum over the bodies.
    #[must_use]
    pub fn ground_reaction_of_torque(
        &self,
        tau: &Vector6<f64>,
        qdd: &Vector6<f64>,
        external: &[PointForce],
        origin: f64,
    ) -> SspReaction {
        let (c, kin) = (self.chain, &self.kin);
        let tree = &c.tree;
        let force = self.total_ground_force(qdd, external);
        let mut m = tau[0];
        for b in tree.bodies.iter().filter(|b| b.segment.is_none()) {
            m += b.mass * tree.gravity * tree.point(kin, &b.com).x;
        }
        for e in external {
            let p = c.coeffs(e.at);
            if p.r.iter().all(|&r| r == 0.0) {
                m -= biped_core::cross(&p.offset, &e.force);
            }
        }
        SspReaction { force, ankle_moment: m, cop: origin + m / force.y }
    }

    /// [`Self::ground_reaction`] and [`ChainState::zmp`] together, bit for
    /// bit equal to the two, with one pass over the bodies (their positions
    /// and accelerations serve both).
    #[must_use]
    pub fn ground_reaction_and_zmp(
        &self,
        qdd: &Vector6<f64>,
        external: &[PointForce],
        origin: f64,
    ) -> (SspReaction, f64) {
        let (c, kin) = (self.chain, &self.kin);
        let tree = &c.tree;
        let add = tree.absolute(qdd);
        let force = self.total_ground_force(qdd, external);
        let g = tree.gravity;
        let o = Vector2::zeros();
        // the moment about the ankle (`Chain::ground_moment_about`) and the ZMP sums
        let (mut m, mut num, mut den) = (0.0, 0.0, 0.0);
        for b in &tree.bodies {
            let pb = tree.point(kin, &b.com);
            let a = tree.point_acceleration(kin, &b.com, &add);
            let inertial = b.segment.map_or(0.0, |s| b.inertia * add[s]);
            let r = pb - o;
            m += b.mass * biped_core::cross(&r, &a) + inertial;
            m += b.mass * g * r.x;
            let p = pb + Vector2::new(origin, 0.0);
            let w = b.mass * (a.y + g);
            num += w * p.x - b.mass * a.x * p.y + inertial;
            den += w;
        }
        for e in external {
            let r = tree.point(kin, c.coeffs(e.at)) - o;
            m -= biped_core::cross(&r, &e.force);
        }
        (SspReaction { force, ankle_moment: m, cop: origin + m / force.y }, num / den)
    }
}

/// Ground reaction on the stance foot in the SSP.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct SspReaction {
    /// Resultant force `(F_x, F_z)` of the ground on the foot \[N\].
    pub force: Vector2<f64>,
    /// Moment of the ground reaction about the stance ankle, counter-clockwise [N·m].
    pub ankle_moment: f64,
    /// Centre of pressure `x_ankle + M_ankle / F_z` \[m\].
    pub cop: f64,
}

/// A single-support state's forward dynamics and ground reaction as
/// functions of the motor torques (`ChainState::predictor`): the mass
/// matrix (in segment angles) factored once and the Coriolis, gravity and
/// external terms computed once. [`SspPredictor::accelerations`] equals
/// [`ChainState::forward_dynamics`] and [`SspPredictor::reactions`]
/// [`ChainState::ground_reaction_of_torque`] of them bit for bit.
#[derive(Debug, Clone, Copy)]
pub struct SspPredictor<'s, 'c> {
    state: &'s ChainState<'c, 6>,
    /// `D(α)`, factored (`None` if it is not positive definite).
    mass: Option<SmallCholesky<6>>,
    /// `J_αᵀF` of the external forces.
    external_alpha: Vector6<f64>,
    /// `C_α α̇`.
    coriolis: Vector6<f64>,
    /// `G_α`.
    gravity: Vector6<f64>,
    external: &'s [PointForce],
    /// The stance ankle's `x`.
    origin: f64,
}

impl SspPredictor<'_, '_> {
    /// `q̈` with the motor torques `tau` (`[τ1..τ5, τ0]`).
    #[inline]
    #[must_use]
    pub fn accelerations(&self, tau: &Vector6<f64>) -> Vector6<f64> {
        let tree = &self.state.chain.tree;
        // summed in the order of `forward_dynamics`, for the same bits
        let rhs = tree.segment_torques(tau) + self.external_alpha - self.coriolis - self.gravity;
        match &self.mass {
            Some(ch) => tree.relative(&ch.solve(&rhs)),
            None => SVector::repeat(f64::NAN),
        }
    }

    /// The ground reaction with the motor torques `tau`, and the motion.
    #[inline]
    #[must_use]
    pub fn reactions(&self, tau: &Vector6<f64>) -> (SspReaction, Vector6<f64>) {
        let qdd = self.accelerations(tau);
        (self.state.ground_reaction_of_torque(tau, &qdd, self.external, self.origin), qdd)
    }
}

impl SspModel {
    /// Forward dynamics `q̈ = M⁻¹(τ + Σ JᵀF − C q̇ − G)`, solved in segment
    /// angles (`D α̈ = P⁻ᵀ τ − …`, one 6×6 Cholesky), allocation-free.
    ///
    /// Infallible: the mass matrix of validated parameters is positive
    /// definite; should the factorisation fail anyway, the result is NaN so
    /// that a simulator reports divergence.
    #[must_use]
    pub fn forward_dynamics(
        &self,
        q: &Vector6<f64>,
        qd: &Vector6<f64>,
        tau: &Vector6<f64>,
        external: &[PointForce],
    ) -> Vector6<f64> {
        self.at(q, qd).forward_dynamics(tau, external)
    }

    /// Ground reaction on the stance foot for a motion `(q, q̇, q̈)` under
    /// external forces, from the whole-body momentum balance: force
    /// `Σ m p̈ + m g e_z − ΣF_ext`, moment about the ankle, and the centre
    /// of pressure `x_ankle + M_ankle / F_z` (the point on the sole where the
    /// resultant acts with no moment).
    #[must_use]
    pub fn ground_reaction(
        &self,
        q: &Vector6<f64>,
        qd: &Vector6<f64>,
        qdd: &Vector6<f64>,
        external: &[PointForce],
        origin: f64,
    ) -> SspReaction {
        self.at(q, qd).ground_reaction(qdd, external, origin)
    }

    /// The stance foot's sole, `[x_ankle − b1, x_ankle + b2]`.
    #[must_use]
    pub fn support_polygon(&self, origin: f64) -> SupportPolygon {
        SupportPolygon { lo: origin - self.stance_leg.foot.heel, hi: origin + self.stance_leg.foot.toe }
    }

    /// Position of the swing foot's lowest sole point relative to the ground
    /// (min of heel and toe heights) \[m\]; negative means penetration.
    #[must_use]
    pub fn swing_foot_clearance(&self, q: &Vector6<f64>) -> f64 {
        let h = self.landmark(Landmark::SwingHeel, q, 0.0).y;
        let t = self.landmark(Landmark::SwingToe, q, 0.0).y;
        h.min(t)
    }
}
